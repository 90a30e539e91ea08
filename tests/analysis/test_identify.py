"""Identification: the Tran et al. (2014) experiment on synthetic trials, methods, uncertainty."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from shipman.analysis.least_squares import fit
from shipman.analysis.problem import FitProblem, noise_sigma
from shipman.analysis.sensitivity import sensitivity
from shipman.identification import identify_to_run, model_coefficients
from shipman.io.ship import load_ship
from shipman.io.trial import read_trial

ROOT = Path(__file__).resolve().parents[2]
TRAN = ROOT / "trials" / "tran2014"
TANKER = ROOT / "ships" / "esso_190k.yaml"
TRUTH = yaml.safe_load((TRAN / "truth" / "truth.yaml").read_text())["coefficients"]


@pytest.fixture(scope="module")
def trials():
    return [read_trial(TRAN / "turning.csv"), read_trial(TRAN / "zigzag.csv")]


def test_noise_sigma_recovers_white_noise():
    rng = np.random.default_rng(0)
    t = np.arange(2000.0)
    signal = 500 * np.sin(t / 300)
    assert noise_sigma(signal + rng.normal(0, 1.0, t.size)) == pytest.approx(1.0, rel=0.08)


@pytest.mark.slow
def test_tran2014_experiment_recovers_the_truth(trials, tmp_path):
    """Truth = Table 5 identified values; start = the reference; turning + 20/20 zigzag."""
    names = list(TRUTH)
    summary, path = identify_to_run(TANKER, [TRAN / "turning.csv", TRAN / "zigzag.csv"],
                                    params=",".join(names), out=tmp_path / "id", per_trial=True,
                                    diagnose=True)
    coef = summary["fit"]["coefficients"]
    for n, v in TRUTH.items():
        assert abs(coef[n]["identified"] - v) < 2.5 * coef[n]["std"], (n, coef[n], v)
    # paper: 68.0 m -> 5.8 m (turning), 17.3 -> 6.6 deg (zigzag); here down to the noise
    assert summary["rmsd"]["initial"]["position_m"] > 50
    assert summary["rmsd"]["final"]["position_m"] < 1.6        # 1 m GPS per axis: sqrt(2)
    assert summary["rmsd"]["final"]["heading_deg"] < 0.13      # 0.1 deg gyro
    assert summary["diagnosis"]["verdict"] == "none"
    assert len(summary["per_trial_fits"]) == 2
    ident = load_ship(path / "ship.identified.yaml")          # a valid ship file
    assert ident.coefficients["Yccd"] == pytest.approx(coef["Yccd"]["identified"])
    table = (path / "coefficients.csv").read_text().splitlines()
    assert table[0] == "name,initial,identified,std,selected,estimated_from_particulars"
    assert len(table) == 1 + len(model_coefficients(ident))


@pytest.mark.slow
@pytest.mark.parametrize("method", ["lm", "slsqp", "bfgs"])
def test_other_methods_reach_the_same_optimum(trials, method):
    names = ["Yccd", "Nccd", "Xccbd", "m33"]
    ref = fit(FitProblem(load_ship(TANKER), trials, names), method="trf", input_noise=False)
    res = fit(FitProblem(load_ship(TANKER), trials, names), method=method, input_noise=False,
              max_iterations=80)
    for i, n in enumerate(names):
        assert res.x[i] == pytest.approx(ref.x[i], rel=5e-3, abs=3 * ref.std[i]), n
    # BFGS and SLSQP on the scalar objective converge more slowly than trf/lm
    assert res.cost_final < 1.10 * ref.cost_final


def test_robust_loss_resists_gps_outliers(trials):
    """A well-specified model (the truth with two coefficients reset) fitted to a log
    with 5 % GPS glitches of 40 m: the robust loss stays near the clean estimate."""
    from dataclasses import replace
    truth = load_ship(TRAN / "truth" / "esso_190k_truth.yaml")
    ship = truth.with_coefficients({"Yccd": 0.208, "Nccd": -0.098})
    tr = trials[0]
    x, y = tr.x.copy(), tr.y.copy()
    rng = np.random.default_rng(5)
    bad = rng.choice(x.size, x.size // 20, replace=False)
    x[bad] += rng.choice([-1, 1], bad.size) * 40.0
    y[bad] += rng.choice([-1, 1], bad.size) * 40.0
    glitchy = replace(tr, x=x, y=y)
    names = ["Yccd", "Nccd"]
    sig = {"position": 1.0, "heading": math.radians(0.1), "speed": 0.02}
    clean = fit(FitProblem(ship, [tr], names, sigma=sig), input_noise=False)
    plain = fit(FitProblem(ship, [glitchy], names, sigma=sig), input_noise=False)
    robust = fit(FitProblem(ship, [glitchy], names, sigma=sig), loss="soft_l1", input_noise=False)
    err_plain = np.abs(plain.x[:2] - clean.x[:2]) / clean.std[:2]
    err_robust = np.abs(robust.x[:2] - clean.x[:2]) / clean.std[:2]
    assert err_robust.max() < 0.5 * err_plain.max()
    assert err_robust.max() < 1.0


def test_diverging_trial_is_reported_and_the_fit_goes_on(tmp_path):
    frame = (TRAN / "turning.csv").read_text().splitlines()
    head = frame[0].split(",")
    i = head.index("rpm")
    rows = [r.split(",") for r in frame[1:301]]
    for r in rows:
        r[i] = "-80"                                    # full astern: the tanker model stalls
    bad = tmp_path / "astern.csv"
    bad.write_text("\n".join([frame[0]] + [",".join(r) for r in rows]) + "\n")
    # max_iterations bounds iterations (one simulation each), no longer 4x as many
    # function evaluations: this large-residual one-coefficient fit needs 7
    summary, path = identify_to_run(TANKER, [TRAN / "zigzag.csv", bad], params="Yccd",
                                    per_trial=False, diagnose=False, out=tmp_path / "i",
                                    max_iterations=10)
    assert [d["trial"] for d in summary["dropped_trials"]] == ["astern"]
    assert "diverged" in summary["dropped_trials"][0]["reason"]
    assert [t["name"] for t in summary["trials"]] == ["zigzag"]
    assert summary["status"] == "trials_dropped"


def test_sensitivity_selects_rudder_terms_and_flags_confounding(trials):
    ship = load_ship(TANKER)
    res = sensitivity(FitProblem(ship, trials, model_coefficients(ship)))
    assert {"Nccd", "Yccd"} <= set(res.selected)
    assert res.gradient["combined"].max() == pytest.approx(1.0)
    # at a single water depth the deep and shallow rudder terms cannot be told apart
    assert res.confounded.get("Nccbbdz") == "Nccbbd"
    assert "Nccbbdz" not in res.auto
    assert res.identifiability["suggested"]["collinearity_index"] <= 15


def test_params_auto_fits_only_coefficients_the_trials_can_tell_apart(trials):
    """--params auto: the sensitive coefficients, as many as stay identifiable
    together (collinearity index <= 15) -- not every one above the threshold,
    which lets the coefficients soak up an effect and costs a simulation each."""
    from shipman.analysis.sensitivity import COLLINEARITY_LIMIT, _normalised_jacobian, identifiability
    ship = load_ship(TANKER)
    problem = FitProblem(ship, trials, model_coefficients(ship))
    res = sensitivity(problem)
    assert res.auto and set(res.auto) <= set(res.selected)
    assert len(res.auto) < len(res.selected)
    _, Jc, _ = _normalised_jacobian(problem, problem.x_init)
    cols = [res.names.index(n) for n in res.auto]
    assert identifiability(Jc[:, cols], res.auto)["collinearity_index"] <= COLLINEARITY_LIMIT
    # the most sensitive coefficient always comes first
    assert res.auto[0] == res.selected[0]


def test_cli_sensitivity_and_identify(tmp_path):
    p = subprocess.run([sys.executable, "-m", "shipman", "sensitivity", str(TANKER),
                        str(TRAN / "turning.csv"), "--out", str(tmp_path / "s")],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    header = (tmp_path / "s" / "sensitivity.csv").read_text().splitlines()[0]
    assert header.startswith("coefficient,reference,gradient_turning")
    p = subprocess.run([sys.executable, "-m", "shipman", "identify", str(TANKER), str(TRAN / "turning.csv"),
                        "--params", "Yccd,Nccd", "--no-diagnose", "--no-per-trial", "--json",
                        "--max-iterations", "5", "--out", str(tmp_path / "i")],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode in (0, 1), p.stderr
    s = json.loads(p.stdout)
    assert s == json.loads((tmp_path / "i" / "summary.json").read_text())
    assert set(s["rmsd"]) == {"initial", "coefficients_only", "final"}
    assert "iteration" in p.stderr                           # progress on the terminal


def test_progress_names_the_coefficients_params_auto_chose(tmp_path):
    """A user watching the terminal learns which coefficients --params auto chose."""
    from shipman.identification import identify_to_run
    from shipman.progress import Progress
    lines = []
    summary, _ = identify_to_run(TANKER, [TRAN / "turning.csv"], params="auto", max_iterations=1,
                                 per_trial=False, diagnose=False, out=tmp_path / "i",
                                 progress=Progress(lines.append))
    chosen = summary["sensitivity"]["auto"]
    said = [ln for ln in lines if "--params auto chose" in ln]
    assert len(said) == 1 and said[0].endswith(",".join(chosen))
    assert f"chose {len(chosen)} of" in said[0]


@pytest.mark.parametrize("args,needle", [
    (["--params", "Xfoo"], "--params"),
    (["--method", "newton"], "--method"),
    (["--loss", "square"], "--loss"),
    (["--sigma", "position=-1"], "--sigma"),
])
def test_identify_bad_options_exit_2(tmp_path, args, needle):
    p = subprocess.run([sys.executable, "-m", "shipman", "identify", str(TANKER), str(TRAN / "turning.csv"),
                        *args, "--out", str(tmp_path / "i")], capture_output=True, text=True, timeout=600)
    assert p.returncode == 2 and needle in p.stderr and "Traceback" not in p.stderr
    assert not (tmp_path / "i").exists()


def test_a_segmented_log_is_one_trial_in_windows(tmp_path):
    """--segment cuts one log into windows of one trial: no fit per window, and the
    headline counts logs and windows, not trials."""
    from shipman.identification import identify_to_run
    from shipman.report.identify_md import identify_terminal
    summary, _ = identify_to_run(TANKER, [TRAN / "turning.csv"], params="Yccd,Nccd",
                                 max_iterations=1, per_trial=True, diagnose=False,
                                 segment_s=300.0, out=tmp_path / "i")
    seg = summary["segments"]
    assert seg["logs"] == 1 and seg["length_s"] == 300.0
    assert seg["windows"] == len(summary["trials"]) > 1
    assert summary["per_trial_fits"] == []
    head = identify_terminal(summary).splitlines()[0]
    assert f"1 log(s) in {seg['windows']} windows of 300 s" in head and "trial(s)" not in head



@pytest.mark.parametrize("segment_s", [0, 0.0, -30.0, float("nan")])
def test_a_segment_of_zero_or_less_is_refused_by_the_library(tmp_path, segment_s):
    """None is 'no segments'; 0 is refused, as the command line refuses --segment 0 (it
    fitted whole logs without a word)."""
    from shipman.identification import prepare_trials
    from shipman.simulation import replay_to_run
    with pytest.raises(ValueError, match=r"^segment_s: .*None: no segments"):
        identify_to_run(TANKER, [TRAN / "turning.csv"], params="Yccd", max_iterations=1,
                        diagnose=False, segment_s=segment_s, out=tmp_path / "i")
    with pytest.raises(ValueError, match=r"^segment_s: "):
        replay_to_run(TANKER, TRAN / "turning.csv", segment_s=segment_s, out=tmp_path / "r")
    with pytest.raises(ValueError, match=r"^segment_s: "):
        prepare_trials([read_trial(TRAN / "turning.csv")], segment_s=segment_s)
    assert list(tmp_path.iterdir()) == []
    assert len(prepare_trials([read_trial(TRAN / "turning.csv")], segment_s=None)) == 1


CONCEALED = ROOT / "trials" / "concealed"
MODEL = ROOT / "ships" / "esso_osaka_model.yaml"


def test_logged_wind_given_to_identify_is_in_the_model_and_not_searched_for(tmp_path):
    """--wind logged: the log's 2-m/s wind is in the fit from the start (the coefficients-only
    replay already agrees); the diagnosis has no wind to find, and says what it was given.
    Without it the same log's verdict is wind (tests/analysis/test_diagnosis.py)."""
    from shipman.environment.spec import environment_from_flags
    from shipman.report.identify_md import identify_markdown, identify_terminal
    summary, path = identify_to_run(MODEL, [CONCEALED / "wind_logged.csv"], params="Yv,Nr",
                                    per_trial=False, out=tmp_path / "i",
                                    environment=environment_from_flags(wind="logged"))
    d = summary["diagnosis"]
    assert d["verdict"] == "none"
    assert not any(c["name"] == "wind" for c in d["candidates"])
    assert summary["rmsd"]["initial"]["position_m"] < 0.1     # 0.31 m without the wind
    assert summary["environment_given"] == ["logged wind (true wind channels of the trial log)"]
    for text in (identify_terminal(summary), identify_markdown(summary)):
        assert "In the model from the start (not searched for): logged wind" in text
    ident = yaml.safe_load((path / "ship.identified.yaml").read_text())
    assert ident["metadata"]["identification"]["environment_given"] == summary["environment_given"]


def test_a_log_without_wind_channels_for_wind_logged_exits_2(tmp_path):
    p = subprocess.run([sys.executable, "-m", "shipman", "identify", str(MODEL),
                        str(CONCEALED / "wind_unlogged.csv"), "--params", "Nr", "--wind", "logged",
                        "--out", str(tmp_path / "i")], capture_output=True, text=True, timeout=600)
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert "wind_unlogged.csv" in p.stderr and "no wind channels" in p.stderr
    assert not (tmp_path / "i").exists()


def test_segmented_logs_are_not_offered_a_tidal_current():
    """A window is too short to tell a tidal change from model error; whole logs are."""
    from shipman.analysis.candidates import catalogue
    tr = read_trial(CONCEALED / "current_turning.csv")
    ship = load_ship(ROOT / "ships" / "kvlcc2.yaml")
    assert "tidal_current" in [c.name for c in catalogue(ship, [tr])]
    names = [c.name for c in catalogue(ship, tr.windows(300.0))]
    assert "tidal_current" not in names and "current" in names
    # what the model is given is not searched for: a wind given, no wind candidate
    assert "wind" not in [c.name for c in catalogue(ship, [tr], given=["wind"])]


def test_a_propeller_speed_far_from_the_ships_is_named_when_no_fit_can_start():
    """rpm logged in an rps column (60 x) is named with the trial; a speed within a
    factor 5 of the ship file's nominal is not."""
    from types import SimpleNamespace
    from shipman.identification import propeller_hint
    from shipman.io.ship import load_ship
    ship = load_ship(ROOT / "ships" / "kvlcc2.yaml")
    nominal = ship.particulars["nominal_rpm"] / 60.0
    wrong = SimpleNamespace(name="as_rps", n=np.full(50, 60.0 * nominal))
    right = SimpleNamespace(name="fine", n=np.full(50, 0.8 * nominal))
    hint = propeller_hint(ship, [wrong, right])
    assert "as_rps logs a propeller speed" in hint and "60 x" in hint and "fine" not in hint
    assert propeller_hint(ship, [right]) == ""
