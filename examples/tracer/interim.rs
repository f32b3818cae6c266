//! A stop-gap smooth film on the [`Bsdf`] interface (delta reflection R, delta transmission T
//! from [`Coating`]), used by `--path` until the library's `bsdf::smooth::SmoothFilm` is on
//! main; rough stacks are shown by it as smooth for now.

use multifilm::bsdf::{Bsdf, DeltaDirections, Hit, Lobe, Sample, Vec3, mirror, unit};
use multifilm::{Coating, Error, Response, Stack};

/// The most wavelengths a call takes (the Whitted mode's bins).
const MAX_LANES: usize = crate::optics::BINS;

/// The film seen from outside and, for a transparent substrate, from inside (reversed stack),
/// with the real indices (outside, inside) at 550 nm that steer the refracted ray.
pub struct InterimSmooth {
    outside: Coating,
    inside: Option<(Coating, f64, f64)>,
}

impl InterimSmooth {
    /// # Errors
    /// Whatever the crate reports for the stack.
    pub fn new(stack: &Stack) -> Result<Self, Error> {
        let smooth = stack.clone().smooth();
        let inside = match smooth.substrate().index_at(550.0) {
            Ok(n) if n.im == 0.0 => {
                let n_out = smooth.ambient().index_at(550.0)?.re;
                Some((Coating::new(&smooth.reversed()?)?, n_out, n.re))
            }
            _ => None,
        };
        Ok(Self {
            outside: Coating::new(&smooth)?,
            inside,
        })
    }

    /// R and T at the hit, the refracted direction (if any).
    fn weights(&self, hit: &Hit<'_>, wo: Vec3, r: &mut [f64], t: &mut [f64]) -> Option<Vec3> {
        let mut out = [Response::default(); MAX_LANES];
        let out = &mut out[..r.len()];
        let (coating, eta) = match (&self.inside, wo[2] < 0.0) {
            (Some((c, n_out, n_in)), true) => (c, Some(n_in / n_out)),
            (Some((_, n_out, n_in)), false) => (&self.outside, Some(n_out / n_in)),
            (None, _) => (&self.outside, None),
        };
        coating.evaluate_scaled(wo[2].abs(), hit.thickness_scale, hit.wavelengths_nm, out);
        for (k, resp) in out.iter().enumerate() {
            r[k] = resp.r();
            t[k] = resp.kt();
        }
        let eta = eta?;
        // Snell with the side's ratio; the refracted ray continues through the surface.
        let cos_i = wo[2].abs();
        let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
        if sin2_t >= 1.0 {
            t.fill(0.0);
            return None;
        }
        let cos_t = (1.0 - sin2_t).sqrt();
        let sign = if wo[2] < 0.0 { 1.0 } else { -1.0 };
        unit([-eta * wo[0], -eta * wo[1], sign * cos_t])
    }
}

impl Bsdf for InterimSmooth {
    fn eval(&self, _: &Hit<'_>, _: Vec3, _: Vec3, f: &mut [f64]) {
        f.fill(0.0);
    }

    fn pdf(&self, _: &Hit<'_>, _: Vec3, _: Vec3) -> f64 {
        0.0
    }

    fn sample(&self, hit: &Hit<'_>, wo: Vec3, u: [f64; 3], f: &mut [f64]) -> Option<Sample> {
        let wo = unit(wo)?;
        let (mut r, mut t) = ([0.0; MAX_LANES], [0.0; MAX_LANES]);
        let n = f.len();
        let refracted = self.weights(hit, wo, &mut r[..n], &mut t[..n]);
        let (sr, st): (f64, f64) = (r[..n].iter().sum(), t[..n].iter().sum());
        if (sr + st).is_nan() || sr + st <= 0.0 {
            f.fill(0.0);
            return None;
        }
        let p_r = sr / (sr + st);
        if u[0] < p_r || refracted.is_none() {
            f.copy_from_slice(&r[..n]);
            Some(Sample {
                wi: mirror(wo),
                pdf: if refracted.is_none() { 1.0 } else { p_r },
                lobe: Lobe::DeltaReflection,
            })
        } else {
            f.copy_from_slice(&t[..n]);
            Some(Sample {
                wi: refracted?,
                pdf: 1.0 - p_r,
                lobe: Lobe::DeltaTransmission,
            })
        }
    }

    fn deltas(
        &self,
        hit: &Hit<'_>,
        wo: Vec3,
        reflection: &mut [f64],
        transmission: &mut [f64],
    ) -> DeltaDirections {
        let Some(wo) = unit(wo) else {
            reflection.fill(0.0);
            transmission.fill(0.0);
            return DeltaDirections::default();
        };
        let refracted = self.weights(hit, wo, reflection, transmission);
        DeltaDirections {
            reflection: Some(mirror(wo)),
            transmission: refracted,
        }
    }

    fn range_nm(&self) -> (f64, f64) {
        self.outside.range_nm()
    }
}
