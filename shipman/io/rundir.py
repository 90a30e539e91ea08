"""Run directories, written atomically.

A run is written into a hidden temporary sibling of its final path
(``.<name>.part-<pid>-<hex>``) and renamed into place only when complete, so an
interrupted run never leaves a half-written run directory under the final
name.  A SIGKILL can leave the hidden temporary behind; it is swept away by the
next run in the same parent directory once its process is gone.

Every run directory holds ``manifest.json``: the command line, shipman version,
sha256 of every input file, start and end time (UTC) and status.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import os
import secrets
import shutil
import signal
import sys
from pathlib import Path

from .. import __version__
from ..errors import EXIT_BAD_INPUT, InputError
from .jsonfile import json_text

PART = ".part-"


def utc_now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


def _stamp(started_utc: str | None) -> str:
    """``YYYYmmddTHHMMSS`` of an ISO UTC time (now when None)."""
    if started_utc:
        return started_utc.replace("-", "").replace(":", "").rstrip("Z")
    return _dt.datetime.now(_dt.timezone.utc).strftime("%Y%m%dT%H%M%S")


def sha256_file(path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def default_run_path(command: str, root="runs", started_utc: str | None = None) -> Path:
    """``runs/<command>-<UTC start time>-<hex>``: named by when the run started."""
    return Path(root) / f"{command}-{_stamp(started_utc)}-{secrets.token_hex(3)}"


def _shown(path: Path, like: Path) -> str:
    """``path`` as the user wrote ``like``: relative to the working directory if
    ``like`` was relative (and ``path`` lies under it), else absolute."""
    if not like.is_absolute():
        try:
            return str(path.relative_to(Path.cwd()))
        except ValueError:
            pass
    return str(path)


def _work_area(name: str) -> bool:
    """A directory shipman itself writes inside before it is complete: a run's hidden
    temporary ``.<name>.part-...`` or a study's ``.<name>.study`` (docs/studies.md)."""
    return name.startswith(".") and (PART in name or name.endswith(".study"))


def is_run_dir(path) -> bool:
    """Whether ``path`` is a finished run directory: it holds shipman's
    ``manifest.json`` (one with ``shipman_version``; a web project's or an extension's
    ``manifest.json`` does not make its folder a run)."""
    f = Path(path) / "manifest.json"
    if not f.is_file():
        return False
    try:
        manifest = json.loads(f.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return False
    return isinstance(manifest, dict) and "shipman_version" in manifest


def enclosing_run_dir(path) -> Path | None:
    """The nearest directory above ``path`` that is a finished run directory
    (:func:`is_run_dir`), or None.  Shipman's own work areas do not count: a study's
    jobs are written inside its hidden ``.<name>.study/``."""
    path = Path(path)
    for parent in Path(os.path.abspath(path)).parents:
        if _work_area(parent.name):
            return None
        if is_run_dir(parent):
            return parent
    return None


def check_out_place(out, *, command: str | None = None) -> Path:
    """Refuse an output path whose place is wrong, whether or not it exists: inside a
    finished run directory (results are never changed after the fact; the one
    exception, docs/outputs.md, is the ``report/`` folder that ``shipman report RUN``
    adds to ``RUN``, allowed with ``command="report"``), or below a file."""
    out = Path(out)
    run = enclosing_run_dir(out)
    if run is not None and not (command == "report" and out.name == "report"
                                and Path(os.path.abspath(out)).parent == run):
        raise InputError(f"--out {out} is inside the run directory {_shown(run, out)}; "
                         f"choose a path outside it")
    for parent in reversed(out.parents):
        if parent.exists() and not parent.is_dir():
            raise InputError(f"--out {out}: {parent} is a file, not a directory; "
                             f"choose another path")
    return out


def check_out_dir(out, *, command: str | None = None, file: bool = False) -> Path:
    """Refuse an output path before any work; returns it as a Path.

    The one home of the ``--out`` rules (docs/outputs.md): its place
    (:func:`check_out_place`), and it must not exist or be an empty directory.
    ``file``: the output is a file (``shipman scale``), which must not exist at all.
    """
    out = check_out_place(out, command=command)
    if file:
        if out.exists() or out.is_symlink():
            raise InputError(f"--out {out} exists; it is never overwritten (choose another --out)")
    elif out.exists():
        if not out.is_dir():
            raise InputError(f"--out {out}: exists and is not a directory; choose a new path")
        if any(out.iterdir()):
            raise InputError(f"--out {out}: directory exists and is not empty; "
                             f"choose a new path or remove it (results are never overwritten)")
    return out


def script_out_dir(out, name: str, root, *siblings: str) -> Path:
    """The output directory of a study script (``studies/``): ``out`` checked as every
    ``--out`` is (:func:`check_out_dir`), or when None a fresh
    ``<root>/<name>-<UTC time>-<hex>`` (:func:`default_run_path`), so that a second run
    never overwrites the first.  ``siblings``: suffixes of further directories the script
    writes beside it (``-logged-wind``), checked too.  A bad ``--out`` ends the script
    with one line on stderr and exit code 2, as the command line does."""
    path = Path(out) if out else default_run_path(name, root)
    try:
        for p in [path] + [Path(str(path) + s) for s in siblings]:
            check_out_dir(p)
    except InputError as err:
        print(f"shipman: error: {err}", file=sys.stderr)
        raise SystemExit(EXIT_BAD_INPUT)
    return path


def pid_alive(pid: int) -> bool:
    """Whether a process with this id exists (one we may not signal counts)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def stale_temporaries(parent: Path, *, dirs: bool = True) -> list[Path]:
    """The temporaries ``.<name>.part-<pid>-<hex>`` in ``parent`` (directories, or
    files with ``dirs=False``) whose process no longer exists."""
    if not parent.is_dir():
        return []
    out = []
    for p in parent.iterdir():
        if p.name.startswith(".") and PART in p.name and (p.is_dir() if dirs else p.is_file()):
            try:
                pid = int(p.name.split(PART, 1)[1].split("-", 1)[0])
            except ValueError:
                continue
            if pid != os.getpid() and not pid_alive(pid):
                out.append(p)
    return out


def sweep_stale(parent: Path) -> None:
    """Remove temporaries of runs whose process no longer exists."""
    for p in stale_temporaries(parent):
        shutil.rmtree(p, ignore_errors=True)


class RunDir:
    """Context manager for one run directory.

    >>> with RunDir("runs/x", command="simulate", argv=sys.argv, inputs=[ship]) as run:
    ...     run.write_json("summary.json", summary)
    ...     run.final_path     # where it will be once complete
    """

    def __init__(self, out=None, *, command: str, argv=None, inputs=(), root="runs",
                 options: dict | None = None, started_utc: str | None = None):
        # ``started_utc``: when the run began (the manifest and the default name carry
        # the whole run's start, not the moment the results are written)
        self.started_utc = started_utc
        self.final_path = (check_out_dir(out, command=command) if out is not None
                           else default_run_path(command, root, started_utc))
        self.command = command
        self.argv = list(sys.argv if argv is None else argv)
        self.inputs = [Path(p) for p in inputs]
        self.options = options or {}
        self.status = "complete"
        self.extra: dict = {}
        self.path: Path | None = None

    def __enter__(self) -> "RunDir":
        parent = self.final_path.parent
        try:
            parent.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise InputError(f"cannot create {parent}, the directory of the run "
                             f"{self.final_path}: {err.strerror}; choose another --out")
        sweep_stale(parent)
        self.path = parent / f".{self.final_path.name}{PART}{os.getpid()}-{secrets.token_hex(3)}"
        self.path.mkdir()
        self.started = self.started_utc or utc_now()
        self._old = {}
        for sig in (signal.SIGTERM, signal.SIGHUP):
            try:
                self._old[sig] = signal.signal(sig, _raise_interrupt)
            except (ValueError, OSError):   # not in the main thread
                pass
        return self

    def file(self, name: str) -> Path:
        p = self.path / name
        p.parent.mkdir(parents=True, exist_ok=True)
        return p

    def write_text(self, name: str, text: str) -> Path:
        p = self.file(name)
        p.write_text(text, encoding="utf-8")
        return p

    def write_json(self, name: str, obj) -> Path:
        return self.write_text(name, json_text(obj))

    def write_csv(self, name: str, frame, digits: int = 10) -> Path:
        p = self.file(name)
        frame.to_csv(p, index=False, float_format=f"%.{digits}g")
        return p

    def manifest(self) -> dict:
        return {
            "command": self.command,
            "argv": self.argv,
            "shipman_version": __version__,
            "inputs": {str(p): sha256_file(p) for p in self.inputs if p.is_file()},
            "options": self.options,
            "started_utc": self.started,
            "finished_utc": utc_now(),
            "status": self.status,
            **self.extra,
        }

    def __exit__(self, exc_type, exc, tb):
        for sig, old in self._old.items():
            signal.signal(sig, old)
        if exc_type is not None:
            shutil.rmtree(self.path, ignore_errors=True)
            return False
        self.write_json("manifest.json", self.manifest())
        final = self.final_path
        if final.exists():
            if any(final.iterdir()):      # appeared meanwhile: never overwrite
                shutil.rmtree(self.path, ignore_errors=True)
                raise InputError(f"{final}: appeared while the run was going; result discarded")
            final.rmdir()
        os.replace(self.path, final)
        self.path = final
        return False


class Interrupted(KeyboardInterrupt):
    pass


def _raise_interrupt(signum, frame):
    raise Interrupted(f"signal {signum}")
