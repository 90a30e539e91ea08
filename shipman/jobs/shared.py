"""Options that several commands take, declared once (:func:`.spec.option`)."""

from __future__ import annotations

from ..vocabulary import OBJECTIVES
from .spec import option


def objective(default="weighted"):
    return option(default, "--objective",
                  "weighted (all channels / noise) | position (eq. 10) | heading (eq. 12)", OBJECTIVES)


def threshold():
    return option(0.1, "--threshold", "Normalised-sensitivity threshold η (identify --params auto: "
                  "the coefficients above it).", "fraction")


def depth_m():
    return option(None, "--depth", "Water depth [m] (default: deep; a replay: the log's declared "
                  "depth, else deep).", "positive", group="manoeuvre")


def current():
    return option(None, "--current", "Current SPEED@SET: m/s (or 1.2kn) flowing towards SET deg, "
                  "e.g. 0.5@070.", "text")


def wind(logged="'logged' replays the log's wind."):
    return option(None, "--wind", "Wind SPEED@FROM: m/s (or kn) from FROM deg, e.g. "
                  "15@300[,coef=isherwood,type=tanker_loaded]; " + logged, "text")


def waves():
    return option(None, "--waves", "Waves H=3,T=9,from=000 (or lambda=; irregular "
                  "Hs=,Tp=[,spectrum=jonswap|ittc]).", "text")


def from_execute(what="Fit each log from its manoeuvre's execute (drop the approach)."):
    return option(False, "--from-execute", what, "bool")


def segment_s(what="Cut logs into windows of this length [s], each replayed from the logged state."):
    return option(None, "--segment", what, "positive")
