//! Measures the colour error of point sampling and band-averaged sampling against a converged
//! 0.05 nm reference, and writes `docs/spectral-sampling.md` and
//! `docs/images/spectral-sampling.png`.
//!
//! Run with `cargo run --release --example spectral_sampling` (about a minute). Options:
//! `--out-md FILE`, `--out-png FILE`, `--help`.

use std::fmt::Write as _;
use std::time::Instant;

use multifilm::colour::{BandOptions, Illuminant, Lab, Observer, Sampling, StackColour};
use multifilm::{Layer, Material, Stack, library};
use plotters::prelude::*;

const BIN_COUNTS: [usize; 5] = [8, 16, 32, 81, 401];
const ANGLES_DEG: [f64; 3] = [0.0, 45.0, 75.0];
const ILLUMINANTS: [&str; 2] = ["D65", "F8"];
/// 0.05 nm bins over 360–830 nm, one midpoint sample each.
const REFERENCE_BINS: usize = 9400;

type Fallible<T> = Result<T, Box<dyn std::error::Error>>;

fn constant(n: f64, k: f64) -> Fallible<Material> {
    Ok(Material::constant(n, k)?)
}

/// The test cases: name and stack (Si, Au and Cu from the crate's library, other indices
/// constant; see the report).
fn cases() -> Fallible<Vec<(String, Stack)>> {
    let si = || -> Fallible<Material> { Ok(library::from_name("Si")?) };
    let mut out = Vec::new();
    for d in [100.0, 500.0, 1000.0, 5000.0, 20000.0] {
        let label = if d >= 1000.0 {
            format!("1.4 film {} µm on Si", d / 1000.0)
        } else {
            format!("1.4 film {d} nm on Si")
        };
        out.push((
            label,
            Stack::with_ambient_index(1.0, vec![Layer::new(constant(1.4, 0.0)?, d)], si()?)?,
        ));
    }
    let film = |n: f64, k: f64, d: f64| -> Fallible<Layer> { Ok(Layer::new(constant(n, k)?, d)) };
    out.push((
        "Teapot".into(),
        Stack::with_ambient_index(
            1.0,
            vec![
                film(1.4, 0.0, 1000.0)?,
                film(0.05, 3.3, 5.0)?,
                film(1.4, 0.0, 1000.0)?,
            ],
            constant(1.0, 6.9)?,
        )?,
    ));
    out.push((
        "Cylinder".into(),
        Stack::with_ambient_index(
            1.0,
            vec![
                film(2.0, 0.0, 1000.0)?,
                film(1.4, 0.0, 1000.0)?,
                film(2.0, 0.0, 1000.0)?,
                film(1.4, 0.0, 1000.0)?,
            ],
            si()?,
        )?,
    ));
    out.push((
        "Sphere".into(),
        Stack::with_ambient_index(
            1.0,
            vec![
                film(1.4, 0.0, 1000.0)?,
                Layer::new(library::from_name("Au")?, 5.0),
                film(1.4, 0.0, 1000.0)?,
            ],
            library::from_name("Cu")?,
        )?,
    ));
    Ok(out)
}

/// Time per colour (µs) of an evaluator, over the test angles, repeated to ≥ 20 ms.
fn time_per_colour_us(c: &StackColour) -> f64 {
    let cos: Vec<f64> = ANGLES_DEG.iter().map(|a| a.to_radians().cos()).collect();
    let mut runs = 0usize;
    let mut sink = 0.0;
    let start = Instant::now();
    while start.elapsed().as_secs_f64() < 0.02 {
        for &c0 in &cos {
            sink += c.reflectance_xyz(c0).y;
        }
        runs += cos.len();
    }
    std::hint::black_box(sink);
    start.elapsed().as_secs_f64() * 1e6 / runs as f64
}

struct Row {
    case: String,
    illuminant: String,
    angle_deg: f64,
    point: Vec<f64>,
    band: Vec<f64>,
    /// Bin means held constant over each bin (Sampling::BinMeans).
    means: Vec<f64>,
}

impl Row {
    fn method(&self, m: usize) -> &[f64] {
        match m {
            0 => &self.point,
            1 => &self.band,
            _ => &self.means,
        }
    }
}

/// Where the report and the plot go (`None` from [`parse_args`]: `--help` was printed).
struct Paths {
    md: String,
    png: String,
}

fn parse_args() -> Fallible<Option<Paths>> {
    let mut paths = Paths {
        md: concat!(env!("CARGO_MANIFEST_DIR"), "/docs/spectral-sampling.md").to_string(),
        png: concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/docs/images/spectral-sampling.png"
        )
        .to_string(),
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out-md" => paths.md = args.next().ok_or("--out-md needs a file")?,
            "--out-png" => paths.png = args.next().ok_or("--out-png needs a file")?,
            "--help" | "-h" => {
                println!(
                    "spectral_sampling: measures ΔE2000 of point and band-averaged sampling\n\
                     usage: cargo run --release --example spectral_sampling [--out-md FILE] [--out-png FILE]"
                );
                return Ok(None);
            }
            other => return Err(format!("unknown argument '{other}' (try --help)").into()),
        }
    }
    Ok(Some(paths))
}

/// Everything the report shows: ΔE₀₀ per case, times and costs.
struct Measured {
    rows: Vec<Row>,
    /// Sums of evaluation times (µs per colour) per (method, bins): point, band.
    eval_us: [[f64; BIN_COUNTS.len()]; 2],
    /// Sums of plan times (µs) per (method, bins).
    plan_us: [[f64; BIN_COUNTS.len()]; 2],
    /// Stack evaluations per colour per (case, method, bins).
    cost: Vec<[[usize; BIN_COUNTS.len()]; 2]>,
    /// Sum of the reference's evaluation times (µs per colour).
    ref_eval_us: f64,
    /// How many (stack, illuminant) pairs the sums run over.
    timed: usize,
}

impl Measured {
    /// Worst case per method and bin count.
    fn worst(&self, m: usize, bi: usize) -> f64 {
        self.rows
            .iter()
            .map(|r| r.method(m)[bi])
            .fold(0.0f64, f64::max)
    }

    fn median(&self, m: usize, bi: usize) -> f64 {
        let mut v: Vec<f64> = self.rows.iter().map(|r| r.method(m)[bi]).collect();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    }

    /// The smallest bin count from which on every case of method `m` is under ΔE₀₀ = 1.
    fn first_below(&self, m: usize) -> String {
        (0..BIN_COUNTS.len())
            .find(|&bi| (bi..BIN_COUNTS.len()).all(|j| self.worst(m, j) <= 1.0))
            .map_or("none of those tried".to_string(), |bi| {
                BIN_COUNTS[bi].to_string()
            })
    }

    /// A time sum as a mean over the timed (stack, illuminant) pairs.
    fn mean(&self, sum_us: f64) -> f64 {
        sum_us / self.timed as f64
    }
}

/// Measures every case under every illuminant.
fn measure(cases: &[(String, Stack)]) -> Fallible<Measured> {
    let mut m = Measured {
        rows: Vec::new(),
        eval_us: [[0.0; BIN_COUNTS.len()]; 2],
        plan_us: [[0.0; BIN_COUNTS.len()]; 2],
        cost: vec![[[0; BIN_COUNTS.len()]; 2]; cases.len()],
        ref_eval_us: 0.0,
        timed: 0,
    };
    for name in ILLUMINANTS {
        let illuminant = Illuminant::from_name(name)?;
        for (ci, (case, stack)) in cases.iter().enumerate() {
            measure_case(&mut m, ci, case, stack, name, illuminant)?;
        }
    }
    Ok(m)
}

/// One stack under one illuminant: the evaluators at every bin count (timed), then ΔE₀₀ of each
/// against the reference at every angle.
fn measure_case(
    m: &mut Measured,
    ci: usize,
    case: &str,
    stack: &Stack,
    name: &str,
    illuminant: Illuminant,
) -> Fallible<()> {
    let observer = Observer::Cie1931;
    let reference = StackColour::new(
        stack,
        illuminant,
        observer,
        Sampling::Bands(REFERENCE_BINS, BandOptions::fixed(1)),
    )?;
    let mut evaluators: Vec<[StackColour; 3]> = Vec::new();
    for (bi, &n) in BIN_COUNTS.iter().enumerate() {
        evaluators.push(timed_evaluators(m, ci, bi, n, stack, illuminant, observer)?);
    }
    m.ref_eval_us += time_per_colour_us(&reference);
    m.timed += 1;
    for &angle in &ANGLES_DEG {
        let c = angle.to_radians().cos();
        let lab = |e: &StackColour| -> Lab { e.lab(e.reflectance_xyz(c)) };
        let truth = lab(&reference);
        let measure = |e: &StackColour| truth.delta_e_2000(&lab(e));
        let method = |k: usize| evaluators.iter().map(|e| measure(&e[k])).collect();
        m.rows.push(Row {
            case: case.to_string(),
            illuminant: name.to_string(),
            angle_deg: angle,
            point: method(0),
            band: method(1),
            means: method(2),
        });
    }
    Ok(())
}

/// The point, band and bin-mean evaluators with `n` bins (bin count number `bi`); adds their plan
/// and evaluation times and costs to `m`.
fn timed_evaluators(
    m: &mut Measured,
    ci: usize,
    bi: usize,
    n: usize,
    stack: &Stack,
    illuminant: Illuminant,
    observer: Observer,
) -> Fallible<[StackColour; 3]> {
    let t0 = Instant::now();
    let point = StackColour::new(stack, illuminant, observer, Sampling::Points(n))?;
    let t1 = Instant::now();
    let band = StackColour::new(
        stack,
        illuminant,
        observer,
        Sampling::Bands(n, BandOptions::default()),
    )?;
    let t2 = Instant::now();
    let means = StackColour::new(
        stack,
        illuminant,
        observer,
        Sampling::BinMeans(n, BandOptions::default()),
    )?;
    m.plan_us[0][bi] += (t1 - t0).as_secs_f64() * 1e6;
    m.plan_us[1][bi] += (t2 - t1).as_secs_f64() * 1e6;
    m.eval_us[0][bi] += time_per_colour_us(&point);
    m.eval_us[1][bi] += time_per_colour_us(&band);
    m.cost[ci][0][bi] = point.cost();
    m.cost[ci][1][bi] = band.cost();
    Ok([point, band, means])
}

fn main() -> Fallible<()> {
    let Some(paths) = parse_args()? else {
        return Ok(());
    };
    let cases = cases()?;
    let m = measure(&cases)?;
    let mut md = String::new();
    write_doc_head(&mut md);
    write_summary(&mut md, &cases, &m)?;
    write_costs(&mut md, &cases, &m)?;
    write_incoherent_section(&mut md)?;
    write_every_case(&mut md, &m)?;
    write_file(&paths.md, &md)?;
    plot(&paths.png, &cases, &m.rows)?;
    println!("wrote {} and {}", paths.md, paths.png);
    for (bi, n) in BIN_COUNTS.iter().enumerate() {
        println!(
            "{n:>4} bins: point max ΔE00 {:8.3}   band max ΔE00 {:8.3}   bin-means max ΔE00 {:8.3}",
            m.worst(0, bi),
            m.worst(1, bi),
            m.worst(2, bi)
        );
    }
    Ok(())
}

/// The summary table, the reference's time and the result.
fn write_summary(md: &mut String, cases: &[(String, Stack)], m: &Measured) -> Fallible<()> {
    writeln!(md, "## Summary\n")?;
    writeln!(
        md,
        "ΔE₀₀ against the 0.05 nm reference, over all {} cases ({} stacks × {} angles × {} illuminants). \
         Times are per colour (one stack at one angle), averaged over the cases, on the machine that \
         ran the example (release build; the machine is shared, and times vary by up to 3× between \
         runs); the plan time is paid once per stack and illuminant.\n",
        m.rows.len(),
        cases.len(),
        ANGLES_DEG.len(),
        ILLUMINANTS.len()
    )?;
    writeln!(
        md,
        "| bins | point: max ΔE₀₀ | point: median | point: µs/colour | band: max ΔE₀₀ | band: median | band: µs/colour | band: plan µs | band: evaluations (min–max over stacks) | bin means only: max ΔE₀₀ |"
    )?;
    writeln!(md, "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")?;
    for (bi, &n) in BIN_COUNTS.iter().enumerate() {
        let (cmin, cmax) = m
            .cost
            .iter()
            .map(|c| c[1][bi])
            .fold((usize::MAX, 0), |(a, b), c| (a.min(c), b.max(c)));
        writeln!(
            md,
            "| {n} | {:.3} | {:.3} | {:.1} | {:.3} | {:.3} | {:.1} | {:.0} | {cmin}–{cmax} | {:.3} |",
            m.worst(0, bi),
            m.median(0, bi),
            m.mean(m.eval_us[0][bi]),
            m.worst(1, bi),
            m.median(1, bi),
            m.mean(m.eval_us[1][bi]),
            m.mean(m.plan_us[1][bi]),
            m.worst(2, bi),
        )?;
    }
    writeln!(
        md,
        "\nThe reference ({REFERENCE_BINS} evaluations) takes {:.0} µs per colour.\n",
        m.mean(m.ref_eval_us)
    )?;
    let band32 = m.worst(1, 2);
    writeln!(
        md,
        "**Result:** with 32 bins the band-averaged method's worst ΔE₀₀ over all cases is {band32:.3} \
         ({}); point sampling's is {:.3}.\n",
        if band32 <= 1.0 {
            "≤ 1, as required"
        } else {
            "ABOVE the target of 1"
        },
        m.worst(0, 2)
    )?;
    writeln!(
        md,
        "Smallest number of bins with every case under ΔE₀₀ = 1: point sampling {}, band-averaged {}. \
         The band-averaged cost follows the stack rather than N: the number of evaluations grows \
         with the optical thickness (table below), so thin films stay cheap and thick films get \
         what they need.\n",
        m.first_below(0),
        m.first_below(1)
    )?;
    writeln!(
        md,
        "![ΔE2000 against the number of bins](images/spectral-sampling.png)\n"
    )?;
    Ok(())
}

/// Stack evaluations per colour of the band-averaged method, per stack and bin count.
fn write_costs(md: &mut String, cases: &[(String, Stack)], m: &Measured) -> Fallible<()> {
    writeln!(md, "## Sub-samples per stack\n")?;
    writeln!(
        md,
        "Stack evaluations per colour for the band-averaged method (point sampling costs exactly the number of bins).\n"
    )?;
    write!(md, "| stack |")?;
    for n in BIN_COUNTS {
        write!(md, " {n} bins |")?;
    }
    writeln!(md)?;
    writeln!(md, "|---|{}", "---:|".repeat(BIN_COUNTS.len()))?;
    for (ci, (case, _)) in cases.iter().enumerate() {
        write!(md, "| {case} |")?;
        for c in &m.cost[ci][1] {
            write!(md, " {c} |")?;
        }
        writeln!(md)?;
    }
    writeln!(md)?;
    Ok(())
}

/// ΔE₀₀ of every case, and how to reproduce the file.
fn write_every_case(md: &mut String, m: &Measured) -> Fallible<()> {
    writeln!(md, "\n## Every case\n")?;
    writeln!(
        md,
        "ΔE₀₀ against the reference; P = point sampling, B = band-averaged, columns by number of bins.\n"
    )?;
    write!(md, "| stack | light | angle |")?;
    for n in BIN_COUNTS {
        write!(md, " P {n} |")?;
    }
    for n in BIN_COUNTS {
        write!(md, " B {n} |")?;
    }
    writeln!(md)?;
    writeln!(md, "|---|---|---:|{}", "---:|".repeat(2 * BIN_COUNTS.len()))?;
    for r in &m.rows {
        write!(md, "| {} | {} | {}° |", r.case, r.illuminant, r.angle_deg)?;
        for v in r.point.iter().chain(&r.band) {
            write!(md, " {v:.3} |")?;
        }
        writeln!(md)?;
    }
    writeln!(
        md,
        "\nReproduce with `cargo run --release --example spectral_sampling` (writes this file and the plot)."
    )?;
    Ok(())
}

/// Writes `text` to `path`, creating its directory.
fn write_file(path: &str, text: &str) -> Fallible<()> {
    if let Some(dir) = std::path::Path::new(path).parent() {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(path, text).map_err(|e| format!("{path}: {e}"))?;
    Ok(())
}

/// The incoherent limit of a lossless film n₁ between n₀ and n₂ at normal incidence.
fn incoherent_r(n0: f64, n1: f64, n2: f64) -> f64 {
    let r1 = ((n0 - n1) / (n0 + n1)).powi(2);
    let r2 = ((n1 - n2) / (n1 + n2)).powi(2);
    r1 + (1.0 - r1).powi(2) * r2 / (1.0 - r1 * r2)
}

/// Bin means of very thick films against the incoherent limit.
fn write_incoherent_section(md: &mut String) -> Fallible<()> {
    use multifilm::colour::{BandPlan, Bins};
    let limit = incoherent_r(1.0, 1.4, 1.5);
    writeln!(md, "## The incoherent limit\n")?;
    writeln!(
        md,
        "A lossless film of n = 1.4 on glass (n = 1.5) at normal incidence, 32 bins over 360–830 nm: \
         the largest distance of a bin value from the incoherent reflectance \
         R₁ + (1 − R₁)²R₂/(1 − R₁R₂) = {limit:.5}, where the coherent R swings between \
         {:.3} (quarter-wave) and {:.3} (half-wave).\n",
        ((1.5f64 - 1.96) / (1.5 + 1.96)).powi(2),
        ((1.0f64 - 1.5) / 2.5).powi(2)
    )?;
    writeln!(
        md,
        "| thickness | band: max \\|R̄ − R_inc\\| | band: sub-samples per bin | point (bin centres): max \\|R − R_inc\\| |"
    )?;
    writeln!(md, "|---:|---:|---:|---:|")?;
    for d in [20_000.0, 200_000.0, 1_000_000.0] {
        let stack = Stack::with_ambient_index(
            1.0,
            vec![Layer::new(constant(1.4, 0.0)?, d)],
            constant(1.5, 0.0)?,
        )?;
        let bins = Bins::visible(32)?;
        let plan = BandPlan::new(&stack, bins.clone(), BandOptions::default())?;
        let band = plan
            .evaluate(1.0)
            .iter()
            .map(|m| (m.r() - limit).abs())
            .fold(0.0, f64::max);
        let (lo, hi) = (0..plan.len())
            .map(|b| plan.subsample_count(b))
            .fold((usize::MAX, 0), |(a, b), m| (a.min(m), b.max(m)));
        let point = bins
            .centres_nm()
            .iter()
            .map(|&w| Ok((stack.sample(w)?.evaluate(1.0).r() - limit).abs()))
            .collect::<Fallible<Vec<f64>>>()?
            .into_iter()
            .fold(0.0, f64::max);
        writeln!(
            md,
            "| {} µm | {band:.1e} | {lo}–{hi} | {point:.1e} |",
            d / 1000.0
        )?;
    }
    writeln!(
        md,
        "\nAt 1 mm every bin needs more than the cap of 256 sub-samples; the capped count is chosen so \
         that the phase step is far from a multiple of 2π (step 3 of the method), and the bin mean \
         still lands near the incoherent value. Point samples land anywhere in the swing.\n"
    )?;
    Ok(())
}

fn plot(path: &str, cases: &[(String, Stack)], rows: &[Row]) -> Fallible<()> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
        .map_err(|_| "could not load the embedded font")?;
    if let Some(dir) = std::path::Path::new(path).parent() {
        std::fs::create_dir_all(dir)?;
    }
    let root = BitMapBackend::new(path, (1100, 720)).into_drawing_area();
    root.fill(&WHITE)?;
    let (lo, hi) = (1e-5f64, 100.0f64);
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Worst ΔE2000 over angles 0°, 45°, 75° and D65/F8 — solid: band-averaged, dashed: point samples",
            ("sans-serif", 20),
        )
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d((6f64..500f64).log_scale(), (lo..hi).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("number of wavelength bins over 360–830 nm")
        .y_desc("ΔE2000 against the 0.05 nm reference")
        .x_labels(8)
        .max_light_lines(2)
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .draw()?;
    // ΔE = 1 line.
    chart
        .draw_series(LineSeries::new(
            [(6.0, 1.0), (500.0, 1.0)],
            BLACK.stroke_width(1),
        ))?
        .label("ΔE2000 = 1")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK.stroke_width(1)));
    for (ci, (case, _)) in cases.iter().enumerate() {
        draw_case(&mut chart, ci, case, rows, (lo, hi))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()?;
    root.present()?;
    Ok(())
}

/// The plot's chart: log bins against log ΔE₀₀.
type Chart<'a, 'b> = ChartContext<'a, BitMapBackend<'b>, Cartesian2d<LogCoord<f64>, LogCoord<f64>>>;

/// One stack's worst ΔE₀₀ per bin count: solid with dots for band-averaged, dashed with crosses
/// for point samples; values clamped to the plot's range `lo..hi`.
fn draw_case(
    chart: &mut Chart<'_, '_>,
    ci: usize,
    case: &str,
    rows: &[Row],
    (lo, hi): (f64, f64),
) -> Fallible<()> {
    let colour = Palette99::pick(ci).to_rgba();
    let series = |method: usize| -> Vec<(f64, f64)> {
        BIN_COUNTS
            .iter()
            .enumerate()
            .map(|(bi, &n)| {
                let w = rows
                    .iter()
                    .filter(|r| r.case == case)
                    .map(|r| r.method(method)[bi])
                    .fold(0.0f64, f64::max);
                (n as f64, w.clamp(lo, hi))
            })
            .collect()
    };
    chart
        .draw_series(LineSeries::new(series(1), colour.stroke_width(3)))?
        .label(case)
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(3)));
    chart.draw_series(
        series(1)
            .into_iter()
            .map(|p| Circle::new(p, 4, colour.filled())),
    )?;
    chart.draw_series(DashedLineSeries::new(
        series(0),
        8,
        5,
        colour.stroke_width(2),
    ))?;
    chart.draw_series(
        series(0)
            .into_iter()
            .map(|p| Cross::new(p, 4, colour.stroke_width(2))),
    )?;
    Ok(())
}

fn write_doc_head(md: &mut String) {
    md.push_str(
        r#"# Spectral sampling of thick films: band averages against point samples

*This file is written by `examples/spectral_sampling.rs`; edit the example, not the file.*

## The problem

The reflectance of a film oscillates in wavelength. In the paper's recurrence (Hirayama et al.,
Eurographics 2000, Eqs. 3–4) layer j enters through e^{2iβ_j} with β_j = 2π q_j d_j / λ, so the
reflected field holds terms whose phase is a sum of 2β_j over some of the layers. The fastest one,
through every layer, has the phase Φ(λ) = 2π·OPD/λ with the optical path difference

  OPD = Σⱼ 2 Re(q_j) d_j,  q_j = ñ_j cos θ_j,

and its local period in wavelength is |dΦ/dλ|⁻¹·2π = λ²/OPD. (Multiple reflections add harmonics
at 2·OPD, 3·OPD, … whose strength falls with the product of the interface reflectances.) For
n = 1.4 and d = 20 µm at normal incidence OPD = 56 µm and the period is 2.3 nm at 360 nm and 5.4 nm
at 550 nm. Point samples further apart than half a period alias: the sampled curve is a slow
pattern that does not exist, and the colour computed from it is wrong and changes erratically with
thickness and angle.

What the eye sees of such a film is the average of R over many periods — the *incoherent limit*:
with a colour-matching function tens of nanometres wide, the oscillations cancel and only their
mean survives. So the quantity to compute is not R at a few wavelengths but the mean of R over
each wavelength bin.

## The method (`multifilm::colour::BandPlan`)

1. The range (360–830 nm, or the user's) is cut into N bins.
2. For each bin [a, b] the stack is sampled at both edges (`Stack::sample`, so dispersive indices
   are used as they are there) and the number of periods it sweeps is estimated as
   P = max(|OPD(a)/a − OPD(b)/b|, (b − a)·max(OPD(a)/a², OPD(b)/b²)), with OPD at normal
   incidence. Normal incidence gives the largest OPD at any angle (Re √(ñ² − s²) falls as s
   grows), so one plan serves every angle (`BandPlan::for_angle` plans for a single angle
   instead, with about Re q/n as many sub-samples: 0.72 for n = 1.4 at 75°). Layers below a cumulative double-pass attenuation of
   e⁻¹² are left out: nothing below an opaque layer can oscillate in the reflection.
3. The bin gets M = clamp(⌈8·P⌉, 2, 256) sub-samples at the midpoints of M equal sub-intervals,
   and the stack is sampled at every one of them at plan time (`Stack::plan`).
   When M would exceed the cap, M is chosen in [128, 256] so that the phase step between
   sub-samples is far from a multiple of 2π (its fractional part closest to the golden ratio);
   the oscillating part of the sum then stays small instead of aliasing (none of the ΔE cases
   below reach the cap; the 1 mm film of the incoherent-limit section does).
4. At evaluation each sub-sample is one call of `SampledStack::evaluate(cos θ)`; nothing
   allocates. `BandPlan::evaluate_into` returns the mean of R_s, R_p, T_s, T_p over each bin.
5. The colour (`Sampling::Bands` in `StackColour`) is a dot product of the sub-sample values with
   weights precomputed for the sub-sample layout: R is reconstructed linearly between sub-samples
   and integrated exactly against the CIE products S·x̄, S·ȳ, S·z̄ (interpolated linearly between
   their 1 nm nodes), Wᵢ = k ∫ hᵢ(λ) S(λ)(x̄, ȳ, z̄)(λ) dλ with hᵢ the hat function of sub-sample i
   and k = 1/∫S ȳ (`SpectralWeights::for_samples_integrated`).

Why not simply weight the bin means? The last column of the summary ("bin means only",
`Sampling::BinMeans`) holds each bin mean constant over its bin and multiplies it by the integral
of S·x̄ etc. over the bin (`SpectralWeights::for_bins`) — what a renderer that stores N-bin
spectra would do. It fails where R still varies inside a bin *and* the illuminant does too: F8's
mercury lines (405, 436, 546, 578 nm) sit at particular places inside their bins, and the mean of
R over the bin is not R at the line. With smooth D65 the bin-mean colour is fine; with F8 it is
off by several ΔE₀₀ even at 32–81 bins (measured below). The sub-sample weights keep that
information at no extra evaluation cost.

The cost is the number of sub-samples, Σ_b M_b stack evaluations per colour: 2 per bin for a thin
film and ≈ 8 per period for a thick one — about 8·OPD·(1/360 nm − 1/830 nm) in total once the bins
are narrower than that, independent of N. The plan (sampling the stack at every sub-sample, and
the weights) is paid once per stack and illuminant and serves every angle. As the film thickens,
the result tends by itself to the incoherent limit, because the sub-samples resolve the
oscillation and average it out.

Point sampling, for comparison, evaluates R at the N bin centres and reconstructs it linearly
between them, integrated with the same exact weights: exactly N evaluations.

## How it was measured

- Reference: 9400 bins of 0.05 nm, R at each bin centre (46 samples per period even at 360 nm for
  the 20 µm film), integrated with the same exact weights.
- Colours: CIE 1931 observer, unpolarized reflectance, CIELAB relative to the illuminant's white,
  ΔE₀₀ (CIEDE2000) between the method and the reference.
- Stacks: films of n = 1.4 with thickness 100 nm, 500 nm, 1 µm, 5 µm and 20 µm on Si; the
  paper's Table 1 stacks — Teapot: air | 1.4, 1000 nm | 0.05 + 3.3i, 5 nm | 1.4, 1000 nm |
  1.0 + 6.9i (the paper's constant indices); Cylinder: air | 2.0 | 1.4 | 2.0 | 1.4 (each
  1000 nm) | Si; Sphere: air | 1.4, 1000 nm | Au, 5 nm | 1.4, 1000 nm | Cu. Si, Au and Cu are the
  crate's library materials (`library::from_name`: Si = Green 2008, Au and Cu = McPeak et al.
  2015, tabulated n, k interpolated linearly), so the plan samples dispersive indices at every
  sub-sample.
- Angles 0°, 45°, 75°; illuminants D65 and F8.

"#,
    );
}
