"""The trial CSV contract: canonical channel names, their units, and the :class:`Trial`.

A trial log is a CSV table with one row per sample.  Whatever its layout, the
reader (:mod:`.read`) maps it onto these canonical columns in contract units and
returns a :class:`Trial` in SI units; the writer (:mod:`.write`) writes exactly
this table.

Contract columns (canonical names, contract units)
--------------------------------------------------
Required:

* ``time_s`` [s]; strictly increasing.
* position: ``x_m``, ``y_m`` [m] (north, east in a local frame) **or**
  ``lat_deg``, ``lon_deg`` [deg] (WGS84; converted exactly to a local tangent
  plane NED at the first fix, see :mod:`shipman.io.geodesy`).
* ``heading_deg`` [deg], gyro heading, clockwise from north.
* ``rudder_deg`` [deg], **positive turns the ship to starboard** (heading increases).
* ``rpm`` [rev/min] or ``rps`` [rev/s], propeller speed.

Optional: ``u_mps``, ``v_mps`` [m/s] (body surge, sway positive to starboard),
``r_degps`` [deg/s] (yaw rate, positive bow to starboard), ``sog_mps``,
``cog_deg``, ``stw_mps``, ``wind_speed_mps``, ``wind_from_deg`` (true wind, the
direction it comes *from*, clockwise from north), ``wind_rel_speed_mps``,
``wind_rel_deg`` (relative wind angle it comes from: 0 = on the bow, positive
to starboard), ``depth_m``.  Other columns are kept (``Trial.extra``), listed in
``meta['ignored_columns']`` (with the trial in ``summary.json``); one whose name is a
contract column's without its unit (``sog``) is named in a warning.

Row numbers in messages are the line numbers a spreadsheet shows: the header is
line 1 (or ``skip_rows + 1``), the first data row line 2 (:func:`rows_text`).
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field, replace

import numpy as np
import pandas as pd

from ...errors import InputError
from ...units import KNOT
from ...validation import check_number

#: canonical column -> (quantity kind, contract unit, description)
CANONICAL: dict[str, tuple[str, str, str]] = {
    "time_s": ("time", "s", "time [s]"),
    "x_m": ("length", "m", "north position in a local frame [m]"),
    "y_m": ("length", "m", "east position in a local frame [m]"),
    "lat_deg": ("geo", "deg", "WGS84 latitude [deg]"),
    "lon_deg": ("geo", "deg", "WGS84 longitude [deg]"),
    "heading_deg": ("angle", "deg", "gyro heading, clockwise from north [deg]"),
    "rudder_deg": ("angle", "deg", "rudder angle, positive turns to starboard [deg]"),
    "rpm": ("revs", "rpm", "propeller speed [rev/min]"),
    "rps": ("revs", "rps", "propeller speed [rev/s]"),
    "u_mps": ("speed", "m/s", "surge velocity [m/s]"),
    "v_mps": ("speed", "m/s", "sway velocity, positive to starboard [m/s]"),
    "r_degps": ("rate", "deg/s", "yaw rate, positive bow to starboard [deg/s]"),
    "sog_mps": ("speed", "m/s", "speed over ground [m/s]"),
    "cog_deg": ("angle", "deg", "course over ground, clockwise from north [deg]"),
    "stw_mps": ("speed", "m/s", "speed through water [m/s]"),
    "wind_speed_mps": ("speed", "m/s", "true wind speed [m/s]"),
    "wind_from_deg": ("angle", "deg", "true wind direction (from), clockwise from north [deg]"),
    "wind_rel_speed_mps": ("speed", "m/s", "relative (apparent) wind speed [m/s]"),
    "wind_rel_deg": ("angle", "deg", "relative wind angle (from): 0 on the bow, + starboard [deg]"),
    "depth_m": ("length", "m", "water depth [m]"),
}
REQUIRED = ("time_s", "heading_deg", "rudder_deg")   # plus a position pair and rpm|rps
OPTIONAL = ("u_mps", "v_mps", "r_degps", "sog_mps", "cog_deg", "stw_mps", "wind_speed_mps",
            "wind_from_deg", "wind_rel_speed_mps", "wind_rel_deg", "depth_m")
#: optional canonical column -> key in Trial.channels (SI)
CHANNEL_KEY = {"u_mps": "u", "v_mps": "v", "r_degps": "r", "sog_mps": "sog", "cog_deg": "cog",
               "stw_mps": "stw", "wind_speed_mps": "wind_speed", "wind_from_deg": "wind_from",
               "wind_rel_speed_mps": "wind_rel_speed", "wind_rel_deg": "wind_rel_angle",
               "depth_m": "depth"}
FRAMES = {"wind_from_deg": ("from", "to"), "wind_rel_deg": ("from", "to")}

#: kind -> {unit: factor to the contract unit of that kind}
UNITS: dict[str, dict[str, float]] = {
    "time": {"s": 1.0, "ms": 1e-3, "min": 60.0, "h": 3600.0, "d": 86400.0,
             "datetime": float("nan")},
    "length": {"m": 1.0, "km": 1000.0, "cm": 0.01, "ft": 0.3048},
    "geo": {"deg": 1.0, "rad": 180.0 / math.pi},
    "angle": {"deg": 1.0, "rad": 180.0 / math.pi},
    "speed": {"m/s": 1.0, "kn": KNOT, "km/h": 1.0 / 3.6, "cm/s": 0.01},
    "rate": {"deg/s": 1.0, "rad/s": 180.0 / math.pi, "deg/min": 1.0 / 60.0},
    "revs": {"rps": 1.0, "rpm": 1.0 / 60.0},   # factor to rev/s
}
UNIT_SYNONYMS = {
    "sec": "s", "second": "s", "seconds": "s", "millisecond": "ms", "milliseconds": "ms",
    "minute": "min", "minutes": "min", "hour": "h", "hours": "h", "day": "d", "days": "d",
    "iso": "datetime",
    "timestamp": "datetime", "meter": "m", "meters": "m", "metre": "m", "metres": "m",
    "feet": "ft", "foot": "ft", "degree": "deg", "degrees": "deg", "°": "deg",
    "radian": "rad", "radians": "rad", "mps": "m/s", "m s-1": "m/s", "m/sec": "m/s",
    "knot": "kn", "knots": "kn", "kt": "kn", "kts": "kn", "kph": "km/h", "kmh": "km/h",
    "rev/s": "rps", "1/s": "rps", "hz": "rps", "rev/min": "rpm", "r/min": "rpm",
    "deg/sec": "deg/s", "°/s": "deg/s", "degps": "deg/s", "rad/sec": "rad/s", "radps": "rad/s",
    "deg/minute": "deg/min", "°/min": "deg/min",
}
NA_TOKENS = {"", "nan", "na", "n/a", "#n/a", "null", "none", "-", "--"}


def norm_unit(unit: str) -> str:
    """A unit as written in a column map -> its name in :data:`UNITS` (synonyms and
    case resolved); an unknown unit comes back as written, stripped."""
    u = str(unit).strip()
    low = u.lower()
    return UNIT_SYNONYMS.get(low, low if low in {x for d in UNITS.values() for x in d} else u)


def segment_length(segment_s) -> float | None:
    """The ``segment_s`` [s] of a fit or a replay checked: None (the whole log, no
    segments) or a finite number > 0, as a float.  Raises InputError (a ValueError)
    for anything else, 0 included, by the rule the command line checks ``--segment``
    with (kind ``positive``, :func:`shipman.study.config.check_value`)."""
    if segment_s is None:
        return None
    problems: list[str] = []
    length = check_number("segment_s", segment_s, problems, lo=0.0, lo_open=True,
                          expected="a window length in seconds")
    if length is None:
        raise InputError(f"{problems[0]} (None: no segments, the whole log)")
    return length


@dataclass(frozen=True)
class Trial:
    """A validated trial log in SI units.

    Attributes
    ----------
    name : str
        File stem.
    path : str
        The file read.
    time : ndarray
        [s], strictly increasing, starting wherever the log starts.
    x, y : ndarray
        [m] position in the local NED frame (north, east).
    psi : ndarray
        [rad] heading, unwrapped; ``psi[0]`` in [0, 2π).
    delta : ndarray
        [rad] rudder angle, positive turns to starboard.
    n : ndarray
        [rev/s] propeller speed.
    channels : dict
        Optional channels present in the log, SI: ``'u', 'v'`` [m/s], ``'r'``
        [rad/s], ``'sog', 'stw'`` [m/s], ``'cog'`` [rad, 0..2π], ``'wind_speed'``
        [m/s], ``'wind_from'`` [rad, 0..2π], ``'wind_rel_speed'`` [m/s],
        ``'wind_rel_angle'`` [rad, -π..π], ``'depth'`` [m].  NaN where not logged.
    meta : dict
        What the reader found out (JSON-serialisable); keys listed in
        :mod:`shipman.io.trial.read`.
    extra : dict
        Unmapped columns, as numbers where they parse, else as text.
    """

    name: str
    path: str
    time: np.ndarray
    x: np.ndarray
    y: np.ndarray
    psi: np.ndarray
    delta: np.ndarray
    n: np.ndarray
    channels: dict = field(default_factory=dict)
    meta: dict = field(default_factory=dict)
    extra: dict = field(default_factory=dict)

    def __post_init__(self):
        m = len(self.time)
        for key in ("x", "y", "psi", "delta", "n"):
            if len(getattr(self, key)) != m:
                raise ValueError(f"Trial.{key} has {len(getattr(self, key))} samples, time has {m}")
        for key, arr in self.channels.items():
            if len(arr) != m:
                raise ValueError(f"Trial.channels[{key!r}] has {len(arr)} samples, time has {m}")

    def __len__(self) -> int:
        return len(self.time)

    @property
    def dt(self) -> float:
        """Median sampling interval [s]."""
        return float(np.median(np.diff(self.time))) if len(self.time) > 1 else float("nan")

    def to_frame(self) -> pd.DataFrame:
        """The canonical contract table in contract units.

        Columns ``time_s, x_m, y_m, heading_deg`` (wrapped to [0, 360)),
        ``rudder_deg, rpm`` and the optional channels present (``u_mps``,
        ``r_degps``, ``wind_from_deg`` ...).  Reading the written table back
        gives the same trial (heading is unwrapped again).
        """
        data = {
            "time_s": np.asarray(self.time, float),
            "x_m": np.asarray(self.x, float),
            "y_m": np.asarray(self.y, float),
            "heading_deg": np.mod(np.degrees(self.psi), 360.0),
            "rudder_deg": np.degrees(self.delta),
            "rpm": np.asarray(self.n, float) * 60.0,
        }
        for canon in OPTIONAL:
            key = CHANNEL_KEY[canon]
            if key in self.channels:
                data[canon] = _si_to_contract(canon, np.asarray(self.channels[key], float))
        return pd.DataFrame(data)

    def windows(self, length_s: float, min_samples: int = 10,
                every_s: float | None = None) -> list["Trial"]:
        """The log cut into windows of ``length_s`` [s] starting every ``every_s`` [s]
        (default ``length_s``: back to back) from its first sample, each named
        ``<name>@<start>s`` (start from the log's first sample) with
        ``meta['segment_of']`` its log's name; a window of fewer than
        ``min_samples`` samples (the tail) is left out.  Raises InputError for a
        length that is not positive or that leaves no window."""
        if segment_length(length_s) is None:
            raise InputError("segment_s: a window length in seconds is needed, got None")
        step = float(length_s if every_s is None else every_s)
        if not step > 0:
            raise InputError(f"window step must be > 0 s, got {every_s}")
        out = []
        for a in np.arange(self.time[0], self.time[-1], step):
            b = a + float(length_s)
            if (self.time <= b).sum() - (self.time < a).sum() < min_samples:
                continue
            w = self.slice(a, b)
            w.meta["segment_of"] = self.name
            out.append(replace(w, name=f"{self.name}@{a - self.time[0]:.0f}s"))
        if not out:
            raise InputError(f"--segment {length_s:g}: no window of {min_samples} samples in "
                             f"the {self.time[-1] - self.time[0]:g}-s log; choose a longer one",
                             source=self.path)
        return out

    def slice(self, t0=None, t1=None) -> "Trial":
        """The samples with ``t0 <= time <= t1`` [s] (either end may be None).

        Times are kept (not shifted to zero).  Raises InputError if fewer than two
        samples remain.
        """
        lo = -np.inf if t0 is None else float(t0)
        hi = np.inf if t1 is None else float(t1)
        mask = (self.time >= lo) & (self.time <= hi)
        if mask.sum() < 2:
            raise InputError(
                f"time window [{t0}, {t1}] s keeps {int(mask.sum())} sample(s); the log covers "
                f"{self.time[0]:g} to {self.time[-1]:g} s - choose a window inside it",
                source=self.path)
        meta = copy.deepcopy(self.meta)
        tt = self.time[mask]
        bounds = [None if b is None else float(b) for b in (t0, t1)]
        meta.update({"slice": bounds,
                     "n_samples": int(mask.sum()), "t_start_s": float(tt[0]),
                     "t_end_s": float(tt[-1]), "duration_s": float(tt[-1] - tt[0])})
        for key in ("gaps", "position_jumps", "heading_jumps"):
            if key in meta:
                meta[key] = [g for g in meta[key] if lo <= g.get("t_s", lo) <= hi]
        return Trial(name=self.name, path=self.path, time=tt.copy(), x=self.x[mask].copy(),
                     y=self.y[mask].copy(), psi=self.psi[mask].copy(),
                     delta=self.delta[mask].copy(), n=self.n[mask].copy(),
                     channels={k: v[mask].copy() for k, v in self.channels.items()},
                     meta=meta, extra={k: v[mask].copy() for k, v in self.extra.items()})


def contract_to_si(canon: str, v: np.ndarray) -> np.ndarray:
    """An optional channel from contract units to SI (:attr:`Trial.channels`): angles
    to rad (``cog``, ``wind_from`` in [0, 2π), ``wind_rel_angle`` in (-π, π]),
    yaw rate to rad/s, the rest as float."""
    if canon in ("cog_deg", "wind_from_deg"):
        return np.mod(np.radians(v), 2 * np.pi)
    if canon == "wind_rel_deg":
        return np.pi - np.mod(np.pi - np.radians(v), 2 * np.pi)    # (-π, π]
    if canon == "r_degps":
        return np.radians(v)
    return v.astype(float)


def _si_to_contract(canon: str, v: np.ndarray) -> np.ndarray:
    """The inverse of :func:`contract_to_si` (angles wrapped to [0, 360) where they were)."""
    if canon in ("cog_deg", "wind_from_deg"):
        return np.mod(np.degrees(v), 360.0)
    if canon == "wind_rel_deg":
        return np.degrees(v)
    if canon == "r_degps":
        return np.degrees(v)
    return v


def rows_text(rows, limit: int = 5) -> str:
    """``'row 5'``, ``'rows 5, 9, 12 and 3 more'``: the rows a message names."""
    rows = list(rows)
    head = ", ".join(str(r) for r in rows[:limit])
    more = f" and {len(rows) - limit} more" if len(rows) > limit else ""
    return f"row{'s' if len(rows) > 1 else ''} {head}{more}"
