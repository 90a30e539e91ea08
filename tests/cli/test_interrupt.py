"""Ctrl-C: one line on stderr, exit code 130, no traceback, nothing written."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from _signals import INTERRUPTIBLE

ROOT = Path(__file__).resolve().parents[2]
TANKER = ROOT / "ships" / "esso_190k.yaml"
LINE = "shipman: interrupted; nothing written"


def _command_started(pid: int) -> bool:
    """Whether the child is inside the command body: it imports numpy only there
    (importing shipman.cli does not), so numpy's extension is mapped then."""
    try:
        return "numpy" in Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return True         # no /proc: rely on the time alone


@pytest.mark.skipif(os.name != "posix", reason="SIGINT to a child process")
def test_ctrl_c_prints_one_line_exits_130_and_writes_nothing(tmp_path):
    out = tmp_path / "DIR"
    t0 = time.monotonic()
    proc = subprocess.Popen([sys.executable, "-m", "shipman", "simulate", str(TANKER),
                             "--duration", "3000", "--out", str(out)],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            **INTERRUPTIBLE)
    try:
        # ~1.5 s in, and past the interpreter's start-up (slow on a loaded machine)
        while proc.poll() is None and time.monotonic() - t0 < 30 and not _command_started(proc.pid):
            time.sleep(0.05)
        time.sleep(max(0.0, 1.5 - (time.monotonic() - t0)))
        if proc.poll() is not None:
            pytest.skip("the simulation finished before it could be interrupted")
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130, stderr
    assert stderr == LINE + "\n"
    assert "Traceback" not in stdout + stderr
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []


def test_interrupt_while_the_run_directory_is_written_leaves_nothing(tmp_path, monkeypatch, capsys):
    """The worst moment: files already in the hidden temporary run directory."""
    from shipman.cli import main
    from shipman.io.rundir import RunDir
    real = RunDir.write_text

    def interrupted(self, name, text):
        real(self, name, text)
        assert any(self.path.iterdir())
        raise KeyboardInterrupt

    monkeypatch.setattr(RunDir, "write_text", interrupted)
    out = tmp_path / "DIR"
    with pytest.raises(SystemExit) as exc:
        main(["simulate", str(TANKER), "--duration", "60", "--out", str(out)])
    assert exc.value.code == 130
    err = capsys.readouterr().err
    assert err == LINE + "\n"
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []


def _import_broken_by_ctrl_c():
    """What pybind11 raises when a Ctrl-C lands in a compiled module's initialisation."""
    try:
        raise KeyboardInterrupt
    except KeyboardInterrupt as ki:
        raise ImportError("initialization failed") from ki


def test_ctrl_c_inside_an_extensions_import_is_an_interrupt(tmp_path, monkeypatch, capsys):
    """A Ctrl-C during the import of a compiled module inside a command (scipy.optimize's
    HiGHS wrapper, at the first root-finding) reaches the command line as an ImportError
    caused by it: one line and 130, not its traceback and 1.  An ImportError of its own
    is left alone."""
    from shipman.cli import main
    from shipman.models import base
    out = tmp_path / "DIR"
    monkeypatch.setattr(base.Model, "surge_equilibrium",
                        lambda *a, **k: _import_broken_by_ctrl_c())
    with pytest.raises(SystemExit) as exc:
        main(["simulate", str(TANKER), "--duration", "60", "--out", str(out)])
    assert exc.value.code == 130
    assert capsys.readouterr().err == LINE + "\n"
    assert not out.exists()

    def missing(*a, **k):
        raise ImportError("no module named scipy")
    monkeypatch.setattr(base.Model, "surge_equilibrium", missing)
    with pytest.raises(ImportError, match="no module named scipy"):
        main(["simulate", str(TANKER), "--duration", "60", "--out", str(out)])


def test_other_exit_codes_are_unchanged(tmp_path, capsys):
    from shipman.cli import main
    with pytest.raises(SystemExit) as exc:
        main(["simulate", str(tmp_path / "no_such_ship.yaml"), "--out", str(tmp_path / "DIR")])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("shipman: error:") and "interrupted" not in err


def test_ctrl_c_while_the_command_line_is_still_loading(tmp_path):
    """The console script and ``python -m shipman`` import the command line inside
    shipman.entry: a Ctrl-C that lands there prints the one line and exits 130 too (it
    printed the import's traceback and exited 1, or died of the signal)."""
    code = ("import sys\n"
            "class Interrupt:\n"
            "    def find_spec(self, name, path, target=None):\n"
            "        if name == 'shipman.cli':\n"
            "            raise KeyboardInterrupt\n"
            "sys.meta_path.insert(0, Interrupt())\n"
            "from shipman.entry import main\n"
            "main()\n")
    p = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                       timeout=60)
    assert p.returncode == 130
    assert p.stderr == LINE + "\n"
    assert "Traceback" not in p.stdout + p.stderr
    # an extension's import that the Ctrl-C broke (ImportError caused by it) is one too;
    # an ImportError of its own is not
    broken = code.replace("            raise KeyboardInterrupt\n",
                          "            try:\n"
                          "                raise KeyboardInterrupt\n"
                          "            except KeyboardInterrupt as ki:\n"
                          "                raise ImportError('initialization failed') from ki\n")
    p = subprocess.run([sys.executable, "-c", broken], cwd=ROOT, capture_output=True,
                       text=True, timeout=60)
    assert (p.returncode, p.stderr) == (130, LINE + "\n")
    own = code.replace("raise KeyboardInterrupt", "raise ImportError('broken install')")
    p = subprocess.run([sys.executable, "-c", own], cwd=ROOT, capture_output=True, text=True,
                       timeout=60)
    assert p.returncode == 1 and "broken install" in p.stderr
