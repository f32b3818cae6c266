//! Table lookups under arbitrary queries: every instruction-set copy bit for bit against the
//! portable one and the single lookup, and every value within the range of its cell's nodes.

use std::sync::OnceLock;

use multifilm::colour::{BandOptions, BandPlan, Bins, Illuminant, Observer, Sampling, StackColour};
use multifilm::kernel::Isa;
use multifilm::table::{
    AngleParam, Axis, BandTable, BandTableSpec, Channel, ColourTable, ColourTableSpec,
    SpectralTable, TableSpec, TableValue,
};
use multifilm::{Layer, Material, Stack};

/// The tables the lookup target queries (built once per process).
pub struct Tables {
    /// Uniform cos θ₀ axes, f32, channels R and T_s (the gather path).
    pub uniform32: SpectralTable<f32>,
    /// The same in f64.
    pub uniform64: SpectralTable<f64>,
    /// Error-controlled (dyadic axes), f32 (the gather path with index maps).
    pub dyadic32: SpectralTable<f32>,
    /// Error-controlled, f64.
    pub dyadic64: SpectralTable<f64>,
    /// θ₀ spacing, f32 (the general scalar path).
    pub theta32: SpectralTable<f32>,
    /// A colour table (the sRGB gathers).
    pub colour: ColourTable,
    /// A band table.
    pub band: BandTable,
}

/// A two-layer film on aluminium (the paper's Teapot, thinner so that small tables resolve it).
pub fn film() -> Stack {
    let d = |n: f64| Material::constant(n, 0.0).unwrap();
    Stack::with_ambient_index(
        1.0,
        vec![
            Layer::new(d(1.4), 300.0),
            Layer::new(Material::constant(0.05, 3.3).unwrap(), 5.0),
            Layer::new(d(1.4), 200.0),
        ],
        Material::constant(1.0, 6.9).unwrap(),
    )
    .unwrap()
}

/// The small tables of [`Tables`], built once.
pub fn tables() -> &'static Tables {
    static TABLES: OnceLock<Tables> = OnceLock::new();
    TABLES.get_or_init(|| {
        let stack = film();
        let channels = [
            Channel::R,
            Channel::new(
                multifilm::table::Quantity::Transmittance,
                multifilm::table::Polarization::S,
            ),
        ];
        let spec = TableSpec::reflectance()
            .with_channels(&channels)
            .with_wavelength_range_nm(400.0, 700.0)
            .with_uniform_nodes(9, 7);
        let adaptive = spec
            .clone()
            .with_wavelength_range_nm(500.0, 600.0)
            .with_angle_range_deg(0.0, 70.0)
            .with_uniform_nodes(3, 3)
            .with_tolerance(2e-2);
        let theta = spec.clone().with_angle_param(AngleParam::Theta);
        let colour = StackColour::new(
            &stack,
            Illuminant::d65(),
            Observer::Cie1931,
            Sampling::Points(16),
        )
        .unwrap();
        let plan = BandPlan::new(
            &stack,
            Bins::uniform(400.0, 700.0, 5).unwrap(),
            BandOptions::fixed(2),
        )
        .unwrap();
        Tables {
            uniform32: SpectralTable::build(&stack, &spec).unwrap(),
            uniform64: SpectralTable::build(&stack, &spec).unwrap(),
            dyadic32: SpectralTable::build(&stack, &adaptive).unwrap(),
            dyadic64: SpectralTable::build(&stack, &adaptive).unwrap(),
            theta32: SpectralTable::build(&stack, &theta).unwrap(),
            colour: ColourTable::build(&colour, &ColourTableSpec::reflectance(5)).unwrap(),
            band: BandTable::build(&plan, &BandTableSpec::new(Channel::R, 6)).unwrap(),
        }
    })
}

/// Whether the value checks run: `MULTIFILM_FUZZ_OFFSETS_ONLY=1` turns them off, leaving only the
/// gathers' own offset assertions (`cfg(fuzzing)` in src/table/gather.rs) — to show that those
/// alone catch a planted wrong offset (`docs/robustness.md`).
fn compare_values() -> bool {
    static COMPARE: OnceLock<bool> = OnceLock::new();
    *COMPARE.get_or_init(|| std::env::var_os("MULTIFILM_FUZZ_OFFSETS_ONLY").is_none())
}

/// cos θ₀ as every lookup clamps it: [0, 1], NaN to 0.
fn clamp_cos(c: f64) -> f64 {
    if c > 0.0 { c.min(1.0) } else { 0.0 }
}

/// A coordinate clamped to the axis as the lookups clamp it (NaN to the first node).
fn clamp_to(axis: &Axis, u: f64) -> f64 {
    let multifilm::table::AxisRange {
        first: lo,
        last: hi,
    } = axis.range();
    if u > lo { u.min(hi) } else { lo }
}

/// The cells of `axis` whose closed interval holds `u` (found by search over the nodes, not by
/// the table's own cell search); both neighbours of a node within rounding of `u`.
fn cells(axis: &Axis, u: f64) -> std::ops::RangeInclusive<usize> {
    let nodes = axis.nodes();
    let last = nodes.len() - 2;
    let i = nodes
        .partition_point(|&n| n <= u)
        .saturating_sub(1)
        .min(last);
    let tiny = 1e-9 * (nodes[last + 1] - nodes[0]);
    let lo = if i > 0 && u - nodes[i] <= tiny {
        i - 1
    } else {
        i
    };
    let hi = if i < last && nodes[i + 1] - u <= tiny {
        i + 1
    } else {
        i
    };
    lo..=hi
}

/// Checks `x` against [lo, hi] widened by one ulp of the larger end in precision `T`.
fn within<T: TableValue>(x: f64, lo: f64, hi: f64, what: &dyn std::fmt::Display) {
    let ulp = lo.abs().max(hi.abs())
        * if T::BYTES == 4 {
            f64::from(f32::EPSILON)
        } else {
            f64::EPSILON
        };
    assert!(
        x.is_finite() && x >= lo - ulp && x <= hi + ulp,
        "{what}: lookup {x:e} outside its nodes' range [{lo:e}, {hi:e}] (+-1 ulp)"
    );
}

/// Every check of one spectral table under the queries: the copies of `lookup_into` for every
/// instruction set this CPU has bit for bit against the single lookup, the spectrum lookup bit
/// for bit at the table's wavelength nodes, and each value within its cell's node range.
pub fn spectral<T: TableValue>(table: &SpectralTable<T>, cos: &[f64], wl: &[f64]) {
    let na = table.angle_axis().len();
    let nw = table.wavelength_axis().len();
    for (ci, &channel) in table.channels().iter().enumerate() {
        let plane = table.plane(channel).unwrap();
        let values = &table.values()[ci * na * nw..(ci + 1) * na * nw];
        let single: Vec<T> = cos
            .iter()
            .zip(wl)
            .map(|(&c, &w)| plane.lookup(c, w))
            .collect();
        let mut out = vec![T::default(); cos.len()];
        for isa in Isa::available() {
            plane.lookup_into_with(isa, cos, wl, &mut out).unwrap();
            if !compare_values() {
                continue;
            }
            for (i, (a, b)) in out.iter().zip(&single).enumerate() {
                assert!(
                    a.to_f64().to_bits() == b.to_f64().to_bits(),
                    "{} {isa:?}: lookup_into ({:e}, {:e}) = {:e}, lookup = {:e}",
                    channel.name(),
                    cos[i],
                    wl[i],
                    a.to_f64(),
                    b.to_f64()
                );
            }
        }
        // Hero sets: the queries' wavelengths at each query's angle, every size from 1 to 16 in
        // turn (the AVX2 kernel takes groups of 4), equal to the single lookups.
        if !cos.is_empty() {
            for (i, &c) in cos.iter().enumerate() {
                let k = 1 + i % 16.min(wl.len());
                let set: Vec<f64> = (0..k).map(|j| wl[(i + j) % wl.len()]).collect();
                let mut hero = vec![T::default(); k];
                plane.lookup_hero_into(c, &set, &mut hero);
                if compare_values() {
                    for (j, &w) in set.iter().enumerate() {
                        let want = plane.lookup(c, w);
                        assert!(
                            hero[j].to_f64().to_bits() == want.to_f64().to_bits(),
                            "{}: lookup_hero ({c:e}, {w:e}) = {:e}, lookup = {:e}",
                            channel.name(),
                            hero[j].to_f64(),
                            want.to_f64()
                        );
                    }
                }
            }
        }
        if !compare_values() {
            continue;
        }
        let mut spectrum = vec![T::default(); nw];
        for (i, (&c, &w)) in cos.iter().zip(wl).enumerate() {
            let u = clamp_to(
                table.angle_axis(),
                table.angle_param().from_cos(clamp_cos(c)),
            );
            let v = clamp_to(table.wavelength_axis(), w);
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for ia in cells(table.angle_axis(), u) {
                for iw in cells(table.wavelength_axis(), v) {
                    for k in [
                        ia * nw + iw,
                        ia * nw + iw + 1,
                        (ia + 1) * nw + iw,
                        (ia + 1) * nw + iw + 1,
                    ] {
                        lo = lo.min(values[k].to_f64());
                        hi = hi.max(values[k].to_f64());
                    }
                }
            }
            let what = format!(
                "{} ({c:e}, {w:e}) at (u, λ) = ({u:e}, {v:e})",
                channel.name()
            );
            within::<T>(single[i].to_f64(), lo, hi, &what);
            if i < 4 {
                plane.lookup_spectrum_into(c, &mut spectrum);
                for (j, &node) in table.wavelength_axis().nodes().iter().enumerate() {
                    let want = plane.lookup(c, node);
                    // Bit for bit (tests/robustness.rs `lookup_at_a_node_is_the_stored_value`).
                    let (x, y) = (spectrum[j].to_f64(), want.to_f64());
                    assert!(
                        x == y,
                        "{}: spectrum at cos {c:e}, node {node}: {:e} vs lookup {:e}",
                        channel.name(),
                        spectrum[j].to_f64(),
                        want.to_f64()
                    );
                }
            }
        }
    }
}

/// A colour table: the sRGB gathers of every instruction set bit for bit against the single
/// lookup, and every component of XYZ and sRGB within the range of its two nodes.
pub fn colour(table: &ColourTable, cos: &[f64]) {
    let single: Vec<[f32; 3]> = cos
        .iter()
        .map(|&c| table.lookup_linear_srgb(c).to_array())
        .collect();
    let mut rgb = vec![multifilm::table::LinearSrgb32::default(); cos.len()];
    for isa in Isa::available() {
        table
            .lookup_linear_srgb_into_with(isa, cos, &mut rgb)
            .unwrap();
        let out: Vec<[f32; 3]> = rgb.iter().map(|c| c.to_array()).collect();
        if !compare_values() {
            return;
        }
        for (i, (a, b)) in out.iter().zip(&single).enumerate() {
            let same = a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
            assert!(
                same,
                "colour {isa:?}: srgb_into({:e}) = {a:?}, lookup = {b:?}",
                cos[i]
            );
        }
    }
    let values = table.values();
    for (i, &c) in cos.iter().enumerate() {
        let sample = table.lookup(c);
        assert_eq!(
            sample.linear_srgb.to_array(),
            single[i],
            "colour lookup vs lookup_linear_srgb at {c:e}"
        );
        assert_eq!(
            sample.xyz,
            table.lookup_xyz(c),
            "colour lookup vs lookup_xyz at {c:e}"
        );
        let u = clamp_to(table.axis(), clamp_cos(c));
        let got = [sample.xyz.to_array(), sample.linear_srgb.to_array()].concat();
        for (k, &x) in got.iter().enumerate() {
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for cell in cells(table.axis(), u) {
                for node in [cell, cell + 1] {
                    lo = lo.min(f64::from(values[6 * node + k]));
                    hi = hi.max(f64::from(values[6 * node + k]));
                }
            }
            within::<f32>(
                f64::from(x),
                lo,
                hi,
                &format!("colour component {k} at {c:e}"),
            );
        }
    }
}

/// A band table: every bin within the range of its two nodes.
pub fn band(table: &BandTable, cos: &[f64]) {
    let bins = table.bins();
    let values = table.values();
    let mut out = vec![0f32; bins];
    for &c in cos {
        table.lookup_into(c, &mut out);
        let u = clamp_to(table.axis(), clamp_cos(c));
        for (b, &x) in out.iter().enumerate() {
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for cell in cells(table.axis(), u) {
                for node in [cell, cell + 1] {
                    lo = lo.min(f64::from(values[node * bins + b]));
                    hi = hi.max(f64::from(values[node * bins + b]));
                }
            }
            within::<f32>(f64::from(x), lo, hi, &format!("band bin {b} at {c:e}"));
        }
    }
}

/// Queries for a table some loader accepted: the ends, NaN, ±∞, out of range, the middle.
const PROBE_COS: [f64; 9] = [
    f64::NAN,
    -1.0,
    0.0,
    1e-300,
    0.3,
    0.5,
    0.999,
    1.0,
    f64::INFINITY,
];
const PROBE_NM: [f64; 9] = [
    f64::NAN,
    0.0,
    380.0,
    450.0,
    550.0,
    700.0,
    1e9,
    f64::NEG_INFINITY,
    5e-324,
];

/// Every loader on `text`; each table that loads is queried (as [`spectral`], [`colour`],
/// [`band`]) and saved again, which must give the same text back (save → load is bit-exact, so
/// load → save must be too for a file the loader accepts... except that a loader may accept
/// spellings the writer never produces, so only the reloaded table is compared).
pub fn load_all(text: &str) {
    if let Ok(t) = SpectralTable::<f32>::from_json(text) {
        spectral(&t, &PROBE_COS, &PROBE_NM);
        assert_eq!(SpectralTable::<f32>::from_json(&t.to_json()).unwrap(), t);
    }
    if let Ok(t) = SpectralTable::<f64>::from_json(text) {
        spectral(&t, &PROBE_COS, &PROBE_NM);
        assert_eq!(SpectralTable::<f64>::from_json(&t.to_json()).unwrap(), t);
    }
    if let Ok(t) = ColourTable::from_json(text) {
        colour(&t, &PROBE_COS);
        assert_eq!(ColourTable::from_json(&t.to_json()).unwrap(), t);
    }
    if let Ok(t) = BandTable::from_json(text) {
        band(&t, &PROBE_COS);
        assert_eq!(BandTable::from_json(&t.to_json()).unwrap(), t);
    }
}
