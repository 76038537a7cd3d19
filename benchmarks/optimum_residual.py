"""The ringing left in a result after the start-up: tension band per cable and residual tilt and bounce.

    .venv/bin/python benchmarks/optimum_residual.py RESULT.nc [RESULT.nc ...] [--t-from 2] [--frequency 0.1]

The steady swing is periodic at the actuation's frequency f; its response is
fitted over [t_from, t_end] by least squares on the harmonics 0..H of f, and
what that leaves is the free ringing: its largest value in roll alpha (the
tilt mode) and in heave z (the bounce mode) is the residual oscillation.
"""

from __future__ import annotations

import argparse

import numpy as np
import xarray as xr

HARMONICS = 8  # up to 0.8 Hz at f = 0.1 Hz: far below the 2.2 Hz tilt


def residual(t: np.ndarray, y: np.ndarray, f: float) -> np.ndarray:
    """y minus its least-squares fit by the harmonics 0..HARMONICS of f."""
    cols = [np.ones_like(t)]
    for k in range(1, HARMONICS + 1):
        cols += [np.sin(2 * np.pi * k * f * t), np.cos(2 * np.pi * k * f * t)]
    B = np.array(cols).T
    return y - B @ np.linalg.lstsq(B, y, rcond=None)[0]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("results", nargs="+")
    ap.add_argument("--t-from", type=float, default=2.0)
    ap.add_argument("--frequency", type=float, default=0.1)
    args = ap.parse_args()
    for path in args.results:
        ds = xr.open_dataset(path)
        t = ds.time.values
        after = t >= args.t_from
        ten = ds.tension.values
        tilt = np.abs(residual(t[after], ds.alpha.values[after], args.frequency)).max()
        bounce = np.abs(residual(t[after], ds.z.values[after], args.frequency)).max()
        print(path)
        bands = ", ".join(f"{a / 1e3:.3f}-{b / 1e3:.3f}" for a, b in zip(ten.min(0), ten.max(0)))
        print(f"  tension kN per cable: {bands}")
        print(f"  residual tilt {np.degrees(tilt):.3e} deg, bounce {bounce * 1e3:.3e} mm (t >= {args.t_from:g} s)")
        print(f"  peak actuator force {np.abs(ds.actuator_force.values).max() / 1e3:.3f} kN")


if __name__ == "__main__":
    main()
