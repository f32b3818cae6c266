//! One axis of a table: its nodes, and the constant-time search that maps a coordinate to a cell.
//!
//! Two shapes share one lookup contract:
//! - **uniform**: nodes `start + i·step`; the cell is `⌊(u − start)·(1/step)⌋` with the reciprocal
//!   precomputed, so a lookup costs one multiply and no search;
//! - **dyadic non-uniform** (what error-controlled builds produce by bisecting cells): every cell
//!   width is the initial width over a power of two, so a uniform *index map* at the finest width
//!   (`map[c]` = the cell containing map cell `c`) finds the cell with one multiply and one load,
//!   then a per-cell reciprocal width gives the fraction.
//!
//! # Edge cases
//! Coordinates outside the axis clamp to its ends; NaN goes to the first node; ±∞ clamp to the
//! ends. Every node is placed (within a few ulps of its ideal position) where the scaled
//! coordinate `(node − start)·(1/step)` is exactly an integer where such an f64 exists. Where it
//! does not (a step small against |start|: 45 of the 58 nodes of 400–700 nm, 992 of the 1001 of
//! 1000–1001 nm), the axis records the largest distance of a node's scaled coordinate from its
//! integer, and a fraction within twice that of 0 or 1 is taken as 0 or 1 (the *snap*, 0 on most
//! axes; a snap of the order of a node's own rounding). So a query at a node gets fraction exactly
//! 0 or 1 and the lookup returns the node's value exactly (the lerps are exact at 0 and 1). A
//! lookup never panics and never returns a NaN fraction.

use crate::prelude::*;

/// One axis: nodes in increasing order with a constant-time cell search.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// How the axis was made (what a saved table stores: rebuilding is bit-exact).
    recipe: Recipe,
    nodes: Vec<f64>,
    /// Non-uniform axes: per cell, its start and 1/width in index-map units (widths are powers of
    /// two there, so the reciprocals are exact); empty for uniform axes.
    cell_start: Vec<f64>,
    inv_width: Vec<f64>,
    /// Index map for non-uniform axes (empty for uniform ones). Its entries are cell indices
    /// below `cell_start.len()`: only [`Axis::dyadic`] builds it, and the gather kernels
    /// (`gather.rs`) rely on that.
    map: Vec<u32>,
    /// Reciprocal of the map-cell width (or of the node spacing for a uniform axis).
    inv_step: f64,
    /// The first node (kept next to the step for the hot path).
    start: f64,
    /// The last cell index (`len − 2`) or the last map entry (`map.len() − 1`).
    last: usize,
    /// Fractions within this of 0 or 1 are 0 or 1 (see the module's edge cases).
    snap: f64,
}

/// The first and last node of an [`Axis`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisRange {
    /// The first (smallest) node.
    pub first: f64,
    /// The last (largest) node.
    pub last: f64,
}

/// Where a coordinate lies on an [`Axis`]: between nodes `index` and `index + 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// The cell, 0 ≤ index ≤ len − 2.
    pub index: usize,
    /// The fraction t ∈ [0, 1] within it (the weight of node `index + 1`).
    pub fraction: f64,
}

/// The construction of an axis, enough to rebuild it bit for bit.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Recipe {
    Uniform {
        start: f64,
        end: f64,
        count: usize,
    },
    Dyadic {
        start: f64,
        base_step: f64,
        levels: u32,
        positions: Vec<u64>,
    },
}

/// The largest index map an axis may hold (entries); bounds the depth of refinement.
pub(crate) const MAX_MAP: usize = 1 << 20;

impl Axis {
    /// A uniform axis of `count ≥ 2` nodes from `start` to `end > start` (checked by the caller).
    pub(crate) fn uniform(start: f64, end: f64, count: usize) -> Self {
        let cells = count - 1;
        let step = (end - start) / cells as f64;
        let inv_step = 1.0 / step;
        let mut nodes: Vec<f64> = (0..count)
            .map(|i| exact_node(start + step * i as f64, start, inv_step, i as f64))
            .collect();
        nodes[0] = start;
        let snap = snap_of(&nodes, start, inv_step, (0..count).map(|i| i as f64));
        Self {
            recipe: Recipe::Uniform { start, end, count },
            nodes,
            cell_start: Vec::new(),
            inv_width: Vec::new(),
            map: Vec::new(),
            inv_step,
            start,
            last: cells - 1,
            snap,
        }
    }

    /// A dyadic axis: `start` + (integer positions / `2^levels`) × `base_step`, where the
    /// positions are strictly increasing integers from 0 to `base_cells·2^levels`.
    ///
    /// Falls back to a uniform axis when all cells have the same width.
    pub(crate) fn dyadic(start: f64, base_step: f64, levels: u32, positions: &[u64]) -> Self {
        let scale = (1u64 << levels) as f64;
        let fine_step = base_step / scale;
        let inv_fine = 1.0 / fine_step;
        let total = *positions.last().expect("an axis has nodes");
        let nodes: Vec<f64> = positions
            .iter()
            .map(|&p| exact_node(start + fine_step * p as f64, start, inv_fine, p as f64))
            .collect();
        let uniform = positions
            .windows(2)
            .all(|w| w[1] - w[0] == positions[1] - positions[0]);
        if uniform {
            let end = nodes[nodes.len() - 1];
            return Self::uniform(start, end, nodes.len());
        }
        let cell_start: Vec<f64> = positions[..positions.len() - 1]
            .iter()
            .map(|&p| p as f64)
            .collect();
        let inv_width: Vec<f64> = positions
            .windows(2)
            .map(|w| 1.0 / (w[1] - w[0]) as f64)
            .collect();
        let mut map = Vec::with_capacity(total as usize);
        for (cell, w) in positions.windows(2).enumerate() {
            for _ in w[0]..w[1] {
                map.push(cell as u32);
            }
        }
        // The fractions at the nodes as `Locator::locate` computes them (a file's cell widths
        // need not be powers of two, so 1/width can round): their distance from 0 and 1.
        let x = |node: f64| (node - start) * inv_fine;
        let worst = (0..nodes.len() - 1)
            .map(|k| {
                let (cs, iw): (f64, f64) = (cell_start[k], inv_width[k]);
                let t0 = ((x(nodes[k]) - cs) * iw).abs();
                let t1 = (1.0 - (x(nodes[k + 1]) - cs) * iw).abs();
                t0.max(t1)
            })
            .fold(0.0, f64::max);
        let snap =
            snap_of(&nodes, start, inv_fine, positions.iter().map(|&p| p as f64)).max(2.0 * worst);
        Self {
            recipe: Recipe::Dyadic {
                start,
                base_step,
                levels,
                positions: positions.to_vec(),
            },
            snap,
            nodes,
            cell_start,
            inv_width,
            map,
            inv_step: inv_fine,
            start,
            last: total as usize - 1,
        }
    }

    /// How the axis was made.
    #[cfg_attr(not(feature = "serde"), allow(dead_code))]
    pub(crate) fn recipe(&self) -> &Recipe {
        &self.recipe
    }

    /// Rebuilds an axis from a recipe read from a file, checking it first.
    #[cfg_attr(not(feature = "serde"), allow(dead_code))]
    pub(crate) fn from_recipe(recipe: Recipe) -> core::result::Result<Self, String> {
        match recipe {
            Recipe::Uniform { start, end, count } => {
                if !(start.is_finite() && end.is_finite() && start < end) || count < 2 {
                    return Err(format!(
                        "uniform axis needs finite start < end and >= 2 nodes, found {start}, {end}, {count}"
                    ));
                }
                if count > super::MAX_NODES {
                    return Err(format!(
                        "uniform axis has {count} nodes, more than {}",
                        super::MAX_NODES
                    ));
                }
                Ok(Self::uniform(start, end, count))
            }
            Recipe::Dyadic {
                start,
                base_step,
                levels,
                positions,
            } => {
                let ok = start.is_finite()
                    && base_step.is_finite()
                    && base_step > 0.0
                    && levels < 32
                    && positions.len() >= 2
                    && positions.len() <= super::MAX_NODES
                    && positions[0] == 0
                    && positions.windows(2).all(|w| w[1] > w[0])
                    && (*positions.last().unwrap_or(&0) as usize) <= MAX_MAP;
                if !ok {
                    return Err("dyadic axis has invalid start, step, levels or positions".into());
                }
                Ok(Self::dyadic(start, base_step, levels, &positions))
            }
        }
    }

    /// The nodes, increasing.
    pub fn nodes(&self) -> &[f64] {
        &self.nodes
    }

    /// The midpoint of every cell, where a table's interpolation error is checked.
    pub(crate) fn midpoints(&self) -> Vec<f64> {
        self.nodes.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect()
    }

    /// The number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Always false: an axis has at least two nodes.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Whether the nodes are evenly spaced.
    pub fn is_uniform(&self) -> bool {
        self.map.is_empty()
    }

    /// The first and last node.
    pub fn range(&self) -> AxisRange {
        AxisRange {
            first: self.nodes[0],
            last: self.nodes[self.nodes.len() - 1],
        }
    }

    /// Entries in the index map (0 for a uniform axis).
    pub fn map_len(&self) -> usize {
        self.map.len()
    }

    /// Bytes the axis occupies (nodes, reciprocal widths, index map).
    pub fn bytes(&self) -> usize {
        self.nodes.len() * 8
            + (self.cell_start.len() + self.inv_width.len()) * 8
            + self.map.len() * 4
    }

    /// The cell containing `u` and the fraction within it, clamped to the axis (see the
    /// module's edge cases).
    #[inline(always)]
    pub fn locate(&self, u: f64) -> Cell {
        let (index, fraction) = self.locator().locate(u);
        Cell { index, fraction }
    }

    /// The axis's hot-path view (scalars copied out, slices borrowed).
    #[inline(always)]
    pub(crate) fn locator(&self) -> Locator<'_> {
        Locator {
            start: self.start,
            inv_step: self.inv_step,
            last: self.last,
            last_plus_one: self.last as f64 + 1.0,
            map: &self.map,
            cell_start: &self.cell_start,
            inv_width: &self.inv_width,
            snap: self.snap,
            snap_hi: 1.0 - self.snap,
        }
    }
}

/// The f64 within 16 ulps of `ideal` whose scaled coordinate `(x − start)·inv_step` is exactly
/// `index` (the nearest such to `ideal`), or `ideal` if there is none.
fn exact_node(ideal: f64, start: f64, inv_step: f64, index: f64) -> f64 {
    if (ideal - start) * inv_step == index {
        return ideal;
    }
    let mut down = ideal;
    let mut up = ideal;
    for _ in 0..16 {
        down = down.next_down();
        up = up.next_up();
        for x in [up, down] {
            if (x - start) * inv_step == index {
                return x;
            }
        }
    }
    ideal
}

/// Twice the largest distance of a node's scaled coordinate `(node − start)·inv_step` from its
/// integer position: the fraction error a lookup at a node can have (the axis's snap). A cell's
/// fraction scales it by 1/width ≤ 1 on dyadic axes, so it bounds theirs too.
fn snap_of(nodes: &[f64], start: f64, inv_step: f64, at: impl Iterator<Item = f64>) -> f64 {
    let worst = nodes
        .iter()
        .zip(at)
        .map(|(&x, i)| ((x - start) * inv_step - i).abs())
        .fold(0.0, f64::max);
    2.0 * worst
}

/// A cell fraction within `snap` of 0 or 1 made exactly 0 or 1 (0 first; NaN-free input;
/// `snap_hi` = 1 − snap, held by the axis's [`Locator`]).
#[inline(always)]
pub(crate) fn snap_fraction(t: f64, snap: f64, snap_hi: f64) -> f64 {
    let t = if t > snap { t } else { 0.0 };
    if t < snap_hi { t } else { 1.0 }
}

/// `x` clamped to [0, `hi`], NaN to 0, in two compare-and-selects (`f64::clamp` keeps NaN, and
/// `f64::max`/`min` pay for NaN symmetry we do not need).
#[inline(always)]
pub(crate) fn clamp_fast(x: f64, hi: f64) -> f64 {
    let x = if x > 0.0 { x } else { 0.0 };
    if x < hi { x } else { hi }
}

/// The scalars of an axis's cell search held by value, so a lookup reads them without a pointer
/// chase.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Locator<'a> {
    pub(super) start: f64,
    pub(super) inv_step: f64,
    pub(super) last: usize,
    pub(super) last_plus_one: f64,
    pub(super) map: &'a [u32],
    pub(super) cell_start: &'a [f64],
    pub(super) inv_width: &'a [f64],
    /// See [`Axis`]'s snap.
    pub(super) snap: f64,
    /// 1 − snap.
    pub(super) snap_hi: f64,
}

impl Locator<'_> {
    /// [`Axis::locate`] for a uniform axis (a wrong answer, never a panic, on a non-uniform one).
    #[inline(always)]
    pub(crate) fn locate_uniform(&self, u: f64) -> (usize, f64) {
        // x is clamped to [0, last + 1] first (NaN to 0). Its cell ⌊x⌋ is then read from the low
        // mantissa bits of (x − ½) + 1.5·2⁵², which rounds to an integer without a float-to-int
        // conversion (so batched lookups vectorise). Round-half-even can give ⌊x⌋ − 1 at an exact
        // integer x; the fraction there is exactly 1, so the interpolated value is the node's.
        // x − ½ is exact (Sterbenz for x ≥ ½; no rounding can cross −½ below), so c is the
        // integer nearest x − ½ and x − c lies in [0, 1], computed exactly: no clamp needed.
        const MAGIC: f64 = 6_755_399_441_055_744.0;
        let x = clamp_fast((u - self.start) * self.inv_step, self.last_plus_one);
        let c = (((x - 0.5) + MAGIC).to_bits() as u32 as usize).min(self.last);
        (c, snap_fraction(x - c as f64, self.snap, self.snap_hi))
    }

    /// See [`Axis::locate`].
    #[inline(always)]
    pub(crate) fn locate(&self, u: f64) -> (usize, f64) {
        let x = (u - self.start) * self.inv_step;
        let c = (x as u32 as usize).min(self.last);
        if self.map.is_empty() {
            (
                c,
                snap_fraction(clamp_fast(x - c as f64, 1.0), self.snap, self.snap_hi),
            )
        } else {
            let i = self.map[c] as usize;
            let t = clamp_fast((x - self.cell_start[i]) * self.inv_width[i], 1.0);
            (i, snap_fraction(t, self.snap, self.snap_hi))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_locate_clamps_and_finds_cells() {
        let a = Axis::uniform(0.0, 1.0, 11);
        let at = |u: f64| {
            let c = a.locate(u);
            (c.index, c.fraction)
        };
        assert_eq!(at(-5.0), (0, 0.0));
        assert_eq!(at(f64::NAN), (0, 0.0));
        assert_eq!(at(f64::INFINITY), (9, 1.0));
        let (i, t) = at(0.35);
        assert_eq!(i, 3);
        assert!((t - 0.5).abs() < 1e-12);
    }

    #[test]
    fn dyadic_locate_uses_the_map() {
        // Cells [0,2], [2,3], [3,4] in units of 0.25 over [0, 1] (base step 0.5, 1 level).
        let a = Axis::dyadic(0.0, 0.5, 1, &[0, 2, 3, 4]);
        assert!(!a.is_uniform());
        assert_eq!(a.nodes(), &[0.0, 0.5, 0.75, 1.0]);
        let at = |u: f64| {
            let c = a.locate(u);
            (c.index, c.fraction)
        };
        let (i, t) = at(0.25);
        assert_eq!(i, 0);
        assert!((t - 0.5).abs() < 1e-12);
        let (i, t) = at(0.8);
        assert_eq!(i, 2);
        assert!((t - 0.2).abs() < 1e-12);
        assert_eq!(at(f64::NAN), (0, 0.0));
        assert_eq!(at(7.0), (2, 1.0));
    }
}
