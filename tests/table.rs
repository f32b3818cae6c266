//! Tests of the precomputed tables (`multifilm::table`): exactness at the nodes, the reported and
//! the guaranteed error between them, clamping and NaN-freedom, save/load and the raw export.

use multifilm::kernel::Isa;
use multifilm::table::{
    AngleParam, Channel, ErrorCheck, Polarization, Quantity, SpectralTable, TableSpec, TableValue,
    UnresolvedCells,
};
use multifilm::{Error, Layer, Material, Stack};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn constant(n: f64, k: f64) -> Material {
    Material::constant(n, k).unwrap()
}

/// The paper's Teapot stack (Table 1) with constant indices for Ag and Al near 550 nm.
fn teapot() -> Stack {
    multifilm::paper::teapot_constant_550nm().unwrap()
}

/// A 300 nm film on glass: smooth in both variables, transparent substrate (T ≠ 0).
fn coated_glass() -> Stack {
    Stack::with_ambient_index(
        1.0,
        vec![Layer::new(constant(2.0, 0.0), 300.0)],
        constant(1.5, 0.0),
    )
    .unwrap()
}

fn all_channels() -> Vec<Channel> {
    let mut v = Vec::new();
    for q in [Quantity::Reflectance, Quantity::Transmittance] {
        for p in [Polarization::S, Polarization::P, Polarization::Unpolarized] {
            v.push(Channel::new(q, p));
        }
    }
    v
}

/// The largest |table − direct| over `channels` at `points` random (cos θ₀, λ) inside the
/// table's ranges, from an independent generator.
fn random_error(stack: &Stack, table: &SpectralTable, points: usize, seed: u64) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let cos = table.angle_nodes_cos_theta();
    let (c_lo, c_hi) = (
        cos.iter().copied().fold(f64::INFINITY, f64::min),
        cos.iter().copied().fold(0.0, f64::max),
    );
    let range = table.wavelength_axis().range();
    let (w_lo, w_hi) = (range.first, range.last);
    let mut out = vec![0f32; table.channels().len()];
    let mut worst = 0.0f64;
    // Group by wavelength so each sample serves several angles.
    for _ in 0..points / 8 {
        let w = rng.gen_range(w_lo..w_hi);
        let sample = stack.sample(w).unwrap();
        for _ in 0..8 {
            let c = rng.gen_range(c_lo..c_hi);
            let r = sample.evaluate(c);
            table.lookup_all(c, w, &mut out);
            for (ch, &v) in table.channels().iter().zip(&out) {
                worst = worst.max((ch.of(&r) - v as f64).abs());
            }
        }
    }
    worst
}

/// Calls `check(channel, cos θ₀, λ, looked up, direct)` for every channel of [`all_channels`] at
/// every node of `table`, the direct value from `stack`'s own evaluation there.
fn at_every_node<T: TableValue>(
    stack: &Stack,
    table: &SpectralTable<T>,
    mut check: impl FnMut(Channel, f64, f64, T, f64),
) {
    let cos = table.angle_nodes_cos_theta();
    for &w in table.wavelength_axis().nodes() {
        let sample = stack.sample(w).unwrap();
        for &c in &cos {
            let r = sample.evaluate(c);
            for &ch in &all_channels() {
                check(ch, c, w, table.plane(ch).unwrap().lookup(c, w), ch.of(&r));
            }
        }
    }
}

#[test]
fn lookups_at_nodes_reproduce_direct_evaluation_exactly() {
    let stack = teapot();
    let spec = TableSpec::reflectance()
        .with_channels(&all_channels())
        .with_uniform_nodes(33, 41);
    // f64 storage, cos θ₀ axis: bit-exact against the f64 evaluation.
    let t64 = SpectralTable::<f64>::build(&stack, &spec).unwrap();
    at_every_node(&stack, &t64, |ch, c, w, v, direct| {
        assert_eq!(
            v.to_bits(),
            direct.to_bits(),
            "{} at cos {c}, {w} nm",
            ch.name()
        );
    });
    // f32 storage on a θ axis and on a refined (dyadic) axis: exact against the f32 rounding.
    let theta = spec.clone().with_angle_param(AngleParam::Theta);
    let dyadic = TableSpec::reflectance()
        .with_channels(&all_channels())
        .with_start_nodes(5, 9)
        .with_wavelength_range_nm(450.0, 650.0)
        .with_tolerance(2e-2);
    // f64 storage on a refined (dyadic) axis: bit-exact as well.
    let t64 = SpectralTable::<f64>::build(&stack, &dyadic).unwrap();
    assert!(!t64.angle_axis().is_uniform() || !t64.wavelength_axis().is_uniform());
    at_every_node(&stack, &t64, |ch, c, w, v, direct| {
        assert_eq!(
            v.to_bits(),
            direct.to_bits(),
            "dyadic {} at cos {c}, {w} nm",
            ch.name()
        );
    });
    for spec in [theta, dyadic] {
        let t32 = SpectralTable::<f32>::build(&stack, &spec).unwrap();
        at_every_node(&stack, &t32, |ch, c, w, v, direct| {
            assert_eq!(v, direct as f32, "{} at cos {c}, {w} nm", ch.name());
        });
    }
}

#[test]
fn refined_axes_are_non_uniform_and_smaller_than_the_uniform_equivalent() {
    let table: SpectralTable = SpectralTable::build(
        &teapot(),
        &TableSpec::reflectance()
            .with_start_nodes(9, 9)
            .with_wavelength_range_nm(450.0, 650.0)
            .with_tolerance(1e-2),
    )
    .unwrap();
    let r = table.report();
    assert_eq!(r.angle_nodes, table.angle_axis().len());
    assert_eq!(r.wavelength_nodes, table.wavelength_axis().len());
    assert!(
        r.passes > 1,
        "the start grid cannot meet 1e-2 on a thick film"
    );
    // The angle axis must be refined unevenly: grazing incidence needs more nodes.
    assert!(!table.angle_axis().is_uniform());
    // A uniform axis at the finest spacing would need map_len + 1 nodes.
    assert!(table.angle_axis().len() < table.angle_axis().map_len() + 1);
}

#[test]
fn error_controlled_builds_meet_their_tolerance_on_independent_points() {
    let cases = [
        (coated_glass(), all_channels(), 1e-3, (380.0, 780.0)),
        (teapot(), vec![Channel::R], 1e-2, (380.0, 780.0)),
        (teapot(), vec![Channel::R, Channel::T], 3e-3, (500.0, 600.0)),
    ];
    for (i, (stack, channels, tol, (w0, w1))) in cases.into_iter().enumerate() {
        let spec = TableSpec::reflectance()
            .with_channels(&channels)
            .with_start_nodes(9, 9)
            .with_wavelength_range_nm(w0, w1)
            .with_tolerance(tol);
        let table: SpectralTable = SpectralTable::build(&stack, &spec).unwrap();
        let report = table.report();
        assert_eq!(report.tolerance, Some(tol));
        let checked = report.max_error_checked.unwrap();
        assert!(
            checked <= tol,
            "case {i}: build's own check {checked} > {tol}"
        );
        let err = random_error(&stack, &table, 20_000, 1000 + i as u64);
        assert!(
            err <= tol,
            "case {i}: independent error {err:.3e} exceeds the tolerance {tol:e} ({}x{} nodes)",
            table.angle_axis().len(),
            table.wavelength_axis().len()
        );
    }
}

#[test]
fn fixed_build_reports_the_error_between_nodes() {
    // A smooth function on a fine grid: the reported check (edge midpoints, centres, one
    // random point per cell) must bound independent random points to within 25 %.
    let stack = coated_glass();
    let spec = TableSpec::reflectance()
        .with_channels(&[Channel::R, Channel::T])
        .with_uniform_nodes(64, 101)
        .with_error_check(ErrorCheck::BetweenNodes);
    let table: SpectralTable = SpectralTable::build(&stack, &spec).unwrap();
    let reported = table.report().max_error_checked.unwrap();
    assert!(reported > 0.0 && reported < 1e-2, "reported {reported}");
    let (na, nw) = (64, 101);
    assert_eq!(
        table.report().check_points,
        (na - 1) * nw + na * (nw - 1) + 2 * (na - 1) * (nw - 1)
    );
    let err = random_error(&stack, &table, 20_000, 42);
    assert!(
        err <= 1.25 * reported,
        "random {err:.3e} vs reported {reported:.3e}"
    );
    // Without a check nothing is claimed.
    let quiet: SpectralTable =
        SpectralTable::build(&stack, &spec.clone().with_error_check(ErrorCheck::Skip)).unwrap();
    assert_eq!(quiet.report().max_error_checked, None);
    assert_eq!(quiet.values(), table.values());
}

#[test]
fn cos_theta_axis_beats_theta_at_equal_nodes() {
    // The measurement behind the default (docs/tables.md), at one node count: the max error
    // over angles at the wavelength nodes (so only the angular interpolation contributes).
    let stack = teapot();
    let mut worst = [0.0f64; 2];
    for (k, param) in [AngleParam::CosTheta, AngleParam::Theta]
        .into_iter()
        .enumerate()
    {
        let spec = TableSpec::reflectance()
            .with_uniform_nodes(128, 21)
            .with_angle_param(param);
        let table: SpectralTable<f64> = SpectralTable::build(&stack, &spec).unwrap();
        let plane = table.plane(Channel::R).unwrap();
        for &w in table.wavelength_axis().nodes() {
            let sample = stack.sample(w).unwrap();
            for i in 0..900 {
                let c = ((i as f64 + 0.5) * 0.1).to_radians().cos();
                let e = (plane.lookup(c, w) - sample.evaluate(c).r()).abs();
                worst[k] = worst[k].max(e);
            }
        }
    }
    assert!(
        worst[0] < worst[1],
        "cos θ {:.3e} vs θ {:.3e}",
        worst[0],
        worst[1]
    );
}

#[test]
fn the_table_holds_only_the_channels_asked_for() {
    let stack = coated_glass();
    let table: SpectralTable = SpectralTable::build(
        &stack,
        &TableSpec::reflectance()
            .with_uniform_nodes(10, 20)
            .with_angle_range_deg(0.0, 60.0)
            .with_wavelength_range_nm(400.0, 700.0),
    )
    .unwrap();
    assert_eq!(table.channels(), &[Channel::R]);
    assert_eq!(table.values().len(), 10 * 20);
    assert_eq!(table.bytes(), 10 * 20 * 4 + 10 * 8 + 20 * 8);
    let err = table.plane(Channel::T).unwrap_err();
    assert!(err.to_string().contains("T is not in this table"), "{err}");
    let range = table.wavelength_axis().range();
    assert_eq!((range.first, range.last), (400.0, 700.0));
    let cos = table.angle_nodes_cos_theta();
    let lo = cos.iter().copied().fold(1.0, f64::min);
    assert!((lo - 60f64.to_radians().cos()).abs() < 1e-12);
}

#[test]
fn invalid_specs_and_stacks_are_errors() {
    let stack = coated_glass();
    let base = TableSpec::reflectance();
    let bad = [
        base.clone().with_channels(&[]),
        base.clone().with_channels(&[Channel::R, Channel::R]),
        base.clone().with_uniform_nodes(1, 10),
        base.clone().with_uniform_nodes(10, 0),
        base.clone().with_wavelength_range_nm(700.0, 400.0),
        base.clone().with_wavelength_range_nm(f64::NAN, 400.0),
        base.clone().with_angle_range_deg(0.0, 95.0),
        base.clone().with_angle_range_deg(30.0, 30.0),
        base.clone().with_tolerance(0.0),
        base.clone().with_tolerance(f64::NAN),
        base.clone().with_tolerance(1e-9),
        base.clone().with_max_bisections(31),
    ];
    for spec in bad {
        match SpectralTable::<f32>::build(&stack, &spec) {
            Err(Error::InvalidParameter { what, .. }) => assert!(what.starts_with("table spec")),
            other => panic!("{spec:?} gave {other:?}"),
        }
    }
    // A material without data over the range is reported, not extrapolated.
    let limited = Material::table("limited", &[[400.0, 1.5, 0.0], [700.0, 1.5, 0.0]]).unwrap();
    let stack = Stack::with_ambient_index(1.0, vec![], limited).unwrap();
    let explicit = base.clone().with_wavelength_range_nm(380.0, 780.0);
    let err = SpectralTable::<f32>::build(&stack, &explicit).unwrap_err();
    assert!(matches!(err, Error::WavelengthOutOfRange { .. }), "{err:?}");
    // A default range that misses the material's data entirely names the material.
    let far = Material::table("far-ir", &[[2000.0, 1.5, 0.0], [3000.0, 1.5, 0.0]]).unwrap();
    let stack = Stack::with_ambient_index(1.0, vec![], far).unwrap();
    match SpectralTable::<f32>::build(&stack, &base) {
        Err(Error::InvalidParameter { what, reason }) => {
            assert_eq!(what, "table spec wavelength_range_nm");
            assert!(reason.contains("far-ir (2000–3000 nm)"), "{reason}");
        }
        other => panic!("expected an error, got {other:?}"),
    }
}

#[test]
fn lookups_clamp_to_the_documented_ends() {
    let table: SpectralTable = SpectralTable::build(
        &teapot(),
        &TableSpec::reflectance()
            .with_uniform_nodes(16, 16)
            .with_angle_range_deg(10.0, 70.0)
            .with_wavelength_range_nm(450.0, 650.0),
    )
    .unwrap();
    let p = table.plane(Channel::R).unwrap();
    let grazing = 70f64.to_radians().cos();
    let normal = 10f64.to_radians().cos();
    // NaN cos θ₀ → cos θ₀ = 0 → the largest angle of the table; NaN λ → the shortest.
    assert_eq!(p.lookup(f64::NAN, 500.0), p.lookup(grazing, 500.0));
    assert_eq!(p.lookup(0.7, f64::NAN), p.lookup(0.7, 450.0));
    assert_eq!(p.lookup(f64::NAN, f64::NAN), p.lookup(grazing, 450.0));
    assert_eq!(p.lookup(5.0, 900.0), p.lookup(normal, 650.0));
    assert_eq!(p.lookup(-1.0, -900.0), p.lookup(grazing, 450.0));
    assert_eq!(
        p.lookup(f64::INFINITY, f64::INFINITY),
        p.lookup(normal, 650.0)
    );
    assert_eq!(p.lookup(f64::NEG_INFINITY, 1e300), p.lookup(grazing, 650.0));
}

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(1.0),
        Just(f64::MIN_POSITIVE / 4.0),
        Just(f64::MAX),
        -2.0..2.0f64,
        300.0..900.0f64,
        any::<f64>(),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]
    #[test]
    fn lookups_never_fail_or_return_nan(c in any_f64(), w in any_f64()) {
        thread_local! {
            static TABLES: Vec<SpectralTable> = {
                let stack = teapot();
                let base = TableSpec::reflectance()
                    .with_channels(&[Channel::R, Channel::T])
                    .with_wavelength_range_nm(480.0, 620.0);
                vec![
                    SpectralTable::build(&stack, &base.clone().with_uniform_nodes(8, 8)).unwrap(),
                    SpectralTable::build(&stack, &base.clone().with_uniform_nodes(8, 8).with_angle_param(AngleParam::Theta)).unwrap(),
                    SpectralTable::build(&stack, &base.clone().with_uniform_nodes(8, 8).with_angle_param(AngleParam::SinSquared)).unwrap(),
                    SpectralTable::build(&stack, &base.clone().with_start_nodes(5, 5).with_tolerance(5e-2)).unwrap(),
                ]
            };
        }
        TABLES.with(|tables| {
            for t in tables {
                let (lo, hi) = t.values().iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
                let v = t.plane(Channel::R).unwrap().lookup(c, w);
                prop_assert!(v.is_finite() && v >= lo && v <= hi, "{v} at ({c}, {w})");
                let mut out = [0f32; 2];
                t.lookup_all(c, w, &mut out);
                prop_assert_eq!(out[0], v);
                prop_assert!(out[1].is_finite());
            }
            Ok(())
        })?;
    }
}

#[test]
fn raw_export_has_the_documented_layout() {
    let table: SpectralTable = SpectralTable::build(
        &coated_glass(),
        &TableSpec::reflectance()
            .with_channels(&[
                Channel::R,
                Channel::new(Quantity::Transmittance, Polarization::P),
            ])
            .with_uniform_nodes(4, 6),
    )
    .unwrap();
    let raw = table.to_raw_f32();
    let u32_at = |o: usize| u32::from_le_bytes(raw[o..o + 4].try_into().unwrap());
    let f32_at = |o: usize| f32::from_le_bytes(raw[o..o + 4].try_into().unwrap());
    assert_eq!(&raw[0..8], b"MFTABLE\0");
    assert_eq!(u32_at(8), 1);
    assert_eq!((u32_at(12), u32_at(16), u32_at(20)), (2, 4, 6));
    assert_eq!(u32_at(24), 0, "cos θ₀ coordinate");
    assert_eq!(u32_at(28), 3, "both axes uniform");
    assert_eq!((u32_at(32), u32_at(36)), (2, 3 + 1), "R unpolarized, T p");
    let mut o = 40;
    for &u in table
        .angle_axis()
        .nodes()
        .iter()
        .chain(table.wavelength_axis().nodes())
    {
        assert_eq!(f32_at(o), u as f32);
        o += 4;
    }
    for &v in table.values() {
        assert_eq!(f32_at(o), v);
        o += 4;
    }
    assert_eq!(o, raw.len());
}

#[cfg(feature = "serde")]
mod files {
    use super::*;
    use multifilm::table::BuildReport;

    fn sample_tables() -> (SpectralTable<f32>, SpectralTable<f64>, SpectralTable<f32>) {
        let stack = teapot();
        let spec = TableSpec::reflectance()
            .with_channels(&all_channels())
            .with_uniform_nodes(12, 17)
            .with_error_check(ErrorCheck::BetweenNodes);
        let refined = TableSpec::reflectance()
            .with_start_nodes(5, 5)
            .with_wavelength_range_nm(500.0, 600.0)
            .with_angle_param(AngleParam::Theta)
            .with_tolerance(2e-2);
        (
            SpectralTable::build(&stack, &spec).unwrap(),
            SpectralTable::build(&stack, &spec).unwrap(),
            SpectralTable::build(&stack, &refined).unwrap(),
        )
    }

    fn bits32(t: &SpectralTable<f32>) -> Vec<u32> {
        t.values().iter().map(|v| v.to_bits()).collect()
    }

    #[test]
    fn save_then_load_round_trips_bit_exactly() {
        let (a, b, c) = sample_tables();
        for t in [&a, &c] {
            let back = SpectralTable::<f32>::from_json(&t.to_json()).unwrap();
            assert_eq!(&back, t);
            assert_eq!(bits32(&back), bits32(t));
            let nodes = |t: &SpectralTable<f32>| {
                t.angle_axis()
                    .nodes()
                    .iter()
                    .chain(t.wavelength_axis().nodes())
                    .map(|x| x.to_bits())
                    .collect::<Vec<_>>()
            };
            assert_eq!(nodes(&back), nodes(t));
            assert_eq!(back.report(), t.report());
        }
        let back = SpectralTable::<f64>::from_json(&b.to_json()).unwrap();
        assert_eq!(back, b);
        let dir = std::env::temp_dir().join(format!("multifilm-table-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("teapot.json");
        c.save(&path).unwrap();
        assert_eq!(SpectralTable::<f32>::load(&path).unwrap(), c);
        std::fs::remove_dir_all(&dir).unwrap();
        let missing = SpectralTable::<f32>::load(dir.join("nothing.json")).unwrap_err();
        assert!(matches!(missing, Error::Io { .. }), "{missing:?}");
    }

    fn load_err(text: &str) -> String {
        match SpectralTable::<f32>::from_json(text) {
            Err(Error::Parse { message }) => message,
            other => panic!("expected a parse error, got {other:?}"),
        }
    }

    #[test]
    fn corrupt_and_wrong_version_files_are_clear_errors() {
        let (a, b, _) = sample_tables();
        let good = a.to_json();
        let value: serde_json::Value = serde_json::from_str(&good).unwrap();
        let edit = |f: &dyn Fn(&mut serde_json::Value)| {
            let mut v = value.clone();
            f(&mut v);
            v.to_string()
        };
        let version = edit(&|v| v["version"] = 2.into());
        assert!(load_err(&version).contains("version 2 is not supported"));
        let no_version = edit(&|v| {
            v.as_object_mut().unwrap().remove("version");
        });
        assert!(load_err(&no_version).contains("no integer \"version\""));
        let format = edit(&|v| v["format"] = "something-else".into());
        assert!(load_err(&format).contains("not a multifilm table file"));
        let kind = edit(&|v| v["kind"] = "colour".into());
        assert!(load_err(&kind).contains("holds a 'colour' table"));
        // One flipped hex digit in the values: the checksum catches it.
        let hex = value["values_hex"].as_str().unwrap().to_string();
        let mut flipped = hex.into_bytes();
        flipped[10] = if flipped[10] == b'0' { b'1' } else { b'0' };
        let flipped = String::from_utf8(flipped).unwrap();
        let corrupt = edit(&|v| v["values_hex"] = flipped.clone().into());
        assert!(load_err(&corrupt).contains("corrupt"));
        let short = edit(&|v| {
            v["angle_axis"]["count"] = 11.into();
        });
        assert!(load_err(&short).contains("values_hex holds"));
        let channel = edit(&|v| v["channels"][0] = "Q".into());
        assert!(load_err(&channel).contains("unknown table channel 'Q'"));
        let axis = edit(&|v| v["wavelength_axis"]["end"] = "-5.0".into());
        assert!(load_err(&axis).contains("wavelength_axis"));
        let garbage = &good[..good.len() / 2];
        assert!(load_err(garbage).contains("not valid JSON"));
        let f64_file = b.to_json();
        assert!(load_err(&f64_file).contains("stores f64 values"));
        let missing = edit(&|v| {
            v.as_object_mut().unwrap().remove("channels");
        });
        assert!(load_err(&missing).contains("channels"));
    }

    #[test]
    fn report_survives_with_its_numbers() {
        let (a, _, c) = sample_tables();
        let back = SpectralTable::<f32>::from_json(&c.to_json()).unwrap();
        let r: &BuildReport = back.report();
        assert_eq!(r.tolerance, Some(2e-2));
        assert_eq!(r.max_error_checked, c.report().max_error_checked);
        assert!(a.report().max_error_checked.is_some());
        // An unresolved region and a narrowed range survive too.
        let reported: SpectralTable =
            SpectralTable::build(&teapot(), &super::spec_sin_theta_reported()).unwrap();
        assert!(reported.report().unresolved.is_some());
        let back = SpectralTable::<f32>::from_json(&reported.to_json()).unwrap();
        assert_eq!(back.report(), reported.report());
        let narrow = SpectralTable::<f32>::build(
            &super::limited_stack(),
            &TableSpec::reflectance().with_uniform_nodes(5, 5),
        )
        .unwrap();
        assert!(narrow.report().range_note.is_some());
        let back = SpectralTable::<f32>::from_json(&narrow.to_json()).unwrap();
        assert_eq!(back.report(), narrow.report());
    }
}

/// A 500 nm water film in air (a soap film): lossless and symmetric, so R dips to 0 in bands
/// whose width shrinks with cos θ₀, while R = 1 at cos θ₀ = 0.
fn soap_film() -> Stack {
    let water = multifilm::library::from_name("water").unwrap();
    Stack::with_ambient_index(1.0, vec![Layer::new(water, 500.0)], constant(1.0, 0.0)).unwrap()
}

/// A glass substrate whose data cover 400–700 nm only.
fn limited_stack() -> Stack {
    let limited = Material::table("limited", &[[400.0, 1.5, 0.0], [700.0, 1.5, 0.0]]).unwrap();
    Stack::with_ambient_index(1.0, vec![Layer::new(constant(2.0, 0.0), 300.0)], limited).unwrap()
}

/// The largest |R_table − R| at `points` random queries from `seed`: λ uniform over the table's
/// range, cos θ₀ uniform over `cos_range`, skipping the box `skip` (cos θ₀ and λ ranges).
fn r_error_in(
    stack: &Stack,
    table: &SpectralTable,
    cos_range: (f64, f64),
    skip: Option<((f64, f64), (f64, f64))>,
    points: usize,
    seed: u64,
) -> (f64, f64, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let plane = table.plane(Channel::R).unwrap();
    let range = table.wavelength_axis().range();
    let mut worst = (0.0f64, 0.0, 0.0);
    for _ in 0..points / 16 {
        let w = rng.gen_range(range.first..range.last);
        let sample = stack.sample(w).unwrap();
        for _ in 0..16 {
            let c = rng.gen_range(cos_range.0..cos_range.1);
            let inside = skip.is_some_and(|((c0, c1), (w0, w1))| {
                (c0..=c1).contains(&c) && (w0..=w1).contains(&w)
            });
            let e = (plane.lookup(c, w) as f64 - sample.reflectance(c).unpolarized()).abs();
            if !inside && e > worst.0 {
                worst = (e, c, w);
            }
        }
    }
    worst
}

#[test]
fn the_default_table_holds_its_tolerance_everywhere_on_the_table1_stacks() {
    for multifilm::paper::NamedStack { name, stack } in multifilm::paper::table1().unwrap() {
        let table: SpectralTable = SpectralTable::build(&stack, &TableSpec::reflectance()).unwrap();
        let report = table.report();
        let range = table.wavelength_axis().range();
        assert_eq!((range.first, range.last), (360.0, 830.0), "{name}");
        assert_eq!(report.range_note, None, "{name}");
        assert_eq!(report.tolerance, Some(1e-2), "{name}");
        assert_eq!(report.unresolved, None, "{name}: {:?}", report.unresolved);
        assert!(report.max_error_checked.unwrap() <= 0.8e-2, "{name}");
        // Independent points everywhere, and as many again within 1.2° of grazing.
        for (i, cos_range) in [(0.0, 1.0), (0.0, 0.02)].into_iter().enumerate() {
            let (e, c, w) = r_error_in(&stack, &table, cos_range, None, 20_000, 77 + i as u64);
            assert!(
                e <= 1e-2,
                "{name}: |ΔR| {e:.3e} at cos θ₀ {c:.3e}, {w:.2} nm"
            );
        }
    }
}

#[test]
fn the_default_table_of_a_soap_film_reports_the_grazing_discontinuity() {
    let stack = soap_film();
    let table: SpectralTable = SpectralTable::build(&stack, &TableSpec::reflectance()).unwrap();
    let region = table
        .report()
        .unresolved
        .expect("R is discontinuous at grazing");
    // The region is a sliver at grazing incidence, around one wavelength.
    assert!(
        region.cos_theta_min < 1e-12 && region.cos_theta_max < 1e-3,
        "{region:?}"
    );
    assert!(
        region.wavelength_max_nm - region.wavelength_min_nm < 1.0,
        "{region:?}"
    );
    // Outside it the tolerance holds, grazing included.
    let skip = Some((
        (region.cos_theta_min, region.cos_theta_max),
        (region.wavelength_min_nm, region.wavelength_max_nm),
    ));
    for (i, cos_range) in [(0.0, 1.0), (0.0, 0.02), (0.0, 1e-3)]
        .into_iter()
        .enumerate()
    {
        let (e, c, w) = r_error_in(&stack, &table, cos_range, skip, 20_000, 91 + i as u64);
        assert!(e <= 1e-2, "|ΔR| {e:.3e} at cos θ₀ {c:.3e}, {w:.3} nm");
    }
    // Inside it no interpolation can hold: at cos θ₀ = 10⁻⁵ R dips to ~0 within the box while
    // R(0, λ) = 1, and the table is off by more than 0.5 there.
    let plane = table.plane(Channel::R).unwrap();
    let c = 1e-5;
    let (dip_r, dip_w) = (0..4000)
        .map(|k| {
            let w = region.wavelength_min_nm
                + (region.wavelength_max_nm - region.wavelength_min_nm) * k as f64 / 3999.0;
            (stack.sample(w).unwrap().reflectance(c).unpolarized(), w)
        })
        .fold((2.0, 0.0), |a, b| if b.0 < a.0 { b } else { a });
    assert!(dip_r < 0.1, "R at the dip {dip_r}");
    assert!((plane.lookup(c, dip_w) as f64 - dip_r).abs() > 0.5);
    assert_eq!(
        stack.sample(dip_w).unwrap().reflectance(0.0).unpolarized(),
        1.0
    );
    // Asked to fail instead, the build names the limit.
    let strict = TableSpec::reflectance().with_unresolved(UnresolvedCells::Fail);
    let err = SpectralTable::<f32>::build(&stack, &strict)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("could not be met") && err.contains("max_bisections = 10"),
        "{err}"
    );
}

#[test]
fn the_default_range_is_narrowed_to_the_materials_and_says_so() {
    let table: SpectralTable =
        SpectralTable::build(&limited_stack(), &TableSpec::reflectance()).unwrap();
    let range = table.wavelength_axis().range();
    assert_eq!((range.first, range.last), (400.0, 700.0));
    let note = table.report().range_note.clone().unwrap();
    assert!(
        note.contains("narrowed to 400–700 nm") && note.contains("limited (400–700 nm)"),
        "{note}"
    );
    // Constants do not limit it; a clamping material does not either.
    let clamped = Material::table("clamped", &[[400.0, 1.5, 0.0], [700.0, 1.5, 0.0]])
        .unwrap()
        .with_clamping();
    let stack = Stack::with_ambient_index(1.0, vec![], clamped).unwrap();
    let table: SpectralTable = SpectralTable::build(&stack, &TableSpec::reflectance()).unwrap();
    let range = table.wavelength_axis().range();
    assert_eq!((range.first, range.last), (360.0, 830.0));
    assert_eq!(table.report().range_note, None);
}

#[test]
fn table_spec_constructors_name_their_quantity() {
    let stack = coated_glass();
    let grid = |s: TableSpec| s.with_uniform_nodes(6, 7);
    let cases = [
        (TableSpec::reflectance(), vec![Channel::R]),
        (TableSpec::transmittance(), vec![Channel::T]),
        (
            TableSpec::reflectance_and_transmittance(),
            vec![Channel::R, Channel::T],
        ),
        (TableSpec::new(&all_channels()), all_channels()),
    ];
    for (spec, channels) in cases {
        assert_eq!(spec.grid, multifilm::table::TableGrid::default());
        let table: SpectralTable = SpectralTable::build(&stack, &grid(spec)).unwrap();
        assert_eq!(table.channels(), channels.as_slice());
        assert_eq!(table.values().len(), channels.len() * 6 * 7);
        let uniform = table.report().uniform_axes;
        assert!(uniform.angle && uniform.wavelength);
    }
    // The default grid is the error-controlled one.
    let default = multifilm::table::TableGrid::default();
    assert_eq!(default.tolerance, Some(1e-2));
    assert_eq!(default.wavelength_range_nm, None);
    assert_eq!(grid(TableSpec::reflectance()).grid.tolerance, None);
}

#[test]
fn hero_lookups_equal_single_lookups_bit_for_bit() {
    let stack = teapot();
    let specs = [
        TableSpec::reflectance().with_uniform_nodes(31, 41),
        TableSpec::reflectance(),
        TableSpec::reflectance()
            .with_uniform_nodes(31, 41)
            .with_angle_param(AngleParam::Theta),
        TableSpec::reflectance()
            .with_start_nodes(9, 9)
            .with_angle_param(AngleParam::SinSquared)
            .with_tolerance(3e-2),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let odd = [
        f64::NAN,
        f64::INFINITY,
        -f64::INFINITY,
        -0.5,
        1.5,
        0.0,
        1.0,
        1e300,
    ];
    for spec in &specs {
        let t32: SpectralTable<f32> = SpectralTable::build(&stack, spec).unwrap();
        let t64: SpectralTable<f64> = SpectralTable::build(&stack, spec).unwrap();
        let (p32, p64) = (
            t32.plane(Channel::R).unwrap(),
            t64.plane(Channel::R).unwrap(),
        );
        for hit in 0..300 {
            let c = if hit < odd.len() {
                odd[hit]
            } else {
                rng.gen_range(-0.1..1.1)
            };
            let n = 1 + hit % 16;
            let mut w: Vec<f64> = (0..n).map(|_| rng.gen_range(300.0..900.0)).collect();
            w[0] = odd[hit % odd.len()];
            let mut out32 = vec![0f32; n];
            let mut out64 = vec![0f64; n];
            p32.lookup_hero_into(c, &w, &mut out32);
            p64.lookup_hero_into(c, &w, &mut out64);
            for k in 0..n {
                assert_eq!(
                    out32[k].to_bits(),
                    p32.lookup(c, w[k]).to_bits(),
                    "{c} {}",
                    w[k]
                );
                assert_eq!(
                    out64[k].to_bits(),
                    p64.lookup(c, w[k]).to_bits(),
                    "{c} {}",
                    w[k]
                );
                assert!(out32[k].is_finite());
            }
            let four = [w[0], 400.0, 517.5, 635.0];
            let hero = p32.lookup_hero(c, four);
            for k in 0..4 {
                assert_eq!(hero[k].to_bits(), p32.lookup(c, four[k]).to_bits());
            }
            assert_eq!(
                p32.lookup_hero(c, [w[0]])[0].to_bits(),
                p32.lookup(c, w[0]).to_bits()
            );
        }
    }
}

mod thickness_colour {
    use super::*;
    use multifilm::colour::{
        Adaptation, BandOptions, Illuminant, Observer, Sampling, StackColour, Xyz,
    };
    use multifilm::table::{ThicknessColourTable, ThicknessColourTableSpec};

    fn bands() -> Sampling {
        Sampling::Bands(32, BandOptions::default())
    }

    /// The table's colour of `stack`: D65, CIE 1931, Bands(32) with `fixed` sub-samples per bin,
    /// adapted to D65 (a no-op under D65).
    fn colour_of(stack: &Stack, fixed: Option<usize>) -> StackColour {
        let sampling = match fixed {
            Some(m) => Sampling::Bands(32, BandOptions::fixed(m)),
            None => bands(),
        };
        StackColour::new(stack, Illuminant::d65(), Observer::Cie1931, sampling)
            .unwrap()
            .with_adaptation(Adaptation::BradfordToD65)
    }

    fn build(
        stack: &Stack,
        spec: &ThicknessColourTableSpec,
    ) -> multifilm::Result<ThicknessColourTable> {
        ThicknessColourTable::build(
            stack,
            Illuminant::d65(),
            Observer::Cie1931,
            bands(),
            Adaptation::BradfordToD65,
            spec,
        )
    }

    /// `stack` with every layer `s` times as thick, built by hand.
    fn rebuilt(stack: &Stack, s: f64) -> Stack {
        let layers = stack
            .layers()
            .iter()
            .map(|l| Layer::new(l.material.clone(), l.thickness_nm * s))
            .collect();
        Stack::new(stack.ambient().clone(), layers, stack.substrate().clone()).unwrap()
    }

    #[test]
    fn thickness_colour_tables_are_exact_at_nodes_and_within_tolerance_between() {
        let stack = soap_film();
        let tol = 1.0;
        let spec = ThicknessColourTableSpec::reflectance(17, (0.5, 1.5), 17)
            .with_angle_range_deg(0.0, 85.0)
            .with_tolerance_de2000(tol);
        let table = build(&stack, &spec).unwrap();
        let report = *table.report();
        assert!(report.max_de2000 <= 0.8 * tol, "{report:?}");
        assert!(report.passes > 1 && report.scale_nodes > 17, "{report:?}");
        // The sub-samples of the thickest film's own plan, used at every scale.
        let fixed = report.subsamples_per_bin;
        let thickest = multifilm::colour::BandPlan::new(
            &rebuilt(&stack, 1.5),
            multifilm::colour::Bins::visible(32).unwrap(),
            BandOptions::default(),
        )
        .unwrap();
        let most = (0..32).map(|b| thickest.subsample_count(b)).max();
        assert_eq!(fixed, most);
        // At the nodes: the colour of the stack rebuilt at that thickness, to f32 rounding.
        let (cos, scales) = (table.angle_axis().nodes(), table.scale_axis().nodes());
        for &s in scales.iter().step_by(7) {
            let direct = colour_of(&rebuilt(&stack, s), fixed);
            for &c in cos.iter().step_by(3) {
                let xyz = direct.reflectance_xyz(c);
                let rgb = direct.linear_srgb(xyz);
                let got = table.lookup(c, s);
                assert_eq!(
                    got.xyz.to_array(),
                    [xyz.x as f32, xyz.y as f32, xyz.z as f32]
                );
                assert_eq!(
                    got.linear_srgb.to_array(),
                    [rgb.r as f32, rgb.g as f32, rgb.b as f32]
                );
                assert_eq!(table.lookup_linear_srgb(c, s), got.linear_srgb);
            }
        }
        // Between them: random (cos θ₀, scale) against the rebuilt stack's direct colour.
        let mut rng = ChaCha8Rng::seed_from_u64(31);
        let mut worst = 0.0f64;
        for _ in 0..60 {
            let s = rng.gen_range(0.5..1.5);
            let direct = colour_of(&rebuilt(&stack, s), fixed);
            let own = colour_of(&rebuilt(&stack, s), None);
            for _ in 0..5 {
                let c = rng.gen_range(85f64.to_radians().cos()..1.0);
                let got = table.lookup(c, s);
                worst = worst.max(table.delta_e_2000(&got, direct.reflectance_xyz(c)));
                // The fixed sampling agrees with the thinner film's own plan.
                let xyz = direct.reflectance_xyz(c);
                let own_xyz = own.reflectance_xyz(c);
                let white = table.white();
                let de = own_xyz.to_lab(white).delta_e_2000(&xyz.to_lab(white));
                assert!(
                    de < 0.5,
                    "fixed vs own sampling ΔE00 {de:.3} at s {s}, cos {c}"
                );
            }
        }
        assert!(worst <= tol, "random-point ΔE00 {worst:.3} > {tol}");
        // At scale 1 it is the plain colour table of the stack.
        let plain = multifilm::table::ColourTable::build(
            &colour_of(&stack, fixed),
            &multifilm::table::ColourTableSpec::reflectance(cos.len())
                .with_angle_range_deg(0.0, 85.0),
        )
        .unwrap();
        assert!(scales.contains(&1.0));
        for &c in cos {
            assert_eq!(table.lookup(c, 1.0), plain.lookup(c));
        }
    }

    #[test]
    fn thickness_colour_tables_clamp_validate_and_never_fail() {
        let stack = soap_film();
        let spec = ThicknessColourTableSpec::reflectance(5, (0.5, 1.5), 4);
        let table = build(&stack, &spec).unwrap();
        assert_eq!(table.values().len(), 6 * 5 * 4);
        assert_eq!(table.report().max_de2000, table.report().max_de2000.abs());
        let edge = table.lookup(0.0, 0.5);
        assert_eq!(table.lookup(f64::NAN, f64::NAN), edge);
        assert_eq!(table.lookup(-2.0, -1.0), edge);
        assert_eq!(table.lookup(f64::INFINITY, 9.0), table.lookup(1.0, 1.5));
        for c in [f64::NAN, -1.0, 0.3, 2.0, f64::NEG_INFINITY] {
            for s in [f64::NAN, -1.0, 0.7, 1e9, f64::INFINITY] {
                let v = table.lookup(c, s);
                let all = v.xyz.to_array().into_iter().chain(v.linear_srgb.to_array());
                assert!(all.into_iter().all(f32::is_finite), "{c} {s}");
            }
        }
        let w: Xyz = table.white();
        assert!((w.y - 1.0).abs() < 1e-12);
        let bad = [
            ThicknessColourTableSpec::reflectance(1, (0.5, 1.5), 4),
            ThicknessColourTableSpec::reflectance(5, (0.5, 1.5), 1),
            ThicknessColourTableSpec::reflectance(5, (-0.5, 1.5), 4),
            ThicknessColourTableSpec::reflectance(5, (1.5, 1.5), 4),
            ThicknessColourTableSpec::reflectance(5, (0.5, f64::NAN), 4),
            ThicknessColourTableSpec::reflectance(5, (0.5, 1.5), 4).with_tolerance_de2000(0.0),
            ThicknessColourTableSpec::reflectance(5, (0.5, 1.5), 4).with_angle_range_deg(0.0, 91.0),
        ];
        for spec in bad {
            match build(&stack, &spec) {
                Err(Error::InvalidParameter { what, .. }) => {
                    assert!(what.starts_with("thickness colour table spec"), "{what}")
                }
                other => panic!("{spec:?} gave {other:?}"),
            }
        }
        // The colour module's errors come through (0 bins).
        let zero = ThicknessColourTable::build(
            &stack,
            Illuminant::d65(),
            Observer::Cie1931,
            Sampling::Bands(0, BandOptions::default()),
            Adaptation::None,
            &spec,
        );
        assert!(zero.is_err());
    }
}

#[test]
fn an_unreachable_tolerance_is_a_clear_error() {
    // In sin θ₀ the reflectance has an infinite slope at grazing incidence (cos θ₀ = √(1 − u²)),
    // so bisection gains only √2 per level there and cells at the finest width still miss.
    let spec = TableSpec::reflectance()
        .with_start_nodes(5, 5)
        .with_wavelength_range_nm(500.0, 600.0)
        .with_angle_param(AngleParam::SinTheta)
        .with_tolerance(2e-2)
        .with_unresolved(UnresolvedCells::Fail);
    match SpectralTable::<f32>::build(&teapot(), &spec) {
        Err(Error::InvalidParameter { what, reason }) => {
            assert_eq!(what, "table spec tolerance");
            assert!(reason.contains("could not be met"), "{reason}");
            assert!(
                reason.contains("cells of the angle axis at the finest width allowed")
                    && reason.contains("max_bisections = 10"),
                "the error names the limit: {reason}"
            );
        }
        other => panic!("expected an error, got {other:?}"),
    }
    // The index map's limit, with bisections allowed up to 30.
    match SpectralTable::<f32>::build(&teapot(), &spec.clone().with_max_bisections(30)) {
        Err(Error::InvalidParameter { reason, .. }) => assert!(
            reason.contains("at the finest width its index map allows (1048576 entries)"),
            "{reason}"
        ),
        other => panic!("expected an error, got {other:?}"),
    }
    // Reported instead: the region is the grazing end, and everywhere else holds.
    let spec = spec_sin_theta_reported();
    let table: SpectralTable = SpectralTable::build(&teapot(), &spec).unwrap();
    let region = table
        .report()
        .unresolved
        .expect("grazing cannot be resolved in sin θ₀");
    assert!(
        region.cos_theta_min < 1e-6 && region.cos_theta_max < 0.05,
        "{region:?}"
    );
    assert!(
        region.max_error > 0.8 * 2e-2 && region.points > 0,
        "{region:?}"
    );
}

fn spec_sin_theta_reported() -> TableSpec {
    TableSpec::reflectance()
        .with_start_nodes(5, 5)
        .with_wavelength_range_nm(500.0, 600.0)
        .with_angle_param(AngleParam::SinTheta)
        .with_tolerance(2e-2)
}

mod colour_tables {
    use super::*;
    use multifilm::colour::{
        Adaptation, BandOptions, Illuminant, Observer, Sampling, StackColour, Xyz,
    };
    use multifilm::table::{ColourTable, ColourTableSpec, LinearSrgb32};

    pub(super) fn teapot_colour() -> StackColour {
        StackColour::new(
            &teapot(),
            Illuminant::d65(),
            Observer::Cie1931,
            Sampling::Bands(16, BandOptions::default()),
        )
        .unwrap()
        .with_adaptation(Adaptation::BradfordToD65)
    }

    /// The batched colour lookup equals the single lookup bit for bit on every instruction set this
    /// CPU has (NaN, ends, tail included), for a full and a restricted angle range.
    #[test]
    fn batch_colour_lookup_equals_single_lookups() {
        let colour = teapot_colour();
        let full = ColourTable::build(&colour, &ColourTableSpec::reflectance(64)).unwrap();
        let part = ColourTableSpec::reflectance(33).with_angle_range_deg(10.0, 60.0);
        let part = ColourTable::build(&colour, &part).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut cos: Vec<f64> = (0..997).map(|_| rng.gen_range(-0.1..1.1)).collect();
        cos[3] = f64::NAN;
        cos[40] = f64::INFINITY;
        cos[41] = f64::NEG_INFINITY;
        cos[42] = 0.5;
        cos[43] = 1.0;
        for (table, isa) in [&full, &part]
            .into_iter()
            .flat_map(|t| Isa::available().into_iter().map(move |isa| (t, isa)))
        {
            let mut out = vec![LinearSrgb32::default(); cos.len()];
            table
                .lookup_linear_srgb_into_with(isa, &cos, &mut out)
                .unwrap();
            for (i, (&c, o)) in cos.iter().zip(&out).enumerate() {
                let (o, single) = (o.to_array(), table.lookup_linear_srgb(c).to_array());
                for ch in 0..3 {
                    assert!(o[ch].is_finite(), "{isa:?} query {i}");
                    assert_eq!(
                        o[ch].to_bits(),
                        single[ch].to_bits(),
                        "{isa:?} query {i} ({c}) channel {ch}"
                    );
                }
            }
        }
    }

    #[test]
    fn colour_table_agrees_with_direct_colour_within_its_tolerance() {
        let colour = teapot_colour();
        let tol = 0.5;
        let spec = ColourTableSpec::reflectance(17).with_tolerance_de2000(tol);
        let table = ColourTable::build(&colour, &spec).unwrap();
        let report = *table.report();
        assert!(
            report.max_de2000 <= tol && report.angle_nodes > 17,
            "{report:?}"
        );
        let mut rng = ChaCha8Rng::seed_from_u64(99);
        let mut worst = 0.0f64;
        for _ in 0..400 {
            let c: f64 = rng.gen_range(0.0..1.0);
            let xyz = colour.reflectance_xyz(c);
            let rgb = colour.linear_srgb(xyz);
            let s = table.lookup(c);
            worst = worst.max(table.delta_e_2000(&s, xyz));
            // XYZ and RGB agree with the direct values to the interpolation error.
            for (k, v) in [rgb.r, rgb.g, rgb.b].into_iter().enumerate() {
                assert!(
                    (s.linear_srgb.to_array()[k] as f64 - v).abs() < 0.05,
                    "rgb {k} at {c}"
                );
            }
            assert_eq!(table.lookup_linear_srgb(c), s.linear_srgb);
            assert_eq!(table.lookup_xyz(c), s.xyz);
        }
        assert!(
            worst <= tol,
            "random-angle ΔE00 {worst:.3} > tolerance {tol}"
        );
    }

    /// The recommended colour table meets ΔE₀₀ ≤ 1 with the 32-band sampling the docs show, on
    /// the Teapot (measured metals) and on a soap film, where 32 fixed nodes do not.
    #[test]
    fn the_recommended_colour_table_meets_de2000_1_with_32_bands() {
        for stack in [multifilm::paper::teapot().unwrap(), super::soap_film()] {
            let colour = StackColour::new(
                &stack,
                Illuminant::d65(),
                Observer::Cie1931,
                Sampling::Bands(32, BandOptions::default()),
            )
            .unwrap()
            .with_adaptation(Adaptation::BradfordToD65);
            let spec = ColourTableSpec::recommended();
            assert_eq!(
                spec.tolerance_de2000,
                Some(multifilm::table::RECOMMENDED_DE2000)
            );
            let table = ColourTable::build(&colour, &spec).unwrap();
            assert!(table.report().max_de2000 <= 0.8, "{:?}", table.report());
            let mut rng = ChaCha8Rng::seed_from_u64(12);
            let worst = (0..400)
                .map(|_| {
                    let c: f64 = rng.gen_range(0.0..1.0);
                    table.delta_e_2000(&table.lookup(c), colour.reflectance_xyz(c))
                })
                .fold(0.0, f64::max);
            assert!(worst <= 1.0, "random-angle ΔE00 {worst:.3}");
        }
    }

    #[test]
    fn f32_colours_convert_to_and_from_the_colour_module() {
        let rgb = multifilm::colour::LinearSrgb {
            r: 0.25,
            g: -0.5,
            b: 1.5,
        };
        let small = LinearSrgb32::from(rgb);
        assert_eq!(small.to_array(), [0.25, -0.5, 1.5]);
        assert_eq!(multifilm::colour::LinearSrgb::from(small), rgb);
        let xyz = Xyz::new(0.1, 0.2, 0.3);
        let x32 = multifilm::table::Xyz32::from(xyz);
        assert_eq!(x32.to_array(), [0.1f32, 0.2, 0.3]);
        let back = Xyz::from(x32);
        assert!((back.y - 0.2).abs() < 1e-8);
        // Interleaved: a slice of them is r, g, b, r, g, b, ...
        assert_eq!(std::mem::size_of::<LinearSrgb32>(), 12);
    }

    #[test]
    fn colour_table_is_exact_at_nodes_and_clamps() {
        let colour = teapot_colour();
        let table = ColourTable::build(&colour, &ColourTableSpec::reflectance(33)).unwrap();
        assert_eq!(table.values().len(), 6 * 33);
        assert_eq!(table.bytes(), 6 * 33 * 4 + 33 * 8);
        for &c in table.axis().nodes() {
            let xyz = colour.reflectance_xyz(c);
            let rgb = colour.linear_srgb(xyz);
            let s = table.lookup(c);
            assert_eq!(s.xyz.to_array(), [xyz.x as f32, xyz.y as f32, xyz.z as f32]);
            assert_eq!(
                s.linear_srgb.to_array(),
                [rgb.r as f32, rgb.g as f32, rgb.b as f32]
            );
        }
        let grazing = table.lookup(0.0);
        assert_eq!(table.lookup(f64::NAN), grazing);
        assert_eq!(table.lookup(-3.0), grazing);
        assert_eq!(table.lookup(f64::INFINITY), table.lookup(1.0));
        // The white point is the illuminant's (Y = 1).
        let w: Xyz = table.white();
        assert!((w.y - 1.0).abs() < 1e-12);
    }

    #[test]
    fn invalid_colour_specs_are_errors() {
        let colour = teapot_colour();
        for spec in [
            ColourTableSpec::reflectance(1),
            ColourTableSpec::reflectance(8).with_angle_range_deg(50.0, 40.0),
            ColourTableSpec::reflectance(8).with_tolerance_de2000(0.0),
        ] {
            let err = ColourTable::build(&colour, &spec).unwrap_err();
            assert!(matches!(err, Error::InvalidParameter { .. }), "{err:?}");
        }
    }

    #[test]
    fn colour_raw_export_has_the_documented_layout() {
        let table = ColourTable::build(&teapot_colour(), &ColourTableSpec::reflectance(5)).unwrap();
        let raw = table.to_raw_f32();
        let u32_at = |o: usize| u32::from_le_bytes(raw[o..o + 4].try_into().unwrap());
        let f32_at = |o: usize| f32::from_le_bytes(raw[o..o + 4].try_into().unwrap());
        assert_eq!(&raw[0..8], b"MFCOLOR\0");
        assert_eq!((u32_at(8), u32_at(12), u32_at(16)), (1, 5, 0));
        let mut o = 20;
        for &c in table.axis().nodes() {
            assert_eq!(f32_at(o), c as f32);
            o += 4;
        }
        for &v in table.values() {
            assert_eq!(f32_at(o), v);
            o += 4;
        }
        assert_eq!(o, raw.len());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(1000))]
        #[test]
        fn colour_lookups_never_fail_or_return_nan(c in any_f64()) {
            thread_local! {
                static TABLE: ColourTable =
                    ColourTable::build(&teapot_colour(), &ColourTableSpec::reflectance(9)).unwrap();
            }
            TABLE.with(|t| {
                let s = t.lookup(c);
                let all = s.xyz.to_array().into_iter().chain(s.linear_srgb.to_array());
                prop_assert!(all.into_iter().all(|v| v.is_finite()), "{s:?} at {c}");
                prop_assert!(s.xyz.y >= 0.0 && s.xyz.y <= 1.0);
                Ok(())
            })?;
        }
    }

    #[cfg(feature = "serde")]
    #[test]
    fn colour_table_save_load_round_trips_and_rejects_corruption() {
        let table = ColourTable::build(&teapot_colour(), &ColourTableSpec::reflectance(9)).unwrap();
        let json = table.to_json();
        let back = ColourTable::from_json(&json).unwrap();
        assert_eq!(back, table);
        let bits = |t: &ColourTable| t.values().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&back), bits(&table));
        let wrong = json.replace("\"version\":1", "\"version\":7");
        let err = ColourTable::from_json(&wrong).unwrap_err().to_string();
        assert!(err.contains("version 7 is not supported"), "{err}");
        let spectral = SpectralTable::<f32>::from_json(&json)
            .unwrap_err()
            .to_string();
        assert!(spectral.contains("holds a 'colour' table"), "{spectral}");
    }
}

mod rough_tables {
    //! Rough substrates: k_r tables and the factorised k_d.
    use super::*;
    use multifilm::Roughness;
    use multifilm::rough::{DiffuseForm, RoughSample};
    use multifilm::table::{
        DiffuseFactor, DiffuseFactors, FactorDirection, RoughSpecular, Seed, SpectralSource,
    };

    /// The Teapot with the rough substrate of Fig. 9(b) (σ₀ = 50 nm, τ = 300 nm).
    fn rough_teapot() -> Stack {
        multifilm::paper::roughened(teapot()).unwrap()
    }

    fn rough_cylinder() -> Stack {
        multifilm::paper::cylinder_constant_550nm()
            .unwrap()
            .with_roughness(
                Roughness::new(50.0, 300.0)
                    .unwrap()
                    .with_uniform_diffuse_albedo(0.1)
                    .unwrap(),
            )
            .unwrap()
    }

    #[test]
    fn rough_kd_factorisation_is_exact() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for stack in [rough_teapot(), rough_cylinder()] {
            for form in [
                DiffuseForm::Reciprocal,
                DiffuseForm::EnergyConsistent,
                DiffuseForm::PaperEq17,
            ] {
                let mut worst = 0.0f64;
                for _ in 0..20 {
                    let w = rng.gen_range(380.0..780.0);
                    let rough = RoughSample::from_stack(&stack, w).unwrap();
                    let seed = Seed::new(&stack, w).unwrap();
                    let light = DiffuseFactor {
                        stack: &stack,
                        form,
                        direction: FactorDirection::Light,
                    }
                    .sample(w)
                    .unwrap();
                    let view = DiffuseFactor {
                        stack: &stack,
                        form,
                        direction: FactorDirection::View,
                    }
                    .sample(w)
                    .unwrap();
                    for _ in 0..50 {
                        let (cl, cv, ca): (f64, f64, f64) = (
                            rng.gen_range(0.0..1.0),
                            rng.gen_range(0.0..1.0),
                            rng.gen_range(-1.0..1.0),
                        );
                        let direct = rough.diffuse(cl, cv, ca, form);
                        let (f, g) = (light.factor(cl), view.factor(cv));
                        let eta = seed.at(cl, cv, ca);
                        for (d, fg) in [(direct.s, f.s * g.s), (direct.p, f.p * g.p)] {
                            let rel = (eta * fg - d).abs() / d.abs().max(1e-300);
                            if d > 1e-12 {
                                worst = worst.max(rel);
                            }
                        }
                    }
                }
                assert!(worst < 1e-9, "{form:?}: relative error {worst:e}");
            }
        }
    }

    #[test]
    fn rough_specular_table_meets_tolerance_and_is_exact_at_nodes() {
        let stack = rough_teapot();
        let source = RoughSpecular(&stack);
        let spec = TableSpec::reflectance()
            .with_start_nodes(9, 9)
            .with_wavelength_range_nm(450.0, 650.0)
            .with_tolerance(5e-3);
        let table: SpectralTable = SpectralTable::build_from(&source, &spec).unwrap();
        let p = table.plane(Channel::R).unwrap();
        for &w in table.wavelength_axis().nodes() {
            let rough = RoughSample::from_stack(&stack, w).unwrap();
            for c in table.angle_nodes_cos_theta() {
                assert_eq!(p.lookup(c, w), rough.kr(c) as f32);
            }
        }
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let mut worst = 0.0f64;
        for _ in 0..300 {
            let w = rng.gen_range(450.0..650.0);
            let rough = RoughSample::from_stack(&stack, w).unwrap();
            for _ in 0..20 {
                let c = rng.gen_range(0.0..1.0);
                worst = worst.max((p.lookup(c, w) as f64 - rough.kr(c)).abs());
            }
        }
        assert!(worst <= 5e-3, "{worst}");
        let err = SpectralTable::<f32>::build_from(
            &source,
            &TableSpec::reflectance().with_channels(&[Channel::T]),
        )
        .unwrap_err();
        assert!(err.to_string().contains("R, R_s and R_p only"), "{err}");
    }

    #[test]
    fn diffuse_factor_tables_reproduce_kd() {
        let stack = rough_teapot();
        let form = DiffuseForm::Reciprocal;
        let tol = 2e-3;
        let spec = TableSpec::reflectance()
            .with_start_nodes(9, 9)
            .with_wavelength_range_nm(500.0, 600.0)
            .with_tolerance(tol);
        let tables: DiffuseFactors = DiffuseFactors::build(&stack, form, &spec.grid).unwrap();
        let light = DiffuseFactor {
            stack: &stack,
            form,
            direction: FactorDirection::Light,
        };
        let view = DiffuseFactor {
            stack: &stack,
            form,
            direction: FactorDirection::View,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let mut worst_ratio = 0.0f64;
        for _ in 0..100 {
            let w = rng.gen_range(500.0..600.0);
            let rough = RoughSample::from_stack(&stack, w).unwrap();
            let seed = Seed::new(&stack, w).unwrap();
            let (fl, gv) = (light.sample(w).unwrap(), view.sample(w).unwrap());
            for _ in 0..20 {
                let (cl, cv, ca): (f64, f64, f64) = (
                    rng.gen_range(0.0..1.0),
                    rng.gen_range(0.0..1.0),
                    rng.gen_range(-1.0..1.0),
                );
                let direct = rough.kd(cl, cv, ca, form);
                let got = tables.kd(&seed, cl, cv, ca, w);
                let (f, g) = (fl.factor(cl), gv.factor(cv));
                let eta = seed.at(cl, cv, ca);
                // |F̃G̃ − FG| ≤ |F|·tol + |G|·tol + tol² per polarization.
                let bound = eta
                    * 0.5
                    * ((f.s.abs() + g.s.abs()) * tol
                        + (f.p.abs() + g.p.abs()) * tol
                        + 2.0 * tol * tol)
                    + 1e-12;
                assert!(
                    (got - direct).abs() <= bound,
                    "kd {got} vs {direct}, bound {bound}"
                );
                worst_ratio = worst_ratio.max((got - direct).abs() / bound);
            }
        }
        assert!(worst_ratio > 0.0, "the tables are not the direct values");
        // NaN directions count as grazing, as everywhere in the crate.
        let seed = Seed::new(&stack, 550.0).unwrap();
        let at_nan = tables.kd(&seed, f64::NAN, 0.5, 0.0, 550.0);
        assert!(at_nan.is_finite());
        assert_eq!(at_nan, tables.kd(&seed, 0.0, 0.5, 0.0, 550.0));
    }
}

/// The batched lookup (explicit gathers on x86_64, blocks of 16 elsewhere) returns exactly the
/// single lookup's value for every query and every instruction set this CPU has, including NaN,
/// infinities, out-of-range values, exact nodes and a tail shorter than a block, on uniform,
/// error-controlled and θ-parametrised tables.
#[test]
fn batch_lookup_equals_single_lookups_bit_for_bit() {
    let stack = teapot();
    let spec = TableSpec::reflectance().with_uniform_nodes(90, 81);
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    let specials = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        -1.0,
        2.0,
        0.0,
        1.0,
        1e300,
        -1e300,
    ];
    let mut cos = Vec::new();
    let mut wl = Vec::new();
    for i in 0..1000 {
        let c = match i % 10 {
            0 => specials[rng.gen_range(0..specials.len())],
            1 => (rng.gen_range(0..90) as f64) / 89.0, // at or near the nodes
            _ => rng.r#gen::<f64>(),
        };
        let w = match i % 7 {
            0 => [f64::NAN, 100.0, 5000.0, 380.0, 780.0, f64::INFINITY][rng.gen_range(0..6)],
            1 => 380.0 + 5.0 * rng.gen_range(0..81) as f64,
            _ => rng.gen_range(380.0..780.0),
        };
        cos.push(c);
        wl.push(w);
    }
    let n = cos.len() - 3; // not a multiple of any block size
    let (cos, wl) = (&cos[..n], &wl[..n]);
    let tables = [
        ("uniform cos θ", spec.clone()),
        (
            "error-controlled (dyadic)",
            TableSpec::reflectance()
                .with_start_nodes(17, 17)
                .with_tolerance(3e-3),
        ),
        (
            "uniform θ",
            spec.clone().with_angle_param(AngleParam::Theta),
        ),
    ];
    for (name, spec) in tables {
        let t32 = SpectralTable::<f32>::build(&stack, &spec).unwrap();
        let t64 = SpectralTable::<f64>::build(&stack, &spec).unwrap();
        let (p32, p64) = (
            t32.plane(Channel::R).unwrap(),
            t64.plane(Channel::R).unwrap(),
        );
        for isa in Isa::available() {
            let mut out32 = vec![0f32; n];
            p32.lookup_into_with(isa, cos, wl, &mut out32).unwrap();
            let mut out64 = vec![0f64; n];
            p64.lookup_into_with(isa, cos, wl, &mut out64).unwrap();
            for i in 0..n {
                let (a, b) = (p32.lookup(cos[i], wl[i]), p64.lookup(cos[i], wl[i]));
                let at = format!("{name}, {isa:?}, query {i}: ({}, {})", cos[i], wl[i]);
                assert!(a.is_finite() && b.is_finite(), "{at}");
                assert_eq!(out32[i].to_bits(), a.to_bits(), "f32 {at}");
                assert_eq!(out64[i].to_bits(), b.to_bits(), "f64 {at}");
            }
        }
    }
}

/// `Plane::lookup_spectrum_into` is `Plane::lookup` at every wavelength node, bit for bit, for every
/// channel of uniform, error-controlled and θ-parametrised tables, f32 and f64, at random angles,
/// the angle nodes and the edge cases (NaN, ±∞, outside [0, 1]).
#[test]
fn spectrum_lookup_equals_single_lookups_at_the_wavelength_nodes() {
    fn check<T: multifilm::table::TableValue + std::fmt::Debug>(
        name: &str,
        table: &SpectralTable<T>,
        cos: &[f64],
    ) {
        let nodes = table.wavelength_axis().nodes();
        let mut spectrum = vec![T::default(); nodes.len()];
        for &channel in table.channels() {
            let plane = table.plane(channel).unwrap();
            for &c in cos {
                plane.lookup_spectrum_into(c, &mut spectrum);
                for (j, (&w, &v)) in nodes.iter().zip(&spectrum).enumerate() {
                    assert_eq!(
                        v,
                        plane.lookup(c, w),
                        "{name}, {}, cos {c}, node {j} ({w} nm)",
                        channel.name()
                    );
                    let (a, b) = (format!("{v:?}"), format!("{:?}", plane.lookup(c, w)));
                    assert_eq!(a, b, "{name}: the same bits (sign of zero included)");
                }
            }
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let mut cos: Vec<f64> = (0..200).map(|_| rng.r#gen::<f64>()).collect();
    cos.extend((0..=30).map(|i| i as f64 / 30.0));
    cos.extend([f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.5, 1.5, -0.0]);
    let specs = [
        (
            "uniform cos θ",
            TableSpec::reflectance()
                .with_uniform_nodes(31, 41)
                .with_channels(&all_channels()),
        ),
        (
            "error-controlled",
            TableSpec::reflectance()
                .with_start_nodes(17, 17)
                .with_tolerance(3e-3),
        ),
        (
            "uniform θ",
            TableSpec::reflectance()
                .with_uniform_nodes(31, 41)
                .with_angle_param(AngleParam::Theta),
        ),
    ];
    for (name, spec) in specs {
        let stack = if name == "uniform cos θ" {
            coated_glass()
        } else {
            teapot()
        };
        check(
            name,
            &SpectralTable::<f32>::build(&stack, &spec).unwrap(),
            &cos,
        );
        check(
            name,
            &SpectralTable::<f64>::build(&stack, &spec).unwrap(),
            &cos,
        );
    }
}

mod band_tables {
    use super::*;
    use multifilm::colour::{BandOptions, BandPlan, Bins};
    use multifilm::table::{BandTable, BandTableSpec};

    /// A free-standing 20 µm film (a thick soap film): its fringes (≈ 5 nm apart at 550 nm) are
    /// narrower than the 10 nm bins.
    fn thick_film() -> Stack {
        Stack::with_ambient_index(
            1.0,
            vec![Layer::new(constant(1.5, 0.0), 20_000.0)],
            constant(1.0, 0.0),
        )
        .unwrap()
    }

    fn plan(stack: &Stack) -> BandPlan {
        BandPlan::new(
            stack,
            Bins::uniform(400.0, 700.0, 30).unwrap(),
            BandOptions::default(),
        )
        .unwrap()
    }

    /// At the nodes a lookup returns the direct bin means (as f32) exactly; between them the error
    /// stays within twice what the build measured at the midpoints (checked on random angles).
    #[test]
    fn band_tables_are_exact_at_nodes_and_within_their_report_between() {
        for stack in [thick_film(), teapot()] {
            let plan = plan(&stack);
            for channel in [
                Channel::R,
                Channel::new(Quantity::Reflectance, Polarization::P),
            ] {
                let table = BandTable::build(&plan, &BandTableSpec::new(channel, 61)).unwrap();
                let mut out = vec![0f32; table.bins()];
                for &c in table.axis().nodes() {
                    table.lookup_into(c, &mut out);
                    for (b, r) in plan.evaluate(c).iter().enumerate() {
                        assert_eq!(out[b], channel.of(r) as f32, "node {c}, bin {b}");
                    }
                }
                let bound = 2.0 * table.report().max_abs_error + 1e-6;
                assert!(table.report().max_abs_error > 0.0);
                let mut rng = ChaCha8Rng::seed_from_u64(3);
                for _ in 0..100 {
                    let c: f64 = rng.r#gen();
                    table.lookup_into(c, &mut out);
                    for (b, r) in plan.evaluate(c).iter().enumerate() {
                        let e = (out[b] as f64 - channel.of(r)).abs();
                        assert!(e <= bound, "cos {c}, bin {b}: {e} > {bound}");
                    }
                }
            }
        }
    }

    /// The bins do not alias: on the thick film a band table's bins agree with fine averages of
    /// the reflectance over each bin (200 points per bin), where a point-sampled spectral table
    /// at the bin centres is off by far more. Checked at the angle nodes with cos θ₀ ≥ 0.3: nearer
    /// grazing the fringes sharpen (the film's boundaries reflect more) and the default 8
    /// sub-samples per period leave errors of several 10⁻³ (docs/tables.md, "Band tables").
    #[test]
    fn band_tables_do_not_alias_on_thick_films() {
        let stack = thick_film();
        let plan = plan(&stack);
        let table = BandTable::build(&plan, &BandTableSpec::new(Channel::R, 31)).unwrap();
        let point = SpectralTable::<f32>::build(
            &stack,
            &TableSpec::reflectance()
                .with_wavelength_range_nm(405.0, 695.0)
                .with_uniform_nodes(31, 30),
        )
        .unwrap();
        let (mut band_err, mut point_err) = (0.0f64, 0.0f64);
        let mut out = vec![0f32; table.bins()];
        for &c in table.axis().nodes().iter().filter(|&&c| c >= 0.3) {
            table.lookup_into(c, &mut out);
            for (b, &v) in out.iter().enumerate() {
                let (lo, hi) = (400.0 + 10.0 * b as f64, 410.0 + 10.0 * b as f64);
                let fine: f64 = (0..200)
                    .map(|i| {
                        let w = lo + (i as f64 + 0.5) * (hi - lo) / 200.0;
                        stack.sample(w).unwrap().reflectance(c).unpolarized()
                    })
                    .sum::<f64>()
                    / 200.0;
                band_err = band_err.max((v as f64 - fine).abs());
                let centre = point.plane(Channel::R).unwrap().lookup(c, lo + 5.0) as f64;
                point_err = point_err.max((centre - fine).abs());
            }
        }
        println!(
            "thick film, 31 angle nodes: band table {band_err:.2e}, point table {point_err:.2e}"
        );
        assert!(band_err < 2e-3, "band table vs fine bin means: {band_err}");
        assert!(
            point_err > 10.0 * band_err,
            "point {point_err} vs band {band_err}"
        );
    }

    /// Lossless film: R + T = 1 in every bin (to f32 rounding); NaN, ±∞ and out-of-range angles
    /// clamp to the ends; bad specs and output lengths are clear errors / documented panics.
    #[test]
    fn band_tables_conserve_energy_clamp_and_validate() {
        let stack = thick_film();
        let plan = plan(&stack);
        let spec = |ch| BandTableSpec::new(ch, 17).with_angle_range_deg(10.0, 80.0);
        let r = BandTable::build(&plan, &spec(Channel::R)).unwrap();
        let t = BandTable::build(&plan, &spec(Channel::T)).unwrap();
        let (mut a, mut b) = (vec![0f32; r.bins()], vec![0f32; r.bins()]);
        for c in [0.2, 0.5, 0.77, 0.95] {
            r.lookup_into(c, &mut a);
            t.lookup_into(c, &mut b);
            for (x, y) in a.iter().zip(&b) {
                assert!((x + y - 1.0).abs() < 1e-5, "R + T = {}", x + y);
            }
        }
        let nodes = r.axis().nodes();
        let (first, last) = (nodes[0], nodes[nodes.len() - 1]);
        let mut at = vec![0f32; r.bins()];
        for (query, end) in [
            (f64::NAN, first),
            (f64::NEG_INFINITY, first),
            (-3.0, first),
            (0.0, first),
            (f64::INFINITY, last),
            (2.0, last),
            (1.0, last),
        ] {
            r.lookup_into(query, &mut a);
            r.lookup_into(end, &mut at);
            assert_eq!(a, at, "{query} should clamp to {end}");
            assert!(a.iter().all(|v| v.is_finite()));
        }
        for bad in [
            BandTableSpec::new(Channel::R, 1),
            BandTableSpec::new(Channel::R, 17).with_angle_range_deg(50.0, 40.0),
            BandTableSpec::new(Channel::R, 17).with_angle_range_deg(0.0, 91.0),
            BandTableSpec::new(Channel::R, 17).with_angle_range_deg(f64::NAN, 10.0),
        ] {
            let e = BandTable::build(&plan, &bad).unwrap_err();
            assert!(e.to_string().contains("band table spec"), "{e}");
        }
        let short = std::panic::catch_unwind(|| r.lookup_into(0.5, &mut [0f32; 3]));
        assert!(
            short.is_err(),
            "a wrong output length is a documented panic"
        );
    }

    /// Save → load is bit-exact (values, axis, bin edges, report); a corrupted value, a wrong kind
    /// and bad bin edges are clear errors.
    #[cfg(feature = "serde")]
    #[test]
    fn band_tables_round_trip_and_reject_corrupt_files() {
        let plan = plan(&thick_film());
        let spec = BandTableSpec::new(Channel::new(Quantity::Transmittance, Polarization::S), 9)
            .with_angle_range_deg(5.0, 75.0);
        let table = BandTable::build(&plan, &spec).unwrap();
        let json = table.to_json();
        let back = BandTable::from_json(&json).unwrap();
        assert_eq!(back, table);
        let bits = |t: &BandTable| t.values().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&back), bits(&table));
        let hex_start = json.find("\"values_hex\":\"").unwrap() + 14;
        let flip = if &json[hex_start..hex_start + 1] == "0" {
            "1"
        } else {
            "0"
        };
        let corrupt = format!("{}{flip}{}", &json[..hex_start], &json[hex_start + 1..]);
        let e = BandTable::from_json(&corrupt).unwrap_err().to_string();
        assert!(e.contains("checksum"), "{e}");
        let e = BandTable::from_json(&json.replace("\"kind\":\"band\"", "\"kind\":\"colour\""))
            .unwrap_err()
            .to_string();
        assert!(e.contains("expected a 'band' table"), "{e}");
        let e = multifilm::table::ColourTable::from_json(&json)
            .unwrap_err()
            .to_string();
        assert!(e.contains("holds a 'band' table"), "{e}");
        let edges = json.find("\"bin_edges_nm\":[\"").unwrap() + 17;
        let bad = format!("{}-{}", &json[..edges], &json[edges..]);
        let e = BandTable::from_json(&bad).unwrap_err().to_string();
        assert!(e.contains("bin_edges_nm"), "{e}");
        // Through a file, for the band and the colour table alike.
        let dir = std::env::temp_dir().join(format!("multifilm-band-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("band.json");
        table.save(&path).unwrap();
        assert_eq!(BandTable::load(&path).unwrap(), table);
        let colour = multifilm::table::ColourTable::build(
            &super::colour_tables::teapot_colour(),
            &multifilm::table::ColourTableSpec::reflectance(9),
        )
        .unwrap();
        let cpath = dir.join("colour.json");
        colour.save(&cpath).unwrap();
        assert_eq!(multifilm::table::ColourTable::load(&cpath).unwrap(), colour);
        let missing = BandTable::load(dir.join("missing.json")).unwrap_err();
        assert!(matches!(missing, Error::Io { .. }), "{missing}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
