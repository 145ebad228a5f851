// The second translation unit of the double-include test (see tu_a.cpp).
#include "nartplan.hpp"

// Plans the same one-UAV mission as tu_a.cpp's main in `mem` and returns the path length.
std::size_t tu_b_path_length(nart::span<unsigned char> mem) {
    nart::planner p = nart::planner::init(mem, nart::mission_config_default());
    p.add_uav();
    p.build();
    nart_plan_config run = nart::plan_config_default();
    run.budget = 1000;
    run.chains = 1;
    p.plan(run, [](std::uint64_t, std::uint64_t) { return true; });
    return p.path_cells(0).size();
}
