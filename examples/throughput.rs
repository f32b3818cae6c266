//! Throughput of the batch kernel: one JSON line per workload.
//!
//! ```text
//! cargo run --release --features rayon --example throughput            # the workloads
//! cargo run --release --features rayon --example throughput -- --paths # + every path, 1 thread
//! ```
//!
//! Workloads: `teapot-90x81` (the paper's Table 1 Teapot with constant indices: air | 1.4, 1000 nm
//! | 0.05+3.3i, 5 nm | 1.4, 1000 nm | 1.0+6.9i; angles 0..89° step 1 × 380..780 nm step 5; R and T,
//! both polarizations), `teapot-900x401` (900 angles × 401 wavelengths) and `random30-90x81` (a
//! fixed seeded 30-layer stack). Each is timed single-threaded and (with `--features rayon`) on
//! all cores, in f64 and f32. Every figure is the median of 9 timed runs of ≥ 0.15 s; the spread
//! (min..max of the runs) is printed as `spread_samples_per_s` so that the noise of a shared
//! machine shows. Single-threaded lines add the rate in this thread's CPU time
//! (`cpu_samples_per_s`, `cpu_ns_per_sample_layer`: time other processes took is left out);
//! multi-threaded lines add `cpu_busy` (process CPU time / wall time: 2 means both cores were
//! ours) and `samples_per_cpu_s` (samples per CPU-second summed over threads: equal to the
//! single-threaded CPU rate when threading costs nothing).
//!
//! Per-hit workloads (one core): `teapot-hero4-random` (one call per hit), `teapot-hero4-batch`
//! (the same hits in one `Coating::*_hits*` call) and `pairs-random` (the prepared coating), and the BSDFs of `multifilm::bsdf` on the Teapot with the library's measured Ag and
//! Al (`bsdf-smooth-hero4`, and `bsdf-smooth-table-hero4` / `bsdf-smooth-table1e-3-hero4` through
//! R tables of the default tolerance 10⁻² / of 10⁻³;
//! `bsdf-microfacet-hero4`, GGX α = 0.3 with the direct Fresnel, and
//! `bsdf-microfacet-table-hero4` with the default spectral table; `bsdf-he-torrance-hero4`, the
//! rough Teapot σ₀ = 50 nm, τ = 300 nm in the fast mode, and `bsdf-he-torrance-exact-hero4` on
//! 10⁵ of the hits): 10⁶ hits, each a random ωo (cos θ uniform in [0, 1), φ uniform), random sample
//! numbers, a random ωi for `eval` and a hero set of 4 (λ₀ uniform in 360–830 nm, then +117.5 nm
//! wrapped); `ns_per_hit` for `sample`, `eval` and `eval+sample`. Per-hit lines give the median
//! of 5 timed runs and, as `best_ns_per_hit` / `best_samples_per_s`, the fastest of them (on a
//! shared virtual machine other tenants' load slows a run and inflates its CPU time alike).

use std::hint::black_box;
use std::time::Instant;

use multifilm::kernel::{Isa, Model};
use multifilm::{Coating, Layer, Material, Response, Stack};
use multifilm::{KernelOptions, Response32};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn teapot() -> Stack {
    multifilm::paper::teapot_constant().unwrap()
}

/// A fixed seeded 30-layer stack: dielectrics n ∈ [1.3, 2.5] (every fifth weakly absorbing,
/// k ∈ [0, 0.05]), 20..300 nm each, on glass (1.52).
fn random30() -> Stack {
    let mut rng = ChaCha8Rng::seed_from_u64(30);
    let layers = (0..30)
        .map(|i| {
            let n = rng.gen_range(1.3..2.5);
            let k = if i % 5 == 4 {
                rng.gen_range(0.0..0.05)
            } else {
                0.0
            };
            Layer::new(
                Material::constant(n, k).unwrap(),
                rng.gen_range(20.0..300.0),
            )
        })
        .collect();
    Stack::with_ambient_index(1.0, layers, Material::constant(1.52, 0.0).unwrap()).unwrap()
}

fn grid(angles: usize, step_deg: f64, waves: usize, step_nm: f64) -> (Vec<f64>, Vec<f64>) {
    let cos = (0..angles)
        .map(|i| multifilm::cos_from_degrees(i as f64 * step_deg))
        .collect();
    let wl = (0..waves).map(|i| 380.0 + i as f64 * step_nm).collect();
    (cos, wl)
}

/// Seconds this thread has spent on a CPU (Linux `/proc/thread-self/schedstat`), if available.
fn thread_cpu_s() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// CPU seconds of the whole process (all threads), from `/proc/self/stat` (clock ticks of 10 ms).
fn process_cpu_s() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/self/stat").ok()?;
    let after = &text[text.rfind(')')? + 2..];
    let f: Vec<&str> = after.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// Timings of one workload: medians over runs of wall-clock seconds per call (with min and max)
/// and of this thread's CPU seconds per call (which excludes time other processes of a shared
/// machine took from it; meaningful for single-threaded runs).
struct Timing {
    wall: (f64, f64, f64),
    cpu: Option<f64>,
    /// Process CPU time / wall time over all runs (≈ threads when they all ran all the time).
    busy: Option<f64>,
    /// Process CPU seconds (all threads) per call, over all runs.
    process_cpu: Option<f64>,
}

fn median(mut v: Vec<f64>) -> (f64, f64, f64) {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    (v[v.len() / 2], v[0], v[v.len() - 1])
}

/// Runs `f` in `runs` timed batches of calls, each lasting at least `min_s` seconds.
fn time(mut f: impl FnMut(), runs: usize, min_s: f64) -> Timing {
    f();
    let mut wall = Vec::with_capacity(runs);
    let mut cpu = Vec::with_capacity(runs);
    let (all0, p0) = (Instant::now(), process_cpu_s());
    let mut total_calls = 0u64;
    for _ in 0..runs {
        let start = Instant::now();
        let cpu0 = thread_cpu_s();
        let mut calls = 0u64;
        while start.elapsed().as_secs_f64() < min_s {
            f();
            calls += 1;
        }
        wall.push(start.elapsed().as_secs_f64() / calls as f64);
        total_calls += calls;
        if let (Some(a), Some(b)) = (cpu0, thread_cpu_s()) {
            cpu.push((b - a) / calls as f64);
        }
    }
    let p1 = process_cpu_s();
    let busy = match (p0, p1) {
        (Some(a), Some(b)) => Some((b - a) / all0.elapsed().as_secs_f64()),
        _ => None,
    };
    let process_cpu = match (p0, p1) {
        (Some(a), Some(b)) => Some((b - a) / total_calls as f64),
        _ => None,
    };
    Timing {
        wall: median(wall),
        cpu: (cpu.len() == runs).then(|| median(cpu).0),
        busy,
        process_cpu,
    }
}

struct Workload {
    name: &'static str,
    stack: Stack,
    cos: Vec<f64>,
    wl: Vec<f64>,
}

fn line(w: &Workload, precision: &str, threads: usize, path: Option<&str>, t: Timing) {
    let samples = (w.cos.len() * w.wl.len()) as f64;
    let layers = w.stack.layers().len() as f64;
    let sps = samples / t.wall.0;
    let path = path.map_or(String::new(), |p| format!(",\"path\":\"{p}\""));
    let cpu = match t.cpu {
        Some(c) if threads == 1 => format!(
            ",\"cpu_samples_per_s\":{:.0},\"cpu_ns_per_sample_layer\":{:.3}",
            samples / c,
            1e9 * c / samples / layers
        ),
        _ => match (t.busy, t.process_cpu) {
            (Some(b), Some(c)) => format!(
                ",\"cpu_busy\":{b:.2},\"samples_per_cpu_s\":{:.0}",
                samples / c
            ),
            _ => String::new(),
        },
    };
    println!(
        "{{\"workload\":\"{}\",\"precision\":\"{precision}\",\"threads\":{threads}{path},\"samples_per_s\":{:.0},\"ns_per_sample_layer\":{:.3},\"spread_samples_per_s\":[{:.0},{:.0}]{cpu}}}",
        w.name,
        sps,
        1e9 / sps / layers,
        samples / t.wall.2,
        samples / t.wall.1,
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let paths = args.iter().any(|a| a == "--paths");
    let only = args
        .iter()
        .position(|a| a == "--only")
        .and_then(|i| args.get(i + 1).cloned());
    let runs = 9;
    let min_s = 0.15;
    let workloads = [
        {
            let (cos, wl) = grid(90, 1.0, 81, 5.0);
            Workload {
                name: "teapot-90x81",
                stack: teapot(),
                cos,
                wl,
            }
        },
        {
            let (cos, wl) = grid(900, 0.1, 401, 1.0);
            Workload {
                name: "teapot-900x401",
                stack: teapot(),
                cos,
                wl,
            }
        },
        {
            let (cos, wl) = grid(90, 1.0, 81, 5.0);
            Workload {
                name: "random30-90x81",
                stack: random30(),
                cos,
                wl,
            }
        },
    ];
    #[cfg(feature = "rayon")]
    let cores = rayon::current_num_threads();
    for w in &workloads {
        if only
            .as_ref()
            .is_some_and(|o| !w.name.starts_with(o.as_str()))
        {
            continue;
        }
        let plan = w.stack.plan(&w.wl).unwrap();
        let n = w.cos.len() * w.wl.len();
        let cos32: Vec<f32> = w.cos.iter().map(|&c| c as f32).collect();
        let mut out = vec![Response::default(); n];
        let mut out32 = vec![Response32::default(); n];
        line(
            w,
            "f64",
            1,
            None,
            time(
                || plan.evaluate_into(black_box(&w.cos), &mut out),
                runs,
                min_s,
            ),
        );
        black_box(&out);
        #[cfg(feature = "rayon")]
        line(
            w,
            "f64",
            cores,
            None,
            time(
                || plan.par_evaluate_into(black_box(&w.cos), &mut out),
                runs,
                min_s,
            ),
        );
        line(
            w,
            "f32",
            1,
            None,
            time(
                || plan.evaluate_f32_into(black_box(&cos32), &mut out32),
                runs,
                min_s,
            ),
        );
        #[cfg(feature = "rayon")]
        line(
            w,
            "f32",
            cores,
            None,
            time(
                || plan.par_evaluate_f32_into(black_box(&cos32), &mut out32),
                runs,
                min_s,
            ),
        );
        black_box(&out32);
        if paths {
            let samples = plan.samples();
            line(
                w,
                "f64",
                1,
                Some("scalar"),
                time(
                    || {
                        for (s, row) in samples.iter().zip(out.chunks_exact_mut(w.cos.len())) {
                            for (&c, o) in w.cos.iter().zip(row.iter_mut()) {
                                *o = s.evaluate(black_box(c));
                            }
                        }
                    },
                    runs.min(5),
                    min_s,
                ),
            );
            for isa in Isa::available() {
                let opt = KernelOptions {
                    isa,
                    model: Model::Minimal,
                };
                line(
                    w,
                    "f64",
                    1,
                    Some(isa.name()),
                    time(
                        || plan.evaluate_with(&w.cos, &mut out, &opt).unwrap(),
                        runs,
                        min_s,
                    ),
                );
                line(
                    w,
                    "f32",
                    1,
                    Some(isa.name()),
                    time(
                        || plan.evaluate_f32_with(&cos32, &mut out32, &opt).unwrap(),
                        runs,
                        min_s,
                    ),
                );
                let mut r = vec![multifilm::Polarized::<f64>::default(); n];
                let r_only = format!("{}/R-only", isa.name());
                line(
                    w,
                    "f64",
                    1,
                    Some(&r_only),
                    time(
                        || plan.reflectance_with(&w.cos, &mut r, &opt).unwrap(),
                        runs,
                        min_s,
                    ),
                );
            }
        }
    }
    per_hit(only.as_deref(), runs, min_s);
    bsdf_hits(only.as_deref(), runs, min_s);
}

/// 10⁶ random hits on the Teapot (measured Ag and Al): each a random cos θ and a hero set of 4
/// (λ₀ uniform in 360–830 nm, then λ₀ + k·117.5 nm wrapped), or 10⁶ random (cos θ, λ) pairs.
const HITS: usize = 1_000_000;

fn hit_line(name: &str, precision: &str, quantity: &str, field: &str, per: f64, t: Timing) {
    // The median run, and the fastest run (`best_`: the figure least disturbed by other
    // tenants of a shared machine, whose load also inflates this thread's CPU time).
    let (value, best, cpu) = if field == "ns_per_hit" {
        let ns = |s: f64| 1e9 * s / per;
        (ns(t.wall.0), ns(t.wall.1), t.cpu.map(ns))
    } else {
        let rate = |s: f64| per / s;
        (rate(t.wall.0), rate(t.wall.1), t.cpu.map(rate))
    };
    let cpu = cpu.map_or(String::new(), |c| format!(",\"cpu_{field}\":{c:.1}"));
    println!(
        "{{\"workload\":\"{name}\",\"precision\":\"{precision}\",\"threads\":1,\"quantity\":\"{quantity}\",\"{field}\":{value:.1},\"best_{field}\":{best:.1}{cpu}}}"
    );
}

fn per_hit(only: Option<&str>, runs: usize, min_s: f64) {
    let wanted = |name: &str| only.is_none_or(|o| name.starts_with(o));
    let coating = Coating::new(&multifilm::paper::teapot().unwrap()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let cos: Vec<f64> = (0..HITS).map(|_| rng.gen_range(0.0..1.0)).collect();
    let hero: Vec<[f64; 4]> = (0..HITS)
        .map(|_| {
            let l0 = rng.gen_range(360.0..830.0);
            core::array::from_fn(|k| 360.0 + (l0 - 360.0 + k as f64 * 117.5) % 470.0)
        })
        .collect();
    let (runs, min_s) = (runs.min(5), min_s.min(0.05));
    if wanted("teapot-hero4-random") {
        let name = "teapot-hero4-random";
        let mut r = [0.0; 4];
        let t = time(
            || {
                for (c, w) in cos.iter().zip(&hero) {
                    coating.reflectance(black_box(*c), w, &mut r);
                    black_box(&r);
                }
            },
            runs,
            min_s,
        );
        hit_line(name, "f64", "R", "ns_per_hit", HITS as f64, t);
        let mut full = [Response::default(); 4];
        let t = time(
            || {
                for (c, w) in cos.iter().zip(&hero) {
                    coating.evaluate(black_box(*c), w, &mut full);
                    black_box(&full);
                }
            },
            runs,
            min_s,
        );
        hit_line(name, "f64", "full", "ns_per_hit", HITS as f64, t);
        let cos32: Vec<f32> = cos.iter().map(|&c| c as f32).collect();
        let hero32: Vec<[f32; 4]> = hero.iter().map(|h| h.map(|w| w as f32)).collect();
        let mut r32 = [0.0f32; 4];
        let t = time(
            || {
                for (c, w) in cos32.iter().zip(&hero32) {
                    coating.reflectance_f32(black_box(*c), w, &mut r32);
                    black_box(&r32);
                }
            },
            runs,
            min_s,
        );
        hit_line(name, "f32", "R", "ns_per_hit", HITS as f64, t);
        let mut full32 = [Response32::default(); 4];
        let t = time(
            || {
                for (c, w) in cos32.iter().zip(&hero32) {
                    coating.evaluate_f32(black_box(*c), w, &mut full32);
                    black_box(&full32);
                }
            },
            runs,
            min_s,
        );
        hit_line(name, "f32", "full", "ns_per_hit", HITS as f64, t);
    }
    if wanted("teapot-hero4-batch") {
        // The same hits in one call (`Coating::*_hits*`): a wavefront renderer's batch.
        let name = "teapot-hero4-batch";
        let mut r = vec![[0.0; 4]; HITS];
        let t = time(
            || coating.reflectance_hits(black_box(&cos), &hero, &mut r),
            runs,
            min_s,
        );
        hit_line(name, "f64", "R", "ns_per_hit", HITS as f64, t);
        let mut full = vec![[Response::default(); 4]; HITS];
        let t = time(
            || coating.evaluate_hits(black_box(&cos), &hero, &mut full),
            runs,
            min_s,
        );
        hit_line(name, "f64", "full", "ns_per_hit", HITS as f64, t);
        let cos32: Vec<f32> = cos.iter().map(|&c| c as f32).collect();
        let hero32: Vec<[f32; 4]> = hero.iter().map(|h| h.map(|w| w as f32)).collect();
        let mut r32 = vec![[0.0f32; 4]; HITS];
        let t = time(
            || coating.reflectance_hits_f32(black_box(&cos32), &hero32, &mut r32),
            runs,
            min_s,
        );
        hit_line(name, "f32", "R", "ns_per_hit", HITS as f64, t);
        let mut full32 = vec![[Response32::default(); 4]; HITS];
        let t = time(
            || coating.evaluate_hits_f32(black_box(&cos32), &hero32, &mut full32),
            runs,
            min_s,
        );
        hit_line(name, "f32", "full", "ns_per_hit", HITS as f64, t);
    }
    if wanted("pairs-random") {
        let name = "pairs-random";
        let wl: Vec<f64> = hero.iter().map(|h| h[0]).collect();
        let mut r = vec![0.0; HITS];
        let t = time(
            || coating.reflectance_pairs(black_box(&cos), &wl, &mut r),
            runs,
            min_s,
        );
        hit_line(name, "f64", "R", "samples_per_s", HITS as f64, t);
        let mut full = vec![Response::default(); HITS];
        let t = time(
            || coating.evaluate_pairs(black_box(&cos), &wl, &mut full),
            runs,
            min_s,
        );
        hit_line(name, "f64", "full", "samples_per_s", HITS as f64, t);
        let cos32: Vec<f32> = cos.iter().map(|&c| c as f32).collect();
        let wl32: Vec<f32> = wl.iter().map(|&w| w as f32).collect();
        let mut r32 = vec![0.0f32; HITS];
        let t = time(
            || coating.reflectance_pairs_f32(black_box(&cos32), &wl32, &mut r32),
            runs,
            min_s,
        );
        hit_line(name, "f32", "R", "samples_per_s", HITS as f64, t);
        let mut full32 = vec![Response32::default(); HITS];
        let t = time(
            || coating.evaluate_pairs_f32(black_box(&cos32), &wl32, &mut full32),
            runs,
            min_s,
        );
        hit_line(name, "f32", "full", "samples_per_s", HITS as f64, t);
    }
}

/// One BSDF hit of the `bsdf-*-hero4` workloads.
struct BsdfHit {
    wo: [f64; 3],
    wi: [f64; 3],
    u: [f64; 3],
    hero: [f64; 4],
}

fn upper_hemisphere(rng: &mut ChaCha8Rng) -> [f64; 3] {
    let z: f64 = rng.gen_range(0.0..1.0);
    let phi = rng.gen_range(0.0..std::f64::consts::TAU);
    let s = (1.0 - z * z).sqrt();
    [s * phi.cos(), s * phi.sin(), z]
}

/// The BSDF models timed per hit, by workload name (a model is one line here): the smooth film
/// on the Teapot (direct, and through tables of tolerance 10⁻² and 10⁻³), GGX (α = 0.3) with the Teapot as its Fresnel term directly and through the
/// default spectral table, and the paper's rough Teapot (σ₀ = 50 nm, τ = 300 nm, Fig. 9(b)) in
/// the fast and the exact mode.
fn bsdf_models(
    wanted: &dyn Fn(&str) -> bool,
) -> Vec<(&'static str, Box<dyn multifilm::bsdf::Bsdf>)> {
    use multifilm::bsdf::Bsdf;
    use multifilm::bsdf::he_torrance::{HeTorranceFilm, Mode};
    use multifilm::bsdf::microfacet::{FresnelSource, MicrofacetFilm};
    use multifilm::bsdf::smooth::SmoothFilm;
    use multifilm::table::{SpectralTable, TableSpec};
    let teapot = multifilm::paper::teapot().unwrap();
    let rough = multifilm::paper::roughened(teapot.clone()).unwrap();
    type Build<'a> = Box<dyn Fn() -> Box<dyn Bsdf> + 'a>;
    let models: Vec<(&'static str, Build)> = vec![
        (
            "bsdf-smooth-hero4",
            Box::new(|| Box::new(SmoothFilm::new(&teapot).unwrap())),
        ),
        (
            "bsdf-smooth-table-hero4",
            Box::new(|| smooth_table(&teapot, "bsdf-smooth-table-hero4", None)),
        ),
        (
            "bsdf-smooth-table1e-3-hero4",
            Box::new(|| smooth_table(&teapot, "bsdf-smooth-table1e-3-hero4", Some(1e-3))),
        ),
        (
            "bsdf-microfacet-hero4",
            Box::new(|| Box::new(MicrofacetFilm::new(&teapot, 0.3).unwrap())),
        ),
        (
            "bsdf-microfacet-table-hero4",
            Box::new(|| {
                let table: SpectralTable =
                    SpectralTable::build(&teapot, &TableSpec::reflectance()).unwrap();
                let fresnel = FresnelSource::spectral(table).unwrap();
                Box::new(MicrofacetFilm::with_fresnel(fresnel, 0.3).unwrap())
            }),
        ),
        (
            "bsdf-he-torrance-hero4",
            Box::new(|| Box::new(HeTorranceFilm::new(&rough, Mode::Fast).unwrap())),
        ),
        (
            "bsdf-he-torrance-exact-hero4",
            Box::new(|| Box::new(HeTorranceFilm::new(&rough, Mode::Exact).unwrap())),
        ),
    ];
    models
        .into_iter()
        .filter(|(name, _)| wanted(name))
        .map(|(name, build)| (name, build()))
        .collect()
}

/// The smooth film with R tables (the default tolerance, or `tolerance`); prints the tables'
/// error from their build reports.
fn smooth_table(
    stack: &Stack,
    name: &str,
    tolerance: Option<f64>,
) -> Box<dyn multifilm::bsdf::Bsdf> {
    use multifilm::bsdf::smooth::SmoothFilm;
    use multifilm::table::TableSpec;
    let spec = match tolerance {
        Some(t) => TableSpec::reflectance().with_tolerance(t),
        None => TableSpec::reflectance(),
    };
    let film = SmoothFilm::new(stack).unwrap().with_table(&spec).unwrap();
    eprintln!(
        "{name}: table error {:.2e} (build report)",
        film.table_max_error().unwrap_or(f64::NAN)
    );
    Box::new(film)
}

fn bsdf_hits(only: Option<&str>, runs: usize, min_s: f64) {
    use multifilm::bsdf::Hit;
    let wanted = |name: &str| only.is_none_or(|o| name.starts_with(o));
    let models = bsdf_models(&wanted);
    if models.is_empty() {
        return;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let hits: Vec<BsdfHit> = (0..HITS)
        .map(|_| {
            let l0 = rng.gen_range(360.0..830.0);
            BsdfHit {
                wo: upper_hemisphere(&mut rng),
                wi: upper_hemisphere(&mut rng),
                u: [rng.r#gen(), rng.r#gen(), rng.r#gen()],
                hero: core::array::from_fn(|k| 360.0 + (l0 - 360.0 + k as f64 * 117.5) % 470.0),
            }
        })
        .collect();
    let (runs, min_s) = (runs.min(5), min_s.min(0.05));
    for (name, bsdf) in &models {
        // The exact rough mode costs microseconds per hit: 10⁵ of the hits.
        let hits = &hits[..if name.contains("exact") {
            HITS / 10
        } else {
            HITS
        }];
        let per = hits.len() as f64;
        let bsdf = bsdf.as_ref();
        let mut f = [0.0; 4];
        let sample = || {
            let mut f = [0.0; 4];
            for h in hits {
                let s = bsdf.sample(&Hit::new(&h.hero), black_box(h.wo), h.u, &mut f);
                black_box((&s, &f));
            }
        };
        hit_line(
            name,
            "f64",
            "sample",
            "ns_per_hit",
            per,
            time(sample, runs, min_s),
        );
        let eval = || {
            let mut f = [0.0; 4];
            for h in hits {
                let hit = Hit::new(&h.hero);
                bsdf.eval(&hit, black_box(h.wo), h.wi, &mut f);
                black_box((bsdf.pdf(&hit, h.wo, h.wi), &f));
            }
        };
        hit_line(
            name,
            "f64",
            "eval",
            "ns_per_hit",
            per,
            time(eval, runs, min_s),
        );
        let both = || {
            for h in hits {
                let hit = Hit::new(&h.hero);
                bsdf.eval(&hit, black_box(h.wo), h.wi, &mut f);
                black_box((bsdf.pdf(&hit, h.wo, h.wi), &f));
                let s = bsdf.sample(&hit, h.wo, h.u, &mut f);
                black_box((&s, &f));
            }
        };
        hit_line(
            name,
            "f64",
            "eval+sample",
            "ns_per_hit",
            per,
            time(both, runs, min_s),
        );
    }
}
