#!/usr/bin/env python3
"""The aided INS beside smsfusion on the same input, one run.

Writes a 300-s, 100-Hz aided input (the kind of ``tests/golden/gen_ins.py``'s
``ins_aided``: IMU with biases and noise, 10 Hz position, velocity and heading aiding, a
1 Hz gravity reference) in the golden format, times smsfusion's ``AidedINS`` inside its
``FixedIntervalSmoother`` (covariance smoothing on) on it, runs ``cargo bench --bench
ins`` on the same file and prints both and their ratios (wall clock on both sides; the
bench also prints its thread CPU time, steadier when the machine is shared). The bench
times seakeep's filter with the covariance carried every sample (smsfusion's filter, the
one the golden vectors check) and between updates (the toolkit's default).

    pip install smsfusion==1.9.1 numpy scipy
    python3 benches/ins_vs_smsfusion.py [--seconds 300]
"""

import argparse
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "golden"))

import gen_ins  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=300.0)
    args = ap.parse_args()
    n = int(args.seconds * gen_ins.FS)
    out = Path(tempfile.mkdtemp(prefix="seakeep-ins-bench-"))
    # Warm-up (numba compilation), then the timed run on the input the file holds.
    p, f, w, a, _ = gen_ins.make_aided(500)
    gen_ins.run(p, f, w, a, vru=False, store=False)
    p, f, w, a, tru = gen_ins.make_aided(n)
    *_, (t_fwd, t_bwd), _ = gen_ins.run(p, f, w, a, vru=False, store=False)
    sms = 1e9 * (t_fwd + t_bwd) / n
    print(
        f"smsfusion {gen_ins.SMSFUSION_VERSION}, {n} samples: forward {1e9 * t_fwd / n:.0f} "
        f"ns/sample, RTS {1e9 * t_bwd / n:.0f} ns/sample, total {sms:.0f} ns/sample"
    )
    gen_ins.golden("ins_bench", p, f, w, a, tru, vru=False, out_dir=out)
    path = out / "ins_bench.json"
    res = subprocess.run(
        ["cargo", "bench", "--bench", "ins", "--", str(path)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    )
    print(res.stdout.strip())
    for what, ours in re.findall(r"covariance ([^,]+), [^:]*: .*total (\d+) ns/sample", res.stdout):
        print(f"ratio, covariance {what}: seakeep is {sms / float(ours):.1f}x smsfusion's per-sample time")


if __name__ == "__main__":
    main()
