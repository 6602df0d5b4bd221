//! Two f64 lanes with the IEEE operations of scalar f64, so that a formula written once for
//! [`Lane`] gives the same bits on one value or on two at once.

use std::ops::{Add, Mul, Sub};

/// What a formula shared by scalars and vector lanes needs.
pub trait Lane: Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> {
    fn splat(x: f64) -> Self;
}

impl Lane for f64 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
}

#[cfg(not(target_arch = "x86_64"))]
pub use plain::F64x2;
#[cfg(target_arch = "x86_64")]
pub use sse2::F64x2;

#[cfg(target_arch = "x86_64")]
mod sse2 {
    use super::Lane;
    use std::arch::x86_64::*;
    use std::ops::{Add, Mul, Sub};

    // SAFETY (every block below): SSE2 is part of every x86-64 processor.

    /// Two f64 in one SSE2 register.
    #[derive(Clone, Copy, Debug)]
    pub struct F64x2(__m128d);

    impl F64x2 {
        #[inline(always)]
        pub fn new(lanes: [f64; 2]) -> Self {
            Self(unsafe { _mm_loadu_pd(lanes.as_ptr()) })
        }

        #[inline(always)]
        pub fn lanes(self) -> [f64; 2] {
            let mut out = [0.0; 2];
            unsafe { _mm_storeu_pd(out.as_mut_ptr(), self.0) };
            out
        }
    }

    impl Lane for F64x2 {
        #[inline(always)]
        fn splat(x: f64) -> Self {
            Self(unsafe { _mm_set1_pd(x) })
        }
    }

    impl Add for F64x2 {
        type Output = Self;
        #[inline(always)]
        fn add(self, o: Self) -> Self {
            Self(unsafe { _mm_add_pd(self.0, o.0) })
        }
    }

    impl Sub for F64x2 {
        type Output = Self;
        #[inline(always)]
        fn sub(self, o: Self) -> Self {
            Self(unsafe { _mm_sub_pd(self.0, o.0) })
        }
    }

    impl Mul for F64x2 {
        type Output = Self;
        #[inline(always)]
        fn mul(self, o: Self) -> Self {
            Self(unsafe { _mm_mul_pd(self.0, o.0) })
        }
    }
}

/// The same type lane by lane, where there is no SSE2 (and in tests, to check it against SSE2).
#[cfg(any(not(target_arch = "x86_64"), test))]
mod plain {
    use super::Lane;
    use std::ops::{Add, Mul, Sub};

    #[derive(Clone, Copy, Debug)]
    pub struct F64x2([f64; 2]);

    impl F64x2 {
        #[inline(always)]
        pub fn new(lanes: [f64; 2]) -> Self {
            Self(lanes)
        }

        #[inline(always)]
        pub fn lanes(self) -> [f64; 2] {
            self.0
        }
    }

    impl Lane for F64x2 {
        #[inline(always)]
        fn splat(x: f64) -> Self {
            Self([x; 2])
        }
    }

    macro_rules! lane_op {
        ($trait:ident, $method:ident, $op:tt) => {
            impl $trait for F64x2 {
                type Output = Self;
                #[inline(always)]
                fn $method(self, o: Self) -> Self {
                    Self([self.0[0] $op o.0[0], self.0[1] $op o.0[1]])
                }
            }
        };
    }
    lane_op!(Add, add, +);
    lane_op!(Sub, sub, -);
    lane_op!(Mul, mul, *);
}

#[cfg(test)]
mod tests {
    use super::{plain, Lane};

    fn formula<T: Lane>(x: T, y: T) -> T {
        (x * y - T::splat(0.1)) * (x + y) + x * T::splat(1e-17)
    }

    #[test]
    fn every_lane_type_gives_the_bits_of_scalars() {
        for i in 0..10_000 {
            let x = [i as f64 * 0.37 - 1000.0, (i as f64).sqrt() * 1e-3];
            let y = [1.0 / (i as f64 + 0.5), -(i as f64) * 1e5];
            let scalar = [0, 1].map(|k| formula(x[k], y[k]).to_bits());
            let plain = formula(plain::F64x2::new(x), plain::F64x2::new(y)).lanes();
            assert_eq!(plain.map(f64::to_bits), scalar);
            #[cfg(target_arch = "x86_64")]
            {
                let sse2 = formula(super::F64x2::new(x), super::F64x2::new(y)).lanes();
                assert_eq!(sse2.map(f64::to_bits), scalar);
            }
        }
    }
}
