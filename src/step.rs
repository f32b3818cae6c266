//! The one step of the composite recurrence (paper, Eqs. 1–4): the normal wave number q_j of a
//! medium, the crossing of one boundary with the Fresnel coefficients folded in, the phase of one
//! layer, and the energies of Eqs. 5–6 — written once, generic over what a lane is.
//!
//! H. Hirayama, K. Kaneda, H. Yamashita, Y. Monden, *An Accurate Illumination Model for Objects
//! Coated with Multilayer Films*, Eurographics 2000, Sec. 3.
//!
//! Every evaluator of the crate is a loop around these functions, never a copy of them: the
//! scalar reference path ([`crate::SampledStack`]), the batch kernel (lanes over angles,
//! [`crate::kernel`]), the rough composites γs and γd ([`crate::rough`]) and Fresnel's single
//! interface (the `fresnel` module). A *lane* is one real type ([`Real`]: f64 or f32) with the
//! arithmetic of an [`Arith`]: [`Exact`] (f64, std's exp and sincos, a guarded division — the
//! reference path) or [`Fast`] (branch-free polynomials and one shared reciprocal, so that a loop
//! over a fixed number of lanes vectorises; a lane it cannot do exactly is reported, and the
//! caller recomputes it with [`Exact`]).
//!
//! # Edge-case policies (each named once, here)
//! - **cos θ₀** is clamped to [0, 1], NaN counting as 0 (grazing): [`clamp_cos`].
//! - **q of a medium** is √((ñ − a)(ñ + a) + b) with a = s, b = 0 up to 45° and a = n₀, b = q₀²
//!   beyond ([`Incidence`]); a medium of the ambient's index has q = q₀ exactly
//!   ([`wave_number`]).
//! - **Zero-thickness layers** are absent ([`Absent`], [`media`]), except medium N of a rough
//!   substrate, whose index the He–Torrance interface needs.
//! - **A boundary whose denominator vanishes** (both media at q = 0, or |D|² underflowing near
//!   grazing) is absent: Γ = G, τ = T ([`cross`], exact path).
//! - **The singular or thin layer** (|q_j| < 0.1 |ñ_j| and Im β_j < 20, or |β_j| < 1e-4,
//!   [`is_singular`]): the smooth paths carry a run of such layers by their characteristic matrix
//!   ([`crate::recurrence`]), and so does the rough specular composite (the same recurrence with
//!   its seed, `recurrence::run_exact_seeded`); the rough diffuse composite, whose product
//!   multiplies per-boundary factors that are 0·∞ at q = 0, moves the Snell invariant off a real
//!   layer's critical point instead ([`nudge_off_critical`]).
//! - **A SIMD lane goes to the exact path** when a layer is singular there, a phase exceeds the
//!   argument reduction's range ([`Real::PHASE_LIMIT`]), the incidence is grazing (q₀ = 0) or the
//!   result is not finite ([`Fast`] lanes only).
//! - **cos θ in the last medium** above the substrate: [`cos_in_medium`].

pub(crate) mod lane;
#[cfg(all(target_arch = "x86_64", feature = "std"))]
pub(crate) mod wide;

#[cfg(not(feature = "std"))]
use crate::float::FloatFuncs;
use crate::prelude::*;
use core::marker::PhantomData;

use num_complex::Complex64;

pub(crate) use lane::{Cx, Real, Scalar};
use lane::{exp_nonpositive, mad, select, sin_cos};

use crate::Polarized;

/// The arithmetic of a lane: the primitives that differ between the exact reference path and the
/// vectorised one. Everything else in this module is shared.
pub(crate) trait Arith: Copy {
    /// The real type of a lane.
    type F: Real;
    /// Whether multiply-adds are fused.
    const FMA: bool;
    /// The exact path: a boundary whose denominator is zero is taken as absent, and a medium of
    /// the ambient's index gets q = q₀ even where q₀² underflows. (On the fast path the first
    /// makes the lane non-finite and the second is flagged by [`fast_lane_is_exact`]; the caller
    /// recomputes such lanes exactly.)
    const GUARD: bool;
    /// √z on the crate's branch (Im ≥ 0, Re ≥ 0 when Im = 0), and |z|.
    fn sqrt_branch(z: Cx<Self::F>) -> (Cx<Self::F>, Self::F);
    /// e^{iβ} for Im β ≥ 0.
    fn exp_i(beta: Cx<Self::F>) -> Cx<Self::F>;
    /// e^{ix} for a real x.
    fn cis(x: Self::F) -> Cx<Self::F>;
    /// (1/D_s, 1/D_p) = (conj(D_s)/|D_s|², conj(D_p)/|D_p|²), given |D_s|² and |D_p|².
    fn reciprocals(
        den: Polarized<Cx<Self::F>>,
        dd_s: Self::F,
        dd_p: Self::F,
    ) -> Polarized<Cx<Self::F>>;

    /// a · b + c, fused when [`Arith::FMA`].
    #[inline(always)]
    fn mad(a: Self::F, b: Self::F, c: Self::F) -> Self::F {
        if Self::FMA {
            mad::<Self::F, true>(a, b, c)
        } else {
            mad::<Self::F, false>(a, b, c)
        }
    }
    /// x · y.
    #[inline(always)]
    fn mul(x: Cx<Self::F>, y: Cx<Self::F>) -> Cx<Self::F> {
        if Self::FMA {
            x.mul::<true>(y)
        } else {
            x.mul::<false>(y)
        }
    }
    /// x · conj(y).
    #[inline(always)]
    fn mul_conj(x: Cx<Self::F>, y: Cx<Self::F>) -> Cx<Self::F> {
        if Self::FMA {
            x.mul_conj::<true>(y)
        } else {
            x.mul_conj::<false>(y)
        }
    }
    /// a + x · b (the rounding order of num-complex without FMA).
    #[inline(always)]
    fn mul_add(x: Cx<Self::F>, b: Cx<Self::F>, a: Cx<Self::F>) -> Cx<Self::F> {
        if Self::FMA {
            x.mul_add::<true>(b, a)
        } else {
            x.mul_add::<false>(b, a)
        }
    }
    /// |x|².
    #[inline(always)]
    fn norm_sqr(x: Cx<Self::F>) -> Self::F {
        if Self::FMA {
            x.norm_sqr::<true>()
        } else {
            x.norm_sqr::<false>()
        }
    }
}

/// The reference arithmetic: f64, std's exp and sincos (any phase), a square root that neither
/// underflows nor overflows, one division per polarization.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Exact;

impl Arith for Exact {
    type F = f64;
    const FMA: bool = false;
    const GUARD: bool = true;
    #[inline]
    fn sqrt_branch(z: Cx<f64>) -> (Cx<f64>, f64) {
        let q = lane::sqrt_branch_exact(z);
        (q, q.norm_sqr::<false>())
    }
    #[inline]
    fn exp_i(beta: Cx<f64>) -> Cx<f64> {
        let mag = (-beta.im).exp();
        let (sin, cos) = beta.re.sin_cos();
        Cx::new(mag * cos, mag * sin)
    }
    #[inline]
    fn cis(x: f64) -> Cx<f64> {
        let (sin, cos) = x.sin_cos();
        Cx::new(cos, sin)
    }
    #[inline]
    fn reciprocals(den: Polarized<Cx<f64>>, dd_s: f64, dd_p: f64) -> Polarized<Cx<f64>> {
        // Divisions, as num-complex's `inv` rounds.
        let inv = |d: Cx<f64>, dd: f64| Cx::new(d.re / dd, -d.im / dd);
        Polarized {
            s: inv(den.s, dd_s),
            p: inv(den.p, dd_p),
        }
    }
}

/// The vectorisable arithmetic: branch-free polynomial exp and sincos (exact to ~1 ulp for
/// |Re β| ≤ [`Real::PHASE_LIMIT`]), one real reciprocal per boundary shared by s, p, γ and τ.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fast<F, const FMA: bool>(PhantomData<F>);

impl<F: Real, const FMA: bool> Arith for Fast<F, FMA> {
    type F = F;
    const FMA: bool = FMA;
    const GUARD: bool = false;
    #[inline(always)]
    fn sqrt_branch(z: Cx<F>) -> (Cx<F>, F) {
        lane::sqrt_branch::<F, FMA>(z.re, z.im)
    }
    #[inline(always)]
    fn exp_i(beta: Cx<F>) -> Cx<F> {
        let mag = exp_nonpositive::<F, FMA>(-beta.im);
        let (s, c) = sin_cos::<F, FMA>(beta.re);
        Cx::new(mag * c, mag * s)
    }
    #[inline(always)]
    fn cis(x: F) -> Cx<F> {
        let (s, c) = sin_cos::<F, FMA>(x);
        Cx::new(c, s)
    }
    #[inline(always)]
    fn reciprocals(den: Polarized<Cx<F>>, dd_s: F, dd_p: F) -> Polarized<Cx<F>> {
        let inv = F::ONE / (dd_s * dd_p);
        Polarized {
            s: den.s.conj().scale(dd_p * inv),
            p: den.p.conj().scale(dd_s * inv),
        }
    }
}

/// cos θ₀ clamped to [0, 1], NaN counting as 0 (grazing), so that no input can produce a NaN.
#[inline(always)]
pub(crate) fn clamp_cos<F: Real>(c: F) -> F {
    let c = select(c.is_ge(F::ZERO), c, F::ZERO);
    select(c.is_gt(F::ONE), F::ONE, c)
}

// Lane arrays: what a loop over a fixed number of lanes reads and writes (structure of arrays,
// so that it vectorises).

/// The incidence of every lane, structure-of-arrays.
pub(crate) struct IncidenceLanes<F, const L: usize> {
    pub q0: [F; L],
    pub s: [F; L],
    pub a: [F; L],
    pub b: [F; L],
}

impl<F: Real, const L: usize> IncidenceLanes<F, L> {
    /// All lanes at normal incidence under n₀ = 1 (a placeholder to be set).
    #[inline(always)]
    pub(crate) fn unset() -> Self {
        Self {
            q0: [F::ONE; L],
            s: [F::ZERO; L],
            a: [F::ZERO; L],
            b: [F::ZERO; L],
        }
    }
    #[inline(always)]
    pub(crate) fn set(&mut self, l: usize, inc: Incidence<F>) {
        (self.q0[l], self.s[l], self.a[l], self.b[l]) = (inc.q0, inc.s, inc.a, inc.b);
    }
    #[inline(always)]
    pub(crate) fn get(&self, l: usize) -> Incidence<F> {
        Incidence {
            q0: self.q0[l],
            s: self.s[l],
            a: self.a[l],
            b: self.b[l],
        }
    }
}

/// Lane `l` of both polarizations.
#[inline(always)]
pub(crate) fn at<F: Real, const L: usize>(p: &Polarized<Soa<F, L>>, l: usize) -> Polarized<Cx<F>> {
    Polarized {
        s: p.s.get(l),
        p: p.p.get(l),
    }
}

/// L complex numbers as two lane arrays.
#[derive(Clone, Copy)]
pub(crate) struct Soa<F, const L: usize> {
    pub re: [F; L],
    pub im: [F; L],
}

impl<F: Real, const L: usize> Soa<F, L> {
    #[inline(always)]
    pub(crate) fn new(re: [F; L], im: [F; L]) -> Self {
        Self { re, im }
    }
    #[inline(always)]
    pub(crate) fn filled(v: F) -> Self {
        Self::new([v; L], [v; L])
    }
    #[inline(always)]
    pub(crate) fn get(&self, l: usize) -> Cx<F> {
        Cx::new(self.re[l], self.im[l])
    }
    #[inline(always)]
    pub(crate) fn set(&mut self, l: usize, v: Cx<F>) {
        self.re[l] = v.re;
        self.im[l] = v.im;
    }
}

/// One direction of incidence as every medium sees it: q₀ = n₀ cos θ₀ and the form
/// q_j = √((ñ_j − a)(ñ_j + a) + b) of its normal wave numbers.
///
/// Near normal incidence (q₀ ≥ s) a = s, b = 0: the factored form of the conventions. Beyond 45°
/// (q₀ < s) a = n₀, b = q₀², using ñ_j² − s² = (ñ_j² − n₀²) + q₀². The second form does not round
/// s at all, so a medium index-matched to the ambient one stays matched up to grazing (with the
/// first, s = n₀√((1 − c)(1 + c)) rounded to f64 put glass | glass at a false critical angle near
/// grazing: R = 1 instead of 0 at cos θ₀ = 1e-9). Its rounding error, ~ε·(|ñ_j² − n₀²| + q₀²), is
/// the smaller of the two when q₀ < s.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Incidence<F> {
    /// q₀ = n₀ cos θ₀.
    pub q0: F,
    /// The Snell invariant s = n₀ sin θ₀.
    pub s: F,
    /// a of the form of q (s or n₀).
    pub a: F,
    /// b of the form of q (0 or q₀²).
    pub b: F,
}

impl<F: Real> Incidence<F> {
    /// The incidence at cos θ₀ (clamped by [`clamp_cos`]) under an ambient medium of index n₀.
    #[inline(always)]
    pub(crate) fn new(n0: F, cos_theta: F) -> Self {
        let c = clamp_cos(cos_theta);
        let sin = ((F::ONE - c) * (F::ONE + c)).sqrt();
        Self::from_invariants(n0, n0 * sin, n0 * c)
    }

    /// The incidence of Snell invariant s and q₀ (s² + q₀² = n₀²).
    #[inline(always)]
    pub(crate) fn from_invariants(n0: F, s: F, q0: F) -> Self {
        let beyond_45 = q0.is_lt(s);
        Self {
            q0,
            s,
            a: select(beyond_45, n0, s),
            b: select(beyond_45, q0 * q0, F::ZERO),
        }
    }
}

/// One medium below the ambient as the step sees it (in the lane's precision), with what the
/// boundary at its top needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Medium<F> {
    /// ñ.
    pub n: Cx<F>,
    /// ε = ñ².
    pub eps: Cx<F>,
    /// |ε| (the singular-layer test compares |q|² with 0.01 |ε|).
    pub eps_abs: F,
    /// k₀ d = 2π d/λ (0 for the substrate).
    pub k0d: F,
    /// c·ε of this medium (multiplies q of the medium above in the p admittance), with the real
    /// scale c ≈ 1/√(|ε| |ε_above|), a power of two, that cancels from r_p and keeps both products
    /// of order one.
    pub pa: Cx<F>,
    /// c·ε of the medium above (multiplies q of this medium).
    pub pb: Cx<F>,
    /// ñ is real.
    pub real: bool,
    /// ñ is real and equal to n₀: q = q₀ exactly (q₀² may underflow near grazing).
    pub ambient_index: bool,
    /// n₀²/|ε|², the p flux factor of T when this medium is the substrate ([`energies`]).
    pub flux_p: F,
    /// Whether the recurrence crosses this medium (zero-thickness layers are absent).
    pub present: bool,
}

impl Medium<f64> {
    /// A medium of index `n` and phase thickness k₀d below a medium of index `above` (present, not
    /// marked as of the ambient's index: [`media`] sets both).
    pub(crate) fn new(n: Complex64, k0d: f64, above: Complex64) -> Self {
        let eps = n * n;
        let eps_above = above * above;
        // A power of two, so that c·ε rounds nothing.
        let c = (-0.5 * (eps.norm() * eps_above.norm()).log2())
            .round()
            .exp2();
        Self {
            n: n.into(),
            eps: eps.into(),
            eps_abs: eps.norm(),
            k0d,
            pa: (eps * c).into(),
            pb: (eps_above * c).into(),
            real: n.im == 0.0,
            ambient_index: false,
            flux_p: 0.0,
            present: true,
        }
    }

    /// This medium in another precision (rounded once from f64).
    pub(crate) fn cast<F: Real>(&self) -> Medium<F> {
        Medium {
            n: self.n.cast(),
            eps: self.eps.cast(),
            eps_abs: F::of(self.eps_abs),
            k0d: F::of(self.k0d),
            pa: self.pa.cast(),
            pb: self.pb.cast(),
            real: self.real,
            ambient_index: self.ambient_index,
            flux_p: F::of(self.flux_p),
            present: self.present,
        }
    }
}

/// Which layers the recurrence leaves out (the zero-thickness policy).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Absent {
    /// Zero-thickness layers are absent (the smooth paths).
    ZeroThickness,
    /// Zero-thickness layers are absent except medium N, whose index the He–Torrance interface
    /// of a rough substrate needs.
    ZeroThicknessButMediumN,
}

/// Layers 1..N then the substrate, from (ñ, k₀d) pairs listed top-down, each with the boundary
/// data of the medium the recurrence meets above it (the nearest present one, or the ambient).
pub(crate) fn media(
    n0: f64,
    pieces: impl ExactSizeIterator<Item = (Complex64, f64)>,
    absent: Absent,
) -> Vec<Medium<f64>> {
    let infallible = pieces.map(Ok::<_, core::convert::Infallible>);
    match try_media(n0, infallible, absent) {
        Ok(media) => media,
    }
}

/// [`media`] from fallible pieces (an index looked up per medium): the first error is returned.
pub(crate) fn try_media<E>(
    n0: f64,
    pieces: impl ExactSizeIterator<Item = core::result::Result<(Complex64, f64), E>>,
    absent: Absent,
) -> core::result::Result<Vec<Medium<f64>>, E> {
    let last = pieces.len() - 1;
    let mut above = Complex64::new(n0, 0.0);
    let mut out = Vec::with_capacity(pieces.len());
    for (j, piece) in pieces.enumerate() {
        let (n, k0d) = piece?;
        let mut m = Medium::new(n, k0d, above);
        m.ambient_index = n.im == 0.0 && n.re == n0;
        m.flux_p = n0 * n0 / (m.eps_abs * m.eps_abs);
        m.present = match absent {
            Absent::ZeroThickness => j == last || k0d != 0.0,
            Absent::ZeroThicknessButMediumN => j + 1 >= last || k0d != 0.0,
        };
        if m.present {
            above = n;
        }
        out.push(m);
    }
    Ok(out)
}

/// q = ñ cos θ of a medium on the crate's branch (Im q ≥ 0, Re q ≥ 0 when Im q = 0), and |q|²;
/// a medium of the ambient's index has q = q₀.
///
/// `real` must be `m.real` (a separate argument so that a caller that knows it at compile time
/// gets one square root and no division for a transparent medium).
#[inline(always)]
pub(crate) fn wave_number<A: Arith>(
    real: bool,
    m: &Medium<A::F>,
    inc: &Incidence<A::F>,
) -> (Cx<A::F>, A::F) {
    let (a, b) = (inc.a, inc.b);
    let (q, mag) = if real {
        // ñ real: q² is real, q = √q² or i√−q².
        let x = if <A::F as Real>::PRODUCT_FORM_Q {
            (m.n.re - a) * (m.n.re + a) + b
        } else {
            A::mad(-a, a, m.eps.re) + b
        };
        let mag = x.abs();
        let t = mag.sqrt();
        let pos = x.is_ge(A::F::ZERO);
        (
            Cx::new(select(pos, t, A::F::ZERO), select(pos, A::F::ZERO, t)),
            mag,
        )
    } else {
        let z = if <A::F as Real>::PRODUCT_FORM_Q {
            let lo = Cx::new(m.n.re - a, m.n.im);
            let hi = Cx::new(m.n.re + a, m.n.im);
            let z = A::mul(lo, hi);
            Cx::new(z.re + b, z.im)
        } else {
            Cx::new(A::mad(-a, a, m.eps.re) + b, m.eps.im)
        };
        A::sqrt_branch(z)
    };
    if A::GUARD && m.ambient_index {
        // Beyond 45° the form above gives √(q₀²) = q₀ exactly unless q₀² underflows.
        return (Cx::real(inc.q0), inc.q0 * inc.q0);
    }
    (q, mag)
}

/// Whether the fast arithmetic is exact to rounding for an incidence: not grazing (q₀ > 0) and
/// q₀² a normal number, so that a medium of the ambient's index gets q = q₀ from [`wave_number`]
/// beyond 45° (and to rounding below).
#[inline(always)]
pub(crate) fn fast_lane_is_exact<F: Real>(inc: &Incidence<F>) -> F::Mask {
    (inc.q0 * inc.q0).is_ge(F::MIN_POSITIVE)
}

/// |q|² < 0.01 |ñ|²: a layer this close to its critical point counts as singular.
pub(crate) const SINGULAR_Q2: f64 = 0.01;
/// Above this Im β a singular layer is opaque enough for Eqs. 3–4 to be exact to rounding.
pub(crate) const SINGULAR_MAX_IM_BETA: f64 = 20.0;

/// Below this |β| = |q| k₀d a layer is optically thin and carried by its characteristic matrix
/// (f64 and f32 lanes alike, [`Real::THIN_BETA`]). The loss of Eqs. 3–4 grows as |β| falls:
/// five lossless layers of n = 0.0528 over a metal (0.0635 + 5.51i) at cos θ₀ = 1e-3, 780 nm, an
/// evanescent p resonance, gave R_p off the 50-digit reference by 7.8e-12 at |β| = 1.01e-4 and
/// 4e-14 at 2.4e-4 (threshold 1e-4 then), and within the inputs' spread (≤ 6e-15) through the
/// matrix at every |β| below 1e-2.
pub(crate) const THIN_BETA: f64 = 1e-2;

/// Whether a layer with |q|² = `q_mag2`, |ε| = `eps_abs`, phase thickness k₀d = `k0d` and Im β =
/// `beta_im` is carried by its characteristic matrix rather than by Eqs. 3–4: it is *singular*
/// (Eqs. 3–4 approach 0/0 there: q → 0 makes r = ∓1 at both of its boundaries and e^{2iβ} → 1) or
/// *thin* (|β| < [`THIN_BETA`]). Across a thin layer the matrix tends to the identity and keeps
/// every digit, while Eqs. 3–4 form r ≈ ±1 at both of its boundaries and lose the digits of
/// 1 + r G: by up to the boundaries' contrast (17 layers of ñ ≈ 3935 + i, 4e-236 nm each, gave
/// 5e-13 and s ≠ p at normal incidence) or near grazing (R_p off by 2.8e-13 from a 5e-6-phase layer
/// over n = 3934 at cos θ₀ = 2.6e-6, and R + T = 2 under a 1e-200 nm layer at cos θ₀ = 1e-300).
#[inline(always)]
pub(crate) fn is_singular<F: Real>(q_mag2: F, eps_abs: F, k0d: F, beta_im: F) -> F::Mask {
    let singular =
        q_mag2.is_lt(F::of(SINGULAR_Q2) * eps_abs) & beta_im.is_lt(F::of(SINGULAR_MAX_IM_BETA));
    singular | (q_mag2 * (k0d * k0d)).is_lt(F::THIN_BETA * F::THIN_BETA)
}

/// Crosses the boundary at the top of medium `lo` (normal wave number `q_lo`) up into a medium of
/// normal wave number `q_hi` (Eqs. 3–4 without the phase): from the up/down ratio G and the
/// substrate/down ratio T at the top of `lo`, Γ and τ at the bottom of the medium above.
///
/// With the admittance-like a = q_hi, b = q_lo for s and a = c ε_lo q_hi, b = c ε_hi q_lo for p
/// ([`Medium::pa`], [`Medium::pb`]), r = (a − b)/(a + b) and t = 2a/(a + b) substituted give
///
/// Γ = ((a − b) + G (a + b)) / D,   τ = 2a T / D,   D = (a + b) + G (a − b),
///
/// one complex division per polarization, done as conj(D)/|D|² ([`Arith::reciprocals`]). The p
/// transmission is t_p = 2ε_lo q_hi/(ε_lo q_hi + ε_hi q_lo), Born & Wolf's t_p times ñ_lo/ñ_hi: the
/// ratio telescopes over the stack to ñ_B/ñ₀, applied once ([`born_wolf_tau`], [`energies`]).
/// With `WITH_TAU = false` τ is not formed and `t` is returned as it came; Γ is the same
/// arithmetic either way, so an R-only evaluation equals a full one bit for bit.
///
/// # Edge cases
/// On the exact path ([`Arith::GUARD`]) a polarization whose |D|² is zero (both media at q = 0, or
/// underflow at grazing) has no boundary: Γ = G, τ = T.
#[inline(always)]
#[allow(clippy::type_complexity)]
pub(crate) fn cross<A: Arith, const WITH_TAU: bool>(
    q_hi: Cx<A::F>,
    q_lo: Cx<A::F>,
    lo: &Medium<A::F>,
    g: Polarized<Cx<A::F>>,
    t: Polarized<Cx<A::F>>,
) -> (Polarized<Cx<A::F>>, Polarized<Cx<A::F>>) {
    let a_p = A::mul(lo.pa, q_hi);
    let b_p = A::mul(lo.pb, q_lo);
    let (sum_s, dif_s) = (q_hi.add(q_lo), q_hi.sub(q_lo));
    let (sum_p, dif_p) = (a_p.add(b_p), a_p.sub(b_p));
    let num_s = A::mul_add(g.s, sum_s, dif_s);
    let den_s = A::mul_add(g.s, dif_s, sum_s);
    let num_p = A::mul_add(g.p, sum_p, dif_p);
    let den_p = A::mul_add(g.p, dif_p, sum_p);
    let dd_s = A::norm_sqr(den_s);
    let dd_p = A::norm_sqr(den_p);
    let w = A::reciprocals(Polarized { s: den_s, p: den_p }, dd_s, dd_p);
    let (ws, wp) = (w.s, w.p);
    let mut gamma = Polarized {
        s: A::mul(num_s, ws),
        p: A::mul(num_p, wp),
    };
    let mut tau = if WITH_TAU {
        let two = A::F::of(2.0);
        Polarized {
            s: A::mul(A::mul(q_hi, t.s), ws.scale(two)),
            p: A::mul(A::mul(a_p, t.p), wp.scale(two)),
        }
    } else {
        t
    };
    if A::GUARD {
        let pick =
            |m, a: Cx<A::F>, b: Cx<A::F>| Cx::new(select(m, a.re, b.re), select(m, a.im, b.im));
        let (absent_s, absent_p) = (dd_s.is_eq(A::F::ZERO), dd_p.is_eq(A::F::ZERO));
        (gamma.s, tau.s) = (pick(absent_s, g.s, gamma.s), pick(absent_s, t.s, tau.s));
        (gamma.p, tau.p) = (pick(absent_p, g.p, gamma.p), pick(absent_p, t.p, tau.p));
    }
    (gamma, tau)
}

/// The Fresnel coefficients r and t of the boundary at the top of medium `lo` for light from the
/// medium above ([`cross`] with G = 0, T = 1; t_p in the step's normalization, Born & Wolf's times
/// ñ_lo/ñ_hi).
#[inline(always)]
#[allow(clippy::type_complexity)]
pub(crate) fn fresnel<A: Arith>(
    q_hi: Cx<A::F>,
    q_lo: Cx<A::F>,
    lo: &Medium<A::F>,
) -> (Polarized<Cx<A::F>>, Polarized<Cx<A::F>>) {
    let zero = Polarized::both(Cx::new(A::F::ZERO, A::F::ZERO));
    let one = Polarized::both(Cx::new(A::F::ONE, A::F::ZERO));
    cross::<A, true>(q_hi, q_lo, lo, zero, one)
}

/// The phase factors of one pass through a layer of phase β = q k₀d: e^{iβ} (one way, for τ in
/// Eq. 4) and e^{2iβ} = (e^{iβ})² (there and back, for γ in Eq. 3). With `lossy = false` the
/// caller knows Im β = 0 (a transparent layer below its critical angle): a pure rotation.
#[inline(always)]
pub(crate) fn phase<A: Arith>(lossy: bool, beta: Cx<A::F>) -> (Cx<A::F>, Cx<A::F>) {
    let e1 = if lossy {
        A::exp_i(beta)
    } else {
        A::cis(beta.re)
    };
    (e1, A::mul(e1, e1))
}

/// Carries Γ and τ at the bottom of a layer to its top: G = Γ e^{2iβ}, T = τ e^{iβ} (the phase of
/// Eqs. 3–4). With `WITH_TAU = false`, `tau` is returned unchanged.
#[inline(always)]
#[allow(clippy::type_complexity)]
pub(crate) fn propagate<A: Arith, const WITH_TAU: bool>(
    gamma: Polarized<Cx<A::F>>,
    tau: Polarized<Cx<A::F>>,
    (e1, e2): (Cx<A::F>, Cx<A::F>),
) -> (Polarized<Cx<A::F>>, Polarized<Cx<A::F>>) {
    let g = Polarized {
        s: A::mul(gamma.s, e2),
        p: A::mul(gamma.p, e2),
    };
    let t = if WITH_TAU {
        Polarized {
            s: A::mul(tau.s, e1),
            p: A::mul(tau.p, e1),
        }
    } else {
        tau
    };
    (g, t)
}

/// Born & Wolf's τ_p from the recurrence's (see [`cross`]): τ_p · ñ₀/ñ_B.
#[inline]
pub(crate) fn born_wolf_tau(tau_p: Complex64, n0: f64, substrate: Complex64) -> Complex64 {
    tau_p * n0 / substrate
}

/// Reflectance and transmittance per polarization from the composite amplitudes (Eqs. 5–6):
/// R = |γ|², T_s = Re q_B/q₀ |τ_s|², T_p = Re(q_B ε̄_B) n₀²/(q₀ |ε_B|²) |τ_p|² (the telescoped
/// ñ₀/ñ_B of [`cross`]'s τ_p included), each clamped to [0, 1]; T = 0 at grazing (q₀ = 0), except
/// on the exact path into a substrate of the ambient's index, whose flux factors are 1 (q_B = q₀
/// identically: an all-ambient stack at cos θ₀ = 0 gives R = 0, T = 1, its limit). With
/// `WITH_TAU = false` T is 0.
#[inline(always)]
pub(crate) fn energies<A: Arith, const WITH_TAU: bool>(
    gamma: Polarized<Cx<A::F>>,
    tau: Polarized<Cx<A::F>>,
    q_sub: Cx<A::F>,
    sub: &Medium<A::F>,
    q0: A::F,
) -> (Polarized<A::F>, Polarized<A::F>) {
    let zero = A::F::ZERO;
    let clamp01 = |x: A::F| {
        let x = select(x.is_gt(zero), x, zero);
        select(x.is_gt(A::F::ONE), A::F::ONE, x)
    };
    let r = Polarized {
        s: clamp01(A::norm_sqr(gamma.s)),
        p: clamp01(A::norm_sqr(gamma.p)),
    };
    if !WITH_TAU {
        return (r, Polarized::both(zero));
    }
    let pos = q0.is_gt(zero);
    let inv_q0 = select(pos, A::F::ONE / select(pos, q0, A::F::ONE), zero);
    let (fs, fp) = if A::GUARD && sub.ambient_index {
        // q_B = q₀ identically: both flux factors are 1, also in the limit q₀ → 0.
        (A::F::ONE, A::F::ONE)
    } else {
        (
            lane::max(q_sub.re, zero) * inv_q0,
            lane::max(A::mul_conj(q_sub, sub.eps).re, zero) * sub.flux_p * inv_q0,
        )
    };
    let t = Polarized {
        s: clamp01(fs * A::norm_sqr(tau.s)),
        p: clamp01(fp * A::norm_sqr(tau.p)),
    };
    (r, t)
}

/// (cos θ, sin θ) of a direction in a transparent medium of real index `n` from its q there and
/// the Snell invariant s, or `None` if the wave is evanescent there (Im q > 0).
#[inline]
pub(crate) fn cos_in_medium(q: Cx<f64>, s: f64, n: f64) -> Option<(f64, f64)> {
    if q.im > 0.0 {
        None
    } else {
        Some(((q.re / n).min(1.0), (s / n).min(1.0)))
    }
}

/// Half-width, in units of n_j, of the window around a real layer's critical point where the rough
/// composites move the Snell invariant (see the module docs).
pub(crate) const ROUGH_CRITICAL_WINDOW: f64 = 1e-5;

/// The rough composites' singular-layer policy: if a real layer j (`pieces`, top-down, each with
/// the index of the medium above it) that differs from the medium above has |q_j|² within
/// (1e-5 n_j)² of 0, the invariant moves to s = n_j √(1 ∓ 1e-10) (the side it was on), when that
/// is still a real direction in the ambient medium. Returns the (possibly moved) incidence.
pub(crate) fn nudge_off_critical(
    n0: f64,
    inc: Incidence<f64>,
    layers: impl Iterator<Item = (Complex64, Complex64)>,
) -> Incidence<f64> {
    let w2 = ROUGH_CRITICAL_WINDOW * ROUGH_CRITICAL_WINDOW;
    for (n, upper) in layers {
        if n.im != 0.0 || n == upper {
            continue;
        }
        let nj = n.re;
        let q2 = (nj - inc.s) * (nj + inc.s);
        if q2.abs() < w2 * nj * nj {
            let s = if q2 >= 0.0 {
                nj * (1.0 - w2).sqrt()
            } else {
                nj * (1.0 + w2).sqrt()
            };
            if s <= n0 {
                return Incidence::from_invariants(n0, s, ((n0 - s) * (n0 + s)).sqrt());
            }
            break;
        }
    }
    inc
}

// The ratio form of the recurrence: the per-hit lanes carry Γ = N/D (and τ = N_τ/D) and divide
// once, at the end.

/// G = N/D and T = N_τ/D of one polarization at one point of the stack, unnormalized: the
/// crossing of a boundary multiplies out its division instead of doing it, so the latency chain
/// through the stack holds only multiply-adds (one division per lane at the end, in
/// [`energies_ratio`]). N, D and N_τ may be scaled together by any power of two ([`rescale`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Ratio<F> {
    /// N: the numerator of G.
    pub n: Cx<F>,
    /// D: the denominator of G and T.
    pub d: Cx<F>,
    /// N_τ: the numerator of T (not formed when T is not wanted).
    pub t: Cx<F>,
}

/// [`cross`] in the ratio form, Eqs. 1–4 with G = N/D, T = N_τ/D: with a, b the admittance-like
/// pair of the boundary (a = q_hi, b = q_lo for s; a = ε_lo q_hi, b = ε_hi q_lo for p, as in
/// [`cross`]),
///
/// N' = (a − b) D + (a + b) N,   D' = (a + b) D + (a − b) N,   N_τ' = 2a N_τ,
///
/// since Γ = ((a − b) + G (a + b)) / ((a + b) + G (a − b)) and τ = 2a T / (that denominator). With
/// `SEED` the state below is G = 0, T = 1 (Eqs. 1–2, the substrate boundary): N' = a − b,
/// D' = a + b, N_τ' = 2a. `a`, `b` may carry a common power-of-two factor (it cancels).
#[inline(always)]
pub(crate) fn cross_ratio<A: Arith, const WITH_TAU: bool, const SEED: bool>(
    a: Cx<A::F>,
    b: Cx<A::F>,
    r: Ratio<A::F>,
) -> Ratio<A::F> {
    let (sum, dif) = (a.add(b), a.sub(b));
    let two_a = a.add(a);
    if SEED {
        return Ratio {
            n: dif,
            d: sum,
            t: if WITH_TAU { two_a } else { r.t },
        };
    }
    Ratio {
        n: A::mul_add(dif, r.d, A::mul(sum, r.n)),
        d: A::mul_add(sum, r.d, A::mul(dif, r.n)),
        t: if WITH_TAU { A::mul(two_a, r.t) } else { r.t },
    }
}

/// [`propagate`] in the ratio form: N ← N e^{2iβ}, N_τ ← N_τ e^{iβ} (D is unchanged).
#[inline(always)]
pub(crate) fn propagate_ratio<A: Arith, const WITH_TAU: bool>(
    r: Ratio<A::F>,
    (e1, e2): (Cx<A::F>, Cx<A::F>),
) -> Ratio<A::F> {
    Ratio {
        n: A::mul(r.n, e2),
        d: r.d,
        t: if WITH_TAU { A::mul(r.t, e1) } else { r.t },
    }
}

/// N, D and N_τ scaled by the power of two that brings D's larger part into [1, 2) (exact:
/// G and T do not change), so that a long stack neither overflows nor underflows.
#[inline(always)]
pub(crate) fn rescale<F: Real, const WITH_TAU: bool>(r: Ratio<F>) -> Ratio<F> {
    let k = lane::max(r.d.re.abs(), r.d.im.abs()).recip_pow2();
    Ratio {
        n: r.n.scale(k),
        d: r.d.scale(k),
        t: if WITH_TAU { r.t.scale(k) } else { r.t },
    }
}

/// [`energies`] from the ratio form: R = |N|²/|D|², T_s = Re q_B/q₀ |N_τ|²/|D|², T_p as in
/// [`energies`]; one reciprocal for the four quotients. Also returns whether the quotient is
/// trustworthy: |D|² a normal, finite number in both polarizations (else the caller recomputes
/// the lane).
#[inline(always)]
#[allow(clippy::type_complexity)]
pub(crate) fn energies_ratio<A: Arith, const WITH_TAU: bool>(
    r: Polarized<Ratio<A::F>>,
    q_sub: Cx<A::F>,
    sub: &Medium<A::F>,
    q0: A::F,
) -> (Polarized<A::F>, Polarized<A::F>, <A::F as Real>::Mask) {
    let zero = A::F::ZERO;
    let clamp01 = |x: A::F| {
        let x = select(x.is_gt(zero), x, zero);
        select(x.is_gt(A::F::ONE), A::F::ONE, x)
    };
    let (dd_s, dd_p) = (A::norm_sqr(r.s.d), A::norm_sqr(r.p.d));
    let prod = dd_s * dd_p;
    // Two comparisons (NaN fails both), which vectorise where `is_finite`'s bit test did not.
    let ok = prod.is_ge(A::F::MIN_POSITIVE) & prod.is_le(A::F::MAX);
    let inv = A::F::ONE / prod;
    let (inv_s, inv_p) = (dd_p * inv, dd_s * inv);
    let rr = Polarized {
        s: clamp01(A::norm_sqr(r.s.n) * inv_s),
        p: clamp01(A::norm_sqr(r.p.n) * inv_p),
    };
    if !WITH_TAU {
        return (rr, Polarized::both(zero), ok);
    }
    let pos = q0.is_gt(zero);
    let inv_q0 = select(pos, A::F::ONE / select(pos, q0, A::F::ONE), zero);
    let fs = lane::max(q_sub.re, zero) * inv_q0;
    let fp = lane::max(A::mul_conj(q_sub, sub.eps).re, zero) * sub.flux_p * inv_q0;
    let t = Polarized {
        s: clamp01(fs * A::norm_sqr(r.s.t) * inv_s),
        p: clamp01(fp * A::norm_sqr(r.p.t) * inv_p),
    };
    (rr, t, ok)
}
