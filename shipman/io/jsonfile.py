"""JSON files: one cleaning of results into JSON-ready data, one way to write it as
text, one lenient reader.

Every ``summary.json``, ``manifest.json``, study ``state.json`` and ``job.json``
goes through here.  Results hold numpy scalars and arrays, tuples and non-finite
floats; :func:`jsonable` turns them into plain Python that :func:`json.dumps`
writes without a ``default`` (non-finite floats become ``null``, the JSON
convention for a missing number).  :func:`json_text` is the house format:
indented by two, floats to :data:`FLOAT_DIGITS` significant digits (so a
sample rate of ``1 / 0.1`` is written ``10.0``, not ``9.999999999999858``),
``NaN`` refused, one trailing newline.  :func:`read_json` reads
one back, or gives None for a file that is missing or not (yet) valid JSON.
"""

from __future__ import annotations

import json
import math
from typing import Callable

import numpy as np

__all__ = ["jsonable", "json_text", "dumps", "read_json", "rounded", "FLOAT_DIGITS"]

#: significant digits of every float written (the shortest repr of the rounded value)
FLOAT_DIGITS = 12


def jsonable(obj, default: Callable | None = None):
    """``obj`` as JSON-ready plain Python.

    dicts -> dicts, lists and tuples -> lists, numpy arrays -> lists, numpy
    scalars -> Python numbers and bools, finite floats -> rounded to
    :data:`FLOAT_DIGITS` significant digits (so a summary printed with
    ``--json`` is the summary.json the run wrote), non-finite floats -> None;
    str, int, bool and None stay.  Anything else stays as it is, or becomes
    ``default(obj)`` when ``default`` is given (``str`` for files that must
    always be writable); with ``default``, dict keys that are not text become
    ``default(key)`` too.
    """
    if isinstance(obj, dict):
        return {(k if default is None or isinstance(k, str) else default(k)): jsonable(v, default)
                for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v, default) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist(), default)
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float):
        return _round(obj) if math.isfinite(obj) else None
    if obj is None or isinstance(obj, (str, int)):      # bool is an int
        return obj
    return obj if default is None else default(obj)


def _round(x: float, digits: int = FLOAT_DIGITS) -> float:
    """A finite float to ``digits`` significant digits (its repr is then the short one)."""
    return float(f"{x:.{digits}g}")


def rounded(obj, digits: int = FLOAT_DIGITS):
    """``obj`` with every finite float rounded to ``digits`` significant digits.

    dicts and lists (tuples become lists) are copied; ints and bools stay as they
    are; non-finite floats stay non-finite (:func:`json_text` refuses them, as
    before: :func:`jsonable` has made them ``None``); anything else is returned
    unchanged.
    """
    if isinstance(obj, float):
        return _round(obj, digits) if math.isfinite(obj) else obj
    if isinstance(obj, dict):
        return {k: rounded(v, digits) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [rounded(v, digits) for v in obj]
    return obj


def json_text(obj) -> str:
    """``obj`` (already JSON-ready) as the text of a JSON file, floats to
    :data:`FLOAT_DIGITS` significant digits."""
    return json.dumps(rounded(obj), indent=2, allow_nan=False) + "\n"


def dumps(obj) -> str:
    """Any result as the text of a JSON file: :func:`jsonable` with ``default=str``."""
    return json_text(jsonable(obj, default=str))


def read_json(path):
    """A JSON file's content, or None if it is missing or not valid JSON."""
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError):
        return None
