//! What a caller prepares once and evaluates many times: [`SpectralPlan`], a stack sampled on a
//! wavelength grid, with the batch kernel's per-wavelength plans, and the options of an explicit
//! kernel call ([`KernelOptions`]). This module sits above both the scalar recurrence
//! ([`crate::recurrence`]) and the kernel ([`crate::kernel`]) and calls them; neither knows it.

use crate::kernel::{self, GridPlan, Isa, Model, ModelledLayers, Precision, Sink};
use crate::prelude::*;
use crate::recurrence::{Response, Response32, SampledStack};
use crate::{Polarized, Result};

/// Options of an explicit kernel evaluation ([`SpectralPlan::evaluate_with`] and friends).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct KernelOptions {
    /// The instruction set to run.
    pub isa: Isa,
    /// Which layers to model.
    pub model: Model,
}

impl Default for KernelOptions {
    /// The detected instruction set and [`Model::Minimal`].
    fn default() -> Self {
        Self {
            isa: Isa::detect(),
            model: Model::Minimal,
        }
    }
}

/// A stack sampled on a wavelength grid: the batch entry point.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectralPlan {
    samples: Vec<SampledStack>,
    /// The batch kernel's per-wavelength plans (see [`crate::kernel`]).
    kernel: GridPlan,
}

impl SpectralPlan {
    pub(crate) fn new(samples: Vec<SampledStack>) -> Self {
        let kernel = GridPlan::new(&samples);
        Self { samples, kernel }
    }

    /// The sampled wavelengths in nm.
    pub fn wavelengths_nm(&self) -> impl ExactSizeIterator<Item = f64> + '_ {
        self.samples.iter().map(SampledStack::wavelength_nm)
    }

    /// The number of wavelengths.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether the plan has no wavelengths.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// The stack at the `i`-th wavelength.
    pub fn samples(&self) -> &[SampledStack] {
        &self.samples
    }

    /// Evaluates every (wavelength, angle) pair into `out`, wavelength-major:
    /// `out[iw * cos_theta.len() + ia]` is wavelength `iw` at `cos_theta[ia]`. Does not allocate.
    ///
    /// Runs the batch kernel ([`crate::kernel`]) on the best instruction set of this CPU; lanes
    /// where the kernel is not exact to rounding (near-singular layers, huge phases, grazing
    /// incidence, non-finite input) are computed by [`SampledStack::evaluate`], and the rest agree
    /// with it to ≤ 1e-13.
    ///
    /// # Panics
    /// If `out.len() != self.len() * cos_theta.len()`.
    pub fn evaluate_into(&self, cos_theta: &[f64], out: &mut [Response]) {
        self.run_cached(cos_theta, out)
    }

    /// Evaluates the whole grid into a new vector (wavelength-major, as [`SpectralPlan::evaluate_into`]).
    pub fn evaluate(&self, cos_theta: &[f64]) -> Vec<Response> {
        let mut out = vec![Response::default(); self.samples.len() * cos_theta.len()];
        self.evaluate_into(cos_theta, &mut out);
        out
    }
}

impl SpectralPlan {
    /// How many layers the batch kernel models at wavelength `index` (see [`Model::Minimal`]).
    ///
    /// # Panics
    /// If `index >= self.len()`.
    pub fn modelled_layers(&self, index: usize) -> ModelledLayers {
        self.kernel.modelled_layers(index)
    }

    /// [`SpectralPlan::evaluate_into`] with an explicit instruction set and model (for
    /// verification and benchmarks; [`Model::Complete`] builds plans, so it allocates).
    ///
    /// # Errors
    /// [`crate::Error::InvalidParameter`] if this CPU lacks `options.isa`.
    ///
    /// # Panics
    /// If `out.len() != self.len() * cos_theta.len()`.
    pub fn evaluate_with(
        &self,
        cos_theta: &[f64],
        out: &mut [Response],
        options: &KernelOptions,
    ) -> Result<()> {
        self.run_with(cos_theta, out, options)
    }

    /// Reflectance only (s and p), wavelength-major as [`SpectralPlan::evaluate_into`]: skips τ
    /// and T, and stops at an opaque layer (see the module docs of [`crate::kernel`]). Does not allocate.
    ///
    /// # Panics
    /// If `out.len() != self.len() * cos_theta.len()`.
    pub fn reflectance_into(&self, cos_theta: &[f64], out: &mut [Polarized<f64>]) {
        self.run_cached(cos_theta, out)
    }

    /// [`SpectralPlan::reflectance_into`] with explicit options.
    ///
    /// # Errors
    /// [`crate::Error::InvalidParameter`] if this CPU lacks `options.isa`.
    ///
    /// # Panics
    /// If `out.len() != self.len() * cos_theta.len()`.
    pub fn reflectance_with(
        &self,
        cos_theta: &[f64],
        out: &mut [Polarized<f64>],
        options: &KernelOptions,
    ) -> Result<()> {
        self.run_with(cos_theta, out, options)
    }

    /// R and T in f32 arithmetic (for renderers): about twice the f64 throughput, with an error
    /// against f64 of order 1e-5 in R and T for stacks of a few µm (it grows with the total
    /// phase thickness; measured in `docs/performance.md`). Masked lanes fall back to the
    /// f64 scalar path. Wavelength-major as [`SpectralPlan::evaluate_into`]. Does not allocate.
    ///
    /// # Panics
    /// If `out.len() != self.len() * cos_theta.len()`.
    pub fn evaluate_f32_into(&self, cos_theta: &[f32], out: &mut [Response32]) {
        self.run_cached(cos_theta, out)
    }

    /// [`SpectralPlan::evaluate_f32_into`] with explicit options.
    ///
    /// # Errors
    /// [`crate::Error::InvalidParameter`] if this CPU lacks `options.isa`.
    ///
    /// # Panics
    /// If `out.len() != self.len() * cos_theta.len()`.
    pub fn evaluate_f32_with(
        &self,
        cos_theta: &[f32],
        out: &mut [Response32],
        options: &KernelOptions,
    ) -> Result<()> {
        self.run_with(cos_theta, out, options)
    }

    /// Reflectance only, in f32 (see [`SpectralPlan::reflectance_into`] and
    /// [`SpectralPlan::evaluate_f32_into`]).
    ///
    /// # Panics
    /// If `out.len() != self.len() * cos_theta.len()`.
    pub fn reflectance_f32_into(&self, cos_theta: &[f32], out: &mut [Polarized<f32>]) {
        self.run_cached(cos_theta, out)
    }

    /// [`SpectralPlan::evaluate_into`] on all of rayon's threads (rows, or blocks of angles when
    /// there are few rows, per task). Results are identical to the single-threaded call.
    ///
    /// # Panics
    /// If `out.len() != self.len() * cos_theta.len()`.
    #[cfg(feature = "rayon")]
    pub fn par_evaluate_into(&self, cos_theta: &[f64], out: &mut [Response]) {
        self.run_par(cos_theta, out)
    }

    /// [`SpectralPlan::reflectance_into`] on all of rayon's threads.
    ///
    /// # Panics
    /// If `out.len() != self.len() * cos_theta.len()`.
    #[cfg(feature = "rayon")]
    pub fn par_reflectance_into(&self, cos_theta: &[f64], out: &mut [Polarized<f64>]) {
        self.run_par(cos_theta, out)
    }

    /// [`SpectralPlan::evaluate_f32_into`] on all of rayon's threads.
    ///
    /// # Panics
    /// If `out.len() != self.len() * cos_theta.len()`.
    #[cfg(feature = "rayon")]
    pub fn par_evaluate_f32_into(&self, cos_theta: &[f32], out: &mut [Response32]) {
        self.run_par(cos_theta, out)
    }
}

impl SpectralPlan {
    /// # Panics
    /// If `out` is not `self.len() * angles` long.
    fn check_len(&self, angles: usize, out: usize) {
        assert_eq!(
            out,
            self.len() * angles,
            "output length must be wavelengths × angles"
        );
    }

    /// The grid on the detected instruction set with the cached plans (no allocation).
    fn run_cached<F: Precision, O: Sink<F>>(&self, cos: &[F], out: &mut [O]) {
        self.check_len(cos.len(), out.len());
        kernel::run(
            &self.kernel,
            &self.samples,
            cos,
            out,
            Isa::detect(),
            Model::Minimal,
        );
    }

    fn run_with<F: Precision, O: Sink<F>>(
        &self,
        cos: &[F],
        out: &mut [O],
        options: &KernelOptions,
    ) -> Result<()> {
        let isa = kernel::checked_isa(options.isa)?;
        self.check_len(cos.len(), out.len());
        kernel::run(&self.kernel, &self.samples, cos, out, isa, options.model);
        Ok(())
    }

    #[cfg(feature = "rayon")]
    fn run_par<F: Precision, O: Sink<F>>(&self, cos: &[F], out: &mut [O]) {
        self.check_len(cos.len(), out.len());
        kernel::run_par(&self.kernel, &self.samples, cos, out);
    }
}
