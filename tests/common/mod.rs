#![allow(dead_code)] // each test file uses its own part
//! Random stacks that lean towards hard cases, shared by the integration tests that compare an
//! evaluation path with the scalar reference.

pub mod bsdf;

use multifilm::{Layer, Material, Stack};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

pub fn mat(n: f64, k: f64) -> Material {
    Material::constant(n, k).unwrap()
}

/// A random layer leaning towards hard cases: thin and opaque metals, absorbers, dielectrics
/// with indices below the ambient (total internal reflection), zero thickness.
pub fn random_layer(rng: &mut ChaCha8Rng) -> Layer {
    match rng.gen_range(0..10) {
        0..=3 => Layer::new(
            mat(rng.gen_range(1.05..2.6), 0.0),
            rng.gen_range(0.0..2000.0),
        ),
        4 => Layer::new(
            mat(rng.gen_range(1.1..2.4), rng.gen_range(0.0..0.3)),
            rng.gen_range(0.0..800.0),
        ),
        5 | 6 => Layer::new(
            mat(rng.gen_range(0.03..2.0), rng.gen_range(1.0..8.0)),
            rng.gen_range(0.5..60.0),
        ),
        7 => Layer::new(
            mat(rng.gen_range(0.03..0.5), rng.gen_range(2.0..7.0)),
            rng.gen_range(200.0..1000.0),
        ),
        8 => Layer::new(mat(rng.gen_range(1.0..1.6), 0.0), 0.0),
        _ => Layer::new(
            mat(rng.gen_range(1.0..1.5), rng.gen_range(0.0..1e-3)),
            rng.gen_range(1.0..400.0),
        ),
    }
}

pub fn random_stack(rng: &mut ChaCha8Rng) -> Stack {
    let n0 = [1.0, 1.33, 1.5][rng.gen_range(0..3)];
    let layers = (0..rng.gen_range(1..=8))
        .map(|_| random_layer(rng))
        .collect();
    let substrate = if rng.gen_bool(0.5) {
        mat(rng.gen_range(1.2..2.2), 0.0)
    } else {
        mat(rng.gen_range(0.05..2.5), rng.gen_range(0.5..7.0))
    };
    Stack::with_ambient_index(n0, layers, substrate).unwrap()
}
