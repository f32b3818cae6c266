//! Tables for rough substrates (the paper's Sec. 4.2, [`crate::rough`]): the specular k_r as a
//! spectral table, and the diffuse k_d factorised into two 2-D tables.
//!
//! # The factorisation of k_d (exact)
//! [`RoughSample::diffuse_terms`] accumulates k_d per polarization as a product: the He–Torrance
//! seed η_d² = ρ_dd(l, v, φ) + ρ_ud (Eq. 15, the same for s and p) times, for every boundary
//! j = N..1, a factor. In all three [`DiffuseForm`]s each boundary factor is a product of terms
//! that depend on the light direction only (|t_j(θ_l)|², the light's multiple-reflection
//! denominator |1 + r_j γ_s e^{2iφ_l}|², its absorption |e^{iβ_l}|², its q ratio), terms that depend
//! on the view direction only (the same for the view; the view's denominator only in the
//! Reciprocal form) and constants (the index ratio). The specular composites γ_s inside the
//! denominators are per direction as well (their seeds carry the per-direction attenuation S1·e^{−g/2}
//! of Eq. 9). So, per polarization and wavelength,
//!
//! k_d,s/p(l, v, φ) = η_d²(l, v, φ) · F_s/p(l) · G_s/p(v),
//!
//! exactly (up to rounding), for [`DiffuseForm::Reciprocal`], [`DiffuseForm::EnergyConsistent`]
//! and [`DiffuseForm::PaperEq17`] alike, and k_d = ½(k_d,s + k_d,p). The factors are extracted with
//! H(l, v) = k_d(l, v)/η_d²(l, v) as F(l) = H(l, v₀) and G(v) = H(l₀, v)/H(l₀, v₀) at normal
//! incidence l₀ = v₀ (F(l)·G(v) = H(l, v) follows from the product form). A direction for which
//! η_d² = 0 (evanescent in medium N, or σ₀ = 0 with no uniform term) has k_d = 0, and its factor is
//! set to 0. Test: `rough_kd_factorisation_is_exact` in `tests/table.rs` against direct k_d.
//!
//! A renderer then needs two bilinear lookups (F at the light direction, G at the view direction,
//! both over cos θ and λ) and the bare He–Torrance term ρ_dd evaluated directly
//! ([`Seed`]), which is where the dependence on the azimuth lives.

use super::{
    AngleParam, Channel, Polarization, Quantity, SpectralSource, SpectralTable, TableSpec,
    TableValue,
};
use crate::Polarized;
use crate::error::{Error, Result};
#[cfg(not(feature = "std"))]
use crate::float::Sqrt;
use crate::material::Dispersion;
use crate::prelude::*;
use crate::rough::{DiffuseForm, HeTorrance, RoughSample};
use crate::stack::Stack;

/// The specular k_r of a rough-substrate stack (Eqs. 9, 10, 5) as a [`SpectralSource`]:
/// channels [`Channel::R`] (k_r), R_s and R_p only.
#[derive(Debug, Clone, Copy)]
pub struct RoughSpecular<'a>(pub &'a Stack);

fn reflectance_only(channels: &[Channel], what: &str) -> Result<()> {
    match channels
        .iter()
        .find(|c| c.quantity != Quantity::Reflectance)
    {
        Some(c) => Err(Error::InvalidParameter {
            what: "table channel".into(),
            reason: format!("{what} tables hold R, R_s and R_p only, not {}", c.name()),
        }),
        None => Ok(()),
    }
}

fn pick(p: Polarized<f64>, channel: &Channel) -> f64 {
    match channel.polarization {
        Polarization::S => p.s,
        Polarization::P => p.p,
        Polarization::Unpolarized => p.unpolarized(),
    }
}

impl SpectralSource for RoughSpecular<'_> {
    type Sample = RoughSample;

    fn sample(&self, wavelength_nm: f64) -> Result<RoughSample> {
        RoughSample::from_stack(self.0, wavelength_nm)
    }

    fn values(sample: &RoughSample, cos_theta: f64, channels: &[Channel], out: &mut [f64]) {
        let sp = sample.specular(cos_theta);
        for (o, c) in out.iter_mut().zip(channels) {
            *o = pick(sp, c);
        }
    }

    fn supports(&self, channels: &[Channel]) -> Result<()> {
        reflectance_only(channels, "rough specular")
    }
}

/// Which direction a factor table depends on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// F(l): the light direction.
    Light,
    /// G(v): the view direction.
    View,
}

/// The He–Torrance seed η_d² = ρ_dd + ρ_ud (Eq. 15) for directions given in the ambient medium.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Seed {
    interface: HeTorrance,
    n0: f64,
    uniform_diffuse: f64,
}

impl Seed {
    /// The seed of `stack` at `wavelength_nm`.
    ///
    /// # Errors
    /// As [`RoughSample::from_stack`]; [`Error::InvalidParameter`] for a dispersive ambient medium
    /// (the seed needs its constant index).
    pub fn new(stack: &Stack, wavelength_nm: f64) -> Result<Self> {
        let rough = RoughSample::from_stack(stack, wavelength_nm)?;
        let n0 = match stack.ambient().dispersion() {
            Dispersion::Constant(c) => c.re,
            _ => stack.ambient().index_at(wavelength_nm)?.re,
        };
        Ok(Self {
            interface: *rough.interface(),
            n0,
            uniform_diffuse: stack
                .roughness()
                .map_or(0.0, |r| r.uniform_diffuse_albedo / core::f64::consts::PI),
        })
    }

    /// cos θ in medium N for cos θ₀ in the ambient medium, or `None` if evanescent there.
    #[inline]
    fn in_medium_n(&self, cos_theta: f64) -> Option<f64> {
        // NaN counts as grazing, as everywhere in the crate.
        let c = if cos_theta > 0.0 {
            cos_theta.min(1.0)
        } else {
            0.0
        };
        let s = self.n0 * ((1.0 - c) * (1.0 + c)).sqrt() / self.interface.index_above();
        if s > 1.0 {
            None
        } else {
            Some(((1.0 - s) * (1.0 + s)).sqrt())
        }
    }

    /// η_d²(l, v, φ) in 1/sr for light and view cosines in the ambient medium and the cosine of
    /// their relative azimuth; 0 if either direction is evanescent in medium N.
    #[inline]
    pub fn at(&self, cos_light: f64, cos_view: f64, cos_azimuth: f64) -> f64 {
        match (self.in_medium_n(cos_light), self.in_medium_n(cos_view)) {
            (Some(cl), Some(cv)) => {
                self.interface.directional_diffuse(cl, cv, cos_azimuth) + self.uniform_diffuse
            }
            _ => 0.0,
        }
    }
}

/// One factor of k_d as a [`SpectralSource`] (channels R_s, R_p, R stand for the factor's s, p and
/// mean; see the module docs).
#[derive(Debug, Clone, Copy)]
pub struct DiffuseFactor<'a> {
    /// The stack (with its roughness).
    pub stack: &'a Stack,
    /// The diffuse form.
    pub form: DiffuseForm,
    /// Light or view.
    pub side: Side,
}

/// A [`DiffuseFactor`] at one wavelength.
#[derive(Debug, Clone)]
pub struct FactorSample {
    rough: RoughSample,
    seed: Seed,
    form: DiffuseForm,
    side: Side,
    /// H(l₀, v₀) per polarization.
    reference: Polarized<f64>,
}

/// H(l, v) = k_d/η_d² per polarization (0 where η_d² = 0).
fn ratio(rough: &RoughSample, seed: &Seed, form: DiffuseForm, cl: f64, cv: f64) -> Polarized<f64> {
    // One direction is normal, so the azimuth does not matter; the mirror azimuth is used.
    let eta = seed.at(cl, cv, -1.0);
    if eta > 0.0 {
        rough.diffuse(cl, cv, -1.0, form).map(|k| k / eta)
    } else {
        Polarized::both(0.0)
    }
}

impl FactorSample {
    /// The factor at incidence cos θ (in the ambient medium) per polarization.
    pub fn factor(&self, cos_theta: f64) -> Polarized<f64> {
        match self.side {
            Side::Light => ratio(&self.rough, &self.seed, self.form, cos_theta, 1.0),
            Side::View => {
                let h = ratio(&self.rough, &self.seed, self.form, 1.0, cos_theta);
                Polarized {
                    s: if self.reference.s > 0.0 {
                        h.s / self.reference.s
                    } else {
                        0.0
                    },
                    p: if self.reference.p > 0.0 {
                        h.p / self.reference.p
                    } else {
                        0.0
                    },
                }
            }
        }
    }
}

impl SpectralSource for DiffuseFactor<'_> {
    type Sample = FactorSample;

    fn sample(&self, wavelength_nm: f64) -> Result<FactorSample> {
        let rough = RoughSample::from_stack(self.stack, wavelength_nm)?;
        let seed = Seed::new(self.stack, wavelength_nm)?;
        let reference = ratio(&rough, &seed, self.form, 1.0, 1.0);
        Ok(FactorSample {
            rough,
            seed,
            form: self.form,
            side: self.side,
            reference,
        })
    }

    fn values(sample: &FactorSample, cos_theta: f64, channels: &[Channel], out: &mut [f64]) {
        let f = sample.factor(cos_theta);
        for (o, c) in out.iter_mut().zip(channels) {
            *o = pick(f, c);
        }
    }

    fn supports(&self, channels: &[Channel]) -> Result<()> {
        reflectance_only(channels, "diffuse factor")
    }
}

/// k_d of a rough-substrate stack as two factor tables (light side F, view side G, each with s and
/// p over cos θ and λ) and the directly evaluated He–Torrance seed (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct DiffuseFactors<T: TableValue = f32> {
    form: DiffuseForm,
    light: SpectralTable<T>,
    view: SpectralTable<T>,
}

const S_AND_P: [Channel; 2] = [
    Channel::new(Quantity::Reflectance, Polarization::S),
    Channel::new(Quantity::Reflectance, Polarization::P),
];

impl<T: TableValue> DiffuseFactors<T> {
    /// Builds F and G on the grid of `spec` (its channels are replaced by the factors' s and p; a
    /// tolerance applies to each factor's absolute error).
    ///
    /// # Errors
    /// As [`SpectralTable::build_from`].
    pub fn build(stack: &Stack, form: DiffuseForm, spec: &TableSpec) -> Result<Self> {
        let spec = spec.clone().with_channels(&S_AND_P);
        let light = SpectralTable::build_from(
            &DiffuseFactor {
                stack,
                form,
                side: Side::Light,
            },
            &spec,
        )?;
        let view = SpectralTable::build_from(
            &DiffuseFactor {
                stack,
                form,
                side: Side::View,
            },
            &spec,
        )?;
        Ok(Self { form, light, view })
    }

    /// The diffuse form the factors belong to.
    pub fn form(&self) -> DiffuseForm {
        self.form
    }

    /// The light-side table F (channels R_s, R_p hold F_s, F_p).
    pub fn light(&self) -> &SpectralTable<T> {
        &self.light
    }

    /// The view-side table G (channels R_s, R_p hold G_s, G_p).
    pub fn view(&self) -> &SpectralTable<T> {
        &self.view
    }

    /// Bytes both tables occupy.
    pub fn bytes(&self) -> usize {
        self.light.bytes() + self.view.bytes()
    }

    /// The angle coordinate of both tables.
    pub fn angle_param(&self) -> AngleParam {
        self.light.angle_param()
    }

    /// ½ Σ_{s,p} F(l)·G(v): k_d divided by the seed η_d², from two lookups per table.
    #[inline]
    pub fn factor_product(&self, cos_light: f64, cos_view: f64, wavelength_nm: f64) -> f64 {
        let mut f = [T::default(); 2];
        let mut g = [T::default(); 2];
        self.light.lookup_all(cos_light, wavelength_nm, &mut f);
        self.view.lookup_all(cos_view, wavelength_nm, &mut g);
        0.5 * (f[0].to_f64() * g[0].to_f64() + f[1].to_f64() * g[1].to_f64())
    }

    /// k_d (1/sr) = η_d²(l, v, φ) · ½ Σ_{s,p} F(l)·G(v), with the seed at the query wavelength
    /// (make it once per wavelength with [`Seed::new`]).
    #[inline]
    pub fn kd(
        &self,
        seed: &Seed,
        cos_light: f64,
        cos_view: f64,
        cos_azimuth: f64,
        wavelength_nm: f64,
    ) -> f64 {
        let eta = seed.at(cos_light, cos_view, cos_azimuth);
        if eta == 0.0 {
            return 0.0;
        }
        eta * self.factor_product(cos_light, cos_view, wavelength_nm)
    }
}
