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
//! | 1 | format version of the kind ([`Kind::version`]: missions 1, plans and knowledge snapshots 2) |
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
//! [`MissionBuilder`] validation, a plan's cells must lie on its grid, a
//! knowledge snapshot must be consistent.
//!
//! # Mission identity
//!
//! Plans and knowledge snapshots (format version 2) carry the identity of
//! the mission they were made for ([`Mission::identity`], [`mission_identity`]):
//! the 64-bit FNV-1a hash of the mission's content (everything its message
//! carries, every float by its bits, and its start state) in a fixed order,
//! so it is the same on every target and for a mission decoded from its
//! exact message ([`Form::Full`]). [`decode_plan_for`] and [`decode_knowledge_for`]
//! refuse a message of another mission with [`WireError::WrongMission`],
//! even when its grid and team match. A mission received in the compact form
//! has its quantised POC map, so its identity is that of the decoded mission:
//! a sender that sends compact messages should keep the decoded mission (decode
//! its own message) to check the plans that come back. Each failure is its own [`WireError`]; decoding never
//! panics and never accepts damaged data (the fuzz targets in `fuzz/` and the
//! tests in `core/tests/wire.rs` hold this).
//!
//! # Sizes
//!
//! [`MISSION_MAX_BYTES`], [`PLAN_MAX_BYTES`] and [`KNOWLEDGE_MAX_BYTES`] are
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
use crate::evaluate::Knowledge;
use crate::grid::Cell;
use crate::mission::{AgentKind, AgentSpec, Mission, MissionBuilder, PocSource};
use crate::path::Plan;
use crate::radio::{LinkMode, RadioParams};
use crate::reward::{Cooperation, Reward};

// ---------------------------------------------------------------------------
// Envelope
// ---------------------------------------------------------------------------

/// First four bytes of every message.
pub const MAGIC: [u8; 4] = *b"NART";
/// The newest format version this build writes and reads (plans and
/// knowledge snapshots, which carry the mission identity since version 2);
/// each kind has its own ([`Kind::version`]).
pub const VERSION: u8 = 2;
/// Format version of mission messages (both forms).
pub const MISSION_VERSION: u8 = 1;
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
    /// One agent's knowledge snapshot.
    Knowledge = 4,
}

impl Kind {
    /// The kind of a kind byte, if it is one.
    pub const fn from_u8(b: u8) -> Option<Kind> {
        match b {
            1 => Some(Kind::Mission),
            2 => Some(Kind::MissionCompact),
            3 => Some(Kind::Plan),
            4 => Some(Kind::Knowledge),
            _ => None,
        }
    }

    /// The format version of this kind's messages: [`MISSION_VERSION`] (1) for
    /// missions, [`VERSION`] (2: with the mission identity) for plans and
    /// knowledge snapshots.
    pub const fn version(self) -> u8 {
        match self {
            Kind::Mission | Kind::MissionCompact => MISSION_VERSION,
            Kind::Plan | Kind::Knowledge => VERSION,
        }
    }

    /// Largest payload a message of this kind can have, bytes.
    pub const fn max_payload(self) -> usize {
        match self {
            Kind::Mission | Kind::MissionCompact => MissionWire::POSTCARD_MAX_SIZE,
            Kind::Plan => PlanWire::POSTCARD_MAX_SIZE,
            Kind::Knowledge => KnowledgeWire::POSTCARD_MAX_SIZE,
        }
    }

    /// A short name.
    pub const fn name(self) -> &'static str {
        match self {
            Kind::Mission => "mission",
            Kind::MissionCompact => "compact mission",
            Kind::Plan => "plan",
            Kind::Knowledge => "knowledge snapshot",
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

/// Worst-case size of a mission message (either form), bytes.
pub const MISSION_MAX_BYTES: usize = ENVELOPE_BYTES + MissionWire::POSTCARD_MAX_SIZE;
/// Worst-case size of a plan message, bytes.
pub const PLAN_MAX_BYTES: usize = ENVELOPE_BYTES + PlanWire::POSTCARD_MAX_SIZE;
/// Worst-case size of a knowledge-snapshot message, bytes.
pub const KNOWLEDGE_MAX_BYTES: usize = ENVELOPE_BYTES + KnowledgeWire::POSTCARD_MAX_SIZE;
/// Worst-case size of any message, bytes: a buffer this long holds every message.
pub const MAX_MESSAGE_BYTES: usize =
    max(max(MISSION_MAX_BYTES, PLAN_MAX_BYTES), KNOWLEDGE_MAX_BYTES);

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
    /// A plan or snapshot made for another mission: its mission identity is
    /// not the mission's ([`Mission::identity`]).
    WrongMission {
        /// Identity of the mission given to the decoder.
        expected: u64,
        /// Identity the message carries.
        found: u64,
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
                "message format version {got} is not supported (this build reads missions of version {MISSION_VERSION}, plans and knowledge snapshots of version {VERSION})"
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
            WireError::WrongMission { expected, found } => write!(
                f,
                "the message was made for another mission (identity {found:#018x}, this mission's is {expected:#018x})"
            ),
        }
    }
}

/// CRC-32/ISO-HDLC lookup table (polynomial 0xEDB88320, reflected).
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

/// CRC-32 (IEEE 802.3 / zlib): `crc32(b"123456789") == 0xCBF4_3926`.
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in bytes {
        c = CRC_TABLE[((c ^ b as u32) & 0xFF) as usize] ^ (c >> 8);
    }
    !c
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
    if !(MISSION_VERSION..=VERSION).contains(&version) {
        return Err(WireError::UnsupportedVersion { got: version });
    }
    let kind = Kind::from_u8(bytes[5]).ok_or(WireError::UnknownKind { got: bytes[5] })?;
    if version != kind.version() {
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

/// Serialises `value` as the payload of a `kind` message into `out`; returns the message length.
fn seal<T: Serialize>(kind: Kind, value: &T, out: &mut [u8]) -> Result<usize, WireError> {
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
    out[4] = kind.version();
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

// ---------------------------------------------------------------------------
// Bounded sequences
// ---------------------------------------------------------------------------

/// Bytes of postcard's varint of `n`.
const fn varint_len(mut n: usize) -> usize {
    let mut k = 1;
    while n >= 0x80 {
        n >>= 7;
        k += 1;
    }
    k
}

/// A postcard sequence of at most `N` items. Decoding an over-long sequence
/// does not fail in postcard: the extra items are read and dropped and their
/// count kept, so validation can report [`Error::CapacityExceeded`] with the
/// number requested.
#[derive(Clone, Debug, PartialEq)]
struct Bounded<T, const N: usize> {
    items: heapless::Vec<T, N>,
    requested: usize,
}

impl<T, const N: usize> Bounded<T, N> {
    const fn new() -> Self {
        Bounded {
            items: heapless::Vec::new(),
            requested: 0,
        }
    }
    /// Appends (capacity was checked by the caller's source).
    fn push(&mut self, v: T) {
        self.requested += 1;
        let _ = self.items.push(v);
    }
    fn from_iter(it: impl IntoIterator<Item = T>) -> Self {
        let mut b = Self::new();
        for v in it {
            b.push(v);
        }
        b
    }
    /// The items, or the capacity error naming `what`.
    fn get(&self, what: Item) -> Result<&[T], Error> {
        if self.requested > N {
            Err(Error::CapacityExceeded {
                what,
                limit: N,
                requested: self.requested,
            })
        } else {
            Ok(&self.items)
        }
    }
}

impl<T: Serialize, const N: usize> Serialize for Bounded<T, N> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.items.iter())
    }
}

impl<'de, T: Deserialize<'de>, const N: usize> Deserialize<'de> for Bounded<T, N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T, const N: usize>(core::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>, const N: usize> Visitor<'de> for V<T, N> {
            type Value = Bounded<T, N>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a sequence")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                // Every item takes at least one byte, so a huge length field
                // ends at the end of the payload.
                let mut b = Bounded::new();
                while let Some(v) = seq.next_element::<T>()? {
                    b.push(v);
                }
                Ok(b)
            }
        }
        d.deserialize_seq(V::<T, N>(core::marker::PhantomData))
    }
}

impl<T: MaxSize, const N: usize> MaxSize for Bounded<T, N> {
    const POSTCARD_MAX_SIZE: usize = varint_len(N) + N * T::POSTCARD_MAX_SIZE;
}

/// Borrowed bytes of at most `N` (decoded without a copy).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Bytes<'a, const N: usize>(&'a [u8]);

impl<const N: usize> Serialize for Bytes<'_, N> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_bytes(self.0)
    }
}

impl<'de: 'a, 'a, const N: usize> Deserialize<'de> for Bytes<'a, N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<const N: usize>;
        impl<'de, const N: usize> Visitor<'de> for V<N> {
            type Value = Bytes<'de, N>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("bytes")
            }
            fn visit_borrowed_bytes<E: serde::de::Error>(
                self,
                v: &'de [u8],
            ) -> Result<Self::Value, E> {
                Ok(Bytes(v))
            }
        }
        d.deserialize_bytes(V::<N>)
    }
}

impl<const N: usize> MaxSize for Bytes<'_, N> {
    const POSTCARD_MAX_SIZE: usize = varint_len(N) + N;
}

// ---------------------------------------------------------------------------
// Mission
// ---------------------------------------------------------------------------

const VALID_BYTES: usize = MAX_CELLS.div_ceil(8);

#[derive(Serialize, Deserialize, MaxSize, Clone, Copy, Debug, PartialEq)]
struct EnergyWire {
    budget: f32,
    per_metre: f32,
    per_degree: f32,
}

#[derive(Serialize, Deserialize, MaxSize, Clone, Copy, Debug, PartialEq)]
enum ModeWire {
    Radio,
    Distance { range_m: f32 },
}

#[derive(Serialize, Deserialize, MaxSize, Clone, Copy, Debug, PartialEq)]
struct RadioWire {
    tx_power_dbm: f32,
    tx_gain_dbi: f32,
    rx_gain_dbi: f32,
    frequency_hz: f32,
    sensitivity_dbm: f32,
    path_loss_exponent: f32,
    reference_distance_m: f32,
    system_loss_db: f32,
    fade_margin_db: f32,
    shadowing_sigma_db: f32,
    link_probability: f32,
    reference_loss_db: f32,
    speed_of_light: f32,
    csi_k: f32,
    csi_eps: f32,
    mode: ModeWire,
}

#[derive(Serialize, Deserialize, MaxSize, Clone, Copy, Debug, PartialEq)]
enum RewardWire {
    None,
    Csi,
    Vom,
    Both,
}

#[derive(Serialize, Deserialize, MaxSize, Clone, Copy, Debug, PartialEq)]
struct CooperationWire {
    w1: f32,
    w2: f32,
    role_based: bool,
    reward: RewardWire,
    uavs_relay: bool,
    entities_relay: bool,
    global_rendezvous: bool,
    n_meetings: u32,
    t_sys: f32,
    discount: f32,
}

#[derive(Serialize, Deserialize, MaxSize, Clone, Copy, Debug, PartialEq)]
enum AgentKindWire {
    Uav,
    StaticEntity,
    MobileEntity,
}

#[derive(Serialize, Deserialize, MaxSize, Clone, Copy, Debug, PartialEq)]
struct AgentWire {
    kind: AgentKindWire,
    /// `(x, y)`.
    cell: Option<(u16, u16)>,
}

/// POC values of the valid cells, in cell order.
// Decoded once per message by value; boxing is not available without alloc.
#[allow(clippy::large_enum_variant)]
#[derive(Serialize, Deserialize, MaxSize, Clone, Debug, PartialEq)]
enum PocWire {
    /// Every valid cell holds this value.
    Uniform(f32),
    /// One exact value per valid cell.
    Exact(Bounded<f32, MAX_CELLS>),
    /// One `U0F16` fraction of `scale` per valid cell, little-endian bits.
    Quantised {
        scale: f32,
        q: Bounded<[u8; 2], MAX_CELLS>,
    },
}

#[derive(Serialize, Deserialize, MaxSize, Clone, Debug, PartialEq)]
struct MissionWire {
    width: u16,
    height: u16,
    cell_m: f32,
    altitude_step_m: f32,
    /// Valid mask, one bit per cell (bit `c % 8` of byte `c / 8`); `None` = all valid.
    valid: Option<Bounded<u8, VALID_BYTES>>,
    pod: f32,
    energy: EnergyWire,
    radio: RadioWire,
    cooperation: CooperationWire,
    /// `(x, y)`; empty = the grid's default corners.
    aoi: Bounded<(u16, u16), MAX_AOI_VERTICES>,
    agents: Bounded<AgentWire, MAX_AGENTS>,
    poc: PocWire,
}

fn reward_wire(r: Reward) -> RewardWire {
    match r {
        Reward::None => RewardWire::None,
        Reward::Csi => RewardWire::Csi,
        Reward::Vom => RewardWire::Vom,
        Reward::Both => RewardWire::Both,
    }
}

fn reward_of(r: RewardWire) -> Reward {
    match r {
        RewardWire::None => Reward::None,
        RewardWire::Csi => Reward::Csi,
        RewardWire::Vom => Reward::Vom,
        RewardWire::Both => Reward::Both,
    }
}

/// The default AoI of a grid (its corners when all valid), as the builder derives it.
fn default_aoi(m: &Mission) -> heapless::Vec<Cell, 4> {
    let g = m.grid();
    let (w, h) = (g.width() as i32 - 1, g.height() as i32 - 1);
    let corners = [(0, 0), (w, 0), (w, h), (0, h)];
    let mut out = heapless::Vec::new();
    if corners.iter().all(|&(x, y)| g.valid_cell(x, y).is_ok()) {
        for &(x, y) in &corners {
            if let Ok(c) = g.valid_cell(x, y) {
                if out.last() != Some(&c) && out.first() != Some(&c) {
                    let _ = out.push(c);
                }
            }
        }
    }
    out
}

/// Quantises `poc` (<= `scale`) to a `U0F16` fraction of `scale`, rounding down.
fn quantise(poc: f32, scale: f32) -> u16 {
    if scale.is_nan() || poc.is_nan() || scale <= 0.0 || poc <= 0.0 {
        return 0;
    }
    let mut q = U0F16::saturating_from_num(poc / scale).to_bits();
    while q > 0 && dequantise(q, scale) > poc {
        q -= 1;
    }
    q
}

/// The value of quantised bits `q` of `scale`.
fn dequantise(q: u16, scale: f32) -> f32 {
    U0F16::from_bits(q).to_num::<f32>() * scale
}

impl MissionWire {
    fn of(m: &Mission, form: Form) -> MissionWire {
        let g = m.grid();
        let n = g.len();
        let valid = if g.n_valid() == n {
            None
        } else {
            let mut bytes = [0u8; VALID_BYTES];
            for c in 0..n {
                if g.is_valid(c as Cell) {
                    bytes[c / 8] |= 1 << (c % 8);
                }
            }
            Some(Bounded::from_iter(bytes[..n.div_ceil(8)].iter().copied()))
        };
        let xy = |c: Cell| g.xy(c);
        let aoi = if m.aoi() == default_aoi(m).as_slice() {
            Bounded::new()
        } else {
            Bounded::from_iter(m.aoi().iter().map(|&c| xy(c)))
        };
        let agents = Bounded::from_iter(m.agents().iter().map(|a| AgentWire {
            kind: match a.kind {
                AgentKind::Uav => AgentKindWire::Uav,
                AgentKind::StaticEntity => AgentKindWire::StaticEntity,
                AgentKind::MobileEntity => AgentKindWire::MobileEntity,
            },
            cell: a.cell.map(xy),
        }));
        let map = m.poc_map();
        let mut valid_values = (0..n).filter(|&c| g.is_valid(c as Cell)).map(|c| map[c]);
        let first = valid_values.next().unwrap_or(0.0);
        let uniform = valid_values.all(|v| v.to_bits() == first.to_bits());
        let values = || (0..n).filter(|&c| g.is_valid(c as Cell)).map(|c| map[c]);
        let poc = if uniform {
            PocWire::Uniform(first)
        } else {
            match form {
                Form::Full => PocWire::Exact(Bounded::from_iter(values())),
                Form::Compact => {
                    let scale = values().fold(0.0f32, f32::max);
                    PocWire::Quantised {
                        scale,
                        q: Bounded::from_iter(values().map(|v| quantise(v, scale).to_le_bytes())),
                    }
                }
            }
        };
        let e = m.energy();
        let r = m.link().params();
        let c = m.cooperation();
        MissionWire {
            width: g.width(),
            height: g.height(),
            cell_m: g.cell_m(),
            altitude_step_m: m.altitude_step_m(),
            valid,
            pod: m.sensor().pod(),
            energy: EnergyWire {
                budget: e.budget,
                per_metre: e.per_metre,
                per_degree: e.per_degree,
            },
            radio: RadioWire {
                tx_power_dbm: r.tx_power_dbm,
                tx_gain_dbi: r.tx_gain_dbi,
                rx_gain_dbi: r.rx_gain_dbi,
                frequency_hz: r.frequency_hz,
                sensitivity_dbm: r.sensitivity_dbm,
                path_loss_exponent: r.path_loss_exponent,
                reference_distance_m: r.reference_distance_m,
                system_loss_db: r.system_loss_db,
                fade_margin_db: r.fade_margin_db,
                shadowing_sigma_db: r.shadowing_sigma_db,
                link_probability: r.link_probability,
                reference_loss_db: r.reference_loss_db,
                speed_of_light: r.speed_of_light,
                csi_k: r.csi_k,
                csi_eps: r.csi_eps,
                mode: match r.mode {
                    LinkMode::Radio => ModeWire::Radio,
                    LinkMode::Distance { range_m } => ModeWire::Distance { range_m },
                },
            },
            cooperation: CooperationWire {
                w1: c.w1,
                w2: c.w2,
                role_based: c.role_based,
                reward: reward_wire(c.reward),
                uavs_relay: c.uavs_relay,
                entities_relay: c.entities_relay,
                global_rendezvous: c.global_rendezvous,
                n_meetings: c.n_meetings,
                t_sys: c.t_sys,
                discount: c.discount,
            },
            aoi,
            agents,
            poc,
        }
    }

    /// Rebuilds the mission through [`MissionBuilder`] validation into `out`.
    fn build_into(&self, kind: Kind, out: &mut Mission) -> Result<(), WireError> {
        let n = self.width as usize * self.height as usize;
        if self.width == 0 || self.height == 0 {
            return Err(Error::EmptyGrid.into());
        }
        if n > MAX_CELLS {
            return Err(Error::CapacityExceeded {
                what: Item::Cells,
                limit: MAX_CELLS,
                requested: n,
            }
            .into());
        }
        // Valid mask.
        let mut valid = [true; MAX_CELLS];
        let has_mask = match &self.valid {
            None => false,
            Some(bits) => {
                let bits = bits.get(Item::CellValues)?;
                if bits.len() != n.div_ceil(8) {
                    return Err(Error::CellCountMismatch {
                        expected: n,
                        got: bits.len() * 8,
                    }
                    .into());
                }
                for (c, v) in valid.iter_mut().enumerate().take(n) {
                    *v = bits[c / 8] & (1 << (c % 8)) != 0;
                }
                // Padding bits past the last cell must be zero.
                if n % 8 != 0 && bits[n / 8] >> (n % 8) != 0 {
                    return Err(WireError::Malformed);
                }
                true
            }
        };
        let n_valid = valid[..n].iter().filter(|v| **v).count();
        // POC of the valid cells, expanded to every cell.
        let mut poc = [0.0f32; MAX_CELLS];
        let mut fill = |values: &mut dyn Iterator<Item = f32>, got: usize| {
            if got != n_valid {
                return Err(WireError::from(Error::CellCountMismatch {
                    expected: n_valid,
                    got,
                }));
            }
            for (p, _) in poc[..n].iter_mut().zip(&valid[..n]).filter(|(_, v)| **v) {
                *p = values.next().unwrap_or(0.0);
            }
            Ok(())
        };
        match (&self.poc, kind) {
            (PocWire::Uniform(v), _) => fill(&mut core::iter::repeat(*v), n_valid)?,
            (PocWire::Exact(values), Kind::Mission) => {
                let values = values.get(Item::CellValues)?;
                fill(&mut values.iter().copied(), values.len())?
            }
            (PocWire::Quantised { scale, q }, Kind::MissionCompact) => {
                let q = q.get(Item::CellValues)?;
                let scale = *scale;
                if !(scale.is_finite() && scale >= 0.0) {
                    return Err(Error::OutOfRange {
                        what: crate::Param::PocTotal,
                        value: scale,
                        min: 0.0,
                        max: f32::MAX,
                        inclusive: true,
                    }
                    .into());
                }
                let mut it = q.iter().map(|b| dequantise(u16::from_le_bytes(*b), scale));
                fill(&mut it, q.len())?
            }
            // An exact map in a compact message or the reverse.
            _ => return Err(WireError::Malformed),
        }
        let aoi = self.aoi.get(Item::AoiVertices)?;
        let agents = self.agents.get(Item::Agents)?;

        let mut b = MissionBuilder::new(self.width, self.height, self.cell_m);
        b.valid = if has_mask { Some(&valid[..n]) } else { None };
        b.altitude_step_m = self.altitude_step_m;
        b.poc = PocSource::Table {
            values: &poc[..n],
            total: None,
        };
        b.pod = self.pod;
        b.energy = EnergyModel {
            budget: self.energy.budget,
            per_metre: self.energy.per_metre,
            per_degree: self.energy.per_degree,
        };
        let r = &self.radio;
        b.radio = RadioParams {
            tx_power_dbm: r.tx_power_dbm,
            tx_gain_dbi: r.tx_gain_dbi,
            rx_gain_dbi: r.rx_gain_dbi,
            frequency_hz: r.frequency_hz,
            sensitivity_dbm: r.sensitivity_dbm,
            path_loss_exponent: r.path_loss_exponent,
            reference_distance_m: r.reference_distance_m,
            system_loss_db: r.system_loss_db,
            fade_margin_db: r.fade_margin_db,
            shadowing_sigma_db: r.shadowing_sigma_db,
            link_probability: r.link_probability,
            reference_loss_db: r.reference_loss_db,
            speed_of_light: r.speed_of_light,
            csi_k: r.csi_k,
            csi_eps: r.csi_eps,
            mode: match r.mode {
                ModeWire::Radio => LinkMode::Radio,
                ModeWire::Distance { range_m } => LinkMode::Distance { range_m },
            },
        };
        let c = &self.cooperation;
        b.cooperation = Cooperation {
            w1: c.w1,
            w2: c.w2,
            role_based: c.role_based,
            reward: reward_of(c.reward),
            uavs_relay: c.uavs_relay,
            entities_relay: c.entities_relay,
            global_rendezvous: c.global_rendezvous,
            n_meetings: c.n_meetings,
            t_sys: c.t_sys,
            discount: c.discount,
        };
        for &(x, y) in aoi {
            b.aoi_vertex(x as i32, y as i32)?;
        }
        for a in agents {
            let spec = AgentSpec {
                kind: match a.kind {
                    AgentKindWire::Uav => AgentKind::Uav,
                    AgentKindWire::StaticEntity => AgentKind::StaticEntity,
                    AgentKindWire::MobileEntity => AgentKind::MobileEntity,
                },
                cell: a.cell.map(|(x, y)| (x as i32, y as i32)),
            };
            // Capacity checked by `get` above.
            let _ = b.agents.push(spec);
        }
        b.build_into(out)?;
        Ok(())
    }
}

/// Encodes `m` (its configuration and POC map) into `out`; returns the message length.
///
/// [`Form::Full`] round-trips exactly; [`Form::Compact`] quantises the POC
/// map (module docs). At most [`MISSION_MAX_BYTES`] bytes.
pub fn encode_mission(m: &Mission, form: Form, out: &mut [u8]) -> Result<usize, WireError> {
    let kind = match form {
        Form::Full => Kind::Mission,
        Form::Compact => Kind::MissionCompact,
    };
    seal(kind, &MissionWire::of(m, form), out)
}

/// Decodes a mission message (either form) and builds it into `out` through
/// [`MissionBuilder`] validation; returns the form it was sent in. On error
/// `out` is left as it was.
pub fn decode_mission(bytes: &[u8], out: &mut Mission) -> Result<Form, WireError> {
    let env = open_kind(bytes, &[Kind::Mission, Kind::MissionCompact])?;
    let wire: MissionWire = take_all(env.payload)?;
    wire.build_into(env.kind, out)?;
    Ok(if env.kind == Kind::Mission {
        Form::Full
    } else {
        Form::Compact
    })
}

// ---------------------------------------------------------------------------
// Mission identity
// ---------------------------------------------------------------------------

/// FNV-1a, 64 bits: offset basis.
const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
/// FNV-1a, 64 bits: prime.
const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

/// FNV-1a over bytes fed in order.
struct Fnv1a(u64);

impl Fnv1a {
    // Not inlined: about 50 call sites, each an unrolled 64-bit multiply
    // loop when inlined (4 KB of flash on a Cortex-M4 instead of under 1 KB).
    #[inline(never)]
    fn bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(FNV_PRIME);
        }
    }
    fn u8(&mut self, v: u8) {
        self.bytes(&[v]);
    }
    fn u16(&mut self, v: u16) {
        self.bytes(&v.to_le_bytes());
    }
    fn u32(&mut self, v: u32) {
        self.bytes(&v.to_le_bytes());
    }
    fn f32(&mut self, v: f32) {
        self.u32(v.to_bits());
    }
}

/// The identity of mission `m` ([`Mission::identity`] returns it, computed
/// once when the mission is built): the 64-bit FNV-1a hash of its content
/// in this order, integers little-endian, every `f32` by its bits, `bool` one byte 0/1:
///
/// 1. grid: width, height (u16), `cell_m`, then one byte per cell, 1 valid / 0 not;
/// 2. the POC map, one `f32` per cell;
/// 3. `altitude_step_m`, `pod`; energy: budget, per metre, per degree;
/// 4. radio: the 15 `f32` of [`RadioParams`] in declaration order, then the
///    mode: 0 (radio) or 1 followed by `range_m` (distance);
/// 5. cooperation: `w1`, `w2`, `role_based`, reward (u8: none 0, csi 1, vom 2,
///    both 3), `uavs_relay`, `entities_relay`, `global_rendezvous`,
///    `n_meetings` (u32), `t_sys`, `discount`;
/// 6. the AoI: count (u16), then each vertex's cell (u16);
/// 7. the agents: count (u16), then per agent its kind (u8: uav 0, static 1,
///    mobile 2) and cell (u16, 0xFFFF for none);
/// 8. the start: `s0` (u16), then per agent its energy (`f32`), heading (u8,
///    0xFF for none), start visited, last exchanges (two u16).
///
/// Everything a mission message carries, and the start state a remainder
/// mission adds: a mission decoded from its exact message ([`Form::Full`])
/// has the identity of the one encoded. Integer and bit operations only, no
/// floating-point arithmetic or formatting: identical on every target.
pub fn mission_identity(m: &Mission) -> u64 {
    let mut h = Fnv1a(FNV_OFFSET);
    let g = m.grid();
    h.u16(g.width());
    h.u16(g.height());
    h.f32(g.cell_m());
    for &v in g.valid_mask() {
        h.u8(u8::from(v));
    }
    for &p in m.poc_map() {
        h.f32(p);
    }
    h.f32(m.altitude_step_m());
    h.f32(m.sensor().pod());
    let e = m.energy();
    for v in [e.budget, e.per_metre, e.per_degree] {
        h.f32(v);
    }
    let r = m.link().params();
    for v in [
        r.tx_power_dbm,
        r.tx_gain_dbi,
        r.rx_gain_dbi,
        r.frequency_hz,
        r.sensitivity_dbm,
        r.path_loss_exponent,
        r.reference_distance_m,
        r.system_loss_db,
        r.fade_margin_db,
        r.shadowing_sigma_db,
        r.link_probability,
        r.reference_loss_db,
        r.speed_of_light,
        r.csi_k,
        r.csi_eps,
    ] {
        h.f32(v);
    }
    match r.mode {
        LinkMode::Radio => h.u8(0),
        LinkMode::Distance { range_m } => {
            h.u8(1);
            h.f32(range_m);
        }
    }
    let c = m.cooperation();
    h.f32(c.w1);
    h.f32(c.w2);
    h.u8(u8::from(c.role_based));
    h.u8(c.reward as u8);
    h.u8(u8::from(c.uavs_relay));
    h.u8(u8::from(c.entities_relay));
    h.u8(u8::from(c.global_rendezvous));
    h.u32(c.n_meetings);
    h.f32(c.t_sys);
    h.f32(c.discount);
    h.u16(m.aoi().len() as u16);
    for &v in m.aoi() {
        h.u16(v);
    }
    h.u16(m.agents().len() as u16);
    for a in m.agents() {
        h.u8(a.kind as u8);
        h.u16(a.cell.unwrap_or(0xFFFF));
    }
    h.u16(m.s0());
    for i in 0..m.agents().len() {
        if let Some(a) = m.agent_start(i) {
            h.f32(a.energy);
            h.u8(a.heading.unwrap_or(0xFF));
            h.u8(u8::from(a.start_visited));
            h.u16(a.last_etd);
            h.u16(a.last_relay);
        }
    }
    h.0
}

/// Checks that a message's mission identity `found` is `m`'s.
fn check_mission(m: &Mission, found: u64) -> Result<(), WireError> {
    let expected = m.identity();
    if found != expected {
        return Err(WireError::WrongMission { expected, found });
    }
    Ok(())
}

// ---------------------------------------------------------------------------
// Plan
// ---------------------------------------------------------------------------

#[derive(Serialize, Deserialize, MaxSize, Clone, Debug, PartialEq)]
struct PlanWire {
    /// Identity of the mission the plan is for ([`Mission::identity`]), little-endian.
    mission: [u8; 8],
    /// Grid width, cells (so the cells can be checked and drawn without the mission).
    width: u16,
    /// Grid height, cells.
    height: u16,
    /// UAV paths of cell indices.
    paths: Bounded<Bounded<u16, MAX_STEPS>, MAX_AGENTS>,
}

/// Encodes `plan`, a plan for mission `m` (its grid size and identity go
/// with it), into `out`; returns the message length (at most [`PLAN_MAX_BYTES`]).
pub fn encode_plan(plan: &Plan, m: &Mission, out: &mut [u8]) -> Result<usize, WireError> {
    let g = m.grid();
    encode_plan_parts(plan, m.identity(), g.width(), g.height(), out)
}

/// Encodes a plan message as it is (e.g. one decoded with [`decode_plan`]);
/// returns the message length (at most [`PLAN_MAX_BYTES`]).
pub fn encode_plan_message(msg: &PlanMessage, out: &mut [u8]) -> Result<usize, WireError> {
    encode_plan_parts(&msg.plan, msg.mission, msg.width, msg.height, out)
}

fn encode_plan_parts(
    plan: &Plan,
    mission: u64,
    width: u16,
    height: u16,
    out: &mut [u8],
) -> Result<usize, WireError> {
    let wire = PlanWire {
        mission: mission.to_le_bytes(),
        width,
        height,
        paths: Bounded::from_iter(
            plan.paths
                .iter()
                .map(|p| Bounded::from_iter(p.iter().copied())),
        ),
    };
    seal(Kind::Plan, &wire, out)
}

/// A decoded plan with the mission identity and grid size it was made for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlanMessage {
    /// Identity of the mission the plan was made for ([`Mission::identity`]).
    pub mission: u64,
    /// Grid width, cells.
    pub width: u16,
    /// Grid height, cells.
    pub height: u16,
    /// The UAV paths (each non-empty, every cell on the grid).
    pub plan: Plan,
}

/// Decodes a plan message: capacities, a non-empty path per UAV and every cell
/// on the message's grid are checked; adjacency, validity and energy are the
/// mission's to check ([`decode_plan_for`]).
pub fn decode_plan(bytes: &[u8]) -> Result<PlanMessage, WireError> {
    let env = open_kind(bytes, &[Kind::Plan])?;
    let wire: PlanWire = take_all(env.payload)?;
    let (w, h) = (wire.width, wire.height);
    if w == 0 || h == 0 {
        return Err(Error::EmptyGrid.into());
    }
    let n = w as usize * h as usize;
    if n > MAX_CELLS {
        return Err(Error::CapacityExceeded {
            what: Item::Cells,
            limit: MAX_CELLS,
            requested: n,
        }
        .into());
    }
    let mut plan = Plan::new();
    for (u, path) in wire.paths.get(Item::PlanPaths)?.iter().enumerate() {
        let cells = path.get(Item::PathSteps)?;
        if cells.is_empty() {
            return Err(Error::EmptyPath { uav: u as u8 }.into());
        }
        if let Some(&c) = cells.iter().find(|&&c| c as usize >= n) {
            return Err(Error::CellOffGrid {
                x: (c % w) as i32,
                y: (c / w) as i32,
                width: w,
                height: h,
            }
            .into());
        }
        plan.push_path(cells)?;
    }
    Ok(PlanMessage {
        mission: u64::from_le_bytes(wire.mission),
        width: w,
        height: h,
        plan,
    })
}

/// Decodes a plan message for mission `m`: its grid must be the mission's
/// ([`WireError::GridMismatch`]), it must have been made for `m`
/// ([`WireError::WrongMission`]), and the plan must pass [`Mission::validate_plan`].
pub fn decode_plan_for(bytes: &[u8], m: &Mission) -> Result<Plan, WireError> {
    let msg = decode_plan(bytes)?;
    let g = m.grid();
    if (msg.width, msg.height) != (g.width(), g.height()) {
        return Err(WireError::GridMismatch {
            got: msg.width as usize * msg.height as usize,
            expected: g.len(),
        });
    }
    check_mission(m, msg.mission)?;
    m.validate_plan(&msg.plan)?;
    Ok(msg.plan)
}

// ---------------------------------------------------------------------------
// Knowledge
// ---------------------------------------------------------------------------

const MAX_COUNTS: usize = MAX_AGENTS * MAX_CELLS;

#[derive(Serialize, Deserialize, MaxSize, Clone, Copy, Debug, PartialEq)]
struct KnowledgeWire<'a> {
    /// Identity of the mission ([`Mission::identity`]), little-endian.
    mission: [u8; 8],
    agent: u8,
    n_agents: u8,
    cells: u16,
    step: u16,
    last_exchange_etd: u16,
    last_exchange_relay: u16,
    /// `counts[n * cells + c]`.
    #[serde(borrow)]
    counts: Bytes<'a, MAX_COUNTS>,
}

/// One agent's knowledge (SPEC 5 and 8): its visit counts `HC[agent][n][c]`
/// for every agent `n` and cell `c`, and its last-exchange steps.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KnowledgeSnapshot {
    /// Identity of the mission the knowledge belongs to ([`Mission::identity`]).
    pub mission: u64,
    /// Whose knowledge this is (agent index).
    pub agent: u8,
    /// Agents in the team (`n` runs over `0..n_agents`).
    pub n_agents: u8,
    /// Cells of the grid (`c` runs over `0..cells`).
    pub cells: u16,
    /// Step at which the snapshot was taken.
    pub step: u16,
    /// Step of the agent's last exchange with an explorer (`s_i` of `VoM^ETD`).
    pub last_exchange_etd: u16,
    /// Step of the agent's last exchange with a relay (`s_i` of `VoM^R`).
    pub last_exchange_relay: u16,
    /// `counts[n * cells + c] = HC[agent][n][c]`; entries past `n_agents * cells` are unused.
    pub counts: [u8; MAX_AGENTS * MAX_CELLS],
}

impl Default for KnowledgeSnapshot {
    fn default() -> Self {
        KnowledgeSnapshot::new()
    }
}

impl KnowledgeSnapshot {
    /// An empty snapshot (one agent, one cell, no visits), for statics.
    pub const fn new() -> KnowledgeSnapshot {
        KnowledgeSnapshot {
            mission: 0,
            agent: 0,
            n_agents: 1,
            cells: 1,
            step: 0,
            last_exchange_etd: 0,
            last_exchange_relay: 0,
            counts: [0; MAX_AGENTS * MAX_CELLS],
        }
    }

    /// `HC[agent][n][c]` (0 outside the snapshot).
    pub fn count(&self, n: usize, c: usize) -> u8 {
        if n < self.n_agents as usize && c < self.cells as usize {
            self.counts[n * self.cells as usize + c]
        } else {
            0
        }
    }

    /// The used counts, `n_agents * cells` of them.
    pub fn used_counts(&self) -> &[u8] {
        let len = (self.n_agents as usize * self.cells as usize).min(MAX_COUNTS);
        &self.counts[..len]
    }

    /// Checks the header fields (sizes within capacity, agent in the team, steps in order).
    pub fn check(&self) -> Result<(), WireError> {
        check_header(
            self.agent,
            self.n_agents,
            self.cells,
            self.step,
            self.last_exchange_etd,
            self.last_exchange_relay,
        )
    }

    /// Fills this snapshot from `k`: agent `agent`'s counts of a team of
    /// `n_agents` on a grid of `cells` cells of the mission of identity
    /// `mission` ([`Mission::identity`]), taken at `step`, with its last
    /// exchanges at `last_exchange_etd` and `last_exchange_relay`.
    #[allow(clippy::too_many_arguments)]
    pub fn capture(
        &mut self,
        k: &Knowledge,
        mission: u64,
        agent: usize,
        n_agents: usize,
        cells: usize,
        step: u16,
        last_exchange_etd: u16,
        last_exchange_relay: u16,
    ) -> Result<(), WireError> {
        if n_agents > MAX_AGENTS {
            return Err(Error::CapacityExceeded {
                what: Item::Agents,
                limit: MAX_AGENTS,
                requested: n_agents,
            }
            .into());
        }
        if cells > MAX_CELLS {
            return Err(Error::CapacityExceeded {
                what: Item::Cells,
                limit: MAX_CELLS,
                requested: cells,
            }
            .into());
        }
        check_header(
            agent.min(255) as u8,
            n_agents as u8,
            cells as u16,
            step,
            last_exchange_etd,
            last_exchange_relay,
        )?;
        self.mission = mission;
        self.agent = agent as u8;
        self.n_agents = n_agents as u8;
        self.cells = cells as u16;
        self.step = step;
        self.last_exchange_etd = last_exchange_etd;
        self.last_exchange_relay = last_exchange_relay;
        for n in 0..n_agents {
            self.counts[n * cells..(n + 1) * cells].copy_from_slice(&k.hc[agent][n][..cells]);
        }
        Ok(())
    }
}

fn check_header(
    agent: u8,
    n_agents: u8,
    cells: u16,
    step: u16,
    last_etd: u16,
    last_relay: u16,
) -> Result<(), WireError> {
    if n_agents as usize > MAX_AGENTS {
        return Err(Error::CapacityExceeded {
            what: Item::Agents,
            limit: MAX_AGENTS,
            requested: n_agents as usize,
        }
        .into());
    }
    if cells == 0 {
        return Err(Error::EmptyGrid.into());
    }
    if cells as usize > MAX_CELLS {
        return Err(Error::CapacityExceeded {
            what: Item::Cells,
            limit: MAX_CELLS,
            requested: cells as usize,
        }
        .into());
    }
    if agent >= n_agents {
        return Err(WireError::AgentOutOfRange { agent, n_agents });
    }
    for last_exchange in [last_etd, last_relay] {
        if last_exchange > step {
            return Err(WireError::ExchangeAfterStep {
                step,
                last_exchange,
            });
        }
    }
    Ok(())
}

/// Agent `agent`'s snapshot of `k` (see [`KnowledgeSnapshot::capture`]); about 8 KiB by value.
#[allow(clippy::too_many_arguments)]
pub fn snapshot(
    k: &Knowledge,
    mission: u64,
    agent: usize,
    n_agents: usize,
    cells: usize,
    step: u16,
    last_exchange_etd: u16,
    last_exchange_relay: u16,
) -> Result<KnowledgeSnapshot, WireError> {
    let mut s = KnowledgeSnapshot::new();
    s.capture(
        k,
        mission,
        agent,
        n_agents,
        cells,
        step,
        last_exchange_etd,
        last_exchange_relay,
    )?;
    Ok(s)
}

/// Merges a partner's snapshot into agent `agent`'s knowledge (SPEC 5): for
/// every `n` and `c` of the snapshot, `HC[agent][n][c] = max(HC[agent][n][c], snapshot)`.
/// Merging every partner's snapshot, taken before the step's exchanges,
/// gives the simultaneous exchange of SPEC 7 ([`Knowledge::exchange`]).
pub fn merge_into(
    k: &mut Knowledge,
    agent: usize,
    snap: &KnowledgeSnapshot,
) -> Result<(), WireError> {
    snap.check()?;
    if agent >= snap.n_agents as usize {
        return Err(WireError::AgentOutOfRange {
            agent: agent.min(255) as u8,
            n_agents: snap.n_agents,
        });
    }
    let cells = snap.cells as usize;
    for n in 0..snap.n_agents as usize {
        let theirs = &snap.counts[n * cells..(n + 1) * cells];
        for (mine, &t) in k.hc[agent][n][..cells].iter_mut().zip(theirs) {
            if t > *mine {
                *mine = t;
            }
        }
    }
    Ok(())
}

/// Encodes a knowledge snapshot into `out`; returns the message length (at most
/// [`KNOWLEDGE_MAX_BYTES`]).
pub fn encode_knowledge(snap: &KnowledgeSnapshot, out: &mut [u8]) -> Result<usize, WireError> {
    snap.check()?;
    let wire = KnowledgeWire {
        mission: snap.mission.to_le_bytes(),
        agent: snap.agent,
        n_agents: snap.n_agents,
        cells: snap.cells,
        step: snap.step,
        last_exchange_etd: snap.last_exchange_etd,
        last_exchange_relay: snap.last_exchange_relay,
        counts: Bytes(snap.used_counts()),
    };
    seal(Kind::Knowledge, &wire, out)
}

/// Decodes a knowledge-snapshot message into `out` (left as it was on error).
pub fn decode_knowledge(bytes: &[u8], out: &mut KnowledgeSnapshot) -> Result<(), WireError> {
    decode_knowledge_with(bytes, out, |_| Ok(()))
}

/// Decodes a knowledge snapshot for mission `m`: its grid and team must be the
/// mission's, and it must have been taken in `m` ([`WireError::WrongMission`]);
/// `out` is left as it was on error.
pub fn decode_knowledge_for(
    bytes: &[u8],
    m: &Mission,
    out: &mut KnowledgeSnapshot,
) -> Result<(), WireError> {
    decode_knowledge_with(bytes, out, |w| {
        if w.cells as usize != m.grid().len() {
            return Err(WireError::GridMismatch {
                got: w.cells as usize,
                expected: m.grid().len(),
            });
        }
        if w.n_agents as usize != m.agents().len() {
            return Err(Error::CapacityExceeded {
                what: Item::Agents,
                limit: m.agents().len(),
                requested: w.n_agents as usize,
            }
            .into());
        }
        check_mission(m, u64::from_le_bytes(w.mission))
    })
}

fn decode_knowledge_with(
    bytes: &[u8],
    out: &mut KnowledgeSnapshot,
    check: impl Fn(&KnowledgeWire<'_>) -> Result<(), WireError>,
) -> Result<(), WireError> {
    let env = open_kind(bytes, &[Kind::Knowledge])?;
    let w: KnowledgeWire<'_> = take_all(env.payload)?;
    check_header(
        w.agent,
        w.n_agents,
        w.cells,
        w.step,
        w.last_exchange_etd,
        w.last_exchange_relay,
    )?;
    let expected = w.n_agents as usize * w.cells as usize;
    if w.counts.0.len() != expected {
        return Err(Error::CellCountMismatch {
            expected,
            got: w.counts.0.len(),
        }
        .into());
    }
    check(&w)?;
    out.mission = u64::from_le_bytes(w.mission);
    out.agent = w.agent;
    out.n_agents = w.n_agents;
    out.cells = w.cells;
    out.step = w.step;
    out.last_exchange_etd = w.last_exchange_etd;
    out.last_exchange_relay = w.last_exchange_relay;
    out.counts[..expected].copy_from_slice(w.counts.0);
    out.counts[expected..].fill(0);
    Ok(())
}
