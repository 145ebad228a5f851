/* Host reference of the firmware test: the same calls (mission.c) against
 * the host build of libnartplan.a; prints the same "digest " lines. */
#include <stdint.h>
#include <stdio.h>

#include "mission.h"
#include "nartplan.h"

static _Alignas(NART_PLANNER_ALIGN_MAX) uint8_t planner_mem[NART_PLANNER_SIZE_MAX];
static _Alignas(NART_REPLAN_SCRATCH_ALIGN_MAX) uint8_t scratch_mem[NART_REPLAN_SCRATCH_SIZE_MAX];
static _Alignas(NART_PLANNER_ALIGN_MAX) uint8_t planner2_mem[NART_PLANNER_SIZE_MAX];
static _Alignas(NART_FLIGHT_ALIGN_MAX) uint8_t flight_mem[2][NART_FLIGHT_SIZE_MAX];
static struct fw_rendezvous rendezvous;

int main(void)
{
    if (nart_planner_size() > sizeof planner_mem) {
        fprintf(stderr, "FAIL: the planner needs %zu bytes, the buffer has %zu\n",
                nart_planner_size(), sizeof planner_mem);
        return 2;
    }
    nart_planner *p = NULL;
    nart_status s = fw_init(planner_mem, sizeof planner_mem, stderr, &p);
    if (s != NART_OK) {
        return (int)s;
    }
    s = fw_build(p, stderr);
    if (s != NART_OK) {
        return (int)s;
    }
    nart_status ps = fw_plan(p, FW_BUDGET, stderr);
    if (!nart_status_is_ok(ps)) {
        return (int)ps;
    }
    s = fw_report(p, ps, stdout, stderr);
    if (s != NART_OK) {
        return (int)s;
    }
    s = fw_rendezvous(p, &rendezvous, stdout, stderr);
    if (s != NART_OK) {
        return (int)s;
    }
    struct nart_replan_result rr;
    nart_status rs = fw_replan(p, scratch_mem, sizeof scratch_mem, &rendezvous, FW_REPLAN_BUDGET, &rr, stderr);
    if (!nart_status_is_ok(rs)) {
        return (int)rs;
    }
    s = fw_report_replan(p, rs, &rr, stdout, stderr);
    if (s != NART_OK) {
        return (int)s;
    }
    s = fw_flight(p, planner2_mem, sizeof planner2_mem, flight_mem[0], flight_mem[1], sizeof flight_mem[0],
                  FW_FLIGHT_BUDGET, stdout, stderr);
    if (s != NART_OK) {
        return (int)s;
    }
    s = fw_teams(planner2_mem, sizeof planner2_mem, FW_TEAMS_BUDGET, stdout, stderr);
    if (s != NART_OK) {
        return (int)s;
    }
    s = nart_planner_deinit(p);
    if (s != NART_OK) {
        fprintf(stderr, "FAIL: nart_planner_deinit: %s\n", nart_status_str(s));
        return (int)s;
    }
    return 0;
}
