"""Standard manoeuvres: initial condition, control program, measures.

Each manoeuvre starts from steady straight running at the given propeller
speed (or at the propeller speed that gives the requested approach speed),
at the origin, heading ``heading_deg`` (default north), rudder amidships.
Time zero is the *execute*; ``duration_s`` counts from it.

Manoeuvres (``kind``):

``turning``
    Rudder ``rudder_deg`` (sign gives the side: negative = port) held.
``initial_turning``
    IMO initial turning test: 10 deg rudder; stops after 10 deg heading change
    (plus a margin so the crossing is resolved).
``zigzag``
    a/b zigzag: rudder ``rudder_deg`` reversed at ``zigzag_deg`` heading
    deviation; the sign of ``rudder_deg`` gives the first side.
``pullout``
    Rudder ``rudder_deg`` until ``hold_s`` (default: half the duration), then
    amidships; the yaw rate's decay shows course stability.
``spiral``
    Direct (Dieudonné) spiral: rudder stepped from ``rudder_deg`` to starboard
    through zero to port and back, each step held ``hold_s``.
``reverse_spiral``
    Reverse (Bech) spiral: a PI helmsman holds a ladder of yaw rates; the
    mean rudder angle at each yaw rate gives the r-delta curve.
``stopping``
    Crash stop: propeller command to ``astern_rpm`` at execute (default
    :data:`ASTERN_FRACTION` times the approach rpm, astern), rudder amidships;
    ends when the ship is dead in the water.
``straight``
    Straight running: rudder ``rudder_deg`` (default 0) and the approach
    propeller speed held for ``duration_s`` (default 20 L/U): a drift test in
    wind or current.  Measures: :func:`track_measures`.
``program``
    A user's rudder/propeller programme (``program``, a
    :class:`~shipman.io.programme.ProgrammeTable` from
    :func:`~shipman.io.programme.read_programme`) run through
    :class:`~shipman.programs.Schedule`; ``duration_s`` defaults to the
    programme's last time.  Measures: :func:`track_measures`.

Defaults: ``rudder_deg`` 35 deg (0 for ``straight``); ``zigzag_deg`` the
rudder angle's magnitude (a 20/20 zigzag for ``rudder_deg=20``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

from .engine import MAX_DT_S, Actuators, SimResult, default_dt, simulate
from . import programs as prog
from .analysis.measures import DEAD_IN_WATER_MPS
from .errors import InputError
from .units import KNOT
from .validation import depth_problem
from .models import IN, IPSI, IU, N_STATES, get_model
from .vocabulary import KINDS

#: the kind of a run driven by a user's programme (``--program FILE``), not a --manoeuvre
PROGRAM = "program"
#: default astern propeller speed of a stopping manoeuvre: -ASTERN_FRACTION x |approach rpm|
ASTERN_FRACTION = 0.8
#: default rudder angle [deg] of the manoeuvres that turn (straight running: 0)
DEFAULT_RUDDER_DEG = 35.0


@dataclass
class Manoeuvre:
    """What to simulate (interface units: degrees, rpm, knots as named)."""

    kind: str | None = None          # None: "program" with a programme, else "turning"
    rudder_deg: float | None = None  # None: DEFAULT_RUDDER_DEG (0 for straight, none for program)
    zigzag_deg: float | None = None
    rpm: float | None = None
    speed_kn: float | None = None
    duration_s: float | None = None
    depth_m: float | None = None
    heading_deg: float = 0.0
    astern_rpm: float | None = None
    hold_s: float | None = None
    dt_s: float | None = None
    spiral_steps_deg: tuple = ()
    program: object | None = None     # a shipman.io.programme.ProgrammeTable

    def __post_init__(self):
        if self.kind is None:
            self.kind = PROGRAM if self.program is not None else "turning"
        if self.rudder_deg is None and self.kind != PROGRAM:
            self.rudder_deg = 0.0 if self.kind == "straight" else DEFAULT_RUDDER_DEG
        if self.kind == "zigzag" and self.zigzag_deg is None and self.rudder_deg is not None \
                and math.isfinite(self.rudder_deg):
            self.zigzag_deg = abs(float(self.rudder_deg))

    def validate(self, ship) -> None:
        problems = []
        if self.kind == PROGRAM:
            problems += self._program_problems(ship)
        elif self.kind not in KINDS:
            problems.append(f"--manoeuvre: unknown manoeuvre {self.kind!r} (one of {', '.join(KINDS)})")
        elif self.program is not None:
            problems.append(f"--program: a programme replaces the manoeuvre; give --program "
                            f"without --manoeuvre {self.kind}")
        rmax = float(ship.rudder["max_deg"])
        if self.rudder_deg is not None and (not math.isfinite(self.rudder_deg)
                                            or abs(self.rudder_deg) > rmax + 1e-9):
            problems.append(f"--rudder: {self.rudder_deg} deg exceeds the ship's rudder limit "
                            f"rudder.max_deg = {rmax} deg")
        if self.kind in ("turning", "zigzag", "pullout", "spiral") and self.rudder_deg == 0:
            problems.append(f"--rudder: a {self.kind} needs a non-zero rudder angle")
        if self.kind == "zigzag":
            if self.zigzag_deg is None:
                problems.append("--zigzag: a zigzag needs the switching heading (e.g. --zigzag 10)")
            elif not (0 < self.zigzag_deg < 90):
                problems.append(f"--zigzag: switching heading must be in (0, 90) deg, got {self.zigzag_deg}")
        if self.rpm is not None and self.speed_kn is not None:
            problems.append("give either --rpm or --speed-kn, not both")
        if self.rpm is not None and not (self.rpm > 0 and math.isfinite(self.rpm)):
            problems.append(f"--rpm: approach propeller speed must be > 0, got {self.rpm}")
        if self.speed_kn is not None and not (self.speed_kn > 0 and math.isfinite(self.speed_kn)):
            problems.append(f"--speed-kn: must be > 0, got {self.speed_kn}")
        maxrpm = (ship.propulsion or {}).get("max_rpm")
        if maxrpm is not None and self.rpm is not None and self.rpm > maxrpm:
            problems.append(f"--rpm: {self.rpm} exceeds propulsion.max_rpm = {maxrpm}")
        if self.duration_s is not None and not (0 < self.duration_s < 1e6):
            problems.append(f"--duration: must be in (0, 1e6) s, got {self.duration_s}")
        if self.depth_m is not None:
            problem = depth_problem(self.depth_m, float(ship.particulars["T_m"]), "--depth")
            if problem:
                problems.append(problem)
        if self.kind == "stopping" and self.astern_rpm is not None:
            if not (self.astern_rpm < 0 and math.isfinite(self.astern_rpm)):
                problems.append(f"--astern-rpm: must be negative (astern), got {self.astern_rpm}")
            elif maxrpm is not None and -self.astern_rpm > maxrpm:
                problems.append(f"--astern-rpm: {self.astern_rpm} exceeds propulsion.max_rpm = "
                                f"{maxrpm} astern")
        if not (isinstance(self.heading_deg, (int, float)) and -360 <= self.heading_deg <= 360):
            problems.append(f"--heading: the initial heading must be in [-360, 360] deg from "
                            f"north, got {self.heading_deg}")
        if self.dt_s is not None and not (0 < self.dt_s <= MAX_DT_S):
            problems.append(f"--dt: must be in (0, {MAX_DT_S:g}] s, got {self.dt_s}")
        if self.hold_s is not None and not (self.hold_s > 0):
            problems.append(f"--hold: must be > 0 s, got {self.hold_s}")
        if problems:
            raise InputError(problems=problems)

    def _program_problems(self, ship) -> list[str]:
        """A programme run: the programme itself (the ship's limits) and no flag of
        the standard manoeuvres."""
        if self.program is None:
            return ["--program: give the programme file (--program FILE)"]
        out = [f"{flag}: does not apply to --program (the programme gives the rudder and rpm)"
               for flag, value in (("--rudder", self.rudder_deg), ("--zigzag", self.zigzag_deg),
                                   ("--astern-rpm", self.astern_rpm), ("--hold", self.hold_s))
               if value is not None]
        try:
            self.program.check(ship)
        except InputError as err:
            out.append(str(err))
        if self.duration_s is None and not self.program.end_s > 0:
            out.append(f"--duration: the programme {self.program.source} ends at 0 s; give "
                       f"--duration")
        return out

    def to_dict(self) -> dict:
        out = {}
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == "program" and v is not None:
                v = v.to_dict()
            if v is not None and v != ():
                out[f.name] = v
        return out


@dataclass
class ManoeuvreRun:
    manoeuvre: Manoeuvre
    result: SimResult
    approach: dict
    measures: dict = field(default_factory=dict)
    schedule: dict = field(default_factory=dict)   # spiral steps etc.


def approach_condition(ship, model, P, rpm=None, speed_kn=None, depth_m=None):
    """Propeller speed [rev/s] and steady approach speed [m/s] for straight running."""
    depth = np.inf if depth_m is None else float(depth_m)
    V = ship.design_speed_mps or 1.0
    if speed_kn is None:
        if rpm is None:
            rpm = float(ship.particulars.get("nominal_rpm", 0.0))
            if rpm <= 0:
                raise InputError("give --rpm or --speed-kn (the ship file has no particulars.nominal_rpm)")
        n = rpm / 60.0
        u = model.surge_equilibrium(n, P, depth, u_guess=V)
        return n, u
    target = speed_kn * KNOT
    from scipy.optimize import brentq

    nominal = float(ship.particulars.get("nominal_rpm", 60.0)) / 60.0
    nmax = float((ship.propulsion or {}).get("max_rpm", 4 * 60 * nominal)) / 60.0

    def f(n):
        return model.surge_equilibrium(n, P, depth, u_guess=max(V, target)) - target

    if f(nmax) < 0:
        raise InputError(f"--speed-kn: {speed_kn} kn is not reachable below the propeller limit "
                         f"({nmax * 60:.0f} rpm)")
    n = brentq(f, 1e-3, nmax, xtol=1e-10)
    return n, model.surge_equilibrium(n, P, depth, u_guess=max(V, target))


def _time_scale(ship, U):
    return ship.L / max(U, 1e-3)


def run_manoeuvre(ship, m: Manoeuvre, environment=None, params=None,
                  symmetric: bool = False, record_every: int | None = None,
                  record_half_steps: bool = False) -> ManoeuvreRun:
    """Simulate one standard manoeuvre for ``ship`` and compute its measures.

    States are recorded every ``record_every`` steps (default: about every
    second, or every L/U/20 when that is shorter).
    """
    m.validate(ship)
    model = get_model(ship.model)
    P = dict(model.parameters(ship)) if params is None else dict(params)
    if symmetric:
        P = model.symmetric_parameters(P)
    if m.depth_m is not None:
        P["depth"] = float(m.depth_m)
    n0, u0 = approach_condition(ship, model, P, m.rpm, m.speed_kn, m.depth_m)
    tL = _time_scale(ship, u0)
    dt = m.dt_s or default_dt(ship.L, u0)
    act = Actuators.from_ship(ship)
    x0 = np.zeros(N_STATES)
    x0[IU] = u0
    x0[IN] = n0
    x0[IPSI] = math.radians(m.heading_deg)
    a = math.radians(m.rudder_deg or 0.0)
    schedule = {}
    duration = m.duration_s
    if m.kind == "turning":
        duration = duration or 30 * tL
        program = prog.Constant(a, n0)
    elif m.kind == "initial_turning":
        a = math.copysign(math.radians(10.0), m.rudder_deg or 1.0)
        duration = duration or 10 * tL
        program = prog.Constant(a, n0, stop_heading_change=math.radians(12.0))
    elif m.kind == "zigzag":
        duration = duration or 25 * tL
        program = prog.Zigzag(abs(a), math.radians(m.zigzag_deg), n0,
                              first_side=math.copysign(1.0, m.rudder_deg))
    elif m.kind == "pullout":
        duration = duration or 40 * tL
        hold = m.hold_s or duration / 2
        if not hold < duration:
            raise InputError(f"--hold: the release at {hold:g} s is not before the end of the "
                             f"run at {duration:g} s; give a shorter --hold or a longer --duration")
        schedule["release_s"] = hold
        program = prog.Schedule([0.0, hold], [a, 0.0], [n0, n0])
    elif m.kind == "spiral":
        steps = np.array(m.spiral_steps_deg or _spiral_ladder(abs(m.rudder_deg)), float)
        hold = m.hold_s or 15 * tL
        times = np.arange(steps.size) * hold
        schedule.update(times_s=times.tolist(), rudder_deg=steps.tolist(), hold_s=hold)
        duration = steps.size * hold
        program = prog.Schedule(times, np.radians(steps), np.full(steps.size, n0))
    elif m.kind == "reverse_spiral":
        rmax = _steady_rate_guess(ship, model, P, u0, n0, abs(a), dt, act)
        fr = np.array([1.0, 0.7, 0.5, 0.3, 0.15, 0.05, -0.05, -0.15, -0.3, -0.5, -0.7, -1.0])
        targets = rmax * fr
        hold = m.hold_s or 15 * tL
        times = np.arange(targets.size) * hold
        schedule.update(times_s=times.tolist(), r_target_degps=np.degrees(targets).tolist(),
                        hold_s=hold)
        duration = targets.size * hold
        gain = 3.0 * tL
        program = prog.YawRateControl(times, targets, n0, gain=gain, gain_i=gain / (0.5 * tL))
    elif m.kind == "stopping":
        duration = duration or 60 * tL
        if m.astern_rpm is None:
            m.astern_rpm = -ASTERN_FRACTION * abs(n0 * 60.0)
            schedule["astern_rpm_default"] = f"-{ASTERN_FRACTION:g} x approach rpm"
        program = prog.Constant(0.0, m.astern_rpm / 60.0, stop_speed=DEAD_IN_WATER_MPS)
    elif m.kind == "straight":
        duration = duration or 20 * tL
        program = prog.Constant(a, n0)
    elif m.kind == PROGRAM:
        duration = duration or m.program.end_s
        program = m.program.schedule(n0)
    else:  # pragma: no cover - validate() rejects
        raise InputError(f"unknown manoeuvre {m.kind!r}")
    m.duration_s = float(duration)
    if record_every is None:
        record_every = max(1, int(round(min(1.0, tL / 20) / dt)))
    res = simulate(model, P, x0, program, duration, dt, act, environment=environment,
                   record_every=record_every, record_half_steps=record_half_steps)
    res.info.update(integrator="rk4", dt_s=dt)
    approach = {"rpm": n0 * 60.0, "speed_mps": u0, "speed_kn": u0 / KNOT,
                "heading_deg": m.heading_deg, "depth_m": m.depth_m}
    run = ManoeuvreRun(manoeuvre=m, result=res, approach=approach, schedule=schedule)
    if m.kind in ("straight", PROGRAM):
        run.measures = track_measures(run)
    else:
        from .analysis.summary import manoeuvre_measures
        run.measures = manoeuvre_measures(run, ship)
    return run


def track_measures(run: ManoeuvreRun) -> dict:
    """Measures of straight running (a drift test) and of a programme (member 0).

    Relative to the initial course line (through the start, along the initial
    heading): ``distance_along_course_m`` and ``lateral_deviation_m`` (positive
    to starboard of it) at the end, ``max_lateral_deviation_m`` (the largest
    magnitude); ``track_angle_deg`` the direction of the net displacement from
    the course line (positive to starboard); ``heading_change_deg`` (positive
    to starboard) and ``max_heading_change_deg`` (largest magnitude, signed);
    at the end ``final_speed_mps`` through the water, ``final_sog_mps`` and
    ``final_cog_deg`` over the ground, ``drift_angle_deg`` ``atan2(-v, u)``;
    ``approach_speed_mps``.
    """
    res = run.result
    ch = res.member(0)
    t, x, y, psi, u, v = (ch[k] for k in ("time", "x", "y", "psi", "u", "v"))
    if len(t) < 2:
        return {}
    k = len(t) - 1
    psi0 = float(psi[0])
    dx, dy = x - x[0], y - y[0]
    along = math.cos(psi0) * dx + math.sin(psi0) * dy
    lateral = -math.sin(psi0) * dx + math.cos(psi0) * dy
    dpsi = np.degrees(np.unwrap(psi) - psi0)
    g = res.ground_velocity()[0, :k + 1]
    imax = int(np.argmax(np.abs(lateral)))
    jmax = int(np.argmax(np.abs(dpsi)))
    from .io.jsonfile import jsonable
    return jsonable({
        "approach_speed_mps": float(np.hypot(u[0], v[0])),
        "final_speed_mps": float(np.hypot(u[k], v[k])),
        "final_sog_mps": float(np.hypot(g[k, 0], g[k, 1])),
        "final_cog_deg": float(np.degrees(np.arctan2(g[k, 1], g[k, 0])) % 360.0),
        "drift_angle_deg": float(np.degrees(np.arctan2(-v[k], u[k]))),
        "heading_change_deg": float(dpsi[k]),
        "max_heading_change_deg": float(dpsi[jmax]),
        "distance_along_course_m": float(along[k]),
        "lateral_deviation_m": float(lateral[k]),
        "max_lateral_deviation_m": float(lateral[imax]),
        "track_angle_deg": float(np.degrees(np.arctan2(lateral[k], along[k]))),
    })


def _spiral_ladder(a):
    base = [a, 0.7 * a, 0.45 * a, 0.25 * a, 0.1 * a, 0.04 * a, 0.0]
    down = base + [-b for b in base[-2::-1]]
    up = down[-2::-1]
    return [round(d, 2) for d in down + up]


def _steady_rate_guess(ship, model, P, u0, n0, a, dt, act):
    tL = _time_scale(ship, u0)
    x0 = np.zeros(N_STATES)
    x0[IU] = u0
    x0[IN] = n0
    res = simulate(model, P, x0, prog.Constant(a, n0), 20 * tL, dt, act)
    r = res.states[0, :, 2]
    r = r[np.isfinite(r)]
    return float(np.mean(r[-max(3, r.size // 10):]))
