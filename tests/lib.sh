# Shared by the step-based test scripts (tests/c/run.sh, tests/cpp/run.sh):
# source it after setting SUITE (the name printed with each step) and OUT
# (the output directory), with the repository root as the working directory.
#
#   run CMD...        prints the command on stderr, then runs it
#   step NAME         runs step_NAME in a subshell with errexit and records it
#                     as passed, failed, or skipped (exit 200, see skip)
#   skip REASON...    inside a step: ends it as skipped, saying why, loudly
#   build_ffi         builds the release C library and the Rust reference
#                     digest once; sets NATIVE (the link line's system
#                     libraries, as rustc reports them) and writes
#                     ${OUT}/digest-rust.txt
#   summary           prints the step lists and "N passed, M failed, K
#                     skipped"; its status is non-zero when a step failed

run() {
    printf '+ %s\n' "$*" >&2
    "$@"
}

PASSED=()
FAILED=()
SKIPPED=()
SKIP_NOTE="${OUT}/.skip"

step() {
    local name="$1" rc
    printf '\n=== %s: %s\n' "${SUITE}" "${name}"
    rm -f "${SKIP_NOTE}"
    set +e
    ( set -euo pipefail; "step_${name}" )
    rc=$?
    set -e
    if [[ ${rc} -eq 0 ]]; then
        PASSED+=("${name}")
        printf '=== %s: PASSED\n' "${name}"
    elif [[ ${rc} -eq 200 ]]; then
        SKIPPED+=("${name}")
        printf '=== %s: SKIPPED (%s)\n' "${name}" "$(cat "${SKIP_NOTE}" 2>/dev/null)"
    else
        FAILED+=("${name}")
        printf '=== %s: FAILED (exit %s)\n' "${name}" "${rc}"
    fi
}

skip() {
    printf '%s' "$*" >"${SKIP_NOTE}"
    printf 'SKIPPED: %s\n' "$*"
    exit 200
}

build_ffi() {
    local target_dir="${CARGO_TARGET_DIR:-$(pwd)/target}" libs
    printf '=== %s: build\n' "${SUITE}"
    # The system libraries the Rust standard library needs, as rustc reports
    # them (before the plain build, whose artifacts the tests then use).
    printf '+ %s\n' "cargo rustc --release -p nartplan-ffi --lib --crate-type staticlib -- --print native-static-libs" >&2
    libs="$(cargo rustc --release -p nartplan-ffi --lib --crate-type staticlib -- \
        --print native-static-libs 2>&1 | sed -n 's/.*native-static-libs: //p' | tail -n1)"
    run cargo build --release -p nartplan-ffi --lib --example env_a_digest
    if [[ -z "${libs}" ]]; then
        libs="-lpthread -ldl -lm"
        echo "rustc did not print native-static-libs: using the documented ${libs}"
    fi
    NATIVE_LIBS="${libs}"
    read -r -a NATIVE <<<"${libs}"
    run "${target_dir}/release/examples/env_a_digest" >"${OUT}/digest-rust.txt"
}

summary() {
    printf '\n=== %s summary\n' "${SUITE}"
    printf 'passed : %s\n' "${PASSED[*]:-}"
    printf 'failed : %s\n' "${FAILED[*]:-}"
    printf 'skipped: %s\n' "${SKIPPED[*]:-}"
    printf '%s passed, %s failed, %s skipped\n' "${#PASSED[@]}" "${#FAILED[@]}" "${#SKIPPED[@]}"
    [[ ${#FAILED[@]} -eq 0 ]]
}
