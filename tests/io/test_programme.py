"""Programme files (shipman.io.programme): the separators a spreadsheet may save with."""

import numpy as np
import pytest

from shipman.io.programme import read_programme


@pytest.mark.parametrize("sep", [";", "\t"])
def test_semicolon_or_tab_separated_programme_reads_as_the_comma_one(tmp_path, sep):
    a, b = tmp_path / "comma.csv", tmp_path / "other.csv"
    a.write_text("# zigzag by hand\ntime_s,rudder_deg,rpm\n0,0,80\n10,20.5,80\n40,-20.5,75\n")
    b.write_text(f"# zigzag by hand\ntime_s{sep}rudder_deg{sep}rpm\n0{sep}0{sep}80\n"
                 f"10{sep}20,5{sep}80\n40{sep}-20.5{sep}75\n")        # a decimal comma and a point
    pa, pb = read_programme(a), read_programme(b)
    for name in ("time", "delta", "n"):
        np.testing.assert_array_equal(getattr(pa, name), getattr(pb, name))
    assert np.isclose(np.degrees(pb.delta[1]), 20.5)
