/* See mission.h. Plain C99 + the nartplan header; no malloc. */
#include "mission.h"


static nart_status fail(const nart_planner *p, FILE *err, const char *what, nart_status s)
{
    char msg[NART_ERROR_CAPACITY];
    msg[0] = '\0';
    if (p != NULL) {
        (void)nart_planner_last_error(p, msg, sizeof msg);
    }
    fprintf(err, "FAIL: %s returned %ld (%s)%s%s\n", what, (long)s, nart_status_str(s),
            msg[0] ? ": " : "", msg);
    return s;
}

#define CHECK(p, call)                                                                   \
    do {                                                                                 \
        nart_status s_ = (call);                                                         \
        if (s_ != NART_OK) {                                                             \
            return fail((p), err, #call, s_);                                            \
        }                                                                                \
    } while (0)

/* A planner for environment A's grid (16 x 16 cells of 200 m, uniform POC
 * 0.648, defaults otherwise) with cooperation `use_case`, in `mem`. */
static nart_status init_env_a(void *mem, size_t len, uint32_t use_case, FILE *err, nart_planner **out)
{
    struct nart_mission_config cfg;
    nart_planner *p = NULL;
    CHECK(NULL, nart_mission_config_default(&cfg));
    cfg.width = 16;
    cfg.height = 16;
    cfg.cell_m = 200.0f;
    cfg.poc_total = 0.648f;
    cfg.cooperation.use_case = use_case;
    CHECK(NULL, nart_planner_init(mem, len, &cfg, &p));
    *out = p;
    return NART_OK;
}

nart_status fw_init(void *mem, size_t len, FILE *err, nart_planner **out)
{
    /* The header's capacity set (NART_CAPACITY_SMALL defined or not) must be
     * the library's, or NART_MAX_* and the buffer sizes describe another build. */
    if (nart_capacity_set() != NART_CAPACITY_SET) {
        fprintf(err, "FAIL: the library has capacity set %lu, the header %lu (define NART_CAPACITY_SMALL "
                     "exactly when linking a library built with the feature small)\n",
                (unsigned long)nart_capacity_set(), (unsigned long)NART_CAPACITY_SET);
        return NART_INVALID_ARGUMENT;
    }
    fprintf(stdout, "capacity set %lu: %lu agents, %lu cells, %lu steps\n", (unsigned long)NART_CAPACITY_SET,
            (unsigned long)NART_MAX_AGENTS, (unsigned long)NART_MAX_CELLS, (unsigned long)NART_MAX_STEPS);
    return init_env_a(mem, len, NART_USE_CASE_MUG, err, out);
}

nart_status fw_build(nart_planner *p, FILE *err)
{
    for (int i = 0; i < 3; i++) {
        CHECK(p, nart_planner_add_uav(p));
    }
    CHECK(p, nart_planner_build(p));
    return NART_OK;
}

/* nart_plan with the defaults but `seed`, `budget` and `chains`. */
static nart_status plan_with(nart_planner *p, uint64_t seed, uint64_t budget, uint32_t chains, FILE *err)
{
    struct nart_plan_config pc;
    CHECK(p, nart_plan_config_default(&pc));
    pc.seed = seed;
    pc.budget = budget;
    pc.chains = chains;
    nart_status s = nart_plan(p, &pc, NULL, NULL);
    if (!nart_status_is_ok(s)) {
        return fail(p, err, "nart_plan", s);
    }
    return s;
}

nart_status fw_plan(nart_planner *p, uint64_t budget, FILE *err)
{
    return plan_with(p, FW_SEED, budget, FW_CHAINS, err);
}

uint64_t fw_fnv1a64(uint64_t h, const uint8_t *bytes, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        h ^= bytes[i];
        h *= 0x100000001b3ull;
    }
    return h;
}

static uint32_t f32_bits(float f)
{
    union {
        float f;
        uint32_t u;
    } v;
    v.f = f;
    return v.u;
}

/* Prints "digest <prefix><what> N lens a,b,c fnv1a64 0x..." for the current plan's paths. */
static nart_status report_paths(nart_planner *p, const char *prefix, const char *what, FILE *out, FILE *err)
{
    static uint16_t cells[NART_MAX_STEPS];
    size_t n_uavs = 0;
    uint64_t h = FW_FNV_OFFSET;

    CHECK(p, nart_planner_uav_count(p, &n_uavs));
    fprintf(out, "digest %s%s %u lens", prefix, what, (unsigned)n_uavs);
    for (size_t u = 0; u < n_uavs; u++) {
        size_t len = 0;
        CHECK(p, nart_path_cells(p, u, cells, NART_MAX_STEPS, &len));
        uint8_t le[2] = {(uint8_t)(len & 0xff), (uint8_t)(len >> 8)};
        h = fw_fnv1a64(h, le, 2);
        for (size_t i = 0; i < len; i++) {
            le[0] = (uint8_t)(cells[i] & 0xff);
            le[1] = (uint8_t)(cells[i] >> 8);
            h = fw_fnv1a64(h, le, 2);
        }
        fprintf(out, "%s%u", u ? "," : " ", (unsigned)len);
    }
    /* Two 32-bit halves: newlib-nano's printf has no 64-bit conversions. */
    fprintf(out, " fnv1a64 0x%08lx%08lx\n", (unsigned long)(h >> 32), (unsigned long)(h & 0xffffffffu));
    return NART_OK;
}

/* Phase 1's digest lines of the current plan, each "digest <prefix>...". */
static nart_status report_plan(nart_planner *p, const char *prefix, nart_status plan_status, FILE *out, FILE *err)
{
    struct nart_objective obj;
    struct nart_metrics m;
    nart_status s;

    CHECK(p, nart_planner_objective(p, &obj));
    fprintf(out, "digest %sstatus %ld (%s)\n", prefix, (long)plan_status, nart_status_str(plan_status));
    fprintf(out, "digest %sJ 0x%08lx E 0x%08lx\n", prefix, (unsigned long)f32_bits(obj.j),
            (unsigned long)f32_bits(obj.e));
    s = report_paths(p, prefix, "paths", out, err);
    if (s != NART_OK) {
        return s;
    }
    CHECK(p, nart_evaluate(p, &m));
    fprintf(out, "digest %seval J 0x%08lx E 0x%08lx TPOC 0x%08lx EP 0x%08lx ETR %lu\n", prefix,
            (unsigned long)f32_bits(m.j), (unsigned long)f32_bits(m.e),
            (unsigned long)f32_bits(m.tpoc), (unsigned long)f32_bits(m.ep), (unsigned long)m.etr);
    return NART_OK;
}

nart_status fw_report(nart_planner *p, nart_status plan_status, FILE *out, FILE *err)
{
    return report_plan(p, "", plan_status, out, err);
}

nart_status fw_rendezvous(nart_planner *p, struct fw_rendezvous *rv, FILE *out, FILE *err)
{
    static uint8_t msg[NART_KNOWLEDGE_MAX_BYTES];
    size_t n_uavs = 0, len = 0;
    uint64_t h;

    /* What UAV 0 knows at FW_S0 through the plan's own exchanges, sent as
     * its knowledge message: digested to compare the targets. (The replan
     * below assumes all three meet at FW_S0, so it uses every visit.) */
    CHECK(p, nart_planner_knowledge_at(p, FW_S0));
    CHECK(p, nart_planner_encode_knowledge(p, 0, FW_S0, FW_S0, FW_S0, msg, sizeof msg, &len));
    h = fw_fnv1a64(FW_FNV_OFFSET, msg, len);
    fprintf(out, "digest knowledge at s0 %u agent 0 message %lu bytes fnv1a64 0x%08lx%08lx\n", (unsigned)FW_S0,
            (unsigned long)len, (unsigned long)(h >> 32), (unsigned long)(h & 0xffffffffu));
    CHECK(p, nart_planner_uav_count(p, &n_uavs));
    for (size_t u = 0; u < n_uavs; u++) {
        CHECK(p, nart_uav_state_at(p, u, FW_S0, &rv->states[u]));
        /* All three meet at s0: everyone's last exchange is s0. */
        rv->last[u].etd = FW_S0;
        rv->last[u].relay = FW_S0;
    }
    CHECK(p, nart_rendezvous_default(&rv->at));
    rv->at.s0 = FW_S0;
    rv->at.states = rv->states;
    rv->at.n_states = n_uavs;
    rv->at.last_exchange = rv->last;
    rv->at.n_last_exchange = n_uavs; /* 3 UAVs, no entity: the agents are the UAVs */
    /* The known visits: every UAV's cells of steps 0..=FW_S0 (all three
     * meet, so each knows all of them). */
    for (size_t c = 0; c < FW_CELLS; c++) {
        rv->visits[c] = 0;
    }
    for (size_t u = 0; u < n_uavs; u++) {
        static uint16_t cells[NART_MAX_STEPS];
        size_t len = 0;
        CHECK(p, nart_path_cells(p, u, cells, NART_MAX_STEPS, &len));
        for (size_t i = 0; i <= FW_S0 && i < len; i++) {
            rv->visits[cells[i]]++;
        }
    }
    rv->at.knowledge_agent = -1;
    rv->at.visits = rv->visits;
    rv->at.n_visits = FW_CELLS;
    return NART_OK;
}

nart_status fw_replan(nart_planner *p, void *scratch_mem, size_t scratch_len,
                      const struct fw_rendezvous *rv, uint64_t budget,
                      struct nart_replan_result *res, FILE *err)
{
    struct nart_plan_config pc;
    nart_replan_scratch *sc = NULL;

    CHECK(p, nart_replan_scratch_init(scratch_mem, scratch_len, &sc));
    CHECK(p, nart_plan_config_default(&pc));
    pc.seed = FW_REPLAN_SEED;
    pc.budget = budget;
    pc.chains = FW_REPLAN_CHAINS;
    nart_status s = nart_replan(p, sc, &rv->at, &pc, NULL, NULL, res);
    if (!nart_status_is_ok(s)) {
        return fail(p, err, "nart_replan", s);
    }
    CHECK(p, nart_replan_scratch_deinit(sc));
    return s;
}

nart_status fw_report_replan(nart_planner *p, nart_status replan_status,
                             const struct nart_replan_result *res, FILE *out, FILE *err)
{
    struct nart_objective obj;
    nart_status s;

    fprintf(out, "digest replan s0 %u status %ld (%s)\n", (unsigned)FW_S0, (long)replan_status,
            nart_status_str(replan_status));
    fprintf(out, "digest replan before J 0x%08lx after J 0x%08lx E 0x%08lx candidates %lu repaired %lu\n",
            (unsigned long)f32_bits(res->before.j), (unsigned long)f32_bits(res->after.j),
            (unsigned long)f32_bits(res->after.e), (unsigned long)res->candidates,
            (unsigned long)res->repaired);
    CHECK(p, nart_planner_objective(p, &obj));
    fprintf(out, "digest replan whole J 0x%08lx E 0x%08lx\n", (unsigned long)f32_bits(obj.j),
            (unsigned long)f32_bits(obj.e));
    s = report_paths(p, "", "replan paths", out, err);
    if (s != NART_OK) {
        return s;
    }
    if (res->after.j - res->after.penalty < res->before.j - res->before.penalty) {
        fprintf(err, "FAIL: the replan is worse over the rest than the current plan\n");
        return NART_INVALID_PLAN;
    }
    return NART_OK;
}

static nart_status flight_fail(const nart_flight *f, FILE *err, const char *what, nart_status s)
{
    char msg[NART_ERROR_CAPACITY];
    msg[0] = '\0';
    if (f != NULL) {
        (void)nart_flight_last_error(f, msg, sizeof msg);
    }
    fprintf(err, "FAIL: %s returned %ld (%s)%s%s\n", what, (long)s, nart_status_str(s),
            msg[0] ? ": " : "", msg);
    return s;
}

#define FCHECK(f, call)                                                                  \
    do {                                                                                 \
        nart_status s_ = (call);                                                         \
        if (s_ != NART_OK) {                                                             \
            return flight_fail((f), err, #call, s_);                                     \
        }                                                                                \
    } while (0)

/* FNV-1a 64 of flight f's paths, as report_paths hashes a planner's. */
static nart_status flight_paths_hash(const nart_flight *f, size_t n_uavs, uint64_t *out, FILE *err)
{
    static uint16_t cells[NART_MAX_STEPS];
    uint64_t h = FW_FNV_OFFSET;
    for (size_t u = 0; u < n_uavs; u++) {
        size_t len = 0;
        FCHECK(f, nart_flight_path_cells(f, u, cells, NART_MAX_STEPS, &len));
        uint8_t le[2] = {(uint8_t)(len & 0xff), (uint8_t)(len >> 8)};
        h = fw_fnv1a64(h, le, 2);
        for (size_t i = 0; i < len; i++) {
            le[0] = (uint8_t)(cells[i] & 0xff);
            le[1] = (uint8_t)(cells[i] >> 8);
            h = fw_fnv1a64(h, le, 2);
        }
    }
    *out = h;
    return NART_OK;
}

nart_status fw_flight(nart_planner *p, void *mem2, size_t len2, void *fmem0, void *fmem1, size_t flen,
                      uint64_t budget, FILE *out, FILE *err)
{
    static uint16_t cells[3 * NART_MAX_STEPS];
    static uint8_t know[2][NART_KNOWLEDGE_MAX_BYTES];
    static uint8_t delta[2][NART_PLAN_DELTA_MAX_BYTES];
    size_t lens[3], know_len[2], delta_len[2], n_uavs = 0, at = 0;
    nart_planner *p2 = NULL;
    nart_planner *planners[2];
    nart_flight *f[2] = {NULL, NULL};
    struct nart_flight_meeting mt[2];
    struct nart_plan_config pc;
    uint64_t paths[2];
    nart_status s;

    /* The second instance: same mission, p's current plan. */
    s = fw_init(mem2, len2, err, &p2);
    if (s != NART_OK) {
        return s;
    }
    s = fw_build(p2, err);
    if (s != NART_OK) {
        return s;
    }
    CHECK(p, nart_planner_uav_count(p, &n_uavs));
    for (size_t u = 0; u < n_uavs && u < 3; u++) {
        CHECK(p, nart_path_cells(p, u, cells + at, NART_MAX_STEPS, &lens[u]));
        at += lens[u];
    }
    CHECK(p2, nart_set_plan(p2, cells, lens, n_uavs));
    planners[0] = p;
    planners[1] = p2;
    CHECK(p, nart_flight_init(fmem0, flen, p, 0, &f[0]));
    CHECK(p2, nart_flight_init(fmem1, flen, p2, 1, &f[1]));

    for (int i = 0; i < 2; i++) {
        for (uint16_t step = 0; step <= FW_MEET; step++) {
            FCHECK(f[i], nart_flight_observe(f[i], step));
        }
        FCHECK(f[i], nart_flight_knowledge_message(f[i], know[i], sizeof know[i], &know_len[i]));
    }
    for (int i = 0; i < 2; i++) {
        const uint8_t *peer = know[1 - i];
        size_t peer_len = know_len[1 - i];
        FCHECK(f[i], nart_flight_delta_message(f[i], &peer, &peer_len, 1, delta[i], sizeof delta[i],
                                               &delta_len[i]));
    }
    CHECK(p, nart_plan_config_default(&pc));
    pc.budget = budget;
    pc.chains = FW_FLIGHT_CHAINS;
    for (int i = 0; i < 2; i++) {
        const uint8_t *msgs[2] = {know[1 - i], delta[1 - i]};
        size_t mlens[2] = {know_len[1 - i], delta_len[1 - i]};
        s = nart_flight_meet(f[i], planners[i], FW_MEET, 0x3, msgs, mlens, 2, &pc, &mt[i]);
        if (!nart_status_is_ok(s)) {
            return fail(planners[i], err, "nart_flight_meet", s);
        }
        s = flight_paths_hash(f[i], n_uavs, &paths[i], err);
        if (s != NART_OK) {
            return s;
        }
        fprintf(out,
                "digest flight uav%d meet %u status %ld digest 0x%08lx%08lx candidates %lu paths "
                "0x%08lx%08lx\n",
                i, (unsigned)FW_MEET, (long)s, (unsigned long)(mt[i].digest >> 32),
                (unsigned long)(mt[i].digest & 0xffffffffu), (unsigned long)mt[i].candidates,
                (unsigned long)(paths[i] >> 32), (unsigned long)(paths[i] & 0xffffffffu));
    }
    if (mt[0].digest != mt[1].digest || paths[0] != paths[1]) {
        fprintf(err, "FAIL: the two members of the meeting computed different plans\n");
        return NART_INVALID_PLAN;
    }
    for (int i = 0; i < 2; i++) {
        FCHECK(f[i], nart_flight_deinit(f[i]));
    }
    CHECK(p2, nart_planner_deinit(p2));
    return NART_OK;
}

/* One team of phase 4: `n_uavs` free UAVs and, if `entity`, a mobile entity. */
static nart_status plan_team(void *mem, size_t len, const char *prefix, uint32_t use_case, int n_uavs, int entity,
                             uint64_t budget, FILE *out, FILE *err)
{
    nart_planner *p = NULL;
    nart_status s = init_env_a(mem, len, use_case, err, &p);
    if (s != NART_OK) {
        return s;
    }
    for (int i = 0; i < n_uavs; i++) {
        CHECK(p, nart_planner_add_uav(p));
    }
    if (entity) {
        CHECK(p, nart_planner_add_mobile_entity(p));
    }
    CHECK(p, nart_planner_build(p));
    nart_status ps = plan_with(p, FW_TEAMS_SEED, budget, FW_TEAMS_CHAINS, err);
    if (!nart_status_is_ok(ps)) {
        return ps;
    }
    s = report_plan(p, prefix, ps, out, err);
    if (s != NART_OK) {
        return s;
    }
    CHECK(p, nart_planner_deinit(p));
    return NART_OK;
}

nart_status fw_teams(void *mem, size_t len, uint64_t budget, FILE *out, FILE *err)
{
    nart_status s = plan_team(mem, len, "team4 ", NART_USE_CASE_MUG, 4, 0, budget, out, err);
    if (s != NART_OK) {
        return s;
    }
    return plan_team(mem, len, "mee1 ", NART_USE_CASE_MOBILE_ENTITY_1, 3, 1, budget, out, err);
}
