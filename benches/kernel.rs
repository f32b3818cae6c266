//! Criterion benchmarks of the batch kernel: the Teapot grid on every path (scalar, each
//! instruction set, f32, R only), a sweep over layer count, and a degenerate input (every angle on
//! a singular layer, so every lane falls back to the scalar path).
//!
//! `cargo bench --bench kernel` (add `--features rayon` for the threaded case).

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use multifilm::kernel::{Isa, Model};
use multifilm::{KernelOptions, Response32};
use multifilm::{Layer, Material, Polarized, Response, Stack};

fn mat(n: f64, k: f64) -> Material {
    Material::constant(n, k).unwrap()
}

/// The paper's Teapot stack (Table 1) with the rounded constant indices.
fn teapot() -> Stack {
    multifilm::paper::teapot_constant().unwrap()
}

/// N alternating quarter-wave-ish layers on glass.
fn multilayer(n: usize) -> Stack {
    let layers = (0..n)
        .map(|i| {
            if i % 2 == 0 {
                Layer::new(mat(2.3, 0.0), 60.0 + i as f64)
            } else {
                Layer::new(mat(1.46, 0.0), 95.0 + i as f64)
            }
        })
        .collect();
    Stack::with_ambient_index(1.0, layers, mat(1.52, 0.0)).unwrap()
}

fn cos_grid(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| multifilm::cos_from_degrees(i as f64 * 90.0 / n as f64))
        .collect()
}

fn waves(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| 380.0 + 400.0 * i as f64 / n as f64)
        .collect()
}

fn teapot_paths(c: &mut Criterion) {
    let plan = teapot().plan(&waves(81)).unwrap();
    let cos = cos_grid(90);
    let cos32: Vec<f32> = cos.iter().map(|&x| x as f32).collect();
    let n = plan.len() * cos.len();
    let mut g = c.benchmark_group("teapot-90x81");
    g.throughput(Throughput::Elements(n as u64));
    let mut out = vec![Response::default(); n];
    let mut out32 = vec![Response32::default(); n];
    let mut r = vec![Polarized::<f64>::default(); n];
    g.bench_function("scalar", |b| {
        b.iter(|| {
            for (s, row) in plan.samples().iter().zip(out.chunks_exact_mut(cos.len())) {
                for (&c, o) in cos.iter().zip(row.iter_mut()) {
                    *o = s.evaluate(black_box(c));
                }
            }
        })
    });
    for isa in Isa::available() {
        let opt = KernelOptions {
            isa,
            model: Model::Minimal,
        };
        g.bench_function(BenchmarkId::new("f64", isa.name()), |b| {
            b.iter(|| plan.evaluate_with(black_box(&cos), &mut out, &opt).unwrap())
        });
        g.bench_function(BenchmarkId::new("f32", isa.name()), |b| {
            b.iter(|| {
                plan.evaluate_f32_with(black_box(&cos32), &mut out32, &opt)
                    .unwrap()
            })
        });
        g.bench_function(BenchmarkId::new("f64-R-only", isa.name()), |b| {
            b.iter(|| {
                plan.reflectance_with(black_box(&cos), &mut r, &opt)
                    .unwrap()
            })
        });
    }
    #[cfg(feature = "rayon")]
    g.bench_function("f64-all-threads", |b| {
        b.iter(|| plan.par_evaluate_into(black_box(&cos), &mut out))
    });
    g.finish();
}

fn layer_sweep(c: &mut Criterion) {
    let cos = cos_grid(90);
    let mut g = c.benchmark_group("layers");
    for layers in [1, 4, 16, 30, 64] {
        let plan = multilayer(layers).plan(&waves(9)).unwrap();
        let n = plan.len() * cos.len();
        let mut out = vec![Response::default(); n];
        g.throughput(Throughput::Elements((n * layers) as u64));
        g.bench_with_input(
            BenchmarkId::new("f64-sample-layers", layers),
            &plan,
            |b, p| b.iter(|| p.evaluate_into(black_box(&cos), &mut out)),
        );
    }
    g.finish();
}

fn degenerate(c: &mut Criterion) {
    // Ambient 1.5 and a 1.2 layer: every angle near cos θ = 0.6 has q ≈ 0 in that layer, so
    // every lane is recomputed by the scalar path (the worst case of the fallback).
    let stack =
        Stack::with_ambient_index(1.5, vec![Layer::new(mat(1.2, 0.0), 300.0)], mat(1.52, 0.0))
            .unwrap();
    let plan = stack.plan(&waves(9)).unwrap();
    let cos: Vec<f64> = (0..90).map(|i| 0.6 + (i as f64 - 45.0) * 1e-5).collect();
    let mut out = vec![Response::default(); plan.len() * cos.len()];
    let mut g = c.benchmark_group("degenerate");
    g.throughput(Throughput::Elements(out.len() as u64));
    g.bench_function("all-lanes-singular", |b| {
        b.iter(|| plan.evaluate_into(black_box(&cos), &mut out))
    });
    g.finish();
}

mod group {
    #![allow(missing_docs)]
    use super::*;
    criterion_group!(benches, teapot_paths, layer_sweep, degenerate);
}

criterion_main!(group::benches);
