//! Accuracy of the f32 core against an independent f64 reference.
//!
//! The reference below is written from SPEC.md sections 5-9 and 14, not from
//! the core's code: it evaluates the log-distance link budget with a `log10`
//! per link per step, the VoM from its overflow-safe formula with `exp`, the
//! CSI as a max over partners, the role-based loop and simultaneous
//! exchanges, all in f64 with the paper's constants typed in again. Only the
//! mobile entity's positions come from the core (`Mission::entity_cell`),
//! since the route (SPEC section 10) is not what is under test here.
//!
//! Random valid plans (random walks within the energy budget, some starting
//! clustered so that links and exchanges happen) are evaluated by both, for
//! Baseline A, MUG, S-EE, M-EE1 and M-EE2, on several grids.
//!
//! Error measures, per plan:
//! - `E`: relative error `|E32 - E64| / E64`;
//! - `J`: `|J32 - J64| / S` with `S = sum_s e^(-eps_J s) POC_s(s) (1 + sum_i |C_i(s)|)`,
//!   the size of the terms that make up `J`. (`J` itself may be near 0, as
//!   `1 + sum C_i` can be negative, so `|J64|` is no scale to divide by.) The
//!   plain relative error `|J32 - J64| / |J64|` is reported too, over plans
//!   with `|J64| >= S / 10`.
//!
//! Every [`METRICS_EVERY`]th plan is also evaluated through `metrics` (the
//! exact path with knowledge and per-step records), whose `J` and `E` are held
//! to the same tolerances against the reference.
//!
//! A link whose margin is within [`NEAR_DB`] of the threshold might be usable
//! in one precision and not in the other; plans with such a link are counted
//! and reported apart (and not held to the tolerance). Run with
//! `cargo test -p nartplan-core --test accuracy -- --nocapture` to see the
//! maximum errors.

use nartplan_core::evaluate::metrics_with;
use nartplan_core::{Cell, Evaluator, Knowledge, Mission, MissionBuilder, Plan, UseCase};

/// Tolerance on the relative error of `E` and the scaled error of `J`.
const TOL: f64 = 1e-4;
/// Tolerance on the plain relative error of `J` where `|J64| >= S / 10`.
const TOL_REL_J: f64 = 1e-3;
/// Links within this many dB of the usability threshold are "near threshold".
const NEAR_DB: f64 = 1e-3;

// ---------------------------------------------------------------------------
// The f64 reference (SPEC sections 3-9, 14), with the paper's parameters.
// ---------------------------------------------------------------------------

const POD: f64 = 0.63;
const POC_TOTAL: f64 = 0.648;
const DZ_M: f64 = 2.0;
const E0: f64 = 2000.0;
const PER_METRE: f64 = 0.1164;
const PER_DEGREE: f64 = 0.0173;
const PT_DBM: f64 = 20.0;
const G_LINEAR: f64 = 1.0;
const FREQ_HZ: f64 = 2.4e9;
const C_MPS: f64 = 3.0e8;
const PL_EXP: f64 = 2.0;
const D0_M: f64 = 1.0;
const C_MIN_DBM: f64 = -73.0;
const CSI_K: f64 = 0.4;
const CSI_EPS: f64 = 1e-6;
const N_MEETINGS: f64 = 4.0;
const T_SYS: f64 = 1.0;
const EPS_J: f64 = 0.01;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Uav,
    Static(u16),
    Mobile,
}

/// Use-case settings, SPEC section 14.
#[derive(Clone, Copy, Debug)]
struct Case {
    name: &'static str,
    core: UseCase,
    w1: f64,
    w2: f64,
    role_based: bool,
    uavs_relay: bool,
    entity: Option<EntityKind>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum EntityKind {
    Static,
    Mobile,
}

const CASES: [Case; 5] = [
    Case {
        name: "baseline-a",
        core: UseCase::BaselineA,
        w1: 0.0,
        w2: 0.0,
        role_based: false,
        uavs_relay: false,
        entity: None,
    },
    Case {
        name: "mug",
        core: UseCase::Mug,
        w1: 1.0,
        w2: 0.0,
        role_based: false,
        uavs_relay: true,
        entity: None,
    },
    Case {
        name: "s-ee",
        core: UseCase::StaticEntity,
        w1: 0.0,
        w2: 1.0,
        role_based: false,
        uavs_relay: false,
        entity: Some(EntityKind::Static),
    },
    Case {
        name: "m-ee1",
        core: UseCase::MobileEntity1,
        w1: 0.3,
        w2: 0.7,
        role_based: false,
        uavs_relay: true,
        entity: Some(EntityKind::Mobile),
    },
    Case {
        name: "m-ee2",
        core: UseCase::MobileEntity2,
        w1: 0.3,
        w2: 0.7,
        role_based: true,
        uavs_relay: true,
        entity: Some(EntityKind::Mobile),
    },
];

struct RefResult {
    j: f64,
    e: f64,
    /// `sum_s e^(-eps_J s) POC_s(s) (1 + sum_i |C_i(s)|)`.
    scale: f64,
    usable_links: u32,
    /// Smallest `|margin|` of any link evaluated, dB.
    min_abs_margin_db: f64,
}

/// `ERP - (c_min - eps)` at `d` metres, dB (SPEC section 6).
fn margin_db(d: f64) -> f64 {
    let lambda = C_MPS / FREQ_HZ;
    let pl0 = 20.0 * (4.0 * std::f64::consts::PI * D0_M / lambda).log10();
    let g_dbi = 10.0 * G_LINEAR.log10();
    let d = d.max(D0_M);
    let erp = PT_DBM + g_dbi + g_dbi - pl0 - 10.0 * PL_EXP * (d / D0_M).log10();
    erp - (C_MIN_DBM - CSI_EPS)
}

fn csi(margin: f64) -> f64 {
    let x = CSI_K * margin;
    x / (1.0 + x.abs())
}

/// VoM, SPEC section 8, overflow-safe form.
fn vom(delta: f64, lifetime: f64) -> f64 {
    let tau = lifetime / N_MEETINGS;
    if delta > tau {
        return 1.0;
    }
    let a = ((delta - tau) / T_SYS).exp();
    let b = (-tau / T_SYS).exp();
    ((2.0 * a - b) / (1.0 - b) - 1.0).clamp(-1.0, 1.0)
}

/// The whole objective, straight from the SPEC. `pos(i, s)` gives the cell of
/// external entity `i` at step `s`.
fn reference(
    width: u16,
    cell_m: f64,
    valid: &[bool],
    agents: &[Kind],
    case: &Case,
    paths: &[Vec<Cell>],
    pos: &dyn Fn(usize, usize) -> Cell,
) -> RefResult {
    let n = agents.len();
    let n_valid = valid.iter().filter(|v| **v).count() as f64;
    let poc = |c: Cell| {
        if valid[c as usize] {
            POC_TOTAL / n_valid
        } else {
            0.0
        }
    };
    let max_len = paths.iter().map(|p| p.len()).max().unwrap_or(0);
    // Roles, altitudes, lifetimes (SPEC section 3).
    let mut uav_of = vec![usize::MAX; n];
    let mut alt = vec![0.0; n];
    let mut life = vec![0usize; n];
    let mut u = 0;
    for (i, k) in agents.iter().enumerate() {
        match k {
            Kind::Uav => {
                uav_of[i] = u;
                alt[i] = DZ_M * (u as f64 + 1.0);
                life[i] = paths[u].len();
                u += 1;
            }
            Kind::Static(_) => {
                alt[i] = 0.0;
                life[i] = max_len;
            }
            Kind::Mobile => {
                alt[i] = DZ_M * n as f64;
                life[i] = max_len;
            }
        }
    }
    let explorer: Vec<bool> = agents.iter().map(|k| *k == Kind::Uav).collect();
    let relay: Vec<bool> = agents
        .iter()
        .map(|k| match k {
            Kind::Uav => case.uavs_relay,
            _ => true,
        })
        .collect();

    let mut visits = vec![0i32; valid.len()];
    let mut last_etd = vec![0usize; n];
    let mut last_r = vec![0usize; n];
    let mut out = RefResult {
        j: 0.0,
        e: 0.0,
        scale: 0.0,
        usable_links: 0,
        min_abs_margin_db: f64::INFINITY,
    };
    for s in 0..max_len {
        let active: Vec<bool> = (0..n).map(|i| s < life[i]).collect();
        let cell: Vec<Cell> = (0..n)
            .map(|i| match agents[i] {
                Kind::Uav => paths[uav_of[i]].get(s).copied().unwrap_or(0),
                Kind::Static(c) => c,
                Kind::Mobile => pos(i, s),
            })
            .collect();
        // Gains, SPEC section 5.
        let mut poc_s = 0.0;
        for i in 0..n {
            if active[i] && explorer[i] {
                let c = cell[i] as usize;
                poc_s += POD * (1.0 - POD).powi(visits[c]) * poc(cell[i]);
                visits[c] += 1;
            }
        }
        let disc = (-EPS_J * s as f64).exp();
        out.e += disc * poc_s;

        // Links, SPEC section 6.
        let mut csi_ij = vec![vec![f64::NAN; n]; n];
        for i in 0..n {
            for j in (i + 1)..n {
                if !(active[i] && active[j]) {
                    continue;
                }
                let (xi, yi) = (cell[i] % width, cell[i] / width);
                let (xj, yj) = (cell[j] % width, cell[j] / width);
                let dx = (xi as f64 + 0.5) * cell_m - (xj as f64 + 0.5) * cell_m;
                let dy = (yi as f64 + 0.5) * cell_m - (yj as f64 + 0.5) * cell_m;
                let dz = alt[i] - alt[j];
                let d = (dx * dx + dy * dy + dz * dz).sqrt();
                let mg = margin_db(d);
                out.min_abs_margin_db = out.min_abs_margin_db.min(mg.abs());
                let c = csi(mg);
                csi_ij[i][j] = c;
                csi_ij[j][i] = c;
            }
        }
        // Cooperation reward, SPEC sections 8 and 9 (VoM with s_i before this step's exchanges).
        let mut sum_c = 0.0;
        let mut sum_abs_c = 0.0;
        for i in 0..n {
            if !active[i] {
                continue;
            }
            let group_max = |want: &dyn Fn(usize) -> bool| -> Option<f64> {
                (0..n)
                    .filter(|&j| j != i && active[j] && want(j))
                    .map(|j| csi_ij[i][j])
                    .fold(None, |m: Option<f64>, c| Some(m.map_or(c, |m| m.max(c))))
            };
            let csi_etd = group_max(&|j| explorer[j]);
            let csi_r = group_max(&|j| relay[j]);
            let l = life[i] as f64;
            let vom_etd = vom((s - last_etd[i]) as f64, l);
            let vom_r = if case.role_based {
                vom((s - last_r[i]) as f64, l)
            } else {
                vom_etd
            };
            let c = csi_etd.map_or(0.0, |c| case.w1 * vom_etd * c)
                + csi_r.map_or(0.0, |c| case.w2 * vom_r * c);
            sum_c += c;
            sum_abs_c += c.abs();
        }
        out.j += disc * poc_s * (1.0 + sum_c);
        out.scale += disc * poc_s * (1.0 + sum_abs_c);

        // Exchanges, SPEC sections 7 and 8: each usable link resets the partners'
        // last-exchange steps (J needs no knowledge merge, SPEC section 9).
        for i in 0..n {
            for j in 0..n {
                if i == j || !(active[i] && active[j]) || csi_ij[i][j] < 0.0 {
                    continue;
                }
                if i < j {
                    out.usable_links += 1;
                }
                if case.role_based {
                    if explorer[j] {
                        last_etd[i] = s;
                    }
                    if relay[j] {
                        last_r[i] = s;
                    }
                } else {
                    last_etd[i] = s;
                }
            }
        }
    }
    out
}

// ---------------------------------------------------------------------------
// Random valid plans
// ---------------------------------------------------------------------------

/// SplitMix64: a tiny deterministic generator, independent of the core's.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn chance(&mut self, p: f64) -> bool {
        ((self.next() >> 11) as f64 / (1u64 << 53) as f64) < p
    }
}

const DIRS: [(i32, i32); 8] = [
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
];

/// Energy of a move in direction `dir` after one in `prev` (SPEC section 4), f64.
fn move_energy(cell_m: f64, prev: Option<usize>, dir: usize) -> f64 {
    let dist = if dir % 2 == 1 {
        cell_m * std::f64::consts::SQRT_2
    } else {
        cell_m
    };
    let turn = prev.map_or(0.0, |p| {
        let d = p.abs_diff(dir);
        (d.min(8 - d) * 45) as f64
    });
    PER_METRE * dist + PER_DEGREE * turn
}

/// A random walk from `start` of at most `max_cells` cells, persistent in
/// direction with probability `keep`, within the budget (with 0.01 units spare
/// so that f32 rounding cannot push it over).
#[allow(clippy::too_many_arguments)]
fn random_walk(
    rng: &mut Rng,
    width: u16,
    height: u16,
    cell_m: f64,
    valid: &[bool],
    start: Cell,
    max_cells: usize,
    keep: f64,
) -> Vec<Cell> {
    let (w, h) = (width as i32, height as i32);
    let mut path = vec![start];
    let mut energy = 0.0;
    let mut prev: Option<usize> = None;
    let (mut x, mut y) = ((start % width) as i32, (start / width) as i32);
    'walk: while path.len() < max_cells {
        for attempt in 0..16 {
            let dir = match prev {
                Some(p) if attempt == 0 && rng.chance(keep) => p,
                _ => rng.below(8),
            };
            let (nx, ny) = (x + DIRS[dir].0, y + DIRS[dir].1);
            if nx < 0 || ny < 0 || nx >= w || ny >= h || !valid[(ny * w + nx) as usize] {
                continue;
            }
            let e = energy + move_energy(cell_m, prev, dir);
            if e > E0 - 0.01 {
                continue;
            }
            energy = e;
            prev = Some(dir);
            (x, y) = (nx, ny);
            path.push((y * w + x) as Cell);
            continue 'walk;
        }
        break;
    }
    path
}

fn random_valid_cell(rng: &mut Rng, valid: &[bool]) -> Cell {
    loop {
        let c = rng.below(valid.len());
        if valid[c] {
            return c as Cell;
        }
    }
}

/// Random paths for `n_uavs`: half the plans start clustered (within one cell
/// of a common cell) so that links happen; lengths vary from 1 cell to the budget.
#[allow(clippy::too_many_arguments)]
fn random_paths(
    rng: &mut Rng,
    width: u16,
    height: u16,
    cell_m: f64,
    valid: &[bool],
    n_uavs: usize,
) -> Vec<Vec<Cell>> {
    let clustered = rng.chance(0.5);
    let centre = random_valid_cell(rng, valid);
    let keep = [0.0, 0.5, 0.9][rng.below(3)];
    (0..n_uavs)
        .map(|_| {
            let start = if clustered {
                let (cx, cy) = ((centre % width) as i32, (centre / width) as i32);
                let mut s = centre;
                for _ in 0..8 {
                    let (x, y) = (cx + rng.below(3) as i32 - 1, cy + rng.below(3) as i32 - 1);
                    if x >= 0 && y >= 0 && x < width as i32 && y < height as i32 {
                        let c = (y * width as i32 + x) as usize;
                        if valid[c] {
                            s = c as Cell;
                            break;
                        }
                    }
                }
                s
            } else {
                random_valid_cell(rng, valid)
            };
            let max_cells = if rng.chance(0.7) {
                usize::MAX
            } else {
                1 + rng.below(100)
            };
            random_walk(rng, width, height, cell_m, valid, start, max_cells, keep)
        })
        .collect()
}

// ---------------------------------------------------------------------------
// The comparison
// ---------------------------------------------------------------------------

struct Env {
    width: u16,
    height: u16,
    cell_m: f32,
    /// A no-fly block `(x0, y0, x1, y1)` (inclusive), if any.
    hole: Option<(u16, u16, u16, u16)>,
    n_uavs: usize,
    /// Put the external entity first in the agent list (tests matching by kind).
    entity_first: bool,
    /// The static entity's cell `(x, y)` (S-EE).
    static_xy: (i32, i32),
}

const ENVS: [Env; 4] = [
    // The paper's environment A.
    Env {
        width: 16,
        height: 16,
        cell_m: 200.0,
        hole: None,
        n_uavs: 3,
        entity_first: false,
        static_xy: (8, 8),
    },
    Env {
        width: 10,
        height: 10,
        cell_m: 100.0,
        hole: None,
        n_uavs: 3,
        entity_first: true,
        static_xy: (3, 6),
    },
    Env {
        width: 12,
        height: 9,
        cell_m: 150.0,
        hole: Some((4, 3, 6, 5)),
        n_uavs: 4,
        entity_first: false,
        static_xy: (7, 4),
    },
    Env {
        width: 7,
        height: 13,
        cell_m: 120.0,
        hole: None,
        n_uavs: 2,
        entity_first: true,
        static_xy: (3, 6),
    },
];

const PLANS_PER_ENV: usize = 150;
/// One plan in this many is also checked through `metrics` against the reference.
const METRICS_EVERY: usize = 4;

#[derive(Default, Debug)]
struct Stats {
    plans: usize,
    near_threshold: usize,
    usable_links: u64,
    max_rel_e: f64,
    max_scaled_j: f64,
    max_rel_j: f64,
    rel_j_plans: usize,
    max_scaled_j_near: f64,
    min_abs_margin_db: f64,
}

fn run_case(case: &Case) -> Stats {
    let mut st = Stats {
        min_abs_margin_db: f64::INFINITY,
        ..Stats::default()
    };
    let mut rng = Rng(0x5EED_0000 + case.core as u64);
    let mut ev = Evaluator::new();
    let mut knowledge = Box::new(Knowledge::new());
    for env in &ENVS {
        let n_cells = env.width as usize * env.height as usize;
        let valid: Vec<bool> = (0..n_cells)
            .map(|c| {
                let (x, y) = ((c % env.width as usize) as u16, (c / env.width as usize) as u16);
                !matches!(env.hole, Some((x0, y0, x1, y1)) if x >= x0 && x <= x1 && y >= y0 && y <= y1)
            })
            .collect();
        let static_xy = env.static_xy;
        let static_cell = (static_xy.1 * env.width as i32 + static_xy.0) as Cell;
        assert!(valid[static_cell as usize]);

        let mut b = MissionBuilder::new(env.width, env.height, env.cell_m);
        b.valid = Some(&valid);
        b.cooperation = case.core.cooperation();
        let mut kinds = Vec::new();
        let entity = case.entity.map(|e| match e {
            EntityKind::Static => Kind::Static(static_cell),
            EntityKind::Mobile => Kind::Mobile,
        });
        let push = |b: &mut MissionBuilder, kinds: &mut Vec<Kind>, k: Kind| {
            match k {
                Kind::Uav => b.uav().unwrap(),
                Kind::Static(_) => b.static_entity(static_xy.0, static_xy.1).unwrap(),
                Kind::Mobile => b.mobile_entity().unwrap(),
            };
            kinds.push(k);
        };
        if let (true, Some(k)) = (env.entity_first, entity) {
            push(&mut b, &mut kinds, k);
        }
        for _ in 0..env.n_uavs {
            push(&mut b, &mut kinds, Kind::Uav);
        }
        if let (false, Some(k)) = (env.entity_first, entity) {
            push(&mut b, &mut kinds, k);
        }
        let mut m = Box::new(Mission::new());
        b.build_into(&mut m).expect("valid mission");

        for plan_no in 0..PLANS_PER_ENV {
            let paths = random_paths(
                &mut rng,
                env.width,
                env.height,
                env.cell_m as f64,
                &valid,
                env.n_uavs,
            );
            let slices: Vec<&[Cell]> = paths.iter().map(|p| p.as_slice()).collect();
            let plan = Plan::from_slices(&slices).expect("fits");
            m.validate_plan(&plan)
                .expect("random walks are valid plans");

            let core = ev.objective(&m, &plan);
            let pos = |i: usize, s: usize| m.entity_cell(i, s).expect("entity position");
            let r = reference(
                env.width,
                env.cell_m as f64,
                &valid,
                &kinds,
                case,
                &paths,
                &pos,
            );
            if case.w1 == 0.0 && case.w2 == 0.0 {
                assert_eq!(core.j, core.e, "{}: J must equal E", case.name);
            }
            let rel_e = (core.e as f64 - r.e).abs() / r.e;
            let scaled_j = (core.j as f64 - r.j).abs() / r.scale;
            let near = r.min_abs_margin_db < NEAR_DB;
            st.plans += 1;
            st.usable_links += r.usable_links as u64;
            st.min_abs_margin_db = st.min_abs_margin_db.min(r.min_abs_margin_db);
            st.max_rel_e = st.max_rel_e.max(rel_e);
            assert!(
                rel_e < TOL,
                "{}: E32 = {} vs E64 = {} (rel {rel_e:e}), paths {paths:?}",
                case.name,
                core.e,
                r.e
            );
            if near {
                st.near_threshold += 1;
                st.max_scaled_j_near = st.max_scaled_j_near.max(scaled_j);
                continue;
            }
            st.max_scaled_j = st.max_scaled_j.max(scaled_j);
            if plan_no % METRICS_EVERY == 0 {
                let met = metrics_with(&m, &plan, &mut knowledge, &mut ev, &mut |_| {})
                    .expect("metrics of a valid plan");
                let rel_e = (met.e as f64 - r.e).abs() / r.e;
                let scaled_j = (met.j as f64 - r.j).abs() / r.scale;
                assert!(
                    rel_e < TOL && scaled_j < TOL,
                    "{}: metrics J32 = {} E32 = {} vs J64 = {} E64 = {} (scale {}), paths {paths:?}",
                    case.name,
                    met.j,
                    met.e,
                    r.j,
                    r.e,
                    r.scale
                );
            }
            assert!(
                scaled_j < TOL,
                "{}: J32 = {} vs J64 = {} (scale {}, scaled error {scaled_j:e}), paths {paths:?}",
                case.name,
                core.j,
                r.j,
                r.scale
            );
            if r.j.abs() >= r.scale / 10.0 {
                let rel_j = (core.j as f64 - r.j).abs() / r.j.abs();
                st.rel_j_plans += 1;
                st.max_rel_j = st.max_rel_j.max(rel_j);
                assert!(
                    rel_j < TOL_REL_J,
                    "{}: J32 = {} vs J64 = {} (rel {rel_j:e}), paths {paths:?}",
                    case.name,
                    core.j,
                    r.j
                );
            }
        }
    }
    eprintln!(
        "accuracy {:>10}: {} plans, {} usable links; max rel err E {:.2e}; max |dJ|/S {:.2e}; \
         max |dJ|/|J| {:.2e} (over {} plans with |J| >= S/10); near-threshold plans {} \
         (max |dJ|/S there {:.2e}); closest link to the threshold {:.3e} dB",
        case.name,
        st.plans,
        st.usable_links,
        st.max_rel_e,
        st.max_scaled_j,
        st.max_rel_j,
        st.rel_j_plans,
        st.near_threshold,
        st.max_scaled_j_near,
        st.min_abs_margin_db
    );
    st
}

#[test]
fn reference_matches_spec_by_hand() {
    // Range of the paper's radio: ~444 m (SPEC section 6).
    let range = 10f64.powf(
        (PT_DBM - 20.0 * (4.0 * std::f64::consts::PI / (C_MPS / FREQ_HZ)).log10() - C_MIN_DBM)
            / 20.0,
    );
    assert!((range - 444.0).abs() < 1.0, "range {range}");
    assert!(margin_db(range - 0.01) > 0.0 && margin_db(range + 0.01) < 0.0);
    // VoM starts near -1 and reaches 1 at delta = tau.
    assert!((vom(0.0, 86.0) + 1.0).abs() < 1e-8);
    assert_eq!(vom(21.5, 86.0), 1.0);
    assert_eq!(vom(22.0, 86.0), 1.0);
    // One straight move at 200 m costs 23.28 units (SPEC section 4).
    assert!((move_energy(200.0, None, 0) - 23.28).abs() < 1e-9);
}

#[test]
#[cfg_attr(
    feature = "small",
    ignore = "needs the default capacities (5 agents, long walks); f32 accuracy does not depend on them"
)]
fn f32_core_matches_f64_reference_baseline_a() {
    run_case(&CASES[0]);
}

#[test]
#[cfg_attr(
    feature = "small",
    ignore = "needs the default capacities (5 agents, long walks); f32 accuracy does not depend on them"
)]
fn f32_core_matches_f64_reference_mug() {
    let st = run_case(&CASES[1]);
    assert!(st.usable_links > 0, "no plan had an exchange");
}

#[test]
#[cfg_attr(
    feature = "small",
    ignore = "needs the default capacities (5 agents, long walks); f32 accuracy does not depend on them"
)]
fn f32_core_matches_f64_reference_s_ee() {
    let st = run_case(&CASES[2]);
    assert!(st.usable_links > 0, "no plan had an exchange");
}

#[test]
#[cfg_attr(
    feature = "small",
    ignore = "needs the default capacities (5 agents, long walks); f32 accuracy does not depend on them"
)]
fn f32_core_matches_f64_reference_m_ee1() {
    let st = run_case(&CASES[3]);
    assert!(st.usable_links > 0, "no plan had an exchange");
}

#[test]
#[cfg_attr(
    feature = "small",
    ignore = "needs the default capacities (5 agents, long walks); f32 accuracy does not depend on them"
)]
fn f32_core_matches_f64_reference_m_ee2() {
    let st = run_case(&CASES[4]);
    assert!(st.usable_links > 0, "no plan had an exchange");
}
