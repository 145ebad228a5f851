/*
 * Messages through the C API: missions, plans and knowledge snapshots encoded
 * on one planner and loaded on another (the receiver's mission, plan, J and
 * knowledge must equal the sender's), the compact form, and every error of
 * a damaged or misdirected message: a flipped bit (NART_BAD_CRC), truncation
 * (NART_TRUNCATED), a message of another kind (NART_WRONG_KIND), bad magic,
 * version or length (NART_BAD_MESSAGE), too-small buffers (the needed size
 * reported, the buffer untouched), NULLs and calls in the wrong state.
 * The envelope is checked independently: its header bytes by hand and its
 * CRC with a bitwise CRC-32 written here (zlib's: reflected, 0xEDB88320).
 * Runs under ASan/UBSan too (tests/c/run.sh). Prints "N passed, M failed".
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "nartplan.h"
#include "check.h"

static _Alignas(NART_PLANNER_ALIGN_MAX) unsigned char mem_a[NART_PLANNER_SIZE_MAX];
static _Alignas(NART_PLANNER_ALIGN_MAX) unsigned char mem_b[NART_PLANNER_SIZE_MAX];
static _Alignas(NART_PLANNER_ALIGN_MAX) unsigned char mem_c[NART_PLANNER_SIZE_MAX];
static _Alignas(NART_PLANNER_ALIGN_MAX) unsigned char mem_d[NART_PLANNER_SIZE_MAX];

static uint32_t bits(float f) {
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return u;
}

/* CRC-32 as zlib's crc32(), bit by bit (independent of the library's table). */
static uint32_t crc32_ref(const uint8_t *b, size_t n) {
    uint32_t c = 0xFFFFFFFFu;
    size_t i;
    int k;
    for (i = 0; i < n; i++) {
        c ^= b[i];
        for (k = 0; k < 8; k++) c = (c & 1u) ? (c >> 1) ^ 0xEDB88320u : c >> 1;
    }
    return ~c;
}

static uint32_t le32(const uint8_t *b) {
    return (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
}

static void put_le32(uint8_t *b, uint32_t v) {
    b[0] = (uint8_t)v;
    b[1] = (uint8_t)(v >> 8);
    b[2] = (uint8_t)(v >> 16);
    b[3] = (uint8_t)(v >> 24);
}

/* Rewrites the CRC of a message of n bytes (a forged but intact envelope). */
static void reseal(uint8_t *m, size_t n) {
    put_le32(m + n - 4, crc32_ref(m, n - 4));
}

/* The envelope by hand: "NART", version 2, the kind, the payload length
 * (LE) = n - 14, and the CRC-32 of everything before it. */
static int envelope_ok(const uint8_t *m, size_t n, uint8_t kind) {
    return n >= 14 && memcmp(m, "NART", 4) == 0 && m[4] == 2 && m[5] == kind &&
           le32(m + 6) == n - 14 && le32(m + n - 4) == crc32_ref(m, n - 4);
}

/* The sender's mission: 8 x 8 cells, two invalid, a two-Gaussian POC map
 * (not uniform, so the compact form quantises it), MUG, a free UAV, a UAV
 * fixed at (0, 0), a static entity at (7, 7). */
static nart_planner *sender(unsigned char *mem) {
    nart_mission_config cfg;
    nart_planner *p = NULL;
    nart_gaussian g[2] = {{2.0f, 2.0f, 1.5f, 0.6f}, {6.0f, 5.0f, 2.0f, 0.4f}};
    uint8_t mask[64];
    int i;
    nart_mission_config_default(&cfg);
    cfg.width = 8;
    cfg.height = 8;
    cfg.cooperation.use_case = NART_USE_CASE_MUG;
    if (nart_planner_init(mem, NART_PLANNER_SIZE_MAX, &cfg, &p) != NART_OK) return NULL;
    for (i = 0; i < 64; i++) mask[i] = 1;
    mask[3 * 8 + 4] = 0;
    mask[5 * 8 + 1] = 0;
    if (nart_planner_set_valid_mask(p, mask, 64) != NART_OK ||
        nart_planner_set_poc_gaussians(p, g, 2, 0.6f) != NART_OK ||
        nart_planner_add_uav(p) != NART_OK || nart_planner_add_uav_at(p, 0, 0) != NART_OK ||
        nart_planner_add_static_entity(p, 7, 7) != NART_OK || nart_planner_build(p) != NART_OK) {
        return NULL;
    }
    return p;
}

/* A planner with the default settings (16 x 16, no agents): a receiver. */
static nart_planner *receiver(unsigned char *mem) {
    nart_mission_config cfg;
    nart_planner *p = NULL;
    nart_mission_config_default(&cfg);
    if (nart_planner_init(mem, NART_PLANNER_SIZE_MAX, &cfg, &p) != NART_OK) return NULL;
    return p;
}

/* Paths of every UAV, concatenated; returns the number of UAVs (0 on error). */
static size_t paths(const nart_planner *p, uint16_t *cells, size_t *lens) {
    size_t n = 0, u, at = 0;
    if (nart_planner_uav_count(p, &n) != NART_OK) return 0;
    for (u = 0; u < n; u++) {
        if (nart_path_cells(p, u, cells + at, NART_MAX_STEPS, &lens[u]) != NART_OK) return 0;
        at += lens[u];
    }
    return n;
}

static uint8_t mission_full[NART_MISSION_MAX_BYTES], mission_compact[NART_MISSION_MAX_BYTES];
static uint8_t plan_msg[NART_PLAN_MAX_BYTES], know_msg[NART_KNOWLEDGE_MAX_BYTES];
static uint8_t buf[NART_MESSAGE_MAX_BYTES + 16], buf2[NART_MESSAGE_MAX_BYTES];

int main(void) {
    nart_planner *a, *b, *c, *d;
    nart_plan_config run;
    nart_objective oa, ob, oc, keep;
    nart_metrics ma, mb;
    uint16_t cells_a[NART_MAX_AGENTS * NART_MAX_STEPS], cells_b[NART_MAX_AGENTS * NART_MAX_STEPS];
    size_t lens_a[NART_MAX_AGENTS], lens_b[NART_MAX_AGENTS], n_a, n_b, total = 0, i;
    size_t full_len = 0, compact_len = 0, plan_len = 0, know_len = 0, len = 0, need = 0;
    uint32_t kind = 99;

    /* The published sizes. */
    CHECK(NART_MISSION_MAX_BYTES <= NART_MESSAGE_MAX_BYTES && NART_PLAN_MAX_BYTES <= NART_MESSAGE_MAX_BYTES);
    CHECK(NART_KNOWLEDGE_MAX_BYTES <= NART_MESSAGE_MAX_BYTES);
    CHECK(NART_MESSAGE_MAX_BYTES == NART_MISSION_MAX_BYTES || NART_MESSAGE_MAX_BYTES == NART_PLAN_MAX_BYTES ||
          NART_MESSAGE_MAX_BYTES == NART_KNOWLEDGE_MAX_BYTES);
    /* A knowledge snapshot carries one byte per agent and cell at most. */
    CHECK(NART_KNOWLEDGE_MAX_BYTES >= NART_MAX_AGENTS * NART_MAX_CELLS + 14);
    CHECK(NART_BAD_MESSAGE == 113 && NART_BAD_CRC == 114 && NART_WRONG_KIND == 115 && NART_TRUNCATED == 116);
    CHECK(!nart_status_is_ok(NART_BAD_CRC) && !nart_status_is_ok(NART_TRUNCATED));

    a = sender(mem_a);
    b = receiver(mem_b);
    c = receiver(mem_c);
    if (a == NULL || b == NULL || c == NULL) {
        printf("FAIL setting up the planners\n");
        return 1;
    }

    /* ---- Wrong state: nothing to encode or load into yet. */
    EXPECT(nart_planner_encode_mission(b, 0, buf, sizeof buf, &len), NART_WRONG_STATE);
    EXPECT(nart_planner_encode_plan(a, buf, sizeof buf, &len), NART_WRONG_STATE); /* built, no plan */
    EXPECT(nart_planner_encode_knowledge(b, 0, 0, 0, 0, buf, sizeof buf, &len), NART_WRONG_STATE);

    /* ---- Plan on the sender, evaluate (fills its knowledge table). */
    nart_plan_config_default(&run);
    run.seed = 11;
    run.chains = 3;
    run.budget = 6000;
    EXPECT(nart_plan(a, &run, NULL, NULL), NART_BUDGET_REACHED);
    EXPECT(nart_planner_objective(a, &oa), NART_OK);
    EXPECT(nart_evaluate(a, &ma), NART_OK);
    n_a = paths(a, cells_a, lens_a);
    CHECK(n_a == 2);

    /* ---- Mission, full form. */
    EXPECT(nart_planner_encode_mission(a, 0, NULL, 0, &need), NART_BUFFER_TOO_SMALL);
    CHECK(need > 14 && need <= NART_MISSION_MAX_BYTES);
    memset(buf, 0xA5, sizeof buf);
    len = 0;
    EXPECT(nart_planner_encode_mission(a, 0, buf, need - 1, &len), NART_BUFFER_TOO_SMALL);
    CHECK(len == need);
    {
        int untouched = 1;
        for (i = 0; i < sizeof buf; i++) untouched &= buf[i] == 0xA5;
        check(untouched, "a too-small buffer is left untouched", __LINE__);
    }
    EXPECT(nart_planner_encode_mission(a, 0, NULL, need, &len), NART_NULL_POINTER);
    EXPECT(nart_planner_encode_mission(a, 0, mission_full, need, &full_len), NART_OK);
    CHECK(full_len == need);
    CHECK(envelope_ok(mission_full, full_len, NART_MESSAGE_KIND_MISSION));
    EXPECT(nart_message_kind(mission_full, full_len, &kind), NART_OK);
    CHECK(kind == NART_MESSAGE_KIND_MISSION);

    /* Loaded on B: built with A's mission, and it encodes to the same bytes. */
    EXPECT(nart_planner_load_mission(b, mission_full, full_len), NART_OK);
    EXPECT(nart_planner_uav_count(b, &n_b), NART_OK);
    CHECK(n_b == 2);
    EXPECT(nart_path_cells(b, 0, cells_b, NART_MAX_STEPS, &len), NART_WRONG_STATE); /* no plan yet */
    EXPECT(nart_planner_encode_mission(b, 0, buf, sizeof buf, &len), NART_OK);
    CHECK(len == full_len && memcmp(buf, mission_full, full_len) == 0);

    /* ---- Plan: A's plan loaded on B gives the same paths and the same J, bit for bit. */
    EXPECT(nart_planner_encode_plan(a, NULL, 0, &need), NART_BUFFER_TOO_SMALL);
    CHECK(need > 14 && need <= NART_PLAN_MAX_BYTES);
    EXPECT(nart_planner_encode_plan(a, plan_msg, sizeof plan_msg, &plan_len), NART_OK);
    CHECK(plan_len == need);
    CHECK(envelope_ok(plan_msg, plan_len, NART_MESSAGE_KIND_PLAN));
    EXPECT(nart_message_kind(plan_msg, plan_len, &kind), NART_OK);
    CHECK(kind == NART_MESSAGE_KIND_PLAN);
    EXPECT(nart_planner_load_plan(b, plan_msg, plan_len), NART_OK);
    n_b = paths(b, cells_b, lens_b);
    for (i = 0; i < n_a; i++) total += lens_a[i];
    CHECK(n_b == n_a && memcmp(lens_a, lens_b, n_a * sizeof lens_a[0]) == 0 &&
          memcmp(cells_a, cells_b, total * sizeof cells_a[0]) == 0);
    EXPECT(nart_planner_objective(b, &ob), NART_OK);
    CHECK(bits(ob.j) == bits(oa.j) && bits(ob.e) == bits(oa.e));
    EXPECT(nart_evaluate(b, &mb), NART_OK);
    CHECK(bits(mb.j) == bits(ma.j) && bits(mb.tpoc) == bits(ma.tpoc) && mb.etr == ma.etr &&
          bits(mb.eik) == bits(ma.eik));
    EXPECT(nart_planner_encode_plan(b, buf, sizeof buf, &len), NART_OK);
    CHECK(len == plan_len && memcmp(buf, plan_msg, plan_len) == 0);
    printf("     mission %zu bytes, plan %zu bytes (J 0x%08x on both planners)\n", full_len, plan_len,
           (unsigned)bits(oa.j));

    /* ---- Knowledge: B's table (same plan, evaluated) encodes as A's. */
    EXPECT(nart_planner_encode_knowledge(a, 0, 20, 3, 5, NULL, 0, &need), NART_BUFFER_TOO_SMALL);
    /* Envelope 14, the mission identity (8 bytes), six one-byte fields (agent,
     * team 3, 64 cells, steps 20, 3, 5), the count's varint (192: two bytes),
     * 3 agents x 64 cells of counts. */
    CHECK(need == 14 + 8 + 6 + 2 + 3 * 64);
    EXPECT(nart_planner_encode_knowledge(a, 0, 20, 3, 5, know_msg, sizeof know_msg, &know_len), NART_OK);
    CHECK(know_len == need && envelope_ok(know_msg, know_len, NART_MESSAGE_KIND_KNOWLEDGE));
    EXPECT(nart_planner_encode_knowledge(b, 0, 20, 3, 5, buf, sizeof buf, &len), NART_OK);
    CHECK(len == know_len && memcmp(buf, know_msg, know_len) == 0);
    EXPECT(nart_message_kind(know_msg, know_len, &kind), NART_OK);
    CHECK(kind == NART_MESSAGE_KIND_KNOWLEDGE);
    /* Merged into C's empty table (a mission just loaded: nobody knows
     * anything), max(0, x) = x: C's agent 0 then encodes as A's agent 0. */
    EXPECT(nart_planner_load_mission(c, mission_full, full_len), NART_OK);
    EXPECT(nart_planner_encode_knowledge(c, 0, 20, 3, 5, buf, sizeof buf, &len), NART_OK);
    CHECK(len == know_len && memcmp(buf, know_msg, know_len) != 0); /* empty so far */
    EXPECT(nart_planner_merge_knowledge(c, 0, know_msg, know_len), NART_OK);
    EXPECT(nart_planner_encode_knowledge(c, 0, 20, 3, 5, buf, sizeof buf, &len), NART_OK);
    CHECK(len == know_len && memcmp(buf, know_msg, know_len) == 0);
    EXPECT(nart_planner_merge_knowledge(c, 0, know_msg, know_len), NART_OK); /* idempotent */
    EXPECT(nart_planner_encode_knowledge(c, 0, 20, 3, 5, buf2, sizeof buf2, &len), NART_OK);
    CHECK(memcmp(buf, buf2, len) == 0);
    /* Agent 2's snapshot merged into C's agent 1 (empty so far): from byte 24
     * (the counts' length, then the counts) to the CRC, the same bytes; the
     * agent byte (18, after the 10-byte header and the 8-byte identity) differs. */
    EXPECT(nart_planner_encode_knowledge(a, 2, 20, 20, 20, buf2, sizeof buf2, &len), NART_OK);
    EXPECT(nart_planner_merge_knowledge(c, 1, buf2, len), NART_OK);
    EXPECT(nart_planner_encode_knowledge(c, 1, 20, 20, 20, buf, sizeof buf, &len), NART_OK);
    CHECK(memcmp(buf + 24, buf2 + 24, len - 28) == 0 && buf[18] == 1 && buf2[18] == 2);

    /* ---- Compact form: smaller, loads, and the plan's J is within the bound. */
    EXPECT(nart_planner_encode_mission(a, 1, mission_compact, sizeof mission_compact, &compact_len),
           NART_OK);
    CHECK(compact_len < full_len);
    CHECK(envelope_ok(mission_compact, compact_len, NART_MESSAGE_KIND_MISSION_COMPACT));
    EXPECT(nart_message_kind(mission_compact, compact_len, &kind), NART_OK);
    CHECK(kind == NART_MESSAGE_KIND_MISSION_COMPACT);
    EXPECT(nart_planner_load_mission(c, mission_compact, compact_len), NART_OK);
    EXPECT(nart_planner_load_plan(c, plan_msg, plan_len), NART_OK);
    EXPECT(nart_planner_objective(c, &oc), NART_OK);
    printf("     compact mission %zu bytes; J %.9g there, %.9g exact\n", compact_len, (double)oc.j,
           (double)oa.j);
    /* Each POC value loses at most 1.5e-5 of the largest (< 1): J moves by
     * far less than 1e-3 of itself. */
    CHECK(fabsf(oc.j - oa.j) <= 1e-3f * fabsf(oa.j));
    EXPECT(nart_planner_encode_mission(a, 2, buf, sizeof buf, &len), NART_INVALID_ARGUMENT);

    /* ---- Damage: one flipped bit anywhere is NART_BAD_CRC (B keeps its plan). */
    {
        size_t at[] = {10, 11, 40, full_len / 2, full_len - 5, full_len - 1};
        int all = 1;
        for (i = 0; i < sizeof at / sizeof at[0]; i++) {
            memcpy(buf, mission_full, full_len);
            buf[at[i]] ^= 0x10;
            all &= nart_planner_load_mission(b, buf, full_len) == NART_BAD_CRC;
            all &= nart_message_kind(buf, full_len, &kind) == NART_BAD_CRC;
        }
        check(all, "a flipped payload or CRC bit of a mission is NART_BAD_CRC", __LINE__);
        CHECK(last_error_has(b, "CRC"));
        memcpy(buf, plan_msg, plan_len);
        buf[plan_len / 2] ^= 0x01;
        EXPECT(nart_planner_load_plan(b, buf, plan_len), NART_BAD_CRC);
        memcpy(buf, know_msg, know_len);
        buf[know_len - 20] ^= 0x80;
        EXPECT(nart_planner_merge_knowledge(b, 0, buf, know_len), NART_BAD_CRC);
        kind = 99;
        EXPECT(nart_message_kind(buf, know_len, &kind), NART_BAD_CRC);
        CHECK(kind == 99); /* untouched on failure */
        EXPECT(nart_planner_objective(b, &keep), NART_OK); /* still planned, same plan */
        CHECK(bits(keep.j) == bits(oa.j));
    }
    /* Header damage: magic, version, kind, length. */
    memcpy(buf, mission_full, full_len);
    buf[0] = 'X';
    EXPECT(nart_planner_load_mission(b, buf, full_len), NART_BAD_MESSAGE);
    CHECK(last_error_has(b, "magic"));
    memcpy(buf, mission_full, full_len);
    buf[4] = 3;
    reseal(buf, full_len);
    EXPECT(nart_planner_load_mission(b, buf, full_len), NART_BAD_MESSAGE);
    CHECK(last_error_has(b, "version 3"));
    memcpy(buf, mission_full, full_len);
    buf[5] = 9;
    reseal(buf, full_len);
    EXPECT(nart_planner_load_mission(b, buf, full_len), NART_BAD_MESSAGE);
    EXPECT(nart_message_kind(buf, full_len, &kind), NART_BAD_MESSAGE);
    CHECK(last_error_has(b, "kind 9"));
    memcpy(buf, mission_full, full_len);
    put_le32(buf + 6, 0x7FFFFFFFu); /* a huge length field */
    EXPECT(nart_planner_load_mission(b, buf, full_len), NART_BAD_MESSAGE);
    memcpy(buf, mission_full, full_len);
    buf[full_len] = 0;
    EXPECT(nart_planner_load_mission(b, buf, full_len + 1), NART_BAD_MESSAGE); /* a byte after the CRC */
    /* A payload one byte short, its length and CRC fixed: malformed postcard. */
    memcpy(buf, mission_full, full_len);
    put_le32(buf + 6, (uint32_t)(full_len - 15));
    memmove(buf + full_len - 5, buf + full_len - 4, 4);
    reseal(buf, full_len - 1);
    EXPECT(nart_message_kind(buf, full_len - 1, &kind), NART_OK); /* the envelope is intact */
    EXPECT(nart_planner_load_mission(b, buf, full_len - 1), NART_BAD_MESSAGE);
    CHECK(last_error_has(b, "malformed"));
    /* A payload inconsistent with itself, its envelope intact: the width (the
     * payload's first byte, a one-byte varint) 8 -> 9 makes a 9 x 8 = 72-cell
     * grid, while the valid mask and POC tables still hold 8 x 8 = 64 values.
     * A malformed message (no argument of the call is wrong), not
     * NART_INVALID_ARGUMENT; the planner is as it was. */
    memcpy(buf, mission_full, full_len);
    CHECK(buf[10] == 8);
    buf[10] = 9;
    reseal(buf, full_len);
    EXPECT(nart_message_kind(buf, full_len, &kind), NART_OK);
    EXPECT(nart_planner_load_mission(b, buf, full_len), NART_BAD_MESSAGE);
    CHECK(last_error_has(b, "64 values"));
    CHECK(last_error_has(b, "72 cells"));
    {
        nart_objective still;
        EXPECT(nart_planner_objective(b, &still), NART_OK); /* still planned, same plan */
        CHECK(bits(still.j) == bits(oa.j));
    }

    /* Truncation: any prefix is NART_TRUNCATED. */
    {
        size_t cut[] = {0, 1, 4, 9, 10, 14, full_len / 2, full_len - 1};
        int all = 1;
        for (i = 0; i < sizeof cut / sizeof cut[0]; i++) {
            all &= nart_planner_load_mission(b, mission_full, cut[i]) == NART_TRUNCATED;
            all &= nart_message_kind(mission_full, cut[i], &kind) == NART_TRUNCATED;
        }
        check(all, "every prefix of a mission is NART_TRUNCATED", __LINE__);
        CHECK(last_error_has(b, "truncated"));
    }
    EXPECT(nart_planner_load_plan(b, plan_msg, plan_len - 1), NART_TRUNCATED);
    EXPECT(nart_planner_merge_knowledge(b, 0, know_msg, 12), NART_TRUNCATED);

    /* Wrong kind. */
    EXPECT(nart_planner_load_mission(b, plan_msg, plan_len), NART_WRONG_KIND);
    CHECK(last_error_has(b, "expected a mission"));
    EXPECT(nart_planner_load_mission(b, know_msg, know_len), NART_WRONG_KIND);
    EXPECT(nart_planner_load_plan(b, mission_full, full_len), NART_WRONG_KIND);
    EXPECT(nart_planner_load_plan(b, know_msg, know_len), NART_WRONG_KIND);
    EXPECT(nart_planner_merge_knowledge(b, 0, plan_msg, plan_len), NART_WRONG_KIND);
    EXPECT(nart_planner_merge_knowledge(b, 0, mission_compact, compact_len), NART_WRONG_KIND);
    EXPECT(nart_planner_objective(b, &keep), NART_OK);
    CHECK(bits(keep.j) == bits(oa.j)); /* every failed load kept B as it was */

    /* Knowledge arguments. */
    EXPECT(nart_planner_encode_knowledge(a, 3, 20, 3, 5, buf, sizeof buf, &len), NART_OUT_OF_RANGE);
    CHECK(last_error_has(a, "agent 3"));
    EXPECT(nart_planner_encode_knowledge(a, 0, 70000, 3, 5, buf, sizeof buf, &len), NART_OUT_OF_RANGE);
    EXPECT(nart_planner_encode_knowledge(a, 0, 20, 21, 5, buf, sizeof buf, &len), NART_OUT_OF_RANGE);
    CHECK(last_error_has(a, "after the snapshot's step"));
    EXPECT(nart_planner_encode_knowledge(a, 0, 20, 3, 25, buf, sizeof buf, &len), NART_OUT_OF_RANGE);
    EXPECT(nart_planner_merge_knowledge(b, 3, know_msg, know_len), NART_OUT_OF_RANGE);
    EXPECT(nart_planner_merge_knowledge(b, UINT32_MAX, know_msg, know_len), NART_OUT_OF_RANGE);
    len = 7;
    EXPECT(nart_planner_encode_knowledge(a, 0, 20, 3, 5, buf, know_len - 1, &len), NART_BUFFER_TOO_SMALL);
    CHECK(len == know_len);
    /* A snapshot whose own agent is outside its team, CRC intact: a bad message. */
    memcpy(buf, know_msg, know_len);
    buf[18] = 5; /* agent 5 of a team of 3 (after the header and the identity) */
    reseal(buf, know_len);
    EXPECT(nart_planner_merge_knowledge(b, 0, buf, know_len), NART_BAD_MESSAGE);
    CHECK(last_error_has(b, "outside a team of 3"));

    /* ---- Another mission: a 4 x 4 grid. A's plan and knowledge do not fit it. */
    {
        nart_mission_config cfg;
        nart_mission_config_default(&cfg);
        cfg.width = 4;
        cfg.height = 4;
        d = NULL;
        EXPECT(nart_planner_init(mem_d, NART_PLANNER_SIZE_MAX, &cfg, &d), NART_OK);
        EXPECT(nart_planner_load_plan(d, plan_msg, plan_len), NART_WRONG_STATE); /* no mission */
        EXPECT(nart_planner_merge_knowledge(d, 0, know_msg, know_len), NART_WRONG_STATE);
        EXPECT(nart_planner_add_uav(d), NART_OK);
        EXPECT(nart_planner_add_uav(d), NART_OK);
        EXPECT(nart_planner_add_uav(d), NART_OK);
        EXPECT(nart_planner_build(d), NART_OK);
        EXPECT(nart_planner_load_plan(d, plan_msg, plan_len), NART_INVALID_PLAN);
        CHECK(last_error_has(d, "the mission's 16"));
        EXPECT(nart_planner_merge_knowledge(d, 0, know_msg, know_len), NART_INVALID_ARGUMENT);
        CHECK(last_error_has(d, "grid"));
        EXPECT(nart_planner_deinit(d), NART_OK);
    }
    /* Same grid, but A's UAV 1 does not start at its fixed cell here. */
    {
        nart_mission_config cfg;
        nart_mission_config_default(&cfg);
        cfg.width = 8;
        cfg.height = 8;
        cfg.cooperation.use_case = NART_USE_CASE_MUG;
        EXPECT(nart_planner_init(mem_d, NART_PLANNER_SIZE_MAX, &cfg, &d), NART_OK);
        EXPECT(nart_planner_add_uav(d), NART_OK);
        EXPECT(nart_planner_add_uav_at(d, 1, 1), NART_OK);
        EXPECT(nart_planner_build(d), NART_OK);
        /* Another mission (its identity differs), though grid and team match. */
        EXPECT(nart_planner_load_plan(d, plan_msg, plan_len), NART_WRONG_MISSION);
        CHECK(last_error_has(d, "another mission"));
        EXPECT(nart_planner_encode_plan(d, buf, sizeof buf, &len), NART_WRONG_STATE); /* nothing loaded */
        EXPECT(nart_planner_deinit(d), NART_OK);
    }

    /* ---- NULLs and handles. */
    EXPECT(nart_message_kind(NULL, 0, &kind), NART_NULL_POINTER);
    EXPECT(nart_message_kind(mission_full, full_len, NULL), NART_NULL_POINTER);
    EXPECT(nart_planner_encode_mission(NULL, 0, buf, sizeof buf, &len), NART_NULL_POINTER);
    EXPECT(nart_planner_encode_mission(a, 0, buf, sizeof buf, NULL), NART_NULL_POINTER);
    EXPECT(nart_planner_encode_plan(NULL, buf, sizeof buf, &len), NART_NULL_POINTER);
    EXPECT(nart_planner_encode_plan(a, buf, sizeof buf, NULL), NART_NULL_POINTER);
    EXPECT(nart_planner_encode_plan(a, NULL, sizeof buf, &len), NART_NULL_POINTER);
    EXPECT(nart_planner_encode_knowledge(NULL, 0, 0, 0, 0, buf, sizeof buf, &len), NART_NULL_POINTER);
    EXPECT(nart_planner_encode_knowledge(a, 0, 0, 0, 0, buf, sizeof buf, NULL), NART_NULL_POINTER);
    EXPECT(nart_planner_encode_knowledge(a, 0, 0, 0, 0, NULL, sizeof buf, &len), NART_NULL_POINTER);
    EXPECT(nart_planner_load_mission(NULL, mission_full, full_len), NART_NULL_POINTER);
    EXPECT(nart_planner_load_mission(b, NULL, full_len), NART_NULL_POINTER);
    EXPECT(nart_planner_load_mission(b, NULL, 0), NART_NULL_POINTER);
    EXPECT(nart_planner_load_plan(NULL, plan_msg, plan_len), NART_NULL_POINTER);
    EXPECT(nart_planner_load_plan(b, NULL, plan_len), NART_NULL_POINTER);
    EXPECT(nart_planner_merge_knowledge(NULL, 0, know_msg, know_len), NART_NULL_POINTER);
    EXPECT(nart_planner_merge_knowledge(b, 0, NULL, know_len), NART_NULL_POINTER);
    EXPECT(nart_planner_deinit(c), NART_OK);
    EXPECT(nart_planner_load_mission(c, mission_full, full_len), NART_INVALID_HANDLE);
    EXPECT(nart_planner_encode_mission(c, 0, buf, sizeof buf, &len), NART_INVALID_HANDLE);
    EXPECT(nart_planner_merge_knowledge(c, 0, know_msg, know_len), NART_INVALID_HANDLE);

    /* A setter sends B back to configuring: nothing to encode until rebuilt or reloaded. */
    EXPECT(nart_planner_set_use_case(b, NART_USE_CASE_BASELINE_A), NART_OK);
    EXPECT(nart_planner_encode_mission(b, 0, buf, sizeof buf, &len), NART_WRONG_STATE);
    EXPECT(nart_planner_load_mission(b, mission_full, full_len), NART_OK);
    EXPECT(nart_planner_encode_mission(b, 0, buf, sizeof buf, &len), NART_OK);
    CHECK(len == full_len && memcmp(buf, mission_full, full_len) == 0);

    EXPECT(nart_planner_deinit(a), NART_OK);
    EXPECT(nart_planner_deinit(b), NART_OK);
    return finish();
}
