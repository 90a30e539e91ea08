"""Impossible values in ship files are refused, across keys, with the key, the bound and
the key it comes from (shipman/io/ship.py; docs/ship-file.md, "Proportions"); real
extremes (keel yachts, round hulls, tunnel sterns, negative wakes) still load."""

import copy
import subprocess
import sys

import pytest
import yaml
from _paths import ROOT, SHIPS
from shipman.errors import InputError
from shipman.io.ship import load_ship, ship_from_dict

SHIP_FILES = sorted(p for p in ROOT.rglob("*.yaml")
                    if ".git" not in p.parts and "runs" not in p.relative_to(ROOT).parts[:1])


def _ship_dict(name):
    return yaml.safe_load((SHIPS / name).read_text())


def _with(name, **changes):
    """A bundled ship with ``section.key`` values changed (``None`` deletes the key)."""
    d = copy.deepcopy(_ship_dict(name))
    for path, v in changes.items():
        section, key = path.split("__")
        if v is None:
            d[section].pop(key, None)
        else:
            d[section][key] = v
    return d


def _problems(d):
    """The problems of refusing ``d``, without the note of a particulars-only ship that its
    coefficients are estimated once the other problems are fixed."""
    with pytest.raises(InputError) as err:
        ship_from_dict(d, source="bad.yaml")
    return [p for p in err.value.problems if not p.startswith("coefficients: 39 not given")]


def test_every_ship_file_in_the_repository_loads():
    ships = [p for p in SHIP_FILES
             if isinstance(d := yaml.safe_load(p.read_text()), dict) and "particulars" in d]
    assert len(ships) >= 9                      # ships/ (7), tests/studies/data, trials/tran2014
    for p in ships:
        load_ship(p)


# the fuzz finds: each refused with one problem naming the key and its bound
REFUSED = [
    ("esso_190k.yaml", {"particulars__nominal_rpm": 500},
     "particulars.nominal_rpm: 500 exceeds propulsion.max_rpm = 80"),
    ("esso_190k.yaml", {"particulars__T_m": 5000},
     "particulars.T_m: 5000 m must be less than 2 x particulars.B_m = 94.34 m"),
    ("kvlcc2.yaml", {"particulars__T_m": 400},
     "particulars.T_m: 400 m must be less than 2 x particulars.B_m = 116 m"),
    ("kvlcc2.yaml", {"particulars__xG_m": 5000},
     ("particulars.xG_m: 5000 m puts the centre of gravity outside the ship: |xG_m| must be "
      "less than particulars.Lpp_m / 2 = 160 m")),
    ("kvlcc2.yaml", {"particulars__xG_m": -160},
     ("particulars.xG_m: -160 m puts the centre of gravity outside the ship: |xG_m| must be "
      "less than particulars.Lpp_m / 2 = 160 m (xG_m is from midship, forward positive)")),
    ("kvlcc2.yaml", {"particulars__kzz_m": -80}, "particulars.kzz_m: must be > 0, got -80"),
    ("kvlcc2.yaml", {"particulars__kzz_m": 320},
     "particulars.kzz_m: 320 m must be less than particulars.Lpp_m = 320 m"),
    ("s175.yaml", {"particulars__kyy_m": 400},
     "particulars.kyy_m: 400 m must be less than particulars.Lpp_m = 175 m"),
    ("s175.yaml", {"particulars__kzz_m": 0}, "particulars.kzz_m: must be > 0, got 0"),
    ("s175.yaml", {"particulars__H_R_m": -7.8}, "particulars.H_R_m: must be > 0, got -7.8"),
    ("kvlcc2.yaml", {"particulars__D_P_m": 900},
     "particulars.D_P_m: 900 m must be less than 2 x particulars.T_m = 41.6 m"),
    ("s175.yaml", {"particulars__D_P_m": 18.5},       # the deepest draught is T_aft_m
     "particulars.D_P_m: 18.5 m must be less than 2 x particulars.T_aft_m = 18 m"),
    ("esso_osaka.yaml", {"particulars__T_m": 40.0, "particulars__D_P_m": 54.0,
                         "particulars__displacement_m3": 572000.0},
     "particulars.D_P_m: 54 m must be less than particulars.B_m = 53 m"),
    ("kvlcc2.yaml", {"particulars__H_R_m": 45},
     "particulars.H_R_m: 45 m must be less than 2 x particulars.T_m = 41.6 m"),
    ("kvlcc2.yaml", {"particulars__A_R_m2": 7000},
     "particulars.A_R_m2: 7000 m^2 must be less than particulars.Lpp_m x T_m = 6656 m^2"),
    ("kvlcc2.yaml", {"particulars__B_m": 640, "particulars__displacement_m3": 3.45e6},
     "particulars.B_m: 640 m must be less than 2 x particulars.Lpp_m = 640 m"),
    ("kvlcc2.yaml", {"coefficients__wP0": 5}, ("coefficients.wP0: must be in (-1, 1) (wake "
                                               "fraction), got 5")),
    ("kvlcc2.yaml", {"coefficients__wP0": 1.0}, "coefficients.wP0: must be in (-1, 1)"),
    ("kvlcc2.yaml", {"coefficients__tP": -1.0}, ("coefficients.tP: must be in (-1, 1) (thrust "
                                                 "deduction), got -1")),
    ("s175.yaml", {"coefficients__wP0": 1.2}, "coefficients.wP0: must be in (-1, 1)"),
    ("esso_190k.yaml", {"coefficients__t": 1.5}, ("coefficients.t: must be in (-1, 1) (thrust "
                                                  "deduction), got 1.5")),
    ("kvlcc2.yaml", {"coefficients__xR": -5}, ("coefficients.xR: must be in (-1, 1) (rudder "
                                               "position x_R / Lpp")),
    ("s175.yaml", {"coefficients__xP": 1.5}, ("coefficients.xP: must be in (-1, 1) (propeller "
                                              "position x_P / Lpp")),
    ("kvlcc2.yaml", {"particulars__displacement_m3": 700000.0},
     ("particulars.displacement_m3: 700000 m^3 is 2.24 times particulars.Lpp_m x B_m "
      "x T_m x CB = 3.127e+05 m^3")),
    ("kvlcc2.yaml", {"particulars__displacement_m3": 150000.0},
     "particulars.displacement_m3: 150000 m^3 is 0.48 times"),
    ("s175.yaml", {"particulars__displacement_m3": 1e5},        # no CB: the box L B T
     ("particulars.displacement_m3: 100000 m^3 is 2.65 times particulars.Lpp_m x B_m "
      "x T_m = 3.778e+04 m^3")),
    ("esso_osaka_model.yaml", {"particulars__mass_kg": 2446.0},   # kg logged as 10 x
     ("particulars.mass_kg: 2446 kg (2.446 m^3 of water) is 9.99 times particulars.Lpp_m x B_m x "
      "T_m x CB = 0.2447 m^3")),
    ("kvlcc2_l7.yaml", {"particulars__mass_kg": 327.0},           # beside displacement_m3
     "particulars.mass_kg: 327 kg is 0.1 times rho_kgpm3 x displacement_m3 = 3270 kg"),
]


@pytest.mark.parametrize("name, changes, message", REFUSED,
                         ids=[f"{n}:{','.join(c)}" for n, c, _ in REFUSED])
def test_impossible_values_are_refused_with_key_and_bound(name, changes, message):
    problems = _problems(_with(name, **changes))
    assert len(problems) == 1, problems
    assert problems[0].startswith(message), problems


def test_a_wrong_draught_is_one_problem_not_also_a_wrong_volume():
    # T 5000 m also makes V / (L B T C_B) 0.004; only the draught is named
    problems = _problems(_with("esso_190k.yaml", particulars__T_m=5000))
    assert problems == [("particulars.T_m: 5000 m must be less than 2 x particulars.B_m = "
                         "94.34 m; check the units")]


def test_bad_values_are_named_once_by_their_own_check():
    # a text beam is a type problem; the beam-based bounds are not checked against it
    assert _problems(_with("kvlcc2.yaml", particulars__B_m="wide")) == \
        ["particulars.B_m: expected a number, got str 'wide'"]


# real extremes, each near one bound: they must load
EXTREMES = [
    ("keel yacht, T = B (AC75: 5 m / 5 m)", "kvlcc2.yaml",
     {"particulars__T_m": 58.0, "particulars__displacement_m3": 312600.0 * 58 / 20.8}),
    ("round hull, B = 1.25 Lpp (Novgorod)", "esso_190k.yaml",
     {"particulars__B_m": 381.0, "particulars__CB": None}),
    ("tunnel stern, D_P = 1.36 T (Consuta)", "kvlcc2.yaml", {"particulars__D_P_m": 28.3}),
    ("ballast, D_P = 1.2 T", "esso_osaka.yaml",
     {"particulars__T_m": 7.6, "particulars__displacement_m3": 108660.0,
      "particulars__H_R_m": 13.83}),
    ("twin-screw fine hull: negative wake and thrust deduction", "kvlcc2.yaml",
     {"coefficients__wP0": -0.1, "coefficients__tP": -0.05}),
    ("full-form model wake 0.9, thrust deduction 0.6", "kvlcc2_l7.yaml",
     {"coefficients__wP0": 0.9, "coefficients__tP": 0.6}),
    ("catamaran: V / (L B T) = 0.1 over its overall beam, no CB", "s175.yaml",
     {"particulars__displacement_m3": 3778.0}),
    ("V at 1.9 L B T C_B (the wrong C_B, still within the factor 2)", "kvlcc2.yaml",
     {"particulars__displacement_m3": 594000.0}),
    ("centre of gravity at 0.45 Lpp, radius of gyration 0.9 Lpp", "kvlcc2.yaml",
     {"particulars__xG_m": 144.0, "particulars__kzz_m": 288.0}),
    ("propeller and rudder beyond the perpendiculars", "s175.yaml",
     {"coefficients__xP": -0.9, "coefficients__xR": 0.9}),
    ("nominal rpm at the limit", "esso_190k.yaml", {"particulars__nominal_rpm": 80.0}),
]


@pytest.mark.parametrize("what, name, changes", EXTREMES, ids=[e[0] for e in EXTREMES])
def test_real_extremes_still_load(what, name, changes):
    ship_from_dict(_with(name, **changes))


def test_cli_names_file_key_and_bound_in_one_line(tmp_path):
    f = tmp_path / "wake.yaml"
    f.write_text(yaml.safe_dump(_with("kvlcc2.yaml", coefficients__wP0=5)))
    p = subprocess.run([sys.executable, "-m", "shipman", "simulate", str(f), "--duration", "30",
                        "--out", str(tmp_path / "never")], capture_output=True, text=True,
                       check=False, timeout=300)
    assert p.returncode == 2, p.stderr
    assert "Traceback" not in p.stderr
    assert p.stderr.strip().splitlines() == [
        f"shipman: error: {f}: coefficients.wP0: must be in (-1, 1) (wake fraction), got 5"]
    assert not (tmp_path / "never").exists()


@pytest.mark.parametrize("key, value", [("rho_kgpm3", 1.025), ("CB", 1.5)])
def test_a_bad_density_or_block_coefficient_is_not_also_a_wrong_volume(key, value):
    problems = _problems(_with("kvlcc2.yaml", **{f"particulars__{key}": value}))
    assert len(problems) == 1 and problems[0].startswith(f"particulars.{key}: "), problems


def test_the_block_coefficient_gives_the_displacement_when_neither_volume_nor_mass_is_given():
    d = _with("kvlcc2.yaml", particulars__displacement_m3=None, particulars__mass_kg=None)
    p = d["particulars"]
    ship = ship_from_dict(d)
    assert ship.particulars["displacement_m3"] == pytest.approx(p["CB"] * p["Lpp_m"] * p["B_m"]
                                                                * p["T_m"], rel=1e-12)
    assert ship.mass_kg == pytest.approx(ship.rho * ship.particulars["displacement_m3"])
    # without CB too there is nothing to take the volume from; a CB out of range is named once
    assert _problems(_with("kvlcc2.yaml", particulars__displacement_m3=None,
                           particulars__CB=None)) == [
        "particulars.displacement_m3: missing (or give particulars.mass_kg, or particulars.CB "
        "for CB x Lpp_m x B_m x T_m)"]
    bad = _problems(_with("kvlcc2.yaml", particulars__displacement_m3=None, particulars__CB=1.5))
    assert len(bad) == 1 and bad[0].startswith("particulars.CB: "), bad


def test_a_model_file_without_its_coefficients_is_one_problem_naming_the_first_few():
    d = _ship_dict("esso_190k.yaml")
    given = sorted(d["coefficients"])
    d["coefficients"] = {}
    with pytest.raises(InputError) as err:
        ship_from_dict(d, source="bare.yaml")
    (line,) = [p for p in err.value.problems if p.startswith("coefficients")]
    assert line.startswith(f"coefficients: {len(given)} missing that the "
                           f"vbg_tanker model cannot estimate")
    assert "docs/ship-file.md" in line
    # a few missing are still named one by one, each with what it is
    d["coefficients"] = {k: v for k, v in _ship_dict("esso_190k.yaml")["coefficients"].items()
                         if k not in ("Xuu", "Yvv")}
    with pytest.raises(InputError) as err:
        ship_from_dict(d, source="bare.yaml")
    assert sorted(p.split(":")[0] for p in err.value.problems) == \
        ["coefficients.Xuu", "coefficients.Yvv"]
