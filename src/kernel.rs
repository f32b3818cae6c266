//! A batched, vectorised evaluation of the recurrence (paper, Eqs. 1–4) over many
//! (angle, wavelength) samples of one stack, with runtime selection of the instruction set.
//!
//! `SpectralPlan` calls this module; it is the batch path of the crate.
//!
//! # What the kernel does
//! For one sampled wavelength, angles are processed in fixed-size chunks of lanes
//! (structure-of-arrays: real and imaginary parts in separate `[f64; L]` / `[f32; L]` arrays,
//! L = 8 f64 or 16 f32 lanes with AVX-512 and AVX2, 4 / 8 portable; see `batch::width`). Per layer it computes
//! q = √(ñ² − s²) (in the scalar path's cancellation-free forms) with a branch-free complex square root on the crate's branch (Im q ≥ 0), folds
//! the Fresnel coefficients into the recurrence so that one real reciprocal per boundary serves
//! s, p, γ and τ, and gets e^{2iβ} as (e^{iβ})² from one branch-free polynomial exp and sincos
//! (Cody–Waite argument reduction, exact to ~1 ulp for |Re β| ≤ 10⁶ in f64). See `kernel/batch.rs`.
//!
//! # Accuracy is the scalar path's
//! A lane is recomputed by the scalar reference [`SampledStack::evaluate`] when any modelled layer
//! is near-singular there (|q_j| < 0.1 |ñ_j| and |Im β_j| < 20, the test of the scalar path, which
//! switches to the characteristic matrix there), when a phase exceeds the range of the argument
//! reduction (|Re β| > 10⁶ in f64, > 6000 in f32), or when any result is not finite. The f64 kernel
//! agrees with the scalar path to ≤ 1e-13 in R and T (tests/kernel.rs); the f32 kernel's error is
//! measured in `docs/performance.md`.
//!
//! # Modelling only what the scene needs ([`Model::Minimal`], the default)
//! Per wavelength the plan drops zero-thickness layers, merges adjacent layers of the same complex
//! index (thicknesses add), drops top layers of the ambient's index (their phase factor has modulus 1
//! for real q₀) and bottom layers of a transparent substrate's index. These are exact rewrites;
//! results change by rounding only. For reflectance-only evaluation it also stops at the first
//! layer so opaque that nothing below can change R by more than 1e-17 (see `opaque_cut_bound`),
//! and skips τ and T altogether.
//!
//! # Instruction sets
//! [`Isa::detect`] picks AVX-512F, else AVX2 + FMA, else the portable copy, once per process with
//! `is_x86_feature_detected!`; no `-C target-cpu` flag is needed. All copies are the same generic
//! code compiled with different target features. Without the `std` feature only the portable copy
//! is compiled (`docs/no-std.md`).

mod batch;

#[cfg(not(feature = "std"))]
use crate::float::{FloatFuncs, Sqrt};
use crate::once::Once;
use crate::prelude::*;

pub(crate) use batch::Sink;
use batch::WavePlan;
use num_complex::Complex64;

use crate::Polarized;
use crate::recurrence::{Response, Response32, SampledStack};
use crate::step::{self, Absent, Medium};
use crate::{Error, Result};

/// An instruction set the kernel is compiled for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Isa {
    /// Baseline code for the target (SSE2 on x86-64), no fused multiply-add.
    Portable,
    /// x86-64 AVX2 with FMA (256-bit vectors).
    Avx2Fma,
    /// x86-64 AVX-512F (512-bit vectors, with AVX2 and FMA).
    Avx512,
}

impl Isa {
    /// Every instruction set, from the most portable.
    pub const ALL: [Isa; 3] = [Isa::Portable, Isa::Avx2Fma, Isa::Avx512];

    /// The fastest instruction set this CPU supports (detected once, then cached). Without the
    /// `std` feature there is no run-time detection and this is [`Isa::Portable`].
    pub fn detect() -> Isa {
        static BEST: Once<Isa> = Once::new();
        *BEST.get_or_init(|| {
            Isa::ALL
                .iter()
                .rev()
                .copied()
                .find(|isa| isa.is_available())
                .unwrap_or(Isa::Portable)
        })
    }

    /// Whether this CPU can run the copy compiled for `self`.
    pub fn is_available(self) -> bool {
        match self {
            Isa::Portable => true,
            #[cfg(all(target_arch = "x86_64", feature = "std"))]
            Isa::Avx2Fma => is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma"),
            #[cfg(all(target_arch = "x86_64", feature = "std"))]
            Isa::Avx512 => {
                is_x86_feature_detected!("avx512f")
                    && is_x86_feature_detected!("avx2")
                    && is_x86_feature_detected!("fma")
            }
            #[cfg(not(all(target_arch = "x86_64", feature = "std")))]
            _ => false,
        }
    }

    /// The instruction sets this CPU supports, from the most portable.
    pub fn available() -> Vec<Isa> {
        Isa::ALL
            .iter()
            .copied()
            .filter(|i| i.is_available())
            .collect()
    }

    /// A short name (`portable`, `avx2+fma`, `avx512`).
    pub fn name(self) -> &'static str {
        match self {
            Isa::Portable => "portable",
            Isa::Avx2Fma => "avx2+fma",
            Isa::Avx512 => "avx512",
        }
    }
}

/// Which layers the kernel models.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Model {
    /// Only what changes the result (see the module docs): the default, and what the plan caches.
    #[default]
    Minimal,
    /// Every layer as given, without merging or cuts (for verification; plans are built per call,
    /// which allocates). Zero-thickness layers are absent here too, as everywhere in the crate.
    Complete,
}

/// How many layers the kernel models at one wavelength (`SpectralPlan::modelled_layers`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModelledLayers {
    /// Layers modelled for R and T (after dropping and merging).
    pub reflectance_and_transmittance: usize,
    /// Layers modelled for R only (after the opaque cut as well).
    pub reflectance_only: usize,
}

/// The kernel plans of a `SpectralPlan`, one per wavelength, in f64 and f32.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct GridPlan {
    f64s: Vec<WavePlan<f64>>,
    f32s: Vec<WavePlan<f32>>,
}

impl GridPlan {
    /// Plans every wavelength with [`Model::Minimal`].
    pub(crate) fn new(samples: &[SampledStack]) -> Self {
        let f64s: Vec<WavePlan<f64>> = samples
            .iter()
            .map(|s| wave_plan(s, Model::Minimal))
            .collect();
        let f32s = f64s.iter().map(to_f32).collect();
        Self { f64s, f32s }
    }

    /// How many layers the plan of wavelength `index` models.
    ///
    /// # Panics
    /// If `index` is out of range.
    pub(crate) fn modelled_layers(&self, index: usize) -> ModelledLayers {
        let p = &self.f64s[index];
        ModelledLayers {
            reflectance_and_transmittance: p.media.len() - 1,
            reflectance_only: p.r_len - 1,
        }
    }
}

/// A layer (or the substrate) of the model at one wavelength: index and k₀d.
#[derive(Clone, Copy)]
struct Piece {
    n: Complex64,
    k0d: f64,
}

/// The largest change in R (either polarization, any angle) that the media below layer `n`
/// (a layer of k₀d = `k0d`, inside a stack under a transparent ambient of index `n0`) can make.
///
/// Let G be the up/down amplitude ratio just inside the top of the layer. The reflectivity seen
/// from the ambient is a Möbius function γ(G) that maps every passive load into the closed unit
/// disk (R ≤ 1). The passive loads at a boundary of admittance a (q for s, q/ñ² for p) form the
/// disk {(a − Y)/(a + Y) : Re Y ≥ 0}, which contains |G| < ρ₀ and lies within |G| ≤ 1/ρ₀, with
/// ρ₀ = cos φ/(1 + sin φ), φ = arg a. Below the layer the load is passive too, so the true G has
/// |G| ≤ E/ρ₀ with E = |e^{2iβ}|, while the truncated model (the layer made semi-infinite) has
/// G = 0. Schwarz–Pick for w ↦ γ(ρ₀w) then gives |Δγ| ≤ 2E/ρ₀² and |ΔR| ≤ 4E/ρ₀².
///
/// Over all angles: Im q grows with s² (d Im q/ds² = Im q/(2|q|²) ≥ 0), so E ≤ e^{−2k₀d·k} (its
/// value at normal incidence); arg q grows with s², so φ ≤ arg(ε − n₀²)/2 (grazing); and the p
/// admittance has cos φ_p ≥ cos φ_s. Returns the natural log of the bound, or +∞ (no bound)
/// for a transparent or zero-thickness layer.
pub(crate) fn opaque_cut_bound(n: Complex64, k0d: f64, n0: f64) -> f64 {
    if n.im <= 0.0 || k0d <= 0.0 {
        return f64::INFINITY;
    }
    let w = n * n - n0 * n0;
    let cos_2phi = (w.re / w.norm()).clamp(-1.0, 1.0);
    let cos_phi = (0.5 * (1.0 + cos_2phi)).sqrt();
    let sin_phi = (0.5 * (1.0 - cos_2phi)).sqrt();
    let rho0 = cos_phi / (1.0 + sin_phi);
    if rho0 <= 0.0 {
        return f64::INFINITY;
    }
    4.0f64.ln() - 2.0 * k0d * n.im - 2.0 * rho0.ln()
}

/// ln of the largest change in R the opaque cut may make (1e-17, a tenth of the 1e-16 budget, so
/// that the kernel's own rounding fits within the rest).
const OPAQUE_CUT_LN: f64 = -39.143_946_580_898_43; // ln(1e-17)

/// The kernel plan of one wavelength.
fn wave_plan(sample: &SampledStack, model: Model) -> WavePlan<f64> {
    let n0 = sample.ambient_index();
    let raw: Vec<Piece> = (1..=sample.layer_count() + 1)
        .map(|j| Piece {
            n: sample.index(j),
            k0d: sample.phase_thickness(j),
        })
        .collect();
    let (layers, substrate) = raw.split_at(raw.len() - 1);
    let substrate = substrate[0];
    let mut kept: Vec<Piece> = Vec::with_capacity(layers.len() + 1);
    let mut r_len_layers = None;
    match model {
        // Zero-thickness layers are absent in every model (the crate's one policy, `step::Absent`).
        Model::Complete => kept.extend(layers.iter().filter(|p| p.k0d != 0.0)),
        Model::Minimal => {
            for &p in layers {
                if p.k0d == 0.0 {
                    continue;
                }
                match kept.last_mut() {
                    Some(last) if last.n == p.n => last.k0d += p.k0d,
                    _ => kept.push(p),
                }
            }
            // Layers of the ambient's (real) index at the top: |e^{2iβ}| = 1 there.
            let ambient = Complex64::new(n0, 0.0);
            let lead = kept.iter().take_while(|p| p.n == ambient).count();
            kept.drain(..lead);
            // Layers of the substrate's index at the bottom: no boundary. For R and T only if
            // the substrate is transparent (then |e^{iβ}| = 1 or T = 0 both ways).
            let trail = kept.iter().rev().take_while(|p| p.n == substrate.n).count();
            if substrate.n.im == 0.0 {
                kept.truncate(kept.len() - trail);
            } else if trail > 0 {
                r_len_layers = Some(kept.len() - trail);
            }
            // The opaque cut for R only.
            if let Some(j) = kept
                .iter()
                .position(|p| opaque_cut_bound(p.n, p.k0d, n0) <= OPAQUE_CUT_LN)
            {
                r_len_layers = Some(r_len_layers.map_or(j, |t: usize| t.min(j)));
            }
        }
    }
    kept.push(substrate);
    let r_len = r_len_layers.map_or(kept.len(), |j| j + 1);
    let absent = Absent::ZeroThickness;
    WavePlan {
        n0,
        media: step::media(n0, kept.iter().map(|p| (p.n, p.k0d)), absent),
        r_len,
        substrate_absorbs: substrate.n.im > 0.0,
    }
}

fn to_f32(p: &WavePlan<f64>) -> WavePlan<f32> {
    WavePlan {
        n0: p.n0 as f32,
        media: p.media.iter().map(Medium::cast).collect(),
        r_len: p.r_len,
        substrate_absorbs: p.substrate_absorbs,
    }
}

impl Sink<f64> for Response {
    const WANT_T: bool = true;
    #[inline(always)]
    fn from_lanes(rs: f64, rp: f64, ts: f64, tp: f64, substrate_absorbs: bool) -> Self {
        Response {
            reflectance: Polarized { s: rs, p: rp },
            transmittance: Polarized { s: ts, p: tp },
            substrate_absorbs,
        }
    }
    fn from_scalar(sample: &SampledStack, cos_theta: f64) -> Self {
        sample.evaluate(cos_theta)
    }
}

impl Sink<f64> for Polarized<f64> {
    const WANT_T: bool = false;
    #[inline(always)]
    fn from_lanes(rs: f64, rp: f64, _: f64, _: f64, _: bool) -> Self {
        Polarized { s: rs, p: rp }
    }
    fn from_scalar(sample: &SampledStack, cos_theta: f64) -> Self {
        sample.reflectance(cos_theta)
    }
}

impl Sink<f32> for Response32 {
    const WANT_T: bool = true;
    #[inline(always)]
    fn from_lanes(rs: f32, rp: f32, ts: f32, tp: f32, substrate_absorbs: bool) -> Self {
        Response32 {
            reflectance: Polarized { s: rs, p: rp },
            transmittance: Polarized { s: ts, p: tp },
            substrate_absorbs,
        }
    }
    fn from_scalar(sample: &SampledStack, cos_theta: f64) -> Self {
        let r = sample.evaluate(cos_theta);
        Response32 {
            reflectance: r.reflectance.map(|x| x as f32),
            transmittance: r.transmittance.map(|x| x as f32),
            substrate_absorbs: r.substrate_absorbs,
        }
    }
}

impl Sink<f32> for Polarized<f32> {
    const WANT_T: bool = false;
    #[inline(always)]
    fn from_lanes(rs: f32, rp: f32, _: f32, _: f32, _: bool) -> Self {
        Polarized { s: rs, p: rp }
    }
    fn from_scalar(sample: &SampledStack, cos_theta: f64) -> Self {
        sample.reflectance(cos_theta).map(|x| x as f32)
    }
}

/// A precision the kernel runs in: selects the copy for an instruction set.
pub(crate) trait Precision: step::Scalar {
    fn plans(grid: &GridPlan) -> &[WavePlan<Self>];
    fn plan_one(sample: &SampledStack, model: Model) -> WavePlan<Self>;
    fn run<O: Sink<Self>>(
        isa: Isa,
        plans: &[WavePlan<Self>],
        samples: &[SampledStack],
        cos: &[Self],
        out: &mut [O],
    );
}

/// Calls the copy of the kernel compiled for `isa`. The caller has checked `isa.is_available()`.
macro_rules! dispatch {
    ($isa:expr, $portable:ident, $avx2:ident, $avx512:ident, $($arg:expr),*) => {
        match $isa {
            #[cfg(all(target_arch = "x86_64", feature = "std"))]
            Isa::Avx512 => {
                debug_assert!(Isa::Avx512.is_available());
                // SAFETY: this copy is compiled with `avx512f,avx2,fma` enabled; it is only
                // called when `Isa::Avx512.is_available()` holds (checked by every public entry
                // point through `checked_isa`), i.e. the running CPU has those features.
                #[allow(unsafe_code)]
                unsafe {
                    batch::$avx512($($arg),*)
                }
            }
            #[cfg(all(target_arch = "x86_64", feature = "std"))]
            Isa::Avx2Fma => {
                debug_assert!(Isa::Avx2Fma.is_available());
                // SAFETY: compiled with `avx2,fma`; only called when the CPU has both (as above).
                #[allow(unsafe_code)]
                unsafe {
                    batch::$avx2($($arg),*)
                }
            }
            _ => batch::$portable($($arg),*),
        }
    };
}

impl Precision for f64 {
    fn plans(grid: &GridPlan) -> &[WavePlan<f64>] {
        &grid.f64s
    }
    fn plan_one(sample: &SampledStack, model: Model) -> WavePlan<f64> {
        wave_plan(sample, model)
    }
    fn run<O: Sink<f64>>(
        isa: Isa,
        plans: &[WavePlan<f64>],
        samples: &[SampledStack],
        cos: &[f64],
        out: &mut [O],
    ) {
        dispatch!(
            isa,
            rows_portable_f64,
            rows_avx2_f64,
            rows_avx512_f64,
            plans,
            samples,
            cos,
            out
        )
    }
}

impl Precision for f32 {
    fn plans(grid: &GridPlan) -> &[WavePlan<f32>] {
        &grid.f32s
    }
    fn plan_one(sample: &SampledStack, model: Model) -> WavePlan<f32> {
        to_f32(&wave_plan(sample, model))
    }
    fn run<O: Sink<f32>>(
        isa: Isa,
        plans: &[WavePlan<f32>],
        samples: &[SampledStack],
        cos: &[f32],
        out: &mut [O],
    ) {
        dispatch!(
            isa,
            rows_portable_f32,
            rows_avx2_f32,
            rows_avx512_f32,
            plans,
            samples,
            cos,
            out
        )
    }
}

/// `isa`, or an [`Error::InvalidParameter`] if this CPU cannot run it.
pub(crate) fn checked_isa(isa: Isa) -> Result<Isa> {
    if isa.is_available() {
        Ok(isa)
    } else {
        Err(Error::InvalidParameter {
            what: "kernel instruction set".to_string(),
            reason: if cfg!(feature = "std") {
                format!("this CPU does not support {}", isa.name())
            } else {
                format!(
                    "{} needs the `std` feature (run-time detection)",
                    isa.name()
                )
            },
        })
    }
}

/// The grid (wavelength-major: one row of `cos.len()` per sample) on instruction set `isa`.
/// With [`Model::Complete`] the plans are built for this call (which allocates). The caller has
/// checked `isa.is_available()` and the output length.
pub(crate) fn run<F: Precision, O: Sink<F>>(
    grid: &GridPlan,
    samples: &[SampledStack],
    cos: &[F],
    out: &mut [O],
    isa: Isa,
    model: Model,
) {
    if cos.is_empty() {
        return;
    }
    match model {
        Model::Minimal => F::run(isa, F::plans(grid), samples, cos, out),
        Model::Complete => {
            let plans: Vec<WavePlan<F>> = samples
                .iter()
                .map(|s| F::plan_one(s, Model::Complete))
                .collect();
            F::run(isa, &plans, samples, cos, out);
        }
    }
}

/// Row blocks of at least this many samples go to one rayon task.
#[cfg(feature = "rayon")]
const PAR_BLOCK_SAMPLES: usize = 2048;

/// [`run`] with the cached plans on the detected instruction set, on all of rayon's threads.
#[cfg(feature = "rayon")]
pub(crate) fn run_par<F: Precision, O: Sink<F>>(
    grid: &GridPlan,
    samples: &[SampledStack],
    cos: &[F],
    out: &mut [O],
) {
    use rayon::prelude::*;
    if cos.is_empty() {
        return;
    }
    let isa = Isa::detect();
    let plans = F::plans(grid);
    let cols = cos.len();
    if plans.len() >= 2 * rayon::current_num_threads() {
        // Whole rows per task, several rows when rows are short.
        let rows_per_task = PAR_BLOCK_SAMPLES.div_ceil(cols).max(1);
        out.par_chunks_mut(rows_per_task * cols)
            .zip(plans.par_chunks(rows_per_task))
            .zip(samples.par_chunks(rows_per_task))
            .for_each(|((o, p), s)| F::run(isa, p, s, cos, o));
    } else {
        // Few long rows: split each row by angles.
        let block = PAR_BLOCK_SAMPLES.min(cols.div_ceil(rayon::current_num_threads()).max(1));
        out.par_chunks_mut(cols)
            .zip(plans.par_iter().zip(samples.par_iter()))
            .for_each(|(row, (p, s))| {
                row.par_chunks_mut(block)
                    .zip(cos.par_chunks(block))
                    .for_each(|(o, c)| {
                        F::run(
                            isa,
                            core::slice::from_ref(p),
                            core::slice::from_ref(s),
                            c,
                            o,
                        )
                    });
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_opaque_cut_bound_is_not_triggered_by_thin_or_transparent_layers() {
        let k0 = 2.0 * core::f64::consts::PI / 550.0;
        // 5 nm of metal is not opaque; a dielectric never is.
        assert!(opaque_cut_bound(Complex64::new(0.05, 3.3), k0 * 5.0, 1.0) > OPAQUE_CUT_LN);
        assert_eq!(
            opaque_cut_bound(Complex64::new(1.5, 0.0), k0 * 1e6, 1.0),
            f64::INFINITY
        );
        // 1 µm of silver is.
        assert!(opaque_cut_bound(Complex64::new(0.05, 3.3), k0 * 1000.0, 1.0) < OPAQUE_CUT_LN);
        assert!((OPAQUE_CUT_LN - (1e-17f64).ln()).abs() < 1e-12);
    }
}
