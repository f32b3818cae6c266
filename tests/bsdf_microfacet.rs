//! The microfacet film (`multifilm::bsdf::microfacet`, issue 14): reciprocity, eval/sample/pdf
//! agreement, the sampler's goodness of fit, the white furnace, the Fresnel sources and no NaN.

mod common;

use common::bsdf::{CASE_ANGLES_DEG, Chi2Config, agreement, chi2, furnace, sidak_alpha, sweep};
use multifilm::bsdf::microfacet::{FresnelSource, MAX_ALPHA, MIN_ALPHA, MicrofacetFilm};
use multifilm::bsdf::{Bsdf, Hit, Vec3, unit};
use multifilm::library::from_name;
use multifilm::table::{SpectralTable, TableSpec};
use multifilm::{Coating, Error, Layer, Material, Stack};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const HERO: [f64; 4] = [400.0, 517.5, 635.0, 752.5];

fn mat(n: f64, k: f64) -> Material {
    Material::constant(n, k).unwrap()
}

/// Table 1's Teapot with the library's Ag and Al (= examples/stacks/teapot.json).
fn teapot() -> Stack {
    multifilm::paper::teapot().unwrap()
}

fn bare_aluminium() -> Stack {
    Stack::with_ambient_index(1.0, vec![], from_name("Al").unwrap()).unwrap()
}

/// 500 nm of soapy water on the library's glass.
fn soap_on_glass() -> Stack {
    let film = Layer::new(from_name("H2O").unwrap(), 500.0);
    Stack::with_ambient_index(1.0, vec![film], from_name("BK7").unwrap()).unwrap()
}

/// A lossless film (n = 1.4, 300 nm) on a near-perfect reflector (n = 1, k = 10⁶).
fn furnace_stack() -> Stack {
    let film = Layer::new(mat(1.4, 0.0), 300.0);
    Stack::with_ambient_index(1.0, vec![film], mat(1.0, 1e6)).unwrap()
}

fn stacks() -> [(&'static str, Stack); 3] {
    [
        ("teapot", teapot()),
        ("aluminium", bare_aluminium()),
        ("soap-on-glass", soap_on_glass()),
    ]
}

fn direction(theta_deg: f64, phi_deg: f64) -> Vec3 {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()]
}

/// A uniformly random direction on the sphere.
fn random_direction(rng: &mut ChaCha8Rng) -> Vec3 {
    let z: f64 = rng.gen_range(-1.0..1.0);
    let phi: f64 = rng.gen_range(0.0..core::f64::consts::TAU);
    let r = (1.0 - z * z).max(0.0).sqrt();
    [r * phi.cos(), r * phi.sin(), z]
}

fn random_upper(rng: &mut ChaCha8Rng) -> Vec3 {
    let w = random_direction(rng);
    [w[0], w[1], w[2].abs()]
}

#[test]
fn alpha_outside_its_range_is_a_clear_error() {
    let stack = furnace_stack();
    for alpha in [
        f64::NAN,
        f64::INFINITY,
        -0.1,
        0.0,
        0.5 * MIN_ALPHA,
        1.0001,
        2.0,
    ] {
        match MicrofacetFilm::new(&stack, alpha) {
            Err(Error::InvalidParameter { what, reason }) => {
                assert!(what.contains("alpha"), "{what}");
                assert!(reason.contains(&format!("{alpha}")), "{reason}");
            }
            other => panic!("alpha {alpha}: {other:?}"),
        }
    }
    for alpha in [MIN_ALPHA, 0.5, MAX_ALPHA] {
        assert_eq!(MicrofacetFilm::new(&stack, alpha).unwrap().alpha(), alpha);
    }
}

#[test]
fn a_table_without_reflectance_is_refused() {
    let table: SpectralTable =
        SpectralTable::build(&furnace_stack(), &TableSpec::transmittance()).unwrap();
    assert!(matches!(
        FresnelSource::spectral(table),
        Err(Error::InvalidParameter { .. })
    ));
}

#[test]
fn reciprocity_to_1e_12() {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let mut worst: f64 = 0.0;
    for (_, stack) in stacks() {
        for alpha in [0.05, 0.2, 0.5, 1.0] {
            for ms in [false, true] {
                let bsdf = MicrofacetFilm::new(&stack, alpha)
                    .unwrap()
                    .with_multiple_scattering(ms);
                for _ in 0..200 {
                    let (wo, wi) = (random_upper(&mut rng), random_upper(&mut rng));
                    let hit = Hit::new(&HERO).with_thickness_scale(rng.gen_range(0.5..1.5));
                    let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
                    bsdf.eval(&hit, wo, wi, &mut a);
                    bsdf.eval(&hit, wi, wo, &mut b);
                    for k in 0..4 {
                        assert!(a[k] > 0.0, "{wo:?} {wi:?}");
                        worst = worst.max((a[k] - b[k]).abs() / a[k]);
                    }
                }
            }
        }
    }
    println!("worst relative reciprocity error: {worst:e}");
    assert!(worst <= 1e-12);
}

#[test]
fn below_the_horizon_and_degenerate_inputs_give_zero() {
    let bsdf = MicrofacetFilm::new(&teapot(), 0.3).unwrap();
    let hit = Hit::new(&HERO);
    let mut f = [1.0; 4];
    let up = direction(30.0, 0.0);
    for (wo, wi) in [
        (up, [0.2, 0.1, -0.5]),
        ([0.2, 0.1, -0.5], up),
        ([1.0, 0.0, 0.0], up),
        (up, [0.0, 1.0, 0.0]),
        ([0.0; 3], up),
        (up, [f64::NAN, 0.0, 1.0]),
        ([f64::INFINITY, 0.0, 1.0], up),
    ] {
        f.fill(1.0);
        bsdf.eval(&hit, wo, wi, &mut f);
        assert_eq!(f, [0.0; 4], "{wo:?} {wi:?}");
        assert_eq!(bsdf.pdf(&hit, wo, wi), 0.0);
    }
    for wo in [[0.2, 0.1, -0.5], [1.0, 0.0, 0.0], [0.0; 3], [f64::NAN; 3]] {
        f.fill(1.0);
        assert!(bsdf.sample(&hit, wo, [0.3, 0.4, 0.5], &mut f).is_none());
        assert_eq!(f, [0.0; 4]);
    }
    f.fill(1.0);
    assert!(
        bsdf.sample(&hit, up, [0.3, f64::NAN, 0.5], &mut f)
            .is_none()
    );
    let (mut r, mut t) = ([1.0; 4], [1.0; 4]);
    let d = bsdf.deltas(&hit, up, &mut r, &mut t);
    assert_eq!((r, t), ([0.0; 4], [0.0; 4]));
    assert!(d.reflection.is_none() && d.transmission.is_none());
}

#[test]
fn sample_f_and_pdf_agree_with_eval_and_pdf() {
    for (name, stack) in stacks() {
        for alpha in [0.05, 0.3, 0.8] {
            for ms in [false, true] {
                let bsdf = MicrofacetFilm::new(&stack, alpha)
                    .unwrap()
                    .with_multiple_scattering(ms);
                for (i, &theta) in CASE_ANGLES_DEG.iter().enumerate() {
                    let hit = Hit::new(&HERO).with_thickness_scale(0.9);
                    let a = agreement(&bsdf, &hit, direction(theta, 30.0), 400, i as u64, 1e-12);
                    assert!(a.checked > 100, "{name} {alpha} {theta}: {a:?}");
                    assert_eq!(a.delta_samples, 0);
                    assert!(
                        a.max_f_error <= 1e-12 && a.max_pdf_error <= 1e-12,
                        "{name} {alpha} {ms} {theta}: {a:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn the_direct_fresnel_term_follows_the_thickness_scale() {
    // f at thickness scale 1.3 equals f of the film rebuilt 1.3 times thicker.
    let film = |d| Layer::new(mat(1.4, 0.0), d);
    let base = Stack::with_ambient_index(1.0, vec![film(300.0)], mat(1.0, 6.9)).unwrap();
    let thick = Stack::with_ambient_index(1.0, vec![film(390.0)], mat(1.0, 6.9)).unwrap();
    let (a, b) = (
        MicrofacetFilm::new(&base, 0.3).unwrap(),
        MicrofacetFilm::new(&thick, 0.3).unwrap(),
    );
    let (wo, wi) = (direction(40.0, 10.0), direction(25.0, 200.0));
    let (mut fa, mut fb, mut f1) = ([0.0; 4], [0.0; 4], [0.0; 4]);
    a.eval(&Hit::new(&HERO).with_thickness_scale(1.3), wo, wi, &mut fa);
    b.eval(&Hit::new(&HERO), wo, wi, &mut fb);
    a.eval(&Hit::new(&HERO), wo, wi, &mut f1);
    for k in 0..4 {
        assert!((fa[k] - fb[k]).abs() <= 1e-12 * fb[k]);
    }
    assert!(
        (0..4).any(|k| (fa[k] - f1[k]).abs() > 1e-3 * f1[k]),
        "the scale changes f"
    );
}

/// The Fresnel term at ωo·m times D·G₂/(4 μo μi) computed here from the textbook Λ.
#[test]
fn eval_is_the_ggx_formula_with_the_film_reflectance() {
    let stack = teapot();
    let coating = Coating::new(&stack).unwrap();
    for alpha in [0.05, 0.4, 1.0] {
        let bsdf = MicrofacetFilm::new(&stack, alpha).unwrap();
        for (wo, wi) in [
            (direction(10.0, 0.0), direction(20.0, 170.0)),
            (direction(60.0, 30.0), direction(70.0, 250.0)),
            (direction(85.0, 0.0), direction(5.0, 90.0)),
        ] {
            let h = unit([wo[0] + wi[0], wo[1] + wi[1], wo[2] + wi[2]]).unwrap();
            let a2 = alpha * alpha;
            let tan2 = |w: Vec3| (1.0 - w[2] * w[2]) / (w[2] * w[2]);
            let cos2 = h[2] * h[2];
            let d = a2 / (core::f64::consts::PI * cos2 * cos2 * (a2 + tan2(h)).powi(2));
            let lambda = |w: Vec3| 0.5 * (-1.0 + (1.0 + a2 * tan2(w)).sqrt());
            let g2 = 1.0 / (1.0 + lambda(wo) + lambda(wi));
            let c = wo[0] * h[0] + wo[1] * h[1] + wo[2] * h[2];
            let mut r = [0.0; 4];
            coating.reflectance(c, &HERO, &mut r);
            let mut f = [0.0; 4];
            bsdf.eval(&Hit::new(&HERO), wo, wi, &mut f);
            for k in 0..4 {
                let want = r[k] * d * g2 / (4.0 * wo[2] * wi[2]);
                assert!(
                    (f[k] - want).abs() <= 1e-9 * want,
                    "{alpha}: {} {want}",
                    f[k]
                );
            }
            // The pdf: G₁(ωo) D / (4 μo).
            let g1 = 1.0 / (1.0 + lambda(wo));
            let want = g1 * d / (4.0 * wo[2]);
            let p = bsdf.pdf(&Hit::new(&HERO), wo, wi);
            assert!((p - want).abs() <= 1e-9 * want, "{alpha}: {p} {want}");
        }
    }
}

#[test]
fn white_furnace_single_scattering_is_at_most_one_and_equals_the_albedo() {
    let stack = furnace_stack();
    for alpha in [0.05, 0.3, 0.6, 1.0] {
        let bsdf = MicrofacetFilm::new(&stack, alpha).unwrap();
        for theta in [0.0, 45.0, 75.0, 85.0] {
            let wo = direction(theta, 20.0);
            let e = furnace(&bsdf, &Hit::new(&HERO), wo, 40_000, 3, &|_| 1.0);
            let albedo = bsdf.white_albedo(wo[2]);
            assert!(e.mean <= 1.0 + 4.0 * e.std_error, "{alpha} {theta}: {e:?}");
            // F = 1 − O(1e-11) here: the estimate is the white albedo E(μo), the loss 1 − E
            // of docs/bsdf.md's table (examples/microfacet_furnace.rs).
            assert!(
                (e.mean - albedo).abs() <= 4.0 * e.std_error + 2e-4,
                "{alpha} {theta}: {e:?} against E = {albedo}"
            );
        }
    }
}

#[test]
fn white_furnace_with_multiple_scattering_is_one() {
    let stack = furnace_stack();
    for alpha in [0.3, 0.6, 1.0] {
        let bsdf = MicrofacetFilm::new(&stack, alpha)
            .unwrap()
            .with_multiple_scattering(true);
        assert!(bsdf.multiple_scattering());
        for theta in [0.0, 45.0, 75.0, 85.0] {
            let wo = direction(theta, 20.0);
            let e = furnace(&bsdf, &Hit::new(&HERO), wo, 40_000, 5, &|_| 1.0);
            // The albedo table's interpolation and quadrature leave a few 1e-4 (the table in
            // docs/bsdf.md is within 2σ of 1 everywhere).
            assert!(
                (e.mean - 1.0).abs() <= 4.0 * e.std_error + 2e-3,
                "{alpha} {theta}: {e:?}"
            );
        }
    }
}

/// E(μ) by a product Gauss–Legendre rule over (cos θi, φ) of f·cos θi with F = 1, independent
/// of the sampler: split at cos θi of the mirror direction where the lobe peaks.
fn albedo_by_quadrature(alpha: f64, mu: f64) -> f64 {
    let bsdf = MicrofacetFilm::new(&furnace_stack(), alpha).unwrap();
    let wo = [(1.0 - mu * mu).sqrt(), 0.0, mu];
    let hit = Hit::new(&HERO[..1]);
    let n = 400;
    let mut sum = 0.0;
    let mut f = [0.0];
    // Midpoint in (cos θi, φ), φ ∈ [0, π] doubled by symmetry.
    for i in 0..n {
        let c = (i as f64 + 0.5) / n as f64;
        let s = (1.0 - c * c).sqrt();
        for j in 0..n {
            let phi = core::f64::consts::PI * (j as f64 + 0.5) / n as f64;
            bsdf.eval(&hit, wo, [s * phi.cos(), s * phi.sin(), c], &mut f);
            sum += f[0] * c;
        }
    }
    2.0 * sum * core::f64::consts::PI / (n * n) as f64
}

#[test]
fn the_white_albedo_matches_an_independent_quadrature() {
    for alpha in [0.4, 0.7, 1.0] {
        for mu in [1.0, 0.6, 0.25] {
            let bsdf = MicrofacetFilm::new(&furnace_stack(), alpha).unwrap();
            let (e, q) = (bsdf.white_albedo(mu), albedo_by_quadrature(alpha, mu));
            println!("alpha {alpha} mu {mu}: E {e:.5} quadrature {q:.5}");
            assert!((e - q).abs() < 2e-3, "{alpha} {mu}: {e} {q}");
            assert!(e <= 1.0);
        }
    }
}

#[test]
fn spectral_table_fresnel_against_direct_is_measured() {
    let stack = teapot();
    let table: SpectralTable = SpectralTable::build(&stack, &TableSpec::reflectance()).unwrap();
    let tol = table.report().max_error_checked.unwrap();
    let tabled =
        MicrofacetFilm::with_fresnel(FresnelSource::spectral(table).unwrap(), 0.3).unwrap();
    let direct = MicrofacetFilm::new(&stack, 0.3).unwrap();
    let coating = Coating::new(&stack).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let (mut worst_f, mut worst_r): (f64, f64) = (0.0, 0.0);
    for _ in 0..20_000 {
        let (wo, wi) = (random_upper(&mut rng), random_upper(&mut rng));
        let hero: [f64; 4] = core::array::from_fn(|_| rng.gen_range(360.0..830.0));
        let hit = Hit::new(&hero);
        let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
        tabled.eval(&hit, wo, wi, &mut a);
        direct.eval(&hit, wo, wi, &mut b);
        // f/F: the GGX factor, for |ΔF| = |Δf|/(D G₂/(4 μo μi)).
        let h = unit([wo[0] + wi[0], wo[1] + wi[1], wo[2] + wi[2]]).unwrap();
        let mut r = [0.0; 4];
        coating.reflectance(wo[0] * h[0] + wo[1] * h[1] + wo[2] * h[2], &hero, &mut r);
        for k in 0..4 {
            if b[k] > 0.0 && r[k] > 1e-3 {
                worst_r = worst_r.max((a[k] - b[k]).abs() / b[k] * r[k]);
                worst_f = worst_f.max((a[k] - b[k]).abs() / b[k]);
            }
        }
    }
    println!(
        "table vs direct Fresnel: max |ΔF| {worst_r:.2e} (table's checked error {tol:.2e}), \
         max relative Δf {worst_f:.2e}"
    );
    assert!(worst_r <= 2.0 * tol.max(1e-3), "{worst_r} against {tol}");
    assert!(worst_r > 0.0);
}

#[test]
fn colour_fresnel_gives_rgb_in_order() {
    use multifilm::colour::{Illuminant, Observer, Sampling, StackColour};
    use multifilm::table::{ColourTable, ColourTableSpec};
    let stack = furnace_stack();
    let colour = StackColour::new(
        &stack,
        Illuminant::d65(),
        Observer::Cie1931,
        Sampling::Points(32),
    )
    .unwrap();
    let table = ColourTable::build(&colour, &ColourTableSpec::recommended()).unwrap();
    let rgb_at = |c: f64| table.lookup_linear_srgb(c).to_array();
    let bsdf =
        MicrofacetFilm::with_fresnel(FresnelSource::colour(table.clone()).unwrap(), 0.3).unwrap();
    let spectral = MicrofacetFilm::new(&stack, 0.3).unwrap();
    let (wo, wi) = (direction(30.0, 0.0), direction(40.0, 160.0));
    let channels = [0.0; 3];
    let mut f = [0.0; 3];
    bsdf.eval(&Hit::new(&channels), wo, wi, &mut f);
    let h = unit([wo[0] + wi[0], wo[1] + wi[1], wo[2] + wi[2]]).unwrap();
    let rgb = rgb_at(wo[0] * h[0] + wo[1] * h[1] + wo[2] * h[2]);
    // A white film: f = F·(GGX) with F ≈ 1 in every channel, so f/rgb is one GGX factor.
    let mut g = [0.0];
    spectral.eval(&Hit::new(&[550.0]), wo, wi, &mut g);
    for k in 0..3 {
        let want = (rgb[k] as f64).clamp(0.0, 1.0) * g[0];
        assert!((f[k] - want).abs() <= 1e-6 * want, "{k}: {} {want}", f[k]);
    }
}

#[test]
fn no_nan_on_random_grazing_and_below_horizon_inputs() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for (_, stack) in stacks() {
        for alpha in [MIN_ALPHA, 0.05, 0.5, MAX_ALPHA] {
            for ms in [false, true] {
                let bsdf = MicrofacetFilm::new(&stack, alpha)
                    .unwrap()
                    .with_multiple_scattering(ms);
                for i in 0..20_000 {
                    let mut wo = random_direction(&mut rng);
                    let mut wi = random_direction(&mut rng);
                    match i % 5 {
                        0 => wo[2] = rng.gen_range(-1e-9..1e-9),
                        1 => wi[2] = [0.0, -0.0, 1e-300, 5e-324][rng.gen_range(0..4)],
                        2 => wi = [-wo[0], -wo[1], wo[2]],
                        3 => wi = wo,
                        _ => {}
                    }
                    let hit = Hit::new(&HERO).with_thickness_scale(rng.gen_range(0.0..3.0));
                    let mut f = [0.0; 4];
                    bsdf.eval(&hit, wo, wi, &mut f);
                    let p = bsdf.pdf(&hit, wo, wi);
                    assert!(
                        f.iter().all(|v| v.is_finite() && *v >= 0.0),
                        "{wo:?} {wi:?}"
                    );
                    assert!(p.is_finite() && p >= 0.0);
                    let u = [rng.r#gen(), rng.r#gen(), [0.0, 1.0, rng.r#gen()][i % 3]];
                    if let Some(s) = bsdf.sample(&hit, wo, u, &mut f) {
                        assert!(s.pdf.is_finite() && s.pdf > 0.0, "{wo:?} {u:?}");
                        assert!(s.wi.iter().all(|v| v.is_finite()) && s.wi[2] > 0.0);
                        assert!(f.iter().all(|v| v.is_finite() && *v >= 0.0));
                    } else {
                        assert_eq!(f, [0.0; 4]);
                    }
                }
            }
        }
    }
}

#[test]
fn the_shared_sweep_finds_no_nan() {
    for (name, stack) in stacks() {
        for alpha in [MIN_ALPHA, 0.3, MAX_ALPHA] {
            for ms in [false, true] {
                let bsdf = MicrofacetFilm::new(&stack, alpha)
                    .unwrap()
                    .with_multiple_scattering(ms);
                let r = sweep(&bsdf, 20_000, 11);
                assert_eq!(r.violations, 0, "{name} {alpha} {ms}: {:?}", r.first);
            }
        }
    }
}

/// One chi-square case list: every (stack, α, multiple scattering, ωo) with `samples` samples;
/// the p-values against 0.01 with a Šidák correction over all cases.
fn chi2_cases(stacks: &[(&str, Stack)], alphas: &[f64], samples: usize, cubature_tolerance: f64) {
    let mut cases = Vec::new();
    for (name, stack) in stacks {
        // The directions drawn and their pdf do not depend on F; a table Fresnel of the stack
        // keeps 10⁶ samples per case cheap.
        let table: SpectralTable = SpectralTable::build(stack, &TableSpec::reflectance()).unwrap();
        for &alpha in alphas {
            for ms in [false, true] {
                let fresnel = FresnelSource::spectral(table.clone()).unwrap();
                let bsdf = MicrofacetFilm::with_fresnel(fresnel, alpha)
                    .unwrap()
                    .with_multiple_scattering(ms);
                for &theta in &CASE_ANGLES_DEG {
                    cases.push((*name, alpha, ms, theta, bsdf.clone()));
                }
            }
        }
    }
    let level = sidak_alpha(0.01, cases.len());
    let mut cfg = Chi2Config::new(samples);
    cfg.cubature_tolerance = cubature_tolerance;
    let mut worst = (1.0, String::new());
    for (i, (name, alpha, ms, theta, bsdf)) in cases.iter().enumerate() {
        // The narrow lobes get finer cos θ bins.
        cfg.cos_bins = if *alpha < 0.15 { 160 } else { 40 };
        cfg.seed = 0xc412 + i as u64;
        let r = chi2(bsdf, &Hit::new(&HERO), direction(*theta, 30.0), &cfg);
        let what = format!(
            "{name} α {alpha} ms {ms} θo {theta}°: p {:.3e} {r:?}",
            r.p_value
        );
        assert!(r.passes(level), "{what}");
        assert!(r.none < samples / 2 || *theta > 70.0, "{what}");
        if r.p_value < worst.0 {
            worst = (r.p_value, what);
        }
    }
    println!(
        "{} cases, per-case level {level:.2e}; smallest p-value: {}",
        cases.len(),
        worst.1
    );
}

#[test]
fn chi_square_of_the_sampler_small() {
    // The pdf and the sampler do not depend on the film (only F does): one stack in CI.
    chi2_cases(&stacks()[..1], &[0.05, 0.2, 0.5, 0.8], 20_000, 1e-3);
}

/// `cargo test --release --all-features --test bsdf_microfacet -- --ignored`
#[test]
#[ignore = "10^6 samples per case (release mode, about a minute)"]
fn chi_square_of_the_sampler_large() {
    // Expected counts to 0.05 (a cell of ≥ 5 expected has σ ≥ 2.2): the cubature need not
    // resolve 10⁻³ of a count at 10⁶ samples.
    chi2_cases(&stacks(), &[0.05, 0.1, 0.3, 0.5, 0.8], 1_000_000, 0.05);
}

/// The chi-square has power here: a sampler of α = 0.3 judged against the pdf of α = 0.33.
#[test]
fn chi_square_rejects_a_slightly_wrong_roughness() {
    struct Mismatch(MicrofacetFilm, MicrofacetFilm);
    impl Bsdf for Mismatch {
        fn eval(&self, hit: &Hit<'_>, wo: Vec3, wi: Vec3, f: &mut [f64]) {
            self.1.eval(hit, wo, wi, f)
        }
        fn pdf(&self, hit: &Hit<'_>, wo: Vec3, wi: Vec3) -> f64 {
            self.1.pdf(hit, wo, wi)
        }
        fn sample(
            &self,
            hit: &Hit<'_>,
            wo: Vec3,
            u: [f64; 3],
            f: &mut [f64],
        ) -> Option<multifilm::bsdf::Sample> {
            self.0.sample(hit, wo, u, f)
        }
        fn deltas(
            &self,
            hit: &Hit<'_>,
            wo: Vec3,
            r: &mut [f64],
            t: &mut [f64],
        ) -> multifilm::bsdf::DeltaDirections {
            self.1.deltas(hit, wo, r, t)
        }
        fn range_nm(&self) -> (f64, f64) {
            self.1.range_nm()
        }
    }
    let stack = furnace_stack();
    let wrong = Mismatch(
        MicrofacetFilm::new(&stack, 0.3).unwrap(),
        MicrofacetFilm::new(&stack, 0.33).unwrap(),
    );
    let r = chi2(
        &wrong,
        &Hit::new(&HERO),
        direction(40.0, 0.0),
        &Chi2Config::new(100_000),
    );
    assert!(r.p_value < 1e-6, "{r:?}");
}

/// The per-hit example of docs/bsdf.md's microfacet section, line for line.
#[test]
fn the_docs_example_runs() -> Result<(), multifilm::Error> {
    let teapot = multifilm::paper::teapot()?;
    let table: SpectralTable = SpectralTable::build(&teapot, &TableSpec::reflectance())?;
    let film = MicrofacetFilm::with_fresnel(FresnelSource::spectral(table)?, 0.3)?;
    // Per hit: 4 hero wavelengths, the directions in the shading frame, 3 sample numbers.
    let hero = [400.0, 517.5, 635.0, 752.5];
    let (wo, wi, u) = ([0.3, 0.1, 0.9], [-0.2, 0.4, 0.8], [0.1, 0.5, 0.7]);
    let hit = Hit::new(&hero);
    let mut f = [0.0; 4];
    film.eval(&hit, wo, wi, &mut f);
    assert!(f.iter().all(|&f| f > 0.0));
    let sample = film.sample(&hit, wo, u, &mut f);
    assert!(sample.is_some());
    Ok(())
}
