#!/usr/bin/env python3
"""Motion against the synthetic truth, per method, on a whole campaign (one run).

Processes every run of a campaign written by ``seakeep synth`` with two attitude
methods (default: the complementary filter and the aided INS), reads each run's
``motion.csv`` and the generator's ``truth.csv``, and prints per run and in all: heave
RMS error (mean removed) against max(2 cm, 2 %) and max(5 cm, 5 %) of the truth's RMS,
and the roll/pitch RMS errors, all inside the run's statistics window
(``validity.window_s``), and whether the run's check verdicts equal the truth's (a channel
``truth.json`` lists in ``exceeds`` fails, the others pass). The figures of the README's aided-INS table come from it:

    cargo build --release
    target/release/seakeep synth --gnss rtk --out /tmp/camp-rtk
    python3 benches/motion_vs_truth.py /tmp/camp-rtk
"""

import argparse
import json
import math
import subprocess
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


G = 9.80665


def tilt_bound_deg(run: Path):
    """The level error no filter observes on a straight run (README, Aided INS): roll
    ``G_yz + b_y/g``, pitch ``-(G_xz + b_x/g)`` from the accelerometer's drawn gain matrix
    and turn-on bias in ``truth.json``, in degrees (absolute)."""
    acc = json.loads((run / "truth.json").read_text())["sensors"]["accel"]
    gain, b = acc["gain"], acc["turn_on_bias"]
    roll = gain[1][2] + b[1] / G
    pitch = -(gain[0][2] + b[0] / G)
    return abs(math.degrees(roll)), abs(math.degrees(pitch))


def misalignment_deg(run: Path):
    """The level error no aiding removes even where it observes the bias: the
    accelerometer triad's tilt against the hull, roll ``G_yz``, pitch ``-G_xz``, degrees
    (absolute)."""
    gain = json.loads((run / "truth.json").read_text())["sensors"]["accel"]["gain"]
    return abs(math.degrees(gain[1][2])), abs(math.degrees(gain[0][2]))


def errors(run: Path, out: Path):
    tr = np.genfromtxt(run / "truth.csv", delimiter=",", names=True)
    mo = np.genfromtxt(out / "motion.csv", delimiter=",", names=True)
    s = json.loads((out / "summary.json").read_text())
    w, fs = s["validity"]["window_s"], s["fs_hz"]
    sl = slice(int(round(w[0] * fs)), int(round(min(w[1] * fs, len(tr), len(mo)))))
    motion = s["methods"]["motion"]
    e = {"aiding": motion.get("aiding")}
    for k in ("roll_rad", "pitch_rad"):
        d = mo[k][sl] - tr[k][sl]
        e[k] = math.degrees(math.sqrt(np.mean(d**2)))
    d = mo["heave_m"][sl] - tr["heave_m"][sl]
    d -= d.mean()
    rms_truth = math.sqrt(np.mean(tr["heave_m"][sl] ** 2))
    e["heave_m"] = math.sqrt(np.mean(d**2))
    e["within_2"] = e["heave_m"] <= max(0.02, 0.02 * rms_truth)
    e["within_5"] = e["heave_m"] <= max(0.05, 0.05 * rms_truth)
    e["bound"] = tilt_bound_deg(run)
    e["misalignment"] = misalignment_deg(run)
    # The checks' verdicts against the truth's (a channel the truth lists in `exceeds`
    # fails, the others pass).
    exceeds = set(json.loads((run / "truth.json").read_text())["exceeds"])
    e["verdicts"] = {c["channel"]: c["status"] for c in s["checks"]}
    e["verdicts_equal"] = all(
        st == ("fail" if ch in exceeds else "pass") for ch, st in e["verdicts"].items()
    )
    # Normalised error squared per channel: (RMS error / the smoothed 1σ the INS reports)²,
    # 1 for a filter whose covariance matches its errors (an approximation of the NEES:
    # the record's RMS error against the median 1σ, three of the fifteen states).
    ins = motion.get("ins")
    if ins:
        ne = [(e["roll_rad"] / math.degrees(ins["roll_std_rad"])) ** 2,
              (e["pitch_rad"] / math.degrees(ins["pitch_std_rad"])) ** 2]
        if ins.get("heave_std_m"):
            ne.append((e["heave_m"] / ins["heave_std_m"]) ** 2)
        e["nees"] = ne
        e["nis"] = ins.get("nis_mean")
    return e


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("campaign", type=Path)
    ap.add_argument("--methods", default="complementary,ins")
    ap.add_argument("--out", type=Path, default=Path("/tmp/seakeep-motion-vs-truth"))
    ap.add_argument("--tilt-target", type=float, default=0.02,
                    help="roll/pitch RMS error target, deg (the MRU 5 data sheet's 0.02)")
    args = ap.parse_args()
    exe = ROOT / "target" / "release" / "seakeep"
    methods = args.methods.split(",")
    rows = []
    for run in sorted(p for p in args.campaign.iterdir() if (p / "trial.toml").exists()):
        res = {}
        for m in methods:
            out = args.out / m / run.name
            subprocess.run(
                [exe, "process", run / "trial.toml", "--out", out, "--attitude", m,
                 "--no-platform", "--no-fail", "--series", "csv", "--no-replay"],
                check=True, capture_output=True,
            )
            res[m] = errors(run, out)
        rows.append((run.name, res))
        print(run.name[:28].ljust(28), "  ".join(
            f"{m}: heave {r['heave_m']:.3f} m roll {r['roll_rad']:.3f} pitch {r['pitch_rad']:.3f} deg"
            for m, r in res.items()))
    for m in methods:
        col = [r[m] for _, r in rows]
        print(
            f"{m}: heave within max(2 cm, 2 %) {sum(c['within_2'] for c in col)} of {len(col)}, "
            f"within max(5 cm, 5 %) {sum(c['within_5'] for c in col)}; roll/pitch RMS error "
            f"median {np.median([c['roll_rad'] for c in col]):.3f} / "
            f"{np.median([c['pitch_rad'] for c in col]):.3f} deg, max "
            f"{max(c['roll_rad'] for c in col):.3f} / {max(c['pitch_rad'] for c in col):.3f}; "
            f"within {args.tilt_target} deg {sum(c['roll_rad'] <= args.tilt_target for c in col)}"
            f" / {sum(c['pitch_rad'] <= args.tilt_target for c in col)}; aiding "
            f"{sorted({str(c['aiding']) for c in col})}"
        )
        differ = [(name, r[m]["verdicts"]) for name, r in rows if not r[m]["verdicts_equal"]]
        print(f"  verdicts equal to the truth's on {len(col) - len(differ)} of {len(col)}"
              + "".join(f"; {name[:6]} {v}" for name, v in differ))
        # Against the unobservable level error each run's drawn accelerometer errors set.
        for i, axis in enumerate(("roll", "pitch")):
            k = axis + "_rad"
            ratio = [c[k] / c["bound"][i] for c in col]
            within = [name for (name, r), q in zip(rows, ratio) if q <= 1.25]
            print(
                f"  {axis}: RMS error within 1.25x the unobservable bound on {len(within)} of "
                f"{len(col)} (ratio median {np.median(ratio):.2f}, max {max(ratio):.2f}); "
                f"below the bound on {sum(q < 1.0 for q in ratio)}; median bound "
                f"{np.median([c['bound'][i] for c in col]):.3f} deg"
            )
            # Where the aiding observes the bias, the error tends to the misalignment
            # alone, which is larger than the bound where the two have opposite signs.
            wide = [c[k] / max(c["bound"][i], c["misalignment"][i]) for c in col]
            print(
                f"  {axis}: within 1.25x max(bound, misalignment) on "
                f"{sum(q <= 1.25 for q in wide)} of {len(col)}; misses "
                + ", ".join(f"{name[:6]} {q:.2f}" for (name, _), q in zip(rows, wide) if q > 1.25)
            )
        nees = [c["nees"] for c in col if "nees" in c]
        if nees:
            names = ["roll", "pitch", "heave"]
            parts = []
            for j in range(max(len(x) for x in nees)):
                v = [x[j] for x in nees if len(x) > j]
                parts.append(f"{names[j]} median {np.median(v):.2f} "
                             f"(within 0.5..2 on {sum(0.5 <= q <= 2.0 for q in v)} of {len(v)})")
            print("  normalised error squared (RMS error over the smoothed 1-sigma)^2: "
                  + "; ".join(parts))
            nis = [c["nis"] for c in col if c.get("nis") is not None]
            if nis:
                print(f"  NIS mean of the GNSS updates: median {np.median(nis):.2f}, "
                      f"range {min(nis):.2f}..{max(nis):.2f}")


if __name__ == "__main__":
    main()
