"""Option definitions shared by the commands, so flags are spelled the same
everywhere, and :func:`with_options`: a command's job options (:mod:`shipman.jobs`)
as its flags."""

from __future__ import annotations

import functools
import inspect
import typing

import typer


def ship_argument(text="Ship definition YAML."):
    return typer.Argument(None, metavar="SHIP", help=text)


def trials_argument(text="Trial logs (CSV)."):
    return typer.Argument(None, metavar="TRIAL...", help=text)


ColumnsOpt = typer.Option(None, "--columns", help="Column map YAML for the trial logs.")
OutOpt = typer.Option(None, "--out", help="Run directory (must not exist or be empty).")
JsonOpt = typer.Option(False, "--json", help="Print summary.json instead of the table.")


def with_options(*classes, extra=()):
    """Decorate a command so that it also takes the fields of these options
    dataclasses as flags (after its own arguments, before its own options; a
    field two classes share is taken once), and the ``extra`` parameters after its
    own options.  The command receives them as keyword arguments by name;
    :func:`options_of` builds the dataclasses from them."""
    def deco(fn):
        sig = inspect.signature(fn)
        hints = typing.get_type_hints(fn, include_extras=True)
        own = [p.replace(annotation=hints.get(p.name, p.annotation)) for p in sig.parameters.values()
               if p.kind is not inspect.Parameter.VAR_KEYWORD]
        args = [p for p in own if isinstance(p.default, typer.models.ArgumentInfo)
                or any(isinstance(a, typer.models.ArgumentInfo) for a in typing.get_args(p.annotation))]
        rest = [p for p in own if p not in args]
        seen, added = {p.name for p in own}, []
        for cls in classes:
            for p in cls.cli_parameters():
                if p.name not in seen:
                    seen.add(p.name)
                    added.append(p)
        params = [p.replace(kind=inspect.Parameter.POSITIONAL_OR_KEYWORD)
                  for p in args + added + rest + list(extra)]

        @functools.wraps(fn)
        def command(**kwargs):
            from ..errors import InputError
            try:
                kwargs = checked(classes, kwargs)
            except InputError as err:
                from . import fail
                fail(err)
            return fn(**kwargs)
        command.__signature__ = sig.replace(parameters=params)
        command.__annotations__ = {p.name: p.annotation for p in params}
        return command
    return deco


def checked(classes, values: dict) -> dict:
    """``values`` with the options of these classes checked against the kinds their
    specs declare and normalised, by the rules a study file's options are checked with
    (:func:`shipman.study.config.check_value`): a number finite and in its range
    (``--heading nan``, ``--segment 0``, ``--threshold 2``, ``--max-iterations -5``),
    ``--params`` naming coefficients once.  Raises one InputError naming every bad
    flag."""
    from ..errors import InputError
    from ..study.config import check_value
    problems: list[str] = []
    out = dict(values)
    seen = set()
    for cls in classes:
        for f, spec in cls.specs():
            if values.get(f.name) is not None and f.name not in seen:   # shared: checked once
                seen.add(f.name)
                out[f.name] = check_value(spec.kind, values[f.name], spec.primary, problems)
    if problems:
        raise InputError(problems=problems)
    return out


def options_of(cls, values: dict):
    """``cls`` (a job options dataclass) from a command's keyword arguments."""
    return cls(**{k: values[k] for k in cls.names() if k in values})
