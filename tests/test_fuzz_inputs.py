"""Bad input, systematically: thousands of malformed ship files and trial logs at the readers
(every one ends in InputError or loads), a few dozen through the CLI (exit 2, one line, no
traceback), and absurd but well-formed inputs (a clear refusal or a correct answer)."""

import copy
import io
import math
import tempfile
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from shipman.errors import InputError
from shipman.io.ship import Ship, load_ship, ship_from_dict
from shipman.io.trial import Trial, read_trial, validate_column_map

ROOT = Path(__file__).resolve().parents[1]
TANKER = ROOT / "ships" / "esso_190k.yaml"
MODEL = ROOT / "ships" / "esso_osaka_model.yaml"
SHIP_DICTS = [yaml.safe_load(p.read_text()) for p in (TANKER, MODEL, ROOT / "ships" / "kvlcc2.yaml")]
GOOD_CSV = "time_s,x_m,y_m,heading_deg,rudder_deg,rpm,u_mps,r_degps\n" + "".join(
    f"{i:g},{8.0 * i:.3f},{0.01 * i * i:.4f},{(0.5 * i) % 360:.2f},{10 if i > 5 else 0},80,8.0,"
    f"{0.5 if i > 5 else 0}\n" for i in range(40))

FAST = settings(deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                       HealthCheck.filter_too_much])

# --- strategies ------------------------------------------------------------------------

scalars = (st.none() | st.booleans() | st.integers(-10**6, 10**6)
           | st.floats(allow_nan=True, allow_infinity=True)
           | st.sampled_from(["", "nan", "inf", "-1", "0", "1e309", "vbg_tanker", "mmg",
                              "Lpp_m", "max_deg", "🚢", "\x00", "[", "{"])
           | st.text(max_size=12))
values = st.recursive(scalars, lambda c: st.lists(c, max_size=4)
                      | st.dictionaries(st.text(max_size=8) | st.integers(), c, max_size=4),
                      max_leaves=12)


def _paths(d, prefix=()):
    if isinstance(d, dict):
        for k, v in d.items():
            yield prefix + (k,)
            yield from _paths(v, prefix + (k,))


@st.composite
def mutated_ships(draw):
    """A real ship file with a few keys deleted, replaced by junk, or added."""
    d = copy.deepcopy(draw(st.sampled_from(SHIP_DICTS)))
    for _ in range(draw(st.integers(1, 4))):
        paths = list(_paths(d))
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent = d
        for k in path[:-1]:
            parent = parent[k]
        op = draw(st.sampled_from(["delete", "replace", "add", "number"]))
        if op == "delete":
            parent.pop(path[-1], None)
        elif op == "replace":
            parent[path[-1]] = draw(values)
        elif op == "number":
            parent[path[-1]] = draw(st.sampled_from([0, -1, 1e308, -1e308, 1e-300, 400, 90.5,
                                                     float("nan"), float("inf"), True, "12"]))
        else:
            parent[draw(st.text(max_size=6))] = draw(values)
    return d


def _cells(line):
    return line.split(",")


@st.composite
def mutated_csv(draw):
    """The good log with rows, cells, characters or the header damaged."""
    lines = GOOD_CSV.splitlines()
    for _ in range(draw(st.integers(1, 5))):
        op = draw(st.sampled_from(["cell", "cell", "char", "delrow", "duprow", "swaprows",
                                   "header", "truncate", "delim", "extra", "blank", "crlf"]))
        i = draw(st.integers(0, len(lines) - 1)) if lines else 0
        if not lines:
            break
        if op == "cell":
            c = _cells(lines[i])
            j = draw(st.integers(0, len(c) - 1))
            c[j] = draw(st.sampled_from(["", "nan", "NaN", "inf", "-inf", "1e309", "x", "1,5",
                                         "-", "0x10", "1e-320", "99999999999", "🚢", '"',
                                         "400", "-400", "1.0.0", " ", "\t"])
                        | st.text(max_size=5))
            lines[i] = ",".join(c)
        elif op == "char":
            s = lines[i]
            k = draw(st.integers(0, len(s)))
            lines[i] = s[:k] + draw(st.text(min_size=0, max_size=3)) + s[k + 1:]
        elif op == "delrow":
            lines.pop(i)
        elif op == "duprow":
            lines.insert(i, lines[i])
        elif op == "swaprows":
            j = draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
        elif op == "header":
            c = _cells(lines[0])
            j = draw(st.integers(0, len(c) - 1))
            c[j] = draw(st.sampled_from(["", "time_s", "lat_deg", "lon_deg", "rps", "depth_m",
                                         "wind_from_deg", "x_m", "unknown"]) | st.text(max_size=6))
            lines[0] = ",".join(c)
        elif op == "truncate":
            lines = lines[:i]
        elif op == "delim":
            lines = [ln.replace(",", draw(st.sampled_from([";", "\t", " ", "|"]))) for ln in lines]
        elif op == "extra":
            lines[i] = lines[i] + "," + draw(st.text(max_size=4))
        elif op == "blank":
            lines.insert(i, draw(st.sampled_from(["", ",,,,,,,", " ", "#comment"])))
        elif op == "crlf":
            lines = [ln + "\r" for ln in lines]
    return "\n".join(lines) + draw(st.sampled_from(["\n", "", "\n\n"]))


# --- the readers ---------------------------------------------------------------------------

@settings(FAST, max_examples=1500)
@given(mutated_ships())
def test_mutated_ship_dicts_load_or_raise_input_error(data):
    try:
        ship = ship_from_dict(data, source="fuzz.yaml")
    except InputError as err:
        assert str(err).startswith("fuzz.yaml: ") and "\n" not in str(err)
        return
    assert isinstance(ship, Ship)
    assert ship.L > 0 and math.isfinite(ship.mass_kg) and ship.mass_kg > 0
    assert 0 < float(ship.rudder["max_deg"]) <= 90
    assert all(math.isfinite(float(v)) for v in ship.coefficients.values())
    ship_from_dict(yaml.safe_load(ship.to_yaml()))          # what it writes reads back


@settings(FAST, max_examples=500)
@given(values)
def test_arbitrary_structures_as_ship_files_raise_input_error(data):
    with pytest.raises(InputError):
        ship_from_dict(data)


@pytest.fixture(scope="module")
def scratch():
    with tempfile.TemporaryDirectory() as d:
        yield Path(d)


_TEXT = (st.text(max_size=300)
         | st.sampled_from(["name: [", "a: b: c", "- - -", "!!python/object:os.system ls",
                            "{", "\t\tname: x", "name: &a [*a]", "%YAML 9.9\n---\n", "---\n...\n",
                            "name: x\nname: y\n", "? a\n: b\n"])
         | mutated_ships().map(lambda d: yaml.safe_dump(d, allow_unicode=True))
         .flatmap(lambda t: st.integers(0, len(t)).map(lambda k: t[:k])))


@settings(FAST, max_examples=600)
@given(text=_TEXT, raw=st.binary(max_size=64), as_bytes=st.booleans())
def test_load_ship_on_any_file_content(scratch, text, raw, as_bytes):
    f = scratch / "ship.yaml"
    if as_bytes:
        f.write_bytes(raw)
    else:
        f.write_text(text, encoding="utf-8", errors="surrogatepass")
    try:
        ship = load_ship(f)
    except InputError as err:
        assert "\n" not in str(err)
        return
    assert isinstance(ship, Ship)


@settings(FAST, max_examples=1500)
@given(mutated_csv())
def test_mutated_trial_logs_read_or_raise_input_error(scratch, text):
    f = scratch / "log.csv"
    f.write_text(text, encoding="utf-8", errors="surrogatepass")
    try:
        tr = read_trial(f)
    except InputError as err:
        msg = str(err)
        assert "\n" not in msg and str(f) in msg
        return
    assert isinstance(tr, Trial) and len(tr) >= 2
    assert np.all(np.diff(tr.time) > 0)
    for a in (tr.x, tr.y, tr.psi, tr.delta, tr.n):
        assert np.all(np.isfinite(a))
    assert np.all(np.abs(np.degrees(tr.delta)) <= 90)


@settings(FAST, max_examples=400)
@given(raw=st.binary(max_size=400) | st.text(max_size=400).map(lambda t: t.encode("utf-8", "surrogatepass")))
def test_any_bytes_as_trial_log(scratch, raw):
    f = scratch / "raw.csv"
    f.write_bytes(raw)
    try:
        tr = read_trial(f)
    except InputError:
        return
    assert len(tr) >= 2 and np.all(np.diff(tr.time) > 0)


@settings(FAST, max_examples=600)
@given(st.dictionaries(st.sampled_from(["time_s", "x_m", "heading_deg", "rudder_deg", "rpm",
                                        "columns", "trial", "delimiter", "decimal", "encoding",
                                        "skip_rows", "comment", "skip_empty_rows", "bogus"]),
                       values, max_size=5))
def test_column_maps_validate_or_raise_input_error(scratch, cmap):
    try:
        validate_column_map(cmap)
    except InputError:
        return
    f = scratch / "map.csv"
    f.write_text(GOOD_CSV)
    try:
        read_trial(f, columns=cmap)
    except InputError:
        pass


# --- through the CLI ------------------------------------------------------------------------

def _cli(*args):
    """The command line in this process (:func:`shipman.cli.main`, what ``python -m
    shipman`` runs once it is imported; tests/cli run it as a process): the exit code and
    what it wrote.  An exception it lets out fails the test as a traceback would."""
    from shipman.cli import main
    out, err = io.StringIO(), io.StringIO()
    code = 0
    with redirect_stdout(out), redirect_stderr(err):
        try:
            main([str(a) for a in args])
        except SystemExit as exc:       # as the interpreter ends a process on it
            code = exc.code if isinstance(exc.code, int) else int(exc.code is not None)
            if isinstance(exc.code, str):
                err.write(exc.code + "\n")
    return SimpleNamespace(returncode=code, stdout=out.getvalue(), stderr=err.getvalue())


def _assert_clean_exit(p, allow_ok=False):
    assert "Traceback" not in p.stderr, p.stderr
    if p.returncode == 2:
        lines = p.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("shipman: error: "), p.stderr
    else:
        assert allow_ok and p.returncode in (0, 1), (p.returncode, p.stderr)


CLI = settings(deadline=None, derandomize=True, database=None, max_examples=20,
               suppress_health_check=list(HealthCheck))


@pytest.mark.slow
@CLI
@given(data=mutated_ships())
def test_cli_malformed_ship_files_exit_2(scratch, data):
    try:
        ship_from_dict(data)
        assume(False)                     # only the ones the reader refuses
    except InputError:
        pass
    f = scratch / "cli_ship.yaml"
    f.write_text(yaml.safe_dump(data, allow_unicode=True))
    p = _cli("simulate", f, "--duration", "30", "--out", scratch / "never")
    assert p.returncode == 2
    _assert_clean_exit(p)
    assert not (scratch / "never").exists()


@pytest.mark.slow
@CLI
@given(text=mutated_csv())
def test_cli_malformed_trial_logs_exit_2_or_run(scratch, text):
    f = scratch / "cli_log.csv"
    f.write_text(text, encoding="utf-8", errors="surrogatepass")
    out = scratch / "cli_run"
    import shutil
    shutil.rmtree(out, ignore_errors=True)
    p = _cli("simulate", TANKER, "--trial", f, "--out", out)
    _assert_clean_exit(p, allow_ok=True)
    if p.returncode == 2:
        assert not out.exists()


# --- absurd but well-formed -----------------------------------------------------------------

def _log(tmp_path, name="log.csv", rows=200, **cols):
    t = np.arange(rows, dtype=float)
    data = {"time_s": t, "x_m": 8.0 * t, "y_m": np.zeros(rows), "heading_deg": np.zeros(rows),
            "rudder_deg": np.zeros(rows), "rpm": np.full(rows, 80.0)}
    data.update({k: (v(t) if callable(v) else v) for k, v in cols.items()})
    import pandas as pd
    f = tmp_path / name
    pd.DataFrame(data).to_csv(f, index=False)
    return f


def test_rudder_400_deg_is_refused_everywhere(tmp_path):
    d = yaml.safe_load(TANKER.read_text())
    d["rudder"]["max_deg"] = 400
    with pytest.raises(InputError, match="rudder.max_deg: 400 deg is beyond 90 deg"):
        ship_from_dict(d)
    p = _cli("simulate", TANKER, "--rudder", "400", "--out", tmp_path / "a")
    assert p.returncode == 2 and "exceeds the ship's rudder limit" in p.stderr
    f = _log(tmp_path, rudder_deg=lambda t: np.where(t > 50, 400.0, 0.0))
    with pytest.raises(InputError, match=r"rudder angle 400 deg .* beyond ±90 deg"):
        read_trial(f)
    p = _cli("simulate", TANKER, "--trial", f, "--out", tmp_path / "b")
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1
    assert "rows 53" in p.stderr and not (tmp_path / "b").exists()


def test_depth_below_draught_is_refused(tmp_path):
    p = _cli("simulate", TANKER, "--depth", "10", "--out", tmp_path / "a")
    assert p.returncode == 2 and "must exceed the draught" in p.stderr
    p = _cli("simulate", TANKER, "--depth", "-5", "--out", tmp_path / "a")
    assert p.returncode == 2 and "--depth" in p.stderr
    f = _log(tmp_path)
    (tmp_path / "log.yaml").write_text("trial:\n  depth_m: -3\n")
    with pytest.raises(InputError, match=r"trial.depth_m: must be > 0"):
        read_trial(f)


def test_replay_refuses_depth_below_draught(tmp_path):
    f = _log(tmp_path)
    p = _cli("simulate", TANKER, "--trial", f, "--depth", "10", "--out", tmp_path / "a")
    assert p.returncode == 2 and "draught" in p.stderr


def test_absurd_but_valid_values_give_correct_answers(tmp_path):
    # heading beyond 360 deg and negative: unwrapped the same as in [0, 360)
    f = _log(tmp_path, heading_deg=lambda t: 720.0 + 0.5 * t)
    g = _log(tmp_path, name="g.csv", heading_deg=lambda t: (0.5 * t) % 360 - 360.0)
    a, b = read_trial(f), read_trial(g)
    assert np.allclose(np.diff(a.psi), np.diff(b.psi)) and np.allclose(np.diff(a.psi), math.radians(0.5))
    # time in the far future (large offsets) keeps the differences exact enough
    h = _log(tmp_path, name="h.csv", time_s=lambda t: 1.7e9 + t)
    assert np.allclose(np.diff(read_trial(h).time), 1.0)
    # the model scaled to a ship of 1 km and to one of 1 cm loads (size is never refused,
    # only proportions no ship has), a zero-length one not
    d = yaml.safe_load(MODEL.read_text())
    for L in (1000.0, 0.01):
        d2 = copy.deepcopy(d)
        f = L / d["particulars"]["Lpp_m"]
        for k, v in d["particulars"].items():
            if k.endswith("_m"):
                d2["particulars"][k] = v * f
            elif k.endswith("_m2"):
                d2["particulars"][k] = v * f ** 2
            elif k == "mass_kg":
                d2["particulars"][k] = v * f ** 3
        assert ship_from_dict(d2).L == pytest.approx(L)
    d2 = copy.deepcopy(d)
    d2["particulars"]["Lpp_m"] = 0
    with pytest.raises(InputError, match="particulars.Lpp_m: must be > 0"):
        ship_from_dict(d2)


@pytest.mark.slow
def test_a_million_row_log_reads_correctly(tmp_path):
    import time
    n = 10**6
    f = tmp_path / "big.csv"
    t = np.arange(n, dtype=float) * 0.1
    with open(f, "w") as out:
        out.write("time_s,x_m,y_m,heading_deg,rudder_deg,rpm\n")
        for k in range(0, n, 100_000):
            tt = t[k:k + 100_000]
            block = np.column_stack([tt, 0.8 * tt, np.zeros_like(tt), np.zeros_like(tt),
                                     np.zeros_like(tt), np.full_like(tt, 80.0)])
            np.savetxt(out, block, fmt="%.10g", delimiter=",")
    t0 = time.perf_counter()
    tr = read_trial(f)
    wall = time.perf_counter() - t0
    assert len(tr) == n and tr.meta["n_samples"] == n
    assert tr.meta["dt_median_s"] == pytest.approx(0.1) and tr.meta["duration_s"] == pytest.approx(99999.9)
    assert tr.meta["warnings"] == []
    assert wall < 120
