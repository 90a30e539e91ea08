"""Reading a trial log: CSV text -> a validated :class:`~.contract.Trial` in SI units.

:func:`read_trial` maps the log's headers to the canonical contract columns
(:mod:`.contract`) through a column map (:mod:`.columns`), converts units,
signs and offsets, validates the table like a careful engineer would (errors
name the file, the row and the column and say what to do) and adds the
plausibility warnings of :mod:`.checks`.

It is a pipeline of small steps, each raising one
:class:`~shipman.errors.InputError` that lists every problem it found:

1. decode the bytes (:func:`decode_text`: empty, binary, UTF-16, wrong encoding);
2. split the header from the rows (:func:`split_table`: comment and preamble
   lines, wrong delimiter, duplicated names, ragged rows, empty rows);
3. find the contract columns among the headers (:func:`_find_columns`);
4. turn the cells into numbers (:func:`_numbers`: text in a numeric column,
   an empty cell in a required one) and convert units (:func:`_convert`);
5. check the values (:func:`time_problems`, :func:`corrupt_time_steps`,
   :func:`_range_problems`, and once the
   positions are in metres :func:`rest_problem`: a ship that does not move);
6. build the SI channels, the warnings (:func:`.checks.plausibility`) and
   ``Trial.meta`` (:func:`_meta`).

``Trial.meta`` keys
-------------------
``source``, ``name``, ``n_rows`` (data rows in the file), ``n_samples``,
``empty_rows_dropped`` and ``empty_rows`` (``[[first, last], ...]`` row ranges),
``comment_lines``, ``t_start_s``, ``t_end_s``, ``duration_s``,
``dt_median_s``, ``dt_min_s``, ``dt_max_s``, ``sample_rate_hz``, ``gaps``
(``[{'row', 't_s', 'dt_s'}]`` where dt > 3 × median), ``position_source``
(``'xy'`` or ``'latlon'``), ``origin`` (``{'lat_deg', 'lon_deg', 'h_m', 'row'}``
when converted from lat/lon, else absent), ``position_jumps`` and
``heading_jumps`` (``[{'row', ...}]``), ``repeated_position_samples``,
``missing_values`` (per optional channel), ``channels`` (optional channels
present), ``column_map`` (canonical -> resolved entry actually used),
``column_map_source``, ``column_map_notes``, ``options``, ``ignored_columns``,
``declared``, ``declared_sources``, ``warnings`` (list of one-line strings),
``time_origin`` (ISO text, only with ``unit: datetime``) and ``slice`` (``[t0,
t1]``, only on a :meth:`Trial.slice`).
"""

from __future__ import annotations

import copy
import csv
import io
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

import numpy as np
import pandas as pd

from ...errors import InputError
from ...validation import did_you_mean
from ..geodesy import geodetic_to_ned
from .checks import COARSE_DT_S, GAP_FACTOR, SPEED_RATIO_LIMIT, noise_sigma, plausibility
from .columns import resolve_column_map
from .contract import (CANONICAL, CHANNEL_KEY, FRAMES, NA_TOKENS, OPTIONAL, REQUIRED, UNITS, Trial,
                       contract_to_si, rows_text)

__all__ = ["read_trial"]


@dataclass
class _Table:
    """The data rows of a log as cell text, empty rows dropped."""

    headers: list[str]               # the named columns, in file order
    cells: dict[str, np.ndarray]     # header -> stripped cell text of each kept row
    rownum: np.ndarray               # spreadsheet line number of each kept row
    n_rows: int                      # data rows in the file, before dropping empty ones
    empty_rows: np.ndarray           # line numbers of the dropped empty rows
    comment_lines: int


@dataclass
class _Columns:
    """Which source column gives each contract column."""

    used: dict[str, dict]            # canonical -> column-map entry resolved to a header
    position: str                    # 'xy' or 'latlon'
    n_key: str                       # 'rps' or 'rpm': the propeller speed used
    warnings: list[str] = field(default_factory=list)

    @property
    def both_n(self) -> bool:
        """Both rps and rpm given: rpm is then only cross-checked."""
        return self.n_key == "rps" and "rpm" in self.used


def read_trial(path, columns: str | Path | Mapping | None = None) -> Trial:
    """Read, validate and convert a trial CSV log.

    Parameters
    ----------
    path : str or Path
        The CSV log.
    columns : str, Path, dict or None
        Column map (file or mapping, schema in :mod:`.columns`).  ``None``:
        the sidecar ``<stem>.columns.yaml`` / ``<stem>.yaml`` if present, else the
        canonical header names.

    Returns
    -------
    Trial
        In SI units; ``meta`` holds sampling, gaps, dropped empty rows, warnings,
        declarations and the column map used.

    Raises
    ------
    InputError
        With the file name and the row (spreadsheet line number) or column of
        every problem found and what to do: missing file, a YAML file, empty file, header only,
        binary data, wrong delimiter, missing required columns, text in a numeric
        column, empty cell in a required column, time not strictly increasing,
        latitude/longitude out of range or at the 'no fix' 0, 0, a rudder angle beyond ±90
        deg, a frozen position (:func:`frozen_position_problem`), a ship that does not move
        (:func:`rest_problem`), time in another unit (:func:`time_unit_problem`), bad
        column map.

    Notes
    -----
    Warnings (``meta['warnings']``, never errors, see :mod:`.checks`): a column kept
    but not used whose name is a contract column's without its unit, time gaps
    (dt > 3 × median), position jumps (implied speed between consecutive *new*
    fixes > max(5 × median, 1 m/s)), heading jumps (> max(10 × median rate, 10
    deg/s)), channels that look like the wrong unit (rudder within ±0.7 "deg" →
    radians, heading within ±π "deg" → radians, ...), yaw rate inconsistent with
    the heading (sign or unit), track direction inconsistent with the heading
    (frame or heading offset), speeds that look like knots.
    """
    path = Path(path)
    src = str(path)
    if not path.exists():
        raise InputError(f"trial log not found: {path}")
    if path.is_dir():
        raise InputError(f"{path} is a directory, expected a trial CSV file")
    _refuse_yaml(path)
    cmap, warnings = resolve_column_map(path, columns)
    opts = cmap["options"]
    table = split_table(decode_text(path.read_bytes(), opts["encoding"], src), opts, path)
    cols = _find_columns(cmap, table.headers, path)
    warnings += cols.warnings
    values, time_origin = _numbers(cols, table, opts["decimal"], src)
    with np.errstate(over="ignore"):       # 1e308 km: inf, refused by _range_problems
        conv = {c: _convert(c, v, cols.used[c]) for c, v in values.items()}
    warnings += _drop_empty_optional(values, conv, cols.used)
    problems = (time_problems(conv["time_s"], table.rownum)
                + corrupt_time_steps(conv["time_s"], table.rownum)
                + _range_problems(conv, cols, table.rownum))
    if problems:
        raise InputError(problems=problems, source=src)

    t = conv["time_s"]
    x, y, origin = _position(conv, cols.position, table.rownum)
    psi = np.unwrap(np.radians(conv["heading_deg"]))
    psi = psi - 2 * np.pi * np.floor(psi[0] / (2 * np.pi))
    delta = np.radians(conv["rudder_deg"])
    n = conv["rps"] if cols.n_key == "rps" else conv["rpm"] / 60.0
    channels, missing_values = _optional_channels(conv)
    clash = declared_depth_problem(cmap, channels.get("depth"), cols.used)
    if clash:
        raise InputError(clash, source=src)
    still = (frozen_position_problem(x, y, psi, channels, cols.used, cols.position)
             or rest_problem(t, x, y, channels)
             or time_unit_problem(t, x, y, channels, cols.used["time_s"]))
    if still:
        raise InputError(still, source=src)
    found = plausibility(t, x, y, psi, conv, values, cols.used, channels, table.rownum)
    warnings += found.pop("warnings")
    extra, ignored = _extra_columns(table, cols.used, opts["decimal"])
    warnings += _misnamed(ignored, cols.used)
    meta = _meta(path, table, cols, cmap, t, found, channels, missing_values, ignored, warnings)
    if origin is not None:
        meta["origin"] = origin
    if time_origin is not None:
        meta["time_origin"] = time_origin
    return Trial(name=path.stem, path=src, time=t.astype(float), x=np.asarray(x, float),
                 y=np.asarray(y, float), psi=psi, delta=delta, n=np.asarray(n, float),
                 channels=channels, meta=meta, extra=extra)


# ---------------------------------------------------------------------------
# bytes -> text -> header and rows
# ---------------------------------------------------------------------------

_YAML_KEY = re.compile(r"\s*(?:---|\.\.\.|-\s.*|[A-Za-z_][\w.-]*\s*:(?:\s.*)?)")


def _refuse_yaml(path: Path, lines: list[str] | None = None) -> None:
    """A YAML file (a ship file, column map or study) given as the log: by its name,
    checked before the column map is looked for (``<stem>.yaml`` would be its own
    sidecar), or by ``lines``, the lines from the header line on (mostly ``key: value``
    and ``- item`` lines, ``#`` comments aside)."""
    if lines is None:
        if path.suffix.lower() not in (".yaml", ".yml"):
            return
        why = "a .yaml file"
    else:
        head = [h for h in lines[:60] if h.strip() and not h.lstrip().startswith("#")][:30]
        keys = [bool(_YAML_KEY.fullmatch(h)) for h in head]
        if not (len(head) >= 2 and keys[0] and sum(keys) >= max(2, 0.5 * len(head))):
            return
        why = f"it looks like YAML: {head[0].strip()[:40]!r}"
    raise InputError(f"not a CSV trial log ({why}; a ship file, column map or study?); give "
                     f"the trial's CSV log here", source=str(path))


def decode_text(raw: bytes, encoding: str, src: str) -> str:
    if len(raw.strip()) == 0:
        raise InputError("file is empty; expected a CSV trial log with a header row "
                         "(time_s, x_m, y_m, heading_deg, rudder_deg, rpm, ...)", source=src)
    if raw[:2] in (b"\xff\xfe", b"\xfe\xff") and not encoding.lower().startswith("utf-16"):
        raise InputError("this looks like UTF-16 text (byte-order mark); set encoding: utf-16 "
                         "in the column map, or export the log as UTF-8", source=src)
    sample = raw[:8192]
    if encoding.lower().replace("_", "-").startswith("utf-16"):
        try:
            return raw.decode(encoding)
        except UnicodeDecodeError as err:
            raise InputError(f"not valid {encoding} text at byte {err.start}; check the "
                             f"encoding in the column map", source=src)
    ctrl = sum(1 for b in sample if (b < 32 and b not in (9, 10, 13)) or b == 127)
    if b"\x00" in raw or ctrl > 0.05 * len(sample):
        raise InputError("binary data (NUL or control bytes), not a text CSV; export the log "
                         "as CSV text", source=src)
    enc = "utf-8-sig" if encoding.lower().replace("_", "-") in ("utf-8", "utf8") else encoding
    try:
        return raw.decode(enc)
    except UnicodeDecodeError as err:
        line = raw[:err.start].count(b"\n") + 1
        high = sum(1 for b in sample if b >= 128)
        if high > 0.3 * len(sample):
            raise InputError(f"undecodable bytes from line {line} on - this looks like binary "
                             f"data, not a CSV; export the log as CSV text", source=src)
        raise InputError(f"line {line}: byte 0x{raw[err.start]:02x} is not valid {encoding}; if "
                         f"this is a text file from another program, set encoding (e.g. "
                         f"encoding: latin-1 or cp1252) in the column map", source=src)
    except UnicodeError as err:       # a codec that fails on its own terms (punycode)
        raise InputError(f"cannot decode the log as {encoding} ({err}); set encoding to the "
                         f"log's character encoding (e.g. utf-8, latin-1, cp1252) in the "
                         f"column map", source=src)


def split_table(text: str, opts: dict, path: Path) -> _Table:
    """Text -> the header and the data rows (as cell text)."""
    src = str(path)
    lines, comment_at = _lines(text, opts)
    hdr_i = _header_index(lines, opts["skip_rows"], src)
    _refuse_yaml(path, lines[hdr_i:])
    headers, unnamed = _parse_header(lines[hdr_i], hdr_i, opts["delimiter"], path)
    cells = _read_cells(lines, hdr_i, headers, opts["delimiter"], src)
    return _keep_rows(cells, headers, unnamed, hdr_i + 1, comment_at, opts["skip_empty_rows"],
                      src)


def _lines(text: str, opts: dict) -> tuple[list[str], set[int]]:
    """The lines of the text with comment lines blanked, and the 1-based numbers of those."""
    lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    comment_at: set[int] = set()
    if opts["comment"]:
        for i in range(opts["skip_rows"], len(lines)):
            if lines[i].lstrip().startswith(opts["comment"]):
                lines[i] = ""
                comment_at.add(i + 1)
    return lines, comment_at


def _header_index(lines: list[str], skip: int, src: str) -> int:
    """The index of the header line: the first non-blank line after ``skip_rows``."""
    hdr_i = skip
    while hdr_i < len(lines) and lines[hdr_i].strip() == "":
        hdr_i += 1
    if hdr_i >= len(lines):
        raise InputError("no header line (the file has only blank or comment lines)"
                         + (f" after skip_rows: {skip}" if skip else ""), source=src)
    return hdr_i


def _parse_header(line: str, hdr_i: int, delim: str, path: Path) -> tuple[list[str], list[int]]:
    """The column names (an empty one becomes ``'\\x00unnamed <n>'``) and the indices
    of the empty ones.  Raises on a wrong delimiter, numbers instead of names, or
    a name given twice."""
    src = str(path)
    headers = _split_header(line, delim)
    hdr_line = hdr_i + 1                      # 1-based line number of the header
    if len(headers) == 1:
        for cand, name in ((";", "';'"), ("\t", "tab"), ("|", "'|'"), (",", "','")):
            if cand != delim and cand in line:
                say = "tab" if cand == "\t" else cand
                raise InputError(
                    f"line {hdr_line}: the header is a single column {headers[0][:60]!r} - "
                    f"looks like {name}-delimited, set delimiter: {say!r} in the column map "
                    f"(--columns FILE or a sidecar {path.stem}.columns.yaml)", source=src)
    if _looks_numeric(headers) and len(headers) > 1:
        raise InputError(f"line {hdr_line}: the first line holds numbers, not column names; the "
                         f"log needs a header row (time_s, x_m, y_m, heading_deg, rudder_deg, "
                         f"rpm, ...)" + (" or set skip_rows" if hdr_i == 0 else ""), source=src)
    problems: list[str] = []
    seen: dict[str, int] = {}
    unnamed = [i for i, h in enumerate(headers) if h == ""]
    for i, h in enumerate(headers):
        if h == "":
            headers[i] = f"\x00unnamed {i + 1}"      # checked for data in _keep_rows
        elif h in seen:
            problems.append(f"line {hdr_line}: column name {h!r} appears twice (columns "
                            f"{seen[h] + 1} and {i + 1}); rename one")
        else:
            seen[h] = i
    if problems:
        raise InputError(problems=problems, source=src)
    return headers, unnamed


def _split_header(line: str, delimiter: str) -> list[str]:
    if delimiter == "whitespace":
        return line.split()
    return [h.strip() for h in next(csv.reader([line], delimiter=delimiter,
                                                skipinitialspace=True))]


def _looks_numeric(cells) -> bool:
    ok = 0
    for c in cells:
        try:
            float(c)
            ok += 1
        except ValueError:
            pass
    return ok == len(cells) and ok > 0


def _read_cells(lines: list[str], hdr_i: int, headers: list[str], delim: str,
                src: str) -> np.ndarray:
    """The data rows as an array of cell text (rows x columns).  Raises on a row with
    fewer fields than the header, or with more that are not all empty."""
    body = "\n".join(lines[hdr_i:]) + "\n"
    width = _field_count_check(body, hdr_i, headers, delim, src)
    # as many names as the longest row has fields: pandas would otherwise take a long
    # first row's extra field as the index and shift every value by one column
    names = headers + [f"\x00beyond {k + 1}" for k in range(len(headers), width)]
    try:
        kw = dict(sep=r"\s+") if delim == "whitespace" else dict(sep=delim, skipinitialspace=True)
        df = pd.read_csv(io.StringIO(body), dtype=str, keep_default_na=False, na_filter=False,
                         skip_blank_lines=False, header=0, engine="c", names=names,
                         index_col=False, quoting=csv.QUOTE_MINIMAL, **kw)
    except pd.errors.ParserError as err:
        m = re.search(r"Expected (\d+) fields in line (\d+), saw (\d+)", str(err))
        if m:
            line = int(m.group(2)) + hdr_i
            raise InputError(f"row {line}: has {m.group(3)} fields, the header has "
                             f"{m.group(1)}; fix or delete the row (or check the delimiter)",
                             source=src)
        raise InputError(f"cannot parse as CSV: {str(err).strip().splitlines()[-1]}", source=src)
    except (pd.errors.EmptyDataError, UnicodeError) as err:
        raise InputError(f"cannot parse as CSV: {err}", source=src)
    return df.fillna("").to_numpy(dtype=object)[:, :len(headers)]


def _field_count_check(body: str, hdr_i: int, headers: list[str], delim: str, src: str) -> int:
    """Every non-empty row must have a field for each header up to the last named one
    (a header's trailing delimiter makes an unnamed last column that rows may omit);
    fields beyond the header must be empty (a trailing delimiter on the data rows).
    Returns the largest number of fields in a line (header included)."""
    if delim != "whitespace" and '"' not in body and {
            line.count(delim) for line in body.split("\n") if line} <= {len(headers) - 1}:
        return len(headers)               # no quoting and every line as wide as the header
    if delim == "whitespace":
        records = (line.split() for line in body.split("\n")[:-1])
    else:
        records = csv.reader(io.StringIO(body), delimiter=delim, skipinitialspace=True)
    named = max((i + 1 for i, h in enumerate(headers) if not h.startswith("\x00unnamed")),
                default=len(headers))
    width = len(headers)
    short: list[tuple[int, int]] = []
    long: list[tuple[int, int]] = []
    for i, fields in enumerate(records):
        k = len(fields)
        width = max(width, k)
        if i == 0 or not any(f.strip() for f in fields):
            continue                      # the header; an empty row (dropped later)
        if k < named:
            short.append((hdr_i + 1 + i, k))
        elif k > len(headers) and any(f.strip() for f in fields[len(headers):]):
            long.append((hdr_i + 1 + i, k))
    problems = []
    header = f"the header has {len(headers)}" + (f" ({named} named)" if named < len(headers)
                                                 else "")
    for bad, what in ((short, "fewer"), (long, "more")):
        if len(bad) == 1:
            problems.append(f"row {bad[0][0]}: has {bad[0][1]} fields, {header}; fix or delete "
                            f"the row (or check the delimiter)")
        elif bad:
            problems.append(f"{rows_text([r for r, _ in bad])}: {what} fields than the header "
                            f"(e.g. row {bad[0][0]}: {bad[0][1]} fields, {header}); fix or "
                            f"delete the rows (or check the delimiter)")
    if problems:
        raise InputError(problems=problems, source=src)
    return width


def _keep_rows(cells: np.ndarray, headers: list[str], unnamed: list[int], hdr_line: int,
               comment_at: set[int], skip_empty_rows: bool, src: str) -> _Table:
    """Drop the empty rows (counted, unless they were comment lines) and check that
    the unnamed columns hold nothing.  Row i of ``cells`` is line ``hdr_line + 1 + i``
    (pandas with names= and header=0 consumes the header line)."""
    n_rows = len(cells)
    rownum = hdr_line + 1 + np.arange(n_rows)
    stripped = np.vectorize(lambda c: str(c).strip(), otypes=[object])(cells) if n_rows else cells
    empty_row = (stripped == "").all(axis=1) if n_rows else np.zeros(0, bool)
    if comment_at and n_rows:
        # blanked comment lines are dropped but not counted as 'empty rows'
        is_comment = np.isin(rownum, np.asarray(sorted(comment_at), dtype=int))
    else:
        is_comment = np.zeros(n_rows, bool)
    empty_rows = rownum[empty_row & ~is_comment]
    if empty_rows.size and not skip_empty_rows:
        raise InputError(f"{rows_text(empty_rows)} are empty; delete them or set "
                         f"skip_empty_rows: true in the column map", source=src)
    keep = ~empty_row
    if keep.sum() == 0:
        raise InputError(f"the file has a header (line {hdr_line}) but no data rows"
                         + (f" ({int(empty_row.sum())} empty rows)" if empty_row.any() else ""),
                         source=src)
    rownum = rownum[keep]
    problems = []
    for i in unnamed:            # e.g. a trailing delimiter on every line: fine if empty
        filled = np.flatnonzero(stripped[keep, i] != "")
        if filled.size:
            problems.append(f"line {hdr_line}: column {i + 1} has no header but holds data "
                            f"({rows_text(rownum[filled])}); name it in the header")
    if problems:
        raise InputError(problems=problems, source=src)
    return _Table(headers=[h for i, h in enumerate(headers) if i not in unnamed],
                  cells={h: stripped[keep, i] for i, h in enumerate(headers) if i not in unnamed},
                  rownum=rownum, n_rows=int(n_rows), empty_rows=empty_rows,
                  comment_lines=len(comment_at))


# ---------------------------------------------------------------------------
# headers -> contract columns
# ---------------------------------------------------------------------------

def _find_columns(cmap: dict, headers: list[str], path: Path) -> _Columns:
    """The contract columns among the headers; x_m, y_m win over lat_deg, lon_deg."""
    used = _match_columns(cmap, headers, str(path))
    pos = _position_kind(used, headers, path)
    warnings = []
    if pos == "xy" and ("lat_deg" in used or "lon_deg" in used):
        for c in ("lat_deg", "lon_deg"):
            used.pop(c, None)
        warnings.append("both x_m/y_m and lat_deg/lon_deg present: used x_m, y_m")
    return _Columns(used=used, position=pos, n_key="rps" if "rps" in used else "rpm",
                    warnings=warnings)


def _match_columns(cmap: dict, headers: list[str], src: str) -> dict[str, dict]:
    """Canonical column -> its column-map entry resolved to a header (a column the
    map does not name is looked up under its canonical name)."""
    problems = []
    used: dict[str, dict] = {}
    for canon in CANONICAL:
        entry = cmap["columns"].get(canon)
        name = canon if entry is None else entry["column"]
        hits = _find_column(name, headers)
        if len(hits) > 1:
            cols = " and ".join(repr(h) for h in hits)
            problems.append(f"{canon}: the headers {cols} are ambiguous, the same column after "
                            f"ignoring case and blanks; rename or delete one, or name the one "
                            f"to use in a column map ({canon}: {{column: {hits[0]!r}}})")
        elif entry is not None:
            if not hits:
                where = cmap.get("source") or "column map"
                problems.append(f"{canon}: column {entry['column']!r} (from {where}) is not in "
                                f"the file{did_you_mean(entry['column'], headers)}; found: "
                                f"{', '.join(headers)}")
                continue
            used[canon] = dict(entry, column=hits[0])
        elif hits:
            used[canon] = {"column": hits[0], "unit": CANONICAL[canon][1], "sign": 1,
                           "offset": 0.0, **({"frame": "from"} if canon in FRAMES else {})}
    if problems:
        raise InputError(problems=problems, source=src)
    return used


def _find_column(name: str, headers: list[str]) -> list[str]:
    """The header ``name`` matches: itself, else the headers equal to it ignoring case
    and blanks (more than one: ambiguous)."""
    if name in headers:
        return [name]
    key = re.sub(r"\s+", " ", name).strip().lower()
    return [h for h in headers if re.sub(r"\s+", " ", h).strip().lower() == key]


def _position_kind(used: dict, headers: list[str], path: Path) -> str:
    """``'xy'`` or ``'latlon'``.  Raises naming every missing required column, with a
    hint at the headers that may be them."""
    missing = [c for c in REQUIRED if c not in used]
    hint_for = list(missing)
    if "x_m" in used and "y_m" in used:
        pos = "xy"
    elif "lat_deg" in used and "lon_deg" in used:
        pos = "latlon"
    else:
        pos = None
        if any(c in used for c in ("lat_deg", "lon_deg")) and not any(
                c in used for c in ("x_m", "y_m")):
            pair = [c for c in ("lat_deg", "lon_deg") if c not in used]
            missing += pair
        elif any(c in used for c in ("x_m", "y_m")):
            pair = [c for c in ("x_m", "y_m") if c not in used]
            missing += pair
        else:
            pair = ["x_m", "y_m"]
            missing.append("x_m, y_m (or lat_deg, lon_deg)")
        hint_for += pair
    if "rps" not in used and "rpm" not in used:
        missing.append("rpm (or rps)")
        hint_for.append("rpm")
    if missing:
        raise InputError(
            f"missing required column(s): {', '.join(missing)}; found: {', '.join(headers)}. "
            f"Rename the headers to the canonical names or map them in a column map "
            f"(--columns FILE or a sidecar {path.stem}.columns.yaml){_hint(hint_for, headers)}",
            source=str(path))
    return pos


_HINTS = {
    "time_s": ("time", "t ", "t[", "sec", "utc", "stamp"),
    "x_m": ("north", "x_", "x ", "x[", "pos_x", "northing"),
    "y_m": ("east", "y_", "y ", "y[", "pos_y", "easting"),
    "lat_deg": ("lat",), "lon_deg": ("lon", "lng"),
    "heading_deg": ("head", "hdg", "psi", "yaw", "gyro"),
    "rudder_deg": ("rud", "delta"),
    "rpm": ("rpm", "rev", "prop", "shaft", "n_", "rps"),
}


def _hint(missing: list[str], headers: list[str]) -> str:
    out = []
    used = set()
    for canon in missing:
        for h in headers:
            low = h.lower() + " "
            if h not in used and any(k in low for k in _HINTS.get(canon, ())):
                out.append(f"{canon}: {{column: {h!r}}}")
                used.add(h)
                break
    return f" (perhaps: {'; '.join(out)})" if out else ""


# ---------------------------------------------------------------------------
# cells -> numbers in contract units
# ---------------------------------------------------------------------------

def _numbers(cols: _Columns, table: _Table, decimal: str, src: str) -> tuple[dict, str | None]:
    """Canonical column -> numbers in source units, and the time origin (ISO text,
    with ``unit: datetime``).  Raises on text in a numeric column and on an empty
    cell in a required one."""
    problems: list[str] = []
    values: dict[str, np.ndarray] = {}
    time_origin = None
    for canon, entry in cols.used.items():
        col = entry["column"]
        if canon == "time_s" and entry["unit"] == "datetime":
            got = _seconds_since_first(table.cells[col], col, table.rownum, problems)
            if got is not None:
                values[canon], time_origin = got
            continue
        num = column_numbers(table.cells[col], canon, col, table.rownum, decimal, problems)
        if num is not None:
            values[canon] = num
    if problems:
        raise InputError(problems=problems, source=src)
    required = list(REQUIRED) + (["x_m", "y_m"] if cols.position == "xy" else ["lat_deg", "lon_deg"])
    for canon in required + [cols.n_key]:
        nan = np.isnan(values[canon])
        if nan.any():
            problems.append(f"{rows_text(table.rownum[nan])}: {canon} (column "
                            f"{cols.used[canon]['column']!r}) is empty or NaN in a non-empty row; "
                            f"fill it or delete the row(s)")
    if problems:
        raise InputError(problems=problems, source=src)
    return values, time_origin


def column_numbers(cells: np.ndarray, canon: str, col: str, rownum: np.ndarray, decimal: str,
                    problems: list[str]) -> np.ndarray | None:
    """One column's cells as numbers (NaN where empty); None and a problem if a cell
    holds text or an infinite value."""
    num, bad = _to_numbers(cells, decimal)
    if bad.any():
        hint = ""
        example = cells[bad][0]
        if decimal == "." and re.fullmatch(r"[-+]?\d+,\d+", str(example)):
            hint = " (decimal comma? set decimal: ',' in the column map)"
        problems.append(f"{rows_text(rownum[bad])}, column {col!r} ({canon}): "
                        f"{example!r} is not a number{hint}; fix or delete the row(s)")
        return None
    if np.isinf(num).any():
        problems.append(f"{rows_text(rownum[np.isinf(num)])}, column {col!r} ({canon}): "
                        f"infinite value; fix or delete the row(s)")
        return None
    return num


def _seconds_since_first(cells: np.ndarray, col: str, rownum: np.ndarray,
                         problems: list[str]) -> tuple[np.ndarray, str | None] | None:
    """Date/time cells -> seconds since the first one, and that one as ISO text; None
    and a problem if a cell is not a date/time."""
    ts, bad = _parse_datetime(cells)
    if bad.any():
        problems.append(f"{rows_text(rownum[bad])}, column {col!r} (time_s): "
                        f"{cells[bad][0]!r} is not a date/time; fix the cell(s)")
        return None
    if ts.isna().all():
        return np.full(len(ts), np.nan), None
    first = ts[ts.notna()].iloc[0]
    return ((ts - first).dt.total_seconds()).to_numpy(dtype=float), first.isoformat()


def _to_numbers(values: np.ndarray, decimal: str) -> tuple[np.ndarray, np.ndarray]:
    """Strings -> floats; returns (numbers, mask of non-empty cells that failed)."""
    s = pd.Series(values, dtype=object).astype(str).str.strip()
    empty = s.str.lower().isin(NA_TOKENS).to_numpy()
    if decimal == ",":
        s = s.str.replace(",", ".", regex=False)
    num = pd.to_numeric(s.where(~empty, None), errors="coerce").to_numpy(dtype=float)
    bad = np.isnan(num) & ~empty & ~s.str.lower().isin({"nan"}).to_numpy()
    return num, bad


def _parse_datetime(values: np.ndarray):
    s = pd.Series(values, dtype=object).astype(str).str.strip()
    empty = s.str.lower().isin(NA_TOKENS).to_numpy()
    try:
        ts = pd.to_datetime(s.where(~empty, None), errors="coerce", format="ISO8601")
    except (ValueError, TypeError):
        ts = pd.to_datetime(s.where(~empty, None), errors="coerce")
    bad = ts.isna().to_numpy() & ~empty
    return ts, bad


def _convert(canon: str, raw: np.ndarray, entry: dict) -> np.ndarray:
    """Source units -> contract units (deg, m/s, rps for both rpm and rps ...); time
    from ``unit: datetime`` is already in seconds."""
    if entry["unit"] == "datetime":
        return raw
    kind = CANONICAL[canon][0]
    factor = UNITS[kind][entry["unit"]]
    val = factor * entry["sign"] * (raw - entry["offset"])
    if kind == "revs" and canon == "rpm":
        val = val * 60.0          # factor gave rev/s; rpm column in contract unit rpm
    if entry.get("frame") == "to":
        val = val + 180.0
    return val


# ---------------------------------------------------------------------------
# value checks (errors)
# ---------------------------------------------------------------------------

def time_problems(t: np.ndarray, rownum: np.ndarray) -> list[str]:
    """Time must increase strictly, over at least two samples."""
    problems = []
    dt = np.diff(t)
    back = np.flatnonzero(dt < 0)
    dup = np.flatnonzero(dt == 0)
    if back.size:
        problems.append(
            f"time goes backwards at {rows_text(rownum[back + 1])} (e.g. row "
            f"{rownum[back[0] + 1]}: {t[back[0] + 1]:g} s after {t[back[0]]:g} s at row "
            f"{rownum[back[0]]}); sort the log by time or remove the out-of-order rows")
    if dup.size:
        problems.append(
            f"duplicated time at {rows_text(rownum[dup + 1])} (e.g. row {rownum[dup[0] + 1]}: "
            f"{t[dup[0] + 1]:g} s, same as row {rownum[dup[0]]}); remove the duplicate rows")
    if len(t) < 2:
        problems.append(f"only one data row (row {rownum[0]}); a trial needs at least two samples")
    return problems


#: a corrupt timestamp (:func:`corrupt_time_steps`): one interval longer than the rest of the
#: record together, or more than CORRUPT_STEP_FACTOR x the median interval (a 1-Hz log with
#: a step of 2.8 h); either way more than :data:`.checks.GAP_FACTOR` x the median, a gap
#: first.  A genuine dropout (docs/trial-logs.md, "Checks") is shorter than what was logged.
CORRUPT_STEP_FACTOR = 1e4


def corrupt_time_steps(t: np.ndarray, rownum: np.ndarray) -> list[str]:
    """One problem per forward time step that no dropout explains (:data:`CORRUPT_STEP_FACTOR`):
    a replay of such a log would integrate over the whole step (a grid of 1e7 s for a
    timestamp of 1e7 in a 900-s log)."""
    dt = np.diff(t)
    fwd = dt[dt > 0]
    if fwd.size < 2:
        return []
    med = float(np.median(fwd))
    total = float(fwd.sum())
    bad = np.flatnonzero((dt > GAP_FACTOR * med)
                         & ((dt > total - dt) | (dt > CORRUPT_STEP_FACTOR * med)))
    problems = []
    for i in bad[:3]:
        a, b = rownum[i], rownum[i + 1]
        # the odd row out: the one at the end of the log, or before a step back in time
        todo = (f"fix or delete row {b}" if i == len(dt) - 1 or dt[i + 1] < 0 else
                f"fix or delete row {a}" if i == 0 else
                "fix the timestamps there (or give the parts before and after as "
                "separate logs)")
        why = (f"longer than the rest of the record ({total - dt[i]:.4g} s)"
               if dt[i] > total - dt[i] else f"{dt[i] / med:.3g} x the median interval {med:g} s")
        problems.append(f"row {b}: time_s jumps from {t[i]:g} s (row {a}) to {t[i + 1]:g} s, a "
                        f"step of {dt[i]:.4g} s, {why}: a corrupt timestamp, not a dropout; "
                        f"{todo}")
    return problems


def _drop_empty_optional(values: dict, conv: dict, used: dict) -> list[str]:
    """An optional column empty (or NaN) in every row is absent: dropped from ``values``
    and ``conv``, with a warning naming it (its entry stays in the column map used)."""
    out = []
    for canon in [c for c in OPTIONAL if c in conv and np.isnan(conv[c]).all()]:
        del values[canon], conv[canon]
        out.append(f"{canon} (column {used[canon]['column']!r}) is empty in every row: "
                   f"treated as not logged")
    return out


#: the largest magnitude a value in contract units can have (:func:`_range_problems`):
#: positions within 1e8 m (2.5 x round the Earth) of the origin, anything else within 1e6
#: (deg, m/s, rev/min, deg/s); beyond it a value is as corrupt as an infinite one, and
#: overflows the checks and the replay
ABSURD_LENGTH_M = 1e8
ABSURD_VALUE = 1e6


def _absurd_values(conv: dict, used: dict, rownum: np.ndarray) -> list[str]:
    problems = []
    for canon, v in conv.items():
        kind, unit, _ = CANONICAL[canon]
        if kind == "time":
            continue
        limit = ABSURD_LENGTH_M if kind == "length" else ABSURD_VALUE
        bad = np.abs(v) > limit
        if bad.any():
            problems.append(f"{rows_text(rownum[bad])}, column {used[canon]['column']!r} "
                            f"({canon}): {v[bad][0]:g} {unit} is beyond ±{limit:g} {unit}, no "
                            f"value a log can hold; fix or delete the row(s)")
    return problems


def _range_problems(conv: dict, cols: _Columns, rownum: np.ndarray) -> list[str]:
    """Values beyond any physical magnitude (:func:`_absurd_values`), latitude within ±90,
    longitude within ±180, rudder angle within ±90 deg, depth above 0, no 'no fix' 0, 0."""
    used = cols.used
    problems = _absurd_values(conv, used, rownum)
    if problems:
        return problems
    if cols.position == "latlon":
        lat, lon = conv["lat_deg"], conv["lon_deg"]
        bad = np.abs(lat) > 90
        if bad.any():
            problems.append(f"{rows_text(rownum[bad])}: latitude {lat[bad][0]:g} deg "
                            f"(column {used['lat_deg']['column']!r}) is outside ±90; check the "
                            f"unit, the lat/lon order and the row(s)")
        bad = np.abs(lon) > 180
        if bad.any():
            problems.append(f"{rows_text(rownum[bad])}: longitude {lon[bad][0]:g} deg "
                            f"(column {used['lon_deg']['column']!r}) is outside ±180; check the "
                            f"unit and the row(s)")
        problems += _no_fix_rows(lat, lon, used, rownum)
    if "depth_m" in conv:
        d = conv["depth_m"]
        bad = d <= 0
        if bad.any():
            problems.append(f"{rows_text(rownum[bad])}: water depth {d[bad][0]:g} m (column "
                            f"{used['depth_m']['column']!r}, depth_m) is not above 0; a depth "
                            f"is measured down from the surface to the seabed: check its sign "
                            f"and unit in the column map, or fix or delete the row(s)")
    rud = conv["rudder_deg"]
    bad = np.abs(rud) > 90
    if bad.any():
        problems.append(f"{rows_text(rownum[bad])}: rudder angle {rud[bad][0]:g} deg (column "
                        f"{used['rudder_deg']['column']!r}) is beyond ±90 deg, which no rudder "
                        f"reaches; check its unit (rad? tenths of a degree?), sign and offset in "
                        f"the column map")
    return problems


def _no_fix_rows(lat: np.ndarray, lon: np.ndarray, used: dict, rownum: np.ndarray) -> list[str]:
    """Rows at exactly 0, 0: what a GNSS receiver writes without a fix, not a position (unless
    the whole track lies within 0.01 deg of it); a jump of thousands of km otherwise."""
    zero = (lat == 0) & (lon == 0)
    if not zero.any():
        return []
    cols = f"columns {used['lat_deg']['column']!r}, {used['lon_deg']['column']!r}"
    if zero.all():
        return [f"lat_deg, lon_deg ({cols}) are 0, 0 in every row: the 'no fix' placeholder of "
                f"a GNSS receiver, not a position; give the log with its fixes (or x_m, y_m)"]
    if np.all(np.abs(lat[~zero]) < 0.01) and np.all(np.abs(lon[~zero]) < 0.01):
        return []
    return [f"{rows_text(rownum[zero])}: lat_deg, lon_deg ({cols}) are 0, 0, the 'no fix' "
            f"placeholder of a GNSS receiver, not a position; delete the row(s)"]


#: a declared ``trial.depth_m`` outside the logged depths by more than this fraction
#: contradicts them (:func:`declared_depth_problem`): an echo sounder reads within a few %
DEPTH_TOLERANCE = 0.1


def declared_depth_problem(cmap: dict, logged, used: dict) -> str | None:
    """The error for a sidecar's ``trial.depth_m`` that contradicts a logged ``depth_m``
    column (outside its range by more than :data:`DEPTH_TOLERANCE`), or None: the replay
    would run in the declared depth while the log says another."""
    declared = (cmap.get("trial") or {}).get("depth_m")
    if declared is None or logged is None or not np.isfinite(logged).any():
        return None
    lo, hi = float(np.nanmin(logged)), float(np.nanmax(logged))
    if (1 - DEPTH_TOLERANCE) * lo <= declared <= (1 + DEPTH_TOLERANCE) * hi:
        return None
    where = ", ".join(cmap.get("declared_sources") or []) or "the column map"
    span = f"{lo:g} m" if lo == hi else f"{lo:g} to {hi:g} m"
    return (f"trial.depth_m: {declared:g} m (declared in {where}) contradicts the logged "
            f"depth_m column {used['depth_m']['column']!r} ({span}); declare the depth the "
            f"log measured, or leave trial.depth_m out")


def frozen_position_problem(x: np.ndarray, y: np.ndarray, psi: np.ndarray, channels: dict,
                            used: dict, pos: str) -> str | None:
    """The error for a position that is the same in every row while the log shows the ship
    under way (a logged speed of :data:`REST_SPEED_MPS` or more, or the heading turning
    through 10 deg or more), or None.  A ship at rest is :func:`rest_problem`'s."""
    if np.ptp(x) > 0 or np.ptp(y) > 0:
        return None
    logged = logged_speed(channels)
    turn = float(np.degrees(np.ptp(psi)))
    if logged is not None and logged[1] >= REST_SPEED_MPS:
        why = f"{logged[0]} logs {logged[1]:.3g} m/s"
    elif turn >= 10.0:
        why = f"the heading turns through {turn:.3g} deg"
    else:
        return None
    a, b = ("x_m", "y_m") if pos == "xy" else ("lat_deg", "lon_deg")
    return (f"{a}, {b} (columns {used[a]['column']!r}, {used[b]['column']!r}) hold the same "
            f"position in every row while {why}: a frozen GNSS fix, from which nothing can be "
            f"fitted; give the log with live positions (or map the position columns that "
            f"change)")


#: a log at rest (:func:`rest_problem`): over-ground speeds below REST_SPEED_MPS and every
#: position within max(REST_DISTANCE_M, REST_NOISE_FACTOR x the position noise) of the median
#: position.  A manoeuvre moves far more: the slowest bundled or FRT-DS-ESSO log (a 3 m model
#: berthing) peaks at 0.13 m/s and goes 7.4 m from its median position, full-scale trials
#: hundreds of metres; 6 sigma is beyond the widest excursion of a million noisy fixes at rest
#: (about 5.3 sigma).
REST_SPEED_MPS = 0.05
REST_DISTANCE_M = 0.5
REST_NOISE_FACTOR = 6.0


def position_noise(x: np.ndarray, y: np.ndarray) -> float:
    """The scatter [m] of the fixes (1 sigma per axis): :func:`.checks.noise_sigma` of the
    fresh ones (repeated stale fixes left out), whose second differences a ship's own
    motion barely changes.  0 with too few fresh fixes to tell."""
    fresh = np.r_[True, (np.diff(x) != 0) | (np.diff(y) != 0)]
    sig = np.hypot(noise_sigma(x[fresh]), noise_sigma(y[fresh])) / np.sqrt(2.0)
    return float(sig) if np.isfinite(sig) else 0.0


def rest_problem(t: np.ndarray, x: np.ndarray, y: np.ndarray, channels: dict) -> str | None:
    """The error for a log of a ship that does not move, or None.

    At rest: every logged over-ground speed (``sog_mps``, the speed of ``u_mps`` and
    ``v_mps``) below :data:`REST_SPEED_MPS` and every position within max(
    :data:`REST_DISTANCE_M`, :data:`REST_NOISE_FACTOR` x :func:`position_noise`) of the
    median position.  Nothing in such a log tells a coefficient apart (a fit says no
    coefficient is sensitive, a replay from rest diverges at once)."""
    d = np.hypot(x - np.median(x), y - np.median(y))
    reach = float(np.max(d))
    noise = position_noise(x, y)
    if reach > max(REST_DISTANCE_M, REST_NOISE_FACTOR * noise):
        return None
    speeds = []
    if "sog" in channels:
        speeds.append(np.abs(channels["sog"]))
    if "u" in channels:
        speeds.append(np.hypot(channels["u"], channels.get("v", 0.0)))
    speeds = np.concatenate(speeds) if speeds else np.zeros(0)
    speeds = speeds[~np.isnan(speeds)]
    top = float(speeds.max()) if speeds.size else None
    if top is not None and top >= REST_SPEED_MPS:
        return None
    logged = ("no speed logged" if top is None else
              f"logged speed at most {top:.3g} m/s")
    noise_text = f", position noise {noise:.2g} m" if noise > 0 else ""
    return (f"the ship does not move: every position lies within {reach:.3g} m of the median "
            f"position over {float(t[-1] - t[0]):g} s ({logged}{noise_text}), a ship at rest; "
            f"give the log of a manoeuvre (a turn, a zigzag, a stopping test ...), in which "
            f"the ship moves")


#: time in the wrong unit (:func:`time_unit_problem`), by what a ship's log can be: sampled
#: every FINE_DT_S (1 ms) or more (manoeuvring logs every 0.01 to 10 s, docs/trial-logs.md,
#: "Checks"), its track no faster than TRACK_SPEED_MAX_MPS (100 m/s, 190 kn; the fastest
#: ships make 40 to 50 kn), and with intervals of COARSE_DT_S (100 s) or more not crawling
#: along at LOGGED_SPEED_RATIO (30) x less than its logged speed (or, none logged, below
#: REST_SPEED_MPS).  A unit is suggested when it makes the log plausible: intervals of 0.01
#: to 100 s, a speed of REST_SPEED_MPS to SHIP_SPEED_MAX_MPS (30 m/s), within a factor
#: SPEED_RATIO_LIMIT (3) of the logged speed.
FINE_DT_S = 1e-3
TRACK_SPEED_MAX_MPS = 100.0
SHIP_SPEED_MAX_MPS = 30.0
LOGGED_SPEED_RATIO = 30.0
_TIME_UNIT_NAMES = {"ms": "milliseconds", "s": "seconds", "min": "minutes", "h": "hours",
                    "d": "days"}


def track_speed(t: np.ndarray, x: np.ndarray, y: np.ndarray) -> float:
    """The median over-ground speed [m/s] along the track: chords over windows of ~5 s (at
    most a tenth of the log), which position noise barely lengthens."""
    dtm = float(np.median(np.diff(t)))
    h = int(max(1, min(5.0 / dtm, (len(t) - 1) // 10)))
    chord = np.hypot(x[h:] - x[:-h], y[h:] - y[:-h])
    return float(np.median(chord / (t[h:] - t[:-h])))


def logged_speed(channels: dict) -> tuple[str, float] | None:
    """The first logged speed of ``sog_mps``, ``u_mps`` (with ``v_mps``), ``stw_mps`` and its
    median [m/s], or None."""
    for key, canon in (("sog", "sog_mps"), ("u", "u_mps"), ("stw", "stw_mps")):
        if key in channels:
            v = (np.hypot(channels["u"], channels.get("v", 0.0)) if key == "u"
                 else np.abs(channels[key]))
            v = v[np.isfinite(v)]
            if v.size:
                return canon, float(np.median(v))
    return None


def time_unit_problem(t: np.ndarray, x: np.ndarray, y: np.ndarray, channels: dict,
                      entry: dict) -> str | None:
    """The error for a time column in another unit than declared (``entry``, its column-map
    entry), by the limits above, or None.  Hours, days (a spreadsheet's day serial numbers)
    or milliseconds read as seconds make a log no ship writes: the model then diverges at
    once, or a fit of nothing "succeeds"."""
    unit = entry["unit"]
    if unit == "datetime" or len(t) < 3:
        return None
    med = float(np.median(np.diff(t)))
    speed = track_speed(t, x, y)
    logged = logged_speed(channels)
    if logged is not None and logged[1] < REST_SPEED_MPS:
        logged = None
    slow = (speed * LOGGED_SPEED_RATIO <= logged[1] if logged else speed < REST_SPEED_MPS)
    if not (med < FINE_DT_S or speed > TRACK_SPEED_MAX_MPS or (med >= COARSE_DT_S and slow)):
        return None
    fits = []
    for u, factor in UNITS["time"].items():
        k = factor / UNITS["time"][unit]         # true seconds per second as read
        if u in (unit, "datetime") or not (0.01 <= med * k < COARSE_DT_S
                                           and REST_SPEED_MPS <= speed / k <= SHIP_SPEED_MAX_MPS):
            continue
        off = abs(np.log(speed / k / logged[1])) if logged else 0.0
        if off <= np.log(SPEED_RATIO_LIMIT):
            fits.append((off, u, med * k, speed / k))
    fits.sort(key=lambda f: f[0])
    vs = f" while {logged[0]} logs {logged[1]:.3g} m/s" if logged else ""
    head = (f"time_s (column {entry['column']!r}, unit {unit}): the median interval between "
            f"samples is {med:.3g} s and the track runs at {speed:.3g} m/s{vs}, which is no "
            f"ship's log (sampled every 0.01 to 10 s, at most ~{SHIP_SPEED_MAX_MPS:g} m/s)")
    if not fits:
        return (f"{head}; check the unit of the time column (a column map takes unit: "
                f"{', '.join(u for u in UNITS['time'] if u != 'datetime')}) and of x_m, y_m")
    raw0 = float(t[0]) / UNITS["time"][unit]
    looks = " or ".join(f"{_TIME_UNIT_NAMES[u]} ({dt:.3g}-s intervals, {v:.3g} m/s)"
                        for _, u, dt, v in fits)
    excel = (" (a spreadsheet's day serial numbers?)"
             if any(f[1] == "d" for f in fits) and 2e4 <= raw0 <= 1e5 else "")
    best = fits[0][1]
    return (f"{head}: it looks like {looks}{excel}; set unit: {best} in the column map "
            f"(time_s: {{column: {entry['column']!r}, unit: {best}}})"
            + (" or convert the column to seconds" if best != "s" else ""))


# ---------------------------------------------------------------------------
# the SI channels and the metadata
# ---------------------------------------------------------------------------

def _position(conv: dict, pos: str, rownum: np.ndarray):
    """North, east [m] and the origin: lat/lon go to the local tangent plane (NED)
    at the first fix."""
    if pos != "latlon":
        return conv["x_m"], conv["y_m"], None
    lat, lon = conv["lat_deg"], conv["lon_deg"]
    x, y, _ = geodetic_to_ned(lat, lon, 0.0, lat[0], lon[0], 0.0)
    origin = {"lat_deg": float(lat[0]), "lon_deg": float(lon[0]), "h_m": 0.0,
              "row": int(rownum[0])}
    return x, y, origin


def _optional_channels(conv: dict) -> tuple[dict, dict]:
    """The optional channels present, in SI (:attr:`Trial.channels`), and the number
    of samples each misses."""
    channels: dict[str, np.ndarray] = {}
    missing_values: dict[str, int] = {}
    for canon in OPTIONAL:
        if canon not in conv:
            continue
        si = contract_to_si(canon, conv[canon])
        channels[CHANNEL_KEY[canon]] = si
        k = int(np.isnan(si).sum())
        if k:
            missing_values[canon] = k
    return channels, missing_values


def _extra_columns(table: _Table, used: dict, decimal: str) -> tuple[dict, list[str]]:
    """The columns no contract column uses: as numbers where they parse, else as text."""
    mapped_cols = {e["column"] for e in used.values()}
    ignored = [h for h in table.headers if h not in mapped_cols]
    extra = {}
    for h in ignored:
        num, bad = _to_numbers(table.cells[h], decimal)
        extra[h] = table.cells[h].astype(str) if bad.any() else num
    return extra, ignored


def _misnamed(ignored: list[str], used: dict) -> list[str]:
    """A warning for each column no contract column uses whose name is a contract
    column's without its unit (``sog`` for ``sog_mps``): likely meant as that column
    (docs/trial-logs.md, "The contract").  Other such columns are only listed
    (``meta['ignored_columns']``): shipman's own ``trial.csv`` carries ``roll_deg``."""
    stems = {c.rsplit("_", 1)[0]: c for c in CANONICAL if "_" in c and c not in used}
    out = []
    for h in ignored:
        canon = stems.get(re.sub(r"\s+", "_", h.strip().lower()))
        if canon:
            out.append(f"column {h!r} is kept but not used: perhaps {canon}? rename it or "
                       f"map it in a column map")
    return out


def _meta(path: Path, table: _Table, cols: _Columns, cmap: dict, t: np.ndarray, found: dict,
          channels: dict, missing_values: dict, ignored: list, warnings: list) -> dict:
    """``Trial.meta`` (keys in the module docstring) but for ``origin`` and ``time_origin``."""
    dt = np.diff(t)
    med_dt = float(np.median(dt))
    column_map_used = {c: dict(e) for c, e in cols.used.items()}
    if cols.both_n:
        column_map_used["rpm"]["note"] = "cross-checked only; rps used"
    meta = {
        "source": str(path),
        "name": path.stem,
        "n_rows": int(table.n_rows),
        "n_samples": int(len(t)),
        "empty_rows_dropped": int(len(table.empty_rows)),
        "empty_rows": _ranges(table.empty_rows),
        "comment_lines": int(table.comment_lines),
        "t_start_s": float(t[0]), "t_end_s": float(t[-1]), "duration_s": float(t[-1] - t[0]),
        "dt_median_s": med_dt, "dt_min_s": float(dt.min()), "dt_max_s": float(dt.max()),
        "sample_rate_hz": float(1.0 / med_dt),
        "gaps": found["gaps"],
        "position_source": cols.position,
        "position_jumps": found["position_jumps"],
        "repeated_position_samples": int(found["repeated_position_samples"]),
        "heading_jumps": found["heading_jumps"],
        "channels": sorted(channels),
        "missing_values": missing_values,
        "column_map": column_map_used,
        "column_map_source": cmap.get("source"),
        "options": {k: v for k, v in cmap["options"].items()},
        "ignored_columns": ignored,
        "declared": copy.deepcopy(cmap.get("trial") or {}),
        "declared_sources": list(cmap.get("declared_sources", [])),
        "warnings": warnings,
    }
    if cmap.get("notes"):
        meta["column_map_notes"] = cmap["notes"]
    return meta


def _ranges(rows) -> list[list[int]]:
    """Row numbers -> ``[[first, last], ...]`` runs of consecutive rows."""
    out: list[list[int]] = []
    for r in rows:
        if out and r == out[-1][1] + 1:
            out[-1][1] = int(r)
        else:
            out.append([int(r), int(r)])
    return out
