//! Shared pieces of the multifilm fuzz targets: number generators that mix hostile and physical
//! values, and the invariant checks every target applies to what it computes.
//!
//! A check failure is a `panic!` naming the invariant and the values, so libFuzzer records the
//! input as a crash (`docs/robustness.md`).

pub mod bsdf;
pub mod invariants;
pub mod tables;

use arbitrary::{Result, Unstructured};

/// Values that break careless numerical code.
pub const SPECIAL: [f64; 20] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    1.0,
    -1.0,
    f64::MIN_POSITIVE,
    5e-324,
    -5e-324,
    f64::MAX,
    f64::MIN,
    f64::EPSILON,
    1.0 - f64::EPSILON / 2.0,
    1.0 + f64::EPSILON,
    1e-300,
    1e300,
    0.5,
    2.0,
    1e-8,
];

/// A number from the fuzzer's bytes: a raw bit pattern, a [`SPECIAL`] value, or (most often) a
/// value in `[lo, hi]` (with a rare sign flip or scaling out of it).
pub fn num(u: &mut Unstructured<'_>, lo: f64, hi: f64) -> Result<f64> {
    Ok(match u.int_in_range(0u8..=15)? {
        0 => f64::from_bits(u.arbitrary()?),
        1 => SPECIAL[u.choose_index(SPECIAL.len())?],
        2 => -unit(u)? * hi,
        3 => lo + (hi - lo) * unit(u)? * 1e3,
        _ => lo + (hi - lo) * unit(u)?,
    })
}

/// A number that is finite (for inputs whose non-finite values are a known, tested error).
pub fn finite(u: &mut Unstructured<'_>, lo: f64, hi: f64) -> Result<f64> {
    let x = num(u, lo, hi)?;
    Ok(if x.is_finite() { x } else { lo })
}

/// A uniform number in [0, 1] from 32 bits (0 and 1 included).
pub fn unit(u: &mut Unstructured<'_>) -> Result<f64> {
    let k: u32 = u.arbitrary()?;
    Ok(f64::from(k) / f64::from(u32::MAX))
}

/// A cosine: mostly in [0, 1] (with the ends and near-grazing values), sometimes anything.
pub fn cosine(u: &mut Unstructured<'_>) -> Result<f64> {
    Ok(match u.int_in_range(0u8..=9)? {
        0 => num(u, 0.0, 1.0)?,
        1 => 1.0,
        2 => 0.0,
        3 => 10f64.powf(-300.0 * unit(u)?),
        4 => 1.0 - 10f64.powf(-17.0 * unit(u)?),
        _ => unit(u)?,
    })
}

/// A folder with the CSV files the JSON targets may name (`a.csv` valid, `b.csv` not), created
/// once per process.
pub fn csv_dir() -> &'static std::path::Path {
    static DIR: std::sync::OnceLock<std::path::PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("multifilm-fuzz-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("a.csv"),
            "wavelength_nm,n,k\n300,1.5,0\n900,1.4,0.01\n",
        )
        .unwrap();
        std::fs::write(dir.join("b.csv"), "wavelength_nm,n,k\n300,1.5\nx,y,z\n").unwrap();
        dir
    })
}

/// The CSV files a stack text may name: `a.csv` and `b.csv` in [`csv_dir`] only. A stack text
/// naming any other file is skipped (the fuzzer must not read the machine's files, or block on
/// `/dev/stdin`); `json::read_limited` bounds what such a read could cost, and tests/limits.rs
/// replays `/dev/zero`.
pub fn only_known_csv(value: &serde_json::Value) -> bool {
    match value {
        serde_json::Value::Object(map) => map.iter().all(|(k, v)| {
            (k != "csv" || matches!(v.as_str(), Some("a.csv" | "b.csv") | None))
                && only_known_csv(v)
        }),
        serde_json::Value::Array(items) => items.iter().all(only_known_csv),
        _ => true,
    }
}

/// True with probability `num`/`den`, and false once the input is used up (`Unstructured::ratio`
/// is true then, which would send every short input down the rare, expensive branches).
pub fn chance(u: &mut Unstructured<'_>, num: u32, den: u32) -> Result<bool> {
    Ok(u.int_in_range(1..=den)? > den - num)
}
