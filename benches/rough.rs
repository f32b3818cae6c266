//! Benchmarks of the rough-substrate calls (issue 5): k_r and k_d per (direction pair, wavelength)
//! for the Teapot stack (air | 1.4, 1000 nm | 0.05+3.3i, 5 nm | 1.4, 1000 nm | 1.0+6.9i) with
//! σ₀ = 50 nm, τ = 300 nm, and one degenerate case (a grazing view).
#![allow(missing_docs)] // criterion's macros generate undocumented functions

use criterion::{BenchmarkId, Criterion, black_box, criterion_group, criterion_main};
use multifilm::Stack;
use multifilm::rough::{DiffuseForm, RoughPlan, RoughSample};

fn teapot() -> Stack {
    multifilm::paper::roughened(multifilm::paper::teapot_constant().expect("valid")).expect("valid")
}

/// 64 direction pairs spread over the hemisphere (light, view, cos azimuth).
fn pairs() -> Vec<(f64, f64, f64)> {
    let mut v = Vec::new();
    for i in 0..4 {
        for j in 0..4 {
            for k in 0..4 {
                let tl = (5.0 + 22.0 * i as f64).to_radians().cos();
                let ti = (3.0 + 22.0 * j as f64).to_radians().cos();
                let cp = (45.0 * k as f64 + 45.0).to_radians().cos();
                v.push((tl, ti, cp));
            }
        }
    }
    v
}

fn bench(c: &mut Criterion) {
    let stack = teapot();
    let s = RoughSample::from_stack(&stack, 550.0).expect("valid");
    let pairs = pairs();
    let mut group = c.benchmark_group("rough_teapot_per_call");
    group.bench_function("kr", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &(_, ti, _) in &pairs {
                acc += s.kr(black_box(ti));
            }
            acc
        })
    });
    for form in [
        DiffuseForm::Reciprocal,
        DiffuseForm::EnergyConsistent,
        DiffuseForm::PaperEq17,
    ] {
        group.bench_with_input(
            BenchmarkId::new("kd", format!("{form:?}")),
            &form,
            |b, &form| {
                b.iter(|| {
                    let mut acc = 0.0;
                    for &(tl, ti, cp) in &pairs {
                        acc += s.kd(black_box(tl), black_box(ti), black_box(cp), form);
                    }
                    acc
                })
            },
        );
    }
    group.bench_function("kd_degenerate_grazing", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &(tl, _, cp) in &pairs {
                acc += s.kd(
                    black_box(tl),
                    black_box(1e-12),
                    black_box(cp),
                    DiffuseForm::Reciprocal,
                );
            }
            acc
        })
    });
    group.finish();

    let mut group = c.benchmark_group("rough_teapot_plan");
    for n in [16usize, 81] {
        let w: Vec<f64> = (0..n)
            .map(|i| 380.0 + 400.0 * i as f64 / (n - 1) as f64)
            .collect();
        let plan = RoughPlan::new(&stack, &w).expect("valid");
        let mut out = vec![0.0; n];
        group.bench_with_input(BenchmarkId::new("kd_into", n), &n, |b, _| {
            b.iter(|| {
                plan.kd_into(
                    black_box(0.9),
                    black_box(0.8),
                    black_box(-0.5),
                    DiffuseForm::Reciprocal,
                    &mut out,
                )
            })
        });
        group.bench_with_input(BenchmarkId::new("kr_into", n), &n, |b, _| {
            b.iter(|| plan.kr_into(black_box(0.9), &mut out))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
