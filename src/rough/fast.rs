//! Tabulated rough-film terms for per-hit evaluation (issue 14): the He–Torrance seed of k_d
//! (Eq. 15) without its erfc, z₀ root and D series per hit, and the film's factors of the
//! reciprocal k_d (Eq. 16) and k_r (Eqs. 9–10) over (cos θ₀, λ).
//!
//! # What is tabulated, and why it factorises
//! In the reciprocal form the diffuse BRDF is, per polarization, a product of the seed and one
//! factor per direction (`DiffuseProduct::boundary` in the rough module): k_d(l, v, φ, λ) =
//! η_d²(l, v, φ, λ) · ½ Σ_{s,p} Φ_pol(l, λ) Φ_pol(v, λ), with η_d² = ρ_dd + ρ_ud. Φ carries all
//! the interference (and the specular seeds S1·e^{−g/2} of Eq. 9 inside the denominators); the
//! seed carries none. [`FilmFactors`] tabulates Φ_s, Φ_p and k_r on a grid over cos θ₀ and λ
//! (4-point Lagrange interpolation in both, for one set of thicknesses). [`FastSeed`] evaluates
//! ρ_dd = |F(θ_b)|²·G·S·D/(π c_l c_i) (He et al. 1991, as in [`super::HeTorrance`]) from
//! - S1 and erfc(a), a = τ cot θ/(2σ₀), on a grid over a (the λ-independent direction terms);
//! - σ/σ₀ = 1/√(1 + u²), u the root of u e^{u²/2} = b, on a grid over ln b (the z₀ equation);
//! - ln D(g, A) on a grid over (ln g, √A), 4×4-point Lagrange (the series, the costly part);
//! - the substrate's Fresnel reflectance at θ_b on a grid over (cos θ_b, λ);
//! - n₀ and n_N at the wavelength nodes (linear in λ; exact for constant indices).
//!
//! Outside its grids (g below e^−25 or above the series table's end, which
//! [`MAX_SERIES_NODES`] can bring below the largest g of the range; A beyond the largest √A a
//! direction pair reaches at the shortest wavelength; b beyond e^40 within ~1e-15° of grazing)
//! the seed is evaluated exactly.
//! The error of both against the exact model is measured in `tests/bsdf_he_torrance.rs` and
//! stated in `docs/bsdf.md` ("Rough film").
//!
//! # Edge cases
//! As [`super::RoughSample`]: a direction evanescent in medium N gives k_d = 0; cosines are
//! clamped to [0, 1] (NaN counts as grazing), cos φ to [−1, 1] (NaN as 1); wavelengths are clamped
//! to the prepared range (NaN as its start). Every output is finite and ≥ 0.

#[cfg(not(feature = "std"))]
use crate::float::{FloatFuncs, Sqrt};
use crate::prelude::*;
use core::f64::consts::PI;

use super::RoughSample;
use super::he_torrance::{
    azimuth_cos, directional_diffuse_series, hxy2_of, ln_directional_diffuse_series, smith_lambda,
    unit_cos, z0_ratio,
};
use super::special::erfc;
use crate::error::{Error, Result};
use crate::{Polarized, Stack};

/// Four lanes of f64.
type A4 = [f64; 4];

/// √(π/2).
const SQRT_FRAC_PI_2: f64 = 1.253_314_137_315_500_3;

/// Above this a = τ cot θ/(2σ₀), S1 = 1 and erfc(a) = 0 to rounding (erfc(6) = 2e-17).
const A_MAX: f64 = 6.0;
/// Nodes of the direction table over a ∈ [0, A_MAX].
const A_NODES: usize = 2049;
/// The z₀ table's range of ln b (beyond: u ≈ b below, the exact root above).
const LN_B_RANGE: (f64, f64) = (-20.0, 40.0);
/// Nodes of the z₀ table.
const LN_B_NODES: usize = 2401;
/// Below ln g = −25 (and above the table's end) the series is evaluated exactly.
const LN_G_MIN: f64 = -25.0;
/// Node spacing of the series table in ln g.
const LN_G_STEP: f64 = 0.06;
/// Node spacing of the series table in √A (at most [`SQRT_A_MAX_NODES`] nodes).
const SQRT_A_STEP: f64 = 0.03;
/// The most nodes of the series table along √A.
const SQRT_A_MAX_NODES: usize = 2048;
/// The most nodes of the series table (4 MB of f32): (ln g_max + 25)·kτ ≤ 1,887, so that every
/// film whose √A axis keeps its nominal step (kτ ≤ 61) and whose g = (2kσ₀)² stays below e^5.8
/// (σ₀ ≲ 350 nm at n = 1.4, 360 nm) is tabulated whole. A film past it has the series above the
/// table's end summed per evaluation (exact, slower). The build then costs a few seconds at most
/// (7 s measured at n = 10⁶, σ₀ = τ = 10⁹ nm; a few µs per node at large g), where it grew without
/// bound before the limit.
pub const MAX_SERIES_NODES: usize = 1 << 20;
/// Nodes of the Fresnel table over cos θ_b.
const FRESNEL_COS_NODES: usize = 129;
/// The factor table's cos θ₀ axis: two uniform blocks, a fine one toward grazing (where the
/// top boundary's reflection from inside medium 1 approaches 1 and Φ_p peaks) and the main one.
const FACTOR_GRAZING_END: f64 = 0.0625;
/// Nodes of the grazing block over cos θ₀ ∈ [0, FACTOR_GRAZING_END].
const FACTOR_GRAZING_NODES: usize = 65;
/// Nodes of the main block over cos θ₀ ∈ [FACTOR_GRAZING_END, 1].
const FACTOR_MAIN_NODES: usize = 241;
/// Wavelength spacing (nm) of the λ grids, at most.
pub const WAVELENGTH_STEP_NM: f64 = 0.5;
/// The most nodes of a λ grid: a prepared range spans at most (8192 − 1) × 0.5 = 4095.5 nm
/// (the factor table then holds 40 MB); a wider range is an [`Error::InvalidParameter`].
pub const MAX_WAVELENGTH_NODES: usize = 8192;

/// A uniform axis x₀ + i·h, i = 0..n.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Axis {
    x0: f64,
    h: f64,
    n: usize,
}

impl Axis {
    /// `n ≥ 4` nodes from `x0` to `x1`.
    fn new(x0: f64, x1: f64, n: usize) -> Self {
        let n = n.max(4);
        Self {
            x0,
            h: (x1 - x0) / (n - 1) as f64,
            n,
        }
    }

    fn node(&self, i: usize) -> f64 {
        self.x0 + self.h * i as f64
    }

    fn end(&self) -> f64 {
        self.node(self.n - 1)
    }

    /// x in units of the node spacing from the first node, clamped to [0, n − 1] (NaN → 0).
    #[inline(always)]
    fn position(&self, x: f64) -> f64 {
        let u = if self.h > 0.0 {
            (x - self.x0) / self.h
        } else {
            0.0
        };
        if u > 0.0 {
            u.min((self.n - 1) as f64)
        } else {
            0.0
        }
    }

    /// The first of the 4 nodes around x (clamped to the axis) and their Lagrange weights.
    #[inline(always)]
    fn cubic(&self, x: f64) -> (usize, [f64; 4]) {
        let u = self.position(x);
        let base = (u as usize).clamp(1, self.n - 3);
        let t = u - base as f64;
        let (tm, t1, t2) = (t + 1.0, t - 1.0, t - 2.0);
        let w = [
            -t * t1 * t2 * (1.0 / 6.0),
            tm * t1 * t2 * 0.5,
            -tm * t * t2 * 0.5,
            tm * t * t1 * (1.0 / 6.0),
        ];
        (base - 1, w)
    }

    /// The node at or below x (clamped) and the linear weights of it and the next.
    #[inline(always)]
    fn linear(&self, x: f64) -> (usize, [f64; 2]) {
        let u = self.position(x);
        let i = (u as usize).min(self.n - 2);
        let t = u - i as f64;
        (i, [1.0 - t, t])
    }
}

/// The wavelength grid of a prepared range: uniform in λ, nodes at most [`WAVELENGTH_STEP_NM`]
/// apart (on whole multiples of it from the range's start, so that a range with whole-nm ends
/// has nodes on the measured materials' data nodes, where their linear interpolation kinks).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Wavelengths {
    axis: Axis,
    range_nm: (f64, f64),
}

impl Wavelengths {
    /// The grid of [lo, hi].
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a range that is not finite, positive and ordered, or
    /// that needs more than [`MAX_WAVELENGTH_NODES`] nodes.
    pub(crate) fn new((lo, hi): (f64, f64)) -> Result<Self> {
        let invalid = |reason: String| Error::InvalidParameter {
            what: "rough film wavelength range".into(),
            reason,
        };
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi) {
            return Err(invalid(format!(
                "[{lo}, {hi}] nm is not a finite, positive, ordered range"
            )));
        }
        let steps = ((hi - lo) / WAVELENGTH_STEP_NM).ceil();
        if steps >= MAX_WAVELENGTH_NODES as f64 {
            return Err(invalid(format!(
                "[{lo}, {hi}] nm needs {steps} + 1 nodes {WAVELENGTH_STEP_NM} nm apart, \
                 more than the limit of {MAX_WAVELENGTH_NODES}"
            )));
        }
        let n = (steps as usize + 1).max(4);
        Ok(Self {
            axis: Axis::new(lo, hi, n),
            range_nm: (lo, hi),
        })
    }

    pub(crate) fn len(&self) -> usize {
        self.axis.n
    }

    /// The wavelength of node i (inside the range).
    pub(crate) fn node_nm(&self, i: usize) -> f64 {
        clamp_wavelength(self.axis.node(i), self.range_nm)
    }

    /// The interpolation weights of a wavelength (clamped to the range, NaN as its start), for
    /// every table on this grid.
    #[inline(always)]
    pub(crate) fn weights(&self, wavelength_nm: f64) -> LambdaWeights {
        let w = clamp_wavelength(wavelength_nm, self.range_nm);
        LambdaWeights {
            cubic: self.axis.cubic(w),
            linear: self.axis.linear(w),
        }
    }
}

/// The weights of one wavelength on a [`Wavelengths`] grid: 4-point Lagrange and linear.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LambdaWeights {
    cubic: (usize, [f64; 4]),
    linear: (usize, [f64; 2]),
}

/// `x` clamped to the prepared range, NaN as its start.
#[inline]
pub(crate) fn clamp_wavelength(x: f64, (lo, hi): (f64, f64)) -> f64 {
    if x >= lo { x.min(hi) } else { lo }
}

/// The stack's roughness parameters (σ₀ = 0 without one): (σ₀, τ, ρ_ud = a/π).
pub(crate) fn roughness_of(stack: &Stack) -> (f64, f64, f64) {
    stack.roughness().map_or((0.0, 1.0, 0.0), |r| {
        (
            r.rms_height_nm,
            r.correlation_length_nm,
            r.uniform_diffuse_albedo / PI,
        )
    })
}

/// The stack sampled on the λ grid (the errors of [`RoughSample::from_stack`] at the first node
/// that fails), with n₀ at each node.
pub(crate) fn samples_on(stack: &Stack, axis: &Wavelengths) -> Result<Vec<(RoughSample, f64)>> {
    (0..axis.len())
        .map(|i| {
            let w = axis.node_nm(i);
            let s = RoughSample::from_stack(stack, w)?;
            let n0 = stack.ambient().index_at(w)?.re;
            Ok((s, n0))
        })
        .collect()
}

/// Φ_s, Φ_p (the per-direction factors of the reciprocal k_d) and k_r of a rough stack over
/// (cos θ₀, λ), for the stack's own thicknesses (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct FilmFactors {
    cos: CosAxis,
    lambda: Wavelengths,
    /// [Φ_s, Φ_p] per node, λ-major, in f32 (its rounding, 6e-8 relative, is far below the
    /// interpolation error; half the memory a hit's lookups touch): 8 bytes a node, so that the
    /// 4 cos θ₀ nodes of a stencil row are 32 bytes, mostly one cache line (2.3 MB for 360–830
    /// nm; k_r, which k_d does not need, apart).
    phi: Vec<[f32; 2]>,
    /// k_r per node, λ-major, in f32.
    kr: Vec<[f32; 1]>,
}

impl FilmFactors {
    /// The factors of `stack` over `range_nm`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a range that is not finite, positive and ordered or needs
    /// more than [`MAX_WAVELENGTH_NODES`] nodes; as [`RoughSample::from_stack`] at the first
    /// wavelength node that fails.
    pub fn new(stack: &Stack, range_nm: (f64, f64)) -> Result<Self> {
        let lambda = Wavelengths::new(range_nm)?;
        Self::from_samples(&samples_on(stack, &lambda)?, lambda)
    }

    pub(crate) fn from_samples(
        samples: &[(RoughSample, f64)],
        lambda: Wavelengths,
    ) -> Result<Self> {
        let cos = CosAxis {
            grazing: Axis::new(0.0, FACTOR_GRAZING_END, FACTOR_GRAZING_NODES),
            main: Axis::new(FACTOR_GRAZING_END, 1.0, FACTOR_MAIN_NODES),
        };
        let mut phi = Vec::with_capacity(cos.n() * lambda.len());
        let mut kr = Vec::with_capacity(cos.n() * lambda.len());
        for (s, _) in samples {
            for i in 0..cos.n() {
                let c = cos.node(i);
                let p = s.reciprocal_product(c, c);
                phi.push([p.s.max(0.0).sqrt() as f32, p.p.max(0.0).sqrt() as f32]);
                kr.push([s.kr(c) as f32]);
            }
        }
        let finite = |x: &f32| x.is_finite();
        if !(phi.iter().flatten().all(finite) && kr.iter().flatten().all(finite)) {
            return Err(Error::InvalidParameter {
                what: "rough film factors".into(),
                reason: "a tabulated factor is not finite".into(),
            });
        }
        Ok(Self {
            cos,
            lambda,
            phi,
            kr,
        })
    }

    /// The cos θ₀ weights of a direction (pass to [`FilmFactors::phi_at`] and [`FilmFactors::kr_at`]).
    #[inline(always)]
    pub(crate) fn cos_weights(&self, cos_theta: f64) -> (usize, [f64; 4]) {
        self.cos.cubic(unit_cos(cos_theta))
    }

    /// The λ weights of a wavelength.
    #[inline(always)]
    pub(crate) fn lambda_weights(&self, wavelength_nm: f64) -> LambdaWeights {
        self.lambda.weights(wavelength_nm)
    }

    /// [Φ_s, Φ_p] at the weights of a direction and a wavelength (the 4×4 nodes summed in f32),
    /// each at least 0.
    #[inline(always)]
    pub(crate) fn phi_at(&self, cw: (usize, [f64; 4]), lw: &LambdaWeights) -> [f64; 2] {
        let [s, p] = sum4x4(&self.phi, self.cos.n(), cw, lw);
        [f64::from(s).max(0.0), f64::from(p).max(0.0)]
    }

    /// k_r at the weights of a direction and a wavelength, clamped to [0, 1].
    #[inline(always)]
    pub(crate) fn kr_at(&self, cw: (usize, [f64; 4]), lw: &LambdaWeights) -> f64 {
        let [kr] = sum4x4(&self.kr, self.cos.n(), cw, lw);
        f64::from(kr).clamp(0.0, 1.0)
    }

    /// Asks the cache for the nodes [`FilmFactors::phi_at`] (`kr` false) or
    /// [`FilmFactors::kr_at`] (`kr` true) reads at these weights (a hint: no effect on any
    /// value; nothing where the target has no prefetch instruction).
    #[inline(always)]
    pub(crate) fn prefetch(&self, (ic, _): (usize, [f64; 4]), lw: &LambdaWeights, kr: bool) {
        let (il, _) = lw.cubic;
        let n = self.cos.n();
        let start = il * n + ic;
        for a in 0..4 {
            if kr {
                prefetch(self.kr.as_ptr().wrapping_add(start + a * n));
            } else {
                let row = self.phi.as_ptr().wrapping_add(start + a * n);
                prefetch(row);
                prefetch(row.wrapping_add(3));
            }
        }
    }

    /// (Φ per polarization, k_r) at cos θ₀ and λ.
    pub fn factors(&self, cos_theta: f64, wavelength_nm: f64) -> (Polarized<f64>, f64) {
        let (cw, lw) = (
            self.cos_weights(cos_theta),
            self.lambda_weights(wavelength_nm),
        );
        let [s, p] = self.phi_at(cw, &lw);
        (Polarized { s, p }, self.kr_at(cw, &lw))
    }
}

/// A hint to bring the cache line at `x` into the cache (x86-64 with SSE; elsewhere nothing).
/// Any address will do: a prefetch is never dereferenced as a load is.
#[inline(always)]
#[allow(unsafe_code)]
fn prefetch<T>(x: *const T) {
    #[cfg(all(target_arch = "x86_64", target_feature = "sse"))]
    // SAFETY: a prefetch never faults, whatever the address, and changes no value.
    unsafe {
        use core::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        _mm_prefetch::<_MM_HINT_T0>(x.cast::<i8>());
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "sse")))]
    let _ = x;
}

/// `Σ_a wa[a] Σ_b wb[b] table[start + a·n + b]` in f64 over R rows of 4 nodes `n` apart (0 if
/// the stencil does not fit the table, which its clamped cells rule out).
#[inline(always)]
fn stencil<const R: usize>(
    table: &[f32],
    start: usize,
    n: usize,
    wa: [f64; R],
    wb: [f64; 4],
) -> f64 {
    let Some(rows) = table.get(start..start + (R - 1) * n + 4) else {
        return 0.0;
    };
    let mut acc = 0.0;
    for (row, &w) in rows.chunks(n).zip(&wa) {
        let Some(&[x0, x1, x2, x3]) = row.first_chunk::<4>() else {
            return 0.0;
        };
        acc += w
            * (wb[0] * f64::from(x0)
                + wb[1] * f64::from(x1)
                + wb[2] * f64::from(x2)
                + wb[3] * f64::from(x3));
    }
    acc
}

/// `Σ_a wl[a] Σ_b wc[b] table[il·n + ic + a·n + b]` in f32 (each product and sum rounded in this
/// order) for the cubic stencil of cos weights `(ic, wc)` and λ weights `lw` on a table of `n`
/// nodes per λ row (0 if it does not fit the table, which its clamped cells rule out).
#[inline(always)]
fn sum4x4<const C: usize>(
    table: &[[f32; C]],
    n: usize,
    (ic, wc): (usize, [f64; 4]),
    lw: &LambdaWeights,
) -> [f32; C] {
    let (il, wl) = lw.cubic;
    let start = il * n + ic;
    let Some(rows) = table.get(start..start + 3 * n + 4) else {
        return [0.0; C];
    };
    let (wc, wl) = (wc.map(|x| x as f32), wl.map(|x| x as f32));
    let mut acc = [0.0f32; C];
    for (row, &w) in rows.chunks(n).zip(&wl) {
        let mut r = [0.0f32; C];
        for (node, &wb) in row.iter().zip(&wc) {
            for k in 0..C {
                r[k] += wb * node[k];
            }
        }
        for k in 0..C {
            acc[k] += w * r[k];
        }
    }
    acc
}

/// Two uniform blocks of cos θ₀ nodes side by side (see [`FACTOR_GRAZING_END`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct CosAxis {
    grazing: Axis,
    main: Axis,
}

impl CosAxis {
    fn n(&self) -> usize {
        self.grazing.n + self.main.n
    }

    fn node(&self, i: usize) -> f64 {
        if i < self.grazing.n {
            self.grazing.node(i)
        } else {
            self.main.node(i - self.grazing.n)
        }
    }

    /// The first of 4 nodes in one block and their weights.
    #[inline(always)]
    fn cubic(&self, c: f64) -> (usize, [f64; 4]) {
        if c < self.main.x0 {
            self.grazing.cubic(c)
        } else {
            let (i, w) = self.main.cubic(c);
            (i + self.grazing.n, w)
        }
    }
}

/// The per-direction terms of the seed in medium N.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Direction {
    /// cos and sin in medium N.
    pub c: f64,
    pub s: f64,
    s1: f64,
    k: f64,
}

/// The He–Torrance seed η_d² = ρ_dd + ρ_ud (Eq. 15) of a rough stack from tables (see the
/// module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct FastSeed {
    sigma0: f64,
    tau: f64,
    uniform_diffuse: f64,
    lambda: Wavelengths,
    /// n₀/n_N, k = 2π n_N/λ and ln k at each λ node.
    per_lambda: Vec<[f64; 3]>,
    /// n₀/n_N where it is the same at every node.
    constant_ratio: Option<f64>,
    /// [S1, erfc] over a.
    dir_axis: Axis,
    dir: Vec<[f64; 2]>,
    /// σ/σ₀ over ln b.
    z0_axis: Axis,
    z0: Vec<f64>,
    /// ln D over (ln g, √A), ln g-major, in f32 (an absolute error of ~1e-6 in ln D; half the
    /// memory).
    ln_g: Axis,
    sqrt_a: Axis,
    series: Vec<f32>,
    /// Unpolarized substrate Fresnel reflectance over (cos θ_b, λ), λ-major, in f32.
    fresnel_cos: Axis,
    fresnel: Vec<f32>,
}

impl FastSeed {
    /// The seed of `stack` (σ₀ = 0 without a roughness: then η_d² = 0) over `range_nm`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a range that is not finite, positive and ordered or needs
    /// more than [`MAX_WAVELENGTH_NODES`] nodes; as [`RoughSample::from_stack`] at the first
    /// wavelength node that fails.
    pub fn new(stack: &Stack, range_nm: (f64, f64)) -> Result<Self> {
        let lambda = Wavelengths::new(range_nm)?;
        Ok(Self::from_samples(
            stack,
            &samples_on(stack, &lambda)?,
            lambda,
        ))
    }

    pub(crate) fn from_samples(
        stack: &Stack,
        samples: &[(RoughSample, f64)],
        lambda: Wavelengths,
    ) -> Self {
        let (sigma0, tau, uniform_diffuse) = roughness_of(stack);
        let per_lambda: Vec<[f64; 3]> = samples
            .iter()
            .map(|(s, n0)| {
                let i = s.interface();
                let k = i.wavenumber_per_nm();
                [n0 / i.index_above(), k, k.ln()]
            })
            .collect();
        let first = per_lambda[0][0];
        let constant_ratio = per_lambda.iter().all(|r| r[0] == first).then_some(first);
        let dir_axis = Axis::new(0.0, A_MAX, A_NODES);
        let dir = (0..dir_axis.n)
            .map(|i| {
                let a = dir_axis.node(i);
                let e = erfc(a);
                let s1 = if a == 0.0 {
                    0.0
                } else {
                    (1.0 - 0.5 * e) / (smith_lambda(a) + 1.0)
                };
                [s1, e]
            })
            .collect();
        let z0_axis = Axis::new(LN_B_RANGE.0, LN_B_RANGE.1, LN_B_NODES);
        let z0 = (0..z0_axis.n)
            .map(|i| {
                let u = z0_ratio(z0_axis.node(i).exp());
                1.0 / (1.0 + u * u).sqrt()
            })
            .collect();
        // The largest k = 2π n_N/λ over the range bounds g = (kσ h_z)² ≤ (2kσ₀)² and
        // √A = kτ|h_xy|/2 ≤ kτ.
        let k_max = samples
            .iter()
            .map(|(s, _)| s.interface().wavenumber_per_nm())
            .fold(0.0, f64::max);
        let ln_g_max = if sigma0 > 0.0 {
            (2.0 * k_max * sigma0).powi(2).ln() + 2.0 * LN_G_STEP
        } else {
            LN_G_MIN + 4.0 * LN_G_STEP
        };
        let ln_g_max = ln_g_max.max(LN_G_MIN + 4.0 * LN_G_STEP);
        let sqrt_a_max = (k_max * tau * 1.000_001).max(4.0 * SQRT_A_STEP);
        // (Counts are capped as f64: kτ/step can exceed usize, e.g. at λ = 1e-3 nm, n = 10⁶.)
        let sqrt_a_nodes = (sqrt_a_max / SQRT_A_STEP)
            .ceil()
            .min((SQRT_A_MAX_NODES - 1) as f64) as usize
            + 1;
        let sqrt_a = Axis::new(0.0, sqrt_a_max, sqrt_a_nodes);
        // At most MAX_SERIES_NODES nodes: the ln g axis keeps its step and ends early (the
        // series above its end is summed per evaluation, as beyond every other edge).
        let ln_g_nodes = ((ln_g_max - LN_G_MIN) / LN_G_STEP)
            .ceil()
            .min((MAX_SERIES_NODES / sqrt_a_nodes).max(5) as f64 - 1.0)
            as usize
            + 1;
        let ln_g = Axis::new(
            LN_G_MIN,
            LN_G_MIN + (ln_g_nodes - 1) as f64 * LN_G_STEP,
            ln_g_nodes,
        );
        let mut series = Vec::with_capacity(ln_g.n * sqrt_a.n);
        for i in 0..ln_g.n {
            let g = ln_g.node(i).exp();
            for j in 0..sqrt_a.n {
                let y = sqrt_a.node(j);
                series.push(ln_directional_diffuse_series(g, y * y) as f32);
            }
        }
        let fresnel_cos = Axis::new(0.0, 1.0, FRESNEL_COS_NODES);
        let mut fresnel = Vec::with_capacity(fresnel_cos.n * lambda.len());
        for (s, _) in samples {
            for i in 0..fresnel_cos.n {
                fresnel.push(s.interface().fresnel_reflectance(fresnel_cos.node(i)) as f32);
            }
        }
        Self {
            sigma0,
            tau,
            uniform_diffuse,
            lambda,
            per_lambda,
            constant_ratio,
            dir_axis,
            dir,
            z0_axis,
            z0,
            ln_g,
            sqrt_a,
            series,
            fresnel_cos,
            fresnel,
        }
    }

    /// Nodes of the series table over (ln g, √A): at most [`MAX_SERIES_NODES`].
    pub fn series_nodes(&self) -> usize {
        self.series.len()
    }

    /// ρ_ud = a/π.
    pub fn uniform_diffuse(&self) -> f64 {
        self.uniform_diffuse
    }

    /// The rms height σ₀ (nm).
    pub fn rms_height_nm(&self) -> f64 {
        self.sigma0
    }

    /// n₀/n_N where it does not depend on λ.
    pub(crate) fn constant_ratio(&self) -> Option<f64> {
        self.constant_ratio
    }

    /// The weights of a wavelength on the seed's λ grid.
    #[inline(always)]
    pub(crate) fn lambda_weights(&self, wavelength_nm: f64) -> LambdaWeights {
        self.lambda.weights(wavelength_nm)
    }

    /// n₀/n_N at a wavelength (linear between the nodes).
    #[inline(always)]
    pub(crate) fn ratio(&self, lw: &LambdaWeights) -> f64 {
        let (i, w) = lw.linear;
        w[0] * self.per_lambda[i][0] + w[1] * self.per_lambda[i + 1][0]
    }

    /// The direction terms of an ambient cosine for n₀/n_N = `ratio`, or `None` if the direction
    /// is evanescent in medium N.
    #[inline(always)]
    pub(crate) fn direction(&self, cos_ambient: f64, ratio: f64) -> Option<Direction> {
        let c0 = unit_cos(cos_ambient);
        let s = ratio * ((1.0 - c0) * (1.0 + c0)).sqrt();
        if s > 1.0 {
            return None;
        }
        let c = ((1.0 - s) * (1.0 + s)).sqrt();
        let (s1, k) = if self.sigma0 == 0.0 || s == 0.0 {
            (1.0, 0.0)
        } else if c == 0.0 {
            (0.0, f64::INFINITY)
        } else {
            let a = self.tau * c / (2.0 * self.sigma0 * s);
            if a >= A_MAX {
                (1.0, 0.0)
            } else {
                let (i, w) = self.dir_axis.cubic(a);
                let d = &self.dir[i..i + 4];
                let mut v = [0.0; 2];
                for (q, &wq) in w.iter().enumerate() {
                    v[0] += wq * d[q][0];
                    v[1] += wq * d[q][1];
                }
                (v[0].clamp(0.0, 1.0), s / c * v[1].max(0.0))
            }
        };
        Some(Direction { c, s, s1, k })
    }

    /// σ for a pair of directions (the z₀ equation).
    #[inline(always)]
    fn sigma(&self, l: &Direction, v: &Direction) -> f64 {
        let b = (l.k + v.k) / (4.0 * SQRT_FRAC_PI_2);
        if b.is_nan() || b <= 0.0 {
            return self.sigma0;
        }
        if b.is_infinite() {
            return 0.0;
        }
        let x = b.ln();
        let ratio = if x < LN_B_RANGE.0 {
            1.0 / (1.0 + b * b).sqrt()
        } else if x > LN_B_RANGE.1 {
            let u = z0_ratio(b);
            1.0 / (1.0 + u * u).sqrt()
        } else {
            let (i, w) = self.z0_axis.cubic(x);
            let z = &self.z0[i..i + 4];
            w[0] * z[0] + w[1] * z[1] + w[2] * z[2] + w[3] * z[3]
        };
        self.sigma0 * ratio
    }

    /// The part of ρ_dd common to all wavelengths for a pair of directions in medium N:
    /// (ln σh_z, τ|h_xy|/2, the weights at cos θ_b, G·S1·S1/(π c_l c_i)·τ²/16), or `None`
    /// where ρ_dd = 0.
    #[inline(always)]
    pub(crate) fn pair(&self, l: &Direction, v: &Direction, cos_azimuth: f64) -> Option<PairTerms> {
        let hxy2 = hxy2_of(l.s, v.s, l.s - v.s, 1.0 + azimuth_cos(cos_azimuth));
        let hz = l.c + v.c;
        let h2 = hxy2 + hz * hz;
        let cos_b = (0.5 * h2.sqrt()).min(1.0);
        if self.sigma0 == 0.0 || l.c == 0.0 || v.c == 0.0 {
            return None;
        }
        let sigma = self.sigma(l, v);
        if sigma == 0.0 {
            return None;
        }
        let geometry = h2 / hz;
        let front =
            geometry * geometry * l.s1 * v.s1 / (PI * l.c * v.c) * self.tau * self.tau / 16.0;
        Some(PairTerms {
            ln_sigma_hz: (sigma * hz).ln(),
            half_tau_hxy: 0.5 * self.tau * hxy2.sqrt(),
            fresnel_cos: self.fresnel_cos.cubic(cos_b),
            front,
        })
    }

    /// The table cells of ρ_dd at a wavelength from the pair's terms (k = 2π n_N/λ and ln k
    /// linear between the λ nodes: 5e-7 relative at 0.5 nm steps).
    #[inline(always)]
    pub(crate) fn rho_cells(&self, p: &PairTerms, lw: &LambdaWeights) -> RhoCells {
        let (i, wl) = lw.linear;
        let (a, b) = (&self.per_lambda[i], &self.per_lambda[i + 1]);
        let k = wl[0] * a[1] + wl[1] * b[1];
        let ln_k = wl[0] * a[2] + wl[1] * b[2];
        // ln g = 2 ln(kσh_z).
        let ln_g = 2.0 * (ln_k + p.ln_sigma_hz);
        let y = k * p.half_tau_hxy;
        let series = (ln_g >= LN_G_MIN && ln_g <= self.ln_g.end() && y <= self.sqrt_a.end())
            .then(|| {
                let (i, wi) = self.ln_g.cubic(ln_g);
                let (j, wj) = self.sqrt_a.cubic(y);
                (i * self.sqrt_a.n + j, wi, wj)
            })
            .ok_or((ln_g, y));
        let (ic, wc) = p.fresnel_cos;
        RhoCells {
            front_k2: p.front * k * k,
            series,
            fresnel: (i * self.fresnel_cos.n + ic, wl, wc),
        }
    }

    /// Asks the cache for the nodes [`FastSeed::rho_dd_at`] reads (a hint, as
    /// [`FilmFactors::prefetch`]).
    #[inline(always)]
    pub(crate) fn prefetch_rho(&self, c: &RhoCells) {
        if let Ok((start, _, _)) = c.series {
            let first = self.series.as_ptr().wrapping_add(start);
            for a in 0..4 {
                prefetch(first.wrapping_add(a * self.sqrt_a.n));
            }
        }
        let first = self.fresnel.as_ptr().wrapping_add(c.fresnel.0);
        prefetch(first);
        prefetch(first.wrapping_add(self.fresnel_cos.n));
    }

    /// ρ_dd from its cells.
    #[inline(always)]
    pub(crate) fn rho_dd_at(&self, c: &RhoCells) -> f64 {
        let series = match c.series {
            Ok((start, wi, wj)) => stencil(&self.series, start, self.sqrt_a.n, wi, wj).exp(),
            Err((ln_g, y)) => directional_diffuse_series(ln_g.exp(), y * y),
        };
        let (start, wl, wc) = c.fresnel;
        let f = stencil(&self.fresnel, start, self.fresnel_cos.n, wl, wc);
        rho_of(c.front_k2, series, f)
    }

    /// η_d²(l, v, φ) = ρ_dd + ρ_ud at one wavelength, for light and view cosines in the ambient
    /// medium and the cosine of their relative azimuth (0 if either is evanescent in medium N).
    pub fn seed(&self, cos_light: f64, cos_view: f64, cos_azimuth: f64, wavelength_nm: f64) -> f64 {
        let lw = self.lambda_weights(wavelength_nm);
        let ratio = self.ratio(&lw);
        let (Some(l), Some(v)) = (
            self.direction(cos_light, ratio),
            self.direction(cos_view, ratio),
        ) else {
            return 0.0;
        };
        let rho = self
            .pair(&l, &v, cos_azimuth)
            .map_or(0.0, |p| self.rho_dd_at(&self.rho_cells(&p, &lw)));
        rho + self.uniform_diffuse
    }
}

/// ρ_dd = p.front·k² · D · |F(θ_b)|² from its pieces (the Fresnel sum clamped to [0, 1]); 0 where
/// the series D is NaN or ≤ 0, and finite and ≥ 0 ([`finite_nonneg`]).
#[inline(always)]
fn rho_of(front_k2: f64, series: f64, fresnel: f64) -> f64 {
    if series.is_nan() || series <= 0.0 {
        return 0.0;
    }
    finite_nonneg(front_k2 * series * fresnel.clamp(0.0, 1.0))
}

/// x where it is finite, at least 0; else 0 (the fast mode's output policy).
#[inline(always)]
pub(crate) fn finite_nonneg(x: f64) -> f64 {
    if x.is_finite() { x.max(0.0) } else { 0.0 }
}

/// The series table's first node and weights in (ln g, √A).
type SeriesCell = (usize, A4, A4);

/// The table cells of ρ_dd at one wavelength ([`FastSeed::rho_cells`]): p.front·k², the
/// series table's first node and weights in (ln g, √A) (or ln g and √A where the series is
/// summed instead), and the Fresnel table's first node and weights in (λ, cos θ_b).
#[derive(Debug, Clone, Copy)]
pub(crate) struct RhoCells {
    front_k2: f64,
    series: core::result::Result<SeriesCell, (f64, f64)>,
    fresnel: (usize, [f64; 2], [f64; 4]),
}

/// The wavelength-independent part of ρ_dd for one direction pair ([`FastSeed::pair`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct PairTerms {
    ln_sigma_hz: f64,
    half_tau_hxy: f64,
    /// The Fresnel table's weights at cos θ_b (the same at every wavelength).
    fresnel_cos: (usize, [f64; 4]),
    front: f64,
}

/// The fast k_d of 4 wavelengths at once on x86-64 with AVX2 and FMA (issue 14): the weights and
/// cells of every table as 4-lane vectors (one lane per wavelength), the stencils as vector
/// sums, for a direction pair whose λ-independent terms are shared ([`FastSeed::pair`] of a
/// stack whose n₀/n_N does not depend on λ) and the film at its own thicknesses. The same
/// formulas as [`FastSeed::rho_cells`], [`FastSeed::rho_dd_at`] and [`FilmFactors::phi_at`]; the
/// sums are in another order and with fused multiply-adds, so the values differ from theirs by
/// rounding (tested to 1e-5 relative; the f32 factor sums round at ~1e-7).
///
/// The helpers are `#[inline(always)]` without `#[target_feature]` (that pair is not allowed), so
/// that they compile inside [`group::kd4`], which has the features; their intrinsics are sound
/// only there (no closures either: one left out of line compiles the intrinsics as calls).
#[cfg(all(target_arch = "x86_64", feature = "std"))]
#[allow(unsafe_code)]
pub(crate) mod group {
    use super::{A4, Axis, FastSeed, FilmFactors, LN_G_MIN, PairTerms, Wavelengths};
    use core::arch::x86_64::*;

    /// The cos θ₀ weights of one direction on the factor table, as f32 pairs for the 4 nodes
    /// [Φ_s, Φ_p] of a row in one 256-bit vector: [w0, w0, w1, w1, w2, w2, w3, w3], and its
    /// first node.
    #[derive(Clone, Copy)]
    pub(crate) struct CosWeights {
        first: usize,
        w: __m256,
    }

    impl CosWeights {
        /// From [`FilmFactors::cos_weights`].
        #[target_feature(enable = "avx2,fma")]
        pub(crate) fn new((first, w): (usize, [f64; 4])) -> Self {
            let w = [w[0] as f32, w[1] as f32, w[2] as f32, w[3] as f32];
            Self {
                first,
                w: _mm256_setr_ps(w[0], w[0], w[1], w[1], w[2], w[2], w[3], w[3]),
            }
        }
    }

    /// The first nodes and 4-point Lagrange weights of 4 lanes.
    type Cubic4 = ([usize; 4], [__m256d; 4]);

    /// 4-point Lagrange weights and first nodes of 4 coordinates (clamped as [`Axis::cubic`]).
    #[inline(always)]
    fn cubic(a: &Axis, x: __m256d) -> Cubic4 {
        cubic_at(a, position(a, x))
    }

    /// [`cubic`] at positions u from [`position`].
    #[inline(always)]
    fn cubic_at(a: &Axis, u: __m256d) -> Cubic4 {
        // SAFETY: compiled inside kd4 (AVX2 + FMA; see the module docs).
        unsafe {
            let base = _mm256_min_pd(
                _mm256_max_pd(_mm256_floor_pd(u), _mm256_set1_pd(1.0)),
                _mm256_set1_pd((a.n - 3) as f64),
            );
            let t = _mm256_sub_pd(u, base);
            let one = _mm256_set1_pd(1.0);
            let (tm, t1, t2) = (
                _mm256_add_pd(t, one),
                _mm256_sub_pd(t, one),
                _mm256_sub_pd(t, _mm256_set1_pd(2.0)),
            );
            let m3 = |a: __m256d, b: __m256d, c: __m256d, k: f64| {
                _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(a, b), c), _mm256_set1_pd(k))
            };
            let w = [
                m3(t, t1, t2, -1.0 / 6.0),
                m3(tm, t1, t2, 0.5),
                m3(tm, t, t2, -0.5),
                m3(tm, t, t1, 1.0 / 6.0),
            ];
            (indices(_mm256_sub_pd(base, one)), w)
        }
    }

    /// (x − x₀)/h clamped to [0, n − 1], NaN as 0 ([`Axis::position`]).
    #[inline(always)]
    fn position(a: &Axis, x: __m256d) -> __m256d {
        // SAFETY: compiled inside kd4 (AVX2 + FMA).
        unsafe {
            let u = _mm256_div_pd(_mm256_sub_pd(x, _mm256_set1_pd(a.x0)), _mm256_set1_pd(a.h));
            let above = _mm256_cmp_pd::<_CMP_GT_OQ>(u, _mm256_setzero_pd());
            _mm256_and_pd(above, _mm256_min_pd(u, _mm256_set1_pd((a.n - 1) as f64)))
        }
    }

    /// Whole non-negative lanes (below 2³¹) as indices.
    #[inline(always)]
    fn indices(x: __m256d) -> [usize; 4] {
        // SAFETY: compiled inside kd4 (AVX2 + FMA); __m128i is four i32, here whole numbers in
        // [0, 2³¹).
        let i = unsafe { core::mem::transmute::<__m128i, [u32; 4]>(_mm256_cvttpd_epi32(x)) };
        [i[0] as usize, i[1] as usize, i[2] as usize, i[3] as usize]
    }

    /// The lanes of a vector.
    #[inline(always)]
    fn lanes(x: __m256d) -> A4 {
        // SAFETY: __m256d is four f64.
        unsafe { core::mem::transmute::<__m256d, A4>(x) }
    }

    /// The 4×4 transpose: lane l of the result is `[x[0][l], x[1][l], x[2][l], x[3][l]]`.
    #[inline(always)]
    fn transpose([a, b, c, d]: [__m256d; 4]) -> [__m256d; 4] {
        // SAFETY: compiled inside kd4 (AVX2 + FMA).
        unsafe {
            let (ab_lo, ab_hi) = (_mm256_unpacklo_pd(a, b), _mm256_unpackhi_pd(a, b));
            let (cd_lo, cd_hi) = (_mm256_unpacklo_pd(c, d), _mm256_unpackhi_pd(c, d));
            [
                _mm256_permute2f128_pd::<0x20>(ab_lo, cd_lo),
                _mm256_permute2f128_pd::<0x20>(ab_hi, cd_hi),
                _mm256_permute2f128_pd::<0x31>(ab_lo, cd_lo),
                _mm256_permute2f128_pd::<0x31>(ab_hi, cd_hi),
            ]
        }
    }

    /// The sum of the 4 lanes.
    #[inline(always)]
    fn hsum(x: __m256d) -> f64 {
        // SAFETY: compiled inside kd4 (AVX2 + FMA).
        unsafe {
            let s = _mm_add_pd(_mm256_castpd256_pd128(x), _mm256_extractf128_pd::<1>(x));
            _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)))
        }
    }

    /// `[Σ_b w[b]·r_a[b] for a in 0..4]` (four dot products of rows with one weight vector).
    #[inline(always)]
    fn dots([r0, r1, r2, r3]: [__m256d; 4], w: __m256d) -> __m256d {
        // SAFETY: compiled inside kd4 (AVX2 + FMA).
        unsafe {
            let h01 = _mm256_hadd_pd(_mm256_mul_pd(r0, w), _mm256_mul_pd(r1, w));
            let h23 = _mm256_hadd_pd(_mm256_mul_pd(r2, w), _mm256_mul_pd(r3, w));
            _mm256_add_pd(
                _mm256_permute2f128_pd::<0x20>(h01, h23),
                _mm256_permute2f128_pd::<0x31>(h01, h23),
            )
        }
    }

    /// eˣ of 4 lanes to a few ulp: x = n ln 2 + r with |r| ≤ ln 2/2 (ln 2 in two parts), e^r by
    /// its Taylor series to r¹²/12! (truncation below 1.1e-16 relative), times 2ⁿ through the
    /// exponent bits; 0 below −708 (e⁻⁷⁰⁸ ≈ 3e-308: no subnormal results), +∞ above 709 (a
    /// ρ_dd there would overflow anyway), NaN as NaN.
    #[inline(always)]
    fn exp(x: __m256d) -> __m256d {
        const LN2_HI: f64 = 0.693_147_180_369_123_8;
        const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
        // SAFETY: compiled inside kd4 (AVX2 + FMA).
        unsafe {
            let clamped = _mm256_min_pd(
                _mm256_max_pd(x, _mm256_set1_pd(-708.0)),
                _mm256_set1_pd(709.0),
            );
            let n = _mm256_round_pd::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(
                _mm256_mul_pd(clamped, _mm256_set1_pd(core::f64::consts::LOG2_E)),
            );
            let r = _mm256_fnmadd_pd(n, _mm256_set1_pd(LN2_HI), clamped);
            let r = _mm256_fnmadd_pd(n, _mm256_set1_pd(LN2_LO), r);
            // Horner from 1/12! down to 1.
            let mut p = _mm256_set1_pd(1.0 / 479_001_600.0);
            for c in [
                1.0 / 39_916_800.0,
                1.0 / 3_628_800.0,
                1.0 / 362_880.0,
                1.0 / 40_320.0,
                1.0 / 5_040.0,
                1.0 / 720.0,
                1.0 / 120.0,
                1.0 / 24.0,
                1.0 / 6.0,
                0.5,
                1.0,
                1.0,
            ] {
                p = _mm256_fmadd_pd(p, r, _mm256_set1_pd(c));
            }
            // 2ⁿ for n in [−1022, 1023]: (n + 1023) << 52.
            let bits = _mm256_slli_epi64::<52>(_mm256_add_epi64(
                _mm256_cvtepi32_epi64(_mm256_cvtpd_epi32(n)),
                _mm256_set1_epi64x(1023),
            ));
            let y = _mm256_mul_pd(p, _mm256_castsi256_pd(bits));
            // Beyond the clamps: 0 below, +∞ above, NaN kept.
            let below = _mm256_cmp_pd::<_CMP_LT_OQ>(x, _mm256_set1_pd(-708.0));
            let above = _mm256_cmp_pd::<_CMP_GT_OQ>(x, _mm256_set1_pd(709.0));
            let y = _mm256_andnot_pd(below, y);
            let y = _mm256_blendv_pd(y, _mm256_set1_pd(f64::INFINITY), above);
            let nan = _mm256_cmp_pd::<_CMP_UNORD_Q>(x, x);
            _mm256_blendv_pd(y, x, nan)
        }
    }

    /// The mean over 4 wavelengths of a table `rows[j][i]` bilinear in (j = (λ − lo)·per_nm,
    /// i + t): λ clamped to [lo, hi] (NaN as lo), j to [0, rows.len() − 2], t ∈ [0, 1] and
    /// i + 1 < N given. `None` for a table of fewer than 2 rows.
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn bilinear_mean4<const N: usize>(
        rows: &[[f64; N]],
        (lo, hi): (f64, f64),
        per_nm: f64,
        (i, t): (usize, f64),
        w: A4,
    ) -> Option<f64> {
        if rows.len() < 2 || i + 1 >= N {
            return None;
        }
        let x = clamped((lo, hi), w);
        let u = _mm256_mul_pd(_mm256_sub_pd(x, _mm256_set1_pd(lo)), _mm256_set1_pd(per_nm));
        let u = _mm256_max_pd(u, _mm256_setzero_pd());
        let j = _mm256_min_pd(_mm256_floor_pd(u), _mm256_set1_pd((rows.len() - 2) as f64));
        let s = _mm256_min_pd(_mm256_sub_pd(u, j), _mm256_set1_pd(1.0));
        let j = indices(j);
        // At each lane's two rows, the value at i + t.
        let at = |r: &[f64; N]| (1.0 - t) * r[i] + t * r[i + 1];
        let a = _mm256_setr_pd(
            at(&rows[j[0]]),
            at(&rows[j[1]]),
            at(&rows[j[2]]),
            at(&rows[j[3]]),
        );
        let b = _mm256_setr_pd(
            at(&rows[j[0] + 1]),
            at(&rows[j[1] + 1]),
            at(&rows[j[2] + 1]),
            at(&rows[j[3] + 1]),
        );
        let v = _mm256_fmadd_pd(s, _mm256_sub_pd(b, a), a);
        Some(0.25 * hsum(v))
    }

    /// [`exp`] of 4 lanes (for tests).
    #[cfg(test)]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn exp4(x: A4) -> A4 {
        lanes(exp(_mm256_setr_pd(x[0], x[1], x[2], x[3])))
    }

    /// Four f32 of `table` from `at` as f64.
    ///
    /// # Safety
    /// `at + 4 <= table.len()`; compiled inside kd4.
    #[inline(always)]
    unsafe fn row4(table: &[f32], at: usize) -> __m256d {
        // SAFETY: the caller's bound.
        unsafe { _mm256_cvtps_pd(_mm_loadu_ps(table.as_ptr().add(at))) }
    }

    /// [Φ_s, Φ_p, Φ_s, Φ_p] of one wavelength and direction, the sums of its two halves: the λ
    /// rows from `first` with weights `wl`, each a vector of its 4 cos θ₀ nodes times `c`.
    ///
    /// # Safety
    /// Rows `first + a·n` for a in 0..4 must hold 4 nodes of `phi`; compiled inside kd4.
    #[inline(always)]
    unsafe fn factor(phi: &[[f32; 2]], n: usize, first: usize, c: &CosWeights, wl: A4) -> __m128 {
        // SAFETY: the caller's bound: 4 nodes of 8 bytes from first + a·n.
        unsafe {
            let mut acc = _mm256_setzero_ps();
            for (a, &w) in wl.iter().enumerate() {
                let x = _mm256_loadu_ps(phi.as_ptr().add(first + a * n).cast::<f32>());
                acc = _mm256_fmadd_ps(_mm256_set1_ps(w as f32), _mm256_mul_ps(x, c.w), acc);
            }
            _mm_add_ps(_mm256_castps256_ps128(acc), _mm256_extractf128_ps::<1>(acc))
        }
    }

    /// The wavelengths clamped to [lo, hi] (NaN as lo, as [`super::clamp_wavelength`]) as a
    /// vector.
    #[inline(always)]
    fn clamped((lo, hi): (f64, f64), w: A4) -> __m256d {
        // SAFETY: compiled inside kd4, kr4 or bilinear_mean4 (AVX2 + FMA).
        unsafe {
            let x = _mm256_setr_pd(w[0], w[1], w[2], w[3]);
            let inside = _mm256_cmp_pd::<_CMP_GE_OQ>(x, _mm256_set1_pd(lo));
            _mm256_blendv_pd(
                _mm256_set1_pd(lo),
                _mm256_min_pd(x, _mm256_set1_pd(hi)),
                inside,
            )
        }
    }

    /// The λ weights of 4 wavelengths ([`Wavelengths::weights`]): the cubic nodes and weights,
    /// and the linear nodes with the weights of each and the next.
    #[inline(always)]
    fn lambda4(lam: &Wavelengths, w: A4) -> (Cubic4, ([usize; 4], __m256d, __m256d)) {
        let u = position(&lam.axis, clamped(lam.range_nm, w));
        // SAFETY: compiled inside kd4 or kr4 (AVX2 + FMA).
        unsafe {
            let fl = _mm256_min_pd(_mm256_floor_pd(u), _mm256_set1_pd((lam.axis.n - 2) as f64));
            let tl = _mm256_sub_pd(u, fl);
            let linear = (indices(fl), _mm256_sub_pd(_mm256_set1_pd(1.0), tl), tl);
            (cubic_at(&lam.axis, u), linear)
        }
    }

    /// k_r(ωo) at 4 wavelengths from the factor table ([`FilmFactors::kr_at`], its sums in
    /// another order), or `None` if a row falls outside the table (never, as built).
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn kr4(factors: &FilmFactors, (first, wc): (usize, A4), w: A4) -> Option<A4> {
        let cn = factors.cos.n();
        let ((il, wl), _) = lambda4(&factors.lambda, w);
        let mut at = [0; 4];
        for l in 0..4 {
            at[l] = il[l] * cn + first;
            if at[l] + 3 * cn + 4 > factors.kr.len() {
                return None;
            }
        }
        let p = factors.kr.as_ptr().cast::<f32>();
        for &a in &at {
            for r in 0..4 {
                super::prefetch(p.wrapping_add(a + r * cn));
            }
        }
        let wl = transpose(wl);
        let wc = _mm_setr_ps(wc[0] as f32, wc[1] as f32, wc[2] as f32, wc[3] as f32);
        let mut out = [0.0; 4];
        for l in 0..4 {
            let wl = lanes(wl[l]);
            let mut acc = _mm_setzero_ps();
            for (r, &w) in wl.iter().enumerate() {
                // SAFETY: every row was checked above (4 f32 from at[l] + r·cn).
                let x = unsafe { _mm_loadu_ps(p.add(at[l] + r * cn)) };
                acc = _mm_fmadd_ps(_mm_set1_ps(w as f32), x, acc);
            }
            let d = _mm_mul_ps(acc, wc);
            let d = _mm_add_ps(d, _mm_movehl_ps(d, d));
            let kr = _mm_cvtss_f32(_mm_add_ss(d, _mm_movehdup_ps(d)));
            out[l] = f64::from(kr).clamp(0.0, 1.0);
        }
        Some(out)
    }

    /// f(l, v) = (ρ_dd + ρ_ud)·½ Σ_pol Φ_pol(l) Φ_pol(v) at 4 wavelengths (see the module
    /// docs), or `None` where a lane's series lies outside its table (the caller then takes
    /// the one-wavelength path).
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn kd4(
        seed: &FastSeed,
        factors: &FilmFactors,
        p: &PairTerms,
        light: &CosWeights,
        view: &CosWeights,
        w: A4,
    ) -> Option<A4> {
        let lam = &seed.lambda;
        let (sn, fnc, cn) = (seed.sqrt_a.n, seed.fresnel_cos.n, factors.cos.n());
        // The tables share the λ grid (one build); anything else takes the other path. (Every
        // row read below is checked against its table's length: `fits`.)
        if factors.lambda != *lam || seed.per_lambda.len() != lam.axis.n {
            return None;
        }
        let ((il, wl), (ilin, w0, w1)) = lambda4(lam, w);
        // k and ln k, linear between the nodes (ilin[l] + 1 < nl).
        let pl = &seed.per_lambda;
        let (a0, a1, a2, a3) = (pl[ilin[0]], pl[ilin[1]], pl[ilin[2]], pl[ilin[3]]);
        let (b0, b1, b2, b3) = (
            pl[ilin[0] + 1],
            pl[ilin[1] + 1],
            pl[ilin[2] + 1],
            pl[ilin[3] + 1],
        );
        let k = _mm256_fmadd_pd(
            w0,
            _mm256_setr_pd(a0[1], a1[1], a2[1], a3[1]),
            _mm256_mul_pd(w1, _mm256_setr_pd(b0[1], b1[1], b2[1], b3[1])),
        );
        let ln_k = _mm256_fmadd_pd(
            w0,
            _mm256_setr_pd(a0[2], a1[2], a2[2], a3[2]),
            _mm256_mul_pd(w1, _mm256_setr_pd(b0[2], b1[2], b2[2], b3[2])),
        );
        let ln_g = _mm256_mul_pd(
            _mm256_set1_pd(2.0),
            _mm256_add_pd(ln_k, _mm256_set1_pd(p.ln_sigma_hz)),
        );
        let y = _mm256_mul_pd(k, _mm256_set1_pd(p.half_tau_hxy));
        let ok = _mm256_and_pd(
            _mm256_and_pd(
                _mm256_cmp_pd::<_CMP_GE_OQ>(ln_g, _mm256_set1_pd(LN_G_MIN)),
                _mm256_cmp_pd::<_CMP_LE_OQ>(ln_g, _mm256_set1_pd(seed.ln_g.end())),
            ),
            _mm256_cmp_pd::<_CMP_LE_OQ>(y, _mm256_set1_pd(seed.sqrt_a.end())),
        );
        if _mm256_movemask_pd(ok) != 0b1111 {
            return None;
        }
        let (ig, wg) = cubic(&seed.ln_g, ln_g);
        let (ia, wa) = cubic(&seed.sqrt_a, y);
        let (ic, wc) = p.fresnel_cos;
        // Every row start, checked against its table once (the clamped cells keep them inside).
        let mut series_at = [0; 4];
        let mut fresnel_at = [0; 4];
        let mut light_at = [0; 4];
        let mut view_at = [0; 4];
        let mut fits = true;
        for l in 0..4 {
            series_at[l] = ig[l] * sn + ia[l];
            fresnel_at[l] = ilin[l] * fnc + ic;
            light_at[l] = il[l] * cn + light.first;
            view_at[l] = il[l] * cn + view.first;
            fits &= series_at[l] + 3 * sn + 4 <= seed.series.len()
                && fresnel_at[l] + fnc + 4 <= seed.fresnel.len()
                && light_at[l].max(view_at[l]) + 3 * cn + 4 <= factors.phi.len();
        }
        if !fits {
            return None;
        }
        let fv = factors.phi.as_ptr();
        for l in 0..4 {
            for a in 0..4 {
                let (pl, pv) = (light_at[l] + a * cn, view_at[l] + a * cn);
                super::prefetch(fv.wrapping_add(pl));
                super::prefetch(fv.wrapping_add(pv));
            }
        }
        // Per-lane weight vectors.
        let (wg, wa) = (transpose(wg), transpose(wa));
        let wl = transpose(wl);
        let wcv = _mm256_setr_pd(wc[0], wc[1], wc[2], wc[3]);
        let (w0, w1) = (lanes(w0), lanes(w1));
        let (k, rho_ud) = (lanes(k), seed.uniform_diffuse);
        let zero = _mm_setzero_ps();
        let (mut ln_ds, mut fresnel, mut product) = ([0.0; 4], [0.0; 4], [0.0; 4]);
        for l in 0..4 {
            // SAFETY: `fits` checked every row of these stencils.
            let (ln_d, f0, f1, fl, fv) = unsafe {
                let s = series_at[l];
                let rows = [
                    row4(&seed.series, s),
                    row4(&seed.series, s + sn),
                    row4(&seed.series, s + 2 * sn),
                    row4(&seed.series, s + 3 * sn),
                ];
                let ln_d = hsum(_mm256_mul_pd(dots(rows, wa[l]), wg[l]));
                let f0 = hsum(_mm256_mul_pd(row4(&seed.fresnel, fresnel_at[l]), wcv));
                let f1 = hsum(_mm256_mul_pd(row4(&seed.fresnel, fresnel_at[l] + fnc), wcv));
                let wl = lanes(wl[l]);
                let fl = factor(&factors.phi, cn, light_at[l], light, wl);
                let fv = factor(&factors.phi, cn, view_at[l], view, wl);
                (ln_d, f0, f1, fl, fv)
            };
            // ½ (Φ_s(l) Φ_s(v) + Φ_p(l) Φ_p(v)), each Φ clamped at 0.
            let fold = |x: __m128| _mm_max_ps(_mm_add_ps(x, _mm_movehl_ps(x, x)), zero);
            let m = _mm_mul_pd(_mm_cvtps_pd(fold(fl)), _mm_cvtps_pd(fold(fv)));
            product[l] = 0.5 * _mm_cvtsd_f64(_mm_add_sd(m, _mm_unpackhi_pd(m, m)));
            fresnel[l] = w0[l] * f0 + w1[l] * f1;
            ln_ds[l] = ln_d;
        }
        let series = lanes(exp(_mm256_setr_pd(ln_ds[0], ln_ds[1], ln_ds[2], ln_ds[3])));
        let mut out = [0.0; 4];
        for l in 0..4 {
            let rho = super::rho_of(p.front * k[l] * k[l], series[l], fresnel[l]);
            out[l] = super::finite_nonneg((rho + rho_ud) * product[l]);
        }
        Some(out)
    }
}

#[cfg(all(test, target_arch = "x86_64", feature = "std"))]
mod tests {
    use super::group::exp4;

    /// The 4-lane kernel's eˣ against the standard library's over the whole range ρ_dd's
    /// series takes, and at its edges.
    #[test]
    #[allow(unsafe_code)]
    fn the_vector_exp_is_within_a_few_ulp_of_std() {
        // The kernel runs only on such CPUs (`Isa::detect`); so does this check.
        if !(is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma")) {
            return;
        }
        let mut worst: f64 = 0.0;
        for i in 0..=200_000 {
            let x = -708.0 + 1417.0 * i as f64 / 200_000.0;
            let xs = [x, -x.abs() * 0.001, x * 1e-9, 0.5 * x];
            // SAFETY: the CPU has AVX2 and FMA (checked above).
            let got = unsafe { exp4(xs) };
            for (g, x) in got.iter().zip(xs) {
                let want = x.exp();
                worst = worst.max((g - want).abs() / want);
            }
        }
        assert!(
            worst <= 4.0 * f64::EPSILON,
            "worst relative error {worst:e}"
        );
        // SAFETY: as above.
        let edge = unsafe { exp4([-710.0, f64::NEG_INFINITY, 710.0, f64::NAN]) };
        assert_eq!(edge[..3], [0.0, 0.0, f64::INFINITY]);
        assert!(edge[3].is_nan());
        let one = unsafe { exp4([0.0, -0.0, 1.0, -1.0]) };
        assert_eq!(one[..2], [1.0, 1.0]);
        assert!((one[2] - core::f64::consts::E).abs() <= 2.0 * f64::EPSILON * one[2]);
    }
}
