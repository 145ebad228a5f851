/*
 * Replanning at a rendezvous through the C API (issue 5): environment A is
 * planned, the UAVs' states at s0 = 30 taken with nart_uav_state_at, the
 * knowledge at s0 from nart_planner_knowledge_at (and, separately, as visit counts),
 * and the rest replanned with a budget. Checks: the paths up to s0 are
 * unchanged, the result's "after" score is at least "before", a lost UAV's
 * path ends at s0, the planner's plan and objective are the new whole plan,
 * the same inputs give the same plan, an updated POC map is accepted, and
 * every bad input gets its documented status with the plan unchanged.
 * Prints one line per check and "N passed, M failed".
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "nartplan.h"
#include "check.h"

#define S0 30
#define CELLS 256

static _Alignas(NART_PLANNER_ALIGN_MAX) unsigned char memory[NART_PLANNER_SIZE_MAX];
static _Alignas(NART_REPLAN_SCRATCH_ALIGN_MAX) unsigned char scratch_mem[NART_REPLAN_SCRATCH_SIZE_MAX];
static uint16_t before[NART_MAX_AGENTS][NART_MAX_STEPS], after[NART_MAX_AGENTS][NART_MAX_STEPS];
static size_t len_before[NART_MAX_AGENTS], len_after[NART_MAX_AGENTS];

static size_t n_uavs;

static void read_paths(nart_planner *p, uint16_t (*buf)[NART_MAX_STEPS], size_t *lens) {
    for (size_t u = 0; u < n_uavs; u++) {
        if (nart_path_cells(p, u, buf[u], NART_MAX_STEPS, &lens[u]) != NART_OK) {
            check(0, "nart_path_cells", __LINE__);
        }
    }
}

/* Every UAV's path equals the saved one on steps 0..=S0. */
static int past_unchanged(void) {
    for (size_t u = 0; u < n_uavs; u++) {
        if (len_after[u] < S0 + 1 || memcmp(before[u], after[u], (S0 + 1) * sizeof(uint16_t)) != 0) {
            return 0;
        }
    }
    return 1;
}

static int same_paths(void) {
    for (size_t u = 0; u < n_uavs; u++) {
        if (len_before[u] != len_after[u] ||
            memcmp(before[u], after[u], len_after[u] * sizeof(uint16_t)) != 0) {
            return 0;
        }
    }
    return 1;
}

/* Loads the plan saved in `before` again (and its knowledge: the end of it). */
static nart_status restore(nart_planner *p) {
    static uint16_t flat[NART_MAX_AGENTS * NART_MAX_STEPS];
    size_t at = 0;
    for (size_t u = 0; u < n_uavs; u++) {
        memcpy(flat + at, before[u], len_before[u] * sizeof(uint16_t));
        at += len_before[u];
    }
    return nart_set_plan(p, flat, len_before, n_uavs);
}

static int last_error_ok(const nart_planner *p) {
    char buf[NART_ERROR_CAPACITY];
    if (nart_planner_last_error(p, buf, sizeof buf) != NART_OK) return 0;
    printf("     last error: \"%s\"\n", buf);
    return buf[0] != '\0';
}

static int32_t cancel_at_once(void *user, uint64_t done, uint64_t total) {
    (void)done;
    (void)total;
    ++*(int *)user;
    return 0;
}

static float score(const nart_objective *o) { return o->j - o->penalty; }

static nart_planner *planned(const nart_plan_config *run) {
    nart_mission_config cfg;
    nart_planner *p = NULL;
    nart_mission_config_default(&cfg);
    cfg.width = 16;
    cfg.height = 16;
    cfg.cell_m = 200.0f;
    cfg.poc_total = 0.648f;
    cfg.cooperation.use_case = NART_USE_CASE_MUG;
    EXPECT(nart_planner_init(memory, sizeof memory, &cfg, &p), NART_OK);
    for (int i = 0; i < 3; i++) EXPECT(nart_planner_add_uav(p), NART_OK);
    EXPECT(nart_planner_build(p), NART_OK);
    EXPECT(nart_plan(p, run, NULL, NULL), NART_BUDGET_REACHED);
    EXPECT(nart_planner_uav_count(p, &n_uavs), NART_OK);
    return p;
}

int main(void) {
    nart_plan_config run, rrun;
    nart_metrics m;
    nart_objective obj;
    nart_uav_state st[NART_MAX_AGENTS], bad_st[NART_MAX_AGENTS], probe;
    nart_last_exchange lx[NART_MAX_AGENTS];
    nart_rendezvous rv, bad;
    nart_replan_result rr, rr2, untouched;
    nart_replan_scratch *sc = NULL;
    uint16_t visits[CELLS];
    float poc[CELLS];
    size_t u, i;

    nart_plan_config_default(&run);
    run.seed = 7;
    run.budget = 6000;
    run.chains = 3;
    rrun = run;
    rrun.seed = 11;
    rrun.budget = 4000;

    /* The scratch: sizes, init errors. */
    CHECK(nart_replan_scratch_size() <= NART_REPLAN_SCRATCH_SIZE_MAX);
    CHECK(nart_replan_scratch_align() <= NART_REPLAN_SCRATCH_ALIGN_MAX);
    EXPECT(nart_replan_scratch_init(NULL, sizeof scratch_mem, &sc), NART_NULL_POINTER);
    EXPECT(nart_replan_scratch_init(scratch_mem, sizeof scratch_mem, NULL), NART_NULL_POINTER);
    EXPECT(nart_replan_scratch_init(scratch_mem, nart_replan_scratch_size() - 1, &sc), NART_BUFFER_TOO_SMALL);
    CHECK(sc == NULL);
    EXPECT(nart_replan_scratch_init(scratch_mem + 1, sizeof scratch_mem - 1, &sc), NART_BAD_ALIGNMENT);
    EXPECT(nart_replan_scratch_deinit(NULL), NART_NULL_POINTER);
    EXPECT(nart_replan_scratch_deinit((nart_replan_scratch *)(void *)scratch_mem), NART_INVALID_HANDLE);
    EXPECT(nart_rendezvous_default(NULL), NART_NULL_POINTER);
    EXPECT(nart_rendezvous_default(&rv), NART_OK);
    CHECK(rv.s0 == 0 && rv.states == NULL && rv.n_states == 0 && rv.knowledge_agent == -1 &&
          rv.visits == NULL && rv.n_visits == 0 && rv.poc == NULL && rv.n_poc == 0);

    nart_planner *p = planned(&run);
    CHECK(n_uavs == 3);

    /* Before a plan: wrong state. */
    {
        nart_mission_config cfg;
        static _Alignas(NART_PLANNER_ALIGN_MAX) unsigned char mem2[NART_PLANNER_SIZE_MAX];
        nart_planner *q = NULL;
        nart_mission_config_default(&cfg);
        EXPECT(nart_planner_init(mem2, sizeof mem2, &cfg, &q), NART_OK);
        EXPECT(nart_planner_add_uav(q), NART_OK);
        EXPECT(nart_planner_build(q), NART_OK);
        EXPECT(nart_uav_state_at(q, 0, 1, &probe), NART_WRONG_STATE);
        EXPECT(nart_replan_scratch_init(scratch_mem, sizeof scratch_mem, &sc), NART_OK);
        EXPECT(nart_replan(q, sc, &rv, &rrun, NULL, NULL, &rr), NART_WRONG_STATE);
        EXPECT(nart_planner_knowledge_at(q, 1), NART_WRONG_STATE);
        EXPECT(nart_planner_deinit(q), NART_OK);
    }

    /* States at S0 and their errors. */
    EXPECT(nart_uav_state_at(NULL, 0, S0, &probe), NART_NULL_POINTER);
    EXPECT(nart_uav_state_at(p, 0, S0, NULL), NART_NULL_POINTER);
    EXPECT(nart_uav_state_at(p, 3, S0, &probe), NART_OUT_OF_RANGE);
    EXPECT(nart_uav_state_at(p, 0, 4000, &probe), NART_OUT_OF_RANGE);
    EXPECT(nart_uav_state_at(p, 0, 0, &probe), NART_OK);
    CHECK(probe.heading == -1 && probe.flying == 1);
    read_paths(p, before, len_before);
    for (u = 0; u < n_uavs; u++) {
        EXPECT(nart_uav_state_at(p, u, S0, &st[u]), NART_OK);
        CHECK(st[u].cell == before[u][S0] && st[u].flying == 1);
        CHECK(st[u].heading >= 0 && st[u].heading <= 7 && st[u].energy > 0.0f);
        lx[u].etd = S0;
        lx[u].relay = S0;
    }
    EXPECT(nart_evaluate(p, &m), NART_OK);

    /* The knowledge at the rendezvous. Past the end of the plan it is the
     * table nart_evaluate leaves; at S0 it differs (each UAV's own visits
     * after S0 are not in it). Compared through agent 0's knowledge message. */
    EXPECT(nart_planner_knowledge_at(NULL, S0), NART_NULL_POINTER);
    {
        static uint8_t at_end[NART_KNOWLEDGE_MAX_BYTES], past[NART_KNOWLEDGE_MAX_BYTES],
            at_s0[NART_KNOWLEDGE_MAX_BYTES];
        size_t n_end = 0, n_past = 0, n_s0 = 0;
        EXPECT(nart_planner_encode_knowledge(p, 0, S0, S0, S0, at_end, sizeof at_end, &n_end), NART_OK);
        EXPECT(nart_planner_knowledge_at(p, UINT16_MAX), NART_OK);
        EXPECT(nart_planner_encode_knowledge(p, 0, S0, S0, S0, past, sizeof past, &n_past), NART_OK);
        CHECK(n_past == n_end && memcmp(past, at_end, n_end) == 0);
        EXPECT(nart_planner_knowledge_at(p, S0), NART_OK);
        EXPECT(nart_planner_encode_knowledge(p, 0, S0, S0, S0, at_s0, sizeof at_s0, &n_s0), NART_OK);
        CHECK(n_s0 != n_end || memcmp(at_s0, at_end, n_end) != 0);
    }

    rv.s0 = S0;
    rv.states = st;
    rv.n_states = n_uavs;
    rv.last_exchange = lx;
    rv.n_last_exchange = n_uavs;
    rv.knowledge_agent = 0;

    /* Bad inputs: their statuses, the plan and *out unchanged. */
    memset(&untouched, 0xa5, sizeof untouched);
    rr = untouched;
    EXPECT(nart_replan(NULL, sc, &rv, &rrun, NULL, NULL, &rr), NART_NULL_POINTER);
    EXPECT(nart_replan(p, NULL, &rv, &rrun, NULL, NULL, &rr), NART_NULL_POINTER);
    EXPECT(nart_replan(p, sc, NULL, &rrun, NULL, NULL, &rr), NART_NULL_POINTER);
    EXPECT(nart_replan(p, sc, &rv, NULL, NULL, NULL, &rr), NART_NULL_POINTER);
    EXPECT(nart_replan(p, sc, &rv, &rrun, NULL, NULL, NULL), NART_NULL_POINTER);
    bad = rv;
    bad.states = NULL;
    EXPECT(nart_replan(p, sc, &bad, &rrun, NULL, NULL, &rr), NART_NULL_POINTER);
    bad = rv;
    bad.n_states = 2;
    EXPECT(nart_replan(p, sc, &bad, &rrun, NULL, NULL, &rr), NART_INVALID_ARGUMENT);
    bad = rv;
    bad.n_last_exchange = 4;
    EXPECT(nart_replan(p, sc, &bad, &rrun, NULL, NULL, &rr), NART_INVALID_ARGUMENT);
    bad = rv;
    bad.knowledge_agent = -2;
    EXPECT(nart_replan(p, sc, &bad, &rrun, NULL, NULL, &rr), NART_INVALID_ARGUMENT);
    bad.knowledge_agent = 3;
    EXPECT(nart_replan(p, sc, &bad, &rrun, NULL, NULL, &rr), NART_OUT_OF_RANGE);
    CHECK(last_error_ok(p));
    bad = rv;
    bad.visits = visits;
    bad.n_visits = CELLS;
    EXPECT(nart_replan(p, sc, &bad, &rrun, NULL, NULL, &rr), NART_INVALID_ARGUMENT);
    bad.knowledge_agent = -1;
    bad.n_visits = 10;
    EXPECT(nart_replan(p, sc, &bad, &rrun, NULL, NULL, &rr), NART_INVALID_ARGUMENT);
    /* The text names the count and the grid's cells (0 or width * height). */
    CHECK(last_error_has(p, "at->n_visits = 10 entries: must be 0 or 256 (width * height)"));
    for (i = 0; i < CELLS; i++) poc[i] = 0.01f;
    bad = rv;
    bad.poc = poc;
    bad.n_poc = 10;
    EXPECT(nart_replan(p, sc, &bad, &rrun, NULL, NULL, &rr), NART_INVALID_ARGUMENT);
    CHECK(last_error_has(p, "at->n_poc = 10 entries: must be 0 or 256 (width * height)"));
    bad = rv;
    bad.states = bad_st;
    memcpy(bad_st, st, sizeof st);
    bad_st[1].cell = (uint16_t)(st[1].cell ^ 1);
    EXPECT(nart_replan(p, sc, &bad, &rrun, NULL, NULL, &rr), NART_STATE_MISMATCH);
    memcpy(bad_st, st, sizeof st);
    bad_st[1].heading = (int8_t)((st[1].heading + 1) % 8);
    EXPECT(nart_replan(p, sc, &bad, &rrun, NULL, NULL, &rr), NART_STATE_MISMATCH);
    bad_st[1].heading = 8;
    EXPECT(nart_replan(p, sc, &bad, &rrun, NULL, NULL, &rr), NART_INVALID_ARGUMENT);
    bad_st[1].heading = -3;
    EXPECT(nart_replan(p, sc, &bad, &rrun, NULL, NULL, &rr), NART_INVALID_ARGUMENT);
    memcpy(bad_st, st, sizeof st);
    bad_st[2].flying = 2;
    EXPECT(nart_replan(p, sc, &bad, &rrun, NULL, NULL, &rr), NART_INVALID_ARGUMENT);
    memcpy(bad_st, st, sizeof st);
    bad_st[0].energy = NAN;
    EXPECT(nart_replan(p, sc, &bad, &rrun, NULL, NULL, &rr), NART_OUT_OF_RANGE);
    bad_st[0].energy = -1.0f;
    EXPECT(nart_replan(p, sc, &bad, &rrun, NULL, NULL, &rr), NART_OUT_OF_RANGE);
    memcpy(bad_st, st, sizeof st);
    for (u = 0; u < n_uavs; u++) bad_st[u].flying = 0;
    EXPECT(nart_replan(p, sc, &bad, &rrun, NULL, NULL, &rr), NART_NO_FLYING_UAV);
    bad = rv;
    bad.s0 = 4000;
    EXPECT(nart_replan(p, sc, &bad, &rrun, NULL, NULL, &rr), NART_STATE_MISMATCH);
    {
        nart_last_exchange late[NART_MAX_AGENTS];
        memcpy(late, lx, sizeof lx);
        late[2].etd = S0 + 1;
        bad = rv;
        bad.last_exchange = late;
        EXPECT(nart_replan(p, sc, &bad, &rrun, NULL, NULL, &rr), NART_OUT_OF_RANGE);
    }
    bad = rv;
    for (i = 0; i < CELLS; i++) poc[i] = 0.01f;
    bad.poc = poc;
    bad.n_poc = CELLS;
    EXPECT(nart_replan(p, sc, &bad, &rrun, NULL, NULL, &rr), NART_OUT_OF_RANGE); /* sums to 2.56 */
    poc[5] = NAN;
    EXPECT(nart_replan(p, sc, &bad, &rrun, NULL, NULL, &rr), NART_OUT_OF_RANGE);
    {
        nart_plan_config zero = rrun;
        zero.chains = 0;
        EXPECT(nart_replan(p, sc, &rv, &zero, NULL, NULL, &rr), NART_OUT_OF_RANGE);
    }
    EXPECT(nart_replan(p, (nart_replan_scratch *)(void *)(scratch_mem + 64), &rv, &rrun, NULL, NULL, &rr),
           NART_INVALID_HANDLE);
    CHECK(memcmp(&rr, &untouched, sizeof rr) == 0);
    read_paths(p, after, len_after);
    CHECK(same_paths());

    /* A replan from the knowledge table at S0 (agent 0's view). */
    EXPECT(nart_planner_objective(p, &obj), NART_OK);
    EXPECT(nart_replan(p, sc, &rv, &rrun, NULL, NULL, &rr), NART_BUDGET_REACHED);
    printf("     before J %.6f, after J %.6f, %llu candidates, repaired %u\n", (double)rr.before.j,
           (double)rr.after.j, (unsigned long long)rr.candidates, (unsigned)rr.repaired);
    CHECK(score(&rr.after) >= score(&rr.before));
    CHECK(rr.candidates > 0 && rr.candidates <= rrun.budget);
    CHECK(rr.repaired == 0);
    read_paths(p, after, len_after);
    CHECK(past_unchanged());
    {
        nart_objective whole;
        nart_metrics m2;
        EXPECT(nart_planner_objective(p, &whole), NART_OK);
        EXPECT(nart_evaluate(p, &m2), NART_OK);
        CHECK(m2.j == whole.j);
    }

    /* Deterministic: the same inputs from the same plan give the same plan. */
    {
        uint16_t first[NART_MAX_AGENTS][NART_MAX_STEPS];
        size_t first_len[NART_MAX_AGENTS];
        memcpy(first, after, sizeof after);
        memcpy(first_len, len_after, sizeof len_after);
        EXPECT(restore(p), NART_OK);
        EXPECT(nart_planner_knowledge_at(p, S0), NART_OK);
        EXPECT(nart_replan(p, sc, &rv, &rrun, NULL, NULL, &rr2), NART_BUDGET_REACHED);
        CHECK(rr.before.j == rr2.before.j && rr.after.j == rr2.after.j && rr.after.e == rr2.after.e &&
              rr.candidates == rr2.candidates && rr.repaired == rr2.repaired);
        read_paths(p, after, len_after);
        int same = 1;
        for (u = 0; u < n_uavs; u++) {
            same &= first_len[u] == len_after[u] &&
                    memcmp(first[u], after[u], len_after[u] * sizeof(uint16_t)) == 0;
        }
        check(same, "the same replan twice gives the same plan", __LINE__);
    }

    /* A lost UAV (1), the known visits given as counts: its path ends at S0. */
    EXPECT(restore(p), NART_OK);
    memset(visits, 0, sizeof visits);
    for (u = 0; u < n_uavs; u++) {
        for (i = 0; i <= S0; i++) visits[before[u][i]]++;
    }
    memcpy(bad_st, st, sizeof st);
    bad_st[1].flying = 0;
    bad = rv;
    bad.states = bad_st;
    bad.knowledge_agent = -1;
    bad.visits = visits;
    bad.n_visits = CELLS;
    EXPECT(nart_replan(p, sc, &bad, &rrun, NULL, NULL, &rr), NART_BUDGET_REACHED);
    CHECK(score(&rr.after) >= score(&rr.before));
    read_paths(p, after, len_after);
    CHECK(past_unchanged());
    CHECK(len_after[1] == S0 + 1);
    CHECK(len_after[0] > S0 + 1 && len_after[2] > S0 + 1);

    /* An updated POC map (everything on one far cell), no visits. */
    EXPECT(restore(p), NART_OK);
    memset(poc, 0, sizeof poc);
    poc[15 * 16 + 15] = 0.5f;
    bad = rv;
    bad.knowledge_agent = -1;
    bad.poc = poc;
    bad.n_poc = CELLS;
    EXPECT(nart_replan(p, sc, &bad, &rrun, NULL, NULL, &rr), NART_BUDGET_REACHED);
    CHECK(score(&rr.after) >= score(&rr.before));
    read_paths(p, after, len_after);
    CHECK(past_unchanged());

    /* The callback cancels: still a valid plan, the past kept. */
    EXPECT(restore(p), NART_OK);
    {
        int calls = 0;
        EXPECT(nart_replan(p, sc, &rv, &rrun, cancel_at_once, &calls, &rr2), NART_CANCELLED);
        CHECK(calls >= 1);
        CHECK(score(&rr2.after) >= score(&rr2.before));
        read_paths(p, after, len_after);
        CHECK(past_unchanged());
    }

    EXPECT(nart_replan_scratch_deinit(sc), NART_OK);
    EXPECT(nart_replan(p, sc, &rv, &rrun, NULL, NULL, &rr), NART_INVALID_HANDLE);
    /* The ended scratch is named, not the live planner. */
    CHECK(last_error_has(p, "nart_replan: s is not an initialised replan scratch"));
    {
        size_t n = 0;
        EXPECT(nart_planner_uav_count(p, &n), NART_OK); /* the planner is fine */
        CHECK(n == n_uavs);
    }
    EXPECT(nart_replan_scratch_deinit(sc), NART_INVALID_HANDLE);
    EXPECT(nart_planner_deinit(p), NART_OK);
    return finish();
}
