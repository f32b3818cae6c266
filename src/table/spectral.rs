//! The spectral table: channels of R and T on a (angle, wavelength) grid, bilinear lookups.

use super::axis::{Axis, Locator, clamp_fast};
#[cfg(all(target_arch = "x86_64", feature = "std"))]
use super::gather::{self, Grid};
use super::{
    AngleParam, BuildReport, Channel, DEFAULT_WAVELENGTH_RANGE_NM, ErrorCheck, Quantity, TableGrid,
    TableSpec, TableValue, UniformAxes,
};
use crate::error::{Error, Result};
use crate::kernel::Isa;
use crate::prelude::*;
use crate::recurrence::SampledStack;
use crate::stack::Stack;

/// R and T of one stack on a grid over incidence and wavelength, interpolated bilinearly (the
/// paper's Sec. 5).
///
/// Built by [`SpectralTable::build`] from a [`TableSpec`]; holds only the spec's channels. The
/// storage precision `T` is `f32` (default: half the memory, and interpolation errors dwarf its
/// 6·10⁻⁸ rounding) or `f64`.
///
/// # Edge cases
/// Lookups never fail: cos θ₀ is clamped to the table's angle range (which lies in [0, 1]), the
/// wavelength to the table's wavelength range. NaN cos θ₀ is treated as 0 (grazing, the largest
/// angle of the table), NaN wavelength as the shortest wavelength of the table; ±∞ clamp to the
/// nearer end. At a node the lookup returns the stored value exactly.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectralTable<T: TableValue = f32> {
    channels: Vec<Channel>,
    angle_param: AngleParam,
    angle: Axis,
    wavelength: Axis,
    /// Channel-major, then angle node, then wavelength node.
    values: Vec<T>,
    report: BuildReport,
    /// Whether hero lookups may run the AVX2 kernel: this CPU has it and every plane's corners
    /// are in bounds ([`Grid::new`]), checked once here instead of per lookup.
    hero_vector: bool,
}

/// One channel of a [`SpectralTable`], ready for lookups (see [`SpectralTable::plane`]).
#[derive(Debug, Clone, Copy)]
pub struct Plane<'a, T: TableValue = f32> {
    angle: Locator<'a>,
    wavelength: Locator<'a>,
    param: AngleParam,
    stride: usize,
    values: &'a [T],
    /// Both axes uniform and u = cos θ₀: the lean path.
    fast: bool,
    /// Hero sets may take the AVX2 kernel (see [`SpectralTable`]'s field).
    #[cfg_attr(not(all(target_arch = "x86_64", feature = "std")), allow(dead_code))]
    hero_vector: bool,
}

impl<T: TableValue> Plane<'_, T> {
    /// The channel's value at incidence `cos_theta` and vacuum wavelength `wavelength_nm`,
    /// interpolated bilinearly in (angle coordinate, wavelength). Never fails (see the table's edge
    /// cases).
    #[inline]
    pub fn lookup(&self, cos_theta: f64, wavelength_nm: f64) -> T {
        if self.fast {
            return self.lookup_fast(cos_theta, wavelength_nm);
        }
        self.lookup_general(cos_theta, wavelength_nm)
    }

    /// Uniform axes and u = cos θ₀: two multiplies, two clamps, four loads.
    #[inline(always)]
    fn lookup_fast(&self, cos_theta: f64, wavelength_nm: f64) -> T {
        // The axis lies within [0, 1]: its own clamp is the clamp of cos θ₀.
        let (ia, ta) = self.angle.locate_uniform(cos_theta);
        let (iw, tw) = self.wavelength.locate_uniform(wavelength_nm);
        let k = ia * self.stride + iw;
        let lo = &self.values[k..k + 2];
        let hi = &self.values[k + self.stride..k + self.stride + 2];
        T::bilerp([lo[0], lo[1], hi[0], hi[1]], ta, tw)
    }

    /// [`Plane::lookup_fast`] over many queries, 16 at a time: cell offsets and fractions first
    /// (a loop the compiler vectorises), then the four loads and the lerps.
    #[inline(always)]
    fn lookup_fast_batch(&self, cos_theta: &[f64], wavelength_nm: &[f64], out: &mut [T]) {
        const L: usize = 16;
        let stride = self.stride;
        let mut chunks = out.chunks_exact_mut(L);
        let mut base = 0;
        for o in &mut chunks {
            let c: &[f64; L] = cos_theta[base..base + L].try_into().unwrap();
            let w: &[f64; L] = wavelength_nm[base..base + L].try_into().unwrap();
            let mut k = [0usize; L];
            let mut ta = [0f64; L];
            let mut tw = [0f64; L];
            for l in 0..L {
                let (ia, a) = self.angle.locate_uniform(c[l]);
                let (iw, b) = self.wavelength.locate_uniform(w[l]);
                k[l] = ia * stride + iw;
                ta[l] = a;
                tw[l] = b;
            }
            let mut v = [[T::default(); L]; 4];
            for l in 0..L {
                let cell = &self.values[k[l]..k[l] + stride + 2];
                v[0][l] = cell[0];
                v[1][l] = cell[1];
                v[2][l] = cell[stride];
                v[3][l] = cell[stride + 1];
            }
            for l in 0..L {
                o[l] = T::bilerp([v[0][l], v[1][l], v[2][l], v[3][l]], ta[l], tw[l]);
            }
            base += L;
        }
        for ((o, &c), &w) in chunks
            .into_remainder()
            .iter_mut()
            .zip(&cos_theta[base..])
            .zip(&wavelength_nm[base..])
        {
            *o = self.lookup_fast(c, w);
        }
    }

    #[inline(never)]
    fn lookup_general(&self, cos_theta: f64, wavelength_nm: f64) -> T {
        self.lookup_coordinate(self.coordinate(cos_theta), wavelength_nm)
    }

    /// The angle coordinate of cos θ₀ (clamped to [0, 1], NaN to 0) for the general path.
    #[inline(always)]
    fn coordinate(&self, cos_theta: f64) -> f64 {
        let c = clamp_fast(cos_theta, 1.0);
        if self.param == AngleParam::CosTheta {
            c
        } else {
            coordinate_slow(self.param, c)
        }
    }

    /// The channel's spectrum at incidence `cos_theta`: `out[j]` at the table's `j`-th wavelength
    /// node ([`SpectralTable::wavelength_axis`]), interpolated linearly in the angle coordinate
    /// only. Bit for bit [`Plane::lookup`] at those wavelengths, at the cost of one cell search
    /// and a lerp of two contiguous rows: the lookup for a spectral renderer that works on the
    /// table's wavelengths (build the table on the renderer's bins).
    ///
    /// ```
    /// # use multifilm::{Layer, Material, Stack};
    /// # use multifilm::table::{Channel, SpectralTable, TableSpec};
    /// let film = Layer::new(Material::constant(1.38, 0.0)?, 100.0);
    /// let stack = Stack::with_ambient_index(1.0, vec![film], Material::constant(1.52, 0.0)?)?;
    /// let spec = TableSpec::reflectance()
    ///     .with_wavelength_range_nm(400.0, 700.0)
    ///     .with_uniform_nodes(46, 31);
    /// let table: SpectralTable = SpectralTable::build(&stack, &spec)?;
    /// let r = table.plane(Channel::R)?;
    /// let mut spectrum = vec![0f32; table.wavelength_axis().len()];
    /// r.lookup_spectrum_into(0.8, &mut spectrum);
    /// assert_eq!(spectrum[10], r.lookup(0.8, table.wavelength_axis().nodes()[10]));
    /// # Ok::<(), multifilm::Error>(())
    /// ```
    ///
    /// # Panics
    /// If `out.len()` is not the number of wavelength nodes.
    pub fn lookup_spectrum_into(&self, cos_theta: f64, out: &mut [T]) {
        assert_eq!(out.len(), self.stride, "one output per wavelength node");
        let (ia, ta) = if self.fast {
            self.angle.locate_uniform(cos_theta)
        } else {
            self.angle.locate(self.coordinate(cos_theta))
        };
        super::lerp_rows(self.values, ia, ta, out);
    }

    /// The channel at one incidence and a hero set of wavelengths (a spectral path tracer's N
    /// wavelengths of one hit): `out[k]` is [`Plane::lookup`]`(cos_theta, wavelengths_nm[k])`, bit
    /// for bit, with one angle search for all. Never fails, for any N (see the table's edge
    /// cases); does not allocate.
    ///
    /// ```
    /// # use multifilm::{Layer, Material, Stack};
    /// # use multifilm::table::{Channel, SpectralTable, TableSpec};
    /// let film = Layer::new(Material::constant(1.38, 0.0)?, 100.0);
    /// let stack = Stack::with_ambient_index(1.0, vec![film], Material::constant(1.52, 0.0)?)?;
    /// let table: SpectralTable = SpectralTable::build(&stack, &TableSpec::reflectance())?;
    /// let r = table.plane(Channel::R)?;
    /// // λ₀ = 420 nm and its three rotations by 117.5 nm.
    /// let hero = r.lookup_hero(0.6, [420.0, 537.5, 655.0, 772.5]);
    /// assert_eq!(hero[2], r.lookup(0.6, 655.0));
    /// # Ok::<(), multifilm::Error>(())
    /// ```
    #[inline]
    pub fn lookup_hero<const N: usize>(&self, cos_theta: f64, wavelengths_nm: [f64; N]) -> [T; N] {
        let mut out = [T::default(); N];
        self.hero(cos_theta, &wavelengths_nm, &mut out);
        out
    }

    /// [`Plane::lookup_hero`] for a hero set whose size is known at run time only.
    ///
    /// # Panics
    /// If `out.len() != wavelengths_nm.len()`.
    #[inline]
    pub fn lookup_hero_into(&self, cos_theta: f64, wavelengths_nm: &[f64], out: &mut [T]) {
        assert_eq!(out.len(), wavelengths_nm.len(), "one output per wavelength");
        self.hero(cos_theta, wavelengths_nm, out);
    }

    /// The hero lookup: the angle's two rows once, then a lerp in wavelength per lane, in the
    /// operations of [`Plane::lookup`] (so bit for bit its values). On a CPU with AVX2 the
    /// wavelengths go 4 at a time through [`gather::hero4`] (cells found in one vector, corners
    /// by scalar loads; a hero set of exactly 4 on a uniform cos θ₀ table also finds its angle
    /// there): measured one call at a time (`benches/table.rs`), 11.3 ns per set of 4 on a
    /// uniform 90 × 81 table against 19.3 ns for the scalar loop.
    #[inline(always)]
    fn hero(&self, cos_theta: f64, wavelengths_nm: &[f64], out: &mut [T]) {
        #[cfg(all(target_arch = "x86_64", feature = "std"))]
        if self.fast && self.hero_vector {
            if let (Ok(o), &[w0, w1, w2, w3]) = (<&mut [T; 4]>::try_from(&mut *out), wavelengths_nm)
            {
                // SAFETY: `hero_vector` says this CPU has AVX2 and FMA and that the plane's
                // corners are in bounds (Grid::new); `fast` says the angle axis is uniform.
                #[allow(unsafe_code)]
                unsafe {
                    let (a, w, v, s) = (&self.angle, &self.wavelength, self.values, self.stride);
                    gather::hero4_cos(a, w, v, s, cos_theta, w0, w1, w2, w3, o)
                };
                return;
            }
        }
        let (ia, ta) = self.angle_cell(cos_theta);
        let (wavelengths_nm, out) = self.hero_by_fours(ia, ta, wavelengths_nm, out);
        if out.is_empty() {
            return;
        }
        let stride = self.stride;
        let (lo, hi) = self.values[ia * stride..(ia + 2) * stride].split_at(stride);
        for (o, &w) in out.iter_mut().zip(wavelengths_nm) {
            let (iw, tw) = if self.fast {
                self.wavelength.locate_uniform(w)
            } else {
                self.wavelength.locate(w)
            };
            let (a, b) = (&lo[iw..iw + 2], &hi[iw..iw + 2]);
            *o = T::bilerp([a[0], a[1], b[0], b[1]], ta, tw);
        }
    }

    /// The angle cell of `cos_theta` and the fraction in it.
    #[inline(always)]
    fn angle_cell(&self, cos_theta: f64) -> (usize, f64) {
        if self.fast {
            self.angle.locate_uniform(cos_theta)
        } else {
            self.angle.locate(self.coordinate(cos_theta))
        }
    }

    /// The leading hero wavelengths in groups of 4 through the AVX2 kernel
    /// ([`gather::hero4`]) where the CPU has it: returns the wavelengths and outputs left.
    #[inline(always)]
    fn hero_by_fours<'w, 'o>(
        &self,
        ia: usize,
        ta: f64,
        wavelengths_nm: &'w [f64],
        out: &'o mut [T],
    ) -> (&'w [f64], &'o mut [T]) {
        #[cfg(all(target_arch = "x86_64", feature = "std"))]
        if self.hero_vector && out.len() >= 4 {
            let n = out.len() / 4 * 4;
            let row = ia * self.stride;
            let sets = out[..n].as_chunks_mut::<4>().0.iter_mut();
            for (o, &[w0, w1, w2, w3]) in sets.zip(wavelengths_nm.as_chunks::<4>().0) {
                // SAFETY: `hero_vector` says this CPU has AVX2 and FMA and that the plane's
                // corners are in bounds (Grid::new); `ia` is a cell of the angle axis (its
                // locate clamps).
                #[allow(unsafe_code)]
                unsafe {
                    let (v, s) = (self.values, self.stride);
                    gather::hero4(&self.wavelength, v, s, row, ta, w0, w1, w2, w3, o)
                };
            }
            return (&wavelengths_nm[n..], &mut out[n..]);
        }
        let _ = (ia, ta);
        (wavelengths_nm, out)
    }

    /// The lookup at angle coordinate `u` (in [`SpectralTable::angle_param`]; clamped).
    #[inline(always)]
    pub fn lookup_coordinate(&self, u: f64, wavelength_nm: f64) -> T {
        let (ia, ta) = self.angle.locate(u);
        let (iw, tw) = self.wavelength.locate(wavelength_nm);
        let k = ia * self.stride + iw;
        let lo = &self.values[k..k + 2];
        let hi = &self.values[k + self.stride..k + self.stride + 2];
        T::bilerp([lo[0], lo[1], hi[0], hi[1]], ta, tw)
    }

    /// [`Plane::lookup`] for many queries: `out[i]` at (`cos_theta[i]`, `wavelength_nm[i]`).
    ///
    /// On uniform cos θ₀ tables this runs the widest vector copy the CPU has ([`Isa::detect`]);
    /// the results are bit-identical to [`Plane::lookup`] whichever copy runs.
    ///
    /// # Panics
    /// If the three slices differ in length.
    pub fn lookup_into(&self, cos_theta: &[f64], wavelength_nm: &[f64], out: &mut [T]) {
        self.lookup_into_isa(Isa::detect(), cos_theta, wavelength_nm, out);
    }

    /// [`Plane::lookup_into`] through the copy for `isa`, for comparing copies (the results are
    /// the same bits).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if this CPU cannot run `isa`.
    ///
    /// # Panics
    /// If the three slices differ in length.
    pub fn lookup_into_with(
        &self,
        isa: Isa,
        cos_theta: &[f64],
        wavelength_nm: &[f64],
        out: &mut [T],
    ) -> Result<()> {
        let isa = crate::kernel::checked_isa(isa)?;
        self.lookup_into_isa(isa, cos_theta, wavelength_nm, out);
        Ok(())
    }

    fn lookup_into_isa(&self, isa: Isa, cos_theta: &[f64], wavelength_nm: &[f64], out: &mut [T]) {
        assert!(
            cos_theta.len() == out.len() && wavelength_nm.len() == out.len(),
            "query and output slices must have the same length"
        );
        #[cfg(all(target_arch = "x86_64", feature = "std"))]
        let done = if self.param == AngleParam::CosTheta {
            self.gather(isa, cos_theta, wavelength_nm, out)
        } else {
            0
        };
        #[cfg(not(all(target_arch = "x86_64", feature = "std")))]
        let done = {
            let _ = isa;
            0
        };
        let (cos_theta, wavelength_nm) = (&cos_theta[done..], &wavelength_nm[done..]);
        let out = &mut out[done..];
        if self.fast {
            self.lookup_fast_batch(cos_theta, wavelength_nm, out);
        } else {
            let queries = out.iter_mut().zip(cos_theta).zip(wavelength_nm);
            for ((o, &c), &w) in queries {
                *o = self.lookup(c, w);
            }
        }
    }

    /// The explicit gather kernels for `isa` on x86_64 (`gather.rs`), for u = cos θ₀ tables;
    /// returns how many leading queries they did (0 where there is no such kernel).
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    fn gather(&self, isa: Isa, cos_theta: &[f64], wavelength_nm: &[f64], out: &mut [T]) -> usize {
        if let Some(grid) = Grid::new(self.angle, self.wavelength, self.stride, self.values) {
            if isa == Isa::Avx512 && isa.is_available() {
                // SAFETY: this CPU has AVX-512F, AVX2 and FMA (checked just above).
                #[allow(unsafe_code)]
                return unsafe { gather::batch8(&grid, cos_theta, wavelength_nm, out) };
            }
            if isa == Isa::Avx2Fma && isa.is_available() {
                // SAFETY: this CPU has AVX2 and FMA (checked just above).
                #[allow(unsafe_code)]
                return unsafe { gather::batch4(&grid, cos_theta, wavelength_nm, out) };
            }
        }
        0
    }
}

/// Whether hero lookups on planes of this shape may run the AVX2 kernel ([`gather::hero4`]):
/// the CPU has AVX2 and FMA and a plane's corners are in bounds (every plane has the same shape).
fn hero_vector<T>(angle: &Axis, wavelength: &Axis, plane: &[T]) -> bool {
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    {
        Isa::detect() != Isa::Portable
            && Grid::new(
                angle.locator(),
                wavelength.locator(),
                wavelength.len(),
                plane,
            )
            .is_some()
    }
    #[cfg(not(all(target_arch = "x86_64", feature = "std")))]
    {
        let _ = (angle, wavelength, plane);
        false
    }
}

/// The angle coordinate for the parameters that need a function call (kept out of line so the
/// cos θ₀ path does not pay for its register pressure).
#[inline(never)]
fn coordinate_slow(param: AngleParam, cos_theta: f64) -> f64 {
    param.from_cos(cos_theta)
}

impl<T: TableValue> SpectralTable<T> {
    /// Builds the table `spec` asks for: a fixed uniform grid, or, with a tolerance, the
    /// error-controlled refinement (see the module docs and [`BuildReport`]).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an invalid spec (see [`TableSpec::validate`]), a default
    /// wavelength range outside the materials' common range, or a tolerance that cannot be met
    /// (the message names the limit reached); any error of [`Stack::sample`] at a wavelength of
    /// the range (e.g. a material without data there).
    pub fn build(stack: &Stack, spec: &TableSpec) -> Result<Self> {
        Self::build_from(stack, spec)
    }

    /// [`SpectralTable::build`] for any [`SpectralSource`] (a smooth stack's R and T, or another
    /// function of incidence and wavelength).
    ///
    /// # Errors
    /// As [`SpectralTable::build`], and the source's own errors (e.g. a channel it cannot give).
    pub fn build_from<S: SpectralSource>(source: &S, spec: &TableSpec) -> Result<Self> {
        spec.validate()?;
        source.supports(&spec.channels)?;
        Self::build_on(source, &spec.channels, &spec.grid)
    }

    /// The build of validated `channels` on `grid` (validated here).
    pub(crate) fn build_on<S: SpectralSource>(
        source: &S,
        channels: &[Channel],
        grid: &TableGrid,
    ) -> Result<Self> {
        grid.validate("table spec")?;
        let (range, note) = wavelength_range(source, grid)?;
        let mut table = if grid.tolerance.is_some() {
            super::adaptive::build(source, channels, grid, range)?
        } else {
            Self::build_fixed(source, channels, grid, range)?
        };
        table.report.range_note = note;
        Ok(table)
    }

    fn build_fixed<S: SpectralSource>(
        source: &S,
        channels: &[Channel],
        grid: &TableGrid,
        (w0, w1): (f64, f64),
    ) -> Result<Self> {
        let (u0, u1) = grid.angle_coordinate_range();
        let angle = Axis::uniform(u0, u1, grid.angle_nodes);
        let wavelength = Axis::uniform(w0, w1, grid.wavelength_nodes);
        let (mut table, evaluations) =
            Self::evaluate(source, channels, grid.angle_param, angle, wavelength)?;
        table.report.evaluations = evaluations;
        if grid.error_check == ErrorCheck::BetweenNodes {
            let check = super::adaptive::check(source, &table, 0x5eed)?;
            table.report.max_error_checked = Some(check.max_error);
            table.report.check_points = check.points;
            table.report.evaluations += check.points;
        }
        Ok(table)
    }

    /// Evaluates the stack at every node of the given axes.
    pub(crate) fn evaluate<S: SpectralSource>(
        stack: &S,
        channels: &[Channel],
        angle_param: AngleParam,
        angle: Axis,
        wavelength: Axis,
    ) -> Result<(Self, usize)> {
        let na = angle.len();
        let nw = wavelength.len();
        let plane = na * nw;
        let mut values = vec![T::default(); channels.len() * plane];
        let cos: Vec<f64> = angle
            .nodes()
            .iter()
            .map(|&u| angle_param.to_cos(u))
            .collect();
        let mut scratch = vec![0.0; channels.len()];
        for (iw, &w) in wavelength.nodes().iter().enumerate() {
            let sample = stack.sample(w)?;
            for (ia, &c) in cos.iter().enumerate() {
                S::values(&sample, c, channels, &mut scratch);
                for (ic, &v) in scratch.iter().enumerate() {
                    values[ic * plane + ia * nw + iw] = T::from_f64(v);
                }
            }
        }
        let report = BuildReport {
            angle_nodes: na,
            wavelength_nodes: nw,
            uniform_axes: UniformAxes {
                angle: angle.is_uniform(),
                wavelength: wavelength.is_uniform(),
            },
            passes: 1,
            ..BuildReport::default()
        };
        let hero_vector = hero_vector(&angle, &wavelength, &values[..plane]);
        Ok((
            Self {
                channels: channels.to_vec(),
                angle_param,
                angle,
                wavelength,
                values,
                report,
                hero_vector,
            },
            plane,
        ))
    }

    /// Assembles a table from its parts (used by loading; the caller has checked the sizes).
    #[cfg_attr(not(feature = "serde"), allow(dead_code))]
    pub(crate) fn from_parts(
        channels: Vec<Channel>,
        angle_param: AngleParam,
        angle: Axis,
        wavelength: Axis,
        values: Vec<T>,
        report: BuildReport,
    ) -> Self {
        let plane = angle.len() * wavelength.len();
        let hero_vector = hero_vector(&angle, &wavelength, &values[..plane.min(values.len())]);
        Self {
            channels,
            angle_param,
            angle,
            wavelength,
            values,
            report,
            hero_vector,
        }
    }

    pub(crate) fn report_mut(&mut self) -> &mut BuildReport {
        &mut self.report
    }

    /// The tabulated channels, in storage order.
    pub fn channels(&self) -> &[Channel] {
        &self.channels
    }

    /// The angular coordinate of the angle axis.
    pub fn angle_param(&self) -> AngleParam {
        self.angle_param
    }

    /// The angle axis, in the coordinate [`SpectralTable::angle_param`] (increasing).
    pub fn angle_axis(&self) -> &Axis {
        &self.angle
    }

    /// cos θ₀ at each angle node (in the order of the angle axis).
    pub fn angle_nodes_cos_theta(&self) -> Vec<f64> {
        self.angle
            .nodes()
            .iter()
            .map(|&u| self.angle_param.to_cos(u))
            .collect()
    }

    /// The wavelength axis in nm.
    pub fn wavelength_axis(&self) -> &Axis {
        &self.wavelength
    }

    /// What the build did.
    pub fn report(&self) -> &BuildReport {
        &self.report
    }

    /// All values: channel-major, then angle node, then wavelength node.
    pub fn values(&self) -> &[T] {
        &self.values
    }

    /// Bytes the table occupies (values and axes; the struct itself is not counted).
    pub fn bytes(&self) -> usize {
        self.values.len() * T::BYTES + self.angle.bytes() + self.wavelength.bytes()
    }

    /// The lookup view of one channel.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if the table does not hold `channel`.
    pub fn plane(&self, channel: Channel) -> Result<Plane<'_, T>> {
        let ic = self
            .channels
            .iter()
            .position(|c| *c == channel)
            .ok_or_else(|| Error::InvalidParameter {
                what: "table channel".into(),
                reason: format!(
                    "{} is not in this table (it holds {})",
                    channel.name(),
                    self.channels
                        .iter()
                        .map(|c| c.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            })?;
        Ok(self.plane_at(ic))
    }

    #[inline]
    pub(crate) fn plane_at(&self, ic: usize) -> Plane<'_, T> {
        let plane = self.angle.len() * self.wavelength.len();
        Plane {
            angle: self.angle.locator(),
            wavelength: self.wavelength.locator(),
            param: self.angle_param,
            stride: self.wavelength.len(),
            values: &self.values[ic * plane..(ic + 1) * plane],
            fast: self.angle_param == AngleParam::CosTheta
                && self.angle.is_uniform()
                && self.wavelength.is_uniform(),
            hero_vector: self.hero_vector,
        }
    }

    /// Every channel at one query, in [`SpectralTable::channels`] order (one cell search for all).
    ///
    /// # Panics
    /// If `out.len() != self.channels().len()`.
    #[inline]
    pub fn lookup_all(&self, cos_theta: f64, wavelength_nm: f64, out: &mut [T]) {
        assert_eq!(out.len(), self.channels.len(), "one output per channel");
        let u = self.angle_param.from_cos(clamp_fast(cos_theta, 1.0));
        let (ia, ta) = self.angle.locator().locate(u);
        let (iw, tw) = self.wavelength.locator().locate(wavelength_nm);
        let stride = self.wavelength.len();
        let plane = self.angle.len() * stride;
        let k = ia * stride + iw;
        for (ic, o) in out.iter_mut().enumerate() {
            let v = &self.values[ic * plane..(ic + 1) * plane];
            *o = T::bilerp([v[k], v[k + 1], v[k + stride], v[k + stride + 1]], ta, tw);
        }
    }
}

/// A function of incidence and wavelength that a [`SpectralTable`] can tabulate.
///
/// Implemented for [`Stack`] (R and T of a smooth stack, every [`Channel`]).
pub trait SpectralSource {
    /// The source at one wavelength, ready for evaluation at any angle.
    type Sample;
    /// The source at `wavelength_nm`.
    ///
    /// # Errors
    /// Whatever makes the source invalid there (for a stack, as [`Stack::sample`]).
    fn sample(&self, wavelength_nm: f64) -> Result<Self::Sample>;
    /// The values of `channels` at incidence cos θ₀ into `out` (one per channel).
    fn values(sample: &Self::Sample, cos_theta: f64, channels: &[Channel], out: &mut [f64]);
    /// Checks that the source can give every channel (the default accepts all).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming a channel the source cannot give.
    fn supports(&self, channels: &[Channel]) -> Result<()> {
        let _ = channels;
        Ok(())
    }
    /// The wavelengths where the source is defined, if limited (the default: unlimited). A grid
    /// without a wavelength range covers [`DEFAULT_WAVELENGTH_RANGE_NM`] narrowed to this.
    fn defined_range_nm(&self) -> Option<DefinedRange> {
        None
    }
}

/// Where a [`SpectralSource`] is defined: the common wavelength range of a stack's materials.
#[derive(Debug, Clone, PartialEq)]
pub struct DefinedRange {
    /// The shortest wavelength, nm.
    pub min_nm: f64,
    /// The longest wavelength, nm.
    pub max_nm: f64,
    /// What sets each end, e.g. `Si_Green2008 (250–1450 nm)`.
    pub limited_by: String,
}

impl DefinedRange {
    /// The common range of `stack`'s materials that fail outside their data (materials that
    /// clamp, and constants, do not limit it); `None` if no material limits it.
    pub fn of_stack(stack: &Stack) -> Option<Self> {
        let materials = core::iter::once(stack.ambient())
            .chain(stack.layers().iter().map(|l| &l.material))
            .chain(core::iter::once(stack.substrate()));
        let mut found: Option<(f64, f64, String, String)> = None;
        for m in materials {
            if m.out_of_range() != crate::material::OutOfRange::Error {
                continue;
            }
            let Some((a, b)) = m.range_nm() else { continue };
            let what = || format!("{} ({a}–{b} nm)", m.name());
            let (lo, hi, lo_by, hi_by) =
                found.get_or_insert_with(|| (f64::NEG_INFINITY, f64::INFINITY, what(), what()));
            if a > *lo {
                *lo = a;
                *lo_by = what();
            }
            if b < *hi {
                *hi = b;
                *hi_by = what();
            }
        }
        found.map(|(min_nm, max_nm, lo_by, hi_by)| Self {
            min_nm,
            max_nm,
            limited_by: if lo_by == hi_by {
                lo_by
            } else {
                format!("{lo_by} and {hi_by}")
            },
        })
    }
}

/// The wavelength range a build covers: the grid's, or the default narrowed to the source's
/// defined range (with a note saying so).
fn wavelength_range<S: SpectralSource>(
    source: &S,
    grid: &TableGrid,
) -> Result<((f64, f64), Option<String>)> {
    if let Some(range) = grid.wavelength_range_nm {
        return Ok((range, None));
    }
    let (d0, d1) = DEFAULT_WAVELENGTH_RANGE_NM;
    let Some(defined) = source.defined_range_nm() else {
        return Ok(((d0, d1), None));
    };
    let (w0, w1) = (d0.max(defined.min_nm), d1.min(defined.max_nm));
    if w0 >= w1 {
        return Err(Error::InvalidParameter {
            what: "table spec wavelength_range_nm".into(),
            reason: format!(
                "the default {d0}–{d1} nm lies outside the materials' common range {}–{} nm, set by {}",
                defined.min_nm, defined.max_nm, defined.limited_by
            ),
        });
    }
    let note = (w0 > d0 || w1 < d1).then(|| {
        format!(
            "the default {d0}–{d1} nm narrowed to {w0}–{w1} nm, the range of {}",
            defined.limited_by
        )
    });
    Ok(((w0, w1), note))
}

impl SpectralSource for Stack {
    type Sample = SampledStack;

    fn sample(&self, wavelength_nm: f64) -> Result<SampledStack> {
        Stack::sample(self, wavelength_nm)
    }

    fn values(sample: &SampledStack, cos_theta: f64, channels: &[Channel], out: &mut [f64]) {
        channel_values(sample, cos_theta, channels, out);
    }

    fn defined_range_nm(&self) -> Option<DefinedRange> {
        DefinedRange::of_stack(self)
    }
}

/// The values of `channels` at one sample and cos θ₀ into `out` (R only skips τ).
fn channel_values(sample: &SampledStack, cos_theta: f64, channels: &[Channel], out: &mut [f64]) {
    let needs_t = channels
        .iter()
        .any(|c| c.quantity == Quantity::Transmittance);
    if needs_t {
        let r = sample.evaluate(cos_theta);
        for (o, c) in out.iter_mut().zip(channels) {
            *o = c.of(&r);
        }
    } else {
        let reflectance = sample.reflectance(cos_theta);
        let r = crate::recurrence::Response {
            reflectance,
            ..Default::default()
        };
        for (o, c) in out.iter_mut().zip(channels) {
            *o = c.of(&r);
        }
    }
}
