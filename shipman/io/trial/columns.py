"""Column maps: how a log that does not follow the contract maps onto it.

Column map (YAML)
-----------------
Given with ``read_trial(path, columns=FILE_OR_DICT)`` (``--columns FILE``), or
found beside the log as a sidecar ``<stem>.columns.yaml`` / ``<stem>.yaml``
(``.yml`` too).  An explicit map wins over the sidecar for columns and options;
the sidecar's ``trial:`` block still applies (per key, the explicit map's
``trial:`` block wins).  Example::

    delimiter: ","            # one character, or "tab" / "whitespace"; default ","
    decimal: "."              # "." or "," (not together with delimiter ",")
    encoding: utf-8           # any Python text encoding; default utf-8 (BOM accepted)
    skip_rows: 0              # preamble lines before the header line
    comment: "#"              # lines starting with this are ignored
    skip_empty_rows: true     # all-empty rows are dropped and counted (false: error)
    notes: free text
    # one entry per canonical column: a header string, or a mapping
    time_s: "t [s]"
    heading_deg: {column: "psi_hat [rad]", unit: rad}
    rudder_deg:  {column: "delta [rad]", unit: rad, sign: -1}   # source positive = port
    rps:         {column: "n_prop [rps]"}
    wind_from_deg: {column: "wind dir", unit: rad, frame: to}   # source gives 'towards'
    trial:                    # declarations: what is known about the run
      ship: ships/esso_osaka_model.yaml
      manoeuvre: turning circle, 35 deg starboard      # or a mapping
      depth_m: 1.2
      environment:
        current: {speed_mps: 0.1, set_deg: 45}         # set = towards
        wind: {speed_mps: 1.5, from_deg: 270}          # from
        waves: {height_m: 0.05, period_s: 1.2, from_deg: 30}   # from; the grammar of
                                                        # shipman.environment.waves
      date: 2020-10-14
      location: Inukai pond
      notes: free text

The canonical entries may also be grouped under a ``columns:`` key.  Each entry:

``column``
    the source header (required; matched exactly after stripping blanks, then
    case-insensitively).
``unit``
    source unit (default: the contract unit).  time: ``s, ms, min, h, d,
    datetime`` (ISO timestamps, time then counts from the first sample; ``d``: days,
    e.g. spreadsheet day serial numbers); length:
    ``m, km, cm, ft``; angles: ``deg, rad``; speeds: ``m/s, kn, km/h, cm/s``;
    propeller: ``rps, rpm`` (for either ``rps`` or ``rpm``); yaw rate: ``deg/s,
    rad/s, deg/min``.  Synonyms such as ``degrees``, ``knots``, ``rev/s`` are
    accepted.
``sign``
    ``1`` or ``-1``.  ``offset`` (source units): the source reading that means
    zero.  The value is ``unit(sign * (raw - offset))``.
``frame``
    only for ``wind_from_deg`` and ``wind_rel_deg``: ``from`` (default) or
    ``to`` (the source gives the direction the wind blows towards; 180° is added).
``note``
    free text (kept in ``meta['column_map']``).

A column that is not mapped is looked up under its canonical name.  Every
problem in a map (unknown key, bad unit, bad sign, wrong type) is reported with
its key path, all at once.  Declarations are copied to ``meta['declared']``
exactly as declared; nothing undeclared is ever filled in.
"""

from __future__ import annotations

import codecs
import datetime
from pathlib import Path
from typing import Any, Mapping

from ...errors import InputError
from ...validation import (check_bool, check_keys, check_number, did_you_mean, is_number,
                           unknown_key, yaml11_note)
from ..yamlfile import load_yaml
from .contract import CANONICAL, FRAMES, UNITS, norm_unit

__all__ = ["validate_column_map", "load_column_map", "find_sidecar", "resolve_column_map"]

OPTION_DEFAULTS = {"delimiter": ",", "decimal": ".", "encoding": "utf-8", "skip_rows": 0,
                    "comment": None, "skip_empty_rows": True}
_TOP_KEYS = set(OPTION_DEFAULTS) | {"columns", "trial", "notes", "description"}
_ENTRY_KEYS = ("column", "unit", "sign", "offset", "frame", "note")
_TRIAL_KEYS = ("ship", "manoeuvre", "depth_m", "environment", "date", "location", "notes")
_ENV_KEYS = {"current": {"speed_mps": "speed", "set_deg": "direction"},
             "wind": {"speed_mps": "speed", "from_deg": "direction"}}
#: what ``trial.environment`` may declare (waves by their own grammar: _validate_waves)
_ENV_NAMES = (*_ENV_KEYS, "waves")


def _validate_entry(canon: str, entry, path: str, problems: list[str]) -> dict | None:
    """One canonical column's entry (a header, or {column, unit, sign, offset, frame,
    note}) normalised; None if it is not even a mapping."""
    kind, contract_unit, _ = CANONICAL[canon]
    if isinstance(entry, str):
        entry = {"column": entry}
    if not isinstance(entry, Mapping):
        problems.append(f"{path}: expected a header string or a mapping "
                        f"{{column: ..., unit: ...}}, got {type(entry).__name__} {entry!r}")
        return None
    out = {"column": None, "unit": contract_unit, "sign": 1, "offset": 0.0}
    check_keys(entry, _ENTRY_KEYS, path, problems, quote=False)
    col = entry.get("column")
    if not isinstance(col, (str, int)) or isinstance(col, bool) or str(col).strip() == "":
        problems.append(f"{path}.column: missing or not a header string (the source column name)")
    else:
        out["column"] = str(col).strip()
    if "unit" in entry:
        unit = entry["unit"]
        if not isinstance(unit, str):
            problems.append(f"{path}.unit: expected a unit name, got {unit!r}")
        else:
            nu = norm_unit(unit)
            if nu not in UNITS[kind] or (nu == "datetime" and canon != "time_s"):
                allowed = [u for u in UNITS[kind] if canon == "time_s" or u != "datetime"]
                art = "an" if kind[0] in "aeiou" else "a"
                problems.append(f"{path}.unit: {unit!r} is not {art} {kind} unit for {canon} "
                                f"(use one of: {', '.join(allowed)})")
            else:
                out["unit"] = nu
    if "sign" in entry:
        s = entry["sign"]
        if s not in (1, -1) or isinstance(s, bool):
            problems.append(f"{path}.sign: must be 1 or -1, got {s!r}")
        else:
            out["sign"] = int(s)
    if "offset" in entry:
        o = entry["offset"]
        if not is_number(o, finite=True):
            problems.append(f"{path}.offset: expected a finite number (in source units), got "
                            f"{o!r}{yaml11_note(o, 'number')}")
        else:
            out["offset"] = float(o)
    if "frame" in entry:
        fr = entry["frame"]
        if canon not in FRAMES:
            problems.append(f"{path}.frame: not applicable to {canon} (only "
                            f"{', '.join(FRAMES)} take frame: from|to; use sign/offset or map "
                            f"another column for other conversions)")
        elif fr not in FRAMES[canon]:
            problems.append(f"{path}.frame: {fr!r} is not one of {', '.join(FRAMES[canon])}")
        else:
            out["frame"] = fr
    elif canon in FRAMES:
        out["frame"] = "from"
    if "note" in entry:
        out["note"] = str(entry["note"])
    if out["unit"] == "datetime" and (out["sign"] != 1 or out["offset"] != 0.0):
        problems.append(f"{path}: sign/offset cannot be used with unit: datetime")
    return out


def _validate_trial_block(block, problems: list[str]) -> dict:
    """The ``trial:`` block: declarations about the run, copied as declared."""
    if block is None:
        return {}
    if not isinstance(block, Mapping):
        problems.append("trial: expected a mapping (ship:, manoeuvre:, depth_m:, environment:)")
        return {}
    out: dict = {}
    for key, value in block.items():
        path = f"trial.{key}"
        if key not in _TRIAL_KEYS:
            problems.append(unknown_key(path, key, _TRIAL_KEYS))
        elif key in ("ship", "date", "location", "notes"):
            if isinstance(value, (datetime.date, datetime.datetime)):
                out[key] = value.isoformat()      # YAML reads an unquoted 2024-05-01 as a date
            elif not isinstance(value, (str, int, float)) or isinstance(value, bool):
                problems.append(f"{path}: expected text, got {type(value).__name__}")
            else:
                out[key] = str(value)
        elif key == "manoeuvre":
            if isinstance(value, str):
                out[key] = value
            elif isinstance(value, Mapping):
                bad = [k for k, v in value.items()
                       if not isinstance(v, (str, int, float, bool)) and v is not None]
                for k in bad:
                    problems.append(f"{path}.{k}: expected a scalar")
                out[key] = {str(k): v for k, v in value.items()}
            else:
                problems.append(f"{path}: expected text or a mapping (type:, rudder_deg:, ...)")
        elif key == "depth_m":
            v = check_number(path, value, problems, lo=0.0, lo_open=True)
            if v is not None:
                out[key] = v
        elif key == "environment":
            if not isinstance(value, Mapping):
                problems.append(f"{path}: expected a mapping (current:, wind:, waves:)")
                continue
            out[key] = _validate_environment(value, path, problems)
    return out


def _validate_waves(value, path: str, problems: list[str]) -> dict | None:
    """``trial.environment.waves``: checked by the one home of the waves mapping grammar,
    :func:`shipman.environment.waves.parse_waves_mapping` (regular: ``height_m`` with
    ``period_s`` or ``wavelength_m``; irregular: ``height_m`` (Hs), ``peak_period_s``,
    ``spectrum``, ``gamma``; ``method``, ``scale``), its problems named under ``path``.
    ``from_deg`` (where the waves come *from*, clockwise from north) must be declared:
    the grammar's default of 000 would fill in what the log did not say.  Returns the
    mapping as declared (a plain dict), or None when it is not valid."""
    from ...environment.waves import parse_waves_mapping
    if not isinstance(value, Mapping):
        problems.append(f"{path}: expected a mapping {{height_m, period_s, from_deg}}")
        return None
    n = len(problems)
    try:
        parse_waves_mapping(value, path)
    except InputError as err:
        problems += [p if p.startswith(path) else f"{path}: {p}" for p in err.problems]
    if "from_deg" not in value:
        problems.append(f"{path}.from_deg: missing (the direction the waves come from [deg, "
                        f"clockwise from north])")
    return dict(value) if len(problems) == n else None


def _validate_environment(value: Mapping, path: str, problems: list[str]) -> dict:
    """``trial.environment``: a declared current (speed_mps, set_deg) and wind
    (speed_mps, from_deg), both keys of each, and waves (:func:`_validate_waves`)."""
    env: dict = {}
    for ekey, evalue in value.items():
        epath = f"{path}.{ekey}"
        if ekey not in _ENV_NAMES:
            problems.append(unknown_key(epath, ekey, _ENV_NAMES))
            continue
        if ekey == "waves":
            waves = _validate_waves(evalue, epath, problems)
            if waves is not None:
                env[ekey] = waves
            continue
        if not isinstance(evalue, Mapping):
            problems.append(f"{epath}: expected a mapping "
                            f"{{{', '.join(_ENV_KEYS[ekey])}}}")
            continue
        item: dict = {}
        for k, kind in _ENV_KEYS[ekey].items():
            if k not in evalue:
                problems.append(f"{epath}.{k}: missing (declare both "
                                f"{' and '.join(_ENV_KEYS[ekey])}, or leave {ekey} out)")
                continue
            if kind == "speed":
                v = check_number(f"{epath}.{k}", evalue[k], problems, lo=0.0)
            else:
                v = check_number(f"{epath}.{k}", evalue[k], problems, lo=0.0, hi=360.0)
            if v is not None:
                item[k] = v
        check_keys(evalue, _ENV_KEYS[ekey], epath, problems, quote=False)
        env[ekey] = item
    return env


def validate_column_map(data: Any, source: str | None = None) -> dict:
    """Validate a parsed column map; return it normalised.

    Returns ``{'columns': {canonical: {'column', 'unit', 'sign', 'offset'[, 'frame',
    'note']}}, 'options': {...}, 'trial': {...}, 'notes': str, 'source': source}``.

    Raises
    ------
    InputError
        Listing every problem with its key path.
    """
    if data is None:
        data = {}
    if not isinstance(data, Mapping):
        raise InputError("a column map must be a YAML mapping (canonical_name: {column: ...}, "
                         "delimiter: ..., trial: ...)", source=source)
    problems: list[str] = []
    columns = {}
    for canon, (path, value) in _collect_entries(data, problems).items():
        entry = _validate_entry(canon, value, path, problems)
        if entry is not None:
            columns[canon] = entry
    options = _validate_options(data, problems)
    notes = data.get("notes", data.get("description", ""))
    trial = _validate_trial_block(data.get("trial"), problems)
    if problems:
        raise InputError(problems=problems, source=source)
    return {"columns": columns, "options": options, "trial": trial,
            "notes": "" if notes is None else str(notes), "source": source}


def _collect_entries(data: Mapping, problems: list[str]) -> dict[str, tuple[str, Any]]:
    """Canonical column -> (key path, entry), from the top level and ``columns:``;
    unknown top-level keys are problems."""
    entries: dict[str, tuple[str, Any]] = {}
    for key, value in data.items():
        if key in CANONICAL:
            entries[key] = (str(key), value)
        elif key == "columns":
            if value is None:
                continue
            if not isinstance(value, Mapping):
                problems.append("columns: expected a mapping of canonical_name: {column: ...}")
                continue
            for ckey, cvalue in value.items():
                if ckey not in CANONICAL:
                    problems.append(f"columns.{ckey}: not a canonical column"
                                    f"{did_you_mean(ckey, CANONICAL)} "
                                    f"(known: {', '.join(CANONICAL)})")
                elif ckey in entries:
                    problems.append(f"columns.{ckey}: given twice (at the top level and "
                                    f"under columns:)")
                else:
                    entries[ckey] = (f"columns.{ckey}", cvalue)
        elif key not in _TOP_KEYS:
            known = list(CANONICAL) + list(_TOP_KEYS)
            problems.append(f"{key}: unknown key{did_you_mean(key, known)}"
                            f" - neither a canonical column ({', '.join(CANONICAL)}) nor an "
                            f"option ({', '.join(sorted(_TOP_KEYS))})")
    return entries


def _validate_options(data: Mapping, problems: list[str]) -> dict:
    """The reading options (delimiter, decimal, encoding, ...) over their defaults."""
    options = dict(OPTION_DEFAULTS)
    if "delimiter" in data:
        d = data["delimiter"]
        named = {"tab": "\t", "\\t": "\t", "whitespace": "whitespace", "space": " ",
                 "semicolon": ";", "comma": ",", "pipe": "|"}
        if isinstance(d, str) and d.lower() in named:
            options["delimiter"] = named[d.lower()]
        elif isinstance(d, str) and len(d) == 1 and d not in "\"'\n\r":
            options["delimiter"] = d
        else:
            problems.append(f"delimiter: {d!r} must be one character (',', ';', '|', ...) or "
                            f"'tab' / 'whitespace'")
    if "decimal" in data:
        if data["decimal"] not in (".", ","):
            problems.append(f"decimal: must be '.' or ',', got {data['decimal']!r}")
        else:
            options["decimal"] = data["decimal"]
    if options["decimal"] == "," and options["delimiter"] == ",":
        problems.append("decimal: ',' needs another delimiter (e.g. delimiter: ';')")
    if "encoding" in data:
        enc = data["encoding"]
        try:
            info = codecs.lookup(str(enc))
        except (LookupError, ValueError):        # ValueError: a name with a NUL in it
            problems.append(f"encoding: unknown codec {enc!r} (e.g. utf-8, latin-1, cp1252)")
        else:
            # rot13, base64, hex, zlib ... transform bytes or text: not a file's character
            # encoding (Python's codecs module marks them so)
            if getattr(info, "_is_text_encoding", True):
                options["encoding"] = str(enc)
            else:
                problems.append(f"encoding: {enc!r} is a data transform, not a text "
                                f"encoding; give the character encoding of the log (e.g. "
                                f"utf-8, latin-1, cp1252)")
    if "skip_rows" in data:
        s = data["skip_rows"]
        if not isinstance(s, int) or isinstance(s, bool) or s < 0:
            problems.append(f"skip_rows: must be a whole number >= 0, got {s!r}")
        else:
            options["skip_rows"] = s
    if "comment" in data:
        c = data["comment"]
        if c is not None and (not isinstance(c, str) or len(c) == 0):
            problems.append(f"comment: must be a non-empty string such as '#', got {c!r}")
        else:
            options["comment"] = c
    if "skip_empty_rows" in data:
        v = check_bool("skip_empty_rows", data["skip_empty_rows"], problems)
        if v is not None:
            options["skip_empty_rows"] = v
    return options


def load_column_map(path) -> dict:
    """Read and validate a column map YAML file (schema in the module docstring).

    Raises
    ------
    InputError
        Missing file, YAML syntax error (with line), or every schema problem with
        its key path.
    """
    path = Path(path)
    return validate_column_map(load_yaml(path, "column map (YAML)"), source=str(path))


def find_sidecar(csv_path) -> list[Path]:
    """Sidecar column maps beside a log, in order of precedence (may be empty)."""
    p = Path(csv_path)
    cands = [p.with_name(p.stem + suffix) for suffix in
             (".columns.yaml", ".columns.yml", ".yaml", ".yml")]
    return [c for c in cands if c.is_file()]


def resolve_column_map(path: Path, columns) -> tuple[dict, list[str]]:
    """The column map that applies to the log ``path``, and warnings about it.

    ``columns`` is the explicit map (a file, a mapping, or an already validated
    map) or None.  The sidecar's ``trial:`` block applies under an explicit map
    (per key, the explicit one wins); ``declared_sources`` names the files the
    declarations came from.
    """
    warnings: list[str] = []
    sidecars = find_sidecar(path)
    side = load_column_map(sidecars[0]) if sidecars else None
    if len(sidecars) > 1:
        warnings.append(f"several sidecars beside the log; used {sidecars[0].name}, "
                        f"not {', '.join(s.name for s in sidecars[1:])}")
    if columns is None:
        cmap = side or validate_column_map({}, source=None)
        cmap = dict(cmap)
        cmap["declared_sources"] = [str(sidecars[0])] if side and side["trial"] else []
        return cmap, warnings
    if isinstance(columns, Mapping) and not isinstance(columns, (str, Path)):
        explicit = (columns if {"columns", "options", "trial", "source"} <= set(columns)
                    and isinstance(columns.get("options"), Mapping)
                    else validate_column_map(columns, source="column map argument"))
        if explicit.get("source") is None:
            explicit = dict(explicit, source="column map argument")
    else:
        explicit = load_column_map(columns)
    cmap = dict(explicit)
    declared_sources = []
    if side and side["trial"]:
        merged = dict(side["trial"])
        declared_sources.append(str(sidecars[0]))
        merged.update(explicit["trial"])
        cmap["trial"] = merged
    if explicit["trial"]:
        declared_sources.append(str(explicit["source"]))
    cmap["declared_sources"] = declared_sources
    return cmap, warnings
