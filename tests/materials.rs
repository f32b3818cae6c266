//! The built-in material library (issue 3): data integrity, interpolation, the dispersion
//! formulas against their published check values, sanity values with sources, names, range and
//! validation errors, and the reflectance of the bare metals.
//!
//! The expected values here never come from the library: tables are re-parsed from the embedded
//! CSV text by the small parser below, formula check values are read from the TOML text, and
//! sanity values are quoted from the literature or from `data/README.md` (computed there by an
//! independent Python script, `provenance/sanity.py`).

use multifilm::library::{self, EntryKind};
use multifilm::{Complex64, Dispersion, Error, Layer, Material, NameKind, Stack};

/// Every CSV of `data/nk/`, by stem, as the test sees it (independently of the library).
macro_rules! csv_tables {
    ($($stem:literal),* $(,)?) => {
        &[$(($stem, include_str!(concat!("../data/nk/", $stem, ".csv")))),*]
    };
}
const CSV: &[(&str, &str)] = csv_tables!(
    "Ag_JohnsonChristy1972",
    "Ag_McPeak2015",
    "Au_JohnsonChristy1972",
    "Au_McPeak2015",
    "Cu_JohnsonChristy1972",
    "Cu_McPeak2015",
    "Al_Rakic1995",
    "Al_McPeak2015",
    "Si_AspnesStudna1983",
    "Si_Green2008",
    "TiO2_Siefke2016",
    "ZnS_OzakiAdachi1993",
    "H2O_HaleQuerry1973",
    "N-BK7_SCHOTT_k",
);
const TOML: &str = include_str!("../data/dispersion/dielectrics.toml");

/// The columns of a CSV table: the header names and the rows, parsed without the library.
fn columns(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header = lines
        .next()
        .expect("header")
        .split(',')
        .map(|s| s.trim().to_string())
        .collect::<Vec<_>>();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|f| f.trim().parse::<f64>().expect("number"))
                .collect::<Vec<_>>()
        })
        .collect::<Vec<_>>();
    (header, rows)
}

/// `[wavelength_nm, n, k]` rows of an n,k table.
fn nk_rows(stem: &str) -> Vec<[f64; 3]> {
    let (_, text) = CSV.iter().find(|(s, _)| *s == stem).expect("stem");
    let (header, rows) = columns(text);
    assert_eq!(header, ["wavelength_nm", "n", "k"], "{stem}");
    rows.iter().map(|r| [r[0], r[1], r[2]]).collect()
}

fn nk_stems() -> impl Iterator<Item = &'static str> {
    CSV.iter()
        .map(|(s, _)| *s)
        .filter(|s| *s != "N-BK7_SCHOTT_k")
}

/// Normal-incidence reflectance of the bare material in air, through the crate's stack.
fn bare_reflectance(material: &Material, wavelength_nm: f64) -> f64 {
    let stack = Stack::with_ambient_index(1.0, vec![], material.clone()).unwrap();
    stack.sample(wavelength_nm).unwrap().evaluate(1.0).r()
}

/// |(1 − ñ)/(1 + ñ)|², the textbook normal-incidence reflectance from air.
fn fresnel_normal(index: Complex64) -> f64 {
    ((Complex64::new(1.0, 0.0) - index) / (Complex64::new(1.0, 0.0) + index)).norm_sqr()
}

// ---------------------------------------------------------------------------------------------
// Data integrity

#[test]
fn every_data_file_is_in_the_library_and_in_this_test() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/nk");
    let mut stems: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    stems.sort();
    let mut listed: Vec<String> = CSV.iter().map(|(s, _)| s.to_string()).collect();
    listed.sort();
    assert_eq!(
        stems, listed,
        "tests/materials.rs must list every data/nk file"
    );
    for stem in &stems {
        assert!(library::from_name(stem).is_ok(), "{stem}");
        assert!(
            library::entries().iter().any(|e| e.name == stem),
            "{stem} missing from entries()"
        );
    }
    let sections = toml_sections();
    assert_eq!(sections.len(), 13);
    for (name, _) in &sections {
        let m = library::from_name(name).unwrap();
        assert_eq!(m.name(), name);
        assert!(matches!(m.dispersion(), Dispersion::Formula { .. }));
    }
}

#[test]
fn every_table_is_sorted_finite_and_physical() {
    for (stem, text) in CSV {
        let (header, rows) = columns(text);
        assert!(rows.len() >= 2, "{stem}");
        assert_eq!(header[0], "wavelength_nm", "{stem}");
        let n_col = header.iter().position(|h| h == "n");
        let k_col = header.iter().position(|h| h == "k").expect("k column");
        for (i, r) in rows.iter().enumerate() {
            assert_eq!(r.len(), header.len(), "{stem} row {i}");
            assert!(r.iter().all(|v| v.is_finite()), "{stem} row {i}");
            assert!(r[0] > 0.0, "{stem} row {i}");
            if i > 0 {
                assert!(r[0] > rows[i - 1][0], "{stem} row {i} not increasing");
            }
            if let Some(c) = n_col {
                assert!(r[c] > 0.0, "{stem} row {i}: n = {}", r[c]);
            }
            assert!(r[k_col] >= 0.0, "{stem} row {i}: k = {}", r[k_col]);
        }
    }
}

#[test]
fn library_tables_hold_exactly_the_csv_numbers() {
    for stem in nk_stems() {
        let rows = nk_rows(stem);
        let m = library::from_name(stem).unwrap();
        assert_eq!(m.name(), stem);
        let Dispersion::Table(t) = m.dispersion() else {
            panic!("{stem} is not a table");
        };
        let w: Vec<f64> = rows.iter().map(|r| r[0]).collect();
        let n: Vec<f64> = rows.iter().map(|r| r[1]).collect();
        let k: Vec<f64> = rows.iter().map(|r| r[2]).collect();
        assert_eq!(t.wavelengths_nm(), &w[..], "{stem}");
        assert_eq!(t.n(), &n[..], "{stem}");
        assert_eq!(t.k(), &k[..], "{stem}");
        assert_eq!(m.range_nm(), Some((w[0], w[w.len() - 1])), "{stem}");
    }
}

#[test]
fn point_counts_match_the_data_readme() {
    // data/README.md, "range, points" column.
    let expected = [
        ("Ag_JohnsonChristy1972", 49),
        ("Ag_McPeak2015", 141),
        ("Au_JohnsonChristy1972", 49),
        ("Au_McPeak2015", 141),
        ("Cu_JohnsonChristy1972", 49),
        ("Cu_McPeak2015", 141),
        ("Al_Rakic1995", 206),
        ("Al_McPeak2015", 297),
        ("Si_AspnesStudna1983", 46),
        ("Si_Green2008", 121),
        ("TiO2_Siefke2016", 1208),
        ("ZnS_OzakiAdachi1993", 500),
        ("H2O_HaleQuerry1973", 169),
        ("N-BK7_SCHOTT_k", 25),
    ];
    for (stem, points) in expected {
        let entry = library::entries().iter().find(|e| e.name == stem).unwrap();
        let got = match entry.kind {
            EntryKind::Table { points } | EntryKind::KTable { points, .. } => points,
            _ => panic!("{stem} is not a table entry"),
        };
        assert_eq!(got, points, "{stem}");
    }
}

// ---------------------------------------------------------------------------------------------
// Interpolation

#[test]
fn interpolation_is_exact_at_data_points_and_linear_between() {
    for stem in nk_stems() {
        let rows = nk_rows(stem);
        let m = library::from_name(stem).unwrap();
        for r in &rows {
            let got = m.index_at(r[0]).unwrap();
            assert_eq!((got.re, got.im), (r[1], r[2]), "{stem} at {} nm", r[0]);
        }
        for pair in rows.windows(2) {
            let ([w0, n0, k0], [w1, n1, k1]) = (pair[0], pair[1]);
            for t in [0.5, 0.25] {
                let w = w0 * (1.0 - t) + w1 * t;
                if !(w > w0 && w < w1) {
                    continue;
                }
                let got = m.index_at(w).unwrap();
                let n = n0 * (1.0 - t) + n1 * t;
                let k = k0 * (1.0 - t) + k1 * t;
                // Tolerance: rounding of t and of the blend, a few ulps of the values.
                let tol = |a: f64, b: f64| 1e-12 * (a.abs() + b.abs()) + 1e-300;
                assert!(
                    (got.re - n).abs() <= tol(n0, n1),
                    "{stem} n at {w} nm: {} vs {n}",
                    got.re
                );
                assert!(
                    (got.im - k).abs() <= tol(k0, k1),
                    "{stem} k at {w} nm: {} vs {k}",
                    got.im
                );
            }
        }
    }
}

#[test]
fn bk7_combines_the_formula_n_with_the_k_table() {
    let (_, text) = CSV.iter().find(|(s, _)| *s == "N-BK7_SCHOTT_k").unwrap();
    let (header, rows) = columns(text);
    assert_eq!(header, ["wavelength_nm", "k"]);
    let bk7 = library::from_name("BK7").unwrap();
    assert_eq!(bk7.name(), "N-BK7_SCHOTT");
    assert_eq!(library::from_name("N-BK7_SCHOTT_k").unwrap(), bk7);
    assert_eq!(library::from_name("n-bk7").unwrap(), bk7);
    assert_eq!(bk7.range_nm(), Some((300.0, 2500.0)));
    for r in &rows {
        let got = bk7.index_at(r[0]).unwrap();
        assert_eq!(got.im, r[1], "k at {} nm", r[0]);
    }
    for pair in rows.windows(2) {
        let w = 0.5 * (pair[0][0] + pair[1][0]);
        let k = 0.5 * (pair[0][1] + pair[1][1]);
        let got = bk7.index_at(w).unwrap().im;
        assert!((got - k).abs() <= 1e-12 * k, "k at {w} nm: {got} vs {k}");
    }
    // n from the SCHOTT formula: n_d = 1.51680 (SCHOTT N-BK7 data sheet).
    assert!((bk7.index_at(587.5618).unwrap().re - 1.51680).abs() < 5e-6);
}

// ---------------------------------------------------------------------------------------------
// Formulas

/// One `check` value: wavelength in µm, n, and n as written.
type Check = (f64, f64, String);

/// `(name, checks)` for every entry of dielectrics.toml.
fn toml_sections() -> Vec<(String, Vec<Check>)> {
    let mut out: Vec<(String, Vec<Check>)> = Vec::new();
    for line in TOML.lines() {
        let line = line.trim();
        if let Some(name) = line.strip_prefix("[\"").and_then(|l| l.strip_suffix("\"]")) {
            out.push((name.to_string(), Vec::new()));
        } else if let Some(list) = line.strip_prefix("check = ") {
            let checks = list
                .trim_start_matches('[')
                .trim_end_matches(']')
                .split("], [")
                .map(|pair| {
                    let (w, n) = pair.split_once(", ").expect("pair");
                    (w.parse().unwrap(), n.parse().unwrap(), n.to_string())
                })
                .collect();
            out.last_mut().expect("check before any section").1 = checks;
        }
    }
    out
}

#[test]
fn formulas_reproduce_every_check_value_to_its_digits() {
    let sections = toml_sections();
    let mut checked = 0;
    for (name, checks) in &sections {
        assert!(checks.len() >= 5, "{name}: {} checks", checks.len());
        let m = library::from_name(name).unwrap();
        for (w_um, n, text) in checks {
            // The provenance script wrote round(n, 7), shortest repr: at most 7 decimals.
            let decimals = text.split_once('.').map_or(0, |(_, d)| d.len());
            assert!(decimals <= 7, "{name}: {text}");
            let got = m.index_at(w_um * 1000.0).unwrap();
            assert!(
                (got.re - n).abs() <= 0.5e-7 + 1e-13,
                "{name} at {w_um} um: {} vs {text}",
                got.re
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 75); // 10 entries × 6 wavelengths + 3 × 5 (ranges starting above 400 nm)
}

#[test]
fn formula_indices_at_the_d_line_match_the_published_values() {
    // data/README.md, "Index values at the d line", and the original papers / data sheet.
    let d_line = [
        ("SiO2", 1.45846),                      // Malitson 1965
        ("MgF2_o_Dodge1984", 1.37774),          // Dodge 1984
        ("MgF2_e_Dodge1984", 1.38956),          // Dodge 1984
        ("Al2O3_o_MalitsonDodge1972", 1.76817), // Malitson & Dodge 1972
        ("Al2O3_e_MalitsonDodge1972", 1.76010),
        ("TiO2_rutile_o_Devore1951", 2.61426),
        ("TiO2_rutile_e_Devore1951", 2.91035),
        ("Si3N4_Luke2015", 2.04581),
        ("Si3N4_Philipp1973", 2.01673),
        ("ZnS_Debenham1984", 2.36769),
        ("ZnS_Amotchkina2020", 2.36807),
        ("H2O", 1.33340), // Daimon & Masumura 2007, 20 °C
        ("BK7", 1.51680), // SCHOTT n_d
    ];
    for (name, n_d) in d_line {
        let n = library::from_name(name)
            .unwrap()
            .index_at(587.56)
            .unwrap()
            .re;
        assert!((n - n_d).abs() < 1e-5, "{name}: {n} vs {n_d}");
    }
}

// ---------------------------------------------------------------------------------------------
// Sanity values with sources

#[test]
fn sanity_values_from_the_literature() {
    let at = |name: &str, w: f64| library::from_name(name).unwrap().index_at(w).unwrap();
    // Johnson & Christy 1972, Table I (interpolated to 550 nm: data/README.md gives 0.0596 + 3.597i).
    let ag = at("Ag_JohnsonChristy1972", 550.0);
    assert!(
        (ag.re - 0.060).abs() < 0.002 && (ag.im - 3.60).abs() < 0.01,
        "{ag}"
    );
    // Johnson & Christy 1972: Au ≈ 0.42 + 2.47i at 550 nm (0.43 + 2.455i tabulated at 548.6 nm).
    let au = at("Au_JohnsonChristy1972", 550.0);
    assert!(
        (au.re - 0.42).abs() < 0.01 && (au.im - 2.47).abs() < 0.01,
        "{au}"
    );
    // Fused silica at the d line (587.6 nm): 1.45846 (Malitson 1965).
    let silica = at("SiO2_fused_Malitson1965", 587.6);
    assert!(
        (silica.re - 1.45846).abs() < 1e-5 && silica.im == 0.0,
        "{silica}"
    );
    // data/README.md sanity table at 550 nm (independent Python interpolation).
    for (name, n, k, tol_n, tol_k) in [
        ("Ag_McPeak2015", 0.0438, 3.610, 5e-4, 5e-3),
        ("Au_McPeak2015", 0.324, 2.597, 5e-3, 5e-3),
        ("Cu_JohnsonChristy1972", 1.007, 2.582, 5e-3, 5e-3),
        ("Al_Rakic1995", 1.015, 6.63, 5e-3, 5e-2),
        ("Al_McPeak2015", 0.789, 5.85, 5e-3, 5e-2),
        ("Si_AspnesStudna1983", 4.087, 0.041, 5e-3, 5e-3),
        ("Si_Green2008", 4.077, 0.028, 5e-3, 5e-3),
        ("H2O_HaleQuerry1973", 1.333, 0.0, 5e-4, 1e-8),
    ] {
        let got = at(name, 550.0);
        assert!(
            (got.re - n).abs() < tol_n && (got.im - k).abs() < tol_k,
            "{name} at 550 nm: {got} vs {n} + {k}i"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Names

#[test]
fn short_names_resolve_to_the_documented_defaults() {
    let defaults = [
        ("Ag", "Ag_McPeak2015"),
        ("Au", "Au_McPeak2015"),
        ("Cu", "Cu_McPeak2015"),
        ("Al", "Al_McPeak2015"),
        ("Si", "Si_Green2008"),
        ("SiO2", "SiO2_fused_Malitson1965"),
        ("MgF2", "MgF2_o_Dodge1984"),
        ("TiO2", "TiO2_Siefke2016"),
        ("Al2O3", "Al2O3_o_MalitsonDodge1972"),
        ("Si3N4", "Si3N4_Luke2015"),
        ("ZnS", "ZnS_OzakiAdachi1993"),
        ("H2O", "H2O_DaimonMasumura2007_20C"),
        ("BK7", "N-BK7_SCHOTT"),
    ];
    for (short, target) in defaults {
        let m = library::from_name(short).unwrap();
        assert_eq!(m.name(), target, "{short}");
        assert_eq!(m, library::from_name(target).unwrap());
        let entry = library::entries().iter().find(|e| e.name == short).unwrap();
        let EntryKind::Default { target: t, reason } = &entry.kind else {
            panic!("{short} is not a default entry");
        };
        assert_eq!(*t, target);
        assert!(reason.len() > 20, "{short}: the reason must be stated");
        // Every default covers the visible range, 360–830 nm, at every nm.
        for w in 360..=830 {
            let n = m.index_at(f64::from(w));
            assert!(n.is_ok(), "{short} at {w} nm: {n:?}");
        }
    }
    for unit in ["air", "vacuum", "Air", "VACUUM"] {
        let m = library::from_name(unit).unwrap();
        assert_eq!(m.index_at(550.0).unwrap(), Complex64::new(1.0, 0.0));
        assert!(m.is_constant());
    }
}

#[test]
fn lookup_is_case_insensitive_and_material_named_agrees() {
    for spelling in ["Ag", "ag", "AG", " aG "] {
        assert_eq!(
            library::from_name(spelling).unwrap().name(),
            "Ag_McPeak2015"
        );
    }
    assert_eq!(
        library::from_name("ag_johnsonchristy1972").unwrap().name(),
        "Ag_JohnsonChristy1972"
    );
    assert_eq!(
        library::from_name("SIO2_FUSED_MALITSON1965")
            .unwrap()
            .name(),
        "SiO2_fused_Malitson1965"
    );
    assert_eq!(
        library::from_name("si").unwrap(),
        library::from_name("Si_Green2008").unwrap()
    );
    assert!(matches!(
        library::from_name("nope"),
        Err(Error::UnknownName {
            kind: NameKind::Material,
            ..
        })
    ));
}

#[test]
fn unknown_names_suggest_the_closest_names() {
    let suggest = |name: &str| match library::from_name(name) {
        Err(Error::UnknownName {
            kind: NameKind::Material,
            name: asked,
            suggestions,
        }) => {
            assert_eq!(asked, name);
            assert!(!suggestions.is_empty() && suggestions.len() <= 4);
            suggestions
        }
        other => panic!("{name}: {other:?}"),
    };
    assert_eq!(suggest("Agg")[0], "Ag");
    assert_eq!(suggest("Au2")[0], "Au");
    assert_eq!(suggest("ag_johnson")[0], "Ag_JohnsonChristy1972");
    assert_eq!(suggest("Si_Green")[0], "Si_Green2008");
    assert_eq!(suggest("SiO3")[0], "SiO2");
    assert_eq!(suggest("mgf2_o")[0], "MgF2_o_Dodge1984");
    assert_eq!(suggest("vacum")[0], "vacuum");
    let mcpeak = suggest("mcpeak");
    assert!(mcpeak.iter().all(|s| s.contains("McPeak")), "{mcpeak:?}");
    let message = library::from_name("Agg").unwrap_err().to_string();
    assert!(
        message.starts_with("unknown material 'Agg'; did you mean Ag"),
        "{message}"
    );
}

/// The English names resolve to the same datasets as the chemical short names.
#[test]
fn english_names_are_the_short_names_datasets() {
    for (english, short) in [
        ("silver", "Ag"),
        ("Gold", "Au"),
        ("copper", "Cu"),
        ("aluminium", "Al"),
        ("ALUMINUM", "Al"),
        ("silicon", "Si"),
        ("silica", "SiO2"),
        (" fused silica ", "SiO2"),
        ("magnesium fluoride", "MgF2"),
        ("titania", "TiO2"),
        ("sapphire", "Al2O3"),
        ("silicon nitride", "Si3N4"),
        ("zinc sulfide", "ZnS"),
        ("water", "H2O"),
    ] {
        let (a, b) = (
            library::from_name(english).unwrap(),
            library::from_name(short).unwrap(),
        );
        assert_eq!(a.name(), b.name(), "{english}");
        for w in [360.0, 550.0, 830.0] {
            assert_eq!(
                a.index_at(w).unwrap(),
                b.index_at(w).unwrap(),
                "{english} at {w} nm"
            );
        }
    }
    assert!(library::from_name("golde").is_err());
}

#[test]
fn entries_list_every_name_with_source_and_range() {
    let entries = library::entries();
    // short names (14 chemical, 14 English), air/vacuum, 14 tables, 13 formulas
    assert_eq!(entries.len(), 14 + 14 + 2 + 14 + 13);
    for e in entries {
        let m = library::from_name(e.name).unwrap();
        assert_eq!(e.range_nm, m.range_nm(), "{}", e.name);
        let line = e.to_string();
        assert!(line.starts_with(e.name), "{line}");
        if let Some((lo, hi)) = e.range_nm {
            assert!(line.contains(&format!("{lo}-{hi} nm")), "{line}");
        }
        if !matches!(e.kind, EntryKind::Constant { .. }) {
            assert!(!e.source.is_empty() && line.contains(e.source), "{line}");
            assert!(e.licence.starts_with("CC0 1.0"), "{line}");
        }
    }
    let ag = entries
        .iter()
        .find(|e| e.name == "Ag_JohnsonChristy1972")
        .unwrap();
    assert_eq!(ag.range_nm, Some((187.9, 1937.0)));
    assert!(ag.source.contains("Johnson") && ag.source.contains("4370"));
}

// ---------------------------------------------------------------------------------------------
// Range errors

#[test]
fn out_of_range_is_an_error_naming_material_range_and_wavelength() {
    let ag = library::from_name("Ag").unwrap();
    match ag.index_at(250.0) {
        Err(Error::WavelengthOutOfRange {
            what,
            wavelength_nm,
            min_nm,
            max_nm,
        }) => {
            assert_eq!(what, "Ag_McPeak2015");
            assert_eq!((wavelength_nm, min_nm, max_nm), (250.0, 300.0, 1700.0));
        }
        other => panic!("{other:?}"),
    }
    let message = ag.index_at(1800.0).unwrap_err().to_string();
    for part in ["Ag_McPeak2015", "1800 nm", "300-1700 nm", "clamping"] {
        assert!(message.contains(part), "{message}");
    }
    // A formula's range: Devore's rutile starts at 430 nm.
    let rutile = library::from_name("TiO2_rutile_o_Devore1951").unwrap();
    let message = rutile.index_at(400.0).unwrap_err().to_string();
    assert!(
        message.contains("TiO2_rutile_o_Devore1951") && message.contains("430-1530 nm"),
        "{message}"
    );
    // At stack setup the error also names the layer.
    let aspnes = library::from_name("Si_AspnesStudna1983").unwrap();
    let stack = Stack::with_ambient_index(
        1.0,
        vec![Layer::new(library::from_name("SiO2").unwrap(), 100.0)],
        aspnes.clone(),
    )
    .unwrap();
    assert!(stack.sample(826.6).is_ok());
    let message = stack.sample(830.0).unwrap_err().to_string();
    for part in [
        "substrate (Si_AspnesStudna1983)",
        "830 nm",
        "206.6-826.6 nm",
    ] {
        assert!(message.contains(part), "{message}");
    }
    assert!(stack.plan(&[400.0, 600.0, 830.0]).is_err());
}

#[test]
fn clamping_only_when_asked_and_then_the_end_value() {
    let rows = nk_rows("Si_AspnesStudna1983");
    let last = rows[rows.len() - 1];
    let first = rows[0];
    let clamped = library::from_name("Si_AspnesStudna1983")
        .unwrap()
        .with_clamping();
    assert_eq!(
        clamped.index_at(830.0).unwrap(),
        Complex64::new(last[1], last[2])
    );
    assert_eq!(
        clamped.index_at(150.0).unwrap(),
        Complex64::new(first[1], first[2])
    );
    let bk7 = library::from_name("BK7").unwrap().with_clamping();
    let at_2500 = bk7.index_at(2500.0).unwrap();
    assert_eq!(bk7.index_at(3000.0).unwrap(), at_2500);
}

// ---------------------------------------------------------------------------------------------
// User tables: the same validation as the built-in ones

#[test]
fn user_tables_are_validated_like_built_in_ones() {
    // Every built-in n,k CSV is accepted by the user-facing parser.
    for stem in nk_stems() {
        let (_, text) = CSV.iter().find(|(s, _)| *s == stem).unwrap();
        let t = library::parse_nk_csv(stem, text).unwrap();
        assert_eq!(t.wavelengths_nm().len(), nk_rows(stem).len());
    }
    // ... and a built-in table with two rows swapped is rejected.
    let (_, text) = CSV
        .iter()
        .find(|(s, _)| *s == "Ag_JohnsonChristy1972")
        .unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    lines.swap(3, 4);
    match library::parse_nk_csv("swapped", &lines.join("\n")) {
        Err(Error::UnsortedTable { what, row, .. }) => {
            assert_eq!(what, "swapped");
            assert_eq!(row, 3);
        }
        other => panic!("{other:?}"),
    }
    let bad = |text: &str| library::parse_nk_csv("user.csv", text).unwrap_err();
    let header = "wavelength_nm,n,k\n";
    assert!(matches!(
        bad(&format!("{header}400,1.5,0\n400,1.5,0\n")),
        Error::UnsortedTable { row: 1, .. }
    ));
    assert!(matches!(
        bad(&format!("{header}400,1.5,0\n500,1.5,-0.1\n")),
        Error::NegativeExtinction { .. }
    ));
    assert!(matches!(
        bad(&format!("{header}400,0,0\n500,1.5,0\n")),
        Error::NonPositiveIndex { .. }
    ));
    assert!(matches!(
        bad(&format!("{header}400,NaN,0\n500,1.5,0\n")),
        Error::NonFinite { .. }
    ));
    assert!(matches!(
        bad(&format!("{header}400,1.5,inf\n500,1.5,0\n")),
        Error::NonFinite { .. }
    ));
    assert!(matches!(
        bad(&format!("{header}400,1.5,0\n")),
        Error::EmptyTable { points: 1, .. }
    ));
    let message = bad("lambda,n,k\n400,1.5,0\n500,1.5,0\n").to_string();
    assert!(
        message.contains("line 1") && message.contains("wavelength_nm,n,k"),
        "{message}"
    );
    let message = bad(&format!("{header}400,1.5,0\n500,1.5\n")).to_string();
    assert!(
        message.contains("line 3") && message.contains("3 comma-separated"),
        "{message}"
    );
    let message = bad(&format!("{header}400,1.5,0\n500,x,0\n")).to_string();
    assert!(
        message.contains("line 3") && message.contains("'x'"),
        "{message}"
    );
    // Inline rows go through the same checks.
    assert!(matches!(
        Material::table("inline", &[[500.0, 1.5, 0.0], [400.0, 1.5, 0.0]]),
        Err(Error::UnsortedTable { .. })
    ));
    assert!(matches!(
        Material::table("inline", &[[400.0, 1.5, -1.0], [500.0, 1.5, 0.0]]),
        Err(Error::NegativeExtinction { .. })
    ));
    // A valid user table interpolates like a built-in one and refuses to extrapolate.
    let user = library::parse_nk_csv(
        "user.csv",
        "# my film\nwavelength_nm, n, k\n400, 2.0, 0.5\n\n600, 3.0, 0.0\n",
    )
    .unwrap();
    let m = Material::from_table("user.csv", user);
    assert_eq!(m.index_at(500.0).unwrap(), Complex64::new(2.5, 0.25));
    assert!(matches!(
        m.index_at(650.0),
        Err(Error::WavelengthOutOfRange { .. })
    ));
}

// ---------------------------------------------------------------------------------------------
// Physics: normal-incidence reflectance of the bare metals

/// R(λ) for λ = from, from + step, …, to, checked against the textbook formula on the way.
fn reflectance_curve(name: &str, from: u32, to: u32, step: u32) -> Vec<(f64, f64)> {
    let m = library::from_name(name).unwrap();
    (from..=to)
        .step_by(step as usize)
        .map(|w| {
            let w = f64::from(w);
            let r = bare_reflectance(&m, w);
            let direct = fresnel_normal(m.index_at(w).unwrap());
            assert!(
                (r - direct).abs() < 1e-12,
                "{name} at {w} nm: {r} vs {direct}"
            );
            (w, r)
        })
        .collect()
}

#[test]
fn silver_reflects_over_90_percent_from_450_to_800_nm() {
    for name in ["Ag", "Ag_JohnsonChristy1972"] {
        for (w, r) in reflectance_curve(name, 450, 800, 5) {
            assert!(r > 0.9 && r < 1.0, "{name} at {w} nm: R = {r}");
        }
    }
}

#[test]
fn gold_reflectance_rises_steeply_between_500_and_600_nm() {
    for name in ["Au", "Au_JohnsonChristy1972"] {
        let curve = reflectance_curve(name, 450, 700, 10);
        let r = |w: f64| curve.iter().find(|(x, _)| *x == w).unwrap().1;
        // Gold's interband edge: about 0.4-0.5 at 500 nm, above 0.85 by 600 nm.
        assert!(r(500.0) < 0.6, "{name}: R(500) = {}", r(500.0));
        assert!(r(600.0) > 0.85, "{name}: R(600) = {}", r(600.0));
        assert!(r(600.0) - r(500.0) > 0.3, "{name}");
        assert!(r(450.0) < 0.5, "{name}: R(450) = {}", r(450.0));
        assert!(r(700.0) > 0.9, "{name}: R(700) = {}", r(700.0));
    }
}

#[test]
fn aluminium_reflects_over_85_percent_in_the_visible() {
    for name in ["Al", "Al_Rakic1995"] {
        for (w, r) in reflectance_curve(name, 380, 780, 5) {
            assert!(r > 0.85 && r < 1.0, "{name} at {w} nm: R = {r}");
        }
    }
}

#[test]
fn copper_reflectance_rises_from_blue_to_red() {
    for name in ["Cu", "Cu_JohnsonChristy1972"] {
        let curve = reflectance_curve(name, 450, 700, 10);
        let r = |w: f64| curve.iter().find(|(x, _)| *x == w).unwrap().1;
        assert!(
            r(450.0) < r(550.0) && r(550.0) < r(650.0),
            "{name}: {curve:?}"
        );
        assert!(r(450.0) < 0.7, "{name}: R(450) = {}", r(450.0));
        assert!(r(650.0) > 0.9, "{name}: R(650) = {}", r(650.0));
    }
}

#[test]
fn silicon_reflects_a_third_to_a_half_in_the_visible() {
    // c-Si: R ≈ 0.49 at 400 nm falling to ≈ 0.33 at 800 nm (n ≈ 5.6 → 3.7).
    for name in ["Si", "Si_AspnesStudna1983"] {
        for (w, r) in reflectance_curve(name, 400, 800, 10) {
            assert!(r > 0.3 && r < 0.6, "{name} at {w} nm: R = {r}");
        }
    }
}

#[test]
fn reflectance_table() {
    // The table of docs/materials.md (run with --nocapture to print it). Each value is checked
    // against the textbook formula inside reflectance_curve and must be a reflectance.
    let wavelengths = [400, 450, 500, 550, 600, 650, 700, 800];
    for name in [
        "Ag",
        "Ag_JohnsonChristy1972",
        "Au",
        "Au_JohnsonChristy1972",
        "Al",
        "Al_Rakic1995",
        "Cu",
        "Cu_JohnsonChristy1972",
        "Si",
        "Si_AspnesStudna1983",
    ] {
        let curve = reflectance_curve(name, 400, 800, 50);
        let mut line = format!("{name:<24}");
        for w in wavelengths {
            let w = f64::from(w);
            let r = curve.iter().find(|(x, _)| *x == w).unwrap().1;
            assert!(r > 0.0 && r < 1.0, "{name} at {w} nm: {r}");
            line += &format!(" {r:.3}");
        }
        println!("{line}");
    }
    for name in ["Agg", "ag_johnson", "golden", "unobtainium"] {
        println!("{}", library::from_name(name).unwrap_err());
    }
}

// ---------------------------------------------------------------------------------------------
// Example stacks (examples/stacks/*.json)

#[cfg(feature = "serde")]
mod example_stacks {
    use super::*;
    use multifilm::json::load_stack;
    use std::path::PathBuf;

    fn path(file: &str) -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("examples/stacks")
            .join(file)
    }

    /// (file, layer materials, layer thicknesses, substrate) of every example of issue 3.
    fn expected() -> Vec<(&'static str, Vec<&'static str>, Vec<f64>, &'static str)> {
        let a = "n=1.4";
        let b = "n=2";
        let mut mirror_layers = Vec::new();
        let mut mirror_d = Vec::new();
        for i in 0..15 {
            let high = i % 2 == 0;
            mirror_layers.push(if high {
                "TiO2_Siefke2016"
            } else {
                "SiO2_fused_Malitson1965"
            });
            mirror_d.push(if high { 56.45 } else { 94.18 });
        }
        vec![
            (
                "teapot.json",
                vec![a, "Ag_McPeak2015", a],
                vec![1000.0, 5.0, 1000.0],
                "Al_McPeak2015",
            ),
            (
                "cylinder.json",
                vec![b, a, b, a],
                vec![1000.0; 4],
                "Si_Green2008",
            ),
            (
                "sphere.json",
                vec![a, "Au_McPeak2015", a],
                vec![1000.0, 5.0, 1000.0],
                "Cu_McPeak2015",
            ),
            (
                "fig8-si-ag.json",
                vec![a, "Ag_McPeak2015", a],
                vec![1000.0, 5.0, 1000.0],
                "Si_Green2008",
            ),
            (
                "fig8-al-ag.json",
                vec![a, "Ag_McPeak2015", a],
                vec![1000.0, 5.0, 1000.0],
                "Al_McPeak2015",
            ),
            (
                "fig8-al-au.json",
                vec![a, "Au_McPeak2015", a],
                vec![1000.0, 5.0, 1000.0],
                "Al_McPeak2015",
            ),
            (
                "mgf2-ar-bk7.json",
                vec!["MgF2_o_Dodge1984"],
                vec![99.75],
                "N-BK7_SCHOTT",
            ),
            (
                "tio2-sio2-mirror.json",
                mirror_layers,
                mirror_d,
                "N-BK7_SCHOTT",
            ),
            (
                "user-materials.json",
                vec!["Si3N4 (5 points)"],
                vec![150.0],
                "Au (user CSV)",
            ),
            (
                "sio2-on-si.json",
                vec!["SiO2_fused_Malitson1965"],
                vec![100.0],
                "Si_Green2008",
            ),
        ]
    }

    #[test]
    fn every_example_loads_with_the_right_materials_and_covers_the_visible() {
        let grid: Vec<f64> = (360..=830).step_by(5).map(f64::from).collect();
        for (file, materials, thicknesses, substrate) in expected() {
            let stack = load_stack(&path(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
            let names: Vec<&str> = stack.layers().iter().map(|l| l.material.name()).collect();
            assert_eq!(names, materials, "{file}");
            let d: Vec<f64> = stack.layers().iter().map(|l| l.thickness_nm).collect();
            assert_eq!(d, thicknesses, "{file}");
            assert_eq!(stack.substrate().name(), substrate, "{file}");
            assert_eq!(
                stack.ambient().index_at(550.0).unwrap(),
                Complex64::new(1.0, 0.0)
            );
            let plan = stack.plan(&grid).unwrap_or_else(|e| panic!("{file}: {e}"));
            for r in plan.evaluate(&[1.0, 0.5, 0.0]) {
                assert!((0.0..=1.0).contains(&r.r()), "{file}: R = {}", r.r());
            }
        }
        // Every .json here is one of the examples above (or the lead's constant-index teapot).
        let mut files: Vec<String> = std::fs::read_dir(path(""))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|f| f.ends_with(".json"))
            .collect();
        files.sort();
        for f in &files {
            assert!(load_stack(&path(f)).is_ok(), "{f}");
        }
    }

    fn r_normal(file: &str, wavelength_nm: f64) -> f64 {
        let stack = load_stack(&path(file)).unwrap();
        stack.sample(wavelength_nm).unwrap().evaluate(1.0).r()
    }

    fn n_at(name: &str, wavelength_nm: f64) -> Complex64 {
        library::from_name(name)
            .unwrap()
            .index_at(wavelength_nm)
            .unwrap()
    }

    #[test]
    fn mgf2_coat_gives_the_quarter_wave_reflectance() {
        // Quarter-wave single layer on a substrate, from air: R = ((n_s − n_f²)/(n_s + n_f²))².
        let n_s = n_at("BK7", 550.0).re;
        let n_f = n_at("MgF2", 550.0).re;
        let expected = ((n_s - n_f * n_f) / (n_s + n_f * n_f)).powi(2);
        let bare = ((n_s - 1.0) / (n_s + 1.0)).powi(2);
        let r = r_normal("mgf2-ar-bk7.json", 550.0);
        // Tolerance: the thickness is rounded to 0.01 nm, BK7's k is 7e-9.
        assert!((r - expected).abs() < 1e-6, "{r} vs {expected}");
        assert!((expected - 0.0125).abs() < 5e-5 && (bare - 0.0424).abs() < 5e-5);
        // Off the design wavelength the coat reflects more, but still less than bare glass.
        for w in [450.0, 650.0] {
            let r = r_normal("mgf2-ar-bk7.json", w);
            assert!(r > expected && r < bare, "{w} nm: {r}");
        }
    }

    #[test]
    fn quarter_wave_mirror_reflects_as_the_closed_form_says() {
        // (HL)^7 H on a substrate, all quarter-wave: R = ((1 − Y)/(1 + Y))², Y = (n_H/n_L)^14 n_H²/n_s.
        let n_h = n_at("TiO2", 550.0).re;
        let n_l = n_at("SiO2", 550.0).re;
        let n_s = n_at("BK7", 550.0).re;
        let y = (n_h / n_l).powi(14) * n_h * n_h / n_s;
        let expected = ((1.0 - y) / (1.0 + y)).powi(2);
        let r = r_normal("tio2-sio2-mirror.json", 550.0);
        assert!(r > 0.999, "{r}");
        // Tolerance: TiO2's k of 5e-8, thicknesses rounded to 0.01 nm.
        assert!((r - expected).abs() < 1e-5, "{r} vs {expected}");
        // Outside the stop band (R > 0.99 over about 500-600 nm) it falls away.
        assert!(r_normal("tio2-sio2-mirror.json", 400.0) < 0.6);
        assert!(r_normal("tio2-sio2-mirror.json", 800.0) < 0.6);
    }

    #[test]
    fn oxide_on_silicon_matches_the_airy_formula() {
        // One film between air and an absorbing substrate at normal incidence:
        // r = (r01 + r12 e^{2iδ}) / (1 + r01 r12 e^{2iδ}), δ = 2π n1 d / λ.
        for w in (400..=800).step_by(50).map(f64::from) {
            let one = Complex64::new(1.0, 0.0);
            let n1 = n_at("SiO2", w);
            let n2 = n_at("Si", w);
            let r01 = (one - n1) / (one + n1);
            let r12 = (n1 - n2) / (n1 + n2);
            let phase =
                (Complex64::new(0.0, 2.0) * n1 * (2.0 * std::f64::consts::PI * 100.0 / w)).exp();
            let r = (r01 + r12 * phase) / (one + r01 * r12 * phase);
            let got = r_normal("sio2-on-si.json", w);
            assert!(
                (got - r.norm_sqr()).abs() < 1e-12,
                "{w} nm: {got} vs {}",
                r.norm_sqr()
            );
        }
    }

    #[test]
    fn user_materials_from_json_match_their_sources() {
        let stack = load_stack(&path("user-materials.json")).unwrap();
        // The CSV substrate holds the Johnson & Christy gold rows: same values as the library's.
        let jc = library::from_name("Au_JohnsonChristy1972").unwrap();
        assert_eq!(stack.substrate().range_nm(), Some((354.2, 892.0)));
        for row in nk_rows("Au_JohnsonChristy1972") {
            if (354.2..=892.0).contains(&row[0]) {
                let got = stack.substrate().index_at(row[0]).unwrap();
                assert_eq!(got, jc.index_at(row[0]).unwrap(), "{} nm", row[0]);
            }
        }
        // The inline table reproduces the Luke 2015 formula at its points (7 decimals)...
        let film = &stack.layers()[0].material;
        let luke = library::from_name("Si3N4_Luke2015").unwrap();
        for w in [400.0, 550.0, 800.0] {
            let d = (film.index_at(w).unwrap().re - luke.index_at(w).unwrap().re).abs();
            assert!(d < 0.5e-7 + 1e-13, "{w} nm: {d}");
        }
        // ... and, like any table, refuses to extrapolate.
        let message = stack.sample(900.0).unwrap_err().to_string();
        assert!(
            message.contains("layer 1 (Si3N4 (5 points))") && message.contains("350-850 nm"),
            "{message}"
        );
    }
}
