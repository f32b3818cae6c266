//! BSDFs for path tracers: the value f(ωo, ωi), a sampled direction with its pdf, and the pdf of
//! a given direction, for a film evaluated at a few "hero" wavelengths per call.
//!
//! Three models share the [`Bsdf`] interface, each built once from a [`crate::Stack`] over a
//! prepared wavelength range (as [`crate::Coating`], 360–830 nm by default):
//! - [`smooth::SmoothFilm`]: the paper's Eq. 7, a delta reflection of weight k_r = R and, on a
//!   transparent substrate, a delta transmission of weight k_t along the refracted direction;
//! - [`he_torrance::HeTorranceFilm`]: the paper's Eq. 8 on a rough substrate, the rough specular
//!   k_r (Eqs. 9–10) as a delta plus the diffuse BRDF k_d (Eqs. 15–17) as a continuous lobe;
//! - [`microfacet::MicrofacetFilm`]: GGX microfacets whose Fresnel term is the film's R at the
//!   microfacet normal (beyond the paper).
//!
//! # Conventions (`docs/bsdf.md` has the whole list)
//! - Directions are vectors in the local shading frame (z = the surface normal), both pointing
//!   away from the surface point. They need not be normalised (they are, inside); a zero or
//!   non-finite direction is degenerate.
//! - Reflection has ωo and ωi on the same side; transmission on opposite sides. ωo with z < 0
//!   is light arriving from inside the substrate (the film seen through the reversed stack).
//! - f is in 1/sr and excludes the cosine: a renderer weights a continuous sample by
//!   f·|cos θi|/pdf.
//! - [`Bsdf::eval`] and [`Bsdf::pdf`] cover the continuous lobes only (a delta lobe has no value
//!   at a given direction). A sample's pdf is the density per unit solid angle of the direction
//!   drawn times the probability of choosing its lobe; a delta sample reports its weight (k_r or
//!   k_t) as f and its lobe's selection probability as pdf ([`Sample::is_delta`]), so its
//!   throughput is f/pdf.
//! - u₀ chooses the lobe, u₁ and u₂ the direction.
//! - A direction no lobe can produce gives f = 0 and pdf = 0; a degenerate input gives no sample
//!   (`None`) — never NaN.
//! - Wavelengths outside the prepared range, cos θ and thickness scales follow the per-hit policy
//!   of [`crate::coating`] (clamped; never a panic). Only an output slice whose length differs
//!   from [`Hit::wavelengths_nm`] panics.

#[cfg(not(feature = "std"))]
use crate::float::Sqrt;

pub mod he_torrance;
pub mod microfacet;
pub mod smooth;

/// A direction in the local shading frame (x, y tangent, z the normal).
pub type Vec3 = [f64; 3];

/// What a BSDF call needs to know about one hit besides its directions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit<'a> {
    /// The vacuum wavelengths in nm at which to evaluate (hero wavelengths: any number; 4 is the
    /// common case). Every output slice of a call has this length.
    pub wavelengths_nm: &'a [f64],
    /// Every layer thickness is multiplied by this (1 = the stack's own; see
    /// [`crate::Coating::reflectance_scaled`]): a thickness texture, a draining soap film.
    pub thickness_scale: f64,
}

impl<'a> Hit<'a> {
    /// A hit at these wavelengths with the stack's own thicknesses.
    pub fn new(wavelengths_nm: &'a [f64]) -> Self {
        Self {
            wavelengths_nm,
            thickness_scale: 1.0,
        }
    }

    /// The same hit with every layer thickness scaled by `scale`.
    pub fn with_thickness_scale(self, scale: f64) -> Self {
        Self {
            thickness_scale: scale,
            ..self
        }
    }
}

/// Which quantity a path carries through a transmission (pbrt-v4's `TransportMode`): radiance
/// is compressed by (η_o/η_i)² on crossing into ωo's medium from ωi's, importance (and flux) is
/// not. Reflection weights are the same in both.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Transport {
    /// Radiance (paths from the camera): a transmission weight k_t carries (n_o/n_i)², n_o the
    /// index on ωo's side and n_i on ωi's.
    #[default]
    Radiance,
    /// Importance (paths from the lights, photons): the transmission weight is k_t itself.
    Importance,
}

/// Which lobe a sample came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Lobe {
    /// The delta reflection in the mirror direction.
    DeltaReflection,
    /// The delta transmission along the refracted direction.
    DeltaTransmission,
    /// A continuous reflection lobe (He–Torrance k_d, GGX).
    Reflection,
}

/// A sampled direction (see the module's conventions for f and pdf).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// The direction drawn, unit length, in the local frame.
    pub wi: Vec3,
    /// For a continuous lobe, the density per unit solid angle of `wi` times the probability of
    /// choosing the lobe; for a delta lobe, the probability of choosing it.
    pub pdf: f64,
    /// The lobe `wi` came from.
    pub lobe: Lobe,
}

impl Sample {
    /// Whether the sample is from a delta lobe (f is then its weight, not a density).
    pub fn is_delta(&self) -> bool {
        matches!(self.lobe, Lobe::DeltaReflection | Lobe::DeltaTransmission)
    }
}

/// The directions of the delta lobes at one ωo ([`Bsdf::deltas`]); `None` where the lobe is
/// absent (no transmission into an opaque substrate, total internal reflection, a degenerate ωo).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DeltaDirections {
    /// The mirror direction, where a delta reflection exists.
    pub reflection: Option<Vec3>,
    /// The refracted direction, where a delta transmission exists.
    pub transmission: Option<Vec3>,
}

/// The interface every film BSDF offers (pbrt-v4's `f` / `Sample_f` / `PDF`, Mitsuba's `eval` /
/// `sample` / `pdf`), per hit at [`Hit::wavelengths_nm`].
pub trait Bsdf {
    /// f(ωo, ωi) of the continuous lobes per wavelength, in 1/sr without the cosine, into `f`.
    ///
    /// # Panics
    /// If `f.len() != hit.wavelengths_nm.len()`.
    fn eval(&self, hit: &Hit<'_>, wo: Vec3, wi: Vec3, f: &mut [f64]);

    /// The density per unit solid angle with which [`Bsdf::sample`] draws `wi` from its continuous
    /// lobes (times their selection probability); 0 where no continuous lobe reaches.
    fn pdf(&self, hit: &Hit<'_>, wo: Vec3, wi: Vec3) -> f64;

    /// A direction drawn from the lobes with the numbers `u` ∈ [0, 1)³, with f per wavelength
    /// written into `f` (a delta lobe's weight, or the continuous lobes' f at the direction);
    /// `None` for a degenerate ωo or where nothing is sampled (`f` is then zeroed).
    ///
    /// # Panics
    /// If `f.len() != hit.wavelengths_nm.len()`.
    fn sample(&self, hit: &Hit<'_>, wo: Vec3, u: [f64; 3], f: &mut [f64]) -> Option<Sample>;

    /// Every delta lobe at once, for Whitted-style renderers: the weights k_r and k_t per
    /// wavelength into `reflection` and `transmission` (zero where a lobe is absent) and the
    /// directions.
    ///
    /// # Panics
    /// If either slice's length differs from `hit.wavelengths_nm.len()`.
    fn deltas(
        &self,
        hit: &Hit<'_>,
        wo: Vec3,
        reflection: &mut [f64],
        transmission: &mut [f64],
    ) -> DeltaDirections;

    /// The prepared wavelength range in nm (wavelengths outside it are clamped to it).
    fn range_nm(&self) -> (f64, f64);
}

/// `w` normalised, or `None` if it is zero, non-finite or too small or large to normalise. A
/// vector already of unit length to rounding (|w|² within 4ε of 1) is returned as it is, so that
/// `unit` is idempotent: `eval` and `pdf` at a sampled direction see exactly its bits (a
/// renormalised copy differed by an ulp, which moved a GGX f of 2.5e-34 to 0; `bsdf` fuzz target).
#[inline]
pub fn unit(w: Vec3) -> Option<Vec3> {
    let n2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    if (n2 - 1.0).abs() <= 4.0 * f64::EPSILON {
        return Some(w);
    }
    if !(n2.is_finite() && n2 > 1e-200) {
        return None;
    }
    let inv = 1.0 / n2.sqrt();
    Some([w[0] * inv, w[1] * inv, w[2] * inv])
}

/// The mirror direction of `w` about the normal (z): (−x, −y, z).
#[inline]
pub fn mirror(w: Vec3) -> Vec3 {
    [-w[0], -w[1], w[2]]
}

/// The cosine of the relative azimuth between `wo` and `wi` in the paper's convention (the mirror
/// direction of `wi` is at φ = 180°, cos φ = −1); 1 where either is along the normal (the
/// azimuth is then undefined and no model depends on it).
#[inline]
pub fn cos_azimuth(wo: Vec3, wi: Vec3) -> f64 {
    let d = wo[0] * wi[0] + wo[1] * wi[1];
    let n2 = (wo[0] * wo[0] + wo[1] * wo[1]) * (wi[0] * wi[0] + wi[1] * wi[1]);
    if n2 > 0.0 && n2.is_finite() {
        (d / n2.sqrt()).clamp(-1.0, 1.0)
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_rejects_degenerate_directions() {
        assert_eq!(unit([0.0, 0.0, 0.0]), None);
        assert_eq!(unit([f64::NAN, 0.0, 1.0]), None);
        assert_eq!(unit([f64::INFINITY, 0.0, 1.0]), None);
        let u = unit([3.0, 0.0, 4.0]).unwrap();
        assert!((u[0] - 0.6).abs() < 1e-15 && (u[2] - 0.8).abs() < 1e-15);
    }

    #[test]
    fn mirror_direction_is_at_azimuth_180() {
        let wi = unit([0.3, -0.4, 0.5]).unwrap();
        assert!((cos_azimuth(mirror(wi), wi) + 1.0).abs() < 1e-15);
        assert!((cos_azimuth(wi, wi) - 1.0).abs() < 1e-15);
        assert_eq!(cos_azimuth([0.0, 0.0, 1.0], wi), 1.0);
    }
}
