#!/usr/bin/env python3
"""Peak resident memory of `seakeep ingest` against its input's size (issue 15, bounded
memory), on two files:

  * the >= 500 MB, 200 Hz IMU log of `benches/ingest_vs_pandas.py` (written once to
    $TMPDIR/seakeep-bench/imu_big.csv by that script's writer);
  * a copy of its first --jump-mb MB whose clock jumps by 1e6 s after a tenth of the rows
    (before the fix: a 2e8-sample grid, 9.8 GB resident, then an abort).

Each runs as a child process; its peak RSS is the kernel's (getrusage of the children,
ru_maxrss), so the figure includes everything the process mapped and allocated.

    pip install numpy pandas
    cargo build --release
    python3 benches/ingest_memory.py [--mb 520] [--jump-mb 50] [--exe target/release/seakeep]
"""

import argparse
import resource
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benches"))

from ingest_vs_pandas import big_log, write_trial  # noqa: E402


def with_jump(src: Path, dst: Path, mb: int) -> None:
    """The first `mb` MB of `src` (whole lines), the clock 1e6 s later after a tenth."""
    lines = []
    with open(src) as f:
        header = f.readline()
        size = len(header)
        for line in f:
            size += len(line)
            lines.append(line)
            if size >= mb * 1_000_000:
                break
    cut = len(lines) // 10
    with open(dst, "w") as f:
        f.write(header)
        f.writelines(lines[:cut])
        for line in lines[cut:]:
            t, rest = line.split(",", 1)
            f.write(f"{float(t) + 1e6:.9f},{rest}")


def peak_rss_mb(cmd: list) -> tuple:
    """Runs `cmd` in a fresh child; (exit code, its peak RSS in MB, its stderr's last line)."""
    # A fresh Python child per measurement: RUSAGE_CHILDREN keeps the maximum over all
    # children waited for, so each figure is measured in its own process.
    probe = (
        "import resource, subprocess, sys;"
        "r = subprocess.run(sys.argv[1:], capture_output=True, text=True);"
        "print(r.returncode, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss,"
        " (r.stderr.strip().splitlines() or [''])[-1][:200], sep='\\t')"
    )
    out = subprocess.run([sys.executable, "-c", probe, *cmd], capture_output=True, text=True, check=True)
    code, kb, last = out.stdout.rstrip("\n").split("\t", 2)
    return int(code), int(kb) / 1024.0, last


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--mb", type=int, default=520)
    ap.add_argument("--jump-mb", type=int, default=50)
    ap.add_argument("--exe", default=str(ROOT / "target" / "release" / "seakeep"))
    args = ap.parse_args()
    big = big_log(args.mb)
    work = big.parent
    jump = work / "imu_jump.csv"
    if not jump.exists():
        with_jump(big, jump, args.jump_mb)
    print(f"{'file':<16} {'input MB':>9} {'peak RSS MB':>12} {'RSS / input':>12}  exit  last line")
    for name, log in [("imu_big.csv", big), ("imu_jump.csv", jump)]:
        t = write_trial(work / f"{log.stem}.toml", "memory", log)
        out = work / f"{log.stem}.parquet"
        code, rss, last = peak_rss_mb([args.exe, "ingest", str(t), "-o", str(out)])
        size = log.stat().st_size / 1e6
        print(f"{name:<16} {size:>9.1f} {rss:>12.1f} {rss / size:>12.2f}  {code:>4}  {last}")
        out.unlink(missing_ok=True)


if __name__ == "__main__":
    main()
