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

// ---------------------------------------------------------------------------------------------
// The smooth film

use common::bsdf::{CASE_ANGLES_DEG, hero};
use multifilm::bsdf::Transport;
use multifilm::bsdf::smooth::{SmoothFilm, SmoothOptions, SubstrateRule};
use multifilm::{Coating, Error, Layer, Material, Roughness, Stack, library, paper};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn constant(n: f64, k: f64) -> Material {
    Material::constant(n, k).unwrap()
}

/// The lossless film of the furnace tests: n = 1.4, 300 nm, on glass n = 1.5.
fn lossless_stack(thickness_nm: f64) -> Stack {
    let film = Layer::new(constant(1.4, 0.0), thickness_nm);
    Stack::with_ambient_index(1.0, vec![film], constant(1.5, 0.0)).unwrap()
}

/// A 500 nm soap film (n = 1.33) on the library's N-BK7.
fn soap_on_bk7() -> Stack {
    let film = Layer::new(constant(1.33, 0.0), 500.0);
    Stack::with_ambient_index(1.0, vec![film], library::from_name("BK7").unwrap()).unwrap()
}

fn importance(stack: &Stack) -> SmoothFilm {
    let options = SmoothOptions {
        transport: Transport::Importance,
        ..SmoothOptions::default()
    };
    SmoothFilm::with_options(stack, options).unwrap()
}

/// ωo on either side: z ≥ 0 from the ambient, z < 0 from inside the substrate.
fn both_sides() -> Vec<Vec3> {
    CASE_ANGLES_DEG
        .iter()
        .flat_map(|&t| [dir(t, 30.0), dir(180.0 - t, 200.0)])
        .collect()
}

#[test]
fn furnace_is_one_for_a_lossless_film_on_glass_both_sides() {
    let stack = lossless_stack(300.0);
    let hit = Hit::new(&HERO);
    // Importance: flux is conserved, R + T = 1 in a white furnace.
    let bsdf = importance(&stack);
    for (i, wo) in both_sides().into_iter().enumerate() {
        let e = furnace(&bsdf, &hit, wo, 20_000, 10 + i as u64, &|_| 1.0);
        println!(
            "importance furnace, wo z {:+.3}: {:.6} ± {:.6} (variance per sample {:.2e})",
            wo[2], e.mean, e.std_error, e.variance
        );
        assert!(
            (e.mean - 1.0).abs() <= 4.0 * e.std_error + 1e-12,
            "wo {wo:?}: {e:?}"
        );
        for &p in &e.per_wavelength {
            assert!((p - 1.0).abs() < 0.05, "wo {wo:?}: {e:?}");
        }
    }
    // Radiance (the default): in equilibrium the radiance inside a medium of index n is n² times
    // the vacuum's, and the film keeps that equilibrium: the furnace with that environment is 1.
    let bsdf = SmoothFilm::new(&stack).unwrap();
    assert_eq!(bsdf.transport(), Transport::Radiance);
    let n2 = |w: Vec3| if w[2] < 0.0 { 1.5f64 * 1.5 } else { 1.0 };
    for (i, wo) in both_sides().into_iter().enumerate() {
        let env = |wi: Vec3| n2(wi) / n2(wo);
        let e = furnace(&bsdf, &hit, wo, 20_000, 40 + i as u64, &env);
        assert!(
            (e.mean - 1.0).abs() <= 4.0 * e.std_error + 1e-12,
            "wo {wo:?}: {e:?}"
        );
        // Without the n² environment the radiance furnace is not 1 where light transmits.
        let plain = furnace(&bsdf, &hit, wo, 20_000, 40 + i as u64, &|_| 1.0);
        let mut kr = [0.0; 4];
        let mut kt = [0.0; 4];
        if bsdf
            .deltas(&hit, wo, &mut kr, &mut kt)
            .transmission
            .is_some()
        {
            assert!(
                (plain.mean - 1.0).abs() > 10.0 * plain.std_error,
                "{plain:?}"
            );
        }
    }
}

#[test]
fn energy_and_reciprocity_of_the_weights() {
    let stack = lossless_stack(300.0);
    let bsdf = importance(&stack);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (mut kr, mut kt) = (vec![0.0; 4], vec![0.0; 4]);
    let (mut kr2, mut kt2) = (vec![0.0; 4], vec![0.0; 4]);
    let mut tir = 0;
    for _ in 0..2000 {
        let w = hero(&mut rng, 4);
        let hit = Hit::new(&w);
        let wo = common::bsdf::uniform_sphere(&mut rng);
        let d = bsdf.deltas(&hit, wo, &mut kr, &mut kt);
        // Lossless: R + T = 1 on both sides (T = 0 under total internal reflection).
        for i in 0..4 {
            assert!((kr[i] + kt[i] - 1.0).abs() < 1e-12, "wo {wo:?} λ {w:?}");
        }
        assert_eq!(d.reflection, Some(mirror(unit(wo).unwrap())));
        let Some(wt) = d.transmission else {
            tir += 1;
            assert!(wo[2] < 0.0 && kt.iter().all(|&t| t == 0.0));
            continue;
        };
        assert!(wt[2] * wo[2] < 0.0);
        // Reciprocity: the path reversed (ωo ↔ ωi) has the same T (importance) and, the film
        // being lossless, the same R (Stokes).
        bsdf.deltas(&hit, wt, &mut kr2, &mut kt2);
        for i in 0..4 {
            assert!((kt[i] - kt2[i]).abs() < 1e-12, "T {} vs {}", kt[i], kt2[i]);
            assert!((kr[i] - kr2[i]).abs() < 1e-12, "R {} vs {}", kr[i], kr2[i]);
        }
    }
    assert!(tir > 100, "{tir} TIR cases");
    // Radiance k_t = importance k_t · (n_o/n_i)².
    let radiance = SmoothFilm::new(&stack).unwrap();
    let hit = Hit::new(&HERO);
    for wo in both_sides() {
        let (mut r2, mut t2) = ([0.0; 4], [0.0; 4]);
        bsdf.deltas(&hit, wo, &mut kr, &mut kt);
        radiance.deltas(&hit, wo, &mut r2, &mut t2);
        let eta2 = if wo[2] < 0.0 {
            1.5f64 * 1.5
        } else {
            1.0 / 2.25
        };
        for i in 0..4 {
            assert_eq!(kr[i], r2[i]);
            assert!((t2[i] - kt[i] * eta2).abs() < 1e-15);
        }
    }
}

#[test]
fn weights_are_the_coatings_r_and_t_at_the_scaled_thickness() {
    let scale = 1.7;
    let bsdf = importance(&lossless_stack(300.0));
    let scaled = Coating::new(&lossless_stack(300.0 * scale)).unwrap();
    let reversed = Coating::new(&lossless_stack(300.0 * scale).reversed().unwrap()).unwrap();
    let hit = Hit::new(&HERO).with_thickness_scale(scale);
    for wo in both_sides() {
        let (mut kr, mut kt) = ([0.0; 4], [0.0; 4]);
        let d = bsdf.deltas(&hit, wo, &mut kr, &mut kt);
        let mut resp = [multifilm::Response::default(); 4];
        let coating = if wo[2] < 0.0 { &reversed } else { &scaled };
        coating.evaluate(wo[2].abs(), &HERO, &mut resp);
        for i in 0..4 {
            assert!((kr[i] - resp[i].r()).abs() < 1e-13);
            let t = if d.transmission.is_some() {
                resp[i].kt()
            } else {
                0.0
            };
            assert!((kt[i] - t).abs() < 1e-13);
        }
    }
}

#[test]
fn samples_agree_with_deltas_and_their_fractions_with_the_selection_probability() {
    let stacks = [
        lossless_stack(300.0),
        paper::teapot().unwrap(),
        soap_on_bk7(),
    ];
    let hit = Hit::new(&HERO);
    let cases = stacks.len() * 2 * CASE_ANGLES_DEG.len();
    let alpha = sidak_alpha(0.01, cases);
    let cfg = Chi2Config {
        cos_bins: 4,
        phi_bins: 4,
        ..Chi2Config::new(20_000)
    };
    for stack in &stacks {
        let bsdf = SmoothFilm::new(stack).unwrap();
        for wo in both_sides() {
            let a = agreement(&bsdf, &hit, wo, 2000, 3, 1e-14);
            assert_eq!(a.delta_mismatches, 0, "{a:?}");
            assert_eq!(a.checked, 0);
            let r = chi2(&bsdf, &hit, wo, &cfg);
            assert!(r.passes(alpha), "wo {wo:?}: {r:?}");
            assert_eq!(r.continuous, 0);
            if wo[2] < 0.0 && !bsdf.transmits() {
                assert_eq!(r.none, cfg.samples);
            } else {
                assert_eq!(a.delta_samples, 2000);
            }
        }
    }
}

/// The large version: 10⁶ samples per case (`cargo test --release --all-features --test
/// bsdf_smooth -- --ignored`).
#[test]
#[ignore]
fn chi2_large_smooth_cases() {
    let soap = soap_on_bk7();
    let aluminium =
        Stack::with_ambient_index(1.0, vec![], library::from_name("Al").unwrap()).unwrap();
    let stacks = [
        paper::teapot().unwrap(),
        aluminium,
        soap,
        lossless_stack(300.0),
    ];
    let hit = Hit::new(&HERO);
    let wos = both_sides();
    let alpha = sidak_alpha(0.01, stacks.len() * wos.len());
    let cfg = Chi2Config {
        cos_bins: 4,
        phi_bins: 4,
        ..Chi2Config::new(1_000_000)
    };
    for stack in &stacks {
        let bsdf = SmoothFilm::new(stack).unwrap();
        for &wo in &wos {
            let r = chi2(&bsdf, &hit, wo, &cfg);
            println!(
                "wo {wo:.3?}: p {:.3} delta p {:.3} {:?}",
                r.p_value, r.delta_p_value, r.deltas
            );
            assert!(r.passes(alpha), "wo {wo:?}: {r:?}");
        }
    }
}

#[test]
fn no_nan_on_random_and_degenerate_inputs() {
    let stacks = [
        lossless_stack(300.0),
        paper::teapot().unwrap(),
        Stack::with_ambient_index(
            1.0,
            vec![Layer::new(library::from_name("TiO2").unwrap(), 120.0)],
            library::from_name("BK7").unwrap(),
        )
        .unwrap(),
        // Oil on water, seen from air.
        Stack::with_ambient_index(
            1.0,
            vec![Layer::new(constant(1.47, 0.0), 400.0)],
            library::from_name("water").unwrap(),
        )
        .unwrap(),
        // A substrate below the ambient index (TIR from the ambient side).
        Stack::with_ambient_index(
            1.5,
            vec![Layer::new(constant(2.0, 0.0), 80.0)],
            constant(1.0, 0.0),
        )
        .unwrap(),
    ];
    for (i, stack) in stacks.iter().enumerate() {
        for transport in [Transport::Radiance, Transport::Importance] {
            let options = SmoothOptions {
                transport,
                ..SmoothOptions::default()
            };
            let bsdf = SmoothFilm::with_options(stack, options).unwrap();
            let s = sweep(&bsdf, 25_000, i as u64);
            assert_eq!(s.violations, 0, "stack {i}: {:?}", s.first);
        }
    }
}

#[test]
fn glass_and_water_transmit_metals_do_not() {
    let film = || vec![Layer::new(constant(1.38, 0.0), 110.0)];
    let on = |sub: Material| Stack::with_ambient_index(1.0, film(), sub).unwrap();
    let bk7 = library::from_name("BK7").unwrap();
    let water = library::from_name("water").unwrap();
    // Today's Stack cannot see through them: the reversal fails for the library's BK7.
    assert!(matches!(
        on(bk7.clone()).reversed().and_then(|s| Coating::new(&s)),
        Err(Error::AbsorbingAmbient { .. })
    ));
    let hit = Hit::new(&HERO);
    let wo = dir(30.0, 0.0);
    for sub in [bk7.clone(), water.clone()] {
        let stack = on(sub.clone());
        let bsdf = SmoothFilm::new(&stack).unwrap();
        assert!(bsdf.transmits(), "{}", sub.name());
        assert!(bsdf.dropped_substrate_k() <= 1e-4);
        let (mut kr, mut kt) = ([0.0; 4], [0.0; 4]);
        let d = bsdf.deltas(&hit, wo, &mut kr, &mut kt);
        // Radiance: k_t = T/n², T > 0.9 through a film of n = 1.38 at 30°.
        assert!(d.transmission.is_some());
        for (t, &w) in kt.iter().zip(&HERO) {
            assert!(t * sub.index_at(w).unwrap().re.powi(2) > 0.9, "{kt:?}");
        }
        // From inside too, and the reflectance is the absorbing stack's to the dropped k's order.
        assert!(
            bsdf.deltas(&hit, dir(160.0, 0.0), &mut kr, &mut kt)
                .transmission
                .is_some()
        );
        let mut r_abs = [0.0; 4];
        Coating::new(&stack)
            .unwrap()
            .reflectance(wo[2], &HERO, &mut r_abs);
        bsdf.deltas(&hit, wo, &mut kr, &mut kt);
        for i in 0..4 {
            assert!(
                (kr[i] - r_abs[i]).abs() < 1e-6,
                "{} {} {}",
                sub.name(),
                kr[i],
                r_abs[i]
            );
        }
    }
    assert!(
        SmoothFilm::new(&on(bk7.clone()))
            .unwrap()
            .dropped_substrate_k()
            > 0.0
    );
    // Metals and silicon stay opaque; the threshold and the per-stack choice are honoured.
    for name in ["Al", "Ag", "Au", "Si"] {
        let bsdf = SmoothFilm::new(&on(library::from_name(name).unwrap())).unwrap();
        assert!(!bsdf.transmits(), "{name}");
    }
    let with = |sub: Material, rule| {
        let options = SmoothOptions {
            substrate: rule,
            ..SmoothOptions::default()
        };
        SmoothFilm::with_options(&on(sub), options)
    };
    let weak = constant(1.5, 2e-4);
    assert!(
        !with(weak.clone(), SubstrateRule::default())
            .unwrap()
            .transmits()
    );
    assert!(
        with(weak, SubstrateRule::TransparentBelowK(1e-3))
            .unwrap()
            .transmits()
    );
    assert!(
        !with(bk7.clone(), SubstrateRule::TransparentBelowK(0.0))
            .unwrap()
            .transmits()
    );
    assert!(
        !with(constant(1.5, 0.0), SubstrateRule::Opaque)
            .unwrap()
            .transmits()
    );
    assert!(
        with(constant(1.5, 0.0), SubstrateRule::TransparentBelowK(0.0))
            .unwrap()
            .transmits()
    );
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            with(bk7.clone(), SubstrateRule::TransparentBelowK(bad)),
            Err(Error::InvalidParameter { .. })
        ));
    }
}

#[test]
fn dropping_a_substrate_k_at_the_threshold_changes_r_by_its_order() {
    // The film's R with the substrate's k = 1e-4 and with it dropped (what the default rule does
    // at its threshold), over random films, angles and wavelengths.
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        let layers = (0..rng.gen_range(1..4))
            .map(|_| {
                Layer::new(
                    constant(rng.gen_range(1.3..2.4), 0.0),
                    rng.gen_range(20.0..600.0),
                )
            })
            .collect::<Vec<_>>();
        let n = rng.gen_range(1.4..1.9);
        let stack = |k| Stack::with_ambient_index(1.0, layers.clone(), constant(n, k)).unwrap();
        let absorbing = Coating::new(&stack(1e-4)).unwrap();
        let film = SmoothFilm::new(&stack(1e-4)).unwrap();
        assert!(film.transmits() && film.dropped_substrate_k() == 1e-4);
        let w = hero(&mut rng, 4);
        let cos: f64 = rng.gen_range(0.05..1.0);
        let (mut r0, mut kr, mut kt) = ([0.0; 4], [0.0; 4], [0.0; 4]);
        absorbing.reflectance(cos, &w, &mut r0);
        let wo = [(1.0 - cos * cos).sqrt(), 0.0, cos];
        film.deltas(&Hit::new(&w), wo, &mut kr, &mut kt);
        for i in 0..4 {
            worst = worst.max((kr[i] - r0[i]).abs());
        }
    }
    println!("largest |ΔR| from dropping k = 1e-4: {worst:.2e}");
    assert!(worst > 0.0 && worst < 1e-3, "{worst:e}");
}

#[test]
fn transmission_direction_is_snell_at_the_hero_wavelength() {
    let stack = Stack::with_ambient_index(
        1.0,
        vec![Layer::new(constant(1.38, 0.0), 100.0)],
        library::from_name("BK7").unwrap(),
    )
    .unwrap();
    let bsdf = SmoothFilm::new(&stack).unwrap();
    let bk7 = library::from_name("BK7").unwrap();
    let wo = dir(50.0, 40.0);
    let hit = Hit::new(&HERO);
    let mut f = [0.0; 4];
    let s = bsdf
        .sample(&hit, wo, [0.999_999, 0.0, 0.0], &mut f)
        .unwrap();
    assert_eq!(s.lobe, Lobe::DeltaTransmission);
    assert_eq!(Some(s.wi), bsdf.refracted(wo, HERO[0]));
    // sin θi = sin θo / n(λ₀), in the plane of incidence, on the other side.
    let n0 = bk7.index_at(HERO[0]).unwrap().re;
    let sin_i = (s.wi[0] * s.wi[0] + s.wi[1] * s.wi[1]).sqrt();
    assert!((sin_i - 50f64.to_radians().sin() / n0).abs() < 1e-14);
    assert!((s.wi[1] / s.wi[0] - wo[1] / wo[0]).abs() < 1e-12 && s.wi[0] * wo[0] < 0.0);
    // Dispersion: the last hero wavelength refracts elsewhere.
    let other = bsdf.refracted(wo, HERO[3]).unwrap();
    assert!((other[2] - s.wi[2]).abs() > 1e-4);
    // From inside beyond the critical angle: total internal reflection, R = 1.
    let inside = dir(180.0 - 60.0, 0.0);
    assert_eq!(bsdf.refracted(inside, HERO[0]), None);
    let s = bsdf
        .sample(&hit, inside, [0.999, 0.5, 0.5], &mut f)
        .unwrap();
    assert_eq!((s.lobe, s.pdf), (Lobe::DeltaReflection, 1.0));
    assert!(f.iter().all(|&r| (r - 1.0).abs() < 1e-12), "{f:?}");
}

#[test]
fn rough_stacks_are_an_error_and_opaque_substrates_have_no_inside() {
    let rough = paper::roughened(paper::teapot().unwrap()).unwrap();
    assert!(matches!(
        SmoothFilm::new(&rough),
        Err(Error::InvalidParameter { .. })
    ));
    let smooth = SmoothFilm::new(&rough.clone().smooth()).unwrap();
    assert!(!smooth.transmits());
    let _ = Roughness::new(25.0, 300.0).unwrap();
    let hit = Hit::new(&HERO);
    let mut f = [1.0; 4];
    assert!(
        smooth
            .sample(&hit, dir(120.0, 0.0), [0.5; 3], &mut f)
            .is_none()
    );
    assert_eq!(f, [0.0; 4]);
    let (mut kr, mut kt) = ([1.0; 4], [1.0; 4]);
    let d = smooth.deltas(&hit, dir(120.0, 0.0), &mut kr, &mut kt);
    assert_eq!(
        (d, kr, kt),
        (DeltaDirections::default(), [0.0; 4], [0.0; 4])
    );
    // Above it: one delta reflection of weight R, chosen with probability 1.
    let s = smooth
        .sample(&hit, dir(30.0, 0.0), [0.5; 3], &mut f)
        .unwrap();
    assert_eq!((s.lobe, s.pdf), (Lobe::DeltaReflection, 1.0));
    let mut r = [0.0; 4];
    Coating::new(&paper::teapot().unwrap())
        .unwrap()
        .reflectance(dir(30.0, 0.0)[2], &HERO, &mut r);
    assert_eq!(f, r);
    // More wavelengths than one group, and none.
    let many: Vec<f64> = (0..11).map(|i| 380.0 + 37.0 * i as f64).collect();
    let lossless = importance(&lossless_stack(300.0));
    let mut f = vec![0.0; 11];
    let s = lossless
        .sample(
            &Hit::new(&many),
            dir(20.0, 0.0),
            [0.999_999, 0.0, 0.0],
            &mut f,
        )
        .unwrap();
    let (mut kr, mut kt) = (vec![0.0; 11], vec![0.0; 11]);
    lossless.deltas(&Hit::new(&many), dir(20.0, 0.0), &mut kr, &mut kt);
    assert_eq!((s.lobe, &f), (Lobe::DeltaTransmission, &kt));
    assert!(
        lossless
            .sample(&Hit::new(&[]), dir(20.0, 0.0), [0.5; 3], &mut [])
            .is_none()
    );
}

// ---------------------------------------------------------------------------------------------
// `eval STACK.json --bsdf smooth --bsdf-cases FILE`

#[cfg(feature = "serde")]
#[path = "../examples/eval.rs"]
#[allow(dead_code)]
mod eval;

#[cfg(feature = "serde")]
mod cli {
    use super::*;

    const TEAPOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/stacks/teapot.json");
    const AR: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/stacks/mgf2-ar-bk7.json"
    );

    fn run(args: &[&str], stdin: &str) -> Result<(u8, String), String> {
        let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        let mut input = std::io::Cursor::new(stdin.as_bytes().to_vec());
        let mut out = Vec::new();
        let code = eval::run(&args, &mut input, &mut out)?;
        Ok((code, String::from_utf8(out).unwrap()))
    }

    fn json(line: &str) -> serde_json::Value {
        serde_json::from_str(line).unwrap()
    }

    #[test]
    fn bsdf_lines_print_what_the_library_computes() {
        let input = concat!(
            r#"{"wavelength_nm": 550, "wo": [0.5, 0, 0.8660254037844386], "wi": [-0.5, 0, 0.8660254037844386]}"#,
            "\n\n",
            r#"{"wavelengths_nm": [400, 517.5, 635, 752.5], "wo": [0.5, 0, 0.8660254037844386], "u": [0.99, 0.5, 0.5]}"#,
            "\n",
            r#"{"wavelength_nm": 550, "wo": [0.5, 0, 0.8660254037844386], "u": [0.99, 0.5, 0.5], "thickness_scale": 0.5}"#,
            "\n",
            r#"{"wavelength_nm": 550, "wo": [0, 0, 0], "u": [0.5, 0.5, 0.5]}"#,
            "\n",
        );
        let (code, out) = run(&[AR, "--bsdf", "smooth", "--bsdf-cases", "-"], input).unwrap();
        assert_eq!(code, 0, "{out}");
        let lines: Vec<&str> = out.lines().collect();
        assert_eq!(lines.len(), 4, "{out}");
        assert_eq!(json(lines[0]), json(r#"{"f": 0.0, "pdf": 0.0}"#));
        assert_eq!(json(lines[3]), json(r#"{"sample": null}"#));
        // The sample lines against the library directly.
        let stack = multifilm::json::load_stack(std::path::Path::new(AR)).unwrap();
        let bsdf = SmoothFilm::new(&stack).unwrap();
        let wo = [0.5, 0.0, 0.8660254037844386];
        for (line, w, scale) in [(lines[1], &HERO[..], 1.0), (lines[2], &[550.0][..], 0.5)] {
            let mut f = vec![0.0; w.len()];
            let hit = Hit::new(w).with_thickness_scale(scale);
            let s = bsdf.sample(&hit, wo, [0.99, 0.5, 0.5], &mut f).unwrap();
            let v = json(line);
            assert_eq!(v["delta"], serde_json::Value::Bool(true));
            assert_eq!(v["pdf"].as_f64().unwrap(), s.pdf);
            let wi: Vec<f64> = serde_json::from_value(v["wi"].clone()).unwrap();
            assert_eq!(wi, s.wi.to_vec());
            let got: Vec<f64> = if w.len() > 1 {
                serde_json::from_value(v["f"].clone()).unwrap()
            } else {
                vec![v["f"].as_f64().unwrap()]
            };
            assert_eq!(got, f);
        }
    }

    #[test]
    fn every_model_prints_what_the_library_computes() {
        use multifilm::bsdf::he_torrance::{HeTorranceFilm, Mode};
        use multifilm::bsdf::microfacet::MicrofacetFilm;
        let rough = std::env::temp_dir().join("multifilm-bsdf-cli-rough-teapot.json");
        std::fs::write(
            &rough,
            r#"{"ambient": 1, "layers": [{"material": {"n": 1.4}, "thickness_nm": 1000},
                {"material": "Ag", "thickness_nm": 5}, {"material": {"n": 1.4}, "thickness_nm": 1000}],
                "substrate": "Al", "roughness": {"rms_height_nm": 50, "correlation_length_nm": 300}}"#,
        )
        .unwrap();
        let rough_path = rough.to_str().unwrap();
        let rough_stack = multifilm::json::load_stack(&rough).unwrap();
        let teapot = multifilm::json::load_stack(std::path::Path::new(TEAPOT)).unwrap();
        let models: [(&str, &str, Box<dyn Bsdf>); 3] = [
            (
                rough_path,
                "he-torrance",
                Box::new(HeTorranceFilm::new(&rough_stack, Mode::Exact).unwrap()),
            ),
            (
                rough_path,
                "he-torrance-fast",
                Box::new(HeTorranceFilm::new(&rough_stack, Mode::Fast).unwrap()),
            ),
            (
                TEAPOT,
                "microfacet:0.3",
                Box::new(MicrofacetFilm::new(&teapot, 0.3).unwrap()),
            ),
        ];
        let (wo, wi) = (dir(30.0, 0.0), dir(50.0, 160.0));
        let input = format!(
            "{{\"wavelengths_nm\": {HERO:?}, \"wo\": {wo:?}, \"wi\": {wi:?}}}\n\
             {{\"wavelengths_nm\": {HERO:?}, \"wo\": {wo:?}, \"u\": [0.9, 0.3, 0.7]}}\n"
        );
        for (file, model, bsdf) in &models {
            let (code, out) = run(&[file, "--bsdf", model, "--bsdf-cases", "-"], &input).unwrap();
            assert_eq!(code, 0, "{model}: {out}");
            let lines: Vec<serde_json::Value> = out.lines().map(json).collect();
            let hit = Hit::new(&HERO);
            let mut f = [0.0; 4];
            bsdf.eval(&hit, wo, wi, &mut f);
            let got: Vec<f64> = serde_json::from_value(lines[0]["f"].clone()).unwrap();
            assert_eq!(got, f.to_vec(), "{model}");
            assert!(f.iter().all(|&v| v > 0.0), "{model}: {f:?}");
            assert_eq!(lines[0]["pdf"].as_f64().unwrap(), bsdf.pdf(&hit, wo, wi));
            let s = bsdf.sample(&hit, wo, [0.9, 0.3, 0.7], &mut f).unwrap();
            let got: Vec<f64> = serde_json::from_value(lines[1]["f"].clone()).unwrap();
            assert_eq!(got, f.to_vec(), "{model}");
            let wi_out: Vec<f64> = serde_json::from_value(lines[1]["wi"].clone()).unwrap();
            assert_eq!(wi_out, s.wi.to_vec());
            assert_eq!(lines[1]["delta"].as_bool().unwrap(), s.is_delta());
        }
    }

    #[test]
    fn bsdf_mode_reports_bad_lines_and_bad_options() {
        let input = concat!(
            "not json\n",
            r#"{"wavelength_nm": 950, "wo": [0, 0, 1], "u": [0.5, 0.5, 0.5]}"#,
            "\n",
            r#"{"wavelength_nm": 550, "wo": [0, 0, 1], "u": [1.0, 0.5, 0.5]}"#,
            "\n",
            r#"{"wavelength_nm": 550, "wo": [0, 1], "wi": [0, 0, 1]}"#,
            "\n",
            r#"{"wavelength_nm": 550, "wo": [0, 0, 1], "wi": [0, 0, 1], "u": [0, 0, 0]}"#,
            "\n",
            r#"{"wavelength_nm": 550, "wo": [0, 0, 1], "x": 1}"#,
            "\n",
            r#"{"wavelength_nm": 550, "wo": [0, 0, 1], "u": [0.5, 0.5, 0.5]}"#,
            "\n",
        );
        let (code, out) = run(&[TEAPOT, "--bsdf", "smooth", "--bsdf-cases", "-"], input).unwrap();
        assert_eq!(code, 1);
        let lines: Vec<&str> = out.lines().collect();
        assert_eq!(lines.len(), 7);
        for (i, l) in lines[..6].iter().enumerate() {
            assert!(
                l.starts_with(&format!("{{\"error\":\"line {}: ", i + 1)),
                "{l}"
            );
        }
        assert!(lines[1].contains("outside the model's range"));
        assert!(lines[6].contains("\"delta\":true"));
        let err = |args: &[&str]| run(args, "").expect_err("a usage error");
        assert!(err(&[TEAPOT, "--bsdf", "glossy", "--bsdf-cases", "-"]).contains("unknown model"));
        assert!(err(&[TEAPOT, "--bsdf", "microfacet:-1", "--bsdf-cases", "-"]).contains("alpha"));
        assert!(err(&[TEAPOT, "--bsdf", "smooth"]).contains("go together"));
        assert!(err(&["--bsdf", "smooth", "--bsdf-cases", "-"]).contains("stack file"));
        assert!(err(&[TEAPOT, "--transport", "radiance"]).contains("go with --bsdf"));
        let rough = std::env::temp_dir().join("multifilm-bsdf-smooth-rough.json");
        std::fs::write(
            &rough,
            r#"{"ambient": 1, "layers": [{"material": {"n": 1.4}, "thickness_nm": 300}],
                "substrate": "Al", "roughness": {"rms_height_nm": 25, "correlation_length_nm": 300}}"#,
        )
        .unwrap();
        let rough = rough.to_str().unwrap();
        assert!(err(&[rough, "--bsdf", "smooth", "--bsdf-cases", "-"]).contains("rough"));
        let (_, help) = run(&["--help"], "").unwrap();
        assert!(help.contains("--bsdf MODEL") && help.contains("microfacet:ALPHA"));
    }
}

#[test]
fn tabulated_weights_are_within_the_tables_error_and_other_thicknesses_stay_direct() {
    use multifilm::table::TableSpec;
    let glass_film = Stack::with_ambient_index(
        1.0,
        vec![Layer::new(library::from_name("TiO2").unwrap(), 120.0)],
        library::from_name("BK7").unwrap(),
    )
    .unwrap();
    for stack in [paper::teapot().unwrap(), glass_film] {
        let direct = SmoothFilm::new(&stack).unwrap();
        let spec = TableSpec::reflectance();
        let tabulated = SmoothFilm::new(&stack).unwrap().with_table(&spec).unwrap();
        let bound = tabulated.table_max_error().unwrap();
        assert!(direct.table_max_error().is_none());
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        let mut worst: f64 = 0.0;
        let (mut a, mut b, mut c, mut d) = ([0.0; 4], [0.0; 4], [0.0; 4], [0.0; 4]);
        for _ in 0..20_000 {
            let w = hero(&mut rng, 4);
            let wo = common::bsdf::uniform_sphere(&mut rng);
            let hit = Hit::new(&w);
            let d1 = direct.deltas(&hit, wo, &mut a, &mut b);
            let d2 = tabulated.deltas(&hit, wo, &mut c, &mut d);
            assert_eq!(d1, d2);
            for i in 0..4 {
                worst = worst.max((a[i] - c[i]).abs()).max((b[i] - d[i]).abs());
            }
            // Another thickness: the direct path, bit for bit.
            let scaled = hit.with_thickness_scale(0.9);
            direct.deltas(&scaled, wo, &mut a, &mut b);
            tabulated.deltas(&scaled, wo, &mut c, &mut d);
            assert_eq!((a, b), (c, d));
        }
        println!(
            "{} layers: table vs direct {worst:.2e} (build report: {bound:.2e})",
            stack.layers().len()
        );
        assert!(
            worst > 0.0 && worst <= 2.0 * bound.max(1e-3),
            "{worst:e} vs {bound:e}"
        );
        let s = sweep(&tabulated, 10_000, 5);
        assert_eq!(s.violations, 0, "{:?}", s.first);
        let a = agreement(&tabulated, &Hit::new(&HERO), dir(40.0, 0.0), 2000, 3, 1e-14);
        assert_eq!(a.delta_mismatches, 0);
    }
}
