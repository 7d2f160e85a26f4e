#!/usr/bin/env python3
"""Golden vectors for seakeep's washout channels, made with scipy only.

    python3 tests/golden/gen_washout.py

Writes washout_channels.json beside this script: for each case, a deterministic
acceleration (or rate) input, and the washout's outputs computed the long way round with
scipy: the high-pass designed by scipy.signal (bilinear, pre-warped, as seakeep's DSP
layer), applied with scipy.signal.sosfilt from rest, then integrated once or twice by the
trapezoid rule (scipy.integrate.cumulative_trapezoid, with a zero sample before the first
so that the integrators start from rest as a causal filter does). seakeep instead cancels
the integrators' poles against the high-pass's zeros at z = 1 and runs one filter per
output: the two must agree to rounding. Floats go through json (exact round trip).
"""

import json
from pathlib import Path

import numpy as np
import scipy
import scipy.signal as sig
from scipy.integrate import cumulative_trapezoid

OUT = Path(__file__).resolve().parent
FS = 50.0
N = 1000

# (name, family, order, cutoff_hz, ripple_db, integrations)
CASES = [
    ("heave-cheby1-3-0.25hz", "cheby1", 3, 0.25, 0.5, 2),
    ("heave-butter-4-0.4hz", "butter", 4, 0.4, None, 2),
    ("rotation-cheby1-2-0.1hz", "cheby1", 2, 0.1, 1.0, 1),
    ("rotation-butter-1-0.05hz", "butter", 1, 0.05, None, 1),
]


def design(family, order, cutoff, ripple):
    if family == "butter":
        return sig.butter(order, cutoff, "highpass", fs=FS, output="sos")
    return sig.cheby1(order, ripple, cutoff, "highpass", fs=FS, output="sos")


def integrate(x):
    dt = 1.0 / FS
    return cumulative_trapezoid(np.concatenate([[0.0], x]), dx=dt, initial=0.0)[1:]


def main():
    t = np.arange(N) / FS
    rng = np.random.default_rng(8)
    # A multisine with a step in it: band content and a sustained part.
    x = (0.8 * np.sin(2 * np.pi * 0.3 * t) + 0.5 * np.sin(2 * np.pi * 1.1 * t + 1.0)
         + 0.3 * rng.standard_normal(N) + np.where(t > 10.0, 1.0, 0.0))
    cases = []
    for name, family, order, cutoff, ripple, m in CASES:
        hp = sig.sosfilt(design(family, order, cutoff, ripple), x)
        once = integrate(hp)
        case = {"name": name, "family": family, "order": order, "cutoff_hz": cutoff,
                "ripple_db": ripple, "integrations": m, "highpass": hp.tolist(),
                "once": once.tolist()}
        if m == 2:
            case["twice"] = integrate(once).tolist()
        cases.append(case)
    doc = {"generator": "tests/golden/gen_washout.py", "scipy": scipy.__version__,
           "numpy": np.__version__, "fs_hz": FS, "input": x.tolist(), "cases": cases}
    (OUT / "washout_channels.json").write_text(json.dumps(doc))


if __name__ == "__main__":
    main()
