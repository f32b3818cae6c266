//! What a spectral table holds and how it is built ([`TableSpec`], [`TableGrid`]), and what the
//! build reports ([`BuildReport`]).

use super::{AngleParam, Channel};
use crate::error::{Error, Result};
use crate::prelude::*;

/// The wavelength range of a table whose grid names none: 360–830 nm (the CIE tables' range, and
/// where a spectral renderer draws its hero wavelengths), narrowed to the range the stack's
/// materials cover where that is narrower (the report says so: [`BuildReport::range_note`]).
pub const DEFAULT_WAVELENGTH_RANGE_NM: (f64, f64) = (360.0, 830.0);
/// The tolerance of the default grid: max |ΔR| (or |ΔT|) ≤ 10⁻² at every point of the table
/// outside [`BuildReport::unresolved`].
pub const DEFAULT_TOLERANCE: f64 = 1e-2;
/// The starting grid of the default build (angle × wavelength nodes).
pub const DEFAULT_START_NODES: (usize, usize) = (17, 33);
/// How often the default build may bisect a starting cell along each axis: its finest cells are
/// 1/2¹⁰ of the starting ones (cos θ₀ steps of 6·10⁻⁵, wavelength steps of 0.014 nm on the
/// default range).
pub const DEFAULT_MAX_BISECTIONS: u32 = 10;

/// The most nodes on one axis.
pub const MAX_NODES: usize = 1 << 16;
/// The most nodes in one table (per channel).
pub const MAX_VALUES: usize = 1 << 24;
/// The smallest tolerance an error-controlled build accepts (f32 storage resolves ~6e-8).
pub const MIN_TOLERANCE: f64 = 1e-6;

/// How a table's nodes are placed: the ranges, the node counts, and whether the grid is fixed or
/// refined until it meets a tolerance. [`TableGrid::default`] is the error-controlled build at
/// 10⁻² over the default wavelength range.
#[derive(Debug, Clone, PartialEq)]
pub struct TableGrid {
    /// Vacuum wavelength range in nm, `(min, max)` with min < max; `None` for
    /// [`DEFAULT_WAVELENGTH_RANGE_NM`] narrowed to the stack's materials.
    pub wavelength_range_nm: Option<(f64, f64)>,
    /// Wavelength nodes (≥ 2): the grid of a fixed build, the starting grid of an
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
    /// Error-controlled builds: the most bisections of a starting cell along each axis (at most
    /// 30; the index map of an axis is also limited to 2²⁰ entries).
    pub max_bisections: u32,
    /// Error-controlled builds: what to do with cells that still miss the tolerance at the
    /// finest width allowed.
    pub unresolved: UnresolvedCells,
    /// Whether a fixed build also measures its interpolation error (error-controlled builds
    /// always do).
    pub error_check: ErrorCheck,
}

/// What an error-controlled build does when cells at the finest width it may make still miss the
/// tolerance (where the function is discontinuous or has an infinite slope, e.g. the reflectance
/// of a lossless free-standing film at grazing incidence: `docs/tables.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum UnresolvedCells {
    /// Fail with an [`Error::InvalidParameter`] naming the limit reached.
    Fail,
    /// Finish, and report the region of those cells in [`BuildReport::unresolved`] (the default
    /// grid's choice: the tolerance then holds everywhere outside that region).
    #[default]
    Report,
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

impl Default for TableGrid {
    /// The default grid: error-controlled to max |ΔR| ≤ [`DEFAULT_TOLERANCE`] over 0–90° and the
    /// default wavelength range, refined from [`DEFAULT_START_NODES`], cells that cannot be
    /// resolved reported (see [`UnresolvedCells::Report`]).
    fn default() -> Self {
        Self {
            wavelength_range_nm: None,
            wavelength_nodes: DEFAULT_START_NODES.1,
            angle_range_deg: (0.0, 90.0),
            angle_nodes: DEFAULT_START_NODES.0,
            angle_param: AngleParam::CosTheta,
            tolerance: Some(DEFAULT_TOLERANCE),
            max_bisections: DEFAULT_MAX_BISECTIONS,
            unresolved: UnresolvedCells::Report,
            error_check: ErrorCheck::Skip,
        }
    }
}

/// The builder methods of [`TableGrid`], also offered by [`TableSpec`] (which forwards them to
/// its grid).
macro_rules! grid_builders {
    ($($grid:ident)?) => {
        /// The same, as a fixed uniform grid of `angle_nodes` × `wavelength_nodes` nodes (no
        /// tolerance).
        pub fn with_uniform_nodes(mut self, angle_nodes: usize, wavelength_nodes: usize) -> Self {
            self$(.$grid)?.angle_nodes = angle_nodes;
            self$(.$grid)?.wavelength_nodes = wavelength_nodes;
            self$(.$grid)?.tolerance = None;
            self
        }

        /// The same, error-controlled to `tolerance` (max |ΔR|, |ΔT|).
        pub fn with_tolerance(mut self, tolerance: f64) -> Self {
            self$(.$grid)?.tolerance = Some(tolerance);
            self
        }

        /// The same with another starting grid for the refinement (or grid of a fixed build).
        pub fn with_start_nodes(mut self, angle_nodes: usize, wavelength_nodes: usize) -> Self {
            self$(.$grid)?.angle_nodes = angle_nodes;
            self$(.$grid)?.wavelength_nodes = wavelength_nodes;
            self
        }

        /// The same over the wavelength range `min_nm`–`max_nm`.
        pub fn with_wavelength_range_nm(mut self, min_nm: f64, max_nm: f64) -> Self {
            self$(.$grid)?.wavelength_range_nm = Some((min_nm, max_nm));
            self
        }

        /// The same over another angle range (degrees).
        pub fn with_angle_range_deg(mut self, min_deg: f64, max_deg: f64) -> Self {
            self$(.$grid)?.angle_range_deg = (min_deg, max_deg);
            self
        }

        /// The same with another angular coordinate.
        pub fn with_angle_param(mut self, param: AngleParam) -> Self {
            self$(.$grid)?.angle_param = param;
            self
        }

        /// The same with another bisection limit (see [`TableGrid::max_bisections`]).
        pub fn with_max_bisections(mut self, max_bisections: u32) -> Self {
            self$(.$grid)?.max_bisections = max_bisections;
            self
        }

        /// The same with another policy for unresolved cells.
        pub fn with_unresolved(mut self, unresolved: UnresolvedCells) -> Self {
            self$(.$grid)?.unresolved = unresolved;
            self
        }

        /// The same, a fixed build measuring its error or not.
        pub fn with_error_check(mut self, check: ErrorCheck) -> Self {
            self$(.$grid)?.error_check = check;
            self
        }
    };
}

/// The largest number of bisections an axis may make.
pub(crate) const MAX_LEVELS: u32 = 30;

impl TableGrid {
    grid_builders!();

    /// Checks every field (`what` names the spec in the errors).
    pub(crate) fn validate(&self, what: &str) -> Result<()> {
        let bad = |field: &str, reason: String| {
            Err(Error::InvalidParameter {
                what: format!("{what} {field}"),
                reason,
            })
        };
        if let Some((w0, w1)) = self.wavelength_range_nm {
            if !(w0.is_finite() && w1.is_finite() && w0 > 0.0 && w0 < w1) {
                return bad(
                    "wavelength_range_nm",
                    format!("({w0}, {w1}) must be finite with 0 < min < max"),
                );
            }
        }
        let (a0, a1) = self.angle_range_deg;
        if !(a0.is_finite() && a1.is_finite() && a0 >= 0.0 && a1 <= 90.0 && a0 < a1) {
            return bad(
                "angle_range_deg",
                format!("({a0}, {a1}) must satisfy 0 <= min < max <= 90"),
            );
        }
        for (field, n) in [
            ("wavelength_nodes", self.wavelength_nodes),
            ("angle_nodes", self.angle_nodes),
        ] {
            if !(2..=MAX_NODES).contains(&n) {
                return bad(field, format!("{n} must be in 2..={MAX_NODES}"));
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
        if self.max_bisections > MAX_LEVELS {
            return bad(
                "max_bisections",
                format!("{} must be at most {MAX_LEVELS}", self.max_bisections),
            );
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

/// What a scene needs from a spectral table: which channels ([`TableSpec::channels`], nothing
/// else is tabulated) on which grid ([`TableSpec::grid`]).
///
/// The constructors name what they tabulate: [`TableSpec::reflectance`] (R),
/// [`TableSpec::transmittance`] (T), [`TableSpec::reflectance_and_transmittance`] (R and T),
/// [`TableSpec::new`] (any channels); all on the default grid ([`TableGrid::default`]), which
/// the builder methods change.
#[derive(Debug, Clone, PartialEq)]
pub struct TableSpec {
    /// The tabulated channels (at least one, no duplicates).
    pub channels: Vec<Channel>,
    /// Where the nodes go.
    pub grid: TableGrid,
}

impl TableSpec {
    /// `channels` on the default grid.
    pub fn new(channels: &[Channel]) -> Self {
        Self {
            channels: channels.to_vec(),
            grid: TableGrid::default(),
        }
    }

    /// Unpolarized reflectance R only, on the default grid (for a rough stack's
    /// [`super::RoughSpecular`] source: its specular k_r).
    pub fn reflectance() -> Self {
        Self::new(&[Channel::R])
    }

    /// Unpolarized transmittance T only, on the default grid.
    pub fn transmittance() -> Self {
        Self::new(&[Channel::T])
    }

    /// Unpolarized R and T, on the default grid.
    pub fn reflectance_and_transmittance() -> Self {
        Self::new(&[Channel::R, Channel::T])
    }

    /// The same grid with other channels.
    pub fn with_channels(mut self, channels: &[Channel]) -> Self {
        self.channels = channels.to_vec();
        self
    }

    /// The same channels on `grid`.
    pub fn with_grid(mut self, grid: TableGrid) -> Self {
        self.grid = grid;
        self
    }

    grid_builders!(grid);

    /// Checks every field.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the field and the value.
    pub fn validate(&self) -> Result<()> {
        let bad = |reason: String| {
            Err(Error::InvalidParameter {
                what: "table spec channels".into(),
                reason,
            })
        };
        if self.channels.is_empty() {
            return bad("at least one channel is needed".into());
        }
        for (i, c) in self.channels.iter().enumerate() {
            if self.channels[..i].contains(c) {
                return bad(format!("{} is listed twice", c.name()));
            }
        }
        self.grid.validate("table spec")
    }
}

/// What a build did: the grid it chose and the error it measured.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BuildReport {
    /// Nodes on the angle axis.
    pub angle_nodes: usize,
    /// Nodes on the wavelength axis.
    pub wavelength_nodes: usize,
    /// Whether each axis ended up uniform.
    pub uniform_axes: UniformAxes,
    /// The tolerance asked for, if any.
    pub tolerance: Option<f64>,
    /// The largest |table − direct| over all channels at the check points, if checked (points in
    /// [`BuildReport::unresolved`] included).
    pub max_error_checked: Option<f64>,
    /// How many points between nodes were checked (in the last pass).
    pub check_points: usize,
    /// Direct evaluations of the source the build made (nodes and checks, all passes).
    pub evaluations: usize,
    /// Refinement passes (1 for a fixed build).
    pub passes: usize,
    /// Where the default wavelength range was narrowed to the materials' range, how and why.
    pub range_note: Option<String>,
    /// Error-controlled builds with [`UnresolvedCells::Report`]: the region of the check points
    /// that still missed the tolerance at the finest cells allowed (`None`: the tolerance was met
    /// at every check point).
    pub unresolved: Option<UnresolvedRegion>,
}

/// Whether each axis of a table is uniform.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct UniformAxes {
    /// The angle axis.
    pub angle: bool,
    /// The wavelength axis.
    pub wavelength: bool,
}

/// The cells an error-controlled build could not bring within its tolerance: the smallest
/// (cos θ₀, λ) box holding all of them. Outside it the tolerance holds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UnresolvedRegion {
    /// Check points beyond the refinement target in those cells.
    pub points: usize,
    /// The largest error found at them.
    pub max_error: f64,
    /// The smallest cos θ₀ of the box.
    pub cos_theta_min: f64,
    /// The largest cos θ₀ of the box.
    pub cos_theta_max: f64,
    /// The shortest wavelength of the box, nm.
    pub wavelength_min_nm: f64,
    /// The longest wavelength of the box, nm.
    pub wavelength_max_nm: f64,
}
