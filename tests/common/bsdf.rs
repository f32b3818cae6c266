//! The statistical test harness every BSDF model of `multifilm::bsdf` shares (issue 14): generic
//! over `&dyn Bsdf`, fixed seeds, the sample count a parameter (CI runs a small version, an
//! ignored release test ≥ 10⁶ samples per case).
//!
//! - [`chi2`]: goodness of fit of `sample` against `pdf` (as pbrt-v4's `bsdfs_test` and Mitsuba 3's
//!   `chi2` do): a (cos θ, φ) histogram of the continuous samples over the whole sphere against
//!   the pdf integrated over each cell (adaptive Gauss–Legendre cubature), one extra cell per delta
//!   lobe (its count against N × its reported selection probability) and one for `None` samples,
//!   cells of small expected count pooled, the p-value from the chi-square distribution
//!   ([`chi2_sf`], the regularised incomplete gamma written here). Compare it with
//!   [`sidak_alpha`]`(0.01, cases)`.
//! - [`agreement`]: a continuous sample's f and pdf equal `eval` and `pdf` at its direction.
//! - [`furnace`]: the white furnace with the sampler's own weights (Σ f·|cos|/pdf, deltas f/pdf),
//!   mean and standard error, averaged over the hero wavelengths; [`furnace_cosine`] the same
//!   integral by cosine-weighted sampling (the baseline of a sampler's efficiency).
//! - [`sweep`]: no NaN, no infinity, no negative value on random direction pairs and samples,
//!   grazing, below-horizon and degenerate inputs and hits included.

use multifilm::bsdf::{Bsdf, Hit, Lobe, Sample, Vec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

// ---------------------------------------------------------------------------------------------
// Directions and hits

/// The unit direction at polar angle `theta_deg` from the normal (z) and azimuth `phi_deg`.
pub fn dir(theta_deg: f64, phi_deg: f64) -> Vec3 {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()]
}

/// ωo at the polar angles a chi-square case list uses: normal to 85°.
pub const CASE_ANGLES_DEG: [f64; 6] = [0.0, 20.0, 40.0, 60.0, 75.0, 85.0];

/// A hero set as pbrt-v4 draws it: λ₀ uniform in 360–830 nm, then λ₀ + k·470/n nm wrapped into
/// the range (+117.5 nm for n = 4).
pub fn hero(rng: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
    let l0 = rng.gen_range(360.0..830.0);
    (0..n)
        .map(|k| 360.0 + (l0 - 360.0 + k as f64 * 470.0 / n as f64) % 470.0)
        .collect()
}

/// A uniformly distributed unit direction.
pub fn uniform_sphere(rng: &mut ChaCha8Rng) -> Vec3 {
    let z: f64 = rng.gen_range(-1.0..1.0);
    let phi = rng.gen_range(0.0..2.0 * PI);
    let s = (1.0 - z * z).max(0.0).sqrt();
    [s * phi.cos(), s * phi.sin(), z]
}

/// A cosine-distributed unit direction in the hemisphere of `sign` (±1), and its pdf.
fn cosine_hemisphere(rng: &mut ChaCha8Rng, sign: f64) -> (Vec3, f64) {
    let (u1, u2): (f64, f64) = (rng.r#gen(), rng.r#gen());
    let r = u1.sqrt();
    let phi = 2.0 * PI * u2;
    let z = (1.0 - u1).max(0.0).sqrt();
    ([r * phi.cos(), r * phi.sin(), sign * z], z / PI)
}

fn norm(w: Vec3) -> f64 {
    (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt()
}

// ---------------------------------------------------------------------------------------------
// The chi-square distribution

/// ln Γ(x) for x > 0: Stirling's series after shifting x up to ≥ 15 (error < 1e-14).
pub fn ln_gamma(x: f64) -> f64 {
    let mut shift = 0.0;
    let mut x = x;
    while x < 15.0 {
        shift -= x.ln();
        x += 1.0;
    }
    let inv = 1.0 / x;
    let inv2 = inv * inv;
    // 1/(12x) − 1/(360x³) + 1/(1260x⁵) − 1/(1680x⁷)
    let series = inv * (1.0 / 12.0 - inv2 * (1.0 / 360.0 - inv2 * (1.0 / 1260.0 - inv2 / 1680.0)));
    shift + (x - 0.5) * x.ln() - x + 0.5 * (2.0 * PI).ln() + series
}

/// The regularised upper incomplete gamma Q(a, x) = Γ(a, x)/Γ(a) for a > 0, x ≥ 0: the power
/// series of P for x < a + 1, else the continued fraction of Q (modified Lentz).
pub fn gamma_q(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let log_prefactor = a * x.ln() - x - ln_gamma(a);
    if x < a + 1.0 {
        // P(a, x) = e^{−x} x^a / Γ(a+1) · Σ x^n / ((a+1)…(a+n))
        let mut term = 1.0 / a;
        let mut sum = term;
        let mut ap = a;
        for _ in 0..10_000 {
            ap += 1.0;
            term *= x / ap;
            sum += term;
            if term.abs() < sum.abs() * 1e-17 {
                break;
            }
        }
        (1.0 - sum * log_prefactor.exp()).clamp(0.0, 1.0)
    } else {
        // Q(a, x) = e^{−x} x^a / Γ(a) · 1/(x+1−a− 1·(1−a)/(x+3−a− 2·(2−a)/(x+5−a− …)))
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        (h * log_prefactor.exp()).clamp(0.0, 1.0)
    }
}

/// The survival function of the chi-square distribution: P(X ≥ `statistic`) for `dof` degrees
/// of freedom (1 for dof = 0 and statistic 0).
pub fn chi2_sf(statistic: f64, dof: usize) -> f64 {
    if dof == 0 {
        return if statistic > 0.0 { 0.0 } else { 1.0 };
    }
    gamma_q(dof as f64 / 2.0, statistic / 2.0)
}

/// The per-case significance for an overall significance `alpha` over `cases` cases (Šidák).
pub fn sidak_alpha(alpha: f64, cases: usize) -> f64 {
    1.0 - (1.0 - alpha).powf(1.0 / cases.max(1) as f64)
}

// ---------------------------------------------------------------------------------------------
// Chi-square goodness of fit

/// The histogram and the cubature of [`chi2`].
#[derive(Debug, Clone, Copy)]
pub struct Chi2Config {
    /// Samples drawn (≥ 10⁶ for the large version).
    pub samples: usize,
    /// Bins in cos θ over [−1, 1] (the whole sphere: reflection and transmission).
    pub cos_bins: usize,
    /// Bins in φ over [0, 2π).
    pub phi_bins: usize,
    /// Cells whose expected count is below this are pooled.
    pub min_expected: f64,
    /// The cubature stops refining a cell when two levels agree to this many expected counts.
    pub cubature_tolerance: f64,
    /// The deepest refinement of a cell (each level splits it in four).
    pub cubature_depth: u32,
    /// The seed of the sample numbers.
    pub seed: u64,
}

impl Chi2Config {
    /// `samples` samples on a 40 × 80 histogram, pooling below 5 expected counts.
    pub fn new(samples: usize) -> Self {
        Self {
            samples,
            cos_bins: 40,
            phi_bins: 80,
            min_expected: 5.0,
            cubature_tolerance: 1e-3,
            cubature_depth: 6,
            seed: 0x5eed_c412,
        }
    }
}

/// What [`chi2`] found.
#[derive(Debug, Clone)]
pub struct Chi2Result {
    /// The chi-square statistic after pooling.
    pub statistic: f64,
    /// Its degrees of freedom (cells after pooling − 1).
    pub dof: usize,
    /// P(X ≥ statistic) of the histogram (delta and `None` cells included).
    pub p_value: f64,
    /// The p-value of the delta fractions alone: a chi-square over the cells {each delta lobe,
    /// every other sample} against N × each lobe's reported selection probability (a test
    /// with more power on a wrong selection probability than the whole histogram has).
    pub delta_p_value: f64,
    /// Samples in a cell whose expected count is exactly 0 (a sampler reaching where its pdf is
    /// 0): any makes the p-value 0.
    pub outside_support: usize,
    /// Per delta lobe seen or reported: the lobe, its count, its reported selection probability
    /// and how far the reported probabilities of its samples spread (max − min).
    pub deltas: Vec<(Lobe, usize, f64, f64)>,
    /// Continuous samples, and samples that were `None`.
    pub continuous: usize,
    /// Samples that were `None`.
    pub none: usize,
    /// The pdf integrated over the sphere (the continuous lobes' total selection probability).
    pub pdf_integral: f64,
    /// Continuous samples whose reported pdf is not finite and positive, or whose direction
    /// is not unit length.
    pub malformed: usize,
}

impl Chi2Result {
    /// Whether the case passes at the per-case significance `alpha` (split over its two tests,
    /// the histogram and the delta fractions, by Šidák).
    pub fn passes(&self, alpha: f64) -> bool {
        let each = sidak_alpha(alpha, 2);
        self.p_value >= each
            && self.delta_p_value >= each
            && self.outside_support == 0
            && self.malformed == 0
    }
}

/// 4-point Gauss–Legendre nodes and weights on [−1, 1].
const GL4: [(f64, f64); 4] = [
    (-0.861_136_311_594_052_6, 0.347_854_845_137_453_8),
    (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.861_136_311_594_052_6, 0.347_854_845_137_453_8),
];

/// ∫∫ pdf dω over the cell [z0, z1] × [p0, p1] in (cos θ, φ) (dω = d cos θ dφ), 4 × 4 Gauss.
fn cell_gauss(pdf: &dyn Fn(Vec3) -> f64, z0: f64, z1: f64, p0: f64, p1: f64) -> f64 {
    let (zc, zh) = (0.5 * (z0 + z1), 0.5 * (z1 - z0));
    let (pc, ph) = (0.5 * (p0 + p1), 0.5 * (p1 - p0));
    let mut sum = 0.0;
    for &(xz, wz) in &GL4 {
        let z = zc + zh * xz;
        let s = (1.0 - z * z).max(0.0).sqrt();
        for &(xp, wp) in &GL4 {
            let p = pc + ph * xp;
            sum += wz * wp * pdf([s * p.cos(), s * p.sin(), z]);
        }
    }
    sum * zh * ph
}

/// The cell integral refined until the cell and its four quarters agree to `tol` (or `depth`).
fn cell_adaptive(
    pdf: &dyn Fn(Vec3) -> f64,
    (z0, z1, p0, p1): (f64, f64, f64, f64),
    whole: f64,
    tol: f64,
    depth: u32,
) -> f64 {
    let (zm, pm) = (0.5 * (z0 + z1), 0.5 * (p0 + p1));
    let quarters = [
        (z0, zm, p0, pm),
        (zm, z1, p0, pm),
        (z0, zm, pm, p1),
        (zm, z1, pm, p1),
    ];
    let parts = quarters.map(|(a, b, c, d)| cell_gauss(pdf, a, b, c, d));
    let refined: f64 = parts.iter().sum();
    if depth == 0 || (refined - whole).abs() <= tol {
        return refined;
    }
    quarters
        .iter()
        .zip(parts)
        .map(|(&q, part)| cell_adaptive(pdf, q, part, tol / 4.0, depth - 1))
        .sum()
}

/// The histogram cell of a unit direction.
fn cell_of(w: Vec3, cos_bins: usize, phi_bins: usize) -> usize {
    let z = w[2].clamp(-1.0, 1.0);
    let i = (((z + 1.0) * 0.5 * cos_bins as f64) as usize).min(cos_bins - 1);
    let mut phi = w[1].atan2(w[0]);
    if phi < 0.0 {
        phi += 2.0 * PI;
    }
    let j = ((phi / (2.0 * PI) * phi_bins as f64) as usize).min(phi_bins - 1);
    i * phi_bins + j
}

/// Chi-square goodness of fit of `bsdf.sample` against `bsdf.pdf` at one hit and ωo (see the
/// module docs).
pub fn chi2(bsdf: &dyn Bsdf, hit: &Hit<'_>, wo: Vec3, cfg: &Chi2Config) -> Chi2Result {
    let (nz, np) = (cfg.cos_bins, cfg.phi_bins);
    let n = cfg.samples as f64;
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let mut f = vec![0.0; hit.wavelengths_nm.len()];
    let mut observed = vec![0usize; nz * np];
    let mut deltas: Vec<(Lobe, usize, f64, f64)> = Vec::new();
    let (mut continuous, mut none, mut malformed) = (0, 0, 0);
    for _ in 0..cfg.samples {
        let u = [rng.r#gen(), rng.r#gen(), rng.r#gen()];
        match bsdf.sample(hit, wo, u, &mut f) {
            None => none += 1,
            Some(s) if s.is_delta() => match deltas.iter_mut().find(|d| d.0 == s.lobe) {
                Some(d) => {
                    d.1 += 1;
                    d.3 = d.3.max((s.pdf - d.2).abs());
                }
                None => deltas.push((s.lobe, 1, s.pdf, 0.0)),
            },
            Some(s) => {
                if !(s.pdf.is_finite() && s.pdf > 0.0 && (norm(s.wi) - 1.0).abs() < 1e-9) {
                    malformed += 1;
                    continue;
                }
                continuous += 1;
                observed[cell_of(s.wi, nz, np)] += 1;
            }
        }
    }

    // Expected counts per cell.
    let pdf = |w: Vec3| bsdf.pdf(hit, wo, w);
    let (dz, dp) = (2.0 / nz as f64, 2.0 * PI / np as f64);
    let tol = cfg.cubature_tolerance / n;
    let mut expected = vec![0.0; nz * np];
    for i in 0..nz {
        for j in 0..np {
            let cell = (
                -1.0 + i as f64 * dz,
                -1.0 + (i + 1) as f64 * dz,
                j as f64 * dp,
                (j + 1) as f64 * dp,
            );
            let whole = cell_gauss(&pdf, cell.0, cell.1, cell.2, cell.3);
            let mass = cell_adaptive(&pdf, cell, whole, tol, cfg.cubature_depth);
            expected[i * np + j] = mass * n;
        }
    }
    let pdf_integral = expected.iter().sum::<f64>() / n;

    // Every cell as (observed, expected), the delta lobes and the None samples included.
    let mut cells: Vec<(f64, f64)> = observed
        .iter()
        .zip(&expected)
        .map(|(&o, &e)| (o as f64, e))
        .collect();
    let delta_mass: f64 = deltas.iter().map(|d| d.2).sum();
    for d in &deltas {
        cells.push((d.1 as f64, d.2 * n));
    }
    if none > 0 {
        let rest = (1.0 - pdf_integral - delta_mass).max(0.0);
        cells.push((none as f64, rest * n));
    }
    // The delta fractions alone.
    let delta_p_value = if deltas.is_empty() {
        1.0
    } else {
        let rest_o = n - deltas.iter().map(|d| d.1 as f64).sum::<f64>();
        let rest_e = n * (1.0 - delta_mass);
        let mut s = deltas
            .iter()
            .map(|d| (d.1 as f64 - d.2 * n).powi(2) / (d.2 * n).max(1e-300))
            .sum::<f64>();
        if rest_e > 0.0 {
            s += (rest_o - rest_e).powi(2) / rest_e;
        } else if rest_o > 0.0 {
            s = f64::INFINITY;
        }
        let dof = deltas.len() - usize::from(rest_e <= 0.0);
        if s.is_finite() { chi2_sf(s, dof) } else { 0.0 }
    };
    let outside_support = cells
        .iter()
        .filter(|(o, e)| *e == 0.0 && *o > 0.0)
        .map(|(o, _)| *o as usize)
        .sum();

    // Pool the cells of small expected count (smallest first) until the pool is large enough.
    cells.retain(|c| c.1 > 0.0 || c.0 > 0.0);
    cells.sort_by(|a, b| a.1.total_cmp(&b.1));
    let (mut statistic, mut kept) = (0.0, 0usize);
    let (mut pool_o, mut pool_e) = (0.0, 0.0);
    for &(o, e) in &cells {
        if e < cfg.min_expected || (pool_e > 0.0 && pool_e < cfg.min_expected) {
            pool_o += o;
            pool_e += e;
        } else {
            statistic += (o - e) * (o - e) / e;
            kept += 1;
        }
    }
    if pool_e > 0.0 {
        statistic += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
        kept += 1;
    } else if pool_o > 0.0 {
        statistic = f64::INFINITY;
    }
    let dof = kept.saturating_sub(1);
    let mut p_value = chi2_sf(statistic, dof);
    if outside_support > 0 || malformed > 0 || !statistic.is_finite() {
        p_value = 0.0;
    }
    Chi2Result {
        statistic,
        dof,
        p_value,
        delta_p_value,
        outside_support,
        deltas,
        continuous,
        none,
        pdf_integral,
        malformed,
    }
}

// ---------------------------------------------------------------------------------------------
// eval / sample / pdf agreement

/// What [`agreement`] found over its samples.
#[derive(Debug, Clone, Default)]
pub struct Agreement {
    /// Continuous samples checked.
    pub checked: usize,
    /// The largest relative difference between a sample's f and `eval` at its direction (over
    /// wavelengths; relative to max(|f|, 1e-300)).
    pub max_f_error: f64,
    /// The largest relative difference between a sample's pdf and `pdf` at its direction.
    pub max_pdf_error: f64,
    /// Delta samples whose `deltas()` weight or direction differs from the sample's (relative
    /// `tol`), and delta samples seen.
    pub delta_mismatches: usize,
    /// Delta samples seen.
    pub delta_samples: usize,
    /// The first disagreement: (u, the sample).
    pub worst: Option<([f64; 3], Sample)>,
}

fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / a.abs().max(b.abs()).max(1e-300)
    }
}

/// For `samples` samples at ωo: a continuous sample's f and pdf against `eval` and `pdf` at its
/// direction, and a delta sample's weight and direction against [`Bsdf::deltas`] (to `tol`).
pub fn agreement(
    bsdf: &dyn Bsdf,
    hit: &Hit<'_>,
    wo: Vec3,
    samples: usize,
    seed: u64,
    tol: f64,
) -> Agreement {
    let m = hit.wavelengths_nm.len();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut f, mut fe) = (vec![0.0; m], vec![0.0; m]);
    let (mut kr, mut kt) = (vec![0.0; m], vec![0.0; m]);
    let mut out = Agreement::default();
    let dirs = bsdf.deltas(hit, wo, &mut kr, &mut kt);
    for _ in 0..samples {
        let u = [rng.r#gen(), rng.r#gen(), rng.r#gen()];
        let Some(s) = bsdf.sample(hit, wo, u, &mut f) else {
            continue;
        };
        if s.is_delta() {
            out.delta_samples += 1;
            let (weights, dir) = match s.lobe {
                Lobe::DeltaReflection => (&kr, dirs.reflection),
                _ => (&kt, dirs.transmission),
            };
            let dir_ok = dir.is_some_and(|d| (0..3).all(|i| (d[i] - s.wi[i]).abs() <= tol));
            let f_ok = f
                .iter()
                .zip(weights.iter())
                .all(|(&a, &b)| rel(a, b) <= tol);
            if !(dir_ok && f_ok) {
                out.delta_mismatches += 1;
                out.worst.get_or_insert((u, s));
            }
            continue;
        }
        out.checked += 1;
        bsdf.eval(hit, wo, s.wi, &mut fe);
        let ef = f
            .iter()
            .zip(&fe)
            .map(|(&a, &b)| rel(a, b))
            .fold(0.0, f64::max);
        let ep = rel(s.pdf, bsdf.pdf(hit, wo, s.wi));
        if (ef > tol || ep > tol) && out.worst.is_none() {
            out.worst = Some((u, s));
        }
        out.max_f_error = out.max_f_error.max(ef);
        out.max_pdf_error = out.max_pdf_error.max(ep);
    }
    out
}

// ---------------------------------------------------------------------------------------------
// White furnace

/// A Monte Carlo estimate: the mean, its standard error, per wavelength means, and the
/// variance of one sample (of the hero-averaged estimate).
#[derive(Debug, Clone)]
pub struct Estimate {
    /// The mean over samples of the hero-averaged estimate.
    pub mean: f64,
    /// The standard error of `mean`.
    pub std_error: f64,
    /// The variance of one sample's estimate.
    pub variance: f64,
    /// The mean per wavelength of the hit.
    pub per_wavelength: Vec<f64>,
}

/// Running sums of a per-wavelength estimator.
struct Sums {
    n: usize,
    per: Vec<f64>,
    sum: f64,
    sum2: f64,
}

impl Sums {
    fn new(m: usize) -> Self {
        Self {
            n: 0,
            per: vec![0.0; m],
            sum: 0.0,
            sum2: 0.0,
        }
    }

    fn add(&mut self, x: &[f64]) {
        self.n += 1;
        let mut avg = 0.0;
        for (p, &v) in self.per.iter_mut().zip(x) {
            *p += v;
            avg += v;
        }
        avg /= x.len() as f64;
        self.sum += avg;
        self.sum2 += avg * avg;
    }

    fn finish(self) -> Estimate {
        let n = self.n.max(1) as f64;
        let mean = self.sum / n;
        let variance = (self.sum2 / n - mean * mean).max(0.0) * n / (n - 1.0).max(1.0);
        Estimate {
            mean,
            std_error: (variance / n).sqrt(),
            variance,
            per_wavelength: self.per.iter().map(|p| p / n).collect(),
        }
    }
}

/// The white furnace at ωo with the sampler's own estimator: the mean of f·|cos θi|/pdf for a
/// continuous sample, f/pdf for a delta one, 0 for `None`, each weighted by the incident
/// radiance `environment(wi)` (1 everywhere for a white furnace; n²-scaled inside a medium for
/// a radiance-mode transmission in equilibrium).
pub fn furnace(
    bsdf: &dyn Bsdf,
    hit: &Hit<'_>,
    wo: Vec3,
    samples: usize,
    seed: u64,
    environment: &dyn Fn(Vec3) -> f64,
) -> Estimate {
    let m = hit.wavelengths_nm.len();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut f = vec![0.0; m];
    let mut x = vec![0.0; m];
    let mut sums = Sums::new(m);
    for _ in 0..samples {
        let u = [rng.r#gen(), rng.r#gen(), rng.r#gen()];
        x.iter_mut().for_each(|v| *v = 0.0);
        if let Some(s) = bsdf.sample(hit, wo, u, &mut f) {
            let c = if s.is_delta() { 1.0 } else { s.wi[2].abs() };
            let w = c * environment(s.wi) / s.pdf;
            for (x, &f) in x.iter_mut().zip(&f) {
                *x = f * w;
            }
        }
        sums.add(&x);
    }
    sums.finish()
}

/// The same integral as [`furnace`] (environment 1) by cosine-weighted sampling of the
/// continuous lobes over ωo's hemisphere (π f per sample), plus the delta weights of
/// [`Bsdf::deltas`]: the baseline a sampler's variance is compared with.
pub fn furnace_cosine(
    bsdf: &dyn Bsdf,
    hit: &Hit<'_>,
    wo: Vec3,
    samples: usize,
    seed: u64,
) -> Estimate {
    let m = hit.wavelengths_nm.len();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut f, mut kr, mut kt) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
    bsdf.deltas(hit, wo, &mut kr, &mut kt);
    let sign = if wo[2] < 0.0 { -1.0 } else { 1.0 };
    let mut x = vec![0.0; m];
    let mut sums = Sums::new(m);
    for _ in 0..samples {
        let (wi, pdf) = cosine_hemisphere(&mut rng, sign);
        bsdf.eval(hit, wo, wi, &mut f);
        for i in 0..m {
            x[i] = if pdf > 0.0 {
                f[i] * wi[2].abs() / pdf
            } else {
                0.0
            } + kr[i]
                + kt[i];
        }
        sums.add(&x);
    }
    sums.finish()
}

// ---------------------------------------------------------------------------------------------
// No-NaN sweep

/// What [`sweep`] found.
#[derive(Debug, Clone, Default)]
pub struct SweepReport {
    /// Calls made (eval, pdf, sample and deltas each count).
    pub calls: usize,
    /// Calls whose output was NaN, infinite or negative, a sample whose direction was not unit
    /// length or whose pdf was not finite and positive, a `None` sample whose f was not zeroed,
    /// or a sample for a degenerate ωo.
    pub violations: usize,
    /// The first few violations, described with their inputs.
    pub first: Vec<String>,
}

impl SweepReport {
    fn flag(&mut self, what: impl FnOnce() -> String) {
        self.violations += 1;
        if self.first.len() < 8 {
            self.first.push(what());
        }
    }
}

/// A direction of the sweep: uniform, grazing, exactly in the plane, along the normal, not
/// normalised, or degenerate (zero, NaN, infinite, tiny, huge).
fn sweep_direction(rng: &mut ChaCha8Rng) -> Vec3 {
    let w = uniform_sphere(rng);
    let s = if rng.gen_bool(0.5) { 1.0 } else { -1.0 };
    match rng.gen_range(0..20) {
        0..=7 => w,
        8 | 9 => [w[0], w[1], s * 10f64.powi(-rng.gen_range(1..17))],
        10 => [w[0], w[1], 0.0],
        11 => [w[0], w[1], -0.0],
        12 => [0.0, 0.0, s],
        13 => [w[0] * 1e3, w[1] * 1e3, w[2] * 1e3],
        14 => [w[0] * 1e-150, w[1] * 1e-150, w[2] * 1e-150],
        15 => [0.0, 0.0, 0.0],
        16 => [f64::NAN, w[1], w[2]],
        17 => [w[0], f64::INFINITY, w[2]],
        18 => [1e300 * s, 1e300, 1e300],
        _ => [1e-320, 0.0, 1e-320 * s],
    }
}

/// Sample numbers of the sweep: uniform, or at the ends of [0, 1).
fn sweep_u(rng: &mut ChaCha8Rng) -> [f64; 3] {
    let one_minus = 1.0 - f64::EPSILON / 2.0;
    core::array::from_fn(|_| match rng.gen_range(0..10) {
        0 => 0.0,
        1 => one_minus,
        2 => 1e-300,
        _ => rng.r#gen(),
    })
}

/// Whether a direction is one a model must treat as degenerate (zero or not finite).
pub fn is_degenerate(w: Vec3) -> bool {
    multifilm::bsdf::unit(w).is_none()
}

/// `calls` random calls of each of eval, pdf, sample and deltas on random direction pairs,
/// sample numbers and hits (hero sets of 1–8 wavelengths, some outside the range or NaN,
/// thickness scales 0, huge, negative or NaN).
pub fn sweep(bsdf: &dyn Bsdf, calls: usize, seed: u64) -> SweepReport {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut report = SweepReport::default();
    let bad = |v: f64| !(v.is_finite() && v >= 0.0);
    for _ in 0..calls {
        let m = [1, 4, 4, 4, 3, 8][rng.gen_range(0..6)];
        let mut w = hero(&mut rng, m);
        if rng.gen_bool(0.05) {
            w[0] = [f64::NAN, 1.0, 1e9, -500.0, 200.0, 2000.0][rng.gen_range(0..6)];
        }
        let scale = match rng.gen_range(0..12) {
            0 => 0.0,
            1 => 1e9,
            2 => -1.0,
            3 => f64::NAN,
            4 => f64::INFINITY,
            _ => rng.gen_range(0.5..1.5),
        };
        let hit = Hit::new(&w).with_thickness_scale(scale);
        let (wo, wi, u) = (
            sweep_direction(&mut rng),
            sweep_direction(&mut rng),
            sweep_u(&mut rng),
        );
        let what =
            |call: &str| format!("{call}: wo {wo:?} wi {wi:?} u {u:?} λ {w:?} scale {scale}");
        let mut f = vec![0.0; m];
        bsdf.eval(&hit, wo, wi, &mut f);
        if f.iter().any(|&v| bad(v)) {
            report.flag(|| format!("{} → f {f:?}", what("eval")));
        }
        let p = bsdf.pdf(&hit, wo, wi);
        if bad(p) {
            report.flag(|| format!("{} → pdf {p}", what("pdf")));
        }
        f.iter_mut().for_each(|v| *v = f64::NAN);
        match bsdf.sample(&hit, wo, u, &mut f) {
            None => {
                if f.iter().any(|&v| v != 0.0) {
                    report.flag(|| format!("{} → None with f {f:?}", what("sample")));
                }
            }
            Some(s) => {
                let ok = (norm(s.wi) - 1.0).abs() < 1e-9
                    && s.pdf.is_finite()
                    && s.pdf > 0.0
                    && !f.iter().any(|&v| bad(v))
                    && !is_degenerate(wo);
                if !ok {
                    report.flag(|| format!("{} → {s:?} f {f:?}", what("sample")));
                }
            }
        }
        let (mut kr, mut kt) = (vec![0.0; m], vec![0.0; m]);
        let d = bsdf.deltas(&hit, wo, &mut kr, &mut kt);
        let dir_bad = |o: Option<Vec3>| o.is_some_and(|v| (norm(v) - 1.0).abs() >= 1e-9);
        if kr.iter().chain(&kt).any(|&v| bad(v)) || dir_bad(d.reflection) || dir_bad(d.transmission)
        {
            report.flag(|| format!("{} → {kr:?} {kt:?} {d:?}", what("deltas")));
        }
        report.calls += 4;
    }
    report
}
