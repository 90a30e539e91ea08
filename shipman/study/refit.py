"""Scheduled re-fits: ``shipman identify --config fleet.yaml --since PREVIOUS``.

``PREVIOUS`` is the run directory of an earlier study (or its ``state.json``), or a
plain ``shipman identify`` run directory.  For every ship (one joint fit per
ship: ``group: joint``):

1. its trials are compared by content (sha256) with every trial the previous
   fits of that ship have seen (the previous study's ``state.json['seen']``, or
   the identify run's ``manifest.json`` inputs); renamed files count as seen,
   edited files as new;
2. with no new or changed trial, the previous result is carried over unchanged
   (copied, so every study directory is complete by itself and the next re-fit
   can start from it);
3. otherwise only the new or changed trials are fitted, starting from the
   previous identified coefficients (the previous job's ``ship.identified.yaml``)
   with the previous fit's parameters when ``params`` is ``auto``;
4. the new fit is compared with the previous one:

   * RMSD: for each channel in ``refit.channels`` (default position and
     heading), the new final RMSD against the previous final RMSD; *worse* when
     it rose by more than ``refit.rmsd_increase`` (default 0.2 = 20 %);
   * coefficients: the shift ``|new - previous| / sqrt(s_prev² + s_new²)`` in
     combined standard errors; *moved* when above ``refit.coefficient_sigma``
     (default 3).

Either makes the study's exit code 1 (``summary.json['refit']['alerts']`` lists
why), so a CI job can alert.  A ship that the previous study did not have is
fitted from its ship file.
"""

from __future__ import annotations

import hashlib
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError
from ..io.jsonfile import read_json
from ..validation import is_number
from .config import JobSpec, Study
from .state import STATE, STATE_FORMAT, hash_inputs


@dataclass
class PrevJob:
    dir: Path
    summary: dict
    identified: Path
    seen: dict                  # sha256 -> trial label
    id: str | None = None
    ship: str | None = None     # absolute path of the ship file the job was made for


@dataclass
class Previous:
    path: Path
    key: str
    jobs: list
    single: bool


def _file_key(path: Path) -> str:
    h = hashlib.sha256(str(path.resolve()).encode())
    with open(path, "rb") as f:
        h.update(f.read())
    return h.hexdigest()


def load_previous(since) -> Previous:
    """The previous fits: a study run directory, its state.json, or an identify run."""
    p = Path(since)
    if not p.exists():
        raise InputError(f"--since {p}: not found (give a study run directory, its "
                         f"state.json, or an identify run directory)")
    if p.is_file() or (p / STATE).is_file():
        sf = p if p.is_file() else p / STATE
        st = read_json(sf)
        if not isinstance(st, dict) or st.get("format") != STATE_FORMAT:
            raise InputError(f"--since {p}: not a study state file (state.json of a study)")
        if not st.get("complete"):
            raise InputError(f"--since {p}: that study is not complete; run it to the end first")
        if (st.get("study") or {}).get("command") != "identify":
            raise InputError(f"--since {p}: a {st.get('study', {}).get('command')} study; "
                             f"re-fits start from an identify study")
        root = sf.parent
        jobs = []
        specs = st.get("job_specs") or {}
        ships = st.get("ships") or {}
        for jid in st.get("order", []):
            rec = (st.get("jobs") or {}).get(jid) or {}
            d = root / "jobs" / jid
            s = read_json(d / "summary.json")
            if rec.get("status") != "done" or s is None or not (d / "ship.identified.yaml").is_file():
                continue
            jobs.append(PrevJob(dir=d, summary=s, identified=d / "ship.identified.yaml",
                                seen=dict((st.get("seen") or {}).get(jid) or {}), id=jid,
                                ship=ships.get(jid) or (specs.get(jid) or {}).get("ship")))
        return Previous(path=p, key=_file_key(sf), jobs=jobs, single=False)
    man = read_json(p / "manifest.json")
    if man is None:
        raise InputError(f"--since {p}: neither a study run directory (state.json) nor an "
                         f"identify run directory (manifest.json)")
    s = read_json(p / "summary.json")
    if man.get("command") != "identify" or s is None or not (p / "ship.identified.yaml").is_file():
        raise InputError(f"--since {p}: not a complete identify run directory (needs "
                         f"summary.json and ship.identified.yaml)")
    ship_file = (s.get("ship") or {}).get("file")
    seen = {h: path for path, h in (man.get("inputs") or {}).items()
            if path != ship_file and h}
    ship_abs = os.path.normpath(os.path.abspath(ship_file)) if ship_file else None
    job = PrevJob(dir=p, summary=s, identified=p / "ship.identified.yaml", seen=seen, ship=ship_abs)
    return Previous(path=p, key=_file_key(p / "manifest.json"), jobs=[job], single=True)


def combined_key(study_key: str, plan_key: str) -> str:
    return hashlib.sha256(f"{study_key}:{plan_key}".encode()).hexdigest()


@dataclass
class RefitPlan:
    since: str
    key: str
    jobs: list
    previous: dict = field(default_factory=dict)       # job id -> PrevJob
    base_seen: dict = field(default_factory=dict)      # job id -> {sha: label}
    ships: dict = field(default_factory=dict)          # job id -> configured ship (abs)
    info: dict = field(default_factory=dict)

    def seen(self, hashes: dict) -> dict:
        out = {}
        for j in self.jobs:
            s = dict(self.base_seen.get(j.id, {}))
            if j.command == "identify":
                for a, lbl in zip(j.trials, j.trial_labels):
                    h = hashes[j.id].get(a)
                    if h:
                        s[h] = lbl
            out[j.id] = dict(sorted(s.items()))
        return out

    def summary(self) -> dict:
        jobs = self.info["jobs"]
        return {"since": self.since,
                "refitted": sorted(k for k, v in jobs.items() if v["mode"] == "refit"),
                "unchanged": sorted(k for k, v in jobs.items() if v["mode"] == "unchanged"),
                "new_ships": sorted(k for k, v in jobs.items() if v["mode"] == "new")}

    def compare(self, job: JobSpec, new_summary: dict | None, thresholds: dict) -> dict | None:
        pj = self.previous.get(job.id)
        mode = self.info["jobs"][job.id]["mode"]
        out = {"mode": mode, "previous": None if pj is None else str(pj.dir),
               "new_trials": self.info["jobs"][job.id]["new_trials"]}
        if pj is None or mode != "refit" or new_summary is None:
            return {**out, "alert": False, "reasons": []}
        return {**out, **compare_fits(pj.summary, new_summary, thresholds)}


def compare_fits(previous: dict, new: dict, thresholds: dict) -> dict:
    """RMSD and coefficient comparison of two identify summaries (see the module doc)."""
    inc = float(thresholds.get("rmsd_increase", 0.2))
    zmax = float(thresholds.get("coefficient_sigma", 3.0))
    channels = thresholds.get("channels", ["position_m", "heading_deg"])
    reasons = []
    rmsd = {}
    pr = ((previous.get("rmsd") or {}).get("final") or {})
    nr = ((new.get("rmsd") or {}).get("final") or {})
    ni = ((new.get("rmsd") or {}).get("initial") or {})
    for ch in channels:
        a, b = pr.get(ch), nr.get(ch)
        if not is_number(a, finite=True) or not is_number(b, finite=True):
            rmsd[ch] = {"previous": a, "new": b, "ratio": None, "worse": False}
            continue
        ratio = b / a if a > 0 else (math.inf if b > 0 else 1.0)
        worse = b > a * (1.0 + inc)
        rmsd[ch] = {"previous": a, "previous_coefficients_on_new_trials": ni.get(ch), "new": b,
                    "ratio": ratio if math.isfinite(ratio) else None, "worse": worse}
        if worse:
            pct = "from zero" if a == 0 else f"{100 * (ratio - 1):.0f} %"
            reasons.append(f"final RMSD {ch} up {pct} ({a:.4g} -> {b:.4g}; limit "
                           f"+{100 * inc:.0f} %)")
    coefs = {}
    pc = ((previous.get("fit") or {}).get("coefficients") or {})
    nc = ((new.get("fit") or {}).get("coefficients") or {})
    for name in [n for n in nc if n in pc]:
        pv, ps = pc[name].get("identified"), pc[name].get("std")
        nv, ns = nc[name].get("identified"), nc[name].get("std")
        if not is_number(pv, finite=True) or not is_number(nv, finite=True):
            continue
        var = ((ps if is_number(ps, finite=True) else 0.0) ** 2
               + (ns if is_number(ns, finite=True) else 0.0) ** 2)
        se = math.sqrt(var)
        if se > 0:
            z = abs(nv - pv) / se
        else:
            z = 0.0 if nv == pv else math.inf
        moved = z > zmax
        coefs[name] = {"previous": pv, "previous_std": ps, "new": nv, "new_std": ns,
                       "shift_sigma": z if math.isfinite(z) else None, "moved": moved}
        if moved:
            zs = f"{z:.1f}" if math.isfinite(z) else "inf (no standard errors)"
            reasons.append(f"{name} moved {zs} s.e. ({pv:.6g} -> {nv:.6g}; limit {zmax:g})")
    return {"rmsd": rmsd, "coefficients": coefs, "alert": bool(reasons), "reasons": reasons}


def _check_same_ship(ship_file, pj: PrevJob, since) -> None:
    """Refuse a re-fit of ``ship_file`` from an identify run of another ship: the
    previous run is matched by its being the only one, not by its ship file's path
    (which may have moved), so its model and principal particulars must be the ship's."""
    from ..io.ship import load_ship
    new, old = load_ship(ship_file), load_ship(pj.identified)
    keys = ("Lpp_m", "B_m", "T_m")
    differ = new.model != old.model or any(
        new.particulars.get(k) != old.particulars.get(k)
        and not math.isclose(float(new.particulars.get(k, math.nan)),
                             float(old.particulars.get(k, math.nan)), rel_tol=1e-9) for k in keys)
    if differ:
        raise InputError(f"--since {since}: its fit is of another ship ({old.name}: model "
                         f"{old.model}, Lpp {old.L:g} m) than {ship_file} ({new.name}: model "
                         f"{new.model}, Lpp {new.L:g} m); give that ship's previous run, or "
                         f"drop --since to fit it afresh")


def plan_refit(study: Study, since) -> RefitPlan:
    """The jobs of a re-fit of ``study`` since ``since`` (see the module doc)."""
    if study.command != "identify" or study.group != "joint":
        raise InputError("--since: a scheduled re-fit needs an identify study with group: joint "
                         "(one fit per ship)")
    prev = load_previous(since)
    by_id = {p.id: p for p in prev.jobs if p.id}
    by_ship: dict = {}
    for p in prev.jobs:
        if p.ship:
            by_ship.setdefault(p.ship, []).append(p)
    plan = RefitPlan(since=str(since), key=prev.key, jobs=[], info={"since": str(since), "jobs": {}})
    cache: dict = {}
    for job in study.jobs:
        pj = by_id.get(job.id)
        if pj is None and len(by_ship.get(job.ship, [])) == 1:
            pj = by_ship[job.ship][0]
        if pj is None and prev.single and len(study.jobs) == 1:
            pj = prev.jobs[0]
            _check_same_ship(job.ship, pj, since)
        plan.ships[job.id] = job.ship
        if pj is None:
            plan.jobs.append(job)
            plan.info["jobs"][job.id] = {"mode": "new", "previous": None,
                                         "new_trials": list(job.trial_labels)}
            continue
        hashes = hash_inputs(job.trials, cache)
        new = [(a, lbl) for a, lbl in zip(job.trials, job.trial_labels)
               if hashes.get(a) is None or hashes[a] not in pj.seen]
        plan.previous[job.id] = pj
        plan.base_seen[job.id] = dict(pj.seen)
        if not new:
            plan.jobs.append(JobSpec(id=job.id, command="carry", ship=str(pj.identified.resolve()),
                                     ship_label=job.ship_label, trials=(), trial_labels=(),
                                     columns=None, variant=job.variant,
                                     options={"from": str(pj.dir.resolve())}, seed=job.seed))
            plan.info["jobs"][job.id] = {"mode": "unchanged", "previous": str(pj.dir),
                                         "new_trials": []}
            continue
        opts = dict(job.options)
        if opts.get("params", "auto") == "auto" and pj.summary.get("parameters"):
            opts["params"] = ",".join(pj.summary["parameters"])
        plan.jobs.append(JobSpec(id=job.id, command="identify", ship=str(pj.identified.resolve()),
                                 ship_label=job.ship_label, trials=tuple(a for a, _ in new),
                                 trial_labels=tuple(lbl for _, lbl in new), columns=job.columns,
                                 variant=job.variant, options=opts, seed=job.seed))
        plan.info["jobs"][job.id] = {"mode": "refit", "previous": str(pj.dir),
                                     "new_trials": [lbl for _, lbl in new]}
    return plan
