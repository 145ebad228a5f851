//! The chain's Metropolis acceptance without the exponential where no draw
//! but 0 can pass it.

use crate::plan::anneal::{metropolis, METROPOLIS_FLOOR, SMALLEST_DRAW};
use crate::plan::moves::unit;
use core::convert::Infallible;
use rand_core::TryRng;

/// Every `f32` exponent from -17 down to -110 (below -103.98 `e^x` is
/// below the smallest subnormal, and `expf` returns 0): `expf` stays below
/// `2^-24`, the smallest positive draw, so `metropolis` may answer no there
/// without it. Under Miri every 4,099th.
#[test]
fn no_exponential_below_the_floor_reaches_the_smallest_draw() {
    assert_eq!(SMALLEST_DRAW, 2f32.powi(-24));
    // e^-17 = 4.139938e-8 (f64, libm::exp), below 2^-24 = 5.960464e-8.
    assert!(libm::exp(-17.0) < f64::from(SMALLEST_DRAW));
    let (lo, hi) = (METROPOLIS_FLOOR.to_bits(), (-110.0f32).to_bits());
    // Negative floats grow in magnitude with their bits.
    assert!(lo < hi);
    let stride = if cfg!(miri) { 4099 } else { 1 };
    let mut checked = 0u64;
    for bits in (lo..=hi).step_by(stride) {
        let x = f32::from_bits(bits);
        let e = libm::expf(x);
        assert!(e < SMALLEST_DRAW, "expf({x:e}) = {e:e}");
        checked += 1;
    }
    assert!(checked > 1000);
    // Far below: 0, and so for the rest of the negative numbers.
    for x in [-103.98f32, -200.0, -1e30, f32::MIN, f32::NEG_INFINITY] {
        assert_eq!(libm::expf(x), 0.0, "expf({x:e})");
    }
}

/// `metropolis(u, x)` is `u < expf(x)` for draws at and around the smallest
/// ones and exponents around the floor, the cold end and the odd values.
#[test]
fn metropolis_answers_as_the_exponential() {
    let draws = [
        0.0,
        SMALLEST_DRAW,
        2.0 * SMALLEST_DRAW,
        1e-6,
        0.25,
        0.5,
        1.0 - SMALLEST_DRAW,
    ];
    let xs = [
        0.0,
        -0.0,
        -1e-3,
        -0.5,
        -1.0,
        -16.99,
        -16.0,
        METROPOLIS_FLOOR,
        -17.01,
        -50.0,
        -103.0,
        -1e30,
        f32::NEG_INFINITY,
        f32::NAN,
    ];
    for &u in &draws {
        for &x in &xs {
            assert_eq!(metropolis(u, x), u < libm::expf(x), "u {u:e}, x {x:e}");
        }
    }
    // A draw of 0 passes every exponent whose `expf` is positive (down to
    // about -103.97), any other draw none at or below the floor.
    assert!(metropolis(0.0, -50.0));
    assert!(!metropolis(SMALLEST_DRAW, -17.0));
    assert!(metropolis(SMALLEST_DRAW, -16.0)); // e^-16 = 1.125e-7 > 2^-24
}

/// The draws of `unit`: multiples of `2^-24` in `[0, 1)`, so none lies
/// strictly between 0 and [`SMALLEST_DRAW`].
#[test]
fn draws_are_multiples_of_the_smallest() {
    struct Fixed(u32);
    impl TryRng for Fixed {
        type Error = Infallible;
        fn try_next_u32(&mut self) -> Result<u32, Infallible> {
            Ok(self.0)
        }
        fn try_next_u64(&mut self) -> Result<u64, Infallible> {
            Ok(self.0 as u64)
        }
        fn try_fill_bytes(&mut self, _: &mut [u8]) -> Result<(), Infallible> {
            Ok(())
        }
    }
    for (word, want) in [
        (0u32, 0.0f32),
        (0xff, 0.0),
        (0x100, SMALLEST_DRAW),
        (0x1ff, SMALLEST_DRAW),
        (0x200, 2.0 * SMALLEST_DRAW),
        (0x8000_0000, 0.5),
        (u32::MAX, 1.0 - SMALLEST_DRAW),
    ] {
        assert_eq!(unit(&mut Fixed(word)), want, "word {word:#x}");
    }
}
