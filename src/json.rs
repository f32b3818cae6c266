//! JSON stack files (feature `serde`): the format of `docs/stack-format.md`.
//!
//! ```json
//! {
//!   "ambient": 1.0,
//!   "layers": [
//!     {"material": {"n": 1.4, "k": 0.0}, "thickness_nm": 1000},
//!     {"material": "Ag", "thickness_nm": 5}
//!   ],
//!   "substrate": {"n": 1.0, "k": 6.9},
//!   "roughness": {"rms_height_nm": 25, "correlation_length_nm": 300}
//! }
//! ```
//! Every error names its place (`layers[1].thickness_nm: …`); unknown fields and wrong types are
//! errors, never ignored.
//!
//! # Limits
//! A stack text (or file) may hold at most [`MAX_STACK_BYTES`], a CSV file it names at most
//! [`MAX_CSV_BYTES`], a material name at most [`MAX_NAME_BYTES`]; a stack at most
//! [`crate::stack::MAX_LAYERS`] layers. Larger inputs are an [`Error::Parse`] (or
//! [`Error::Io`]) before anything is allocated for them, so parsing costs at most a bounded
//! multiple of the limit (`docs/robustness.md`).

use std::io::Read;
use std::path::{Path, PathBuf};

use serde_json::{Map, Value};

use crate::error::{Error, Result};
use crate::material::{Formula, Material};
use crate::stack::{Layer, Roughness, Stack};

/// The largest stack text [`stack_from_str`] and [`load_stack`] accept: 8 MiB (a stack with a
/// 100 000-row inline table is about 3 MiB). Parsing holds the text and its JSON tree, at most
/// about 17 times this.
pub const MAX_STACK_BYTES: usize = 8 << 20;
/// The largest CSV file a stack may name: 64 MiB.
pub const MAX_CSV_BYTES: usize = 64 << 20;
/// The longest material name (library names are below 40 bytes): 1 KiB.
pub const MAX_NAME_BYTES: usize = 1024;

/// Parses a stack from JSON text. Relative CSV paths are resolved against `base_dir`
/// (the current directory when `None`).
///
/// # Errors
/// [`Error::Parse`] for malformed JSON (with line and column), unknown fields, missing fields and
/// wrong types (with the field's path), and a text longer than [`MAX_STACK_BYTES`]; every
/// validation error of [`Stack::new`], [`Material`] and [`Roughness`]; [`Error::Io`] for
/// unreadable CSV files.
///
/// # Examples
/// ```
/// let stack = multifilm::json::stack_from_str(
///     r#"{"ambient": 1.0, "layers": [{"material": {"n": 1.38}, "thickness_nm": 99.6}],
///         "substrate": {"n": 1.52}}"#,
///     None,
/// )?;
/// assert_eq!(stack.layers().len(), 1);
/// let err = multifilm::json::stack_from_str(r#"{"ambient": 1.0, "substrate": {"n": 1.5}, "colour": 1}"#, None)
///     .unwrap_err();
/// assert!(err.to_string().contains("unknown field 'colour'"));
/// # Ok::<(), multifilm::Error>(())
/// ```
pub fn stack_from_str(text: &str, base_dir: Option<&Path>) -> Result<Stack> {
    if text.len() > MAX_STACK_BYTES {
        return Err(too_large("stack text", text.len() as u64, MAX_STACK_BYTES));
    }
    let value: Value = serde_json::from_str(text).map_err(|e| Error::Parse {
        message: format!(
            "malformed JSON at line {}, column {}: {e}",
            e.line(),
            e.column()
        ),
    })?;
    let ctx = Ctx {
        base_dir: base_dir.map(Path::to_path_buf),
    };
    ctx.stack(&value)
}

/// Reads a stack file; relative CSV paths inside it are relative to the file's folder.
///
/// # Errors
/// [`Error::Io`] if the file cannot be read (naming it) or is larger than [`MAX_STACK_BYTES`];
/// otherwise as [`stack_from_str`], with the file name in the message.
pub fn load_stack(path: &Path) -> Result<Stack> {
    let text = read_limited(path, "stack file", MAX_STACK_BYTES)?;
    let base = path.parent().map(Path::to_path_buf);
    stack_from_str(&text, base.as_deref()).map_err(|e| match e {
        Error::Parse { message } => Error::Parse {
            message: format!("{}: {message}", path.display()),
        },
        other => other,
    })
}

fn too_large(what: &str, bytes: u64, limit: usize) -> Error {
    Error::Parse {
        message: format!("{what} holds {bytes} bytes, more than the limit of {limit}"),
    }
}

/// Reads a UTF-8 file of at most `limit` bytes: the size is checked before reading (and the read
/// stops one byte past the limit, for files that grow or report no size, such as `/dev/zero`).
pub(crate) fn read_limited(path: &Path, what: &str, limit: usize) -> Result<String> {
    let io = |e: std::io::Error| Error::Io {
        message: format!("cannot read {what} '{}': {e}", path.display()),
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let size = file.metadata().map_err(io)?.len();
    let big = |bytes| Error::Io {
        message: format!(
            "cannot read {what} '{}': it holds {bytes} bytes, more than the limit of {limit}",
            path.display()
        ),
    };
    if size > limit as u64 {
        return Err(big(size));
    }
    let mut bytes = Vec::with_capacity(size as usize);
    file.take(limit as u64 + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() > limit {
        return Err(big(bytes.len() as u64));
    }
    String::from_utf8(bytes).map_err(|e| Error::Io {
        message: format!(
            "cannot read {what} '{}': not UTF-8 text ({e})",
            path.display()
        ),
    })
}

struct Ctx {
    base_dir: Option<PathBuf>,
}

fn parse_err(path: &str, what: impl core::fmt::Display) -> Error {
    Error::Parse {
        message: format!("{path}: {what}"),
    }
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

fn object<'a>(v: &'a Value, path: &str, allowed: &[&str]) -> Result<&'a Map<String, Value>> {
    let map = v
        .as_object()
        .ok_or_else(|| parse_err(path, format!("expected an object, found {}", kind(v))))?;
    for key in map.keys() {
        if !allowed.contains(&key.as_str()) {
            return Err(parse_err(
                path,
                format!(
                    "unknown field '{}' (expected one of: {})",
                    clip(key),
                    allowed.join(", ")
                ),
            ));
        }
    }
    Ok(map)
}

/// A key or name for an error message, cut to 64 chars (a message never repeats a huge input).
fn clip(text: &str) -> std::borrow::Cow<'_, str> {
    match text.char_indices().nth(64) {
        None => text.into(),
        Some((i, _)) => format!("{}…", &text[..i]).into(),
    }
}

fn number(v: &Value, path: &str) -> Result<f64> {
    number_at(v, || path.to_string())
}

/// [`number`] with the path formed only for an error (long tables parse without a string per
/// cell).
fn number_at(v: &Value, path: impl FnOnce() -> String) -> Result<f64> {
    v.as_f64()
        .ok_or_else(|| parse_err(&path(), format!("expected a number, found {}", kind(v))))
}

fn string<'a>(v: &'a Value, path: &str) -> Result<&'a str> {
    v.as_str()
        .ok_or_else(|| parse_err(path, format!("expected a string, found {}", kind(v))))
}

fn array<'a>(v: &'a Value, path: &str, what: &str) -> Result<&'a [Value]> {
    v.as_array()
        .map(Vec::as_slice)
        .ok_or_else(|| parse_err(path, format!("expected {what}, found {}", kind(v))))
}

/// The numbers of an array of exactly `N` numbers (`expected` describes it in the error; the
/// path is formed only for an error).
fn numbers<const N: usize>(
    v: &Value,
    path: impl Fn() -> String,
    expected: &str,
) -> Result<[f64; N]> {
    let cells = v
        .as_array()
        .filter(|c| c.len() == N)
        .ok_or_else(|| parse_err(&path(), format!("expected {expected}")))?;
    let mut out = [0.0; N];
    for (j, cell) in cells.iter().enumerate() {
        out[j] = number_at(cell, || format!("{}[{j}]", path()))?;
    }
    Ok(out)
}

fn required<'a>(map: &'a Map<String, Value>, key: &str, path: &str) -> Result<&'a Value> {
    map.get(key)
        .ok_or_else(|| parse_err(path, format!("missing field '{key}'")))
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// Prefixes validation errors with the JSON path so the user can find the offending value.
fn at(path: &str, e: Error) -> Error {
    match e {
        Error::Parse { .. } | Error::Io { .. } => e,
        other => Error::Parse {
            message: format!("{path}: {other}"),
        },
    }
}

/// A constant real index given as a bare number.
fn real_index(n: &serde_json::Number, path: &str) -> Result<Material> {
    let n = n.as_f64().unwrap_or(f64::NAN);
    Material::constant(n, 0.0).map_err(|e| at(path, e))
}

/// A library material by name (names longer than [`MAX_NAME_BYTES`] are refused unread).
fn library_material(name: &str, path: &str) -> Result<Material> {
    if name.len() > MAX_NAME_BYTES {
        return Err(parse_err(
            path,
            format!(
                "material name '{}' is {} bytes long, more than {MAX_NAME_BYTES}",
                clip(name),
                name.len()
            ),
        ));
    }
    crate::library::from_name(name).map_err(|e| at(path, e))
}

/// The optional `"name"` of a material object, or `default`.
fn name_or(
    map: &Map<String, Value>,
    path: &str,
    default: impl FnOnce() -> String,
) -> Result<String> {
    match map.get("name") {
        None => Ok(default()),
        Some(v) => Ok(string(v, &join(path, "name"))?.to_string()),
    }
}

/// `{"n": .., "k": ..}`.
fn constant_material(v: &Value, path: &str) -> Result<Material> {
    let m = object(v, path, &["n", "k", "name", "clamp"])?;
    let n = number(&m["n"], &join(path, "n"))?;
    let k = match m.get("k") {
        Some(k) => number(k, &join(path, "k"))?,
        None => 0.0,
    };
    let material = Material::constant(n, k).map_err(|e| at(path, e))?;
    Ok(match m.get("name") {
        Some(name) => material.with_name(string(name, &join(path, "name"))?.to_string()),
        None => material,
    })
}

/// `{"table": [[wavelength_nm, n, k], ..]}`.
fn table_material(v: &Value, path: &str) -> Result<Material> {
    let m = object(v, path, &["table", "name", "clamp"])?;
    let tpath = join(path, "table");
    let rows = array(
        &m["table"],
        &tpath,
        "an array of [wavelength_nm, n, k] rows",
    )?;
    let parsed = rows
        .iter()
        .enumerate()
        .map(|(i, row)| numbers::<3>(row, || format!("{tpath}[{i}]"), "[wavelength_nm, n, k]"))
        .collect::<Result<Vec<_>>>()?;
    let name = name_or(m, path, || format!("table at {path}"))?;
    Material::table(&name, &parsed).map_err(|e| at(path, e))
}

/// `{"cauchy": [c0, c1, ..]}` or `{"sellmeier": [[B, C], ..]}`, with an optional `range_nm`.
fn formula_material(v: &Value, path: &str, key: &str) -> Result<Material> {
    let m = object(v, path, &[key, "range_nm", "name", "clamp"])?;
    let cpath = join(path, key);
    let list = array(&m[key], &cpath, "an array")?;
    let item = |i: usize| format!("{cpath}[{i}]");
    let formula = if key == "cauchy" {
        Formula::Cauchy {
            coefficients: list
                .iter()
                .enumerate()
                .map(|(i, c)| number_at(c, || item(i)))
                .collect::<Result<_>>()?,
        }
    } else {
        let terms = list
            .iter()
            .enumerate()
            .map(|(i, t)| numbers::<2>(t, || item(i), "[B, C] with C in µm²").map(|[b, c]| (b, c)))
            .collect::<Result<_>>()?;
        Formula::Sellmeier { a: 0.0, terms }
    };
    let range = match m.get("range_nm") {
        None => None,
        Some(r) => {
            let [lo, hi] = numbers::<2>(r, || join(path, "range_nm"), "[min_nm, max_nm]")?;
            Some((lo, hi))
        }
    };
    let name = name_or(m, path, || format!("{key} at {path}"))?;
    Material::from_formula(name, formula, range, None).map_err(|e| at(path, e))
}

/// `{"name": ..}`: a library material with options.
fn named_material(v: &Value, path: &str) -> Result<Material> {
    let m = object(v, path, &["name", "clamp"])?;
    library_material(string(&m["name"], &join(path, "name"))?, path)
}

/// The optional `"clamp"` flag of a material object.
fn clamp_flag(map: &Map<String, Value>, path: &str) -> Result<bool> {
    match map.get("clamp") {
        None => Ok(false),
        Some(Value::Bool(b)) => Ok(*b),
        Some(x) => Err(parse_err(
            &join(path, "clamp"),
            format!("expected true or false, found {}", kind(x)),
        )),
    }
}

impl Ctx {
    fn stack(&self, v: &Value) -> Result<Stack> {
        const FIELDS: [&str; 6] = [
            "ambient",
            "layers",
            "substrate",
            "roughness",
            "name",
            "description",
        ];
        let map = object(v, "stack", &FIELDS)?;
        for key in ["name", "description"] {
            if let Some(x) = map.get(key) {
                string(x, key)?;
            }
        }
        let ambient = match map.get("ambient") {
            None => Material::constant(1.0, 0.0)?.with_name("air"),
            Some(Value::Number(n)) => {
                real_index(n, "ambient")?.with_name(format!("n={}", n.as_f64().unwrap_or(f64::NAN)))
            }
            Some(other) => self.material(other, "ambient")?,
        };
        let layers = match map.get("layers") {
            Some(list) => self.layers(list)?,
            None => Vec::new(),
        };
        let substrate = self.material(required(map, "substrate", "stack")?, "substrate")?;
        let stack = Stack::new(ambient, layers, substrate)?;
        match map.get("roughness") {
            Some(r) => Ok(stack.with_roughness(roughness(r)?)?),
            None => Ok(stack),
        }
    }

    fn layers(&self, list: &Value) -> Result<Vec<Layer>> {
        let list = array(list, "layers", "an array")?;
        if list.len() > crate::stack::MAX_LAYERS {
            return Err(parse_err(
                "layers",
                format!(
                    "{} layers, more than the limit of {}",
                    list.len(),
                    crate::stack::MAX_LAYERS
                ),
            ));
        }
        let layer = |(i, item): (usize, &Value)| {
            let path = format!("layers[{i}]");
            let m = object(item, &path, &["material", "thickness_nm"])?;
            let material =
                self.material(required(m, "material", &path)?, &join(&path, "material"))?;
            let thickness_nm = number(
                required(m, "thickness_nm", &path)?,
                &join(&path, "thickness_nm"),
            )?;
            Ok(Layer::new(material, thickness_nm))
        };
        list.iter().enumerate().map(layer).collect()
    }

    fn material(&self, v: &Value, path: &str) -> Result<Material> {
        match v {
            Value::String(name) => library_material(name, path),
            Value::Number(n) => real_index(n, path),
            Value::Object(map) => {
                let clamp = clamp_flag(map, path)?;
                let material = self.material_object(v, map, path)?;
                Ok(if clamp {
                    material.with_clamping()
                } else {
                    material
                })
            }
            other => Err(parse_err(
                path,
                format!(
                    "expected a material (a name, {{\"n\": .., \"k\": ..}}, {{\"table\": ..}} or {{\"csv\": ..}}), found {}",
                    kind(other)
                ),
            )),
        }
    }

    /// A material object: the first of the fields n, table, csv, cauchy, sellmeier, name that it
    /// has decides its form.
    fn material_object(&self, v: &Value, map: &Map<String, Value>, path: &str) -> Result<Material> {
        if map.contains_key("n") {
            constant_material(v, path)
        } else if map.contains_key("table") {
            table_material(v, path)
        } else if map.contains_key("csv") {
            self.csv_material(v, path)
        } else if map.contains_key("cauchy") {
            formula_material(v, path, "cauchy")
        } else if map.contains_key("sellmeier") {
            formula_material(v, path, "sellmeier")
        } else if map.contains_key("name") {
            named_material(v, path)
        } else {
            Err(parse_err(
                path,
                "expected a material object with one of the fields n, table, csv, cauchy, sellmeier or name",
            ))
        }
    }

    /// `{"csv": "path"}`, relative to the base folder (at most [`MAX_CSV_BYTES`]).
    fn csv_material(&self, v: &Value, path: &str) -> Result<Material> {
        let m = object(v, path, &["csv", "name", "clamp"])?;
        let csv_path = join(path, "csv");
        let rel = m["csv"].as_str().ok_or_else(|| {
            parse_err(
                &csv_path,
                format!("expected a file path string, found {}", kind(&m["csv"])),
            )
        })?;
        let full = match &self.base_dir {
            Some(base) if Path::new(rel).is_relative() => base.join(rel),
            _ => PathBuf::from(rel),
        };
        let text = read_limited(&full, "CSV file", MAX_CSV_BYTES).map_err(|e| match e {
            Error::Io { message } => Error::Io {
                message: format!("{csv_path}: {message}"),
            },
            other => other,
        })?;
        let name = name_or(m, path, || rel.to_string())?;
        let table = crate::library::parse_nk_csv(&name, &text).map_err(|e| at(path, e))?;
        Ok(Material::from_table(name, table))
    }
}

/// `{"rms_height_nm": .., "correlation_length_nm": .., "uniform_diffuse_albedo": ..}`.
fn roughness(r: &Value) -> Result<Roughness> {
    const FIELDS: [&str; 3] = [
        "rms_height_nm",
        "correlation_length_nm",
        "uniform_diffuse_albedo",
    ];
    let m = object(r, "roughness", &FIELDS)?;
    let field = |key: &str| number(required(m, key, "roughness")?, &join("roughness", key));
    let sigma = field("rms_height_nm")?;
    let tau = field("correlation_length_nm")?;
    let rough = Roughness::new(sigma, tau).map_err(|e| at("roughness", e))?;
    match m.get("uniform_diffuse_albedo") {
        Some(a) => rough
            .with_uniform_diffuse_albedo(number(a, "roughness.uniform_diffuse_albedo")?)
            .map_err(|e| at("roughness", e)),
        None => Ok(rough),
    }
}
