//! Compile-time capacities of the core.
//!
//! Every table of the core is sized by these constants, so the memory a
//! mission, a plan or the planner needs is known at compile time and no
//! input can make the core allocate. An input that does not fit is rejected
//! with [`Error::CapacityExceeded`](crate::Error::CapacityExceeded), naming
//! the [`Item`](crate::Item) and the limit.
//!
//! Two sets exist. The default one (16 agents, 64 x 64 cells, 512 steps) is
//! for ground stations and companion computers: it holds real areas, such as
//! a 43 x 33 grid of 114.6 m cells flown by 5 UAVs over about 131 steps. The feature `small` (4
//! agents, 16 x 16 cells, 96 steps: a paper-scale mission of 3 UAVs and one
//! entity over 86 steps) is for microcontrollers: the planner's state then
//! fits in 64 KiB of RAM. Results do not depend on the set: a mission that
//! fits both gives bit-identical plans and metrics.

/// Most agents (UAVs and external entities together) in one mission (4 with the feature `small`).
#[cfg(not(feature = "small"))]
pub const MAX_AGENTS: usize = 16;
/// Most agents (UAVs and external entities together) in one mission (16 without the feature `small`).
#[cfg(feature = "small")]
pub const MAX_AGENTS: usize = 4;
/// Most cells of a grid (`width * height`, valid or not): 64 x 64 (16 x 16 with the feature `small`).
#[cfg(not(feature = "small"))]
pub const MAX_CELLS: usize = 4096;
/// Most cells of a grid (`width * height`, valid or not): 16 x 16 (64 x 64 without the feature `small`).
#[cfg(feature = "small")]
pub const MAX_CELLS: usize = 256;
/// Most cells in one path (step 0 included), and so the longest mission in
/// steps (96 with the feature `small`).
#[cfg(not(feature = "small"))]
pub const MAX_STEPS: usize = 512;
/// Most cells in one path (step 0 included), and so the longest mission in
/// steps (512 without the feature `small`).
#[cfg(feature = "small")]
pub const MAX_STEPS: usize = 96;
/// Most vertices of the area of interest (the mobile entity's route corners).
pub const MAX_AOI_VERTICES: usize = 16;
/// Most mobile external entities in one mission (they share one route).
pub const MAX_MOBILE_ENTITIES: usize = 1;
/// Most visits of one cell by all explorers together: every explorer's whole path.
pub const MAX_VISITS: usize = MAX_AGENTS * MAX_STEPS;
/// Altitude levels of agents (0 for a static entity, `1..=MAX_AGENTS` otherwise).
pub const MAX_LEVELS: usize = MAX_AGENTS + 1;
/// Most unordered agent pairs.
pub const MAX_PAIRS: usize = MAX_AGENTS * (MAX_AGENTS - 1) / 2;
/// Most rendezvous steps of a global-rendezvous use case (`n_meetings`).
pub const MAX_MEETINGS: usize = 64;
/// Most annealing chains of one run (`PlannerConfig::chains`).
///
/// The paper uses 15; past a few hundred, more chains only split the same
/// budget thinner. The bound keeps the work a configuration can ask for
/// before its first candidate in proportion: every chain builds an
/// attraction start (one evaluation and a greedy walk, tens of microseconds
/// on a host, about a millisecond on a Cortex-M4), so 4096 chains cost at
/// most a few seconds on a microcontroller even with a tiny budget, while
/// `u32::MAX` chains would never return. It is a power of two so that chain
/// indices fit 12 bits; each chain's stream is 2^64 steps of xoshiro128++
/// from the next (`plan::anneal::chain_rng`, O(log chain) to reach).
pub const MAX_CHAINS: usize = 4096;
