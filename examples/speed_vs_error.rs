//! `speed_vs_error`: time per evaluation against error for every way this crate offers to get a
//! reflectance or a colour, on the paper's three Table 1 stacks (Hirayama et al. 2000, Fig. 9).
//!
//! ```text
//! cargo run --release --example speed_vs_error
//! ```
//! Writes `docs/speed-vs-error.md` and `docs/images/speed-vs-error.png`; the last line of stdout
//! is a JSON summary `{"methods": [...], "recommended": {...}}`.
//!
//! Method: for each stack, a fixed set of random queries (seeded): 25 600 (cos θ₀, λ) pairs for
//! reflectance (cos θ₀ uniform in [0, 1], λ uniform in 360–830 nm) and 256 angles for colour
//! (cos θ₀ uniform). Errors are against direct f64 evaluation (reflectance) and against a
//! converged colour (band-averaged, 94 bins of 5 nm, 32 sub-samples per period; checked against
//! the CIE 1 nm sum). Times are medians over repeated passes over the query set in this run.

use std::fmt::Write as _;
use std::hint::black_box;
use std::time::Instant;

use multifilm::colour::{
    Adaptation, BandOptions, Illuminant, Lab, Observer, Sampling, SpectralWeights, StackColour, Xyz,
};
use multifilm::rough::{DiffuseForm, RoughSample};
use multifilm::table::{
    AngleParam, Channel, ColourTable, ColourTableSpec, Plane, SpectralTable, TableSpec,
};
use multifilm::table::{DiffuseFactors, RoughSpecular, Seed};
use multifilm::{Polarized, SampledStack, Stack};
use plotters::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

type Fallible<T> = Result<T, Box<dyn std::error::Error>>;
/// The error a plot panel shows for a method.
type Metric = fn(&Method) -> Option<f64>;

const W_MIN: f64 = 360.0;
const W_MAX: f64 = 830.0;
/// Random wavelengths × angles per wavelength in the reflectance query set.
const R_WAVELENGTHS: usize = 400;
const R_ANGLES: usize = 64;
const COLOUR_ANGLES: usize = 256;
/// Timing passes per method (the median is reported).
const PASSES: usize = 9;

const FIXED_GRIDS: [(usize, usize); 5] = [(32, 48), (64, 95), (90, 95), (128, 189), (256, 377)];
const TOLERANCES: [f64; 3] = [1e-2, 3e-3, 1e-3];
const COLOUR_NODES: [usize; 4] = [16, 32, 64, 256];
const BIN_COUNTS: [usize; 3] = [8, 16, 32];
const STUDY_NODES: [usize; 4] = [32, 64, 128, 256];

/// One row of the report.
#[derive(Clone)]
struct Method {
    name: String,
    stack: String,
    family: &'static str,
    /// What one evaluation yields: `R(cos,λ)` or `colour(cos)`.
    unit: &'static str,
    ns_per_eval: f64,
    /// Tables: ns per lookup through the batch call (`lookup_into`, `lookup_linear_srgb_into`).
    ns_batch: Option<f64>,
    /// For spectral paths: the time to make one colour from them.
    ns_per_colour: Option<f64>,
    max_abs_err_r: Option<f64>,
    mean_de: Option<f64>,
    max_de: Option<f64>,
    bytes: usize,
    note: String,
}

/// The paper's Table 1 stacks with the library's metals and silicon.
fn stacks() -> Fallible<Vec<(String, Stack)>> {
    Ok(multifilm::paper::table1()?
        .into_iter()
        .map(|t| (t.name.to_string(), t.stack))
        .collect())
}

/// The converged colour: 94 band-averaged bins of 5 nm, 32 sub-samples per fringe period.
fn reference_sampling() -> Sampling {
    Sampling::Bands(
        94,
        BandOptions {
            samples_per_period: 32.0,
            min_subsamples: 8,
            max_subsamples: 256,
        },
    )
}

/// The angular-coordinate study: max |ΔR| of interpolation along the angle only (queries at the
/// wavelength nodes, 900 angles 0.05°, 0.15°, …, 89.95°) for each coordinate and node count.
fn angle_study(stack: &Stack) -> Fallible<Vec<(AngleParam, Vec<f64>)>> {
    let params = [
        AngleParam::CosTheta,
        AngleParam::Theta,
        AngleParam::SinTheta,
        AngleParam::SinSquared,
    ];
    let mut rows = Vec::new();
    for p in params {
        let mut errs = Vec::new();
        for &na in &STUDY_NODES {
            let spec = grid_spec(na, 48).with_angle_param(p);
            let table: SpectralTable<f64> = SpectralTable::build(stack, &spec)?;
            let plane = table.plane(Channel::R)?;
            let mut worst = 0.0f64;
            for &w in table.wavelength_axis().nodes() {
                let sample = stack.sample(w)?;
                for i in 0..900 {
                    let c = ((i as f64 + 0.5) * 0.1).to_radians().cos();
                    worst =
                        worst.max((plane.lookup(c, w) - sample.reflectance(c).unpolarized()).abs());
                }
            }
            errs.push(worst);
        }
        rows.push((p, errs));
    }
    Ok(rows)
}

/// Median over passes of (time of one pass / evaluations per pass), in ns.
fn median_ns(evals_per_pass: usize, mut pass: impl FnMut()) -> f64 {
    pass(); // warm-up
    let mut t: Vec<f64> = (0..PASSES)
        .map(|_| {
            let t0 = Instant::now();
            pass();
            t0.elapsed().as_secs_f64() * 1e9 / evals_per_pass as f64
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

/// A query set: one sample per random wavelength and, for each, random cos θ₀ with the sample's
/// direct value there.
struct Queries<S> {
    samples: Vec<S>,
    /// (sample index, cos θ₀, wavelength, direct value).
    points: Vec<(usize, f64, f64, f64)>,
}

/// `wavelengths` random wavelengths in [W_MIN, W_MAX), each sampled by `sample`, times `angles`
/// random cos θ₀ in [0, 1) valued by `value`, all drawn from `rng` in that order.
fn queries<S>(
    rng: &mut ChaCha8Rng,
    wavelengths: usize,
    angles: usize,
    sample: impl Fn(f64) -> multifilm::Result<S>,
    value: impl Fn(&S, f64) -> f64,
) -> Fallible<Queries<S>> {
    let mut samples = Vec::new();
    let mut points = Vec::new();
    for i in 0..wavelengths {
        let w = rng.gen_range(W_MIN..W_MAX);
        let s = sample(w)?;
        for _ in 0..angles {
            let c: f64 = rng.gen_range(0.0..1.0);
            points.push((i, c, w, value(&s, c)));
        }
        samples.push(s);
    }
    Ok(Queries { samples, points })
}

/// The reflectance query set of one stack and its direct values.
type RQueries = Queries<SampledStack>;

fn r_queries(stack: &Stack, seed: u64) -> Fallible<RQueries> {
    queries(
        &mut ChaCha8Rng::seed_from_u64(seed),
        R_WAVELENGTHS,
        R_ANGLES,
        |w| stack.sample(w),
        |s, c| s.evaluate(c).r(),
    )
}

/// Median ns per direct evaluation `eval(sample, cos θ₀)` over the query set `q`.
fn direct_ns<S>(q: &Queries<S>, eval: impl Fn(&S, f64) -> f64) -> f64 {
    median_ns(q.points.len(), || {
        let mut acc = 0.0;
        for &(i, c, _, _) in &q.points {
            acc += eval(&q.samples[i], black_box(c));
        }
        black_box(acc);
    })
}

/// The largest |lookup − direct| of `plane` over `points` and where it is: (error, cos θ₀, λ).
fn worst_lookup(plane: &Plane<'_>, points: &[(usize, f64, f64, f64)]) -> (f64, f64, f64) {
    points
        .iter()
        .fold((0.0f64, 1.0, W_MIN), |acc, &(_, c, w, r)| {
            let e = (plane.lookup(c, w) as f64 - r).abs();
            if e > acc.0 { (e, c, w) } else { acc }
        })
}

/// Median ns per single `Plane::lookup` over `points`.
fn lookup_ns(plane: &Plane<'_>, points: &[(usize, f64, f64, f64)]) -> f64 {
    median_ns(points.len(), || {
        let mut acc = 0.0f32;
        for &(_, c, w, _) in points {
            acc += plane.lookup(black_box(c), black_box(w));
        }
        black_box(acc);
    })
}

/// The value `build` returns and the time it took, in ms.
fn build_timed<T, E: std::error::Error + 'static>(
    build: impl FnOnce() -> Result<T, E>,
) -> Fallible<(T, f64)> {
    let t0 = Instant::now();
    let value = build()?;
    Ok((value, t0.elapsed().as_secs_f64() * 1e3))
}

/// A reflectance table over [W_MIN, W_MAX] with `na` angle × `nw` wavelength nodes.
fn grid_spec(na: usize, nw: usize) -> TableSpec {
    TableSpec::reflectance()
        .with_wavelength_range_nm(W_MIN, W_MAX)
        .with_nodes(na, nw)
}

/// An error-controlled reflectance table: 17 × 33 nodes refined to max |ΔR| ≤ `tolerance`.
fn tolerance_spec(tolerance: f64) -> TableSpec {
    grid_spec(17, 33).with_tolerance(tolerance)
}

/// The report family of a table built from `spec`.
fn table_family(spec: &TableSpec) -> &'static str {
    if spec.tolerance.is_some() {
        "error-controlled table"
    } else {
        "spectral table"
    }
}

/// `label`, followed by the node counts `size` the build chose when it `refined` its axes.
fn sized_label(label: String, refined: bool, size: impl FnOnce() -> String) -> String {
    if refined {
        format!("{label} ({})", size())
    } else {
        label
    }
}

/// (angle nodes, wavelength nodes) of `table`.
fn node_counts(table: &SpectralTable) -> (usize, usize) {
    (table.angle_axis().len(), table.wavelength_axis().len())
}

/// Colour of an R plane at cos θ₀: its spectrum at the wavelength nodes, integrated
/// against the CIE products as a piecewise-linear spectrum.
fn table_colour(
    plane: &Plane<'_>,
    weights: &SpectralWeights,
    c: f64,
    (spectrum, buf): (&mut [f32], &mut [f64]),
) -> Xyz {
    // The spectrum at the wavelength nodes: bit for bit `plane.lookup(c, w)` there.
    plane.lookup_spectrum_into(c, spectrum);
    for (b, &v) in buf.iter_mut().zip(spectrum.iter()) {
        *b = v as f64;
    }
    weights.xyz(buf)
}

fn de_stats(reference: &[Lab], got: impl Iterator<Item = Lab>) -> (f64, f64) {
    let (mut sum, mut max, mut n) = (0.0, 0.0f64, 0usize);
    for (r, g) in reference.iter().zip(got) {
        let d = r.delta_e_2000(&g);
        sum += d;
        max = max.max(d);
        n += 1;
    }
    (sum / n as f64, max)
}

/// Mean and max ΔE₀₀ of `colour` at `angles` (relative to `white`) against `reference`.
fn colour_de(reference: &[Lab], colour: &StackColour, angles: &[f64], white: Xyz) -> (f64, f64) {
    de_stats(
        reference,
        angles
            .iter()
            .map(|&c| colour.reflectance_xyz(c).to_lab(white)),
    )
}

/// Median ns per colour of `colour` over the first 32 of `angles`.
fn colour_ns(colour: &StackColour, angles: &[f64]) -> f64 {
    let subset = &angles[..32];
    median_ns(subset.len(), || {
        for &c in subset {
            black_box(colour.reflectance_xyz(black_box(c)));
        }
    })
}

impl Method {
    /// A row for `name` on `stack` at `ns_per_eval`, with nothing else measured (no errors, no
    /// colour, no bytes, no note); each family's row states the rest by struct update.
    fn timed(
        name: impl Into<String>,
        stack: &str,
        family: &'static str,
        unit: &'static str,
        ns_per_eval: f64,
    ) -> Method {
        Method {
            name: name.into(),
            stack: stack.to_string(),
            family,
            unit,
            ns_per_eval,
            ns_batch: None,
            ns_per_colour: None,
            max_abs_err_r: None,
            mean_de: None,
            max_de: None,
            bytes: 0,
            note: String::new(),
        }
    }
}

fn main() -> Fallible<()> {
    let started = Instant::now();
    let illuminant = Illuminant::d65();
    let observer = Observer::Cie1931;
    let mut methods: Vec<Method> = Vec::new();
    let mut notes = String::new();
    let mut study = String::new();
    writeln!(
        study,
        "| stack | coordinate | {} |",
        STUDY_NODES.map(|n| format!("{n} nodes")).join(" | ")
    )?;
    writeln!(study, "|---|---|{}", "---:|".repeat(STUDY_NODES.len()))?;
    for (si, (name, stack)) in stacks()?.into_iter().enumerate() {
        eprintln!("{name}: angle study");
        for (p, errs) in angle_study(&stack)? {
            writeln!(
                study,
                "| {name} | {} | {} |",
                p.name(),
                errs.iter()
                    .map(|e| format!("{e:.2e}"))
                    .collect::<Vec<_>>()
                    .join(" | ")
            )?;
        }
        eprintln!("{name}: queries");
        let rq = r_queries(&stack, 10 + si as u64)?;
        let mut rng = ChaCha8Rng::seed_from_u64(100 + si as u64);
        let angles: Vec<f64> = (0..COLOUR_ANGLES)
            .map(|_| rng.gen_range(0.0..1.0))
            .collect();
        let reference_colour =
            StackColour::new(&stack, illuminant, observer, reference_sampling())?;
        let white = reference_colour.white();
        let reference: Vec<Lab> = angles
            .iter()
            .map(|&c| reference_colour.reflectance_xyz(c).to_lab(white))
            .collect();
        let cie1nm = StackColour::new(&stack, illuminant, observer, Sampling::Cie1nm)?;
        let (mean_1nm, max_1nm) = colour_de(&reference, &cie1nm, &angles, white);
        writeln!(
            notes,
            "- {name}: the reference colour ({} evaluations per colour) differs from the CIE 1 nm sum by mean ΔE₀₀ {mean_1nm:.4}, max {max_1nm:.4}.",
            reference_colour.cost()
        )?;

        // Direct f64 evaluation.
        let ns_direct = direct_ns(&rq, |s, c| s.reflectance(c).unpolarized());
        methods.push(Method {
            ns_per_colour: Some(colour_ns(&cie1nm, &angles)),
            max_abs_err_r: Some(0.0),
            mean_de: Some(mean_1nm),
            max_de: Some(max_1nm),
            note: "the reference for R; its colour is the CIE 1 nm sum (471 evaluations)".into(),
            ..Method::timed("direct-f64", &name, "direct", "R(cos,λ)", ns_direct)
        });

        // The batch kernel (SIMD where the CPU has it), f64 and f32, over the same wavelengths and
        // a fixed set of angles.
        simd_methods(&name, &stack, &rq, si, &mut methods)?;

        // Spectral tables: fixed grids and error-controlled builds.
        let specs = FIXED_GRIDS
            .iter()
            .map(|&(na, nw)| (format!("table-{na}x{nw}-linear"), grid_spec(na, nw)))
            .chain(
                TOLERANCES
                    .iter()
                    .map(|&tol| (format!("table-tol{tol:e}-linear"), tolerance_spec(tol))),
            );
        let mut buf = Vec::new();
        let (query_cos, query_wl): (Vec<f64>, Vec<f64>) =
            rq.points.iter().map(|&(_, c, w, _)| (c, w)).unzip();
        let n_r = rq.points.len();
        let mut lookups = vec![0f32; n_r];
        for (label, spec) in specs {
            eprintln!("{name}: {label}");
            let (table, build_ms) = build_timed(|| SpectralTable::build(&stack, &spec))?;
            let plane = table.plane(Channel::R)?;
            let (max_err, worst_c, worst_w) = worst_lookup(&plane, &rq.points);
            let ns = lookup_ns(&plane, &rq.points);
            let ns_batch = median_ns(n_r, || {
                plane.lookup_into(black_box(&query_cos), black_box(&query_wl), &mut lookups);
                black_box(&lookups);
            });
            let nodes = table.wavelength_axis().nodes().to_vec();
            let weights = SpectralWeights::for_samples_integrated(&nodes, illuminant, observer)?;
            buf.resize(nodes.len(), 0.0);
            let mut spectrum = vec![0f32; nodes.len()];
            let (mean_de, max_de) = de_stats(
                &reference,
                angles.iter().map(|&c| {
                    table_colour(&plane, &weights, c, (&mut spectrum, &mut buf)).to_lab(white)
                }),
            );
            let ns_colour = median_ns(angles.len(), || {
                for &c in &angles {
                    black_box(table_colour(
                        &plane,
                        &weights,
                        black_box(c),
                        (&mut spectrum, &mut buf),
                    ));
                }
            });
            let (na, nw) = node_counts(&table);
            let label = sized_label(label, spec.tolerance.is_some(), || format!("{na}x{nw}"));
            methods.push(Method {
                ns_batch: Some(ns_batch),
                ns_per_colour: Some(ns_colour),
                max_abs_err_r: Some(max_err),
                mean_de: Some(mean_de),
                max_de: Some(max_de),
                bytes: table.bytes(),
                note: format!(
                    "{na}×{nw} nodes{}, built in {build_ms:.0} ms; worst at θ = {:.1}°, λ = {worst_w:.0} nm; colour = one lookup_spectrum_into ({nw} values) + dot product",
                    if table.angle_axis().is_uniform() && table.wavelength_axis().is_uniform() {
                        ""
                    } else {
                        " (non-uniform)"
                    },
                    worst_c.acos().to_degrees()
                ),
                ..Method::timed(label, &name, table_family(&spec), "R(cos,λ)", ns)
            });
        }

        // 1-D colour tables from the converged band-averaged colour: their error is the table's own.
        let colour94 = StackColour::new(&stack, illuminant, observer, reference_sampling())?
            .with_adaptation(Adaptation::BradfordToD65);
        let colour_specs = COLOUR_NODES
            .iter()
            .map(|&n| (format!("colour-table-{n}"), ColourTableSpec::reflectance(n)))
            .chain(std::iter::once((
                "colour-table-tol0.5".to_string(),
                ColourTableSpec::reflectance(9).with_tolerance_de2000(0.5),
            )));
        for (label, spec) in colour_specs {
            eprintln!("{name}: {label}");
            let (table, build_ms) = build_timed(|| ColourTable::build(&colour94, &spec))?;
            let n = table.axis().len();
            let (mean_de, max_de) = de_stats(
                &reference,
                angles.iter().map(|&c| {
                    let x = table.lookup_xyz(c);
                    Xyz::new(x[0] as f64, x[1] as f64, x[2] as f64).to_lab(white)
                }),
            );
            let ns = median_ns(angles.len() * 64, || {
                let mut acc = 0.0f32;
                for _ in 0..64 {
                    for &c in &angles {
                        acc += table.lookup_linear_srgb(black_box(c))[1];
                    }
                }
                black_box(acc);
            });
            let mut rgb = vec![[0f32; 3]; angles.len()];
            let ns_batch = median_ns(angles.len() * 64, || {
                for _ in 0..64 {
                    table.lookup_linear_srgb_into(black_box(&angles), &mut rgb);
                    black_box(&rgb);
                }
            });
            let label = sized_label(label, spec.tolerance_de2000.is_some(), || n.to_string());
            methods.push(Method {
                ns_batch: Some(ns_batch),
                ns_per_colour: Some(ns),
                mean_de: Some(mean_de),
                max_de: Some(max_de),
                bytes: table.bytes(),
                note: format!(
                    "linear sRGB + XYZ at {n} cos θ₀ nodes from 94 band-averaged bins ({} evaluations per node), built in {build_ms:.0} ms; build's own midpoint check: max ΔE₀₀ {:.3}",
                    colour94.cost(),
                    table.report().max_de2000
                ),
                ..Method::timed(label, &name, "colour table", "colour(cos)", ns)
            });
        }

        // Direct colour from spectral bins (the colour module).
        for &bins in &BIN_COUNTS {
            for (label, sampling) in [
                (
                    format!("bins-{bins}-band-averaged"),
                    Sampling::Bands(bins, BandOptions::default()),
                ),
                (
                    format!("bins-{bins}-bin-means"),
                    Sampling::BinMeans(bins, BandOptions::default()),
                ),
                (format!("bins-{bins}-point-samples"), Sampling::Points(bins)),
            ] {
                eprintln!("{name}: {label}");
                let colour = StackColour::new(&stack, illuminant, observer, sampling)?;
                let (mean_de, max_de) = colour_de(&reference, &colour, &angles, white);
                let ns = colour_ns(&colour, &angles);
                methods.push(Method {
                    ns_per_colour: Some(ns),
                    mean_de: Some(mean_de),
                    max_de: Some(max_de),
                    note: format!("{} stack evaluations per colour", colour.cost()),
                    ..Method::timed(label, &name, "spectral bins (direct)", "colour(cos)", ns)
                });
            }
        }
        rough_methods(&name, &stack, si, &mut methods)?;
    }

    let recommended = recommend(&methods);
    write_report(
        &methods,
        &recommended,
        &notes,
        &study,
        started.elapsed().as_secs_f64(),
    )?;
    plot("docs/images/speed-vs-error.png", &methods)?;
    println!("{}", json_summary(&methods, &recommended));
    Ok(())
}

/// `SpectralPlan::reflectance_into` (f64) and `reflectance_f32_into` (f32) over the query set's
/// wavelengths × 64 random angles, against scalar f64 evaluation.
fn simd_methods(
    name: &str,
    stack: &Stack,
    rq: &RQueries,
    si: usize,
    methods: &mut Vec<Method>,
) -> Fallible<()> {
    let mut rng = ChaCha8Rng::seed_from_u64(300 + si as u64);
    let wavelengths: Vec<f64> = rq.samples.iter().map(SampledStack::wavelength_nm).collect();
    let plan = stack.plan(&wavelengths)?;
    let cos32: Vec<f32> = (0..64).map(|_| rng.gen_range(0.0f32..1.0)).collect();
    let cos: Vec<f64> = cos32.iter().map(|&c| c as f64).collect();
    let reference: Vec<f64> = rq
        .samples
        .iter()
        .flat_map(|s| cos.iter().map(move |&c| s.reflectance(c).unpolarized()))
        .collect();
    let n = reference.len();
    let mut out64 = vec![Polarized::<f64>::default(); n];
    let mut out32 = vec![Polarized::<f32>::default(); n];
    plan.reflectance_into(&cos, &mut out64);
    plan.reflectance_f32_into(&cos32, &mut out32);
    let err64 = out64
        .iter()
        .zip(&reference)
        .map(|(o, r)| (o.unpolarized() - r).abs())
        .fold(0.0, f64::max);
    let err32 = out32
        .iter()
        .zip(&reference)
        .map(|(o, r)| (0.5 * (o.s as f64 + o.p as f64) - r).abs())
        .fold(0.0, f64::max);
    let ns64 = median_ns(n, || {
        plan.reflectance_into(black_box(&cos), &mut out64);
        black_box(&out64);
    });
    let ns32 = median_ns(n, || {
        plan.reflectance_f32_into(black_box(&cos32), &mut out32);
        black_box(&out32);
    });
    let isa = multifilm::kernel::Isa::detect().name();
    for (label, ns, err, note) in [
        (
            "direct-batch-f64",
            ns64,
            err64,
            "SpectralPlan::reflectance_into",
        ),
        (
            "direct-batch-f32",
            ns32,
            err32,
            "SpectralPlan::reflectance_f32_into",
        ),
    ] {
        methods.push(Method {
            max_abs_err_r: Some(err),
            note: format!(
                "{note} ({isa}): {} wavelengths × 64 angles per call; error against scalar f64",
                wavelengths.len()
            ),
            ..Method::timed(label, name, "direct", "R(cos,λ)", ns)
        });
    }
    Ok(())
}

/// The rough variants (σ₀ = 50 nm, τ = 300 nm, Fig. 9(b)): k_r directly and from spectral
/// tables, k_d directly and from the factor tables.
fn rough_methods(name: &str, smooth: &Stack, si: usize, methods: &mut Vec<Method>) -> Fallible<()> {
    let stack = multifilm::paper::roughened(smooth.clone())?;
    let rname = format!("{name}-rough");
    let mut rng = ChaCha8Rng::seed_from_u64(200 + si as u64);
    // k_r queries: 200 wavelengths × 64 angles.
    let kr = queries(
        &mut rng,
        200,
        64,
        |w| RoughSample::from_stack(&stack, w),
        |s, c| s.kr(c),
    )?;
    methods.push(Method {
        max_abs_err_r: Some(0.0),
        note: "RoughSample::kr (Eqs. 9, 10, 5): the reference for k_r".into(),
        ..Method::timed(
            "direct-kr-f64",
            &rname,
            "direct",
            "k_r(cos,λ)",
            direct_ns(&kr, RoughSample::kr),
        )
    });
    let source = RoughSpecular(&stack);
    let specs = [
        ("kr-table-90x95-linear", grid_spec(90, 95)),
        ("kr-table-256x377-linear", grid_spec(256, 377)),
        ("kr-table-tol1e-2-linear", tolerance_spec(1e-2)),
    ];
    for (label, spec) in specs {
        eprintln!("{rname}: {label}");
        let (table, build_ms) = build_timed(|| SpectralTable::build_from(&source, &spec))?;
        let plane = table.plane(Channel::R)?;
        let (max_err, _, _) = worst_lookup(&plane, &kr.points);
        let ns = lookup_ns(&plane, &kr.points);
        let (na, nw) = node_counts(&table);
        let label = sized_label(label.into(), spec.tolerance.is_some(), || {
            format!("{na}x{nw}")
        });
        methods.push(Method {
            max_abs_err_r: Some(max_err),
            bytes: table.bytes(),
            note: format!("{na}×{nw} nodes, built in {build_ms:.0} ms"),
            ..Method::timed(label, &rname, table_family(&spec), "k_r(cos,λ)", ns)
        });
    }
    // k_d queries: 64 wavelengths × 64 (light, view, azimuth).
    let form = DiffuseForm::Reciprocal;
    let mut kd_samples = Vec::new();
    let mut kd_points = Vec::new();
    for i in 0..64 {
        let w = rng.gen_range(W_MIN..W_MAX);
        let s = RoughSample::from_stack(&stack, w)?;
        let seed = Seed::new(&stack, w)?;
        for _ in 0..64 {
            let (cl, cv, ca): (f64, f64, f64) = (
                rng.gen_range(0.0..1.0),
                rng.gen_range(0.0..1.0),
                rng.gen_range(-1.0..1.0),
            );
            kd_points.push((i, cl, cv, ca, w, s.kd(cl, cv, ca, form)));
        }
        kd_samples.push((s, seed));
    }
    let ns = median_ns(kd_points.len(), || {
        let mut acc = 0.0;
        for &(i, cl, cv, ca, _, _) in &kd_points {
            acc += kd_samples[i].0.kd(black_box(cl), cv, ca, form);
        }
        black_box(acc);
    });
    let kd_max = kd_points.iter().map(|p| p.5).fold(0.0, f64::max);
    methods.push(Method {
        max_abs_err_r: Some(0.0),
        note: format!("RoughSample::kd, Reciprocal form (Eqs. 15–17); largest k_d in the query set {kd_max:.3} 1/sr"),
        ..Method::timed("direct-kd-f64", &rname, "direct", "k_d(l,v,φ,λ)", ns)
    });
    let specs = [
        ("kd-factors-90x95-linear", grid_spec(90, 95)),
        ("kd-factors-tol1e-2-linear", tolerance_spec(1e-2)),
    ];
    for (label, spec) in specs {
        eprintln!("{rname}: {label}");
        let (tables, build_ms) = build_timed(|| DiffuseFactors::build(&stack, form, &spec))?;
        let max_err = kd_points
            .iter()
            .map(|&(i, cl, cv, ca, w, kd)| (tables.kd(&kd_samples[i].1, cl, cv, ca, w) - kd).abs())
            .fold(0.0, f64::max);
        let ns = median_ns(kd_points.len(), || {
            let mut acc = 0.0;
            for &(i, cl, cv, ca, w, _) in &kd_points {
                acc += tables.kd(&kd_samples[i].1, black_box(cl), cv, ca, w);
            }
            black_box(acc);
        });
        let label = sized_label(label.into(), spec.tolerance.is_some(), || {
            let (l, v) = (node_counts(tables.light()), node_counts(tables.view()));
            format!("{}x{} + {}x{}", l.0, l.1, v.0, v.1)
        });
        methods.push(Method {
            max_abs_err_r: Some(max_err),
            bytes: tables.bytes(),
            note: format!("two factor tables (s, p each) + the He–Torrance seed evaluated directly; max \\|Δk_d\\| in 1/sr; built in {build_ms:.0} ms"),
            ..Method::timed(label, &rname, table_family(&spec), "k_d(l,v,φ,λ)", ns)
        });
    }
    Ok(())
}

/// The renderer recommendation, computed from the measurements.
struct Recommendation {
    rgb: String,
    spectral: String,
    why: String,
}

fn worst_over_stacks(methods: &[Method], name_prefix: &str, f: impl Fn(&Method) -> f64) -> f64 {
    methods
        .iter()
        .filter(|m| m.name.starts_with(name_prefix))
        .map(f)
        .fold(0.0, f64::max)
}

fn recommend(methods: &[Method]) -> Recommendation {
    // RGB: the smallest colour table whose max ΔE00 over all three stacks is below 1.
    let rgb = COLOUR_NODES
        .iter()
        .map(|n| format!("colour-table-{n}"))
        .find(|name| worst_over_stacks(methods, name, |m| m.max_de.unwrap_or(f64::INFINITY)) < 1.0)
        .unwrap_or_else(|| format!("colour-table-{}", COLOUR_NODES[COLOUR_NODES.len() - 1]));
    // Spectral: the cheapest (bytes, worst stack) table meeting max |ΔR| ≤ 1e-2 on every stack.
    let mut best: Option<(usize, String)> = None;
    let families: Vec<String> = FIXED_GRIDS
        .iter()
        .map(|(a, w)| format!("table-{a}x{w}-linear"))
        .chain(TOLERANCES.iter().map(|t| format!("table-tol{t:e}-linear")))
        .collect();
    for f in families {
        let err = worst_over_stacks(methods, &f, |m| m.max_abs_err_r.unwrap_or(f64::INFINITY));
        let bytes = methods
            .iter()
            .filter(|m| m.name.starts_with(&f))
            .map(|m| m.bytes)
            .max()
            .unwrap_or(usize::MAX);
        if err <= 1e-2 && best.as_ref().is_none_or(|(b, _)| bytes < *b) {
            best = Some((bytes, f));
        }
    }
    let spectral = best.map_or("none met 1e-2".to_string(), |(_, f)| f);
    let rgb_de = worst_over_stacks(methods, &rgb, |m| m.max_de.unwrap_or(0.0));
    let rgb_ns = worst_over_stacks(methods, &rgb, |m| m.ns_per_eval);
    let rgb_batch = worst_over_stacks(methods, &rgb, |m| m.ns_batch.unwrap_or(f64::NAN));
    let (gna, gnw) = FIXED_GRIDS[FIXED_GRIDS.len() - 1];
    let biggest = format!("table-{gna}x{gnw}-linear");
    let biggest_err = worst_over_stacks(methods, &biggest, |m| m.max_abs_err_r.unwrap_or(0.0));
    let spectral_bytes = worst_over_stacks(methods, &spectral, |m| m.bytes as f64);
    let spectral_ns = worst_over_stacks(methods, &spectral, |m| m.ns_per_eval);
    let spectral_batch = worst_over_stacks(methods, &spectral, |m| m.ns_batch.unwrap_or(f64::NAN));
    let batch_ns = worst_over_stacks(methods, "direct-batch-f32", |m| m.ns_per_eval);
    let batch_err = worst_over_stacks(methods, "direct-batch-f32", |m| {
        m.max_abs_err_r.unwrap_or(f64::INFINITY)
    });
    let why = format!(
        "RGB renderer: {rgb} is the smallest 1-D colour table with max ΔE00 < 1 on all three stacks \
         (worst {rgb_de:.2}), at most {rgb_ns:.1} ns per colour in this run \
         ({rgb_batch:.1} ns batched); it is tabulated from \
         band-averaged spectra, so thick films do not alias, and it is the cheapest path by far. \
         Spectral renderer: {spectral} is the smallest table tried with max |ΔR| <= 1e-2 on all \
         three stacks (at most {spectral_bytes:.0} bytes, {spectral_ns:.1} ns per lookup, \
         {spectral_batch:.1} ns batched); no uniform \
         grid tried gets there (the largest, {biggest}, has max |ΔR| {biggest_err:.2}), because \
         the stacks' sharpest features are narrow and local, near grazing incidence (see the \
         'worst at' notes), which is where the per-axis refinement puts its nodes. A renderer that \
         can batch many angles per wavelength can skip tables: the batch kernel in f32 \
         (direct-batch-f32) took at most {batch_ns:.1} ns per R with max |ΔR| {batch_err:.1e} in \
         this run."
    );
    Recommendation { rgb, spectral, why }
}

fn fmt_opt(v: Option<f64>, prec: usize) -> String {
    v.map_or("–".into(), |x| {
        if x != 0.0 && x.abs() < 10f64.powi(-(prec as i32)) {
            format!("{x:.1e}")
        } else {
            format!("{x:.prec$}")
        }
    })
}

fn write_report(
    methods: &[Method],
    rec: &Recommendation,
    notes: &str,
    study: &str,
    seconds: f64,
) -> Fallible<()> {
    let mut md = String::new();
    writeln!(
        md,
        "# Speed against error: reflectance and colour of the Table 1 stacks\n"
    )?;
    writeln!(
        md,
        "Generated by `cargo run --release --example speed_vs_error` (do not edit; rerun it). \
         The stacks are the paper's Table 1 (Hirayama et al. 2000, Fig. 9), smooth, with the \
         library's metals (Ag, Al, Au, Cu: McPeak 2015; Si: Green 2008) and dielectrics A (n = 1.4) \
         and B (n = 2.0); the `-rough` sections add the rough substrate of Fig. 9(b) \
         (σ₀ = 50 nm, τ = 300 nm). This run took {seconds:.0} s.\n"
    )?;
    writeln!(
        md,
        "**How it was measured.** Reflectance: {} random (cos θ₀, λ) per stack, cos θ₀ uniform in \
         [0, 1], λ uniform in {W_MIN}–{W_MAX} nm; max |ΔR| against direct f64 evaluation of the \
         unpolarized R. Colour: {COLOUR_ANGLES} random cos θ₀, reflected colour under D65 (CIE 1931 \
         observer); ΔE₀₀ against a converged colour (94 band-averaged 5 nm bins, 32 sub-samples per \
         fringe period). Spectral tables give a colour by looking up their whole spectrum at the \
         angle (`Plane::lookup_spectrum_into`, the values at the wavelength nodes) and \
         integrating the piecewise-linear spectrum against the CIE products. Times are the median \
         over {PASSES} passes over the query set, in ns per evaluation on this machine (release \
         build, one thread); the machine is shared, so absolute times vary between runs, their \
         ratios much less. \"ns/eval\" is one call per evaluation (`Plane::lookup`, \
         `ColourTable::lookup_linear_srgb`), as a renderer shading one hit at a time makes; \
         \"ns/eval batched\" is the same lookups through one batch call over the whole query set \
         (`Plane::lookup_into`, `ColourTable::lookup_linear_srgb_into`: explicit gathers on \
         AVX2/AVX-512, bit-identical results). Bytes are what the table holds (values, axes, index \
         maps).\n",
        R_WAVELENGTHS * R_ANGLES
    )?;
    writeln!(md, "Convergence of the colour reference:\n\n{notes}")?;
    for stack in [
        "teapot",
        "cylinder",
        "sphere",
        "teapot-rough",
        "cylinder-rough",
        "sphere-rough",
    ] {
        writeln!(md, "## {stack}\n")?;
        writeln!(
            md,
            "| method | one evaluation | ns/eval | ns/eval batched | ns/colour | max \\|ΔR\\| | mean ΔE₀₀ | max ΔE₀₀ | bytes | notes |"
        )?;
        writeln!(md, "|---|---|---:|---:|---:|---:|---:|---:|---:|---|")?;
        for m in methods.iter().filter(|m| m.stack == stack) {
            writeln!(
                md,
                "| {} | {} | {:.1} | {} | {} | {} | {} | {} | {} | {} |",
                m.name,
                m.unit,
                m.ns_per_eval,
                m.ns_batch.map_or("–".into(), |v| format!("{v:.1}")),
                m.ns_per_colour.map_or("–".into(), |v| format!("{v:.0}")),
                fmt_opt(m.max_abs_err_r, 4),
                fmt_opt(m.mean_de, 3),
                fmt_opt(m.max_de, 3),
                m.bytes,
                m.note
            )?;
        }
        writeln!(md)?;
    }
    writeln!(
        md,
        "![ns per evaluation against error](images/speed-vs-error.png)\n"
    )?;
    writeln!(md, "## The angular coordinate of spectral tables\n")?;
    writeln!(
        md,
        "Max |ΔR| of interpolating along the angle only (queries at the 48 wavelength nodes, 900 \
         angles 0.05°, 0.15°, …, 89.95°), for the same number of uniformly spaced angle nodes in \
         each coordinate. This is the measurement behind the default `cos_theta` \
         (`docs/tables.md`).\n\n{study}"
    )?;
    writeln!(md, "## Not measured here\n")?;
    writeln!(
        md,
        "- Colour of the rough stacks: the colour module's `StackColour` evaluates smooth stacks, so \
         the rough sections report k_r and k_d only (`-rough` rows; k_d errors are in 1/sr, not in \
         the plot).\n\
         - The batch kernel's colour path: `direct-batch-*` rows give R only.\n"
    )?;
    writeln!(md, "## Recommended setting for a renderer\n")?;
    writeln!(
        md,
        "- RGB: **{}**.\n- Spectral: **{}**.\n\n{}\n",
        rec.rgb, rec.spectral, rec.why
    )?;
    std::fs::create_dir_all("docs")?;
    std::fs::write("docs/speed-vs-error.md", md)?;
    Ok(())
}

fn json_escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            c if (c as u32) < 0x20 => o.push_str(&format!("\\u{:04x}", c as u32)),
            c => o.push(c),
        }
    }
    o
}

fn json_num(v: Option<f64>) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:e}"),
        _ => "null".into(),
    }
}

fn json_summary(methods: &[Method], rec: &Recommendation) -> String {
    let rows: Vec<String> = methods
        .iter()
        .map(|m| {
            format!(
                "{{\"name\":\"{}\",\"stack\":\"{}\",\"kind\":\"{}\",\"ns_per_eval\":{},\"ns_per_eval_batch\":{},\"ns_per_colour\":{},\"max_abs_err_R\":{},\"mean_dE2000\":{},\"max_dE2000\":{},\"bytes\":{}}}",
                json_escape(&m.name),
                m.stack,
                json_escape(m.unit),
                json_num(Some(m.ns_per_eval)),
                json_num(m.ns_batch),
                json_num(m.ns_per_colour),
                json_num(m.max_abs_err_r),
                json_num(m.mean_de),
                json_num(m.max_de),
                m.bytes
            )
        })
        .collect();
    format!(
        "{{\"methods\":[{}],\"recommended\":{{\"rgb\":\"{}\",\"spectral\":\"{}\",\"why\":\"{}\"}}}}",
        rows.join(","),
        json_escape(&rec.rgb),
        json_escape(&rec.spectral),
        json_escape(&rec.why)
    )
}

fn plot(path: &str, methods: &[Method]) -> Fallible<()> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
        .map_err(|_| "could not load the embedded font")?;
    if let Some(dir) = std::path::Path::new(path).parent() {
        std::fs::create_dir_all(dir)?;
    }
    let root = BitMapBackend::new(path, (1400, 640)).into_drawing_area();
    root.fill(&WHITE)?;
    let (left, right) = root.split_horizontally(700);
    let families = [
        "direct",
        "spectral table",
        "error-controlled table",
        "colour table",
        "spectral bins (direct)",
    ];
    let floor = 1e-6;
    let panels: [(&str, &str, Metric); 2] = [
        (
            "max |ΔR| (smooth), |Δk_r| (rough, hollow) vs ns — ● teapot ▲ cylinder ✕ sphere",
            "max |ΔR|",
            |m: &Method| m.max_abs_err_r,
        ),
        (
            "max ΔE2000 vs ns per colour — ● teapot ▲ cylinder ✕ sphere",
            "max ΔE2000",
            |m: &Method| m.max_de,
        ),
    ];
    for (pi, (area, (title, ylabel, metric))) in [&left, &right].into_iter().zip(panels).enumerate()
    {
        let xs = |m: &Method| {
            if pi == 0 {
                Some(m.ns_per_eval)
            } else {
                m.ns_per_colour
            }
        };
        let pts: Vec<(f64, f64, &Method)> = methods
            .iter()
            .filter(|m| pi == 1 || m.unit == "R(cos,λ)" || m.unit == "k_r(cos,λ)")
            .filter_map(|m| Some((xs(m)?, metric(m)?.max(floor), m)))
            .collect();
        // Tables also have a batched time: a line runs from it to the one-call-at-a-time point.
        let batched = |m: &Method| {
            if pi == 0 || m.family == "colour table" {
                m.ns_batch
            } else {
                None
            }
        };
        let x_lo = pts
            .iter()
            .map(|p| batched(p.2).unwrap_or(p.0).min(p.0))
            .fold(f64::INFINITY, f64::min)
            / 2.0;
        let x_hi = pts.iter().map(|p| p.0).fold(0.0, f64::max) * 2.0;
        let y_hi = pts.iter().map(|p| p.1).fold(0.0, f64::max) * 3.0;
        let mut chart = ChartBuilder::on(area)
            .caption(title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d((x_lo..x_hi).log_scale(), (floor..y_hi).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("ns per evaluation (median, this run); a line leads to the batched lookup")
            .y_desc(format!("{ylabel} (floored at {floor:e})"))
            .max_light_lines(2)
            .x_label_formatter(&|v| format!("{v:.0}"))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .draw()?;
        for (fi, fam) in families.iter().enumerate() {
            let colour = Palette99::pick(fi).to_rgba();
            let series: Vec<(f64, f64, &str)> = pts
                .iter()
                .filter(|p| p.2.family == *fam)
                .map(|p| (p.0, p.1, p.2.stack.as_str()))
                .collect();
            if series.is_empty() {
                continue;
            }
            for p in pts.iter().filter(|p| p.2.family == *fam) {
                if let Some(xb) = batched(p.2) {
                    chart.draw_series(LineSeries::new(
                        [(xb, p.1), (p.0, p.1)],
                        colour.mix(0.5).stroke_width(1),
                    ))?;
                    chart.draw_series(std::iter::once(Circle::new(
                        (xb, p.1),
                        2,
                        colour.filled(),
                    )))?;
                }
            }
            chart
                .draw_series(series.iter().map(|&(x, y, stack)| {
                    // Filled: smooth; hollow: the rough substrate of Fig. 9(b).
                    let style = if stack.ends_with("-rough") {
                        colour.stroke_width(2)
                    } else {
                        colour.filled()
                    };
                    match stack.trim_end_matches("-rough") {
                        "teapot" => Circle::new((x, y), 5, style).into_dyn(),
                        "cylinder" => TriangleMarker::new((x, y), 6, style).into_dyn(),
                        _ if stack.ends_with("-rough") => {
                            Cross::new((x, y), 8, colour.stroke_width(1)).into_dyn()
                        }
                        _ => Cross::new((x, y), 5, colour.stroke_width(2)).into_dyn(),
                    }
                }))?
                .label(*fam)
                .legend(move |(x, y)| Circle::new((x, y), 5, colour.filled()));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
    }
    root.present()?;
    Ok(())
}
