//! The rough film BSDF of the paper's Eq. 8 (`multifilm::bsdf::he_torrance`, issue 14): exact mode
//! against `RoughSample::kd`, the fast mode's error bound, reciprocity, the delta lobe, a smooth
//! stack, no NaN on any input; with the shared harness (`tests/common/bsdf.rs`): chi-square of the
//! sampler, sample/eval/pdf agreement, the white furnace against the crate's quadrature albedo and
//! the sampler's efficiency. Fixed seeds throughout.

mod common;

use common::bsdf::{
    CASE_ANGLES_DEG, Chi2Config, agreement, chi2, dir, furnace, furnace_cosine, sidak_alpha, sweep,
};
use multifilm::bsdf::he_torrance::{HeTorranceFilm, Mode};
use multifilm::bsdf::{Bsdf, Hit, Vec3, cos_azimuth, mirror};
use multifilm::rough::{DiffuseForm, RoughSample};
use multifilm::{Material, Roughness, Stack};

fn teapot(sigma0: f64) -> Stack {
    multifilm::paper::teapot()
        .unwrap()
        .with_roughness(Roughness::new(sigma0, 300.0).unwrap())
        .unwrap()
}

fn bare_aluminium(sigma0: f64) -> Stack {
    Stack::new(
        Material::constant(1.0, 0.0).unwrap(),
        vec![],
        multifilm::library::from_name("Al").unwrap(),
    )
    .unwrap()
    .with_roughness(Roughness::new(sigma0, 300.0).unwrap())
    .unwrap()
}

/// A small deterministic generator.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform on the upper hemisphere.
    fn direction(&mut self) -> Vec3 {
        let z = self.next();
        let phi = 2.0 * std::f64::consts::PI * self.next();
        let r = (1.0 - z * z).max(0.0).sqrt();
        [r * phi.cos(), r * phi.sin(), z]
    }
    fn wavelength(&mut self) -> f64 {
        360.0 + 470.0 * self.next()
    }
}

/// f(ωo, ωi) of the paper: k_d(θ_l = ωi, θ_v = ωo, φ), reciprocal form.
fn paper_kd(s: &RoughSample, wo: Vec3, wi: Vec3) -> f64 {
    s.kd(wi[2], wo[2], cos_azimuth(wo, wi), DiffuseForm::Reciprocal)
}

#[test]
fn exact_mode_is_the_papers_kd_and_kr() {
    for stack in [teapot(25.0), teapot(50.0), bare_aluminium(25.0)] {
        let film = HeTorranceFilm::new(&stack, Mode::Exact).unwrap();
        let mut rng = Rng(11);
        for _ in 0..100 {
            let hero = [
                rng.wavelength(),
                rng.wavelength(),
                rng.wavelength(),
                rng.wavelength(),
            ];
            let hit = Hit::new(&hero);
            let (wo, wi) = (rng.direction(), rng.direction());
            let mut f = [0.0; 4];
            film.eval(&hit, wo, wi, &mut f);
            let (mut kr, mut kt) = ([0.0; 4], [0.0; 4]);
            film.deltas(&hit, wo, &mut kr, &mut kt);
            for (i, &w) in hero.iter().enumerate() {
                let s = RoughSample::from_stack(&stack, w).unwrap();
                let want = paper_kd(&s, wo, wi);
                assert!((f[i] - want).abs() <= 1e-12 * want, "{} vs {want}", f[i]);
                assert!((kr[i] - s.kr(wo[2])).abs() <= 1e-12 * kr[i]);
                assert_eq!(kt[i], 0.0);
            }
        }
    }
}

#[test]
fn exact_mode_is_reciprocal_to_1e12() {
    let film = HeTorranceFilm::new(&teapot(25.0), Mode::Exact).unwrap();
    let mut rng = Rng(12);
    for _ in 0..300 {
        let hero = [rng.wavelength(), rng.wavelength()];
        let hit = Hit::new(&hero);
        let (wo, wi) = (rng.direction(), rng.direction());
        let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
        film.eval(&hit, wo, wi, &mut a);
        film.eval(&hit, wi, wo, &mut b);
        for i in 0..2 {
            assert!((a[i] - b[i]).abs() <= 1e-12 * a[i], "{a:?} vs {b:?}");
        }
    }
}

/// The fast mode's stated bound (docs/bsdf.md, "Rough film"): relative error of f against exact
/// by the smaller of the two cosines, where f ≥ 1e-3 of the largest f seen at that ωo and λ.
const FAST_BOUND: [(f64, f64); 3] = [(0.2, 3e-4), (0.05, 3e-3), (0.0, 1e-2)];
/// Absolute error of the fast k_r.
const FAST_KR_BOUND: f64 = 1e-3;

fn fast_errors(stack: &Stack, seed: u64, pairs: usize) -> ([f64; 3], f64) {
    let fast = HeTorranceFilm::new(stack, Mode::Fast).unwrap();
    let mut rng = Rng(seed);
    let mut worst = [0.0f64; 3];
    let mut worst_kr = 0.0f64;
    for _ in 0..pairs {
        let w = rng.wavelength();
        let s = RoughSample::from_stack(stack, w).unwrap();
        let hit_w = [w];
        let hit = Hit::new(&hit_w);
        let wo = rng.direction();
        let mut seen = Vec::new();
        for _ in 0..20 {
            let wi = rng.direction();
            let mut f = [0.0];
            fast.eval(&hit, wo, wi, &mut f);
            seen.push((paper_kd(&s, wo, wi), f[0], wo[2].min(wi[2])));
        }
        let peak = seen.iter().map(|x| x.0).fold(0.0, f64::max);
        for (e, f, c) in seen {
            if e > 1e-3 * peak {
                let bin = FAST_BOUND.iter().position(|b| c >= b.0).unwrap();
                worst[bin] = worst[bin].max((f - e).abs() / e);
            }
        }
        let (mut kr, mut kt) = ([0.0], [0.0]);
        fast.deltas(&hit, wo, &mut kr, &mut kt);
        worst_kr = worst_kr.max((kr[0] - s.kr(wo[2])).abs());
    }
    (worst, worst_kr)
}

#[test]
fn fast_mode_is_within_its_bound() {
    for (name, stack) in [
        ("teapot σ0=25", teapot(25.0)),
        ("teapot σ0=50", teapot(50.0)),
        ("bare Al σ0=25", bare_aluminium(25.0)),
        // kτ ≈ 500: the series table reaches its node limit (its ln g axis ends at e^−17.4 and
        // the series above is summed per evaluation).
        (
            "teapot σ0=25, τ=20 µm",
            multifilm::paper::teapot()
                .unwrap()
                .with_roughness(Roughness::new(25.0, 2e4).unwrap())
                .unwrap(),
        ),
    ] {
        let seed = HeTorranceFilm::new(&stack, Mode::Fast).unwrap();
        assert!(seed.fast_seed().series_nodes() <= multifilm::rough::fast::MAX_SERIES_NODES);
        let (worst, worst_kr) = fast_errors(&stack, 21, 300);
        println!(
            "{name}: f by min cos ≥ 0.2 / 0.05 / 0: {:?}, k_r {worst_kr:.1e}",
            worst.map(|x| format!("{x:.1e}"))
        );
        for (b, w) in FAST_BOUND.iter().zip(worst) {
            assert!(w <= b.1, "{name}: {w:e} above {:e} (cos ≥ {})", b.1, b.0);
        }
        assert!(worst_kr <= FAST_KR_BOUND, "{name}: k_r {worst_kr:e}");
    }
}

/// The measurement behind the bound (3000 ωo × 20 ωi per stack); prints the table.
#[test]
#[ignore]
fn fast_mode_error_table() {
    let constant = multifilm::paper::teapot_constant()
        .unwrap()
        .with_roughness(Roughness::new(25.0, 300.0).unwrap())
        .unwrap();
    for (name, stack) in [
        ("teapot σ0=25", teapot(25.0)),
        ("teapot σ0=50", teapot(50.0)),
        ("teapot constant σ0=25", constant),
        ("bare Al σ0=25", bare_aluminium(25.0)),
        ("bare Al σ0=50", bare_aluminium(50.0)),
    ] {
        let (worst, worst_kr) = fast_errors(&stack, 7, 3000);
        println!(
            "{name}: f by min cos ≥ 0.2 / 0.05 / 0: {:?}, k_r {worst_kr:.1e}",
            worst.map(|x| format!("{x:.1e}"))
        );
    }
}

#[test]
fn fast_mode_is_reciprocal() {
    let film = HeTorranceFilm::new(&teapot(50.0), Mode::Fast).unwrap();
    let mut rng = Rng(13);
    for _ in 0..2000 {
        let hero = [
            rng.wavelength(),
            rng.wavelength(),
            rng.wavelength(),
            rng.wavelength(),
        ];
        let hit = Hit::new(&hero);
        let (wo, wi) = (rng.direction(), rng.direction());
        let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
        film.eval(&hit, wo, wi, &mut a);
        film.eval(&hit, wi, wo, &mut b);
        for i in 0..4 {
            assert!((a[i] - b[i]).abs() <= 1e-12 * a[i], "{a:?} vs {b:?}");
        }
    }
}

#[test]
fn a_thickness_scale_is_the_scaled_stack() {
    let stack = teapot(25.0);
    let scaled = Stack::with_ambient_index(
        1.0,
        stack
            .layers()
            .iter()
            .map(|l| multifilm::Layer::new(l.material.clone(), 0.8 * l.thickness_nm))
            .collect(),
        stack.substrate().clone(),
    )
    .unwrap()
    .with_roughness(*stack.roughness().unwrap())
    .unwrap();
    let exact = HeTorranceFilm::new(&stack, Mode::Exact).unwrap();
    let fast = HeTorranceFilm::new(&stack, Mode::Fast).unwrap();
    let mut rng = Rng(14);
    for _ in 0..40 {
        let hero = [rng.wavelength(), rng.wavelength()];
        let hit = Hit::new(&hero).with_thickness_scale(0.8);
        let (wo, wi) = (rng.direction(), rng.direction());
        let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
        exact.eval(&hit, wo, wi, &mut a);
        fast.eval(&hit, wo, wi, &mut b);
        for (i, &w) in hero.iter().enumerate() {
            let s = RoughSample::from_stack(&scaled, w).unwrap();
            let want = paper_kd(&s, wo, wi);
            assert!((a[i] - want).abs() <= 1e-10 * want, "{} vs {want}", a[i]);
            // Fast at a scaled thickness: the film factors exact, the seed from the tables.
            if wo[2].min(wi[2]) >= 0.2 {
                assert!((b[i] - want).abs() <= 1e-4 * want, "{} vs {want}", b[i]);
            }
        }
    }
}

#[test]
fn the_delta_lobe_is_kr_in_the_mirror_direction() {
    for mode in [Mode::Exact, Mode::Fast] {
        let film = HeTorranceFilm::new(&teapot(25.0), mode).unwrap();
        let hero = [450.0, 550.0, 650.0];
        let hit = Hit::new(&hero);
        let wo = [0.3, -0.2, 0.8];
        let (mut kr, mut kt) = ([0.0; 3], [0.0; 3]);
        let dirs = film.deltas(&hit, wo, &mut kr, &mut kt);
        let n = (0.09f64 + 0.04 + 0.64).sqrt();
        let want = [-0.3 / n, 0.2 / n, 0.8 / n];
        let got = dirs.reflection.unwrap();
        assert!((0..3).all(|i| (got[i] - want[i]).abs() < 1e-15));
        assert_eq!(dirs.transmission, None);
        // u₀ = 0 picks the delta: f = k_r, pdf = the delta's probability.
        let mut f = [0.0; 3];
        let s = film.sample(&hit, wo, [0.0, 0.5, 0.5], &mut f).unwrap();
        assert!(s.is_delta());
        assert_eq!(s.wi, mirror(multifilm::bsdf::unit(wo).unwrap()));
        assert_eq!(f, kr);
        // P_δ = k̄_r/(k̄_r + Â_d) ∈ [0.02, 0.98].
        assert!((0.02..=0.98).contains(&s.pdf), "{}", s.pdf);
        // eval and pdf exclude it.
        let mut g = [0.0; 3];
        film.eval(&hit, wo, s.wi, &mut g);
        assert!(g.iter().all(|&x| x > 0.0)); // the continuous lobe is there too
    }
}

#[test]
fn a_stack_without_roughness_is_a_smooth_mirror() {
    let stack = multifilm::paper::teapot().unwrap();
    let film = HeTorranceFilm::new(&stack, Mode::Fast).unwrap();
    let hero = [480.0, 600.0];
    let hit = Hit::new(&hero);
    let wo = [0.1, 0.2, 0.9];
    let mut f = [1.0; 2];
    film.eval(&hit, wo, [0.0, 0.3, 0.8], &mut f);
    assert_eq!(f, [0.0; 2]);
    assert_eq!(film.pdf(&hit, wo, [0.0, 0.3, 0.8]), 0.0);
    for u0 in [0.0, 0.5, 0.999] {
        let s = film.sample(&hit, wo, [u0, 0.3, 0.7], &mut f).unwrap();
        assert!(s.is_delta() && s.pdf == 1.0);
        for (i, &w) in hero.iter().enumerate() {
            let smooth = stack
                .sample(w)
                .unwrap()
                .evaluate(multifilm::bsdf::unit(wo).unwrap()[2])
                .r();
            assert!((f[i] - smooth).abs() < 1e-3, "{} vs {smooth}", f[i]);
        }
    }
}

#[test]
fn sample_eval_and_pdf_agree() {
    for mode in [Mode::Exact, Mode::Fast] {
        let film = HeTorranceFilm::new(&teapot(50.0), mode).unwrap();
        let mut rng = Rng(15);
        let mut continuous = 0;
        for _ in 0..300 {
            let hero = [rng.wavelength(), rng.wavelength()];
            let hit = Hit::new(&hero);
            let wo = rng.direction();
            let u = [rng.next(), rng.next(), rng.next()];
            let mut f = [0.0; 2];
            let Some(s) = film.sample(&hit, wo, u, &mut f) else {
                assert_eq!(f, [0.0; 2]);
                continue;
            };
            if s.is_delta() {
                continue;
            }
            continuous += 1;
            let mut g = [0.0; 2];
            film.eval(&hit, wo, s.wi, &mut g);
            assert_eq!(f, g);
            assert_eq!(s.pdf, film.pdf(&hit, wo, s.wi));
            assert!(s.pdf > 0.0 && s.wi[2] > 0.0);
        }
        assert!(continuous > 100, "{continuous} continuous samples of 300");
    }
}

#[test]
fn no_nan_on_random_grazing_and_below_horizon_inputs() {
    let odd = [
        0.0,
        -0.0,
        1e-300,
        -1e-300,
        1e-12,
        1.0,
        -1.0,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e300,
    ];
    for mode in [Mode::Exact, Mode::Fast] {
        let film = HeTorranceFilm::new(&teapot(25.0), mode).unwrap();
        let mut rng = Rng(16);
        let n = if mode == Mode::Fast { 20_000 } else { 1_000 };
        for i in 0..n {
            let pick = |rng: &mut Rng| {
                if rng.next() < 0.3 {
                    odd[(rng.next() * odd.len() as f64) as usize]
                } else {
                    2.0 * rng.next() - 1.0
                }
            };
            let wo = [pick(&mut rng), pick(&mut rng), pick(&mut rng)];
            let wi = [pick(&mut rng), pick(&mut rng), pick(&mut rng)];
            let hero = [
                if i % 7 == 0 {
                    f64::NAN
                } else {
                    300.0 + 600.0 * rng.next()
                },
                rng.wavelength(),
            ];
            let scale = [1.0, 0.0, f64::NAN, 3.0, -1.0][i % 5];
            let hit = Hit::new(&hero).with_thickness_scale(scale);
            let mut f = [0.0; 2];
            film.eval(&hit, wo, wi, &mut f);
            assert!(f.iter().all(|x| x.is_finite() && *x >= 0.0), "{f:?}");
            let p = film.pdf(&hit, wo, wi);
            assert!(p.is_finite() && p >= 0.0);
            let u = [pick(&mut rng).abs(), rng.next(), pick(&mut rng)];
            if let Some(s) = film.sample(&hit, wo, u, &mut f) {
                assert!(s.pdf.is_finite() && s.pdf > 0.0);
                assert!(s.wi.iter().all(|x| x.is_finite()));
            }
            assert!(f.iter().all(|x| x.is_finite() && *x >= 0.0), "{f:?}");
            let (mut kr, mut kt) = ([0.0; 2], [0.0; 2]);
            film.deltas(&hit, wo, &mut kr, &mut kt);
            assert!(kr.iter().all(|x| x.is_finite() && (0.0..=1.0).contains(x)));
        }
    }
}

#[test]
fn bad_ranges_and_uncovered_materials_are_errors() {
    let stack = teapot(25.0);
    assert!(HeTorranceFilm::with_range_nm(&stack, Mode::Fast, 500.0, 400.0).is_err());
    assert!(HeTorranceFilm::with_range_nm(&stack, Mode::Fast, f64::NAN, 400.0).is_err());
    // The library's aluminium does not reach 100 nm.
    assert!(HeTorranceFilm::with_range_nm(&stack, Mode::Exact, 100.0, 400.0).is_err());
}

/// A fixed workload for instruction counts (`valgrind --tool=callgrind` on this test).
#[test]
#[ignore]
fn workload_for_callgrind() {
    let film = HeTorranceFilm::new(&teapot(25.0), Mode::Fast).unwrap();
    let mut rng = Rng(17);
    let mut acc = 0.0;
    for _ in 0..20_000 {
        let hero = [
            rng.wavelength(),
            rng.wavelength(),
            rng.wavelength(),
            rng.wavelength(),
        ];
        let hit = Hit::new(&hero);
        let (wo, wi) = (rng.direction(), rng.direction());
        let mut f = [0.0; 4];
        film.eval(&hit, wo, wi, &mut f);
        acc += f[0];
        if let Some(s) = film.sample(&hit, wo, [rng.next(), rng.next(), rng.next()], &mut f) {
            acc += f[1] * s.pdf;
        }
    }
    assert!(acc.is_finite());
}

/// A near-perfect reflector: a bare substrate of ñ = 0.05 + 50i (|F|² ≈ 0.9999 at normal).
fn near_perfect_reflector(sigma0: f64) -> Stack {
    Stack::new(
        Material::constant(1.0, 0.0).unwrap(),
        vec![],
        Material::constant(0.05, 50.0).unwrap(),
    )
    .unwrap()
    .with_roughness(Roughness::new(sigma0, 300.0).unwrap())
    .unwrap()
}

/// The chi-square cases: Teapot σ₀ = 25 and 50 nm, bare aluminium σ₀ = 25 nm; ωo from normal to
/// 85°; 4 hero wavelengths.
fn chi2_cases() -> Vec<(&'static str, Stack)> {
    vec![
        ("teapot σ0=25", teapot(25.0)),
        ("teapot σ0=50", teapot(50.0)),
        ("bare Al σ0=25", bare_aluminium(25.0)),
    ]
}

const HERO: [f64; 4] = [420.0, 537.5, 655.0, 772.5];

fn run_chi2(samples: usize, bins: (usize, usize)) {
    let cases = chi2_cases();
    let alpha = sidak_alpha(0.01, cases.len() * CASE_ANGLES_DEG.len());
    let cfg = Chi2Config {
        cos_bins: bins.0,
        phi_bins: bins.1,
        ..Chi2Config::new(samples)
    };
    let hit = Hit::new(&HERO);
    for (name, stack) in &cases {
        let film = HeTorranceFilm::new(stack, Mode::Fast).unwrap();
        for &theta in &CASE_ANGLES_DEG {
            let wo = dir(theta, 30.0);
            let r = chi2(&film, &hit, wo, &cfg);
            println!(
                "{name} θo = {theta}°: p {:.3}, delta p {:.3}, continuous {}, none {}, ∫pdf {:.4}",
                r.p_value, r.delta_p_value, r.continuous, r.none, r.pdf_integral
            );
            assert!(r.passes(alpha), "{name} θo = {theta}°: {r:?}");
        }
    }
}

#[test]
fn chi2_of_the_sampler_small() {
    run_chi2(20_000, (10, 20));
}

/// The large version: 10⁶ samples per case (`cargo test --release --all-features --test
/// bsdf_he_torrance -- --ignored chi2_large`).
#[test]
#[ignore]
fn chi2_large_he_torrance_cases() {
    run_chi2(1_000_000, (40, 80));
}

#[test]
fn harness_agreement_and_sweep() {
    for mode in [Mode::Fast, Mode::Exact] {
        let film = HeTorranceFilm::new(&teapot(25.0), mode).unwrap();
        let hit = Hit::new(&HERO);
        let n = if mode == Mode::Fast { 2000 } else { 100 };
        for &theta in &CASE_ANGLES_DEG {
            let a = agreement(&film, &hit, dir(theta, 10.0), n, 4, 0.0);
            assert_eq!(a.max_f_error, 0.0, "{a:?}");
            assert_eq!(a.max_pdf_error, 0.0, "{a:?}");
            assert_eq!(a.delta_mismatches, 0, "{a:?}");
            assert!(a.checked > 0);
        }
        let calls = if mode == Mode::Fast { 50_000 } else { 500 };
        let r = sweep(&film, calls, 5);
        assert_eq!(r.violations, 0, "{:?}", r.first);
    }
}

/// The white furnace at one wavelength with the sampler's own estimator against
/// `RoughSample::directional_albedo` (16 points per panel), which exceeds 1 for a near-perfect
/// reflector: agreement within 4 standard errors plus the fast mode's error (relative 1e-3).
fn furnace_rows(samples: usize, angles: &[f64], print: bool) {
    for (name, stack) in [
        ("near-perfect reflector", near_perfect_reflector(25.0)),
        ("near-perfect reflector", near_perfect_reflector(50.0)),
        ("teapot", teapot(25.0)),
        ("teapot", teapot(50.0)),
    ] {
        let sigma0 = stack.roughness().unwrap().rms_height_nm;
        let film = HeTorranceFilm::new(&stack, Mode::Fast).unwrap();
        let w = [450.0];
        let hit = Hit::new(&w);
        let s = RoughSample::from_stack(&stack, 450.0).unwrap();
        for &theta in angles {
            let wo = dir(theta, 0.0);
            let quad = s
                .directional_albedo(wo[2], DiffuseForm::Reciprocal, 16)
                .total();
            let est = furnace(&film, &hit, wo, samples, 9, &|_| 1.0);
            let cos = furnace_cosine(&film, &hit, wo, samples, 9);
            let efficiency = cos.variance / est.variance;
            if print {
                println!(
                    "| {name} | {sigma0} | {theta}° | {quad:.4} | {:.4} ± {:.4} | {:.4} ± {:.4} | {efficiency:.1} |",
                    est.mean, est.std_error, cos.mean, cos.std_error
                );
            }
            let tol = 4.0 * est.std_error + 1e-3 * quad;
            assert!(
                (est.mean - quad).abs() <= tol,
                "{name} σ0 = {sigma0}, θ = {theta}°: {} ± {} vs {quad}",
                est.mean,
                est.std_error
            );
        }
    }
}

#[test]
fn white_furnace_agrees_with_the_quadrature_albedo() {
    furnace_rows(20_000, &[0.0, 60.0, 75.0], false);
}

/// docs/bsdf.md's furnace table (10⁶ samples per row).
#[test]
#[ignore]
fn white_furnace_table() {
    furnace_rows(1_000_000, &[0.0, 30.0, 60.0, 75.0, 85.0], true);
}

#[test]
fn the_near_perfect_reflector_exceeds_1_and_the_sampler_sees_it() {
    // He–Torrance is not energy conserving (docs/rough.md): the quadrature albedo of a
    // near-perfect reflector exceeds 1 at 75°, σ₀ = 25 nm, 450 nm, and the sampler's estimate
    // agrees (it does not hide it).
    let stack = near_perfect_reflector(25.0);
    let s = RoughSample::from_stack(&stack, 450.0).unwrap();
    let wo = dir(75.0, 0.0);
    let quad = s
        .directional_albedo(wo[2], DiffuseForm::Reciprocal, 16)
        .total();
    assert!(quad > 1.01, "{quad}");
    let film = HeTorranceFilm::new(&stack, Mode::Fast).unwrap();
    let w = [450.0];
    let est = furnace(&film, &Hit::new(&w), wo, 200_000, 10, &|_| 1.0);
    assert!(est.mean - 4.0 * est.std_error > 1.0, "{est:?}");
}

/// Variance of the continuous lobe's estimate (delta samples count 0) against cosine-weighted
/// sampling of ∫ f cos; returns var(cosine)/var(sampler).
fn continuous_efficiency(film: &HeTorranceFilm, wo: Vec3, w: &[f64], n: usize) -> f64 {
    let hit = Hit::new(w);
    let mut rng = Rng(31);
    let m = w.len();
    let (mut f, mut s1, mut s2, mut c1, mut c2) = (vec![0.0; m], 0.0, 0.0, 0.0, 0.0);
    for _ in 0..n {
        let u = [rng.next(), rng.next(), rng.next()];
        let x = match film.sample(&hit, wo, u, &mut f) {
            Some(s) if !s.is_delta() => f.iter().sum::<f64>() / m as f64 * s.wi[2] / s.pdf,
            _ => 0.0,
        };
        s1 += x;
        s2 += x * x;
        let (u1, u2) = (rng.next(), rng.next());
        let r = u1.sqrt();
        let phi = 2.0 * std::f64::consts::PI * u2;
        let wi = [r * phi.cos(), r * phi.sin(), (1.0 - u1).sqrt()];
        film.eval(&hit, wo, wi, &mut f);
        let y = f.iter().sum::<f64>() / m as f64 * std::f64::consts::PI;
        c1 += y;
        c2 += y * y;
    }
    let nf = n as f64;
    let var = |a: f64, b: f64| b / nf - (a / nf).powi(2);
    var(c1, c2) / var(s1, s2)
}

#[test]
#[ignore]
fn probe_sampler_tuning() {
    for stack in [teapot(25.0), teapot(50.0), near_perfect_reflector(25.0)] {
        let film = HeTorranceFilm::new(&stack, Mode::Fast).unwrap();
        let a0 = film.sampler_alpha();
        for (sa, lw) in [(1.0, 0.5), (0.8, 0.5), (1.0, 0.35)] {
            let f = film.clone().with_sampler(a0 * sa, lw);
            let e: Vec<String> = [0.0, 30.0, 60.0, 75.0, 85.0]
                .iter()
                .map(|&t| {
                    let wo = dir(t, 0.0);
                    let hit = Hit::new(&HERO);
                    let a = furnace(&f, &hit, wo, 100_000, 3, &|_| 1.0);
                    let b = furnace_cosine(&f, &hit, wo, 100_000, 3);
                    format!(
                        "{:.2}/{:.2}",
                        b.variance / a.variance,
                        continuous_efficiency(&f, wo, &HERO, 100_000)
                    )
                })
                .collect();
            println!("α0 {a0:.3} × {sa}, lobe {lw}: {e:?}");
        }
    }
}

/// The fast eval of a hero set (on x86-64 with AVX2, 4 wavelengths per vector) is the one-
/// wavelength composition η_d²·½ Σ_pol Φ_pol(l) Φ_pol(v) from `FastSeed::seed` and
/// `FilmFactors::factors` to rounding (the vector sums round in another order; f32 factors),
/// and its k_r is `FilmFactors::factors`'.
#[test]
fn fast_hero_sets_are_the_one_wavelength_composition() {
    let mut rng = Rng(19);
    for stack in [teapot(25.0), teapot(50.0), bare_aluminium(25.0)] {
        let film = HeTorranceFilm::new(&stack, Mode::Fast).unwrap();
        let (seed, factors) = (film.fast_seed(), film.film_factors().unwrap());
        for n in 1..=9 {
            for _ in 0..200 {
                // Out-of-range and NaN wavelengths too: clamped alike on both paths.
                let hero: Vec<f64> = (0..n)
                    .map(|_| match rng.next() {
                        u if u < 0.05 => f64::NAN,
                        u if u < 0.1 => 300.0 + 600.0 * rng.next(),
                        _ => rng.wavelength(),
                    })
                    .collect();
                let (wo, wi) = (rng.direction(), rng.direction());
                let mut f = vec![0.0; n];
                film.eval(&Hit::new(&hero), wo, wi, &mut f);
                // k_r of the delta lobe likewise.
                let (mut kr, mut kt) = (vec![0.0; n], vec![0.0; n]);
                film.deltas(&Hit::new(&hero), wo, &mut kr, &mut kt);
                for (&got, &w) in kr.iter().zip(&hero) {
                    let want = factors.factors(wo[2], w).1;
                    assert!((got - want).abs() <= 1e-6, "k_r at λ {w}: {got} vs {want}");
                }
                let cos_az = cos_azimuth(wo, wi);
                for (&got, &w) in f.iter().zip(&hero) {
                    let (l, _) = factors.factors(wi[2], w);
                    let (v, _) = factors.factors(wo[2], w);
                    let want = seed.seed(wi[2], wo[2], cos_az, w) * 0.5 * (l.s * v.s + l.p * v.p);
                    assert!(got.is_finite() && got >= 0.0);
                    assert!(
                        (got - want).abs() <= 1e-5 * want + 1e-300,
                        "λ {w}, n {n}: {got} vs {want}"
                    );
                }
            }
        }
    }
}
