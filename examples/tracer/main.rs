//! The example ray tracer: the paper's Multilayer Film Raytracer (MFRT, Hirayama et al.,
//! *An Accurate Illumination Model for Objects Coated with Multilayer Films*, Eurographics 2000,
//! Secs. 4–6) remade on this crate. It renders Fig. 8 and Fig. 9 to PNG.
//!
//! ```text
//! cargo run --release --example tracer -- --scene fig9 --rough --out target/fig9-rough.png
//! ```
//! See `docs/tracer.md` and `--help`.

mod camera;
mod cli;
mod film;
mod geometry;
mod mesh;
mod path;
mod render;
mod scene;
mod shading;
mod spectrum;
mod teapot;

use std::process::ExitCode;
use std::time::Instant;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let options = match cli::parse(&args) {
        Ok(o) => o,
        Err(message) => {
            eprintln!("error: {message}");
            return ExitCode::from(2);
        }
    };
    if options.help {
        print!("{}", cli::USAGE);
        return ExitCode::SUCCESS;
    }
    match run(&options) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}

fn run(o: &cli::Options) -> Result<(), String> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = o.threads {
        pool = pool.num_threads(n);
    }
    let pool = pool.build().map_err(|e| format!("thread pool: {e}"))?;
    let started = Instant::now();
    let stack = o.stack.as_deref().map(load_stack).transpose()?;
    let layout = pool
        .install(|| scene::build(&o.setup(stack)))
        .map_err(|e| e.to_string())?;
    let setup_s = started.elapsed().as_secs_f64();
    let t = Instant::now();
    let (image, film_samples) = if o.path {
        let (image, samples) = pool.install(|| path::render(&layout, o.spp, true));
        (image, Some(samples))
    } else {
        let colour = render::Colour::new();
        (
            pool.install(|| render::render(&layout, o.spp, &colour, true)),
            None,
        )
    };
    let render_s = t.elapsed().as_secs_f64();
    if image.non_finite {
        return Err("a sample produced a non-finite radiance (a bug: please report)".into());
    }
    let path = std::path::Path::new(&o.out);
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    render::write_png(&image, path)?;
    println!(
        "wrote {} ({}x{}, {} spp, {}, {} threads): setup {:.2} s, render {:.2} s, total {:.2} s",
        o.out,
        o.width,
        o.height,
        o.spp,
        match (o.path, o.evaluation) {
            (true, _) => "path tracing",
            (false, scene::Evaluation::Table) => "tables",
            (false, scene::Evaluation::Direct) => "direct",
        },
        pool.current_num_threads(),
        setup_s,
        render_s,
        started.elapsed().as_secs_f64()
    );
    if let Some(other) = &o.compare {
        let (w, h, pixels) = render::read_png(std::path::Path::new(other))?;
        if (w, h) != (image.width, image.height) {
            return Err(format!(
                "{other} is {w}x{h}, this render is {}x{}",
                image.width, image.height
            ));
        }
        let (mean, p99, max, at) = render::delta_e_2000(&image.rgb, &pixels);
        let (x, y) = (at % image.width, at / image.width);
        println!(
            "CIEDE2000 against {other}: mean {mean:.3}, 99th percentile {p99:.3}, max {max:.3} (at {x}, {y})"
        );
    }
    if o.stats {
        for panel in &layout.panels {
            let films: Vec<&str> = panel.scene.films.iter().map(|f| f.name.as_str()).collect();
            println!("{}: {}", panel.caption, films.join("; "));
        }
        let films = layout.panels.iter().flat_map(|p| &p.scene.films);
        let e = films.map(film::Film::table_error).fold(0.0, f64::max);
        if e > 0.0 {
            println!("band tables: largest |table - direct bin mean| between nodes = {e:.2e}");
        }
        let stats = render::object_stats(&layout, &image);
        render::print_stats(&stats, &mut std::io::stdout()).map_err(|e| e.to_string())?;
        if o.figure == scene::Figure::Furnace {
            if let Some(samples) = &film_samples {
                println!("{}", samples.json());
            }
        }
    }
    Ok(())
}

/// The furnace's film from a JSON stack file.
#[cfg(feature = "serde")]
fn load_stack(path: &str) -> Result<multifilm::Stack, String> {
    multifilm::json::load_stack(std::path::Path::new(path)).map_err(|e| format!("{path}: {e}"))
}

/// Without the `serde` feature there is no JSON reader.
#[cfg(not(feature = "serde"))]
fn load_stack(path: &str) -> Result<multifilm::Stack, String> {
    Err(format!(
        "--stack {path}: reading JSON stacks needs the serde feature \
         (cargo run --release --features serde --example tracer -- ...)"
    ))
}
