"""Simulated runs written as trial logs, optionally with seeded sensor noise.

Used by ``shipman simulate ... --as-trial`` and by the generator scripts of the
synthetic trials in ``trials/``.  The log follows the trial CSV contract
(:mod:`shipman.io.trial`): positions and heading as a GNSS/gyro system logs
them (over ground), rudder angle (positive = starboard), rpm, and the
over-ground body velocities u, v and the yaw rate.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .errors import InputError
from .kinematics import earth_to_body, ground_velocity
from .validation import parse_float, split_key_values

#: noise channels: key -> (unit, what it perturbs)
NOISE_KEYS = {
    "gps": ("m", "x_m and y_m, each axis"),
    "heading": ("deg", "heading_deg"),
    "rudder": ("deg", "rudder_deg"),
    "rpm": ("rpm", "rpm"),
    "speed": ("m/s", "u_mps and v_mps"),
    "yaw_rate": ("deg/s", "r_degps"),
    "wind": ("m/s", "wind_speed_mps (anemometer)"),
    "wind_dir": ("deg", "wind_from_deg (anemometer)"),
}


def parse_noise(text: str | None) -> dict[str, float]:
    """Parse ``gps=1.0,heading=0.1,rudder=0.1`` (1-sigma, units of NOISE_KEYS)."""
    if not text:
        return {}
    out = {}
    for part, key, val in split_key_values(text):
        key = (key or "").strip()
        if key not in NOISE_KEYS:
            raise InputError(f"--noise: {part.strip()!r} is not KEY=SIGMA with KEY one of "
                             f"{', '.join(NOISE_KEYS)} (e.g. gps=1.0,heading=0.1)")
        if key in out:
            raise InputError(f"--noise: {key} given twice; give each sensor's sigma once")
        sigma = parse_float(val, f"--noise: {key}")
        if not (sigma >= 0 and np.isfinite(sigma)):
            raise InputError(f"--noise: {key} must be a finite sigma >= 0, got {val}")
        out[key] = sigma
    return out


def trial_frame(channels: dict, environment=None, noise: dict | None = None,
                seed: int | None = None, sample_dt: float | None = None) -> pd.DataFrame:
    """A contract trial table from one member's SI channels (``SimResult.member``).

    ``sample_dt`` resamples to that interval [s] (linear interpolation of the
    recorded states); noise is added after resampling, seeded by ``seed``.
    """
    t = np.asarray(channels["time"], float)
    ch = {k: np.asarray(v, float) for k, v in channels.items()}
    if sample_dt:
        tt = np.arange(t[0], t[-1] + 1e-9, float(sample_dt))
        ch = {k: np.interp(tt, t, v) for k, v in ch.items() if k != "time"}
        ch["time"] = tt
        t = tt
    psi = ch["psi"]
    vx, vy = environment.current_velocity_series(t) if environment is not None else (0.0, 0.0)
    gx, gy = ground_velocity(ch["u"], ch["v"], psi, vx, vy)
    ug, vg = earth_to_body(gx, gy, psi)     # over-ground body velocities
    df = pd.DataFrame({
        "time_s": t,
        "x_m": ch["x"], "y_m": ch["y"],
        "heading_deg": np.degrees(psi) % 360.0,
        "rudder_deg": np.degrees(ch["delta"]),
        "rpm": ch["n"] * 60.0,
        "u_mps": ug, "v_mps": vg,
        "r_degps": np.degrees(ch["r"]),
    })
    if "phi" in ch and np.any(ch["phi"]):
        df["roll_deg"] = np.degrees(ch["phi"])
    if environment is not None and "wind" in environment:
        w = environment["wind"].params           # constant true wind: what an anemometer logs
        df["wind_speed_mps"] = np.full(t.size, float(w["speed_mps"]))
        df["wind_from_deg"] = np.full(t.size, float(w["from_deg"]) % 360.0)
    noise = noise or {}
    if noise:
        rng = np.random.default_rng(seed)
        n = t.size

        def add(cols, sigma):
            for col in cols:
                df[col] = df[col] + rng.normal(0.0, sigma, n)

        if noise.get("gps"):
            add(["x_m", "y_m"], noise["gps"])
        if noise.get("heading"):
            add(["heading_deg"], noise["heading"])
            df["heading_deg"] %= 360.0
        if noise.get("rudder"):
            add(["rudder_deg"], noise["rudder"])
        if noise.get("rpm"):
            add(["rpm"], noise["rpm"])
        if noise.get("speed"):
            add(["u_mps", "v_mps"], noise["speed"])
        if noise.get("yaw_rate"):
            add(["r_degps"], noise["yaw_rate"])
        if noise.get("wind") and "wind_speed_mps" in df:
            add(["wind_speed_mps"], noise["wind"])
            df["wind_speed_mps"] = df["wind_speed_mps"].abs()
        if noise.get("wind_dir") and "wind_from_deg" in df:
            add(["wind_from_deg"], noise["wind_dir"])
            df["wind_from_deg"] %= 360.0
    return df
