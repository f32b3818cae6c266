//! The band table: band-averaged R or T of every wavelength bin against incidence — the table for a
//! spectral renderer that works in fixed bins.
//!
//! A point-sampled spectral table aliases on thick films, whose fringes can be narrower than its
//! wavelength spacing. A [`BandPlan`] (the colour module's band averaging) chooses enough
//! sub-samples per bin from the film's optical path difference, so its bin means do not alias. The
//! band table stores those means at the nodes of a uniform cos θ₀ axis (the coordinate chosen for
//! spectral tables, `docs/tables.md`) as f32, node after node, and interpolates linearly in cos θ₀:
//! a lookup is one cell search and a lerp of two contiguous rows, whatever the number of bins.
//!
//! The build measures its error at every cell midpoint against the direct bin means (what
//! [`BandReport`] holds). The bin means are only as good as the plan's sub-sampling: near grazing
//! incidence a thick film's fringes sharpen, and per-bin accuracy there wants more sub-samples per
//! period than the default ([`crate::colour::BandOptions`]; measured in `docs/tables.md`).

use super::axis::Axis;
use super::colour::{check_angles, cos_of};
use super::{Channel, MAX_VALUES};
use crate::colour::{BandPlan, Bins};
use crate::error::{Error, Result};
use crate::prelude::*;
use crate::recurrence::Response;

/// What a band table covers and how finely.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandTableSpec {
    /// The quantity and polarization tabulated.
    pub channel: Channel,
    /// Incidence angle range in degrees, within [0, 90], min < max.
    pub angle_range_deg: (f64, f64),
    /// Angle nodes (≥ 2).
    pub angle_nodes: usize,
}

impl BandTableSpec {
    /// `channel` over 0–90° at `angle_nodes` nodes.
    pub fn new(channel: Channel, angle_nodes: usize) -> Self {
        Self {
            channel,
            angle_range_deg: (0.0, 90.0),
            angle_nodes,
        }
    }

    /// The same spec over another angle range (degrees).
    pub fn with_angle_range_deg(mut self, min_deg: f64, max_deg: f64) -> Self {
        self.angle_range_deg = (min_deg, max_deg);
        self
    }

    fn validate(&self, bins: usize) -> Result<()> {
        check_angles("band table spec", self.angle_range_deg, self.angle_nodes)?;
        if self.angle_nodes.saturating_mul(bins) > MAX_VALUES {
            return Err(Error::InvalidParameter {
                what: "band table spec angle_nodes".into(),
                reason: format!(
                    "{} nodes × {bins} bins exceeds {MAX_VALUES} values",
                    self.angle_nodes
                ),
            });
        }
        Ok(())
    }
}

/// What a band-table build measured at its cell midpoints.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BandReport {
    /// Angle nodes.
    pub angle_nodes: usize,
    /// Largest |table − direct bin mean| over every bin at every cell midpoint.
    pub max_abs_error: f64,
    /// Band evaluations made (one per node and per midpoint, every bin each).
    pub evaluations: usize,
}

/// Band-averaged R or T per wavelength bin against cos θ₀ (see the module docs).
///
/// # Edge cases
/// As for the other tables: cos θ₀ is clamped to the table's range (within [0, 1]), NaN is treated
/// as 0 (the largest angle of the table); lookups never fail and never return NaN. At a node the
/// lookup returns the stored bin means exactly.
#[derive(Debug, Clone, PartialEq)]
pub struct BandTable {
    channel: Channel,
    axis: Axis,
    bins: Bins,
    /// `bins` values per angle node.
    values: Vec<f32>,
    report: BandReport,
}

impl BandTable {
    /// Tabulates the bin means of `plan` (which fixes the stack, the bins and their sub-samples).
    ///
    /// ```
    /// # use multifilm::{Layer, Material, Stack};
    /// use multifilm::colour::{BandOptions, BandPlan, Bins};
    /// use multifilm::table::{BandTable, BandTableSpec, Channel};
    /// // A 20 µm film: fringes about 5 nm apart, narrower than a 10 nm bin.
    /// let film = Layer::new(Material::constant(1.5, 0.0)?, 20_000.0);
    /// let stack = Stack::with_ambient_index(1.0, vec![film], Material::constant(1.0, 0.0)?)?;
    /// let plan = BandPlan::new(&stack, Bins::uniform(400.0, 700.0, 30)?, BandOptions::default())?;
    /// let table = BandTable::build(&plan, &BandTableSpec::new(Channel::R, 46))?;
    /// let mut bins = vec![0f32; table.bins()];
    /// table.lookup_into(0.9, &mut bins);
    /// let direct = plan.bin_mean(12, 0.9, |r| r.r());
    /// assert!((bins[12] as f64 - direct).abs() <= table.report().max_abs_error + 1e-3);
    /// # Ok::<(), multifilm::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an invalid spec.
    pub fn build(plan: &BandPlan, spec: &BandTableSpec) -> Result<Self> {
        let bins = plan.len();
        spec.validate(bins)?;
        let axis = Axis::uniform(
            cos_of(spec.angle_range_deg.1),
            cos_of(spec.angle_range_deg.0),
            spec.angle_nodes,
        );
        let mut responses = vec![Response::default(); bins];
        let mut values = Vec::with_capacity(bins * spec.angle_nodes);
        for &c in axis.nodes() {
            plan.evaluate_into(c, &mut responses);
            values.extend(responses.iter().map(|r| spec.channel.of(r) as f32));
        }
        let mut table = Self {
            channel: spec.channel,
            axis,
            bins: plan.bins().clone(),
            values,
            report: BandReport::default(),
        };
        let mut looked_up = vec![0f32; bins];
        let mut max_abs_error = 0.0f64;
        let mids: Vec<f64> = table
            .axis
            .nodes()
            .windows(2)
            .map(|w| 0.5 * (w[0] + w[1]))
            .collect();
        for &c in &mids {
            plan.evaluate_into(c, &mut responses);
            table.lookup_into(c, &mut looked_up);
            for (r, &l) in responses.iter().zip(&looked_up) {
                max_abs_error = max_abs_error.max((spec.channel.of(r) - l as f64).abs());
            }
        }
        table.report = BandReport {
            angle_nodes: spec.angle_nodes,
            max_abs_error,
            evaluations: spec.angle_nodes + mids.len(),
        };
        Ok(table)
    }

    /// Every bin's value at incidence `cos_theta` into `out` (bin order of the plan), interpolated
    /// linearly in cos θ₀. Never fails (see the edge cases); does not allocate.
    ///
    /// # Panics
    /// If `out.len() != self.bins()`.
    #[inline]
    pub fn lookup_into(&self, cos_theta: f64, out: &mut [f32]) {
        assert_eq!(out.len(), self.bins.len(), "one output per bin");
        let (i, t) = self.axis.locator().locate_uniform(cos_theta);
        super::lerp_rows(&self.values, i, t, out);
    }

    /// The channel tabulated.
    pub fn channel(&self) -> Channel {
        self.channel
    }

    /// The number of bins.
    pub fn bins(&self) -> usize {
        self.bins.len()
    }

    /// The bin edges (those of the plan the table was built from).
    pub fn bin_edges_nm(&self) -> &[f64] {
        self.bins.edges_nm()
    }

    /// The cos θ₀ axis.
    pub fn axis(&self) -> &Axis {
        &self.axis
    }

    /// The stored values: `bins()` per angle node, nodes in increasing cos θ₀.
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// What the build measured.
    pub fn report(&self) -> &BandReport {
        &self.report
    }

    /// Bytes held (values, axis and bin edges).
    pub fn bytes(&self) -> usize {
        self.values.len() * 4 + self.axis.bytes() + 8 * self.bins.edges_nm().len()
    }

    /// Assembles a table from its parts (used by loading; the caller has checked the sizes).
    #[cfg_attr(not(feature = "serde"), allow(dead_code))]
    pub(crate) fn from_parts(
        channel: Channel,
        axis: Axis,
        bins: Bins,
        values: Vec<f32>,
        report: BandReport,
    ) -> Self {
        Self {
            channel,
            axis,
            bins,
            values,
            report,
        }
    }
}
