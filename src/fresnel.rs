//! Fresnel amplitude coefficients at one boundary, for s and p, between any two media.
//!
//! Conventions (see `docs/conventions.md`): ñ = n + ik, fields ∝ exp(i(k·r − ωt)); Snell's law is
//! carried by s = n₀ sin θ₀, and in medium j the normal wave number is q_j = ñ_j cos θ_j =
//! √((ñ_j − s)(ñ_j + s)) on the branch Im q ≥ 0 (Re q ≥ 0 when Im q = 0): forward-propagating or
//! decaying. The p coefficients follow Born & Wolf, so r_p = −r_s at normal incidence.
//! Both polarizations satisfy the paper's Eq. 22, r² + (q_j/q_{j−1})·t² = 1, exactly.

#[cfg(not(feature = "std"))]
use crate::float::FloatFuncs;
use num_complex::Complex64;

use crate::Polarized;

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
    let (x, y) = (z.re, z.im);
    // |z| without hypot's cost; hypot only where x² + y² would underflow or overflow.
    let mut m = (x * x + y * y).sqrt();
    if !(m > 1e-300 && m < 1e300) {
        m = x.hypot(y);
        if m == 0.0 {
            return Complex64::new(0.0, 0.0);
        }
    }
    let w = if x >= 0.0 {
        let a = (0.5 * (m + x)).sqrt();
        Complex64::new(a, 0.5 * y / a)
    } else {
        let b = (0.5 * (m - x)).sqrt().copysign(y);
        Complex64::new(0.5 * y / b, b)
    };
    if w.im < 0.0 || (w.im == 0.0 && w.re < 0.0) {
        -w
    } else {
        w
    }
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
    let zero = Complex64::new(0.0, 0.0);
    let one = Complex64::new(1.0, 0.0);
    let ds = q1 + q2;
    let (rs, ts) = if ds == zero {
        (zero, one)
    } else {
        let inv = ds.inv();
        ((q1 - q2) * inv, 2.0 * q1 * inv)
    };
    let a = n2 * n2 * q1;
    let b = n1 * n1 * q2;
    let dp = a + b;
    let (rp, tp) = if dp == zero {
        (zero, one)
    } else {
        let inv = dp.inv();
        ((a - b) * inv, 2.0 * n1 * n2 * q1 * inv)
    };
    Coefficients {
        r: Polarized { s: rs, p: rp },
        t: Polarized { s: ts, p: tp },
    }
}

/// Fresnel coefficients from medium 1 into medium 2 at incidence cos θ₁ in medium 1 (real n₁).
///
/// A convenience for single interfaces; `cos_theta` is clamped to [0, 1] (NaN counts as 0).
/// Beyond 45° q₂² is evaluated as (ñ₂ − n₁)(ñ₂ + n₁) + q₁², which does not round s (as the
/// recurrence does), so an index-matched medium stays matched up to grazing incidence.
pub fn interface(n1: f64, n2: Complex64, cos_theta: f64) -> Coefficients {
    let c = if cos_theta >= 0.0 {
        cos_theta.min(1.0)
    } else {
        0.0
    };
    let s = n1 * ((1.0 - c) * (1.0 + c)).sqrt();
    let q1 = n1 * c;
    let q2 = if q1 < s {
        sqrt_branch((n2 - n1) * (n2 + n1) + q1 * q1)
    } else {
        normal_wavenumber(n2, s)
    };
    coefficients(Complex64::new(n1, 0.0), Complex64::new(q1, 0.0), n2, q2)
}
