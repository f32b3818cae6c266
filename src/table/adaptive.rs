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
//! A pass splits (bisects) every angle interval with an angle-midpoint error above the target,
//! every wavelength interval with a wavelength-midpoint error above it, and, for a cell whose
//! centre or random point exceeds it with neither interval marked, the interval of the two with
//! the larger midpoint error (only that one: it is the direction whose interpolation fails). Because only bisection is used, every width is the starting width
//! over a power of two, and the axis keeps a constant-time lookup (see [`super::Axis`]). The
//! target is [`SAFETY`] × the tolerance, so that points the check never saw also stay within the
//! tolerance (tested on independent random points in `tests/table.rs`).
//!
//! An interval at the finest width allowed ([`super::TableGrid::max_bisections`], or an index map
//! of [`MAX_MAP`] entries) is not split again. A check point beyond the target that only such a
//! split could fix is *unresolved*: the build fails naming the limit
//! ([`UnresolvedCells::Fail`]), or finishes the other cells and reports the region
//! ([`UnresolvedCells::Report`]).

use super::axis::{Axis, MAX_MAP};
use super::spec::MAX_LEVELS;
use super::{
    AngleParam, MAX_NODES, MAX_VALUES, SpectralSource, SpectralTable, TableGrid, TableValue,
    UnresolvedCells, UnresolvedRegion,
};
use crate::error::{Error, Result};
use crate::prelude::*;

/// The refinement aims at this fraction of the tolerance at its check points.
pub(crate) const SAFETY: f64 = 0.8;
/// The most refinement passes.
const MAX_PASSES: usize = 40;

/// What one check measured, per check point.
pub(crate) struct Check {
    pub max_error: f64,
    pub points: usize,
    /// Node counts of the checked table.
    na: usize,
    nw: usize,
    /// Angle-midpoint errors: angle interval i at wavelength node j, `[i·nw + j]`.
    angle_mid: Vec<f64>,
    /// Wavelength-midpoint errors: angle node i, wavelength interval j, `[i·(nw − 1) + j]`.
    wave_mid: Vec<f64>,
    /// The larger of the centre and random-point errors of cell (i, j), `[i·(nw − 1) + j]`.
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
    let mut angle_mid = vec![0.0f64; (na - 1) * nw];
    let mut wave_mid = vec![0.0f64; na * (nw - 1)];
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
    for (j, &w) in wa.iter().enumerate() {
        let sample = stack.sample(w)?;
        for (i, &u) in mid_u.iter().enumerate() {
            angle_mid[i * nw + j] = error_at(&sample, u, w);
        }
    }
    for j in 0..nw - 1 {
        let w_mid = 0.5 * (wa[j] + wa[j + 1]);
        let sample = stack.sample(w_mid)?;
        for (i, &u) in ua.iter().enumerate() {
            wave_mid[i * (nw - 1) + j] = error_at(&sample, u, w_mid);
            if i + 1 < na {
                cells[i * (nw - 1) + j] = error_at(&sample, mid_u[i], w_mid);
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
    let max_error = angle_mid
        .iter()
        .chain(&wave_mid)
        .chain(&cells)
        .copied()
        .fold(0.0, f64::max);
    Ok(Check {
        max_error,
        points,
        na,
        nw,
        angle_mid,
        wave_mid,
        cells,
    })
}

/// One axis under refinement: integer node positions in units of base_step / 2^levels.
struct Refining {
    name: &'static str,
    start: f64,
    base_step: f64,
    levels: u32,
    max_levels: u32,
    positions: Vec<u64>,
}

impl Refining {
    fn new(name: &'static str, (start, end): (f64, f64), count: usize, max_levels: u32) -> Self {
        Self {
            name,
            start,
            base_step: (end - start) / (count - 1) as f64,
            levels: 0,
            max_levels: max_levels.min(MAX_LEVELS),
            positions: (0..count as u64).collect(),
        }
    }

    fn axis(&self) -> Axis {
        Axis::dyadic(self.start, self.base_step, self.levels, &self.positions)
    }

    /// Whether interval `k` may be bisected (it is wider than the finest width allowed).
    fn can_split(&self, k: usize) -> bool {
        self.positions[k + 1] - self.positions[k] > 1 || self.finest_limit().is_none()
    }

    /// Why an interval of one map unit cannot be bisected, if it cannot.
    fn finest_limit(&self) -> Option<Limit> {
        let total = *self.positions.last().unwrap_or(&0) as usize;
        if self.levels >= self.max_levels {
            Some(Limit::Bisections {
                axis: self.name,
                max: self.max_levels,
            })
        } else if 2 * total > MAX_MAP {
            Some(Limit::MapEntries { axis: self.name })
        } else {
            None
        }
    }

    /// Bisects the marked intervals (each one that [`Refining::can_split`]), or names the limit
    /// that forbids it.
    fn split(&mut self, marked: &[bool]) -> core::result::Result<(), Limit> {
        let added = marked.iter().filter(|&&m| m).count();
        if self.positions.len() + added > MAX_NODES {
            return Err(Limit::AxisNodes {
                axis: self.name,
                nodes: self.positions.len() + added,
            });
        }
        let need_finer = self
            .positions
            .windows(2)
            .zip(marked)
            .any(|(w, &m)| m && w[1] - w[0] == 1);
        if need_finer {
            self.levels += 1;
            for p in &mut self.positions {
                *p *= 2;
            }
        }
        let mut next = Vec::with_capacity(self.positions.len() + added);
        for (w, &m) in self.positions.windows(2).zip(marked) {
            next.push(w[0]);
            if m {
                next.push(w[0] + (w[1] - w[0]) / 2);
            }
        }
        next.extend(self.positions.last());
        self.positions = next;
        Ok(())
    }
}

/// The limit that stopped a refinement.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Limit {
    /// An interval of the axis is at the finest width `max_bisections` allows.
    Bisections { axis: &'static str, max: u32 },
    /// A finer interval would make the axis's index map exceed [`MAX_MAP`] entries.
    MapEntries { axis: &'static str },
    /// The axis would exceed [`MAX_NODES`] nodes.
    AxisNodes { axis: &'static str, nodes: usize },
    /// The table would exceed [`MAX_VALUES`] nodes.
    Values { nodes: usize },
    /// [`MAX_PASSES`] passes did not meet the target.
    Passes,
}

impl Limit {
    fn describe(self) -> String {
        match self {
            Limit::Bisections { axis, max } => format!(
                "cells of the {axis} axis at the finest width allowed (max_bisections = {max}: 1/2^{max} of a starting cell) still miss it"
            ),
            Limit::MapEntries { axis } => format!(
                "cells of the {axis} axis at the finest width its index map allows ({MAX_MAP} entries) still miss it"
            ),
            Limit::AxisNodes { axis, nodes } => format!(
                "the {axis} axis would need {nodes} nodes, more than its limit of {MAX_NODES}"
            ),
            Limit::Values { nodes } => {
                format!("the table would need {nodes} nodes, more than its limit of {MAX_VALUES}")
            }
            Limit::Passes => format!("{MAX_PASSES} refinement passes did not meet it"),
        }
    }
}

/// What one pass decided: the intervals to bisect, and the check points beyond the target that
/// no allowed bisection can fix.
struct Marks {
    angle: Vec<bool>,
    wavelength: Vec<bool>,
    stuck: Stuck,
}

/// The unresolved check points of a pass: how many, their largest error, the node-index box of
/// the cells they lie in, and the limit that stops the first one.
#[derive(Default)]
struct Stuck {
    points: usize,
    max_error: f64,
    /// Node index ranges (inclusive) on each axis.
    angle: Option<(usize, usize)>,
    wavelength: Option<(usize, usize)>,
    limit: Option<Limit>,
}

impl Stuck {
    fn add(&mut self, error: f64, angle: (usize, usize), wavelength: (usize, usize), why: Limit) {
        let widen = |r: Option<(usize, usize)>, (a, b): (usize, usize)| {
            Some(r.map_or((a, b), |(lo, hi)| (lo.min(a), hi.max(b))))
        };
        self.points += 1;
        self.max_error = self.max_error.max(error);
        self.angle = widen(self.angle, angle);
        self.wavelength = widen(self.wavelength, wavelength);
        self.limit.get_or_insert(why);
    }

    /// The region in (cos θ₀, λ) of the stuck cells of a table with angle nodes `ua` (in
    /// `param`) and wavelength nodes `wa`.
    fn region(&self, param: AngleParam, ua: &[f64], wa: &[f64]) -> Option<UnresolvedRegion> {
        let (a0, a1) = self.angle?;
        let (w0, w1) = self.wavelength?;
        let (c0, c1) = (param.to_cos(ua[a0]), param.to_cos(ua[a1]));
        Some(UnresolvedRegion {
            points: self.points,
            max_error: self.max_error,
            cos_theta_min: c0.min(c1),
            cos_theta_max: c0.max(c1),
            wavelength_min_nm: wa[w0],
            wavelength_max_nm: wa[w1],
        })
    }
}

/// Decides the bisections of one pass from its check (see the module docs).
fn mark(c: &Check, target: f64, angle: &Refining, wavelength: &Refining) -> Marks {
    let (na, nw) = (c.na, c.nw);
    let can_a: Vec<bool> = (0..na - 1).map(|i| angle.can_split(i)).collect();
    let can_w: Vec<bool> = (0..nw - 1).map(|j| wavelength.can_split(j)).collect();
    let why_a = angle.finest_limit().unwrap_or(Limit::Passes);
    let why_w = wavelength.finest_limit().unwrap_or(Limit::Passes);
    let mut m = Marks {
        angle: vec![false; na - 1],
        wavelength: vec![false; nw - 1],
        stuck: Stuck::default(),
    };
    let mut worst_a = vec![0.0f64; na - 1];
    let mut worst_w = vec![0.0f64; nw - 1];
    for i in 0..na - 1 {
        for j in 0..nw {
            let e = c.angle_mid[i * nw + j];
            worst_a[i] = worst_a[i].max(e);
            if e > target {
                if can_a[i] {
                    m.angle[i] = true;
                } else {
                    m.stuck.add(e, (i, i + 1), (j, j), why_a);
                }
            }
        }
    }
    for i in 0..na {
        for j in 0..nw - 1 {
            let e = c.wave_mid[i * (nw - 1) + j];
            worst_w[j] = worst_w[j].max(e);
            if e > target {
                if can_w[j] {
                    m.wavelength[j] = true;
                } else {
                    m.stuck.add(e, (i, i), (j, j + 1), why_w);
                }
            }
        }
    }
    for i in 0..na - 1 {
        for j in 0..nw - 1 {
            let e = c.cells[i * (nw - 1) + j];
            if e <= target || m.angle[i] || m.wavelength[j] {
                continue;
            }
            // The axis whose midpoints are worse is the one to refine; if it cannot be, the
            // other's bisection would not help either.
            match (worst_a[i] >= worst_w[j], can_a[i], can_w[j]) {
                (true, true, _) => m.angle[i] = true,
                (false, _, true) => m.wavelength[j] = true,
                (angle_first, _, _) => {
                    let why = if angle_first { why_a } else { why_w };
                    m.stuck.add(e, (i, i + 1), (j, j + 1), why);
                }
            }
        }
    }
    m
}

/// The error-controlled build over the wavelength range `range` (the grid has been validated and
/// has a tolerance).
pub(crate) fn build<T: TableValue, S: SpectralSource>(
    stack: &S,
    channels: &[super::Channel],
    grid: &TableGrid,
    range: (f64, f64),
) -> Result<SpectralTable<T>> {
    let tolerance = grid.tolerance.unwrap_or(f64::INFINITY);
    let target = SAFETY * tolerance;
    let levels = grid.max_bisections;
    let coordinates = grid.angle_coordinate_range();
    let mut angle = Refining::new("angle", coordinates, grid.angle_nodes, levels);
    let mut wavelength = Refining::new("wavelength", range, grid.wavelength_nodes, levels);
    let mut evaluations = 0usize;
    // Pass MAX_PASSES + 1 only checks the grid the one before it refined.
    let mut pass = 0;
    loop {
        pass += 1;
        let (mut table, evals) = SpectralTable::<T>::evaluate(
            stack,
            channels,
            grid.angle_param,
            angle.axis(),
            wavelength.axis(),
        )?;
        evaluations += evals;
        let c = check(stack, &table, 0x7ab1e ^ pass as u64)?;
        evaluations += c.points;
        let marks = mark(&c, target, &angle, &wavelength);
        let unmet = |limit| Err(unmet(tolerance, &table, c.max_error, limit));
        if let (UnresolvedCells::Fail, Some(limit)) = (grid.unresolved, marks.stuck.limit) {
            return unmet(limit);
        }
        let done = !marks.angle.contains(&true) && !marks.wavelength.contains(&true);
        if done {
            let region = marks.stuck.region(
                grid.angle_param,
                table.angle_axis().nodes(),
                table.wavelength_axis().nodes(),
            );
            let report = table.report_mut();
            report.tolerance = Some(tolerance);
            report.max_error_checked = Some(c.max_error);
            report.check_points = c.points;
            report.evaluations = evaluations;
            report.passes = pass;
            report.unresolved = region;
            return Ok(table);
        }
        if pass > MAX_PASSES {
            return unmet(Limit::Passes);
        }
        let count = |m: &[bool]| m.iter().filter(|&&m| m).count();
        let na_next = angle.positions.len() + count(&marks.angle);
        let nw_next = wavelength.positions.len() + count(&marks.wavelength);
        if na_next * nw_next > MAX_VALUES {
            return unmet(Limit::Values {
                nodes: na_next * nw_next,
            });
        }
        if let Err(limit) = angle
            .split(&marks.angle)
            .and_then(|()| wavelength.split(&marks.wavelength))
        {
            return unmet(limit);
        }
    }
}

fn unmet<T: TableValue>(
    tolerance: f64,
    table: &SpectralTable<T>,
    error: f64,
    limit: Limit,
) -> Error {
    Error::InvalidParameter {
        what: "table spec tolerance".into(),
        reason: format!(
            "{tolerance} could not be met: stopped at {} × {} nodes with error {error:.3e}, because {}",
            table.angle_axis().len(),
            table.wavelength_axis().len(),
            limit.describe()
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::TableSpec;
    use crate::{Layer, Material, Stack};

    fn coated_glass() -> Stack {
        let film = Layer::new(Material::constant(2.0, 0.0).unwrap(), 300.0);
        Stack::with_ambient_index(1.0, vec![film], Material::constant(1.5, 0.0).unwrap()).unwrap()
    }

    /// The refinement stops at SAFETY × the tolerance, not at the tolerance: the margin that
    /// covers points the check never saw.
    #[test]
    fn refinement_aims_at_the_safety_fraction_of_the_tolerance() {
        const { assert!(SAFETY > 0.0 && SAFETY < 1.0) };
        let tol = 2e-3;
        let spec = TableSpec::reflectance()
            .with_start_nodes(5, 5)
            .with_wavelength_range_nm(400.0, 700.0)
            .with_tolerance(tol);
        let table: SpectralTable = SpectralTable::build(&coated_glass(), &spec).unwrap();
        let checked = table.report().max_error_checked.unwrap();
        assert!(checked <= SAFETY * tol, "{checked} > {SAFETY} × {tol}");
        assert!(table.report().passes > 1);
        // Without bisections the same start grid misses the target, and says where.
        let coarse: SpectralTable =
            SpectralTable::build(&coated_glass(), &spec.clone().with_max_bisections(0)).unwrap();
        let missed = coarse
            .report()
            .unresolved
            .expect("5 × 5 nodes cannot meet 2e-3");
        assert!(missed.max_error > SAFETY * tol, "{missed:?}");
        assert_eq!(coarse.report().passes, 1);
    }

    #[test]
    fn splits_respect_the_finest_width() {
        let mut r = Refining::new("angle", (0.0, 1.0), 3, 1);
        assert!(r.can_split(0) && r.can_split(1));
        r.split(&[true, false]).unwrap();
        assert_eq!(r.positions, vec![0, 1, 2, 4]);
        assert!(!r.can_split(0) && r.can_split(2));
        assert_eq!(
            r.finest_limit(),
            Some(Limit::Bisections {
                axis: "angle",
                max: 1
            })
        );
    }

    #[test]
    fn node_limits_are_named() {
        let mut r = Refining::new("wavelength", (400.0, 700.0), MAX_NODES - 1, 30);
        let all = vec![true; MAX_NODES - 2];
        let limit = r.split(&all).unwrap_err();
        assert_eq!(
            limit,
            Limit::AxisNodes {
                axis: "wavelength",
                nodes: 2 * MAX_NODES - 3
            }
        );
        assert!(
            limit.describe().contains(
                "the wavelength axis would need 131069 nodes, more than its limit of 65536"
            )
        );
        let values = Limit::Values { nodes: 1 << 25 }.describe();
        assert!(
            values.contains("more than its limit of 16777216"),
            "{values}"
        );
        assert!(Limit::Passes.describe().contains("40 refinement passes"));
    }
}
