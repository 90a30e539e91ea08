"""Diagnosis on concealed effects (trials/concealed/, made by trials/generate_concealed.py).

Each trial hides one effect; its truth (trials/concealed/truth/, never read by
shipman) gives the verdict and the value the estimate must come near.  The
null case must say ``none``.
"""

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import yaml

from shipman.analysis import diagnosis as D
from shipman.analysis.candidates import catalogue
from shipman.environment.waves import parse_waves_mapping
from shipman.identification import identify_to_run
from shipman.report.summary_md import fmt_cell
from shipman.io.ship import load_ship
from shipman.state import IPSI, IU, N_STATES

ROOT = Path(__file__).resolve().parents[2]
CASES = ROOT / "trials" / "concealed"

#: estimate tolerances: effect -> parameter -> absolute tolerance (``depth_m``: relative);
#: the standard error must be below it and the estimate within 4 standard errors
#: (plus a fifth of it) of the truth
TOLERANCE = {
    "current": {"speed_mps": 0.02, "set_deg": 3.0},
    "tidal_current": {"speed_start_mps": 0.02, "set_start_deg": 3.0, "speed_end_mps": 0.02,
                      "set_end_deg": 3.0},
    "wind": {"scale": 0.05, "speed_mps": 1.0, "from_deg": 5.0},
    "shallow_water": {"depth_m": 0.03},
    "rudder_bias": {"offset_deg": 0.1},
    "compass_deviation": {k: 0.1 for k in ("A_deg", "B_deg", "C_deg", "D_deg", "E_deg")},
    # declared waves: a scale on the drift model, the truth's own (scale 1); undeclared,
    # regular waves through the same model: height, direction and length
    "waves": {"scale": 0.05, "height_m": 0.5, "from_deg": 3.0, "wavelength_m": 25.0},
}
CASE_NAMES = sorted(p.stem for p in (CASES / "truth").glob("*.yaml"))

def _truth(case):
    return yaml.safe_load((CASES / "truth" / f"{case}.yaml").read_text())


def _run(case, tmp_path):
    t = _truth(case)
    files = [CASES / f for f in t.get("trials") or [f"{case}.csv"]]
    summary, path = identify_to_run(ROOT / "ships" / t["ship"], files,
                                    params=t["params"], per_trial=False, out=tmp_path / case)
    return t, summary


def _wanted(name, truth_values, estimate):
    """The values the estimate must come near: a logged wind is fitted as a scale on
    the logged wind, which is the truth itself (scale 1)."""
    if name in ("wind", "waves") and "scale" in estimate:
        return {"scale": 1.0}
    if name == "waves":
        # undeclared waves: their height, direction and length (from the truth's period)
        from shipman.environment.waves import wavelength_from_period
        return {"height_m": truth_values["height_m"], "from_deg": truth_values["from_deg"],
                "wavelength_m": float(wavelength_from_period(truth_values["period_s"]))}
    return dict(truth_values)


@pytest.mark.slow
@pytest.mark.parametrize("case", CASE_NAMES)
def test_concealed_effect_is_found(case, tmp_path):
    truth, s = _run(case, tmp_path)
    d = s["diagnosis"]
    assert d["verdict"] == truth["verdict"], d["candidates"]
    # the coefficients were named: the final fit holds those and no others
    assert d["coefficients_added"] == [] and list(s["fit"]["coefficients"]) == s["parameters"]
    hidden = {k: v for k, v in truth["effect"].items() if k != "outside_catalogue"}
    if truth["verdict"] == "none":
        assert d["effects"] == []
        assert s["rmsd"]["final"] == s["rmsd"]["coefficients_only"]
        if truth["effect"].get("outside_catalogue"):
            # physics the catalogue cannot express: no false claim, and not called complete
            # unless the coefficients really did reach the noise
            noise_rmsd = math.sqrt(2) * truth["noise"]["gps"]
            if s["rmsd"]["final"]["position_m"] > 1.3 * noise_rmsd:
                assert not d["complete"] and d["unexplained"]
        return
    # the final fit reaches the noise level
    noise_rmsd = math.sqrt(2) * truth["noise"]["gps"]
    assert s["rmsd"]["final"]["position_m"] < 1.3 * noise_rmsd
    assert s["rmsd"]["final"]["heading_deg"] < 1.5 * truth["noise"]["heading"] + 0.02
    assert d["complete"]
    assert [e["name"] for e in d["effects"]] == truth["verdict"].split("+")
    # the effects made a real difference over the coefficients alone
    assert s["rmsd"]["final"]["position_m"] < 0.5 * s["rmsd"]["coefficients_only"]["position_m"] \
        or s["rmsd"]["final"]["heading_deg"] < 0.5 * s["rmsd"]["coefficients_only"]["heading_deg"]
    for e in d["effects"]:
        assert e["evidence"]
        # fitting every coefficient with its prior can only widen the errors
        assert all(e["std_with_unfitted"][k] >= (1 - 1e-6) * v for k, v in e["std"].items())
        want = _wanted(e["name"], hidden[e["name"]], e["parameters"])
        for key, value in want.items():
            got, std = e["parameters"][key], e["std"][key]
            tol = TOLERANCE[e["name"]][key]
            if key == "depth_m":
                tol *= value
            err = got - value
            if key.endswith("_deg") and ("set" in key or "from" in key):
                err = (err + 180.0) % 360.0 - 180.0
            # the data determine it, and the truth lies within the quoted uncertainty
            assert std < tol, (e["name"], key, got, std)
            assert abs(err) < 4 * std + 0.2 * tol, (e["name"], key, got, value, std)
    assert d["mismatch"]
    # one story, one set of numbers: a window's signature names the kind of misfit the
    # coefficients left, never a drift rate that would contradict the effect's estimate
    assert all("m/s" not in w["signature"] for w in d["mismatch"] + d["remaining"])
    jumps = truth.get("gps_jumps")
    n_samples = sum(sum(1 for _ in open(CASES / f)) - 1
                    for f in truth.get("trials") or [f"{case}.csv"])
    if jumps:
        # the glitches are found and left out, never taken for an effect
        assert 0.5 * jumps["fraction"] * n_samples <= d["outliers"]["count"] <= \
            2 * jumps["fraction"] * n_samples
        assert s["rmsd"]["final"]["position_m"] < d["outliers"]["rmsd_with_outliers"]["position_m"]
    else:
        assert d["outliers"]["count"] <= 0.002 * n_samples


def test_truth_files_are_not_read_by_the_tool():
    """The tool's inputs are the CSV and its sidecar; the truth lives elsewhere."""
    for f in CASES.glob("*.yaml"):
        text = f.read_text()
        assert "current" not in text and "offset" not in text and "wind" not in text.lower().replace("windage", "")
        assert "depth_m" not in text or "shallow" not in f.name


@pytest.mark.slow
@pytest.mark.parametrize("case", [c for c in CASE_NAMES if c != "wind_unlogged"])
def test_the_defaults_name_the_concealed_effect(case, tmp_path):
    """What a user runs, ``shipman identify SHIP TRIAL...``: the verdict is the
    truth's, with the coefficients --params auto chose (an effect leading the race
    with an implausible estimate does not stop the right one; model error of the
    chosen set is not taken for a second effect).  wind_unlogged is run so, and its
    verdict checked, by the model-error test below."""
    t = _truth(case)
    files = [CASES / f for f in t.get("trials") or [f"{case}.csv"]]
    summary, _ = identify_to_run(ROOT / "ships" / t["ship"], files, per_trial=False,
                                 out=tmp_path / case)
    assert summary["diagnosis"]["verdict"] == t["verdict"], summary["diagnosis"]["candidates"]


@pytest.mark.slow
def test_a_second_effect_that_unfitted_coefficients_explain_is_model_error(tmp_path):
    """wind_unlogged with --params auto: the sensitivity at the ship file's values, where
    the unlogged wind dominates, picks k0 and xR, not the Nr the generator changed.
    After the wind, a 0.02 m/s current lowers the misfit (heading RMSD by 28 %), but Nr
    and one more coefficient fitted in its place (the best pair) do far better: the current is not
    claimed, and the final fit takes them up beside the wind (the data still ask for
    them there), which brings it to the noise and the wind nearer the truth."""
    t = _truth("wind_unlogged")
    summary, path = identify_to_run(ROOT / "ships" / t["ship"], [CASES / "wind_unlogged.csv"],
                                    per_trial=False, out=tmp_path / "run")
    d = summary["diagnosis"]
    assert d["verdict"] == "wind"
    row = next(r for r in d["candidates"] if r["round"] == "model error")
    assert row["name"] == "current" and row["removed"] and "Nr" in row["coefficients_instead"]
    assert row["chi2"] < row["chi2_with_effect"]
    assert row["params"].startswith(",".join(summary["parameters"]) + ",")
    # the coefficients that explain the model error (the best pair without the current,
    # measured Nr and mx) and those the final fit takes up beside the wind (added one by
    # one, measured Nr and k1): the words say which it holds, and the --params for the rest
    held = [n for n in row["coefficients_instead"] if n in d["coefficients_added"]]
    assert "Nr" in held
    assert list(summary["fit"]["coefficients"]) == summary["parameters"] + d["coefficients_added"]
    if held == row["coefficients_instead"]:
        assert "The final fit holds them." in d["unexplained"] and "--params" not in d["unexplained"]
    else:
        assert (f"The final fit holds {', '.join(held)}; to fit all of them: "
                f"--params {row['params']}.") in d["unexplained"]
    added = [r for r in d["candidates"] if r["round"] == "coefficients" and r["kept"]]
    assert [r["name"] for r in added] == d["coefficients_added"]
    assert d["complete"]
    assert summary["rmsd"]["final"]["position_m"] < 1.3 * math.sqrt(2) * t["noise"]["gps"]
    assert "The final fit also holds Nr" in (path / "summary.md").read_text()
    assert "Not a full explanation" not in (path / "summary.md").read_text()    # complete
    # what the added coefficients bought is said with the final fit's RMSD, not the effect's
    before = d["rmsd_before_coefficients_added"]
    assert before["position_m"] > summary["rmsd"]["final"]["position_m"]
    assert (f"take the position RMSD from {fmt_cell(before['position_m'])} to "
            f"{fmt_cell(summary['rmsd']['final']['position_m'])} m") in (path / "summary.md").read_text()
    w, s = d["effects"][0]["parameters"], d["effects"][0]["std"]
    assert w["speed_mps"] == pytest.approx(18.0, abs=4 * s["speed_mps"] + 0.05)
    assert w["from_deg"] == pytest.approx(250.0, abs=4 * s["from_deg"] + 0.2)
    # had all 40-odd coefficients been fitted, each with its 30 % prior, the wind would be
    # less sure, but not lost
    wide = d["effects"][0]["std_with_unfitted"]
    assert s["speed_mps"] < wide["speed_mps"] < 0.5 and s["from_deg"] < wide["from_deg"] < 2.0
    assert "Had every coefficient of the model been fitted" in (path / "summary.md").read_text()


def _declaring(waves_list):
    """Stand-ins for trials whose sidecars declare ``waves_list`` (None: nothing)."""
    return [SimpleNamespace(meta={"declared": {} if w is None else {"environment": {"waves": w}}},
                            time=np.arange(20.0), channels={}) for w in waves_list]


def test_the_waves_candidate_follows_the_declarations():
    """Declared by every trial: one scale; by none: waves of unknown height, direction
    and length through the drift model; by some only: no waves candidate (one sea for
    all would stand in for the declared ones' drift too)."""
    ship = load_ship(ROOT / "ships" / "s175.yaml")
    w = {"height_m": 3.5, "period_s": 10.6, "from_deg": 30.0}
    by = {k: [c for c in catalogue(ship, _declaring(v)) if c.name == "waves"]
          for k, v in {"all": [w, w], "none": [None, None], "some": [w, None]}.items()}
    assert [c.names for c in by["all"]] == [("scale",)]
    assert [c.names for c in by["none"]] == [("h2_north_m2", "h2_east_m2", "log_wavelength_over_L")]
    u = by["none"][0]
    assert u.check({"height_m": 3.5, "wavelength_m": 175.0, "wavelength_over_L": 1.0}, ["a"]) is None
    assert "break" in u.check({"height_m": 30.0, "wavelength_m": 175.0, "wavelength_over_L": 1.0}, ["a"])
    assert u.check({"height_m": 1.0, "wavelength_m": 700.0, "wavelength_over_L": 4.0}, ["a"])
    # the report turns the fitted values back: H^2 towards 210 deg, lambda = L
    p, sd = u.parameters(np.array([-3.5 ** 2 * np.cos(np.radians(30.0)),
                                   -3.5 ** 2 * np.sin(np.radians(30.0)), 0.0]), np.eye(3) * 1e-6, ["a"])
    assert p["height_m"] == pytest.approx(3.5) and p["from_deg"] == pytest.approx(30.0)
    assert p["wavelength_m"] == pytest.approx(ship.L) and p["wavelength_over_L"] == pytest.approx(1.0)
    assert by["some"] == []
    c = by["all"][0]
    assert c.check({"scale": 1.0}, ["a"]) is None
    assert c.check({"scale": 0.2}, ["a"]) and c.check({"scale": 3.5}, ["a"])


def test_undeclared_waves_are_probed_from_eight_directions_at_two_heights_and_lengths():
    """The probes of the undeclared-waves candidate, read back as the report reads a fit:
    waves of 1 and 2 % of L, 0.7 and 1.2 L long, from every 45 deg, each plausible; a
    declared sea (one scale) has none."""
    from shipman.analysis.candidates import WAVE_PROBE_HEIGHTS, WAVE_PROBE_LENGTHS
    ship = load_ship(ROOT / "ships" / "s175.yaml")
    u = next(c for c in catalogue(ship, _declaring([None])) if c.name == "waves")
    seen = set()
    for v in u.probes:
        p, _ = u.parameters(np.array(v), np.zeros((3, 3)), ["a"])
        assert u.check(p, ["a"]) is None
        seen.add((round(p["height_m"] / ship.L, 6), round(p["wavelength_over_L"], 6),
                  round(p["from_deg"]) % 360))
    assert seen == {(h, q, a) for h in WAVE_PROBE_HEIGHTS for q in WAVE_PROBE_LENGTHS
                    for a in range(0, 360, 45)}
    assert len(u.probes) == len(seen)
    w = {"height_m": 3.5, "period_s": 10.6, "from_deg": 30.0}
    assert next(c for c in catalogue(ship, _declaring([w])) if c.name == "waves").probes == ()


def test_declared_waves_apply_each_members_own_waves():
    """Each batch member gets the drift of the waves its own trial declares (two sharing a
    period, one with another wave length and its own scale), times its scale."""
    ship = load_ship(ROOT / "ships" / "s175.yaml")
    decls = [{"height_m": 3.5, "period_s": 10.6, "from_deg": 30.0},
             {"height_m": 2.0, "period_s": 10.6, "from_deg": 200.0},
             {"height_m": 1.5, "wavelength_m": 90.0, "from_deg": 300.0, "scale": 0.5}]
    trials = _declaring(decls)
    cand = next(c for c in catalogue(ship, trials) if c.name == "waves")
    tds = [SimpleNamespace(trial=t, ship=ship, name=f"t{i}") for i, t in enumerate(trials)]
    member_trial = np.array([0, 1, 2, 2, 0, 1])
    vals = np.array([[1.0], [0.7], [2.0], [0.0], [0.3], [1.0]])
    B = member_trial.size
    X = np.zeros((B, N_STATES))
    X[:, IU] = np.linspace(2.0, 6.5, B)                 # through the water [m/s]
    X[:, IPSI] = np.radians([0.0, 95.0, 170.0, 250.0, 300.0, 45.0])
    P, x0, env, logs, tf = cand.apply(vals, member_trial, tds, {}, X.copy(), None, [])
    assert tf is None and np.array_equal(x0, X)
    got = env.forces(0.0, X)
    for i, k in enumerate(member_trial):
        d = dict(decls[k])
        own = d.pop("scale", 1.0)
        one = parse_waves_mapping(d).bind(ship).with_params(scale=vals[i, 0] * own)
        np.testing.assert_allclose(got[i], one.forces(0.0, X[i:i + 1], (0.0, 0.0))[0],
                                   rtol=1e-12, atol=1e-6)
    assert np.all(got[3] == 0.0) and np.any(got[0] != 0.0)
    # waves from 030 push a ship heading north towards 210: backwards and to port
    assert got[0, 0] < 0 and got[0, 1] < 0


def test_no_waves_candidate_when_the_drift_model_cannot_be_built(monkeypatch):
    """A ship file without what the drift model needs gets no undeclared-waves
    candidate (the diagnosis goes on without it), not a failed diagnosis."""
    from shipman.environment.waves import Waves
    from shipman.errors import InputError
    ship = load_ship(ROOT / "ships" / "s175.yaml")

    def no_drift(self, ship):
        raise InputError("waves.waterline: missing")
    monkeypatch.setattr(Waves, "bind", no_drift)
    names = [c.name for c in catalogue(ship, _declaring([None]))]
    assert "waves" not in names and "current" in names


def test_the_share_of_the_excess_over_the_noise_an_effect_explains():
    from shipman.analysis.diagnosis import _excess_explained
    m, k = 5000, 3
    sd = math.sqrt(2 * m)
    # a model 400 above its expectation (4 sd): an effect that takes it to the noise
    # explains it all, one that takes 100 a quarter
    assert _excess_explained(m - k + 400, m - k, m, k) == pytest.approx(1.0)
    assert _excess_explained(m - k + 400, m - k + 300, m, k) == pytest.approx(0.25)
    # within 3 sd of the noise there is no excess to explain: chi-square's own scatter
    assert _excess_explained(m - k + 2.9 * sd, m - k, m, k) == 0.0
    assert _excess_explained(m - k - 50, m - k - 100, m, k) == 0.0


def test_the_score_of_a_spare_coefficient_is_the_chi_square_it_lowers_in_a_linear_model():
    """_spare_scores: for a linear model the predicted drop of each spare column is exactly
    what adding it to the fitted columns lowers the least-squares chi-square by."""
    from shipman.analysis.diagnosis import _spare_scores
    rng = np.random.default_rng(3)
    J = rng.normal(size=(200, 7))
    r = J @ rng.normal(size=7) + rng.normal(size=200)
    scale = rng.uniform(0.5, 2.0, size=7)
    ev = SimpleNamespace(J=J / scale[None, :], r=r)
    fitted, spare = [0, 1, 2, 3], [4, 5, 6]

    def chi2(cols):
        x, *_ = np.linalg.lstsq(J[:, cols], r, rcond=None)
        return float(np.sum((r - J[:, cols] @ x) ** 2))

    _, _, drop = _spare_scores(ev, scale, fitted, spare)
    assert drop == pytest.approx([chi2(fitted) - chi2(fitted + [j]) for j in spare], rel=1e-9)


def test_the_coefficients_instead_of_an_effect_are_the_best_set_not_the_best_each():
    """Two columns that explain the residual together but little alone beat one that
    explains most alone; the chosen set is the exhaustive optimum over pairs, and a third
    column extends it by the score test with the pair projected out."""
    from itertools import combinations
    rng = np.random.default_rng(3)
    n = 400
    a = rng.normal(size=n)
    e = rng.normal(size=n) * 0.05
    Je = np.column_stack([a + e, -a, rng.normal(size=n), 0.9 * rng.normal(size=n)])
    Je[:, 2] += 0.3 * e
    rp = -(Je[:, 0] + Je[:, 1]) * 20.0 + 0.2 * Je[:, 2] + 0.01 * rng.normal(size=n)

    def left(cols):
        c, *_ = np.linalg.lstsq(Je[:, cols], -rp, rcond=None)
        return float(np.sum((rp + Je[:, cols] @ c) ** 2))

    single = [left([j]) for j in range(4)]
    assert sorted(D._best_spare_set(Je, rp, 2)) == [0, 1]
    assert min(single[0], single[1]) > left([0, 1]) * 10     # neither explains it alone
    best_pair = min(combinations(range(4), 2), key=lambda p: left(list(p)))
    assert sorted(best_pair) == [0, 1]
    assert D._best_spare_set(Je, rp, 1) == [int(np.argmin(single))]
    three = D._best_spare_set(Je, rp, 3)
    assert sorted(three[:2]) == [0, 1] and len(three) == 3
    assert three[2] == min((2, 3), key=lambda j: left([0, 1, j]))
    assert D._best_spare_set(Je, np.zeros(n), 2) == []


def test_rivals_near_the_best_are_ranked_beside_the_coefficients_the_data_ask_for():
    """Candidates that end within RIVAL_CHI2_RATIO of the best, once the best took at
    least RIVAL_MIN_SHARE of the model's chi-square, are ranked by their fit beside the
    coefficients asked for (the added ones counted in BIC); of effects that nest one
    another only the best is fitted so and the other moves with it; the rest keep the
    race's BIC, and a round that is not decisive is left as it ran."""
    m = 10_000
    fit = lambda chi2: SimpleNamespace(evaluation=SimpleNamespace(chi2=chi2))
    cand = lambda name, k: SimpleNamespace(name=name, k=k)
    race = SimpleNamespace(k=lambda c: c.k)
    chi2 = {"waves": 16_300.0, "wind": 17_300.0, "current": 16_800.0, "tidal_current": 16_900.0,
            "position_offset": 40_000.0}
    ks = {"waves": 3, "wind": 2, "current": 2, "tidal_current": 4, "position_offset": 2}
    cands = [cand(n, ks[n]) for n in chi2]
    beside = {"waves": (["Yr", "Nr"], 8_000.0), "wind": (["Yv"], 6_700.0),
              "current": (["Nr"], 9_000.0)}
    asked = []

    def settle(task, effects, scratch):
        name = effects[-1].name
        asked.append((name, [e.name for e in effects]))
        added, x2 = beside[name]
        scratch += [{"name": n, "kept": True} for n in added]
        return None, fit(x2)

    results = [(c, fit(chi2[c.name]), D._bic(chi2[c.name], 5 + c.k, m)) for c in cands]
    race_bic = {c.name: bic for c, _, bic in results}
    table = {c.name: {} for c in cands}
    out = D._settle(results, fit(6e7), [cand("heading_bias", 1)], settle, table, 5, race, m,
                    D.as_progress(None))
    ranked = {c.name: bic for c, _, bic in out}
    assert sorted(asked) == [(n, ["heading_bias", n]) for n in ("current", "waves", "wind")]
    assert ranked["wind"] == pytest.approx(D._bic(6_700.0, 5 + 2 + 1, m))
    assert ranked["waves"] == pytest.approx(D._bic(8_000.0, 5 + 3 + 2, m))
    current_shift = D._bic(9_000.0, 5 + 2 + 1, m) - race_bic["current"]
    assert ranked["current"] == pytest.approx(race_bic["current"] + current_shift)
    assert ranked["tidal_current"] == pytest.approx(race_bic["tidal_current"] + current_shift)
    assert ranked["position_offset"] == race_bic["position_offset"]
    assert min(out, key=lambda r: r[2])[0].name == "wind"
    assert table["wind"]["beside_coefficients"] == {"coefficients": ["Yv"], "chi2": 6_700.0,
                                                   "race_chi2": 17_300.0}
    assert "beside_coefficients" not in table["tidal_current"]
    # the best took less than half of the model's chi-square: the race's ranking stands
    asked.clear()
    assert D._settle(results, fit(30_000.0), [], settle, table, 5, race, m,
                     D.as_progress(None)) == results
    assert not asked


def test_model_error_advice_names_what_the_final_fit_holds():
    """The coefficients that explain a model error: held by the final fit, some of them,
    or none (then the --params that would fit them)."""
    row = {"round": "model error", "removed": True, "name": "current",
           "coefficients_instead": ["Yv", "Yvvv"], "prior_sigmas": {"Yv": 1.2, "Yvvv": -0.4},
           "chi2": 900.0, "chi2_with_effect": 950.0, "params": "Nr,Yv,Yvvv",
           "rmsd_after": {"position_m": 3.1, "heading_deg": 0.8, "speed_mps": None}}
    text = D._model_error_text([row], ["Yv", "Yvvv"])
    assert text.endswith("The final fit holds them.") and "--params" not in text
    text = D._model_error_text([row], ["Yv"])
    assert text.endswith("The final fit holds Yv; to fit all of them: --params Nr,Yv,Yvvv.")
    assert D._model_error_text([row]).endswith("To fit them: --params Nr,Yv,Yvvv.")
    assert D._model_error_text([dict(row, removed=False)]) == ""


def test_a_none_verdict_whose_only_effect_was_model_error_says_so():
    """The model-error step can remove the only effect (claimed near the noise): the
    verdict is none, and its words name the effect and the coefficients instead (this
    raised a KeyError on a row without 'beside')."""
    row = {"round": "model error", "removed": True, "name": "shallow_water",
           "coefficients_instead": ["Yv"], "prior_sigmas": {"Yv": 1.5}, "chi2": 3000.0,
           "chi2_with_effect": 3010.0, "params": "Nr,Yv",
           "rmsd_after": {"position_m": 1.2, "heading_deg": 0.1, "speed_mps": 0.03}}
    text = D._unexplained(3300.0, 3000, 4, [], [row])
    assert "shallow_water" not in text      # removed by model error: not a test's removal
    assert "The shallow_water that forward selection added is not claimed" in D._model_error_text([row])
