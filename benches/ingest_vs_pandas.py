#!/usr/bin/env python3
"""Ingest of a >= 500 MB CSV log by seakeep beside pandas.read_csv on the same file.

    python3 benches/ingest_vs_pandas.py [--mb 520] [--repeats 3] [--exe target/release/seakeep]

Writes (once) a 200 Hz IMU log of 7 float columns to $TMPDIR/seakeep-bench/imu_big.csv,
a trial for it, then times
  * pandas.read_csv(path) (default C engine, all columns), best of --repeats;
  * seakeep's full `ingest::load` of the trial (numeric CSV read of the 7 columns, unit and
    frame conversion, every quality check, time-base fit, frame build), best of --repeats,
    through the harness=false bench `benches/ingest_csv.rs` (`cargo bench`, bench profile);
and prints both and the ratio pandas / seakeep. Target: >= 3.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parent.parent


# The log's columns as canonical channels (az = +g at rest: FLU).
CHANNELS = [
    ("accel_x", "ax", "m/s^2"),
    ("accel_y", "ay", "m/s^2"),
    ("accel_z", "az", "m/s^2"),
    ("gyro_x", "gx", "rad/s"),
    ("gyro_y", "gy", "rad/s"),
    ("gyro_z", "gz", "rad/s"),
]


def big_log(mb: int) -> Path:
    """The scratch folder's `imu_big.csv` of at least `mb` MB, written when missing."""
    work = Path(os.environ.get("TMPDIR", tempfile.gettempdir())) / "seakeep-bench"
    work.mkdir(parents=True, exist_ok=True)
    log = work / "imu_big.csv"
    if not log.exists() or log.stat().st_size < mb * 1_000_000:
        print(f"writing {log} ({mb} MB) ...", file=sys.stderr)
        write_log(log, mb)
    return log


def write_trial(path: Path, trial_id: str, log: Path) -> Path:
    """A trial `trial_id` of `log` (its time column and six IMU channels) at `path`."""
    channels = "\n".join(f'{c} = {{ column = "{s}", unit = "{u}" }}' for c, s, u in CHANNELS)
    path.write_text(
        f'id = "{trial_id}"\n[[source]]\npath = "{log}"\nformat = "csv"\nframe = "FLU"\n'
        f'time = {{ column = "time_s", unit = "s" }}\n[source.channels]\n{channels}\n'
    )
    return path


def write_log(path: Path, mb: int) -> None:
    rows_per_chunk = 500_000
    rng = np.random.default_rng(1)
    written = 0
    k0 = 0
    with open(path, "w") as f:
        f.write("time_s,ax,ay,az,gx,gy,gz\n")
        while written < mb * 1_000_000:
            k = np.arange(k0, k0 + rows_per_chunk)
            t = k / 200.0
            df = pd.DataFrame(
                {
                    "time_s": t,
                    "ax": 0.3 * np.sin(2 * np.pi * 0.7 * t) + 0.02 * rng.standard_normal(len(k)),
                    "ay": 0.2 * np.sin(2 * np.pi * 1.1 * t) + 0.02 * rng.standard_normal(len(k)),
                    "az": 9.80665 + 1.5 * np.sin(2 * np.pi * 1.5 * t) + 0.02 * rng.standard_normal(len(k)),
                    "gx": 0.2 * np.sin(2 * np.pi * 0.4 * t) + 0.002 * rng.standard_normal(len(k)),
                    "gy": 0.1 * np.cos(2 * np.pi * 0.6 * t) + 0.002 * rng.standard_normal(len(k)),
                    "gz": 0.05 * np.sin(2 * np.pi * 0.2 * t) + 0.002 * rng.standard_normal(len(k)),
                }
            )
            text = df.to_csv(header=False, index=False, float_format="%.9f")
            f.write(text)
            written += len(text)
            k0 += rows_per_chunk


def time_cli(exe: str, trial: Path, repeats: int) -> dict:
    """Best wall time of `exe ingest trial --json` (process start included), and its report."""
    best = float("inf")
    report = {}
    for _ in range(max(repeats, 1)):
        start = time.perf_counter()
        out = subprocess.run([exe, "ingest", str(trial), "--json"], capture_output=True, text=True, check=True)
        best = min(best, time.perf_counter() - start)
        report = json.loads(out.stdout)
    return {"seconds": best, "rows": report["samples"], "findings": len(report["findings"])}


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--mb", type=int, default=520)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--exe", help="time `EXE ingest TRIAL` (a built seakeep binary) instead of the bench harness")
    args = ap.parse_args()

    log = big_log(args.mb)
    size_mb = log.stat().st_size / 1e6
    trial = write_trial(log.parent / "trial.toml", "bench", log)

    if args.exe:
        ours = time_cli(args.exe, trial, args.repeats)
    else:
        out = subprocess.run(["cargo", "bench", "--quiet", "--bench", "ingest_csv", "--", str(trial), str(args.repeats)],
                             cwd=ROOT, capture_output=True, text=True, check=True)
        ours = json.loads(out.stdout.strip().splitlines()[-1])

    best_pd = float("inf")
    for _ in range(args.repeats):
        start = time.perf_counter()
        df = pd.read_csv(log)
        best_pd = min(best_pd, time.perf_counter() - start)
        rows = len(df)
        del df

    print(f"file: {log} ({size_mb:.0f} MB, {rows} rows, 7 columns)")
    print(f"pandas.read_csv        : {best_pd:8.3f} s  (best of {args.repeats}, pandas {pd.__version__})")
    print(f"seakeep ingest::load   : {ours['seconds']:8.3f} s  (best of {args.repeats}, {'CLI ' + args.exe if args.exe else 'bench harness'}, "
          f"{ours['rows']} rows, {ours['findings']} findings)")
    if ours.get("read_seconds") is not None:
        print(f"  of which the reader   : {ours['read_seconds']:8.3f} s  (numeric_csv::read of all 7 columns alone; "
              f"pandas / reader = {best_pd / ours['read_seconds']:.2f} x)")
    print(f"ratio pandas / seakeep : {best_pd / ours['seconds']:8.2f} x  (target >= 3)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
