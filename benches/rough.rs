//! Benchmarks of the rough-substrate calls (issue 5): k_r and k_d per (direction pair, wavelength)
//! for the Teapot stack (air | 1.4, 1000 nm | 0.05+3.3i, 5 nm | 1.4, 1000 nm | 1.0+6.9i) with
//! σ₀ = 50 nm, τ = 300 nm, and one degenerate case (a grazing view).
#![allow(missing_docs)] // criterion's macros generate undocumented functions

use criterion::{BenchmarkId, Criterion, Throughput, black_box, criterion_group, criterion_main};
use multifilm::bsdf::he_torrance::{HeTorranceFilm, Mode};
use multifilm::bsdf::{Bsdf, Hit, Vec3};
use multifilm::rough::{DiffuseForm, RoughPlan, RoughSample};
use multifilm::{Roughness, Stack};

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

/// 1024 hits: a random ωo (uniform on the hemisphere), a random ωi for eval, sample numbers and
/// 4 random hero wavelengths in 360–830 nm (fixed seed).
fn hits() -> Vec<(Vec3, Vec3, [f64; 3], [f64; 4])> {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let dir = |next: &mut dyn FnMut() -> f64| {
        let z: f64 = next();
        let phi = 2.0 * std::f64::consts::PI * next();
        let r = (1.0 - z * z).max(0.0).sqrt();
        [r * phi.cos(), r * phi.sin(), z]
    };
    (0..1024)
        .map(|_| {
            let wo = dir(&mut next);
            let wi = dir(&mut next);
            let u = [next(), next(), next()];
            let hero = [0, 1, 2, 3].map(|_| 360.0 + 470.0 * next());
            (wo, wi, u, hero)
        })
        .collect()
}

/// Issue 14's target: eval + sample per hit at 4 hero wavelengths on the Teapot (measured Ag,
/// Al) with σ₀ = 25 and 50 nm, τ = 300 nm, fast and exact modes.
fn bench_bsdf(c: &mut Criterion) {
    let hits = hits();
    let mut group = c.benchmark_group("bsdf_he_torrance_hero4");
    group.throughput(Throughput::Elements(hits.len() as u64));
    for sigma0 in [25.0, 50.0] {
        let stack = multifilm::paper::teapot()
            .expect("valid")
            .with_roughness(Roughness::new(sigma0, 300.0).expect("valid"))
            .expect("valid");
        for mode in [Mode::Fast, Mode::Exact] {
            let film = HeTorranceFilm::new(&stack, mode).expect("valid");
            let hits = if mode == Mode::Exact {
                &hits[..64]
            } else {
                &hits[..]
            };
            group.throughput(Throughput::Elements(hits.len() as u64));
            group.bench_function(format!("{mode:?}/sigma{sigma0}/eval+sample"), |b| {
                b.iter(|| {
                    let mut acc = 0.0;
                    for (wo, wi, u, hero) in hits {
                        let hit = Hit::new(hero);
                        let mut f = [0.0; 4];
                        film.eval(&hit, black_box(*wo), black_box(*wi), &mut f);
                        acc += f[0];
                        if let Some(s) = film.sample(&hit, black_box(*wo), black_box(*u), &mut f) {
                            acc += f[1] * s.pdf;
                        }
                    }
                    acc
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench, bench_bsdf);
criterion_main!(benches);
