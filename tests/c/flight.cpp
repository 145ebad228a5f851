// nart::flight (nartplan.hpp) over caller storage: two planner instances of
// environment A, UAV 0's and UAV 1's flights meet at step 20, replan and
// agree; a step out of order throws with the flight's last error.
#include <cstdio>
#include <cstring>

#include "nartplan.hpp"

static nart::planner_storage pmem[2];
static nart::flight_storage fmem[2];
static std::uint8_t know[2][NART_KNOWLEDGE_MAX_BYTES];
static std::uint8_t delta[2][NART_PLAN_DELTA_MAX_BYTES];

static int passed, failed;
static void check(bool ok, const char *what) {
    std::printf("%s %s\n", ok ? "ok  " : "FAIL", what);
    (ok ? passed : failed)++;
}

int main() {
    nart::planner p[2];
    nart::flight f[2];
    std::size_t know_len[2], delta_len[2];
    for (int i = 0; i < 2; i++) {
        nart_mission_config mc = nart::mission_config_default();
        mc.cooperation.use_case = NART_USE_CASE_MUG;
        p[i] = nart::planner::init(pmem[i].bytes(), mc);
        for (int u = 0; u < 3; u++) p[i].add_uav();
        p[i].build();
        nart_plan_config run = nart::plan_config_default();
        run.seed = 7;
        run.budget = 5000;
        run.chains = 4;
        p[i].plan(run);
        f[i] = nart::flight::init(fmem[i].bytes(), p[i], static_cast<std::size_t>(i));
        for (std::uint16_t s = 0; s <= 20; s++) f[i].observe(s);
        know_len[i] = f[i].knowledge_message(nart::span<std::uint8_t>(know[i], sizeof know[i]));
    }
    check(f[0].digest() == f[1].digest() && f[0].digest() != 0, "same start");
    for (int i = 0; i < 2; i++) {
        const std::uint8_t *peer[1] = {know[1 - i]};
        std::size_t peer_len[1] = {know_len[1 - i]};
        delta_len[i] = f[i].delta_message(peer, peer_len,
                                          nart::span<std::uint8_t>(delta[i], sizeof delta[i]));
    }
    nart_plan_config budget = nart::plan_config_default();
    budget.budget = 2000;
    budget.chains = 2;
    nart_flight_meeting m[2];
    for (int i = 0; i < 2; i++) {
        const std::uint8_t *msgs[2] = {know[1 - i], delta[1 - i]};
        std::size_t lens[2] = {know_len[1 - i], delta_len[1 - i]};
        m[i] = f[i].meet(p[i], 20, 0x3, msgs, lens, &budget);
    }
    check(m[0].replanned == 1 && m[1].replanned == 1, "both replanned");
    check(m[0].digest == m[1].digest && f[0].digest() == f[1].digest(), "the members agree");
    check(f[0].revision(0) == 1 && f[0].revision(2) == 0, "revisions 1 and 0");
    for (std::size_t u = 0; u < 3; u++) {
        nart::cell_path a = f[0].path_cells(u), b = f[1].path_cells(u);
        check(a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * 2) == 0,
              "same path");
    }
    bool threw = false;
    try {
        f[0].observe(5);
    } catch (const nart::error &e) {
        threw = e.status() == NART_OUT_OF_RANGE && std::strstr(e.what(), "expected") != nullptr;
    }
    check(threw, "a step out of order throws NART_OUT_OF_RANGE with the flight's text");
    std::printf("%d passed, %d failed\n", passed, failed);
    return failed == 0 ? 0 : 1;
}
