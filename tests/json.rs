//! JSON stack files: every form of material, and errors that say where they are.
#![cfg(feature = "serde")]

use multifilm::json::{load_stack, stack_from_str};

fn err(text: &str) -> String {
    stack_from_str(text, None)
        .expect_err("expected an error")
        .to_string()
}

#[test]
fn every_material_form_parses() {
    let stack = stack_from_str(
        r#"{
          "ambient": 1.0,
          "layers": [
            {"material": {"n": 1.4, "k": 0.0}, "thickness_nm": 100},
            {"material": 2.0, "thickness_nm": 50},
            {"material": {"table": [[400, 0.2, 2.0], [600, 0.4, 3.0]], "name": "my metal"}, "thickness_nm": 5},
            {"material": {"cauchy": [1.45, 0.0036], "range_nm": [300, 900]}, "thickness_nm": 10},
            {"material": {"sellmeier": [[0.6961663, 0.00467914826], [0.4079426, 0.0135120631], [0.8974794, 97.9340025]]}, "thickness_nm": 10}
          ],
          "substrate": "air",
          "roughness": {"rms_height_nm": 25, "correlation_length_nm": 300}
        }"#,
        None,
    )
    .unwrap();
    assert_eq!(stack.layers().len(), 5);
    assert_eq!(stack.layers()[2].material.name(), "my metal");
    let at_500 = stack.layers()[2].material.index_at(500.0).unwrap();
    assert!((at_500.re - 0.3).abs() < 1e-15 && (at_500.im - 2.5).abs() < 1e-15);
    // Cauchy at 0.5 µm: 1.45 + 0.0036/0.25.
    let c = stack.layers()[3].material.index_at(500.0).unwrap();
    assert!((c.re - (1.45 + 0.0036 / 0.25)).abs() < 1e-15);
    // Malitson's fused silica (Sellmeier with C = coefficient²) at 587.56 nm: 1.45846.
    let s = stack.layers()[4].material.index_at(587.5618).unwrap();
    assert!((s.re - 1.4584637).abs() < 2e-7, "{}", s.re);
    assert_eq!(stack.roughness().unwrap().rms_height_nm, 25.0);
}

#[test]
fn csv_paths_are_relative_to_the_stack_file() {
    let dir = std::env::temp_dir().join(format!("multifilm-json-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("data")).unwrap();
    std::fs::write(
        dir.join("data/m.csv"),
        "wavelength_nm,n,k\n400,1.5,0.1\n800,1.7,0.3\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("stack.json"),
        r#"{"layers": [{"material": {"csv": "data/m.csv"}, "thickness_nm": 10}], "substrate": {"n": 1.5}}"#,
    )
    .unwrap();
    let stack = load_stack(&dir.join("stack.json")).unwrap();
    let n = stack.layers()[0].material.index_at(600.0).unwrap();
    assert!((n.re - 1.6).abs() < 1e-15 && (n.im - 0.2).abs() < 1e-15);
    std::fs::write(
        dir.join("data/bad.csv"),
        "wavelength_nm,n,k\n400,1.5,0.1\n300,1.7,0.3\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("bad.json"),
        r#"{"layers": [{"material": {"csv": "data/bad.csv"}, "thickness_nm": 10}], "substrate": {"n": 1.5}}"#,
    )
    .unwrap();
    let msg = load_stack(&dir.join("bad.json")).unwrap_err().to_string();
    assert!(
        msg.contains("layers[0].material") && msg.contains("row 1 has 300 nm after 400 nm"),
        "{msg}"
    );
    let msg = stack_from_str(r#"{"substrate": {"csv": "nope.csv"}}"#, Some(&dir))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("substrate.csv: cannot read CSV file"), "{msg}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn malformed_json_gives_line_and_column() {
    let msg = err("{\n  \"ambient\": 1.0,\n  \"substrate\": [1, }\n}");
    assert!(msg.contains("malformed JSON at line 3"), "{msg}");
}

#[test]
fn unknown_fields_are_errors_with_their_path() {
    assert!(
        err(r#"{"substrate": {"n": 1.5}, "colour": 1}"#).contains("stack: unknown field 'colour'")
    );
    let msg = err(r#"{"layers": [{"material": 1.4, "thickness": 5}], "substrate": 1.5}"#);
    assert!(
        msg.contains("layers[0]: unknown field 'thickness'"),
        "{msg}"
    );
    let msg = err(r#"{"substrate": {"n": 1.5, "kk": 0}}"#);
    assert!(msg.contains("substrate: unknown field 'kk'"), "{msg}");
    let msg = err(
        r#"{"substrate": 1.5, "roughness": {"rms_height_nm": 1, "correlation_length_nm": 2, "sigma": 3}}"#,
    );
    assert!(msg.contains("roughness: unknown field 'sigma'"), "{msg}");
}

#[test]
fn wrong_types_are_errors_with_their_path() {
    let msg = err(r#"{"layers": [{"material": 1.4, "thickness_nm": "5"}], "substrate": 1.5}"#);
    assert!(
        msg.contains("layers[0].thickness_nm: expected a number, found a string"),
        "{msg}"
    );
    let msg = err(r#"{"layers": {"material": 1.4}, "substrate": 1.5}"#);
    assert!(
        msg.contains("layers: expected an array, found an object"),
        "{msg}"
    );
    let msg = err(r#"{"layers": [{"material": [1.4], "thickness_nm": 5}], "substrate": 1.5}"#);
    assert!(
        msg.contains("layers[0].material: expected a material"),
        "{msg}"
    );
    let msg = err(r#"{"substrate": {"table": [[400, 1.5], [500, 1.5, 0]]}}"#);
    assert!(
        msg.contains("substrate.table[0]: expected [wavelength_nm, n, k]"),
        "{msg}"
    );
    let msg = err(r#"{"substrate": {"n": 1.5, "clamp": "yes"}}"#);
    assert!(
        msg.contains("substrate.clamp: expected true or false"),
        "{msg}"
    );
    assert!(err(r#"{"ambient": 1.0}"#).contains("missing field 'substrate'"));
    let msg = err(r#"{"layers": [{"thickness_nm": 5}], "substrate": 1.5}"#);
    assert!(msg.contains("layers[0]: missing field 'material'"), "{msg}");
    assert!(err("[1, 2]").contains("stack: expected an object, found an array"));
}

#[test]
fn invalid_values_name_the_place_and_value() {
    let msg = err(
        r#"{"layers": [{"material": {"n": 1.4, "k": -0.1}, "thickness_nm": 5}], "substrate": 1.5}"#,
    );
    assert!(
        msg.contains("layers[0].material") && msg.contains("k = -0.1 must be >= 0"),
        "{msg}"
    );
    let msg = err(r#"{"layers": [{"material": {"n": 0}, "thickness_nm": 5}], "substrate": 1.5}"#);
    assert!(msg.contains("n = 0 must be > 0"), "{msg}");
    let msg = err(r#"{"layers": [{"material": 1.4, "thickness_nm": -2}], "substrate": 1.5}"#);
    assert!(
        msg.contains("layer 1: thickness_nm = -2 must be >= 0"),
        "{msg}"
    );
    let msg = err(r#"{"ambient": {"n": 1.0, "k": 0.5}, "substrate": 1.5}"#);
    assert!(
        msg.contains("must not absorb") && msg.contains("k = 0.5"),
        "{msg}"
    );
    let msg = err(r#"{"ambient": -1, "substrate": 1.5}"#);
    assert!(
        msg.contains("ambient") && msg.contains("n = -1 must be > 0"),
        "{msg}"
    );
    let msg = err(r#"{"substrate": {"table": [[400, 1.5, 0]]}}"#);
    assert!(msg.contains("at least two points, it has 1"), "{msg}");
    let msg = err(r#"{"substrate": {"table": [[400, 1.5, 0], [400, 1.6, 0]]}}"#);
    assert!(msg.contains("row 1 has 400 nm after 400 nm"), "{msg}");
    let msg = err(r#"{"substrate": "unobtainium"}"#);
    assert!(msg.contains("unknown material 'unobtainium'"), "{msg}");
    let msg = err(
        r#"{"substrate": 1.5, "roughness": {"rms_height_nm": -1, "correlation_length_nm": 300}}"#,
    );
    assert!(
        msg.contains("rms_height_nm") && msg.contains("-1 must be >= 0"),
        "{msg}"
    );
    let msg = err(
        r#"{"layers": [{"material": {"n": 1.0, "k": 3.0}, "thickness_nm": 5}], "substrate": 1.5,
                     "roughness": {"rms_height_nm": 10, "correlation_length_nm": 300}}"#,
    );
    assert!(
        msg.contains("above a rough substrate must be transparent"),
        "{msg}"
    );
    let msg = err(r#"{"substrate": {"cauchy": [1.5], "range_nm": [500, 400]}}"#);
    assert!(
        msg.contains("must be finite, positive and increasing"),
        "{msg}"
    );
}

#[test]
fn clamping_is_explicit() {
    let strict = stack_from_str(
        r#"{"substrate": {"table": [[400, 1.5, 0], [600, 1.6, 0]]}}"#,
        None,
    )
    .unwrap();
    let msg = strict.sample(700.0).unwrap_err().to_string();
    assert!(
        msg.contains("substrate") && msg.contains("700 nm") && msg.contains("400-600 nm"),
        "{msg}"
    );
    let clamped = stack_from_str(
        r#"{"substrate": {"table": [[400, 1.5, 0], [600, 1.6, 0]], "clamp": true}}"#,
        None,
    )
    .unwrap();
    assert_eq!(clamped.substrate().index_at(700.0).unwrap().re, 1.6);
}
