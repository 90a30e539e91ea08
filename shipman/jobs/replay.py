"""The replay job (``simulate --trial``): its options, its rules and how it runs."""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import InputError
from ..vocabulary import INITIAL_STATES
from . import shared
from .simulate import SimulateOptions, environment
from .spec import JobOptions, option


@dataclass
class ReplayOptions(JobOptions):
    depth_m: float | None = shared.depth_m()
    current: str | None = shared.current()
    wind: str | None = shared.wind()
    waves: str | None = shared.waves()
    segment_s: float | None = shared.segment_s(
        "Replay: cut the log into windows of this length [s], each replayed from the state "
        "estimated at its start (the prediction error over that horizon).")
    from_execute: bool = shared.from_execute(
        "Replay: from a few seconds before the manoeuvre's execute (drop the approach), as "
        "identify --from-execute fits it.")
    initial: str = option("fit", "--initial", "Replay: start from the initial state fit (fitted to "
                          "the whole log), estimate (over its first window) or log (the first "
                          "sample).", INITIAL_STATES)


def run(ship, trial, options: ReplayOptions, *, columns=None, out=None, argv=None):
    """Replay ``trial`` through the ship's model; returns ``(summary, run_path)``."""
    from ..simulation import replay_to_run
    o = options
    return replay_to_run(ship, trial, columns=columns, out=out, argv=argv, depth_m=o.depth_m,
                         environment=environment(o), initial=o.initial,
                         from_execute=o.from_execute, segment_s=o.segment_s)


def simulate_only(values) -> list[str]:
    """The options of ``values`` (a mapping of simulate option names, or the options)
    given, not at their defaults, that a replay does not take (:class:`ReplayOptions`):
    those only a simulated manoeuvre uses (``rudder_deg``, ``as_trial``, ``noise``,
    ``check_imo``, ...).  The one home of the rule; the command line
    (:func:`refuse_simulate_only`) and a study file whose ship only replays trial logs
    (:mod:`shipman.study.config`) both refuse what it finds."""
    options = (values if isinstance(values, SimulateOptions)
               else SimulateOptions.from_mapping(dict(values)))
    return options.names_not_in(ReplayOptions)


def simulate_only_problem(given: list[str], replay: str, instead: str) -> str:
    """The message of the options :func:`simulate_only` finds, ``given`` as the caller
    spells them (flags, a study's key paths); ``replay`` what is replayed, ``instead``
    the other way out than dropping them."""
    one = len(given) == 1
    return (f"{', '.join(given)}: not used by a replay of {replay} "
            f"({'it sets' if one else 'they set'} up a simulated manoeuvre); "
            f"drop {'it' if one else 'them'} or {instead}")


def refuse_simulate_only(options: SimulateOptions) -> None:
    """A replay of --trial refuses the options only a simulated manoeuvre uses
    (:func:`simulate_only`), every such flag in one line."""
    flag = {f.name: spec.primary for f, spec in SimulateOptions.specs()}
    given = [flag[k] for k in simulate_only(options)]
    if given:
        raise InputError(simulate_only_problem(given, "--trial", "simulate without --trial"))
