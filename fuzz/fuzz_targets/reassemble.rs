//! The fragment reassembler (core/src/fragment.rs) never panics, on raw
//! frames and on valid fragments of one message delivered in any order, with
//! duplicates and losses chosen by the input. What it yields is always a
//! message whose CRC its fragments carried, and the valid message, once all
//! its fragments arrived, exactly once and byte for byte.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nartplan_core::fragment::{self, Reassembler, Received};
use nartplan_core::wire::{crc32, MAX_MESSAGE_BYTES};

fuzz_target!(|data: &[u8]| {
    // 1. Raw frames: a length byte, then that many bytes, repeated.
    let mut big: Reassembler = Reassembler::new();
    let mut small: Reassembler<64> = Reassembler::new();
    let mut rest = data;
    while let Some((&len, tail)) = rest.split_first() {
        let n = (len as usize).min(tail.len());
        let (frame, tail) = tail.split_at(n);
        rest = tail;
        let header = fragment::parse(frame).ok().map(|(h, _)| h);
        if let Ok(Received::Complete(m)) = big.push(frame) {
            let h = header.expect("a complete message from a frame that does not parse");
            assert_eq!(m.len(), h.total as usize);
            assert_eq!(crc32(m), h.message_crc);
        }
        if let Ok(Received::Complete(m)) = small.push(frame) {
            assert!(m.len() <= 64);
        }
    }

    // 2. Valid fragments of a message made of the input, in the order the input picks.
    let Some((&f, body)) = data.split_first() else {
        return;
    };
    let frame_len = 32 + f as usize % (fragment::MAX_FRAME_BYTES - 31);
    let (msg, picks) = body.split_at((body.len() / 2).min(MAX_MESSAGE_BYTES));
    let mut frames = Vec::new();
    let count = fragment::split(msg, u16::from(f), frame_len, |fr| frames.push(fr.to_vec()))
        .expect("any message of the input fits");
    assert_eq!(count, frames.len());
    let mut r: Reassembler = Reassembler::new();
    let mut seen = vec![false; count];
    let mut delivered = 0;
    for &p in picks {
        let i = p as usize % count;
        seen[i] = true;
        if let Received::Complete(m) = r.push(&frames[i]).expect("a valid fragment") {
            assert_eq!(m, msg);
            delivered += 1;
        }
    }
    let all = seen.iter().all(|&s| s);
    assert_eq!(delivered, usize::from(all), "delivered exactly once when complete");
});
