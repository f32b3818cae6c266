//! The composite reflectivity γ and transmissivity τ of an N-layer film (paper, Eqs. 1–4) and the
//! reflectance and transmittance built from them (Eqs. 5–6).
//!
//! The recurrence runs bottom-up, from the substrate boundary (seed, Eqs. 1–2) to the ambient
//! boundary (Eqs. 3–4). With the branch Im q ≥ 0, |e^{2iβ_j}| ≤ 1, so nothing can overflow however
//! thick or opaque a layer is. A layer whose q_j is near zero (ñ_j ≈ n₀ sin θ₀, the *singular
//! layer*) makes Eqs. 3–4 a 0/0 form; it is evaluated instead by its characteristic matrix, which
//! is regular there, and so is an optically thin layer (|β| < 1e-2, where Eqs. 3–4 lose digits to
//! r ≈ ±1 at both boundaries; see [`SampledStack`], `step::is_singular` and
//! `docs/conventions.md`).

#[cfg(not(feature = "std"))]
use crate::float::FloatFuncs;
use crate::prelude::*;
use num_complex::Complex64;

use crate::Polarized;
use crate::step::{self, Absent, Cx, Exact, Incidence, Medium};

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

/// The unpolarized and derived quantities of a response type in precision `$f`.
macro_rules! response_methods {
    ($name:ident, $f:ty) => {
        impl $name {
            /// Unpolarized reflectance k_r (Eq. 5).
            #[inline]
            pub fn r(&self) -> $f {
                self.reflectance.unpolarized()
            }

            /// Unpolarized flux into the substrate / incident flux — also when the substrate
            /// absorbs, where that light never comes out again. A renderer wants `kt()` (the
            /// paper's k_t, 0 on an absorbing substrate); energy balances (R + T + A = 1) want
            /// this.
            #[inline]
            pub fn t_into_substrate(&self) -> $f {
                self.transmittance.unpolarized()
            }

            /// Absorptance in the layers, A = 1 − R − T, per polarization (clamped at 0 against
            /// rounding).
            #[inline]
            pub fn absorptance(&self) -> Polarized<$f> {
                Polarized {
                    s: (1.0 - self.reflectance.s - self.transmittance.s).max(0.0),
                    p: (1.0 - self.reflectance.p - self.transmittance.p).max(0.0),
                }
            }

            /// Unpolarized absorptance in the layers.
            #[inline]
            pub fn a(&self) -> $f {
                self.absorptance().unpolarized()
            }

            /// The paper's k_t (Eq. 6), what a renderer transmits: the unpolarized transmittance
            /// for a transparent substrate, and 0 for an absorbing one (a renderer never sees
            /// light inside a metal). `t_into_substrate()` is the flux that enters either kind.
            #[inline]
            pub fn kt(&self) -> $f {
                if self.substrate_absorbs {
                    0.0
                } else {
                    self.t_into_substrate()
                }
            }
        }
    };
}

response_methods!(Response, f64);
response_methods!(Response32, f32);

/// Reflectance and transmittance in f32, for renderers (`SpectralPlan::evaluate_f32_into`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Response32 {
    /// R = |γ|² per polarization.
    pub reflectance: Polarized<f32>,
    /// T per polarization (flux into the substrate / incident flux, as [`Response::transmittance`]).
    pub transmittance: Polarized<f32>,
    /// Whether the substrate absorbs at this wavelength.
    pub substrate_absorbs: bool,
}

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
    /// Layers 1..N then the substrate, with the boundary data of each ([`step::media`]).
    media: Vec<Medium<f64>>,
}

/// The running state of the recurrence for one polarization in B-form: tangential fields.
#[derive(Clone, Copy)]
struct Fields {
    e: Complex64,
    h: Complex64,
}

impl SampledStack {
    /// The stack at `wavelength_nm` from the (ñ, d in nm) of layers 1..N then the substrate,
    /// each looked up fallibly: the first error is returned. Allocates the media only.
    pub(crate) fn try_from_media<E>(
        wavelength_nm: f64,
        n0: f64,
        media: impl ExactSizeIterator<Item = core::result::Result<(Complex64, f64), E>>,
    ) -> core::result::Result<Self, E> {
        let k0 = 2.0 * core::f64::consts::PI / wavelength_nm;
        let pieces = media.map(|m| m.map(|(n, d)| (n, k0 * d)));
        Ok(Self {
            wavelength_nm,
            n0,
            media: step::try_media(n0, pieces, Absent::ZeroThickness)?,
        })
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
        self.media[j - 1].n.into()
    }

    /// The thickness of layer `j` (1..=N) in nm.
    ///
    /// # Panics
    /// If `j` is 0 or greater than N.
    pub fn thickness_nm(&self, j: usize) -> f64 {
        assert!(j >= 1 && j < self.media.len(), "layer {j} out of range");
        self.media[j - 1].k0d * self.wavelength_nm / (2.0 * core::f64::consts::PI)
    }

    /// The real index of the medium directly above the substrate (layer N, or the ambient when
    /// N = 0), which a rough substrate's He–Torrance interface needs transparent.
    ///
    /// # Errors
    /// [`crate::Error::InvalidParameter`] naming that medium if it absorbs at this wavelength.
    pub(crate) fn index_above_rough_substrate(&self) -> crate::Result<f64> {
        let n = self.layer_count();
        let above = if n == 0 {
            Complex64::new(self.n0, 0.0)
        } else {
            self.index(n)
        };
        if above.im == 0.0 {
            return Ok(above.re);
        }
        Err(crate::Error::InvalidParameter {
            what: if n == 0 {
                "ambient".to_string()
            } else {
                format!("layer {n}")
            },
            reason: format!(
                "the medium directly above a rough substrate must be transparent, but k = {} at {} nm",
                above.im, self.wavelength_nm
            ),
        })
    }

    /// (ñ, k₀d) of layers 1..N then the substrate, as given (zero-thickness layers included).
    pub(crate) fn pieces(&self) -> impl ExactSizeIterator<Item = (Complex64, f64)> + '_ {
        self.media.iter().map(|m| (m.n.into(), m.k0d))
    }

    /// k₀·d_j = 2π d_j/λ of layer `j` (1..=N) exactly as the recurrence uses it (0 for j = N + 1).
    pub(crate) fn phase_thickness(&self, j: usize) -> f64 {
        self.media[j - 1].k0d
    }

    /// γ and τ for both polarizations at incidence cos θ₀ in the ambient medium (Eqs. 1–4).
    pub fn amplitudes(&self, cos_theta: f64) -> Amplitudes {
        let (gamma, tau, _) = self.run::<true>(&Incidence::new(self.n0, cos_theta));
        let sub = self.media[self.media.len() - 1].n.into();
        Amplitudes {
            gamma: gamma.map(Complex64::from),
            tau: Polarized {
                s: tau.s.into(),
                p: step::born_wolf_tau(tau.p.into(), self.n0, sub),
            },
        }
    }

    /// Unpolarized-ready reflectances R_s, R_p only: τ is not formed at all, which makes this
    /// cheaper than [`SampledStack::evaluate`], whose R it equals bit for bit (γ is the same
    /// arithmetic either way, Eqs. 1–3).
    pub fn reflectance(&self, cos_theta: f64) -> Polarized<f64> {
        self.energies::<false>(cos_theta).0
    }

    /// Reflectance and transmittance at incidence cos θ₀ (Eqs. 5–6 per polarization).
    pub fn evaluate(&self, cos_theta: f64) -> Response {
        let (reflectance, transmittance) = self.energies::<true>(cos_theta);
        Response {
            reflectance,
            transmittance,
            substrate_absorbs: self.media[self.media.len() - 1].n.im > 0.0,
        }
    }

    /// R and (with `WITH_TAU`) T per polarization (Eqs. 5–6).
    #[inline]
    fn energies<const WITH_TAU: bool>(&self, cos_theta: f64) -> (Polarized<f64>, Polarized<f64>) {
        let inc = Incidence::new(self.n0, cos_theta);
        let (gamma, tau, q_sub) = self.run::<WITH_TAU>(&inc);
        let sub = &self.media[self.media.len() - 1];
        step::energies::<Exact, WITH_TAU>(gamma, tau, q_sub, sub, inc.q0)
    }

    /// The recurrence (Eqs. 1–4) over this stack's media: see [`run_exact`].
    #[inline]
    #[allow(clippy::type_complexity)]
    fn run<const WITH_TAU: bool>(
        &self,
        inc: &Incidence<f64>,
    ) -> (Polarized<Cx<f64>>, Polarized<Cx<f64>>, Cx<f64>) {
        let media = self.media.iter().rev().filter(|m| m.present).copied();
        let (gamma, tau, q_sub, _) = run_exact::<WITH_TAU>(self.n0, inc, media);
        (gamma, tau, q_sub)
    }
}

/// The exact recurrence (Eqs. 1–4), bottom-up, over the present media given substrate first, each
/// with the boundary data of the medium above it ([`step::media`]): Γ at the top, the step's τ
/// (see [`step::cross`]), q of the substrate and the substrate. With `WITH_TAU = false` τ is not
/// formed and is left at one. Allocation-free: any caller that can produce the media one by one
/// (a prepared coating at one wavelength) runs it.
///
/// A run of singular layers ([`step::is_singular`]) is carried by its characteristic matrix in
/// B-form (tangential fields), entered from the medium below the run and left into the medium
/// above it.
///
/// # Panics
/// If `media` is empty (there is always a substrate).
#[inline]
#[allow(clippy::type_complexity)]
pub(crate) fn run_exact<const WITH_TAU: bool>(
    n0: f64,
    inc: &Incidence<f64>,
    media: impl Iterator<Item = Medium<f64>>,
) -> (Polarized<Cx<f64>>, Polarized<Cx<f64>>, Cx<f64>, Medium<f64>) {
    run_exact_seeded::<WITH_TAU>(n0, inc, media, 1.0)
}

/// [`run_exact`] with the reflection at the substrate's boundary scaled by `seed` (the rough
/// specular seed η = r_{N+1}·S1·e^{−g/2} of Eq. 9, `seed` = S1·e^{−g/2} ≤ 1; 1 for a smooth
/// substrate). τ is not meaningful for `seed` ≠ 1.
///
/// Where the medium above the substrate is carried by its characteristic matrix (singular or
/// thin), the fields there are entered from η without forming it: with a, b the admittances of
/// that medium and of the substrate, E ∝ a(1 + seed) + b(1 − seed) and H ∝ a(a(1 − seed) +
/// b(1 + seed)), the fields of 1 + η and a(1 − η) times (a + b), which stay regular where a → 0.
/// With `seed` ≠ 1 a layer of the ambient's index is crossed by Eqs. 3–4 (q = q₀ exactly, so its
/// boundaries with other such media have r = 0 exactly): γ_s can be tiny where the smooth R is
/// not (k_r ~ 1e-31 over a rough metal at cos θ = 6e-17), and the fields of the matrix carry Γ
/// to ~ε absolute, not relative.
#[inline]
#[allow(clippy::type_complexity)]
pub(crate) fn run_exact_seeded<const WITH_TAU: bool>(
    n0: f64,
    inc: &Incidence<f64>,
    mut media: impl Iterator<Item = Medium<f64>>,
    seed: f64,
) -> (Polarized<Cx<f64>>, Polarized<Cx<f64>>, Cx<f64>, Medium<f64>) {
    let (zero, one) = (Cx::new(0.0, 0.0), Cx::new(1.0, 0.0));
    let seeded = seed != 1.0;
    let mut at_substrate = true;
    let sub = media.next().expect("a substrate");
    let mut lo = sub;
    let (q_sub, _) = step::wave_number::<Exact>(lo.real, &lo, inc);
    let mut q_lo = q_sub;
    // G: up/down amplitude ratio at the top of medium lo; T: substrate / down amplitude there.
    let mut g = Polarized::both(zero);
    let mut t = Polarized::both(one);
    // B-form state while inside a run of singular layers: the fields and T where they began.
    let mut fields: Option<(Polarized<Fields>, Polarized<Cx<f64>>)> = None;
    for m in media {
        let (q, q_mag2) = step::wave_number::<Exact>(m.real, &m, inc);
        let beta = q.scale(m.k0d);
        let matched = seeded && m.ambient_index;
        if !matched && step::is_singular(q_mag2, m.eps_abs, m.k0d, beta.im) {
            let (mut f, t_entry) = fields.take().unwrap_or_else(|| {
                if seeded && at_substrate {
                    (seeded_fields(q, m.eps, q_lo, lo.eps, seed), t)
                } else {
                    (enter_fields(g, q_lo, lo.eps), t)
                }
            });
            apply_layer_matrix(&mut f, q.into(), m.eps.into(), m.k0d, beta.into());
            let t_entry = rescale::<WITH_TAU>(&mut f, t_entry);
            fields = Some((f, t_entry));
        } else {
            let (mut gamma, tau) = match fields.take() {
                Some((f, t_entry)) => exit_fields::<WITH_TAU>(f, t_entry, q, m.eps),
                None => step::cross::<Exact, WITH_TAU>(q, q_lo, &lo, g, t),
            };
            if seeded && at_substrate {
                gamma = gamma.map(|x| x.scale(seed));
            }
            let lossy = !m.real || q.im != 0.0;
            (g, t) =
                step::propagate::<Exact, WITH_TAU>(gamma, tau, step::phase::<Exact>(lossy, beta));
        }
        lo = m;
        q_lo = q;
        at_substrate = false;
    }
    let q0 = Cx::new(inc.q0, 0.0);
    let (mut gamma, tau) = match fields {
        Some((f, t_entry)) => exit_fields::<WITH_TAU>(f, t_entry, q0, Cx::new(n0 * n0, 0.0)),
        None => step::cross::<Exact, WITH_TAU>(q0, q_lo, &lo, g, t),
    };
    if seeded && at_substrate {
        gamma = gamma.map(|x| x.scale(seed));
    }
    (gamma, tau, q_sub, sub)
}

/// The tangential fields at the bottom of the medium above the substrate (normal wave number
/// `q_hi`) for a substrate reflection scaled by `seed` (see [`run_exact_seeded`]).
fn seeded_fields(
    q_hi: Cx<f64>,
    eps_hi: Cx<f64>,
    q_sub: Cx<f64>,
    eps_sub: Cx<f64>,
    seed: f64,
) -> Polarized<Fields> {
    let a = admittances(q_hi.into(), eps_hi.into());
    let b = admittances(q_sub.into(), eps_sub.into());
    let fields = |a: Complex64, b: Complex64| Fields {
        e: a * (1.0 + seed) + b * (1.0 - seed),
        h: a * (a * (1.0 - seed) + b * (1.0 + seed)),
    };
    Polarized {
        s: fields(a.s, b.s),
        p: fields(a.p, b.p),
    }
}

/// The admittance-like quantity a with r = (a₁ − a₂)/(a₁ + a₂): q for s, q/ñ² for p.
#[inline]
fn admittances(q: Complex64, n2: Complex64) -> Polarized<Complex64> {
    Polarized { s: q, p: q / n2 }
}

/// Tangential fields at the top of medium lo from its up/down ratio G (per unit down amplitude).
fn enter_fields(g: Polarized<Cx<f64>>, q_lo: Cx<f64>, eps_lo: Cx<f64>) -> Polarized<Fields> {
    let a = admittances(q_lo.into(), eps_lo.into());
    let one = Complex64::new(1.0, 0.0);
    let fields = |g: Complex64, a: Complex64| Fields {
        e: one + g,
        h: a * (one - g),
    };
    Polarized {
        s: fields(g.s.into(), a.s),
        p: fields(g.p.into(), a.p),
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
    t: Polarized<Cx<f64>>,
) -> Polarized<Cx<f64>> {
    let step = |f: &mut Fields, t: Cx<f64>| {
        let parts = [f.e.re, f.e.im, f.h.re, f.h.im];
        let m = parts.iter().fold(0.0_f64, |acc, x| acc.max(x.abs()));
        if !(m > 0.0 && m.is_finite()) {
            return t;
        }
        let scale = (-m.log2().floor()).exp2();
        f.e *= scale;
        f.h *= scale;
        if WITH_TAU { t.scale(scale) } else { t }
    };
    Polarized {
        s: step(&mut f.s, t.s),
        p: step(&mut f.p, t.p),
    }
}

/// Converts tangential fields at a boundary into Γ and τ seen from the medium above it (normal
/// wave number `q_hi`, ε = `eps_hi`).
///
/// Γ = (a E − H)/(a E + H); the down amplitude there is (a E + H)/(2a) per unit of the amplitude
/// where the fields were entered (`t_entry` carries that on to the substrate). For p the field
/// quantity is H, so the electric amplitude ratio gains ñ_hi/ñ_entry — exactly the ratio the
/// step's τ_p leaves out ([`step::cross`]), so τ = 2a/(aE + H)·t_entry for both. With
/// `WITH_TAU = false` τ is not formed and `t_entry` is returned as it came.
#[allow(clippy::type_complexity)]
fn exit_fields<const WITH_TAU: bool>(
    f: Polarized<Fields>,
    t_entry: Polarized<Cx<f64>>,
    q_hi: Cx<f64>,
    eps_hi: Cx<f64>,
) -> (Polarized<Cx<f64>>, Polarized<Cx<f64>>) {
    let a = admittances(q_hi.into(), eps_hi.into());
    let zero = Complex64::new(0.0, 0.0);
    let step = |f: Fields, a: Complex64, t: Cx<f64>| {
        let den = a * f.e + f.h;
        if den == zero {
            (Cx::new(0.0, 0.0), t)
        } else {
            // 1/den of a den scaled by a power of two to order one (exact): |den|² underflows
            // when a = q₀ is tiny near grazing (q₀ = 1e-300 under a 1e-200 nm layer).
            let m = den.re.abs().max(den.im.abs());
            let scale = if m.is_finite() {
                (-m.log2().floor()).clamp(-1000.0, 1000.0).exp2()
            } else {
                1.0
            };
            let inv = 1.0 / (den * scale);
            let tau = if WITH_TAU {
                (2.0 * (a * scale) * inv * Complex64::from(t)).into()
            } else {
                t
            };
            (((a * f.e - f.h) * scale * inv).into(), tau)
        }
    };
    let (gs, ts) = step(f.s, a.s, t_entry.s);
    let (gp, tp) = step(f.p, a.p, t_entry.p);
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
