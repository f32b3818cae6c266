//! GGX microfacets with the film as their Fresnel term (beyond the paper; issue 14).
//!
//! [`MicrofacetFilm`] is an isotropic Trowbridge–Reitz (GGX) reflection lobe,
//!
//! f(ωo, ωi) = F(ωo·m) D(m) G₂(ωo, ωi) / (4 cos θo cos θi),  m = (ωo + ωi)/|ωo + ωi|,
//!
//! with the Smith height-correlated masking–shadowing G₂ = 1/(1 + Λ(ωo) + Λ(ωi)) and, as its
//! Fresnel term F, the film's unpolarized reflectance R (the paper's Eq. 5) at the microfacet
//! normal, cos θ = ωo·m, per hero wavelength. The paper models roughness differently (its Eq. 8,
//! [`super::he_torrance`]); this model is what Blender Cycles, OpenPBR and glTF do with a single
//! Airy film, here with the crate's N-layer stacks on measured metals.
//!
//! - **Sampling**: visible normals (the distribution of normals seen from ωo, D_ωo(m) =
//!   G₁(ωo) max(0, ωo·m) D(m)/cos θo), drawn by the spherical-cap construction of Dupuy &
//!   Benyoub (2023) in the configuration stretched to α = 1, then ωi = the mirror of ωo about m.
//!   The pdf per solid angle is D_ωo(m)/(4 ωo·m) = D(m)/(2 (cos θo + s(ωo))), s(ω) =
//!   √(cos²θ + α² sin²θ). A reflected direction below the horizon is no sample (`None`).
//! - **Fresnel source** ([`FresnelSource`]): the film directly through [`Coating`]'s per-hit
//!   path (one cos θ and the hero wavelengths as its SIMD lanes, the hit's thickness scale
//!   honoured), a [`SpectralTable`] (its unpolarized R), a [`ColourTable`] or a
//!   [`ThicknessColourTable`] (RGB renderers: output k is channel k mod 3 of linear sRGB).
//! - **Energy**: single scattering loses energy at high roughness (`docs/bsdf.md` has the white
//!   furnace table, `cargo run --release --example microfacet_furnace`); the default stays ≤ 1.
//!   [`MicrofacetFilm::with_multiple_scattering`] adds the Kulla–Conty (2017) compensation lobe,
//!   (1 − E(μo))(1 − E(μi))/(π (1 − E_avg)) · F_ms, which restores the lost energy of a white
//!   lobe and scales it by the film's hemispherical average reflectance.
//! - **Reflection only**: ωo or ωi with cos θ ≤ 0 gives f = 0 (and no sample); rough
//!   transmission through a film on glass is a later step. There are no delta lobes.
//! - α ∈ [[`MIN_ALPHA`], [`MAX_ALPHA`]] (checked; a smoother surface is the delta reflection of
//!   [`super::smooth::SmoothFilm`]).
//!
//! # Example
//! ```
//! use multifilm::bsdf::microfacet::MicrofacetFilm;
//! use multifilm::bsdf::{Bsdf, Hit, unit};
//! use multifilm::{Layer, Material, Stack};
//! // 300 nm of n = 1.4 on aluminium-like metal, GGX α = 0.3.
//! let film = Layer::new(Material::constant(1.4, 0.0)?, 300.0);
//! let stack = Stack::with_ambient_index(1.0, vec![film], Material::constant(1.0, 6.9)?)?;
//! let bsdf = MicrofacetFilm::new(&stack, 0.3)?;
//! let hero = [400.0, 517.5, 635.0, 752.5];
//! let hit = Hit::new(&hero).with_thickness_scale(1.1); // a 330 nm spot
//! let wo = unit([0.3, 0.1, 0.9]).unwrap();
//! let mut f = [0.0; 4];
//! if let Some(s) = bsdf.sample(&hit, wo, [0.5, 0.25, 0.75], &mut f) {
//!     // The sample's f and pdf are eval's and pdf's at its direction.
//!     let mut g = [0.0; 4];
//!     bsdf.eval(&hit, wo, s.wi, &mut g);
//!     assert!((f[0] - g[0]).abs() <= 1e-12 * g[0]);
//!     assert!((s.pdf - bsdf.pdf(&hit, wo, s.wi)).abs() <= 1e-12 * s.pdf);
//!     // Throughput f·cos θi/pdf ≤ 1 per wavelength.
//!     assert!(f.iter().all(|&f| f * s.wi[2] / s.pdf <= 1.0 + 1e-12));
//! }
//! // Reciprocity.
//! let wi = unit([-0.5, 0.2, 0.6]).unwrap();
//! let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
//! bsdf.eval(&hit, wo, wi, &mut a);
//! bsdf.eval(&hit, wi, wo, &mut b);
//! assert_eq!(a, b);
//! # Ok::<(), multifilm::Error>(())
//! ```

#[cfg(not(feature = "std"))]
use crate::float::{FloatFuncs, Sqrt};
use crate::prelude::*;

use super::{Bsdf, DeltaDirections, Hit, Lobe, Sample, Vec3, unit};
use crate::Stack;
use crate::coating::{Coating, DEFAULT_RANGE_NM};
use crate::error::{Error, Result};
use crate::table::{
    Channel, ColourTable, Quantity, SpectralTable, TableValue, ThicknessColourTable,
};

use core::f64::consts::{FRAC_1_PI, PI};

/// The smallest GGX α accepted (D peaks at 1/(π α²) ≈ 3·10⁵ sr⁻¹ there).
pub const MIN_ALPHA: f64 = 1e-3;
/// The largest GGX α accepted.
pub const MAX_ALPHA: f64 = 1.0;

/// Below this μi s(ωo) + μo s(ωi) (both directions within ~1e-290 of the horizon) f would
/// overflow: such a pair has no lobe (f = 0, pdf = 0; found by the `bsdf` fuzz target at
/// cos θ = 4e-316 and 2e-318). f = D F/(2 (μi s(ωo) + μo s(ωi))) then stays below ~1e296.
const MIN_SMITH_SUM: f64 = 1e-290;

/// Nodes of the compensation's albedo table E(μ), uniform in μ = cos θ over [0, 1].
const ALBEDO_NODES: usize = 65;
/// Midpoint rule per axis of the visible-normal square for one E(μ) (see [`white_albedo`]).
const ALBEDO_GRID: usize = 64;
/// Gauss–Legendre points in μ² for the film's hemispherical average reflectance F_avg.
const FAVG_POINTS: usize = 8;
/// Wavelengths handled per chunk where a call needs per-wavelength scratch (no allocation).
const CHUNK: usize = 8;

/// Where a [`MicrofacetFilm`] takes its Fresnel term F(cos θ, λ) from.
#[derive(Debug, Clone)]
pub struct FresnelSource {
    kind: Kind,
}

#[derive(Debug, Clone)]
enum Kind {
    Direct(Coating),
    Spectral32 {
        table: SpectralTable<f32>,
        ic: usize,
    },
    Spectral64 {
        table: SpectralTable<f64>,
        ic: usize,
    },
    Colour(ColourTable),
    ThicknessColour(ThicknessColourTable),
}

impl FresnelSource {
    /// The film evaluated directly per hit ([`Coating::reflectance_scaled`]: the hit's thickness
    /// scale honoured, exact to the recurrence's rounding). Prepared over 360–830 nm.
    ///
    /// # Errors
    /// As [`Coating::new`].
    pub fn direct(stack: &Stack) -> Result<Self> {
        Ok(Self::from_coating(Coating::new(stack)?))
    }

    /// A coating already prepared (any wavelength range).
    pub fn from_coating(coating: Coating) -> Self {
        Self {
            kind: Kind::Direct(coating),
        }
    }

    /// The unpolarized R of a spectral table (bilinear in (angle, λ); its build report states its
    /// error). The table is for one thickness: the hit's thickness scale is not applied.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if the table holds no unpolarized reflectance channel `R`.
    pub fn spectral(table: SpectralTable<f32>) -> Result<Self> {
        let ic = r_channel(table.channels())?;
        Ok(Self {
            kind: Kind::Spectral32 { table, ic },
        })
    }

    /// [`FresnelSource::spectral`] for a table stored in f64.
    ///
    /// # Errors
    /// As [`FresnelSource::spectral`].
    pub fn spectral_f64(table: SpectralTable<f64>) -> Result<Self> {
        let ic = r_channel(table.channels())?;
        Ok(Self {
            kind: Kind::Spectral64 { table, ic },
        })
    }

    /// The linear sRGB reflectance of a colour table (RGB renderers): output k of a call is
    /// channel k mod 3 (r, g, b), the hit's wavelengths are not used (pass three entries, any
    /// values), and each channel is clamped to [0, 1] (an out-of-gamut colour has negative
    /// components). The table is for one thickness: the thickness scale is not applied.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a transmittance table.
    pub fn colour(table: ColourTable) -> Result<Self> {
        reflectance_quantity(table.quantity())?;
        Ok(Self {
            kind: Kind::Colour(table),
        })
    }

    /// [`FresnelSource::colour`] over cos θ and a thickness scale: the hit's thickness scale is
    /// looked up (clamped to the table's scale range).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a transmittance table.
    pub fn thickness_colour(table: ThicknessColourTable) -> Result<Self> {
        reflectance_quantity(table.quantity())?;
        Ok(Self {
            kind: Kind::ThicknessColour(table),
        })
    }

    /// A short name: `direct`, `spectral`, `colour` or `thickness-colour`.
    pub fn name(&self) -> &'static str {
        match self.kind {
            Kind::Direct(_) => "direct",
            Kind::Spectral32 { .. } | Kind::Spectral64 { .. } => "spectral",
            Kind::Colour(_) => "colour",
            Kind::ThicknessColour(_) => "thickness-colour",
        }
    }

    /// The wavelength range in nm the source covers (a colour table's is the default range; it
    /// does not use wavelengths).
    pub fn range_nm(&self) -> (f64, f64) {
        match &self.kind {
            Kind::Direct(c) => c.range_nm(),
            Kind::Spectral32 { table, .. } => ends(table.wavelength_axis().nodes()),
            Kind::Spectral64 { table, .. } => ends(table.wavelength_axis().nodes()),
            Kind::Colour(_) | Kind::ThicknessColour(_) => DEFAULT_RANGE_NM,
        }
    }

    /// F at `cos_theta` for each wavelength of `hit` into `out` (same length).
    #[inline]
    pub fn reflectance(&self, hit: &Hit<'_>, cos_theta: f64, out: &mut [f64]) {
        let w = hit.wavelengths_nm;
        assert_eq!(out.len(), w.len(), "one output per wavelength");
        match &self.kind {
            Kind::Direct(c) => c.reflectance_scaled(cos_theta, hit.thickness_scale, w, out),
            Kind::Spectral32 { table, ic } => spectral_into(table, *ic, cos_theta, w, out),
            Kind::Spectral64 { table, ic } => spectral_into(table, *ic, cos_theta, w, out),
            Kind::Colour(t) => rgb_into(t.lookup_linear_srgb(cos_theta).to_array(), out),
            Kind::ThicknessColour(t) => rgb_into(
                t.lookup_linear_srgb(cos_theta, hit.thickness_scale)
                    .to_array(),
                out,
            ),
        }
    }
}

fn r_channel(channels: &[Channel]) -> Result<usize> {
    channels
        .iter()
        .position(|c| *c == Channel::R)
        .ok_or_else(|| Error::InvalidParameter {
            what: "microfacet Fresnel table".into(),
            reason: "the table holds no unpolarized reflectance (channel R)".into(),
        })
}

fn reflectance_quantity(q: Quantity) -> Result<()> {
    match q {
        Quantity::Reflectance => Ok(()),
        Quantity::Transmittance => Err(Error::InvalidParameter {
            what: "microfacet Fresnel colour table".into(),
            reason: "a transmittance table cannot be a reflection's Fresnel term".into(),
        }),
    }
}

fn ends(nodes: &[f64]) -> (f64, f64) {
    (nodes[0], nodes[nodes.len() - 1])
}

#[inline]
fn spectral_into<T: TableValue>(
    table: &SpectralTable<T>,
    ic: usize,
    cos_theta: f64,
    w: &[f64],
    out: &mut [f64],
) {
    let plane = table.plane_at(ic);
    let mut buf = [T::default(); CHUNK];
    for (wc, oc) in w.chunks(CHUNK).zip(out.chunks_mut(CHUNK)) {
        let b = &mut buf[..wc.len()];
        plane.lookup_hero_into(cos_theta, wc, b);
        for (o, v) in oc.iter_mut().zip(b.iter()) {
            *o = v.to_f64();
        }
    }
}

#[inline]
fn rgb_into(rgb: [f32; 3], out: &mut [f64]) {
    for (k, o) in out.iter_mut().enumerate() {
        *o = (rgb[k % 3] as f64).clamp(0.0, 1.0);
    }
}

/// The Kulla–Conty multiple-scattering lobe's data for one α.
#[derive(Debug, Clone)]
struct Compensation {
    /// E(μ) with F = 1 at μ = i/(ALBEDO_NODES − 1).
    albedo: Vec<f64>,
    /// E_avg = 2 ∫ E(μ) μ dμ.
    e_avg: f64,
    /// Gauss–Legendre nodes and weights on s = μ² ∈ [0, 1] (F_avg = ∫ F(√s) ds).
    mu: [f64; FAVG_POINTS],
    weight: [f64; FAVG_POINTS],
    /// F_avg precomputed where the source does not depend on the thickness scale.
    cache: FavgCache,
}

/// F_avg of a table source, computed once: a spectral table's R is linear in λ between its
/// wavelength nodes at any cos θ, so F_avg at the nodes, interpolated linearly, is the per-hit
/// quadrature (to rounding); a colour table's is one value per channel.
#[derive(Debug, Clone)]
enum FavgCache {
    /// Per hit by quadrature (the direct source and the thickness colour table).
    None,
    Spectral {
        nodes: Vec<f64>,
        values: Vec<f64>,
    },
    Colour([f64; 3]),
}

impl Compensation {
    fn new(alpha: f64, fresnel: &FresnelSource) -> Self {
        let n = ALBEDO_NODES - 1;
        let albedo: Vec<f64> = (0..=n)
            .map(|i| white_albedo_grid(alpha, i as f64 / n as f64, ALBEDO_GRID))
            .collect();
        // Trapezoid rule for 2 ∫ E μ dμ on the nodes.
        let h = 1.0 / n as f64;
        let e_avg = 2.0
            * h
            * albedo
                .iter()
                .enumerate()
                .map(|(i, &e)| {
                    let end = if i == 0 || i == n { 0.5 } else { 1.0 };
                    end * e * (i as f64 * h)
                })
                .sum::<f64>();
        let (mut x, mut w) = ([0.0; FAVG_POINTS], [0.0; FAVG_POINTS]);
        crate::rough::albedo::gauss_legendre(&mut x, &mut w);
        let mut mu = [0.0; FAVG_POINTS];
        let mut weight = [0.0; FAVG_POINTS];
        for k in 0..FAVG_POINTS {
            mu[k] = (0.5 * (x[k] + 1.0)).sqrt();
            weight[k] = 0.5 * w[k];
        }
        let mut c = Self {
            albedo,
            e_avg: e_avg.min(1.0),
            mu,
            weight,
            cache: FavgCache::None,
        };
        c.cache = match &fresnel.kind {
            Kind::Direct(_) | Kind::ThicknessColour(_) => FavgCache::None,
            Kind::Spectral32 { table, .. } => {
                c.node_cache(fresnel, table.wavelength_axis().nodes())
            }
            Kind::Spectral64 { table, .. } => {
                c.node_cache(fresnel, table.wavelength_axis().nodes())
            }
            Kind::Colour(_) => {
                let mut rgb = [0.0; 3];
                c.favg_quadrature(fresnel, &Hit::new(&[0.0; 3]), &mut rgb);
                FavgCache::Colour(rgb)
            }
        };
        c
    }

    fn node_cache(&self, fresnel: &FresnelSource, nodes: &[f64]) -> FavgCache {
        let mut values = vec![0.0; nodes.len()];
        self.favg_quadrature(fresnel, &Hit::new(nodes), &mut values);
        FavgCache::Spectral {
            nodes: nodes.to_vec(),
            values,
        }
    }

    /// F_avg = ∫₀¹ F(√s) ds per wavelength of `hit` by Gauss–Legendre (any length).
    fn favg_quadrature(&self, fresnel: &FresnelSource, hit: &Hit<'_>, out: &mut [f64]) {
        let mut buf = [0.0; CHUNK];
        for (wc, oc) in hit.wavelengths_nm.chunks(CHUNK).zip(out.chunks_mut(CHUNK)) {
            let sub = Hit {
                wavelengths_nm: wc,
                thickness_scale: hit.thickness_scale,
            };
            oc.fill(0.0);
            let b = &mut buf[..wc.len()];
            for k in 0..FAVG_POINTS {
                fresnel.reflectance(&sub, self.mu[k], b);
                for (o, &r) in oc.iter_mut().zip(b.iter()) {
                    *o += self.weight[k] * r;
                }
            }
        }
    }

    /// E(μ), linear between the nodes.
    #[inline]
    fn albedo_at(&self, mu: f64) -> f64 {
        let n = (ALBEDO_NODES - 1) as f64;
        let x = mu.clamp(0.0, 1.0) * n;
        let i = (x as usize).min(ALBEDO_NODES - 2);
        let t = x - i as f64;
        self.albedo[i] + (self.albedo[i + 1] - self.albedo[i]) * t
    }

    /// The probability of drawing the compensation lobe at ωo: its albedo with F = 1.
    #[inline]
    fn select(&self, mu_o: f64) -> f64 {
        (1.0 - self.albedo_at(mu_o)).clamp(0.0, 1.0)
    }

    /// (1 − E(μo))(1 − E(μi))/(π (1 − E_avg)), the lobe's shape with F = 1.
    #[inline]
    fn shape(&self, mu_o: f64, mu_i: f64) -> f64 {
        let a = (1.0 - self.albedo_at(mu_o)).max(0.0);
        let b = (1.0 - self.albedo_at(mu_i)).max(0.0);
        a * b * FRAC_1_PI / (1.0 - self.e_avg)
    }

    /// F_ms per wavelength into `out`: F_avg² E_avg / (1 − F_avg (1 − E_avg)), F_avg the film's
    /// hemispherical average reflectance at the hit.
    fn fresnel(&self, fresnel: &FresnelSource, hit: &Hit<'_>, out: &mut [f64]) {
        match &self.cache {
            FavgCache::None => self.favg_quadrature(fresnel, hit, out),
            FavgCache::Colour(rgb) => {
                for (k, o) in out.iter_mut().enumerate() {
                    *o = rgb[k % 3];
                }
            }
            FavgCache::Spectral { nodes, values } => {
                for (o, &w) in out.iter_mut().zip(hit.wavelengths_nm) {
                    *o = lerp_nodes(nodes, values, w);
                }
            }
        }
        let e = self.e_avg;
        for o in out.iter_mut() {
            let fa = o.clamp(0.0, 1.0);
            *o = fa * fa * e / (1.0 - fa * (1.0 - e));
        }
    }
}

/// `values` (at increasing `nodes`) interpolated linearly at `x`, clamped to the ends (NaN to
/// the first).
fn lerp_nodes(nodes: &[f64], values: &[f64], x: f64) -> f64 {
    let last = nodes.len() - 1;
    if x.is_nan() || x <= nodes[0] {
        return values[0];
    }
    if x >= nodes[last] {
        return values[last];
    }
    let i = nodes.partition_point(|&n| n <= x).clamp(1, last) - 1;
    let t = (x - nodes[i]) / (nodes[i + 1] - nodes[i]);
    values[i] + (values[i + 1] - values[i]) * t
}

/// The GGX distribution of one α: D, Smith Λ through s(ω), visible-normal sampling.
#[derive(Debug, Clone, Copy)]
struct Ggx {
    alpha: f64,
    alpha2: f64,
}

impl Ggx {
    fn new(alpha: f64) -> Self {
        Self {
            alpha,
            alpha2: alpha * alpha,
        }
    }

    /// D(m) for a unit normal m with m_z > 0: α²/(π (m_x² + m_y² + α² m_z²)²) (no cancellation
    /// near the normal; the denominator is ≥ α² for α ≤ 1).
    #[inline]
    fn d(&self, m: Vec3) -> f64 {
        let q = m[0] * m[0] + m[1] * m[1] + self.alpha2 * m[2] * m[2];
        self.alpha2 * FRAC_1_PI / (q * q)
    }

    /// s(ω) = √(cos²θ + α² sin²θ) = cos θ (1 + 2Λ(ω)) for a unit ω.
    #[inline]
    fn s(&self, w: Vec3) -> f64 {
        (w[2] * w[2] + self.alpha2 * (w[0] * w[0] + w[1] * w[1])).sqrt()
    }

    /// f of the specular lobe without F, its cos θ for F, and the pdf, for unit ωo, ωi above the
    /// horizon; `None` where the half vector is degenerate or both directions graze the horizon
    /// ([`MIN_SMITH_SUM`]). G₂/(4 μo μi) =
    /// 1/(2 (μi s(ωo) + μo s(ωi))) (the height-correlated Smith term, symmetric in its
    /// arguments, so f is reciprocal to the bit).
    #[inline]
    fn lobe(&self, wo: Vec3, wi: Vec3) -> Option<(f64, f64, f64)> {
        let h = [wo[0] + wi[0], wo[1] + wi[1], wo[2] + wi[2]];
        let len = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
        if len.is_nan() || len <= 1e-150 {
            return None;
        }
        let inv = 1.0 / len;
        let m = [h[0] * inv, h[1] * inv, h[2] * inv];
        let d = self.d(m);
        let (so, si) = (self.s(wo), self.s(wi));
        let x = wi[2] * so + wo[2] * si;
        // Both directions within ~1e-290 of the horizon: 1/x overflows (f → ∞ there while
        // f cos θi → 0, a set of measure zero): no lobe, as at the horizon itself.
        if x.is_nan() || x <= MIN_SMITH_SUM {
            return None;
        }
        let v = 0.5 / x;
        // ωo·m = ωi·m = |ωo + ωi|/2 for unit vectors.
        let cos_m = (0.5 * len).min(1.0);
        let pdf = 0.5 * d / (wo[2] + so);
        Some((d * v, cos_m, pdf))
    }

    /// A visible normal for unit ωo (cos θo > 0) from u₁, u₂: the spherical cap of Dupuy &
    /// Benyoub (2023) in the configuration stretched to α = 1.
    #[inline]
    fn visible_normal(&self, wo: Vec3, u1: f64, u2: f64) -> Option<Vec3> {
        let a = self.alpha;
        let ws = unit([a * wo[0], a * wo[1], wo[2]])?;
        let (sin_phi, cos_phi) = sin_cos_turn(u1);
        // A uniform point of the unit sphere's cap above z = −ws_z (z ∈ [−ws_z, 1]); the normal
        // is the direction of ws plus that point.
        let z = (1.0 - u2) * (1.0 + ws[2]) - ws[2];
        let r = (1.0 - z * z).max(0.0).sqrt();
        let h = [r * cos_phi + ws[0], r * sin_phi + ws[1], z + ws[2]];
        unit([a * h[0], a * h[1], h[2].max(0.0)])
    }
}

/// GGX reflection with the film as its Fresnel term (see the module docs).
#[derive(Debug, Clone)]
pub struct MicrofacetFilm {
    ggx: Ggx,
    fresnel: FresnelSource,
    compensation: Option<Compensation>,
}

impl MicrofacetFilm {
    /// The film of `stack` (the smooth film: a rough stack's roughness is not used) as the
    /// Fresnel term of GGX microfacets of roughness `alpha`, evaluated directly per hit
    /// ([`FresnelSource::direct`]); single scattering.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for α outside [[`MIN_ALPHA`], [`MAX_ALPHA`]] or not finite;
    /// the errors of [`Coating::new`].
    pub fn new(stack: &Stack, alpha: f64) -> Result<Self> {
        check_alpha(alpha)?;
        Self::with_fresnel(FresnelSource::direct(stack)?, alpha)
    }

    /// GGX microfacets of roughness `alpha` with the Fresnel term from `fresnel`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for α outside [[`MIN_ALPHA`], [`MAX_ALPHA`]] or not finite.
    pub fn with_fresnel(fresnel: FresnelSource, alpha: f64) -> Result<Self> {
        check_alpha(alpha)?;
        Ok(Self {
            ggx: Ggx::new(alpha),
            fresnel,
            compensation: None,
        })
    }

    /// The same film with (`true`) or without (`false`, the default) the Kulla–Conty
    /// multiple-scattering lobe (module docs). Building it integrates E(μ) at 65 angles (a few
    /// ms); each `eval` and `sample` then costs 8 more Fresnel evaluations (F_avg) per hit. The
    /// lobe is reciprocal; a white furnace gives 1 to the table's accuracy (`docs/bsdf.md`).
    pub fn with_multiple_scattering(mut self, on: bool) -> Self {
        self.compensation = if on {
            let c = Compensation::new(self.ggx.alpha, &self.fresnel);
            // A lobe that loses (almost) nothing needs no compensation (and 1 − E_avg → 0).
            (1.0 - c.e_avg > 1e-9).then_some(c)
        } else {
            None
        };
        self
    }

    /// GGX α.
    pub fn alpha(&self) -> f64 {
        self.ggx.alpha
    }

    /// The Fresnel source.
    pub fn fresnel(&self) -> &FresnelSource {
        &self.fresnel
    }

    /// Whether the multiple-scattering lobe is on.
    pub fn multiple_scattering(&self) -> bool {
        self.compensation.is_some()
    }

    /// The directional albedo of this roughness's single-scattering lobe with F = 1,
    /// E(μ) = ∫ D G₂/(4 μ) dωi, at `cos_theta` (clamped to [0, 1]) by quadrature: the energy a
    /// white furnace keeps (1 − E is the loss; `docs/bsdf.md` has the table).
    pub fn white_albedo(&self, cos_theta: f64) -> f64 {
        white_albedo(self.ggx.alpha, cos_theta)
    }

    /// E_avg = 2 ∫ E(μ) μ dμ of the compensation table, where multiple scattering is on.
    pub fn white_albedo_average(&self) -> Option<f64> {
        self.compensation.as_ref().map(|c| c.e_avg)
    }

    /// f into `f` and the pdf for unit ωo, ωi (both above the horizon, else zero).
    fn eval_unit(&self, hit: &Hit<'_>, wo: Vec3, wi: Vec3, f: &mut [f64]) -> f64 {
        if !(wo[2] > 0.0 && wi[2] > 0.0) {
            f.fill(0.0);
            return 0.0;
        }
        let Some((dv, cos_m, pdf)) = self.ggx.lobe(wo, wi) else {
            f.fill(0.0);
            return 0.0;
        };
        self.fresnel.reflectance(hit, cos_m, f);
        for v in f.iter_mut() {
            *v *= dv;
        }
        match &self.compensation {
            None => pdf,
            Some(c) => {
                let shape = c.shape(wo[2], wi[2]);
                self.add_multiple(c, hit, shape, f);
                let q = c.select(wo[2]);
                (1.0 - q) * pdf + q * wi[2] * FRAC_1_PI
            }
        }
    }

    /// f += F_ms · shape per wavelength.
    fn add_multiple(&self, c: &Compensation, hit: &Hit<'_>, shape: f64, f: &mut [f64]) {
        let mut buf = [0.0; CHUNK];
        for (wc, fc) in hit.wavelengths_nm.chunks(CHUNK).zip(f.chunks_mut(CHUNK)) {
            let sub = Hit {
                wavelengths_nm: wc,
                thickness_scale: hit.thickness_scale,
            };
            let b = &mut buf[..wc.len()];
            c.fresnel(&self.fresnel, &sub, b);
            for (v, &fm) in fc.iter_mut().zip(b.iter()) {
                *v += fm * shape;
            }
        }
    }
}

/// (sin 2πu, cos 2πu) for u ∈ [0, 1]: the nearest quarter turn q and a remainder
/// a ∈ [−π/4, π/4], whose sine and cosine are their Taylor polynomials to a¹⁵ and a¹⁶ (truncation
/// < 10⁻¹⁶), rotated by q. A third of the instructions of the library `sin_cos` call.
#[inline]
fn sin_cos_turn(u: f64) -> (f64, f64) {
    // u ≥ 0 (clamped by the callers): truncation is the floor (no libm call).
    let x = 4.0 * u.max(0.0);
    let q = (x + 0.5) as i64;
    let a = (x - q as f64) * (0.5 * PI);
    let a2 = a * a;
    // Horner in a²: sin a = a (1 − a²/3! + a⁴/5! − …), cos a = 1 − a²/2! + a⁴/4! − …
    let mut s = 1.0;
    let mut c = 1.0;
    for k in (1..=7).rev() {
        let n = 2.0 * k as f64;
        s = 1.0 - a2 * (1.0 / (n * (n + 1.0))) * s;
    }
    for k in (1..=8).rev() {
        let n = 2.0 * k as f64;
        c = 1.0 - a2 * (1.0 / (n * (n - 1.0))) * c;
    }
    let s = a * s;
    match q & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// The white directional albedo of single-scattering GGX at `cos_theta` (clamped to [0, 1]).
fn white_albedo(alpha: f64, cos_theta: f64) -> f64 {
    white_albedo_grid(alpha, cos_theta, 4 * ALBEDO_GRID)
}

/// E(μ) = ∫ D_ωo(m) G₂/G₁ dm over visible normals whose mirror direction is above the horizon,
/// by the midpoint rule on an n × n grid of the sampler's (u₁, u₂) (graded in u₂): the integrand
/// G₂/G₁ = μi (μo + s(ωo))/(μi s(ωo) + μo s(ωi)) is bounded and goes to 0 at the horizon.
fn white_albedo_grid(alpha: f64, cos_theta: f64, n: usize) -> f64 {
    let mu = if cos_theta.is_nan() {
        0.0
    } else {
        cos_theta.clamp(0.0, 1.0)
    };
    // At μ = 0 exactly the lobe is the limit from above.
    let mu = mu.max(1e-6);
    let wo = [(1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu];
    let film = Ggx::new(alpha);
    // u₂ → 1 is the cap's rim (ωo·m → 0), where the reflected direction leaves the hemisphere
    // over a width ~α² in u₂: the cells are graded there, u₂ = 1 − (1 − v)⁴.
    let mut sum = 0.0;
    for j in 0..n {
        let v = (j as f64 + 0.5) / n as f64;
        let u2 = 1.0 - (1.0 - v).powi(4);
        let jacobian = 4.0 * (1.0 - v).powi(3);
        let mut row = 0.0;
        for i in 0..n {
            let u1 = (i as f64 + 0.5) / n as f64;
            let Some(m) = film.visible_normal(wo, u1, u2) else {
                continue;
            };
            let c = wo[0] * m[0] + wo[1] * m[1] + wo[2] * m[2];
            let wi = [
                2.0 * c * m[0] - wo[0],
                2.0 * c * m[1] - wo[1],
                2.0 * c * m[2] - wo[2],
            ];
            if wi[2] <= 0.0 {
                continue;
            }
            // G₂/G₁ = (μo + s(ωo)) μi / (μi s(ωo) + μo s(ωi)).
            let (so, si) = (film.s(wo), film.s(wi));
            row += (wo[2] + so) * wi[2] / (wi[2] * so + wo[2] * si);
        }
        sum += row * jacobian;
    }
    sum / (n * n) as f64
}

fn check_alpha(alpha: f64) -> Result<()> {
    if alpha.is_finite() && (MIN_ALPHA..=MAX_ALPHA).contains(&alpha) {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            what: "microfacet roughness alpha".into(),
            reason: format!(
                "{alpha} is not a finite GGX alpha in [{MIN_ALPHA}, {MAX_ALPHA}] (use the smooth \
                 film below {MIN_ALPHA})"
            ),
        })
    }
}

impl Bsdf for MicrofacetFilm {
    fn eval(&self, hit: &Hit<'_>, wo: Vec3, wi: Vec3, f: &mut [f64]) {
        assert_eq!(
            f.len(),
            hit.wavelengths_nm.len(),
            "one output per wavelength"
        );
        match (unit(wo), unit(wi)) {
            (Some(wo), Some(wi)) => {
                self.eval_unit(hit, wo, wi, f);
            }
            _ => f.fill(0.0),
        }
    }

    fn pdf(&self, _hit: &Hit<'_>, wo: Vec3, wi: Vec3) -> f64 {
        let (Some(wo), Some(wi)) = (unit(wo), unit(wi)) else {
            return 0.0;
        };
        if !(wo[2] > 0.0 && wi[2] > 0.0) {
            return 0.0;
        }
        let Some((_, _, pdf)) = self.ggx.lobe(wo, wi) else {
            return 0.0;
        };
        match &self.compensation {
            None => pdf,
            Some(c) => {
                let q = c.select(wo[2]);
                (1.0 - q) * pdf + q * wi[2] * FRAC_1_PI
            }
        }
    }

    fn sample(&self, hit: &Hit<'_>, wo: Vec3, u: [f64; 3], f: &mut [f64]) -> Option<Sample> {
        assert_eq!(
            f.len(),
            hit.wavelengths_nm.len(),
            "one output per wavelength"
        );
        let drawn = self.draw(wo, u);
        let Some((wo, wi)) = drawn else {
            f.fill(0.0);
            return None;
        };
        let pdf = self.eval_unit(hit, wo, wi, f);
        if !(pdf > 0.0 && pdf.is_finite()) {
            f.fill(0.0);
            return None;
        }
        Some(Sample {
            wi,
            pdf,
            lobe: Lobe::Reflection,
        })
    }

    fn deltas(
        &self,
        hit: &Hit<'_>,
        _wo: Vec3,
        reflection: &mut [f64],
        transmission: &mut [f64],
    ) -> DeltaDirections {
        let n = hit.wavelengths_nm.len();
        assert_eq!(reflection.len(), n, "one output per wavelength");
        assert_eq!(transmission.len(), n, "one output per wavelength");
        reflection.fill(0.0);
        transmission.fill(0.0);
        DeltaDirections::default()
    }

    fn range_nm(&self) -> (f64, f64) {
        self.fresnel.range_nm()
    }
}

impl MicrofacetFilm {
    /// The unit ωo and the drawn unit ωi above the horizon, or `None`.
    #[inline]
    fn draw(&self, wo: Vec3, u: [f64; 3]) -> Option<(Vec3, Vec3)> {
        let wo = unit(wo)?;
        if wo[2] <= 0.0 || !u.iter().all(|u| u.is_finite()) {
            return None;
        }
        let (u1, u2) = (u[1].clamp(0.0, 1.0), u[2].clamp(0.0, 1.0));
        let cosine = match &self.compensation {
            Some(c) => u[0] < c.select(wo[2]),
            None => false,
        };
        let wi = if cosine {
            let r = u1.sqrt();
            let (s, c) = sin_cos_turn(u2);
            unit([r * c, r * s, (1.0 - u1).max(0.0).sqrt()])?
        } else {
            let m = self.ggx.visible_normal(wo, u1, u2)?;
            let c = wo[0] * m[0] + wo[1] * m[1] + wo[2] * m[2];
            unit([
                2.0 * c * m[0] - wo[0],
                2.0 * c * m[1] - wo[1],
                2.0 * c * m[2] - wo[2],
            ])?
        };
        (wi[2] > 0.0).then_some((wo, wi))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::TableSpec;
    use crate::{Layer, Material};

    #[test]
    fn sin_cos_turn_is_the_library_sin_cos() {
        let mut worst: f64 = 0.0;
        for i in 0..=100_000 {
            let u = i as f64 / 100_000.0;
            let (s, c) = sin_cos_turn(u);
            let (es, ec) = (2.0 * PI * u).sin_cos();
            worst = worst.max((s - es).abs()).max((c - ec).abs());
        }
        // The reference rounds 2πu itself (up to ~7e-16 in the angle).
        assert!(worst < 1e-15, "{worst:e}");
    }

    /// The cached F_avg of a spectral table equals the per-hit quadrature of its lookups.
    #[test]
    fn cached_favg_is_the_quadrature_of_the_table() {
        let film = Layer::new(Material::constant(1.4, 0.0).unwrap(), 700.0);
        let stack =
            Stack::with_ambient_index(1.0, vec![film], Material::constant(1.0, 6.9).unwrap())
                .unwrap();
        let table: SpectralTable = SpectralTable::build(&stack, &TableSpec::reflectance()).unwrap();
        let source = FresnelSource::spectral(table).unwrap();
        let c = Compensation::new(0.5, &source);
        assert!(matches!(c.cache, FavgCache::Spectral { .. }));
        let hero = [
            360.0, 401.3, 517.77, 655.5, 829.9, 830.0, 300.0, 900.0, 600.0,
        ];
        let hit = Hit::new(&hero);
        let (mut cached, mut direct) = ([0.0; 9], [0.0; 9]);
        c.fresnel(&source, &hit, &mut cached);
        let quadrature = Compensation {
            cache: FavgCache::None,
            ..c.clone()
        };
        quadrature.fresnel(&source, &hit, &mut direct);
        for k in 0..hero.len() {
            assert!(
                (cached[k] - direct[k]).abs() < 1e-6,
                "{k}: {} {}",
                cached[k],
                direct[k]
            );
        }
    }
}
