// Environment A through the C++17 wrapper (include/nartplan.hpp): the
// planner in static storage, a capturing lambda as progress callback,
// errors as nart::error. Prints the same digest as tests/c/example.c.
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "nartplan.hpp"

namespace {

nart::planner_storage storage;  // NART_PLANNER_SIZE_MAX bytes, aligned

std::uint32_t bits(float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, sizeof u);
    return u;
}

}  // namespace

int main() {
    try {
        nart_mission_config mission = nart::mission_config_default();
        mission.cooperation.use_case = NART_USE_CASE_MUG;
        nart::planner planner = nart::planner::init(storage.bytes(), mission);
        for (int i = 0; i < 3; i++) planner.add_uav();
        planner.build();

        nart_plan_config run = nart::plan_config_default();
        run.seed = 7;
        run.budget = 20000;
        run.chains = 15;
        std::uint64_t calls = 0;
        nart_status s = planner.plan(run, [&](std::uint64_t, std::uint64_t) {
            calls++;
            return true;  // go on
        });
        if (calls == 0) {
            std::fprintf(stderr, "progress callback never called\n");
            return 1;
        }
        std::printf("status %d\n", static_cast<int>(s));
        std::printf("J 0x%08" PRIx32 "\n", bits(planner.objective().j));
        std::size_t n_uavs = planner.uav_count();
        for (std::size_t u = 0; u < n_uavs; u++) {
            nart::cell_path cells = planner.path_cells(u);  // no heap
            std::printf("uav %zu (%zu cells):", u, cells.size());
            for (std::uint16_t c : cells) std::printf(" %u", static_cast<unsigned>(c));
            std::printf("\n");
        }
        nart_metrics m = planner.evaluate();
        std::printf("eval J 0x%08" PRIx32 " E 0x%08" PRIx32 " TPOC 0x%08" PRIx32 " EP 0x%08" PRIx32
                    " ETR %" PRIu32 "\n",
                    bits(m.j), bits(m.e), bits(m.tpoc), bits(m.ep), m.etr);
        return 0;
    } catch (const nart::error &e) {
        // e.status(): the nart_status; e.what(): function, status text, message.
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
}
