//! A mission of real size beside the paper's environment A, measured in the
//! same run: one full evaluation of the objective `J`, and one annealing
//! chain's candidates per second (a candidate = a move, its repair and one
//! evaluation, as `nartplan plan` counts them).
//!
//! `cargo bench -p nartplan-core --bench real_size`
//!
//! - `real-size`: `examples/real-size.toml` built in code: a 43 x 33 grid of
//!   114.6 m cells, five rectangular no-fly zones (858 valid cells), 5 free
//!   UAVs with an energy budget of 1748 units (about 131 straight moves),
//!   uniform POC totalling 0.648, MUG. It needs the default (host) capacities.
//! - `env-a`: the paper's environment A (`examples/env-a.toml`): 16 x 16
//!   cells of 200 m, 3 free UAVs of 2000 units (about 86 moves), MUG.
//!
//! Benchmarks: `objective/<mission>` evaluates the plan chain 0 of seed 0
//! holds after 2000 candidates; `chain/<mission>` runs chain 0 of seed 0
//! over the paper's schedule, [`CANDIDATES`] candidates per iteration
//! (throughput in candidates/s), restarting it (untimed) when it finishes.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use nartplan_core::plan::anneal::Chain;
use nartplan_core::plan::PlannerConfig;
use nartplan_core::{Evaluator, Mission, MissionBuilder, UseCase};

/// Candidates per timed iteration of `chain/*`.
const CANDIDATES: u64 = 1000;

/// No-fly zones of `examples/real-size.toml`: lower-left cell `(x, y)`, width, height (cells).
const NO_FLY: [(usize, usize, usize, usize); 5] = [
    (3, 3, 12, 11),
    (30, 2, 10, 12),
    (17, 19, 11, 11),
    (2, 21, 9, 10),
    (29, 21, 14, 7),
];

/// The real-size mission (module docs).
fn real_size() -> Box<Mission> {
    let (w, h) = (43usize, 33usize);
    let mut valid = vec![true; w * h];
    for (x0, y0, dx, dy) in NO_FLY {
        for y in y0..y0 + dy {
            for x in x0..x0 + dx {
                valid[y * w + x] = false;
            }
        }
    }
    // 1419 cells less 12*11 + 10*12 + 11*11 + 9*10 + 14*7 = 561 in the zones.
    assert_eq!(valid.iter().filter(|&&v| v).count(), 858);
    let mut b = MissionBuilder::new(w as u16, h as u16, 114.6);
    b.valid = Some(&valid);
    b.energy.budget = 1748.0;
    b.cooperation = UseCase::Mug.cooperation();
    for _ in 0..5 {
        b.uav().expect("capacity");
    }
    let mut m = Box::new(Mission::new());
    b.build_into(&mut m).expect("valid mission");
    m
}

/// The paper's environment A with 3 free UAVs, MUG.
fn env_a() -> Box<Mission> {
    let mut b = MissionBuilder::new(16, 16, 200.0);
    b.cooperation = UseCase::Mug.cooperation();
    for _ in 0..3 {
        b.uav().expect("capacity");
    }
    let mut m = Box::new(Mission::new());
    b.build_into(&mut m).expect("valid mission");
    m
}

fn bench_real_size(c: &mut Criterion) {
    let cfg = PlannerConfig::default();
    for (name, m) in [("real-size", real_size()), ("env-a", env_a())] {
        let mut chain = Box::new(Chain::new());
        chain.start(&m, &cfg, 0).expect("valid config");
        chain.run(&m, 2000);
        let p = chain.best_plan().clone();
        let mut ev = Box::new(Evaluator::new());
        let o = ev.objective(&m, &p);
        println!(
            "{name}: {} valid cells, path lengths {:?}, J = {:.6}",
            m.grid().n_valid(),
            p.paths.iter().map(|x| x.len()).collect::<Vec<_>>(),
            o.j
        );
        c.bench_function(&format!("objective/{name}"), |b| {
            b.iter(|| ev.objective(black_box(&m), black_box(&p)))
        });

        let mut group = c.benchmark_group("chain");
        group.throughput(Throughput::Elements(CANDIDATES));
        chain.start(&m, &cfg, 0).expect("valid config");
        group.bench_function(name, |b| {
            b.iter_custom(|iters| {
                let mut t = Duration::ZERO;
                for _ in 0..iters {
                    let mut left = CANDIDATES;
                    while left > 0 {
                        let t0 = Instant::now();
                        let ran = chain.run(black_box(&m), left).ran;
                        t += t0.elapsed();
                        left -= ran;
                        if left > 0 {
                            chain.start(&m, &cfg, 0).expect("valid config");
                        }
                    }
                }
                t
            })
        });
        group.finish();
    }
}

criterion_group!(benches, bench_real_size);
criterion_main!(benches);
