//! The input of the `flight` fuzz target (the in-flight C API, `nart_flight_*`):
//! a small mission's shape and a sequence of operations on two or three
//! flight agents, and [`Encode`], which writes a value back as the bytes
//! `arbitrary` reads it from, so the committed seeds
//! (`cargo run --example flight_seeds`) are sequences written by name, not
//! fuzzer output.
//!
//! Every field has a fixed size (no `Vec` but the top-level list), so that a
//! value's bytes are the concatenation of its fields' bytes.

use arbitrary::Arbitrary;

/// A pointer argument: valid, NULL or one byte off its alignment.
#[derive(Arbitrary, Debug, Clone, Copy, PartialEq)]
pub enum Ptr {
    /// The buffer.
    Valid,
    /// NULL.
    Null,
    /// One byte into the buffer.
    Misaligned,
}

/// A length argument (of a buffer the call writes or reads).
#[derive(Arbitrary, Debug, Clone, Copy, PartialEq)]
pub enum Len {
    /// Exactly the buffer's (or the message's) length.
    Exact,
    /// `n` modulo the buffer's length plus one.
    Small(u16),
    /// Zero.
    Zero,
    /// Above every documented bound, by a megabyte.
    Huge,
    /// `SIZE_MAX`.
    Max,
}

/// Which flight a call takes.
#[derive(Arbitrary, Debug, Clone, Copy, PartialEq)]
pub enum Who {
    /// Flight slot `i` (modulo the number of UAVs; slot `i` flies UAV `i`).
    Slot(u8),
    /// NULL.
    Null,
    /// One byte into slot `i`'s memory.
    Misaligned(u8),
    /// Zeroed memory of a flight's size and alignment (never initialised).
    Zeroed,
}

/// Which planner a call takes.
#[derive(Arbitrary, Debug, Clone, Copy, PartialEq)]
pub enum Planner {
    /// The planner the flights were started from.
    Main,
    /// A second planner: without a mission until `AltBuild`, then of another mission.
    Alt,
    /// NULL.
    Null,
    /// One byte off the main planner.
    Misaligned,
}

/// A step argument.
#[derive(Arbitrary, Debug, Clone, Copy, PartialEq)]
pub enum Step {
    /// The step the call expects (the next to observe, the last observed).
    Due,
    /// One past it.
    Late,
    /// Any number.
    Any(u16),
}

/// A members mask.
#[derive(Arbitrary, Debug, Clone, Copy, PartialEq)]
pub enum Members {
    /// This flight's UAV alone.
    Me,
    /// Every UAV.
    All,
    /// This flight's UAV and the UAVs of the mask.
    MeAnd(u8),
    /// Any mask.
    Mask(u32),
}

/// What is done to a genuine message before it is sent.
#[derive(Arbitrary, Debug, Clone, Copy, PartialEq)]
pub enum Mutation {
    /// Nothing.
    None,
    /// Byte `at` (modulo the length) xor `xor`.
    Flip {
        /// Position.
        at: u16,
        /// Bits flipped.
        xor: u8,
    },
    /// The last `n` (modulo the length) bytes cut off.
    Cut(u16),
    /// `n` bytes appended.
    Grow(u8),
    /// An older message of the same sender (the `n`-th before the last).
    Stale(u8),
    /// The payload byte `at` xor `xor`, the CRC recomputed: a well-formed
    /// envelope around a damaged payload.
    Reseal {
        /// Position in the payload.
        at: u16,
        /// Bits flipped.
        xor: u8,
    },
}

/// One message of a meeting or of a delta's peers.
#[derive(Arbitrary, Debug, Clone, Copy, PartialEq)]
pub enum Msg {
    /// The last knowledge message of slot `from`, perhaps mutated.
    Knowledge {
        /// Sender slot.
        from: u8,
        /// What is done to it.
        m: Mutation,
    },
    /// The last plan delta of slot `from`, perhaps mutated.
    Delta {
        /// Sender slot.
        from: u8,
        /// What is done to it.
        m: Mutation,
    },
    /// A knowledge message (version 3) of another mission of the same shape.
    OtherKnowledge,
    /// A plan delta of another mission of the same shape.
    OtherDelta,
    /// The main planner's knowledge message (version 2, no revisions) of agent `n`.
    PlannerKnowledge(u8),
    /// The main planner's plan message.
    PlanMessage,
    /// The main planner's mission message.
    MissionMessage,
    /// A sealed envelope (right CRC) of kind and version around `payload`.
    Sealed {
        /// Kind byte.
        kind: u8,
        /// Format version byte.
        version: u8,
        /// Payload.
        payload: [u8; 12],
    },
    /// Arbitrary bytes.
    Bytes([u8; 16]),
    /// No bytes.
    Empty,
    /// A NULL message pointer.
    Null,
    /// A length above `NART_MESSAGE_MAX_BYTES`.
    TooLong,
}

/// A meeting's replan configuration.
#[derive(Arbitrary, Debug, Clone, Copy, PartialEq)]
pub struct Replan {
    /// Candidate budget, `1 + budget % 64`.
    pub budget: u16,
    /// 0: 0 chains, 7: `NART_MAX_CHAINS + 1`, else 1 or 2.
    pub chains: u8,
    /// A cooling factor (used when below 0.99 or NaN).
    pub alpha: Option<f32>,
    /// An initial temperature.
    pub t_init: Option<f32>,
}

/// One operation.
#[derive(Arbitrary, Debug, Clone, Copy, PartialEq)]
pub enum Op {
    /// `nart_flight_init` in slot `slot`'s memory (ended first if live).
    Init {
        /// Slot.
        slot: u8,
        /// Its memory.
        mem: Ptr,
        /// Its length.
        len: Len,
        /// The planner.
        planner: Planner,
        /// The UAV (modulo the number of UAVs plus two).
        uav: u8,
        /// The handle's out-pointer.
        out: Ptr,
    },
    /// `nart_flight_deinit`.
    Deinit(Who),
    /// `nart_flight_observe`.
    Observe {
        /// Flight.
        who: Who,
        /// Step.
        step: Step,
    },
    /// `nart_flight_observe` of the next step on every live flight, `1 + n % 8` times.
    Advance(u8),
    /// `nart_flight_knowledge_message`.
    Knowledge {
        /// Flight.
        who: Who,
        /// Buffer length.
        cap: Len,
        /// Buffer.
        buf: Ptr,
        /// Length out-pointer.
        written: Ptr,
    },
    /// `nart_flight_delta_message` for the first `n % 4` of `peers`.
    Delta {
        /// Flight.
        who: Who,
        /// Peers' knowledge messages.
        peers: [Msg; 3],
        /// How many.
        n: u8,
        /// The count passed instead (a huge one), if any.
        count: Option<Len>,
        /// The lengths array.
        lens: Ptr,
        /// Buffer length.
        cap: Len,
        /// Buffer.
        buf: Ptr,
        /// Length out-pointer.
        written: Ptr,
    },
    /// `nart_flight_meet` with the first `n % 5` of `msgs`.
    Meet {
        /// Flight.
        who: Who,
        /// Planner.
        planner: Planner,
        /// Step (due: the last observed).
        step: Step,
        /// Members.
        members: Members,
        /// Messages.
        msgs: [Msg; 4],
        /// How many.
        n: u8,
        /// The count passed instead (a huge one), if any.
        count: Option<Len>,
        /// The lengths array.
        lens: Ptr,
        /// Replan configuration (NULL: merge only).
        replan: Option<Replan>,
        /// Result out-pointer.
        out: Ptr,
    },
    /// A whole genuine meeting of the live slots of `members` (all at the
    /// same step): knowledge, deltas, then `nart_flight_meet` for each, the
    /// messages rotated by `order`.
    MeetAll {
        /// Slots.
        members: u8,
        /// Replan configuration (NULL: merge only).
        replan: Option<Replan>,
        /// Rotation of the messages.
        order: u8,
    },
    /// `nart_flight_path_cells`.
    PathCells {
        /// Flight.
        who: Who,
        /// UAV.
        uav: u8,
        /// Buffer length.
        cap: Len,
        /// Buffer.
        buf: Ptr,
        /// Length out-pointer.
        len: Ptr,
    },
    /// `nart_flight_revision`.
    Revision {
        /// Flight.
        who: Who,
        /// UAV.
        uav: u8,
        /// Out-pointer.
        out: Ptr,
    },
    /// `nart_flight_digest`.
    Digest {
        /// Flight.
        who: Who,
        /// Out-pointer.
        out: Ptr,
    },
    /// `nart_flight_last_error`.
    LastError {
        /// Flight.
        who: Who,
        /// Buffer length (`cap % 300`).
        cap: u16,
        /// Buffer.
        buf: Ptr,
    },
    /// `nart_message_kind` of a message.
    Kind(Msg),
    /// The alternative planner gets a mission (another one than the
    /// flights'), or loses it (re-created) when `drop`.
    AltBuild {
        /// Re-create it without a mission.
        drop: bool,
    },
    /// A setter on the main planner (its weights changed, or set back when
    /// `restore`), then `nart_planner_build` when `build`: the mission
    /// identity changes and comes back.
    MainWeights {
        /// Back to the mission's weights.
        restore: bool,
        /// Build after the setter.
        build: bool,
    },
    /// `nart_plan` on the main planner whose progress callback calls
    /// `nart_flight_meet` and `nart_flight_init` with that (busy) planner, and
    /// a flight-only call on slot `i`.
    Busy(u8),
}

/// The whole input: the mission's shape, then the operations.
#[derive(Arbitrary, Debug, Clone, PartialEq)]
pub struct Input {
    /// 2 UAVs, or 3 when set.
    pub three: bool,
    /// The plan's seed.
    pub seed: u8,
    /// The operations (at most 48 are run).
    pub ops: Vec<Op>,
}

/// Writes a value as the bytes `arbitrary` 1.x builds it from.
pub trait Encode {
    /// Appends the bytes of `self` to `out`.
    fn encode(&self, out: &mut Vec<u8>);
}

/// The tag of variant `index` of an enum of `count` variants: `arbitrary`
/// picks variant `(u32 * count) >> 32`.
pub fn tag(index: u32, count: u32, out: &mut Vec<u8>) {
    let x = ((u64::from(index) << 32).div_ceil(u64::from(count))) as u32;
    debug_assert_eq!((u64::from(x) * u64::from(count)) >> 32, u64::from(index));
    out.extend_from_slice(&x.to_le_bytes());
}

macro_rules! encode_int {
    ($($t:ty),*) => {$(
        impl Encode for $t {
            fn encode(&self, out: &mut Vec<u8>) {
                out.extend_from_slice(&self.to_le_bytes());
            }
        }
    )*};
}
encode_int!(u8, u16, u32, u64);

impl Encode for bool {
    fn encode(&self, out: &mut Vec<u8>) {
        out.push(u8::from(*self));
    }
}
impl Encode for f32 {
    fn encode(&self, out: &mut Vec<u8>) {
        self.to_bits().encode(out);
    }
}
impl<T: Encode> Encode for Option<T> {
    fn encode(&self, out: &mut Vec<u8>) {
        match self {
            None => false.encode(out),
            Some(v) => {
                true.encode(out);
                v.encode(out);
            }
        }
    }
}
impl<T: Encode, const N: usize> Encode for [T; N] {
    fn encode(&self, out: &mut Vec<u8>) {
        for v in self {
            v.encode(out);
        }
    }
}

impl Encode for Ptr {
    fn encode(&self, out: &mut Vec<u8>) {
        let i = match self {
            Ptr::Valid => 0,
            Ptr::Null => 1,
            Ptr::Misaligned => 2,
        };
        tag(i, 3, out);
    }
}

impl Encode for Len {
    fn encode(&self, out: &mut Vec<u8>) {
        match self {
            Len::Exact => tag(0, 5, out),
            Len::Small(n) => {
                tag(1, 5, out);
                n.encode(out);
            }
            Len::Zero => tag(2, 5, out),
            Len::Huge => tag(3, 5, out),
            Len::Max => tag(4, 5, out),
        }
    }
}

impl Encode for Who {
    fn encode(&self, out: &mut Vec<u8>) {
        match self {
            Who::Slot(i) => {
                tag(0, 4, out);
                i.encode(out);
            }
            Who::Null => tag(1, 4, out),
            Who::Misaligned(i) => {
                tag(2, 4, out);
                i.encode(out);
            }
            Who::Zeroed => tag(3, 4, out),
        }
    }
}

impl Encode for Planner {
    fn encode(&self, out: &mut Vec<u8>) {
        let i = match self {
            Planner::Main => 0,
            Planner::Alt => 1,
            Planner::Null => 2,
            Planner::Misaligned => 3,
        };
        tag(i, 4, out);
    }
}

impl Encode for Step {
    fn encode(&self, out: &mut Vec<u8>) {
        match self {
            Step::Due => tag(0, 3, out),
            Step::Late => tag(1, 3, out),
            Step::Any(s) => {
                tag(2, 3, out);
                s.encode(out);
            }
        }
    }
}

impl Encode for Members {
    fn encode(&self, out: &mut Vec<u8>) {
        match self {
            Members::Me => tag(0, 4, out),
            Members::All => tag(1, 4, out),
            Members::MeAnd(m) => {
                tag(2, 4, out);
                m.encode(out);
            }
            Members::Mask(m) => {
                tag(3, 4, out);
                m.encode(out);
            }
        }
    }
}

impl Encode for Mutation {
    fn encode(&self, out: &mut Vec<u8>) {
        match self {
            Mutation::None => tag(0, 6, out),
            Mutation::Flip { at, xor } => {
                tag(1, 6, out);
                at.encode(out);
                xor.encode(out);
            }
            Mutation::Cut(n) => {
                tag(2, 6, out);
                n.encode(out);
            }
            Mutation::Grow(n) => {
                tag(3, 6, out);
                n.encode(out);
            }
            Mutation::Stale(n) => {
                tag(4, 6, out);
                n.encode(out);
            }
            Mutation::Reseal { at, xor } => {
                tag(5, 6, out);
                at.encode(out);
                xor.encode(out);
            }
        }
    }
}

impl Encode for Msg {
    fn encode(&self, out: &mut Vec<u8>) {
        const N: u32 = 12;
        match self {
            Msg::Knowledge { from, m } => {
                tag(0, N, out);
                from.encode(out);
                m.encode(out);
            }
            Msg::Delta { from, m } => {
                tag(1, N, out);
                from.encode(out);
                m.encode(out);
            }
            Msg::OtherKnowledge => tag(2, N, out),
            Msg::OtherDelta => tag(3, N, out),
            Msg::PlannerKnowledge(a) => {
                tag(4, N, out);
                a.encode(out);
            }
            Msg::PlanMessage => tag(5, N, out),
            Msg::MissionMessage => tag(6, N, out),
            Msg::Sealed {
                kind,
                version,
                payload,
            } => {
                tag(7, N, out);
                kind.encode(out);
                version.encode(out);
                payload.encode(out);
            }
            Msg::Bytes(b) => {
                tag(8, N, out);
                b.encode(out);
            }
            Msg::Empty => tag(9, N, out),
            Msg::Null => tag(10, N, out),
            Msg::TooLong => tag(11, N, out),
        }
    }
}

impl Encode for Replan {
    fn encode(&self, out: &mut Vec<u8>) {
        self.budget.encode(out);
        self.chains.encode(out);
        self.alpha.encode(out);
        self.t_init.encode(out);
    }
}

impl Encode for Op {
    fn encode(&self, out: &mut Vec<u8>) {
        const N: u32 = 16;
        match *self {
            Op::Init {
                slot,
                mem,
                len,
                planner,
                uav,
                out: o,
            } => {
                tag(0, N, out);
                slot.encode(out);
                mem.encode(out);
                len.encode(out);
                planner.encode(out);
                uav.encode(out);
                o.encode(out);
            }
            Op::Deinit(w) => {
                tag(1, N, out);
                w.encode(out);
            }
            Op::Observe { who, step } => {
                tag(2, N, out);
                who.encode(out);
                step.encode(out);
            }
            Op::Advance(n) => {
                tag(3, N, out);
                n.encode(out);
            }
            Op::Knowledge {
                who,
                cap,
                buf,
                written,
            } => {
                tag(4, N, out);
                who.encode(out);
                cap.encode(out);
                buf.encode(out);
                written.encode(out);
            }
            Op::Delta {
                who,
                peers,
                n,
                count,
                lens,
                cap,
                buf,
                written,
            } => {
                tag(5, N, out);
                who.encode(out);
                peers.encode(out);
                n.encode(out);
                count.encode(out);
                lens.encode(out);
                cap.encode(out);
                buf.encode(out);
                written.encode(out);
            }
            Op::Meet {
                who,
                planner,
                step,
                members,
                msgs,
                n,
                count,
                lens,
                replan,
                out: o,
            } => {
                tag(6, N, out);
                who.encode(out);
                planner.encode(out);
                step.encode(out);
                members.encode(out);
                msgs.encode(out);
                n.encode(out);
                count.encode(out);
                lens.encode(out);
                replan.encode(out);
                o.encode(out);
            }
            Op::MeetAll {
                members,
                replan,
                order,
            } => {
                tag(7, N, out);
                members.encode(out);
                replan.encode(out);
                order.encode(out);
            }
            Op::PathCells {
                who,
                uav,
                cap,
                buf,
                len,
            } => {
                tag(8, N, out);
                who.encode(out);
                uav.encode(out);
                cap.encode(out);
                buf.encode(out);
                len.encode(out);
            }
            Op::Revision { who, uav, out: o } => {
                tag(9, N, out);
                who.encode(out);
                uav.encode(out);
                o.encode(out);
            }
            Op::Digest { who, out: o } => {
                tag(10, N, out);
                who.encode(out);
                o.encode(out);
            }
            Op::LastError { who, cap, buf } => {
                tag(11, N, out);
                who.encode(out);
                cap.encode(out);
                buf.encode(out);
            }
            Op::Kind(m) => {
                tag(12, N, out);
                m.encode(out);
            }
            Op::AltBuild { drop } => {
                tag(13, N, out);
                drop.encode(out);
            }
            Op::MainWeights { restore, build } => {
                tag(14, N, out);
                restore.encode(out);
                build.encode(out);
            }
            Op::Busy(i) => {
                tag(15, N, out);
                i.encode(out);
            }
        }
    }
}

impl Encode for Input {
    fn encode(&self, out: &mut Vec<u8>) {
        self.three.encode(out);
        self.seed.encode(out);
        // The last field takes the rest: a "continue" byte before each element.
        for op in &self.ops {
            true.encode(out);
            op.encode(out);
        }
        false.encode(out);
    }
}
