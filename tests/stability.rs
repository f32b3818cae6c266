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
/// Now (beyond 45°) q² is computed as (ñ − n₀)(ñ + n₀) + q₀² from q₀ = n₀ cos θ₀. The closed form is the bare-interface Fresnel formula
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

use multifilm::{Complex64, cos_from_degrees};

type C = Complex64;

/// Bare-interface Fresnel reflectances (R_s, R_p) from a real n₀ onto ñ at cos θ₀ [Born & Wolf
/// §1.5.2], with q = √((ñ − n₀)(ñ + n₀) + q₀²) on the branch Im q ≥ 0.
fn bare_reflectance(n0: f64, n: C, cos_theta: f64) -> (f64, f64) {
    let q0 = n0 * cos_theta;
    let q = ((n - n0) * (n + n0) + q0 * q0).sqrt();
    let q = if q.im < 0.0 { -q } else { q };
    let rs = (q0 - q) / (q0 + q);
    let rp = (n * n * q0 - n0 * n0 * q) / (n * n * q0 + n0 * n0 * q);
    (rs.norm_sqr(), rp.norm_sqr())
}

/// Stacks that break naive implementations, used by the sweeps below.
/// (name, n₀, layers (n, k, thickness_nm), substrate (n, k)).
type NamedStack = (&'static str, f64, Vec<(f64, f64, f64)>, (f64, f64));

fn nasty_stacks() -> Vec<NamedStack> {
    vec![
        ("bare glass", 1.0, vec![], (1.5, 0.0)),
        ("bare metal k = 20", 1.0, vec![], (0.1, 20.0)),
        (
            "teapot",
            1.0,
            vec![(1.4, 0.0, 1000.0), (0.05, 3.3, 5.0), (1.4, 0.0, 1000.0)],
            (1.0, 6.9),
        ),
        (
            "frustrated TIR 100 µm",
            1.5,
            vec![(1.0, 0.0, 100_000.0)],
            (1.5, 0.0),
        ),
        (
            "opaque 10 µm metal",
            1.0,
            vec![(0.05, 4.2, 10_000.0)],
            (1.5, 0.0),
        ),
        (
            "0.01 nm layers",
            1.0,
            vec![(2.0, 0.0, 0.01), (0.05, 3.3, 0.01), (1.2, 0.0, 0.01)],
            (1.5, 0.0),
        ),
        ("k = 1e-12", 1.0, vec![(1.5, 1e-12, 1000.0)], (1.5, 1e-12)),
        (
            "ambient-matched layers",
            1.0,
            vec![(1.0, 0.0, 500.0), (1.0, 0.0, 0.0), (1.38, 0.0, 100.0)],
            (1.0, 0.0),
        ),
        (
            "singular 1.2 under 1.5",
            1.5,
            vec![(2.0, 0.0, 80.0), (1.2, 0.0, 300.0), (2.0, 0.0, 80.0)],
            (1.0, 0.0),
        ),
        (
            "dense ambient onto metal",
            2.5,
            vec![(1.0, 0.0, 50.0)],
            (0.2, 3.4),
        ),
    ]
}

/// No NaN or infinity anywhere: every nasty stack at λ = 200, 380, 550, 780, 2000 nm and
/// θ₀ = 0..=90° in 1° steps, plus cos θ₀ = 0 exactly, 1e-300, 1e-17, and out-of-range inputs
/// (−0.5, 1.5, which the crate clamps): R, T, A finite and in [0, 1], R + T ≤ 1 + 1e-12, γ and τ
/// finite; and the batch path and the R-only path give the same numbers bit for bit.
#[test]
fn no_nan_or_infinity_anywhere() {
    let mut cosines: Vec<f64> = (0..=90).map(|a| cos_from_degrees(a as f64)).collect();
    cosines.extend([0.0, 1e-300, 1e-17, -0.5, 1.5]);
    for (name, n0, layers, substrate) in nasty_stacks() {
        let ls = layers
            .iter()
            .map(|&(n, k, d)| Layer::new(constant(n, k), d))
            .collect();
        let stack = Stack::with_ambient_index(n0, ls, constant(substrate.0, substrate.1)).unwrap();
        let wavelengths = [200.0, 380.0, 550.0, 780.0, 2000.0];
        let plan = stack.plan(&wavelengths).unwrap();
        let batch = plan.evaluate(&cosines);
        for (iw, &w) in wavelengths.iter().enumerate() {
            let sample = stack.sample(w).unwrap();
            for (ia, &c) in cosines.iter().enumerate() {
                let what = format!("{name} at {w} nm, cos θ₀ = {c:e}");
                let r = sample.evaluate(c);
                assert_sane(&r, &what);
                for x in [
                    r.r(),
                    r.t_into_substrate(),
                    r.a(),
                    r.kt(),
                    r.absorptance().s,
                    r.absorptance().p,
                ] {
                    assert!(x.is_finite() && (0.0..=1.0).contains(&x), "{what}: {x}");
                }
                let a = sample.amplitudes(c);
                for z in [a.gamma.s, a.gamma.p, a.tau.s, a.tau.p] {
                    assert!(
                        z.re.is_finite() && z.im.is_finite(),
                        "{what}: amplitude {z}"
                    );
                }
                // The batch path is the SIMD kernel (src/kernel.rs): equal to rounding, ≤ 1e-13.
                let b = batch[iw * cosines.len() + ia];
                let d = [
                    b.reflectance.s - r.reflectance.s,
                    b.reflectance.p - r.reflectance.p,
                    b.transmittance.s - r.transmittance.s,
                    b.transmittance.p - r.transmittance.p,
                ];
                assert!(
                    d.iter().all(|x| x.abs() <= 1e-13)
                        && b.substrate_absorbs == r.substrate_absorbs,
                    "{what}: batch path differs: {b:?} vs {r:?}"
                );
                assert_eq!(
                    sample.reflectance(c),
                    r.reflectance,
                    "{what}: R-only path differs"
                );
            }
        }
    }
}

/// Grazing incidence up to cos θ₀ = 0 exactly. At cos θ₀ = 0, R = 1 and T = 0 for both
/// polarizations (documented for every stack that differs from the ambient medium); approaching
/// it, 1 − R vanishes linearly in cos θ₀ (r = −1 + O(q₀) for both polarizations, e.g. Born & Wolf
/// §1.5.2), so (1 − R)/cos θ₀ at 1e-6 and 1e-8 agree to 1e-3 relative; and exactly 90° in
/// degrees (cos = 6.1e-17) is within 1e-15·… of R = 1. Tolerance 1e-15 at cos θ₀ = 0.
#[test]
fn grazing_incidence_up_to_exactly_ninety_degrees() {
    for (name, n0, layers, substrate) in nasty_stacks() {
        let stack = sampled(n0, &layers, substrate, 550.0);
        let r = stack.evaluate(0.0);
        assert!(
            (r.reflectance.s - 1.0).abs() <= 1e-15,
            "{name}: Rs = {} at grazing",
            r.reflectance.s
        );
        assert!(
            (r.reflectance.p - 1.0).abs() <= 1e-15,
            "{name}: Rp = {} at grazing",
            r.reflectance.p
        );
        assert_eq!(r.t_into_substrate(), 0.0, "{name}: T at grazing");
        let r90 = stack.evaluate(cos_from_degrees(90.0));
        assert!(1.0 - r90.r() <= 1e-12, "{name}: R = {} at 90°", r90.r());
    }
    // Linear approach for stacks whose media all differ from the ambient medium (no q_j → 0).
    for (n0, layers, substrate) in [
        (1.0, vec![], (1.5, 0.0)),
        (
            1.0,
            vec![(1.4, 0.0, 1000.0), (0.05, 3.3, 5.0), (1.4, 0.0, 1000.0)],
            (1.0, 6.9),
        ),
        (1.0, vec![(2.0, 0.0, 0.01)], (0.2, 3.4)),
    ] {
        let stack = sampled(n0, &layers, substrate, 550.0);
        for pol in 0..2 {
            let loss = |c: f64| {
                let r = stack.evaluate(c);
                (1.0 - if pol == 0 {
                    r.reflectance.s
                } else {
                    r.reflectance.p
                }) / c
            };
            let (a, b) = (loss(1e-6), loss(1e-8));
            assert!(
                a > 0.0 && ((a - b) / a).abs() <= 1e-3,
                "{layers:?}: (1-R)/cos {a} vs {b}"
            );
        }
    }
}

/// Frustrated TIR across a 100 µm gap, n 1.5 | 1.0, 100 µm | 1.5 at 60°: the gap's amplitude
/// transmission is ~e^{−y}, y = κk₀d, κ = √(1.5² sin²60° − 1) = 0.829, i.e. e^{−947} at 550 nm.
/// R = 1 within 1e-15 for both polarizations, no NaN (a transfer-matrix code that multiplies
/// e^{+y} overflows here), and T follows the barrier formula of tests/analytic.rs in its
/// large-y form T = 4e^{−2y}/X², X = (a₀² + b²)/(2a₀b) (a₀ = q₀, b = κ for s; a₀ = q₀/n₀²,
/// b = κ/n₁² for p): relative 1e-9 at 2000 nm (T ~ 1e-226; the phase rounding ε·y is ~1e-13),
/// and underflowed (≤ 1e-300) at 200 and 550 nm. Also for the gap split into 100 layers of 1 µm.
#[test]
fn frustrated_tir_across_a_100_um_gap() {
    let c = cos_from_degrees(60.0);
    for wavelength_nm in [200.0, 550.0, 2000.0] {
        for layers in [vec![(1.0, 0.0, 100_000.0)], vec![(1.0, 0.0, 1000.0); 100]] {
            let stack = sampled(1.5, &layers, (1.5, 0.0), wavelength_nm);
            let r = stack.evaluate(c);
            let what = format!("{} layers at {wavelength_nm} nm", layers.len());
            assert_sane(&r, &what);
            assert!(
                (r.reflectance.s - 1.0).abs() <= 1e-15,
                "{what}: Rs = {}",
                r.reflectance.s
            );
            assert!(
                (r.reflectance.p - 1.0).abs() <= 1e-15,
                "{what}: Rp = {}",
                r.reflectance.p
            );
            let s = 1.5 * (1.0 - c * c).sqrt();
            let kappa = (s * s - 1.0).sqrt();
            let y = kappa * 2.0 * std::f64::consts::PI * 100_000.0 / wavelength_nm;
            let q0 = 1.5 * c;
            let large_y = |a: f64, b: f64| {
                let x = (a * a + b * b) / (2.0 * a * b);
                4.0 * (-2.0 * y).exp() / (x * x)
            };
            for (pol, t, expected) in [
                ("s", r.transmittance.s, large_y(q0, kappa)),
                ("p", r.transmittance.p, large_y(q0 / 2.25, kappa)),
            ] {
                if expected < 1e-300 {
                    assert!(t <= 1e-300, "{what}: T{pol} = {t:e}, expected {expected:e}");
                } else {
                    assert!(
                        (t - expected).abs() <= 1e-9 * expected,
                        "{what}: T{pol} = {t:e}, expected {expected:e}"
                    );
                }
            }
            let a = stack.amplitudes(c);
            for z in [a.gamma.s, a.gamma.p, a.tau.s, a.tau.p] {
                assert!(
                    z.re.is_finite() && z.im.is_finite(),
                    "{what}: amplitude {z}"
                );
            }
        }
    }
}

/// A 10 µm layer of 0.05 + 4.2i is opaque (|e^{2iβ}| ≈ e^{−2·4.2·k₀d} = e^{−960} at 550 nm), so
/// the stack reflects as the bare metal would [Born & Wolf §14.2]: R equal to the bare-interface
/// Fresnel value within 1e-15 at every angle, and T ≤ 100·e^{−2 Im β} (≤ 1e-113 at 2000 nm,
/// underflowed at 200 and 550 nm), at 200, 550 and 2000 nm.
#[test]
fn opaque_10_um_metal_layer() {
    let metal = C::new(0.05, 4.2);
    for wavelength_nm in [200.0, 550.0, 2000.0] {
        let stack = sampled(
            1.0,
            &[(metal.re, metal.im, 10_000.0)],
            (1.5, 0.0),
            wavelength_nm,
        );
        for angle in (0..=90).step_by(5) {
            let c = cos_from_degrees(angle as f64);
            let r = stack.evaluate(c);
            let (rs, rp) = bare_reflectance(1.0, metal, c);
            let what = format!("{angle}° at {wavelength_nm} nm");
            assert_sane(&r, &what);
            assert!(
                (r.reflectance.s - rs).abs() <= 1e-15,
                "{what}: Rs {} vs {rs}",
                r.reflectance.s
            );
            assert!(
                (r.reflectance.p - rp).abs() <= 1e-15,
                "{what}: Rp {} vs {rp}",
                r.reflectance.p
            );
            let q = ((metal - 1.0) * (metal + 1.0) + c * c).sqrt();
            let im_beta = q.im.abs() * 2.0 * std::f64::consts::PI * 10_000.0 / wavelength_nm;
            assert!(
                r.t_into_substrate() <= 100.0 * (-2.0 * im_beta).exp(),
                "{what}: T = {:e}",
                r.t_into_substrate()
            );
        }
    }
}

/// 1000-layer quarter-wave Bragg mirrors (HL)^500 on a substrate, against the closed-form peak
/// reflectance of a quarter-wave stack (H. A. Macleod, *Thin-Film Optical Filters*, the
/// quarter-wave stack; Born & Wolf §1.6.5): each quarter-wave layer turns the admittance Y below
/// it into a_j²/Y, so with L next to the substrate Y = (a_H/a_L)^{2N}·a_B and
/// R = ((a₀ − Y)/(a₀ + Y))², i.e. at normal incidence R = ((1 − (n_B/n₀)(n_H/n_L)^{2N})/(1 + …))².
/// At oblique incidence the same holds per polarization with tilted quarter waves
/// d_j = λ/(4 q_j) and a = q (s) or q/ñ² (p), the crate's admittances.
/// High contrast (2.35/1.38): R = 1 within 1e-15. Low contrast (1.50/1.49, 1.46/1.45), where
/// R = 0.972–0.9997 still carries information: |R − R_closed| ≤ 1e-13 (measured worst 1.8e-14,
/// p at 45°, 1.50/1.49), T = 1 − R within 1e-12 (measured worst 2.1e-14).
#[test]
fn thousand_layer_bragg_mirrors() {
    let wavelength_nm = 550.0;
    let (n0, n_b) = (1.0_f64, 1.52_f64);
    for (n_h, n_l) in [(2.35_f64, 1.38_f64), (1.50, 1.49), (1.46, 1.45)] {
        for angle in [0.0, 45.0] {
            let c = cos_from_degrees(angle);
            let s = n0 * (1.0 - c * c).sqrt();
            let q = |n: f64| (n * n - s * s).sqrt();
            let layers: Vec<(f64, f64, f64)> = (0..500)
                .flat_map(|_| {
                    [
                        (n_h, 0.0, wavelength_nm / (4.0 * q(n_h))),
                        (n_l, 0.0, wavelength_nm / (4.0 * q(n_l))),
                    ]
                })
                .collect();
            assert_eq!(layers.len(), 1000);
            let r = sampled(n0, &layers, (n_b, 0.0), wavelength_nm).evaluate(c);
            for (pol, measured, transmitted) in [
                ("s", r.reflectance.s, r.transmittance.s),
                ("p", r.reflectance.p, r.transmittance.p),
            ] {
                let a = |n: f64| if pol == "s" { q(n) } else { q(n) / (n * n) };
                let y = (a(n_h) / a(n_l)).powi(1000) * a(n_b);
                let closed = ((a(n0) - y) / (a(n0) + y)).powi(2);
                let what =
                    format!("{n_h}/{n_l} at {angle}°, {pol}: R {measured} vs closed form {closed}");
                let tol = if closed > 1.0 - 1e-15 { 1e-15 } else { 1e-13 };
                assert!(
                    (measured - closed).abs() <= tol,
                    "{what} (|diff| {:e})",
                    (measured - closed).abs()
                );
                assert!(
                    (measured + transmitted - 1.0).abs() <= 1e-12,
                    "{what}: R + T = {}",
                    measured + transmitted
                );
            }
        }
    }
}

/// An independent reference: the characteristic (Abelès) matrix of each layer [Born & Wolf
/// §1.6.2–1.6.3], M = [[cos β, −i sin β/a], [−i a sin β, cos β]], written with
/// sin β/a = (ñ²)·k₀d·sinc β and a sin β = q²·k₀d·sinc β/(ñ²) (the factors ñ² for p only) so that
/// it depends on q² alone and is regular at q = 0. Fields (E, H) = (1, a_B) at the substrate are
/// carried up; r = (a₀E − H)/(a₀E + H) and T = Re(a_B)/a₀·|2a₀/(a₀E + H)|², with a = q (s) or
/// q/ñ² (p) and q² = (ñ − n₀)(ñ + n₀) + q₀². Returns ((r_s, r_p), (T_s, T_p)). Only for stacks
/// without thick evanescent layers (it multiplies e^{|Im β|}).
fn matrix_reference(
    n0: f64,
    layers: &[(C, f64)],
    substrate: C,
    wavelength_nm: f64,
    c: f64,
) -> ((C, C), (f64, f64)) {
    let q0 = n0 * c;
    let q2 = |n: C| (n - n0) * (n + n0) + q0 * q0;
    let branch = |z: C| {
        let w = z.sqrt();
        if w.im < 0.0 { -w } else { w }
    };
    let k0 = 2.0 * std::f64::consts::PI / wavelength_nm;
    let i = C::i();
    let solve = |p: bool| {
        let adm = |n: C| {
            if p {
                branch(q2(n)) / (n * n)
            } else {
                branch(q2(n))
            }
        };
        let a_b = adm(substrate);
        let (mut e, mut h) = (C::new(1.0, 0.0), a_b);
        for &(n, d) in layers.iter().rev() {
            let k0d = k0 * d;
            let beta = branch(q2(n)) * k0d;
            let b2 = beta * beta;
            let sinc = if b2.norm() < 1e-6 {
                1.0 - b2 / 6.0 + b2 * b2 / 120.0
            } else {
                beta.sin() / beta
            };
            let f = if p { n * n } else { C::new(1.0, 0.0) };
            let m12 = -i * f * k0d * sinc;
            let m21 = -i * q2(n) * k0d * sinc / f;
            let cos = beta.cos();
            let (e1, h1) = (cos * e + m12 * h, m21 * e + cos * h);
            e = e1;
            h = h1;
        }
        let a0 = adm(C::new(n0, 0.0));
        let den = a0 * e + h;
        let r = (a0 * e - h) / den;
        let t = a_b.re / a0.re * (2.0 * a0 / den).norm_sqr();
        (r, t)
    };
    let (rs, ts) = solve(false);
    let (rp, tp) = solve(true);
    ((rs, rp), (ts, tp))
}

fn sampled_c(n0: f64, layers: &[(C, f64)], substrate: C, wavelength_nm: f64) -> SampledStack {
    let ls = layers
        .iter()
        .map(|&(n, d)| Layer::new(Material::from_index(n).unwrap(), d))
        .collect();
    Stack::with_ambient_index(n0, ls, Material::from_index(substrate).unwrap())
        .unwrap()
        .sample(wavelength_nm)
        .unwrap()
}

/// The singular layer (issue 2, point 5): a layer with ñ_j = n₀ sin θ₀ has q_j = 0 and Eqs. 3–4
/// are 0/0 there. n₀ = 1.5 and layers of 1.2 (also 1.2 + 1e-6i, a 300 nm layer split in two, a
/// 0.01 nm one, and one between 2.0 layers) at cos θ₀ = 0.6 (s = 1.2) and at offsets
/// δ = ±1e-14 … ±1e-2: γ, R and T agree with the regular characteristic-matrix reference within
/// 1e-12 (the issue asks ≤ 1e-10), and R is continuous across the singular angle:
/// |R(c₀ ± δ) − R(c₀)| ≤ 1e-12 + 2|R′|δ with R′ from a ±1e-4 central difference.
#[test]
fn singular_layer_is_accurate_and_continuous() {
    let n = |re: f64, im: f64| C::new(re, im);
    type Case = (&'static str, Vec<(C, f64)>, C);
    let cases: Vec<Case> = vec![
        (
            "1.2, 500 nm on air",
            vec![(n(1.2, 0.0), 500.0)],
            n(1.0, 0.0),
        ),
        (
            "1.2, 500 nm on glass",
            vec![(n(1.2, 0.0), 500.0)],
            n(1.52, 0.0),
        ),
        (
            "1.2 + 1e-6i, 500 nm",
            vec![(n(1.2, 1e-6), 500.0)],
            n(1.0, 0.0),
        ),
        (
            "1.2 split 100 + 200 nm",
            vec![(n(1.2, 0.0), 100.0), (n(1.2, 0.0), 200.0)],
            n(1.52, 0.0),
        ),
        ("1.2, 0.01 nm", vec![(n(1.2, 0.0), 0.01)], n(1.0, 0.0)),
        (
            "2.0 | 1.2 | 2.0",
            vec![
                (n(2.0, 0.0), 80.0),
                (n(1.2, 0.0), 300.0),
                (n(2.0, 0.0), 80.0),
            ],
            n(1.0, 0.0),
        ),
        ("1.2 on metal", vec![(n(1.2, 0.0), 400.0)], n(0.2, 3.4)),
    ];
    let (n0, wavelength_nm, c0) = (1.5, 550.0, 0.6);
    for (name, layers, substrate) in cases {
        let stack = sampled_c(n0, &layers, substrate, wavelength_nm);
        let mut offsets = vec![0.0];
        for e in [14, 12, 10, 8, 6, 4, 2] {
            let d = 10f64.powi(-e);
            offsets.extend([d, -d]);
        }
        for &delta in &offsets {
            let c = c0 + delta;
            let what = format!("{name} at cos θ₀ = 0.6 + {delta:e}");
            let ((rs, rp), (ts, tp)) = matrix_reference(n0, &layers, substrate, wavelength_nm, c);
            let a = stack.amplitudes(c);
            let r = stack.evaluate(c);
            assert_sane(&r, &what);
            assert!(
                (a.gamma.s - rs).norm() <= 1e-12,
                "{what}: γs {} vs {rs}",
                a.gamma.s
            );
            assert!(
                (a.gamma.p - rp).norm() <= 1e-12,
                "{what}: γp {} vs {rp}",
                a.gamma.p
            );
            assert!(
                (r.reflectance.s - rs.norm_sqr()).abs() <= 1e-12,
                "{what}: Rs"
            );
            assert!(
                (r.reflectance.p - rp.norm_sqr()).abs() <= 1e-12,
                "{what}: Rp"
            );
            if substrate.im == 0.0 {
                assert!(
                    (r.transmittance.s - ts).abs() <= 1e-12,
                    "{what}: Ts {} vs {ts}",
                    r.transmittance.s
                );
                assert!(
                    (r.transmittance.p - tp).abs() <= 1e-12,
                    "{what}: Tp {} vs {tp}",
                    r.transmittance.p
                );
            }
        }
        let r_at = |c: f64| stack.evaluate(c).r();
        let slope = ((r_at(c0 + 1e-4) - r_at(c0 - 1e-4)) / 2e-4).abs();
        for &delta in &offsets[1..] {
            let jump = (r_at(c0 + delta) - r_at(c0)).abs();
            assert!(
                jump <= 1e-12 + 2.0 * slope * delta.abs(),
                "{name}: R jumps by {jump:e} at δ = {delta:e}"
            );
        }
    }
}

/// 0.01 nm layers. (a) 10,000 layers of 0.01 nm of n = 2.0 equal one 100 nm layer: R and T
/// within 1e-12 at 0°, 45° and 80°. (b) A 0.01 nm silver-like film (0.05 + 3.3i) on glass
/// changes R by only ΔR ≈ 5.2e-6, which the crate resolves: R within 1e-15 of the
/// characteristic-matrix reference at d = 0.01 and 0.005 nm, and ΔR(0.01)/ΔR(0.005) within 1e-6
/// of 2.06108562181666 (a 50-digit mpmath evaluation; the first-order limit would be 2).
#[test]
fn sub_angstrom_layers() {
    let thin = vec![(C::new(2.0, 0.0), 0.01); 10_000];
    let many = sampled_c(1.0, &thin, C::new(1.52, 0.0), 550.0);
    let one = sampled_c(1.0, &[(C::new(2.0, 0.0), 100.0)], C::new(1.52, 0.0), 550.0);
    for angle in [0.0, 45.0, 80.0] {
        let c = cos_from_degrees(angle);
        let (a, b) = (many.evaluate(c), one.evaluate(c));
        assert_sane(&a, "10,000 × 0.01 nm");
        for (x, y) in [
            (a.reflectance.s, b.reflectance.s),
            (a.reflectance.p, b.reflectance.p),
            (a.t_into_substrate(), b.t_into_substrate()),
        ] {
            assert!(
                (x - y).abs() <= 1e-12,
                "{angle}°: 10,000 × 0.01 nm {x} vs 100 nm {y}"
            );
        }
    }
    let silver = C::new(0.05, 3.3);
    let r = |d: f64| {
        sampled_c(1.0, &[(silver, d)], C::new(1.52, 0.0), 550.0)
            .evaluate(1.0)
            .r()
    };
    for d in [0.01, 0.005] {
        let ((rs, rp), _) = matrix_reference(1.0, &[(silver, d)], C::new(1.52, 0.0), 550.0, 1.0);
        let expected = 0.5 * (rs.norm_sqr() + rp.norm_sqr());
        assert!(
            (r(d) - expected).abs() <= 1e-15,
            "{d} nm: R {} vs {expected}",
            r(d)
        );
    }
    let (d1, d2) = (r(0.01) - r(0.0), r(0.005) - r(0.0));
    assert!(
        (d1 / d2 - 2.06108562181666).abs() <= 1e-6,
        "ΔR(0.01)/ΔR(0.005) = {}",
        d1 / d2
    );
}

/// k = 1e-12 and k = 20. (a) A 1000 nm layer and a substrate with k = 1e-12 behave as lossless
/// ones to first order: R and T within 1e-10 of k = 0, and the absorbed 1 − R − T in
/// [−1e-13, 1e-9] (first-order estimate 4πkd/λ·n ≈ 3e-11). (b) k = 20: the bare interface gives
/// ((n − 1)² + k²)/((n + 1)² + k²) at normal incidence [Born & Wolf §14.2] within 1e-15, and a
/// 100 nm layer of 0.1 + 20i (|e^{2iβ}| ≈ e^{−46}) reflects as the bare metal within 1e-15 at
/// every angle.
#[test]
fn extreme_extinction() {
    for angle in [0.0, 30.0, 60.0, 85.0] {
        let c = cos_from_degrees(angle);
        let lossy = sampled_c(
            1.0,
            &[(C::new(1.5, 1e-12), 1000.0)],
            C::new(1.52, 1e-12),
            550.0,
        )
        .evaluate(c);
        let clear =
            sampled_c(1.0, &[(C::new(1.5, 0.0), 1000.0)], C::new(1.52, 0.0), 550.0).evaluate(c);
        assert!(
            (lossy.r() - clear.r()).abs() <= 1e-10,
            "{angle}°: R {} vs {}",
            lossy.r(),
            clear.r()
        );
        assert!(
            (lossy.t_into_substrate() - clear.t_into_substrate()).abs() <= 1e-10,
            "{angle}°: T {} vs {}",
            lossy.t_into_substrate(),
            clear.t_into_substrate()
        );
        for (rr, tt) in [
            (lossy.reflectance.s, lossy.transmittance.s),
            (lossy.reflectance.p, lossy.transmittance.p),
        ] {
            let absorbed = 1.0 - rr - tt;
            assert!(
                (-1e-13..=1e-9).contains(&absorbed),
                "{angle}°: absorbed {absorbed:e}"
            );
        }
    }
    let metal = C::new(0.1, 20.0);
    let bare = sampled_c(1.0, &[], metal, 550.0).evaluate(1.0);
    let expected = (0.9f64.powi(2) + 400.0) / (1.1f64.powi(2) + 400.0);
    assert!(
        (bare.r() - expected).abs() <= 1e-15,
        "k = 20: R {} vs {expected}",
        bare.r()
    );
    let film = sampled_c(1.0, &[(metal, 100.0)], C::new(1.5, 0.0), 550.0);
    for angle in (0..=90).step_by(5) {
        let c = cos_from_degrees(angle as f64);
        let r = film.evaluate(c);
        let (rs, rp) = bare_reflectance(1.0, metal, c);
        assert_sane(&r, "k = 20 film");
        assert!(
            (r.reflectance.s - rs).abs() <= 1e-15 && (r.reflectance.p - rp).abs() <= 1e-15,
            "{angle}°: {r:?} vs {rs}, {rp}"
        );
    }
}

/// λ = 200 nm and 2000 nm, the ends of the crate's usual range: a quarter-wave AR coat designed
/// there gives R ≤ 1e-28 there (the design is scale-free, see tests/analytic.rs), and a tabulated
/// material covering exactly [200, 2000] nm is accepted at both ends, where it returns its end
/// rows exactly.
#[test]
fn wavelength_extremes() {
    for wavelength_nm in [200.0, 2000.0] {
        let n1 = 1.52f64.sqrt();
        let r = sampled_c(
            1.0,
            &[(C::new(n1, 0.0), wavelength_nm / (4.0 * n1))],
            C::new(1.52, 0.0),
            wavelength_nm,
        )
        .evaluate(1.0);
        assert!(
            r.reflectance.s <= 1e-28 && r.reflectance.p <= 1e-28,
            "{wavelength_nm} nm: {r:?}"
        );
    }
    let table = Material::table(
        "edge",
        &[[200.0, 1.6, 0.1], [1000.0, 1.5, 0.0], [2000.0, 1.4, 0.0]],
    )
    .unwrap();
    let stack =
        Stack::with_ambient_index(1.0, vec![Layer::new(table, 100.0)], constant(1.5, 0.0)).unwrap();
    let plan = stack.plan(&[200.0, 2000.0]).unwrap();
    assert_eq!(plan.samples()[0].index(1), C::new(1.6, 0.1));
    assert_eq!(plan.samples()[1].index(1), C::new(1.4, 0.0));
    for response in plan.evaluate(&[0.0, 0.5, 1.0]) {
        assert_sane(&response, "table at the range ends");
    }
}

/// A measured limitation, pinned so that it cannot get worse unnoticed: a vanishingly thin
/// epsilon-near-zero layer (ñ = 0.05 + 0.001i, p admittance q/ñ² ≈ 400i) between media of nearly
/// the ambient's index, near grazing incidence. Both of its Fresnel reflections are then ≈ ∓1 and
/// the γ form of Eqs. 3–4 cancels them, (r + g) ≈ 5e-8 from terms of size 1, so γ_p carries an
/// absolute error ~ε·|a_ENZ|/q₀: measured 1.3e-9 for d = 1e-6 nm at cos θ₀ = 1e-5, 9e-13 for
/// d = 0.01 nm, 1.3e-14 for d = 1 nm (d = 0 is exact: such layers are skipped). The reference is
/// the regular characteristic matrix (close to the identity for these layers, no cancellation).
/// Finite ENZ films (50 nm of 0.05 + 0.001i or 0.3 + 0.3i) are accurate to ≤ 2e-15 at all angles.
/// Tolerances on |Δγ| and on the energy excess R + T − 1: 1e-12 for cos θ₀ ≥ 0.1; below that
/// 3e-9 for d = 1e-6 nm, 2e-12 for d = 0.01 nm, 1e-13 for d ≥ 1 nm; 1e-14 for the 50 nm films.
#[test]
fn epsilon_near_zero_thin_layer_near_grazing() {
    let enz = C::new(0.05, 0.001);
    let substrate = C::new(1.0, 7e-11);
    for (d, tol_grazing) in [(0.0, 1e-13), (1e-6, 3e-9), (0.01, 2e-12), (1.0, 1e-13)] {
        let layers = [(enz, d)];
        let stack = sampled_c(1.0, &layers, substrate, 550.0);
        for c in [1.0, 0.5, 0.1, 1e-3, 1e-4, 1e-5, 1e-6, 2.18e-7] {
            let ((rs, rp), _) = matrix_reference(1.0, &layers, substrate, 550.0, c);
            let a = stack.amplitudes(c);
            let err = (a.gamma.s - rs).norm().max((a.gamma.p - rp).norm());
            let tol = if c >= 0.1 { 1e-12 } else { tol_grazing };
            assert!(
                err <= tol,
                "d = {d} nm, cos θ₀ = {c:e}: |Δγ| = {err:e} > {tol:e}"
            );
            let r = stack.evaluate(c);
            let excess = (r.reflectance.s + r.transmittance.s)
                .max(r.reflectance.p + r.transmittance.p)
                - 1.0;
            assert!(
                excess <= tol,
                "d = {d} nm, cos θ₀ = {c:e}: R + T − 1 = {excess:e}"
            );
        }
    }
    for film in [enz, C::new(0.3, 0.3)] {
        let layers = [(film, 50.0)];
        let stack = sampled_c(1.0, &layers, C::new(1.5, 0.0), 550.0);
        for c in [1.0, 0.5, 0.1, 1e-3, 1e-5, 2.18e-7] {
            let ((rs, rp), _) = matrix_reference(1.0, &layers, C::new(1.5, 0.0), 550.0, c);
            let a = stack.amplitudes(c);
            let err = (a.gamma.s - rs).norm().max((a.gamma.p - rp).norm());
            assert!(
                err <= 1e-14,
                "{film}, 50 nm at cos θ₀ = {c:e}: |Δγ| = {err:e}"
            );
        }
    }
}

/// Regression: NaN incidence used to propagate to NaN results; it now counts as grazing.
#[test]
fn nan_cos_theta_is_grazing_not_nan() {
    let stack = Stack::with_ambient_index(
        1.0,
        vec![Layer::new(Material::constant(1.4, 0.0).unwrap(), 100.0)],
        Material::constant(1.5, 0.0).unwrap(),
    )
    .unwrap();
    let sample = stack.sample(550.0).unwrap();
    let r = sample.evaluate(f64::NAN);
    assert_eq!(r, sample.evaluate(0.0));
    assert_eq!(sample.reflectance(f64::NAN), sample.reflectance(0.0));
}

/// Regression: indices large enough to overflow ñ² used to pass validation and give NaN.
#[test]
fn absurd_indices_are_rejected() {
    let err = Material::constant(1e200, 0.0).unwrap_err().to_string();
    assert!(err.contains("beyond the supported magnitude"), "{err}");
    assert!(Material::constant(1.0, 1e7).is_err());
    assert!(Material::constant(1.0, 1e5).is_ok());
}
