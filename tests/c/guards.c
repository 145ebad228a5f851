/*
 * The call guards of the C API (issue 11): calls on a planner (or replan
 * scratch) that is inside another call — re-entrant from its progress
 * callback, or from another thread — get NART_WRONG_STATE and change
 * nothing; double free and double deinit get NART_INVALID_HANDLE without
 * touching the memory; SIZE_MAX lengths get their documented statuses
 * before any slice is formed. Run under ASan/UBSan by tests/c/run.sh (a
 * read of freed or out-of-bounds memory fails there). Compile with
 * -DNART_HAS_HEAP -pthread. Prints one line per check and "N passed, M failed".
 */
#define _POSIX_C_SOURCE 200809L

#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "nartplan.h"

#ifndef NART_HAS_HEAP
#error "compile guards.c with -DNART_HAS_HEAP (a hosted library)"
#endif

static _Alignas(NART_PLANNER_ALIGN_MAX) unsigned char mem_a[NART_PLANNER_SIZE_MAX];
static _Alignas(NART_PLANNER_ALIGN_MAX) unsigned char mem_b[NART_PLANNER_SIZE_MAX];
static _Alignas(NART_REPLAN_SCRATCH_ALIGN_MAX) unsigned char scratch_mem[NART_REPLAN_SCRATCH_SIZE_MAX];
static atomic_int passed, failed;

static void check(int ok, const char *what, long line) {
    if (ok) {
        atomic_fetch_add(&passed, 1);
        printf("ok   %s\n", what);
    } else {
        atomic_fetch_add(&failed, 1);
        printf("FAIL %s (line %ld)\n", what, line);
    }
}

#define EXPECT(call, want)                                                                  \
    do {                                                                                    \
        nart_status got_ = (call);                                                          \
        if (got_ != (want)) printf("     got %d (%s)\n", (int)got_, nart_status_str(got_)); \
        check(got_ == (want), #call " == " #want, __LINE__);                                \
    } while (0)
#define CHECK(cond) check((cond), #cond, __LINE__)

/* The paths of the current plan, flattened (cells) with their lengths. */
typedef struct {
    uint16_t cells[NART_MAX_AGENTS * NART_MAX_STEPS];
    size_t lens[NART_MAX_AGENTS];
    size_t n;
} paths;

static void mission(nart_mission_config *cfg) {
    nart_mission_config_default(cfg);
    cfg->width = 16;
    cfg->height = 16;
    cfg->cell_m = 200.0f;
    cfg->poc_total = 0.648f;
    cfg->cooperation.use_case = NART_USE_CASE_MUG;
}

/* A built 3-UAV mission in `mem`. */
static nart_planner *built(unsigned char *mem) {
    nart_mission_config cfg;
    nart_planner *p = NULL;
    mission(&cfg);
    EXPECT(nart_planner_init(mem, NART_PLANNER_SIZE_MAX, &cfg, &p), NART_OK);
    for (int i = 0; i < 3; i++) EXPECT(nart_planner_add_uav(p), NART_OK);
    EXPECT(nart_planner_build(p), NART_OK);
    return p;
}

static int read_paths(const nart_planner *p, paths *out) {
    size_t at = 0, n = 0;
    if (nart_planner_uav_count(p, &n) != NART_OK) return 0;
    for (size_t u = 0; u < n; u++) {
        if (nart_path_cells(p, u, out->cells + at, NART_MAX_STEPS, &out->lens[u]) != NART_OK) return 0;
        if (out->lens[u] == 0) return 0;
        at += out->lens[u];
    }
    out->n = n;
    return 1;
}

static int same_paths(const paths *a, const paths *b) {
    size_t total = 0;
    if (a->n != b->n) return 0;
    for (size_t u = 0; u < a->n; u++) {
        if (a->lens[u] != b->lens[u]) return 0;
        total += a->lens[u];
    }
    return memcmp(a->cells, b->cells, total * sizeof(uint16_t)) == 0;
}

/* A valid plan: every path non-empty, and nart_set_plan (adjacency,
 * validity, energy) accepts it again. */
static int valid_plan(nart_planner *p, paths *got) {
    return read_paths(p, got) && nart_set_plan(p, got->cells, got->lens, got->n) == NART_OK;
}

static float score(const nart_objective *o) { return o->j - o->penalty; }

static int last_error_is_empty(const nart_planner *p) {
    char buf[NART_ERROR_CAPACITY] = "x";
    return nart_planner_last_error(p, buf, sizeof buf) == NART_OK && buf[0] == '\0';
}

/* ------------------------------------------------------------------------ */
/* Re-entrant calls from the progress callback                              */
/* ------------------------------------------------------------------------ */

typedef struct {
    nart_planner *p;
    nart_replan_scratch *sc;
    nart_planner *other; /* a second planner with a plan (the scratch test) */
    const nart_plan_config *run;
    int calls;
    int all_refused;   /* every call on the busy planner got NART_WRONG_STATE */
    int other_refused; /* the busy scratch refused the other planner's replan */
    int busy_text;     /* nart_planner_last_error said why */
} reentry;

static int refused(nart_status s) {
    if (s != NART_WRONG_STATE) printf("     a re-entrant call got %d (%s)\n", (int)s, nart_status_str(s));
    return s == NART_WRONG_STATE;
}

static int32_t reenter(void *user, uint64_t done, uint64_t total) {
    reentry *r = user;
    nart_objective obj;
    nart_metrics m;
    size_t n = 99, len = 99;
    uint16_t cells[NART_MAX_STEPS];
    uint8_t msg[64];
    char buf[NART_ERROR_CAPACITY];
    int ok = 1;
    (void)done;
    (void)total;
    r->calls++;
    ok &= refused(nart_planner_deinit(r->p));
    ok &= refused(nart_planner_build(r->p));
    ok &= refused(nart_plan(r->p, r->run, NULL, NULL));
    ok &= refused(nart_planner_add_uav(r->p));
    ok &= refused(nart_planner_set_poc_uniform(r->p, 0.5f));
    ok &= refused(nart_planner_objective(r->p, &obj));
    ok &= refused(nart_planner_uav_count(r->p, &n));
    ok &= refused(nart_path_cells(r->p, 0, cells, NART_MAX_STEPS, &len));
    ok &= refused(nart_evaluate(r->p, &m));
    ok &= refused(nart_planner_encode_plan(r->p, msg, sizeof msg, &len));
    ok &= refused(nart_planner_knowledge_at(r->p, 1));
    ok &= n == 99 && len == 99; /* out-parameters untouched */
    if (r->sc != NULL) {
        nart_rendezvous rv;
        nart_replan_result rr;
        nart_rendezvous_default(&rv);
        ok &= refused(nart_replan(r->p, r->sc, &rv, r->run, NULL, NULL, &rr));
        ok &= refused(nart_replan_scratch_deinit(r->sc));
        /* Another planner with a plan, on the scratch in use: refused too. */
        if (r->other != NULL) {
            char why[NART_ERROR_CAPACITY] = "";
            int other = nart_replan(r->other, r->sc, &rv, r->run, NULL, NULL, &rr) == NART_WRONG_STATE;
            other &= nart_planner_last_error(r->other, why, sizeof why) == NART_OK;
            other &= strstr(why, "scratch is in use") != NULL;
            if (!other) printf("     other planner's last error: \"%s\"\n", why);
            r->other_refused = other;
        }
    }
    memset(buf, 0, sizeof buf);
    ok &= refused(nart_planner_last_error(r->p, buf, sizeof buf));
    r->busy_text = strstr(buf, "inside another call") != NULL;
    if (!r->busy_text) printf("     last error during the call: \"%s\"\n", buf);
    if (!ok) r->all_refused = 0;
    return 1;
}

static void reentrant_plan(void) {
    nart_plan_config run;
    paths ref, got;
    reentry r;
    nart_planner *q, *p;
    nart_plan_config_default(&run);
    run.seed = 5;
    run.budget = 20000;
    run.chains = 2;

    /* The reference: the same mission and config, no callback. */
    q = built(mem_b);
    EXPECT(nart_plan(q, &run, NULL, NULL), NART_BUDGET_REACHED);
    CHECK(read_paths(q, &ref));
    EXPECT(nart_planner_deinit(q), NART_OK);

    p = built(mem_a);
    memset(&r, 0, sizeof r);
    r.p = p;
    r.run = &run;
    r.all_refused = 1;
    EXPECT(nart_plan(p, &run, reenter, &r), NART_BUDGET_REACHED);
    CHECK(r.calls > 0);
    CHECK(r.all_refused);
    CHECK(r.busy_text);
    CHECK(last_error_is_empty(p)); /* the outer call's (a success), not a trace of the refused ones */
    CHECK(read_paths(p, &got) && same_paths(&got, &ref)); /* the refused calls changed nothing */
    CHECK(valid_plan(p, &got));
    EXPECT(nart_planner_deinit(p), NART_OK);
}

static void reentrant_replan(void) {
    enum { S0 = 10 };
    nart_plan_config run;
    nart_uav_state st[NART_MAX_AGENTS];
    nart_last_exchange lx[NART_MAX_AGENTS];
    nart_rendezvous rv;
    nart_replan_result rr;
    nart_replan_scratch *sc = NULL;
    paths got;
    reentry r;
    size_t n = 0;
    nart_planner *p = built(mem_a), *other = built(mem_b);
    nart_plan_config_default(&run);
    run.seed = 3;
    run.budget = 20000;
    run.chains = 1;
    EXPECT(nart_plan(p, &run, NULL, NULL), NART_BUDGET_REACHED);
    EXPECT(nart_plan(other, &run, NULL, NULL), NART_BUDGET_REACHED);
    EXPECT(nart_replan_scratch_init(scratch_mem, sizeof scratch_mem, &sc), NART_OK);
    EXPECT(nart_planner_uav_count(p, &n), NART_OK);
    for (size_t u = 0; u < n; u++) {
        EXPECT(nart_uav_state_at(p, u, S0, &st[u]), NART_OK);
        lx[u].etd = S0;
        lx[u].relay = S0;
    }
    nart_rendezvous_default(&rv);
    rv.s0 = S0;
    rv.states = st;
    rv.n_states = n;
    rv.last_exchange = lx;
    rv.n_last_exchange = n;

    memset(&r, 0, sizeof r);
    r.p = p;
    r.sc = sc;
    r.other = other;
    r.run = &run;
    r.all_refused = 1;
    EXPECT(nart_replan(p, sc, &rv, &run, reenter, &r, &rr), NART_BUDGET_REACHED);
    CHECK(r.calls > 0);
    CHECK(r.all_refused);
    CHECK(r.other_refused);
    CHECK(r.busy_text);
    CHECK(score(&rr.after) >= score(&rr.before)); /* never worse over the rest */
    CHECK(valid_plan(p, &got));
    EXPECT(nart_replan_scratch_deinit(sc), NART_OK);
    EXPECT(nart_replan_scratch_deinit(sc), NART_INVALID_HANDLE); /* deinit twice */
    EXPECT(nart_replan(p, sc, &rv, &run, NULL, NULL, &rr), NART_INVALID_HANDLE);
    EXPECT(nart_planner_deinit(other), NART_OK);
    EXPECT(nart_planner_deinit(p), NART_OK);
}

/* ------------------------------------------------------------------------ */
/* Two threads planning on one planner                                      */
/* ------------------------------------------------------------------------ */

typedef struct {
    nart_planner *p;
    const nart_plan_config *run;
    atomic_int started, returned; /* threads that called / whose call returned */
    atomic_int timed_out;
} race;

typedef struct {
    race *r;
    nart_status status;
} runner;

static double now_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

/* The thread inside nart_plan waits in its callback until the other
 * thread's call has returned, so the two calls always overlap. */
static int32_t wait_for_other(void *user, uint64_t done, uint64_t total) {
    race *r = user;
    double t0 = now_s();
    (void)done;
    (void)total;
    while (atomic_load(&r->returned) < 1) {
        if (now_s() - t0 > 30.0) {
            atomic_store(&r->timed_out, 1);
            break;
        }
        sched_yield();
    }
    return 1;
}

static void *plan_thread(void *arg) {
    runner *t = arg;
    atomic_fetch_add(&t->r->started, 1);
    t->status = nart_plan(t->r->p, t->r->run, wait_for_other, t->r);
    atomic_fetch_add(&t->r->returned, 1);
    return NULL;
}

static void two_threads(void) {
    nart_plan_config run;
    paths ref, got;
    nart_planner *p;
    nart_plan_config_default(&run);
    run.seed = 9;
    run.budget = 20000;
    run.chains = 1;
    p = built(mem_b);
    EXPECT(nart_plan(p, &run, NULL, NULL), NART_BUDGET_REACHED);
    CHECK(read_paths(p, &ref));
    EXPECT(nart_planner_deinit(p), NART_OK);

    p = built(mem_a);
    for (int round = 0; round < 5; round++) {
        race r;
        runner t[2];
        pthread_t th[2];
        int refused_n = 0, planned_n = 0;
        memset(&r, 0, sizeof r);
        r.p = p;
        r.run = &run;
        for (int i = 0; i < 2; i++) {
            t[i].r = &r;
            t[i].status = -1;
            CHECK(pthread_create(&th[i], NULL, plan_thread, &t[i]) == 0);
        }
        for (int i = 0; i < 2; i++) pthread_join(th[i], NULL);
        for (int i = 0; i < 2; i++) {
            refused_n += t[i].status == NART_WRONG_STATE;
            planned_n += t[i].status == NART_BUDGET_REACHED;
        }
        if (refused_n != 1 || planned_n != 1) {
            printf("     round %d: statuses %d and %d\n", round, (int)t[0].status, (int)t[1].status);
        }
        CHECK(refused_n == 1 && planned_n == 1);
        CHECK(!atomic_load(&r.timed_out));
        CHECK(last_error_is_empty(p));
        CHECK(read_paths(p, &got) && same_paths(&got, &ref));
    }
    CHECK(valid_plan(p, &got));
    EXPECT(nart_planner_deinit(p), NART_OK);
}

/* ------------------------------------------------------------------------ */
/* Handles: double free, deinit twice                                       */
/* ------------------------------------------------------------------------ */

static void handles(void) {
    nart_mission_config cfg;
    nart_planner *h = NULL, *p;
    int local = 0;
    mission(&cfg);
    EXPECT(nart_planner_new(&cfg, &h), NART_OK);
    EXPECT(nart_planner_add_uav(h), NART_OK);
    EXPECT(nart_planner_deinit(h), NART_WRONG_STATE); /* heap planners are freed */
    EXPECT(nart_planner_free(h), NART_OK);
    /* The memory is freed: ASan fails the test if these touch it. */
    EXPECT(nart_planner_free(h), NART_INVALID_HANDLE);
    EXPECT(nart_planner_free(h), NART_INVALID_HANDLE);
    /* Not heap planners at all. */
    EXPECT(nart_planner_free((nart_planner *)(void *)&local), NART_INVALID_HANDLE);
    p = built(mem_a);
    EXPECT(nart_planner_free(p), NART_INVALID_HANDLE); /* caller memory: nart_planner_deinit */
    EXPECT(nart_planner_build(p), NART_OK);             /* still live */
    EXPECT(nart_planner_deinit(p), NART_OK);
    EXPECT(nart_planner_deinit(p), NART_INVALID_HANDLE); /* deinit twice */
    EXPECT(nart_planner_build(p), NART_INVALID_HANDLE);
    EXPECT(nart_planner_uav_count(p, &(size_t){0}), NART_INVALID_HANDLE);
    EXPECT(nart_planner_free(p), NART_INVALID_HANDLE);
    /* Two heap planners, freed in the other order. */
    {
        nart_planner *a = NULL, *b = NULL;
        EXPECT(nart_planner_new(&cfg, &a), NART_OK);
        EXPECT(nart_planner_new(&cfg, &b), NART_OK);
        EXPECT(nart_planner_free(b), NART_OK);
        EXPECT(nart_planner_add_uav(a), NART_OK);
        EXPECT(nart_planner_free(b), NART_INVALID_HANDLE);
        EXPECT(nart_planner_free(a), NART_OK);
        EXPECT(nart_planner_free(a), NART_INVALID_HANDLE);
    }
}

/* ------------------------------------------------------------------------ */
/* SIZE_MAX lengths                                                         */
/* ------------------------------------------------------------------------ */

static void huge_lengths(void) {
    static uint8_t msg[NART_MESSAGE_MAX_BYTES];
    static uint16_t cells[NART_MAX_AGENTS * NART_MAX_STEPS];
    static float values[NART_MAX_CELLS];
    static uint8_t mask[NART_MAX_CELLS];
    char text[NART_ERROR_CAPACITY];
    nart_gaussian g[NART_MAX_GAUSSIANS];
    nart_plan_config run;
    nart_rendezvous rv;
    nart_replan_result rr;
    nart_replan_scratch *sc = NULL;
    size_t lens[NART_MAX_AGENTS] = {SIZE_MAX, SIZE_MAX, SIZE_MAX};
    size_t len = 0, n = 0;
    uint32_t kind = 0;
    nart_planner *p = built(mem_a);
    memset(g, 0, sizeof g);
    nart_plan_config_default(&run);
    run.budget = 2000;
    EXPECT(nart_plan(p, &run, NULL, NULL), NART_BUDGET_REACHED);

    /* Output capacities of SIZE_MAX: only the bytes written are touched. */
    EXPECT(nart_planner_encode_mission(p, 0, msg, SIZE_MAX, &len), NART_OK);
    CHECK(len > 0 && len <= NART_MISSION_MAX_BYTES);
    EXPECT(nart_message_kind(msg, len, &kind), NART_OK);
    CHECK(kind == NART_MESSAGE_KIND_MISSION);
    EXPECT(nart_path_cells(p, 0, cells, SIZE_MAX, &n), NART_OK);
    EXPECT(nart_planner_last_error(p, text, SIZE_MAX), NART_OK);

    /* Message lengths above any message: NART_BAD_MESSAGE, the limit named. */
    kind = 77;
    EXPECT(nart_message_kind(msg, SIZE_MAX, &kind), NART_BAD_MESSAGE);
    EXPECT(nart_message_kind(msg, NART_MESSAGE_MAX_BYTES + 1, &kind), NART_BAD_MESSAGE);
    CHECK(kind == 77);
    EXPECT(nart_planner_load_mission(p, msg, SIZE_MAX), NART_BAD_MESSAGE);
    EXPECT(nart_planner_last_error(p, text, sizeof text), NART_OK);
    CHECK(strstr(text, "NART_MESSAGE_MAX_BYTES") != NULL);
    EXPECT(nart_planner_load_plan(p, msg, SIZE_MAX), NART_BAD_MESSAGE);
    EXPECT(nart_planner_merge_knowledge(p, 0, msg, SIZE_MAX), NART_BAD_MESSAGE);
    EXPECT(nart_planner_objective(p, &(nart_objective){0}), NART_OK); /* the plan kept */

    /* Plans: more paths than NART_MAX_AGENTS, a path above NART_MAX_STEPS. */
    EXPECT(nart_set_plan(p, cells, lens, SIZE_MAX), NART_CAPACITY_EXCEEDED);
    EXPECT(nart_set_plan(p, cells, lens, 3), NART_CAPACITY_EXCEEDED);
    EXPECT(nart_planner_objective(p, &(nart_objective){0}), NART_OK);

    /* Replan arrays: a count that is not the UAV, agent or cell count. */
    EXPECT(nart_replan_scratch_init(scratch_mem, sizeof scratch_mem, &sc), NART_OK);
    nart_rendezvous_default(&rv);
    rv.states = (const nart_uav_state *)(const void *)values;
    rv.n_states = SIZE_MAX;
    EXPECT(nart_replan(p, sc, &rv, &run, NULL, NULL, &rr), NART_INVALID_ARGUMENT);
    nart_rendezvous_default(&rv);
    rv.last_exchange = (const nart_last_exchange *)(const void *)values;
    rv.n_last_exchange = SIZE_MAX;
    EXPECT(nart_replan(p, sc, &rv, &run, NULL, NULL, &rr), NART_INVALID_ARGUMENT);
    nart_rendezvous_default(&rv);
    rv.visits = cells;
    rv.n_visits = SIZE_MAX;
    EXPECT(nart_replan(p, sc, &rv, &run, NULL, NULL, &rr), NART_INVALID_ARGUMENT);
    nart_rendezvous_default(&rv);
    rv.poc = values;
    rv.n_poc = SIZE_MAX;
    EXPECT(nart_replan(p, sc, &rv, &run, NULL, NULL, &rr), NART_INVALID_ARGUMENT);
    EXPECT(nart_replan_scratch_deinit(sc), NART_OK);

    /* Settings. */
    EXPECT(nart_planner_set_valid_mask(p, mask, SIZE_MAX), NART_INVALID_ARGUMENT);
    EXPECT(nart_planner_set_poc_map(p, values, SIZE_MAX, 0.5f), NART_INVALID_ARGUMENT);
    EXPECT(nart_planner_set_poc_gaussians(p, g, SIZE_MAX, 0.5f), NART_CAPACITY_EXCEEDED);
    EXPECT(nart_planner_deinit(p), NART_OK);
}

int main(void) {
    reentrant_plan();
    reentrant_replan();
    two_threads();
    handles();
    huge_lengths();
    printf("%d passed, %d failed\n", atomic_load(&passed), atomic_load(&failed));
    return atomic_load(&failed) == 0 ? 0 : 1;
}
