//! Band-averaged spectral evaluation of stacks (spectral anti-aliasing) and stack colours.
//!
//! A film of optical thickness n·d makes R(λ) oscillate with the phase 2β = 4π q d / λ of the
//! paper's recurrence (Eqs. 3–4 carry e^{2iβ_j}). Over a whole stack the fastest term has the
//! phase Φ(λ) = 2π·OPD/λ with the optical path difference OPD = Σⱼ 2 Re(q_j) d_j, so the local
//! period in λ is Δλ ≈ λ²/OPD (≈ 5 nm at 550 nm for 20 µm of n = 1.4). Point samples further
//! apart than that alias. [`BandPlan`] instead returns the mean of R and T over each wavelength
//! bin, by the midpoint rule with a number of sub-samples chosen per bin from the number of
//! periods Φ sweeps across it (see `docs/spectral-sampling.md` for the method, its cost and its
//! measured error). [`StackColour`] with [`Sampling::Bands`] turns those sub-samples into a colour
//! by a dot product with weights integrated exactly for the sub-sample layout.

use super::{
    Bins, CIE_MAX_NM, CIE_MIN_NM, CIE_NODES, Illuminant, Lab, LinearSrgb, Observer,
    SpectralWeights, Xyz, bradford_matrix, cie_node_nm,
};
use crate::SpectralPlan;
use crate::error::{Error, Result};
#[cfg(not(feature = "std"))]
use crate::float::{FloatFuncs, Sqrt};
use crate::fresnel::normal_wavenumber;
use crate::prelude::*;
use crate::recurrence::{Response, SampledStack};
use crate::stack::Stack;

/// Layers below a cumulative double-pass attenuation e^{−CUT} do not show in the oscillations.
const OPAQUE_CUT: f64 = 12.0;

/// How [`BandPlan`] chooses the sub-samples of each bin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandOptions {
    /// Sub-samples per period λ²/OPD of the fastest oscillation (default 8).
    pub samples_per_period: f64,
    /// At least this many sub-samples per bin (default 2).
    pub min_subsamples: usize,
    /// At most this many sub-samples per bin (default 256). When a bin would need more, the
    /// count is chosen in [max/2, max] so that the phase step per sub-sample is far from a
    /// multiple of 2π (fractional part near the golden ratio), which keeps the oscillating part
    /// of the sum small instead of aliasing it.
    pub max_subsamples: usize,
}

impl Default for BandOptions {
    fn default() -> Self {
        Self {
            samples_per_period: 8.0,
            min_subsamples: 2,
            max_subsamples: 256,
        }
    }
}

impl BandOptions {
    /// Exactly `count` midpoint sub-samples in every bin, whatever the stack.
    pub fn fixed(count: usize) -> Self {
        Self {
            samples_per_period: 0.0,
            min_subsamples: count,
            max_subsamples: count,
        }
    }

    fn validated(self) -> Result<Self> {
        if !self.samples_per_period.is_finite() || self.samples_per_period < 0.0 {
            return Err(Error::InvalidParameter {
                what: "samples_per_period".into(),
                reason: format!("{} must be finite and >= 0", self.samples_per_period),
            });
        }
        if self.min_subsamples == 0 || self.max_subsamples < self.min_subsamples {
            return Err(Error::InvalidParameter {
                what: "subsamples".into(),
                reason: format!(
                    "need 1 <= min_subsamples <= max_subsamples, got {} and {}",
                    self.min_subsamples, self.max_subsamples
                ),
            });
        }
        Ok(self)
    }
}

/// The optical path difference Σ 2 Re(q_j) d_j for the Snell invariant s = n₀ sin θ₀, down to the
/// first layer below which the stack is opaque. At s = 0 it is the largest over all angles
/// (Re q_j = Re √(ñ_j² − s²) decreases as s grows).
fn optical_path_nm(sample: &SampledStack, s: f64) -> f64 {
    let k0 = 2.0 * core::f64::consts::PI / sample.wavelength_nm();
    let mut opd = 0.0;
    let mut attenuation = 0.0;
    for j in 1..=sample.layer_count() {
        let q = normal_wavenumber(sample.index(j), s);
        let d = sample.thickness_nm(j);
        let a = 2.0 * k0 * q.im * d;
        if attenuation + a > OPAQUE_CUT {
            break;
        }
        attenuation += a;
        opd += 2.0 * q.re * d;
    }
    opd
}

/// The number of oscillation periods the stack sweeps over a bin [a, b].
fn periods_in_bin(at_a: &SampledStack, at_b: &SampledStack, s: f64) -> f64 {
    let (a, b) = (at_a.wavelength_nm(), at_b.wavelength_nm());
    let (oa, ob) = (optical_path_nm(at_a, s), optical_path_nm(at_b, s));
    // Φ/2π = OPD/λ; the local estimate h·OPD/λ² guards against dispersion folding Φ back.
    let swept = (oa / a - ob / b).abs();
    let local = (b - a) * (oa / (a * a)).max(ob / (b * b));
    swept.max(local)
}

/// The sub-sample count for a bin sweeping `periods` periods.
fn subsample_count(periods: f64, options: &BandOptions) -> usize {
    let wanted = (options.samples_per_period * periods).ceil();
    if wanted <= options.max_subsamples as f64 {
        return (wanted as usize).max(options.min_subsamples);
    }
    // Capped: pick M whose phase step periods/M has a fractional part nearest 1 − 1/φ or 1/φ.
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    let lo = (options.max_subsamples / 2).max(options.min_subsamples);
    (lo..=options.max_subsamples)
        .min_by(|&m, &n| {
            let score = |m: usize| {
                let f = (periods / m as f64).fract();
                (f - golden).abs().min((f - (1.0 - golden)).abs())
            };
            score(m).total_cmp(&score(n))
        })
        .unwrap_or(options.max_subsamples)
}

/// Per-bin mean reflectance and transmittance of a stack, with sub-samples chosen from its optical
/// path difference (plan once, evaluate at any angle without allocating).
///
/// # Examples
/// ```
/// use multifilm::{Layer, Material, Stack};
/// use multifilm::colour::{BandOptions, BandPlan, Bins};
/// let film = Layer::new(Material::constant(1.4, 0.0)?, 20_000.0); // 20 µm
/// let stack = Stack::with_ambient_index(1.0, vec![film], Material::constant(1.5, 0.0)?)?;
/// let plan = BandPlan::new(&stack, Bins::visible(32)?, BandOptions::default())?;
/// assert!(plan.subsample_count(0) > 8); // a thick film needs many sub-samples per bin
/// let means = plan.evaluate(1.0);
/// // Lossless: mean R + mean T = 1 in every bin.
/// assert!(means.iter().all(|m| (m.r() + m.t_into_substrate() - 1.0).abs() < 1e-12));
/// # Ok::<(), multifilm::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct BandPlan {
    bins: Bins,
    /// Bin b uses samples `offsets[b]..offsets[b + 1]`.
    offsets: Vec<usize>,
    plan: SpectralPlan,
}

impl BandPlan {
    /// Plans the sub-samples of every bin and samples the stack there (dispersive materials are
    /// evaluated at each sub-sample wavelength).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for bad options; the errors of [`Stack::sample`] at the first
    /// bin edge or sub-sample wavelength where the stack cannot be sampled.
    pub fn new(stack: &Stack, bins: Bins, options: BandOptions) -> Result<Self> {
        Self::planned(stack, bins, options, None)
    }

    /// Like [`BandPlan::new`], but with sub-samples chosen for one angle of incidence cos θ₀
    /// (fewer at oblique incidence, where Re q_j and so the optical path difference are smaller).
    /// Evaluating the plan at a more normal angle than it was made for may under-sample thick films.
    ///
    /// # Errors
    /// As [`BandPlan::new`], and [`Error::InvalidParameter`] for a `cos_theta` outside [0, 1].
    pub fn for_angle(
        stack: &Stack,
        bins: Bins,
        options: BandOptions,
        cos_theta: f64,
    ) -> Result<Self> {
        if !(0.0..=1.0).contains(&cos_theta) {
            return Err(Error::InvalidParameter {
                what: "cos_theta".into(),
                reason: format!("{cos_theta} must be in [0, 1]"),
            });
        }
        Self::planned(stack, bins, options, Some(cos_theta))
    }

    fn planned(
        stack: &Stack,
        bins: Bins,
        options: BandOptions,
        cos_theta: Option<f64>,
    ) -> Result<Self> {
        let options = options.validated()?;
        let edges = bins.edges_nm();
        let at_edges = if options.min_subsamples == options.max_subsamples {
            None
        } else {
            Some(
                edges
                    .iter()
                    .map(|&w| stack.sample(w))
                    .collect::<Result<Vec<_>>>()?,
            )
        };
        let mut offsets = Vec::with_capacity(bins.len() + 1);
        let mut wavelengths = Vec::new();
        offsets.push(0);
        for b in 0..bins.len() {
            let (lo, hi) = bins.bin(b);
            let m = match &at_edges {
                None => options.min_subsamples,
                Some(at) => {
                    // s = n₀ sin θ₀ (0 plans for every angle).
                    let s = cos_theta.map_or(0.0, |c| {
                        at[b].ambient_index() * ((1.0 - c) * (1.0 + c)).sqrt()
                    });
                    subsample_count(periods_in_bin(&at[b], &at[b + 1], s), &options)
                }
            };
            let h = (hi - lo) / m as f64;
            wavelengths.extend((0..m).map(|i| lo + (i as f64 + 0.5) * h));
            offsets.push(wavelengths.len());
        }
        let plan = stack.plan(&wavelengths)?;
        Ok(Self {
            bins,
            offsets,
            plan,
        })
    }

    /// The bins.
    pub fn bins(&self) -> &Bins {
        &self.bins
    }

    /// The number of bins.
    pub fn len(&self) -> usize {
        self.bins.len()
    }

    /// Always false (a plan has at least one bin).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The number of sub-samples of bin `bin`.
    ///
    /// # Panics
    /// If `bin >= self.len()`.
    pub fn subsample_count(&self, bin: usize) -> usize {
        self.offsets[bin + 1] - self.offsets[bin]
    }

    /// The total number of sub-samples (the cost of one evaluation, in stack evaluations).
    pub fn total_subsamples(&self) -> usize {
        self.plan.len()
    }

    /// The sub-sample wavelengths of bin `bin`, in nm.
    ///
    /// # Panics
    /// If `bin >= self.len()`.
    pub fn subsample_wavelengths_nm(&self, bin: usize) -> impl Iterator<Item = f64> + '_ {
        self.plan.samples()[self.offsets[bin]..self.offsets[bin + 1]]
            .iter()
            .map(SampledStack::wavelength_nm)
    }

    /// The mean of `f(response)` over the sub-samples of bin `bin` at incidence cos θ₀.
    ///
    /// # Panics
    /// If `bin >= self.len()`.
    #[inline]
    pub fn bin_mean(&self, bin: usize, cos_theta: f64, f: impl Fn(&Response) -> f64) -> f64 {
        let samples = &self.plan.samples()[self.offsets[bin]..self.offsets[bin + 1]];
        let sum: f64 = samples.iter().map(|s| f(&s.evaluate(cos_theta))).sum();
        sum / samples.len() as f64
    }

    /// Per-bin means of R and T (s, p; the unpolarized values are their means) at incidence
    /// cos θ₀ (clamped to [0, 1]). `substrate_absorbs` is set if it absorbs at any sub-sample.
    /// Does not allocate.
    ///
    /// # Panics
    /// If `out.len() != self.len()`.
    pub fn evaluate_into(&self, cos_theta: f64, out: &mut [Response]) {
        assert_eq!(out.len(), self.len(), "one output per bin");
        for (b, o) in out.iter_mut().enumerate() {
            let samples = &self.plan.samples()[self.offsets[b]..self.offsets[b + 1]];
            let mut acc = Response::default();
            for s in samples {
                let r = s.evaluate(cos_theta);
                acc.reflectance.s += r.reflectance.s;
                acc.reflectance.p += r.reflectance.p;
                acc.transmittance.s += r.transmittance.s;
                acc.transmittance.p += r.transmittance.p;
                acc.substrate_absorbs |= r.substrate_absorbs;
            }
            let inv = 1.0 / samples.len() as f64;
            acc.reflectance = acc.reflectance.map(|v| v * inv);
            acc.transmittance = acc.transmittance.map(|v| v * inv);
            *o = acc;
        }
    }

    /// The stack sampled at every sub-sample, bin after bin (wavelengths increasing).
    pub fn spectral_plan(&self) -> &SpectralPlan {
        &self.plan
    }

    /// Per-bin means into a new vector (see [`BandPlan::evaluate_into`]).
    pub fn evaluate(&self, cos_theta: f64) -> Vec<Response> {
        let mut out = vec![Response::default(); self.len()];
        self.evaluate_into(cos_theta, &mut out);
        out
    }
}

/// How a stack's spectrum is sampled for its colour.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Sampling {
    /// Point samples at the 471 nodes 360, 361, …, 830 nm (the CIE 1 nm summation).
    Cie1nm,
    /// Point samples at the centres of `count` equal bins over 360–830 nm, linear between them
    /// ([`SpectralWeights::for_samples_integrated`]).
    Points(usize),
    /// Band-averaged sampling over `count` equal bins over 360–830 nm: the sub-samples of a
    /// [`BandPlan`], each weighted by the exact integral of its hat function against the CIE
    /// products ([`SpectralWeights::for_samples_integrated`] on the sub-sample grid). This is the
    /// anti-aliased colour path.
    Bands(usize, BandOptions),
    /// The per-bin means of a [`BandPlan`], each held constant over its bin
    /// ([`SpectralWeights::for_bins`]): what a renderer that stores binned spectra sees. Less
    /// accurate than [`Sampling::Bands`] under line spectra such as F8 (see
    /// `docs/spectral-sampling.md`).
    BinMeans(usize, BandOptions),
}

/// Chromatic adaptation applied before converting to sRGB.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Adaptation {
    /// None: the illuminant's white keeps its own colour in sRGB.
    #[default]
    None,
    /// Bradford adaptation from the illuminant's white to the D65 white (same observer), so the
    /// perfect reflector maps to sRGB white.
    BradfordToD65,
}

#[derive(Debug, Clone, PartialEq)]
enum Evaluator {
    /// One weight per sampled wavelength.
    Samples(SpectralPlan),
    /// One weight per bin mean.
    BinMeans(BandPlan),
}

/// The colour of a stack's reflection or transmission under an illuminant, at any angle:
/// the spectrum is planned once and the colour is a dot product with precomputed weights.
///
/// # Examples
/// ```
/// use multifilm::{Layer, Material, Stack};
/// use multifilm::colour::{Illuminant, Observer, Sampling, StackColour};
/// let film = Layer::new(Material::constant(1.4, 0.0)?, 500.0);
/// let stack = Stack::with_ambient_index(1.0, vec![film], Material::constant(4.0, 0.03)?)?;
/// let colour = StackColour::new(&stack, Illuminant::from_name("d65")?, Observer::Cie1931, Sampling::Cie1nm)?;
/// let xyz = colour.reflectance_xyz(1.0);
/// assert!(xyz.y > 0.0 && xyz.y < 1.0);
/// # Ok::<(), multifilm::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct StackColour {
    evaluator: Evaluator,
    weights: SpectralWeights,
    illuminant: Illuminant,
    observer: Observer,
    adaptation: Option<[[f64; 3]; 3]>,
}

impl StackColour {
    /// Plans `stack` for its colour under `illuminant` and `observer` with `sampling`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for 0 points or bins; the errors of [`Stack::plan`] and
    /// [`BandPlan::new`].
    pub fn new(
        stack: &Stack,
        illuminant: Illuminant,
        observer: Observer,
        sampling: Sampling,
    ) -> Result<Self> {
        let (evaluator, weights) = match sampling {
            Sampling::Cie1nm => {
                let w: Vec<f64> = (0..CIE_NODES).map(cie_node_nm).collect();
                let weights = SpectralWeights::for_samples(&w, illuminant, observer)?;
                (Evaluator::Samples(stack.plan(&w)?), weights)
            }
            Sampling::Points(count) => {
                let w = Bins::uniform(CIE_MIN_NM, CIE_MAX_NM, count)?.centres_nm();
                let weights = SpectralWeights::for_samples_integrated(&w, illuminant, observer)?;
                (Evaluator::Samples(stack.plan(&w)?), weights)
            }
            Sampling::Bands(count, options) => {
                let plan = BandPlan::new(stack, Bins::visible(count)?, options)?.plan;
                let w: Vec<f64> = plan.wavelengths_nm().collect();
                let weights = SpectralWeights::for_samples_integrated(&w, illuminant, observer)?;
                (Evaluator::Samples(plan), weights)
            }
            Sampling::BinMeans(count, options) => {
                let bins = Bins::visible(count)?;
                let weights = SpectralWeights::for_bins(&bins, illuminant, observer);
                (
                    Evaluator::BinMeans(BandPlan::new(stack, bins, options)?),
                    weights,
                )
            }
        };
        Ok(Self {
            evaluator,
            weights,
            illuminant,
            observer,
            adaptation: None,
        })
    }

    /// The same colour evaluator with `adaptation` applied by the sRGB conversions.
    pub fn with_adaptation(mut self, adaptation: Adaptation) -> Self {
        self.adaptation = match adaptation {
            Adaptation::None => None,
            Adaptation::BradfordToD65 => Some(bradford_matrix(
                self.illuminant.white(self.observer),
                Illuminant::d65().white(self.observer),
            )),
        };
        self
    }

    /// The illuminant.
    pub fn illuminant(&self) -> Illuminant {
        self.illuminant
    }

    /// The observer.
    pub fn observer(&self) -> Observer {
        self.observer
    }

    /// The illuminant's white (XYZ of the perfect reflector, Y = 1), the CIELAB reference white.
    pub fn white(&self) -> Xyz {
        self.weights.white()
    }

    /// The number of stack evaluations one colour costs.
    pub fn cost(&self) -> usize {
        match &self.evaluator {
            Evaluator::Samples(p) => p.len(),
            Evaluator::BinMeans(b) => b.total_subsamples(),
        }
    }

    /// XYZ of the spectral factor `f(response)` (e.g. `|r| r.reflectance.s`) at incidence cos θ₀.
    /// Does not allocate.
    pub fn xyz_of(&self, cos_theta: f64, f: impl Fn(&Response) -> f64) -> Xyz {
        let w = self.weights.weights();
        let mut s = [0.0; 3];
        let mut add = |i: usize, v: f64| {
            s[0] += w[i][0] * v;
            s[1] += w[i][1] * v;
            s[2] += w[i][2] * v;
        };
        match &self.evaluator {
            Evaluator::Samples(plan) => {
                for (i, sample) in plan.samples().iter().enumerate() {
                    add(i, f(&sample.evaluate(cos_theta)));
                }
            }
            Evaluator::BinMeans(plan) => {
                for b in 0..plan.len() {
                    add(b, plan.bin_mean(b, cos_theta, &f));
                }
            }
        }
        Xyz::new(s[0], s[1], s[2])
    }

    /// XYZ of the unpolarized reflection at incidence cos θ₀.
    pub fn reflectance_xyz(&self, cos_theta: f64) -> Xyz {
        self.xyz_of(cos_theta, Response::r)
    }

    /// XYZ of the unpolarized transmission into the substrate at incidence cos θ₀.
    pub fn transmittance_xyz(&self, cos_theta: f64) -> Xyz {
        self.xyz_of(cos_theta, Response::t_into_substrate)
    }

    /// CIELAB of `xyz` relative to the illuminant's white.
    pub fn lab(&self, xyz: Xyz) -> Lab {
        xyz.to_lab(self.white())
    }

    /// Linear sRGB of `xyz`, after the chosen adaptation (unclamped; see [`LinearSrgb`]).
    pub fn linear_srgb(&self, xyz: Xyz) -> LinearSrgb {
        let xyz = match &self.adaptation {
            Some(m) => {
                let row = |r: &[f64; 3]| r[0] * xyz.x + r[1] * xyz.y + r[2] * xyz.z;
                Xyz::new(row(&m[0]), row(&m[1]), row(&m[2]))
            }
            None => xyz,
        };
        LinearSrgb::from_xyz(xyz)
    }
}
