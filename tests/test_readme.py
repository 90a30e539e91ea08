"""The README's first command runs as written: it finishes and prints the run directory
last.  Its ``pip install -e ...`` half is the same install the test command has just
done; re-installing the package under the other test workers would pull it from under
them, so the test runs the ``shipman`` half exactly as written."""

import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _commands():
    text = (ROOT / "README.md").read_text()
    return re.findall(r"```bash\n(.*?)\n```", text, re.S)


@pytest.mark.slow
def test_readme_main_job_runs_as_written():
    first = _commands()[0].strip()
    install, sep, job = first.partition(" && ")
    assert install.startswith("pip install -e ") and sep and job.startswith("shipman identify ")
    p = subprocess.run(["bash", "-c", job], cwd=ROOT, capture_output=True, text=True,
                       timeout=1800)
    assert p.returncode == 0, p.stderr[-2000:]
    last = Path(p.stdout.strip().splitlines()[-1])
    run = last if last.is_absolute() else ROOT / last
    try:
        assert run.is_dir() and (run / "summary.json").exists() and (run / "summary.md").exists()
        assert "diagnosis: current" in p.stdout
    finally:
        if run.is_dir() and run.parent == ROOT / "runs":
            shutil.rmtree(run)


def test_readme_gives_two_setup_commands():
    cmds = _commands()[:2]
    assert cmds[0].startswith("pip install") and cmds[1].startswith("pip install")
    assert "pytest" in cmds[1]
