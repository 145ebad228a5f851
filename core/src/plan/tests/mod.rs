//! Unit tests of the planner's internals (the moves, the random helpers,
//! the chain's incremental bookkeeping): they are `pub(crate)`, so these
//! tests live inside the crate.
extern crate std;

use crate::{Error, Mission, MissionBuilder};
use std::boxed::Box;

mod anneal;
mod group;
mod incremental;
mod moves;

/// Builds `b` into a boxed mission (about 300 KiB: not on the test's stack).
fn build(b: &MissionBuilder) -> Result<Box<Mission>, Error> {
    let mut m = Box::new(Mission::new());
    b.build_into(&mut m)?;
    Ok(m)
}
