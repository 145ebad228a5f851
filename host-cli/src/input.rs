//! The one reader of every input file of the CLI, with a stated size limit
//! per kind of file, and short parse-error messages.
//!
//! [`read_bytes`] reads at most `limit + 1` bytes (`take`), so `/dev/zero`,
//! a FIFO or pipe that sends too much, or a huge file stops at the limit and
//! fails as soon as it is passed, with the limit in the message, instead of
//! filling memory. (Opening a FIFO waits until a writer opens it, as for
//! any reader: pipes such as `<(cat m.toml)` are inputs too.) The limits of mission and plan
//! files follow the core's capacity constants ([`MAX_CELLS`], [`MAX_AGENTS`],
//! [`MAX_STEPS`]) with a per-cell, per-agent and per-step allowance, so a
//! larger capacity set raises them by itself; a message can be no longer than
//! the core's largest encoded message ([`wire::MAX_MESSAGE_BYTES`]).
//!
//! Parse errors ([`toml_error`], [`json_error`]) give the line and column and
//! at most [`EXCERPT_CHARS`] characters of the offending line (marked `...`
//! where cut), never a whole long line.

use std::io::Read as _;
use std::path::Path;

use anyhow::{anyhow, bail, Context, Result};
use nartplan_core::capacity::{MAX_AGENTS, MAX_CELLS, MAX_STEPS};
use nartplan_core::wire;

/// Bytes of a mission file besides its per-cell and per-agent parts: the
/// fixed tables, comments and layout, bytes.
pub const MISSION_FIXED_BYTES: u64 = 64 * 1024;
/// Allowance per grid cell in a mission file (a `poc.values` entry, a
/// `grid.valid` character, a Gaussian component), bytes; a value written
/// out in full takes under 20.
pub const MISSION_BYTES_PER_CELL: u64 = 128;
/// Allowance per `[[agent]]` table of a mission file, bytes.
pub const MISSION_BYTES_PER_AGENT: u64 = 1024;
/// Largest mission file (or radio file) read, bytes: what the largest
/// mission of this capacity set needs, with room (592 KiB with the default set).
pub const MISSION_FILE_MAX_BYTES: u64 = MISSION_FIXED_BYTES
    + MISSION_BYTES_PER_CELL * MAX_CELLS as u64
    + MISSION_BYTES_PER_AGENT * MAX_AGENTS as u64;

/// Bytes of a plan file besides its cells: metrics, seed, parameters and
/// other keys, bytes.
pub const PLAN_FIXED_BYTES: u64 = 64 * 1024;
/// Allowance per agent and step of a plan file (one `[x, y]` cell: 10 bytes
/// as `nartplan` writes it, about 40 pretty-printed one number a line), bytes.
pub const PLAN_BYTES_PER_STEP: u64 = 64;
/// Largest plan file read, bytes: every agent at every step, with room
/// (576 KiB with the default set).
pub const PLAN_FILE_MAX_BYTES: u64 =
    PLAN_FIXED_BYTES + PLAN_BYTES_PER_STEP * (MAX_AGENTS * MAX_STEPS) as u64;

/// Largest binary message read by `unpack`, bytes: the core's largest
/// encoded message (mission, plan or knowledge snapshot).
pub const MESSAGE_MAX_BYTES: u64 = wire::MAX_MESSAGE_BYTES as u64;

/// Largest map file read by `grid` (GeoJSON areas, no-fly zones and POC
/// points, QGroundControl `.plan` files), bytes (16 MiB: a detailed GIS
/// polygon of several hundred thousand vertices).
pub const MAP_FILE_MAX_BYTES: u64 = 16 * 1024 * 1024;

/// Largest `experiment --json` output read by `experiment merge`, bytes
/// (64 MiB: 10,000 trials of `--case all`, the most `--trials` gives, are
/// about 32 MB).
pub const EXPERIMENT_FILE_MAX_BYTES: u64 = 64 * 1024 * 1024;
/// Most JSON tokens ([`check_json_tokens`]) of an `experiment --json`
/// output: 10,000 trials of `--case all` hold 2.2 million.
pub const EXPERIMENT_FILE_MAX_TOKENS: usize = 3_000_000;
/// Largest `simulate --json` result read (`simulate merge`, `--compare`),
/// bytes: its histograms hold at most a bin per step (a few KB for the
/// paper's missions).
pub const SIMULATE_FILE_MAX_BYTES: u64 = 4 * 1024 * 1024;
/// Most JSON tokens of a `simulate --json` result (every histogram full at
/// the 512-step capacity holds a few thousand).
pub const SIMULATE_FILE_MAX_TOKENS: usize = 100_000;

/// Refuses JSON `text` (of the file `name`, `what`: "a simulate result") of more than `limit`
/// tokens before it is parsed. A token is a `,`, `:`, `[` or `{` outside a
/// string, about one per value or member. A parsed value costs about 200
/// bytes, so a file within its byte limit made of tiny arrays (`[0,0]` 11
/// million times) would take gigabytes; with the limit, memory stays
/// below about `200 * limit` bytes.
pub fn check_json_tokens(text: &str, limit: usize, name: &str, what: &str) -> Result<()> {
    let (mut n, mut in_string, mut escaped) = (0usize, false, false);
    for &b in text.as_bytes() {
        if in_string {
            match b {
                _ if escaped => escaped = false,
                b'\\' => escaped = true,
                b'"' => in_string = false,
                _ => {}
            }
        } else {
            match b {
                b'"' => in_string = true,
                b',' | b':' | b'[' | b'{' => n += 1,
                _ => {}
            }
        }
    }
    if n > limit {
        bail!(
            "{name}: {n} JSON tokens (values and members), more than the {limit} {what} may hold: not a file nartplan wrote"
        );
    }
    Ok(())
}

/// Most characters of an offending line quoted in a parse error.
pub const EXCERPT_CHARS: usize = 80;
/// Most characters of a parser's own message quoted in a parse error.
const MESSAGE_CHARS: usize = 160;

/// Reads the whole of `path`, which must hold at most `limit` bytes; `what`
/// names the kind of file in errors ("mission file"). Fails as soon as the
/// limit is passed, with the limit in the message.
pub fn read_bytes(path: &Path, limit: u64, what: &str) -> Result<Vec<u8>> {
    let shown = path.display();
    // "an area file", "an experiment output", "a mission file".
    let article = match what.chars().next() {
        Some('a' | 'e' | 'i' | 'o' | 'u') => "an",
        _ => "a",
    };
    let too_large = || {
        anyhow!("{what} {shown} is larger than {limit} bytes, the most {article} {what} may hold")
    };
    let file = std::fs::File::open(path).with_context(|| format!("cannot read {what} {shown}"))?;
    if let Ok(meta) = file.metadata() {
        if meta.is_dir() {
            bail!("cannot read {what} {shown}: it is a directory");
        }
        if meta.is_file() && meta.len() > limit {
            return Err(too_large());
        }
    }
    let mut bytes = Vec::new();
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .with_context(|| format!("cannot read {what} {shown}"))?;
    if bytes.len() as u64 > limit {
        return Err(too_large());
    }
    Ok(bytes)
}

/// [`read_bytes`], as UTF-8 text.
pub fn read_text(path: &Path, limit: u64, what: &str) -> Result<String> {
    let bytes = read_bytes(path, limit, what)?;
    String::from_utf8(bytes).map_err(|e| {
        anyhow!(
            "cannot read {what} {}: not UTF-8 text (byte {})",
            path.display(),
            e.utf8_error().valid_up_to()
        )
    })
}

/// `s` cut to at most `max` characters, `...` marking a cut.
fn cut(s: &str, max: usize) -> String {
    if s.chars().count() <= max {
        return s.to_string();
    }
    let mut out: String = s.chars().take(max).collect();
    out.push_str("...");
    out
}

/// Line `line` (1-based) of `text` around column `col` (1-based,
/// characters): at most [`EXCERPT_CHARS`] characters, `...` where cut.
pub fn excerpt(text: &str, line: usize, col: usize) -> String {
    let Some(l) = text.lines().nth(line.saturating_sub(1)) else {
        return String::new();
    };
    let n = l.chars().count();
    if n <= EXCERPT_CHARS {
        return l.to_string();
    }
    let start = col
        .saturating_sub(1)
        .saturating_sub(EXCERPT_CHARS / 2)
        .min(n - EXCERPT_CHARS);
    let body: String = l.chars().skip(start).take(EXCERPT_CHARS).collect();
    format!(
        "{}{body}{}",
        if start > 0 { "..." } else { "" },
        if start + EXCERPT_CHARS < n { "..." } else { "" }
    )
}

/// `head`, then the excerpt of line `line` on a line of its own if it is not empty.
fn with_excerpt(head: String, text: &str, line: usize, col: usize) -> anyhow::Error {
    let ex = excerpt(text, line, col);
    if ex.trim().is_empty() {
        anyhow!("{head}")
    } else {
        anyhow!("{head}\n  | {ex}")
    }
}

/// A short message for a TOML error in `text`: the parser's message (cut),
/// line and column, and an excerpt of the line.
pub fn toml_error(text: &str, e: &toml::de::Error) -> anyhow::Error {
    let msg = cut(e.message().trim_end(), MESSAGE_CHARS);
    let Some(span) = e.span() else {
        return anyhow!("{msg}");
    };
    let start = span.start.min(text.len());
    let before = text.get(..start).unwrap_or("");
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    with_excerpt(
        format!("TOML error at line {line}, column {col}: {msg}"),
        text,
        line,
        col,
    )
}

/// A short message for a JSON error in `text`: the parser's message (cut),
/// line and column, and an excerpt of the line.
pub fn json_error(text: &str, e: &serde_json::Error) -> anyhow::Error {
    let full = e.to_string();
    // serde_json ends its message with " at line L column C"; give that once.
    let msg = full
        .rsplit_once(" at line ")
        .map_or(full.as_str(), |(m, _)| m);
    let msg = cut(msg, MESSAGE_CHARS);
    if e.line() == 0 {
        return anyhow!("JSON error: {msg}");
    }
    with_excerpt(
        format!(
            "JSON error at line {}, column {}: {msg}",
            e.line(),
            e.column()
        ),
        text,
        e.line(),
        e.column(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_follow_the_capacity_set() {
        // Default set: 64 KiB + 128 B x 4096 cells + 1 KiB x 16 agents = 592 KiB;
        // small set: 64 KiB + 128 B x 256 + 1 KiB x 4 = 100 KiB.
        // 64 KiB + 64 B x 16 agents x 512 steps = 576 KiB.
        if MAX_CELLS == 4096 && MAX_AGENTS == 16 && MAX_STEPS == 512 {
            assert_eq!(MISSION_FILE_MAX_BYTES, 592 * 1024);
            assert_eq!(PLAN_FILE_MAX_BYTES, 576 * 1024);
        } else {
            assert_eq!(MISSION_FILE_MAX_BYTES, 100 * 1024);
        }
        assert_eq!(MESSAGE_MAX_BYTES, wire::MAX_MESSAGE_BYTES as u64);
    }

    #[test]
    fn excerpts_are_short_and_marked() {
        let line = "a".repeat(1000);
        let text = format!("x = 1\n{line}\n");
        let e = excerpt(&text, 2, 500);
        assert_eq!(e.len(), 3 + EXCERPT_CHARS + 3);
        assert!(e.starts_with("...") && e.ends_with("..."));
        assert_eq!(excerpt(&text, 1, 1), "x = 1");
        // At the start of a long line: cut at the end only.
        let e = excerpt(&text, 2, 1);
        assert!(!e.starts_with("...") && e.ends_with("..."));
    }

    #[test]
    fn reads_stop_at_the_limit() {
        let e = read_bytes(Path::new("/dev/zero"), 100, "message").unwrap_err();
        assert!(e.to_string().contains("larger than 100 bytes"), "{e}");
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("f");
        std::fs::write(&p, [1u8; 100]).unwrap();
        assert_eq!(read_bytes(&p, 100, "file").unwrap().len(), 100);
        assert!(read_bytes(&p, 99, "file").is_err());
    }

    #[test]
    fn json_tokens_are_counted_outside_strings() {
        use super::check_json_tokens;
        // Outside strings: `{` twice, `[` once, `,` twice and `:` three
        // times, 8; the key's `,[{:` after its escaped quote are not counted.
        let text = r#"{"a": [1, 2], "b\",[{:": {"c": 3}}"#;
        assert!(check_json_tokens(text, 8, "t.json", "a test file").is_ok());
        let e = check_json_tokens(text, 7, "t.json", "a test file").unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.json: 8 JSON tokens (values and members), more than the 7 a test file may hold: not a file nartplan wrote"
        );
    }
}
