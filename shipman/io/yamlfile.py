"""Reading YAML input files with one-line errors (ship files, column maps, studies).

Every YAML input goes through :func:`load_yaml` and its loader :class:`InputLoader`,
PyYAML's safe loader with two changes (docs/ship-file.md, "Validation and unknown
keys"):

* a key given twice in one mapping is an error naming the key and both lines
  (plain PyYAML keeps the last silently);
* numbers with an exponent read as floats as in YAML 1.2 (YAML 1.2.2 spec,
  10.3.2 "Tag Resolution" of the core schema): ``1e3``, ``354e-7``, ``.5e3``;
  YAML 1.1, which PyYAML implements, wants a dot and a signed exponent
  (``1.0e+3``) and reads the others as text.  Integers stay integers and quoted
  scalars stay text;
* booleans and base-60 numbers as in YAML 1.2: only ``true`` and ``false`` (``True``,
  ``TRUE``, ``False``, ``FALSE``) are booleans; YAML 1.1's other words for them
  (``yes``, ``no``, ``on``, ``off``, ``y``, ``n``) and its sexagesimal numbers
  (``1:30`` for 90) are text, which the checks of a key that wants a boolean or a
  number refuse, saying what to write (:func:`shipman.validation.yaml11_note`).
  PyYAML took ``no`` for false and ``1:30`` for 90 without a word;
* integers as in YAML 1.2's core schema: ``045`` is 45 (YAML 1.1 read a leading zero as
  octal: a heading of 045 became 37), ``0o17`` octal and ``0x1F`` hexadecimal; YAML
  1.1's binary ``0b101`` and digit groups ``1_000`` (``1_000.5``) are text.
"""

from __future__ import annotations

import re
from pathlib import Path

import yaml

from ..errors import InputError
from ..validation import SEXAGESIMAL, YAML11_BOOLS

__all__ = ["InputLoader", "load_yaml"]

_MERGE_TAG = "tag:yaml.org,2002:merge"
_FLOAT_TAG = "tag:yaml.org,2002:float"
#: the YAML 1.2 core-schema floats that YAML 1.1 does not resolve (a dot or an exponent
#: is required, so that integers keep resolving as integers)
_FLOAT_12 = re.compile(r"""^[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)[eE][-+]?[0-9]+$""")


_STR_TAG = "tag:yaml.org,2002:str"
_INT_TAG = "tag:yaml.org,2002:int"
#: the YAML 1.2 core schema's integers (YAML 1.2.2 spec, 10.3.2): decimal (leading zeros
#: allowed), 0o octal, 0x hexadecimal
_INT_12 = re.compile(r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$")
#: YAML 1.1 numbers that YAML 1.2 does not have besides the base-60 ones: binary, and
#: digit groups with underscores
_NUMBER_11 = re.compile(r"^[-+]?(?:0b[0-1_]+|[0-9][0-9_]*_[0-9_]*(?:\.[0-9_]*)?)$")


class DuplicateKeyError(yaml.YAMLError):
    """A key given twice in one mapping."""

    def __init__(self, key, first_line: int, line: int):
        super().__init__(f"key {key!r} given twice")
        self.key, self.first_line, self.line = key, first_line, line


class InputLoader(yaml.SafeLoader):
    """The safe loader, refusing repeated mapping keys and resolving YAML 1.2 floats,
    booleans and integers (module docstring)."""

    def resolve(self, kind, value, implicit):
        if kind is yaml.ScalarNode and implicit[0]:
            if value in YAML11_BOOLS or SEXAGESIMAL.match(value) or _NUMBER_11.match(value):
                return _STR_TAG               # text in YAML 1.2
            if _INT_12.match(value):
                return _INT_TAG
        return super().resolve(kind, value, implicit)

    def construct_yaml_int(self, node):
        """A YAML 1.2 core-schema integer (``_INT_12``): ``045`` is 45, not octal."""
        text = self.construct_scalar(node)
        if text.startswith("0o"):
            return int(text[2:], 8)
        if text.startswith("0x"):
            return int(text[2:], 16)
        return int(text, 10)

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen: dict = {}
            for key_node, _ in node.value:
                # merge keys (<<) are meant to be overridden; complex keys are left to PyYAML
                if key_node.tag == _MERGE_TAG or not isinstance(key_node, yaml.ScalarNode):
                    continue
                key = self.construct_object(key_node)
                try:
                    first = seen.get(key)
                except TypeError:                     # unhashable: PyYAML's own error
                    continue
                if first is not None:
                    raise DuplicateKeyError(key, first + 1, key_node.start_mark.line + 1)
                seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep=deep)


InputLoader.add_implicit_resolver(_FLOAT_TAG, _FLOAT_12, list("-+0123456789."))
InputLoader.add_constructor(_INT_TAG, InputLoader.construct_yaml_int)


def load_yaml(path, what: str):
    """Parse the YAML file ``path``; ``what`` names it in messages ("ship file").

    Raises InputError for a missing file, a directory, undecodable bytes, YAML
    syntax errors (with line and column) and a key given twice in one mapping
    (with both lines).  An empty file gives ``None``.
    """
    path = Path(path)
    if not path.exists():
        raise InputError(f"{what} not found: {path}")
    if path.is_dir():
        raise InputError(f"{path} is a directory, expected a {what}")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise InputError(f"not a text (UTF-8) file; expected a {what}", source=str(path))
    try:
        return yaml.load(text, Loader=InputLoader)
    except DuplicateKeyError as err:
        raise InputError(f"line {err.line}: key {err.key!r} is given twice in the same mapping "
                         f"(first at line {err.first_line}); keep one", source=str(path))
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        raise InputError(f"YAML syntax error at {where}{problem}", source=str(path))
