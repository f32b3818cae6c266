//! The R-only path, `SampledStack::reflectance`, forms no transmission amplitude τ; its R must
//! still be the R of the full `SampledStack::evaluate` bit for bit (γ is the same arithmetic in
//! both, paper Eqs. 1–3). Checked on seeded random stacks that lean toward the hard cases:
//! singular layers (ñ_j ≈ n₀ sin θ₀, evaluated by the characteristic matrix), runs of them,
//! grazing and exactly-grazing incidence, absorbing and metallic layers, zero-thickness and
//! index-matched layers, thick opaque layers, dense ambient media, and out-of-range cosines.
//!
//! Tolerance: none. The two results are compared by their bit patterns.

use multifilm::{Complex64, Layer, Material, SampledStack, Stack};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

type C = Complex64;

/// The smooth recurrence's singular-layer test (src/recurrence.rs): |q_j| < 0.1 |ñ_j| and
/// |Im β_j| < 20, for a layer of nonzero thickness. Recomputed here only to count how often the
/// random cases reach the characteristic-matrix path; the comparison itself does not use it.
fn is_singular(n0: f64, n: C, thickness_nm: f64, wavelength_nm: f64, cos_theta: f64) -> bool {
    if thickness_nm == 0.0 || !(0.0..=1.0).contains(&cos_theta) {
        return false;
    }
    let s = n0 * ((1.0 - cos_theta) * (1.0 + cos_theta)).sqrt();
    let q = (n * n - s * s).sqrt();
    let beta_im = (q * (2.0 * std::f64::consts::PI * thickness_nm / wavelength_nm)).im;
    q.norm_sqr() < 0.01 * n.norm_sqr() && beta_im.abs() < 20.0
}

/// A random index: dielectric, weakly absorbing, absorbing, or metallic.
fn random_index(rng: &mut ChaCha8Rng) -> C {
    match rng.gen_range(0..4) {
        0 => C::new(rng.gen_range(1.0..4.0), 0.0),
        1 => C::new(
            rng.gen_range(1.0..3.0),
            10f64.powf(rng.gen_range(-12.0..-3.0)),
        ),
        2 => C::new(rng.gen_range(1.0..3.0), rng.gen_range(0.01..2.0)),
        _ => C::new(rng.gen_range(0.05..1.0), rng.gen_range(1.0..10.0)),
    }
}

fn random_thickness_nm(rng: &mut ChaCha8Rng) -> f64 {
    match rng.gen_range(0..8) {
        0 => 0.0,
        1 => rng.gen_range(0.01..10.0),
        2 => rng.gen_range(1000.0..100_000.0),
        _ => rng.gen_range(10.0..1000.0),
    }
}

/// One random case: a stack at one wavelength, its layers as numbers, and the cosines to test.
struct Case {
    n0: f64,
    layers: Vec<(C, f64)>,
    wavelength_nm: f64,
    sample: SampledStack,
    cosines: Vec<f64>,
}

fn random_case(rng: &mut ChaCha8Rng) -> Case {
    let n0 = if rng.gen_bool(0.6) {
        1.0
    } else {
        rng.gen_range(1.0..2.5)
    };
    // The angle the singular layers of this stack are tuned to: ñ_j = n₀ sin θ₀ there (q_j = 0),
    // or nearly so (|q_j| a little under the 0.1|ñ_j| threshold), sometimes with a small k.
    let cos_singular: f64 = rng.gen_range(0.05..1.0);
    let s = n0 * ((1.0 - cos_singular) * (1.0 + cos_singular)).sqrt();
    let count = rng.gen_range(0..=10);
    let mut layers: Vec<(C, f64)> = Vec::with_capacity(count);
    for _ in 0..count {
        let n = match rng.gen_range(0..10) {
            0 | 1 => {
                let re = if rng.gen_bool(0.5) {
                    s
                } else {
                    s * (1.0 + rng.gen_range(-4e-3..4e-3))
                };
                let k = if rng.gen_bool(0.3) {
                    rng.gen_range(0.0..1e-3)
                } else {
                    0.0
                };
                C::new(re.max(0.05), k)
            }
            2 => C::new(n0, 0.0),
            3 => layers.last().map_or(C::new(n0, 0.0), |l| l.0),
            _ => random_index(rng),
        };
        layers.push((n, random_thickness_nm(rng)));
    }
    let substrate = match rng.gen_range(0..6) {
        0 => C::new(n0, 0.0),
        1 => C::new(1.5, 0.0),
        _ => random_index(rng),
    };
    let wavelength_nm = rng.gen_range(200.0..2000.0);
    let stack = Stack::with_ambient_index(
        n0,
        layers
            .iter()
            .map(|&(n, d)| Layer::new(Material::from_index(n).unwrap(), d))
            .collect(),
        Material::from_index(substrate).unwrap(),
    )
    .unwrap();
    let sample = stack.sample(wavelength_nm).unwrap();
    let mut cosines = vec![
        cos_singular,
        1.0,
        0.0,
        1e-300,
        1e-17,
        1e-9,
        1e-5,
        1e-3,
        std::f64::consts::FRAC_1_SQRT_2,
        -0.5,
        1.5,
        f64::NAN,
    ];
    cosines.extend((0..12).map(|_| rng.gen_range(0.0..1.0)));
    cosines.extend((0..4).map(|_| 10f64.powf(rng.gen_range(-12.0..-1.0))));
    Case {
        n0,
        layers,
        wavelength_nm,
        sample,
        cosines,
    }
}

#[test]
fn reflectance_equals_evaluate_bit_for_bit() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_2000);
    let (mut checked, mut singular, mut grazing, mut absorbing, mut zero_thickness) =
        (0usize, 0usize, 0usize, 0usize, 0usize);
    for case_index in 0..4000 {
        let case = random_case(&mut rng);
        if case.layers.iter().any(|l| l.0.im > 0.0) {
            absorbing += 1;
        }
        if case.layers.iter().any(|l| l.1 == 0.0) {
            zero_thickness += 1;
        }
        for &c in &case.cosines {
            let full = case.sample.evaluate(c).reflectance;
            let only = case.sample.reflectance(c);
            assert!(
                only.s.to_bits() == full.s.to_bits() && only.p.to_bits() == full.p.to_bits(),
                "case {case_index} (n₀ = {}, layers {:?}, λ = {} nm) at cos θ₀ = {c:e}: \
                 reflectance() = {only:?}, evaluate() = {full:?}",
                case.n0,
                case.layers,
                case.wavelength_nm
            );
            checked += 1;
            if case
                .layers
                .iter()
                .any(|&(n, d)| is_singular(case.n0, n, d, case.wavelength_nm, c))
            {
                singular += 1;
            }
            if (0.0..1e-3).contains(&c) {
                grazing += 1;
            }
        }
    }
    eprintln!(
        "{checked} evaluations: {singular} with a singular layer, {grazing} grazing; \
         {absorbing} stacks with absorbing layers, {zero_thickness} with zero-thickness layers"
    );
    // The generator must actually reach the hard cases it is meant to cover.
    assert_eq!(checked, 4000 * 28);
    assert!(
        singular >= 10_000,
        "only {singular} singular-layer evaluations"
    );
    assert!(grazing >= 4000 * 5, "only {grazing} grazing evaluations");
    assert!(
        absorbing >= 2000,
        "only {absorbing} stacks with absorbing layers"
    );
    assert!(
        zero_thickness >= 1000,
        "only {zero_thickness} stacks with zero-thickness layers"
    );
}

/// A fixed stack with a run of three singular layers (q = 0 exactly in the middle one at 45°),
/// under a dense ambient medium, between absorbing and zero-thickness layers: R-only equals R.
#[test]
fn reflectance_equals_evaluate_through_a_run_of_singular_layers() {
    let s = 1.5 * std::f64::consts::FRAC_1_SQRT_2;
    let m = |n: f64, k: f64| Material::constant(n, k).unwrap();
    let stack = Stack::with_ambient_index(
        1.5,
        vec![
            Layer::new(m(1.6, 0.0), 100.0),
            Layer::new(m(s * 1.001, 0.0), 40.0),
            Layer::new(m(s, 0.0), 50.0),
            Layer::new(m(0.05, 3.3), 0.0),
            Layer::new(m(s * 0.999, 1e-4), 60.0),
            Layer::new(m(0.05, 3.3), 5.0),
            Layer::new(m(1.6, 0.0), 100.0),
        ],
        m(1.52, 0.0),
    )
    .unwrap();
    for w in [380.0, 550.0, 780.0] {
        let sample = stack.sample(w).unwrap();
        for i in 0..=2000 {
            let c = std::f64::consts::FRAC_1_SQRT_2 + (i as f64 - 1000.0) * 1e-5;
            let full = sample.evaluate(c).reflectance;
            let only = sample.reflectance(c);
            assert_eq!(
                (only.s.to_bits(), only.p.to_bits()),
                (full.s.to_bits(), full.p.to_bits()),
                "λ = {w} nm, cos θ₀ = {c}"
            );
        }
    }
}
