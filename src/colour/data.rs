//! The embedded CIE tables (copies of `data/cie/`, see `data/cie/README.md`), parsed once.
//!
//! Every table is brought onto the crate's colour grid, 1 nm from 360 to 830 nm (471 nodes).
//! The 1 nm tables (observers, D65, A) are taken as they are; the 5 nm fluorescent tables
//! (F1–F12, FL3.x, 380–780 nm) are interpolated linearly onto 1 nm and are zero outside their
//! published range. Nothing is read from the file system at run time.

use crate::once::Once;
use crate::prelude::*;

use super::{CIE_MIN_NM, CIE_NODES};

const CIE1931: &str = include_str!("../../data/cie/cie1931_2deg_1nm.csv");
const CIE1964: &str = include_str!("../../data/cie/cie1964_10deg_1nm.csv");
const D65: &str = include_str!("../../data/cie/illuminant_D65_1nm.csv");
const A: &str = include_str!("../../data/cie/illuminant_A_1nm.csv");
const FL3: &str = include_str!("../../data/cie/illuminants_FL3_series_5nm.csv");
const SRGB: &str = include_str!("../../data/cie/srgb.toml");
const F_SERIES: [&str; 12] = [
    include_str!("../../data/cie/illuminant_F1_5nm.csv"),
    include_str!("../../data/cie/illuminant_F2_5nm.csv"),
    include_str!("../../data/cie/illuminant_F3_5nm.csv"),
    include_str!("../../data/cie/illuminant_F4_5nm.csv"),
    include_str!("../../data/cie/illuminant_F5_5nm.csv"),
    include_str!("../../data/cie/illuminant_F6_5nm.csv"),
    include_str!("../../data/cie/illuminant_F7_5nm.csv"),
    include_str!("../../data/cie/illuminant_F8_5nm.csv"),
    include_str!("../../data/cie/illuminant_F9_5nm.csv"),
    include_str!("../../data/cie/illuminant_F10_5nm.csv"),
    include_str!("../../data/cie/illuminant_F11_5nm.csv"),
    include_str!("../../data/cie/illuminant_F12_5nm.csv"),
];

/// One illuminant on the 1 nm grid.
#[derive(Debug)]
pub(crate) struct IlluminantData {
    pub name: String,
    /// Relative spectral power at 360, 361, …, 830 nm.
    pub spd: Vec<f64>,
    /// The range of the published table within 360–830 nm.
    pub data_range_nm: (f64, f64),
}

/// Parses a CSV with one header line; returns the header fields and the numeric rows.
fn parse_csv(text: &str) -> (Vec<&str>, Vec<Vec<f64>>) {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header = lines
        .next()
        .expect("embedded CIE table has a header")
        .split(',')
        .map(str::trim)
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|v| {
                    v.trim()
                        .parse::<f64>()
                        .expect("embedded CIE table holds numbers")
                })
                .collect()
        })
        .collect();
    (header, rows)
}

/// Column `col` of a table whose first column is the wavelength, brought onto the 1 nm grid by
/// linear interpolation, zero outside the table's range.
fn onto_grid(rows: &[Vec<f64>], col: usize) -> (Vec<f64>, (f64, f64)) {
    let first = rows[0][0];
    let last = rows[rows.len() - 1][0];
    let spd = (0..CIE_NODES)
        .map(|i| {
            let w = CIE_MIN_NM + i as f64;
            if w < first || w > last {
                return 0.0;
            }
            let j = rows.partition_point(|r| r[0] <= w);
            if j == 0 {
                return rows[0][col];
            }
            if j == rows.len() {
                return rows[j - 1][col];
            }
            let (w0, w1) = (rows[j - 1][0], rows[j][0]);
            let t = (w - w0) / (w1 - w0);
            rows[j - 1][col] + t * (rows[j][col] - rows[j - 1][col])
        })
        .collect();
    (
        spd,
        (
            first.max(CIE_MIN_NM),
            last.min(CIE_MIN_NM + (CIE_NODES - 1) as f64),
        ),
    )
}

fn cmf_rows(text: &str) -> Vec<[f64; 3]> {
    let (_, rows) = parse_csv(text);
    let (x, _) = onto_grid(&rows, 1);
    let (y, _) = onto_grid(&rows, 2);
    let (z, _) = onto_grid(&rows, 3);
    (0..CIE_NODES).map(|i| [x[i], y[i], z[i]]).collect()
}

/// x̄, ȳ, z̄ of the CIE 1931 2° observer at 360…830 nm.
pub(crate) fn cie1931() -> &'static [[f64; 3]] {
    static T: Once<Vec<[f64; 3]>> = Once::new();
    T.get_or_init(|| cmf_rows(CIE1931))
}

/// x̄₁₀, ȳ₁₀, z̄₁₀ of the CIE 1964 10° observer at 360…830 nm.
pub(crate) fn cie1964() -> &'static [[f64; 3]] {
    static T: Once<Vec<[f64; 3]>> = Once::new();
    T.get_or_init(|| cmf_rows(CIE1964))
}

/// Every embedded illuminant, in the order D65, A, F1…F12, FL3.1…FL3.15.
pub(crate) fn illuminants() -> &'static [IlluminantData] {
    static T: Once<Vec<IlluminantData>> = Once::new();
    T.get_or_init(|| {
        let mut out = Vec::new();
        for (name, text) in [("D65", D65), ("A", A)] {
            let (_, rows) = parse_csv(text);
            let (spd, data_range_nm) = onto_grid(&rows, 1);
            out.push(IlluminantData {
                name: name.to_string(),
                spd,
                data_range_nm,
            });
        }
        for (i, text) in F_SERIES.iter().enumerate() {
            let (_, rows) = parse_csv(text);
            let (spd, data_range_nm) = onto_grid(&rows, 1);
            out.push(IlluminantData {
                name: format!("F{}", i + 1),
                spd,
                data_range_nm,
            });
        }
        let (header, rows) = parse_csv(FL3);
        for (col, h) in header.iter().enumerate().skip(1) {
            let (spd, data_range_nm) = onto_grid(&rows, col);
            out.push(IlluminantData {
                name: h.replace('_', "."),
                spd,
                data_range_nm,
            });
        }
        out
    })
}

/// A 3×3 matrix `name = [[..], [..], [..]]` from the embedded `srgb.toml`.
fn toml_matrix(name: &str) -> [[f64; 3]; 3] {
    let start = SRGB
        .lines()
        .position(|l| l.trim_start().starts_with(name) && l.contains('='))
        .expect("srgb.toml holds the matrix");
    let mut m = [[0.0; 3]; 3];
    let rows: Vec<&str> = SRGB.lines().skip(start + 1).take(3).collect();
    for (i, row) in rows.iter().enumerate() {
        let inner = row
            .trim()
            .trim_end_matches(',')
            .trim_start_matches('[')
            .trim_end_matches(']');
        for (j, v) in inner.split(',').enumerate() {
            m[i][j] = v
                .trim()
                .parse()
                .expect("srgb.toml matrix entries are numbers");
        }
    }
    m
}

/// The XYZ → linear sRGB matrix as printed in IEC 61966-2-1 (4 decimals).
pub(crate) fn xyz_to_srgb_iec() -> &'static [[f64; 3]; 3] {
    static M: Once<[[f64; 3]; 3]> = Once::new();
    M.get_or_init(|| toml_matrix("xyz_to_linear_srgb_iec"))
}

/// The linear sRGB → XYZ matrix as printed in IEC 61966-2-1 (4 decimals).
pub(crate) fn srgb_to_xyz_iec() -> &'static [[f64; 3]; 3] {
    static M: Once<[[f64; 3]; 3]> = Once::new();
    M.get_or_init(|| toml_matrix("linear_srgb_to_xyz_iec"))
}
