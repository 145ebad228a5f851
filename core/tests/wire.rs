//! Message encodings (core/src/wire/): round trips, the compact form's error
//! bound, the knowledge merge through messages, and hand-made bad messages
//! with the exact error each gets.
//!
//! The bad messages are written byte by byte from the format (core/src/wire/mod.rs module
//! docs): envelope = `"NART"`, version, kind, u32 LE length, postcard
//! payload, CRC-32 LE. postcard writes integers as LEB128 varints, `f32` as
//! 4 bytes LE, `bool` as one byte 0/1, `Option` as a tag byte 0/1, enum
//! variants as varint indices, sequences as a varint count then the items.

mod common;

use common::{build, knowledge};
use nartplan_core::geo::{GeoError, GeoFrame};
use nartplan_core::poc::ENV_B_COMPONENTS;
use nartplan_core::revision::{PathDelta, Revisions};
use nartplan_core::wire::{self, Form, Kind, KnowledgeSnapshot, WireError};
use nartplan_core::{
    AgentKind, Error, Item, Knowledge, LinkMode, Mission, MissionBuilder, Param, Plan, PocSource,
    UseCase, MAX_AGENTS, MAX_CELLS, MAX_STEPS,
};
use proptest::prelude::*;

// ---------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------

/// The paper's environment A: 16 x 16 cells of 200 m, uniform POC 0.648, 3 UAVs, MUG.
fn env_a() -> Box<Mission> {
    let mut b = MissionBuilder::new(16, 16, 200.0);
    b.cooperation = UseCase::Mug.cooperation();
    b.uav().unwrap().uav().unwrap().uav().unwrap();
    build(&b).unwrap()
}

/// Environment B's clustered map on a grid with a no-fly block, a static and a
/// mobile entity, an explicit AoI, a fixed UAV start, distance-only links and M-EE2.
fn rich() -> Box<Mission> {
    let mut valid = [true; 256];
    for y in 7..9 {
        for x in 7..9 {
            valid[y * 16 + x] = false;
        }
    }
    let mut b = MissionBuilder::new(16, 16, 150.0);
    b.valid = Some(&valid);
    b.poc = PocSource::Mixture {
        components: &ENV_B_COMPONENTS,
        total: 0.648,
    };
    b.pod = 0.7;
    b.altitude_step_m = 3.5;
    b.energy.budget = 1500.0;
    b.cooperation = UseCase::MobileEntity2.cooperation();
    b.radio = common::distance_radio(250.0);
    b.radio.reference_loss_db = 40.0;
    b.uav_at(3, 4).unwrap().uav().unwrap();
    b.static_entity(8, 2).unwrap().mobile_entity().unwrap();
    for (x, y) in [(0, 0), (15, 0), (15, 15), (2, 15)] {
        b.aoi_vertex(x, y).unwrap();
    }
    build(&b).unwrap()
}

/// `m` with the geographic frame `frame` (rebuilt through the builder from
/// its exact message, which carries everything else).
fn with_frame(m: &Mission, frame: GeoFrame) -> Box<Mission> {
    let mut msg = encode_mission(m, Form::Full);
    // The frame comes before the payload's last field, the sender's identity
    // (8 bytes): `None` (0) becomes `Some`.
    let n = msg.len() - wire::CRC_BYTES;
    let identity = msg[n - 8..n].to_vec();
    assert_eq!(
        msg[n - 9],
        0,
        "a frameless mission has None before its identity"
    );
    msg.truncate(n - 9);
    msg.push(1);
    for v in [
        frame.origin_lat_deg,
        frame.origin_lon_deg,
        frame.rotation_deg,
        frame.home_alt_m,
    ] {
        msg.extend_from_slice(&v.to_bits().to_le_bytes());
    }
    msg.extend_from_slice(&identity);
    let len = (msg.len() - wire::HEADER_BYTES) as u32;
    msg[6..10].copy_from_slice(&len.to_le_bytes());
    msg.extend_from_slice(&[0; 4]);
    reseal(&mut msg);
    // The decoded mission takes the identity the message carries (the
    // frameless one's): carry its own content's instead, as a sender would.
    let own = wire::mission_identity(&decode_mission(&msg).unwrap());
    let at = msg.len() - wire::CRC_BYTES - 8;
    msg[at..at + 8].copy_from_slice(&own.to_le_bytes());
    reseal(&mut msg);
    decode_mission(&msg).unwrap()
}

fn bits(v: f32) -> u32 {
    v.to_bits()
}

/// Two missions are the same, bit for bit, in everything a mission message carries
/// and everything derived from it.
#[track_caller]
fn assert_same(a: &Mission, b: &Mission) {
    let (ga, gb) = (a.grid(), b.grid());
    assert_eq!((ga.width(), ga.height()), (gb.width(), gb.height()));
    assert_eq!(bits(ga.cell_m()), bits(gb.cell_m()));
    assert_eq!(ga.valid_mask(), gb.valid_mask());
    let pa: Vec<u32> = a.poc_map().iter().map(|&v| bits(v)).collect();
    let pb: Vec<u32> = b.poc_map().iter().map(|&v| bits(v)).collect();
    assert_eq!(pa, pb, "POC maps differ");
    assert_eq!(bits(a.poc_total()), bits(b.poc_total()));
    assert_eq!(bits(a.sensor().pod()), bits(b.sensor().pod()));
    assert_eq!(bits(a.altitude_step_m()), bits(b.altitude_step_m()));
    assert_eq!(a.energy(), b.energy());
    // Debug prints every field; NaN (reference_loss_db) prints equal.
    assert_eq!(
        format!("{:?}", a.link().params()),
        format!("{:?}", b.link().params())
    );
    assert_eq!(
        bits(a.link().params().reference_loss_db),
        bits(b.link().params().reference_loss_db)
    );
    assert_eq!(a.cooperation(), b.cooperation());
    assert_eq!(a.agents(), b.agents());
    assert_eq!(a.aoi(), b.aoi());
    assert_eq!(a.route(), b.route());
    assert_eq!(a.rendezvous_steps(), b.rendezvous_steps());
}

fn encode_mission(m: &Mission, form: Form) -> Vec<u8> {
    let mut buf = vec![0u8; wire::MISSION_MAX_BYTES];
    let n = wire::encode_mission(m, form, &mut buf).unwrap();
    buf.truncate(n);
    buf
}

fn decode_mission(bytes: &[u8]) -> Result<Box<Mission>, WireError> {
    let mut m = Box::new(Mission::new());
    wire::decode_mission(bytes, &mut m)?;
    Ok(m)
}

/// A mission identity for messages whose mission does not matter.
const ID: u64 = 0x0123_4567_89ab_cdef;

/// A whole message of `kind` around `payload` (the kind's format version),
/// with a correct CRC.
fn message(kind: u8, payload: &[u8]) -> Vec<u8> {
    let mut v = b"NART".to_vec();
    v.push(Kind::from_u8(kind).map_or(wire::VERSION, |k| k.version()));
    v.push(kind);
    v.extend_from_slice(&(payload.len() as u32).to_le_bytes());
    v.extend_from_slice(payload);
    let crc = wire::crc32(&v);
    v.extend_from_slice(&crc.to_le_bytes());
    v
}

/// The payload of a message.
fn payload(msg: &[u8]) -> &[u8] {
    &msg[wire::HEADER_BYTES..msg.len() - wire::CRC_BYTES]
}

/// Recomputes the CRC of a message whose bytes were edited.
fn reseal(msg: &mut [u8]) {
    let n = msg.len() - 4;
    let crc = wire::crc32(&msg[..n]);
    msg[n..].copy_from_slice(&crc.to_le_bytes());
}

/// 3 boustrophedon paths of 86 cells (85 straight moves, 10 quarter turns:
/// 85 * 23.28 + 10 * 90 * 0.0173 = 1994.37 <= 2000) starting on rows 0, 5, 10.
fn plan_86() -> Plan {
    let mut plan = Plan::new();
    for row0 in [0u16, 5, 10] {
        let mut cells = Vec::new();
        let mut y = row0;
        while cells.len() < 86 {
            let row: Vec<u16> = (0..16).map(|x| y * 16 + x).collect();
            if (y - row0) % 2 == 0 {
                cells.extend(row);
            } else {
                cells.extend(row.into_iter().rev());
            }
            y += 1;
        }
        cells.truncate(86);
        plan.push_path(&cells).unwrap();
    }
    plan
}

/// A plan message on a `w x h` grid for the mission of identity [`ID`].
fn encode_plan(p: &Plan, w: u16, h: u16) -> Vec<u8> {
    let mut buf = vec![0u8; wire::PLAN_MAX_BYTES];
    let msg = wire::PlanMessage {
        mission: ID,
        width: w,
        height: h,
        plan: p.clone(),
    };
    let n = wire::encode_plan_message(&msg, &mut buf).unwrap();
    buf.truncate(n);
    buf
}

/// A plan message for mission `m`.
fn encode_plan_for(p: &Plan, m: &Mission) -> Vec<u8> {
    let mut buf = vec![0u8; wire::PLAN_MAX_BYTES];
    let n = wire::encode_plan(p, m, &mut buf).unwrap();
    buf.truncate(n);
    buf
}

/// A knowledge table of `n` agents over `cells` cells with a deterministic pattern.
fn pattern_knowledge(n: usize, cells: usize) -> Box<Knowledge> {
    let mut k = knowledge();
    for i in 0..n {
        for nn in 0..n {
            for c in 0..cells {
                k.hc[i][nn][c] = ((i * 7 + nn * 3 + c) % 5) as u8;
            }
        }
    }
    k
}

fn encode_knowledge(s: &KnowledgeSnapshot) -> Vec<u8> {
    let mut buf = vec![0u8; wire::KNOWLEDGE_MAX_BYTES];
    let n = wire::encode_knowledge(s, &mut buf).unwrap();
    buf.truncate(n);
    buf
}

fn decode_knowledge(bytes: &[u8]) -> Result<Box<KnowledgeSnapshot>, WireError> {
    let mut s = Box::new(KnowledgeSnapshot::new());
    wire::decode_knowledge(bytes, &mut s)?;
    Ok(s)
}

// ---------------------------------------------------------------------------
// Envelope and round trips
// ---------------------------------------------------------------------------

#[test]
fn crc32_check_value() {
    // The catalogued check value of CRC-32/ISO-HDLC (zlib's crc32).
    assert_eq!(wire::crc32(b"123456789"), 0xCBF4_3926);
    assert_eq!(wire::crc32(b""), 0);
}

/// CRC-32 bit by bit from its definition (reflected, polynomial
/// 0xEDB88320, register and result inverted): no table.
fn crc32_bitwise(bytes: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in bytes {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 != 0 {
                (c >> 1) ^ 0xEDB8_8320
            } else {
                c >> 1
            };
        }
    }
    !c
}

/// The table-driven CRC (eight bytes at a time on hosts, one at a time with
/// `small`) equals the definition for every length from 0 to 300 bytes and
/// every start within a word, over pseudo-random bytes, and for a knowledge
/// message's size (about 26 KB).
#[test]
fn crc32_matches_its_definition_at_every_length_and_alignment() {
    let mut x = 0x2545_f491_4f6c_dd1du64;
    let bytes: Vec<u8> = (0..26_400)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 24) as u8
        })
        .collect();
    for start in 0..8 {
        for len in 0..=300 {
            let b = &bytes[start..start + len];
            assert_eq!(
                wire::crc32(b),
                crc32_bitwise(b),
                "start {start}, {len} bytes"
            );
        }
    }
    assert_eq!(wire::crc32(&bytes), crc32_bitwise(&bytes));
    // "123456789" then 0xCBF43926 (the catalogue's value) from the definition too.
    assert_eq!(crc32_bitwise(b"123456789"), 0xCBF4_3926);
}

#[test]
fn envelope_layout() {
    let msg = encode_plan(&Plan::from_slices(&[&[0, 1]]).unwrap(), 4, 4);
    // Mission identity (8 bytes LE), width 4, height 4, 1 path of 2 cells: 0, 1.
    let p = [
        0xef, 0xcd, 0xab, 0x89, 0x67, 0x45, 0x23, 0x01, 4u8, 4, 1, 2, 0, 1,
    ];
    assert_eq!(msg, message(3, &p));
    // Format version 2 for plans.
    assert_eq!(&msg[..6], b"NART\x02\x03");
    assert_eq!(msg.len(), wire::ENVELOPE_BYTES + p.len());
    let env = wire::open(&msg).unwrap();
    assert_eq!(env.kind, Kind::Plan);
    assert_eq!(env.payload, &p);
}

#[test]
fn mission_round_trips_exactly() {
    for m in [env_a(), rich()] {
        let msg = encode_mission(&m, Form::Full);
        assert!(msg.len() <= wire::MISSION_MAX_BYTES);
        assert_eq!(msg[5], Kind::Mission as u8);
        let back = decode_mission(&msg).unwrap();
        assert_same(&m, &back);
        // Encoding the decoded mission gives the same bytes.
        assert_eq!(encode_mission(&back, Form::Full), msg);
    }
}

#[test]
fn uniform_map_is_one_value_and_exact_in_both_forms() {
    let m = env_a();
    let full = encode_mission(&m, Form::Full);
    let compact = encode_mission(&m, Form::Compact);
    assert_eq!(payload(&full), payload(&compact));
    assert_same(&m, &decode_mission(&compact).unwrap());
    // The payload ends with the POC: variant 0 (uniform) and 0.648 / 256,
    // then the frame: None (0), then the mission's identity.
    let p = payload(&full);
    let mut tail = vec![0u8];
    tail.extend_from_slice(&(0.648f32 / 256.0).to_le_bytes());
    tail.push(0);
    tail.extend_from_slice(&m.identity().to_le_bytes());
    assert_eq!(&p[p.len() - 14..], &tail[..]);
}

#[test]
fn compact_mission_error_bound() {
    let m = rich();
    let msg = encode_mission(&m, Form::Compact);
    assert_eq!(msg[5], Kind::MissionCompact as u8);
    let full = encode_mission(&m, Form::Full);
    assert!(msg.len() < full.len());
    let mut back = Box::new(Mission::new());
    assert_eq!(wire::decode_mission(&msg, &mut back), Ok(Form::Compact));
    let max_poc = m.poc_map().iter().copied().fold(0.0f32, f32::max);
    // The bound of the wire module: 0 <= POC - POC' <= max_poc * (2^-16 + 2^-23): one
    // quantisation step and the f32 rounding of the decoded value, on every cell.
    let step = max_poc as f64 * (2f64.powi(-16) + 2f64.powi(-23)) + 2f64.powi(-149);
    let mut worst = 0.0f64;
    for (c, (&a, &b)) in m.poc_map().iter().zip(back.poc_map()).enumerate() {
        let err = a as f64 - b as f64;
        assert!(err >= 0.0, "cell {c}: {b} > {a}: rounded up");
        assert!(err <= step, "cell {c}: error {err:e} > {step:e}");
        worst = worst.max(err);
    }
    assert!(worst > 0.0, "the map is not trivially representable");
    assert!(back.poc_total() <= m.poc_total());
    // Everything else is exact.
    assert_eq!(m.agents(), back.agents());
    assert_eq!(m.route(), back.route());
    assert_eq!(m.cooperation(), back.cooperation());
    assert_eq!(m.grid().valid_mask(), back.grid().valid_mask());
}

proptest! {
    /// The compact bound on random maps (including exact zeros and one dominant cell).
    #[test]
    fn compact_bound_on_random_maps(
        raw in prop::collection::vec(prop_oneof![Just(0.0f32), 0.0f32..1.0, 1e-9f32..1e-6, 1e-44f32..1e-38], 36),
        total in 0.0f32..=1.0,
    ) {
        let mut b = MissionBuilder::new(6, 6, 100.0);
        b.poc = PocSource::Table { values: &raw, total: Some(total) };
        b.uav().unwrap();
        let Ok(m) = build(&b) else { return Ok(()) };
        let back = decode_mission(&encode_mission(&m, Form::Compact)).unwrap();
        let max_poc = m.poc_map().iter().copied().fold(0.0f32, f32::max) as f64;
        for (&a, &q) in m.poc_map().iter().zip(back.poc_map()) {
            let err = a as f64 - q as f64;
            let bound = max_poc * (2f64.powi(-16) + 2f64.powi(-23)) + 2f64.powi(-149);
            prop_assert!(err >= 0.0 && err <= bound, "{a} -> {q}");
        }
    }
}

#[test]
fn plan_round_trips() {
    let m = env_a();
    let plan = plan_86();
    m.validate_plan(&plan).unwrap();
    let msg = encode_plan_for(&plan, &m);
    let back = wire::decode_plan(&msg).unwrap();
    assert_eq!((back.width, back.height), (16, 16));
    assert_eq!(back.mission, m.identity());
    assert_eq!(back.plan, plan);
    assert_eq!(wire::decode_plan_for(&msg, &m).unwrap(), plan);
    // For another grid: rejected.
    let other = rich();
    let other_msg = encode_plan(&Plan::from_slices(&[&[0, 1], &[2]]).unwrap(), 16, 15);
    assert_eq!(
        wire::decode_plan_for(&other_msg, &other),
        Err(WireError::GridMismatch {
            got: 240,
            expected: 256
        })
    );
    // A valid envelope whose plan breaks the mission's rules.
    let bad = encode_plan_for(&Plan::from_slices(&[&[0, 2], &[0], &[0]]).unwrap(), &m);
    assert_eq!(
        wire::decode_plan_for(&bad, &m),
        Err(WireError::Invalid(Error::NotAdjacent { uav: 0, step: 1 }))
    );
}

#[test]
fn knowledge_round_trips() {
    let k = pattern_knowledge(3, 256);
    let m = env_a();
    let s = wire::snapshot(&k, m.identity(), 1, 3, 256, 40, 17, 12).unwrap();
    let msg = encode_knowledge(&s);
    let back = decode_knowledge(&msg).unwrap();
    assert_eq!(*back, s);
    for n in 0..3 {
        for c in 0..256 {
            assert_eq!(back.count(n, c), k.hc[1][n][c]);
        }
    }
    let mut out = Box::new(KnowledgeSnapshot::new());
    wire::decode_knowledge_for(&msg, &m, &mut out).unwrap();
    assert_eq!(*out, s);
    assert_eq!(
        wire::decode_knowledge_for(&msg, &rich(), &mut out),
        Err(WireError::TeamMismatch {
            got: 3,
            expected: 4
        })
    );
}

#[test]
fn snapshot_arguments_are_checked() {
    let k = knowledge();
    assert_eq!(
        wire::snapshot(&k, ID, 3, 3, 16, 0, 0, 0),
        Err(WireError::AgentOutOfRange {
            agent: 3,
            n_agents: 3
        })
    );
    assert_eq!(
        wire::snapshot(&k, ID, 0, 17, 16, 0, 0, 0),
        Err(WireError::Invalid(Error::CapacityExceeded {
            what: Item::Agents,
            limit: MAX_AGENTS,
            requested: 17
        }))
    );
    assert_eq!(
        wire::snapshot(&k, ID, 0, 2, 16, 5, 6, 0),
        Err(WireError::ExchangeAfterStep {
            step: 5,
            last_exchange: 6
        })
    );
    let mut k2 = knowledge();
    let mut s = wire::snapshot(&k, ID, 0, 2, 16, 0, 0, 0).unwrap();
    assert_eq!(
        wire::merge_into(&mut k2, 2, &s),
        Err(WireError::AgentOutOfRange {
            agent: 2,
            n_agents: 2
        })
    );
    s.cells = 0;
    assert_eq!(
        wire::merge_into(&mut k2, 0, &s),
        Err(WireError::Invalid(Error::EmptyGrid))
    );
}

#[test]
fn buffer_too_small_names_the_size() {
    let m = env_a();
    let len = encode_mission(&m, Form::Full).len();
    for short in [0, 5, wire::ENVELOPE_BYTES, len - 1] {
        let mut buf = vec![0u8; short];
        assert_eq!(
            wire::encode_mission(&m, Form::Full, &mut buf),
            Err(WireError::BufferTooSmall { needed: len })
        );
    }
    let mut buf = vec![0u8; len];
    assert_eq!(wire::encode_mission(&m, Form::Full, &mut buf), Ok(len));
}

#[test]
#[cfg_attr(miri, ignore = "64 x 64 missions: too slow under Miri")]
fn worst_case_sizes_hold_for_maximal_messages() {
    // Mission: the largest square grid (64 x 64; 16 x 16 with the feature
    // `small`) with one invalid cell (mask and exact map sent), MAX_AGENTS
    // agents, 16 AoI vertices, every value distinct, a geographic frame.
    let side: u16 = if cfg!(feature = "small") { 16 } else { 64 };
    assert_eq!(side as usize * side as usize, MAX_CELLS);
    let mut valid = vec![true; MAX_CELLS];
    valid[MAX_CELLS / 2] = false;
    let values: Vec<f32> = (0..MAX_CELLS).map(|c| 1e-4 + c as f32 * 1e-7).collect();
    let mut b = MissionBuilder::new(side, side, 200.0);
    b.valid = Some(&valid);
    b.poc = PocSource::Table {
        values: &values,
        total: Some(0.9),
    };
    b.cooperation.n_meetings = u32::MAX;
    let last = i32::from(side) - 1;
    for i in 0..MAX_AGENTS as i32 - 1 {
        b.uav_at(last - i, last).unwrap();
    }
    b.mobile_entity().unwrap();
    for k in 0..16 {
        b.aoi_vertex(if k % 2 == 0 { k } else { last }, k).unwrap();
    }
    b.geo_frame(GeoFrame::new(-45.25, 170.5, -12.5, 1234.5).unwrap());
    let m = build(&b).unwrap();
    for form in [Form::Full, Form::Compact] {
        let msg = encode_mission(&m, form);
        assert!(
            msg.len() <= wire::MISSION_MAX_BYTES,
            "{} > {}",
            msg.len(),
            wire::MISSION_MAX_BYTES
        );
        decode_mission(&msg).unwrap();
    }
    // Plan: MAX_AGENTS paths of MAX_STEPS cells, cells >= 128 (two-byte varints).
    let path: Vec<u16> = (0..MAX_STEPS as u16)
        .map(|s| MAX_CELLS as u16 - 1 - s)
        .collect();
    let paths: Vec<&[u16]> = (0..MAX_AGENTS).map(|_| &path[..]).collect();
    let plan = Plan::from_slices(&paths).unwrap();
    let msg = encode_plan(&plan, side, side);
    assert!(msg.len() <= wire::PLAN_MAX_BYTES);
    assert_eq!(wire::decode_plan(&msg).unwrap().plan, plan);
    // Knowledge: MAX_AGENTS agents x MAX_CELLS cells, steps at their largest.
    let k = pattern_knowledge(MAX_AGENTS, MAX_CELLS);
    let s = wire::snapshot(
        &k,
        ID,
        MAX_AGENTS - 1,
        MAX_AGENTS,
        MAX_CELLS,
        u16::MAX,
        u16::MAX,
        u16::MAX,
    )
    .unwrap();
    let msg = encode_knowledge(&s);
    assert!(msg.len() <= wire::KNOWLEDGE_MAX_BYTES);
    assert_eq!(*decode_knowledge(&msg).unwrap(), s);
    const { assert!(wire::MAX_MESSAGE_BYTES >= wire::KNOWLEDGE_MAX_BYTES) };
}

// ---------------------------------------------------------------------------
// Damaged messages
// ---------------------------------------------------------------------------

/// Every decoder on `msg`.
fn decode_any(msg: &[u8]) -> Result<(), WireError> {
    match wire::open(msg)?.kind {
        Kind::Mission | Kind::MissionCompact => decode_mission(msg).map(|_| ()),
        Kind::Plan => wire::decode_plan(msg).map(|_| ()),
        Kind::Knowledge => decode_knowledge(msg).map(|_| ()),
        Kind::PlanDelta => {
            let mut d = Box::new(wire::PlanDeltaMessage::new());
            wire::decode_plan_delta(msg, &mut d)
        }
    }
}

fn sample_messages() -> Vec<(&'static str, Vec<u8>)> {
    let k = pattern_knowledge(3, 16);
    vec![
        ("mission", encode_mission(&env_a(), Form::Full)),
        ("rich mission", encode_mission(&rich(), Form::Full)),
        ("compact mission", encode_mission(&rich(), Form::Compact)),
        ("plan", encode_plan_for(&plan_86(), &env_a())),
        (
            "knowledge",
            encode_knowledge(&wire::snapshot(&k, ID, 2, 3, 16, 9, 4, 0).unwrap()),
        ),
        (
            "knowledge with revisions",
            encode_knowledge_revised(
                &wire::snapshot(&k, ID, 2, 3, 16, 9, 4, 0).unwrap(),
                &revisions(&[1, 300, 0]),
            ),
        ),
        ("plan delta", {
            // Long enough for most flips to land in the payload (checked by the CRC).
            let mut d = sample_delta();
            let row: Vec<u16> = (0..48).map(|s| 16 * 3 + s % 16).collect();
            d.entries[1].cells = path(&row);
            encode_delta(&d)
        }),
    ]
}

#[test]
fn truncated_at_every_length_is_rejected() {
    for (what, msg) in sample_messages() {
        decode_any(&msg).unwrap();
        for len in 0..msg.len() {
            let e = decode_any(&msg[..len]).unwrap_err();
            let expected = WireError::Truncated {
                needed: if len < wire::HEADER_BYTES {
                    wire::ENVELOPE_BYTES
                } else {
                    msg.len()
                },
                got: len,
            };
            assert_eq!(e, expected, "{what} cut to {len} bytes");
        }
    }
}

#[test]
fn every_single_bit_flip_is_rejected() {
    // Under Miri, the messages below 200 bytes only (each flip CRCs the whole message).
    let small = |m: &Vec<u8>| !cfg!(miri) || m.len() < 200;
    for (what, msg) in sample_messages().into_iter().filter(|(_, m)| small(m)) {
        let mut by_crc = 0;
        for i in 0..msg.len() * 8 {
            let mut bad = msg.clone();
            bad[i / 8] ^= 1 << (i % 8);
            let e = decode_any(&bad).unwrap_err();
            let byte = i / 8;
            let ok = match byte {
                0..=3 => e == WireError::BadMagic,
                // A version the kind does not read; or one it reads too
                // (knowledge 2 <-> 3), then the CRC.
                4 => match e {
                    WireError::UnsupportedVersion { got } => {
                        !Kind::from_u8(msg[5]).unwrap().reads_version(got)
                    }
                    WireError::BadCrc { .. } => {
                        Kind::from_u8(msg[5]).unwrap().reads_version(bad[4])
                    }
                    _ => false,
                },
                // Another kind: of another format version, or its worst case
                // may be too small for the length, else the CRC.
                5 => matches!(
                    e,
                    WireError::UnknownKind { .. }
                        | WireError::UnsupportedVersion { .. }
                        | WireError::BadCrc { .. }
                        | WireError::PayloadTooLarge { .. }
                ),
                6..=9 => matches!(
                    e,
                    WireError::PayloadTooLarge { .. }
                        | WireError::Truncated { .. }
                        | WireError::LengthMismatch { .. }
                ),
                _ => matches!(e, WireError::BadCrc { .. }),
            };
            assert!(ok, "{what}: bit {i} (byte {byte}) flipped gives {e:?}");
            by_crc += matches!(e, WireError::BadCrc { .. }) as usize;
        }
        assert!(by_crc * 10 >= msg.len() * 8 * 8, "{what}: most by the CRC");
    }
}

#[test]
fn wrong_version_kind_and_lengths() {
    let msg = encode_plan(&plan_86(), 16, 16);
    for v in [0u8, 1, 3, 255] {
        // Plans are version 2 (1 is the missions' version: not a plan's).
        let mut bad = msg.clone();
        bad[4] = v;
        reseal(&mut bad);
        assert_eq!(
            wire::decode_plan(&bad),
            Err(WireError::UnsupportedVersion { got: v })
        );
    }
    let mut k9 = msg.clone();
    k9[5] = 9;
    reseal(&mut k9);
    assert_eq!(
        wire::decode_plan(&k9),
        Err(WireError::UnknownKind { got: 9 })
    );
    // A valid plan message is not a mission, nor a knowledge snapshot.
    assert_eq!(
        decode_mission(&msg).map(|_| ()),
        Err(WireError::WrongKind {
            expected: Kind::Mission,
            got: Kind::Plan
        })
    );
    assert_eq!(
        decode_knowledge(&msg).unwrap_err(),
        WireError::WrongKind {
            expected: Kind::Knowledge,
            got: Kind::Plan
        }
    );
    // Huge length fields.
    let max = Kind::Plan.max_payload();
    for len in [u32::MAX, 0x8000_0000, max as u32 + 1] {
        let mut bad = msg.clone();
        bad[6..10].copy_from_slice(&len.to_le_bytes());
        assert_eq!(
            wire::decode_plan(&bad),
            Err(WireError::PayloadTooLarge { len, max })
        );
    }
    let mut bad = msg.clone();
    bad[6..10].copy_from_slice(&(max as u32).to_le_bytes());
    assert_eq!(
        wire::decode_plan(&bad),
        Err(WireError::Truncated {
            needed: max + wire::ENVELOPE_BYTES,
            got: msg.len()
        })
    );
    // One byte too many.
    let mut long = msg.clone();
    long.push(0);
    assert_eq!(
        wire::decode_plan(&long),
        Err(WireError::LengthMismatch {
            declared: msg.len(),
            actual: msg.len() + 1
        })
    );
    // Not a message at all.
    assert_eq!(wire::decode_plan(b"GIF89a...."), Err(WireError::BadMagic));
    // Short inputs: bad magic as soon as a byte differs, truncated while
    // they could still be the start of a message.
    assert_eq!(wire::decode_plan(b"GIF"), Err(WireError::BadMagic));
    assert_eq!(wire::decode_plan(b"XXX"), Err(WireError::BadMagic));
    assert_eq!(wire::decode_plan(b"X"), Err(WireError::BadMagic));
    assert_eq!(
        wire::decode_plan(b"NAR"),
        Err(WireError::Truncated { needed: 14, got: 3 })
    );
    assert_eq!(
        wire::decode_plan(b""),
        Err(WireError::Truncated { needed: 14, got: 0 })
    );
    assert_eq!(
        wire::decode_plan(b"NART\x02"),
        Err(WireError::Truncated { needed: 14, got: 5 })
    );
    assert_eq!(
        wire::open(b"XXX").unwrap_err().to_string(),
        "not a nartplan message (bad magic)"
    );
    assert_eq!(wire::decode_plan(b"GIF8"), Err(WireError::BadMagic));
    // A damaged CRC names both values.
    let mut crc = msg.clone();
    let n = crc.len();
    crc[n - 1] ^= 0x80;
    let stored = u32::from_le_bytes(crc[n - 4..].try_into().unwrap());
    let computed = wire::crc32(&msg[..n - 4]);
    assert_eq!(
        wire::decode_plan(&crc),
        Err(WireError::BadCrc { stored, computed })
    );
}

/// The env-A mission's payload, with the tail (AoI, agents, POC, frame) in view:
/// `... aoi: [0] agents: [3, (0, 0) x 3] poc: [0, f32 LE] geo: [0]` (no frame).
fn env_a_payload() -> Vec<u8> {
    let p = payload(&encode_mission(&env_a(), Form::Full)).to_vec();
    // ... AoI, agents, POC, no frame, then the 8-byte identity.
    let tail = &p[p.len() - 22..];
    assert_eq!(&tail[..8], &[0, 3, 0, 0, 0, 0, 0, 0], "{tail:?}");
    assert_eq!(tail[13], 0, "no frame");
    assert_eq!(&tail[14..], &env_a().identity().to_le_bytes());
    p
}

/// The payload with its AoI/agents/POC tail replaced (no frame, and an
/// identity of zeros: only validation is tested with it).
fn with_tail(p: &[u8], aoi: &[u8], agents: &[u8], poc: &[u8]) -> Vec<u8> {
    let mut v = p[..p.len() - 22].to_vec();
    v.extend_from_slice(aoi);
    v.extend_from_slice(agents);
    v.extend_from_slice(poc);
    v.push(0);
    v.extend_from_slice(&[0; 8]);
    v
}

fn uniform_poc(v: f32) -> Vec<u8> {
    let mut p = vec![0u8];
    p.extend_from_slice(&v.to_le_bytes());
    p
}

#[test]
fn bad_mission_content_gets_the_validation_error() {
    let p = env_a_payload();
    let three_uavs = [3u8, 0, 0, 0, 0, 0, 0];
    let poc = uniform_poc(0.648 / 256.0);
    let dec = |payload: &[u8]| decode_mission(&message(1, payload)).map(|_| ());
    // Hand-rebuilt from its parts, the payload decodes.
    dec(&with_tail(&p, &[0], &three_uavs, &poc)).unwrap();

    // NaN POC in a valid envelope: the POC validation rejects it at cell (0, 0).
    match dec(&with_tail(&p, &[0], &three_uavs, &uniform_poc(f32::NAN))) {
        Err(WireError::Invalid(Error::InvalidPoc { x: 0, y: 0, value })) => {
            assert!(value.is_nan())
        }
        other => panic!("{other:?}"),
    }
    // A map summing above 1.
    assert!(matches!(
        dec(&with_tail(&p, &[0], &three_uavs, &uniform_poc(0.01))),
        Err(WireError::Invalid(Error::PocTotalAboveOne { .. }))
    ));
    // NaN pod: the payload holds 0.63 exactly once.
    let pod = 0.63f32.to_le_bytes();
    let at = p.windows(4).position(|w| w == pod).unwrap();
    assert_eq!(p.windows(4).filter(|w| *w == pod).count(), 1);
    let mut nan_pod = p.clone();
    nan_pod[at..at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    match dec(&nan_pod) {
        Err(WireError::Invalid(Error::OutOfRange {
            what: Param::Pod,
            value,
            ..
        })) => assert!(value.is_nan()),
        other => panic!("{other:?}"),
    }
    // Infinite cell size: bytes 2.. are cell_m (after width 16, height 16).
    assert_eq!(&p[..2], &[16, 16]);
    let mut inf = p.clone();
    inf[2..6].copy_from_slice(&f32::INFINITY.to_le_bytes());
    assert!(matches!(
        dec(&inf),
        Err(WireError::Invalid(Error::OutOfRange {
            what: Param::CellSize,
            ..
        }))
    ));

    // Capacities exceeded: 17 agents, 17 AoI vertices, a 65 x 64 grid.
    let mut many = vec![17u8];
    many.extend_from_slice(&[0; 34]);
    assert_eq!(
        dec(&with_tail(&p, &[0], &many, &poc)),
        Err(WireError::Invalid(Error::CapacityExceeded {
            what: Item::Agents,
            limit: MAX_AGENTS,
            requested: 17
        }))
    );
    let mut aoi17 = vec![17u8];
    aoi17.extend_from_slice(&[0; 34]);
    assert_eq!(
        dec(&with_tail(&p, &aoi17, &three_uavs, &poc)),
        Err(WireError::Invalid(Error::CapacityExceeded {
            what: Item::AoiVertices,
            limit: 16,
            requested: 17
        }))
    );
    let mut big = p.clone();
    big[0] = 65;
    big[1] = 64;
    assert_eq!(
        dec(&big),
        Err(WireError::Invalid(Error::CapacityExceeded {
            what: Item::Cells,
            limit: MAX_CELLS,
            requested: 4160
        }))
    );
    // An agent off the grid: UAV (variant 0), Some (1), x = 32, y = 0.
    let off = [3u8, 0, 1, 32, 0, 0, 0, 0, 0];
    assert_eq!(
        dec(&with_tail(&p, &[0], &off, &poc)),
        Err(WireError::Invalid(Error::CellOffGrid {
            x: 32,
            y: 0,
            width: 16,
            height: 16
        }))
    );
    // A static entity without its cell; no UAV at all.
    assert_eq!(
        dec(&with_tail(&p, &[0], &[1, 1, 0], &poc)),
        Err(WireError::Invalid(Error::MissingEntityCell { agent: 0 }))
    );
    assert_eq!(
        dec(&with_tail(&p, &[0], &[0], &poc)),
        Err(WireError::Invalid(Error::NoUav))
    );
    // An exact map of the wrong length: variant 1, 2 values for 256 cells.
    let mut short_map = vec![1u8, 2];
    short_map.extend_from_slice(&[0; 8]);
    assert_eq!(
        dec(&with_tail(&p, &[0], &three_uavs, &short_map)),
        Err(WireError::Invalid(Error::CellCountMismatch {
            expected: 256,
            got: 2
        }))
    );

    // Not postcard of a mission: unknown enum variants, a bool of 2, a
    // trailing byte, an early end, a quantised map in a "full" message.
    for bad in [
        with_tail(&p, &[0], &[3, 7, 0, 0, 0, 0, 0], &poc),
        with_tail(&p, &[0], &three_uavs, &uniform_poc(0.0)[..1]),
        with_tail(&p, &[0], &three_uavs, &[5, 0, 0, 0, 0]),
        with_tail(&p, &[0], &[3, 0, 2, 0, 0, 0, 0], &poc),
        [&p[..], &[0]].concat(),
        p[..p.len() - 1].to_vec(),
        with_tail(&p, &[0], &three_uavs, &[2, 0, 0, 0, 0, 0]),
    ] {
        assert_eq!(dec(&bad), Err(WireError::Malformed), "{bad:?}");
    }
    // role_based (after w1, w2 in the cooperation) set to 2.
    let coop = UseCase::Mug.cooperation();
    let mut w = coop.w1.to_le_bytes().to_vec();
    w.extend_from_slice(&coop.w2.to_le_bytes());
    // ... w1, w2, role_based false, reward "both" (variant 3), uavs_relay true.
    w.extend_from_slice(&[0, 3, 1]);
    assert_eq!(p.windows(11).filter(|x| *x == &w[..]).count(), 1);
    let at = p.windows(11).position(|x| x == &w[..]).unwrap() + 8;
    assert_eq!(p[at], 0);
    let mut bad_bool = p.clone();
    bad_bool[at] = 2;
    assert_eq!(dec(&bad_bool), Err(WireError::Malformed));
}

#[test]
fn bad_plans_get_exact_errors() {
    // Each payload after the mission identity (8 bytes).
    let dec = |payload: &[u8]| {
        let p = [&ID.to_le_bytes()[..], payload].concat();
        wire::decode_plan(&message(3, &p)).map(|m| m.plan)
    };
    assert_eq!(
        dec(&[2, 2, 1, 2, 0, 3]).unwrap(),
        Plan::from_slices(&[&[0, 3]]).unwrap()
    );
    // 17 paths of one cell.
    let mut many = vec![4u8, 4, 17];
    many.extend_from_slice(&[1, 0].repeat(17));
    assert_eq!(
        dec(&many),
        Err(WireError::Invalid(Error::CapacityExceeded {
            what: Item::PlanPaths,
            limit: MAX_AGENTS,
            requested: 17
        }))
    );
    // A path of 513 cells (varint 513 = 4 * 128 + 1 = 0x81 0x04).
    let mut long = vec![4u8, 4, 1, 0x81, 0x04];
    long.extend_from_slice(&[0; 513]);
    assert_eq!(
        dec(&long),
        Err(WireError::Invalid(Error::CapacityExceeded {
            what: Item::PathSteps,
            limit: MAX_STEPS,
            requested: 513
        }))
    );
    assert_eq!(
        dec(&[2, 2, 1, 1, 4]),
        Err(WireError::Invalid(Error::CellOffGrid {
            x: 0,
            y: 2,
            width: 2,
            height: 2
        }))
    );
    assert_eq!(
        dec(&[2, 2, 2, 1, 0, 0]),
        Err(WireError::Invalid(Error::EmptyPath { uav: 1 }))
    );
    assert_eq!(dec(&[0, 2, 0]), Err(WireError::Invalid(Error::EmptyGrid)));
    assert_eq!(
        dec(&[65, 64, 0]),
        Err(WireError::Invalid(Error::CapacityExceeded {
            what: Item::Cells,
            limit: MAX_CELLS,
            requested: 4160
        }))
    );
    // A huge count with no items, a varint that never ends, a u16 over 65535.
    for bad in [
        vec![2u8, 2, 0xFF, 0xFF, 0xFF, 0xFF, 0x0F],
        vec![
            2u8, 2, 1, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x01,
        ],
        vec![2u8, 2, 1, 1, 0xFF, 0xFF, 0x04],
        vec![2u8, 2, 1, 1, 0, 0],
    ] {
        assert_eq!(dec(&bad), Err(WireError::Malformed), "{bad:?}");
    }
}

#[test]
fn bad_knowledge_gets_exact_errors() {
    // (mission identity, 8 bytes,) agent, n_agents, cells, step, last_etd,
    // last_relay, counts (len + bytes).
    let dec = |payload: &[u8]| {
        let p = [&ID.to_le_bytes()[..], payload].concat();
        decode_knowledge(&message(4, &p)).map(|_| ())
    };
    dec(&[1, 2, 2, 5, 3, 4, 4, 1, 2, 3, 4]).unwrap();
    assert_eq!(
        dec(&[2, 2, 2, 5, 3, 4, 4, 1, 2, 3, 4]),
        Err(WireError::AgentOutOfRange {
            agent: 2,
            n_agents: 2
        })
    );
    assert_eq!(
        dec(&[1, 17, 1, 5, 3, 4, 17, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]),
        Err(WireError::Invalid(Error::CapacityExceeded {
            what: Item::Agents,
            limit: MAX_AGENTS,
            requested: 17
        }))
    );
    assert_eq!(
        dec(&[1, 2, 2, 5, 3, 4, 3, 1, 2, 3]),
        Err(WireError::Invalid(Error::CellCountMismatch {
            expected: 4,
            got: 3
        }))
    );
    assert_eq!(
        dec(&[1, 2, 2, 5, 6, 4, 4, 1, 2, 3, 4]),
        Err(WireError::ExchangeAfterStep {
            step: 5,
            last_exchange: 6
        })
    );
    assert_eq!(
        dec(&[1, 2, 0, 5, 3, 4, 0]),
        Err(WireError::Invalid(Error::EmptyGrid))
    );
    // cells = 4097 = 32 * 128 + 1 (varint 0x81 0x20).
    assert_eq!(
        dec(&[0, 1, 0x81, 0x20, 5, 3, 4, 0]),
        Err(WireError::Invalid(Error::CapacityExceeded {
            what: Item::Cells,
            limit: MAX_CELLS,
            requested: 4097
        }))
    );
    // Counts longer than the payload.
    assert_eq!(
        dec(&[1, 2, 2, 5, 3, 4, 40, 1, 2, 3, 4]),
        Err(WireError::Malformed)
    );
}

// ---------------------------------------------------------------------------
// Knowledge through messages equals the in-memory merge (SPEC 5, 7)
// ---------------------------------------------------------------------------

proptest! {
    #[test]
    fn merge_through_messages_equals_exchange(
        n in 2usize..=MAX_AGENTS,
        cells in 1usize..=48,
        seed_counts in prop::collection::vec(any::<u8>(), MAX_AGENTS * MAX_AGENTS * 48),
        links in prop::collection::vec(any::<bool>(), MAX_AGENTS * MAX_AGENTS),
        step in 0u16..300,
    ) {
        let mut k = knowledge();
        for i in 0..n {
            for nn in 0..n {
                for c in 0..cells {
                    // Mostly small counts, some large, some zero.
                    let v = seed_counts[(i * MAX_AGENTS + nn) * 48 + c];
                    k.hc[i][nn][c] = if v > 200 { v } else { v % 4 };
                }
            }
        }
        // A symmetric partner graph.
        let mut partners = vec![0u32; n];
        for i in 0..n {
            for j in (i + 1)..n {
                if links[i * MAX_AGENTS + j] {
                    partners[i] |= 1 << j;
                    partners[j] |= 1 << i;
                }
            }
        }
        // In memory.
        let mut expected = k.clone();
        expected.exchange(&partners, cells);
        // Through messages: every agent sends its snapshot taken before the step's
        // exchanges; every agent merges what it received from its partners.
        let sent: Vec<Vec<u8>> = (0..n)
            .map(|i| {
                let s = wire::snapshot(&k, ID, i, n, cells, step, step / 2, step / 3).unwrap();
                encode_knowledge(&s)
            })
            .collect();
        let mut merged = k.clone();
        #[allow(clippy::needless_range_loop)] // i and j index agents in several tables
        for i in 0..n {
            for j in 0..n {
                if partners[i] & (1 << j) != 0 {
                    let s = decode_knowledge(&sent[j]).unwrap();
                    prop_assert_eq!(s.agent as usize, j);
                    wire::merge_into(&mut merged, i, &s).unwrap();
                }
            }
        }
        for i in 0..MAX_AGENTS {
            for nn in 0..MAX_AGENTS {
                prop_assert_eq!(&merged.hc[i][nn][..], &expected.hc[i][nn][..], "i {} n {}", i, nn);
            }
        }
    }

    /// Random bytes, and random bytes in a valid envelope, never panic any decoder
    /// and are never accepted as a plan or snapshot they are not.
    #[test]
    fn random_bytes_are_rejected_without_panic(
        kind in 0u8..6,
        body in prop::collection::vec(any::<u8>(), 0..64),
    ) {
        let msg = message(kind, &body);
        let _ = decode_any(&msg);
        let _ = decode_any(&body);
        let mut m = Box::new(Mission::new());
        let _ = wire::decode_mission(&msg, &mut m);
    }
}

#[test]
fn mission_kind_and_agent_kinds_survive() {
    let m = rich();
    let back = decode_mission(&encode_mission(&m, Form::Full)).unwrap();
    let kinds: Vec<AgentKind> = back.agents().iter().map(|a| a.kind).collect();
    assert_eq!(
        kinds,
        [
            AgentKind::Uav,
            AgentKind::Uav,
            AgentKind::StaticEntity,
            AgentKind::MobileEntity
        ]
    );
    assert!(!back.route().is_empty());
}

// ---------------------------------------------------------------------------
// Sizes and airtimes (cargo test --test wire -- --nocapture sizes)
// ---------------------------------------------------------------------------

#[test]
#[cfg_attr(miri, ignore = "prints sizes only")]
fn sizes_and_airtimes() {
    let m = env_a();
    let k = pattern_knowledge(3, 256);
    let rows = [
        ("env-A mission", encode_mission(&m, Form::Full).len()),
        ("env-B mission (exact map)", {
            let mut b = MissionBuilder::new(16, 16, 200.0);
            b.poc = PocSource::Mixture {
                components: &ENV_B_COMPONENTS,
                total: 0.648,
            };
            b.cooperation = UseCase::Mug.cooperation();
            b.uav().unwrap().uav().unwrap().uav().unwrap();
            encode_mission(&build(&b).unwrap(), Form::Full).len()
        }),
        ("env-B mission (compact map)", {
            let mut b = MissionBuilder::new(16, 16, 200.0);
            b.poc = PocSource::Mixture {
                components: &ENV_B_COMPONENTS,
                total: 0.648,
            };
            b.cooperation = UseCase::Mug.cooperation();
            b.uav().unwrap().uav().unwrap().uav().unwrap();
            encode_mission(&build(&b).unwrap(), Form::Compact).len()
        }),
        (
            "plan, 3 UAVs x 86 steps",
            encode_plan(&plan_86(), 16, 16).len(),
        ),
        (
            "knowledge snapshot, 3 agents x 256 cells",
            encode_knowledge(&wire::snapshot(&k, ID, 0, 3, 256, 40, 17, 12).unwrap()).len(),
        ),
        ("worst-case mission", wire::MISSION_MAX_BYTES),
        ("worst-case plan", wire::PLAN_MAX_BYTES),
        ("worst-case knowledge", wire::KNOWLEDGE_MAX_BYTES),
    ];
    // Airtime of the bytes alone (no MAC/PHY framing, no LoRa preamble or
    // duty cycle): 802.11g at 6 Mb/s, LoRa 125 kHz SF7 (5.47 kb/s) and SF12 (0.293 kb/s).
    println!("| message | bytes | 802.11g 6 Mb/s | LoRa SF7 | LoRa SF12 |");
    println!("|---|---:|---:|---:|---:|");
    for (what, bytes) in rows {
        let bits = bytes as f64 * 8.0;
        println!(
            "| {what} | {bytes} | {:.3} ms | {:.2} s | {:.1} s |",
            bits / 6.0e6 * 1e3,
            bits / 5470.0,
            bits / 293.0
        );
    }
}

// ---------------------------------------------------------------------------
// Mission identity
// ---------------------------------------------------------------------------

/// FNV-1a, 64 bits, written from its definition.
fn fnv1a(h: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(h, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

#[test]
fn mission_identity_is_fnv1a_of_the_content_in_its_order() {
    // The published test vectors of FNV-1a 64.
    const BASIS: u64 = 0xcbf2_9ce4_8422_2325;
    assert_eq!(fnv1a(BASIS, b""), 0xcbf2_9ce4_8422_2325);
    assert_eq!(fnv1a(BASIS, b"a"), 0xaf63_dc4c_8601_ec8c);
    assert_eq!(fnv1a(BASIS, b"foobar"), 0x8594_4171_f739_67e8);
    for m in [env_a(), rich()] {
        // The bytes in the order wire::mission_identity documents.
        let mut b: Vec<u8> = Vec::new();
        let f = |b: &mut Vec<u8>, v: f32| b.extend_from_slice(&v.to_bits().to_le_bytes());
        let g = m.grid();
        b.extend_from_slice(&g.width().to_le_bytes());
        b.extend_from_slice(&g.height().to_le_bytes());
        f(&mut b, g.cell_m());
        b.extend(g.valid_mask().iter().map(|&v| v as u8));
        for &p in m.poc_map() {
            f(&mut b, p);
        }
        f(&mut b, m.altitude_step_m());
        f(&mut b, m.sensor().pod());
        let e = m.energy();
        for v in [e.budget, e.per_metre, e.per_degree] {
            f(&mut b, v);
        }
        let r = m.link().params();
        for v in [
            r.tx_power_dbm,
            r.tx_gain_dbi,
            r.rx_gain_dbi,
            r.frequency_hz,
            r.sensitivity_dbm,
            r.path_loss_exponent,
            r.reference_distance_m,
            r.system_loss_db,
            r.fade_margin_db,
            r.shadowing_sigma_db,
            r.link_probability,
            r.reference_loss_db,
            r.speed_of_light,
            r.csi_k,
            r.csi_eps,
        ] {
            f(&mut b, v);
        }
        match r.mode {
            LinkMode::Radio => b.push(0),
            LinkMode::Distance { range_m } => {
                b.push(1);
                f(&mut b, range_m);
            }
        }
        let c = m.cooperation();
        f(&mut b, c.w1);
        f(&mut b, c.w2);
        b.extend_from_slice(&[
            c.role_based as u8,
            c.reward as u8,
            c.uavs_relay as u8,
            c.entities_relay as u8,
            c.global_rendezvous as u8,
        ]);
        b.extend_from_slice(&c.n_meetings.to_le_bytes());
        f(&mut b, c.t_sys);
        f(&mut b, c.discount);
        b.extend_from_slice(&(m.aoi().len() as u16).to_le_bytes());
        for &v in m.aoi() {
            b.extend_from_slice(&v.to_le_bytes());
        }
        b.extend_from_slice(&(m.agents().len() as u16).to_le_bytes());
        for a in m.agents() {
            b.push(a.kind as u8);
            b.extend_from_slice(&a.cell.unwrap_or(0xFFFF).to_le_bytes());
        }
        // s0 = 0, then each agent's fresh start: E0, no heading (0xFF), not
        // visited, last exchanges at step 0.
        b.extend_from_slice(&[0, 0]);
        for _ in m.agents() {
            f(&mut b, m.energy().budget);
            b.extend_from_slice(&[0xFF, 0, 0, 0, 0, 0]);
        }
        // No frame: nothing more.
        assert_eq!(m.geo(), None);
        let h = fnv1a(BASIS, &b);
        assert_eq!(m.identity(), h);
        assert_eq!(wire::mission_identity(&m), h);
        // A mission decoded from its exact message has the same identity.
        let msg = encode_mission(&m, Form::Full);
        assert_eq!(decode_mission(&msg).unwrap().identity(), h);
        // With a frame: a byte 1, then the four f64 bits in order.
        let frame = GeoFrame::new(38.7369, -9.1427, 30.0, 95.5).unwrap();
        let framed = with_frame(&m, frame);
        b.push(1);
        for v in [38.7369f64, -9.1427, 30.0, 95.5] {
            b.extend_from_slice(&v.to_bits().to_le_bytes());
        }
        assert_eq!(framed.identity(), fnv1a(BASIS, &b));
        assert_ne!(framed.identity(), h);
    }
    assert_ne!(env_a().identity(), rich().identity());
    assert_eq!(Mission::new().identity(), 0);
}

/// Mission A (env A) and mission B: the same 16 x 16 grid and 3 UAVs, another
/// use case and POC map.
fn missions_a_and_b() -> (Box<Mission>, Box<Mission>) {
    let a = env_a();
    let mut b = MissionBuilder::new(16, 16, 200.0);
    b.cooperation = UseCase::BaselineA.cooperation();
    b.poc = PocSource::Uniform { total: 0.5 };
    b.uav().unwrap().uav().unwrap().uav().unwrap();
    let b = build(&b).unwrap();
    assert_eq!(a.grid().len(), b.grid().len());
    assert_eq!(
        (a.n_uavs(), a.agents().len()),
        (b.n_uavs(), b.agents().len())
    );
    assert_ne!(a.identity(), b.identity());
    (a, b)
}

/// A mission sent in the compact form (its non-uniform POC map quantised)
/// still takes the sender's plans and knowledge: it carries the sender's
/// identity, while its own content would hash otherwise.
#[test]
fn a_compact_mission_keeps_the_senders_identity() {
    let a = rich();
    let compact = decode_mission(&encode_mission(&a, Form::Compact)).unwrap();
    assert_ne!(
        compact.poc_map(),
        a.poc_map(),
        "the compact form quantises this map"
    );
    assert_eq!(compact.identity(), a.identity());
    let k = pattern_knowledge(a.agents().len(), a.grid().len());
    let s = wire::snapshot(
        &k,
        a.identity(),
        0,
        a.agents().len(),
        a.grid().len(),
        10,
        3,
        5,
    )
    .unwrap();
    let msg = encode_knowledge(&s);
    let mut out = Box::new(KnowledgeSnapshot::new());
    wire::decode_knowledge_for(&msg, &compact, &mut out).unwrap();
    // The exact form's identity is its content's: the sender's for a mission
    // as built.
    assert_eq!(
        decode_mission(&encode_mission(&a, Form::Full))
            .unwrap()
            .identity(),
        a.identity()
    );
    // Relayed: the receiver of the compact form sends the exact form on; its
    // receiver's mission is the relay's bit for bit, identity included (the
    // first sender's), so the first sender's knowledge loads there too.
    let relayed = decode_mission(&encode_mission(&compact, Form::Full)).unwrap();
    assert_eq!(relayed.identity(), a.identity());
    assert_eq!(relayed.poc_map(), compact.poc_map());
    assert_eq!(
        encode_mission(&relayed, Form::Full),
        encode_mission(&compact, Form::Full)
    );
    wire::decode_knowledge_for(&msg, &relayed, &mut out).unwrap();
}

#[test]
fn plan_of_another_mission_is_refused() {
    let (a, b) = missions_a_and_b();
    let plan = plan_86();
    b.validate_plan(&plan).unwrap();
    let msg = encode_plan_for(&plan, &a);
    assert_eq!(wire::decode_plan_for(&msg, &a).unwrap(), plan);
    let e = wire::decode_plan_for(&msg, &b).unwrap_err();
    assert_eq!(
        e,
        WireError::WrongMission {
            expected: b.identity(),
            found: a.identity()
        }
    );
    assert!(e.to_string().contains("another mission"), "{e}");
    // Without a mission the plan still decodes, with its identity.
    assert_eq!(wire::decode_plan(&msg).unwrap().mission, a.identity());
}

#[test]
fn knowledge_of_another_mission_is_refused() {
    let (a, b) = missions_a_and_b();
    let k = pattern_knowledge(3, 256);
    let s = wire::snapshot(&k, a.identity(), 1, 3, 256, 40, 17, 12).unwrap();
    let msg = encode_knowledge(&s);
    let mut out = Box::new(KnowledgeSnapshot::new());
    wire::decode_knowledge_for(&msg, &a, &mut out).unwrap();
    assert_eq!(out.mission, a.identity());
    let mut untouched = Box::new(KnowledgeSnapshot::new());
    assert_eq!(
        wire::decode_knowledge_for(&msg, &b, &mut untouched),
        Err(WireError::WrongMission {
            expected: b.identity(),
            found: a.identity()
        })
    );
    assert_eq!(*untouched, KnowledgeSnapshot::new(), "left as it was");
}

// ---------------------------------------------------------------------------
// Geographic frame (mission format version 2)
// ---------------------------------------------------------------------------

/// Env A with a frame, built through the builder.
fn env_a_framed(frame: GeoFrame) -> Box<Mission> {
    let mut b = MissionBuilder::new(16, 16, 200.0);
    b.cooperation = UseCase::Mug.cooperation();
    b.uav().unwrap().uav().unwrap().uav().unwrap();
    b.geo_frame(frame);
    build(&b).unwrap()
}

/// Bits of a frame's four values.
fn frame_bits(f: Option<GeoFrame>) -> Option<[u64; 4]> {
    f.map(|f| {
        [
            f.origin_lat_deg.to_bits(),
            f.origin_lon_deg.to_bits(),
            f.rotation_deg.to_bits(),
            f.home_alt_m.to_bits(),
        ]
    })
}

#[test]
fn mission_frame_round_trips_exactly_in_both_forms() {
    // Values with long binary expansions, a negative zero and a subnormal-free
    // extreme: every bit must come back.
    let frames = [
        GeoFrame::new(38.736_912_345_678_9, -9.142_7, 30.000_000_000_1, 95.5).unwrap(),
        GeoFrame::new(-89.5, 180.0, -360.0, -100_000.0).unwrap(),
        GeoFrame::new(0.1 + 0.2, -0.0, 1e-300, 0.0).unwrap(),
    ];
    for f in frames {
        let m = env_a_framed(f);
        for form in [Form::Full, Form::Compact] {
            let msg = encode_mission(&m, form);
            // Version 2; the payload ends with Some (1) and the four f64 LE,
            // then the mission's identity.
            assert_eq!(msg[4], 2);
            let p = payload(&msg);
            assert_eq!(&p[p.len() - 8..], &m.identity().to_le_bytes());
            let p = &p[..p.len() - 8];
            let tail = &p[p.len() - 33..];
            assert_eq!(tail[0], 1);
            for (k, v) in [
                f.origin_lat_deg,
                f.origin_lon_deg,
                f.rotation_deg,
                f.home_alt_m,
            ]
            .iter()
            .enumerate()
            {
                assert_eq!(tail[1 + 8 * k..9 + 8 * k], v.to_bits().to_le_bytes());
            }
            let back = decode_mission(&msg).unwrap();
            assert_eq!(frame_bits(back.geo()), frame_bits(Some(f)));
            if form == Form::Full {
                assert_same(&m, &back);
                assert_eq!(back.identity(), m.identity());
                assert_eq!(encode_mission(&back, Form::Full), msg);
            }
        }
    }
    // Without a frame: one byte None (before the 8-byte identity), and none comes back.
    let m = env_a();
    let msg = encode_mission(&m, Form::Full);
    let p = payload(&msg);
    assert_eq!(p[p.len() - 9], 0);
    assert_eq!(decode_mission(&msg).unwrap().geo(), None);
}

#[test]
fn identity_differs_when_the_frame_differs() {
    let base = GeoFrame::new(38.7369, -9.1427, 30.0, 95.5).unwrap();
    let plain = env_a();
    let a = env_a_framed(base);
    let ids = [
        plain.identity(),
        a.identity(),
        env_a_framed(GeoFrame {
            origin_lat_deg: f64::from_bits(base.origin_lat_deg.to_bits() + 1),
            ..base
        })
        .identity(),
        env_a_framed(GeoFrame {
            origin_lon_deg: -9.1428,
            ..base
        })
        .identity(),
        env_a_framed(GeoFrame {
            rotation_deg: 30.5,
            ..base
        })
        .identity(),
        env_a_framed(GeoFrame {
            home_alt_m: 95.0,
            ..base
        })
        .identity(),
    ];
    for i in 0..ids.len() {
        for j in 0..i {
            assert_ne!(ids[i], ids[j], "missions {i} and {j}");
        }
    }
    // The same frame twice: the same identity, and a plan for one is a plan for the other.
    assert_eq!(env_a_framed(base).identity(), a.identity());
    let plan = plan_86();
    let msg = encode_plan_for(&plan, &a);
    assert_eq!(
        wire::decode_plan_for(&msg, &env_a_framed(base)).unwrap(),
        plan
    );
    // A plan for the frameless mission is not one for the framed mission.
    let msg = encode_plan_for(&plan, &plain);
    assert_eq!(
        wire::decode_plan_for(&msg, &a),
        Err(WireError::WrongMission {
            expected: a.identity(),
            found: plain.identity()
        })
    );
}

#[test]
fn version_1_missions_decode_without_a_frame() {
    // A version-1 message: the version-2 payload of a frameless mission
    // without its last 9 bytes (the frame's None and the identity).
    for m in [env_a(), rich()] {
        let v2 = encode_mission(&m, Form::Full);
        let p = payload(&v2);
        let body = &p[..p.len() - 9];
        let mut v1 = message(1, body);
        v1[4] = 1;
        reseal(&mut v1);
        let back = decode_mission(&v1).unwrap();
        assert_same(&m, &back);
        assert_eq!(back.geo(), None);
        assert_eq!(back.identity(), m.identity());
        // Anything after the version-1 content is refused, a frame included.
        let mut long = message(1, p);
        long[4] = 1;
        reseal(&mut long);
        assert_eq!(decode_mission(&long).map(|_| ()), Err(WireError::Malformed));
        // And a version-2 message needs its frame field.
        assert_eq!(
            decode_mission(&message(1, body)).map(|_| ()),
            Err(WireError::Malformed)
        );
    }
    // Plans stay version 2 only.
    let mut plan = encode_plan(&plan_86(), 16, 16);
    plan[4] = 1;
    reseal(&mut plan);
    assert_eq!(
        wire::decode_plan(&plan),
        Err(WireError::UnsupportedVersion { got: 1 })
    );
}

#[test]
fn bad_frames_in_messages_are_named() {
    let good = encode_mission(
        &env_a_framed(GeoFrame::new(10.0, 20.0, 0.0, 0.0).unwrap()),
        Form::Full,
    );
    let p = payload(&good).to_vec();
    // The four f64 of the frame, before the 8-byte identity.
    let at = p.len() - 8 - 32;
    let with = |k: usize, v: f64| {
        let mut q = p.clone();
        q[at + 8 * k..at + 8 * k + 8].copy_from_slice(&v.to_bits().to_le_bytes());
        decode_mission(&message(1, &q)).map(|_| ())
    };
    with(0, 45.0).unwrap();
    assert_eq!(
        with(0, 89.75),
        Err(WireError::InvalidFrame(GeoError::Latitude {
            value: 89.75,
            limit: 89.5
        }))
    );
    assert!(matches!(
        with(0, f64::NAN),
        Err(WireError::InvalidFrame(GeoError::Latitude { .. }))
    ));
    assert_eq!(
        with(1, -180.5),
        Err(WireError::InvalidFrame(GeoError::Longitude {
            value: -180.5
        }))
    );
    assert_eq!(
        with(2, f64::INFINITY),
        Err(WireError::InvalidFrame(GeoError::Rotation {
            value: f64::INFINITY
        }))
    );
    let e = with(3, 2e5).unwrap_err();
    assert_eq!(
        e,
        WireError::InvalidFrame(GeoError::HomeAltitude {
            value: 2e5,
            limit: 100_000.0
        })
    );
    assert!(e.to_string().contains("home altitude 200000 m"), "{e}");
    // An Option tag other than 0 / 1, and a frame cut short.
    let mut q = p.clone();
    q[at - 1] = 2;
    assert_eq!(
        decode_mission(&message(1, &q)).map(|_| ()),
        Err(WireError::Malformed)
    );
    assert_eq!(
        decode_mission(&message(1, &p[..p.len() - 1])).map(|_| ()),
        Err(WireError::Malformed)
    );
}

#[test]
fn mission_worst_case_counts_the_frame() {
    // Version 1's worst case plus the frame: one Option tag and four f64.
    assert_eq!(
        Kind::Mission.max_payload(),
        Kind::MissionCompact.max_payload()
    );
    assert_eq!(
        wire::MISSION_MAX_BYTES,
        wire::ENVELOPE_BYTES + Kind::Mission.max_payload()
    );
    // The frame adds exactly 33 bytes to a frameless message's 1.
    let plain = encode_mission(&env_a(), Form::Full);
    let framed = encode_mission(
        &env_a_framed(GeoFrame::new(1.0, 2.0, 3.0, 4.0).unwrap()),
        Form::Full,
    );
    assert_eq!(framed.len(), plain.len() + 32);
}

// ---------------------------------------------------------------------------
// Knowledge snapshots with revisions (format version 3) and plan deltas
// ---------------------------------------------------------------------------

/// Revisions of `revs.len()` UAVs.
fn revisions(revs: &[u32]) -> Revisions {
    let mut r = Revisions::initial(revs.len());
    r.rev[..revs.len()].copy_from_slice(revs);
    r
}

fn encode_knowledge_revised(s: &KnowledgeSnapshot, r: &Revisions) -> Vec<u8> {
    let mut buf = vec![0u8; wire::KNOWLEDGE_MAX_BYTES];
    let n = wire::encode_knowledge_revised(s, r, &mut buf).unwrap();
    buf.truncate(n);
    buf
}

fn path(cells: &[u16]) -> nartplan_core::path::Path {
    nartplan_core::path::Path::from_slice(cells).unwrap()
}

/// UAV 0 from step 5 on (revision 2 replacing 1), UAV 2 whole (revision 1 replacing 0).
fn sample_delta() -> wire::PlanDeltaMessage {
    let mut d = wire::PlanDeltaMessage::new();
    d.mission = ID;
    d.width = 16;
    d.height = 16;
    d.n_uavs = 3;
    d.entries
        .push(PathDelta {
            uav: 0,
            revision: 2,
            base: 1,
            from: 5,
            cells: path(&[21, 22, 200]),
        })
        .unwrap();
    d.entries
        .push(PathDelta {
            uav: 2,
            revision: 1,
            base: 0,
            from: 0,
            cells: path(&[0, 1, 17]),
        })
        .unwrap();
    d
}

fn encode_delta(d: &wire::PlanDeltaMessage) -> Vec<u8> {
    let mut buf = vec![0u8; wire::PLAN_DELTA_MAX_BYTES];
    let n = wire::encode_plan_delta(d, &mut buf).unwrap();
    buf.truncate(n);
    buf
}

fn decode_delta(bytes: &[u8]) -> Result<Box<wire::PlanDeltaMessage>, WireError> {
    let mut d = Box::new(wire::PlanDeltaMessage::new());
    wire::decode_plan_delta(bytes, &mut d)?;
    Ok(d)
}

#[test]
fn knowledge_with_revisions_is_version_2_then_the_revisions() {
    let m = env_a();
    let k = pattern_knowledge(3, 256);
    let s = wire::snapshot(&k, m.identity(), 1, 3, 256, 40, 17, 12).unwrap();
    let v2 = encode_knowledge(&s);
    let r = revisions(&[1, 300, 0]);
    let v3 = encode_knowledge_revised(&s, &r);
    // Header: version 3; payload: version 2's, then count 3 and the varints
    // 1, 300 = 0b10_0101100 -> 0xAC 0x02, 0.
    assert_eq!(v2[4], 2);
    assert_eq!(v3[4], 3);
    assert_eq!(v3[5], Kind::Knowledge as u8);
    assert_eq!(
        payload(&v3),
        &[payload(&v2), &[3u8, 1, 0xAC, 0x02, 0][..]].concat()[..]
    );
    // Both decoders read both versions.
    let mut back = Box::new(KnowledgeSnapshot::new());
    let mut rb = revisions(&[9, 9, 9, 9]);
    wire::decode_knowledge_revised(&v3, &mut back, &mut rb).unwrap();
    assert_eq!((*back == s, rb), (true, r));
    wire::decode_knowledge_revised_for(&v3, &m, &mut back, &mut rb).unwrap();
    assert_eq!((*back == s, rb), (true, r));
    assert_eq!(*decode_knowledge(&v3).unwrap(), s);
    let mut out = Box::new(KnowledgeSnapshot::new());
    wire::decode_knowledge_for(&v3, &m, &mut out).unwrap();
    assert_eq!(*out, s);
    // A version-2 snapshot has no revisions: every path at revision 0.
    wire::decode_knowledge_revised_for(&v2, &m, &mut back, &mut rb).unwrap();
    assert_eq!((*back == s, rb), (true, Revisions::new()));
    assert_eq!(rb.get(1), 0);
    // Unchanged: version 2 bytes are what they were (the version-2 tests above).
    assert_eq!(v2.len() + 5, v3.len());
}

#[test]
fn bad_revisions_get_exact_errors() {
    let m = env_a();
    let k = pattern_knowledge(3, 256);
    let s = wire::snapshot(&k, m.identity(), 1, 3, 256, 40, 17, 12).unwrap();
    let mut buf = vec![0u8; wire::KNOWLEDGE_MAX_BYTES];
    // More revisions than agents cannot be encoded.
    assert_eq!(
        wire::encode_knowledge_revised(&s, &revisions(&[0, 0, 0, 0]), &mut buf),
        Err(WireError::RevisionCountMismatch {
            got: 4,
            expected: 3
        })
    );
    let v2 = encode_knowledge(&s);
    let with_tail = |tail: &[u8]| {
        let mut msg = message(4, &[payload(&v2), tail].concat());
        msg[4] = 3;
        reseal(&mut msg);
        msg
    };
    let mut out = Box::new(KnowledgeSnapshot::new());
    let mut r = Revisions::new();
    // Four revisions in a team of three agents.
    assert_eq!(
        wire::decode_knowledge_revised(&with_tail(&[4, 0, 0, 0, 0]), &mut out, &mut r),
        Err(WireError::RevisionCountMismatch {
            got: 4,
            expected: 3
        })
    );
    // Two revisions where the mission has three UAVs: fine alone, not for the mission.
    let two = with_tail(&[2, 5, 6]);
    wire::decode_knowledge_revised(&two, &mut out, &mut r).unwrap();
    assert_eq!(r.as_slice(), &[5, 6]);
    let before = r;
    assert_eq!(
        wire::decode_knowledge_revised_for(&two, &m, &mut out, &mut r),
        Err(WireError::RevisionCountMismatch {
            got: 2,
            expected: 3
        })
    );
    assert_eq!(r, before, "left as it was on error");
    // 17 revisions exceed the capacity of a team.
    let mut many = vec![17u8];
    many.extend([0u8; 17]);
    assert_eq!(
        wire::decode_knowledge_revised(&with_tail(&many), &mut out, &mut r),
        Err(WireError::Invalid(Error::CapacityExceeded {
            what: Item::PlanPaths,
            limit: MAX_AGENTS,
            requested: 17
        }))
    );
    // A revision above u32::MAX (varint of 2^32 = 0x80 x4 0x10), a missing
    // revision, and a version-3 header on a version-2 payload are malformed.
    for tail in [&[1u8, 0x80, 0x80, 0x80, 0x80, 0x10][..], &[3, 1, 2], &[]] {
        assert_eq!(
            wire::decode_knowledge_revised(&with_tail(tail), &mut out, &mut r),
            Err(WireError::Malformed),
            "{tail:?}"
        );
    }
    // Version 2 with a tail: bytes left over.
    let mut v2_tail = message(4, &[payload(&v2), &[0u8][..]].concat());
    reseal(&mut v2_tail);
    assert_eq!(
        decode_knowledge(&v2_tail).unwrap_err(),
        WireError::Malformed
    );
    // Version 4 of a knowledge snapshot is not read.
    let mut v4 = with_tail(&[0]);
    v4[4] = 4;
    reseal(&mut v4);
    assert_eq!(
        decode_knowledge(&v4).unwrap_err(),
        WireError::UnsupportedVersion { got: 4 }
    );
}

#[test]
fn plan_delta_layout_and_round_trip() {
    let d = sample_delta();
    let msg = encode_delta(&d);
    assert_eq!(&msg[..6], b"NART\x01\x05");
    let mut expected = ID.to_le_bytes().to_vec();
    // width 16, height 16, 3 UAVs, 2 entries;
    // uav 0, revision 2, base 1, from 5, 3 cells 21 22 200 (0xC8 0x01);
    // uav 2, revision 1, base 0, from 0, 3 cells 0 1 17.
    expected.extend([16, 16, 3, 2]);
    expected.extend([0, 2, 1, 5, 3, 21, 22, 0xC8, 0x01]);
    expected.extend([2, 1, 0, 0, 3, 0, 1, 17]);
    assert_eq!(payload(&msg), &expected[..]);
    assert_eq!(*decode_delta(&msg).unwrap(), d);
    // For a mission: the grid, the team and the identity.
    let m = env_a();
    let mut mine = d.clone();
    mine.mission = m.identity();
    let msg = encode_delta(&mine);
    let mut out = Box::new(wire::PlanDeltaMessage::new());
    wire::decode_plan_delta_for(&msg, &m, &mut out).unwrap();
    assert_eq!(*out, mine);
    assert_eq!(
        wire::decode_plan_delta_for(&encode_delta(&d), &m, &mut out),
        Err(WireError::WrongMission {
            expected: m.identity(),
            found: ID
        })
    );
    let mut two = mine.clone();
    two.n_uavs = 4;
    assert_eq!(
        wire::decode_plan_delta_for(&encode_delta(&two), &m, &mut out),
        Err(WireError::UavOutOfRange { uav: 4, n_uavs: 3 })
    );
    let mut wide = mine.clone();
    // (Narrower, not wider: a 17 x 16 grid exceeds the `small` capacity.)
    wide.width = 15;
    assert_eq!(
        wire::decode_plan_delta_for(&encode_delta(&wide), &m, &mut out),
        Err(WireError::GridMismatch {
            got: 15 * 16,
            expected: 256
        })
    );
    // An empty delta (nothing changed) is a message too: 8 + 4 bytes.
    let mut empty = d.clone();
    empty.entries.clear();
    assert_eq!(
        encode_delta(&empty).len(),
        wire::ENVELOPE_BYTES + 8 + 4,
        "identity, width, height, UAVs, 0 entries"
    );
}

#[test]
fn bad_plan_deltas_get_exact_errors() {
    let head = |n_uavs: u8, entries: u8| {
        let mut p = ID.to_le_bytes().to_vec();
        p.extend([16, 16, n_uavs, entries]);
        p
    };
    let dec = |p: &[u8]| decode_delta(&message(5, p)).map(|_| ());
    let ok = [&head(3, 1)[..], &[1, 2, 1, 5, 1, 7]].concat();
    dec(&ok).unwrap();
    let cases: Vec<(Vec<u8>, WireError)> = vec![
        (
            [&head(3, 1)[..], &[3, 2, 1, 5, 1, 7]].concat(),
            WireError::UavOutOfRange { uav: 3, n_uavs: 3 },
        ),
        (
            [&head(3, 2)[..], &[1, 2, 1, 5, 1, 7], &[1, 3, 2, 5, 1, 7]].concat(),
            WireError::DeltaOrder { uav: 1 },
        ),
        (
            [&head(3, 2)[..], &[2, 2, 1, 5, 1, 7], &[0, 3, 2, 5, 1, 7]].concat(),
            WireError::DeltaOrder { uav: 0 },
        ),
        (
            [&head(3, 1)[..], &[1, 2, 2, 5, 1, 7]].concat(),
            WireError::RevisionNotNewer {
                uav: 1,
                revision: 2,
                base: 2,
            },
        ),
        (
            [&head(3, 1)[..], &[1, 2, 1, 0, 0]].concat(),
            WireError::Invalid(Error::EmptyPath { uav: 1 }),
        ),
        // Cell 256 (0x80 0x02) is off a 16 x 16 grid: (0, 16).
        (
            [&head(3, 1)[..], &[1, 2, 1, 5, 1, 0x80, 0x02]].concat(),
            WireError::Invalid(Error::CellOffGrid {
                x: 0,
                y: 16,
                width: 16,
                height: 16,
            }),
        ),
        (
            {
                let mut p = ID.to_le_bytes().to_vec();
                p.extend([0, 16, 3, 0]);
                p
            },
            WireError::Invalid(Error::EmptyGrid),
        ),
        (
            [&head(17, 0)[..]].concat(),
            WireError::Invalid(Error::CapacityExceeded {
                what: Item::PlanPaths,
                limit: MAX_AGENTS,
                requested: 17,
            }),
        ),
        // Bytes after the last entry; an entry cut short.
        ([&ok[..], &[0]].concat(), WireError::Malformed),
        (ok[..ok.len() - 1].to_vec(), WireError::Malformed),
    ];
    for (p, e) in cases {
        assert_eq!(dec(&p), Err(e), "{p:?}");
    }
    // from + cells beyond MAX_STEPS: from = MAX_STEPS, one cell.
    let from = MAX_STEPS as u16;
    let mut p = head(3, 1);
    p.extend([1, 2, 1]);
    p.extend([(from & 0x7F) as u8 | 0x80, (from >> 7) as u8]);
    p.extend([1, 7]);
    assert_eq!(
        dec(&p),
        Err(WireError::Invalid(Error::CapacityExceeded {
            what: Item::PathSteps,
            limit: MAX_STEPS,
            requested: MAX_STEPS + 1
        }))
    );
    // 17 entries exceed a team's capacity.
    let mut p = head(16, 17);
    for u in 0..17u8 {
        p.extend([u, 2, 1, 5, 1, 7]);
    }
    assert_eq!(
        dec(&p),
        Err(WireError::Invalid(Error::CapacityExceeded {
            what: Item::PlanPaths,
            limit: MAX_AGENTS,
            requested: 17
        }))
    );
    // The encoder refuses what the decoder would.
    let mut d = sample_delta();
    d.entries[1].base = 1;
    let mut buf = vec![0u8; wire::PLAN_DELTA_MAX_BYTES];
    assert_eq!(
        wire::encode_plan_delta(&d, &mut buf),
        Err(WireError::RevisionNotNewer {
            uav: 2,
            revision: 1,
            base: 1
        })
    );
}

#[test]
#[cfg_attr(miri, ignore = "large messages")]
fn worst_case_sizes_hold_for_revisions_and_deltas() {
    // Knowledge: MAX_AGENTS agents x MAX_CELLS cells, every revision u32::MAX (5-byte varints).
    let k = pattern_knowledge(MAX_AGENTS, MAX_CELLS);
    let s = wire::snapshot(
        &k,
        ID,
        0,
        MAX_AGENTS,
        MAX_CELLS,
        u16::MAX,
        u16::MAX,
        u16::MAX,
    )
    .unwrap();
    let r = revisions(&[u32::MAX; MAX_AGENTS]);
    let msg = encode_knowledge_revised(&s, &r);
    // Version 2's worst case + a count byte + 5 bytes per revision.
    assert_eq!(msg.len(), encode_knowledge(&s).len() + 1 + 5 * MAX_AGENTS);
    // (A u16 varint of the cell count takes at most 3 bytes, 4096 takes 2.)
    assert!(msg.len() <= wire::KNOWLEDGE_MAX_BYTES);
    assert_eq!(*decode_knowledge(&msg).unwrap(), s);
    // Delta: every UAV, revisions u32::MAX, from = 0, MAX_STEPS cells >= 128.
    let side: u16 = if cfg!(feature = "small") { 16 } else { 64 };
    let mut d = wire::PlanDeltaMessage::new();
    d.mission = ID;
    d.width = side;
    d.height = side;
    d.n_uavs = MAX_AGENTS as u8;
    let cells: Vec<u16> = (0..MAX_STEPS as u16)
        .map(|s| MAX_CELLS as u16 - 1 - s)
        .collect();
    for u in 0..MAX_AGENTS as u8 {
        d.entries
            .push(PathDelta {
                uav: u,
                revision: u32::MAX,
                base: u32::MAX - 1,
                from: 0,
                cells: path(&cells),
            })
            .unwrap();
    }
    let msg = encode_delta(&d);
    assert!(msg.len() <= wire::PLAN_DELTA_MAX_BYTES);
    assert_eq!(*decode_delta(&msg).unwrap(), d);
    const { assert!(wire::MAX_MESSAGE_BYTES >= wire::PLAN_DELTA_MAX_BYTES) };
    const { assert!(wire::MAX_MESSAGE_BYTES >= wire::KNOWLEDGE_MAX_BYTES) };
    println!(
        "knowledge (v3) {} B, plan delta {} B, any message {} B",
        wire::KNOWLEDGE_MAX_BYTES,
        wire::PLAN_DELTA_MAX_BYTES,
        wire::MAX_MESSAGE_BYTES
    );
}
