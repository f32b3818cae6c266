//! Regressions found by the fuzz targets of `fuzz/` (issue 16): each test replays the failing
//! input through the public API, so CI keeps it fixed without running the fuzzer. The target and
//! the invariant that caught each one are named in its doc comment; `docs/robustness.md` lists
//! them all. Tests marked `#[ignore]` replay failures whose fix belongs in code another session
//! owns; they pass once it lands.

use multifilm::{Layer, Material, Stack};

fn bare(n0: f64, substrate: (f64, f64)) -> Stack {
    let sub = Material::constant(substrate.0, substrate.1).unwrap();
    Stack::with_ambient_index(n0, vec![], sub).unwrap()
}

/// `evaluate`, lossless R + T = 1: a substrate of n = f64::MIN_POSITIVE gave R_p = T_p = 0 (ñ²
/// underflows in the p polarization). Such an index is now an error; n = 1e-6 (the smallest
/// accepted) still conserves energy.
#[test]
fn an_index_whose_square_underflows_is_an_error() {
    let err = Material::constant(2.2250738585072014e-308, 0.0).unwrap_err();
    assert!(
        err.to_string().contains("below the supported magnitude"),
        "{err}"
    );
    let stack = bare(1.0, (1e-6, 0.0));
    for c in [1.0, 0.5, 1e-3] {
        let r = stack.sample(550.0).unwrap().evaluate(c);
        for (rr, tt) in [
            (r.reflectance.s, r.transmittance.s),
            (r.reflectance.p, r.transmittance.p),
        ] {
            assert!((rr + tt - 1.0).abs() <= 1e-12, "cos {c}: R {rr} T {tt}");
        }
    }
    // A table or formula that reaches such an index is an error where it is sampled.
    let table = Material::table("t", &[[400.0, 1e-7, 0.0], [600.0, 1.5, 0.0]]).unwrap();
    assert!(table.index_at(400.0).is_err());
    assert!(table.index_at(599.0).is_ok());
}

/// `evaluate`, every output finite: a wavelength of 2.946497e-317 nm (subnormal) gave NaN (2π/λ
/// overflows). Wavelengths outside 1e-3..=1e9 nm are now an error, naming the range.
#[test]
fn a_wavelength_whose_wavenumber_overflows_is_an_error() {
    let stack = Stack::with_ambient_index(
        1.0,
        vec![Layer::new(Material::constant(1.0, 0.0).unwrap(), 0.0)],
        Material::constant(1.0, 0.0).unwrap(),
    )
    .unwrap();
    for w in [2.946497e-317, 1.265e-321, 1e-4, 2e9, f64::MAX] {
        let e = stack.sample(w).unwrap_err();
        assert!(
            matches!(e, multifilm::Error::InvalidWavelength { .. }),
            "{w}: {e:?}"
        );
        assert!(e.to_string().contains("within 0.001-1e9 nm"), "{e}");
    }
    for w in [1e-3, 1e9] {
        let r = stack.sample(w).unwrap().evaluate(1.0);
        assert!(
            r.r().is_finite() && (r.r() + r.t() - 1.0).abs() <= 1e-12,
            "{w}: {r:?}"
        );
    }
}

/// `evaluate`, lossless R + T = 1: at exactly cos θ₀ = 0 a stack whose media all have the ambient
/// index gives R = T = 0 (the flux convention T = 0 at q₀ = 0), not its limit R = 0, T = 1.
/// Where: `SampledStack::response_from` (src/recurrence.rs) sets the flux factor to 0 at q₀ = 0;
/// for a substrate of the ambient index q_B = q₀ exactly, so the factor is 1.
#[test]
#[ignore = "fixed on main by the lead"]
fn grazing_on_a_matched_stack_conserves_energy() {
    let stack = bare(1.0, (1.0, 0.0));
    let r = stack.sample(202.66778292196517).unwrap().evaluate(0.0);
    assert!((r.r() + r.t() - 1.0).abs() <= 1e-10, "{r:?}");
}

/// `evaluate`, every output finite: cos θ₀ = 1.367644e-317 (subnormal) from n₀ = 0.5 into a
/// substrate of n = 1 gave T_s = NaN (Re q_B / q₀ overflows to ∞, |τ|² underflows to 0).
/// Where: `SampledStack::response_from` (src/recurrence.rs); the limit is T → 0 (T ∝ q₀).
#[test]
#[ignore = "fixed on main by the lead"]
fn subnormal_cos_theta_gives_finite_transmittance() {
    let stack = bare(0.5, (1.0, 0.0));
    let sample = stack.sample(202.66778292196517).unwrap();
    for c in [1.367644e-317, 5e-324, f64::MIN_POSITIVE / 2.0] {
        let r = sample.evaluate(c);
        assert!(r.t().is_finite() && r.r().is_finite(), "cos {c:e}: {r:?}");
        assert!((r.r() + r.t() - 1.0).abs() <= 1e-10, "cos {c:e}: {r:?}");
    }
}

/// `table_lookup`, spectrum = lookup at the wavelength nodes (documented bit for bit) and
/// "at a node the lookup returns the stored value exactly": on a uniform 400–700 nm axis of 58
/// nodes, 45 nodes have a fraction ≠ 0 (e.g. 1.8e-15) and the lookup there is not the stored
/// value; 992 of 1001 nodes on 1000–1001 nm. Where: src/table/axis.rs, `exact_node` cannot find
/// a node whose scaled coordinate (x − start)·(1/step) is an integer when the step is small
/// against |start| (one ulp of x moves it by many ulps); a fraction (u − nodes[c])·(1/step)
/// would be exactly 0 at every node.
#[test]
#[ignore = "fixed on main by the lead"]
fn lookup_at_a_node_is_the_stored_value() {
    use multifilm::table::{Channel, SpectralTable, TableSpec};
    let film = Layer::new(Material::constant(1.4, 0.0).unwrap(), 300.0);
    let stack =
        Stack::with_ambient_index(1.0, vec![film], Material::constant(1.5, 0.0).unwrap()).unwrap();
    for (lo, hi, n) in [(400.0, 700.0, 58usize), (1000.0, 1001.0, 1001)] {
        let spec = TableSpec::reflectance()
            .with_wavelength_range_nm(lo, hi)
            .with_nodes(3, n);
        let table: SpectralTable<f64> = SpectralTable::build(&stack, &spec).unwrap();
        let plane = table.plane(Channel::R).unwrap();
        let mut spectrum = vec![0.0; n];
        plane.lookup_spectrum_into(0.6, &mut spectrum);
        for (j, &w) in table.wavelength_axis().nodes().iter().enumerate() {
            assert_eq!(
                table.wavelength_axis().locate(w).1 % 1.0,
                0.0,
                "{lo}-{hi}: node {j}"
            );
            assert_eq!(
                plane.lookup(1.0, w),
                table.values()[2 * n + j],
                "{lo}-{hi}: node {j}"
            );
            assert_eq!(spectrum[j], plane.lookup(0.6, w), "{lo}-{hi}: node {j}");
        }
    }
}
