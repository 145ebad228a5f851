#!/usr/bin/env bash
# C and C++ tests of the C ABI (libnartplan, include/nartplan.h):
#
#   bash tests/c/run.sh
#
# Steps (each prints its commands; a failed step does not stop the others;
# the script ends with "N passed, M failed[, K skipped]" and exits non-zero
# when any step failed):
#   header      regenerate include/nartplan.h with cbindgen 0.29.4 (installed
#               with `cargo install --locked` if missing) and diff it; check the
#               version macros against Cargo.toml
#   example     the C11 and C++17 examples plan environment A through the C API;
#               their digest must equal the Rust API's (ffi/examples/env_a_digest.rs)
#   cli         the same against `nartplan plan ... --json`, if the CLI has `plan`
#   errors      every documented error status (NULL, small buffers, bad enums,
#               indices, NaN, wrong order), nothing crashes
#   guards      the call guards: calls from a progress callback on its own
#               planner and from a second thread get NART_WRONG_STATE and the
#               outer plan is intact; double free / deinit get
#               NART_INVALID_HANDLE; SIZE_MAX lengths get their statuses
#   capacity_link  a program compiled with -DNART_CAPACITY_SMALL does not link
#               against the default library (nor one without it against a
#               `small` library); the matching pairs link and run
#   messages    missions, plans and knowledge encoded on one planner and loaded
#               on another (same bytes, paths, J); compact form; damaged,
#               truncated and misdirected messages get their statuses
#   geo         the geographic frame and MAVLink waypoints (tests/c/geo.c):
#               frame set and read back, MISSION_ITEM_INT seq/frame/command and
#               x/y against the rounding of the WGS84 waypoints, statuses;
#               plain and under -fsanitize=address,undefined
#   replan      replanning at a rendezvous (s0 = 30): the past kept, never worse
#               over the rest, a lost UAV, known visits, an updated POC map,
#               cancellation, determinism, every bad input's status
#   flight      the flight loop (tests/c/flight.c): three UAVs of environment A,
#               each with its own planner and flight agent; two meet, exchange
#               knowledge and deltas as bytes and replan: same digest and paths,
#               pasts and the non-member's path unchanged; a third merges later;
#               every error path (NULLs, wrong mission, members, truncated);
#               tests/c/flight.cpp: the same meeting through nart::flight
#   helpers     the mission getters, UAV states from telemetry and the all-meet
#               rendezvous helper against hand-worked values
#   stack       the stack of init, build, load/encode mission, evaluate and
#               replan, measured on a painted thread stack, within the
#               header's bounds (tests/c/stack.c)
#   sanitizers  errors, guards, messages, replan, flight, helpers and example again under
#               -fsanitize=address,undefined
#   include     the header from two C++ (and two C) translation units linked together
#   noalloc     zero heap calls in init/build/plan/read/evaluate, in the
#               message encoders and loaders and in the replan (malloc --wrap)
#   pkgconfig   the example built with `pkg-config --cflags --libs nartplan`
#   cmake       the example built through ffi/cmake/nartplanConfig.cmake
#   bare_metal  the library for thumbv7em-none-eabihf without std
# Outputs go to target/c-tests/; the libraries are cargo's, in
# ${CARGO_TARGET_DIR:-target}. Needs cargo, a C11 and a C++17 compiler
# (CC, CXX; default gcc, g++); pkg-config and cmake steps are skipped, loudly,
# without those tools.
set -euo pipefail

cd "$(dirname "$0")/../.."
ROOT="$(pwd)"
OUT="${ROOT}/target/c-tests"
CC="${CC:-gcc}"
CXX="${CXX:-g++}"
CBINDGEN_VERSION="0.29.4"
BARE_TARGET="thumbv7em-none-eabihf"
WARN=(-Wall -Wextra -Werror -pedantic)
TARGET_DIR="${CARGO_TARGET_DIR:-${ROOT}/target}"
LIB="${TARGET_DIR}/release/libnartplan.a"
exec </dev/null
mkdir -p "${OUT}"

SUITE=c-tests
# shellcheck source=tests/lib.sh
source "${ROOT}/tests/lib.sh"

# ---------------------------------------------------------------------------
# Build once: the static library, its link line, the Rust reference digest.
# ---------------------------------------------------------------------------

build_ffi
echo "link line: ${LIB} ${NATIVE_LIBS}"
echo "Rust API digest (target/c-tests/digest-rust.txt):"
cat "${OUT}/digest-rust.txt"

# cc_c OUTPUT SOURCES... [FLAGS...]: C11 with every warning an error, linked statically.
cc_c() {
    local out="$1"
    shift
    run "${CC}" -std=c11 "${WARN[@]}" -I"${ROOT}/include" "$@" "${LIB}" "${NATIVE[@]}" -o "${out}"
}
cc_cxx() {
    local out="$1"
    shift
    run "${CXX}" -std=c++17 "${WARN[@]}" -I"${ROOT}/include" "$@" "${LIB}" "${NATIVE[@]}" -o "${out}"
}
same_digest() {
    if diff -u "${OUT}/digest-rust.txt" "$1"; then
        echo "identical to the Rust API's digest: $1"
    else
        echo "ERROR: $1 differs from the Rust API's digest (diff above)" >&2
        return 1
    fi
}

# ---------------------------------------------------------------------------
# Steps
# ---------------------------------------------------------------------------

step_header() {
    local have=""
    if command -v cbindgen >/dev/null 2>&1; then
        have="$(cbindgen --version | awk '{print $2}')"
    fi
    if [[ "${have}" != "${CBINDGEN_VERSION}" ]]; then
        echo "cbindgen ${CBINDGEN_VERSION} not found (have: '${have:-none}'): installing it"
        run cargo install cbindgen --version "${CBINDGEN_VERSION}" --locked
    fi
    run cbindgen --version
    run cbindgen --quiet --config ffi/cbindgen.toml --crate nartplan-ffi --output "${OUT}/nartplan.h"
    if ! diff -u include/nartplan.h "${OUT}/nartplan.h"; then
        echo "ERROR: include/nartplan.h is stale; regenerate it with:" >&2
        echo "  cbindgen --config ffi/cbindgen.toml --crate nartplan-ffi --output include/nartplan.h" >&2
        return 1
    fi
    echo "include/nartplan.h is what cbindgen ${CBINDGEN_VERSION} generates"
    grep -q "Generated by cbindgen ${CBINDGEN_VERSION}" include/nartplan.h
    grep -q "do not edit" include/nartplan.h
    # The version macros against Cargo.toml (cargo pkgid ends in @MAJOR.MINOR.PATCH).
    local version major minor patch
    version="$(cargo pkgid -p nartplan-ffi | sed 's/.*@//')"
    IFS=. read -r major minor patch <<<"${version}"
    grep -qx "#define NART_VERSION_MAJOR ${major}" include/nartplan.h
    grep -qx "#define NART_VERSION_MINOR ${minor}" include/nartplan.h
    grep -qx "#define NART_VERSION_PATCH ${patch}" include/nartplan.h
    cat >"${OUT}/version.c" <<EOF
#include <stdio.h>
#include <string.h>
#include "nartplan.h"
int main(void) {
    if (strcmp(NART_VERSION, "${version}") != 0) { printf("NART_VERSION is %s\n", NART_VERSION); return 1; }
    if (strcmp(nart_version(), "${version}") != 0) { printf("nart_version() is %s\n", nart_version()); return 1; }
    return 0;
}
EOF
    cc_c "${OUT}/version" "${OUT}/version.c"
    run "${OUT}/version"
    echo "NART_VERSION, NART_VERSION_MAJOR/MINOR/PATCH and nart_version() are ${version}, as in Cargo.toml"
}

step_example() {
    # The README's example is this very file.
    awk '/^```c$/{on=1; next} /^```$/{on=0} on' README.md >"${OUT}/readme-example.c"
    if ! diff -u tests/c/example.c "${OUT}/readme-example.c"; then
        echo "ERROR: the example in README.md differs from tests/c/example.c" >&2
        return 1
    fi
    echo "README.md's example is tests/c/example.c"
    cc_c "${OUT}/example" tests/c/example.c
    run "${OUT}/example" >"${OUT}/digest-c.txt"
    same_digest "${OUT}/digest-c.txt"
    cc_cxx "${OUT}/example-cxx" tests/c/example.cpp
    run "${OUT}/example-cxx" >"${OUT}/digest-cxx.txt"
    same_digest "${OUT}/digest-cxx.txt"
}

step_cli() {
    if ! cargo run -q --release -p nartplan-cli -- plan --help >/dev/null 2>&1; then
        skip "the CLI has no 'plan' command yet: the C digest was checked against the Rust API only"
    fi
    run cargo run -q --release -p nartplan-cli -- plan examples/env-a.toml --seed 7 --budget 20000 --chains 15 \
        --json --quiet >"${OUT}/cli.json"
    command -v python3 >/dev/null 2>&1 || skip "python3 is needed to read the CLI's JSON"
    # Compares the CLI's J (f32 bits) and paths (as cell indices y * 16 + x) with the digest.
    run python3 - "${OUT}/cli.json" "${OUT}/digest-rust.txt" <<'EOF'
import json, struct, sys
doc = json.load(open(sys.argv[1]))
digest = open(sys.argv[2]).read().splitlines()
want_j = next(l.split()[1] for l in digest if l.startswith("J "))
want_paths = [l.split(":", 1)[1].split() for l in digest if l.startswith("uav ")]
j = doc["metrics"]["J"]
got_j = "0x%08x" % struct.unpack("<I", struct.pack("<f", j))[0]
print("CLI J = %r (%s); C and Rust J bits %s" % (j, got_j, want_j))
got_paths = [[str(y * 16 + x) for x, y in a["cells"]] for a in doc["agents"] if a["kind"] == "uav"]
print("CLI paths equal the C and Rust paths: %s" % (got_paths == want_paths))
sys.exit(0 if got_j == want_j and got_paths == want_paths else 1)
EOF
}

step_errors() {
    cc_c "${OUT}/errors" tests/c/errors.c -DNART_HAS_HEAP
    run "${OUT}/errors"
}

step_guards() {
    cc_c "${OUT}/guards" tests/c/guards.c -DNART_HAS_HEAP -pthread
    run "${OUT}/guards"
}

# A program taking a planner and a replan scratch (and a heap planner), for
# the capacity-set link check.
write_capacity_probe() {
    cat >"${OUT}/capacity.c" <<'EOF'
#include <stdio.h>
#include "nartplan.h"
static _Alignas(NART_PLANNER_ALIGN_MAX) unsigned char mem[NART_PLANNER_SIZE_MAX];
static _Alignas(NART_REPLAN_SCRATCH_ALIGN_MAX) unsigned char smem[NART_REPLAN_SCRATCH_SIZE_MAX];
int main(void) {
    nart_mission_config cfg;
    nart_planner *p = NULL, *h = NULL;
    nart_replan_scratch *s = NULL;
    nart_metrics m;
    if (nart_capacity_set() != NART_CAPACITY_SET) return 1;
    nart_mission_config_default(&cfg);
    if (nart_planner_init(mem, sizeof mem, &cfg, &p) != NART_OK) return 2;
    if (nart_replan_scratch_init(smem, sizeof smem, &s) != NART_OK) return 3;
    if (nart_planner_new(&cfg, &h) != NART_OK) return 4;
    if (nart_evaluate(p, &m) != NART_WRONG_STATE) return 5;
    if (nart_planner_free(h) != NART_OK || nart_planner_deinit(p) != NART_OK) return 6;
    if (nart_replan_scratch_deinit(s) != NART_OK) return 7;
    printf("capacity set %u: NART_MAX_CELLS %d, planner %zu bytes\n", (unsigned)NART_CAPACITY_SET,
           NART_MAX_CELLS, nart_planner_size());
    return 0;
}
EOF
}

# must_not_link NAME LIB FLAGS...: the probe compiled with FLAGS must fail to
# link against LIB, on an undefined nart_planner_init (or _small).
must_not_link() {
    local name="$1" lib="$2"
    shift 2
    printf '+ %s\n' "${CC} -std=c11 ... $* ${OUT}/capacity.c ${lib} (must not link)" >&2
    if "${CC}" -std=c11 "${WARN[@]}" -I"${ROOT}/include" "$@" -DNART_HAS_HEAP "${OUT}/capacity.c" \
        "${lib}" "${NATIVE[@]}" -o "${OUT}/${name}" 2>"${OUT}/${name}.log"; then
        echo "ERROR: ${name}: a program of the other capacity set linked" >&2
        return 1
    fi
    grep -q "undefined reference to .nart_planner_init" "${OUT}/${name}.log" || {
        cat "${OUT}/${name}.log"
        echo "ERROR: ${name}: the link failed, but not on nart_planner_init*" >&2
        return 1
    }
    grep "undefined reference" "${OUT}/${name}.log" | sed 's/.*undefined/undefined/' | sort -u
    echo "${name}: does not link, as it must"
}

step_capacity_link() {
    # The host library with the microcontroller capacities, in its own target dir.
    local small_dir="${TARGET_DIR}/c-tests-small"
    CARGO_TARGET_DIR="${small_dir}" run cargo rustc --release -p nartplan-ffi --lib --features small \
        --crate-type staticlib
    local small_lib="${small_dir}/release/libnartplan.a"
    write_capacity_probe
    must_not_link small-header-default-lib "${LIB}" -DNART_CAPACITY_SMALL
    must_not_link default-header-small-lib "${small_lib}"
    cc_c "${OUT}/capacity-default" "${OUT}/capacity.c" -DNART_HAS_HEAP
    run "${OUT}/capacity-default"
    run "${CC}" -std=c11 "${WARN[@]}" -I"${ROOT}/include" -DNART_CAPACITY_SMALL -DNART_HAS_HEAP \
        "${OUT}/capacity.c" "${small_lib}" "${NATIVE[@]}" -o "${OUT}/capacity-small"
    run "${OUT}/capacity-small"
}

step_messages() {
    cc_c "${OUT}/messages" tests/c/messages.c
    run "${OUT}/messages"
}

step_geo() {
    cc_c "${OUT}/geo" tests/c/geo.c
    run "${OUT}/geo" | tail -n 1
    local san=(-g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
    printf 'int main(void) { return 0; }\n' >"${OUT}/geo-san-probe.c"
    if ! "${CC}" "${san[@]}" "${OUT}/geo-san-probe.c" -o "${OUT}/geo-san-probe" 2>/dev/null ||
        ! "${OUT}/geo-san-probe"; then
        skip "ran without sanitizers: ${CC} cannot build or run -fsanitize=address,undefined programs"
    fi
    export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
    export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
    cc_c "${OUT}/geo-san" tests/c/geo.c "${san[@]}"
    run "${OUT}/geo-san" | tail -n 1
}

step_replan() {
    cc_c "${OUT}/replan" tests/c/replan.c
    run "${OUT}/replan"
}

step_flight() {
    cc_c "${OUT}/flight" tests/c/flight.c
    run "${OUT}/flight"
    cc_cxx "${OUT}/flight-cxx" tests/c/flight.cpp
    run "${OUT}/flight-cxx"
}

step_stack() {
    cc_c "${OUT}/stack" tests/c/stack.c -pthread
    run "${OUT}/stack"
}

step_helpers() {
    cc_c "${OUT}/helpers" tests/c/helpers.c
    run "${OUT}/helpers"
}

step_sanitizers() {
    printf 'int main(void) { return 0; }\n' >"${OUT}/san.c"
    if ! "${CC}" -fsanitize=address,undefined "${OUT}/san.c" -o "${OUT}/san" 2>/dev/null ||
        ! "${OUT}/san"; then
        skip "${CC} cannot build or run -fsanitize=address,undefined programs on this host"
    fi
    local san=(-g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
    export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
    export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
    cc_c "${OUT}/errors-san" tests/c/errors.c -DNART_HAS_HEAP "${san[@]}"
    run "${OUT}/errors-san" | tail -n 1
    cc_c "${OUT}/guards-san" tests/c/guards.c -DNART_HAS_HEAP -pthread "${san[@]}"
    run "${OUT}/guards-san" | tail -n 1
    cc_c "${OUT}/messages-san" tests/c/messages.c "${san[@]}"
    run "${OUT}/messages-san" | tail -n 1
    cc_c "${OUT}/replan-san" tests/c/replan.c "${san[@]}"
    run "${OUT}/replan-san" | tail -n 1
    cc_c "${OUT}/flight-san" tests/c/flight.c "${san[@]}"
    run "${OUT}/flight-san" | tail -n 1
    cc_cxx "${OUT}/flight-cxx-san" tests/c/flight.cpp "${san[@]}"
    run "${OUT}/flight-cxx-san" | tail -n 1
    cc_c "${OUT}/helpers-san" tests/c/helpers.c "${san[@]}"
    run "${OUT}/helpers-san" | tail -n 1
    cc_c "${OUT}/example-san" tests/c/example.c "${san[@]}"
    run "${OUT}/example-san" >"${OUT}/digest-san.txt"
    same_digest "${OUT}/digest-san.txt"
    cc_cxx "${OUT}/example-cxx-san" tests/c/example.cpp "${san[@]}"
    run "${OUT}/example-cxx-san" >"${OUT}/digest-cxx-san.txt"
    same_digest "${OUT}/digest-cxx-san.txt"
}

step_include() {
    cc_cxx "${OUT}/tu-cxx" tests/c/tu_a.cpp tests/c/tu_b.cpp
    run "${OUT}/tu-cxx"
    cc_c "${OUT}/tu-c" tests/c/tu_c.c tests/c/tu_d.c
    run "${OUT}/tu-c"
}

step_noalloc() {
    local wrap="-Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=free"
    wrap+=",--wrap=posix_memalign,--wrap=aligned_alloc,--wrap=memalign"
    cc_c "${OUT}/noalloc" tests/c/noalloc.c -DNART_HAS_HEAP "${wrap}"
    run "${OUT}/noalloc"
}

step_pkgconfig() {
    command -v pkg-config >/dev/null 2>&1 || skip "pkg-config is not installed"
    local version
    version="$(cargo pkgid -p nartplan-ffi | sed 's/.*@//')"
    mkdir -p "${OUT}/pkgconfig"
    # A .pc pointing at the build tree: the header in include/, the library in target/release/.
    run sed -e "s|@PREFIX@|${ROOT}|" -e "s|@LIBDIR@|${TARGET_DIR}/release|" \
        -e "s|@INCLUDEDIR@|${ROOT}/include|" -e "s|@VERSION@|${version}|" \
        -e "s|@LIBS_PRIVATE@|${NATIVE_LIBS}|" ffi/nartplan.pc.in
    sed -e "s|@PREFIX@|${ROOT}|" -e "s|@LIBDIR@|${TARGET_DIR}/release|" \
        -e "s|@INCLUDEDIR@|${ROOT}/include|" -e "s|@VERSION@|${version}|" \
        -e "s|@LIBS_PRIVATE@|${NATIVE_LIBS}|" ffi/nartplan.pc.in >"${OUT}/pkgconfig/nartplan.pc"
    export PKG_CONFIG_PATH="${OUT}/pkgconfig"
    run pkg-config --modversion nartplan
    [[ "$(pkg-config --modversion nartplan)" == "${version}" ]]
    local cflags libs
    cflags="$(pkg-config --cflags nartplan)"
    libs="$(pkg-config --libs nartplan)"
    echo "pkg-config --cflags: ${cflags}"
    echo "pkg-config --libs:   ${libs}"
    # -L target/release -lnartplan picks the shared library there (libnartplan.so).
    # shellcheck disable=SC2086
    run "${CC}" -std=c11 "${WARN[@]}" ${cflags} tests/c/example.c ${libs} -o "${OUT}/example-pc"
    # Its SONAME is libnartplan.so.0 (ffi/build.rs): the name the loader looks for.
    ln -sf libnartplan.so "${TARGET_DIR}/release/libnartplan.so.0"
    LD_LIBRARY_PATH="${TARGET_DIR}/release" run "${OUT}/example-pc" >"${OUT}/digest-pc.txt"
    same_digest "${OUT}/digest-pc.txt"
    # And statically, with the private libraries: pkg-config --static.
    libs="$(pkg-config --static --libs nartplan)"
    # shellcheck disable=SC2086
    run "${CC}" -std=c11 "${WARN[@]}" ${cflags} tests/c/example.c \
        -Wl,-Bstatic -lnartplan -Wl,-Bdynamic ${libs/-lnartplan/} -o "${OUT}/example-pc-static"
    run "${OUT}/example-pc-static" >"${OUT}/digest-pc-static.txt"
    same_digest "${OUT}/digest-pc-static.txt"
}

step_cmake() {
    command -v cmake >/dev/null 2>&1 || skip "cmake is not installed"
    rm -rf "${OUT}/cmake"
    run cmake -S tests/c/cmake -B "${OUT}/cmake" -DCMAKE_C_COMPILER="${CC}" \
        -DNARTPLAN_LIBRARY="${LIB}" >"${OUT}/cmake.log" ||
        { cat "${OUT}/cmake.log"; return 1; }
    run cmake --build "${OUT}/cmake"
    run "${OUT}/cmake/example" >"${OUT}/digest-cmake.txt"
    same_digest "${OUT}/digest-cmake.txt"
}

step_bare_metal() {
    if command -v rustup >/dev/null 2>&1 && ! rustup target list --installed | grep -qx "${BARE_TARGET}"; then
        run rustup target add "${BARE_TARGET}"
    fi
    # The C firmware's static library (with the bundled panic handler) ...
    run cargo build -p nartplan-ffi --release --lib --target "${BARE_TARGET}" --no-default-features
    # ... and the rlib of a Rust firmware that brings its own handler.
    RUSTFLAGS="--cfg nartplan_own_panic_handler" CARGO_TARGET_DIR="${ROOT}/target/c-tests/own-handler" \
        run cargo rustc -p nartplan-ffi --release --lib --target "${BARE_TARGET}" \
        --no-default-features --crate-type rlib
    local a="${TARGET_DIR}/${BARE_TARGET}/release/libnartplan.a"
    run ls -l "${a}"
    if command -v arm-none-eabi-gcc >/dev/null 2>&1; then
        run arm-none-eabi-gcc -std=c11 "${WARN[@]}" -mcpu=cortex-m4 -mthumb -mfloat-abi=hard \
            -mfpu=fpv4-sp-d16 -fshort-enums -I"${ROOT}/include" -c tests/c/tu_d.c -o "${OUT}/tu_d-arm.o"
    else
        echo "arm-none-eabi-gcc not installed: the header was not compiled for the target"
    fi
}

step header
step example
step cli
step errors
step guards
step capacity_link
step messages
step geo
step replan
step flight
step helpers
step stack
step sanitizers
step include
step noalloc
step pkgconfig
step cmake
step bare_metal

summary
