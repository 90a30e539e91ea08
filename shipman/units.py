"""Unit conversions shipman makes at its edges (everything inside is SI).

The international knot is exactly 1852 m per hour (BIPM, SI Brochure, 9th
edition, 2019, Table 8).
"""

#: metres per second in one knot
KNOT = 1852.0 / 3600.0
