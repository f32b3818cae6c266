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
            r.r().is_finite() && (r.r() + r.t_into_substrate() - 1.0).abs() <= 1e-12,
            "{w}: {r:?}"
        );
    }
}

/// `evaluate`, lossless R + T = 1: at exactly cos θ₀ = 0 a stack whose media all have the ambient
/// index gives R = T = 0 (the flux convention T = 0 at q₀ = 0), not its limit R = 0, T = 1.
/// Fixed: `step::energies` (src/step.rs) takes the flux factors of a substrate of the ambient's
/// index as 1 (q_B = q₀ identically), also at q₀ = 0.
#[test]
fn grazing_on_a_matched_stack_conserves_energy() {
    let stack = bare(1.0, (1.0, 0.0));
    let r = stack.sample(202.66778292196517).unwrap().evaluate(0.0);
    assert!((r.r() + r.t_into_substrate() - 1.0).abs() <= 1e-10, "{r:?}");
}

/// `evaluate`, every output finite: cos θ₀ = 1.367644e-317 (subnormal) from n₀ = 0.5 into a
/// substrate of n = 1 gave T_s = NaN, and so did cos θ₀ = 1.891312779758441e-307 from air into
/// n = 125.47890562336636 at 21575.409192725878 nm (Re q_B / q₀ overflows to ∞, |τ|²
/// underflows to 0). Where: `SampledStack::response_from` (src/recurrence.rs); the limit is
/// T → 0 (T ∝ q₀). Fixed on main by the lead's one recurrence step (issue 12).
#[test]
fn tiny_cos_theta_gives_finite_transmittance() {
    for (n0, sub, w, c) in [
        (0.5, 1.0, 202.66778292196517, 1.367644e-317),
        (0.5, 1.0, 202.66778292196517, 5e-324),
        (
            1.0,
            125.47890562336636,
            21575.409192725878,
            1.891312779758441e-307,
        ),
    ] {
        let r = bare(n0, (sub, 0.0)).sample(w).unwrap().evaluate(c);
        assert!(
            r.t_into_substrate().is_finite() && r.r().is_finite(),
            "cos {c:e}: {r:?}"
        );
        assert!(
            (r.r() + r.t_into_substrate() - 1.0).abs() <= 1e-10,
            "cos {c:e}: {r:?}"
        );
    }
}

/// `table_lookup`, spectrum = lookup at the wavelength nodes (documented bit for bit) and
/// "at a node the lookup returns the stored value exactly": on a uniform 400–700 nm axis of 58
/// nodes, 45 nodes have a fraction ≠ 0 (e.g. 1.8e-15) and the lookup there is not the stored
/// value; 992 of 1001 nodes on 1000–1001 nm. Where: src/table/axis.rs, `exact_node` cannot find
/// a node whose scaled coordinate (x − start)·(1/step) is an integer when the step is small
/// against |start| (one ulp of x moves it by many ulps). Fixed: the axis records how far its
/// nodes' scaled coordinates lie from their integers and takes fractions within twice that of 0
/// or 1 as 0 or 1 (`axis::snap_fraction`, src/table/axis.rs, and the gathers' `snap4`/`snap8`).
/// The same cause made `table_file_edit` stop on a spectrum ≠ lookup at node 500.0000000002329.
#[test]
fn lookup_at_a_node_is_the_stored_value() {
    use multifilm::table::{Channel, SpectralTable, TableSpec};
    let film = Layer::new(Material::constant(1.4, 0.0).unwrap(), 300.0);
    let stack =
        Stack::with_ambient_index(1.0, vec![film], Material::constant(1.5, 0.0).unwrap()).unwrap();
    for (lo, hi, n) in [(400.0, 700.0, 58usize), (1000.0, 1001.0, 1001)] {
        let spec = TableSpec::reflectance()
            .with_wavelength_range_nm(lo, hi)
            .with_uniform_nodes(3, n);
        let table: SpectralTable<f64> = SpectralTable::build(&stack, &spec).unwrap();
        let plane = table.plane(Channel::R).unwrap();
        let mut spectrum = vec![0.0; n];
        plane.lookup_spectrum_into(0.6, &mut spectrum);
        for (j, &w) in table.wavelength_axis().nodes().iter().enumerate() {
            assert_eq!(
                table.wavelength_axis().locate(w).fraction % 1.0,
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

/// `rough` and `colour`, every output finite and k_r = R at σ₀ = 0: a layer of f64::MAX nm gave
/// NaN colours and a rough k_r unequal to the smooth R (the phase k₀ñd overflows). Thicknesses
/// above `stack::MAX_THICKNESS_NM` = 1e9 nm are now an error; 1e9 nm still evaluates.
#[test]
fn a_thickness_whose_phase_overflows_is_an_error() {
    let layer = |d: f64| vec![Layer::new(Material::constant(1.5, 0.0).unwrap(), d)];
    let sub = || Material::constant(1.0, 1.0).unwrap();
    for d in [1.7976931348623157e308, 1.1e9] {
        let e = Stack::with_ambient_index(1.0, layer(d), sub()).unwrap_err();
        assert!(e.to_string().contains("more than the limit"), "{e}");
    }
    let stack = Stack::with_ambient_index(1.0, layer(1e9), sub()).unwrap();
    for w in [1e-3, 550.0] {
        let r = stack.sample(w).unwrap().evaluate(0.3);
        assert!(
            r.r().is_finite()
                && r.t_into_substrate().is_finite()
                && r.r() + r.t_into_substrate() <= 1.0,
            "{r:?}"
        );
    }
}

/// `evaluate`, every output finite and lossless R + T = 1: a substrate of exactly the ambient
/// index (air | air) gave NaN R and T for cos θ₀ = 1e-200 and 1e-300 (q₀² underflows; fixed on
/// main by the ambient-index rule q = q₀); under a layer of n = 2.1372549019607843, 1e-200 nm
/// (or 2.27070525599316e-310 nm, found by `colour`) it gave NaN also at cos θ₀ = 0, and after
/// that fix R = T = 1 at cos θ₀ = 1e-300 (R + T = 2); R + T − 1 = −1.7e-7 at cos θ₀ = 1e-10
/// (the 1 + r₀₁r₁₂ denominator cancels). Fixed: a layer of |β| < 1e-4 is carried by its
/// characteristic matrix (`step::is_singular`, src/step.rs), and the matrix's exit divides by a
/// denominator scaled to order one (src/recurrence.rs; |den|² underflowed at q₀ = 1e-300).
#[test]
fn matched_substrate_near_grazing_is_finite() {
    let air = bare(1.0, (1.0, 0.0)).sample(1999.9913834035376).unwrap();
    for c in [1e-200, 1e-300] {
        let r = air.evaluate(c);
        assert!(
            (r.r() + r.t_into_substrate() - 1.0).abs() <= 1e-10,
            "cos {c:e}: {r:?}"
        );
    }
    for d in [1e-200, 2.27070525599316e-310] {
        let film = Layer::new(Material::constant(2.1372549019607843, 0.0).unwrap(), d);
        let stack =
            Stack::with_ambient_index(1.0, vec![film], Material::constant(1.0, 0.0).unwrap())
                .unwrap();
        let sample = stack.sample(550.0).unwrap();
        for c in [0.0, 1e-300, 1e-100, 1e-10] {
            let r = sample.evaluate(c);
            assert!(
                r.r().is_finite() && r.t_into_substrate().is_finite(),
                "{d:e} nm, cos {c:e}: {r:?}"
            );
            if c > 0.0 {
                assert!(
                    (r.r() + r.t_into_substrate() - 1.0).abs() <= 1e-10,
                    "{d:e} nm, cos {c:e}: {r:?}"
                );
            }
        }
    }
}

/// `rough`, k_r = R at σ₀ = 0: 1 | n = 1.0000000000000002, 723.3139566898611 nm |
/// 0.9999999999999999 + 5.660297866365942i at 396.06628403907325 nm, τ = 21.239917408963645 nm,
/// cos θ = 0: k_r = 0.9999791369640301, the smooth R = 0.9999999999999998 (documented: within
/// 1e-10 of the exact limit near a singular layer). Where: src/rough.rs moves the Snell
/// invariant to |q_j| = 1e-5·n_j there (the layer's q is 2.1e-8 at grazing).
#[test]
fn rough_kr_at_zero_roughness_is_smooth_near_a_singular_layer() {
    use multifilm::Roughness;
    use multifilm::rough::RoughSample;
    let film = Layer::new(
        Material::constant(1.0000000000000002, 0.0).unwrap(),
        723.3139566898611,
    );
    let sub = Material::constant(0.9999999999999999, 5.660297866365942).unwrap();
    let smooth = Stack::with_ambient_index(1.0, vec![film], sub).unwrap();
    let rough = smooth
        .clone()
        .with_roughness(Roughness::new(0.0, 21.239917408963645).unwrap())
        .unwrap();
    let w = 396.06628403907325;
    let kr = RoughSample::from_stack(&rough, w).unwrap().kr(0.0);
    let r = smooth.sample(w).unwrap().evaluate(0.0).r();
    assert!((kr - r).abs() <= 1e-10 * r, "k_r {kr} vs R {r}");
    // Inside the smooth path's characteristic-matrix window (layer 3 has the ambient index, so
    // its q is q₀ = 1.8e-3): documented to agree to 1e-13, found 1.1e-13.
    let d = |n: f64, t: f64| Layer::new(Material::constant(n, 0.0).unwrap(), t);
    let layers = vec![
        d(2.999080882407511, 1499.99724200461),
        d(2.764705830198877, 1.0),
        d(1.0, 1.0),
    ];
    let sub = Material::constant(2.9986443015510784, 3717.5565482390944).unwrap();
    let smooth = Stack::with_ambient_index(1.0, layers, sub).unwrap();
    let rough = smooth
        .clone()
        .with_roughness(Roughness::new(0.0, 437.5390621362112).unwrap())
        .unwrap();
    let (w, c) = (999.9920038040709, 1.8152131237590715e-3);
    let kr = RoughSample::from_stack(&rough, w).unwrap().kr(c);
    let r = smooth.sample(w).unwrap().evaluate(c).r();
    assert!((kr - r).abs() <= 1e-13, "k_r {kr} vs R {r}: {:e}", kr - r);
}

/// `table_file_edit`, a loaded table saves and reloads to itself: a colour table file whose
/// report said `"max_de2000": "NaN"` loaded, and the table was then unequal to itself (NaN ≠
/// NaN). Exact numbers in table files must now be finite.
#[test]
fn a_table_file_with_a_nan_number_is_an_error() {
    use multifilm::colour::{Illuminant, Observer, Sampling, StackColour};
    use multifilm::table::{ColourTable, ColourTableSpec};
    let film = Layer::new(Material::constant(1.4, 0.0).unwrap(), 300.0);
    let stack =
        Stack::with_ambient_index(1.0, vec![film], Material::constant(1.0, 6.9).unwrap()).unwrap();
    let colour = StackColour::new(
        &stack,
        Illuminant::d65(),
        Observer::Cie1931,
        Sampling::Points(16),
    )
    .unwrap();
    let table = ColourTable::build(&colour, &ColourTableSpec::reflectance(5)).unwrap();
    let mut file: serde_json::Value = serde_json::from_str(&table.to_json()).unwrap();
    for (field, bad) in [
        ("max_de2000", "NaN"),
        ("max_abs_rgb", "inf"),
        ("mean_de2000", "-inf"),
    ] {
        let mut edited = file.clone();
        edited["report"][field] = bad.into();
        let e = ColourTable::from_json(&edited.to_string())
            .unwrap_err()
            .to_string();
        assert!(e.contains("is not a finite number"), "{field}: {e}");
    }
    file["white_xyz"][0] = "NaN".into();
    assert!(ColourTable::from_json(&file.to_string()).is_err());
    assert_eq!(ColourTable::from_json(&table.to_json()).unwrap(), table);
}

/// `evaluate`, kernel = scalar within 1e-13: with `Model::Complete` a zero-thickness layer is
/// crossed (the scalar path skips it as absent), which costs digits near grazing: 1 | n = 1.4,
/// 0 nm | 1 at 0.5 nm differs by 1.1e-5 at cos θ₀ = 1e-12 (2.5e-13 for the fuzzer's 1 |
/// 2.79174318994436, 0 nm | 2741.814705882353 at cos 3.2596290119131163e-9), against the
/// documented 1e-13. Where: src/kernel.rs (the Complete plan keeps zero-thickness layers);
/// dropping them there too, or documenting the exception, fixes it.
#[test]
fn complete_model_matches_scalar_with_a_zero_thickness_layer() {
    use multifilm::KernelOptions;
    use multifilm::Response;
    use multifilm::kernel::{Isa, Model};
    for (n, sub, c) in [
        (1.4, 1.0, 1e-12),
        (2.79174318994436, 2741.814705882353, 3.2596290119131163e-9),
    ] {
        let film = Layer::new(Material::constant(n, 0.0).unwrap(), 0.0);
        let stack =
            Stack::with_ambient_index(1.0, vec![film], Material::constant(sub, 0.0).unwrap())
                .unwrap();
        let plan = stack.plan(&[0.5]).unwrap();
        let want = plan.samples()[0].evaluate(c);
        let mut got = [Response::default()];
        for isa in Isa::available() {
            let options = KernelOptions {
                isa,
                model: Model::Complete,
            };
            plan.evaluate_with(&[c], &mut got, &options).unwrap();
            let d = (got[0].r() - want.r())
                .abs()
                .max((got[0].t_into_substrate() - want.t_into_substrate()).abs());
            assert!(d <= 1e-13, "{isa:?} {n} | {sub} at {c:e}: {d:e}");
        }
    }
}

/// `table_file_edit`, a lookup lies within its nodes' range: a spectral file whose cos θ₀ axis
/// ended at "1.2" loaded, and a lookup at cos θ₀ = ∞ (clamped to 1) returned the value at the
/// axis's end, 1.2, outside the cell of cos θ₀ = 1 (the lean path relies on the axis lying in
/// [0, 1]). Spectral files whose angle axis leaves its domain, or whose wavelengths leave
/// 1e-3..=1e9 nm, are now an error.
#[test]
fn a_table_file_whose_cos_axis_leaves_0_1_is_an_error() {
    use multifilm::table::{SpectralTable, TableSpec};
    let film = Layer::new(Material::constant(1.4, 0.0).unwrap(), 300.0);
    let stack =
        Stack::with_ambient_index(1.0, vec![film], Material::constant(1.5, 0.0).unwrap()).unwrap();
    let spec = TableSpec::reflectance().with_uniform_nodes(9, 7);
    let table: SpectralTable<f64> = SpectralTable::build(&stack, &spec).unwrap();
    let file: serde_json::Value = serde_json::from_str(&table.to_json()).unwrap();
    for (axis, field, bad) in [
        ("angle_axis", "end", "1.2"),
        ("angle_axis", "start", "-0.5"),
        ("wavelength_axis", "start", "0.0"),
        ("wavelength_axis", "end", "2e9"),
    ] {
        let mut edited = file.clone();
        edited[axis][field] = bad.into();
        let e = SpectralTable::<f64>::from_json(&edited.to_string()).unwrap_err();
        assert!(e.to_string().contains(axis), "{axis}.{field} = {bad}: {e}");
    }
    assert_eq!(
        SpectralTable::<f64>::from_json(&table.to_json()).unwrap(),
        table
    );
}

/// `table_file_edit`, a lookup lies within its nodes' range: a dyadic angle axis with
/// `"base_step": "1.5394466273184133e-288"` from 0.3420201433256688 passed the recipe checks, but
/// all its nodes were the same f64, and a lookup at cos θ₀ = 0.3 came from another cell than the
/// one holding it. Axes whose nodes are not strictly increasing are now an error.
#[test]
fn a_table_file_whose_nodes_coincide_is_an_error() {
    use multifilm::table::{SpectralTable, TableSpec};
    let film = Layer::new(Material::constant(1.4, 0.0).unwrap(), 300.0);
    let stack =
        Stack::with_ambient_index(1.0, vec![film], Material::constant(1.5, 0.0).unwrap()).unwrap();
    let spec = TableSpec::reflectance().with_uniform_nodes(9, 7);
    let table: SpectralTable<f64> = SpectralTable::build(&stack, &spec).unwrap();
    let file: serde_json::Value = serde_json::from_str(&table.to_json()).unwrap();
    let mut edited = file.clone();
    edited["angle_axis"] = serde_json::json!({
        "shape": "dyadic", "start": "0.3420201433256688", "base_step": "1.5394466273184133e-288",
        "levels": 3, "positions": [0, 1, 2, 3, 4, 5, 6, 7, 9]
    });
    let e = SpectralTable::<f64>::from_json(&edited.to_string()).unwrap_err();
    assert!(e.to_string().contains("strictly increasing"), "{e}");
    // A uniform axis of 7 nodes across one ulp.
    let mut edited = file;
    edited["wavelength_axis"]["start"] = "400.0".into();
    edited["wavelength_axis"]["end"] = "400.00000000000006".into();
    let e = SpectralTable::<f64>::from_json(&edited.to_string()).unwrap_err();
    assert!(e.to_string().contains("wavelength_axis"), "{e}");
}

/// `evaluate`, kernel = scalar within 1e-13 on well-conditioned inputs: air | 1 nm of
/// (1 − 2⁻⁵³)(1 + i) | 3934.6203143357698 + 1e-6 i at 1795750.5371083391 nm, cos θ₀ =
/// 2.5650952017319145e-6. Moving any input by 4 ulps moves R_p by at most 3.4e-17 (mpmath, 50
/// digits), and R_p = 0.96070435434905856183, T_p = 0.039027004804472484128 there (mpmath, with
/// `tools/reference/mpmath_reference.py`'s `solve`); but the scalar path gives R_p =
/// 0.9607043543493343 (2.8e-13 off) and the AVX2 kernel 0.9607043543496935 (6.4e-13 off). The
/// digits go near grazing (r ≈ −1 + O(q₀)) with a high-index substrate (the p admittance
/// q/ñ² ≈ 2.5e-4). Fixed: the layer's phase is 5e-6, and a layer of |β| < 1e-4 is carried by its
/// characteristic matrix (`step::is_singular`, src/step.rs; the kernel sends such lanes to the
/// exact path).
#[test]
fn near_grazing_p_reflectance_on_a_high_index_substrate_keeps_its_digits() {
    use multifilm::KernelOptions;
    use multifilm::kernel::{Isa, Model};
    let e = 0.9999999999999999;
    let film = Layer::new(Material::constant(e, e).unwrap(), e);
    let sub = Material::constant(3934.6203143357698, 1e-6).unwrap();
    let stack = Stack::with_ambient_index(1.0, vec![film], sub).unwrap();
    let (w, c) = (1795750.5371083391, 2.5650952017319145e-6);
    let (rp, tp) = (0.960_704_354_349_058_6, 0.039_027_004_804_472_484);
    let plan = stack.plan(&[w]).unwrap();
    let scalar = plan.samples()[0].evaluate(c);
    assert!(
        (scalar.reflectance.p - rp).abs() <= 1e-13,
        "scalar R_p {:e}",
        scalar.reflectance.p - rp
    );
    assert!(
        (scalar.transmittance.p - tp).abs() <= 1e-13,
        "scalar T_p {:e}",
        scalar.transmittance.p - tp
    );
    let mut got = [multifilm::Response::default()];
    for isa in Isa::available() {
        let options = KernelOptions {
            isa,
            model: Model::Minimal,
        };
        plan.evaluate_with(&[c], &mut got, &options).unwrap();
        assert!(
            (got[0].reflectance.p - rp).abs() <= 1e-13,
            "{isa:?} R_p {:e}",
            got[0].reflectance.p - rp
        );
    }
}

/// `evaluate`, s = p at normal incidence (and R to 1e-13): 17 layers of 3935.4870511801537 +
/// 1.0000000000000002i, 3.8161884949443558e-236 nm each (phase 1e-231 in all), over
/// 0.2823529411764706 + 5.88235294117647e-8i at 200.0255409162551 nm. The exact R is the bare
/// interface's |(1 − ñ)/(1 + ñ)|² = 0.31318912549448844657 (mpmath); the scalar path gives R_s =
/// 0.3131891254939626 and R_p = 0.3131891254950429 (±5e-13, s ≠ p by 3.4e-12 relative):
/// crossing boundaries of contrast ~3935 amplifies rounding although the layers are vanishingly
/// thin. Fixed: a layer of |β| < 1e-4 is carried by its characteristic matrix, which tends to
/// the identity (`step::is_singular`, src/step.rs).
#[test]
fn vanishing_high_contrast_layers_keep_the_digits() {
    let layer = || {
        let m = Material::constant(3935.4870511801537, 1.0000000000000002).unwrap();
        Layer::new(m, 3.8161884949443558e-236)
    };
    let sub = Material::constant(0.2823529411764706, 5.88235294117647e-8).unwrap();
    let stack = Stack::with_ambient_index(1.0, (0..17).map(|_| layer()).collect(), sub).unwrap();
    let r = stack.sample(200.0255409162551).unwrap().evaluate(1.0);
    let exact = 0.313_189_125_494_488_45;
    assert!(
        (r.reflectance.s - exact).abs() <= 1e-13,
        "R_s {:e}",
        r.reflectance.s - exact
    );
    assert!(
        (r.reflectance.p - exact).abs() <= 1e-13,
        "R_p {:e}",
        r.reflectance.p - exact
    );
}

/// `rough`, k_d finite: `HeTorrance::new(999.9953326769162, f64::MAX, 1.0, 0.5 + 0.5i, …)` was
/// accepted (τ only had to be finite and > 0), its prefactor π²τ²/(4λ_N²) overflowed, and ρ_dd at
/// normal incidence was ∞. σ₀ and τ above `stack::MAX_ROUGHNESS_NM` = 1e9 nm are now an error
/// (for `Roughness` and so for `HeTorrance::new`); at 1e9 nm ρ_dd is finite.
#[test]
fn a_correlation_length_whose_lobe_overflows_is_an_error() {
    use multifilm::Roughness;
    use multifilm::rough::HeTorrance;
    let sub = multifilm::Complex64::new(0.5, 0.5);
    assert!(HeTorrance::new(999.9953326769162, f64::MAX, 1.0, sub, 550.0).is_err());
    for (sigma, tau) in [(25.0, 1.1e9), (1.1e9, 300.0)] {
        let e = Roughness::new(sigma, tau).unwrap_err();
        assert!(e.to_string().contains("more than the limit"), "{e}");
    }
    let ht = HeTorrance::new(999.9953326769162, 1e9, 1.0, sub, 550.0).unwrap();
    for (l, i, phi) in [(0.0, 0.0, 0.0), (30.0, 30.0, 180.0)] {
        let d = ht.directional_diffuse_degrees(l, i, phi);
        assert!(d.is_finite() && d >= 0.0, "({l}, {i}, {phi}): {d:e}");
    }
}

/// `rough`, k_d finite: ρ_dd of σ₀ = 14062.502867091098 nm, τ = 2000 nm over 0.5 + 5e-324i under
/// n = 0.9999999999999999 at 1000 nm (light 0°, view 60°, azimuth 240°) was NaN, from its
/// Fresnel factor at cos θ_b = 0.8660254037844386, the critical angle:
/// `fresnel::interface(0.9999999999999999, 0.5 + 5e-324i, 0.8660254037844386)` is NaN (k =
/// 1e-310, or cos θ one ulp either way, are finite), and the smooth path on that boundary gives
/// R = T = 0 where R ≈ 1. Not a contrived k: the library's TiO2_Siefke2016 interpolates to k =
/// 6.8e-319 (tests/materials.rs), so refusing tiny k in validation would break library data.
/// Cause: q² = 0 + 5e-324i there, and the exact square root's half-angle formula halved the
/// subnormal |q²| to 0 (0/0). Fixed: `lane::sqrt_branch_exact` (src/step/lane.rs) scales a
/// subnormal or huge argument by an even power of two first.
#[test]
fn fresnel_at_a_critical_angle_with_an_underflowing_extinction_is_finite() {
    use multifilm::Complex64;
    let f = multifilm::fresnel::interface(
        0.9999999999999999,
        Complex64::new(0.5, 5e-324),
        0.8660254037844386,
    );
    assert!(
        f.r.s.norm_sqr().is_finite() && f.r.p.norm_sqr().is_finite(),
        "{f:?}"
    );
    assert!((f.r.s.norm_sqr() - 1.0).abs() <= 1e-6, "{f:?}");
}

/// `table_file_edit`, spectrum = lookup at the wavelength nodes (bit for bit): an edited f64 file
/// whose dyadic wavelength axis has a step of 4.7e-10 nm at 500 nm (crash-e367ca08 of the last
/// session's campaign): at cos θ₀ = NaN the spectrum at node 500.0000000002329 was
/// 0.8397984431661712, the lookup there 0.8398021721733814. The cause and the fix are those of
/// `lookup_at_a_node_is_the_stored_value` (the axis's snap).
#[test]
fn an_edited_table_file_with_a_sub_ulp_wavelength_step_looks_up_its_nodes_exactly() {
    use multifilm::table::{Channel, Polarization, Quantity, SpectralTable};
    let file = r#"{"angle_axis":{"base_step":"0.32898992833716556","levels":2,"positions":[0,2,4,5,6,8],"shape":"dyadic","start":"0.3420201433256688"},"angle_param":"cos_theta","channels":["R","T_s"],"checksum_fnv1a64":"371a408f7f6b9e0b","format":"multifilm-table","kind":"spectral","precision":"f64","report":{"angle_nodes":6,"check_points":68,"evaluations":249,"max_error_checked":"0.015403040916947705","passes":4,"tolerance":"0.02","uniform_axes":[false,false],"wavelength_nodes":4},"values_hex":"bca3999b5436ec3f672c14fca0dfea3f208657d836f5e93f512a1ad19023e93f2e085e6f7164ec3f2769bcd0402dec3f4ccef1d930b7eb3fb6181511eeaeea3f7fd491e513ddeb3f8a976160e3feeb3f145efbdb9a2dec3fd8db8c3b2100ec3f84c4359c9747ec3fca0bc2df11cdeb3f5eb8376107f6eb3fe628bcc0d742ec3fe45222710e03ed3fe4628531c31eec3fb3078015e4c2eb3feea285521f39ec3f05756fa40e09ee3f4e5e958a7f84ed3fc408311bc6b5ec3fd67e57a6efbbeb3fb61f3d1bd4ffa93fb264749bce6daa3f336b18613e35b03f8967396a80dfc23f2837f29d6ae6b63f51da741d342cb23ff08497081b51b13f598711005077b73f2623a2d29b9bc13ff2d9436e6fcebd3fa5c9d95504f4b73feee02d44f90cb53fa7f8d88d01ebbd3fdf1d373aa124c13f846a2a61b6ccbd3fd4489ea2dfcdb63fc37356c37794b53f039144671afcbe3f88696ba33ef0c03f859770371e6eba3fefd46516e294aa3f9a245f12ee18b23f4d795eaa8e43b93f51ff7d27cb0cc13f","version":1,"wavelength_axis":{"base_step":"4.658164964866101e-10","levels":1,"positions":[0,1,2,4],"shape":"dyadic","start":"500.0"}}"#;
    let table = SpectralTable::<f64>::from_json(file).unwrap();
    let n = table.wavelength_axis().len();
    let ts = Channel::new(Quantity::Transmittance, Polarization::S);
    for channel in [Channel::R, ts] {
        let plane = table.plane(channel).unwrap();
        let mut spectrum = vec![0.0; n];
        for c in [f64::NAN, 0.0, 0.3420201433256688, 0.5, 1.0] {
            plane.lookup_spectrum_into(c, &mut spectrum);
            for (j, &w) in table.wavelength_axis().nodes().iter().enumerate() {
                assert_eq!(
                    spectrum[j],
                    plane.lookup(c, w),
                    "{channel:?} cos {c}: node {w}"
                );
            }
        }
    }
}

/// `evaluate`, f32 kernel = f64 scalar within its bound (found by this session's campaign,
/// crash-2135c1e8, on the final code): n₀ = 1.9657295888675679 | 3950.0498068669813, 7.45e-6 nm |
/// 1.707450980392157 + 4.2e-7i at 804.67 nm, cos θ₀ = 0.03189093 (f32): the portable f32 kernel
/// gave R_s = 0.996242 where the scalar path gives 0.9999771 (3.7e-3; the documented f32 bound is
/// 2e-4). The layer's phase is 2.3e-4, above the f64 thin-layer threshold (1e-4), and f32's Eqs.
/// 3–4 lose the digits of 1 + r G across a contrast of 2000. Fixed: the thin-layer threshold is
/// per precision (`Real::THIN_BETA`: 1e-4 in f64, 1e-2 in f32 lanes, src/step/lane.rs), so such
/// lanes go to the exact path.
#[test]
fn thin_high_contrast_layer_in_the_f32_kernel_keeps_its_bound() {
    use multifilm::KernelOptions;
    use multifilm::Response32;
    use multifilm::kernel::{Isa, Model};
    let film = Layer::new(
        Material::constant(3950.0498068669813, 0.0).unwrap(),
        7.450580598658552e-6,
    );
    let sub = Material::constant(1.707450980392157, 4.196078431372549e-7).unwrap();
    let stack = Stack::with_ambient_index(1.9657295888675679, vec![film], sub).unwrap();
    let plan = stack.plan(&[804.6715590182392]).unwrap();
    let c = 3.189093e-2_f32;
    let want = plan.samples()[0].evaluate(f64::from(c));
    let mut got = [Response32::default()];
    for isa in Isa::available() {
        let options = KernelOptions {
            isa,
            model: Model::Minimal,
        };
        plan.evaluate_f32_with(&[c], &mut got, &options).unwrap();
        let g = got[0];
        let d = [
            (f64::from(g.reflectance.s) - want.reflectance.s).abs(),
            (f64::from(g.reflectance.p) - want.reflectance.p).abs(),
            (f64::from(g.transmittance.s) - want.transmittance.s).abs(),
            (f64::from(g.transmittance.p) - want.transmittance.p).abs(),
        ];
        let worst = d.iter().fold(0.0f64, |m, &x| m.max(x));
        assert!(worst <= 2e-4, "{isa:?}: {g:?} vs {want:?}: {worst:e}");
    }
}

/// `table_file_edit` (crash-62538cea, this session's campaign): an edited file whose dyadic
/// wavelength axis has positions [0, 1, 2, 53910] (a last cell of width 53908, not a power of
/// two, so its 1/width rounds): the lookup at the last node 1348250 nm was 1 ulp off the stored
/// value. Fixed: a dyadic axis's snap also covers the fractions its cells give at their nodes.
#[test]
fn an_edited_table_file_with_an_inexact_cell_width_looks_up_its_nodes_exactly() {
    use multifilm::table::{Channel, Polarization, Quantity, SpectralTable};
    let file = r#"{"angle_axis":{"base_step":"0.32898992833716556","levels":2,"positions":[0,2,4,5,6,8],"shape":"dyadic","start":"0.3420201433256688"},"angle_param":"cos_theta","channels":["R","T_s"],"checksum_fnv1a64":"371a408f7f6b9e0b","format":"multifilm-table","kind":"spectral","precision":"f64","report":{"angle_nodes":6,"check_points":68,"evaluations":249,"max_error_checked":"0.015403040916947705","passes":4,"tolerance":"0.02","uniform_axes":[false,false],"wavelength_nodes":4},"values_hex":"bca3999b5436ec3f672c14fca0dfea3f208657d836f5e93f512a1ad19023e93f2e085e6f7164ec3f2769bcd0402dec3f4ccef1d930b7eb3fb6181511eeaeea3f7fd491e513ddeb3f8a976160e3feeb3f145efbdb9a2dec3fd8db8c3b2100ec3f84c4359c9747ec3fca0bc2df11cdeb3f5eb8376107f6eb3fe628bcc0d742ec3fe45222710e03ed3fe4628531c31eec3fb3078015e4c2eb3feea285521f39ec3f05756fa40e09ee3f4e5e958a7f84ed3fc408311bc6b5ec3fd67e57a6efbbeb3fb61f3d1bd4ffa93fb264749bce6daa3f336b18613e35b03f8967396a80dfc23f2837f29d6ae6b63f51da741d342cb23ff08497081b51b13f598711005077b73f2623a2d29b9bc13ff2d9436e6fcebd3fa5c9d95504f4b73feee02d44f90cb53fa7f8d88d01ebbd3fdf1d373aa124c13f846a2a61b6ccbd3fd4489ea2dfcdb63fc37356c37794b53f039144671afcbe3f88696ba33ef0c03f859770371e6eba3fefd46516e294aa3f9a245f12ee18b23f4d795eaa8e43b93f51ff7d27cb0cc13f","version":1,"wavelength_axis":{"base_step":"50.0","levels":1,"positions":[0,1,2,53910],"shape":"dyadic","start":"500.0"}}"#;
    let table = SpectralTable::<f64>::from_json(file).unwrap();
    let n = table.wavelength_axis().len();
    let ts = Channel::new(Quantity::Transmittance, Polarization::S);
    for channel in [Channel::R, ts] {
        let plane = table.plane(channel).unwrap();
        let mut spectrum = vec![0.0; n];
        for c in [f64::NAN, 0.0, 0.5, 1.0] {
            plane.lookup_spectrum_into(c, &mut spectrum);
            for (j, &w) in table.wavelength_axis().nodes().iter().enumerate() {
                assert_eq!(
                    spectrum[j],
                    plane.lookup(c, w),
                    "{channel:?} cos {c}: node {w}"
                );
            }
        }
    }
}

/// `bsdf` (crash-e6d0ddf8, session 5's campaign): `HeTorranceFilm::with_range_nm` over a finite
/// but vast range (its end near f64::MAX) overflowed the node count of its λ grid (an integer
/// overflow panic, or a grid too large to allocate). Fixed: a range needing more than
/// `MAX_WAVELENGTH_NODES` nodes is an `InvalidParameter` that names the limit, for the film and
/// for the public tables of `rough::fast`.
#[test]
fn a_rough_film_over_a_vast_range_is_an_error_naming_the_limit() {
    use multifilm::Roughness;
    use multifilm::bsdf::he_torrance::{HeTorranceFilm, Mode};
    use multifilm::rough::fast::{FastSeed, FilmFactors, MAX_WAVELENGTH_NODES, WAVELENGTH_STEP_NM};
    let sub = Material::constant(1.0, 6.9).unwrap();
    let stack = Stack::with_ambient_index(1.0, vec![], sub)
        .unwrap()
        .with_roughness(Roughness::new(50.0, 300.0).unwrap())
        .unwrap();
    let just_over = 300.0 + MAX_WAVELENGTH_NODES as f64 * WAVELENGTH_STEP_NM;
    for hi in [1.7e308, 1e9, just_over] {
        for mode in [Mode::Exact, Mode::Fast] {
            let e = HeTorranceFilm::with_range_nm(&stack, mode, 300.0, hi).unwrap_err();
            let text = e.to_string();
            assert!(text.contains("8192"), "[300, {hi}]: {text}");
        }
        assert!(FilmFactors::new(&stack, (300.0, hi)).is_err());
        assert!(FastSeed::new(&stack, (300.0, hi)).is_err());
    }
    for (lo, hi) in [
        (f64::NAN, 500.0),
        (500.0, f64::INFINITY),
        (600.0, 500.0),
        (-1.0, 5.0),
    ] {
        assert!(FilmFactors::new(&stack, (lo, hi)).is_err(), "[{lo}, {hi}]");
        assert!(FastSeed::new(&stack, (lo, hi)).is_err(), "[{lo}, {hi}]");
    }
    // A narrow range still builds.
    assert!(HeTorranceFilm::with_range_nm(&stack, Mode::Fast, 500.0, 510.0).is_ok());
}

/// `json_stack_structured` (crash-89dd36e7, session 5's campaign), R + T ≤ 1: five lossless
/// layers of n = 0.0528, 0.0132 nm, over a metal (0.0635 + 5.51i) at cos θ₀ = 1e-3, 780 nm — an
/// evanescent, high-contrast p resonance. Each layer's phase |β| = 1.06e-4 was just above the
/// thin-layer threshold (then 1e-4), so Eqs. 3–4 carried them and lost the digits of 1 + r G:
/// R_p was 4.6e-12 off the 50-digit reference (R + T = 1 + 4.0e-12; the input spread is 1.0e-14),
/// and 7.8e-12 at 0.0125 nm. With the threshold at 1e-2 their characteristic matrix carries them.
/// Reference: tools/reference/mpmath_reference.py (50 digits) on the same inputs.
#[test]
#[allow(clippy::excessive_precision)]
fn thin_evanescent_layers_over_a_metal_keep_their_digits_near_grazing() {
    use multifilm::Coating;
    let cases = [
        // thickness, R_s, R_p, T_p of the reference
        (
            0.013161450627530331,
            0.9999920458414011015895772,
            0.7747280078972493491875354,
            0.2252719921027506508124646,
        ),
        (
            0.0125,
            0.9999920457657680731287613,
            0.6827313226917388660481553,
            0.3172686773082611339518447,
        ),
    ];
    for (d, rs, rp, tp) in cases {
        let layer = Material::constant(0.052791167586760404, 0.0).unwrap();
        let sub = Material::constant(0.063464686, 5.512987191).unwrap();
        let layers = (0..5).map(|_| Layer::new(layer.clone(), d)).collect();
        let stack = Stack::with_ambient_index(1.0, layers, sub).unwrap();
        let r = stack.sample(780.0).unwrap().evaluate(1e-3);
        let what = format!("{d} nm: {r:?}");
        assert!(r.reflectance.p + r.transmittance.p <= 1.0 + 1e-13, "{what}");
        assert!((r.reflectance.s - rs).abs() < 1e-14, "{what}");
        assert!((r.reflectance.p - rp).abs() < 1e-13, "{what}");
        assert!((r.transmittance.p - tp).abs() < 1e-13, "{what}");
        // The per-hit path recomputes such lanes exactly: the same digits.
        let coating = Coating::new(&stack).unwrap();
        let mut out = [multifilm::Response::default(); 1];
        coating.evaluate(1e-3, &[780.0], &mut out);
        assert!(
            (out[0].reflectance.p - r.reflectance.p).abs() < 1e-14,
            "{what}: {out:?}"
        );
    }
}

/// `bsdf` (crash-526811f9, session 5's second campaign), f finite: GGX (α = 0.3) with ωo and ωi
/// both at cos θ ≈ 1e-316 (subnormal z): f = D F / (2 (μi s(ωo) + μo s(ωi))) overflowed to +∞.
/// Fixed: such a pair (the sum below 1e-290) has no lobe, f = 0 and pdf = 0, as at the horizon.
#[test]
fn ggx_with_both_directions_grazing_the_horizon_is_finite() {
    use multifilm::bsdf::microfacet::MicrofacetFilm;
    use multifilm::bsdf::{Bsdf, Hit};
    let stack = Stack::with_ambient_index(
        1.0,
        vec![Layer::new(Material::constant(1.38, 0.0).unwrap(), 320.0)],
        Material::constant(1.0, 6.9).unwrap(),
    )
    .unwrap();
    let film = MicrofacetFilm::new(&stack, 0.3).unwrap();
    let w = [459.52941176470586];
    let hit = Hit::new(&w);
    let wo = [0.24298017960392762, 0.9700312532695238, 4.14452303e-316];
    let wi = [0.23793527177146548, 0.9712810131198071, 1.618954e-318];
    let mut f = [0.0];
    for (a, b) in [(wo, wi), (wi, wo)] {
        film.eval(&hit, a, b, &mut f);
        let pdf = film.pdf(&hit, a, b);
        assert!(f[0].is_finite() && f[0] >= 0.0, "f = {f:?}");
        assert!(pdf.is_finite() && pdf >= 0.0, "pdf = {pdf}");
    }
    // Slightly above the horizon the lobe is still there, and finite.
    let (wo, wi) = ([0.6, 0.8, 1e-150], [0.6, 0.8, 1e-150]);
    film.eval(&hit, wo, wi, &mut f);
    assert!(f[0].is_finite() && f[0] > 0.0, "f = {f:?}");
}

/// `bsdf` (crash-dd16aa75, session 5's last run), a sample's f equals `eval` at its direction:
/// GGX at ωo = +z, u = (1 − 5e-8, 1 − 1e-16, 1.5e-5), on a film whose R rounds to ~1e-34: the
/// sample gave f = 0, `eval` at the sampled ωi 2.5e-34, because `eval` renormalised the (unit)
/// direction and moved it by an ulp. Fixed: `bsdf::unit` returns a vector of unit length to
/// rounding as it is (idempotent), so `eval` and `pdf` see the sample's own bits.
#[test]
fn a_sampled_direction_evaluates_at_its_own_bits() {
    use multifilm::bsdf::microfacet::MicrofacetFilm;
    use multifilm::bsdf::{Bsdf, Hit, unit};
    // unit is idempotent, bit for bit.
    let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for _ in 0..10_000 {
        let w = [next(), next(), next() * 1e-3];
        if let Some(u) = unit(w) {
            assert_eq!(unit(u), Some(u), "{w:?}");
        }
    }
    // An index-matched film (R ≈ 0 to rounding) under GGX of small α: f from `sample` and from
    // `eval` at the sampled direction are the same bits.
    let glass = Material::constant(1.5, 0.0).unwrap();
    let stack =
        Stack::with_ambient_index(1.5, vec![Layer::new(glass.clone(), 100.0)], glass).unwrap();
    let w = [500.0, 620.0];
    let hit = Hit::new(&w);
    for alpha in [1e-3, 0.01, 0.3] {
        let film = MicrofacetFilm::new(&stack, alpha).unwrap();
        for u in [
            [
                0.9999999452847987,
                0.9999999999999999,
                1.5258556235409006e-5,
            ],
            [0.5, 0.25, 0.75],
            [0.1, 0.9, 0.999],
        ] {
            let mut f = [0.0; 2];
            let mut g = [0.0; 2];
            if let Some(s) = film.sample(&hit, [0.0, 0.0, 1.0], u, &mut f) {
                film.eval(&hit, [0.0, 0.0, 1.0], s.wi, &mut g);
                assert_eq!(f, g, "α {alpha}, u {u:?}: {s:?}");
                assert_eq!(
                    film.pdf(&hit, [0.0, 0.0, 1.0], s.wi),
                    s.pdf,
                    "α {alpha}, u {u:?}"
                );
            }
        }
    }
}

/// A rough film at the edges of what `Material` and `Roughness` accept (n = 10⁶ above the
/// substrate, σ₀ = τ = 10⁹ nm, λ down to 1e-3 nm) builds with a bounded series table and
/// evaluates finite. Before: g = (2kσ₀)² above 2⁶² stopped the series' integer peak search
/// early and its strided sum ran without end (a build of minutes: the first case timed out on
/// the old code); at λ = 1e-3 nm the √A node count kτ/0.03 overflows usize (it wrapped to an
/// empty table whose last node was index −1; now capped before the conversion).
#[test]
fn a_rough_film_of_extreme_roughness_builds_bounded_and_evaluates_finite() {
    use multifilm::Roughness;
    use multifilm::bsdf::he_torrance::{HeTorranceFilm, Mode};
    use multifilm::bsdf::{Bsdf, Hit};
    use multifilm::rough::fast::MAX_SERIES_NODES;
    let stack = |sigma0: f64, tau: f64| {
        Stack::with_ambient_index(
            1.0,
            vec![Layer::new(Material::constant(1e6, 0.0).unwrap(), 300.0)],
            Material::constant(1.0, 6.9).unwrap(),
        )
        .unwrap()
        .with_roughness(Roughness::new(sigma0, tau).unwrap())
        .unwrap()
    };
    for (sigma0, tau, lo, hi) in [(1e9, 1.0, 300.0, 300.5), (0.0, 1e9, 1e-3, 1e-3)] {
        let film = HeTorranceFilm::with_range_nm(&stack(sigma0, tau), Mode::Exact, lo, hi).unwrap();
        assert!(film.fast_seed().series_nodes() <= MAX_SERIES_NODES);
        let w = [lo, hi];
        let hit = Hit::new(&w);
        let mut f = [0.0; 2];
        for (wo, wi) in [
            ([0.0, 0.0, 1.0], [0.0, 0.0, 1.0]),
            ([0.6, 0.0, 0.8], [-0.6, 0.0, 0.8]),
            ([0.6, 0.0, 0.8], [0.0, 0.99, 0.141]),
        ] {
            film.eval(&hit, wo, wi, &mut f);
            assert!(f.iter().all(|x| x.is_finite() && *x >= 0.0), "{f:?}");
        }
    }
}
