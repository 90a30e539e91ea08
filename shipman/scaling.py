"""Froude scaling of a ship (model -> full scale), with named scale-effect corrections.

Geometric similarity at scale ``lambda``: lengths x lambda, areas x lambda^2,
displacement x lambda^3 (mass also x rho_ship / rho_model), speeds and times
x sqrt(lambda), propeller and rudder rates / sqrt(lambda).  The nondimensional
MMG coefficients carry over unchanged, except those that depend on the
Reynolds number.  Those are changed only by the corrections asked for, each a
named, separately testable step (:data:`CORRECTIONS`)::

    friction     R'_0 -= (1 + k)(C_F,m - C_F,s) S/(L d)
    friction_ratio  R'_0 *= C_F,s / C_F,m   (instead of ``friction``, for an identified R'_0)
    roughness    R'_0 += dC_F S/(L d),  dC_F = (105 (k_s/L)^(1/3) - 0.64) 1e-3, k_s = 150 um
    wake         w_P0 -> (t + 0.04) + (w_P0 - t - 0.04) ((1+k) C_F,s + dC_F)/((1+k) C_F,m)
                 (the propeller's wake alone: epsilon rescaled so that the rudder's own
                 wake 1 - w_R = epsilon (1 - w_P0) stays as it was)
    rudder_wake  the rudder's inflow wake scaled with the propeller's:
                 1 - w_R -> (1 - w_R)(1 - w_P0,s)/(1 - w_P0,m); with ``wake`` this keeps
                 epsilon, the MMG practice for full-scale predictions

C_F is the ITTC-1957 line at the model's and the ship's Reynolds numbers at
one speed ``speed_kn`` (full scale; the model's speed is speed_kn /
sqrt(lambda)), the speed the scaled ship is to be used at -- R'_0 is a
constant in the MMG model, so it is right only near the speed it was
evaluated at.  The model's R'_0 is taken as its resistance at that model
speed; one the ship file did not give (estimated from the particulars at the
design speed) is re-estimated at the model speed first.  1 + k is Holtrop &
Mennen's form factor and S Denny-Mumford's wetted surface
(:mod:`shipman.physics.estimation`), the same formulas the particulars-only
R'_0 estimate uses.  The dC_F in the wake formula is the roughness allowance
when ``roughness`` is applied, else 0.

Why these and not others:

- A model runs at a Reynolds number ~1/lambda^1.5 of the ship's: its skin
  friction coefficient is 2-3 times the ship's, so R'_0 falls at full scale
  (``friction``); a ship's hull is rough where the model is smooth
  (``roughness``; ITTC 1978, k_s = 150 um for a new hull).
- An R'_0 identified from free-running records is not a towed resistance: it is
  the resistance that balances the model's *thrust model* (K_T, t_P, w_P0 as the
  ship file has them) at the speeds the records show, so it carries that thrust
  model's error.  Subtracting the friction difference (``friction``) from it
  leaves that error whole at a resistance three times smaller -- an R'_0 below the
  model's own friction line would even turn negative, and one just above it
  nearly vanishes.  ``friction_ratio`` scales it by C_F,s/C_F,m instead: the same
  result as ``friction`` for an R'_0 that is all viscous, (1 + k) C_F,m S/(L d) ->
  (1 + k) C_F,s S/(L d) (the form factor cancels), but a thrust model's error
  carried as a factor, so that the ship's self-propulsion rps is the one the
  identified model implies.  It assumes the wave-making part of R'_0 is
  negligible (Fn < ~0.15, a full hull).
- The propeller works in the hull's boundary layer, relatively thinner at full
  scale: ITTC 1978 scales the viscous part of the Taylor wake by the friction
  ratio, keeping t + 0.04 as the potential part (0.04 for the rudder behind the
  propeller) (``wake``).
- The rudder works in the same boundary layer, behind the propeller: MMG
  full-scale predictions keep epsilon = (1 - w_R)/(1 - w_P), so the rudder's
  inflow rises with the propeller's (``rudder_wake``).  Free-running models
  tend to turn less well than their ships (IMO MSC/Circ.1053 sec. 3.5.1.1: "the
  model may turn out to be more stable than the ship due to scale effects"),
  the thicker hull wake at the model's rudder being the usual explanation.  No
  separate law for the rudder's wake is published; applying the ITTC-78
  formula to w_R itself (its potential part t + 0.04 kept) is a weaker
  alternative, measured in ``studies/esso_osaka_full_scale.py``.
- The propeller loading needs no correction of its own: the MMG rudder inflow
  (Yasukawa & Yoshimura 2015, eq. 23) is computed from K_T/J^2 at each
  instant, so once R'_0 and w_P0 are those of the ship, the ship's lighter
  loading and weaker slipstream over the rudder follow -- the scale effect a
  free-running model at the model self-propulsion point carries (Ueno et al.
  2017: a rudder-effectiveness and a speed-response scale effect).
- Not corrected (no usable general formula): the rudder's lift gradient at
  model Reynolds numbers (the MMG model uses Fujii's formula at both scales),
  the flow-straightening coefficients gamma_R and l'_R, the hull's nonlinear
  (cross-flow) coefficients.

Every correction applied is recorded, with its value before and after and the
formula's source, in the scaled ship's ``metadata.scaling`` block
(:func:`froude_scale`).

References
----------
ITTC (1978). Report of the Performance Committee, 15th ITTC, The Hague; ITTC
Recommended Procedures 7.5-02-03-01.4 (1999), 1978 ITTC Performance Prediction
Method (ITTC-1957 line, roughness allowance, full-scale wake).
Holtrop, J., Mennen, G. G. J. (1982). An approximate power prediction method.
Int. Shipbuild. Progr. 29, 166-170 (form factor).
Yasukawa, H., Yoshimura, Y. (2015). Introduction of MMG standard method for ship
maneuvering predictions. J. Mar. Sci. Technol. 20, 37-52. doi:10.1007/s00773-014-0293-y
Ueno, M., Suzuki, R., Tsukada, Y. (2017). Rudder effectiveness and speed correction in
practice at tank test. Ocean Eng. 145, 124-137. doi:10.1016/j.oceaneng.2017.09.003 (with
the authors' earlier rudder-effectiveness-correction papers it cites).
IMO (2002). MSC/Circ.1053, Explanatory notes to the standards for ship
manoeuvrability, sec. 3.5.1.
"""

from __future__ import annotations

import math
from dataclasses import replace

from .errors import InputError
from .units import KNOT
from .physics import estimation as est
from .validation import WATER_DENSITY

#: hull roughness of a new ship, ITTC 1978 [m]
HULL_ROUGHNESS_M = 150e-6
ITTC78 = "ITTC (1978), 1978 ITTC Performance Prediction Method (Rec. Proc. 7.5-02-03-01.4)"

#: correction name -> (what it changes, formula, source); the order is the order applied
CORRECTIONS = {
    "friction": ("R0", "R'_0 - (1 + k)(C_F,m - C_F,s) S/(L d); C_F = 0.075/(log10 Re - 2)^2, "
                       "1 + k Holtrop-Mennen, S = 1.7 L d + V/d",
                 ITTC78 + "; ITTC-1957 line; Holtrop & Mennen (1982) form factor"),
    "friction_ratio": ("R0", "R'_0 C_F,s / C_F,m; C_F = 0.075/(log10 Re - 2)^2 (R'_0 taken as "
                             "all viscous; for an R'_0 identified with the ship's thrust model)",
                       ITTC78 + "; ITTC-1957 line, applied as the ratio C_F,s/C_F,m"),
    "roughness": ("R0", "R'_0 + dC_F S/(L d); dC_F = (105 (k_s/L)^(1/3) - 0.64) 1e-3, "
                        "k_s = 150 um for a new hull (scaling.reynolds.k_s_m)",
                  ITTC78),
    "wake": ("wP0", "w_P0,s = (t_P + 0.04) + (w_P0,m - t_P - 0.04) ((1 + k) C_F,s + dC_F) / "
                    "((1 + k) C_F,m); epsilon keeps epsilon (1 - w_P0)",
             ITTC78),
    "rudder_wake": ("epsilon", "1 - w_R,s = (1 - w_R,m)(1 - w_P0,s)/(1 - w_P0,m), w_R = 1 - "
                               "epsilon (1 - w_P0), w_P0,s by the ITTC-78 wake formula; "
                               "epsilon = (1 - w_R,s)/(1 - w_P0 of the scaled ship)",
                    ITTC78 + " (wake); Yasukawa & Yoshimura (2015) eq. 23 (epsilon)"),
}
#: the corrections :func:`froude_scale` applies unless told otherwise (``all``): ITTC 1978
DEFAULT_CORRECTIONS = ("friction", "roughness", "wake", "rudder_wake")
#: the same with the friction correction as a ratio, for an R'_0 identified from records
IDENTIFIED_CORRECTIONS = ("friction_ratio", "roughness", "wake", "rudder_wake")
#: the two friction corrections, of which one at most applies
_FRICTION = ("friction", "friction_ratio")

_LENGTHS = ("Lpp_m", "Loa_m", "B_m", "T_m", "T_fore_m", "T_aft_m", "xG_m", "D_P_m", "H_R_m",
            "kzz_m", "kyy_m", "GM_m", "KG_m")
_WINDAGE_LENGTHS = ("Loa_m", "sL_m", "sH_m", "perimeter_m")
_WINDAGE_AREAS = ("AF_m2", "AL_m2", "A_SS_m2")


#: the lowest model Reynolds number the friction corrections accept: the ITTC-1957 line
#: is a turbulent-flow line, and a flat plate's boundary layer turns turbulent only near
#: Re_x = 3e5 to 5e5 (Schlichting & Gersten, Boundary-Layer Theory, ch. 15): below 1e5
#: the whole hull is laminar
MIN_MODEL_REYNOLDS = 1e5


def friction_coefficient(speed_mps, length_m, nu):
    """ITTC-1957 model-ship correlation line C_F = 0.075/(log10 Re - 2)^2, Re = U L / nu."""
    return 0.075 / (math.log10(max(speed_mps, 1e-6) * length_m / nu) - 2.0) ** 2


def roughness_allowance(length_m, ks_m=HULL_ROUGHNESS_M):
    """ITTC-1978 roughness allowance dC_F = (105 (k_s/L)^(1/3) - 0.64) 1e-3 (0 if negative)."""
    return max(0.0, (105.0 * (ks_m / length_m) ** (1.0 / 3.0) - 0.64) * 1e-3)


def full_scale_wake(w_model, t, cf_model, cf_ship, form_factor, dcf=0.0):
    """ITTC-1978 full-scale wake fraction from the model's.

    ``w_s = (t + 0.04) + (w_m - t - 0.04) ((1 + k) C_F,s + dC_F) / ((1 + k) C_F,m)``; a
    model wake below the potential part t + 0.04 is returned unchanged (the
    formula would raise it).
    """
    pot = t + 0.04
    if w_model <= pot:
        return float(w_model)
    ratio = (form_factor * cf_ship + dcf) / (form_factor * cf_model)
    return float(pot + (w_model - pot) * ratio)


def parse_corrections(text) -> tuple:
    """Correction names from ``"friction,wake"``, ``"all"`` or ``"none"`` (a list passes through).

    Raises InputError naming an unknown correction.
    """
    if text is None:
        return DEFAULT_CORRECTIONS
    if isinstance(text, str):
        items = [s.strip() for s in text.split(",") if s.strip()]
        if not items:
            raise InputError("--corrections: empty; give names (friction,wake,...), all, or "
                             "none for Froude scaling only")
    else:
        items = [str(s).strip() for s in text]
    if items == ["all"]:
        return DEFAULT_CORRECTIONS
    if items == ["none"] or not items:
        return ()
    unknown = [s for s in items if s not in CORRECTIONS]
    if unknown:
        raise InputError(f"--corrections: unknown correction {', '.join(map(repr, unknown))} "
                         f"(known: {', '.join(CORRECTIONS)}, all, none)")
    if all(f in items for f in _FRICTION):
        raise InputError("--corrections: 'friction' and 'friction_ratio' are two forms of the "
                         "same correction; name one")
    return tuple(k for k in CORRECTIONS if k in items)


def reynolds_conditions(ship, scale, speed_kn, rho_ship=1025.0, ks_m=HULL_ROUGHNESS_M):
    """Friction quantities of the model (``ship``) and of the ship at ``speed_kn`` (full scale).

    Returns a dict: speeds [m/s], Reynolds numbers, C_F of both, 1 + k, S/(L d), dC_F
    (for the hull roughness ``ks_m`` [m]).
    """
    L = ship.L
    B, d = float(ship.particulars["B_m"]), float(ship.particulars["T_m"])
    vol = ship.mass_kg / ship.rho
    CB = float(ship.particulars.get("CB", vol / (L * B * d)))
    nu_m = est.NU_FRESH if ship.rho < 1010.0 else est.NU_SEA
    nu_s = est.NU_FRESH if rho_ship < 1010.0 else est.NU_SEA
    U_s = float(speed_kn) * KNOT
    U_m = U_s / math.sqrt(scale)
    L_s = L * scale
    return {"speed_ship_kn": float(speed_kn), "speed_ship_mps": U_s, "speed_model_mps": U_m,
            "Re_model": U_m * L / nu_m, "Re_ship": U_s * L_s / nu_s,
            "C_F_model": friction_coefficient(U_m, L, nu_m),
            "C_F_ship": friction_coefficient(U_s, L_s, nu_s),
            "form_factor": est.form_factor(L, B, d, CB, vol),
            "S_over_Ld": est.wetted_surface(L, d, vol) / (L * d),
            "dC_F": roughness_allowance(L_s, ks_m), "k_s_m": float(ks_m)}


def scale_effect_corrections(coefficients, cond, corrections) -> tuple[dict, list]:
    """Apply the named corrections to nondimensional MMG coefficients.

    ``cond`` is :func:`reynolds_conditions`' dict; ``corrections`` names, checked by
    :func:`parse_corrections` (an unknown name, or both friction forms, is refused).
    Returns the new coefficients and the record: one dict per correction applied, with
    the coefficient, its value before and after, the formula and its source.
    """
    corrections = parse_corrections(corrections)
    c = dict(coefficients)
    rec = []
    k1, S, dcf = cond["form_factor"], cond["S_over_Ld"], cond["dC_F"]
    cfm, cfs = cond["C_F_model"], cond["C_F_ship"]

    def note(name, key, before, after, **extra):
        what, formula, source = CORRECTIONS[name]
        rec.append({"correction": name, "coefficient": key, "before": float(before),
                    "after": float(after), "formula": formula, "source": source, **extra})

    if "friction" in corrections and "R0" in c:
        old = float(c["R0"])
        c["R0"] = old - k1 * (cfm - cfs) * S
        if c["R0"] <= 0:
            raise InputError(f"coefficients.R0: {old:.5g} is below the model's own viscous "
                             f"resistance (1 + k) C_F S/(L d) = {k1 * cfm * S:.5g} at "
                             f"{cond['speed_model_mps']:.3g} m/s, so the friction correction "
                             f"would make it negative; for an identified R'_0 use "
                             f"'friction_ratio' instead of 'friction'")
        note("friction", "R0", old, c["R0"], delta=-k1 * (cfm - cfs) * S)
    if "friction_ratio" in corrections and "R0" in c:
        old = float(c["R0"])
        c["R0"] = old * cfs / cfm
        note("friction_ratio", "R0", old, c["R0"], ratio=cfs / cfm)
    if "roughness" in corrections and "R0" in c:
        old = float(c["R0"])
        c["R0"] = old + dcf * S
        note("roughness", "R0", old, c["R0"], delta=dcf * S)
    dcf_w = dcf if "roughness" in corrections else 0.0
    have_wake = all(k in c for k in ("wP0", "tP", "epsilon"))
    if have_wake and ("wake" in corrections or "rudder_wake" in corrections):
        wm, t, em = float(c["wP0"]), float(c["tP"]), float(c["epsilon"])
        ws = full_scale_wake(wm, t, cfm, cfs, k1, dcf_w)
        one_wR = em * (1.0 - wm)                     # 1 - w_R of the model
        if "rudder_wake" in corrections:
            one_wR *= (1.0 - ws) / (1.0 - wm)
        w_new = ws if "wake" in corrections else wm
        if "wake" in corrections:
            c["wP0"] = ws
            note("wake", "wP0", wm, ws)
        c["epsilon"] = one_wR / (1.0 - w_new)
        if "rudder_wake" in corrections or c["epsilon"] != em:
            note("rudder_wake" if "rudder_wake" in corrections else "wake", "epsilon", em,
                 c["epsilon"], w_R_before=1.0 - em * (1.0 - wm), w_R_after=1.0 - one_wR)
    return c, rec


def _scaled_windage(windage, lam):
    w = dict(windage)
    for k in _WINDAGE_LENGTHS:
        if k in w:
            w[k] = float(w[k]) * lam
    for k in _WINDAGE_AREAS:
        if k in w:
            w[k] = float(w[k]) * lam ** 2
    return w


def _scaled_waves(waves, lam):
    w = dict(waves)
    for k in ("entrance_length_m", "run_length_m"):
        if k in w:
            w[k] = float(w[k]) * lam
    wl = w.get("waterline")
    if isinstance(wl, dict):
        w["waterline"] = {k: ([float(x) * lam for x in v] if k.endswith("_m") else v)
                          for k, v in wl.items()}
    return w


#: the longest hull [m] a Froude-scaled model may become: the largest ships built are
#: about 460 m between perpendiculars (Seawise Giant 458 m overall)
MAX_SHIP_LPP_M = 500.0


def froude_scale(ship, scale: float, rho_ship: float = 1025.0, corrections=DEFAULT_CORRECTIONS,
                 speed_kn: float | None = None, name: str | None = None, source: str | None = None,
                 ks_m: float = HULL_ROUGHNESS_M):
    """Full-scale ship from a model-scale MMG ship, Froude-scaled by ``scale``.

    Parameters
    ----------
    ship : Ship
        Model-scale ship (model ``mmg``), e.g. an identified ``ship.identified.yaml``.
    scale : float
        Scale factor lambda > 1 (model to ship); must agree with the ship's
        ``particulars.scale`` when it has one.
    rho_ship : float
        Water density of the ship [kg/m^3] (sea water 1025).
    corrections : iterable of str
        Names from :data:`CORRECTIONS` (default: all); ``()`` scales by Froude only.
    speed_kn : float, optional
        Ship speed [kn] at which the Reynolds-number corrections are evaluated
        (default: the scaled design speed, else Fn = 0.12).
    name, source : str, optional
        Name of the new ship; the source file recorded (default ``ship.source``).
    ks_m : float
        Hull roughness of the ship [m] in the roughness allowance (ITTC 1978: 150e-6
        for a new hull).

    Returns
    -------
    Ship
        The scaled ship; ``metadata['scaling']`` records the factor, the source,
        the Reynolds conditions and every correction (coefficient, before,
        after, formula, source).  The input ship is not changed.
    """
    if ship.model != "mmg":
        raise InputError(f"model: Froude scaling with scale-effect corrections is implemented "
                         f"for MMG ships; {ship.model!r} given", source=ship.source)
    if not (isinstance(scale, (int, float)) and math.isfinite(scale) and scale > 1):
        raise InputError(f"--factor: the scale factor must be > 1 (model to full scale), got "
                         f"{scale}")
    declared = ship.particulars.get("scale")
    if declared is not None and float(declared) == 1.0:
        raise InputError("particulars.scale: 1 -- this ship is already full scale",
                         source=ship.source)
    if declared is not None and not math.isclose(float(declared), scale, rel_tol=1e-3):
        raise InputError(f"particulars.scale: the file declares 1:{float(declared):g}, not "
                         f"1:{scale:g} as asked", source=ship.source)
    if ship.L * scale > MAX_SHIP_LPP_M:
        raise InputError(f"--factor: 1:{scale:g} makes this {ship.L:g}-m hull {ship.L * scale:,.0f} m "
                         f"long (no ship is longer than {MAX_SHIP_LPP_M:g} m): is it already full "
                         f"scale? (a model's file can declare its scale, particulars.scale: N)",
                         source=ship.source)
    lo, hi = WATER_DENSITY
    if not (isinstance(rho_ship, (int, float)) and lo <= rho_ship <= hi):
        raise InputError(f"--rho: water density must be in [{lo:g}, {hi:g}] kg/m^3 "
                         f"(fresh 998, sea 1025), got {rho_ship}")
    corrections = parse_corrections(corrections)
    lam = float(scale)
    sq = math.sqrt(lam)
    if speed_kn is None:
        v = ship.particulars.get("design_speed_kn")
        speed_kn = float(v) * sq if v else 0.12 * math.sqrt(9.81 * ship.L * lam) / KNOT
    if not (isinstance(speed_kn, (int, float)) and math.isfinite(speed_kn) and speed_kn > 0):
        raise InputError(f"--speed-kn: must be > 0, got {speed_kn}")

    p_model = ship.particulars
    p = dict(p_model)
    rho_m = ship.rho
    for k in _LENGTHS:
        if k in p:
            p[k] = float(p[k]) * lam
    if "A_R_m2" in p:
        p["A_R_m2"] = float(p["A_R_m2"]) * lam ** 2
    if "displacement_m3" in p:
        p["displacement_m3"] = float(p["displacement_m3"]) * lam ** 3
    if "mass_kg" in p:
        p["mass_kg"] = float(p["mass_kg"]) * lam ** 3 * rho_ship / rho_m
    if "design_speed_kn" in p:
        p["design_speed_kn"] = float(p["design_speed_kn"]) * sq
    if "nominal_rpm" in p:
        p["nominal_rpm"] = float(p["nominal_rpm"]) / sq
    p["rho_kgpm3"] = float(rho_ship)
    p["scale"] = 1.0
    rudder = dict(ship.rudder)
    rudder["rate_degps"] = float(rudder["rate_degps"]) / sq
    if "time_constant_s" in rudder:
        rudder["time_constant_s"] = float(rudder["time_constant_s"]) * sq
    prop = dict(ship.propulsion or {})
    if "max_rpm" in prop:
        prop["max_rpm"] = float(prop["max_rpm"]) / sq
    if "time_constant_s" in prop:
        prop["time_constant_s"] = float(prop["time_constant_s"]) * sq

    cond = reynolds_conditions(ship, lam, speed_kn, rho_ship, ks_m)
    if cond["Re_model"] < MIN_MODEL_REYNOLDS:
        raise InputError(f"--speed-kn: at {speed_kn:g} kn (full scale) the model runs at "
                         f"{cond['speed_model_mps']:.3g} m/s, Reynolds number "
                         f"{cond['Re_model']:.3g}, below {MIN_MODEL_REYNOLDS:.0e}: the flow "
                         f"is laminar and the ITTC-1957 line does not hold; give the trial's "
                         f"full-scale approach speed", source=ship.source)
    coefficients, pre = dict(ship.coefficients), []
    if any(f in corrections for f in _FRICTION) and "R0" in ship.estimated and "R0" in coefficients:
        # an R'_0 the loader estimated (at the design speed) is re-estimated at the model
        # speed the friction correction refers to, by the same formula
        old = float(coefficients["R0"])
        coefficients["R0"] = est.resistance_coefficient(
            ship.L, float(p_model["B_m"]), float(p_model["T_m"]),
            float(p_model.get("CB", ship.mass_kg / ship.rho / (ship.L * float(p_model["B_m"])
                                                                * float(p_model["T_m"])))),
            ship.mass_kg / ship.rho, cond["speed_model_mps"],
            est.NU_FRESH if rho_m < 1010.0 else est.NU_SEA)
        pre.append({"correction": next(f for f in _FRICTION if f in corrections),
                    "coefficient": "R0", "before": old,
                    "after": float(coefficients["R0"]),
                    "formula": "R'_0 estimated from the particulars at the model speed "
                               "(1 + k) C_F,m S/(L d) instead of at the design speed",
                    "source": "shipman.physics.estimation.resistance_coefficient"})
    coefficients, record = scale_effect_corrections(coefficients, cond, corrections)
    record = pre + record
    meta = dict(ship.metadata)
    meta.pop("froude_scaled", None)
    meta["scaling"] = {
        "factor": lam,
        "source": source if source is not None else (ship.source or ship.name),
        "from_ship": ship.name,
        "rho_model_kgpm3": float(rho_m), "rho_ship_kgpm3": float(rho_ship),
        "corrections_asked": list(corrections),
        "reynolds": {k: float(v) for k, v in cond.items()},
        "corrections": record,
        "not_corrected": "rudder lift gradient f_alpha, flow straightening gamma_R and l'_R, "
                         "hull derivatives (no general scaling law)",
    }
    return replace(ship, name=name or f"{ship.name} (Froude-scaled 1:{lam:g})", particulars=p,
                   coefficients=coefficients, rudder=rudder, propulsion=prop,
                   windage=_scaled_windage(ship.windage or {}, lam),
                   waves=_scaled_waves(ship.waves or {}, lam), metadata=meta, source=None)
