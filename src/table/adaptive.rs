//! Error-controlled builds: per-axis bisection until the interpolation error between the nodes
//! meets a tolerance, and the error check itself.
//!
//! # The check
//! For every cell (angle interval i × wavelength interval j) the stack is evaluated directly at
//! - the angle midpoint of each wavelength node (the error of interpolating along angle),
//! - the wavelength midpoint of each angle node (along wavelength),
//! - the cell centre and one pseudo-random point inside the cell (per check a new sequence),
//!
//! and compared with the table's own lookup (so f32 rounding is included). The largest
//! |table − direct| over all channels is the error the build reports.
//!
//! # The refinement
//! A pass splits (bisects) every angle interval whose angle-midpoint error exceeds the target,
//! every wavelength interval whose wavelength-midpoint error exceeds it, and, for a cell whose
//! centre or random point exceeds it with neither interval marked, the interval of the two with
//! the larger midpoint error. Because only bisection is used, every width is the starting width
//! over a power of two, and the axis keeps a constant-time lookup (see [`super::Axis`]). The
//! target is [`SAFETY`] × the tolerance, so that points the check never saw also stay within the
//! tolerance (tested on independent random points in `tests/table.rs`).

use super::axis::{Axis, MAX_MAP};
use super::{MAX_NODES, MAX_VALUES, SpectralSource, SpectralTable, TableSpec, TableValue};
use crate::error::{Error, Result};
use crate::prelude::*;

/// The refinement aims at this fraction of the tolerance at its check points.
pub const SAFETY: f64 = 0.8;
/// The most refinement passes.
const MAX_PASSES: usize = 40;

/// What one check measured.
pub(crate) struct Check {
    pub max_error: f64,
    pub points: usize,
    /// Largest angle-midpoint error per angle interval.
    angle_cells: Vec<f64>,
    /// Largest wavelength-midpoint error per wavelength interval.
    wavelength_cells: Vec<f64>,
    /// Largest centre / random-point error per cell, angle-major.
    cells: Vec<f64>,
}

/// A small deterministic generator for the check points (splitmix64).
struct SplitMix(u64);

impl SplitMix {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        // In (0, 1): 53 bits, never exactly 0.
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
}

/// Measures the table's interpolation error between its nodes (see the module docs).
pub(crate) fn check<T: TableValue, S: SpectralSource>(
    stack: &S,
    table: &SpectralTable<T>,
    seed: u64,
) -> Result<Check> {
    let channels = table.channels().to_vec();
    let nc = channels.len();
    let param = table.angle_param();
    let ua = table.angle_axis().nodes();
    let wa = table.wavelength_axis().nodes();
    let (na, nw) = (ua.len(), wa.len());
    let mut rng = SplitMix(seed);
    let mut direct = vec![0.0; nc];
    let mut looked = vec![T::default(); nc];
    let mut angle_cells = vec![0.0f64; na - 1];
    let mut wavelength_cells = vec![0.0f64; nw - 1];
    let mut cells = vec![0.0f64; (na - 1) * (nw - 1)];
    let mut points = 0usize;
    let mut error_at = |sample: &S::Sample, u: f64, w: f64| -> f64 {
        let c = param.to_cos(u);
        S::values(sample, c, &channels, &mut direct);
        table.lookup_all(c, w, &mut looked);
        points += 1;
        direct
            .iter()
            .zip(&looked)
            .map(|(d, l)| (d - l.to_f64()).abs())
            .fold(0.0, f64::max)
    };
    let mid_u: Vec<f64> = ua.windows(2).map(|p| 0.5 * (p[0] + p[1])).collect();
    for &w in wa {
        let sample = stack.sample(w)?;
        for (i, &u) in mid_u.iter().enumerate() {
            let e = error_at(&sample, u, w);
            angle_cells[i] = angle_cells[i].max(e);
        }
    }
    for j in 0..nw - 1 {
        let w_mid = 0.5 * (wa[j] + wa[j + 1]);
        let sample = stack.sample(w_mid)?;
        for (i, &u) in ua.iter().enumerate() {
            let e = error_at(&sample, u, w_mid);
            wavelength_cells[j] = wavelength_cells[j].max(e);
            if i + 1 < na {
                let e = error_at(&sample, mid_u[i], w_mid);
                cells[i * (nw - 1) + j] = e;
            }
        }
        let w_rand = wa[j] + (wa[j + 1] - wa[j]) * rng.unit();
        let sample = stack.sample(w_rand)?;
        for i in 0..na - 1 {
            let u = ua[i] + (ua[i + 1] - ua[i]) * rng.unit();
            let e = error_at(&sample, u, w_rand);
            let cell = &mut cells[i * (nw - 1) + j];
            *cell = cell.max(e);
        }
    }
    let max_error = angle_cells
        .iter()
        .chain(&wavelength_cells)
        .chain(&cells)
        .copied()
        .fold(0.0, f64::max);
    Ok(Check {
        max_error,
        points,
        angle_cells,
        wavelength_cells,
        cells,
    })
}

/// One axis under refinement: integer node positions in units of base_step / 2^levels.
struct Refining {
    start: f64,
    base_step: f64,
    levels: u32,
    positions: Vec<u64>,
}

impl Refining {
    fn new(start: f64, end: f64, count: usize) -> Self {
        Self {
            start,
            base_step: (end - start) / (count - 1) as f64,
            levels: 0,
            positions: (0..count as u64).collect(),
        }
    }

    fn axis(&self) -> Axis {
        Axis::dyadic(self.start, self.base_step, self.levels, &self.positions)
    }

    /// Bisects the marked cells; returns false if a limit would be exceeded.
    fn split(&mut self, marked: &[bool]) -> bool {
        let need_finer = self
            .positions
            .windows(2)
            .zip(marked)
            .any(|(w, &m)| m && w[1] - w[0] == 1);
        if need_finer {
            if self.levels >= 30 {
                return false;
            }
            self.levels += 1;
            for p in &mut self.positions {
                *p *= 2;
            }
        }
        let total = *self.positions.last().unwrap_or(&0) as usize;
        let added = marked.iter().filter(|&&m| m).count();
        if total > MAX_MAP || self.positions.len() + added > MAX_NODES {
            return false;
        }
        let mut next = Vec::with_capacity(self.positions.len() + added);
        for (w, &m) in self.positions.windows(2).zip(marked) {
            next.push(w[0]);
            if m {
                next.push(w[0] + (w[1] - w[0]) / 2);
            }
        }
        next.push(total as u64);
        self.positions = next;
        true
    }
}

/// The error-controlled build (the spec has been validated and has a tolerance).
pub(crate) fn build<T: TableValue, S: SpectralSource>(
    stack: &S,
    spec: &TableSpec,
) -> Result<SpectralTable<T>> {
    let tolerance = spec.tolerance.unwrap_or(f64::INFINITY);
    let target = SAFETY * tolerance;
    let (u0, u1) = spec.angle_coordinate_range();
    let (w0, w1) = spec.wavelength_range_nm;
    let mut angle = Refining::new(u0, u1, spec.angle_nodes);
    let mut wavelength = Refining::new(w0, w1, spec.wavelength_nodes);
    let mut evaluations = 0usize;
    // Pass MAX_PASSES + 1 only checks the grid the one before it refined.
    let mut pass = 0;
    loop {
        pass += 1;
        let (mut table, evals) = SpectralTable::<T>::evaluate(
            stack,
            &spec.channels,
            spec.angle_param,
            angle.axis(),
            wavelength.axis(),
        )?;
        evaluations += evals;
        let c = check(stack, &table, 0x7ab1e ^ pass as u64)?;
        evaluations += c.points;
        if c.max_error <= target {
            let report = table.report_mut();
            report.tolerance = Some(tolerance);
            report.max_error_checked = Some(c.max_error);
            report.check_points = c.points;
            report.evaluations = evaluations;
            report.passes = pass;
            return Ok(table);
        }
        if pass > MAX_PASSES {
            return Err(unmet(tolerance, &table, c.max_error));
        }
        let mut mark_a: Vec<bool> = c.angle_cells.iter().map(|&e| e > target).collect();
        let mut mark_w: Vec<bool> = c.wavelength_cells.iter().map(|&e| e > target).collect();
        let nw1 = mark_w.len();
        for (k, &e) in c.cells.iter().enumerate() {
            let (i, j) = (k / nw1, k % nw1);
            if e > target && !mark_a[i] && !mark_w[j] {
                if c.angle_cells[i] >= c.wavelength_cells[j] {
                    mark_a[i] = true;
                } else {
                    mark_w[j] = true;
                }
            }
        }
        let na_next = angle.positions.len() + mark_a.iter().filter(|&&m| m).count();
        let nw_next = wavelength.positions.len() + mark_w.iter().filter(|&&m| m).count();
        if na_next * nw_next > MAX_VALUES || !angle.split(&mark_a) || !wavelength.split(&mark_w) {
            return Err(unmet(tolerance, &table, c.max_error));
        }
    }
}

fn unmet<T: TableValue>(tolerance: f64, table: &SpectralTable<T>, error: f64) -> Error {
    Error::InvalidParameter {
        what: "table spec tolerance".into(),
        reason: format!(
            "{tolerance} could not be met within the node limits: stopped at {} × {} nodes with error {error:.3e}",
            table.angle_axis().len(),
            table.wavelength_axis().len()
        ),
    }
}
