//! Spectra and the optics of a coated (or bare) surface: k_r, k_t (Eq. 7) and k_d (Eq. 8).
//!
//! Everything the tracer carries is a spectrum over [`BINS`] wavelength bins. Each film is
//! evaluated once per bin per hit, either from precomputed tables (the paper's Sec. 5: "a
//! reflectance and transmittance at the intersection are linearly interpolated from the
//! pre-calculated tables") or, with `--direct`, by the crate directly.

use std::ops::{Add, AddAssign, Mul};

use multifilm::colour::Bins;
use multifilm::{Error, Stack};

/// The number of wavelength bins the tracer carries (equal bins over 360–830 nm).
pub const BINS: usize = 32;
/// The lamps' spectrum: CIE F8, the closest CIE illuminant to the paper's neutral-white
/// "fluorescent lamp (N)".
pub const LAMP: &str = "F8";

/// The tracer's wavelength bins: [`BINS`] equal bins over the CIE range 360–830 nm.
pub fn bins() -> Bins {
    Bins::visible(BINS).expect("a valid bin count")
}

/// A spectral quantity, one value per wavelength bin (radiance relative to the lamp, or a
/// reflectance).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spectrum(pub [f32; BINS]);

impl Spectrum {
    pub const ZERO: Self = Self([0.0; BINS]);

    pub fn splat(v: f32) -> Self {
        Self([v; BINS])
    }

    pub fn max(&self) -> f32 {
        self.0.iter().copied().fold(0.0, f32::max)
    }

    pub fn scaled(mut self, s: f32) -> Self {
        for x in &mut self.0 {
            *x *= s;
        }
        self
    }

    pub fn is_finite(&self) -> bool {
        self.0.iter().all(|x| x.is_finite())
    }
}

impl Add for Spectrum {
    type Output = Self;
    fn add(mut self, o: Self) -> Self {
        self += o;
        self
    }
}

impl AddAssign for Spectrum {
    fn add_assign(&mut self, o: Self) {
        for (a, b) in self.0.iter_mut().zip(o.0) {
            *a += b;
        }
    }
}

impl Mul for Spectrum {
    type Output = Self;
    fn mul(mut self, o: Self) -> Self {
        for (a, b) in self.0.iter_mut().zip(o.0) {
            *a *= b;
        }
        self
    }
}

/// How film reflectances are obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Evaluation {
    /// Interpolated from tables built before rendering (the paper's way).
    Table,
    /// Evaluated by the crate at every hit (`--direct`).
    Direct,
}

/// The optics of one side of a surface, per wavelength bin.
pub trait SideOptics: Send + Sync {
    /// k_r and k_t (Eqs. 5–6; k_t = 0 on an absorbing substrate) for incidence cos θ_i.
    fn specular(&self, cos_i: f64) -> (Spectrum, Spectrum);
    /// k_d (1/sr) of Eq. 8 for the light at cos θ_l, the view at cos θ_i and the cosine of their
    /// relative azimuth (−1 in the mirror configuration). Zero on a smooth surface.
    fn diffuse(&self, cos_l: f64, cos_i: f64, cos_azimuth: f64) -> Spectrum;
}

/// A surface: a stack (maybe with no layers) evaluated for the tracer.
pub struct Film {
    /// A short description, e.g. `air|1.4 1000|Ag 5|1.4 1000|Al`.
    pub name: String,
    /// Whether the substrate is rough (Eq. 8) or smooth (Eq. 7).
    pub rough: bool,
    /// For a transparent substrate: the real indices (outside, inside) at 550 nm, which steer the
    /// refracted ray, and the optics seen from inside (the reversed stack).
    pub transparent: Option<(f64, f64, Box<dyn SideOptics>)>,
    /// The optics seen from the ambient side.
    pub outside: Box<dyn SideOptics>,
}

impl Film {
    /// Prepares a stack for rendering.
    ///
    /// # Errors
    /// Whatever the crate reports for the stack at the bin wavelengths.
    pub fn new(name: String, stack: &Stack, evaluation: Evaluation) -> Result<Self, Error> {
        let rough = stack.roughness().is_some_and(|r| r.rms_height_nm > 0.0);
        let outside = side_optics(stack, evaluation)?;
        let transparent = match stack.substrate().index_at(550.0) {
            Ok(n) if n.im == 0.0 && !rough => {
                let reversed = stack.reversed()?;
                let n_out = stack.ambient().index_at(550.0)?.re;
                Some((n_out, n.re, side_optics(&reversed, evaluation)?))
            }
            _ => None,
        };
        Ok(Self {
            name,
            rough,
            transparent,
            outside,
        })
    }
}

/// The centre of bin `i` in nm.
pub fn bin_centre_nm(i: usize) -> f64 {
    let (lo, hi) = bins().bin(i);
    0.5 * (lo + hi)
}

fn side_optics(stack: &Stack, evaluation: Evaluation) -> Result<Box<dyn SideOptics>, Error> {
    let direct = temporary::Direct::new(stack)?;
    Ok(match evaluation {
        Evaluation::Direct => Box::new(direct),
        Evaluation::Table => Box::new(temporary::Table::new(&direct)),
    })
}

/// TEMPORARY stand-ins for the colour (band-averaged bins), rough and tables modules, which land
/// on main during the session; replaced as they do.
mod temporary {
    use super::{BINS, SideOptics, Spectrum, bin_centre_nm, bins};
    use multifilm::colour::{BandOptions, BandPlan};
    use multifilm::{Error, Response, SampledStack, Stack};

    /// Band-averaged bins (the colour module), evaluated directly.
    pub struct Direct {
        band: BandPlan,
        samples: Vec<SampledStack>,
        rms_height_nm: f64,
    }

    impl Direct {
        pub fn new(stack: &Stack) -> Result<Self, Error> {
            let band = BandPlan::new(&stack.clone().smooth(), bins(), BandOptions::default())?;
            let samples = (0..BINS)
                .map(|i| stack.sample(bin_centre_nm(i)))
                .collect::<Result<Vec<_>, _>>()?;
            Ok(Self {
                band,
                samples,
                rms_height_nm: stack.roughness().map_or(0.0, |r| r.rms_height_nm),
            })
        }

        fn attenuation(&self, i: usize, cos: f64) -> f64 {
            let g =
                (4.0 * std::f64::consts::PI * self.rms_height_nm * cos / bin_centre_nm(i)).powi(2);
            (-g).exp()
        }
    }

    impl SideOptics for Direct {
        fn specular(&self, cos_i: f64) -> (Spectrum, Spectrum) {
            let mut kr = Spectrum::ZERO;
            let mut kt = Spectrum::ZERO;
            let mut out = [Response::default(); BINS];
            self.band.evaluate_into(cos_i, &mut out);
            for (i, r) in out.iter().enumerate() {
                kr.0[i] = (r.r() * self.attenuation(i, cos_i)) as f32;
                kt.0[i] = r.kt() as f32;
            }
            (kr, kt)
        }

        fn diffuse(&self, cos_l: f64, cos_i: f64, cos_azimuth: f64) -> Spectrum {
            let mut kd = Spectrum::ZERO;
            if self.rms_height_nm == 0.0 {
                return kd;
            }
            // Half-vector tilt from the two polar angles and azimuth (a placeholder lobe).
            let sin_l = (1.0 - cos_l * cos_l).max(0.0).sqrt();
            let sin_i = (1.0 - cos_i * cos_i).max(0.0).sqrt();
            let hx = sin_l + sin_i * cos_azimuth;
            let hy = sin_i * (1.0 - cos_azimuth * cos_azimuth).max(0.0).sqrt();
            let hz = cos_l + cos_i;
            let h = (hx * hx + hy * hy + hz * hz).sqrt();
            let cos_h = hz / h;
            let tan2 = (1.0 - cos_h * cos_h) / (cos_h * cos_h).max(1e-9);
            let lobe = (-tan2 / 0.1).exp() / (std::f64::consts::PI * 0.1 * cos_h.powi(4));
            let cos_b = (h * 0.5).min(1.0);
            for (i, s) in self.samples.iter().enumerate() {
                let r = s.evaluate(cos_b).r();
                let a = self.attenuation(i, 1.0);
                kd.0[i] = (r * (1.0 - a) * lobe / (4.0 * cos_l * cos_i).max(1e-3)) as f32;
            }
            kd
        }
    }

    /// A table over θ (1° steps) and bins with linear interpolation in θ.
    pub struct Table {
        kr: Vec<Spectrum>,
        kt: Vec<Spectrum>,
        direct_diffuse: Option<Direct>,
    }

    const NODES: usize = 91;

    impl Table {
        pub fn new(direct: &Direct) -> Self {
            let (mut kr, mut kt) = (Vec::new(), Vec::new());
            for a in 0..NODES {
                let cos = (a as f64).to_radians().cos();
                let (r, t) = direct.specular(cos);
                kr.push(r);
                kt.push(t);
            }
            let direct_diffuse = (direct.rms_height_nm > 0.0).then(|| Direct {
                band: direct.band.clone(),
                samples: direct.samples.clone(),
                rms_height_nm: direct.rms_height_nm,
            });
            Self {
                kr,
                kt,
                direct_diffuse,
            }
        }
    }

    impl SideOptics for Table {
        fn specular(&self, cos_i: f64) -> (Spectrum, Spectrum) {
            let x = cos_i
                .clamp(0.0, 1.0)
                .acos()
                .to_degrees()
                .min((NODES - 1) as f64);
            let j = (x as usize).min(NODES - 2);
            let f = (x - j as f64) as f32;
            let lerp = |v: &[Spectrum]| {
                let mut o = Spectrum::ZERO;
                for b in 0..BINS {
                    o.0[b] = v[j].0[b] * (1.0 - f) + v[j + 1].0[b] * f;
                }
                o
            };
            (lerp(&self.kr), lerp(&self.kt))
        }

        fn diffuse(&self, cos_l: f64, cos_i: f64, cos_azimuth: f64) -> Spectrum {
            self.direct_diffuse
                .as_ref()
                .map_or(Spectrum::ZERO, |d| d.diffuse(cos_l, cos_i, cos_azimuth))
        }
    }
}
