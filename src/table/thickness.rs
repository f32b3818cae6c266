//! The colour table over incidence and film thickness: the reflected (or transmitted) colour of a
//! stack against cos θ₀ and a thickness scale s that multiplies every layer's thickness — for an
//! RGB renderer that drives the film's thickness from a texture (glTF's iridescence thickness,
//! soap bubbles, oil on water).
//!
//! At each scale node the stack with every thickness multiplied by s is evaluated for its colour
//! ([`StackColour`]) under one illuminant, observer, spectral sampling and adaptation. The
//! spectral sampling is the same at every scale: band-averaged sampling
//! ([`Sampling::Bands`], [`Sampling::BinMeans`]) is planned once for the thickest film (the one
//! with the most sub-samples per bin) and that many sub-samples are used in every bin at every
//! scale ([`BandOptions::fixed`]), so the colour does not jump where a thinner film's own plan
//! would have changed its sub-sample count, and no scale aliases. The table stores
//! `[X, Y, Z, R, G, B]` (linear sRGB) as f32 per node on uniform cos θ₀ and s axes and
//! interpolates bilinearly.
//!
//! The build measures its error against the direct colour, as the 1-D colour table does, at the
//! midpoints: the angle midpoint of every cell edge at a scale node, the scale midpoint of every
//! edge at an angle node, and every cell centre ([`ThicknessColourReport`], with the place of the
//! worst). With a ΔE₀₀ tolerance it doubles the cells of the axis whose midpoints miss 0.8 × the
//! tolerance (a centre counts for the axis whose midpoints are worse) until none does.
//!
//! On thin films the worst midpoints lie at grazing incidence, in the first cell of the cos θ₀
//! axis, where the colour changes fastest and a lossless film's fringes sharpen beyond what a
//! fixed sub-sampling resolves; on a soap film the tabulated colour is then not smooth enough for
//! a ΔE₀₀ ≤ 1 build to converge over 0–90° (measured in `docs/tables.md`). Limit the angle range
//! (0–85° converges there) or build a fixed grid and read its report.

use super::adaptive::SAFETY;
use super::axis::Axis;
use super::colour::{LinearSrgb32, check_angles, cos_of, direct};
use super::{ColourSample, MAX_NODES, MAX_VALUES, Quantity, TableValue};
use crate::colour::{
    Adaptation, BandOptions, BandPlan, Bins, Illuminant, Observer, Sampling, StackColour, Xyz,
    delta_e_2000,
};
use crate::error::{Error, Result};
use crate::prelude::*;
use crate::stack::{Layer, Stack};

/// What a thickness colour table covers and how finely.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThicknessColourTableSpec {
    /// Reflected or transmitted colour.
    pub quantity: Quantity,
    /// Incidence angle range in degrees, within [0, 90], min < max.
    pub angle_range_deg: (f64, f64),
    /// Angle nodes (≥ 2): the grid of a fixed build, the start of an error-controlled one.
    pub angle_nodes: usize,
    /// The thickness scales covered, `(min, max)` with 0 ≤ min < max (finite).
    pub scale_range: (f64, f64),
    /// Scale nodes (≥ 2), as for angles.
    pub scale_nodes: usize,
    /// `Some(tol)`: double the cells until the largest midpoint ΔE₀₀ is ≤ 0.8 × tol.
    pub tolerance_de2000: Option<f64>,
}

impl ThicknessColourTableSpec {
    /// Reflected colour over 0–90° (`angle_nodes` nodes) and scales `min_scale`–`max_scale`
    /// (`scale_nodes` nodes), a fixed build.
    pub fn reflectance(
        angle_nodes: usize,
        (min_scale, max_scale): (f64, f64),
        scale_nodes: usize,
    ) -> Self {
        Self {
            quantity: Quantity::Reflectance,
            angle_range_deg: (0.0, 90.0),
            angle_nodes,
            scale_range: (min_scale, max_scale),
            scale_nodes,
            tolerance_de2000: None,
        }
    }

    /// The same spec for the transmitted colour.
    pub fn transmitted(mut self) -> Self {
        self.quantity = Quantity::Transmittance;
        self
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
        const SPEC: &str = "thickness colour table spec";
        let bad = |what: &str, reason: String| {
            Err(Error::InvalidParameter {
                what: format!("{SPEC} {what}"),
                reason,
            })
        };
        check_angles(SPEC, self.angle_range_deg, self.angle_nodes)?;
        let (s0, s1) = self.scale_range;
        if !(s0.is_finite() && s1.is_finite() && s0 >= 0.0 && s0 < s1) {
            return bad(
                "scale_range",
                format!("({s0}, {s1}) must be finite with 0 <= min < max"),
            );
        }
        if !(2..=MAX_NODES).contains(&self.scale_nodes) {
            return bad(
                "scale_nodes",
                format!("{} must be in 2..={MAX_NODES}", self.scale_nodes),
            );
        }
        if let Some(t) = self.tolerance_de2000 {
            if !(t.is_finite() && t > 0.0) {
                return bad("tolerance_de2000", format!("{t} must be finite and > 0"));
            }
        }
        Ok(())
    }
}

/// What a thickness-colour-table build measured at its midpoints.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ThicknessColourReport {
    /// Angle nodes chosen.
    pub angle_nodes: usize,
    /// Scale nodes chosen.
    pub scale_nodes: usize,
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
    /// Build passes (1 for a fixed build).
    pub passes: usize,
    /// Band-averaged sampling: the sub-samples per bin used at every scale (those of the
    /// thickest film's plan).
    pub subsamples_per_bin: Option<usize>,
    /// The cos θ₀ of the midpoint with the largest ΔE₀₀.
    pub worst_cos_theta: f64,
    /// The thickness scale of that midpoint.
    pub worst_scale: f64,
}

/// The colour of a stack against incidence cos θ₀ and a thickness scale (see the module docs).
///
/// # Edge cases
/// Lookups never fail and never return NaN: cos θ₀ and the scale are clamped to the table's
/// ranges; a NaN cos θ₀ counts as 0 (the table's largest angle), a NaN scale as the smallest
/// scale. At a node the lookup returns the stored colour exactly.
#[derive(Debug, Clone, PartialEq)]
pub struct ThicknessColourTable {
    quantity: Quantity,
    /// cos θ₀, increasing.
    angle: Axis,
    /// Thickness scale, increasing.
    scale: Axis,
    /// `[X, Y, Z, R, G, B]` per node, scale-major: node (scale j, angle i) at `6·(j·na + i)`.
    values: Vec<f32>,
    white: Xyz,
    report: ThicknessColourReport,
}

/// How one build makes the colour of the stack at a scale.
struct Colours<'a> {
    stack: &'a Stack,
    illuminant: Illuminant,
    observer: Observer,
    /// The sampling used at every scale (band sub-samples fixed).
    sampling: Sampling,
    adaptation: Adaptation,
    quantity: Quantity,
    evaluations: usize,
}

impl Colours<'_> {
    /// The evaluator of the stack at thickness scale `s`.
    fn at_scale(&self, s: f64) -> Result<StackColour> {
        let colour = StackColour::new(
            &scaled(self.stack, s)?,
            self.illuminant,
            self.observer,
            self.sampling,
        )?;
        Ok(colour.with_adaptation(self.adaptation))
    }

    /// (XYZ, linear sRGB) of `colour` at cos θ₀.
    fn direct(&mut self, colour: &StackColour, cos_theta: f64) -> ([f64; 3], [f64; 3]) {
        self.evaluations += 1;
        direct(colour, self.quantity, cos_theta)
    }
}

/// `sampling` with band sub-samples fixed at the most the plan of `thickest` uses in a bin (and
/// that count), or `sampling` itself when it is not band-averaged.
fn fixed_sampling(thickest: &Stack, sampling: Sampling) -> Result<(Sampling, Option<usize>)> {
    let most = |count: usize, options: BandOptions| -> Result<usize> {
        let plan = BandPlan::new(thickest, Bins::visible(count)?, options)?;
        Ok((0..plan.len())
            .map(|b| plan.subsample_count(b))
            .max()
            .unwrap_or(1))
    };
    Ok(match sampling {
        Sampling::Bands(count, options) => {
            let m = most(count, options)?;
            (Sampling::Bands(count, BandOptions::fixed(m)), Some(m))
        }
        Sampling::BinMeans(count, options) => {
            let m = most(count, options)?;
            (Sampling::BinMeans(count, BandOptions::fixed(m)), Some(m))
        }
        other => (other, None),
    })
}

/// `stack` with every layer's thickness multiplied by `s` (roughness kept).
fn scaled(stack: &Stack, s: f64) -> Result<Stack> {
    let layers = stack
        .layers()
        .iter()
        .map(|l| Layer::new(l.material.clone(), l.thickness_nm * s))
        .collect();
    let out = Stack::new(stack.ambient().clone(), layers, stack.substrate().clone())?;
    match stack.roughness() {
        Some(r) => out.with_roughness(*r),
        None => Ok(out),
    }
}

/// The midpoint errors of one pass.
#[derive(Default)]
struct Midpoints {
    /// Largest ΔE₀₀ at angle midpoints, at scale midpoints, at centres.
    angle: f64,
    scale: f64,
    centre: f64,
    sum: f64,
    count: usize,
    max_rgb: f64,
    /// Where the largest ΔE₀₀ was: (ΔE₀₀, cos θ₀, scale).
    worst: (f64, f64, f64),
}

impl Midpoints {
    fn max(&self) -> f64 {
        self.angle.max(self.scale).max(self.centre)
    }
}

impl ThicknessColourTable {
    /// Tabulates the colour of `stack` with its layers scaled, under `illuminant` and `observer`
    /// with `sampling` (band sub-samples fixed from the thickest film: module docs) and
    /// `adaptation` for the sRGB values.
    ///
    /// ```
    /// use multifilm::colour::{Adaptation, BandOptions, Illuminant, Observer, Sampling};
    /// use multifilm::table::{ThicknessColourTable, ThicknessColourTableSpec};
    /// use multifilm::{Layer, Material, Stack};
    /// let film = Layer::new(Material::constant(1.33, 0.0)?, 500.0);
    /// let soap = Stack::with_ambient_index(1.0, vec![film], Material::constant(1.0, 0.0)?)?;
    /// // Thickness 100-500 nm: scale 0.2-1.0 of the 500 nm film.
    /// let spec = ThicknessColourTableSpec::reflectance(9, (0.2, 1.0), 9);
    /// let table = ThicknessColourTable::build(
    ///     &soap,
    ///     Illuminant::d65(),
    ///     Observer::Cie1931,
    ///     Sampling::Bands(32, BandOptions::default()),
    ///     Adaptation::BradfordToD65,
    ///     &spec,
    /// )?;
    /// let rgb = table.lookup_linear_srgb(0.9, 0.6); // cos θ₀ = 0.9, 300 nm
    /// assert!(rgb.g.is_finite());
    /// println!("max ΔE00 at the midpoints: {:.2}", table.report().max_de2000);
    /// # Ok::<(), multifilm::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an invalid spec, or when the tolerance is not met within
    /// [`MAX_NODES`] nodes per axis or [`MAX_VALUES`] nodes in all; the errors of
    /// [`StackColour::new`] and [`BandPlan::new`] for the scaled stacks.
    pub fn build(
        stack: &Stack,
        illuminant: Illuminant,
        observer: Observer,
        sampling: Sampling,
        adaptation: Adaptation,
        spec: &ThicknessColourTableSpec,
    ) -> Result<Self> {
        spec.validate()?;
        let (sampling, subsamples) = fixed_sampling(&scaled(stack, spec.scale_range.1)?, sampling)?;
        let mut colours = Colours {
            stack,
            illuminant,
            observer,
            sampling,
            adaptation,
            quantity: spec.quantity,
            evaluations: 0,
        };
        let (mut na, mut ns) = (spec.angle_nodes, spec.scale_nodes);
        let mut passes = 0;
        loop {
            passes += 1;
            let mut table = Self::tabulate(&mut colours, spec, na, ns)?;
            let m = table.midpoints(&mut colours)?;
            table.report = ThicknessColourReport {
                angle_nodes: na,
                scale_nodes: ns,
                tolerance_de2000: spec.tolerance_de2000,
                max_de2000: m.max(),
                mean_de2000: m.sum / m.count as f64,
                max_abs_rgb: m.max_rgb,
                evaluations: colours.evaluations,
                passes,
                subsamples_per_bin: subsamples,
                worst_cos_theta: m.worst.1,
                worst_scale: m.worst.2,
            };
            let Some(tol) = spec.tolerance_de2000 else {
                return Ok(table);
            };
            let target = SAFETY * tol;
            if m.max() <= target {
                return Ok(table);
            }
            let centre_on_angle = m.centre > target && m.angle >= m.scale;
            let centre_on_scale = m.centre > target && m.angle < m.scale;
            let next_a = if m.angle > target || centre_on_angle {
                2 * na - 1
            } else {
                na
            };
            let next_s = if m.scale > target || centre_on_scale {
                2 * ns - 1
            } else {
                ns
            };
            if next_a > MAX_NODES || next_s > MAX_NODES || next_a * next_s > MAX_VALUES {
                return Err(Error::InvalidParameter {
                    what: "thickness colour table spec tolerance_de2000".into(),
                    reason: format!(
                        "{tol} could not be met: ΔE00 {:.3} at {na} × {ns} nodes, and {next_a} × {next_s} exceeds the limits ({MAX_NODES} per axis, {MAX_VALUES} in all)",
                        m.max()
                    ),
                });
            }
            (na, ns) = (next_a, next_s);
        }
    }

    /// The colours at every node of an `na` × `ns` grid.
    fn tabulate(
        colours: &mut Colours<'_>,
        spec: &ThicknessColourTableSpec,
        na: usize,
        ns: usize,
    ) -> Result<Self> {
        let angle = Axis::uniform(
            cos_of(spec.angle_range_deg.1),
            cos_of(spec.angle_range_deg.0),
            na,
        );
        let scale = Axis::uniform(spec.scale_range.0, spec.scale_range.1, ns);
        let mut values = Vec::with_capacity(6 * na * ns);
        let mut white = Xyz::default();
        for &s in scale.nodes() {
            let colour = colours.at_scale(s)?;
            white = colour.white();
            for &c in angle.nodes() {
                let (xyz, rgb) = colours.direct(&colour, c);
                values.extend(xyz.iter().chain(&rgb).map(|&v| v as f32));
            }
        }
        Ok(Self {
            quantity: spec.quantity,
            angle,
            scale,
            values,
            white,
            report: ThicknessColourReport::default(),
        })
    }

    /// ΔE₀₀ and |Δ linear sRGB| against the direct colour at every midpoint (module docs).
    fn midpoints(&self, colours: &mut Colours<'_>) -> Result<Midpoints> {
        let (angle_mids, scale_mids) = (self.angle.midpoints(), self.scale.midpoints());
        let mut m = Midpoints::default();
        let mut measure = |colours: &mut Colours<'_>, colour: &StackColour, c: f64, s: f64| {
            let (xyz, rgb) = colours.direct(colour, c);
            let got = self.lookup(c, s);
            let de = self.delta_e_2000(&got, Xyz::new(xyz[0], xyz[1], xyz[2]));
            if de > m.worst.0 {
                m.worst = (de, c, s);
            }
            m.sum += de;
            m.count += 1;
            for (&l, &d) in got.linear_srgb.to_array().iter().zip(&rgb) {
                m.max_rgb = m.max_rgb.max((l as f64 - d).abs());
            }
            de
        };
        for &s in self.scale.nodes() {
            let colour = colours.at_scale(s)?;
            for &c in &angle_mids {
                let de = measure(colours, &colour, c, s);
                m.angle = m.angle.max(de);
            }
        }
        for &s in &scale_mids {
            let colour = colours.at_scale(s)?;
            for &c in self.angle.nodes() {
                let de = measure(colours, &colour, c, s);
                m.scale = m.scale.max(de);
            }
            for &c in &angle_mids {
                let de = measure(colours, &colour, c, s);
                m.centre = m.centre.max(de);
            }
        }
        Ok(m)
    }

    /// The four corners' offsets and the fractions of a query.
    #[inline(always)]
    fn cell(&self, cos_theta: f64, scale: f64) -> (usize, usize, f64, f64) {
        let (ia, ta) = self.angle.locator().locate_uniform(cos_theta);
        // NaN goes to the first node, as on every axis.
        let (is, ts) = self.scale.locator().locate_uniform(scale);
        let na = self.angle.len();
        (6 * (is * na + ia), 6 * na, ta, ts)
    }

    /// Channel c of the stored `[X, Y, Z, R, G, B]` at (cos θ₀, scale), bilinear.
    #[inline(always)]
    fn channel(&self, cos_theta: f64, scale: f64) -> impl Fn(usize) -> f32 + '_ {
        let (k, row, ta, ts) = self.cell(cos_theta, scale);
        let v = &self.values;
        move |c: usize| {
            f32::bilerp(
                [v[k + c], v[k + row + c], v[k + 6 + c], v[k + row + 6 + c]],
                ta,
                ts,
            )
        }
    }

    /// XYZ and linear sRGB at incidence `cos_theta` and thickness scale `scale`, interpolated
    /// bilinearly.
    #[inline]
    pub fn lookup(&self, cos_theta: f64, scale: f64) -> ColourSample {
        ColourSample::from_channels(self.channel(cos_theta, scale))
    }

    /// Linear sRGB only (the same values as [`ThicknessColourTable::lookup`]).
    #[inline]
    pub fn lookup_linear_srgb(&self, cos_theta: f64, scale: f64) -> LinearSrgb32 {
        LinearSrgb32::from_channels(self.channel(cos_theta, scale))
    }

    /// CIEDE2000 between a looked-up colour and an XYZ, both against the table's white.
    pub fn delta_e_2000(&self, sample: &ColourSample, xyz: Xyz) -> f64 {
        delta_e_2000(
            Xyz::from(sample.xyz).to_lab(self.white),
            xyz.to_lab(self.white),
        )
    }

    /// Reflected or transmitted colour.
    pub fn quantity(&self) -> Quantity {
        self.quantity
    }

    /// The cos θ₀ axis.
    pub fn angle_axis(&self) -> &Axis {
        &self.angle
    }

    /// The thickness-scale axis.
    pub fn scale_axis(&self) -> &Axis {
        &self.scale
    }

    /// `[X, Y, Z, R, G, B]` per node, scale-major (node (scale j, angle i) at `6·(j·na + i)`).
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// The illuminant's white (the CIELAB reference).
    pub fn white(&self) -> Xyz {
        self.white
    }

    /// What the build measured.
    pub fn report(&self) -> &ThicknessColourReport {
        &self.report
    }

    /// Bytes the table occupies (values and axes).
    pub fn bytes(&self) -> usize {
        self.values.len() * 4 + self.angle.bytes() + self.scale.bytes()
    }
}
