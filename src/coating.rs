//! A coating prepared for per-hit evaluation: what a path tracer calls at each hit, at its own
//! cos θ and a few "hero" wavelengths drawn at random per path ([`Coating::reflectance`]), and
//! what a wavefront renderer calls for a batch of such hits ([`Coating::reflectance_hits`]) or of
//! arbitrary (cos θ, λ) pairs ([`Coating::reflectance_pairs`]). A batch lets the CPU overlap the
//! hits: one hit alone is a chain of square roots, polynomials and boundaries that waits on
//! itself (on the machine measured, ~200 ns per hero hit of 4 one call at a time, ~95 ns per hit
//! in a batch; `docs/performance.md`).
//!
//! A [`Coating`] is built once from a [`Stack`] over a wavelength range (360–830 nm by default);
//! every material is checked over the whole range then, and its dispersion is held so that
//! ñ(λ) costs O(1) with no allocation and no search (a table's interval is found through uniform
//! bins of at most one node each). Evaluation is infallible, allocation-free and panic-free for
//! any input (only a slice-length mismatch panics): the wavelengths of a call are the SIMD lanes
//! of the crate's one recurrence step (paper, Eqs. 1–6) in its vectorisable arithmetic and its
//! ratio form (γ and τ carried as N/D, one division per lane at the end: `step::cross_ratio`),
//! and a lane it cannot do exactly (a singular layer, a huge phase, grazing incidence, a
//! non-finite value) is recomputed by the exact scalar recurrence at that wavelength, as the batch
//! kernel does.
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
use crate::step::{
    self, Cx, Exact, Fast, Incidence, IncidenceLanes, Medium, Ratio, Real, Scalar, Soa,
};
use crate::{Polarized, Stack};

/// The default prepared range, 360–830 nm (the CIE observers' range, and what hero-wavelength
/// sampling draws from).
pub const DEFAULT_RANGE_NM: (f64, f64) = (360.0, 830.0);

/// The largest thickness scale a per-hit call takes (larger values are clamped to it).
pub const MAX_THICKNESS_SCALE: f64 = 1e6;

/// Lanes per group of wavelengths (one AVX2 vector of f64; hero sets of 4 fill it exactly).
const LANES: usize = 4;

/// Lanes per group of pairs (one AVX2 vector of f32, two of f64: measured fewer instructions
/// per pair than groups of 4 in f64 too) and of f32 hero sets larger than 4.
const LANES_F32: usize = 8;

/// Lanes per group of pairs on a CPU with AVX-512: four 512-bit vectors of f64, two of f32.
#[cfg(all(target_arch = "x86_64", feature = "std"))]
const WIDE_LANES: usize = 32;

/// 512-bit vectors of f64 per group of [`WIDE_LANES`].
#[cfg(all(target_arch = "x86_64", feature = "std"))]
const WIDE_K: usize = WIDE_LANES / 8;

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
    Table(FastTable),
    Formula {
        formula: Arc<Formula>,
        k_table: Option<FastTable>,
    },
}

/// An n, k table held for a branch-free O(1) lookup over the part of its range a coating
/// reaches: uniform bins that each hold at most one node, so that the node interval of λ is the
/// bin's or the next one (one comparison), and per interval its start, width and n, k
/// differences, so that the interpolation is [`NkTable::interpolate_clamped`]'s arithmetic (bit
/// for bit: the differences are the same operations, done once).
#[derive(Debug, Clone)]
struct FastTable {
    table: Arc<NkTable>,
    /// The reachable part of the table's range: λ is clamped to it.
    lo: f64,
    hi: f64,
    inv_bin: f64,
    /// The number of bins − 1.
    last_bin: usize,
    /// Empty when no bin count up to [`MAX_BINS`] separates the nodes: a binary search then.
    bins: Vec<Bin>,
    /// One per node: the interval that starts there (the last one has width 1 and no slope, so
    /// that λ at the last node gives its values exactly).
    cells: Vec<Cell>,
}

/// A uniform bin: λ < `split` (the one node inside the bin, or +∞) is in interval `cell[0]`,
/// else in `cell[1]`.
#[derive(Debug, Clone, Copy)]
struct Bin {
    split: f64,
    cell: [u32; 2],
}

/// A table interval: n(λ) = n + dn·t, k(λ) = k + dk·t with t = (λ − w)/width.
#[derive(Debug, Clone, Copy)]
struct Cell {
    w: f64,
    width: f64,
    n: f64,
    dn: f64,
    k: f64,
    dk: f64,
}

impl Cell {
    /// n + ik at λ = `x` (the operations of [`NkTable::interpolate_clamped`]).
    #[inline(always)]
    fn at(&self, x: f64) -> Complex64 {
        let t = (x - self.w) / self.width;
        Complex64::new(self.n + self.dn * t, self.k + self.dk * t)
    }
}

/// The most bins a table gets (16 bytes each).
const MAX_BINS: usize = 1 << 14;

impl FastTable {
    fn new(table: Arc<NkTable>, (range_lo, range_hi): (f64, f64)) -> Self {
        let (w, n, k) = table.columns();
        let m = w.len();
        let cells = (0..m)
            .map(|i| match i + 1 < m {
                true => Cell {
                    w: w[i],
                    width: w[i + 1] - w[i],
                    n: n[i],
                    dn: n[i + 1] - n[i],
                    k: k[i],
                    dk: k[i + 1] - k[i],
                },
                false => Cell {
                    w: w[i],
                    width: 1.0,
                    n: n[i],
                    dn: 0.0,
                    k: k[i],
                    dk: 0.0,
                },
            })
            .collect();
        let (lo, hi) = (
            range_lo.clamp(w[0], w[m - 1]),
            range_hi.clamp(w[0], w[m - 1]),
        );
        let mut out = Self {
            table: table.clone(),
            lo,
            hi,
            inv_bin: 0.0,
            last_bin: 0,
            bins: Vec::new(),
            cells,
        };
        // The nodes below `lo` lie below every λ; those in [lo, hi] are spread over the bins.
        let below = w.partition_point(|&x| x < lo);
        let inside = &w[below..w.partition_point(|&x| x <= hi)];
        let mut bins = 2 * (inside.len() + 1);
        while bins <= MAX_BINS {
            let width = (hi - lo) / bins as f64;
            out.inv_bin = if width > 0.0 { 1.0 / width } else { 0.0 };
            out.last_bin = bins - 1;
            // The bin of a node by the lookup's own arithmetic: bin(λ) is monotone in λ, so a
            // node in an earlier bin lies below every λ of a bin, one in a later bin above.
            let mut split = vec![f64::INFINITY; bins];
            let mut before = vec![0u32; bins + 1];
            let mut crowded = false;
            for &x in inside {
                let b = out.bin(x);
                crowded |= split[b].is_finite();
                split[b] = x;
                before[b + 1] += 1;
            }
            if !crowded {
                let mut count = below as u32;
                out.bins = (0..bins)
                    .map(|b| {
                        count += before[b];
                        // The nodes ≤ λ number `count` (+1 from the split): the interval index
                        // is one less (λ ≥ lo ≥ the first node, so the count is never 0 there).
                        Bin {
                            split: split[b],
                            cell: [count.saturating_sub(1), count],
                        }
                    })
                    .collect();
                return out;
            }
            bins *= 2;
        }
        out
    }

    /// The bin of λ in [lo, hi]: ⌊(λ − lo)/width⌋ (a monotone map of λ, which is all the bins
    /// need), at most the last bin.
    #[inline(always)]
    fn bin(&self, x: f64) -> usize {
        let f = (x - self.lo) * self.inv_bin;
        let f = if f < self.last_bin as f64 {
            f
        } else {
            self.last_bin as f64
        };
        // f is in [0, 2¹⁴]: a 32-bit conversion is exact and cheaper than one to usize.
        f as u32 as usize
    }

    /// λ clamped to [lo, hi] (NaN to lo).
    #[inline(always)]
    fn clamp(&self, wavelength_nm: f64) -> f64 {
        let x = if wavelength_nm > self.lo {
            wavelength_nm
        } else {
            self.lo
        };
        if x < self.hi { x } else { self.hi }
    }

    /// The interval of λ in [lo, hi].
    #[inline(always)]
    fn cell(&self, x: f64) -> Cell {
        if self.bins.is_empty() {
            let w = self.table.columns().0;
            let i = w.partition_point(|&w| w <= x).max(1) - 1;
            self.cells[i.min(self.cells.len() - 1)]
        } else {
            self.binned_cell(x, self.bin(x))
        }
    }

    /// The interval of λ = `x` in [lo, hi] from its bin `bin` ([`FastTable::bin`]; a table
    /// with bins).
    #[inline(always)]
    fn binned_cell(&self, x: f64, bin: usize) -> Cell {
        let bin = self.bins[..=self.last_bin][bin.min(self.last_bin)];
        let i = bin.cell[(x >= bin.split) as usize] as usize;
        self.cells[i.min(self.cells.len() - 1)]
    }

    /// n + ik at λ, exactly as [`NkTable::interpolate_clamped`] for λ in the coating's range.
    #[inline(always)]
    fn at(&self, wavelength_nm: f64) -> Complex64 {
        let x = self.clamp(wavelength_nm);
        self.cell(x).at(x)
    }

    /// [`FastTable::at`] at `L` wavelengths: the clamps and bins as lane arrays, one load of
    /// the bin and one of the interval per lane, the interpolation as lane arrays.
    #[inline(always)]
    fn lanes<const L: usize>(&self, w: &[f64; L]) -> ([f64; L], [f64; L]) {
        let mut re = [0.0; L];
        let mut im = [0.0; L];
        if self.bins.is_empty() {
            for l in 0..L {
                let x = self.at(w[l]);
                (re[l], im[l]) = (x.re, x.im);
            }
            return (re, im);
        }
        // In stages, so that the arithmetic runs on whole vectors and only the loads are per
        // lane: the clamps and bins, the loads, the interpolation (the operations of `at`).
        let mut x = [0.0; L];
        let mut bin = [0usize; L];
        for l in 0..L {
            x[l] = self.clamp(w[l]);
            bin[l] = self.bin(x[l]);
        }
        let mut cell = [self.cells[0]; L];
        for l in 0..L {
            cell[l] = self.binned_cell(x[l], bin[l]);
        }
        for l in 0..L {
            let n = cell[l].at(x[l]);
            (re[l], im[l]) = (n.re, n.im);
        }
        (re, im)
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
            Dispersion::Table(t) => PreparedDispersion::Table(FastTable::new(t.clone(), range_nm)),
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
                    k_table: k_table.clone().map(|t| FastTable::new(t, range_nm)),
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

impl Index {
    /// ñ at each of `L` wavelengths inside the prepared range (as [`Index::at`]), as real and
    /// imaginary lane arrays; the kind of dispersion is matched once for all lanes.
    #[inline(always)]
    fn lanes<const L: usize>(&self, w: &[f64; L]) -> ([f64; L], [f64; L]) {
        let (mut re, mut im) = ([0.0; L], [0.0; L]);
        match &self.dispersion {
            PreparedDispersion::Constant(c) => return ([c.re; L], [c.im; L]),
            // The table clamps to its own range (the material's).
            PreparedDispersion::Table(t) => return t.lanes(w),
            PreparedDispersion::Formula { .. } => {
                for l in 0..L {
                    let x = self.at(w[l]);
                    (re[l], im[l]) = (x.re, x.im);
                }
            }
        }
        (re, im)
    }
}

/// A thickness scale after the per-hit policy: clamped to [0, [`MAX_THICKNESS_SCALE`]], NaN to 1.
#[inline(always)]
fn clamp_scale(thickness_scale: f64) -> f64 {
    if thickness_scale.is_nan() {
        1.0
    } else {
        thickness_scale.clamp(0.0, MAX_THICKNESS_SCALE)
    }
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
        self.pairs::<f64, LANES_F32, 2, false, f64, _>(cos_theta, wavelengths_nm, None, out, |r| {
            r.r()
        })
    }

    /// The full [`Response`] for a batch of (cos θᵢ, λᵢ) pairs.
    ///
    /// # Panics
    /// If the three slices differ in length.
    pub fn evaluate_pairs(&self, cos_theta: &[f64], wavelengths_nm: &[f64], out: &mut [Response]) {
        self.pairs::<f64, LANES_F32, 2, true, f64, _>(cos_theta, wavelengths_nm, None, out, |r| r)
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
        self.pairs::<f32, LANES_F32, 0, false, f32, _>(cos_theta, wavelengths_nm, None, out, |r| {
            r.r()
        })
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
        self.pairs::<f32, LANES_F32, 0, true, f32, _>(cos_theta, wavelengths_nm, None, out, |r| r)
    }

    /// [`Coating::reflectance_pairs`] with a thickness scale per pair: pair `i`'s layer
    /// thicknesses are multiplied by `thickness_scale[i]` (a film whose thickness varies over a
    /// surface, one hit per pair), with the policy of [`Coating::reflectance_scaled`]. Equal to
    /// that call per pair.
    ///
    /// # Panics
    /// If the four slices differ in length.
    pub fn reflectance_pairs_scaled(
        &self,
        cos_theta: &[f64],
        wavelengths_nm: &[f64],
        thickness_scale: &[f64],
        out: &mut [f64],
    ) {
        let s = Some(thickness_scale);
        self.pairs::<f64, LANES_F32, 2, false, f64, _>(cos_theta, wavelengths_nm, s, out, |r| r.r())
    }

    /// [`Coating::evaluate_pairs`] with a thickness scale per pair (see
    /// [`Coating::reflectance_pairs_scaled`]).
    ///
    /// # Panics
    /// If the four slices differ in length.
    pub fn evaluate_pairs_scaled(
        &self,
        cos_theta: &[f64],
        wavelengths_nm: &[f64],
        thickness_scale: &[f64],
        out: &mut [Response],
    ) {
        let s = Some(thickness_scale);
        self.pairs::<f64, LANES_F32, 2, true, f64, _>(cos_theta, wavelengths_nm, s, out, |r| r)
    }

    /// [`Coating::reflectance_pairs_scaled`] in f32 arithmetic.
    ///
    /// # Panics
    /// If the four slices differ in length.
    pub fn reflectance_pairs_scaled_f32(
        &self,
        cos_theta: &[f32],
        wavelengths_nm: &[f32],
        thickness_scale: &[f32],
        out: &mut [f32],
    ) {
        let s = Some(thickness_scale);
        self.pairs::<f32, LANES_F32, 0, false, f32, _>(cos_theta, wavelengths_nm, s, out, |r| r.r())
    }

    /// [`Coating::evaluate_pairs_scaled`] in f32 arithmetic.
    ///
    /// # Panics
    /// If the four slices differ in length.
    pub fn evaluate_pairs_scaled_f32(
        &self,
        cos_theta: &[f32],
        wavelengths_nm: &[f32],
        thickness_scale: &[f32],
        out: &mut [Response32],
    ) {
        let s = Some(thickness_scale);
        self.pairs::<f32, LANES_F32, 0, true, f32, _>(cos_theta, wavelengths_nm, s, out, |r| r)
    }

    /// R for a batch of hits, each its own cos θ and a hero set of `N` wavelengths (a wavefront
    /// renderer's hits): `out[i]` equals [`Coating::reflectance`]`(cos_theta[i],
    /// &wavelengths_nm[i], ..)` to rounding (≤ 1e-15; the lanes are grouped across hits, so a
    /// hit may take another vector width). One call for many hits lets the CPU overlap them: a
    /// single hit is a latency chain of square roots, polynomials and the boundaries (see
    /// `docs/performance.md`).
    ///
    /// ```
    /// use multifilm::{Coating, Layer, Material, Stack};
    /// let coat = Layer::new(Material::constant(1.38, 0.0)?, 100.0);
    /// let stack = Stack::with_ambient_index(1.0, vec![coat], Material::constant(1.52, 0.0)?)?;
    /// let coating = Coating::new(&stack)?;
    /// let cos = [0.9, 0.3];
    /// let hero = [[400.0, 517.5, 635.0, 752.5], [480.0, 597.5, 715.0, 802.5]];
    /// let mut r = [[0.0; 4]; 2];
    /// coating.reflectance_hits(&cos, &hero, &mut r);
    /// let mut one = [0.0; 4];
    /// coating.reflectance(0.3, &hero[1], &mut one);
    /// assert!(r[1].iter().zip(&one).all(|(a, b)| (a - b).abs() <= 1e-15));
    /// # Ok::<(), multifilm::Error>(())
    /// ```
    ///
    /// # Panics
    /// If the three slices differ in length.
    pub fn reflectance_hits<const N: usize>(
        &self,
        cos_theta: &[f64],
        wavelengths_nm: &[[f64; N]],
        out: &mut [[f64; N]],
    ) {
        self.hits::<f64, LANES_F32, 2, false, f64, _, N>(cos_theta, wavelengths_nm, out, |r| r.r())
    }

    /// The full [`Response`] for a batch of hero hits (see [`Coating::reflectance_hits`]).
    ///
    /// # Panics
    /// If the three slices differ in length.
    pub fn evaluate_hits<const N: usize>(
        &self,
        cos_theta: &[f64],
        wavelengths_nm: &[[f64; N]],
        out: &mut [[Response; N]],
    ) {
        self.hits::<f64, LANES_F32, 2, true, f64, _, N>(cos_theta, wavelengths_nm, out, |r| r)
    }

    /// [`Coating::reflectance_hits`] in f32 arithmetic.
    ///
    /// # Panics
    /// If the three slices differ in length.
    pub fn reflectance_hits_f32<const N: usize>(
        &self,
        cos_theta: &[f32],
        wavelengths_nm: &[[f32; N]],
        out: &mut [[f32; N]],
    ) {
        self.hits::<f32, LANES_F32, 0, false, f32, _, N>(cos_theta, wavelengths_nm, out, |r| r.r())
    }

    /// [`Coating::evaluate_hits`] in f32 arithmetic.
    ///
    /// # Panics
    /// If the three slices differ in length.
    pub fn evaluate_hits_f32<const N: usize>(
        &self,
        cos_theta: &[f32],
        wavelengths_nm: &[[f32; N]],
        out: &mut [[Response32; N]],
    ) {
        self.hits::<f32, LANES_F32, 0, true, f32, _, N>(cos_theta, wavelengths_nm, out, |r| r)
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

    /// A wavelength after the per-hit policy: clamped to the range, NaN to its start.
    #[inline(always)]
    fn clamp_wavelength(&self, wavelength_nm: f64) -> f64 {
        let (lo, hi) = self.range_nm;
        let w = if wavelength_nm >= lo {
            wavelength_nm
        } else {
            lo
        };
        if w < hi { w } else { hi }
    }

    /// Runs `out.len()` lanes in groups of `L` in precision `F` (`K` whole vectors of it per
    /// group where that makes `L`: [`Lanes::run`]): lane `i` is at `cos_of(i)` and `w_of(i)`
    /// after the per-hit policy, with the thickness scale `scale_of(i)` (the caller applies its
    /// policy; a group's tail repeats its last lane), and `pick` takes what the caller wants.
    #[inline(always)]
    fn groups<F: Lanes, const L: usize, const K: usize, const WITH_TAU: bool, O>(
        &self,
        out: &mut [O],
        cos_of: impl Fn(usize) -> f64,
        w_of: impl Fn(usize) -> f64,
        scale_of: impl Fn(usize) -> f64,
        pick: impl Fn(F::Out) -> O,
    ) {
        let n = out.len();
        for (g, o) in out.chunks_mut(L).enumerate() {
            let mut group = Group {
                cos: [0.0; L],
                w: [0.0; L],
                scale: [0.0; L],
            };
            for l in 0..L {
                let i = (g * L + l).min(n - 1);
                group.cos[l] = step::clamp_cos(cos_of(i));
                group.w[l] = self.clamp_wavelength(w_of(i));
                group.scale[l] = scale_of(i);
            }
            F::run::<L, K, WITH_TAU>(self, &group, o.len(), |l, r| o[l] = pick(r));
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
        let (cos, w) = (|_| cos_theta, |i: usize| wavelengths_nm[i]);
        let scale = clamp_scale(thickness_scale);
        // On AVX-512, hero sets larger than 4 in groups of 8: one F64x8 each (8 random λ per
        // call: 270 against 433 ns as two 4-lane groups on the AVX2 copy, fastest of 6
        // alternating runs).
        #[cfg(all(target_arch = "x86_64", feature = "std"))]
        if out.len() > LANES && crate::kernel::Isa::detect() == crate::kernel::Isa::Avx512 {
            return self.groups::<F, LANES_F32, 1, WITH_TAU, O>(out, cos, w, |_| scale, pick);
        }
        self.groups::<F, LANES, 1, WITH_TAU, O>(out, cos, w, |_| scale, pick)
    }

    fn hero_f32<const WITH_TAU: bool, O>(
        &self,
        cos_theta: f32,
        thickness_scale: f64,
        wavelengths_nm: &[f32],
        out: &mut [O],
        pick: impl Fn(Response32) -> O,
    ) {
        let (cos, w) = (|_| cos_theta as f64, |i: usize| wavelengths_nm[i] as f64);
        let scale = clamp_scale(thickness_scale);
        // Hero sets of up to 4 in one group of 4 lanes (on AVX2, in half a vector: the
        // dispersion looked up at 4 lanes, not 8), larger ones in groups of 8 (one AVX2 vector).
        if out.len() <= LANES {
            self.groups::<f32, LANES, 1, WITH_TAU, O>(out, cos, w, |_| scale, pick)
        } else {
            self.groups::<f32, LANES_F32, 1, WITH_TAU, O>(out, cos, w, |_| scale, pick)
        }
    }

    /// The pairs (`cos_theta[i]`, `wavelengths_nm[i]`) as the lanes of [`Coating::batch`], at
    /// thickness scale `scales[i]` (after the per-hit policy) or 1.
    fn pairs<F: Lanes, const L: usize, const K: usize, const WITH_TAU: bool, T, O>(
        &self,
        cos_theta: &[T],
        wavelengths_nm: &[T],
        scales: Option<&[T]>,
        out: &mut [O],
        pick: impl Fn(F::Out) -> O,
    ) where
        T: Copy + Into<f64>,
    {
        assert!(
            cos_theta.len() == wavelengths_nm.len() && out.len() == cos_theta.len(),
            "one cos θ and one output per wavelength"
        );
        let (cos, w) = (
            |i: usize| cos_theta[i].into(),
            |i: usize| wavelengths_nm[i].into(),
        );
        match scales {
            Some(s) => {
                assert_eq!(s.len(), out.len(), "one thickness scale per pair");
                let scale = |i: usize| clamp_scale(s[i].into());
                self.batch::<F, L, K, WITH_TAU, O>(out, cos, w, scale, pick)
            }
            None => self.batch::<F, L, K, WITH_TAU, O>(out, cos, w, |_| 1.0, pick),
        }
    }

    /// Hero sets of `N` wavelengths, one cos θ each, as the lanes of [`Coating::batch`]: lane
    /// i·N + k is (`cos_theta[i]`, `wavelengths_nm[i][k]`).
    fn hits<F: Lanes, const L: usize, const K: usize, const WITH_TAU: bool, T, O, const N: usize>(
        &self,
        cos_theta: &[T],
        wavelengths_nm: &[[T; N]],
        out: &mut [[O; N]],
        pick: impl Fn(F::Out) -> O,
    ) where
        T: Copy + Into<f64>,
    {
        assert!(
            cos_theta.len() == wavelengths_nm.len() && out.len() == cos_theta.len(),
            "one cos θ, one hero set and one output set per hit"
        );
        if N == 0 {
            return;
        }
        let (cos, w) = (
            |i: usize| cos_theta[i / N].into(),
            |i: usize| wavelengths_nm[i / N][i % N].into(),
        );
        self.batch::<F, L, K, WITH_TAU, O>(out.as_flattened_mut(), cos, w, |_| 1.0, pick)
    }

    /// A batch of lanes, lane `i` at `cos_of(i)`, `w_of(i)`, in groups of `L` (`K` whole vectors
    /// each on AVX2: f64 pairs as two F64x4 took 346 instructions a pair against 387 lane by
    /// lane; f32 pairs as one F32x8 294 against 268, so those stay lane by lane), or of
    /// [`WIDE_LANES`] on AVX-512.
    #[inline(always)]
    fn batch<F: Lanes, const L: usize, const K: usize, const WITH_TAU: bool, O>(
        &self,
        out: &mut [O],
        cos: impl Fn(usize) -> f64,
        w: impl Fn(usize) -> f64,
        scale: impl Fn(usize) -> f64,
        pick: impl Fn(F::Out) -> O,
    ) {
        // On AVX-512, groups of 32, which `dispatch` runs on the AVX-512 copy: measured 1.5×
        // (f64) and 1.6× (f32) the pairs per second of groups of 8 on the AVX2 copy in scalar
        // lanes (f64 now in whole vectors). (Groups of one 512-bit vector gained less, f64 none
        // and f32 1.35×; of 16 f64, 1.3×; of 16 f64 in two whole vectors, 0.9× groups of 32.)
        #[cfg(all(target_arch = "x86_64", feature = "std"))]
        if crate::kernel::Isa::detect() == crate::kernel::Isa::Avx512 {
            return self.groups::<F, WIDE_LANES, 0, WITH_TAU, O>(out, cos, w, scale, pick);
        }
        self.groups::<F, L, K, WITH_TAU, O>(out, cos, w, scale, pick)
    }

    /// The exact scalar recurrence for one lane (the fallback of the vectorised lanes).
    fn exact<const WITH_TAU: bool>(
        &self,
        cos_theta: f64,
        w: f64,
        thickness_scale: f64,
    ) -> Response {
        let k0 = 2.0 * core::f64::consts::PI / w * thickness_scale;
        let n0 = self.ambient.at(w).re;
        let inc = Incidence::new(n0, cos_theta);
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
        self.ambient.at(self.clamp_wavelength(wavelength_nm)).re
    }

    /// The substrate's index n + ik at a wavelength after the per-hit wavelength policy.
    pub fn substrate_index_at(&self, wavelength_nm: f64) -> Complex64 {
        let last = self.media.len() - 1;
        self.media[last]
            .index
            .at(self.clamp_wavelength(wavelength_nm))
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
    let nodes = |t: &FastTable| t.table.columns().0.to_vec();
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
trait Lanes: Pack<Scalar = Self> {
    type Out: Copy;
    /// A whole vector of this precision (the AVX2 copy's lane type).
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    type Wide: Pack<Scalar = Self>;
    /// A 512-bit vector of this precision (the AVX-512 copy's lane type).
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    type Wide512: Pack<Scalar = Self>;
    /// Runs the group and hands the first `count` lanes' results to `emit`: in `K` vectors of
    /// [`Lanes::Wide`] where `K` of them make `L` lanes and the CPU has AVX2, else lane by lane.
    fn run<const L: usize, const K: usize, const WITH_TAU: bool>(
        c: &Coating,
        g: &Group<L>,
        count: usize,
        emit: impl FnMut(usize, Self::Out),
    );
}

impl Lanes for f64 {
    type Out = Response;
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    type Wide = crate::step::wide::F64x4;
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    type Wide512 = crate::step::wide::F64x8;
    #[inline]
    fn run<const L: usize, const K: usize, const WITH_TAU: bool>(
        c: &Coating,
        g: &Group<L>,
        count: usize,
        mut emit: impl FnMut(usize, Response),
    ) {
        let r = dispatch::<f64, L, K, WITH_TAU>(c, g);
        for l in 0..count.min(L) {
            let out = if r.bad[l] {
                c.exact::<WITH_TAU>(g.cos[l], g.w[l], g.scale[l])
            } else {
                Response {
                    reflectance: r.r[l],
                    transmittance: r.t[l],
                    substrate_absorbs: r.absorbs[l],
                }
            };
            emit(l, out);
        }
    }
}

impl Lanes for f32 {
    type Out = Response32;
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    type Wide = crate::step::wide::F32x8;
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    type Wide512 = f32;
    #[inline]
    fn run<const L: usize, const K: usize, const WITH_TAU: bool>(
        c: &Coating,
        g: &Group<L>,
        count: usize,
        mut emit: impl FnMut(usize, Response32),
    ) {
        let r = dispatch::<f32, L, K, WITH_TAU>(c, g);
        for l in 0..count.min(L) {
            let out = if r.bad[l] {
                let e = c.exact::<WITH_TAU>(g.cos[l], g.w[l], g.scale[l]);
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
            };
            emit(l, out);
        }
    }
}

/// A lane type of the per-hit groups: a scalar (one lane: the lane loops below run over the
/// group's lanes) or a whole vector of `WIDTH` lanes (`step::wide`: the loops run over vectors).
trait Pack: Real {
    /// The precision of one lane.
    type Scalar: Scalar;
    /// Lanes per value.
    const WIDTH: usize;
    /// Value `k` of lanes `x` (lanes k·WIDTH ..; past the last lane, the last lane again),
    /// rounded to this precision.
    fn gather<const L: usize>(x: &[f64; L], k: usize) -> Self;
    /// Lane `i` of the value.
    fn lane(self, i: usize) -> Self::Scalar;
    /// Lane `i` of a mask.
    fn mask_lane(m: Self::Mask, i: usize) -> bool;
    /// Whether any lane of a mask is true.
    fn any(m: Self::Mask) -> bool;
}

macro_rules! scalar_pack {
    ($t:ty) => {
        impl Pack for $t {
            type Scalar = $t;
            const WIDTH: usize = 1;
            #[inline(always)]
            fn gather<const L: usize>(x: &[f64; L], k: usize) -> Self {
                x[k] as $t
            }
            #[inline(always)]
            fn lane(self, _: usize) -> $t {
                self
            }
            #[inline(always)]
            fn mask_lane(m: bool, _: usize) -> bool {
                m
            }
            #[inline(always)]
            fn any(m: bool) -> bool {
                m
            }
        }
    };
}
scalar_pack!(f64);
scalar_pack!(f32);

#[cfg(all(target_arch = "x86_64", feature = "std"))]
mod wide_packs {
    use super::Pack;
    use crate::step::wide::{F32x8, F64x4, F64x8, M32x8, M64x4, M64x8};

    impl Pack for F64x4 {
        type Scalar = f64;
        const WIDTH: usize = 4;
        #[inline(always)]
        fn gather<const L: usize>(x: &[f64; L], k: usize) -> Self {
            F64x4::from_lanes(&x[4 * k..4 * k + 4])
        }
        #[inline(always)]
        fn lane(self, i: usize) -> f64 {
            self.to_array()[i]
        }
        #[inline(always)]
        fn mask_lane(m: M64x4, i: usize) -> bool {
            m.to_array()[i]
        }
        #[inline(always)]
        fn any(m: M64x4) -> bool {
            m.any()
        }
    }

    impl Pack for F32x8 {
        type Scalar = f32;
        const WIDTH: usize = 8;
        #[inline(always)]
        fn gather<const L: usize>(x: &[f64; L], k: usize) -> Self {
            // A hero set of 4 fills half the vector (the upper half repeats its last lane).
            // A plain loop: inside `array::from_fn` this was not always inlined, and the load
            // after it then ran as a call, outside the copy's target features.
            let mut a = [0.0f32; 8];
            for (i, a) in a.iter_mut().enumerate() {
                *a = x[(8 * k + i).min(L - 1)] as f32;
            }
            F32x8::load(&a)
        }
        #[inline(always)]
        fn lane(self, i: usize) -> f32 {
            self.to_array()[i]
        }
        #[inline(always)]
        fn mask_lane(m: M32x8, i: usize) -> bool {
            m.to_array()[i]
        }
        #[inline(always)]
        fn any(m: M32x8) -> bool {
            m.any()
        }
    }

    impl Pack for F64x8 {
        type Scalar = f64;
        const WIDTH: usize = 8;
        #[inline(always)]
        fn gather<const L: usize>(x: &[f64; L], k: usize) -> Self {
            F64x8::from_lanes(&x[8 * k..8 * k + 8])
        }
        #[inline(always)]
        fn lane(self, i: usize) -> f64 {
            self.to_array()[i]
        }
        #[inline(always)]
        fn mask_lane(m: M64x8, i: usize) -> bool {
            m.lane(i)
        }
        #[inline(always)]
        fn any(m: M64x8) -> bool {
            m.any()
        }
    }
}

/// One group of lanes after the per-hit policy, structure of arrays: cos θ₀, λ and the
/// thickness scale of each.
#[derive(Clone, Copy)]
struct Group<const L: usize> {
    cos: [f64; L],
    w: [f64; L],
    scale: [f64; L],
}

/// One prepared medium at every lane's wavelength, `K` values of lane type `P`: ñ, ε = ñ²,
/// |ε| = |ñ|² and k₀d (k₀ with the lane's thickness scale).
#[derive(Clone, Copy)]
struct MediaLanes<P, const K: usize> {
    n: Soa<P, K>,
    eps: Soa<P, K>,
    eps_abs: [P; K],
    k0d: [P; K],
}

impl<P: Pack, const K: usize> MediaLanes<P, K> {
    #[inline(always)]
    fn of<const FMA: bool, const L: usize>(
        m: &PreparedMedium,
        w: &[f64; L],
        k0: &[f64; L],
    ) -> Self {
        let k0d: [f64; L] = core::array::from_fn(|l| k0[l] * m.thickness_nm);
        let mut n = Soa::filled(P::ZERO);
        let mut eps = Soa::filled(P::ZERO);
        let mut eps_abs = [P::ZERO; K];
        let mut k0d_p = [P::ZERO; K];
        let (re, im) = m.index.lanes(w);
        for k in 0..K {
            let x = Cx::new(P::gather(&re, k), P::gather(&im, k));
            n.set(k, x);
            eps.set(k, x.mul::<FMA>(x));
            eps_abs[k] = x.norm_sqr::<FMA>();
            k0d_p[k] = P::gather(&k0d, k);
        }
        Self {
            n,
            eps,
            eps_abs,
            k0d: k0d_p,
        }
    }

    /// Value `k` as the step's medium under a medium of ε = `hi_eps` (the p scale c = 1: it
    /// cancels, and the grid kernel's power-of-two scale changes no rounding).
    #[inline(always)]
    fn medium(&self, k: usize, hi_eps: Cx<P>) -> Medium<P> {
        Medium {
            n: self.n.get(k),
            eps: self.eps.get(k),
            eps_abs: self.eps_abs[k],
            k0d: self.k0d[k],
            pa: self.eps.get(k),
            pb: hi_eps,
            real: false,
            ambient_index: false,
            flux_p: P::ZERO,
            present: true,
        }
    }
}

/// The ratio-form state ([`step::Ratio`]) of every lane for one polarization.
#[derive(Clone, Copy)]
struct RatioLanes<P, const K: usize> {
    n: Soa<P, K>,
    d: Soa<P, K>,
    t: Soa<P, K>,
}

impl<P: Real, const K: usize> RatioLanes<P, K> {
    #[inline(always)]
    fn get(&self, k: usize) -> Ratio<P> {
        Ratio {
            n: self.n.get(k),
            d: self.d.get(k),
            t: self.t.get(k),
        }
    }
    #[inline(always)]
    fn set<const WITH_TAU: bool>(&mut self, k: usize, r: Ratio<P>) {
        self.n.set(k, r.n);
        self.d.set(k, r.d);
        if WITH_TAU {
            self.t.set(k, r.t);
        }
    }
}

/// Boundaries between two power-of-two rescalings of the ratio state (a boundary multiplies N
/// and D by at most ~2|ε||q| of its media: 4 of them stay far inside the f32 range).
const RESCALE_EVERY: usize = 4;

/// The results of one group of lanes.
struct LaneResults<F, const L: usize> {
    r: [Polarized<F>; L],
    t: [Polarized<F>; L],
    absorbs: [bool; L],
    /// Lanes to recompute exactly.
    bad: [bool; L],
}

/// Whether `k` values of lane type `P` hold a group of `lanes` lanes, the last value possibly in
/// part (a hero set of 4 f32 in one vector of 8).
const fn holds<P: Pack>(k: usize, lanes: usize) -> bool {
    k > 0 && k * P::WIDTH >= lanes && (k - 1) * P::WIDTH < lanes
}

/// Runs the lanes on the best instruction set of this CPU: on AVX-512, groups of
/// [`WIDE_LANES`] and groups of exactly one 512-bit vector in whole vectors of
/// [`Lanes::Wide512`] where they make the group (f64), else lane by lane (f32: the compiler
/// vectorises the lane loops); on AVX2 in `K` whole vectors of [`Lanes::Wide`] when they make the
/// group (hero sets of 4 f64 are one vector), else lane by lane.
#[inline]
fn dispatch<F: Lanes, const L: usize, const K: usize, const WITH_TAU: bool>(
    c: &Coating,
    g: &Group<L>,
) -> LaneResults<F, L> {
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    {
        let isa = crate::kernel::Isa::detect();
        let whole = holds::<F::Wide>(K, L);
        // Groups of WIDE_LANES (pairs), and a group of exactly one 512-bit vector (a hero set
        // of 8 f64), run on the AVX-512 copy.
        let one_wide = L == <F::Wide512 as Pack>::WIDTH && L > 1;
        if isa == crate::kernel::Isa::Avx512 && (L == WIDE_LANES || one_wide) {
            // SAFETY: `Isa::detect` returned AVX-512, which includes AVX2 and FMA.
            #[allow(unsafe_code)]
            return unsafe {
                if holds::<F::Wide512>(WIDE_K, L) {
                    lanes_avx512::<F::Wide512, WIDE_K, L, WITH_TAU>(c, g)
                } else if holds::<F::Wide512>(1, L) {
                    lanes_avx512::<F::Wide512, 1, L, WITH_TAU>(c, g)
                } else {
                    lanes_avx512::<F, L, L, WITH_TAU>(c, g)
                }
            };
        }
        if isa != crate::kernel::Isa::Portable {
            // SAFETY: `Isa::detect` returned AVX2+FMA or AVX-512 (which includes both), so this
            // CPU has the features the copy is compiled with (and that `step::wide` needs).
            #[allow(unsafe_code)]
            return unsafe {
                if whole {
                    lanes_avx2::<F::Wide, K, L, WITH_TAU>(c, g)
                } else {
                    lanes_avx2::<F, L, L, WITH_TAU>(c, g)
                }
            };
        }
    }
    lanes_generic::<F, L, L, false, WITH_TAU>(c, g)
}

/// The lanes compiled for AVX2 + FMA.
#[cfg(all(target_arch = "x86_64", feature = "std"))]
#[target_feature(enable = "avx2,fma")]
fn lanes_avx2<P: Pack, const K: usize, const L: usize, const WITH_TAU: bool>(
    c: &Coating,
    g: &Group<L>,
) -> LaneResults<P::Scalar, L> {
    lanes_generic::<P, K, L, true, WITH_TAU>(c, g)
}

/// The lanes compiled for AVX-512F (with AVX2 and FMA): the groups of [`WIDE_LANES`] pairs, f64
/// as four [`F64x8`](crate::step::wide::F64x8) (1.06× the pairs per second of scalar lanes for
/// R, 1.15× for R and T), f32 in scalar lanes, which the compiler vectorises into 512-bit
/// registers (two whole 16-lane f32 vectors measured 0.93× for R, 0.87× for R and T). (With VL
/// enabled too the compiler chose 256-bit registers for scalar lanes: 0.6× the pairs per second.
/// Hero vectors on a VL copy, with 32 registers instead of 16, measured no faster than on the
/// AVX2 one: 0.98×.)
#[cfg(all(target_arch = "x86_64", feature = "std"))]
#[target_feature(enable = "avx512f,avx2,fma")]
fn lanes_avx512<P: Pack, const K: usize, const L: usize, const WITH_TAU: bool>(
    c: &Coating,
    g: &Group<L>,
) -> LaneResults<P::Scalar, L> {
    lanes_generic::<P, K, L, true, WITH_TAU>(c, g)
}

/// One group of `L` lanes (wavelengths, or (cos θ, λ) pairs) in `K` values of lane type `P`
/// through the step, bottom-up, in the ratio form of Eqs. 1–4 ([`step::cross_ratio`]): the media
/// of every lane are evaluated on the way (each lane at its own wavelength), q and the phase of
/// each layer are off the latency chain, the chain itself is multiply-adds, and the one division
/// is in the energies (Eqs. 5–6). Lanes the fast arithmetic cannot do exactly are flagged.
#[inline(always)]
fn lanes_generic<P: Pack, const K: usize, const L: usize, const FMA: bool, const WITH_TAU: bool>(
    c: &Coating,
    g: &Group<L>,
) -> LaneResults<P::Scalar, L> {
    type A<P, const FMA: bool> = Fast<P, FMA>;
    let none = <P::Scalar as Real>::ZERO;
    let mut out = LaneResults {
        r: [Polarized::both(none); L],
        t: [Polarized::both(none); L],
        absorbs: [false; L],
        bad: [true; L],
    };
    if !holds::<P>(K, L) {
        // Not a shape `dispatch` runs (it checks the same): every lane to the exact path.
        return out;
    }
    // A small group's lanes read one by one into this copy's own arrays: the caller stored
    // them lane by lane, and a wider load of such stores (the compiler merges neighbouring
    // lanes into vector loads) waits for them to complete, as no store-to-load forwarding spans
    // two stores. Volatile reads are never merged. (Measured: 0.90–0.96× the time of a hero
    // hit, f64 and f32, R and full; for groups of 32 pairs 0.92–0.95× the pairs per second, so
    // they read directly.)
    let lanes = |x: &[f64; L]| -> [f64; L] {
        let mut out = [0.0; L];
        for l in 0..L {
            // SAFETY: a read of an initialised f64 of `x` (l < L).
            #[allow(unsafe_code)]
            let v = unsafe { core::ptr::read_volatile(&x[l]) };
            out[l] = v;
        }
        out
    };
    let copy;
    let g = if L <= LANES_F32 {
        copy = Group {
            cos: lanes(&g.cos),
            w: lanes(&g.w),
            scale: lanes(&g.scale),
        };
        &copy
    } else {
        g
    };
    let last = c.media.len() - 1;
    let zero = P::ZERO;
    let mut k0 = [0.0f64; L];
    for l in 0..L {
        k0[l] = 2.0 * core::f64::consts::PI / g.w[l] * g.scale[l];
    }
    let (n0, _) = c.ambient.lanes(&g.w);
    let mut inc = IncidenceLanes::<P, K>::unset();
    // No lane flagged yet (an all-false mask).
    let mut bad = [zero.is_lt(zero); K];
    for k in 0..K {
        let one = Incidence::new(P::gather(&n0, k), P::gather(&g.cos, k));
        inc.set(k, one);
        // A zero thickness scale removes the layers: the exact path leaves them out.
        bad[k] = !step::fast_lane_is_exact(&one) | P::gather(&g.scale, k).is_eq(zero);
    }
    // The substrate of every lane.
    let sub = MediaLanes::<P, K>::of::<FMA, L>(&c.media[last], &g.w, &k0);
    let mut q_lo = Soa::<P, K>::filled(zero);
    for k in 0..K {
        let m = sub.medium(k, sub.eps.get(k));
        q_lo.set(k, step::wave_number::<A<P, FMA>>(false, &m, &inc.get(k)).0);
    }
    let q_sub = q_lo;
    // Of the medium below the next boundary only ε is needed.
    let mut eps_lo = sub.eps;
    let unset = RatioLanes {
        n: Soa::filled(zero),
        d: Soa::filled(P::ONE),
        t: Soa::filled(P::ONE),
    };
    let mut st = Polarized::both(unset);
    for j in (0..last).rev() {
        let hi = MediaLanes::<P, K>::of::<FMA, L>(&c.media[j], &g.w, &k0);
        // A layer transparent at every lane's wavelength (the common case) takes the real
        // square root and, below its critical angle everywhere, a pure rotation.
        let real = (0..K).all(|k| !P::any(!hi.n.im[k].is_eq(zero)));
        let layer = if real {
            prepare::<P, K, FMA, true>(&hi, &inc, &mut bad)
        } else {
            prepare::<P, K, FMA, false>(&hi, &inc, &mut bad)
        };
        if j + 1 == last {
            cross_layer::<P, K, FMA, WITH_TAU, true>(&layer, &q_lo, &eps_lo, &mut st);
        } else {
            cross_layer::<P, K, FMA, WITH_TAU, false>(&layer, &q_lo, &eps_lo, &mut st);
        }
        (q_lo, eps_lo) = (layer.q, layer.eps);
        if (last - j).is_multiple_of(RESCALE_EVERY) {
            rescale_lanes::<P, K, WITH_TAU>(&mut st);
        }
    }
    // The top boundary, up into the ambient medium (q = q₀, ε = n₀²).
    let mut q_top = Soa::<P, K>::filled(zero);
    let mut eps_top = Soa::<P, K>::filled(zero);
    for k in 0..K {
        let n0 = P::gather(&n0, k);
        q_top.set(k, Cx::real(inc.q0[k]));
        eps_top.set(k, Cx::real(n0 * n0));
    }
    if last == 0 {
        boundary::<P, K, FMA, WITH_TAU, true>(&q_top, &eps_top, &q_lo, &eps_lo, &mut st);
    } else {
        boundary::<P, K, FMA, WITH_TAU, false>(&q_top, &eps_top, &q_lo, &eps_lo, &mut st);
    }
    rescale_lanes::<P, K, WITH_TAU>(&mut st);
    for k in 0..K {
        let n0 = P::gather(&n0, k);
        let mut s = sub.medium(k, sub.eps.get(k));
        s.flux_p = n0 * n0 / (s.eps_abs * s.eps_abs);
        let ratio = Polarized {
            s: st.s.get(k),
            p: st.p.get(k),
        };
        let (r, t, ok) =
            step::energies_ratio::<A<P, FMA>, WITH_TAU>(ratio, q_sub.get(k), &s, inc.q0[k]);
        let absorbs = s.n.im.is_gt(zero);
        let bad = bad[k] | !ok;
        for i in 0..P::WIDTH.min(L - k * P::WIDTH) {
            let l = k * P::WIDTH + i;
            out.r[l] = Polarized {
                s: r.s.lane(i),
                p: r.p.lane(i),
            };
            if WITH_TAU {
                out.t[l] = Polarized {
                    s: t.s.lane(i),
                    p: t.p.lane(i),
                };
            }
            out.absorbs[l] = P::mask_lane(absorbs, i);
            out.bad[l] = P::mask_lane(bad, i);
        }
    }
    out
}

/// One layer for every lane as the chain needs it: q, ε and the phase factors e^{iβ}, e^{2iβ}
/// ([`step::phase`]). (Computing every layer's before the chain, to take the square roots and
/// polynomials off its path, measured 1.13× slower per hero hit; two layers' in one stretch of
/// straight-line code, 0.92–1.0× in repeated runs for 4 % more instructions: not kept.)
#[derive(Clone, Copy)]
struct Prepared<P, const K: usize> {
    q: Soa<P, K>,
    eps: Soa<P, K>,
    e1: Soa<P, K>,
    e2: Soa<P, K>,
}

/// The part of layer `hi` that does not depend on the layers below: q, the lanes to recompute
/// and the phase factors (`REAL`: ñ is real in every lane; the phase is a rotation where, in
/// addition, Im q = 0 in every lane).
#[inline(always)]
fn prepare<P: Pack, const K: usize, const FMA: bool, const REAL: bool>(
    hi: &MediaLanes<P, K>,
    inc: &IncidenceLanes<P, K>,
    bad: &mut [P::Mask; K],
) -> Prepared<P, K> {
    type A<P, const FMA: bool> = Fast<P, FMA>;
    let mut q = Soa::<P, K>::filled(P::ZERO);
    let mut lossy = false;
    for k in 0..K {
        let m = hi.medium(k, hi.eps.get(k));
        let (qk, mag) = step::wave_number::<A<P, FMA>>(REAL, &m, &inc.get(k));
        bad[k] = bad[k]
            | step::is_singular(mag, m.eps_abs, m.k0d, qk.im * m.k0d)
            | (qk.re * m.k0d).abs().is_gt(P::PHASE_LIMIT);
        lossy |= P::any(!qk.im.is_eq(P::ZERO));
        q.set(k, qk);
    }
    let mut out = Prepared {
        q,
        eps: hi.eps,
        e1: Soa::filled(P::ZERO),
        e2: Soa::filled(P::ZERO),
    };
    for k in 0..K {
        let beta = q.get(k).scale(hi.k0d[k]);
        let (e1, e2) = step::phase::<A<P, FMA>>(!REAL || lossy, beta);
        out.e1.set(k, e1);
        out.e2.set(k, e2);
    }
    out
}

/// The chain through one prepared layer: the boundary below it (`SEED`: the substrate's),
/// between a medium of q `q_lo`, ε `eps_lo` and the layer, then the phase through it.
#[inline(always)]
fn cross_layer<P: Real, const K: usize, const FMA: bool, const WITH_TAU: bool, const SEED: bool>(
    layer: &Prepared<P, K>,
    q_lo: &Soa<P, K>,
    eps_lo: &Soa<P, K>,
    st: &mut Polarized<RatioLanes<P, K>>,
) {
    type A<P, const FMA: bool> = Fast<P, FMA>;
    boundary::<P, K, FMA, WITH_TAU, SEED>(&layer.q, &layer.eps, q_lo, eps_lo, st);
    for k in 0..K {
        let e = (layer.e1.get(k), layer.e2.get(k));
        let s = step::propagate_ratio::<A<P, FMA>, WITH_TAU>(st.s.get(k), e);
        let p = step::propagate_ratio::<A<P, FMA>, WITH_TAU>(st.p.get(k), e);
        st.s.set::<WITH_TAU>(k, s);
        st.p.set::<WITH_TAU>(k, p);
    }
}

/// The boundary between a medium of q `q_hi`, ε `eps_hi` above and one of `q_lo`, `eps_lo`
/// below, for every lane and both polarizations ([`step::cross_ratio`]).
#[inline(always)]
fn boundary<P: Real, const K: usize, const FMA: bool, const WITH_TAU: bool, const SEED: bool>(
    q_hi: &Soa<P, K>,
    eps_hi: &Soa<P, K>,
    q_lo: &Soa<P, K>,
    eps_lo: &Soa<P, K>,
    st: &mut Polarized<RatioLanes<P, K>>,
) {
    type A<P, const FMA: bool> = Fast<P, FMA>;
    for k in 0..K {
        let (qh, ql) = (q_hi.get(k), q_lo.get(k));
        let s = step::cross_ratio::<A<P, FMA>, WITH_TAU, SEED>(qh, ql, st.s.get(k));
        let a_p = eps_lo.get(k).mul::<FMA>(qh);
        let b_p = eps_hi.get(k).mul::<FMA>(ql);
        let p = step::cross_ratio::<A<P, FMA>, WITH_TAU, SEED>(a_p, b_p, st.p.get(k));
        st.s.set::<WITH_TAU>(k, s);
        st.p.set::<WITH_TAU>(k, p);
    }
}

/// [`step::rescale`] of every lane and both polarizations.
#[inline(always)]
fn rescale_lanes<P: Real, const K: usize, const WITH_TAU: bool>(
    st: &mut Polarized<RatioLanes<P, K>>,
) {
    for k in 0..K {
        let s = step::rescale::<P, WITH_TAU>(st.s.get(k));
        let p = step::rescale::<P, WITH_TAU>(st.p.get(k));
        st.s.set::<WITH_TAU>(k, s);
        st.p.set::<WITH_TAU>(k, p);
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

    /// The lane lookup (in stages) against the one-wavelength one, bit for bit, for every library
    /// table at random wavelengths, its nodes and their neighbours, outside the range and NaN.
    #[test]
    fn the_lane_lookup_is_the_scalar_one_bit_for_bit() {
        let mut seed = 3;
        let mut checked = 0;
        for entry in crate::library::entries() {
            let material = crate::library::from_name(entry.name).unwrap();
            let Dispersion::Table(t) = material.dispersion() else {
                continue;
            };
            let (lo, hi) = entry.range_nm.unwrap_or((200.0, 2000.0));
            let index = Index::new(&material, (lo, hi), &|| entry.name.to_string()).unwrap();
            let mut points: Vec<f64> = (0..4000)
                .map(|_| lo - 50.0 + (hi - lo + 100.0) * uniform(&mut seed))
                .collect();
            points.extend([lo, hi, f64::NAN, f64::INFINITY, -f64::INFINITY, 0.0, -1.0]);
            for &w in t.columns().0 {
                points.extend([w, w.next_up(), w.next_down()]);
            }
            for chunk in points.chunks(32) {
                let w: [f64; 32] = core::array::from_fn(|i| chunk[i % chunk.len()]);
                let (re, im) = index.lanes(&w);
                let w4: [f64; 4] = core::array::from_fn(|i| w[i]);
                let (re4, im4) = index.lanes(&w4);
                for l in 0..32 {
                    let want = index.at(w[l]);
                    let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
                    assert!(
                        same(re[l], want.re) && same(im[l], want.im),
                        "{} at {} nm: {} + {}i vs {want}",
                        entry.name,
                        w[l],
                        re[l],
                        im[l]
                    );
                    if l < 4 {
                        assert!(same(re4[l], want.re) && same(im4[l], want.im));
                    }
                    checked += 1;
                }
            }
        }
        assert!(checked > 20_000, "{checked}");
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
