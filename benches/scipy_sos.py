#!/usr/bin/env python3
"""Benchmark scipy.signal.sosfilt / sosfiltfilt against seakeep's SOS filter.

Usage (from the repository root):

    python3 benches/scipy_sos.py [--samples 10000000] [--repeats 3] [--no-rust] [--keep DIR]

Steps:
  (a) design cheby1(4, 0.5, [0.5, 5], 'bandpass', fs=200, output='sos')  -> 4 sections,
      written to SOS.json as a bare JSON array of rows [[b0, b1, b2, a0, a1, a2], ...];
  (b) generate a seeded float64 signal (normal noise + sines) and write it raw,
      little-endian, no header, to SIGNAL.f64;
  (c) time scipy.signal.sosfilt and sosfiltfilt (best of --repeats, time.perf_counter);
  (d) run ours:
        cargo bench --quiet --bench sos_throughput -- \
            --sos SOS.json --input SIGNAL.f64 --repeats R
      which must print one JSON line
        {"sosfilt_ns_per_sample_section": a, "sosfiltfilt_ns_per_sample_section": b,
         "checksum_sosfilt": s1, "checksum_sosfiltfilt": s2}
      (checksum = sum of the output samples) and compare the checksums with scipy's;
  (e) print a table: scipy ns/sample/section, seakeep ns/sample/section, ratio.

Convention for both implementations: ns/sample/section = best_time / (n_input_samples
* n_sections).  For sosfiltfilt this counts the *input* length once, although the work
is two passes over n + 2*padlen samples (so it is roughly 2x the sosfilt figure).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import scipy
import scipy.signal as sig

REPO = Path(__file__).resolve().parent.parent
EXAMPLE = "sos_throughput"
SEED = 12345
FS = 200.0
CHECK_RTOL = 1e-6


def example_present() -> bool:
    return (REPO / "benches" / f"{EXAMPLE}.rs").is_file()


def make_signal(n: int) -> np.ndarray:
    rng = np.random.default_rng(SEED)
    t = np.arange(n, dtype=np.float64) / FS
    x = rng.standard_normal(n)
    x += 1.5 * np.sin(2 * np.pi * 0.3 * t)
    x += 0.8 * np.sin(2 * np.pi * 2.1 * t + 0.4)
    x += 0.3 * np.sin(2 * np.pi * 11.0 * t)
    return np.ascontiguousarray(x, dtype="<f8")


def best_of(fn, repeats: int):
    best, out = math.inf, None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        dt = time.perf_counter() - t0
        best = min(best, dt)
    return best, out


def checksum_ok(ours: float, y: np.ndarray) -> tuple[bool, str]:
    """Relative 1e-6 on the sum; a band-pass output sums to nearly zero, so the
    tolerance also gets a floor of 1e-9 * sum|y| (sum order / FMA differences)."""
    ref = float(np.sum(y))
    l1 = float(np.sum(np.abs(y)))
    diff = abs(ours - ref)
    tol = CHECK_RTOL * abs(ref) + 1e-9 * l1
    rel = diff / abs(ref) if ref != 0 else math.inf
    return diff <= tol, f"scipy {ref:.12g}  ours {ours:.12g}  |diff| {diff:.3g} (rel {rel:.3g}, tol {tol:.3g})"


def run_ours(sos_path: Path, sig_path: Path, repeats: int):
    cargo = shutil.which("cargo")
    if cargo is None:
        return None, "cargo not found on PATH"
    cmd = [cargo, "bench", "--quiet", "--bench", EXAMPLE, "--",
           "--sos", str(sos_path), "--input", str(sig_path), "--repeats", str(repeats)]
    print("running:", " ".join(cmd), flush=True)
    try:
        proc = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
    except OSError as e:
        return None, f"could not run cargo: {e}"
    if proc.returncode != 0:
        return None, f"cargo exited with {proc.returncode}:\n{proc.stderr.strip()}"
    for line in reversed(proc.stdout.strip().splitlines()):
        line = line.strip()
        if line.startswith("{"):
            try:
                return json.loads(line), None
            except json.JSONDecodeError:
                pass
    return None, f"no JSON line in the bench's output:\n{proc.stdout}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--samples", type=int, default=10_000_000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--no-rust", action="store_true", help="only time scipy")
    ap.add_argument("--keep", type=Path, default=None,
                    help="write SOS.json / SIGNAL.f64 here and keep them (default: temp dir)")
    args = ap.parse_args()
    if args.samples < 1000 or args.repeats < 1:
        ap.error("--samples must be >= 1000 and --repeats >= 1")

    print(f"numpy {np.__version__}, scipy {scipy.__version__}, python {sys.version.split()[0]}")
    print("note: OPENBLAS_*/OMP_* variables do not matter here: scipy's sosfilt is a "
          "single-threaded C loop, no BLAS.")

    # (a) design
    sos = sig.cheby1(4, 0.5, [0.5, 5.0], btype="bandpass", fs=FS, output="sos")
    n_sec = sos.shape[0]
    assert n_sec == 4, sos.shape

    tmp = None
    if args.keep is not None:
        work = args.keep
        work.mkdir(parents=True, exist_ok=True)
    else:
        tmp = tempfile.TemporaryDirectory(prefix="seakeep-sosbench-")
        work = Path(tmp.name)
    try:
        sos_path = work / "SOS.json"
        sig_path = work / "SIGNAL.f64"
        sos_path.write_text(json.dumps([[float(v) for v in row] for row in sos]) + "\n")

        # (b) signal
        x = make_signal(args.samples)
        sig_path.write_bytes(x.tobytes())
        n = x.size
        print(f"design: cheby1(4, 0.5 dB, [0.5, 5] Hz, bandpass, fs={FS:g}) -> {n_sec} sections")
        print(f"signal: {n} samples float64 ({x.nbytes / 1e6:.1f} MB), repeats {args.repeats}")

        # (c) scipy timings
        sig.sosfilt(sos, x[:1000])  # warm-up
        t_f, y_f = best_of(lambda: sig.sosfilt(sos, x), args.repeats)
        t_ff, y_ff = best_of(lambda: sig.sosfiltfilt(sos, x), args.repeats)
        scipy_f = t_f / (n * n_sec) * 1e9
        scipy_ff = t_ff / (n * n_sec) * 1e9
        print(f"scipy sosfilt     best {t_f * 1e3:9.2f} ms")
        print(f"scipy sosfiltfilt best {t_ff * 1e3:9.2f} ms")

        # (d) ours
        ours, why = None, None
        if args.no_rust:
            why = "--no-rust given"
        elif not example_present():
            why = (f"benches/{EXAMPLE}.rs is absent: the Rust side is not written yet, "
                   "showing scipy figures only")
        else:
            ours, why = run_ours(sos_path, sig_path, args.repeats)

        all_ok = True
        if ours is not None:
            try:
                ok1, msg1 = checksum_ok(float(ours["checksum_sosfilt"]), y_f)
                ok2, msg2 = checksum_ok(float(ours["checksum_sosfiltfilt"]), y_ff)
                ours_f = float(ours["sosfilt_ns_per_sample_section"])
                ours_ff = float(ours["sosfiltfilt_ns_per_sample_section"])
            except (KeyError, TypeError, ValueError) as e:
                print(f"seakeep output is malformed ({e!r}): {ours}")
                ours, why = None, "malformed output"
            else:
                print(f"checksum sosfilt     {'OK  ' if ok1 else 'FAIL'} {msg1}")
                print(f"checksum sosfiltfilt {'OK  ' if ok2 else 'FAIL'} {msg2}")
                all_ok = ok1 and ok2

        # (e) table
        print()
        print(f"{'function':<14}{'scipy ns/samp/sec':>20}{'seakeep ns/samp/sec':>22}{'scipy/seakeep':>16}")
        rows = [("sosfilt", scipy_f, None if ours is None else ours_f),
                ("sosfiltfilt", scipy_ff, None if ours is None else ours_ff)]
        for name, s_v, o_v in rows:
            o_txt = "-" if o_v is None else f"{o_v:.3f}"
            r_txt = "-" if (o_v is None or o_v <= 0) else f"{s_v / o_v:.2f}x"
            print(f"{name:<14}{s_v:>20.3f}{o_txt:>22}{r_txt:>16}")
        if ours is None:
            print(f"\nseakeep not run: {why}")
        elif not all_ok:
            print("\nWARNING: checksums differ - the two implementations did not do the same work")
            return 1
        if args.keep is not None:
            print(f"\ninputs kept in {work}")
        return 0
    finally:
        if tmp is not None:
            tmp.cleanup()


if __name__ == "__main__":
    sys.exit(main())
