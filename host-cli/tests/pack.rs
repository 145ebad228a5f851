//! `nartplan pack` / `unpack`: mission TOML -> binary -> TOML gives the same
//! metrics; plans round-trip; damaged files fail with a clear message.

use std::path::{Path, PathBuf};
use std::process::Output;

use assert_cmd::Command;

fn bin() -> Command {
    Command::cargo_bin("nartplan").expect("binary")
}

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples")
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("nartplan-pack-tests");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

#[track_caller]
fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn p(x: &Path) -> &str {
    x.to_str().unwrap()
}

#[test]
fn mission_round_trip_keeps_the_metrics() {
    for env in ["env-a", "env-b"] {
        let toml = examples().join(format!("{env}.toml"));
        let plan = examples().join(format!("{env}.plan.json"));
        let bin_file = scratch(&format!("{env}.bin"));
        let back = scratch(&format!("{env}.back.toml"));
        ok(&run(&["pack", p(&toml), "-o", p(&bin_file)]));
        let bytes = std::fs::read(&bin_file).unwrap();
        assert_eq!(&bytes[..4], b"NART");
        ok(&run(&["unpack", p(&bin_file), "-o", p(&back)]));
        let before = ok(&run(&["eval", p(&toml), p(&plan), "--json"]));
        let after = ok(&run(&["eval", p(&back), p(&plan), "--json"]));
        assert_eq!(before, after, "{env}: metrics differ after pack/unpack");
        // Packing the unpacked file gives the same bytes.
        let again = scratch(&format!("{env}.again.bin"));
        ok(&run(&["pack", p(&back), "-o", p(&again)]));
        assert_eq!(std::fs::read(&again).unwrap(), bytes, "{env}");
    }
}

#[test]
fn env_a_mission_is_small() {
    let out = scratch("env-a-size.bin");
    ok(&run(&[
        "pack",
        p(&examples().join("env-a.toml")),
        "-o",
        p(&out),
    ]));
    // A uniform map is one value: the whole env-A mission fits one LoRa frame.
    assert!(std::fs::metadata(&out).unwrap().len() < 255);
}

#[test]
fn compact_mission_is_smaller_and_close() {
    let toml = examples().join("env-b.toml");
    let plan = examples().join("env-b.plan.json");
    let full = scratch("env-b-full.bin");
    let compact = scratch("env-b-compact.bin");
    ok(&run(&["pack", p(&toml), "-o", p(&full)]));
    ok(&run(&["pack", p(&toml), "-o", p(&compact), "--compact"]));
    let (nf, nc) = (
        std::fs::metadata(&full).unwrap().len(),
        std::fs::metadata(&compact).unwrap().len(),
    );
    assert!(nc < nf, "{nc} >= {nf}");
    let back = scratch("env-b-compact.toml");
    ok(&run(&["unpack", p(&compact), "-o", p(&back)]));
    let text = std::fs::read_to_string(&back).unwrap();
    assert!(text.contains("compact"), "{text}");
    let m1: serde_json::Value =
        serde_json::from_str(&ok(&run(&["eval", p(&toml), p(&plan), "--json"]))).unwrap();
    let m2: serde_json::Value =
        serde_json::from_str(&ok(&run(&["eval", p(&back), p(&plan), "--json"]))).unwrap();
    // Each POC value drops by at most max_poc * 2^-16: TPOC (percent) by well under 0.01.
    let (a, b) = (m1["TPOC"].as_f64().unwrap(), m2["TPOC"].as_f64().unwrap());
    assert!(b <= a + 1e-6 && a - b < 0.01, "TPOC {a} -> {b}");
}

#[test]
fn plan_round_trip() {
    let toml = examples().join("env-a.toml");
    let plan = examples().join("env-a.plan.json");
    let out = scratch("plan.bin");
    ok(&run(&[
        "pack",
        p(&plan),
        "--mission",
        p(&toml),
        "-o",
        p(&out),
    ]));
    let json_file = scratch("plan.back.json");
    ok(&run(&[
        "unpack",
        p(&out),
        "--mission",
        p(&toml),
        "-o",
        p(&json_file),
    ]));
    let before = ok(&run(&["eval", p(&toml), p(&plan), "--json"]));
    let after = ok(&run(&["eval", p(&toml), p(&json_file), "--json"]));
    assert_eq!(before, after);
    // Without the mission: the UAV paths alone, same cells.
    let text = ok(&run(&["unpack", p(&out)]));
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let orig: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    let uavs = |v: &serde_json::Value| -> Vec<serde_json::Value> {
        v["agents"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|a| a["kind"] == "uav")
            .map(|a| a["cells"].clone())
            .collect()
    };
    assert_eq!(uavs(&v), uavs(&orig));
}

#[test]
fn plan_needs_its_mission() {
    let o = run(&[
        "pack",
        p(&examples().join("env-a.plan.json")),
        "-o",
        p(&scratch("x.bin")),
    ]);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("--mission"), "{e}");
}

#[test]
fn damaged_files_are_rejected_clearly() {
    let good = scratch("good.bin");
    ok(&run(&[
        "pack",
        p(&examples().join("env-a.toml")),
        "-o",
        p(&good),
    ]));
    let bytes = std::fs::read(&good).unwrap();
    let cases: [(&str, Vec<u8>, &str); 4] = [
        (
            "flipped.bin",
            {
                let mut b = bytes.clone();
                b[20] ^= 0x04;
                b
            },
            "CRC mismatch",
        ),
        ("short.bin", bytes[..bytes.len() - 3].to_vec(), "truncated"),
        ("text.bin", b"[grid]\nwidth = 3\n".to_vec(), "bad magic"),
        (
            "version.bin",
            {
                let mut b = bytes.clone();
                b[4] = 7;
                b
            },
            "version 7 is not supported",
        ),
    ];
    for (name, data, expect) in cases {
        let f = scratch(name);
        std::fs::write(&f, &data).unwrap();
        let o = run(&["unpack", p(&f)]);
        assert!(!o.status.success(), "{name} accepted");
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains(expect) && e.contains(name), "{name}: {e}");
    }
}

#[test]
fn geo_frame_survives_pack_and_unpack() {
    // Env A placed on Earth, with values whose decimal forms are long: the
    // frame must come back exactly, and the message must carry it.
    let base = std::fs::read_to_string(examples().join("env-a.toml")).unwrap();
    let toml = scratch("geo.toml");
    let frame = "\n[geo]\norigin = [38.7369123456789, -9.1427]\nrotation_deg = 30.000000000000004\nhome_alt_m = 95.5\n";
    std::fs::write(&toml, format!("{base}{frame}")).unwrap();
    let bin_file = scratch("geo.bin");
    let back = scratch("geo.back.toml");
    ok(&run(&["pack", p(&toml), "-o", p(&bin_file)]));
    let bytes = std::fs::read(&bin_file).unwrap();
    // Version 2; the payload ends (before the CRC) with Some and four f64 LE,
    // then the mission's 8-byte identity.
    assert_eq!(bytes[4], 2);
    let n = bytes.len() - 4 - 8;
    let tail = &bytes[n - 33..n];
    assert_eq!(tail[0], 1);
    for (k, v) in [38.7369123456789f64, -9.1427, 30.000000000000004, 95.5]
        .iter()
        .enumerate()
    {
        assert_eq!(tail[1 + 8 * k..9 + 8 * k], v.to_le_bytes(), "value {k}");
    }
    ok(&run(&["unpack", p(&bin_file), "-o", p(&back)]));
    let t: toml::Table = std::fs::read_to_string(&back).unwrap().parse().unwrap();
    let geo = t["geo"].as_table().unwrap();
    let origin = geo["origin"].as_array().unwrap();
    assert_eq!(origin[0].as_float(), Some(38.7369123456789));
    assert_eq!(origin[1].as_float(), Some(-9.1427));
    assert_eq!(geo["rotation_deg"].as_float(), Some(30.000000000000004));
    assert_eq!(geo["home_alt_m"].as_float(), Some(95.5));
    // Packing the unpacked file gives the same bytes (the same mission identity too).
    let again = scratch("geo.again.bin");
    ok(&run(&["pack", p(&back), "-o", p(&again)]));
    assert_eq!(std::fs::read(&again).unwrap(), bytes);
    // A frameless mission unpacks without a [geo] table.
    let plain_bin = scratch("plain.bin");
    let plain_back = scratch("plain.back.toml");
    ok(&run(&[
        "pack",
        p(&examples().join("env-a.toml")),
        "-o",
        p(&plain_bin),
    ]));
    ok(&run(&["unpack", p(&plain_bin), "-o", p(&plain_back)]));
    let t: toml::Table = std::fs::read_to_string(&plain_back)
        .unwrap()
        .parse()
        .unwrap();
    assert!(!t.contains_key("geo"));
}
