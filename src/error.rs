//! The crate's error type: every invalid input is reported here, at construction.

use std::fmt;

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
    /// A wavelength that is not finite, or outside [`crate::material::MIN_WAVELENGTH_NM`],
    /// [`crate::material::MAX_WAVELENGTH_NM`].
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
    /// A material name that is not in the library.
    UnknownMaterial {
        /// The name asked for.
        name: String,
        /// The closest names in the library.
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
                    Num(crate::material::MIN_WAVELENGTH_NM),
                    Num(crate::material::MAX_WAVELENGTH_NM),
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
            Error::UnknownMaterial { name, suggestions } => {
                write!(f, "unknown material '{name}'")?;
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

impl std::error::Error for Error {}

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

/// The crate's result type.
pub type Result<T> = std::result::Result<T, Error>;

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
