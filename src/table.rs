//! Precomputed tables of reflectance and transmittance for renderers (the paper's Sec. 5).
//!
//! H. Hirayama, K. Kaneda, H. Yamashita, Y. Monden, *An Accurate Illumination Model for Objects
//! Coated with Multilayer Films*, Eurographics 2000, Sec. 5: the renderer pre-calculates composite
//! reflectances and transmittances "for each sampled incident angle and wave length" and
//! interpolates them linearly at render time. This module offers that, with the error known:
//!
//! - [`SpectralTable`]: R and T (s, p, unpolarized, only the channels a [`TableSpec`] asks for)
//!   on a grid over incidence and wavelength, bilinear interpolation, lookups that clamp and never
//!   fail;
//! - error-controlled builds ([`TableSpec::tolerance`]): the grid is refined per axis, by
//!   bisection where the interpolation error at points between the nodes exceeds the tolerance,
//!   and the chosen grid and the error checked are reported in a [`BuildReport`];
//! - save and load (feature `serde`) and a raw little-endian f32 export for GPU textures
//!   (`docs/tables.md` documents the layout).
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
//! let spec = TableSpec::reflectance().with_nodes(64, 161);
//! let table: SpectralTable = SpectralTable::build(&stack, &spec)?;
//! let r = table.plane(Channel::R)?;
//! let direct = stack.sample(550.0)?.evaluate(0.8).r();
//! assert!((r.lookup(0.8, 550.0) as f64 - direct).abs() < 2e-3);
//! # Ok::<(), multifilm::Error>(())
//! ```

mod adaptive;
#[cfg(not(feature = "std"))]
use crate::float::{FloatFuncs, Sqrt};
use crate::prelude::*;
pub use adaptive::SAFETY;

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
mod spectral;

pub use axis::Axis;
pub use band::{BandReport, BandTable, BandTableSpec};
pub use colour::{ColourReport, ColourSample, ColourTable, ColourTableSpec};
#[cfg(feature = "serde")]
pub use io::{FORMAT_NAME, FORMAT_VERSION, MAX_TABLE_BYTES};
pub use raw::{RAW_COLOUR_MAGIC, RAW_MAGIC};
pub use rough::{DiffuseFactor, DiffuseFactors, FactorSample, RoughSpecular, Seed, Side};
pub use spectral::{Plane, SpectralSource, SpectralTable};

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

/// What a scene needs from a table: which channels, over which ranges, how finely.
///
/// "Only what a scene needs": the table holds exactly [`TableSpec::channels`] over the given
/// ranges, nothing else.
#[derive(Debug, Clone, PartialEq)]
pub struct TableSpec {
    /// The tabulated channels (at least one, no duplicates).
    pub channels: Vec<Channel>,
    /// Vacuum wavelength range in nm, `(min, max)` with min < max.
    pub wavelength_range_nm: (f64, f64),
    /// Wavelength nodes (≥ 2): the grid for a fixed build, the starting grid of an
    /// error-controlled one.
    pub wavelength_nodes: usize,
    /// Incidence angle range in degrees in the ambient medium, within [0, 90], min < max.
    pub angle_range_deg: (f64, f64),
    /// Angle nodes (≥ 2), as for wavelengths.
    pub angle_nodes: usize,
    /// The angular coordinate the nodes are spaced in.
    pub angle_param: AngleParam,
    /// `Some(tol)`: refine until the interpolation error of every channel, checked between the
    /// nodes, is at most `tol` (an absolute error in R or T). `None`: a fixed uniform grid.
    pub tolerance: Option<f64>,
    /// Whether a fixed build also measures its interpolation error (error-controlled builds
    /// always do).
    pub error_check: ErrorCheck,
}

/// Whether a fixed-grid build measures its own interpolation error.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ErrorCheck {
    /// No check (the fastest build; [`BuildReport::max_error_checked`] is `None`).
    #[default]
    Skip,
    /// Evaluate the stack at every cell's edge midpoints, centre and one pseudo-random point and
    /// report the largest |table − direct| over all channels.
    BetweenNodes,
}

impl TableSpec {
    /// Unpolarized reflectance over 380–780 nm (81 nodes) and 0–90° (91 nodes, cos θ₀ spacing),
    /// a fixed grid.
    pub fn reflectance() -> Self {
        Self {
            channels: vec![Channel::R],
            wavelength_range_nm: (380.0, 780.0),
            wavelength_nodes: 81,
            angle_range_deg: (0.0, 90.0),
            angle_nodes: 91,
            angle_param: AngleParam::CosTheta,
            tolerance: None,
            error_check: ErrorCheck::Skip,
        }
    }

    /// The same spec with other channels.
    pub fn with_channels(mut self, channels: &[Channel]) -> Self {
        self.channels = channels.to_vec();
        self
    }

    /// The same spec with `angle_nodes` × `wavelength_nodes` nodes.
    pub fn with_nodes(mut self, angle_nodes: usize, wavelength_nodes: usize) -> Self {
        self.angle_nodes = angle_nodes;
        self.wavelength_nodes = wavelength_nodes;
        self
    }

    /// The same spec over another wavelength range.
    pub fn with_wavelength_range_nm(mut self, min_nm: f64, max_nm: f64) -> Self {
        self.wavelength_range_nm = (min_nm, max_nm);
        self
    }

    /// The same spec over another angle range (degrees).
    pub fn with_angle_range_deg(mut self, min_deg: f64, max_deg: f64) -> Self {
        self.angle_range_deg = (min_deg, max_deg);
        self
    }

    /// The same spec with another angular coordinate.
    pub fn with_angle_param(mut self, param: AngleParam) -> Self {
        self.angle_param = param;
        self
    }

    /// The same spec as an error-controlled build meeting `tolerance` (max |ΔR|, |ΔT|).
    pub fn with_tolerance(mut self, tolerance: f64) -> Self {
        self.tolerance = Some(tolerance);
        self
    }

    /// The same spec with a fixed build that measures its error.
    pub fn with_error_check(mut self, check: ErrorCheck) -> Self {
        self.error_check = check;
        self
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the field and the value.
    pub fn validate(&self) -> Result<()> {
        let bad = |what: &str, reason: String| {
            Err(Error::InvalidParameter {
                what: format!("table spec {what}"),
                reason,
            })
        };
        if self.channels.is_empty() {
            return bad("channels", "at least one channel is needed".into());
        }
        for (i, c) in self.channels.iter().enumerate() {
            if self.channels[..i].contains(c) {
                return bad("channels", format!("{} is listed twice", c.name()));
            }
        }
        let (w0, w1) = self.wavelength_range_nm;
        if !(w0.is_finite() && w1.is_finite() && w0 > 0.0 && w0 < w1) {
            return bad(
                "wavelength_range_nm",
                format!("({w0}, {w1}) must be finite with 0 < min < max"),
            );
        }
        let (a0, a1) = self.angle_range_deg;
        if !(a0.is_finite() && a1.is_finite() && a0 >= 0.0 && a1 <= 90.0 && a0 < a1) {
            return bad(
                "angle_range_deg",
                format!("({a0}, {a1}) must satisfy 0 <= min < max <= 90"),
            );
        }
        for (what, n) in [
            ("wavelength_nodes", self.wavelength_nodes),
            ("angle_nodes", self.angle_nodes),
        ] {
            if !(2..=MAX_NODES).contains(&n) {
                return bad(what, format!("{n} must be in 2..={MAX_NODES}"));
            }
        }
        if self.angle_nodes * self.wavelength_nodes > MAX_VALUES {
            return bad(
                "nodes",
                format!(
                    "{} × {} exceeds {MAX_VALUES} nodes",
                    self.angle_nodes, self.wavelength_nodes
                ),
            );
        }
        if let Some(t) = self.tolerance {
            if !(t.is_finite() && t >= MIN_TOLERANCE) {
                return bad(
                    "tolerance",
                    format!("{t} must be finite and >= {MIN_TOLERANCE}"),
                );
            }
        }
        Ok(())
    }

    /// The angle range as an increasing coordinate range.
    pub(crate) fn angle_coordinate_range(&self) -> (f64, f64) {
        let a = self.angle_param.from_degrees(self.angle_range_deg.0);
        let b = self.angle_param.from_degrees(self.angle_range_deg.1);
        if self.angle_param.decreasing_in_angle() {
            (b, a)
        } else {
            (a, b)
        }
    }
}

/// The most nodes on one axis.
pub const MAX_NODES: usize = 1 << 16;
/// The most nodes in one table (per channel).
pub const MAX_VALUES: usize = 1 << 24;
/// The smallest tolerance an error-controlled build accepts (f32 storage resolves ~6e-8).
pub const MIN_TOLERANCE: f64 = 1e-6;

/// What a build did: the grid it chose and the error it measured.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BuildReport {
    /// Nodes on the angle axis.
    pub angle_nodes: usize,
    /// Nodes on the wavelength axis.
    pub wavelength_nodes: usize,
    /// Whether each axis ended up uniform.
    pub uniform_axes: (bool, bool),
    /// The tolerance asked for, if any.
    pub tolerance: Option<f64>,
    /// The largest |table − direct| over all channels at the check points, if checked.
    pub max_error_checked: Option<f64>,
    /// How many points between nodes were checked.
    pub check_points: usize,
    /// Direct evaluations of the stack the build made (nodes and checks).
    pub evaluations: usize,
    /// Refinement passes (1 for a fixed build).
    pub passes: usize,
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
