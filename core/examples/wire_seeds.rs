//! Writes the seed corpus of the fuzz targets (`fuzz/corpus/<target>/`): a few
//! valid messages of every kind (a mission with a geographic frame among them), and for the payload-driven targets their
//! payloads.
//!
//!     cargo run -p nartplan-core --example wire_seeds -- fuzz/corpus

use nartplan_core::geo::GeoFrame;
use nartplan_core::poc::ENV_B_COMPONENTS;
use nartplan_core::revision::{PathDelta, Revisions};
use nartplan_core::wire::{self, Form};
use nartplan_core::{Knowledge, Mission, MissionBuilder, Plan, PocSource, UseCase};
use std::path::Path;

fn main() {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "fuzz/corpus".into());
    let dir = Path::new(&dir);
    let write = |target: &str, name: &str, bytes: &[u8]| {
        let d = dir.join(target);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join(name), bytes).unwrap();
    };
    let payload = |msg: &[u8]| msg[wire::HEADER_BYTES..msg.len() - wire::CRC_BYTES].to_vec();
    let mut buf = vec![0u8; wire::MAX_MESSAGE_BYTES];

    // Missions: env A (uniform), and a masked env-B map with entities, both forms.
    let mut a = MissionBuilder::new(16, 16, 200.0);
    a.cooperation = UseCase::Mug.cooperation();
    a.uav().unwrap().uav().unwrap().uav().unwrap();
    let mut valid = vec![true; 64];
    valid[27] = false;
    let mut b = MissionBuilder::new(8, 8, 100.0);
    b.valid = Some(&valid);
    b.poc = PocSource::Mixture {
        components: &ENV_B_COMPONENTS[..2],
        total: 0.5,
    };
    b.cooperation = UseCase::MobileEntity2.cooperation();
    b.uav_at(1, 1)
        .unwrap()
        .uav()
        .unwrap()
        .static_entity(4, 4)
        .unwrap();
    b.mobile_entity().unwrap();
    let mut env_a = Box::new(Mission::new());
    a.build_into(&mut env_a).unwrap();
    // Env A placed on Earth: the mission message carries its frame.
    let mut geo = a.clone();
    geo.geo_frame(GeoFrame::new(38.7369, -9.1427, 30.0, 95.5).unwrap());
    for (name, builder) in [("env-a", &a), ("masked", &b), ("geo", &geo)] {
        let mut m = Box::new(Mission::new());
        builder.build_into(&mut m).unwrap();
        for (form, tag, kind) in [(Form::Full, "full", 0u8), (Form::Compact, "compact", 1u8)] {
            let n = wire::encode_mission(&m, form, &mut buf).unwrap();
            write("envelope", &format!("mission-{name}-{tag}"), &buf[..n]);
            let mut p = vec![kind];
            p.extend(payload(&buf[..n]));
            write("decode_mission", &format!("{name}-{tag}"), &p);
        }
    }

    // Plans.
    let plans = [
        Plan::from_slices(&[&[0, 1, 2, 18], &[255, 254], &[17]]).unwrap(),
        Plan::from_slices(&[&[9, 10, 11, 3]]).unwrap(),
    ];
    for (i, p) in plans.iter().enumerate() {
        let n = wire::encode_plan(p, &env_a, &mut buf).unwrap();
        write("envelope", &format!("plan-{i}"), &buf[..n]);
        write("decode_plan", &format!("plan-{i}"), &payload(&buf[..n]));
    }

    // Knowledge snapshots.
    let mut k = Box::new(Knowledge::new());
    for i in 0..3 {
        for n in 0..3 {
            for c in 0..16 {
                k.hc[i][n][c] = ((i + 2 * n + c) % 4) as u8;
            }
        }
    }
    for agent in 0..2 {
        let s = wire::snapshot(&k, env_a.identity(), agent, 3, 16, 20, 7, 3).unwrap();
        let n = wire::encode_knowledge(&s, &mut buf).unwrap();
        write("envelope", &format!("knowledge-{agent}"), &buf[..n]);
        write(
            "decode_knowledge",
            &format!("knowledge-{agent}"),
            &payload(&buf[..n]),
        );
    }
    // Knowledge snapshots with revisions (format version 3).
    for agent in 0..2 {
        let s = wire::snapshot(&k, env_a.identity(), agent, 3, 16, 20, 7, 3).unwrap();
        let mut r = Revisions::initial(3);
        r.rev[..3].copy_from_slice(&[agent as u32, 7, 300]);
        let n = wire::encode_knowledge_revised(&s, &r, &mut buf).unwrap();
        write("envelope", &format!("knowledge-v3-{agent}"), &buf[..n]);
        write(
            "decode_knowledge",
            &format!("knowledge-v3-{agent}"),
            &payload(&buf[..n]),
        );
    }

    // Plan deltas: a rest from step 2 on and a whole path; an empty delta.
    let mut d = wire::PlanDeltaMessage::new();
    d.mission = env_a.identity();
    d.width = 16;
    d.height = 16;
    d.n_uavs = 3;
    for (uav, revision, base, from, cells) in [
        (0u8, 2u32, 1u32, 2u16, &[19u16, 20][..]),
        (2, 1, 0, 0, &[17, 18, 34]),
    ] {
        d.entries
            .push(PathDelta {
                uav,
                revision,
                base,
                from,
                cells: nartplan_core::path::Path::from_slice(cells).unwrap(),
            })
            .unwrap();
    }
    let n = wire::encode_plan_delta(&d, &mut buf).unwrap();
    write("envelope", "plan-delta-0", &buf[..n]);
    write("decode_plan_delta", "plan-delta-0", &payload(&buf[..n]));
    d.entries.clear();
    let n = wire::encode_plan_delta(&d, &mut buf).unwrap();
    write("decode_plan_delta", "plan-delta-1", &payload(&buf[..n]));
    println!("seeds written under {}", dir.display());
}
