//! White-furnace table of the rough-substrate model (issue 5): the directional albedo
//! A(θ_l) = k_r(θ_l) + ∫ k_d cos θ_i dω_i for bare Al, bare n = 1.5, a perfect reflector and the
//! Teapot stack, σ₀ = 25 and 50 nm, τ = 300 nm, λ = 550 nm, no uniform diffuse term; and the
//! measured reciprocity error of each diffuse form. Prints Markdown (pasted into docs/rough.md).
//!
//! It also draws k_d against the view angle in the plane of incidence (Teapot and bare Al,
//! σ₀ = 50 nm, θ_l = 30°) into `docs/images/rough-kd-view-angle.png` (font: DejaVu Sans, embedded
//! by the `dejavu` dev-dependency).
//!
//! Run with `cargo run --release --example white_furnace`.

use multifilm::rough::albedo::hemisphere_cosine_integral;
use multifilm::rough::{DiffuseForm, HeTorrance, RoughSample};
use multifilm::{Complex64, Material, Roughness, Stack};

const WAVELENGTH_NM: f64 = 550.0;
const TAU_NM: f64 = 300.0;
/// Gauss–Legendre points per panel of the value; the error estimate is |A(POINTS) − A(POINTS/2)|.
const POINTS: usize = 32;

fn mat(n: f64, k: f64) -> Material {
    Material::constant(n, k).expect("valid constant index")
}

/// The paper's Teapot stack (Table 1) with the rounded constant indices.
fn teapot() -> Stack {
    multifilm::paper::teapot_constant().expect("valid stack")
}

fn bare(n: f64, k: f64) -> Stack {
    Stack::with_ambient_index(1.0, vec![], mat(n, k)).expect("valid stack")
}

fn rough_sample(stack: Stack, sigma0: f64) -> RoughSample {
    let st = stack
        .with_roughness(Roughness::new(sigma0, TAU_NM).expect("valid roughness"))
        .expect("transparent medium above the substrate");
    RoughSample::from_stack(&st, WAVELENGTH_NM).expect("valid sample")
}

/// (A with POINTS, |A(POINTS) − A(POINTS/2)|) for an integrand over (cos θ_i, cos φ).
fn albedo(kr: f64, f: impl Fn(f64, f64) -> f64) -> (f64, f64) {
    let fine = hemisphere_cosine_integral(&f, POINTS);
    let coarse = hemisphere_cosine_integral(&f, POINTS / 2);
    (kr + fine, (fine - coarse).abs())
}

/// k_d against signed view angle in the plane of incidence: negative angles are on the light's
/// side (φ = 0), positive ones on the mirror side (φ = 180°).
fn plot(path: &str) -> Result<(), Box<dyn std::error::Error>> {
    use plotters::prelude::*;
    plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
        .map_err(|_| "the embedded font could not be loaded".to_string())?;

    let sigma0 = 50.0;
    let light_deg = 30.0f64;
    let teapot = rough_sample(teapot(), sigma0);
    let al = rough_sample(bare(1.0, 6.9), sigma0);
    let cl = light_deg.to_radians().cos();
    let views: Vec<f64> = (-890..=890).map(|i| i as f64 * 0.1).collect();
    let curve = |s: &RoughSample, form: DiffuseForm| -> Vec<(f64, f64)> {
        views
            .iter()
            .map(|&v| {
                let cp = if v < 0.0 { 1.0 } else { -1.0 };
                (v, s.kd(cl, v.abs().to_radians().cos(), cp, form))
            })
            .collect()
    };
    let series = [
        (
            "Teapot, Reciprocal (default)",
            &teapot,
            DiffuseForm::Reciprocal,
            (200, 30, 30),
        ),
        (
            "Teapot, EnergyConsistent",
            &teapot,
            DiffuseForm::EnergyConsistent,
            (30, 90, 200),
        ),
        (
            "Teapot, PaperEq17 (literal)",
            &teapot,
            DiffuseForm::PaperEq17,
            (120, 120, 120),
        ),
        (
            "bare Al (He–Torrance)",
            &al,
            DiffuseForm::Reciprocal,
            (20, 150, 60),
        ),
    ]
    .map(|(name, sample, form, (r, g, b))| (name, curve(sample, form), RGBColor(r, g, b)));
    let y_max = series
        .iter()
        .flat_map(|(_, c, _)| c.iter().map(|p| p.1))
        .fold(0.0f64, f64::max)
        * 1.08;

    let root = BitMapBackend::new(path, (1100, 700)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("k_d in the plane of incidence, θ_l = {light_deg}°, σ₀ = {sigma0} nm, τ = {TAU_NM} nm, λ = {WAVELENGTH_NM} nm"),
            ("sans-serif", 24),
        )
        .margin(20)
        .x_label_area_size(55)
        .y_label_area_size(80)
        .build_cartesian_2d(-90.0..90.0, 0.0..y_max)?;
    chart
        .configure_mesh()
        .x_desc("view angle θ_i (°): < 0 on the light's side (φ = 0°), > 0 on the mirror side (φ = 180°)")
        .y_desc("k_d (1/sr)")
        .label_style(("sans-serif", 18))
        .axis_desc_style(("sans-serif", 20))
        .draw()?;
    for (name, points, color) in series {
        chart
            .draw_series(LineSeries::new(points, color.stroke_width(3)))?
            .label(name)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(3))
            });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font(("sans-serif", 18))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

fn main() {
    let png = "docs/images/rough-kd-view-angle.png";
    match plot(png) {
        Ok(()) => eprintln!("wrote {png}"),
        Err(e) => eprintln!("plot not written: {e}"),
    }
    let angles = [0.0f64, 30.0, 60.0, 80.0];
    println!(
        "λ = {WAVELENGTH_NM} nm, τ = {TAU_NM} nm, no uniform diffuse term; quadrature: 10 polar panels"
    );
    println!(
        "graded toward 90° × 6 azimuth panels graded toward the mirror direction, {POINTS} Gauss–Legendre"
    );
    println!(
        "points per panel; 'error' is the largest |A({POINTS}) − A({})| over the row's columns.",
        POINTS / 2
    );
    println!();
    println!(
        "| surface | σ₀ (nm) | θ_l | k_r | A bare He–Torrance | A energy-consistent | A reciprocal | A literal Eq. 17 | error |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for (name, n, k) in [("bare Al (1.0+6.9i)", 1.0, 6.9), ("bare n = 1.5", 1.5, 0.0)] {
        for sigma0 in [25.0, 50.0] {
            let s = rough_sample(bare(n, k), sigma0);
            for th in angles {
                let cl = th.to_radians().cos();
                let kr = s.kr(cl);
                let (a, e) = albedo(kr, |ci, cp| s.kd(cl, ci, cp, DiffuseForm::Reciprocal));
                println!("| {name} | {sigma0} | {th}° | {kr:.4} | {a:.5} | — | — | — | {e:.1e} |");
            }
        }
    }
    for sigma0 in [25.0, 50.0] {
        // A perfect reflector: |F|² = 1 in both the specular and the directional-diffuse term.
        let ht = HeTorrance::new(sigma0, TAU_NM, 1.0, Complex64::new(1.0, 6.9), WAVELENGTH_NM)
            .expect("valid interface");
        for th in angles {
            let cl = th.to_radians().cos();
            let kr = ht.specular_attenuation(cl).powi(2);
            let (a, e) = albedo(kr, |ci, cp| {
                ht.directional_diffuse_perfect_reflector(cl, ci, cp)
            });
            println!(
                "| perfect reflector (|F|² = 1) | {sigma0} | {th}° | {kr:.4} | {a:.5} | — | — | — | {e:.1e} |"
            );
        }
    }
    for sigma0 in [25.0, 50.0] {
        let s = rough_sample(teapot(), sigma0);
        for th in angles {
            let cl = th.to_radians().cos();
            let kr = s.kr(cl);
            let mut cells = Vec::new();
            let mut err: f64 = 0.0;
            for form in [
                DiffuseForm::EnergyConsistent,
                DiffuseForm::Reciprocal,
                DiffuseForm::PaperEq17,
            ] {
                let (a, e) = albedo(kr, |ci, cp| s.kd(cl, ci, cp, form));
                cells.push(format!("{a:.5}"));
                err = err.max(e);
            }
            println!(
                "| Teapot | {sigma0} | {th}° | {kr:.4} | — | {} | {} | {} | {err:.1e} |",
                cells[0], cells[1], cells[2]
            );
        }
    }

    // Reciprocity: swap light and view over a grid of polar angles 0..89° (step 1°), azimuths
    // 0, 45, 90, 135, 180°, at 400, 550 and 700 nm, Teapot σ₀ = 50 nm.
    println!();
    println!(
        "Reciprocity on the Teapot (σ₀ = 50 nm, τ = 300 nm; θ_l, θ_i = 0..89° in 1° steps, φ = 0, 45, …, 180°,"
    );
    println!(
        "λ = 400, 550, 700 nm): the largest relative change |k_d(l,i) − k_d(i,l)|/max and the largest ratio."
    );
    println!();
    println!("| form | max relative difference | max ratio k_d(l,i)/k_d(i,l) |");
    println!("|---|---|---|");
    let st = teapot()
        .with_roughness(Roughness::new(50.0, TAU_NM).expect("valid"))
        .expect("valid");
    let samples: Vec<RoughSample> = [400.0, 550.0, 700.0]
        .iter()
        .map(|&w| RoughSample::from_stack(&st, w).expect("valid"))
        .collect();
    for form in [
        DiffuseForm::Reciprocal,
        DiffuseForm::EnergyConsistent,
        DiffuseForm::PaperEq17,
    ] {
        let (mut rel, mut ratio): (f64, f64) = (0.0, 1.0);
        for s in &samples {
            for tl in 0..90 {
                for ti in 0..tl {
                    for az in [0.0f64, 45.0, 90.0, 135.0, 180.0] {
                        let a = s.kd_degrees(tl as f64, ti as f64, az, form);
                        let b = s.kd_degrees(ti as f64, tl as f64, az, form);
                        let m = a.max(b);
                        if m > 0.0 {
                            rel = rel.max((a - b).abs() / m);
                            ratio = ratio.max(a / b).max(b / a);
                        }
                    }
                }
            }
        }
        println!("| {form:?} | {rel:.2e} | {ratio:.4} |");
    }
}
