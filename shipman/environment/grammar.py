"""The flag grammar the environment's effects share: ``SPEED[UNIT]@ANGLE`` and
``key=value`` options (the grammar itself is described in :mod:`shipman.environment.spec`)."""

from __future__ import annotations

import re

from ..errors import InputError
from ..units import KNOT
from ..validation import split_key_values


_SPEED_AT = re.compile(r"^\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*"
                       r"(m/s|mps|kn|kt|kts|knots?)?\s*@\s*([+-]?(?:\d+\.?\d*|\.\d+))\s*$",
                       re.IGNORECASE)


def speed_within(speed, limit, why, where, problems) -> float | None:
    """``speed`` [m/s] if it is at most ``limit`` [m/s], else None and the problem
    ``'<where>: <speed> m/s is beyond <why>; must be <= <limit> m/s'``."""
    if speed is not None and speed > limit:
        problems.append(f"{where}: {speed:.4g} m/s is beyond {why}; must be <= {limit:g} m/s "
                        f"(check the unit)")
        return None
    return speed


def speed_at(text, flag, what, example, limit=None, why=""):
    """``(speed [m/s], angle [deg])`` of ``SPEED[UNIT]@ANGLE``; ``limit`` [m/s] the
    fastest speed that is physically possible, ``why`` saying so."""
    if not isinstance(text, str):
        raise InputError(f"{flag}: expected text SPEED@{what}, got {text!r}")
    head = text.split(",")[0]
    m = _SPEED_AT.match(head)
    if not m:
        raise InputError(f"{flag}: expected SPEED@{what} with SPEED in m/s (or e.g. 2kn) and "
                         f"{what} in degrees, e.g. {example}; got {text!r}")
    speed = float(m.group(1))
    unit = (m.group(2) or "m/s").lower()
    if unit.startswith("k"):
        speed *= KNOT
    angle = float(m.group(3))
    problems = []
    if speed < 0:
        problems.append(f"{flag}: speed must be >= 0, got {m.group(1)}")
    elif limit is not None:
        speed_within(speed, limit, why, flag, problems)
    if not 0 <= angle <= 360:
        problems.append(f"{flag}: {what.lower()} must be in [0, 360] deg, got {m.group(3)}")
    if problems:
        raise InputError(problems=problems)
    return speed, angle


def flag_options(text, flag):
    """``key=value`` options after the first comma (or all of ``text``)."""
    out = {}
    problems = []
    for item, key, value in split_key_values(text):
        if key is None:
            problems.append(f"{flag}: expected key=value, got {item.strip()!r}")
            continue
        k = key.strip()
        if k.lower() in out:
            problems.append(f"{flag}: {k} given twice")
        out[k.lower()] = value.strip()
    return out, problems
