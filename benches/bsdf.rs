//! Criterion benchmarks of the BSDFs of `multifilm::bsdf` per hit (4 hero wavelengths, f64): 1024
//! random hits per iteration (ωo cos θ uniform in [0, 1), φ uniform; random sample numbers and ωi;
//! λ₀ uniform in 360–830 nm, then +117.5 nm wrapped), reported per hit.
//!
//! Models: the smooth film on the Teapot (measured Ag, Al) and on glass, GGX α = 0.3 on the
//! Teapot (direct Fresnel), the rough Teapot of Fig. 9(b) in the fast He–Torrance mode.
//!
//! `cargo bench --bench bsdf -- --warm-up-time 1 --measurement-time 3 smooth`

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use multifilm::bsdf::smooth::SmoothFilm;
use multifilm::bsdf::{Bsdf, Hit};
use multifilm::{Layer, Material, Stack};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const HITS: usize = 1024;

struct Hits {
    wo: Vec<[f64; 3]>,
    wi: Vec<[f64; 3]>,
    u: Vec<[f64; 3]>,
    hero: Vec<[f64; 4]>,
}

fn hemisphere(rng: &mut ChaCha8Rng) -> [f64; 3] {
    let z: f64 = rng.gen_range(0.0..1.0);
    let phi = rng.gen_range(0.0..std::f64::consts::TAU);
    let s = (1.0 - z * z).sqrt();
    [s * phi.cos(), s * phi.sin(), z]
}

fn hits() -> Hits {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let mut h = Hits {
        wo: vec![],
        wi: vec![],
        u: vec![],
        hero: vec![],
    };
    for _ in 0..HITS {
        h.wo.push(hemisphere(&mut rng));
        h.wi.push(hemisphere(&mut rng));
        h.u.push([rng.r#gen(), rng.r#gen(), rng.r#gen()]);
        let l0 = rng.gen_range(360.0..830.0);
        h.hero.push(core::array::from_fn(|k| {
            360.0 + (l0 - 360.0 + k as f64 * 117.5) % 470.0
        }));
    }
    h
}

/// `sample`, `eval` + `pdf`, both, and `deltas` of one model over the hits.
fn bench_model(c: &mut Criterion, name: &str, bsdf: &dyn Bsdf) {
    let h = hits();
    let mut g = c.benchmark_group(name);
    g.throughput(Throughput::Elements(HITS as u64));
    let mut f = [0.0; 4];
    g.bench_function("sample", |b| {
        b.iter(|| {
            for i in 0..HITS {
                let s = bsdf.sample(&Hit::new(&h.hero[i]), black_box(h.wo[i]), h.u[i], &mut f);
                black_box((&s, &f));
            }
        })
    });
    g.bench_function("eval+pdf", |b| {
        b.iter(|| {
            for i in 0..HITS {
                let hit = Hit::new(&h.hero[i]);
                bsdf.eval(&hit, black_box(h.wo[i]), h.wi[i], &mut f);
                black_box((bsdf.pdf(&hit, h.wo[i], h.wi[i]), &f));
            }
        })
    });
    g.bench_function("eval+sample", |b| {
        b.iter(|| {
            for i in 0..HITS {
                let hit = Hit::new(&h.hero[i]);
                bsdf.eval(&hit, black_box(h.wo[i]), h.wi[i], &mut f);
                black_box((bsdf.pdf(&hit, h.wo[i], h.wi[i]), &f));
                let s = bsdf.sample(&hit, h.wo[i], h.u[i], &mut f);
                black_box((&s, &f));
            }
        })
    });
    g.bench_function("deltas", |b| {
        let (mut kr, mut kt) = ([0.0; 4], [0.0; 4]);
        b.iter(|| {
            for i in 0..HITS {
                let d = bsdf.deltas(&Hit::new(&h.hero[i]), black_box(h.wo[i]), &mut kr, &mut kt);
                black_box((&d, &kr, &kt));
            }
        })
    });
    g.finish();
}

fn smooth(c: &mut Criterion) {
    // The Teapot with the library's measured Ag and Al (opaque: reflection only).
    let teapot = SmoothFilm::new(&multifilm::paper::teapot().unwrap()).unwrap();
    bench_model(c, "smooth-teapot", &teapot);
    // A 300 nm film (n = 1.4) on glass (n = 1.5): reflection and transmission.
    let glass = Stack::with_ambient_index(
        1.0,
        vec![Layer::new(Material::constant(1.4, 0.0).unwrap(), 300.0)],
        Material::constant(1.5, 0.0).unwrap(),
    )
    .unwrap();
    bench_model(c, "smooth-glass", &SmoothFilm::new(&glass).unwrap());
}

fn others(c: &mut Criterion) {
    use multifilm::bsdf::he_torrance::{HeTorranceFilm, Mode};
    use multifilm::bsdf::microfacet::MicrofacetFilm;
    let teapot = multifilm::paper::teapot().unwrap();
    // GGX α = 0.3 with the Teapot as its Fresnel term (direct).
    bench_model(
        c,
        "microfacet-teapot",
        &MicrofacetFilm::new(&teapot, 0.3).unwrap(),
    );
    // The rough Teapot of Fig. 9(b) (σ₀ = 50 nm, τ = 300 nm), fast mode.
    let rough = multifilm::paper::roughened(teapot).unwrap();
    bench_model(
        c,
        "he-torrance-fast-teapot",
        &HeTorranceFilm::new(&rough, Mode::Fast).unwrap(),
    );
}

mod group {
    #![allow(missing_docs)]
    use super::*;
    criterion_group!(benches, smooth, others);
}

criterion_main!(group::benches);
