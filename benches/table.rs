//! Criterion benches of the tables: build time of each kind, and lookup time on random queries.
//!
//! `cargo bench --bench table`. Lookups run over precomputed arrays of 4096 random (cos θ₀, λ)
//! queries (seeded), so the figure is the time per lookup with the table in cache, as in a
//! renderer's inner loop; `Throughput::Elements(4096)` makes criterion print lookups per second.

#![allow(missing_docs)] // criterion_group! generates undocumented items

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use multifilm::Stack;
use multifilm::colour::{BandOptions, BandPlan, Bins, Illuminant, Observer, Sampling, StackColour};
use multifilm::kernel::Isa;
use multifilm::rough::{DiffuseForm, RoughSample};
use multifilm::table::{
    AngleParam, BandTable, BandTableSpec, Channel, ColourTable, ColourTableSpec, DiffuseFactors,
    LinearSrgb32, Polarization, Quantity, RoughSpecular, Seed, SpectralTable, TableSpec,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const QUERIES: usize = 4096;

/// The paper's Teapot stack (Table 1) with constant indices for Ag and Al near 550 nm.
fn teapot() -> Stack {
    multifilm::paper::teapot_constant_550nm().unwrap()
}

/// The Teapot with the rough substrate of Fig. 9(b) (σ₀ = 50 nm, τ = 300 nm).
fn rough_teapot() -> Stack {
    multifilm::paper::roughened(teapot()).unwrap()
}

fn rough(c: &mut Criterion) {
    let stack = rough_teapot();
    let spec = TableSpec::reflectance().with_uniform_nodes(90, 81);
    let mut group = c.benchmark_group("rough_table");
    group.sample_size(10);
    group.bench_function("build k_r 90x81", |b| {
        b.iter(|| {
            SpectralTable::<f32>::build_from(&RoughSpecular(&stack), black_box(&spec)).unwrap()
        })
    });
    group.bench_function("build k_d factors 90x81 (two tables)", |b| {
        b.iter(|| {
            DiffuseFactors::<f32>::build(&stack, DiffuseForm::Reciprocal, black_box(&spec.grid))
                .unwrap()
        })
    });
    let factors =
        DiffuseFactors::<f32>::build(&stack, DiffuseForm::Reciprocal, &spec.grid).unwrap();
    let seed = Seed::new(&stack, 550.0).unwrap();
    let direct = RoughSample::from_stack(&stack, 550.0).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let dirs: Vec<(f64, f64, f64)> = (0..1024)
        .map(|_| {
            (
                rng.gen_range(0.0..1.0),
                rng.gen_range(0.0..1.0),
                rng.gen_range(-1.0..1.0),
            )
        })
        .collect();
    group.throughput(Throughput::Elements(dirs.len() as u64));
    group.sample_size(20);
    group.bench_function("k_d direct (RoughSample::kd) at 550 nm", |b| {
        b.iter(|| {
            dirs.iter()
                .map(|&(l, v, a)| direct.kd(l, v, a, DiffuseForm::Reciprocal))
                .sum::<f64>()
        })
    });
    group.bench_function("k_d factorised (seed + 2 lookups) at 550 nm", |b| {
        b.iter(|| {
            dirs.iter()
                .map(|&(l, v, a)| factors.kd(&seed, l, v, a, 550.0))
                .sum::<f64>()
        })
    });
    group.bench_function("factor product only (2 lookup_all)", |b| {
        b.iter(|| {
            dirs.iter()
                .map(|&(l, v, _)| factors.factor_product(l, v, 550.0))
                .sum::<f64>()
        })
    });
    group.finish();
}

fn queries() -> (Vec<f64>, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    (0..QUERIES)
        .map(|_| (rng.gen_range(0.0..1.0), rng.gen_range(380.0..780.0)))
        .unzip()
}

fn all_channels() -> Vec<Channel> {
    let mut v = Vec::new();
    for q in [Quantity::Reflectance, Quantity::Transmittance] {
        for p in [Polarization::S, Polarization::P, Polarization::Unpolarized] {
            v.push(Channel::new(q, p));
        }
    }
    v
}

fn build(c: &mut Criterion) {
    let stack = teapot();
    let mut group = c.benchmark_group("table_build");
    group.sample_size(10);
    let r_90x81 = TableSpec::reflectance().with_uniform_nodes(90, 81);
    group.bench_function("spectral R 90x81", |b| {
        b.iter(|| SpectralTable::<f32>::build(&stack, black_box(&r_90x81)).unwrap())
    });
    let all = TableSpec::reflectance()
        .with_uniform_nodes(90, 81)
        .with_channels(&all_channels());
    group.bench_function("spectral R,T s,p,unpol 90x81", |b| {
        b.iter(|| SpectralTable::<f32>::build(&stack, black_box(&all)).unwrap())
    });
    for tol in [1e-2, 3e-3] {
        let spec = TableSpec::reflectance()
            .with_wavelength_range_nm(380.0, 780.0)
            .with_start_nodes(17, 17)
            .with_tolerance(tol);
        group.bench_function(format!("error-controlled R tol {tol:e}"), |b| {
            b.iter(|| SpectralTable::<f32>::build(&stack, black_box(&spec)).unwrap())
        });
    }
    let measured = multifilm::paper::teapot().unwrap();
    group.bench_function("default table (measured Teapot)", |b| {
        b.iter(|| {
            SpectralTable::<f32>::build(&measured, black_box(&TableSpec::reflectance())).unwrap()
        })
    });
    let colour = teapot_colour();
    group.bench_function("colour table 256 nodes (Bands 32)", |b| {
        b.iter(|| {
            ColourTable::build(&colour, black_box(&ColourTableSpec::reflectance(256))).unwrap()
        })
    });
    group.finish();
}

/// The Teapot's reflected colour under D65, 32 band-averaged bins.
fn teapot_colour() -> StackColour {
    StackColour::new(
        &teapot(),
        Illuminant::d65(),
        Observer::Cie1931,
        Sampling::Bands(32, BandOptions::default()),
    )
    .unwrap()
}

fn lookup(c: &mut Criterion) {
    let stack = teapot();
    let (cos, wl) = queries();
    let mut out32 = vec![0f32; QUERIES];
    let mut out64 = vec![0f64; QUERIES];
    let mut group = c.benchmark_group("table_lookup");
    group.throughput(Throughput::Elements(QUERIES as u64));

    let spec = TableSpec::reflectance().with_uniform_nodes(90, 81);
    let t32 = SpectralTable::<f32>::build(&stack, &spec).unwrap();
    let p32 = t32.plane(Channel::R).unwrap();
    group.bench_function("bilinear f32 cos_theta 90x81", |b| {
        b.iter(|| p32.lookup_into(black_box(&cos), black_box(&wl), &mut out32))
    });
    for isa in Isa::available() {
        group.bench_function(
            format!("bilinear f32 cos_theta 90x81 via {}", isa.name()),
            |b| {
                b.iter(|| {
                    p32.lookup_into_with(isa, black_box(&cos), black_box(&wl), &mut out32)
                        .unwrap()
                })
            },
        );
    }
    group.bench_function("bilinear f32 cos_theta 90x81 one at a time", |b| {
        b.iter(|| {
            let mut acc = 0f32;
            for (&c, &w) in black_box(&cos).iter().zip(black_box(&wl)) {
                acc += p32.lookup(c, w);
            }
            acc
        })
    });
    let mut spectrum = vec![0f32; t32.wavelength_axis().len()];
    group.bench_function(
        "spectrum f32 90x81: 4096 angles x 81 wavelength nodes",
        |b| {
            b.iter(|| {
                let mut acc = 0f32;
                for &c in black_box(&cos) {
                    p32.lookup_spectrum_into(c, &mut spectrum);
                    acc += spectrum[40];
                }
                acc
            })
        },
    );
    let plan = BandPlan::new(
        &stack,
        Bins::uniform(380.0, 780.0, 32).unwrap(),
        BandOptions::default(),
    )
    .unwrap();
    let band = BandTable::build(&plan, &BandTableSpec::new(Channel::R, 91)).unwrap();
    let mut bins = vec![0f32; band.bins()];
    group.bench_function("band table 91 nodes x 32 bins: 4096 angles", |b| {
        b.iter(|| {
            let mut acc = 0f32;
            for &c in black_box(&cos) {
                band.lookup_into(c, &mut bins);
                acc += bins[16];
            }
            acc
        })
    });
    let t64 = SpectralTable::<f64>::build(&stack, &spec).unwrap();
    let p64 = t64.plane(Channel::R).unwrap();
    group.bench_function("bilinear f64 cos_theta 90x81", |b| {
        b.iter(|| p64.lookup_into(black_box(&cos), black_box(&wl), &mut out64))
    });
    let big = SpectralTable::<f32>::build(
        &stack,
        &TableSpec::reflectance().with_uniform_nodes(512, 801),
    )
    .unwrap();
    let pbig = big.plane(Channel::R).unwrap();
    group.bench_function("bilinear f32 cos_theta 512x801", |b| {
        b.iter(|| pbig.lookup_into(black_box(&cos), black_box(&wl), &mut out32))
    });
    let theta =
        SpectralTable::<f32>::build(&stack, &spec.clone().with_angle_param(AngleParam::Theta))
            .unwrap();
    let ptheta = theta.plane(Channel::R).unwrap();
    group.bench_function("bilinear f32 theta 90x81", |b| {
        b.iter(|| ptheta.lookup_into(black_box(&cos), black_box(&wl), &mut out32))
    });
    let adaptive = SpectralTable::<f32>::build(
        &stack,
        &TableSpec::reflectance()
            .with_wavelength_range_nm(380.0, 780.0)
            .with_start_nodes(17, 17)
            .with_tolerance(3e-3),
    )
    .unwrap();
    let pad = adaptive.plane(Channel::R).unwrap();
    let name = format!(
        "bilinear f32 error-controlled {}x{} (dyadic)",
        adaptive.angle_axis().len(),
        adaptive.wavelength_axis().len()
    );
    group.bench_function(name, |b| {
        b.iter(|| pad.lookup_into(black_box(&cos), black_box(&wl), &mut out32))
    });
    for isa in Isa::available() {
        group.bench_function(
            format!("bilinear f32 error-controlled via {}", isa.name()),
            |b| {
                b.iter(|| {
                    pad.lookup_into_with(isa, black_box(&cos), black_box(&wl), &mut out32)
                        .unwrap()
                })
            },
        );
    }
    let six =
        SpectralTable::<f32>::build(&stack, &spec.clone().with_channels(&all_channels())).unwrap();
    let mut all_out = [0f32; 6];
    let colour = ColourTable::build(&teapot_colour(), &ColourTableSpec::reflectance(256)).unwrap();
    group.bench_function("colour table 256 linear sRGB", |b| {
        b.iter(|| {
            let mut acc = 0f32;
            for &c in black_box(&cos) {
                acc += colour.lookup_linear_srgb(c).g;
            }
            acc
        })
    });
    let mut rgb = vec![LinearSrgb32::default(); QUERIES];
    group.bench_function("colour table 256 linear sRGB, batch", |b| {
        b.iter(|| colour.lookup_linear_srgb_into(black_box(&cos), &mut rgb))
    });
    for isa in Isa::available() {
        group.bench_function(format!("colour table 256 batch via {}", isa.name()), |b| {
            b.iter(|| {
                colour
                    .lookup_linear_srgb_into_with(isa, black_box(&cos), &mut rgb)
                    .unwrap()
            })
        });
    }
    group.bench_function("lookup_all 6 channels f32 90x81", |b| {
        b.iter(|| {
            let mut acc = 0f32;
            for (&c, &w) in cos.iter().zip(&wl) {
                six.lookup_all(c, w, &mut all_out);
                acc += all_out[0];
            }
            acc
        })
    });
    group.finish();
}

/// 4096 hits of a spectral path tracer: a random cos θ₀ and a random λ₀ in 360–830 nm each, the
/// hero set λ₀ + k·(470/N) nm wrapped into the range (pbrt-v4's rotation).
fn hero_hits<const N: usize>() -> Vec<(f64, [f64; N])> {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    (0..QUERIES)
        .map(|_| {
            let c: f64 = rng.gen_range(0.0..1.0);
            let l0: f64 = rng.gen_range(360.0..830.0);
            let set =
                std::array::from_fn(|k| 360.0 + (l0 - 360.0 + k as f64 * 470.0 / N as f64) % 470.0);
            (c, set)
        })
        .collect()
}

/// One `lookup_hero` call per hit (the way a path tracer shades), N wavelengths each.
fn hero_bench<const N: usize>(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    plane: &multifilm::table::Plane<'_>,
) {
    let hits = hero_hits::<N>();
    group.bench_function(format!("{name}, {N} wavelengths per hit"), |b| {
        b.iter(|| {
            let mut acc = 0f32;
            for (c, set) in black_box(&hits) {
                acc += plane.lookup_hero(*c, *set).iter().sum::<f32>();
            }
            acc
        })
    });
    if N == 4 {
        group.bench_function(format!("{name}, {N} separate lookups per hit"), |b| {
            b.iter(|| {
                let mut acc = 0f32;
                for (c, set) in black_box(&hits) {
                    acc += set.iter().map(|&w| plane.lookup(*c, w)).sum::<f32>();
                }
                acc
            })
        });
    }
}

/// Hero-set lookups (one cos θ₀, N wavelengths per call) on a small uniform table and on the
/// default tables of the measured Teapot (fits in L2) and Cylinder (does not).
fn hero(c: &mut Criterion) {
    let mut group = c.benchmark_group("table_hero");
    group.throughput(Throughput::Elements(QUERIES as u64));
    let uniform = TableSpec::reflectance().with_uniform_nodes(90, 81);
    let small = SpectralTable::<f32>::build(&teapot(), &uniform).unwrap();
    let p = small.plane(Channel::R).unwrap();
    hero_bench::<1>(&mut group, "uniform 90x81", &p);
    hero_bench::<4>(&mut group, "uniform 90x81", &p);
    hero_bench::<8>(&mut group, "uniform 90x81", &p);
    hero_bench::<16>(&mut group, "uniform 90x81", &p);
    for (name, stack) in [
        ("teapot", multifilm::paper::teapot().unwrap()),
        ("cylinder", multifilm::paper::cylinder().unwrap()),
    ] {
        let table = SpectralTable::<f32>::build(&stack, &TableSpec::reflectance()).unwrap();
        let p = table.plane(Channel::R).unwrap();
        let label = format!(
            "default {name} {}x{} ({} kB)",
            table.angle_axis().len(),
            table.wavelength_axis().len(),
            table.bytes() / 1000
        );
        hero_bench::<1>(&mut group, &label, &p);
        hero_bench::<4>(&mut group, &label, &p);
        hero_bench::<16>(&mut group, &label, &p);
    }
    group.finish();
}

fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(500))
        .measurement_time(std::time::Duration::from_secs(2))
}

criterion_group! {
    name = benches;
    config = config();
    targets = lookup, hero, build, rough
}
criterion_main!(benches);
