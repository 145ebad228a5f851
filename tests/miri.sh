#!/usr/bin/env bash
# Runs nartplan-core's tests under Miri (the interpreter that detects
# undefined behaviour), with proptest cut to a few cases. Separate from the
# main test command: Miri is 100-1000x slower than native code.
#
#   tests/miri.sh              # the core's unit tests, the bindings' smoke and guard tests
#   tests/miri.sh all          # ... and the message tests (tens of minutes)
#   tests/miri.sh -p nartplan-core --test wire   # any cargo test selection
#
# Installs the nightly toolchain's miri and rust-src components if missing.
# Needs -Zmiri-disable-isolation: proptest reads the environment and the
# working directory (its failure-persistence files).
set -euo pipefail
cd "$(dirname "$0")/.."

if ! rustup toolchain list | grep -q '^nightly'; then
    rustup toolchain install nightly --profile minimal
fi
if ! rustup +nightly component list --installed 2>/dev/null | grep -q '^miri'; then
    rustup +nightly component add miri rust-src
fi

export MIRIFLAGS="${MIRIFLAGS:--Zmiri-disable-isolation}"
export PROPTEST_CASES="${PROPTEST_CASES:-4}"

# The core's unit tests; the bindings' end-to-end smoke test (init into
# caller memory, build, plan, read, evaluate, encode, deinit: every unsafe
# path of a normal session). `all` adds the message tests (their heaviest
# cases are cut or ignored under cfg(miri)); the other targets build full
# missions and run annealing chains, far too slow under Miri.
selections=("-p nartplan-core --lib" "-p nartplan-ffi --test miri_smoke" "-p nartplan-ffi --test guards")
if [ "${1:-}" = "all" ]; then
    selections+=("-p nartplan-core --test wire")
elif [ "$#" -gt 0 ]; then
    selections=("$*")
fi

for sel in "${selections[@]}"; do
    echo "== miri: cargo +nightly miri test $sel"
    start=$(date +%s)
    # shellcheck disable=SC2086
    cargo +nightly miri test $sel
    echo "== miri: $sel passed in $(( $(date +%s) - start ))s"
done
