//! Rough substrates under smooth films: the paper's Sec. 4.2 (Eqs. 8–17) with the He–Torrance
//! model at the substrate interface, as pinned down in issue 5.
//!
//! H. Hirayama, K. Kaneda, H. Yamashita, Y. Monden, *An Accurate Illumination Model for Objects
//! Coated with Multilayer Films*, Eurographics 2000, Sec. 4.2; X. D. He, K. E. Torrance,
//! F. X. Sillion, D. P. Greenberg, *A Comprehensive Physical Model for Light Reflection*,
//! SIGGRAPH 1991.
//!
//! Only the interface between medium N (the last layer, or the ambient medium when N = 0) and the
//! substrate is rough (rms height σ₀, correlation length τ); every boundary above it is smooth.
//! A renderer asks for two things (Eq. 8):
//! - [`RoughSample::kr`]: the specular reflectance k_r for a view direction, from the rough
//!   specular composite γ_s (Eqs. 9–10, Eq. 5);
//! - [`RoughSample::kd`]: the diffuse BRDF k_d (1/sr, in the ambient medium) for a light and a view
//!   direction, from the diffuse composite γ_d (Eqs. 15–17), in one of three [`DiffuseForm`]s.
//!
//! Directions are given by cos θ in the ambient medium and the cosine of the relative azimuth φ
//! between the view and the light (the mirror direction of the light is at φ = 180°, cos φ = −1);
//! Snell's law carries them into every medium (s = n₀ sin θ, same azimuth).
//!
//! # Example
//! ```
//! use multifilm::rough::{DiffuseForm, RoughPlan, RoughSample};
//! use multifilm::{Layer, Material, Roughness, Stack};
//! // The paper's Teapot stack (Table 1, constant indices) on a rough aluminium substrate.
//! let d = |n: f64| Material::constant(n, 0.0).unwrap();
//! let stack = Stack::with_ambient_index(
//!     1.0,
//!     vec![
//!         Layer::new(d(1.4), 1000.0),
//!         Layer::new(Material::constant(0.05, 3.3)?, 5.0),
//!         Layer::new(d(1.4), 1000.0),
//!     ],
//!     Material::constant(1.0, 6.9)?,
//! )?
//! .with_roughness(Roughness::new(50.0, 300.0)?)?;
//! let s = RoughSample::from_stack(&stack, 550.0)?;
//! let (cos_light, cos_view) = (30f64.to_radians().cos(), 40f64.to_radians().cos());
//! let kr = s.kr(cos_view);
//! let kd = s.kd(cos_light, cos_view, -1.0, DiffuseForm::default()); // near the mirror direction
//! assert!(kr > 0.0 && kr < 1.0 && kd > 0.0);
//! // The default form is reciprocal.
//! let swapped = s.kd(cos_view, cos_light, -1.0, DiffuseForm::Reciprocal);
//! assert!((kd - swapped).abs() <= 1e-12 * kd);
//! // Batched over wavelengths, without allocation in the call.
//! let plan = RoughPlan::new(&stack, &[450.0, 550.0, 650.0])?;
//! let mut out = [0.0; 3];
//! plan.kd_into(cos_light, cos_view, -1.0, DiffuseForm::Reciprocal, &mut out);
//! assert_eq!(out[1], kd);
//! # Ok::<(), multifilm::Error>(())
//! ```
//!
//! # Edge cases
//! - A direction evanescent in medium N (total internal reflection above the rough interface)
//!   carries no light to it: its roughness attenuation in the specular seed is 1, and k_d = 0.
//! - Known limit of the model: where medium N has a critical angle (n₀ > n_N), k_r jumps there.
//!   Just below it the direction in medium N is near grazing, S1 → 0 and the specular seed goes
//!   to 0; just beyond it the direction is evanescent and the seed is the full Fresnel r_{N+1}.
//!   This is the model as specified, not smoothed over.
//! - k_r runs the smooth path's recurrence with the rough seed (singular and thin layers by their
//!   characteristic matrix), so at σ₀ = 0 it equals [`SampledStack::evaluate`]'s R bit for bit.
//! - For k_d, a layer j < N+1 with a real index whose q_j is within 1e-5·n_j of 0 (its critical
//!   angle), under a medium of a different index, makes the diffuse product a 0/0 form; there the
//!   Snell invariant is moved to |q_j| = 1e-5·n_j on the same side (a change of s by 5e-11
//!   relative; the crate's step module names this policy).
//! - A medium whose index equals the ambient one exactly takes q = q₀ = n₀ cos θ₀, and a boundary
//!   whose denominator vanishes or underflows is absent, so an index-matched layer changes nothing,
//!   even at cos θ = 1e-300. Zero-thickness layers are absent too, except layer N (the medium the
//!   roughness model lives in).
//! - Toward a grazing view (or light) ρ_dd falls only slowly (σ shrinks like 1/√(ln(1/cos θ))), and
//!   is 0 at exactly cos θ = 0.
//! - Cosines are clamped to [0, 1] (cos φ to [−1, 1]); a NaN cosine counts as grazing (cos φ: as
//!   φ = 0). Results are finite and ≥ 0 for every valid stack and every input.

pub mod albedo;
pub mod fast;
pub mod he_torrance;
mod special;

#[cfg(not(feature = "std"))]
use crate::float::FloatFuncs;
use crate::prelude::*;
use num_complex::Complex64;

use crate::error::Result;
use crate::step::{self, Absent, Arith, Cx, Exact, Incidence, Medium};
use crate::{Polarized, Roughness, SampledStack, Stack};
pub use he_torrance::HeTorrance;

/// Which form of the diffuse composite (Eqs. 16–17) to evaluate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
#[non_exhaustive]
pub enum DiffuseForm {
    /// The reciprocal form (the default): [`DiffuseForm::EnergyConsistent`]'s radiometric factor,
    /// and at each boundary both directions' multiple-reflection denominators — the light's
    /// (as in Eq. 16) and also the view direction's,
    /// |1 + r_j(θ_{i,j−1}) γ_s,below(θ_{i,j}) e^{2iφ_{i,j}}|². Swapping light and view leaves k_d
    /// unchanged.
    #[default]
    Reciprocal,
    /// The energy-consistent form: Eq. 16's structure (light-side denominators only) with the
    /// radiometric factor (n_{j−1}/n_j)·√(q_j(i) q_j(l) / (q_{j−1}(i) q_{j−1}(l))) in place of
    /// q_j(i)/q_{j−1}(i). Not reciprocal.
    EnergyConsistent,
    /// The paper's form: Eqs. 16–17 taken literally, with the factor q_j(i)/q_{j−1}(i)
    /// (q = ñ cos θ). Neither reciprocal nor energy-conserving (docs/rough.md).
    PaperEq17,
}

/// k_d per polarization in all three [`DiffuseForm`]s (they share nearly all the work).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DiffuseTerms {
    /// [`DiffuseForm::Reciprocal`].
    pub reciprocal: Polarized<f64>,
    /// [`DiffuseForm::EnergyConsistent`].
    pub energy_consistent: Polarized<f64>,
    /// [`DiffuseForm::PaperEq17`].
    pub paper_eq17: Polarized<f64>,
}

impl DiffuseTerms {
    /// The terms of one form.
    pub fn get(&self, form: DiffuseForm) -> Polarized<f64> {
        match form {
            DiffuseForm::Reciprocal => self.reciprocal,
            DiffuseForm::EnergyConsistent => self.energy_consistent,
            DiffuseForm::PaperEq17 => self.paper_eq17,
        }
    }
}

/// A rough-substrate stack at one vacuum wavelength: k_r and k_d at any directions, infallible and
/// allocation-free.
#[derive(Debug, Clone, PartialEq)]
pub struct RoughSample {
    wavelength_nm: f64,
    n0: f64,
    /// Layers 1..N, then the substrate ([`Absent::ZeroThicknessButMediumN`]).
    media: Vec<Medium<f64>>,
    /// n_N (real).
    n_above: f64,
    interface: HeTorrance,
    /// ρ_ud = a/π.
    uniform_diffuse: f64,
}

impl RoughSample {
    /// The stack at `wavelength_nm`, with its roughness (a stack without roughness is evaluated as
    /// σ₀ = 0: k_r is then the smooth reflectance and k_d = 0).
    ///
    /// # Errors
    /// As [`Stack::sample`] (which also rejects an absorbing medium above a rough substrate).
    pub fn from_stack(stack: &Stack, wavelength_nm: f64) -> Result<Self> {
        let sampled = stack.sample(wavelength_nm)?;
        let roughness = stack.roughness().copied().unwrap_or(Roughness {
            rms_height_nm: 0.0,
            correlation_length_nm: 1.0,
            uniform_diffuse_albedo: 0.0,
        });
        Self::new(&sampled, &roughness)
    }

    /// A sampled stack with a roughness of its substrate interface.
    ///
    /// # Errors
    /// [`crate::Error::InvalidParameter`] if the medium directly above the substrate (layer N, or the
    /// ambient medium when N = 0) absorbs at this wavelength, or if the roughness is invalid.
    pub fn new(sampled: &SampledStack, roughness: &Roughness) -> Result<Self> {
        let roughness = Roughness::new(roughness.rms_height_nm, roughness.correlation_length_nm)?
            .with_uniform_diffuse_albedo(roughness.uniform_diffuse_albedo)?;
        let n_layers = sampled.layer_count();
        let wavelength_nm = sampled.wavelength_nm();
        let media = step::media(
            sampled.ambient_index(),
            sampled.pieces(),
            Absent::ZeroThicknessButMediumN,
        );
        let n_above = sampled.index_above_rough_substrate()?;
        let substrate = sampled.index(n_layers + 1);
        Ok(Self {
            wavelength_nm,
            n0: sampled.ambient_index(),
            media,
            n_above,
            interface: HeTorrance::new(
                roughness.rms_height_nm,
                roughness.correlation_length_nm,
                n_above,
                substrate,
                wavelength_nm,
            )?,
            uniform_diffuse: roughness.uniform_diffuse_albedo / core::f64::consts::PI,
        })
    }

    /// The vacuum wavelength in nm.
    pub fn wavelength_nm(&self) -> f64 {
        self.wavelength_nm
    }

    /// The He–Torrance interface (medium N over the substrate) at this wavelength.
    pub fn interface(&self) -> &HeTorrance {
        &self.interface
    }

    /// The number of layers N.
    pub fn layer_count(&self) -> usize {
        self.media.len() - 1
    }

    /// The incidence at cos θ₀, moved off a real layer's critical point if needed
    /// ([`step::nudge_off_critical`]).
    #[inline]
    fn direction(&self, cos_theta: f64) -> Incidence<f64> {
        let n0 = self.n0;
        let last = self.media.len() - 1;
        let mut upper = Complex64::new(n0, 0.0);
        let layers = self.media[..last].iter().filter(|m| m.present).map(|m| {
            let n = Complex64::from(m.n);
            (n, core::mem::replace(&mut upper, n))
        });
        step::nudge_off_critical(n0, Incidence::new(n0, cos_theta), layers)
    }

    /// q = ñ cos θ of a direction in a medium of the stack.
    #[inline]
    fn q(&self, m: &Medium<f64>, dir: &Incidence<f64>) -> Cx<f64> {
        step::wave_number::<Exact>(m.real, m, dir).0
    }

    /// (cos, sin) of a direction in medium N, or `None` if it is evanescent there.
    #[inline]
    fn in_medium_n(&self, dir: &Incidence<f64>) -> Option<(f64, f64)> {
        let last = self.media.len() - 1;
        let q = if last == 0 {
            Cx::real(dir.q0)
        } else {
            self.q(&self.media[last - 1], dir)
        };
        step::cos_in_medium(q, dir.s, self.n_above)
    }

    /// The roughness attenuation of the specular seed (Eq. 9) for a direction: S1·e^{−g/2} in
    /// medium N, and 1 when the direction is evanescent there.
    #[inline]
    fn seed_attenuation(&self, dir: &Incidence<f64>) -> f64 {
        match self.in_medium_n(dir) {
            Some((c, s)) => self.interface.specular_attenuation_cs(c, s),
            None => 1.0,
        }
    }

    /// The rough specular composite γ_s (Eqs. 9–10) per polarization, for a view direction.
    pub fn specular_amplitudes(&self, cos_view: f64) -> Polarized<Complex64> {
        self.gamma_specular(&Incidence::new(self.n0, cos_view))
            .map(Complex64::from)
    }

    /// Eq. 10: the smooth recurrence for γ — the smooth path's own, singular and thin layers by
    /// their characteristic matrix included — seeded by η_s = r_{N+1}·S1·e^{−g/2} (Eq. 9) at the
    /// rough boundary. No nudge of the direction: at σ₀ = 0 (S1·e^{−g/2} = 1) this is the smooth
    /// γ bit for bit.
    fn gamma_specular(&self, dir: &Incidence<f64>) -> Polarized<Cx<f64>> {
        let atten = self.seed_attenuation(dir);
        let media = self.media.iter().rev().filter(|m| m.present).copied();
        crate::recurrence::run_exact_seeded::<false>(self.n0, dir, media, atten).0
    }

    /// The specular reflectance per polarization, |γ_s|² (Eq. 10, before Eq. 5's average).
    pub fn specular(&self, cos_view: f64) -> Polarized<f64> {
        let g = self.specular_amplitudes(cos_view);
        let clamp01 = |x: f64| {
            if x.is_finite() {
                x.clamp(0.0, 1.0)
            } else {
                0.0
            }
        };
        Polarized {
            s: clamp01(g.s.norm_sqr()),
            p: clamp01(g.p.norm_sqr()),
        }
    }

    /// The specular reflectance k_r = ½(|γ_s,s|² + |γ_s,p|²) (Eqs. 9, 10, 5) for a view direction.
    pub fn kr(&self, cos_view: f64) -> f64 {
        self.specular(cos_view).unpolarized()
    }

    /// k_r for a view angle in degrees.
    pub fn kr_degrees(&self, view_angle_deg: f64) -> f64 {
        self.kr(view_angle_deg.to_radians().cos())
    }

    /// k_d per polarization in the chosen form (Eqs. 15–17).
    pub fn diffuse(
        &self,
        cos_light: f64,
        cos_view: f64,
        cos_azimuth: f64,
        form: DiffuseForm,
    ) -> Polarized<f64> {
        self.diffuse_terms(cos_light, cos_view, cos_azimuth)
            .get(form)
    }

    /// The unpolarized diffuse BRDF k_d = ½(|γ_d,s|² + |γ_d,p|²) in 1/sr (Eqs. 15–17, Eq. 5), used
    /// as in Eq. 8: k_d·cos θ_l·L.
    pub fn kd(&self, cos_light: f64, cos_view: f64, cos_azimuth: f64, form: DiffuseForm) -> f64 {
        self.diffuse(cos_light, cos_view, cos_azimuth, form)
            .unpolarized()
    }

    /// k_d for angles in degrees in the ambient medium (light polar angle, view polar angle,
    /// relative azimuth with the mirror direction at 180°), keeping the digits that cosines lose
    /// near the mirror direction as [`HeTorrance::directional_diffuse_degrees`] does: |h_xy|² of
    /// the seed is formed from the sines of the angles, their difference
    /// 2 cos((θ_l + θ_i)/2) sin((θ_l − θ_i)/2) and 1 + cos φ = 2 sin²((180° − φ)/2), each carried
    /// into medium N by Snell's factor n₀/n_N (tests/he_torrance_digits.rs).
    ///
    /// # Edge cases
    /// Polar angles are clamped to [0°, 90°] (NaN counts as 90°, grazing); a NaN or infinite
    /// azimuth counts as 0°.
    pub fn kd_degrees(
        &self,
        light_angle_deg: f64,
        view_angle_deg: f64,
        azimuth_deg: f64,
        form: DiffuseForm,
    ) -> f64 {
        let (al, ai) = (
            he_torrance::unit_angle_deg(light_angle_deg),
            he_torrance::unit_angle_deg(view_angle_deg),
        );
        let ((sl, cl), (si, ci)) = (he_torrance::sin_cos_deg(al), he_torrance::sin_cos_deg(ai));
        let snell = self.n0 / self.n_above;
        let hxy2 = he_torrance::hxy2_of(
            snell * sl,
            snell * si,
            snell * he_torrance::sine_difference_deg(al, ai),
            he_torrance::one_plus_cos_deg(azimuth_deg),
        );
        self.diffuse_terms_with(cl, ci, Seed::Hxy2(hxy2))
            .get(form)
            .unpolarized()
    }

    /// The diffuse seed η_d² = ρ_dd + ρ_ud (Eq. 15) at the directions in medium N ((cos, sin) and
    /// the He–Torrance terms of each).
    #[inline]
    fn seed_diffuse(
        &self,
        (cl, sl): (f64, f64),
        (ci, si): (f64, f64),
        tl: he_torrance::DirectionTerms,
        ti: he_torrance::DirectionTerms,
        cos_azimuth: f64,
    ) -> f64 {
        let (unit, cos_b) =
            self.interface
                .directional_diffuse_unit(cl, sl, ci, si, cos_azimuth, tl, ti);
        let rho_dd = if unit == 0.0 {
            0.0
        } else {
            unit * self.interface.fresnel_reflectance(cos_b)
        };
        rho_dd + self.uniform_diffuse
    }

    /// [`RoughSample::seed_diffuse`] from |h_xy|² computed by the caller (see [`Seed`]).
    #[inline]
    fn seed_diffuse_hxy2(
        &self,
        (cl, ci): (f64, f64),
        hxy2: f64,
        tl: he_torrance::DirectionTerms,
        ti: he_torrance::DirectionTerms,
    ) -> f64 {
        let (unit, cos_b) = self.interface.unit_from_hxy2(cl, ci, hxy2, tl, ti);
        let rho_dd = if unit == 0.0 {
            0.0
        } else {
            unit * self.interface.fresnel_reflectance(cos_b)
        };
        rho_dd + self.uniform_diffuse
    }

    /// k_d per polarization in all three forms (Eqs. 15–17).
    ///
    /// The diffuse composite is a product over the boundaries j = N..1, so k_d = |γ_d|² is
    /// accumulated as a product of squared moduli: η_d² (Eq. 15) times, per boundary, |Γ_j|²
    /// divided by the light direction's |1 + r_j γ_s,below e^{2iφ_{l,j}}|² (Eq. 16) — and, for
    /// [`DiffuseForm::Reciprocal`], by the view direction's as well. The radiometric factor uses
    /// moduli, |n_{j−1}/n_j|·√(|q_j(i) q_j(l)| / |q_{j−1}(i) q_{j−1}(l)|), which is the issue's factor
    /// for real media and telescopes over absorbing layers to (n₀/n_N)·√(q_N(i)q_N(l)/(q_0(i)q_0(l))).
    pub fn diffuse_terms(&self, cos_light: f64, cos_view: f64, cos_azimuth: f64) -> DiffuseTerms {
        self.diffuse_terms_with(cos_light, cos_view, Seed::CosAzimuth(cos_azimuth))
    }

    /// [`RoughSample::diffuse_terms`] with the azimuth given as a [`Seed`].
    fn diffuse_terms_with(&self, cos_light: f64, cos_view: f64, azimuth: Seed) -> DiffuseTerms {
        let light = self.direction(cos_light);
        let view = self.direction(cos_view);
        // Either direction evanescent in medium N: no light reaches the rough interface, k_d = 0.
        let (Some(ml), Some(mi)) = (self.in_medium_n(&light), self.in_medium_n(&view)) else {
            return DiffuseTerms::default();
        };
        let tl = self.interface.terms(ml.0, ml.1);
        let ti = self.interface.terms(mi.0, mi.1);
        let seed = match azimuth {
            Seed::CosAzimuth(cos_azimuth) => self.seed_diffuse(ml, mi, tl, ti, cos_azimuth),
            Seed::Hxy2(hxy2) => self.seed_diffuse_hxy2((ml.0, mi.0), hxy2, tl, ti),
        };
        if seed == 0.0 {
            return DiffuseTerms::default();
        }
        self.diffuse_product(&light, &view, (ml, mi), (tl, ti), seed)
    }

    /// The boundary product of k_d in the reciprocal form without the He–Torrance seed (Eq. 16
    /// with η_d² = 1): per polarization, Φ(l)·Φ(v) of the factorisation k_d = η_d²·½Σ Φ(l)Φ(v)
    /// (`bsdf::he_torrance`); 0 if either direction is evanescent in medium N.
    pub(crate) fn reciprocal_product(&self, cos_light: f64, cos_view: f64) -> Polarized<f64> {
        let light = self.direction(cos_light);
        let view = self.direction(cos_view);
        let (Some(ml), Some(mi)) = (self.in_medium_n(&light), self.in_medium_n(&view)) else {
            return Polarized::both(0.0);
        };
        let tl = self.interface.terms(ml.0, ml.1);
        let ti = self.interface.terms(mi.0, mi.1);
        self.diffuse_product(&light, &view, (ml, mi), (tl, ti), 1.0)
            .reciprocal
    }

    /// The diffuse product of Eq. 16 from the seed η_d² (see [`RoughSample::diffuse_terms`]).
    fn diffuse_product(
        &self,
        light: &Incidence<f64>,
        view: &Incidence<f64>,
        (ml, mi): ((f64, f64), (f64, f64)),
        (tl, ti): (he_torrance::DirectionTerms, he_torrance::DirectionTerms),
        seed: f64,
    ) -> DiffuseTerms {
        let (light, view) = (*light, *view);
        let atten = (
            self.interface.specular_attenuation_terms(ml.0, tl),
            self.interface.specular_attenuation_terms(mi.0, ti),
        );
        let mut acc = DiffuseProduct::new(seed);
        let last = self.media.len() - 1;
        let mut lo = &self.media[last];
        let mut q_lo = (self.q(lo, &light), self.q(lo, &view));
        // The media above the substrate, bottom-up, then the ambient (None).
        let above = self.media[..last].iter().rev().filter(|m| m.present);
        for hi in above.map(Some).chain(core::iter::once(None)) {
            let q_hi = match hi {
                Some(m) => (self.q(m, &light), self.q(m, &view)),
                None => (Cx::real(light.q0), Cx::real(view.q0)),
            };
            if acc.seeded {
                let n_hi = hi.map_or(Complex64::new(self.n0, 0.0), |m| m.n.into());
                acc.boundary(lo, n_hi, q_hi, q_lo);
            } else {
                // Boundary N+1, the rough one: the specular seeds (Eq. 9).
                acc.seed(lo, q_hi, q_lo, atten);
            }
            let Some(m) = hi else { break };
            lo = m;
            q_lo = q_hi;
        }
        let finite = |p: Polarized<f64>| p.map(|x| if x.is_finite() { x.max(0.0) } else { 0.0 });
        DiffuseTerms {
            reciprocal: finite(acc.reciprocal),
            energy_consistent: finite(acc.energy),
            paper_eq17: finite(acc.paper),
        }
    }
}

/// How the diffuse seed gets the relative azimuth of the light and the view.
#[derive(Clone, Copy)]
enum Seed {
    /// From cos φ (and the sines in medium N).
    CosAzimuth(f64),
    /// From |h_xy|² in medium N, formed by a caller that keeps the digits near the mirror
    /// direction ([`RoughSample::kd_degrees`]).
    Hxy2(f64),
}

/// The running product of the diffuse composite (Eq. 16) for a light and a view direction: γ_s
/// below the current boundary for each, and k_d per polarization in the three forms.
struct DiffuseProduct {
    seeded: bool,
    /// γ_s of the light and view directions at the bottom of the current medium.
    gamma: (Polarized<Cx<f64>>, Polarized<Cx<f64>>),
    reciprocal: Polarized<f64>,
    energy: Polarized<f64>,
    paper: Polarized<f64>,
}

impl DiffuseProduct {
    fn new(seed: f64) -> Self {
        let zero = Polarized::both(Cx::new(0.0, 0.0));
        Self {
            seeded: false,
            gamma: (zero, zero),
            reciprocal: Polarized::both(seed),
            energy: Polarized::both(seed),
            paper: Polarized::both(seed),
        }
    }

    /// The rough boundary N+1 below medium N: γ_s = r_{N+1}·S1·e^{−g/2} (Eq. 9) per direction.
    fn seed(
        &mut self,
        sub: &Medium<f64>,
        q_hi: (Cx<f64>, Cx<f64>),
        q_lo: (Cx<f64>, Cx<f64>),
        atten: (f64, f64),
    ) {
        let rl = step::fresnel::<Exact>(q_hi.0, q_lo.0, sub).0;
        let ri = step::fresnel::<Exact>(q_hi.1, q_lo.1, sub).0;
        self.gamma = (rl.map(|r| r.scale(atten.0)), ri.map(|r| r.scale(atten.1)));
        self.seeded = true;
    }

    /// A smooth boundary at the top of medium `lo` (Eq. 16): each direction's γ_s crosses it by
    /// the step (its τ with T = 1 is t_j/(1 + r_j γ_s e^{2iφ_j})), and the forms multiply
    /// |τ|² and |t|² with the radiometric factors. The moduli form |n_{j−1}/n_j|·√(|q_j(i) q_j(l)|
    /// / |q_{j−1}(i) q_{j−1}(l)|), the issue's factor for real media, which telescopes over
    /// absorbing layers to (n₀/n_N)·√(q_N(i)q_N(l)/(q_0(i)q_0(l))).
    fn boundary(
        &mut self,
        lo: &Medium<f64>,
        n_hi: Complex64,
        q_hi: (Cx<f64>, Cx<f64>),
        q_lo: (Cx<f64>, Cx<f64>),
    ) {
        let one = Polarized::both(Cx::new(1.0, 0.0));
        let (el1, el2) = step::phase::<Exact>(true, q_lo.0.scale(lo.k0d));
        let (ei1, ei2) = step::phase::<Exact>(true, q_lo.1.scale(lo.k0d));
        let at_top = |g: Polarized<Cx<f64>>, e2: Cx<f64>| g.map(|x| Exact::mul(x, e2));
        let (gl, tl) =
            step::cross::<Exact, true>(q_hi.0, q_lo.0, lo, at_top(self.gamma.0, el2), one);
        let (gi, ti) =
            step::cross::<Exact, true>(q_hi.1, q_lo.1, lo, at_top(self.gamma.1, ei2), one);
        let ti_plain = step::fresnel::<Exact>(q_hi.1, q_lo.1, lo).1;
        self.gamma = (gl, gi);
        let absorb = Exact::norm_sqr(el1) * Exact::norm_sqr(ei1);
        let index_ratio = (n_hi / Complex64::from(lo.n)).norm_sqr();
        let ratio = |lo: Cx<f64>, hi: Cx<f64>| {
            if hi == Cx::new(0.0, 0.0) {
                0.0
            } else {
                Complex64::from(lo).norm() / Complex64::from(hi).norm()
            }
        };
        let (ql_ratio, qi_ratio) = (ratio(q_lo.0, q_hi.0), ratio(q_lo.1, q_hi.1));
        // Born & Wolf's |t_p|² is the step's times |ñ_hi/ñ_lo|² (see `step::cross`).
        let bw = Polarized {
            s: 1.0,
            p: index_ratio,
        };
        let n2 = |x: Cx<f64>| Exact::norm_sqr(x);
        let pol = |tl: Cx<f64>, ti: Cx<f64>, ti_plain: Cx<f64>, bw: f64| {
            let (tl2, ti2, ti_plain2) = (n2(tl) * bw, n2(ti) * bw, n2(ti_plain) * bw);
            let common = index_ratio * tl2 * ql_ratio * qi_ratio * absorb;
            (
                common * ti2,
                common * ti_plain2,
                qi_ratio * qi_ratio * tl2 * ti_plain2 * absorb,
            )
        };
        let fs = pol(tl.s, ti.s, ti_plain.s, bw.s);
        let fp = pol(tl.p, ti.p, ti_plain.p, bw.p);
        self.reciprocal.s *= fs.0;
        self.reciprocal.p *= fp.0;
        self.energy.s *= fs.1;
        self.energy.p *= fp.1;
        self.paper.s *= fs.2;
        self.paper.p *= fp.2;
    }
}

/// A rough stack planned on a wavelength grid: batched k_r and k_d (plan once, evaluate many).
#[derive(Debug, Clone, PartialEq)]
pub struct RoughPlan {
    samples: Vec<RoughSample>,
}

impl RoughPlan {
    /// Samples the stack (with its roughness, or σ₀ = 0 without) at every wavelength.
    ///
    /// # Errors
    /// As [`RoughSample::from_stack`], for the first wavelength that fails.
    pub fn new(stack: &Stack, wavelengths_nm: &[f64]) -> Result<Self> {
        let samples = wavelengths_nm
            .iter()
            .map(|&w| RoughSample::from_stack(stack, w))
            .collect::<Result<Vec<_>>>()?;
        Ok(Self { samples })
    }

    /// The per-wavelength samples.
    pub fn samples(&self) -> &[RoughSample] {
        &self.samples
    }

    /// The number of wavelengths.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether the plan has no wavelengths.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// The wavelengths in nm.
    pub fn wavelengths_nm(&self) -> impl ExactSizeIterator<Item = f64> + '_ {
        self.samples.iter().map(|s| s.wavelength_nm)
    }

    /// `out[i] = f(sample i)`, checking the length first.
    fn each_into<O>(&self, out: &mut [O], f: impl Fn(&RoughSample) -> O) {
        assert_eq!(
            out.len(),
            self.samples.len(),
            "output length must equal the number of wavelengths"
        );
        for (s, o) in self.samples.iter().zip(out.iter_mut()) {
            *o = f(s);
        }
    }

    /// k_r at every wavelength into `out` (one per wavelength). Does not allocate.
    ///
    /// # Panics
    /// If `out.len() != self.len()`.
    pub fn kr_into(&self, cos_view: f64, out: &mut [f64]) {
        self.each_into(out, |s| s.kr(cos_view));
    }

    /// k_r per polarization at every wavelength into `out`. Does not allocate.
    ///
    /// # Panics
    /// If `out.len() != self.len()`.
    pub fn specular_into(&self, cos_view: f64, out: &mut [Polarized<f64>]) {
        self.each_into(out, |s| s.specular(cos_view));
    }

    /// k_d in `form` at every wavelength into `out`. Does not allocate.
    ///
    /// # Panics
    /// If `out.len() != self.len()`.
    pub fn kd_into(
        &self,
        cos_light: f64,
        cos_view: f64,
        cos_azimuth: f64,
        form: DiffuseForm,
        out: &mut [f64],
    ) {
        self.each_into(out, |s| s.kd(cos_light, cos_view, cos_azimuth, form));
    }

    /// k_d per polarization in `form` at every wavelength into `out`. Does not allocate.
    ///
    /// # Panics
    /// If `out.len() != self.len()`.
    pub fn diffuse_into(
        &self,
        cos_light: f64,
        cos_view: f64,
        cos_azimuth: f64,
        form: DiffuseForm,
        out: &mut [Polarized<f64>],
    ) {
        self.each_into(out, |s| s.diffuse(cos_light, cos_view, cos_azimuth, form));
    }
}

/// The directional albedo A(θ_l) of a rough stack for one light direction, in its two parts.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DirectionalAlbedo {
    /// The specular reflectance k_r(θ_l).
    pub specular: f64,
    /// The diffuse part ∫ k_d(θ_l, θ_i, φ) cos θ_i dω_i over the view hemisphere.
    pub diffuse: f64,
}

impl DirectionalAlbedo {
    /// A = k_r + ∫ k_d cos θ_i dω_i, the fraction of the light reflected (≤ 1 for an
    /// energy-conserving model: the white furnace).
    pub fn total(&self) -> f64 {
        self.specular + self.diffuse
    }
}

impl RoughSample {
    /// The directional albedo A(θ_l) = k_r(θ_l) + ∫ k_d(θ_l, θ_i, φ) cos θ_i dω_i in `form`, with the
    /// graded quadrature of [`albedo::hemisphere_cosine_integral`] (`points` nodes per panel).
    ///
    /// # Panics
    /// If `points` is 0 or above 64.
    pub fn directional_albedo(
        &self,
        cos_light: f64,
        form: DiffuseForm,
        points: usize,
    ) -> DirectionalAlbedo {
        let diffuse = albedo::hemisphere_cosine_integral(
            |cos_view, cos_azimuth| self.kd(cos_light, cos_view, cos_azimuth, form),
            points,
        );
        DirectionalAlbedo {
            specular: self.kr(cos_light),
            diffuse,
        }
    }
}
