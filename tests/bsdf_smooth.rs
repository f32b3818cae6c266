//! The smooth film BSDF (Eq. 7) and the shared statistical harness (`tests/common/bsdf.rs`),
//! whose own power is shown here on mock BSDFs with a deliberate error.

mod common;

use common::bsdf::{
    Chi2Config, agreement, chi2, chi2_sf, dir, furnace, furnace_cosine, gamma_q, ln_gamma,
    sidak_alpha, sweep,
};
use multifilm::bsdf::{Bsdf, DeltaDirections, Hit, Lobe, Sample, Vec3, mirror, unit};
use std::f64::consts::PI;

// ---------------------------------------------------------------------------------------------
// The harness on mock BSDFs

/// A Lambertian reflector of albedo `albedo` with an optional delta mirror chosen with
/// probability `p_delta`; `sampled_delta` is the probability the sampler really uses (a wrong
/// one when it differs), and `wrong_pdf` makes `pdf` claim uniform hemisphere sampling while
/// sampling stays cosine-weighted.
struct Mock {
    albedo: f64,
    p_delta: f64,
    sampled_delta: f64,
    wrong_pdf: bool,
}

impl Mock {
    fn lambert() -> Self {
        Self {
            albedo: 0.8,
            p_delta: 0.0,
            sampled_delta: 0.0,
            wrong_pdf: false,
        }
    }
}

impl Bsdf for Mock {
    fn eval(&self, hit: &Hit<'_>, wo: Vec3, wi: Vec3, f: &mut [f64]) {
        assert_eq!(f.len(), hit.wavelengths_nm.len());
        let same = matches!((unit(wo), unit(wi)), (Some(a), Some(b)) if a[2] * b[2] > 0.0);
        f.fill(if same { self.albedo / PI } else { 0.0 });
    }

    fn pdf(&self, _: &Hit<'_>, wo: Vec3, wi: Vec3) -> f64 {
        match (unit(wo), unit(wi)) {
            (Some(a), Some(b)) if a[2] * b[2] > 0.0 => {
                let density = if self.wrong_pdf {
                    0.5 / PI
                } else {
                    b[2].abs() / PI
                };
                (1.0 - self.p_delta) * density
            }
            _ => 0.0,
        }
    }

    fn sample(&self, hit: &Hit<'_>, wo: Vec3, u: [f64; 3], f: &mut [f64]) -> Option<Sample> {
        let Some(wo) = unit(wo).filter(|w| w[2] != 0.0) else {
            f.fill(0.0);
            return None;
        };
        if u[0] < self.sampled_delta {
            f.fill(1.0 - self.albedo);
            return Some(Sample {
                wi: mirror(wo),
                pdf: self.p_delta,
                lobe: Lobe::DeltaReflection,
            });
        }
        let r = u[1].sqrt();
        let phi = 2.0 * PI * u[2];
        let z = (1.0 - u[1]).max(0.0).sqrt().max(1e-12).copysign(wo[2]);
        let wi = unit([r * phi.cos(), r * phi.sin(), z])?;
        self.eval(hit, wo, wi, f);
        Some(Sample {
            wi,
            pdf: self.pdf(hit, wo, wi),
            lobe: Lobe::Reflection,
        })
    }

    fn deltas(&self, _: &Hit<'_>, wo: Vec3, kr: &mut [f64], kt: &mut [f64]) -> DeltaDirections {
        kt.fill(0.0);
        match unit(wo).filter(|_| self.p_delta > 0.0) {
            Some(wo) => {
                kr.fill(1.0 - self.albedo);
                DeltaDirections {
                    reflection: Some(mirror(wo)),
                    transmission: None,
                }
            }
            None => {
                kr.fill(0.0);
                DeltaDirections::default()
            }
        }
    }

    fn range_nm(&self) -> (f64, f64) {
        (360.0, 830.0)
    }
}

const HERO: [f64; 4] = [400.0, 517.5, 635.0, 752.5];

#[test]
fn harness_gamma_and_chi2_match_closed_forms() {
    // Γ(n) = (n−1)!, Γ(1/2) = √π.
    assert!((ln_gamma(5.0) - 24f64.ln()).abs() < 1e-13);
    assert!((ln_gamma(0.5) - PI.sqrt().ln()).abs() < 1e-13);
    assert!((ln_gamma(30.0) - (1..30).map(|k| (k as f64).ln()).sum::<f64>()).abs() < 1e-11);
    for x in [0.01f64, 0.5, 1.0, 3.0, 10.0, 40.0] {
        // Q(1, x) = e^{−x}; 2 degrees of freedom: P(X ≥ s) = e^{−s/2}.
        let q1 = (-x).exp();
        let e1 = (gamma_q(1.0, x) - q1).abs() / q1;
        assert!(e1 < 1e-12, "Q(1, {x}): relative error {e1:e}");
        assert!((chi2_sf(2.0 * x, 2) - q1).abs() / q1 < 1e-12);
        // Q(2, x) = (1 + x) e^{−x} (both branches of gamma_q).
        let q2 = (1.0 + x) * (-x).exp();
        let e2 = (gamma_q(2.0, x) - q2).abs() / q2;
        assert!(e2 < 1e-12, "Q(2, {x}): relative error {e2:e}");
    }
    // Tabulated quantiles: χ²₀.₉₉(10) = 23.209, χ²₀.₉₉(100) = 135.807.
    assert!((chi2_sf(23.209, 10) - 0.01).abs() < 1e-4);
    assert!((chi2_sf(135.807, 100) - 0.01).abs() < 1e-4);
    assert!((sidak_alpha(0.01, 1) - 0.01).abs() < 1e-15);
    assert!(sidak_alpha(0.01, 50) < 0.01 / 50.0 * 1.01);
}

#[test]
fn harness_chi2_accepts_a_right_sampler_and_rejects_wrong_ones() {
    let hit = Hit::new(&HERO);
    let cfg = Chi2Config::new(200_000);
    let alpha = sidak_alpha(0.01, 4);
    let right = Mock {
        p_delta: 0.3,
        sampled_delta: 0.3,
        ..Mock::lambert()
    };
    for wo in [dir(0.0, 0.0), dir(60.0, 30.0)] {
        let r = chi2(&right, &hit, wo, &cfg);
        assert!(r.passes(alpha), "{r:?}");
        assert!((r.pdf_integral - 0.7).abs() < 1e-6, "{}", r.pdf_integral);
    }
    // A pdf that is not the sampler's density, and a wrong delta selection probability.
    let wrong_pdf = Mock {
        wrong_pdf: true,
        ..Mock::lambert()
    };
    let r = chi2(&wrong_pdf, &hit, dir(30.0, 0.0), &cfg);
    assert!(r.p_value < 1e-9, "{r:?}");
    let wrong_delta = Mock {
        p_delta: 0.3,
        sampled_delta: 0.31,
        ..Mock::lambert()
    };
    let r = chi2(&wrong_delta, &hit, dir(30.0, 0.0), &cfg);
    assert!(r.delta_p_value < 1e-6 && !r.passes(0.01), "{r:?}");
}

#[test]
fn harness_furnace_agreement_and_sweep_on_a_mock() {
    let hit = Hit::new(&HERO);
    let m = Mock {
        p_delta: 0.25,
        sampled_delta: 0.25,
        ..Mock::lambert()
    };
    let wo = dir(45.0, 10.0);
    // albedo 0.8 continuous + 0.2 delta = 1.
    let e = furnace(&m, &hit, wo, 100_000, 1, &|_| 1.0);
    assert!((e.mean - 1.0).abs() < 4.0 * e.std_error + 1e-12, "{e:?}");
    let c = furnace_cosine(&m, &hit, wo, 100_000, 2);
    assert!((c.mean - 1.0).abs() < 4.0 * c.std_error + 1e-12, "{c:?}");
    let a = agreement(&m, &hit, wo, 10_000, 3, 1e-12);
    assert!(a.checked > 0 && a.delta_samples > 0, "{a:?}");
    assert!(a.max_f_error == 0.0 && a.max_pdf_error == 0.0 && a.delta_mismatches == 0);
    let s = sweep(&m, 20_000, 4);
    assert_eq!(s.violations, 0, "{:?}", s.first);
}
