//! Accuracy of the γ/τ recurrence against an independent high-precision reference.
//!
//! `tests/data/reference.json` is written by `tools/reference/mpmath_reference.py`: the
//! characteristic-matrix method in mpmath at 50 significant digits (self-checked at 80 digits and,
//! for lossless stacks, by R + T = 1), on random stacks and on the hard cases of issue 2
//! (grazing incidence, the singular layer q_j = 0, a substrate at its critical angle, frustrated
//! TIR across 100 µm, a 10 µm metal layer, k = 1e-12 and k = 20, λ = 200 and 2000 nm, 0.01 nm
//! layers, 1000-layer Bragg mirrors, incidence from the substrate side). Every value is compared with the crate's
//! `SampledStack::evaluate` (R, T), `SampledStack::reflectance` (R only), the batch path
//! `Stack::plan(..).evaluate(..)` (R, T) and `SampledStack::amplitudes` (γ, τ).
//!
//! Each category has its own stated tolerance (absolute, in R and T and in |Δγ|, |Δτ|); they are a
//! little above the measured maxima, and never looser than issue 2 asks (1e-12 in R and T for
//! random stacks, 1e-10 at the singular layer). Run with `--nocapture` to see the measured maxima.
//!
//! Input rounding: the reference is exact for the f64 inputs, but some problems are so sensitive
//! to their inputs that no f64 code can match the exact answer closely: near a critical angle of the
//! substrate (category `substrate_critical`: q_B has a branch point where ñ_B = s), and for
//! vanishing (0 or 0.01 nm) layers between index-matched media near grazing incidence
//! (`matched_vanishing`). The reference records `input_spread`, the change of the exact answer when
//! the Snell invariant s or the substrate index moves by ~4 ulp, and those two categories alone are
//! allowed `tolerance + input_spread`. Every other category gets no spread, including
//! `matched_substrate` (a bare boundary or a real film between exactly index-matched media near
//! grazing incidence, where q_B = q₀ exactly and the answer is computable to rounding although its
//! spread is large).
//!
//! The JSON is parsed by the small parser below (numbers kept as text and read with
//! `str::parse::<f64>`, which rounds correctly), so the test runs with or without features.

use std::collections::BTreeMap;

use multifilm::{Coating, Complex64, Layer, Material, Response, Response32, Stack};

// ------------------------------------------------------------------------------ a tiny JSON reader

#[derive(Debug, Clone)]
enum Json {
    Null,
    Bool,
    Num(String),
    Str(String),
    Arr(Vec<Json>),
    Obj(Vec<(String, Json)>),
}

struct Parser<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Parser<'a> {
    fn new(text: &'a str) -> Self {
        Self {
            bytes: text.as_bytes(),
            pos: 0,
        }
    }

    fn skip_ws(&mut self) {
        while self.pos < self.bytes.len() && self.bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
    }

    fn expect(&mut self, b: u8) {
        self.skip_ws();
        assert_eq!(
            self.bytes.get(self.pos),
            Some(&b),
            "JSON: expected '{}' at byte {}",
            b as char,
            self.pos
        );
        self.pos += 1;
    }

    fn value(&mut self) -> Json {
        self.skip_ws();
        match self.bytes[self.pos] {
            b'{' => {
                self.pos += 1;
                let mut fields = Vec::new();
                self.skip_ws();
                if self.bytes[self.pos] == b'}' {
                    self.pos += 1;
                    return Json::Obj(fields);
                }
                loop {
                    self.skip_ws();
                    let key = match self.value() {
                        Json::Str(s) => s,
                        other => panic!("JSON: object key must be a string, got {other:?}"),
                    };
                    self.expect(b':');
                    let v = self.value();
                    fields.push((key, v));
                    self.skip_ws();
                    match self.bytes[self.pos] {
                        b',' => self.pos += 1,
                        b'}' => {
                            self.pos += 1;
                            return Json::Obj(fields);
                        }
                        c => panic!("JSON: unexpected '{}' at byte {}", c as char, self.pos),
                    }
                }
            }
            b'[' => {
                self.pos += 1;
                let mut items = Vec::new();
                self.skip_ws();
                if self.bytes[self.pos] == b']' {
                    self.pos += 1;
                    return Json::Arr(items);
                }
                loop {
                    items.push(self.value());
                    self.skip_ws();
                    match self.bytes[self.pos] {
                        b',' => self.pos += 1,
                        b']' => {
                            self.pos += 1;
                            return Json::Arr(items);
                        }
                        c => panic!("JSON: unexpected '{}' at byte {}", c as char, self.pos),
                    }
                }
            }
            b'"' => {
                self.pos += 1;
                let start = self.pos;
                while self.bytes[self.pos] != b'"' {
                    assert_ne!(
                        self.bytes[self.pos], b'\\',
                        "JSON: escapes are not used by the reference file"
                    );
                    self.pos += 1;
                }
                let s = std::str::from_utf8(&self.bytes[start..self.pos])
                    .unwrap()
                    .to_string();
                self.pos += 1;
                Json::Str(s)
            }
            b't' => self.literal("true", Json::Bool),
            b'f' => self.literal("false", Json::Bool),
            b'n' => self.literal("null", Json::Null),
            _ => {
                let start = self.pos;
                while self.pos < self.bytes.len()
                    && matches!(
                        self.bytes[self.pos],
                        b'0'..=b'9' | b'-' | b'+' | b'.' | b'e' | b'E'
                    )
                {
                    self.pos += 1;
                }
                assert!(self.pos > start, "JSON: unexpected byte at {}", start);
                Json::Num(
                    std::str::from_utf8(&self.bytes[start..self.pos])
                        .unwrap()
                        .to_string(),
                )
            }
        }
    }

    fn literal(&mut self, word: &str, v: Json) -> Json {
        assert!(
            self.bytes[self.pos..].starts_with(word.as_bytes()),
            "JSON: bad literal at {}",
            self.pos
        );
        self.pos += word.len();
        v
    }
}

impl Json {
    fn get(&self, key: &str) -> Option<&Json> {
        match self {
            Json::Obj(fields) => fields.iter().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => None,
        }
    }

    fn field(&self, key: &str) -> &Json {
        self.get(key)
            .unwrap_or_else(|| panic!("JSON: missing field {key}"))
    }

    /// A number, or a string holding a decimal number (how the reference stores its outputs).
    fn f64(&self) -> f64 {
        match self {
            Json::Num(s) | Json::Str(s) => s
                .parse()
                .unwrap_or_else(|_| panic!("JSON: not a number: {s}")),
            other => panic!("JSON: expected a number, got {other:?}"),
        }
    }

    fn arr(&self) -> &[Json] {
        match self {
            Json::Arr(a) => a,
            other => panic!("JSON: expected an array, got {other:?}"),
        }
    }

    fn str(&self) -> &str {
        match self {
            Json::Str(s) => s,
            other => panic!("JSON: expected a string, got {other:?}"),
        }
    }
}

// ------------------------------------------------------------------------------ the comparison

const REFERENCE: &str = include_str!("data/reference.json");

/// Tolerances per category: (category, R and T, amplitudes γ and τ), absolute.
/// Tolerances per category: (category, R and T, amplitudes γ and τ), absolute; each is a few
/// times the maximum measured when this test was written (printed with `--nocapture`).
const TOLERANCES: &[(&str, f64, f64)] = &[
    // Measured 2.5e-14 (R, T) and 3.2e-14 (γ, τ); issue 2 asks for 1e-12.
    ("random", 1e-13, 1e-13),
    // Measured 6.7e-16 / 7.8e-16, cos θ₀ from 0 exactly to 1e-2.
    ("grazing", 1e-14, 1e-14),
    // Measured 2.1e-15 / 1.4e-14 at λ = 200 and 2000 nm.
    ("wavelength_extremes", 2e-14, 1e-13),
    // Measured 7.1e-15 / 3.1e-14; issue 2 point 5 asks for 1e-10.
    ("singular_layer", 2e-14, 1e-13),
    // Plus `input_spread` (up to 2e-6 here); never exceeded.
    ("substrate_critical", 1e-13, 1e-13),
    // Measured 2.6e-15 / 1.2e-15 (bare boundary, films, 5 nm metal between matched media,
    // cos θ₀ = 1e-9 … 0.05). Before q_B avoided rounding s this was 1.0 (R = 1 for glass | glass).
    ("matched_substrate", 1e-14, 1e-14),
    // Plus `input_spread` (it reaches 1 at cos θ₀ = 1e-9); measured 2.0e-12 / 1.0e-12 raw.
    ("matched_vanishing", 1e-13, 1e-13),
    // Measured 2.0e-14 / 1.8e-13 (1.5 | 10 nm – 100 µm of 1.0 | 1.5).
    ("frustrated_tir", 1e-13, 5e-13),
    // Measured 6.7e-16 / 1.3e-15 (10 µm of 0.05 + 4.2i).
    ("thick_metal", 1e-14, 1e-14),
    // Measured 2.3e-15 / 2.3e-15 (k = 1e-12 and k = 20).
    ("extreme_k", 1e-14, 1e-14),
    // Measured 1.3e-15 / 8.2e-15 (0.01 nm layers).
    ("ultrathin", 1e-14, 5e-14),
    // Measured 5.4e-14 / 1.2e-13 with up to 1000 layers (2.7e-13 with the recurrence of the
    // first commit): ~1e-16 of phase rounding per layer adds up.
    ("bragg", 5e-13, 5e-13),
    // Measured 8.2e-15 / 6.2e-15.
    ("tir", 2e-14, 2e-14),
    // Random stacks with transparent substrates seen from the substrate side (`Stack::reversed`):
    // measured 8.9e-16 / 2.7e-13 (|τ| up to ~1.8 into a rarer medium).
    ("from_substrate", 1e-14, 5e-13),
];

/// The categories that are allowed `tolerance + input_spread` (see the module docs).
const ILL_CONDITIONED: &[&str] = &["substrate_critical", "matched_vanishing"];

#[derive(Default)]
struct Worst {
    count: usize,
    rt: f64,
    rt_case: usize,
    amp: f64,
    amp_case: usize,
    /// max(error − allowed spread) in R and T.
    beyond_spread: f64,
    /// The f32 per-hit path's largest error in R and T (reported, not asserted here).
    f32_hit: f64,
}

/// The largest absolute difference, infinite if a value is not finite.
fn max_error(got: &[f64], want: &[f64]) -> f64 {
    got.iter()
        .zip(want)
        .map(|(g, w)| {
            if g.is_finite() {
                (g - w).abs()
            } else {
                f64::INFINITY
            }
        })
        .fold(0.0, f64::max)
}

fn complex_at(case: &Json, key: &str) -> Complex64 {
    Complex64::new(
        case.field(&format!("{key}_re")).f64(),
        case.field(&format!("{key}_im")).f64(),
    )
}

#[test]
fn recurrence_matches_the_mpmath_reference() {
    let doc = Parser::new(REFERENCE).value();
    let cases = doc.field("cases").arr();
    assert!(
        cases.len() >= 300,
        "expected a few hundred reference cases, found {}",
        cases.len()
    );
    let mut worst: BTreeMap<String, Worst> = BTreeMap::new();
    let mut failures = Vec::new();

    for case in cases {
        let id = case.field("id").f64() as usize;
        let category = case.field("category").str().to_string();
        let &(_, tol_rt, tol_amp) = TOLERANCES
            .iter()
            .find(|(c, _, _)| *c == category)
            .unwrap_or_else(|| panic!("no tolerance stated for category {category}"));
        let build = |spec: &Json| {
            let layers = spec
                .field("layers")
                .arr()
                .iter()
                .map(|l| {
                    let l = l.arr();
                    Layer::new(
                        Material::constant(l[0].f64(), l[1].f64()).unwrap(),
                        l[2].f64(),
                    )
                })
                .collect();
            let sub = spec.field("substrate").arr();
            Stack::with_ambient_index(
                spec.field("ambient").f64(),
                layers,
                Material::constant(sub[0].f64(), sub[1].f64()).unwrap(),
            )
            .unwrap()
        };
        // Incidence from the substrate side goes through `Stack::reversed`.
        let stack = match case.get("reverse_of") {
            Some(original) => build(original).reversed().unwrap(),
            None => build(case),
        };
        let sampled = stack.sample(case.field("wavelength_nm").f64()).unwrap();
        let cos_theta = case.field("cos_theta").f64();
        let response = sampled.evaluate(cos_theta);
        let amplitudes = sampled.amplitudes(cos_theta);
        // Only an ill-conditioned category gets the input-rounding spread (see the module docs).
        let spread = if ILL_CONDITIONED.contains(&category.as_str()) {
            case.field("input_spread").f64()
        } else {
            0.0
        };

        let got = [
            response.reflectance.s,
            response.reflectance.p,
            response.transmittance.s,
            response.transmittance.p,
        ];
        let want = ["Rs", "Rp", "Ts", "Tp"].map(|k| case.field(k).f64());
        // The R-only path and the batch path must meet the same tolerance.
        let fast = sampled.reflectance(cos_theta);
        let batch = stack
            .plan(&[case.field("wavelength_nm").f64()])
            .unwrap()
            .evaluate(&[cos_theta])[0];
        let batch = [
            batch.reflectance.s,
            batch.reflectance.p,
            batch.transmittance.s,
            batch.transmittance.p,
        ];
        // So must the per-hit paths (a coating prepared at this one wavelength), as a hero hit and
        // as a (cos θ, λ) pair; the f32 hit's error is reported per category.
        let wl = case.field("wavelength_nm").f64();
        let coating = Coating::with_range_nm(&stack, wl, wl).unwrap();
        let (mut hit, mut pair) = ([Response::default()], [Response::default()]);
        coating.evaluate(cos_theta, &[wl], &mut hit);
        coating.evaluate_pairs(&[cos_theta], &[wl], &mut pair);
        let parts = |r: &Response| {
            [
                r.reflectance.s,
                r.reflectance.p,
                r.transmittance.s,
                r.transmittance.p,
            ]
        };
        let mut hit32 = [Response32::default()];
        coating.evaluate_f32(cos_theta as f32, &[wl as f32], &mut hit32);
        let hit32 = [
            hit32[0].reflectance.s as f64,
            hit32[0].reflectance.p as f64,
            hit32[0].transmittance.s as f64,
            hit32[0].transmittance.p as f64,
        ];
        let rt_err = max_error(&got, &want)
            .max(max_error(&[fast.s, fast.p], &want[..2]))
            .max(max_error(&batch, &want))
            .max(max_error(&parts(&hit[0]), &want))
            .max(max_error(&parts(&pair[0]), &want));
        let got_amp = [
            amplitudes.gamma.s,
            amplitudes.gamma.p,
            amplitudes.tau.s,
            amplitudes.tau.p,
        ];
        let want_amp = ["gamma_s", "gamma_p", "tau_s", "tau_p"].map(|k| complex_at(case, k));
        let amp_err = got_amp
            .iter()
            .zip(want_amp)
            .map(|(g, w)| {
                if g.is_finite() {
                    (g - w).norm()
                } else {
                    f64::INFINITY
                }
            })
            .fold(0.0, f64::max);

        let w = worst.entry(category.clone()).or_default();
        w.count += 1;
        w.f32_hit = w.f32_hit.max(max_error(&hit32, &want));
        if rt_err > w.rt {
            w.rt = rt_err;
            w.rt_case = id;
        }
        if amp_err > w.amp {
            w.amp = amp_err;
            w.amp_case = id;
        }
        w.beyond_spread = w.beyond_spread.max(rt_err - spread);
        if rt_err > tol_rt + spread {
            failures.push(format!(
                "case {id} ({category}): R/T error {rt_err:.3e} > {tol_rt:.0e} + spread {spread:.1e}; got {got:?}, want {want:?}"
            ));
        }
        if amp_err > tol_amp + spread {
            failures.push(format!(
                "case {id} ({category}): amplitude error {amp_err:.3e} > {tol_amp:.0e} + spread {spread:.1e}; got {got_amp:?}, want {want_amp:?}"
            ));
        }
    }

    println!(
        "{:<22} {:>6} {:>14} {:>6} {:>14} {:>6} {:>18} {:>14}",
        "category",
        "cases",
        "max |ΔR|,|ΔT|",
        "case",
        "max |Δγ|,|Δτ|",
        "case",
        "max ΔR,ΔT − spread",
        "f32 hit ΔR,ΔT"
    );
    for (category, w) in &worst {
        println!(
            "{category:<22} {:>6} {:>14.3e} {:>6} {:>14.3e} {:>6} {:>18.3e} {:>14.3e}",
            w.count, w.rt, w.rt_case, w.amp, w.amp_case, w.beyond_spread, w.f32_hit
        );
    }
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
