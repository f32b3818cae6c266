//! `plot`: PNG plots of a stack's reflectance against angle and wavelength, and a strip of its
//! reflected colour against angle.
//!
//! ```text
//! cargo run --release --example plot                      # the built-in Teapot stack
//! cargo run --release --features serde --example plot -- examples/stacks/teapot-constant.json
//! ```
//! Run with `--help` for everything.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use multifilm::colour::{
    Adaptation, BandOptions, Clamping, Illuminant, Observer, Sampling, StackColour,
};
use multifilm::{Stack, cos_from_degrees};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

// A test crate that includes both eval.rs and plot.rs (tests/colour.rs) loads this file twice.
#[allow(clippy::duplicate_mod)]
#[path = "common/cli_args.rs"]
mod cli_args;
use cli_args::{option_value, parse_wavelengths_nm, set_stack_file};

const HELP: &str = "\
plot — PNG plots of a multilayer stack (multifilm)

USAGE:
  plot [STACK.json] [--out DIR] [--illuminant NAME] [--adapt] [--wavelengths LIST] [--name NAME]
  plot --help

Without STACK.json the built-in Teapot stack of Hirayama et al. (2000), Table 1, is plotted
(constant indices: air | 1.4, 1000 nm | 0.05+3.3i, 5 nm | 1.4, 1000 nm | 1.0+6.9i).
Reading a stack file needs the `serde` feature (cargo run --features serde --example plot -- FILE).

Writes three PNGs to DIR (default target/plots), named after the stack:
  NAME-angle.png       R_s, R_p and R against the angle of incidence 0-90 deg, at each wavelength
  NAME-wavelength.png  R against wavelength 360-830 nm at 0, 30 and 60 deg
  NAME-colour.png      sRGB colour of the reflection against angle under the illuminant

OPTIONS:
  --out DIR           output directory (created if needed). Default target/plots.
  --illuminant NAME   D65, A, F1..F12, FL3.1..FL3.15 (case-insensitive). Default D65.
  --adapt             Bradford-adapt the illuminant's white to D65 before sRGB.
  --wavelengths LIST  wavelengths in nm for NAME-angle.png (at most 8): a comma list or
                      START:STOP:STEP (inclusive). Default 450,550,650.
  --name NAME         file name prefix. Default: the stack file's stem, or 'teapot'.
";

struct Options {
    stack: Option<PathBuf>,
    out: PathBuf,
    illuminant: String,
    adapt: bool,
    wavelengths_nm: Vec<f64>,
    name: Option<String>,
}

fn parse_args(args: &[String]) -> Result<Option<Options>, String> {
    let mut o = Options {
        stack: None,
        out: PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/target/plots")),
        illuminant: "D65".into(),
        adapt: false,
        wavelengths_nm: vec![450.0, 550.0, 650.0],
        name: None,
    };
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        let mut value = |name: &str| option_value(&mut it, name);
        match arg.as_str() {
            "-h" | "--help" => return Ok(None),
            "--out" => o.out = PathBuf::from(value("--out")?),
            "--illuminant" => o.illuminant = value("--illuminant")?,
            "--adapt" => o.adapt = true,
            "--name" => o.name = Some(value("--name")?),
            "--wavelengths" => {
                o.wavelengths_nm = parse_wavelengths_nm(&value("--wavelengths")?, "--wavelengths")?;
                if o.wavelengths_nm.len() > 8 {
                    return Err("--wavelengths: at most 8 wavelengths".into());
                }
            }
            s if s.starts_with('-') => return Err(format!("unknown option '{s}'")),
            s => set_stack_file(&mut o.stack, s)?,
        }
    }
    Ok(Some(o))
}

#[cfg(feature = "serde")]
fn load(path: &Path) -> Result<Stack, String> {
    multifilm::json::load_stack(path).map_err(|e| e.to_string())
}

#[cfg(not(feature = "serde"))]
fn load(path: &Path) -> Result<Stack, String> {
    Err(format!(
        "reading '{}' needs the serde feature: cargo run --features serde --example plot -- {}",
        path.display(),
        path.display()
    ))
}

#[allow(dead_code)] // the tests include this file as a module and call `run` directly
fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("plot: {message}");
            eprintln!("Run `plot --help` for usage.");
            ExitCode::from(2)
        }
    }
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// Runs the command line `args` (without the program name); an error is the message to print.
pub fn run(args: &[String]) -> Result<(), String> {
    let Some(o) = parse_args(args)? else {
        print!("{HELP}");
        return Ok(());
    };
    let (stack, default_name) = match &o.stack {
        Some(p) => (
            load(p)?,
            p.file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "stack".into()),
        ),
        None => (
            multifilm::paper::teapot_constant().map_err(|e| e.to_string())?,
            "teapot".to_string(),
        ),
    };
    let name = o.name.clone().unwrap_or(default_name);
    let illuminant = Illuminant::from_name(&o.illuminant).map_err(|e| e.to_string())?;
    std::fs::create_dir_all(&o.out)
        .map_err(|e| format!("cannot create '{}': {e}", o.out.display()))?;
    plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
        .map_err(|_| "the embedded font could not be loaded".to_string())?;

    let angle_png = o.out.join(format!("{name}-angle.png"));
    let wavelength_png = o.out.join(format!("{name}-wavelength.png"));
    let colour_png = o.out.join(format!("{name}-colour.png"));
    let plot_err = |p: &Path| {
        let p = p.display().to_string();
        move |e: Box<dyn std::error::Error>| format!("{p}: {e}")
    };
    plot_angle(&stack, &o.wavelengths_nm, &angle_png, &name).map_err(plot_err(&angle_png))?;
    plot_wavelength(&stack, &wavelength_png, &name).map_err(plot_err(&wavelength_png))?;
    plot_colour(&stack, illuminant, o.adapt, &colour_png, &name).map_err(plot_err(&colour_png))?;
    for p in [&angle_png, &wavelength_png, &colour_png] {
        println!("wrote {}", p.display());
    }
    Ok(())
}

type Plot = Result<(), Box<dyn std::error::Error>>;

type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A 1000 × 650 line plot written to `path`, titled `caption`, each axis given as (range,
/// description) — the y range from [`y_floor`] of the `lowest` value to 1 — with the mesh and
/// labels the reflectance plots share, the series `draw` puts on it and their legend at `legend`.
fn line_plot(
    path: &Path,
    caption: &str,
    (x_range, x_desc): (std::ops::Range<f64>, &str),
    (lowest, y_desc): (f64, &str),
    legend: SeriesLabelPosition,
    draw: impl FnOnce(&mut Chart<'_, '_>) -> Plot,
) -> Plot {
    let root: Area = BitMapBackend::new(path, (1000, 650)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 22))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(65)
        .build_cartesian_2d(x_range, y_floor(lowest)..1.0)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&|v| format!("{v:.0}"))
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .max_light_lines(1)
        .draw()?;
    draw(&mut chart)?;
    chart
        .configure_series_labels()
        .position(legend)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .draw()?;
    root.present()?;
    Ok(())
}

fn palette(i: usize) -> RGBColor {
    [
        RGBColor(31, 90, 200),
        RGBColor(30, 150, 60),
        RGBColor(210, 60, 40),
        RGBColor(140, 60, 170),
        RGBColor(230, 140, 0),
        RGBColor(0, 150, 160),
        RGBColor(120, 120, 120),
        RGBColor(0, 0, 0),
    ][i % 8]
}

fn plot_angle(stack: &Stack, wavelengths_nm: &[f64], path: &Path, name: &str) -> Plot {
    let plan = stack.plan(wavelengths_nm)?;
    let angles: Vec<f64> = (0..=360).map(|i| i as f64 * 0.25).collect();
    let mut lowest = 1.0f64;
    let curves: Vec<Vec<multifilm::Response>> = plan
        .samples()
        .iter()
        .map(|sample| {
            angles
                .iter()
                .map(|&a| {
                    let r = sample.evaluate(cos_from_degrees(a));
                    lowest = lowest.min(r.reflectance.s).min(r.reflectance.p);
                    r
                })
                .collect()
        })
        .collect();
    let caption = format!("{name}: reflectance against angle (solid R, dashed R_s, dotted R_p)");
    let x_axis = (0.0..90.0, "angle of incidence θ₀ (degrees)");
    let y_axis = (lowest, "reflectance");
    let legend = SeriesLabelPosition::UpperLeft;
    line_plot(path, &caption, x_axis, y_axis, legend, |chart| {
        for (i, (sample, responses)) in plan.samples().iter().zip(&curves).enumerate() {
            let colour = palette(i);
            let series = |f: &dyn Fn(&multifilm::Response) -> f64| -> Vec<(f64, f64)> {
                angles
                    .iter()
                    .zip(responses)
                    .map(|(&a, r)| (a, f(r)))
                    .collect()
            };
            chart
                .draw_series(LineSeries::new(series(&|r| r.r()), colour.stroke_width(3)))?
                .label(format!("{} nm", sample.wavelength_nm()))
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 24, y)], colour.stroke_width(3))
                });
            chart.draw_series(DashedLineSeries::new(
                series(&|r| r.reflectance.s),
                10,
                6,
                colour.stroke_width(2),
            ))?;
            chart.draw_series(DashedLineSeries::new(
                series(&|r| r.reflectance.p),
                2,
                5,
                colour.stroke_width(2),
            ))?;
        }
        Ok(())
    })
}

fn plot_wavelength(stack: &Stack, path: &Path, name: &str) -> Plot {
    let wavelengths: Vec<f64> = (0..=1880).map(|i| 360.0 + 0.25 * i as f64).collect();
    let plan = stack.plan(&wavelengths)?;
    let angles = [0.0, 30.0, 60.0];
    let curves: Vec<Vec<(f64, f64)>> = angles
        .iter()
        .map(|&angle| {
            let c = cos_from_degrees(angle);
            plan.samples()
                .iter()
                .map(|s| (s.wavelength_nm(), s.evaluate(c).r()))
                .collect()
        })
        .collect();
    let lowest = curves.iter().flatten().map(|p| p.1).fold(1.0, f64::min);
    let caption = format!("{name}: unpolarized reflectance against wavelength");
    let x_axis = (360.0..830.0, "vacuum wavelength λ (nm)");
    let y_axis = (lowest, "reflectance R = (R_s + R_p)/2");
    let legend = SeriesLabelPosition::UpperRight;
    line_plot(path, &caption, x_axis, y_axis, legend, |chart| {
        for (i, (angle, points)) in angles.into_iter().zip(curves).enumerate() {
            let colour = palette(i);
            chart
                .draw_series(LineSeries::new(points, colour.stroke_width(2)))?
                .label(format!("θ₀ = {angle}°"))
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 24, y)], colour.stroke_width(3))
                });
        }
        Ok(())
    })
}

fn plot_colour(
    stack: &Stack,
    illuminant: Illuminant,
    adapt: bool,
    path: &Path,
    name: &str,
) -> Plot {
    let adaptation = if adapt {
        Adaptation::BradfordToD65
    } else {
        Adaptation::None
    };
    let colour = StackColour::new(
        stack,
        illuminant,
        Observer::Cie1931,
        Sampling::Bands(81, BandOptions::default()),
    )?
    .with_adaptation(adaptation);
    let steps = 900usize;
    let root: Area = BitMapBackend::new(path, (1000, 340)).into_drawing_area();
    root.fill(&WHITE)?;
    let title = format!(
        "{name}: sRGB colour of the reflection under {}{} (CIE 1931, 81 band-averaged bins)",
        illuminant.name(),
        if adapt {
            ", Bradford-adapted to D65"
        } else {
            ""
        }
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 19))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(205)
        .build_cartesian_2d(0f64..90f64, 0f64..3f64)?;
    chart
        .configure_mesh()
        .disable_y_mesh()
        .disable_x_mesh()
        .y_labels(0)
        .x_label_formatter(&|v| format!("{v:.0}"))
        .x_desc("angle of incidence θ₀ (degrees)")
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .draw()?;
    let width = 90.0 / steps as f64;
    let mut cells = Vec::with_capacity(3 * steps);
    for i in 0..steps {
        let a0 = i as f64 * width;
        let rgb = colour.linear_srgb(colour.reflectance_xyz(cos_from_degrees(a0 + 0.5 * width)));
        let [r, g, b] = rgb.encode(Clamping::Clip).to_u8();
        cells.push(Rectangle::new(
            [(a0, 2.0), (a0 + width, 2.95)],
            RGBColor(r, g, b).filled(),
        ));
        // The same chromaticity at full brightness (brightest channel = 1) shows the hue.
        let peak = rgb.r.max(rgb.g).max(rgb.b);
        if peak > 0.0 {
            let scaled = multifilm::colour::LinearSrgb {
                r: rgb.r / peak,
                g: rgb.g / peak,
                b: rgb.b / peak,
            };
            let [r, g, b] = scaled.encode(Clamping::Clip).to_u8();
            cells.push(Rectangle::new(
                [(a0, 1.0), (a0 + width, 1.95)],
                RGBColor(r, g, b).filled(),
            ));
        }
        if !rgb.gamut_excess().is_within(1e-3) {
            cells.push(Rectangle::new(
                [(a0, 0.3), (a0 + width, 0.7)],
                RGBColor(200, 40, 40).filled(),
            ));
        }
    }
    chart.draw_series(cells)?;
    let style = ("sans-serif", 16).into_font().color(&BLACK);
    for (y, text) in [
        (2.6, "colour (sRGB)"),
        (1.6, "hue: brightest channel = 1"),
        (0.6, "out of gamut (clipped)"),
    ] {
        let (px, py) = chart.backend_coord(&(0.0, y));
        root.draw_text(text, &style, (px - 198, py - 8))?;
    }
    root.present()?;
    Ok(())
}

/// A lower y limit: 0 unless every value is above 0.3, then the tenth below the lowest value.
fn y_floor(lowest: f64) -> f64 {
    if lowest > 0.3 {
        ((lowest - 0.05) * 10.0).floor() / 10.0
    } else {
        0.0
    }
}
