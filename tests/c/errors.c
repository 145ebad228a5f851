/*
 * Every documented error path of the C API: NULL pointers, too-small
 * buffers, out-of-range enumeration values and indices, NaN inputs, calls in
 * the wrong order. Each must return its documented status, leave outputs
 * untouched, and crash nothing (run under ASan/UBSan by tests/c/run.sh).
 * Prints one line per check and "N passed, M failed".
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "nartplan.h"
#include "check.h"

static _Alignas(NART_PLANNER_ALIGN_MAX) unsigned char memory[NART_PLANNER_SIZE_MAX + 64];

static nart_planner *fresh(const nart_mission_config *cfg) {
    nart_planner *p = NULL;
    if (nart_planner_init(memory, NART_PLANNER_SIZE_MAX, cfg, &p) != NART_OK) {
        check(0, "fresh planner", __LINE__);
    }
    return p;
}

static int32_t cancel_at_once(void *user, uint64_t done, uint64_t total) {
    (void)done;
    (void)total;
    ++*(int *)user;
    return 0;
}

static void statuses(void) {
    const nart_status all[] = {NART_OK, NART_BUDGET_REACHED, NART_CANCELLED, NART_NULL_POINTER,
                               NART_INVALID_ARGUMENT, NART_OUT_OF_RANGE, NART_BUFFER_TOO_SMALL,
                               NART_WRONG_STATE, NART_CAPACITY_EXCEEDED, NART_INVALID_MISSION,
                               NART_INVALID_PLAN, NART_NOT_FOUND, NART_BAD_ALIGNMENT, NART_PANIC,
                               NART_INVALID_HANDLE, NART_OUT_OF_MEMORY, NART_BAD_MESSAGE,
                               NART_BAD_CRC, NART_WRONG_KIND, NART_TRUNCATED,
                               NART_STATE_MISMATCH, NART_NO_FLYING_UAV};
    size_t i, j;
    int distinct = 1, named = 1;
    for (i = 0; i < sizeof all / sizeof all[0]; i++) {
        const char *s = nart_status_str(all[i]);
        if (s == NULL || strcmp(s, "unknown status") == 0) named = 0;
        for (j = 0; j < i; j++) {
            if (strcmp(s, nart_status_str(all[j])) == 0) distinct = 0;
        }
    }
    check(named, "every status has its own text", __LINE__);
    check(distinct, "status texts are distinct", __LINE__);
    CHECK(strcmp(nart_status_str(12345), "unknown status") == 0);
    /* Flights and replan scratches return it too: its text is not the planner's alone. */
    CHECK(strstr(nart_status_str(NART_INVALID_HANDLE), "replan scratch") != NULL);
    CHECK(strstr(nart_status_str(NART_INVALID_HANDLE), "flight") != NULL);
    CHECK(strcmp(nart_status_str(-1), "unknown status") == 0);
    CHECK(NART_OK == 0 && NART_BUDGET_REACHED == 1 && NART_CANCELLED == 2);
    CHECK(nart_status_is_ok(NART_BUDGET_REACHED) && nart_status_is_ok(NART_CANCELLED));
    CHECK(!nart_status_is_ok(NART_NULL_POINTER));
    CHECK(strcmp(nart_version(), NART_VERSION) == 0);
    CHECK(nart_abi_version() == NART_ABI_VERSION);
    CHECK(nart_planner_size() <= NART_PLANNER_SIZE_MAX);
    CHECK(nart_planner_align() <= NART_PLANNER_ALIGN_MAX);
    CHECK(sizeof(nart_status) == 4 && sizeof(nart_use_case) == 4 && sizeof(nart_reward) == 4);
}

static void defaults(void) {
    nart_radio_params r, before;
    EXPECT(nart_mission_config_default(NULL), NART_NULL_POINTER);
    EXPECT(nart_radio_params_default(NULL), NART_NULL_POINTER);
    EXPECT(nart_cooperation_config_default(NULL), NART_NULL_POINTER);
    EXPECT(nart_schedule_default(NULL), NART_NULL_POINTER);
    EXPECT(nart_plan_config_default(NULL), NART_NULL_POINTER);
    EXPECT(nart_plan_config_for_budget(20000, NULL), NART_NULL_POINTER);
    {
        /* clamp(budget / 500,000, 1, 15) chains, 15 without a budget (0),
         * the rest as nart_plan_config_default. */
        const uint64_t budgets[] = {0, 1, 20000, 999999, 1000000, 7499999, 7500000, 100000000000ull};
        const uint32_t chains[] = {15, 1, 1, 1, 2, 14, 15, 15};
        nart_plan_config d, c;
        EXPECT(nart_plan_config_default(&d), NART_OK);
        for (size_t i = 0; i < sizeof budgets / sizeof budgets[0]; i++) {
            EXPECT(nart_plan_config_for_budget(budgets[i], &c), NART_OK);
            CHECK(c.budget == budgets[i] && c.chains == chains[i]);
            CHECK(c.seed == d.seed && memcmp(&c.schedule, &d.schedule, sizeof c.schedule) == 0);
        }
    }
    EXPECT(nart_radio_params_default(&r), NART_OK);
    CHECK(r.tx_power_dbm == 20.0f && r.sensitivity_dbm == -73.0f && isnan(r.reference_loss_db));
    CHECK(r.mode == NART_LINK_MODE_AUTO);
    memset(&before, 0xAB, sizeof before);
    r = before;
    EXPECT(nart_radio_profile(NULL, &r), NART_NULL_POINTER);
    EXPECT(nart_radio_profile("802.11g", NULL), NART_NULL_POINTER);
    EXPECT(nart_radio_profile("no-such-radio", &r), NART_NOT_FOUND);
    EXPECT(nart_radio_profile("", &r), NART_NOT_FOUND);
    CHECK(memcmp(&r, &before, sizeof r) == 0); /* untouched on failure */
    EXPECT(nart_radio_profile("lora-sf7", &r), NART_OK);
    CHECK(r.sensitivity_dbm == -123.0f && r.tx_power_dbm == 14.0f);
}

static void init_errors(void) {
    nart_mission_config cfg, bad;
    nart_planner *p = (nart_planner *)&passed; /* a sentinel: must stay as it is */
    nart_planner *const sentinel = p;
    nart_mission_config_default(&cfg);
    EXPECT(nart_planner_init(NULL, NART_PLANNER_SIZE_MAX, &cfg, &p), NART_NULL_POINTER);
    EXPECT(nart_planner_init(memory, NART_PLANNER_SIZE_MAX, NULL, &p), NART_NULL_POINTER);
    EXPECT(nart_planner_init(memory, NART_PLANNER_SIZE_MAX, &cfg, NULL), NART_NULL_POINTER);
    EXPECT(nart_planner_init(memory, nart_planner_size() - 1, &cfg, &p), NART_BUFFER_TOO_SMALL);
    EXPECT(nart_planner_init(memory + 1, NART_PLANNER_SIZE_MAX, &cfg, &p), NART_BAD_ALIGNMENT);
    bad = cfg;
    bad.cooperation.use_case = 7;
    EXPECT(nart_planner_init(memory, NART_PLANNER_SIZE_MAX, &bad, &p), NART_INVALID_ARGUMENT);
    bad = cfg;
    bad.cooperation.use_case = UINT32_MAX;
    EXPECT(nart_planner_init(memory, NART_PLANNER_SIZE_MAX, &bad, &p), NART_INVALID_ARGUMENT);
    bad = cfg;
    bad.cooperation.reward = 4;
    EXPECT(nart_planner_init(memory, NART_PLANNER_SIZE_MAX, &bad, &p), NART_INVALID_ARGUMENT);
    bad = cfg;
    bad.cooperation.role_based = 2;
    EXPECT(nart_planner_init(memory, NART_PLANNER_SIZE_MAX, &bad, &p), NART_INVALID_ARGUMENT);
    bad = cfg;
    bad.cooperation.overrides = 0x100;
    EXPECT(nart_planner_init(memory, NART_PLANNER_SIZE_MAX, &bad, &p), NART_INVALID_ARGUMENT);
    bad = cfg;
    bad.radio.mode = 3;
    EXPECT(nart_planner_init(memory, NART_PLANNER_SIZE_MAX, &bad, &p), NART_INVALID_ARGUMENT);
    bad = cfg;
    bad.width = 70000;
    EXPECT(nart_planner_init(memory, NART_PLANNER_SIZE_MAX, &bad, &p), NART_OUT_OF_RANGE);
    CHECK(p == sentinel); /* *out written only on success */
}

static void handles(void) {
    static _Alignas(NART_PLANNER_ALIGN_MAX) unsigned char zeros[NART_PLANNER_SIZE_MAX];
    nart_planner *never = (nart_planner *)(void *)zeros;
    nart_mission_config cfg;
    nart_planner *p;
    size_t n;
    nart_mission_config_default(&cfg);
    EXPECT(nart_planner_build(NULL), NART_NULL_POINTER);
    EXPECT(nart_planner_add_uav(NULL), NART_NULL_POINTER);
    EXPECT(nart_plan(NULL, NULL, NULL, NULL), NART_NULL_POINTER);
    EXPECT(nart_planner_deinit(NULL), NART_NULL_POINTER);
    EXPECT(nart_planner_build(never), NART_INVALID_HANDLE);
    EXPECT(nart_planner_uav_count(never, &n), NART_INVALID_HANDLE);
    EXPECT(nart_planner_deinit(never), NART_INVALID_HANDLE);
    p = fresh(&cfg);
    EXPECT(nart_planner_deinit(p), NART_OK);
    EXPECT(nart_planner_deinit(p), NART_INVALID_HANDLE);
    EXPECT(nart_planner_add_uav(p), NART_INVALID_HANDLE);
    EXPECT(nart_planner_build(p), NART_INVALID_HANDLE);
#ifdef NART_HAS_HEAP
    {
        nart_planner *h = NULL;
        EXPECT(nart_planner_new(NULL, &h), NART_NULL_POINTER);
        EXPECT(nart_planner_new(&cfg, NULL), NART_NULL_POINTER);
        EXPECT(nart_planner_new(&cfg, &h), NART_OK);
        EXPECT(nart_planner_deinit(h), NART_WRONG_STATE); /* heap planners are freed */
        EXPECT(nart_planner_add_uav(h), NART_OK);
        EXPECT(nart_planner_build(h), NART_OK);
        EXPECT(nart_planner_free(h), NART_OK);
        EXPECT(nart_planner_free(NULL), NART_OK);
        p = fresh(&cfg);
        EXPECT(nart_planner_free(p), NART_INVALID_HANDLE); /* caller memory: not a heap planner */
        EXPECT(nart_planner_deinit(p), NART_OK);
    }
#endif
}

static void setters(void) {
    nart_mission_config cfg;
    nart_planner *p;
    nart_radio_params r;
    nart_cooperation_config c;
    nart_agent_spec a = {NART_AGENT_UAV, 0, 0, 0};
    nart_gaussian g[NART_MAX_GAUSSIANS + 1];
    uint8_t mask[16 * 16];
    float poc[16 * 16];
    char small[8];
    int i;

    nart_mission_config_default(&cfg);
    p = fresh(&cfg);
    /* Wrong order on a fresh planner. */
    {
        nart_plan_config run;
        nart_objective obj;
        nart_metrics m;
        uint16_t cells[4] = {0, 1, 2, 3};
        size_t len = 4, n = 0;
        nart_plan_config_default(&run);
        EXPECT(nart_plan(p, &run, NULL, NULL), NART_WRONG_STATE);
        CHECK(last_error_has(p, "nart_planner_build"));
        EXPECT(nart_set_plan(p, cells, &len, 1), NART_WRONG_STATE);
        EXPECT(nart_path_cells(p, 0, cells, 4, &n), NART_WRONG_STATE);
        EXPECT(nart_evaluate(p, &m), NART_WRONG_STATE);
        EXPECT(nart_planner_objective(p, &obj), NART_WRONG_STATE);
        EXPECT(nart_planner_uav_count(p, &n), NART_WRONG_STATE);
    }
    /* A mission with no UAV does not build, and says why. */
    EXPECT(nart_planner_build(p), NART_INVALID_MISSION);
    CHECK(last_error_has(p, "no UAV"));
    /* last_error's own errors. */
    EXPECT(nart_planner_last_error(p, NULL, 8), NART_NULL_POINTER);
    EXPECT(nart_planner_last_error(p, small, 0), NART_BUFFER_TOO_SMALL);
    EXPECT(nart_planner_last_error(p, small, sizeof small), NART_BUFFER_TOO_SMALL);
    CHECK(strlen(small) == sizeof small - 1); /* truncated, NUL-terminated */
    EXPECT(nart_planner_last_error(NULL, small, sizeof small), NART_NULL_POINTER);

    /* Enumerations and flags. */
    EXPECT(nart_planner_set_use_case(p, 7), NART_INVALID_ARGUMENT);
    CHECK(last_error_has(p, "NART_USE_CASE_"));
    EXPECT(nart_planner_set_reward(p, 4), NART_INVALID_ARGUMENT);
    EXPECT(nart_planner_set_role_based(p, 2), NART_INVALID_ARGUMENT);
    EXPECT(nart_planner_set_use_case(p, NART_USE_CASE_MOBILE_ENTITY_2), NART_OK);
    EXPECT(nart_planner_set_reward(p, NART_REWARD_VOM), NART_OK);
    EXPECT(nart_planner_set_role_based(p, 1), NART_OK);
    nart_cooperation_config_default(&c);
    c.use_case = 99;
    EXPECT(nart_planner_set_cooperation(p, &c), NART_INVALID_ARGUMENT);
    EXPECT(nart_planner_set_cooperation(p, NULL), NART_NULL_POINTER);
    nart_radio_params_default(&r);
    r.mode = 42;
    EXPECT(nart_planner_set_radio(p, &r), NART_INVALID_ARGUMENT);
    EXPECT(nart_planner_set_radio(p, NULL), NART_NULL_POINTER);
    EXPECT(nart_planner_set_radio_profile(p, "no-such-radio"), NART_NOT_FOUND);
    EXPECT(nart_planner_set_radio_profile(p, NULL), NART_NULL_POINTER);
    EXPECT(nart_planner_set_radio_profile(p, "rfd900x"), NART_OK);
    a.kind = 3;
    EXPECT(nart_planner_add_agent(p, &a), NART_INVALID_ARGUMENT);
    a.kind = NART_AGENT_UAV;
    a.has_cell = 2;
    EXPECT(nart_planner_add_agent(p, &a), NART_INVALID_ARGUMENT);
    a.kind = NART_AGENT_STATIC_ENTITY;
    a.has_cell = 0;
    EXPECT(nart_planner_add_agent(p, &a), NART_INVALID_ARGUMENT);
    a.kind = NART_AGENT_MOBILE_ENTITY;
    a.has_cell = 1;
    EXPECT(nart_planner_add_agent(p, &a), NART_INVALID_ARGUMENT);
    EXPECT(nart_planner_add_agent(p, NULL), NART_NULL_POINTER);

    /* Numbers: NaN and out-of-range values, indices off the grid. */
    EXPECT(nart_planner_set_weights(p, NAN, 0.0f), NART_OUT_OF_RANGE);
    EXPECT(nart_planner_set_weights(p, 0.0f, INFINITY), NART_OUT_OF_RANGE);
    EXPECT(nart_planner_set_poc_uniform(p, NAN), NART_OUT_OF_RANGE);
    EXPECT(nart_planner_set_poc_uniform(p, 1.5f), NART_OUT_OF_RANGE);
    EXPECT(nart_planner_set_poc_uniform(p, -0.1f), NART_OUT_OF_RANGE);
    for (i = 0; i < 256; i++) poc[i] = 1.0f;
    EXPECT(nart_planner_set_poc_map(p, NULL, 256, 0.5f), NART_NULL_POINTER);
    EXPECT(nart_planner_set_poc_map(p, poc, 255, 0.5f), NART_INVALID_ARGUMENT);
    EXPECT(nart_planner_set_poc_map(p, poc, 256, NAN), NART_OUT_OF_RANGE);
    poc[17] = NAN;
    EXPECT(nart_planner_set_poc_map(p, poc, 256, 0.5f), NART_OUT_OF_RANGE);
    CHECK(last_error_has(p, "(1, 1)"));
    poc[17] = -1.0f;
    EXPECT(nart_planner_set_poc_map(p, poc, 256, 0.5f), NART_OUT_OF_RANGE);
    poc[17] = 1.0f;
    EXPECT(nart_planner_set_poc_map(p, poc, 256, 0.5f), NART_OK);
    for (i = 0; i <= NART_MAX_GAUSSIANS; i++) {
        g[i].x = 4.0f;
        g[i].y = 4.0f;
        g[i].sigma = 1.5f;
        g[i].weight = 1.0f;
    }
    EXPECT(nart_planner_set_poc_gaussians(p, g, NART_MAX_GAUSSIANS + 1, 0.6f), NART_CAPACITY_EXCEEDED);
    g[0].sigma = NAN;
    EXPECT(nart_planner_set_poc_gaussians(p, g, 1, 0.6f), NART_OUT_OF_RANGE);
    EXPECT(nart_planner_set_poc_gaussians(p, NULL, 1, 0.6f), NART_NULL_POINTER);
    EXPECT(nart_planner_set_poc_uniform(p, 0.648f), NART_OK);
    for (i = 0; i < 256; i++) mask[i] = 1;
    EXPECT(nart_planner_set_valid_mask(p, NULL, 256), NART_NULL_POINTER);
    EXPECT(nart_planner_set_valid_mask(p, mask, 100), NART_INVALID_ARGUMENT);
    mask[5] = 2;
    EXPECT(nart_planner_set_valid_mask(p, mask, 256), NART_INVALID_ARGUMENT);
    mask[5] = 0;
    EXPECT(nart_planner_set_valid_mask(p, mask, 256), NART_OK);
    EXPECT(nart_planner_add_uav_at(p, 16, 0), NART_OUT_OF_RANGE);
    EXPECT(nart_planner_add_uav_at(p, -1, 0), NART_OUT_OF_RANGE);
    CHECK(last_error_has(p, "off the 16 x 16 grid"));
    EXPECT(nart_planner_add_static_entity(p, 0, 99), NART_OUT_OF_RANGE);
    EXPECT(nart_planner_add_aoi_vertex(p, 0, 16), NART_OUT_OF_RANGE);
    /* A start on the cell the mask made invalid: accepted now, refused at build. */
    EXPECT(nart_planner_add_uav_at(p, 5, 0), NART_OK);
    EXPECT(nart_planner_build(p), NART_INVALID_MISSION);
    CHECK(last_error_has(p, "(5, 0) is not valid"));
    EXPECT(nart_planner_clear_agents(p), NART_OK);
    for (i = 0; i < NART_MAX_AGENTS; i++) EXPECT(nart_planner_add_uav(p), NART_OK);
    EXPECT(nart_planner_add_uav(p), NART_CAPACITY_EXCEEDED);
    CHECK(last_error_has(p, "capacity exceeded"));
    EXPECT(nart_planner_deinit(p), NART_OK);

    /* NaN in the config struct: accepted by init, named by build. */
    cfg.cell_m = NAN;
    p = fresh(&cfg);
    EXPECT(nart_planner_add_uav(p), NART_OK);
    EXPECT(nart_planner_build(p), NART_OUT_OF_RANGE);
    CHECK(last_error_has(p, "grid.cell_m"));
    EXPECT(nart_planner_deinit(p), NART_OK);
    nart_mission_config_default(&cfg);
    cfg.pod = NAN;
    p = fresh(&cfg);
    EXPECT(nart_planner_add_uav(p), NART_OK);
    EXPECT(nart_planner_build(p), NART_OUT_OF_RANGE);
    CHECK(last_error_has(p, "sensor.pod"));
    EXPECT(nart_planner_deinit(p), NART_OK);
    nart_mission_config_default(&cfg);
    cfg.radio.frequency_hz = NAN;
    p = fresh(&cfg);
    EXPECT(nart_planner_add_uav(p), NART_OK);
    EXPECT(nart_planner_build(p), NART_OUT_OF_RANGE);
    CHECK(last_error_has(p, "radio.frequency_hz"));
    EXPECT(nart_planner_deinit(p), NART_OK);
    nart_mission_config_default(&cfg);
    cfg.width = 65;
    cfg.height = 65; /* 4225 cells > NART_MAX_CELLS (4096; 256 with NART_CAPACITY_SMALL) */
    p = fresh(&cfg);
    EXPECT(nart_planner_add_uav(p), NART_OK);
    EXPECT(nart_planner_build(p), NART_CAPACITY_EXCEEDED);
    EXPECT(nart_planner_set_valid_mask(p, mask, 4225), NART_CAPACITY_EXCEEDED);
    EXPECT(nart_planner_deinit(p), NART_OK);
}

static void planning(void) {
    nart_mission_config cfg;
    nart_plan_config run;
    nart_planner *p;
    nart_objective obj, obj2;
    nart_metrics m, before;
    nart_waypoint wp[NART_MAX_STEPS];
    uint16_t cells[NART_MAX_STEPS], keep[NART_MAX_STEPS], sentinel[4] = {7, 7, 7, 7};
    uint16_t two[2 * NART_MAX_STEPS];
    size_t len = 0, len0 = 0, n = 0, lens[NART_MAX_AGENTS + 1] = {0};
    int calls = 0;
    size_t i;

    nart_mission_config_default(&cfg);
    cfg.width = 8;
    cfg.height = 8;
    cfg.cooperation.use_case = NART_USE_CASE_MUG;
    p = fresh(&cfg);
    EXPECT(nart_planner_add_uav(p), NART_OK);
    EXPECT(nart_planner_add_uav_at(p, 0, 0), NART_OK);
    EXPECT(nart_planner_build(p), NART_OK);
    EXPECT(nart_planner_uav_count(p, NULL), NART_NULL_POINTER);
    EXPECT(nart_planner_uav_count(p, &n), NART_OK);
    CHECK(n == 2);
    nart_plan_config_default(&run);
    run.seed = 3;
    run.chains = 2;
    run.budget = 3000;
    EXPECT(nart_plan(p, NULL, NULL, NULL), NART_NULL_POINTER);
    run.chains = 0;
    EXPECT(nart_plan(p, &run, NULL, NULL), NART_OUT_OF_RANGE);
    CHECK(last_error_has(p, "chains"));
    run.chains = 2;
    run.schedule.alpha = NAN;
    EXPECT(nart_plan(p, &run, NULL, NULL), NART_OUT_OF_RANGE);
    run.schedule.alpha = 0.954f;
    EXPECT(nart_path_cells(p, 0, cells, NART_MAX_STEPS, &len), NART_WRONG_STATE); /* no plan yet */
    /* Cancelled at the first callback (after a few thousand candidates of
     * chain 0): still a valid best-so-far plan. */
    run.budget = 0; /* the whole schedule, were it not cancelled */
    EXPECT(nart_plan(p, &run, cancel_at_once, &calls), NART_CANCELLED);
    run.budget = 3000;
    CHECK(calls == 1);
    EXPECT(nart_path_cells(p, 1, cells, NART_MAX_STEPS, &len), NART_OK);
    CHECK(len >= 1 && cells[0] == 0); /* the fixed start */
    EXPECT(nart_plan(p, &run, NULL, NULL), NART_BUDGET_REACHED);

    /* Reading paths. */
    EXPECT(nart_path_cells(p, 2, cells, NART_MAX_STEPS, &len), NART_OUT_OF_RANGE);
    EXPECT(nart_path_cells(p, SIZE_MAX, cells, NART_MAX_STEPS, &len), NART_OUT_OF_RANGE);
    EXPECT(nart_path_cells(p, 0, cells, NART_MAX_STEPS, NULL), NART_NULL_POINTER);
    EXPECT(nart_path_cells(NULL, 0, cells, NART_MAX_STEPS, &len), NART_NULL_POINTER);
    EXPECT(nart_path_cells(p, 0, NULL, 0, &len0), NART_BUFFER_TOO_SMALL);
    CHECK(len0 >= 2);
    len = 0;
    EXPECT(nart_path_cells(p, 0, sentinel, 3 < len0 - 1 ? 3 : len0 - 1, &len), NART_BUFFER_TOO_SMALL);
    CHECK(len == len0);
    CHECK(sentinel[0] == 7 && sentinel[1] == 7 && sentinel[2] == 7 && sentinel[3] == 7);
    EXPECT(nart_path_cells(p, 0, NULL, NART_MAX_STEPS, &len), NART_NULL_POINTER);
    EXPECT(nart_path_cells(p, 0, cells, NART_MAX_STEPS, &len), NART_OK);
    CHECK(len == len0);
    EXPECT(nart_path_waypoints(p, 0, wp, 1, &len), NART_BUFFER_TOO_SMALL);
    CHECK(len == len0);
    EXPECT(nart_path_waypoints(p, 0, wp, NART_MAX_STEPS, NULL), NART_NULL_POINTER);
    EXPECT(nart_path_waypoints(p, 5, wp, NART_MAX_STEPS, &len), NART_OUT_OF_RANGE);
    EXPECT(nart_path_waypoints(p, 0, wp, NART_MAX_STEPS, &len), NART_OK);
    {
        int ok = len == len0;
        for (i = 0; i < len && ok; i++) {
            ok = wp[i].x_m == ((float)(cells[i] % 8) + 0.5f) * 200.0f &&
                 wp[i].y_m == ((float)(cells[i] / 8) + 0.5f) * 200.0f && wp[i].z_m == 2.0f;
        }
        check(ok, "waypoints are cell centres at the UAV's altitude (uav 0: 2 m)", __LINE__);
    }
    EXPECT(nart_path_waypoints(p, 1, wp, NART_MAX_STEPS, &len), NART_OK);
    CHECK(wp[0].z_m == 4.0f && wp[0].x_m == 100.0f && wp[0].y_m == 100.0f);

    /* Objective and metrics. */
    EXPECT(nart_planner_objective(p, NULL), NART_NULL_POINTER);
    EXPECT(nart_planner_objective(p, &obj), NART_OK);
    EXPECT(nart_evaluate(p, NULL), NART_NULL_POINTER);
    EXPECT(nart_evaluate(p, &m), NART_OK);
    CHECK(m.j == obj.j && m.n_uavs == 2 && m.n_agents == 2 && m.lifetimes[0] == len0);
    CHECK(m.tpoc > 0.0f && m.tpoc <= 64.8f + 1e-3f && m.ep > 0.0f && m.ep <= 1.0f);

    /* Loading plans: bad ones are refused and the current plan is kept. */
    memcpy(keep, cells, len0 * sizeof cells[0]);
    EXPECT(nart_path_cells(p, 1, two + len0, NART_MAX_STEPS, &len), NART_OK);
    memcpy(two, keep, len0 * sizeof keep[0]);
    lens[0] = len0;
    lens[1] = len;
    EXPECT(nart_set_plan(p, NULL, lens, 2), NART_NULL_POINTER);
    EXPECT(nart_set_plan(p, two, NULL, 2), NART_NULL_POINTER);
    EXPECT(nart_set_plan(p, two, lens, NART_MAX_AGENTS + 1), NART_CAPACITY_EXCEEDED);
    EXPECT(nart_set_plan(p, two, lens, 1), NART_INVALID_PLAN);
    CHECK(last_error_has(p, "the mission has 2 UAVs"));
    {
        size_t big[2] = {NART_MAX_STEPS + 1, 1};
        EXPECT(nart_set_plan(p, two, big, 2), NART_CAPACITY_EXCEEDED);
    }
    /* Two rows away on the 8 x 8 grid (up, or down from the top two rows): not a move. */
    two[len0 - 1] = (uint16_t)(two[len0 - 2] < 48 ? two[len0 - 2] + 16 : two[len0 - 2] - 16);
    EXPECT(nart_set_plan(p, two, lens, 2), NART_INVALID_PLAN);
    CHECK(last_error_has(p, "not a move to a neighbouring cell"));
    two[len0 - 1] = 999; /* off the grid */
    EXPECT(nart_set_plan(p, two, lens, 2), NART_INVALID_PLAN);
    EXPECT(nart_path_cells(p, 0, cells, NART_MAX_STEPS, &len), NART_OK);
    CHECK(len == len0 && memcmp(cells, keep, len0 * sizeof keep[0]) == 0);
    two[len0 - 1] = keep[len0 - 1];
    lens[1] = 1;
    two[len0] = 1; /* uav 1 has a fixed start at cell 0 */
    EXPECT(nart_set_plan(p, two, lens, 2), NART_INVALID_PLAN);
    CHECK(last_error_has(p, "fixed start"));
    two[len0] = 0;
    EXPECT(nart_set_plan(p, two, lens, 2), NART_OK);
    EXPECT(nart_planner_objective(p, &obj2), NART_OK);
    EXPECT(nart_evaluate(p, &m), NART_OK);
    CHECK(m.j == obj2.j && m.lifetimes[1] == 1);

    /* A setter sends the planner back to configuring. */
    EXPECT(nart_planner_set_use_case(p, NART_USE_CASE_BASELINE_A), NART_OK);
    EXPECT(nart_plan(p, &run, NULL, NULL), NART_WRONG_STATE);
    memset(&before, 0x5A, sizeof before);
    m = before;
    EXPECT(nart_evaluate(p, &m), NART_WRONG_STATE);
    CHECK(memcmp(&m, &before, sizeof m) == 0); /* untouched on failure */
    EXPECT(nart_path_cells(p, 0, cells, NART_MAX_STEPS, &len), NART_WRONG_STATE);
    EXPECT(nart_planner_build(p), NART_OK);
    EXPECT(nart_plan(p, &run, NULL, NULL), NART_BUDGET_REACHED);
    EXPECT(nart_planner_deinit(p), NART_OK);
}

/* The last error is exactly the last call's: "" after a success, the text
 * of a failure (read-only calls included), the parameter and the function
 * for a refused argument. */
static int last_error_is(const nart_planner *p, const char *want) {
    char buf[NART_ERROR_CAPACITY];
    if (nart_planner_last_error(p, buf, sizeof buf) != NART_OK) return 0;
    if (strcmp(buf, want) != 0) {
        printf("     last error: \"%s\" (wanted \"%s\")\n", buf, want);
        return 0;
    }
    return 1;
}

static void last_errors(void) {
    nart_mission_config cfg;
    nart_planner *p;
    nart_objective obj;
    nart_metrics m;
    size_t n = 0, len = 0;
    uint16_t cells[4];
    uint8_t mask[3] = {1, 1, 1};
    uint32_t words[2] = {0, 0};
    char buf[NART_ERROR_CAPACITY];

    nart_mission_config_default(&cfg);
    cfg.width = 4;
    cfg.height = 4;
    p = fresh(&cfg);
    CHECK(last_error_is(p, "")); /* a fresh planner: no error */

    /* A failing setter, then a failing read-only call: the second's text. */
    EXPECT(nart_planner_set_valid_mask(p, mask, 3), NART_INVALID_ARGUMENT);
    CHECK(last_error_has(p, "16"));
    EXPECT(nart_planner_objective(p, NULL), NART_NULL_POINTER);
    CHECK(last_error_is(p, "nart_planner_objective: out is NULL"));
    EXPECT(nart_planner_objective(p, &obj), NART_WRONG_STATE); /* no plan: a text, not "" */
    CHECK(last_error_has(p, "nart_planner_objective"));
    EXPECT(nart_planner_uav_count(p, NULL), NART_NULL_POINTER);
    CHECK(last_error_is(p, "nart_planner_uav_count: out is NULL"));

    /* A success clears it: read-only and writing calls alike. */
    EXPECT(nart_planner_add_uav(p), NART_OK);
    CHECK(last_error_is(p, ""));
    EXPECT(nart_planner_build(p), NART_OK);
    EXPECT(nart_evaluate(p, NULL), NART_NULL_POINTER);
    CHECK(last_error_is(p, "nart_evaluate: out is NULL"));
    EXPECT(nart_planner_uav_count(p, &n), NART_OK);
    CHECK(n == 1);
    CHECK(last_error_is(p, ""));

    /* Every pointer argument by its header name. */
    EXPECT(nart_path_cells(p, 0, cells, 4, NULL), NART_NULL_POINTER);
    CHECK(last_error_is(p, "nart_path_cells: len is NULL"));
    EXPECT(nart_planner_set_poc_map(p, NULL, 16, 0.5f), NART_NULL_POINTER);
    CHECK(last_error_is(p, "nart_planner_set_poc_map: values is NULL"));
    EXPECT(nart_planner_set_radio(p, NULL), NART_NULL_POINTER);
    CHECK(last_error_is(p, "nart_planner_set_radio: radio is NULL"));
    EXPECT(nart_planner_set_radio_profile(p, "no-such-radio"), NART_NOT_FOUND);
    CHECK(last_error_has(p, "nart_planner_set_radio_profile: name"));
    EXPECT(nart_planner_set_cooperation(p, NULL), NART_NULL_POINTER);
    CHECK(last_error_is(p, "nart_planner_set_cooperation: c is NULL"));
    EXPECT(nart_planner_add_agent(p, NULL), NART_NULL_POINTER);
    CHECK(last_error_is(p, "nart_planner_add_agent: spec is NULL"));
    EXPECT(nart_plan(p, NULL, NULL, NULL), NART_NULL_POINTER);
    CHECK(last_error_is(p, "nart_plan: cfg is NULL"));
    EXPECT(nart_set_plan(p, cells, NULL, 1), NART_NULL_POINTER);
    CHECK(last_error_is(p, "nart_set_plan: lens is NULL"));
    EXPECT(nart_planner_load_mission(p, NULL, 10), NART_NULL_POINTER);
    CHECK(last_error_is(p, "nart_planner_load_mission: msg is NULL"));
    EXPECT(nart_planner_encode_mission(p, 0, NULL, 0, NULL), NART_NULL_POINTER);
    CHECK(last_error_is(p, "nart_planner_encode_mission: len is NULL"));
    EXPECT(nart_planner_encode_mission(p, 0, NULL, NART_MISSION_MAX_BYTES, &len), NART_NULL_POINTER);
    CHECK(last_error_is(p, "nart_planner_encode_mission: out is NULL"));
    /* Misaligned: an out-parameter one byte into a word. */
    EXPECT(nart_planner_uav_count(p, (size_t *)(void *)((unsigned char *)words + 1)),
           NART_BAD_ALIGNMENT);
    CHECK(last_error_has(p, "nart_planner_uav_count: out is misaligned"));
    EXPECT(nart_planner_objective(p, (nart_objective *)(void *)((unsigned char *)words + 1)),
           NART_BAD_ALIGNMENT);
    CHECK(last_error_has(p, "nart_planner_objective: out is misaligned"));

    /* The functions of the plan: a refused read names its function. */
    EXPECT(nart_path_cells(p, 0, cells, 4, &len), NART_WRONG_STATE);
    CHECK(last_error_has(p, "nart_path_cells needs a plan"));
    EXPECT(nart_evaluate(p, &m), NART_WRONG_STATE);
    CHECK(last_error_has(p, "nart_evaluate"));

    /* nart_planner_last_error itself neither sets nor clears it. */
    EXPECT(nart_planner_last_error(p, NULL, 10), NART_NULL_POINTER);
    CHECK(last_error_has(p, "nart_evaluate"));
    EXPECT(nart_planner_last_error(p, buf, sizeof buf), NART_OK);
    CHECK(last_error_has(p, "nart_evaluate"));
    EXPECT(nart_planner_deinit(p), NART_OK);
}

/* Global rendezvous no plan can meet: Baseline B (distance links of 10 m
 * range, 2 m between UAV altitude levels) with 7 UAVs flying at 2, 4, ...,
 * 14 m puts UAVs 0 and 6 12 m apart even in the same cell, beyond the range:
 * nart_plan refuses the mission before the search, with the status its
 * header documents (SPEC 9), and no plan is made. */
static void unmeetable(void) {
    nart_mission_config cfg;
    nart_plan_config run;
    nart_planner *p;
    uint16_t cells[NART_MAX_STEPS];
    size_t len = 0;
    int i;
    nart_mission_config_default(&cfg);
    cfg.cooperation.use_case = NART_USE_CASE_BASELINE_B;
    p = fresh(&cfg);
    for (i = 0; i < 7; i++) EXPECT(nart_planner_add_uav(p), NART_OK);
    EXPECT(nart_planner_build(p), NART_OK);
    nart_plan_config_for_budget(2000, &run);
    EXPECT(nart_plan(p, &run, NULL, NULL), NART_INVALID_MISSION);
    CHECK(last_error_has(p, "cannot be met"));
    CHECK(last_error_has(p, "UAVs 0 and 6"));
    EXPECT(nart_path_cells(p, 0, cells, NART_MAX_STEPS, &len), NART_WRONG_STATE); /* no plan */
    EXPECT(nart_planner_deinit(p), NART_OK);
}

/* The chains' capacity is published and named by the refusal. */
static void chains_capacity(void) {
    nart_mission_config cfg;
    nart_plan_config run;
    nart_planner *p;
    CHECK(NART_MAX_CHAINS == 4096);
    nart_mission_config_default(&cfg);
    cfg.width = 4;
    cfg.height = 4;
    p = fresh(&cfg);
    EXPECT(nart_planner_add_uav(p), NART_OK);
    EXPECT(nart_planner_build(p), NART_OK);
    nart_plan_config_for_budget(8, &run);
    run.chains = NART_MAX_CHAINS + 1;
    EXPECT(nart_plan(p, &run, NULL, NULL), NART_CAPACITY_EXCEEDED);
    CHECK(last_error_has(p, "4097 annealing chains"));
    CHECK(last_error_has(p, "at most 4096"));
    run.chains = NART_MAX_CHAINS; /* the bound itself is accepted (8 chains run: the budget) */
    EXPECT(nart_plan(p, &run, NULL, NULL), NART_BUDGET_REACHED);
    EXPECT(nart_planner_deinit(p), NART_OK);
}

/* Counts past a capacity: the text names the parameter, the value and the
 * limit by its header name. */
static void capacity_texts(void) {
    nart_mission_config cfg;
    nart_planner *p;
    static uint16_t cells[NART_MAX_AGENTS * NART_MAX_STEPS + 1];
    static float values[NART_MAX_CELLS + 1];
    static uint8_t big[NART_MESSAGE_MAX_BYTES + 1];
    nart_gaussian g[NART_MAX_GAUSSIANS + 1];
    size_t lens[NART_MAX_AGENTS + 1] = {0};
    char want[NART_ERROR_CAPACITY];
    memset(g, 0, sizeof g);
    nart_mission_config_default(&cfg);
    p = fresh(&cfg);
    EXPECT(nart_planner_add_uav(p), NART_OK);
    EXPECT(nart_planner_add_uav(p), NART_OK);
    EXPECT(nart_planner_build(p), NART_OK);
    /* One path longer than a plan's whole capacity (16 x 512 = 8192 cells):
     * the path is blamed, not cells. */
    lens[0] = NART_MAX_STEPS * NART_MAX_AGENTS + 1;
    lens[1] = 0;
    EXPECT(nart_set_plan(p, cells, lens, 2), NART_CAPACITY_EXCEEDED);
    snprintf(want, sizeof want, "nart_set_plan: lens[0] = %d cells in one path: at most %d supported (NART_MAX_STEPS)",
             NART_MAX_STEPS * NART_MAX_AGENTS + 1, NART_MAX_STEPS);
    CHECK(last_error_is(p, want));
    lens[0] = 1;
    lens[1] = NART_MAX_STEPS + 1;
    EXPECT(nart_set_plan(p, cells, lens, 2), NART_CAPACITY_EXCEEDED);
    snprintf(want, sizeof want, "nart_set_plan: lens[1] = %d cells in one path: at most %d supported (NART_MAX_STEPS)",
             NART_MAX_STEPS + 1, NART_MAX_STEPS);
    CHECK(last_error_is(p, want));
    EXPECT(nart_set_plan(p, cells, lens, NART_MAX_AGENTS + 1), NART_CAPACITY_EXCEEDED);
    snprintf(want, sizeof want, "nart_set_plan: n_paths = %d paths: at most %d supported (NART_MAX_AGENTS)",
             NART_MAX_AGENTS + 1, NART_MAX_AGENTS);
    CHECK(last_error_is(p, want));
    /* A POC map's count is checked against the grid first, as the valid mask's. */
    EXPECT(nart_planner_set_poc_map(p, values, NART_MAX_CELLS + 1, 0.5f), NART_INVALID_ARGUMENT);
    snprintf(want, sizeof want, "a per-cell table has %d values", NART_MAX_CELLS + 1);
    CHECK(last_error_has(p, want));
    EXPECT(nart_planner_set_poc_gaussians(p, g, NART_MAX_GAUSSIANS + 1, 0.5f), NART_CAPACITY_EXCEEDED);
    snprintf(want, sizeof want,
             "nart_planner_set_poc_gaussians: n = %d components: at most %d supported (NART_MAX_GAUSSIANS)",
             NART_MAX_GAUSSIANS + 1, NART_MAX_GAUSSIANS);
    CHECK(last_error_is(p, want));
    /* A received message longer than any message. */
    EXPECT(nart_planner_load_mission(p, big, sizeof big), NART_BAD_MESSAGE);
    snprintf(want, sizeof want,
             "nart_planner_load_mission: len = %d bytes: at most %d supported (NART_MESSAGE_MAX_BYTES)",
             NART_MESSAGE_MAX_BYTES + 1, NART_MESSAGE_MAX_BYTES);
    CHECK(last_error_is(p, want));
    EXPECT(nart_planner_deinit(p), NART_OK);
}

int main(void) {
    statuses();
    unmeetable();
    chains_capacity();
    capacity_texts();
    defaults();
    init_errors();
    handles();
    setters();
    planning();
    last_errors();
    return finish();
}
