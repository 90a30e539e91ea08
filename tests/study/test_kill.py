"""SIGKILL at random moments (seeded): a complete run directory or none, a readable state
file, no worker left behind, and the resumed study equals an uninterrupted one."""

import os
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from _study_util import FIT, read_json, write_study
from shipman.study.config import load_study
from shipman.study.runner import STATE_FORMAT, job_complete, run_study, work_path

SEED = 20240611
KILLS = 7


def _group_alive(pgid: int) -> list[int]:
    """Live (not zombie) processes of a process group."""
    out = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2:].split()
        if fields[0] != "Z" and int(fields[2]) == pgid:
            out.append(int(d.name))
    return out


def _wait_group_gone(pgid: int, timeout: float = 15.0) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if not _group_alive(pgid):
            return True
        time.sleep(0.05)
    try:                                           # clean up what we started, then fail
        os.killpg(pgid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    return False


def _check(out: Path, started: dict) -> None:
    """The invariants after a kill; records when each finished job was made."""
    work = work_path(out)
    if out.exists():                               # complete, or not there at all
        assert not work.exists()
        man = read_json(out / "manifest.json")
        assert man["status"] == "complete"
        state = read_json(out / "state.json")
        assert state["complete"]
        summary = read_json(out / "summary.json")
        for row in summary["jobs"]:
            assert job_complete(out / row["result"])
        return
    if not work.exists():
        return
    st = work / "state.json"
    if st.exists():
        state = read_json(st)                      # never corrupt: parses, right format
        assert state["format"] == STATE_FORMAT
        for i, r in state["jobs"].items():
            if r["status"] == "done":
                assert job_complete(work / "jobs" / i)
    for d in (work / "jobs").iterdir():
        if not d.name.startswith("."):             # visible job directories are complete
            assert job_complete(d), d
            started.setdefault(d.name, read_json(d / "manifest.json")["started_utc"])


@pytest.mark.slow
def test_sigkill_at_random_moments_then_resume(workspace):
    f = write_study(workspace / "s.yaml", ships=["ships/tanker.yaml"], trials=["trials/"],
                    group="each", options=FIT,
                    # four variants: enough jobs that a resumed run still has some to do
                    variants=[{"name": "linear"}, {"name": "robust", "loss": "soft_l1"},
                              {"name": "huber", "loss": "huber"}, {"name": "cauchy", "loss": "cauchy"}])
    ref, _, _ = run_study(load_study(f, command="identify"), out=workspace / "ref", workers=1)
    out = workspace / "run"
    cmd = [sys.executable, "-m", "shipman", "identify", "--config", str(f), "--workers", "2",
           "--out", str(out), "--quiet"]
    # the kill moments scale with how long the study takes here, so that they land
    # inside the jobs on a fast machine as on a slow one: the start-up (until the first
    # job is done) and the time per job, from one uninterrupted run
    timed = workspace / "timed"
    t0 = time.monotonic()
    first = None
    proc = subprocess.Popen(cmd[:-2] + [str(timed), "--quiet"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    while proc.poll() is None:
        jobs = work_path(timed) / "jobs"
        if first is None and jobs.is_dir() and any(not d.name.startswith(".") for d in jobs.iterdir()):
            first = time.monotonic() - t0
        time.sleep(0.02)
    assert proc.returncode == 0
    whole = time.monotonic() - t0
    n_jobs = len(read_json(timed / "state.json")["jobs"])
    startup = first if first is not None else 0.5 * whole
    per_job = max(whole - startup, 0.1) / n_jobs
    print(f"study {whole:.1f} s, first job after {startup:.1f} s, {n_jobs} jobs")
    rng = random.Random(SEED)
    started: dict = {}
    kills, hurry = 0, 1.0
    for _ in range(2 * KILLS):
        if kills == KILLS:
            break
        proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL,
                                stderr=subprocess.PIPE)
        try:
            # anywhere from the start-up to the end of the jobs still to do
            left = n_jobs - len(started)
            proc.wait(timeout=hurry * (rng.uniform(0.3, 0.9) * startup
                                       + rng.uniform(0.0, 0.6) * left * per_job))
            assert proc.returncode == 0, proc.stderr.read().decode()
            _check(out, started)
            if kills >= 3:
                break                              # finished before its kill
            # finished before a third kill (the machine got faster than when timed, as
            # under a load that came and went): start again, killing sooner
            shutil.rmtree(out)
            started.clear()
            kills, hurry = 0, 0.7 * hurry
            continue
        except subprocess.TimeoutExpired:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait()
            kills += 1
        finally:
            proc.stderr.close()
        assert _wait_group_gone(proc.pid), "a worker outlived the killed study"
        _check(out, started)
        print(f"kill {kills}: {len(started)} jobs finished, final directory: {out.exists()}")
    assert kills >= 3
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    _check(out, started)
    # finished jobs were kept, not repeated: their directories are the ones made before
    for i, t in started.items():
        assert read_json(out / "jobs" / i / "manifest.json")["started_utc"] == t
    assert (out / "summary.json").read_bytes() == (workspace / "ref" / "summary.json").read_bytes()
    assert read_json(out / "summary.json") == ref
    for row in ref["jobs"]:
        for name in ("coefficients.csv", "ship.identified.yaml", "fit.csv"):
            assert ((out / row["result"] / name).read_bytes()
                    == (workspace / "ref" / row["result"] / name).read_bytes())
    leftovers = [p.name for p in workspace.iterdir() if p.name.startswith(".")]
    assert leftovers == []
