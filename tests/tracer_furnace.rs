//! The tracer's `--path` mode in the white furnace (`--scene furnace`), at a small size: a film
//! sphere in a uniform environment of radiance 1 must return at most 1, and exactly 1 (within
//! Monte Carlo error) where the film and substrate are lossless.
#![allow(dead_code)]

#[path = "../examples/tracer/camera.rs"]
mod camera;
#[path = "../examples/tracer/geometry.rs"]
mod geometry;
#[path = "../examples/tracer/interim.rs"]
mod interim;
#[path = "../examples/tracer/mesh.rs"]
mod mesh;
#[path = "../examples/tracer/optics.rs"]
mod optics;
#[path = "../examples/tracer/path.rs"]
mod path;
#[path = "../examples/tracer/render.rs"]
mod render;
#[path = "../examples/tracer/scene.rs"]
mod scene;
#[path = "../examples/tracer/shading.rs"]
mod shading;
#[path = "../examples/tracer/teapot.rs"]
mod teapot;

use multifilm::{Layer, Material, Stack};
use optics::Model;
use scene::{Figure, Setup};

/// The furnace statistics of `stack` with `model` at 32×24 pixels, `spp` paths a pixel.
fn furnace(stack: Stack, model: Model, spp: usize) -> path::FilmSamples {
    let layout = scene::build(&Setup {
        stack: Some(stack),
        model,
        ..Setup::new(Figure::Furnace, 32, 24)
    })
    .expect("the furnace builds");
    let (image, samples) = path::render(&layout, spp, false);
    assert!(!image.non_finite, "a NaN or ∞ sample");
    assert!(samples.pixels() > 200, "{} sphere pixels", samples.pixels());
    println!("{model:?}: {}", samples.json());
    samples
}

/// The film: n = 1.4, 300 nm, lossless.
fn film() -> Layer {
    Layer::new(Material::constant(1.4, 0.0).unwrap(), 300.0)
}

#[test]
fn a_lossless_smooth_film_on_glass_returns_the_environment() {
    let stack = Stack::with_ambient_index(1.0, vec![film()], Material::constant(1.5, 0.0).unwrap())
        .unwrap();
    let s = furnace(stack, Model::Smooth, 64);
    assert!(
        (s.mean() - 1.0).abs() <= 3.0 * s.stderr(),
        "mean {} ± {}",
        s.mean(),
        s.stderr()
    );
    // Not vacuous: the standard error is small enough to see a 1% loss.
    assert!(s.stderr() < 2e-3, "stderr {}", s.stderr());
}

#[test]
fn an_absorbing_smooth_film_returns_less() {
    // The same film on aluminium: R < 1, and the furnace sees it.
    let al = multifilm::library::from_name("Al").unwrap();
    let stack = Stack::with_ambient_index(1.0, vec![film()], al).unwrap();
    let s = furnace(stack, Model::Smooth, 16);
    assert!(
        s.mean() + 3.0 * s.stderr() < 0.95,
        "mean {} ± {}",
        s.mean(),
        s.stderr()
    );
}
