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
//! - A layer j < N+1 with a real index whose q_j is within 1e-5·n_j of 0 (its critical angle),
//!   under a medium of a different index, makes the recurrence a 0/0 form; there the Snell
//!   invariant is moved to |q_j| = 1e-5·n_j on the same side (a change of s by 5e-11 relative).
//!   Results there agree with the exact limit to about 1e-10 relative; elsewhere, at σ₀ = 0, k_r
//!   equals [`SampledStack::evaluate`] bit for bit (the same code: q, the fused crossing and the
//!   layer phase come from the smooth recurrence's step functions).
//! - A medium whose index equals the ambient one exactly takes q = q₀ = n₀ cos θ₀, and a boundary
//!   between equal indices is absent (r = 0, t = 1), so an index-matched layer changes nothing,
//!   even at cos θ = 1e-300. Zero-thickness layers are absent too, except layer N (the medium the
//!   roughness model lives in).
//! - Toward a grazing view (or light) ρ_dd falls only slowly (σ shrinks like 1/√(ln(1/cos θ))), and
//!   is 0 at exactly cos θ = 0.
//! - Cosines are clamped to [0, 1] (cos φ to [−1, 1]); a NaN cosine counts as grazing (cos φ: as
//!   φ = 0). Results are finite and ≥ 0 for every valid stack and every input.

pub mod albedo;
pub mod he_torrance;
pub mod special;

#[cfg(not(feature = "std"))]
use crate::float::FloatFuncs;
use crate::prelude::*;
use num_complex::Complex64;

use crate::error::{Error, Result};
use crate::fresnel::{Coefficients, coefficients};
use crate::recurrence::{Medium, Side, WaveNumbers, cross_reflection, phase_factors};
use crate::{Polarized, Roughness, SampledStack, Stack};
pub use he_torrance::HeTorrance;

/// Which form of the diffuse composite (Eqs. 16–17) to evaluate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
#[non_exhaustive]
pub enum DiffuseForm {
    /// The energy-consistent form, also divided at each boundary by the view direction's
    /// multiple-reflection denominator |1 + r_j(θ_{i,j−1}) γ_s,below(θ_{i,j}) e^{2iφ_{i,j}}|²:
    /// reciprocal in light and view (the default).
    #[default]
    Reciprocal,
    /// Eq. 16's structure (light-side denominators only) with the radiometric factor
    /// (n_{j−1}/n_j)·√(q_j(i) q_j(l) / (q_{j−1}(i) q_{j−1}(l))) in place of q_j(i)/q_{j−1}(i).
    EnergyConsistent,
    /// Eqs. 16–17 taken literally, with the factor q_j(i)/q_{j−1}(i) (q = ñ cos θ).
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

/// Half-width (in units of n_j) of the window around a real layer's critical angle where the Snell
/// invariant is moved off the 0/0 point of the recurrence.
const SINGULAR_Q: f64 = 1e-5;

/// A rough-substrate stack at one vacuum wavelength: k_r and k_d at any directions, infallible and
/// allocation-free.
#[derive(Debug, Clone, PartialEq)]
pub struct RoughSample {
    wavelength_nm: f64,
    n0: f64,
    /// Layers 1..N, then the substrate.
    media: Vec<Medium>,
    /// n_N (real).
    n_above: f64,
    interface: HeTorrance,
    /// ρ_ud = a/π.
    uniform_diffuse: f64,
}

/// The state of one direction through the stack.
#[derive(Clone, Copy)]
struct Direction {
    s: f64,
    q0: f64,
    /// How q is formed for this direction (the smooth recurrence's choice).
    wave: WaveNumbers,
}

impl Direction {
    /// A direction of Snell invariant s and q₀ = √(n₀² − s²) in the ambient medium.
    fn new(n0: f64, s: f64, q0: f64) -> Self {
        Self {
            s,
            q0,
            wave: WaveNumbers::new(n0, s, q0),
        }
    }

    /// q as the smooth recurrence forms it ([`WaveNumbers`]), except that a medium matched to the
    /// ambient one gets q₀ itself (q₀² may underflow near grazing).
    #[inline]
    fn q(&self, n0: f64, index: Complex64) -> Complex64 {
        if index.im == 0.0 && index.re == n0 {
            Complex64::new(self.q0, 0.0)
        } else {
            self.wave.q(index)
        }
    }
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
    /// [`Error::InvalidParameter`] if the medium directly above the substrate (layer N, or the
    /// ambient medium when N = 0) absorbs at this wavelength, or if the roughness is invalid.
    pub fn new(sampled: &SampledStack, roughness: &Roughness) -> Result<Self> {
        let roughness = Roughness::new(roughness.rms_height_nm, roughness.correlation_length_nm)?
            .with_uniform_diffuse_albedo(roughness.uniform_diffuse_albedo)?;
        let n_layers = sampled.layer_count();
        let wavelength_nm = sampled.wavelength_nm();
        let media = sampled.media().to_vec();
        let above = if n_layers == 0 {
            Complex64::new(sampled.ambient_index(), 0.0)
        } else {
            sampled.index(n_layers)
        };
        if above.im != 0.0 {
            return Err(Error::InvalidParameter {
                what: if n_layers == 0 {
                    "ambient".to_string()
                } else {
                    format!("layer {n_layers}")
                },
                reason: format!(
                    "the medium directly above a rough substrate must be transparent, but k = {} at {wavelength_nm} nm",
                    above.im
                ),
            });
        }
        let substrate = sampled.index(n_layers + 1);
        Ok(Self {
            wavelength_nm,
            n0: sampled.ambient_index(),
            media,
            n_above: above.re,
            interface: HeTorrance::new(
                roughness.rms_height_nm,
                roughness.correlation_length_nm,
                above.re,
                substrate,
                wavelength_nm,
            ),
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

    /// The Snell invariant and q₀ for cos θ₀, moved off a real layer's critical angle if needed.
    #[inline]
    fn direction(&self, cos_theta: f64) -> Direction {
        let c = he_torrance::unit_cos(cos_theta);
        let sin = ((1.0 - c) * (1.0 + c)).sqrt();
        let n0 = self.n0;
        let mut dir = Direction::new(n0, n0 * sin, n0 * c);
        let n = self.media.len() - 1;
        for (idx, m) in self.media[..n].iter().enumerate() {
            let upper = if idx == 0 {
                Complex64::new(n0, 0.0)
            } else {
                self.media[idx - 1].n
            };
            // Only a boundary between different media above a singular layer makes a 0/0; a layer
            // matched to the medium above it has no boundary there.
            if m.n.im != 0.0 || m.n == upper {
                continue;
            }
            let nj = m.n.re;
            let q2 = (nj - dir.s) * (nj + dir.s);
            if q2.abs() < SINGULAR_Q * SINGULAR_Q * nj * nj {
                let s_new = if q2 >= 0.0 {
                    nj * (1.0 - SINGULAR_Q * SINGULAR_Q).sqrt()
                } else {
                    nj * (1.0 + SINGULAR_Q * SINGULAR_Q).sqrt()
                };
                if s_new <= n0 {
                    dir = Direction::new(n0, s_new, ((n0 - s_new) * (n0 + s_new)).sqrt());
                }
                break;
            }
        }
        dir
    }

    /// q = ñ cos θ of a direction in a medium (see [`Direction::q`]).
    #[inline]
    fn q(&self, n: Complex64, dir: Direction) -> Complex64 {
        dir.q(self.n0, n)
    }

    /// (cos, sin) of a direction in medium N, or `None` if it is evanescent there.
    #[inline]
    fn in_medium_n(&self, dir: Direction) -> Option<(f64, f64)> {
        let n = self.n_above;
        if self.media.len() == 1 {
            return Some(((dir.q0 / n).min(1.0), (dir.s / n).min(1.0)));
        }
        let q = self.q(Complex64::new(n, 0.0), dir);
        if q.im > 0.0 {
            None
        } else {
            Some(((q.re / n).min(1.0), (dir.s / n).min(1.0)))
        }
    }

    /// The roughness attenuation of the specular seed (Eq. 9) for a direction: S1·e^{−g/2} in
    /// medium N, and 1 when the direction is evanescent there.
    #[inline]
    fn seed_attenuation(&self, dir: Direction) -> f64 {
        match self.in_medium_n(dir) {
            Some((c, s)) => self.interface.specular_attenuation_cs(c, s),
            None => 1.0,
        }
    }

    /// The rough specular composite γ_s (Eqs. 9–10) per polarization, for a view direction.
    pub fn specular_amplitudes(&self, cos_view: f64) -> Polarized<Complex64> {
        let dir = self.direction(cos_view);
        self.gamma_specular(dir)
    }

    fn gamma_specular(&self, dir: Direction) -> Polarized<Complex64> {
        let atten = self.seed_attenuation(dir);
        let zero = Complex64::new(0.0, 0.0);
        let last = self.media.len() - 1;
        let sub = self.media[last];
        let mut lo = Side::of(sub, self.q(sub.n, dir));
        let mut g = Polarized::both(zero);
        let mut seeded = false;
        for j in (0..last).rev() {
            let m = self.media[j];
            if m.k0d == 0.0 && j + 1 != last {
                // A zero-thickness layer (other than medium N) is absent, as in the smooth recurrence.
                continue;
            }
            let hi = Side::of(m, self.q(m.n, dir));
            let mut gamma = cross_specular(hi, lo, g);
            if !seeded {
                // Eq. 9: η_s = r_{N+1}·S1·e^{−g/2}.
                gamma = gamma.map(|x| x * atten);
                seeded = true;
            }
            let (_, e2) = phase_factors(hi.q * m.k0d);
            g = gamma.map(|x| x * e2);
            lo = hi;
        }
        let mut gamma = cross_specular(Side::ambient(self.n0, dir.q0), lo, g);
        if !seeded {
            gamma = gamma.map(|x| x * atten);
        }
        gamma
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

    /// k_d for angles in degrees (light polar angle, view polar angle, relative azimuth).
    pub fn kd_degrees(
        &self,
        light_angle_deg: f64,
        view_angle_deg: f64,
        azimuth_deg: f64,
        form: DiffuseForm,
    ) -> f64 {
        self.kd(
            light_angle_deg.to_radians().cos(),
            view_angle_deg.to_radians().cos(),
            azimuth_deg.to_radians().cos(),
            form,
        )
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

    /// k_d per polarization in all three forms (Eqs. 15–17).
    ///
    /// The diffuse composite is a product over the boundaries j = N..1, so k_d = |γ_d|² is
    /// accumulated as a product of squared moduli: η_d² (Eq. 15) times, per boundary, |Γ_j|²
    /// divided by the light direction's |1 + r_j γ_s,below e^{2iφ_{l,j}}|² (Eq. 16) — and, for
    /// [`DiffuseForm::Reciprocal`], by the view direction's as well. The radiometric factor uses
    /// moduli, |n_{j−1}/n_j|·√(|q_j(i) q_j(l)| / |q_{j−1}(i) q_{j−1}(l)|), which is the issue's factor
    /// for real media and telescopes over absorbing layers to (n₀/n_N)·√(q_N(i)q_N(l)/(q_0(i)q_0(l))).
    pub fn diffuse_terms(&self, cos_light: f64, cos_view: f64, cos_azimuth: f64) -> DiffuseTerms {
        let light = self.direction(cos_light);
        let view = self.direction(cos_view);
        // Either direction evanescent in medium N: no light reaches the rough interface, k_d = 0.
        let (Some(ml), Some(mi)) = (self.in_medium_n(light), self.in_medium_n(view)) else {
            return DiffuseTerms::default();
        };
        let tl = self.interface.terms(ml.0, ml.1);
        let ti = self.interface.terms(mi.0, mi.1);
        let seed = self.seed_diffuse(ml, mi, tl, ti, cos_azimuth);
        if seed == 0.0 {
            return DiffuseTerms::default();
        }
        let zero = Complex64::new(0.0, 0.0);
        let atten_l = self.interface.specular_attenuation_terms(ml.0, tl);
        let atten_i = self.interface.specular_attenuation_terms(mi.0, ti);
        let last = self.media.len() - 1;
        let sub = self.media[last];
        let mut n_lo = sub.n;
        let mut k0d_lo = 0.0;
        let mut ql_lo = self.q(sub.n, light);
        let mut qi_lo = self.q(sub.n, view);
        // γ_s below the current boundary, at the bottom of the current medium (after the seed).
        let mut gl = Polarized::both(zero);
        let mut gi = Polarized::both(zero);
        let mut rec = Polarized::both(seed);
        let mut energy = Polarized::both(seed);
        let mut paper = Polarized::both(seed);
        let n0 = Complex64::new(self.n0, 0.0);
        // "hi" runs over medium N (index last − 1) … layer 1 (index 0), then the ambient (None).
        for hi in (0..=last).rev() {
            let hi_layer = hi.checked_sub(1);
            if let Some(h) = hi_layer {
                if self.media[h].k0d == 0.0 && h + 1 != last {
                    // A zero-thickness layer (other than medium N) is absent.
                    continue;
                }
            }
            let n_hi = hi_layer.map_or(n0, |h| self.media[h].n);
            let (ql_hi, qi_hi) = if hi_layer.is_none() {
                (Complex64::new(light.q0, 0.0), Complex64::new(view.q0, 0.0))
            } else {
                (self.q(n_hi, light), self.q(n_hi, view))
            };
            if hi == last {
                // Boundary N+1, the rough one: the specular seeds (Eq. 9).
                let cl = boundary(n_hi, ql_hi, n_lo, ql_lo);
                let ci = boundary(n_hi, qi_hi, n_lo, qi_lo);
                gl = cl.r.map(|r| r * atten_l);
                gi = ci.r.map(|r| r * atten_i);
            } else {
                // A smooth boundary j (paper numbering) between media j − 1 ("hi") and j ("lo").
                let (bl, el2) = phase_factors(ql_lo * k0d_lo);
                let (bi, ei2) = phase_factors(qi_lo * k0d_lo);
                let cl = boundary(n_hi, ql_hi, n_lo, ql_lo);
                let ci = boundary(n_hi, qi_hi, n_lo, qi_lo);
                let absorb = bl.norm_sqr() * bi.norm_sqr();
                let index_ratio = (n_hi / n_lo).norm_sqr();
                let ql_ratio = if ql_hi == zero {
                    0.0
                } else {
                    ql_lo.norm() / ql_hi.norm()
                };
                let qi_ratio = if qi_hi == zero {
                    0.0
                } else {
                    qi_lo.norm() / qi_hi.norm()
                };
                let step = |rl: Complex64,
                            tl: Complex64,
                            ri: Complex64,
                            ti: Complex64,
                            gl: Complex64,
                            gi: Complex64,
                            rec: &mut f64,
                            energy: &mut f64,
                            paper: &mut f64|
                 -> (Complex64, Complex64) {
                    let gl_top = gl * el2;
                    let gi_top = gi * ei2;
                    let dl = 1.0 + rl * gl_top;
                    let di = 1.0 + ri * gi_top;
                    let dl2 = dl.norm_sqr();
                    let di2 = di.norm_sqr();
                    let tl2 = tl.norm_sqr();
                    let ti2 = ti.norm_sqr();
                    let energy_factor = index_ratio * (tl2 * ql_ratio) * (ti2 * qi_ratio) * absorb;
                    let paper_factor = qi_ratio * qi_ratio * tl2 * ti2 * absorb;
                    *energy *= energy_factor / dl2;
                    *rec *= energy_factor / (dl2 * di2);
                    *paper *= paper_factor / dl2;
                    ((rl + gl_top) / dl, (ri + gi_top) / di)
                };
                let (gls, gis) = step(
                    cl.r.s,
                    cl.t.s,
                    ci.r.s,
                    ci.t.s,
                    gl.s,
                    gi.s,
                    &mut rec.s,
                    &mut energy.s,
                    &mut paper.s,
                );
                let (glp, gip) = step(
                    cl.r.p,
                    cl.t.p,
                    ci.r.p,
                    ci.t.p,
                    gl.p,
                    gi.p,
                    &mut rec.p,
                    &mut energy.p,
                    &mut paper.p,
                );
                gl = Polarized { s: gls, p: glp };
                gi = Polarized { s: gis, p: gip };
            }
            if hi_layer.is_none() {
                break;
            }
            n_lo = n_hi;
            k0d_lo = hi_layer.map_or(0.0, |h| self.media[h].k0d);
            ql_lo = ql_hi;
            qi_lo = qi_hi;
        }
        let finite = |p: Polarized<f64>| p.map(|x| if x.is_finite() { x.max(0.0) } else { 0.0 });
        DiffuseTerms {
            reciprocal: finite(rec),
            energy_consistent: finite(energy),
            paper_eq17: finite(paper),
        }
    }
}

/// (r + g)/(1 + r g) across the boundary from medium "lo" up into "hi" (Eqs. 3 and 10 without the
/// phase): the smooth recurrence's crossing (`recurrence::cross_reflection`), except that
/// between two media of the same index there is no boundary (also where q underflows near grazing).
#[inline]
fn cross_specular(hi: Side, lo: Side, g: Polarized<Complex64>) -> Polarized<Complex64> {
    if hi.n == lo.n {
        return g;
    }
    cross_reflection(hi, lo, g)
}

/// Fresnel coefficients of a boundary; between two media of the same index there is no boundary
/// (r = 0, t = 1 exactly, also where q underflows the complex division near grazing).
#[inline]
fn boundary(n_hi: Complex64, q_hi: Complex64, n_lo: Complex64, q_lo: Complex64) -> Coefficients {
    if n_hi == n_lo {
        let (zero, one) = (Complex64::new(0.0, 0.0), Complex64::new(1.0, 0.0));
        Coefficients {
            r: Polarized::both(zero),
            t: Polarized::both(one),
        }
    } else {
        coefficients(n_hi, q_hi, n_lo, q_lo)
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

impl RoughSample {
    /// The directional albedo A(θ_l) = k_r(θ_l) + ∫ k_d(θ_l, θ_i, φ) cos θ_i dω_i in `form`, with the
    /// graded quadrature of [`albedo::hemisphere_cosine_integral`] (`points` nodes per panel).
    /// Returns (k_r, the diffuse integral).
    ///
    /// # Panics
    /// If `points` is 0 or above 64.
    pub fn directional_albedo(
        &self,
        cos_light: f64,
        form: DiffuseForm,
        points: usize,
    ) -> (f64, f64) {
        let diffuse = albedo::hemisphere_cosine_integral(
            |cos_view, cos_azimuth| self.kd(cos_light, cos_view, cos_azimuth, form),
            points,
        );
        (self.kr(cos_light), diffuse)
    }
}
