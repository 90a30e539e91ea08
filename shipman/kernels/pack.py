"""What the compiled replay kernel supports, and its inputs as plain arrays.

Pure NumPy (no numba): the support check runs on every replay, also without
the ``fast`` extra.  Packing starts from the very objects the NumPy engine
uses (the model's :meth:`~shipman.models.base.Model.prepare` output, the
effects' prepared grids), so both paths see the same numbers.
"""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from ..environment import GridCurrent
from ..environment.current import Current, LinearCurrent, TableCurrent, TidalCurrent
from ..environment.steady_force import SteadyForce
from ..environment.waves import Waves
from ..environment.wind import MemberWind, RelativeWindSeries, Wind, WindSeries
from ..models import mmg4 as _mmg4
from ..models.mmg import MMG
from ..models.mmg4 import MMG4
from ..models.vbg_tanker import VBGTanker
from ..physics import added_resistance as _aw
from ..physics import hull
from . import layout

#: current effects whose prepared form is a :class:`~shipman.environment.GridCurrent`
CURRENT_EFFECTS = (Current, TableCurrent, TidalCurrent, LinearCurrent)
#: wind effects the kernel evaluates (Blendermann coefficients only; a steady ``Wind``
#: also with ``beyond_still_air``, the diagnosis' unlogged wind)
WIND_EFFECTS = (Wind, WindSeries, RelativeWindSeries, MemberWind)


def model_code(model, params: Mapping) -> int | None:
    """The kernel's code for ``model`` with these parameters, or None (unsupported).

    Supported: the Van Berlekom & Goddard tanker, the MMG standard method with
    every form at its default (``shipman.models.mmg`` module docstring), and the
    4-DOF Son & Nomoto model ``mmg4`` (which has no selectable forms; should it
    gain some, only their defaults are compiled); not other subclasses.
    """
    if type(model) is VBGTanker:
        return layout.TANKER
    code = {MMG: layout.MMG, MMG4: layout.MMG4}.get(type(model))
    if code is None:
        return None
    for topic, variants in model.forms.items():
        if params.get(f"form_{topic}", next(iter(variants))) != next(iter(variants)):
            return None
    return code


def environment_supported(environment) -> bool:
    """True when every current and force effect of ``environment`` is one the kernel has
    (a wind with Blendermann coefficients, also one whose loads are those beyond still
    air: :attr:`shipman.environment.wind.Wind.beyond_still_air`; bound waves, regular
    or irregular, by any of their three drift methods)."""
    if environment is None:
        return True
    for e in environment.effects:
        if e.provides_current and type(e) not in CURRENT_EFFECTS:
            return False
        if e.provides_forces:
            if type(e) is SteadyForce:
                continue
            if type(e) is Waves:
                if not e.bound or getattr(e, "method_used", None) not in layout.WAVE_METHODS:
                    return False
                continue
            if type(e) not in WIND_EFFECTS or not e.bound or e.windage is None:
                return False
            if e.windage.coefficients != "blendermann":
                return False
    return True


def supported(model, params: Mapping, environment=None) -> bool:
    """True when the compiled kernel can replay this case (else the NumPy engine does)."""
    return model_code(model, params) is not None and environment_supported(environment)


def _column(value, B):
    return np.broadcast_to(np.asarray(value, dtype=float), (B,))


def mmg4_constants(c: Mapping, B: int) -> dict:
    """The run-constant terms of :meth:`shipman.models.mmg4.MMG4.forces` and
    :meth:`~shipman.models.mmg4.MMG4.solve` (:data:`~shipman.kernels.layout.MMG4_CONSTANT_KEYS`),
    each ``(B,)``, written as those methods write them, from the prepared parameters ``c``."""
    L, rho = c["L"], c["rho"]
    # MMG4.forces: restoring and damping of roll
    c44 = _mmg4.G * c["mass"] * c["GM"]
    q5 = 0.5 * rho * L ** 5
    damping = 2.0 * c["roll_damping_ratio"] * np.sqrt((c["Ix"] + c["Jx"]) * q5 * c44)
    # MMG4.solve: the mass matrix (v, p, r) and the mass terms of its right-hand side
    q3 = 0.5 * rho * L ** 3
    m, xG = c["mass"], c["xG"]
    mx, my = c["mx"] * q3, c["my"] * q3
    inv = np.linalg.inv(MMG4.mass_matrix(c, B))
    out = {"c44": c44, "damping": damping, "m_mx": m + mx, "m_my": m + my,
           "mxlxL": mx * c["lx"] * L, "xGm": xG * m}
    out.update({f"Minv{i}{j}": inv[:, i, j] for i in range(3) for j in range(3)})
    return {k: _column(v, B) for k, v in out.items()}


def pack_model(code: int, P: Mapping, B: int, invalid_mask: np.ndarray):
    """Prepared parameters as ``(rows (B, k), grounded (B,))``.

    ``rows`` holds :data:`~shipman.kernels.layout.MMG_COLUMNS`,
    :data:`~shipman.kernels.layout.MMG4_COLUMNS`, or the tanker's
    :data:`~shipman.kernels.layout.TANKER_KEYS`, ``C`` and ``inv_mass``;
    ``grounded`` the MMG members the model calls invalid whatever their state
    (depth at or below the draught).
    """
    if code == layout.TANKER:
        cols = [_column(P[k], B)[:, None] for k in layout.TANKER_KEYS]
        cols.append(np.broadcast_to(np.asarray(P["C"], float), (B, 3, 12)).reshape(B, 36))
        cols.append(np.broadcast_to(np.asarray(P["inv_mass"], float), (B, 3)))
        grounded = np.zeros(B, dtype=np.bool_)
    elif code == layout.MMG4:
        const = mmg4_constants(P, B)
        cols = [_column(P[k], B)[:, None] for k in layout.MMG4_KEYS]
        cols += [const[k][:, None] for k in layout.MMG4_CONSTANT_KEYS]
        cols += [_column(getattr(hull, k), B)[:, None] for k in layout.MMG4_HULL_CONSTANTS]
        grounded = np.ascontiguousarray(invalid_mask, dtype=np.bool_)
    else:
        inertia = P["_inertia"]
        cols = [_column(P.get(k, 1.0) if k == "side_asymmetry" else P[k], B)[:, None]
                for k in layout.MMG_KEYS]
        cols += [_column(inertia[k], B)[:, None] for k in layout.MMG_INERTIA_KEYS]
        cols += [_column(getattr(hull, k), B)[:, None] for k in layout.MMG_HULL_CONSTANTS]
        grounded = np.ascontiguousarray(invalid_mask, dtype=np.bool_)
    return np.ascontiguousarray(np.concatenate(cols, axis=1)), grounded


def _on_grid(a, n_grid, B):
    """A series tabulated on the grid, (n_grid,) or (n_grid, B), as ``(B, n_grid)``."""
    a = np.asarray(a, dtype=float)
    if a.ndim == 1 and a.shape[0] == n_grid:
        a = a[:, None]
    return np.broadcast_to(a, (n_grid, B)).T


def _currents(environment, times, B, grid):
    """The summed current and its rate into ``grid`` (B, n_grid, k), summed as
    :class:`~shipman.environment.PreparedEnvironment` sums them; ``(has, varies)``,
    or None when a prepared current is not a grid (the NumPy engine then runs)."""
    n = times.size
    vx = np.zeros((B, n))
    vy = np.zeros((B, n))
    ax = np.zeros((B, n))
    ay = np.zeros((B, n))
    currents = [e for e in environment.effects if e.provides_current]
    for e in currents:
        g = e.prepare(times, B)
        if not isinstance(g, GridCurrent):
            return None
        if g.constant:
            vx = vx + np.broadcast_to(np.asarray(g.vx, float), (B,))[:, None]
            vy = vy + np.broadcast_to(np.asarray(g.vy, float), (B,))[:, None]
        else:
            vx = vx + _on_grid(g.vx, n, B)
            vy = vy + _on_grid(g.vy, n, B)
        if e.varies and g.ax is not None:
            ax = ax + _on_grid(g.ax, n, B)
            ay = ay + _on_grid(g.ay, n, B)
    for col, a in ((layout.GRID_VX, vx), (layout.GRID_VY, vy), (layout.GRID_AX, ax),
                   (layout.GRID_AY, ay)):
        grid[:, :, col] = a
    return bool(currents), any(e.varies for e in currents)


def _wind_tables(e, times, B):
    """``(speed, from (B, n_grid), unscaled apparent loads (B, n_grid, 4) or None,
    apparent (B,))`` of a wind effect, from its prepared form (:mod:`shipman.environment.wind`)."""
    n = times.size
    if type(e) is Wind:
        p = e.params
        speed = np.broadcast_to(np.asarray(p["speed_mps"], float), (B,))[:, None]
        frm = np.broadcast_to(np.radians(p["from_deg"]), (B,))[:, None]
        return speed, frm, None, np.zeros(B, np.bool_)
    prepared = e.prepare(times, B)
    if type(e) is WindSeries:
        return (_on_grid(prepared.speed, n, B), _on_grid(prepared.frm, n, B), None,
                np.zeros(B, np.bool_))
    if type(e) is RelativeWindSeries:
        loads = np.asarray(prepared.loads, float)[None, :, :]
        return 0.0, 0.0, loads, np.ones(B, np.bool_)
    apparent = np.asarray(prepared.apparent, np.bool_)
    loads = np.asarray(prepared.loads, float).transpose(1, 0, 2) if apparent.any() else None
    return _on_grid(prepared.speed, n, B), _on_grid(prepared.frm, n, B), loads, apparent


def _windage_row(w):
    return [w.rho_air, w.AF_m2, w.AL_m2, w.Loa_m, w.sL_m, w.sH_m, w.CDt, w.CDl_AF_bow,
            w.CDl_AF_stern, w.delta, w.kappa]


def _wave_block(w) -> tuple[np.ndarray, int]:
    """A bound :class:`~shipman.environment.waves.Waves` as its block of the wave data
    array (header :data:`~shipman.kernels.layout.WAVE_KEYS`, offsets relative to the
    block's start, then the arrays), and the scratch length it needs; the run constants
    written as :mod:`shipman.physics.added_resistance` writes them."""
    method = layout.WAVE_METHODS[w.method_used]
    head = dict.fromkeys(layout.WAVE_KEYS, 0.0)
    head.update(method=method, L=w.L, g=w.g)
    arrays = []
    at = len(layout.WAVE_KEYS)

    def put(key, parts):
        nonlocal at
        head[key] = at
        for a in parts:
            arrays.append(np.asarray(a, dtype=float).ravel())
            at += arrays[-1].size

    if method == layout.WAVE_TABLE:
        chi = np.asarray(w.table.chi, dtype=float)
        head["n_chi"] = chi.size
        put("chi", [chi] + [np.broadcast_to(np.asarray(c, float), chi.shape) for c in w._cols])
    else:
        head["n_piece"] = w.pieces.start.size
        put("piece", [w.pieces.start, w.pieces.coef])
    if method == layout.WAVE_SEMI_EMPIRICAL:
        h, g = w.hull, w.g
        omega = np.asarray(w._aw_omega, dtype=float)
        head["n_omega"] = omega.size
        put("omega", [omega, np.broadcast_to(np.asarray(w._aw_weight, float), omega.shape)])
        tr, d_lo, d_hi = _aw.motion_shape_constants(h)
        head.update(
            L=h.L, sqrt_gL=math.sqrt(g * h.L), two_pi_g=2.0 * np.pi * g, CB=h.CB,
            T_max=h.T_max, E1=h.E1, E2=h.E2, cos_E1=math.cos(h.E1), cos_E2=math.cos(h.E2),
            inv_2_5L=1.0 / (2.5 * h.L), a1_base=_aw.a1_base(h), ratio_087_CB=0.87 / h.CB,
            log_087_CB=math.log(0.87 / h.CB), k_omega_bar=_aw.omega_bar_factor(h, g),
            d_lo=d_lo, d_hi=d_hi, shape_factor=4.0 * (1.0 + 28.7 * tr),
            reflection_factor=2.25 / 4.0 * h.L / h.B, fine_stern=1.0 if h.CB <= 0.75 else 0.0)
    block = np.concatenate([np.array([float(head[k]) for k in layout.WAVE_KEYS])] + arrays)
    return block, int(head["n_omega"])


def _wave_rows(w, B):
    """The per-member columns of a waves effect: its direction [rad] and its two load
    factors, as :meth:`~shipman.environment.waves.Waves.drift_force` computes them."""
    qx, q = w.load_factors(w.params["height_m"])
    return _column(np.radians(w.params["from_deg"]), B), _column(qx, B), _column(q, B)


def pack_environment(environment, times: np.ndarray, B: int, dgrid, ngrid):
    """Each member's inputs on the half-step grid and its force effects, as the kernel
    reads them (columns in :mod:`shipman.kernels.layout`).

    Returns ``(has_current, current_varies, grid (B, n_grid, k), effects (B, n_e,
    EFF_COLUMNS), wave data (n,), scratch length)`` — the force effects in the
    environment's order, as :meth:`~shipman.environment.PreparedEnvironment.forces`
    adds them; the waves' blocks (:func:`_wave_block`) and the length of the scratch
    array their drift needs — or None when a current is not tabulated on the grid.
    ``dgrid``, ``ngrid`` (n_grid, B) are the program's imposed rudder angle and
    propeller speed.
    """
    n = times.size
    forcing = [e for e in (environment.effects if environment is not None else ())
               if e.provides_forces]
    tables = [None if type(e) in (SteadyForce, Waves) else _wind_tables(e, times, B)
              for e in forcing]
    width = layout.GRID_WINDS + sum(2 + (4 if t[2] is not None else 0) for t in tables if t)
    grid = np.zeros((B, n, width))
    grid[:, :, layout.GRID_DELTA] = dgrid.T
    grid[:, :, layout.GRID_N] = ngrid.T
    cur = (False, False) if environment is None else _currents(environment, times, B, grid)
    if cur is None:
        return None
    eff = np.zeros((B, len(forcing), layout.EFF_COLUMNS))
    waves = [np.zeros(0)]
    at = 0
    scratch = 1
    col = layout.GRID_WINDS
    for j, (e, t) in enumerate(zip(forcing, tables)):
        if type(e) is Waves:
            block, need = _wave_block(e)
            eff[:, j, layout.EFF_KIND] = layout.WAVES
            eff[:, j, layout.EFF_WAVE_DATA] = at
            eff[:, j, layout.EFF_SCALE] = _column(e.params["scale"], B)
            (eff[:, j, layout.EFF_WAVE_FROM], eff[:, j, layout.EFF_WAVE_QX],
             eff[:, j, layout.EFF_WAVE_Q]) = _wave_rows(e, B)
            waves.append(block)
            at += block.size
            scratch = max(scratch, need)
            continue
        if t is None:
            eff[:, j, layout.EFF_KIND] = layout.STEADY_FORCE
            eff[:, j, layout.EFF_FX] = _column(e.params["fx_N"], B)
            eff[:, j, layout.EFF_FY] = _column(e.params["fy_N"], B)
            continue
        speed, frm, loads, apparent = t
        eff[:, j, layout.EFF_KIND] = layout.WIND
        eff[:, j, layout.EFF_SPEED] = col
        eff[:, j, layout.EFF_FROM] = col + 1
        eff[:, j, layout.EFF_APPARENT] = apparent
        eff[:, j, layout.EFF_SCALE] = _column(e.params["scale"], B)
        # wind.Wind.forces: less the loads of the ship's motion through still air
        eff[:, j, layout.EFF_STILL] = 1.0 if (type(e) is Wind and e.beyond_still_air) else 0.0
        eff[:, j, layout.EFF_WINDAGE:] = _windage_row(e.windage)
        grid[:, :, col] = speed
        grid[:, :, col + 1] = frm
        col += 2
        if loads is not None:
            eff[:, j, layout.EFF_LOADS] = col
            grid[:, :, col:col + 4] = loads
            col += 4
    return cur[0], cur[1], grid, eff, np.concatenate(waves), scratch
