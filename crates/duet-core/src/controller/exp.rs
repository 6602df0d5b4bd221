//! A portable exponential: plain f64 arithmetic and a table, so every platform and compiler
//! gives the same bits (a system libm need not), and faster than the system's here.

/// 2^(j/64) for j = 0..63, correctly rounded.
const TWO_POW: [u64; 64] = [
    0x3ff0000000000000, 0x3ff02c9a3e778061, 0x3ff059b0d3158574, 0x3ff0874518759bc8,
    0x3ff0b5586cf9890f, 0x3ff0e3ec32d3d1a2, 0x3ff11301d0125b51, 0x3ff1429aaea92de0,
    0x3ff172b83c7d517b, 0x3ff1a35beb6fcb75, 0x3ff1d4873168b9aa, 0x3ff2063b88628cd6,
    0x3ff2387a6e756238, 0x3ff26b4565e27cdd, 0x3ff29e9df51fdee1, 0x3ff2d285a6e4030b,
    0x3ff306fe0a31b715, 0x3ff33c08b26416ff, 0x3ff371a7373aa9cb, 0x3ff3a7db34e59ff7,
    0x3ff3dea64c123422, 0x3ff4160a21f72e2a, 0x3ff44e086061892d, 0x3ff486a2b5c13cd0,
    0x3ff4bfdad5362a27, 0x3ff4f9b2769d2ca7, 0x3ff5342b569d4f82, 0x3ff56f4736b527da,
    0x3ff5ab07dd485429, 0x3ff5e76f15ad2148, 0x3ff6247eb03a5585, 0x3ff6623882552225,
    0x3ff6a09e667f3bcd, 0x3ff6dfb23c651a2f, 0x3ff71f75e8ec5f74, 0x3ff75feb564267c9,
    0x3ff7a11473eb0187, 0x3ff7e2f336cf4e62, 0x3ff82589994cce13, 0x3ff868d99b4492ed,
    0x3ff8ace5422aa0db, 0x3ff8f1ae99157736, 0x3ff93737b0cdc5e5, 0x3ff97d829fde4e50,
    0x3ff9c49182a3f090, 0x3ffa0c667b5de565, 0x3ffa5503b23e255d, 0x3ffa9e6b5579fdbf,
    0x3ffae89f995ad3ad, 0x3ffb33a2b84f15fb, 0x3ffb7f76f2fb5e47, 0x3ffbcc1e904bc1d2,
    0x3ffc199bdd85529c, 0x3ffc67f12e57d14b, 0x3ffcb720dcef9069, 0x3ffd072d4a07897c,
    0x3ffd5818dcfba487, 0x3ffda9e603db3285, 0x3ffdfc97337b9b5f, 0x3ffe502ee78b3ff6,
    0x3ffea4afa2a490da, 0x3ffefa1bee615a27, 0x3fff50765b6e4540, 0x3fffa7c1819e90d8,
];
/// ln 2 / 64 split in two: the high part has 20 trailing zero bits so k * HI is exact.
const STEP_HI: f64 = 0.010830417275428772;
const STEP_LO: f64 = 7.420820373486988e-09;
const INV_STEP: f64 = 92.33248261689366;

/// e^x within about one unit in the last place. x = (64 m + j) ln2/64 + r with |r| <= ln2/128;
/// e^x = 2^m 2^(j/64) e^r, e^r by its Taylor series to degree 5.
#[inline]
pub fn exp(x: f64) -> f64 {
    if !(x.abs() <= 700.0) {
        // far outside what a sigmoid can tell apart from 0 or 1 (and NaN)
        return x.exp();
    }
    // round to nearest by the 1.5 * 2^52 trick: baseline x86-64 has no rounding instruction
    const ROUND: f64 = 6_755_399_441_055_744.0;
    let shifted = x * INV_STEP + ROUND;
    let kf = shifted - ROUND;
    // k sits in the low mantissa bits of `shifted`: cheaper than the saturating `kf as i64`
    let k = shifted.to_bits() as i64 - ROUND.to_bits() as i64;
    let r = (x - kf * STEP_HI) - kf * STEP_LO;
    let q = r * (1.0 + r * (0.5 + r * (1.0 / 6.0 + r * (1.0 / 24.0 + r * (1.0 / 120.0)))));
    let t = f64::from_bits(TWO_POW[(k & 63) as usize]);
    let scaled = t + t * q;
    f64::from_bits((scaled.to_bits() as i64 + ((k >> 6) << 52)) as u64)
}

/// [`exp`] of each element, with the same bits, written lane by lane so that the compiler
/// can evaluate several at once in vector registers.
#[inline]
pub fn exp_each<const N: usize>(x: [f64; N]) -> [f64; N] {
    if !x.iter().all(|v| v.abs() <= 700.0) {
        return x.map(exp);
    }
    const ROUND: f64 = 6_755_399_441_055_744.0;
    let mut out = [0.0; N];
    for i in 0..N {
        let shifted = x[i] * INV_STEP + ROUND;
        let kf = shifted - ROUND;
        let k = shifted.to_bits().wrapping_sub(ROUND.to_bits());
        let r = (x[i] - kf * STEP_HI) - kf * STEP_LO;
        let q = r * (1.0 + r * (0.5 + r * (1.0 / 6.0 + r * (1.0 / 24.0 + r * (1.0 / 120.0)))));
        let t = f64::from_bits(TWO_POW[(k & 63) as usize]);
        let scaled = t + t * q;
        // (k >> 6) << 52 for the signed k, without a 64-bit arithmetic shift
        out[i] = f64::from_bits(scaled.to_bits().wrapping_add((k << 46) & 0xfff0_0000_0000_0000));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::{exp, exp_each};

    #[test]
    fn the_lane_form_gives_the_same_bits() {
        for i in -70_000..=70_000 {
            let x = [i as f64 * 0.01 + 0.000_123_4, -(i as f64) * 0.0037, i as f64 * 1e-7];
            let each = exp_each(x);
            for (a, b) in x.map(exp).iter().zip(each) {
                assert_eq!(a.to_bits(), b.to_bits());
            }
        }
        let mixed = exp_each([1.0, 1000.0, -1000.0, f64::NAN]);
        assert_eq!(&mixed[..3], &[exp(1.0), f64::INFINITY, 0.0]);
        assert!(mixed[3].is_nan());
    }

    #[test]
    fn matches_the_system_exponential_to_about_an_ulp() {
        let mut worst: f64 = 0.0;
        for i in -700_000..=700_000 {
            let x = i as f64 * 0.001 + 0.000_123_4;
            let (ours, system) = (exp(x), x.exp());
            worst = worst.max(((ours - system) / system).abs());
        }
        assert!(worst < 4.5e-16, "relative error {worst}");
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp(-1000.0), 0.0);
        assert_eq!(exp(1000.0), f64::INFINITY);
        assert!(exp(f64::NAN).is_nan());
    }
}
