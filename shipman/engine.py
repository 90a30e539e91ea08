"""Batched fixed-step integration of manoeuvring models.

The engine advances a batch of states ``X`` of shape ``(batch, N_STATES)``
(layout in :mod:`shipman.state`) with classic fourth-order Runge-Kutta
at a fixed step.  Every member may carry its own parameters, its own control
program and its own stop condition; members that diverge (non-finite or absurd
states, or states outside the model's domain) are frozen and reported with the
time and state at which it happened, while the others go on.

Why fixed-step RK4: the identification and sensitivity loops need the same
discretisation for every member (finite differences of the objective must not
be solver noise), inputs from logs arrive on a grid, and a batch
advances in lock-step.  The default step is chosen from the ship's time scale
L/U (see :func:`default_dt`); ``benchmarks/engine.py`` measures its accuracy.

Actuators are common to all models.  Rudder: a servo with time constant
``T_delta`` and rate limit (MSS ``tanker.m``):
``d delta/dt = clip((clip(delta_c, ±delta_max) - delta) / T_delta, ±rate)``.
Propeller: ``dn/dt = (clip(n_c, ±n_max) - n) / T_n`` (``T_n = 0``: n follows
the command).  Control programs (:mod:`shipman.programs`) may instead impose
the actual rudder angle or propeller speed ("direct"), as when a trial log is
replayed.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from .errors import InputError, SimulationError
from .kinematics import ground_velocity
from .progress import COUNTER
from .models.base import Model
from .state import IDELTA, IN, IP, IPHI, IPSI, IR, IU, IV, IX, IY, N_STATES, STATE_NAMES

#: absolute bounds beyond which a member is declared diverged
MAX_SPEED_MPS = 100.0
MAX_RATE_RADPS = 5.0


@dataclass
class Actuators:
    """Rudder and propeller limits and dynamics (scalars or ``(batch,)`` arrays)."""

    rudder_max: np.ndarray | float          # [rad]
    rudder_rate: np.ndarray | float         # [rad/s]
    rudder_time_constant: np.ndarray | float = 1.0   # [s]
    n_max: np.ndarray | float = np.inf      # [rev/s]
    n_time_constant: np.ndarray | float = 0.0        # [s]

    @classmethod
    def from_ship(cls, ship) -> "Actuators":
        prop = ship.propulsion or {}
        return cls(rudder_max=ship.rudder_max_rad, rudder_rate=ship.rudder_rate_radps,
                   rudder_time_constant=float(ship.rudder.get("time_constant_s", 1.0)),
                   n_max=float(prop.get("max_rpm", np.inf)) / 60.0,
                   n_time_constant=float(prop.get("time_constant_s", 0.0)))


@dataclass
class MemberStatus:
    ok: bool = True
    reason: str = ""
    t: float | None = None              # time of failure or stop
    state: dict | None = None           # state at failure
    stopped: bool = False               # a stop condition ended it (not a failure)


@dataclass
class SimResult:
    """Output of :func:`simulate`.

    ``states[i, k]`` is member ``i`` at ``time[k]``; after a member failed or
    stopped its rows are NaN.  ``t_execute`` is the instant of the manoeuvre's
    execute (time zero of the measures).
    """

    time: np.ndarray                    # (n_rec,) [s]
    states: np.ndarray                  # (batch, n_rec, N_STATES), SI
    status: list[MemberStatus]
    dt: float
    t_execute: float = 0.0
    info: dict = field(default_factory=dict)
    current: tuple | None = None        # (vx, vy) [m/s] at the records, broadcastable to (batch, n_rec)

    def ground_velocity(self) -> np.ndarray:
        """Velocity over ground (north, east) [m/s] at the records: ``(batch, n_rec, 2)``."""
        S = self.states
        cx, cy = self.current if self.current is not None else (0.0, 0.0)
        gx, gy = ground_velocity(S[:, :, IU], S[:, :, IV], S[:, :, IPSI], cx, cy)
        return np.stack([gx, gy], axis=-1)

    @property
    def batch(self) -> int:
        return self.states.shape[0]

    def ok(self) -> np.ndarray:
        return np.array([s.ok for s in self.status])

    def member(self, i: int) -> dict[str, np.ndarray]:
        """Channels of member ``i`` up to its last valid sample (SI units)."""
        S = self.states[i]
        valid = np.isfinite(S[:, IU])
        last = np.nonzero(valid)[0]
        end = (last[-1] + 1) if last.size else 0
        out = {"time": self.time[:end]}
        for j, name in enumerate(STATE_NAMES):
            out[name] = S[:end, j]
        return out

    def failures(self) -> list[tuple[int, MemberStatus]]:
        return [(i, s) for i, s in enumerate(self.status) if not s.ok]


def default_dt(L: float, U: float) -> float:
    """Default RK4 step [s] for a ship of length ``L`` [m] at speed ``U`` [m/s].

    One twenty-fifth of the time the ship needs to sail its own length, at most
    :data:`MAX_DT_S`.  The
    actuators are advanced exactly and switches inside a step are placed at
    their instant, so the step only has to resolve the hull dynamics.
    Measured for the Esso tanker (L/U ~ 52 s, step ~ 2 s) against a 0.02-s
    reference: 35-deg turn 0.003 m, 20/20 zigzag 0.06 m worst position error
    over 1500 s (``benchmarks/engine.py`` re-measures it).
    """
    U = max(float(U), 1e-3)
    return float(min((L / U) / 25.0, MAX_DT_S))


#: the longest RK4 step [s]: the default of a ship crawling at a few rpm (L/U/25 of
#: minutes) and the most ``--dt`` may ask for
MAX_DT_S = 10.0


def broadcast_params(P: Mapping, batch: int) -> dict:
    """Parameters as floats (shared) or ``(batch,)`` arrays (per member); strings kept."""
    out = {}
    for k, v in P.items():
        a = np.asarray(v, dtype=float) if not isinstance(v, str) else v
        if isinstance(a, np.ndarray) and a.ndim > 0:
            if a.shape != (batch,):
                raise InputError(f"parameter {k!r} has shape {a.shape}, expected ({batch},)")
        out[k] = a if (isinstance(a, np.ndarray) and a.ndim > 0) else (float(a) if not isinstance(a, str) else a)
    return out


#: state columns bounded by the divergence check and their bounds (speeds, yaw rate, heel)
_CHECKED = np.array([IU, IV, IR, IPHI])


def _absurd(X: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """Members whose state is non-finite or absurd (NaN compares false: caught too)."""
    return ~np.all(np.abs(X[:, _CHECKED]) <= limits, axis=1)


def simulate(model: Model, params: Mapping, x0: np.ndarray, program, duration: float,
             dt: float, actuators: Actuators, t0: float = 0.0,
             environment=None, record_every: int = 1, t_execute: float = 0.0,
             raise_if_all_fail: bool = False, record_half_steps: bool = False) -> SimResult:
    """Integrate a batch of ships from ``t0`` for ``duration`` seconds.

    Parameters
    ----------
    model : Model
        The manoeuvring model (``shipman.models.get_model(name)``).
    params : mapping
        Model parameters; scalars are shared, ``(batch,)`` arrays are per member.
    x0 : ndarray, shape (batch, N_STATES) or (N_STATES,)
        Initial states (SI; layout of :mod:`shipman.state`).
    program : shipman.programs.Program
        Rudder and propeller commands, and optional stop condition.
    duration, dt : float
        Length of the run and RK4 step [s].  ``duration`` is rounded up to a
        whole number of steps.
    actuators : Actuators
        Rudder and propeller limits and dynamics.
    environment : shipman.environment.Environment, optional
        Current (kinematics) and external forces (wind, waves).  It is
        evaluated on the half-step grid ``t0 + k dt/2`` (every RK4 stage
        falls on it), prepared once per run.
    record_every : int
        Record every k-th step (and always the last).
    record_half_steps : bool
        Record every half step (overrides ``record_every``): the mid-step state
        from RK4's third-order dense output, the actuators exactly.  A log
        written from such a record lets a replay at the same step see exactly
        the inputs the simulation saw.
    t_execute : float
        Time of the manoeuvre's execute, carried into the result.

    Returns
    -------
    SimResult
    """
    X = np.array(x0, dtype=float)
    if X.ndim == 1:
        X = X[None, :]
    if X.shape[1] != N_STATES:
        raise InputError(f"initial state must have {N_STATES} columns ({', '.join(STATE_NAMES)})")
    B = X.shape[0]
    if not (dt > 0 and np.isfinite(dt)):
        raise InputError(f"time step must be positive, got {dt}")
    if not (duration >= 0 and np.isfinite(duration)):
        raise InputError(f"duration must be >= 0 s, got {duration}")
    nsteps = int(np.ceil(duration / dt - 1e-9))
    P = model.prepare(broadcast_params(params, B))
    COUNTER.add(B)
    program.prepare(t0=t0, dt=dt, nsteps=nsteps, batch=B, X0=X)
    stepper = _Stepper(model, P, B, dt, actuators, program,
                       None if environment is None else environment.prepare(t0, dt, nsteps, B))
    if record_half_steps:
        record_every = 1
    n_rec = (nsteps // record_every + 1 + (1 if nsteps % record_every else 0)
             + (nsteps if record_half_steps else 0))
    rec = np.full((B, n_rec, N_STATES), np.nan)
    times = np.empty(n_rec)
    status = [MemberStatus() for _ in range(B)]
    active = np.ones(B, dtype=bool)
    limits = np.array([MAX_SPEED_MPS, MAX_SPEED_MPS, MAX_RATE_RADPS, np.pi / 2])
    all_active = True

    def check(t, Xn):
        bad = _absurd(Xn, limits)
        inv, why = model.invalid(Xn, P)
        newly = active & (bad | inv)
        if newly.any():
            for i in np.nonzero(newly)[0]:
                reason = ("non-finite or absurd state (diverged)" if bad[i] else why)
                status[i] = MemberStatus(ok=False, reason=reason, t=float(t),
                                         state={k: float(Xn[i, j]) for j, k in enumerate(STATE_NAMES)})
        return newly

    first = check(t0, X)
    if first.any():
        active &= ~first
        all_active = False
    if stepper.d_direct or stepper.n_direct:
        dv, nv = program.direct_values(0)
        if stepper.d_direct:
            X[:, IDELTA] = dv
        if stepper.n_direct:
            X[:, IN] = nv
    rec[active, 0] = X[active]
    times[0] = t0
    j = 1
    h2 = dt / 2.0
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        for k in range(nsteps):
            t = t0 + k * dt
            Xn, Xm = stepper.step(k, t, X, active, record_half_steps)
            tn = t + dt
            newly_bad = check(tn, Xn)
            if all_active and not newly_bad.any():
                X = Xn
            else:
                all_active = False
                upd = active & ~newly_bad
                X = np.where(upd[:, None], Xn, X)
                active = upd
            stop = program.done(tn, X)
            if stop is not False:
                stop = stop & active
                if np.any(stop):
                    for i in np.nonzero(stop)[0]:
                        status[i].stopped = True
                        status[i].t = float(tn)
                else:
                    stop = None
            else:
                stop = None
            last = (k == nsteps - 1)
            if record_half_steps:
                if all_active:
                    rec[:, j] = Xm
                else:
                    rec[active, j] = Xm[active]
                times[j] = t + h2
                j += 1
            if (k + 1) % record_every == 0 or last:
                if all_active:
                    rec[:, j] = X
                else:
                    rec[active, j] = X[active]
                times[j] = tn
                j += 1
            if stop is not None:
                active = active & ~stop
                all_active = False
                if not np.any(active):
                    break
            elif not all_active and not np.any(active):
                break
    rec = rec[:, :j]
    times = times[:j]
    current = None
    if stepper.current:
        current = stepper.env.current_at(np.rint((times - t0) / h2).astype(int))
    result = SimResult(time=times, states=rec, status=status, dt=dt, t_execute=t_execute,
                       current=current)
    if raise_if_all_fail and not any(s.ok for s in status):
        s = status[0]
        raise SimulationError(f"simulation failed at t = {s.t:.1f} s: {s.reason}")
    return result


class _Stepper:
    """One RK4 step of the batch: actuator paths, the four stages, the update.

    The actuators are advanced exactly outside RK4 (servo with rate limit,
    first-order propeller lag; a command switch inside the step at its
    instant), or imposed from the program's half-step grid ("direct").
    """

    def __init__(self, model, P, B, dt, actuators, program, env):
        self.model, self.P, self.B, self.dt = model, P, B, dt
        self.program, self.env = program, env
        self.d_direct, self.n_direct = program.direct_rudder, program.direct_rpm
        self.dmax = np.asarray(actuators.rudder_max, float)
        self.drate = np.asarray(actuators.rudder_rate, float)
        self.dT = np.asarray(actuators.rudder_time_constant, float)
        self.nmax = np.asarray(actuators.n_max, float)
        self.nT = np.asarray(actuators.n_time_constant, float)
        self.forcing = env is not None and env.has_forces
        self.current = env is not None and env.has_current
        self.varies = env is not None and env.current_varies

    def rhs(self, kh, X, delta, n):
        """State derivative at half-step index ``kh`` (time ``t0 + kh dt/2``)."""
        env = self.env
        dX = np.empty_like(X)
        dX[:, IDELTA] = 0.0     # actuators are advanced exactly, outside RK4
        dX[:, IN] = 0.0
        tau = env.forces(kh, X, self.P) if self.forcing else None
        acc = self.model.accelerations(X, delta, n, self.P, tau)
        dX[:, IU] = acc[:, 0]
        dX[:, IV] = acc[:, 1]
        dX[:, IR] = acc[:, 2]
        dX[:, IP] = acc[:, 3]
        c = np.cos(X[:, IPSI])
        s = np.sin(X[:, IPSI])
        u = X[:, IU]
        v = X[:, IV]
        dX[:, IX] = u * c - v * s
        dX[:, IY] = u * s + v * c
        if self.current:
            vx, vy = env.current(kh)
            dX[:, IX] += vx
            dX[:, IY] += vy
            if self.varies:
                ax, ay = env.current_acceleration(kh)
                # water-relative velocity of an unsteady current: d(nu_r)/dt gains -R^T dVc/dt
                dX[:, IU] -= ax * c + ay * s
                dX[:, IV] -= -ax * s + ay * c
        dX[:, IPSI] = X[:, IR]
        dX[:, IPHI] = X[:, IP]
        return dX

    def actuator_paths(self, k, t, X, active):
        """Rudder angle and propeller speed at the step's start, middle and end."""
        program, dt = self.program, self.dt
        h2 = dt / 2.0
        if self.d_direct or self.n_direct:
            dvals = [program.direct_values(2 * k + i) for i in range(3)]
        if not (self.d_direct and self.n_direct):
            c0, c1, ts, nc = program.step_commands(t, X, active)
        if self.d_direct:
            d_st = [dv for dv, _ in dvals]
        else:
            d0 = X[:, IDELTA]
            c0 = np.clip(c0, -self.dmax, self.dmax)
            c1 = np.clip(c1, -self.dmax, self.dmax)
            if np.all(ts >= dt):
                d_st = [d0, servo_path(d0, c0, h2, self.dT, self.drate),
                        servo_path(d0, c0, dt, self.dT, self.drate)]
            else:
                d_st = [d0, rudder_path(d0, c0, c1, ts, h2, self.dT, self.drate),
                        rudder_path(d0, c0, c1, ts, dt, self.dT, self.drate)]
        if self.n_direct:
            n_st = [nv for _, nv in dvals]
        else:
            n0 = X[:, IN]
            nc = np.clip(nc, -self.nmax, self.nmax)
            n_st = [n0, lag_path(n0, nc, h2, self.nT), lag_path(n0, nc, dt, self.nT)]
        return d_st, n_st

    def step(self, k, t, X, active, half):
        """``(X at t + dt, X at t + dt/2 or None)``; the latter from RK4's dense output."""
        dt = self.dt
        h2 = dt / 2.0
        d_st, n_st = self.actuator_paths(k, t, X, active)
        kh = 2 * k
        k1 = self.rhs(kh, X, d_st[0], n_st[0])
        k2 = self.rhs(kh + 1, X + h2 * k1, d_st[1], n_st[1])
        k3 = self.rhs(kh + 1, X + h2 * k2, d_st[1], n_st[1])
        k4 = self.rhs(kh + 2, X + dt * k3, d_st[2], n_st[2])
        Xn = X + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        Xn[:, IDELTA] = d_st[2]
        Xn[:, IN] = n_st[2]
        Xm = None
        if half:
            # RK4 dense output at theta = 1/2: b = (5/24, 1/6, 1/6, -1/24)
            Xm = X + dt * ((5.0 / 24.0) * k1 + (1.0 / 6.0) * (k2 + k3) - (1.0 / 24.0) * k4)
            Xm[:, IDELTA] = d_st[1]
            Xm[:, IN] = n_st[1]
        return Xn, Xm


def servo_path(d0, c, tau, T, rate):
    """Exact solution of d(delta)/dt = clip((c - delta) / T, -rate, rate) [rad].

    ``d0`` the angle at tau = 0, ``c`` the (limited) command held over the
    step, ``tau`` [s] the elapsed time, ``T`` [s] the servo time constant
    (0: pure rate limit), ``rate`` [rad/s].  A ramp at the rate limit until the
    error falls to rate*T, then an exponential approach.
    """
    e = c - d0
    s = np.sign(e)
    band = rate * T
    t1 = np.maximum(np.abs(e) - band, 0.0) / rate
    ramp = d0 + s * rate * np.minimum(tau, t1)
    Tsafe = np.where(T > 0, T, 1.0)
    decay = np.where(T > 0, np.exp(-np.maximum(tau - t1, 0.0) / Tsafe), 0.0)
    tail = c - s * np.minimum(np.abs(e), band) * decay
    return np.where(tau <= t1, ramp, tail)


def rudder_path(d0, c0, c1, ts, tau, T, rate):
    """Servo path with the command switching from ``c0`` to ``c1`` at ``ts`` [s]."""
    before = servo_path(d0, c0, np.minimum(tau, ts), T, rate)
    after = servo_path(before, c1, np.maximum(tau - ts, 0.0), T, rate)
    return np.where(tau <= ts, before, after)


def lag_path(n0, c, tau, T):
    """Exact first-order lag dn/dt = (c - n)/T (T = 0: n = c)."""
    T = np.asarray(T, float)
    Tsafe = np.where(T > 0, T, 1.0)
    return np.where(T > 0, c + (n0 - c) * np.exp(-tau / Tsafe), c)
