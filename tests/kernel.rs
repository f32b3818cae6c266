//! The batch kernel against the scalar reference `SampledStack::evaluate`, on every instruction set
//! this CPU has, and the plan simplifications against the complete stack.
//!
//! Tolerances: f64 kernel vs scalar ≤ 1e-13 absolute in R and T per polarization; each plan
//! simplification ≤ 1e-15; f32 kernel vs f64 scalar ≤ 1e-4 (stated and measured in
//! docs/performance.md).

use multifilm::kernel::{Isa, Model};
use multifilm::{KernelOptions, Response32};
mod common;

use common::{mat, random_layer, random_stack};
use multifilm::{Layer, Polarized, Response, SpectralPlan, Stack};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Angles including the edges: normal, grazing (cos θ = 0 and nearly 0), out of range (clamped).
fn angles(rng: &mut ChaCha8Rng, extra: usize) -> Vec<f64> {
    let mut c = vec![
        1.0, 0.0, 1e-300, 1e-12, 1e-6, 1e-3, 0.05, 0.3, 0.6, 0.8, 0.999999, -0.5, 1.5,
    ];
    c.extend((0..extra).map(|_| rng.gen_range(0.0..1.0)));
    c
}

fn wavelengths(rng: &mut ChaCha8Rng) -> Vec<f64> {
    (0..3).map(|_| rng.gen_range(380.0..780.0)).collect()
}

/// The scalar reference over a grid, wavelength-major.
fn scalar(plan: &SpectralPlan, cos: &[f64]) -> Vec<Response> {
    plan.samples()
        .iter()
        .flat_map(|s| cos.iter().map(move |&c| s.evaluate(c)))
        .collect()
}

/// Largest absolute difference of R_s, R_p, T_s, T_p.
fn max_diff(a: &[Response], b: &[Response]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| {
            (x.reflectance.s - y.reflectance.s)
                .abs()
                .max((x.reflectance.p - y.reflectance.p).abs())
                .max((x.transmittance.s - y.transmittance.s).abs())
                .max((x.transmittance.p - y.transmittance.p).abs())
        })
        .fold(0.0, f64::max)
}

fn max_diff_r(a: &[Polarized<f64>], b: &[Response]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| {
            (x.s - y.reflectance.s)
                .abs()
                .max((x.p - y.reflectance.p).abs())
        })
        .fold(0.0, f64::max)
}

fn kernel(plan: &SpectralPlan, cos: &[f64], isa: Isa, model: Model) -> Vec<Response> {
    let mut out = vec![Response::default(); plan.len() * cos.len()];
    plan.evaluate_with(cos, &mut out, &KernelOptions { isa, model })
        .unwrap();
    out
}

fn kernel_r(plan: &SpectralPlan, cos: &[f64], isa: Isa, model: Model) -> Vec<Polarized<f64>> {
    let mut out = vec![Polarized::default(); plan.len() * cos.len()];
    plan.reflectance_with(cos, &mut out, &KernelOptions { isa, model })
        .unwrap();
    out
}

#[test]
fn every_instruction_set_agrees_with_the_scalar_path_on_random_stacks() {
    let isas = Isa::available();
    assert!(isas.contains(&Isa::Portable) && isas.contains(&Isa::detect()));
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let mut worst = vec![0.0f64; isas.len()];
    for _ in 0..300 {
        let stack = random_stack(&mut rng);
        let plan = stack.plan(&wavelengths(&mut rng)).unwrap();
        let extra = rng.gen_range(0..40);
        let cos = angles(&mut rng, extra);
        let want = scalar(&plan, &cos);
        for (i, &isa) in isas.iter().enumerate() {
            for model in [Model::Minimal, Model::Complete] {
                let got = kernel(&plan, &cos, isa, model);
                assert!(
                    got.iter()
                        .all(|r| r.reflectance.s.is_finite() && r.transmittance.p.is_finite())
                );
                let d = max_diff(&got, &want);
                assert!(
                    d <= 1e-13,
                    "{isa:?} {model:?}: {d:e} on {stack:?} at {cos:?}"
                );
                worst[i] = worst[i].max(d);
                let got_r = kernel_r(&plan, &cos, isa, model);
                let d = max_diff_r(&got_r, &want);
                assert!(d <= 1e-13, "{isa:?} {model:?} R only: {d:e} on {stack:?}");
                worst[i] = worst[i].max(d);
            }
        }
    }
    for (isa, w) in isas.iter().zip(&worst) {
        println!("{}: max |Δ| vs scalar = {w:e}", isa.name());
    }
}

#[test]
fn evaluate_into_is_the_kernel_on_the_detected_instruction_set() {
    let mut rng = ChaCha8Rng::seed_from_u64(81);
    for _ in 0..20 {
        let plan = random_stack(&mut rng).plan(&wavelengths(&mut rng)).unwrap();
        let cos = angles(&mut rng, 17);
        let mut out = vec![Response::default(); plan.len() * cos.len()];
        plan.evaluate_into(&cos, &mut out);
        assert_eq!(out, kernel(&plan, &cos, Isa::detect(), Model::Minimal));
        assert_eq!(out, plan.evaluate(&cos));
    }
}

#[test]
fn unavailable_instruction_sets_are_an_error_not_a_crash() {
    let plan = Stack::with_ambient_index(1.0, vec![], mat(1.5, 0.0))
        .unwrap()
        .plan(&[500.0])
        .unwrap();
    let mut out = vec![Response::default(); 2];
    for isa in Isa::ALL {
        let r = plan.evaluate_with(
            &[1.0, 0.5],
            &mut out,
            &KernelOptions {
                isa,
                model: Model::Minimal,
            },
        );
        assert_eq!(r.is_ok(), isa.is_available(), "{isa:?}");
    }
}

/// Stacks with a layer whose index equals s = n₀ sin θ₀ at a chosen angle (q = 0: the singular
/// layer), next to it, and layers of the ambient's index at grazing incidence.
#[test]
fn singular_layers_and_total_internal_reflection_match_the_scalar_path() {
    let n0 = 1.5;
    // s = 1.2 at cos θ = 0.6 (sin θ = 0.8).
    let cos_sing = 0.6;
    let mut cos: Vec<f64> = (0..=40)
        .map(|i| cos_sing + (i as f64 - 20.0) * 1e-4)
        .collect();
    cos.extend([0.0, 1e-9, 0.3, 1.0]);
    let cases = vec![
        vec![Layer::new(mat(1.2, 0.0), 300.0)],
        vec![
            Layer::new(mat(1.9, 0.0), 100.0),
            Layer::new(mat(1.2, 0.0), 300.0),
            Layer::new(mat(1.9, 0.0), 80.0),
        ],
        vec![
            Layer::new(mat(1.2, 1e-4), 3000.0),
            Layer::new(mat(0.2, 3.0), 20.0),
        ],
        vec![
            Layer::new(mat(1.2, 0.0), 150.0),
            Layer::new(mat(1.2005, 0.0), 150.0),
        ],
        // The ambient's index inside the stack: singular at grazing.
        vec![
            Layer::new(mat(2.0, 0.0), 100.0),
            Layer::new(mat(1.5, 0.0), 200.0),
            Layer::new(mat(2.0, 0.0), 100.0),
        ],
    ];
    for layers in cases {
        for substrate in [mat(1.0, 0.0), mat(1.52, 0.0), mat(0.05, 3.3)] {
            let stack = Stack::with_ambient_index(n0, layers.clone(), substrate).unwrap();
            let plan = stack.plan(&[400.0, 550.0, 700.0]).unwrap();
            let want = scalar(&plan, &cos);
            for isa in Isa::available() {
                for model in [Model::Minimal, Model::Complete] {
                    let got = kernel(&plan, &cos, isa, model);
                    let d = max_diff(&got, &want);
                    assert!(d <= 1e-13, "{isa:?} {model:?}: {d:e} on {stack:?}");
                }
            }
        }
    }
}

#[test]
fn grazing_incidence_and_lane_tails() {
    let stack = multifilm::paper::teapot_constant().unwrap();
    let plan = stack.plan(&[380.0, 555.0, 780.0]).unwrap();
    for len in [1, 2, 3, 7, 8, 9, 15, 16, 17, 31, 33, 65] {
        let cos: Vec<f64> = (0..len).map(|i| i as f64 / len as f64).collect();
        let want = scalar(&plan, &cos);
        for isa in Isa::available() {
            let got = kernel(&plan, &cos, isa, Model::Minimal);
            assert!(max_diff(&got, &want) <= 1e-13, "{isa:?} len {len}");
            // cos θ = 0: R = 1, T = 0 as the scalar path.
            assert_eq!(got[0].reflectance, Polarized::both(1.0));
            assert_eq!(got[0].transmittance, Polarized::both(0.0));
        }
    }
}

/// Max |Δ| of the f32 kernel against the f64 scalar path.
fn f32_error(plan: &SpectralPlan, cos: &[f64], isa: Isa) -> f64 {
    let cos32: Vec<f32> = cos.iter().map(|&c| c as f32).collect();
    // The reference at the f32 angles, so that only the arithmetic is compared.
    let cos_back: Vec<f64> = cos32.iter().map(|&c| c as f64).collect();
    let want = scalar(plan, &cos_back);
    let mut got = vec![Response32::default(); plan.len() * cos.len()];
    plan.evaluate_f32_with(
        &cos32,
        &mut got,
        &KernelOptions {
            isa,
            model: Model::Minimal,
        },
    )
    .unwrap();
    got.iter()
        .zip(&want)
        .map(|(g, w)| {
            (g.reflectance.s as f64 - w.reflectance.s)
                .abs()
                .max((g.reflectance.p as f64 - w.reflectance.p).abs())
                .max((g.transmittance.s as f64 - w.transmittance.s).abs())
                .max((g.transmittance.p as f64 - w.transmittance.p).abs())
        })
        .fold(0.0, f64::max)
}

#[test]
fn f32_error_on_the_teapot_grid() {
    let stack = multifilm::paper::teapot_constant().unwrap();
    let wl: Vec<f64> = (0..81).map(|i| 380.0 + 5.0 * i as f64).collect();
    let plan = stack.plan(&wl).unwrap();
    let cos: Vec<f64> = (0..90)
        .map(|i| multifilm::cos_from_degrees(i as f64))
        .collect();
    for isa in Isa::available() {
        let e = f32_error(&plan, &cos, isa);
        println!("teapot f32 vs f64 max |Δ| ({}): {e:e}", isa.name());
        assert!(e <= 3e-5, "{isa:?}: {e:e}");
        assert!(e > 1e-8, "the f32 path ran in f32: {e:e}");
    }
}

#[test]
fn f32_error_against_f64_is_bounded() {
    let mut rng = ChaCha8Rng::seed_from_u64(32);
    let mut worst = 0.0f64;
    for _ in 0..200 {
        let plan = random_stack(&mut rng).plan(&wavelengths(&mut rng)).unwrap();
        let cos = angles(&mut rng, 30);
        for isa in Isa::available() {
            let e = f32_error(&plan, &cos, isa);
            assert!(e <= 1e-4, "{isa:?}: f32 error {e:e}");
            worst = worst.max(e);
        }
    }
    println!("f32 vs f64 max |Δ| over random stacks: {worst:e}");
    // It is f32 arithmetic, not an f64 result rounded at the end: the error is well above f32's
    // rounding of the output, which shows the f32 path really ran.
    assert!(worst > 1e-7, "{worst:e}");
}

/// Compares the kernel with [`Model::Minimal`] against [`Model::Complete`] and the scalar path.
///
/// R only: the opaque cut must change R by ≤ 1e-15 (its bound is 1e-17) against R from the R and
/// T evaluation with the same rewrites, and skipping τ must leave R bit for bit unchanged (τ never
/// feeds back into γ). R and T: the other simplifications are exact rewrites, so they change results by
/// rounding only; that is asserted ≤ 1e-14 here, and the figure is returned so the tests can show
/// it is of the size of the kernel-vs-scalar rounding difference with no simplification at all.
fn check_simplification(stack: &Stack, wl: &[f64], cos: &[f64]) -> (f64, f64) {
    let plan = stack.plan(wl).unwrap();
    let want = scalar(&plan, cos);
    let (mut rewrite, mut rounding, mut cut) = (0.0f64, 0.0f64, 0.0f64);
    for isa in Isa::available() {
        let minimal = kernel(&plan, cos, isa, Model::Minimal);
        let complete = kernel(&plan, cos, isa, Model::Complete);
        rewrite = rewrite
            .max(max_diff(&minimal, &complete))
            .max(max_diff(&minimal, &want));
        rounding = rounding.max(max_diff(&complete, &want));
        // The opaque cut: R only against R of R and T, both with the same (minimal) rewrites.
        let r_min = kernel_r(&plan, cos, isa, Model::Minimal);
        let d_cut = max_diff_r(&r_min, &minimal);
        assert!(
            d_cut <= 1e-15,
            "{isa:?}: the opaque cut changed R by {d_cut:e}"
        );
        cut = cut.max(d_cut);
        // Skipping τ (no cut in the complete model): R is bit for bit the same.
        let r_complete = kernel_r(&plan, cos, isa, Model::Complete);
        let d_tau = max_diff_r(&r_complete, &complete);
        assert_eq!(d_tau, 0.0, "{isa:?}: skipping τ changed R");
        assert!(max_diff_r(&r_min, &want) <= 1e-13);
    }
    assert!(
        rewrite <= 1e-14,
        "simplification changed results by {rewrite:e} on {stack:?}"
    );
    assert!(
        rounding <= 1e-14,
        "complete model vs scalar {rounding:e} on {stack:?}"
    );
    eprintln!(
        "rewrites {rewrite:e}, kernel-vs-scalar rounding without simplification {rounding:e}, opaque cut {cut:e}"
    );
    (rewrite, rounding)
}

fn grid_cos() -> Vec<f64> {
    (0..90)
        .map(|i| multifilm::cos_from_degrees(i as f64))
        .chain([0.0])
        .collect()
}

/// Builds the stack of `layers` (n, k, thickness nm) on `substrate` (n, k) in air, checks that
/// the plan simplifications change nothing on `wl` × [`grid_cos`], and asserts that the plan
/// models `modelled` layers for reflectance and transmittance at wavelength number `at`.
fn check_simplified_stack(
    layers: &[(f64, f64, f64)],
    substrate: (f64, f64),
    wl: &[f64],
    at: usize,
    modelled: usize,
) {
    let stack = Stack::with_ambient_index(
        1.0,
        layers
            .iter()
            .map(|&(n, k, d)| Layer::new(mat(n, k), d))
            .collect(),
        mat(substrate.0, substrate.1),
    )
    .unwrap();
    check_simplification(&stack, wl, &grid_cos());
    let m = stack.plan(wl).unwrap().modelled_layers(at);
    assert_eq!(m.reflectance_and_transmittance, modelled, "{m:?}");
}

#[test]
fn dropping_zero_thickness_layers_changes_nothing() {
    let layers = [
        (2.3, 0.0, 0.0),
        (1.45, 0.0, 120.0),
        (0.1, 4.0, 0.0),
        (2.1, 0.0, 0.0),
        (1.38, 0.0, 90.0),
        (0.9, 0.0, 0.0),
    ];
    let wl = [400.0, 550.0, 700.0];
    check_simplified_stack(&layers, (1.52, 0.0), &wl, 0, 2);
}

#[test]
fn merging_layers_of_the_same_material_changes_nothing() {
    let layers = [
        (1.45, 0.0, 60.0),
        (1.45, 0.0, 60.0),
        (2.2, 0.01, 40.0),
        (2.2, 0.01, 30.0),
        (2.2, 0.01, 20.0),
        (1.45, 0.0, 100.0),
    ];
    let wl = [400.0, 550.0, 700.0];
    check_simplified_stack(&layers, (0.2, 3.4), &wl, 1, 3);
}

#[test]
fn dropping_layers_of_the_ambient_or_transparent_substrate_index_changes_nothing() {
    let layers = [(1.0, 0.0, 300.0), (1.9, 0.0, 80.0), (1.52, 0.0, 500.0)];
    let wl = [420.0, 610.0];
    check_simplified_stack(&layers, (1.52, 0.0), &wl, 0, 1);
}

#[test]
fn stopping_at_an_opaque_layer_changes_reflectance_by_less_than_1e_15() {
    // 1 µm of a silver-like metal: nothing below it is visible in R.
    let mut rng = ChaCha8Rng::seed_from_u64(1000);
    for _ in 0..30 {
        let mut layers = vec![Layer::new(mat(1.45, 0.0), rng.gen_range(10.0..500.0))];
        layers.push(Layer::new(
            mat(rng.gen_range(0.04..0.3), rng.gen_range(3.0..7.0)),
            1000.0,
        ));
        layers.extend((0..rng.gen_range(1..6)).map(|_| random_layer(&mut rng)));
        let stack = Stack::with_ambient_index(1.0, layers, mat(1.52, 0.0)).unwrap();
        let wl = [380.0, 550.0, 780.0];
        let plan = stack.plan(&wl).unwrap();
        for i in 0..wl.len() {
            let m = plan.modelled_layers(i);
            assert_eq!(m.reflectance_only, 1, "cut below the metal: {m:?}");
        }
        check_simplification(&stack, &wl, &grid_cos());
    }
}

#[test]
fn reflectance_only_skips_tau_without_changing_r() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..50 {
        let stack = random_stack(&mut rng);
        let plan = stack.plan(&wavelengths(&mut rng)).unwrap();
        let cos = angles(&mut rng, 20);
        let full = kernel(&plan, &cos, Isa::detect(), Model::Complete);
        let r = kernel_r(&plan, &cos, Isa::detect(), Model::Complete);
        assert!(max_diff_r(&r, &full) <= 1e-15);
        let mut r2 = vec![Polarized::default(); r.len()];
        plan.reflectance_into(&cos, &mut r2);
        assert!(max_diff_r(&r2, &scalar(&plan, &cos)) <= 1e-13);
    }
}

#[cfg(feature = "rayon")]
#[test]
fn threaded_evaluation_is_identical_to_single_threaded() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for (waves, angles_n) in [(1, 900), (81, 90), (3, 5000)] {
        let stack = random_stack(&mut rng);
        let wl: Vec<f64> = (0..waves).map(|i| 380.0 + i as f64).collect();
        let plan = stack.plan(&wl).unwrap();
        let cos: Vec<f64> = (0..angles_n).map(|i| i as f64 / angles_n as f64).collect();
        let mut a = vec![Response::default(); wl.len() * cos.len()];
        let mut b = a.clone();
        plan.evaluate_into(&cos, &mut a);
        plan.par_evaluate_into(&cos, &mut b);
        assert_eq!(a, b);
        let cos32: Vec<f32> = cos.iter().map(|&c| c as f32).collect();
        let mut a32 = vec![Response32::default(); a.len()];
        let mut b32 = a32.clone();
        plan.evaluate_f32_into(&cos32, &mut a32);
        plan.par_evaluate_f32_into(&cos32, &mut b32);
        assert_eq!(a32, b32);
        let mut ra = vec![Polarized::default(); a.len()];
        let mut rb = ra.clone();
        plan.reflectance_into(&cos, &mut ra);
        plan.par_reflectance_into(&cos, &mut rb);
        assert_eq!(ra, rb);
    }
}

#[test]
#[should_panic(expected = "wavelengths × angles")]
fn a_wrong_output_length_panics() {
    let plan = Stack::with_ambient_index(1.0, vec![], mat(1.5, 0.0))
        .unwrap()
        .plan(&[500.0, 600.0])
        .unwrap();
    let mut out = vec![Response32::default(); 3];
    plan.evaluate_f32_into(&[1.0, 0.5], &mut out);
}

#[test]
fn teapot_grid_f64_agrees_with_the_scalar_path() {
    let stack = multifilm::paper::teapot_constant().unwrap();
    let wl: Vec<f64> = (0..81).map(|i| 380.0 + 5.0 * i as f64).collect();
    let plan = stack.plan(&wl).unwrap();
    let cos: Vec<f64> = (0..90)
        .map(|i| multifilm::cos_from_degrees(i as f64))
        .collect();
    let want = scalar(&plan, &cos);
    for isa in Isa::available() {
        let d = max_diff(&kernel(&plan, &cos, isa, Model::Minimal), &want);
        println!("teapot f64 vs scalar max |Δ| ({}): {d:e}", isa.name());
        assert!(d <= 1e-13, "{isa:?}: {d:e}");
    }
}

#[test]
fn a_default_build_uses_the_widest_instruction_set_of_this_cpu() {
    // Without std there is no feature detection and the portable copy runs (docs/no-std.md).
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    {
        let want = if is_x86_feature_detected!("avx512f") {
            Isa::Avx512
        } else if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
            Isa::Avx2Fma
        } else {
            Isa::Portable
        };
        assert_eq!(Isa::detect(), want);
    }
    #[cfg(not(all(target_arch = "x86_64", feature = "std")))]
    assert_eq!(Isa::detect(), Isa::Portable);
}

#[test]
fn f32_reflectance_only_matches_f32_r_and_t() {
    let mut rng = ChaCha8Rng::seed_from_u64(3232);
    for _ in 0..50 {
        let plan = random_stack(&mut rng).plan(&wavelengths(&mut rng)).unwrap();
        let cos: Vec<f32> = angles(&mut rng, 20).iter().map(|&c| c as f32).collect();
        let mut rt = vec![Response32::default(); plan.len() * cos.len()];
        let mut r = vec![Polarized::<f32>::default(); rt.len()];
        plan.evaluate_f32_into(&cos, &mut rt);
        plan.reflectance_f32_into(&cos, &mut r);
        for (a, b) in r.iter().zip(&rt) {
            // Same f32 recurrence; the opaque cut may move R by f32 rounding only.
            assert!((a.s - b.reflectance.s).abs() <= 1e-6 && (a.p - b.reflectance.p).abs() <= 1e-6);
        }
    }
}
