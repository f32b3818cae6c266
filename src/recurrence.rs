//! The composite reflectivity γ and transmissivity τ of an N-layer film (paper, Eqs. 1–4) and the
//! reflectance and transmittance built from them (Eqs. 5–6).
//!
//! The recurrence runs bottom-up, from the substrate boundary (seed, Eqs. 1–2) to the ambient
//! boundary (Eqs. 3–4). With the branch Im q ≥ 0, |e^{2iβ_j}| ≤ 1, so nothing can overflow however
//! thick or opaque a layer is. A layer whose q_j is near zero (ñ_j ≈ n₀ sin θ₀, the *singular
//! layer*) makes Eqs. 3–4 a 0/0 form; it is evaluated instead by its characteristic matrix, which
//! is regular there (see [`SampledStack`] and `docs/conventions.md`).

mod step;

#[cfg(not(feature = "std"))]
use crate::float::FloatFuncs;
use crate::prelude::*;
use num_complex::Complex64;

pub(crate) use step::{
    Medium, Side, WaveNumbers, cross, cross_reflection, phase_factors, propagate,
};

/// A pair of values for the s (TE, ⊥) and p (TM, ∥) polarizations.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Polarized<T> {
    /// s polarization (electric field perpendicular to the plane of incidence).
    pub s: T,
    /// p polarization (electric field in the plane of incidence).
    pub p: T,
}

impl<T> Polarized<T> {
    /// Both polarizations with the same value.
    pub fn both(value: T) -> Self
    where
        T: Clone,
    {
        Self {
            s: value.clone(),
            p: value,
        }
    }

    /// Applies `f` to each polarization.
    pub fn map<U>(self, mut f: impl FnMut(T) -> U) -> Polarized<U> {
        Polarized {
            s: f(self.s),
            p: f(self.p),
        }
    }
}

impl Polarized<f64> {
    /// The unpolarized value, the mean of s and p (paper, Eq. 5).
    #[inline]
    pub fn unpolarized(&self) -> f64 {
        0.5 * (self.s + self.p)
    }
}

/// The composite amplitudes of a stack: γ (reflectivity) and τ (transmissivity into the substrate).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Amplitudes {
    /// γ_N: reflected / incident electric field amplitude (Eq. 3 at j = 1).
    pub gamma: Polarized<Complex64>,
    /// τ_N: transmitted (in the substrate) / incident electric field amplitude (Eq. 4 at j = 1).
    pub tau: Polarized<Complex64>,
}

/// Reflectance and transmittance of a stack at one angle and wavelength.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Response {
    /// R = |γ|² per polarization (Eq. 5 before averaging).
    pub reflectance: Polarized<f64>,
    /// T = power flux into the substrate / incident flux, per polarization (Eq. 6 for a
    /// transparent substrate; for an absorbing one this is still the flux that enters it).
    pub transmittance: Polarized<f64>,
    /// Whether the substrate absorbs (k > 0) at this wavelength.
    pub substrate_absorbs: bool,
}

impl Response {
    /// Unpolarized reflectance k_r (Eq. 5).
    #[inline]
    pub fn r(&self) -> f64 {
        self.reflectance.unpolarized()
    }

    /// Unpolarized transmittance into the substrate.
    #[inline]
    pub fn t(&self) -> f64 {
        self.transmittance.unpolarized()
    }

    /// Absorptance in the layers, A = 1 − R − T, per polarization (clamped at 0 against rounding).
    #[inline]
    pub fn absorptance(&self) -> Polarized<f64> {
        Polarized {
            s: (1.0 - self.reflectance.s - self.transmittance.s).max(0.0),
            p: (1.0 - self.reflectance.p - self.transmittance.p).max(0.0),
        }
    }

    /// Unpolarized absorptance in the layers.
    #[inline]
    pub fn a(&self) -> f64 {
        self.absorptance().unpolarized()
    }

    /// The paper's k_t (Eq. 6): the unpolarized transmittance for a transparent substrate, and 0
    /// for an absorbing one (a renderer never sees light inside a metal).
    #[inline]
    pub fn kt(&self) -> f64 {
        if self.substrate_absorbs {
            0.0
        } else {
            self.t()
        }
    }
}

/// A layer counts as singular when |q_j| < this × |ñ_j| and its phase is not too absorbing.
const SINGULAR_Q: f64 = 0.1;
/// Above this |Im β| a layer is opaque enough for Eqs. 3–4 to be exact to rounding.
const SINGULAR_MAX_IM_BETA: f64 = 20.0;

/// A stack sampled at one vacuum wavelength: evaluation at any cos θ₀ is infallible and does not
/// allocate.
///
/// # Edge cases
/// `cos_theta` is clamped to [0, 1] (NaN is taken as 0, grazing). At exactly grazing incidence (cos θ₀ = 0) R = 1 and T = 0 for
/// every stack that differs from the ambient medium. A layer with q_j ≈ 0 is evaluated by its
/// characteristic matrix [[cos β, −i sin β / a], [−i a sin β, cos β]] with sin β / q written as
/// k₀d·sinc β (a = q for s, q/ñ² for p), which has no 0/0 at q = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledStack {
    wavelength_nm: f64,
    n0: f64,
    /// Layers 1..N then the substrate.
    media: Vec<Medium>,
}

/// The running state of the recurrence for one polarization in B-form: tangential fields.
#[derive(Clone, Copy)]
struct Fields {
    e: Complex64,
    h: Complex64,
}

impl SampledStack {
    pub(crate) fn from_media(wavelength_nm: f64, n0: f64, media: &[(Complex64, f64)]) -> Self {
        let k0 = 2.0 * core::f64::consts::PI / wavelength_nm;
        let media = media.iter().map(|&(n, d)| Medium::new(n, k0 * d)).collect();
        Self {
            wavelength_nm,
            n0,
            media,
        }
    }

    /// The vacuum wavelength in nm.
    pub fn wavelength_nm(&self) -> f64 {
        self.wavelength_nm
    }

    /// The ambient index n₀.
    pub fn ambient_index(&self) -> f64 {
        self.n0
    }

    /// The number of layers N.
    pub fn layer_count(&self) -> usize {
        self.media.len() - 1
    }

    /// The complex index of layer `j` (1..=N) or of the substrate (`j = N + 1`).
    ///
    /// # Panics
    /// If `j` is 0 or greater than N + 1.
    pub fn index(&self, j: usize) -> Complex64 {
        self.media[j - 1].n
    }

    /// The thickness of layer `j` (1..=N) in nm.
    ///
    /// # Panics
    /// If `j` is 0 or greater than N.
    pub fn thickness_nm(&self, j: usize) -> f64 {
        assert!(j >= 1 && j < self.media.len(), "layer {j} out of range");
        self.media[j - 1].k0d * self.wavelength_nm / (2.0 * core::f64::consts::PI)
    }

    /// k₀·d_j = 2π d_j/λ of layer `j` (1..=N) exactly as the recurrence uses it (0 for j = N + 1).
    pub(crate) fn phase_thickness(&self, j: usize) -> f64 {
        self.media[j - 1].k0d
    }

    /// Layers 1..N then the substrate, exactly as the recurrence uses them.
    pub(crate) fn media(&self) -> &[Medium] {
        &self.media
    }

    /// The Snell invariant s = n₀ sin θ₀ and q₀ = n₀ cos θ₀ for a clamped cos θ₀.
    #[inline]
    fn invariants(&self, cos_theta: f64) -> (f64, f64) {
        // Clamp to [0, 1]; NaN counts as grazing (0) so that no input can produce a NaN.
        let c = if cos_theta >= 0.0 {
            cos_theta.min(1.0)
        } else {
            0.0
        };
        let sin = ((1.0 - c) * (1.0 + c)).sqrt();
        (self.n0 * sin, self.n0 * c)
    }

    /// γ and τ for both polarizations at incidence cos θ₀ in the ambient medium (Eqs. 1–4).
    pub fn amplitudes(&self, cos_theta: f64) -> Amplitudes {
        let (s, q0) = self.invariants(cos_theta);
        self.amplitudes_at(s, q0)
    }

    /// γ and τ given the Snell invariant s and q₀ = n₀ cos θ₀ (s² + q₀² = n₀²).
    pub(crate) fn amplitudes_at(&self, s: f64, q0: f64) -> Amplitudes {
        self.run::<true>(s, q0)
    }

    /// Unpolarized-ready reflectances R_s, R_p only: τ is not formed at all, which makes this
    /// cheaper than [`SampledStack::evaluate`], whose R it equals bit for bit (γ is the same
    /// arithmetic either way, Eqs. 1–3).
    pub fn reflectance(&self, cos_theta: f64) -> Polarized<f64> {
        let (s, q0) = self.invariants(cos_theta);
        let a = self.run::<false>(s, q0);
        a.gamma.map(|g| g.norm_sqr().clamp(0.0, 1.0))
    }

    /// The recurrence (Eqs. 1–4), bottom-up; with `WITH_TAU = false` τ is not formed and is left
    /// at one.
    #[inline]
    fn run<const WITH_TAU: bool>(&self, s: f64, q0: f64) -> Amplitudes {
        let one = Complex64::new(1.0, 0.0);
        let zero = Complex64::new(0.0, 0.0);
        let last = self.media.len() - 1;
        let sub = self.media[last];
        let wave = WaveNumbers::new(self.n0, s, q0);
        // Medium "lo" (initially the substrate) with its q.
        let mut lo = Side::of(sub, wave.q(sub.n));
        // G: up/down amplitude ratio at the top of medium lo; T: substrate / down amplitude there.
        let mut g = Polarized::both(zero);
        let mut t = Polarized::both(one);
        // B-form (characteristic matrix) state while inside a run of singular layers.
        let mut fields: Option<(Polarized<Fields>, Polarized<Complex64>, Complex64)> = None;

        for j in (0..last).rev() {
            let m = self.media[j];
            if m.k0d == 0.0 {
                // A zero-thickness layer is absent: skipping it makes that exact (crossing into
                // and out of it by Eqs. 3–4 costs digits, e.g. ~1e-8 in T for a 0 nm metal layer
                // between index-matched media at cos θ₀ = 1e-9).
                continue;
            }
            let hi = Side::of(m, wave.q(m.n));
            let beta = hi.q * m.k0d;
            if hi.q.norm_sqr() < SINGULAR_Q * SINGULAR_Q * m.n.norm_sqr()
                && beta.im.abs() < SINGULAR_MAX_IM_BETA
            {
                let (mut f, t_entry, n_entry) = fields
                    .take()
                    .unwrap_or_else(|| (enter_fields(g, lo.q, lo.n2), t, lo.n));
                apply_layer_matrix(&mut f, hi.q, m.n2, m.k0d, beta);
                let t_entry = rescale::<WITH_TAU>(&mut f, t_entry);
                fields = Some((f, t_entry, n_entry));
            } else {
                let (gamma, tau) = match fields.take() {
                    Some((f, t_entry, n_entry)) => exit_fields::<WITH_TAU>(f, t_entry, n_entry, hi),
                    None => cross::<WITH_TAU>(hi, lo, g, t),
                };
                // Propagate through layer j to its top.
                (g, t) = propagate::<WITH_TAU>(gamma, tau, beta);
            }
            lo = hi;
        }
        let top = Side::ambient(self.n0, q0);
        let (gamma, tau) = match fields {
            Some((f, t_entry, n_entry)) => exit_fields::<WITH_TAU>(f, t_entry, n_entry, top),
            None => cross::<WITH_TAU>(top, lo, g, t),
        };
        Amplitudes { gamma, tau }
    }

    /// Reflectance and transmittance at incidence cos θ₀ (Eqs. 5–6 per polarization).
    pub fn evaluate(&self, cos_theta: f64) -> Response {
        let (s, q0) = self.invariants(cos_theta);
        let a = self.amplitudes_at(s, q0);
        self.response_from(&a, s, q0)
    }

    /// Energies from amplitudes: R = |γ|², T_s = Re q_B /q₀ |τ_s|², T_p = Re(q_B ñ_B*/ñ_B)/q₀ |τ_p|².
    pub(crate) fn response_from(&self, a: &Amplitudes, s: f64, q0: f64) -> Response {
        let sub = self.media[self.media.len() - 1];
        let q_sub = WaveNumbers::new(self.n0, s, q0).q(sub.n);
        let (fs, fp) = if q0 > 0.0 {
            let fs = q_sub.re / q0;
            let fp = (q_sub * sub.n.conj() / sub.n).re / q0;
            (fs.max(0.0), fp.max(0.0))
        } else {
            (0.0, 0.0)
        };
        let clamp01 = |x: f64| x.clamp(0.0, 1.0);
        Response {
            reflectance: Polarized {
                s: clamp01(a.gamma.s.norm_sqr()),
                p: clamp01(a.gamma.p.norm_sqr()),
            },
            transmittance: Polarized {
                s: clamp01(fs * a.tau.s.norm_sqr()),
                p: clamp01(fp * a.tau.p.norm_sqr()),
            },
            substrate_absorbs: sub.n.im > 0.0,
        }
    }
}

/// The admittance-like quantity a with r = (a₁ − a₂)/(a₁ + a₂): q for s, q/ñ² for p.
#[inline]
fn admittances(q: Complex64, n2: Complex64) -> Polarized<Complex64> {
    Polarized { s: q, p: q / n2 }
}

/// Tangential fields at the top of medium lo from its up/down ratio G (per unit down amplitude).
fn enter_fields(g: Polarized<Complex64>, q_lo: Complex64, n2_lo: Complex64) -> Polarized<Fields> {
    let a = admittances(q_lo, n2_lo);
    let one = Complex64::new(1.0, 0.0);
    Polarized {
        s: Fields {
            e: one + g.s,
            h: a.s * (one - g.s),
        },
        p: Fields {
            e: one + g.p,
            h: a.p * (one - g.p),
        },
    }
}

/// Carries tangential fields from the bottom to the top of a layer with its characteristic matrix.
fn apply_layer_matrix(
    f: &mut Polarized<Fields>,
    q: Complex64,
    n2: Complex64,
    k0d: f64,
    beta: Complex64,
) {
    let i = Complex64::new(0.0, 1.0);
    let (sin, cos) = (beta.sin(), beta.cos());
    // sin β / q = k₀d · sinc β, regular at q = 0.
    let sin_over_q = k0d * sinc(beta);
    let q_sin = q * sin;
    let step = |f: &mut Fields, sin_over_a: Complex64, a_sin: Complex64| {
        let e = cos * f.e - i * sin_over_a * f.h;
        let h = -i * a_sin * f.e + cos * f.h;
        *f = Fields { e, h };
    };
    step(&mut f.s, sin_over_q, q_sin);
    step(&mut f.p, n2 * sin_over_q, q_sin / n2);
}

/// Keeps the tangential fields of a run of singular layers of order one.
///
/// Each evanescent layer of the run can grow E and H by up to e^{|Im β|} (< e^20), so a long run
/// overflows, and |aE + H|² inside the final complex division overflows already past ~1e154.
/// Dividing E and H by a power of two m (exact) and the carried τ by the same m leaves
/// Γ = (aE − H)/(aE + H) and τ = 2a/(aE + H)·t_entry unchanged. With `WITH_TAU = false` the
/// carried τ is returned as it came.
fn rescale<const WITH_TAU: bool>(
    f: &mut Polarized<Fields>,
    t: Polarized<Complex64>,
) -> Polarized<Complex64> {
    let step = |f: &mut Fields, t: Complex64| {
        let parts = [f.e.re, f.e.im, f.h.re, f.h.im];
        let m = parts.iter().fold(0.0_f64, |acc, x| acc.max(x.abs()));
        if !(m > 0.0 && m.is_finite()) {
            return t;
        }
        let scale = (-m.log2().floor()).exp2();
        f.e *= scale;
        f.h *= scale;
        if WITH_TAU { t * scale } else { t }
    };
    Polarized {
        s: step(&mut f.s, t.s),
        p: step(&mut f.p, t.p),
    }
}

/// Converts tangential fields at a boundary into γ, τ seen from the medium above it ("hi").
///
/// Γ = (a E − H)/(a E + H); the down amplitude there is (a E + H)/(2a) per unit of the amplitude
/// where the fields were entered (`t_entry` carries that on to the substrate); for p the field
/// quantity is H, so the electric amplitude ratio gains ñ_hi/ñ_entry. With `WITH_TAU = false` τ
/// is not formed and `t_entry` is returned as it came.
fn exit_fields<const WITH_TAU: bool>(
    f: Polarized<Fields>,
    t_entry: Polarized<Complex64>,
    n_entry: Complex64,
    hi: Side,
) -> (Polarized<Complex64>, Polarized<Complex64>) {
    let a = admittances(hi.q, hi.n2);
    let zero = Complex64::new(0.0, 0.0);
    let step = |f: Fields, a: Complex64, t: Complex64| {
        let den = a * f.e + f.h;
        if den == zero {
            (zero, t)
        } else {
            let inv = 1.0 / den;
            let tau = if WITH_TAU { 2.0 * a * inv * t } else { t };
            ((a * f.e - f.h) * inv, tau)
        }
    };
    let (gs, ts) = step(f.s, a.s, t_entry.s);
    let (gp, tp) = step(f.p, a.p, t_entry.p);
    let tp = if WITH_TAU { tp * hi.n / n_entry } else { tp };
    (Polarized { s: gs, p: gp }, Polarized { s: ts, p: tp })
}

/// sin z / z, with its Taylor series near 0.
fn sinc(z: Complex64) -> Complex64 {
    if z.norm_sqr() < 1e-4 {
        let z2 = z * z;
        // 1 − z²/6 + z⁴/120 − z⁶/5040 (next term < 3e-21 for |z| < 1e-2).
        Complex64::new(1.0, 0.0)
            - z2 / 6.0
                * (Complex64::new(1.0, 0.0) - z2 / 20.0 * (Complex64::new(1.0, 0.0) - z2 / 42.0))
    } else {
        z.sin() / z
    }
}

/// A stack sampled on a wavelength grid: the batch entry point.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectralPlan {
    samples: Vec<SampledStack>,
    /// The batch kernel's per-wavelength plans (see [`crate::kernel`]).
    pub(crate) kernel: crate::kernel::GridPlan,
}

impl SpectralPlan {
    pub(crate) fn new(samples: Vec<SampledStack>) -> Self {
        let kernel = crate::kernel::GridPlan::new(&samples);
        Self { samples, kernel }
    }

    /// The sampled wavelengths in nm.
    pub fn wavelengths_nm(&self) -> impl ExactSizeIterator<Item = f64> + '_ {
        self.samples.iter().map(|s| s.wavelength_nm)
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
        crate::kernel::evaluate_into(self, cos_theta, out)
    }

    /// Evaluates the whole grid into a new vector (wavelength-major, as [`SpectralPlan::evaluate_into`]).
    pub fn evaluate(&self, cos_theta: &[f64]) -> Vec<Response> {
        let mut out = vec![Response::default(); self.samples.len() * cos_theta.len()];
        self.evaluate_into(cos_theta, &mut out);
        out
    }
}
