/*
 * The mission getters and the rendezvous helpers of the C API, against
 * values worked out by hand: a 4 x 4 grid of 10 m cells, two UAVs with
 * fixed paths given by nart_set_plan, an all-meet rendezvous at s0 = 2, UAV
 * states built from positions in metres and headings in degrees.
 * Prints one line per check and "N passed, M failed".
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "nartplan.h"
#include "check.h"

static _Alignas(NART_PLANNER_ALIGN_MAX) unsigned char memory[NART_PLANNER_SIZE_MAX];
static _Alignas(NART_PLANNER_ALIGN_MAX) unsigned char memory2[NART_PLANNER_SIZE_MAX];
static _Alignas(NART_REPLAN_SCRATCH_ALIGN_MAX) unsigned char scratch_mem[NART_REPLAN_SCRATCH_SIZE_MAX];
static uint8_t msg[NART_MISSION_MAX_BYTES];

/* Cell index of (x, y) on the 4 x 4 grid. */
#define C(x, y) ((uint16_t)((y) * 4 + (x)))

int main(void) {
    nart_mission_config cfg;
    nart_planner *p = NULL, *q = NULL;
    nart_mission_info info;
    nart_uav_state st[NART_MAX_AGENTS], at_s0, s;
    nart_last_exchange lx[NART_MAX_AGENTS];
    nart_rendezvous rv;
    nart_replan_scratch *sc = NULL;
    nart_replan_result rr;
    nart_plan_config run;
    uint16_t visits[16], want_visits[16] = {0};
    /* UAV 0: (0,0) -> (1,0) -> (2,1) -> (2,2); UAV 1: (3,3) -> (2,3) -> (1,3) -> (0,3). */
    const uint16_t cells[8] = {C(0, 0), C(1, 0), C(2, 1), C(2, 2), C(3, 3), C(2, 3), C(1, 3), C(0, 3)};
    const size_t lens[2] = {4, 4};
    uint32_t kind = 99;
    size_t len = 0, u;

    nart_mission_config_default(&cfg);
    cfg.width = 4;
    cfg.height = 4;
    cfg.cell_m = 10.0f;
    cfg.altitude_step_m = 3.0f;
    cfg.energy_budget = 5000.0f;
    cfg.cooperation.use_case = NART_USE_CASE_MUG;
    EXPECT(nart_planner_init(memory, sizeof memory, &cfg, &p), NART_OK);
    EXPECT(nart_planner_mission_info(p, &info), NART_WRONG_STATE); /* not built */
    CHECK(last_error_has(p, "nart_planner_mission_info needs a mission"));
    EXPECT(nart_planner_add_uav_at(p, 0, 0), NART_OK);
    EXPECT(nart_planner_add_uav_at(p, 3, 3), NART_OK);
    EXPECT(nart_planner_build(p), NART_OK);

    /* The getters: what the configuration said. */
    EXPECT(nart_planner_mission_info(p, NULL), NART_NULL_POINTER);
    CHECK(last_error_has(p, "nart_planner_mission_info: out is NULL"));
    EXPECT(nart_planner_mission_info(p, &info), NART_OK);
    CHECK(info.width == 4 && info.height == 4 && info.n_cells == 16);
    CHECK(info.cell_m == 10.0f && info.altitude_step_m == 3.0f && info.energy_budget == 5000.0f);
    CHECK(info.use_case == NART_USE_CASE_MUG);
    CHECK(info.n_agents == 2 && info.n_uavs == 2);
    EXPECT(nart_planner_agent_kind(p, 1, &kind), NART_OK);
    CHECK(kind == NART_AGENT_UAV);
    EXPECT(nart_planner_agent_kind(p, 2, &kind), NART_OUT_OF_RANGE);
    EXPECT(nart_planner_agent_kind(p, 0, NULL), NART_NULL_POINTER);

    /* A mission loaded from a message: the same grid; its use case is the one
     * its cooperation settings are (MUG: w1 = 1, w2 = 0, UAVs relay). */
    EXPECT(nart_planner_encode_mission(p, 0, msg, sizeof msg, &len), NART_OK);
    EXPECT(nart_planner_init(memory2, sizeof memory2, &cfg, &q), NART_OK);
    EXPECT(nart_planner_load_mission(q, msg, len), NART_OK);
    memset(&info, 0, sizeof info);
    EXPECT(nart_planner_mission_info(q, &info), NART_OK);
    CHECK(info.width == 4 && info.height == 4 && info.cell_m == 10.0f);
    CHECK(info.altitude_step_m == 3.0f && info.energy_budget == 5000.0f && info.n_agents == 2);
    CHECK(info.use_case == NART_USE_CASE_MUG);
    EXPECT(nart_planner_deinit(q), NART_OK);

    /* States from telemetry: (25 m, 37 m) is cell (2, 3) = 14; headings are
     * counter-clockwise from +x, the nearest multiple of 45 degrees. */
    EXPECT(nart_uav_state_from_position(p, 25.0f, 37.0f, 90.0f, 50.0f, &s), NART_OK);
    CHECK(s.cell == 14 && s.heading == 2 && s.flying == 1 && s.energy == 50.0f);
    EXPECT(nart_uav_state_from_position(p, 25.0f, 37.0f, 100.0f, 50.0f, &s), NART_OK);
    CHECK(s.heading == 2);
    EXPECT(nart_uav_state_from_position(p, 25.0f, 37.0f, 112.5f, 50.0f, &s), NART_OK);
    CHECK(s.heading == 3);
    EXPECT(nart_uav_state_from_position(p, 0.0f, 0.0f, -45.0f, 1.0f, &s), NART_OK);
    CHECK(s.cell == 0 && s.heading == 7);
    EXPECT(nart_uav_state_from_position(p, 39.9f, 0.0f, 0.0f, 1.0f, &s), NART_OK);
    CHECK(s.cell == 3 && s.heading == 0);
    EXPECT(nart_uav_state_from_position(p, 5.0f, 5.0f, NAN, 1.0f, &s), NART_OK);
    CHECK(s.cell == 0 && s.heading == -1); /* NaN: it has not moved */
    EXPECT(nart_uav_state_from_position(p, 40.0f, 0.0f, 0.0f, 1.0f, &s), NART_OUT_OF_RANGE);
    EXPECT(nart_uav_state_from_position(p, -0.1f, 0.0f, 0.0f, 1.0f, &s), NART_OUT_OF_RANGE);
    EXPECT(nart_uav_state_from_position(p, 5.0f, NAN, 0.0f, 1.0f, &s), NART_OUT_OF_RANGE);
    EXPECT(nart_uav_state_from_position(p, 5.0f, 5.0f, INFINITY, 1.0f, &s), NART_OUT_OF_RANGE);
    EXPECT(nart_uav_state_from_position(p, 5.0f, 5.0f, 0.0f, 1.0f, NULL), NART_NULL_POINTER);
    CHECK(last_error_has(p, "nart_uav_state_from_position: out is NULL"));
    EXPECT(nart_uav_state_from_cell(p, 3, 0, 180.0f, 7.0f, &s), NART_OK);
    CHECK(s.cell == 3 && s.heading == 4 && s.energy == 7.0f);
    EXPECT(nart_uav_state_from_cell(p, 4, 0, 0.0f, 7.0f, &s), NART_OUT_OF_RANGE);

    /* The all-meet rendezvous at s0 = 2 of a plan given by hand. */
    EXPECT(nart_planner_rendezvous_all_meet(p, 2, st, 2, lx, 2, visits, 16, &rv), NART_WRONG_STATE);
    EXPECT(nart_set_plan(p, cells, lens, 2), NART_OK);
    EXPECT(nart_planner_rendezvous_all_meet(p, 2, st, 1, lx, 2, visits, 16, &rv), NART_INVALID_ARGUMENT);
    CHECK(last_error_has(p, "n_states = 1"));
    EXPECT(nart_planner_rendezvous_all_meet(p, 2, st, 2, lx, 2, visits, 15, &rv), NART_INVALID_ARGUMENT);
    EXPECT(nart_planner_rendezvous_all_meet(p, 2, st, 2, lx, 2, NULL, 16, &rv), NART_NULL_POINTER);
    CHECK(last_error_has(p, "nart_planner_rendezvous_all_meet: visits is NULL"));
    EXPECT(nart_planner_rendezvous_all_meet(p, 4, st, 2, lx, 2, visits, 16, &rv), NART_OUT_OF_RANGE);
    EXPECT(nart_planner_rendezvous_all_meet(p, 2, st, 2, lx, 2, visits, 16, &rv), NART_OK);
    /* UAV 0 is at (2,1) = 6 after the move (+1, +1): heading 1; UAV 1 at
     * (1,3) = 13 after (-1, 0): heading 4. */
    CHECK(st[0].cell == 6 && st[0].heading == 1 && st[0].flying == 1);
    CHECK(st[1].cell == 13 && st[1].heading == 4 && st[1].flying == 1);
    for (u = 0; u < 2; u++) {
        EXPECT(nart_uav_state_at(p, u, 2, &at_s0), NART_OK);
        CHECK(st[u].energy == at_s0.energy && st[u].energy < 5000.0f);
        CHECK(lx[u].etd == 2 && lx[u].relay == 2);
    }
    /* Steps 0..=2 of both paths: one visit each of 0, 1, 6 and 15, 14, 13. */
    want_visits[0] = want_visits[1] = want_visits[6] = 1;
    want_visits[15] = want_visits[14] = want_visits[13] = 1;
    CHECK(memcmp(visits, want_visits, sizeof visits) == 0);
    CHECK(rv.s0 == 2 && rv.states == st && rv.n_states == 2 && rv.last_exchange == lx);
    CHECK(rv.n_last_exchange == 2 && rv.knowledge_agent == -1 && rv.visits == visits);
    CHECK(rv.n_visits == 16 && rv.poc == NULL && rv.n_poc == 0);

    /* It is a valid rendezvous: the replan accepts it. */
    EXPECT(nart_replan_scratch_init(scratch_mem, sizeof scratch_mem, &sc), NART_OK);
    nart_plan_config_default(&run);
    run.seed = 5;
    run.chains = 1;
    run.budget = 500;
    {
        nart_status r = nart_replan(p, sc, &rv, &run, NULL, NULL, &rr);
        if (!nart_status_is_ok(r)) printf("     got %d (%s)\n", (int)r, nart_status_str(r));
        CHECK(nart_status_is_ok(r));
    }
    EXPECT(nart_replan_scratch_deinit(sc), NART_OK);
    EXPECT(nart_planner_deinit(p), NART_OK);

    return finish();
}
