//! The prepared coating's per-hit paths against the scalar reference (`Stack::sample` →
//! `SampledStack::evaluate`): hero wavelengths, (cos θ, λ) pairs, f32, thickness per hit, the
//! per-hit edge-case policy and the checked variants.

mod common;

use common::{mat, random_stack};
use multifilm::{Coating, Error, Layer, Material, Response, Stack, paper};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A hero set as pbrt-v4 draws it: λ₀ uniform in 360–830 nm, then λ₀ + k·117.5 nm wrapped
/// into the range (k·470/n for n ≠ 4).
fn hero(rng: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
    let l0 = rng.gen_range(360.0..830.0);
    (0..n)
        .map(|k| 360.0 + (l0 - 360.0 + k as f64 * 470.0 / n as f64) % 470.0)
        .collect()
}

fn direct(stack: &Stack, w: f64, cos: f64) -> Response {
    stack.sample(w).unwrap().evaluate(cos)
}

fn diff(a: &Response, b: &Response) -> f64 {
    [
        a.reflectance.s - b.reflectance.s,
        a.reflectance.p - b.reflectance.p,
        a.transmittance.s - b.transmittance.s,
        a.transmittance.p - b.transmittance.p,
    ]
    .iter()
    .fold(0.0f64, |m, d| m.max(d.abs()))
}

fn cosines(rng: &mut ChaCha8Rng) -> Vec<f64> {
    let mut c = vec![1.0, 0.0, 1e-300, 1e-9, 1e-4, 0.05, 0.5, 0.999];
    c.extend((0..6).map(|_| rng.gen_range(0.0..1.0)));
    c
}

/// f64 hero hits agree with the scalar path to ≤ 1e-13 in R and T (s and p), for every hero size
/// from 1 to 16, on random stacks with hard layers and on the Table 1 stacks (measured metals).
#[test]
fn hero_hits_agree_with_the_scalar_path() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut stacks: Vec<Stack> = (0..60).map(|_| random_stack(&mut rng)).collect();
    stacks.extend(paper::table1().unwrap().map(|s| s.stack));
    let mut worst = 0.0f64;
    for stack in &stacks {
        let coating = Coating::new(stack).unwrap();
        for cos in cosines(&mut rng) {
            let n = rng.gen_range(1..=16);
            let w = hero(&mut rng, n);
            let mut full = vec![Response::default(); n];
            let mut r = vec![0.0; n];
            coating.evaluate(cos, &w, &mut full);
            coating.reflectance(cos, &w, &mut r);
            for i in 0..n {
                let want = direct(stack, w[i], cos);
                worst = worst
                    .max(diff(&full[i], &want))
                    .max((r[i] - want.r()).abs());
                assert_eq!(r[i], full[i].r(), "R-only equals the full R");
                assert_eq!(full[i].substrate_absorbs, want.substrate_absorbs);
            }
        }
    }
    assert!(worst <= 1e-13, "worst |ΔR|, |ΔT| = {worst:e}");
}

/// Pairs are the same computation with a cos θ per lane: equal to the hero path per pair.
#[test]
fn pairs_equal_single_hits() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let stack = paper::teapot().unwrap();
    let coating = Coating::new(&stack).unwrap();
    for n in [1, 3, 4, 5, 17, 100] {
        let cos: Vec<f64> = (0..n).map(|_| rng.gen_range(-0.1..1.1)).collect();
        let w: Vec<f64> = (0..n).map(|_| rng.gen_range(350.0..840.0)).collect();
        let mut out = vec![Response::default(); n];
        let mut r = vec![0.0; n];
        coating.evaluate_pairs(&cos, &w, &mut out);
        coating.reflectance_pairs(&cos, &w, &mut r);
        for i in 0..n {
            let mut one = [Response::default()];
            coating.evaluate(cos[i], &w[i..=i], &mut one);
            assert!(diff(&out[i], &one[0]) <= 1e-15, "pair {i} of {n}");
            assert_eq!(r[i], out[i].r());
        }
    }
}

/// A batch of hero hits is the per-hit call for each hit: to ≤ 1e-15 in f64 (its lanes are
/// grouped across hits, in other vector widths), for hero sizes 1, 3, 4 and 16 and batch lengths
/// that leave partial groups; R-only equals the full R, and the f32 batch is within f32
/// rounding of the f32 per-hit call.
#[test]
fn hero_batches_equal_single_hits() {
    fn check<const N: usize>(coating: &Coating, rng: &mut ChaCha8Rng) {
        for n in [0, 1, 5, 9, 100] {
            let cos: Vec<f64> = (0..n).map(|_| rng.gen_range(-0.1..1.1)).collect();
            let sets: Vec<[f64; N]> = (0..n)
                .map(|_| {
                    let h = hero(rng, N);
                    core::array::from_fn(|k| h[k])
                })
                .collect();
            let mut r = vec![[0.0; N]; n];
            let mut full = vec![[Response::default(); N]; n];
            coating.reflectance_hits(&cos, &sets, &mut r);
            coating.evaluate_hits(&cos, &sets, &mut full);
            let cos32: Vec<f32> = cos.iter().map(|&c| c as f32).collect();
            let sets32: Vec<[f32; N]> = sets.iter().map(|s| s.map(|w| w as f32)).collect();
            let mut r32 = vec![[0.0f32; N]; n];
            let mut full32 = vec![[multifilm::Response32::default(); N]; n];
            coating.reflectance_hits_f32(&cos32, &sets32, &mut r32);
            coating.evaluate_hits_f32(&cos32, &sets32, &mut full32);
            for i in 0..n {
                let mut one = [Response::default(); N];
                coating.evaluate(cos[i], &sets[i], &mut one);
                let mut one32 = [0.0f32; N];
                coating.reflectance_f32(cos32[i], &sets32[i], &mut one32);
                for k in 0..N {
                    assert!(diff(&full[i][k], &one[k]) <= 1e-15, "hit {i} of {n}, λ {k}");
                    assert_eq!(r[i][k], full[i][k].r());
                    assert_eq!(r32[i][k], full32[i][k].r());
                    let tol = 4.0 * f32::EPSILON * one32[k].abs().max(1e-3);
                    assert!(
                        (r32[i][k] - one32[k]).abs() <= tol,
                        "f32 hit {i} of {n}, λ {k}"
                    );
                }
            }
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    for stack in [paper::teapot().unwrap(), random_stack(&mut rng)] {
        let coating = Coating::new(&stack).unwrap();
        check::<1>(&coating, &mut rng);
        check::<3>(&coating, &mut rng);
        check::<4>(&coating, &mut rng);
        check::<16>(&coating, &mut rng);
    }
}

/// f32 hits within 3e-5 of f64 on the Table 1 stacks (R and T).
#[test]
fn f32_hits_are_within_their_bound() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let mut worst = 0.0f64;
    for named in paper::table1().unwrap() {
        let coating = Coating::new(&named.stack).unwrap();
        for _ in 0..300 {
            let cos = rng.gen_range(0.0..1.0f64);
            let w = hero(&mut rng, 4);
            let w32: Vec<f32> = w.iter().map(|&x| x as f32).collect();
            let mut r32 = [0.0f32; 4];
            let mut full32 = [multifilm::Response32::default(); 4];
            coating.reflectance_f32(cos as f32, &w32, &mut r32);
            coating.evaluate_f32(cos as f32, &w32, &mut full32);
            for i in 0..4 {
                // The f64 reference at the f32-rounded inputs.
                let want = direct(&named.stack, w32[i] as f64, cos as f32 as f64);
                worst = worst
                    .max((r32[i] as f64 - want.r()).abs())
                    .max((full32[i].t_into_substrate() as f64 - want.t_into_substrate()).abs());
            }
        }
    }
    println!("f32 hero hits, Table 1 stacks: worst |ΔR|, |ΔT| = {worst:e}");
    assert!(worst <= 3e-5, "{worst:e}");
}

/// f32 pairs within 3e-5 of f64 on the Table 1 stacks (R and T), in batches whose lengths leave
/// partial groups (the group is 8 lanes, or 32 on an AVX-512 CPU), and R-only equal to the full R.
#[test]
fn f32_pairs_are_within_their_bound() {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let mut worst = 0.0f64;
    for named in paper::table1().unwrap() {
        let coating = Coating::new(&named.stack).unwrap();
        for n in [1, 7, 31, 33, 200] {
            let cos: Vec<f32> = (0..n).map(|_| rng.gen_range(0.0..1.0f32)).collect();
            let w: Vec<f32> = (0..n).map(|_| rng.gen_range(360.0..830.0f32)).collect();
            let mut r = vec![0.0f32; n];
            let mut full = vec![multifilm::Response32::default(); n];
            coating.reflectance_pairs_f32(&cos, &w, &mut r);
            coating.evaluate_pairs_f32(&cos, &w, &mut full);
            for i in 0..n {
                let want = direct(&named.stack, w[i] as f64, cos[i] as f64);
                assert_eq!(r[i], full[i].r(), "R-only equals the full R");
                worst = worst
                    .max((r[i] as f64 - want.r()).abs())
                    .max((full[i].t_into_substrate() as f64 - want.t_into_substrate()).abs());
            }
        }
    }
    println!("f32 pairs, Table 1 stacks: worst |ΔR|, |ΔT| = {worst:e}");
    assert!(worst <= 3e-5, "{worst:e}");
}

/// A thickness scale equals rebuilding the stack with every layer thickness scaled (0 included:
/// the layers are then absent).
#[test]
fn thickness_scale_equals_a_rebuilt_stack() {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let water = mat(1.333, 0.0);
    let soap =
        Stack::with_ambient_index(1.0, vec![Layer::new(water, 500.0)], mat(1.0, 0.0)).unwrap();
    let mut stacks = vec![soap, paper::teapot().unwrap()];
    stacks.extend((0..10).map(|_| random_stack(&mut rng)));
    for stack in &stacks {
        let coating = Coating::new(stack).unwrap();
        for scale in [0.0, 0.2, 1.0, 1.7, 3.0] {
            let scaled = Stack::new(
                stack.ambient().clone(),
                stack
                    .layers()
                    .iter()
                    .map(|l| Layer::new(l.material.clone(), l.thickness_nm * scale))
                    .collect(),
                stack.substrate().clone(),
            )
            .unwrap();
            let cos = rng.gen_range(0.0..1.0);
            let w = hero(&mut rng, 4);
            let mut r = [0.0; 4];
            coating.reflectance_scaled(cos, scale, &w, &mut r);
            for i in 0..4 {
                let want = direct(&scaled, w[i], cos).r();
                assert!(
                    (r[i] - want).abs() <= 1e-13,
                    "scale {scale}: {} vs {want}",
                    r[i]
                );
            }
        }
    }
}

/// A thickness scale per pair is the per-hit scaled call for each pair (≤ 1e-15, f64; f32 within
/// its rounding), so it equals a stack rebuilt at that thickness (the test above); odd scales
/// (NaN, negative, huge) follow the one policy.
#[test]
fn pairs_take_a_thickness_scale_each() {
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let water = mat(1.333, 0.0);
    let soap =
        Stack::with_ambient_index(1.0, vec![Layer::new(water, 500.0)], mat(1.0, 0.0)).unwrap();
    let stacks = [soap, paper::teapot().unwrap(), random_stack(&mut rng)];
    for (si, stack) in stacks.iter().enumerate() {
        let coating = Coating::new(stack).unwrap();
        for n in [1, 7, 33, 100] {
            let cos: Vec<f64> = (0..n).map(|_| rng.gen_range(0.0..1.0)).collect();
            let w: Vec<f64> = (0..n).map(|_| rng.gen_range(360.0..830.0)).collect();
            let odd = [0.0, f64::NAN, -1.0, 1e9, 1.0];
            let scale: Vec<f64> = (0..n)
                .map(|i| match i < odd.len() {
                    true => odd[i],
                    false => rng.gen_range(0.0..3.0),
                })
                .collect();
            let mut full = vec![Response::default(); n];
            let mut r = vec![0.0; n];
            coating.evaluate_pairs_scaled(&cos, &w, &scale, &mut full);
            coating.reflectance_pairs_scaled(&cos, &w, &scale, &mut r);
            let f32s = |x: &[f64]| x.iter().map(|&v| v as f32).collect::<Vec<f32>>();
            let (cos32, w32, scale32) = (f32s(&cos), f32s(&w), f32s(&scale));
            let mut r32 = vec![0.0f32; n];
            let mut full32 = vec![multifilm::Response32::default(); n];
            coating.reflectance_pairs_scaled_f32(&cos32, &w32, &scale32, &mut r32);
            coating.evaluate_pairs_scaled_f32(&cos32, &w32, &scale32, &mut full32);
            for i in 0..n {
                let mut one = [Response::default()];
                coating.evaluate_scaled(cos[i], scale[i], &w[i..=i], &mut one);
                assert!(
                    diff(&full[i], &one[0]) <= 1e-15,
                    "pair {i} of {n}, scale {}",
                    scale[i]
                );
                assert_eq!(r[i], full[i].r());
                assert_eq!(r32[i], full32[i].r());
                // f32 against f64 at the f32-rounded inputs (a thick film's phase moves with
                // λ's rounding), on the well-conditioned stacks (soap film, Teapot).
                if si < 2 {
                    let (c, l, t) = (cos32[i].into(), w32[i].into(), scale32[i].into());
                    let mut at32 = [0.0];
                    coating.reflectance_scaled(c, t, &[l], &mut at32);
                    let d = f64::from(r32[i]) - at32[0];
                    assert!(d.abs() <= 3e-5, "f32 pair {i}, scale {t}: {d:e}");
                }
            }
        }
    }
}

/// Out-of-policy input is clamped, never a panic or a NaN, and equals the clamped input.
#[test]
fn edge_inputs_follow_the_one_policy() {
    let stack = paper::teapot().unwrap();
    let coating = Coating::new(&stack).unwrap();
    let odd = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        -1.0,
        0.0,
        1e-310,
        1e6,
    ];
    for &cos in &odd {
        for &w in &odd {
            for &scale in &odd {
                let mut r = [0.0; 2];
                coating.reflectance_scaled(cos, scale, &[w, 550.0], &mut r);
                assert!(
                    r.iter().all(|x| (0.0..=1.0).contains(x)),
                    "{cos} {w} {scale}: {r:?}"
                );
                let c = if cos >= 0.0 { cos.min(1.0) } else { 0.0 };
                let wl = if w >= 360.0 { w.min(830.0) } else { 360.0 };
                let s = if scale.is_nan() {
                    1.0
                } else {
                    scale.clamp(0.0, 1e6)
                };
                let mut want = [0.0];
                coating.reflectance_scaled(c, s, &[wl], &mut want);
                assert_eq!(r[0], want[0], "{cos} {w} {scale}");
            }
        }
    }
    let mut r32 = [0.0f32; 3];
    coating.reflectance_f32(f32::NAN, &[f32::NAN, -5.0, 1e9], &mut r32);
    assert!(r32.iter().all(|x| (0.0..=1.0).contains(x)), "{r32:?}");
}

#[test]
fn checked_calls_report_out_of_policy_input() {
    let coating = Coating::new(&paper::teapot().unwrap()).unwrap();
    let mut r = [0.0; 2];
    assert!(
        coating
            .checked_reflectance(0.5, &[400.0, 830.0], &mut r)
            .is_ok()
    );
    for (cos, w) in [
        (-0.1, 500.0),
        (f64::NAN, 500.0),
        (0.5, 359.0),
        (0.5, f64::NAN),
    ] {
        let e = coating
            .checked_reflectance(cos, &[500.0, w], &mut r)
            .unwrap_err();
        assert!(matches!(e, Error::InvalidParameter { .. }), "{e}");
    }
    let e = coating
        .checked_reflectance_scaled(0.5, -1.0, &[500.0, 600.0], &mut r)
        .unwrap_err();
    assert!(e.to_string().contains("thickness scale"), "{e}");
}

#[test]
fn construction_errors_name_the_medium_and_its_range() {
    // Si (Green 2008) covers 250–1450 nm; an nk table of 400–700 nm does not cover the default.
    let narrow = Material::table("narrow", &[[400.0, 1.5, 0.0], [700.0, 1.6, 0.0]]).unwrap();
    let stack =
        Stack::with_ambient_index(1.0, vec![Layer::new(narrow, 100.0)], mat(1.5, 0.0)).unwrap();
    let e = Coating::new(&stack).unwrap_err();
    let text = e.to_string();
    assert!(matches!(e, Error::WavelengthOutOfRange { .. }), "{text}");
    assert!(
        text.contains("layer 1") && text.contains("narrow") && text.contains("400"),
        "{text}"
    );
    // Narrowing the range fixes it.
    assert!(Coating::with_range_nm(&stack, 400.0, 700.0).is_ok());
    for (lo, hi) in [
        (500.0, 400.0),
        (f64::NAN, 500.0),
        (0.0, 500.0),
        (400.0, f64::INFINITY),
    ] {
        assert!(matches!(
            Coating::with_range_nm(&stack, lo, hi),
            Err(Error::InvalidParameter { .. })
        ));
    }
}

#[cfg(feature = "rayon")]
#[test]
fn parallel_pairs_equal_the_single_threaded_call() {
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let coating = Coating::new(&paper::cylinder().unwrap()).unwrap();
    let n = 5000;
    let cos: Vec<f64> = (0..n).map(|_| rng.gen_range(0.0..1.0)).collect();
    let w: Vec<f64> = (0..n).map(|_| rng.gen_range(360.0..830.0)).collect();
    let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
    coating.reflectance_pairs(&cos, &w, &mut a);
    coating.par_reflectance_pairs(&cos, &w, &mut b);
    assert_eq!(a, b);
    let (mut a, mut b) = (vec![Response::default(); n], vec![Response::default(); n]);
    coating.evaluate_pairs(&cos, &w, &mut a);
    coating.par_evaluate_pairs(&cos, &w, &mut b);
    assert_eq!(a, b);
}
