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

use std::path::{Path, PathBuf};

use serde_json::{Map, Value};

use crate::error::{Error, Result};
use crate::material::{Formula, Material};
use crate::stack::{Layer, Roughness, Stack};

/// Parses a stack from JSON text. Relative CSV paths are resolved against `base_dir`
/// (the current directory when `None`).
///
/// # Errors
/// [`Error::Parse`] for malformed JSON (with line and column), unknown fields, missing fields and
/// wrong types (with the field's path); every validation error of [`Stack::new`],
/// [`Material`] and [`Roughness`]; [`Error::Io`] for unreadable CSV files.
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
    let value: Value = serde_json::from_str(text).map_err(|e| Error::Parse {
        message: format!(
            "malformed JSON at line {}, column {}: {e}",
            e.line(),
            e.column()
        ),
    })?;
    stack_from_value(&value, base_dir)
}

/// Reads a stack file; relative CSV paths inside it are relative to the file's folder.
///
/// # Errors
/// [`Error::Io`] if the file cannot be read (naming it); otherwise as [`stack_from_str`], with
/// the file name in the message.
pub fn load_stack(path: &Path) -> Result<Stack> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
        message: format!("cannot read stack file '{}': {e}", path.display()),
    })?;
    let base = path.parent().map(Path::to_path_buf);
    stack_from_str(&text, base.as_deref()).map_err(|e| match e {
        Error::Parse { message } => Error::Parse {
            message: format!("{}: {message}", path.display()),
        },
        other => other,
    })
}

/// Builds a stack from an already parsed JSON value (e.g. the `"stack"` member of a case line).
///
/// # Errors
/// As [`stack_from_str`].
pub fn stack_from_value(value: &Value, base_dir: Option<&Path>) -> Result<Stack> {
    let ctx = Ctx {
        base_dir: base_dir.map(Path::to_path_buf),
    };
    ctx.stack(value)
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
                    "unknown field '{key}' (expected one of: {})",
                    allowed.join(", ")
                ),
            ));
        }
    }
    Ok(map)
}

fn number(v: &Value, path: &str) -> Result<f64> {
    v.as_f64()
        .ok_or_else(|| parse_err(path, format!("expected a number, found {}", kind(v))))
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

impl Ctx {
    fn stack(&self, v: &Value) -> Result<Stack> {
        let map = object(
            v,
            "stack",
            &[
                "ambient",
                "layers",
                "substrate",
                "roughness",
                "name",
                "description",
            ],
        )?;
        for key in ["name", "description"] {
            if let Some(x) = map.get(key) {
                if !x.is_string() {
                    return Err(parse_err(
                        key,
                        format!("expected a string, found {}", kind(x)),
                    ));
                }
            }
        }
        let ambient = match map.get("ambient") {
            None => Material::constant(1.0, 0.0)?.with_name("air"),
            Some(Value::Number(n)) => {
                let n = n.as_f64().unwrap_or(f64::NAN);
                Material::constant(n, 0.0)
                    .map_err(|e| at("ambient", e))?
                    .with_name(format!("n={n}"))
            }
            Some(other) => self.material(other, "ambient")?,
        };
        let mut layers = Vec::new();
        if let Some(list) = map.get("layers") {
            let list = list.as_array().ok_or_else(|| {
                parse_err("layers", format!("expected an array, found {}", kind(list)))
            })?;
            for (i, item) in list.iter().enumerate() {
                let path = format!("layers[{i}]");
                let m = object(item, &path, &["material", "thickness_nm"])?;
                let material =
                    self.material(required(m, "material", &path)?, &join(&path, "material"))?;
                let thickness_nm = number(
                    required(m, "thickness_nm", &path)?,
                    &join(&path, "thickness_nm"),
                )?;
                layers.push(Layer::new(material, thickness_nm));
            }
        }
        let substrate = self.material(required(map, "substrate", "stack")?, "substrate")?;
        let mut stack = Stack::new(ambient, layers, substrate)?;
        if let Some(r) = map.get("roughness") {
            let m = object(
                r,
                "roughness",
                &[
                    "rms_height_nm",
                    "correlation_length_nm",
                    "uniform_diffuse_albedo",
                ],
            )?;
            let sigma = number(
                required(m, "rms_height_nm", "roughness")?,
                "roughness.rms_height_nm",
            )?;
            let tau = number(
                required(m, "correlation_length_nm", "roughness")?,
                "roughness.correlation_length_nm",
            )?;
            let mut rough = Roughness::new(sigma, tau).map_err(|e| at("roughness", e))?;
            if let Some(a) = m.get("uniform_diffuse_albedo") {
                rough = rough
                    .with_uniform_diffuse_albedo(number(a, "roughness.uniform_diffuse_albedo")?)
                    .map_err(|e| at("roughness", e))?;
            }
            stack = stack.with_roughness(rough)?;
        }
        Ok(stack)
    }

    fn material(&self, v: &Value, path: &str) -> Result<Material> {
        match v {
            Value::String(name) => crate::library::from_name(name).map_err(|e| at(path, e)),
            Value::Number(n) => {
                let n = n.as_f64().unwrap_or(f64::NAN);
                Material::constant(n, 0.0).map_err(|e| at(path, e))
            }
            Value::Object(map) => {
                let clamp = match map.get("clamp") {
                    None => false,
                    Some(Value::Bool(b)) => *b,
                    Some(x) => {
                        return Err(parse_err(
                            &join(path, "clamp"),
                            format!("expected true or false, found {}", kind(x)),
                        ));
                    }
                };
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

    fn material_object(&self, v: &Value, map: &Map<String, Value>, path: &str) -> Result<Material> {
        let name_of = |map: &Map<String, Value>, default: &str| -> Result<String> {
            match map.get("name") {
                None => Ok(default.to_string()),
                Some(Value::String(s)) => Ok(s.clone()),
                Some(x) => Err(parse_err(
                    &join(path, "name"),
                    format!("expected a string, found {}", kind(x)),
                )),
            }
        };
        if map.contains_key("n") {
            let m = object(v, path, &["n", "k", "name", "clamp"])?;
            let n = number(&m["n"], &join(path, "n"))?;
            let k = match m.get("k") {
                Some(k) => number(k, &join(path, "k"))?,
                None => 0.0,
            };
            let material = Material::constant(n, k).map_err(|e| at(path, e))?;
            return Ok(match m.get("name") {
                Some(_) => material.with_name(name_of(m, "")?),
                None => material,
            });
        }
        if let Some(table) = map.get("table") {
            let m = object(v, path, &["table", "name", "clamp"])?;
            let tpath = join(path, "table");
            let rows = table.as_array().ok_or_else(|| {
                parse_err(
                    &tpath,
                    format!(
                        "expected an array of [wavelength_nm, n, k] rows, found {}",
                        kind(table)
                    ),
                )
            })?;
            let mut parsed = Vec::with_capacity(rows.len());
            for (i, row) in rows.iter().enumerate() {
                let rpath = format!("{tpath}[{i}]");
                let cells = row
                    .as_array()
                    .filter(|c| c.len() == 3)
                    .ok_or_else(|| parse_err(&rpath, "expected [wavelength_nm, n, k]"))?;
                let mut out = [0.0; 3];
                for (j, cell) in cells.iter().enumerate() {
                    out[j] = number(cell, &format!("{rpath}[{j}]"))?;
                }
                parsed.push(out);
            }
            let name = name_of(m, &format!("table at {path}"))?;
            return Material::table(&name, &parsed).map_err(|e| at(path, e));
        }
        if let Some(csv) = map.get("csv") {
            let m = object(v, path, &["csv", "name", "clamp"])?;
            let rel = csv.as_str().ok_or_else(|| {
                parse_err(
                    &join(path, "csv"),
                    format!("expected a file path string, found {}", kind(csv)),
                )
            })?;
            let full = match &self.base_dir {
                Some(base) if Path::new(rel).is_relative() => base.join(rel),
                _ => PathBuf::from(rel),
            };
            let text = std::fs::read_to_string(&full).map_err(|e| Error::Io {
                message: format!(
                    "{}: cannot read CSV file '{}': {e}",
                    join(path, "csv"),
                    full.display()
                ),
            })?;
            let name = name_of(m, rel)?;
            let table = crate::library::parse_nk_csv(&name, &text).map_err(|e| at(path, e))?;
            return Ok(Material::from_table(name, table));
        }
        if let Some(coefficients) = map.get("cauchy").or_else(|| map.get("sellmeier")) {
            let is_cauchy = map.contains_key("cauchy");
            let key = if is_cauchy { "cauchy" } else { "sellmeier" };
            let m = object(v, path, &[key, "range_nm", "name", "clamp"])?;
            let cpath = join(path, key);
            let list = coefficients.as_array().ok_or_else(|| {
                parse_err(
                    &cpath,
                    format!("expected an array, found {}", kind(coefficients)),
                )
            })?;
            let formula = if is_cauchy {
                Formula::Cauchy {
                    coefficients: list
                        .iter()
                        .enumerate()
                        .map(|(i, c)| number(c, &format!("{cpath}[{i}]")))
                        .collect::<Result<_>>()?,
                }
            } else {
                let mut terms = Vec::new();
                for (i, t) in list.iter().enumerate() {
                    let tp = format!("{cpath}[{i}]");
                    let pair = t
                        .as_array()
                        .filter(|p| p.len() == 2)
                        .ok_or_else(|| parse_err(&tp, "expected [B, C] with C in µm²"))?;
                    terms.push((
                        number(&pair[0], &format!("{tp}[0]"))?,
                        number(&pair[1], &format!("{tp}[1]"))?,
                    ));
                }
                Formula::Sellmeier { a: 0.0, terms }
            };
            let range = match m.get("range_nm") {
                None => None,
                Some(r) => {
                    let rp = join(path, "range_nm");
                    let pair = r
                        .as_array()
                        .filter(|p| p.len() == 2)
                        .ok_or_else(|| parse_err(&rp, "expected [min_nm, max_nm]"))?;
                    Some((
                        number(&pair[0], &format!("{rp}[0]"))?,
                        number(&pair[1], &format!("{rp}[1]"))?,
                    ))
                }
            };
            let name = name_of(m, &format!("{key} at {path}"))?;
            return Material::from_formula(name, formula, range, None).map_err(|e| at(path, e));
        }
        if let Some(name) = map.get("name") {
            object(v, path, &["name", "clamp"])?;
            let name = name.as_str().ok_or_else(|| {
                parse_err(
                    &join(path, "name"),
                    format!("expected a string, found {}", kind(name)),
                )
            })?;
            return crate::library::from_name(name).map_err(|e| at(path, e));
        }
        Err(parse_err(
            path,
            "expected a material object with one of the fields n, table, csv, cauchy, sellmeier or name",
        ))
    }
}
