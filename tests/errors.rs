//! Bad input gives a descriptive [`Error`], never a panic or a NaN: one test per construction
//! error of issue 2 (point 3), through every entry point that can meet it — `Material::constant`,
//! `Material::from_index`, `Material::table`, `Stack::new`, `Stack::with_ambient_index`,
//! `Stack::sample`, `Stack::plan`, `Stack::reversed`, `Roughness::new`, `library::parse_nk_csv`.
//! Each checks the variant and what the message names (the place, the value, the range).

use multifilm::{Complex64, Error, Layer, Material, NameKind, Roughness, Stack, library};

fn constant(n: f64, k: f64) -> Material {
    Material::constant(n, k).expect("valid constant index")
}

/// Asserts that `text` contains every one of `parts`.
fn says(text: &str, parts: &[&str]) {
    for part in parts {
        assert!(
            text.contains(part),
            "message {text:?} should mention {part:?}"
        );
    }
}

/// A table over 400–800 nm with k > 0 everywhere.
fn metal_table() -> Material {
    Material::table("my metal", &[[400.0, 0.2, 2.0], [800.0, 0.4, 3.0]]).unwrap()
}

#[test]
fn non_finite_index() {
    for (n, k, part) in [
        (f64::NAN, 0.0, "n: NaN"),
        (f64::INFINITY, 0.0, "n: inf"),
        (1.5, f64::NAN, "k: NaN"),
        (1.5, f64::NEG_INFINITY, "k: -inf"),
    ] {
        let e = Material::constant(n, k).unwrap_err();
        assert!(matches!(e, Error::NonFinite { .. }), "{e:?}");
        says(&e.to_string(), &[part, "is not a finite number"]);
        let e = Material::from_index(Complex64::new(n, k)).unwrap_err();
        assert!(matches!(e, Error::NonFinite { .. }), "{e:?}");
    }
    // In a table: names the table, the row and the column.
    let e = Material::table("x", &[[400.0, 1.5, 0.0], [500.0, f64::NAN, 0.0]]).unwrap_err();
    assert!(matches!(e, Error::NonFinite { .. }), "{e:?}");
    says(&e.to_string(), &["x, row 1 n", "NaN"]);
    let e = Material::table("x", &[[f64::INFINITY, 1.5, 0.0], [500.0, 1.5, 0.0]]).unwrap_err();
    says(&e.to_string(), &["x, row 0 wavelength_nm", "inf"]);
    let e = Material::table("x", &[[400.0, 1.5, 0.0], [500.0, 1.5, f64::NAN]]).unwrap_err();
    says(&e.to_string(), &["x, row 1 k", "NaN"]);
    // The ambient index of `with_ambient_index`.
    let e = Stack::with_ambient_index(f64::NAN, vec![], constant(1.5, 0.0)).unwrap_err();
    assert!(matches!(e, Error::NonFinite { .. }), "{e:?}");
    says(&e.to_string(), &["ambient", "NaN"]);
}

#[test]
fn non_finite_thickness_names_the_layer() {
    for d in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let layers = vec![
            Layer::new(constant(1.4, 0.0), 10.0),
            Layer::new(constant(2.0, 0.0), d),
        ];
        let e = Stack::new(constant(1.0, 0.0), layers, constant(1.5, 0.0)).unwrap_err();
        assert!(matches!(e, Error::NonFinite { .. }), "{e:?}");
        says(
            &e.to_string(),
            &[
                "layer 2",
                "n=2",
                "thickness_nm",
                &format!("{d}"),
                "not a finite number",
            ],
        );
    }
}

#[test]
fn non_positive_n() {
    for n in [0.0, -0.0, -1.5] {
        let e = Material::constant(n, 0.0).unwrap_err();
        assert!(matches!(e, Error::NonPositiveIndex { .. }), "{e:?}");
        says(&e.to_string(), &[&format!("n = {n}"), "must be > 0"]);
    }
    let e = Material::table("x", &[[400.0, 1.5, 0.0], [500.0, 0.0, 0.0]]).unwrap_err();
    assert!(matches!(e, Error::NonPositiveIndex { .. }), "{e:?}");
    says(&e.to_string(), &["x, row 1 n", "n = 0", "must be > 0"]);
    let e = Stack::with_ambient_index(-1.0, vec![], constant(1.5, 0.0)).unwrap_err();
    says(&e.to_string(), &["ambient", "n = -1", "must be > 0"]);
}

#[test]
fn negative_k() {
    let e = Material::constant(1.5, -0.1).unwrap_err();
    assert!(matches!(e, Error::NegativeExtinction { .. }), "{e:?}");
    says(&e.to_string(), &["k = -0.1", "must be >= 0", "n + ik"]);
    let e = Material::table("x", &[[400.0, 1.5, -1.0], [500.0, 1.5, 0.0]]).unwrap_err();
    assert!(matches!(e, Error::NegativeExtinction { .. }), "{e:?}");
    says(&e.to_string(), &["x, row 0 k", "k = -1"]);
}

#[test]
fn negative_thickness_names_layer_and_value() {
    let layers = vec![
        Layer::new(constant(1.4, 0.0), 10.0),
        Layer::new(constant(1.4, 0.0), 0.0),
        Layer::new(constant(2.0, 0.0), -5.0),
    ];
    let e = Stack::new(constant(1.0, 0.0), layers, constant(1.5, 0.0)).unwrap_err();
    assert_eq!(
        e,
        Error::NegativeThickness {
            layer: 3,
            thickness_nm: -5.0
        }
    );
    says(
        &e.to_string(),
        &["layer 3", "thickness_nm = -5", "must be >= 0"],
    );
    // −0.0 is a zero thickness, not a negative one.
    let layers = vec![Layer::new(constant(1.4, 0.0), -0.0)];
    assert!(Stack::new(constant(1.0, 0.0), layers, constant(1.5, 0.0)).is_ok());
}

#[test]
fn absorbing_ambient() {
    // A constant absorbing ambient medium: rejected by Stack::new.
    let e = Stack::new(constant(1.0, 0.1), vec![], constant(1.5, 0.0)).unwrap_err();
    assert!(
        matches!(
            e,
            Error::AbsorbingAmbient {
                wavelength_nm: None,
                ..
            }
        ),
        "{e:?}"
    );
    says(
        &e.to_string(),
        &["ambient", "must not absorb", "k = 0.1", "precondition 3"],
    );
    // A dispersive one: rejected at sampling, naming the wavelength; and through plan.
    let stack = Stack::new(metal_table(), vec![], constant(1.5, 0.0)).unwrap();
    let e = stack.sample(500.0).unwrap_err();
    assert!(
        matches!(
            e,
            Error::AbsorbingAmbient {
                wavelength_nm: Some(_),
                ..
            }
        ),
        "{e:?}"
    );
    says(
        &e.to_string(),
        &["ambient (my metal)", "k = 2.25", "at 500 nm"],
    );
    let e = stack.plan(&[500.0, 600.0]).unwrap_err();
    says(&e.to_string(), &["ambient (my metal)", "at 500 nm"]);
    // Reversing a stack on an absorbing substrate.
    let stack = Stack::new(constant(1.0, 0.0), vec![], constant(1.5, 2.0)).unwrap();
    let e = stack.reversed().unwrap_err();
    assert!(matches!(e, Error::AbsorbingAmbient { .. }), "{e:?}");
    says(&e.to_string(), &["substrate", "reversed stack", "k = 2"]);
    let stack = Stack::new(constant(1.0, 0.0), vec![], metal_table()).unwrap();
    let e = stack.reversed().unwrap().sample(600.0).unwrap_err();
    says(&e.to_string(), &["my metal", "k = 2.5", "at 600 nm"]);
}

#[test]
fn empty_and_one_point_tables() {
    for (rows, points) in [(vec![], 0usize), (vec![[500.0, 1.5, 0.0]], 1)] {
        let e = Material::table("x", &rows).unwrap_err();
        assert_eq!(
            e,
            Error::EmptyTable {
                what: "x".into(),
                points
            }
        );
        says(
            &e.to_string(),
            &["x", "at least two points", &format!("it has {points}")],
        );
    }
    for (text, points) in [
        ("", 0usize),
        ("# only a comment\n", 0),
        ("wavelength_nm,n,k\n", 0),
        ("wavelength_nm,n,k\n500,1.5,0\n", 1),
    ] {
        let e = library::parse_nk_csv("f.csv", text).unwrap_err();
        assert_eq!(
            e,
            Error::EmptyTable {
                what: "f.csv".into(),
                points
            },
            "{text:?}"
        );
    }
}

#[test]
fn unsorted_table_names_the_row() {
    let e = Material::table(
        "x",
        &[[400.0, 1.5, 0.0], [500.0, 1.5, 0.0], [450.0, 1.5, 0.0]],
    )
    .unwrap_err();
    assert!(matches!(e, Error::UnsortedTable { row: 2, .. }), "{e:?}");
    says(
        &e.to_string(),
        &["x", "increase strictly", "row 2", "450 nm after 500 nm"],
    );
    // A repeated wavelength is not strictly increasing.
    let e = Material::table("x", &[[400.0, 1.5, 0.0], [400.0, 1.6, 0.0]]).unwrap_err();
    says(&e.to_string(), &["row 1", "400 nm after 400 nm"]);
    // From a CSV file (rows count data rows from 0, after the header and comments).
    let e = library::parse_nk_csv(
        "f.csv",
        "# c\nwavelength_nm,n,k\n500,1.5,0\n600,1.5,0\n550,1.5,0\n",
    )
    .unwrap_err();
    assert!(matches!(e, Error::UnsortedTable { row: 2, .. }), "{e:?}");
    says(&e.to_string(), &["f.csv", "row 2", "550 nm after 600 nm"]);
}

#[test]
fn non_positive_table_wavelength_names_the_row() {
    // Regression test: this used to say only "wavelength -5 nm must be finite and > 0", with
    // neither the table nor the row.
    let e = Material::table("x", &[[-5.0, 1.5, 0.0], [500.0, 1.5, 0.0]]).unwrap_err();
    assert!(matches!(e, Error::InvalidParameter { .. }), "{e:?}");
    says(
        &e.to_string(),
        &["x, row 0 wavelength_nm", "-5 nm", "must be > 0"],
    );
    let e = library::parse_nk_csv("f.csv", "wavelength_nm,n,k\n0,1.5,0\n500,1.5,0\n").unwrap_err();
    says(
        &e.to_string(),
        &["f.csv, row 0 wavelength_nm", "0 nm", "must be > 0"],
    );
}

#[test]
fn wavelength_outside_a_materials_range() {
    let stack = Stack::new(
        constant(1.0, 0.0),
        vec![
            Layer::new(constant(1.4, 0.0), 10.0),
            Layer::new(metal_table(), 10.0),
        ],
        constant(1.5, 0.0),
    )
    .unwrap();
    for w in [399.0, 900.0] {
        let e = stack.sample(w).unwrap_err();
        assert_eq!(
            e,
            Error::WavelengthOutOfRange {
                what: "layer 2 (my metal)".into(),
                wavelength_nm: w,
                min_nm: 400.0,
                max_nm: 800.0
            }
        );
        says(
            &e.to_string(),
            &[
                "layer 2 (my metal)",
                &format!("wavelength {w} nm"),
                "400-800 nm",
                "no extrapolation",
            ],
        );
    }
    // The range ends are inside.
    assert!(stack.plan(&[400.0, 800.0]).is_ok());
    // plan reports the first wavelength that fails.
    let e = stack.plan(&[500.0, 600.0, 350.0, 900.0]).unwrap_err();
    says(&e.to_string(), &["layer 2 (my metal)", "wavelength 350 nm"]);
    // Substrate and ambient are named as such.
    let stack = Stack::new(constant(1.0, 0.0), vec![], metal_table()).unwrap();
    says(
        &stack.sample(900.0).unwrap_err().to_string(),
        &["substrate (my metal)", "900 nm", "400-800 nm"],
    );
    let clear = Material::table("clear", &[[400.0, 1.3, 0.0], [800.0, 1.3, 0.0]]).unwrap();
    let stack = Stack::new(clear, vec![], constant(1.5, 0.0)).unwrap();
    says(
        &stack.sample(300.0).unwrap_err().to_string(),
        &["ambient (clear)", "300 nm", "400-800 nm"],
    );
    // A formula with a range, asked directly.
    let glass = Material::sellmeier("glass", &[(1.0, 0.01)], Some((300.0, 2000.0))).unwrap();
    let e = glass.index_at(250.0).unwrap_err();
    says(&e.to_string(), &["glass", "250 nm", "300-2000 nm"]);
    // Clamping is only on request.
    assert_eq!(
        metal_table().with_clamping().index_at(900.0).unwrap(),
        Complex64::new(0.4, 3.0)
    );
}

#[test]
fn invalid_wavelengths() {
    let stack = Stack::new(constant(1.0, 0.0), vec![], constant(1.5, 0.0)).unwrap();
    for w in [0.0, -550.0, f64::NAN, f64::INFINITY] {
        let e = stack.sample(w).unwrap_err();
        assert!(matches!(e, Error::InvalidWavelength { .. }), "{e:?}");
        says(
            &e.to_string(),
            &[&format!("wavelength {w} nm"), "finite and > 0"],
        );
        assert!(stack.plan(&[550.0, w]).is_err());
    }
}

#[test]
fn invalid_roughness() {
    for (sigma, tau, part) in [
        (f64::NAN, 100.0, "rms_height_nm: NaN"),
        (1.0, f64::INFINITY, "correlation_length_nm: inf"),
    ] {
        let e = Roughness::new(sigma, tau).unwrap_err();
        assert!(matches!(e, Error::NonFinite { .. }), "{e:?}");
        says(&e.to_string(), &["roughness", part, "not a finite number"]);
    }
    let e = Roughness::new(-1.0, 100.0).unwrap_err();
    says(
        &e.to_string(),
        &["roughness rms_height_nm", "-1 must be >= 0"],
    );
    for tau in [0.0, -3.0] {
        let e = Roughness::new(1.0, tau).unwrap_err();
        says(
            &e.to_string(),
            &[
                "roughness correlation_length_nm",
                &format!("{tau} must be > 0"),
            ],
        );
    }
    for albedo in [-0.1, 1.5, f64::NAN] {
        let e = Roughness::new(1.0, 100.0)
            .unwrap()
            .with_uniform_diffuse_albedo(albedo)
            .unwrap_err();
        says(
            &e.to_string(),
            &["roughness uniform_diffuse_albedo", &format!("{albedo}")],
        );
    }
    // Zero roughness is a smooth substrate, not an error.
    assert!(Roughness::new(0.0, 100.0).is_ok());
    // An absorbing medium directly above the rough interface.
    let stack = Stack::new(
        constant(1.0, 0.0),
        vec![Layer::new(constant(0.1, 3.0), 10.0)],
        constant(1.5, 0.0),
    )
    .unwrap();
    let e = stack
        .with_roughness(Roughness::new(1.0, 100.0).unwrap())
        .unwrap_err();
    says(&e.to_string(), &["layer 1", "rough substrate", "k = 3"]);
    let stack = Stack::new(
        constant(1.0, 0.0),
        vec![Layer::new(metal_table(), 10.0)],
        constant(1.5, 0.0),
    )
    .unwrap()
    .with_roughness(Roughness::new(1.0, 100.0).unwrap())
    .unwrap();
    let e = stack.sample(500.0).unwrap_err();
    says(&e.to_string(), &["layer 1", "rough substrate", "at 500 nm"]);
}

#[test]
fn malformed_csv_names_the_line() {
    let e = library::parse_nk_csv("f.csv", "lambda,n,k\n500,1.5,0\n").unwrap_err();
    assert!(matches!(e, Error::Parse { .. }), "{e:?}");
    says(
        &e.to_string(),
        &[
            "f.csv",
            "line 1",
            "expected the header 'wavelength_nm,n,k'",
            "'lambda,n,k'",
        ],
    );
    let e =
        library::parse_nk_csv("f.csv", "wavelength_nm,n,k\n500,1.5,0\n600,abc,0\n").unwrap_err();
    says(
        &e.to_string(),
        &["f.csv", "line 3", "'abc' is not a number"],
    );
    let e = library::parse_nk_csv("f.csv", "wavelength_nm,n,k\n500,1.5\n").unwrap_err();
    says(
        &e.to_string(),
        &["line 2", "expected 3 comma-separated numbers, found 2"],
    );
    // Values that parse but are invalid go through the table's checks.
    let e = library::parse_nk_csv("f.csv", "wavelength_nm,n,k\n500,NaN,0\n600,1,0\n").unwrap_err();
    says(&e.to_string(), &["f.csv, row 0 n", "NaN"]);
    let e = library::parse_nk_csv("f.csv", "wavelength_nm,n,k\n500,-1,0\n600,1,0\n").unwrap_err();
    says(&e.to_string(), &["f.csv, row 0 n", "n = -1"]);
    let e = library::parse_nk_csv("f.csv", "wavelength_nm,n,k\n500,1,0\n600,1,-2\n").unwrap_err();
    says(&e.to_string(), &["f.csv, row 1 k", "k = -2"]);
    // A valid file, for contrast (comments, blank lines and spaces are allowed).
    let t = library::parse_nk_csv(
        "f.csv",
        "# data\nwavelength_nm, n, k\n\n500, 1.5, 0\n600, 1.4, 0.1\n",
    )
    .unwrap();
    assert_eq!(t.range_nm(), (500.0, 600.0));
}

#[test]
fn invalid_formulas() {
    let e = Material::sellmeier("bad", &[(1.0, 0.01)], Some((300.0, 200.0))).unwrap_err();
    says(&e.to_string(), &["bad", "300-200 nm", "increasing"]);
    let e = Material::cauchy("bad", &[1.5, f64::NAN], None).unwrap_err();
    says(&e.to_string(), &["bad", "finite"]);
    // n² ≤ 0 at the wavelength asked for.
    let e = Material::sellmeier("bad", &[(-2.0, 0.0)], None)
        .unwrap()
        .index_at(500.0)
        .unwrap_err();
    assert!(matches!(e, Error::FormulaInvalid { .. }), "{e:?}");
    says(&e.to_string(), &["bad", "500 nm", "n^2 <= 0"]);
    // And named by its place when sampled in a stack.
    let layer = Layer::new(
        Material::sellmeier("bad", &[(-2.0, 0.0)], None).unwrap(),
        10.0,
    );
    let stack = Stack::new(constant(1.0, 0.0), vec![layer], constant(1.5, 0.0)).unwrap();
    says(
        &stack.sample(500.0).unwrap_err().to_string(),
        &["layer 1 (bad)", "500 nm"],
    );
}

#[test]
fn unknown_library_material() {
    let e = library::from_name("unobtainium").unwrap_err();
    assert!(
        matches!(
            e,
            Error::UnknownName {
                kind: NameKind::Material,
                ..
            }
        ),
        "{e:?}"
    );
    says(&e.to_string(), &["unknown material 'unobtainium'"]);
}

/// Regression: extreme numbers in messages used to print as hundreds of digits.
#[test]
fn extreme_values_print_compactly() {
    let m = multifilm::Material::table("t", &[[400.0, 1.5, 0.0], [600.0, 1.6, 0.0]]).unwrap();
    let msg = m.index_at(1e-300).unwrap_err().to_string();
    assert!(
        msg.contains("wavelength 1e-300 nm") && msg.contains("400-600 nm"),
        "{msg}"
    );
    assert!(msg.len() < 200, "{msg}");
}
