//! The microfacet film (`multifilm::bsdf::microfacet`, issue 14): reciprocity, eval/sample/pdf
//! agreement, the sampler's goodness of fit, the white furnace, the Fresnel sources and no NaN.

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

fn u3(rng: &mut ChaCha8Rng) -> [f64; 3] {
    [rng.r#gen(), rng.r#gen(), rng.r#gen()]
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
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for (name, stack) in stacks() {
        for alpha in [0.05, 0.3, 0.8] {
            for ms in [false, true] {
                let bsdf = MicrofacetFilm::new(&stack, alpha)
                    .unwrap()
                    .with_multiple_scattering(ms);
                let mut drawn = 0;
                for _ in 0..500 {
                    let wo = random_upper(&mut rng);
                    let hit = Hit::new(&HERO).with_thickness_scale(rng.gen_range(0.8..1.2));
                    let (mut f, mut g) = ([0.0; 4], [0.0; 4]);
                    let Some(s) = bsdf.sample(&hit, wo, u3(&mut rng), &mut f) else {
                        continue;
                    };
                    drawn += 1;
                    assert!(!s.is_delta());
                    assert!((unit(s.wi).unwrap()[2] - s.wi[2]).abs() < 1e-15);
                    bsdf.eval(&hit, wo, s.wi, &mut g);
                    let p = bsdf.pdf(&hit, wo, s.wi);
                    assert!(
                        (s.pdf - p).abs() <= 1e-12 * p,
                        "{name} {alpha}: {} {p}",
                        s.pdf
                    );
                    for k in 0..4 {
                        assert!((f[k] - g[k]).abs() <= 1e-12 * g[k], "{name} {alpha}");
                    }
                }
                assert!(drawn > 250, "{name} {alpha}: {drawn} of 500 drawn");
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

/// The white-furnace estimate with the sampler's own estimator: the mean of f·cos θi/pdf per
/// wavelength and its standard error, over `n` samples at ωo.
fn furnace(bsdf: &MicrofacetFilm, wo: Vec3, n: usize, seed: u64) -> ([f64; 4], [f64; 4]) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut s1, mut s2) = ([0.0; 4], [0.0; 4]);
    let hit = Hit::new(&HERO);
    let mut f = [0.0; 4];
    for _ in 0..n {
        if let Some(s) = bsdf.sample(&hit, wo, u3(&mut rng), &mut f) {
            for k in 0..4 {
                let w = f[k] * s.wi[2] / s.pdf;
                s1[k] += w;
                s2[k] += w * w;
            }
        }
    }
    let nf = n as f64;
    let mean = s1.map(|s| s / nf);
    let mut err = [0.0; 4];
    for k in 0..4 {
        err[k] = ((s2[k] / nf - mean[k] * mean[k]).max(0.0) / nf).sqrt();
    }
    (mean, err)
}

#[test]
fn white_furnace_single_scattering_is_at_most_one_and_equals_the_albedo() {
    let stack = furnace_stack();
    for alpha in [0.05, 0.3, 0.6, 1.0] {
        let bsdf = MicrofacetFilm::new(&stack, alpha).unwrap();
        for theta in [0.0, 45.0, 75.0, 85.0] {
            let wo = direction(theta, 20.0);
            let (mean, err) = furnace(&bsdf, wo, 40_000, 3);
            let albedo = bsdf.white_albedo(wo[2]);
            for k in 0..4 {
                assert!(
                    mean[k] <= 1.0 + 4.0 * err[k],
                    "{alpha} {theta}: {}",
                    mean[k]
                );
                // F = 1 − O(1e-11) here: the estimate is the white albedo E(μo).
                assert!(
                    (mean[k] - albedo).abs() <= 4.0 * err[k] + 2e-4,
                    "{alpha} {theta}: {} ± {} against E = {albedo}",
                    mean[k],
                    err[k]
                );
            }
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
            let (mean, err) = furnace(&bsdf, wo, 40_000, 5);
            for k in 0..4 {
                assert!(
                    (mean[k] - 1.0).abs() <= 4.0 * err[k] + 5e-3,
                    "{alpha} {theta}: {} ± {}",
                    mean[k],
                    err[k]
                );
            }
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
