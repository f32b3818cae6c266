//! Directional albedo (the white-furnace quantity) A(θ_l) = k_r(θ_l) + ∫ k_d cos θ_i dω_i, by a
//! product Gauss–Legendre rule over the view hemisphere, graded toward grazing views.
//!
//! # The quadrature
//! - Polar angle θ ∈ [0, π/2]: 10 panels whose ends halve the distance to 90° (0°, 45°, 67.5°,
//!   78.75°, …, the last ending at 90°), Gauss–Legendre with `points` nodes on each, integrating
//!   f·cos θ sin θ dθ.
//! - Relative azimuth φ ∈ [0, π] (k_d depends on cos φ only, so the integral over [0, 2π] is twice
//!   this): 6 panels graded toward the mirror direction φ = π the same way, `points` nodes each.
//!
//! The error is estimated by the caller from the difference with twice the points
//! (`examples/white_furnace.rs` reports it); with 16 points per panel it is below 1e-6 for every
//! case of docs/rough.md.

#[cfg(not(feature = "std"))]
use crate::float::FloatFuncs;
use core::f64::consts::PI;

/// Polar panels toward grazing.
const POLAR_PANELS: usize = 10;
/// Azimuth panels toward the mirror direction.
const AZIMUTH_PANELS: usize = 6;

/// Gauss–Legendre nodes and weights on [−1, 1] for `n` points, by Newton's method on Pₙ
/// (written into the two slices; `n = nodes.len()`).
///
/// # Panics
/// If the slices differ in length.
pub(crate) fn gauss_legendre(nodes: &mut [f64], weights: &mut [f64]) {
    assert_eq!(
        nodes.len(),
        weights.len(),
        "nodes and weights must have the same length"
    );
    let n = nodes.len();
    for i in 0..n {
        // Chebyshev-like first guess for the i-th root (descending).
        let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (p, d) = legendre(n, x);
            dp = d;
            let dx = p / d;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        let (_, d) = legendre(n, x);
        dp = if d != 0.0 { d } else { dp };
        nodes[i] = x;
        weights[i] = 2.0 / ((1.0 - x * x) * dp * dp);
    }
}

/// Pₙ(x) and Pₙ′(x) by the three-term recurrence.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 2..=n {
        let kf = k as f64;
        let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
        p0 = p1;
        p1 = p2;
    }
    let d = n as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, d)
}

/// Panel ends on [0, end] halving toward `end`: 0, end/2, 3end/4, …, end.
fn graded_panels(end: f64, panels: usize, k: usize) -> (f64, f64) {
    let edge = |i: usize| {
        if i >= panels {
            end
        } else {
            end * (1.0 - 0.5f64.powi(i as i32))
        }
    };
    (edge(k), edge(k + 1))
}

/// ∫ f(cos θ, cos φ) cos θ dω over the hemisphere, for f depending on the azimuth through cos φ
/// only, with `points` Gauss–Legendre nodes per panel (at most 64) as described in the module docs.
///
/// # Panics
/// If `points` is 0 or above 64.
pub fn hemisphere_cosine_integral(mut f: impl FnMut(f64, f64) -> f64, points: usize) -> f64 {
    assert!(
        (1..=64).contains(&points),
        "points per panel must be in 1..=64"
    );
    let mut x = [0.0; 64];
    let mut w = [0.0; 64];
    gauss_legendre(&mut x[..points], &mut w[..points]);
    let mut total = 0.0;
    for pt in 0..POLAR_PANELS {
        let (a, b) = graded_panels(0.5 * PI, POLAR_PANELS, pt);
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        for i in 0..points {
            let theta = mid + half * x[i];
            let (sin_t, cos_t) = theta.sin_cos();
            let wt = w[i] * half * cos_t * sin_t;
            let mut inner = 0.0;
            for pp in 0..AZIMUTH_PANELS {
                let (c, d) = graded_panels(PI, AZIMUTH_PANELS, pp);
                let (pmid, phalf) = (0.5 * (c + d), 0.5 * (d - c));
                for k in 0..points {
                    let phi = pmid + phalf * x[k];
                    inner += w[k] * phalf * f(cos_t, phi.cos());
                }
            }
            total += wt * 2.0 * inner;
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_integrates_polynomials_of_degree_2n_minus_1() {
        // Gauss–Legendre on [−1, 1] integrates x^(2n−1) exactly and has weights summing to 2.
        let mut x = [0.0; 9];
        let mut w = [0.0; 9];
        gauss_legendre(&mut x, &mut w);
        assert!((w.iter().sum::<f64>() - 2.0).abs() < 1e-14);
        let m16: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(16)).sum();
        assert!((m16 - 2.0 / 17.0).abs() < 1e-14);
    }
}
