//! Precomputed tables of reflectance and transmittance for renderers (the paper's Sec. 5).
//!
//! H. Hirayama, K. Kaneda, H. Yamashita, Y. Monden, *An Accurate Illumination Model for Objects
//! Coated with Multilayer Films*, Eurographics 2000, Sec. 5: the renderer pre-calculates composite
//! reflectances and transmittances "for each sampled incident angle and wave length" and
//! interpolates them linearly at render time. This module offers that, with the error known:
//!
//! - [`SpectralTable`]: R and T (s, p, unpolarized, only the channels a [`TableSpec`] asks for)
//!   on a grid over incidence and wavelength, bilinear interpolation, lookups that clamp and never
//!   fail, one wavelength at a time or a hero set of wavelengths at one angle
//!   ([`Plane::lookup_hero`]);
//! - error-controlled builds ([`TableGrid::tolerance`], the default): the grid is refined per
//!   axis, by bisection where the interpolation error at points between the nodes exceeds the
//!   tolerance, and the chosen grid and the error checked are reported in a [`BuildReport`];
//! - colour tables for RGB renderers: against cos θ₀ ([`ColourTable`]), and against cos θ₀ and a
//!   scale of the film's thickness ([`ThicknessColourTable`]);
//! - save and load (feature `serde`) and a raw little-endian f32 export for GPU textures
//!   (`docs/tables.md` documents the layout).
//!
//! # The default table
//! [`TableSpec::reflectance`] on the default grid ([`TableGrid::default`]) tabulates R over
//! 0–90° and 360–830 nm (narrowed to the materials' range where that is narrower, stated in
//! [`BuildReport::range_note`]) with max |ΔR| ≤ 10⁻² at every point, grazing incidence included,
//! outside [`BuildReport::unresolved`]. That region is `None` unless R itself is discontinuous:
//! for a lossless free-standing film (a soap film) R dips to 0 in bands whose width shrinks with
//! cos θ₀ while R = 1 at cos θ₀ = 0, so no interpolating table can follow it at the very last
//! angles (`docs/tables.md` has the numbers).
//!
//! The angular coordinate of the grid is cos θ₀ by default ([`AngleParam::CosTheta`]); the choice
//! was made by measurement on the paper's Table 1 stacks (see `docs/tables.md`): at equal node
//! counts cos θ₀ had the smallest or near-smallest maximum error, and it is the cheapest to look up
//! because renderers already hold cos θ₀.
//!
//! # Example
//! ```
//! use multifilm::table::{Channel, SpectralTable, TableSpec};
//! use multifilm::{Layer, Material, Stack};
//! let stack = Stack::with_ambient_index(
//!     1.0,
//!     vec![Layer::new(Material::constant(1.4, 0.0)?, 300.0)],
//!     Material::constant(1.5, 0.0)?,
//! )?;
//! let table: SpectralTable = SpectralTable::build(&stack, &TableSpec::reflectance())?;
//! assert!(table.report().max_error_checked.unwrap() <= 1e-2);
//! let r = table.plane(Channel::R)?;
//! let direct = stack.sample(550.0)?.evaluate(0.8).r();
//! assert!((r.lookup(0.8, 550.0) as f64 - direct).abs() <= 1e-2);
//! // A hero set: four wavelengths at one angle in one call.
//! let hero = r.lookup_hero(0.8, [400.0, 517.5, 635.0, 752.5]);
//! assert_eq!(hero[1], r.lookup(0.8, 517.5));
//! # Ok::<(), multifilm::Error>(())
//! ```

mod adaptive;
#[cfg(not(feature = "std"))]
use crate::float::{FloatFuncs, Sqrt};
use crate::prelude::*;

/// The code in `docs/tables.md` is compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../docs/tables.md")]
pub struct TablesDocTests;
mod axis;
mod band;
mod colour;
#[cfg(all(target_arch = "x86_64", feature = "std"))]
mod gather;
#[cfg(feature = "serde")]
mod io;
mod raw;
mod rough;
mod spec;
mod spectral;
mod thickness;

pub use axis::{Axis, AxisRange, Cell};
pub use band::{BandReport, BandTable, BandTableSpec};
pub use colour::{
    ColourReport, ColourSample, ColourTable, ColourTableSpec, LinearSrgb32, RECOMMENDED_DE2000,
    Xyz32,
};
#[cfg(feature = "serde")]
pub use io::{FORMAT_NAME, FORMAT_VERSION, MAX_TABLE_BYTES};
pub use raw::{RAW_COLOUR_MAGIC, RAW_MAGIC};
pub use rough::{
    DiffuseFactor, DiffuseFactors, FactorDirection, FactorSample, RoughSpecular, Seed,
};
pub use spec::{
    BuildReport, DEFAULT_MAX_BISECTIONS, DEFAULT_START_NODES, DEFAULT_TOLERANCE,
    DEFAULT_WAVELENGTH_RANGE_NM, ErrorCheck, MAX_NODES, MAX_VALUES, MIN_TOLERANCE, TableGrid,
    TableSpec, UniformAxes, UnresolvedCells, UnresolvedRegion,
};
pub use spectral::{DefinedRange, Plane, SpectralSource, SpectralTable};
pub use thickness::{ThicknessColourReport, ThicknessColourTable, ThicknessColourTableSpec};

use crate::error::{Error, Result};
use crate::recurrence::Response;

/// A quantity a table can hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// Reflectance R = |γ|² (Eq. 5 per polarization).
    Reflectance,
    /// Transmittance T: the power flux into the substrate over the incident flux
    /// ([`Response::transmittance`]; the paper's k_t is this for a transparent substrate, 0 for an
    /// absorbing one).
    Transmittance,
}

/// A polarization state of a tabulated quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Polarization {
    /// s (TE).
    S,
    /// p (TM).
    P,
    /// The mean of s and p (Eq. 5).
    Unpolarized,
}

/// One tabulated function: a quantity in a polarization state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Channel {
    /// Reflectance or transmittance.
    pub quantity: Quantity,
    /// s, p or unpolarized.
    pub polarization: Polarization,
}

impl Channel {
    /// Unpolarized reflectance, the paper's k_r.
    pub const R: Channel = Channel::new(Quantity::Reflectance, Polarization::Unpolarized);
    /// Unpolarized transmittance.
    pub const T: Channel = Channel::new(Quantity::Transmittance, Polarization::Unpolarized);

    /// The channel of `quantity` in `polarization`.
    pub const fn new(quantity: Quantity, polarization: Polarization) -> Self {
        Self {
            quantity,
            polarization,
        }
    }

    /// The channel's value in a response.
    #[inline]
    pub fn of(&self, response: &Response) -> f64 {
        let pair = match self.quantity {
            Quantity::Reflectance => response.reflectance,
            Quantity::Transmittance => response.transmittance,
        };
        match self.polarization {
            Polarization::S => pair.s,
            Polarization::P => pair.p,
            Polarization::Unpolarized => pair.unpolarized(),
        }
    }

    /// A short name: `R`, `R_s`, `R_p`, `T`, `T_s`, `T_p`.
    pub fn name(&self) -> &'static str {
        use Polarization as P;
        use Quantity as Q;
        match (self.quantity, self.polarization) {
            (Q::Reflectance, P::Unpolarized) => "R",
            (Q::Reflectance, P::S) => "R_s",
            (Q::Reflectance, P::P) => "R_p",
            (Q::Transmittance, P::Unpolarized) => "T",
            (Q::Transmittance, P::S) => "T_s",
            (Q::Transmittance, P::P) => "T_p",
        }
    }

    /// The channel named by [`Channel::name`].
    ///
    /// # Errors
    /// [`Error::Parse`] for any other name.
    pub fn from_name(name: &str) -> Result<Self> {
        ALL_CHANNELS
            .iter()
            .copied()
            .find(|c| c.name() == name)
            .ok_or_else(|| Error::Parse {
                message: format!(
                    "unknown table channel '{name}' (expected one of R, R_s, R_p, T, T_s, T_p)"
                ),
            })
    }
}

const ALL_CHANNELS: [Channel; 6] = [
    Channel::R,
    Channel::new(Quantity::Reflectance, Polarization::S),
    Channel::new(Quantity::Reflectance, Polarization::P),
    Channel::T,
    Channel::new(Quantity::Transmittance, Polarization::S),
    Channel::new(Quantity::Transmittance, Polarization::P),
];

/// The angular coordinate in which a table's angle nodes are spaced (uniformly, or by bisection).
///
/// Every lookup takes cos θ₀; the table maps it to this coordinate. `docs/tables.md` has the
/// measurement behind the default.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum AngleParam {
    /// u = cos θ₀ (the default: no conversion at lookup).
    #[default]
    CosTheta,
    /// u = θ₀ in radians (an `acos` per lookup).
    Theta,
    /// u = sin θ₀ (a square root per lookup).
    SinTheta,
    /// u = sin² θ₀ = (1 − cos θ₀)(1 + cos θ₀).
    SinSquared,
}

impl AngleParam {
    /// The coordinate of cos θ₀ ∈ [0, 1] (callers clamp first).
    #[inline(always)]
    pub fn from_cos(self, cos_theta: f64) -> f64 {
        match self {
            AngleParam::CosTheta => cos_theta,
            AngleParam::Theta => cos_theta.acos(),
            AngleParam::SinTheta => ((1.0 - cos_theta) * (1.0 + cos_theta)).sqrt(),
            AngleParam::SinSquared => (1.0 - cos_theta) * (1.0 + cos_theta),
        }
    }

    /// cos θ₀ at coordinate `u` (the inverse of [`AngleParam::from_cos`]).
    pub fn to_cos(self, u: f64) -> f64 {
        match self {
            AngleParam::CosTheta => u,
            AngleParam::Theta => u.cos(),
            AngleParam::SinTheta => (1.0 - u * u).max(0.0).sqrt(),
            AngleParam::SinSquared => (1.0 - u).max(0.0).sqrt(),
        }
        .clamp(0.0, 1.0)
    }

    /// The coordinate of an angle in degrees.
    pub fn from_degrees(self, angle_deg: f64) -> f64 {
        match self {
            AngleParam::Theta => angle_deg.to_radians(),
            _ => self.from_cos(crate::cos_from_degrees(angle_deg).clamp(0.0, 1.0)),
        }
    }

    /// A short name (`cos_theta`, `theta`, `sin_theta`, `sin2_theta`).
    pub fn name(self) -> &'static str {
        match self {
            AngleParam::CosTheta => "cos_theta",
            AngleParam::Theta => "theta",
            AngleParam::SinTheta => "sin_theta",
            AngleParam::SinSquared => "sin2_theta",
        }
    }

    /// The parameter named by [`AngleParam::name`].
    ///
    /// # Errors
    /// [`Error::Parse`] for any other name.
    pub fn from_name(name: &str) -> Result<Self> {
        [
            AngleParam::CosTheta,
            AngleParam::Theta,
            AngleParam::SinTheta,
            AngleParam::SinSquared,
        ]
        .into_iter()
        .find(|p| p.name() == name)
        .ok_or_else(|| Error::Parse {
            message: format!(
                "unknown angle parameter '{name}' (expected cos_theta, theta, sin_theta or sin2_theta)"
            ),
        })
    }

    /// Whether the coordinate decreases as θ₀ grows (only cos θ₀ does).
    pub(crate) fn decreasing_in_angle(self) -> bool {
        matches!(self, AngleParam::CosTheta)
    }
}

/// The storage precision of a table's values (f32 or f64), sealed.
pub trait TableValue:
    Copy + PartialEq + core::fmt::Debug + Default + Send + Sync + 'static + sealed::Sealed
{
    /// `f32` or `f64`.
    const NAME: &'static str;
    /// Bytes per value.
    const BYTES: usize;
    /// The value nearest `x`.
    fn from_f64(x: f64) -> Self;
    /// The value as f64.
    fn to_f64(self) -> f64;
    /// Bilinear interpolation of `[v00, v01, v10, v11]` (first index along the first axis) at
    /// fractions `ta`, `tw` ∈ [0, 1]; exact at the corners.
    fn bilerp(v: [Self; 4], ta: f64, tw: f64) -> Self;
    /// Linear interpolation between `a` and `b`; exact at t = 0 and t = 1.
    fn lerp(a: Self, b: Self, t: f64) -> Self;
    /// Little-endian bytes appended to `out`.
    fn put_le(self, out: &mut Vec<u8>);
    /// The value from little-endian bytes (`bytes.len() == BYTES`).
    fn get_le(bytes: &[u8]) -> Self;
}

/// `out[j] = lerp(values[i·n + j], values[(i + 1)·n + j], t)` with n = `out.len()`: rows `i` and
/// `i + 1` of a row-major array, interpolated (spectrum and band lookups).
#[inline]
pub(crate) fn lerp_rows<T: TableValue>(values: &[T], i: usize, t: f64, out: &mut [T]) {
    let n = out.len();
    let (lo, hi) = values[i * n..(i + 2) * n].split_at(n);
    for ((o, &a), &b) in out.iter_mut().zip(lo).zip(hi) {
        *o = T::lerp(a, b, t);
    }
}

mod sealed {
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    pub trait Sealed: super::gather::Gather {}
    #[cfg(not(all(target_arch = "x86_64", feature = "std")))]
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for f64 {}
}

macro_rules! table_value {
    ($t:ty, $n:literal) => {
        impl TableValue for $t {
            const NAME: &'static str = stringify!($t);
            const BYTES: usize = $n;
            #[inline(always)]
            fn from_f64(x: f64) -> Self {
                x as $t
            }
            #[inline(always)]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn bilerp(v: [Self; 4], ta: f64, tw: f64) -> Self {
                let (ta, tw) = (ta as $t, tw as $t);
                let (sa, sw) = (1.0 - ta, 1.0 - tw);
                let lo = v[0] * sw + v[1] * tw;
                let hi = v[2] * sw + v[3] * tw;
                lo * sa + hi * ta
            }
            #[inline(always)]
            fn lerp(a: Self, b: Self, t: f64) -> Self {
                let t = t as $t;
                a * (1.0 - t) + b * t
            }
            fn put_le(self, out: &mut Vec<u8>) {
                out.extend_from_slice(&self.to_le_bytes());
            }
            fn get_le(bytes: &[u8]) -> Self {
                let mut b = [0u8; $n];
                b.copy_from_slice(bytes);
                <$t>::from_le_bytes(b)
            }
        }
    };
}
table_value!(f32, 4);
table_value!(f64, 8);
