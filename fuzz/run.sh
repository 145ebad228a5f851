#!/usr/bin/env bash
# Runs every fuzz target (nartplan's message decoders, the fragment
# reassembler, the C API, its in-flight calls and its geographic calls and
# helpers, the CLI's readers of users' files) for N seconds each
# (default 60), installing cargo-fuzz and the nightly toolchain if missing.
# The committed seeds in fuzz/corpus/<target>/ are read, never written: new
# inputs go to a scratch corpus under fuzz/target/. A crash fails the script
# and leaves its input in fuzz/artifacts/<target>/.
#
#   fuzz/run.sh [seconds]
set -euo pipefail
secs="${1:-60}"
here="$(cd "$(dirname "$0")" && pwd)"
cd "$here"

if ! rustup toolchain list | grep -q '^nightly'; then
    rustup toolchain install nightly --profile minimal
fi
if ! cargo +nightly fuzz --version >/dev/null 2>&1; then
    cargo install cargo-fuzz --locked
fi

targets=(envelope decode_mission decode_plan decode_knowledge decode_plan_delta build_mission reassemble c_api flight geo host_files)

# host_files' seeds: the repository's own example files, each after the byte
# that picks its reader (0 mission, 1 plan, 2 GeoJSON area, 3 .plan area,
# 4 radio file, 5 POC points).
seed_host_files() {
    local dir="$1" root="$here/.."
    seed() { { printf "\\x$1"; cat "$root/$2"; } >"$dir/$3"; }
    seed 00 examples/env-a.toml mission-env-a
    seed 00 examples/real-size.toml mission-real-size
    seed 01 examples/env-a.plan.json plan-env-a
    seed 02 examples/search-area.geojson area-search
    seed 02 host-cli/tests/fixtures/square_hole.geojson area-square-hole
    seed 03 host-cli/tests/fixtures/survey.plan plan-survey
    seed 04 examples/radio-lora.toml radio-lora
    seed 05 examples/search-poc.geojson poc-search
}

for t in "${targets[@]}"; do
    scratch="$here/target/scratch-corpus/$t"
    mkdir -p "$scratch" "$here/corpus/$t"
    if [ "$t" = host_files ]; then
        seed_host_files "$scratch"
    fi
    echo "== fuzz $t for ${secs}s"
    start=$(date +%s)
    log="$here/target/scratch-corpus/$t.log"
    set +e
    cargo +nightly fuzz run "$t" "$scratch" "$here/corpus/$t" -- \
        -max_total_time="$secs" -print_final_stats=1 >"$log" 2>&1
    status=$?
    set -e
    grep -E 'Done [0-9]+ runs|stat::number_of_executed_units|stat::average_exec_per_sec|ERROR|panicked|SUMMARY|deadly signal|Test unit written' "$log" || true
    echo "== $t: exit $status after $(( $(date +%s) - start ))s"
    if [ "$status" -ne 0 ]; then
        echo "fuzz target $t failed: see fuzz/artifacts/$t/" >&2
        exit "$status"
    fi
done
echo "all ${#targets[@]} fuzz targets ran ${secs}s each without a crash"
