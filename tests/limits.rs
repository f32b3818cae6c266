//! Bounded resources (issue 16, item 3): every input that asks for more than a documented limit
//! is a clear error before the crate allocates for it. One test per limit, each fast (the
//! largest allocations are the 100 MB string of `a_100_mb_stack_text_is_refused_unparsed` and
//! the 64 MiB read from /dev/zero); the whole file runs in well under a second (no timing is
//! asserted: speed is measured by benchmarks). `docs/robustness.md` lists the limits.
#![cfg(feature = "serde")]

use multifilm::table::{
    BandTableSpec, Channel, ColourTable, ColourTableSpec, MAX_TABLE_BYTES, SpectralTable, TableSpec,
};
use multifilm::{Error, Layer, Material, Stack};

/// A scratch folder for this test binary.
fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("multifilm-limits-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_stack_of_a_million_layers_is_an_error() {
    let glass = Material::constant(1.5, 0.0).unwrap();
    let layers = vec![Layer::new(glass.clone(), 100.0); 1_000_000];
    let e = Stack::with_ambient_index(1.0, layers, glass.clone()).unwrap_err();
    assert!(matches!(e, Error::InvalidParameter { .. }), "{e:?}");
    assert!(
        e.to_string()
            .contains("1000000 layers, more than the limit of 65536"),
        "{e}"
    );
    let at_limit = vec![Layer::new(glass.clone(), 100.0); multifilm::stack::MAX_LAYERS];
    assert!(Stack::with_ambient_index(1.0, at_limit, glass).is_ok());
}

#[test]
fn a_json_stack_of_more_layers_than_the_limit_is_an_error() {
    let layer = r#"{"material": 1.5, "thickness_nm": 10}"#;
    let n = multifilm::stack::MAX_LAYERS + 1;
    let text = format!(
        r#"{{"layers": [{}], "substrate": 1.5}}"#,
        vec![layer; n].join(",")
    );
    let e = multifilm::json::stack_from_str(&text, None).unwrap_err();
    assert!(
        e.to_string()
            .contains("layers: 65537 layers, more than the limit"),
        "{e}"
    );
}

#[test]
fn a_table_spec_of_a_billion_nodes_is_an_error() {
    let stack =
        Stack::with_ambient_index(1.0, vec![], Material::constant(1.5, 0.0).unwrap()).unwrap();
    for (a, w) in [(31_623, 31_623), (1_000_000_000, 2), (65_536, 65_536)] {
        let spec = TableSpec::reflectance().with_uniform_nodes(a, w);
        let e = SpectralTable::<f32>::build(&stack, &spec).unwrap_err();
        assert!(
            matches!(e, Error::InvalidParameter { .. }),
            "{a} × {w}: {e:?}"
        );
    }
    let colour = multifilm::colour::StackColour::new(
        &stack,
        multifilm::colour::Illuminant::d65(),
        multifilm::colour::Observer::Cie1931,
        multifilm::colour::Sampling::Points(4),
    )
    .unwrap();
    let e = ColourTable::build(&colour, &ColourTableSpec::reflectance(1_000_000_000)).unwrap_err();
    assert!(matches!(e, Error::InvalidParameter { .. }), "{e:?}");
    let bins = multifilm::colour::Bins::uniform(400.0, 700.0, 4).unwrap();
    let plan = multifilm::colour::BandPlan::new(&stack, bins, Default::default()).unwrap();
    let spec = BandTableSpec::new(Channel::R, 1_000_000_000);
    let e = multifilm::table::BandTable::build(&plan, &spec).unwrap_err();
    assert!(matches!(e, Error::InvalidParameter { .. }), "{e:?}");
}

#[test]
fn a_100_mb_stack_text_is_refused_unparsed() {
    let mut text = String::from(r#"{"layers": ["#);
    text.push_str(&" ".repeat(100 << 20));
    let e = multifilm::json::stack_from_str(&text, None).unwrap_err();
    assert!(
        e.to_string().contains("more than the limit of 8388608"),
        "{e}"
    );
}

#[test]
fn a_100_mb_stack_file_is_refused_unread() {
    let dir = scratch("stack");
    let path = dir.join("huge.json");
    // A sparse file: 100 MB long, nothing written.
    std::fs::File::create(&path)
        .unwrap()
        .set_len(100 << 20)
        .unwrap();
    let e = multifilm::json::load_stack(&path).unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e:?}");
    assert!(
        e.to_string()
            .contains("104857600 bytes, more than the limit"),
        "{e}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_csv_file_without_end_is_read_to_its_limit_only() {
    // /dev/zero reports no size and never ends: the read stops one byte past 64 MiB.
    if !std::path::Path::new("/dev/zero").exists() {
        return;
    }
    let text =
        r#"{"layers": [{"material": {"csv": "/dev/zero"}, "thickness_nm": 1}], "substrate": 1.5}"#;
    let e = multifilm::json::stack_from_str(text, None).unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e:?}");
    assert!(
        e.to_string().contains("more than the limit of 67108864"),
        "{e}"
    );
}

#[test]
fn a_material_name_of_a_megabyte_is_refused_unsearched() {
    let text = format!(r#"{{"substrate": "{}"}}"#, "Ag".repeat(1 << 19));
    let e = multifilm::json::stack_from_str(&text, None).unwrap_err();
    assert!(e.to_string().contains("more than 1024"), "{e}");
    assert!(
        e.to_string().len() < 300,
        "the message repeats the name: {} bytes",
        e.to_string().len()
    );
}

#[test]
fn deep_nesting_is_an_error_not_a_stack_overflow() {
    let depth = 100_000;
    let text = format!(
        r#"{{"substrate": {}1.5{}}}"#,
        "[".repeat(depth),
        "]".repeat(depth)
    );
    let e = multifilm::json::stack_from_str(&text, None).unwrap_err();
    assert!(e.to_string().contains("recursion limit"), "{e}");
}

/// A small valid spectral table file, parsed for editing.
fn table_file() -> serde_json::Value {
    let stack = Stack::with_ambient_index(
        1.0,
        vec![Layer::new(Material::constant(1.4, 0.0).unwrap(), 300.0)],
        Material::constant(1.5, 0.0).unwrap(),
    )
    .unwrap();
    let spec = TableSpec::reflectance().with_uniform_nodes(4, 3);
    let table: SpectralTable<f32> = SpectralTable::build(&stack, &spec).unwrap();
    serde_json::from_str(&table.to_json()).unwrap()
}

#[test]
fn a_table_header_claiming_2_pow_40_entries_is_refused_unallocated() {
    let file = table_file();
    let huge = 1u64 << 40;
    let edits: [(&str, serde_json::Value); 3] = [
        (
            "uniform count",
            serde_json::json!({"shape": "uniform", "start": "400.0", "end": "700.0", "count": huge}),
        ),
        (
            "dyadic positions",
            serde_json::json!({"shape": "dyadic", "start": "400.0", "base_step": "1.0", "levels": 0, "positions": [0, huge]}),
        ),
        (
            "dyadic levels",
            serde_json::json!({"shape": "dyadic", "start": "400.0", "base_step": "1.0", "levels": 40, "positions": [0, 1, 3]}),
        ),
    ];
    for (what, axis) in edits {
        let mut edited = file.clone();
        edited["wavelength_axis"] = axis;
        let e = SpectralTable::<f32>::from_json(&edited.to_string()).unwrap_err();
        assert!(e.to_string().contains("wavelength_axis"), "{what}: {e}");
    }
    // Axes at the per-axis limit whose product exceeds the table limit, with a short values_hex:
    // refused on the sizes, before values_hex is decoded.
    let mut edited = file;
    for axis in ["angle_axis", "wavelength_axis"] {
        edited[axis]["count"] = (1u64 << 16).into();
    }
    let e = SpectralTable::<f32>::from_json(&edited.to_string()).unwrap_err();
    assert!(
        e.to_string()
            .contains("65536 × 65536 nodes, more than 16777216"),
        "{e}"
    );
}

#[test]
fn a_table_file_over_the_size_limit_is_refused_unread() {
    let dir = scratch("table");
    let path = dir.join("huge.json");
    std::fs::File::create(&path)
        .unwrap()
        .set_len(MAX_TABLE_BYTES as u64 + 1)
        .unwrap();
    let e = SpectralTable::<f32>::load(&path).unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e:?}");
    assert!(e.to_string().contains("more than the limit"), "{e}");
    let e = ColourTable::load(&path).unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e:?}");
    std::fs::remove_dir_all(dir).unwrap();
}
