#!/usr/bin/env bash
# Tests of the C++17 wrapper (include/nartplan.hpp) and of the installed
# library (the top-level CMakeLists.txt):
#
#   bash tests/cpp/run.sh
#
# Steps (a failed step does not stop the others; the script ends with
# "N passed, M failed, K skipped" and exits non-zero when any step failed):
#   readme      the C++ example of ffi/README.md is tests/cpp/example.cpp
#   example     tests/cpp/example.cpp plans environment A through the wrapper;
#               its digest must equal the Rust API's (ffi/examples/env_a_digest.rs),
#               itself equal to the C example's (tests/c/run.sh)
#   wrapper     tests/cpp/wrapper.cpp with exceptions, with -fno-exceptions and
#               with -DNART_HPP_NO_EXCEPTIONS (result types, exceptions on):
#               results equal the C API's bit for bit, errors, moves, progress
#   sanitizers  wrapper (both builds) and example under -fsanitize=address,undefined
#   include     nartplan.hpp in two translation units linked together
#   install     cmake --install into a temporary prefix; files, symlinks, SONAME;
#               a C and a C++ program built against the prefix only, with
#               pkg-config and with find_package(nartplan 0.1), shared and static
#   buildtree   find_package(nartplan 0.1) from the build tree's ffi/cmake (not 0.2)
# Outputs go to $CARGO_TARGET_DIR/cpp-tests (default target/cpp-tests). Needs
# cargo, a C11 and a C++17 compiler (CC, CXX; default gcc, g++); the install
# step needs cmake, pkg-config and readelf (skipped, loudly, without them).
set -euo pipefail

cd "$(dirname "$0")/../.."
ROOT="$(pwd)"
TARGET="${CARGO_TARGET_DIR:-${ROOT}/target}"
OUT="${TARGET}/cpp-tests"
CC="${CC:-gcc}"
CXX="${CXX:-g++}"
WARN=(-Wall -Wextra -Werror -pedantic)
LIB="${TARGET}/release/libnartplan.a"
exec </dev/null
mkdir -p "${OUT}"

SUITE=cpp-tests
# shellcheck source=tests/lib.sh
source "${ROOT}/tests/lib.sh"

# The same build commands as tests/c/run.sh (so that one does not rebuild the other's).
build_ffi

cc_cxx() {
    local out="$1"
    shift
    run "${CXX}" -std=c++17 "${WARN[@]}" -I"${ROOT}/include" "$@" "${LIB}" "${NATIVE[@]}" -o "${out}"
}
# links_shared EXE yes|no: whether EXE needs libnartplan.so.0 (its SONAME) at run time.
links_shared() {
    readelf -d "$1" >"${OUT}/readelf.txt"
    if grep -q 'Shared library: \[libnartplan.so.0\]' "${OUT}/readelf.txt"; then
        [[ "$2" == yes ]] || { echo "ERROR: $1 needs libnartplan.so.0 (linked shared)" >&2; return 1; }
        echo "$1 is linked to libnartplan.so.0"
    else
        [[ "$2" == no ]] || { echo "ERROR: $1 does not need libnartplan.so.0" >&2; return 1; }
        grep -q libnartplan "${OUT}/readelf.txt" && { echo "ERROR: $1 needs another libnartplan" >&2; return 1; }
        echo "$1 is linked statically"
    fi
}
same_digest() {
    if diff -u "${OUT}/digest-rust.txt" "$1"; then
        echo "identical to the Rust API's digest: $1"
    else
        echo "ERROR: $1 differs from the Rust API's digest (diff above)" >&2
        return 1
    fi
}

step_readme() {
    awk '/^```cpp$/{on=1; next} /^```$/{on=0} on' ffi/README.md >"${OUT}/readme-example.cpp"
    if ! diff -u tests/cpp/example.cpp "${OUT}/readme-example.cpp"; then
        echo "ERROR: the C++ example in ffi/README.md differs from tests/cpp/example.cpp" >&2
        return 1
    fi
    echo "ffi/README.md's C++ example is tests/cpp/example.cpp"
}

step_example() {
    cc_cxx "${OUT}/example" tests/cpp/example.cpp
    run "${OUT}/example" >"${OUT}/digest-example.txt"
    same_digest "${OUT}/digest-example.txt"
}

step_wrapper() {
    cc_cxx "${OUT}/wrapper" tests/cpp/wrapper.cpp -DNART_HAS_HEAP
    run "${OUT}/wrapper" | grep -v '^     comparing'
    cc_cxx "${OUT}/wrapper-noexc" tests/cpp/wrapper.cpp -DNART_HAS_HEAP -fno-exceptions
    run "${OUT}/wrapper-noexc" | grep -v '^     comparing'
    # Result types chosen with exceptions on: a throwing callback is still rethrown.
    cc_cxx "${OUT}/wrapper-result" tests/cpp/wrapper.cpp -DNART_HAS_HEAP -DNART_HPP_NO_EXCEPTIONS
    run "${OUT}/wrapper-result" | grep -v '^     comparing'
}

step_sanitizers() {
    printf 'int main() { return 0; }\n' >"${OUT}/san.cpp"
    if ! "${CXX}" -fsanitize=address,undefined "${OUT}/san.cpp" -o "${OUT}/san" 2>/dev/null ||
        ! "${OUT}/san"; then
        skip "${CXX} cannot build or run -fsanitize=address,undefined programs on this host"
    fi
    local san=(-g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
    export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
    export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
    cc_cxx "${OUT}/wrapper-san" tests/cpp/wrapper.cpp -DNART_HAS_HEAP "${san[@]}"
    run "${OUT}/wrapper-san" | tail -n 1
    cc_cxx "${OUT}/wrapper-noexc-san" tests/cpp/wrapper.cpp -DNART_HAS_HEAP -fno-exceptions "${san[@]}"
    run "${OUT}/wrapper-noexc-san" | tail -n 1
    cc_cxx "${OUT}/example-san" tests/cpp/example.cpp "${san[@]}"
    run "${OUT}/example-san" >"${OUT}/digest-example-san.txt"
    same_digest "${OUT}/digest-example-san.txt"
}

step_include() {
    cc_cxx "${OUT}/tu" tests/cpp/tu_a.cpp tests/cpp/tu_b.cpp
    run "${OUT}/tu"
}

step_install() {
    local tool
    for tool in cmake pkg-config readelf; do
        command -v "${tool}" >/dev/null 2>&1 || skip "${tool} is not installed"
    done
    local build="${OUT}/install-build" prefix="${OUT}/prefix" version
    version="$(cargo pkgid -p nartplan-ffi | sed 's/.*@//')"
    rm -rf "${build}" "${prefix}"
    # The project builds through cargo (in this target directory) and installs.
    run cmake -S . -B "${build}" -DNARTPLAN_CARGO_TARGET_DIR="${TARGET}" >"${OUT}/install-configure.log" ||
        { cat "${OUT}/install-configure.log"; return 1; }
    run cmake --build "${build}" >"${OUT}/install-build.log" 2>&1 ||
        { cat "${OUT}/install-build.log"; return 1; }
    run cmake --install "${build}" --prefix "${prefix}"

    # What is installed, and the shared library's name chain.
    local f
    for f in include/nartplan.h include/nartplan.hpp lib/libnartplan.a "lib/libnartplan.so.${version}" \
        lib/pkgconfig/nartplan.pc lib/cmake/nartplan/nartplanConfig.cmake \
        lib/cmake/nartplan/nartplanConfigVersion.cmake; do
        [[ -f "${prefix}/${f}" && ! -L "${prefix}/${f}" ]] || { echo "ERROR: ${f} missing" >&2; return 1; }
    done
    [[ "$(readlink "${prefix}/lib/libnartplan.so.0")" == "libnartplan.so.${version}" ]]
    [[ "$(readlink "${prefix}/lib/libnartplan.so")" == "libnartplan.so.0" ]]
    cmp include/nartplan.h "${prefix}/include/nartplan.h"
    cmp include/nartplan.hpp "${prefix}/include/nartplan.hpp"
    run readelf -d "${prefix}/lib/libnartplan.so.${version}" >"${OUT}/readelf-so.txt"
    grep SONAME "${OUT}/readelf-so.txt"
    grep -q 'Library soname: \[libnartplan.so.0\]' "${OUT}/readelf-so.txt"
    run cat "${prefix}/lib/pkgconfig/nartplan.pc"
    grep -qx "prefix=${prefix}" "${prefix}/lib/pkgconfig/nartplan.pc"
    grep -qx "Libs.private: ${NATIVE_LIBS}" "${prefix}/lib/pkgconfig/nartplan.pc"

    # pkg-config, from the prefix only.
    export PKG_CONFIG_PATH="${prefix}/lib/pkgconfig"
    [[ "$(pkg-config --modversion nartplan)" == "${version}" ]]
    local cflags libs slibs
    cflags="$(pkg-config --cflags nartplan)"
    libs="$(pkg-config --libs nartplan)"
    slibs="$(pkg-config --static --libs nartplan)"
    echo "pkg-config --cflags: ${cflags}; --libs: ${libs}; --static --libs: ${slibs}"
    local lang src std comp
    for lang in c cxx; do
        if [[ ${lang} == c ]]; then src=tests/c/example.c std=c11 comp="${CC}"; else
            src=tests/cpp/example.cpp std=c++17 comp="${CXX}"; fi
        # shellcheck disable=SC2086
        run "${comp}" -std=${std} "${WARN[@]}" ${cflags} "${src}" ${libs} -o "${OUT}/pc-${lang}-shared"
        links_shared "${OUT}/pc-${lang}-shared" yes
        LD_LIBRARY_PATH="${prefix}/lib" run "${OUT}/pc-${lang}-shared" >"${OUT}/digest-pc-${lang}-shared.txt"
        same_digest "${OUT}/digest-pc-${lang}-shared.txt"
        # shellcheck disable=SC2086
        run "${comp}" -std=${std} "${WARN[@]}" ${cflags} "${src}" \
            -Wl,-Bstatic -lnartplan -Wl,-Bdynamic ${slibs/-lnartplan/} -o "${OUT}/pc-${lang}-static"
        links_shared "${OUT}/pc-${lang}-static" no
        run "${OUT}/pc-${lang}-static" >"${OUT}/digest-pc-${lang}-static.txt"
        same_digest "${OUT}/digest-pc-${lang}-static.txt"
    done

    # CMake, from the prefix only: find_package(nartplan 0.1 REQUIRED).
    local consumer="${OUT}/install-consumer"
    rm -rf "${consumer}"
    run cmake -S tests/cpp/install -B "${consumer}" -DCMAKE_PREFIX_PATH="${prefix}" \
        -DCMAKE_C_COMPILER="${CC}" -DCMAKE_CXX_COMPILER="${CXX}" >"${OUT}/consumer.log" ||
        { cat "${OUT}/consumer.log"; return 1; }
    run cmake --build "${consumer}"
    local exe
    for exe in example_c example_c_static example_cxx example_cxx_static; do
        if [[ ${exe} == *_static ]]; then links_shared "${consumer}/${exe}" no; else
            links_shared "${consumer}/${exe}" yes; fi
        LD_LIBRARY_PATH="${prefix}/lib" run "${consumer}/${exe}" >"${OUT}/digest-cmake-${exe}.txt"
        same_digest "${OUT}/digest-cmake-${exe}.txt"
    done
    # SameMinorVersion: 0.1 is found, 0.2 and 1.0 are not.
    local want
    for want in 0.2 1.0; do
        if cmake -S tests/cpp/install -B "${consumer}-${want}" -DCMAKE_PREFIX_PATH="${prefix}" \
            -DNARTPLAN_WANT="${want}" >"${OUT}/consumer-${want}.log" 2>&1; then
            echo "ERROR: find_package(nartplan ${want}) accepted version ${version}" >&2
            return 1
        fi
        echo "find_package(nartplan ${want}) rejects ${version}, as it should"
    done
}

step_buildtree() {
    command -v cmake >/dev/null 2>&1 || skip "cmake is not installed"
    # The build-tree package (ffi/cmake) answers find_package(nartplan 0.1) too
    # (its targets are both the static library).
    local consumer="${OUT}/buildtree-consumer"
    rm -rf "${consumer}"
    run cmake -S tests/cpp/install -B "${consumer}" -Dnartplan_DIR="${ROOT}/ffi/cmake" \
        -DNARTPLAN_LIBRARY="${LIB}" -DCMAKE_C_COMPILER="${CC}" -DCMAKE_CXX_COMPILER="${CXX}" \
        >"${OUT}/buildtree.log" || { cat "${OUT}/buildtree.log"; return 1; }
    run cmake --build "${consumer}"
    local exe
    for exe in example_c example_cxx_static; do
        run "${consumer}/${exe}" >"${OUT}/digest-buildtree-${exe}.txt"
        same_digest "${OUT}/digest-buildtree-${exe}.txt"
    done
    if cmake -S tests/cpp/install -B "${consumer}-0.2" -Dnartplan_DIR="${ROOT}/ffi/cmake" \
        -DNARTPLAN_LIBRARY="${LIB}" -DNARTPLAN_WANT=0.2 >"${OUT}/buildtree-0.2.log" 2>&1; then
        echo "ERROR: the build-tree package accepted a request for 0.2" >&2
        return 1
    fi
    echo "the build-tree package rejects a request for 0.2"
}

step readme
step example
step wrapper
step sanitizers
step include
step install
step buildtree

summary
