#!/usr/bin/env bash
# Firmware test of nartplan: a bare-metal C firmware for a Cortex-M4F
# (thumbv7em-none-eabihf, hard float) links libnartplan.a, keeps the planner
# in a static buffer, plans environment A, replans at a rendezvous at step 30
# (the replan scratch static too) and prints digests over
# semihosting under `qemu-system-arm -machine mps2-an386`. The digests must
# equal those of the same C code (mission.c) linked with the host library,
# and the firmware must exit with 0.
#
#   bash tests/firmware/run.sh
#
# Installs what is missing: the rustup target; arm-none-eabi-gcc, newlib and
# qemu-system-arm through apt-get (only when root and apt-get exist).
# Outputs go to ${CARGO_TARGET_DIR:-target}/firmware-test/. Environment:
#   FW_BUDGET     candidates of the plan (default 20000)
#   FW_REPLAN_BUDGET  candidates of the replan at the rendezvous (default 5000)
#   QEMU_TIMEOUT  seconds before QEMU is killed (default 120)
#   FW_CAPACITY   small (default: the microcontroller capacities, checked
#                 against the issue's budgets) or default (the library's
#                 default capacities, for comparison: budgets reported only)
# Besides the check it prints the footprint (arm-none-eabi-size of the
# firmware and of a firmware without the planner), the planner's size, the
# stack peak of each phase and the guest instructions of each phase
# (`-icount shift=0`: SysTick counts one tick per 40 instructions).
set -euo pipefail

cd "$(dirname "$0")/../.."
ROOT="$(pwd)"
HERE="${ROOT}/tests/firmware"
TARGET_DIR="${CARGO_TARGET_DIR:-${ROOT}/target}"
OUT="${TARGET_DIR}/firmware-test"
BARE_TARGET="thumbv7em-none-eabihf"
FW_BUDGET="${FW_BUDGET:-20000}"
FW_REPLAN_BUDGET="${FW_REPLAN_BUDGET:-5000}"
QEMU_TIMEOUT="${QEMU_TIMEOUT:-120}"
FW_CAPACITY="${FW_CAPACITY:-small}"
case "${FW_CAPACITY}" in
    small) FW_FEATURES="panic-handler,small"; FW_DEFINES=(-DNART_CAPACITY_SMALL) ;;
    default) FW_FEATURES="panic-handler"; FW_DEFINES=() ;;
    *) echo "FW_CAPACITY must be small or default, not '${FW_CAPACITY}'" >&2; exit 2 ;;
esac
export CARGO_TERM_COLOR="${CARGO_TERM_COLOR:-never}"
exec </dev/null
mkdir -p "${OUT}"

run() {
    printf '+ %s\n' "$*" >&2
    "$@"
}

die() {
    printf '\n##############################################################################\n' >&2
    printf '### FIRMWARE TEST FAILED: %s\n' "$*" >&2
    printf '##############################################################################\n' >&2
    exit 1
}

have() { command -v "$1" >/dev/null 2>&1; }

# ---------------------------------------------------------------------------
# Tools
# ---------------------------------------------------------------------------

if have rustup; then
    if ! rustup target list --installed | grep -qx "${BARE_TARGET}"; then
        run rustup target add "${BARE_TARGET}" || die "rustup target add ${BARE_TARGET} failed"
    fi
else
    echo "rustup not found: assuming the ${BARE_TARGET} target is installed"
fi

# The newlib test: rdimon.specs comes with libnewlib-arm-none-eabi.
arm_tools_ok() {
    have arm-none-eabi-gcc && have arm-none-eabi-size && have qemu-system-arm &&
        [[ -n "$(arm-none-eabi-gcc -print-file-name=rdimon.specs 2>/dev/null | grep /)" ]]
}
if ! arm_tools_ok; then
    if [[ "$(id -u)" == 0 ]] && have apt-get; then
        echo "arm-none-eabi-gcc, newlib or qemu-system-arm missing: installing them with apt-get"
        run apt-get update
        DEBIAN_FRONTEND=noninteractive run apt-get install -y --no-install-recommends \
            gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm ||
            die "apt-get install of gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm failed"
    fi
    arm_tools_ok || die "need arm-none-eabi-gcc (with newlib's rdimon.specs) and qemu-system-arm;
    install gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm (Debian) or run as root"
fi
have gcc || have cc || die "need a host C compiler (gcc or cc) for the reference"
HOST_CC="${CC:-$(command -v gcc || command -v cc)}"

# ---------------------------------------------------------------------------
# Libraries: the target's (profile `firmware`: panic = "abort", fat LTO) and
# the host's (release, as tests/c/run.sh builds it).
# ---------------------------------------------------------------------------

# The target's library has the microcontroller capacities (feature `small`:
# 4 agents, 16 x 16 cells, 96 steps) and the firmware is compiled with
# -DNART_CAPACITY_SMALL to match; the host reference keeps the default ones,
# so equal digests also show that results do not depend on the capacities.
run cargo rustc -p nartplan-ffi --lib --profile firmware --target "${BARE_TARGET}" \
    --no-default-features --features "${FW_FEATURES}" --crate-type staticlib ||
    die "cargo could not build libnartplan.a for ${BARE_TARGET}"
FW_LIB="${TARGET_DIR}/${BARE_TARGET}/firmware/libnartplan.a"
[[ -f "${FW_LIB}" ]] || die "${FW_LIB} was not produced"

printf '+ %s\n' "cargo rustc --release -p nartplan-ffi --lib --crate-type staticlib -- --print native-static-libs" >&2
NATIVE_LIBS="$(cargo rustc --release -p nartplan-ffi --lib --crate-type staticlib -- \
    --print native-static-libs 2>&1 | sed -n 's/.*native-static-libs: //p' | tail -n1)" ||
    die "cargo could not build the host libnartplan.a"
HOST_LIB="${TARGET_DIR}/release/libnartplan.a"
[[ -f "${HOST_LIB}" ]] || die "${HOST_LIB} was not produced"
[[ -n "${NATIVE_LIBS}" ]] || NATIVE_LIBS="-lpthread -ldl -lm"
read -r -a NATIVE <<<"${NATIVE_LIBS}"

# ---------------------------------------------------------------------------
# Firmware and host reference
# ---------------------------------------------------------------------------

ARM_FLAGS=(-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -O2 -g -std=c11
    -ffunction-sections -fdata-sections -Wall -Wextra -Werror
    -I"${ROOT}/include" "${FW_DEFINES[@]}" -DFW_BUDGET="${FW_BUDGET}" -DFW_REPLAN_BUDGET="${FW_REPLAN_BUDGET}")
# nano + rdimon: newlib-nano's small stdio, semihosting syscalls. No crt0:
# startup.c is the reset handler (vectors at 0x0, .data, .bss, FPU, stack paint).
ARM_LINK=(--specs=nano.specs --specs=rdimon.specs -nostartfiles -T "${HERE}/an386.ld"
    -Wl,--gc-sections -Wl,-z,noexecstack -Wl,--no-warn-rwx-segments)

# The C library's memory routines before the archive: libnartplan.a carries
# compiler-builtins' copies of `__aeabi_memcpy` and the like (3.8 KB), and the
# archive's own objects are found first for its own calls unless the symbols
# are already defined. newlib's `memcpy`/`memmove` are in the firmware anyway
# (its stdio calls them), so with this the firmware is 3.4 KB smaller and
# nothing is linked twice. `-lc` is newlib-nano's under nano.specs.
MEM_FROM_LIBC=(-Wl,-u,__aeabi_memcpy,-u,__aeabi_memmove,-u,__aeabi_memset,-u,__aeabi_memclr -lc)
run arm-none-eabi-gcc "${ARM_FLAGS[@]}" "${ARM_LINK[@]}" -Wl,-Map="${OUT}/fw.map" \
    "${HERE}/startup.c" "${HERE}/main.c" "${HERE}/mission.c" "${MEM_FROM_LIBC[@]}" "${FW_LIB}" -o "${OUT}/fw.elf" ||
    die "arm-none-eabi-gcc could not build the firmware"
# The same firmware without the planner: the difference is the library's cost.
run arm-none-eabi-gcc "${ARM_FLAGS[@]}" "${ARM_LINK[@]}" \
    "${HERE}/startup.c" "${HERE}/main_noplanner.c" -o "${OUT}/fw-noplanner.elf" ||
    die "arm-none-eabi-gcc could not build the planner-less firmware"

run "${HOST_CC}" -std=c11 -Wall -Wextra -Werror -pedantic -O2 -I"${ROOT}/include" \
    -DFW_BUDGET="${FW_BUDGET}" -DFW_REPLAN_BUDGET="${FW_REPLAN_BUDGET}" "${HERE}/host_main.c" "${HERE}/mission.c" "${HOST_LIB}" "${NATIVE[@]}" \
    -o "${OUT}/host-digest" || die "the host reference did not build"

echo
echo "== footprint (arm-none-eabi-size; text = flash, data + bss = static RAM)"
arm-none-eabi-size "${OUT}/fw.elf" "${OUT}/fw-noplanner.elf"
# The issue's budgets for a paper-scale mission: library code within 128 KiB
# of flash, planner state within 64 KiB of RAM (checked below from the
# firmware's nart_planner_size()). The library's code is what the linker
# map places in flash from libnartplan.a (its code, read-only data, unwind
# index and the load image of its initialised data); the difference of the
# two firmwares' text is printed too, but it also counts this test's own C
# code (mission.c) and the parts of newlib only that code calls.
fw_text="$(arm-none-eabi-size "${OUT}/fw.elf" | awk 'NR == 2 { print $1 }')"
bare_text="$(arm-none-eabi-size "${OUT}/fw-noplanner.elf" | awk 'NR == 2 { print $1 }')"
lib_text="$(awk '
    function hex(s,   v, i) { s = tolower(substr(s, 3)); v = 0
        for (i = 1; i <= length(s); i++) v = v * 16 + index("0123456789abcdef", substr(s, i, 1)) - 1
        return v }
    /^Linker script and memory map/ { on = 1; next }
    !on { next }
    # An input section: its name, then (on the same line or the next) its
    # address, size and object.
    /^ [.][^ ]+$/ { sec = $1; next }
    $1 ~ /^[.]/ && $2 ~ /^0x/ { s = $1; size = $3; obj = $4 }
    $1 ~ /^0x/ && sec != "" { s = sec; size = $2; obj = $3 }
    { sec = "" }
    s != "" && obj ~ /libnartplan[.]a[(]/ && s ~ /^[.](text|rodata|ARM[.]ex|data)/ { total += hex(size) }
    { s = "" }
    END { print total + 0 }' "${OUT}/fw.map")"
[[ ${lib_text} -gt 0 ]] || die "no section of libnartplan.a found in ${OUT}/fw.map"
echo "library code: ${lib_text} bytes of flash (budget 131072; the sections of libnartplan.a in fw.map)"
echo "firmware text with the planner minus without: $((fw_text - bare_text)) bytes (with this test's own C code)"
over_budget() {
    if [[ "${FW_CAPACITY}" == small ]]; then
        die "$1"
    fi
    echo "note (FW_CAPACITY=default, not checked): $1"
}
[[ ${lib_text} -le 131072 ]] || over_budget "the library's code is ${lib_text} bytes of flash, over the 128 KiB budget"

# ---------------------------------------------------------------------------
# Run
# ---------------------------------------------------------------------------

echo
echo "== host reference"
set +e
"${OUT}/host-digest" >"${OUT}/host.txt" 2>"${OUT}/host.err"
host_rc=$?
set -e
cat "${OUT}/host.txt" "${OUT}/host.err"
[[ ${host_rc} -eq 0 ]] || die "the host reference exited with ${host_rc}"

echo
echo "== firmware under QEMU (timeout ${QEMU_TIMEOUT} s)"
QEMU=(qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic -monitor none -serial none
    -semihosting-config enable=on,target=native -icount shift=0 -kernel "${OUT}/fw.elf")
printf '+ %s\n' "timeout ${QEMU_TIMEOUT} ${QEMU[*]}" >&2
start=$(date +%s)
set +e
timeout "${QEMU_TIMEOUT}" "${QEMU[@]}" >"${OUT}/qemu.txt" 2>"${OUT}/qemu.err"
fw_rc=$?
set -e
secs=$(( $(date +%s) - start ))
cat "${OUT}/qemu.txt" "${OUT}/qemu.err"
echo "QEMU exit code ${fw_rc} after ${secs} s"
if [[ ${fw_rc} -eq 124 ]]; then
    die "QEMU timed out after ${QEMU_TIMEOUT} s (lower FW_BUDGET or raise QEMU_TIMEOUT)"
fi
[[ ${fw_rc} -eq 0 ]] || die "the firmware exited with ${fw_rc} (2: static buffer too small; 3: stack overflow; >= 100: a nart_status; 90: a fault)"
grep -qx "firmware OK" "${OUT}/qemu.txt" || die "the firmware did not print 'firmware OK'"
planner_bytes="$(sed -n 's/^planner size \([0-9]*\) bytes.*/\1/p' "${OUT}/qemu.txt")"
[[ -n "${planner_bytes}" ]] || die "the firmware did not print its planner size"
echo "planner state: ${planner_bytes} bytes of RAM (budget 65536)"
[[ ${planner_bytes} -le 65536 ]] || over_budget "the planner state is ${planner_bytes} bytes, over the 64 KiB budget"

grep '^digest ' "${OUT}/host.txt" >"${OUT}/digest-host.txt" || true
grep '^digest ' "${OUT}/qemu.txt" >"${OUT}/digest-fw.txt" || true
[[ -s "${OUT}/digest-host.txt" ]] || die "the host printed no digest lines"
if ! diff -u "${OUT}/digest-host.txt" "${OUT}/digest-fw.txt"; then
    die "the firmware's digests differ from the host's (diff above: - host, + cortex-m4f)"
fi

# The two flight agents of phase 3 computed the same plan (digest and paths).
flight_digests="$(sed -n 's/^digest flight uav[01] meet [0-9]* status [0-9]* \(digest 0x[0-9a-f]* candidates [0-9]* paths 0x[0-9a-f]*\)$/\1/p' "${OUT}/digest-fw.txt" | sort -u)"
[[ -n "${flight_digests}" ]] || die "the firmware printed no flight digests"
[[ $(wc -l <<<"${flight_digests}") -eq 1 ]] ||
    die "the two flight agents' digests differ: ${flight_digests}"
echo "flight agents agree: ${flight_digests}"
flight_bytes="$(sed -n 's/^flight size \([0-9]*\) bytes.*/\1/p' "${OUT}/qemu.txt")"
echo "flight agent state: ${flight_bytes} bytes of RAM each"

# Guest instructions per phase: ticks x 40 (checked by the calibration line).
cal="$(sed -n 's/^calibration \([0-9]*\) instructions = \([0-9]*\) ticks$/\1 \2/p' "${OUT}/qemu.txt")"
if [[ -n "${cal}" ]]; then
    read -r cal_insn cal_ticks <<<"${cal}"
    echo
    echo "== guest instructions (-icount shift=0; calibration: ${cal_insn} instructions = ${cal_ticks} ticks)"
    awk -v ci="${cal_insn}" -v ct="${cal_ticks}" '/^phase / {
        insn = $4 * ci / ct;
        printf "%-16s %14.0f instructions  %8.3f s at 168 MHz, 1 IPC\n", $2, insn, insn / 168e6 }' \
        "${OUT}/qemu.txt"
fi

echo
echo "== FIRMWARE TEST PASSED: digests identical on the host and on the Cortex-M4F (QEMU mps2-an386), exit code 0"
