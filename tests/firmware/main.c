/* Firmware test of nartplan on a Cortex-M4F (QEMU mps2-an386): the planner
 * in a static buffer (no malloc), environment A planned and evaluated, then
 * (phase 2) a rendezvous at step FW_S0 and a budgeted replan (its scratch
 * static too), (phase 3) two planner instances meeting in flight and
 * (phase 4) two other teams planned; the digests printed over semihosting.
 * Exit code 0 on success; the failing nart_status (>= 100), 2 (buffer too
 * small) or 3 (stack overflow) otherwise.
 *
 * Besides the "digest " lines (compared with the host's by run.sh) it
 * prints the planner's size, the stack peak of each phase (by painting) and
 * SysTick ticks per phase; under `qemu-system-arm -icount shift=0` a tick
 * is 40 guest instructions (checked by the calibration line). */
#include <stdint.h>
#include <stdio.h>

#include "firmware.h"
#include "mission.h"
#include "nartplan.h"

/* The planner's memory. NART_PLANNER_SIZE_MAX always fits; a smaller
 * -DFW_PLANNER_BYTES=... is checked at run time against nart_planner_size(). */
#ifndef FW_PLANNER_BYTES
#define FW_PLANNER_BYTES NART_PLANNER_SIZE_MAX
#endif
static _Alignas(NART_PLANNER_ALIGN_MAX) uint8_t planner_mem[FW_PLANNER_BYTES];
/* The replan's scratch, also static. */
static _Alignas(NART_REPLAN_SCRATCH_ALIGN_MAX) uint8_t scratch_mem[NART_REPLAN_SCRATCH_SIZE_MAX];
/* Phase 3: a second planner instance and two flight agents, static too. */
static _Alignas(NART_PLANNER_ALIGN_MAX) uint8_t planner2_mem[FW_PLANNER_BYTES];
static _Alignas(NART_FLIGHT_ALIGN_MAX) uint8_t flight_mem[2][NART_FLIGHT_SIZE_MAX];
static struct fw_rendezvous rendezvous;

#define CALIBRATION_LOOPS 1000000u

/* 2 instructions per loop (subs, bne), 2,000,000 in all. */
static void __attribute__((noinline)) calibration_loop(void)
{
    uint32_t n = CALIBRATION_LOOPS;
    __asm volatile("1: subs %0, %0, #1\n\tbne 1b" : "+r"(n) : : "cc");
}

struct phase {
    const char *name;
    uint64_t ticks;
    size_t stack;
};

static void phase_begin(uint64_t *t0)
{
    fw_stack_repaint();
    *t0 = fw_ticks_now();
}

static void phase_end(struct phase *ph, const char *name, uint64_t t0)
{
    ph->ticks = fw_ticks_now() - t0;
    ph->name = name;
    ph->stack = fw_stack_high_water();
}

int main(void)
{
    size_t need = nart_planner_size();
    size_t align = nart_planner_align();
    struct phase ph[9];
    const int n_phases = 9;
    struct nart_replan_result rr;
    uint64_t t0;

    printf("nartplan %s (abi %lu) on cortex-m4f\n", nart_version(), (unsigned long)nart_abi_version());
    printf("planner size %lu bytes, align %lu; static buffer %lu bytes at %p\n",
           (unsigned long)need, (unsigned long)align, (unsigned long)sizeof planner_mem,
           (void *)planner_mem);
    printf("flight size %lu bytes, align %lu; static buffers 2 x %lu bytes\n",
           (unsigned long)nart_flight_size(), (unsigned long)nart_flight_align(),
           (unsigned long)sizeof flight_mem[0]);
    printf("replan scratch size %lu bytes, align %lu; static buffer %lu bytes at %p\n",
           (unsigned long)nart_replan_scratch_size(), (unsigned long)nart_replan_scratch_align(),
           (unsigned long)sizeof scratch_mem, (void *)scratch_mem);
    if (need > sizeof planner_mem || ((uintptr_t)planner_mem % align) != 0) {
        fprintf(stderr, "FAIL: the planner needs %lu bytes aligned to %lu; the static buffer has %lu at %p\n",
                (unsigned long)need, (unsigned long)align, (unsigned long)sizeof planner_mem,
                (void *)planner_mem);
        return 2;
    }

    fw_ticks_start();
    t0 = fw_ticks_now();
    calibration_loop();
    uint64_t cal = fw_ticks_now() - t0;

    nart_planner *p = NULL;
    phase_begin(&t0);
    nart_status s = fw_init(planner_mem, sizeof planner_mem, stderr, &p);
    if (s != NART_OK) {
        return (int)s;
    }
    phase_end(&ph[0], "init", t0);

    phase_begin(&t0);
    s = fw_build(p, stderr);
    if (s != NART_OK) {
        return (int)s;
    }
    phase_end(&ph[1], "build", t0);

    phase_begin(&t0);
    nart_status ps = fw_plan(p, FW_BUDGET, stderr);
    if (!nart_status_is_ok(ps)) {
        return (int)ps;
    }
    phase_end(&ph[2], "plan", t0);

    phase_begin(&t0);
    s = fw_report(p, ps, stdout, stderr);
    if (s != NART_OK) {
        return (int)s;
    }
    phase_end(&ph[3], "report+evaluate", t0);

    /* Phase 2: a rendezvous at step FW_S0, the rest replanned. */
    phase_begin(&t0);
    s = fw_rendezvous(p, &rendezvous, stdout, stderr);
    if (s != NART_OK) {
        return (int)s;
    }
    phase_end(&ph[4], "rendezvous", t0);

    phase_begin(&t0);
    nart_status rs = fw_replan(p, scratch_mem, sizeof scratch_mem, &rendezvous, FW_REPLAN_BUDGET, &rr, stderr);
    if (!nart_status_is_ok(rs)) {
        return (int)rs;
    }
    phase_end(&ph[5], "replan", t0);

    phase_begin(&t0);
    s = fw_report_replan(p, rs, &rr, stdout, stderr);
    if (s != NART_OK) {
        return (int)s;
    }
    phase_end(&ph[6], "replan-report", t0);

    /* Phase 3: two planner instances meet in flight and agree. */
    phase_begin(&t0);
    s = fw_flight(p, planner2_mem, sizeof planner2_mem, flight_mem[0], flight_mem[1], sizeof flight_mem[0],
                  FW_FLIGHT_BUDGET, stdout, stderr);
    if (s != NART_OK) {
        return (int)s;
    }
    phase_end(&ph[7], "flight-meet", t0);

    /* Phase 4: other teams (four UAVs; three and a mobile entity), in the
     * second planner's memory, free again. */
    phase_begin(&t0);
    s = fw_teams(planner2_mem, sizeof planner2_mem, FW_TEAMS_BUDGET, stdout, stderr);
    if (s != NART_OK) {
        return (int)s;
    }
    phase_end(&ph[8], "teams", t0);

    s = nart_planner_deinit(p);
    if (s != NART_OK) {
        fprintf(stderr, "FAIL: nart_planner_deinit returned %ld (%s)\n", (long)s, nart_status_str(s));
        return (int)s;
    }
    printf("budget %lu candidates, %u chains, seed %u\n", (unsigned long)FW_BUDGET, FW_CHAINS, FW_SEED);
    printf("replan at step %u: budget %lu candidates, %u chains, seed %u\n", (unsigned)FW_S0,
           (unsigned long)FW_REPLAN_BUDGET, FW_REPLAN_CHAINS, FW_REPLAN_SEED);
    printf("flight meeting at step %u: budget %lu candidates, %u chains\n", (unsigned)FW_MEET,
           (unsigned long)FW_FLIGHT_BUDGET, FW_FLIGHT_CHAINS);
    printf("teams (4 UAVs; 3 UAVs and a mobile entity): budget %lu candidates each, %u chains, seed %u\n",
           (unsigned long)FW_TEAMS_BUDGET, FW_TEAMS_CHAINS, FW_TEAMS_SEED);
    /* Ticks as unsigned long (32 bits: 171 s at 25 MHz); newlib-nano's
     * printf has no 64-bit conversions. */
    printf("calibration %lu instructions = %lu ticks\n", 2ul * CALIBRATION_LOOPS, (unsigned long)cal);
    for (int i = 0; i < n_phases; i++) {
        printf("phase %-15s ticks %10lu  stack peak %6lu bytes\n", ph[i].name,
               (unsigned long)ph[i].ticks, (unsigned long)ph[i].stack);
    }
    printf("stack region %lu bytes\n", (unsigned long)fw_stack_size());
    for (int i = 0; i < n_phases; i++) {
        /* The lowest painted word was overwritten: the stack left the
         * region, and its peak is not known. */
        if (ph[i].stack >= fw_stack_size()) {
            fprintf(stderr, "FAIL: the stack overflowed its %lu-byte painted region in phase %s: "
                            "raise STACK_SIZE in an386.ld\n",
                    (unsigned long)fw_stack_size(), ph[i].name);
            return 3;
        }
    }
    printf("firmware OK\n");
    return 0;
}
