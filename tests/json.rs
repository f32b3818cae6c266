//! JSON stack files: every form of material, and errors that say where they are.
#![cfg(feature = "serde")]

use multifilm::json::{load_stack, stack_from_str};

fn err(text: &str) -> String {
    stack_from_str(text, None)
        .expect_err("expected an error")
        .to_string()
}

/// Asserts that each stack text fails to parse with a message containing every given fragment.
fn assert_errors(cases: &[(&str, &[&str])]) {
    for (text, fragments) in cases {
        let msg = err(text);
        for fragment in *fragments {
            assert!(msg.contains(fragment), "{text}: {msg}");
        }
    }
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

/// Writes `rows` (after the header `wavelength_nm,n,k`) to `dir/data/{name}.csv` and a one-layer
/// stack file `dir/{name}.json` that names it by the relative path; returns the stack file's path.
fn write_csv_stack(dir: &std::path::Path, name: &str, rows: &str) -> std::path::PathBuf {
    std::fs::write(
        dir.join(format!("data/{name}.csv")),
        format!("wavelength_nm,n,k\n{rows}"),
    )
    .unwrap();
    let json = dir.join(format!("{name}.json"));
    let layer = format!(r#"{{"material": {{"csv": "data/{name}.csv"}}, "thickness_nm": 10}}"#);
    std::fs::write(
        &json,
        format!(r#"{{"layers": [{layer}], "substrate": {{"n": 1.5}}}}"#),
    )
    .unwrap();
    json
}

#[test]
fn csv_paths_are_relative_to_the_stack_file() {
    let dir = std::env::temp_dir().join(format!("multifilm-json-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("data")).unwrap();
    let good = write_csv_stack(&dir, "m", "400,1.5,0.1\n800,1.7,0.3\n");
    let stack = load_stack(&good).unwrap();
    let n = stack.layers()[0].material.index_at(600.0).unwrap();
    assert!((n.re - 1.6).abs() < 1e-15 && (n.im - 0.2).abs() < 1e-15);
    let bad = write_csv_stack(&dir, "bad", "400,1.5,0.1\n300,1.7,0.3\n");
    let msg = load_stack(&bad).unwrap_err().to_string();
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
    assert_errors(&[
        (
            r#"{"substrate": {"n": 1.5}, "colour": 1}"#,
            &["stack: unknown field 'colour'"],
        ),
        (
            r#"{"layers": [{"material": 1.4, "thickness": 5}], "substrate": 1.5}"#,
            &["layers[0]: unknown field 'thickness'"],
        ),
        (
            r#"{"substrate": {"n": 1.5, "kk": 0}}"#,
            &["substrate: unknown field 'kk'"],
        ),
        (
            r#"{"substrate": 1.5, "roughness": {"rms_height_nm": 1, "correlation_length_nm": 2, "sigma": 3}}"#,
            &["roughness: unknown field 'sigma'"],
        ),
    ]);
}

#[test]
fn wrong_types_are_errors_with_their_path() {
    assert_errors(&[
        (
            r#"{"layers": [{"material": 1.4, "thickness_nm": "5"}], "substrate": 1.5}"#,
            &["layers[0].thickness_nm: expected a number, found a string"],
        ),
        (
            r#"{"layers": {"material": 1.4}, "substrate": 1.5}"#,
            &["layers: expected an array, found an object"],
        ),
        (
            r#"{"layers": [{"material": [1.4], "thickness_nm": 5}], "substrate": 1.5}"#,
            &["layers[0].material: expected a material"],
        ),
        (
            r#"{"substrate": {"table": [[400, 1.5], [500, 1.5, 0]]}}"#,
            &["substrate.table[0]: expected [wavelength_nm, n, k]"],
        ),
        (
            r#"{"substrate": {"n": 1.5, "clamp": "yes"}}"#,
            &["substrate.clamp: expected true or false"],
        ),
        (r#"{"ambient": 1.0}"#, &["missing field 'substrate'"]),
        (
            r#"{"layers": [{"thickness_nm": 5}], "substrate": 1.5}"#,
            &["layers[0]: missing field 'material'"],
        ),
        ("[1, 2]", &["stack: expected an object, found an array"]),
    ]);
}

#[test]
fn invalid_values_name_the_place_and_value() {
    assert_errors(&[
        (
            r#"{"layers": [{"material": {"n": 1.4, "k": -0.1}, "thickness_nm": 5}], "substrate": 1.5}"#,
            &["layers[0].material", "k = -0.1 must be >= 0"],
        ),
        (
            r#"{"layers": [{"material": {"n": 0}, "thickness_nm": 5}], "substrate": 1.5}"#,
            &["n = 0 must be > 0"],
        ),
        (
            r#"{"layers": [{"material": 1.4, "thickness_nm": -2}], "substrate": 1.5}"#,
            &["layer 1: thickness_nm = -2 must be >= 0"],
        ),
        (
            r#"{"ambient": {"n": 1.0, "k": 0.5}, "substrate": 1.5}"#,
            &["must not absorb", "k = 0.5"],
        ),
        (
            r#"{"ambient": -1, "substrate": 1.5}"#,
            &["ambient", "n = -1 must be > 0"],
        ),
        (
            r#"{"substrate": {"table": [[400, 1.5, 0]]}}"#,
            &["at least two points, it has 1"],
        ),
        (
            r#"{"substrate": {"table": [[400, 1.5, 0], [400, 1.6, 0]]}}"#,
            &["row 1 has 400 nm after 400 nm"],
        ),
        (
            r#"{"substrate": "unobtainium"}"#,
            &["unknown material 'unobtainium'"],
        ),
        (
            r#"{"substrate": 1.5, "roughness": {"rms_height_nm": -1, "correlation_length_nm": 300}}"#,
            &["rms_height_nm", "-1 must be >= 0"],
        ),
        (
            r#"{"layers": [{"material": {"n": 1.0, "k": 3.0}, "thickness_nm": 5}], "substrate": 1.5,
                     "roughness": {"rms_height_nm": 10, "correlation_length_nm": 300}}"#,
            &["above a rough substrate must be transparent"],
        ),
        (
            r#"{"substrate": {"cauchy": [1.5], "range_nm": [500, 400]}}"#,
            &["must be finite, positive and increasing"],
        ),
    ]);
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
