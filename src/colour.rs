//! Colorimetry of film spectra: CIE observers and illuminants, XYZ, CIELAB, sRGB, CIEDE2000, and
//! band-averaged (anti-aliased) spectral sampling of stacks.
//!
//! Hirayama et al. (*An Accurate Illumination Model for Objects Coated with Multilayer Films*,
//! Eurographics 2000) compute spectral distributions and convert them to RGB "taking into account
//! human spectral tristimulus values". This module does that conversion with the CIE tables
//! embedded from `data/cie/` (see `docs/colour.md` for the method and `data/cie/README.md` for
//! provenance).
//!
//! Data: CIE, *CIE 1931 colour-matching functions, 2 degree observer* (doi:10.25039/CIE.DS.xvudnb9b),
//! *CIE 1964 colour-matching functions, 10 degree observer* (doi:10.25039/CIE.DS.sqksu2n5),
//! *CIE standard illuminant D65* (doi:10.25039/CIE.DS.hjfjmt59), *CIE standard illuminant A*
//! (doi:10.25039/CIE.DS.8jsxjrsn), and the F and FL3 tables of CIE 015:2018; licensed
//! CC BY-SA 4.0 by the CIE.
//!
//! ## The colour integral
//! Every table lives on the 1 nm grid 360, 361, …, 830 nm. Tristimulus values of a reflectance
//! (or transmittance) R(λ) under an illuminant S(λ) are
//!
//! X = k ∫ R(λ) S(λ) x̄(λ) dλ (likewise Y, Z), k = 1 / ∫ S(λ) ȳ(λ) dλ,
//!
//! where the products S·x̄, S·ȳ, S·z̄ are taken at the 1 nm nodes and interpolated linearly
//! between them, and the integral runs over 360–830 nm. For R given at the 1 nm nodes this is the
//! CIE 1 nm summation with half weights at the two end nodes (the trapezoid rule); that changes
//! X, Y, Z by less than 2 × 10⁻⁶ against the plain sum for these tables. A perfect reflector
//! (R = 1) has Y = 1 exactly.
//!
//! [`SpectralWeights`] precomputes k·S·x̄ etc. for a layout of samples or bins, so that a colour
//! is a dot product with the spectrum's values.

mod band;
mod data;
mod spaces;
mod weights;

#[cfg(not(feature = "std"))]
use crate::float::FloatFuncs;
use crate::prelude::*;
pub use band::{Adaptation, BandOptions, BandPlan, Sampling, StackColour};
pub use spaces::{
    Chromaticity, Clamping, GamutExcess, Lab, LinearSrgb, Srgb, Xyz, bradford_matrix,
    decode_channel, delta_e_2000, encode_channel,
};
pub use weights::{Bins, SpectralWeights, Spectrum};

use crate::error::{Error, NameKind, Result};
use crate::stack::Stack;

/// The code in `docs/colour.md` is compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../docs/colour.md")]
pub struct ColourDocTests;

/// The shortest wavelength of the colour grid, in nm.
pub const CIE_MIN_NM: f64 = 360.0;
/// The longest wavelength of the colour grid, in nm.
pub const CIE_MAX_NM: f64 = 830.0;
/// The number of 1 nm nodes of the colour grid (360…830 nm).
pub const CIE_NODES: usize = 471;

/// The wavelength of node `i` of the colour grid, in nm.
#[inline]
pub fn cie_node_nm(i: usize) -> f64 {
    CIE_MIN_NM + i as f64
}

/// A CIE standard colorimetric observer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[non_exhaustive]
pub enum Observer {
    /// The CIE 1931 2° standard observer (x̄, ȳ, z̄).
    #[default]
    Cie1931,
    /// The CIE 1964 10° supplementary observer (x̄₁₀, ȳ₁₀, z̄₁₀).
    Cie1964,
}

impl Observer {
    /// The colour-matching functions [x̄, ȳ, z̄] at 360, 361, …, 830 nm.
    pub fn cmf(self) -> &'static [[f64; 3]] {
        match self {
            Observer::Cie1931 => data::cie1931(),
            Observer::Cie1964 => data::cie1964(),
        }
    }

    /// The colour-matching functions at `wavelength_nm`, linear between the 1 nm nodes and zero
    /// outside 360–830 nm.
    pub fn cmf_at(self, wavelength_nm: f64) -> [f64; 3] {
        interpolate_node_rows(self.cmf(), wavelength_nm)
    }

    /// A short name, `1931` or `1964`.
    pub fn name(self) -> &'static str {
        match self {
            Observer::Cie1931 => "1931",
            Observer::Cie1964 => "1964",
        }
    }

    /// The observer named `1931`/`2` or `1964`/`10` (an optional `CIE`, `deg` or `°` is ignored).
    ///
    /// # Errors
    /// [`Error::UnknownName`] (kind [`NameKind::Observer`]) for any other name, suggesting `1931`
    /// and `1964`.
    pub fn from_name(name: &str) -> Result<Self> {
        let key: String = name
            .to_ascii_lowercase()
            .replace("cie", "")
            .replace("deg", "")
            .replace('°', "")
            .chars()
            .filter(|c| !c.is_whitespace() && *c != '_' && *c != '-')
            .collect();
        match key.as_str() {
            "1931" | "2" => Ok(Observer::Cie1931),
            "1964" | "10" => Ok(Observer::Cie1964),
            _ => Err(Error::unknown_name(
                NameKind::Observer,
                name,
                [Observer::Cie1931.name(), Observer::Cie1964.name()],
            )),
        }
    }
}

/// Linear interpolation of rows given at the 1 nm colour nodes; zero outside 360–830 nm.
pub(crate) fn interpolate_node_rows(rows: &[[f64; 3]], wavelength_nm: f64) -> [f64; 3] {
    if !(CIE_MIN_NM..=CIE_MAX_NM).contains(&wavelength_nm) {
        return [0.0; 3];
    }
    let u = wavelength_nm - CIE_MIN_NM;
    let i = (u.floor() as usize).min(CIE_NODES - 2);
    let t = u - i as f64;
    let (a, b) = (rows[i], rows[i + 1]);
    [
        a[0] + t * (b[0] - a[0]),
        a[1] + t * (b[1] - a[1]),
        a[2] + t * (b[2] - a[2]),
    ]
}

/// A CIE illuminant: relative spectral power on the 1 nm colour grid.
///
/// The 5 nm fluorescent tables (F1–F12, FL3.1–FL3.15, published for 380–780 nm) are interpolated
/// linearly onto 1 nm and are zero outside 380–780 nm. D65 and A are the CIE 1 nm tables.
#[derive(Debug, Clone, Copy)]
pub struct Illuminant {
    data: &'static data::IlluminantData,
}

impl PartialEq for Illuminant {
    fn eq(&self, other: &Self) -> bool {
        core::ptr::eq(self.data, other.data)
    }
}

impl Illuminant {
    /// The illuminant named `name`, case-insensitively: `D65`, `A`, `F1` … `F12`,
    /// `FL3.1` … `FL3.15` (`FL3_1` and `FL1` … `FL12` for F1 … F12 are accepted too).
    ///
    /// # Errors
    /// [`Error::UnknownName`] (kind [`NameKind::Illuminant`]) with up to four of the closest
    /// names.
    pub fn from_name(name: &str) -> Result<Self> {
        let key = normalise_name(name);
        let all = data::illuminants();
        match all.iter().find(|d| normalise_name(&d.name) == key) {
            Some(d) => Ok(Self { data: d }),
            None => Err(Error::unknown_name(
                NameKind::Illuminant,
                name,
                Illuminant::names(),
            )),
        }
    }

    /// CIE standard illuminant D65.
    pub fn d65() -> Self {
        Self {
            data: &data::illuminants()[0],
        }
    }

    /// The names of every embedded illuminant.
    pub fn names() -> impl Iterator<Item = &'static str> {
        data::illuminants().iter().map(|d| d.name.as_str())
    }

    /// The illuminant's name as in the CIE tables (`D65`, `F8`, `FL3.10`, …).
    pub fn name(&self) -> &'static str {
        &self.data.name
    }

    /// Relative spectral power at 360, 361, …, 830 nm.
    pub fn spd(&self) -> &'static [f64] {
        &self.data.spd
    }

    /// The wavelength range of the published table, within 360–830 nm (outside it S = 0).
    pub fn data_range_nm(&self) -> (f64, f64) {
        self.data.data_range_nm
    }

    /// The white point: XYZ of the perfect reflector under this illuminant for `observer`, Y = 1.
    pub fn white(&self, observer: Observer) -> Xyz {
        let w = node_products(*self, observer);
        let mut sum = [0.0; 3];
        for (i, row) in w.iter().enumerate() {
            let h = trapezoid_weight(i);
            for c in 0..3 {
                sum[c] += h * row[c];
            }
        }
        Xyz::new(sum[0] / sum[1], 1.0, sum[2] / sum[1])
    }
}

/// Trapezoid weight of node i on the 1 nm grid (½ at the ends).
#[inline]
pub(crate) fn trapezoid_weight(i: usize) -> f64 {
    if i == 0 || i == CIE_NODES - 1 {
        0.5
    } else {
        1.0
    }
}

/// k·S·[x̄, ȳ, z̄] at the 1 nm nodes, with k = 1/∫S ȳ (trapezoid at 1 nm).
pub(crate) fn node_products(illuminant: Illuminant, observer: Observer) -> Vec<[f64; 3]> {
    let cmf = observer.cmf();
    let spd = illuminant.spd();
    let mut rows: Vec<[f64; 3]> = cmf
        .iter()
        .zip(spd)
        .map(|(c, &s)| [s * c[0], s * c[1], s * c[2]])
        .collect();
    let norm: f64 = rows
        .iter()
        .enumerate()
        .map(|(i, r)| trapezoid_weight(i) * r[1])
        .sum();
    for r in &mut rows {
        for v in r.iter_mut() {
            *v /= norm;
        }
    }
    rows
}

fn normalise_name(name: &str) -> String {
    let mut key: String = name
        .trim()
        .to_ascii_uppercase()
        .chars()
        .map(|c| if c == '_' { '.' } else { c })
        .filter(|c| !c.is_whitespace())
        .collect();
    if let Some(rest) = key.strip_prefix("CIE") {
        key = rest.trim_start_matches(['.', '-']).to_string();
    }
    // "FL1" … "FL12" (colour-science's names for F1 … F12).
    if let Some(rest) = key.strip_prefix("FL") {
        if !rest.contains('.') && rest.parse::<u32>().is_ok() {
            key = format!("F{rest}");
        }
    }
    key
}

/// XYZ of the unpolarized reflection of `stack` at incidence cos θ₀ under `illuminant`, with
/// `bins` band-averaged bins over 360–830 nm ([`Sampling::Bands`] with default options).
///
/// This plans the stack on every call; to evaluate many angles keep a [`StackColour`].
///
/// # Errors
/// [`Error::InvalidParameter`] for `bins` = 0; the errors of [`Stack::sample`].
pub fn reflection_xyz(
    stack: &Stack,
    cos_theta: f64,
    illuminant: Illuminant,
    observer: Observer,
    bins: usize,
) -> Result<Xyz> {
    let c = StackColour::new(
        stack,
        illuminant,
        observer,
        Sampling::Bands(bins, BandOptions::default()),
    )?;
    Ok(c.reflectance_xyz(cos_theta))
}

/// The colour of a reflection in sRGB: encoded for display, and linear before clamping (so that
/// out-of-gamut colours can be seen).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SrgbReflection {
    /// Encoded sRGB, after the adaptation and the clamping asked for.
    pub encoded: Srgb,
    /// Linear sRGB after the adaptation, before clamping (components may be < 0 or > 1).
    pub linear: LinearSrgb,
}

/// Encoded sRGB of the unpolarized reflection of `stack` at incidence cos θ₀ under `illuminant`
/// (CIE 1931 observer, `bins` band-averaged bins), after `adaptation` and `clamping`, with the
/// unclamped linear sRGB beside it.
///
/// This plans the stack on every call; to evaluate many angles keep a [`StackColour`].
///
/// # Errors
/// As [`reflection_xyz`].
pub fn reflection_srgb(
    stack: &Stack,
    cos_theta: f64,
    illuminant: Illuminant,
    bins: usize,
    adaptation: Adaptation,
    clamping: Clamping,
) -> Result<SrgbReflection> {
    let c = StackColour::new(
        stack,
        illuminant,
        Observer::Cie1931,
        Sampling::Bands(bins, BandOptions::default()),
    )?
    .with_adaptation(adaptation);
    let linear = c.linear_srgb(c.reflectance_xyz(cos_theta));
    Ok(SrgbReflection {
        encoded: linear.encode(clamping),
        linear,
    })
}
