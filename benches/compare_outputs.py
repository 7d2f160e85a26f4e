#!/usr/bin/env python3
"""Compare two `seakeep demo`/`batch` output directories file by file.

Usage: python3 benches/compare_outputs.py BEFORE AFTER

Every file under BEFORE must exist under AFTER with the same bytes, except that
lines holding `"input_hash"` are left out of JSON files before the comparison
(the hash covers the executable by design, so a rebuilt binary changes it). Files
only in AFTER are listed too. Exits 1 on any difference. Standard library only.
"""
import hashlib
import pathlib
import sys


def digest(path: pathlib.Path) -> str:
    data = path.read_bytes()
    if path.suffix == ".json":
        data = b"\n".join(l for l in data.split(b"\n") if b'"input_hash"' not in l)
    return hashlib.sha256(data).hexdigest()


def files(root: pathlib.Path) -> dict:
    return {p.relative_to(root): p for p in sorted(root.rglob("*")) if p.is_file()}


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    before, after = (pathlib.Path(a) for a in sys.argv[1:])
    a, b = files(before), files(after)
    differ = [r for r in a if r in b and digest(a[r]) != digest(b[r])]
    missing = [r for r in a if r not in b]
    extra = [r for r in b if r not in a]
    kinds: dict = {}
    for r in a:
        kinds.setdefault(r.name if r.parent.name != "figures" else "figures/*", [0, 0])
        kinds[r.name if r.parent.name != "figures" else "figures/*"][0] += 1
    for r in differ:
        kinds[r.name if r.parent.name != "figures" else "figures/*"][1] += 1
    for name, (n, d) in sorted(kinds.items()):
        print(f"{name:24} {n:5} files, {n - d - sum(1 for m in missing if m.name == name):5} identical")
    for label, rows in (("differ", differ), ("missing after", missing), ("only after", extra)):
        for r in rows[:20]:
            print(f"{label}: {r}")
        if len(rows) > 20:
            print(f"{label}: ... {len(rows) - 20} more")
    print(f"{len(a)} files before, {len(b)} after: {len(differ)} differ, "
          f"{len(missing)} missing, {len(extra)} new")
    return 1 if differ or missing or extra else 0


if __name__ == "__main__":
    sys.exit(main())
