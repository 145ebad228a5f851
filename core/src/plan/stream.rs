//! Jumps of the chains' xoshiro128++ streams in O(log c) (SPEC section 12).
//!
//! The state transition of xoshiro128 is linear over GF(2): one step is a
//! 128 x 128 bit matrix `A` with characteristic polynomial `p(x)` of degree
//! 128. Advancing by `n` steps is `A^n = q(A)` with `q(x) = x^n mod p(x)`
//! (Cayley-Hamilton), and `q(A) s` is computed with 128 steps: the sum of
//! `A^i s` over the set coefficients `i` of `q`. The generator's `jump()`
//! is this with `q = x^(2^64) mod p` (its published constant).
//!
//! Chain `c` starts `c * 2^64` steps in. [`JUMPS`]`[k]` = `x^(2^(64 + k)) mod p`
//! for `k = 0..32` (worked out at compile time by squaring), so the jump of
//! chain `c` applies `JUMPS[k]` for every set bit `k` of `c`: at most 32 (12
//! for `c < MAX_CHAINS`) applications of 128 steps each, against `c` calls
//! of `jump()`. The powers of `A` commute, so the order does not matter.

use rand_core::SeedableRng;

use super::anneal::ChainRng;

/// The characteristic polynomial `p(x)` of xoshiro128's linear engine,
/// coefficients of `x^0 ..= x^127` (bit `i` = coefficient of `x^i`; the
/// `x^128` term is implicit). Found by Berlekamp-Massey on a bit of the state
/// sequence; the unit test checks that `x^(2^64) mod p` is the generator's
/// published jump polynomial.
const CHARPOLY: u128 = 0x00fc_65a2_0062_54b1_1b48_9db6_de18_fc01;

/// `a * x mod p`.
const fn mul_x(a: u128) -> u128 {
    let carry = a >> 127;
    let r = a << 1;
    if carry != 0 {
        r ^ CHARPOLY
    } else {
        r
    }
}

/// `a * b mod p` (shift and add, from the highest coefficient of `a`).
const fn mul_mod(a: u128, b: u128) -> u128 {
    let mut r = 0u128;
    let mut i = 128;
    while i > 0 {
        i -= 1;
        r = mul_x(r);
        if (a >> i) & 1 != 0 {
            r ^= b;
        }
    }
    r
}

/// `x^(2^(64 + k)) mod p` for `k = 0..32`: `x` squared `64 + k` times.
pub const JUMPS: [u128; 32] = {
    let mut q = 2u128; // x
    let mut i = 0;
    while i < 64 {
        q = mul_mod(q, q);
        i += 1;
    }
    let mut t = [0u128; 32];
    let mut k = 0;
    while k < 32 {
        t[k] = q;
        q = mul_mod(q, q);
        k += 1;
    }
    t
};

/// One step of xoshiro128's linear engine (the state update of `next_u32`).
fn step(s: &mut [u32; 4]) {
    let t = s[1] << 9;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = s[3].rotate_left(11);
}

/// The state `q(A) s`: the sum of `A^i s` over the set coefficients of `q`.
fn apply(q: u128, s: [u32; 4]) -> [u32; 4] {
    let mut cur = s;
    let mut acc = [0u32; 4];
    for i in 0..128 {
        if (q >> i) & 1 != 0 {
            for (a, c) in acc.iter_mut().zip(cur) {
                *a ^= c;
            }
        }
        step(&mut cur);
    }
    acc
}

/// `rng` advanced by `jumps` jumps of 2^64 steps: the generator `jumps`
/// calls of `jump()` would give, with at most 32 applications of a jump
/// polynomial (one per set bit of `jumps`).
pub fn jump_by(rng: &ChainRng, jumps: u32) -> ChainRng {
    let bytes = rng.state();
    let mut s = [0u32; 4];
    for (w, b) in s.iter_mut().zip(bytes.chunks_exact(4)) {
        *w = u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
    }
    for (k, &q) in JUMPS.iter().enumerate() {
        if (jumps >> k) & 1 != 0 {
            s = apply(q, s);
        }
    }
    let mut seed = [0u8; 16];
    for (b, w) in seed.chunks_exact_mut(4).zip(s) {
        b.copy_from_slice(&w.to_le_bytes());
    }
    // A nonzero state stays nonzero (A is invertible), so `from_seed` takes
    // it as it is.
    ChainRng::from_seed(seed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_jump_is_the_published_constant() {
        // xoshiro128's jump(): words 0x8764000b, 0xf542d2d3, 0x6fa035c3,
        // 0x77f2db5b, bit b of word w being the coefficient of x^(32 w + b).
        let published: u128 = 0x77f2_db5b_6fa0_35c3_f542_d2d3_8764_000b;
        assert_eq!(JUMPS[0], published);
        // Squaring doubles the exponent: x^(2^65) = (x^(2^64))^2.
        assert_eq!(JUMPS[1], mul_mod(published, published));
    }

    #[test]
    fn one_step_is_multiplication_by_x() {
        // q = x: one step, as next_u32 does it.
        use rand_core::Rng;
        let mut r = ChainRng::seed_from_u64(42);
        let s0 = r.state();
        let mut s = [0u32; 4];
        for (w, b) in s.iter_mut().zip(s0.chunks_exact(4)) {
            *w = u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
        }
        let _ = r.next_u32();
        let mut want = [0u8; 16];
        for (b, w) in want.chunks_exact_mut(4).zip(apply(2, s)) {
            b.copy_from_slice(&w.to_le_bytes());
        }
        assert_eq!(r.state(), want);
    }
}
