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

use crate::geometry::Frame;
use crate::geometry::{Hit, Ray, Vec3};
use crate::scene::{Scene, Surface};
use crate::spectrum::Spectrum;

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
            let scale = object.thickness.scale_at(p);
            // The film's frame has the outward normal: a view below it is inside the substrate
            // (an opaque film faces every ray).
            let inside = !entering && film.transmits;
            let frame = Frame::new(if film.transmits { hit.shading } else { normal });
            let wo = frame.to_local(-ray.dir);
            let (kr, kt) = film.specular(cos_i, inside, scale);
            let dirs = film.directions(wo);
            let offset = |d: Vec3| {
                let side = if d.dot(hit.normal) >= 0.0 { 1.0 } else { -1.0 };
                p + hit.normal * (EPSILON * side)
            };
            let mut out = Spectrum::ZERO;
            // Eq. 7/8, first term: k_r I_r; Eq. 7, second term: k_t I_t.
            for (k, dir) in [(kr, dirs.reflection), (kt, dirs.transmission)] {
                if let Some(d) = dir {
                    if depth < MAX_DEPTH && k.max() * weight > MIN_WEIGHT {
                        let d = frame.to_world(d);
                        let next = Ray::new(offset(d), d);
                        out += k * trace(scene, &next, depth + 1, weight * k.max());
                    }
                }
            }
            // Eq. 8, second term: Σ_m k_d cos θ_l L_m over the unshadowed lights.
            if film.rough && cos_i > 0.0 {
                for light in &scene.lights {
                    let to = light.position - p;
                    let r2 = to.dot(to);
                    let l = to * (1.0 / r2.sqrt());
                    let cos_l = l.dot(normal);
                    if cos_l <= 0.0 || occluded(scene, offset(l), light.position) {
                        continue;
                    }
                    let kd = film.diffuse(wo, frame.to_local(l), scale);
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
