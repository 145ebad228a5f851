//! # nartplan-cli
//!
//! The host front end of nartplan: reads mission files (TOML) and plan files
//! (JSON) as FORMATS.md describes them, and runs the commands of the
//! `nartplan` binary. It holds no model logic: every number comes from
//! `nartplan-core`.
//!
//! | module | what |
//! |---|---|
//! | [`mission_file`] | the mission TOML, its defaults, conversion to a `MissionBuilder` |
//! | [`plan_file`] | the plan JSON, conversion to and from a core `Plan` |
//! | [`report`] | JSON renderings of metrics and numbers |
//! | [`search`] | the planner's chains on host threads |
//! | [`trace`] | a plan's per-step trace (cells, VoM, CSI, EAK, exchanges) |
//! | [`charts`] | SVG pictures: maps, series, experiment charts |
//! | [`input`] | the bounded reader of every input file, short parse errors |
//! | [`output`] | the one safe, atomic writer of every output file |
//! | [`map`] | from a map (GeoJSON, QGC .plan) to a grid: area, rasterising, POC from points |
//! | [`sim`] | Monte Carlo flights of a plan (`simulate`): trials, statistics, curves |
//! | [`cmd`] | one module per command |
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod charts;
pub mod cmd;
pub mod input;
pub mod map;
pub mod mission_file;
pub mod output;
pub mod plan_file;
pub mod report;
pub mod search;
pub mod sim;
pub mod trace;
