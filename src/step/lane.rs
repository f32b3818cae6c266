//! What a lane is: a real type ([`Real`], f64 or f32), a complex number of one lane ([`Cx`]), and
//! the branch-free square root, exp and sincos that let a loop over a fixed number of lanes
//! vectorise (no calls into libm, no data-dependent branches, every constant known at compile
//! time).
//!
//! Everything is generic over a `FMA` switch: with `FMA = true` every multiply-add is fused
//! (`mul_add`), which is only fast inside a function compiled with the `fma` target feature; the
//! portable copies use separate multiplies and adds.

#[cfg(not(feature = "std"))]
use crate::float::FloatFuncs;
use core::ops::{Add, BitAnd, BitOr, BitXor, Div, Mul, Neg, Not, Sub};

/// 1/k! for k = 0..20, computed at compile time (each entry within a few ulp of 1/k!).
const INV_FACT: [f64; 20] = {
    let mut t = [1.0f64; 20];
    let mut k = 1;
    while k < 20 {
        t[k] = t[k - 1] / k as f64;
        k += 1;
    }
    t
};

/// A floating-point lane type with the constants of the branch-free exp and sincos: one number
/// (f64, f32: the mask of a comparison is a `bool`) or a SIMD vector of them (`super::wide`:
/// the mask is a vector, and every function over `Real` handles all its lanes at once).
pub(crate) trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Send
    + Sync
    + core::fmt::Debug
    + 'static
{
    /// The result of a comparison, per lane.
    type Mask: Copy
        + BitAnd<Output = Self::Mask>
        + BitOr<Output = Self::Mask>
        + BitXor<Output = Self::Mask>
        + Not<Output = Self::Mask>;
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// The smallest positive normal number.
    const MIN_POSITIVE: Self;
    /// The largest finite value.
    const MAX: Self;
    /// exp(x) is evaluated as exp(max(x, EXP_MIN)); chosen so that e^{2x} stays a normal number
    /// (denormals cost microcode assists) while being far below any visible effect.
    const EXP_MIN: Self;
    /// 1.5 · 2^(mantissa bits): adding it rounds to an integer held in the low mantissa bits.
    const ROUND_MAGIC: Self;
    /// Degree of the Taylor polynomial of e^r on |r| ≤ ln2/2.
    const EXP_DEGREE: usize;
    /// Number of terms of the Taylor series of sin r / r in r² on |r| ≤ π/4.
    const SIN_TERMS: usize;
    /// Number of terms of the Taylor series of cos r in r² on |r| ≤ π/4.
    const COS_TERMS: usize;
    /// ln 2 split so that n · LN2_HI is exact for every n the clamped exp can produce.
    const LN2_HI: Self;
    /// ln 2 − LN2_HI.
    const LN2_LO: Self;
    /// π/2 split in three (Cody–Waite): k · PIO2_1 and k · PIO2_2 are exact for |k| < 2^23 (f64)
    /// or 2^12 (f32).
    const PIO2_1: Self;
    /// Second part of π/2.
    const PIO2_2: Self;
    /// Third part of π/2.
    const PIO2_3: Self;
    /// Phases |Re β| above this go to the scalar path (the reduction above stays exact below it).
    const PHASE_LIMIT: Self;
    /// Below this |β| a layer is thin and carried by its characteristic matrix (the exact path):
    /// `step::THIN_BETA` in both (f32's Eqs. 3–4 lose more digits of 1 + r G across a high
    /// contrast: a 2.3e-4-phase layer of n = 3950 gave R_s off by 3.7e-3 when f64's threshold was
    /// still 1e-4; f64's lost up to 7.8e-12 just above it, `step::THIN_BETA`).
    const THIN_BETA: Self;
    /// Whether q² is formed as (ñ − s)(ñ + s) (else as ε − s²).
    const PRODUCT_FORM_Q: bool;

    /// From an f64 (rounded).
    fn of(x: f64) -> Self;
    /// Correctly rounded square root.
    fn sqrt(self) -> Self;
    /// |x|.
    fn abs(self) -> Self;
    /// self · b + c with one rounding.
    fn fused(self, b: Self, c: Self) -> Self;
    /// 2^n for t = n + ROUND_MAGIC (n in the exponent range).
    fn pow2_of_rounded(t: Self) -> Self;
    /// Bits 0 and 1 of the integer n held in t = n + ROUND_MAGIC (n mod 4), as masks.
    fn quadrant_of_rounded(t: Self) -> (Self::Mask, Self::Mask);
    /// Whether the value is finite.
    fn finite(self) -> Self::Mask;
    /// self < o (false where either is NaN).
    fn is_lt(self, o: Self) -> Self::Mask;
    /// self ≤ o.
    fn is_le(self, o: Self) -> Self::Mask;
    /// self > o.
    fn is_gt(self, o: Self) -> Self::Mask;
    /// self ≥ o.
    fn is_ge(self, o: Self) -> Self::Mask;
    /// self = o.
    fn is_eq(self, o: Self) -> Self::Mask;
    /// a where `m`, else b.
    fn pick(m: Self::Mask, a: Self, b: Self) -> Self;
    /// self where self > b, else b (b where self is NaN).
    fn max_of(self, b: Self) -> Self {
        Self::pick(self.is_gt(b), self, b)
    }
    /// 2^−e for a non-negative value in [2^e, 2^(e+1)), built in the exponent bits (so scaling by
    /// it is exact). Zero and subnormals give 2^bias; infinities and NaN a meaningless factor
    /// (callers flag such lanes by their non-finite results).
    fn recip_pow2(self) -> Self;
}

/// The methods of [`Real`] for a primitive float `$t` with exponent bias `$bias` and `$shift`
/// mantissa bits.
macro_rules! real_methods {
    ($t:ty, $bias:expr, $shift:expr) => {
        #[inline(always)]
        fn of(x: f64) -> Self {
            x as $t
        }
        #[cfg(feature = "std")]
        #[inline(always)]
        fn sqrt(self) -> Self {
            <$t>::sqrt(self)
        }
        #[cfg(not(feature = "std"))]
        #[inline(always)]
        fn sqrt(self) -> Self {
            crate::float::Sqrt::sqrt(self)
        }
        #[inline(always)]
        fn abs(self) -> Self {
            <$t>::abs(self)
        }
        #[inline(always)]
        fn fused(self, b: Self, c: Self) -> Self {
            <$t>::mul_add(self, b, c)
        }
        #[inline(always)]
        fn pow2_of_rounded(t: Self) -> Self {
            let n = t.to_bits().wrapping_sub(Self::ROUND_MAGIC.to_bits());
            <$t>::from_bits(n.wrapping_add($bias) << $shift)
        }
        #[inline(always)]
        fn quadrant_of_rounded(t: Self) -> (bool, bool) {
            let bits = t.to_bits();
            (bits & 1 != 0, bits & 2 != 0)
        }
        #[inline(always)]
        fn finite(self) -> bool {
            self.is_finite()
        }
        #[inline(always)]
        fn is_lt(self, o: Self) -> bool {
            self < o
        }
        #[inline(always)]
        fn is_le(self, o: Self) -> bool {
            self <= o
        }
        #[inline(always)]
        fn is_gt(self, o: Self) -> bool {
            self > o
        }
        #[inline(always)]
        fn is_ge(self, o: Self) -> bool {
            self >= o
        }
        #[inline(always)]
        fn is_eq(self, o: Self) -> bool {
            self == o
        }
        #[inline(always)]
        fn pick(m: bool, a: Self, b: Self) -> Self {
            if m { a } else { b }
        }
        #[inline(always)]
        fn recip_pow2(self) -> Self {
            let e = (self.to_bits() >> $shift) & (2 * $bias + 1);
            <$t>::from_bits(e.wrapping_neg().wrapping_add(2 * $bias) << $shift)
        }
    };
}

impl Real for f64 {
    type Mask = bool;
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const MIN_POSITIVE: Self = f64::MIN_POSITIVE;
    const MAX: Self = f64::MAX;
    const EXP_MIN: Self = -300.0;
    const ROUND_MAGIC: Self = 6755399441055744.0; // 1.5 · 2^52
    const EXP_DEGREE: usize = 13; // remainder < 0.347^14/14! ≈ 4e-18
    const SIN_TERMS: usize = 8; // up to r^15; remainder < (π/4)^17/17! ≈ 5e-17
    const COS_TERMS: usize = 9; // up to r^16; remainder < (π/4)^18/18! ≈ 2e-18
    const LN2_HI: Self = 0.6931471806019545; // 32 significant bits
    const LN2_LO: Self = -4.2009150726810846e-11;
    const PIO2_1: Self = 1.5707963276654482; // 30 significant bits
    const PIO2_2: Self = -8.705515692000731e-10; // 30 significant bits
    const PIO2_3: Self = -3.50343439808993e-19;
    const PHASE_LIMIT: Self = 1.0e6;
    const THIN_BETA: Self = crate::step::THIN_BETA;
    const PRODUCT_FORM_Q: bool = true;

    real_methods!(f64, 1023, 52);
}

// The split constants are exact f32 values, written with the digits that show it.
#[allow(clippy::excessive_precision)]
impl Real for f32 {
    type Mask = bool;
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const MIN_POSITIVE: Self = f32::MIN_POSITIVE;
    const MAX: Self = f32::MAX;
    const EXP_MIN: Self = -40.0;
    const ROUND_MAGIC: Self = 12582912.0; // 1.5 · 2^23
    const EXP_DEGREE: usize = 7; // remainder < 0.347^8/8! ≈ 5e-9
    const SIN_TERMS: usize = 5; // up to r^9; remainder < (π/4)^11/11! ≈ 2e-9
    const COS_TERMS: usize = 6; // up to r^10; remainder < (π/4)^12/12! ≈ 1e-10
    const LN2_HI: Self = 0.693145751953125; // 16 significant bits
    const LN2_LO: Self = 1.428606765330187e-6;
    const PIO2_1: Self = 1.57080078125; // 12 significant bits
    const PIO2_2: Self = -4.453584551811218e-6; // 12 significant bits
    const PIO2_3: Self = -8.705515752716053e-10;
    const PHASE_LIMIT: Self = 6000.0;
    const THIN_BETA: Self = crate::step::THIN_BETA as f32;
    const PRODUCT_FORM_Q: bool = false;

    real_methods!(f32, 127, 23);
}

/// a · b + c, fused when `FMA`.
#[inline(always)]
pub(crate) fn mad<F: Real, const FMA: bool>(a: F, b: F, c: F) -> F {
    if FMA { a.fused(b, c) } else { a * b + c }
}

/// A scalar lane (f64 or f32): comparisons give a `bool`, and the lane loops of the kernel and
/// the coating index it per lane.
pub(crate) trait Scalar: Real<Mask = bool> + PartialOrd {
    /// To an f64 (exact).
    fn to_f64(self) -> f64;
}
impl Scalar for f64 {
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
}
impl Scalar for f32 {
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
}

/// Branch-free select (a blend in a vector lane, or inside a vectorised scalar lane loop).
#[inline(always)]
pub(crate) fn select<F: Real>(m: F::Mask, a: F, b: F) -> F {
    F::pick(m, a, b)
}

/// max(a, b) for non-NaN b.
#[inline(always)]
pub(crate) fn max<F: Real>(a: F, b: F) -> F {
    a.max_of(b)
}

/// A complex number of one lane.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Cx<F> {
    pub re: F,
    pub im: F,
}

impl<F: Real> Cx<F> {
    #[inline(always)]
    pub fn new(re: F, im: F) -> Self {
        Self { re, im }
    }
    #[inline(always)]
    pub fn add(self, o: Self) -> Self {
        Self::new(self.re + o.re, self.im + o.im)
    }
    #[inline(always)]
    pub fn sub(self, o: Self) -> Self {
        Self::new(self.re - o.re, self.im - o.im)
    }
    /// self · o.
    #[inline(always)]
    pub fn mul<const FMA: bool>(self, o: Self) -> Self {
        Self::new(
            mad::<F, FMA>(self.re, o.re, -(self.im * o.im)),
            mad::<F, FMA>(self.re, o.im, self.im * o.re),
        )
    }
    /// self · conj(o).
    #[inline(always)]
    pub fn mul_conj<const FMA: bool>(self, o: Self) -> Self {
        Self::new(
            mad::<F, FMA>(self.re, o.re, self.im * o.im),
            mad::<F, FMA>(self.im, o.re, -(self.re * o.im)),
        )
    }
    /// a + self · b (without FMA as (self · b) + a, the rounding order of num-complex).
    #[inline(always)]
    pub fn mul_add<const FMA: bool>(self, b: Self, a: Self) -> Self {
        if FMA {
            Self::new(
                mad::<F, FMA>(self.re, b.re, mad::<F, FMA>(-self.im, b.im, a.re)),
                mad::<F, FMA>(self.re, b.im, mad::<F, FMA>(self.im, b.re, a.im)),
            )
        } else {
            self.mul::<FMA>(b).add(a)
        }
    }
    /// self · k for a real k.
    #[inline(always)]
    pub fn scale(self, k: F) -> Self {
        Self::new(self.re * k, self.im * k)
    }
    /// |self|².
    #[inline(always)]
    pub fn norm_sqr<const FMA: bool>(self) -> F {
        mad::<F, FMA>(self.re, self.re, self.im * self.im)
    }
    /// The complex conjugate.
    #[inline(always)]
    pub fn conj(self) -> Self {
        Self::new(self.re, -self.im)
    }
    /// A real number.
    #[inline(always)]
    pub fn real(re: F) -> Self {
        Self::new(re, F::ZERO)
    }
}

impl<F: Scalar> Cx<F> {
    /// This value in another precision (rounded).
    #[inline(always)]
    pub fn cast<G: Real>(self) -> Cx<G> {
        Cx::new(G::of(self.re.to_f64()), G::of(self.im.to_f64()))
    }
}

impl<F: PartialEq> PartialEq for Cx<F> {
    fn eq(&self, o: &Self) -> bool {
        self.re == o.re && self.im == o.im
    }
}

impl From<num_complex::Complex64> for Cx<f64> {
    #[inline(always)]
    fn from(z: num_complex::Complex64) -> Self {
        Cx::new(z.re, z.im)
    }
}

impl From<Cx<f64>> for num_complex::Complex64 {
    #[inline(always)]
    fn from(z: Cx<f64>) -> Self {
        num_complex::Complex64::new(z.re, z.im)
    }
}

/// √(x + iy) on the crate's branch (Im ≥ 0, and Re ≥ 0 when Im = 0), without branches.
///
/// With m = |z| and t = √((m + |x|)/2), the root is (t, |y|/2t) for x ≥ 0 and (|y|/2t, t) for
/// x < 0, up to the signs: the principal root has the sign of y in its imaginary part, so the
/// branch Im ≥ 0 is the principal root for y ≥ 0 and its negative for y < 0; both cases give
/// Im = the non-negative value above and Re with the sign of y. `z = 0` gives 0 (the divisor t is
/// floored at the smallest normal number so the division never sees 0). Also returns m = |z|.
#[inline(always)]
pub(crate) fn sqrt_branch<F: Real, const FMA: bool>(x: F, y: F) -> (Cx<F>, F) {
    let half = F::of(0.5);
    let m = mad::<F, FMA>(x, x, y * y).sqrt();
    let t = (half * (m + x.abs())).sqrt();
    let b = half * y.abs() / max(t, F::MIN_POSITIVE);
    let x_pos = x.is_ge(F::ZERO);
    let re_mag = select(x_pos, t, b);
    let im = select(x_pos, b, t);
    let re = select(y.is_lt(F::ZERO), -re_mag, re_mag);
    (Cx::new(re, im), m)
}

/// √z on the crate's branch (Im ≥ 0, and Re ≥ 0 when Im = 0) for the exact path: from the real
/// and imaginary parts (no polar form) with the stable half-angle formulas — the larger of
/// √((|z| ± x)/2) by a square root, the other by a division — and `hypot` where x² + y² would
/// underflow or overflow.
///
/// # Edge cases
/// `z = 0` gives 0; a negative real `z` gives `i√|z|`; a tiny negative imaginary part produced by
/// rounding is put on the branch by negating the root.
#[inline]
pub(crate) fn sqrt_branch_exact(z: Cx<f64>) -> Cx<f64> {
    let (x, y) = (z.re, z.im);
    let m = (x * x + y * y).sqrt();
    if !(m > 1e-300 && m < 1e300) {
        // Scaled by 2^{2k} (exact) into the normal range and back by 2^{−k}: with |z| subnormal
        // the halvings below would round to 0 and give 0/0 (√(5e-324 i) was NaN).
        let m = x.hypot(y);
        if m == 0.0 {
            return Cx::new(0.0, 0.0);
        }
        if m.is_finite() {
            let k = -(m.log2() * 0.5).round();
            let (up, down) = (k.exp2(), (-k).exp2());
            let w = sqrt_branch_exact(Cx::new(x * up * up, y * up * up));
            return Cx::new(w.re * down, w.im * down);
        }
    }
    let w = if x >= 0.0 {
        let a = (0.5 * (m + x)).sqrt();
        Cx::new(a, 0.5 * y / a)
    } else {
        let b = (0.5 * (m - x)).sqrt().copysign(y);
        Cx::new(0.5 * y / b, b)
    };
    if w.im < 0.0 || (w.im == 0.0 && w.re < 0.0) {
        Cx::new(-w.re, -w.im)
    } else {
        w
    }
}

/// e^x for x ≤ 0 (clamped below at `EXP_MIN`): n = round(x / ln 2), r = x − n ln 2 in two parts,
/// e^r by its Taylor polynomial, times 2^n built in the exponent bits.
#[inline(always)]
pub(crate) fn exp_nonpositive<F: Real, const FMA: bool>(x: F) -> F {
    let x = max(x, F::EXP_MIN);
    let t = mad::<F, FMA>(x, F::of(core::f64::consts::LOG2_E), F::ROUND_MAGIC);
    let n = t - F::ROUND_MAGIC;
    let r = mad::<F, FMA>(-n, F::LN2_HI, x);
    let r = mad::<F, FMA>(-n, F::LN2_LO, r);
    let mut p = F::of(INV_FACT[F::EXP_DEGREE]);
    let mut k = F::EXP_DEGREE;
    while k > 0 {
        k -= 1;
        p = mad::<F, FMA>(p, r, F::of(INV_FACT[k]));
    }
    p * F::pow2_of_rounded(t)
}

/// (sin x, cos x) for |x| ≤ `PHASE_LIMIT`: k = round(2x/π), r = x − kπ/2 in three exact-product
/// steps (Cody–Waite), Taylor polynomials on |r| ≤ π/4, and the quadrant k mod 4 applied by
/// selects. Outside the limit the result is finite but inaccurate (callers mask those lanes).
#[inline(always)]
pub(crate) fn sin_cos<F: Real, const FMA: bool>(x: F) -> (F, F) {
    let t = mad::<F, FMA>(x, F::of(core::f64::consts::FRAC_2_PI), F::ROUND_MAGIC);
    let k = t - F::ROUND_MAGIC;
    let r = mad::<F, FMA>(-k, F::PIO2_1, x);
    let r = mad::<F, FMA>(-k, F::PIO2_2, r);
    let r = mad::<F, FMA>(-k, F::PIO2_3, r);
    let r2 = r * r;
    let coef = |i: usize, odd: usize| {
        let c = INV_FACT[2 * i + odd];
        F::of(if i.is_multiple_of(2) { c } else { -c })
    };
    let mut ps = coef(F::SIN_TERMS - 1, 1);
    let mut i = F::SIN_TERMS - 1;
    while i > 0 {
        i -= 1;
        ps = mad::<F, FMA>(ps, r2, coef(i, 1));
    }
    let sin_r = ps * r;
    let mut pc = coef(F::COS_TERMS - 1, 0);
    let mut i = F::COS_TERMS - 1;
    while i > 0 {
        i -= 1;
        pc = mad::<F, FMA>(pc, r2, coef(i, 0));
    }
    let cos_r = pc;
    // n mod 4 = 2·b1 + b0: sin and cos swap for odd n; sin is negated for n mod 4 ∈ {2, 3},
    // cos for n mod 4 ∈ {1, 2}.
    let (b0, b1) = F::quadrant_of_rounded(t);
    let swap = b0;
    let sin_neg = b1;
    let cos_neg = b0 ^ b1;
    let s = select(swap, cos_r, sin_r);
    let c = select(swap, sin_r, cos_r);
    (select(sin_neg, -s, s), select(cos_neg, -c, c))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps64(a: f64, b: f64) -> f64 {
        ((a - b) / f64::EPSILON / b.abs().max(f64::MIN_POSITIVE)).abs()
    }

    #[test]
    fn exp_matches_std_within_a_few_ulp_f64() {
        let mut worst = 0.0f64;
        let mut x = -299.0;
        while x <= 0.0 {
            let e = exp_nonpositive::<f64, true>(x);
            worst = worst.max(ulps64(e, x.exp()));
            let e = exp_nonpositive::<f64, false>(x);
            worst = worst.max(ulps64(e, x.exp()));
            x += 0.00731;
        }
        assert!(worst < 4.0, "exp error {worst} ulp");
    }

    #[test]
    fn sin_cos_absolute_error_is_ulp_sized_over_the_phase_range_f64() {
        let mut worst = 0.0f64;
        let mut x = -1000.0;
        while x < 1.0e6 {
            for fma in [true, false] {
                let (s, c) = if fma {
                    sin_cos::<f64, true>(x)
                } else {
                    sin_cos::<f64, false>(x)
                };
                worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
            }
            x = if x < 100.0 {
                x + 0.0137
            } else {
                x * 1.0007 + 0.31
            };
        }
        assert!(worst < 4.0 * f64::EPSILON, "sincos absolute error {worst}");
    }

    #[test]
    fn f32_exp_and_sin_cos_are_accurate_to_f32_rounding() {
        let mut worst_exp = 0.0f64;
        let mut worst_sc = 0.0f64;
        let mut x = -39.9f64;
        while x <= 0.0 {
            let e = exp_nonpositive::<f32, true>(x as f32) as f64;
            let want = (x as f32 as f64).exp();
            worst_exp = worst_exp.max(((e - want) / want).abs());
            x += 0.0013;
        }
        let mut x = -50.0f64;
        while x < 6000.0 {
            let xf = x as f32;
            let (s, c) = sin_cos::<f32, true>(xf);
            let xd = xf as f64;
            worst_sc = worst_sc
                .max((s as f64 - xd.sin()).abs())
                .max((c as f64 - xd.cos()).abs());
            x += 0.0711;
        }
        assert!(worst_exp < 4.0 * f32::EPSILON as f64, "f32 exp {worst_exp}");
        assert!(
            worst_sc < 4.0 * f32::EPSILON as f64,
            "f32 sincos {worst_sc}"
        );
    }

    #[test]
    fn sqrt_branch_agrees_with_the_scalar_branch() {
        let vals = [-3.0, -1.0, -1e-3, -0.0, 0.0, 1e-3, 0.5, 2.0, 10.9];
        for &x in &vals {
            for &y in &vals {
                let (w, _) = sqrt_branch::<f64, true>(x, y);
                let want = sqrt_branch_exact(Cx::new(x, y));
                let size = want.norm_sqr::<false>().sqrt().max(1e-300);
                assert!(
                    (w.re - want.re).abs() <= 2e-16 * size
                        && (w.im - want.im).abs() <= 2e-16 * size,
                    "sqrt({x}, {y}): {w:?} vs {want:?}"
                );
            }
        }
    }
}
