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
