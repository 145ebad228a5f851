/*
 * The flight loop in C (issue 16): three UAVs of environment A (the mission
 * of example.c), each with its own planner instance and its own flight
 * agent, fly step by step. At step MEET UAVs 0 and 1 meet: each sends its
 * knowledge (with its plan revisions), then its plan delta for the peer it
 * heard, through plain byte buffers; each calls nart_flight_meet with a
 * replan budget. Checks: the two members' digests and paths agree, their
 * pasts (steps 0..MEET) are unchanged, the non-member's path is unchanged,
 * the members' revisions advanced to 1. At step LATER UAV 2 meets UAV 0
 * (merge only): it adopts the two newer paths and then agrees with it.
 * Then the error paths: NULLs, a wrong mission, bad members, a truncated
 * message, steps out of order, small buffers, ended handles.
 */
#include <inttypes.h>
#include <stdio.h>
#include <string.h>

#include "check.h"

#define N 3
#define MEET 20
#define LATER 40

static _Alignas(NART_PLANNER_ALIGN_MAX) unsigned char planner_mem[N + 1][NART_PLANNER_SIZE_MAX];
static _Alignas(NART_FLIGHT_ALIGN_MAX) unsigned char flight_mem[N + 1][NART_FLIGHT_SIZE_MAX];
static uint8_t know[N][NART_KNOWLEDGE_MAX_BYTES];
static size_t know_len[N];
static uint8_t delta[N][NART_PLAN_DELTA_MAX_BYTES];
static size_t delta_len[N];
static uint16_t before[N][NART_MAX_STEPS];
static size_t before_len[N];

static int setup(nart_planner **p, unsigned char *mem, size_t n_uavs) {
    nart_mission_config mission;
    nart_plan_config run;
    size_t i;
    nart_mission_config_default(&mission);
    mission.cooperation.use_case = NART_USE_CASE_MUG;
    if (nart_planner_init(mem, NART_PLANNER_SIZE_MAX, &mission, p) != NART_OK) return 0;
    for (i = 0; i < n_uavs; i++) {
        if (nart_planner_add_uav(*p) != NART_OK) return 0;
    }
    if (nart_planner_build(*p) != NART_OK) return 0;
    nart_plan_config_default(&run);
    run.seed = 7;
    run.budget = 5000;
    run.chains = 4;
    return nart_status_is_ok(nart_plan(*p, &run, NULL, NULL));
}

/* Path of UAV u as flight f holds it, into cells; its length (0 on error). */
static size_t path_of(const nart_flight *f, size_t u, uint16_t *cells) {
    size_t len = 0;
    if (nart_flight_path_cells(f, u, cells, NART_MAX_STEPS, &len) != NART_OK) return 0;
    return len;
}

static int same_path(const nart_flight *a, const nart_flight *b, size_t u) {
    uint16_t x[NART_MAX_STEPS], y[NART_MAX_STEPS];
    size_t lx = path_of(a, u, x), ly = path_of(b, u, y);
    return lx > 0 && lx == ly && memcmp(x, y, lx * sizeof x[0]) == 0;
}

static int observe_to(nart_flight *f, uint16_t from, uint16_t to) {
    uint16_t s;
    for (s = from; s <= to; s++) {
        if (nart_flight_observe(f, s) != NART_OK) return 0;
    }
    return 1;
}

static void errors(nart_planner **p, nart_flight **f) {
    nart_flight_meeting out;
    nart_planner *other = NULL;
    const uint8_t *msgs[2];
    size_t lens[2], need = 0, len;
    uint64_t d;
    uint32_t r;
    char why[NART_ERROR_CAPACITY];
    uint16_t cells[NART_MAX_STEPS];
    nart_flight *g = NULL;

    /* NULLs and sizes. */
    CHECK(nart_flight_size() <= NART_FLIGHT_SIZE_MAX);
    CHECK(nart_flight_align() <= NART_FLIGHT_ALIGN_MAX);
    EXPECT(nart_flight_init(NULL, NART_FLIGHT_SIZE_MAX, p[0], 0, &g), NART_NULL_POINTER);
    EXPECT(nart_flight_init(flight_mem[N], NART_FLIGHT_SIZE_MAX, p[0], 0, NULL), NART_NULL_POINTER);
    EXPECT(nart_flight_init(flight_mem[N], NART_FLIGHT_SIZE_MAX, NULL, 0, &g), NART_NULL_POINTER);
    EXPECT(nart_flight_init(flight_mem[N], 16, p[0], 0, &g), NART_BUFFER_TOO_SMALL);
    CHECK(last_error_has(p[0], "len"));
    {
        /* One byte short: the text names len, its value and the size needed. */
        char want[NART_ERROR_CAPACITY];
        snprintf(want, sizeof want,
                 "nart_flight_init: len = %zu bytes is too small: at least %zu needed (nart_flight_size())",
                 nart_flight_size() - 1, nart_flight_size());
        EXPECT(nart_flight_init(flight_mem[N], nart_flight_size() - 1, p[0], 0, &g),
               NART_BUFFER_TOO_SMALL);
        CHECK(last_error_has(p[0], want));
    }
    EXPECT(nart_flight_init(flight_mem[N] + 1, NART_FLIGHT_SIZE_MAX - 1, p[0], 0, &g),
           NART_BAD_ALIGNMENT);
    EXPECT(nart_flight_init(flight_mem[N], NART_FLIGHT_SIZE_MAX, p[0], N, &g), NART_OUT_OF_RANGE);
    CHECK(g == NULL);
    EXPECT(nart_flight_observe(NULL, 0), NART_NULL_POINTER);
    EXPECT(nart_flight_digest(f[0], NULL), NART_NULL_POINTER);
    EXPECT(nart_flight_digest(NULL, &d), NART_NULL_POINTER);
    EXPECT(nart_flight_revision(f[0], N, &r), NART_OUT_OF_RANGE);
    EXPECT(nart_flight_path_cells(f[0], 0, cells, NART_MAX_STEPS, NULL), NART_NULL_POINTER);
    EXPECT(nart_flight_path_cells(f[0], N, cells, NART_MAX_STEPS, &len), NART_OUT_OF_RANGE);
    CHECK(nart_flight_last_error(f[0], why, sizeof why) == NART_OK && strstr(why, "uav") != NULL);
    EXPECT(nart_flight_path_cells(f[0], 0, cells, 1, &need), NART_BUFFER_TOO_SMALL);
    CHECK(need == before_len[0]);
    EXPECT(nart_flight_knowledge_message(f[0], know[0], 4, &need), NART_BUFFER_TOO_SMALL);
    CHECK(need == know_len[0] || need > 4);
    EXPECT(nart_flight_knowledge_message(f[0], NULL, 0, NULL), NART_NULL_POINTER);

    /* Steps in order: f[0] observed LATER last. */
    EXPECT(nart_flight_observe(f[0], LATER), NART_OUT_OF_RANGE);
    CHECK(nart_flight_last_error(f[0], why, sizeof why) == NART_OK && strstr(why, "expected") != NULL);
    EXPECT(nart_flight_meet(f[0], p[0], LATER - 1, 0x3, NULL, NULL, 0, NULL, &out), NART_OUT_OF_RANGE);

    /* Members: without this UAV, beyond the mission's. */
    EXPECT(nart_flight_meet(f[0], p[0], LATER, 0x2, NULL, NULL, 0, NULL, &out), NART_INVALID_ARGUMENT);
    EXPECT(nart_flight_meet(f[0], p[0], LATER, 0x9, NULL, NULL, 0, NULL, &out), NART_INVALID_ARGUMENT);
    CHECK(last_error_has(p[0], "members"));
    EXPECT(nart_flight_meet(f[0], p[0], LATER, 0x1, NULL, NULL, 0, NULL, NULL), NART_NULL_POINTER);
    EXPECT(nart_flight_meet(NULL, p[0], LATER, 0x1, NULL, NULL, 0, NULL, &out), NART_NULL_POINTER);
    EXPECT(nart_flight_meet(f[0], p[0], LATER, 0x1, NULL, NULL, 1, NULL, &out), NART_NULL_POINTER);
    EXPECT(nart_flight_meet(f[0], p[0], LATER, 0x1, NULL, NULL, NART_FLIGHT_MAX_MESSAGES + 1, NULL,
                            &out),
           NART_CAPACITY_EXCEEDED);

    /* A wrong mission: a planner of four UAVs. */
    if (setup(&other, planner_mem[N], 4)) {
        EXPECT(nart_flight_meet(f[0], other, LATER, 0x1, NULL, NULL, 0, NULL, &out),
               NART_WRONG_MISSION);
        /* A knowledge message of the other mission. */
        EXPECT(nart_flight_init(flight_mem[N], NART_FLIGHT_SIZE_MAX, other, 3, &g), NART_OK);
        EXPECT(nart_flight_knowledge_message(g, know[2], sizeof know[2], &know_len[2]), NART_OK);
        msgs[0] = know[2];
        lens[0] = know_len[2];
        EXPECT(nart_flight_meet(f[0], p[0], LATER, 0x1, msgs, lens, 1, NULL, &out),
               NART_WRONG_MISSION);
        CHECK(last_error_has(p[0], "received message 0"));
        /* The delta for it is refused the same way: same status, same text
         * after the function's name, nothing written. */
        {
            char meet_why[NART_ERROR_CAPACITY], delta_why[NART_ERROR_CAPACITY];
            const char *m = "nart_flight_meet: ", *dl = "nart_flight_delta_message: ";
            size_t untouched = 12345;
            CHECK(nart_planner_last_error(p[0], meet_why, sizeof meet_why) == NART_OK);
            EXPECT(nart_flight_delta_message(f[0], msgs, lens, 1, delta[2], sizeof delta[2],
                                             &untouched),
                   NART_WRONG_MISSION);
            CHECK(untouched == 12345);
            CHECK(nart_flight_last_error(f[0], delta_why, sizeof delta_why) == NART_OK);
            CHECK(strncmp(meet_why, m, strlen(m)) == 0 && strncmp(delta_why, dl, strlen(dl)) == 0);
            CHECK(strcmp(meet_why + strlen(m), delta_why + strlen(dl)) == 0);
            CHECK(strstr(delta_why, "another mission") != NULL);
        }
        EXPECT(nart_flight_deinit(g), NART_OK);
        EXPECT(nart_flight_deinit(g), NART_INVALID_HANDLE);
        EXPECT(nart_flight_observe(g, 0), NART_INVALID_HANDLE);
        /* A meeting with the ended flight names f, not the live planner. */
        EXPECT(nart_flight_meet(g, p[0], LATER, 0x1, NULL, NULL, 0, NULL, &out), NART_INVALID_HANDLE);
        CHECK(last_error_has(p[0], "nart_flight_meet: f is not an initialised flight"));
        nart_planner_deinit(other);
    } else {
        CHECK(!"the four-UAV planner builds and plans");
    }

    /* Truncated and damaged messages. */
    msgs[0] = know[0];
    lens[0] = know_len[0] - 1;
    EXPECT(nart_flight_meet(f[2], p[2], LATER, 0x5, msgs, lens, 1, NULL, &out), NART_TRUNCATED);
    lens[0] = know_len[0];
    know[0][know_len[0] - 1] ^= 0xff;
    EXPECT(nart_flight_meet(f[2], p[2], LATER, 0x5, msgs, lens, 1, NULL, &out), NART_BAD_CRC);
    EXPECT(nart_flight_delta_message(f[2], msgs, lens, 1, delta[2], sizeof delta[2], &need),
           NART_BAD_CRC);
    know[0][know_len[0] - 1] ^= 0xff;
    /* A delta without the knowledge message of its sender. */
    msgs[0] = delta[0];
    lens[0] = delta_len[0];
    EXPECT(nart_flight_meet(f[2], p[2], LATER, 0x5, msgs, lens, 1, NULL, &out), NART_WRONG_KIND);
    /* Nothing of that changed f[2]. */
    CHECK(same_path(f[2], f[0], 0) && same_path(f[2], f[0], 1));
}

int main(void) {
    nart_planner *p[N + 1];
    nart_flight *f[N];
    nart_flight_meeting mt[2];
    nart_plan_config budget;
    uint64_t d[N];
    uint32_t r;
    uint16_t cells[NART_MAX_STEPS];
    size_t u, i, len;
    const uint8_t *msgs[4];
    size_t lens[4];
    int ok;

    /* Three planners, the same mission and plan (the planner is deterministic). */
    for (i = 0; i < N; i++) {
        CHECK(setup(&p[i], planner_mem[i], N));
        EXPECT(nart_flight_init(flight_mem[i], sizeof flight_mem[i], p[i], i, &f[i]), NART_OK);
        EXPECT(nart_flight_digest(f[i], &d[i]), NART_OK);
    }
    CHECK(d[0] == d[1] && d[1] == d[2]);
    for (u = 0; u < N; u++) {
        before_len[u] = path_of(f[0], u, before[u]);
        CHECK(before_len[u] > LATER);
        EXPECT(nart_flight_revision(f[0], u, &r), NART_OK);
        CHECK(r == 0);
    }

    /* Fly to MEET. */
    for (i = 0; i < N; i++) CHECK(observe_to(f[i], 0, MEET));

    /* UAVs 0 and 1 meet: knowledge first, then the delta for the peer heard. */
    for (i = 0; i < 2; i++) {
        EXPECT(nart_flight_knowledge_message(f[i], know[i], sizeof know[i], &know_len[i]), NART_OK);
    }
    for (i = 0; i < 2; i++) {
        const uint8_t *peer = know[1 - i];
        size_t peer_len = know_len[1 - i];
        EXPECT(nart_flight_delta_message(f[i], &peer, &peer_len, 1, delta[i], sizeof delta[i],
                                         &delta_len[i]),
               NART_OK);
    }
    /* nart_message_kind tells the two messages of a meeting apart (a delta
     * was kind 5 without a macro, found by fuzz/fuzz_targets/flight.rs). */
    {
        uint32_t kind = 0;
        uint64_t spot[2];
        EXPECT(nart_message_kind(know[0], know_len[0], &kind), NART_OK);
        CHECK(kind == NART_MESSAGE_KIND_KNOWLEDGE);
        EXPECT(nart_message_kind(delta[0], delta_len[0], &kind), NART_OK);
        CHECK(kind == NART_MESSAGE_KIND_PLAN_DELTA);
        /* A misaligned out-parameter: NART_BAD_ALIGNMENT, nothing written. */
        spot[0] = spot[1] = 0;
        EXPECT(nart_message_kind(delta[0], delta_len[0],
                                 (uint32_t *)(void *)((unsigned char *)spot + 1)),
               NART_BAD_ALIGNMENT);
        CHECK(spot[0] == 0 && spot[1] == 0);
    }
    nart_plan_config_default(&budget);
    budget.budget = 3000;
    budget.chains = 2;
    for (i = 0; i < 2; i++) {
        msgs[0] = know[1 - i];
        lens[0] = know_len[1 - i];
        msgs[1] = delta[1 - i];
        lens[1] = delta_len[1 - i];
        ok = nart_status_is_ok(nart_flight_meet(f[i], p[i], MEET, 0x3, msgs, lens, 2, &budget, &mt[i]));
        CHECK(ok);
        CHECK(mt[i].replanned == 1 && mt[i].candidates > 0 && mt[i].candidates <= 3000);
        CHECK(mt[i].adopted == 0 && mt[i].behind == 0);
        CHECK(mt[i].after.j - mt[i].after.penalty >= mt[i].before.j - mt[i].before.penalty);
    }
    CHECK(mt[0].seed == mt[1].seed);
    CHECK(mt[0].digest == mt[1].digest);
    for (i = 0; i < N; i++) EXPECT(nart_flight_digest(f[i], &d[i]), NART_OK);
    CHECK(d[0] == d[1] && d[0] == mt[0].digest);
    CHECK(d[2] != d[0]);
    printf("meeting at step %d: digest %016" PRIx64 ", %" PRIu64 " candidates\n", MEET, d[0],
           mt[0].candidates);
    for (u = 0; u < N; u++) CHECK(same_path(f[0], f[1], u));
    /* The members' pasts and the non-member's whole path unchanged. */
    for (u = 0; u < 2; u++) {
        len = path_of(f[0], u, cells);
        CHECK(len > MEET && memcmp(cells, before[u], (MEET + 1) * sizeof cells[0]) == 0);
        EXPECT(nart_flight_revision(f[0], u, &r), NART_OK);
        CHECK(r == 1);
    }
    len = path_of(f[0], 2, cells);
    CHECK(len == before_len[2] && memcmp(cells, before[2], len * sizeof cells[0]) == 0);
    EXPECT(nart_flight_revision(f[0], 2, &r), NART_OK);
    CHECK(r == 0);
    CHECK(same_path(f[0], f[2], 2));

    /* Later UAV 2 meets UAV 0 and merges only: it adopts the two newer paths. */
    CHECK(observe_to(f[0], MEET + 1, LATER));
    CHECK(observe_to(f[2], MEET + 1, LATER));
    EXPECT(nart_flight_knowledge_message(f[0], know[0], sizeof know[0], &know_len[0]), NART_OK);
    EXPECT(nart_flight_knowledge_message(f[2], know[2], sizeof know[2], &know_len[2]), NART_OK);
    msgs[0] = know[2];
    lens[0] = know_len[2];
    EXPECT(nart_flight_delta_message(f[0], msgs, lens, 1, delta[0], sizeof delta[0], &delta_len[0]),
           NART_OK);
    msgs[0] = delta[0]; /* any order */
    lens[0] = delta_len[0];
    msgs[1] = know[0];
    lens[1] = know_len[0];
    EXPECT(nart_flight_meet(f[2], p[2], LATER, 0x5, msgs, lens, 2, NULL, &mt[0]), NART_OK);
    CHECK(mt[0].adopted == 0x3 && mt[0].replanned == 0 && mt[0].conflicts == 0);
    EXPECT(nart_flight_digest(f[0], &d[0]), NART_OK);
    EXPECT(nart_flight_digest(f[2], &d[2]), NART_OK);
    CHECK(d[2] == d[0] && mt[0].digest == d[2]);
    for (u = 0; u < N; u++) CHECK(same_path(f[0], f[2], u));

    errors(p, f);

    for (i = 0; i < N; i++) {
        EXPECT(nart_flight_deinit(f[i]), NART_OK);
        nart_planner_deinit(p[i]);
    }
    return finish();
}
