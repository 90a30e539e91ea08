"""The compiled replay kernel agrees with the NumPy engine, and falls back where it must.

The NumPy engine (:func:`shipman.engine.simulate`) is the reference.  Every bundled
trial is replayed with its ship through both, with per-member coefficients and
water depths and with currents, steady forces, winds and waves; states must agree to
1e-10 of their scale (positions: of the track length; roll rate and heel: of
1 rad(/s)), members must fail at the same instant for the same reason, and
unsupported cases must give the engine's result exactly.
"""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from shipman import kernels
from shipman.engine import Actuators, simulate
from shipman.environment import Environment, parse_waves
from shipman.environment.current import Current, LinearCurrent, TableCurrent
from shipman.environment.steady_force import SteadyForce
from shipman.environment.waves import Waves
from shipman.environment.wind import LoggedWind, MemberWind, Wind
from shipman.errors import InputError
from shipman.io.ship import load_ship
from shipman.io.trial import read_trial
from shipman.models import get_model
from shipman.programs import MemberSeries
from shipman.replay import initial_state, replay, replay_dt
from shipman.state import IDELTA, IN, IP, IPHI, IPSI, IR, IU, IV, IX, IY

ROOT = Path(__file__).resolve().parents[2]
TRIALS = sorted((ROOT / "trials" / "concealed").glob("*.csv")) + \
    sorted((ROOT / "trials" / "tran2014").glob("*.csv"))
FRT_RUN = ROOT.parent / "shared" / "data" / "frt-ds-esso" / "data" / "turning" / \
    "turn_14-Sep-2020_14_16_04.csv"
FRT_COLUMNS = ROOT / "trials" / "frt-ds-esso" / "columns.yaml"
B = 4
TOL = 1e-10

needs_numba = pytest.mark.skipif(not kernels.numba_available(),
                                 reason='numba is not installed (pip install -e ".[fast]")')


# --------------------------------------------------------------------------- helpers
def _ship_of(trial_path):
    side = yaml.safe_load(trial_path.with_suffix(".yaml").read_text())
    return load_ship(ROOT / side["trial"]["ship"])


def _case(ship, trial, batch=B, seed=0, depth=True):
    """Model, per-member parameters, initial states, logs, duration and step of a replay."""
    model = get_model(ship.model)
    P = dict(model.parameters(ship))
    rng = np.random.default_rng(seed)
    for k, v in ship.coefficients.items():       # every coefficient differs between members
        if k in P and isinstance(P[k], float):
            f = 1.0 + 0.02 * rng.standard_normal(batch)
            f[0] = 1.0
            P[k] = P[k] * f
    if depth:
        T = float(ship.particulars["T_m"])
        P["depth"] = np.array([np.inf, 4.0 * T, 2.0 * T, 1.3 * T, 1.6 * T, 3 * T][:batch])
    x0, _ = initial_state(trial)
    X0 = np.repeat(x0[None], batch, axis=0)
    rel = trial.time - trial.time[0]
    logs = [(rel, trial.delta, trial.n)] * batch
    return model, P, X0, logs, float(rel[-1]), replay_dt(ship, trial, float(x0[IU]))


def _engine(model, P, X0, logs, duration, dt, env=None):
    return simulate(model, P, X0, MemberSeries(logs), duration, dt, Actuators(1.0, 1.0),
                    environment=env, t0=0.0, record_half_steps=True)


def _kernel(model, P, X0, logs, duration, dt, env=None):
    from shipman.kernels.driver import simulate_compiled
    res = simulate_compiled(model, P, X0, logs, duration, dt, env)
    assert res is not None and res.info.get("kernel") == "numba"
    return res


def _scales(S, L):
    """Per-column scales of one member's records (finite rows)."""
    path = float(np.sum(np.hypot(np.diff(S[:, IX]), np.diff(S[:, IY]))))
    speed = float(np.max(np.hypot(S[:, IU], S[:, IV])))
    return {IX: max(path, L), IY: max(path, L), IU: speed, IV: speed,
            IR: max(float(np.max(np.abs(S[:, IR]))), speed / L),
            IPSI: max(1.0, float(np.ptp(S[:, IPSI]))), IP: 1.0, IPHI: 1.0}


def assert_agree(a, b, L):
    """``b`` (kernel) agrees with ``a`` (engine); returns the largest relative difference."""
    assert np.array_equal(a.time, b.time)
    assert a.states.shape == b.states.shape and a.dt == b.dt
    assert np.array_equal(np.isnan(a.states), np.isnan(b.states))
    worst = 0.0
    for i in range(a.batch):
        Sa, Sb = a.states[i], b.states[i]
        fin = np.isfinite(Sa[:, IU])
        if fin.sum() < 2:
            continue
        for col, s in _scales(Sa[fin], L).items():
            d = float(np.max(np.abs(Sa[fin, col] - Sb[fin, col]))) / s
            assert d <= TOL, (i, col, d)
            worst = max(worst, d)
        assert np.array_equal(Sa[fin][:, [IDELTA, IN]], Sb[fin][:, [IDELTA, IN]])
    for sa, sb in zip(a.status, b.status):
        assert (sa.ok, sa.reason, sa.t, sa.stopped) == (sb.ok, sb.reason, sb.t, sb.stopped)
        if sa.state is not None:
            va = np.array(list(sa.state.values()))
            vb = np.array(list(sb.state.values()))
            assert np.allclose(va, vb, rtol=1e-8, atol=1e-12, equal_nan=True)
    if a.current is None:
        assert b.current is None
    else:
        for ca, cb in zip(a.current, b.current):
            assert np.array_equal(np.broadcast_to(ca, cb.shape), cb)
    return worst


def _environment(kind, ship, trial, x0, batch=B):
    """The effects of a variant, scaled to the ship (speed U, length L, mass m)."""
    U = float(np.hypot(x0[IU], x0[IV])) or 1.0
    L = float(ship.L)
    m = float(ship.mass_kg)
    T = float(trial.time[-1] - trial.time[0])
    k = np.arange(batch, dtype=float)
    if kind == "currents":
        const = Current(speed_mps=0.08 * U * k, set_deg=40.0 + 70.0 * k)
        table = TableCurrent([0.0, T / 3, T], [0.03 * U, 0.12 * U, 0.06 * U], [30.0, 350.0, 80.0])
        return Environment([const, table])
    if kind in ("forces", "isherwood"):
        options = {"coefficients": "isherwood"} if kind == "isherwood" else None
        wind = Wind(speed_mps=15.0 * math.sqrt(L / 320.0) * (1.0 + 0.2 * k),
                    from_deg=300.0 - 50.0 * k, windage_options=options)
        force = SteadyForce(fx_N=2e-4 * m * np.cos(k), fy_N=2e-4 * m * np.sin(k + 1.0))
        current = Current(speed_mps=0.05 * U, set_deg=120.0)
        return Environment.for_ship(ship, [current, force, wind])
    return None


# --------------------------------------------------------------------------- agreement
@needs_numba
@pytest.mark.parametrize("kind", ["calm", "currents", "forces", "isherwood"])
@pytest.mark.parametrize("path", TRIALS, ids=[f"{p.parent.name}/{p.stem}" for p in TRIALS])
def test_bundled_trials_agree(path, kind):
    """Every bundled trial's model (tanker, mmg, the 4-DOF mmg4 of the S-175 trials) is
    compiled and agrees; with Isherwood wind coefficients, which the kernel lacks, the
    replay falls back to the engine, unchanged (over the first 300 s: it is exact)."""
    ship = _ship_of(path)
    trial = read_trial(path)
    model, P, X0, logs, duration, dt = _case(ship, trial)
    env = _environment(kind, ship, trial, X0[0])
    if kind == "isherwood":
        duration = min(duration, 300.0)
    a = _engine(model, P, X0, logs, duration, dt, env)
    assert all(s.ok for s in a.status)
    assert kernels.supported(model, P, env) == (kind != "isherwood")
    if kind == "isherwood":
        c = kernels.simulate_replay(model, P, X0, logs, duration, dt, Actuators(1.0, 1.0), env)
        assert "kernel" not in c.info
        assert np.array_equal(a.states, c.states, equal_nan=True)
        return
    b = _kernel(model, P, X0, logs, duration, dt, env)
    assert_agree(a, b, float(ship.L))


@needs_numba
def test_logged_wind_agrees():
    path = ROOT / "trials" / "concealed" / "wind_logged.csv"
    ship = _ship_of(path)
    trial = read_trial(path)
    model, P, X0, logs, duration, dt = _case(ship, trial)
    env = Environment.for_ship(ship, [LoggedWind(scale=np.array([1.0, 0.5, 1.5, 2.0]))])
    for e in (env.for_trial(trial), env.for_members([trial] * B)):
        assert_agree(_engine(model, P, X0, logs, duration, dt, e),
                     _kernel(model, P, X0, logs, duration, dt, e), float(ship.L))


#: the diagnosis' cases: a trial and its ship (mmg, vbg_tanker, the 4-DOF mmg4)
DIAGNOSIS_TRIALS = {"mmg": ("concealed/current_turning.csv", "kvlcc2.yaml"),
                    "vbg_tanker": ("tran2014/zigzag.csv", "esso_190k.yaml"),
                    "mmg4": ("concealed/wind_unlogged.csv", "s175.yaml")}


def _unlogged_wind(ship, options=None):
    """The diagnosis' unlogged wind (candidates._unlogged_wind_apply): per member, loads
    beyond those of still air; member 2 feels no wind (its loads are exactly zero)."""
    L = float(ship.L)
    speed = 15.0 * math.sqrt(L / 320.0) * np.array([0.4, 1.0, 0.0, 1.6])
    return Wind(speed_mps=speed, from_deg=np.array([0.0, 95.0, 0.0, 212.0]),
                windage_options=options, beyond_still_air=True).bind(ship)


@needs_numba
@pytest.mark.parametrize("name", list(DIAGNOSIS_TRIALS))
def test_diagnosis_effects_agree_or_fall_back(name):
    """The diagnosis' tidal current (linear in time, per member) and its unlogged wind
    (loads beyond those of the ship's own motion through still air, per member, with a
    member in no wind) are compiled and agree, alone and together, for every model of
    the kernel (mmg4: the still air's roll moment K too); the still-air loads do
    matter; with Isherwood coefficients the same wind runs in the engine, unchanged."""
    trial_file, ship_file = DIAGNOSIS_TRIALS[name]
    ship = load_ship(ROOT / "ships" / ship_file)
    trial = read_trial(ROOT / "trials" / trial_file)
    model, P, X0, logs, duration, dt = _case(ship, trial)
    assert model.name == name
    L = float(ship.L)
    tidal = LinearCurrent.from_components(np.array([0.1, -0.2, 0.0, 0.3]), np.array([0.2, 0.1, 0.0, -0.1]),
                                          np.array([-0.1, 0.3, 0.0, 0.2]), np.array([0.4, 0.0, 0.0, 0.1]),
                                          np.full(4, duration))
    wind = _unlogged_wind(ship)
    runs = {}
    for key, effects in (("tidal", [tidal]), ("wind", [wind]), ("both", [tidal, wind])):
        env = Environment.for_ship(ship, effects)
        assert kernels.use_kernel(model, P, env), key
        a = _engine(model, P, X0, logs, duration, dt, env)
        assert all(s.ok for s in a.status), key
        runs[key] = b = _kernel(model, P, X0, logs, duration, dt, env)
        assert_agree(a, b, L)
    # the member in no wind feels nothing: it replays as in calm water, bit for bit
    calm = _kernel(model, P, X0, logs, duration, dt)
    assert np.array_equal(runs["wind"].states[2], calm.states[2], equal_nan=True)
    assert np.nanmax(np.abs(runs["wind"].states[[0, 1, 3]][..., [IX, IY]]
                            - calm.states[[0, 1, 3]][..., [IX, IY]])) > 1e3 * TOL * L
    # without the still-air subtraction the windy members go elsewhere
    full = wind.with_params()
    full.beyond_still_air = False
    whole = _kernel(model, P, X0, logs, duration, dt, Environment([full]))
    assert np.nanmax(np.abs(whole.states[..., [IX, IY]] - runs["wind"].states[..., [IX, IY]])) \
        > 1e3 * TOL * L
    if name == "mmg4":
        assert np.nanmax(np.abs(runs["wind"].states[:, :, IPHI] - calm.states[:, :, IPHI])) > 1e3 * TOL
    # the fallback: the same unlogged wind with Isherwood coefficients, which the kernel lacks
    short = min(duration, 300.0)
    env = Environment.for_ship(ship, [tidal, _unlogged_wind(ship, {"coefficients": "isherwood"})])
    assert not kernels.supported(model, P, env)
    a = _engine(model, P, X0, logs, short, dt, env)
    c = kernels.simulate_replay(model, P, X0, logs, short, dt, Actuators(1.0, 1.0), env)
    assert "kernel" not in c.info and np.array_equal(a.states, c.states, equal_nan=True)


@needs_numba
@pytest.mark.skipif(not FRT_RUN.exists(), reason=f"real data not present: {FRT_RUN}")
def test_real_free_running_run_agrees():
    """10-Hz FRT-DS-ESSO turning run: true wind, apparent wind, and both mixed per member."""
    ship = load_ship(ROOT / "ships" / "esso_osaka_model.yaml")
    trial = read_trial(FRT_RUN, columns=FRT_COLUMNS)
    model, P, X0, logs, duration, dt = _case(ship, trial, depth=False)
    true = Environment.for_ship(ship, [LoggedWind()]).for_trial(trial)
    rel = Environment.for_ship(ship, [LoggedWind(prefer="relative")]).for_trial(trial)
    mixed = Environment([MemberWind([true["wind_series"], rel["relative_wind"]] * 2,
                                    scale=np.array([1.0, 1.0, 0.5, 1.5]))]).bind(ship)
    for env in (None, true, rel, mixed):
        assert_agree(_engine(model, P, X0, logs, duration, dt, env),
                     _kernel(model, P, X0, logs, duration, dt, env), float(ship.L))


def _mmg4_members(ship, P, B_):
    """Per-member mmg4 parameters exercising every term the S-175 file leaves at zero
    (roll-rate hull terms, k2, the asymmetric wake terms, extra roll damping) and a
    member with G off midship."""
    rng = np.random.default_rng(7)
    P = dict(P)
    for k, scale in (("Yp", 1e-4), ("Kp", 2e-6), ("cpv", 0.05), ("cpr", 0.05), ("k2", 0.05)):
        P[k] = P[k] + scale * rng.standard_normal(B_)
    P["roll_damping_ratio"] = np.linspace(0.0, 0.15, B_)
    P["xG"] = np.linspace(0.0, -0.02 * float(ship.L), B_)
    return P


@needs_numba
def test_mmg4_members_with_wind_agree():
    """S-175 (mmg4) zigzag, every coefficient per member, a per-member true wind with
    its roll moment K, a steady force and a tidal current: the heel and roll rate agree
    to 1e-10, and the wind's roll moment does matter (the test would notice its loss)."""
    path = ROOT / "trials" / "concealed" / "sparse_latlon_zigzag.csv"
    ship = _ship_of(path)
    trial = read_trial(path)
    model, P, X0, logs, duration, dt = _case(ship, trial)
    assert model.name == "mmg4"
    P = _mmg4_members(ship, P, B)
    m = float(ship.mass_kg)
    k = np.arange(B, dtype=float)
    wind = Wind(speed_mps=np.array([12.0, 25.0, 18.0, 30.0]), from_deg=np.array([80.0, 270.0, 10.0, 135.0]),
                scale=np.array([1.0, 1.5, 0.5, 2.0]))
    force = SteadyForce(fx_N=1e-4 * m * np.cos(k), fy_N=1e-4 * m * np.sin(k + 1.0))
    tidal = LinearCurrent.from_components(np.array([0.1, -0.2, 0.0, 0.3]), np.array([0.2, 0.1, 0.0, -0.1]),
                                          np.array([-0.1, 0.3, 0.0, 0.2]), np.array([0.4, 0.0, 0.0, 0.1]),
                                          np.full(B, duration))
    env = Environment.for_ship(ship, [tidal, force, wind])
    assert kernels.use_kernel(model, P, env)
    a = _engine(model, P, X0, logs, duration, dt, env)
    assert all(s.ok for s in a.status)
    assert_agree(a, _kernel(model, P, X0, logs, duration, dt, env), float(ship.L))
    # the same run without the wind's roll moment (CK = 0) heels differently
    bound = env.effects[-1]
    no_k = bound.with_params()
    no_k.windage, no_k.bound = dataclasses.replace(bound.windage, kappa=0.0), True
    c = _engine(model, P, X0, logs, duration, dt, Environment([tidal, force, no_k]))
    assert np.nanmax(np.abs(a.states[:, :, IPHI] - c.states[:, :, IPHI])) > 1e3 * TOL


@needs_numba
def test_mmg4_accelerations_agree():
    """The compiled mmg4 right-hand side against MMG4.accelerations at scattered states
    (large heel and roll rate, drift, astern, at rest, propeller reversed), with loads."""
    from shipman.kernels import jit
    from shipman.engine import broadcast_params
    from shipman.kernels.pack import model_code, pack_model
    ship = load_ship(ROOT / "ships" / "s175.yaml")
    model = get_model(ship.model)
    n_ = 64
    rng = np.random.default_rng(3)
    P = {k: (v * (1.0 + 0.05 * rng.standard_normal(n_)) if isinstance(v, float) else v)
         for k, v in model.parameters(ship).items()}
    P = _mmg4_members(ship, P, n_)
    P["depth"] = np.where(np.arange(n_) % 3 == 0, np.inf, 2.0 * float(ship.particulars["T_m"]))
    c = model.prepare(broadcast_params(P, n_))
    rows, _ = pack_model(model_code(model, P), c, n_, np.zeros(n_, bool))
    X = np.zeros((n_, 10))
    X[:, IU] = rng.uniform(-2.0, 9.0, n_)
    X[:, IV] = rng.uniform(-2.0, 2.0, n_)
    X[:, IR] = rng.uniform(-0.03, 0.03, n_)
    X[:, IP] = rng.uniform(-0.05, 0.05, n_)
    X[:, IPHI] = rng.uniform(-0.5, 0.5, n_)
    X[:2, [IU, IV, IR]] = 0.0
    delta = rng.uniform(-0.6, 0.6, n_)
    n = rng.uniform(-1.0, 2.0, n_)
    m = float(ship.mass_kg)
    tau = rng.standard_normal((n_, 4)) * np.array([1e-4 * m, 1e-4 * m, 1e-3 * m, 1e-2 * m])
    ref = model.accelerations(X, delta, n, c, tau)
    got = np.array([jit._mmg4_accelerations(X[i, IU], X[i, IV], X[i, IR], X[i, IP], X[i, IPHI],
                                            delta[i], n[i], rows[i], *tau[i])
                    for i in range(n_)])
    scale = np.max(np.abs(ref), axis=0)
    assert np.all(np.abs(got - ref) <= 1e-12 * scale), np.max(np.abs(got - ref) / scale, axis=0)


#: a drift-coefficient table (ship file ``waves.drift_coefficients``), given for chi in
#: [0, 180] deg and so mirrored to the port side
DRIFT_TABLE = {"lambda_over_L": [0.3, 0.6, 1.0, 1.5], "chi_deg": [0.0, 45.0, 90.0, 135.0, 180.0],
               "CXW": [[1.0, 0.5, 0.0, -1.0, -2.0], [0.8, 0.4, 0.0, -2.0, -4.0],
                       [0.5, 0.2, 0.0, -3.0, -6.0], [0.2, 0.1, 0.0, -1.0, -2.0]],
               "CYW": [[0.0, 3.0, 5.0, 3.0, 0.0], [0.0, 2.0, 4.0, 2.0, 0.0],
                       [0.0, 1.0, 2.0, 1.0, 0.0], [0.0, 0.5, 1.0, 0.5, 0.0]],
               "CNW": [[0.0, 0.1, 0.0, -0.1, 0.0]] * 4}


def _waves(kind, ship, batch=B):
    """Bound waves of a variant, per member height, direction and scale (the last
    member's scale 0: it feels no waves)."""
    k = np.arange(batch, dtype=float)
    H = 0.02 * float(ship.particulars["B_m"]) * (1.0 + 1.5 * k)
    frm = np.mod(30.0 + 97.0 * k, 360.0)
    scale = np.linspace(1.0, 2.0, batch)
    scale[-1] = 0.0
    T = math.sqrt(2.0 * math.pi * 0.6 * float(ship.L) / 9.81)          # lambda = 0.6 L
    if kind.startswith("table"):
        ship = dataclasses.replace(ship, waves={"drift_coefficients": DRIFT_TABLE})
    opts = {"regular": {"period_s": T}, "asymptotic": {"period_s": T, "method": "asymptotic"},
            "table": {"period_s": T},
            "jonswap": {"spectrum": "jonswap", "peak_period_s": 1.2 * T},
            "ittc": {"spectrum": "ittc", "peak_period_s": 1.2 * T, "method": "asymptotic"},
            "table jonswap": {"spectrum": "jonswap", "peak_period_s": T}}[kind]
    w = Waves(H, from_deg=frm, scale=scale, **opts).bind(ship)
    assert w.method_used == {"asymptotic": "asymptotic", "ittc": "asymptotic", "table": "table",
                             "table jonswap": "table"}.get(kind, "semi-empirical")
    return w


WAVE_KINDS = ("regular", "asymptotic", "table", "jonswap", "ittc", "table jonswap")


@needs_numba
def test_wave_drift_agrees():
    """The compiled mean wave drift against Waves.forces at scattered headings and speeds
    (astern, at rest), every method, regular and irregular: Y and N bit for bit (the
    drift integrals' pieces evaluated in the same order), X to a few units of the last
    place (the added resistance's exp, log and pow)."""
    from shipman.kernels import jit
    from shipman.kernels.pack import _wave_block, _wave_rows
    ship = load_ship(ROOT / "ships" / "s175.yaml")
    n_ = 64
    rng = np.random.default_rng(5)
    X = np.zeros((n_, 10))
    X[:, IU] = rng.uniform(-2.0, 9.0, n_)
    X[:2, IU] = 0.0
    X[:, IPSI] = rng.uniform(-10.0, 10.0, n_)
    X[3, IPSI] = 0.0
    for kind in WAVE_KINDS:
        w = _waves(kind, ship, n_)
        w = w.with_params(from_deg=rng.uniform(0.0, 360.0, n_))
        ref = w.forces(0.0, X, (0.0, 0.0))
        assert np.all(ref[:, 2] == 0.0)
        block, need = _wave_block(w)
        frm, qx, q = _wave_rows(w, n_)
        scale = np.broadcast_to(np.asarray(w.params["scale"], float), (n_,))
        buf = np.empty(need)
        got = np.array([jit._wave_loads(X[i, IU], X[i, IPSI], frm[i], qx[i], q[i], scale[i],
                                        block, 0, buf) for i in range(n_)])
        want = ref[:, [0, 1, 3]]
        assert np.array_equal(got[:, 1:], want[:, 1:]), kind
        assert np.all(np.abs(got[:, 0] - want[:, 0]) <= 1e-14 * np.max(np.abs(want[:, 0]))), kind


#: models of the waves' replays: a trial and its ship
WAVE_TRIALS = {"mmg4": ("concealed/waves_declared.csv", "s175.yaml"),
               "mmg": ("concealed/current_turning.csv", "kvlcc2.yaml"),
               "vbg_tanker": ("tran2014/zigzag.csv", "esso_190k.yaml")}


@needs_numba
@pytest.mark.parametrize("kind", WAVE_KINDS)
@pytest.mark.parametrize("name", list(WAVE_TRIALS))
def test_waves_agree(name, kind):
    """Waves (regular and irregular, by each drift method, per-member height, direction
    and scale) are compiled for every model and agree; the member with scale 0 replays as
    in calm water, bit for bit, and the waves do move the others."""
    trial_file, ship_file = WAVE_TRIALS[name]
    ship = load_ship(ROOT / "ships" / ship_file)
    trial = read_trial(ROOT / "trials" / trial_file)
    model, P, X0, logs, duration, dt = _case(ship, trial)
    assert model.name == name
    if kind != "regular":
        duration = min(duration, 400.0)
    env = Environment([_waves(kind, ship)])
    assert kernels.use_kernel(model, P, env)
    a = _engine(model, P, X0, logs, duration, dt, env)
    assert all(s.ok for s in a.status)
    b = _kernel(model, P, X0, logs, duration, dt, env)
    assert_agree(a, b, float(ship.L))
    calm = _kernel(model, P, X0, logs, duration, dt)
    assert np.array_equal(b.states[-1], calm.states[-1], equal_nan=True)
    moved = np.nanmax(np.abs(b.states[:-1][..., [IX, IY]] - calm.states[:-1][..., [IX, IY]]))
    assert moved > 1e3 * TOL * float(ship.L)


@needs_numba
def test_declared_waves_turning_agrees():
    """The diagnosis' declared-waves candidate on the S-175 turning in waves: two wave
    effects of different periods, each with per-member height, direction and a scale
    that is 0 for the other group's members, with a tidal current and the unlogged wind
    (its roll moment K) as the candidates add them; the members' drift is summed in
    the environment's order."""
    path = ROOT / "trials" / "concealed" / "waves_declared.csv"
    ship = _ship_of(path)
    trial = read_trial(path)
    model, P, X0, logs, duration, dt = _case(ship, trial)
    assert model.name == "mmg4"
    mine = np.array([True, False, True, False])
    first = Waves(np.where(mine, 3.5, 0.0), from_deg=np.where(mine, 30.0, 0.0), period_s=10.6,
                  scale=np.where(mine, [0.9, 0.0, 1.2, 0.0], 0.0)).bind(ship)
    second = Waves(np.where(mine, 0.0, 2.0), from_deg=np.where(mine, 0.0, 200.0), period_s=8.0,
                   scale=np.where(mine, 0.0, [0.0, 1.0, 0.0, 3.0])).bind(ship)
    tidal = LinearCurrent.from_components(np.array([0.1, -0.2, 0.0, 0.3]), np.array([0.2, 0.1, 0.0, -0.1]),
                                          np.array([-0.1, 0.3, 0.0, 0.2]), np.array([0.4, 0.0, 0.0, 0.1]),
                                          np.full(B, duration))
    env = Environment([tidal, first, _unlogged_wind(ship), second])
    assert kernels.use_kernel(model, P, env)
    a = _engine(model, P, X0, logs, duration, dt, env)
    assert all(s.ok for s in a.status)
    assert_agree(a, _kernel(model, P, X0, logs, duration, dt, env), float(ship.L))


def _astern_trial(tmp_path):
    """The first 300 s of the Tran et al. turning trial at full astern: the tanker stalls."""
    frame = (ROOT / "trials" / "tran2014" / "turning.csv").read_text().splitlines()
    i = frame[0].split(",").index("rpm")
    rows = [r.split(",") for r in frame[1:301]]
    for r in rows:
        r[i] = "-80"
    bad = tmp_path / "astern.csv"
    bad.write_text("\n".join([frame[0]] + [",".join(r) for r in rows]) + "\n")
    return read_trial(bad)


@needs_numba
def test_diverging_members_fail_at_the_same_instant(tmp_path):
    ship = load_ship(ROOT / "ships" / "esso_190k.yaml")
    zig = read_trial(ROOT / "trials" / "tran2014" / "zigzag.csv")
    ast = _astern_trial(tmp_path)
    model, P, _, _, _, _ = _case(ship, zig, depth=False)
    trials = [zig, ast, zig, ast]
    X0 = np.array([initial_state(t)[0] for t in trials])
    logs = [(t.time - t.time[0], t.delta, t.n) for t in trials]
    duration = max(float(t.time[-1] - t.time[0]) for t in trials)
    dt = min(replay_dt(ship, t, float(X0[0, IU])) for t in trials)
    a = _engine(model, P, X0, logs, duration, dt)
    assert [s.ok for s in a.status] == [True, False, True, False]
    assert_agree(a, _kernel(model, P, X0, logs, duration, dt), float(ship.L))
    # all members fail: the records end where the engine's loop ends
    sub = {k: (v[[1, 3]] if isinstance(v, np.ndarray) else v) for k, v in P.items()}
    a = _engine(model, sub, X0[[1, 3]], logs[1::2], duration, dt)
    assert a.time.size < 2 * math.ceil(duration / dt - 1e-9) + 1
    assert_agree(a, _kernel(model, sub, X0[[1, 3]], logs[1::2], duration, dt), float(ship.L))


@needs_numba
def test_invalid_members_at_the_start():
    """Grounded MMG members and a tanker going astern are refused at t = 0, as by the engine."""
    path = ROOT / "trials" / "concealed" / "rudder_bias.csv"
    ship = _ship_of(path)
    trial = read_trial(path)
    model, P, X0, logs, duration, dt = _case(ship, trial)
    P["depth"] = P["depth"] * np.array([1.0, 1.0, 1.0, 0.5])      # member 3 below the draught
    a = _engine(model, P, X0, logs, 100.0, dt)
    assert a.status[3].reason.startswith("water depth") and a.status[3].t == 0.0
    assert_agree(a, _kernel(model, P, X0, logs, 100.0, dt), float(ship.L))
    ship = load_ship(ROOT / "ships" / "esso_190k.yaml")
    trial = read_trial(ROOT / "trials" / "tran2014" / "zigzag.csv")
    model, P, X0, logs, duration, dt = _case(ship, trial)
    X0[:, IU] = -1.0
    a = _engine(model, P, X0, logs, duration, dt)
    assert a.time.size == 3 and not any(s.ok for s in a.status)
    assert_agree(a, _kernel(model, P, X0, logs, duration, dt), float(ship.L))


# --------------------------------------------------------------------------- dispatch
def _equal(a, b):
    assert np.array_equal(a.time, b.time)
    assert np.array_equal(a.states, b.states, equal_nan=True)
    assert [vars(s) for s in a.status] == [vars(s) for s in b.status]
    assert (a.current is None) == (b.current is None)
    if a.current is not None:
        assert all(np.array_equal(x, y) for x, y in zip(a.current, b.current))


def _unsupported_cases():
    zig = read_trial(ROOT / "trials" / "tran2014" / "zigzag.csv")
    wind = read_trial(ROOT / "trials" / "concealed" / "wind_logged.csv")
    tanker = load_ship(ROOT / "ships" / "esso_190k.yaml")
    ou = load_ship(ROOT / "ships" / "esso_osaka_model_ou.yaml")
    yield "mmg forms", ou, wind, None
    # waves are compiled (test_waves_agree), not with another model's forms
    yield "mmg forms waves", ou, wind, Environment.for_ship(ou, [parse_waves("H=1,T=3,from=045")])
    isher = Wind(speed_mps=15.0, from_deg=300.0, windage_options={"coefficients": "isherwood"})
    yield "isherwood wind", tanker, zig, Environment.for_ship(tanker, [isher])


@pytest.mark.parametrize("name", ["mmg forms", "mmg forms waves", "isherwood wind"])
def test_unsupported_cases_fall_back_to_the_engine(name):
    _, ship, trial, env = next(c for c in _unsupported_cases() if c[0] == name)
    model, P, X0, logs, _, dt = _case(ship, trial, batch=2, depth=False)
    assert not kernels.use_kernel(model, P, env)
    a = _engine(model, P, X0, logs, 200.0, dt, env)
    b = kernels.simulate_replay(model, P, X0, logs, 200.0, dt, Actuators(1.0, 1.0), env)
    assert "kernel" not in b.info
    _equal(a, b)


def test_numpy_path_is_the_engine_bit_for_bit(monkeypatch):
    ship = load_ship(ROOT / "ships" / "kvlcc2.yaml")
    trial = read_trial(ROOT / "trials" / "concealed" / "current_turning.csv")
    monkeypatch.setenv(kernels.KERNEL_VARIABLE, "numpy")
    rep = replay(ship, trial)
    x0, _ = initial_state(trial)
    model = get_model(ship.model)
    rel = trial.time - trial.time[0]
    ref = _engine(model, model.parameters(ship), x0, [(rel, trial.delta, trial.n)],
                  float(rel[-1]), replay_dt(ship, trial, float(x0[IU])))
    assert "kernel" not in rep.result.info
    _equal(ref, rep.result)
    if kernels.numba_available():
        monkeypatch.setenv(kernels.KERNEL_VARIABLE, "auto")
        fast = replay(ship, trial)
        assert fast.result.info.get("kernel") == "numba"
        assert np.max(np.abs(fast.states[:, :, IX] - rep.states[:, :, IX])) < 1e-6


def test_kernel_choice_is_checked(monkeypatch):
    monkeypatch.setenv(kernels.KERNEL_VARIABLE, "fortran")
    with pytest.raises(InputError, match="SHIPMAN_KERNEL"):
        kernels.kernel_choice()
    monkeypatch.setenv(kernels.KERNEL_VARIABLE, "numba")
    monkeypatch.setattr(kernels, "_numba_state", {"ok": False, "error": "No module named 'numba'"})
    ship = load_ship(ROOT / "ships" / "esso_190k.yaml")
    with pytest.raises(InputError) as err:
        replay(ship, read_trial(ROOT / "trials" / "tran2014" / "zigzag.csv"))
    assert "pip install" in str(err.value) and "\n" not in str(err.value)


def test_import_does_not_load_numba():
    import subprocess
    import sys
    code = "import sys, shipman.replay, shipman.cli; print('numba' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, check=True)
    assert out.stdout.strip() == "False"
