//! Sampled spectra, wavelength bins, and precomputed colour weights (colour = dot product).

use super::{
    CIE_MAX_NM, CIE_MIN_NM, CIE_NODES, Illuminant, Observer, Xyz, cie_node_nm, node_products,
    trapezoid_weight,
};
use crate::error::{Error, Result, finite};
#[cfg(not(feature = "std"))]
use crate::float::FloatFuncs;
use crate::prelude::*;

/// Checks a wavelength grid: non-empty, finite, > 0, strictly increasing.
fn check_grid(what: &str, wavelengths_nm: &[f64], min_len: usize) -> Result<()> {
    if wavelengths_nm.len() < min_len {
        return Err(Error::InvalidParameter {
            what: what.into(),
            reason: format!(
                "needs at least {min_len} wavelengths, has {}",
                wavelengths_nm.len()
            ),
        });
    }
    for (i, &w) in wavelengths_nm.iter().enumerate() {
        finite(|| format!("{what}[{i}]"), w)?;
        if w <= 0.0 {
            return Err(Error::InvalidWavelength { wavelength_nm: w });
        }
        if i > 0 && w <= wavelengths_nm[i - 1] {
            return Err(Error::UnsortedTable {
                what: what.into(),
                row: i,
                wavelength_nm: w,
                previous_nm: wavelengths_nm[i - 1],
            });
        }
    }
    Ok(())
}

/// A sampled spectrum (reflectance, transmittance or any spectral factor) with its wavelength grid.
///
/// Between samples the spectrum is linear in λ; beyond the first and last sample it keeps the end
/// values.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    wavelengths_nm: Vec<f64>,
    values: Vec<f64>,
}

impl Spectrum {
    /// A spectrum from its grid and values.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an empty grid or unequal lengths, [`Error::UnsortedTable`]
    /// for a grid that does not increase strictly, [`Error::NonFinite`] for a NaN/∞ value.
    pub fn new(wavelengths_nm: Vec<f64>, values: Vec<f64>) -> Result<Self> {
        check_grid("spectrum wavelengths_nm", &wavelengths_nm, 1)?;
        if values.len() != wavelengths_nm.len() {
            return Err(Error::InvalidParameter {
                what: "spectrum values".into(),
                reason: format!(
                    "{} values for {} wavelengths",
                    values.len(),
                    wavelengths_nm.len()
                ),
            });
        }
        for (i, &v) in values.iter().enumerate() {
            finite(|| format!("spectrum values[{i}]"), v)?;
        }
        Ok(Self {
            wavelengths_nm,
            values,
        })
    }

    /// A spectrum sampled from `f` on the 1 nm colour grid 360…830 nm.
    ///
    /// # Errors
    /// [`Error::NonFinite`] if `f` returns NaN or ∞.
    pub fn from_fn_cie_grid(mut f: impl FnMut(f64) -> f64) -> Result<Self> {
        let wavelengths_nm: Vec<f64> = (0..CIE_NODES).map(cie_node_nm).collect();
        let values = wavelengths_nm.iter().map(|&w| f(w)).collect();
        Self::new(wavelengths_nm, values)
    }

    /// The sample wavelengths in nm.
    pub fn wavelengths_nm(&self) -> &[f64] {
        &self.wavelengths_nm
    }

    /// The sample values.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The value at `wavelength_nm` (linear between samples, end values beyond them).
    pub fn value_at(&self, wavelength_nm: f64) -> f64 {
        let (j, t) = locate(&self.wavelengths_nm, wavelength_nm);
        if t == 0.0 {
            self.values[j]
        } else {
            self.values[j] + t * (self.values[j + 1] - self.values[j])
        }
    }

    /// Tristimulus values of this spectrum (as a reflectance or transmittance factor) under
    /// `illuminant` for `observer`, Y = 1 for the perfect reflector (see the module docs).
    pub fn xyz(&self, illuminant: Illuminant, observer: Observer) -> Xyz {
        // The grid was validated at construction, so the weights cannot fail.
        let w = SpectralWeights::from_valid_samples(&self.wavelengths_nm, illuminant, observer);
        w.xyz(&self.values)
    }
}

/// The interval of `grid` holding `x` and the fraction t in it; t = 0 at or beyond the ends.
fn locate(grid: &[f64], x: f64) -> (usize, f64) {
    let last = grid.len() - 1;
    if last == 0 || x <= grid[0] {
        return (0, 0.0);
    }
    if x >= grid[last] {
        return (last, 0.0);
    }
    let j = grid.partition_point(|&g| g <= x) - 1;
    (j, (x - grid[j]) / (grid[j + 1] - grid[j]))
}

/// A partition of a wavelength range into bins, given by its edges in nm.
#[derive(Debug, Clone, PartialEq)]
pub struct Bins {
    edges_nm: Vec<f64>,
}

impl Bins {
    /// `count` bins of equal width from `start_nm` to `end_nm`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `count` = 0 or `start_nm` ≥ `end_nm`;
    /// [`Error::NonFinite`] / [`Error::InvalidWavelength`] for bad ends.
    pub fn uniform(start_nm: f64, end_nm: f64, count: usize) -> Result<Self> {
        finite(|| "bins start_nm".into(), start_nm)?;
        finite(|| "bins end_nm".into(), end_nm)?;
        if start_nm <= 0.0 {
            return Err(Error::InvalidWavelength {
                wavelength_nm: start_nm,
            });
        }
        if count == 0 || end_nm <= start_nm {
            return Err(Error::InvalidParameter {
                what: "bins".into(),
                reason: format!(
                    "need count >= 1 and start < end, got {count} bins over {start_nm}-{end_nm} nm"
                ),
            });
        }
        let h = (end_nm - start_nm) / count as f64;
        let mut edges_nm: Vec<f64> = (0..=count).map(|i| start_nm + h * i as f64).collect();
        edges_nm[count] = end_nm;
        Ok(Self { edges_nm })
    }

    /// `count` equal bins over the colour range 360–830 nm.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `count` = 0.
    pub fn visible(count: usize) -> Result<Self> {
        Self::uniform(CIE_MIN_NM, CIE_MAX_NM, count)
    }

    /// Bins with the given edges (at least two, strictly increasing, > 0).
    ///
    /// # Errors
    /// As [`Spectrum::new`] for the grid.
    pub fn from_edges(edges_nm: Vec<f64>) -> Result<Self> {
        check_grid("bin edges_nm", &edges_nm, 2)?;
        Ok(Self { edges_nm })
    }

    /// The edges in nm (one more than the bins).
    pub fn edges_nm(&self) -> &[f64] {
        &self.edges_nm
    }

    /// The number of bins.
    pub fn len(&self) -> usize {
        self.edges_nm.len() - 1
    }

    /// Always false: a bin layout has at least one bin.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Bin `i` as (start_nm, end_nm).
    ///
    /// # Panics
    /// If `i >= self.len()`.
    pub fn bin(&self, i: usize) -> (f64, f64) {
        (self.edges_nm[i], self.edges_nm[i + 1])
    }

    /// The bin centres in nm.
    pub fn centres_nm(&self) -> Vec<f64> {
        self.edges_nm
            .windows(2)
            .map(|w| 0.5 * (w[0] + w[1]))
            .collect()
    }
}

/// Precomputed colour weights for a layout of spectral samples or bins: XYZ = Σᵢ vᵢ · Wᵢ.
///
/// With point samples ([`SpectralWeights::for_samples`]) the spectrum is reconstructed linearly
/// between them and evaluated at the 1 nm nodes; with bins ([`SpectralWeights::for_bins`]) it is
/// constant over each bin (its mean) and integrated exactly against the linearly interpolated
/// S·x̄, S·ȳ, S·z̄.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectralWeights {
    weights: Vec<[f64; 3]>,
    white: Xyz,
}

impl SpectralWeights {
    /// Weights for values at the wavelengths `wavelengths_nm` (linear interpolation between them,
    /// end values beyond them), summed over the 1 nm nodes. Samples finer than 1 nm are only
    /// seen at the nodes: for sub-nanometre data use [`SpectralWeights::for_bins`].
    ///
    /// # Errors
    /// As [`Spectrum::new`] for the grid.
    pub fn for_samples(
        wavelengths_nm: &[f64],
        illuminant: Illuminant,
        observer: Observer,
    ) -> Result<Self> {
        check_grid("sample wavelengths_nm", wavelengths_nm, 1)?;
        Ok(Self::from_valid_samples(
            wavelengths_nm,
            illuminant,
            observer,
        ))
    }

    fn from_valid_samples(
        wavelengths_nm: &[f64],
        illuminant: Illuminant,
        observer: Observer,
    ) -> Self {
        let products = node_products(illuminant, observer);
        let mut weights = vec![[0.0; 3]; wavelengths_nm.len()];
        for (i, p) in products.iter().enumerate() {
            let h = trapezoid_weight(i);
            let (j, t) = locate(wavelengths_nm, cie_node_nm(i));
            for c in 0..3 {
                weights[j][c] += (1.0 - t) * h * p[c];
                if t > 0.0 {
                    weights[j + 1][c] += t * h * p[c];
                }
            }
        }
        Self {
            weights,
            white: illuminant.white(observer),
        }
    }

    /// Weights for values at `wavelengths_nm` reconstructed linearly between them (end values
    /// beyond them) and integrated exactly against the linearly interpolated S·x̄, S·ȳ, S·z̄:
    /// Wᵢ = k ∫ hᵢ(λ) S(λ)(x̄, ȳ, z̄)(λ) dλ with hᵢ the hat function of sample i. Unlike
    /// [`SpectralWeights::for_samples`] this sees every sample however fine or irregular the grid,
    /// and it is what [`StackColour`](super::StackColour) uses for point samples and band sub-samples.
    ///
    /// # Errors
    /// As [`Spectrum::new`] for the grid.
    pub fn for_samples_integrated(
        wavelengths_nm: &[f64],
        illuminant: Illuminant,
        observer: Observer,
    ) -> Result<Self> {
        check_grid("sample wavelengths_nm", wavelengths_nm, 1)?;
        let products = node_products(illuminant, observer);
        let w_at = |x: f64| super::interpolate_node_rows(&products, x);
        // Breakpoints: the 1 nm nodes and the samples inside the colour range. On each piece both
        // the reconstruction and the weight function are linear, so Simpson's rule is exact.
        let mut points: Vec<f64> = (0..CIE_NODES).map(cie_node_nm).collect();
        points.extend(
            wavelengths_nm
                .iter()
                .copied()
                .filter(|&w| w > CIE_MIN_NM && w < CIE_MAX_NM),
        );
        points.sort_by(f64::total_cmp);
        points.dedup();
        let mut weights = vec![[0.0; 3]; wavelengths_nm.len()];
        for piece in points.windows(2) {
            let (u, v) = (piece[0], piece[1]);
            let m = 0.5 * (u + v);
            let (j, _) = locate(wavelengths_nm, m);
            let (wu, wm, wv) = (w_at(u), w_at(m), w_at(v));
            let h6 = (v - u) / 6.0;
            // Hat values of samples j and j + 1 at u, m, v (sample j alone beyond the ends).
            let frac = |x: f64| {
                let (jj, t) = locate(wavelengths_nm, x);
                if jj == j {
                    t
                } else if jj > j {
                    1.0
                } else {
                    0.0
                }
            };
            let single = j + 1 >= wavelengths_nm.len() || m <= wavelengths_nm[0];
            let (tu, tm, tv) = if single {
                (0.0, 0.0, 0.0)
            } else {
                (frac(u), frac(m), frac(v))
            };
            for c in 0..3 {
                let upper = h6 * (tu * wu[c] + 4.0 * tm * wm[c] + tv * wv[c]);
                let total = h6 * (wu[c] + 4.0 * wm[c] + wv[c]);
                weights[j][c] += total - upper;
                if !single {
                    weights[j + 1][c] += upper;
                }
            }
        }
        Ok(Self {
            weights,
            white: illuminant.white(observer),
        })
    }

    /// Weights for bin means: Wᵦ = k ∫ over bin b of S·[x̄, ȳ, z̄] dλ (zero outside 360–830 nm).
    pub fn for_bins(bins: &Bins, illuminant: Illuminant, observer: Observer) -> Self {
        let products = node_products(illuminant, observer);
        // Cumulative integral at the nodes (trapezoid = exact for the linear interpolant).
        let mut cumulative = vec![[0.0; 3]; CIE_NODES];
        for i in 1..CIE_NODES {
            for c in 0..3 {
                cumulative[i][c] =
                    cumulative[i - 1][c] + 0.5 * (products[i - 1][c] + products[i][c]);
            }
        }
        let integral_to = |w: f64| -> [f64; 3] {
            let w = w.clamp(CIE_MIN_NM, CIE_MAX_NM);
            let u = w - CIE_MIN_NM;
            let i = (u.floor() as usize).min(CIE_NODES - 2);
            let t = u - i as f64;
            let (a, b) = (products[i], products[i + 1]);
            let mut out = [0.0; 3];
            for c in 0..3 {
                out[c] = cumulative[i][c] + a[c] * t + 0.5 * (b[c] - a[c]) * t * t;
            }
            out
        };
        let weights = bins
            .edges_nm
            .windows(2)
            .map(|e| {
                let (lo, hi) = (integral_to(e[0]), integral_to(e[1]));
                [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]]
            })
            .collect();
        Self {
            weights,
            white: illuminant.white(observer),
        }
    }

    /// The number of weights (samples or bins).
    pub fn len(&self) -> usize {
        self.weights.len()
    }

    /// Whether there are no weights (never true for a validated layout).
    pub fn is_empty(&self) -> bool {
        self.weights.is_empty()
    }

    /// The weights [W_X, W_Y, W_Z] per sample or bin.
    pub fn weights(&self) -> &[[f64; 3]] {
        &self.weights
    }

    /// The illuminant's white point for this observer (Y = 1), the white for CIELAB.
    pub fn white(&self) -> Xyz {
        self.white
    }

    /// XYZ of the spectrum with `values` at this layout's samples or bins.
    ///
    /// # Panics
    /// If `values.len() != self.len()`.
    pub fn xyz(&self, values: &[f64]) -> Xyz {
        assert_eq!(
            values.len(),
            self.weights.len(),
            "one value per sample or bin"
        );
        let mut s = [0.0; 3];
        for (w, &v) in self.weights.iter().zip(values) {
            s[0] += w[0] * v;
            s[1] += w[1] * v;
            s[2] += w[2] * v;
        }
        Xyz::new(s[0], s[1], s[2])
    }
}
