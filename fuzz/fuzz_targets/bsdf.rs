//! The BSDFs of issue 14 (`multifilm::bsdf`: `SmoothFilm`, `HeTorranceFilm` in both modes,
//! `MicrofacetFilm` with and without multiple scattering) through every call of the `Bsdf` trait,
//! from arbitrary directions (NaN, ±∞, zero, subnormal, below the surface), hero wavelengths
//! (NaN, ±∞, out of range), thickness scales and random numbers in [0, 1). Most executions use
//! films built once (so the search spends its time on the directions); one in eight builds the
//! film from an arbitrary stack over a narrow range: smooth or GGX (1 in 16 of those with the
//! multiple-scattering lobe), and a rough film in 1 of 96, of σ₀ ≤ 1e-5 nm and τ ≤ 30 nm and
//! ≤ λ/(2π n) (its seed tables grow with kσ₀ and kτ: ~50 ms in release at σ₀ = 50, τ = 300 nm
//! even over a narrow range; the fixed films cover that roughness).
//!
//! Checked (`multifilm_fuzz::bsdf`'s contract): f ≥ 0 and pdf ≥ 0, both finite, from `eval`,
//! `pdf`, `sample` and `deltas`; a sampled direction of unit length, on ωo's side for a
//! reflection lobe and on the other for a transmission; a delta sample's pdf (its selection
//! probability) ≤ 1; no sample means f zeroed; a continuous sample's pdf and f equal `pdf` and
//! `eval` at its direction; the delta directions of `deltas` of unit length on their sides.
#![no_main]

use std::sync::OnceLock;

use arbitrary::{Result, Unstructured};
use libfuzzer_sys::fuzz_target;
use multifilm::bsdf::he_torrance::{HeTorranceFilm, Mode};
use multifilm::bsdf::microfacet::{FresnelSource, MicrofacetFilm};
use multifilm::bsdf::smooth::{SmoothFilm, SmoothOptions, SubstrateRule};
use multifilm::bsdf::{Bsdf, Hit, Lobe, Transport, Vec3, unit};
use multifilm::{Coating, Layer, Material, Roughness, Stack};
use multifilm_fuzz::bsdf::{Hemisphere, bsdf_value, sampled_direction};
use multifilm_fuzz::{chance, num};

type Film = Box<dyn Bsdf + Send + Sync>;

fn constant(n: f64, k: f64) -> Material {
    Material::constant(n, k).unwrap()
}

/// The films built once: transparent and opaque smooth films, the rough film in both modes, GGX
/// with and without the multiple-scattering lobe.
fn fixed() -> &'static [(&'static str, Film)] {
    static FILMS: OnceLock<Vec<(&'static str, Film)>> = OnceLock::new();
    FILMS.get_or_init(|| {
        let film = |sub: Material| {
            Stack::with_ambient_index(1.0, vec![Layer::new(constant(1.38, 0.0), 320.0)], sub)
                .unwrap()
        };
        let glass = film(constant(1.52, 0.0));
        let metal = film(constant(1.0, 6.9));
        let rough = Stack::with_ambient_index(
            1.0,
            vec![
                Layer::new(constant(1.4, 0.0), 1000.0),
                Layer::new(constant(0.05, 3.3), 5.0),
                Layer::new(constant(1.4, 0.0), 1000.0),
            ],
            constant(1.0, 6.9),
        )
        .unwrap()
        .with_roughness(
            Roughness::new(50.0, 300.0)
                .unwrap()
                .with_uniform_diffuse_albedo(0.1)
                .unwrap(),
        )
        .unwrap();
        let importance = SmoothOptions {
            transport: Transport::Importance,
            ..SmoothOptions::default()
        };
        vec![
            (
                "smooth glass",
                Box::new(SmoothFilm::new(&glass).unwrap()) as Film,
            ),
            (
                "smooth glass, importance",
                Box::new(SmoothFilm::with_options(&glass, importance).unwrap()),
            ),
            ("smooth metal", Box::new(SmoothFilm::new(&metal).unwrap())),
            (
                "rough exact",
                Box::new(HeTorranceFilm::new(&rough, Mode::Exact).unwrap()),
            ),
            (
                "rough fast",
                Box::new(HeTorranceFilm::new(&rough, Mode::Fast).unwrap()),
            ),
            (
                "ggx 0.3",
                Box::new(MicrofacetFilm::new(&metal, 0.3).unwrap()),
            ),
            (
                "ggx 0.6 multiple",
                Box::new(
                    MicrofacetFilm::new(&glass, 0.6)
                        .unwrap()
                        .with_multiple_scattering(true),
                ),
            ),
        ]
    })
}

fn index(u: &mut Unstructured<'_>) -> Result<(f64, f64)> {
    let n = num(u, 0.05, 4.0)?;
    let k = if chance(u, 1, 2)? {
        0.0
    } else {
        num(u, 0.0, 8.0)?
    };
    Ok((n, k))
}

/// A film from an arbitrary stack over a narrow range, or `None` where construction is refused
/// (a clear `Error`, the documented outcome for such inputs).
fn arbitrary_film(u: &mut Unstructured<'_>) -> Result<Option<Film>> {
    let mut layers = Vec::new();
    // The largest index of the stack (bounds the rough seed's wavenumber k = 2π n_N/λ).
    let mut n_max: f64 = 1.6;
    for _ in 0..u.int_in_range(0usize..=3)? {
        let (n, k) = index(u)?;
        n_max = n_max.max(n);
        let Ok(m) = Material::constant(n, k) else {
            return Ok(None);
        };
        layers.push(Layer::new(m, num(u, 0.0, 2000.0)?));
    }
    let (n, k) = index(u)?;
    let Ok(sub) = Material::constant(n, k) else {
        return Ok(None);
    };
    let ambient = num(u, 1.0, 1.6)?;
    n_max = n_max.max(ambient);
    let Ok(stack) = Stack::with_ambient_index(ambient, layers, sub) else {
        return Ok(None);
    };
    let lo = num(u, 300.0, 900.0)?;
    let hi = lo + num(u, 0.0, 4.0)?;
    // A rough film's construction costs ~50 ms in release (its seed tables; several times that in
    // this build) against ~1 ms for the other films: it is drawn in 1 of 32 arbitrary films (the
    // others stay cheap), so that the queries keep most of the executions.
    let kind = match u.int_in_range(0u8..=2)? {
        1 if !chance(u, 1, 32)? => 2,
        k => k,
    };
    Ok(match kind {
        0 => {
            let options = SmoothOptions {
                range_nm: (lo, hi),
                transport: if chance(u, 1, 2)? {
                    Transport::Radiance
                } else {
                    Transport::Importance
                },
                substrate: if chance(u, 1, 4)? {
                    SubstrateRule::Opaque
                } else {
                    SubstrateRule::TransparentBelowK(num(u, 0.0, 1e-3)?)
                },
            };
            SmoothFilm::with_options(&stack, options)
                .ok()
                .map(|f| Box::new(f) as Film)
        }
        1 => {
            // σ₀ ≤ 1e-5 nm and τ ≤ 30 nm keep the seed's series table to a few nodes: its ln g axis
            // runs from e⁻²⁵ to (2kσ₀)² in steps of 0.06 (362 nodes at σ₀ = 5 nm) and its √A axis
            // to kτ, each node a Poisson series; at σ₀ ≤ 5 nm builds still took ~30 ms here and the
            // target ran at 17–55 exec/s. Rough films at real roughness are the fixed films'
            // (σ₀ = 50, τ = 300 nm, both modes); arbitrary roughness is the `rough` target's
            // (RoughSample). `num` also draws up to 1000× its range and any bit pattern: capped
            // above, while the negative and non-finite values `Roughness::new` refuses stay.
            // τ is also capped at λ/(2π n_max), so that kτ ≤ 1: the √A axis grows as kτ/0.03 (to
            // 2,048 nodes), and the corpus had filled with films of a high-index layer (n ~ 10³
            // from `num`'s wide draws: 10⁵ series nodes, ~1 s a build here).
            let capped = |x: f64, hi: f64| if x > hi { hi } else { x };
            let tau_max = (lo / (core::f64::consts::TAU * n_max)).clamp(1e-3, 30.0);
            let tau_max = if tau_max.is_nan() { 30.0 } else { tau_max };
            let roughness = Roughness::new(
                capped(num(u, 0.0, 1e-5)?, 1e-5),
                capped(num(u, 1.0, 30.0)?, tau_max),
            )
            .and_then(|r| r.with_uniform_diffuse_albedo(num(u, 0.0, 1.0).unwrap_or(0.0)));
            let Ok(stack) = roughness.and_then(|r| stack.with_roughness(r)) else {
                return Ok(None);
            };
            let mode = if chance(u, 1, 2)? {
                Mode::Exact
            } else {
                Mode::Fast
            };
            HeTorranceFilm::with_range_nm(&stack, mode, lo, hi)
                .ok()
                .map(|f| Box::new(f) as Film)
        }
        _ => {
            let Ok(coating) = Coating::with_range_nm(&stack, lo, hi) else {
                return Ok(None);
            };
            // The multiple-scattering lobe's albedo tables cost ~8 ms in release: 1 in 16.
            let multiple = chance(u, 1, 16)?;
            MicrofacetFilm::with_fresnel(FresnelSource::from_coating(coating), num(u, 1e-3, 1.0)?)
                .ok()
                .map(|f| Box::new(f.with_multiple_scattering(multiple)) as Film)
        }
    })
}

fn direction(u: &mut Unstructured<'_>) -> Result<Vec3> {
    Ok(if chance(u, 1, 8)? {
        [num(u, -1.0, 1.0)?, num(u, -1.0, 1.0)?, num(u, -1.0, 1.0)?]
    } else {
        // Mostly above the surface, with grazing and near-normal directions.
        let z = multifilm_fuzz::cosine(u)?;
        let phi = 2.0 * std::f64::consts::PI * multifilm_fuzz::unit(u)?;
        let r = ((1.0 - z) * (1.0 + z)).max(0.0).sqrt();
        let sign = if chance(u, 1, 6)? { -1.0 } else { 1.0 };
        [r * phi.cos(), r * phi.sin(), sign * z]
    })
}

/// A random number in [0, 1).
fn random(u: &mut Unstructured<'_>) -> Result<f64> {
    Ok(multifilm_fuzz::unit(u)?.min(1.0 - f64::EPSILON / 2.0))
}

/// The side of the surface a sample of `lobe` must lie on, for ωo on `wo_z`'s side.
fn side(lobe: Lobe, wo_z: f64) -> Hemisphere {
    let above = wo_z >= 0.0;
    match (lobe, above) {
        (Lobe::DeltaTransmission, true) | (Lobe::DeltaReflection | Lobe::Reflection, false) => {
            Hemisphere::Below
        }
        (Lobe::DeltaTransmission, false) | (Lobe::DeltaReflection | Lobe::Reflection, true) => {
            Hemisphere::Above
        }
        _ => Hemisphere::Either,
    }
}

/// `a` and `b` equal to 1e-9 relative (or both below 1e-300).
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()) || a.abs().max(b.abs()) < 1e-300
}

fn check(name: &str, film: &dyn Bsdf, u: &mut Unstructured<'_>) -> Result<()> {
    let (lo, hi) = film.range_nm();
    let n = u.int_in_range(1usize..=6)?;
    let wavelengths: Vec<f64> = (0..n).map(|_| num(u, lo, hi)).collect::<Result<_>>()?;
    let scale = if chance(u, 3, 4)? {
        1.0
    } else {
        num(u, 0.0, 3.0)?
    };
    let hit = Hit::new(&wavelengths).with_thickness_scale(scale);
    let mut f = vec![0.0; n];
    let mut g = vec![0.0; n];
    for _ in 0..u.int_in_range(1usize..=4)? {
        let wo = direction(u)?;
        let wi = direction(u)?;
        let what = format!("{name}: {wavelengths:?} × {scale:e}, ωo {wo:?}");
        film.eval(&hit, wo, wi, &mut f);
        let pdf = film.pdf(&hit, wo, wi);
        for &x in &f {
            bsdf_value(x, pdf, &format!("{what}: eval/pdf at ωi {wi:?}"));
        }
        let rnd = [random(u)?, random(u)?, random(u)?];
        let what_s = format!("{what}: sample {rnd:?}");
        match film.sample(&hit, wo, rnd, &mut f) {
            None => assert!(f.iter().all(|&x| x == 0.0), "{what_s}: no sample, f {f:?}"),
            Some(s) => {
                let wo_z = unit(wo).map_or(1.0, |w| w[2]);
                sampled_direction(s.wi, side(s.lobe, wo_z), &format!("{what_s}: {s:?}"));
                for &x in &f {
                    bsdf_value(x, s.pdf, &format!("{what_s}: {s:?}"));
                }
                if s.is_delta() {
                    assert!(s.pdf <= 1.0, "{what_s}: delta selection probability {s:?}");
                } else {
                    let pdf = film.pdf(&hit, wo, s.wi);
                    assert!(close(pdf, s.pdf), "{what_s}: {s:?} but pdf() = {pdf:e}");
                    film.eval(&hit, wo, s.wi, &mut g);
                    for (a, b) in f.iter().zip(&g) {
                        assert!(close(*a, *b), "{what_s}: {s:?} f {f:?} but eval {g:?}");
                    }
                }
            }
        }
        let d = film.deltas(&hit, wo, &mut f, &mut g);
        for (&r, &t) in f.iter().zip(&g) {
            bsdf_value(r, 0.0, &format!("{what}: delta reflection weight"));
            bsdf_value(t, 0.0, &format!("{what}: delta transmission weight"));
        }
        let wo_z = unit(wo).map_or(1.0, |w| w[2]);
        if let Some(w) = d.reflection {
            let side = side(Lobe::DeltaReflection, wo_z);
            sampled_direction(w, side, &format!("{what}: delta reflection"));
        }
        if let Some(w) = d.transmission {
            let side = side(Lobe::DeltaTransmission, wo_z);
            sampled_direction(w, side, &format!("{what}: delta transmission"));
        }
    }
    Ok(())
}

fn run(data: &[u8]) -> Result<()> {
    let mut u = Unstructured::new(data);
    if chance(&mut u, 1, 8)? {
        if let Some(film) = arbitrary_film(&mut u)? {
            check("arbitrary", film.as_ref(), &mut u)?;
        }
    } else {
        let films = fixed();
        let (name, film) = &films[u.choose_index(films.len())?];
        check(name, film.as_ref(), &mut u)?;
    }
    Ok(())
}

fuzz_target!(|data: &[u8]| {
    let _ = run(data);
});
