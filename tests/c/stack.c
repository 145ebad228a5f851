/*
 * The stack the C API's heavier calls use, against the figures the header
 * states for the default (host) capacities on x86-64: each call runs on a
 * thread whose 8 MiB stack is painted first; the bytes it touched are the
 * stack it used (this thread's start included, a few KiB). A call past its
 * documented bound fails the check, so the header's figures stay true.
 * Linux (mmap, pthread_attr_setstack). With NART_CAPACITY_SMALL the bounds
 * hold a fortiori (the firmware test measures that set on the target).
 */
#define _GNU_SOURCE
#include <pthread.h>
#include <stdint.h>
#include <sys/mman.h>

#include "nartplan.h"
#include "check.h"

#define KIB ((size_t)1024)
#define STACK_BYTES (8 * 1024 * KIB)
#define PAINT 0xA5

static _Alignas(NART_PLANNER_ALIGN_MAX) unsigned char mem_a[NART_PLANNER_SIZE_MAX];
static _Alignas(NART_PLANNER_ALIGN_MAX) unsigned char mem_b[NART_PLANNER_SIZE_MAX];
static _Alignas(NART_PLANNER_ALIGN_MAX) unsigned char mem_c[NART_PLANNER_SIZE_MAX];
static _Alignas(NART_REPLAN_SCRATCH_ALIGN_MAX) unsigned char scratch_mem[NART_REPLAN_SCRATCH_SIZE_MAX];
static uint8_t msg[NART_MISSION_MAX_BYTES];
static size_t msg_len;
static nart_planner *p, *q, *r;
static nart_replan_scratch *sc;
static nart_uav_state st[NART_MAX_AGENTS];
static nart_last_exchange lx[NART_MAX_AGENTS];
static uint16_t visits[NART_MAX_CELLS];
static nart_rendezvous rv;

enum op { INIT, BUILD, LOAD_MISSION, ENCODE_MISSION, EVALUATE, REPLAN };
static enum op current;
static nart_status status;

static nart_mission_config env_a(void) {
    nart_mission_config cfg;
    nart_mission_config_default(&cfg);
    cfg.cooperation.use_case = NART_USE_CASE_MUG;
    return cfg;
}

static void *call(void *unused) {
    nart_mission_config cfg = env_a();
    nart_plan_config run;
    nart_metrics m;
    nart_replan_result rr;
    size_t n;
    (void)unused;
    nart_plan_config_default(&run);
    run.budget = 2000;
    run.chains = 1;
    switch (current) {
    case INIT: status = nart_planner_init(mem_b, sizeof mem_b, &cfg, &q); break;
    case BUILD: status = nart_planner_build(q); break;
    case LOAD_MISSION: status = nart_planner_load_mission(r, msg, msg_len); break;
    case ENCODE_MISSION:
        status = nart_planner_encode_mission(p, 0, msg, sizeof msg, &n);
        msg_len = n;
        break;
    case EVALUATE: status = nart_evaluate(p, &m); break;
    case REPLAN: status = nart_replan(p, sc, &rv, &run, NULL, NULL, &rr); break;
    }
    return NULL;
}

/* Bytes of a painted stack that call `op` touched (0 if the thread failed). */
static size_t stack_of(enum op op) {
    unsigned char *stack = mmap(NULL, STACK_BYTES, PROT_READ | PROT_WRITE,
                                MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    pthread_attr_t attr;
    pthread_t t;
    size_t i = 0, used = 0;
    if (stack == MAP_FAILED) return 0;
    memset(stack, PAINT, STACK_BYTES);
    current = op;
    pthread_attr_init(&attr);
    if (pthread_attr_setstack(&attr, stack, STACK_BYTES) == 0 &&
        pthread_create(&t, &attr, call, NULL) == 0 && pthread_join(t, NULL) == 0) {
        /* The stack grows down: the lowest touched byte is the peak. */
        while (i < STACK_BYTES && stack[i] == PAINT) i++;
        used = STACK_BYTES - i;
    }
    pthread_attr_destroy(&attr);
    munmap(stack, STACK_BYTES);
    return used;
}

/* Runs `op`, prints its stack and checks it succeeded within `bound_kib`. */
static void measure(enum op op, const char *name, size_t bound_kib) {
    size_t used = stack_of(op);
    char what[160];
    printf("     %-28s %8zu bytes of stack (bound %zu KiB), status %d\n", name, used, bound_kib, (int)status);
    snprintf(what, sizeof what, "%s succeeds within %zu KiB of stack", name, bound_kib);
    check(used > 0 && nart_status_is_ok(status) && used <= bound_kib * KIB, what, __LINE__);
}

int main(void) {
    nart_mission_config cfg = env_a();
    nart_plan_config run;
    int u;
    nart_plan_config_default(&run);
    run.budget = 2000;
    run.chains = 1;
    EXPECT(nart_planner_init(mem_a, sizeof mem_a, &cfg, &p), NART_OK);
    EXPECT(nart_planner_init(mem_c, sizeof mem_c, &cfg, &r), NART_OK);
    for (u = 0; u < 3; u++) EXPECT(nart_planner_add_uav(p), NART_OK);
    EXPECT(nart_planner_build(p), NART_OK);
    CHECK(nart_status_is_ok(nart_plan(p, &run, NULL, NULL)));
    EXPECT(nart_replan_scratch_init(scratch_mem, sizeof scratch_mem, &sc), NART_OK);
    EXPECT(nart_planner_rendezvous_all_meet(p, 30, st, 3, lx, 3, visits, 256, &rv), NART_OK);

    /* The bounds: the header's figures for the default capacities. */
    measure(INIT, "nart_planner_init", 1024);
    for (u = 0; u < 3; u++) EXPECT(nart_planner_add_uav(q), NART_OK);
    measure(BUILD, "nart_planner_build", 320);
    measure(ENCODE_MISSION, "nart_planner_encode_mission", 64);
    measure(LOAD_MISSION, "nart_planner_load_mission", 320);
    measure(EVALUATE, "nart_evaluate", 16);
    measure(REPLAN, "nart_replan", 64);
    return finish();
}
