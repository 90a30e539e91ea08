"""The diagnosis's words on the coefficients the final fit holds beside the fitted set
(shipman/report/identify_md.py; docs/diagnosis.md, "Coefficients beside the effects")."""

from shipman.report.identify_md import _added_text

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
