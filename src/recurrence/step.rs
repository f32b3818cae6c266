//! The arithmetic of one step of the composite recurrence (paper, Eqs. 1–4): the normal wave number
//! q_j of a medium, the crossing of one boundary and the phase of one layer.
//!
//! H. Hirayama, K. Kaneda, H. Yamashita, Y. Monden, *An Accurate Illumination Model for Objects
//! Coated with Multilayer Films*, Eurographics 2000, Sec. 3.
//!
//! One implementation serves the smooth stack ([`super::SampledStack`]) and the specular composite
//! over a rough substrate (Eqs. 9–10, [`crate::rough`]), so that the two round alike: at σ₀ = 0
//! the rough k_r equals the smooth R bit for bit wherever both take the Eq. 3 step. The reflection
//! part of a crossing is the same arithmetic whether τ is wanted or not, so an R-only evaluation
//! gives the R of a full one bit for bit.

#[cfg(not(feature = "std"))]
use crate::float::FloatFuncs;
use num_complex::Complex64;

use crate::Polarized;
use crate::fresnel::sqrt_branch;

/// One medium below the ambient one, at one wavelength.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Medium {
    /// ñ_j.
    pub(crate) n: Complex64,
    /// ñ_j².
    pub(crate) n2: Complex64,
    /// k₀·d_j = 2π d_j / λ (0 for the substrate).
    pub(crate) k0d: f64,
}

impl Medium {
    /// A medium of index `n` and phase thickness k₀·d.
    pub(crate) fn new(n: Complex64, k0d: f64) -> Self {
        Self { n, n2: n * n, k0d }
    }
}

/// How q_j = √(ñ_j² − s²) is evaluated at one angle: √((ñ_j − a)(ñ_j + a) + b).
///
/// Near normal incidence (q₀ ≥ s) a = s, b = 0: the factored form of DESIGN.md. Beyond 45°
/// (q₀ < s) a = n₀, b = q₀², using ñ_j² − s² = (ñ_j² − n₀²) + q₀². The second form does not round
/// s at all, so a medium index-matched to the ambient one gets q_j = q₀ exactly; with the first,
/// s = n₀√((1 − c)(1 + c)) rounded to f64 puts such a medium at a false critical angle near
/// grazing (glass | glass at cos θ₀ = 1e-9 gave R = 1 instead of 0, and R, T errors ~1e-6 at
/// cos θ₀ = 1e-5). Its rounding error, ~ε·(|ñ_j² − n₀²| + q₀²), is the smaller of the two when
/// q₀ < s. The result depends on a layer's q_j only through q_j², so this matters for the
/// substrate (a branch point at ñ_B = s); every medium uses the same form so that index-matched
/// neighbours get identical q.
#[derive(Debug, Clone, Copy)]
pub(crate) struct WaveNumbers {
    a: f64,
    b: f64,
}

impl WaveNumbers {
    /// The form for ambient index n₀, Snell invariant s = n₀ sin θ₀ and q₀ = n₀ cos θ₀.
    #[inline]
    pub(crate) fn new(n0: f64, s: f64, q0: f64) -> Self {
        if q0 < s {
            Self { a: n0, b: q0 * q0 }
        } else {
            Self { a: s, b: 0.0 }
        }
    }

    /// q on the branch Im q ≥ 0 (Re q ≥ 0 when Im q = 0).
    #[inline]
    pub(crate) fn q(&self, index: Complex64) -> Complex64 {
        sqrt_branch((index - self.a) * (index + self.a) + self.b)
    }
}

/// A medium as one boundary sees it at one angle: ñ, ñ² and q = ñ cos θ.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Side {
    /// ñ.
    pub(crate) n: Complex64,
    /// ñ².
    pub(crate) n2: Complex64,
    /// q = ñ cos θ.
    pub(crate) q: Complex64,
}

impl Side {
    /// A medium of the stack with its q at this angle.
    #[inline]
    pub(crate) fn of(m: Medium, q: Complex64) -> Self {
        Self {
            n: m.n,
            n2: m.n2,
            q,
        }
    }

    /// The ambient medium (real n₀, q₀ = n₀ cos θ₀).
    #[inline]
    pub(crate) fn ambient(n0: f64, q0: f64) -> Self {
        let n = Complex64::new(n0, 0.0);
        Self {
            n,
            n2: n * n,
            q: Complex64::new(q0, 0.0),
        }
    }
}

/// e^{iβ} = e^{−Im β}(cos Re β + i sin Re β).
#[inline]
pub(crate) fn exp_i(beta: Complex64) -> Complex64 {
    let mag = (-beta.im).exp();
    let (sin, cos) = beta.re.sin_cos();
    Complex64::new(mag * cos, mag * sin)
}

/// The phase factors of one pass through a layer of phase β_j = q_j k₀ d_j: e^{iβ} (one way, for
/// τ in Eq. 4) and e^{2iβ} = (e^{iβ})² (there and back, for γ in Eq. 3).
#[inline]
pub(crate) fn phase_factors(beta: Complex64) -> (Complex64, Complex64) {
    let e1 = exp_i(beta);
    (e1, e1 * e1)
}

/// Crosses the boundary from medium `lo` (below) up into medium `hi` (Eqs. 3–4 without the phase):
/// from the up/down ratio G and the substrate/down ratio T at the top of `lo`, Γ and τ at the
/// bottom of `hi`.
///
/// The Fresnel coefficients of [`crate::fresnel::coefficients`] folded in, sharing one reciprocal
/// per polarization between r and t: with r = num_r/den and t = num_t/den (s: num_r = q_hi − q_lo,
/// den = q_hi + q_lo, num_t = 2q_hi; p: the same with ñ_lo² q_hi and ñ_hi² q_lo, num_t =
/// 2ñ_hi ñ_lo q_hi), Γ = (r + G)/(1 + rG) = (num_r + G·den)/(den + num_r·G) and τ = num_t·T/(den +
/// num_r·G).
///
/// With `WITH_TAU = false` τ is not formed and `t` is returned as it came; Γ is the same
/// arithmetic either way, so it is identical to the bit.
///
/// # Edge cases
/// If a denominator is exactly zero (identical media at their grazing limit, both q = 0) the
/// boundary is absent: Γ = G, τ = T.
#[inline]
pub(crate) fn cross<const WITH_TAU: bool>(
    hi: Side,
    lo: Side,
    g: Polarized<Complex64>,
    t: Polarized<Complex64>,
) -> (Polarized<Complex64>, Polarized<Complex64>) {
    let zero = Complex64::new(0.0, 0.0);
    let step = |num_r: Complex64, den: Complex64, num_t: Complex64, g: Complex64, t: Complex64| {
        if den == zero {
            return (g, t);
        }
        let inv = (den + num_r * g).inv();
        let gamma = (num_r + g * den) * inv;
        let tau = if WITH_TAU { num_t * t * inv } else { t };
        (gamma, tau)
    };
    let (num_t_s, num_t_p) = if WITH_TAU {
        (2.0 * hi.q, 2.0 * hi.n * lo.n * hi.q)
    } else {
        (zero, zero)
    };
    let (gs, ts) = step(hi.q - lo.q, hi.q + lo.q, num_t_s, g.s, t.s);
    let a = lo.n2 * hi.q;
    let b = hi.n2 * lo.q;
    let (gp, tp) = step(a - b, a + b, num_t_p, g.p, t.p);
    (Polarized { s: gs, p: gp }, Polarized { s: ts, p: tp })
}

/// Γ alone across a boundary: [`cross`] with τ not formed.
#[inline]
pub(crate) fn cross_reflection(
    hi: Side,
    lo: Side,
    g: Polarized<Complex64>,
) -> Polarized<Complex64> {
    cross::<false>(hi, lo, g, g).0
}

/// Carries Γ and τ at the bottom of a layer of phase β to its top (the phase of Eqs. 3–4):
/// G = Γ e^{2iβ}, T = τ e^{iβ}. With `WITH_TAU = false`, `tau` is returned unchanged.
#[inline]
pub(crate) fn propagate<const WITH_TAU: bool>(
    gamma: Polarized<Complex64>,
    tau: Polarized<Complex64>,
    beta: Complex64,
) -> (Polarized<Complex64>, Polarized<Complex64>) {
    let (e1, e2) = phase_factors(beta);
    let g = gamma.map(|x| x * e2);
    let t = if WITH_TAU { tau.map(|x| x * e1) } else { tau };
    (g, t)
}
