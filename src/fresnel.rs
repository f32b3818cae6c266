//! Fresnel amplitude coefficients at one boundary, for s and p, between any two media.
//!
//! Conventions (see `docs/conventions.md`): ñ = n + ik, fields ∝ exp(i(k·r − ωt)); Snell's law is
//! carried by s = n₀ sin θ₀, and in medium j the normal wave number is q_j = ñ_j cos θ_j =
//! √((ñ_j − s)(ñ_j + s)) on the branch Im q ≥ 0 (Re q ≥ 0 when Im q = 0): forward-propagating or
//! decaying. The p coefficients follow Born & Wolf, so r_p = −r_s at normal incidence.
//! Both polarizations satisfy the paper's Eq. 22, r² + (q_j/q_{j−1})·t² = 1, exactly.

use num_complex::Complex64;

use crate::Polarized;
use crate::step::{self, Exact, Medium};

/// √z on the branch Im ≥ 0, and Re ≥ 0 when Im = 0 (the crate's branch for q).
///
/// Computed directly from the real and imaginary parts (no polar form), with the stable half-angle
/// formulas: the larger of √((|z| ± x)/2) is taken by a square root, the other by a division.
///
/// # Edge cases
/// `z = 0` gives 0; a negative real `z` gives `i√|z|`; a tiny negative imaginary part produced by
/// rounding is put on the branch by negating the root.
#[inline]
pub fn sqrt_branch(z: Complex64) -> Complex64 {
    crate::step::lane::sqrt_branch_exact(z.into()).into()
}

/// q = ñ cos θ = √((ñ − s)(ñ + s)) for a medium of index ñ and Snell invariant s = n₀ sin θ₀.
#[inline]
pub fn normal_wavenumber(index: Complex64, s: f64) -> Complex64 {
    sqrt_branch((index - s) * (index + s))
}

/// The Fresnel amplitude coefficients of one boundary.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    /// Reflection amplitudes r_s, r_p.
    pub r: Polarized<Complex64>,
    /// Transmission amplitudes t_s, t_p (Born & Wolf: ratios of electric field amplitudes).
    pub t: Polarized<Complex64>,
}

/// Fresnel coefficients from medium 1 (index `n1`, normal wave number `q1`) into medium 2.
///
/// r_s = (q₁ − q₂)/(q₁ + q₂), t_s = 2q₁/(q₁ + q₂),
/// r_p = (ñ₂² q₁ − ñ₁² q₂)/(ñ₂² q₁ + ñ₁² q₂), t_p = 2ñ₁ñ₂ q₁/(ñ₂² q₁ + ñ₁² q₂).
///
/// # Edge cases
/// If a denominator is exactly zero (both media have q = 0, i.e. both indices equal s: the same
/// medium at its grazing limit) the boundary is absent: r = 0, t = 1.
#[inline]
pub fn coefficients(n1: Complex64, q1: Complex64, n2: Complex64, q2: Complex64) -> Coefficients {
    let below = Medium::new(n2, 0.0, n1);
    let (r, t) = step::fresnel::<Exact>(q1.into(), q2.into(), &below);
    // The step's t_p is Born & Wolf's times ñ₂/ñ₁ (see `step::cross`).
    Coefficients {
        r: r.map(Complex64::from),
        t: Polarized {
            s: t.s.into(),
            p: Complex64::from(t.p) * n1 / n2,
        },
    }
}

/// Fresnel coefficients from medium 1 into medium 2 at incidence cos θ₁ in medium 1 (real n₁).
///
/// A convenience for single interfaces; `cos_theta` is clamped to [0, 1] (NaN counts as 0).
/// Beyond 45° q₂² is evaluated as (ñ₂ − n₁)(ñ₂ + n₁) + q₁², which does not round s (as the
/// recurrence does), so an index-matched medium stays matched up to grazing incidence.
pub fn interface(n1: f64, n2: Complex64, cos_theta: f64) -> Coefficients {
    let inc = step::Incidence::new(n1, cos_theta);
    let mut medium = Medium::new(n2, 0.0, Complex64::new(n1, 0.0));
    medium.ambient_index = n2.im == 0.0 && n2.re == n1;
    let (q2, _) = step::wave_number::<Exact>(medium.real, &medium, &inc);
    coefficients(
        Complex64::new(n1, 0.0),
        Complex64::new(inc.q0, 0.0),
        n2,
        q2.into(),
    )
}
