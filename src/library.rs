//! The built-in library of named materials, and parsing of user n,k tables.
//!
//! The library holds every measured n, k table of `data/nk/` and every dispersion formula of
//! `data/dispersion/dielectrics.toml`, embedded in the binary (no file or network access at run
//! time). Tables are parsed once, on first use; formulas are generated constant data
//! (`tools/gen_formulas.py`).
//!
//! # Names
//! Lookup with [`from_name`] is case-insensitive:
//! - every table by its file stem, e.g. `Ag_JohnsonChristy1972`, `Si_Green2008`;
//! - every formula by its TOML name, e.g. `SiO2_fused_Malitson1965`, `N-BK7_SCHOTT`;
//! - `N-BK7_SCHOTT_k` (a k-only table) gives the same material as `N-BK7_SCHOTT`: the SCHOTT
//!   formula for n combined with that k table;
//! - the short names `Ag`, `Au`, `Al`, `Cu`, `Si`, `SiO2`, `MgF2`, `TiO2`, `Al2O3`, `Si3N4`,
//!   `ZnS`, `H2O`, `BK7` (and `N-BK7`) resolve to the defaults listed by [`entries`], each with the
//!   reason it was chosen (every default covers the visible range 360–830 nm);
//! - English names (`silver`, `gold`, `copper`, `aluminium`/`aluminum`, `silicon`, `silica`,
//!   `fused silica`, `magnesium fluoride`, `titania`, `sapphire`, `silicon nitride`, `zinc sulfide`,
//!   `water`) resolve to the same defaults;
//! - `air` and `vacuum` are n = 1 exactly.
//!
//! A library material carries the name of its dataset (`Ag` gives a material named
//! `Ag_McPeak2015`), so range errors say which data were used.
//!
//! # Interpolation and range
//! Tables interpolate n and k linearly and separately in λ between their original sample points;
//! formulas hold over their published range. Outside it, [`Material::index_at`] and
//! [`crate::Stack::sample`] fail with [`Error::WavelengthOutOfRange`] naming the material, the
//! range and the wavelength, unless the user asks for [`Material::with_clamping`].
//!
//! # Example
//! ```
//! use multifilm::library;
//! let ag = library::from_name("ag")?; // case-insensitive short name
//! assert_eq!(ag.name(), "Ag_McPeak2015");
//! let n = ag.index_at(550.0)?;
//! assert!(n.re < 0.1 && n.im > 3.5);
//! assert!(ag.index_at(250.0).is_err()); // McPeak starts at 300 nm
//! let err = library::from_name("Agg").unwrap_err().to_string();
//! assert!(err.contains("did you mean Ag"));
//! # Ok::<(), multifilm::Error>(())
//! ```

use crate::once::Once;
use crate::prelude::*;
use alloc::borrow::Cow;
use core::fmt;

use crate::error::{Error, NameKind, Result};
use crate::material::{Formula, Material, NkTable};

#[rustfmt::skip]
mod formulas;
mod tables;

use formulas::FORMULAS;
use tables::{TABLE_COUNT, TABLES};

/// One embedded n, k table (see `tables.rs`).
pub(crate) struct TableData {
    /// The file stem, which is the library name.
    stem: &'static str,
    /// The CSV text, header `wavelength_nm,n,k` (or `wavelength_nm,k` for a k-only table).
    csv: &'static str,
    /// What is tabulated.
    quantity: &'static str,
    /// The original publication.
    source: &'static str,
    /// Where the numbers were taken from.
    obtained: &'static str,
    /// The data licence.
    licence: &'static str,
}

/// The refractiveindex.info formula types used in `dielectrics.toml` (λ in µm).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum FormulaKind {
    /// n² − 1 = C₀ + Σ Bᵢ λ²/(λ² − Cᵢ²), coefficients `[C₀, B₁, C₁, B₂, C₂, …]`.
    Ri1,
    /// n² − 1 = C₀ + Σ Bᵢ λ²/(λ² − Cᵢ), coefficients `[C₀, B₁, C₁, B₂, C₂, …]`.
    Ri2,
    /// n² = c₁ + c₂λ^c₃/(λ² − c₄^c₅) + c₆λ^c₇/(λ² − c₈^c₉) + c₁₀λ^c₁₁ + …
    Ri4,
}

/// One generated formula entry (see `formulas.rs`).
pub(crate) struct FormulaData {
    /// The TOML name, which is the library name.
    name: &'static str,
    /// A one-line description.
    label: &'static str,
    /// The formula type.
    kind: FormulaKind,
    /// The coefficients in refractiveindex.info order.
    coefficients: &'static [f64],
    /// The valid range in nm.
    valid_nm: (f64, f64),
    /// The original publication(s).
    source: &'static str,
    /// The refractiveindex.info page.
    database_page: &'static str,
    /// The formula with its numbers filled in.
    explicit: &'static str,
    /// The stem of a k table to combine with the formula's n.
    k_table: Option<&'static str>,
}

/// A short name and the dataset it resolves to, with the reason for the choice.
struct Default {
    name: &'static str,
    target: &'static str,
    reason: &'static str,
}

/// The short names (chemical, then English). Every default covers 360–830 nm (checked by the
/// tests).
const DEFAULTS: [Default; 28] = [
    Default {
        name: "Ag",
        target: "Ag_McPeak2015",
        reason: "10 nm sampling (48 points in 360-830 nm) against Johnson & Christy's 16 points 14-65 nm apart (even steps in photon energy), so linear interpolation follows the spectrum; a modern low-loss evaporated film",
    },
    Default {
        name: "Au",
        target: "Au_McPeak2015",
        reason: "10 nm sampling resolves the steep interband edge near 500 nm, where Johnson & Christy have points 25-28 nm apart",
    },
    Default {
        name: "Cu",
        target: "Cu_McPeak2015",
        reason: "10 nm sampling resolves the interband edge near 580 nm, where Johnson & Christy have points 33-35 nm apart",
    },
    Default {
        name: "Al",
        target: "Al_McPeak2015",
        reason: "5 nm sampling (95 points in 360-830 nm); Rakic 1995 has 13 points there, 20-56 nm apart (516.6 then 563.6 nm)",
    },
    Default {
        name: "Si",
        target: "Si_Green2008",
        reason: "covers 250-1450 nm at 10 nm steps; Aspnes & Studna 1983 stops at 826.6 nm, short of 830 nm",
    },
    Default {
        name: "SiO2",
        target: "SiO2_fused_Malitson1965",
        reason: "the only SiO2 entry: fused (amorphous) silica, as deposited or thermally grown oxide films are; 210-6700 nm",
    },
    Default {
        name: "MgF2",
        target: "MgF2_o_Dodge1984",
        reason: "the ordinary ray, which the database recommends for evaporated MgF2 coatings (polycrystalline films); the crystal's birefringence is only 0.012",
    },
    Default {
        name: "TiO2",
        target: "TiO2_Siefke2016",
        reason: "a deposited TiO2 film (ALD), like a coating layer, covering 120 nm-125 um with the UV absorption; the rutile crystal formulas (Devore) start at 430 nm and are birefringent",
    },
    Default {
        name: "Al2O3",
        target: "Al2O3_o_MalitsonDodge1972",
        reason: "sapphire, ordinary ray (what c-cut sapphire shows at normal incidence; the extraordinary index differs by 0.008); 200-5000 nm",
    },
    Default {
        name: "Si3N4",
        target: "Si3N4_Luke2015",
        reason: "an LPCVD film (340 nm on SiO2) measured over 310-5504 nm; the Philipp 1973 fit ends at 1240 nm",
    },
    Default {
        name: "ZnS",
        target: "ZnS_OzakiAdachi1993",
        reason: "the only ZnS data covering 360-830 nm (221-1033 nm, with the UV absorption edge); the Debenham and Amotchkina formulas start at 405 and 400 nm. Caveat: the fit's k of 0.03-0.07 in 400-830 nm is a model tail (real ZnS is nearly transparent there), so layers thicker than ~50 nm absorb too much: use ZnS_Amotchkina2020 (an evaporated film, k = 0) when 400-830 nm is enough",
    },
    Default {
        name: "H2O",
        target: "H2O_DaimonMasumura2007_20C",
        reason: "n to 1e-5 at any wavelength in 182-1129 nm, where Hale & Querry give 3 decimals every 25 nm; water's k < 2e-7 in 360-830 nm absorbs under 1e-5 of the light in a 1 um film, so k = 0 costs nothing for films (use H2O_HaleQuerry1973 for thick water or the UV/IR)",
    },
    Default {
        name: "BK7",
        target: "N-BK7_SCHOTT",
        reason: "the SCHOTT catalogue formula for n (300-2500 nm, index relative to air) with the catalogue's k table",
    },
    Default {
        name: "N-BK7",
        target: "N-BK7_SCHOTT",
        reason: "the catalogue name of BK7: the same material",
    },
    Default {
        name: "silver",
        target: "Ag_McPeak2015",
        reason: "the English name of Ag: the same dataset",
    },
    Default {
        name: "gold",
        target: "Au_McPeak2015",
        reason: "the English name of Au: the same dataset",
    },
    Default {
        name: "copper",
        target: "Cu_McPeak2015",
        reason: "the English name of Cu: the same dataset",
    },
    Default {
        name: "aluminium",
        target: "Al_McPeak2015",
        reason: "the English name of Al: the same dataset",
    },
    Default {
        name: "aluminum",
        target: "Al_McPeak2015",
        reason: "the English name of Al: the same dataset",
    },
    Default {
        name: "silicon",
        target: "Si_Green2008",
        reason: "the English name of Si: the same dataset",
    },
    Default {
        name: "silica",
        target: "SiO2_fused_Malitson1965",
        reason: "the English name of SiO2: the same dataset",
    },
    Default {
        name: "fused silica",
        target: "SiO2_fused_Malitson1965",
        reason: "the English name of SiO2: the same dataset",
    },
    Default {
        name: "magnesium fluoride",
        target: "MgF2_o_Dodge1984",
        reason: "the English name of MgF2: the same dataset",
    },
    Default {
        name: "titania",
        target: "TiO2_Siefke2016",
        reason: "the English name of TiO2: the same dataset",
    },
    Default {
        name: "sapphire",
        target: "Al2O3_o_MalitsonDodge1972",
        reason: "the English name of Al2O3: the same dataset",
    },
    Default {
        name: "silicon nitride",
        target: "Si3N4_Luke2015",
        reason: "the English name of Si3N4: the same dataset",
    },
    Default {
        name: "zinc sulfide",
        target: "ZnS_OzakiAdachi1993",
        reason: "the English name of ZnS: the same dataset",
    },
    Default {
        name: "water",
        target: "H2O_DaimonMasumura2007_20C",
        reason: "the English name of H2O: the same dataset",
    },
];

/// The names of n = 1 exactly.
const UNIT_INDEX_NAMES: [&str; 2] = ["air", "vacuum"];

/// A library material by name (case-insensitive): a table's file stem, a formula's TOML name,
/// a short name (see the [module docs](self)), `air` or `vacuum`.
///
/// # Errors
/// [`Error::UnknownName`] (kind [`NameKind::Material`]) with up to four of the closest names.
pub fn from_name(name: &str) -> Result<Material> {
    let wanted = name.trim();
    if let Some(unit) = UNIT_INDEX_NAMES
        .iter()
        .find(|u| u.eq_ignore_ascii_case(wanted))
    {
        return Ok(Material::constant(1.0, 0.0)?.with_name(*unit));
    }
    let resolved = DEFAULTS
        .iter()
        .find(|d| d.name.eq_ignore_ascii_case(wanted))
        .map_or(wanted, |d| d.target);
    if let Some(i) = TABLES
        .iter()
        .position(|t| t.stem.eq_ignore_ascii_case(resolved))
    {
        if let Some(formula) = FORMULAS
            .iter()
            .find(|f| f.k_table.is_some_and(|k| k.eq_ignore_ascii_case(resolved)))
        {
            // A k-only table: the material is its formula's n with this k.
            return formula_material(formula);
        }
        return Ok(Material::from_table(TABLES[i].stem, table(i)?));
    }
    if let Some(formula) = FORMULAS
        .iter()
        .find(|f| f.name.eq_ignore_ascii_case(resolved))
    {
        return formula_material(formula);
    }
    Err(Error::unknown_name(NameKind::Material, name, all_names()))
}

/// The parsed table number `i`, parsed on first use and then shared (the returned table borrows
/// the cached columns, no copy).
fn table(i: usize) -> Result<NkTable> {
    static CACHE: [Once<Result<NkTable>>; TABLE_COUNT] = [const { Once::new() }; TABLE_COUNT];
    let data = &TABLES[i];
    let cached: &'static Result<NkTable> = CACHE[i].get_or_init(|| {
        if is_k_only(data.csv) {
            parse_k_csv(data.stem, data.csv)
        } else {
            parse_nk_csv(data.stem, data.csv)
        }
    });
    match cached {
        Ok(t) => NkTable::from_columns(
            data.stem,
            Cow::Borrowed(t.wavelengths_nm()),
            Cow::Borrowed(t.n()),
            Cow::Borrowed(t.k()),
        ),
        Err(e) => Err(e.clone()),
    }
}

/// Whether an embedded CSV is a k-only table (header `wavelength_nm,k`).
fn is_k_only(csv: &str) -> bool {
    csv.lines()
        .next()
        .is_some_and(|h| h.trim().replace(' ', "") == "wavelength_nm,k")
}

/// The material of a generated formula entry, with its k table if it names one.
fn formula_material(data: &FormulaData) -> Result<Material> {
    let c = data.coefficients;
    let bad_count = || Error::InvalidParameter {
        what: data.name.to_string(),
        reason: format!(
            "a Sellmeier-type formula needs 1 + 2m coefficients, found {}",
            c.len()
        ),
    };
    let formula = match data.kind {
        FormulaKind::Ri1 | FormulaKind::Ri2 => {
            let (first, pairs) = c.split_first().ok_or_else(bad_count)?;
            if pairs.len() % 2 != 0 {
                return Err(bad_count());
            }
            let squared = data.kind == FormulaKind::Ri1;
            Formula::Sellmeier {
                a: *first,
                terms: pairs
                    .chunks_exact(2)
                    .map(|p| (p[0], if squared { p[1] * p[1] } else { p[1] }))
                    .collect(),
            }
        }
        FormulaKind::Ri4 => Formula::RefractiveIndexInfo4 {
            coefficients: c.to_vec(),
        },
    };
    let k_table = match data.k_table {
        Some(stem) => {
            let i = TABLES.iter().position(|t| t.stem == stem).ok_or_else(|| {
                Error::InvalidParameter {
                    what: data.name.to_string(),
                    reason: format!("names the k table '{stem}', which is not embedded"),
                }
            })?;
            Some(table(i)?)
        }
        None => None,
    };
    Material::from_formula(data.name, formula, Some(data.valid_nm), k_table)
}

/// Every name [`from_name`] accepts, in the order of [`entries`].
fn all_names() -> impl Iterator<Item = &'static str> {
    DEFAULTS
        .iter()
        .map(|d| d.name)
        .chain(UNIT_INDEX_NAMES)
        .chain(TABLES.iter().map(|t| t.stem))
        .chain(FORMULAS.iter().map(|f| f.name))
}

/// What kind of library name an [`Entry`] is.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum EntryKind {
    /// A measured n, k table, linearly interpolated.
    Table {
        /// The number of sample points.
        points: usize,
    },
    /// A k-only table, used with the formula `formula` for n (asking for the table's name gives
    /// that combined material).
    KTable {
        /// The number of sample points.
        points: usize,
        /// The formula entry that supplies n.
        formula: &'static str,
    },
    /// A dispersion formula for n (k = 0 unless `k_table` is named).
    Formula {
        /// The refractiveindex.info formula type: `ri1`, `ri2` or `ri4`.
        formula_type: &'static str,
        /// The formula with its coefficients filled in (λ as `L`, in µm).
        explicit: &'static str,
        /// The k table combined with it, if any.
        k_table: Option<&'static str>,
    },
    /// A short name for a default dataset.
    Default {
        /// The dataset it resolves to.
        target: &'static str,
        /// Why this dataset is the default.
        reason: &'static str,
    },
    /// A constant index (`air`, `vacuum`).
    Constant {
        /// The refractive index.
        n: f64,
    },
}

/// One name of the library, for listings such as `eval --list-materials`.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Entry {
    /// The name [`from_name`] accepts (case-insensitive).
    pub name: &'static str,
    /// What the name is.
    pub kind: EntryKind,
    /// What the data describe (material, quantity, sample).
    pub description: &'static str,
    /// The original publication(s).
    pub source: &'static str,
    /// Where the numbers were taken from.
    pub obtained: &'static str,
    /// The data licence.
    pub licence: &'static str,
    /// The valid wavelength range in nm; `None` for a constant.
    pub range_nm: Option<(f64, f64)>,
}

/// Every name of the library: the short names first, then `air`/`vacuum`, every table by file
/// stem and every formula by its TOML name, each with its source, licence and range.
pub fn entries() -> &'static [Entry] {
    static ENTRIES: Once<Vec<Entry>> = Once::new();
    ENTRIES.get_or_init(build_entries)
}

fn build_entries() -> Vec<Entry> {
    let mut datasets: Vec<Entry> = Vec::new();
    for (i, t) in TABLES.iter().enumerate() {
        let parsed = table(i).ok();
        let points = parsed.as_ref().map_or(0, |p| p.wavelengths_nm().len());
        let kind = match FORMULAS.iter().find(|f| f.k_table == Some(t.stem)) {
            Some(f) => EntryKind::KTable {
                points,
                formula: f.name,
            },
            None => EntryKind::Table { points },
        };
        datasets.push(Entry {
            name: t.stem,
            kind,
            description: t.quantity,
            source: t.source,
            obtained: t.obtained,
            licence: t.licence,
            range_nm: parsed.map(|p| p.range_nm()),
        });
    }
    for f in &FORMULAS {
        let range_nm = from_name(f.name).ok().and_then(|m| m.range_nm());
        datasets.push(Entry {
            name: f.name,
            kind: EntryKind::Formula {
                formula_type: match f.kind {
                    FormulaKind::Ri1 => "ri1",
                    FormulaKind::Ri2 => "ri2",
                    FormulaKind::Ri4 => "ri4",
                },
                explicit: f.explicit,
                k_table: f.k_table,
            },
            description: f.label,
            source: f.source,
            obtained: f.database_page,
            licence: "CC0 1.0 (refractiveindex.info database)",
            range_nm: range_nm.or(Some(f.valid_nm)),
        });
    }
    let mut out: Vec<Entry> = DEFAULTS
        .iter()
        .filter_map(|d| {
            let target = datasets.iter().find(|e| e.name == d.target)?;
            Some(Entry {
                name: d.name,
                kind: EntryKind::Default {
                    target: d.target,
                    reason: d.reason,
                },
                ..target.clone()
            })
        })
        .collect();
    out.extend(UNIT_INDEX_NAMES.iter().map(|&name| Entry {
        name,
        kind: EntryKind::Constant { n: 1.0 },
        description: "n = 1 exactly (the real index of air, 1.0003, is neglected; the glass formulas are relative to air)",
        source: "",
        obtained: "",
        licence: "",
        range_nm: None,
    }));
    out.extend(datasets);
    out
}

impl fmt::Display for Entry {
    /// One line: name, range, kind, description, source and licence.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:<28} ", self.name)?;
        match self.range_nm {
            Some((lo, hi)) => write!(f, "{:>22}", format!("{lo}-{hi} nm"))?,
            None => write!(f, "{:>22}", "any wavelength")?,
        }
        match &self.kind {
            EntryKind::Table { points } => write!(f, "  table, {points} points: ")?,
            EntryKind::KTable { points, formula } => {
                write!(f, "  k table, {points} points, with {formula}: ")?;
            }
            EntryKind::Formula {
                formula_type,
                k_table,
                ..
            } => {
                write!(f, "  formula {formula_type}")?;
                if let Some(k) = k_table {
                    write!(f, " + k from {k}")?;
                }
                write!(f, ": ")?;
            }
            EntryKind::Default { target, .. } => write!(f, "  = {target}: ")?,
            EntryKind::Constant { .. } => write!(f, "  constant: ")?,
        }
        write!(f, "{}", self.description)?;
        if !self.source.is_empty() {
            write!(f, "; {}", self.source)?;
        }
        if !self.licence.is_empty() {
            write!(f, " [{}]", self.licence)?;
        }
        Ok(())
    }
}

/// Parses a CSV n,k table with the header `wavelength_nm,n,k`.
///
/// Blank lines and lines starting with `#` are skipped; the table is validated like every table
/// (at least two rows, wavelengths strictly increasing, finite numbers, n > 0, k ≥ 0).
///
/// # Errors
/// [`Error::Parse`] naming the line for a bad header or row; the validation errors of
/// [`NkTable::from_rows`].
pub fn parse_nk_csv(what: &str, text: &str) -> Result<NkTable> {
    let rows = parse_csv_rows::<3>(what, text, "wavelength_nm,n,k")?;
    NkTable::from_rows(what, &rows)
}

/// Parses a k-only CSV table with the header `wavelength_nm,k` into a table whose n column is 1
/// (only its k is meant to be used, as the k table of a formula).
///
/// # Errors
/// As [`parse_nk_csv`].
pub(crate) fn parse_k_csv(what: &str, text: &str) -> Result<NkTable> {
    let rows: Vec<[f64; 3]> = parse_csv_rows::<2>(what, text, "wavelength_nm,k")?
        .into_iter()
        .map(|[w, k]| [w, 1.0, k])
        .collect();
    NkTable::from_rows(what, &rows)
}

/// The rows of a CSV table of `N` numbers a row under the header `header` (spaces ignored).
fn parse_csv_rows<const N: usize>(what: &str, text: &str, header: &str) -> Result<Vec<[f64; N]>> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    match lines.next() {
        Some((_, found)) if found.trim().replace(' ', "") == header => {}
        Some((i, found)) => {
            return Err(Error::Parse {
                message: format!(
                    "{what}: line {}: expected the header '{header}', found '{}'",
                    i + 1,
                    found.trim()
                ),
            });
        }
        None => {
            return Err(Error::EmptyTable {
                what: what.to_string(),
                points: 0,
            });
        }
    }
    let mut rows = Vec::new();
    for (i, line) in lines {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != N {
            return Err(Error::Parse {
                message: format!(
                    "{what}: line {}: expected {N} comma-separated numbers, found {}",
                    i + 1,
                    fields.len()
                ),
            });
        }
        let mut row = [0.0; N];
        for (slot, field) in row.iter_mut().zip(&fields) {
            *slot = field.parse::<f64>().map_err(|_| Error::Parse {
                message: format!("{what}: line {}: '{field}' is not a number", i + 1),
            })?;
        }
        rows.push(row);
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_case_insensitively() {
        let mut names: Vec<String> = all_names().map(str::to_ascii_lowercase).collect();
        let count = names.len();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), count);
    }

    #[test]
    fn every_default_names_a_dataset() {
        for d in &DEFAULTS {
            let known = TABLES.iter().any(|t| t.stem == d.target)
                || FORMULAS.iter().any(|f| f.name == d.target);
            assert!(known, "{} -> {}", d.name, d.target);
        }
    }
}
