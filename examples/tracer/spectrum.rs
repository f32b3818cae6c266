//! Spectra: what the Whitted mode carries, one value per wavelength bin.

use std::ops::{Add, AddAssign, Mul};

use multifilm::colour::Bins;

/// The number of wavelength bins the tracer carries (equal bins over 380–780 nm).
pub const BINS: usize = 32;
/// The lamps' spectrum: CIE F8, the closest CIE illuminant to the paper's neutral-white
/// "fluorescent lamp (N)".
pub const LAMP: &str = "F8";

/// The tracer's wavelength bins: [`BINS`] equal bins of 12.5 nm over 380–780 nm, where the
/// lamp (CIE F8) emits.
pub fn bins() -> Bins {
    Bins::uniform(FIRST_NM, LAST_NM, BINS).expect("a valid bin layout")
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

/// The centre of bin `i` in nm.
pub fn bin_centre_nm(i: usize) -> f64 {
    let (lo, hi) = bins().bin(i);
    0.5 * (lo + hi)
}

/// The range of the tracer's bins in nm (the CIE F8 data cover 380–780 nm).
pub const FIRST_NM: f64 = 380.0;
/// The end of the bins' range in nm.
pub const LAST_NM: f64 = 780.0;
