// nartplan.hpp in two translation units (this one and tu_b.cpp, included
// twice here) linked into one program: every function and template in the
// header must be inline, or the link fails with duplicate symbols.
#include "nartplan.hpp"
#include "nartplan.hpp"

#include <cstdio>

std::size_t tu_b_path_length(nart::span<unsigned char> mem);

namespace {
nart::planner_storage storage_a, storage_b;
}

int main() {
    // The same instantiations (planner::init, plan, path readers) in both units.
    nart_mission_config m = nart::mission_config_default();
    nart::planner p = nart::planner::init(storage_a.bytes(), m);
    p.add_uav();
    p.build();
    nart_plan_config run = nart::plan_config_default();
    run.budget = 1000;
    run.chains = 1;
    p.plan(run, [](std::uint64_t, std::uint64_t) { return true; });
    std::size_t here = p.path_cells(0).size();
    std::size_t there = tu_b_path_length(storage_b.bytes());
    if (here == 0 || here != there) {
        std::printf("FAIL: path lengths %zu and %zu\n", here, there);
        return 1;
    }
    std::printf("ok   two C++ translation units include nartplan.hpp and link together\n");
    return 0;
}
