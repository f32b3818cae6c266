//! `eval`: a command-line evaluator of multilayer stacks described in JSON.
//!
//! ```text
//! cargo run --release --example eval -- examples/stacks/teapot.json --angles 0:89:1 --wavelengths 380:780:5
//! cargo run --release --example eval -- --cases cases.jsonl [--amplitudes]
//! cargo run --release --example eval -- examples/stacks/teapot.json --bsdf smooth --bsdf-cases lines.jsonl
//! ```
//! Run with `--help` for everything.

use std::io::{BufRead, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use multifilm::{Error, Stack, cos_from_degrees};
use serde_json::{Map, Value};

// A test crate that includes both eval.rs and plot.rs (tests/colour.rs) loads this file twice.
#[allow(clippy::duplicate_mod)]
#[path = "common/cli_args.rs"]
mod cli_args;
use cli_args::{option_value, parse_list, parse_wavelengths_nm, set_stack_file};
#[allow(clippy::duplicate_mod)]
#[path = "common/eval_paths.rs"]
mod eval_paths;
use eval_paths::{EvalPath, SMOOTH_FIELDS, SmoothCase, evaluate_run, parse_smooth};

const HELP: &str = "\
eval — reflectance and transmittance of a multilayer film stack (multifilm)

USAGE:
  eval STACK.json [--angles A] [--wavelengths W] [--from-substrate]
  eval STACK.json --colour ILLUMINANT [--angles A] [--bins N] [--observer 1931|1964] [--adapt]
  eval --cases FILE|- [--amplitudes] [--path P]
  eval STACK.json --bsdf MODEL --bsdf-cases FILE|- [--transport T] [--range MIN:MAX]
  eval --list-materials
  eval --help

GRID MODE (STACK.json):
  Prints CSV with the header wavelength_nm,angle_deg,Rs,Rp,R,Ts,Tp,T,A for every
  wavelength (outer loop) and angle (inner loop).
  --angles A        incidence angles in degrees in the ambient medium, 0..=90:
                    START:STOP:STEP (inclusive), or a comma list. Default 0:89:1.
  --wavelengths W   vacuum wavelengths in nm: START:STOP:STEP or a comma list.
                    Default 380:780:5.
  --from-substrate  light comes from the substrate side (transparent substrates only).

COLOUR MODE (STACK.json --colour ILLUMINANT):
  Prints CSV with the header angle_deg,X,Y,Z,L,a,b,r_lin,g_lin,b_lin,r,g,b: the colour of the
  unpolarized reflected light at each angle under the illuminant (D65, A, F1..F12,
  FL3.1..FL3.15, case-insensitive). X,Y,Z are scaled so the perfect reflector has Y = 1; L,a,b
  is CIELAB relative to the illuminant's white; r_lin,g_lin,b_lin is linear sRGB (IEC 61966-2-1
  matrix), unclamped (out-of-gamut colours have components < 0 or > 1); r,g,b is encoded sRGB
  in [0,1] after clipping each linear channel to [0,1].
  By default the spectrum is sampled at 1 nm over 360-830 nm (the CIE summation).
  --bins N          N band-averaged bins over 360-830 nm instead (sub-samples per bin chosen
                    from the stack's optical thickness: anti-aliased for thick films;
                    see docs/spectral-sampling.md).
  --observer O      1931 (2 deg, default) or 1964 (10 deg).
  --adapt           Bradford adaptation from the illuminant's white to D65 before sRGB
                    (X,Y,Z and L,a,b are not adapted).

CASES MODE (--cases FILE, or - for standard input):
  Each input line is a JSON object {\"stack\": {...}, \"angle_deg\": x, \"wavelength_nm\": y}.
  Each output line, in order, is {\"Rs\":..,\"Rp\":..,\"Ts\":..,\"Tp\":..,\"R\":..,\"T\":..,\"A\":..}
  with shortest round-trip numbers; --amplitudes adds gamma_s_re, gamma_s_im, gamma_p_re,
  gamma_p_im, tau_s_re, tau_s_im, tau_p_re, tau_p_im. A line that fails to parse or validate
  prints {\"error\": \"line N: ...\"} instead and the others go on; the exit status is 1 if
  any line failed. Blank lines are skipped (but counted).
  A line may give \"cos_theta\" instead of angle_deg, and \"wavelengths_nm\": [..] (1 to 16
  values) instead of wavelength_nm; with several wavelengths every field is an array in the
  same order.
  --path P          the evaluation path of smooth lines: scalar (Stack::sample, the default),
                    hit / hit-f32 (Coating::evaluate[_f32], the coating prepared over the line's
                    own wavelengths), pairs / pairs-f32 (Coating::evaluate_pairs[_f32]: each run
                    of consecutive lines with the same stack is one batch), table (the default
                    spectral table of R and T, built once per such run; prints R and T only).
                    f32 results print as the f64 value of the f32. Rough lines and --amplitudes
                    are scalar-only (an error line on other paths).
  Rough substrates (docs/rough.md): a line with light_angle_deg, view_angle_deg (0..=90),
  azimuth_deg (the view's azimuth relative to the light; the mirror direction is 180) and
  wavelength_nm instead of angle_deg prints {\"kr\":..,\"kd\":..,\"kd_energy\":..,\"kd_paper\":..}:
  k_r at the view angle and the diffuse BRDF k_d (1/sr) in the default reciprocal form, in the
  light-side-only energy-consistent form and in the literal Eq. 17 form. A stack without
  \"roughness\" is evaluated as a smooth one there (k_d = 0).

BSDF MODE (STACK.json --bsdf MODEL --bsdf-cases FILE, or - for standard input):
  The stack as a BSDF of multifilm::bsdf (docs/bsdf.md), built once. MODEL is smooth (the
  smooth film, Eq. 7), he-torrance (the paper's rough model, Eq. 8, exact), he-torrance-fast
  (its fast mode) or microfacet:ALPHA (GGX alpha with the film as its Fresnel term, direct).
  Directions are [x, y, z] in the local frame (z = the normal), both pointing away from the
  surface; z < 0 is the substrate side. Each input line is one of
    {\"wavelength_nm\": l, \"wo\": [x,y,z], \"wi\": [x,y,z]}  -> {\"f\": .., \"pdf\": ..}
    {\"wavelength_nm\": l, \"wo\": [x,y,z], \"u\": [u0,u1,u2]} -> {\"wi\": [x,y,z], \"f\": ..,
                                                          \"pdf\": .., \"delta\": true|false}
                                                          or {\"sample\": null}
  f is in 1/sr without the cosine for the continuous lobes (eval covers those only: 0 for a
  smooth film); a delta sample prints its weight (k_r or k_t) as f and its lobe's selection
  probability as pdf. u0 chooses the lobe, u1 and u2 the direction, each in [0, 1).
  \"wavelengths_nm\": [..] (1 to 64, a hero set) instead of wavelength_nm makes f an array;
  \"thickness_scale\": s scales every layer thickness for that line (default 1). Wavelengths
  must lie in the model's range. Bad lines print {\"error\": \"line N: ...\"} as in cases mode.
  --transport T     radiance (default: k_t carries (n_o/n_i)^2) or importance (smooth only).
  --range MIN:MAX   the prepared wavelength range in nm (default 360:830).

QUANTITIES:
  R = |gamma|^2 (Eq. 5 of Hirayama et al. 2000, per polarization; R is the mean of s and p),
  T = power flux into the substrate over incident flux, A = 1 - R - T (absorbed in the layers).

STACK FILES: see docs/stack-format.md. Example: examples/stacks/teapot.json.
";

#[allow(dead_code)] // the tests include this file as a module and call `run` directly
fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let stdin = std::io::stdin();
    let mut input = stdin.lock();
    let mut out = BufWriter::new(std::io::stdout().lock());
    let code = match run(&args, &mut input, &mut out) {
        Ok(code) => code,
        Err(message) => {
            let _ = out.flush();
            eprintln!("eval: {message}");
            eprintln!("Run `eval --help` for usage.");
            2
        }
    };
    let _ = out.flush();
    ExitCode::from(code)
}

#[derive(Default)]
struct Options {
    stack: Option<PathBuf>,
    cases: Option<String>,
    angles: Option<String>,
    wavelengths: Option<String>,
    amplitudes: bool,
    path: Option<String>,
    from_substrate: bool,
    list_materials: bool,
    colour: Option<String>,
    bins: Option<String>,
    observer: Option<String>,
    adapt: bool,
    bsdf: Option<String>,
    bsdf_cases: Option<String>,
    transport: Option<String>,
    range: Option<String>,
}

fn parse_args(args: &[String]) -> Result<Option<Options>, String> {
    let mut o = Options::default();
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        let mut value = |name: &str| option_value(&mut it, name);
        match arg.as_str() {
            "-h" | "--help" => return Ok(None),
            "--angles" => o.angles = Some(value("--angles")?),
            "--wavelengths" => o.wavelengths = Some(value("--wavelengths")?),
            "--cases" => o.cases = Some(value("--cases")?),
            "--path" => o.path = Some(value("--path")?),
            "--amplitudes" => o.amplitudes = true,
            "--from-substrate" => o.from_substrate = true,
            "--list-materials" => o.list_materials = true,
            "--colour" | "--color" => o.colour = Some(value("--colour")?),
            "--bins" => o.bins = Some(value("--bins")?),
            "--observer" => o.observer = Some(value("--observer")?),
            "--adapt" => o.adapt = true,
            "--bsdf" => o.bsdf = Some(value("--bsdf")?),
            "--bsdf-cases" => o.bsdf_cases = Some(value("--bsdf-cases")?),
            "--transport" => o.transport = Some(value("--transport")?),
            "--range" => o.range = Some(value("--range")?),
            s if s.starts_with('-') && s != "-" => return Err(format!("unknown option '{s}'")),
            s => set_stack_file(&mut o.stack, s)?,
        }
    }
    Ok(Some(o))
}

/// Runs the command line `args` (without the program name), reading `--cases -` from `input` and
/// writing results to `out`. Returns the exit status, or a usage/input error message (status 2).
pub fn run(args: &[String], input: &mut dyn BufRead, out: &mut dyn Write) -> Result<u8, String> {
    let Some(o) = parse_args(args)? else {
        let _ = write!(out, "{HELP}");
        return Ok(0);
    };
    if o.list_materials {
        list_materials(out);
        return Ok(0);
    }
    if o.bsdf.is_some() || o.bsdf_cases.is_some() {
        return run_bsdf(&o, input, out);
    }
    if o.transport.is_some() || o.range.is_some() {
        return Err("--transport and --range go with --bsdf".into());
    }
    if let Some(cases) = &o.cases {
        if o.stack.is_some() || o.angles.is_some() || o.wavelengths.is_some() || o.colour.is_some()
        {
            return Err("--cases takes no stack file, --angles, --wavelengths or --colour".into());
        }
        let path = EvalPath::parse(o.path.as_deref().unwrap_or("scalar"))?;
        return run_cases(cases, o.amplitudes, path, input, out);
    }
    if o.path.is_some() {
        return Err("--path goes with --cases".into());
    }
    if o.amplitudes {
        return Err("--amplitudes goes with --cases".into());
    }
    if o.colour.is_none() && (o.bins.is_some() || o.observer.is_some() || o.adapt) {
        return Err("--bins, --observer and --adapt go with --colour".into());
    }
    let Some(path) = &o.stack else {
        return Err("no stack file given".into());
    };
    let angles = parse_list(o.angles.as_deref().unwrap_or("0:89:1"), "--angles")?;
    if let Some(a) = angles.iter().find(|a| !(0.0..=90.0).contains(*a)) {
        return Err(format!("--angles: {a} is outside 0..=90 degrees"));
    }
    if let Some(illuminant) = &o.colour {
        if o.wavelengths.is_some() {
            return Err(
                "--colour samples 360-830 nm itself: use --bins N instead of --wavelengths".into(),
            );
        }
        if o.from_substrate {
            return Err(
                "--colour is for the reflection from the ambient side; drop --from-substrate"
                    .into(),
            );
        }
        let stack = multifilm::json::load_stack(path).map_err(|e| e.to_string())?;
        return run_colour(&stack, &angles, illuminant, &o, out);
    }
    let wavelengths = parse_wavelengths_nm(
        o.wavelengths.as_deref().unwrap_or("380:780:5"),
        "--wavelengths",
    )?;
    let mut stack = multifilm::json::load_stack(path).map_err(|e| e.to_string())?;
    if o.from_substrate {
        stack = stack.reversed().map_err(|e| e.to_string())?;
    }
    run_grid(&stack, &angles, &wavelengths, out).map_err(|e| e.to_string())?;
    Ok(0)
}

/// BSDF mode: one output line per input line (see HELP).
fn run_bsdf(o: &Options, input: &mut dyn BufRead, out: &mut dyn Write) -> Result<u8, String> {
    let (Some(model), Some(source)) = (&o.bsdf, &o.bsdf_cases) else {
        return Err("--bsdf MODEL and --bsdf-cases FILE go together".into());
    };
    if o.cases.is_some() || o.angles.is_some() || o.wavelengths.is_some() || o.colour.is_some() {
        return Err("--bsdf takes no --cases, --angles, --wavelengths or --colour".into());
    }
    if o.path.is_some() || o.amplitudes || o.from_substrate {
        return Err("--path, --amplitudes and --from-substrate do not apply to --bsdf".into());
    }
    let Some(path) = &o.stack else {
        return Err("--bsdf needs a stack file".into());
    };
    let model = eval_paths::BsdfModel::parse(model)?;
    let transport = match o.transport.as_deref() {
        None | Some("radiance") => multifilm::bsdf::Transport::Radiance,
        Some("importance") => multifilm::bsdf::Transport::Importance,
        Some(t) => return Err(format!("--transport: '{t}' (radiance or importance)")),
    };
    let range = match &o.range {
        None => multifilm::coating::DEFAULT_RANGE_NM,
        Some(text) => {
            let v: Vec<f64> = text
                .split(':')
                .map(|s| s.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| format!("--range: '{text}' is not MIN:MAX in nm"))?;
            match v[..] {
                [a, b] => (a, b),
                _ => return Err(format!("--range: '{text}' is not MIN:MAX in nm")),
            }
        }
    };
    let stack = multifilm::json::load_stack(path).map_err(|e| e.to_string())?;
    let bsdf = model.build(&stack, range, transport)?;
    let mut file_reader;
    let reader: &mut dyn BufRead = if source == "-" {
        input
    } else {
        let file = std::fs::File::open(source)
            .map_err(|e| format!("cannot read BSDF cases file '{source}': {e}"))?;
        file_reader = std::io::BufReader::new(file);
        &mut file_reader
    };
    let mut failed = false;
    for (i, line) in reader.lines().enumerate() {
        let result = match line {
            Ok(l) if l.trim().is_empty() => continue,
            Ok(l) => eval_paths::bsdf_line(bsdf.as_ref(), &l),
            Err(e) => Err(format!("cannot read: {e}")),
        };
        let text = result.unwrap_or_else(|message| {
            failed = true;
            error_line(i + 1, &message)
        });
        let _ = writeln!(out, "{text}");
    }
    Ok(if failed { 1 } else { 0 })
}

/// Colour mode: one CSV row per angle (see HELP).
fn run_colour(
    stack: &Stack,
    angles: &[f64],
    illuminant: &str,
    o: &Options,
    out: &mut dyn Write,
) -> Result<u8, String> {
    use multifilm::colour::{
        Adaptation, BandOptions, Clamping, Illuminant, Observer, Sampling, StackColour,
    };
    let illuminant = Illuminant::from_name(illuminant).map_err(|e| format!("--colour: {e}"))?;
    let observer = match &o.observer {
        Some(name) => Observer::from_name(name).map_err(|e| format!("--observer: {e}"))?,
        None => Observer::Cie1931,
    };
    let sampling = match &o.bins {
        None => Sampling::Cie1nm,
        Some(text) => {
            let n: usize = text
                .trim()
                .parse()
                .ok()
                .filter(|&n| (1..=100_000).contains(&n))
                .ok_or_else(|| format!("--bins: '{text}' is not a whole number in 1..=100000"))?;
            Sampling::Bands(n, BandOptions::default())
        }
    };
    let adaptation = if o.adapt {
        Adaptation::BradfordToD65
    } else {
        Adaptation::None
    };
    let colour = StackColour::new(stack, illuminant, observer, sampling)
        .map_err(|e| e.to_string())?
        .with_adaptation(adaptation);
    let _ = writeln!(out, "angle_deg,X,Y,Z,L,a,b,r_lin,g_lin,b_lin,r,g,b");
    for &a in angles {
        let xyz = colour.reflectance_xyz(cos_from_degrees(a));
        let lab = colour.lab(xyz);
        let lin = colour.linear_srgb(xyz);
        let enc = lin.encode(Clamping::Clip);
        let _ = writeln!(
            out,
            "{a},{},{},{},{},{},{},{},{},{},{},{},{}",
            xyz.x, xyz.y, xyz.z, lab.l, lab.a, lab.b, lin.r, lin.g, lin.b, enc.r, enc.g, enc.b
        );
    }
    Ok(0)
}

fn list_materials(out: &mut dyn Write) {
    for entry in multifilm::library::entries() {
        let _ = writeln!(out, "{entry}");
    }
}

fn run_grid(
    stack: &Stack,
    angles: &[f64],
    wavelengths: &[f64],
    out: &mut dyn Write,
) -> Result<(), Error> {
    let plan = stack.plan(wavelengths)?;
    let cos: Vec<f64> = angles.iter().map(|&a| cos_from_degrees(a)).collect();
    let mut responses = vec![multifilm::Response::default(); cos.len()];
    let _ = writeln!(out, "wavelength_nm,angle_deg,Rs,Rp,R,Ts,Tp,T,A");
    for sample in plan.samples() {
        for (r, &c) in responses.iter_mut().zip(&cos) {
            *r = sample.evaluate(c);
        }
        for (r, a) in responses.iter().zip(angles) {
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{},{},{}",
                sample.wavelength_nm(),
                a,
                r.reflectance.s,
                r.reflectance.p,
                r.r(),
                r.transmittance.s,
                r.transmittance.p,
                r.t_into_substrate(),
                r.a()
            );
        }
    }
    Ok(())
}

fn run_cases(
    source: &str,
    amplitudes: bool,
    path: EvalPath,
    input: &mut dyn BufRead,
    out: &mut dyn Write,
) -> Result<u8, String> {
    let mut file_reader;
    let (reader, base): (&mut dyn BufRead, Option<PathBuf>) = if source == "-" {
        (input, None)
    } else {
        let file = std::fs::File::open(source)
            .map_err(|e| format!("cannot read cases file '{source}': {e}"))?;
        file_reader = std::io::BufReader::new(file);
        let base = Path::new(source).parent().map(Path::to_path_buf);
        (&mut file_reader, base)
    };
    let mut lines: Vec<(usize, Parsed)> = Vec::new();
    for (i, line) in reader.lines().enumerate() {
        let parsed = match line {
            Ok(l) if l.trim().is_empty() => continue,
            Ok(l) => parse_line(&l, base.as_deref(), amplitudes, path),
            Err(e) => Parsed::Done(Err(format!("cannot read: {e}"))),
        };
        lines.push((i + 1, parsed));
    }
    let mut failed = false;
    let mut print = |n: usize, result: Result<String, String>| {
        let text = result.unwrap_or_else(|message| {
            failed = true;
            error_line(n, &message)
        });
        let _ = writeln!(out, "{text}");
    };
    let mut i = 0;
    while i < lines.len() {
        // A run: consecutive smooth lines with the same stack text.
        let mut run: Vec<SmoothCase> = Vec::new();
        let mut numbers = Vec::new();
        while i < lines.len() {
            let same = match (&lines[i].1, run.first()) {
                (Parsed::Smooth(c), Some(first)) => c.stack_text == first.stack_text,
                (Parsed::Smooth(_), None) => true,
                _ => false,
            };
            if !same {
                break;
            }
            let (n, Parsed::Smooth(c)) =
                std::mem::replace(&mut lines[i], (0, Parsed::Done(Ok(String::new()))))
            else {
                unreachable!("checked above")
            };
            run.push(*c);
            numbers.push(n);
            i += 1;
        }
        if run.is_empty() {
            let (n, Parsed::Done(result)) =
                std::mem::replace(&mut lines[i], (0, Parsed::Done(Ok(String::new()))))
            else {
                unreachable!("not smooth")
            };
            print(n, result);
            i += 1;
        } else {
            for (n, result) in numbers.into_iter().zip(evaluate_run(path, &run)) {
                print(n, result);
            }
        }
    }
    Ok(if failed { 1 } else { 0 })
}

/// A case line: its output, or a smooth case to evaluate with its run.
enum Parsed {
    Done(Result<String, String>),
    Smooth(Box<SmoothCase>),
}

fn parse_line(line: &str, base: Option<&Path>, amplitudes: bool, path: EvalPath) -> Parsed {
    let value: Value = match serde_json::from_str(line) {
        Ok(v) => v,
        Err(e) => {
            return Parsed::Done(Err(format!("malformed JSON at column {}: {e}", e.column())));
        }
    };
    let Some(map) = value.as_object() else {
        return Parsed::Done(Err("expected a JSON object".to_string()));
    };
    let rough = ["light_angle_deg", "view_angle_deg", "azimuth_deg"]
        .iter()
        .any(|k| map.contains_key(*k));
    if (rough || amplitudes) && path != EvalPath::Scalar {
        return Parsed::Done(Err(
            "rough lines and --amplitudes are evaluated by the scalar path only".into(),
        ));
    }
    if rough || amplitudes {
        return Parsed::Done(case(line, base, amplitudes));
    }
    let smooth = || -> Result<SmoothCase, String> {
        if let Some(key) = map.keys().find(|k| !SMOOTH_FIELDS.contains(&k.as_str())) {
            return Err(format!(
                "unknown field '{key}' (expected stack, angle_deg or cos_theta, wavelength_nm or wavelengths_nm)"
            ));
        }
        let stack_value = map.get("stack").ok_or("missing field 'stack'")?;
        let stack_text = stack_value.to_string();
        let stack = multifilm::json::stack_from_str(&stack_text, base)
            .map_err(|e| format!("stack: {e}"))?;
        parse_smooth(map, stack_text, stack)
    };
    match smooth() {
        Ok(c) => Parsed::Smooth(Box::new(c)),
        Err(e) => Parsed::Done(Err(e)),
    }
}

fn error_line(n: usize, message: &str) -> String {
    let mut m = Map::new();
    m.insert(
        "error".into(),
        Value::String(format!("line {n}: {message}")),
    );
    Value::Object(m).to_string()
}

fn field_f64(map: &Map<String, Value>, key: &str) -> Result<f64, String> {
    let v = map
        .get(key)
        .ok_or_else(|| format!("missing field '{key}'"))?;
    v.as_f64()
        .filter(|x| x.is_finite())
        .ok_or_else(|| format!("{key}: expected a finite number"))
}

fn case(line: &str, base: Option<&Path>, amplitudes: bool) -> Result<String, String> {
    let value: Value = serde_json::from_str(line)
        .map_err(|e| format!("malformed JSON at column {}: {e}", e.column()))?;
    let map = value
        .as_object()
        .ok_or_else(|| "expected a JSON object".to_string())?;
    if ["light_angle_deg", "view_angle_deg", "azimuth_deg"]
        .iter()
        .any(|k| map.contains_key(*k))
    {
        return rough_case(map, base, amplitudes);
    }
    for key in map.keys() {
        if !["stack", "angle_deg", "wavelength_nm"].contains(&key.as_str()) {
            return Err(format!(
                "unknown field '{key}' (expected stack, angle_deg, wavelength_nm)"
            ));
        }
    }
    let stack_value = map.get("stack").ok_or("missing field 'stack'")?;
    let stack = multifilm::json::stack_from_str(&stack_value.to_string(), base)
        .map_err(|e| format!("stack: {e}"))?;
    let angle = field_f64(map, "angle_deg")?;
    if !(0.0..=90.0).contains(&angle) {
        return Err(format!("angle_deg: {angle} is outside 0..=90"));
    }
    let wavelength = field_f64(map, "wavelength_nm")?;
    let sample = stack.sample(wavelength).map_err(|e| e.to_string())?;
    let cos = cos_from_degrees(angle);
    let r = sample.evaluate(cos);
    let mut fields = vec![
        ("Rs", r.reflectance.s),
        ("Rp", r.reflectance.p),
        ("Ts", r.transmittance.s),
        ("Tp", r.transmittance.p),
        ("R", r.r()),
        ("T", r.t_into_substrate()),
        ("A", r.a()),
    ];
    if amplitudes {
        let a = sample.amplitudes(cos);
        fields.extend([
            ("gamma_s_re", a.gamma.s.re),
            ("gamma_s_im", a.gamma.s.im),
            ("gamma_p_re", a.gamma.p.re),
            ("gamma_p_im", a.gamma.p.im),
            ("tau_s_re", a.tau.s.re),
            ("tau_s_im", a.tau.s.im),
            ("tau_p_re", a.tau.p.re),
            ("tau_p_im", a.tau.p.im),
        ]);
    }
    Ok(json_object(&fields))
}

/// A rough-substrate line: k_r at the view angle and k_d in the three diffuse forms (issue 5).
fn rough_case(
    map: &Map<String, Value>,
    base: Option<&Path>,
    amplitudes: bool,
) -> Result<String, String> {
    const KEYS: [&str; 5] = [
        "stack",
        "light_angle_deg",
        "view_angle_deg",
        "azimuth_deg",
        "wavelength_nm",
    ];
    for key in map.keys() {
        if !KEYS.contains(&key.as_str()) {
            return Err(format!(
                "unknown field '{key}' in a rough line (expected stack, light_angle_deg, \
                 view_angle_deg, azimuth_deg, wavelength_nm)"
            ));
        }
    }
    if amplitudes {
        return Err("--amplitudes applies to angle_deg lines only".into());
    }
    let stack_value = map.get("stack").ok_or("missing field 'stack'")?;
    let stack = multifilm::json::stack_from_str(&stack_value.to_string(), base)
        .map_err(|e| format!("stack: {e}"))?;
    let light = field_f64(map, "light_angle_deg")?;
    let view = field_f64(map, "view_angle_deg")?;
    for (name, v) in [("light_angle_deg", light), ("view_angle_deg", view)] {
        if !(0.0..=90.0).contains(&v) {
            return Err(format!("{name}: {v} is outside 0..=90"));
        }
    }
    let azimuth = field_f64(map, "azimuth_deg")?;
    let wavelength = field_f64(map, "wavelength_nm")?;
    let sample =
        multifilm::rough::RoughSample::from_stack(&stack, wavelength).map_err(|e| e.to_string())?;
    let cos_view = cos_from_degrees(view);
    let d = sample.diffuse_terms(cos_from_degrees(light), cos_view, cos_from_degrees(azimuth));
    Ok(json_object(&[
        ("kr", sample.kr(cos_view)),
        ("kd", d.reciprocal.unpolarized()),
        ("kd_energy", d.energy_consistent.unpolarized()),
        ("kd_paper", d.paper_eq17.unpolarized()),
    ]))
}

/// A JSON object with the fields in the given order; numbers in shortest round-trip form.
fn json_object(fields: &[(&str, f64)]) -> String {
    let body: Vec<String> = fields
        .iter()
        .map(|(k, v)| format!("\"{k}\":{}", Value::from(*v)))
        .collect();
    format!("{{{}}}", body.join(","))
}
