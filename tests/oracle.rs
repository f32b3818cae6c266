//! An independent oracle: the 2×2 characteristic (Abelès) matrix method in f64, written here
//! separately from the crate, against the γ/τ recurrence of Eqs. 1–4 on seeded random stacks.
//!
//! # The oracle
//! In a medium of index ñ, with Snell invariant s = n₀ sin θ₀, q = √(ñ² − s²) on the branch
//! Im q ≥ 0 (Re q ≥ 0 when Im q = 0), evaluated as √((ñ − n₀)(ñ + n₀) + q₀²) with
//! q₀ = n₀ cos θ₀ (s itself is never formed), and the admittance is Y = q (s) or Y = q/ñ² (p). The pair
//! (U, V) = (A + B, Y(A − B)) of forward/backward amplitudes is continuous at boundaries (U is E_y
//! for s and H_y for p), and layer j carries it from its bottom to its top by
//! M_j = [[cos β, −i sin β / Y], [−i Y sin β, cos β]], β = 2π q d/λ. With (u, v) = M₁⋯M_N (1, Y_B)
//! and D = Y₀u + v: r = (Y₀u − v)/D, and the transmittance into the substrate is
//! T = 4 Y₀ Re(Y_B)/|D|² (the same flux as DESIGN.md's T_s = Re q_B/q₀ |τ_s|² and
//! T_p = Re(q_B ñ_B*/ñ_B)/q₀ |τ_p|², rewritten so that it needs no τ and is 0 at q₀ = 0).
//!
//! # Conditioning criterion
//! Forming the product P_j = P_{j−1}M_j top-down commits a rounding error of about
//! ε‖P_{j−1}‖‖M_j‖, which the remaining layers carry to (u, v) through w_j = M_{j+1}⋯M_N (1, Y_B);
//! so (u, v) is accurate to about ε·E with E = ‖(u, v)‖ + Σ_j ‖P_{j−1}‖‖M_j‖‖w_j‖ (max norms),
//! and r and T, which divide by D, to about 8ε·κ with κ = (1 + |Y₀|)·E/|D|, per polarization. A
//! sample is compared only when κ ≤ [`MAX_CONDITION`] for both polarizations, so that the oracle's
//! own error is below about 8ε·1e3 ≈ 1e-12. Skipped are samples where D is a small difference of
//! large terms (e.g. index-matched media near grazing incidence, evanescent waves between
//! dense media); opaque layers are *not* skipped by this: their growing mode dominates D as well
//! as the entries, and the method stays accurate. The recurrence has no such limitation
//! (|e^{2iβ}| ≤ 1); such regimes are checked in `tests/reference.rs`. The number of skipped samples
//! is printed and at least [`MIN_COMPARED`] must be compared.

use multifilm::{Complex64, Layer, Material, Stack};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Samples whose oracle condition number κ exceeds this are skipped (see the module docs); with
/// 1e3, 375 of the 20,000 samples are skipped.
const MAX_CONDITION: f64 = 1e3;
/// Random stacks drawn (one angle and wavelength each).
const STACKS: usize = 20_000;
/// At least this many must be well conditioned and compared.
const MIN_COMPARED: usize = 10_000;
/// Tolerance in R and T (absolute), issue 2.
const TOLERANCE: f64 = 1e-12;

const METALS: [(f64, f64); 6] = [
    (0.05, 3.3),
    (1.0, 6.9),
    (0.05, 4.2),
    (0.13, 3.0),
    (1.2, 7.0),
    (0.27, 2.9),
];

/// √z with Im ≥ 0, and Re ≥ 0 when Im = 0.
fn sqrt_upper(z: Complex64) -> Complex64 {
    let w = z.sqrt();
    if w.im < 0.0 || (w.im == 0.0 && w.re < 0.0) {
        -w
    } else {
        w
    }
}

type Mat = [[Complex64; 2]; 2];

fn mat_mul(a: &Mat, b: &Mat) -> Mat {
    let mut c = [[Complex64::new(0.0, 0.0); 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j];
        }
    }
    c
}

fn norm_inf(m: &Mat) -> f64 {
    (m[0][0].norm() + m[0][1].norm()).max(m[1][0].norm() + m[1][1].norm())
}

/// What the oracle gives for one polarization.
struct OracleResult {
    r: f64,
    t: f64,
    condition: f64,
}

/// The Abelès matrix method for one polarization (`p = false` for s).
fn abeles(
    n0: f64,
    layers: &[(Complex64, f64)],
    sub: Complex64,
    cos_theta: f64,
    wavelength_nm: f64,
    p: bool,
) -> OracleResult {
    let i = Complex64::new(0.0, 1.0);
    // q² = ñ² − s² = (ñ² − n₀²) + q₀², which never rounds s (exact for media matched to n₀).
    let q0 = n0 * cos_theta;
    let q_of = |n: Complex64| sqrt_upper((n - n0) * (n + n0) + q0 * q0);
    let y_of = |n: Complex64| if p { q_of(n) / (n * n) } else { q_of(n) };
    let y0 = if p { cos_theta / n0 } else { n0 * cos_theta };
    let mats: Vec<Mat> = layers
        .iter()
        .map(|&(n, d)| {
            let q = q_of(n);
            let y = y_of(n);
            let k0d = 2.0 * std::f64::consts::PI * d / wavelength_nm;
            let beta = q * k0d;
            let (sin, cos) = (beta.sin(), beta.cos());
            // sin β / Y; at q = 0 exactly its limit k₀d (times ñ² for p).
            let sin_over_y = if q == Complex64::new(0.0, 0.0) {
                let k0d = Complex64::new(k0d, 0.0);
                if p { k0d * n * n } else { k0d }
            } else {
                sin / y
            };
            [[cos, -i * sin_over_y], [-i * y * sin, cos]]
        })
        .collect();
    let y_sub = y_of(sub);
    // The answer: the product M₁⋯M_N formed top-down, applied to (1, Y_B).
    let mut total: Mat = [
        [Complex64::new(1.0, 0.0), Complex64::new(0.0, 0.0)],
        [Complex64::new(0.0, 0.0), Complex64::new(1.0, 0.0)],
    ];
    // Rounding estimate: forming P_j = P_{j−1}M_j commits ~ε‖P_{j−1}‖‖M_j‖, carried to (u, v) by
    // w_j = M_{j+1}⋯M_N (1, Y_B); so the error in (u, v) is ~ε·Σ_j ‖P_{j−1}‖‖M_j‖‖w_j‖.
    let mut suffix = vec![[Complex64::new(1.0, 0.0), y_sub]; mats.len() + 1];
    for j in (0..mats.len()).rev() {
        let m = &mats[j];
        let w = suffix[j + 1];
        suffix[j] = [
            m[0][0] * w[0] + m[0][1] * w[1],
            m[1][0] * w[0] + m[1][1] * w[1],
        ];
    }
    let vec_norm = |w: &[Complex64; 2]| w[0].norm().max(w[1].norm());
    let mut error_scale = vec_norm(&suffix[0]);
    for (j, m) in mats.iter().enumerate() {
        error_scale += norm_inf(&total) * norm_inf(m) * vec_norm(&suffix[j + 1]);
        total = mat_mul(&total, m);
    }
    let u = total[0][0] + total[0][1] * y_sub;
    let v = total[1][0] + total[1][1] * y_sub;
    let den = y0 * u + v;
    let r = (y0 * u - v) / den;
    let t = 4.0 * y0 * y_sub.re / den.norm_sqr();
    OracleResult {
        r: r.norm_sqr(),
        t,
        condition: (1.0 + y0.abs()) * error_scale / den.norm(),
    }
}

fn random_index(rng: &mut ChaCha8Rng, metal: bool) -> (f64, f64) {
    if metal {
        if rng.gen_bool(0.6) {
            METALS[rng.gen_range(0..METALS.len())]
        } else {
            (rng.gen_range(0.02..3.0), rng.gen_range(0.5..9.0))
        }
    } else {
        let n = if rng.gen_bool(0.3) {
            [1.0, 1.33, 1.38, 1.46, 1.52, 2.3][rng.gen_range(0..6)]
        } else {
            rng.gen_range(1.0..3.5)
        };
        let k = match rng.gen_range(0..10) {
            0 | 1 => rng.gen_range(0.0..0.1),
            2 => 10f64.powf(rng.gen_range(-9.0..-2.0)),
            _ => 0.0,
        };
        (n, k)
    }
}

fn random_thickness(rng: &mut ChaCha8Rng, metal: bool) -> f64 {
    let u: f64 = rng.r#gen();
    match (metal, u) {
        (_, u) if u < 0.05 => 0.0,
        (true, u) if u < 0.85 => 10f64.powf(rng.gen_range(-2.0..1.7)),
        (false, u) if u < 0.35 => 10f64.powf(rng.gen_range(-2.0..2.5)),
        _ => rng.gen_range(0.0..2000.0),
    }
}

fn random_cos(rng: &mut ChaCha8Rng) -> f64 {
    match rng.gen_range(0..100) {
        0..=4 => 0.0,
        5..=7 => 1.0,
        8..=17 => 10f64.powf(rng.gen_range(-9.0..-2.0)),
        _ => rng.r#gen(),
    }
}

#[test]
fn recurrence_agrees_with_the_abeles_matrix_method() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x0abe_1e55);
    let (mut compared, mut skipped) = (0usize, 0usize);
    let (mut max_r, mut max_t) = (0.0f64, 0.0f64);
    let mut worst = String::new();
    let mut failures = Vec::new();
    let mut layer_counts = [0usize; 21];
    for sample in 0..STACKS {
        let n0 = [1.0, 1.0, 1.0, 1.33, 1.5, rng.gen_range(1.0..2.0)][rng.gen_range(0..6)];
        let count = rng.gen_range(0..=20);
        let layers: Vec<(Complex64, f64)> = (0..count)
            .map(|_| {
                let metal = rng.gen_bool(0.25);
                let (n, k) = random_index(&mut rng, metal);
                (Complex64::new(n, k), random_thickness(&mut rng, metal))
            })
            .collect();
        let metal_substrate = rng.gen_bool(0.4);
        let (sn, sk) = random_index(&mut rng, metal_substrate);
        let sub = Complex64::new(sn, sk);
        let cos_theta = random_cos(&mut rng);
        let wavelength_nm = if rng.gen_bool(0.1) {
            rng.gen_range(200.0..2000.0)
        } else {
            rng.gen_range(380.0..780.0)
        };

        let os = abeles(n0, &layers, sub, cos_theta, wavelength_nm, false);
        let op = abeles(n0, &layers, sub, cos_theta, wavelength_nm, true);
        if !(os.condition <= MAX_CONDITION && op.condition <= MAX_CONDITION) {
            skipped += 1;
            continue;
        }
        let stack = Stack::with_ambient_index(
            n0,
            layers
                .iter()
                .map(|&(n, d)| Layer::new(Material::constant(n.re, n.im).unwrap(), d))
                .collect(),
            Material::constant(sub.re, sub.im).unwrap(),
        )
        .unwrap();
        let got = stack.sample(wavelength_nm).unwrap().evaluate(cos_theta);
        let er = (got.reflectance.s - os.r)
            .abs()
            .max((got.reflectance.p - op.r).abs());
        let et = (got.transmittance.s - os.t)
            .abs()
            .max((got.transmittance.p - op.t).abs());
        let finite = [
            got.reflectance.s,
            got.reflectance.p,
            got.transmittance.s,
            got.transmittance.p,
        ]
        .iter()
        .all(|x| x.is_finite());
        compared += 1;
        layer_counts[count] += 1;
        if er.max(et) > max_r.max(max_t) {
            worst = format!(
                "sample {sample}: n0 {n0}, {count} layers, cos θ {cos_theta}, λ {wavelength_nm} nm"
            );
        }
        max_r = max_r.max(er);
        max_t = max_t.max(et);
        if !finite || er > TOLERANCE || et > TOLERANCE {
            failures.push(format!(
                "sample {sample}: n0 {n0}, layers {layers:?}, substrate {sub}, cos θ {cos_theta}, λ {wavelength_nm}: \
                 recurrence R {:?} T {:?}, oracle R ({}, {}) T ({}, {})",
                got.reflectance, got.transmittance, os.r, op.r, os.t, op.t
            ));
        }
    }
    println!(
        "Abelès oracle: {compared} stacks compared, {skipped} skipped (condition > {MAX_CONDITION:e}); \
         max |ΔR| = {max_r:.3e}, max |ΔT| = {max_t:.3e} (worst: {worst})"
    );
    println!("compared stacks per layer count 0..=20: {layer_counts:?}");
    assert!(
        failures.is_empty(),
        "{} disagreements:\n{}",
        failures.len(),
        failures.join("\n")
    );
    assert!(
        compared >= MIN_COMPARED,
        "only {compared} well-conditioned stacks compared (need {MIN_COMPARED})"
    );
    assert!(
        layer_counts.iter().all(|&c| c > 0),
        "every layer count 0..=20 must be represented: {layer_counts:?}"
    );
}
