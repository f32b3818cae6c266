//! Spectra and the optics of a coated (or bare) surface: k_r, k_t (Eq. 7) and k_d (Eq. 8).
//!
//! Everything the tracer carries is a spectrum over [`BINS`] wavelength bins. Each film is
//! evaluated once per bin per hit, either from precomputed tables (the paper's Sec. 5: "a
//! reflectance and transmittance at the intersection are linearly interpolated from the
//! pre-calculated tables") or, with `--direct`, by the crate directly.

use std::ops::{Add, AddAssign, Mul};

use multifilm::colour::{BandOptions, BandPlan, Bins};
use multifilm::rough::{DiffuseForm, RoughPlan, RoughSample};
use multifilm::table::{Channel, ErrorCheck, SpectralTable, TableSpec};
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
}

impl Film {
    /// Prepares a stack for rendering.
    ///
    /// # Errors
    /// Whatever the crate reports for the stack at the bin wavelengths.
    pub fn new(name: String, stack: &Stack, evaluation: Evaluation) -> Result<Self, Error> {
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
/// Wavelength nodes of the spectral tables over [`FIRST_NM`, `LAST_NM`] (1 nm apart).
pub const TABLE_WAVELENGTH_NODES: usize = 401;
/// The range of the tracer's bins in nm (the CIE F8 data cover 380–780 nm).
pub const FIRST_NM: f64 = 380.0;
/// The end of the bins' range in nm.
pub const LAST_NM: f64 = 780.0;

fn side_optics(stack: &Stack, evaluation: Evaluation) -> Result<Box<dyn SideOptics>, Error> {
    let band = BandPlan::new(&stack.clone().smooth(), bins(), BandOptions::default())?;
    let rough = stack.roughness().is_some_and(|r| r.rms_height_nm > 0.0);
    Ok(match (evaluation, rough) {
        (Evaluation::Direct, false) => Box::new(DirectSmooth { band }),
        (Evaluation::Table, false) => Box::new(BinnedTable::smooth(stack, &band)?),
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

    /// Uniform nodes in cos θ over [0, 1] with the values `f(cos θ)`.
    fn from_fn(f: impl Fn(f64) -> Spectrum) -> Self {
        let cos_nodes: Vec<f64> = (0..TABLE_ANGLE_NODES)
            .map(|i| i as f64 / (TABLE_ANGLE_NODES - 1) as f64)
            .collect();
        let values = cos_nodes.iter().map(|&c| f(c)).collect();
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

/// Smooth film from tables: per-bin k_r (and k_t) at the angle nodes of the tables module's
/// [`SpectralTable`] (R and T on 91 cos θ × 401 wavelength nodes, bilinear), each node value the
/// mean of the table over the bin's band sub-samples. The angle interpolation is linear between
/// the same nodes, so a lookup equals the bin mean of the module's bilinear lookups at that cos θ.
struct BinnedTable {
    kr: AngleTable,
    kt: Option<AngleTable>,
}

/// The largest |table − direct| the spectral-table builds measured between their nodes.
pub static TABLE_MAX_ERROR: std::sync::Mutex<f64> = std::sync::Mutex::new(0.0);

impl BinnedTable {
    fn smooth(stack: &Stack, band: &BandPlan) -> Result<Self, Error> {
        let transparent = stack.substrate().index_at(550.0).is_ok_and(|n| n.im == 0.0);
        let channels: &[Channel] = if transparent {
            &[Channel::R, Channel::T]
        } else {
            &[Channel::R]
        };
        let spec = TableSpec::reflectance()
            .with_channels(channels)
            .with_wavelength_range_nm(FIRST_NM, LAST_NM)
            .with_nodes(TABLE_ANGLE_NODES, TABLE_WAVELENGTH_NODES)
            .with_error_check(ErrorCheck::BetweenNodes);
        let table: SpectralTable = SpectralTable::build(stack, &spec)?;
        if let Some(e) = table.report().max_error_checked {
            if let Ok(mut m) = TABLE_MAX_ERROR.lock() {
                *m = m.max(e);
            }
        }
        let cos_nodes = table.angle_nodes_cos_theta();
        let sub = subsamples(band);
        let binned = |channel: Channel| -> Result<AngleTable, Error> {
            let plane = table.plane(channel)?;
            let values = cos_nodes
                .iter()
                .map(|&c| {
                    let v: Vec<f64> = sub.iter().map(|&w| plane.lookup(c, w) as f64).collect();
                    bin_means(band, &v)
                })
                .collect();
            Ok(AngleTable::new(cos_nodes.clone(), values))
        };
        Ok(Self {
            kr: binned(Channel::R)?,
            kt: if transparent {
                Some(binned(Channel::T)?)
            } else {
                None
            },
        })
    }
}

impl SideOptics for BinnedTable {
    fn specular(&self, cos_i: f64) -> (Spectrum, Spectrum) {
        let kt = self.kt.as_ref().map_or(Spectrum::ZERO, |t| t.lookup(cos_i));
        (self.kr.lookup(cos_i), kt)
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

/// Rough film from tables, with k_d factorised.
///
/// In the rough module's default (reciprocal) form k_d is, per polarization, a product over the
/// boundaries of factors that each depend on the light or on the view direction alone, times the
/// seed η_d² = ρ_dd + ρ_ud of the bare He–Torrance interface in medium N (Eq. 15):
/// k_d,pol(l, i, φ) = F_pol(l) F_pol(i) ρ_N(l_N, i_N, φ) (tested in `tests/tracer.rs`). So
/// F_pol(θ)² = k_d,pol(θ, θ, 180°)/ρ_N(θ_N, θ_N, 180°) is tabulated over cos θ, per bin as the
/// root mean square over the bin's band sub-samples, and at a hit
/// k_d = ρ_N(l_N, i_N, φ) · ½ [F_s(l) F_s(i) + F_p(l) F_p(i)].
/// ρ_dd = |F(θ_b)|²·U with U the He–Torrance BRDF of a perfect reflector: U has no spectral
/// structure but its λ dependence, so it is evaluated at the five [`RHO_NODES_NM`] and
/// interpolated quadratically in 1/λ (of ln U) to the bin centres, while the substrate's Fresnel
/// factor |F(θ_b)|² is evaluated at every bin centre (measured: ≤ 1.8% of the peak over Al, Si
/// and Cu at σ0 = 25 and 50 nm; linear interpolation of ρ_dd itself was off by up to 15%).
/// k_r is tabulated like a smooth film's R: bin means of the rough module's k_r (Eqs. 9–10).
struct TableRough {
    kr: AngleTable,
    factor_s: AngleTable,
    factor_p: AngleTable,
    /// The bare interface at each ρ node, with n₀/n_N there.
    rho_nodes: Vec<(RoughSample, f64)>,
    /// The bare interface at each bin centre (for its Fresnel factor), with n₀/n_N there.
    bin_interfaces: Vec<(RoughSample, f64)>,
    /// ρ_ud = a/π.
    uniform_diffuse: f64,
    /// For every bin: the first of three consecutive ρ nodes and their Lagrange weights in 1/λ.
    rho_weights: [(usize, [f64; 3]); BINS],
}

/// cos θ in medium N of a direction at cos θ₀ in the ambient medium, for n₀/n_N = `ratio` < 1.
fn cos_in_medium_n(cos0: f64, ratio: f64) -> f64 {
    let sin2 = ratio * ratio * (1.0 - cos0 * cos0).max(0.0);
    (1.0 - sin2).max(0.0).sqrt()
}

fn ambient_over_medium_n(stack: &Stack, sample: &RoughSample) -> Result<f64, Error> {
    Ok(stack.ambient().index_at(sample.wavelength_nm())?.re / sample.interface().index_above())
}

impl TableRough {
    fn new(stack: &Stack, band: &BandPlan) -> Result<Self, Error> {
        let direct = DirectRough::new(stack, band)?;
        let uniform_diffuse = stack
            .roughness()
            .map_or(0.0, |r| r.uniform_diffuse_albedo / std::f64::consts::PI);
        let ratios = direct
            .plan
            .samples()
            .iter()
            .map(|s| ambient_over_medium_n(stack, s))
            .collect::<Result<Vec<_>, _>>()?;
        // F_pol(θ)² at every sub-sample, then the root mean square per bin.
        let factors = |cos: f64| -> (Spectrum, Spectrum) {
            let c = cos.max(0.02);
            let mut fs = Vec::with_capacity(direct.plan.len());
            let mut fp = Vec::with_capacity(direct.plan.len());
            for (sample, &ratio) in direct.plan.samples().iter().zip(&ratios) {
                let kd = sample.diffuse(c, c, -1.0, DiffuseForm::Reciprocal);
                let cn = cos_in_medium_n(c, ratio);
                let rho = sample.interface().directional_diffuse(cn, cn, -1.0) + uniform_diffuse;
                let f2 = |x: f64| if rho > 0.0 { x / rho } else { 0.0 };
                fs.push(f2(kd.s));
                fp.push(f2(kd.p));
            }
            let rms = |v: &[f64]| {
                let mut m = bin_means(&direct.band, v);
                for x in &mut m.0 {
                    *x = x.max(0.0).sqrt();
                }
                m
            };
            (rms(&fs), rms(&fp))
        };
        let nodes: Vec<(Spectrum, Spectrum)> = (0..TABLE_ANGLE_NODES)
            .map(|i| factors(i as f64 / (TABLE_ANGLE_NODES - 1) as f64))
            .collect();
        let cos_nodes: Vec<f64> = (0..TABLE_ANGLE_NODES)
            .map(|i| i as f64 / (TABLE_ANGLE_NODES - 1) as f64)
            .collect();
        let factor_s = AngleTable::new(cos_nodes.clone(), nodes.iter().map(|n| n.0).collect());
        let factor_p = AngleTable::new(cos_nodes, nodes.iter().map(|n| n.1).collect());
        let kr = AngleTable::from_fn(|c| direct.specular(c).0);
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
            factor_s,
            factor_p,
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
        // ln U at the nodes (U = ρ_dd of a perfect reflector, in medium N).
        let mut ln_unit = [0.0; RHO_NODES_NM.len()];
        for (u, (sample, ratio)) in ln_unit.iter_mut().zip(&self.rho_nodes) {
            let (cl, ci) = (
                cos_in_medium_n(cos_l, *ratio),
                cos_in_medium_n(cos_i, *ratio),
            );
            let unit =
                sample
                    .interface()
                    .directional_diffuse_perfect_reflector(cl, ci, cos_azimuth);
            *u = if unit > 0.0 {
                unit.ln()
            } else {
                f64::NEG_INFINITY
            };
        }
        let (sl, si) = (self.factor_s.lookup(cos_l), self.factor_s.lookup(cos_i));
        let (pl, pi) = (self.factor_p.lookup(cos_l), self.factor_p.lookup(cos_i));
        let mut out = Spectrum::ZERO;
        for b in 0..BINS {
            let (k, w) = self.rho_weights[b];
            let ln_u = w[0] * ln_unit[k] + w[1] * ln_unit[k + 1] + w[2] * ln_unit[k + 2];
            let unit = if ln_u.is_finite() { ln_u.exp() } else { 0.0 };
            // The Fresnel factor at θ_b, cos θ_b = |ω_l + ω_i|/2 in medium N.
            let (sample, ratio) = &self.bin_interfaces[b];
            let (cl, ci) = (
                cos_in_medium_n(cos_l, *ratio),
                cos_in_medium_n(cos_i, *ratio),
            );
            let (s_l, s_i) = (
                (1.0 - cl * cl).max(0.0).sqrt(),
                (1.0 - ci * ci).max(0.0).sqrt(),
            );
            let h2 =
                (s_l - s_i).powi(2) + 2.0 * s_l * s_i * (1.0 + cos_azimuth) + (cl + ci).powi(2);
            let cos_b = (0.5 * h2.sqrt()).min(1.0);
            let rho = unit * sample.interface().fresnel_reflectance(cos_b) + self.uniform_diffuse;
            out.0[b] = rho as f32 * 0.5 * (sl.0[b] * si.0[b] + pl.0[b] * pi.0[b]);
        }
        out
    }
}
