//! Vectors of f64 lanes with the IEEE operations of scalar f64, so that a formula written once
//! for [`Lanes`] gives the same bits on one value or on two ([`F64x2`]), four ([`F64x4`]) or
//! eight ([`F64x8`], AVX-512) at once.

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// The lanes of the evaluation engine: each lane an independent evaluation, every operation
/// the scalar's IEEE operation lane by lane. Branch-free formulas: what was
/// `if c { a } else { b }` on a scalar becomes `select(c, a, b)` lane by lane, each lane
/// computing both sides with the scalar's operations. Lanes are read and written through
/// slices of `WIDTH` values, and masks through bit sets (lane i at bit i), so that no closure
/// runs inside a vector copy (ARCHITECTURE.md).
pub trait Lanes:
    Copy
    + Default
    + std::fmt::Debug
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    const WIDTH: usize;
    /// All lanes set.
    const FULL: u32 = (1u32 << Self::WIDTH) - 1;
    type Mask: Copy
        + Default
        + std::fmt::Debug
        + BitAnd<Output = Self::Mask>
        + BitOr<Output = Self::Mask>
        + Not<Output = Self::Mask>;
    fn splat(x: f64) -> Self;
    /// Every lane `value`.
    fn every(value: bool) -> Self::Mask;
    /// Whether any lane is set.
    #[inline(always)]
    fn any(mask: Self::Mask) -> bool {
        Self::bits(mask) != 0
    }
    fn lt(self, o: Self) -> Self::Mask;
    fn le(self, o: Self) -> Self::Mask;
    /// `o < self`, which is `self > o` for every pair, NaN included.
    #[inline(always)]
    fn gt(self, o: Self) -> Self::Mask {
        o.lt(self)
    }
    /// `o <= self`, which is `self >= o` for every pair, NaN included.
    #[inline(always)]
    fn ge(self, o: Self) -> Self::Mask {
        o.le(self)
    }
    fn select(mask: Self::Mask, yes: Self, no: Self) -> Self;
    fn abs(self) -> Self;
    fn sqrt(self) -> Self;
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
    /// 64-bit words lane by lane, for the random streams.
    type Words: Copy + std::fmt::Debug;
    fn load_words(src: &[u64]) -> Self::Words;
    fn store_words(w: Self::Words, dst: &mut [u64]);
    fn add_words(a: Self::Words, b: Self::Words) -> Self::Words;
    fn xor_words(a: Self::Words, b: Self::Words) -> Self::Words;
    fn or_words(a: Self::Words, b: Self::Words) -> Self::Words;
    fn shl_words<const N: i32>(a: Self::Words) -> Self::Words;
    fn shr_words<const N: i32>(a: Self::Words) -> Self::Words;
    fn and_words(a: Self::Words, b: Self::Words) -> Self::Words;
    /// [`Lanes::select`] of words, through the lanes whose bits they are.
    #[inline(always)]
    fn select_words(mask: Self::Mask, yes: Self::Words, no: Self::Words) -> Self::Words {
        Self::select(mask, Self::from_words(yes), Self::from_words(no)).to_words()
    }
    /// Every word `x`.
    #[inline(always)]
    fn splat_words(x: u64) -> Self::Words {
        Self::load_words(&[x; 8])
    }
    /// The bits of each lane as a word.
    fn to_words(self) -> Self::Words;
    /// The lanes whose bits are the words.
    fn from_words(w: Self::Words) -> Self;
    /// The top 53 bits of each word as a number in [0, 1): `(w >> 11) as f64 * 2^-53`, from
    /// the word's two halves, each made exact as a double by the 2^52 trick (the vector units
    /// of x86-64 before AVX-512 cannot convert 64-bit integers): the high 21 bits times 2^32
    /// plus the low 32 bits is the 53-bit integer exactly.
    #[inline(always)]
    fn unit_interval(w: Self::Words) -> Self {
        let n = Self::shr_words::<11>(w);
        let magic = Self::splat_words(0x4330_0000_0000_0000);
        let two_52 = Self::splat(4_503_599_627_370_496.0);
        let hi = Self::from_words(Self::or_words(Self::shr_words::<32>(n), magic)) - two_52;
        let low = Self::and_words(n, Self::splat_words(0xffff_ffff));
        let lo = Self::from_words(Self::or_words(low, magic)) - two_52;
        (hi * Self::splat(4_294_967_296.0) + lo) * Self::splat(1.0 / (1u64 << 53) as f64)
    }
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
    type Mask = bool;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn every(value: bool) -> bool {
        value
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
    fn and_words(a: u64, b: u64) -> u64 {
        a & b
    }
    #[inline(always)]
    fn to_words(self) -> u64 {
        self.to_bits()
    }
    #[inline(always)]
    fn from_words(w: u64) -> f64 {
        f64::from_bits(w)
    }
    #[inline(always)]
    fn unit_interval(w: u64) -> f64 {
        (w >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

#[cfg(not(target_arch = "x86_64"))]
pub type F64x2 = Plain<2>;
#[cfg(target_arch = "x86_64")]
pub use sse2::F64x2;

#[cfg(target_arch = "x86_64")]
pub use avx::F64x4;
#[cfg(target_arch = "x86_64")]
pub use avx512::F64x8;

#[cfg(any(not(target_arch = "x86_64"), test))]
pub use portable::Plain;

/// One x86 register of f64 lanes and its mask, made from that register's intrinsics: the
/// SSE2, AVX and AVX-512 lane types are this one definition with their own instructions.
#[cfg(target_arch = "x86_64")]
macro_rules! register_lanes {
    (
        $name:ident, $mask:ident, $width:literal, $pd:ty, $si:ty, $m:ty;
        $set1_pd:ident, $loadu_pd:ident, $storeu_pd:ident, $add_pd:ident, $sub_pd:ident,
        $mul_pd:ident, $div_pd:ident, $xor_pd:ident, $andnot_pd:ident, $sqrt_pd:ident,
        $castsi_pd:ident, $castpd_si:ident, $loadu_si:ident, $storeu_si:ident, $slli_epi64:ident,
        $srli_epi64:ident;
        compare = [$($compare:ident = $compare_op:path),*],
        words = [$($word:ident = $word_op:ident),*],
        blend = $blend:path, and = $and:ident, or = $or:ident, xor = $xor:ident,
        all = $all:expr, every = |$v:ident| $every:expr, bits = $bits:path,
        from_bits = |$b:ident| $from_bits:expr
    ) => {
        #[doc = concat!($width, " f64 in one register.")]
        #[derive(Clone, Copy, Debug)]
        pub struct $name($pd);

        #[doc = concat!($width, " lanes' mask as the comparisons leave it: all-ones or all-zeros lanes of a register, or a mask register's bits.")]
        #[derive(Clone, Copy, Debug)]
        pub struct $mask($m);

        /// Every lane 0.
        impl Default for $name {
            #[inline(always)]
            fn default() -> Self {
                Self::splat(0.0)
            }
        }

        /// No lane set.
        impl Default for $mask {
            #[inline(always)]
            fn default() -> Self {
                <$name as Lanes>::every(false)
            }
        }

        #[cfg(test)]
        impl $name {
            #[inline(always)]
            pub fn new(lanes: [f64; $width]) -> Self {
                Self(unsafe { $loadu_pd(lanes.as_ptr()) })
            }

            #[inline(always)]
            pub fn lanes(self) -> [f64; $width] {
                let mut out = [0.0; $width];
                unsafe { $storeu_pd(out.as_mut_ptr(), self.0) };
                out
            }
        }

        binary!($name, Add, add, $add_pd);
        binary!($name, Sub, sub, $sub_pd);
        binary!($name, Mul, mul, $mul_pd);
        binary!($name, Div, div, $div_pd);
        binary!($mask, BitAnd, bitand, $and);
        binary!($mask, BitOr, bitor, $or);

        impl Neg for $name {
            type Output = Self;
            #[inline(always)]
            fn neg(self) -> Self {
                Self(unsafe { $xor_pd(self.0, $set1_pd(-0.0)) })
            }
        }

        impl Not for $mask {
            type Output = Self;
            #[inline(always)]
            fn not(self) -> Self {
                Self(unsafe { $xor(self.0, $all) })
            }
        }

        impl Lanes for $name {
            const WIDTH: usize = $width;
            type Mask = $mask;
            #[inline(always)]
            fn every($v: bool) -> $mask {
                $mask(unsafe { $every })
            }
            // the ordered, quiet predicates: false when either side is NaN, as Rust's operators
            $(
                #[inline(always)]
                fn $compare(self, o: Self) -> $mask {
                    $mask(unsafe { $compare_op(self.0, o.0) })
                }
            )*
            #[inline(always)]
            fn select(mask: $mask, yes: Self, no: Self) -> Self {
                Self(unsafe { $blend(no.0, yes.0, mask.0) })
            }
            #[inline(always)]
            fn abs(self) -> Self {
                Self(unsafe { $andnot_pd($set1_pd(-0.0), self.0) })
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                Self(unsafe { $sqrt_pd(self.0) })
            }
            #[inline(always)]
            fn splat(x: f64) -> Self {
                Self(unsafe { $set1_pd(x) })
            }
            #[inline(always)]
            fn load(src: &[f64]) -> Self {
                let src = &src[..$width];
                Self(unsafe { $loadu_pd(src.as_ptr()) })
            }
            #[inline(always)]
            fn store(self, dst: &mut [f64]) {
                let dst = &mut dst[..$width];
                unsafe { $storeu_pd(dst.as_mut_ptr(), self.0) }
            }
            #[inline(always)]
            fn bits(mask: $mask) -> u32 {
                unsafe { $bits(mask.0) as u32 }
            }
            #[inline(always)]
            fn from_bits($b: u32) -> $mask {
                $mask(unsafe { $from_bits })
            }
            type Words = $si;
            #[inline(always)]
            fn load_words(src: &[u64]) -> $si {
                let src = &src[..$width];
                unsafe { $loadu_si(src.as_ptr().cast()) }
            }
            #[inline(always)]
            fn store_words(w: $si, dst: &mut [u64]) {
                let dst = &mut dst[..$width];
                unsafe { $storeu_si(dst.as_mut_ptr().cast(), w) }
            }
            $(
                #[inline(always)]
                fn $word(a: $si, b: $si) -> $si {
                    unsafe { $word_op(a, b) }
                }
            )*
            #[inline(always)]
            fn shl_words<const N: i32>(a: $si) -> $si {
                unsafe { $slli_epi64::<N>(a) }
            }
            #[inline(always)]
            fn shr_words<const N: i32>(a: $si) -> $si {
                unsafe { $srli_epi64::<N>(a) }
            }
            #[inline(always)]
            fn to_words(self) -> $si {
                unsafe { $castpd_si(self.0) }
            }
            #[inline(always)]
            fn from_words(w: $si) -> Self {
                Self(unsafe { $castsi_pd(w) })
            }
        }
    };
}

/// `impl $trait for $type` by one intrinsic on the wrapped registers.
#[cfg(target_arch = "x86_64")]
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

/// Lane `k` of the mask of the bit set `bits`: a word of all-ones or all-zeros bits.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn lane_word(bits: u32, k: u32) -> i64 {
    -(((bits >> k) & 1) as i64)
}

#[cfg(target_arch = "x86_64")]
mod sse2 {
    use super::{lane_word, Lanes};
    use std::arch::x86_64::*;
    use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

    // SAFETY (every block below): SSE2 is part of every x86-64 processor.

    /// `if mask { yes } else { no }` bit by bit, in the argument order of AVX's `blendv`.
    #[inline(always)]
    unsafe fn blend(no: __m128d, yes: __m128d, mask: __m128d) -> __m128d {
        _mm_or_pd(_mm_and_pd(mask, yes), _mm_andnot_pd(mask, no))
    }

    register_lanes!(
        F64x2, Mask2, 2, __m128d, __m128i, __m128d;
        _mm_set1_pd, _mm_loadu_pd, _mm_storeu_pd, _mm_add_pd, _mm_sub_pd, _mm_mul_pd, _mm_div_pd,
        _mm_xor_pd, _mm_andnot_pd, _mm_sqrt_pd, _mm_castsi128_pd, _mm_castpd_si128,
        _mm_loadu_si128, _mm_storeu_si128, _mm_slli_epi64, _mm_srli_epi64;
        compare = [lt = _mm_cmplt_pd, le = _mm_cmple_pd, eq = _mm_cmpeq_pd],
        words = [add_words = _mm_add_epi64, xor_words = _mm_xor_si128, or_words = _mm_or_si128,
            and_words = _mm_and_si128],
        blend = blend, and = _mm_and_pd, or = _mm_or_pd, xor = _mm_xor_pd,
        all = _mm_castsi128_pd(_mm_set1_epi64x(-1)),
        every = |v| _mm_castsi128_pd(_mm_set1_epi64x(-(v as i64))), bits = _mm_movemask_pd,
        from_bits = |b| _mm_castsi128_pd(_mm_set_epi64x(lane_word(b, 1), lane_word(b, 0)))
    );
}

#[cfg(target_arch = "x86_64")]
mod avx {
    use super::{lane_word, Lanes};
    use std::arch::x86_64::*;
    use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

    // SAFETY (every block below): an F64x4 is only made in code that runs after
    // `crate::cpu::avx2_available` said yes: the AVX2 copy of the evaluation loop, and tests
    // that ask first. Everything here is inlined into that code, which is compiled for AVX.

    register_lanes!(
        F64x4, Mask4, 4, __m256d, __m256i, __m256d;
        _mm256_set1_pd, _mm256_loadu_pd, _mm256_storeu_pd, _mm256_add_pd, _mm256_sub_pd,
        _mm256_mul_pd, _mm256_div_pd, _mm256_xor_pd, _mm256_andnot_pd, _mm256_sqrt_pd,
        _mm256_castsi256_pd, _mm256_castpd_si256, _mm256_loadu_si256, _mm256_storeu_si256,
        _mm256_slli_epi64, _mm256_srli_epi64;
        compare = [lt = _mm256_cmp_pd::<_CMP_LT_OQ>, le = _mm256_cmp_pd::<_CMP_LE_OQ>,
            eq = _mm256_cmp_pd::<_CMP_EQ_OQ>],
        words = [add_words = _mm256_add_epi64, xor_words = _mm256_xor_si256,
            or_words = _mm256_or_si256, and_words = _mm256_and_si256],
        blend = _mm256_blendv_pd, and = _mm256_and_pd, or = _mm256_or_pd, xor = _mm256_xor_pd,
        all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1)),
        every = |v| _mm256_castsi256_pd(_mm256_set1_epi64x(-(v as i64))), bits = _mm256_movemask_pd,
        from_bits = |b| {
            let lane = |k| lane_word(b, k);
            _mm256_castsi256_pd(_mm256_set_epi64x(lane(3), lane(2), lane(1), lane(0)))
        }
    );
}

#[cfg(target_arch = "x86_64")]
mod avx512 {
    use super::Lanes;
    use std::arch::x86_64::*;
    use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

    // SAFETY (every block below): an F64x8 is only made in code that runs after
    // `crate::cpu::avx512_available` said yes: the AVX-512 copy of the evaluation loop, and
    // tests that ask first. Everything here is inlined into that code, which is compiled for it.

    /// `if mask { yes } else { no }` lane by lane, in the argument order of AVX's `blendv`.
    #[inline(always)]
    unsafe fn blend(no: __m512d, yes: __m512d, mask: __mmask8) -> __m512d {
        _mm512_mask_blend_pd(mask, no, yes)
    }

    /// Shifts by a count in a register: the immediate forms take their count as a u32.
    #[inline(always)]
    unsafe fn sll<const N: i32>(a: __m512i) -> __m512i {
        _mm512_sll_epi64(a, _mm_cvtsi32_si128(N))
    }

    #[inline(always)]
    unsafe fn srl<const N: i32>(a: __m512i) -> __m512i {
        _mm512_srl_epi64(a, _mm_cvtsi32_si128(N))
    }

    // the masks are the bits of a mask register, lane i at bit i
    register_lanes!(
        F64x8, Mask8, 8, __m512d, __m512i, __mmask8;
        _mm512_set1_pd, _mm512_loadu_pd, _mm512_storeu_pd, _mm512_add_pd, _mm512_sub_pd,
        _mm512_mul_pd, _mm512_div_pd, _mm512_xor_pd, _mm512_andnot_pd, _mm512_sqrt_pd,
        _mm512_castsi512_pd, _mm512_castpd_si512, _mm512_loadu_si512, _mm512_storeu_si512,
        sll, srl;
        compare = [lt = _mm512_cmp_pd_mask::<_CMP_LT_OQ>, le = _mm512_cmp_pd_mask::<_CMP_LE_OQ>,
            eq = _mm512_cmp_pd_mask::<_CMP_EQ_OQ>],
        words = [add_words = _mm512_add_epi64, xor_words = _mm512_xor_si512,
            or_words = _mm512_or_si512, and_words = _mm512_and_si512],
        blend = blend, and = _kand_mask8, or = _kor_mask8, xor = _kxor_mask8, all = 0xff,
        every = |v| _cvtu32_mask8(if v { 0xff } else { 0 }), bits = _cvtmask8_u32,
        from_bits = |b| _cvtu32_mask8(b)
    );
}

#[cfg(any(not(target_arch = "x86_64"), test))]
mod portable {
    use super::Lanes;
    use std::array::from_fn;
    use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

    /// `N` f64 lanes in an array, every operation the scalar's, lane by lane: the lanes where
    /// the processor has no vector copy, and the reference the vector types are tested against.
    #[derive(Clone, Copy, Debug)]
    pub struct Plain<const N: usize>(pub [f64; N]);

    /// One flag per lane.
    #[derive(Clone, Copy, Debug)]
    pub struct PlainMask<const N: usize>([bool; N]);

    impl<const N: usize> Default for Plain<N> {
        fn default() -> Self {
            Self([0.0; N])
        }
    }

    impl<const N: usize> Default for PlainMask<N> {
        fn default() -> Self {
            Self([false; N])
        }
    }

    macro_rules! lane_op {
        ($type:ident, $trait:ident, $method:ident, $op:tt) => {
            impl<const N: usize> $trait for $type<N> {
                type Output = Self;
                #[inline(always)]
                fn $method(self, o: Self) -> Self {
                    Self(from_fn(|k| self.0[k] $op o.0[k]))
                }
            }
        };
    }
    lane_op!(Plain, Add, add, +);
    lane_op!(Plain, Sub, sub, -);
    lane_op!(Plain, Mul, mul, *);
    lane_op!(Plain, Div, div, /);
    lane_op!(PlainMask, BitAnd, bitand, &);
    lane_op!(PlainMask, BitOr, bitor, |);

    impl<const N: usize> Neg for Plain<N> {
        type Output = Self;
        #[inline(always)]
        fn neg(self) -> Self {
            Self(self.0.map(|x| -x))
        }
    }

    impl<const N: usize> Not for PlainMask<N> {
        type Output = Self;
        #[inline(always)]
        fn not(self) -> Self {
            Self(self.0.map(|m| !m))
        }
    }

    /// Comparisons and two-word operations lane by lane, each f64's.
    macro_rules! by_f64 {
        ($($compare:ident),*; $($word:ident),*) => {
            $(
                #[inline(always)]
                fn $compare(self, o: Self) -> PlainMask<N> {
                    PlainMask(from_fn(|k| <f64 as Lanes>::$compare(self.0[k], o.0[k])))
                }
            )*
            $(
                #[inline(always)]
                fn $word(a: [u64; N], b: [u64; N]) -> [u64; N] {
                    from_fn(|k| <f64 as Lanes>::$word(a[k], b[k]))
                }
            )*
        };
    }

    impl<const N: usize> Lanes for Plain<N> {
        const WIDTH: usize = N;
        type Mask = PlainMask<N>;
        #[inline(always)]
        fn every(value: bool) -> PlainMask<N> {
            PlainMask([value; N])
        }
        by_f64!(lt, le, eq; add_words, xor_words, or_words, and_words);
        #[inline(always)]
        fn select(mask: PlainMask<N>, yes: Self, no: Self) -> Self {
            Self(from_fn(|k| f64::select(mask.0[k], yes.0[k], no.0[k])))
        }
        #[inline(always)]
        fn abs(self) -> Self {
            Self(self.0.map(f64::abs))
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            Self(self.0.map(f64::sqrt))
        }
        #[inline(always)]
        fn splat(x: f64) -> Self {
            Self([x; N])
        }
        #[inline(always)]
        fn load(src: &[f64]) -> Self {
            Self(from_fn(|k| src[k]))
        }
        #[inline(always)]
        fn store(self, dst: &mut [f64]) {
            dst[..N].copy_from_slice(&self.0);
        }
        #[inline(always)]
        fn bits(mask: PlainMask<N>) -> u32 {
            (0..N).fold(0, |bits, k| bits | (mask.0[k] as u32) << k)
        }
        #[inline(always)]
        fn from_bits(bits: u32) -> PlainMask<N> {
            PlainMask(from_fn(|k| <f64 as Lanes>::from_bits(bits >> k)))
        }
        type Words = [u64; N];
        #[inline(always)]
        fn load_words(src: &[u64]) -> [u64; N] {
            from_fn(|k| src[k])
        }
        #[inline(always)]
        fn store_words(w: [u64; N], dst: &mut [u64]) {
            dst[..N].copy_from_slice(&w);
        }
        #[inline(always)]
        fn shl_words<const S: i32>(a: [u64; N]) -> [u64; N] {
            a.map(f64::shl_words::<S>)
        }
        #[inline(always)]
        fn shr_words<const S: i32>(a: [u64; N]) -> [u64; N] {
            a.map(f64::shr_words::<S>)
        }
        #[inline(always)]
        fn to_words(self) -> [u64; N] {
            self.0.map(f64::to_bits)
        }
        #[inline(always)]
        fn from_words(w: [u64; N]) -> Self {
            Self(w.map(f64::from_bits))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Lanes, Plain};

    fn formula<T: Lanes>(x: T, y: T) -> T {
        (x * y - T::splat(0.1)) * (x + y) + x * T::splat(1e-17)
    }

    #[test]
    fn every_lane_type_gives_the_bits_of_scalars() {
        for i in 0..10_000 {
            let x = [i as f64 * 0.37 - 1000.0, (i as f64).sqrt() * 1e-3];
            let y = [1.0 / (i as f64 + 0.5), -(i as f64) * 1e5];
            let scalar = [0, 1].map(|k| formula(x[k], y[k]).to_bits());
            let plain = formula(Plain(x), Plain(y)).0;
            assert_eq!(plain.map(f64::to_bits), scalar);
            #[cfg(target_arch = "x86_64")]
            {
                let sse2 = formula(super::F64x2::new(x), super::F64x2::new(y)).lanes();
                assert_eq!(sse2.map(f64::to_bits), scalar);
            }
        }
    }

    /// Every comparison and selection of [`Lanes`] but `any`; NaN, infinities and signed zeros go through it.
    fn masked_formula<T: Lanes>(x: T, y: T) -> T {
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
            let (px, py) = (Plain(x), Plain(y));
            assert_eq!(masked_formula(px, py).0.map(f64::to_bits), scalar);
            assert_eq!(Plain::any(px.lt(py)), any_less);
            #[cfg(target_arch = "x86_64")]
            if crate::cpu::avx2_available() {
                let (ax, ay) = (super::F64x4::new(x), super::F64x4::new(y));
                assert_eq!(masked_formula(ax, ay).lanes().map(f64::to_bits), scalar);
                assert_eq!(super::F64x4::any(ax.lt(ay)), any_less);
            }
        }
    }

    #[test]
    fn every_eight_lane_type_gives_the_bits_of_scalars() {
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
            let x: [f64; 8] = std::array::from_fn(|k| match k % 4 {
                0 => f * 0.37 - 1000.0 + k as f64,
                1 => special[(i + k) % 8],
                2 => -(f.sqrt()) * k as f64,
                _ => special[(i / 8 + k) % 8],
            });
            let y: [f64; 8] = std::array::from_fn(|k| match k % 4 {
                0 => 1.0 / (f + 0.5),
                1 => f * 1e5 - 3e8 * k as f64,
                2 => special[(i / 64 + k) % 8],
                _ => f - 10_000.0,
            });
            let scalar: [u64; 8] = std::array::from_fn(|k| masked_formula(x[k], y[k]).to_bits());
            let lanes_less = (0..8)
                .filter(|&k| x[k] < y[k])
                .fold(0u32, |m, k| m | 1 << k);
            let (px, py) = (Plain(x), Plain(y));
            assert_eq!(masked_formula(px, py).0.map(f64::to_bits), scalar);
            assert_eq!(Plain::<8>::bits(px.lt(py)), lanes_less);
            #[cfg(target_arch = "x86_64")]
            if crate::cpu::avx512_available() {
                let (ax, ay) = (super::F64x8::new(x), super::F64x8::new(y));
                assert_eq!(masked_formula(ax, ay).lanes().map(f64::to_bits), scalar);
                assert_eq!(super::F64x8::bits(ax.lt(ay)), lanes_less);
                assert_eq!(super::F64x8::any(ax.lt(ay)), lanes_less != 0);
                let back = super::F64x8::from_bits(lanes_less);
                assert_eq!(super::F64x8::bits(back), lanes_less);
            }
        }
    }
}
