//! Recursive spectral ray tracing with the paper's illumination model.
//!
//! - Smooth film surfaces, Eq. 7: I_e(λ) = k_r(θ_i, λ) I_r(λ) + k_t(θ_i, λ) I_t(λ), tracing the
//!   reflected ray and, for a transparent substrate, the transmitted ray.
//! - Rough film surfaces, Eq. 8: I_e(λ) = k_r(θ_i, λ) I_r(λ) + Σ_m k_d(ω_l, ω_i, λ) cos θ_l L_m(λ),
//!   the sum over the point lights that are not in shadow.
//! - The backdrop (floor, walls) is Lambertian, lit by the same lamps with shadows plus a constant
//!   ambient term; rays that leave the scene see a graded sky.
//!
//! All radiances are relative to the lamps' spectrum (CIE F8): a lamp of intensity I at distance r
//! gives an irradiance I cos θ / r² in every bin, and the colour conversion multiplies by F8.

use crate::geometry::{Hit, Ray, Vec3};
use crate::optics::{BINS, SideOptics, Spectrum, bin_centre_nm};
use crate::scene::{Scene, Surface, Thickness};

/// Rays are traced to this depth: the primary ray is depth 0, so up to this many bounces follow it
/// (the paper's recursion; the issue asks for at least 5).
pub const MAX_DEPTH: u32 = 6;
/// Paths whose accumulated weight falls below this in every bin are not traced further.
pub const MIN_WEIGHT: f32 = 1e-3;
/// Offset of secondary ray origins along the normal, in scene units.
const EPSILON: f64 = 1e-6;

/// The nearest object hit by `ray` before `t_max`: the hit and the object's index.
pub fn intersect(scene: &Scene, ray: &Ray, t_max: f64) -> Option<(Hit, usize)> {
    let mut best: Option<(Hit, usize)> = None;
    let mut limit = t_max;
    for (i, object) in scene.objects.iter().enumerate() {
        if let Some(hit) = object.shape.intersect(ray, 0.0, limit) {
            limit = hit.t;
            best = Some((hit, i));
        }
    }
    best
}

/// Whether a shadow ray from `p` to the point `target` is blocked by an object that casts shadows.
fn occluded(scene: &Scene, p: Vec3, target: Vec3) -> bool {
    let to = target - p;
    let dist = to.length();
    let ray = Ray::new(p, to);
    scene
        .objects
        .iter()
        .filter(|o| o.casts_shadow)
        .any(|o| o.shape.occludes(&ray, 0.0, dist))
}

/// The spectral radiance seen along `ray`, relative to the lamp spectrum. `weight` is the largest
/// factor by which the caller multiplies the result (for pruning negligible paths).
pub fn trace(scene: &Scene, ray: &Ray, depth: u32, weight: f32) -> Spectrum {
    let Some((hit, index)) = intersect(scene, ray, f64::INFINITY) else {
        return scene.sky(ray.dir);
    };
    let object = &scene.objects[index];
    let p = ray.at(hit.t);
    let entering = ray.dir.dot(hit.normal) < 0.0;
    let normal = if entering { hit.shading } else { -hit.shading };
    match object.surface {
        Surface::Lamp { radiance, .. } => Spectrum::splat(radiance),
        Surface::Matte { albedo } => lambert(scene, p, normal, albedo),
        Surface::Checker { light, dark, size } => {
            let cell = (p.x / size).floor() as i64 + (p.z / size).floor() as i64;
            let albedo = if cell.rem_euclid(2) == 0 { light } else { dark };
            lambert(scene, p, normal, albedo)
        }
        Surface::Film(f) => {
            let film = &scene.films[f];
            let cos_i = (-ray.dir.dot(normal)).clamp(0.0, 1.0);
            let above = p + normal * EPSILON;
            let below = p - normal * EPSILON;
            // Which side of the film the ray meets (inside only for a transparent substrate).
            let (optics, eta): (&dyn SideOptics, Option<f64>) = match &film.transparent {
                Some((n_out, n_in, inside)) if !entering => (inside.as_ref(), Some(n_in / n_out)),
                Some((n_out, n_in, _)) => (film.outside.as_ref(), Some(n_out / n_in)),
                None => (film.outside.as_ref(), None),
            };
            let (kr, kt) = match object.thickness {
                Thickness::Uniform => optics.specular(cos_i),
                // A film whose thickness varies: the BSDF's delta weights at the bin centres,
                // at this hit's thickness.
                varying => film_deltas(film, varying.scale_at(p), cos_i, !entering),
            };
            let mut out = Spectrum::ZERO;
            // Eq. 7/8, first term: k_r I_r.
            if depth < MAX_DEPTH && kr.max() * weight > MIN_WEIGHT {
                let reflected = Ray::new(above, ray.dir.reflect(normal));
                out += kr * trace(scene, &reflected, depth + 1, weight * kr.max());
            }
            // Eq. 7, second term: k_t I_t (zero unless the substrate is transparent).
            if let Some(eta) = eta {
                if depth < MAX_DEPTH && kt.max() * weight > MIN_WEIGHT {
                    if let Some(dir) = ray.dir.refract(normal, eta) {
                        let transmitted = Ray::new(below, dir);
                        out += kt * trace(scene, &transmitted, depth + 1, weight * kt.max());
                    }
                }
            }
            // Eq. 8, second term: Σ_m k_d cos θ_l L_m over the unshadowed lights.
            if film.rough && cos_i > 0.0 {
                let view = -ray.dir;
                let view_t = view - normal * cos_i;
                for light in &scene.lights {
                    let to = light.position - p;
                    let r2 = to.dot(to);
                    let l = to * (1.0 / r2.sqrt());
                    let cos_l = l.dot(normal);
                    if cos_l <= 0.0 || occluded(scene, above, light.position) {
                        continue;
                    }
                    let light_t = l - normal * cos_l;
                    let denom = (light_t.dot(light_t) * view_t.dot(view_t)).sqrt();
                    let cos_azimuth = if denom > 1e-12 {
                        (light_t.dot(view_t) / denom).clamp(-1.0, 1.0)
                    } else {
                        -1.0
                    };
                    let kd = optics.diffuse(cos_l, cos_i, cos_azimuth);
                    out += kd.scaled((cos_l * light.intensity as f64 / r2) as f32);
                }
            }
            out
        }
    }
}

/// Lambertian backdrop: albedo/π Σ_m cos θ_l L_m / r² (with shadows) + albedo × ambient.
fn lambert(scene: &Scene, p: Vec3, normal: Vec3, albedo: f32) -> Spectrum {
    let above = p + normal * EPSILON;
    let mut irradiance = 0.0f64;
    for light in &scene.lights {
        let to = light.position - p;
        let r2 = to.dot(to);
        let cos_l = to.dot(normal) / r2.sqrt();
        if cos_l > 0.0 && !occluded(scene, above, light.position) {
            irradiance += cos_l * light.intensity as f64 / r2;
        }
    }
    let radiance = albedo as f64 * (irradiance / std::f64::consts::PI + scene.ambient as f64);
    Spectrum::splat(radiance as f32)
}

/// k_r and k_t per bin from the film's BSDF ([`multifilm::bsdf::Bsdf::deltas`]) at the bin
/// centres, with every layer thickness scaled by `scale`, for a ray at cos θ = `cos_i` from
/// outside (or from inside the substrate).
fn film_deltas(
    film: &crate::optics::Film,
    scale: f64,
    cos_i: f64,
    inside: bool,
) -> (Spectrum, Spectrum) {
    let centres: [f64; BINS] = std::array::from_fn(bin_centre_nm);
    let hit = multifilm::bsdf::Hit::new(&centres).with_thickness_scale(scale);
    let sin = (1.0 - cos_i * cos_i).max(0.0).sqrt();
    let wo = [sin, 0.0, if inside { -cos_i } else { cos_i }];
    let (mut r, mut t) = ([0.0; BINS], [0.0; BINS]);
    film.bsdf.deltas(&hit, wo, &mut r, &mut t);
    (Spectrum(r.map(|x| x as f32)), Spectrum(t.map(|x| x as f32)))
}
