"""Fit problems (shipman.analysis.problem): the bounds of the coefficients."""

import copy

import numpy as np
import pytest
import yaml

from _paths import ROOT
from shipman.analysis.problem import physical_bounds
from shipman.errors import InputError
from shipman.io.ship import COEFFICIENT_RANGES, ship_from_dict


def test_a_coefficient_keeps_its_sign_and_a_zero_one_is_free():
    assert physical_bounds("Yv", -0.3, "mmg") == (-np.inf, 0.0)
    assert physical_bounds("m11", 1.05, "vbg_tanker") == (0.0, np.inf)
    assert physical_bounds("Nvvr", 0.0, "mmg") == (-np.inf, np.inf)


@pytest.mark.parametrize("model,name", [(m, c) for m, r in COEFFICIENT_RANGES.items() for c in r])
def test_a_coefficient_with_a_physical_range_stays_inside_it(model, name):
    lo_r, hi_r, _ = COEFFICIENT_RANGES[model][name]
    for value in (-0.5, 0.5):
        lo, hi = physical_bounds(name, value, model)
        assert lo_r < lo < hi < hi_r
        assert (lo, hi) == ((0.0, pytest.approx(hi_r)) if value > 0 else (pytest.approx(lo_r), 0.0))


def test_a_fitted_wake_fraction_at_its_bound_still_loads():
    """An identified ship file holds what the fit reached; at the end of the wake's
    range it must load again (a re-fit starts from it)."""
    d = yaml.safe_load((ROOT / "ships" / "kvlcc2.yaml").read_text())
    d2 = copy.deepcopy(d)
    d2["coefficients"]["wP0"] = float(physical_bounds("wP0", d["coefficients"]["wP0"], "mmg")[1])
    assert ship_from_dict(d2).coefficients["wP0"] < 1.0
    d2["coefficients"]["wP0"] = 1.0
    with pytest.raises(InputError, match="coefficients.wP0"):
        ship_from_dict(d2)
