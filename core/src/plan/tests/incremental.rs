//! Exact incremental evaluation (issue 12): the annealing chain's cached
//! evaluation of the current plan, updated move by move, gives for every
//! candidate the objective of a fresh full evaluation bit for bit (`J`, `E`,
//! the penalty and the missed rendezvous), across accepts and rejects.
//!
//! The moves, the repair and the accept/reject bookkeeping are driven as
//! `Chain::run` drives them. Over 1.07 million random moves in total: every use
//! case, the reward ablations, square and non-square grids with and without
//! invalid cells, fixed and free starts, 1 to 7 UAVs, short and long budgets.
//! (The core's tests build with `opt-level = 2`: see the workspace Cargo.toml.)

extern crate std;

use std::boxed::Box;
use std::vec::Vec;
use std::{format, println, vec};

use super::build;
use crate::evaluate::{IncrementalEvaluator, PlanChange};
use crate::plan::anneal::{chain_rng, ChainRng};
use crate::plan::attraction::{initial_plan, AttractionScratch};
use crate::plan::moves::{self, MOVES};
use crate::reward::{Reward, USE_CASES};
use crate::{
    Evaluator, Mission, MissionBuilder, Objective, Plan, RadioParams, UseCase, MAX_AGENTS,
    MAX_CELLS, MAX_STEPS,
};
use rand_core::Rng;

/// One random mission: use case `case`, a `w x h` grid with `holes` random
/// invalid cells, `uavs` UAVs (each fixed with probability 1/3), an energy budget.
fn mission(seed: u64, case: usize, reward: Option<Reward>) -> Option<Box<Mission>> {
    let mut r = chain_rng(seed, 1);
    let pick = |r: &mut crate::plan::anneal::ChainRng, lo: u32, hi: u32| {
        lo + moves::below(r, (hi - lo + 1) as usize) as u32
    };
    let uc = USE_CASES[case % USE_CASES.len()];
    let entity = matches!(
        uc,
        UseCase::StaticEntity | UseCase::MobileEntity1 | UseCase::MobileEntity2
    );
    let (w, h) = match pick(&mut r, 0, 3) {
        0 => (pick(&mut r, 3, 12) as u16, pick(&mut r, 3, 12) as u16),
        1 => {
            let s = pick(&mut r, 4, 16) as u16;
            (s, s)
        }
        2 => (pick(&mut r, 2, 32) as u16, pick(&mut r, 2, 6) as u16),
        _ => (pick(&mut r, 8, 32) as u16, pick(&mut r, 8, 32) as u16),
    };
    if w as usize * h as usize > MAX_CELLS || (w as usize * h as usize) < 4 {
        return None;
    }
    let n = w as usize * h as usize;
    let mut valid = vec![true; n];
    let holes = if pick(&mut r, 0, 2) == 0 {
        0
    } else {
        pick(&mut r, 1, (n / 5).max(1) as u32)
    };
    for _ in 0..holes {
        valid[moves::below(&mut r, n)] = false;
    }
    for c in [0, w as usize - 1, n - w as usize, n - 1] {
        valid[c] = true; // the mobile entity's default AoI corners
    }
    let max_uavs = (MAX_AGENTS - entity as usize).min(7) as u32;
    let uavs = pick(&mut r, 1, max_uavs);
    let starts: Vec<Option<usize>> = (0..uavs)
        .map(|_| (pick(&mut r, 0, 2) == 0).then(|| moves::below(&mut r, n)))
        .collect();
    for c in starts.iter().flatten() {
        valid[*c] = true;
    }
    let static_at = moves::below(&mut r, n);
    valid[static_at] = true;
    let mut b = MissionBuilder::new(w, h, [50.0, 150.0, 200.0][moves::below(&mut r, 3)]);
    b.valid = Some(&valid);
    b.cooperation = uc.cooperation();
    if let Some(rw) = reward {
        b.cooperation.reward = rw;
    }
    b.energy.budget = [150.0, 400.0, 900.0, 2000.0, 4000.0][moves::below(&mut r, 5)];
    if uc.distance_only() {
        b.radio = RadioParams::DISTANCE_10M;
    }
    for s in &starts {
        match s {
            Some(c) => b
                .uav_at((c % w as usize) as i32, (c / w as usize) as i32)
                .ok()?,
            None => b.uav().ok()?,
        };
    }
    match uc {
        UseCase::StaticEntity => {
            let c = static_at;
            b.static_entity((c % w as usize) as i32, (c / w as usize) as i32)
                .ok()?;
        }
        UseCase::MobileEntity1 | UseCase::MobileEntity2 => {
            b.mobile_entity().ok()?;
        }
        _ => {}
    }
    build(&b).ok()
}

#[track_caller]
fn same(a: Objective, b: Objective, what: &str) {
    assert_eq!(a.j.to_bits(), b.j.to_bits(), "{what}: J {} vs {}", a.j, b.j);
    assert_eq!(a.e.to_bits(), b.e.to_bits(), "{what}: E {} vs {}", a.e, b.e);
    assert_eq!(a.penalty.to_bits(), b.penalty.to_bits(), "{what}: penalty");
    assert_eq!(a.missed_rendezvous, b.missed_rendezvous, "{what}: missed");
}

/// An attraction plan of `m` from stream `chain` of `seed`, and the stream
/// after it (the moves of a test draw from it).
fn attraction_start(m: &Mission, seed: u64, chain: u32) -> (Plan, ChainRng) {
    let mut rng = chain_rng(seed, chain);
    let mut p = Plan::new();
    initial_plan(m, &mut rng, &mut p, &mut Box::new(AttractionScratch::new()));
    (p, rng)
}

/// Runs `n` moves on an attraction plan of `m` as the chain does, accepting
/// with probability `accept_pct` percent; checks every candidate. Returns the moves made.
/// `path`: the evaluator's path whatever the team (else the chain's choice).
fn drive(m: &Mission, seed: u64, n: usize, accept_pct: u32, path: Path) -> usize {
    let (mut cur, mut rng) = attraction_start(m, seed, 2);
    let mut cand = cur.clone();
    let mut inc = Box::new(IncrementalEvaluator::new());
    inc.set_always_incremental(path == Path::Incremental);
    inc.set_always_full(path == Path::Full);
    let mut full = Box::new(Evaluator::new());
    same(
        inc.objective(m, &cur),
        full.objective(m, &cur),
        "the cached start",
    );
    let mut visits = Box::new([0u16; MAX_CELLS]);
    moves::count_visits(&cur, &mut visits);
    let n_uavs = m.n_uavs();
    // The chain's resumed repair (energy prefix sums) against the full repair
    // of the same path in `chk`, with its own visit counts `visits2`.
    let mut chk = cand.clone();
    let mut visits2 = visits.clone();
    let mut energy = vec![[0.0f32; MAX_STEPS]; n_uavs];
    let mut cand_energy = vec![[0.0f32; MAX_STEPS]; n_uavs];
    let mut written = vec![0usize; n_uavs];
    let mut ok: Vec<usize> = (0..n_uavs)
        .map(|u| moves::path_energies(m, &cur.paths[u], u, &mut energy[u]))
        .collect();
    let fixed: Vec<bool> = (0..n_uavs)
        .map(|u| m.agents()[m.uav_agent(u).unwrap()].cell.is_some())
        .collect();
    let mut made = 0;
    for step in 0..n {
        let mut change = PlanChange::NONE;
        let mut delta = moves::VisitDelta::NONE;
        let mut changed = 0;
        for _ in 0..8 {
            let u = moves::below(&mut rng, n_uavs);
            let kind = MOVES[moves::below(&mut rng, MOVES.len())];
            changed = moves::apply_delta(
                m,
                &mut cand,
                u,
                fixed[u],
                kind,
                &mut rng,
                &mut change,
                &mut delta,
            );
            if changed != 0 {
                break;
            }
        }
        if changed == 0 {
            continue;
        }
        made += 1;
        for u in 0..n_uavs {
            if changed & (1 << u) != 0 {
                let f = change.first[u] as usize;
                assert_eq!(
                    cur.paths[u][..f.min(cur.paths[u].len())],
                    cand.paths[u][..f.min(cand.paths[u].len())],
                    "a move changed uav{u} before its reported first step {f}"
                );
                moves::unvisit(&cur.paths[u][f.min(cur.paths[u].len())..], &mut visits);
                moves::visit(&cand.paths[u][f.min(cand.paths[u].len())..], &mut visits);
                moves::unvisit(&cur.paths[u][f.min(cur.paths[u].len())..], &mut visits2);
                moves::visit(&cand.paths[u][f.min(cand.paths[u].len())..], &mut visits2);
                moves::copy_suffix(&mut chk.paths[u], &cand.paths[u], f);
            } else {
                assert_eq!(cur.paths[u], cand.paths[u], "uav{u} changed unreported");
            }
        }
        for u in 0..n_uavs {
            if changed & (1 << u) != 0 {
                let (keep, w) = moves::repair_resumed(
                    m,
                    &mut cand,
                    u,
                    &mut visits,
                    change.first[u] as usize,
                    &energy[u][..ok[u]],
                    &mut cand_energy[u],
                );
                let keep2 = moves::repair(m, &mut chk, u, &mut visits2);
                assert_eq!(
                    (keep, &cand.paths[u]),
                    (keep2, &chk.paths[u]),
                    "resumed repair"
                );
                // The energies written are the repaired path's, bit for bit.
                let mut e = [0.0f32; MAX_STEPS];
                let len = cand.paths[u].len();
                assert_eq!(moves::path_energies(m, &cand.paths[u], u, &mut e), len);
                assert!(w <= len, "energies written from {w} of {len}");
                for k in w..len {
                    assert_eq!(e[k].to_bits(), cand_energy[u][k].to_bits(), "energy at {k}");
                }
                written[u] = w;
                change.mark(u, keep);
                if delta.known && changed == 1 << delta.uav {
                    // As the chain says it: the move's window ends before the cut.
                    change.same_between(u, delta.same_from as usize, keep);
                    let (lo, hi) = change.same[u];
                    let (lo, hi) = (lo as usize, hi as usize);
                    assert_eq!(
                        cur.paths[u].get(lo..hi),
                        cand.paths[u].get(lo..hi),
                        "uav{u} changed at steps {lo}..{hi}, reported the same"
                    );
                    let shift = delta.shift as isize;
                    change.moved_between(u, delta.moved_from as usize, keep, shift);
                    let (lo, hi, sh) = change.moved[u];
                    let (lo, hi, sh) = (lo as usize, hi as usize, sh as isize);
                    if lo < hi {
                        let src = lo.wrapping_add_signed(sh)..hi.wrapping_add_signed(sh);
                        assert_eq!(
                            cur.paths[u].get(src),
                            cand.paths[u].get(lo..hi),
                            "uav{u} at steps {lo}..{hi} reported as the plan's {sh} later"
                        );
                    }
                }
            }
        }
        let got = inc.propose(m, &cand, &change);
        let want = full.objective(m, &cand);
        same(got, want, &format!("candidate {step}"));
        let accept = rng.next_u32() % 100 < accept_pct;
        for u in 0..n_uavs {
            if changed & (1 << u) != 0 {
                let f = change.first[u] as usize;
                if accept {
                    moves::copy_suffix(&mut cur.paths[u], &cand.paths[u], f);
                    let len = cur.paths[u].len();
                    let w = written[u];
                    energy[u][w..len].copy_from_slice(&cand_energy[u][w..len]);
                    ok[u] = len;
                } else {
                    moves::unvisit(&cand.paths[u][f.min(cand.paths[u].len())..], &mut visits);
                    moves::visit(&cur.paths[u][f.min(cur.paths[u].len())..], &mut visits);
                    moves::unvisit(&cand.paths[u][f.min(cand.paths[u].len())..], &mut visits2);
                    moves::visit(&cur.paths[u][f.min(cur.paths[u].len())..], &mut visits2);
                    moves::copy_suffix(&mut cand.paths[u], &cur.paths[u], f);
                    moves::copy_suffix(&mut chk.paths[u], &cur.paths[u], f);
                }
            }
        }
        if accept {
            inc.accept();
        } else {
            inc.reject(m);
        }
        assert_eq!(cur, cand, "suffix copies restore the plans");
        if step % 97 == 0 {
            let mut fresh = Box::new([0u16; MAX_CELLS]);
            moves::count_visits(&cur, &mut fresh);
            assert!(visits[..] == fresh[..], "team visits drifted");
            assert!(visits2[..] == fresh[..], "team visits of the check drifted");
            for u in 0..n_uavs {
                let mut e = [0.0f32; MAX_STEPS];
                let n = moves::path_energies(m, &cur.paths[u], u, &mut e);
                assert_eq!(n, ok[u], "uav{u}: energies known");
                for k in 0..n {
                    assert_eq!(e[k].to_bits(), energy[u][k].to_bits(), "uav{u}: energy {k}");
                }
            }
            same(inc.current(), full.objective(m, &cur), "the cached plan");
            // The scratch lent out between candidates is a clean evaluator.
            same(
                inc.scratch_mut().objective(m, &cur),
                full.objective(m, &cur),
                "the lent scratch",
            );
        }
    }
    made
}

/// Which way [`drive`] evaluates the candidates.
#[derive(Clone, Copy, PartialEq)]
enum Path {
    /// As the chain chooses for the team.
    Chain,
    /// Incrementally.
    Incremental,
    /// In full, from the first changed step when every lifetime stays (bare metal's way).
    Full,
}

/// Missions for config `k`: use case, ablation, seed.
fn config(k: u64) -> (usize, Option<Reward>) {
    let case = (k % 7) as usize;
    let reward = match (k / 7) % 5 {
        0 => Some(Reward::Csi),
        1 => Some(Reward::Vom),
        2 => Some(Reward::None),
        _ => None,
    };
    (case, reward)
}

fn run(configs: std::ops::Range<u64>, moves_each: usize) -> usize {
    let mut total = 0;
    let mut built = 0;
    for k in configs.clone() {
        let (case, reward) = config(k);
        let Some(m) = mission(0x5eed + k, case, reward) else {
            continue;
        };
        built += 1;
        let accept = [5, 30, 70, 100][(k % 4) as usize];
        let path = match k % 5 {
            0 => Path::Chain,
            1 => Path::Full,
            _ => Path::Incremental,
        };
        total += drive(&m, k, moves_each, accept, path);
    }
    println!("{built} of {} missions built", configs.end - configs.start);
    total
}

/// Quick: every use case and ablation on a few missions.
#[test]
fn incremental_equals_full_small() {
    let n = if cfg!(miri) { 3 } else { 21 };
    let total = run(0..n, if cfg!(miri) { 20 } else { 2_000 });
    println!("{total} moves checked");
    assert!(total > 0);
}

/// The million-move run (about 1.04 M moves; with the `small` capacities
/// fewer of the random missions fit).
#[test]
#[cfg_attr(miri, ignore)]
fn incremental_equals_full_million() {
    let total = run(1000..1520, 2_000);
    println!("{total} moves checked");
    let want = if cfg!(feature = "small") {
        100_000
    } else {
        1_000_000
    };
    assert!(total >= want, "only {total} moves");
}

/// The whole plan marked changed, nothing marked changed: both exact.
#[test]
fn whole_and_empty_changes() {
    for k in 0..14 {
        let (case, reward) = config(k);
        let Some(m) = mission(77 + k, case, reward) else {
            continue;
        };
        let (p, _) = attraction_start(&m, k, 0);
        // Both paths: incremental, and in full (resumed at the end for no change).
        for path in [Path::Incremental, Path::Full] {
            let mut inc = Box::new(IncrementalEvaluator::new());
            inc.set_always_incremental(path == Path::Incremental);
            inc.set_always_full(path == Path::Full);
            let mut full = Box::new(Evaluator::new());
            let want = full.objective(&m, &p);
            same(inc.objective(&m, &p), want, "reset");
            same(inc.propose(&m, &p, &PlanChange::NONE), want, "no change");
            inc.reject(&m);
            same(
                inc.propose(&m, &p, &PlanChange::NONE),
                want,
                "no change again",
            );
            inc.accept();
            same(inc.propose(&m, &p, &PlanChange::ALL), want, "all changed");
            inc.accept();
            same(inc.current(), want, "after accept");
        }
    }
}

/// Memory of the cached evaluation (run with `--nocapture` to see it; with
/// `--features small` for the microcontroller set).
#[test]
fn sizes() {
    let inc = core::mem::size_of::<IncrementalEvaluator>();
    let ev = core::mem::size_of::<Evaluator>();
    let chain = core::mem::size_of::<crate::plan::Chain>();
    println!("IncrementalEvaluator {inc} bytes (of which its scratch Evaluator {ev}); Chain {chain} bytes");
    // The cache adds at most the tables of one plan to the scratch, and the
    // CSI of every pair at every step for the plan and the candidate.
    let pairs = MAX_AGENTS * (MAX_AGENTS - 1) / 2;
    assert!(inc <= 2 * ev + 2 * pairs * MAX_STEPS * 4 + 4096);
    if cfg!(feature = "small") {
        // 45,048 bytes on x86-64 with the pair CSI cache and the energy
        // prefixes (the bare-metal planner has no incremental cache:
        // tests/firmware).
        assert!(chain <= 44 * 1024, "Chain {chain} bytes");
    }
}

/// Remainder missions (replanning): absolute steps from `s0`, the agents'
/// last exchanges, the start visits known or not, fixed starts with headings.
#[test]
fn remainder_missions() {
    let mut total = 0;
    // Under Miri (tests/miri.sh) 2 missions of 20 moves a path.
    let (missions, moves, min_total) = if cfg!(miri) {
        (2, 20, 1)
    } else {
        (140, 400, 10_000)
    };
    for k in 0..missions {
        let (case, reward) = config(k);
        let Some(m) = mission(0xbead + k, case, reward) else {
            continue;
        };
        let (p, mut rng) = attraction_start(&m, k, 5);
        let shortest = p.paths.iter().map(|q| q.len()).min().unwrap_or(0);
        if shortest < 3 {
            continue;
        }
        let s0 = 1 + moves::below(&mut rng, shortest - 2);
        let uavs: Vec<crate::UavState> = p
            .paths
            .iter()
            .enumerate()
            .map(|(u, q)| crate::UavState {
                cell: q[s0],
                heading: m.grid().move_direction(q[s0 - 1], q[s0]),
                energy: m.uav_budget(u) * 0.5,
                flying: true,
            })
            .collect();
        let last: Vec<crate::LastExchange> = (0..m.agents().len())
            .map(|_| crate::LastExchange {
                etd: moves::below(&mut rng, s0 + 1) as u16,
                relay: moves::below(&mut rng, s0 + 1) as u16,
            })
            .collect();
        let mut rm = Box::new(Mission::new());
        let ok = m
            .remainder_into(
                &crate::Remainder {
                    s0: s0 as u16,
                    uavs: &uavs,
                    last_exchange: &last,
                    poc: crate::RestPoc::Discounted(crate::KnownVisits::None),
                    start_visited: k % 2 == 0,
                },
                &mut rm,
            )
            .is_ok();
        if ok {
            let accept = [5, 50, 100][(k % 3) as usize];
            for path in [Path::Incremental, Path::Full] {
                total += drive(&rm, k, moves, accept, path);
            }
        }
    }
    println!("{total} moves on remainder missions");
    assert!(total >= min_total, "only {total} moves");
}

/// The chain's own bookkeeping (issue 12): after every candidate of
/// `Chain::run`, accepted or rejected, the team visit counts, the gains the
/// repair reads and the path energies equal a fresh count from the current
/// plan, and the candidate equals the current plan (a move's visit change is
/// applied by its own description and undone on a reject, the repair's cut
/// and extension too). Every use case, random grids, 1 to 7 UAVs (tail swaps
/// from 2 on), a hot schedule (many accepts) and the paper's (mostly rejects).
#[test]
fn chain_bookkeeping_matches_a_recount() {
    use crate::plan::{Chain, PlannerConfig, Schedule};
    let mut chain = Box::new(Chain::new());
    let mut checked = 0usize;
    // Under Miri (tests/miri.sh) 2 missions of 50 candidates: 48 of 1,500
    // take hours there.
    let (seeds, candidates, min_checked) = if cfg!(miri) {
        (2, 50, 50)
    } else {
        (48, 1500, 30_000)
    };
    for seed in 0..seeds {
        let Some(m) = mission(1000 + seed, seed as usize, None) else {
            continue;
        };
        let hot = seed % 2 == 0;
        let cfg = PlannerConfig {
            schedule: if hot {
                Schedule {
                    t_init: 0.5,
                    ..Schedule::PAPER
                }
            } else {
                Schedule::PAPER
            },
            chains: 1,
            budget: Some(candidates),
            seed,
        };
        if chain.start(&m, &cfg, 0).is_err() {
            continue;
        }
        assert_eq!(
            chain.bookkeeping_error(&m),
            None,
            "seed {seed} at the start"
        );
        for k in 0..candidates {
            chain.run(&m, 1);
            assert_eq!(
                chain.bookkeeping_error(&m),
                None,
                "seed {seed}, candidate {k}"
            );
            checked += 1;
        }
    }
    assert!(checked >= min_checked, "{checked} candidates checked");
}

/// A CSI table with both signed zeros (`-0.0 == +0.0`, but a running `max`
/// then keeps whichever came first, so an agent's best CSI depends on the
/// order of its links): the evaluator then folds the links in the mission's
/// pair order instead of updating the best CSIs link by link (as it does from
/// 4 links on), and every candidate's objective still equals a full
/// evaluation's bit for bit. Teams of 5 agents or more, every third table
/// entry `+0.0` and every third `-0.0` (both usable links), so that ties
/// between the two zeros are everywhere. (Measured: with the updates forced
/// this test passes too. The sign of a zero CSI does not reach `J`, whose
/// step term is `dp (1 + C(s))`; the fold keeps the cached best-CSI tables'
/// bits equal to a full fold's.)
#[test]
#[cfg_attr(
    feature = "small",
    ignore = "needs teams of 5 agents: the small capacities hold 4"
)]
fn signed_zero_csi_tables_fold_in_pair_order() {
    let mut total = 0;
    let mut missions = 0;
    // Under Miri (tests/miri.sh) 2 missions of 20 moves a path.
    let (most, moves, min_missions, min_total) = if cfg!(miri) {
        (2, 20, 1, 1)
    } else {
        (12, 1_000, 6, 5_000)
    };
    for k in 0..if cfg!(miri) { 40 } else { 400 } {
        let (case, reward) = config(k);
        let Some(mut m) = mission(0x2e50 + k, case, reward) else {
            continue;
        };
        if m.agents().len() < 5 {
            continue;
        }
        for (i, c) in m.csi.iter_mut().enumerate() {
            match i % 3 {
                0 => *c = 0.0,
                1 => *c = -0.0,
                _ => {}
            }
        }
        missions += 1;
        for path in [Path::Incremental, Path::Full] {
            total += drive(&m, k, moves, [5, 50, 100][(k % 3) as usize], path);
        }
        if missions == most {
            break;
        }
    }
    println!("{total} moves on {missions} missions with signed zeros");
    assert!(
        missions >= min_missions,
        "only {missions} missions of 5+ agents"
    );
    assert!(total >= min_total, "only {total} moves");
}
