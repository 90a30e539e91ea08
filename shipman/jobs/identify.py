"""The ``identify`` and ``diagnose`` jobs: their options and how they run."""

from __future__ import annotations

from dataclasses import dataclass

from ..vocabulary import LOSSES, METHODS
from . import shared
from .spec import JobOptions, option, subset


@dataclass
class IdentifyOptions(JobOptions):
    params: str = option("auto", "--params", "auto (the sensitive coefficients the trials can tell "
                         "apart, collinearity index <= 15) or NAME,NAME,...", "params")
    method: str = option("batch-lm", "--method", " | ".join(METHODS), METHODS)
    objective: str = shared.objective()
    loss: str = option("linear", "--loss", " | ".join(LOSSES) + " (robust to bad samples)", LOSSES)
    sigma: str | None = option(None, "--sigma", "Noise sigmas, e.g. position=1.0,heading=0.1,"
                               "speed=0.05 (default: from the logs).", "sigma")
    threshold: float = shared.threshold()
    max_iterations: int = option(50, "--max-iterations", "Iteration limit.", "count")
    per_trial: bool = option(True, "--per-trial/--no-per-trial", "Also fit each trial alone.", "bool")
    diagnose: bool = option(True, "--diagnose/--no-diagnose",
                            "Look for physics the coefficients cannot explain (default on).", "bool")
    from_execute: bool = shared.from_execute()
    segment_s: float | None = shared.segment_s()
    wind: str | None = shared.wind("'logged': each log's own wind, through the ship's windage, in "
                                   "the model from the start (the diagnosis then does not look "
                                   "for a wind).")


#: ``diagnose`` = identify with the diagnosis always on, the weighted objective, the
#: linear loss and no per-trial fits; it takes these of identify's options
DiagnoseOptions = subset("DiagnoseOptions", IdentifyOptions,
                         ("params", "method", "from_execute", "segment_s", "wind"),
                         "The options of ``shipman diagnose`` (a subset of identify's).")


def as_identify(options) -> IdentifyOptions:
    """The identify options a diagnose job runs with."""
    return IdentifyOptions(**vars(options), objective="weighted", loss="linear",
                           per_trial=False, diagnose=True)


def run(ship, trials, options: IdentifyOptions, *, columns=None, out=None, argv=None,
        progress=None):
    """Fit the coefficients (and diagnose); returns ``(summary, run_path)``."""
    from ..environment.spec import environment_from_flags
    from ..identification import identify_to_run, parse_sigma
    o = options
    return identify_to_run(ship, list(trials), params=o.params, method=o.method,
                           objective=o.objective, loss=o.loss, columns=columns, out=out,
                           argv=argv, per_trial=o.per_trial, sigma=parse_sigma(o.sigma),
                           max_iterations=o.max_iterations, threshold=o.threshold,
                           progress=progress, diagnose=o.diagnose, from_execute=o.from_execute,
                           segment_s=o.segment_s, environment=environment_from_flags(wind=o.wind))
