//! Spectra and the optics of a coated (or bare) surface: k_r, k_t (Eq. 7) and k_d (Eq. 8).
//!
//! Everything the tracer carries is a spectrum over [`BINS`] wavelength bins. Each film is
//! evaluated once per bin per hit, either from precomputed tables (the paper's Sec. 5: "a
//! reflectance and transmittance at the intersection are linearly interpolated from the
//! pre-calculated tables") or, with `--direct`, by the crate directly.

use std::ops::{Add, AddAssign, Mul};

use multifilm::colour::{BandOptions, BandPlan, Bins};
use multifilm::rough::{DiffuseForm, RoughPlan, RoughSample};
use multifilm::table::{
    BandTable, BandTableSpec, Channel, DiffuseFactors, Polarization, Quantity, RoughSpecular,
    SpectralTable, TableSpec,
};
use multifilm::{Error, Response, Stack};

/// The number of wavelength bins the tracer carries (equal bins over 380–780 nm).
pub const BINS: usize = 32;
/// The lamps' spectrum: CIE F8, the closest CIE illuminant to the paper's neutral-white
/// "fluorescent lamp (N)".
pub const LAMP: &str = "F8";

/// The tracer's wavelength bins: [`BINS`] equal bins of 12.5 nm over 380–780 nm, where the
/// lamp (CIE F8) emits.
pub fn bins() -> Bins {
    Bins::uniform(FIRST_NM, LAST_NM, BINS).expect("a valid bin layout")
}

/// A spectral quantity, one value per wavelength bin (radiance relative to the lamp, or a
/// reflectance).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spectrum(pub [f32; BINS]);

impl Spectrum {
    pub const ZERO: Self = Self([0.0; BINS]);

    pub fn splat(v: f32) -> Self {
        Self([v; BINS])
    }

    pub fn max(&self) -> f32 {
        self.0.iter().copied().fold(0.0, f32::max)
    }

    pub fn scaled(mut self, s: f32) -> Self {
        for x in &mut self.0 {
            *x *= s;
        }
        self
    }

    pub fn is_finite(&self) -> bool {
        self.0.iter().all(|x| x.is_finite())
    }
}

impl Add for Spectrum {
    type Output = Self;
    fn add(mut self, o: Self) -> Self {
        self += o;
        self
    }
}

impl AddAssign for Spectrum {
    fn add_assign(&mut self, o: Self) {
        for (a, b) in self.0.iter_mut().zip(o.0) {
            *a += b;
        }
    }
}

impl Mul for Spectrum {
    type Output = Self;
    fn mul(mut self, o: Self) -> Self {
        for (a, b) in self.0.iter_mut().zip(o.0) {
            *a *= b;
        }
        self
    }
}

/// How film reflectances are obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Evaluation {
    /// Interpolated from tables built before rendering (the paper's way).
    Table,
    /// Evaluated by the crate at every hit (`--direct`).
    Direct,
}

/// The optics of one side of a surface, per wavelength bin.
pub trait SideOptics: Send + Sync {
    /// k_r and k_t (Eqs. 5–6; k_t = 0 on an absorbing substrate) for incidence cos θ_i.
    fn specular(&self, cos_i: f64) -> (Spectrum, Spectrum);
    /// k_d (1/sr) of Eq. 8 for the light at cos θ_l, the view at cos θ_i and the cosine of their
    /// relative azimuth (−1 in the mirror configuration). Zero on a smooth surface.
    fn diffuse(&self, cos_l: f64, cos_i: f64, cos_azimuth: f64) -> Spectrum;
}

/// Which BSDF model `--path` uses for a film (`--model`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Model {
    /// The paper's Eq. 7: delta reflection and transmission.
    Smooth,
    /// The paper's Eq. 8 (He–Torrance) on the stack's rough substrate.
    HeTorrance,
    /// GGX microfacets of this α with the film as Fresnel term.
    Microfacet(f64),
}

/// A surface: a stack (maybe with no layers) evaluated for the tracer.
pub struct Film {
    /// A short description, e.g. `air|1.4 1000|Ag 5|1.4 1000|Al`.
    pub name: String,
    /// Whether the substrate is rough (Eq. 8) or smooth (Eq. 7).
    pub rough: bool,
    /// For a transparent substrate: the real indices (outside, inside) at 550 nm, which steer the
    /// refracted ray, and the optics seen from inside (the reversed stack).
    pub transparent: Option<(f64, f64, Box<dyn SideOptics>)>,
    /// The optics seen from the ambient side.
    pub outside: Box<dyn SideOptics>,
    /// The film for `--path`, on the library's BSDF interface.
    pub bsdf: Box<dyn multifilm::bsdf::Bsdf + Send + Sync>,
}

impl Film {
    /// Prepares a stack for rendering.
    ///
    /// # Errors
    /// Whatever the crate reports for the stack at the bin wavelengths.
    pub fn new(name: String, stack: &Stack, evaluation: Evaluation) -> Result<Self, Error> {
        let model = if stack.roughness().is_some_and(|r| r.rms_height_nm > 0.0) {
            Model::HeTorrance
        } else {
            Model::Smooth
        };
        Self::with_model(name, stack, evaluation, model)
    }

    /// [`Film::new`] with the BSDF model of `--path` chosen.
    ///
    /// # Errors
    /// Whatever the crate reports for the stack and model.
    pub fn with_model(
        name: String,
        stack: &Stack,
        evaluation: Evaluation,
        model: Model,
    ) -> Result<Self, Error> {
        let bsdf: Box<dyn multifilm::bsdf::Bsdf + Send + Sync> = match model {
            // Until the library's models are on main, every film is the interim smooth one.
            Model::Smooth | Model::HeTorrance => {
                Box::new(crate::interim::InterimSmooth::new(stack)?)
            }
            Model::Microfacet(_) => {
                return Err(Error::InvalidParameter {
                    what: "--model microfacet".into(),
                    reason: "the microfacet BSDF is not in this build yet".into(),
                });
            }
        };
        let rough = stack.roughness().is_some_and(|r| r.rms_height_nm > 0.0);
        let outside = side_optics(stack, evaluation)?;
        let transparent = match stack.substrate().index_at(550.0) {
            Ok(n) if n.im == 0.0 && !rough => {
                let reversed = stack.reversed()?;
                let n_out = stack.ambient().index_at(550.0)?.re;
                Some((n_out, n.re, side_optics(&reversed, evaluation)?))
            }
            _ => None,
        };
        Ok(Self {
            name,
            rough,
            transparent,
            outside,
            bsdf,
        })
    }
}

/// The centre of bin `i` in nm.
pub fn bin_centre_nm(i: usize) -> f64 {
    let (lo, hi) = bins().bin(i);
    0.5 * (lo + hi)
}

/// Angle nodes of the tables (uniform in cos θ, as the tables module recommends).
pub const TABLE_ANGLE_NODES: usize = 91;
/// Wavelength nodes of the rough tables (2 nm apart: a rough node costs the He–Torrance terms).
pub const ROUGH_WAVELENGTH_NODES: usize = 201;
/// The range of the tracer's bins in nm (the CIE F8 data cover 380–780 nm).
pub const FIRST_NM: f64 = 380.0;
/// The end of the bins' range in nm.
pub const LAST_NM: f64 = 780.0;

fn side_optics(stack: &Stack, evaluation: Evaluation) -> Result<Box<dyn SideOptics>, Error> {
    let band = BandPlan::new(&stack.clone().smooth(), bins(), BandOptions::default())?;
    let rough = stack.roughness().is_some_and(|r| r.rms_height_nm > 0.0);
    Ok(match (evaluation, rough) {
        (Evaluation::Direct, false) => Box::new(DirectSmooth { band }),
        (Evaluation::Table, false) => Box::new(BandTables::new(stack, &band)?),
        (Evaluation::Direct, true) => Box::new(DirectRough::new(stack, &band)?),
        (Evaluation::Table, true) => Box::new(TableRough::new(stack, &band)?),
    })
}

/// Per-bin means of a quantity given at the sub-samples of a [`BandPlan`], bin after bin.
fn bin_means(band: &BandPlan, values: &[f64]) -> Spectrum {
    let mut out = Spectrum::ZERO;
    let mut start = 0;
    for b in 0..BINS {
        let m = band.subsample_count(b);
        let sum: f64 = values[start..start + m].iter().sum();
        out.0[b] = (sum / m as f64) as f32;
        start += m;
    }
    out
}

/// Smooth film, `--direct`: the band-averaged bins of the colour module's [`BandPlan`], each
/// sub-sample one call of the recurrence (Eqs. 1–6).
struct DirectSmooth {
    band: BandPlan,
}

impl SideOptics for DirectSmooth {
    fn specular(&self, cos_i: f64) -> (Spectrum, Spectrum) {
        let mut out = [Response::default(); BINS];
        self.band.evaluate_into(cos_i, &mut out);
        let mut kr = Spectrum::ZERO;
        let mut kt = Spectrum::ZERO;
        for (i, r) in out.iter().enumerate() {
            kr.0[i] = r.r() as f32;
            kt.0[i] = r.kt() as f32;
        }
        (kr, kt)
    }

    fn diffuse(&self, _: f64, _: f64, _: f64) -> Spectrum {
        Spectrum::ZERO
    }
}

/// A spectrum per angle node, linear in cos θ between the nodes.
struct AngleTable {
    /// cos θ at the nodes, increasing.
    cos_nodes: Vec<f64>,
    values: Vec<Spectrum>,
}

impl AngleTable {
    fn new(mut cos_nodes: Vec<f64>, mut values: Vec<Spectrum>) -> Self {
        if cos_nodes.first() > cos_nodes.last() {
            cos_nodes.reverse();
            values.reverse();
        }
        Self { cos_nodes, values }
    }

    fn lookup(&self, cos: f64) -> Spectrum {
        let nodes = &self.cos_nodes;
        let c = cos.clamp(nodes[0], nodes[nodes.len() - 1]);
        let j = nodes.partition_point(|&x| x <= c).clamp(1, nodes.len() - 1) - 1;
        let t = ((c - nodes[j]) / (nodes[j + 1] - nodes[j])) as f32;
        let (a, b) = (&self.values[j].0, &self.values[j + 1].0);
        let mut out = Spectrum::ZERO;
        for k in 0..BINS {
            out.0[k] = a[k] + t * (b[k] - a[k]);
        }
        out
    }
}

/// The sub-sample wavelengths of every bin, bin after bin.
fn subsamples(band: &BandPlan) -> Vec<f64> {
    (0..BINS)
        .flat_map(|b| band.subsample_wavelengths_nm(b).collect::<Vec<_>>())
        .collect()
}

/// Smooth film from tables: the library's band tables ([`BandTable`]) of k_r (and k_t on a
/// transparent substrate), the band-averaged bin means at [`TABLE_ANGLE_NODES`] uniform cos θ
/// nodes, linear in cos θ between them.
struct BandTables {
    kr: BandTable,
    kt: Option<BandTable>,
}

/// The largest |table − direct bin mean| the band-table builds measured between their nodes.
pub static TABLE_MAX_ERROR: std::sync::Mutex<f64> = std::sync::Mutex::new(0.0);

impl BandTables {
    fn new(stack: &Stack, band: &BandPlan) -> Result<Self, Error> {
        let transparent = stack.substrate().index_at(550.0).is_ok_and(|n| n.im == 0.0);
        let build = |channel| -> Result<BandTable, Error> {
            let table = BandTable::build(band, &BandTableSpec::new(channel, TABLE_ANGLE_NODES))?;
            if let Ok(mut m) = TABLE_MAX_ERROR.lock() {
                *m = m.max(table.report().max_abs_error);
            }
            Ok(table)
        };
        Ok(Self {
            kr: build(Channel::R)?,
            kt: transparent.then(|| build(Channel::T)).transpose()?,
        })
    }
}

impl SideOptics for BandTables {
    fn specular(&self, cos_i: f64) -> (Spectrum, Spectrum) {
        let (mut kr, mut kt) = (Spectrum::ZERO, Spectrum::ZERO);
        self.kr.lookup_into(cos_i, &mut kr.0);
        if let Some(t) = &self.kt {
            t.lookup_into(cos_i, &mut kt.0);
        }
        (kr, kt)
    }

    fn diffuse(&self, _: f64, _: f64, _: f64) -> Spectrum {
        Spectrum::ZERO
    }
}

/// Rough film, `--direct`: k_r (Eqs. 9–10) and k_d (Eqs. 15–17, the rough module's default
/// reciprocal form) from the rough module at every band sub-sample, averaged per bin.
struct DirectRough {
    band: BandPlan,
    plan: RoughPlan,
}

impl DirectRough {
    fn new(stack: &Stack, band: &BandPlan) -> Result<Self, Error> {
        Ok(Self {
            band: band.clone(),
            plan: RoughPlan::new(stack, &subsamples(band))?,
        })
    }
}

impl SideOptics for DirectRough {
    fn specular(&self, cos_i: f64) -> (Spectrum, Spectrum) {
        let mut values = vec![0.0; self.plan.len()];
        self.plan.kr_into(cos_i, &mut values);
        (bin_means(&self.band, &values), Spectrum::ZERO)
    }

    fn diffuse(&self, cos_l: f64, cos_i: f64, cos_azimuth: f64) -> Spectrum {
        let mut values = vec![0.0; self.plan.len()];
        self.plan.kd_into(
            cos_l,
            cos_i,
            cos_azimuth,
            DiffuseForm::Reciprocal,
            &mut values,
        );
        bin_means(&self.band, &values)
    }
}

/// Wavelengths (nm) at which the bare He–Torrance BRDF of a perfect reflector is evaluated per
/// hit in table mode (see [`TableRough`]).
pub const RHO_NODES_NM: [f64; 5] = [380.0, 480.0, 580.0, 680.0, 780.0];

/// Rough film from tables: the tables module's rough tables, binned like a smooth film's.
///
/// - k_r (Eqs. 9–10): a [`SpectralTable`] of the rough specular reflectance ([`RoughSpecular`]).
/// - k_d (Eqs. 15–17, reciprocal form): [`DiffuseFactors`], the exact factorisation
///   k_d,pol(l, v, φ) = η_d²(l, v, φ) · F_pol(l) · G_pol(v) into a light-side and a view-side table
///   times the bare He–Torrance seed η_d² = ρ_dd + ρ_ud (Eq. 15). F and G are binned at the angle
///   nodes (bin means over the band sub-samples), so a hit costs four binned lookups and the seed.
/// - The seed has no interference, only its smooth λ dependence, and a direct evaluation costs about
///   1 µs: ρ_dd = |F(θ_b)|²·U with U the He–Torrance BRDF of a perfect reflector, evaluated at the
///   five [`RHO_NODES_NM`] and interpolated quadratically in 1/λ (of ln U) to the bin centres, and the
///   substrate's Fresnel factor |F(θ_b)|² evaluated at every bin centre. (Measured once on six
///   direction pairs at the 32 bin centres, Al, Si and Cu at σ0 = 25 and 50 nm under n = 1 and 1.4:
///   ≤ 1.8% of the peak; linear interpolation of ρ_dd itself was off by up to 15%.)
struct TableRough {
    kr: AngleTable,
    light_s: AngleTable,
    light_p: AngleTable,
    view_s: AngleTable,
    view_p: AngleTable,
    /// The bare interface at each ρ node, with n₀/n_N there.
    rho_nodes: Vec<(RoughSample, f64)>,
    /// The bare interface at each bin centre (for its Fresnel factor), with n₀/n_N there.
    bin_interfaces: Vec<(RoughSample, f64)>,
    /// ρ_ud = a/π.
    uniform_diffuse: f64,
    /// For every bin: the first of three consecutive ρ nodes and their Lagrange weights in 1/λ.
    rho_weights: [(usize, [f64; 3]); BINS],
}

/// Bin means of every plane of `channels` of `table` over the band sub-samples, at its angle nodes.
fn binned_planes(
    table: &SpectralTable,
    channels: &[Channel],
    band: &BandPlan,
) -> Result<Vec<AngleTable>, Error> {
    let cos_nodes = table.angle_nodes_cos_theta();
    let sub = subsamples(band);
    channels
        .iter()
        .map(|&channel| {
            let plane = table.plane(channel)?;
            let values = cos_nodes
                .iter()
                .map(|&c| {
                    let v: Vec<f64> = sub.iter().map(|&w| plane.lookup(c, w) as f64).collect();
                    bin_means(band, &v)
                })
                .collect();
            Ok(AngleTable::new(cos_nodes.clone(), values))
        })
        .collect()
}

/// cos θ in medium N of a direction at cos θ₀ in the ambient medium, for n₀/n_N = `ratio`, or
/// `None` if it is evanescent there.
fn cos_in_medium_n(cos0: f64, ratio: f64) -> Option<f64> {
    let sin2 = ratio * ratio * (1.0 - cos0 * cos0).max(0.0);
    (sin2 < 1.0).then(|| (1.0 - sin2).sqrt())
}

fn ambient_over_medium_n(stack: &Stack, sample: &RoughSample) -> Result<f64, Error> {
    Ok(stack.ambient().index_at(sample.wavelength_nm())?.re / sample.interface().index_above())
}

impl TableRough {
    fn new(stack: &Stack, band: &BandPlan) -> Result<Self, Error> {
        let spec = TableSpec::reflectance()
            .with_wavelength_range_nm(FIRST_NM, LAST_NM)
            .with_uniform_nodes(TABLE_ANGLE_NODES, ROUGH_WAVELENGTH_NODES);
        let kr_table: SpectralTable = SpectralTable::build_from(&RoughSpecular(stack), &spec)?;
        let kr = binned_planes(&kr_table, &[Channel::R], band)?.remove(0);
        let factors: DiffuseFactors =
            DiffuseFactors::build(stack, DiffuseForm::Reciprocal, &spec.grid)?;
        let s_and_p = [
            Channel::new(Quantity::Reflectance, Polarization::S),
            Channel::new(Quantity::Reflectance, Polarization::P),
        ];
        let mut light = binned_planes(factors.light(), &s_and_p, band)?;
        let mut view = binned_planes(factors.view(), &s_and_p, band)?;
        let (light_p, light_s) = (light.remove(1), light.remove(0));
        let (view_p, view_s) = (view.remove(1), view.remove(0));
        let uniform_diffuse = stack
            .roughness()
            .map_or(0.0, |r| r.uniform_diffuse_albedo / std::f64::consts::PI);
        let with_ratio = |w: f64| -> Result<(RoughSample, f64), Error> {
            let sample = RoughSample::from_stack(stack, w)?;
            let ratio = ambient_over_medium_n(stack, &sample)?;
            Ok((sample, ratio))
        };
        let rho_nodes = RHO_NODES_NM
            .iter()
            .map(|&w| with_ratio(w))
            .collect::<Result<Vec<_>, _>>()?;
        let bin_interfaces = (0..BINS)
            .map(|b| with_ratio(bin_centre_nm(b)))
            .collect::<Result<Vec<_>, _>>()?;
        let mut rho_weights = [(0usize, [0.0; 3]); BINS];
        for (b, slot) in rho_weights.iter_mut().enumerate() {
            let w = bin_centre_nm(b);
            let nearest = RHO_NODES_NM
                .iter()
                .enumerate()
                .min_by(|a, b| (a.1 - w).abs().total_cmp(&(b.1 - w).abs()))
                .map_or(1, |(i, _)| i)
                .clamp(1, RHO_NODES_NM.len() - 2);
            let k = nearest - 1;
            let xs = [0, 1, 2].map(|a| 1.0 / RHO_NODES_NM[k + a]);
            let x = 1.0 / w;
            let mut weights = [1.0; 3];
            for (a, wa) in weights.iter_mut().enumerate() {
                for (c, &xc) in xs.iter().enumerate() {
                    if c != a {
                        *wa *= (x - xc) / (xs[a] - xc);
                    }
                }
            }
            *slot = (k, weights);
        }
        Ok(Self {
            kr,
            light_s,
            light_p,
            view_s,
            view_p,
            rho_nodes,
            bin_interfaces,
            uniform_diffuse,
            rho_weights,
        })
    }
}

impl SideOptics for TableRough {
    fn specular(&self, cos_i: f64) -> (Spectrum, Spectrum) {
        (self.kr.lookup(cos_i), Spectrum::ZERO)
    }

    fn diffuse(&self, cos_l: f64, cos_i: f64, cos_azimuth: f64) -> Spectrum {
        // U (ρ_dd of a perfect reflector, in medium N) at the nodes; a direction evanescent in
        // medium N carries no light to the rough interface (k_d = 0).
        let mut unit = [0.0; RHO_NODES_NM.len()];
        for (u, (sample, ratio)) in unit.iter_mut().zip(&self.rho_nodes) {
            let (Some(cl), Some(ci)) = (
                cos_in_medium_n(cos_l, *ratio),
                cos_in_medium_n(cos_i, *ratio),
            ) else {
                return Spectrum::ZERO;
            };
            *u = sample
                .interface()
                .directional_diffuse_perfect_reflector(cl, ci, cos_azimuth);
        }
        let ln_unit = unit.map(|u| if u > 0.0 { u.ln() } else { 0.0 });
        let (sl, si) = (self.light_s.lookup(cos_l), self.view_s.lookup(cos_i));
        let (pl, pi) = (self.light_p.lookup(cos_l), self.view_p.lookup(cos_i));
        let mut out = Spectrum::ZERO;
        for b in 0..BINS {
            let (k, w) = self.rho_weights[b];
            let u = &unit[k..k + 3];
            let unit_b = if u.iter().all(|&x| x > 0.0) {
                let l = &ln_unit[k..k + 3];
                (w[0] * l[0] + w[1] * l[1] + w[2] * l[2]).exp()
            } else {
                // U vanishes somewhere (grazing): the mean of its neighbours, never NaN.
                0.5 * (u[0].max(0.0) + u[2].max(0.0)) * f64::from(u[1] > 0.0)
            };
            // The Fresnel factor at θ_b, cos θ_b = |ω_l + ω_i|/2 in medium N.
            let (sample, ratio) = &self.bin_interfaces[b];
            let (Some(cl), Some(ci)) = (
                cos_in_medium_n(cos_l, *ratio),
                cos_in_medium_n(cos_i, *ratio),
            ) else {
                continue;
            };
            let (s_l, s_i) = (
                (1.0 - cl * cl).max(0.0).sqrt(),
                (1.0 - ci * ci).max(0.0).sqrt(),
            );
            let h2 =
                (s_l - s_i).powi(2) + 2.0 * s_l * s_i * (1.0 + cos_azimuth) + (cl + ci).powi(2);
            let cos_b = (0.5 * h2.sqrt()).min(1.0);
            let rho = unit_b * sample.interface().fresnel_reflectance(cos_b) + self.uniform_diffuse;
            out.0[b] = rho as f32 * 0.5 * (sl.0[b] * si.0[b] + pl.0[b] * pi.0[b]);
        }
        out
    }
}
