//! SPEC sections 5, 7, 8, 9 and 13 on tiny missions worked out by hand or with
//! the independent float64 model tests/reference/model.py (written from
//! SPEC.md alone; `python3 core/tests/reference/model.py` prints every case).
//!
//! Most missions use distance-only links (`LinkMode::Distance`) with
//! `R = 12 m` on 10 m cells and an altitude step of 0, so that agents in the
//! same cell (0 m) or in straight-adjacent cells (10 m) have a usable link and
//! diagonal neighbours (14.14 m) or cells two apart (20 m) do not.
//! CSI in that mode: `x = 0.4 (12 + 1e-6 - d)`, `csi = x / (1 + |x|)`:
//! d = 0: 0.827586; d = 10: 0.444444; d = 14.142: -0.461455; d = 20: -0.761905.

mod common;
use common::*;
use nartplan_core::reward::cooperation_reward;
use nartplan_core::{
    Cooperation, Evaluator, Knowledge, MissionBuilder, PocSource, Reward, UseCase,
};

const CSI_0: f64 = 0.8275862187871573;
const CSI_10: f64 = 0.4444445679012071;
const CSI_DIAG: f64 = -0.4614546533786834;
const CSI_20: f64 = -0.7619047907029707;

/// 3 x 3 of 10 m cells, POC9, dz = 0, R = 12 m links, pod as given.
fn tiny(pod: f32) -> MissionBuilder<'static> {
    let mut b = MissionBuilder::new(3, 3, 10.0);
    b.poc = PocSource::Table {
        values: &POC9,
        total: None,
    };
    b.pod = pod;
    b.altitude_step_m = 0.0;
    b.radio = distance_radio(12.0);
    b
}

#[test]
fn basic_metrics_by_hand() {
    // pod = 0.5. UAV0: 0 -> 1 -> 2 -> 5, UAV1: 2 -> 1 -> 4 (cells y * 3 + x).
    let mut b = tiny(0.5);
    b.uav().unwrap().uav().unwrap();
    let m = build(&b).unwrap();
    let p = plan(&[&[0, 1, 2, 5], &[2, 1, 4]]);
    let (mt, steps, k) = run_metrics(&m, &p);

    // Gains (SPEC 5, agent order within a step):
    //  s0: 0.5 * 0.01 + 0.5 * 0.03 = 0.02
    //  s1: both on cell 1: UAV0 0.5 * 0.02, UAV1 0.5 * 0.5 * 0.02: 0.015
    //  s2: UAV0 on cell 2 (visited once): 0.25 * 0.03, UAV1 on 4: 0.5 * 0.05: 0.0325
    //  s3: UAV0 on 5: 0.5 * 0.06 = 0.03 (UAV1 has left the mission)
    let gains = [0.02, 0.015, 0.0325, 0.03];
    assert_eq!(steps.len(), 4);
    for (s, g) in gains.iter().enumerate() {
        close(steps[s].0, *g, 1e-7, "POC_s");
    }
    // E = 0.02 + 0.015 e^-0.01 + 0.0325 e^-0.02 + 0.03 e^-0.03 = 0.0958205704.
    close(mt.e, 0.09582057039516231, 1e-6, "E");
    assert_eq!(mt.j.to_bits(), mt.e.to_bits(), "w1 = w2 = 0: J = E");
    close(mt.tpoc, 9.75, 1e-5, "TPOC %");
    // Visited: {0, 1, 2, 4, 5} of 9 valid cells.
    close(mt.ep, 5.0 / 9.0, 1e-6, "EP");
    // One usable link (step 1, same cell): Rp = 1 each.
    assert_eq!(mt.reports.as_slice(), &[1, 1]);
    assert_eq!(mt.etr, 2);
    // EART = mean(4 / 1, 3 / 1) = 3.5.
    close(mt.eart, 3.5, 1e-6, "EART");
    // Final knowledge: UAV0 knows v = {0:1, 1:2, 2:2, 5:1}, UAV1 v = {0:1, 1:2, 2:1, 4:1}
    // (it met UAV0 at step 1 only). P_detect: 1 visit 0.5, 2 visits 0.75.
    // EAK0 = 2.5 / 9, EAK1 = 2.25 / 9, ETAK = 0.263889.
    close(mt.etak, (2.5 + 2.25) / 18.0, 1e-6, "ETAK");
    // EIK = (0.5 + 0.75 + 0.5 + 0 + 0) / 9 = 0.194444.
    close(mt.eik, 1.75 / 9.0, 1e-6, "EIK");
    assert_eq!(mt.lifetimes.as_slice(), &[4, 3]);
    // Energy: UAV0 moves E, E, N on 10 m cells: 3 * 1.164 + 0.0173 * 90 = 5.049;
    // UAV1 W, N: 2 * 1.164 + 1.557 = 3.885.
    close(mt.energy_used[0], 5.049, 1e-6, "energy UAV0");
    close(mt.energy_used[1], 3.885, 1e-6, "energy UAV1");
    assert_eq!(mt.missed_rendezvous, 0);
    assert_eq!(mt.penalty, 0.0);

    // Per-step series.
    let partners: Vec<(u32, u32)> = steps
        .iter()
        .map(|(_, a)| (a[0].partners, a[1].partners))
        .collect();
    assert_eq!(partners, [(0, 0), (2, 1), (0, 0), (0, 0)]);
    // CSI: s0 20 m, s1 0 m, s2 diagonal, s3 no active partner (NaN).
    close(steps[0].1[0].csi, CSI_20, 1e-6, "csi s0");
    close(steps[1].1[1].csi, CSI_0, 1e-6, "csi s1");
    close(steps[2].1[0].csi, CSI_DIAG, 1e-6, "csi s2");
    assert!(steps[3].1[0].csi.is_nan());
    assert!(steps[3].1[0].active && !steps[3].1[1].active);
    // EAK after each step's exchanges.
    let eak = [
        (0.5 / 9.0, 0.5 / 9.0),
        (1.75 / 9.0, 1.75 / 9.0),
        (2.0 / 9.0, 2.25 / 9.0),
    ];
    for (s, (e0, e1)) in eak.iter().enumerate() {
        close(steps[s].1[0].eak, *e0, 1e-6, "EAK0");
        close(steps[s].1[1].eak, *e1, 1e-6, "EAK1");
    }
    close(steps[3].1[0].eak, 2.5 / 9.0, 1e-6, "EAK0 at the end");
    // The knowledge tables themselves.
    assert_eq!(&k.hc[0][0][..9], &[1, 1, 1, 0, 0, 1, 0, 0, 0]);
    assert_eq!(&k.hc[0][1][..9], &[0, 1, 1, 0, 0, 0, 0, 0, 0]);
    assert_eq!(&k.hc[1][0][..9], &[1, 1, 0, 0, 0, 0, 0, 0, 0]);
    assert_eq!(&k.hc[1][1][..9], &[0, 1, 1, 0, 1, 0, 0, 0, 0]);
    // The objective (the optimiser's entry point) has the hand-computed E and
    // J = E too; it and metrics run the same evaluation, so they agree to the bit.
    let obj = Evaluator::new().objective(&m, &p);
    close(obj.e, 0.09582057039516231, 1e-6, "objective E");
    close(obj.j, 0.09582057039516231, 1e-6, "objective J");
    assert_eq!(obj.j.to_bits(), mt.j.to_bits());
    assert_eq!(obj.e.to_bits(), mt.e.to_bits());
}

#[test]
fn visit_order_within_a_step() {
    // pod 0.5: three explorers on cell 4 (POC 0.05) at step 0 gain
    // 0.5 * 0.05 + 0.25 * 0.05 + 0.125 * 0.05 = 0.04375; at step 1 they spread to
    // 0, 1, 2: 0.5 * (0.01 + 0.02 + 0.03) = 0.03; UAV0 back on 4 at step 2 (visited
    // 3 times): 0.5 * 0.125 * 0.05 = 0.003125. A static entity on cell 4 (listed
    // first) does not explore and changes nothing.
    let mut b = tiny(0.5);
    b.static_entity(1, 1).unwrap();
    b.uav().unwrap().uav().unwrap().uav().unwrap();
    let m = build(&b).unwrap();
    let (mt, steps, _) = run_metrics(&m, &plan(&[&[4, 0, 4], &[4, 1], &[4, 2]]));
    close(steps[0].0, 0.04375, 1e-7, "s0");
    close(steps[1].0, 0.03, 1e-7, "s1");
    close(steps[2].0, 0.003125, 1e-7, "s2");
    close(mt.tpoc, 7.6875, 1e-5, "TPOC");
    // Two explorers: the first in agent order pod * POC, the second pod (1 - pod) POC.
    let mut b = tiny(0.63);
    b.uav().unwrap().uav().unwrap();
    let m = build(&b).unwrap();
    let (_, steps, _) = run_metrics(&m, &plan(&[&[8, 5], &[8, 7]]));
    // 0.63 * 0.09 + 0.63 * 0.37 * 0.09 = 0.056700 + 0.020979 = 0.077679.
    close(steps[0].0, 0.077679, 1e-7, "two on one cell");
}

/// `J = E = sum_s e^(-0.01 s) sum_visits pod (1 - pod)^k POC(c)`, in f64 and
/// from the formula alone.
fn e_by_formula(paths: &[&[u16]], poc: &[f64], pod: f64) -> f64 {
    let steps = paths.iter().map(|p| p.len()).max().unwrap();
    let mut visits = vec![0i32; poc.len()];
    let mut e = 0.0;
    for s in 0..steps {
        for p in paths {
            if let Some(&c) = p.get(s) {
                let c = c as usize;
                e += (-0.01 * s as f64).exp() * pod * (1.0 - pod).powi(visits[c]) * poc[c];
                visits[c] += 1;
            }
        }
    }
    e
}

#[test]
fn no_reward_objective_is_e() {
    // 4 x 4 of 200 m cells with the paper radio (links happen, w1 = w2 = 0),
    // uniform POC 0.648 / 16, pod 0.63; paths with revisits and collisions.
    let mut b = MissionBuilder::new(4, 4, 200.0);
    b.uav().unwrap().uav().unwrap().uav().unwrap();
    let m = build(&b).unwrap();
    let paths: [&[u16]; 3] = [
        &[0, 1, 2, 3, 7, 6, 5, 4, 0, 1],
        &[5, 6, 7, 11, 10, 9, 5],
        &[15, 10, 5, 0, 1, 2, 6, 10, 14, 15, 11, 7],
    ];
    let p = plan(&paths);
    let want = e_by_formula(&paths, &[0.648 / 16.0; 16], 0.63);
    let (mt, _, _) = run_metrics(&m, &p);
    close(mt.e, want, 2e-6, "E");
    close(mt.j, want, 2e-6, "J");
    assert!(mt.etr > 0, "links happened, yet J = E");
    let obj = Evaluator::new().objective(&m, &p);
    close(obj.j, want, 2e-6, "objective J");
    // Every use case with w1 = w2 = 0 (Baselines A, B, C) gives J = E.
    for uc in [UseCase::BaselineA, UseCase::BaselineB, UseCase::BaselineC] {
        b.cooperation = uc.cooperation();
        let m = build(&b).unwrap();
        close(Evaluator::new().objective(&m, &p).j, want, 2e-6, uc.name());
    }
    // And reward "none" with nonzero weights.
    b.cooperation = Cooperation {
        reward: Reward::None,
        ..UseCase::Mug.cooperation()
    };
    let m = build(&b).unwrap();
    close(
        Evaluator::new().objective(&m, &p).j,
        want,
        2e-6,
        "reward none",
    );
}

const MUG_PATHS: [&[u16]; 2] = [&[0, 1, 2, 5, 4, 3, 6, 7], &[8, 5, 4, 1, 0, 3, 4, 5]];

fn mug(reward: Reward) -> Box<nartplan_core::Mission> {
    let mut b = tiny(0.63);
    b.cooperation = Cooperation {
        reward,
        ..UseCase::Mug.cooperation()
    };
    b.uav().unwrap().uav().unwrap();
    build(&b).unwrap()
}

#[test]
fn mug_objective_with_vom_and_csi() {
    // 2 UAVs, 8 steps each: tau = 8 / 4 = 2. Only link: step 5 (both on cell 3).
    // Every other step the UAVs are diagonal neighbours or 20 m apart, i.e.
    // (check) s0: 0 vs 8 (28.3 m), s1..s4, s6, s7 diagonal.
    // VoM (last exchange s_i = 0 until step 5): s0 -0.843482, s1 -0.305600, s2..s5 1
    // (delta > tau or = tau, clamped), s6 (delta 1 after the exchange at 5) -0.305600,
    // s7 1.
    // C_i = VoM_i * CSI_i; J = sum e^(-0.01 s) POC_s (1 + C_0 + C_1) = 0.374988787
    // (model.py, case_mug).
    let m = mug(Reward::Both);
    let p = plan(&MUG_PATHS);
    let (mt, steps, _) = run_metrics(&m, &p);
    close(mt.j, 0.3749887865532461, 2e-6, "J");
    close(mt.e, 0.32408589174053104, 2e-6, "E");
    close(mt.tpoc, 33.494517, 1e-5, "TPOC");
    close(mt.ep, 1.0, 1e-6, "EP");
    close(mt.eart, 8.0, 1e-6, "EART");
    close(mt.etak, 0.699083, 1e-6, "ETAK");
    close(mt.eik, 0.6195, 1e-6, "EIK");
    let vom = [
        -0.8434823572503344,
        -0.3055995145103442,
        1.0,
        1.0,
        1.0,
        1.0,
        -0.3055995145103442,
        1.0,
    ];
    let csi = [
        -0.8669099215958206, // 28.28 m
        CSI_DIAG,
        CSI_DIAG,
        CSI_DIAG,
        CSI_DIAG,
        CSI_0,
        CSI_DIAG,
        CSI_DIAG,
    ];
    let gains = [
        0.063, 0.0504, 0.0504, 0.018648, 0.013986, 0.034524, 0.04841235, 0.05557482,
    ];
    for s in 0..8 {
        close(steps[s].0, gains[s], 1e-7, "POC_s");
        for i in 0..2 {
            let a = &steps[s].1[i];
            close(a.vom_etd, vom[s], 1e-6, "VoM");
            close(a.vom_relay, vom[s], 1e-6, "VoM (single, non role-based)");
            close(a.csi, csi[s], 1e-6, "CSI");
            close(a.csi_etd, csi[s], 1e-6, "CSI^ETD");
            close(a.reward, vom[s] * csi[s], 1e-6, "C_i");
        }
        let want = if s == 5 { (2, 1) } else { (0, 0) };
        assert_eq!((steps[s].1[0].partners, steps[s].1[1].partners), want);
    }
    // Both relay and explore: their relay CSI is the same link.
    close(steps[0].1[0].csi_relay, csi[0], 1e-6, "CSI^R");
    // EAK series (model.py): equal until the exchange, then both know everything.
    let eak0 = [0.07, 0.14, 0.21, 0.28, 0.35, 0.6195, 0.6895, 0.7595];
    let eak1 = [0.07, 0.14, 0.21, 0.28, 0.35, 0.6195, 0.629083, 0.638666];
    for s in 0..8 {
        close(steps[s].1[0].eak, eak0[s], 1e-6, "EAK0");
        close(steps[s].1[1].eak, eak1[s], 1e-6, "EAK1");
    }
    let obj = Evaluator::new().objective(&m, &p);
    close(obj.j, 0.3749887865532461, 2e-6, "objective J (model.py)");
    assert_eq!(
        obj.j.to_bits(),
        mt.j.to_bits(),
        "same evaluation as metrics"
    );
}

#[test]
fn reward_ablation_variants() {
    // The MUG mission above under each variant (model.py, case_mug(reward)):
    // none: J = E; csi: C_i = CSI_i; vom: C_i = VoM_i; both: VoM_i * CSI_i.
    let p = plan(&MUG_PATHS);
    let cases = [
        (Reward::None, 0.32408589174053104),
        (Reward::Csi, 0.05856147748439723),
        (Reward::Vom, 0.49063146643506994),
        (Reward::Both, 0.3749887865532461),
    ];
    for (r, want) in cases {
        let m = mug(r);
        close(Evaluator::new().objective(&m, &p).j, want, 2e-6, r.name());
    }
    // The reward function itself, by hand: w1 = 0.3, w2 = 0.7, ETD (VoM 0.5, CSI -0.4),
    // relay (VoM -0.2, CSI 0.6).
    let c = |reward| Cooperation {
        reward,
        ..UseCase::MobileEntity1.cooperation()
    };
    let (e, r) = (Some((0.5f32, -0.4f32)), Some((-0.2f32, 0.6f32)));
    close(
        cooperation_reward(&c(Reward::None), e, r),
        0.0,
        1e-7,
        "none",
    );
    // 0.3 * -0.4 + 0.7 * 0.6 = 0.30
    close(cooperation_reward(&c(Reward::Csi), e, r), 0.30, 1e-6, "csi");
    // 0.3 * 0.5 + 0.7 * -0.2 = 0.01
    close(cooperation_reward(&c(Reward::Vom), e, r), 0.01, 1e-6, "vom");
    // 0.3 * 0.5 * -0.4 + 0.7 * -0.2 * 0.6 = -0.06 - 0.084 = -0.144
    close(
        cooperation_reward(&c(Reward::Both), e, r),
        -0.144,
        1e-6,
        "both",
    );
    // A group without an active partner contributes 0.
    close(
        cooperation_reward(&c(Reward::Both), None, r),
        -0.084,
        1e-6,
        "no ETD",
    );
    close(
        cooperation_reward(&c(Reward::Vom), e, None),
        0.15,
        1e-6,
        "no relay",
    );
    assert_eq!(cooperation_reward(&c(Reward::Both), None, None), 0.0);
}

fn see(role_based: bool) -> Box<nartplan_core::Mission> {
    let mut b = tiny(0.63);
    b.cooperation = Cooperation {
        role_based,
        ..UseCase::MobileEntity1.cooperation()
    };
    b.uav().unwrap().uav().unwrap().static_entity(2, 2).unwrap();
    build(&b).unwrap()
}

#[test]
fn role_based_loop_keeps_two_voms() {
    // 2 UAVs (6 steps each, tau = 1.5) and a static entity at (2,2) = cell 8,
    // w1 = 0.3, w2 = 0.7, UAVs and the entity relay.
    // UAV0: 0 1 5 4 3 0, UAV1: 6 7 8 5 2 1.
    // At step 1 UAV1 (on 7) meets only the entity (on 8, 10 m): an exchange with a
    // relay that is not an explorer. At step 2:
    //  - role-based: VoM^ETD of UAV1 was not reset (delta 2 > tau: 1), VoM^R was
    //    (delta 1: (2e - 1)/(e^1.5 - 1) - 1 = 0.274256);
    //  - single VoM: reset by any exchange: both 0.274256.
    let p = plan(&[&[0, 1, 5, 4, 3, 0], &[6, 7, 8, 5, 2, 1]]);
    let (single, s_steps, _) = run_metrics(&see(false), &p);
    let (roles, r_steps, _) = run_metrics(&see(true), &p);
    assert_eq!(
        s_steps[1].1[1].partners,
        1 << 2,
        "UAV1 meets only the entity"
    );
    let v1 = 0.27425613467756027;
    close(s_steps[2].1[1].vom_etd, v1, 1e-6, "single VoM");
    close(s_steps[2].1[1].vom_relay, v1, 1e-6, "single VoM");
    close(r_steps[2].1[1].vom_etd, 1.0, 1e-6, "VoM^ETD");
    close(r_steps[2].1[1].vom_relay, v1, 1e-6, "VoM^R");
    // J (model.py, case_see): 0.446430963 single, 0.455394267 role-based; E the same.
    close(single.j, 0.4464309630119, 2e-6, "J single VoM");
    close(roles.j, 0.4553942674934702, 2e-6, "J role-based");
    close(single.e, 0.29856636132482434, 2e-6, "E");
    close(roles.e, single.e as f64, 1e-7, "E");
    // Reports: 4, 6, 4 (entity included); ETR counts explorers only: 10;
    // EART = mean(6/4, 6/6) = 1.25.
    assert_eq!(single.reports.as_slice(), &[4, 6, 4]);
    assert_eq!(single.etr, 10);
    close(single.eart, 1.25, 1e-6, "EART");
    // UAV1's reward at step 2, role-based: UAV0 on 5 = (2,1) is 10 m away (the best
    // explorer link), the entity shares its cell 8 (0 m, the best relay link):
    // C = 0.3 * 1 * 0.444444 + 0.7 * 0.274256 * 0.827586 = 0.133333 + 0.158880 = 0.292213.
    close(
        r_steps[2].1[1].reward,
        0.3 * CSI_10 + 0.7 * v1 * CSI_0,
        1e-6,
        "C of UAV1, role-based",
    );
}

#[test]
fn radio_mug_on_200m_cells() {
    // The paper radio (range 444.3 m), 3 x 3 of 200 m cells, dz = 2 m, uniform POC,
    // pod 0.63, MUG. UAV0: 0 1 2 5, UAV1: 8 7 6 3 (altitudes 2 m and 4 m).
    // s1, s3: 400 m apart (+2 m vertical): margin 0.9128 dB, csi 0.267441 (usable);
    // s0, s2: 565.7 m: csi -0.456232.
    // tau = 4 / 4 = 1: VoM s0 = 1/(e - 1) - 1 = -0.418023, then 1.
    // J = 0.406095721, E = 0.357499763 (model.py, case_radio_mug).
    let mut b = MissionBuilder::new(3, 3, 200.0);
    b.cooperation = UseCase::Mug.cooperation();
    b.uav().unwrap().uav().unwrap();
    let m = build(&b).unwrap();
    let (mt, steps, _) = run_metrics(&m, &plan(&[&[0, 1, 2, 5], &[8, 7, 6, 3]]));
    close(mt.j, 0.40609572094525453, 2e-6, "J");
    close(mt.e, 0.35749976336363404, 2e-6, "E");
    let csi = [-0.4562321342698513, 0.26744125259974993];
    for s in 0..4 {
        close(steps[s].1[0].csi, csi[s % 2], 2e-6, "csi");
        assert_eq!(steps[s].1[0].partners, if s % 2 == 1 { 2 } else { 0 });
    }
    close(steps[0].1[0].reward, -0.418023293 * csi[0], 2e-6, "C s0");
    assert_eq!(mt.reports.as_slice(), &[2, 2]);
}

#[test]
fn altitude_counts_in_the_distance() {
    // Two UAVs start on the same cell at dz = 5 m: levels 1 and 2, 5 m apart.
    for (range, usable) in [(4.9f32, false), (5.1, true)] {
        let mut b = tiny(0.63);
        b.altitude_step_m = 5.0;
        b.radio = distance_radio(range);
        b.uav().unwrap().uav().unwrap();
        let m = build(&b).unwrap();
        let (_, steps, _) = run_metrics(&m, &plan(&[&[4, 0], &[4, 8]]));
        assert_eq!(steps[0].1[0].partners != 0, usable, "R = {range}");
        // csi = 0.4 (R - 5) / (1 + 0.4 |R - 5|)
        let x = 0.4 * (range as f64 - 5.0);
        close(steps[0].1[0].csi, x / (1.0 + x.abs()), 1e-5, "csi");
    }
}

#[test]
fn information_travels_one_hop_per_step() {
    // 5 x 5 of 10 m cells, R = 12 m, dz = 0. A, B, C:
    //  A: (0,0) (1,0) (0,1) (0,2)      = 0 1 5 10
    //  B: (2,1) (2,0) (3,1) (3,2)      = 7 2 8 13
    //  C: (4,3) (4,2) (4,1) (4,0)      = 19 14 9 4
    // s1: A-B 10 m (exchange); s2: B-C 10 m (exchange); no other usable link.
    let mut b = MissionBuilder::new(5, 5, 10.0);
    b.altitude_step_m = 0.0;
    b.radio = distance_radio(12.0);
    b.uav().unwrap().uav().unwrap().uav().unwrap();
    let m = build(&b).unwrap();
    let (mt, steps, k) = run_metrics(
        &m,
        &plan(&[&[0, 1, 5, 10], &[7, 2, 8, 13], &[19, 14, 9, 4]]),
    );
    let partners: Vec<[u32; 3]> = steps
        .iter()
        .map(|(_, a)| [a[0].partners, a[1].partners, a[2].partners])
        .collect();
    assert_eq!(partners, [[0, 0, 0], [2, 1, 0], [0, 4, 2], [0, 0, 0]]);
    let known =
        |i: usize, n: usize| -> Vec<usize> { (0..25).filter(|&c| k.hc[i][n][c] > 0).collect() };
    // C knows A's visits up to step 1 (through B), not A's later ones (5, 10).
    assert_eq!(known(2, 0), [0, 1]);
    // C knows B's visits up to step 2.
    assert_eq!(known(2, 1), [2, 7, 8]);
    // A never hears of C; A knows B up to step 1.
    assert!(known(0, 2).is_empty());
    assert_eq!(known(0, 1), [2, 7]);
    // B knows A up to step 1 and C up to step 2.
    assert_eq!(known(1, 0), [0, 1]);
    assert_eq!(known(1, 2), [9, 14, 19]);
    assert_eq!(mt.reports.as_slice(), &[1, 2, 1]);
    // EART = mean(4/1, 4/2, 4/1) = 10/3.
    close(mt.eart, 10.0 / 3.0, 1e-6, "EART");
}

#[test]
fn knowledge_at_a_step_of_the_mission() {
    // The mission and plan of information_travels_one_hop_per_step: A-B
    // exchange at step 1, B-C at step 2. What each agent knows after step s:
    //  s = 0: its own start cell (A 0, B 7, C 19), nothing of the others;
    //  s = 1: own cells of steps 0..=1 (A 0 1, B 2 7, C 14 19); A and B each
    //         other's (exchange at 1); C nothing of A or B;
    //  s = 2: own 0..=2 (A 0 1 5, B 2 7 8, C 9 14 19); B-C exchange: C gets B's
    //         0..=2 and, through B, A's 0..=1; B gets C's 0..=2; A as at s = 1;
    //  s >= 3: the end of the plan (as metrics leaves it).
    let mut b = MissionBuilder::new(5, 5, 10.0);
    b.altitude_step_m = 0.0;
    b.radio = distance_radio(12.0);
    b.uav().unwrap().uav().unwrap().uav().unwrap();
    let m = build(&b).unwrap();
    let p = plan(&[&[0, 1, 5, 10], &[7, 2, 8, 13], &[19, 14, 9, 4]]);
    let mut ev = Box::new(Evaluator::new());
    let mut k = knowledge();
    let mut at = |k: &mut Knowledge, step: u16| -> [[Vec<usize>; 3]; 3] {
        nartplan_core::knowledge_at(&m, &p, step, k, &mut ev).unwrap();
        let known = |i: usize, n: usize| (0..25).filter(|&c| k.hc[i][n][c] > 0).collect();
        [0, 1, 2].map(|i| [0, 1, 2].map(|n| known(i, n)))
    };
    let none = Vec::<usize>::new;
    assert_eq!(
        at(&mut k, 0),
        [
            [vec![0], none(), none()],
            [none(), vec![7], none()],
            [none(), none(), vec![19]]
        ]
    );
    assert_eq!(
        at(&mut k, 1),
        [
            [vec![0, 1], vec![2, 7], none()],
            [vec![0, 1], vec![2, 7], none()],
            [none(), none(), vec![14, 19]]
        ]
    );
    assert_eq!(
        at(&mut k, 2),
        [
            [vec![0, 1, 5], vec![2, 7], none()],
            [vec![0, 1], vec![2, 7, 8], vec![9, 14, 19]],
            [vec![0, 1], vec![2, 7, 8], vec![9, 14, 19]]
        ]
    );
    let (_, _, end) = run_metrics(&m, &p);
    for step in [3, 4, u16::MAX] {
        at(&mut k, step);
        assert!(k.hc == end.hc, "step {step}: the end of the plan");
    }
    // A plan that is not valid for the mission is an error, the table untouched.
    k.hc[0][0][0] = 42;
    assert!(nartplan_core::knowledge_at(&m, &plan(&[&[0, 24]]), 0, &mut k, &mut ev).is_err());
    assert_eq!(k.hc[0][0][0], 42);
}

#[test]
fn simultaneous_exchanges_do_not_relay_two_hops() {
    // A, B, C in a row at step 1: (1,0) (2,0) (3,0). A-B and B-C usable, A-C (20 m) not.
    //  A: (0,0) (1,0) = 0 1;  B: (2,1) (2,0) = 7 2;  C: (4,1) (3,0) = 9 3.
    // C merges what B held before this step's exchanges: B's own visits only.
    let mut b = MissionBuilder::new(5, 5, 10.0);
    b.altitude_step_m = 0.0;
    b.radio = distance_radio(12.0);
    b.uav().unwrap().uav().unwrap().uav().unwrap();
    let m = build(&b).unwrap();
    let (_, steps, k) = run_metrics(&m, &plan(&[&[0, 1], &[7, 2], &[9, 3]]));
    assert_eq!(
        [
            steps[1].1[0].partners,
            steps[1].1[1].partners,
            steps[1].1[2].partners
        ],
        [2, 5, 2]
    );
    let known =
        |i: usize, n: usize| -> Vec<usize> { (0..25).filter(|&c| k.hc[i][n][c] > 0).collect() };
    assert!(known(2, 0).is_empty(), "C must not know A's visits yet");
    assert!(known(0, 2).is_empty(), "A must not know C's visits yet");
    assert_eq!(known(2, 1), [2, 7]);
    assert_eq!(known(1, 0), [0, 1]);
    assert_eq!(known(1, 2), [3, 9]);
    // Pair order does not matter: the same mission with the agents' paths rotated
    // gives the rotated knowledge.
    let (_, _, k2) = run_metrics(&m, &plan(&[&[9, 3], &[7, 2], &[0, 1]]));
    assert!((0..25).all(|c| k2.hc[0][2][c] == 0 && k2.hc[2][0][c] == 0));
}

fn rendezvous_mission(n_meetings: u32) -> Box<nartplan_core::Mission> {
    // 4 x 1 of 10 m cells, R = 12 m, dz = 0. Energy: budget 12, 0.1164 per metre,
    // no turn cost: a straight move costs 1.164, L_nom = floor(12 / 1.164) = 10.
    let mut b = MissionBuilder::new(4, 1, 10.0);
    b.altitude_step_m = 0.0;
    b.radio = distance_radio(12.0);
    b.energy = nartplan_core::energy::EnergyModel {
        budget: 12.0,
        per_metre: 0.1164,
        per_degree: 0.0,
    };
    b.cooperation = Cooperation {
        n_meetings,
        ..UseCase::BaselineC.cooperation()
    };
    b.uav().unwrap().uav().unwrap();
    build(&b).unwrap()
}

#[test]
fn global_rendezvous() {
    // n = 4: T_R = floor(10 / 5) = 2: rendezvous at steps 2, 4, 6, 8.
    let m = rendezvous_mission(4);
    assert_eq!(m.rendezvous_steps(), &[2, 4, 6, 8]);
    // n = 2: T_R = floor(10 / 3) = 3: steps 3, 6.
    assert_eq!(rendezvous_mission(2).rendezvous_steps(), &[3, 6]);
    // The paper setting: L_nom = 85, T_R = 17: 17, 34, 51, 68.
    let mut b = MissionBuilder::new(16, 16, 200.0);
    b.cooperation = UseCase::BaselineC.cooperation();
    b.uav().unwrap();
    assert_eq!(build(&b).unwrap().rendezvous_steps(), &[17, 34, 51, 68]);
    // No rendezvous outside Baselines B and C.
    b.cooperation = UseCase::Mug.cooperation();
    assert!(build(&b).unwrap().rendezvous_steps().is_empty());

    let uav0: &[u16] = &[0, 1, 0, 1, 0, 1, 0, 1, 0];
    let eval = |other: &[u16]| {
        let p = plan(&[uav0, other]);
        let o = Evaluator::new().objective(&m, &p);
        let (mt, _, _) = run_metrics(&m, &p);
        assert_eq!(mt.missed_rendezvous, o.missed_rendezvous);
        assert_eq!(mt.penalty.to_bits(), o.penalty.to_bits());
        // The reported J excludes the penalty: with w1 = w2 = 0 it is E.
        assert_eq!(o.j.to_bits(), o.e.to_bits());
        close(o.score(), o.j as f64 - o.penalty as f64, 1e-6, "score");
        o
    };
    // Together (10 m apart) at every even step: nothing missed.
    let together = eval(&[1, 0, 1, 0, 1, 0, 1, 0, 1]);
    assert_eq!(together.missed_rendezvous, 0);
    assert_eq!(together.penalty, 0.0);
    // 30 m apart at every even step: 4 missed.
    let far = eval(&[3, 2, 3, 2, 3, 2, 3, 2, 3]);
    assert_eq!(far.missed_rendezvous, 4);
    // Large enough that any plan meeting every rendezvous beats it: J <= POC total.
    assert!(far.penalty > m.poc_total());
    assert!(far.score() < together.score());
    // 20 m apart at every even step: also 4 missed, smaller shortfall, smaller penalty.
    let near = eval(&[2, 3, 2, 3, 2, 3, 2, 3, 2]);
    assert_eq!(near.missed_rendezvous, 4);
    assert!(near.penalty > m.poc_total());
    assert!(
        near.penalty < far.penalty,
        "penalty grows with the shortfall"
    );
    // Apart at steps 2 and 8 only: 1 2 3 2 1 0 1 2 3 vs uav0 -> s2: 0 vs 3, s8: 0 vs 3.
    let two = eval(&[1, 2, 3, 2, 1, 0, 1, 2, 3]);
    assert_eq!(two.missed_rendezvous, 2);
    assert!(two.penalty > 0.0 && two.penalty < far.penalty);
    // A rendezvous step with only one UAV left in the mission has no pair to check.
    let short = eval(&[3, 2]);
    assert_eq!(short.missed_rendezvous, 0);
    assert_eq!(short.penalty, 0.0);
}

#[test]
fn evaluating_twice_gives_identical_bits() {
    let p = plan(&MUG_PATHS);
    for r in [Reward::None, Reward::Csi, Reward::Vom, Reward::Both] {
        let m = mug(r);
        let mut ev = Evaluator::new();
        let a = ev.objective(&m, &p);
        let b = ev.objective(&m, &p);
        assert_eq!(a.j.to_bits(), b.j.to_bits());
        assert_eq!(a.e.to_bits(), b.e.to_bits());
        let (m1, s1, _) = run_metrics(&m, &p);
        let (m2, s2, _) = run_metrics(&m, &p);
        assert_eq!(m1.j.to_bits(), m2.j.to_bits());
        assert_eq!(m1.j.to_bits(), a.j.to_bits());
        for (x, y) in [
            (m1.e, m2.e),
            (m1.tpoc, m2.tpoc),
            (m1.ep, m2.ep),
            (m1.eart, m2.eart),
            (m1.etak, m2.etak),
            (m1.eik, m2.eik),
        ] {
            assert_eq!(x.to_bits(), y.to_bits());
        }
        for ((g1, a1), (g2, a2)) in s1.iter().zip(&s2) {
            assert_eq!(g1.to_bits(), g2.to_bits());
            for (x, y) in a1.iter().zip(a2) {
                assert_eq!(x.vom_etd.to_bits(), y.vom_etd.to_bits());
                assert_eq!(x.csi.to_bits(), y.csi.to_bits());
                assert_eq!(x.reward.to_bits(), y.reward.to_bits());
                assert_eq!(x.eak.to_bits(), y.eak.to_bits());
            }
        }
    }
    // Also for a mission with a mobile entity on the paper radio.
    let mut b = MissionBuilder::new(5, 4, 200.0);
    b.cooperation = UseCase::MobileEntity2.cooperation();
    b.uav().unwrap().uav().unwrap().mobile_entity().unwrap();
    let m = build(&b).unwrap();
    let p = plan(&[&[0, 6, 12, 18, 19, 14], &[15, 11, 7, 3, 4]]);
    let mut ev = Evaluator::new();
    let a = ev.objective(&m, &p);
    let c = ev.objective(&m, &p);
    assert_eq!(a.j.to_bits(), c.j.to_bits());
    let (mt, _, _) = run_metrics(&m, &p);
    assert_eq!(mt.j.to_bits(), a.j.to_bits());
}

#[test]
fn no_partner_no_cooperation_term() {
    // MUG, UAV0: 0 1 2 5 4 (L 5, tau 1.25), UAV1: 3 4 5 (L 3, tau 0.75). They are
    // 10 m apart (usable, csi 0.444444) at steps 0-2; at 3 and 4 UAV0 is alone:
    // CSI undefined (NaN) and C_0 = 0 (SPEC 6, resolved).
    // s0: C_0 = (1/(e^1.25 - 1) - 1) * 0.444444 = -0.598447 * 0.444444 = -0.265977,
    //     C_1 = (1/(e^0.75 - 1) - 1) * 0.444444 = -0.104750 * 0.444444 = -0.046553;
    // s1, s2: C_0 = ((2e - 1)/(e^1.25 - 1) - 1) * 0.444444 = 0.781508 * 0.444444 = 0.347337,
    //     C_1 = 1 * 0.444444 (delta 1 > tau 0.75).
    let mut b = tiny(0.63);
    b.cooperation = UseCase::Mug.cooperation();
    b.uav().unwrap().uav().unwrap();
    let m = build(&b).unwrap();
    let (mt, steps, _) = run_metrics(&m, &plan(&[&[0, 1, 2, 5, 4], &[3, 4, 5]]));
    let want = [
        (-0.2659773545523336, -0.04655328653042051),
        (0.34733658479385227, CSI_10),
        (0.34733658479385227, CSI_10),
    ];
    for (s, (c0, c1)) in want.iter().enumerate() {
        close(steps[s].1[0].reward, *c0, 1e-6, "C_0");
        close(steps[s].1[1].reward, *c1, 1e-6, "C_1");
    }
    for s in [3, 4] {
        assert_eq!(steps[s].1[0].reward, 0.0);
        assert!(steps[s].1[0].csi.is_nan() && steps[s].1[0].csi_etd.is_nan());
        assert!(!steps[s].1[1].active);
    }
    // J = 0.224239544 (model.py); EART = mean(5/3, 3/3) = 4/3.
    close(mt.j, 0.22423954358250828, 2e-6, "J");
    close(mt.e, 0.1555091145903611, 2e-6, "E");
    close(mt.eart, 4.0 / 3.0, 1e-6, "EART");
    assert_eq!(mt.lifetimes.as_slice(), &[5, 3]);
}

#[test]
fn eart_without_reports_is_the_lifetime() {
    // Two UAVs that never come within 12 m: EART = mean(L_i) = (4 + 3) / 2.
    let mut b = tiny(0.63);
    b.uav().unwrap().uav().unwrap();
    let m = build(&b).unwrap();
    let (mt, _, _) = run_metrics(&m, &plan(&[&[0, 1, 0, 1], &[8, 7, 8]]));
    assert_eq!(mt.etr, 0);
    close(mt.eart, 3.5, 1e-6, "EART");
    // Without exchanges each UAV knows only its own visits: EIK = 0 on every cell
    // visited by one UAV only: all of them here.
    close(mt.eik, 0.0, 1e-7, "EIK");
}

#[test]
fn static_entity_knowledge_metrics() {
    // The S-EE mission of role_based_loop_keeps_two_voms (model.py, case_see):
    // ETAK is the mean over all three agents, the entity included: (0.7077 * 2 + 0.4459) / 3.
    let p = plan(&[&[0, 1, 5, 4, 3, 0], &[6, 7, 8, 5, 2, 1]]);
    let (mt, _, _) = run_metrics(&see(false), &p);
    close(mt.etak, 0.6204333333333333, 1e-6, "ETAK");
    close(mt.eik, 0.44589999999999996, 1e-6, "EIK");
    close(mt.ep, 1.0, 1e-6, "EP");
    // Lifetimes and energy are per UAV only.
    assert_eq!(mt.lifetimes.as_slice(), &[6, 6]);
    assert_eq!(mt.energy_used.len(), 2);
}

#[test]
fn agent_altitudes() {
    // SPEC 3: UAV i at dz (i + 1) counting UAVs only; static entity at 0; mobile
    // entity at dz |NART|. dz = 2 m, agents: S-EE, UAV, UAV, M-EE (|NART| = 4).
    let mut b = MissionBuilder::new(4, 4, 10.0);
    b.static_entity(1, 1).unwrap();
    b.uav().unwrap().uav().unwrap().mobile_entity().unwrap();
    let m = build(&b).unwrap();
    let alt: Vec<f32> = (0..4).map(|i| m.altitude_m(i)).collect();
    assert_eq!(alt, [0.0, 2.0, 4.0, 8.0]);
    let a = m.agents();
    assert!(a[1].explorer && a[2].explorer && !a[0].explorer && !a[3].explorer);
    assert_eq!((a[1].uav, a[2].uav), (0, 1));
}
