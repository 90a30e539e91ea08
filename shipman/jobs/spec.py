"""How a command's options are declared: one home for each option's name, flag,
default, kind (the values it takes), unit and help.

A command's options are a dataclass deriving from :class:`JobOptions` whose
fields are made with :func:`option`.  From it come

* the command line (:meth:`JobOptions.cli_parameters`, used by
  :func:`shipman.cli.with_options`): flag, short flag, default, help;
* the study file's schema (:meth:`JobOptions.study_kinds`, used by
  :mod:`shipman.study.config`): which options a study may set and what kind of
  value each takes;
* a command line that reproduces a job (:meth:`JobOptions.to_argv`).

Kinds: a tuple of choices, or one of ``"real"`` (a finite number),
``"positive"`` (> 0), ``"fraction"`` (in (0, 1)), ``"count"`` (whole number
>= 1), ``"seed"`` (whole number >= 0, a random generator's seed), ``"bool"``, ``"text"`` (a flag's text, ``0.5@070``), ``"params"``
(``auto`` or coefficient names), ``"sigma"`` / ``"noise"`` (``key=value,...``)
and ``"path"``.  A study file's values are checked against them by
:func:`shipman.study.config.check_option`.
"""

from __future__ import annotations

import dataclasses
import inspect
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Annotated, Any, Optional

__all__ = ["Spec", "option", "JobOptions", "subset"]


@dataclass(frozen=True)
class Spec:
    """What the command line and the study file know of one option."""

    flag: str                   # "--rudder", or "--per-trial/--no-per-trial" for a switch
    help: str
    kind: Any                   # a tuple of choices or a kind name (module docstring)
    short: str | None = None    # "-m"
    study: bool = True          # may a study file set it?
    group: str | None = None    # e.g. "manoeuvre": the fields of shipman.manoeuvres.Manoeuvre

    @property
    def primary(self) -> str:
        """The flag that sets it (``--per-trial`` of ``--per-trial/--no-per-trial``)."""
        return self.flag.split("/")[0]

    @property
    def negative(self) -> str | None:
        """The flag that clears a switch (``--no-per-trial``), if it has one."""
        parts = self.flag.split("/")
        return parts[1] if len(parts) > 1 else None

    def python_type(self):
        if self.kind == "bool":
            return bool
        if self.kind in ("count", "seed"):
            return int
        if self.kind in ("real", "positive", "fraction"):
            return float
        if self.kind == "path":
            return Path
        return str


def option(default, flag: str, help: str, kind, *, short: str | None = None, study: bool = True,
           group: str | None = None):
    """A field of a :class:`JobOptions` dataclass (see the module docstring)."""
    return field(default=default, metadata={"spec": Spec(flag, help, kind, short, study, group)})


def _fmt_value(v) -> str:
    if isinstance(v, float):
        short = f"{v:g}"
        return short if float(short) == v else repr(v)
    return str(v)


class JobOptions:
    """Base of a command's options dataclass."""

    @classmethod
    def specs(cls) -> list[tuple[dataclasses.Field, Spec]]:
        return [(f, f.metadata["spec"]) for f in fields(cls)]

    @classmethod
    def names(cls, group: str | None = None) -> tuple[str, ...]:
        return tuple(f.name for f, s in cls.specs() if group is None or s.group == group)

    @classmethod
    def defaults(cls) -> dict:
        return {f.name: f.default for f in fields(cls)}

    @classmethod
    def study_kinds(cls) -> dict[str, Any]:
        """``{option: kind}`` of the options a study file may set."""
        return {f.name: s.kind for f, s in cls.specs() if s.study}

    @classmethod
    def from_mapping(cls, values: dict):
        """The options from a mapping of option names (others ignored; None = default)."""
        names = set(cls.names())
        return cls(**{k: v for k, v in values.items() if k in names and v is not None})

    def given(self) -> dict:
        """The options that differ from their defaults."""
        d = self.defaults()
        return {k: getattr(self, k) for k in d if getattr(self, k) != d[k]}

    def names_not_in(self, other: type) -> list[str]:
        """The options given here (not at their defaults) that the options class
        ``other`` does not take."""
        theirs = set(other.names())
        return [k for k in self.given() if k not in theirs]

    def flags_not_in(self, other: type) -> list[str]:
        """The flags of :meth:`names_not_in`."""
        specs = dict((f.name, s) for f, s in self.specs())
        return [specs[k].primary for k in self.names_not_in(other)]

    def to_argv(self) -> list[str]:
        """The flags that set these options (those that differ from the defaults)."""
        argv = []
        specs = dict((f.name, s) for f, s in self.specs())
        for k, v in self.given().items():
            s = specs[k]
            if s.kind == "bool":
                flag = s.primary if v else s.negative
                if flag:
                    argv.append(flag)
            else:
                argv += [s.primary, _fmt_value(v)]
        return argv

    @classmethod
    def cli_parameters(cls) -> list[inspect.Parameter]:
        """The options as keyword parameters of a typer command."""
        import typer
        out = []
        for f, s in cls.specs():
            t = s.python_type()
            decls = [s.flag] + ([s.short] if s.short else [])
            ann = Annotated[t if s.kind == "bool" or f.default is not None else Optional[t],
                            typer.Option(*decls, help=s.help)]
            out.append(inspect.Parameter(f.name, inspect.Parameter.KEYWORD_ONLY, default=f.default,
                                         annotation=ann))
        return out


def subset(name: str, base: type, keep: tuple[str, ...], doc: str = "") -> type:
    """A dataclass of some of ``base``'s options, each declared as ``base`` declares it."""
    by_name = {f.name: f for f in fields(base)}
    cls = dataclasses.make_dataclass(
        name, [(k, by_name[k].type, field(default=by_name[k].default, metadata=by_name[k].metadata))
               for k in keep], bases=(JobOptions,))
    cls.__doc__ = doc
    return cls
