//! Special functions for the He–Torrance terms, written for this crate: the complementary error
//! function erfc and its scaled form erfcx(x) = e^{x²} erfc(x), and logarithms of factorials and of
//! Poisson weights.
//!
//! # Method
//! - erfcx on [0, 4.125): a Taylor expansion of degree ≤ 40 about the nearest node of a grid of
//!   step 0.25 (|h| ≤ 0.125). erfcx solves y′ = 2xy − 2/√π, so its Taylor coefficients about x₀
//!   follow c₁ = 2x₀c₀ − 2/√π, c_{n+1} = (2x₀cₙ + 2c_{n−1})/(n + 1). The node values are computed at
//!   compile time: erfcx(4.25) by Laplace's continued fraction, then Taylor steps of −0.25 down to
//!   0 (the direction in which the ODE damps rounding errors); erfcx(0) = 1 comes out to rounding.
//! - erfcx on [4.125, ∞): the continued fraction
//!   √π erfcx(x) = 1/(x + ½/(x + 1/(x + (3/2)/(x + 2/(x + …))))), evaluated bottom-up to a depth
//!   that grows as x⁻² toward the lower end.
//! - erfc(x) = e^{−x²} erfcx(x), with x² split exactly into a 26-bit square and a small remainder so
//!   that e^{−x²} keeps full relative accuracy for large x (x² up to ~730 before underflow).
//!
//! Measured accuracy (the unit tests below, against the 40-digit mpmath references of
//! `tests/data/erfc_reference.rs`): erfc within 8.5e-16
//! relative on [0, 26.5] (112 points), erfcx within 1e-15 relative from 0 to 1e100.

#[cfg(not(feature = "std"))]
use crate::float::FloatFuncs;
use core::f64::consts::{FRAC_2_SQRT_PI, PI};

/// 1/√π.
const FRAC_1_SQRT_PI: f64 = 0.5 * FRAC_2_SQRT_PI;
/// Node spacing of the Taylor grid for erfcx.
const NODE_STEP: f64 = 0.25;
/// Number of Taylor nodes: 0, 0.25, …, 4.25.
const NODES: usize = 18;
/// Below this argument the Taylor grid is used, above it the continued fraction.
const CF_FROM: f64 = 4.125;

/// √π erfcx(x) by the continued fraction of depth `depth` (x > 0), bottom-up.
const fn cf_sqrt_pi_erfcx(x: f64, depth: usize) -> f64 {
    let mut t = x;
    let mut k = depth;
    while k >= 1 {
        t = x + (k as f64 * 0.5) / t;
        k -= 1;
    }
    1.0 / t
}

/// The Taylor series of erfcx about x₀ (value y₀ there) evaluated at x₀ + h, up to `max_terms`
/// terms, stopping once a term is below 1e-18 of the sum.
const fn taylor_erfcx(x0: f64, y0: f64, h: f64, max_terms: usize) -> f64 {
    let mut c_prev = y0;
    let mut c = 2.0 * x0 * y0 - FRAC_2_SQRT_PI;
    let mut sum = y0;
    let mut hn = h;
    let mut n = 1;
    while n < max_terms {
        let term = c * hn;
        sum += term;
        if term.abs() <= 1e-18 * sum.abs() && n > 2 {
            break;
        }
        let next = (2.0 * x0 * c + 2.0 * c_prev) / ((n + 1) as f64);
        c_prev = c;
        c = next;
        hn *= h;
        n += 1;
    }
    sum
}

/// erfcx at the nodes 0, 0.25, …, 4.25 (compile time; see the module docs).
const NODE_VALUES: [f64; NODES] = {
    let mut v = [0.0; NODES];
    let top = (NODES - 1) as f64 * NODE_STEP;
    v[NODES - 1] = FRAC_1_SQRT_PI * cf_sqrt_pi_erfcx(top, 4000);
    let mut i = NODES - 1;
    while i > 0 {
        let x0 = i as f64 * NODE_STEP;
        v[i - 1] = taylor_erfcx(x0, v[i], -NODE_STEP, 80);
        i -= 1;
    }
    v
};

/// The scaled complementary error function erfcx(x) = e^{x²} erfc(x).
///
/// # Edge cases
/// erfcx(+∞) = 0, erfcx(NaN) = NaN. For x < 0, erfcx(x) = 2e^{x²} − erfcx(−x), which overflows to
/// +∞ below about −26.6.
pub(crate) fn erfcx(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x < 0.0 {
        return 2.0 * exp_sq(-x) - erfcx(-x);
    }
    if x < CF_FROM {
        let i = (x / NODE_STEP + 0.5) as usize;
        let x0 = i as f64 * NODE_STEP;
        taylor_erfcx(x0, NODE_VALUES[i], x - x0, 40)
    } else if x.is_infinite() {
        0.0
    } else {
        // Depth: the error of the fraction falls roughly as exp(−2√(2n)·x); 520/x² + 12 leaves a
        // wide margin at x = 4.125 (measured against the references in the tests).
        let depth = (520.0 / (x * x)) as usize + 12;
        FRAC_1_SQRT_PI * cf_sqrt_pi_erfcx(x, depth)
    }
}

/// The complementary error function erfc(x) = 1 − erf(x) = (2/√π) ∫ₓ^∞ e^{−t²} dt.
///
/// Accurate to about 1e-16 relative for x in [0, 26.5] (erfc(26.5) ≈ 1e-307; beyond it the value
/// underflows to subnormals and then 0). For x < 0, erfc(x) = 2 − erfc(−x) ∈ (1, 2].
///
/// # Edge cases
/// erfc(+∞) = 0, erfc(−∞) = 2, erfc(NaN) = NaN.
pub(crate) fn erfc(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x < 0.0 {
        return 2.0 - erfc(-x);
    }
    if x > 27.3 {
        return 0.0;
    }
    exp_neg_sq(x) * erfcx(x)
}

/// Splits x into a 26-bit head and a tail, so that head² is exact in f64.
#[inline]
fn split(x: f64) -> (f64, f64) {
    let c = 134_217_729.0 * x; // 2^27 + 1 (Dekker's splitter)
    let hi = c - (c - x);
    (hi, x - hi)
}

/// e^{−x²} with x² formed exactly as hi² + (2·hi·lo + lo²) (relative error a few ulp).
#[inline]
fn exp_neg_sq(x: f64) -> f64 {
    let (hi, lo) = split(x);
    (-(hi * hi)).exp() * (-(lo * (2.0 * hi + lo))).exp()
}

/// e^{x²}, split as in [`exp_neg_sq`].
#[inline]
fn exp_sq(x: f64) -> f64 {
    let (hi, lo) = split(x);
    (hi * hi).exp() * (lo * (2.0 * hi + lo)).exp()
}

/// Below this m, m! is formed exactly as a product (16! < 2⁵³).
const EXACT_FACTORIAL_BELOW: u64 = 16;

/// m! as an exact product for m < 16.
#[inline]
fn small_factorial(m: u64) -> f64 {
    let mut f = 1.0;
    let mut k = 2;
    while k <= m {
        f *= k as f64;
        k += 1;
    }
    f
}

/// The Stirling remainder ln m! − (m ln m − m + ½ ln 2πm) for m ≥ 16: the asymptotic series
/// Σ B₂ₖ/(2k(2k−1) m^{2k−1}) through k = 5 (the first omitted term is below 1.1e-16).
#[inline]
fn stirling_remainder(m: f64) -> f64 {
    let r = 1.0 / m;
    let r2 = r * r;
    r * (1.0 / 12.0 - r2 * (1.0 / 360.0 - r2 * (1.0 / 1260.0 - r2 * (1.0 / 1680.0 - r2 / 1188.0))))
}

/// ln m! (m = 0, 1, 2, …), to about 1e-16 relative (the tests' reference for
/// [`ln_poisson_weight`]).
#[cfg(test)]
fn ln_factorial(m: u64) -> f64 {
    if m < EXACT_FACTORIAL_BELOW {
        small_factorial(m).ln()
    } else {
        let mf = m as f64;
        mf * mf.ln() - mf + 0.5 * (2.0 * PI * mf).ln() + stirling_remainder(mf)
    }
}

/// ln of the Poisson weight gᵐe^{−g}/m! for g > 0, m ≥ 0, computed without the cancellation of
/// m ln g − g − ln m! near its peak m ≈ g: for m ≥ 16 it is written as
/// m(ln(g/m) − (g−m)/m) − ½ ln 2πm − (Stirling remainder), with ln(g/m) taken as ln_1p((g−m)/m)
/// when g ≥ m/2. The absolute error is a few ulp of max(1, |g − m|, ln m).
pub(crate) fn ln_poisson_weight(m: u64, g: f64) -> f64 {
    if m == 0 {
        return -g;
    }
    let mf = m as f64;
    if m < EXACT_FACTORIAL_BELOW {
        return mf * g.ln() - g - small_factorial(m).ln();
    }
    let main = if g >= 0.5 * mf {
        let x = (g - mf) / mf;
        mf * (x.ln_1p() - x)
    } else {
        mf * (g / mf).ln() + (mf - g)
    };
    main - 0.5 * (2.0 * PI * mf).ln() - stirling_remainder(mf)
}

#[cfg(test)]
#[path = "../../tests/data/erfc_reference.rs"]
mod erfc_reference;

#[cfg(test)]
mod tests {
    use super::erfc_reference::{ERFC_REF, ERFCX_REF};
    use super::*;

    /// erfc against 40-digit mpmath values on [0, 26.5]: relative error ≤ 1e-15.
    #[test]
    fn erfc_matches_reference_to_1e15_relative() {
        let mut worst: f64 = 0.0;
        for &(x, want) in ERFC_REF {
            let got = erfc(x);
            let rel = ((got - want) / want).abs();
            worst = worst.max(rel);
            assert!(
                rel <= 1e-15,
                "erfc({x}) = {got:e}, want {want:e}, rel {rel:e}"
            );
        }
        eprintln!("erfc worst relative error {worst:e}");
        // Negative arguments: erfc(−x) = 2 − erfc(x).
        for &(x, want) in ERFC_REF {
            let got = erfc(-x);
            assert!(
                ((got - (2.0 - want)) / (2.0 - want)).abs() <= 1e-15,
                "erfc(-{x})"
            );
        }
        assert_eq!(erfc(f64::INFINITY), 0.0);
        assert_eq!(erfc(f64::NEG_INFINITY), 2.0);
        assert_eq!(erfc(40.0), 0.0);
    }

    /// erfcx against 40-digit values up to 1e100: relative error ≤ 1e-15.
    #[test]
    fn erfcx_matches_reference_to_1e15_relative() {
        for &(x, want) in ERFCX_REF {
            let got = erfcx(x);
            let rel = ((got - want) / want).abs();
            assert!(
                rel <= 1e-15,
                "erfcx({x}) = {got:e}, want {want:e}, rel {rel:e}"
            );
        }
        // The compile-time node construction walks down from 4.25 to 0, where erfcx(0) = 1
        // exactly: it must land within 2 ulp.
        let at_zero = NODE_VALUES[0];
        assert!((at_zero - 1.0).abs() <= 4.5e-16, "{at_zero}");
    }

    /// ln m! against a running sum of ln k (independent), relative 1e-14.
    #[test]
    fn ln_factorial_matches_running_sum() {
        let mut sum = 0.0f64;
        for m in 0..5000u64 {
            if m > 0 {
                sum += (m as f64).ln();
            }
            let got = ln_factorial(m);
            let tol = 1e-14 * sum.max(1.0);
            assert!((got - sum).abs() <= tol, "ln {m}! = {got}, sum {sum}");
        }
    }

    /// ln of the Poisson weight against the direct formula where that is accurate (small values).
    #[test]
    fn ln_poisson_weight_matches_direct_formula() {
        for &g in &[1e-6, 0.3, 1.0, 7.5, 40.0, 300.0] {
            for m in 0..200u64 {
                let direct = m as f64 * f64::ln(g) - g - ln_factorial(m);
                let got = ln_poisson_weight(m, g);
                let scale = (m as f64 * f64::ln(g)).abs() + g + ln_factorial(m) + 1.0;
                assert!(
                    (got - direct).abs() <= 4e-16 * scale * 8.0,
                    "m={m} g={g}: {got} vs {direct}"
                );
            }
        }
    }
}
