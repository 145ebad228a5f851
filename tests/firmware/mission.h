/* The env-A mission of the firmware test, shared by the firmware (main.c)
 * and the host reference (host_main.c), so both run the very same calls. */
#ifndef NARTPLAN_FW_MISSION_H
#define NARTPLAN_FW_MISSION_H
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "nartplan.h"

/* Candidates of the plan (all 15 chains together). */
#ifndef FW_BUDGET
#define FW_BUDGET 20000
#endif
#define FW_SEED 7
#define FW_CHAINS 15

/* The rendezvous of phase 2: step, candidates of the replan (all chains
 * together), its seed and chains. */
#define FW_S0 30
#define FW_CELLS 256
#ifndef FW_REPLAN_BUDGET
#define FW_REPLAN_BUDGET 5000
#endif
#define FW_REPLAN_SEED 11
#define FW_REPLAN_CHAINS 3

/* Initialises a planner for environment A (16 x 16 cells of 200 m,
 * uniform POC 0.648, MUG, defaults otherwise) in `mem` (`len` bytes). On
 * success writes it to `*out` and returns NART_OK; otherwise prints why to
 * `err` and returns the failing status. */
nart_status fw_init(void *mem, size_t len, FILE *err, nart_planner **out);

/* Adds the 3 free UAVs and builds the mission. */
nart_status fw_build(nart_planner *p, FILE *err);

/* Plans with seed FW_SEED, `budget` candidates, FW_CHAINS chains. Returns
 * the status of nart_plan (printing errors to `err`). */
nart_status fw_plan(nart_planner *p, uint64_t budget, FILE *err);

/* Prints the digest lines (every line starts with "digest "): the plan's
 * status, the bits of J, the FNV-1a 64 hash of the paths and their
 * lengths, and the evaluated J and E bits. Returns NART_OK or the failing
 * status (printed to `err`). */
nart_status fw_report(nart_planner *p, nart_status plan_status, FILE *out, FILE *err);

/* What the UAVs know when they meet at FW_S0. */
struct fw_rendezvous {
    struct nart_uav_state states[NART_MAX_AGENTS];
    struct nart_last_exchange last[NART_MAX_AGENTS];
    uint16_t visits[FW_CELLS];
    struct nart_rendezvous at;
};

/* Fills `*rv` for a rendezvous of all UAVs at FW_S0 as planned: each UAV's
 * state from nart_uav_state_at, the known visits counted from the paths of
 * steps 0..=FW_S0 (all three meet, so each knows all of them), every last
 * exchange at FW_S0. Prints a digest line of UAV 0's knowledge message at
 * FW_S0 (nart_planner_knowledge_at: the plan's own exchanges). */
nart_status fw_rendezvous(nart_planner *p, struct fw_rendezvous *rv, FILE *out, FILE *err);

/* Replans from `rv` with `budget` candidates (seed FW_REPLAN_SEED,
 * FW_REPLAN_CHAINS chains), the replan scratch in `scratch_mem`
 * (`scratch_len` bytes). Returns the status of nart_replan. */
nart_status fw_replan(nart_planner *p, void *scratch_mem, size_t scratch_len,
                      const struct fw_rendezvous *rv, uint64_t budget,
                      struct nart_replan_result *res, FILE *err);

/* Prints the replan's digest lines: its status, the bits of J over the rest
 * before and after, the whole plan's J, the hash of the new paths. Fails
 * if "after" is below "before". */
nart_status fw_report_replan(nart_planner *p, nart_status replan_status,
                             const struct nart_replan_result *res, FILE *out, FILE *err);

/* Phase 3 (issue 16): two planner instances that meet in flight. The step
 * of the meeting, the replan's candidates (all chains) and chains. */
#define FW_MEET 40
#ifndef FW_FLIGHT_BUDGET
#define FW_FLIGHT_BUDGET 2000
#endif
#define FW_FLIGHT_CHAINS 2

/* A second planner instance in `mem2` (`len2` bytes) gets the mission and
 * p's current plan (nart_set_plan); UAV 0's flight agent (from p, in
 * `fmem0`) and UAV 1's (from the second planner, in `fmem1`, `flen` bytes
 * each) fly steps 0..=FW_MEET, exchange their knowledge and plan deltas as
 * bytes and meet with a replan of `budget` candidates. Prints a digest line
 * of each member (status, digest, candidates, the hash of its paths); fails
 * (NART_INVALID_PLAN) if the two differ. */
nart_status fw_flight(nart_planner *p, void *mem2, size_t len2, void *fmem0, void *fmem1, size_t flen,
                      uint64_t budget, FILE *out, FILE *err);

/* Phase 4: teams other than phase 1's three UAVs, for the evaluator's code
 * that team does not run (a team of three in MUG has a link loop of its
 * own): four UAVs in MUG (six pairs in the general pair loop) and three UAVs
 * with a mobile entity on the AoI route (M-EE1: the entity's links and the
 * relay tables). Each is planned on phase 1's grid with `budget` candidates
 * (FW_TEAMS_CHAINS chains, seed FW_TEAMS_SEED) in `mem` (`len` bytes) and
 * digested as phase 1 is, its lines named "digest team4 ..." and
 * "digest mee1 ...". Returns NART_OK or the failing status (printed to `err`). */
#ifndef FW_TEAMS_BUDGET
#define FW_TEAMS_BUDGET 2000
#endif
#define FW_TEAMS_CHAINS 2
#define FW_TEAMS_SEED 5
nart_status fw_teams(void *mem, size_t len, uint64_t budget, FILE *out, FILE *err);

/* FNV-1a 64, fed with each UAV's path in order: its length as a
 * little-endian u16, then its cells as little-endian u16 values. */
uint64_t fw_fnv1a64(uint64_t h, const uint8_t *bytes, size_t n);
#define FW_FNV_OFFSET 0xcbf29ce484222325ull
#endif
