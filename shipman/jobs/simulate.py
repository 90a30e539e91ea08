"""The ``simulate`` job (a standard manoeuvre or a rudder/rpm programme): its
options, its rules and how it runs."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

from ..errors import InputError
from ..vocabulary import KINDS, PROGRAMME_MODES
from . import shared
from .spec import JobOptions, option

M = "manoeuvre"        # the options that are fields of shipman.manoeuvres.Manoeuvre


@dataclass
class SimulateOptions(JobOptions):
    kind: str | None = option(None, "--manoeuvre", " | ".join(KINDS[:-1]) + f" | {KINDS[-1]} "
                              "(rudder held, e.g. a drift test in --current or --wind); default "
                              "turning", KINDS, short="-m", group=M)
    rudder_deg: float | None = option(None, "--rudder", "Rudder angle [deg]; positive = starboard "
                                      "(first side of a zigzag); default 35, straight: 0.", "real",
                                      group=M)
    zigzag_deg: float | None = option(None, "--zigzag", "Zigzag switching heading deviation [deg] "
                                      "(default: the --rudder angle, e.g. 20/20).", "real", group=M)
    rpm: float | None = option(None, "--rpm", "Approach propeller speed [rpm] (default: nominal).",
                               "real", group=M)
    speed_kn: float | None = option(None, "--speed-kn", "Approach speed [kn] instead of --rpm.",
                                    "real", group=M)
    duration_s: float | None = option(None, "--duration", "Duration after execute [s] (default per "
                                      "manoeuvre; --program: its last time_s).", "real", group=M)
    depth_m: float | None = shared.depth_m()
    heading_deg: float = option(0.0, "--heading", "Initial heading [deg from north].", "real",
                                group=M)
    astern_rpm: float | None = option(None, "--astern-rpm", "Stopping: astern propeller speed "
                                      "[rpm], negative (default: -0.8 x the approach rpm).", "real",
                                      group=M)
    hold_s: float | None = option(None, "--hold", "Pull-out release time / spiral step duration [s].",
                                  "real", group=M)
    dt_s: float | None = option(None, "--dt", "Integration step [s] (default from L/U).", "real",
                                group=M)
    program: Path | None = option(None, "--program", "Run a rudder/rpm programme instead of a "
                                  "manoeuvre: CSV with columns time_s,rudder_deg[,rpm] (rpm absent: "
                                  "approach rpm held; ';' or tab separated with a decimal comma "
                                  "too), or YAML rows {time_s, rudder_deg, rpm} or "
                                  "columns.", "path", study=False)
    program_mode: str = option("hold", "--program-mode", "--program: hold (each row's value until "
                               "the next row) or interpolate (linear between rows).", PROGRAMME_MODES,
                               study=False)
    current: str | None = shared.current()
    wind: str | None = shared.wind()
    waves: str | None = shared.waves()
    as_trial: bool = option(False, "--as-trial", "Also write the run as a trial log (trial.csv).",
                            "bool")
    noise: str | None = option(None, "--noise", "Sensor noise for --as-trial, e.g. "
                               "gps=1.0,heading=0.1,rudder=0.1.", "noise")
    seed: int | None = option(None, "--seed", "Seed of the --noise generator (a study: from its "
                              "seed).", "seed", study=False)
    sample_dt: float | None = option(None, "--sample-dt", "Sampling interval of the --as-trial log "
                                     "[s].", "positive")
    check_imo: bool = option(False, "--check-imo", "Exit 1 if an IMO MSC.137(76) criterion fails.",
                             "bool")


#: an option -> (the option it only applies with, what it does there): given without
#: that one, nothing uses it (the trial-log export)
NEEDS = {"noise": ("as_trial", "the trial log it writes"),
         "sample_dt": ("as_trial", "the trial log it writes"),
         "seed": ("noise", "it seeds the noise")}


#: an option -> the manoeuvres that use it: given on the command line for another (a
#: programme included), nothing would.  Not refused in a study file, whose options are
#: shared by all its manoeuvres
FOR_MANOEUVRES = {"zigzag_deg": ("zigzag",), "astern_rpm": ("stopping",),
                  "hold_s": ("pullout", "spiral", "reverse_spiral")}


def needless(values) -> list[tuple[str, str, str]]:
    """``[(option, the option it needs, why)]`` for each option of ``values`` (a mapping
    of option names, or the options) given without the one it only applies with
    (:data:`NEEDS`): ``noise`` or ``sample_dt`` without ``as_trial``, ``seed`` without
    ``noise``.  The one home of the rule; the command line (:func:`refuse_needless`)
    and a study file's options (:mod:`shipman.study.config`) both refuse what it finds."""
    get = values.get if isinstance(values, Mapping) else lambda k: getattr(values, k, None)
    return [(k, need, why) for k, (need, why) in NEEDS.items()
            if get(k) is not None and not get(need)]


def needless_problem(option: str, need: str, why: str) -> str:
    """The message of one :func:`needless` option, ``option`` and ``need`` as the caller
    spells them (a flag, a study's key path)."""
    return f"{option} only applies with {need} ({why}); add {need} or drop {option}"


def refuse_needless(options: SimulateOptions) -> None:
    """Raise one InputError naming every flag :func:`needless` finds (``--noise`` without
    ``--as-trial``, ...), and every flag the manoeuvre does not use
    (:data:`FOR_MANOEUVRES`, ``--duration`` of a spiral), as a flag that applies to
    --trial logs only is refused."""
    flag = {f.name: spec.primary for f, spec in SimulateOptions.specs()}
    problems = [needless_problem(flag[k], flag[need], why) for k, need, why in needless(options)]
    kind = "a programme" if options.program is not None else (options.kind or "turning")
    for k, kinds in FOR_MANOEUVRES.items():
        if getattr(options, k) is not None and kind not in kinds:
            problems.append(f"{flag[k]} applies to a {' or '.join(kinds)} only, not to "
                            f"{kind}; drop {flag[k]}")
    if kind in ("spiral", "reverse_spiral") and options.duration_s is not None:
        problems.append(f"--duration: a {kind} lasts its steps times --hold; give --hold "
                        f"(each step's duration) instead")
    if problems:
        raise InputError(problems=problems)


def environment(options):
    """The (unbound) environment the options' --current/--wind/--waves declare, or None."""
    from ..environment import environment_from_flags
    return environment_from_flags(current=options.current, wind=options.wind, waves=options.waves)


def run(ship, options: SimulateOptions, *, out=None, argv=None):
    """Simulate the manoeuvre (or programme); returns ``(summary, run_path)``.  A
    failed ``check_imo`` sets ``summary['status']`` to ``check_failed``."""
    from ..io.programme import read_programme
    from ..manoeuvres import Manoeuvre
    from ..simulation import simulate_to_run
    from ..synthetic import parse_noise
    o = options
    env = environment(o)
    if env is not None and env.needs_trial:
        raise InputError("--wind logged replays the wind of a trial log; give --trial")
    if o.sample_dt is not None and not o.sample_dt > 0:
        raise InputError(f"--sample-dt: must be > 0 s, got {o.sample_dt}")
    table = None if o.program is None else read_programme(o.program, mode=o.program_mode)
    m = Manoeuvre(**{k: getattr(o, k) for k in SimulateOptions.names(M)}, program=table)
    noise = parse_noise(o.noise)
    summary, path = simulate_to_run(ship, m, out=out, argv=argv, as_trial=o.as_trial, noise=noise,
                                    seed=o.seed, sample_dt=o.sample_dt, environment=env)
    if o.check_imo and any(r.get("passed") is False for r in summary.get("imo", [])):
        summary["status"] = "check_failed"
    return summary, path
