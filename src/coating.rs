//! A coating prepared for per-hit evaluation: what a path tracer calls at each hit, at its own
//! cos θ and a few "hero" wavelengths drawn at random per path, and what a wavefront renderer
//! calls for a batch of arbitrary (cos θ, λ) pairs.
//!
//! A [`Coating`] is built once from a [`Stack`] over a wavelength range (360–830 nm by default);
//! every material is checked over the whole range then, and its dispersion is held so that
//! ñ(λ) costs O(1) with no allocation and no search (a table's nodes are found through a uniform
//! index map). Evaluation is infallible, allocation-free and panic-free for any input (only a
//! slice-length mismatch panics): the wavelengths of a call are the SIMD lanes of the crate's
//! one recurrence step (paper, Eqs. 1–6) in its vectorisable arithmetic, and a lane it cannot do
//! exactly (a singular layer, a huge phase, grazing incidence, a non-finite value) is recomputed
//! by the exact scalar recurrence at that wavelength, as the batch kernel does.
//!
//! # Edge cases (one policy for every per-hit path)
//! - cos θ₀ is clamped to [0, 1], NaN counting as 0 (grazing), as everywhere in the crate.
//! - A wavelength outside the prepared range is clamped to it; NaN counts as the range's start.
//! - A thickness scale is clamped to [0, 10⁶]; NaN counts as 1.
//! - The `checked_*` calls report any such input as an [`crate::Error::InvalidParameter`]
//!   instead (for a renderer's debug build: a back-facing cos θ < 0 rendered as a mirror is a
//!   bug worth catching).

// Lane loops index several lane arrays in lockstep by design (that is what vectorises).
#![allow(clippy::needless_range_loop)]

#[cfg(not(feature = "std"))]
use crate::float::FloatFuncs;
use crate::prelude::*;
use alloc::sync::Arc;

use num_complex::Complex64;

use crate::error::{Error, Result};
use crate::material::{Dispersion, Formula, Material, NkTable, OutOfRange};
use crate::recurrence::{Response, Response32, run_exact};
use crate::step::{self, Cx, Exact, Fast, Incidence, IncidenceLanes, Medium, Real, Soa, at};
use crate::{Polarized, Stack};

/// The default prepared range, 360–830 nm (the CIE observers' range, and what hero-wavelength
/// sampling draws from).
pub const DEFAULT_RANGE_NM: (f64, f64) = (360.0, 830.0);

/// The largest thickness scale a per-hit call takes (larger values are clamped to it).
pub const MAX_THICKNESS_SCALE: f64 = 1e6;

/// Lanes per group of wavelengths (one AVX2 vector of f64; hero sets of 4 fill it exactly).
const LANES: usize = 4;

/// A stack prepared for per-hit evaluation over a wavelength range (see the module docs).
///
/// # Examples
/// ```
/// use multifilm::{Coating, Layer, Material, Stack};
/// let coat = Layer::new(Material::constant(1.38, 0.0)?, 100.0);
/// let stack = Stack::with_ambient_index(1.0, vec![coat], Material::constant(1.52, 0.0)?)?;
/// let coating = Coating::new(&stack)?;
/// // One hit: its own cos θ and four hero wavelengths.
/// let hero = [400.0, 517.5, 635.0, 752.5];
/// let mut r = [0.0; 4];
/// coating.reflectance(0.8, &hero, &mut r);
/// // The same values as sampling the stack at each wavelength.
/// for (&w, &r) in hero.iter().zip(&r) {
///     let direct = stack.sample(w)?.evaluate(0.8).r();
///     assert!((r - direct).abs() < 1e-13);
/// }
/// # Ok::<(), multifilm::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Coating {
    range_nm: (f64, f64),
    ambient: Index,
    /// Layers 1..N that are present (zero-thickness ones are absent), then the substrate.
    media: Vec<PreparedMedium>,
}

#[derive(Debug, Clone)]
struct PreparedMedium {
    index: Index,
    thickness_nm: f64,
}

/// A material's ñ(λ) held for O(1) evaluation, bit for bit [`Material::index_at`] inside its range.
#[derive(Debug, Clone)]
struct Index {
    dispersion: PreparedDispersion,
    /// The material's range when it clamps outside it (else the coating's range lies inside it).
    clamp_nm: Option<(f64, f64)>,
}

#[derive(Debug, Clone)]
enum PreparedDispersion {
    Constant(Complex64),
    Table(MappedTable),
    Formula {
        formula: Arc<Formula>,
        k_table: Option<MappedTable>,
    },
}

/// An n, k table with a uniform index map over its range: the node interval of a wavelength is
/// `map[bin]` or a few nodes after it, so a lookup needs no search.
#[derive(Debug, Clone)]
struct MappedTable {
    table: Arc<NkTable>,
    w0: f64,
    inv_bin: f64,
    /// For each uniform bin, the last node at or before the bin's start.
    map: Vec<u32>,
}

/// Bins per table node in the index map (at most this × the nodes, and at most 2¹⁶ bins).
const BINS_PER_NODE: usize = 4;

impl MappedTable {
    fn new(table: Arc<NkTable>) -> Self {
        let (w, _, _) = table.columns();
        let (w0, w1) = (w[0], w[w.len() - 1]);
        let bins = (BINS_PER_NODE * w.len()).clamp(1, 1 << 16);
        let width = (w1 - w0) / bins as f64;
        let inv_bin = if width > 0.0 { 1.0 / width } else { 0.0 };
        let map = (0..bins)
            .map(|b| {
                let start = w0 + b as f64 * width;
                let i = w.partition_point(|&x| x <= start).max(1) - 1;
                i.min(w.len().saturating_sub(2)) as u32
            })
            .collect();
        Self {
            table,
            w0,
            inv_bin,
            map,
        }
    }

    /// n + ik at λ, exactly as [`NkTable::interpolate_clamped`] (the same interval, the same
    /// arithmetic).
    #[inline(always)]
    fn at(&self, wavelength_nm: f64) -> Complex64 {
        let (w, n, k) = self.table.columns();
        let last = w.len() - 1;
        if wavelength_nm <= w[0] {
            return Complex64::new(n[0], k[0]);
        }
        if wavelength_nm >= w[last] {
            return Complex64::new(n[last], k[last]);
        }
        let bin = (((wavelength_nm - self.w0) * self.inv_bin) as usize).min(self.map.len() - 1);
        let mut i = self.map[bin] as usize;
        // The first node after λ is at most a few steps on (w[last] > λ ends the walk).
        while w[i + 1] <= wavelength_nm {
            i += 1;
        }
        while i > 0 && w[i] > wavelength_nm {
            i -= 1;
        }
        let (w0, w1) = (w[i], w[i + 1]);
        let t = (wavelength_nm - w0) / (w1 - w0);
        let lerp = |a: f64, b: f64| a + (b - a) * t;
        Complex64::new(lerp(n[i], n[i + 1]), lerp(k[i], k[i + 1]))
    }
}

/// Formula checks per nm of the prepared range (the formula must be valid at each).
const FORMULA_CHECKS_PER_NM: f64 = 1.0;

impl Index {
    /// `material` prepared for `range_nm`, which its data must cover (unless it clamps).
    fn new(material: &Material, range_nm: (f64, f64), what: &dyn Fn() -> String) -> Result<Self> {
        // Both ends through the material's own checks: an uncovered range is its error.
        material.index_at_named(range_nm.0, what)?;
        material.index_at_named(range_nm.1, what)?;
        let clamp_nm = match material.out_of_range() {
            OutOfRange::Clamp => material.range_nm(),
            OutOfRange::Error => None,
        };
        let dispersion = match material.dispersion() {
            Dispersion::Constant(c) => PreparedDispersion::Constant(*c),
            Dispersion::Table(t) => PreparedDispersion::Table(MappedTable::new(t.clone())),
            Dispersion::Formula {
                formula, k_table, ..
            } => {
                // A formula can fail inside its range (n² ≤ 0 at a pole): check it densely.
                let steps = ((range_nm.1 - range_nm.0) * FORMULA_CHECKS_PER_NM).ceil() as usize;
                for i in 0..=steps {
                    let t = i as f64 / steps.max(1) as f64;
                    material.index_at_named(range_nm.0 + t * (range_nm.1 - range_nm.0), what)?;
                }
                PreparedDispersion::Formula {
                    formula: formula.clone(),
                    k_table: k_table.clone().map(MappedTable::new),
                }
            }
        };
        Ok(Self {
            dispersion,
            clamp_nm,
        })
    }

    /// ñ at a wavelength inside the prepared range: bit for bit [`Material::index_at`] there.
    #[inline(always)]
    fn at(&self, wavelength_nm: f64) -> Complex64 {
        let w = match self.clamp_nm {
            Some((lo, hi)) => wavelength_nm.clamp(lo, hi),
            None => wavelength_nm,
        };
        match &self.dispersion {
            PreparedDispersion::Constant(c) => *c,
            PreparedDispersion::Table(t) => t.at(w),
            PreparedDispersion::Formula { formula, k_table } => {
                // Valid at every checked wavelength; between checks (a pole narrower than the
                // check spacing) n = 1 keeps the result finite.
                let n = formula.n_at_um(w * 1e-3).unwrap_or(1.0);
                let k = k_table.as_ref().map_or(0.0, |t| t.at(w).im);
                Complex64::new(n, k)
            }
        }
    }
}

/// One hit's inputs after the per-hit policy (see the module docs).
#[derive(Debug, Clone, Copy)]
struct Lane {
    cos_theta: f64,
    wavelength_nm: f64,
    thickness_scale: f64,
}

impl Coating {
    /// The stack prepared over [`DEFAULT_RANGE_NM`] (360–830 nm).
    ///
    /// # Errors
    /// As [`Coating::with_range_nm`].
    pub fn new(stack: &Stack) -> Result<Self> {
        Self::with_range_nm(stack, DEFAULT_RANGE_NM.0, DEFAULT_RANGE_NM.1)
    }

    /// The stack prepared over [min_nm, max_nm].
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a range that is not finite, positive and ordered;
    /// [`Error::WavelengthOutOfRange`] naming the first medium whose data does not cover the
    /// range (with its own range: narrow the coating's to fit); [`Error::FormulaInvalid`] where a
    /// formula fails inside the range; [`Error::AbsorbingAmbient`] if the ambient medium absorbs
    /// anywhere in it. A rough stack is prepared without its roughness (the smooth film); its
    /// rough model is the rough module's.
    pub fn with_range_nm(stack: &Stack, min_nm: f64, max_nm: f64) -> Result<Self> {
        if !(min_nm.is_finite() && max_nm.is_finite() && min_nm > 0.0 && min_nm <= max_nm) {
            return Err(Error::InvalidParameter {
                what: "coating wavelength range".to_string(),
                reason: format!("[{min_nm}, {max_nm}] nm is not a finite, positive, ordered range"),
            });
        }
        let range = (min_nm, max_nm);
        let ambient_name = || format!("ambient ({})", stack.ambient().name());
        let ambient = Index::new(stack.ambient(), range, &ambient_name)?;
        // The ambient must be transparent over the whole range (checked at its nodes and ends).
        for w in ambient_check_points(&ambient, range) {
            let n = ambient.at(w);
            if n.im != 0.0 {
                return Err(Error::AbsorbingAmbient {
                    what: ambient_name(),
                    k: n.im,
                    wavelength_nm: Some(w),
                });
            }
        }
        let mut media = Vec::with_capacity(stack.layers().len() + 1);
        for (i, layer) in stack.layers().iter().enumerate() {
            let what = || format!("layer {} ({})", i + 1, layer.material.name());
            let index = Index::new(&layer.material, range, &what)?;
            if layer.thickness_nm > 0.0 {
                media.push(PreparedMedium {
                    index,
                    thickness_nm: layer.thickness_nm,
                });
            }
        }
        let what = || format!("substrate ({})", stack.substrate().name());
        media.push(PreparedMedium {
            index: Index::new(stack.substrate(), range, &what)?,
            thickness_nm: 0.0,
        });
        Ok(Self {
            range_nm: range,
            ambient,
            media,
        })
    }

    /// The prepared wavelength range in nm.
    pub fn range_nm(&self) -> (f64, f64) {
        self.range_nm
    }

    /// R (unpolarized, Eq. 5) at one cos θ₀ for each of `wavelengths_nm` (any number; hero sets
    /// of 4 are one SIMD group). Infallible and allocation-free; the edge-case policy of the
    /// module docs applies.
    ///
    /// # Panics
    /// If `out.len() != wavelengths_nm.len()`.
    pub fn reflectance(&self, cos_theta: f64, wavelengths_nm: &[f64], out: &mut [f64]) {
        self.reflectance_scaled(cos_theta, 1.0, wavelengths_nm, out)
    }

    /// [`Coating::reflectance`] with every layer thickness multiplied by `thickness_scale` (a
    /// film whose thickness varies over a surface: a thickness texture, a draining soap film).
    /// Equal to rebuilding the stack at the scaled thicknesses.
    ///
    /// # Panics
    /// If `out.len() != wavelengths_nm.len()`.
    pub fn reflectance_scaled(
        &self,
        cos_theta: f64,
        thickness_scale: f64,
        wavelengths_nm: &[f64],
        out: &mut [f64],
    ) {
        assert_eq!(out.len(), wavelengths_nm.len(), "one output per wavelength");
        self.hero::<f64, false, _>(cos_theta, thickness_scale, wavelengths_nm, out, |r| r.r())
    }

    /// R, T and A per polarization (the full [`Response`]) at one cos θ₀ for each wavelength.
    ///
    /// # Panics
    /// If `out.len() != wavelengths_nm.len()`.
    pub fn evaluate(&self, cos_theta: f64, wavelengths_nm: &[f64], out: &mut [Response]) {
        self.evaluate_scaled(cos_theta, 1.0, wavelengths_nm, out)
    }

    /// [`Coating::evaluate`] with the layer thicknesses scaled (see
    /// [`Coating::reflectance_scaled`]).
    ///
    /// # Panics
    /// If `out.len() != wavelengths_nm.len()`.
    pub fn evaluate_scaled(
        &self,
        cos_theta: f64,
        thickness_scale: f64,
        wavelengths_nm: &[f64],
        out: &mut [Response],
    ) {
        assert_eq!(out.len(), wavelengths_nm.len(), "one output per wavelength");
        self.hero::<f64, true, _>(cos_theta, thickness_scale, wavelengths_nm, out, |r| r)
    }

    /// [`Coating::reflectance`] in f32 arithmetic (the lanes and the result; the dispersion is
    /// evaluated in f64). Error against f64: of order 1e-5 on the paper's stacks (measured in
    /// `tests/coating.rs`).
    ///
    /// # Panics
    /// If `out.len() != wavelengths_nm.len()`.
    pub fn reflectance_f32(&self, cos_theta: f32, wavelengths_nm: &[f32], out: &mut [f32]) {
        assert_eq!(out.len(), wavelengths_nm.len(), "one output per wavelength");
        self.hero_f32::<false, _>(cos_theta, 1.0, wavelengths_nm, out, |r| r.r())
    }

    /// [`Coating::evaluate`] in f32 arithmetic.
    ///
    /// # Panics
    /// If `out.len() != wavelengths_nm.len()`.
    pub fn evaluate_f32(&self, cos_theta: f32, wavelengths_nm: &[f32], out: &mut [Response32]) {
        assert_eq!(out.len(), wavelengths_nm.len(), "one output per wavelength");
        self.hero_f32::<true, _>(cos_theta, 1.0, wavelengths_nm, out, |r| r)
    }

    /// R for a batch of arbitrary (cos θᵢ, λᵢ) pairs (a wavefront of hits, each with its own
    /// wavelength): the pairs are the lanes.
    ///
    /// # Panics
    /// If the three slices differ in length.
    pub fn reflectance_pairs(&self, cos_theta: &[f64], wavelengths_nm: &[f64], out: &mut [f64]) {
        self.pairs::<f64, false, f64, _>(cos_theta, wavelengths_nm, out, |r| r.r())
    }

    /// The full [`Response`] for a batch of (cos θᵢ, λᵢ) pairs.
    ///
    /// # Panics
    /// If the three slices differ in length.
    pub fn evaluate_pairs(&self, cos_theta: &[f64], wavelengths_nm: &[f64], out: &mut [Response]) {
        self.pairs::<f64, true, f64, _>(cos_theta, wavelengths_nm, out, |r| r)
    }

    /// [`Coating::reflectance_pairs`] in f32 arithmetic.
    ///
    /// # Panics
    /// If the three slices differ in length.
    pub fn reflectance_pairs_f32(
        &self,
        cos_theta: &[f32],
        wavelengths_nm: &[f32],
        out: &mut [f32],
    ) {
        self.pairs::<f32, false, f32, _>(cos_theta, wavelengths_nm, out, |r| r.r())
    }

    /// [`Coating::evaluate_pairs`] in f32 arithmetic.
    ///
    /// # Panics
    /// If the three slices differ in length.
    pub fn evaluate_pairs_f32(
        &self,
        cos_theta: &[f32],
        wavelengths_nm: &[f32],
        out: &mut [Response32],
    ) {
        self.pairs::<f32, true, f32, _>(cos_theta, wavelengths_nm, out, |r| r)
    }

    /// [`Coating::reflectance_pairs`] on all of rayon's threads (blocks of pairs per task);
    /// results identical to the single-threaded call.
    ///
    /// # Panics
    /// If the three slices differ in length.
    #[cfg(feature = "rayon")]
    pub fn par_reflectance_pairs(
        &self,
        cos_theta: &[f64],
        wavelengths_nm: &[f64],
        out: &mut [f64],
    ) {
        par_blocks(cos_theta, wavelengths_nm, out, |c, w, o| {
            self.reflectance_pairs(c, w, o)
        })
    }

    /// [`Coating::evaluate_pairs`] on all of rayon's threads.
    ///
    /// # Panics
    /// If the three slices differ in length.
    #[cfg(feature = "rayon")]
    pub fn par_evaluate_pairs(
        &self,
        cos_theta: &[f64],
        wavelengths_nm: &[f64],
        out: &mut [Response],
    ) {
        par_blocks(cos_theta, wavelengths_nm, out, |c, w, o| {
            self.evaluate_pairs(c, w, o)
        })
    }

    /// [`Coating::reflectance`], but input outside the per-hit policy (cos θ₀ outside [0, 1] or
    /// NaN, a wavelength outside the prepared range or not finite) is an error instead of being
    /// clamped. The check costs a comparison per value.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first offending value.
    ///
    /// # Panics
    /// If `out.len() != wavelengths_nm.len()`.
    pub fn checked_reflectance(
        &self,
        cos_theta: f64,
        wavelengths_nm: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        self.check_hit(cos_theta, 1.0, wavelengths_nm)?;
        self.reflectance(cos_theta, wavelengths_nm, out);
        Ok(())
    }

    /// [`Coating::reflectance_scaled`] with the checks of [`Coating::checked_reflectance`] and a
    /// thickness scale that must be finite and in [0, [`MAX_THICKNESS_SCALE`]].
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first offending value.
    ///
    /// # Panics
    /// If `out.len() != wavelengths_nm.len()`.
    pub fn checked_reflectance_scaled(
        &self,
        cos_theta: f64,
        thickness_scale: f64,
        wavelengths_nm: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        self.check_hit(cos_theta, thickness_scale, wavelengths_nm)?;
        self.reflectance_scaled(cos_theta, thickness_scale, wavelengths_nm, out);
        Ok(())
    }

    fn check_hit(
        &self,
        cos_theta: f64,
        thickness_scale: f64,
        wavelengths_nm: &[f64],
    ) -> Result<()> {
        let bad = |what: &str, reason: String| {
            Err(Error::InvalidParameter {
                what: what.to_string(),
                reason,
            })
        };
        if !(0.0..=1.0).contains(&cos_theta) {
            return bad("cos θ", format!("{cos_theta} is outside [0, 1]"));
        }
        if !(0.0..=MAX_THICKNESS_SCALE).contains(&thickness_scale) {
            return bad(
                "thickness scale",
                format!("{thickness_scale} is outside [0, {MAX_THICKNESS_SCALE}]"),
            );
        }
        let (lo, hi) = self.range_nm;
        for (i, &w) in wavelengths_nm.iter().enumerate() {
            if !(lo..=hi).contains(&w) {
                return bad(
                    &format!("wavelength {i}"),
                    format!("{w} nm is outside the coating's range [{lo}, {hi}] nm"),
                );
            }
        }
        Ok(())
    }

    /// A lane after the per-hit policy.
    #[inline]
    fn lane(&self, cos_theta: f64, wavelength_nm: f64, thickness_scale: f64) -> Lane {
        let (lo, hi) = self.range_nm;
        let w = if wavelength_nm >= lo {
            wavelength_nm.min(hi)
        } else {
            lo
        };
        let scale = if thickness_scale.is_nan() {
            1.0
        } else {
            thickness_scale.clamp(0.0, MAX_THICKNESS_SCALE)
        };
        Lane {
            cos_theta: step::clamp_cos(cos_theta),
            wavelength_nm: w,
            thickness_scale: scale,
        }
    }

    /// Runs `out.len()` lanes in groups of [`LANES`] in precision `F`: lane `i` is `lane_of(i)`
    /// (a group's tail repeats its last lane), and `pick` takes what the caller wants.
    fn groups<F: Lanes, const WITH_TAU: bool, O>(
        &self,
        out: &mut [O],
        lane_of: impl Fn(usize) -> Lane,
        pick: impl Fn(F::Out) -> O,
    ) {
        let n = out.len();
        for (g, o) in out.chunks_mut(LANES).enumerate() {
            let lanes: [Lane; LANES] =
                core::array::from_fn(|l| lane_of((g * LANES + l).min(n - 1)));
            for (o, r) in o.iter_mut().zip(F::run::<WITH_TAU>(self, &lanes)) {
                *o = pick(r);
            }
        }
    }

    fn hero<F: Lanes, const WITH_TAU: bool, O>(
        &self,
        cos_theta: f64,
        thickness_scale: f64,
        wavelengths_nm: &[f64],
        out: &mut [O],
        pick: impl Fn(F::Out) -> O,
    ) {
        let lane = |i: usize| self.lane(cos_theta, wavelengths_nm[i], thickness_scale);
        self.groups::<F, WITH_TAU, O>(out, lane, pick)
    }

    fn hero_f32<const WITH_TAU: bool, O>(
        &self,
        cos_theta: f32,
        thickness_scale: f64,
        wavelengths_nm: &[f32],
        out: &mut [O],
        pick: impl Fn(Response32) -> O,
    ) {
        let lane =
            |i: usize| self.lane(cos_theta as f64, wavelengths_nm[i] as f64, thickness_scale);
        self.groups::<f32, WITH_TAU, O>(out, lane, pick)
    }

    fn pairs<F: Lanes, const WITH_TAU: bool, T: Copy + Into<f64>, O>(
        &self,
        cos_theta: &[T],
        wavelengths_nm: &[T],
        out: &mut [O],
        pick: impl Fn(F::Out) -> O,
    ) {
        assert!(
            cos_theta.len() == wavelengths_nm.len() && out.len() == cos_theta.len(),
            "one cos θ and one output per wavelength"
        );
        let lane = |i: usize| self.lane(cos_theta[i].into(), wavelengths_nm[i].into(), 1.0);
        self.groups::<F, WITH_TAU, O>(out, lane, pick)
    }

    /// The exact scalar recurrence for one lane (the fallback of the vectorised lanes).
    fn exact<const WITH_TAU: bool>(&self, lane: &Lane) -> Response {
        let w = lane.wavelength_nm;
        let k0 = 2.0 * core::f64::consts::PI / w * lane.thickness_scale;
        let n0 = self.ambient.at(w).re;
        let inc = Incidence::new(n0, lane.cos_theta);
        let last = self.media.len() - 1;
        let index = |j: usize| self.media[j].index.at(w);
        // Layers of zero (scaled) thickness are absent, as in the smooth recurrence.
        let present = |j: &usize| *j == last || k0 * self.media[*j].thickness_nm != 0.0;
        let media = (0..=last).rev().filter(present).map(|j| {
            let above = (0..j)
                .rev()
                .find(|i| present(i))
                .map_or(Complex64::new(n0, 0.0), index);
            let n = index(j);
            let mut m = Medium::new(n, k0 * self.media[j].thickness_nm, above);
            m.ambient_index = n.im == 0.0 && n.re == n0;
            m.flux_p = n0 * n0 / (m.eps_abs * m.eps_abs);
            m
        });
        let (gamma, tau, q_sub, sub) = run_exact::<WITH_TAU>(n0, &inc, media);
        let (reflectance, transmittance) =
            step::energies::<Exact, WITH_TAU>(gamma, tau, q_sub, &sub, inc.q0);
        Response {
            reflectance,
            transmittance,
            substrate_absorbs: sub.n.im > 0.0,
        }
    }
}

/// The indices of the bounding media (for the BSDFs of [`crate::bsdf`]: refracted directions,
/// the radiance factor η²).
impl Coating {
    /// The ambient medium's (real) index at a wavelength after the per-hit wavelength policy.
    pub fn ambient_index_at(&self, wavelength_nm: f64) -> f64 {
        self.ambient
            .at(self.lane(1.0, wavelength_nm, 1.0).wavelength_nm)
            .re
    }

    /// The substrate's index n + ik at a wavelength after the per-hit wavelength policy.
    pub fn substrate_index_at(&self, wavelength_nm: f64) -> Complex64 {
        let last = self.media.len() - 1;
        self.media[last]
            .index
            .at(self.lane(1.0, wavelength_nm, 1.0).wavelength_nm)
    }
}

/// `run` over blocks of pairs on all of rayon's threads.
///
/// # Panics
/// If the three slices differ in length.
#[cfg(feature = "rayon")]
fn par_blocks<O: Send>(
    cos_theta: &[f64],
    wavelengths_nm: &[f64],
    out: &mut [O],
    run: impl Fn(&[f64], &[f64], &mut [O]) + Sync,
) {
    use rayon::prelude::*;
    assert!(
        cos_theta.len() == wavelengths_nm.len() && out.len() == cos_theta.len(),
        "one cos θ and one output per wavelength"
    );
    const BLOCK: usize = 1024;
    out.par_chunks_mut(BLOCK)
        .zip(
            cos_theta
                .par_chunks(BLOCK)
                .zip(wavelengths_nm.par_chunks(BLOCK)),
        )
        .for_each(|(o, (c, w))| run(c, w, o));
}

/// The wavelengths of the ambient medium's table nodes inside the range, and the ends.
fn ambient_check_points(ambient: &Index, (lo, hi): (f64, f64)) -> Vec<f64> {
    let mut points = vec![lo, hi];
    let nodes = |t: &MappedTable| t.table.columns().0.to_vec();
    match &ambient.dispersion {
        PreparedDispersion::Constant(_) => {}
        PreparedDispersion::Table(t) => points.extend(nodes(t)),
        PreparedDispersion::Formula { k_table, .. } => {
            if let Some(t) = k_table {
                points.extend(nodes(t));
            }
        }
    }
    points.retain(|w| (lo..=hi).contains(w));
    points
}

/// The precisions of the per-hit lanes.
trait Lanes: Real {
    type Out: Copy;
    fn run<const WITH_TAU: bool>(c: &Coating, lanes: &[Lane; LANES]) -> [Self::Out; LANES];
}

impl Lanes for f64 {
    type Out = Response;
    fn run<const WITH_TAU: bool>(c: &Coating, lanes: &[Lane; LANES]) -> [Response; LANES] {
        let r = dispatch::<f64, WITH_TAU>(c, lanes);
        core::array::from_fn(|l| {
            if r.bad[l] {
                c.exact::<WITH_TAU>(&lanes[l])
            } else {
                Response {
                    reflectance: r.r[l],
                    transmittance: r.t[l],
                    substrate_absorbs: r.absorbs[l],
                }
            }
        })
    }
}

impl Lanes for f32 {
    type Out = Response32;
    fn run<const WITH_TAU: bool>(c: &Coating, lanes: &[Lane; LANES]) -> [Response32; LANES] {
        let r = dispatch::<f32, WITH_TAU>(c, lanes);
        core::array::from_fn(|l| {
            if r.bad[l] {
                let e = c.exact::<WITH_TAU>(&lanes[l]);
                Response32 {
                    reflectance: e.reflectance.map(|x| x as f32),
                    transmittance: e.transmittance.map(|x| x as f32),
                    substrate_absorbs: e.substrate_absorbs,
                }
            } else {
                Response32 {
                    reflectance: r.r[l],
                    transmittance: r.t[l],
                    substrate_absorbs: r.absorbs[l],
                }
            }
        })
    }
}

/// One layer `hi` above the medium `lo` for every lane: q, the lanes to recompute, the boundary
/// below the layer and the phase through it (as the grid kernel's `layer`). Returns q.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn layer_lanes<F: Real, const FMA: bool, const WITH_TAU: bool, const REAL: bool>(
    hi: &MediaLanes<F>,
    lo: &MediaLanes<F>,
    inc: &IncidenceLanes<F, LANES>,
    q_lo: &Soa<F, LANES>,
    g: &mut Polarized<Soa<F, LANES>>,
    t: &mut Polarized<Soa<F, LANES>>,
    bad: &mut [bool; LANES],
) -> Soa<F, LANES> {
    type A<F, const FMA: bool> = Fast<F, FMA>;
    let mut q = Soa::<F, LANES>::filled(F::ZERO);
    let mut lossy = false;
    for l in 0..LANES {
        let h = hi.get(l);
        let (ql, mag) = step::wave_number::<A<F, FMA>>(REAL, &boundary(&h, h.eps), &inc.get(l));
        bad[l] |= step::is_singular(mag, h.eps_abs, h.k0d, ql.im * h.k0d)
            | ((ql.re * h.k0d).abs() > F::PHASE_LIMIT);
        lossy |= ql.im != F::ZERO;
        q.set(l, ql);
    }
    if !REAL || lossy {
        layer_tail::<F, FMA, WITH_TAU, true>(hi, lo, &q, q_lo, g, t);
    } else {
        layer_tail::<F, FMA, WITH_TAU, false>(hi, lo, &q, q_lo, g, t);
    }
    q
}

/// The boundary below the layer and the phase through it, given q of every lane (`LOSSY =
/// false`: Im q = 0 in every lane, the phase is a rotation).
#[inline(always)]
fn layer_tail<F: Real, const FMA: bool, const WITH_TAU: bool, const LOSSY: bool>(
    hi: &MediaLanes<F>,
    lo: &MediaLanes<F>,
    q: &Soa<F, LANES>,
    q_lo: &Soa<F, LANES>,
    g: &mut Polarized<Soa<F, LANES>>,
    t: &mut Polarized<Soa<F, LANES>>,
) {
    type A<F, const FMA: bool> = Fast<F, FMA>;
    for l in 0..LANES {
        let (h, ql) = (hi.get(l), q.get(l));
        let below = boundary(&lo.get(l), h.eps);
        let (gamma, tau) =
            step::cross::<A<F, FMA>, WITH_TAU>(ql, q_lo.get(l), &below, at(g, l), at(t, l));
        let phase = step::phase::<A<F, FMA>>(LOSSY, ql.scale(h.k0d));
        let (gl, tl) = step::propagate::<A<F, FMA>, WITH_TAU>(gamma, tau, phase);
        g.s.set(l, gl.s);
        g.p.set(l, gl.p);
        if WITH_TAU {
            t.s.set(l, tl.s);
            t.p.set(l, tl.p);
        }
    }
}

/// One medium of one lane at its wavelength.
#[derive(Clone, Copy)]
struct LaneMedium<F> {
    n: Cx<F>,
    eps: Cx<F>,
    eps_abs: F,
    k0d: F,
}

/// One prepared medium at every lane's wavelength, structure of arrays: ñ, ε = ñ², |ε| = |ñ|²
/// and k₀d (k₀ with the lane's thickness scale).
#[derive(Clone, Copy)]
struct MediaLanes<F> {
    n: Soa<F, LANES>,
    eps: Soa<F, LANES>,
    eps_abs: [F; LANES],
    k0d: [F; LANES],
}

impl<F: Real> MediaLanes<F> {
    #[inline(always)]
    fn of<const FMA: bool>(m: &PreparedMedium, lanes: &[Lane; LANES], k0: &[f64; LANES]) -> Self {
        let mut n = Soa::filled(F::ZERO);
        let mut k0d = [F::ZERO; LANES];
        for l in 0..LANES {
            let x = m.index.at(lanes[l].wavelength_nm);
            n.set(l, Cx::new(F::of(x.re), F::of(x.im)));
            k0d[l] = F::of(k0[l] * m.thickness_nm);
        }
        let mut eps = Soa::filled(F::ZERO);
        let mut eps_abs = [F::ZERO; LANES];
        for l in 0..LANES {
            let x = n.get(l);
            eps.set(l, x.mul::<FMA>(x));
            eps_abs[l] = x.norm_sqr::<FMA>();
        }
        Self {
            n,
            eps,
            eps_abs,
            k0d,
        }
    }

    #[inline(always)]
    fn get(&self, l: usize) -> LaneMedium<F> {
        LaneMedium {
            n: self.n.get(l),
            eps: self.eps.get(l),
            eps_abs: self.eps_abs[l],
            k0d: self.k0d[l],
        }
    }
}

/// The boundary data of `lo` under a medium of ε = `hi_eps` (the p scale c = 1: it cancels, and
/// the grid kernel's power-of-two scale changes no rounding).
#[inline(always)]
fn boundary<F: Real>(lo: &LaneMedium<F>, hi_eps: Cx<F>) -> Medium<F> {
    Medium {
        n: lo.n,
        eps: lo.eps,
        eps_abs: lo.eps_abs,
        k0d: lo.k0d,
        pa: lo.eps,
        pb: hi_eps,
        real: false,
        ambient_index: false,
        flux_p: F::ZERO,
        present: true,
    }
}

/// The results of one group of lanes.
struct LaneResults<F> {
    r: [Polarized<F>; LANES],
    t: [Polarized<F>; LANES],
    absorbs: [bool; LANES],
    /// Lanes to recompute exactly.
    bad: [bool; LANES],
}

/// Runs the lanes on the best instruction set of this CPU.
#[inline]
fn dispatch<F: Real, const WITH_TAU: bool>(c: &Coating, lanes: &[Lane; LANES]) -> LaneResults<F> {
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    {
        if crate::kernel::Isa::detect() != crate::kernel::Isa::Portable {
            // SAFETY: `Isa::detect` returned AVX2+FMA or AVX-512 (which includes both), so this
            // CPU has the features the copy is compiled with.
            #[allow(unsafe_code)]
            return unsafe { lanes_avx2::<F, WITH_TAU>(c, lanes) };
        }
    }
    lanes_generic::<F, false, WITH_TAU>(c, lanes)
}

/// The lanes compiled for AVX2 + FMA.
#[cfg(all(target_arch = "x86_64", feature = "std"))]
#[target_feature(enable = "avx2,fma")]
fn lanes_avx2<F: Real, const WITH_TAU: bool>(c: &Coating, lanes: &[Lane; LANES]) -> LaneResults<F> {
    lanes_generic::<F, true, WITH_TAU>(c, lanes)
}

/// One group of lanes (wavelengths, or (cos θ, λ) pairs) through the step, bottom-up: the media
/// of every lane are evaluated on the way (each lane at its own wavelength), the boundary data
/// formed from the neighbours (the p scale c = 1: it cancels, and the power-of-two scale of the
/// grid kernel changes no rounding), lanes the fast arithmetic cannot do exactly flagged.
#[inline(always)]
fn lanes_generic<F: Real, const FMA: bool, const WITH_TAU: bool>(
    c: &Coating,
    lanes: &[Lane; LANES],
) -> LaneResults<F> {
    type A<F, const FMA: bool> = Fast<F, FMA>;
    let last = c.media.len() - 1;
    let mut bad = [false; LANES];
    let mut k0 = [0.0f64; LANES];
    let mut n0 = [0.0f64; LANES];
    let mut inc = IncidenceLanes::<F, LANES>::unset();
    for l in 0..LANES {
        let w = lanes[l].wavelength_nm;
        k0[l] = 2.0 * core::f64::consts::PI / w * lanes[l].thickness_scale;
        n0[l] = c.ambient.at(w).re;
        let one_inc = Incidence::new(F::of(n0[l]), F::of(lanes[l].cos_theta));
        inc.set(l, one_inc);
        // A zero thickness scale removes the layers: the exact path leaves them out.
        bad[l] = !step::fast_lane_is_exact(&one_inc) | (lanes[l].thickness_scale == 0.0);
    }
    // The substrate of every lane.
    let sub = MediaLanes::<F>::of::<FMA>(&c.media[last], lanes, &k0);
    let mut lo = sub;
    let mut q_lo = Soa::<F, LANES>::filled(F::ZERO);
    for l in 0..LANES {
        let m = boundary(&sub.get(l), sub.get(l).eps);
        q_lo.set(l, step::wave_number::<A<F, FMA>>(false, &m, &inc.get(l)).0);
    }
    let q_sub = q_lo;
    let mut g = Polarized::both(Soa::<F, LANES>::filled(F::ZERO));
    let mut t = Polarized::both(Soa::<F, LANES>::new([F::ONE; LANES], [F::ZERO; LANES]));
    for j in (0..last).rev() {
        let hi = MediaLanes::<F>::of::<FMA>(&c.media[j], lanes, &k0);
        // A layer transparent at every lane's wavelength (the common case) takes the real
        // square root and, below its critical angle everywhere, a pure rotation for the phase.
        let real = (0..LANES).all(|l| hi.n.im[l] == F::ZERO);
        let q = if real {
            layer_lanes::<F, FMA, WITH_TAU, true>(&hi, &lo, &inc, &q_lo, &mut g, &mut t, &mut bad)
        } else {
            layer_lanes::<F, FMA, WITH_TAU, false>(&hi, &lo, &inc, &q_lo, &mut g, &mut t, &mut bad)
        };
        q_lo = q;
        lo = hi;
    }
    let mut r = [Polarized::both(F::ZERO); LANES];
    let mut tt = [Polarized::both(F::ZERO); LANES];
    let mut absorbs = [false; LANES];
    for l in 0..LANES {
        let q0 = Cx::real(inc.q0[l]);
        let n0 = F::of(n0[l]);
        let top = boundary(&lo.get(l), Cx::real(n0 * n0));
        let (gamma, tau) =
            step::cross::<A<F, FMA>, WITH_TAU>(q0, q_lo.get(l), &top, at(&g, l), at(&t, l));
        let mut s = boundary(&sub.get(l), sub.get(l).eps);
        s.flux_p = n0 * n0 / (s.eps_abs * s.eps_abs);
        (r[l], tt[l]) =
            step::energies::<A<F, FMA>, WITH_TAU>(gamma, tau, q_sub.get(l), &s, inc.q0[l]);
        absorbs[l] = s.n.im > F::ZERO;
        bad[l] |= !(r[l].s + r[l].p + tt[l].s + tt[l].p).finite();
    }
    LaneResults {
        r,
        t: tt,
        absorbs,
        bad,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (the crate has no rand dependency).
    fn uniform(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn prepared_dispersion_is_the_material_bit_for_bit() {
        let mut seed = 1;
        let mut checked = 0;
        for entry in crate::library::entries() {
            let material = crate::library::from_name(entry.name).unwrap();
            let (lo, hi) = entry.range_nm.unwrap_or((200.0, 2000.0));
            let index = Index::new(&material, (lo, hi), &|| entry.name.to_string()).unwrap();
            let mut points: Vec<f64> = (0..2000)
                .map(|_| lo + (hi - lo) * uniform(&mut seed))
                .collect();
            points.extend([lo, hi]);
            if let Dispersion::Table(t) = material.dispersion() {
                // Every node and its neighbours in floating point.
                for &w in t.columns().0 {
                    points.extend([w, w.next_up(), w.next_down()]);
                }
            }
            for w in points.into_iter().filter(|w| (lo..=hi).contains(w)) {
                let want = material.index_at(w).unwrap();
                let got = index.at(w);
                assert!(
                    got.re.to_bits() == want.re.to_bits() && got.im.to_bits() == want.im.to_bits(),
                    "{} at {w} nm: {got} vs {want}",
                    entry.name
                );
                checked += 1;
            }
        }
        assert!(checked > 50_000, "{checked}");
    }

    #[test]
    fn a_table_with_uneven_nodes_maps_every_interval() {
        // Nodes 1e-3 nm apart next to nodes 100 nm apart: bins hold many nodes.
        let mut rows = vec![[300.0, 1.0, 0.0]];
        for i in 1..50 {
            rows.push([300.0 + i as f64 * 1e-3, 1.0 + i as f64 * 0.01, 0.1]);
        }
        rows.push([900.0, 2.0, 0.5]);
        let material = Material::table("uneven", &rows).unwrap();
        let index = Index::new(&material, (300.0, 900.0), &|| "uneven".to_string()).unwrap();
        let mut seed = 7;
        for _ in 0..20_000 {
            let w = 300.0 + 600.0 * uniform(&mut seed).powi(3);
            assert_eq!(index.at(w), material.index_at(w).unwrap(), "{w}");
        }
    }
}
