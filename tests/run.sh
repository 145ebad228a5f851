#!/usr/bin/env bash
# The whole test suite of nartplan: `bash tests/run.sh` (CI: `.ci/run`).
#
# Stages run in order; each prints a banner and ends as PASSED, FAILED or
# SKIPPED (with the reason, in capitals: nothing is skipped silently). A
# failed stage does not stop the later ones; the script prints a summary and
# exits non-zero when any stage failed. Needs no stdin; works with CI=true.
#
# To add a stage (C/C++ tests, QEMU firmware, fuzz, miri, ...): write a
# function `stage_NAME` that returns 0 on success, non-zero on failure, or
# calls `skip_stage "reason"` when it cannot run here (a missing tool, ...);
# then add a `run_stage NAME "title"` line under "Main". Each stage runs in a
# subshell with `set -euo pipefail`.
set -euo pipefail

cd "$(dirname "$0")/.."
ROOT="$(pwd)"

export CARGO_TERM_COLOR="${CARGO_TERM_COLOR:-never}"
export CARGO_INCREMENTAL="${CARGO_INCREMENTAL:-0}"
# Never wait for input.
exec </dev/null

BARE_TARGET="thumbv7em-none-eabihf"

SKIP_FILE="$(mktemp)"
trap 'rm -f "${SKIP_FILE}"' EXIT

PASSED=()
FAILED=()
SKIPPED=()

banner() {
    printf '\n==============================================================================\n'
    printf '== %s\n' "$*"
    printf '==============================================================================\n'
}

# run_stage NAME TITLE: runs stage_NAME, records the outcome, never aborts the script.
run_stage() {
    local name="$1" title="$2" start rc
    banner "STAGE ${name}: ${title}"
    : >"${SKIP_FILE}"
    start=$(date +%s)
    set +e
    ( set -euo pipefail; "stage_${name}" )
    rc=$?
    set -e
    # A skip is signalled by exit code 200 from the subshell (see skip_stage).
    local secs=$(( $(date +%s) - start ))
    if [[ $rc -eq 200 ]]; then
        SKIPPED+=("${name}")
        printf '\n!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!\n'
        printf '!!! STAGE %s SKIPPED: %s\n' "${name}" "$(cat "${SKIP_FILE}" 2>/dev/null || echo 'no reason given')"
        printf '!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!\n'
    elif [[ $rc -eq 0 ]]; then
        PASSED+=("${name}")
        printf '\n== STAGE %s PASSED (%ss)\n' "${name}" "${secs}"
    else
        FAILED+=("${name}")
        printf '\n##############################################################################\n'
        printf '### STAGE %s FAILED (exit %s, %ss)\n' "${name}" "${rc}" "${secs}"
        printf '##############################################################################\n'
    fi
}

# Inside a stage: `skip_stage "reason"` ends the stage as SKIPPED.
skip_stage() {
    printf '%s' "$*" >"${SKIP_FILE}"
    exit 200
}

have() { command -v "$1" >/dev/null 2>&1; }

# ---------------------------------------------------------------------------
# Stages
# ---------------------------------------------------------------------------

stage_setup() {
    have cargo || { echo "cargo not found: install Rust (rustup) first" >&2; return 1; }
    if have rustup; then
        local comps
        comps="$(rustup component list --installed)"
        for c in clippy rustfmt; do
            if ! grep -q "^${c}" <<<"${comps}"; then
                echo "installing rustup component ${c}"
                rustup component add "${c}"
            fi
        done
        if ! rustup target list --installed | grep -qx "${BARE_TARGET}"; then
            echo "installing rustup target ${BARE_TARGET}"
            rustup target add "${BARE_TARGET}"
        fi
    else
        echo "rustup not found: assuming clippy, rustfmt and ${BARE_TARGET} are installed"
    fi
    # System packages the C, firmware, export and reference stages need (Debian, as root).
    local pkgs=() tool pkg
    for tool_pkg in cmake:cmake pkg-config:pkg-config arm-none-eabi-gcc:gcc-arm-none-eabi \
                    qemu-system-arm:qemu-system-arm python3:python3; do
        tool="${tool_pkg%%:*}"; pkg="${tool_pkg#*:}"
        have "${tool}" || pkgs+=("${pkg}")
    done
    if have arm-none-eabi-gcc && [[ ! -d /usr/lib/arm-none-eabi/newlib ]]; then
        pkgs+=(libnewlib-arm-none-eabi)
    elif ! have arm-none-eabi-gcc; then
        pkgs+=(libnewlib-arm-none-eabi)
    fi
    if [[ ${#pkgs[@]} -ne 0 ]]; then
        if have apt-get && [[ $(id -u) -eq 0 ]]; then
            echo "installing Debian packages: ${pkgs[*]}"
            apt-get update -q
            DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${pkgs[@]}"
        else
            echo "WARNING: missing ${pkgs[*]} and cannot apt-get install them (not root or no apt-get);"
            echo "WARNING: the stages that need them will fail or say SKIPPED"
        fi
    fi
    rustc --version
    cargo --version
    cargo fmt --version
    cargo clippy --version
    if cargo nextest --version >/dev/null 2>&1; then
        cargo nextest --version | head -n1
    else
        echo "cargo-nextest not installed: the tests stage will use cargo test"
    fi
}

stage_fmt() {
    cargo fmt --all -- --check
}

stage_clippy() {
    cargo clippy --workspace --all-targets -- -D warnings
}

# run_tests ARGS...: the tests selected by ARGS with cargo-nextest, or with
# cargo test (saying so) where nextest is not installed.
run_tests() {
    if cargo nextest --version >/dev/null 2>&1; then
        cargo nextest run "$@" --no-fail-fast
    else
        echo "cargo-nextest not installed: using cargo test"
        cargo test "$@" --no-fail-fast
    fi
}

stage_tests() {
    run_tests --workspace
}

stage_small() {
    # The microcontroller capacities (feature `small`: 4 agents, 16 x 16
    # cells, 96 steps) that tests/firmware/run.sh builds for the target:
    # lints, and the core's and the C ABI's tests again (the f32-vs-f64
    # accuracy tests need 5 agents and report as skipped here).
    cargo clippy -p nartplan-core -p nartplan-ffi --features nartplan-ffi/small --all-targets -- -D warnings
    # The bare-metal code paths (full evaluation only, masked tables) as the
    # firmware builds them, linted for the target itself.
    cargo clippy -p nartplan-core --target "${BARE_TARGET}" --no-default-features --features small -- -D warnings
    run_tests -p nartplan-core -p nartplan-ffi --features nartplan-ffi/small
}

stage_doctests() {
    # nextest does not run doctests. Then the API docs, with every warning
    # (a broken or ambiguous link, a link to a private item) an error.
    cargo test --workspace --doc
    RUSTDOCFLAGS="${RUSTDOCFLAGS:-} -D warnings" cargo doc --no-deps --workspace
}

stage_bare_metal() {
    # Any accidental std or alloc use in the core fails this build.
    cargo build -p nartplan-core --target "${BARE_TARGET}" --release
}

stage_cli_smoke() {
    local mission="examples/env-a.toml" plan="examples/env-a.plan.json" missing=0
    for f in "${mission}" "${plan}"; do
        if [[ ! -f "${f}" ]]; then
            echo "ERROR: bundled example ${ROOT}/${f} is missing" >&2
            missing=1
        fi
    done
    if [[ ${missing} -ne 0 ]]; then
        echo "ERROR: the CLI smoke run needs both example files" >&2
        return 1
    fi
    cargo run --release -p nartplan-cli -- eval "${mission}" "${plan}"
}

stage_reference() {
    # An independent f64 evaluator written from SPEC.md alone
    # (tests/reference/spec_eval.py) against `nartplan eval --json --series`
    # on seeded random missions and plans and the bundled examples, and
    # against `nartplan replan` and `plan`'s rendezvous (replan.py).
    have python3 || skip_stage "PYTHON3 NOT FOUND: the reference evaluator (tests/reference) needs Python 3.11+"
    python3 -c 'import tomllib' 2>/dev/null \
        || skip_stage "PYTHON3 HAS NO tomllib ($(python3 --version 2>&1)): the reference evaluator needs Python 3.11+"
    cargo build --release -p nartplan-cli
    local target_dir="${CARGO_TARGET_DIR:-${ROOT}/target}"
    local rc=0
    python3 tests/reference/run.py --nartplan "${target_dir}/release/nartplan" || rc=1
    # `nartplan replan` (SPEC 11a) and the rendezvous of Baselines B and C
    # (SPEC 9) against the same reference; run even when run.py failed.
    python3 tests/reference/replan.py --nartplan "${target_dir}/release/nartplan" || rc=1
    return "${rc}"
}

stage_c_abi() {
    # C11 and C++17 callers, error statuses, sanitizers, double include,
    # zero heap allocations, pkg-config, CMake, the header regeneration check.
    bash tests/c/run.sh
    bash tests/cpp/run.sh
}

stage_firmware() {
    # A Cortex-M4F firmware under QEMU (mps2-an386), digests equal to the host's.
    [[ -f tests/firmware/run.sh ]] || { echo "tests/firmware/run.sh is missing" >&2; return 1; }
    bash tests/firmware/run.sh
}

stage_fuzz() {
    # Every message decoder, the mission builder, the C API and the CLI's
    # readers of users' files under libFuzzer (nightly), FUZZ_SECONDS each
    # (default 60).
    bash fuzz/run.sh "${FUZZ_SECONDS:-60}"
}

# Miri is not a stage: it takes tens of minutes here. Run it with `bash tests/miri.sh`.

# ---------------------------------------------------------------------------
# Main
# ---------------------------------------------------------------------------

T0=$(date +%s)
banner "nartplan test suite in ${ROOT} (CI=${CI:-unset})"

run_stage setup      "toolchain, components and the ${BARE_TARGET} target"
if [[ ${#FAILED[@]} -ne 0 ]]; then
    echo "setup failed: not running the other stages" >&2
else
    run_stage fmt        "cargo fmt --all -- --check"
    run_stage clippy     "cargo clippy --workspace --all-targets -- -D warnings"
    run_stage tests      "workspace tests (cargo nextest run, or cargo test)"
    run_stage small      "core and C ABI with the microcontroller capacities (feature small)"
    run_stage doctests   "cargo test --workspace --doc; cargo doc without warnings"
    run_stage bare_metal "core for ${BARE_TARGET} (no std, no alloc)"
    run_stage cli_smoke  "CLI: nartplan eval examples/env-a.toml examples/env-a.plan.json"
    run_stage reference  "SPEC.md's objective in Python (f64) against nartplan eval and replan (tests/reference/run.py, replan.py)"
    run_stage c_abi      "C and C++ callers of the C ABI (tests/c/run.sh)"
    run_stage firmware   "Cortex-M4F firmware under QEMU (tests/firmware/run.sh)"
    run_stage fuzz       "cargo-fuzz: every decoder, the C API, the CLI's file readers, ${FUZZ_SECONDS:-60}s each (fuzz/run.sh)"
fi

banner "SUMMARY ($(( $(date +%s) - T0 ))s)"
printf 'passed : %s %s\n' "${#PASSED[@]}" "${PASSED[*]:-}"
printf 'failed : %s %s\n' "${#FAILED[@]}" "${FAILED[*]:-}"
printf 'skipped: %s %s\n' "${#SKIPPED[@]}" "${SKIPPED[*]:-}"
if [[ ${#FAILED[@]} -ne 0 ]]; then
    echo "RESULT: FAILED (${FAILED[*]})"
    printf 'stages: %s passed, %s failed, %s skipped\n' "${#PASSED[@]}" "${#FAILED[@]}" "${#SKIPPED[@]}"
    exit 1
fi
echo "RESULT: OK"
printf 'stages: %s passed, %s failed, %s skipped\n' "${#PASSED[@]}" "${#FAILED[@]}" "${#SKIPPED[@]}"
