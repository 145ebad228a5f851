//! Times `Evaluator::objective` on attraction plans of the paper's environment A:
//! `cargo run --release -p nartplan-core --example eval_speed [use-case] [uavs]`
//! (default MUG, 3 UAVs; `N` evaluations per run, 7 runs). For instructions per
//! evaluation: `N=300 valgrind --tool=callgrind --toggle-collect='*Evaluator*objective*'
//! target/release/examples/eval_speed mug`, total / (7 N).
use nartplan_core::plan::anneal::chain_rng;
use nartplan_core::plan::attraction::{initial_plan, AttractionScratch};
use nartplan_core::{Evaluator, Mission, MissionBuilder, Plan, UseCase};
use std::time::Instant;

fn main() {
    let case = std::env::args().nth(1).unwrap_or_else(|| "mug".into());
    let uc = UseCase::from_name(&case).expect("use case");
    let mut b = MissionBuilder::new(16, 16, 200.0);
    b.cooperation = uc.cooperation();
    let uavs: usize = std::env::args()
        .nth(2)
        .map_or(3, |v| v.parse().expect("number of UAVs"));
    for _ in 0..uavs {
        b.uav().unwrap();
    }
    if matches!(uc, UseCase::MobileEntity1 | UseCase::MobileEntity2) {
        b.mobile_entity().unwrap();
    }
    if uc == UseCase::StaticEntity {
        b.static_entity(8, 8).unwrap();
    }
    let mut m = Box::new(Mission::new());
    b.build_into(&mut m).unwrap();
    let mut plan = Plan::new();
    let mut s = Box::new(AttractionScratch::new());
    initial_plan(&m, &mut chain_rng(7, 0), &mut plan, &mut s);
    println!(
        "path lengths {:?}",
        plan.paths.iter().map(|p| p.len()).collect::<Vec<_>>()
    );
    let mut ev = Evaluator::new();
    let mut times = vec![];
    let mut acc = 0.0f32;
    for _ in 0..7 {
        let n: u32 = std::env::var("N")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(200_000);
        let t = Instant::now();
        for _ in 0..n {
            acc += ev.objective(&m, std::hint::black_box(&plan)).j;
        }
        times.push(t.elapsed().as_secs_f64() / n as f64 * 1e9);
    }
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    println!(
        "{case}: objective median {:.0} ns (min {:.0}) [{acc}]",
        times[3], times[0]
    );
}
