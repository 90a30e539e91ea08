"""The environment: current, wind and waves as composable effects.

An :class:`Environment` is a tuple of *effects*.  Each effect lives in its own
module of pure, batched NumPy functions (:mod:`.current`, :mod:`.wind`,
:mod:`.waves`) plus one thin class that holds its named parameters and is
registered here by name (:func:`register_effect`).  Adding an effect means
adding one module with one ``@register_effect`` class and importing it at the
bottom of this file; the ``environment:`` mapping of a run config or a trial
sidecar and the CLI flags reach it by that name (:mod:`.spec`).

What the engine sees (:func:`shipman.engine.simulate`)
------------------------------------------------------
``current_velocity(t, B)``
    ``(vx_north, vy_east)`` [m/s] of the current, scalars or ``(B,)`` arrays;
    the kinematics add it: ``dx/dt = u cos psi - v sin psi + vx`` (Fossen 2021,
    Handbook of Marine Craft Hydrodynamics and Motion Control, 2nd ed., Wiley,
    sec. 10.3: relative velocity ``nu_r = nu - nu_c`` for an irrotational current).
    The state's ``u, v`` are velocities *through the water*.
``current_varies`` and ``current_acceleration(t, B)``
    For an unsteady (uniform) current the water-relative velocity gains
    ``-R(psi)^T dVc/dt`` (the engine applies it).
``forces(t, X, P)``
    External loads ``(B, 4)`` in the body frame: X [N] forward, Y [N] to
    starboard, K [N m] starboard side down, N [N m] bow to starboard.  Every
    force effect receives the current at ``t`` so that it can form the ship's
    *ground* velocity (wind: relative wind = true wind - ground velocity).

Parameters
----------
Each effect carries a small dict of named parameters (``effect.params``),
scalars or ``(batch,)`` arrays, broadcast against the batch: ``current``:
``speed_mps, set_deg``; ``wind``: ``speed_mps, from_deg, scale``; ``waves``:
``height_m, from_deg, scale``.  :meth:`Environment.with_parameters` returns a
new environment with some replaced (a diagnosis fits current speed and set per
batch member that way); :meth:`Environment.parameters` lists them.

Ship geometry (windage areas, waterline, L, B, T) is bound once, at
construction: ``Environment.for_ship(ship, effects)`` or ``env.bind(ship)``.

Conventions (docs/index.md): current *set* = direction it flows towards; wind
and waves: direction they come *from*; all clockwise from north in degrees at
the interfaces, SI inside.
"""

from __future__ import annotations

import copy
from typing import Any, ClassVar, Iterable, Mapping, Sequence

import numpy as np

from ..errors import InputError

__all__ = ["Effect", "Environment", "PreparedEffect", "GridCurrent", "PreparedEnvironment",
           "register_effect", "get_effect", "effect_names",
           "environment_from_mapping", "environment_from_flags", "parse_current",
           "parse_wind", "parse_waves"]


class Effect:
    """Base class of the environmental effects (see the module docstring).

    Subclasses set :attr:`name` (the registry key, also the key of the
    ``environment:`` mapping), :attr:`parameter_names`, and implement the
    hooks they need:

    - current-like effects: ``provides_current = True`` and
      :meth:`velocity` (and :meth:`acceleration` if :attr:`varies`);
    - force effects: ``provides_forces = True`` and :meth:`forces`;
    - :meth:`bind` to take ship geometry, :meth:`mirrored` for the
      port/starboard mirror image, :meth:`to_dict` for summaries,
      :meth:`from_config` to build one from a mapping (and optionally
      :meth:`from_flag` from a CLI string).
    """

    name: ClassVar[str] = ""
    parameter_names: ClassVar[tuple[str, ...]] = ()
    provides_current: ClassVar[bool] = False
    provides_forces: ClassVar[bool] = False
    #: True when the effect needs ship geometry (``bind``) before ``forces``
    needs_ship: ClassVar[bool] = False

    def __init__(self, **params):
        unknown = [k for k in params if k not in self.parameter_names]
        if unknown:
            raise InputError(f"{self.name}: unknown parameter(s) {', '.join(unknown)} "
                             f"(known: {', '.join(self.parameter_names)})")
        self.params: dict[str, Any] = {k: _param(v) for k, v in params.items()}
        self.bound = not self.needs_ship

    # --- composition -------------------------------------------------------------
    def bind(self, ship) -> "Effect":
        """A copy with the ship's geometry bound (default: unchanged)."""
        return self

    def with_params(self, **values) -> "Effect":
        """A copy with some parameters replaced (scalars or ``(batch,)`` arrays)."""
        unknown = [k for k in values if k not in self.parameter_names]
        if unknown:
            raise InputError(f"{self.name}: unknown parameter(s) {', '.join(unknown)} "
                             f"(known: {', '.join(self.parameter_names)})")
        new = copy.copy(self)
        new.params = dict(self.params)
        new.params.update({k: _param(v) for k, v in values.items()})
        return new

    def mirrored(self) -> "Effect":
        """The mirror image about the north axis (east -> west): directions d -> -d."""
        raise NotImplementedError(f"{self.name}: no mirror image defined")

    # --- preparation for a run -----------------------------------------------------
    def prepare(self, times: np.ndarray, B: int) -> "PreparedEffect":
        """The effect evaluated on a run's time grid ``times`` [s] (the engine's half
        steps) for a batch of ``B``; the default evaluates the time-dependent hooks
        at ``times[k]`` when asked.  Effects with costly time dependence (tables,
        logged series) override it and tabulate once; a current that varies in time
        is tabulated here."""
        if self.provides_current and self.varies:
            vel = [self.velocity(float(t), B) for t in times]
            acc = [self.acceleration(float(t), B) for t in times]
            col = lambda rows, i: np.array([np.broadcast_to(r[i], (B,)) for r in rows])  # noqa: E731
            return GridCurrent(self, times, B, col(vel, 0), col(vel, 1), col(acc, 0), col(acc, 1))
        return PreparedEffect(self, times, B)

    # --- current hooks -------------------------------------------------------------
    varies: bool = False

    def velocity(self, t: float, B: int):
        """``(vx_north, vy_east)`` [m/s] at time ``t`` [s]."""
        return 0.0, 0.0

    def acceleration(self, t: float, B: int):
        """``d(vx, vy)/dt`` [m/s^2] at time ``t`` [s]."""
        return 0.0, 0.0

    # --- force hook ----------------------------------------------------------------
    def forces(self, t: float, X: np.ndarray, current) -> np.ndarray:
        """Body-frame loads ``(B, 4)``: X [N], Y [N], K [N m], N [N m]."""
        return np.zeros((X.shape[0], 4))

    # --- description ---------------------------------------------------------------
    def to_dict(self) -> dict:
        out = {"effect": self.name}
        out.update({k: _jsonable(v) for k, v in self.params.items()})
        return out

    def describe(self) -> str:
        return self.name

    @classmethod
    def from_config(cls, config: Mapping, path: str) -> "Effect":
        """Build the effect from a mapping; ``path`` names it in messages."""
        raise InputError(f"{path}: {cls.name} cannot be configured from a mapping")

    @classmethod
    def from_flag(cls, text: str, flag: str) -> "Effect":
        """Build the effect from a CLI string (e.g. ``0.5@070``)."""
        raise InputError(f"{flag}: {cls.name} has no command-line form")

    def __repr__(self) -> str:
        ps = ", ".join(f"{k}={_short(v)}" for k, v in self.params.items())
        return f"{type(self).__name__}({ps})"


class PreparedEffect:
    """An effect bound to a run's time grid (see :meth:`Effect.prepare`).

    ``velocity(k)``, ``acceleration(k)`` and ``forces(k, X, current)`` are the
    effect's hooks at grid index ``k``.
    """

    def __init__(self, effect: Effect, times: np.ndarray, B: int):
        self.effect, self.times, self.B = effect, times, B

    def velocity(self, k: int):
        return self.effect.velocity(float(self.times[k]), self.B)

    def acceleration(self, k: int):
        return self.effect.acceleration(float(self.times[k]), self.B)

    def forces(self, k: int, X: np.ndarray, current) -> np.ndarray:
        return self.effect.forces(float(self.times[k]), X, current)


class GridCurrent(PreparedEffect):
    """A current tabulated on the grid: ``vx, vy`` (and accelerations) of shape
    ``(n_grid,)``, ``(n_grid, B)``, or ``(B,)``/scalars when constant in time."""

    def __init__(self, effect, times, B, vx, vy, ax=None, ay=None, constant=False):
        super().__init__(effect, times, B)
        self.vx, self.vy, self.ax, self.ay, self.constant = vx, vy, ax, ay, constant

    def velocity(self, k):
        if self.constant:
            return self.vx, self.vy
        return self.vx[k], self.vy[k]

    def acceleration(self, k):
        if self.ax is None:
            return 0.0, 0.0
        return self.ax[k], self.ay[k]


class PreparedEnvironment:
    """An :class:`Environment` on a run's half-step grid ``t0 + k dt/2``.

    What the engine asks at every RK4 stage: ``current(k)``,
    ``current_acceleration(k)`` (when :attr:`current_varies`) and ``forces(k, X, P)``.
    """

    def __init__(self, env: "Environment", times: np.ndarray, B: int):
        self.times = times
        self.B = B
        self._currents = [e.prepare(times, B) for e in env._currents]
        self._forcing = [(e, e.prepare(times, B)) for e in env._forcing]
        self.has_current = bool(self._currents)
        self.has_forces = bool(self._forcing)
        self.current_varies = env.current_varies

    def current(self, k: int):
        """Sum of the currents ``(vx_north, vy_east)`` [m/s] at grid index ``k``."""
        if len(self._currents) == 1:
            return self._currents[0].velocity(k)
        vx, vy = 0.0, 0.0
        for e in self._currents:
            a, b = e.velocity(k)
            vx = vx + a
            vy = vy + b
        return vx, vy

    def current_at(self, ks) -> tuple:
        """The current ``(vx, vy)`` at grid indices ``ks`` (n,), as arrays
        broadcastable to ``(B, n)``."""
        ks = np.asarray(ks, int)
        vx = np.zeros((self.B, ks.size))
        vy = np.zeros((self.B, ks.size))
        for e in self._currents:
            if isinstance(e, GridCurrent) and e.constant:
                vx += np.reshape(np.broadcast_to(e.vx, (self.B,)), (self.B, 1))
                vy += np.reshape(np.broadcast_to(e.vy, (self.B,)), (self.B, 1))
            elif isinstance(e, GridCurrent):
                vx += np.broadcast_to(e.vx[ks].reshape(ks.size, -1), (ks.size, self.B)).T
                vy += np.broadcast_to(e.vy[ks].reshape(ks.size, -1), (ks.size, self.B)).T
            else:
                for j, k in enumerate(ks):
                    a, b = e.velocity(int(k))
                    vx[:, j] += a
                    vy[:, j] += b
        return vx, vy

    def current_acceleration(self, k: int):
        ax, ay = 0.0, 0.0
        for e in self._currents:
            if e.effect.varies:
                a, b = e.acceleration(k)
                ax = ax + a
                ay = ay + b
        return ax, ay

    def forces(self, k: int, X: np.ndarray, P: Mapping | None = None) -> np.ndarray:
        """Sum of the body-frame loads ``(B, 4)`` [N, N, N m, N m] at grid index ``k``."""
        vc = self.current(k) if self.has_current else (0.0, 0.0)
        tau = None
        for e, prepared in self._forcing:
            if not e.bound:
                raise InputError(f"the {e.name} effect needs the ship's geometry: build the "
                                 f"environment with Environment.for_ship(ship, ...) or env.bind(ship)")
            f = prepared.forces(k, X, vc)
            tau = f if tau is None else tau + f
        return tau


def _param(v):
    a = np.asarray(v, dtype=float)
    return float(a) if a.ndim == 0 else a


def _short(v):
    return f"{v:g}" if isinstance(v, float) else f"array{np.shape(v)}"


def _jsonable(v):
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    return v


# ---------------------------------------------------------------------------
# registry
# ---------------------------------------------------------------------------

_EFFECTS: dict[str, type[Effect]] = {}


def register_effect(cls: type[Effect]) -> type[Effect]:
    """Class decorator: make an effect available by its ``name``."""
    if not cls.name:
        raise ValueError(f"{cls.__name__} has no name")
    _EFFECTS[cls.name] = cls
    return cls


def get_effect(name: str) -> type[Effect]:
    try:
        return _EFFECTS[name]
    except KeyError:
        raise InputError(f"unknown environmental effect {name!r}; known: {', '.join(effect_names())}")


def effect_names() -> list[str]:
    return sorted(_EFFECTS)


# ---------------------------------------------------------------------------
# the environment
# ---------------------------------------------------------------------------

class Environment:
    """A composition of effects (module docstring).

    Parameters
    ----------
    effects : sequence of Effect
        Currents add up; forces add up.
    ship : shipman.io.ship.Ship, optional
        The ship whose geometry the effects are bound to (see :meth:`for_ship`).
    """

    def __init__(self, effects: Sequence[Effect] = (), ship=None):
        effects = tuple(effects)
        for e in effects:
            if not isinstance(e, Effect):
                raise TypeError(f"not an environmental effect: {e!r}")
        self.effects = effects
        self.ship = ship
        self._currents = tuple(e for e in effects if e.provides_current)
        self._forcing = tuple(e for e in effects if e.provides_forces)

    @classmethod
    def for_ship(cls, ship, effects: Iterable[Effect] | Mapping | None = ()) -> "Environment":
        """Bind ``effects`` (effects, or an ``environment:`` mapping) to ``ship``."""
        if isinstance(effects, Mapping):
            effects = environment_from_mapping(effects).effects
        elif isinstance(effects, Environment):
            effects = effects.effects
        return cls([e.bind(ship) for e in (effects or ())], ship=ship)

    def bind(self, ship) -> "Environment":
        """The same effects bound to ``ship`` (cheap; binding twice is harmless)."""
        return Environment.for_ship(ship, self.effects)

    def for_trial(self, trial) -> "Environment":
        """Resolve effects that stand for what a trial log recorded (``--wind logged``)."""
        effects = [e.resolve(trial) if hasattr(e, "resolve") else e for e in self.effects]
        return Environment(effects, ship=None).bind(self.ship) if self.ship is not None \
            else Environment(effects)

    def for_members(self, trials) -> "Environment":
        """Resolve effects that stand for what the logs recorded, one log per batch
        member (``trials[i]`` is member ``i``'s): a batch may hold several trials."""
        if not self.needs_trial:
            return self
        effects = [e.resolve_members(trials) if hasattr(e, "resolve") else e for e in self.effects]
        env = Environment(effects, ship=None)
        return env.bind(self.ship) if self.ship is not None else env

    @property
    def needs_trial(self) -> bool:
        """True if an effect stands for logged data (resolve with :meth:`for_trial`)."""
        return any(hasattr(e, "resolve") for e in self.effects)

    # --- access --------------------------------------------------------------------
    def __iter__(self):
        return iter(self.effects)

    def __len__(self):
        return len(self.effects)

    def __contains__(self, name) -> bool:
        return any(e.name == name for e in self.effects)

    def __getitem__(self, name: str) -> Effect:
        for e in self.effects:
            if e.name == name:
                return e
        raise KeyError(name)

    @property
    def is_calm(self) -> bool:
        return not self.effects

    # --- a run ----------------------------------------------------------------------
    def prepare(self, t0: float, dt: float, nsteps: int, B: int) -> PreparedEnvironment:
        """This environment on the engine's half-step grid ``t0 + k dt/2``,
        ``k = 0 .. 2 nsteps + 2``, for a batch of ``B``."""
        return PreparedEnvironment(self, t0 + np.arange(2 * nsteps + 3) * (dt / 2.0), B)

    # --- current (kinematics) ------------------------------------------------------
    @property
    def current_varies(self) -> bool:
        return any(e.varies for e in self._currents)

    def current_velocity(self, t: float, B: int | None = None):
        """Sum of the currents ``(vx_north, vy_east)`` [m/s] at ``t`` [s]."""
        vx, vy = 0.0, 0.0
        for e in self._currents:
            a, b = e.velocity(t, B)
            vx = vx + a
            vy = vy + b
        return vx, vy

    def current_acceleration(self, t: float, B: int | None = None):
        ax, ay = 0.0, 0.0
        for e in self._currents:
            if e.varies:
                a, b = e.acceleration(t, B)
                ax = ax + a
                ay = ay + b
        return ax, ay

    def current_velocity_series(self, t, member: int = 0):
        """Current ``(vx, vy)`` [m/s] at each time of ``t`` for batch member ``member``."""
        t = np.asarray(t, dtype=float)
        vx = np.zeros(t.shape)
        vy = np.zeros(t.shape)
        for k, tk in enumerate(t.ravel()):
            a, b = self.current_velocity(float(tk), None)
            vx.flat[k] = _member(a, member)
            vy.flat[k] = _member(b, member)
        return vx, vy

    # --- forces --------------------------------------------------------------------
    def forces(self, t: float, X: np.ndarray, P: Mapping | None = None) -> np.ndarray:
        """Sum of the body-frame loads ``(B, 4)`` [N, N, N m, N m] at ``t``."""
        B = X.shape[0]
        tau = np.zeros((B, 4))
        if not self._forcing:
            return tau
        vc = self.current_velocity(t, B)
        for e in self._forcing:
            if not e.bound:
                raise InputError(f"the {e.name} effect needs the ship's geometry: build the "
                                 f"environment with Environment.for_ship(ship, ...) or env.bind(ship)")
            tau += e.forces(t, X, vc)
        return tau

    # --- parameters ----------------------------------------------------------------
    def parameters(self) -> dict[str, dict]:
        """``{effect name: {parameter: value}}`` (values scalars or ``(batch,)`` arrays)."""
        return {e.name: dict(e.params) for e in self.effects}

    def with_parameters(self, values: Mapping[str, Mapping]) -> "Environment":
        """A new environment with parameters replaced, e.g.
        ``env.with_parameters({'current': {'speed_mps': np.array([...])}})``."""
        names = [e.name for e in self.effects]
        unknown = [k for k in values if k not in names]
        if unknown:
            raise InputError(f"no effect {', '.join(map(repr, unknown))} in this environment "
                             f"(has: {', '.join(names) or 'none'})")
        new = [e.with_params(**values[e.name]) if e.name in values else e for e in self.effects]
        return Environment(new, ship=self.ship)

    def mirrored(self) -> "Environment":
        """The port/starboard mirror image about the north axis (directions d -> -d)."""
        return Environment([e.mirrored() for e in self.effects], ship=self.ship)

    def __add__(self, other: "Environment") -> "Environment":
        return Environment(self.effects + tuple(other.effects), ship=self.ship or other.ship)

    # --- description ---------------------------------------------------------------
    def to_dict(self) -> dict:
        """JSON-ready description: ``{effect name: {...}}`` (``{}`` for calm water)."""
        out: dict = {}
        for e in self.effects:
            d = e.to_dict()
            key = e.name
            k = 2
            while key in out:
                key = f"{e.name}_{k}"
                k += 1
            out[key] = d
        return out

    def describe(self) -> str:
        """One line for reports, e.g. ``current 0.50 m/s towards 070 deg; wind ...``."""
        return "; ".join(e.describe() for e in self.effects) if self.effects else "calm, no current"

    def __repr__(self) -> str:
        return f"Environment({', '.join(map(repr, self.effects))})"


def _member(a, i):
    a = np.asarray(a, dtype=float)
    return float(a) if a.ndim == 0 else float(a[i])


# the effects (each registers itself) and the spec parser
from . import current, wind, waves, steady_force  # noqa: E402,F401
from .spec import (environment_from_flags, environment_from_mapping, parse_current,  # noqa: E402
                   parse_waves, parse_wind)
