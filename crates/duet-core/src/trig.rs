//! A portable sine and cosine for the angles the simulation turns through: plain f64
//! arithmetic (fdlibm's kernels after a two-part reduction by pi/2), so every platform gives
//! the same bits, and cheaper than the system's `sin_cos` here.
// the constants are written to the last digit of their source on purpose
#![allow(clippy::excessive_precision)]

use crate::lanes::Lanes;

const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI;
/// pi/2 in two parts: the first has 33 significant bits, so n * PIO2_HI is exact for small n.
const PIO2_HI: f64 = 1.57079632673412561417e+00;
const PIO2_LO: f64 = 6.07710050650619224932e-11;
/// Beyond this the two-part reduction would lose accuracy; the system routine takes over.
const FAST_LIMIT: f64 = 64.0;

const S1: f64 = -1.66666666666666324348e-01;
const S2: f64 = 8.33333333332248946124e-03;
const S3: f64 = -1.98412698298579493134e-04;
const S4: f64 = 2.75573137070700676789e-06;
const S5: f64 = -2.50507602534068634195e-08;
const S6: f64 = 1.58969099521155010221e-10;

const C1: f64 = 4.16666666666666019037e-02;
const C2: f64 = -1.38888888888741095749e-03;
const C3: f64 = 2.48015872894767294178e-05;
const C4: f64 = -2.75573143513906633035e-07;
const C5: f64 = 2.08757232129817482790e-09;
const C6: f64 = -1.13596475577881948265e-11;

/// sin(x + y) for |x + y| <= pi/4, y a tiny tail of x.
#[inline(always)]
fn kernel_sin<T: Lanes>(x: T, y: T) -> T {
    let k = T::splat;
    let z = x * x;
    let w = z * z;
    let r = k(S2) + z * (k(S3) + z * k(S4)) + z * w * (k(S5) + z * k(S6));
    let v = z * x;
    x - ((z * (k(0.5) * y - v * r) - y) - v * k(S1))
}

/// cos(x + y) for |x + y| <= pi/4, y a tiny tail of x.
#[inline(always)]
fn kernel_cos<T: Lanes>(x: T, y: T) -> T {
    let k = T::splat;
    let z = x * x;
    let w = z * z;
    let r = z * (k(C1) + z * (k(C2) + z * k(C3))) + w * w * (k(C4) + z * (k(C5) + z * k(C6)));
    let hz = k(0.5) * z;
    let w = k(1.0) - hz;
    w + (((k(1.0) - w) - hz) + (z * r - x * y))
}

/// Rounds to nearest by the 1.5 * 2^52 trick.
const ROUND: f64 = 6_755_399_441_055_744.0;

/// (sin x, cos x), within about an ulp of the correctly rounded values.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if !(x.abs() <= FAST_LIMIT) {
        return x.sin_cos();
    }
    sin_cos_in_range(x)
}

/// [`sin_cos`] of every lane, with the same bits.
#[inline(always)]
pub(crate) fn sin_cos_lanes<L: Lanes>(x: L) -> (L, L) {
    if L::bits(x.abs().le(L::splat(FAST_LIMIT))) != L::FULL {
        let (mut sin, mut cos) = ([0.0; 8], [0.0; 8]);
        for j in 0..L::WIDTH {
            (sin[j], cos[j]) = sin_cos(x.lane(j));
        }
        return (L::load(&sin), L::load(&cos));
    }
    sin_cos_in_range(x)
}

/// [`sin_cos`] for |x| <= FAST_LIMIT: x = n pi/2 + (hi + lo), the kernels at hi + lo, and the
/// quadrant from n - 4 round(n / 4), in {-2, ..., 2}, which small integers give exactly.
#[inline(always)]
fn sin_cos_in_range<L: Lanes>(x: L) -> (L, L) {
    let k = L::splat;
    let n = (x * k(INV_PIO2) + k(ROUND)) - k(ROUND);
    let r = x - n * k(PIO2_HI);
    let w = n * k(PIO2_LO);
    let hi = r - w;
    let lo = (r - hi) - w;
    let (s, c) = (kernel_sin(hi, lo), kernel_cos(hi, lo));
    let quarter = (n * k(0.25) + k(ROUND)) - k(ROUND);
    let q = n - k(4.0) * quarter;
    let (one, two) = (q.eq(k(1.0)), q.abs().eq(k(2.0)));
    let minus_one = q.eq(k(-1.0));
    let swap = one | minus_one;
    let (s, c) = (L::select(swap, c, s), L::select(swap, s, c));
    // quadrants 2 and 3 negate the sine, 1 and 2 the cosine
    let sin = L::select(two | minus_one, -s, s);
    let cos = L::select(one | two, -c, c);
    (sin, cos)
}

#[cfg(test)]
mod tests {
    use super::{sin_cos, sin_cos_lanes};
    use crate::lanes::{F64x2, Lanes};

    #[test]
    fn every_lane_width_gives_the_bits_of_the_scalar_sine_and_cosine() {
        fn check<L: Lanes>() {
            let mut angles = [0.0; 8];
            for n in 0..40_000 {
                // every quadrant out to the fast range's end, and beyond it
                for (j, a) in angles.iter_mut().enumerate().take(L::WIDTH) {
                    let t = ((n * 8 + j) as f64 * 0.618_033_988_7).fract();
                    *a = if n % 97 == 0 {
                        70.0 + t
                    } else {
                        (t - 0.5) * 130.0
                    };
                }
                let (s, c) = sin_cos_lanes(L::load(&angles));
                for (j, &a) in angles.iter().enumerate().take(L::WIDTH) {
                    let (es, ec) = sin_cos(a);
                    let got = (s.lane(j).to_bits(), c.lane(j).to_bits());
                    assert_eq!(got, (es.to_bits(), ec.to_bits()), "{a}");
                }
            }
        }
        check::<f64>();
        check::<F64x2>();
        check::<crate::lanes::Plain<4>>();
        check::<crate::lanes::Plain<8>>();
        #[cfg(target_arch = "x86_64")]
        if crate::cpu::avx2_available() {
            check::<crate::lanes::F64x4>();
        }
        #[cfg(target_arch = "x86_64")]
        if crate::cpu::avx512_available() {
            check::<crate::lanes::F64x8>();
        }
    }

    fn ulps(a: f64, b: f64) -> f64 {
        // in units of the larger operand's last place, floored at that of 2^-60
        let scale = a.abs().max(b.abs()).max(f64::powi(2.0, -60));
        (a - b).abs() / (scale * f64::EPSILON)
    }

    #[test]
    fn matches_the_system_sine_and_cosine_to_about_an_ulp() {
        let mut worst: f64 = 0.0;
        for i in -2_000_000..=2_000_000 {
            let x = i as f64 * 1.6e-5 + 0.000_000_123_4;
            let (s, c) = sin_cos(x);
            let (es, ec) = x.sin_cos();
            worst = worst.max(ulps(s, es)).max(ulps(c, ec));
        }
        assert!(worst <= 1.0, "error {worst} ulp");
        for x in [
            0.0,
            std::f64::consts::FRAC_PI_2,
            std::f64::consts::PI,
            -std::f64::consts::PI,
            1e-300,
        ] {
            let ((s, c), (es, ec)) = (sin_cos(x), x.sin_cos());
            assert!((s - es).abs() <= 1e-16 && (c - ec).abs() <= 1e-16, "{x}");
        }
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(sin_cos(100.0), 100f64.sin_cos());
        assert!(sin_cos(f64::NAN).0.is_nan());
    }
}
