//! Whole SIMD vectors as lanes: [`F64x4`] (four f64 in a 256-bit register), [`F32x8`] (eight
//! f32) and [`F64x8`] (eight f64 in a 512-bit register), each a [`Real`] whose comparisons give
//! a vector mask, so that the step's functions, written once over [`Real`], run on every lane of
//! a vector per operation instead of relying on the compiler to re-vectorise a loop over scalar
//! lanes (which spilled and shuffled: the hero hit spent more instructions moving data than
//! computing).
//!
//! # Safety
//! Every operation is an intrinsic: AVX2/FMA for the 256-bit types, AVX-512F for [`F64x8`].
//! The types are used only inside functions compiled with those features
//! (`#[target_feature(enable = ...)]`: `coating::lanes_avx2`, `coating::lanes_avx512`) that are
//! called after [`crate::kernel::Isa::detect`] found them; all methods are `#[inline(always)]`,
//! so they are compiled into that copy. A value of these types must never be operated on
//! elsewhere. A closure that the compiler does not inline (`core::array::from_fn`'s was not, in
//! the coating's gathers) compiles the intrinsics inside it as calls: correct, but several times
//! slower; `objdump -d` of a release build should show no call to a `core::core_arch` function
//! but `_xgetbv` (feature detection).

#![allow(unsafe_code)]

use super::lane::Real;
use core::arch::x86_64::*;
use core::ops::{Add, BitAnd, BitOr, BitXor, Div, Mul, Neg, Not, Sub};

/// Four f64 lanes.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct F64x4(pub(crate) __m256d);

/// Eight f32 lanes.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct F32x8(pub(crate) __m256);

/// The mask of an [`F64x4`] comparison: a lane is true where its sign bit is set (comparisons
/// set every bit; the bit operations keep the sign bit's meaning).
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct M64x4(pub(crate) __m256d);

/// The mask of an [`F32x8`] comparison (sign bits, as [`M64x4`]).
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct M32x8(pub(crate) __m256);

impl F64x4 {
    /// Every lane `x` (usable in constants).
    const fn splat(x: f64) -> Self {
        // SAFETY: __m256d is four f64 (same size, any bit pattern valid).
        unsafe { core::mem::transmute::<[f64; 4], Self>([x; 4]) }
    }
    /// The lanes `x[0..4]`, read one by one: a vector load of lanes just stored one by one
    /// would wait for the stores to complete (no store-to-load forwarding across stores).
    #[inline(always)]
    pub(crate) fn from_lanes(x: &[f64]) -> Self {
        // SAFETY: AVX (module docs).
        unsafe { Self(_mm256_setr_pd(x[0], x[1], x[2], x[3])) }
    }
    /// The lanes as an array.
    #[inline(always)]
    pub(crate) fn to_array(self) -> [f64; 4] {
        // SAFETY: as in `splat`.
        unsafe { core::mem::transmute::<Self, [f64; 4]>(self) }
    }
}

impl M64x4 {
    /// The lanes as booleans.
    #[inline(always)]
    pub(crate) fn to_array(self) -> [bool; 4] {
        // SAFETY: AVX (module docs).
        let bits = unsafe { _mm256_movemask_pd(self.0) };
        core::array::from_fn(|l| bits & (1 << l) != 0)
    }
    /// Whether any lane is true.
    #[inline(always)]
    pub(crate) fn any(self) -> bool {
        // SAFETY: AVX (module docs).
        unsafe { _mm256_movemask_pd(self.0) != 0 }
    }
}

impl F32x8 {
    /// Every lane `x` (usable in constants).
    const fn splat(x: f32) -> Self {
        // SAFETY: __m256 is eight f32 (same size, any bit pattern valid).
        unsafe { core::mem::transmute::<[f32; 8], Self>([x; 8]) }
    }
    /// The lanes of `x`.
    #[inline(always)]
    pub(crate) fn load(x: &[f32; 8]) -> Self {
        // SAFETY: AVX (module docs); the pointer reads eight f32 of `x`.
        unsafe { Self(_mm256_loadu_ps(x.as_ptr())) }
    }
    /// The lanes as an array.
    #[inline(always)]
    pub(crate) fn to_array(self) -> [f32; 8] {
        // SAFETY: as in `splat`.
        unsafe { core::mem::transmute::<Self, [f32; 8]>(self) }
    }
}

impl M32x8 {
    /// The lanes as booleans.
    #[inline(always)]
    pub(crate) fn to_array(self) -> [bool; 8] {
        // SAFETY: AVX (module docs).
        let bits = unsafe { _mm256_movemask_ps(self.0) };
        core::array::from_fn(|l| bits & (1 << l) != 0)
    }
    /// Whether any lane is true.
    #[inline(always)]
    pub(crate) fn any(self) -> bool {
        // SAFETY: AVX (module docs).
        unsafe { _mm256_movemask_ps(self.0) != 0 }
    }
}

/// The arithmetic operators of a vector type from its intrinsics.
macro_rules! ops {
    ($t:ident, $add:ident, $sub:ident, $mul:ident, $div:ident, $xor:ident, $neg0:expr) => {
        impl Add for $t {
            type Output = Self;
            #[inline(always)]
            fn add(self, o: Self) -> Self {
                // SAFETY: AVX (module docs).
                unsafe { Self($add(self.0, o.0)) }
            }
        }
        impl Sub for $t {
            type Output = Self;
            #[inline(always)]
            fn sub(self, o: Self) -> Self {
                // SAFETY: AVX (module docs).
                unsafe { Self($sub(self.0, o.0)) }
            }
        }
        impl Mul for $t {
            type Output = Self;
            #[inline(always)]
            fn mul(self, o: Self) -> Self {
                // SAFETY: AVX (module docs).
                unsafe { Self($mul(self.0, o.0)) }
            }
        }
        impl Div for $t {
            type Output = Self;
            #[inline(always)]
            fn div(self, o: Self) -> Self {
                // SAFETY: AVX (module docs).
                unsafe { Self($div(self.0, o.0)) }
            }
        }
        impl Neg for $t {
            type Output = Self;
            #[inline(always)]
            fn neg(self) -> Self {
                // SAFETY: AVX (module docs).
                unsafe { Self($xor(self.0, $t::splat($neg0).0)) }
            }
        }
    };
}

ops!(
    F64x4,
    _mm256_add_pd,
    _mm256_sub_pd,
    _mm256_mul_pd,
    _mm256_div_pd,
    _mm256_xor_pd,
    -0.0
);
ops!(
    F32x8,
    _mm256_add_ps,
    _mm256_sub_ps,
    _mm256_mul_ps,
    _mm256_div_ps,
    _mm256_xor_ps,
    -0.0
);

/// The bit operators of a mask type.
macro_rules! mask_ops {
    ($m:ident, $and:ident, $or:ident, $xor:ident, $ones:expr) => {
        impl BitAnd for $m {
            type Output = Self;
            #[inline(always)]
            fn bitand(self, o: Self) -> Self {
                // SAFETY: AVX (module docs).
                unsafe { Self($and(self.0, o.0)) }
            }
        }
        impl BitOr for $m {
            type Output = Self;
            #[inline(always)]
            fn bitor(self, o: Self) -> Self {
                // SAFETY: AVX (module docs).
                unsafe { Self($or(self.0, o.0)) }
            }
        }
        impl BitXor for $m {
            type Output = Self;
            #[inline(always)]
            fn bitxor(self, o: Self) -> Self {
                // SAFETY: AVX (module docs).
                unsafe { Self($xor(self.0, o.0)) }
            }
        }
        impl Not for $m {
            type Output = Self;
            #[inline(always)]
            fn not(self) -> Self {
                // SAFETY: AVX (module docs).
                unsafe { Self($xor(self.0, $ones)) }
            }
        }
    };
}

// SAFETY: transmutes of integers to vectors of the same size.
const ONES_PD: __m256d = unsafe { core::mem::transmute::<[u64; 4], __m256d>([u64::MAX; 4]) };
const ONES_PS: __m256 = unsafe { core::mem::transmute::<[u32; 8], __m256>([u32::MAX; 8]) };
mask_ops!(M64x4, _mm256_and_pd, _mm256_or_pd, _mm256_xor_pd, ONES_PD);
mask_ops!(M32x8, _mm256_and_ps, _mm256_or_ps, _mm256_xor_ps, ONES_PS);

/// The constants of [`Real`] for a vector type: its scalar type's, in every lane.
macro_rules! constants {
    ($s:ty) => {
        const ZERO: Self = Self::splat(<$s as Real>::ZERO);
        const ONE: Self = Self::splat(<$s as Real>::ONE);
        const MIN_POSITIVE: Self = Self::splat(<$s as Real>::MIN_POSITIVE);
        const MAX: Self = Self::splat(<$s as Real>::MAX);
        const EXP_MIN: Self = Self::splat(<$s as Real>::EXP_MIN);
        const ROUND_MAGIC: Self = Self::splat(<$s as Real>::ROUND_MAGIC);
        const EXP_DEGREE: usize = <$s as Real>::EXP_DEGREE;
        const SIN_TERMS: usize = <$s as Real>::SIN_TERMS;
        const COS_TERMS: usize = <$s as Real>::COS_TERMS;
        const LN2_HI: Self = Self::splat(<$s as Real>::LN2_HI);
        const LN2_LO: Self = Self::splat(<$s as Real>::LN2_LO);
        const PIO2_1: Self = Self::splat(<$s as Real>::PIO2_1);
        const PIO2_2: Self = Self::splat(<$s as Real>::PIO2_2);
        const PIO2_3: Self = Self::splat(<$s as Real>::PIO2_3);
        const PHASE_LIMIT: Self = Self::splat(<$s as Real>::PHASE_LIMIT);
        const THIN_BETA: Self = Self::splat(<$s as Real>::THIN_BETA);
        const PRODUCT_FORM_Q: bool = <$s as Real>::PRODUCT_FORM_Q;
    };
}

// Every method below is one or a few AVX2/FMA intrinsics (module docs: the SAFETY of each
// `unsafe` block is that these features are enabled where the methods are compiled).
impl Real for F64x4 {
    type Mask = M64x4;
    constants!(f64);

    #[inline(always)]
    fn of(x: f64) -> Self {
        unsafe { Self(_mm256_set1_pd(x)) }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        unsafe { Self(_mm256_sqrt_pd(self.0)) }
    }
    #[inline(always)]
    fn abs(self) -> Self {
        unsafe { Self(_mm256_andnot_pd(Self::splat(-0.0).0, self.0)) }
    }
    #[inline(always)]
    fn fused(self, b: Self, c: Self) -> Self {
        unsafe { Self(_mm256_fmadd_pd(self.0, b.0, c.0)) }
    }
    #[inline(always)]
    fn pow2_of_rounded(t: Self) -> Self {
        unsafe {
            let n = _mm256_sub_epi64(
                _mm256_castpd_si256(t.0),
                _mm256_castpd_si256(Self::ROUND_MAGIC.0),
            );
            let e = _mm256_add_epi64(n, _mm256_set1_epi64x(1023));
            Self(_mm256_castsi256_pd(_mm256_slli_epi64::<52>(e)))
        }
    }
    #[inline(always)]
    fn quadrant_of_rounded(t: Self) -> (M64x4, M64x4) {
        unsafe {
            let bits = _mm256_castpd_si256(t.0);
            (
                M64x4(_mm256_castsi256_pd(_mm256_slli_epi64::<63>(bits))),
                M64x4(_mm256_castsi256_pd(_mm256_slli_epi64::<62>(bits))),
            )
        }
    }
    #[inline(always)]
    fn finite(self) -> M64x4 {
        self.abs().is_le(Self::MAX)
    }
    #[inline(always)]
    fn is_lt(self, o: Self) -> M64x4 {
        unsafe { M64x4(_mm256_cmp_pd::<_CMP_LT_OQ>(self.0, o.0)) }
    }
    #[inline(always)]
    fn is_le(self, o: Self) -> M64x4 {
        unsafe { M64x4(_mm256_cmp_pd::<_CMP_LE_OQ>(self.0, o.0)) }
    }
    #[inline(always)]
    fn is_gt(self, o: Self) -> M64x4 {
        unsafe { M64x4(_mm256_cmp_pd::<_CMP_GT_OQ>(self.0, o.0)) }
    }
    #[inline(always)]
    fn is_ge(self, o: Self) -> M64x4 {
        unsafe { M64x4(_mm256_cmp_pd::<_CMP_GE_OQ>(self.0, o.0)) }
    }
    #[inline(always)]
    fn is_eq(self, o: Self) -> M64x4 {
        unsafe { M64x4(_mm256_cmp_pd::<_CMP_EQ_OQ>(self.0, o.0)) }
    }
    #[inline(always)]
    fn pick(m: M64x4, a: Self, b: Self) -> Self {
        unsafe { Self(_mm256_blendv_pd(b.0, a.0, m.0)) }
    }
    #[inline(always)]
    fn max_of(self, b: Self) -> Self {
        // vmaxpd: self where self > b, else b (also where either is NaN).
        unsafe { Self(_mm256_max_pd(self.0, b.0)) }
    }
    #[inline(always)]
    fn recip_pow2(self) -> Self {
        unsafe {
            let bits = _mm256_castpd_si256(self.0);
            let e = _mm256_and_si256(_mm256_srli_epi64::<52>(bits), _mm256_set1_epi64x(2047));
            let r = _mm256_sub_epi64(_mm256_set1_epi64x(2046), e);
            Self(_mm256_castsi256_pd(_mm256_slli_epi64::<52>(r)))
        }
    }
}

impl Real for F32x8 {
    type Mask = M32x8;
    constants!(f32);

    #[inline(always)]
    fn of(x: f64) -> Self {
        unsafe { Self(_mm256_set1_ps(x as f32)) }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        unsafe { Self(_mm256_sqrt_ps(self.0)) }
    }
    #[inline(always)]
    fn abs(self) -> Self {
        unsafe { Self(_mm256_andnot_ps(Self::splat(-0.0).0, self.0)) }
    }
    #[inline(always)]
    fn fused(self, b: Self, c: Self) -> Self {
        unsafe { Self(_mm256_fmadd_ps(self.0, b.0, c.0)) }
    }
    #[inline(always)]
    fn pow2_of_rounded(t: Self) -> Self {
        unsafe {
            let n = _mm256_sub_epi32(
                _mm256_castps_si256(t.0),
                _mm256_castps_si256(Self::ROUND_MAGIC.0),
            );
            let e = _mm256_add_epi32(n, _mm256_set1_epi32(127));
            Self(_mm256_castsi256_ps(_mm256_slli_epi32::<23>(e)))
        }
    }
    #[inline(always)]
    fn quadrant_of_rounded(t: Self) -> (M32x8, M32x8) {
        unsafe {
            let bits = _mm256_castps_si256(t.0);
            (
                M32x8(_mm256_castsi256_ps(_mm256_slli_epi32::<31>(bits))),
                M32x8(_mm256_castsi256_ps(_mm256_slli_epi32::<30>(bits))),
            )
        }
    }
    #[inline(always)]
    fn finite(self) -> M32x8 {
        self.abs().is_le(Self::MAX)
    }
    #[inline(always)]
    fn is_lt(self, o: Self) -> M32x8 {
        unsafe { M32x8(_mm256_cmp_ps::<_CMP_LT_OQ>(self.0, o.0)) }
    }
    #[inline(always)]
    fn is_le(self, o: Self) -> M32x8 {
        unsafe { M32x8(_mm256_cmp_ps::<_CMP_LE_OQ>(self.0, o.0)) }
    }
    #[inline(always)]
    fn is_gt(self, o: Self) -> M32x8 {
        unsafe { M32x8(_mm256_cmp_ps::<_CMP_GT_OQ>(self.0, o.0)) }
    }
    #[inline(always)]
    fn is_ge(self, o: Self) -> M32x8 {
        unsafe { M32x8(_mm256_cmp_ps::<_CMP_GE_OQ>(self.0, o.0)) }
    }
    #[inline(always)]
    fn is_eq(self, o: Self) -> M32x8 {
        unsafe { M32x8(_mm256_cmp_ps::<_CMP_EQ_OQ>(self.0, o.0)) }
    }
    #[inline(always)]
    fn pick(m: M32x8, a: Self, b: Self) -> Self {
        unsafe { Self(_mm256_blendv_ps(b.0, a.0, m.0)) }
    }
    #[inline(always)]
    fn max_of(self, b: Self) -> Self {
        // vmaxps: self where self > b, else b (also where either is NaN).
        unsafe { Self(_mm256_max_ps(self.0, b.0)) }
    }
    #[inline(always)]
    fn recip_pow2(self) -> Self {
        unsafe {
            let bits = _mm256_castps_si256(self.0);
            let e = _mm256_and_si256(_mm256_srli_epi32::<23>(bits), _mm256_set1_epi32(255));
            let r = _mm256_sub_epi32(_mm256_set1_epi32(254), e);
            Self(_mm256_castsi256_ps(_mm256_slli_epi32::<23>(r)))
        }
    }
}

/// Eight f64 lanes in a 512-bit register (AVX-512F: used only inside `coating::lanes_avx512`,
/// compiled with `avx512f` and called after [`crate::kernel::Isa::detect`] found it; the module's
/// safety rules otherwise).
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct F64x8(pub(crate) __m512d);

/// The mask of an [`F64x8`] comparison: one bit per lane (an AVX-512 mask register).
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct M64x8(pub(crate) __mmask8);

// Every method below is one or a few AVX-512F intrinsics (the SAFETY of each `unsafe` block:
// the feature is enabled where the methods are compiled, type docs).
impl F64x8 {
    const fn splat(x: f64) -> Self {
        // SAFETY: __m512d is eight f64 (same size, any bit pattern valid).
        unsafe { core::mem::transmute::<[f64; 8], Self>([x; 8]) }
    }
    /// The lanes `x[0..8]`, read one by one (as [`F64x4::from_lanes`]).
    #[inline(always)]
    pub(crate) fn from_lanes(x: &[f64]) -> Self {
        unsafe {
            Self(_mm512_setr_pd(
                x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7],
            ))
        }
    }
    /// The lanes as an array.
    #[inline(always)]
    pub(crate) fn to_array(self) -> [f64; 8] {
        // SAFETY: as in `splat`.
        unsafe { core::mem::transmute::<Self, [f64; 8]>(self) }
    }
    #[inline(always)]
    fn bits(self) -> __m512i {
        unsafe { _mm512_castpd_si512(self.0) }
    }
    #[inline(always)]
    fn from_bits(x: __m512i) -> Self {
        unsafe { Self(_mm512_castsi512_pd(x)) }
    }
}

impl M64x8 {
    /// Lane `i`.
    #[inline(always)]
    pub(crate) fn lane(self, i: usize) -> bool {
        (self.0 >> i) & 1 != 0
    }
    /// Whether any lane is true.
    #[inline(always)]
    pub(crate) fn any(self) -> bool {
        self.0 != 0
    }
}

impl Add for F64x8 {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        unsafe { Self(_mm512_add_pd(self.0, o.0)) }
    }
}
impl Sub for F64x8 {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        unsafe { Self(_mm512_sub_pd(self.0, o.0)) }
    }
}
impl Mul for F64x8 {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        unsafe { Self(_mm512_mul_pd(self.0, o.0)) }
    }
}
impl Div for F64x8 {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        unsafe { Self(_mm512_div_pd(self.0, o.0)) }
    }
}
impl Neg for F64x8 {
    type Output = Self;
    /// The sign bit flipped (an integer xor: the f64 xor needs AVX-512DQ).
    #[inline(always)]
    fn neg(self) -> Self {
        unsafe { Self::from_bits(_mm512_xor_si512(self.bits(), _mm512_set1_epi64(i64::MIN))) }
    }
}

// A mask register's bits: plain integer operations.
impl BitAnd for M64x8 {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, o: Self) -> Self {
        Self(self.0 & o.0)
    }
}
impl BitOr for M64x8 {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, o: Self) -> Self {
        Self(self.0 | o.0)
    }
}
impl BitXor for M64x8 {
    type Output = Self;
    #[inline(always)]
    fn bitxor(self, o: Self) -> Self {
        Self(self.0 ^ o.0)
    }
}
impl Not for M64x8 {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        Self(!self.0)
    }
}

impl Real for F64x8 {
    type Mask = M64x8;
    constants!(f64);

    #[inline(always)]
    fn of(x: f64) -> Self {
        unsafe { Self(_mm512_set1_pd(x)) }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        unsafe { Self(_mm512_sqrt_pd(self.0)) }
    }
    #[inline(always)]
    fn abs(self) -> Self {
        unsafe { Self(_mm512_abs_pd(self.0)) }
    }
    #[inline(always)]
    fn fused(self, b: Self, c: Self) -> Self {
        unsafe { Self(_mm512_fmadd_pd(self.0, b.0, c.0)) }
    }
    #[inline(always)]
    fn pow2_of_rounded(t: Self) -> Self {
        unsafe {
            let n = _mm512_sub_epi64(t.bits(), Self::ROUND_MAGIC.bits());
            let e = _mm512_add_epi64(n, _mm512_set1_epi64(1023));
            Self::from_bits(_mm512_slli_epi64::<52>(e))
        }
    }
    #[inline(always)]
    fn quadrant_of_rounded(t: Self) -> (M64x8, M64x8) {
        unsafe {
            let bits = t.bits();
            (
                M64x8(_mm512_test_epi64_mask(bits, _mm512_set1_epi64(1))),
                M64x8(_mm512_test_epi64_mask(bits, _mm512_set1_epi64(2))),
            )
        }
    }
    #[inline(always)]
    fn finite(self) -> M64x8 {
        self.abs().is_le(Self::MAX)
    }
    #[inline(always)]
    fn is_lt(self, o: Self) -> M64x8 {
        unsafe { M64x8(_mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, o.0)) }
    }
    #[inline(always)]
    fn is_le(self, o: Self) -> M64x8 {
        unsafe { M64x8(_mm512_cmp_pd_mask::<_CMP_LE_OQ>(self.0, o.0)) }
    }
    #[inline(always)]
    fn is_gt(self, o: Self) -> M64x8 {
        unsafe { M64x8(_mm512_cmp_pd_mask::<_CMP_GT_OQ>(self.0, o.0)) }
    }
    #[inline(always)]
    fn is_ge(self, o: Self) -> M64x8 {
        unsafe { M64x8(_mm512_cmp_pd_mask::<_CMP_GE_OQ>(self.0, o.0)) }
    }
    #[inline(always)]
    fn is_eq(self, o: Self) -> M64x8 {
        unsafe { M64x8(_mm512_cmp_pd_mask::<_CMP_EQ_OQ>(self.0, o.0)) }
    }
    #[inline(always)]
    fn pick(m: M64x8, a: Self, b: Self) -> Self {
        // The blend takes its second operand where the mask bit is set.
        unsafe { Self(_mm512_mask_blend_pd(m.0, b.0, a.0)) }
    }
    #[inline(always)]
    fn max_of(self, b: Self) -> Self {
        // vmaxpd: self where self > b, else b (also where either is NaN).
        unsafe { Self(_mm512_max_pd(self.0, b.0)) }
    }
    #[inline(always)]
    fn recip_pow2(self) -> Self {
        unsafe {
            let e = _mm512_and_si512(
                _mm512_srli_epi64::<52>(self.bits()),
                _mm512_set1_epi64(2047),
            );
            let r = _mm512_sub_epi64(_mm512_set1_epi64(2046), e);
            Self::from_bits(_mm512_slli_epi64::<52>(r))
        }
    }
}
