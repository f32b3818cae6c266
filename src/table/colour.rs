//! The 1-D colour table: the reflected (or transmitted) colour of a stack against incidence, for
//! one illuminant and observer — the cheapest path for an RGB renderer.
//!
//! The colour at each node comes from a [`StackColour`], so its spectral sampling is the colour
//! module's: with [`crate::colour::Sampling::Bands`] the spectrum is band-averaged and thick films
//! do not alias. The table stores, per node, XYZ and linear sRGB (after the `StackColour`'s
//! adaptation) as f32, interleaved `[X, Y, Z, R, G, B]`, on a uniform cos θ₀ axis (the
//! coordinate chosen for spectral tables, `docs/tables.md`), and interpolates linearly.
//!
//! The build measures its error at every cell midpoint against the direct colour: the largest
//! |Δ| of any linear sRGB component and the largest CIEDE2000 ΔE₀₀ (CIELAB against the
//! illuminant's white); with a ΔE₀₀ tolerance it doubles the node count until that is at most
//! [`super::SAFETY`] × the tolerance, so that angles between the midpoints stay within it.

use super::axis::{Axis, Locator};
use super::{Quantity, TableValue};
use crate::colour::{StackColour, Xyz, delta_e_2000};
use crate::error::{Error, Result};
use crate::kernel::Isa;
use crate::prelude::*;

/// What a colour table covers and how finely.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColourTableSpec {
    /// Reflected or transmitted colour.
    pub quantity: Quantity,
    /// Incidence angle range in degrees, within [0, 90], min < max.
    pub angle_range_deg: (f64, f64),
    /// Nodes (≥ 2): the grid of a fixed build, the start of an error-controlled one.
    pub angle_nodes: usize,
    /// `Some(tol)`: double the nodes until the largest ΔE₀₀ at the cell midpoints is ≤ tol.
    pub tolerance_de2000: Option<f64>,
}

impl ColourTableSpec {
    /// Reflected colour over 0–90° with `angle_nodes` nodes, a fixed build.
    pub fn reflectance(angle_nodes: usize) -> Self {
        Self {
            quantity: Quantity::Reflectance,
            angle_range_deg: (0.0, 90.0),
            angle_nodes,
            tolerance_de2000: None,
        }
    }

    /// The same spec, error-controlled to `tolerance` in ΔE₀₀.
    pub fn with_tolerance_de2000(mut self, tolerance: f64) -> Self {
        self.tolerance_de2000 = Some(tolerance);
        self
    }

    /// The same spec over another angle range (degrees).
    pub fn with_angle_range_deg(mut self, min_deg: f64, max_deg: f64) -> Self {
        self.angle_range_deg = (min_deg, max_deg);
        self
    }

    fn validate(&self) -> Result<()> {
        check_angles("colour table spec", self.angle_range_deg, self.angle_nodes)?;
        if let Some(t) = self.tolerance_de2000 {
            if !(t.is_finite() && t > 0.0) {
                return Err(Error::InvalidParameter {
                    what: "colour table spec tolerance_de2000".into(),
                    reason: format!("{t} must be finite and > 0"),
                });
            }
        }
        Ok(())
    }
}

/// What a colour-table build measured at its cell midpoints.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ColourReport {
    /// Nodes chosen.
    pub angle_nodes: usize,
    /// The ΔE₀₀ tolerance asked for, if any.
    pub tolerance_de2000: Option<f64>,
    /// Largest CIEDE2000 difference between table and direct colour at the midpoints.
    pub max_de2000: f64,
    /// Mean of that difference over the midpoints.
    pub mean_de2000: f64,
    /// Largest |Δ| of a linear sRGB component at the midpoints.
    pub max_abs_rgb: f64,
    /// Colour evaluations made (nodes and checks, all passes).
    pub evaluations: usize,
}

/// The colour of a stack against incidence cos θ₀ (see the module docs).
///
/// # Edge cases
/// As for spectral tables: cos θ₀ is clamped to the table's range (within [0, 1]), NaN is
/// treated as 0 (the largest angle of the table); never fails, never returns NaN.
#[derive(Debug, Clone, PartialEq)]
pub struct ColourTable {
    quantity: Quantity,
    axis: Axis,
    /// `[X, Y, Z, R, G, B]` per node.
    values: Vec<f32>,
    white: Xyz,
    report: ColourReport,
}

/// XYZ and linear sRGB of one lookup.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ColourSample {
    /// CIE XYZ (Y = 1 for the perfect reflector under the table's illuminant).
    pub xyz: [f32; 3],
    /// Linear sRGB, unclamped (after the adaptation of the `StackColour` the table was built from).
    pub linear_srgb: [f32; 3],
}

impl ColourTable {
    /// Tabulates `colour` (which fixes stack, illuminant, observer, sampling and adaptation).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an invalid spec, or when the tolerance is not met with
    /// [`super::MAX_NODES`] nodes.
    pub fn build(colour: &StackColour, spec: &ColourTableSpec) -> Result<Self> {
        spec.validate()?;
        let a = cos_of(spec.angle_range_deg.1);
        let b = cos_of(spec.angle_range_deg.0);
        let mut nodes = spec.angle_nodes;
        let mut evaluations = 0;
        loop {
            let axis = Axis::uniform(a, b, nodes);
            let mut values = Vec::with_capacity(6 * nodes);
            for &c in axis.nodes() {
                let (xyz, rgb) = direct(colour, spec.quantity, c);
                values.extend(xyz.iter().chain(&rgb).map(|&v| v as f32));
            }
            let mut table = Self {
                quantity: spec.quantity,
                axis,
                values,
                white: colour.white(),
                report: ColourReport::default(),
            };
            let (mut max_de, mut sum_de, mut max_rgb) = (0.0f64, 0.0, 0.0f64);
            let mids: Vec<f64> = table
                .axis
                .nodes()
                .windows(2)
                .map(|w| 0.5 * (w[0] + w[1]))
                .collect();
            for &c in &mids {
                let (xyz, rgb) = direct(colour, spec.quantity, c);
                let s = table.lookup(c);
                let de = table.delta_e_2000(&s, Xyz::new(xyz[0], xyz[1], xyz[2]));
                max_de = max_de.max(de);
                sum_de += de;
                for (&l, &d) in s.linear_srgb.iter().zip(&rgb) {
                    max_rgb = max_rgb.max((l as f64 - d).abs());
                }
            }
            evaluations += nodes + mids.len();
            table.report = ColourReport {
                angle_nodes: nodes,
                tolerance_de2000: spec.tolerance_de2000,
                max_de2000: max_de,
                mean_de2000: sum_de / mids.len() as f64,
                max_abs_rgb: max_rgb,
                evaluations,
            };
            match spec.tolerance_de2000 {
                Some(tol) if max_de > super::adaptive::SAFETY * tol => {
                    let next = 2 * nodes - 1;
                    if next > super::MAX_NODES {
                        return Err(Error::InvalidParameter {
                            what: "colour table spec tolerance_de2000".into(),
                            reason: format!(
                                "{tol} could not be met within {} nodes (ΔE00 {max_de:.3} at {nodes})",
                                super::MAX_NODES
                            ),
                        });
                    }
                    nodes = next;
                }
                _ => return Ok(table),
            }
        }
    }

    /// XYZ and linear sRGB at incidence `cos_theta`, interpolated linearly in cos θ₀.
    #[inline]
    pub fn lookup(&self, cos_theta: f64) -> ColourSample {
        let (i, t) = self.locator().locate_uniform(cos_theta);
        let v = &self.values[6 * i..6 * i + 12];
        let f = |k: usize| f32::lerp(v[k], v[k + 6], t);
        ColourSample {
            xyz: [f(0), f(1), f(2)],
            linear_srgb: [f(3), f(4), f(5)],
        }
    }

    /// Linear sRGB only (three interpolations).
    #[inline]
    pub fn lookup_linear_srgb(&self, cos_theta: f64) -> [f32; 3] {
        let (i, t) = self.locator().locate_uniform(cos_theta);
        let v = &self.values[6 * i + 3..6 * i + 12];
        [
            f32::lerp(v[0], v[6], t),
            f32::lerp(v[1], v[7], t),
            f32::lerp(v[2], v[8], t),
        ]
    }

    /// [`ColourTable::lookup_linear_srgb`] for many angles: `out[i]` at `cos_theta[i]`, exactly the
    /// single lookup's value, through the widest vector copy the CPU has ([`Isa::detect`]).
    ///
    /// # Panics
    /// If the slices differ in length.
    pub fn lookup_linear_srgb_into(&self, cos_theta: &[f64], out: &mut [[f32; 3]]) {
        self.srgb_into_isa(Isa::detect(), cos_theta, out);
    }

    /// [`ColourTable::lookup_linear_srgb_into`] through the copy for `isa` (explicit gathers for
    /// AVX2 and AVX-512), for comparing copies (the results are the same bits).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if this CPU cannot run `isa`.
    ///
    /// # Panics
    /// If the slices differ in length.
    pub fn lookup_linear_srgb_into_with(
        &self,
        isa: Isa,
        cos_theta: &[f64],
        out: &mut [[f32; 3]],
    ) -> Result<()> {
        let isa = crate::kernel::checked_isa(isa)?;
        self.srgb_into_isa(isa, cos_theta, out);
        Ok(())
    }

    fn srgb_into_isa(&self, isa: Isa, cos_theta: &[f64], out: &mut [[f32; 3]]) {
        assert_eq!(
            cos_theta.len(),
            out.len(),
            "query and output slices must have the same length"
        );
        let done = self.gather(isa, cos_theta, out);
        self.srgb_batch(&cos_theta[done..], &mut out[done..]);
    }

    /// The explicit gather kernels for `isa` on x86_64 (`gather.rs`); returns how many leading
    /// queries they did (0 where there is no such kernel).
    #[allow(unused_variables)]
    fn gather(&self, isa: Isa, cos_theta: &[f64], out: &mut [[f32; 3]]) -> usize {
        #[cfg(all(target_arch = "x86_64", feature = "std"))]
        if isa != Isa::Portable && isa.is_available() {
            if let Some(line) = super::gather::ColourLine::new(self.locator(), &self.values) {
                return if isa == Isa::Avx512 {
                    // SAFETY: this CPU has AVX-512F, AVX2 and FMA (checked above).
                    #[allow(unsafe_code)]
                    unsafe {
                        super::gather::srgb8(&line, cos_theta, out)
                    }
                } else {
                    // SAFETY: this CPU has AVX2 and FMA (checked above).
                    #[allow(unsafe_code)]
                    unsafe {
                        super::gather::srgb4(&line, cos_theta, out)
                    }
                };
            }
        }
        0
    }

    /// Cells and fractions for a block first (a vectorisable loop), then loads and lerps.
    #[inline]
    fn srgb_batch(&self, cos_theta: &[f64], out: &mut [[f32; 3]]) {
        const L: usize = 16;
        let locator = self.locator();
        let mut chunks = out.chunks_exact_mut(L);
        let mut base = 0;
        for o in &mut chunks {
            let c: &[f64; L] = cos_theta[base..base + L].try_into().unwrap();
            let mut k = [0usize; L];
            let mut t = [0f32; L];
            for l in 0..L {
                let (i, f) = locator.locate_uniform(c[l]);
                k[l] = 6 * i + 3;
                t[l] = f as f32;
            }
            let mut lo = [[0f32; 3]; L];
            let mut hi = [[0f32; 3]; L];
            for l in 0..L {
                let v = &self.values[k[l]..k[l] + 9];
                lo[l] = [v[0], v[1], v[2]];
                hi[l] = [v[6], v[7], v[8]];
            }
            for l in 0..L {
                let (a, b) = (1.0 - t[l], t[l]);
                o[l] = [
                    lo[l][0] * a + hi[l][0] * b,
                    lo[l][1] * a + hi[l][1] * b,
                    lo[l][2] * a + hi[l][2] * b,
                ];
            }
            base += L;
        }
        for (o, &c) in chunks.into_remainder().iter_mut().zip(&cos_theta[base..]) {
            *o = self.lookup_linear_srgb(c);
        }
    }

    /// XYZ only (three interpolations).
    #[inline]
    pub fn lookup_xyz(&self, cos_theta: f64) -> [f32; 3] {
        let (i, t) = self.locator().locate_uniform(cos_theta);
        let v = &self.values[6 * i..6 * i + 9];
        [
            f32::lerp(v[0], v[6], t),
            f32::lerp(v[1], v[7], t),
            f32::lerp(v[2], v[8], t),
        ]
    }

    #[inline(always)]
    fn locator(&self) -> Locator<'_> {
        self.axis.locator()
    }

    /// CIEDE2000 between a looked-up colour and an XYZ, both against the table's white.
    pub fn delta_e_2000(&self, sample: &ColourSample, xyz: Xyz) -> f64 {
        let s = Xyz::new(
            sample.xyz[0] as f64,
            sample.xyz[1] as f64,
            sample.xyz[2] as f64,
        );
        delta_e_2000(s.to_lab(self.white), xyz.to_lab(self.white))
    }

    /// Reflected or transmitted colour.
    pub fn quantity(&self) -> Quantity {
        self.quantity
    }

    /// The cos θ₀ axis.
    pub fn axis(&self) -> &Axis {
        &self.axis
    }

    /// `[X, Y, Z, R, G, B]` per node, in axis order.
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// The illuminant's white (the CIELAB reference).
    pub fn white(&self) -> Xyz {
        self.white
    }

    /// What the build measured.
    pub fn report(&self) -> &ColourReport {
        &self.report
    }

    /// Bytes the table occupies (values and axis).
    pub fn bytes(&self) -> usize {
        self.values.len() * 4 + self.axis.bytes()
    }

    #[cfg_attr(not(feature = "serde"), allow(dead_code))]
    pub(crate) fn from_parts(
        quantity: Quantity,
        axis: Axis,
        values: Vec<f32>,
        white: Xyz,
        report: ColourReport,
    ) -> Self {
        Self {
            quantity,
            axis,
            values,
            white,
            report,
        }
    }
}

/// The angle range (degrees, 0 ≤ min < max ≤ 90) and node count (2..=MAX_NODES) of a 1-D
/// cos θ₀ table spec; errors name the field after `spec`.
pub(super) fn check_angles(spec: &str, (a0, a1): (f64, f64), nodes: usize) -> Result<()> {
    let bad = |what: &str, reason: String| {
        Err(Error::InvalidParameter {
            what: format!("{spec} {what}"),
            reason,
        })
    };
    if !(a0.is_finite() && a1.is_finite() && a0 >= 0.0 && a1 <= 90.0 && a0 < a1) {
        return bad(
            "angle_range_deg",
            format!("({a0}, {a1}) must satisfy 0 <= min < max <= 90"),
        );
    }
    if !(2..=super::MAX_NODES).contains(&nodes) {
        return bad(
            "angle_nodes",
            format!("{nodes} must be in 2..={}", super::MAX_NODES),
        );
    }
    Ok(())
}

/// cos θ of an angle in degrees (exact at 0° and 90°), clamped to [0, 1].
pub(super) fn cos_of(angle_deg: f64) -> f64 {
    crate::cos_from_degrees(angle_deg).clamp(0.0, 1.0)
}

/// The direct colour (XYZ, linear sRGB) at cos θ₀.
pub(crate) fn direct(
    colour: &StackColour,
    quantity: Quantity,
    cos_theta: f64,
) -> ([f64; 3], [f64; 3]) {
    let xyz = match quantity {
        Quantity::Reflectance => colour.reflectance_xyz(cos_theta),
        Quantity::Transmittance => colour.transmittance_xyz(cos_theta),
    };
    let rgb = colour.linear_srgb(xyz);
    ([xyz.x, xyz.y, xyz.z], [rgb.r, rgb.g, rgb.b])
}
