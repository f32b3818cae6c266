//! The rough film, the paper's model (Eq. 8): a smooth multilayer film on a rough substrate, with
//! the rough specular reflectance k_r (Eqs. 9–10) as a delta lobe in the mirror direction and the
//! diffuse BRDF k_d (Eqs. 15–17, the reciprocal form [`DiffuseForm::Reciprocal`], the uniform
//! diffuse part ρ_ud included) as a continuous lobe (issue 14).
//!
//! **Reflection only.** The paper's Eq. 8 has no rough transmission: the substrate is opaque to
//! this model, ωo with z ≤ 0 gives no sample and f = 0, and there is never a transmission lobe.
//!
//! # The directions
//! In the paper's convention ωo is the view and ωi the light: f(ωo, ωi) =
//! [`RoughSample::kd`]`(cos θ_l = ωi.z, cos θ_v = ωo.z, cos φ, Reciprocal)` with cos φ =
//! [`super::cos_azimuth`]`(ωo, ωi)` (the mirror direction at cos φ = −1), and the delta weight is
//! [`RoughSample::kr`]`(ωo.z)`. The reciprocal form makes f(ωo, ωi) = f(ωi, ωo).
//!
//! # Two modes ([`Mode`])
//! - [`Mode::Exact`]: every call samples the stack at each hero wavelength and evaluates
//!   [`RoughSample`] (erfc, the z₀ root, the D series, the film recurrence): f equals
//!   [`RoughSample::kd`] to rounding. This is the reference; it allocates per call (a
//!   [`crate::SampledStack`] and a [`RoughSample`] per wavelength) and costs microseconds.
//! - [`Mode::Fast`]: the seed from [`FastSeed`] and the film's factors Φ_s, Φ_p and k_r from
//!   [`FilmFactors`] (the factorisation k_d = η_d²·½Σ_pol Φ_pol(l) Φ_pol(v), module
//!   [`crate::rough::fast`]), with no allocation (up to 16 wavelengths per hit; `pdf` of a larger
//!   hero set allocates a scratch vector) and no special function per wavelength. Its
//!   error against exact is measured (`docs/bsdf.md`, "Rough film"). The factor tables are for
//!   the stack's own thicknesses: a hit with [`Hit::thickness_scale`] ≠ 1 takes Φ and k_r from the
//!   exact film recurrence at the scaled thicknesses (allocating, as exact mode does) and the
//!   seed from the tables.
//!
//! # A stack without roughness
//! is a smooth substrate (σ₀ = 0, as [`RoughSample::from_stack`] takes it): k_r is the smooth
//! film's reflectance, k_d = 0, so there is no continuous lobe (eval and pdf give 0, every sample
//! is the delta). A roughness with σ₀ = 0 but a uniform diffuse albedo keeps the ρ_ud lobe.
//!
//! # Sampling
//! u₀ < P_δ picks the delta, with P_δ = k̄_r/(k̄_r + Â_d(θo)) clamped to [0.02, 0.98] (1 without
//! a continuous lobe, 0 where k̄_r = 0): k̄_r the mean over the hit's wavelengths of k_r from a
//! coarse table (every 5 nm × 9 cos θo, bilinear) and Â_d a diffuse albedo estimate (9 cos θo),
//! both built once, so `pdf` does not look up the factor tables. Otherwise u₀ (rescaled) picks
//! one of two parts of the continuous lobe: with probability w_lobe a Beckmann distribution of
//! half vectors around the normal (width α from σ₀/τ and the wave number at mid-range; the
//! He–Torrance D is a Poisson mixture of Gaussians in the half vector), reflected about ωo, else
//! a cosine-weighted direction. The pdf is the exact density of that mixture times 1 − P_δ; a
//! Beckmann half vector whose reflection falls below the horizon gives no sample.
//!
//! # Example
//! ```
//! use multifilm::bsdf::he_torrance::{HeTorranceFilm, Mode};
//! use multifilm::bsdf::{Bsdf, Hit, unit};
//! use multifilm::rough::{DiffuseForm, RoughSample};
//! use multifilm::{Layer, Material, Roughness, Stack};
//! let d = Material::constant(1.4, 0.0)?;
//! let stack = Stack::with_ambient_index(
//!     1.0,
//!     vec![Layer::new(d, 300.0)],
//!     Material::constant(1.0, 6.9)?,
//! )?
//! .with_roughness(Roughness::new(25.0, 300.0)?)?;
//! let exact = HeTorranceFilm::new(&stack, Mode::Exact)?;
//! let fast = HeTorranceFilm::new(&stack, Mode::Fast)?;
//! let hero = [450.0, 520.0, 610.0, 700.0];
//! let hit = Hit::new(&hero);
//! let (wo, wi) = (unit([0.3, 0.1, 0.9]).unwrap(), unit([-0.4, -0.1, 0.8]).unwrap());
//! let (mut f, mut g) = ([0.0; 4], [0.0; 4]);
//! exact.eval(&hit, wo, wi, &mut f);
//! fast.eval(&hit, wo, wi, &mut g);
//! let kd = RoughSample::from_stack(&stack, 520.0)?
//!     .kd(wi[2], wo[2], multifilm::bsdf::cos_azimuth(wo, wi), DiffuseForm::Reciprocal);
//! assert!((f[1] - kd).abs() <= 1e-12 * kd);
//! assert!((g[1] - kd).abs() <= 1e-3 * kd);
//! // A sample: its f and pdf are what eval and pdf give at its direction.
//! let s = fast.sample(&hit, wo, [0.7, 0.3, 0.6], &mut f).unwrap();
//! assert!(!s.is_delta());
//! fast.eval(&hit, wo, s.wi, &mut g);
//! assert_eq!(f, g);
//! assert_eq!(s.pdf, fast.pdf(&hit, wo, s.wi));
//! # Ok::<(), multifilm::Error>(())
//! ```

#[cfg(not(feature = "std"))]
use crate::float::{FloatFuncs, Sqrt};
use crate::prelude::*;
use core::f64::consts::PI;

use super::{Bsdf, DeltaDirections, Hit, Lobe, Sample, Vec3, cos_azimuth, mirror, unit};
use crate::coating::{DEFAULT_RANGE_NM, MAX_THICKNESS_SCALE};
use crate::error::{Error, Result};
use crate::rough::fast::{self, FastSeed, FilmFactors};
use crate::rough::{DiffuseForm, RoughSample};
use crate::{Roughness, SampledStack, Stack};

/// How k_d and k_r are evaluated (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Mode {
    /// [`RoughSample`] at each hero wavelength (the reference).
    Exact,
    /// The tables of [`crate::rough::fast`] (the renderer's mode).
    #[default]
    Fast,
}

/// Clamps of the continuous-lobe selection probability P_δ.
const P_DELTA_RANGE: (f64, f64) = (0.02, 0.98);
/// Probability of the Beckmann part of the continuous lobe's sampler (where σ₀ > 0).
const LOBE_WEIGHT: f64 = 0.5;
/// The sampler's α relative to the estimate √(1 + (2kσ₀)²)/(kτ) (tuned on the Teapot and a
/// near-perfect reflector by the furnace variance).
const ALPHA_SCALE: f64 = 0.7;
/// Nodes of the diffuse-albedo estimate over cos θo (for P_δ).
const ALBEDO_NODES: usize = 9;
/// The coarse k_r table of P_δ has nodes about COARSE_STEP nodes of the λ grid apart (5 nm).
const COARSE_STEP: usize = 10;
/// Wavelengths (fractions of the range) the diffuse-albedo estimate averages.
const ALBEDO_WAVELENGTHS: [f64; 5] = [0.05, 0.275, 0.5, 0.725, 0.95];

/// The rough film of the paper's Eq. 8 as a [`Bsdf`] (see the module docs).
#[derive(Debug, Clone)]
pub struct HeTorranceFilm {
    stack: Stack,
    roughness: Roughness,
    range_nm: (f64, f64),
    mode: Mode,
    seed: FastSeed,
    /// Present in [`Mode::Fast`].
    factors: Option<FilmFactors>,
    /// Whether there is a continuous lobe (σ₀ > 0 or ρ_ud > 0).
    continuous: bool,
    /// Beckmann width of the sampler's half vectors (ambient medium).
    alpha: f64,
    /// Probability of the Beckmann part within the continuous lobe.
    lobe_weight: f64,
    /// The diffuse albedo estimate at cos θo = i/(ALBEDO_NODES − 1) (for P_δ).
    diffuse_albedo: [f64; ALBEDO_NODES],
    /// k_r at cos θo = i/(ALBEDO_NODES − 1) on a coarse uniform λ grid over the range, at least
    /// 2 nodes (for P_δ).
    coarse_kr: Vec<[f64; ALBEDO_NODES]>,
    /// Coarse nodes per nm (their count − 1 over the range's width; 0 for a range of one λ).
    coarse_per_nm: f64,
}

impl HeTorranceFilm {
    /// The film of `stack` (with its roughness; see the module docs for a stack without one) over
    /// [`DEFAULT_RANGE_NM`].
    ///
    /// # Errors
    /// As [`HeTorranceFilm::with_range_nm`].
    pub fn new(stack: &Stack, mode: Mode) -> Result<Self> {
        Self::with_range_nm(stack, mode, DEFAULT_RANGE_NM.0, DEFAULT_RANGE_NM.1)
    }

    /// The film over [min_nm, max_nm]. Builds the seed tables in both modes (the sampler and the
    /// validation use them) and the factor tables in [`Mode::Fast`]; tens of milliseconds.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a range that is not finite, positive and ordered, or that
    /// needs more than [`MAX_WAVELENGTH_NODES`](crate::rough::fast::MAX_WAVELENGTH_NODES) grid
    /// nodes (4095.5 nm at most); as
    /// [`RoughSample::from_stack`] at the first wavelength of the grid (nodes ≤ 1 nm apart) that
    /// fails (a material not covering the range, an absorbing medium above the substrate).
    pub fn with_range_nm(stack: &Stack, mode: Mode, min_nm: f64, max_nm: f64) -> Result<Self> {
        let range = (min_nm, max_nm);
        let axis = fast::Wavelengths::new(range)?;
        let samples = fast::samples_on(stack, &axis)?;
        let seed = FastSeed::from_samples(stack, &samples, axis);
        let factors = match mode {
            Mode::Fast => Some(FilmFactors::from_samples(&samples, axis)?),
            Mode::Exact => None,
        };
        let roughness = stack.roughness().copied().unwrap_or(Roughness {
            rms_height_nm: 0.0,
            correlation_length_nm: 1.0,
            uniform_diffuse_albedo: 0.0,
        });
        let (sigma0, tau, rho_ud) = fast::roughness_of(stack);
        // The sampler's width: the He–Torrance D is a Poisson mixture (weights of g) of Gaussians
        // in h_xy of variance ∝ m/(kτ)²; α² ≈ (1 + g)/(kτ)² with g ≈ (2kσ₀)², at mid-range, in
        // medium N, widened by n_N/n₀ into the ambient medium.
        let mid = &samples[samples.len() / 2];
        let k = mid.0.interface().wavenumber_per_nm();
        let ratio = mid.1 / mid.0.interface().index_above();
        let alpha_n = ((1.0 + (2.0 * k * sigma0).powi(2)) / (k * tau).powi(2)).sqrt();
        let alpha = (ALPHA_SCALE * alpha_n / ratio).clamp(0.02, 2.0);
        // The diffuse albedo ∫ k_d cos dω over cos θo, averaged over a few wavelengths (coarse
        // quadrature: it only steers P_δ).
        let mut diffuse_albedo = [0.0; ALBEDO_NODES];
        // A uniform grid about COARSE_STEP fine nodes apart, each node the nearest fine node.
        let fine = samples.len() - 1;
        let coarse = fine.div_ceil(COARSE_STEP).max(1);
        let coarse_kr = (0..=coarse)
            .map(|j| {
                let s = &samples[(j * fine + coarse / 2) / coarse].0;
                core::array::from_fn(|i| s.kr(albedo_node(i)))
            })
            .collect();
        let coarse_per_nm = if max_nm > min_nm {
            coarse as f64 / (max_nm - min_nm)
        } else {
            0.0
        };
        if sigma0 > 0.0 || rho_ud > 0.0 {
            for &t in &ALBEDO_WAVELENGTHS {
                let s = &samples[((samples.len() - 1) as f64 * t) as usize].0;
                for (i, a) in diffuse_albedo.iter_mut().enumerate() {
                    let c = albedo_node(i);
                    let d = s.directional_albedo(c, DiffuseForm::Reciprocal, 3).diffuse;
                    *a += d / ALBEDO_WAVELENGTHS.len() as f64;
                }
            }
        }
        Ok(Self {
            stack: stack.clone(),
            roughness,
            range_nm: range,
            mode,
            seed,
            factors,
            continuous: sigma0 > 0.0 || rho_ud > 0.0,
            alpha,
            lobe_weight: if sigma0 > 0.0 { LOBE_WEIGHT } else { 0.0 },
            diffuse_albedo,
            coarse_kr,
            coarse_per_nm,
        })
    }

    /// The evaluation mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The tabulated seed (both modes build it).
    pub fn fast_seed(&self) -> &FastSeed {
        &self.seed
    }

    /// The factor tables ([`Mode::Fast`] only).
    pub fn film_factors(&self) -> Option<&FilmFactors> {
        self.factors.as_ref()
    }

    /// The Beckmann width α of the sampler's half vectors.
    pub fn sampler_alpha(&self) -> f64 {
        self.alpha
    }

    /// The same film with another sampler: Beckmann width `alpha` (clamped to [0.01, 4]) and
    /// probability `lobe_weight` (clamped to [0, 1]) of the Beckmann part within the continuous
    /// lobe. f is unchanged and the pdf stays the exact density of what is sampled.
    pub fn with_sampler(mut self, alpha: f64, lobe_weight: f64) -> Self {
        if alpha.is_finite() {
            self.alpha = alpha.clamp(0.01, 4.0);
        }
        if lobe_weight.is_finite() {
            self.lobe_weight = lobe_weight.clamp(0.0, 1.0);
        }
        self
    }

    fn wavelength(&self, w: f64) -> f64 {
        fast::clamp_wavelength(w, self.range_nm)
    }

    /// The stack at one wavelength with the thickness scale, or `None` if it fails there (it
    /// cannot inside the validated range but between its nodes for a formula's pole).
    fn exact_sample(&self, wavelength_nm: f64, scale: f64) -> Option<RoughSample> {
        let sampled = self.stack.sample(wavelength_nm).ok()?;
        let sampled = if scale == 1.0 {
            sampled
        } else {
            let k0 = 2.0 * PI / wavelength_nm;
            let pieces = sampled
                .pieces()
                .map(|(n, k0d)| Ok::<_, Error>((n, k0d * scale / k0)));
            SampledStack::try_from_media(wavelength_nm, sampled.ambient_index(), pieces).ok()?
        };
        RoughSample::new(&sampled, &self.roughness).ok()
    }

    /// f(ωo, ωi) for unit directions in the upper hemisphere.
    fn eval_unit(&self, hit: &Hit<'_>, wo: Vec3, wi: Vec3, f: &mut [f64]) {
        let scale = thickness_scale(hit.thickness_scale);
        let cos_az = cos_azimuth(wo, wi);
        if !self.continuous {
            f.fill(0.0);
            return;
        }
        match (&self.factors, self.mode) {
            (Some(factors), Mode::Fast) => {
                #[cfg(all(target_arch = "x86_64", feature = "std"))]
                if avx2() {
                    // SAFETY: the CPU has AVX2 and FMA (`avx2`).
                    #[allow(unsafe_code)]
                    return unsafe { self.eval_fast_avx2(factors, hit, scale, wo, wi, cos_az, f) };
                }
                self.eval_fast(factors, hit, scale, wo[2], wi[2], cos_az, f)
            }
            _ => {
                for (o, &w) in f.iter_mut().zip(hit.wavelengths_nm) {
                    let w = self.wavelength(w);
                    *o = self
                        .exact_sample(w, scale)
                        .map_or(0.0, |s| s.kd(wi[2], wo[2], cos_az, DiffuseForm::Reciprocal));
                }
            }
        }
    }

    /// The fast f by the 4-lane kernel [`fast::group::kd4`] (AVX2 + FMA, see [`avx2`]) where it
    /// applies, else [`HeTorranceFilm::eval_fast`] compiled for these features.
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    #[target_feature(enable = "avx2,fma")]
    #[allow(clippy::too_many_arguments)]
    fn eval_fast_avx2(
        &self,
        factors: &FilmFactors,
        hit: &Hit<'_>,
        scale: f64,
        wo: Vec3,
        wi: Vec3,
        cos_az: f64,
        f: &mut [f64],
    ) {
        let (cos_view, cos_light) = (wo[2], wi[2]);
        let seed = &self.seed;
        // The 4-lane kernel where the pair's terms do not depend on λ and the film has its own
        // thicknesses; groups it declines, and every other hit, take the one-wavelength path.
        let shared = match seed.constant_ratio() {
            Some(r) if scale == 1.0 => {
                match (seed.direction(cos_light, r), seed.direction(cos_view, r)) {
                    (Some(l), Some(v)) => seed.pair(&l, &v, cos_az),
                    _ => None,
                }
            }
            _ => None,
        };
        let Some(pair) = shared else {
            return self.eval_fast(factors, hit, scale, cos_view, cos_light, cos_az, f);
        };
        let light = fast::group::CosWeights::new(factors.cos_weights(cos_light));
        let view = fast::group::CosWeights::new(factors.cos_weights(cos_view));
        by_fours(
            hit,
            f,
            |w| fast::group::kd4(seed, factors, &pair, &light, &view, w),
            |one, fs| self.eval_fast(factors, one, scale, cos_view, cos_light, cos_az, fs),
        );
    }

    /// The fast f.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn eval_fast(
        &self,
        factors: &FilmFactors,
        hit: &Hit<'_>,
        scale: f64,
        cos_view: f64,
        cos_light: f64,
        cos_az: f64,
        f: &mut [f64],
    ) {
        let seed = &self.seed;
        let rho_ud = seed.uniform_diffuse();
        // The direction terms and the pair's λ-independent part, once per call where n₀/n_N does
        // not depend on λ.
        let shared = seed.constant_ratio().map(|r| {
            match (seed.direction(cos_light, r), seed.direction(cos_view, r)) {
                (Some(l), Some(v)) => Some(seed.pair(&l, &v, cos_az)),
                _ => None,
            }
        });
        let (cw_v, cw_l) = (
            factors.cos_weights(cos_view),
            factors.cos_weights(cos_light),
        );
        // In groups of 4 wavelengths: first every group's weights and table rows are found and
        // the rows asked for (the tables are larger than a core's cache, and their misses then
        // overlap), then the sums read them.
        for (fs, ws) in f.chunks_mut(4).zip(hit.wavelengths_nm.chunks(4)) {
            let mut cells = [None; 4];
            for (c, &w) in cells.iter_mut().zip(ws) {
                let lw = seed.lambda_weights(w);
                let pair = match shared {
                    Some(p) => p,
                    None => match (
                        seed.direction(cos_light, seed.ratio(&lw)),
                        seed.direction(cos_view, seed.ratio(&lw)),
                    ) {
                        (Some(l), Some(v)) => Some(seed.pair(&l, &v, cos_az)),
                        _ => None,
                    },
                };
                if scale == 1.0 {
                    factors.prefetch(cw_l, &lw, false);
                    factors.prefetch(cw_v, &lw, false);
                }
                // Evanescent in medium N (None): no light reaches the rough interface. (Plain
                // matches, not closures: a closure left out of line costs more than its body.)
                *c = match pair {
                    Some(Some(p)) => {
                        let rho = seed.rho_cells(&p, &lw);
                        seed.prefetch_rho(&rho);
                        Some((lw, Some(rho)))
                    }
                    Some(None) => Some((lw, None)),
                    None => None,
                };
            }
            for ((o, &w), c) in fs.iter_mut().zip(ws).zip(&cells) {
                let Some((lw, rho)) = c else {
                    *o = 0.0;
                    continue;
                };
                let rho_dd = match rho {
                    Some(r) => seed.rho_dd_at(r),
                    None => 0.0,
                };
                let eta = rho_dd + rho_ud;
                let product = if scale == 1.0 {
                    // The factor tables share the seed's λ grid (one set of weights).
                    let a = factors.phi_at(cw_l, lw);
                    let b = factors.phi_at(cw_v, lw);
                    0.5 * (a[0] * b[0] + a[1] * b[1])
                } else {
                    self.exact_sample(self.wavelength(w), scale)
                        .map_or(0.0, |s| {
                            s.reciprocal_product(cos_light, cos_view).unpolarized()
                        })
                };
                *o = fast::finite_nonneg(eta * product);
            }
        }
    }

    /// k_r(ωo) per wavelength into `out`.
    fn kr_unit(&self, hit: &Hit<'_>, cos_view: f64, out: &mut [f64]) {
        let scale = thickness_scale(hit.thickness_scale);
        match &self.factors {
            Some(factors) if scale == 1.0 => {
                #[cfg(all(target_arch = "x86_64", feature = "std"))]
                if avx2() {
                    // SAFETY: the CPU has AVX2 and FMA (`avx2`).
                    #[allow(unsafe_code)]
                    return unsafe { self.kr_fast_avx2(factors, hit, cos_view, out) };
                }
                self.kr_fast(factors, hit, cos_view, out)
            }
            _ => {
                for (o, &w) in out.iter_mut().zip(hit.wavelengths_nm) {
                    let w = self.wavelength(w);
                    *o = self.exact_sample(w, scale).map_or(0.0, |s| s.kr(cos_view));
                }
            }
        }
    }

    /// k_r(ωo) per wavelength by the 4-lane kernel [`fast::group::kr4`] (AVX2 + FMA, see
    /// [`avx2`]).
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    #[target_feature(enable = "avx2,fma")]
    fn kr_fast_avx2(&self, factors: &FilmFactors, hit: &Hit<'_>, cos_view: f64, out: &mut [f64]) {
        let cw = factors.cos_weights(cos_view);
        by_fours(
            hit,
            out,
            |w| fast::group::kr4(factors, cw, w),
            |one, os| self.kr_fast(factors, one, cos_view, os),
        );
    }

    /// k_r(ωo) per wavelength from the factor tables.
    #[inline(always)]
    fn kr_fast(&self, factors: &FilmFactors, hit: &Hit<'_>, cos_view: f64, out: &mut [f64]) {
        let cw = factors.cos_weights(cos_view);
        for (os, ws) in out.chunks_mut(4).zip(hit.wavelengths_nm.chunks(4)) {
            let mut lws = [None; 4];
            for (lw, &w) in lws.iter_mut().zip(ws) {
                let l = self.seed.lambda_weights(w);
                factors.prefetch(cw, &l, true);
                *lw = Some(l);
            }
            for (o, lw) in os.iter_mut().zip(lws.iter().flatten()) {
                *o = factors.kr_at(cw, lw);
            }
        }
    }

    /// The probability of the delta lobe at this hit (see the module docs): P_δ = k̄_r/(k̄_r +
    /// Â_d(θo)), k̄_r the mean over the hit's wavelengths of k_r from the coarse table (bilinear
    /// in (λ, cos θo)) and Â_d the diffuse albedo estimate, clamped to [0.02, 0.98]; 0 where
    /// k̄_r = 0, 1 without a continuous lobe. A few loads per wavelength: `pdf` does not look up
    /// the factor tables.
    fn p_delta(&self, hit: &Hit<'_>, cos_view: f64) -> f64 {
        if !self.continuous {
            return 1.0;
        }
        let x = cos_view.clamp(0.0, 1.0) * (ALBEDO_NODES - 1) as f64;
        let i = (x as usize).min(ALBEDO_NODES - 2);
        let t = x - i as f64;
        let mean = self.mean_coarse_kr(hit.wavelengths_nm, i, t);
        let albedo = at_cos(&self.diffuse_albedo, i, t);
        let p = mean / (mean + albedo.max(0.0));
        if mean > 0.0 && p.is_finite() {
            p.clamp(P_DELTA_RANGE.0, P_DELTA_RANGE.1)
        } else {
            0.0
        }
    }

    /// The mean over the wavelengths of the coarse k_r table at cos node i + t (AVX2 4 at a
    /// time where the CPU has it: the same bilinear values, summed in another order).
    fn mean_coarse_kr(&self, ws: &[f64], i: usize, t: f64) -> f64 {
        #[cfg(all(target_arch = "x86_64", feature = "std"))]
        if let (true, Ok(w)) = (avx2(), <[f64; 4]>::try_from(ws)) {
            let (range, per_nm) = (self.range_nm, self.coarse_per_nm);
            // SAFETY: the CPU has AVX2 and FMA (`avx2`).
            #[allow(unsafe_code)]
            let mean =
                unsafe { fast::group::bilinear_mean4(&self.coarse_kr, range, per_nm, (i, t), w) };
            if let Some(m) = mean {
                return m;
            }
        }
        let lo = self.range_nm.0;
        let last = self.coarse_kr.len() - 2;
        let mut sum = 0.0;
        for &w in ws {
            let x = (self.wavelength(w) - lo) * self.coarse_per_nm;
            let j = (x as usize).min(last);
            let s = (x - j as f64).clamp(0.0, 1.0);
            let (a, b) = (&self.coarse_kr[j], &self.coarse_kr[j + 1]);
            sum += (1.0 - s) * at_cos(a, i, t) + s * at_cos(b, i, t);
        }
        sum / ws.len().max(1) as f64
    }

    /// The density per solid angle of the continuous lobe's sampler at ωi (without 1 − P_δ).
    fn lobe_density(&self, wo: Vec3, wi: Vec3) -> f64 {
        if wi[2] <= 0.0 {
            return 0.0;
        }
        let cosine = wi[2] / PI;
        if self.lobe_weight == 0.0 {
            return cosine;
        }
        let beckmann = match unit([wo[0] + wi[0], wo[1] + wi[1], wo[2] + wi[2]]) {
            Some(h) if h[2] > 0.0 => {
                let c = h[2];
                let tan2 = ((1.0 - c) * (1.0 + c)).max(0.0) / (c * c);
                let a2 = self.alpha * self.alpha;
                let d = (-tan2 / a2).exp() / (PI * a2 * c * c * c * c);
                let dot = wo[0] * h[0] + wo[1] * h[1] + wo[2] * h[2];
                if dot > 0.0 { d * c / (4.0 * dot) } else { 0.0 }
            }
            _ => 0.0,
        };
        let p = self.lobe_weight * beckmann + (1.0 - self.lobe_weight) * cosine;
        if p.is_finite() { p } else { 0.0 }
    }

    /// Draws ωi from the continuous lobe's sampler with `u` ∈ [0, 1)³ (u₀ picks the part).
    fn sample_lobe(&self, wo: Vec3, u: [f64; 3]) -> Option<Vec3> {
        let (u1, u2) = (unit_interval(u[1]), unit_interval(u[2]));
        let (sin_phi, cos_phi) = (2.0 * PI * u2).sin_cos();
        let wi = if u[0] < self.lobe_weight {
            let tan2 = -self.alpha * self.alpha * (1.0 - u1).ln();
            let c = 1.0 / (1.0 + tan2).sqrt();
            let s = (tan2 * c * c).sqrt().min(1.0);
            let h = [s * cos_phi, s * sin_phi, c];
            let dot = wo[0] * h[0] + wo[1] * h[1] + wo[2] * h[2];
            [
                2.0 * dot * h[0] - wo[0],
                2.0 * dot * h[1] - wo[1],
                2.0 * dot * h[2] - wo[2],
            ]
        } else {
            let r = u1.sqrt();
            [r * cos_phi, r * sin_phi, (1.0 - u1).max(0.0).sqrt()]
        };
        upper(wi)
    }
}

/// Whether this CPU runs the fast mode's AVX2 + FMA per-hit code (detected once): the 4-lane
/// kernels of [`fast::group`] (their sums in another order than the one-wavelength path's: the
/// same values to ~1e-7 relative, tested) and, where they do not apply, the one-wavelength path
/// compiled for these features (Rust does not fuse a·b + c, so that copy gives the baseline's
/// values bit for bit).
#[cfg(all(target_arch = "x86_64", feature = "std"))]
#[inline]
fn avx2() -> bool {
    crate::kernel::Isa::detect() != crate::kernel::Isa::Portable
}

/// The hit's wavelengths in groups of 4 through `kernel` (a short last group repeats its last
/// wavelength), each group it declines (`None`) through `fallback` as a hit of its own;
/// `out` holds one value per wavelength.
#[cfg(all(target_arch = "x86_64", feature = "std"))]
#[inline(always)]
fn by_fours(
    hit: &Hit<'_>,
    out: &mut [f64],
    mut kernel: impl FnMut([f64; 4]) -> Option<[f64; 4]>,
    mut fallback: impl FnMut(&Hit<'_>, &mut [f64]),
) {
    let ws = hit.wavelengths_nm;
    for (i, os) in out.chunks_mut(4).enumerate() {
        let group = &ws[4 * i..(4 * i + 4).min(ws.len())];
        let w = core::array::from_fn(|l| group[l.min(group.len() - 1)]);
        match kernel(w) {
            Some(r) => os.copy_from_slice(&r[..os.len()]),
            None => fallback(
                &Hit {
                    wavelengths_nm: group,
                    ..*hit
                },
                os,
            ),
        }
    }
}

/// A table over the ALBEDO_NODES cos θo nodes at node i + t, linear between nodes i and i + 1.
#[inline(always)]
fn at_cos(v: &[f64; ALBEDO_NODES], i: usize, t: f64) -> f64 {
    (1.0 - t) * v[i] + t * v[i + 1]
}

/// The cos θo of node i of the P_δ estimates (0.02 at the first: the albedo quadrature's
/// grazing limit).
fn albedo_node(i: usize) -> f64 {
    (i as f64 / (ALBEDO_NODES - 1) as f64).max(0.02)
}

/// A number clamped into [0, 1) (NaN as 0), as the sampler's u.
fn unit_interval(u: f64) -> f64 {
    if u > 0.0 {
        u.min(1.0 - f64::EPSILON / 2.0)
    } else {
        0.0
    }
}

/// The thickness scale after the per-hit policy (clamped to [0, 10⁶], NaN as 1).
fn thickness_scale(s: f64) -> f64 {
    if s.is_nan() {
        1.0
    } else {
        s.clamp(0.0, MAX_THICKNESS_SCALE)
    }
}

/// ωo normalised and in the upper hemisphere, or `None`. A direction already of unit length to
/// rounding (a sample's ωi) is kept as it is, so that eval at a sample's direction gives the
/// sample's f bit for bit.
fn upper(w: Vec3) -> Option<Vec3> {
    let n2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
    let w = if (n2 - 1.0).abs() <= 4.0 * f64::EPSILON {
        w
    } else {
        unit(w)?
    };
    (w[2] > 0.0).then_some(w)
}

impl Bsdf for HeTorranceFilm {
    fn eval(&self, hit: &Hit<'_>, wo: Vec3, wi: Vec3, f: &mut [f64]) {
        assert_eq!(
            f.len(),
            hit.wavelengths_nm.len(),
            "one output per wavelength"
        );
        match (upper(wo), upper(wi)) {
            (Some(wo), Some(wi)) => self.eval_unit(hit, wo, wi, f),
            _ => f.fill(0.0),
        }
    }

    fn pdf(&self, hit: &Hit<'_>, wo: Vec3, wi: Vec3) -> f64 {
        let (Some(wo), Some(wi)) = (upper(wo), upper(wi)) else {
            return 0.0;
        };
        if !self.continuous {
            return 0.0;
        }
        (1.0 - self.p_delta(hit, wo[2])) * self.lobe_density(wo, wi)
    }

    fn sample(&self, hit: &Hit<'_>, wo: Vec3, u: [f64; 3], f: &mut [f64]) -> Option<Sample> {
        assert_eq!(
            f.len(),
            hit.wavelengths_nm.len(),
            "one output per wavelength"
        );
        let Some(wo) = upper(wo) else {
            f.fill(0.0);
            return None;
        };
        let p_delta = self.p_delta(hit, wo[2]);
        let u0 = unit_interval(u[0]);
        if u0 < p_delta {
            self.kr_unit(hit, wo[2], f);
            return Some(Sample {
                wi: mirror(wo),
                pdf: p_delta,
                lobe: Lobe::DeltaReflection,
            });
        }
        let rescaled = (u0 - p_delta) / (1.0 - p_delta);
        let Some(wi) = self.sample_lobe(wo, [rescaled, u[1], u[2]]) else {
            f.fill(0.0);
            return None;
        };
        let pdf = (1.0 - p_delta) * self.lobe_density(wo, wi);
        if pdf.is_nan() || pdf <= 0.0 {
            f.fill(0.0);
            return None;
        }
        self.eval_unit(hit, wo, wi, f);
        Some(Sample {
            wi,
            pdf,
            lobe: Lobe::Reflection,
        })
    }

    fn deltas(
        &self,
        hit: &Hit<'_>,
        wo: Vec3,
        reflection: &mut [f64],
        transmission: &mut [f64],
    ) -> DeltaDirections {
        let n = hit.wavelengths_nm.len();
        assert!(
            reflection.len() == n && transmission.len() == n,
            "one output per wavelength"
        );
        transmission.fill(0.0);
        let Some(wo) = upper(wo) else {
            reflection.fill(0.0);
            return DeltaDirections::default();
        };
        self.kr_unit(hit, wo[2], reflection);
        DeltaDirections {
            reflection: Some(mirror(wo)),
            transmission: None,
        }
    }

    fn range_nm(&self) -> (f64, f64) {
        self.range_nm
    }
}
