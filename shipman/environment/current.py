"""Current: uniform in space, constant or varying in time.

Model (Fossen 2021, §10.3): the current is irrotational and
uniform, with earth-frame velocity ``Vc = (vx, vy) = V (cos set, sin set)``
[m/s] (x north, y east; *set* = the direction it flows towards, clockwise from
north).  The hydrodynamics see only the velocity through the water
``nu_r = (u, v)``, which is what the state holds; the kinematics add the
current::

    dx/dt = u cos psi - v sin psi + vx,   dy/dt = u sin psi + v cos psi + vy.

When the current varies in time, the engine (:func:`shipman.engine.simulate`)
takes the model's accelerations as those of the ground velocity, so the
water-relative velocity gains ``-R(psi)^T dVc/dt``: ``du/dt -= ax cos psi + ay
sin psi``, ``dv/dt -= -ax sin psi + ay cos psi``, with ``(ax, ay)`` from
:meth:`acceleration`.  (That is Fossen's unsteady-current form with the added
mass share and the stream's pressure-gradient force neglected; for a current
driven by a surface slope the pressure-gradient force on the displaced water
would largely cancel the term.  Tidal accelerations are ~1e-4 m/s^2.)  For a
constant current the track is the still-water track translated by ``Vc t``
(tested to integration accuracy).

Three effects:

:class:`Current` (``current``)
    constant; parameters ``speed_mps``, ``set_deg`` (scalars or per-member arrays).
:class:`TableCurrent` (``current_table``)
    a table of time [s], speed [m/s], set [deg], interpolated linearly in speed
    and in set (along the shorter arc between consecutive sets); before the
    first and after the last row the end values hold.  Parameters ``scale``
    (multiplies the speed) and ``set_offset_deg`` (rotates the set).
:class:`TidalCurrent` (``tidal_current``)
    rectilinear tidal stream ``V(t) = mean_mps + speed_mps cos(2 pi (t -
    peak_s) / period_s)`` flowing towards ``set_deg`` (negative V flows the
    other way: the ebb).  Default period: the M2 tide, 12.42 h.
:class:`LinearCurrent` (``linear_current``)
    north and east components linear in time from ``(speed_start_mps,
    set_start_deg)`` at t = 0 to ``(speed_end_mps, set_end_deg)`` at
    ``duration_s`` (held outside): over the hour of a trial a tidal stream
    turns and grows about so (the diagnosis fits it per trial).
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

from ..errors import InputError
from ..units import KNOT
from ..validation import check_keys, get_number, is_number, number_list
from .effect import Effect, GridCurrent, register_effect
from .grammar import speed_at, speed_within

M2_PERIOD_S = 12.4206012 * 3600.0

#: [m/s] the fastest current a flag or a mapping may declare.  The fastest tidal streams
#: known run at about 11 m/s (Saltstraumen, Norway, up to about 20 kn), the ocean's
#: currents far slower (the Gulf Stream's core about 2.5 m/s): a speed beyond this is a
#: unit slip (cm/s, km/h), not a sea a ship manoeuvres in
MAX_CURRENT_MPS = 12.0
_FASTEST = "the fastest tidal streams known (about 11 m/s)"


# ---------------------------------------------------------------------------
# pure functions
# ---------------------------------------------------------------------------

def current_components(speed_mps, set_rad):
    """Earth-frame current ``(vx_north, vy_east)`` [m/s] from speed [m/s] and set [rad]."""
    speed = np.asarray(speed_mps, dtype=float)
    s = np.asarray(set_rad, dtype=float)
    return speed * np.cos(s), speed * np.sin(s)


def unwrap_sets(set_rad):
    """Sets [rad] unwrapped so that consecutive values differ by at most pi."""
    return np.unwrap(np.asarray(set_rad, dtype=float))


def table_state(t, times, speeds, sets_unwrapped):
    """Speed, set and their time derivatives from a table at time ``t``.

    Linear interpolation between rows, end values held outside the table.

    Returns
    -------
    speed [m/s], set [rad], dspeed/dt [m/s^2], dset/dt [rad/s]
    """
    t = float(t)
    times = np.asarray(times, dtype=float)
    speed = float(np.interp(t, times, speeds))
    sset = float(np.interp(t, times, sets_unwrapped))
    if times.size < 2 or t < times[0] or t >= times[-1]:
        return speed, sset, 0.0, 0.0
    i = int(np.searchsorted(times, t, side="right")) - 1
    dt = times[i + 1] - times[i]
    return (speed, sset, (speeds[i + 1] - speeds[i]) / dt,
            (sets_unwrapped[i + 1] - sets_unwrapped[i]) / dt)


def tidal_speed(t, speed_mps, period_s, peak_s, mean_mps):
    """Rectilinear tidal stream speed [m/s] along the flood set and its rate [m/s^2]."""
    w = 2.0 * np.pi / np.asarray(period_s, dtype=float)
    ph = w * (t - np.asarray(peak_s, dtype=float))
    amp = np.asarray(speed_mps, dtype=float)
    return np.asarray(mean_mps, dtype=float) + amp * np.cos(ph), -amp * w * np.sin(ph)


def _bcast(a, B):
    a = np.asarray(a, dtype=float)
    if a.ndim == 0 or B is None:
        return a if a.ndim else float(a)
    return np.broadcast_to(a, (B,))


# ---------------------------------------------------------------------------
# effects
# ---------------------------------------------------------------------------

@register_effect
class Current(Effect):
    """Uniform constant current: ``speed_mps`` [m/s] towards ``set_deg`` [deg]."""

    name = "current"
    parameter_names = ("speed_mps", "set_deg")
    provides_current = True
    varies = False

    def __init__(self, speed_mps=0.0, set_deg=0.0):
        super().__init__(speed_mps=speed_mps, set_deg=set_deg)

    @classmethod
    def from_components(cls, vx, vy) -> "Current":
        """From its north and east components [m/s] (arrays: one per member)."""
        return cls(np.hypot(vx, vy), np.degrees(np.arctan2(vy, vx)) % 360.0)

    def velocity(self, t, B=None):
        vx, vy = current_components(self.params["speed_mps"], np.radians(self.params["set_deg"]))
        return _bcast(vx, B), _bcast(vy, B)

    def prepare(self, times, B):
        vx, vy = self.velocity(0.0, B)
        return GridCurrent(self, times, B, vx, vy, constant=True)

    def mirrored(self):
        return self.with_params(set_deg=np.mod(-np.asarray(self.params["set_deg"]), 360.0))

    def to_dict(self):
        d = super().to_dict()
        d["convention"] = "set = direction the current flows towards, clockwise from north"
        return d

    def describe(self):
        p = self.params
        if np.ndim(p["speed_mps"]) or np.ndim(p["set_deg"]):
            return "current (per-member speed and set)"
        return f"current {p['speed_mps']:.2f} m/s towards {p['set_deg'] % 360:03.0f} deg"

    @classmethod
    def from_config(cls, config, path):
        if isinstance(config, str):
            return parse_current_text(config, path)
        if not isinstance(config, Mapping):
            raise InputError(f"{path}: expected a mapping (speed_mps:, set_deg:) or text SPEED@SET")
        if "table" in config:
            return TableCurrent.from_config(config, path)
        if config.get("type") == "tidal" or "period_s" in config:
            return TidalCurrent.from_config(config, path)
        problems: list[str] = []
        check_keys(config, ("speed_mps", "speed_kn", "set_deg", "type"), path, problems)
        if "speed_mps" in config and "speed_kn" in config:
            problems.append(f"{path}: give speed_mps or speed_kn, not both")
        speed = get_number(config, "speed_kn", path, problems, lo=0.0, required=False)
        speed = speed * KNOT if speed is not None else \
            get_number(config, "speed_mps", path, problems, lo=0.0)
        speed = speed_within(speed, MAX_CURRENT_MPS, _FASTEST,
                             f"{path}.{'speed_kn' if 'speed_kn' in config else 'speed_mps'}",
                             problems)
        sset = get_number(config, "set_deg", path, problems, lo=0.0, hi=360.0)
        if config.get("type") not in (None, "uniform", "constant"):
            problems.append(f"{path}.type: unknown current type {config.get('type')!r} "
                            "(uniform, tidal; or give table:)")
        if problems:
            raise InputError(problems=problems)
        return cls(speed_mps=speed, set_deg=sset)

    @classmethod
    def from_flag(cls, text, flag):
        return parse_current_text(text, flag)


@register_effect
class TableCurrent(Effect):
    """Current from a table of time [s], speed [m/s], set [deg] (module docstring)."""

    name = "current_table"
    parameter_names = ("scale", "set_offset_deg")
    provides_current = True
    varies = True

    def __init__(self, time_s, speed_mps, set_deg, scale=1.0, set_offset_deg=0.0):
        super().__init__(scale=scale, set_offset_deg=set_offset_deg)
        t = np.asarray(time_s, dtype=float)
        s = np.asarray(speed_mps, dtype=float)
        d = np.asarray(set_deg, dtype=float)
        if not (t.ndim == s.ndim == d.ndim == 1 and t.size == s.size == d.size and t.size >= 1):
            raise InputError("current table: time_s, speed_mps and set_deg must be lists of "
                             "equal length")
        if t.size > 1 and np.any(np.diff(t) <= 0):
            raise InputError("current table: time_s must be strictly increasing")
        self.time_s, self.speed_mps, self.set_deg = t, s, d
        self._sets = unwrap_sets(np.radians(d))

    def _state(self, t):
        return table_state(t, self.time_s, self.speed_mps, self._sets)

    def velocity(self, t, B=None):
        V, th, _, _ = self._state(t)
        k = self.params["scale"]
        th = th + np.radians(self.params["set_offset_deg"])
        return _bcast(k * V * np.cos(th), B), _bcast(k * V * np.sin(th), B)

    def acceleration(self, t, B=None):
        V, th, dV, dth = self._state(t)
        k = self.params["scale"]
        th = th + np.radians(self.params["set_offset_deg"])
        ax = k * (dV * np.cos(th) - V * np.sin(th) * dth)
        ay = k * (dV * np.sin(th) + V * np.cos(th) * dth)
        return _bcast(ax, B), _bcast(ay, B)

    def mirrored(self):
        new = TableCurrent(self.time_s, self.speed_mps, np.mod(-self.set_deg, 360.0))
        return new.with_params(scale=self.params["scale"],
                               set_offset_deg=-np.asarray(self.params["set_offset_deg"]))

    def to_dict(self):
        d = super().to_dict()
        d.update(time_s=self.time_s.tolist(), speed_mps=self.speed_mps.tolist(),
                 set_deg=self.set_deg.tolist(),
                 interpolation="linear in speed and set (shorter arc); ends held")
        return d

    def describe(self):
        return (f"current from a table of {self.time_s.size} rows "
                f"({self.speed_mps.min():.2f}-{self.speed_mps.max():.2f} m/s)")

    @classmethod
    def from_config(cls, config, path):
        problems: list[str] = []
        check_keys(config, ("table", "scale", "set_offset_deg", "type"), path, problems)
        tab = config.get("table")
        tpath = f"{path}.table"
        if isinstance(tab, Mapping):
            check_keys(tab, ("time_s", "speed_mps", "set_deg"), tpath, problems)
            t = number_list(tab, "time_s", tpath, problems)
            s = number_list(tab, "speed_mps", tpath, problems, lo=0.0)
            d = number_list(tab, "set_deg", tpath, problems, lo=0.0, hi=360.0)
        elif isinstance(tab, list):
            rows = []
            for i, row in enumerate(tab):
                if (not isinstance(row, (list, tuple)) or len(row) != 3
                        or not all(is_number(v) for v in row)):
                    problems.append(f"{tpath}[{i}]: expected [time_s, speed_mps, set_deg]")
                else:
                    rows.append(row)
            a = np.array(rows, dtype=float).reshape(-1, 3)
            t, s, d = a[:, 0], a[:, 1], a[:, 2]
            if np.any(s < 0):
                problems.append(f"{tpath}: speeds must be >= 0")
            if np.any((d < 0) | (d > 360)):
                problems.append(f"{tpath}: sets must be in [0, 360] deg")
        else:
            problems.append(f"{tpath}: expected {{time_s: [...], speed_mps: [...], set_deg: [...]}} "
                            "or a list of [time_s, speed_mps, set_deg] rows")
            t = s = d = None
        if t is not None and s is not None and d is not None:
            if not (len(t) == len(s) == len(d)) or len(t) == 0:
                problems.append(f"{tpath}: time_s, speed_mps and set_deg must have the same "
                                "(non-zero) length")
            elif np.any(np.diff(t) <= 0):
                problems.append(f"{tpath}.time_s: must be strictly increasing")
        if problems:
            raise InputError(problems=problems)
        eff = cls(t, s, d)
        extra = {k: float(config[k]) for k in ("scale", "set_offset_deg") if k in config}
        return eff.with_params(**extra) if extra else eff


@register_effect
class TidalCurrent(Effect):
    """Rectilinear tidal stream (module docstring)."""

    name = "tidal_current"
    parameter_names = ("speed_mps", "set_deg", "period_s", "peak_s", "mean_mps")
    provides_current = True
    varies = True

    def __init__(self, speed_mps, set_deg, period_s=M2_PERIOD_S, peak_s=0.0, mean_mps=0.0):
        super().__init__(speed_mps=speed_mps, set_deg=set_deg, period_s=period_s,
                         peak_s=peak_s, mean_mps=mean_mps)

    def velocity(self, t, B=None):
        p = self.params
        V, _ = tidal_speed(t, p["speed_mps"], p["period_s"], p["peak_s"], p["mean_mps"])
        vx, vy = current_components(V, np.radians(p["set_deg"]))
        return _bcast(vx, B), _bcast(vy, B)

    def acceleration(self, t, B=None):
        p = self.params
        _, dV = tidal_speed(t, p["speed_mps"], p["period_s"], p["peak_s"], p["mean_mps"])
        ax, ay = current_components(dV, np.radians(p["set_deg"]))
        return _bcast(ax, B), _bcast(ay, B)

    def mirrored(self):
        return self.with_params(set_deg=np.mod(-np.asarray(self.params["set_deg"]), 360.0))

    def describe(self):
        p = self.params
        try:
            return (f"tidal current {float(p['speed_mps']):.2f} m/s amplitude, flood towards "
                    f"{float(p['set_deg']) % 360:03.0f} deg, period {float(p['period_s']) / 3600:.2f} h")
        except TypeError:
            return "tidal current (per-member parameters)"

    @classmethod
    def from_config(cls, config, path):
        problems: list[str] = []
        check_keys(config, ("type", "speed_mps", "set_deg", "period_s", "peak_s", "mean_mps"),
                   path, problems)
        speed = get_number(config, "speed_mps", path, problems, lo=0.0)
        sset = get_number(config, "set_deg", path, problems, lo=0.0, hi=360.0)
        period = get_number(config, "period_s", path, problems, lo=0.0, lo_open=True,
                            required=False)
        peak = get_number(config, "peak_s", path, problems, required=False)
        mean = get_number(config, "mean_mps", path, problems, required=False)
        if problems:
            raise InputError(problems=problems)
        return cls(speed, sset, period_s=M2_PERIOD_S if period is None else period,
                   peak_s=peak or 0.0, mean_mps=mean or 0.0)


def linear_components(t, start, end, duration):
    """Values linear in time from ``start`` at t = 0 to ``end`` at ``duration`` [s],
    held outside; and their rate (zero outside).  Broadcasts (members last)."""
    t = np.asarray(t, dtype=float)
    T = np.asarray(duration, dtype=float)
    f = np.clip(t / T, 0.0, 1.0)
    inside = (t >= 0.0) & (t < T)
    start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    return start + (end - start) * f, np.where(inside, (end - start) / T, 0.0)


@register_effect
class LinearCurrent(Effect):
    """Current whose north/east components change linearly over a trial (module docstring)."""

    name = "linear_current"
    parameter_names = ("speed_start_mps", "set_start_deg", "speed_end_mps", "set_end_deg",
                       "duration_s")
    provides_current = True
    varies = True

    def __init__(self, speed_start_mps, set_start_deg, speed_end_mps, set_end_deg, duration_s):
        super().__init__(speed_start_mps=speed_start_mps, set_start_deg=set_start_deg,
                         speed_end_mps=speed_end_mps, set_end_deg=set_end_deg,
                         duration_s=duration_s)

    @classmethod
    def from_components(cls, vx0, vy0, vx1, vy1, duration_s) -> "LinearCurrent":
        """From the north/east components [m/s] at the start and the end."""
        start, end = Current.from_components(vx0, vy0), Current.from_components(vx1, vy1)
        return cls(start.params["speed_mps"], start.params["set_deg"],
                   end.params["speed_mps"], end.params["set_deg"], duration_s)

    def _ends(self):
        p = self.params
        a = current_components(p["speed_start_mps"], np.radians(p["set_start_deg"]))
        b = current_components(p["speed_end_mps"], np.radians(p["set_end_deg"]))
        return a, b

    def velocity(self, t, B=None):
        (ax, ay), (bx, by) = self._ends()
        vx, _ = linear_components(t, ax, bx, self.params["duration_s"])
        vy, _ = linear_components(t, ay, by, self.params["duration_s"])
        return _bcast(vx, B), _bcast(vy, B)

    def acceleration(self, t, B=None):
        (ax, ay), (bx, by) = self._ends()
        _, dx = linear_components(t, ax, bx, self.params["duration_s"])
        _, dy = linear_components(t, ay, by, self.params["duration_s"])
        return _bcast(dx, B), _bcast(dy, B)

    def prepare(self, times, B):
        (ax, ay), (bx, by) = self._ends()
        T = self.params["duration_s"]
        tt = np.asarray(times, dtype=float)[:, None]
        cols = [np.broadcast_to(np.atleast_1d(v), (B,)) for v in (ax, ay, bx, by, T)]
        vx, dx = linear_components(tt, cols[0], cols[2], cols[4])
        vy, dy = linear_components(tt, cols[1], cols[3], cols[4])
        return GridCurrent(self, times, B, vx, vy, dx, dy)

    def mirrored(self):
        p = self.params
        return self.with_params(set_start_deg=np.mod(-np.asarray(p["set_start_deg"]), 360.0),
                                set_end_deg=np.mod(-np.asarray(p["set_end_deg"]), 360.0))

    def describe(self):
        p = self.params
        if any(np.ndim(v) for v in p.values()):
            return "current changing linearly in time (per member)"
        return (f"current from {p['speed_start_mps']:.2f} m/s towards {p['set_start_deg'] % 360:03.0f} "
                f"deg to {p['speed_end_mps']:.2f} m/s towards {p['set_end_deg'] % 360:03.0f} deg "
                f"over {p['duration_s']:.0f} s")

    @classmethod
    def from_config(cls, config, path):
        if not isinstance(config, Mapping):
            raise InputError(f"{path}: expected a mapping (speed_start_mps:, set_start_deg:, "
                             "speed_end_mps:, set_end_deg:, duration_s:)")
        problems: list[str] = []
        check_keys(config, cls.parameter_names, path, problems)
        vals = {k: get_number(config, k, path, problems, lo=0.0,
                              hi=360.0 if k.endswith("_deg") else None)
                for k in cls.parameter_names}
        if vals.get("duration_s") is not None and not vals["duration_s"] > 0:
            problems.append(f"{path}.duration_s: must be > 0 s")
        if problems:
            raise InputError(problems=problems)
        return cls(**vals)


def parse_current_text(text: str, flag: str = "--current"):
    """``SPEED[UNIT]@SET`` -> :class:`~shipman.environment.current.Current`."""
    if isinstance(text, str) and "," in text:
        raise InputError(f"{flag}: takes no options, expected SPEED@SET (e.g. 0.5@070), got {text!r}")
    speed, sset = speed_at(text, flag, "SET", "0.5@070 (0.5 m/s towards 070 deg)",
                           limit=MAX_CURRENT_MPS, why=_FASTEST)
    return Current(speed_mps=speed, set_deg=sset)
