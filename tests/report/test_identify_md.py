"""The diagnosis's words on the coefficients the final fit holds beside the fitted set
(shipman/report/identify_md.py; docs/diagnosis.md, "Coefficients beside the effects")."""

from shipman.report.identify_md import _added_text, _rivals_text

FINAL = {"position_m": 0.0989, "heading_deg": 0.284}


def test_coefficients_added_beside_the_effects_say_what_they_bought():
    d = {"coefficients_added": ["Yv"], "widened": None,
         "rmsd_before_coefficients_added": {"position_m": 1.7, "heading_deg": 1.4}}
    text = _added_text(d, FINAL)
    assert text.startswith("The final fit also holds Yv, not in the fitted set: with the "
                           "effects in the model the data still ask for them")
    assert "they take the position RMSD from 1.70 to 0.10 m and the heading RMSD from 1.40 to 0.28 deg" in text


def test_a_second_pass_says_which_set_left_the_fit_and_what_joined_when():
    d = {"coefficients_added": ["Kvrr", "Nrrphi", "Yv", "Nr"],
         "rmsd_before_coefficients_added": None,
         "widened": {"coefficients": ["Kvrr", "Nrrphi"], "fitted": ["epsilon", "k0"],
                     "rmsd_coefficients_only": {"position_m": 19.08}}}
    text = _added_text(d, FINAL)
    assert "epsilon, k0 alone left the position RMSD at 19.08 m" in text
    assert "the data asked for Kvrr, Nrrphi beside them, and the diagnosis ran again" in text
    assert text.endswith("with the effects in the model they ask for Yv, Nr as well")
    d = dict(d, coefficients_added=["Kvrr", "Nrrphi"])
    assert "as well" not in _added_text(d, FINAL)


def test_a_close_round_says_where_the_race_and_the_fits_beside_the_coefficients_left_each():
    beside = lambda added, chi2, race: {"coefficients": added, "chi2": chi2, "race_chi2": race}
    d = {"candidates": [
        {"name": "wind", "round": 1, "chi2": 17290.6, "beside_coefficients": beside(["Yv", "aH"], 6715.6, 17290.6)},
        {"name": "waves", "round": 1, "chi2": 16338.0, "beside_coefficients": beside([], 16338.0, 16338.0)},
        {"name": "current", "round": 1, "chi2": 6.2e7},
        {"name": "Yr", "round": "coefficients", "kept": True}]}
    (text,) = _rivals_text(d)
    assert text == ("Round 1 was close: the race left waves at 1.634e+04, wind at 1.729e+04 (χ²); "
                    "beside the coefficients the data ask for, wind 6716 (with Yv, aH), waves "
                    "1.634e+04, and the round ranked them so")
    assert _rivals_text({"candidates": d["candidates"][2:]}) == []
