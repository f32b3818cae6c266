//! White-furnace tables of the microfacet film (issue 14; `docs/bsdf.md`): a lossless film
//! (n = 1.4, 300 nm) on a near-perfect reflector (n = 1, k = 10⁶), so F = 1 − O(10⁻¹¹) and the
//! furnace measures the GGX lobe's own energy.
//!
//! For α from 0.05 to 1 and θo from 0° to 85° it prints, as Markdown:
//! 1. the single-scattering loss 1 − E(μo) by quadrature (`MicrofacetFilm::white_albedo`) and the
//!    sampler's own furnace estimate (mean of f·cos θi/pdf, 550 nm) with its standard error;
//! 2. the furnace estimate with the Kulla–Conty compensation on;
//! 3. the sampler's efficiency: the variance of the furnace estimator with visible-normal
//!    sampling against cosine-weighted sampling of the same f.
//!
//! Run with `cargo run --release --example microfacet_furnace [-- SAMPLES]` (default 10⁵ per
//! cell; fixed seeds).
//!
//! `-- --speed SOURCE HITS` instead runs HITS random hits of `eval` + `sample` on the Teapot
//! (4 hero wavelengths, α = 0.3; SOURCE `direct`, `spectral`, `spectral-f64`,
//! `spectral-uniform` (512 × 471 nodes), `colour`, `spectral-ms` or `direct-ms`) and prints the wall time per hit: a loop for instruction counts
//! (`valgrind --tool=callgrind`, two HITS values subtracted); criterion has the timings
//! (`benches/bsdf_microfacet.rs`).

use multifilm::bsdf::microfacet::MicrofacetFilm;
use multifilm::bsdf::{Bsdf, Hit, Vec3};
use multifilm::{Layer, Material, Stack};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const ALPHAS: [f64; 9] = [0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0];
const THETAS_DEG: [f64; 6] = [0.0, 30.0, 45.0, 60.0, 75.0, 85.0];
const WAVELENGTH: [f64; 1] = [550.0];

fn stack() -> Stack {
    let film = Layer::new(Material::constant(1.4, 0.0).expect("valid"), 300.0);
    let substrate = Material::constant(1.0, 1e6).expect("valid");
    Stack::with_ambient_index(1.0, vec![film], substrate).expect("valid stack")
}

fn wo(theta_deg: f64) -> Vec3 {
    let t = theta_deg.to_radians();
    [t.sin(), 0.0, t.cos()]
}

/// (mean, standard error, variance) of the estimator `weight` over `n` draws of u.
fn estimate(n: usize, seed: u64, mut weight: impl FnMut([f64; 3]) -> f64) -> (f64, f64, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut s1, mut s2) = (0.0, 0.0);
    for _ in 0..n {
        let w = weight([rng.r#gen(), rng.r#gen(), rng.r#gen()]);
        s1 += w;
        s2 += w * w;
    }
    let mean = s1 / n as f64;
    let var = (s2 / n as f64 - mean * mean).max(0.0);
    (mean, (var / n as f64).sqrt(), var)
}

/// The sampler's furnace estimator: f·cos θi/pdf, 0 where nothing is drawn.
fn furnace(bsdf: &MicrofacetFilm, wo: Vec3, n: usize, seed: u64) -> (f64, f64, f64) {
    let hit = Hit::new(&WAVELENGTH);
    let mut f = [0.0];
    estimate(n, seed, |u| match bsdf.sample(&hit, wo, u, &mut f) {
        Some(s) => f[0] * s.wi[2] / s.pdf,
        None => 0.0,
    })
}

/// The same integral with cosine-weighted directions: π f(ωo, ωi).
fn cosine_furnace(bsdf: &MicrofacetFilm, wo: Vec3, n: usize, seed: u64) -> (f64, f64, f64) {
    let hit = Hit::new(&WAVELENGTH);
    let mut f = [0.0];
    estimate(n, seed, |u| {
        let r = u[1].sqrt();
        let phi = core::f64::consts::TAU * u[2];
        let wi = [r * phi.cos(), r * phi.sin(), (1.0 - u[1]).max(0.0).sqrt()];
        bsdf.eval(&hit, wo, wi, &mut f);
        core::f64::consts::PI * f[0]
    })
}

fn header(first: &str) {
    print!("| {first} |");
    for t in THETAS_DEG {
        print!(" θo = {t}° |");
    }
    println!();
    print!("|---|");
    for _ in THETAS_DEG {
        print!("---:|");
    }
    println!();
}

/// The `--speed` loop (module docs).
fn speed(source: &str, hits: usize) {
    use multifilm::bsdf::microfacet::FresnelSource;
    use multifilm::colour::{Illuminant, Observer, Sampling, StackColour};
    use multifilm::table::{ColourTable, ColourTableSpec, SpectralTable, TableSpec};
    let stack = multifilm::paper::teapot().expect("valid stack");
    let spectral = || {
        let t: SpectralTable =
            SpectralTable::build(&stack, &TableSpec::reflectance()).expect("table");
        MicrofacetFilm::with_fresnel(FresnelSource::spectral(t).expect("R"), 0.3).expect("alpha")
    };
    let film = match source {
        "direct" => MicrofacetFilm::new(&stack, 0.3).expect("alpha"),
        "direct-ms" => MicrofacetFilm::new(&stack, 0.3)
            .expect("alpha")
            .with_multiple_scattering(true),
        "spectral" => spectral(),
        "spectral-ms" => spectral().with_multiple_scattering(true),
        "spectral-f64" => {
            let t: SpectralTable<f64> =
                SpectralTable::build(&stack, &TableSpec::reflectance()).expect("table");
            MicrofacetFilm::with_fresnel(FresnelSource::spectral_f64(t).expect("R"), 0.3)
                .expect("alpha")
        }
        "spectral-uniform" => {
            use multifilm::table::TableGrid;
            let spec = TableSpec::reflectance()
                .with_grid(TableGrid::default().with_uniform_nodes(512, 471));
            let t: SpectralTable = SpectralTable::build(&stack, &spec).expect("table");
            println!(
                "uniform table: {} x {}, {} bytes, max error checked {:?}",
                t.angle_axis().len(),
                t.wavelength_axis().len(),
                t.bytes(),
                t.report().max_error_checked
            );
            MicrofacetFilm::with_fresnel(FresnelSource::spectral(t).expect("R"), 0.3)
                .expect("alpha")
        }
        "colour" => {
            let c = StackColour::new(
                &stack,
                Illuminant::d65(),
                Observer::Cie1931,
                Sampling::Points(32),
            )
            .expect("colour");
            let t = ColourTable::build(&c, &ColourTableSpec::recommended()).expect("table");
            MicrofacetFilm::with_fresnel(FresnelSource::colour(t).expect("R"), 0.3).expect("alpha")
        }
        other => panic!("unknown source {other}"),
    };
    let channels = if source == "colour" { 3 } else { 4 };
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let upper = |rng: &mut ChaCha8Rng| {
        let z: f64 = rng.gen_range(0.0..1.0);
        let phi: f64 = rng.gen_range(0.0..core::f64::consts::TAU);
        let r = (1.0 - z * z).sqrt();
        [r * phi.cos(), r * phi.sin(), z]
    };
    let cases: Vec<(Vec3, Vec3, [f64; 3], [f64; 4])> = (0..1024)
        .map(|_| {
            let l0: f64 = rng.gen_range(360.0..830.0);
            (
                upper(&mut rng),
                upper(&mut rng),
                [rng.r#gen(), rng.r#gen(), rng.r#gen()],
                core::array::from_fn(|k| 360.0 + (l0 - 360.0 + k as f64 * 117.5) % 470.0),
            )
        })
        .collect();
    let mut f = [0.0; 4];
    let mut acc = 0.0;
    let start = std::time::Instant::now();
    for i in 0..hits {
        let (wo, wi, u, hero) = &cases[i % cases.len()];
        let hit = Hit::new(&hero[..channels]);
        film.eval(&hit, *wo, *wi, &mut f[..channels]);
        acc += f[0];
        if let Some(s) = film.sample(&hit, *wo, *u, &mut f[..channels]) {
            acc += s.pdf;
        }
    }
    let ns = start.elapsed().as_secs_f64() * 1e9 / hits as f64;
    println!("{source}: {ns:.1} ns per hit (eval + sample), checksum {acc:.6e}");
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.get(1).map(String::as_str) == Some("--speed") {
        let source = args.get(2).map_or("spectral", String::as_str);
        let hits = args
            .get(3)
            .map_or(1_000_000, |h| h.parse().expect("HITS: an integer"));
        return speed(source, hits);
    }
    let n: usize = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("SAMPLES: a positive integer"))
        .unwrap_or(100_000);
    let stack = stack();
    let films: Vec<MicrofacetFilm> = ALPHAS
        .iter()
        .map(|&a| MicrofacetFilm::new(&stack, a).expect("valid alpha"))
        .collect();

    println!("Single-scattering loss 1 − E(μo) by quadrature; below it the sampler's furnace");
    println!("estimate 1 − mean ± standard error ({n} samples, 550 nm):\n");
    header("α");
    let mut worst_sigma: f64 = 0.0;
    let mut worst_above: f64 = f64::NEG_INFINITY;
    for (film, &alpha) in films.iter().zip(&ALPHAS) {
        print!("| {alpha} |");
        let mut mc = String::new();
        for (i, &t) in THETAS_DEG.iter().enumerate() {
            let w = wo(t);
            let e = film.white_albedo(w[2]);
            let (mean, err, _) = furnace(film, w, n, 1 + i as u64);
            worst_sigma = worst_sigma.max((mean - e).abs() / err);
            worst_above = worst_above.max((mean - 1.0) / err);
            print!(" {:.4} |", 1.0 - e);
            mc.push_str(&format!(" {:.4} ± {:.4} |", 1.0 - mean, err));
        }
        println!("\n| (MC) |{mc}");
    }
    println!(
        "\nLargest |MC − E| / σ: {worst_sigma:.2}; largest (MC − 1)/σ: {worst_above:.2} \
         (> 0 would be energy gain)."
    );

    println!("\nWith multiple scattering (Kulla–Conty), furnace estimate ± standard error:\n");
    header("α");
    for &alpha in &ALPHAS {
        let film = MicrofacetFilm::new(&stack, alpha)
            .expect("valid alpha")
            .with_multiple_scattering(true);
        print!("| {alpha} |");
        for (i, &t) in THETAS_DEG.iter().enumerate() {
            let (mean, err, _) = furnace(&film, wo(t), n, 100 + i as u64);
            print!(" {mean:.4} ± {err:.4} |");
        }
        println!();
    }

    println!("\nEfficiency: variance of the furnace estimator, cosine-weighted / visible-normal");
    println!("sampling (single scattering; > 1 means the sampler needs fewer samples):\n");
    header("α");
    for (film, &alpha) in films.iter().zip(&ALPHAS) {
        print!("| {alpha} |");
        for (i, &t) in THETAS_DEG.iter().enumerate() {
            let (_, _, v) = furnace(film, wo(t), n, 200 + i as u64);
            let (_, _, vc) = cosine_furnace(film, wo(t), n, 300 + i as u64);
            if v > 0.0 {
                print!(" {:.3e} |", vc / v);
            } else {
                print!(" ∞ (var 0) |");
            }
        }
        println!();
    }
}
