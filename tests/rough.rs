//! Tests of the rough-substrate model (issue 5): the He–Torrance pieces, the reductions,
//! reciprocity, the white furnace and robustness (the special functions and the z₀ equation are
//! checked by the unit tests of `src/rough/special.rs` and `src/rough/he_torrance.rs`).

use multifilm::rough::albedo::hemisphere_cosine_integral;
use multifilm::rough::he_torrance::{self, HeTorrance, directional_diffuse_series};
use multifilm::rough::{DiffuseForm, DirectionalAlbedo, RoughPlan, RoughSample};
use multifilm::{Complex64, Layer, Material, Roughness, Stack};

fn mat(n: f64, k: f64) -> Material {
    Material::constant(n, k).unwrap()
}

/// The paper's Teapot stack with constant indices: air | 1.4 1000 nm | 0.05+3.3i 5 nm | 1.4 1000 nm | 1.0+6.9i.
fn teapot() -> Stack {
    multifilm::paper::teapot_constant().unwrap()
}

fn bare(n: f64, k: f64) -> Stack {
    Stack::with_ambient_index(1.0, vec![], mat(n, k)).unwrap()
}

fn rough(stack: Stack, sigma0: f64, tau: f64) -> Stack {
    stack
        .with_roughness(Roughness::new(sigma0, tau).unwrap())
        .unwrap()
}

fn sample(stack: &Stack, wavelength_nm: f64) -> RoughSample {
    RoughSample::from_stack(stack, wavelength_nm).unwrap()
}

const FORMS: [DiffuseForm; 3] = [
    DiffuseForm::Reciprocal,
    DiffuseForm::EnergyConsistent,
    DiffuseForm::PaperEq17,
];

/// Cosines from 0 to 1 leaning toward grazing.
fn cosines() -> Vec<f64> {
    let mut v: Vec<f64> = (0..=18)
        .map(|i| (i as f64 * 5.0f64).to_radians().cos())
        .collect();
    v.extend([0.0, 1e-300, 1e-12, 1e-6, 1e-3, 0.02, 0.999_999]);
    v
}

#[test]
fn shadowing_is_one_at_normal_and_vanishes_at_grazing() {
    for &(sigma0, tau) in &[(25.0, 300.0), (50.0, 300.0), (1e-3, 300.0), (1000.0, 10.0)] {
        let ht = HeTorrance::new(sigma0, tau, 1.0, Complex64::new(1.0, 6.9), 550.0).unwrap();
        assert_eq!(ht.shadowing(1.0), 1.0);
        assert_eq!(ht.shadowing(0.0), 0.0);
        // Monotone: S1 falls toward grazing, and is below 1e-3 of its value at 45° very near grazing.
        let mut prev = 1.0;
        for &c in &[0.99, 0.9, 0.7, 0.5, 0.3, 0.1, 0.01, 1e-4, 1e-6, 1e-9] {
            let s1 = ht.shadowing(c);
            assert!(s1 <= prev && s1 >= 0.0, "S1({c}) = {s1} > {prev}");
            prev = s1;
        }
        assert!(
            ht.shadowing(1e-12) < 1e-6,
            "S1 near grazing {}",
            ht.shadowing(1e-12)
        );
    }
    // Against the formula with independently written pieces at one point: a = τ cot θ/(2σ₀) = 1.5
    // (erfc(1.5) = 0.033894853524689273 from mpmath).
    let erfc15 = 0.033_894_853_524_689_273;
    let a: f64 = 1.5;
    let lambda = 0.5 * ((-a * a).exp() / (std::f64::consts::PI.sqrt() * a) - erfc15);
    let want = (1.0 - 0.5 * erfc15) / (lambda + 1.0);
    // cot θ = 2σ₀a/τ = 0.25 → cos θ = 0.25/√(1.0625).
    let c = 0.25 / 1.0625f64.sqrt();
    let got = he_torrance::shadowing(c, (1.0 - c * c).sqrt(), 50.0, 600.0);
    assert!((got - want).abs() <= 1e-14, "{got} vs {want}");
}

/// The full sum Σ_{m=1}^{M} t_m, t_m = gᵐe^{−g}/(m!·m)·e^{−A/m}, with ln t_m built up from
/// ln t₁ = ln g − g − A by the exact log-ratio ln g + ln m − 2 ln(m+1) + A/(m(m+1)) in a
/// compensated (Kahan) sum, so ln t_m carries an absolute error of a few 1e-16·|ln t_m|.
fn series_brute_force(g: f64, a: f64) -> f64 {
    let m_max = (3.0 * g + 60.0 * g.sqrt() + 3.0 * a.sqrt() + 400.0) as u64;
    let (mut ln_t, mut comp) = (g.ln() - g - a, 0.0);
    let mut sum = 0.0;
    for m in 1..=m_max {
        sum += ln_t.exp();
        let mf = m as f64;
        let inc = g.ln() + mf.ln() - 2.0 * (mf + 1.0).ln() + a / (mf * (mf + 1.0));
        let y = inc - comp;
        let t = ln_t + y;
        comp = (t - ln_t) - y;
        ln_t = t;
    }
    sum
}

#[test]
fn d_series_matches_brute_force_from_1e_minus6_to_1e4() {
    let gs = [
        1e-6, 1e-4, 1e-2, 0.1, 0.5, 1.0, 2.0, 5.0, 10.0, 30.0, 100.0, 300.0, 1000.0, 2000.0,
        3000.0, 5000.0, 1e4,
    ];
    let a_values = [0.0, 1e-3, 0.5, 3.0, 30.0, 500.0, 2e4, 1e6];
    for &g in &gs {
        for &a in &a_values {
            let want = series_brute_force(g, a);
            let got = directional_diffuse_series(g, a);
            if want < 1e-290 {
                assert!(
                    got <= 1e-280,
                    "g={g} A={a}: {got:e} for a negligible sum {want:e}"
                );
                continue;
            }
            let rel = ((got - want) / want).abs();
            assert!(
                rel <= 1e-10,
                "g={g} A={a}: {got:e} vs {want:e} (rel {rel:e})"
            );
        }
    }
    assert_eq!(directional_diffuse_series(0.0, 1.0), 0.0);
    for &g in &[1e5, 1e8, 1e12, 1e15] {
        let v = directional_diffuse_series(g, 10.0);
        // For large g the sum tends to E[1/m] ≈ 1/g.
        assert!(
            v.is_finite() && (v * g - 1.0).abs() < 1e-3,
            "g = {g:e}: {v:e}"
        );
    }
    // Beyond the u64 range of the peak search the value is still finite and ≥ 0.
    for &g in &[1e19, 1e300, f64::MAX] {
        let v = directional_diffuse_series(g, 10.0);
        assert!(v.is_finite() && v >= 0.0);
    }
}

#[test]
fn he_torrance_rejects_invalid_parameters() {
    let al = Complex64::new(1.0, 6.9);
    assert!(HeTorrance::new(50.0, 300.0, 1.0, al, 550.0).is_ok());
    assert!(HeTorrance::new(0.0, 300.0, 1.0, al, 550.0).is_ok());
    for (sigma0, tau, n, sub, w) in [
        (-1.0, 300.0, 1.0, al, 550.0),
        (f64::NAN, 300.0, 1.0, al, 550.0),
        (50.0, 0.0, 1.0, al, 550.0),
        (50.0, f64::INFINITY, 1.0, al, 550.0),
        (50.0, 300.0, 0.0, al, 550.0),
        (50.0, 300.0, f64::NAN, al, 550.0),
        (50.0, 300.0, 1.0, Complex64::new(1.0, -0.1), 550.0),
        (50.0, 300.0, 1.0, Complex64::new(-1.0, 6.9), 550.0),
        (50.0, 300.0, 1.0, al, 0.0),
        (50.0, 300.0, 1.0, al, f64::NAN),
    ] {
        let e = HeTorrance::new(sigma0, tau, n, sub, w);
        assert!(
            e.is_err(),
            "σ0={sigma0} τ={tau} n={n} sub={sub} λ={w}: {e:?}"
        );
    }
    let e = HeTorrance::new(50.0, 300.0, 0.0, al, 550.0).unwrap_err();
    assert!(
        e.to_string().contains("medium above the rough interface"),
        "{e}"
    );
}

#[test]
fn bare_directional_diffuse_is_reciprocal() {
    for &(n, k) in &[(1.0, 6.9), (1.5, 0.0)] {
        let ht = HeTorrance::new(50.0, 300.0, 1.0, Complex64::new(n, k), 550.0).unwrap();
        for &cl in &cosines() {
            for &ci in &cosines() {
                for &cp in &[-1.0, -0.7, 0.0, 0.5, 1.0] {
                    let a = ht.directional_diffuse(cl, ci, cp);
                    let b = ht.directional_diffuse(ci, cl, cp);
                    assert!(a.is_finite() && a >= 0.0);
                    assert!(
                        (a - b).abs() <= 1e-12 * a.max(b),
                        "cl={cl} ci={ci} cp={cp}: {a} vs {b}"
                    );
                }
            }
        }
    }
}

#[test]
fn reciprocal_form_is_reciprocal_to_1e12() {
    let st = rough(teapot(), 50.0, 300.0);
    for &w in &[400.0, 550.0, 700.0] {
        let s = sample(&st, w);
        for &cl in &cosines() {
            for &ci in &cosines() {
                for &cp in &[-1.0, -0.5, 0.0, 0.8] {
                    let a = s.kd(cl, ci, cp, DiffuseForm::Reciprocal);
                    let b = s.kd(ci, cl, cp, DiffuseForm::Reciprocal);
                    assert!(
                        (a - b).abs() <= 1e-12 * a.max(b),
                        "λ={w} cl={cl} ci={ci}: {a} vs {b}"
                    );
                    let sa = s.diffuse(cl, ci, cp, DiffuseForm::Reciprocal);
                    let sb = s.diffuse(ci, cl, cp, DiffuseForm::Reciprocal);
                    assert!((sa.s - sb.s).abs() <= 1e-12 * sa.s.max(sb.s));
                    assert!((sa.p - sb.p).abs() <= 1e-12 * sa.p.max(sb.p));
                }
            }
        }
    }
}

/// The light-side-only forms are not reciprocal on the Teapot (the issue's "up to 1.3×").
#[test]
fn light_side_forms_are_not_reciprocal_on_the_teapot() {
    let s = sample(&rough(teapot(), 50.0, 300.0), 550.0);
    let mut worst: f64 = 1.0;
    for &cl in &cosines()[..18] {
        for &ci in &cosines()[..18] {
            let a = s.kd(cl, ci, -1.0, DiffuseForm::EnergyConsistent);
            let b = s.kd(ci, cl, -1.0, DiffuseForm::EnergyConsistent);
            if a > 0.0 && b > 0.0 {
                worst = worst.max(a / b);
            }
        }
    }
    assert!(worst > 1.05, "worst ratio {worst}");
}

#[test]
fn zero_roughness_gives_exactly_the_smooth_reflectance() {
    let stacks = [
        teapot(),
        bare(1.0, 6.9),
        bare(1.5, 0.0),
        Stack::with_ambient_index(1.0, vec![Layer::new(mat(1.38, 0.0), 99.6)], mat(1.52, 0.0))
            .unwrap(),
        Stack::with_ambient_index(
            1.33,
            vec![
                Layer::new(mat(2.1, 0.0), 250.0),
                Layer::new(mat(1.46, 0.0), 80.0),
            ],
            mat(0.2, 3.0),
        )
        .unwrap(),
    ];
    for st in stacks {
        let rough_st = rough(st.clone(), 0.0, 300.0);
        for &w in &[380.0, 550.0, 780.0] {
            let s = sample(&rough_st, w);
            let smooth = st.sample(w).unwrap();
            for &c in &cosines() {
                let want = smooth.evaluate(c);
                let got = s.specular(c);
                assert_eq!(got.s, want.reflectance.s, "λ={w} c={c}");
                assert_eq!(got.p, want.reflectance.p, "λ={w} c={c}");
                assert_eq!(s.kr(c), want.r());
                // With no uniform term, k_d = 0.
                for form in FORMS {
                    assert_eq!(s.kd(c, 0.7, -1.0, form), 0.0);
                }
            }
        }
    }
}

#[test]
fn zero_roughness_diffuse_is_the_uniform_term_only() {
    let r = Roughness::new(0.0, 300.0)
        .unwrap()
        .with_uniform_diffuse_albedo(0.6)
        .unwrap();
    // Bare: k_d = a/π exactly, in every form.
    let s = sample(&bare(1.0, 6.9).with_roughness(r).unwrap(), 550.0);
    for &cl in &cosines()[..18] {
        for &ci in &cosines()[..18] {
            for form in FORMS {
                let kd = s.kd(cl, ci, 0.3, form);
                assert!((kd - 0.6 / std::f64::consts::PI).abs() <= 1e-16, "{kd}");
            }
        }
    }
    // Films: independent of azimuth (no directional term) and proportional to the albedo.
    let st1 = teapot().with_roughness(r).unwrap();
    let st2 = teapot()
        .with_roughness(r.with_uniform_diffuse_albedo(0.3).unwrap())
        .unwrap();
    let (s1, s2) = (sample(&st1, 550.0), sample(&st2, 550.0));
    for &cl in &[1.0, 0.8, 0.3] {
        for &ci in &[1.0, 0.6, 0.1] {
            for form in FORMS {
                let a = s1.kd(cl, ci, -1.0, form);
                let b = s1.kd(cl, ci, 0.5, form);
                let c = s2.kd(cl, ci, 0.5, form);
                assert!(a > 0.0);
                assert!((a - b).abs() <= 1e-15 * a);
                assert!((b - 2.0 * c).abs() <= 1e-14 * b);
            }
        }
    }
}

#[test]
fn bare_rough_surface_reduces_to_he_torrance() {
    for &(n, k) in &[(1.0, 6.9), (1.5, 0.0)] {
        for &sigma0 in &[25.0, 50.0] {
            let r = Roughness::new(sigma0, 300.0)
                .unwrap()
                .with_uniform_diffuse_albedo(0.2)
                .unwrap();
            let st = bare(n, k).with_roughness(r).unwrap();
            let w = 550.0;
            let s = sample(&st, w);
            let ht = HeTorrance::new(sigma0, 300.0, 1.0, Complex64::new(n, k), w).unwrap();
            for &c in &cosines() {
                // k_r = |F(θ)|² e^{−g} S1(θ)², g = (4πσ cos θ/λ)², σ at θ_l = θ_i = θ.
                let sigma = ht.effective_roughness_nm(c, c);
                let g = (4.0 * std::f64::consts::PI * sigma * c / w).powi(2);
                let want = ht.fresnel_reflectance(c) * (-g).exp() * ht.shadowing(c).powi(2);
                let got = s.kr(c);
                assert!(
                    (got - want).abs() <= 1e-14 * want.max(1e-300),
                    "c={c}: {got} vs {want}"
                );
                for &ci in &[1.0, 0.7, 0.2, 0.01] {
                    for &cp in &[-1.0, 0.0, 0.6] {
                        let want = ht.directional_diffuse(c, ci, cp) + 0.2 / std::f64::consts::PI;
                        for form in FORMS {
                            let got = s.kd(c, ci, cp, form);
                            assert!((got - want).abs() <= 1e-14 * want, "{got} vs {want}");
                        }
                    }
                }
            }
        }
    }
}

fn assert_same_model(a: &RoughSample, b: &RoughSample, tol: f64) {
    for &cl in &cosines() {
        let (x, y) = (a.kr(cl), b.kr(cl));
        assert!(
            (x - y).abs() <= tol * x.max(y).max(1e-300),
            "kr at {cl}: {x} vs {y}"
        );
        for &ci in &cosines()[..19] {
            for &cp in &[-1.0, 0.2] {
                let (x, y) = (a.diffuse_terms(cl, ci, cp), b.diffuse_terms(cl, ci, cp));
                for form in FORMS {
                    let (x, y) = (x.get(form).unpolarized(), y.get(form).unpolarized());
                    assert!(
                        (x - y).abs() <= tol * x.max(y).max(1e-300),
                        "{form:?} kd at {cl},{ci},{cp}: {x} vs {y}"
                    );
                }
            }
        }
    }
}

#[test]
fn index_matched_layer_changes_nothing() {
    let with_top = |d: f64| {
        let mut layers = vec![Layer::new(mat(1.0, 0.0), d)];
        layers.extend(teapot().layers().iter().cloned());
        rough(
            Stack::with_ambient_index(1.0, layers, mat(1.0, 6.9)).unwrap(),
            50.0,
            300.0,
        )
    };
    let base = sample(&rough(teapot(), 50.0, 300.0), 550.0);
    for d in [0.0, 37.0, 1000.0, 1e5] {
        assert_same_model(&base, &sample(&with_top(d), 550.0), 1e-12);
    }
    // A matched layer inside the stack (between the 1.4 film and silver), and one directly above
    // the rough interface (it becomes medium N).
    let inner = Stack::with_ambient_index(
        1.0,
        vec![
            Layer::new(mat(1.4, 0.0), 600.0),
            Layer::new(mat(1.4, 0.0), 400.0),
            Layer::new(mat(0.05, 3.3), 5.0),
            Layer::new(mat(1.4, 0.0), 1000.0),
            Layer::new(mat(1.4, 0.0), 0.0),
        ],
        mat(1.0, 6.9),
    )
    .unwrap();
    assert_same_model(&base, &sample(&rough(inner, 50.0, 300.0), 550.0), 1e-12);
}

#[test]
fn all_forms_agree_when_every_layer_is_index_matched() {
    let st = Stack::with_ambient_index(
        1.0,
        vec![
            Layer::new(mat(1.0, 0.0), 200.0),
            Layer::new(mat(1.0, 0.0), 3000.0),
        ],
        mat(1.0, 6.9),
    )
    .unwrap();
    let s = sample(&rough(st, 25.0, 300.0), 600.0);
    let b = sample(&rough(bare(1.0, 6.9), 25.0, 300.0), 600.0);
    assert_same_model(&s, &b, 1e-12);
    for &cl in &cosines() {
        for &ci in &cosines() {
            let t = s.diffuse_terms(cl, ci, -0.9);
            let r = t.reciprocal.unpolarized();
            for x in [
                t.energy_consistent.unpolarized(),
                t.paper_eq17.unpolarized(),
            ] {
                assert!((x - r).abs() <= 1e-13 * r.max(1e-300), "{x} vs {r}");
            }
        }
    }
}

fn assert_finite_everywhere(s: &RoughSample, what: &str) {
    for &cl in &cosines() {
        let kr = s.specular(cl);
        assert!(
            kr.s.is_finite()
                && kr.p.is_finite()
                && (0.0..=1.0).contains(&kr.s)
                && (0.0..=1.0).contains(&kr.p),
            "{what}: kr({cl}) = {kr:?}"
        );
        for &ci in &cosines() {
            for &cp in &[-1.0, -0.999_999_999, 0.0, 1.0] {
                let t = s.diffuse_terms(cl, ci, cp);
                for form in FORMS {
                    let d = t.get(form);
                    assert!(
                        d.s.is_finite() && d.p.is_finite() && d.s >= 0.0 && d.p >= 0.0,
                        "{what}: kd({cl},{ci},{cp}) = {d:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn no_nan_or_infinity_in_hard_cases() {
    // Grazing angles are in cosines(); extreme roughness and correlation lengths.
    for &sigma0 in &[1e-3, 1.0, 50.0, 1000.0] {
        for &tau in &[10.0, 100.0, 1000.0, 1e4] {
            for st in [teapot(), bare(1.0, 6.9), bare(1.5, 0.0)] {
                let s = sample(&rough(st, sigma0, tau), 380.0);
                assert_finite_everywhere(&s, &format!("σ0={sigma0} τ={tau}"));
            }
        }
    }
    // NaN and out-of-range cosines.
    let s = sample(&rough(teapot(), 50.0, 300.0), 550.0);
    for &x in &[f64::NAN, -1.0, 2.0, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(s.kr(x).is_finite());
        for form in FORMS {
            for v in [
                s.kd(x, 0.5, 0.0, form),
                s.kd(0.5, x, 0.0, form),
                s.kd(0.5, 0.5, x, form),
            ] {
                assert!(v.is_finite() && v >= 0.0, "{x}: {v}");
            }
        }
    }
    // σ₀ = 1 µm at 380 nm: g is in the thousands; the specular term is gone, the diffuse one finite.
    let s = sample(&rough(bare(1.0, 6.9), 1000.0, 300.0), 380.0);
    assert!(s.kr(1.0) < 1e-100);
    assert!(s.kd(1.0, 1.0, -1.0, DiffuseForm::Reciprocal) > 0.0);
}

/// A glass ambient (n₀ = 1.5) over an air gap above rough aluminium: beyond the gap's critical angle
/// (41.8°) both directions are evanescent in medium N, k_d = 0 and k_r is the smooth reflectance.
#[test]
fn total_internal_reflection_above_the_rough_interface() {
    let smooth = Stack::new(
        mat(1.5, 0.0),
        vec![Layer::new(mat(1.0, 0.0), 400.0)],
        mat(1.0, 6.9),
    )
    .unwrap();
    let st = rough(smooth.clone(), 50.0, 300.0);
    let s = sample(&st, 550.0);
    let sm = smooth.sample(550.0).unwrap();
    let critical = (1.0f64 / 1.5).asin().to_degrees();
    for i in 0..=90 {
        let th = i as f64;
        let c = th.to_radians().cos();
        let kr = s.kr(c);
        assert!(kr.is_finite() && (0.0..=1.0).contains(&kr));
        if th > critical + 0.01 {
            // (The smooth recurrence switches to its characteristic-matrix step where |q| < 0.1 n
            // in the gap, so agreement is to rounding there rather than bit for bit.)
            let want = sm.evaluate(c).r();
            assert!((kr - want).abs() <= 1e-13, "θ = {th}: {kr} vs {want}");
            for &ci in &[1.0, 0.5, 0.0] {
                assert_eq!(s.kd(c, ci, -1.0, DiffuseForm::Reciprocal), 0.0);
                assert_eq!(s.kd(ci, c, 0.3, DiffuseForm::PaperEq17), 0.0);
            }
        } else if th < critical - 1.0 {
            assert!(s.kd(c, c, -1.0, DiffuseForm::Reciprocal) > 0.0, "θ = {th}");
        }
    }
    assert_finite_everywhere(&s, "TIR");
    // The documented jump of k_r at the critical angle: the seed's attenuation → 0 just below, 1
    // just above (here 0.9988 → 0.7131: just below, the glass/air boundary itself reflects almost
    // everything; just above, the evanescent wave reaches the aluminium through the 400 nm gap).
    // The smooth stack is continuous there.
    let below = s.kr((critical - 1e-6).to_radians().cos());
    let above = s.kr((critical + 1e-6).to_radians().cos());
    assert!((below - above).abs() > 0.2, "below {below}, above {above}");
    let (sb, sa) = (
        sm.evaluate((critical - 1e-6).to_radians().cos()).r(),
        sm.evaluate((critical + 1e-6).to_radians().cos()).r(),
    );
    assert!((sb - sa).abs() < 1e-2, "smooth {sb} vs {sa}");
    // Near the critical angle of the air gap the recurrence's 0/0 point is avoided; results are
    // finite and close to the smooth ones on the evanescent side.
    for k in 1..=20 {
        let th = critical + 1e-9 * k as f64;
        let c = th.to_radians().cos();
        let (a, b) = (s.kr(c), sm.evaluate(c).r());
        assert!((a - b).abs() <= 1e-6, "θ = {th}: {a} vs {b}");
    }
}

#[test]
fn absorbing_medium_above_the_rough_interface_is_an_error() {
    let st = Stack::with_ambient_index(1.0, vec![Layer::new(mat(0.05, 3.3), 5.0)], mat(1.0, 6.9))
        .unwrap();
    let err = st
        .clone()
        .with_roughness(Roughness::new(10.0, 300.0).unwrap())
        .unwrap_err();
    assert!(err.to_string().contains("transparent"), "{err}");
    // Building a RoughSample from a smooth sample with a roughness checks it too.
    let sampled = st.sample(550.0).unwrap();
    let err = RoughSample::new(&sampled, &Roughness::new(10.0, 300.0).unwrap()).unwrap_err();
    assert!(err.to_string().contains("transparent"), "{err}");
}

#[test]
fn plan_matches_per_wavelength_samples() {
    let st = rough(teapot(), 50.0, 300.0);
    let w: Vec<f64> = (0..41).map(|i| 380.0 + 10.0 * i as f64).collect();
    let plan = RoughPlan::new(&st, &w).unwrap();
    assert_eq!(plan.len(), 41);
    let (mut kr, mut kd) = (vec![0.0; 41], vec![0.0; 41]);
    plan.kr_into(0.8, &mut kr);
    plan.kd_into(0.8, 0.6, -0.5, DiffuseForm::Reciprocal, &mut kd);
    for (i, &wl) in w.iter().enumerate() {
        let s = sample(&st, wl);
        assert_eq!(kr[i], s.kr(0.8));
        assert_eq!(kd[i], s.kd(0.8, 0.6, -0.5, DiffuseForm::Reciprocal));
    }
    // Degree helpers at the edges agree with the cosine calls.
    let s = sample(&st, 550.0);
    assert_eq!(
        s.kd_degrees(30.0, 40.0, 180.0, DiffuseForm::default()),
        s.kd(
            30f64.to_radians().cos(),
            40f64.to_radians().cos(),
            -1.0,
            DiffuseForm::Reciprocal
        )
    );
    assert_eq!(DiffuseForm::default(), DiffuseForm::Reciprocal);
}

/// The white furnace of issue 5 at λ = 550 nm, τ = 300 nm, no uniform diffuse term, with the
/// graded product Gauss–Legendre rule of `rough::albedo` at 12 points per panel (10 polar panels
/// toward 90°, 6 azimuth panels toward the mirror direction). Its error on the most oscillatory
/// integrand is below 1e-3 (`quadrature_error_is_small`; the example measures ≤ 5e-5 between 16 and
/// 32 points); the tightest margin asserted here is 0.99 − 0.9844 = 0.0056 (Teapot,
/// energy-consistent, σ₀ = 25 nm, 0°, docs/rough.md).
#[test]
fn white_furnace() {
    const POINTS: usize = 12;
    let angles = [0.0f64, 30.0, 60.0, 80.0];
    for sigma0 in [25.0, 50.0] {
        for st in [bare(1.0, 6.9), bare(1.5, 0.0)] {
            let s = sample(&rough(st, sigma0, 300.0), 550.0);
            for th in angles {
                let c = th.to_radians().cos();
                let a = s.directional_albedo(c, DiffuseForm::Reciprocal, POINTS);
                assert_eq!(a.specular, s.kr(c));
                assert_eq!(a.total(), a.specular + a.diffuse);
                assert!(
                    a.total() <= 0.99,
                    "bare σ0={sigma0} θ={th}: A = {}",
                    a.total()
                );
                assert!(a.diffuse > 0.0);
            }
        }
        let s = sample(&rough(teapot(), sigma0, 300.0), 550.0);
        let mut literal_max: f64 = 0.0;
        for th in angles {
            let c = th.to_radians().cos();
            for form in [DiffuseForm::EnergyConsistent, DiffuseForm::Reciprocal] {
                let DirectionalAlbedo {
                    specular: kr,
                    diffuse: d,
                } = s.directional_albedo(c, form, POINTS);
                assert!(
                    kr + d <= 0.99,
                    "Teapot {form:?} σ0={sigma0} θ={th}: A = {}",
                    kr + d
                );
            }
            let literal = s.directional_albedo(c, DiffuseForm::PaperEq17, POINTS);
            literal_max = literal_max.max(literal.total());
        }
        // The literal Eq. 17 exceeds 1 (docs/rough.md: up to 1.98 at σ0 = 50 nm).
        assert!(literal_max > 1.4, "σ0={sigma0}: literal max {literal_max}");
        // He–Torrance itself exceeds a perfect reflector's albedo of 1 by about 1% at 60°.
        let ht = HeTorrance::new(sigma0, 300.0, 1.0, Complex64::new(1.0, 6.9), 550.0).unwrap();
        let c = 60f64.to_radians().cos();
        let a = ht.specular_attenuation(c).powi(2)
            + hemisphere_cosine_integral(
                |ci, cp| ht.directional_diffuse_perfect_reflector(c, ci, cp),
                POINTS,
            );
        assert!(
            a > 1.005 && a < 1.02,
            "perfect reflector σ0={sigma0}: A(60°) = {a}"
        );
    }
}

#[test]
fn quadrature_error_is_small() {
    // The most oscillatory integrand of the furnace: the reciprocal form on the Teapot, σ₀ = 25 nm.
    let s = sample(&rough(teapot(), 25.0, 300.0), 550.0);
    let a = s
        .directional_albedo(0.866, DiffuseForm::Reciprocal, 12)
        .diffuse;
    let b = s
        .directional_albedo(0.866, DiffuseForm::Reciprocal, 24)
        .diffuse;
    assert!((a - b).abs() < 1e-3, "{a} vs {b}");
    // (Gauss–Legendre's own exactness: the unit test in src/rough/albedo.rs.)
    // The hemisphere rule integrates cos θ dω to π.
    assert!((hemisphere_cosine_integral(|_, _| 1.0, 8) - std::f64::consts::PI).abs() < 1e-13);
}

/// `eval --cases` rough lines (examples/eval.rs): k_r and k_d in the three forms, matching the
/// library, and clear errors.
#[cfg(feature = "serde")]
#[path = "../examples/eval.rs"]
#[allow(dead_code)]
mod eval;

#[cfg(feature = "serde")]
mod eval_cases {
    use super::*;

    fn run_cases(stdin: &str) -> (u8, Vec<serde_json::Value>, String) {
        let args = vec!["--cases".to_string(), "-".to_string()];
        let mut input = std::io::Cursor::new(stdin.as_bytes().to_vec());
        let mut out = Vec::new();
        let status = eval::run(&args, &mut input, &mut out).expect("valid command line");
        let text = String::from_utf8(out).unwrap();
        let lines = text
            .lines()
            .map(|l| serde_json::from_str(l).expect("each output line is JSON"))
            .collect();
        (status, lines, text)
    }

    const TEAPOT_ROUGH: &str = r#"{"ambient": 1.0, "layers": [{"material": {"n": 1.4, "k": 0.0}, "thickness_nm": 1000}, {"material": {"n": 0.05, "k": 3.3}, "thickness_nm": 5}, {"material": {"n": 1.4, "k": 0.0}, "thickness_nm": 1000}], "substrate": {"n": 1.0, "k": 6.9}, "roughness": {"rms_height_nm": 50, "correlation_length_nm": 300}}"#;

    #[test]
    fn rough_lines_print_kr_and_the_three_kd_forms() {
        let input = format!(
            "{{\"stack\": {TEAPOT_ROUGH}, \"light_angle_deg\": 30, \"view_angle_deg\": 40, \"azimuth_deg\": 180, \"wavelength_nm\": 550}}\n\
             {{\"stack\": {TEAPOT_ROUGH}, \"angle_deg\": 40, \"wavelength_nm\": 550}}\n"
        );
        let (status, lines, text) = run_cases(&input);
        assert_eq!(status, 0, "{lines:?}");
        let s = sample(&rough(teapot(), 50.0, 300.0), 550.0);
        let (cl, ci) = (30f64.to_radians().cos(), 40f64.to_radians().cos());
        let obj = lines[0].as_object().unwrap();
        assert_eq!(obj.len(), 4);
        // The fields in the issue's order.
        let first = text.lines().next().unwrap();
        let at = |k: &str| first.find(&format!("\"{k}\":")).expect("field present");
        assert!(
            at("kr") < at("kd") && at("kd") < at("kd_energy") && at("kd_energy") < at("kd_paper")
        );
        let get = |k: &str| obj[k].as_f64().unwrap();
        assert_eq!(get("kr"), s.kr(ci));
        assert_eq!(
            get("kd"),
            s.kd(cl, ci, 180f64.to_radians().cos(), DiffuseForm::Reciprocal)
        );
        assert_eq!(
            get("kd_energy"),
            s.kd(cl, ci, -1.0, DiffuseForm::EnergyConsistent)
        );
        assert_eq!(get("kd_paper"), s.kd(cl, ci, -1.0, DiffuseForm::PaperEq17));
        assert!(get("kd") > 0.0 && get("kd_paper") > get("kd"));
        // The smooth line still prints R, T, A.
        assert!(lines[1].get("R").is_some() && lines[1].get("kr").is_none());
    }

    #[test]
    fn rough_lines_report_clear_errors() {
        let absorbing = r#"{"ambient": 1.0, "layers": [{"material": {"n": 0.05, "k": 3.3}, "thickness_nm": 5}], "substrate": {"n": 1.0, "k": 6.9}, "roughness": {"rms_height_nm": 50, "correlation_length_nm": 300}}"#;
        let input = format!(
            "{{\"stack\": {TEAPOT_ROUGH}, \"light_angle_deg\": 30, \"view_angle_deg\": 40, \"wavelength_nm\": 550}}\n\
             {{\"stack\": {TEAPOT_ROUGH}, \"light_angle_deg\": 30, \"view_angle_deg\": 95, \"azimuth_deg\": 0, \"wavelength_nm\": 550}}\n\
             {{\"stack\": {TEAPOT_ROUGH}, \"angle_deg\": 10, \"light_angle_deg\": 30, \"view_angle_deg\": 40, \"azimuth_deg\": 0, \"wavelength_nm\": 550}}\n\
             {{\"stack\": {absorbing}, \"light_angle_deg\": 30, \"view_angle_deg\": 40, \"azimuth_deg\": 0, \"wavelength_nm\": 550}}\n"
        );
        let (status, lines, _) = run_cases(&input);
        assert_eq!(status, 1);
        let err = |i: usize| lines[i]["error"].as_str().unwrap_or_default().to_string();
        assert!(
            err(0).contains("line 1") && err(0).contains("azimuth_deg"),
            "{}",
            err(0)
        );
        assert!(
            err(1).contains("view_angle_deg") && err(1).contains("0..=90"),
            "{}",
            err(1)
        );
        assert!(err(2).contains("unknown field 'angle_deg'"), "{}", err(2));
        assert!(err(3).contains("transparent"), "{}", err(3));
    }
}

/// Cosines leaning toward the hard cases: exact grazing, near grazing, normal, and anything between.
fn cosine_strategy() -> impl proptest::strategy::Strategy<Value = f64> {
    use proptest::prelude::*;
    prop_oneof![
        Just(0.0),
        Just(1.0),
        (-12.0f64..0.0).prop_map(|e| 10f64.powf(e)),
        0.0f64..=1.0,
    ]
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]
    /// Random directions, roughness and wavelengths on the Teapot: finite, non-negative, k_r ≤ 1,
    /// and the default form reciprocal to 1e-12.
    #[test]
    fn random_directions_are_finite_and_reciprocal(
        cl in cosine_strategy(),
        ci in cosine_strategy(),
        cp in -1.0f64..=1.0,
        sigma0 in proptest::prop_oneof![proptest::prelude::Just(0.0), 1e-3f64..1000.0],
        tau in 10.0f64..1e4,
        w in 380.0f64..780.0,
    ) {
        let s = sample(&rough(teapot(), sigma0, tau), w);
        let kr = s.kr(cl);
        proptest::prop_assert!(kr.is_finite() && (0.0..=1.0).contains(&kr));
        let t = s.diffuse_terms(cl, ci, cp);
        for form in FORMS {
            let d = t.get(form);
            proptest::prop_assert!(d.s.is_finite() && d.p.is_finite() && d.s >= 0.0 && d.p >= 0.0);
        }
        let a = t.reciprocal.unpolarized();
        let b = s.kd(ci, cl, cp, DiffuseForm::Reciprocal);
        proptest::prop_assert!((a - b).abs() <= 1e-12 * a.max(b), "{} vs {}", a, b);
    }
}
