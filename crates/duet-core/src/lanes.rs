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
