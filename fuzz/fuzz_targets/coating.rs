//! The per-hit paths (`Coating`): arbitrary stacks, ranges, cos θ, wavelengths (NaN, ±∞, out of
//! range) and thickness scales through the hero-wavelength and the pair calls, f64 and f32, R-only
//! and full (each R-only call equal to its full call's R bit for bit).
//! Either a clear `Error` at preparation, or results that are finite, within [0, 1], and equal
//! to `Stack::sample` at the clamped inputs (the module's one policy) within the kernel's bound
//! for the input's conditioning (`invariants::kernel_f64`'s allowances); the `checked_*` calls
//! refuse exactly the inputs the policy would clamp.
#![no_main]

use arbitrary::{Result, Unstructured};
use libfuzzer_sys::fuzz_target;
use multifilm::{Coating, Response};
use multifilm_fuzz::chance;
use multifilm_fuzz::invariants::{self, Case};
use multifilm_fuzz::{cosine, num};

fn index(u: &mut Unstructured<'_>) -> Result<(f64, f64)> {
    let n = num(u, 0.05, 4.0)?;
    let k = if chance(u, 1, 2)? {
        0.0
    } else {
        num(u, 0.0, 8.0)?
    };
    Ok((n, k))
}

/// The per-hit policy for a wavelength (the module docs): clamped to the range, NaN to its start.
fn clamp_nm(w: f64, (lo, hi): (f64, f64)) -> f64 {
    if w >= lo { w.min(hi) } else { lo }
}

/// The per-hit policy for a thickness scale: [0, 10⁶], NaN to 1.
fn clamp_scale(s: f64) -> f64 {
    if s.is_nan() {
        1.0
    } else {
        s.clamp(0.0, multifilm::coating::MAX_THICKNESS_SCALE)
    }
}

/// The scalar reference at the clamped inputs, with the case (for the allowances), or `None`
/// where the scaled stack is beyond the stack limits (then only the plain invariants apply).
fn reference(base: &Case, scale: f64, w: f64, c: f64) -> Option<(Case, Response)> {
    let case = Case {
        layers: base
            .layers
            .iter()
            .map(|&(n, k, d)| (n, k, d * scale))
            .collect(),
        wavelength_nm: w,
        ..base.clone()
    };
    let r = case.stack()?.sample(w).ok()?.evaluate(c);
    Some((case, r))
}

fn bound(case: &Case, c: f64, epsilon: f64, plain: f64) -> f64 {
    plain
        + 8.0 * case.spread(c, 4.0 * epsilon)
        + 4.0 * case.contrast_allowance(epsilon)
        + invariants::grazing_allowance(epsilon, c)
}

fn run(data: &[u8]) -> Result<()> {
    let mut u = Unstructured::new(data);
    let count = u.int_in_range(0usize..=4)?;
    let mut layers = Vec::with_capacity(count);
    for _ in 0..count {
        let (n, k) = index(&mut u)?;
        layers.push((n, k, num(&mut u, 0.0, 2000.0)?));
    }
    let base = Case {
        n0: 1.0,
        layers,
        substrate: index(&mut u)?,
        wavelength_nm: 550.0,
    };
    let Some(stack) = base.stack() else {
        return Ok(());
    };
    let (lo, hi) = if chance(&mut u, 1, 2)? {
        multifilm::coating::DEFAULT_RANGE_NM
    } else {
        let a = num(&mut u, 100.0, 3000.0)?;
        (a, a + num(&mut u, 0.0, 2000.0)?)
    };
    let Ok(coating) = Coating::with_range_nm(&stack, lo, hi) else {
        return Ok(());
    };
    let range = coating.range_nm();
    let n = u.int_in_range(1usize..=9)?;
    let wavelengths: Vec<f64> = (0..n).map(|_| num(&mut u, lo, hi)).collect::<Result<_>>()?;
    let c = cosine(&mut u)?;
    let scale = if chance(&mut u, 1, 2)? {
        1.0
    } else {
        num(&mut u, 0.0, 3.0)?
    };
    // Hero wavelengths at one cos θ (scaled), f64: R and the full response.
    let mut r = vec![0.0; n];
    let mut full = vec![Response::default(); n];
    coating.reflectance_scaled(c, scale, &wavelengths, &mut r);
    coating.evaluate_scaled(c, scale, &wavelengths, &mut full);
    let cc = if c > 0.0 { c.min(1.0) } else { 0.0 };
    for (i, &w) in wavelengths.iter().enumerate() {
        let w = clamp_nm(w, range);
        let Some((case, want)) = reference(&base, clamp_scale(scale), w, cc) else {
            continue;
        };
        invariants::response_of(&case, cc, &full[i]);
        let d = invariants::max_diff(&full[i], &want).max((r[i] - want.r()).abs());
        if d > invariants::KERNEL_F64 {
            let b = bound(&case, cc, f64::EPSILON, invariants::KERNEL_F64);
            assert!(
                d <= b,
                "{case:?} cos {cc:e}: hero {:?} / R {:e} vs sample {want:?}: {d:e} > {b:e}",
                full[i],
                r[i]
            );
        }
    }
    // Pairs, f64 and f32 (the f32 cos θ and λ are the rounded ones).
    let cos: Vec<f64> = (0..n).map(|_| cosine(&mut u)).collect::<Result<_>>()?;
    let mut pairs = vec![Response::default(); n];
    coating.evaluate_pairs(&cos, &wavelengths, &mut pairs);
    let (cos32, wl32): (Vec<f32>, Vec<f32>) = cos
        .iter()
        .zip(&wavelengths)
        .map(|(&c, &w)| (c as f32, w as f32))
        .unzip();
    let mut r32 = vec![0f32; n];
    coating.reflectance_pairs_f32(&cos32, &wl32, &mut r32);
    for i in 0..n {
        let ci = if cos[i] > 0.0 { cos[i].min(1.0) } else { 0.0 };
        let w = clamp_nm(wavelengths[i], range);
        let Some((case, want)) = reference(&base, 1.0, w, ci) else {
            continue;
        };
        invariants::response_of(&case, ci, &pairs[i]);
        let d = invariants::max_diff(&pairs[i], &want);
        if d > invariants::KERNEL_F64 {
            let b = bound(&case, ci, f64::EPSILON, invariants::KERNEL_F64);
            assert!(
                d <= b,
                "{case:?} cos {ci:e}: pair {:?} vs sample {want:?}: {d:e} > {b:e}",
                pairs[i]
            );
        }
        let x = f64::from(r32[i]);
        assert!(x.is_finite() && x >= 0.0, "{case:?}: f32 pair R {x:e}");
        let c32 = f64::from(cos32[i]);
        let c32 = if c32 > 0.0 { c32.min(1.0) } else { 0.0 };
        let w32 = clamp_nm(f64::from(wl32[i]), range);
        if let Some((case32, want32)) = reference(&base, 1.0, w32, c32) {
            let d = (x - want32.r()).abs();
            let b = bound(
                &case32,
                c32,
                f64::from(f32::EPSILON),
                invariants::KERNEL_F32,
            ) + 8.0 * case32.f32_rounding_change(c32);
            assert!(
                d <= b,
                "{case32:?} cos {c32:e}: f32 pair R {x:e} vs {:e}: {d:e} > {b:e}",
                want32.r()
            );
        }
    }
    // A batch of hits of one wavelength each is the pairs batch, bit for bit; the hero set as a
    // batch of one hit is the per-hit call (to rounding: its lanes may take another width).
    let sets: Vec<[f64; 1]> = wavelengths.iter().map(|&w| [w]).collect();
    let mut hits = vec![[Response::default()]; n];
    coating.evaluate_hits(&cos, &sets, &mut hits);
    for i in 0..n {
        assert_eq!(
            hits[i][0], pairs[i],
            "hit {i} of one wavelength vs the pair"
        );
    }
    if let Ok(set) = <[f64; 4]>::try_from(&wavelengths[..n.min(4)]) {
        let mut batch = [[Response::default(); 4]];
        coating.evaluate_hits(&[c], &[set], &mut batch);
        let mut one = [Response::default(); 4];
        coating.evaluate(c, &set, &mut one);
        for k in 0..4 {
            let d = invariants::max_diff(&batch[0][k], &one[k]);
            assert!(d <= 1e-15, "batch of one hit vs the hit, λ {k}: {d:e}");
        }
    }
    // Pairs at the hit's thickness scale are the per-hit scaled call for each pair.
    let mut scaled = vec![Response::default(); n];
    coating.evaluate_pairs_scaled(&cos, &wavelengths, &vec![scale; n], &mut scaled);
    for i in 0..n {
        let mut one = [Response::default()];
        coating.evaluate_scaled(cos[i], scale, &wavelengths[i..=i], &mut one);
        let d = invariants::max_diff(&scaled[i], &one[0]);
        assert!(d <= 1e-15, "scaled pair {i} vs the scaled hit: {d:e}");
    }
    // R-only pairs equal the full pairs' R bit for bit (f64 and f32).
    let mut r_pairs = vec![0.0; n];
    coating.reflectance_pairs(&cos, &wavelengths, &mut r_pairs);
    let mut pairs32 = vec![multifilm::Response32::default(); n];
    coating.evaluate_pairs_f32(&cos32, &wl32, &mut pairs32);
    for i in 0..n {
        assert_eq!(r_pairs[i], pairs[i].r(), "R-only pair {i} vs the full pair");
        assert_eq!(
            r32[i],
            pairs32[i].r(),
            "f32 R-only pair {i} vs the full f32 pair"
        );
    }
    // Hero wavelengths in f32 at the stack's own thicknesses (the f32 cos θ and λ are the
    // rounded ones): finite, in [0, 1] to the f32 bound, and near the f64 reference there.
    let mut hero32 = vec![0f32; n];
    let mut full32 = vec![multifilm::Response32::default(); n];
    let c32 = c as f32;
    coating.reflectance_f32(c32, &wl32, &mut hero32);
    coating.evaluate_f32(c32, &wl32, &mut full32);
    let cc32 = f64::from(c32);
    let cc32 = if cc32 > 0.0 { cc32.min(1.0) } else { 0.0 };
    for i in 0..n {
        let x = f64::from(hero32[i]);
        assert_eq!(
            hero32[i],
            full32[i].r(),
            "f32 hero R-only {i} vs the full one"
        );
        let w32 = clamp_nm(f64::from(wl32[i]), range);
        if let Some((case32, want32)) = reference(&base, 1.0, w32, cc32) {
            let d = (x - want32.r()).abs();
            let b = bound(
                &case32,
                cc32,
                f64::from(f32::EPSILON),
                invariants::KERNEL_F32,
            ) + 8.0 * case32.f32_rounding_change(cc32);
            assert!(
                x.is_finite() && d <= b,
                "{case32:?} cos {cc32:e}: f32 hero R {x:e} vs {:e}: {d:e} > {b:e}",
                want32.r()
            );
        }
    }
    // The unscaled calls are the scaled ones at scale 1.
    let mut r1 = vec![0.0; n];
    let mut r1s = vec![0.0; n];
    coating.reflectance(c, &wavelengths, &mut r1);
    coating.reflectance_scaled(c, 1.0, &wavelengths, &mut r1s);
    assert_eq!(r1, r1s, "reflectance vs reflectance_scaled at 1");
    // The checked calls refuse exactly what the policy clamps.
    let inside = (0.0..=1.0).contains(&c)
        && (0.0..=multifilm::coating::MAX_THICKNESS_SCALE).contains(&scale)
        && wavelengths.iter().all(|w| (range.0..=range.1).contains(w));
    let checked = coating.checked_reflectance_scaled(c, scale, &wavelengths, &mut r);
    assert_eq!(
        checked.is_ok(),
        inside,
        "checked_reflectance_scaled({c:e}, {scale:e}, {wavelengths:?}) in {range:?}: {checked:?}"
    );
    Ok(())
}

fuzz_target!(|data: &[u8]| {
    let _ = run(data);
});
