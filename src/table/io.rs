//! Saving and loading tables as JSON (feature `serde`).
//!
//! A file is one JSON object whose first fields are `format` ([`FORMAT_NAME`]), `version`
//! ([`FORMAT_VERSION`]) and `kind` (`spectral`, `colour` or `band`). Floating-point numbers that must
//! round-trip exactly (axis ends, steps) are written as strings in Rust's shortest round-trip
//! notation, and the table values as the lowercase hex of their little-endian bytes, with an
//! FNV-1a 64-bit checksum of those bytes; so save → load is bit-exact, and a corrupted value is
//! reported rather than silently loaded. Everything is checked on load: format, version, kind,
//! precision, channel names, axis recipes, sizes, checksum.
//!
//! # Limits
//! A table file may hold at most [`MAX_TABLE_BYTES`] (enough for the largest table a build can
//! make: 6 channels of [`super::MAX_VALUES`] f64 values). The size is checked before the file is
//! read; every size a file claims (axis nodes, channels, bins) is checked against the build's
//! limits before anything is allocated for it, and the value count against the length of
//! `values_hex` before it is decoded. Loading holds the text and the decoded values (at most
//! 1.5 times the file size), nothing else of that size.

use serde::{Deserialize, Serialize};

use super::axis::{Axis, AxisRange, Recipe};
use super::{
    AngleParam, BandReport, BandTable, BuildReport, Channel, ColourReport, ColourTable, Quantity,
    SpectralTable, TableValue, UniformAxes, UnresolvedRegion,
};
use crate::colour::{Bins, Xyz};
use crate::error::{Error, Result};

/// The `format` field of every table file.
pub const FORMAT_NAME: &str = "multifilm-table";
/// The file-format version this build writes and reads.
pub const FORMAT_VERSION: u64 = 1;
/// The largest table file (or text) this build loads: the hex of 6 channels of
/// [`super::MAX_VALUES`] f64 values, plus 16 MiB for the rest (about 1.6 GB).
pub const MAX_TABLE_BYTES: usize = 6 * super::MAX_VALUES * 8 * 2 + (16 << 20);

fn parse_err(message: impl Into<String>) -> Error {
    Error::Parse {
        message: message.into(),
    }
}

/// An f64 written as a string in Rust's shortest round-trip form (exact both ways).
#[derive(Serialize, Deserialize, Clone, Copy)]
#[serde(transparent)]
pub(crate) struct Exact(#[serde(with = "exact")] pub f64);

mod exact {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(x: &f64, s: S) -> core::result::Result<S::Ok, S::Error> {
        s.serialize_str(&format!("{x:?}"))
    }

    /// A finite number: `NaN` and `inf` parse as f64 but no table writes them (a NaN in a report
    /// would also make the loaded table unequal to itself).
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> core::result::Result<f64, D::Error> {
        let text = String::deserialize(d)?;
        let clipped: String = text.chars().take(40).collect();
        match text.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            Ok(_) => Err(serde::de::Error::custom(format!(
                "'{clipped}' is not a finite number"
            ))),
            Err(_) => Err(serde::de::Error::custom(format!(
                "'{clipped}' is not a number"
            ))),
        }
    }
}

#[derive(Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub(crate) enum AxisFile {
    Uniform {
        start: Exact,
        end: Exact,
        count: usize,
    },
    Dyadic {
        start: Exact,
        base_step: Exact,
        levels: u32,
        positions: Vec<u64>,
    },
}

impl AxisFile {
    pub(crate) fn of(axis: &Axis) -> Self {
        match axis.recipe().clone() {
            Recipe::Uniform { start, end, count } => AxisFile::Uniform {
                start: Exact(start),
                end: Exact(end),
                count,
            },
            Recipe::Dyadic {
                start,
                base_step,
                levels,
                positions,
            } => AxisFile::Dyadic {
                start: Exact(start),
                base_step: Exact(base_step),
                levels,
                positions,
            },
        }
    }

    /// The `cos_theta_axis` of a 1-D table: uniform within [0, 1].
    fn uniform_cos_axis(self) -> Result<Axis> {
        let axis = self.axis("cos_theta_axis")?;
        if !axis.is_uniform() || axis.range().first < 0.0 || axis.range().last > 1.0 {
            return Err(parse_err(
                "table file cos_theta_axis must be uniform within [0, 1]",
            ));
        }
        Ok(axis)
    }

    pub(crate) fn axis(self, what: &str) -> Result<Axis> {
        let recipe = match self {
            AxisFile::Uniform { start, end, count } => Recipe::Uniform {
                start: start.0,
                end: end.0,
                count,
            },
            AxisFile::Dyadic {
                start,
                base_step,
                levels,
                positions,
            } => Recipe::Dyadic {
                start: start.0,
                base_step: base_step.0,
                levels,
                positions,
            },
        };
        let axis =
            Axis::from_recipe(recipe).map_err(|e| parse_err(format!("table file {what}: {e}")))?;
        // A recipe can be valid in integers and still place nodes that coincide in f64 (a step
        // of 1e-288 at 0.34): the cell search needs strictly increasing finite nodes.
        let nodes = axis.nodes();
        if !(nodes.iter().all(|x| x.is_finite()) && nodes.windows(2).all(|w| w[1] > w[0])) {
            return Err(parse_err(format!(
                "table file {what}: its nodes are not finite and strictly increasing"
            )));
        }
        Ok(axis)
    }
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ReportFile {
    angle_nodes: usize,
    wavelength_nodes: usize,
    uniform_axes: (bool, bool),
    tolerance: Option<Exact>,
    max_error_checked: Option<Exact>,
    check_points: usize,
    evaluations: usize,
    passes: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    range_note: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    unresolved: Option<UnresolvedFile>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct UnresolvedFile {
    points: usize,
    max_error: Exact,
    cos_theta: [Exact; 2],
    wavelength_nm: [Exact; 2],
}

impl UnresolvedFile {
    fn of(u: &UnresolvedRegion) -> Self {
        Self {
            points: u.points,
            max_error: Exact(u.max_error),
            cos_theta: [Exact(u.cos_theta_min), Exact(u.cos_theta_max)],
            wavelength_nm: [Exact(u.wavelength_min_nm), Exact(u.wavelength_max_nm)],
        }
    }

    fn region(&self) -> UnresolvedRegion {
        UnresolvedRegion {
            points: self.points,
            max_error: self.max_error.0,
            cos_theta_min: self.cos_theta[0].0,
            cos_theta_max: self.cos_theta[1].0,
            wavelength_min_nm: self.wavelength_nm[0].0,
            wavelength_max_nm: self.wavelength_nm[1].0,
        }
    }
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SpectralFile<'a> {
    format: String,
    version: u64,
    kind: String,
    precision: String,
    angle_param: String,
    channels: Vec<String>,
    angle_axis: AxisFile,
    wavelength_axis: AxisFile,
    /// Borrowed from the text when it has no escapes (it never has: hex digits only).
    #[serde(borrow)]
    values_hex: alloc::borrow::Cow<'a, str>,
    checksum_fnv1a64: String,
    report: ReportFile,
}

/// FNV-1a, 64 bits.
pub(crate) fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

pub(crate) fn to_hex(bytes: &[u8]) -> String {
    const DIGITS: &[u8; 16] = b"0123456789abcdef";
    let mut s = String::with_capacity(bytes.len() * 2);
    for &b in bytes {
        s.push(DIGITS[(b >> 4) as usize] as char);
        s.push(DIGITS[(b & 15) as usize] as char);
    }
    s
}

pub(crate) fn from_hex(text: &str, what: &str) -> Result<Vec<u8>> {
    let digit = |c: u8| match c {
        b'0'..=b'9' => Some(c - b'0'),
        b'a'..=b'f' => Some(c - b'a' + 10),
        b'A'..=b'F' => Some(c - b'A' + 10),
        _ => None,
    };
    let raw = text.as_bytes();
    if !raw.len().is_multiple_of(2) {
        return Err(parse_err(format!(
            "table file {what}: odd number of hex digits"
        )));
    }
    raw.chunks_exact(2)
        .enumerate()
        .map(|(i, p)| match (digit(p[0]), digit(p[1])) {
            (Some(h), Some(l)) => Ok(h << 4 | l),
            _ => Err(parse_err(format!(
                "table file {what}: invalid hex digit at character {}",
                2 * i
            ))),
        })
        .collect()
}

pub(crate) fn values_to_hex<T: TableValue>(values: &[T]) -> (String, String) {
    let mut bytes = Vec::with_capacity(values.len() * T::BYTES);
    for &v in values {
        v.put_le(&mut bytes);
    }
    (to_hex(&bytes), format!("{:016x}", fnv1a64(&bytes)))
}

pub(crate) fn values_from_hex<T: TableValue>(
    hex: &str,
    checksum: &str,
    expected: usize,
) -> Result<Vec<T>> {
    // The size first: a file whose axes claim more values than it holds allocates nothing.
    let bytes = expected.checked_mul(T::BYTES);
    if bytes.and_then(|b| b.checked_mul(2)) != Some(hex.len()) {
        return Err(parse_err(format!(
            "table file values_hex holds {} bytes, the axes and channels need {}",
            hex.len() / 2,
            bytes.map_or("more than this build can hold".into(), |b| b.to_string())
        )));
    }
    let raw = from_hex(hex, "values_hex")?;
    let sum = format!("{:016x}", fnv1a64(&raw));
    if sum != checksum.to_ascii_lowercase() {
        return Err(parse_err(format!(
            "table file is corrupt: checksum of values_hex is {sum}, the file says {checksum}"
        )));
    }
    let values: Vec<T> = raw.chunks_exact(T::BYTES).map(T::get_le).collect();
    if values.iter().any(|v| !v.to_f64().is_finite()) {
        return Err(parse_err("table file values_hex holds a non-finite value"));
    }
    Ok(values)
}

/// The three fields every table file starts with, read without building the rest.
#[derive(Deserialize)]
struct Envelope {
    format: Option<serde_json::Value>,
    version: Option<serde_json::Value>,
    kind: Option<serde_json::Value>,
}

/// Checks the text's size, then `format`, `version` and `kind` before anything else, so a file of
/// another version is reported as such, whatever its other fields; then parses the whole file.
pub(crate) fn parse_file<'a, F: Deserialize<'a>>(text: &'a str, kind: &str) -> Result<F> {
    if text.len() > MAX_TABLE_BYTES {
        return Err(parse_err(format!(
            "table file holds {} bytes, more than the limit of {MAX_TABLE_BYTES}",
            text.len()
        )));
    }
    let envelope: Envelope = serde_json::from_str(text).map_err(|e| {
        if e.is_data() {
            parse_err(format!(
                "not a multifilm table file: expected an object with a \"format\": \"{FORMAT_NAME}\" field ({e})"
            ))
        } else {
            parse_err(format!("table file is not valid JSON: {e}"))
        }
    })?;
    check_envelope(&envelope, kind)?;
    serde_json::from_str(text).map_err(|e| parse_err(format!("table file: {e}")))
}

fn check_envelope(envelope: &Envelope, kind: &str) -> Result<()> {
    match envelope.format.as_ref().and_then(|f| f.as_str()) {
        Some(FORMAT_NAME) => {}
        Some(other) => {
            return Err(parse_err(format!(
                "not a multifilm table file: format is '{}', expected '{FORMAT_NAME}'",
                clip(other)
            )));
        }
        None => {
            return Err(parse_err(format!(
                "not a multifilm table file: no \"format\": \"{FORMAT_NAME}\" field"
            )));
        }
    }
    match envelope.version.as_ref().and_then(|v| v.as_u64()) {
        Some(FORMAT_VERSION) => {}
        Some(v) => {
            return Err(parse_err(format!(
                "table file format version {v} is not supported (this build reads version {FORMAT_VERSION})"
            )));
        }
        None => return Err(parse_err("table file has no integer \"version\" field")),
    }
    match envelope.kind.as_ref().and_then(|k| k.as_str()) {
        Some(k) if k == kind => Ok(()),
        Some(k) => Err(parse_err(format!(
            "table file holds a '{}' table, expected a '{kind}' table",
            clip(k)
        ))),
        None => Err(parse_err("table file has no \"kind\" field")),
    }
}

/// A name from a file for an error message, cut to 64 chars.
fn clip(text: &str) -> String {
    match text.char_indices().nth(64) {
        None => text.to_string(),
        Some((i, _)) => format!("{}…", &text[..i]),
    }
}

/// The axes of a spectral file lie where a build puts them: the angle coordinate within its
/// domain ([0, 1], or [0, π/2] for θ; to 8 ulps, the placement of the end nodes), which the lookups
/// rely on (a cos θ₀ axis is its own clamp), and the wavelengths within the materials' domain.
fn check_ranges(param: AngleParam, angle: &Axis, wavelength: &Axis) -> Result<()> {
    let top = if param == AngleParam::Theta {
        core::f64::consts::FRAC_PI_2
    } else {
        1.0
    };
    let AxisRange {
        first: a0,
        last: a1,
    } = angle.range();
    if !(a0 >= 0.0 && a1 <= top * (1.0 + 8.0 * f64::EPSILON)) {
        return Err(parse_err(format!(
            "table file angle_axis spans {a0}..{a1}, outside 0..{top} for angle parameter {}",
            param.name()
        )));
    }
    let AxisRange {
        first: w0,
        last: w1,
    } = wavelength.range();
    let domain = crate::material::MIN_WAVELENGTH_NM..=crate::material::MAX_WAVELENGTH_NM;
    if !(domain.contains(&w0) && domain.contains(&w1)) {
        return Err(parse_err(format!(
            "table file wavelength_axis spans {w0}..{w1} nm, outside {}..{} nm",
            domain.start(),
            domain.end()
        )));
    }
    Ok(())
}

/// The channels of a spectral file: known names, at least one, none twice.
fn channels_of(names: &[String]) -> Result<Vec<Channel>> {
    if names.is_empty() {
        return Err(parse_err("table file has no channels"));
    }
    let mut channels = Vec::with_capacity(names.len().min(6));
    for name in names {
        let c = Channel::from_name(name).map_err(|_| {
            parse_err(format!(
                "unknown table channel '{}' (expected one of R, R_s, R_p, T, T_s, T_p)",
                clip(name)
            ))
        })?;
        if channels.contains(&c) {
            return Err(parse_err(format!("table file lists channel {name} twice")));
        }
        channels.push(c);
    }
    Ok(channels)
}

pub(crate) fn check_precision<T: TableValue>(precision: &str) -> Result<()> {
    if precision != T::NAME {
        return Err(parse_err(format!(
            "table file stores {precision} values, but an {} table was asked for",
            T::NAME
        )));
    }
    Ok(())
}

impl<T: TableValue> SpectralTable<T> {
    /// The table as JSON (see the module docs for the format).
    pub fn to_json(&self) -> String {
        let (values_hex, checksum) = values_to_hex(self.values());
        let r = self.report();
        let file = SpectralFile {
            format: FORMAT_NAME.into(),
            version: FORMAT_VERSION,
            kind: "spectral".into(),
            precision: T::NAME.into(),
            angle_param: self.angle_param().name().into(),
            channels: self.channels().iter().map(|c| c.name().into()).collect(),
            angle_axis: AxisFile::of(self.angle_axis()),
            wavelength_axis: AxisFile::of(self.wavelength_axis()),
            values_hex: values_hex.into(),
            checksum_fnv1a64: checksum,
            report: ReportFile {
                angle_nodes: r.angle_nodes,
                wavelength_nodes: r.wavelength_nodes,
                uniform_axes: (r.uniform_axes.angle, r.uniform_axes.wavelength),
                tolerance: r.tolerance.map(Exact),
                max_error_checked: r.max_error_checked.map(Exact),
                check_points: r.check_points,
                evaluations: r.evaluations,
                passes: r.passes,
                range_note: r.range_note.clone(),
                unresolved: r.unresolved.as_ref().map(UnresolvedFile::of),
            },
        };
        serde_json::to_string(&file).expect("a table always serializes")
    }

    /// A table from [`SpectralTable::to_json`] output, bit-exact.
    ///
    /// # Errors
    /// [`Error::Parse`] naming the problem: not JSON, not a table file, another format version,
    /// another kind or precision, an unknown channel or angle parameter, an invalid axis, a size
    /// mismatch, a checksum mismatch (corruption) or a non-finite value.
    pub fn from_json(text: &str) -> Result<Self> {
        let file: SpectralFile = parse_file(text, "spectral")?;
        check_precision::<T>(&file.precision)?;
        let angle_param = AngleParam::from_name(&file.angle_param).map_err(|_| {
            parse_err(format!(
                "unknown angle parameter '{}'",
                clip(&file.angle_param)
            ))
        })?;
        let channels = channels_of(&file.channels)?;
        let angle = file.angle_axis.axis("angle_axis")?;
        let wavelength = file.wavelength_axis.axis("wavelength_axis")?;
        check_ranges(angle_param, &angle, &wavelength)?;
        let nodes = angle.len() * wavelength.len();
        if nodes > super::MAX_VALUES {
            return Err(parse_err(format!(
                "table file axes have {} × {} nodes, more than {}",
                angle.len(),
                wavelength.len(),
                super::MAX_VALUES
            )));
        }
        let expected = channels.len() * nodes;
        let values = values_from_hex::<T>(&file.values_hex, &file.checksum_fnv1a64, expected)?;
        let r = file.report;
        let report = BuildReport {
            angle_nodes: r.angle_nodes,
            wavelength_nodes: r.wavelength_nodes,
            uniform_axes: UniformAxes {
                angle: r.uniform_axes.0,
                wavelength: r.uniform_axes.1,
            },
            tolerance: r.tolerance.map(|x| x.0),
            max_error_checked: r.max_error_checked.map(|x| x.0),
            check_points: r.check_points,
            evaluations: r.evaluations,
            passes: r.passes,
            range_note: r.range_note,
            unresolved: r.unresolved.as_ref().map(UnresolvedFile::region),
        };
        Ok(Self::from_parts(
            channels,
            angle_param,
            angle,
            wavelength,
            values,
            report,
        ))
    }
}

fn write_file(path: &std::path::Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| Error::Io {
        message: format!("{}: {e}", path.display()),
    })
}

/// The file's text, at most [`MAX_TABLE_BYTES`] (checked before reading).
fn read_file(path: &std::path::Path) -> Result<String> {
    crate::json::read_limited(path, "table file", MAX_TABLE_BYTES)
}

/// `save` and `load` for a table type with `to_json` / `from_json`.
macro_rules! file_io {
    ($name:ident $(<$t:ident: $bound:ident>)?) => {
        impl$(<$t: $bound>)? $name$(<$t>)? {
            #[doc = concat!("Writes [`", stringify!($name), "::to_json`] to `path`.")]
            ///
            /// # Errors
            /// [`Error::Io`] with the path and the system's message.
            pub fn save(&self, path: impl AsRef<std::path::Path>) -> Result<()> {
                write_file(path.as_ref(), &self.to_json())
            }

            #[doc = concat!("Reads a table written by [`", stringify!($name), "::save`].")]
            ///
            /// # Errors
            #[doc = concat!("[`Error::Io`] if the file cannot be read, else as [`", stringify!($name), "::from_json`].")]
            pub fn load(path: impl AsRef<std::path::Path>) -> Result<Self> {
                Self::from_json(&read_file(path.as_ref())?)
            }
        }
    };
}

file_io!(SpectralTable<T: TableValue>);
file_io!(ColourTable);
file_io!(BandTable);

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ColourReportFile {
    angle_nodes: usize,
    tolerance_de2000: Option<Exact>,
    max_de2000: Exact,
    mean_de2000: Exact,
    max_abs_rgb: Exact,
    evaluations: usize,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ColourFile<'a> {
    format: String,
    version: u64,
    kind: String,
    quantity: String,
    white_xyz: [Exact; 3],
    cos_theta_axis: AxisFile,
    /// `[X, Y, Z, R, G, B]` per node as f32.
    #[serde(borrow)]
    values_hex: alloc::borrow::Cow<'a, str>,
    checksum_fnv1a64: String,
    report: ColourReportFile,
}

impl ColourTable {
    /// The table as JSON (format as for spectral tables, `kind` = `colour`).
    pub fn to_json(&self) -> String {
        let (values_hex, checksum) = values_to_hex(self.values());
        let r = self.report();
        let w = self.white();
        let file = ColourFile {
            format: FORMAT_NAME.into(),
            version: FORMAT_VERSION,
            kind: "colour".into(),
            quantity: match self.quantity() {
                Quantity::Reflectance => "R".into(),
                Quantity::Transmittance => "T".into(),
            },
            white_xyz: [Exact(w.x), Exact(w.y), Exact(w.z)],
            cos_theta_axis: AxisFile::of(self.axis()),
            values_hex: values_hex.into(),
            checksum_fnv1a64: checksum,
            report: ColourReportFile {
                angle_nodes: r.angle_nodes,
                tolerance_de2000: r.tolerance_de2000.map(Exact),
                max_de2000: Exact(r.max_de2000),
                mean_de2000: Exact(r.mean_de2000),
                max_abs_rgb: Exact(r.max_abs_rgb),
                evaluations: r.evaluations,
            },
        };
        serde_json::to_string(&file).expect("a table always serializes")
    }

    /// A table from [`ColourTable::to_json`] output, bit-exact.
    ///
    /// # Errors
    /// [`Error::Parse`] as for [`SpectralTable::from_json`].
    pub fn from_json(text: &str) -> Result<Self> {
        let file: ColourFile = parse_file(text, "colour")?;
        let quantity = match file.quantity.as_str() {
            "R" => Quantity::Reflectance,
            "T" => Quantity::Transmittance,
            other => {
                return Err(parse_err(format!(
                    "table file quantity '{}' is not R or T",
                    clip(other)
                )));
            }
        };
        if file
            .white_xyz
            .iter()
            .any(|w| !(w.0.is_finite() && w.0 >= 0.0))
        {
            return Err(parse_err(
                "table file white_xyz must be three finite values >= 0",
            ));
        }
        let axis = file.cos_theta_axis.uniform_cos_axis()?;
        let values =
            values_from_hex::<f32>(&file.values_hex, &file.checksum_fnv1a64, 6 * axis.len())?;
        let [x, y, z] = file.white_xyz;
        let r = file.report;
        let report = ColourReport {
            angle_nodes: r.angle_nodes,
            tolerance_de2000: r.tolerance_de2000.map(|t| t.0),
            max_de2000: r.max_de2000.0,
            mean_de2000: r.mean_de2000.0,
            max_abs_rgb: r.max_abs_rgb.0,
            evaluations: r.evaluations,
        };
        Ok(Self::from_parts(
            quantity,
            axis,
            values,
            Xyz::new(x.0, y.0, z.0),
            report,
        ))
    }
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct BandReportFile {
    angle_nodes: usize,
    max_abs_error: Exact,
    evaluations: usize,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct BandFile<'a> {
    format: String,
    version: u64,
    kind: String,
    channel: String,
    bin_edges_nm: Vec<Exact>,
    cos_theta_axis: AxisFile,
    /// One f32 per bin per node, node after node.
    #[serde(borrow)]
    values_hex: alloc::borrow::Cow<'a, str>,
    checksum_fnv1a64: String,
    report: BandReportFile,
}

impl BandTable {
    /// The table as JSON (format as for spectral tables, `kind` = `band`).
    pub fn to_json(&self) -> String {
        let (values_hex, checksum) = values_to_hex(self.values());
        let r = self.report();
        let file = BandFile {
            format: FORMAT_NAME.into(),
            version: FORMAT_VERSION,
            kind: "band".into(),
            channel: self.channel().name().into(),
            bin_edges_nm: self.bin_edges_nm().iter().map(|&e| Exact(e)).collect(),
            cos_theta_axis: AxisFile::of(self.axis()),
            values_hex: values_hex.into(),
            checksum_fnv1a64: checksum,
            report: BandReportFile {
                angle_nodes: r.angle_nodes,
                max_abs_error: Exact(r.max_abs_error),
                evaluations: r.evaluations,
            },
        };
        serde_json::to_string(&file).expect("a table always serializes")
    }

    /// A table from [`BandTable::to_json`] output, bit-exact.
    ///
    /// # Errors
    /// [`Error::Parse`] as for [`SpectralTable::from_json`], and for bin edges that are not
    /// increasing positive wavelengths.
    pub fn from_json(text: &str) -> Result<Self> {
        let file: BandFile = parse_file(text, "band")?;
        let channel = Channel::from_name(&file.channel)
            .map_err(|_| parse_err(format!("unknown table channel '{}'", clip(&file.channel))))?;
        let bins = Bins::from_edges(file.bin_edges_nm.iter().map(|e| e.0).collect())
            .map_err(|e| parse_err(format!("table file bin_edges_nm: {e}")))?;
        let axis = file.cos_theta_axis.uniform_cos_axis()?;
        let count = bins
            .len()
            .checked_mul(axis.len())
            .filter(|&n| n <= super::MAX_VALUES);
        let Some(count) = count else {
            return Err(parse_err("table file band table is too large"));
        };
        let values = values_from_hex::<f32>(&file.values_hex, &file.checksum_fnv1a64, count)?;
        let r = file.report;
        let report = BandReport {
            angle_nodes: r.angle_nodes,
            max_abs_error: r.max_abs_error.0,
            evaluations: r.evaluations,
        };
        Ok(Self::from_parts(channel, axis, bins, values, report))
    }
}
