//! The session from Rust, without the C boundary: its stages, its refusals
//! and what its results are, against values worked out by hand or by a
//! direct core call made apart from the session.

use super::*;
use crate::config::{default_mission, NART_USE_CASE_MUG};
use nartplan_core::evaluate;

/// Runs `f` on a thread with a stack large enough for a session by value
/// (about 2 MiB at the default capacity) and the core's evaluator.
fn on_big_stack(f: impl FnOnce() + Send + 'static) {
    std::thread::Builder::new()
        .stack_size(64 << 20)
        .spawn(f)
        .expect("spawn")
        .join()
        .expect("the test thread panicked");
}

/// A 3 x 3 grid of 200 m cells, uniform POC totalling 0.648, Baseline A.
fn cfg3() -> nart_mission_config {
    let mut c = default_mission();
    c.width = 3;
    c.height = 3;
    c
}

fn session(cfg: &nart_mission_config) -> Box<Session> {
    Box::new(Session::new(cfg))
}

/// The 3 x 3 mission of [`cfg3`] with one UAV starting at (0, 0), built by
/// the core directly (not through a session).
fn direct_mission() -> Mission {
    let mut b = MissionBuilder::new(3, 3, 200.0);
    b.poc = PocSource::Uniform { total: 0.648 };
    b.uav_at(0, 0).expect("room for a UAV");
    b.build().expect("a valid mission")
}

#[test]
fn calls_out_of_stage_change_nothing() {
    on_big_stack(|| {
        let mut s = session(&cfg3());
        let need_mission = Err(SessionError::WrongState(Need::Mission));
        let need_plan = SessionError::WrongState(Need::Plan);
        assert_eq!(s.stage(), Stage::Configuring);
        assert_eq!(s.set_plan(&[0], &[1]), need_mission);
        assert_eq!(s.mission().err(), need_mission.err());
        assert_eq!(s.objective(), Err(need_plan));
        assert_eq!(s.metrics().err(), Some(need_plan));
        assert_eq!(s.path(0).err(), Some(need_plan));
        assert_eq!(s.knowledge_at(0), Err(need_plan));
        assert_eq!(
            s.encode_mission(Form::Full, &mut []).err(),
            need_mission.err()
        );
        let mut never = |_: Progress| -> bool { panic!("no planning without a mission") };
        let pc = PlannerConfig::default();
        assert_eq!(s.plan(&pc, &mut never).err(), need_mission.err());
        assert_eq!(s.stage(), Stage::Configuring);

        // Built: a mission, still no plan.
        s.add_agent(AgentKind::Uav, Some((0, 0))).unwrap();
        s.build().unwrap();
        assert_eq!(s.stage(), Stage::Built);
        assert_eq!(s.objective(), Err(need_plan));
        assert_eq!(s.encode_plan(&mut []).err(), Some(need_plan));
        assert_eq!(s.mission().map(Mission::n_uavs), Ok(1));
        // Any setter, even a refused one, sends it back to configuring.
        assert!(s.set_poc_uniform(2.0).is_err());
        assert_eq!(s.stage(), Stage::Configuring);
        assert_eq!(s.mission().err(), need_mission.err());
    });
}

#[test]
fn setters_and_build_name_the_bad_input() {
    on_big_stack(|| {
        let mut s = session(&cfg3());
        // No UAV.
        assert_eq!(
            s.build(),
            Err(SessionError::Core(Input::Mission, Error::NoUav))
        );
        // A cell off the 3 x 3 grid.
        assert_eq!(
            s.add_agent(AgentKind::Uav, Some((3, 0))),
            Err(SessionError::Core(
                Input::Mission,
                Error::CellOffGrid {
                    x: 3,
                    y: 0,
                    width: 3,
                    height: 3
                }
            ))
        );
        assert_eq!(
            s.add_agent(AgentKind::StaticEntity, None),
            Err(SessionError::Refused(Refusal::StaticEntityWithoutCell))
        );
        assert_eq!(
            s.add_agent(AgentKind::MobileEntity, Some((1, 1))),
            Err(SessionError::Refused(Refusal::MobileEntityWithCell))
        );
        // Tables of 9 values, no other length.
        assert_eq!(
            s.set_valid_mask(&[1; 8]),
            Err(SessionError::Core(
                Input::Mission,
                Error::CellCountMismatch {
                    expected: 9,
                    got: 8
                }
            ))
        );
        let mut poc = [0.1f32; 9];
        poc[4] = f32::NAN;
        // NaN is not equal to itself: the variant and the cell.
        assert!(matches!(
            s.set_poc_map(&poc, None),
            Err(SessionError::Core(
                Input::Mission,
                Error::InvalidPoc { x: 1, y: 1, .. }
            ))
        ));
        assert!(matches!(
            s.set_poc_uniform(1.5),
            Err(SessionError::Core(Input::Mission, Error::OutOfRange { .. }))
        ));
        assert!(matches!(
            s.set_weights(f32::NAN, 0.0),
            Err(SessionError::Core(Input::Mission, Error::OutOfRange { .. }))
        ));
        let g = Gaussian {
            x: 1.0,
            y: 1.0,
            sigma: 1.0,
            weight: 1.0,
        };
        assert_eq!(
            s.set_poc_gaussians(&[g; NART_MAX_GAUSSIANS + 1], 0.5),
            Err(SessionError::Refused(Refusal::TooManyComponents(
                NART_MAX_GAUSSIANS + 1
            )))
        );
        // Nine cells, the middle one masked out: a start there builds no mission.
        let mut mask = [1u8; 9];
        mask[4] = 0;
        s.set_valid_mask(&mask).unwrap();
        s.add_agent(AgentKind::Uav, Some((1, 1))).unwrap();
        assert_eq!(
            s.build(),
            Err(SessionError::Core(
                Input::Mission,
                Error::CellNotValid { x: 1, y: 1 }
            ))
        );
        assert_eq!(s.stage(), Stage::Configuring);
    });
}

#[test]
fn a_plan_given_by_hand_has_the_cores_metrics() {
    on_big_stack(|| {
        let mut s = session(&cfg3());
        s.add_agent(AgentKind::Uav, Some((0, 0))).unwrap();
        s.build().unwrap();
        // Along the first row: cells 0, 1, 2.
        s.set_plan(&[0, 1, 2], &[3]).unwrap();
        assert_eq!(s.stage(), Stage::Planned);
        assert_eq!(s.path(0), Ok(&[0u16, 1, 2][..]));
        assert_eq!(
            s.path(1).err(),
            Some(SessionError::Refused(Refusal::NoSuchUav {
                uav: 1,
                n_uavs: 1
            }))
        );

        // By hand: 3 of the 9 valid cells seen once, each holding 0.648 / 9
        // = 0.072 found with probability 0.63: TPOC = 3 * 0.072 * 0.63 =
        // 13.608 %; EP = 3 / 9; the UAV lives 3 steps.
        let m = s.metrics().unwrap();
        assert!((m.tpoc - 13.608).abs() < 1e-3, "TPOC {}", m.tpoc);
        assert!((m.ep - 1.0 / 3.0).abs() < 1e-6, "EP {}", m.ep);
        assert_eq!(&m.lifetimes[..], &[3]);

        // The same plan evaluated by the core on a mission it built itself.
        let direct = direct_mission();
        let mut plan = Plan::new();
        plan.push_path(&[0, 1, 2]).unwrap();
        let mut k = Box::new(Knowledge::new());
        let want = evaluate::metrics(&direct, &plan, &mut k, &mut |_| {}).unwrap();
        assert_eq!(m.j, want.j);
        assert_eq!(m.e, want.e);
        assert_eq!(m.energy_used, want.energy_used);
        let o = s.objective().unwrap();
        assert_eq!((o.j, o.e, o.penalty), (want.j, want.e, want.penalty));

        // A plan that does not fit is refused and the current one stays.
        assert_eq!(
            s.set_plan(&[0, 8], &[2]),
            Err(SessionError::Core(
                Input::Plan,
                Error::NotAdjacent { uav: 0, step: 1 }
            ))
        );
        assert_eq!(s.path(0), Ok(&[0u16, 1, 2][..]));
        assert_eq!(s.objective().unwrap().j, want.j);
        // Lengths that do not add up to the cells given.
        assert!(matches!(
            s.set_plan(&[0, 1, 2], &[2]),
            Err(SessionError::Core(
                Input::Plan,
                Error::CellCountMismatch { .. }
            ))
        ));
        assert_eq!(s.stage(), Stage::Planned);
    });
}

#[test]
fn messages_carry_the_mission_the_plan_and_the_knowledge() {
    on_big_stack(|| {
        let mut c = cfg3();
        c.cooperation.use_case = NART_USE_CASE_MUG;
        let mut a = session(&c);
        a.add_agent(AgentKind::Uav, Some((0, 0))).unwrap();
        a.add_agent(AgentKind::Uav, Some((2, 2))).unwrap();
        a.build().unwrap();
        a.set_plan(&[0, 1, 2, 8, 7, 6], &[3, 3]).unwrap();

        let mut msg = [0u8; wire::MAX_MESSAGE_BYTES];
        let n = a.encode_mission(Form::Full, &mut msg).unwrap();
        // Into no room: the needed length, nothing written.
        assert_eq!(
            a.encode_mission(Form::Full, &mut []),
            Err(SessionError::Wire(
                Content::Capture,
                WireError::BufferTooSmall { needed: n }
            ))
        );
        let mut b = session(&cfg3());
        b.load_mission(&msg[..n]).unwrap();
        assert_eq!(b.stage(), Stage::Built);
        let (ma, mb) = (a.mission().unwrap(), b.mission().unwrap());
        assert_eq!(mb.identity(), ma.identity());
        assert_eq!(mb.n_uavs(), 2);
        // The use case comes back from the settings the message carries.
        assert_eq!(b.use_case(), Ok(Some(UseCase::Mug)));

        let n = a.encode_plan(&mut msg).unwrap();
        b.load_plan(&msg[..n]).unwrap();
        assert_eq!(b.path(1), Ok(&[8u16, 7, 6][..]));
        assert_eq!(b.objective(), a.objective());

        // A damaged message changes nothing.
        let last = n - 1;
        msg[last] ^= 1;
        assert!(matches!(
            b.load_plan(&msg[..n]),
            Err(SessionError::Wire(Content::Plan, WireError::BadCrc { .. }))
        ));
        assert_eq!(b.path(1), Ok(&[8u16, 7, 6][..]));

        // Agent 1's knowledge at the end of the plan, merged into b's agent 0.
        a.metrics().unwrap();
        a.capture(1, 2, 2, 2).unwrap();
        let n = a.encode_snapshot(&mut msg).unwrap();
        assert_eq!(
            b.merge_knowledge(2, &msg[..n]),
            Err(SessionError::Core(
                Input::Mission,
                Error::NoSuchAgent {
                    agent: 2,
                    agents: 2
                }
            ))
        );
        b.knowledge.clear();
        b.merge_knowledge(0, &msg[..n]).unwrap();
        // Agent 1 saw its own path once: cells 8, 7, 6.
        for c in [8usize, 7, 6] {
            assert_eq!(b.knowledge.hc[0][1][c], 1, "cell {c}");
        }
        assert_eq!(b.knowledge.hc[0][1][0], 0);
    });
}

#[test]
fn replan_keeps_the_flown_part() {
    on_big_stack(|| {
        let mut c = default_mission();
        c.width = 4;
        c.height = 4;
        let mut s = session(&c);
        s.add_agent(AgentKind::Uav, Some((0, 0))).unwrap();
        s.build().unwrap();
        s.set_plan(&[0, 1, 2, 3, 7], &[5]).unwrap();

        let mut st = [UavState {
            cell: 0,
            heading: None,
            energy: 0.0,
            flying: false,
        }];
        let mut lx = [LastExchange { etd: 0, relay: 0 }];
        let mut visits = [9u16; 16];
        assert_eq!(
            s.all_meet(2, &mut st, &mut lx, &mut visits[..15]),
            Err(SessionError::Refused(Refusal::CountMismatch {
                name: "n_visits",
                got: 15,
                expected: 16
            }))
        );
        assert_eq!(visits[0], 9); // nothing written
        s.all_meet(2, &mut st, &mut lx, &mut visits).unwrap();
        // At step 2 the UAV is on cell 2, heading +x (index 0), flying.
        assert_eq!(
            (st[0].cell, st[0].heading, st[0].flying),
            (2, Some(0), true)
        );
        assert_eq!((lx[0].etd, lx[0].relay), (2, 2));
        let mut want = [0u16; 16];
        want[..3].fill(1);
        assert_eq!(visits, want);
        assert_eq!(s.uav_state_at(0, 2), Ok(st[0]));

        let mut scratch = Box::new(ReplanScratch::new());
        let pc = PlannerConfig {
            chains: 2,
            budget: Some(2000),
            seed: 1,
            ..PlannerConfig::default()
        };
        let o = s
            .replan(
                &mut scratch,
                2,
                &st,
                &lx,
                Known::Counts(&visits),
                None,
                &pc,
                &mut |_| true,
            )
            .unwrap();
        let path = s.path(0).unwrap();
        assert_eq!(&path[..3], &[0, 1, 2]);
        assert!(o.replanned.j - o.replanned.penalty >= o.current.j - o.current.penalty);
        // The session's objective is the whole new plan's (core, directly).
        let mut plan = Plan::new();
        plan.push_path(path).unwrap();
        let mut k = Box::new(Knowledge::new());
        let want = evaluate::metrics(&s.mission, &plan, &mut k, &mut |_| {}).unwrap();
        assert_eq!(s.objective().unwrap().j, want.j);

        // A state that is not the plan's at s0 is refused, the plan kept.
        let before: std::vec::Vec<u16> = path.to_vec();
        let wrong = [UavState { cell: 5, ..st[0] }];
        assert!(matches!(
            s.replan(
                &mut scratch,
                2,
                &wrong,
                &lx,
                Known::Nothing,
                None,
                &pc,
                &mut |_| true
            ),
            Err(SessionError::Core(Input::Rendezvous, _))
        ));
        assert_eq!(s.path(0).unwrap(), &before[..]);
    });
}

#[test]
fn a_poisoned_session_stays_poisoned() {
    on_big_stack(|| {
        let mut s = session(&cfg3());
        s.poison();
        s.clear_agents();
        assert_eq!(s.stage(), Stage::Poisoned);
    });
}

#[test]
fn headings_round_to_the_nearest_direction() {
    // 0 = +x, counter-clockwise in steps of 45 degrees.
    let cases = [
        (0.0, 0),
        (45.0, 1),
        (90.0, 2),
        (135.0, 3),
        (180.0, 4),
        (225.0, 5),
        (270.0, 6),
        (315.0, 7),
        (360.0, 0),
        (-90.0, 6),
        (22.4, 0),
        (22.5, 1),
        (337.6, 0),
        (719.0, 0),
    ];
    for (deg, want) in cases {
        assert_eq!(heading_index(deg), Some(want), "{deg} degrees");
    }
    assert_eq!(heading_index(f32::INFINITY), None);
    assert_eq!(heading_index(f32::NAN), None);
}

#[test]
fn texts_name_the_function_and_the_value() {
    let text = |e: SessionError, function: &str| {
        std::format!(
            "{}",
            Describe {
                error: &e,
                function
            }
        )
    };
    assert_eq!(
        text(SessionError::WrongState(Need::Mission), "nart_plan"),
        "nart_plan needs a mission: call nart_planner_build or nart_planner_load_mission first"
    );
    assert_eq!(
        text(SessionError::WrongState(Need::Plan), "nart_evaluate"),
        "nart_evaluate needs a plan: call nart_plan or nart_set_plan first"
    );
    // Numbers in the core's 6-digit form.
    assert_eq!(
        text(
            SessionError::Refused(Refusal::InfiniteHeading(f32::NEG_INFINITY)),
            "nart_uav_state_from_cell"
        ),
        "nart_uav_state_from_cell: heading_deg = -inf is infinite (NaN: no heading)"
    );
    assert_eq!(
        text(SessionError::Refused(Refusal::BaseAltitude(2.5e5)), "f"),
        "base_alt_m = 250000 m is outside -100000..100000"
    );
    assert_eq!(
        text(
            SessionError::Refused(Refusal::CountMismatch {
                name: "n_states",
                got: 1,
                expected: 2
            }),
            "nart_planner_rendezvous_all_meet"
        ),
        "nart_planner_rendezvous_all_meet: n_states = 1, the mission needs 2"
    );
    // A core error: the core's own text, as it is.
    let e = Error::NoUav;
    assert_eq!(
        text(SessionError::Core(Input::Mission, e), "nart_planner_build"),
        std::format!("{e}")
    );
}
