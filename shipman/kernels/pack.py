"""What the compiled replay kernel supports, and its inputs as plain arrays.

Pure NumPy (no numba): the support check runs on every replay, also without
the ``fast`` extra.  Packing starts from the very objects the NumPy engine
uses (the model's :meth:`~shipman.models.base.Model.prepare` output, the
effects' prepared grids), so both paths see the same numbers.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

from ..environment import GridCurrent
from ..environment.current import Current, TableCurrent, TidalCurrent
from ..environment.steady_force import SteadyForce
from ..environment.wind import MemberWind, RelativeWindSeries, Wind, WindSeries
from ..errors import InputError
from ..models.mmg import MMG
from ..models.vbg_tanker import VBGTanker
from ..physics import hull
from . import layout

#: current effects whose prepared form is a :class:`~shipman.environment.GridCurrent`
CURRENT_EFFECTS = (Current, TableCurrent, TidalCurrent)
#: wind effects the kernel evaluates (Blendermann coefficients only)
WIND_EFFECTS = (Wind, WindSeries, RelativeWindSeries, MemberWind)


def model_code(model, params: Mapping) -> int | None:
    """The kernel's code for ``model`` with these parameters, or None (unsupported).

    Supported: the Van Berlekom & Goddard tanker, and the MMG standard method
    with every form at its default (``shipman.models.mmg`` module docstring);
    not subclasses such as ``mmg4``.
    """
    if type(model) is VBGTanker:
        return layout.TANKER
    if type(model) is MMG:
        for topic, variants in model.forms.items():
            if params.get(f"form_{topic}", next(iter(variants))) != next(iter(variants)):
                return None
        return layout.MMG
    return None


def environment_supported(environment) -> bool:
    """True when every current and force effect of ``environment`` is one the kernel has."""
    if environment is None:
        return True
    for e in environment.effects:
        if e.provides_current and type(e) not in CURRENT_EFFECTS:
            return False
        if e.provides_forces:
            if type(e) is SteadyForce:
                continue
            if type(e) not in WIND_EFFECTS or not e.bound or e.windage is None:
                return False
            if e.windage.coefficients != "blendermann":
                return False
    return True


def supported(model, params: Mapping, environment=None) -> bool:
    """True when the compiled kernel can replay this case (else the NumPy engine does)."""
    return model_code(model, params) is not None and environment_supported(environment)


def broadcast_params(P: Mapping, batch: int) -> dict:
    """Per-member parameters as in :func:`shipman.engine.simulate` (``_broadcast_params``)."""
    out = {}
    for k, v in P.items():
        a = np.asarray(v, dtype=float) if not isinstance(v, str) else v
        if isinstance(a, np.ndarray) and a.ndim > 0:
            if a.shape != (batch,):
                raise InputError(f"parameter {k!r} has shape {a.shape}, expected ({batch},)")
        out[k] = a if (isinstance(a, np.ndarray) and a.ndim > 0) else (float(a) if not isinstance(a, str) else a)
    return out


def _column(value, B):
    return np.broadcast_to(np.asarray(value, dtype=float), (B,))


def pack_model(code: int, P: Mapping, B: int, invalid_mask: np.ndarray):
    """Prepared parameters as ``(rows (B, k), matrix C (B, 3, 12), inv_mass (B, 3), grounded (B,))``.

    ``rows`` holds :data:`~shipman.kernels.layout.MMG_COLUMNS` or
    :data:`~shipman.kernels.layout.TANKER_KEYS`; ``C`` and ``inv_mass`` are the
    tanker's (placeholders for MMG); ``grounded`` the MMG members the model
    calls invalid whatever their state (depth at or below the draught).
    """
    if code == layout.TANKER:
        rows = np.stack([_column(P[k], B) for k in layout.TANKER_KEYS], axis=1)
        C = np.ascontiguousarray(np.broadcast_to(P["C"], (B, 3, 12)), dtype=float)
        inv_mass = np.ascontiguousarray(np.broadcast_to(P["inv_mass"], (B, 3)), dtype=float)
        grounded = np.zeros(B, dtype=np.bool_)
    else:
        inertia = P["_inertia"]
        cols = [_column(P.get(k, 1.0) if k == "side_asymmetry" else P[k], B)
                for k in layout.MMG_KEYS]
        cols += [_column(inertia[k], B) for k in layout.MMG_INERTIA_KEYS]
        cols += [_column(getattr(hull, k), B) for k in layout.MMG_HULL_CONSTANTS]
        rows = np.stack(cols, axis=1)
        C = np.zeros((1, 3, 12))
        inv_mass = np.zeros((1, 3))
        grounded = np.ascontiguousarray(invalid_mask, dtype=np.bool_)
    return np.ascontiguousarray(rows), C, inv_mass, grounded


def _grid(a, n_grid, B):
    """A value constant in time, scalar or (B,), as ``(B, n_grid)``."""
    a = np.asarray(a, dtype=float)
    return np.ascontiguousarray(np.broadcast_to(a, (n_grid, B)).T)


def _time_grid(a, n_grid, B):
    """A tabulated series (n_grid,) or (n_grid, B) as ``(B, n_grid)``."""
    a = np.asarray(a, dtype=float)
    if a.ndim == 1:
        a = a[:, None]
    return np.ascontiguousarray(np.broadcast_to(a, (n_grid, B)).T)


def pack_currents(environment, times: np.ndarray, B: int):
    """The summed current on the grid, as :class:`~shipman.environment.PreparedEnvironment`
    sums it: ``(has, varies, vx, vy, ax, ay)`` with ``(B, n_grid)`` arrays.

    Returns None when a prepared current is not a grid (the NumPy engine then runs).
    """
    n = times.size
    vx = np.zeros((B, n))
    vy = np.zeros((B, n))
    ax = np.zeros((B, n))
    ay = np.zeros((B, n))
    currents = [e for e in (environment.effects if environment is not None else ())
                if e.provides_current]
    for e in currents:
        g = e.prepare(times, B)
        if not isinstance(g, GridCurrent):
            return None
        if g.constant:
            vx = vx + _grid(g.vx, n, B)
            vy = vy + _grid(g.vy, n, B)
        else:
            vx = vx + _time_grid(g.vx, n, B)
            vy = vy + _time_grid(g.vy, n, B)
        if e.varies and g.ax is not None:
            ax = ax + _time_grid(g.ax, n, B)
            ay = ay + _time_grid(g.ay, n, B)
    varies = any(e.varies for e in currents)
    return bool(currents), varies, vx, vy, ax, ay


def _windage_row(w):
    return np.array([w.rho_air, w.AF_m2, w.AL_m2, w.Loa_m, w.sL_m, w.sH_m, w.CDt, w.CDl_AF_bow,
                     w.CDl_AF_stern, w.delta, w.kappa], dtype=float)


def _wind_tables(e, times, B):
    """``(speed, from (B, n_grid), apparent loads (B, n_grid, 4) or None, apparent (B,))``
    of a wind effect, from its prepared form (:mod:`shipman.environment.wind`)."""
    n = times.size
    if type(e) is Wind:
        p = e.params
        return (_grid(p["speed_mps"], n, B), _grid(np.radians(p["from_deg"]), n, B), None,
                np.zeros(B, np.bool_))
    prepared = e.prepare(times, B)
    if type(e) is WindSeries:
        return (_time_grid(prepared.speed, n, B), _time_grid(prepared.frm, n, B), None,
                np.zeros(B, np.bool_))
    if type(e) is RelativeWindSeries:
        loads = np.broadcast_to(np.asarray(prepared.loads, float)[:, None, :], (n, B, 4))
        return (np.zeros((B, n)), np.zeros((B, n)),
                np.ascontiguousarray(loads.transpose(1, 0, 2)), np.ones(B, np.bool_))
    apparent = np.asarray(prepared.apparent, np.bool_)
    loads = np.ascontiguousarray(np.asarray(prepared.loads, float).transpose(1, 0, 2)) \
        if apparent.any() else None
    return (_time_grid(prepared.speed, n, B), _time_grid(prepared.frm, n, B), loads,
            apparent.copy())


def pack_forces(environment, times: np.ndarray, B: int) -> dict:
    """The force effects in the environment's order, as the kernel's arrays.

    ``kind[e]`` (:data:`~shipman.kernels.layout.STEADY_FORCE` or ``WIND``) and
    ``index[e]`` into that kind's stack: steady forces ``steady (n_s, B, 2)``
    (north, east [N]); winds ``speed, frm (n_w, B, n_grid)`` [m/s, rad],
    ``scale (n_w, B)``, ``apparent (n_w, B)`` (members whose loads are tabulated
    from a logged apparent wind), ``load_index (n_w,)`` into ``loads
    (n_a, B, n_grid, 4)`` (unscaled), ``windage (n_w, 11)``.
    """
    n = times.size
    kinds, index, steady = [], [], []
    speed, frm, scale, apparent, load_index, loads, windage = [], [], [], [], [], [], []
    for e in (environment.effects if environment is not None else ()):
        if not e.provides_forces:
            continue
        if type(e) is SteadyForce:
            kinds.append(layout.STEADY_FORCE)
            index.append(len(steady))
            steady.append(np.stack([_column(e.params["fx_N"], B), _column(e.params["fy_N"], B)],
                                   axis=1))
            continue
        kinds.append(layout.WIND)
        index.append(len(speed))
        s, f, ld, app = _wind_tables(e, times, B)
        speed.append(s)
        frm.append(f)
        scale.append(_column(e.params["scale"], B))
        apparent.append(app)
        load_index.append(len(loads) if ld is not None else -1)
        if ld is not None:
            loads.append(ld)
        windage.append(_windage_row(e.windage))

    def stack(items, shape):
        return np.ascontiguousarray(np.stack(items)) if items else np.zeros(shape)

    return {
        "kind": np.array(kinds, dtype=np.int64), "index": np.array(index, dtype=np.int64),
        "steady": stack(steady, (0, B, 2)),
        "speed": stack(speed, (0, B, n)), "frm": stack(frm, (0, B, n)),
        "scale": stack(scale, (0, B)),
        "apparent": stack(apparent, (0, B)).astype(np.bool_),
        "load_index": np.array(load_index, dtype=np.int64),
        "loads": stack(loads, (0, B, n, 4)),
        "windage": stack(windage, (0, len(layout.WINDAGE_KEYS))),
    }
