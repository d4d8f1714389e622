#!/usr/bin/env bash
# Coverage-guided fuzzing of aerie's parsers and command paths on stable Rust: builds the
# targets in fuzz/ with libFuzzer's instrumentation (scripts/fuzz-rustc passes the flags
# `cargo fuzz -s none` would), runs each for a bounded time from its seed corpus, and prints
# inputs tried and crashes found per target. Exits non-zero if any target crashed, hung
# (a unit over 30 s: CI machines are shared) or allocated past 2 GiB.
#
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]     (default 30 s, every target)
#
# 0 seconds skips fuzzing (libFuzzer would read 0 as "no limit").
#
# Seeds in fuzz/seeds/ are read, never written: what the fuzzer learns goes to a scratch
# corpus under out/fuzz/ (AERIE_FUZZ_OUT), with any crashing input beside it.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-30}"
shift || true
if ! [[ "$seconds" =~ ^[0-9]+$ ]]; then
    echo "fuzz: seconds per target must be a whole number, not ${seconds@Q}" >&2
    exit 2
fi
if [[ "$seconds" -eq 0 ]]; then
    echo "fuzz: 0 seconds per target: skipped"
    exit 0
fi
all=(ltl_infix ltl_prefix indoor_command outdoor_command world_ron osm_xml pbf_file pbf_block
    drone_csv landmark_json floor_map)
targets=("$@")
if [[ ${#targets[@]} -eq 0 ]]; then
    targets=("${all[@]}")
fi
for t in "${targets[@]}"; do
    if [[ " ${all[*]} " != *" $t "* ]]; then
        echo "fuzz: unknown target ${t@Q}; targets are: ${all[*]}" >&2
        exit 2
    fi
done
out="${AERIE_FUZZ_OUT:-$PWD/out/fuzz}"
target_dir="${AERIE_CI_CACHE:+$AERIE_CI_CACHE/fuzz-target}"
export CARGO_TARGET_DIR="${target_dir:-$PWD/fuzz/target}"
export RUSTC_WRAPPER="$PWD/scripts/fuzz-rustc"
export CARGO_INCREMENTAL=0
build_start=$SECONDS
(cd fuzz && cargo build --release --locked --bins)
echo "fuzz build: $((SECONDS - build_start)) s"
mkdir -p "$out"
failed=0
printf '%-16s %8s %12s %10s  %s\n' target seconds inputs inputs/s result >"$out/summary.txt"
for t in "${targets[@]}"; do
    corpus="$out/corpus/$t"
    crashes="$out/crashes/$t"
    mkdir -p "$corpus" "$crashes"
    log="$out/$t.log"
    status=0
    "$CARGO_TARGET_DIR/release/$t" "$corpus" "fuzz/seeds/$t" \
        -max_total_time="$seconds" -timeout=30 -rss_limit_mb=2048 -max_len=8192 \
        -print_final_stats=1 -artifact_prefix="$crashes/" >"$log" 2>&1 || status=$?
    inputs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || true)
    inputs="${inputs:-0}"
    if [[ $status -eq 0 ]]; then
        result="0 crashes"
    else
        failed=1
        result="CRASH (exit $status): $(ls "$crashes" | head -3 | tr '\n' ' ')see $log"
    fi
    printf '%-16s %8s %12s %10s  %s\n' "$t" "$seconds" "$inputs" "$((inputs / seconds))" \
        "$result" >>"$out/summary.txt"
done
cat "$out/summary.txt"
exit $failed
