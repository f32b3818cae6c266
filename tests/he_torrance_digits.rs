//! The last digits of the rough model (issue 16, item 5): the He–Torrance directional-diffuse
//! BRDF ρ_dd at correlation length τ = 1 mm, σ₀ = 25 nm, within 0.01° of the mirror direction
//! (where k_d ~ 10⁶ sr⁻¹), against 40-digit mpmath values
//! (`tools/reference/he_torrance_reference.py` → `tests/data/he_torrance_reference.rs`, bare
//! aluminium in air, so k_d = ρ_dd). Each reference case comes twice: with the directions as the
//! f64 cosines `HeTorrance::directional_diffuse` takes, and as the f64 angles in degrees that
//! `directional_diffuse_degrees` and `RoughSample::kd_degrees` take; the table also holds the
//! input spread (the largest relative change of ρ_dd when one input moves by one ulp).
//! `docs/rough.md`, "The last digits", has the conditioning argument.

#[path = "data/he_torrance_reference.rs"]
#[allow(clippy::approx_constant)]
mod reference;

use multifilm::Complex64;
use multifilm::rough::{DiffuseForm, HeTorrance, RoughSample};
use multifilm::{Material, Roughness, Stack};
use reference::HE_TORRANCE_REFERENCE;

fn interface(p: &[f64; 6]) -> HeTorrance {
    HeTorrance::new(p[0], p[1], p[3], Complex64::new(p[4], p[5]), p[2]).unwrap()
}

/// The reference cases of one kind: (directions, parameters, ρ_dd, input spread).
fn cases(kind: &str) -> impl Iterator<Item = ([f64; 3], [f64; 6], f64, f64)> + '_ {
    HE_TORRANCE_REFERENCE
        .iter()
        .filter(move |c| c.0 == kind)
        .map(|&(_, x, p, want, spread)| (x, p, want.parse().unwrap(), spread))
}

/// From cosines, near the mirror direction one ulp of an input moves ρ_dd by up to 1e-8 relative
/// (the spread column), so no f64 evaluation from cosines can promise better than ~1e-9 there;
/// this one is within 1e-12 (measured 3.8e-13) of the reference on every case.
#[test]
fn from_cosines_rho_dd_is_far_inside_its_conditioning() {
    let mut worst: f64 = 0.0;
    for (x, p, want, spread) in cases("cos") {
        let got = interface(&p).directional_diffuse(x[0], x[1], x[2]);
        let rel = (got / want - 1.0).abs();
        worst = worst.max(rel);
        assert!(
            rel <= 1e-12,
            "{x:?} {p:?}: {got} vs {want}, {rel:e} (spread {spread:e})"
        );
    }
    // The conditioning claim itself, from the reference alone: near the mirror at τ = 1 mm the
    // spread of cosine inputs is ≥ 1e-9.
    let near_mirror = cases("cos").filter(|(x, p, _, _)| p[1] == 1e6 && x[2] < -0.999);
    for (x, _, _, spread) in near_mirror {
        assert!(spread >= 1e-9, "{x:?}: spread {spread:e}");
    }
    eprintln!("from cosines: worst relative error {worst:e}");
}

/// From angles in degrees the spread is 3e-16 … 5e-12 and `directional_diffuse_degrees` is
/// within 1e-14 (measured 1.0e-15) of the reference on every case: the issue asks for 1e-10.
#[test]
fn from_degrees_rho_dd_keeps_its_digits() {
    let mut worst: f64 = 0.0;
    for (x, p, want, spread) in cases("deg") {
        let got = interface(&p).directional_diffuse_degrees(x[0], x[1], x[2]);
        let rel = (got / want - 1.0).abs();
        worst = worst.max(rel);
        assert!(
            rel <= 1e-14,
            "{x:?} {p:?}: {got} vs {want}, {rel:e} (spread {spread:e})"
        );
    }
    eprintln!("from degrees: worst relative error {worst:e}");
}

/// The degrees path and the cosine path agree where the cosines carry the digits (away from
/// the mirror direction), and its edge cases: NaN polar angles are grazing (ρ_dd = 0), NaN and
/// infinite azimuths count as 0°, angles beyond the ranges clamp.
#[test]
fn degrees_path_edge_cases() {
    let ht = interface(&[25.0, 300.0, 550.0, 1.0, 1.0, 6.9]);
    for (l, i, phi) in [(10.0, 20.0, 30.0), (0.0, 45.0, 180.0), (60.0, 70.0, 300.0)] {
        let c = |d: f64| d.to_radians().cos();
        let a = ht.directional_diffuse_degrees(l, i, phi);
        let b = ht.directional_diffuse(c(l), c(i), c(phi));
        assert!(
            (a / b - 1.0).abs() <= 1e-13,
            "({l}, {i}, {phi}): {a} vs {b}"
        );
    }
    assert_eq!(ht.directional_diffuse_degrees(f64::NAN, 10.0, 180.0), 0.0);
    assert_eq!(ht.directional_diffuse_degrees(90.0, 10.0, 180.0), 0.0);
    let zero = ht.directional_diffuse_degrees(20.0, 30.0, 0.0);
    assert_eq!(ht.directional_diffuse_degrees(20.0, 30.0, f64::NAN), zero);
    assert_eq!(
        ht.directional_diffuse_degrees(20.0, 30.0, f64::INFINITY),
        zero
    );
    assert_eq!(ht.directional_diffuse_degrees(20.0, 30.0, 720.0), zero);
    let at = ht.directional_diffuse_degrees(20.0, 30.0, 150.0);
    assert_eq!(ht.directional_diffuse_degrees(20.0, 30.0, -210.0), at);
    assert_eq!(
        ht.directional_diffuse_degrees(-5.0, 30.0, 150.0),
        ht.directional_diffuse_degrees(0.0, 30.0, 150.0)
    );
}

/// `RoughSample::kd_degrees` keeps the digits as `HeTorrance::directional_diffuse_degrees` does
/// (issue 16's known bug: it converted the angles to cosines first and was up to 3.3e-9 relative
/// off here, 610× to 8.6e6× the spread of its inputs). Fixed in src/rough.rs: |h_xy|² of the seed
/// comes from the angles (`he_torrance::sine_difference_deg`, `one_plus_cos_deg`, `hxy2_of`, times
/// Snell's n₀/n_N) into `HeTorrance::unit_from_hxy2`: within 1e-14 (measured 1.0e-15); the issue
/// asks for 1e-10.
#[test]
fn kd_degrees_keeps_its_digits() {
    let mut worst: f64 = 0.0;
    for (x, p, want, spread) in cases("deg") {
        let sub = Material::constant(p[4], p[5]).unwrap();
        let stack = Stack::with_ambient_index(p[3], vec![], sub)
            .unwrap()
            .with_roughness(Roughness::new(p[0], p[1]).unwrap())
            .unwrap();
        let sample = RoughSample::from_stack(&stack, p[2]).unwrap();
        let got = sample.kd_degrees(x[0], x[1], x[2], DiffuseForm::Reciprocal);
        let rel = (got / want - 1.0).abs();
        worst = worst.max(rel);
        assert!(rel <= 1e-14, "{x:?}: {rel:e} (spread {spread:e})");
    }
    eprintln!("kd_degrees: worst relative error {worst:e}");
}
