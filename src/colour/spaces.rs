//! Colour spaces: CIE XYZ, CIELAB, linear and encoded sRGB (IEC 61966-2-1), Bradford chromatic
//! adaptation, and the CIEDE2000 colour difference.

use super::data;
#[cfg(not(feature = "std"))]
use crate::float::{FloatFuncs, Sqrt};

/// CIE XYZ tristimulus values, scaled so that the perfect reflector under the illuminant in use
/// has Y = 1.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Xyz {
    /// X.
    pub x: f64,
    /// Y (luminance factor).
    pub y: f64,
    /// Z.
    pub z: f64,
}

/// CIE 1931 (or 1964) chromaticity coordinates x = X/(X + Y + Z), y = Y/(X + Y + Z).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Chromaticity {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
}

impl Xyz {
    /// XYZ from its three components.
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Self { x, y, z }
    }

    /// The chromaticity (x, y) = (X, Y)/(X + Y + Z); (0, 0) for black.
    pub fn chromaticity(&self) -> Chromaticity {
        let sum = self.x + self.y + self.z;
        if sum == 0.0 {
            Chromaticity { x: 0.0, y: 0.0 }
        } else {
            Chromaticity {
                x: self.x / sum,
                y: self.y / sum,
            }
        }
    }

    /// CIELAB relative to the reference white `white` (CIE 015:2018, Eqs. 8.1–8.3).
    ///
    /// # Edge cases
    /// Uses the linear segment f(t) = t/(3δ²) + 4/29 below t = δ³ (δ = 6/29), so black gives
    /// L* = 0 and negative components give finite values. A white with a zero component gives
    /// L*, a*, b* = 0 for the affected terms instead of dividing by zero.
    pub fn to_lab(&self, white: Xyz) -> Lab {
        let ratio = |v: f64, w: f64| if w > 0.0 { v / w } else { 0.0 };
        let fx = lab_f(ratio(self.x, white.x));
        let fy = lab_f(ratio(self.y, white.y));
        let fz = lab_f(ratio(self.z, white.z));
        Lab {
            l: 116.0 * fy - 16.0,
            a: 500.0 * (fx - fy),
            b: 200.0 * (fy - fz),
        }
    }

    /// Bradford chromatic adaptation of this colour from `source_white` to `target_white`
    /// (von Kries scaling in the Bradford cone space).
    pub fn adapt_bradford(&self, source_white: Xyz, target_white: Xyz) -> Xyz {
        apply(&bradford_matrix(source_white, target_white), *self)
    }

    fn as_array(self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }
}

fn lab_f(t: f64) -> f64 {
    const DELTA: f64 = 6.0 / 29.0;
    if t > DELTA * DELTA * DELTA {
        t.cbrt()
    } else {
        t / (3.0 * DELTA * DELTA) + 4.0 / 29.0
    }
}

fn apply(m: &[[f64; 3]; 3], v: Xyz) -> Xyz {
    let v = v.as_array();
    let row = |r: &[f64; 3]| r[0] * v[0] + r[1] * v[1] + r[2] * v[2];
    Xyz::new(row(&m[0]), row(&m[1]), row(&m[2]))
}

fn mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut out = [[0.0; 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    out
}

/// The Bradford cone-response matrix (Lam 1985, as used in ICC v4 and CIECAM97s).
const BRADFORD: [[f64; 3]; 3] = [
    [0.8951, 0.2664, -0.1614],
    [-0.7502, 1.7135, 0.0367],
    [0.0389, -0.0685, 1.0296],
];

/// The inverse of [`BRADFORD`] (computed, not rounded).
fn bradford_inverse() -> [[f64; 3]; 3] {
    let m = &BRADFORD;
    let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    let c = |i: usize, j: usize| {
        let (a, b) = ((i + 1) % 3, (i + 2) % 3);
        let (p, q) = ((j + 1) % 3, (j + 2) % 3);
        m[a][p] * m[b][q] - m[a][q] * m[b][p]
    };
    let mut inv = [[0.0; 3]; 3];
    for (i, row) in inv.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            // Inverse = adjugate / det; adjugate is the transposed cofactor matrix.
            *v = c(j, i) / det;
        }
    }
    inv
}

/// The 3×3 matrix that adapts XYZ from `source_white` to `target_white` by the Bradford
/// transform: M⁻¹ · diag(ρ_t/ρ_s, γ_t/γ_s, β_t/β_s) · M.
///
/// # Edge cases
/// A source white with a zero cone response leaves that channel unscaled.
pub fn bradford_matrix(source_white: Xyz, target_white: Xyz) -> [[f64; 3]; 3] {
    let cone = |w: Xyz| apply(&BRADFORD, w).as_array();
    let (s, t) = (cone(source_white), cone(target_white));
    let mut scale = [[0.0; 3]; 3];
    for i in 0..3 {
        scale[i][i] = if s[i] != 0.0 { t[i] / s[i] } else { 1.0 };
    }
    mul(&bradford_inverse(), &mul(&scale, &BRADFORD))
}

/// CIELAB L*, a*, b* (relative to a stated reference white).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Lab {
    /// Lightness L* (0 black, 100 the white).
    pub l: f64,
    /// a* (green − / red +).
    pub a: f64,
    /// b* (blue − / yellow +).
    pub b: f64,
}

impl Lab {
    /// The CIEDE2000 colour difference ΔE₀₀ to `other` ([`delta_e_2000`]).
    pub fn delta_e_2000(&self, other: &Lab) -> f64 {
        delta_e_2000(*self, *other)
    }
}

/// The CIEDE2000 colour difference ΔE₀₀ between two CIELAB colours, with k_L = k_C = k_H = 1
/// (CIE 142-2001; the implementation follows the notes of Sharma, Wu & Dalal, Color Res. Appl.
/// 30(1), 21–30, 2005: hue angles in [0°, 360°), the mean hue and Δh taken across the 0/360 seam,
/// and h = 0 where a′ = b = 0).
pub fn delta_e_2000(first: Lab, second: Lab) -> f64 {
    let (l1, a1, b1) = (first.l, first.a, first.b);
    let (l2, a2, b2) = (second.l, second.a, second.b);
    let c1 = a1.hypot(b1);
    let c2 = a2.hypot(b2);
    let c_mean = 0.5 * (c1 + c2);
    let c7 = c_mean.powi(7);
    let g = 0.5 * (1.0 - (c7 / (c7 + 25f64.powi(7))).sqrt());
    let a1p = (1.0 + g) * a1;
    let a2p = (1.0 + g) * a2;
    let c1p = a1p.hypot(b1);
    let c2p = a2p.hypot(b2);
    let hue = |b: f64, a: f64| {
        if a == 0.0 && b == 0.0 {
            0.0
        } else {
            let h = b.atan2(a).to_degrees();
            if h < 0.0 { h + 360.0 } else { h }
        }
    };
    let h1p = hue(b1, a1p);
    let h2p = hue(b2, a2p);

    let dl = l2 - l1;
    let dc = c2p - c1p;
    let product = c1p * c2p;
    let dh_angle = if product == 0.0 {
        0.0
    } else {
        let d = h2p - h1p;
        if d > 180.0 {
            d - 360.0
        } else if d < -180.0 {
            d + 360.0
        } else {
            d
        }
    };
    let dh = 2.0 * product.sqrt() * (0.5 * dh_angle).to_radians().sin();

    let l_mean = 0.5 * (l1 + l2);
    let cp_mean = 0.5 * (c1p + c2p);
    let h_mean = if product == 0.0 {
        h1p + h2p
    } else if (h1p - h2p).abs() <= 180.0 {
        0.5 * (h1p + h2p)
    } else if h1p + h2p < 360.0 {
        0.5 * (h1p + h2p + 360.0)
    } else {
        0.5 * (h1p + h2p - 360.0)
    };
    let cos_deg = |d: f64| d.to_radians().cos();
    let t = 1.0 - 0.17 * cos_deg(h_mean - 30.0)
        + 0.24 * cos_deg(2.0 * h_mean)
        + 0.32 * cos_deg(3.0 * h_mean + 6.0)
        - 0.20 * cos_deg(4.0 * h_mean - 63.0);
    let d_theta = 30.0 * (-((h_mean - 275.0) / 25.0).powi(2)).exp();
    let cp7 = cp_mean.powi(7);
    let r_c = 2.0 * (cp7 / (cp7 + 25f64.powi(7))).sqrt();
    let l50 = (l_mean - 50.0).powi(2);
    let s_l = 1.0 + 0.015 * l50 / (20.0 + l50).sqrt();
    let s_c = 1.0 + 0.045 * cp_mean;
    let s_h = 1.0 + 0.015 * cp_mean * t;
    let r_t = -(2.0 * d_theta).to_radians().sin() * r_c;
    let (tl, tc, th) = (dl / s_l, dc / s_c, dh / s_h);
    (tl * tl + tc * tc + th * th + r_t * tc * th)
        .max(0.0)
        .sqrt()
}

/// Linear-light sRGB (IEC 61966-2-1), not clamped: out-of-gamut colours have components < 0 or > 1.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LinearSrgb {
    /// Red.
    pub r: f64,
    /// Green.
    pub g: f64,
    /// Blue.
    pub b: f64,
}

/// How linear sRGB outside [0, 1] is brought into the displayable range before encoding.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Clamping {
    /// Clip each channel to [0, 1] independently (fast; shifts hue for saturated colours).
    #[default]
    Clip,
    /// Mix with the grey of the same luminance Y until no channel is negative, then scale
    /// down uniformly if a channel exceeds 1 (keeps hue and, below Y = 1, luminance).
    Desaturate,
    /// No clamping: encode with the transfer function extended to negative values by odd
    /// symmetry and above 1 by the same power law (for inspection; 8-bit output still clips).
    None,
}

/// How far a linear sRGB colour lies outside the gamut [0, 1]³.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GamutExcess {
    /// The most negative component, as a positive number (0 if none is negative).
    pub below: f64,
    /// How far the largest component exceeds 1 (0 if none does).
    pub above: f64,
}

impl GamutExcess {
    /// Whether the colour is inside the gamut to within `tolerance`.
    pub fn is_within(&self, tolerance: f64) -> bool {
        self.below <= tolerance && self.above <= tolerance
    }
}

impl LinearSrgb {
    /// Linear sRGB from XYZ (Y = 1 for the D65 white) with the XYZ → RGB matrix printed in
    /// IEC 61966-2-1 (the 4-decimal matrix of the standard, from `data/cie/srgb.toml`).
    ///
    /// The standard's own matrix is used rather than the full-precision one derived from the
    /// primaries because it is the normative one, and because with the tabulated D65 white
    /// (xy = 0.31273, 0.32902, slightly off the rounded 0.3127, 0.3290 behind the derived matrix) it
    /// maps the white closer to (1, 1, 1): within 1.7 × 10⁻⁴ against 2.4 × 10⁻⁴.
    pub fn from_xyz(xyz: Xyz) -> Self {
        let v = apply(data::xyz_to_srgb_iec(), xyz);
        Self {
            r: v.x,
            g: v.y,
            b: v.z,
        }
    }

    /// Back to XYZ with the standard's inverse matrix.
    pub fn to_xyz(&self) -> Xyz {
        apply(data::srgb_to_xyz_iec(), Xyz::new(self.r, self.g, self.b))
    }

    /// How far outside [0, 1]³ this colour lies.
    pub fn gamut_excess(&self) -> GamutExcess {
        let lo = self.r.min(self.g).min(self.b);
        let hi = self.r.max(self.g).max(self.b);
        GamutExcess {
            below: (-lo).max(0.0),
            above: (hi - 1.0).max(0.0),
        }
    }

    /// The colour brought into range by `clamping` (unchanged for [`Clamping::None`]).
    pub fn clamped(&self, clamping: Clamping) -> LinearSrgb {
        match clamping {
            Clamping::None => *self,
            Clamping::Clip => LinearSrgb {
                r: self.r.clamp(0.0, 1.0),
                g: self.g.clamp(0.0, 1.0),
                b: self.b.clamp(0.0, 1.0),
            },
            Clamping::Desaturate => {
                // Grey of the same luminance (Y row of the inverse matrix applied to r, g, b).
                let y = self.to_xyz().y.max(0.0);
                let lo = self.r.min(self.g).min(self.b);
                let mut c = [self.r, self.g, self.b];
                if lo < 0.0 {
                    // c + t (y − c) has no negative channel for t = −lo / (y − lo).
                    let t = if y - lo > 0.0 { -lo / (y - lo) } else { 1.0 };
                    for v in &mut c {
                        *v += t * (y - *v);
                    }
                }
                let hi = c[0].max(c[1]).max(c[2]);
                if hi > 1.0 {
                    for v in &mut c {
                        *v /= hi;
                    }
                }
                LinearSrgb {
                    r: c[0].clamp(0.0, 1.0),
                    g: c[1].clamp(0.0, 1.0),
                    b: c[2].clamp(0.0, 1.0),
                }
            }
        }
    }

    /// Encoded (non-linear) sRGB after `clamping`.
    pub fn encode(&self, clamping: Clamping) -> Srgb {
        let c = self.clamped(clamping);
        Srgb {
            r: encode_channel(c.r),
            g: encode_channel(c.g),
            b: encode_channel(c.b),
        }
    }
}

/// The sRGB transfer function (IEC 61966-2-1): 12.92 L for L ≤ 0.0031308, else
/// 1.055 L^(1/2.4) − 0.055; odd-symmetric for negative L.
pub fn encode_channel(linear: f64) -> f64 {
    let a = linear.abs();
    let v = if a <= 0.0031308 {
        12.92 * a
    } else {
        1.055 * a.powf(1.0 / 2.4) - 0.055
    };
    v.copysign(linear)
}

/// The inverse of [`encode_channel`]: V/12.92 for V ≤ 0.04045, else ((V + 0.055)/1.055)^2.4.
pub fn decode_channel(encoded: f64) -> f64 {
    let a = encoded.abs();
    let v = if a <= 0.04045 {
        a / 12.92
    } else {
        ((a + 0.055) / 1.055).powf(2.4)
    };
    v.copysign(encoded)
}

/// Encoded (non-linear) sRGB, nominally in [0, 1] (outside it only with [`Clamping::None`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Srgb {
    /// Red.
    pub r: f64,
    /// Green.
    pub g: f64,
    /// Blue.
    pub b: f64,
}

impl Srgb {
    /// 8-bit code values round(255 V), with V clipped to [0, 1] first.
    pub fn to_u8(&self) -> [u8; 3] {
        let q = |v: f64| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
        [q(self.r), q(self.g), q(self.b)]
    }

    /// Back to linear light (no clamping).
    pub fn to_linear(&self) -> LinearSrgb {
        LinearSrgb {
            r: decode_channel(self.r),
            g: decode_channel(self.g),
            b: decode_channel(self.b),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 34 CIEDE2000 test pairs of G. Sharma, W. Wu, E. N. Dalal (2005), Table 1
    /// (`data/cie/README.md`): pair, L*a*b* of both colours, ΔE₀₀.
    const SHARMA_2005_CSV: &str = include_str!("../../data/cie/ciede2000_sharma2005.csv");

    #[test]
    fn ciede2000_reproduces_the_sharma_pairs() {
        let pairs: Vec<Vec<f64>> = SHARMA_2005_CSV
            .lines()
            .skip(1)
            .filter(|l| !l.trim().is_empty())
            .map(|l| l.split(',').map(|v| v.trim().parse().unwrap()).collect())
            .collect();
        assert_eq!(pairs.len(), 34);
        for p in &pairs {
            let a = Lab {
                l: p[1],
                a: p[2],
                b: p[3],
            };
            let b = Lab {
                l: p[4],
                a: p[5],
                b: p[6],
            };
            let d = delta_e_2000(a, b);
            // The published ΔE00 has 4 decimals: ±1e-4 (half a unit in the last place plus rounding).
            assert!((d - p[7]).abs() <= 1e-4, "pair {}: {d} vs {}", p[0], p[7]);
            assert!(
                (delta_e_2000(b, a) - d).abs() < 1e-12,
                "symmetry, pair {}",
                p[0]
            );
        }
        let lab = Lab {
            l: 50.0,
            a: 10.0,
            b: -5.0,
        };
        assert_eq!(delta_e_2000(lab, lab), 0.0);
    }
}
