//! # nartplan-core
//!
//! The planning core of nartplan: cooperative path planning for small teams
//! of UAVs that cannot stay in radio contact (SpArC-NARTs), judged by a radio
//! link model. `#![no_std]`, never links `alloc`, no `unsafe`, and every
//! table sized at compile time ([`capacity`]).
//!
//! Data flows one way: [`MissionBuilder`] -> [`Mission`] (with its tables) ->
//! evaluator / planner -> [`Plan`] -> [`Metrics`].
//!
//! | SPEC section | module |
//! |---|---|
//! | 2 environment | [`grid`], [`poc`], [`geo`] (where the grid lies on Earth) |
//! | 3 agents | [`mission`] |
//! | 4 motion and energy | [`energy`], [`path`] |
//! | 5 detection and knowledge | [`detection`], [`knowledge::Knowledge`] |
//! | 6 communication | [`radio`] |
//! | 7 exchanges, reports | [`evaluate`] |
//! | 8 VoM | [`vom`] |
//! | 9 reward, objective, rendezvous | [`reward`], [`evaluate`] |
//! | 10 mobile entity's route | [`route`] |
//! | 11a replanning in flight | [`flight`], [`revision`], [`plan::group`] |
//! | 13 metrics | [`evaluate`] |
//! | 14 use cases | [`reward::UseCase`] |
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod capacity;
pub mod detection;
pub mod energy;
pub mod error;
pub mod evaluate;
pub mod flight;
pub mod fragment;
pub mod geo;
pub mod grid;
pub mod knowledge;
pub mod mission;
pub mod path;
pub mod plan;
pub mod poc;
pub mod radio;
pub mod revision;
pub mod reward;
pub mod route;
pub mod vom;
pub mod wire;

pub use capacity::*;
pub use error::{Bounds, Error, Item, Param, Result};
pub use evaluate::{knowledge_at, metrics, AgentStep, Evaluator, Metrics, Objective, StepRecord};
pub use geo::GeoFrame;
pub use grid::{Cell, Grid};
pub use knowledge::Knowledge;
pub use mission::{
    Agent, AgentKind, AgentSpec, AgentStart, KnownVisits, LastExchange, Mission, MissionBuilder,
    PocSource, Remainder, RestPoc, UavState,
};
pub use path::{Path, Plan};
pub use radio::{LinkMode, LinkModel, RadioParams};
pub use reward::{Cooperation, Reward, UseCase};
