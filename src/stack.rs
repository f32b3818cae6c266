//! Validated multilayer stacks: ambient medium, layers, substrate, optional substrate roughness.
//!
//! Numbering follows the paper (Fig. 4): the ambient medium is medium 0, layers are 1..N from the
//! ambient side down, the substrate is medium N+1; boundary j lies between media j−1 and j.
//! Everything that can be invalid is rejected by [`Stack::new`] (and, for dispersive materials, by
//! [`Stack::sample`] at the wavelengths asked for), so evaluation needs no checks.

use crate::SpectralPlan;
use crate::error::{Error, Result, finite};
use crate::material::{Dispersion, Material};
use crate::prelude::*;
use crate::recurrence::SampledStack;

/// The most layers a [`Stack`] may have (2¹⁶). Evaluation costs O(N) time and plans O(N) memory
/// per wavelength, so this bounds both; [`Stack::new`] refuses more.
pub const MAX_LAYERS: usize = 1 << 16;

/// The thickest layer a [`Stack`] may have, in nm (1 m): with the wavelength and index limits of
/// [`crate::material`] every phase k₀ñd stays finite; [`Stack::new`] refuses more.
pub const MAX_THICKNESS_NM: f64 = 1e9;

/// The largest rms height σ₀ and correlation length τ a [`Roughness`] may have, in nm (1 m): the
/// He–Torrance lobe at the mirror direction grows as τ² (ρ_dd ~ 10⁶ sr⁻¹ at τ = 1 mm), and its
/// prefactor π²τ²/(4λ²) would overflow for τ ≳ 10¹⁵⁴ nm.
pub const MAX_ROUGHNESS_NM: f64 = 1e9;

/// One film: a material and its thickness in nm.
#[derive(Debug, Clone, PartialEq)]
pub struct Layer {
    /// The film's material.
    pub material: Material,
    /// The film's thickness in nm (≥ 0; zero-thickness layers are allowed and change nothing).
    pub thickness_nm: f64,
}

impl Layer {
    /// A layer of `material`, `thickness_nm` thick (validated by [`Stack::new`]).
    pub fn new(material: Material, thickness_nm: f64) -> Self {
        Self {
            material,
            thickness_nm,
        }
    }
}

/// Roughness of the substrate interface (He–Torrance: Gaussian heights and autocorrelation).
///
/// Only the interface between the last medium above the substrate and the substrate is rough;
/// every film boundary above it is smooth (paper, Sec. 4.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Roughness {
    /// rms height σ₀ in nm (≥ 0; 0 is a smooth substrate).
    pub rms_height_nm: f64,
    /// Autocorrelation length τ in nm (> 0).
    pub correlation_length_nm: f64,
    /// Albedo a of the uniform diffuse term ρ_ud = a/π, in [0, 1] (default 0).
    pub uniform_diffuse_albedo: f64,
}

impl Roughness {
    /// Validated roughness with no uniform diffuse term.
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::InvalidParameter`] for σ₀ < 0 or τ ≤ 0, or either above
    /// [`MAX_ROUGHNESS_NM`].
    pub fn new(rms_height_nm: f64, correlation_length_nm: f64) -> Result<Self> {
        Self {
            rms_height_nm,
            correlation_length_nm,
            uniform_diffuse_albedo: 0.0,
        }
        .validated()
    }

    /// The same roughness with a uniform diffuse albedo in [0, 1].
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] outside [0, 1].
    pub fn with_uniform_diffuse_albedo(mut self, albedo: f64) -> Result<Self> {
        self.uniform_diffuse_albedo = albedo;
        self.validated()
    }

    fn validated(self) -> Result<Self> {
        finite(|| "roughness rms_height_nm".into(), self.rms_height_nm)?;
        finite(
            || "roughness correlation_length_nm".into(),
            self.correlation_length_nm,
        )?;
        finite(
            || "roughness uniform_diffuse_albedo".into(),
            self.uniform_diffuse_albedo,
        )?;
        if self.rms_height_nm < 0.0 {
            return Err(Error::InvalidParameter {
                what: "roughness rms_height_nm".into(),
                reason: format!("{} must be >= 0", self.rms_height_nm),
            });
        }
        if self.correlation_length_nm <= 0.0 {
            return Err(Error::InvalidParameter {
                what: "roughness correlation_length_nm".into(),
                reason: format!("{} must be > 0", self.correlation_length_nm),
            });
        }
        for (what, x) in [
            ("roughness rms_height_nm", self.rms_height_nm),
            (
                "roughness correlation_length_nm",
                self.correlation_length_nm,
            ),
        ] {
            if x > MAX_ROUGHNESS_NM {
                return Err(Error::InvalidParameter {
                    what: what.into(),
                    reason: format!("{x:e} is more than the limit of {MAX_ROUGHNESS_NM:e} nm"),
                });
            }
        }
        if !(0.0..=1.0).contains(&self.uniform_diffuse_albedo) {
            return Err(Error::InvalidParameter {
                what: "roughness uniform_diffuse_albedo".into(),
                reason: format!("{} must be in [0, 1]", self.uniform_diffuse_albedo),
            });
        }
        Ok(self)
    }
}

/// A validated multilayer film system: ambient | layers 1..N | substrate.
///
/// # Examples
/// ```
/// use multifilm::{Layer, Material, Stack};
/// // A quarter-wave MgF2-like coat (n = 1.38) on glass (n = 1.52) for 550 nm.
/// let coat = Layer::new(Material::constant(1.38, 0.0)?, 550.0 / (4.0 * 1.38));
/// let stack = Stack::new(Material::constant(1.0, 0.0)?, vec![coat], Material::constant(1.52, 0.0)?)?;
/// let r = stack.sample(550.0)?.evaluate(1.0).reflectance.unpolarized();
/// let ideal = ((1.52 - 1.38f64 * 1.38) / (1.52 + 1.38 * 1.38)).powi(2);
/// assert!((r - ideal).abs() < 1e-14);
/// # Ok::<(), multifilm::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Stack {
    ambient: Material,
    layers: Vec<Layer>,
    substrate: Material,
    roughness: Option<Roughness>,
}

impl Stack {
    /// Builds and validates a stack.
    ///
    /// # Errors
    /// [`Error::NegativeThickness`] / [`Error::NonFinite`] / [`Error::InvalidParameter`] for a
    /// thickness below 0, not finite or above [`MAX_THICKNESS_NM`] (naming the layer),
    /// [`Error::AbsorbingAmbient`] if a constant ambient medium has k ≠ 0,
    /// [`Error::InvalidParameter`] for more than [`MAX_LAYERS`] layers. Dispersive media are
    /// checked at the wavelengths given to [`Stack::sample`] or [`Stack::plan`].
    pub fn new(ambient: Material, layers: Vec<Layer>, substrate: Material) -> Result<Self> {
        if layers.len() > MAX_LAYERS {
            return Err(Error::InvalidParameter {
                what: "stack layers".into(),
                reason: format!(
                    "{} layers, more than the limit of {MAX_LAYERS}",
                    layers.len()
                ),
            });
        }
        for (i, layer) in layers.iter().enumerate() {
            let j = i + 1;
            finite(
                || format!("layer {j} ({}) thickness_nm", layer.material.name()),
                layer.thickness_nm,
            )?;
            if layer.thickness_nm < 0.0 {
                return Err(Error::NegativeThickness {
                    layer: j,
                    thickness_nm: layer.thickness_nm,
                });
            }
            if layer.thickness_nm > MAX_THICKNESS_NM {
                return Err(Error::InvalidParameter {
                    what: format!("layer {j} ({}) thickness_nm", layer.material.name()),
                    reason: format!(
                        "{:e} is more than the limit of {MAX_THICKNESS_NM:e} nm",
                        layer.thickness_nm
                    ),
                });
            }
        }
        if let Dispersion::Constant(c) = ambient.dispersion() {
            if c.im != 0.0 {
                return Err(Error::AbsorbingAmbient {
                    what: format!("ambient ({})", ambient.name()),
                    k: c.im,
                    wavelength_nm: None,
                });
            }
        }
        Ok(Self {
            ambient,
            layers,
            substrate,
            roughness: None,
        })
    }

    /// A stack in air-like ambient of constant real index `ambient_n`.
    ///
    /// # Errors
    /// As [`Stack::new`], plus the checks of [`Material::constant`] on `ambient_n`.
    pub fn with_ambient_index(
        ambient_n: f64,
        layers: Vec<Layer>,
        substrate: Material,
    ) -> Result<Self> {
        let ambient = Material::constant(ambient_n, 0.0).map_err(|e| rename(e, "ambient"))?;
        Self::new(ambient, layers, substrate)
    }

    /// The same stack with a rough substrate interface.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if the medium directly above the rough interface (layer N, or the
    /// ambient medium when N = 0) is a constant absorbing medium; dispersive media are checked when
    /// sampled. (He–Torrance needs a transparent medium above the rough interface.)
    pub fn with_roughness(mut self, roughness: Roughness) -> Result<Self> {
        let roughness = roughness.validated()?;
        let (what, above) = match self.layers.last() {
            Some(l) => (
                format!("layer {} ({})", self.layers.len(), l.material.name()),
                &l.material,
            ),
            None => (format!("ambient ({})", self.ambient.name()), &self.ambient),
        };
        if let Dispersion::Constant(c) = above.dispersion() {
            if c.im != 0.0 {
                return Err(Error::InvalidParameter {
                    what,
                    reason: format!(
                        "the medium directly above a rough substrate must be transparent (k = 0), but k = {}",
                        c.im
                    ),
                });
            }
        }
        self.roughness = Some(roughness);
        Ok(self)
    }

    /// The same stack without roughness.
    pub fn smooth(mut self) -> Self {
        self.roughness = None;
        self
    }

    /// The ambient (incidence) medium.
    pub fn ambient(&self) -> &Material {
        &self.ambient
    }

    /// The layers, from the ambient side down.
    pub fn layers(&self) -> &[Layer] {
        &self.layers
    }

    /// The substrate.
    pub fn substrate(&self) -> &Material {
        &self.substrate
    }

    /// The substrate roughness, if any.
    pub fn roughness(&self) -> Option<&Roughness> {
        self.roughness.as_ref()
    }

    /// The stack seen from the substrate side: the substrate becomes the incidence medium.
    ///
    /// Roughness is dropped (it belongs to the substrate interface seen from above).
    ///
    /// # Errors
    /// [`Error::AbsorbingAmbient`] if the substrate absorbs (constant k ≠ 0); for dispersive
    /// substrates the check happens at sampling.
    pub fn reversed(&self) -> Result<Self> {
        let mut layers = self.layers.clone();
        layers.reverse();
        Self::new(self.substrate.clone(), layers, self.ambient.clone()).map_err(|e| match e {
            Error::AbsorbingAmbient {
                k, wavelength_nm, ..
            } => Error::AbsorbingAmbient {
                what: format!(
                    "substrate ({}) as the incidence medium of the reversed stack",
                    self.substrate.name()
                ),
                k,
                wavelength_nm,
            },
            other => other,
        })
    }

    /// The stack at one vacuum wavelength: every index evaluated and checked, ready for
    /// infallible evaluation at any angle.
    ///
    /// On success this allocates only the returned stack's storage, one vector of the media
    /// (error messages are built on the error path only; `tests/allocation.rs` counts).
    ///
    /// # Errors
    /// [`Error::InvalidWavelength`], [`Error::WavelengthOutOfRange`] (naming the layer, the
    /// material, its range and the wavelength), [`Error::FormulaInvalid`],
    /// [`Error::AbsorbingAmbient`] where the ambient medium absorbs at this wavelength, and
    /// [`Error::InvalidParameter`] where the medium above a rough substrate absorbs.
    pub fn sample(&self, wavelength_nm: f64) -> Result<SampledStack> {
        let ambient = self.ambient.index_at_named(wavelength_nm, || {
            format!("ambient ({})", self.ambient.name())
        })?;
        if ambient.im != 0.0 {
            return Err(Error::AbsorbingAmbient {
                what: format!("ambient ({})", self.ambient.name()),
                k: ambient.im,
                wavelength_nm: Some(wavelength_nm),
            });
        }
        let layers = self.layers.iter().enumerate().map(|(i, layer)| {
            let index = layer.material.index_at_named(wavelength_nm, || {
                format!("layer {} ({})", i + 1, layer.material.name())
            })?;
            Ok((index, layer.thickness_nm))
        });
        let substrate = core::iter::once_with(|| {
            let index = self.substrate.index_at_named(wavelength_nm, || {
                format!("substrate ({})", self.substrate.name())
            })?;
            Ok((index, 0.0))
        });
        let sampled = SampledStack::try_from_media(
            wavelength_nm,
            ambient.re,
            ExactLen(layers.chain(substrate), self.layers.len() + 1),
        )?;
        if self.roughness.is_some() {
            sampled.index_above_rough_substrate()?;
        }
        Ok(sampled)
    }

    /// The stack sampled at every wavelength of a grid (plan once, evaluate many).
    ///
    /// # Errors
    /// As [`Stack::sample`], for the first wavelength that fails.
    pub fn plan(&self, wavelengths_nm: &[f64]) -> Result<SpectralPlan> {
        let samples = wavelengths_nm
            .iter()
            .map(|&w| self.sample(w))
            .collect::<Result<Vec<_>>>()?;
        Ok(SpectralPlan::new(samples))
    }
}

/// An iterator of known length (`Chain` does not implement `ExactSizeIterator`).
struct ExactLen<I>(I, usize);

impl<I: Iterator> Iterator for ExactLen<I> {
    type Item = I::Item;
    fn next(&mut self) -> Option<I::Item> {
        let item = self.0.next();
        if item.is_some() {
            self.1 -= 1;
        }
        item
    }
    fn size_hint(&self) -> (usize, Option<usize>) {
        (self.1, Some(self.1))
    }
}

impl<I: Iterator> ExactSizeIterator for ExactLen<I> {}

fn rename(e: Error, what: &str) -> Error {
    match e {
        Error::NonFinite { value, .. } => Error::NonFinite {
            what: what.to_string(),
            value,
        },
        Error::NonPositiveIndex { n, .. } => Error::NonPositiveIndex {
            what: what.to_string(),
            n,
        },
        Error::NegativeExtinction { k, .. } => Error::AbsorbingAmbient {
            what: what.to_string(),
            k,
            wavelength_nm: None,
        },
        other => other,
    }
}
