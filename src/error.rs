//! The crate's error type: every invalid input is reported here, at construction.

use crate::prelude::*;
use core::fmt;

/// The shortest vacuum wavelength a material is evaluated at, in nm (1 pm, hard X-rays): far
/// below any thin-film use, and far above where 2π/λ would overflow (also `material::`).
pub const MIN_WAVELENGTH_NM: f64 = 1e-3;
/// The longest vacuum wavelength a material is evaluated at, in nm (1 m; also `material::`).
pub const MAX_WAVELENGTH_NM: f64 = 1e9;

/// Everything that can be wrong with a material, a stack, a grid or an input file.
///
/// Messages name the place (`layer 2 (Ag)`, `substrate`, `line 3`) and the offending value, so a
/// user can fix the input without reading the source.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// A number that must be finite is NaN or infinite.
    NonFinite {
        /// Where the number was found, e.g. `layer 1 thickness_nm`.
        what: String,
        /// The value.
        value: f64,
    },
    /// A real part of a refractive index that is zero or negative.
    NonPositiveIndex {
        /// Where the index was found.
        what: String,
        /// The offending real part n.
        n: f64,
    },
    /// A negative extinction coefficient k (this crate uses n + ik with k ≥ 0 absorbing).
    NegativeExtinction {
        /// Where the index was found.
        what: String,
        /// The offending k.
        k: f64,
    },
    /// A negative layer thickness.
    NegativeThickness {
        /// The layer, 1-based from the ambient side.
        layer: usize,
        /// The offending thickness in nm.
        thickness_nm: f64,
    },
    /// The ambient (incidence) medium absorbs; the model needs a real index there (paper, precondition 3).
    AbsorbingAmbient {
        /// Where, e.g. `ambient` or `substrate (reversed stack)`.
        what: String,
        /// The offending k.
        k: f64,
        /// The wavelength at which it absorbs, if the material is dispersive.
        wavelength_nm: Option<f64>,
    },
    /// A table with too few points.
    EmptyTable {
        /// Which table.
        what: String,
        /// How many points it has.
        points: usize,
    },
    /// A table whose wavelengths are not strictly increasing.
    UnsortedTable {
        /// Which table.
        what: String,
        /// The 0-based row that is not greater than the one before it.
        row: usize,
        /// That row's wavelength.
        wavelength_nm: f64,
        /// The previous row's wavelength.
        previous_nm: f64,
    },
    /// A wavelength outside the range of a material's data or formula.
    WavelengthOutOfRange {
        /// Where the material is used and its name, e.g. `layer 2 (Ag_JohnsonChristy1972)`.
        what: String,
        /// The requested wavelength in nm.
        wavelength_nm: f64,
        /// The lower end of the valid range in nm.
        min_nm: f64,
        /// The upper end of the valid range in nm.
        max_nm: f64,
    },
    /// A wavelength that is not finite, or outside [`MIN_WAVELENGTH_NM`],
    /// [`MAX_WAVELENGTH_NM`].
    InvalidWavelength {
        /// The offending value in nm.
        wavelength_nm: f64,
    },
    /// A dispersion formula gives no valid index (n² ≤ 0 or not finite) at a wavelength.
    FormulaInvalid {
        /// Which material.
        what: String,
        /// The wavelength in nm.
        wavelength_nm: f64,
    },
    /// A name that names nothing of its kind: a material not in the library, an illuminant or an
    /// observer that is not built in, a table channel or angle parameter that does not exist.
    UnknownName {
        /// What kind of thing was looked up.
        kind: NameKind,
        /// The name asked for.
        name: String,
        /// The closest known names, best first (names containing the one asked for, then by edit
        /// distance, case-insensitive); empty only if nothing of the kind exists.
        suggestions: Vec<String>,
    },
    /// An invalid parameter (roughness, grid, tolerance, option): the message says which and why.
    InvalidParameter {
        /// The parameter's name.
        what: String,
        /// Why it is invalid, including the value.
        reason: String,
    },
    /// A malformed input file (JSON or CSV): the message says where.
    Parse {
        /// Where and what, e.g. `layers[1].thickness_nm: expected a number, found a string`.
        message: String,
    },
    /// An input file that could not be read.
    Io {
        /// The path and the operating system's message.
        message: String,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::NonFinite { what, value } => write!(
                f,
                "{what}: {N_value} is not a finite number",
                N_value = Num(*value)
            ),
            Error::NonPositiveIndex { what, n } => {
                write!(
                    f,
                    "{what}: refractive index n = {N_n} must be > 0",
                    N_n = Num(*n)
                )
            }
            Error::NegativeExtinction { what, k } => write!(
                f,
                "{what}: extinction coefficient k = {N_k} must be >= 0 (convention n + ik, k >= 0 absorbs)",
                N_k = Num(*k)
            ),
            Error::NegativeThickness {
                layer,
                thickness_nm,
            } => write!(
                f,
                "layer {layer}: thickness_nm = {N_thickness_nm} must be >= 0",
                N_thickness_nm = Num(*thickness_nm)
            ),
            Error::AbsorbingAmbient {
                what,
                k,
                wavelength_nm,
            } => {
                write!(
                    f,
                    "{what}: the incidence medium must not absorb, but k = {N_k}",
                    N_k = Num(*k)
                )?;
                if let Some(w) = wavelength_nm {
                    write!(f, " at {} nm", Num(*w))?;
                }
                write!(
                    f,
                    " (the model needs a real index there: Hirayama et al., precondition 3)"
                )
            }
            Error::EmptyTable { what, points } => write!(
                f,
                "{what}: a table needs at least two points, it has {points}"
            ),
            Error::UnsortedTable {
                what,
                row,
                wavelength_nm,
                previous_nm,
            } => write!(
                f,
                "{what}: wavelengths must increase strictly, but row {row} has {N_wavelength_nm} nm after {N_previous_nm} nm",
                N_wavelength_nm = Num(*wavelength_nm),
                N_previous_nm = Num(*previous_nm)
            ),
            Error::WavelengthOutOfRange {
                what,
                wavelength_nm,
                min_nm,
                max_nm,
            } => write!(
                f,
                "{what}: wavelength {N_wavelength_nm} nm is outside the data range {N_min_nm}-{N_max_nm} nm (no extrapolation; ask for clamping explicitly if you want it)",
                N_wavelength_nm = Num(*wavelength_nm),
                N_min_nm = Num(*min_nm),
                N_max_nm = Num(*max_nm)
            ),
            Error::InvalidWavelength { wavelength_nm } => {
                write!(
                    f,
                    "wavelength {N_wavelength_nm} nm must be finite and > 0, within {}-{} nm",
                    Num(MIN_WAVELENGTH_NM),
                    Num(MAX_WAVELENGTH_NM),
                    N_wavelength_nm = Num(*wavelength_nm)
                )
            }
            Error::FormulaInvalid {
                what,
                wavelength_nm,
            } => write!(
                f,
                "{what}: the dispersion formula gives no valid index at {N_wavelength_nm} nm (n^2 <= 0 or not finite)",
                N_wavelength_nm = Num(*wavelength_nm)
            ),
            Error::UnknownName {
                kind,
                name,
                suggestions,
            } => {
                write!(f, "unknown {kind} '{name}'")?;
                if !suggestions.is_empty() {
                    write!(f, "; did you mean {}?", suggestions.join(", "))?;
                }
                Ok(())
            }
            Error::InvalidParameter { what, reason } => write!(f, "{what}: {reason}"),
            Error::Parse { message } => write!(f, "{message}"),
            Error::Io { message } => write!(f, "{message}"),
        }
    }
}

impl core::error::Error for Error {}

/// A number in a message: plain decimal for ordinary magnitudes, exponent form for extreme ones
/// (so 1e-300 nm does not print three hundred zeros).
struct Num(f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if x != 0.0 && x.is_finite() && !(1e-4..1e9).contains(&x.abs()) {
            write!(f, "{x:e}")
        } else {
            write!(f, "{x}")
        }
    }
}

/// What kind of thing a name was looked up for (in [`Error::UnknownName`]).
#[non_exhaustive]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum NameKind {
    /// A material of the built-in library ([`crate::library::from_name`]).
    Material,
    /// A CIE illuminant ([`crate::colour::Illuminant::from_name`]).
    Illuminant,
    /// A CIE observer ([`crate::colour::Observer::from_name`]).
    Observer,
    /// A table channel (`R`, `T_s`, …).
    Channel,
    /// A table's angle parameter (`cos_theta`, `theta`, …).
    AngleParameter,
}

impl NameKind {
    /// The kind in words, as error messages print it (`material`, `table channel`, …).
    pub fn as_str(self) -> &'static str {
        match self {
            NameKind::Material => "material",
            NameKind::Illuminant => "illuminant",
            NameKind::Observer => "observer",
            NameKind::Channel => "table channel",
            NameKind::AngleParameter => "angle parameter",
        }
    }
}

impl fmt::Display for NameKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// How many names an [`Error::UnknownName`] suggests at most.
const MAX_SUGGESTIONS: usize = 4;

impl Error {
    /// The error for a name of `kind` that is none of `known`, with the closest known names as
    /// suggestions: names that contain the one asked for first (for two or more characters), then
    /// by edit distance, both case-insensitive, ties in alphabetical order; at most four.
    pub(crate) fn unknown_name<'a>(
        kind: NameKind,
        name: &str,
        known: impl IntoIterator<Item = &'a str>,
    ) -> Self {
        let wanted = name.trim().to_lowercase();
        let mut scored: Vec<(bool, usize, &str)> = known
            .into_iter()
            .map(|candidate| {
                let lower = candidate.to_lowercase();
                let contains = wanted.chars().count() >= 2 && lower.contains(&wanted);
                (!contains, edit_distance(&wanted, &lower), candidate)
            })
            .collect();
        scored.sort_unstable();
        scored.dedup_by(|a, b| a.2 == b.2);
        Error::UnknownName {
            kind,
            name: name.to_string(),
            suggestions: scored
                .into_iter()
                .take(MAX_SUGGESTIONS)
                .map(|(_, _, n)| n.to_string())
                .collect(),
        }
    }
}

/// The Levenshtein distance between two strings (insertions, deletions and substitutions of
/// chars, each costing 1), in one row of memory.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let substitute = diagonal + usize::from(ca != cb);
            diagonal = row[j + 1];
            row[j + 1] = substitute.min(row[j] + 1).min(diagonal + 1);
        }
    }
    row[b.len()]
}

/// The crate's result type.
pub type Result<T> = core::result::Result<T, Error>;

/// Checks that `value` is finite, naming it in the error.
pub(crate) fn finite(what: impl FnOnce() -> String, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::NonFinite {
            what: what(),
            value,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_counts_insertions_deletions_substitutions() {
        assert_eq!(edit_distance("", ""), 0);
        assert_eq!(edit_distance("ag", "ag"), 0);
        assert_eq!(edit_distance("agg", "ag"), 1);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("flaw", "lawn"), 2);
        assert_eq!(edit_distance("fl3.10", "fl3.1"), 1);
        // Counted in chars, not bytes.
        assert_eq!(edit_distance("2°", "2"), 1);
    }

    #[test]
    fn unknown_name_ranks_containing_names_then_distance() {
        let known = [
            "Ag_JohnsonChristy1972",
            "Ag",
            "Al",
            "Au",
            "air",
            "H2O",
            "Al2O3",
        ];
        match Error::unknown_name(NameKind::Material, "ag_johnson", known) {
            Error::UnknownName {
                kind,
                name,
                suggestions,
            } => {
                assert_eq!(kind, NameKind::Material);
                assert_eq!(name, "ag_johnson");
                assert_eq!(suggestions.len(), 4);
                assert_eq!(suggestions[0], "Ag_JohnsonChristy1972");
            }
            other => panic!("{other:?}"),
        }
        // A one-letter name is not "contained": edit distance alone, ties alphabetical.
        let e = Error::unknown_name(NameKind::Illuminant, "B", ["D65", "A", "F1"]);
        assert_eq!(
            e.to_string(),
            "unknown illuminant 'B'; did you mean A, F1, D65?"
        );
        // Nothing of the kind: no suggestion, no "did you mean".
        let e = Error::unknown_name(NameKind::Channel, "X", []);
        assert_eq!(e.to_string(), "unknown table channel 'X'");
    }
}
