"""Study files: schema, all problems at once with key paths, globs and directories, stable jobs."""

import pytest

from _study_util import FIT, TANKER, run_cli, write_study
from shipman.errors import InputError
from shipman.study.config import load_study, study_from_dict


def test_globs_directories_and_group(workspace):
    st = study_from_dict({"ships": ["ships/*.yaml"], "trials": ["trials/"], "group": "each",
                          "options": FIT}, base=workspace, command="identify")
    assert [j.trial_labels for j in st.jobs] == [(f"trials/turn{i}.csv",) for i in range(4)]
    assert all(j.ship_label == "ships/tanker.yaml" for j in st.jobs)
    assert all(j.options == {"params": "Yuv,Nuv", "diagnose": False, "per_trial": False}
               for j in st.jobs)
    joint = study_from_dict({"ships": ["ships/tanker.yaml"], "trials": ["trials/turn[02].csv"]},
                            base=workspace, command="identify")
    assert len(joint.jobs) == 1
    assert joint.jobs[0].trial_labels == ("trials/turn0.csv", "trials/turn2.csv")


def test_every_problem_reported_with_its_key_path(workspace):
    data = {
        "ships": ["ships/none*.yaml", {"path": "ships/tanker.yaml", "colour": "red",
                                       "options": {"method": "newton"}}],
        "trials": ["trials/missing.csv", "nowhere/"],
        "group": "pairs",
        "options": {"params": 3, "max_iterations": 0, "diagnose": "yes", "threshold": 2,
                    "sigma": "position=-1", "solver": "x"},
        "variants": [{"loss": "square"}],
        "refit": {"rmsd_increase": -1, "channels": ["nope"]},
        "manoeuvres": [{"kind": "turning"}],
        "colour": 1,
    }
    with pytest.raises(InputError) as e:
        study_from_dict(data, base=workspace, command="identify", source="s.yaml")
    text = str(e.value)
    for needle in ("ships[0]: 'ships/none*.yaml' matches no file",
                   "ships[1].colour: unknown key",
                   "ships[1].options.method: 'newton' is not one of batch-lm, trf, lm, slsqp, bfgs",
                   "trials[0]: 'trials/missing.csv' not found",
                   "trials[1]: 'nowhere/' not found",
                   "group: 'pairs' is not one of joint, each",
                   "options.params: expected auto",
                   "options.max_iterations: must be a whole number >= 1",
                   "options.diagnose: must be true or false",
                   "options.threshold: must be in (0, 1)",
                   "options.sigma:",
                   "options.solver: unknown option for identify",
                   "variants[0].name: missing",
                   "variants[0].loss: 'square' is not one of",
                   "refit.rmsd_increase: must be a finite number >= 0",
                   "refit.channels: expected a list of",
                   "manoeuvres: only for simulate studies",
                   "colour: unknown key"):
        assert needle in text, needle
    assert text.startswith("s.yaml: ")
    assert "\n" not in text
    assert len(e.value.problems) >= 18


def test_command_mismatch_and_missing_command(workspace):
    with pytest.raises(InputError, match="run it with that command"):
        study_from_dict({"command": "simulate", "ships": ["ships/tanker.yaml"]},
                        base=workspace, command="identify")
    with pytest.raises(InputError, match="command: missing"):
        study_from_dict({"ships": ["ships/tanker.yaml"]}, base=workspace)


def test_no_trials_is_a_config_problem(workspace):
    with pytest.raises(InputError, match="no trial logs"):
        study_from_dict({"ships": ["ships/tanker.yaml"]}, base=workspace, command="identify")


def test_per_ship_trials_options_and_variants(workspace):
    data = {"ships": [{"path": "ships/tanker.yaml", "trials": ["trials/turn1.csv"],
                       "options": {"method": "lm"}},
                      {"path": str(TANKER)}],
            "trials": ["trials/turn0.csv"], "options": FIT,
            "variants": [{"name": "plain"}, {"name": "robust", "loss": "soft_l1"}]}
    st = study_from_dict(data, base=workspace, command="identify",
                         overrides={"max_iterations": 7})
    assert len(st.jobs) == 4
    a, b, c, d = st.jobs
    assert a.trial_labels == ("trials/turn1.csv",) and a.options["method"] == "lm"
    assert b.variant == "robust" and b.options["loss"] == "soft_l1"
    assert c.ship_label == str(TANKER) and c.trial_labels == ("trials/turn0.csv",)
    assert all(j.options["max_iterations"] == 7 for j in st.jobs)   # command line wins
    assert len({j.id for j in st.jobs}) == 4


def test_simulate_manoeuvres_and_replays(workspace):
    st = study_from_dict({"ships": ["ships/tanker.yaml"], "options": {"dt_s": 2.0, "rpm": 60},
                          "manoeuvres": [{"kind": "turning", "rudder_deg": 35},
                                         {"kind": "zigzag", "rudder_deg": 10, "zigzag_deg": 10}],
                          "trials": ["trials/turn0.csv"]}, base=workspace, command="simulate")
    kinds = [(j.command, j.options.get("kind")) for j in st.jobs]
    assert kinds == [("simulate", "turning"), ("simulate", "zigzag"), ("replay", None)]
    assert st.jobs[1].options == {"dt_s": 2.0, "rpm": 60.0, "kind": "zigzag", "rudder_deg": 10.0,
                                  "zigzag_deg": 10.0}
    with pytest.raises(InputError, match=r"manoeuvres\[0\]\.rudder: not a manoeuvre field"):
        study_from_dict({"ships": ["ships/tanker.yaml"], "manoeuvres": [{"rudder": 3}]},
                        base=workspace, command="simulate")


def test_job_ids_and_seeds_are_stable(workspace):
    data = {"ships": ["ships/tanker.yaml"], "trials": ["trials/"], "group": "each", "seed": 5}
    a = study_from_dict(data, base=workspace, command="identify")
    b = study_from_dict(data, base=workspace, command="identify")
    assert [j.to_dict() for j in a.jobs] == [j.to_dict() for j in b.jobs]
    assert a.key == b.key
    # contents do not enter the key or the ids: a changed trial is the same job
    (workspace / "trials" / "turn0.csv").write_text(
        (workspace / "trials" / "turn0.csv").read_text() + "\n")
    c = study_from_dict(data, base=workspace, command="identify")
    assert c.key == a.key
    d = study_from_dict({**data, "seed": 6}, base=workspace, command="identify")
    assert [j.seed for j in d.jobs] != [j.seed for j in a.jobs]
    # a joint fit keeps its id when trials are added (a re-fit matches it)
    j1 = study_from_dict({"ships": ["ships/tanker.yaml"], "trials": ["trials/turn0.csv"]},
                         base=workspace, command="identify").jobs[0]
    j2 = study_from_dict({"ships": ["ships/tanker.yaml"], "trials": ["trials/"]},
                         base=workspace, command="identify").jobs[0]
    assert j1.id == j2.id


def test_yaml_syntax_error_names_the_line(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text("ships: [a\ntrials: ]\n")
    with pytest.raises(InputError, match="line 2"):
        load_study(f, command="identify")


def test_cli_bad_study_exits_2_with_one_line(workspace):
    f = write_study(workspace / "bad.yaml", ships=["ships/none.yaml"], trials=["trials/"],
                    options={"method": "newton"})
    p = run_cli("identify", "--config", f, "--out", workspace / "run")
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in p.stderr
    assert "ships[0]: 'ships/none.yaml' not found" in lines[0]
    assert "options.method" in lines[0]
    assert not (workspace / "run").exists()


def test_cli_config_and_positional_refused(workspace):
    f = write_study(workspace / "s.yaml", ships=["ships/tanker.yaml"], trials=["trials/"])
    p = run_cli("identify", TANKER, workspace / "trials" / "turn0.csv", "--config", f)
    assert p.returncode == 2 and "not both" in p.stderr
    p = run_cli("identify", TANKER, workspace / "trials" / "turn0.csv", "--workers", "2")
    assert p.returncode == 2 and "--config" in p.stderr
    p = run_cli("sensitivity", "--config", f, "--workers", "0")
    assert p.returncode == 2 and "--workers" in p.stderr
    p = run_cli("simulate", "--config", f, "--trial", workspace / "trials" / "turn0.csv")
    assert p.returncode == 2 and "--trial" in p.stderr
    p = run_cli("identify")             # without --config: the arguments are still required
    assert p.returncode == 2 and "Missing argument" in p.stderr


@pytest.mark.parametrize("params,problem", [
    ("Yuv,Nuv,Yuv", "options.params: Yuv given twice"),
    (["Yuv", "Yuv", "Nuv", "Nuv"], "options.params: Yuv, Nuv given twice"),
    (" , ", "options.params: empty; give auto or coefficient names NAME,NAME"),
])
def test_params_name_each_coefficient_once(workspace, params, problem):
    """The rule --params is checked with too (shipman.study.config.check_value)."""
    with pytest.raises(InputError) as e:
        study_from_dict({"ships": ["ships/tanker.yaml"], "trials": ["trials/turn0.csv"],
                         "options": {"params": params}}, base=workspace, command="identify")
    assert e.value.problems == [problem]


def test_a_manoeuvre_s_problems_are_reported_with_the_file_s_others(workspace):
    """docs/studies.md: everything checkable without running is reported at once; a
    manoeuvre is checked as its job would check it (before: the first problem only, and
    a bad duration_s a failed job after the study had started)."""
    f = write_study(workspace / "bad_kind.yaml", ships=["ships/tanker.yaml"],
                    manoeuvres=[{"kind": "barrelroll", "duration_s": -30}])
    with pytest.raises(InputError) as e:
        load_study(f, command="simulate")
    assert e.value.problems == [
        "manoeuvres[0].kind: 'barrelroll' is not one of turning, initial_turning, zigzag, "
        "pullout, spiral, reverse_spiral, stopping, straight",
        "manoeuvres[0].duration_s: must be in (0, 1e6) s, got -30.0"]
    p = run_cli("simulate", "--config", f, "--out", workspace / "run")
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1
    assert "manoeuvres[0].kind" in p.stderr and "manoeuvres[0].duration_s" in p.stderr
    assert not (workspace / "run").exists()


def test_a_manoeuvre_s_problem_names_the_key_that_set_it_and_the_ship_it_is_for(workspace):
    small = workspace / "ships" / "small.yaml"
    text = (workspace / "ships" / "tanker.yaml").read_text()
    small.write_text(text.replace("max_deg: 35", "max_deg: 30"))
    assert small.read_text() != text
    data = {"ships": ["ships/tanker.yaml", "ships/small.yaml"], "options": {"dt_s": 20},
            "variants": [{"name": "both", "rpm": 40, "speed_kn": 8}],
            "manoeuvres": [{"kind": "zigzag", "rudder_deg": 33, "zigzag_deg": 100}, "turning"]}
    with pytest.raises(InputError) as e:
        study_from_dict(data, base=workspace, command="simulate")
    problems = e.value.problems
    assert "options.dt_s: must be in (0, 10] s, got 20.0" in problems
    assert "variants[0]: give either --rpm or --speed-kn, not both" in problems
    assert "manoeuvres[1]: give either --rpm or --speed-kn, not both" not in problems
    assert "manoeuvres[0].zigzag_deg: switching heading must be in (0, 90) deg, got 100.0" in problems
    # the rudder limit of one ship: that ship named; the default 35 deg of the turning too
    assert ("manoeuvres[0].rudder_deg: 33.0 deg exceeds the ship's rudder limit rudder.max_deg = "
            "30.0 deg (ship ships/small.yaml)") in problems
    assert ("manoeuvres[1].rudder_deg: 35.0 deg exceeds the ship's rudder limit rudder.max_deg = "
            "30.0 deg (ship ships/small.yaml)") in problems
    assert len(problems) == 5, problems
    # a good study still loads, and a ship file that does not load is its job's problem
    (workspace / "ships" / "broken.yaml").write_text("model: nope\n")
    st = study_from_dict({"ships": ["ships/tanker.yaml", "ships/broken.yaml"],
                          "manoeuvres": [{"kind": "turning", "duration_s": 60}]},
                         base=workspace, command="simulate")
    assert len(st.jobs) == 2


@pytest.mark.parametrize("options, problem", [
    ({"noise": "gps=1"}, "options.noise only applies with as_trial: true (the trial log it "
                         "writes); add as_trial: true or drop options.noise"),
    ({"sample_dt": 1.0, "as_trial": False},
     "options.sample_dt only applies with as_trial: true (the trial log it writes); add "
     "as_trial: true or drop options.sample_dt"),
])
def test_an_export_option_without_as_trial_is_refused_as_the_flag_is(workspace, options, problem):
    """The study ignored noise and sample_dt without as_trial (no trial log, nothing
    said), while the command line refuses --noise without --as-trial; one rule for both."""
    data = {"ships": ["ships/tanker.yaml"], "options": options, "manoeuvres": ["turning"]}
    with pytest.raises(InputError) as e:
        study_from_dict(data, base=workspace, command="simulate")
    assert e.value.problems == [problem]
    f = write_study(workspace / "noise.yaml", **data)
    p = run_cli("simulate", "--config", f, "--out", workspace / "run")
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert p.stderr.strip().splitlines() == [f"shipman: error: {f}: {problem}"]
    assert not (workspace / "run").exists()


def test_an_export_option_is_refused_where_the_merged_options_lack_as_trial(workspace):
    """Merged as the jobs merge them (study, ship, variant): noise of the study's options
    with as_trial in one variant only names the other variant; given where as_trial is,
    it loads."""
    data = {"ships": ["ships/tanker.yaml"], "options": {"noise": "gps=1", "duration_s": 60},
            "variants": [{"name": "export", "as_trial": True}, {"name": "plain"}],
            "manoeuvres": ["turning"]}
    with pytest.raises(InputError) as e:
        study_from_dict(data, base=workspace, command="simulate")
    assert e.value.problems == [
        "options.noise only applies with as_trial: true (the trial log it writes); add "
        "as_trial: true or drop options.noise (ship ships/tanker.yaml, variant plain)"]
    with pytest.raises(InputError) as e:
        study_from_dict({**data, "variants": [{"name": "export", "as_trial": True},
                                              {"name": "plain", "sample_dt": 2.0}]},
                        base=workspace, command="simulate")
    assert [p.split(" only")[0] for p in e.value.problems] == ["options.noise",
                                                               "variants[1].sample_dt"]
    ok = study_from_dict({**data, "options": {"noise": "gps=1", "as_trial": True}},
                         base=workspace, command="simulate")
    assert len(ok.jobs) == 2 and all(j.options["noise"] == "gps=1" for j in ok.jobs)


def test_yaml_1_1_booleans_and_base_60_numbers_are_refused_with_what_to_write(workspace):
    """PyYAML took per_trial: no for false and duration_s: 1:30 for 90 without a word;
    the YAML 1.2 loader reads them as text, and each key says what to write."""
    f = workspace / "yaml11.yaml"
    f.write_text("ships: [ships/tanker.yaml]\nseed: 1:00\n"
                 "options: {as_trial: yes, check_imo: off, duration_s: 1:30, noise: gps=1}\n"
                 "manoeuvres: [{kind: turning, rudder_deg: 0:35}]\n")
    with pytest.raises(InputError) as e:
        load_study(f, command="simulate")
    bool_note = "in YAML 1.1 only; shipman reads YAML 1.2: write true or false)"
    number_note = "in YAML 1.1 only; shipman reads YAML 1.2: write a decimal number)"
    assert e.value.problems == [
        f"seed: must be a whole number >= 0, got '1:00' ('1:00' is the base-60 number 60 "
        f"{number_note}",
        f"options.as_trial: must be true or false, got 'yes' ('yes' is true {bool_note}",
        f"options.check_imo: must be true or false, got 'off' ('off' is false {bool_note}",
        f"options.duration_s: expected a finite number, got '1:30' ('1:30' is the base-60 "
        f"number 90 {number_note}",
        f"manoeuvres[0].rudder_deg: expected a finite number, got '0:35' ('0:35' is the base-60 "
        f"number 35 {number_note}"]            # not also: noise needs as_trial
    p = run_cli("simulate", "--config", f, "--out", workspace / "run")
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and str(f) in p.stderr
    assert not (workspace / "run").exists()
    f.write_text("ships: [ships/tanker.yaml]\noptions: {as_trial: true, check_imo: false, "
                 "duration_s: 90, noise: gps=1}\nmanoeuvres: [{kind: turning, rudder_deg: 35}]\n")
    assert load_study(f, command="simulate").jobs[0].options["as_trial"] is True


def _replay_problem(key: str, ships: str = "") -> str:
    return (f"{key}: not used by a replay of trial logs (it sets up a simulated manoeuvre); "
            f"drop it or list manoeuvres: to simulate beside the replays{ships}")


@pytest.mark.parametrize("options, keys", [
    ({"noise": "gps=1", "as_trial": True}, ["as_trial", "noise"]),
    ({"sample_dt": 2.0}, ["sample_dt"]),
    ({"rudder_deg": 20, "kind": "zigzag", "dt_s": 1.0}, ["kind", "rudder_deg", "dt_s"]),
    ({"check_imo": True}, ["check_imo"]),
])
def test_a_study_that_only_replays_refuses_what_only_a_simulation_uses(workspace, options, keys):
    """Trials and no manoeuvres: every job replays a log, and the study dropped noise,
    as_trial, rudder_deg, ... without a word, while the command line refuses them with
    --trial; one rule for both, each key named, nothing written."""
    data = {"ships": ["ships/tanker.yaml"], "trials": ["trials/turn0.csv"], "options": options}
    with pytest.raises(InputError) as e:
        study_from_dict(data, base=workspace, command="simulate")
    assert e.value.problems == [_replay_problem(f"options.{k}") for k in keys]
    f = write_study(workspace / "replay.yaml", **data)
    p = run_cli("simulate", "--config", f, "--out", workspace / "run")
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert p.stderr.strip().splitlines() == [
        f"shipman: error: {f}: " + "; ".join(_replay_problem(f"options.{k}") for k in keys)]
    assert not (workspace / "run").exists()
    assert not list(workspace.glob(".*.study"))


def test_a_replay_only_option_names_the_ship_entry_variant_or_command_line(workspace):
    data = {"ships": [{"path": "ships/tanker.yaml", "options": {"as_trial": True}}],
            "trials": ["trials/turn0.csv"], "variants": [{"name": "a", "hold_s": 30}, {"name": "b"}]}
    with pytest.raises(InputError) as e:
        study_from_dict(data, base=workspace, command="simulate", overrides={"rudder_deg": 10.0})
    assert e.value.problems == [
        _replay_problem("command line.rudder_deg"),
        _replay_problem("variants[0].hold_s", " (ship ships/tanker.yaml, variant a)"),
        _replay_problem("ships[0].options.as_trial")]
    f = write_study(workspace / "replay.yaml", **{**data, "variants": [{"name": "a"}]})
    p = run_cli("simulate", "--config", f, "--rudder", "10", "--out", workspace / "run")
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert p.stderr.strip().splitlines() == [
        f"shipman: error: {f}: {_replay_problem('command line.rudder_deg')}; "
        f"{_replay_problem('ships[0].options.as_trial')}"]
    assert not (workspace / "run").exists()


def test_what_a_replay_takes_and_what_a_simulated_manoeuvre_uses_still_load(workspace):
    """depth_m and the environment are a replay's; an option at its default (as_trial:
    false, heading_deg: 0) sets nothing, as a flag left at its default; with manoeuvres
    (or a ship without trials, which simulates) a simulate-only option is used."""
    replay = {"ships": ["ships/tanker.yaml"], "trials": ["trials/turn0.csv"],
              "options": {"depth_m": 40.0, "current": "0.5@070", "as_trial": False,
                          "heading_deg": 0}}
    st = study_from_dict(replay, base=workspace, command="simulate")
    assert [(j.command, j.options) for j in st.jobs] == [
        ("replay", {"depth_m": 40.0, "current": "0.5@070"})]
    both = study_from_dict({**replay, "options": {"rudder_deg": 20, "as_trial": True},
                            "manoeuvres": [{"kind": "turning", "duration_s": 60}]},
                           base=workspace, command="simulate")
    assert [j.command for j in both.jobs] == ["simulate", "replay"]
    assert both.jobs[0].options["rudder_deg"] == 20 and both.jobs[1].options == {}
    # one ship simulates (no trials of its own), the other replays its own: the study's
    # rudder_deg is used; the replaying ship's own is not, and says which ship
    (workspace / "ships" / "other.yaml").write_bytes((workspace / "ships" / "tanker.yaml").read_bytes())
    mixed = {"ships": ["ships/tanker.yaml",
                       {"path": "ships/other.yaml", "trials": ["trials/turn1.csv"]}],
             "options": {"rudder_deg": 20, "duration_s": 60}}
    st = study_from_dict(mixed, base=workspace, command="simulate")
    assert [j.command for j in st.jobs] == ["simulate", "replay"]
    mixed["ships"][1]["options"] = {"check_imo": True}
    with pytest.raises(InputError) as e:
        study_from_dict(mixed, base=workspace, command="simulate")
    assert e.value.problems == [_replay_problem("ships[1].options.check_imo",
                                                " (ship ships/other.yaml)")]


def test_a_study_refuses_for_a_replay_what_the_command_line_refuses(workspace):
    """The same options found from the flags and from a study's merged options."""
    from shipman.jobs.replay import simulate_only
    from shipman.jobs.simulate import SimulateOptions
    from shipman.study.config import OPTIONS
    values = {"rudder_deg": 20.0, "noise": "gps=1", "depth_m": 30.0, "wind": "10@090",
              "as_trial": True, "check_imo": True, "dt_s": 1.0}
    assert set(values) <= set(OPTIONS["simulate"])
    refused = simulate_only(SimulateOptions(**values))
    assert refused == simulate_only(values) == ["rudder_deg", "dt_s", "as_trial", "noise",
                                                 "check_imo"]
    with pytest.raises(InputError) as e:
        study_from_dict({"ships": ["ships/tanker.yaml"], "trials": ["trials/turn0.csv"],
                         "options": values}, base=workspace, command="simulate")
    assert [p.split(":")[0] for p in e.value.problems] == [f"options.{k}" for k in refused]


def test_params_the_ship_does_not_have_are_refused_before_anything_runs(workspace):
    """A coefficient name the model lacks is refused with the file's other problems, naming
    the key that set it (as --params is on the command line), not left to fail its job."""
    data = {"ships": ["ships/tanker.yaml"], "trials": ["trials/turn0.csv"],
            "options": {"params": ["Nvr", "Foo"]},
            "variants": [{"name": "file"}, {"name": "typo", "params": "Nrv,Yuv"}]}
    with pytest.raises(InputError) as e:
        study_from_dict(data, base=workspace, command="identify")
    assert e.value.problems == [
        "options.params: not coefficients of model 'vbg_tanker': Foo (ship ships/tanker.yaml)",
        "variants[1].params: not coefficients of model 'vbg_tanker': Nrv (did you mean 'Nvr'?) "
        "(ship ships/tanker.yaml)"]
    ok = study_from_dict({**data, "options": {"params": "Nvr,Yuv"}, "variants": [{"name": "a"}]},
                         base=workspace, command="identify")
    assert ok.jobs[0].options["params"] == "Nvr,Yuv"
