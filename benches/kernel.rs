//! Criterion benchmarks of the batch kernel: the Teapot grid on every path (scalar, each
//! instruction set, f32, R only), a sweep over layer count, and a degenerate input (every angle on
//! a singular layer, so every lane falls back to the scalar path).
//!
//! Also the per-hit paths (group `per_hit`, issue 13; `hero4-batch-*`: the hits in one
//! `Coating::*_hits*` call) on the Teapot with measured Ag and Al, 1024
//! random hits per iteration: the ways a renderer had before `Coating` (per-wavelength
//! `Stack::sample`, fixed `SampledStack`s, `SpectralPlan`, the default table's `Plane::lookup`)
//! beside `Coating`'s hero and pairs calls and `Plane::lookup_hero`, in one run.
//!
//! `cargo bench --bench kernel` (add `--features rayon` for the threaded case).

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use multifilm::kernel::{Isa, Model};
use multifilm::table::{Channel, SpectralTable, TableSpec};
use multifilm::{Coating, Layer, Material, Polarized, Response, Stack};
use multifilm::{KernelOptions, Response32};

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

/// 1024 random hits: cos θ uniform in [0, 1], a hero set λ₀ + k·117.5 nm wrapped into
/// 360–830 nm with λ₀ uniform (pbrt-v4's rotation), from a fixed-seed generator.
fn hero_hits() -> Vec<(f64, [f64; 4])> {
    let mut seed = 2026u64;
    let mut uniform = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..HITS)
        .map(|_| {
            let c = uniform();
            let l0 = 360.0 + 470.0 * uniform();
            (
                c,
                std::array::from_fn(|k| 360.0 + (l0 - 360.0 + k as f64 * 117.5) % 470.0),
            )
        })
        .collect()
}

const HITS: usize = 1024;

/// The per-hit paths on the Teapot with the library's measured Ag and Al, 1024 random hits per
/// iteration (criterion's time / 1024 = ns per hit): first the ways a renderer had before
/// `Coating` (issue 13's table), then `Coating`'s hero and pairs calls and the table lookups.
fn per_hit(c: &mut Criterion) {
    let stack = multifilm::paper::teapot().unwrap();
    let coating = Coating::new(&stack).unwrap();
    let hits = hero_hits();
    let hits32: Vec<(f32, [f32; 4])> = hits
        .iter()
        .map(|(c, w)| (*c as f32, w.map(|x| x as f32)))
        .collect();
    let mut g = c.benchmark_group("per_hit");
    g.throughput(Throughput::Elements(HITS as u64));
    // Before: the only way for random wavelengths.
    g.bench_function("old: Stack::sample(λ).reflectance(cos) x4", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for (c, w) in black_box(&hits) {
                for &w in w {
                    let r = stack.sample(w).unwrap().reflectance(*c);
                    acc += 0.5 * (r.s + r.p);
                }
            }
            acc
        })
    });
    let fixed = hits[0].1;
    let sampled: Vec<_> = fixed.iter().map(|&w| stack.sample(w).unwrap()).collect();
    g.bench_function("old: 4 SampledStacks at fixed λ", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for (c, _) in black_box(&hits) {
                for s in &sampled {
                    let r = s.reflectance(*c);
                    acc += 0.5 * (r.s + r.p);
                }
            }
            acc
        })
    });
    let plan = stack.plan(&fixed).unwrap();
    g.bench_function("old: SpectralPlan::reflectance_into, 4 λ x 1 angle", |b| {
        let mut out = [Polarized::both(0.0); 4];
        b.iter(|| {
            let mut acc = 0.0;
            for (c, _) in black_box(&hits) {
                plan.reflectance_into(std::slice::from_ref(c), &mut out);
                acc += out[0].s;
            }
            acc
        })
    });
    let cos: Vec<f64> = hits.iter().map(|h| h.0).collect();
    g.bench_function(
        "old: SpectralPlan::reflectance_into, 1024 hits sharing 4 λ",
        |b| {
            let mut out = vec![Polarized::both(0.0); 4 * HITS];
            b.iter(|| plan.reflectance_into(black_box(&cos), &mut out))
        },
    );
    let table = SpectralTable::<f32>::build(&stack, &TableSpec::reflectance()).unwrap();
    let plane = table.plane(Channel::R).unwrap();
    g.bench_function("old: default SpectralTable, 4 x Plane::lookup", |b| {
        b.iter(|| {
            let mut acc = 0.0f32;
            for (c, w) in black_box(&hits) {
                acc += w.iter().map(|&w| plane.lookup(*c, w)).sum::<f32>();
            }
            acc
        })
    });
    // After: the prepared coating and the hero lookup.
    g.bench_function("hero4-f64-R", |b| {
        let mut r = [0.0; 4];
        b.iter(|| {
            for (c, w) in black_box(&hits) {
                coating.reflectance(*c, w, &mut r);
                black_box(&r);
            }
        })
    });
    g.bench_function("hero4-f64-full", |b| {
        let mut r = [Response::default(); 4];
        b.iter(|| {
            for (c, w) in black_box(&hits) {
                coating.evaluate(*c, w, &mut r);
                black_box(&r);
            }
        })
    });
    g.bench_function("hero4-f32-R", |b| {
        let mut r = [0.0f32; 4];
        b.iter(|| {
            for (c, w) in black_box(&hits32) {
                coating.reflectance_f32(*c, w, &mut r);
                black_box(&r);
            }
        })
    });
    g.bench_function("hero4-f32-full", |b| {
        let mut r = [Response32::default(); 4];
        b.iter(|| {
            for (c, w) in black_box(&hits32) {
                coating.evaluate_f32(*c, w, &mut r);
                black_box(&r);
            }
        })
    });
    // The same hits in one call (a wavefront renderer's batch of hero hits).
    let sets: Vec<[f64; 4]> = hits.iter().map(|h| h.1).collect();
    let sets32: Vec<[f32; 4]> = hits32.iter().map(|h| h.1).collect();
    let cos32: Vec<f32> = cos.iter().map(|&c| c as f32).collect();
    g.bench_function("hero4-batch-f64-R", |b| {
        let mut r = vec![[0.0; 4]; HITS];
        b.iter(|| coating.reflectance_hits(black_box(&cos), black_box(&sets), &mut r))
    });
    g.bench_function("hero4-batch-f32-R", |b| {
        let mut r = vec![[0.0f32; 4]; HITS];
        b.iter(|| coating.reflectance_hits_f32(black_box(&cos32), black_box(&sets32), &mut r))
    });
    let wl: Vec<f64> = hits.iter().map(|h| h.1[0]).collect();
    let wl32: Vec<f32> = wl.iter().map(|&w| w as f32).collect();
    g.bench_function("pairs-f64-R", |b| {
        let mut r = vec![0.0; HITS];
        b.iter(|| coating.reflectance_pairs(black_box(&cos), black_box(&wl), &mut r))
    });
    // A thickness scale per pair (a thickness texture): the cost of the fixed-thickness pairs?
    let scales: Vec<f64> = (0..HITS).map(|i| 0.5 + (i % 7) as f64 * 0.25).collect();
    g.bench_function("pairs-f64-R-scaled", |b| {
        let mut r = vec![0.0; HITS];
        b.iter(|| coating.reflectance_pairs_scaled(black_box(&cos), &wl, &scales, &mut r))
    });
    g.bench_function("pairs-f64-full", |b| {
        let mut r = vec![Response::default(); HITS];
        b.iter(|| coating.evaluate_pairs(black_box(&cos), black_box(&wl), &mut r))
    });
    g.bench_function("pairs-f32-R", |b| {
        let mut r = vec![0.0f32; HITS];
        b.iter(|| coating.reflectance_pairs_f32(black_box(&cos32), black_box(&wl32), &mut r))
    });
    g.bench_function("pairs-f32-full", |b| {
        let mut r = vec![Response32::default(); HITS];
        b.iter(|| coating.evaluate_pairs_f32(black_box(&cos32), black_box(&wl32), &mut r))
    });
    let small =
        SpectralTable::<f32>::build(&stack, &TableSpec::reflectance().with_uniform_nodes(90, 81))
            .unwrap();
    for (name, plane) in [
        (
            "table-hero4 uniform 90x81",
            small.plane(Channel::R).unwrap(),
        ),
        ("table-hero4 default", plane),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut acc = 0.0f32;
                for (c, w) in black_box(&hits) {
                    acc += plane.lookup_hero(*c, *w).iter().sum::<f32>();
                }
                acc
            })
        });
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
    criterion_group!(benches, teapot_paths, layer_sweep, degenerate, per_hit);
}

criterion_main!(group::benches);
