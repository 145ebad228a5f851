//! Fragmentation of messages for radios whose frames are small (LoRa and SiK
//! radios carry at most 255 bytes per frame).
//!
//! [`split`] cuts a message (any byte string of at most [`MAX_MESSAGE_BYTES`],
//! usually one of [`crate::wire`]'s messages) into frames of at most
//! `frame_len` bytes; a [`Reassembler`] puts them back together. Fragments
//! may be lost, duplicated and reordered on the way: the receiver stores them
//! in any order, ignores duplicates and yields the whole message exactly once,
//! when its last missing fragment arrives. The sender repairs losses by
//! sending fragments again ([`fragment`] builds any single one), e.g. in
//! rounds until the receiver confirms (the acknowledgement is the host's).
//!
//! # Frame layout
//!
//! Every integer little-endian; [`OVERHEAD_BYTES`] = 19 bytes per frame.
//!
//! | offset | bytes | field |
//! |---:|---:|---|
//! | 0 | 1 | [`FRAGMENT_MAGIC`] (`0xFA`; a whole wire message starts with `'N'`) |
//! | 1 | 2 | message id (chosen by the sender, one per message) |
//! | 3 | 2 | fragment index, `0..count` |
//! | 5 | 2 | fragment count (at least 1, at most [`MAX_FRAGMENTS`]) |
//! | 7 | 4 | total message length, bytes (a knowledge snapshot of the host capacities is 65,575) |
//! | 11 | 4 | CRC-32 of the whole message ([`crate::wire::crc32`]) |
//! | 15 | `len` | payload: message bytes `index * chunk ..` |
//! | 15 + `len` | 4 | CRC-32 of the frame's bytes before it |
//!
//! The payload split is a function of the total length `t` and the count `c`
//! alone: every fragment but the last carries `chunk = ceil(t / c)` bytes,
//! the last the remaining `t - (c - 1) chunk` (at least 1). The sender picks
//! the smallest count whose chunk fits its frames,
//! `c = max(1, ceil(t / (frame_len - 19)))`, so fragments are of nearly equal
//! size. The receiver checks each frame's length against this rule.
//!
//! # Message ids and the reassembly rule
//!
//! A [`Reassembler`] holds one message at a time. Ids are compared in serial
//! number arithmetic (RFC 1982, 16 bits): `b` is newer than `a` when
//! `b - a` (wrapping) lies in `1..=32767`.
//! - A fragment of the current id is stored (or ignored if already stored);
//!   one whose count, length or message CRC differ from the first fragment
//!   seen for that id is rejected ([`FragmentError::Inconsistent`]).
//! - A fragment of a **newer** id drops the current message, delivered or not
//!   (a half-received one is lost: [`Received::Stored`] names it), and starts
//!   the new one.
//! - A fragment of an **older** id is rejected ([`FragmentError::Stale`]) and
//!   changes nothing. A sender that restarts its ids should make the receiver
//!   [`Reassembler::reset`].
//! - Once complete, the message is checked against its CRC and yielded
//!   ([`Received::Complete`]) once; later copies of its fragments are
//!   [`Received::Duplicate`].
//!
//! Every input is checked; nothing panics, nothing allocates.

use core::fmt;

use crate::wire::{crc32, MAX_MESSAGE_BYTES};

/// First byte of every fragment.
pub const FRAGMENT_MAGIC: u8 = 0xFA;
/// Header bytes before the payload (magic, id, index, count, length, message CRC).
pub const HEADER_BYTES: usize = 15;
/// Bytes after the payload: the frame's CRC-32.
pub const CRC_BYTES: usize = 4;
/// Bytes of every frame that are not payload.
pub const OVERHEAD_BYTES: usize = HEADER_BYTES + CRC_BYTES;
/// Smallest frame [`split`] accepts, bytes (13 bytes of payload each).
pub const MIN_FRAME_BYTES: usize = 32;
/// Largest frame, bytes (a LoRa / SiK frame).
pub const MAX_FRAME_BYTES: usize = 255;
/// Largest payload of one frame, bytes.
pub const MAX_CHUNK_BYTES: usize = MAX_FRAME_BYTES - OVERHEAD_BYTES;
/// Most fragments of one message: a [`MAX_MESSAGE_BYTES`] message in
/// [`MIN_FRAME_BYTES`] frames.
pub const MAX_FRAGMENTS: usize = MAX_MESSAGE_BYTES.div_ceil(MIN_FRAME_BYTES - OVERHEAD_BYTES);

const BITMAP_WORDS: usize = MAX_FRAGMENTS.div_ceil(32);

// The header's fields hold every length (32 bits) and count (16 bits).
const _: () = assert!(MAX_MESSAGE_BYTES <= u32::MAX as usize);
const _: () = assert!(MAX_FRAGMENTS <= u16::MAX as usize);

/// Which header field of a fragment disagrees with the message it claims to be part of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HeaderField {
    /// The fragment count.
    Count,
    /// The total message length.
    TotalLength,
    /// The CRC-32 of the whole message.
    MessageCrc,
}

impl HeaderField {
    /// The field's name, as in the module docs.
    pub const fn name(self) -> &'static str {
        match self {
            HeaderField::Count => "fragment count",
            HeaderField::TotalLength => "total length",
            HeaderField::MessageCrc => "message CRC",
        }
    }
}

/// Why a message could not be split or a fragment was not taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum FragmentError {
    /// Splitting: the frame length is outside `min..=max` bytes.
    FrameLength {
        /// The frame length asked for, bytes.
        len: usize,
        /// Smallest frame, bytes ([`MIN_FRAME_BYTES`]).
        min: usize,
        /// Largest frame, bytes ([`MAX_FRAME_BYTES`]).
        max: usize,
    },
    /// The message is longer than the limit: [`MAX_MESSAGE_BYTES`] when
    /// splitting, the storage `N` of a [`Reassembler<N>`] when receiving.
    MessageTooLong {
        /// Message length, bytes.
        len: usize,
        /// The limit, bytes.
        max: usize,
    },
    /// Splitting: the fragment index is not below the message's fragment count.
    IndexOutOfRange {
        /// The index.
        index: usize,
        /// The message's fragment count.
        count: usize,
    },
    /// [`fragment`]: the output buffer is too small.
    BufferTooSmall {
        /// Bytes the fragment needs.
        needed: usize,
        /// Bytes given.
        got: usize,
    },
    /// Receiving: the frame is shorter than a header and CRC
    /// ([`OVERHEAD_BYTES`]) or longer than [`MAX_FRAME_BYTES`].
    BadFrameLength {
        /// Frame length, bytes.
        len: usize,
    },
    /// Receiving: the first byte is not [`FRAGMENT_MAGIC`].
    BadMagic {
        /// The first byte.
        got: u8,
    },
    /// Receiving: the frame's CRC does not match: the frame was damaged.
    BadCrc {
        /// The CRC in the frame.
        stored: u32,
        /// The CRC of the bytes received.
        computed: u32,
    },
    /// Receiving: count and total length admit no split (count 0, more
    /// fragments than bytes or than [`MAX_FRAGMENTS`], or a last fragment
    /// left empty, or chunks longer than [`MAX_CHUNK_BYTES`]).
    BadLayout {
        /// The fragment count in the header.
        count: u16,
        /// The total length in the header, bytes.
        total: u32,
    },
    /// Receiving: the index is not below the count.
    BadIndex {
        /// The index in the header.
        index: u16,
        /// The count in the header.
        count: u16,
    },
    /// Receiving: the payload length is not the one the layout gives this index.
    PayloadLength {
        /// The fragment index.
        index: u16,
        /// Payload bytes in the frame.
        got: usize,
        /// Payload bytes the layout gives the index.
        expected: usize,
    },
    /// Receiving: a header field differs from the first fragment of the same id.
    Inconsistent {
        /// The message id.
        id: u16,
        /// The field that differs.
        field: HeaderField,
        /// Its value in this fragment.
        got: u32,
        /// Its value in the message being reassembled.
        expected: u32,
    },
    /// Receiving: the id is older than the current message's (module docs).
    Stale {
        /// The fragment's id.
        id: u16,
        /// The current message's id.
        current: u16,
    },
    /// Receiving: every fragment arrived but the message's CRC does not
    /// match; the message is dropped.
    BadMessageCrc {
        /// The message id.
        id: u16,
        /// The CRC in the headers.
        stored: u32,
        /// The CRC of the reassembled bytes.
        computed: u32,
    },
}

impl fmt::Display for FragmentError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            FragmentError::FrameLength { len, min, max } => {
                write!(f, "frame length {len} bytes outside {min}..={max}")
            }
            FragmentError::MessageTooLong { len, max } => {
                write!(f, "message of {len} bytes exceeds the limit of {max} bytes")
            }
            FragmentError::IndexOutOfRange { index, count } => {
                write!(f, "fragment index {index} out of range: the message has {count} fragments")
            }
            FragmentError::BufferTooSmall { needed, got } => {
                write!(f, "output buffer of {got} bytes too small: the fragment needs {needed}")
            }
            FragmentError::BadFrameLength { len } => write!(
                f,
                "fragment of {len} bytes: a fragment has {OVERHEAD_BYTES}..={MAX_FRAME_BYTES} bytes"
            ),
            FragmentError::BadMagic { got } => {
                write!(f, "not a fragment: first byte {got:#04x}, expected {FRAGMENT_MAGIC:#04x}")
            }
            FragmentError::BadCrc { stored, computed } => write!(
                f,
                "fragment CRC mismatch (stored {stored:#010x}, computed {computed:#010x}): the frame is damaged"
            ),
            FragmentError::BadLayout { count, total } => write!(
                f,
                "fragment header: {count} fragments cannot carry {total} bytes (at most {MAX_FRAGMENTS} fragments of at most {MAX_CHUNK_BYTES} bytes, none empty)"
            ),
            FragmentError::BadIndex { index, count } => {
                write!(f, "fragment index {index} out of range: the header says {count} fragments")
            }
            FragmentError::PayloadLength { index, got, expected } => write!(
                f,
                "fragment {index} carries {got} payload bytes, its layout gives {expected}"
            ),
            FragmentError::Inconsistent { id, field, got, expected } => write!(
                f,
                "fragment of message {id}: {} {got} differs from the message's {expected}",
                field.name()
            ),
            FragmentError::Stale { id, current } => write!(
                f,
                "fragment of message {id}, older than the current message {current}"
            ),
            FragmentError::BadMessageCrc { id, stored, computed } => write!(
                f,
                "message {id} reassembled with CRC {computed:#010x}, its fragments say {stored:#010x}: dropped"
            ),
        }
    }
}

/// The payload length of every fragment but the last, for a message of
/// `total` bytes in `count` fragments; `None` if no split has that shape.
fn chunk_len(total: usize, count: usize) -> Option<usize> {
    if count == 0 || count > MAX_FRAGMENTS {
        return None;
    }
    if total == 0 {
        return (count == 1).then_some(0);
    }
    let chunk = total.div_ceil(count);
    (chunk <= MAX_CHUNK_BYTES && (count - 1).saturating_mul(chunk) < total).then_some(chunk)
}

/// Payload length of fragment `index` (< `count`) with chunks of `chunk` bytes.
fn payload_len(total: usize, count: usize, chunk: usize, index: usize) -> usize {
    if index + 1 < count {
        chunk
    } else {
        total - (count - 1) * chunk
    }
}

/// Fragments of a message of `message_len` bytes in frames of at most
/// `frame_len` bytes: `max(1, ceil(message_len / (frame_len - 17)))`.
pub fn fragment_count(message_len: usize, frame_len: usize) -> Result<usize, FragmentError> {
    if !(MIN_FRAME_BYTES..=MAX_FRAME_BYTES).contains(&frame_len) {
        return Err(FragmentError::FrameLength {
            len: frame_len,
            min: MIN_FRAME_BYTES,
            max: MAX_FRAME_BYTES,
        });
    }
    if message_len > MAX_MESSAGE_BYTES {
        return Err(FragmentError::MessageTooLong {
            len: message_len,
            max: MAX_MESSAGE_BYTES,
        });
    }
    Ok(message_len.div_ceil(frame_len - OVERHEAD_BYTES).max(1))
}

/// Writes fragment `index` of `message` (id `message_id`, frames of at most
/// `frame_len` bytes) into `out`; returns its length, bytes (at most `frame_len`).
/// For retransmitting single fragments; [`split`] makes them all.
pub fn fragment(
    message: &[u8],
    message_id: u16,
    frame_len: usize,
    index: usize,
    out: &mut [u8],
) -> Result<usize, FragmentError> {
    let count = fragment_count(message.len(), frame_len)?;
    write_fragment(message, crc32(message), message_id, count, index, out)
}

/// [`fragment`] with the message's CRC and fragment count already computed.
fn write_fragment(
    message: &[u8],
    message_crc: u32,
    message_id: u16,
    count: usize,
    index: usize,
    out: &mut [u8],
) -> Result<usize, FragmentError> {
    if index >= count {
        return Err(FragmentError::IndexOutOfRange { index, count });
    }
    let total = message.len();
    // fragment_count's count always has a layout (see the module docs).
    let chunk = chunk_len(total, count).ok_or(FragmentError::MessageTooLong {
        len: total,
        max: MAX_MESSAGE_BYTES,
    })?;
    let len = payload_len(total, count, chunk, index);
    let needed = OVERHEAD_BYTES + len;
    if out.len() < needed {
        return Err(FragmentError::BufferTooSmall {
            needed,
            got: out.len(),
        });
    }
    let start = index * chunk;
    let payload = message
        .get(start..start + len)
        .ok_or(FragmentError::IndexOutOfRange { index, count })?;
    out[0] = FRAGMENT_MAGIC;
    out[1..3].copy_from_slice(&message_id.to_le_bytes());
    // Every value fits in 16 bits (the const asserts above).
    out[3..5].copy_from_slice(&(index as u16).to_le_bytes());
    out[5..7].copy_from_slice(&(count as u16).to_le_bytes());
    out[7..11].copy_from_slice(&(total as u32).to_le_bytes());
    out[11..15].copy_from_slice(&message_crc.to_le_bytes());
    out[HEADER_BYTES..HEADER_BYTES + len].copy_from_slice(payload);
    let body = HEADER_BYTES + len;
    let crc = crc32(&out[..body]);
    out[body..needed].copy_from_slice(&crc.to_le_bytes());
    Ok(needed)
}

/// Cuts `message` into fragments of at most `frame_len` bytes
/// ([`MIN_FRAME_BYTES`]`..=`[`MAX_FRAME_BYTES`]) with id `message_id`, and
/// passes each to `out` in index order; returns the fragment count. Checks
/// everything before the first call of `out`: on an error, `out` is never called.
pub fn split(
    message: &[u8],
    message_id: u16,
    frame_len: usize,
    mut out: impl FnMut(&[u8]),
) -> Result<usize, FragmentError> {
    let count = fragment_count(message.len(), frame_len)?;
    let crc = crc32(message);
    let mut frame = [0u8; MAX_FRAME_BYTES];
    for index in 0..count {
        let n = write_fragment(message, crc, message_id, count, index, &mut frame)?;
        out(&frame[..n]);
    }
    Ok(count)
}

/// The header of a fragment that passed its checks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Header {
    /// Message id.
    pub id: u16,
    /// Fragment index, `0..count`.
    pub index: u16,
    /// Fragments of the message.
    pub count: u16,
    /// Message length, bytes.
    pub total: u32,
    /// CRC-32 of the whole message.
    pub message_crc: u32,
}

fn u16_at(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

/// Checks one frame on its own (length, magic, CRC, layout, index, payload
/// length) and returns its header and payload.
pub fn parse(frame: &[u8]) -> Result<(Header, &[u8]), FragmentError> {
    if !(OVERHEAD_BYTES..=MAX_FRAME_BYTES).contains(&frame.len()) {
        return Err(FragmentError::BadFrameLength { len: frame.len() });
    }
    if frame[0] != FRAGMENT_MAGIC {
        return Err(FragmentError::BadMagic { got: frame[0] });
    }
    let body = frame.len() - CRC_BYTES;
    let stored = u32_at(frame, body);
    let computed = crc32(&frame[..body]);
    if stored != computed {
        return Err(FragmentError::BadCrc { stored, computed });
    }
    let h = Header {
        id: u16_at(frame, 1),
        index: u16_at(frame, 3),
        count: u16_at(frame, 5),
        total: u32_at(frame, 7),
        message_crc: u32_at(frame, 11),
    };
    let chunk = chunk_len(h.total as usize, h.count as usize).ok_or(FragmentError::BadLayout {
        count: h.count,
        total: h.total,
    })?;
    if h.index >= h.count {
        return Err(FragmentError::BadIndex {
            index: h.index,
            count: h.count,
        });
    }
    let payload = &frame[HEADER_BYTES..body];
    let expected = payload_len(h.total as usize, h.count as usize, chunk, h.index as usize);
    if payload.len() != expected {
        return Err(FragmentError::PayloadLength {
            index: h.index,
            got: payload.len(),
            expected,
        });
    }
    Ok((h, payload))
}

/// What a [`Reassembler`] did with a fragment.
#[derive(Debug, PartialEq, Eq)]
pub enum Received<'a> {
    /// Stored; the message is not complete yet.
    Stored {
        /// Fragments of the message received so far.
        received: usize,
        /// Fragments of the message.
        count: usize,
        /// The id of a message this fragment's newer id dropped before it was complete.
        dropped: Option<u16>,
    },
    /// Already stored, or of the message already delivered: ignored.
    Duplicate,
    /// The last missing fragment: the whole message (CRC checked). Yielded once
    /// per message. (A one-fragment message of a newer id also drops a
    /// half-received one; only [`Received::Stored`] reports that.)
    Complete(&'a [u8]),
}

#[derive(Clone, Copy, Debug)]
struct Current {
    id: u16,
    count: u16,
    total: u32,
    crc: u32,
    chunk: usize,
    received: usize,
    delivered: bool,
}

/// Puts fragments back together, one message at a time (rules in the module
/// docs), in `N` bytes of storage (messages of up to `N` bytes; the default
/// holds every wire message). Its size is `N` bytes, a bitmap of
/// `4 ceil(MAX_FRAGMENTS / 32)` bytes and about 32 bytes of state (`N + 104`
/// on a 64-bit target with the default capacities); `const fn new`, so it can
/// live in a static.
pub struct Reassembler<const N: usize = MAX_MESSAGE_BYTES> {
    buf: [u8; N],
    have: [u32; BITMAP_WORDS],
    current: Option<Current>,
}

impl<const N: usize> Default for Reassembler<N> {
    fn default() -> Self {
        Reassembler::new()
    }
}

/// `b` is newer than `a` in 16-bit serial number arithmetic (RFC 1982).
fn newer(b: u16, a: u16) -> bool {
    let d = b.wrapping_sub(a);
    d != 0 && d < 0x8000
}

impl<const N: usize> Reassembler<N> {
    /// An empty reassembler, waiting for any message id.
    pub const fn new() -> Reassembler<N> {
        Reassembler {
            buf: [0; N],
            have: [0; BITMAP_WORDS],
            current: None,
        }
    }

    /// Forgets the current message (for a sender that restarted its ids).
    pub fn reset(&mut self) {
        self.current = None;
        self.have = [0; BITMAP_WORDS];
    }

    /// Id of the current message (being received or last delivered), if any.
    pub fn current_id(&self) -> Option<u16> {
        self.current.map(|c| c.id)
    }

    /// Fragments received of the current message and its count (`(0, 0)` if none).
    pub fn progress(&self) -> (usize, usize) {
        self.current
            .map_or((0, 0), |c| (c.received, c.count as usize))
    }

    /// Whether fragment `index` of the current message has arrived
    /// (the indices a sender must repeat are those without).
    pub fn has(&self, index: usize) -> bool {
        match self.current {
            Some(c) if index < c.count as usize => self.bit(index),
            _ => false,
        }
    }

    fn bit(&self, index: usize) -> bool {
        self.have
            .get(index / 32)
            .is_some_and(|w| w & (1 << (index % 32)) != 0)
    }

    fn start(&mut self, h: &Header, chunk: usize) {
        self.have = [0; BITMAP_WORDS];
        self.current = Some(Current {
            id: h.id,
            count: h.count,
            total: h.total,
            crc: h.message_crc,
            chunk,
            received: 0,
            delivered: false,
        });
    }

    /// Takes one received frame. Errors leave the reassembler as it was,
    /// except [`FragmentError::BadMessageCrc`], which drops the message.
    pub fn push(&mut self, frame: &[u8]) -> Result<Received<'_>, FragmentError> {
        let (h, payload) = parse(frame)?;
        if h.total as usize > N {
            return Err(FragmentError::MessageTooLong {
                len: h.total as usize,
                max: N,
            });
        }
        // parse checked the layout.
        let chunk = chunk_len(h.total as usize, h.count as usize).unwrap_or(0);
        let mut dropped = None;
        match self.current {
            Some(c) if c.id == h.id => {
                for (field, got, expected) in [
                    (HeaderField::Count, h.count as u32, c.count as u32),
                    (HeaderField::TotalLength, h.total, c.total),
                    (HeaderField::MessageCrc, h.message_crc, c.crc),
                ] {
                    if got != expected {
                        return Err(FragmentError::Inconsistent {
                            id: h.id,
                            field,
                            got,
                            expected,
                        });
                    }
                }
                if c.delivered {
                    return Ok(Received::Duplicate);
                }
            }
            Some(c) if !newer(h.id, c.id) => {
                return Err(FragmentError::Stale {
                    id: h.id,
                    current: c.id,
                });
            }
            Some(c) => {
                if !c.delivered {
                    dropped = Some(c.id);
                }
                self.start(&h, chunk);
            }
            None => self.start(&h, chunk),
        }
        let index = h.index as usize;
        if self.bit(index) {
            return Ok(Received::Duplicate);
        }
        let Some(mut c) = self.current else {
            return Ok(Received::Duplicate);
        };
        let at = index.saturating_mul(c.chunk);
        let (Some(dst), Some(word)) = (
            self.buf.get_mut(at..at.saturating_add(payload.len())),
            self.have.get_mut(index / 32),
        ) else {
            // Unreachable: total <= N and index < count <= MAX_FRAGMENTS.
            return Err(FragmentError::MessageTooLong {
                len: h.total as usize,
                max: N,
            });
        };
        dst.copy_from_slice(payload);
        *word |= 1 << (index % 32);
        c.received += 1;
        if c.received < c.count as usize {
            self.current = Some(c);
            return Ok(Received::Stored {
                received: c.received,
                count: c.count as usize,
                dropped,
            });
        }
        let message = &self.buf[..c.total as usize];
        let computed = crc32(message);
        if computed != c.crc {
            self.reset();
            return Err(FragmentError::BadMessageCrc {
                id: h.id,
                stored: c.crc,
                computed,
            });
        }
        c.delivered = true;
        self.current = Some(c);
        Ok(Received::Complete(&self.buf[..c.total as usize]))
    }
}
