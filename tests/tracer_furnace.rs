//! The tracer's `--path` mode in the white furnace (`--scene furnace`), at a small size: a film
//! sphere in a uniform environment of radiance 1 must return at most 1, and exactly 1 (within
//! Monte Carlo error) where the film and substrate are lossless.
#![allow(dead_code)]

#[path = "../examples/tracer/camera.rs"]
mod camera;
#[path = "../examples/tracer/film.rs"]
mod film;
#[path = "../examples/tracer/geometry.rs"]
mod geometry;
#[path = "../examples/tracer/mesh.rs"]
mod mesh;
#[path = "../examples/tracer/path.rs"]
mod path;
#[path = "../examples/tracer/render.rs"]
mod render;
#[path = "../examples/tracer/scene.rs"]
mod scene;
#[path = "../examples/tracer/shading.rs"]
mod shading;
#[path = "../examples/tracer/spectrum.rs"]
mod spectrum;
#[path = "../examples/tracer/teapot.rs"]
mod teapot;

use multifilm::{Layer, Material, Stack};
use scene::Model;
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

#[test]
fn direct_light_from_a_lamp_matches_the_closed_form() {
    // A Lambertian floor (albedo 0.5) under one spherical lamp of intensity I, no sky: a sphere
    // of uniform radiance wholly above the horizon gives the irradiance I cos θ / d² of a point
    // source at its centre (Lambert), so the floor's radiance is 0.5/π · I cos θ / d². The
    // estimate combines next-event estimation and BSDF sampling by MIS: a wrong weight or pdf
    // on either side shows as a bias.
    // A small lamp (NEE does most of the work) and a large, near one (BSDF samples hit it often).
    for (position, radius) in [
        (geometry::Vec3::new(0.5, 3.0, -0.2), 0.6),
        (geometry::Vec3::new(0.3, 1.6, 0.1), 1.2),
    ] {
        furnace_floor(position, radius);
    }
}

fn furnace_floor(position: geometry::Vec3, radius: f64) {
    use geometry::{Ray, Shape, Vec3};
    use scene::{Emission, Light, Object, Role, Scene, Surface, Thickness};
    let intensity = 10.0f32;
    let object = |shape, surface, role| Object {
        shape,
        surface,
        role,
        label: "x".into(),
        casts_shadow: role != Role::Lamp,
        thickness: Thickness::Uniform,
    };
    let scene = Scene {
        camera: camera::Camera::look_at(
            Vec3::new(0.0, 2.0, 3.0),
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            30.0,
            1.0,
        ),
        objects: vec![
            object(
                Shape::Plane {
                    point: Vec3::new(0.0, 0.0, 0.0),
                    normal: Vec3::new(0.0, 1.0, 0.0),
                },
                Surface::Matte { albedo: 0.5 },
                Role::Backdrop,
            ),
            object(
                Shape::Sphere {
                    centre: position,
                    radius,
                },
                Surface::Lamp {
                    radiance: intensity / (std::f32::consts::PI * (radius * radius) as f32),
                    light: 0,
                },
                Role::Lamp,
            ),
        ],
        lights: vec![Light {
            position,
            intensity,
            radius,
            object: 1,
        }],
        films: Vec::new(),
        sky_horizon: 0.0,
        sky_zenith: 0.0,
        ambient: 0.0,
        emission: Emission::Lamp,
    };
    for target in [Vec3::new(0.0, 0.0, 0.0), Vec3::new(-1.5, 0.0, 0.8)] {
        let eye = Vec3::new(0.0, 2.0, 3.0);
        let ray = Ray::new(eye, target - eye);
        let to = position - target;
        let d2 = to.dot(to);
        let expected = 0.5 / std::f64::consts::PI * intensity as f64 * (to.y / d2.sqrt()) / d2;
        let (mut sum, mut sum_sq, n) = (0.0, 0.0, 20_000);
        for k in 0..n {
            let mut rng = path::Rng::new(7, k);
            let w = path::hero_wavelengths(rng.uniform());
            let r = path::trace(&scene, ray, &w, &mut rng);
            let l = r.radiance.iter().sum::<f64>() / 4.0;
            sum += l;
            sum_sq += l * l;
        }
        let mean = sum / n as f64;
        let stderr = ((sum_sq / n as f64 - mean * mean) / n as f64).sqrt();
        println!("floor at {target:?}: {mean:.5} ± {stderr:.5}, closed form {expected:.5}");
        assert!(
            (mean - expected).abs() <= 3.0 * stderr + 1e-3 * expected,
            "{mean} ± {stderr} vs {expected}"
        );
    }
}

/// The film on a near-perfect reflector (n = 1, k = 10⁶), lossless as a whole.
fn film_on_mirror() -> Stack {
    Stack::with_ambient_index(1.0, vec![film()], Material::constant(1.0, 1e6).unwrap()).unwrap()
}

#[test]
fn the_microfacet_film_loses_only_its_single_scattering_energy() {
    // On a lossless film over a near-perfect mirror the Fresnel term is 1, so a camera ray at
    // cos θ keeps the white albedo E(cos θ) of GGX single scattering (rays leave a convex
    // sphere after one bounce). The expectation is E at each counted pixel's centre (pixels
    // whose every sample hits the sphere: here, those whose four corners hit).
    use multifilm::bsdf::microfacet::MicrofacetFilm;
    for alpha in [0.2, 0.5] {
        let s = furnace(film_on_mirror(), Model::Microfacet(alpha), 64);
        let ggx = MicrofacetFilm::new(&film_on_mirror(), alpha).unwrap();
        let layout = scene::build(&Setup {
            stack: Some(film_on_mirror()),
            model: Model::Microfacet(alpha),
            ..Setup::new(Figure::Furnace, 32, 24)
        })
        .unwrap();
        let scene = &layout.panels[0].scene;
        let sphere = &scene.objects[0].shape;
        let hit_at = |u: f64, v: f64| {
            let ray = scene.camera.ray(u / 32.0, v / 24.0);
            sphere
                .intersect(&ray, 0.0, f64::INFINITY)
                .map(|h| -ray.dir.dot(h.normal))
        };
        let mut expected = Vec::new();
        for y in 0..24 {
            for x in 0..32 {
                let (x, y) = (x as f64, y as f64);
                let corners = [(x, y), (x + 1.0, y), (x, y + 1.0), (x + 1.0, y + 1.0)];
                if corners.iter().all(|&(u, v)| hit_at(u, v).is_some()) {
                    let mu = hit_at(x + 0.5, y + 0.5).unwrap();
                    expected.push(ggx.white_albedo(mu));
                }
            }
        }
        let expected = expected.iter().sum::<f64>() / expected.len() as f64;
        println!("GGX α = {alpha}: expected mean E = {expected:.4}");
        assert!(
            s.mean() <= 1.0 + 3.0 * s.stderr(),
            "α {alpha}: {}",
            s.mean()
        );
        assert!(
            (s.mean() - expected).abs() <= 3.0 * s.stderr() + 0.01,
            "α {alpha}: mean {} ± {} vs E {expected}",
            s.mean(),
            s.stderr()
        );
    }
}

#[test]
fn the_he_torrance_film_in_the_furnace_is_reported() {
    // He–Torrance's k_d is not energy-conserving for a near-perfect reflector (docs/bsdf.md
    // measures albedos above 1); the furnace reports its value, and it must be a finite, sane
    // fraction of the environment.
    let stack = film_on_mirror()
        .with_roughness(multifilm::Roughness::new(25.0, 300.0).unwrap())
        .unwrap();
    let s = furnace(stack, Model::HeTorrance, 32);
    assert!(
        s.mean().is_finite() && s.mean() > 0.5 && s.mean() < 1.2,
        "{}",
        s.json()
    );
}
