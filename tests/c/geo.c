/*
 * The geographic frame and MAVLink waypoints through the C API: environment A
 * placed on Earth (nart_planner_set_geo_frame), planned with a small budget,
 * its paths read as WGS84 waypoints and as MISSION_ITEM_INT items. Checked
 * here: the frame read back bit for bit, every item's seq, frame, command,
 * current/autocontinue and altitude, x/y within 1 unit (1e-7 degree) of
 * round(lat * 1e7) / round(lon * 1e7) computed from the same waypoints, the
 * struct's field order (MAVLink's), and the statuses of NULLs, too-short
 * buffers, a mission without a frame and a bad frame.
 * Runs under ASan/UBSan too (tests/c/run.sh). Prints "N passed, M failed".
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "nartplan.h"
#include "check.h"

static _Alignas(NART_PLANNER_ALIGN_MAX) unsigned char mem[NART_PLANNER_SIZE_MAX];

static uint64_t dbits(double d) {
    uint64_t u;
    memcpy(&u, &d, sizeof u);
    return u;
}

static nart_status plan_small(nart_planner *p) {
    nart_plan_config run;
    nart_status s;
    nart_plan_config_default(&run);
    run.seed = 7;
    run.chains = 1;
    run.budget = 2000;
    s = nart_plan(p, &run, NULL, NULL);
    return s == NART_BUDGET_REACHED ? NART_OK : s;
}

static nart_waypoint_wgs84 wps[NART_MAX_STEPS];
static nart_mission_item_int items[NART_MAX_STEPS];

int main(void) {
    const double lat0 = 38.7369, lon0 = -9.1427, rot = 30.0, home = 95.5, base = 30.0;
    nart_mission_config cfg;
    nart_planner *p = NULL;
    nart_geo_frame f;
    size_t n = 0, len = 0, len0 = 0, u, i, uavs = 0;
    int items_ok = 1, xy_ok = 1, alt_ok = 1;
    nart_mission_item_int few[2];
    nart_waypoint_wgs84 two[2];

    /* The struct is MAVLink's MISSION_ITEM_INT in its wire order (not packed). */
    CHECK(offsetof(nart_mission_item_int, param1) == 0);
    CHECK(offsetof(nart_mission_item_int, param4) == 12);
    CHECK(offsetof(nart_mission_item_int, x) == 16);
    CHECK(offsetof(nart_mission_item_int, y) == 20);
    CHECK(offsetof(nart_mission_item_int, z) == 24);
    CHECK(offsetof(nart_mission_item_int, seq) == 28);
    CHECK(offsetof(nart_mission_item_int, command) == 30);
    CHECK(offsetof(nart_mission_item_int, target_system) == 32);
    CHECK(offsetof(nart_mission_item_int, frame) == 34);
    CHECK(offsetof(nart_mission_item_int, mission_type) == 37);
    CHECK(sizeof(nart_mission_item_int) == 40);
    CHECK(NART_MAV_CMD_NAV_WAYPOINT == 16 && NART_MAV_FRAME_GLOBAL_RELATIVE_ALT_INT == 6);

    nart_mission_config_default(&cfg);
    cfg.width = 16;
    cfg.height = 16;
    cfg.cell_m = 200.0f;
    cfg.cooperation.use_case = NART_USE_CASE_MUG;
    EXPECT(nart_planner_init(mem, sizeof mem, &cfg, &p), NART_OK);
    for (u = 0; u < 3; u++) EXPECT(nart_planner_add_uav(p), NART_OK);

    /* Bad frames: refused and named; NULL planner. */
    EXPECT(nart_planner_set_geo_frame(p, 90.0, lon0, rot, home), NART_OUT_OF_RANGE);
    CHECK(last_error_has(p, "latitude"));
    EXPECT(nart_planner_set_geo_frame(p, lat0, 200.0, rot, home), NART_OUT_OF_RANGE);
    CHECK(last_error_has(p, "longitude"));
    EXPECT(nart_planner_set_geo_frame(p, lat0, lon0, NAN, home), NART_OUT_OF_RANGE);
    CHECK(last_error_has(p, "rotation"));
    EXPECT(nart_planner_set_geo_frame(NULL, lat0, lon0, rot, home), NART_NULL_POINTER);
    EXPECT(nart_planner_geo_frame(p, &f), NART_WRONG_STATE);

    /* Without a frame: built and planned, no WGS84 waypoints. */
    EXPECT(nart_planner_build(p), NART_OK);
    EXPECT(nart_planner_geo_frame(p, &f), NART_NOT_FOUND);
    EXPECT(nart_planner_geo_frame(p, NULL), NART_NULL_POINTER);
    EXPECT(plan_small(p), NART_OK);
    EXPECT(nart_path_waypoints_wgs84(p, 0, base, wps, NART_MAX_STEPS, &n), NART_NOT_FOUND);
    EXPECT(nart_path_mission_items(p, 0, base, items, NART_MAX_STEPS, &n), NART_NOT_FOUND);

    /* With the frame. */
    EXPECT(nart_planner_set_geo_frame(p, lat0, lon0, rot, home), NART_OK);
    EXPECT(nart_path_mission_items(p, 0, base, items, NART_MAX_STEPS, &n), NART_WRONG_STATE);
    EXPECT(nart_planner_build(p), NART_OK);
    EXPECT(nart_planner_geo_frame(p, &f), NART_OK);
    CHECK(dbits(f.origin_lat_deg) == dbits(lat0) && dbits(f.origin_lon_deg) == dbits(lon0));
    CHECK(dbits(f.rotation_deg) == dbits(rot) && dbits(f.home_alt_m) == dbits(home));
    EXPECT(plan_small(p), NART_OK);
    EXPECT(nart_planner_uav_count(p, &uavs), NART_OK);
    CHECK(uavs == 3);
    for (u = 0; u < uavs; u++) {
        double alt = base + (double)cfg.altitude_step_m * (double)(u + 1);
        EXPECT(nart_path_waypoints_wgs84(p, u, base, wps, NART_MAX_STEPS, &n), NART_OK);
        EXPECT(nart_path_mission_items(p, u, base, items, NART_MAX_STEPS, &len), NART_OK);
        CHECK(n == len && n > 1);
        for (i = 0; i < n && i < len; i++) {
            const nart_mission_item_int *it = &items[i];
            long dx = (long)it->x - (long)round(wps[i].lat_deg * 1e7);
            long dy = (long)it->y - (long)round(wps[i].lon_deg * 1e7);
            if (dx < -1 || dx > 1 || dy < -1 || dy > 1) xy_ok = 0;
            /* And near the frame's origin: env A spans 3.2 km (< 0.05 degree). */
            if (fabs(wps[i].lat_deg - lat0) > 0.05 || fabs(wps[i].lon_deg - lon0) > 0.05) xy_ok = 0;
            if (it->seq != i || it->frame != NART_MAV_FRAME_GLOBAL_RELATIVE_ALT_INT ||
                it->command != NART_MAV_CMD_NAV_WAYPOINT || it->current != (i == 0 ? 1 : 0) ||
                it->autocontinue != 1 || it->mission_type != 0 || it->target_system != 0 ||
                it->target_component != 0 || it->param1 != 0.0f || !isnan(it->param4))
                items_ok = 0;
            if (wps[i].alt_m != alt || it->z != (float)alt) alt_ok = 0;
        }
    }
    CHECK(items_ok);
    CHECK(xy_ok);
    CHECK(alt_ok);

    /* Lengths and buffers (UAV 0's path has len0 cells). */
    EXPECT(nart_path_cells(p, 0, NULL, 0, &len0), NART_BUFFER_TOO_SMALL);
    CHECK(len0 > 2);
    EXPECT(nart_path_mission_items(p, 0, base, items, NART_MAX_STEPS, NULL), NART_NULL_POINTER);
    EXPECT(nart_path_waypoints_wgs84(NULL, 0, base, wps, NART_MAX_STEPS, &n), NART_NULL_POINTER);
    EXPECT(nart_path_mission_items(p, 0, base, NULL, 0, &n), NART_BUFFER_TOO_SMALL);
    CHECK(n == len0);
    n = 0;
    memset(few, 0x5A, sizeof few);
    EXPECT(nart_path_mission_items(p, 0, base, few, 2, &n), NART_BUFFER_TOO_SMALL);
    CHECK(n == len0 && few[0].seq == 0x5A5A && few[1].command == 0x5A5A); /* untouched */
    memset(two, 0, sizeof two);
    EXPECT(nart_path_waypoints_wgs84(p, 0, base, two, 2, &n), NART_BUFFER_TOO_SMALL);
    CHECK(two[0].lat_deg == 0.0 && two[1].alt_m == 0.0);
    EXPECT(nart_path_waypoints_wgs84(p, 0, base, NULL, NART_MAX_STEPS, &n), NART_NULL_POINTER);
    EXPECT(nart_path_waypoints_wgs84(p, 3, base, wps, NART_MAX_STEPS, &n), NART_OUT_OF_RANGE);
    EXPECT(nart_path_mission_items(p, 0, NAN, items, NART_MAX_STEPS, &n), NART_OUT_OF_RANGE);

    /* Cleared: the next build has no frame. */
    EXPECT(nart_planner_clear_geo_frame(p), NART_OK);
    EXPECT(nart_planner_build(p), NART_OK);
    EXPECT(nart_planner_geo_frame(p, &f), NART_NOT_FOUND);
    EXPECT(nart_planner_deinit(p), NART_OK);
    EXPECT(nart_planner_geo_frame(p, &f), NART_INVALID_HANDLE);

    return finish();
}
