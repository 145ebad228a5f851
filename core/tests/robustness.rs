//! Random garbage into the core's public entry points: `MissionBuilder::build_into`,
//! `Mission::validate_plan`, `Evaluator::objective` and `metrics`. Results may be
//! errors; nothing may panic. Where a plan is valid, the evaluation must be
//! repeatable and finite, and `metrics` must report the objective's `J` and `E`
//! unchanged (both run the same evaluation: this is a consistency check of the
//! API, not an oracle; the values themselves are checked against the
//! independent f64 reference in `accuracy.rs` and by hand in `metrics.rs`).
//!
//! A `Mission` is ~70 KiB and a `Knowledge` 64 KiB: both are boxed, and the
//! properties run on a thread with a large stack (debug builds copy freely).

mod common;
use nartplan_core::energy::EnergyModel;
use nartplan_core::poc::Gaussian;
use nartplan_core::{
    metrics, AgentKind, AgentSpec, Cooperation, Evaluator, Knowledge, LinkMode, Mission,
    MissionBuilder, Plan, PocSource, RadioParams, Reward,
};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

fn garbage_f32() -> impl Strategy<Value = f32> {
    prop_oneof![
        Just(f32::NAN),
        Just(f32::INFINITY),
        Just(f32::NEG_INFINITY),
        Just(0.0f32),
        Just(-0.0f32),
        Just(f32::MAX),
        Just(f32::MIN_POSITIVE),
        any::<f32>(),
        -10.0f32..10.0,
        0.0f32..1.0,
        1.0f32..1000.0,
    ]
}

/// Mostly sensible values with garbage mixed in, to reach past the first check.
fn mostly(good: f32) -> impl Strategy<Value = f32> {
    prop_oneof![4 => Just(good), 1 => garbage_f32()]
}

#[derive(Clone, Debug)]
enum PocSpec {
    Uniform(f32),
    Table(Vec<f32>, Option<f32>),
    Mixture(Vec<(f32, f32, f32, f32)>, f32),
}

#[derive(Clone, Debug)]
struct PathSpec {
    raw: bool,
    cells: Vec<u16>,
    start: u16,
    dirs: Vec<u8>,
}

#[derive(Clone, Debug)]
struct Input {
    w: u16,
    h: u16,
    cell_m: f32,
    valid: Option<Vec<bool>>,
    dz: f32,
    poc: PocSpec,
    pod: f32,
    energy: (f32, f32, f32),
    radio: Vec<f32>,
    distance: Option<f32>,
    coop: (f32, f32, bool, u8, bool, bool, bool, u32, f32, f32),
    aoi: Vec<(i32, i32)>,
    agents: Vec<(u8, Option<(i32, i32)>)>,
    paths: Vec<PathSpec>,
}

fn poc_spec() -> impl Strategy<Value = PocSpec> {
    prop_oneof![
        mostly(0.648).prop_map(PocSpec::Uniform),
        (
            prop::collection::vec(prop_oneof![4 => 0.0f32..0.01, 1 => garbage_f32()], 0..1100),
            prop::option::of(garbage_f32())
        )
            .prop_map(|(v, t)| PocSpec::Table(v, t)),
        (
            prop::collection::vec(
                (garbage_f32(), garbage_f32(), mostly(1.5), mostly(0.4)),
                0..4
            ),
            mostly(0.648)
        )
            .prop_map(|(c, t)| PocSpec::Mixture(c, t)),
    ]
}

fn path_spec() -> impl Strategy<Value = PathSpec> {
    (
        any::<bool>(),
        prop::collection::vec(prop_oneof![3 => 0u16..64, 1 => any::<u16>()], 0..40),
        0u16..1100,
        prop::collection::vec(0u8..8, 0..80),
    )
        .prop_map(|(raw, cells, start, dirs)| PathSpec {
            raw,
            cells,
            start,
            dirs,
        })
}

fn input() -> impl Strategy<Value = Input> {
    let dims = prop_oneof![6 => (1u16..12, 1u16..12), 1 => (0u16..40, 0u16..40)];
    dims.prop_flat_map(|(w, h)| {
        let n = w as usize * h as usize;
        let valid = prop_oneof![
            2 => Just(None),
            2 => prop::collection::vec(prop::bool::weighted(0.85), n..=n).prop_map(Some),
            1 => prop::collection::vec(any::<bool>(), 0..20).prop_map(Some),
        ];
        let grid = (Just(w), Just(h), mostly(10.0), valid, mostly(2.0));
        let sensor = (poc_spec(), mostly(0.63));
        let energy = (mostly(2000.0), mostly(0.1164), mostly(0.0173));
        let radio = (
            prop::collection::vec(garbage_f32(), 15..=15),
            any::<bool>(),
            prop::option::of(mostly(12.0)),
        );
        let coop = (
            (
                mostly(1.0),
                mostly(0.5),
                any::<bool>(),
                0u8..4,
                any::<bool>(),
            ),
            (
                any::<bool>(),
                any::<bool>(),
                prop_oneof![0u32..8, any::<u32>()],
            ),
            (mostly(1.0), mostly(0.01)),
        );
        let agents =
            prop::collection::vec((0u8..3, prop::option::of((-2i32..14, -2i32..14))), 0..11);
        let rest = (
            prop::collection::vec((-2i32..14, -2i32..14), 0..20),
            agents,
            prop::collection::vec(path_spec(), 0..10),
        );
        (grid, sensor, energy, radio, coop, rest).prop_map(
            |(
                (w, h, cell_m, valid, dz),
                (poc, pod),
                energy,
                (mut radio, sane_radio, distance),
                ((w1, w2, role, reward, urelay), (erelay, grv, nm), (tsys, disc)),
                (aoi, agents, paths),
            )| {
                if sane_radio {
                    // Keep most of the paper's values so the radio path is exercised.
                    let paper = [20.0, 0.0, 0.0, 2.4e9, -73.0, 2.0, 1.0, 0.0, 0.0, 0.0, 0.5];
                    for (r, p) in radio.iter_mut().zip(paper) {
                        if r.is_nan() || !(-1.0..=1.0).contains(r) {
                            *r = p;
                        }
                    }
                }
                Input {
                    w,
                    h,
                    cell_m,
                    valid,
                    dz,
                    poc,
                    pod,
                    energy,
                    radio,
                    distance,
                    coop: (w1, w2, role, reward, urelay, erelay, grv, nm, tsys, disc),
                    aoi,
                    agents,
                    paths,
                }
            },
        )
    })
}

fn make_path(m: &Mission, spec: &PathSpec) -> Vec<u16> {
    if spec.raw || m.grid().is_empty() {
        return spec.cells.clone();
    }
    let mut c = (spec.start as usize % m.grid().len()) as u16;
    let mut out = vec![c];
    for &d in &spec.dirs {
        if let Some(n) = m.grid().neighbour(c, d) {
            c = n;
            out.push(c);
        }
    }
    out
}

fn check(inp: &Input) {
    let gauss: Vec<Gaussian> = match &inp.poc {
        PocSpec::Mixture(c, _) => c
            .iter()
            .map(|&(x, y, sigma, weight)| Gaussian {
                x,
                y,
                sigma,
                weight,
            })
            .collect(),
        _ => Vec::new(),
    };
    let mut b = MissionBuilder::new(inp.w, inp.h, inp.cell_m);
    b.valid = inp.valid.as_deref();
    b.altitude_step_m = inp.dz;
    b.poc = match &inp.poc {
        PocSpec::Uniform(t) => PocSource::Uniform { total: *t },
        PocSpec::Table(v, t) => PocSource::Table {
            values: v,
            total: *t,
        },
        PocSpec::Mixture(_, t) => PocSource::Mixture {
            components: &gauss,
            total: *t,
        },
    };
    b.pod = inp.pod;
    b.energy = EnergyModel {
        budget: inp.energy.0,
        per_metre: inp.energy.1,
        per_degree: inp.energy.2,
    };
    let r = &inp.radio;
    b.radio = RadioParams {
        tx_power_dbm: r[0],
        tx_gain_dbi: r[1],
        rx_gain_dbi: r[2],
        frequency_hz: r[3],
        sensitivity_dbm: r[4],
        path_loss_exponent: r[5],
        reference_distance_m: r[6],
        system_loss_db: r[7],
        fade_margin_db: r[8],
        shadowing_sigma_db: r[9],
        link_probability: r[10],
        reference_loss_db: if r[11] > 0.0 { r[11] } else { f32::NAN },
        speed_of_light: if r[12].is_nan() { 3.0e8 } else { r[12] * 1.0e8 },
        csi_k: if r[13].is_nan() { 0.4 } else { r[13] },
        csi_eps: if r[14].is_nan() { 1e-6 } else { r[14] },
        mode: match inp.distance {
            Some(range_m) => LinkMode::Distance { range_m },
            None => LinkMode::Radio,
        },
    };
    let c = inp.coop;
    b.cooperation = Cooperation {
        w1: c.0,
        w2: c.1,
        role_based: c.2,
        reward: [Reward::None, Reward::Csi, Reward::Vom, Reward::Both][c.3 as usize],
        uavs_relay: c.4,
        entities_relay: c.5,
        global_rendezvous: c.6,
        n_meetings: c.7,
        t_sys: c.8,
        discount: c.9,
    };
    for &(x, y) in &inp.aoi {
        let _ = b.aoi_vertex(x, y);
    }
    for &(k, cell) in &inp.agents {
        let kind = [
            AgentKind::Uav,
            AgentKind::StaticEntity,
            AgentKind::MobileEntity,
        ][k as usize];
        let _ = b.agents.push(AgentSpec { kind, cell });
    }

    let mut m = Box::new(Mission::new());
    let built = b.build_into(&mut m);

    // Plans, whether or not the mission was built (an unbuilt Mission is the empty placeholder).
    let mut plan = Plan::new();
    for spec in &inp.paths {
        let cells = make_path(&m, spec);
        let _ = plan.push_path(&cells[..cells.len().min(nartplan_core::MAX_STEPS)]);
    }
    let mut ev = Box::new(Evaluator::new());
    let mut k = Box::new(Knowledge::new());
    let a = ev.objective(&m, &plan);
    let valid = m.validate_plan(&plan);
    let met = metrics(&m, &plan, &mut k, &mut |rec| {
        assert!(rec.agents.len() == m.agents().len());
    });
    if built.is_ok() && valid.is_ok() {
        VALID_PLANS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let met = met.expect("metrics of a valid plan");
        let again = ev.objective(&m, &plan);
        assert_eq!(a.j.to_bits(), again.j.to_bits(), "objective repeatable");
        // Same evaluation behind both entry points: metrics passes J and E through.
        assert_eq!(a.j.to_bits(), met.j.to_bits(), "metrics J = objective J");
        assert_eq!(a.e.to_bits(), met.e.to_bits(), "metrics E = objective E");
        assert_eq!(a.missed_rendezvous, met.missed_rendezvous);
        for (name, x) in [
            ("J", met.j),
            ("E", met.e),
            ("TPOC", met.tpoc),
            ("EP", met.ep),
            ("EART", met.eart),
            ("ETAK", met.etak),
            ("EIK", met.eik),
            ("penalty", met.penalty),
        ] {
            assert!(x.is_finite(), "{name} = {x}");
        }
        assert!((0.0..=1.0).contains(&met.ep));
        assert!(met.tpoc <= 100.0 * m.poc_total() + 1e-3);
    } else {
        assert!(met.is_err() || built.is_err());
    }
    // A plan for the wrong number of UAVs.
    let mut short = plan.clone();
    short.paths.pop();
    let _ = ev.objective(&m, &short);
    let _ = m.validate_plan(&short);
}

/// How many cases reached the valid-plan checks (reported, to show the properties bite).
static VALID_PLANS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

fn run_big_stack(cases: u32, f: fn(&Input)) {
    std::thread::Builder::new()
        .stack_size(64 << 20)
        .spawn(move || {
            let mut runner = TestRunner::new(Config {
                cases,
                failure_persistence: None,
                ..Config::default()
            });
            runner
                .run(&input(), |inp| {
                    f(&inp);
                    Ok(())
                })
                .unwrap();
        })
        .unwrap()
        .join()
        .unwrap();
}

#[test]
fn garbage_never_panics() {
    run_big_stack(300, check);
}

/// Mostly well-formed missions (so that many plans validate) with random walks.
#[test]
fn random_walks_evaluate_consistently() {
    fn sane(inp: &Input) {
        let mut inp = inp.clone();
        inp.w = inp.w.clamp(1, 10);
        inp.h = inp.h.clamp(1, 10);
        inp.cell_m = 10.0;
        inp.dz = 2.0;
        inp.valid = None;
        inp.poc = PocSpec::Uniform(0.648);
        inp.pod = 0.63;
        inp.energy = (2000.0, 0.1164, 0.0173);
        inp.coop.7 = inp.coop.7.clamp(1, 8);
        inp.coop.8 = 1.0;
        inp.coop.9 = 0.01;
        for x in [&mut inp.coop.0, &mut inp.coop.1] {
            if !x.is_finite() || x.abs() > 10.0 {
                *x = 0.5;
            }
        }
        inp.aoi.clear();
        // Paper radio, or distance-only links of 12 m.
        inp.radio = vec![
            20.0, 0.0, 0.0, 2.4e9, -73.0, 2.0, 1.0, 0.0, 0.0, 0.0, 0.5, -1.0, 3.0, 0.4, 1e-6,
        ];
        if inp.distance.is_some() {
            inp.distance = Some(12.0);
        }
        // Free UAV starts, static entities at (0, 0), at most one mobile entity.
        let mut mobile = 0;
        inp.agents.retain(|a| {
            mobile += (a.0 == 2) as usize;
            a.0 != 2 || mobile == 1
        });
        inp.agents
            .iter_mut()
            .for_each(|a| a.1 = if a.0 == 1 { Some((0, 0)) } else { None });
        inp.agents.truncate(6);
        inp.agents.insert(0, (0, None));
        for p in &mut inp.paths {
            p.raw = false;
        }
        let uavs = inp.agents.iter().filter(|a| a.0 == 0).count();
        while inp.paths.len() < uavs {
            inp.paths.push(PathSpec {
                raw: false,
                cells: vec![],
                start: 0,
                dirs: vec![1, 2, 3],
            });
        }
        inp.paths.truncate(uavs);
        check(&inp);
    }
    let before = VALID_PLANS.load(std::sync::atomic::Ordering::Relaxed);
    run_big_stack(150, sane);
    let n = VALID_PLANS.load(std::sync::atomic::Ordering::Relaxed) - before;
    eprintln!("{n} of 150 random walks were valid plans");
    assert!(n > 0, "no case reached the valid-plan checks");
}
