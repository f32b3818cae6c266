//! The raw little-endian f32 export of a spectral table, for GPU textures.
//!
//! Layout (every field little-endian; `docs/tables.md` has the same table and a shader sketch):
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 8 | magic `MFTABLE\0` |
//! | 8 | 4 | u32 layout version (1) |
//! | 12 | 4 | u32 channel count C |
//! | 16 | 4 | u32 angle node count NA |
//! | 20 | 4 | u32 wavelength node count NW |
//! | 24 | 4 | u32 angle coordinate: 0 cos θ₀, 1 θ₀ (rad), 2 sin θ₀, 3 sin² θ₀ |
//! | 28 | 4 | u32 flags: bit 0 angle axis uniform, bit 1 wavelength axis uniform |
//! | 32 | 4·C | u32 channel codes: 3·quantity + polarization (quantity 0 R, 1 T; polarization 0 s, 1 p, 2 unpolarized) |
//! | 32 + 4C | 4·NA | f32 angle node coordinates, increasing |
//! | … | 4·NW | f32 wavelength nodes in nm, increasing |
//! | … | 4·C·NA·NW | f32 values: channel-major, then angle node, then wavelength node (fastest) |
//!
//! Each channel is thus an NW-wide, NA-high texture (one array layer per channel). With uniform
//! axes a shader samples it with hardware bilinear filtering at texel coordinate
//! `(x + 0.5) / N` where `x = (coordinate − first node) / (last − first) · (N − 1)`; with a
//! non-uniform axis it first maps the coordinate to a fractional node index through the node list
//! (a 1-D texture), which is what [`super::Axis::locate`] does.

//!
//! A [`ColourTable`] exports as magic `MFCOLOR\0`, u32 layout version (1), u32 node count N, u32
//! quantity (0 R, 1 T), then N f32 cos θ₀ nodes (uniform, increasing) and N × 6 f32 values
//! `[X, Y, Z, R, G, B]` per node (linear sRGB): a 1-D texture of two RGB texels per node, or of
//! RGBA texels after padding, sampled with linear filtering at `(x + 0.5)/N`,
//! `x = (cos θ₀ − first)/(last − first)·(N − 1)`.

use super::{AngleParam, ColourTable, Polarization, Quantity, SpectralTable, TableValue};
use crate::prelude::*;

/// The first 8 bytes of a raw spectral-table export.
pub const RAW_MAGIC: [u8; 8] = *b"MFTABLE\0";
/// The first 8 bytes of a raw colour-table export.
pub const RAW_COLOUR_MAGIC: [u8; 8] = *b"MFCOLOR\0";

impl ColourTable {
    /// The table as raw little-endian f32 (layout in the module docs and `docs/tables.md`).
    pub fn to_raw_f32(&self) -> Vec<u8> {
        let n = self.axis().len();
        let mut out = Vec::with_capacity(20 + 4 * (n + self.values().len()));
        out.extend_from_slice(&RAW_COLOUR_MAGIC);
        let q = match self.quantity() {
            Quantity::Reflectance => 0u32,
            Quantity::Transmittance => 1,
        };
        for v in [1u32, n as u32, q] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        for &x in self.axis().nodes() {
            out.extend_from_slice(&(x as f32).to_le_bytes());
        }
        for &v in self.values() {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out
    }
}

impl<T: TableValue> SpectralTable<T> {
    /// The table as raw little-endian f32 (layout in the module docs and `docs/tables.md`).
    pub fn to_raw_f32(&self) -> Vec<u8> {
        let c = self.channels().len();
        let na = self.angle_axis().len();
        let nw = self.wavelength_axis().len();
        let mut out = Vec::with_capacity(32 + 4 * (c + na + nw + self.values().len()));
        out.extend_from_slice(&RAW_MAGIC);
        let param = match self.angle_param() {
            AngleParam::CosTheta => 0u32,
            AngleParam::Theta => 1,
            AngleParam::SinTheta => 2,
            AngleParam::SinSquared => 3,
        };
        let flags = u32::from(self.angle_axis().is_uniform())
            | (u32::from(self.wavelength_axis().is_uniform()) << 1);
        for v in [1u32, c as u32, na as u32, nw as u32, param, flags] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        for ch in self.channels() {
            let q = match ch.quantity {
                Quantity::Reflectance => 0u32,
                Quantity::Transmittance => 1,
            };
            let p = match ch.polarization {
                Polarization::S => 0u32,
                Polarization::P => 1,
                Polarization::Unpolarized => 2,
            };
            out.extend_from_slice(&(3 * q + p).to_le_bytes());
        }
        for &x in self
            .angle_axis()
            .nodes()
            .iter()
            .chain(self.wavelength_axis().nodes())
        {
            out.extend_from_slice(&(x as f32).to_le_bytes());
        }
        for &v in self.values() {
            out.extend_from_slice(&(v.to_f64() as f32).to_le_bytes());
        }
        out
    }
}
