"""Loading run directories for a report: their kind, summary, manifest and tables.

Kinds of run (from ``summary.json['command']`` / ``['mode']``, else
``manifest.json['command']``) and the tables each needs:

``simulate``     standard manoeuvre: ``timeseries.csv``
``replay``       simulate ``--trial``: ``fit.csv``
``sensitivity``  ``sensitivity.csv``
``identify``     (also ``diagnose``) ``fit.csv``; optional ``sensitivity.csv``,
                 ``coefficients.csv``
``study``        ``summary.json`` with ``command: study`` and one complete run
                 directory per finished job in ``jobs/<id>/`` (see
                 :mod:`shipman.study.runner`), each loaded as a run of its own

Every problem raises :class:`~shipman.errors.InputError` naming the path.

What the report reads, and what older runs fall back to
------------------------------------------------------
Jobs record what their report needs (:mod:`shipman.analysis.report_data`).
Run directories written before that are still reported:

- ship length and beam (``summary.ship.Lpp_m``, ``B_m``): else the ship file
  named in ``summary.ship.file``, read at exactly the path the run's manifest
  lists among its inputs and only while its sha256 is the one recorded there;
  else the beam is taken as L/6.5 and the report says why (:func:`ship_dimensions`);
- simulate marks (``summary.marks``): else computed from ``timeseries.csv`` by
  the same :func:`~shipman.analysis.report_data.simulate_marks` the job runs;
- turn centres of a current verdict (``trials[i].turn``): else computed from
  ``fit.csv`` by :func:`~shipman.analysis.report_data.turn_record`; the
  figure's caption says so;
- a replay's noise level, an identify trial's execute and the logs' GNSS and
  heading glitches: not drawn, and the section lists what the run did not record.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import InputError
from ..io.rundir import sha256_file

KINDS = ("study", "simulate", "replay", "sensitivity", "identify")
#: data file each kind needs (besides summary.json)
REQUIRED = {"simulate": ("timeseries.csv",), "replay": ("fit.csv",),
            "sensitivity": ("sensitivity.csv",), "identify": ("fit.csv",), "study": ()}
OPTIONAL = {"identify": ("sensitivity.csv", "coefficients.csv")}
NEEDED_COLUMNS = {
    "timeseries": ("time_s", "x_m", "y_m", "heading_deg"),
    "fit": ("time_s", "x_m", "y_m", "heading_deg"),
    "sensitivity": ("coefficient",),
}
#: text columns: read verbatim (a trial named "null" or "NA" stays a name, not NaN)
TEXT_COLUMNS = ("trial", "coefficient", "name")
NA_VALUES = ["", "nan", "NaN", "NA", "N/A", "null", "None", "-nan"]
#: beam assumed when neither the summary nor the ship file gives it (L / 6.5, a
#: typical L/B of merchant ships)
L_OVER_B = 6.5


@dataclass
class Run:
    """One run directory, loaded and validated.

    ``jobs``: a study's job runs (in the study's order); ``job``: a study job's
    ``job.json`` (its specification and options), ``study``: the name of the
    study it belongs to.
    """

    path: Path
    kind: str
    summary: dict
    manifest: dict
    tables: dict = field(default_factory=dict)     # "timeseries", "fit", "sensitivity", ...
    files: list = field(default_factory=list)       # every file read (manifest inputs)
    jobs: list = field(default_factory=list)
    job: dict = field(default_factory=dict)
    study: str = ""

    @property
    def name(self) -> str:
        return self.path.name

    @property
    def ship(self) -> str:
        if self.kind == "study":
            return ", ".join(dict.fromkeys(j.ship for j in self.jobs)) or "no finished job"
        return (self.summary.get("ship") or {}).get("name") or "unnamed ship"

    @property
    def started(self) -> str:
        return self.manifest.get("started_utc") or ""


def read_json(path: Path, what: str) -> dict:
    """A JSON object from ``path`` (InputError naming the file otherwise)."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise InputError(f"{path}: cannot read {what}: {err.strerror}")
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as err:
        raise InputError(f"{path}: corrupt {what} (line {err.lineno}: {err.msg})")
    if not isinstance(obj, dict):
        raise InputError(f"{path}: {what} is not a JSON object")
    return obj


def read_csv(path: Path) -> pd.DataFrame:
    """A run's table (text columns verbatim, the usual missing-value tokens as NaN)."""
    try:
        cols = pd.read_csv(path, nrows=0).columns
        df = pd.read_csv(path, keep_default_na=False,
                         dtype={c: str for c in TEXT_COLUMNS if c in cols},
                         na_values={c: NA_VALUES for c in cols if c not in TEXT_COLUMNS})
    except (OSError, ValueError, pd.errors.ParserError) as err:
        raise InputError(f"{path}: unreadable table: {str(err).splitlines()[0]}")
    if df.empty:
        raise InputError(f"{path}: the table is empty")
    return df


def detect_kind(summary: dict, manifest: dict) -> str | None:
    """One of :data:`KINDS`, or None if unknown."""
    cmd = summary.get("command") or manifest.get("command")
    if cmd == "simulate":
        return "replay" if summary.get("mode") == "replay" else "simulate"
    if cmd in ("identify", "diagnose"):
        return "identify"
    if cmd in ("sensitivity", "study"):
        return cmd
    return None


def load_run(path) -> Run:
    """Read and validate one run directory (raises InputError naming the path)."""
    path = Path(path)
    if not path.exists():
        raise InputError(f"{path}: no such run directory")
    if not path.is_dir():
        raise InputError(f"{path}: not a run directory (it is a file)")
    sp = path / "summary.json"
    if not sp.is_file():
        raise InputError(f"{path}: not a run directory: no summary.json")
    summary = read_json(sp, "summary.json")
    mp = path / "manifest.json"
    manifest = read_json(mp, "manifest.json") if mp.is_file() else {}
    if summary.get("command") == "report" or manifest.get("command") == "report":
        raise InputError(f"{path}: is a report, not a run; give the run directories it was made from")
    kind = detect_kind(summary, manifest)
    if kind is None:
        raise InputError(f"{path}: unknown kind of run (summary.json command "
                         f"{summary.get('command')!r}); expected one of simulate, sensitivity, "
                         f"identify, study")
    run = Run(path=path, kind=kind, summary=summary, manifest=manifest, files=[sp])
    if mp.is_file():
        run.files.append(mp)
    for fname in REQUIRED[kind] + OPTIONAL.get(kind, ()):
        fp = path / fname
        if not fp.is_file():
            if fname in REQUIRED[kind]:
                raise InputError(f"{path}: {kind} run without {fname} (incomplete run directory?)")
            continue
        key = fname.rsplit(".", 1)[0]
        df = read_csv(fp)
        missing = [c for c in NEEDED_COLUMNS.get(key, ()) if c not in df.columns]
        if missing:
            raise InputError(f"{fp}: missing column(s) {', '.join(missing)}")
        run.tables[key] = df
        run.files.append(fp)
    if kind == "study":
        run.jobs = load_study_jobs(run)
    return run


def load_study_jobs(study: Run) -> list[Run]:
    """The finished jobs of a study, in the study's order (``summary.json['jobs']``)."""
    rows = study.summary.get("jobs")
    if not isinstance(rows, list):
        raise InputError(f"{study.path}: study summary.json without a list of jobs")
    jobs = []
    for row in rows:
        result = (row or {}).get("result")
        if not result:
            continue                     # a failed job: in the study's table only
        job = load_run(study.path / result)
        jp = job.path / "job.json"
        if jp.is_file():
            job.job = read_json(jp, "job.json")
            job.files.append(jp)
        job.study = (study.summary.get("study") or {}).get("name") or study.name
        jobs.append(job)
    return jobs


# ----------------------------------------------------------------------------- what a run records

def ship_dimensions(run: Run) -> tuple[float | None, float | None, str]:
    """``(L, B, note)``: length and beam [m] and, when the beam is not the ship's,
    why (see the module docstring for the order of the sources)."""
    ship = run.summary.get("ship") or {}
    L = _positive(ship.get("Lpp_m"))
    B = _positive(ship.get("B_m"))
    if B is not None:
        return L, B, ""
    particulars, why = _ship_file_particulars(run)
    L = L or _positive(particulars.get("Lpp_m"))
    B = _positive(particulars.get("B_m"))
    if B is not None:
        return L, B, ""
    return L, (L / L_OVER_B if L else None), f"beam assumed L/{L_OVER_B:g}: {why}"


def _positive(v) -> float | None:
    try:
        v = float(v)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) and v > 0 else None


def _ship_file_particulars(run: Run) -> tuple[dict, str]:
    """The ship file's particulars, read at the path the manifest recorded (only while
    its sha256 is unchanged), and why not otherwise."""
    from ..io.ship import load_ship

    f = (run.summary.get("ship") or {}).get("file")
    recorded = (run.manifest.get("inputs") or {}).get(f) if f else None
    if not f or not recorded:
        return {}, "the run recorded no ship file"
    p = Path(f)
    if not p.is_file():
        return {}, f"ship file {f} not found from here"
    try:
        same = sha256_file(p) == recorded
    except OSError as err:
        return {}, f"ship file {f} unreadable ({err.strerror})"
    if not same:
        return {}, f"ship file {f} changed since the run"
    try:
        return dict(load_ship(p).particulars), ""
    except InputError as err:
        return {}, f"ship file {f} no longer loads ({err})"


def window_logs(run: Run) -> dict:
    """``{window name: its log's name}`` of a segmented identification (empty otherwise)."""
    return dict(((run.summary.get("segments") or {}).get("window_of")) or {})


def fit_frames(run: Run) -> dict:
    """``{trial name: its rows of fit.csv}``, in the table's order.  The windows of a
    segmented log are one trial: their rows come as one frame under the log's name,
    a row of NaN between windows (each window is replayed from its own start)."""
    fit = run.tables["fit"]
    if "trial" not in fit.columns:
        name = (run.summary.get("trial") or {}).get("name") or "trial"
        return {name: fit}
    frames = {str(k): g.reset_index(drop=True) for k, g in fit.groupby("trial", sort=False)}
    of = window_logs(run)
    if not of:
        return frames
    merged: dict = {}
    for name, fr in frames.items():
        merged.setdefault(of.get(name, name), []).append(fr)
    out = {}
    for log, parts in merged.items():
        gap = pd.DataFrame({c: [np.nan] for c in parts[0].columns})
        rows = [p for fr in parts for p in (fr, gap)][:-1]
        frame = pd.concat(rows, ignore_index=True)
        frame["trial"] = log
        out[log] = frame
    return out


#: the order model variants are drawn in
VARIANT_ORDER = ("initial", "coefficients_only", "sim", "final")


def fit_variants(columns) -> list[str]:
    """Model variants in a fit table: tags ``T`` with columns ``x_T_m`` and ``y_T_m``."""
    cols = set(columns)
    tags = [c[2:-2] for c in columns if c.startswith("x_") and c.endswith("_m") and len(c) > 4]
    tags = [tg for tg in tags if f"y_{tg}_m" in cols and not tg.startswith("error")]
    order = {v: i for i, v in enumerate(VARIANT_ORDER)}
    return sorted(dict.fromkeys(tags), key=lambda tg: order.get(tg, len(order)))


def trial_records(run: Run) -> dict:
    """``{trial name: what the job recorded about the log}``: ``manoeuvre``,
    ``noise_sigma``, ``position_jumps``, ``heading_jumps``, ``turn`` (each only
    if recorded).  Replays: from ``summary.trial`` and ``summary.manoeuvre``;
    identify: from ``summary.trials`` and ``fit.noise_sigma``."""
    s = run.summary
    keys = ("manoeuvre", "noise_sigma", "position_jumps", "heading_jumps", "turn")
    if run.kind == "replay":
        tr = s.get("trial") or {}
        rec = {k: tr[k] for k in keys if k in tr}
        if s.get("manoeuvre"):
            rec["manoeuvre"] = s["manoeuvre"]
        return {tr.get("name") or "trial": rec}
    out = {}
    noise = (s.get("fit") or {}).get("noise_sigma") or {}
    of = window_logs(run)
    for t in s.get("trials") or []:
        if isinstance(t, dict):
            rec = {k: t[k] for k in keys if k in t}
            if noise.get(t.get("name")):
                rec["noise_sigma"] = noise[t["name"]]
            log = of.get(str(t.get("name")), str(t.get("name")))
            if log in out:      # a later window of a segmented log: its glitches join
                for k in ("position_jumps", "heading_jumps"):
                    if k in rec:
                        out[log][k] = list(out[log].get(k) or []) + list(rec[k])
            else:
                out[log] = rec
    return out


def missing_records(records: dict, wanted=("manoeuvre", "noise_sigma", "position_jumps")) -> list[str]:
    """What an older run did not record (for the section's note)."""
    text = {"manoeuvre": "the recognised manoeuvre (execute not marked)",
            "noise_sigma": "the logs' noise level",
            "position_jumps": "the logs' GNSS and heading glitches (not marked)"}
    return [text[k] for k in wanted if records and any(k not in r for r in records.values())]


def column(frame: pd.DataFrame, name: str) -> np.ndarray | None:
    """A table column as floats, or None if absent."""
    return frame[name].to_numpy(float) if name in frame.columns else None
