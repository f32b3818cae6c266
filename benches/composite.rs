//! Criterion benches of the composite recurrence (scalar f64 path).
//!
//! `cargo bench --bench composite`. Groups: R only and R+T for 1, 3, 10 and 100 layers (one
//! sample per iteration), the paper's Teapot stack over 90 angles × 81 wavelengths, and a
//! degenerate input (a singular layer, evaluated by its characteristic matrix).

#![allow(missing_docs)] // criterion_group! generates undocumented items

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use multifilm::{Layer, Material, Response, Stack};

fn constant(n: f64, k: f64) -> Material {
    Material::constant(n, k).unwrap()
}

/// Alternating dielectric / metal-ish layers on aluminium-like metal.
fn stack_with(layers: usize) -> Stack {
    let list = (0..layers)
        .map(|i| match i % 3 {
            0 => Layer::new(constant(1.4, 0.0), 120.0),
            1 => Layer::new(constant(2.1, 0.001), 80.0),
            _ => Layer::new(constant(0.05, 3.3), 5.0),
        })
        .collect();
    Stack::with_ambient_index(1.0, list, constant(1.0, 6.9)).unwrap()
}

fn layers(c: &mut Criterion) {
    let mut group = c.benchmark_group("per_sample");
    for n in [1usize, 3, 10, 100] {
        let sample = stack_with(n).sample(550.0).unwrap();
        group.throughput(Throughput::Elements(1));
        group.bench_with_input(BenchmarkId::new("R", n), &sample, |b, s| {
            b.iter(|| s.reflectance(black_box(0.7)))
        });
        group.bench_with_input(BenchmarkId::new("R+T", n), &sample, |b, s| {
            b.iter(|| s.evaluate(black_box(0.7)))
        });
    }
    group.finish();
}

fn teapot_grid(c: &mut Criterion) {
    let wavelengths: Vec<f64> = (0..81).map(|i| 380.0 + 5.0 * i as f64).collect();
    let cos: Vec<f64> = (0..90).map(|i| (i as f64).to_radians().cos()).collect();
    let plan = multifilm::paper::teapot_constant()
        .unwrap()
        .plan(&wavelengths)
        .unwrap();
    let mut out = vec![Response::default(); wavelengths.len() * cos.len()];
    let mut group = c.benchmark_group("teapot_90x81");
    group.throughput(Throughput::Elements(out.len() as u64));
    group.bench_function("R+T both polarizations", |b| {
        b.iter(|| plan.evaluate_into(black_box(&cos), &mut out))
    });
    group.finish();
}

fn degenerate(c: &mut Criterion) {
    // Layer 2 has n = n0 sin θ0 exactly at 45° in a 1.5 ambient: q = 0.
    let s = 1.5 * std::f64::consts::FRAC_1_SQRT_2;
    let stack = Stack::with_ambient_index(
        1.5,
        vec![
            Layer::new(constant(1.6, 0.0), 100.0),
            Layer::new(constant(s, 0.0), 50.0),
            Layer::new(constant(1.6, 0.0), 100.0),
        ],
        constant(1.52, 0.0),
    )
    .unwrap();
    let sample = stack.sample(550.0).unwrap();
    let cos = std::f64::consts::FRAC_1_SQRT_2;
    c.bench_function("singular_layer R+T", |b| {
        b.iter(|| sample.evaluate(black_box(cos)))
    });
}

criterion_group!(benches, layers, teapot_grid, degenerate);
criterion_main!(benches);
