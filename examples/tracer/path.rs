//! `--path`: unbiased spectral path tracing against the library's [`Bsdf`] interface.
//!
//! - Four hero wavelengths per path, drawn anew for every path: λ₀ uniform in 360–830 nm, the
//!   others λ₀ + 117.5 nm·j wrapped into the range, so each is uniform on its own and the four
//!   together stratify the spectrum; every BSDF call evaluates all four.
//! - BSDF sampling at every bounce; next-event estimation to the lamps where the surface has a
//!   continuous lobe. The lamps are small spheres of radiance I/(πr²) (their intensity I as a
//!   point light's, the Whitted mode's bulbs): NEE samples the cone a lamp subtends, and a BSDF
//!   sample that hits a lamp counts too, the two weighted by the power heuristic (multiple
//!   importance sampling). After a delta lobe only the BSDF sample can reach a lamp (weight 1).
//!   The sky or the furnace's white environment is reached by BSDF sampling alone.
//! - Russian roulette from the third bounce on, with the throughput's largest hero value as the
//!   survival probability (capped at 0.95); unbiased, and [`MAX_BOUNCES`] only stops paths that
//!   would run forever between two ideal mirrors.
//!
//! Radiance is relative to the scene's emission spectrum (the lamps' CIE F8, or equal energy in
//! the furnace); [`Spectral`] turns a path's four values into an estimate of CIE XYZ.

use multifilm::bsdf::{Bsdf, Hit, Lobe, Sample, Vec3 as Local};
use multifilm::colour::{Illuminant, Observer};

use crate::geometry::{Frame, Ray, Vec3};
use crate::scene::{Emission, Scene, Surface};
use crate::shading::intersect;

/// Hero wavelengths per path.
pub const HERO: usize = 4;
/// The hero range (the CIE observers' range) in nm.
pub const RANGE_NM: (f64, f64) = (360.0, 830.0);
/// A safety stop for paths that Russian roulette would not end (ideal mirrors facing).
pub const MAX_BOUNCES: usize = 64;
/// Offset of secondary ray origins along the geometric normal, in scene units.
const EPSILON: f64 = 1e-6;

/// A small, fast random number generator (SplitMix64), seeded per pixel and sample.
pub struct Rng(u64);

impl Rng {
    /// The generator for sample `sample` of pixel `pixel`.
    pub fn new(pixel: u64, sample: u64) -> Self {
        let mut r = Self(pixel.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ sample.rotate_left(32));
        r.next_u64();
        r
    }

    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A number in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// The hero wavelengths of a path from one uniform number.
pub fn hero_wavelengths(u: f64) -> [f64; HERO] {
    let span = RANGE_NM.1 - RANGE_NM.0;
    let step = span / HERO as f64;
    let first = u * span;
    std::array::from_fn(|j| RANGE_NM.0 + (first + step * j as f64) % span)
}

/// The weights that turn radiance at hero wavelengths into CIE XYZ: w(λ) = k S(λ) [x̄, ȳ, z̄](λ),
/// k = 1/∫S ȳ dλ, tabulated at 1 nm (the colour module's grid) and interpolated linearly.
pub struct Spectral {
    /// k S x̄, k S ȳ, k S z̄ at 360, 361, …, 830 nm.
    weights: Vec<[f64; 3]>,
}

impl Spectral {
    /// The weights for an emission spectrum.
    pub fn new(emission: Emission) -> Self {
        let observer = Observer::Cie1931;
        let spd: Vec<f64> = match emission {
            Emission::Lamp => Illuminant::from_name(crate::spectrum::LAMP)
                .expect("the CIE F8 illuminant is built in")
                .spd()
                .to_vec(),
            Emission::EqualEnergy => vec![1.0; observer.cmf().len()],
        };
        let mut weights: Vec<[f64; 3]> = observer
            .cmf()
            .iter()
            .zip(&spd)
            .map(|(c, s)| [c[0] * s, c[1] * s, c[2] * s])
            .collect();
        // ∫ S ȳ dλ by the trapezoid rule on the 1 nm grid.
        let n = weights.len();
        let norm: f64 = weights
            .iter()
            .enumerate()
            .map(|(i, w)| {
                if i == 0 || i == n - 1 {
                    0.5 * w[1]
                } else {
                    w[1]
                }
            })
            .sum();
        for w in &mut weights {
            for c in w.iter_mut() {
                *c /= norm;
            }
        }
        Self { weights }
    }

    /// XYZ of radiance 1 at every wavelength (the emission's white, Y = 1).
    pub fn white(&self) -> multifilm::colour::Xyz {
        let n = self.weights.len();
        let mut sum = [0.0; 3];
        for (i, w) in self.weights.iter().enumerate() {
            let h = if i == 0 || i == n - 1 { 0.5 } else { 1.0 };
            for c in 0..3 {
                sum[c] += h * w[c];
            }
        }
        multifilm::colour::Xyz::new(sum[0], sum[1], sum[2])
    }

    /// w(λ), zero outside 360–830 nm.
    pub fn weight(&self, wavelength_nm: f64) -> [f64; 3] {
        let u = wavelength_nm - RANGE_NM.0;
        if !(0.0..=RANGE_NM.1 - RANGE_NM.0).contains(&u) {
            return [0.0; 3];
        }
        let i = (u.floor() as usize).min(self.weights.len() - 2);
        let t = u - i as f64;
        let (a, b) = (self.weights[i], self.weights[i + 1]);
        std::array::from_fn(|c| a[c] + t * (b[c] - a[c]))
    }

    /// The XYZ estimate of one path: (1/4) Σ_j L(λ_j) w(λ_j) / p(λ_j), p = 1/470 nm⁻¹.
    pub fn xyz(&self, wavelengths: &[f64; HERO], radiance: &[f64; HERO]) -> [f64; 3] {
        let scale = (RANGE_NM.1 - RANGE_NM.0) / HERO as f64;
        let mut out = [0.0; 3];
        for (&w, &l) in wavelengths.iter().zip(radiance) {
            let c = self.weight(w);
            for k in 0..3 {
                out[k] += scale * l * c[k];
            }
        }
        out
    }
}

/// A Lambertian reflector (the backdrop) on the [`Bsdf`] interface: f = ρ/π, cosine-weighted
/// sampling, no delta lobes.
pub struct Lambert {
    pub albedo: f64,
}

impl Bsdf for Lambert {
    fn eval(&self, _: &Hit<'_>, wo: Local, wi: Local, f: &mut [f64]) {
        let value = if wo[2] > 0.0 && wi[2] > 0.0 {
            self.albedo / std::f64::consts::PI
        } else {
            0.0
        };
        f.fill(value);
    }

    fn pdf(&self, _: &Hit<'_>, wo: Local, wi: Local) -> f64 {
        if wo[2] > 0.0 && wi[2] > 0.0 {
            wi[2] / std::f64::consts::PI
        } else {
            0.0
        }
    }

    fn sample(&self, hit: &Hit<'_>, wo: Local, u: [f64; 3], f: &mut [f64]) -> Option<Sample> {
        f.fill(0.0);
        if wo[2].is_nan() || wo[2] <= 0.0 {
            return None;
        }
        // Malley: a uniform point on the disc, lifted to the hemisphere.
        let r = u[1].sqrt();
        let phi = 2.0 * std::f64::consts::PI * u[2];
        let z = (1.0 - u[1]).max(0.0).sqrt();
        let wi = [r * phi.cos(), r * phi.sin(), z];
        if z <= 0.0 {
            return None;
        }
        self.eval(hit, wo, wi, f);
        Some(Sample {
            wi,
            pdf: z / std::f64::consts::PI,
            lobe: Lobe::Reflection,
        })
    }

    fn deltas(
        &self,
        _: &Hit<'_>,
        _: Local,
        reflection: &mut [f64],
        transmission: &mut [f64],
    ) -> multifilm::bsdf::DeltaDirections {
        reflection.fill(0.0);
        transmission.fill(0.0);
        multifilm::bsdf::DeltaDirections::default()
    }

    fn range_nm(&self) -> (f64, f64) {
        RANGE_NM
    }
}

/// The power heuristic (β = 2) weight of a strategy with density `a` against one with `b`.
fn power_heuristic(a: f64, b: f64) -> f64 {
    let (a2, b2) = (a * a, b * b);
    if a2 + b2 > 0.0 { a2 / (a2 + b2) } else { 0.0 }
}

/// The solid-angle density of sampling the cone that light `light` subtends from `p` uniformly,
/// and the cone's cos θ_max; `None` if `p` is inside the lamp.
fn cone(scene: &Scene, light: usize, p: Vec3) -> Option<(f64, f64)> {
    let l = &scene.lights[light];
    let d2 = (l.position - p).dot(l.position - p);
    let r2 = l.radius * l.radius;
    if d2 <= r2 {
        return None;
    }
    let cos_max = (1.0 - r2 / d2).max(0.0).sqrt();
    let solid = 2.0 * std::f64::consts::PI * (1.0 - cos_max);
    (solid > 0.0).then(|| (1.0 / solid, cos_max))
}

/// What a path sees: the radiance at its hero wavelengths, and whether its first hit was object
/// `index` of the scene (for the furnace statistics).
pub struct PathResult {
    pub radiance: [f64; HERO],
    pub first_object: Option<usize>,
}

/// Traces one path from the camera ray `ray` at the hero `wavelengths`.
pub fn trace(scene: &Scene, ray: Ray, wavelengths: &[f64; HERO], rng: &mut Rng) -> PathResult {
    let mut radiance = [0.0; HERO];
    let mut beta = [1.0; HERO];
    let mut ray = ray;
    let mut first_object = None;
    // The previous bounce: its point, its continuous-lobe pdf of the direction taken, and
    // whether that direction came from a delta lobe (or the camera).
    let mut previous: Option<(Vec3, f64)> = None;
    let mut f = [0.0; HERO];
    for bounce in 0..MAX_BOUNCES {
        let Some((hit, index)) = intersect(scene, &ray, f64::INFINITY) else {
            let sky = scene.sky_radiance(ray.dir);
            for j in 0..HERO {
                radiance[j] += beta[j] * sky;
            }
            break;
        };
        if bounce == 0 {
            first_object = Some(index);
        }
        let object = &scene.objects[index];
        let p = ray.at(hit.t);
        let bsdf: &dyn Bsdf;
        let lambert;
        let mut thickness = 1.0;
        let outward = if ray.dir.dot(hit.normal) < 0.0 {
            hit.shading
        } else {
            -hit.shading
        };
        let frame;
        match object.surface {
            Surface::Lamp {
                radiance: le,
                light,
            } => {
                let weight = match previous {
                    Some((from, pdf_bsdf)) if pdf_bsdf > 0.0 => cone(scene, light, from)
                        .map_or(1.0, |(pdf_light, _)| power_heuristic(pdf_bsdf, pdf_light)),
                    _ => 1.0,
                };
                for j in 0..HERO {
                    radiance[j] += beta[j] * weight * le as f64;
                }
                break;
            }
            Surface::Film(film) => {
                let film = &scene.films[film];
                bsdf = film.bsdf.as_ref();
                thickness = object.thickness.scale_at(p);
                // Films see their outward normal: ωo below it is light from inside (an opaque
                // film faces every ray).
                frame = Frame::new(if film.transmits { hit.shading } else { outward });
            }
            Surface::Matte { albedo } => {
                lambert = Lambert {
                    albedo: albedo as f64,
                };
                bsdf = &lambert;
                frame = Frame::new(outward);
            }
            Surface::Checker { light, dark, size } => {
                let cell = (p.x / size).floor() as i64 + (p.z / size).floor() as i64;
                let albedo = if cell.rem_euclid(2) == 0 { light } else { dark };
                lambert = Lambert {
                    albedo: albedo as f64,
                };
                bsdf = &lambert;
                frame = Frame::new(outward);
            }
        }
        let h = Hit::new(wavelengths).with_thickness_scale(thickness);
        let wo = frame.to_local(-ray.dir);
        let above = |w: Vec3| {
            let side = if w.dot(hit.normal) >= 0.0 { 1.0 } else { -1.0 };
            p + hit.normal * (EPSILON * side)
        };
        // Next-event estimation: every lamp, through its cone (continuous lobes only).
        for (li, light) in scene.lights.iter().enumerate() {
            let Some((pdf_light, cos_max)) = cone(scene, li, p) else {
                continue;
            };
            let axis = (light.position - p).normalized();
            let cos_t = 1.0 - rng.uniform() * (1.0 - cos_max);
            let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
            let phi = 2.0 * std::f64::consts::PI * rng.uniform();
            let wi_world = Frame::new(axis).to_world([sin_t * phi.cos(), sin_t * phi.sin(), cos_t]);
            let wi = frame.to_local(wi_world);
            let pdf_bsdf = bsdf.pdf(&h, wo, wi);
            if pdf_bsdf <= 0.0 {
                continue;
            }
            bsdf.eval(&h, wo, wi, &mut f);
            if f.iter().all(|&x| x <= 0.0) {
                continue;
            }
            // Visible if nothing else (another lamp included) is in front of the lamp.
            let shadow = Ray::new(above(wi_world), wi_world);
            let lamp = &scene.objects[light.object].shape;
            let Some(at) = lamp.intersect(&shadow, 0.0, f64::INFINITY) else {
                continue;
            };
            let blocked = scene
                .objects
                .iter()
                .enumerate()
                .any(|(i, o)| i != light.object && o.shape.occludes(&shadow, 0.0, at.t));
            if blocked {
                continue;
            }
            let Surface::Lamp { radiance: le, .. } = scene.objects[light.object].surface else {
                continue;
            };
            let w = power_heuristic(pdf_light, pdf_bsdf) * wi[2].abs() * le as f64 / pdf_light;
            for j in 0..HERO {
                radiance[j] += beta[j] * f[j] * w;
            }
        }
        // BSDF sampling.
        let u = [rng.uniform(), rng.uniform(), rng.uniform()];
        let Some(s) = bsdf.sample(&h, wo, u, &mut f) else {
            break;
        };
        if s.pdf.is_nan() || s.pdf <= 0.0 {
            break;
        }
        let factor = if s.is_delta() {
            1.0 / s.pdf
        } else {
            s.wi[2].abs() / s.pdf
        };
        for j in 0..HERO {
            beta[j] *= f[j] * factor;
        }
        let wi_world = frame.to_world(s.wi).normalized();
        previous = if s.is_delta() { None } else { Some((p, s.pdf)) };
        // Russian roulette.
        let peak = beta.iter().copied().fold(0.0, f64::max);
        if !peak.is_finite() || peak <= 0.0 {
            break;
        }
        if bounce >= 2 {
            let survive = peak.min(0.95);
            if rng.uniform() >= survive {
                break;
            }
            for b in &mut beta {
                *b /= survive;
            }
        }
        ray = Ray::new(above(wi_world), wi_world);
    }
    PathResult {
        radiance,
        first_object,
    }
}

/// What the furnace statistics need: over the pixels whose every sample's first hit was a
/// film object, the sum and the sum of squares of the samples' luminance Y (relative to the
/// emission), their count, each such pixel's mean, and how many pixels.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FilmSamples {
    pub sum: f64,
    pub sum_sq: f64,
    pub samples: u64,
    pub pixel_means: Vec<f64>,
}

impl FilmSamples {
    /// The mean luminance of the samples.
    pub fn mean(&self) -> f64 {
        self.sum / self.samples.max(1) as f64
    }

    /// The standard error of [`FilmSamples::mean`] from the per-sample variance.
    pub fn stderr(&self) -> f64 {
        let n = self.samples as f64;
        if n < 2.0 {
            return f64::INFINITY;
        }
        let var = ((self.sum_sq - self.sum * self.sum / n) / (n - 1.0)).max(0.0);
        (var / n).sqrt()
    }

    /// The number of pixels counted.
    pub fn pixels(&self) -> usize {
        self.pixel_means.len()
    }

    /// The largest pixel mean.
    pub fn max(&self) -> f64 {
        self.pixel_means.iter().copied().fold(0.0, f64::max)
    }

    /// The furnace line of `--stats`.
    pub fn json(&self) -> String {
        format!(
            "{{\"furnace_mean\": {:.6}, \"furnace_max\": {:.6}, \"stderr\": {:.6}, \"pixels\": {}}}",
            self.mean(),
            self.max(),
            self.stderr(),
            self.pixels()
        )
    }
}

/// Renders a layout by path tracing with `spp` paths per pixel (each at a random point of the
/// pixel, with its own hero wavelengths; deterministic for a given image).
pub fn render(
    layout: &crate::scene::Layout,
    spp: usize,
    progress: bool,
) -> (crate::render::Image, FilmSamples) {
    use crate::render::{Image, NO_OBJECT, merge_id, panel_at, rows_in_parallel};
    use crate::scene::Role;
    let (width, height) = (layout.width, layout.height);
    let spectral: Vec<(Spectral, [[f64; 3]; 3])> = layout
        .panels
        .iter()
        .map(|p| {
            let s = Spectral::new(p.scene.emission);
            let white = s.white();
            let m = multifilm::colour::bradford_matrix(white, crate::render::d65());
            (s, m)
        })
        .collect();
    let rows = rows_in_parallel(height, progress, |y| {
        let mut rgb = Vec::with_capacity(width);
        let mut ids = Vec::with_capacity(width);
        let mut stats = FilmSamples::default();
        let mut non_finite = false;
        for x in 0..width {
            let (pi, panel) = panel_at(layout, x, y);
            let scene = &panel.scene;
            let (pw, ph) = ((panel.x1 - panel.x0) as f64, (panel.y1 - panel.y0) as f64);
            let mut xyz = [0.0; 3];
            let (mut sum, mut sum_sq) = (0.0, 0.0);
            let mut id = None;
            let mut film_only = true;
            for k in 0..spp {
                let mut rng = Rng::new((y * width + x) as u64, k as u64);
                let u = ((x - panel.x0) as f64 + rng.uniform()) / pw;
                let v = ((y - panel.y0) as f64 + rng.uniform()) / ph;
                let wavelengths = hero_wavelengths(rng.uniform());
                let r = trace(scene, scene.camera.ray(u, v), &wavelengths, &mut rng);
                non_finite |= r.radiance.iter().any(|l| !l.is_finite());
                let c = spectral[pi].0.xyz(&wavelengths, &r.radiance);
                for (a, b) in xyz.iter_mut().zip(c) {
                    *a += b;
                }
                sum += c[1];
                sum_sq += c[1] * c[1];
                let hit = r
                    .first_object
                    .map_or(NO_OBJECT, |i| ((pi as u32) << 16) | i as u32);
                id = merge_id(id, hit);
                film_only &= r.first_object.is_some_and(|i| {
                    matches!(scene.objects[i].role, Role::Coated | Role::Uncoated)
                });
            }
            let n = spp.max(1) as f64;
            let mean = multifilm::colour::Xyz::new(xyz[0] / n, xyz[1] / n, xyz[2] / n);
            rgb.push(crate::render::srgb8_adapted(&spectral[pi].1, mean));
            ids.push(id.unwrap_or(NO_OBJECT));
            if film_only {
                stats.sum += sum;
                stats.sum_sq += sum_sq;
                stats.samples += spp as u64;
                stats.pixel_means.push(sum / n);
            }
        }
        (rgb, ids, stats, non_finite)
    });
    let mut image = Image::new(width, height);
    let mut stats = FilmSamples::default();
    for (rgb, ids, s, nf) in rows {
        image.rgb.extend(rgb);
        image.ids.extend(ids);
        image.non_finite |= nf;
        stats.sum += s.sum;
        stats.sum_sq += s.sum_sq;
        stats.samples += s.samples;
        stats.pixel_means.extend(s.pixel_means);
    }
    (image, stats)
}
