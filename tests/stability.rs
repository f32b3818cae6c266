//! Stability of the recurrence on inputs that break naive implementations: grazing incidence,
//! thick evanescent gaps, opaque metals, 1000-layer mirrors, sub-ångström layers, extreme k and
//! wavelengths, and the singular layer (q_j = 0). Nothing may be NaN or infinite, and where a
//! closed form exists the result must match it.

use multifilm::{Layer, Material, Response, SampledStack, Stack};

fn constant(n: f64, k: f64) -> Material {
    Material::constant(n, k).expect("valid constant index")
}

fn sampled(
    n0: f64,
    layers: &[(f64, f64, f64)],
    substrate: (f64, f64),
    wavelength_nm: f64,
) -> SampledStack {
    let layers = layers
        .iter()
        .map(|&(n, k, d)| Layer::new(constant(n, k), d))
        .collect();
    Stack::with_ambient_index(n0, layers, constant(substrate.0, substrate.1))
        .expect("valid stack")
        .sample(wavelength_nm)
        .expect("constant media sample at any wavelength")
}

/// Every number of a response is finite and in [0, 1], and R + T ≤ 1 (+ rounding).
fn assert_sane(r: &Response, what: &str) {
    for (name, x) in [
        ("Rs", r.reflectance.s),
        ("Rp", r.reflectance.p),
        ("Ts", r.transmittance.s),
        ("Tp", r.transmittance.p),
    ] {
        assert!(
            x.is_finite() && (0.0..=1.0).contains(&x),
            "{what}: {name} = {x}"
        );
    }
    assert!(
        r.reflectance.s + r.transmittance.s <= 1.0 + 1e-12,
        "{what}: Rs + Ts = {}",
        r.reflectance.s + r.transmittance.s
    );
    assert!(
        r.reflectance.p + r.transmittance.p <= 1.0 + 1e-12,
        "{what}: Rp + Tp = {}",
        r.reflectance.p + r.transmittance.p
    );
}

/// Regression test: a run of many singular, evanescent layers (q_j small and imaginary, handled
/// by the characteristic-matrix form) used to overflow its tangential fields: past ~19 layers of
/// |Im β| = 19 each, |aE + H|² overflowed in the final division and γ came out 0 (R = 0 instead
/// of 1); past ~37 layers E and H themselves overflowed and γ, τ were NaN. A gap split into 60
/// layers of the same material must equal the unsplit gap (R = 1 within 1e-12 here, since the
/// gap is a 1 mm evanescent barrier: T = e^(−2·19·60) underflows to 0).
#[test]
fn long_run_of_singular_evanescent_layers_does_not_overflow() {
    let n0 = 1.5;
    // q = 0.1i in the n = 1.2 layers: s² = 1.2² + 0.1², |q| < 0.1·|ñ| so the layers are singular.
    let s = (1.2f64 * 1.2 + 0.01).sqrt();
    let cos_theta = (1.0 - (s / n0).powi(2)).sqrt();
    let wavelength_nm = 550.0;
    // Im β = |q|·k₀d = 19 per layer.
    let d = 190.0 * wavelength_nm / (2.0 * std::f64::consts::PI);
    for count in [1usize, 10, 20, 30, 38, 60] {
        let split = sampled(n0, &vec![(1.2, 0.0, d); count], (1.5, 0.0), wavelength_nm);
        let whole = sampled(
            n0,
            &[(1.2, 0.0, d * count as f64)],
            (1.5, 0.0),
            wavelength_nm,
        );
        let a = split.evaluate(cos_theta);
        let b = whole.evaluate(cos_theta);
        assert_sane(&a, &format!("{count} layers"));
        for (x, y) in [
            (a.reflectance.s, b.reflectance.s),
            (a.reflectance.p, b.reflectance.p),
            (a.transmittance.s, b.transmittance.s),
            (a.transmittance.p, b.transmittance.p),
        ] {
            assert!(
                (x - y).abs() <= 1e-12,
                "{count} layers: split {x} vs whole {y}"
            );
        }
        assert!(
            (a.r() - 1.0).abs() <= 1e-12,
            "{count} layers: R = {}",
            a.r()
        );
        let amp = split.amplitudes(cos_theta);
        for z in [amp.gamma.s, amp.gamma.p, amp.tau.s, amp.tau.p] {
            assert!(
                z.re.is_finite() && z.im.is_finite(),
                "{count} layers: amplitude {z}"
            );
        }
    }
}

/// Regression test: near grazing incidence the normal wave number of a medium with ñ ≈ n₀ used to
/// be computed from s = n₀ sin θ₀ as √((ñ − s)(ñ + s)); the rounding of s (δs ≈ ε) then made
/// ñ − s, and so q, inaccurate: for air onto ñ = 1 + 7e-11i at cos θ₀ = 2.18e-7, R was 3e-8 off.
/// Now q is computed from q₀ = n₀ cos θ₀. The closed form is the bare-interface Fresnel formula
/// with q_B = √(ñ² − n₀² sin²θ₀) = √((ñ − n₀)(ñ + n₀) + q₀²) (no cancellation for ñ ≈ n₀);
/// an independent 60-digit evaluation (mpmath, characteristic matrix) gives R_s =
/// 0.949195627179241 and R_p = 0.949195627172310, which this formula reproduces.
/// A 25 µm layer of the ambient's index on top must change neither R nor T.
/// Tolerance 1e-12.
#[test]
fn near_grazing_on_a_nearly_index_matched_substrate() {
    let n0 = 1.0;
    let substrate = multifilm::Complex64::new(1.0, 7.000993868806184e-11);
    let cos_theta = 2.1812191343265064e-7;
    let q0 = n0 * cos_theta;
    let q_b = ((substrate - n0) * (substrate + n0) + q0 * q0).sqrt();
    let q_b = if q_b.im < 0.0 { -q_b } else { q_b };
    let rs = (q0 - q_b) / (q0 + q_b);
    let n2 = substrate * substrate;
    let rp = (n2 * q0 - n0 * n0 * q_b) / (n2 * q0 + n0 * n0 * q_b);
    assert!(
        (rs.norm_sqr() - 0.949195627179241).abs() < 1e-14,
        "closed form R_s {}",
        rs.norm_sqr()
    );
    assert!(
        (rp.norm_sqr() - 0.949195627172310).abs() < 1e-14,
        "closed form R_p {}",
        rp.norm_sqr()
    );
    for layers in [vec![], vec![(1.0, 0.0, 25131.842981372964)]] {
        let r = sampled(n0, &layers, (substrate.re, substrate.im), 200.0).evaluate(cos_theta);
        let what = format!("{} layers", layers.len());
        assert!(
            (r.reflectance.s - rs.norm_sqr()).abs() <= 1e-12,
            "{what}: Rs {} vs {}",
            r.reflectance.s,
            rs.norm_sqr()
        );
        assert!(
            (r.reflectance.p - rp.norm_sqr()).abs() <= 1e-12,
            "{what}: Rp {} vs {}",
            r.reflectance.p,
            rp.norm_sqr()
        );
        assert!(
            (r.reflectance.s + r.transmittance.s - 1.0).abs() <= 1e-12,
            "{what}: Rs + Ts = {}",
            r.reflectance.s + r.transmittance.s
        );
        assert!(
            (r.reflectance.p + r.transmittance.p - 1.0).abs() <= 1e-12,
            "{what}: Rp + Tp = {}",
            r.reflectance.p + r.transmittance.p
        );
    }
}
