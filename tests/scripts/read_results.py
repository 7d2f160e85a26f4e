#!/usr/bin/env python3
"""A processed run read with the tools its users have: ``series.parquet`` with pandas
(through pyarrow) and ``replay.mcap`` with the official Python ``mcap`` reader.

    pip install pandas pyarrow mcap
    python3 tests/scripts/read_results.py reports/runs/hsb-01-ss1-25kn-head

Prints the table's shape, metadata and a few statistics, and each replay topic's schema
and message count; checks that the replay's counts are those of its summary section, that
messages come in time order, and that the first and last ``/motion`` heave equal the
table's (to the replay's 6 significant digits). Exits 1 on a mismatch.
"""

import json
import sys
from pathlib import Path

import pandas as pd
import pyarrow.parquet as pq
from mcap.reader import make_reader

SERIES_HZ = 25.0  # seakeep::batch::replay::SERIES_HZ


def main(run: Path) -> int:
    table = pq.read_table(run / "series.parquet")
    kv = pq.ParquetFile(run / "series.parquet").metadata.metadata or {}
    meta = {k.decode(): v.decode() for k, v in kv.items() if k.decode().startswith("seakeep.")}
    df = table.to_pandas()
    print(f"series.parquet: {df.shape[0]} rows x {df.shape[1]} columns, {meta}")
    inside = df[df["valid"]]
    peak = f"{1e3 * inside['heave_m'].abs().max():.1f} mm" if len(inside) else "none (no valid sample)"
    print(f"  valid samples {len(inside)}; heave peak {peak};"
          f" force1 max {df['force1_n'].max():.0f} N (null outside the platform's samples:"
          f" {df['force1_n'].isna().sum()})")

    failures = []
    with open(run / "replay.mcap", "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        counts = summary.statistics.channel_message_counts
        seen, last_time, motion = {}, 0, []
        # In time order across topics, as a player reads it (the chunk index merges the
        # topics' chunks).
        for schema, channel, message in reader.iter_messages(log_time_order=True):
            seen[channel.topic] = seen.get(channel.topic, 0) + 1
            if message.log_time < last_time:
                failures.append(f"{channel.topic}: message at {message.log_time} ns after {last_time} ns")
            last_time = message.log_time
            if channel.topic == "/motion":
                motion.append(json.loads(message.data)["heave_m"])
        for cid, ch in sorted(summary.channels.items()):
            schema = summary.schemas[ch.schema_id]
            count = counts.get(cid, 0)
            print(f"  {ch.topic:<16} {schema.name:<24} {count:>6} messages")
            if seen.get(ch.topic, 0) != count or count == 0:
                failures.append(f"{ch.topic}: {seen.get(ch.topic, 0)} messages read, {count} in the summary")
    every = round(float(meta["seakeep.fs_hz"]) / SERIES_HZ)
    heave = df["heave_m"].to_numpy()
    k_last = (len(heave) - 1) // every * every
    for what, got, want in [("first", motion[0], heave[0]), ("last", motion[-1], heave[k_last])]:
        if abs(got - float(want)) > 5e-6 * abs(float(want)):
            failures.append(f"/motion {what} heave {got} vs the table's {want}")
    for msg in failures:
        print("MISMATCH:", msg)
    return 1 if failures else 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    sys.exit(main(Path(sys.argv[1])))
