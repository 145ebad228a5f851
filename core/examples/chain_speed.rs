//! Candidates per second of one annealing chain on one thread (issue 12):
//! `cargo run --release -p nartplan-core --example chain_speed [case]`, where
//! `case` is `uavs2`, `uavs3`, `uavs5`, `uavs8` (MUG, a 32 x 32 grid of 200 m
//! cells, free starts, budget 4000 units), `env-a` (the paper's environment
//! A, MUG, 3 UAVs) or `baseline-a` (environment A, Baseline A). Runs 100,000
//! candidates (`N=...` to change) of the paper's schedule after the chain's
//! start (the start, an attraction plan, is not timed), 3 times, and prints
//! the median rate and the final J (a check that runs agree).
use nartplan_core::plan::{Chain, PlannerConfig};
use nartplan_core::{Mission, MissionBuilder, UseCase};
use std::time::Instant;

fn main() {
    let case = std::env::args().nth(1).unwrap_or_else(|| "env-a".into());
    let n: u64 = std::env::var("N")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(100_000);
    let (w, uavs, uc, budget) = match case.as_str() {
        "env-a" => (16, 3, UseCase::Mug, None),
        "baseline-a" => (16, 3, UseCase::BaselineA, None),
        c => {
            let k: usize = c
                .strip_prefix("uavs")
                .and_then(|k| k.parse().ok())
                .expect("case: env-a, baseline-a or uavsN");
            (32, k, UseCase::Mug, Some(4000.0))
        }
    };
    let mut b = MissionBuilder::new(w, w, 200.0);
    b.cooperation = uc.cooperation();
    if let Some(e) = budget {
        b.energy.budget = e;
    }
    for _ in 0..uavs {
        b.uav().expect("capacity");
    }
    let mut m = Box::new(Mission::new());
    b.build_into(&mut m).expect("valid mission");
    let cfg = PlannerConfig {
        seed: 1,
        chains: 1,
        budget: Some(n),
        ..Default::default()
    };
    let mut chain = Box::new(Chain::new());
    let mut rates = vec![];
    let mut j = 0.0f32;
    for _ in 0..3 {
        chain.start(&m, &cfg, 0).expect("valid config");
        let t = Instant::now();
        let st = chain.run(&m, n);
        let dt = t.elapsed().as_secs_f64();
        rates.push(st.ran as f64 / dt);
        j = chain.best_objective().j;
    }
    rates.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
    println!(
        "{case}: {:.0} candidates/s (median of 3; min {:.0}, max {:.0}), best J {j}",
        rates[1], rates[0], rates[2]
    );
}
