//! The He–Torrance pieces (X. D. He, K. E. Torrance, F. X. Sillion, D. P. Greenberg, *A
//! Comprehensive Physical Model for Light Reflection*, SIGGRAPH 1991) that the paper's Sec. 4.2
//! uses at the rough substrate interface, with the definitions pinned down in issue 5.
//!
//! Everything here lives in medium N, the transparent medium directly above the rough interface:
//! n = n_N (real), λ_N = λ/n, k = 2π/λ_N, and directions are given by their cosines there.
//! Heights are Gaussian with rms σ₀ and a Gaussian autocorrelation of length τ.

#[cfg(not(feature = "std"))]
use crate::float::{FloatFuncs, Sqrt};
use core::f64::consts::PI;

use num_complex::Complex64;

use super::special::{erfc, erfcx, ln_poisson_weight};
use crate::error::{Error, Result};
use crate::fresnel;
use crate::material::check_index;
use crate::prelude::*;
use crate::stack::Roughness;

/// √(π/2).
const SQRT_FRAC_PI_2: f64 = 1.253_314_137_315_500_3;
/// 1/√π.
const FRAC_1_SQRT_PI: f64 = 0.5 * core::f64::consts::FRAC_2_SQRT_PI;

/// Smith's shadowing function of a Gaussian surface for one direction (He et al. 1991):
/// S1(θ) = [1 − ½ erfc(a)] / [Λ(a) + 1], a = τ cot θ / (2σ₀),
/// Λ(a) = ½ [e^{−a²}/(√π a) − erfc(a)].
///
/// `cos_theta` and `sin_theta` describe the direction in medium N (sin given separately so that
/// callers with a Snell invariant keep full accuracy near grazing).
///
/// # Edge cases
/// S1 = 1 at normal incidence and for σ₀ = 0; S1 = 0 at grazing (cos θ = 0). Λ is computed as
/// ½ e^{−a²}[1/(√π a) − erfcx(a)] and clamped at 0 against rounding for large a.
#[inline]
pub fn shadowing(
    cos_theta: f64,
    sin_theta: f64,
    rms_height_nm: f64,
    correlation_length_nm: f64,
) -> f64 {
    DirectionTerms::new(cos_theta, sin_theta, rms_height_nm, correlation_length_nm).s1
}

/// Λ(a) = ½ [e^{−a²}/(√π a) − erfc(a)] for a ≥ 0 (+∞ at a = 0).
#[inline]
pub fn smith_lambda(a: f64) -> f64 {
    if a <= 0.0 {
        return f64::INFINITY;
    }
    if a.is_infinite() {
        return 0.0;
    }
    let bracket = FRAC_1_SQRT_PI / a - erfcx(a);
    (0.5 * (-a * a).exp() * bracket).max(0.0)
}

/// The per-direction pieces of the He–Torrance terms: S1 and K = tan θ · erfc(τ cot θ / 2σ₀).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct DirectionTerms {
    /// S1(θ).
    pub s1: f64,
    /// K = tan θ · erfc(a) (0 at θ = 0 or σ₀ = 0, +∞ at grazing).
    pub k: f64,
}

impl DirectionTerms {
    #[inline]
    pub(crate) fn new(cos_theta: f64, sin_theta: f64, sigma0: f64, tau: f64) -> Self {
        let c = unit_cos(cos_theta);
        let s = unit_cos(sin_theta);
        if sigma0 == 0.0 || s == 0.0 {
            return Self { s1: 1.0, k: 0.0 };
        }
        if c == 0.0 {
            return Self {
                s1: 0.0,
                k: f64::INFINITY,
            };
        }
        let a = tau * c / (2.0 * sigma0 * s);
        if a.is_infinite() {
            return Self { s1: 1.0, k: 0.0 };
        }
        let e = erfc(a);
        let s1 = (1.0 - 0.5 * e) / (smith_lambda(a) + 1.0);
        Self { s1, k: s / c * e }
    }
}

/// z₀/σ₀ from the root u ≥ 0 of u·e^{u²/2} = b, b = (K_l + K_i)/(4√(π/2)) — the He–Torrance
/// equation √(π/2)·z₀ = (σ₀/4)(K_l + K_i)·e^{−z₀²/(2σ₀²)} divided by σ₀.
///
/// Safeguarded Newton on ln u + u²/2 − ln b (strictly increasing) inside a bracket that always
/// holds the root ([0, b] for b ≤ 1, [0, max(1, √(2 ln b))] above), falling back to bisection
/// whenever a step leaves the bracket; stops after the first Newton step below 1e-14 relative
/// (quadratic convergence leaves only the rounding of the log form, ~1e-16·u²).
///
/// # Edge cases
/// b ≤ 0 gives 0, b = +∞ gives +∞.
pub fn z0_ratio(b: f64) -> f64 {
    if b <= 0.0 || b.is_nan() {
        return 0.0;
    }
    if b.is_infinite() {
        return f64::INFINITY;
    }
    let ln_b = b.ln();
    let mut lo = 0.0;
    let mut hi = if b <= 1.0 {
        b
    } else {
        (2.0 * ln_b).sqrt().max(1.0)
    };
    // Initial guess: u ≈ b e^{−b²/2} for small b; u² ≈ 2 ln b − ln(2 ln b) for large b.
    let mut u = if b < 1.5 {
        b * (-0.5 * b * b).exp()
    } else {
        let l = 2.0 * ln_b;
        (l - l.ln()).max(0.25).sqrt()
    };
    if !(u > lo && u < hi) {
        u = 0.5 * (lo + hi);
    }
    for _ in 0..100 {
        let phi = u.ln() + 0.5 * u * u - ln_b;
        if phi == 0.0 {
            return u;
        }
        if phi < 0.0 {
            lo = u;
        } else {
            hi = u;
        }
        let step = phi / (1.0 / u + u);
        let next = u - step;
        if step.abs() <= 1e-14 * u && next > 0.0 {
            // Quadratic convergence: this last step leaves only the rounding of φ.
            return next;
        }
        u = if next > lo && next < hi {
            next
        } else {
            0.5 * (lo + hi)
        };
    }
    u
}

/// A rough interface (σ₀, τ) under a transparent medium of real index n at one vacuum wavelength.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeTorrance {
    sigma0: f64,
    tau: f64,
    /// Real index of medium N.
    n_above: f64,
    /// Complex index of the substrate.
    n_substrate: Complex64,
    /// k = 2π/λ_N in 1/nm.
    k: f64,
    /// π²τ²/(4λ_N²), the prefactor of D.
    d_prefactor: f64,
}

impl HeTorrance {
    /// The interface with rms height σ₀ and correlation length τ (nm) between a transparent medium
    /// of index `n_above` and a substrate of index `n_substrate`, at vacuum wavelength λ (nm).
    ///
    /// # Errors
    /// As [`Roughness::new`] for σ₀ and τ; [`Error::NonFinite`] or [`Error::NonPositiveIndex`]
    /// for `n_above`; the index checks of [`crate::Material::from_index`] for `n_substrate`;
    /// [`Error::InvalidWavelength`] for a wavelength that is not finite and > 0.
    pub fn new(
        rms_height_nm: f64,
        correlation_length_nm: f64,
        n_above: f64,
        n_substrate: Complex64,
        wavelength_nm: f64,
    ) -> Result<Self> {
        Roughness::new(rms_height_nm, correlation_length_nm)?;
        check_index(
            || "medium above the rough interface".to_string(),
            Complex64::new(n_above, 0.0),
        )?;
        check_index(|| "rough substrate".to_string(), n_substrate)?;
        if !(wavelength_nm.is_finite() && wavelength_nm > 0.0) {
            return Err(Error::InvalidWavelength { wavelength_nm });
        }
        let lambda_n = wavelength_nm / n_above;
        let k = 2.0 * PI / lambda_n;
        let tau = correlation_length_nm;
        Ok(Self {
            sigma0: rms_height_nm,
            tau,
            n_above,
            n_substrate,
            k,
            d_prefactor: PI * PI * tau * tau / (4.0 * lambda_n * lambda_n),
        })
    }

    /// rms height σ₀ in nm.
    pub fn rms_height_nm(&self) -> f64 {
        self.sigma0
    }

    /// The wave number k = 2π/λ_N in medium N, in 1/nm.
    pub fn wavenumber_per_nm(&self) -> f64 {
        self.k
    }

    #[inline]
    pub(crate) fn terms(&self, cos_theta: f64, sin_theta: f64) -> DirectionTerms {
        DirectionTerms::new(cos_theta, sin_theta, self.sigma0, self.tau)
    }

    /// S1(θ) in medium N (see [`shadowing`]).
    pub fn shadowing(&self, cos_theta: f64) -> f64 {
        let c = unit_cos(cos_theta);
        self.terms(c, sin_of(c)).s1
    }

    /// The effective roughness σ = σ₀ / √(1 + (z₀/σ₀)²) for the pair of directions (nm).
    pub fn effective_roughness_nm(&self, cos_light: f64, cos_view: f64) -> f64 {
        let (cl, ci) = (unit_cos(cos_light), unit_cos(cos_view));
        let tl = self.terms(cl, sin_of(cl));
        let ti = self.terms(ci, sin_of(ci));
        self.sigma_from(tl.k + ti.k)
    }

    /// z₀ in nm for the pair of directions: the root of
    /// √(π/2)·z₀ = (σ₀/4)(K_l + K_i)·e^{−z₀²/(2σ₀²)}, K = tan θ · erfc(τ cot θ/(2σ₀)).
    pub fn z0_nm(&self, cos_light: f64, cos_view: f64) -> f64 {
        let (cl, ci) = (unit_cos(cos_light), unit_cos(cos_view));
        let tl = self.terms(cl, sin_of(cl));
        let ti = self.terms(ci, sin_of(ci));
        self.sigma0 * z0_ratio((tl.k + ti.k) / (4.0 * SQRT_FRAC_PI_2))
    }

    /// The sum K_l + K_i of the z₀ equation for the pair of directions (for checks).
    #[cfg(test)]
    fn k_sum(&self, cos_light: f64, cos_view: f64) -> f64 {
        let (cl, ci) = (unit_cos(cos_light), unit_cos(cos_view));
        self.terms(cl, sin_of(cl)).k + self.terms(ci, sin_of(ci)).k
    }

    #[inline]
    pub(crate) fn sigma_from(&self, k_sum: f64) -> f64 {
        if self.sigma0 == 0.0 {
            return 0.0;
        }
        let u = z0_ratio(k_sum / (4.0 * SQRT_FRAC_PI_2));
        if u.is_infinite() {
            0.0
        } else {
            self.sigma0 / (1.0 + u * u).sqrt()
        }
    }

    /// The roughness attenuation of the specular amplitude in Eq. 9: √(S1(θ)² e^{−g}) = S1(θ)·e^{−g/2}
    /// in the mirror configuration θ_l = θ_i = θ, g = [4πσ cos θ/λ_N]², σ from the z₀ equation at
    /// θ_l = θ_i = θ.
    pub fn specular_attenuation(&self, cos_theta: f64) -> f64 {
        let c = unit_cos(cos_theta);
        self.specular_attenuation_cs(c, sin_of(c))
    }

    #[inline]
    pub(crate) fn specular_attenuation_cs(&self, c: f64, s: f64) -> f64 {
        if self.sigma0 == 0.0 {
            return 1.0;
        }
        self.specular_attenuation_terms(c, self.terms(c, s))
    }

    /// As [`HeTorrance::specular_attenuation`], from the direction's precomputed terms.
    #[inline]
    pub(crate) fn specular_attenuation_terms(&self, c: f64, t: DirectionTerms) -> f64 {
        if self.sigma0 == 0.0 {
            return 1.0;
        }
        let sigma = self.sigma_from(2.0 * t.k);
        let x = 2.0 * self.k * sigma * c;
        t.s1 * (-0.5 * x * x).exp()
    }

    /// Unpolarized Fresnel reflectance (|r_s|² + |r_p|²)/2 from medium N into the substrate at
    /// incidence cos θ in medium N.
    #[inline]
    pub fn fresnel_reflectance(&self, cos_theta: f64) -> f64 {
        let f = fresnel::interface(self.n_above, self.n_substrate, cos_theta);
        0.5 * (f.r.s.norm_sqr() + f.r.p.norm_sqr())
    }

    /// The directional-diffuse BRDF ρ_dd = |F(θ_b)|²·G·S·D/(π c_l c_i) in medium N (1/sr), for the
    /// light and view cosines in medium N and the cosine of their relative azimuth (the mirror
    /// direction is at cos φ = −1).
    ///
    /// # Edge cases
    /// 0 when either direction is grazing (c = 0; the limit, since σ → 0 there and D → 0) or σ₀ = 0.
    pub fn directional_diffuse(&self, cos_light: f64, cos_view: f64, cos_azimuth: f64) -> f64 {
        let (cl, ci) = (unit_cos(cos_light), unit_cos(cos_view));
        let (sl, si) = (sin_of(cl), sin_of(ci));
        let tl = self.terms(cl, sl);
        let ti = self.terms(ci, si);
        let (unit, cos_b) = self.directional_diffuse_unit(cl, sl, ci, si, cos_azimuth, tl, ti);
        if unit == 0.0 {
            0.0
        } else {
            unit * self.fresnel_reflectance(cos_b)
        }
    }

    /// ρ_dd/|F(θ_b)|²: the directional-diffuse BRDF of a perfect reflector (|F|² = 1) with this
    /// roughness, for white-furnace checks of He–Torrance itself and for renderers that apply the
    /// Fresnel factor at θ_b (cos θ_b = |ω_l + ω_i|/2 in medium N) themselves, as
    /// `examples/tracer` does.
    pub fn directional_diffuse_perfect_reflector(
        &self,
        cos_light: f64,
        cos_view: f64,
        cos_azimuth: f64,
    ) -> f64 {
        let (cl, ci) = (unit_cos(cos_light), unit_cos(cos_view));
        let (sl, si) = (sin_of(cl), sin_of(ci));
        let tl = self.terms(cl, sl);
        let ti = self.terms(ci, si);
        self.directional_diffuse_unit(cl, sl, ci, si, cos_azimuth, tl, ti)
            .0
    }

    /// [`HeTorrance::directional_diffuse`] from angles in degrees in medium N (light and view polar
    /// angles, relative azimuth with the mirror direction at 180°), keeping the digits that
    /// cosines lose near the mirror direction: s_l − s_i = 2 cos((θ_l + θ_i)/2) sin((θ_l − θ_i)/2)
    /// and 1 + cos φ = 2 sin²((180° − φ)/2), where the angle differences are exact. Within 0.01° of
    /// the mirror at τ = 1 mm this agrees with a 40-digit reference to 1.0e-15 relative (1e-14 is
    /// tested), where [`HeTorrance::directional_diffuse`] of the rounded cosines is off by up to
    /// 3e-9: one ulp of a cosine moves the answer by up to 1e-8 there (`docs/rough.md`, "The last
    /// digits"; tests/he_torrance_digits.rs).
    ///
    /// # Edge cases
    /// Polar angles are clamped to [0°, 90°] (NaN counts as 90°); 90° is exactly grazing (ρ_dd = 0,
    /// as at cos θ = 0). A NaN or infinite azimuth counts as 0°. As
    /// [`HeTorrance::directional_diffuse`] otherwise.
    pub fn directional_diffuse_degrees(
        &self,
        light_deg: f64,
        view_deg: f64,
        azimuth_deg: f64,
    ) -> f64 {
        let (al, ai) = (unit_angle_deg(light_deg), unit_angle_deg(view_deg));
        let ((sl, cl), (si, ci)) = (sin_cos_deg(al), sin_cos_deg(ai));
        let hxy2 = hxy2_of(
            sl,
            si,
            sine_difference_deg(al, ai),
            one_plus_cos_deg(azimuth_deg),
        );
        let (tl, ti) = (self.terms(cl, sl), self.terms(ci, si));
        let (unit, cos_b) = self.unit_from_hxy2(cl, ci, hxy2, tl, ti);
        if unit == 0.0 {
            0.0
        } else {
            unit * self.fresnel_reflectance(cos_b)
        }
    }

    /// ρ_dd without its Fresnel factor, and cos θ_b = |h|/2 where that factor is to be evaluated.
    #[inline]
    pub(crate) fn directional_diffuse_unit(
        &self,
        cl: f64,
        sl: f64,
        ci: f64,
        si: f64,
        cos_azimuth: f64,
        tl: DirectionTerms,
        ti: DirectionTerms,
    ) -> (f64, f64) {
        let hxy2 = hxy2_of(sl, si, sl - si, 1.0 + azimuth_cos(cos_azimuth));
        self.unit_from_hxy2(cl, ci, hxy2, tl, ti)
    }

    /// [`HeTorrance::directional_diffuse_unit`] from |h_xy|² (see [`hxy2_of`]): what a caller that
    /// holds the angles passes to keep the digits near the mirror direction.
    #[inline]
    pub(crate) fn unit_from_hxy2(
        &self,
        cl: f64,
        ci: f64,
        hxy2: f64,
        tl: DirectionTerms,
        ti: DirectionTerms,
    ) -> (f64, f64) {
        let hz = cl + ci;
        let h2 = hxy2 + hz * hz;
        let cos_b = (0.5 * h2.sqrt()).min(1.0);
        if self.sigma0 == 0.0 || cl == 0.0 || ci == 0.0 {
            return (0.0, cos_b);
        }
        let sigma = self.sigma_from(tl.k + ti.k);
        let x = self.k * sigma * hz;
        let g = x * x;
        let v_xy2 = self.k * self.k * hxy2;
        let series = directional_diffuse_series(g, 0.25 * v_xy2 * self.tau * self.tau);
        if series == 0.0 {
            return (0.0, cos_b);
        }
        let geometry = h2 / hz;
        let geometry = geometry * geometry;
        let shadowing = tl.s1 * ti.s1;
        (
            geometry * shadowing * self.d_prefactor * series / (PI * cl * ci),
            cos_b,
        )
    }

    /// The index of medium N.
    pub fn index_above(&self) -> f64 {
        self.n_above
    }
}

/// A cosine clamped to [0, 1], NaN counting as 0 (grazing), as the smooth recurrence does.
#[inline]
pub(crate) fn unit_cos(c: f64) -> f64 {
    if c >= 0.0 { c.min(1.0) } else { 0.0 }
}

/// A cosine of the azimuth clamped to [−1, 1], NaN counting as 1 (φ = 0).
#[inline]
pub(crate) fn azimuth_cos(c: f64) -> f64 {
    if c >= -1.0 {
        c.min(1.0)
    } else if c.is_nan() {
        1.0
    } else {
        -1.0
    }
}

/// sin θ = √((1 − c)(1 + c)).
#[inline]
pub(crate) fn sin_of(c: f64) -> f64 {
    ((1.0 - c) * (1.0 + c)).max(0.0).sqrt()
}

/// |h_xy|² = (s_l + s_i cos φ)² + (s_i sin φ)² = (s_l − s_i)² + 2 s_l s_i (1 + cos φ) (≥ 0), from
/// the sines, their difference and 1 + cos φ. Near the mirror direction both terms are small
/// differences: their accuracy is that of `sine_difference` and `one_plus_cos_phi`.
#[inline]
pub(crate) fn hxy2_of(sl: f64, si: f64, sine_difference: f64, one_plus_cos_phi: f64) -> f64 {
    let d = sine_difference;
    (d * d + 2.0 * sl * si * one_plus_cos_phi).max(0.0)
}

/// A polar angle in degrees clamped to [0°, 90°], NaN counting as 90° (grazing).
#[inline]
pub(crate) fn unit_angle_deg(a: f64) -> f64 {
    if a >= 0.0 {
        a.min(90.0)
    } else if a.is_nan() {
        90.0
    } else {
        0.0
    }
}

/// (sin θ, cos θ) of a clamped polar angle in degrees, exactly (1, 0) at 90° (grazing, as a
/// cosine of 0 is; cos of the rounded π/2 is 6e-17).
#[inline]
pub(crate) fn sin_cos_deg(a: f64) -> (f64, f64) {
    if a >= 90.0 {
        (1.0, 0.0)
    } else {
        a.to_radians().sin_cos()
    }
}

/// sin θ_l − sin θ_i = 2 cos((θ_l + θ_i)/2) sin((θ_l − θ_i)/2) for angles in degrees: the
/// difference of the angles is exact when they are close (Sterbenz), so this keeps full relative
/// accuracy where sin θ_l − sin θ_i of rounded sines cancels.
#[inline]
pub(crate) fn sine_difference_deg(light_deg: f64, view_deg: f64) -> f64 {
    let half_sum = (0.5 * (light_deg + view_deg)).to_radians();
    let half_difference = (0.5 * (light_deg - view_deg)).to_radians();
    2.0 * half_sum.cos() * half_difference.sin()
}

/// 1 + cos φ = 2 sin²((180° − φ)/2) for an azimuth in degrees (reduced to [0°, 360°) first; NaN
/// and ±∞ count as 0°, giving 2): 180° − φ is exact near the mirror direction, where 1 + cos φ of a
/// rounded cos φ ≈ −1 keeps only ε/(1 + cos φ) of its relative accuracy.
#[inline]
pub(crate) fn one_plus_cos_deg(azimuth_deg: f64) -> f64 {
    if !azimuth_deg.is_finite() {
        return 2.0;
    }
    let r = azimuth_deg % 360.0;
    let phi = if r < 0.0 { r + 360.0 } else { r };
    let s = (0.5 * (180.0 - phi)).to_radians().sin();
    2.0 * s * s
}

/// Above this relative tail the series summation continues (the issue asks for 1e-12; this is
/// stricter at the cost of a few terms).
const SERIES_TAIL: f64 = 1e-15;
/// Peak widths (in terms) from which the summation samples every h-th term (h = ⌊w/6⌋).
const STRIDE_FROM_WIDTH: f64 = 48.0;

/// The He–Torrance series Σ_{m≥1} gᵐe^{−g}/(m!·m)·e^{−A/m} with A = v_xy²τ²/4 (so that
/// D = (π²τ²/(4λ_N²))·this).
///
/// Summed around its peak: the terms are log-concave in m (the ratio of successive terms,
/// g·m/(m+1)²·e^{A/(m(m+1))}, falls with m), so the peak is found by bisection on the ratio and
/// the sum runs outward in both directions until a geometric bound on everything left is below
/// 1e-15 of the sum. Terms are formed relative to the peak in log space (ln of the Poisson weight
/// without cancellation, `special::ln_poisson_weight`), so nothing overflows or underflows before the
/// final scaling. When the peak is wider than 48 terms (g ≳ 2000), every h-th term is taken with
/// weight h, h = ⌊w/6⌋ (w the peak's width from the log-curvature): the terms are samples of a
/// smooth, analytic bell, for which this trapezoidal sum equals the full sum to far below rounding
/// (checked against the full sum in the tests up to g = 10⁴).
///
/// Above g = 10⁸, where the Poisson weights are a bell of relative width g^−½ ≤ 1e-4, the sum
/// is its asymptotic form E[f(M)] ≈ f(g) + g f″(g)/2 for M ~ Poisson(g) and f(m) = e^{−A/m}/m:
/// e^{−u}/g · (1 + (u² − 4u + 2)/(2g)) with u = A/g, wherever its next terms (~u⁴/(8g²)
/// relative) are below 1e-16, and at every A above g = 2⁵⁰ (where the integer peak search nears
/// its range). It is the more accurate of the two there: the summed terms' logs lose digits as
/// m grows (ln D 2e-10 off at g = 10¹⁵, against the exact expansion 1/g + 1/g² + 2/g³ of A = 0),
/// and the tests check that both agree at g = 10⁸–10⁹.
///
/// # Edge cases
/// 0 for g ≤ 0 or non-finite g or A; 0 when the peak term is below 1e-340 (it underflows).
pub fn directional_diffuse_series(g: f64, a: f64) -> f64 {
    match series_parts(g, a, -800.0) {
        Some((ln_peak, sum, stride)) if sum > 0.0 => (ln_peak.exp() * sum) * stride,
        _ => 0.0,
    }
}

/// ln of [`directional_diffuse_series`] without its underflow to 0 (−∞ for invalid g or A): what
/// a table of the series stores (`rough::fast`).
pub(crate) fn ln_directional_diffuse_series(g: f64, a: f64) -> f64 {
    match series_parts(g, a, f64::NEG_INFINITY) {
        Some((ln_peak, sum, stride)) => ln_peak + (sum * stride).ln(),
        None => f64::NEG_INFINITY,
    }
}

/// The series as (ln of its peak term, the sum relative to the peak term, the stride that
/// multiplies it), `None` for invalid g or A (see [`directional_diffuse_series`]); the sum is not
/// formed (0) when the peak's log is below `min_ln_peak`.
fn series_parts(g: f64, a: f64, min_ln_peak: f64) -> Option<(f64, f64, f64)> {
    let valid = g > 0.0 && g.is_finite() && a >= 0.0 && a.is_finite();
    if !valid {
        return None;
    }
    if g > ASYMPTOTIC_MIN_G && (g > ASYMPTOTIC_G || a <= ASYMPTOTIC_U * g * g.sqrt()) {
        let ln_d = series_asymptotic_ln(g, a);
        return Some((ln_d, if ln_d < min_ln_peak { 0.0 } else { 1.0 }, 1.0));
    }
    Some(summed_parts(g, a, min_ln_peak))
}

/// [`series_parts`] by the sum around the peak (valid g and A).
fn summed_parts(g: f64, a: f64, min_ln_peak: f64) -> (f64, f64, f64) {
    let peak = series_peak(g.ln(), a);
    let ln_term = |m: u64| {
        let mf = m as f64;
        ln_poisson_weight(m, g) - mf.ln() - a / mf
    };
    let ln_peak = ln_term(peak);
    if ln_peak < min_ln_peak {
        return (ln_peak, 0.0, 1.0);
    }
    let p = peak as f64;
    // −(ln t)'' ≈ 1/(p + ½) − 1/p² + 2A/p³ (the first two from ln m! and ln m).
    // (Positive for p ≥ 2; the stride is only considered for p ≥ 64.)
    let curvature = 1.0 / (p + 0.5) - 1.0 / (p * p) + 2.0 * a / (p * p * p);
    let width = if peak >= 64 {
        1.0 / curvature.sqrt()
    } else {
        0.0
    };
    if width >= STRIDE_FROM_WIDTH {
        let h = (width / 6.0).floor() as u64;
        return (ln_peak, strided_sum(peak, h, ln_peak, ln_term), h as f64);
    }
    (ln_peak, ratio_sum(g, a, p), 1.0)
}

/// From this g on the series is its asymptotic form where u = A/g ≤ [`ASYMPTOTIC_U`]·√g (see
/// [`directional_diffuse_series`]).
const ASYMPTOTIC_MIN_G: f64 = 1e8;
/// u/√g below which the asymptotic form's next terms, ~u⁴/(8g²) relative, are below 1e-16:
/// (8e-16)^¼.
const ASYMPTOTIC_U: f64 = 1.68e-4;
/// From this g on the series is its asymptotic form at every A (the peak index nears the range of
/// exact integer arithmetic; where u exceeds the bound above, e^{−u} is below 10^−2400).
const ASYMPTOTIC_G: f64 = 1_125_899_906_842_624.0; // 2⁵⁰

/// ln Σ_{m≥1} gᵐe^{−g}/(m!·m)·e^{−A/m} for large g: −u − ln g + ln(1 + (u² − 4u + 2)/(2g)),
/// u = A/g.
fn series_asymptotic_ln(g: f64, a: f64) -> f64 {
    let u = a / g;
    // For u ≳ √g the correction is not small, but then e^{−u} is far below any float.
    let correction = ((u * u - 4.0 * u + 2.0) / (2.0 * g)).min(1.0);
    -u - g.ln() + correction.ln_1p()
}

/// The index m ≥ 1 of the series' largest term: the first m where ln(t_{m+1}/t_m) =
/// ln g + ln m − 2 ln(m + 1) + A/(m(m + 1)) (decreasing in m) is ≤ 0, by doubling then bisection.
fn series_peak(ln_g: f64, a: f64) -> u64 {
    let log_ratio = |m: f64| ln_g + m.ln() - 2.0 * (m + 1.0).ln() + a / (m * (m + 1.0));
    if log_ratio(1.0) <= 0.0 {
        return 1;
    }
    let mut hi: u64 = 2;
    while log_ratio(hi as f64) > 0.0 && hi < (1u64 << 62) {
        hi *= 2;
    }
    let mut lo = hi / 2; // log_ratio(lo) > 0
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if log_ratio(mid as f64) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// Σ over every h-th term from the peak outward, relative to the peak term (whose log is
/// `ln_peak`), each direction until a geometric bound on the rest is below [`SERIES_TAIL`] of the
/// sum.
fn strided_sum(peak: u64, h: u64, ln_peak: f64, ln_term: impl Fn(u64) -> f64) -> f64 {
    let mut sum = 1.0;
    // Upward.
    let mut prev = 1.0;
    let mut m = peak;
    loop {
        m += h;
        let t = (ln_term(m) - ln_peak).exp();
        let r = t / prev;
        if r < 1.0 && t / (1.0 - r) <= SERIES_TAIL * sum {
            sum += t;
            break;
        }
        sum += t;
        prev = t;
    }
    // Downward.
    let mut prev = 1.0;
    let mut m = peak;
    while m > h {
        m -= h;
        let t = (ln_term(m) - ln_peak).exp();
        let r = t / prev;
        sum += t;
        if r < 1.0 && t / (1.0 - r) <= SERIES_TAIL * sum {
            break;
        }
        prev = t;
    }
    sum
}

/// Σ over every term from the peak `p` outward, relative to the peak term, by the exact ratio of
/// successive terms, each direction until a geometric bound on the rest is below
/// [`SERIES_TAIL`] of the sum (or the terms underflow).
fn ratio_sum(g: f64, a: f64, p: f64) -> f64 {
    let mut sum = 1.0;
    let mut t = 1.0;
    let mut m = p;
    loop {
        let r = g * m / ((m + 1.0) * (m + 1.0)) * (a / (m * (m + 1.0))).exp();
        t *= r;
        m += 1.0;
        sum += t;
        // Later ratios are smaller than r: the rest is below t·r/(1 − r).
        if r < 1.0 && t * r / (1.0 - r) <= SERIES_TAIL * sum {
            break;
        }
        if t == 0.0 {
            break;
        }
    }
    let mut t = 1.0;
    let mut m = p;
    while m > 1.0 {
        // t_{m−1}/t_m = m²/(g(m − 1))·e^{−A/((m−1)m)}.
        let r = m * m / (g * (m - 1.0)) * (-a / ((m - 1.0) * m)).exp();
        t *= r;
        m -= 1.0;
        sum += t;
        if r < 1.0 && t * r / (1.0 - r) <= SERIES_TAIL * sum {
            break;
        }
        if t == 0.0 {
            break;
        }
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Cosines from 0 to 1 leaning toward grazing (as in tests/rough.rs).
    fn cosines() -> Vec<f64> {
        let mut v: Vec<f64> = (0..=18)
            .map(|i| (i as f64 * 5.0f64).to_radians().cos())
            .collect();
        v.extend([0.0, 1e-300, 1e-12, 1e-6, 1e-3, 0.02, 0.999_999]);
        v
    }

    /// The asymptotic form of the series agrees with the sum where both are accurate (g = 10⁸–10⁹,
    /// u within the bound), with the exact expansion 1/g + 1/g² + 2/g³ at A = 0, and stays finite
    /// beyond the integer peak search (before it, g > 2⁶² stopped the search at m = 2⁶² and the
    /// strided sum then ran without end: a rough film of n = 10⁶, σ₀ = 10⁹ nm built for minutes).
    #[test]
    fn the_series_asymptotic_form_matches_the_sum_and_the_exact_expansion() {
        for &g in &[1.0000001e8, 3e8, 1e9] {
            for &u in &[0.0, 1e-3, 0.5, 1.0, 1.6] {
                let a = u * g;
                assert!(a <= ASYMPTOTIC_U * g * g.sqrt());
                let (ln_peak, sum, stride) = summed_parts(g, a, f64::NEG_INFINITY);
                let summed = ln_peak + (sum * stride).ln();
                let asym = ln_directional_diffuse_series(g, a);
                assert_eq!(asym, series_asymptotic_ln(g, a));
                assert!(
                    (summed - asym).abs() <= 1e-12,
                    "g = {g:e}, u = {u}: summed {summed} vs asymptotic {asym}"
                );
            }
        }
        for &g in &[1.0000001e8, 1e12, ASYMPTOTIC_G, 1e19, 1.7e27, 1e38] {
            let exact = (1.0 / g) * (1.0 + 1.0 / g + 2.0 / (g * g));
            let d = directional_diffuse_series(g, 0.0);
            // exp of ln D (|ln D| up to 88): a few ulp of ln D, relative.
            assert!(
                (d - exact).abs() <= 2e-14 * exact,
                "g = {g:e}: {d} vs {exact}"
            );
            // (At g = 10⁸ and u ≫ √g the peak moves above g: the sum holds, not this lead term.)
            let us: &[f64] = if g >= 1e12 {
                &[1.0, 100.0, 1e6]
            } else {
                &[1.0, 100.0]
            };
            for &u in us {
                let ln_d = ln_directional_diffuse_series(g, u * g);
                let lead = -u - g.ln();
                assert!(
                    (ln_d - lead).abs() <= 1e-3 * lead.abs(),
                    "g = {g:e}: {ln_d}"
                );
            }
        }
    }

    #[test]
    fn z0_root_satisfies_its_equation_to_1e12() {
        for &(sigma0, tau) in &[
            (25.0, 300.0),
            (50.0, 300.0),
            (1e-3, 300.0),
            (1000.0, 10.0),
            (5.0, 1e4),
            (300.0, 300.0),
        ] {
            let ht = HeTorrance::new(sigma0, tau, 1.4, Complex64::new(1.0, 6.9), 550.0).unwrap();
            for &cl in &cosines() {
                for &ci in &cosines() {
                    let z0 = ht.z0_nm(cl, ci);
                    let k = ht.k_sum(cl, ci);
                    assert!(z0.is_finite() || k.is_infinite(), "z0 = {z0} for K = {k}");
                    if !k.is_finite() || k == 0.0 {
                        continue;
                    }
                    let lhs = SQRT_FRAC_PI_2 * z0;
                    let rhs = 0.25 * sigma0 * k * (-(z0 * z0) / (2.0 * sigma0 * sigma0)).exp();
                    assert!(
                        (lhs - rhs).abs() <= 1e-12 * lhs,
                        "σ0={sigma0} τ={tau} cl={cl} ci={ci}: {lhs} vs {rhs}"
                    );
                    // σ = σ₀/√(1 + (z₀/σ₀)²).
                    let sigma = ht.effective_roughness_nm(cl, ci);
                    let want = sigma0 / (1.0 + (z0 / sigma0).powi(2)).sqrt();
                    assert!((sigma - want).abs() <= 1e-13 * sigma0);
                }
            }
        }
        // The scaled root u·e^{u²/2} = b over the whole range of b.
        for e in -300..=300 {
            let b = 10f64.powi(e);
            let u = z0_ratio(b);
            let resid = (u.ln() + 0.5 * u * u - b.ln()).abs();
            assert!(resid <= 1e-12, "b = {b:e}: u = {u}, residual {resid:e}");
        }
        assert_eq!(z0_ratio(0.0), 0.0);
        assert_eq!(z0_ratio(f64::INFINITY), f64::INFINITY);
    }
}
