"""Ship definition files (YAML): loading, validation, writing.

A ship file has these top-level keys (``name``, ``model`` and ``particulars``
are required)::

    name: Esso 190,000 dwt tanker
    model: vbg_tanker                 # a registered model (shipman.models)
    description: free text
    references: [free text, ...]
    particulars:  {Lpp_m, B_m, T_m, displacement_m3, CB, design_speed_kn, nominal_rpm, ...}
    forms:        {<topic>: <variant>}   # optional: the model's selectable force modules
    coefficients: {<names the model declares for those forms>}
    rudder:       {max_deg, rate_degps, time_constant_s}
    propulsion:   {max_rpm, time_constant_s}
    windage:      {...}   # used by the wind effect
    waves:        {...}   # used by the wave-drift effect
    coefficient_uncertainty: {default: "30%", Yv: 0.05, Nr: "20%"}   # optional: the
                          # prior 1-sigma of the coefficients (absolute, or "N%" of the
                          # value); defaults by source (shipman.analysis.prior)
    metadata:     {...}   # free mapping: provenance, identification results,
                          # scaling (written by shipman scale: factor, source,
                          # corrections with values before/after and sources)

Validation collects *every* problem (unknown keys, missing keys, wrong types,
impossible values, alone or together with other keys: proportions no ship has and
coefficients outside their physical range) with its key path, e.g.
``particulars.T_m: must be > 0``, and raises one :class:`~shipman.errors.InputError`
naming the file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Mapping

import yaml

from ..errors import InputError
from ..units import KNOT
from ..validation import WATER_DENSITY, is_number, yaml11_note
from .yamlfile import load_yaml

RHO_SEA = 1025.0  # [kg/m^3]
#: no quantity in a ship file is this large in SI units (mass of a ULCC ~ 5e8 kg)
MAX_MAGNITUDE = 1e12
#: coefficients named in a line of missing ones; more missing than this are one line
MAX_MISSING_LISTED = 4

#: particulars every model understands: key -> (check, description)
GENERIC_PARTICULARS = {
    "Lpp_m": ("pos", "length between perpendiculars [m]"),
    "Loa_m": ("pos", "length over all [m]"),
    "B_m": ("pos", "beam [m]"),
    "T_m": ("pos", "mean draught [m]"),
    "T_fore_m": ("pos", "draught forward [m]"),
    "T_aft_m": ("pos", "draught aft [m]"),
    "displacement_m3": ("pos", "displacement volume [m^3]"),
    "mass_kg": ("pos", "mass [kg] (default rho * displacement)"),
    "CB": ("frac", "block coefficient [-]"),
    "design_speed_kn": ("pos", "design (service) speed [kn]"),
    "nominal_rpm": ("pos", "nominal propeller speed [rpm]"),
    "xG_m": ("real", "longitudinal centre of gravity from midship, forward positive [m]"),
    "rho_kgpm3": ("water_density", "water density [kg/m^3] (fresh 998, sea 1025)"),
    "GM_m": ("pos", "transverse metacentric height [m]"),
    "KG_m": ("pos", "centre of gravity above keel [m]"),
    "kyy_m": ("pos", "pitch radius of gyration [m] (wave added resistance; default 0.25 Lpp)"),
    "scale": ("pos", "model scale factor lambda (1 for full scale) [-]"),
}

RUDDER_KEYS = {
    "max_deg": ("pos", "rudder limit [deg]"),
    "rate_degps": ("pos", "rudder rate limit [deg/s]"),
    "time_constant_s": ("pos", "rudder servo time constant [s] (default 1)"),
}
PROPULSION_KEYS = {
    "max_rpm": ("pos", "propeller speed limit [rpm]"),
    "time_constant_s": ("nonneg", "propeller speed time constant [s] (0: follows command)"),
}

#: Proportions no ship reaches, checked across keys (docs/ship-file.md, "Proportions").
#: Each bound is far beyond the real extremes named beside it, so that a catamaran, a
#: barge, a keel yacht or a ship in ballast still loads; they catch wrong units and keys
#: swapped or mistyped, whose run would otherwise be nonsense.
#:
#: draught T_m (and T_fore_m, T_aft_m) < 2 B_m: deep-keel yachts reach T = B (America's
#: Cup AC75: beam and draught 5 m); merchant ships have B/T 2-4
DRAUGHT_PER_BEAM = 2.0
#: beam B_m < 2 Lpp_m: the circular ironclad Novgorod (1873) had L = B = 30.8 m, and the
#: Lpp of a round hull is shorter than its diameter
BEAM_PER_LENGTH = 2.0
#: propeller diameter D_P_m < 2 x the deepest draught (T_m, T_fore_m, T_aft_m): tunnel
#: sterns carry D_P = 1.36 T (the launch Consuta, 1898: 30-in propeller, 22-in draught), a
#: VLCC at the MARPOL Annex I reg. 18 minimum ballast draught 2 + 0.02 L about 1.2 T; at
#: 2 T more than half the disc is out of the water even with its tips at the keel.  The
#: same bound holds the rudder span H_R_m (0.63-0.91 T in the bundled ships).  D_P_m < B_m
#: as well: a propeller disc wider than the hull (the bundled ships: 0.17-0.26 B).
IMMERSED_PER_DRAUGHT = 2.0
#: GM_m < T_m + BM_max: G above the keel and B below the waterline (KB < T), and the
#: waterplane's transverse inertia I_T at most that of a rectangle of the waterline's
#: length, taken as WATERLINE_PER_LPP x Lpp, by B (a catamaran's too: its waterplanes lie
#: within the overall beam), so BM = I_T / V <= 1.1 Lpp B^3 / (12 V).  The S-175 at its
#: draught may have up to 20.9 m; ships have 0.15-5 m
WATERLINE_PER_LPP = 1.1
#: displaced volume V against the box Lpp B T (times C_B when given): C_B by its
#: definition V / (L B T) (Lpp against the waterline length: a few per cent), so a
#: factor 2 either way is an inconsistent file, never a hull form
VOLUME_FACTOR = 2.0

#: coefficients with a physical range, by model: name -> (low, high, what), both bounds
#: open.  Wake fraction: 1 - w_P0 is the propeller's inflow per ship speed, so w_P0 >= 1
#: is no inflow going ahead and w_P0 <= -1 twice the ship's speed; real values are -0.1
#: (Taylor's twin-screw estimate 0.55 C_B - 0.2 is negative for fine hulls) to 0.7 (the
#: 3 m Esso Osaka model: 0.614).  Thrust deduction: the hull keeps (1 - t) of the thrust,
#: none at t = 1, twice it at t = -1; real values 0-0.5.  Positions by Lpp: the ends are
#: near +-0.5 (the S-175's x'_P is -0.526), +-1 is half a ship length beyond them.
_WAKE = (-1.0, 1.0, "wake fraction")
_THRUST_DEDUCTION = (-1.0, 1.0, "thrust deduction")
COEFFICIENT_RANGES = {
    "mmg": {"wP0": _WAKE, "tP": _THRUST_DEDUCTION,
            "xP": (-1.0, 1.0, "propeller position x_P / Lpp; the ship's ends are near +-0.5"),
            "xR": (-1.0, 1.0, "rudder position x_R / Lpp; the ship's ends are near +-0.5")},
    "vbg_tanker": {"t": _THRUST_DEDUCTION},
}
COEFFICIENT_RANGES["mmg4"] = dict(COEFFICIENT_RANGES["mmg"])

TOP_KEYS = {"name", "model", "description", "references", "particulars", "forms",
            "coefficients", "rudder", "propulsion", "windage", "waves", "metadata",
            "coefficient_uncertainty"}


@dataclass(frozen=True)
class Ship:
    """A validated ship definition (values in the ship file's units, as named)."""

    name: str
    model: str
    particulars: Mapping[str, float]
    coefficients: Mapping[str, float]
    rudder: Mapping[str, float]
    propulsion: Mapping[str, float] = field(default_factory=dict)
    windage: Mapping[str, Any] = field(default_factory=dict)
    waves: Mapping[str, Any] = field(default_factory=dict)
    #: force-module variants the file selects (topic -> variant); {} = the model's defaults
    forms: Mapping[str, str] = field(default_factory=dict)
    description: str = ""
    references: tuple = ()
    metadata: Mapping[str, Any] = field(default_factory=dict)
    estimated: tuple = ()          # coefficient names estimated from particulars
    source: str | None = None      # path of the file it came from
    #: prior 1-sigma of coefficients: name (or "default") -> absolute value or "N%" text
    coefficient_uncertainty: Mapping[str, Any] = field(default_factory=dict)

    # --- derived quantities (SI) -------------------------------------------------
    @property
    def L(self) -> float:
        return float(self.particulars["Lpp_m"])

    @property
    def rho(self) -> float:
        return float(self.particulars.get("rho_kgpm3", RHO_SEA))

    @property
    def mass_kg(self) -> float:
        if "mass_kg" in self.particulars:
            return float(self.particulars["mass_kg"])
        return self.rho * float(self.particulars["displacement_m3"])

    @property
    def design_speed_mps(self) -> float | None:
        v = self.particulars.get("design_speed_kn")
        return None if v is None else float(v) * KNOT

    @property
    def rudder_max_rad(self) -> float:
        return math.radians(float(self.rudder["max_deg"]))

    @property
    def rudder_rate_radps(self) -> float:
        return math.radians(float(self.rudder["rate_degps"]))

    def with_coefficients(self, values: Mapping[str, float], **metadata) -> "Ship":
        """A new ship with some coefficients replaced (the original is unchanged)."""
        coeffs = dict(self.coefficients)
        coeffs.update({k: float(v) for k, v in values.items()})
        meta = dict(self.metadata)
        meta.update(metadata)
        estimated = tuple(k for k in self.estimated if k not in values)
        return replace(self, coefficients=coeffs, metadata=meta, estimated=estimated)

    def to_dict(self) -> dict:
        d = {"name": self.name, "model": self.model}
        if self.description:
            d["description"] = self.description
        if self.references:
            d["references"] = list(self.references)
        d["particulars"] = dict(self.particulars)
        if self.forms:
            d["forms"] = dict(self.forms)
        d["coefficients"] = {k: float(v) for k, v in self.coefficients.items()}
        d["rudder"] = dict(self.rudder)
        for key in ("propulsion", "windage", "waves", "coefficient_uncertainty"):
            if getattr(self, key):
                d[key] = dict(getattr(self, key))
        meta = dict(self.metadata)
        if self.estimated:
            meta["estimated_coefficients"] = list(self.estimated)
        if meta:
            d["metadata"] = meta
        return d

    def to_yaml(self) -> str:
        return yaml.safe_dump(self.to_dict(), sort_keys=False, allow_unicode=True)


def _key(k) -> str:
    """A key as it appears in a message: as written, or quoted if it would break the line."""
    text = str(k)
    return text if text and text.isprintable() and text.strip() == text else repr(k)


def _check_value(path: str, v, kind: str, problems: list[str]) -> None:
    if not is_number(v):
        problems.append(f"{path}: expected a number, got {type(v).__name__} {v!r}"
                        f"{yaml11_note(v, 'number')}")
        return
    if not math.isfinite(v):
        problems.append(f"{path}: must be finite, got {v!r}")
    elif abs(v) > MAX_MAGNITUDE:
        problems.append(f"{path}: {v!r} is beyond any ship (|value| > {MAX_MAGNITUDE:g}); check the units")
    elif kind == "pos" and v <= 0:
        problems.append(f"{path}: must be > 0, got {v!r}")
    elif kind == "nonneg" and v < 0:
        problems.append(f"{path}: must be >= 0, got {v!r}")
    elif kind == "frac" and not (0 < v <= 1):
        problems.append(f"{path}: must be in (0, 1], got {v!r}")
    elif kind == "water_density" and not (WATER_DENSITY[0] <= v <= WATER_DENSITY[1]):
        problems.append(f"{path}: {v!r} kg/m^3 is not water (fresh 998, sea 1025; allowed "
                        f"{WATER_DENSITY[0]:g}-{WATER_DENSITY[1]:g}); check the units")


def _size(section: Mapping, key: str) -> float | None:
    """``section[key]`` as a float if it passed :func:`_check_value` as a size (finite,
    > 0, within :data:`MAX_MAGNITUDE`), else None: a bad value has its own problem and
    takes no part in the checks across keys."""
    v = section.get(key)
    if is_number(v, finite=True) and 0 < v <= MAX_MAGNITUDE:
        return float(v)
    return None


def _check_proportions(part: Mapping, propulsion: Mapping, problems: list[str]) -> None:
    """Values no ship has, across keys (the bounds above; docs/ship-file.md, "Proportions").

    Each message names the key, the bound and the key the bound comes from.  The volume
    is compared with L B T (C_B) only when every particular passed (its own check and
    those above), so that one wrong draught or density is one problem, not two.
    """
    L, B = _size(part, "Lpp_m"), _size(part, "B_m")
    if B and L and B >= BEAM_PER_LENGTH * L:
        problems.append(f"particulars.B_m: {B:g} m must be less than {BEAM_PER_LENGTH:g} x "
                        f"particulars.Lpp_m = {BEAM_PER_LENGTH * L:g} m; check the units")
    drafts = {k: _size(part, k) for k in ("T_m", "T_fore_m", "T_aft_m")}
    for key, T in drafts.items():
        if T and B and T >= DRAUGHT_PER_BEAM * B:
            problems.append(f"particulars.{key}: {T:g} m must be less than {DRAUGHT_PER_BEAM:g} "
                            f"x particulars.B_m = {DRAUGHT_PER_BEAM * B:g} m; check the units")
    # G lies over the centre of buoyancy, inside the immersed hull
    xG = part.get("xG_m")
    if L and is_number(xG, finite=True) and abs(xG) >= L / 2:
        problems.append(f"particulars.xG_m: {xG:g} m puts the centre of gravity outside the "
                        f"ship: |xG_m| must be less than particulars.Lpp_m / 2 = {L / 2:g} m "
                        f"(xG_m is from midship, forward positive)")
    # mass within a hull of length Loa has a radius of gyration <= Loa / 2
    for key in ("kzz_m", "kyy_m"):
        k = _size(part, key)
        if k and L and k >= L:
            problems.append(f"particulars.{key}: {k:g} m must be less than particulars.Lpp_m = "
                            f"{L:g} m (a ship's radius of gyration is about 0.25 Lpp)")
    deep = max((k for k in drafts if drafts[k]), key=lambda k: drafts[k], default=None)
    for key in ("D_P_m", "H_R_m"):
        d = _size(part, key)
        bounds = [(IMMERSED_PER_DRAUGHT * drafts[deep],
                   f"{IMMERSED_PER_DRAUGHT:g} x particulars.{deep}")] if deep else []
        if key == "D_P_m" and B:
            bounds.append((B, "particulars.B_m"))
        if d and bounds and d >= min(bounds)[0]:
            bound, text = min(bounds)
            problems.append(f"particulars.{key}: {d:g} m must be less than {text} = {bound:g} "
                            f"m; check the units")
    # the hull's lateral area L T: the bundled ships' rudders have 1.7-2.2 % of it
    A, T = _size(part, "A_R_m2"), drafts["T_m"]
    if A and L and T and A >= L * T:
        problems.append(f"particulars.A_R_m2: {A:g} m^2 must be less than particulars.Lpp_m x "
                        f"T_m = {L * T:g} m^2 (the hull's lateral area; a rudder has 1-5 % of "
                        f"it); check the units")
    # the limit --rpm is checked against (shipman.manoeuvres), in its words
    rpm, max_rpm = _size(part, "nominal_rpm"), _size(propulsion, "max_rpm")
    if rpm and max_rpm and rpm > max_rpm:
        problems.append(f"particulars.nominal_rpm: {rpm:g} exceeds propulsion.max_rpm = "
                        f"{max_rpm:g}; lower it or raise the limit")
    if any(p.startswith("particulars.") for p in problems) or not (L and B and T):
        return
    rho = _size(part, "rho_kgpm3") or RHO_SEA
    mass, V = _size(part, "mass_kg"), _size(part, "displacement_m3")
    if mass and V and not (1 / VOLUME_FACTOR <= mass / (rho * V) <= VOLUME_FACTOR):
        problems.append(f"particulars.mass_kg: {mass:g} kg is {mass / (rho * V):.3g} times "
                        f"rho_kgpm3 x displacement_m3 = {rho * V:.4g} kg; give one of them, "
                        f"or check the units")
        return
    CB = _size(part, "CB")
    box = L * B * T * (CB or 1.0)
    key, volume = ("mass_kg", mass / rho) if mass else ("displacement_m3", V)
    if volume is None:
        return
    ratio = volume / box
    if ratio > VOLUME_FACTOR or (CB and ratio < 1 / VOLUME_FACTOR):
        given = (f"{mass:g} kg ({volume:.4g} m^3 of water)" if key == "mass_kg"
                 else f"{volume:g} m^3")
        box_text = "Lpp_m x B_m x T_m" + (" x CB" if CB else "")
        problems.append(f"particulars.{key}: {given} is {ratio:.3g} times particulars."
                        f"{box_text} = {box:.4g} m^3; check the particulars and their units")
        return
    GM = _size(part, "GM_m")
    top = T + WATERLINE_PER_LPP * L * B ** 3 / (12.0 * volume)
    if GM and GM >= top:
        problems.append(f"particulars.GM_m: {GM:g} m must be less than T_m + BM = {top:.3g} m, "
                        f"the most the hull can have (BM = I_T / V with I_T at most "
                        f"{WATERLINE_PER_LPP:g} Lpp_m B_m^3 / 12); check the value and its units")


#: the slowest rudder rate [deg/s] a ship file may give: SOLAS II-1/29 asks the main
#: steering gear for 35 deg one side to 30 deg the other in 28 s (2.3 deg/s) and the
#: auxiliary for 15 to 15 deg in 60 s (0.5 deg/s); a model's gear is faster still (its
#: rate scales as sqrt(lambda)).  Slower is a rate in rad/s (2.3 deg/s = 0.04 rad/s)
MIN_RUDDER_RATE_DEGPS = 0.5


def _check_rudder(rudder: Mapping, problems: list[str]) -> None:
    """A rudder limit beyond 90 deg, a rate slower than any steering gear's."""
    if is_number(rudder.get("max_deg")) and rudder["max_deg"] > 90:
        problems.append(f"rudder.max_deg: {rudder['max_deg']} deg is beyond 90 deg")
    rate = rudder.get("rate_degps")
    if is_number(rate, finite=True) and 0 < rate < MIN_RUDDER_RATE_DEGPS:
        problems.append(f"rudder.rate_degps: {rate:g} deg/s is slower than any steering gear "
                        f"(SOLAS II-1/29: 2.3 deg/s main, {MIN_RUDDER_RATE_DEGPS:g} deg/s "
                        f"auxiliary); is it in rad/s? ({rate:g} rad/s = "
                        f"{math.degrees(rate):.3g} deg/s)")


def _displacement_from_block(particulars: dict, problems: list[str]) -> None:
    """With neither ``displacement_m3`` nor ``mass_kg``, the displacement C_B Lpp B T (the
    block coefficient's definition, C_B = V / (Lpp B T), read the other way), written into
    ``particulars``; a problem when there is no ``CB`` either (a ``CB`` that is there but
    unusable is named by its own checks)."""
    if "displacement_m3" in particulars or "mass_kg" in particulars:
        return
    box = [particulars.get(k) for k in ("CB", "Lpp_m", "B_m", "T_m")]
    if all(is_number(v, finite=True) and v > 0 for v in box) and box[0] <= 1:
        particulars["displacement_m3"] = math.prod(float(v) for v in box)
    elif "CB" not in particulars:
        problems.append("particulars.displacement_m3: missing (or give particulars.mass_kg, "
                        "or particulars.CB for CB x Lpp_m x B_m x T_m)")


def _check_range(path: str, v, rng, problems: list[str]) -> None:
    """A problem if the finite number ``v`` is outside the open range ``rng`` = (low,
    high, what) of :data:`COEFFICIENT_RANGES` (None: no range)."""
    if rng is None or not is_number(v, finite=True):
        return
    lo, hi, what = rng
    if not lo < v < hi:
        problems.append(f"{path}: must be in ({lo:g}, {hi:g}) ({what}), got {v!r}")


def _check_section(name: str, section, allowed: Mapping[str, tuple], problems: list[str],
                   required: tuple = ()) -> dict:
    if section is None:
        section = {}
    if not isinstance(section, Mapping):
        problems.append(f"{name}: expected a mapping of key: value, got {type(section).__name__}")
        return {}
    for key in required:
        if key not in section:
            problems.append(f"{name}.{key}: missing ({allowed[key][1]})")
    for key, value in section.items():
        if key not in allowed:
            problems.append(f"{name}.{_key(key)}: unknown key (known: {', '.join(sorted(allowed))})")
            continue
        _check_value(f"{name}.{key}", value, allowed[key][0], problems)
    return dict(section)


def _check_forms(raw, model, model_name, problems: list[str]) -> tuple[dict, bool]:
    """The ``forms:`` block checked against the model's topics and variants.

    Returns the valid entries and whether the block was entirely valid.
    """
    if raw is None or model is None:
        return {}, raw is None
    if not isinstance(raw, Mapping):
        problems.append("forms: expected a mapping of topic: form (e.g. hull: crossflow)")
        return {}, False
    if not model.forms:
        problems.append(f"forms: model {model_name!r} has no selectable forms")
        return {}, False
    forms, ok = {}, True
    for topic, variant in raw.items():
        if topic not in model.forms:
            problems.append(f"forms.{_key(topic)}: unknown topic (known: {', '.join(model.forms)})")
            ok = False
        elif not isinstance(variant, str) or variant not in model.forms[topic]:
            problems.append(f"forms.{topic}: unknown form {variant!r} "
                            f"(known: {', '.join(model.forms[topic])})")
            ok = False
        else:
            forms[topic] = variant
    return forms, ok


def _first_few(keys) -> str:
    """The first :data:`MAX_MISSING_LISTED` of ``keys``, with ``...`` when there are more."""
    return ", ".join(keys[:MAX_MISSING_LISTED]) + (", ..." if len(keys) > MAX_MISSING_LISTED else "")


def _unestimated(keys, required, model) -> list[str]:
    """The problems of required coefficients neither given nor estimated: one per key
    with what it is, or, past :data:`MAX_MISSING_LISTED` (a file that gives none of its
    model's coefficients), one line naming the count and the first few."""
    if len(keys) > MAX_MISSING_LISTED:
        return [f"coefficients: {len(keys)} missing that the {model} model cannot estimate "
                f"from the particulars ({_first_few(keys)}); give them (the model's keys are "
                f"in docs/ship-file.md)"]
    return [f"coefficients.{key}: missing and cannot be estimated from the particulars "
            f"({required[key]})" for key in keys]


def ship_from_dict(data: Any, source: str | None = None) -> Ship:
    """Validate a parsed ship definition and build a :class:`Ship`.

    Raises
    ------
    InputError
        Listing every problem with its key path.
    """
    from ..models import get_model, model_names
    from ..models.base import Model

    problems: list[str] = []
    if not isinstance(data, Mapping):
        raise InputError("a ship file must be a YAML mapping (name:, model:, particulars:, ...)",
                         source=source)
    for key in data:
        if key not in TOP_KEYS:
            problems.append(f"{_key(key)}: unknown key (known: {', '.join(sorted(TOP_KEYS))})")
    name = data.get("name")
    if not isinstance(name, str) or not name.strip():
        problems.append("name: missing or not a string")
    model_name = data.get("model")
    model = None
    if not isinstance(model_name, str):
        problems.append(f"model: missing (one of: {', '.join(model_names())})")
    else:
        try:
            model = get_model(model_name)
        except InputError as err:
            problems.append(f"model: {err}")

    spec = model.spec if model else None
    allowed_part = dict(GENERIC_PARTICULARS)
    if spec:
        for k, desc in spec.particulars_required.items():
            allowed_part.setdefault(k, ("pos", desc))
        for k, (default, desc) in spec.particulars_optional.items():
            allowed_part.setdefault(k, ("pos", desc))     # sizes, as the required ones
    if "particulars" not in data:
        problems.append("particulars: missing")
    required = ("Lpp_m", "B_m", "T_m") + tuple(k for k in (spec.particulars_required if spec else ())
                                               if k not in ("Lpp_m", "B_m", "T_m"))
    particulars = _check_section("particulars", data.get("particulars"), allowed_part, problems,
                                 required=required)
    _displacement_from_block(particulars, problems)

    rudder = _check_section("rudder", data.get("rudder"), RUDDER_KEYS, problems,
                            required=("max_deg", "rate_degps"))
    _check_rudder(rudder, problems)
    propulsion = _check_section("propulsion", data.get("propulsion"), PROPULSION_KEYS, problems)
    _check_proportions(particulars, propulsion, problems)

    forms, forms_ok = _check_forms(data.get("forms"), model, model_name, problems)

    coefficients: dict = {}
    estimated: list[str] = []
    raw_coeffs = data.get("coefficients") or {}
    if not isinstance(raw_coeffs, Mapping):
        problems.append("coefficients: expected a mapping of name: value")
        raw_coeffs = {}
    if spec:
        any_form = set(spec.coefficients_required) | set(spec.coefficients_optional)
        required, optional = model.coefficient_spec(forms)
        known = set(required) | set(optional)
        if not forms_ok:            # a bad forms: block; do not guess which coefficients it needs
            known, required, optional = any_form, {}, {}
        for key, value in raw_coeffs.items():
            if key not in known:
                users = model.form_users(key) if key in any_form else []
                if users:
                    chosen = ", ".join(f"{t}: {v}" for t, v in model.resolve_forms(forms).items())
                    problems.append(f"coefficients.{_key(key)}: belongs to {' / '.join(users)}, "
                                    f"not to the forms this file selects ({chosen})")
                else:
                    problems.append(f"coefficients.{_key(key)}: unknown coefficient for model "
                                    f"{model_name!r}")
                continue
            _check_value(f"coefficients.{key}", value, "real", problems)
            _check_range(f"coefficients.{key}", value, COEFFICIENT_RANGES.get(model_name, {})
                         .get(key), problems)
            coefficients[key] = value
        for key, (default, _desc) in optional.items():
            if key not in coefficients and default is not None:
                coefficients[key] = default
        missing = [k for k in required if k not in coefficients]
        values: dict = {}
        estimable = not problems          # estimates need valid particulars
        if missing and estimable:
            try:
                values = model.estimate(particulars, coefficients, data, missing)
            except InputError as err:
                problems.append(str(err))
            except (ArithmeticError, ValueError) as err:
                problems.append(f"particulars: the coefficients cannot be estimated from these "
                                f"particulars ({err}); check their values and units")
            # what would not pass as a given coefficient (_check_value) is no estimate either:
            # the file written with it would not read back
            bad = [k for k, v in values.items()
                   if not math.isfinite(float(v)) or abs(float(v)) > MAX_MAGNITUDE]
            if bad:
                problems.append(f"particulars: estimating {', '.join(bad)} from these particulars "
                                f"gives non-finite values or values beyond any ship (|value| > "
                                f"{MAX_MAGNITUDE:g}); check their values and units")
                values = {k: v for k, v in values.items() if k not in bad}
        if missing and not estimable and type(model).estimate is not Model.estimate:
            # one line, not one per coefficient: the problems above stop the estimate
            problems.append(f"coefficients: {len(missing)} not given ({_first_few(missing)}); "
                            f"they are estimated from the particulars once the problems above "
                            f"are fixed")
            missing = []
        for key in missing:
            if key in values:
                coefficients[key] = float(values[key])
                estimated.append(key)
        problems += _unestimated([k for k in missing if k not in values], required,
                                 data.get("model"))

    for key in ("windage", "waves", "metadata"):
        if key in data and data[key] is not None and not isinstance(data[key], Mapping):
            problems.append(f"{key}: expected a mapping")
    refs = data.get("references") or ()
    if isinstance(refs, str):
        refs = (refs,)
    elif not isinstance(refs, (list, tuple)) or not all(isinstance(r, str) for r in refs):
        problems.append("references: expected text or a list of text")
        refs = ()
    uncertainty = _check_uncertainty(data.get("coefficient_uncertainty"), coefficients, problems)
    est_meta = (data.get("metadata") or {}).get("estimated_coefficients", ()) \
        if isinstance(data.get("metadata"), Mapping) else ()
    if not isinstance(est_meta, (list, tuple)) or not all(isinstance(k, str) for k in est_meta):
        problems.append("metadata.estimated_coefficients: expected a list of coefficient names")
    if problems:
        raise InputError(problems=problems, source=source)
    meta = dict(data.get("metadata") or {})
    estimated = tuple(estimated) + tuple(k for k in meta.pop("estimated_coefficients", ())
                                         if k not in estimated)
    return Ship(name=name.strip(), model=model_name, particulars=particulars,
                coefficients=coefficients, rudder=rudder, propulsion=propulsion, forms=forms,
                windage=dict(data.get("windage") or {}), waves=dict(data.get("waves") or {}),
                description=str(data.get("description") or ""), references=tuple(refs),
                metadata=meta, estimated=estimated, source=source,
                coefficient_uncertainty=uncertainty)


def _check_uncertainty(raw, coefficients, problems) -> dict:
    """``coefficient_uncertainty:``: name or ``default`` -> a positive number or ``"N%"``."""
    if raw is None:
        return {}
    if not isinstance(raw, Mapping):
        problems.append("coefficient_uncertainty: expected a mapping of coefficient: sigma "
                        "(a number, or text such as '20%')")
        return {}
    out = {}
    for key, value in raw.items():
        path = f"coefficient_uncertainty.{_key(key)}"
        if key != "default" and key not in coefficients:
            problems.append(f"{path}: not a coefficient of this ship (or 'default')")
            continue
        if isinstance(value, str) and value.strip().endswith("%"):
            try:
                pct = float(value.strip()[:-1])
            except ValueError:
                pct = math.nan
            if not (pct > 0 and math.isfinite(pct)):
                problems.append(f"{path}: {value!r} is not a positive percentage")
                continue
            out[key] = f"{pct:g}%"
        elif is_number(value) and value > 0 and math.isfinite(value):
            if key == "default":
                problems.append(f"{path}: the default must be relative, e.g. '30%'")
                continue
            out[key] = float(value)
        else:
            problems.append(f"{path}: expected a positive number or a percentage such as '20%'")
    return out


def load_ship(path) -> Ship:
    """Read and validate a ship YAML file.

    Raises
    ------
    InputError
        Missing file, YAML syntax error (with line), or any validation problem.
    """
    data = load_yaml(path, "ship file")
    if data is None:
        raise InputError("empty ship file", source=str(path))
    return ship_from_dict(data, source=str(path))


def save_ship(ship: Ship, path) -> None:
    Path(path).write_text(ship.to_yaml(), encoding="utf-8")


def write_new_ship(ship: Ship, path) -> None:
    """Write ``ship`` to a new file ``path``, never over an existing one.

    The text is validated by loading it back first (what is written is a ship
    file :func:`load_ship` accepts); the file is created exclusively (an
    existing ``path`` is refused, also one that appeared meanwhile) and removed
    again if writing fails: nothing is left behind on any error.
    """
    path = Path(path)
    text = ship.to_yaml()
    ship_from_dict(yaml.safe_load(text), source=str(path))
    if not path.parent.is_dir():
        raise InputError(f"{path}: the directory {path.parent} does not exist")
    try:
        f = open(path, "x", encoding="utf-8")
    except FileExistsError:
        raise InputError(f"{path} exists; it is never overwritten")
    try:
        with f:
            f.write(text)
    except BaseException:
        path.unlink(missing_ok=True)
        raise
