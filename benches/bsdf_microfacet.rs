//! Criterion bench of the microfacet film (issue 14): one hit = `eval` + `sample` at 4 hero
//! wavelengths, f64, on the Teapot (the library's measured Ag and Al), GGX α = 0.3, over 1024
//! precomputed random hits (ωo, ωi, u, λ₀ uniform, hero set λ₀ + k·117.5 nm wrapped), per
//! Fresnel source and with the multiple-scattering lobe.
//!
//! `cargo bench --bench bsdf_microfacet -- --warm-up-time 1 --measurement-time 3`

#![allow(missing_docs)] // criterion_group! generates undocumented items

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use multifilm::bsdf::microfacet::{FresnelSource, MicrofacetFilm};
use multifilm::bsdf::{Bsdf, Hit, Vec3};
use multifilm::colour::{Illuminant, Observer, Sampling, StackColour};
use multifilm::table::{ColourTable, ColourTableSpec, SpectralTable, TableSpec};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const HITS: usize = 1024;
const ALPHA: f64 = 0.3;

struct Case {
    wo: Vec3,
    wi: Vec3,
    u: [f64; 3],
    hero: [f64; 4],
}

fn upper(rng: &mut ChaCha8Rng) -> Vec3 {
    let z: f64 = rng.gen_range(0.0..1.0);
    let phi: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
    let r = (1.0 - z * z).sqrt();
    [r * phi.cos(), r * phi.sin(), z]
}

fn cases() -> Vec<Case> {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    (0..HITS)
        .map(|_| {
            let l0: f64 = rng.gen_range(360.0..830.0);
            Case {
                wo: upper(&mut rng),
                wi: upper(&mut rng),
                u: [rng.r#gen(), rng.r#gen(), rng.r#gen()],
                hero: std::array::from_fn(|k| 360.0 + (l0 - 360.0 + k as f64 * 117.5) % 470.0),
            }
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let stack = multifilm::paper::teapot().unwrap();
    let table: SpectralTable = SpectralTable::build(&stack, &TableSpec::reflectance()).unwrap();
    let colour = StackColour::new(
        &stack,
        Illuminant::d65(),
        Observer::Cie1931,
        Sampling::Points(32),
    )
    .unwrap();
    let colour = ColourTable::build(&colour, &ColourTableSpec::recommended()).unwrap();
    let direct = MicrofacetFilm::new(&stack, ALPHA).unwrap();
    let spectral =
        MicrofacetFilm::with_fresnel(FresnelSource::spectral(table).unwrap(), ALPHA).unwrap();
    let rgb = MicrofacetFilm::with_fresnel(FresnelSource::colour(colour).unwrap(), ALPHA).unwrap();
    let films = [
        ("direct", direct.clone()),
        ("spectral-table", spectral.clone()),
        ("colour-table (3 channels)", rgb),
        (
            "spectral-table + multiple scattering",
            spectral.with_multiple_scattering(true),
        ),
        (
            "direct + multiple scattering",
            direct.with_multiple_scattering(true),
        ),
    ];
    let cases = cases();
    let mut group = c.benchmark_group("bsdf_microfacet");
    for (name, film) in &films {
        let channels = if name.starts_with("colour") { 3 } else { 4 };
        group.bench_function(format!("eval+sample hero4 {name}"), |b| {
            let mut i = 0;
            let mut f = [0.0; 4];
            b.iter(|| {
                let case = &cases[i % HITS];
                i += 1;
                let hit = Hit::new(&case.hero[..channels]);
                let f = &mut f[..channels];
                film.eval(&hit, black_box(case.wo), black_box(case.wi), f);
                let a = f[0];
                let s = film.sample(&hit, black_box(case.wo), black_box(case.u), f);
                black_box((a, s))
            })
        });
    }
    // The parts, on the spectral table.
    let film = &films[1].1;
    group.bench_function("eval hero4 spectral-table", |b| {
        let mut i = 0;
        let mut f = [0.0; 4];
        b.iter(|| {
            let case = &cases[i % HITS];
            i += 1;
            film.eval(
                &Hit::new(&case.hero),
                black_box(case.wo),
                black_box(case.wi),
                &mut f,
            );
            black_box(f[0])
        })
    });
    group.bench_function("sample hero4 spectral-table", |b| {
        let mut i = 0;
        let mut f = [0.0; 4];
        b.iter(|| {
            let case = &cases[i % HITS];
            i += 1;
            black_box(film.sample(&Hit::new(&case.hero), black_box(case.wo), case.u, &mut f))
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
