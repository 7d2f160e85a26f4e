#!/usr/bin/env bash
# The long fuzz run (fuzz/README.md): each target named (default: all) in turn for
# SECONDS seconds (or its own, as TARGET:SECONDS), in libFuzzer's fork mode (a crash, OOM or timeout is saved under
# fuzz/artifacts/<target>/ and the run goes on), then its final stats line is appended to
# fuzz/stats.txt. Run two of these side by side on two cores, each with its own targets.
#
#   fuzz/run.sh 600 csv_fast cdr:300 trial_toml
#
# Memory is bounded twice: libFuzzer's -rss_limit_mb (an input whose run passes 2 GiB is
# an OOM crash) and a 6 GiB address-space limit (a single huge allocation fails at once
# instead of taking the machine's memory: an abort, a crash).
set -euo pipefail
cd "$(dirname "$0")"
seconds=${1:?seconds per target}
shift
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
    mapfile -t targets < <(ls fuzz_targets | sed 's/\.rs$//')
fi
# Inputs larger than a reader's fixtures teach nothing more and run slower.
max_len() {
    case $1 in
        mcap) echo 262144 ;;
        csv_trial | csv_polars | nmea | json_messages | mcap_cdr | washout_csv) echo 32768 ;;
        *) echo 16384 ;;
    esac
}
ulimit -v 6291456
export RAYON_NUM_THREADS=1
for spec in "${targets[@]}"; do
    t=${spec%%:*}
    secs=$seconds
    [ "$spec" != "$t" ] && secs=${spec#*:}
    mkdir -p "corpus/$t" "artifacts/$t"
    log="artifacts/$t/fuzz.log"
    cargo +nightly fuzz run -O -s none --codegen-units 16 "$t" "corpus/$t" "seeds/$t" -- \
        -max_len="$(max_len "$t")" -rss_limit_mb=2048 -malloc_limit_mb=2048 -timeout=20 \
        -max_total_time="$secs" -fork=1 -ignore_crashes=1 -ignore_ooms=1 \
        -ignore_timeouts=1 -print_final_stats=1 >"$log" 2>&1 || true
    last=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
    crashes=$(find "artifacts/$t" -name 'crash-*' -o -name 'oom-*' -o -name 'timeout-*' | wc -l)
    echo "$t: ${last:-no stats} | artifacts: $crashes" | tee -a stats.txt
done
