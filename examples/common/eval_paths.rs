//! `eval --cases --path P`: smooth cases through one of the crate's evaluation paths.
//!
//! A smooth case line is `{"stack": .., "angle_deg" | "cos_theta": .., "wavelength_nm" |
//! "wavelengths_nm": ..}`. With several wavelengths every output field is an array in the same
//! order. f32 paths print the f64 value of the f32 result.

use multifilm::table::{Channel, SpectralTable, TableSpec};
use multifilm::{Coating, Response, Stack, cos_from_degrees};
use serde_json::{Map, Value};

/// The evaluation path of `--path`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EvalPath {
    /// `Stack::sample(λ).evaluate(cos)` per wavelength (the default).
    Scalar,
    /// `Coating::evaluate`, the coating prepared over the line's own wavelengths.
    Hit,
    /// `Coating::evaluate_f32`.
    HitF32,
    /// `Coating::evaluate_pairs`, consecutive lines with the same stack as one batch.
    Pairs,
    /// `Coating::evaluate_pairs_f32`.
    PairsF32,
    /// The default spectral table (R and T), built once per run of lines with the same stack.
    Table,
}

impl EvalPath {
    /// From its `--path` name.
    pub fn parse(name: &str) -> Result<Self, String> {
        Ok(match name {
            "scalar" => Self::Scalar,
            "hit" => Self::Hit,
            "hit-f32" => Self::HitF32,
            "pairs" => Self::Pairs,
            "pairs-f32" => Self::PairsF32,
            "table" => Self::Table,
            _ => {
                return Err(format!(
                    "--path: unknown path '{name}' (scalar, hit, hit-f32, pairs, pairs-f32, table)"
                ));
            }
        })
    }
}

/// One smooth case line, parsed and validated.
pub struct SmoothCase {
    /// The stack member as text (consecutive lines with equal text form a run).
    pub stack_text: String,
    /// The stack.
    pub stack: Stack,
    /// cos θ₀.
    pub cos_theta: f64,
    /// 1–16 wavelengths in nm.
    pub wavelengths_nm: Vec<f64>,
}

/// Fields a smooth case line may have.
pub const SMOOTH_FIELDS: [&str; 5] = [
    "stack",
    "angle_deg",
    "cos_theta",
    "wavelength_nm",
    "wavelengths_nm",
];

/// The angle and wavelength members of a smooth case line.
pub fn parse_smooth(
    map: &Map<String, Value>,
    stack_text: String,
    stack: Stack,
) -> Result<SmoothCase, String> {
    let number = |key: &str| -> Result<Option<f64>, String> {
        match map.get(key) {
            None => Ok(None),
            Some(v) => v
                .as_f64()
                .filter(|x| x.is_finite())
                .map(Some)
                .ok_or_else(|| format!("{key}: expected a finite number")),
        }
    };
    let cos_theta = match (number("angle_deg")?, number("cos_theta")?) {
        (Some(a), None) if (0.0..=90.0).contains(&a) => cos_from_degrees(a),
        (Some(a), None) => return Err(format!("angle_deg: {a} is outside 0..=90")),
        (None, Some(c)) if (0.0..=1.0).contains(&c) => c,
        (None, Some(c)) => return Err(format!("cos_theta: {c} is outside 0..=1")),
        (Some(_), Some(_)) => return Err("give angle_deg or cos_theta, not both".into()),
        (None, None) => return Err("missing field 'angle_deg' (or 'cos_theta')".into()),
    };
    let wavelengths_nm = match (number("wavelength_nm")?, map.get("wavelengths_nm")) {
        (Some(w), None) => vec![w],
        (None, Some(list)) => {
            let list = list
                .as_array()
                .ok_or("wavelengths_nm: expected an array of numbers")?;
            if list.is_empty() || list.len() > 16 {
                return Err(format!(
                    "wavelengths_nm: {} values (1 to 16 allowed)",
                    list.len()
                ));
            }
            list.iter()
                .map(|v| v.as_f64().filter(|x| x.is_finite() && *x > 0.0))
                .collect::<Option<Vec<f64>>>()
                .ok_or("wavelengths_nm: expected positive finite numbers")?
        }
        (Some(_), Some(_)) => return Err("give wavelength_nm or wavelengths_nm, not both".into()),
        (None, None) => return Err("missing field 'wavelength_nm' (or 'wavelengths_nm')".into()),
    };
    Ok(SmoothCase {
        stack_text,
        stack,
        cos_theta,
        wavelengths_nm,
    })
}

/// The output lines of a run of smooth cases with the same stack through `path` (one per case).
pub fn evaluate_run(path: EvalPath, run: &[SmoothCase]) -> Vec<Result<String, String>> {
    match path {
        EvalPath::Scalar => run.iter().map(scalar).collect(),
        EvalPath::Hit | EvalPath::HitF32 => run.iter().map(|c| hit(c, path)).collect(),
        EvalPath::Pairs | EvalPath::PairsF32 => pairs(run, path),
        EvalPath::Table => table(run),
    }
}

fn scalar(case: &SmoothCase) -> Result<String, String> {
    let responses = case
        .wavelengths_nm
        .iter()
        .map(|&w| Ok(case.stack.sample(w)?.evaluate(case.cos_theta)))
        .collect::<Result<Vec<Response>, multifilm::Error>>()
        .map_err(|e| e.to_string())?;
    Ok(response_line(&responses))
}

/// The coating over the wavelengths' own range.
fn coating(
    stack: &Stack,
    wavelengths: impl Iterator<Item = f64> + Clone,
) -> Result<Coating, String> {
    let lo = wavelengths.clone().fold(f64::INFINITY, f64::min);
    let hi = wavelengths.fold(f64::NEG_INFINITY, f64::max);
    Coating::with_range_nm(stack, lo, hi).map_err(|e| e.to_string())
}

fn hit(case: &SmoothCase, path: EvalPath) -> Result<String, String> {
    let coating = coating(&case.stack, case.wavelengths_nm.iter().copied())?;
    let n = case.wavelengths_nm.len();
    let mut out = vec![Response::default(); n];
    if path == EvalPath::HitF32 {
        let w32: Vec<f32> = case.wavelengths_nm.iter().map(|&w| w as f32).collect();
        let mut out32 = vec![multifilm::Response32::default(); n];
        coating.evaluate_f32(case.cos_theta as f32, &w32, &mut out32);
        out = out32.iter().map(widen).collect();
    } else {
        coating.evaluate(case.cos_theta, &case.wavelengths_nm, &mut out);
    }
    Ok(response_line(&out))
}

fn pairs(run: &[SmoothCase], path: EvalPath) -> Vec<Result<String, String>> {
    let all = run.iter().flat_map(|c| c.wavelengths_nm.iter().copied());
    let coating = match coating(&run[0].stack, all.clone()) {
        Ok(c) => c,
        Err(e) => return run.iter().map(|_| Err(e.clone())).collect(),
    };
    let cos: Vec<f64> = run
        .iter()
        .flat_map(|c| c.wavelengths_nm.iter().map(|_| c.cos_theta))
        .collect();
    let wl: Vec<f64> = all.collect();
    let mut out = vec![Response::default(); wl.len()];
    if path == EvalPath::PairsF32 {
        let c32: Vec<f32> = cos.iter().map(|&c| c as f32).collect();
        let w32: Vec<f32> = wl.iter().map(|&w| w as f32).collect();
        let mut out32 = vec![multifilm::Response32::default(); wl.len()];
        coating.evaluate_pairs_f32(&c32, &w32, &mut out32);
        out = out32.iter().map(widen).collect();
    } else {
        coating.evaluate_pairs(&cos, &wl, &mut out);
    }
    let mut rest = &out[..];
    run.iter()
        .map(|c| {
            let (mine, tail) = rest.split_at(c.wavelengths_nm.len());
            rest = tail;
            Ok(response_line(mine))
        })
        .collect()
}

fn table(run: &[SmoothCase]) -> Vec<Result<String, String>> {
    let spec = TableSpec::reflectance_and_transmittance();
    let table: SpectralTable = match SpectralTable::build(&run[0].stack, &spec) {
        Ok(t) => t,
        Err(e) => return run.iter().map(|_| Err(e.to_string())).collect(),
    };
    let (r, t) = match (table.plane(Channel::R), table.plane(Channel::T)) {
        (Ok(r), Ok(t)) => (r, t),
        _ => {
            return run
                .iter()
                .map(|_| Err("the table lacks R or T".into()))
                .collect();
        }
    };
    run.iter()
        .map(|c| {
            let at = |p: &multifilm::table::Plane<'_, f32>| -> Vec<f64> {
                c.wavelengths_nm
                    .iter()
                    .map(|&w| p.lookup(c.cos_theta, w) as f64)
                    .collect()
            };
            Ok(line(&[("R", at(&r)), ("T", at(&t))]))
        })
        .collect()
}

fn widen(r: &multifilm::Response32) -> Response {
    Response {
        reflectance: r.reflectance.map(f64::from),
        transmittance: r.transmittance.map(f64::from),
        substrate_absorbs: r.substrate_absorbs,
    }
}

/// The fields of `eval --cases`, scalars for one wavelength, arrays for several.
pub fn response_line(responses: &[Response]) -> String {
    let field = |f: &dyn Fn(&Response) -> f64| responses.iter().map(f).collect::<Vec<f64>>();
    line(&[
        ("Rs", field(&|r| r.reflectance.s)),
        ("Rp", field(&|r| r.reflectance.p)),
        ("Ts", field(&|r| r.transmittance.s)),
        ("Tp", field(&|r| r.transmittance.p)),
        ("R", field(&|r| r.r())),
        ("T", field(&|r| r.t_into_substrate())),
        ("A", field(&|r| r.a())),
    ])
}

fn line(fields: &[(&str, Vec<f64>)]) -> String {
    let body: Vec<String> = fields
        .iter()
        .map(|(k, v)| {
            let value = if v.len() == 1 {
                Value::from(v[0])
            } else {
                Value::from(v.clone())
            };
            format!("\"{k}\":{value}")
        })
        .collect();
    format!("{{{}}}", body.join(","))
}

// ---------------------------------------------------------------------------------------------
// `eval STACK.json --bsdf MODEL --bsdf-cases FILE`: the BSDFs of `multifilm::bsdf` (issue 14)

/// The model of `--bsdf`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BsdfModel {
    /// `bsdf::smooth::SmoothFilm` (Eq. 7).
    Smooth,
    /// `bsdf::he_torrance::HeTorranceFilm`, exact mode (Eq. 8).
    HeTorrance,
    /// `bsdf::he_torrance::HeTorranceFilm`, fast mode.
    HeTorranceFast,
    /// `bsdf::microfacet::MicrofacetFilm` with GGX α (direct Fresnel).
    Microfacet(f64),
}

impl BsdfModel {
    /// From its `--bsdf` name: `smooth`, `he-torrance`, `he-torrance-fast` or `microfacet:ALPHA`.
    pub fn parse(name: &str) -> Result<Self, String> {
        Ok(match name {
            "smooth" => Self::Smooth,
            "he-torrance" => Self::HeTorrance,
            "he-torrance-fast" => Self::HeTorranceFast,
            _ => match name.strip_prefix("microfacet:") {
                Some(alpha) => {
                    let a: f64 = alpha.trim().parse().map_err(|_| {
                        format!("--bsdf: '{alpha}' in '{name}' is not a number (GGX alpha)")
                    })?;
                    if !(a.is_finite() && a > 0.0) {
                        return Err(format!("--bsdf: GGX alpha {a} must be finite and > 0"));
                    }
                    Self::Microfacet(a)
                }
                None => {
                    return Err(format!(
                        "--bsdf: unknown model '{name}' (smooth, he-torrance, he-torrance-fast, \
                         microfacet:ALPHA)"
                    ));
                }
            },
        })
    }

    /// The model built from `stack` over `range_nm` (`transport` applies to the smooth film's
    /// transmission).
    pub fn build(
        self,
        stack: &Stack,
        range_nm: (f64, f64),
        transport: multifilm::bsdf::Transport,
    ) -> Result<Box<dyn multifilm::bsdf::Bsdf>, String> {
        use multifilm::bsdf::he_torrance::{HeTorranceFilm, Mode};
        use multifilm::bsdf::microfacet::{FresnelSource, MicrofacetFilm};
        use multifilm::bsdf::smooth::{SmoothFilm, SmoothOptions};
        let e = |e: multifilm::Error| e.to_string();
        let (lo, hi) = range_nm;
        Ok(match self {
            Self::Smooth => {
                let options = SmoothOptions {
                    range_nm,
                    transport,
                    ..SmoothOptions::default()
                };
                Box::new(SmoothFilm::with_options(stack, options).map_err(e)?)
            }
            Self::HeTorrance => {
                Box::new(HeTorranceFilm::with_range_nm(stack, Mode::Exact, lo, hi).map_err(e)?)
            }
            Self::HeTorranceFast => {
                Box::new(HeTorranceFilm::with_range_nm(stack, Mode::Fast, lo, hi).map_err(e)?)
            }
            Self::Microfacet(alpha) => {
                let coating = multifilm::Coating::with_range_nm(stack, lo, hi).map_err(e)?;
                let fresnel = FresnelSource::from_coating(coating);
                Box::new(MicrofacetFilm::with_fresnel(fresnel, alpha).map_err(e)?)
            }
        })
    }
}

/// Fields a `--bsdf-cases` line may have.
pub const BSDF_FIELDS: [&str; 6] = [
    "wavelength_nm",
    "wavelengths_nm",
    "wo",
    "wi",
    "u",
    "thickness_scale",
];

/// The most wavelengths a `--bsdf-cases` line may give.
pub const MAX_BSDF_WAVELENGTHS: usize = 64;

/// One `--bsdf-cases` line through `bsdf`: `{"f", "pdf"}` for an eval line (`wi`), `{"wi", "f",
/// "pdf", "delta"}` or `{"sample": null}` for a sample line (`u`).
pub fn bsdf_line(bsdf: &dyn multifilm::bsdf::Bsdf, line: &str) -> Result<String, String> {
    use multifilm::bsdf::Hit;
    let value: Value = serde_json::from_str(line)
        .map_err(|e| format!("malformed JSON at column {}: {e}", e.column()))?;
    let map = value.as_object().ok_or("expected a JSON object")?;
    if let Some(key) = map.keys().find(|k| !BSDF_FIELDS.contains(&k.as_str())) {
        return Err(format!(
            "unknown field '{key}' (expected wavelength_nm or wavelengths_nm, wo, wi or u, \
             thickness_scale)"
        ));
    }
    let numbers = |key: &str, len: Option<usize>| -> Result<Option<Vec<f64>>, String> {
        let Some(v) = map.get(key) else {
            return Ok(None);
        };
        let list = v
            .as_array()
            .ok_or_else(|| format!("{key}: expected an array of numbers"))?;
        let values = list
            .iter()
            .map(|x| x.as_f64().filter(|x| x.is_finite()))
            .collect::<Option<Vec<f64>>>()
            .ok_or_else(|| format!("{key}: expected finite numbers"))?;
        match len {
            Some(n) if values.len() != n => {
                Err(format!("{key}: {} values ({n} expected)", values.len()))
            }
            _ => Ok(Some(values)),
        }
    };
    let (lo, hi) = bsdf.range_nm();
    let wavelengths = match (map.get("wavelength_nm"), numbers("wavelengths_nm", None)?) {
        (Some(w), None) => {
            let w = w
                .as_f64()
                .filter(|x| x.is_finite())
                .ok_or("wavelength_nm: expected a finite number")?;
            vec![w]
        }
        (None, Some(list)) if (1..=MAX_BSDF_WAVELENGTHS).contains(&list.len()) => list,
        (None, Some(list)) => {
            return Err(format!(
                "wavelengths_nm: {} values (1 to {MAX_BSDF_WAVELENGTHS} allowed)",
                list.len()
            ));
        }
        (Some(_), Some(_)) => return Err("give wavelength_nm or wavelengths_nm, not both".into()),
        (None, None) => return Err("missing field 'wavelength_nm' (or 'wavelengths_nm')".into()),
    };
    if let Some(w) = wavelengths.iter().find(|w| !(lo..=hi).contains(*w)) {
        return Err(format!(
            "wavelength {w} nm is outside the model's range {lo}-{hi} nm (see --range)"
        ));
    }
    let scale = match map.get("thickness_scale") {
        None => 1.0,
        Some(v) => v
            .as_f64()
            .filter(|s| {
                s.is_finite() && (0.0..=multifilm::coating::MAX_THICKNESS_SCALE).contains(s)
            })
            .ok_or("thickness_scale: expected a number in 0..=1e6")?,
    };
    let vec3 = |key: &str| -> Result<Option<[f64; 3]>, String> {
        Ok(numbers(key, Some(3))?.map(|v| [v[0], v[1], v[2]]))
    };
    let wo = vec3("wo")?.ok_or("missing field 'wo'")?;
    let hit = Hit::new(&wavelengths).with_thickness_scale(scale);
    let spectrum = |f: &[f64]| {
        if map.contains_key("wavelengths_nm") {
            Value::from(f.to_vec())
        } else {
            Value::from(f[0])
        }
    };
    let mut f = vec![0.0; wavelengths.len()];
    match (vec3("wi")?, vec3("u")?) {
        (Some(wi), None) => {
            bsdf.eval(&hit, wo, wi, &mut f);
            let pdf = bsdf.pdf(&hit, wo, wi);
            Ok(format!(
                "{{\"f\":{},\"pdf\":{}}}",
                spectrum(&f),
                Value::from(pdf)
            ))
        }
        (None, Some(u)) => {
            if let Some(x) = u.iter().find(|x| !(0.0..1.0).contains(*x)) {
                return Err(format!("u: {x} is outside [0, 1)"));
            }
            Ok(match bsdf.sample(&hit, wo, u, &mut f) {
                None => "{\"sample\":null}".to_string(),
                Some(s) => format!(
                    "{{\"wi\":{},\"f\":{},\"pdf\":{},\"delta\":{}}}",
                    Value::from(s.wi.to_vec()),
                    spectrum(&f),
                    Value::from(s.pdf),
                    s.is_delta()
                ),
            })
        }
        (Some(_), Some(_)) => Err("give wi (eval) or u (sample), not both".into()),
        (None, None) => Err("missing field 'wi' (eval) or 'u' (sample)".into()),
    }
}
