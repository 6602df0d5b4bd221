//! Vectors of f64 lanes with the IEEE operations of scalar f64, so that a formula written once
//! for [`Lane`] (or, with comparisons and selection, [`Masked`]) gives the same bits on one value
//! or on two ([`F64x2`]) or four ([`F64x4`]) at once.

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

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

/// Branch-free formulas: what was `if c { a } else { b }` on a scalar becomes
/// `select(c, a, b)` lane by lane, each lane computing both sides with the scalar's operations.
pub trait Masked: Lane + Div<Output = Self> + Neg<Output = Self> {
    type Mask: Copy
        + std::fmt::Debug
        + BitAnd<Output = Self::Mask>
        + BitOr<Output = Self::Mask>
        + Not<Output = Self::Mask>;
    /// Every lane `value`.
    fn every(value: bool) -> Self::Mask;
    /// Whether any lane is set.
    fn any(mask: Self::Mask) -> bool;
    fn lt(self, o: Self) -> Self::Mask;
    fn le(self, o: Self) -> Self::Mask;
    fn gt(self, o: Self) -> Self::Mask;
    fn ge(self, o: Self) -> Self::Mask;
    fn select(mask: Self::Mask, yes: Self, no: Self) -> Self;
    fn abs(self) -> Self;
    fn sqrt(self) -> Self;
}

impl Masked for f64 {
    type Mask = bool;
    #[inline(always)]
    fn every(value: bool) -> bool {
        value
    }
    #[inline(always)]
    fn any(mask: bool) -> bool {
        mask
    }
    #[inline(always)]
    fn lt(self, o: Self) -> bool {
        self < o
    }
    #[inline(always)]
    fn le(self, o: Self) -> bool {
        self <= o
    }
    #[inline(always)]
    fn gt(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn ge(self, o: Self) -> bool {
        self >= o
    }
    #[inline(always)]
    fn select(mask: bool, yes: Self, no: Self) -> Self {
        if mask {
            yes
        } else {
            no
        }
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
}

/// The lanes of the evaluation engine: each lane an independent evaluation, every operation
/// the scalar's IEEE operation lane by lane. Lanes are read and written through slices of
/// `WIDTH` values, and masks through bit sets (lane i at bit i), so that no closure runs
/// inside a vector copy (ARCHITECTURE.md).
pub trait Lanes: Masked + std::fmt::Debug + 'static {
    const WIDTH: usize;
    /// All lanes set.
    const FULL: u32 = (1u32 << Self::WIDTH) - 1;
    /// The first `WIDTH` values of `src`.
    fn load(src: &[f64]) -> Self;
    /// Writes the lanes into the first `WIDTH` places of `dst`.
    fn store(self, dst: &mut [f64]);
    /// Lane `i`.
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        let mut out = [0.0; 8];
        self.store(&mut out);
        out[i]
    }
    /// The lanes with lane `i` replaced by `x`.
    #[inline(always)]
    fn with_lane(self, i: usize, x: f64) -> Self {
        let mut all = [0.0; 8];
        self.store(&mut all);
        all[i] = x;
        Self::load(&all)
    }
    fn bits(mask: Self::Mask) -> u32;
    fn from_bits(bits: u32) -> Self::Mask;
    fn eq(self, o: Self) -> Self::Mask;
    /// The crate's exponential ([`crate::exp::exp`]) of each lane, same bits.
    fn exp(self) -> Self;
    /// 1 / (1 + e^-x), lane by lane as the scalar sigmoid computes it.
    #[inline(always)]
    fn sigmoid(self) -> Self {
        let one = Self::splat(1.0);
        one / (one + (-self).exp())
    }
    /// 64-bit words lane by lane, for the random streams.
    type Words: Copy + std::fmt::Debug;
    fn load_words(src: &[u64]) -> Self::Words;
    fn store_words(w: Self::Words, dst: &mut [u64]);
    fn add_words(a: Self::Words, b: Self::Words) -> Self::Words;
    fn xor_words(a: Self::Words, b: Self::Words) -> Self::Words;
    fn or_words(a: Self::Words, b: Self::Words) -> Self::Words;
    fn shl_words<const N: i32>(a: Self::Words) -> Self::Words;
    fn shr_words<const N: i32>(a: Self::Words) -> Self::Words;
    fn select_words(mask: Self::Mask, yes: Self::Words, no: Self::Words) -> Self::Words;
    /// The top 53 bits of each word as a number in [0, 1): `(w >> 11) as f64 * 2^-53`.
    fn unit_interval(w: Self::Words) -> Self;
    /// `if mask { yes } else { no }` for masks given as bit sets.
    #[inline(always)]
    fn pick(bits: u32, yes: Self, no: Self) -> Self {
        Self::select(Self::from_bits(bits), yes, no)
    }
}

/// `[f(0), f(1)]`, always inlined: `<[T; 2]>::map` may stay out of line, and then the lane
/// operations in `f` compile without the kernel's target features, one call each.
#[inline(always)]
pub(crate) fn both<T>(mut f: impl FnMut(usize) -> T) -> [T; 2] {
    [f(0), f(1)]
}

/// Code that runs at any width: [`crate::cpu::run_lanes`] picks the widest the processor has
/// and compiles `run` for it.
pub trait LaneKernel {
    type Output;
    fn run<L: Lanes>(&self) -> Self::Output;
}

impl Lanes for f64 {
    const WIDTH: usize = 1;
    #[inline(always)]
    fn load(src: &[f64]) -> Self {
        src[0]
    }
    #[inline(always)]
    fn store(self, dst: &mut [f64]) {
        dst[0] = self;
    }
    #[inline(always)]
    fn lane(self, _: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn bits(mask: bool) -> u32 {
        mask as u32
    }
    #[inline(always)]
    fn from_bits(bits: u32) -> bool {
        bits & 1 != 0
    }
    #[inline(always)]
    fn eq(self, o: Self) -> bool {
        self == o
    }
    #[inline(always)]
    fn exp(self) -> Self {
        crate::exp::exp(self)
    }
    type Words = u64;
    #[inline(always)]
    fn load_words(src: &[u64]) -> u64 {
        src[0]
    }
    #[inline(always)]
    fn store_words(w: u64, dst: &mut [u64]) {
        dst[0] = w;
    }
    #[inline(always)]
    fn add_words(a: u64, b: u64) -> u64 {
        a.wrapping_add(b)
    }
    #[inline(always)]
    fn xor_words(a: u64, b: u64) -> u64 {
        a ^ b
    }
    #[inline(always)]
    fn or_words(a: u64, b: u64) -> u64 {
        a | b
    }
    #[inline(always)]
    fn shl_words<const N: i32>(a: u64) -> u64 {
        a << N
    }
    #[inline(always)]
    fn shr_words<const N: i32>(a: u64) -> u64 {
        a >> N
    }
    #[inline(always)]
    fn select_words(mask: bool, yes: u64, no: u64) -> u64 {
        if mask {
            yes
        } else {
            no
        }
    }
    #[inline(always)]
    fn unit_interval(w: u64) -> f64 {
        (w >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// `(w >> 11) as f64 * 2^-53` from a word's two halves, each made exact as a double by the
/// 2^52 trick (the vector units of x86-64 before AVX-512 cannot convert 64-bit integers):
/// the high 21 bits times 2^32 plus the low 32 bits is the 53-bit integer exactly.
macro_rules! unit_interval_from_halves {
    ($w:expr, $srli:ident, $and:ident, $or:ident, $set1:ident, $cast:ident, $sub:ident, $mul:ident, $add:ident, $set1pd:ident) => {{
        let n = $srli::<11>($w);
        let magic = $set1(0x4330_0000_0000_0000);
        let hi = $sub(
            $cast($or($srli::<32>(n), magic)),
            $set1pd(4_503_599_627_370_496.0),
        );
        let lo = $sub(
            $cast($or($and(n, $set1(0xffff_ffff)), magic)),
            $set1pd(4_503_599_627_370_496.0),
        );
        $mul(
            $add($mul(hi, $set1pd(4_294_967_296.0)), lo),
            $set1pd(1.0 / (1u64 << 53) as f64),
        )
    }};
}
pub(crate) use unit_interval_from_halves;

#[cfg(not(target_arch = "x86_64"))]
pub use plain::F64x2;
#[cfg(target_arch = "x86_64")]
pub use sse2::F64x2;

#[cfg(target_arch = "x86_64")]
pub use avx::{F64x4, F64x8};
#[cfg(all(not(target_arch = "x86_64"), test))]
pub use plain4::F64x4;

#[cfg(target_arch = "x86_64")]
mod avx {
    use super::{Lane, Lanes, Masked};
    use std::arch::x86_64::*;
    use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

    // SAFETY (every block below): an F64x4 is only made in code that runs after
    // `crate::cpu::avx2_available` said yes: the AVX2 copy of the evaluation loop, and tests
    // that ask first. Everything here is inlined into that code, which is compiled for AVX.

    /// Four f64 in one AVX register.
    #[derive(Clone, Copy, Debug)]
    pub struct F64x4(__m256d);

    /// Four lanes of all-ones or all-zeros bits, as AVX's comparisons leave them.
    #[derive(Clone, Copy, Debug)]
    pub struct Mask4(__m256d);

    #[cfg(test)]
    impl F64x4 {
        #[inline(always)]
        pub fn new(lanes: [f64; 4]) -> Self {
            Self(unsafe { _mm256_loadu_pd(lanes.as_ptr()) })
        }

        #[inline(always)]
        pub fn lanes(self) -> [f64; 4] {
            let mut out = [0.0; 4];
            unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
            out
        }
    }

    impl Lane for F64x4 {
        #[inline(always)]
        fn splat(x: f64) -> Self {
            Self(unsafe { _mm256_set1_pd(x) })
        }
    }

    macro_rules! binary {
        ($type:ident, $trait:ident, $method:ident, $intrinsic:ident) => {
            impl $trait for $type {
                type Output = Self;
                #[inline(always)]
                fn $method(self, o: Self) -> Self {
                    Self(unsafe { $intrinsic(self.0, o.0) })
                }
            }
        };
    }
    binary!(F64x4, Add, add, _mm256_add_pd);
    binary!(F64x4, Sub, sub, _mm256_sub_pd);
    binary!(F64x4, Mul, mul, _mm256_mul_pd);
    binary!(F64x4, Div, div, _mm256_div_pd);
    binary!(Mask4, BitAnd, bitand, _mm256_and_pd);
    binary!(Mask4, BitOr, bitor, _mm256_or_pd);

    impl Neg for F64x4 {
        type Output = Self;
        #[inline(always)]
        fn neg(self) -> Self {
            Self(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
        }
    }

    impl Not for Mask4 {
        type Output = Self;
        #[inline(always)]
        fn not(self) -> Self {
            Self(unsafe { _mm256_xor_pd(self.0, _mm256_castsi256_pd(_mm256_set1_epi64x(-1))) })
        }
    }

    impl Masked for F64x4 {
        type Mask = Mask4;
        #[inline(always)]
        fn every(value: bool) -> Mask4 {
            Mask4(unsafe { _mm256_castsi256_pd(_mm256_set1_epi64x(-(value as i64))) })
        }
        #[inline(always)]
        fn any(mask: Mask4) -> bool {
            unsafe { _mm256_movemask_pd(mask.0) != 0 }
        }
        // the ordered, quiet predicates: false when either side is NaN, as Rust's operators
        #[inline(always)]
        fn lt(self, o: Self) -> Mask4 {
            Mask4(unsafe { _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, o.0) })
        }
        #[inline(always)]
        fn le(self, o: Self) -> Mask4 {
            Mask4(unsafe { _mm256_cmp_pd::<_CMP_LE_OQ>(self.0, o.0) })
        }
        #[inline(always)]
        fn gt(self, o: Self) -> Mask4 {
            Mask4(unsafe { _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, o.0) })
        }
        #[inline(always)]
        fn ge(self, o: Self) -> Mask4 {
            Mask4(unsafe { _mm256_cmp_pd::<_CMP_GE_OQ>(self.0, o.0) })
        }
        #[inline(always)]
        fn select(mask: Mask4, yes: Self, no: Self) -> Self {
            Self(unsafe { _mm256_blendv_pd(no.0, yes.0, mask.0) })
        }
        #[inline(always)]
        fn abs(self) -> Self {
            Self(unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0) })
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            Self(unsafe { _mm256_sqrt_pd(self.0) })
        }
    }

    impl Lanes for F64x4 {
        const WIDTH: usize = 4;
        #[inline(always)]
        fn load(src: &[f64]) -> Self {
            let src = &src[..4];
            Self(unsafe { _mm256_loadu_pd(src.as_ptr()) })
        }
        #[inline(always)]
        fn store(self, dst: &mut [f64]) {
            let dst = &mut dst[..4];
            unsafe { _mm256_storeu_pd(dst.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn bits(mask: Mask4) -> u32 {
            unsafe { _mm256_movemask_pd(mask.0) as u32 }
        }
        #[inline(always)]
        fn from_bits(bits: u32) -> Mask4 {
            let lane = |k: u32| -(((bits >> k) & 1) as i64);
            Mask4(unsafe {
                _mm256_castsi256_pd(_mm256_set_epi64x(lane(3), lane(2), lane(1), lane(0)))
            })
        }
        #[inline(always)]
        fn eq(self, o: Self) -> Mask4 {
            Mask4(unsafe { _mm256_cmp_pd::<_CMP_EQ_OQ>(self.0, o.0) })
        }
        #[inline(always)]
        fn exp(self) -> Self {
            Self(unsafe { crate::exp::avx2::exp_quad_checked(self.0) })
        }
        type Words = __m256i;
        #[inline(always)]
        fn load_words(src: &[u64]) -> __m256i {
            let src = &src[..4];
            unsafe { _mm256_loadu_si256(src.as_ptr().cast()) }
        }
        #[inline(always)]
        fn store_words(w: __m256i, dst: &mut [u64]) {
            let dst = &mut dst[..4];
            unsafe { _mm256_storeu_si256(dst.as_mut_ptr().cast(), w) }
        }
        #[inline(always)]
        fn add_words(a: __m256i, b: __m256i) -> __m256i {
            unsafe { _mm256_add_epi64(a, b) }
        }
        #[inline(always)]
        fn xor_words(a: __m256i, b: __m256i) -> __m256i {
            unsafe { _mm256_xor_si256(a, b) }
        }
        #[inline(always)]
        fn or_words(a: __m256i, b: __m256i) -> __m256i {
            unsafe { _mm256_or_si256(a, b) }
        }
        #[inline(always)]
        fn shl_words<const N: i32>(a: __m256i) -> __m256i {
            unsafe { _mm256_slli_epi64::<N>(a) }
        }
        #[inline(always)]
        fn shr_words<const N: i32>(a: __m256i) -> __m256i {
            unsafe { _mm256_srli_epi64::<N>(a) }
        }
        #[inline(always)]
        fn select_words(mask: Mask4, yes: __m256i, no: __m256i) -> __m256i {
            unsafe {
                _mm256_castpd_si256(_mm256_blendv_pd(
                    _mm256_castsi256_pd(no),
                    _mm256_castsi256_pd(yes),
                    mask.0,
                ))
            }
        }
        #[inline(always)]
        fn unit_interval(w: __m256i) -> Self {
            Self(unsafe {
                super::unit_interval_from_halves!(
                    w,
                    _mm256_srli_epi64,
                    _mm256_and_si256,
                    _mm256_or_si256,
                    _mm256_set1_epi64x,
                    _mm256_castsi256_pd,
                    _mm256_sub_pd,
                    _mm256_mul_pd,
                    _mm256_add_pd,
                    _mm256_set1_pd
                )
            })
        }
    }

    /// Eight f64 in two AVX registers: each operation is two of [`F64x4`]'s.
    #[derive(Clone, Copy, Debug)]
    pub struct F64x8([F64x4; 2]);

    #[derive(Clone, Copy, Debug)]
    pub struct Mask8([Mask4; 2]);

    impl Lane for F64x8 {
        #[inline(always)]
        fn splat(x: f64) -> Self {
            Self([F64x4::splat(x); 2])
        }
    }

    macro_rules! halves {
        ($type:ident, $trait:ident, $method:ident) => {
            impl $trait for $type {
                type Output = Self;
                #[inline(always)]
                fn $method(self, o: Self) -> Self {
                    Self([self.0[0].$method(o.0[0]), self.0[1].$method(o.0[1])])
                }
            }
        };
    }
    halves!(F64x8, Add, add);
    halves!(F64x8, Sub, sub);
    halves!(F64x8, Mul, mul);
    halves!(F64x8, Div, div);
    halves!(Mask8, BitAnd, bitand);
    halves!(Mask8, BitOr, bitor);

    impl Neg for F64x8 {
        type Output = Self;
        #[inline(always)]
        fn neg(self) -> Self {
            Self([-self.0[0], -self.0[1]])
        }
    }

    impl Not for Mask8 {
        type Output = Self;
        #[inline(always)]
        fn not(self) -> Self {
            Self([!self.0[0], !self.0[1]])
        }
    }

    macro_rules! compare {
        ($($method:ident),*) => {$(
            #[inline(always)]
            fn $method(self, o: Self) -> Mask8 {
                Mask8([self.0[0].$method(o.0[0]), self.0[1].$method(o.0[1])])
            }
        )*};
    }

    impl Masked for F64x8 {
        type Mask = Mask8;
        #[inline(always)]
        fn every(value: bool) -> Mask8 {
            Mask8([F64x4::every(value); 2])
        }
        #[inline(always)]
        fn any(mask: Mask8) -> bool {
            F64x4::any(mask.0[0] | mask.0[1])
        }
        compare!(lt, le, gt, ge);
        #[inline(always)]
        fn select(mask: Mask8, yes: Self, no: Self) -> Self {
            Self([
                F64x4::select(mask.0[0], yes.0[0], no.0[0]),
                F64x4::select(mask.0[1], yes.0[1], no.0[1]),
            ])
        }
        #[inline(always)]
        fn abs(self) -> Self {
            Self([self.0[0].abs(), self.0[1].abs()])
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            Self([self.0[0].sqrt(), self.0[1].sqrt()])
        }
    }

    impl Lanes for F64x8 {
        const WIDTH: usize = 8;
        #[inline(always)]
        fn load(src: &[f64]) -> Self {
            Self([F64x4::load(&src[..4]), F64x4::load(&src[4..8])])
        }
        #[inline(always)]
        fn store(self, dst: &mut [f64]) {
            let (low, high) = dst[..8].split_at_mut(4);
            self.0[0].store(low);
            self.0[1].store(high);
        }
        #[inline(always)]
        fn bits(mask: Mask8) -> u32 {
            F64x4::bits(mask.0[0]) | (F64x4::bits(mask.0[1]) << 4)
        }
        #[inline(always)]
        fn from_bits(bits: u32) -> Mask8 {
            Mask8([F64x4::from_bits(bits & 15), F64x4::from_bits(bits >> 4)])
        }
        compare!(eq);
        #[inline(always)]
        fn exp(self) -> Self {
            Self([self.0[0].exp(), self.0[1].exp()])
        }
        type Words = [__m256i; 2];
        #[inline(always)]
        fn load_words(src: &[u64]) -> [__m256i; 2] {
            [F64x4::load_words(&src[..4]), F64x4::load_words(&src[4..8])]
        }
        #[inline(always)]
        fn store_words(w: [__m256i; 2], dst: &mut [u64]) {
            let (low, high) = dst[..8].split_at_mut(4);
            F64x4::store_words(w[0], low);
            F64x4::store_words(w[1], high);
        }
        #[inline(always)]
        fn add_words(a: [__m256i; 2], b: [__m256i; 2]) -> [__m256i; 2] {
            [F64x4::add_words(a[0], b[0]), F64x4::add_words(a[1], b[1])]
        }
        #[inline(always)]
        fn xor_words(a: [__m256i; 2], b: [__m256i; 2]) -> [__m256i; 2] {
            [F64x4::xor_words(a[0], b[0]), F64x4::xor_words(a[1], b[1])]
        }
        #[inline(always)]
        fn or_words(a: [__m256i; 2], b: [__m256i; 2]) -> [__m256i; 2] {
            [F64x4::or_words(a[0], b[0]), F64x4::or_words(a[1], b[1])]
        }
        #[inline(always)]
        fn shl_words<const N: i32>(a: [__m256i; 2]) -> [__m256i; 2] {
            [F64x4::shl_words::<N>(a[0]), F64x4::shl_words::<N>(a[1])]
        }
        #[inline(always)]
        fn shr_words<const N: i32>(a: [__m256i; 2]) -> [__m256i; 2] {
            [F64x4::shr_words::<N>(a[0]), F64x4::shr_words::<N>(a[1])]
        }
        #[inline(always)]
        fn select_words(m: Mask8, yes: [__m256i; 2], no: [__m256i; 2]) -> [__m256i; 2] {
            [
                F64x4::select_words(m.0[0], yes[0], no[0]),
                F64x4::select_words(m.0[1], yes[1], no[1]),
            ]
        }
        #[inline(always)]
        fn unit_interval(w: [__m256i; 2]) -> Self {
            Self([F64x4::unit_interval(w[0]), F64x4::unit_interval(w[1])])
        }
    }
}

/// [`F64x4`] lane by lane, for the tests: they check it, and the scalar, against AVX. The
/// simulation uses four lanes only with AVX.
#[cfg(test)]
#[allow(dead_code)]
mod plain4 {
    use super::{Lane, Masked};
    use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

    #[derive(Clone, Copy, Debug)]
    pub struct F64x4([f64; 4]);

    #[derive(Clone, Copy, Debug)]
    pub struct Mask4([bool; 4]);

    impl F64x4 {
        #[inline(always)]
        pub fn new(lanes: [f64; 4]) -> Self {
            Self(lanes)
        }

        #[inline(always)]
        pub fn lanes(self) -> [f64; 4] {
            self.0
        }

        #[inline(always)]
        fn test(self, o: Self, f: impl Fn(f64, f64) -> bool) -> Mask4 {
            Mask4(std::array::from_fn(|k| f(self.0[k], o.0[k])))
        }
    }

    impl Lane for F64x4 {
        #[inline(always)]
        fn splat(x: f64) -> Self {
            Self([x; 4])
        }
    }

    macro_rules! lane_op {
        ($type:ident, $trait:ident, $method:ident, $op:tt) => {
            impl $trait for $type {
                type Output = Self;
                #[inline(always)]
                fn $method(self, o: Self) -> Self {
                    Self(std::array::from_fn(|k| self.0[k] $op o.0[k]))
                }
            }
        };
    }
    lane_op!(F64x4, Add, add, +);
    lane_op!(F64x4, Sub, sub, -);
    lane_op!(F64x4, Mul, mul, *);
    lane_op!(F64x4, Div, div, /);
    lane_op!(Mask4, BitAnd, bitand, &);
    lane_op!(Mask4, BitOr, bitor, |);

    impl Neg for F64x4 {
        type Output = Self;
        #[inline(always)]
        fn neg(self) -> Self {
            Self(self.0.map(|x| -x))
        }
    }

    impl Not for Mask4 {
        type Output = Self;
        #[inline(always)]
        fn not(self) -> Self {
            Self(self.0.map(|m| !m))
        }
    }

    impl Masked for F64x4 {
        type Mask = Mask4;
        #[inline(always)]
        fn every(value: bool) -> Mask4 {
            Mask4([value; 4])
        }
        #[inline(always)]
        fn any(mask: Mask4) -> bool {
            mask.0.iter().any(|&m| m)
        }
        #[inline(always)]
        fn lt(self, o: Self) -> Mask4 {
            self.test(o, |a, b| a < b)
        }
        #[inline(always)]
        fn le(self, o: Self) -> Mask4 {
            self.test(o, |a, b| a <= b)
        }
        #[inline(always)]
        fn gt(self, o: Self) -> Mask4 {
            self.test(o, |a, b| a > b)
        }
        #[inline(always)]
        fn ge(self, o: Self) -> Mask4 {
            self.test(o, |a, b| a >= b)
        }
        #[inline(always)]
        fn select(mask: Mask4, yes: Self, no: Self) -> Self {
            Self(std::array::from_fn(|k| {
                if mask.0[k] {
                    yes.0[k]
                } else {
                    no.0[k]
                }
            }))
        }
        #[inline(always)]
        fn abs(self) -> Self {
            Self(self.0.map(f64::abs))
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            Self(self.0.map(f64::sqrt))
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod sse2 {
    use super::{Lane, Lanes, Masked};
    use std::arch::x86_64::*;
    use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

    // SAFETY (every block below): SSE2 is part of every x86-64 processor.

    /// Two f64 in one SSE2 register.
    #[derive(Clone, Copy, Debug)]
    pub struct F64x2(__m128d);

    #[cfg(test)]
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

    impl Div for F64x2 {
        type Output = Self;
        #[inline(always)]
        fn div(self, o: Self) -> Self {
            Self(unsafe { _mm_div_pd(self.0, o.0) })
        }
    }

    impl Neg for F64x2 {
        type Output = Self;
        #[inline(always)]
        fn neg(self) -> Self {
            Self(unsafe { _mm_xor_pd(self.0, _mm_set1_pd(-0.0)) })
        }
    }

    /// Two lanes of all-ones or all-zeros bits, as SSE2's comparisons leave them.
    #[derive(Clone, Copy, Debug)]
    pub struct Mask2(__m128d);

    impl BitAnd for Mask2 {
        type Output = Self;
        #[inline(always)]
        fn bitand(self, o: Self) -> Self {
            Self(unsafe { _mm_and_pd(self.0, o.0) })
        }
    }

    impl BitOr for Mask2 {
        type Output = Self;
        #[inline(always)]
        fn bitor(self, o: Self) -> Self {
            Self(unsafe { _mm_or_pd(self.0, o.0) })
        }
    }

    impl Not for Mask2 {
        type Output = Self;
        #[inline(always)]
        fn not(self) -> Self {
            Self(unsafe { _mm_xor_pd(self.0, _mm_castsi128_pd(_mm_set1_epi64x(-1))) })
        }
    }

    impl Masked for F64x2 {
        type Mask = Mask2;
        #[inline(always)]
        fn every(value: bool) -> Mask2 {
            Mask2(unsafe { _mm_castsi128_pd(_mm_set1_epi64x(-(value as i64))) })
        }
        #[inline(always)]
        fn any(mask: Mask2) -> bool {
            unsafe { _mm_movemask_pd(mask.0) != 0 }
        }
        // SSE2's ordered predicates: false when either side is NaN, as Rust's operators
        #[inline(always)]
        fn lt(self, o: Self) -> Mask2 {
            Mask2(unsafe { _mm_cmplt_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn le(self, o: Self) -> Mask2 {
            Mask2(unsafe { _mm_cmple_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn gt(self, o: Self) -> Mask2 {
            Mask2(unsafe { _mm_cmpgt_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn ge(self, o: Self) -> Mask2 {
            Mask2(unsafe { _mm_cmpge_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn select(mask: Mask2, yes: Self, no: Self) -> Self {
            Self(unsafe { _mm_or_pd(_mm_and_pd(mask.0, yes.0), _mm_andnot_pd(mask.0, no.0)) })
        }
        #[inline(always)]
        fn abs(self) -> Self {
            Self(unsafe { _mm_andnot_pd(_mm_set1_pd(-0.0), self.0) })
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            Self(unsafe { _mm_sqrt_pd(self.0) })
        }
    }

    impl Lanes for F64x2 {
        const WIDTH: usize = 2;
        #[inline(always)]
        fn load(src: &[f64]) -> Self {
            let src = &src[..2];
            Self(unsafe { _mm_loadu_pd(src.as_ptr()) })
        }
        #[inline(always)]
        fn store(self, dst: &mut [f64]) {
            let dst = &mut dst[..2];
            unsafe { _mm_storeu_pd(dst.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn bits(mask: Mask2) -> u32 {
            unsafe { _mm_movemask_pd(mask.0) as u32 }
        }
        #[inline(always)]
        fn from_bits(bits: u32) -> Mask2 {
            let lane = |k: u32| -(((bits >> k) & 1) as i64);
            Mask2(unsafe { _mm_castsi128_pd(_mm_set_epi64x(lane(1), lane(0))) })
        }
        #[inline(always)]
        fn eq(self, o: Self) -> Mask2 {
            Mask2(unsafe { _mm_cmpeq_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn exp(self) -> Self {
            Self(unsafe { crate::exp::sse2::exp_pair_checked(self.0) })
        }
        type Words = __m128i;
        #[inline(always)]
        fn load_words(src: &[u64]) -> __m128i {
            let src = &src[..2];
            unsafe { _mm_loadu_si128(src.as_ptr().cast()) }
        }
        #[inline(always)]
        fn store_words(w: __m128i, dst: &mut [u64]) {
            let dst = &mut dst[..2];
            unsafe { _mm_storeu_si128(dst.as_mut_ptr().cast(), w) }
        }
        #[inline(always)]
        fn add_words(a: __m128i, b: __m128i) -> __m128i {
            unsafe { _mm_add_epi64(a, b) }
        }
        #[inline(always)]
        fn xor_words(a: __m128i, b: __m128i) -> __m128i {
            unsafe { _mm_xor_si128(a, b) }
        }
        #[inline(always)]
        fn or_words(a: __m128i, b: __m128i) -> __m128i {
            unsafe { _mm_or_si128(a, b) }
        }
        #[inline(always)]
        fn shl_words<const N: i32>(a: __m128i) -> __m128i {
            unsafe { _mm_slli_epi64::<N>(a) }
        }
        #[inline(always)]
        fn shr_words<const N: i32>(a: __m128i) -> __m128i {
            unsafe { _mm_srli_epi64::<N>(a) }
        }
        #[inline(always)]
        fn select_words(mask: Mask2, yes: __m128i, no: __m128i) -> __m128i {
            unsafe {
                let m = _mm_castpd_si128(mask.0);
                _mm_or_si128(_mm_and_si128(m, yes), _mm_andnot_si128(m, no))
            }
        }
        #[inline(always)]
        fn unit_interval(w: __m128i) -> Self {
            Self(unsafe {
                super::unit_interval_from_halves!(
                    w,
                    _mm_srli_epi64,
                    _mm_and_si128,
                    _mm_or_si128,
                    _mm_set1_epi64x,
                    _mm_castsi128_pd,
                    _mm_sub_pd,
                    _mm_mul_pd,
                    _mm_add_pd,
                    _mm_set1_pd
                )
            })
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
    use super::{plain, plain4, Lane, Masked};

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

    /// Every operation of [`Masked`] but `any`; NaN, infinities and signed zeros go through it.
    fn masked_formula<T: Masked>(x: T, y: T) -> T {
        let k = T::splat;
        let q = (x / y).abs().sqrt();
        let pick = (x.lt(y) & !y.ge(k(0.0))) | x.gt(k(1e300)) | (x.le(y) & T::every(false));
        T::select(pick, -q, x - y)
    }

    #[test]
    fn every_four_lane_type_gives_the_bits_of_scalars() {
        let special = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e-310,
        ];
        for i in 0..20_000 {
            let f = i as f64;
            let x = [
                f * 0.37 - 1000.0,
                special[i % 8],
                -(f.sqrt()),
                special[(i / 8) % 8],
            ];
            let y = [
                1.0 / (f + 0.5),
                f * 1e5 - 3e8,
                special[(i / 64) % 8],
                f - 10_000.0,
            ];
            let scalar = [0, 1, 2, 3].map(|k| masked_formula(x[k], y[k]).to_bits());
            let any_less = (0..4).any(|k| x[k] < y[k]);
            let (px, py) = (plain4::F64x4::new(x), plain4::F64x4::new(y));
            assert_eq!(masked_formula(px, py).lanes().map(f64::to_bits), scalar);
            assert_eq!(plain4::F64x4::any(px.lt(py)), any_less);
            #[cfg(target_arch = "x86_64")]
            if crate::cpu::avx2_available() {
                let (ax, ay) = (super::F64x4::new(x), super::F64x4::new(y));
                assert_eq!(masked_formula(ax, ay).lanes().map(f64::to_bits), scalar);
                assert_eq!(super::F64x4::any(ax.lt(ay)), any_less);
            }
        }
    }
}
