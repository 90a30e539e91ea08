"""The jobs' option specs are the one home of each option: the CLI's flags, the study
file's schema and a job's command line all come from them."""

from __future__ import annotations

import pytest
import typer

from shipman.cli import app
from shipman.jobs.identify import DiagnoseOptions, IdentifyOptions, as_identify
from shipman.jobs.replay import ReplayOptions, refuse_simulate_only
from shipman.jobs.sensitivity import SensitivityOptions
from shipman.jobs.simulate import SimulateOptions
from shipman.study.config import MANOEUVRE_FIELDS, OPTIONS
from shipman.manoeuvres import Manoeuvre
from shipman.errors import InputError

COMMAND = typer.main.get_command(app)
CLASSES = {"identify": (IdentifyOptions,), "diagnose": (DiagnoseOptions,),
           "sensitivity": (SensitivityOptions,), "simulate": (SimulateOptions, ReplayOptions)}


@pytest.mark.parametrize("command", list(CLASSES))
def test_every_option_is_a_flag_of_its_command_with_its_default_and_help(command):
    params = {p.name: p for p in COMMAND.commands[command].params}
    for cls in CLASSES[command]:
        for f, spec in cls.specs():
            p = params[f.name]
            assert spec.primary in p.opts, (command, f.name, p.opts)
            assert p.default == f.default, (command, f.name)
            assert p.help == spec.help


@pytest.mark.parametrize("cls,values", [
    (IdentifyOptions, dict(params="Yv,Nr", method="trf", loss="soft_l1", threshold=0.2,
                           max_iterations=7, per_trial=False, diagnose=False, from_execute=True,
                           segment_s=30.0, sigma="position=2")),
    (SensitivityOptions, dict(threshold=0.05, measure="output", objective="heading")),
    (SimulateOptions, dict(kind="zigzag", rudder_deg=-20.0, zigzag_deg=10.0, speed_kn=12.5,
                           heading_deg=45.0, current="0.5@070", as_trial=True, noise="gps=1",
                           seed=3, check_imo=True, dt_s=0.5)),
])
def test_to_argv_parses_back_to_the_same_options(cls, values):
    """The command line a study writes for a job gives the job's options back."""
    opts = cls(**values)
    argv = opts.to_argv()
    command = {IdentifyOptions: "identify", SensitivityOptions: "sensitivity",
               SimulateOptions: "simulate"}[cls]
    ctx = COMMAND.commands[command].make_context(command, ["SHIP.yaml", "T.csv"][: 1 if cls is SimulateOptions else 2] + argv)
    assert cls(**{k: ctx.params[k] for k in cls.names()}) == opts


def test_defaults_give_no_flags():
    for cls in (IdentifyOptions, SensitivityOptions, SimulateOptions, ReplayOptions):
        assert cls().to_argv() == []


def test_the_study_schema_is_derived_from_the_specs():
    assert OPTIONS["identify"] == IdentifyOptions.study_kinds()
    assert OPTIONS["simulate"]["kind"] == SimulateOptions.study_kinds()["kind"]
    assert "program" not in OPTIONS["simulate"]          # a study cannot take a programme file
    # the manoeuvre fields are exactly the Manoeuvre dataclass's options
    assert set(MANOEUVRE_FIELDS) <= set(Manoeuvre.__dataclass_fields__)
    assert set(Manoeuvre.__dataclass_fields__) - set(MANOEUVRE_FIELDS) == {"spiral_steps_deg", "program"}


def test_diagnose_takes_identify_s_options_as_identify_declares_them():
    d = DiagnoseOptions(params="Yv", method="trf", segment_s=20.0)
    i = as_identify(d)
    assert (i.params, i.method, i.segment_s) == ("Yv", "trf", 20.0)
    assert (i.objective, i.loss, i.per_trial, i.diagnose) == ("weighted", "linear", False, True)
    idf = dict((f.name, f) for f in IdentifyOptions.__dataclass_fields__.values())
    for f, spec in DiagnoseOptions.specs():
        assert idf[f.name].metadata["spec"] == spec and idf[f.name].default == f.default


def test_a_replay_refuses_what_only_a_simulated_manoeuvre_uses():
    assert SimulateOptions(depth_m=30.0, current="0.5@070").flags_not_in(ReplayOptions) == []
    assert SimulateOptions(rudder_deg=20.0, as_trial=True).flags_not_in(ReplayOptions) == \
        ["--rudder", "--as-trial"]
    assert ReplayOptions(initial="log", depth_m=30.0).flags_not_in(SimulateOptions) == ["--initial"]
    with pytest.raises(InputError, match="--program"):
        refuse_simulate_only(SimulateOptions(program="p.csv"))


def test_the_cli_refuses_simulate_only_flags_with_a_trial(tmp_path):
    from typer.testing import CliRunner
    from pathlib import Path
    root = Path(__file__).resolve().parents[2]
    r = CliRunner().invoke(app, ["simulate", str(root / "ships" / "esso_190k.yaml"), "--trial",
                                 str(root / "trials" / "concealed" / "null.csv"), "--rudder", "20",
                                 "--out", str(tmp_path / "x")])
    assert r.exit_code == 2 and "--rudder" in r.output and not (tmp_path / "x").exists()


def test_a_replay_s_refusal_says_what_to_do_and_takes_a_study_s_mapping():
    """One rule (simulate_only) for the flags and a study's merged options; the
    message names every flag and says what to do."""
    from shipman.jobs.replay import simulate_only
    assert simulate_only({"noise": "gps=1", "depth_m": 30.0, "heading_deg": 0}) == ["noise"]
    assert simulate_only(SimulateOptions(noise="gps=1", depth_m=30.0)) == ["noise"]
    assert simulate_only({"as_trial": False, "current": "0.5@070"}) == []
    with pytest.raises(InputError) as e:
        refuse_simulate_only(SimulateOptions(noise="gps=1"))
    assert str(e.value) == ("--noise: not used by a replay of --trial (it sets up a simulated "
                            "manoeuvre); drop it or simulate without --trial")
    with pytest.raises(InputError) as e:
        refuse_simulate_only(SimulateOptions(rudder_deg=20.0, as_trial=True))
    assert str(e.value) == ("--rudder, --as-trial: not used by a replay of --trial (they set "
                            "up a simulated manoeuvre); drop them or simulate without --trial")


def test_the_export_options_rule_is_one_for_flags_and_study_options():
    """noise and sample_dt need as_trial, seed needs noise: from the options (the command
    line) and from a mapping (a study's merged options) alike."""
    from shipman.jobs.simulate import needless, refuse_needless
    assert [k for k, _, _ in needless(SimulateOptions(noise="gps=1", sample_dt=2.0))] == \
        ["noise", "sample_dt"]
    assert needless({"noise": "gps=1", "sample_dt": 2.0, "as_trial": True}) == []
    assert needless({"seed": 3, "as_trial": True}) == [("seed", "noise", "it seeds the noise")]
    assert needless(SimulateOptions()) == []
    with pytest.raises(InputError) as e:            # every one at once, as flags
        refuse_needless(SimulateOptions(noise="gps=1", sample_dt=2.0))
    assert e.value.problems == [
        "--noise only applies with --as-trial (the trial log it writes); add --as-trial or "
        "drop --noise",
        "--sample-dt only applies with --as-trial (the trial log it writes); add --as-trial "
        "or drop --sample-dt"]
