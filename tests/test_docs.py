"""The user documentation in docs/ against the code.

Conventions of docs/*.md that these tests rely on:

- A fenced ``bash`` block whose nearest non-blank line above is ``<!-- test -->`` (or
  ``<!-- test slow -->``, run under ``pytest.mark.slow``) is a runnable example: every
  command line in it starts with ``shipman `` (a trailing ``\\`` continues a line), runs
  from the repository root and must exit 0.  Each ``--out X`` is redirected into the
  test's ``tmp_path``, and later mentions of ``X`` in the same block (e.g. ``shipman
  report X``) follow it, so nothing is written into the repository.
- A fenced ``yaml`` block under ``<!-- ship -->`` is a ship file: it must load, and it
  must be a trimmed copy of the ``ships/*.yaml`` file with the same ``name``.
- A fenced ``yaml`` block under ``<!-- columns -->`` is a column map (or sidecar): it
  must validate, and it must be a trimmed copy of a YAML file under ``trials/``.

Besides: every key the ship loader (and the wind and wave effects that read the
``windage:`` and ``waves:`` blocks) accepts is named in docs/ship-file.md, and every
column and column-map key of the trial contract in docs/trial-logs.md.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
DOC_FILES = sorted(DOCS.glob("*.md"))

_FENCE = re.compile(r"^(`{3,})\s*([\w+-]*)\s*$")
_MARKER = re.compile(r"^<!--\s*([\w ]+?)\s*-->$")
#: commands that write a run directory (or a file) and so must be given --out
_WRITERS = ("simulate", "sensitivity", "identify", "diagnose", "scale")


# ---------------------------------------------------------------------------
# parsing the Markdown
# ---------------------------------------------------------------------------

def fenced_blocks(path: Path) -> list[dict]:
    """Every fenced code block of a Markdown file: ``lang``, ``text``, ``line`` (1-based
    line of the opening fence) and ``marker`` (the HTML comment on the nearest non-blank
    line above the fence, or None)."""
    lines = path.read_text(encoding="utf-8").splitlines()
    out, i = [], 0
    while i < len(lines):
        m = _FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        fence, lang, start = m.group(1), m.group(2).lower(), i
        j = i + 1
        while j < len(lines) and lines[j].strip() != fence:
            j += 1
        k = start - 1
        while k >= 0 and not lines[k].strip():
            k -= 1
        mk = _MARKER.match(lines[k].strip()) if k >= 0 else None
        out.append({"lang": lang, "text": "\n".join(lines[start + 1:j]), "line": start + 1,
                    "marker": mk.group(1) if mk else None, "file": path.name})
        i = j + 1
    return out


def command_lines(text: str) -> list[str]:
    """The commands of a bash block: continuation lines joined, blanks and comments dropped."""
    cmds, cur = [], ""
    for raw in text.splitlines():
        line = raw.rstrip()
        if line.endswith("\\"):
            cur += line[:-1] + " "
            continue
        cur += line
        if cur.strip() and not cur.strip().startswith("#"):
            cmds.append(cur.strip())
        cur = ""
    if cur.strip():
        cmds.append(cur.strip())
    return cmds


def all_blocks() -> list[dict]:
    return [b for f in DOC_FILES for b in fenced_blocks(f)]


def runnable_blocks() -> list[dict]:
    return [b for b in all_blocks() if b["marker"] in ("test", "test slow") and b["lang"] == "bash"
            and b["text"].lstrip().startswith("shipman ")]


def _params():
    out = []
    for b in runnable_blocks():
        marks = [pytest.mark.slow] if b["marker"] == "test slow" else []
        out.append(pytest.param(b, marks=marks, id=f"{b['file']}:{b['line']}"))
    return out


def code_tokens(path: Path) -> tuple[set[str], set[str]]:
    """The inline code spans of a Markdown file (outside fenced blocks): the spans as
    written, and the identifier-like tokens inside them (``rudder.max_deg`` gives
    ``rudder`` and ``max_deg``; ``Xvv Xvr`` gives both)."""
    text = path.read_text(encoding="utf-8")
    prose = []
    inside = None
    for line in text.splitlines():
        m = _FENCE.match(line)
        if m and inside is None:
            inside = m.group(1)
            continue
        if inside is not None:
            if line.strip() == inside:
                inside = None
            continue
        prose.append(line)
    spans = set(re.findall(r"`([^`\n]+)`", "\n".join(prose)))
    tokens = {t for s in spans for t in re.findall(r"[A-Za-z_][A-Za-z0-9_]*", s)}
    return spans, tokens


# ---------------------------------------------------------------------------
# the runnable examples
# ---------------------------------------------------------------------------

def test_docs_exist_and_have_runnable_examples():
    names = {p.name for p in DOC_FILES}
    for want in ("index.md", "ship-file.md", "trial-logs.md", "outputs.md", "diagnosis.md",
                 "speed.md"):
        assert want in names, f"docs/{want} is missing"
    assert len(runnable_blocks()) >= 5


def test_markers_sit_on_runnable_blocks():
    """A test marker on a block the runner would skip is a mistake in the docs."""
    for b in all_blocks():
        where = f"docs/{b['file']}:{b['line']}"
        if b["marker"] in ("test", "test slow"):
            assert b["lang"] == "bash", f"{where}: a runnable example must be a bash block"
            cmds = command_lines(b["text"])
            assert cmds and all(c.startswith("shipman ") for c in cmds), \
                f"{where}: every line of a runnable example must start with 'shipman '"
        elif b["marker"] in ("ship", "columns"):
            assert b["lang"] == "yaml", f"{where}: a {b['marker']} example must be a yaml block"


def rewrite(cmd: str, outs: dict, tmp: Path) -> list[str]:
    """``cmd`` as arguments, each ``--out X`` moved into ``tmp`` (recorded in ``outs``) and
    earlier outputs of the block followed."""
    args = shlex.split(cmd)
    assert args[0] == "shipman"
    sub = next((a for a in args[1:] if not a.startswith("-")), "")
    res = ["shipman"]
    i = 1
    while i < len(args):
        a = args[i]
        if a == "--out" and i + 1 < len(args):
            dest = tmp / f"out{len(outs)}" / Path(args[i + 1]).name
            dest.parent.mkdir(parents=True, exist_ok=True)
            outs[args[i + 1].rstrip("/")] = str(dest)
            res += ["--out", str(dest)]
            i += 2
            continue
        if a.startswith("--out="):
            raise AssertionError(f"write '--out X', not {a!r}, in the docs")
        for old, new in outs.items():
            if a == old or a.startswith(old + "/"):
                a = new + a[len(old):]
                break
        res.append(a)
        i += 1
    if sub in _WRITERS:
        assert "--out" in res, f"{cmd!r}: a runnable example must give --out"
    if sub == "report" and "--out" not in res:
        dirs = [a for a in res[2:] if not a.startswith("-")]
        assert dirs and all(d.startswith(str(tmp)) for d in dirs), \
            f"{cmd!r}: report a run directory made earlier in the same block, or give --out"
    return res


@pytest.mark.parametrize("block", _params())
def test_runnable_example(block, tmp_path):
    outs: dict = {}
    for cmd in command_lines(block["text"]):
        args = rewrite(cmd, outs, tmp_path)
        proc = subprocess.run([sys.executable, "-m", "shipman", *args[1:]], cwd=ROOT,
                              capture_output=True, text=True, timeout=900,
                              env={**os.environ, "MPLBACKEND": "Agg"})
        assert proc.returncode == 0, (
            f"docs/{block['file']}:{block['line']}: {cmd!r} exited {proc.returncode}\n"
            f"stdout:\n{proc.stdout[-2000:]}\nstderr:\n{proc.stderr[-2000:]}")


# ---------------------------------------------------------------------------
# the YAML examples
# ---------------------------------------------------------------------------

def _is_subset(small, big) -> bool:
    if isinstance(small, dict):
        return isinstance(big, dict) and all(k in big and _is_subset(v, big[k])
                                             for k, v in small.items())
    if isinstance(small, list):
        return isinstance(big, list) and len(small) == len(big) and all(
            _is_subset(a, b) for a, b in zip(small, big))
    if isinstance(small, float) or isinstance(big, float):
        return isinstance(small, (int, float)) and isinstance(big, (int, float)) \
            and float(small) == float(big)
    return small == big


def _examples(marker):
    return [b for b in all_blocks() if b["marker"] == marker]


def test_ship_examples_load_and_come_from_ships():
    from shipman.io.ship import ship_from_dict

    blocks = _examples("ship")
    assert blocks, "docs/ship-file.md has no <!-- ship --> example"
    sources = {yaml.safe_load(p.read_text(encoding="utf-8"))["name"]: p
               for p in sorted((ROOT / "ships").glob("*.yaml"))}
    for b in blocks:
        where = f"docs/{b['file']}:{b['line']}"
        data = yaml.safe_load(b["text"])
        ship_from_dict(data, source=where)          # raises with every problem
        src = sources.get(data.get("name"))
        assert src is not None, f"{where}: no ships/*.yaml is named {data.get('name')!r}"
        full = yaml.safe_load(src.read_text(encoding="utf-8"))
        assert _is_subset(data, full), f"{where}: not a trimmed copy of {src.relative_to(ROOT)}"


def test_column_map_examples_validate_and_come_from_trials():
    from shipman.io.trial import validate_column_map

    blocks = _examples("columns")
    assert blocks, "docs/trial-logs.md has no <!-- columns --> example"
    files = [yaml.safe_load(p.read_text(encoding="utf-8"))
             for p in sorted((ROOT / "trials").rglob("*.yaml"))]
    for b in blocks:
        where = f"docs/{b['file']}:{b['line']}"
        data = yaml.safe_load(b["text"])
        validate_column_map(data, source=where)
        assert any(_is_subset(data, f) for f in files), \
            f"{where}: not a trimmed copy of any YAML file under trials/"


# ---------------------------------------------------------------------------
# every key and column is documented
# ---------------------------------------------------------------------------

def ship_file_keys() -> set[str]:
    """Every key a ship file may hold, from the loader's and the effects' own tables."""
    from shipman.environment import waves, wind
    from shipman.io import ship as S
    from shipman.models import get_model, model_names

    keys = set(S.TOP_KEYS) | set(S.GENERIC_PARTICULARS) | set(S.RUDDER_KEYS) \
        | set(S.PROPULSION_KEYS) | {"default"}           # coefficient_uncertainty.default
    for name in model_names():
        m = get_model(name)
        keys |= {name}
        for table in (m.spec.particulars_required, m.spec.particulars_optional,
                      m.spec.coefficients_required, m.spec.coefficients_optional):
            keys |= set(table)
        for topic, variants in (m.forms or {}).items():
            keys |= {topic} | set(variants)
    keys |= set(wind.WINDAGE_KEYS) | set(waves.WAVES_KEYS) | set(waves.TABLE_KEYS)
    return keys


def test_every_ship_file_key_is_documented():
    spans, tokens = code_tokens(DOCS / "ship-file.md")
    missing = sorted(k for k in ship_file_keys() if k not in tokens)
    assert not missing, f"docs/ship-file.md does not name: {', '.join(missing)}"


def trial_contract_names() -> tuple[set[str], set[str]]:
    """The contract's columns and units, and the column map's keys (from the reader)."""
    from shipman.io.trial import columns as C
    from shipman.io.trial.contract import CANONICAL, UNITS

    keys = set()
    for attr in ("OPTION_DEFAULTS", "_TOP_KEYS", "_ENTRY_KEYS", "_TRIAL_KEYS"):
        keys |= set(getattr(C, attr, ()))
    for env, sub in getattr(C, "_ENV_KEYS", {}).items():
        keys |= {env} | set(sub)
    units = {u for table in UNITS.values() for u in table}
    return set(CANONICAL) | keys, units


def test_every_trial_column_and_map_key_is_documented():
    spans, tokens = code_tokens(DOCS / "trial-logs.md")
    names, units = trial_contract_names()
    missing = sorted(n for n in names if n not in tokens)
    assert not missing, f"docs/trial-logs.md does not name: {', '.join(missing)}"
    missing_units = sorted(u for u in units if u not in spans)
    assert not missing_units, f"docs/trial-logs.md does not list the units: {', '.join(missing_units)}"


def test_required_contract_columns_are_marked_required():
    from shipman.io.trial.contract import REQUIRED

    text = (DOCS / "trial-logs.md").read_text(encoding="utf-8")
    for col in REQUIRED:
        assert re.search(rf"^\| `{col}` \|[^|]*\| yes \|", text, re.M), \
            f"docs/trial-logs.md: {col} is required by the reader but not marked 'yes'"
