//! The commands of the `nartplan` binary, one module each.

pub mod eval;
pub mod experiment;
pub mod export;
pub mod grid;
pub mod link;
pub mod pack;
pub mod plan;
pub mod render;
pub mod replan;
pub mod simulate;

/// A count of at least 1 (`--trials`, `--budget`), with clap's error
/// "must be at least 1" for 0 rather than its range `1..18446744073709551615`.
pub(crate) fn at_least_one(s: &str) -> Result<u64, String> {
    match s.parse::<u64>() {
        Ok(0) => Err("must be at least 1".into()),
        Ok(n) => Ok(n),
        Err(e) => Err(e.to_string()),
    }
}
