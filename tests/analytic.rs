//! Analytic cases: every expected value comes from a textbook closed form, coded here from the
//! formula (angle form of the Fresnel equations, complex Snell's law) and not from the crate's
//! own routines. Each test names its source and its tolerance.
//!
//! Sources:
//! - [BW] M. Born, E. Wolf, *Principles of Optics*, 7th ed., Cambridge 1999: §1.5.2 (Fresnel
//!   formulae, Eqs. 20–21 and the energy ratios that follow), §1.5.3 (Brewster's angle), §1.5.4
//!   (total internal reflection and its phase jumps), §1.6.4 (a homogeneous film: the Airy
//!   formulae for r and t), §14.2 (normal reflectivity of an absorbing medium).
//! - [M] H. A. Macleod, *Thin-Film Optical Filters*, 4th ed., CRC 2010, Ch. 2–4 (quarter- and
//!   half-wave layers, the single-layer anti-reflection coating).
//! - [H] H. Hirayama et al., Eurographics 2000, Appendix A (the three-media γ, τ, and Eq. 22).
//!
//! Conventions are the crate's: ñ = n + ik, e^{−iωt}, Born & Wolf signs for p.

use std::f64::consts::PI;

use multifilm::{Complex64, Layer, Material, SampledStack, Stack, cos_from_degrees, fresnel};

type C = Complex64;

fn cx(re: f64, im: f64) -> C {
    C::new(re, im)
}

fn constant(n: C) -> Material {
    Material::from_index(n).expect("valid constant index")
}

/// A stack of constant media `ambient | layers (index, thickness_nm) | substrate` at one wavelength.
fn sampled(n0: f64, layers: &[(C, f64)], substrate: C, wavelength_nm: f64) -> SampledStack {
    let layers = layers
        .iter()
        .map(|&(n, d)| Layer::new(constant(n), d))
        .collect();
    Stack::with_ambient_index(n0, layers, constant(substrate))
        .expect("valid stack")
        .sample(wavelength_nm)
        .expect("constant media sample at any wavelength")
}

/// ñ cos θ in a medium of index ñ by Snell's law ñ sin θ = s: √(ñ² − s²) = √((ñ − s)(ñ + s))
/// (factored, else ñ² − s² cancels near grazing) with num-complex's principal root, moved to the
/// decaying/forward branch Im ≥ 0 [BW §1.5.4, §14.2].
fn n_cos(n: C, s: f64) -> C {
    let w = ((n - s) * (n + s)).sqrt();
    if w.im < 0.0 { -w } else { w }
}

/// Fresnel amplitude coefficients in the angle form of [BW] §1.5.2 Eqs. 20–21, with complex
/// cos θ: (r_s, r_p, t_s, t_p) from medium 1 into medium 2, given ñ₁cos θ₁ and ñ₂cos θ₂.
///   r⊥ = (n₁cosθ₁ − n₂cosθ₂)/(n₁cosθ₁ + n₂cosθ₂),  t⊥ = 2n₁cosθ₁/(n₁cosθ₁ + n₂cosθ₂),
///   r∥ = (n₂cosθ₁ − n₁cosθ₂)/(n₂cosθ₁ + n₁cosθ₂),  t∥ = 2n₁cosθ₁/(n₂cosθ₁ + n₁cosθ₂).
fn bw_fresnel(n1: C, n1_cos: C, n2: C, n2_cos: C) -> (C, C, C, C) {
    let c1 = n1_cos / n1;
    let c2 = n2_cos / n2;
    let ds = n1 * c1 + n2 * c2;
    let dp = n2 * c1 + n1 * c2;
    (
        (n1 * c1 - n2 * c2) / ds,
        (n2 * c1 - n1 * c2) / dp,
        2.0 * n1 * c1 / ds,
        2.0 * n1 * c1 / dp,
    )
}

/// The single-film Airy formulae [BW §1.6.4], [H App. A]:
///   r = (r₀₁ + r₁₂ e^{2iβ})/(1 + r₀₁r₁₂ e^{2iβ}),  t = t₀₁t₁₂ e^{iβ}/(1 + r₀₁r₁₂ e^{2iβ}),
///   β = 2π ñ₁ d cos θ₁ / λ.
/// Returns ((r_s, r_p), (t_s, t_p)).
fn airy(n0: f64, n1: C, d_nm: f64, n2: C, cos_theta: f64, wavelength_nm: f64) -> ((C, C), (C, C)) {
    let s = n0 * (1.0 - cos_theta * cos_theta).sqrt();
    let n0c = cx(n0, 0.0);
    let q0 = cx(n0 * cos_theta, 0.0);
    let (q1, q2) = (n_cos(n1, s), n_cos(n2, s));
    let (r01s, r01p, t01s, t01p) = bw_fresnel(n0c, q0, n1, q1);
    let (r12s, r12p, t12s, t12p) = bw_fresnel(n1, q1, n2, q2);
    let beta = 2.0 * PI * q1 * d_nm / wavelength_nm;
    let e1 = (C::i() * beta).exp();
    let e2 = e1 * e1;
    let r = |a: C, b: C| (a + b * e2) / (1.0 + a * b * e2);
    let t = |ra: C, rb: C, ta: C, tb: C| ta * tb * e1 / (1.0 + ra * rb * e2);
    (
        (r(r01s, r12s), r(r01p, r12p)),
        (t(r01s, r12s, t01s, t12s), t(r01p, r12p, t01p, t12p)),
    )
}

/// The transmittance factor n₂cosθ₂/(n₀cosθ₀) of [BW §1.5.2] for a transparent substrate.
fn bw_transmittance_factor(n0: f64, n2: f64, cos_theta: f64) -> f64 {
    let s = n0 * (1.0 - cos_theta * cos_theta).sqrt();
    n_cos(cx(n2, 0.0), s).re / (n0 * cos_theta)
}

fn close(a: C, b: C, tol: f64, what: &str) {
    assert!(
        (a - b).norm() <= tol,
        "{what}: {a} vs {b} (|diff| = {:e} > {tol:e})",
        (a - b).norm()
    );
}

fn close_f(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol,
        "{what}: {a} vs {b} (|diff| = {:e} > {tol:e})",
        (a - b).abs()
    );
}

/// Bare interface at normal incidence: r = (n₁ − ñ₂)/(n₁ + ñ₂), R = |r|², which for a metal is
/// ((n₁ − n)² + k²)/((n₁ + n)² + k²) [BW §1.5.3 Eq. 37, §14.2]; for a transparent substrate
/// T = 4n₁n₂/(n₁ + n₂)² [BW §1.5.3]; and always R + T = 1 (the flux into a bare substrate).
/// r_p = −r_s at normal incidence (Born & Wolf signs). Tolerance 1e-15 (R ~ 0.04–0.98).
#[test]
fn bare_interface_at_normal_incidence() {
    let cases: [(f64, C); 6] = [
        (1.0, cx(1.5, 0.0)),
        (1.0, cx(2.4, 0.0)),
        (1.33, cx(1.0, 0.0)),
        (1.5, cx(1.5, 0.0)),
        (1.0, cx(0.05, 3.3)),
        (1.0, cx(1.0, 6.9)),
    ];
    for (n1, n2) in cases {
        let what = format!("{n1} | {n2}");
        let expected_r = (n1 - n2) / (n1 + n2);
        let expected_rr =
            ((n1 - n2.re).powi(2) + n2.im.powi(2)) / ((n1 + n2.re).powi(2) + n2.im.powi(2));
        let stack = sampled(n1, &[], n2, 550.0);
        let amp = stack.amplitudes(1.0);
        close(amp.gamma.s, expected_r, 1e-15, &format!("{what} gamma_s"));
        close(amp.gamma.p, -expected_r, 1e-15, &format!("{what} gamma_p"));
        let r = stack.evaluate(1.0);
        close_f(r.reflectance.s, expected_rr, 1e-15, &format!("{what} Rs"));
        close_f(r.reflectance.p, expected_rr, 1e-15, &format!("{what} Rp"));
        close_f(r.r(), expected_rr, 1e-15, &format!("{what} R"));
        close_f(
            r.r() + r.t_into_substrate(),
            1.0,
            1e-15,
            &format!("{what} R + T"),
        );
        if n2.im == 0.0 {
            let expected_t = 4.0 * n1 * n2.re / (n1 + n2.re).powi(2);
            close_f(r.transmittance.s, expected_t, 1e-15, &format!("{what} Ts"));
            close_f(r.transmittance.p, expected_t, 1e-15, &format!("{what} Tp"));
            assert_eq!(
                r.kt(),
                r.t_into_substrate(),
                "{what}: k_t is T for a transparent substrate"
            );
        } else {
            assert_eq!(
                r.kt(),
                0.0,
                "{what}: the paper's k_t is 0 on an absorbing substrate"
            );
        }
        // The same from the single-interface Fresnel routine.
        let f = fresnel::interface(n1, n2, 1.0);
        close(f.r.s, expected_r, 1e-15, &format!("{what} fresnel r_s"));
        close(f.r.p, -f.r.s, 1e-15, &format!("{what} fresnel r_p = -r_s"));
        close(
            f.t.s,
            2.0 * n1 / (n1 + n2),
            1e-15,
            &format!("{what} fresnel t_s"),
        );
        close(
            f.t.p,
            f.t.s,
            1e-15,
            &format!("{what} fresnel t_p = t_s at normal incidence"),
        );
    }
}

/// The crate's Fresnel coefficients (written with q = ñ cos θ) equal the angle form of [BW]
/// §1.5.2 Eqs. 20–21 at oblique incidence, for dielectrics, metals and TIR. Tolerance 1e-14.
#[test]
fn fresnel_coefficients_match_born_and_wolf_angle_form() {
    let media: [(f64, C); 5] = [
        (1.0, cx(1.5, 0.0)),
        (1.0, cx(0.05, 3.3)),
        (1.0, cx(2.0, 0.5)),
        (1.5, cx(1.0, 0.0)),
        (1.33, cx(0.2, 3.4)),
    ];
    for (n1, n2) in media {
        for angle in [0.0, 10.0, 30.0, 45.0, 60.0, 75.0, 85.0, 89.0] {
            let cos_theta = cos_from_degrees(angle);
            let s = n1 * (1.0 - cos_theta * cos_theta).sqrt();
            let q1 = cx(n1 * cos_theta, 0.0);
            let (rs, rp, ts, tp) = bw_fresnel(cx(n1, 0.0), q1, n2, n_cos(n2, s));
            let f = fresnel::interface(n1, n2, cos_theta);
            let what = format!("{n1} | {n2} at {angle}°");
            close(f.r.s, rs, 1e-14, &format!("{what} r_s"));
            close(f.r.p, rp, 1e-14, &format!("{what} r_p"));
            close(f.t.s, ts, 1e-14, &format!("{what} t_s"));
            close(f.t.p, tp, 1e-14, &format!("{what} t_p"));
        }
    }
}

/// [H] Eq. 22, r² + (q_j/q_{j−1})·t² = 1, for both polarizations and complex indices on both
/// sides. It follows from the Fresnel formulae: for s, (q₁−q₂)² + 4q₁q₂ = (q₁+q₂)²; for p,
/// (ñ₂²q₁ − ñ₁²q₂)² + 4ñ₁²ñ₂²q₁q₂ = (ñ₂²q₁ + ñ₁²q₂)². Tolerance 1e-13 (all terms O(1) here).
#[test]
fn eq22_identity_for_fixed_complex_media() {
    let pairs: [(C, C); 5] = [
        (cx(1.0, 0.0), cx(1.5, 0.0)),
        (cx(1.4, 0.0), cx(0.05, 3.3)),
        (cx(2.0, 0.5), cx(1.38, 0.0)),
        (cx(0.2, 3.4), cx(4.0, 0.05)),
        (cx(1.5, 1e-3), cx(1.0, 0.0)),
    ];
    for (n1, n2) in pairs {
        for s in [0.0, 0.3, 0.7, 0.99, 1.2, 1.45] {
            let q1 = fresnel::normal_wavenumber(n1, s);
            let q2 = fresnel::normal_wavenumber(n2, s);
            let f = fresnel::coefficients(n1, q1, n2, q2);
            let what = format!("{n1} | {n2}, s = {s}");
            let one = cx(1.0, 0.0);
            close(
                f.r.s * f.r.s + q2 / q1 * f.t.s * f.t.s,
                one,
                1e-13,
                &format!("{what}, s pol"),
            );
            close(
                f.r.p * f.r.p + q2 / q1 * f.t.p * f.t.p,
                one,
                1e-13,
                &format!("{what}, p pol"),
            );
            // The branch: q² = ñ² − s², Im q ≥ 0.
            close(q1 * q1, n1 * n1 - s * s, 1e-14, &format!("{what}, q1²"));
            assert!(q1.im >= 0.0 && q2.im >= 0.0, "{what}: branch Im q >= 0");
        }
    }
}

/// Brewster's angle tan θ_B = n₂/n₁ [BW §1.5.3]: r_p = 0, so T_p = 1, and there
/// r_s = (n₁² − n₂²)/(n₁² + n₂²) (θ_B + θ_t = 90°). r_p changes sign across θ_B (positive below
/// for n₂ > n₁, since r_p = −r_s at normal incidence). Tolerance 1e-15 on r, 1e-14 on T.
#[test]
fn brewster_angle() {
    for (n1, n2) in [
        (1.0_f64, 1.5_f64),
        (1.0, 1.33),
        (1.0, 4.0),
        (1.5, 1.0),
        (1.33, 2.4),
    ] {
        let what = format!("{n1} | {n2}");
        let cos_b = n1 / (n1 * n1 + n2 * n2).sqrt();
        let stack = sampled(n1, &[], cx(n2, 0.0), 550.0);
        let amp = stack.amplitudes(cos_b);
        assert!(
            amp.gamma.p.norm() <= 1e-15,
            "{what}: |r_p| = {:e} at Brewster",
            amp.gamma.p.norm()
        );
        let rs = (n1 * n1 - n2 * n2) / (n1 * n1 + n2 * n2);
        close(
            amp.gamma.s,
            cx(rs, 0.0),
            1e-15,
            &format!("{what} r_s at Brewster"),
        );
        let r = stack.evaluate(cos_b);
        close_f(
            r.transmittance.p,
            1.0,
            1e-14,
            &format!("{what} Tp at Brewster"),
        );
        close_f(
            r.reflectance.s,
            rs * rs,
            1e-15,
            &format!("{what} Rs at Brewster"),
        );
        let f = fresnel::interface(n1, cx(n2, 0.0), cos_b);
        assert!(
            f.r.p.norm() <= 1e-15,
            "{what}: fresnel |r_p| = {:e}",
            f.r.p.norm()
        );
        // Sign change across θ_B.
        let theta_b = cos_b.acos();
        let below = stack.amplitudes((theta_b - 0.01).cos()).gamma.p.re;
        let above = stack.amplitudes((theta_b + 0.01).cos()).gamma.p.re;
        let sign = (n2 - n1).signum();
        assert!(
            below * sign > 0.0 && above * sign < 0.0,
            "{what}: r_p {below} below, {above} above"
        );
    }
}

/// Total internal reflection, n₁ = 1.5 onto n₂ = 1.0, beyond θ_c = asin(1/1.5) ≈ 41.8°:
/// |r_s| = |r_p| = 1 and T = 0 [BW §1.5.4]. The phase jumps: with n = n₂/n₁,
/// tan(δ_s/2) = √(sin²θ − n²)/cos θ and tan(δ_p/2) = √(sin²θ − n²)/(n² cos θ) in magnitude
/// [BW §1.5.4 Eq. 60]; their sign is fixed by the decaying branch q₂ = +iκ (e^{−iωt}):
/// r_s = (q₁ − iκ)/(q₁ + iκ) has phase −δ_s. A wrong (growing) branch flips the sign.
/// Tolerance 1e-15 on |r|, 1e-14 on the phase.
#[test]
fn total_internal_reflection() {
    let (n1, n2) = (1.5, 1.0);
    let n = n2 / n1;
    for angle in [42.0, 45.0, 50.0, 60.0, 70.0, 80.0, 89.0, 89.99] {
        let cos_theta = cos_from_degrees(angle);
        let sin2 = 1.0 - cos_theta * cos_theta;
        let what = format!("TIR at {angle}°");
        let stack = sampled(n1, &[], cx(n2, 0.0), 550.0);
        let amp = stack.amplitudes(cos_theta);
        close_f(amp.gamma.s.norm(), 1.0, 1e-15, &format!("{what} |r_s|"));
        close_f(amp.gamma.p.norm(), 1.0, 1e-15, &format!("{what} |r_p|"));
        let r = stack.evaluate(cos_theta);
        assert_eq!(r.transmittance.s, 0.0, "{what}: Ts");
        assert_eq!(r.transmittance.p, 0.0, "{what}: Tp");
        let root = (sin2 - n * n).sqrt();
        let delta_s = 2.0 * (root / cos_theta).atan();
        let delta_p = 2.0 * (root / (n * n * cos_theta)).atan();
        close_f(
            amp.gamma.s.arg(),
            -delta_s,
            1e-14,
            &format!("{what} phase of r_s"),
        );
        close_f(
            amp.gamma.p.arg(),
            -delta_p,
            1e-14,
            &format!("{what} phase of r_p"),
        );
    }
    // Through a propagating lossless film the reflection stays total (flux conservation with no
    // transmitted flux): 1.5 | 2.0, 100 nm | 1.0 at 60°. Tolerance 1e-14.
    let stack = sampled(n1, &[(cx(2.0, 0.0), 100.0)], cx(n2, 0.0), 550.0);
    let r = stack.evaluate(cos_from_degrees(60.0));
    close_f(r.reflectance.s, 1.0, 1e-14, "TIR under a film, Rs");
    close_f(r.reflectance.p, 1.0, 1e-14, "TIR under a film, Rp");
    assert_eq!(r.t_into_substrate(), 0.0, "TIR under a film, T");
}

/// Quarter-wave anti-reflection coating [M Ch. 3; BW §1.6.4]: a layer of optical thickness λ/4
/// between n₀ and n₂ gives, at normal incidence and the design wavelength,
/// R = ((n₀n₂ − n₁²)/(n₀n₂ + n₁²))², which is 0 for n₁ = √(n₀n₂).
/// Tolerance: R ≤ 1e-28 for the ideal coat (|γ| is a rounding error), 1e-15 otherwise.
#[test]
fn quarter_wave_anti_reflection_coating() {
    for (n0, n2) in [(1.0_f64, 1.52_f64), (1.33, 2.0), (1.0, 4.0)] {
        for wavelength_nm in [400.0, 550.0, 700.0] {
            let n1 = (n0 * n2).sqrt();
            let stack = sampled(
                n0,
                &[(cx(n1, 0.0), wavelength_nm / (4.0 * n1))],
                cx(n2, 0.0),
                wavelength_nm,
            );
            let r = stack.evaluate(1.0);
            let what = format!("{n0} | {n1} λ/4 | {n2} at {wavelength_nm} nm");
            assert!(
                r.reflectance.s <= 1e-28 && r.reflectance.p <= 1e-28,
                "{what}: R = {:?}",
                r.reflectance
            );
            close_f(r.t_into_substrate(), 1.0, 1e-15, &format!("{what} T"));
        }
    }
    // MgF₂-like (1.38) on glass (1.52): the residual reflectance of [M Ch. 3].
    let (n0, n1, n2) = (1.0_f64, 1.38_f64, 1.52_f64);
    let expected = ((n0 * n2 - n1 * n1) / (n0 * n2 + n1 * n1)).powi(2);
    let stack = sampled(n0, &[(cx(n1, 0.0), 550.0 / (4.0 * n1))], cx(n2, 0.0), 550.0);
    close_f(
        stack.evaluate(1.0).r(),
        expected,
        1e-15,
        "MgF2 quarter wave on glass",
    );
}

/// A half-wave layer (optical thickness mλ/2) is absent at normal incidence [M Ch. 2]: e^{2iβ} = 1,
/// and (r₀₁ + r₁₂)/(1 + r₀₁r₁₂) = r₀₂. γ equals the bare substrate's, also on a metal.
/// Tolerance 1e-14 on γ (the phase 2β = 2πm is exact only to rounding), 1e-14 on R and T.
#[test]
fn half_wave_layer_is_absent_at_normal_incidence() {
    for substrate in [cx(1.52, 0.0), cx(0.2, 3.4), cx(4.0, 0.05)] {
        let bare = sampled(1.0, &[], substrate, 550.0);
        let bare_amp = bare.amplitudes(1.0);
        let bare_r = bare.evaluate(1.0);
        for n1 in [1.38, 2.35, 4.0] {
            for m in [1.0, 3.0] {
                let d = m * 550.0 / (2.0 * n1);
                let stack = sampled(1.0, &[(cx(n1, 0.0), d)], substrate, 550.0);
                let what = format!("{n1} × {m} λ/2 on {substrate}");
                let amp = stack.amplitudes(1.0);
                close(
                    amp.gamma.s,
                    bare_amp.gamma.s,
                    1e-14,
                    &format!("{what} gamma_s"),
                );
                close(
                    amp.gamma.p,
                    bare_amp.gamma.p,
                    1e-14,
                    &format!("{what} gamma_p"),
                );
                let r = stack.evaluate(1.0);
                close_f(r.r(), bare_r.r(), 1e-14, &format!("{what} R"));
                close_f(
                    r.t_into_substrate(),
                    bare_r.t_into_substrate(),
                    1e-14,
                    &format!("{what} T"),
                );
            }
        }
    }
}

/// The single-film Airy formulae [BW §1.6.4], [H App. A] for γ and τ, both polarizations, at
/// oblique incidence, for a dielectric, an absorbing and a metallic film, a metal substrate and
/// an evanescent film (frustrated TIR). R = |r|² and, for a transparent substrate,
/// T = n₂cosθ₂/(n₀cosθ₀)·|t|² [BW §1.5.2]. Tolerance 1e-13 on amplitudes, R and T.
#[test]
fn single_film_airy_formula() {
    // (n0, film, d_nm, substrate)
    let cases: [(f64, C, f64, C); 7] = [
        (1.0, cx(1.38, 0.0), 100.0, cx(1.52, 0.0)),
        (1.0, cx(2.0, 0.5), 80.0, cx(1.5, 0.0)),
        (1.0, cx(0.05, 3.3), 30.0, cx(1.5, 0.0)),
        (1.0, cx(1.4, 0.0), 1000.0, cx(1.0, 6.9)),
        (1.33, cx(3.5, 0.01), 250.0, cx(0.2, 3.4)),
        (1.5, cx(1.0, 0.0), 300.0, cx(1.5, 0.0)),
        (1.5, cx(1.2, 0.0), 120.0, cx(1.7, 0.0)),
    ];
    for (n0, film, d, sub) in cases {
        for wavelength_nm in [450.0, 633.0] {
            let stack = sampled(n0, &[(film, d)], sub, wavelength_nm);
            for angle in [0.0, 20.0, 45.0, 60.0, 70.0, 85.0, 89.5] {
                let what = format!("{n0} | {film}, {d} nm | {sub} at {angle}°, {wavelength_nm} nm");
                let cos_theta = cos_from_degrees(angle);
                let ((rs, rp), (ts, tp)) = airy(n0, film, d, sub, cos_theta, wavelength_nm);
                let amp = stack.amplitudes(cos_theta);
                close(amp.gamma.s, rs, 1e-13, &format!("{what} gamma_s"));
                close(amp.gamma.p, rp, 1e-13, &format!("{what} gamma_p"));
                close(amp.tau.s, ts, 1e-13, &format!("{what} tau_s"));
                close(amp.tau.p, tp, 1e-13, &format!("{what} tau_p"));
                let r = stack.evaluate(cos_theta);
                close_f(r.reflectance.s, rs.norm_sqr(), 1e-13, &format!("{what} Rs"));
                close_f(r.reflectance.p, rp.norm_sqr(), 1e-13, &format!("{what} Rp"));
                if sub.im == 0.0 {
                    let f = bw_transmittance_factor(n0, sub.re, cos_theta);
                    close_f(
                        r.transmittance.s,
                        f * ts.norm_sqr(),
                        1e-13,
                        &format!("{what} Ts"),
                    );
                    close_f(
                        r.transmittance.p,
                        f * tp.norm_sqr(),
                        1e-13,
                        &format!("{what} Tp"),
                    );
                }
            }
        }
    }
}

/// Frustrated total internal reflection across a low-index gap, n₀ | n₁, d | n₀ with s > n₁: the
/// Airy formula with q₁ = iκ (κ = √(s² − n₁²)) reduces to the rectangular-barrier transmission
///   T = [1 + ((a₀² + b²)/(2a₀b))² sinh²(κ k₀ d)]⁻¹,
/// with a₀ = q₀, b = κ for s and a₀ = q₀/n₀², b = κ/n₁² for p (the p matching conditions carry
/// 1/ñ²), k₀ = 2π/λ; see e.g. S. Zhu et al., Am. J. Phys. 54, 601 (1986). R = 1 − T (lossless).
/// Tolerance: relative 1e-12 on T.
#[test]
fn frustrated_total_internal_reflection_closed_form() {
    let (n0, n1) = (1.5, 1.0);
    let wavelength_nm = 550.0;
    for angle in [45.0, 60.0, 75.0] {
        let cos_theta = cos_from_degrees(angle);
        let s = n0 * (1.0 - cos_theta * cos_theta).sqrt();
        let q0 = n0 * cos_theta;
        let kappa = (s * s - n1 * n1).sqrt();
        for d in [10.0, 50.0, 200.0, 500.0, 1000.0] {
            let stack = sampled(n0, &[(cx(n1, 0.0), d)], cx(n0, 0.0), wavelength_nm);
            let r = stack.evaluate(cos_theta);
            let sh = (kappa * 2.0 * PI * d / wavelength_nm).sinh();
            let barrier =
                |a: f64, b: f64| 1.0 / (1.0 + ((a * a + b * b) / (2.0 * a * b)).powi(2) * sh * sh);
            let ts = barrier(q0, kappa);
            let tp = barrier(q0 / (n0 * n0), kappa / (n1 * n1));
            let what = format!("FTIR {d} nm at {angle}°");
            close_f(r.transmittance.s, ts, 1e-12 * ts, &format!("{what} Ts"));
            close_f(r.transmittance.p, tp, 1e-12 * tp, &format!("{what} Tp"));
            close_f(r.reflectance.s, 1.0 - ts, 1e-14, &format!("{what} Rs"));
            close_f(r.reflectance.p, 1.0 - tp, 1e-14, &format!("{what} Rp"));
        }
    }
}

/// Flux continuity at a bare interface onto an absorbing substrate, at oblique incidence: the
/// tangential E and H are continuous, so the normal Poynting flux is too, and with no layers to
/// absorb anything R + T = 1 for each polarization [BW §1.5.2, §14.2]. This checks the p
/// transmittance factor Re(q_B ñ_B*/ñ_B)/q₀, which differs from the s factor Re(q_B)/q₀ only for
/// complex ñ_B away from normal incidence (at 60° onto 0.05 + 3.3i the p factor is 1.138 times the
/// s factor; with the s factor for p this test fails). Tolerance 1e-14.
#[test]
fn bare_interface_conserves_flux_onto_metals_at_oblique_incidence() {
    for substrate in [cx(0.05, 3.3), cx(1.0, 6.9), cx(2.0, 0.5), cx(0.2, 3.4)] {
        for n0 in [1.0, 1.5] {
            let stack = sampled(n0, &[], substrate, 550.0);
            for angle in [10.0, 30.0, 45.0, 60.0, 75.0, 85.0] {
                let r = stack.evaluate(cos_from_degrees(angle));
                let what = format!("{n0} | {substrate} at {angle}°");
                close_f(
                    r.reflectance.s + r.transmittance.s,
                    1.0,
                    1e-14,
                    &format!("{what}: Rs + Ts"),
                );
                close_f(
                    r.reflectance.p + r.transmittance.p,
                    1.0,
                    1e-14,
                    &format!("{what}: Rp + Tp"),
                );
            }
        }
    }
}
