//! Message encodings between aircraft and ground: missions, plans and
//! knowledge snapshots (SPEC sections 2-5 and 8), into caller buffers.
//!
//! # Envelope
//!
//! Every message is a [postcard] payload in a small envelope, because
//! postcard is not self-describing:
//!
//! | bytes | field |
//! |---|---|
//! | 4 | magic `b"NART"` ([`MAGIC`]) |
//! | 1 | format version of the kind ([`Kind::version`]: 2 for missions, plans and knowledge snapshots, 3 for knowledge snapshots with revisions, 1 for plan deltas; missions of version 1 are still read) |
//! | 1 | message kind ([`Kind`]) |
//! | 4 | payload length `L`, u32 little-endian |
//! | `L` | postcard payload |
//! | 4 | CRC-32 (IEEE 802.3, reflected, as zlib's `crc32`) of the 10 header bytes and the payload, little-endian |
//!
//! Decoders check, in this order: magic (as far as the bytes go: a short
//! input that does not start like [`MAGIC`] is [`WireError::BadMagic`], not
//! truncated), length of the buffer, version, kind (and that the version is
//! the kind's), payload length (against the kind's worst case and the
//! buffer), CRC, the kind the caller expects, postcard (every payload byte
//! must be used), and then the content: a mission goes through
//! [`MissionBuilder`] validation (and its geographic frame through
//! [`GeoFrame::new`]), a plan's cells must lie on its grid, a knowledge
//! snapshot must be consistent.
//!
//! # Mission format versions
//!
//! A mission message of version 2 (written since the mission carries its
//! geographic frame, [`Mission::geo`]) is the payload of version 1 followed
//! by the frame: a postcard `Option` of the four `f64` of [`GeoFrame`]
//! (origin latitude, origin longitude, rotation, home altitude, degrees and
//! metres, each as its 8 bytes little-endian: exact), and then the identity
//! of the mission it was encoded from (8 bytes, little-endian), which a
//! mission decoded from the compact form takes (below). Version 1 messages
//! are still decoded, as missions without a frame (the whole payload must be
//! the version-1 content, nothing after it).
//!
//! # Mission identity
//!
//! Plans and knowledge snapshots (format version 2) carry the identity of
//! the mission they were made for ([`Mission::identity`], [`mission_identity`]):
//! the 64-bit FNV-1a hash of the mission's content (everything its message
//! carries, every float by its bits, its start state, and its geographic
//! frame when it has one) in a fixed order,
//! so it is the same on every target and for a mission decoded from its
//! exact message ([`Form::Full`]). [`decode_plan_for`] and [`decode_knowledge_for`]
//! refuse a message of another mission with [`WireError::WrongMission`],
//! even when its grid and team match. A mission decoded from a version-2
//! mission message takes the identity the message carries, the sender's: it
//! accepts the sender's plans and knowledge also when it came in the compact
//! form (its POC map is quantised, so its content hashes otherwise) or was
//! relayed in the exact form by a receiver of the compact one.
//! Each failure is its own [`WireError`]; decoding never
//! panics and never accepts damaged data (the fuzz targets in `fuzz/` and the
//! tests in `core/tests/wire.rs` hold this).
//!
//! # Knowledge format versions
//!
//! A knowledge snapshot of version 3 ([`encode_knowledge_revised`]) is the
//! payload of version 2 followed by the sender's revision of every UAV's path
//! ([`crate::revision`]): a postcard sequence of `u32` varints, one per UAV of
//! the mission (at most [`MAX_AGENTS`]). [`encode_knowledge`] still writes
//! version 2 (snapshots without revisions, byte for byte as before); both
//! decoders read both versions: [`decode_knowledge`] drops the revisions,
//! [`decode_knowledge_revised`] gives a version-2 snapshot no revision
//! ([`Revisions::n`](crate::revision::Revisions::n) = 0: every path at
//! revision 0, so nothing is adopted from it).
//!
//! # Plan deltas
//!
//! A plan-delta message ([`Kind::PlanDelta`], format version 1,
//! [`encode_plan_delta`]) carries the mission identity, the grid size, the
//! team's UAV count and, for each changed UAV in increasing index order, its
//! [`PathDelta`](crate::revision::PathDelta): revision, base revision, step
//! `from` and the cells from `from` on. Decoding checks the UAV indices
//! (below the UAV count, strictly increasing), that each revision is above its
//! base, that a whole path (`from = 0`) is not empty, that `from` plus the
//! cells fit [`MAX_STEPS`], and every cell on the grid; what a receiver does
//! with an entry is [`crate::revision::apply_delta`]'s.
//!
//! # Sizes
//!
//! [`MISSION_MAX_BYTES`], [`PLAN_MAX_BYTES`], [`KNOWLEDGE_MAX_BYTES`] and
//! [`PLAN_DELTA_MAX_BYTES`] are
//! the worst-case sizes of whole messages (envelope included) at the core's
//! capacities, from postcard's `MaxSize`: a buffer of that size always
//! suffices. [`MAX_MESSAGE_BYTES`] is the largest of them.
//!
//! # Compact form
//!
//! [`Form::Compact`] quantises the POC map: each valid cell's value is stored
//! as a [`U0F16`] fraction of the map's largest value `max_poc`, rounded
//! *down*: the decoded value `POC'` satisfies
//! `0 <= POC - POC' <= max_poc * (2^-16 + 2^-23) + 2^-149` on every cell (one
//! quantisation step plus the f32 rounding of the decoded value; about
//! `1.5e-5 * max_poc`; the last term, one subnormal step, matters only for
//! maps whose values are below `f32::MIN_POSITIVE`), so the decoded map never sums to more than the
//! original and always passes validation when the original did. Everything else is exact in both forms. A map whose valid cells
//! all hold the same value (a uniform map) is sent as that one value, exactly,
//! in either form.
//!
//! # Stack use
//!
//! Encoding and decoding a mission use about 6 KiB of stack for the payload
//! and the per-cell tables, plus what [`MissionBuilder::build_into`] needs
//! (about 14 KiB for the route search). A knowledge snapshot is decoded
//! without copying its counts through the stack.

use core::fmt;

use fixed::types::U0F16;
use postcard::experimental::max_size::MaxSize;
use serde::de::{SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::capacity::{MAX_AGENTS, MAX_AOI_VERTICES, MAX_CELLS, MAX_STEPS};
use crate::energy::EnergyModel;
use crate::error::{Error, Item};
use crate::geo::{GeoError, GeoFrame};
use crate::grid::Cell;
use crate::knowledge::Knowledge;
use crate::mission::{AgentKind, AgentSpec, Mission, MissionBuilder, PocSource};
use crate::path::Plan;
use crate::radio::{LinkMode, RadioParams};
use crate::reward::{Cooperation, Reward};

mod bounded;
mod delta;
mod identity;
mod knowledge;
mod mission;
mod plan;

use bounded::*;
pub use delta::*;
pub use identity::*;
pub use knowledge::*;
pub use mission::*;
pub use plan::*;

// ---------------------------------------------------------------------------
// Envelope
// ---------------------------------------------------------------------------

/// First four bytes of every message.
pub const MAGIC: [u8; 4] = *b"NART";
/// The newest format version this build writes and reads (plans and
/// knowledge snapshots, which carry the mission identity since version 2);
/// each kind has its own ([`Kind::version`]).
pub const VERSION: u8 = 2;
/// Format version of the mission messages this build writes (both forms):
/// 2, with the geographic frame ([`Mission::geo`]).
pub const MISSION_VERSION: u8 = 2;
/// Oldest mission format version this build reads: 1, the missions without
/// a frame (decoded as frameless missions).
pub const MISSION_VERSION_MIN: u8 = 1;
/// Format version of the knowledge snapshots with revisions this build writes
/// ([`encode_knowledge_revised`]): 3, version 2 followed by the revisions.
/// Snapshots without revisions are still written as [`VERSION`] 2.
pub const KNOWLEDGE_VERSION: u8 = 3;
/// Format version of the plan-delta messages this build writes and reads: 1.
pub const PLAN_DELTA_VERSION: u8 = 1;
/// Oldest format version of any kind this build reads.
const OLDEST_VERSION: u8 = 1;
/// Newest format version of any kind this build reads.
const NEWEST_VERSION: u8 = 3;
/// Bytes before the payload: magic, version, kind, length.
pub const HEADER_BYTES: usize = 10;
/// Bytes after the payload: the CRC-32.
pub const CRC_BYTES: usize = 4;
/// Bytes the envelope adds to a payload.
pub const ENVELOPE_BYTES: usize = HEADER_BYTES + CRC_BYTES;

/// What a message holds (the envelope's kind byte). The numbers are fixed forever.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Kind {
    /// A mission with its POC map exactly.
    Mission = 1,
    /// A mission with its POC map quantised ([`Form::Compact`]).
    MissionCompact = 2,
    /// A plan: one path per UAV.
    Plan = 3,
    /// One agent's knowledge snapshot (with the sender's path revisions since version 3).
    Knowledge = 4,
    /// Changed UAV paths of a plan, each from a step on ([`PlanDeltaMessage`]).
    PlanDelta = 5,
}

impl Kind {
    /// The kind of a kind byte, if it is one.
    pub const fn from_u8(b: u8) -> Option<Kind> {
        match b {
            1 => Some(Kind::Mission),
            2 => Some(Kind::MissionCompact),
            3 => Some(Kind::Plan),
            4 => Some(Kind::Knowledge),
            5 => Some(Kind::PlanDelta),
            _ => None,
        }
    }

    /// The format version this build writes for this kind by default:
    /// [`MISSION_VERSION`] (2: with the geographic frame) for missions,
    /// [`VERSION`] (2: with the mission identity) for plans and knowledge
    /// snapshots ([`encode_knowledge`]; a snapshot with revisions,
    /// [`encode_knowledge_revised`], is [`KNOWLEDGE_VERSION`] 3),
    /// [`PLAN_DELTA_VERSION`] (1) for plan deltas.
    pub const fn version(self) -> u8 {
        match self {
            Kind::Mission | Kind::MissionCompact => MISSION_VERSION,
            Kind::Plan | Kind::Knowledge => VERSION,
            Kind::PlanDelta => PLAN_DELTA_VERSION,
        }
    }

    /// Whether this build reads messages of this kind in format version
    /// `version`: missions of versions [`MISSION_VERSION_MIN`] to
    /// [`MISSION_VERSION`], plans of [`VERSION`], knowledge snapshots of
    /// [`VERSION`] and [`KNOWLEDGE_VERSION`], plan deltas of [`PLAN_DELTA_VERSION`].
    pub const fn reads_version(self, version: u8) -> bool {
        match self {
            Kind::Mission | Kind::MissionCompact => {
                version >= MISSION_VERSION_MIN && version <= MISSION_VERSION
            }
            Kind::Plan => version == VERSION,
            Kind::Knowledge => version == VERSION || version == KNOWLEDGE_VERSION,
            Kind::PlanDelta => version == PLAN_DELTA_VERSION,
        }
    }

    /// Largest payload a message of this kind can have, bytes.
    pub const fn max_payload(self) -> usize {
        match self {
            Kind::Mission | Kind::MissionCompact => {
                MissionWire::POSTCARD_MAX_SIZE + <Option<GeoWire>>::POSTCARD_MAX_SIZE + 8
            }
            Kind::Plan => PlanWire::POSTCARD_MAX_SIZE,
            Kind::Knowledge => {
                KnowledgeWire::POSTCARD_MAX_SIZE + <Bounded<u32, MAX_AGENTS>>::POSTCARD_MAX_SIZE
            }
            Kind::PlanDelta => PlanDeltaWire::POSTCARD_MAX_SIZE,
        }
    }

    /// A short name.
    pub const fn name(self) -> &'static str {
        match self {
            Kind::Mission => "mission",
            Kind::MissionCompact => "compact mission",
            Kind::Plan => "plan",
            Kind::Knowledge => "knowledge snapshot",
            Kind::PlanDelta => "plan delta",
        }
    }
}

impl fmt::Display for Kind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Exact or compact mission encoding.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Form {
    /// Every value exact: the decoded mission equals the encoded one bit for bit.
    Full,
    /// POC values quantised to 16 bits of the largest value (module docs give the bound).
    Compact,
}

/// Worst-case size of a mission message (either form, with a geographic
/// frame), bytes.
pub const MISSION_MAX_BYTES: usize = ENVELOPE_BYTES + Kind::Mission.max_payload();
/// Worst-case size of a plan message, bytes.
pub const PLAN_MAX_BYTES: usize = ENVELOPE_BYTES + PlanWire::POSTCARD_MAX_SIZE;
/// Worst-case size of a knowledge-snapshot message (version 3, with
/// revisions; a version-2 snapshot is `MAX_AGENTS * 5 + 1` bytes shorter), bytes.
pub const KNOWLEDGE_MAX_BYTES: usize = ENVELOPE_BYTES + Kind::Knowledge.max_payload();
/// Worst-case size of a plan-delta message, bytes.
pub const PLAN_DELTA_MAX_BYTES: usize = ENVELOPE_BYTES + Kind::PlanDelta.max_payload();
/// Worst-case size of any message, bytes: a buffer this long holds every message.
pub const MAX_MESSAGE_BYTES: usize = max(
    max(max(MISSION_MAX_BYTES, PLAN_MAX_BYTES), KNOWLEDGE_MAX_BYTES),
    PLAN_DELTA_MAX_BYTES,
);

const fn max(a: usize, b: usize) -> usize {
    if a > b {
        a
    } else {
        b
    }
}

/// Why a message could not be encoded or decoded.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum WireError {
    /// Encoding: the output buffer is too small; `needed` bytes would do.
    BufferTooSmall {
        /// Bytes the message needs.
        needed: usize,
    },
    /// The message is shorter than its header says (or than a header).
    Truncated {
        /// Bytes the message needs.
        needed: usize,
        /// Bytes given.
        got: usize,
    },
    /// The first four bytes are not [`MAGIC`].
    BadMagic,
    /// A format version this build does not read.
    UnsupportedVersion {
        /// The version byte.
        got: u8,
    },
    /// The kind byte is not a [`Kind`].
    UnknownKind {
        /// The kind byte.
        got: u8,
    },
    /// A valid message of another kind than the caller asked for.
    WrongKind {
        /// What the caller decodes.
        expected: Kind,
        /// What the message holds.
        got: Kind,
    },
    /// The length field exceeds the worst case of the kind.
    PayloadTooLarge {
        /// The length field.
        len: u32,
        /// Largest payload of that kind.
        max: usize,
    },
    /// Bytes follow the CRC: the message is longer than its header says.
    LengthMismatch {
        /// Length the header implies, bytes.
        declared: usize,
        /// Length given, bytes.
        actual: usize,
    },
    /// The CRC does not match: the message was damaged.
    BadCrc {
        /// The CRC in the message.
        stored: u32,
        /// The CRC of the bytes received.
        computed: u32,
    },
    /// The payload is not a valid postcard encoding of the kind's content
    /// (bad variant, bad varint, early end, unused bytes, nonzero padding bits).
    Malformed,
    /// The content fails the core's validation (NaN or out-of-range values,
    /// capacities exceeded, cells off the grid, ...).
    Invalid(Error),
    /// A mission's geographic frame fails [`GeoFrame::new`] (the error names
    /// the value and its limit).
    InvalidFrame(GeoError),
    /// A knowledge snapshot names an agent outside its team.
    AgentOutOfRange {
        /// Agent index.
        agent: u8,
        /// Agents in the team.
        n_agents: u8,
    },
    /// A knowledge snapshot's last exchange lies after the snapshot's own step.
    ExchangeAfterStep {
        /// Step of the snapshot.
        step: u16,
        /// Step of the last exchange.
        last_exchange: u16,
    },
    /// A plan's or snapshot's grid differs from the mission's.
    GridMismatch {
        /// Cells (or `width * height`) of the message.
        got: usize,
        /// Cells of the mission.
        expected: usize,
    },
    /// A knowledge snapshot's team differs from the mission's.
    TeamMismatch {
        /// Agents of the message.
        got: usize,
        /// Agents of the mission.
        expected: usize,
    },
    /// A plan or snapshot made for another mission: its mission identity is
    /// not the mission's ([`Mission::identity`]).
    WrongMission {
        /// Identity of the mission given to the decoder.
        expected: u64,
        /// Identity the message carries.
        found: u64,
    },
    /// A knowledge snapshot's revisions are not one per UAV of the team (more
    /// than its agents, or, for a mission, not its UAV count).
    RevisionCountMismatch {
        /// Revisions the message carries.
        got: usize,
        /// Revisions expected (at most, without a mission).
        expected: usize,
    },
    /// A plan delta names a UAV outside its team.
    UavOutOfRange {
        /// UAV index (counting UAVs only).
        uav: u8,
        /// UAVs in the team.
        n_uavs: u8,
    },
    /// A plan delta's entries are not in strictly increasing UAV order (a UAV
    /// twice, or out of order).
    DeltaOrder {
        /// The UAV of the entry out of order.
        uav: u8,
    },
    /// A plan delta's entry is not newer than the revision it replaces.
    RevisionNotNewer {
        /// UAV index (counting UAVs only).
        uav: u8,
        /// The entry's revision.
        revision: u32,
        /// The revision it replaces.
        base: u32,
    },
}

impl From<Error> for WireError {
    fn from(e: Error) -> Self {
        WireError::Invalid(e)
    }
}

impl fmt::Display for WireError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            WireError::BufferTooSmall { needed } => {
                write!(f, "output buffer too small: the message needs {needed} bytes")
            }
            WireError::Truncated { needed, got } => write!(
                f,
                "message truncated: {got} bytes, its header needs {needed}"
            ),
            WireError::BadMagic => f.write_str("not a nartplan message (bad magic)"),
            WireError::UnsupportedVersion { got } => write!(
                f,
                "message format version {got} is not supported (this build reads missions of versions {MISSION_VERSION_MIN} to {MISSION_VERSION}, plans of version {VERSION}, knowledge snapshots of versions {VERSION} and {KNOWLEDGE_VERSION}, plan deltas of version {PLAN_DELTA_VERSION})"
            ),
            WireError::UnknownKind { got } => write!(f, "unknown message kind {got}"),
            WireError::WrongKind { expected, got } => {
                write!(f, "the message holds a {got}, expected a {expected}")
            }
            WireError::PayloadTooLarge { len, max } => write!(
                f,
                "payload length {len} exceeds the largest of its kind ({max} bytes)"
            ),
            WireError::LengthMismatch { declared, actual } => write!(
                f,
                "message is {actual} bytes, its header says {declared}"
            ),
            WireError::BadCrc { stored, computed } => write!(
                f,
                "CRC mismatch (stored {stored:#010x}, computed {computed:#010x}): the message is damaged"
            ),
            WireError::Malformed => f.write_str("malformed payload"),
            WireError::Invalid(e) => write!(f, "invalid content: {e}"),
            WireError::InvalidFrame(e) => write!(f, "invalid geographic frame: {e}"),
            WireError::AgentOutOfRange { agent, n_agents } => {
                write!(f, "agent {agent} is outside a team of {n_agents}")
            }
            WireError::ExchangeAfterStep {
                step,
                last_exchange,
            } => write!(
                f,
                "last exchange at step {last_exchange} is after the snapshot's step {step}"
            ),
            WireError::GridMismatch { got, expected } => write!(
                f,
                "the message's grid has {got} cells, the mission's {expected}"
            ),
            WireError::TeamMismatch { got, expected } => write!(
                f,
                "the message's team has {got} agents, the mission's {expected}"
            ),
            WireError::WrongMission { expected, found } => write!(
                f,
                "the message was made for another mission (identity {found:#018x}, this mission's is {expected:#018x})"
            ),
            WireError::RevisionCountMismatch { got, expected } => write!(
                f,
                "the snapshot carries {got} path revisions, expected one per UAV ({expected})"
            ),
            WireError::UavOutOfRange { uav, n_uavs } => {
                write!(f, "uav{uav} is outside a team of {n_uavs} UAVs")
            }
            WireError::DeltaOrder { uav } => write!(
                f,
                "plan delta: the entry of uav{uav} is out of order (entries go by increasing UAV, each once)"
            ),
            WireError::RevisionNotNewer {
                uav,
                revision,
                base,
            } => write!(
                f,
                "plan delta: uav{uav}'s revision {revision} is not newer than its base {base}"
            ),
        }
    }
}

/// CRC-32/ISO-HDLC lookup table (polynomial 0xEDB88320, reflected): entry
/// `b` is the CRC register after byte `b` from 0.
const CRC_TABLE: [u32; 256] = {
    let mut t = [0u32; 256];
    let mut i = 0;
    while i < 256 {
        let mut c = i as u32;
        let mut k = 0;
        while k < 8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
            k += 1;
        }
        t[i] = c;
        i += 1;
    }
    t
};

/// The eight tables of slicing-by-8 (hosts, 8 KiB): `t[0]` is
/// [`CRC_TABLE`], `t[k][b]` the register after byte `b` then `k` zero
/// bytes, so eight bytes fold in with eight independent lookups.
#[cfg(not(any(target_os = "none", feature = "small")))]
const CRC_TABLES: [[u32; 256]; 8] = {
    let mut t = [[0u32; 256]; 8];
    t[0] = CRC_TABLE;
    let mut k = 1;
    while k < 8 {
        let mut i = 0;
        while i < 256 {
            let c = t[k - 1][i];
            t[k][i] = (c >> 8) ^ CRC_TABLE[(c & 0xFF) as usize];
            i += 1;
        }
        k += 1;
    }
    t
};

/// CRC-32 (IEEE 802.3 / zlib): `crc32(b"123456789") == 0xCBF4_3926`.
/// Byte by byte from one 1 KiB table on bare metal and with the `small`
/// capacities (flash); eight bytes at a time from eight tables on hosts
/// (about 5x faster; knowledge messages of a large grid are tens of KB): the
/// same CRC.
pub fn crc32(bytes: &[u8]) -> u32 {
    !crc32_update(!0u32, bytes)
}

/// The CRC register `c` after `bytes`, one at a time.
fn crc32_bytes(mut c: u32, bytes: &[u8]) -> u32 {
    for &b in bytes {
        c = CRC_TABLE[((c ^ b as u32) & 0xFF) as usize] ^ (c >> 8);
    }
    c
}

/// The CRC register `c` after `bytes` (bare metal, `small`: one at a time).
#[cfg(any(target_os = "none", feature = "small"))]
fn crc32_update(c: u32, bytes: &[u8]) -> u32 {
    crc32_bytes(c, bytes)
}

/// The CRC register `c` after `bytes`, eight at a time (slicing-by-8).
#[cfg(not(any(target_os = "none", feature = "small")))]
fn crc32_update(mut c: u32, bytes: &[u8]) -> u32 {
    let t = &CRC_TABLES;
    let words = bytes.chunks_exact(8);
    let rest = words.remainder();
    for w in words {
        let lo = c ^ u32::from_le_bytes([w[0], w[1], w[2], w[3]]);
        let hi = u32::from_le_bytes([w[4], w[5], w[6], w[7]]);
        let b = |x: u32, s: u32| ((x >> s) & 0xFF) as usize;
        c = t[7][b(lo, 0)]
            ^ t[6][b(lo, 8)]
            ^ t[5][b(lo, 16)]
            ^ t[4][b(lo, 24)]
            ^ t[3][b(hi, 0)]
            ^ t[2][b(hi, 8)]
            ^ t[1][b(hi, 16)]
            ^ t[0][b(hi, 24)];
    }
    crc32_bytes(c, rest)
}

/// A checked envelope: its kind and payload.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Envelope<'a> {
    /// What the payload holds.
    pub kind: Kind,
    /// The postcard payload (CRC checked).
    pub payload: &'a [u8],
}

/// Checks a message's envelope (magic, version, kind, length, CRC) and returns its payload.
pub fn open(bytes: &[u8]) -> Result<Envelope<'_>, WireError> {
    // The magic as far as the bytes go: "XXX" is not a nartplan message.
    let seen = bytes.len().min(MAGIC.len());
    if bytes[..seen] != MAGIC[..seen] {
        return Err(WireError::BadMagic);
    }
    if bytes.len() < HEADER_BYTES {
        return Err(WireError::Truncated {
            needed: ENVELOPE_BYTES,
            got: bytes.len(),
        });
    }
    let version = bytes[4];
    if !(OLDEST_VERSION..=NEWEST_VERSION).contains(&version) {
        return Err(WireError::UnsupportedVersion { got: version });
    }
    let kind = Kind::from_u8(bytes[5]).ok_or(WireError::UnknownKind { got: bytes[5] })?;
    if !kind.reads_version(version) {
        return Err(WireError::UnsupportedVersion { got: version });
    }
    let len = u32::from_le_bytes([bytes[6], bytes[7], bytes[8], bytes[9]]);
    if len as usize > kind.max_payload() {
        return Err(WireError::PayloadTooLarge {
            len,
            max: kind.max_payload(),
        });
    }
    let total = ENVELOPE_BYTES + len as usize;
    if bytes.len() < total {
        return Err(WireError::Truncated {
            needed: total,
            got: bytes.len(),
        });
    }
    if bytes.len() > total {
        return Err(WireError::LengthMismatch {
            declared: total,
            actual: bytes.len(),
        });
    }
    let body = HEADER_BYTES + len as usize;
    let stored = u32::from_le_bytes([
        bytes[body],
        bytes[body + 1],
        bytes[body + 2],
        bytes[body + 3],
    ]);
    let computed = crc32(&bytes[..body]);
    if stored != computed {
        return Err(WireError::BadCrc { stored, computed });
    }
    Ok(Envelope {
        kind,
        payload: &bytes[HEADER_BYTES..body],
    })
}

/// Opens a message that must be of kind `expected`.
fn open_kind<'a>(bytes: &'a [u8], expected: &[Kind]) -> Result<Envelope<'a>, WireError> {
    let env = open(bytes)?;
    if !expected.contains(&env.kind) {
        return Err(WireError::WrongKind {
            expected: expected[0],
            got: env.kind,
        });
    }
    Ok(env)
}

/// Serialises `value` as the payload of a `kind` message (its newest format
/// version) into `out`; returns the message length.
fn seal<T: Serialize>(kind: Kind, value: &T, out: &mut [u8]) -> Result<usize, WireError> {
    seal_version(kind, kind.version(), value, out)
}

/// [`seal`] in format version `version` of the kind.
fn seal_version<T: Serialize>(
    kind: Kind,
    version: u8,
    value: &T,
    out: &mut [u8],
) -> Result<usize, WireError> {
    let too_small = || WireError::BufferTooSmall {
        needed: postcard::experimental::serialized_size(value)
            .map_or(ENVELOPE_BYTES + kind.max_payload(), |n| ENVELOPE_BYTES + n),
    };
    if out.len() < ENVELOPE_BYTES {
        return Err(too_small());
    }
    let room = out.len() - CRC_BYTES;
    let len = match postcard::to_slice(value, &mut out[HEADER_BYTES..room]) {
        Ok(p) => p.len(),
        Err(postcard::Error::SerializeBufferFull) => return Err(too_small()),
        Err(_) => return Err(WireError::Malformed),
    };
    out[..4].copy_from_slice(&MAGIC);
    out[4] = version;
    out[5] = kind as u8;
    out[6..10].copy_from_slice(&(len as u32).to_le_bytes());
    let body = HEADER_BYTES + len;
    let crc = crc32(&out[..body]);
    out[body..body + CRC_BYTES].copy_from_slice(&crc.to_le_bytes());
    Ok(body + CRC_BYTES)
}

/// Decodes a whole payload: every byte must be used.
fn take_all<'a, T: Deserialize<'a>>(payload: &'a [u8]) -> Result<T, WireError> {
    match postcard::take_from_bytes::<T>(payload) {
        Ok((v, [])) => Ok(v),
        _ => Err(WireError::Malformed),
    }
}
