"""Trial logs (CSV): the contract, column maps, reading, plausibility checks, writing.

A trial log is a CSV table with one row per sample.  :func:`read_trial` maps its
headers to the canonical contract columns through a *column map*, converts units,
signs and offsets, validates the table like a careful engineer would, and returns
a :class:`Trial` in SI units with everything it found out in ``Trial.meta``;
:func:`write_trial` writes the contract table back.

One module per job:

:mod:`.contract`
    canonical channel names and units (:data:`CANONICAL`, :data:`REQUIRED`,
    :data:`OPTIONAL`), the :class:`Trial`.
:mod:`.columns`
    the column-map schema: validation (:func:`validate_column_map`), loading
    (:func:`load_column_map`), sidecar discovery (:func:`find_sidecar`).
:mod:`.read`
    :func:`read_trial`, a pipeline of small steps (decode, split the header
    from the rows, find the columns, convert units, check values); the
    ``Trial.meta`` keys.
:mod:`.checks`
    plausibility warnings (unit suspicions, jumps, consistency between channels).
:mod:`.write`
    :func:`write_trial`.

The initial state of a log (surge, sway, yaw rate at its first sample) is
analysis, not I/O: :mod:`shipman.initial_state`.
"""

from .columns import find_sidecar, load_column_map, validate_column_map
from .contract import CANONICAL, CHANNEL_KEY, FRAMES, OPTIONAL, REQUIRED, Trial, segment_length
from .read import read_trial
from .write import write_trial

__all__ = [
    "Trial", "read_trial", "load_column_map", "validate_column_map", "write_trial",
    "find_sidecar", "segment_length", "CANONICAL", "REQUIRED", "OPTIONAL", "CHANNEL_KEY", "FRAMES",
]
