//! Issue 11: what a careless user or an attacker can do with the CLI's
//! files and options. Outputs never go over devices, FIFOs, sockets,
//! directories or the command's own inputs, temporary files are not
//! predictable, an interrupted write leaves the old or the whole new file;
//! inputs are read up to a stated limit; chains, threads, budgets, seeds and
//! export coordinates outside their limits are errors.

use std::os::unix::fs::FileTypeExt as _;
use std::path::{Path, PathBuf};
use std::process::Output;

use assert_cmd::Command;
use serde_json::Value;

fn bin() -> Command {
    Command::cargo_bin("nartplan").expect("binary")
}

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples")
}

fn p(x: &Path) -> &str {
    x.to_str().unwrap()
}

/// A fresh directory holding copies of env A's mission and plan.
fn workdir() -> (tempfile::TempDir, PathBuf, PathBuf) {
    let dir = tempfile::tempdir_in(env!("CARGO_TARGET_TMPDIR")).unwrap();
    let m = dir.path().join("m.toml");
    let plan = dir.path().join("p.json");
    std::fs::copy(examples().join("env-a.toml"), &m).unwrap();
    std::fs::copy(examples().join("env-a.plan.json"), &plan).unwrap();
    (dir, m, plan)
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

#[track_caller]
fn fails_with(args: &[&str], needles: &[&str]) -> String {
    let o = run(args);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!o.status.success(), "{args:?} succeeded");
    // An exit code, not a signal (an abort or a panic=abort would be SIGABRT).
    assert!(
        o.status.code().is_some(),
        "{args:?}: killed by a signal: {err}"
    );
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: stderr {err:?} lacks {n:?}");
    }
    err
}

#[track_caller]
fn ok(o: &Output) -> &Output {
    assert!(
        o.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// A quick plan of `m` to `out`.
fn plan_args<'a>(m: &'a str, out: &'a str) -> Vec<&'a str> {
    vec![
        "plan", m, "--budget", "200", "--chains", "2", "-q", "-o", out,
    ]
}

// ---- 1. One output writer ----

#[test]
fn devices_are_refused_and_untouched() {
    let (_d, m, _) = workdir();
    fails_with(
        &plan_args(p(&m), "/dev/null"),
        &["/dev/null", "character device"],
    );
    let meta = std::fs::metadata("/dev/null").unwrap();
    assert!(meta.file_type().is_char_device());
    // pack (plain write on main) too.
    fails_with(
        &["pack", p(&m), "-o", "/dev/null"],
        &["/dev/null", "character device"],
    );
}

#[test]
fn fifos_sockets_and_directories_are_refused() {
    let (d, m, plan) = workdir();
    let fifo = d.path().join("fifo");
    let st = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(st.success());
    // Refused without opening it (opening a FIFO with no reader would block).
    fails_with(&plan_args(p(&m), p(&fifo)), &["fifo", "FIFO"]);
    fails_with(&["eval", p(&m), p(&plan), "--series", p(&fifo)], &["FIFO"]);
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());

    let sock = d.path().join("sock");
    let _listener = std::os::unix::net::UnixListener::bind(&sock).unwrap();
    fails_with(&["pack", p(&m), "-o", p(&sock)], &["sock", "socket"]);
    assert!(std::fs::metadata(&sock).unwrap().file_type().is_socket());

    let sub = d.path().join("sub");
    std::fs::create_dir(&sub).unwrap();
    fails_with(&plan_args(p(&m), p(&sub)), &["sub", "directory"]);
    fails_with(&["eval", p(&m), p(&plan), "-o", p(&sub)], &["directory"]);
    assert!(sub.is_dir());
}

#[test]
fn an_output_over_an_input_is_refused() {
    let (d, m, plan) = workdir();
    let mission = std::fs::read(&m).unwrap();
    let plan_bytes = std::fs::read(&plan).unwrap();
    let sym = d.path().join("link.json");
    std::os::unix::fs::symlink(&m, &sym).unwrap();
    let hard = d.path().join("hard.json");
    std::fs::hard_link(&m, &hard).unwrap();
    let plan_link = d.path().join("plan-link.csv");
    std::fs::hard_link(&plan, &plan_link).unwrap();
    for out in [&m, &sym, &hard] {
        let o = p(out);
        let needles = ["same file as the input", "m.toml"];
        fails_with(&plan_args(p(&m), o), &needles);
        fails_with(&["pack", p(&m), "-o", o], &needles);
        fails_with(&["eval", p(&m), p(&plan), "--series", o], &needles);
        fails_with(&["eval", p(&m), p(&plan), "-o", o], &needles);
    }
    fails_with(
        &["eval", p(&m), p(&plan), "--series", p(&plan_link)],
        &["same file as the input", "p.json"],
    );
    // unpack -o over its message, render -o over the plan.
    let bin_file = d.path().join("m.bin");
    ok(&run(&["pack", p(&m), "-o", p(&bin_file)]));
    let message = std::fs::read(&bin_file).unwrap();
    fails_with(
        &["unpack", p(&bin_file), "-o", p(&bin_file)],
        &["same file as the input"],
    );
    assert_eq!(std::fs::read(&bin_file).unwrap(), message);
    let svg = d.path().join("p.svg");
    std::fs::hard_link(&plan, &svg).unwrap();
    fails_with(
        &["render", p(&m), p(&plan), "-o", p(&svg)],
        &["same file as the input"],
    );
    // export: a UAV's file that is the plan (a hard link) is refused before
    // any file is written.
    let out = d.path().join("exp");
    std::fs::create_dir(&out).unwrap();
    std::fs::hard_link(&plan, out.join("uav1.waypoints")).unwrap();
    fails_with(
        &[
            "export",
            p(&m),
            p(&plan),
            "--format",
            "wpl",
            "--origin",
            "38.7,-9.1",
            "-o",
            p(&out),
        ],
        &["same file as the input"],
    );
    assert!(!out.join("uav0.waypoints").exists());
    assert_eq!(std::fs::read(&m).unwrap(), mission);
    assert_eq!(std::fs::read(&plan).unwrap(), plan_bytes);
    assert!(std::fs::symlink_metadata(&sym)
        .unwrap()
        .file_type()
        .is_symlink());
}

#[test]
fn two_outputs_naming_one_file_are_refused() {
    let (d, m, plan) = workdir();
    let f = d.path().join("f.out");
    // Neither file exists yet: nothing is written.
    fails_with(
        &["eval", p(&m), p(&plan), "--series", p(&f), "-o", p(&f)],
        &[
            "--series and -o name the same file",
            "f.out",
            "nothing was written",
        ],
    );
    assert!(!f.exists());
    // Through a hard link, the existing file is kept as it was.
    std::fs::write(&f, "old").unwrap();
    let g = d.path().join("g.out");
    std::fs::hard_link(&f, &g).unwrap();
    fails_with(
        &["eval", p(&m), p(&plan), "--series", p(&f), "-o", p(&g)],
        &["--series and -o name the same file"],
    );
    assert_eq!(std::fs::read_to_string(&f).unwrap(), "old");
    // Two files: both written.
    let h = d.path().join("h.out");
    ok(&run(&[
        "eval",
        p(&m),
        p(&plan),
        "--series",
        p(&f),
        "-o",
        p(&h),
    ]));
    assert!(std::fs::read_to_string(&f).unwrap().contains(','));
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&h).unwrap()).unwrap();
    assert!(v["metrics"].is_object());
    // export: two UAVs' files that are one file (a symlink) are refused before any is written.
    let out = d.path().join("exp");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("uav0.waypoints"), "keep").unwrap();
    std::os::unix::fs::symlink("uav0.waypoints", out.join("uav1.waypoints")).unwrap();
    fails_with(
        &[
            "export",
            p(&m),
            p(&plan),
            "--format",
            "wpl",
            "--origin",
            "38.7,-9.1",
            "-o",
            p(&out),
        ],
        &["the uav0 file and the uav1 file name the same file"],
    );
    assert_eq!(
        std::fs::read_to_string(out.join("uav0.waypoints")).unwrap(),
        "keep"
    );
}

/// The effective user id of this process (from /proc).
fn euid() -> u32 {
    std::fs::read_to_string("/proc/self/status")
        .unwrap()
        .lines()
        .find_map(|l| l.strip_prefix("Uid:"))
        .and_then(|v| v.split_whitespace().nth(1)?.parse().ok())
        .unwrap()
}

#[test]
fn a_read_only_target_is_refused_and_kept() {
    use std::os::unix::fs::PermissionsExt as _;
    let (d, m, _) = workdir();
    let out = d.path().join("out.json");
    std::fs::write(&out, "old").unwrap();
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o444)).unwrap();
    fails_with(
        &plan_args(p(&m), p(&out)),
        &["refusing to write", "out.json", "read-only (mode 0444)"],
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "old");
    assert_eq!(
        std::fs::metadata(&out).unwrap().permissions().mode() & 0o777,
        0o444
    );

    // A file of another user that this user may not write (mode 0644,
    // owned by root, written by `nobody` in a directory everyone may write):
    // only testable when running as root, through setpriv.
    let setpriv = Path::new("/usr/bin/setpriv");
    if euid() != 0 || !setpriv.exists() {
        return;
    }
    std::fs::set_permissions(d.path(), std::fs::Permissions::from_mode(0o777)).unwrap();
    std::fs::set_permissions(&m, std::fs::Permissions::from_mode(0o644)).unwrap();
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o644)).unwrap();
    let o = std::process::Command::new(setpriv)
        .args(["--reuid=65534", "--regid=65534", "--clear-groups"])
        .arg(env!("CARGO_BIN_EXE_nartplan"))
        .args(plan_args(p(&m), p(&out)))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    if err.contains("Permission denied") && err.contains("nartplan") && !err.contains("refusing") {
        return; // the binary's own directory is closed to nobody: nothing to test here
    }
    assert!(!o.status.success(), "nobody replaced root's file");
    assert!(
        err.contains("out.json") && err.contains("you may not write it"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "old");
    let meta = std::fs::metadata(&out).unwrap();
    assert_eq!(std::os::unix::fs::MetadataExt::uid(&meta), 0);
}

#[test]
fn planted_symlinks_at_the_old_temporary_names_are_not_followed() {
    let (d, m, _) = workdir();
    let precious = d.path().join("precious.txt");
    std::fs::write(&precious, "precious\n").unwrap();
    // The attack of the issue: the shell's PID is the CLI's after `exec`;
    // both old schemes, `.NAME.tmpPID` (plan) and `.NAME.PID.tmp` (the rest).
    let script = format!(
        "cd '{dir}' && ln -s precious.txt .out.json.tmp$$ && ln -s precious.txt .out.json.$$.tmp && \
         ln -s precious.txt .out.bin.$$.tmp && \
         exec '{bin}' plan '{m}' --budget 200 --chains 2 -q -o out.json",
        dir = d.path().display(),
        bin = assert_cmd::cargo::cargo_bin("nartplan").display(),
        m = m.display()
    );
    let st = std::process::Command::new("sh")
        .args(["-c", &script])
        .status()
        .unwrap();
    assert!(st.success());
    assert_eq!(std::fs::read_to_string(&precious).unwrap(), "precious\n");
    let v: Value =
        serde_json::from_slice(&std::fs::read(d.path().join("out.json")).unwrap()).unwrap();
    assert_eq!(v["format"], "nartplan-plan");
    // The same for pack's writer.
    let script = format!(
        "cd '{dir}' && ln -s precious.txt .out.bin.$$.tmp && exec '{bin}' pack '{m}' -o out.bin",
        dir = d.path().display(),
        bin = assert_cmd::cargo::cargo_bin("nartplan").display(),
        m = m.display()
    );
    let st = std::process::Command::new("sh")
        .args(["-c", &script])
        .status()
        .unwrap();
    assert!(st.success());
    assert_eq!(std::fs::read_to_string(&precious).unwrap(), "precious\n");
    assert_eq!(
        &std::fs::read(d.path().join("out.bin")).unwrap()[..4],
        b"NART"
    );
}

#[test]
fn kill_9_leaves_the_old_or_the_whole_new_file() {
    let (d, m, _) = workdir();
    let out = d.path().join("out.json");
    let old = "{\"old\": true}\n";
    // Kill after growing delays: some before the rename, some after. Each
    // time the file must be the old one or a whole plan file.
    let mut saw_new = false;
    for delay_ms in [0u64, 20, 60, 120, 250, 500, 1000, 2000] {
        std::fs::write(&out, old).unwrap();
        let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("nartplan"))
            .args([
                "plan",
                p(&m),
                "--budget",
                "20000",
                "--chains",
                "2",
                "-q",
                "-o",
            ])
            .arg(&out)
            .stdout(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        let _ = child.kill(); // SIGKILL
        let _ = child.wait();
        let text = std::fs::read_to_string(&out).unwrap();
        if text != old {
            let v: Value = serde_json::from_str(&text).expect("a whole plan file");
            assert_eq!(v["parameters"]["budget"], 20000);
            saw_new = true;
        }
    }
    // Finally a run that is not killed replaces it.
    ok(&run(&[
        "plan",
        p(&m),
        "--budget",
        "20000",
        "--chains",
        "2",
        "-q",
        "-o",
        p(&out),
    ]));
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["format"], "nartplan-plan");
    let _ = saw_new;
}

#[test]
fn dash_o_dash_is_standard_output() {
    let (d, m, plan) = workdir();
    let o = run(&plan_args(p(&m), "-"));
    let v: Value = serde_json::from_slice(&ok(&o).stdout).expect("only the plan file on stdout");
    assert_eq!(v["format"], "nartplan-plan");
    assert!(!d.path().join("-").exists());

    let o = run(&["pack", p(&m), "-o", "-"]);
    assert_eq!(&ok(&o).stdout[..4], b"NART");
    let o = run(&["render", p(&m), p(&plan), "-o", "-"]);
    assert!(String::from_utf8_lossy(&ok(&o).stdout).contains("<svg"));

    let o = run(&["eval", p(&m), p(&plan), "-o", "-"]);
    let v: Value = serde_json::from_slice(&ok(&o).stdout).unwrap();
    assert!(v["metrics"]["J"].is_number());

    let o = run(&["eval", p(&m), p(&plan), "--series", "-"]);
    let csv = String::from_utf8(ok(&o).stdout.clone()).unwrap();
    assert!(csv.starts_with("step,agent,name,"), "{csv}");

    fails_with(
        &["eval", p(&m), p(&plan), "--series", "-", "-o", "-"],
        &["standard output"],
    );
}

#[test]
fn a_replaced_file_keeps_its_mode() {
    use std::os::unix::fs::PermissionsExt as _;
    let (d, m, _) = workdir();
    let out = d.path().join("out.json");
    std::fs::write(&out, "old").unwrap();
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o640)).unwrap();
    ok(&run(&plan_args(p(&m), p(&out))));
    let mode = std::fs::metadata(&out).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o640);
    // No temporary file is left beside it.
    let names: Vec<String> = std::fs::read_dir(d.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.ends_with(".tmp")), "{names:?}");
}

// ---- 2. Bounded inputs ----

// The limits, worked out from the default capacity set (MAX_CELLS 1024,
// MAX_AGENTS 8, MAX_STEPS 256): a mission file 64 KiB + 128 B per cell +
// 1 KiB per agent = 65,536 + 131,072 + 8,192 = 204,800 bytes; a plan file
// 64 KiB + 64 B per agent and step = 65,536 + 131,072 = 196,608 bytes; a
// message the largest of the core (a knowledge snapshot), 8,222 bytes.
// (With the capacities of the build: the formulas above, from the core's
// published sizes.)
const MISSION_LIMIT: usize =
    64 * 1024 + 128 * nartplan_core::MAX_CELLS + 1024 * nartplan_core::MAX_AGENTS;
const PLAN_LIMIT: usize = 64 * 1024 + 64 * nartplan_core::MAX_AGENTS * nartplan_core::MAX_STEPS;
const MESSAGE_LIMIT: usize = nartplan_core::wire::MAX_MESSAGE_BYTES;

#[test]
fn dev_zero_fails_fast_as_mission_plan_and_message() {
    let m = examples().join("env-a.toml");
    fails_with(
        &["plan", "/dev/zero", "-q"],
        &["mission file /dev/zero is larger than 606208 bytes"],
    );
    fails_with(
        &["eval", p(&m), "/dev/zero"],
        &["plan file /dev/zero is larger than 589824 bytes"],
    );
    fails_with(
        &["unpack", "/dev/zero"],
        &[&format!(
            "message /dev/zero is larger than {MESSAGE_LIMIT} bytes"
        )],
    );
    fails_with(
        &["pack", "/dev/zero", "-o", "-"],
        &["/dev/zero is larger than"],
    );
    // A radio file goes through the same reader (not "neither a profile
    // nor a file"); its limit is a mission file's.
    fails_with(
        &["link", "--radio", "/dev/zero", "--distance", "100"],
        &["radio file /dev/zero is larger than 606208 bytes"],
    );
    // A map file's limit, 16 MiB, with its article right.
    fails_with(
        &["grid", "/dev/zero", "--cell", "200"],
        &["area file /dev/zero is larger than 16777216 bytes, the most an area file may hold"],
    );
}

#[test]
fn one_byte_over_the_limit_fails_naming_it_and_at_the_limit_loads() {
    let (d, m, plan) = workdir();
    let mission = std::fs::read_to_string(&m).unwrap();
    // Padded with a comment to exactly the limit: loads.
    let at = d.path().join("at.toml");
    let pad = MISSION_LIMIT - mission.len() - 2;
    std::fs::write(&at, format!("{mission}#{}\n", "x".repeat(pad))).unwrap();
    assert_eq!(
        std::fs::metadata(&at).unwrap().len() as usize,
        MISSION_LIMIT
    );
    ok(&run(&["eval", p(&at), p(&plan)]));
    let over = d.path().join("over.toml");
    std::fs::write(&over, format!("{mission}#{}\n", "x".repeat(pad + 1))).unwrap();
    fails_with(
        &["eval", p(&over), p(&plan)],
        &[&format!("larger than {MISSION_LIMIT} bytes")],
    );

    let plan_text = std::fs::read_to_string(&plan).unwrap();
    let over = d.path().join("over.json");
    let pad = PLAN_LIMIT + 1 - plan_text.len();
    std::fs::write(&over, format!("{plan_text}{}", " ".repeat(pad))).unwrap();
    fails_with(
        &["eval", p(&m), p(&over)],
        &[&format!("larger than {PLAN_LIMIT} bytes")],
    );

    let msg = d.path().join("over.bin");
    std::fs::write(&msg, vec![0u8; MESSAGE_LIMIT + 1]).unwrap();
    fails_with(
        &["unpack", p(&msg)],
        &[&format!("larger than {MESSAGE_LIMIT} bytes")],
    );
    // At the limit it is read and then refused as a message, not for its size.
    std::fs::write(&msg, vec![0u8; MESSAGE_LIMIT]).unwrap();
    let e = fails_with(&["unpack", p(&msg)], &[]);
    assert!(!e.contains("larger than"), "{e}");
}

#[test]
fn a_parse_error_in_a_long_line_gives_a_short_message() {
    let (d, m, plan) = workdir();
    let long = "a".repeat(1_000_000);
    // A type error whose message would echo the 1 MB string.
    let bad = d.path().join("bad.toml");
    std::fs::write(
        &bad,
        format!("[grid]\nwidth = 4\nheight = 3\ncell_m = \"{long}\"\n"),
    )
    .unwrap();
    // A syntax error at the end of a 1 MB line.
    let bad2 = d.path().join("bad2.toml");
    std::fs::write(&bad2, format!("[grid]\nwidth = 4\nheight = 3 {long}\n")).unwrap();
    // The files are over the mission limit too, so check the parser with a
    // line that fits: 150 kB.
    let mid = "b".repeat(150_000);
    let bad3 = d.path().join("bad3.toml");
    std::fs::write(
        &bad3,
        format!("[grid]\nwidth = 4\nheight = 3\ncell_m = \"{mid}\"\n"),
    )
    .unwrap();
    let bad4 = d.path().join("bad4.toml");
    std::fs::write(&bad4, format!("[grid]\nwidth = 4\nheight = 3 {mid}\n")).unwrap();
    for f in [&bad, &bad2, &bad3, &bad4] {
        let e = fails_with(&["eval", p(f), p(&plan)], &[]);
        assert!(e.len() < 600, "{} bytes: {e}", e.len());
    }
    let e = fails_with(&["eval", p(&bad3), p(&plan)], &["line 4", "..."]);
    assert!(e.len() < 600, "{e}");
    let e = fails_with(&["eval", p(&bad4), p(&plan)], &["line 3"]);
    assert!(e.len() < 600, "{e}");

    // JSON: a plan file with a 150 kB bad line.
    let badj = d.path().join("bad.json");
    std::fs::write(
        &badj,
        format!("{{\"format\": \"nartplan-plan\", \"version\": 1 {mid}}}\n"),
    )
    .unwrap();
    let e = fails_with(&["eval", p(&m), p(&badj)], &["line 1", "..."]);
    assert!(e.len() < 600, "{} bytes: {e}", e.len());
    let badj = d.path().join("bad2.json");
    std::fs::write(
        &badj,
        format!("{{\"format\": \"nartplan-plan\", \"agents\": \"{mid}\"}}\n"),
    )
    .unwrap();
    let e = fails_with(&["eval", p(&m), p(&badj)], &[]);
    assert!(e.len() < 600, "{} bytes: {e}", e.len());
}

#[test]
fn too_many_agents_stop_at_the_size_limit() {
    let (d, _, plan) = workdir();
    // 10^5 agents (the 10^6 took 1.66 GB before "too many agents").
    let mut s = String::from("[grid]\nwidth = 4\nheight = 3\n");
    for _ in 0..100_000 {
        s.push_str("[[agent]]\nkind = \"uav\"\n");
    }
    let f = d.path().join("agents.toml");
    std::fs::write(&f, s).unwrap();
    fails_with(
        &["eval", p(&f), p(&plan)],
        &[&format!("larger than {MISSION_LIMIT} bytes")],
    );
}

// ---- 3. Chains and threads ----

#[test]
fn huge_chain_counts_and_thread_counts_are_errors_not_aborts() {
    let m = examples().join("env-a.toml");
    let e = fails_with(
        &["plan", p(&m), "--chains", "4294967295", "-q"],
        &["chains"],
    );
    assert!(!e.contains("memory allocation"), "{e}");
    fails_with(
        &["plan", p(&m), "--threads", "5000", "--budget", "10", "-q"],
        &["--threads", "256"],
    );
    fails_with(&["plan", p(&m), "--threads", "0", "-q"], &["--threads"]);
    fails_with(
        &[
            "experiment",
            "--env",
            "a",
            "--case",
            "mug",
            "--chains",
            "4294967295",
            "-q",
        ],
        &["chains"],
    );
    let plan = examples().join("env-a.plan.json");
    fails_with(
        &[
            "replan",
            p(&m),
            p(&plan),
            "--at",
            "10",
            "--chains",
            "4294967295",
            "-q",
        ],
        &["chains"],
    );
    for t in ["0", "5000"] {
        fails_with(
            &[
                "replan",
                p(&m),
                p(&plan),
                "--at",
                "10",
                "--threads",
                t,
                "-q",
            ],
            &["--threads"],
        );
    }
}

// ---- 4. Nonsense rejected ----

#[test]
fn budget_zero_means_no_cap() {
    let m = examples().join("env-a.toml");
    // Paper schedule with 5 candidates per level: 95 levels x 5 = 475 per
    // chain, 2 chains: 950 candidates, the whole schedule.
    let o = run(&[
        "plan",
        p(&m),
        "--budget",
        "0",
        "--chains",
        "2",
        "--per-level",
        "5",
        "--json",
        "-q",
    ]);
    let v: Value = serde_json::from_slice(&ok(&o).stdout).unwrap();
    assert_eq!(v["parameters"]["budget"], Value::Null);
    assert_eq!(v["candidates"], 950);
    assert_eq!(v["outcome"], "finished");
    let o = run(&[
        "experiment",
        "--env",
        "a",
        "--case",
        "mug",
        "--trials",
        "1",
        "--budget",
        "0",
        "--chains",
        "1",
        "--per-level",
        "5",
        "--json",
        "-q",
    ]);
    let v: Value = serde_json::from_slice(&ok(&o).stdout).unwrap();
    assert_eq!(v["parameters"]["budget"], Value::Null);
}

#[test]
fn seeds_that_would_wrap_are_errors() {
    let base = [
        "experiment",
        "--env",
        "a",
        "--case",
        "mug",
        "--budget",
        "10",
        "-q",
    ];
    let mut a = base.to_vec();
    a.extend(["--seed", "18446744073709551615", "--trials", "3"]);
    fails_with(&a, &["--seed", "--trials", "18446744073709551613"]);
    // The last seed exactly u64::MAX is fine.
    let mut a = base.to_vec();
    a.extend(["--seed", "18446744073709551613", "--trials", "3", "--json"]);
    let v: Value = serde_json::from_slice(&ok(&run(&a)).stdout).unwrap();
    assert_eq!(v["seed"], 18446744073709551613u64);
}

#[test]
fn experiment_trials_past_the_limit_are_errors_before_any_work() {
    let base = [
        "experiment",
        "--env",
        "a",
        "--case",
        "all",
        "--budget",
        "10",
        "-q",
    ];
    for n in ["10001", "4294967295"] {
        let mut a = base.to_vec();
        a.extend(["--trials", n]);
        fails_with(&a, &["--trials", n, "1..=10000"]);
    }
    // A merge input claiming more trials than a run may have is refused too
    // (it would list billions of missing trials).
    let (d, _, _) = workdir();
    let mut a = base.to_vec();
    a.extend(["--trials", "1", "--shard", "1/1"]);
    let mut v: Value = serde_json::from_slice(&ok(&run(&a)).stdout).unwrap();
    v["trials"] = Value::from(4_000_000_000u64);
    let f = d.path().join("big.json");
    std::fs::write(&f, v.to_string()).unwrap();
    fails_with(
        &["experiment", "merge", p(&f)],
        &["big.json", "\"trials\" must be 1 to 10000"],
    );
}

#[test]
fn export_rejects_grids_over_a_pole_and_impossible_altitudes() {
    let (d, m, plan) = workdir();
    let out = d.path().join("out");
    let export = |origin: &str, extra: &[&str]| {
        let mut a = vec![
            "export",
            p(&m),
            p(&plan),
            "--format",
            "wpl",
            "--origin",
            origin,
            "-o",
            p(&out),
        ];
        a.extend(extra);
        a.iter().map(|s| s.to_string()).collect::<Vec<_>>()
    };
    let fail = |args: Vec<String>, needles: &[&str]| {
        let r: Vec<&str> = args.iter().map(String::as_str).collect();
        fails_with(&r, needles);
    };
    // Env A: 16 x 16 cells of 200 m; from the corner its farthest point is
    // 3200 * sqrt(2) = 4525.483 m away, 4525.483 / 110574 = 0.0409272
    // degrees: |LAT| <= 89.5 - 0.0409272 = 89.4590728, shown rounded down
    // (89.4590, itself accepted).
    fail(
        export("89.99,0", &[]),
        &["--origin", "pole", "89.4590 degrees"],
    );
    fail(export("-89.46,0", &[]), &["89.4590 degrees"]);
    fail(export("89.45908,0", &[]), &["89.4590 degrees"]);
    // From the centre: 2262.74 m, |LAT| <= 89.5 - 0.0204636 = 89.4795364.
    fail(export("89.48,0", &["--origin-at", "centre"]), &["89.4795"]);
    assert!(!out.exists(), "nothing written");
    let ok_run = |args: Vec<String>| {
        let r: Vec<&str> = args.iter().map(String::as_str).collect();
        ok(&run(&r));
    };
    ok_run(export("89.45,0", &[]));
    ok_run(export("89.4590,0", &[]));
    ok_run(export("-89.47,0", &["--origin-at", "centre"]));
    // Altitudes.
    fail(
        export("38.7,-9.1", &["--base-alt", "-1e6"]),
        &["--base-alt", "-500"],
    );
    fail(
        export("38.7,-9.1", &["--base-alt", "10001"]),
        &["--base-alt", "10000"],
    );
    fail(export("38.7,-9.1,1e30", &[]), &["altitude", "9000"]);
    fail(export("38.7,-9.1,-501", &[]), &["altitude", "-500"]);
    // Home at -400 m, base -200 m: UAV 0 at 2 m above base, -598 m AMSL.
    fail(
        export("38.7,-9.1,-400", &["--base-alt", "-200"]),
        &["above mean sea level", "-500"],
    );
    fail(export("38.7,181", &[]), &["longitude"]);
    fail(export("91,0", &[]), &["latitude"]);
    fail(export("nan,0", &[]), &["latitude"]);
    ok_run(export("38.7,-9.1,8999", &["--base-alt", "9000"]));
    fails_with(
        &[
            "export",
            p(&m),
            p(&plan),
            "--format",
            "wpl",
            "--origin",
            "38.7,-9.1",
            "-o",
            "-",
        ],
        &["-o -"],
    );
}
