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

fn main() {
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
