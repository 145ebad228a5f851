//! The fragmentation layer (core/src/fragment.rs): every message size over
//! the frame sizes of small radios, a seeded lossy channel (losses,
//! duplicates, reordering) with retransmission rounds, interleaved messages,
//! garbage and truncated frames, and random streams that must never panic.
//!
//! Expected values come from the layout in the module docs, worked out here:
//! a message of `t` bytes in frames of `f` bytes has
//! `c = max(1, ceil(t / (f - 19)))` fragments, all but the last carrying
//! `ceil(t / c)` bytes.

use nartplan_core::fragment::{
    fragment, fragment_count, parse, split, FragmentError, HeaderField, Reassembler, Received,
    FRAGMENT_MAGIC, MAX_FRAGMENTS, MAX_FRAME_BYTES, MIN_FRAME_BYTES, OVERHEAD_BYTES,
};
use nartplan_core::wire::{crc32, MAX_MESSAGE_BYTES};
use proptest::prelude::*;

const FRAMES: [usize; 4] = [32, 64, 200, 255];

/// splitmix64: the test's own seeded generator.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn shuffle<T>(&mut self, v: &mut [T]) {
        for i in (1..v.len()).rev() {
            v.swap(i, self.below(i + 1));
        }
    }
}

fn message(len: usize, seed: u64) -> Vec<u8> {
    let mut r = Rng(seed);
    (0..len).map(|_| r.next() as u8).collect()
}

fn frames(msg: &[u8], id: u16, frame_len: usize) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    let n = split(msg, id, frame_len, |f| out.push(f.to_vec())).unwrap();
    assert_eq!(n, out.len());
    out
}

/// A frame built from the layout table of the module docs (any field values).
fn raw_frame(id: u16, index: u16, count: u16, total: u32, msg_crc: u32, payload: &[u8]) -> Vec<u8> {
    let mut f = vec![FRAGMENT_MAGIC];
    f.extend_from_slice(&id.to_le_bytes());
    f.extend_from_slice(&index.to_le_bytes());
    f.extend_from_slice(&count.to_le_bytes());
    f.extend_from_slice(&total.to_le_bytes());
    f.extend_from_slice(&msg_crc.to_le_bytes());
    f.extend_from_slice(payload);
    let crc = crc32(&f);
    f.extend_from_slice(&crc.to_le_bytes());
    f
}

/// Expected fragment count and chunk, from the documented formulas.
fn expected_layout(t: usize, f: usize) -> (usize, usize) {
    let p = f - 19;
    let c = if t == 0 { 1 } else { t.div_ceil(p) };
    let chunk = if t == 0 { 0 } else { t.div_ceil(c) };
    (c, chunk)
}

#[test]
fn crc_is_the_zlib_one() {
    // The standard check value of CRC-32/ISO-HDLC.
    assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
}

#[test]
fn published_sizes() {
    // 1 magic + 2 id + 2 index + 2 count + 4 length + 4 message CRC + 4 frame CRC.
    assert_eq!(OVERHEAD_BYTES, 19);
    assert_eq!(MIN_FRAME_BYTES, 32);
    assert_eq!(MAX_FRAME_BYTES, 255);
    // The largest message in the smallest frames: 13 payload bytes each.
    assert_eq!(MAX_FRAGMENTS, MAX_MESSAGE_BYTES.div_ceil(13));
}

#[test]
fn reassembler_size() {
    // Storage, a bitmap of ceil(MAX_FRAGMENTS / 32) words and a few fields.
    let bitmap = MAX_FRAGMENTS.div_ceil(32) * 4;
    let n = std::mem::size_of::<Reassembler<64>>();
    eprintln!("Reassembler<64>: {n} bytes (bitmap {bitmap})");
    assert!(n >= 64 + bitmap && n <= 64 + bitmap + 48, "{n}");
}

#[test]
fn one_frame_byte_by_byte() {
    // A 3-byte message, id 0x1234, in 32-byte frames: one 22-byte fragment.
    let msg = [1u8, 2, 3];
    let f = frames(&msg, 0x1234, 32);
    assert_eq!(f.len(), 1);
    let c = crc32(&msg).to_le_bytes();
    let mut want = vec![
        0xFA, 0x34, 0x12, 0, 0, 1, 0, 3, 0, 0, 0, c[0], c[1], c[2], c[3], 1, 2, 3,
    ];
    let fc = crc32(&want).to_le_bytes();
    want.extend_from_slice(&fc);
    assert_eq!(f[0], want);
}

#[test]
fn hundred_bytes_in_32_byte_frames() {
    // t = 100, payload room 32 - 19 = 13: c = ceil(100 / 13) = 8, chunk =
    // ceil(100 / 8) = 13, last = 100 - 7 * 13 = 9 bytes: seven 32-byte frames
    // and one of 28.
    let msg = message(100, 1);
    let f = frames(&msg, 9, 32);
    let lens: Vec<usize> = f.iter().map(|x| x.len()).collect();
    assert_eq!(lens, vec![32, 32, 32, 32, 32, 32, 32, 28]);
    // t = 31 in 32-byte frames: c = 3, chunk = 11, last = 9 (not 13, 13, 5).
    let f = frames(&message(31, 2), 9, 32);
    let lens: Vec<usize> = f.iter().map(|x| x.len()).collect();
    assert_eq!(lens, vec![30, 30, 28]);
}

#[test]
fn every_size_over_every_frame_size() {
    let mut r: Reassembler = Reassembler::new();
    let mut id = 0u16;
    let big = message(MAX_MESSAGE_BYTES, 42);
    for f in FRAMES {
        // Every size up to 8,230 bytes (the largest message of the former
        // default capacities), then every 97th and the largest: the host
        // set's 65,575-byte snapshots would make every size take minutes.
        for t in
            (0..=MAX_MESSAGE_BYTES).filter(|&t| t <= 8230 || t % 97 == 0 || t == MAX_MESSAGE_BYTES)
        {
            let msg = &big[..t];
            id = id.wrapping_add(1);
            let (c, chunk) = expected_layout(t, f);
            assert_eq!(fragment_count(t, f), Ok(c));
            let mut delivered = 0;
            let mut k = 0;
            let n = split(msg, id, f, |fr| {
                let want = if k + 1 < c {
                    chunk
                } else {
                    t - (c - 1) * chunk
                };
                assert_eq!(
                    fr.len(),
                    OVERHEAD_BYTES + want,
                    "t {t}, f {f}, fragment {k}"
                );
                assert!(fr.len() <= f);
                match r.push(fr).unwrap() {
                    Received::Complete(got) => {
                        assert_eq!(k + 1, c);
                        assert_eq!(got, msg, "t {t}, f {f}");
                        delivered += 1;
                    }
                    Received::Stored {
                        received, count, ..
                    } => {
                        assert_eq!((received, count), (k + 1, c));
                    }
                    Received::Duplicate => panic!("fresh fragment taken as a duplicate"),
                }
                k += 1;
            })
            .unwrap();
            assert_eq!(n, c);
            assert_eq!(delivered, 1, "t {t}, f {f}");
        }
    }
}

/// Sends `msg` over a channel that drops each frame with probability 0.3,
/// duplicates a surviving one with probability 0.2 and shuffles each round;
/// every round repeats the fragments the receiver still lacks. Returns the rounds taken.
fn lossy_transfer(r: &mut Reassembler, msg: &[u8], id: u16, f: usize, rng: &mut Rng) -> usize {
    let all = frames(msg, id, f);
    let mut delivered = 0;
    for round in 1..=200 {
        let mut wire: Vec<&Vec<u8>> = Vec::new();
        for (i, fr) in all.iter().enumerate() {
            // The acknowledgement of the lacking fragments (a host's job) is
            // taken here from the receiver's bitmap, once per round.
            if r.current_id() == Some(id) && r.has(i) {
                continue;
            }
            if rng.unit() < 0.3 {
                continue;
            }
            wire.push(fr);
            if rng.unit() < 0.2 {
                wire.push(fr);
            }
        }
        rng.shuffle(&mut wire);
        for fr in wire {
            match r.push(fr).unwrap() {
                Received::Complete(got) => {
                    assert_eq!(got, msg, "size {}, frame {f}", msg.len());
                    delivered += 1;
                }
                Received::Stored { dropped, .. } => assert_eq!(dropped, None),
                Received::Duplicate => {}
            }
        }
        if r.current_id() == Some(id) && r.progress().0 == all.len() {
            assert_eq!(delivered, 1, "delivered exactly once");
            // Late copies after delivery change nothing.
            for fr in &all {
                assert_eq!(r.push(fr), Ok(Received::Duplicate));
            }
            return round;
        }
    }
    panic!("not complete after 200 rounds");
}

#[test]
fn lossy_channel_with_retransmission() {
    let mut rng = Rng(0x10_55);
    let mut r: Reassembler = Reassembler::new();
    let mut id = 100u16;
    let mut rounds = Vec::new();
    for f in FRAMES {
        // The README's message sizes, those within this build's MAX_MESSAGE_BYTES.
        let sizes = [0, 1, 15, 16, 137, 410, 799, 1159, 4527, MAX_MESSAGE_BYTES];
        for t in sizes.into_iter().filter(|&t| t <= MAX_MESSAGE_BYTES) {
            let msg = message(t, t as u64 ^ f as u64);
            id = id.wrapping_add(1);
            rounds.push(lossy_transfer(&mut r, &msg, id, f, &mut rng));
        }
    }
    // 65535 is older than the current id (140): 65535 - 140 >= 32768.
    let msg = message(500, 7);
    let f = frames(&msg, 65535, 64);
    assert_eq!(
        r.push(&f[0]),
        Err(FragmentError::Stale {
            id: 65535,
            current: id
        })
    );
    // After a reset, ids wrap around: 65535 -> 0 is a newer message.
    r.reset();
    lossy_transfer(&mut r, &msg, 65535, 64, &mut rng);
    lossy_transfer(&mut r, &msg, 0, 64, &mut rng);
    assert!(rounds.iter().any(|&n| n > 1), "the channel lost something");
    eprintln!(
        "lossy channel: {} messages, rounds to complete min {} max {} mean {:.2}",
        rounds.len(),
        rounds.iter().min().unwrap(),
        rounds.iter().max().unwrap(),
        rounds.iter().sum::<usize>() as f64 / rounds.len() as f64
    );
}

#[test]
fn newer_id_drops_a_half_received_message() {
    let a = message(300, 1);
    let b = message(200, 2);
    let fa = frames(&a, 5, 64); // ceil(300 / 47) = 7 fragments
    let fb = frames(&b, 6, 64); // ceil(200 / 47) = 5 fragments
    assert_eq!((fa.len(), fb.len()), (7, 5));
    let mut r: Reassembler = Reassembler::new();
    for fr in &fa[..3] {
        assert!(matches!(
            r.push(fr),
            Ok(Received::Stored { dropped: None, .. })
        ));
    }
    // Interleaved: B's first fragment drops A (3 of 7 received).
    assert_eq!(
        r.push(&fb[4]),
        Ok(Received::Stored {
            received: 1,
            count: 5,
            dropped: Some(5)
        })
    );
    // The rest of A is stale now, and changes nothing.
    for fr in &fa[3..] {
        assert_eq!(r.push(fr), Err(FragmentError::Stale { id: 5, current: 6 }));
    }
    assert_eq!(r.progress(), (1, 5));
    let mut got = None;
    for fr in fb[..4].iter().rev() {
        if let Received::Complete(m) = r.push(fr).unwrap() {
            got = Some(m.to_vec());
        }
    }
    assert_eq!(got.as_deref(), Some(&b[..]));
    // A complete message is not reported as dropped by the next one.
    let c = frames(&a, 7, 255);
    assert_eq!(c.len(), 2); // ceil(300 / 238)
    assert!(matches!(
        r.push(&c[1]),
        Ok(Received::Stored { dropped: None, .. })
    ));
    // Serial arithmetic: from 7, ids 7 + 1 ..= 7 + 32767 are newer, 7 + 32768 is older.
    assert_eq!(
        r.push(&frames(&a, 7 + 32768, 255)[0]),
        Err(FragmentError::Stale {
            id: 7 + 32768,
            current: 7
        })
    );
    assert!(matches!(
        r.push(&frames(&a, 7 + 32767, 255)[0]),
        Ok(Received::Stored {
            dropped: Some(7),
            ..
        })
    ));
    // reset() accepts any id again.
    r.reset();
    assert_eq!(r.current_id(), None);
    assert!(matches!(r.push(&fa[0]), Ok(Received::Stored { .. })));
}

#[test]
fn two_interleaved_streams_need_two_reassemblers() {
    // Two senders (ids 1.. and 1000..) interleaved on one channel, split by the
    // host by id range into two reassemblers: both messages arrive.
    let a = message(1000, 3);
    let b = message(700, 4);
    let fa = frames(&a, 1, 200);
    let fb = frames(&b, 1000, 32);
    let (mut ra, mut rb): (Reassembler, Reassembler) = (Reassembler::new(), Reassembler::new());
    let mut got = (None, None);
    let mut ia = fa.iter();
    let mut ib = fb.iter();
    loop {
        let (x, y) = (ia.next(), ib.next());
        if x.is_none() && y.is_none() {
            break;
        }
        for fr in [x, y].into_iter().flatten() {
            let id = parse(fr).unwrap().0.id;
            let (r, slot) = if id < 1000 {
                (&mut ra, &mut got.0)
            } else {
                (&mut rb, &mut got.1)
            };
            if let Received::Complete(m) = r.push(fr).unwrap() {
                *slot = Some(m.to_vec());
            }
        }
    }
    assert_eq!(got.0.as_deref(), Some(&a[..]));
    assert_eq!(got.1.as_deref(), Some(&b[..]));
}

#[test]
fn garbage_and_truncated_frames() {
    let msg = message(100, 5);
    let f = frames(&msg, 3, 32);
    let mut r: Reassembler = Reassembler::new();
    for len in 0..OVERHEAD_BYTES {
        assert_eq!(
            r.push(&f[0][..len]),
            Err(FragmentError::BadFrameLength { len })
        );
    }
    assert_eq!(
        r.push(&[0u8; 256]),
        Err(FragmentError::BadFrameLength { len: 256 })
    );
    // Truncated by 1..=15 bytes: the CRC is read from the wrong place.
    for cut in 1..=f[0].len() - OVERHEAD_BYTES {
        let t = &f[0][..f[0].len() - cut];
        assert!(
            matches!(r.push(t), Err(FragmentError::BadCrc { .. })),
            "cut {cut}"
        );
    }
    // A whole wire message is not a fragment.
    let mut env = f[0].clone();
    env[0] = b'N';
    assert_eq!(r.push(&env), Err(FragmentError::BadMagic { got: b'N' }));
    // Every single bit flip past the magic is caught by the frame CRC.
    for bit in 8..f[0].len() * 8 {
        let mut g = f[0].clone();
        g[bit / 8] ^= 1 << (bit % 8);
        assert!(
            matches!(r.push(&g), Err(FragmentError::BadCrc { .. })),
            "bit {bit}"
        );
    }
    assert_eq!(r.current_id(), None, "no garbage was stored");
    // A seeded stream of random bytes is rejected, frame by frame.
    let mut rng = Rng(99);
    for _ in 0..2000 {
        let len = rng.below(300);
        let mut g: Vec<u8> = (0..len).map(|_| rng.next() as u8).collect();
        if rng.below(2) == 0 && !g.is_empty() {
            g[0] = FRAGMENT_MAGIC;
        }
        assert!(r.push(&g).is_err());
    }
    // The clean frames still go through afterwards.
    let mut out = None;
    for fr in &f {
        if let Received::Complete(m) = r.push(fr).unwrap() {
            out = Some(m.to_vec());
        }
    }
    assert_eq!(out.as_deref(), Some(&msg[..]));
}

#[test]
fn inconsistent_headers_get_typed_errors() {
    let crc = crc32(&[7u8; 10]);
    let mut r: Reassembler = Reassembler::new();
    // Count 0, and 4 fragments for 9 bytes (chunk 3 leaves the last one empty).
    for (count, total) in [(0u16, 10u32), (4, 9), (2, 0), (11, 10)] {
        let f = raw_frame(1, 0, count, total, crc, &[7; 3]);
        assert_eq!(r.push(&f), Err(FragmentError::BadLayout { count, total }));
    }
    // More fragments than MAX_FRAGMENTS, or chunks longer than 236 bytes.
    let f = raw_frame(1, 0, MAX_FRAGMENTS as u16 + 1, u32::MAX, crc, &[7; 3]);
    assert!(matches!(r.push(&f), Err(FragmentError::BadLayout { .. })));
    let f = raw_frame(1, 0, 1, 239, crc, &[7; 3]);
    assert!(matches!(
        r.push(&f),
        Err(FragmentError::BadLayout {
            count: 1,
            total: 239
        })
    ));
    // Index out of range.
    let f = raw_frame(1, 2, 2, 10, crc, &[7; 5]);
    assert_eq!(
        r.push(&f),
        Err(FragmentError::BadIndex { index: 2, count: 2 })
    );
    // 10 bytes in 2 fragments: 5 each; 4 bytes in fragment 0 is wrong.
    let f = raw_frame(1, 0, 2, 10, crc, &[7; 4]);
    assert_eq!(
        r.push(&f),
        Err(FragmentError::PayloadLength {
            index: 0,
            got: 4,
            expected: 5
        })
    );
    // A good first fragment, then ones of the same id that disagree.
    let good = raw_frame(1, 0, 2, 10, crc, &[7; 5]);
    assert!(matches!(
        r.push(&good),
        Ok(Received::Stored { received: 1, .. })
    ));
    let f = raw_frame(1, 1, 5, 10, crc, &[7; 2]);
    assert_eq!(
        r.push(&f),
        Err(FragmentError::Inconsistent {
            id: 1,
            field: HeaderField::Count,
            got: 5,
            expected: 2
        })
    );
    let f = raw_frame(1, 1, 2, 9, crc, &[7; 4]);
    assert_eq!(
        r.push(&f),
        Err(FragmentError::Inconsistent {
            id: 1,
            field: HeaderField::TotalLength,
            got: 9,
            expected: 10
        })
    );
    let f = raw_frame(1, 1, 2, 10, crc ^ 1, &[7; 5]);
    assert_eq!(
        r.push(&f),
        Err(FragmentError::Inconsistent {
            id: 1,
            field: HeaderField::MessageCrc,
            got: crc ^ 1,
            expected: crc
        })
    );
    assert_eq!(r.progress(), (1, 2), "rejected fragments change nothing");
    // The second half with other bytes but the same headers: the message CRC fails.
    let f = raw_frame(1, 1, 2, 10, crc, &[8; 5]);
    let mut bad = [7u8; 10];
    bad[5..].fill(8);
    assert_eq!(
        r.push(&f),
        Err(FragmentError::BadMessageCrc {
            id: 1,
            stored: crc,
            computed: crc32(&bad)
        })
    );
    assert_eq!(r.current_id(), None, "the bad message is dropped");
    // Small storage: a 64-byte reassembler refuses a 65-byte message.
    let mut small: Reassembler<64> = Reassembler::new();
    let f = frames(&message(65, 1), 2, 64);
    assert_eq!(
        small.push(&f[0]),
        Err(FragmentError::MessageTooLong { len: 65, max: 64 })
    );
    let m64 = message(64, 1);
    let mut out = None;
    for fr in frames(&m64, 3, 32) {
        if let Received::Complete(m) = small.push(&fr).unwrap() {
            out = Some(m.to_vec());
        }
    }
    assert_eq!(out.as_deref(), Some(&m64[..]));
}

#[test]
fn split_checks_its_inputs() {
    let msg = message(100, 1);
    let mut called = false;
    for len in [0, 17, 31, 256, 1000] {
        assert_eq!(
            split(&msg, 1, len, |_| called = true),
            Err(FragmentError::FrameLength {
                len,
                min: 32,
                max: 255
            })
        );
    }
    let big = vec![0u8; MAX_MESSAGE_BYTES + 1];
    assert_eq!(
        split(&big, 1, 255, |_| called = true),
        Err(FragmentError::MessageTooLong {
            len: MAX_MESSAGE_BYTES + 1,
            max: MAX_MESSAGE_BYTES
        })
    );
    assert!(!called);
    let mut buf = [0u8; 255];
    // 100 bytes in 32-byte frames: 8 fragments, the last 9 + 19 = 28 bytes.
    assert_eq!(
        fragment(&msg, 1, 32, 8, &mut buf),
        Err(FragmentError::IndexOutOfRange { index: 8, count: 8 })
    );
    assert_eq!(
        fragment(&msg, 1, 32, 7, &mut buf[..27]),
        Err(FragmentError::BufferTooSmall {
            needed: 28,
            got: 27
        })
    );
    // fragment() builds the same bytes as split().
    let all = frames(&msg, 1, 32);
    for (i, fr) in all.iter().enumerate() {
        let n = fragment(&msg, 1, 32, i, &mut buf).unwrap();
        assert_eq!(&buf[..n], &fr[..]);
    }
}

#[derive(Clone, Debug)]
enum Op {
    /// Fragment `index` (mod count) of message `msg`, maybe with a bit flipped or cut short.
    Frag {
        msg: usize,
        index: usize,
        flip: Option<usize>,
        cut: usize,
    },
    /// Random bytes, sometimes starting with the magic.
    Garbage(Vec<u8>, bool),
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        6 => (0usize..4, any::<usize>(), prop::option::weighted(0.1, any::<usize>()), prop_oneof![8 => Just(0usize), 1 => 1usize..40])
            .prop_map(|(msg, index, flip, cut)| Op::Frag { msg, index, flip, cut }),
        1 => (prop::collection::vec(any::<u8>(), 0..300), any::<bool>()).prop_map(|(g, m)| Op::Garbage(g, m)),
    ]
}

proptest! {
    #[test]
    fn random_fragment_streams_never_panic(
        sizes in prop::collection::vec(0usize..=MAX_MESSAGE_BYTES.min(2000), 4),
        frame in prop::sample::select(FRAMES.to_vec()),
        base in any::<u16>(),
        ops in prop::collection::vec(op(), 0..300),
    ) {
        // Four messages with ids base, base + 1, ...: a Complete must be the message of its id.
        let msgs: Vec<Vec<u8>> = sizes.iter().enumerate().map(|(k, &t)| message(t, k as u64 + base as u64)).collect();
        let fr: Vec<Vec<Vec<u8>>> = msgs.iter().enumerate().map(|(k, m)| frames(m, base.wrapping_add(k as u16), frame)).collect();
        let mut r: Reassembler = Reassembler::new();
        let mut small: Reassembler<100> = Reassembler::new();
        for o in ops {
            let f = match o {
                Op::Frag { msg, index, flip, cut } => {
                    let mut f = fr[msg][index % fr[msg].len()].clone();
                    if let Some(b) = flip {
                        let b = b % (f.len() * 8);
                        f[b / 8] ^= 1 << (b % 8);
                    }
                    f.truncate(f.len().saturating_sub(cut));
                    f
                }
                Op::Garbage(mut g, magic) => {
                    if magic && !g.is_empty() {
                        g[0] = FRAGMENT_MAGIC;
                    }
                    g
                }
            };
            for rr in [&mut r as &mut dyn Push, &mut small] {
                if let Some((id, m)) = rr.push_complete(&f) {
                    let k = id.wrapping_sub(base) as usize;
                    prop_assert!(k < 4, "completed an unknown id");
                    prop_assert_eq!(&m, &msgs[k]);
                }
            }
        }
    }
}

/// Both storage sizes behind one interface in the proptest.
trait Push {
    /// Pushes a frame; on completion, the message's id and bytes.
    fn push_complete(&mut self, f: &[u8]) -> Option<(u16, Vec<u8>)>;
}

impl<const N: usize> Push for Reassembler<N> {
    fn push_complete(&mut self, f: &[u8]) -> Option<(u16, Vec<u8>)> {
        let id = parse(f).ok().map(|(h, _)| h.id);
        match self.push(f) {
            Ok(Received::Complete(m)) => {
                let m = m.to_vec();
                assert_eq!(self.current_id(), id);
                Some((id.unwrap_or_default(), m))
            }
            _ => None,
        }
    }
}
