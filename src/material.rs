//! Complex refractive indices ñ(λ) = n + ik of real media: constant, tabulated, and dispersion formulas.
//!
//! A [`Material`] answers one question, [`Material::index_at`]: the complex index at a vacuum
//! wavelength in nm, or an error naming the material, its valid range and the wavelength. Tables
//! interpolate n and k linearly and separately in λ (the refractiveindex.info convention) and never
//! extrapolate unless [`Material::with_clamping`] asks for it. Formulas use λ in µm internally, as
//! their published coefficients do.

#[cfg(not(feature = "std"))]
use crate::float::{FloatFuncs, Sqrt};
use crate::prelude::*;
use alloc::borrow::Cow;
use alloc::sync::Arc;

use num_complex::Complex64;

use crate::error::{Error, Result, finite};

/// What a material does outside its tabulated or fitted range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum OutOfRange {
    /// A wavelength outside the range is an error (the default).
    #[default]
    Error,
    /// Use the value at the nearest end of the range (only when asked for explicitly).
    Clamp,
}

/// A table of n and k against vacuum wavelength, linearly interpolated in λ.
///
/// Validated on construction: at least two rows, wavelengths finite and strictly increasing,
/// n finite and > 0, k finite and ≥ 0.
#[derive(Debug, Clone, PartialEq)]
pub struct NkTable {
    wavelength_nm: Cow<'static, [f64]>,
    n: Cow<'static, [f64]>,
    k: Cow<'static, [f64]>,
}

impl NkTable {
    /// Builds a table from rows `[wavelength_nm, n, k]`.
    ///
    /// # Errors
    /// [`Error::EmptyTable`], [`Error::UnsortedTable`], [`Error::NonFinite`],
    /// [`Error::NonPositiveIndex`], [`Error::NegativeExtinction`] or (a wavelength ≤ 0)
    /// [`Error::InvalidParameter`], naming `what` and the row.
    pub fn from_rows(what: &str, rows: &[[f64; 3]]) -> Result<Self> {
        let wavelength_nm: Vec<f64> = rows.iter().map(|r| r[0]).collect();
        let n: Vec<f64> = rows.iter().map(|r| r[1]).collect();
        let k: Vec<f64> = rows.iter().map(|r| r[2]).collect();
        Self::from_columns(what, wavelength_nm.into(), n.into(), k.into())
    }

    /// Builds a table from three columns of equal length (borrowed `'static` data is not copied).
    ///
    /// # Errors
    /// As [`NkTable::from_rows`]; columns of unequal length are an [`Error::InvalidParameter`].
    pub fn from_columns(
        what: &str,
        wavelength_nm: Cow<'static, [f64]>,
        n: Cow<'static, [f64]>,
        k: Cow<'static, [f64]>,
    ) -> Result<Self> {
        if wavelength_nm.len() != n.len() || n.len() != k.len() {
            return Err(Error::InvalidParameter {
                what: what.to_string(),
                reason: format!(
                    "columns have different lengths ({}, {}, {})",
                    wavelength_nm.len(),
                    n.len(),
                    k.len()
                ),
            });
        }
        if wavelength_nm.len() < 2 {
            return Err(Error::EmptyTable {
                what: what.to_string(),
                points: wavelength_nm.len(),
            });
        }
        for (row, ((&w, &nv), &kv)) in wavelength_nm.iter().zip(n.iter()).zip(k.iter()).enumerate()
        {
            let at = |col: &str| format!("{what}, row {row} {col}");
            finite(|| at("wavelength_nm"), w)?;
            finite(|| at("n"), nv)?;
            finite(|| at("k"), kv)?;
            if w <= 0.0 {
                return Err(Error::InvalidParameter {
                    what: at("wavelength_nm"),
                    reason: format!("{w} nm must be > 0"),
                });
            }
            if nv <= 0.0 {
                return Err(Error::NonPositiveIndex {
                    what: at("n"),
                    n: nv,
                });
            }
            if kv < 0.0 {
                return Err(Error::NegativeExtinction {
                    what: at("k"),
                    k: kv,
                });
            }
            if row > 0 && w <= wavelength_nm[row - 1] {
                return Err(Error::UnsortedTable {
                    what: what.to_string(),
                    row,
                    wavelength_nm: w,
                    previous_nm: wavelength_nm[row - 1],
                });
            }
        }
        Ok(Self {
            wavelength_nm,
            n,
            k,
        })
    }

    /// The tabulated wavelengths in nm.
    pub fn wavelengths_nm(&self) -> &[f64] {
        &self.wavelength_nm
    }

    /// The tabulated n.
    pub fn n(&self) -> &[f64] {
        &self.n
    }

    /// The tabulated k.
    pub fn k(&self) -> &[f64] {
        &self.k
    }

    /// The covered range `(min_nm, max_nm)`.
    pub fn range_nm(&self) -> (f64, f64) {
        (
            self.wavelength_nm[0],
            self.wavelength_nm[self.wavelength_nm.len() - 1],
        )
    }

    /// The wavelength, n and k columns.
    pub(crate) fn columns(&self) -> (&[f64], &[f64], &[f64]) {
        (&self.wavelength_nm, &self.n, &self.k)
    }

    /// Linear interpolation of n and k at `wavelength_nm`, clamped to the end rows outside the range.
    pub fn interpolate_clamped(&self, wavelength_nm: f64) -> Complex64 {
        let w = &self.wavelength_nm;
        let last = w.len() - 1;
        if wavelength_nm <= w[0] {
            return Complex64::new(self.n[0], self.k[0]);
        }
        if wavelength_nm >= w[last] {
            return Complex64::new(self.n[last], self.k[last]);
        }
        // First index with w[i] > λ; 1 ≤ i ≤ last here.
        let i = w.partition_point(|&x| x <= wavelength_nm);
        let (w0, w1) = (w[i - 1], w[i]);
        let t = (wavelength_nm - w0) / (w1 - w0);
        let lerp = |a: f64, b: f64| a + (b - a) * t;
        Complex64::new(
            lerp(self.n[i - 1], self.n[i]),
            lerp(self.k[i - 1], self.k[i]),
        )
    }
}

/// A dispersion formula for n(λ) (k = 0 unless a k table is attached), with λ in µm.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Formula {
    /// Cauchy: n = Σᵢ cᵢ / λ^(2i) = c₀ + c₁/λ² + c₂/λ⁴ + …
    Cauchy {
        /// The coefficients c₀, c₁, … (λ in µm).
        coefficients: Vec<f64>,
    },
    /// Sellmeier: n² = 1 + a + Σ Bᵢ λ² / (λ² − Cᵢ), Cᵢ in µm². (refractiveindex.info formula 1 has
    /// Cᵢ = its coefficient squared; formula 2 uses Cᵢ as given.)
    Sellmeier {
        /// The constant term a.
        a: f64,
        /// The pairs (Bᵢ, Cᵢ), Cᵢ in µm².
        terms: Vec<(f64, f64)>,
    },
    /// refractiveindex.info formula 4: n² = c₁ + c₂λ^c₃/(λ² − c₄^c₅) + c₆λ^c₇/(λ² − c₈^c₉) + c₁₀λ^c₁₁ + …
    RefractiveIndexInfo4 {
        /// The coefficients c₁, c₂, … as published (missing ones are zero).
        coefficients: Vec<f64>,
    },
}

impl Formula {
    /// n at `wavelength_um`, or `None` where the formula gives n² ≤ 0 or a non-finite value.
    pub fn n_at_um(&self, wavelength_um: f64) -> Option<f64> {
        let l = wavelength_um;
        let l2 = l * l;
        let n = match self {
            Formula::Cauchy { coefficients } => {
                let inv = 1.0 / l2;
                coefficients.iter().rev().fold(0.0, |acc, &c| acc * inv + c)
            }
            Formula::Sellmeier { a, terms } => {
                let n2 = 1.0 + a + terms.iter().map(|&(b, c)| b * l2 / (l2 - c)).sum::<f64>();
                if n2 <= 0.0 {
                    return None;
                }
                n2.sqrt()
            }
            Formula::RefractiveIndexInfo4 { coefficients } => {
                let c = |i: usize| coefficients.get(i).copied().unwrap_or(0.0);
                let mut n2 = c(0);
                for base in [1, 5] {
                    if c(base) != 0.0 {
                        n2 += c(base) * l.powf(c(base + 1)) / (l2 - c(base + 2).powf(c(base + 3)));
                    }
                }
                let mut i = 9;
                while i + 1 < coefficients.len() {
                    n2 += c(i) * l.powf(c(i + 1));
                    i += 2;
                }
                if n2 <= 0.0 {
                    return None;
                }
                n2.sqrt()
            }
        };
        (n.is_finite() && n > 0.0).then_some(n)
    }
}

/// How a material computes its index.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Dispersion {
    /// The same ñ at every wavelength.
    Constant(Complex64),
    /// A measured n, k table.
    Table(Arc<NkTable>),
    /// A formula for n over its valid range, optionally with a measured k table (e.g. N-BK7).
    Formula {
        /// The n(λ) formula.
        formula: Arc<Formula>,
        /// The range in nm where the formula is valid; `None` accepts any wavelength.
        range_nm: Option<(f64, f64)>,
        /// An optional k(λ) table (its n column is ignored), linearly interpolated.
        k_table: Option<Arc<NkTable>>,
    },
}

/// A medium with a complex refractive index ñ(λ) = n + ik (k ≥ 0 absorbs).
///
/// # Examples
/// ```
/// use multifilm::Material;
/// let glass = Material::constant(1.5, 0.0).unwrap();
/// assert_eq!(glass.index_at(550.0).unwrap().re, 1.5);
///
/// let metal = Material::table("my metal", &[[400.0, 0.2, 2.0], [600.0, 0.4, 3.0]]).unwrap();
/// let n = metal.index_at(500.0).unwrap();
/// assert!((n.re - 0.3).abs() < 1e-15 && (n.im - 2.5).abs() < 1e-15);
/// assert!(metal.index_at(700.0).is_err()); // no extrapolation
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    name: Cow<'static, str>,
    dispersion: Dispersion,
    out_of_range: OutOfRange,
}

impl Material {
    /// A constant index n + ik.
    ///
    /// # Errors
    /// [`Error::NonFinite`], [`Error::NonPositiveIndex`] (n ≤ 0) or [`Error::NegativeExtinction`] (k < 0).
    pub fn constant(n: f64, k: f64) -> Result<Self> {
        Self::from_index(Complex64::new(n, k))
    }

    /// A constant complex index ñ = n + ik.
    ///
    /// # Errors
    /// As [`Material::constant`].
    pub fn from_index(index: Complex64) -> Result<Self> {
        check_index(|| "constant material".to_string(), index)?;
        Ok(Self {
            name: Cow::Owned(format_index(index)),
            dispersion: Dispersion::Constant(index),
            out_of_range: OutOfRange::Error,
        })
    }

    /// A tabulated material from rows `[wavelength_nm, n, k]`.
    ///
    /// # Errors
    /// As [`NkTable::from_rows`].
    pub fn table(name: &str, rows: &[[f64; 3]]) -> Result<Self> {
        let table = NkTable::from_rows(name, rows)?;
        Ok(Self::from_table(name.to_string(), table))
    }

    /// A tabulated material from a validated table.
    pub fn from_table(name: impl Into<Cow<'static, str>>, table: NkTable) -> Self {
        Self {
            name: name.into(),
            dispersion: Dispersion::Table(Arc::new(table)),
            out_of_range: OutOfRange::Error,
        }
    }

    /// A material whose n follows `formula` (λ in µm inside the formula) over `range_nm`
    /// (`None`: any wavelength where the formula is defined), with k = 0 or from `k_table`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if the range is not finite, positive and increasing.
    pub fn from_formula(
        name: impl Into<Cow<'static, str>>,
        formula: Formula,
        range_nm: Option<(f64, f64)>,
        k_table: Option<NkTable>,
    ) -> Result<Self> {
        let name = name.into();
        if let Some((lo, hi)) = range_nm {
            if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
                return Err(Error::InvalidParameter {
                    what: name.to_string(),
                    reason: format!(
                        "formula range {lo}-{hi} nm must be finite, positive and increasing"
                    ),
                });
            }
        }
        let coefficients_finite = match &formula {
            Formula::Cauchy { coefficients } | Formula::RefractiveIndexInfo4 { coefficients } => {
                coefficients.iter().all(|c| c.is_finite())
            }
            Formula::Sellmeier { a, terms } => {
                a.is_finite() && terms.iter().all(|(b, c)| b.is_finite() && c.is_finite())
            }
        };
        if !coefficients_finite {
            return Err(Error::InvalidParameter {
                what: name.to_string(),
                reason: "formula coefficients must be finite".to_string(),
            });
        }
        Ok(Self {
            name,
            dispersion: Dispersion::Formula {
                formula: Arc::new(formula),
                range_nm,
                k_table: k_table.map(Arc::new),
            },
            out_of_range: OutOfRange::Error,
        })
    }

    /// A Cauchy material n = c₀ + c₁/λ² + c₂/λ⁴ + … (λ in µm), k = 0.
    ///
    /// # Errors
    /// As [`Material::from_formula`].
    pub fn cauchy(name: &str, coefficients: &[f64], range_nm: Option<(f64, f64)>) -> Result<Self> {
        Self::from_formula(
            name.to_string(),
            Formula::Cauchy {
                coefficients: coefficients.to_vec(),
            },
            range_nm,
            None,
        )
    }

    /// A Sellmeier material n² = 1 + Σ Bᵢ λ²/(λ² − Cᵢ) (λ in µm, Cᵢ in µm²), k = 0.
    ///
    /// # Errors
    /// As [`Material::from_formula`].
    pub fn sellmeier(
        name: &str,
        terms: &[(f64, f64)],
        range_nm: Option<(f64, f64)>,
    ) -> Result<Self> {
        Self::from_formula(
            name.to_string(),
            Formula::Sellmeier {
                a: 0.0,
                terms: terms.to_vec(),
            },
            range_nm,
            None,
        )
    }

    /// The same material, renamed (the name appears in error messages).
    pub fn with_name(mut self, name: impl Into<Cow<'static, str>>) -> Self {
        self.name = name.into();
        self
    }

    /// The same material, clamped to its end values outside its range instead of failing.
    /// Only use this deliberately: it extrapolates by a constant.
    pub fn with_clamping(mut self) -> Self {
        self.out_of_range = OutOfRange::Clamp;
        self
    }

    /// The material's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// How the material computes its index.
    pub fn dispersion(&self) -> &Dispersion {
        &self.dispersion
    }

    /// What happens outside the valid range.
    pub fn out_of_range(&self) -> OutOfRange {
        self.out_of_range
    }

    /// The valid wavelength range in nm, `None` if unlimited.
    pub fn range_nm(&self) -> Option<(f64, f64)> {
        match &self.dispersion {
            Dispersion::Constant(_) => None,
            Dispersion::Table(t) => Some(t.range_nm()),
            Dispersion::Formula {
                range_nm, k_table, ..
            } => match (range_nm, k_table) {
                (Some((a, b)), Some(t)) => {
                    let (c, d) = t.range_nm();
                    Some((a.max(c), b.min(d)))
                }
                (Some(r), None) => Some(*r),
                (None, Some(t)) => Some(t.range_nm()),
                (None, None) => None,
            },
        }
    }

    /// Whether the index is the same at every wavelength.
    pub fn is_constant(&self) -> bool {
        matches!(self.dispersion, Dispersion::Constant(_))
    }

    /// The complex index ñ = n + ik at a vacuum wavelength in nm.
    ///
    /// # Errors
    /// [`Error::InvalidWavelength`] for a wavelength that is not finite or outside
    /// [`MIN_WAVELENGTH_NM`]..=[`MAX_WAVELENGTH_NM`];
    /// [`Error::WavelengthOutOfRange`] outside the material's range (unless clamping was asked for);
    /// [`Error::FormulaInvalid`] where a formula has no valid value.
    pub fn index_at(&self, wavelength_nm: f64) -> Result<Complex64> {
        self.index_at_named(wavelength_nm, || self.name.to_string())
    }

    /// As [`Material::index_at`], naming the material's place (`layer 2 (Ag)`) in errors; `what`
    /// is called only to build an error, so success allocates nothing.
    pub(crate) fn index_at_named(
        &self,
        wavelength_nm: f64,
        what: impl Fn() -> String,
    ) -> Result<Complex64> {
        if !(wavelength_nm.is_finite() && wavelength_nm > 0.0) {
            return Err(Error::InvalidWavelength { wavelength_nm });
        }
        let mut w = wavelength_nm;
        if let Some((lo, hi)) = self.range_nm() {
            if w < lo || w > hi {
                match self.out_of_range {
                    OutOfRange::Error => {
                        return Err(Error::WavelengthOutOfRange {
                            what: what(),
                            wavelength_nm,
                            min_nm: lo,
                            max_nm: hi,
                        });
                    }
                    OutOfRange::Clamp => w = w.clamp(lo, hi),
                }
            }
        }
        // After the material's own range, whose error names it; the stack uses λ itself (2π/λ).
        if !(MIN_WAVELENGTH_NM..=MAX_WAVELENGTH_NM).contains(&wavelength_nm) {
            return Err(Error::InvalidWavelength { wavelength_nm });
        }
        let index = match &self.dispersion {
            Dispersion::Constant(c) => *c,
            Dispersion::Table(t) => t.interpolate_clamped(w),
            Dispersion::Formula {
                formula, k_table, ..
            } => {
                let n = formula
                    .n_at_um(w * 1e-3)
                    .ok_or_else(|| Error::FormulaInvalid {
                        what: what(),
                        wavelength_nm: w,
                    })?;
                let k = k_table
                    .as_ref()
                    .map_or(0.0, |t| t.interpolate_clamped(w).im);
                Complex64::new(n, k)
            }
        };
        check_index(what, index)?;
        Ok(index)
    }
}

impl TryFrom<f64> for Material {
    type Error = Error;
    fn try_from(n: f64) -> Result<Self> {
        Material::constant(n, 0.0)
    }
}

impl TryFrom<Complex64> for Material {
    type Error = Error;
    fn try_from(index: Complex64) -> Result<Self> {
        Material::from_index(index)
    }
}

fn format_index(index: Complex64) -> String {
    if index.im == 0.0 {
        format!("n={}", index.re)
    } else {
        format!("n={}+{}i", index.re, index.im)
    }
}

/// Validates a complex index: finite, n in [`MIN_INDEX`], [`MAX_INDEX`], 0 ≤ k ≤ [`MAX_INDEX`].
/// `what` names the index in an error and is called only then.
pub(crate) fn check_index(what: impl Fn() -> String, index: Complex64) -> Result<()> {
    finite(|| format!("{} n", what()), index.re)?;
    finite(|| format!("{} k", what()), index.im)?;
    if index.re <= 0.0 {
        return Err(Error::NonPositiveIndex {
            what: what(),
            n: index.re,
        });
    }
    if index.im < 0.0 {
        return Err(Error::NegativeExtinction {
            what: what(),
            k: index.im,
        });
    }
    if index.re > MAX_INDEX || index.im > MAX_INDEX {
        return Err(Error::InvalidParameter {
            what: what(),
            reason: format!(
                "refractive index {} + {}i is beyond the supported magnitude {MAX_INDEX:e} (no real medium comes near it)",
                index.re, index.im
            ),
        });
    }
    if index.re < MIN_INDEX {
        return Err(Error::InvalidParameter {
            what: what(),
            reason: format!(
                "refractive index n = {:e} is below the supported magnitude {MIN_INDEX:e} (no real medium comes near it)",
                index.re
            ),
        });
    }
    Ok(())
}

/// The largest n or k accepted: far above any real medium (metals in the far infrared reach k ~ 10²),
/// and far below where ñ² would overflow.
pub const MAX_INDEX: f64 = 1e6;
pub use crate::error::{MAX_WAVELENGTH_NM, MIN_WAVELENGTH_NM};
/// The smallest n accepted: far below any real medium (metals and epsilon-near-zero media have
/// n ≳ 10⁻²), and far above where n² would underflow (the p polarization divides by ñ²).
pub const MIN_INDEX: f64 = 1e-6;
