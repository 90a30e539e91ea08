"""Rudder/propeller programme files (``shipman simulate SHIP --program FILE``).

A CSV file with columns ``time_s,rudder_deg[,rpm]`` or the same as YAML, read
into a :class:`ProgrammeTable` whose :meth:`~ProgrammeTable.schedule` is the
engine's :class:`~shipman.programs.Schedule`.  Units are converted here, once:
degrees to radians, rpm to rev/s.  The file format is in docs/outputs.md and
``shipman simulate --help``.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..programs import Schedule


# ---------------------------------------------------------------------------

#: the columns of a programme file (``rpm`` optional)
PROGRAMME_COLUMNS = ("time_s", "rudder_deg", "rpm")
PROGRAMME_REQUIRED = ("time_s", "rudder_deg")


class ProgrammeTable:
    """A rudder/propeller programme read from a file (:func:`read_programme`).

    ``time`` [s] from the execute (>= 0, strictly increasing), ``delta`` [rad]
    rudder commands, ``n`` [rev/s] propeller commands or None (held at the
    approach propeller speed); ``rows`` labels each row in messages (CSV: the
    spreadsheet line number; YAML: the item number, from 1); ``mode`` ``hold``
    (each row's value held until the next row) or ``interpolate`` (linear
    between rows).  Before a first row later than 0 s the ship keeps its
    approach: rudder amidships at the approach propeller speed (an implicit row
    at 0 s).
    """

    def __init__(self, source, time, delta, n=None, rows=None, mode: str = "hold"):
        if mode not in Schedule.MODES:
            raise InputError(f"--program-mode: {mode!r} is not one of {', '.join(Schedule.MODES)}")
        self.source = str(source)
        self.time = np.asarray(time, float)
        self.delta = np.asarray(delta, float)
        self.n = None if n is None else np.asarray(n, float)
        self.rows = np.arange(1, self.time.size + 1) if rows is None else np.asarray(rows)
        self.mode = mode

    @property
    def end_s(self) -> float:
        """The time of the last row [s] (the default duration of the run)."""
        return float(self.time[-1])

    def check(self, ship) -> None:
        """Raise InputError naming the rows whose rudder exceeds ``rudder.max_deg`` or
        whose propeller speed exceeds ``propulsion.max_rpm``."""
        problems = []
        rmax = float(ship.rudder["max_deg"])
        deg = np.degrees(self.delta)
        bad = np.abs(deg) > rmax + 1e-9
        if bad.any():
            problems.append(f"{_rows_text(self.rows[bad])}, column 'rudder_deg': "
                            f"{deg[bad][0]:g} deg exceeds the ship's rudder limit rudder.max_deg "
                            f"= {rmax:g} deg; reduce the rudder angle(s)")
        maxrpm = (ship.propulsion or {}).get("max_rpm")
        if self.n is not None and maxrpm is not None:
            rpm = self.n * 60.0
            bad = np.abs(rpm) > float(maxrpm) + 1e-9
            if bad.any():
                problems.append(f"{_rows_text(self.rows[bad])}, column 'rpm': {rpm[bad][0]:g} "
                                f"exceeds propulsion.max_rpm = {maxrpm:g}; reduce the rpm")
        if problems:
            raise InputError(problems=problems, source=self.source)

    def schedule(self, n_approach: float) -> Schedule:
        """The :class:`Schedule` of the programme (``n_approach`` [rev/s] where the
        file gives no rpm, and in the implicit row at 0 s)."""
        t, d = self.time, self.delta
        n = np.full(t.size, float(n_approach)) if self.n is None else self.n
        if t[0] > 0:
            t, d, n = (np.concatenate(([a], b)) for a, b in ((0.0, t), (0.0, d),
                                                            (float(n_approach), n)))
        return Schedule(t, d, n, mode=self.mode)

    def to_dict(self) -> dict:
        """The programme as ``summary.json`` records it (interface units)."""
        return {"file": self.source, "mode": self.mode, "rows": int(self.time.size),
                "end_s": self.end_s, "time_s": self.time.tolist(),
                "rudder_deg": np.degrees(self.delta).tolist(),
                "rpm": None if self.n is None else (self.n * 60.0).tolist(),
                "rpm_source": "approach rpm (held)" if self.n is None else "file"}


def _rows_text(rows):
    from .trial.contract import rows_text
    return rows_text(rows)


def read_programme(path, mode: str = "hold") -> ProgrammeTable:
    """Read a rudder/rpm programme: a CSV file with columns ``time_s,rudder_deg[,rpm]``
    (``#`` starts a comment line; ``;`` or tab may separate instead, and then a decimal
    comma is read as a point), or YAML (``.yaml``/``.yml``): a list of
    ``{time_s, rudder_deg[, rpm]}`` rows or a mapping of columns
    ``{time_s: [...], rudder_deg: [...], rpm: [...]}``.

    Raises InputError, naming the file and the row or column, for a missing or
    unreadable file, unknown or missing columns, text, NaN or empty cells, a
    negative time and times that do not increase strictly.  The ship's limits
    are checked by :meth:`ProgrammeTable.check`.
    """
    from pathlib import Path

    if mode not in Schedule.MODES:
        raise InputError(f"--program-mode: {mode!r} is not one of {', '.join(Schedule.MODES)}")
    path = Path(path)
    src = str(path)
    if path.suffix.lower() in (".yaml", ".yml"):
        cols, rows = _programme_yaml(path)
    else:
        cols, rows = _programme_csv(path)
    problems = []
    t = cols["time_s"]
    neg = t < 0
    if neg.any():
        problems.append(f"{_rows_text(rows[neg])}, column 'time_s': {t[neg][0]:g} s is "
                        f"negative; programme times count from the execute (>= 0 s)")
    if t.size >= 2:
        from .trial.read import time_problems
        problems += time_problems(t, rows)
    if problems:
        raise InputError(problems=problems, source=src)
    n = cols.get("rpm")
    return ProgrammeTable(src, t, np.radians(cols["rudder_deg"]),
                          None if n is None else n / 60.0, rows=rows, mode=mode)


def _column_problems(names) -> list[str]:
    """One problem naming the unknown and the missing columns of a programme, or none."""
    from ..validation import did_you_mean
    bits = [f"unknown column {c!r}{did_you_mean(c, PROGRAMME_COLUMNS, quote=True)}"
            for c in names if c not in PROGRAMME_COLUMNS]
    missing = [c for c in PROGRAMME_REQUIRED if c not in names]
    if missing:
        bits.append(f"missing column(s) {', '.join(missing)}")
    if not bits:
        return []
    return ["; ".join(bits) + f"; a programme has the columns time_s, rudder_deg and (optional) "
            f"rpm (found: {', '.join(map(str, names)) or 'none'})"]


def _programme_csv(path):
    """CSV -> ({column: values}, row numbers), with the trial reader's table checks."""
    from .trial.columns import OPTION_DEFAULTS
    from .trial.read import column_numbers, decode_text, split_table

    src = str(path)
    if not path.exists():
        raise InputError(f"programme file not found: {path}")
    if path.is_dir():
        raise InputError(f"{path} is a directory, expected a programme file (CSV or YAML)")
    raw = path.read_bytes()
    if not raw.strip():
        raise InputError("file is empty; expected a header time_s,rudder_deg[,rpm] and one "
                         "row per command", source=src)
    opts = dict(OPTION_DEFAULTS, comment="#")
    text = decode_text(raw, opts["encoding"], src)
    opts["delimiter"] = _sniff_delimiter(text, opts)
    if opts["delimiter"] != ",":
        opts["decimal"] = ","           # a comma that does not separate is a decimal mark
    table = split_table(text, opts, path)
    problems = _column_problems(table.headers)
    if problems:
        raise InputError(problems=problems, source=src)
    cols = {}
    for c in table.headers:
        num = column_numbers(table.cells[c], c, c, table.rownum, opts["decimal"], problems)
        if num is not None:
            nan = np.isnan(num)
            if nan.any():
                problems.append(f"{_rows_text(table.rownum[nan])}, column {c!r}: empty or NaN; "
                                f"give a number or delete the row(s)")
            cols[c] = num
    if problems:
        raise InputError(problems=problems, source=src)
    return cols, np.asarray(table.rownum)


#: the delimiters a programme's CSV may use: a programme has no column map to declare one
#: in, and a spreadsheet saves with its locale's list separator
PROGRAMME_DELIMITERS = (",", ";", "\t")


def _sniff_delimiter(text: str, opts: dict) -> str:
    """The first of :data:`PROGRAMME_DELIMITERS` that splits the header (the first line
    that is neither blank nor a comment) into columns; the default if none does."""
    for line in text.splitlines():
        if line.strip() and not line.lstrip().startswith(opts["comment"]):
            return next((d for d in PROGRAMME_DELIMITERS if d in line), opts["delimiter"])
    return opts["delimiter"]


def _programme_yaml(path):
    """YAML rows or columns -> ({column: values}, row numbers from 1)."""
    from .yamlfile import load_yaml
    from ..validation import check_number

    src = str(path)
    data = load_yaml(path, "programme file")
    problems: list[str] = []
    if isinstance(data, list):
        if not data:
            raise InputError("the programme has no rows", source=src)
        if not all(isinstance(r, dict) for r in data):
            i = next(i for i, r in enumerate(data, 1) if not isinstance(r, dict))
            raise InputError(f"row {i}: expected a mapping {{time_s, rudder_deg[, rpm]}}, got "
                             f"{data[i - 1]!r}", source=src)
        names = list(dict.fromkeys(k for r in data for k in r))
        problems += _column_problems(names)
        if problems:
            raise InputError(problems=problems, source=src)
        table = {}
        for c in names:
            lacking = [i for i, r in enumerate(data, 1) if c not in r]
            if lacking:
                problems.append(f"{_rows_text(lacking)}: no {c}; give {c} in every row"
                                + (" or in none (then the approach rpm is held)" if c == "rpm" else ""))
            table[c] = [r.get(c) for r in data]
    elif isinstance(data, dict):
        names = list(data)
        problems += _column_problems(names)
        if problems:
            raise InputError(problems=problems, source=src)
        table = {}
        for c in names:
            if not isinstance(data[c], list) or not data[c]:
                problems.append(f"{c}: expected a non-empty list of numbers (one per row)")
            else:
                table[c] = data[c]
        sizes = {c: len(v) for c, v in table.items()}
        if not problems and len(set(sizes.values())) > 1:
            problems.append("the columns differ in length ("
                            + ", ".join(f"{c}: {k}" for c, k in sizes.items()) + "); give one value per row in each")
    else:
        raise InputError("expected a list of rows {time_s, rudder_deg[, rpm]} or a mapping of "
                         "columns {time_s: [...], rudder_deg: [...]}"
                         + ("" if data is not None else " (the file is empty)"), source=src)
    if problems:
        raise InputError(problems=problems, source=src)
    cols = {}
    for c, values in table.items():
        got = [check_number(f"row {i}, {c}", v, problems) for i, v in enumerate(values, 1)]
        cols[c] = np.array([np.nan if g is None else g for g in got], float)
    if problems:
        raise InputError(problems=problems, source=src)
    return cols, np.arange(1, len(cols["time_s"]) + 1)
