//! The input of the `geo` fuzz target (the geographic calls of the C API
//! and its pure helpers), with [`Encode`] for the committed seeds.

use crate::flight::{tag, Encode, Len, Ptr};
use arbitrary::Arbitrary;

/// A `double` argument: any, or one of the values at a documented limit.
#[derive(Arbitrary, Debug, Clone, Copy, PartialEq)]
pub enum Val {
    /// This number.
    Raw(f64),
    /// NaN.
    Nan,
    /// Infinity, negative when set.
    Inf(bool),
    /// The limit, negative when set.
    Limit(bool),
    /// The next `double` past the limit, negative when set.
    Past(bool),
    /// Zero.
    Zero,
}

impl Val {
    /// The number, for an argument whose limit is `limit`.
    pub fn value(self, limit: f64) -> f64 {
        let sign = |neg: bool, v: f64| if neg { -v } else { v };
        match self {
            Val::Raw(v) => v,
            Val::Nan => f64::NAN,
            Val::Inf(neg) => sign(neg, f64::INFINITY),
            Val::Limit(neg) => sign(neg, limit),
            Val::Past(neg) => sign(neg, f64::from_bits(limit.to_bits() + 1)),
            Val::Zero => 0.0,
        }
    }
}

/// One operation.
#[derive(Arbitrary, Debug, Clone, Copy, PartialEq)]
pub enum Op {
    /// A new planner of `1 + width % 24` x `1 + height % 24` cells of
    /// `cell_m` metres (200 when refused) and `1 + uavs % 3` UAVs, built
    /// and planned.
    Reinit {
        /// Width.
        width: u8,
        /// Height.
        height: u8,
        /// Cell size.
        cell_m: f32,
        /// UAVs.
        uavs: u8,
    },
    /// `nart_planner_set_geo_frame`.
    SetFrame {
        /// Latitude.
        lat: Val,
        /// Longitude.
        lon: Val,
        /// Rotation.
        rotation: Val,
        /// Home altitude.
        home: Val,
    },
    /// `nart_planner_clear_geo_frame`.
    ClearFrame,
    /// `nart_planner_build`.
    Build,
    /// `nart_plan` with a budget of `1 + budget % 500`.
    Plan {
        /// Budget.
        budget: u16,
        /// Seed.
        seed: u8,
    },
    /// The mission encoded (compact when set) and loaded back.
    Reload(bool),
    /// `nart_planner_geo_frame`.
    GetFrame(Ptr),
    /// `nart_path_waypoints_wgs84` (`items` false) or `nart_path_mission_items`.
    Path {
        /// Mission items.
        items: bool,
        /// UAV (modulo the UAVs plus two).
        uav: u8,
        /// Base altitude.
        base: Val,
        /// Room.
        cap: Len,
        /// Buffer.
        out: Ptr,
        /// Length out-pointer.
        needed: Ptr,
    },
    /// A `nart_*_default` filler (`which % 6`, the rendezvous's last).
    Default {
        /// Which.
        which: u8,
        /// Out-pointer.
        out: Ptr,
    },
    /// `nart_plan_config_for_budget`.
    ForBudget {
        /// Budget.
        budget: u64,
        /// Out-pointer.
        out: Ptr,
    },
    /// `nart_radio_profile` of name `name % 8` (7: NULL).
    Profile {
        /// Name.
        name: u8,
        /// Out-pointer.
        out: Ptr,
    },
    /// `nart_status_str` and `nart_status_is_ok`.
    StatusStr(i32),
    /// Versions, capacity set, sizes and alignments.
    Constants,
    /// A geographic call with a NULL or ended planner.
    BadPlanner(u8),
}

impl Encode for f64 {
    fn encode(&self, out: &mut Vec<u8>) {
        self.to_bits().encode(out);
    }
}
impl Encode for i32 {
    fn encode(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
}

impl Encode for Val {
    fn encode(&self, out: &mut Vec<u8>) {
        match *self {
            Val::Raw(v) => {
                tag(0, 6, out);
                v.encode(out);
            }
            Val::Nan => tag(1, 6, out),
            Val::Inf(n) => {
                tag(2, 6, out);
                n.encode(out);
            }
            Val::Limit(n) => {
                tag(3, 6, out);
                n.encode(out);
            }
            Val::Past(n) => {
                tag(4, 6, out);
                n.encode(out);
            }
            Val::Zero => tag(5, 6, out),
        }
    }
}

impl Encode for Op {
    fn encode(&self, out: &mut Vec<u8>) {
        const N: u32 = 14;
        match *self {
            Op::Reinit {
                width,
                height,
                cell_m,
                uavs,
            } => {
                tag(0, N, out);
                width.encode(out);
                height.encode(out);
                cell_m.encode(out);
                uavs.encode(out);
            }
            Op::SetFrame {
                lat,
                lon,
                rotation,
                home,
            } => {
                tag(1, N, out);
                lat.encode(out);
                lon.encode(out);
                rotation.encode(out);
                home.encode(out);
            }
            Op::ClearFrame => tag(2, N, out),
            Op::Build => tag(3, N, out),
            Op::Plan { budget, seed } => {
                tag(4, N, out);
                budget.encode(out);
                seed.encode(out);
            }
            Op::Reload(c) => {
                tag(5, N, out);
                c.encode(out);
            }
            Op::GetFrame(p) => {
                tag(6, N, out);
                p.encode(out);
            }
            Op::Path {
                items,
                uav,
                base,
                cap,
                out: o,
                needed,
            } => {
                tag(7, N, out);
                items.encode(out);
                uav.encode(out);
                base.encode(out);
                cap.encode(out);
                o.encode(out);
                needed.encode(out);
            }
            Op::Default { which, out: o } => {
                tag(8, N, out);
                which.encode(out);
                o.encode(out);
            }
            Op::ForBudget { budget, out: o } => {
                tag(9, N, out);
                budget.encode(out);
                o.encode(out);
            }
            Op::Profile { name, out: o } => {
                tag(10, N, out);
                name.encode(out);
                o.encode(out);
            }
            Op::StatusStr(s) => {
                tag(11, N, out);
                s.encode(out);
            }
            Op::Constants => tag(12, N, out),
            Op::BadPlanner(i) => {
                tag(13, N, out);
                i.encode(out);
            }
        }
    }
}

/// Encodes the top-level list as `arbitrary`'s `take_rest` reads it.
pub fn encode_ops(ops: &[Op], out: &mut Vec<u8>) {
    for op in ops {
        true.encode(out);
        op.encode(out);
    }
    false.encode(out);
}
