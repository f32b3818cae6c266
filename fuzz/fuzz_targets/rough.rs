//! Rough k_r and k_d from arbitrary numbers (σ₀, τ, albedo, indices, thicknesses, λ, the three
//! cosines): either a clear `Error`, or k_r ∈ [0, 1] and k_d finite and ≥ 0 in every form, and at
//! σ₀ = 0 k_r equal to the smooth reflectance.
#![no_main]

use arbitrary::{Result, Unstructured};
use libfuzzer_sys::fuzz_target;
use multifilm::rough::{DiffuseForm, RoughSample, he_torrance};
use multifilm::{Layer, Material, Roughness, Stack};
use multifilm_fuzz::chance;
use multifilm_fuzz::invariants::{self, Case, F64_SLACK, rough_value};
use multifilm_fuzz::{cosine, num};

fn run(data: &[u8]) -> Result<()> {
    let mut u = Unstructured::new(data);
    let count = u.int_in_range(0usize..=3)?;
    let mut layers = Vec::with_capacity(count);
    let mut inputs = Vec::with_capacity(count);
    for i in 0..count {
        let n = num(&mut u, 1.0, 3.0)?;
        // The last layer (medium N) must be transparent; others may absorb.
        let k = if i + 1 == count || chance(&mut u, 1, 2)? {
            0.0
        } else {
            num(&mut u, 0.0, 5.0)?
        };
        let d = num(&mut u, 0.0, 1500.0)?;
        let Ok(m) = Material::constant(n, k) else {
            return Ok(());
        };
        layers.push(Layer::new(m, d));
        inputs.push((n, k, d));
    }
    let (ns, ks) = (num(&mut u, 0.05, 3.0)?, num(&mut u, 0.0, 8.0)?);
    // KNOWN ISSUE (reported; tests/robustness.rs
    // `fresnel_at_a_critical_angle_with_an_underflowing_extinction_is_finite`, ignored until
    // fixed): a substrate k below ~1e-300 gives a NaN Fresnel factor at a critical angle.
    let ks = if ks > 0.0 && ks < 1e-300 { 0.0 } else { ks };
    let Ok(substrate) = Material::constant(ns, ks) else {
        return Ok(());
    };
    let n0 = if !chance(&mut u, 1, 4)? {
        1.0
    } else {
        num(&mut u, 1.0, 2.0)?
    };
    let sigma = match u.int_in_range(0u8..=3)? {
        0 => 0.0,
        1 => num(&mut u, 0.0, 1000.0)?,
        _ => num(&mut u, 0.0, 100.0)?,
    };
    let tau = match u.int_in_range(0u8..=3)? {
        0 => num(&mut u, 1e5, 1e7)?,
        1 => num(&mut u, 0.0, 1e4)?,
        _ => num(&mut u, 10.0, 2000.0)?,
    };
    let albedo = if chance(&mut u, 1, 2)? {
        0.0
    } else {
        num(&mut u, 0.0, 1.0)?
    };
    let wavelength = num(&mut u, 300.0, 1000.0)?;
    let Ok(rough) = Roughness::new(sigma, tau).and_then(|r| r.with_uniform_diffuse_albedo(albedo))
    else {
        return Ok(());
    };
    let Ok(smooth) = Stack::with_ambient_index(n0, layers, substrate) else {
        return Ok(());
    };
    let Ok(stack) = smooth.clone().with_roughness(rough) else {
        return Ok(());
    };
    let Ok(sample) = RoughSample::from_stack(&stack, wavelength) else {
        return Ok(());
    };
    let what = format!("{stack:?} at {wavelength:e} nm");
    for _ in 0..u.int_in_range(1usize..=4)? {
        let (cl, ci) = (cosine(&mut u)?, cosine(&mut u)?);
        let cos_phi = match u.int_in_range(0u8..=3)? {
            0 => -1.0,
            1 => num(&mut u, -1.0, 1.0)?,
            _ => 2.0 * multifilm_fuzz::unit(&mut u)? - 1.0,
        };
        let kr = sample.kr(ci);
        rough_value(kr, 1.0 + F64_SLACK, &format_args!("{what}: k_r({ci:e})"));
        // The two paths differ in rounding only: the allowances of `invariants` (boundary
        // contrast, grazing) bound how far that rounding can be amplified.
        let case = Case {
            n0,
            layers: inputs.clone(),
            substrate: (ns, ks),
            wavelength_nm: wavelength,
        };
        let tol = 1e-13
            + 4.0 * case.contrast_allowance(f64::EPSILON)
            + invariants::grazing_allowance(f64::EPSILON, ci);
        if sigma == 0.0 {
            let smooth_r = smooth.sample(wavelength).map(|s| s.evaluate(ci).r());
            if let Ok(r) = smooth_r {
                assert!(
                    (kr - r).abs() <= tol,
                    "{what}: σ₀ = 0 k_r {kr:e} vs smooth {r:e} at {ci:e}"
                );
            }
        }
        let terms = sample.diffuse_terms(cl, ci, cos_phi);
        for form in [
            DiffuseForm::Reciprocal,
            DiffuseForm::EnergyConsistent,
            DiffuseForm::PaperEq17,
        ] {
            let kd = terms.get(form).unpolarized();
            rough_value(
                kd,
                f64::MAX,
                &format_args!("{what}: k_d {form:?} ({cl:e}, {ci:e}, {cos_phi:e})"),
            );
        }
    }
    // The interface alone from angles in degrees (the path that keeps the digits near the
    // mirror direction): finite and ≥ 0 for any angles.
    if let Ok(ht) = multifilm::rough::HeTorrance::new(
        sigma,
        tau,
        n0,
        multifilm::Complex64::new(ns, ks),
        wavelength,
    ) {
        let (l, i, phi) = (
            num(&mut u, 0.0, 90.0)?,
            num(&mut u, 0.0, 90.0)?,
            num(&mut u, 0.0, 360.0)?,
        );
        let d = ht.directional_diffuse_degrees(l, i, phi);
        rough_value(
            d,
            f64::MAX,
            &format_args!("ρ_dd({l:e}°, {i:e}°, {phi:e}°) of {ht:?}"),
        );
    }
    // The D series alone, from arbitrary g and A.
    let (g, a) = (num(&mut u, 0.0, 1e4)?, num(&mut u, 0.0, 1e6)?);
    let d = he_torrance::directional_diffuse_series(g, a);
    rough_value(d, f64::MAX, &format_args!("D series ({g:e}, {a:e})"));
    // Bounds from 1/m ≤ 2/(m + 1) and E[1/(M + 1)] = (1 − e^{−g})/g for M ~ Poisson(g): D ≤ 2/g;
    // at A = 0 also D ≥ (1 − e^{−g})/g − e^{−g} (the m = 0 term of E[1/(M + 1)] is e^{−g}).
    if g > 0.0 && g.is_finite() && a >= 0.0 && a.is_finite() {
        let upper = 2.0 / g;
        assert!(
            d <= upper * (1.0 + 1e-12),
            "D series ({g:e}, {a:e}) = {d:e} > 2/g"
        );
        if a == 0.0 && g >= 1e-3 {
            // (From g = 1e-3: below, the difference of two numbers near 1 is all rounding.)
            let lower = -(-g).exp_m1() / g - (-g).exp();
            assert!(
                d >= lower * (1.0 - 1e-12),
                "D series ({g:e}, 0) = {d:e} below {lower:e}"
            );
        }
    }
    Ok(())
}

fuzz_target!(|data: &[u8]| {
    let _ = run(data);
});
