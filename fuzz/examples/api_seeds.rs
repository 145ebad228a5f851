//! Writes the seed corpora of the `flight` and `geo` fuzz targets
//! (`fuzz/corpus/flight/`, `fuzz/corpus/geo/`): a few operation sequences
//! written by name, encoded as the bytes `arbitrary` reads them from, each
//! checked by decoding it back.
//!
//!     cd fuzz && cargo +nightly run --example api_seeds -- corpus

use arbitrary::{Arbitrary, Unstructured};
use nartplan_fuzz::flight::{
    Encode, Input, Len, Members, Msg, Mutation, Op, Planner, Ptr, Replan, Step, Who,
};
use nartplan_fuzz::geo::{self, Val};
use std::path::Path;

fn main() {
    let dir = std::env::args().nth(1).unwrap_or_else(|| "corpus".into());
    let dir = Path::new(&dir);
    flight(&dir.join("flight"));
    geo(&dir.join("geo"));
}

fn write(dir: &Path, name: &str, bytes: &[u8], what: &str) {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join(name), bytes).unwrap();
    println!("{}/{name}: {} bytes, {what}", dir.display(), bytes.len());
}

fn geo(dir: &Path) {
    use geo::Op::*;
    let frame = SetFrame {
        lat: Val::Raw(38.7369),
        lon: Val::Raw(-9.1427),
        rotation: Val::Raw(30.0),
        home: Val::Raw(95.5),
    };
    let path = |items, cap| Path {
        items,
        uav: 1,
        base: Val::Raw(50.0),
        cap,
        out: Ptr::Valid,
        needed: Ptr::Valid,
    };
    let seeds: Vec<(&str, Vec<geo::Op>)> = vec![
        // A frame, the build, the plan, its waypoints and items; the mission
        // through its message and the frame read back.
        (
            "frame-waypoints",
            vec![
                frame,
                Build,
                Plan {
                    budget: 200,
                    seed: 1,
                },
                GetFrame(Ptr::Valid),
                path(false, Len::Exact),
                path(true, Len::Exact),
                Reload(true),
                GetFrame(Ptr::Valid),
                path(true, Len::Small(3)),
            ],
        ),
        // Values at and past the limits, NaN, infinities; bad buffers.
        (
            "limits",
            vec![
                SetFrame {
                    lat: Val::Limit(true),
                    lon: Val::Limit(false),
                    rotation: Val::Limit(true),
                    home: Val::Limit(false),
                },
                SetFrame {
                    lat: Val::Past(false),
                    lon: Val::Zero,
                    rotation: Val::Zero,
                    home: Val::Zero,
                },
                SetFrame {
                    lat: Val::Zero,
                    lon: Val::Nan,
                    rotation: Val::Inf(true),
                    home: Val::Past(true),
                },
                Build,
                Plan {
                    budget: 50,
                    seed: 2,
                },
                Path {
                    items: false,
                    uav: 0,
                    base: Val::Nan,
                    cap: Len::Exact,
                    out: Ptr::Valid,
                    needed: Ptr::Valid,
                },
                Path {
                    items: true,
                    uav: 0,
                    base: Val::Limit(true),
                    cap: Len::Huge,
                    out: Ptr::Misaligned,
                    needed: Ptr::Valid,
                },
                GetFrame(Ptr::Misaligned),
                ClearFrame,
                Build,
                GetFrame(Ptr::Valid),
                BadPlanner(3),
            ],
        ),
        // The pure helpers.
        (
            "helpers",
            vec![
                Default {
                    which: 0,
                    out: Ptr::Valid,
                },
                Default {
                    which: 3,
                    out: Ptr::Null,
                },
                ForBudget {
                    budget: 2_000_000,
                    out: Ptr::Valid,
                },
                Profile {
                    name: 4,
                    out: Ptr::Valid,
                },
                Profile {
                    name: 6,
                    out: Ptr::Valid,
                },
                StatusStr(119),
                StatusStr(-1),
                Constants,
                Reinit {
                    width: 23,
                    height: 0,
                    cell_m: 5000.0,
                    uavs: 2,
                },
            ],
        ),
    ];
    for (name, ops) in seeds {
        let mut bytes = Vec::new();
        geo::encode_ops(&ops, &mut bytes);
        let back = Vec::<geo::Op>::arbitrary_take_rest(Unstructured::new(&bytes)).expect("decodes");
        assert_eq!(
            format!("{back:?}"),
            format!("{ops:?}"),
            "{name}: the bytes decode to another input"
        );
        write(dir, name, &bytes, &format!("{} operations", ops.len()));
    }
}

fn flight(dir: &Path) {
    let replan = Some(Replan {
        budget: 200,
        chains: 1,
        alpha: None,
        t_init: None,
    });
    let me = |slot: u8| Who::Slot(slot);
    let know = |slot: u8| Op::Knowledge {
        who: me(slot),
        cap: Len::Exact,
        buf: Ptr::Valid,
        written: Ptr::Valid,
    };
    let delta = |slot: u8, peer: u8| Op::Delta {
        who: me(slot),
        peers: [
            Msg::Knowledge {
                from: peer,
                m: Mutation::None,
            },
            Msg::Empty,
            Msg::Empty,
        ],
        n: 1,
        count: None,
        lens: Ptr::Valid,
        cap: Len::Exact,
        buf: Ptr::Valid,
        written: Ptr::Valid,
    };
    let meet = |slot: u8, msgs: [Msg; 4], n: u8, replan: Option<Replan>| Op::Meet {
        who: me(slot),
        planner: Planner::Main,
        step: Step::Due,
        members: Members::All,
        msgs,
        n,
        count: None,
        lens: Ptr::Valid,
        replan,
        out: Ptr::Valid,
    };
    let k = |from: u8, m: Mutation| Msg::Knowledge { from, m };
    let d = |from: u8, m: Mutation| Msg::Delta { from, m };
    let seeds: Vec<(&str, Input)> = vec![
        // Two UAVs fly, meet in full and agree, fly on and meet again.
        (
            "genuine-meetings",
            Input {
                three: false,
                seed: 1,
                ops: vec![
                    Op::Advance(7),
                    Op::MeetAll {
                        members: 0b11,
                        replan,
                        order: 0,
                    },
                    Op::Advance(5),
                    Op::MeetAll {
                        members: 0b11,
                        replan,
                        order: 1,
                    },
                    Op::Digest {
                        who: me(1),
                        out: Ptr::Valid,
                    },
                ],
            },
        ),
        // Three UAVs: two meet and replan; the third adopts their paths
        // later from a delta, then messages are damaged in every way.
        (
            "mutated-messages",
            Input {
                three: true,
                seed: 2,
                ops: vec![
                    Op::Advance(4),
                    Op::MeetAll {
                        members: 0b011,
                        replan,
                        order: 0,
                    },
                    Op::Advance(3),
                    know(2),
                    know(0),
                    delta(0, 2),
                    meet(
                        2,
                        [
                            k(0, Mutation::None),
                            d(0, Mutation::None),
                            Msg::Empty,
                            Msg::Empty,
                        ],
                        2,
                        None,
                    ),
                    meet(
                        1,
                        [
                            k(0, Mutation::Flip { at: 20, xor: 4 }),
                            d(0, Mutation::Cut(3)),
                            k(2, Mutation::Reseal { at: 9, xor: 1 }),
                            d(0, Mutation::Stale(0)),
                        ],
                        4,
                        replan,
                    ),
                    meet(
                        1,
                        [
                            Msg::OtherKnowledge,
                            Msg::PlannerKnowledge(1),
                            Msg::PlanMessage,
                            Msg::Sealed {
                                kind: 5,
                                version: 1,
                                payload: [0; 12],
                            },
                        ],
                        4,
                        None,
                    ),
                    Op::Kind(d(0, Mutation::None)),
                ],
            },
        ),
        // Misuse: bad handles, ended flights, other planners, bad lengths.
        (
            "misuse",
            Input {
                three: false,
                seed: 3,
                ops: vec![
                    Op::Observe {
                        who: me(0),
                        step: Step::Late,
                    },
                    Op::Observe {
                        who: Who::Zeroed,
                        step: Step::Due,
                    },
                    Op::Deinit(me(1)),
                    Op::Observe {
                        who: me(1),
                        step: Step::Due,
                    },
                    Op::Init {
                        slot: 1,
                        mem: Ptr::Misaligned,
                        len: Len::Exact,
                        planner: Planner::Main,
                        uav: 1,
                        out: Ptr::Valid,
                    },
                    Op::Init {
                        slot: 1,
                        mem: Ptr::Valid,
                        len: Len::Small(100),
                        planner: Planner::Alt,
                        uav: 5,
                        out: Ptr::Valid,
                    },
                    Op::AltBuild { drop: false },
                    Op::Advance(0),
                    Op::Meet {
                        who: me(0),
                        planner: Planner::Alt,
                        step: Step::Due,
                        members: Members::Me,
                        msgs: [Msg::TooLong, Msg::Null, Msg::Empty, Msg::Empty],
                        n: 2,
                        count: Some(Len::Huge),
                        lens: Ptr::Misaligned,
                        replan: Some(Replan {
                            budget: 10,
                            chains: 7,
                            alpha: Some(f32::NAN),
                            t_init: Some(f32::INFINITY),
                        }),
                        out: Ptr::Null,
                    },
                    Op::MainWeights {
                        restore: false,
                        build: true,
                    },
                    meet(0, [Msg::Empty; 4], 0, replan),
                    Op::PathCells {
                        who: me(0),
                        uav: 1,
                        cap: Len::Small(3),
                        buf: Ptr::Valid,
                        len: Ptr::Valid,
                    },
                    Op::LastError {
                        who: me(0),
                        cap: 5,
                        buf: Ptr::Valid,
                    },
                    Op::Busy(0),
                ],
            },
        ),
    ];
    for (name, input) in seeds {
        let mut bytes = Vec::new();
        input.encode(&mut bytes);
        let back = Input::arbitrary_take_rest(Unstructured::new(&bytes)).expect("decodes");
        assert_eq!(
            format!("{back:?}"),
            format!("{input:?}"),
            "{name}: the bytes decode to another input"
        );
        write(
            dir,
            name,
            &bytes,
            &format!("{} operations", input.ops.len()),
        );
    }
}
