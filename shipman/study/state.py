"""A study directory's record of itself: the state file's name and format, and the
hashes of the inputs that decide whether a job must run again (used by the
runner and by a scheduled re-fit)."""

from __future__ import annotations

import os
from typing import Iterable

from ..io.rundir import sha256_file

STATE_FORMAT = "shipman-study-state/1"
STATE = "state.json"


def hash_inputs(files: Iterable[str], cache: dict | None = None) -> dict:
    """path -> sha256 (None if the file cannot be read)."""
    out = {}
    for f in files:
        if cache is not None and f in cache:
            out[f] = cache[f]
            continue
        try:
            h = sha256_file(f) if os.path.isfile(f) else None
        except OSError:
            h = None
        out[f] = h
        if cache is not None:
            cache[f] = h
    return out
