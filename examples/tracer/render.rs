//! Rendering on all cores, colour conversion to sRGB, PNG output and per-object colour statistics.

use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use multifilm::colour::{
    Clamping, Illuminant, LinearSrgb, Observer, SpectralWeights, Srgb, Xyz, bradford_matrix,
};

use crate::scene::{Layout, Panel, Role};
use crate::shading::{intersect, trace};
use crate::spectrum::{BINS, LAMP, Spectrum, bins};

/// "No single object covers this pixel" in the object-id buffer.
pub const NO_OBJECT: u32 = u32::MAX;

/// A rendered image: 8-bit sRGB pixels and, per pixel, the object every sample hit.
pub struct Image {
    pub width: usize,
    pub height: usize,
    /// Row-major RGB triples.
    pub rgb: Vec<[u8; 3]>,
    /// Row-major object ids: `panel_index << 16 | object_index`, or [`NO_OBJECT`] when the
    /// samples of the pixel hit different objects (edges) or nothing.
    pub ids: Vec<u32>,
    /// Whether any sample produced a non-finite radiance (must never happen).
    pub non_finite: bool,
}

impl Image {
    /// An empty image of that size, its pixels to be pushed row by row.
    pub fn new(width: usize, height: usize) -> Self {
        Self {
            width,
            height,
            rgb: Vec::with_capacity(width * height),
            ids: Vec::with_capacity(width * height),
            non_finite: false,
        }
    }
}

/// The sample positions in a pixel: an n×n grid when `spp` is a square (2×2 for 4, like the
/// paper), else the first `spp` points of the R2 low-discrepancy sequence. Deterministic.
pub fn sample_offsets(spp: usize) -> Vec<(f64, f64)> {
    let root = (spp as f64).sqrt().round() as usize;
    if root * root == spp {
        let mut v = Vec::with_capacity(spp);
        for j in 0..root {
            for i in 0..root {
                v.push((
                    (i as f64 + 0.5) / root as f64,
                    (j as f64 + 0.5) / root as f64,
                ));
            }
        }
        v
    } else {
        // R2 sequence (the plastic number's powers).
        let g = 1.324_717_957_244_746_f64;
        let (a1, a2) = (1.0 / g, 1.0 / (g * g));
        (0..spp)
            .map(|i| {
                let k = i as f64 + 1.0;
                ((0.5 + a1 * k).fract(), (0.5 + a2 * k).fract())
            })
            .collect()
    }
}

/// Runs `row` for every row of an image of `height` rows on the current rayon pool, in order; a
/// progress bar appears on stderr once the work has taken a second (if `progress`).
pub fn rows_in_parallel<T: Send>(
    height: usize,
    progress: bool,
    row: impl Fn(usize) -> T + Sync + Send,
) -> Vec<T> {
    let bar = ProgressBar::with_draw_target(Some(height as u64), ProgressDrawTarget::hidden());
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {percent:>3}% rows, {elapsed} elapsed, ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let shown = AtomicBool::new(false);
    let start = Instant::now();
    let rows = (0..height)
        .into_par_iter()
        .map(|y| {
            let out = row(y);
            if progress {
                bar.inc(1);
                if !shown.load(Ordering::Relaxed) && start.elapsed() > Duration::from_secs(1) {
                    shown.store(true, Ordering::Relaxed);
                    bar.set_draw_target(ProgressDrawTarget::stderr());
                }
            }
            out
        })
        .collect();
    bar.finish_and_clear();
    rows
}

/// The panel that covers pixel (x, y), with its index.
pub fn panel_at(layout: &Layout, x: usize, y: usize) -> (usize, &Panel) {
    layout
        .panels
        .iter()
        .enumerate()
        .find(|(_, p)| x >= p.x0 && x < p.x1 && y >= p.y0 && y < p.y1)
        .expect("the panels tile the image")
}

/// Folds one sample's object id into a pixel's: the same object every time, or [`NO_OBJECT`].
pub fn merge_id(id: Option<u32>, hit: u32) -> Option<u32> {
    match id {
        None => Some(hit),
        Some(prev) if prev == hit => Some(hit),
        Some(_) => Some(NO_OBJECT),
    }
}

/// Renders a layout with `spp` samples per pixel (Whitted mode) on the current rayon pool; a
/// progress bar appears on stderr once the render has taken a second (if `progress`).
pub fn render(layout: &Layout, spp: usize, colour: &Colour, progress: bool) -> Image {
    let (width, height) = (layout.width, layout.height);
    let offsets = sample_offsets(spp.max(1));
    let rows = rows_in_parallel(height, progress, |y| {
        let mut rgb = Vec::with_capacity(width);
        let mut ids = Vec::with_capacity(width);
        let mut non_finite = false;
        for x in 0..width {
            let (pi, panel) = panel_at(layout, x, y);
            let (pw, ph) = ((panel.x1 - panel.x0) as f64, (panel.y1 - panel.y0) as f64);
            let mut sum = Spectrum::ZERO;
            let mut id = None;
            for &(dx, dy) in &offsets {
                let u = ((x - panel.x0) as f64 + dx) / pw;
                let v = ((y - panel.y0) as f64 + dy) / ph;
                let ray = panel.scene.camera.ray(u, v);
                let hit = intersect(&panel.scene, &ray, f64::INFINITY)
                    .map_or(NO_OBJECT, |(_, i)| ((pi as u32) << 16) | i as u32);
                id = merge_id(id, hit);
                let s = trace(&panel.scene, &ray, 0, 1.0);
                non_finite |= !s.is_finite();
                sum += s;
            }
            let mean = sum.scaled(1.0 / offsets.len() as f32);
            rgb.push(colour.srgb8(&mean));
            ids.push(id.unwrap_or(NO_OBJECT));
        }
        (rgb, ids, non_finite)
    });
    let mut image = Image::new(width, height);
    for (rgb, ids, nf) in rows {
        image.rgb.extend(rgb);
        image.ids.extend(ids);
        image.non_finite |= nf;
    }
    image
}

/// Writes `image` as an 8-bit RGB PNG.
///
/// # Errors
/// I/O and encoding errors, as text.
pub fn write_png(image: &Image, path: &std::path::Path) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut encoder = png::Encoder::new(
        std::io::BufWriter::new(file),
        image.width as u32,
        image.height as u32,
    );
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder
        .write_header()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let data: Vec<u8> = image.rgb.iter().flatten().copied().collect();
    writer
        .write_image_data(&data)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    writer
        .finish()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(())
}

/// Reads an 8-bit RGB or RGBA PNG.
///
/// # Errors
/// I/O and decoding errors, or another pixel format, as text.
pub fn read_png(path: &std::path::Path) -> Result<(usize, usize, Vec<[u8; 3]>), String> {
    let fail = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let file = std::fs::File::open(path).map_err(|e| fail(&e))?;
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .map_err(|e| fail(&e))?;
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).map_err(|e| fail(&e))?;
    let channels = match (info.color_type, info.bit_depth) {
        (png::ColorType::Rgb, png::BitDepth::Eight) => 3,
        (png::ColorType::Rgba, png::BitDepth::Eight) => 4,
        other => return Err(fail(&format!("unsupported PNG format {other:?}"))),
    };
    let pixels = buf[..info.buffer_size()]
        .chunks_exact(channels)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    Ok((info.width as usize, info.height as usize, pixels))
}

/// CIEDE2000 between two images of the same size, pixel by pixel: (mean, 99th percentile, max,
/// the index of the pixel with the max).
pub fn delta_e_2000(a: &[[u8; 3]], b: &[[u8; 3]]) -> (f64, f64, f64, usize) {
    let lab = |p: [u8; 3]| {
        let [l, a, b] = lab_of_srgb8(p);
        multifilm::colour::Lab { l, a, b }
    };
    let d: Vec<f64> = a
        .iter()
        .zip(b)
        .map(|(&x, &y)| lab(x).delta_e_2000(&lab(y)))
        .collect();
    let worst = (0..d.len())
        .max_by(|&i, &j| d[i].total_cmp(&d[j]))
        .unwrap_or(0);
    let mut sorted = d.clone();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len().max(1);
    let mean = sorted.iter().sum::<f64>() / n as f64;
    let p99 = sorted
        .get((n * 99 / 100).min(n - 1))
        .copied()
        .unwrap_or(0.0);
    (mean, p99, sorted.last().copied().unwrap_or(0.0), worst)
}

/// Colour statistics of the pixels of one labelled object.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectStats {
    pub label: String,
    pub role: Role,
    /// Pixels whose samples all hit this object.
    pub pixels: usize,
    /// Mean CIELAB chroma C*ab (D65 white) of those pixels, from their 8-bit sRGB values.
    pub mean_chroma: f64,
    /// The 90th percentile of C*ab.
    pub p90_chroma: f64,
    /// √(var a* + var b*) over those pixels: how widely their colours spread in the a*b* plane.
    pub ab_spread: f64,
    /// How many of the twelve 30° hue sectors hold at least 2% of the object's pixels with
    /// C*ab ≥ 10.
    pub hue_sectors: usize,
}

/// 8-bit sRGB of `xyz` adapted by the matrix `m` (to D65), out-of-gamut colours desaturated.
pub fn srgb8_adapted(m: &[[f64; 3]; 3], xyz: Xyz) -> [u8; 3] {
    let row = |r: &[f64; 3]| r[0] * xyz.x + r[1] * xyz.y + r[2] * xyz.z;
    let adapted = Xyz::new(row(&m[0]), row(&m[1]), row(&m[2]));
    LinearSrgb::from_xyz(adapted)
        .encode(Clamping::Desaturate)
        .to_u8()
}

/// The D65 white of the 1931 observer (the white every render is adapted to).
pub fn d65() -> Xyz {
    d65_white()
}

/// CIELAB (D65) of an 8-bit sRGB colour.
pub fn lab_of_srgb8(rgb: [u8; 3]) -> [f64; 3] {
    Colour::lab_of_srgb8(rgb)
}

/// The statistics of every labelled film object of the image.
pub fn object_stats(layout: &Layout, image: &Image) -> Vec<ObjectStats> {
    let mut out: Vec<(ObjectStats, Vec<[f64; 3]>)> = Vec::new();
    for (rgb, &id) in image.rgb.iter().zip(&image.ids) {
        if id == NO_OBJECT {
            continue;
        }
        let (pi, oi) = ((id >> 16) as usize, (id & 0xffff) as usize);
        let object = &layout.panels[pi].scene.objects[oi];
        if !matches!(object.role, Role::Coated | Role::Uncoated) {
            continue;
        }
        let slot = match out.iter().position(|(s, _)| s.label == object.label) {
            Some(i) => i,
            None => {
                out.push((
                    ObjectStats {
                        label: object.label.clone(),
                        role: object.role,
                        pixels: 0,
                        mean_chroma: 0.0,
                        p90_chroma: 0.0,
                        ab_spread: 0.0,
                        hue_sectors: 0,
                    },
                    Vec::new(),
                ));
                out.len() - 1
            }
        };
        out[slot].1.push(lab_of_srgb8(*rgb));
    }
    out.into_iter()
        .map(|(mut s, labs)| {
            let mut chroma: Vec<f64> = labs.iter().map(|l| l[1].hypot(l[2])).collect();
            s.pixels = labs.len();
            s.mean_chroma = chroma.iter().sum::<f64>() / chroma.len().max(1) as f64;
            chroma.sort_by(f64::total_cmp);
            s.p90_chroma = chroma
                .get((chroma.len() * 9 / 10).min(chroma.len().saturating_sub(1)))
                .copied()
                .unwrap_or(0.0);
            let count = labs.len().max(1) as f64;
            let mean_a = labs.iter().map(|l| l[1]).sum::<f64>() / count;
            let mean_b = labs.iter().map(|l| l[2]).sum::<f64>() / count;
            let var = labs
                .iter()
                .map(|l| (l[1] - mean_a).powi(2) + (l[2] - mean_b).powi(2))
                .sum::<f64>()
                / count;
            s.ab_spread = var.sqrt();
            let mut sectors = [0usize; 12];
            for l in &labs {
                if l[1].hypot(l[2]) >= 10.0 {
                    let h = l[2].atan2(l[1]).to_degrees().rem_euclid(360.0);
                    sectors[((h / 30.0) as usize).min(11)] += 1;
                }
            }
            s.hue_sectors = sectors
                .iter()
                .filter(|&&c| c > 0 && c as f64 >= 0.02 * labs.len() as f64)
                .count();
            s
        })
        .collect()
}

/// Prints the statistics as a Markdown table.
pub fn print_stats(stats: &[ObjectStats], out: &mut impl Write) -> std::io::Result<()> {
    writeln!(
        out,
        "| object | pixels | mean C*ab | 90th pct C*ab | a*b* spread | hue sectors (of 12) |"
    )?;
    writeln!(out, "|---|---:|---:|---:|---:|---:|")?;
    for s in stats {
        writeln!(
            out,
            "| {} | {} | {:.1} | {:.1} | {:.1} | {} |",
            s.label, s.pixels, s.mean_chroma, s.p90_chroma, s.ab_spread, s.hue_sectors
        )?;
    }
    Ok(())
}

/// Spectrum → CIE XYZ (1931 observer, lamp spectrum CIE F8) → Bradford to D65 → sRGB.
///
/// The tracer's spectra are radiances relative to the lamp, one mean per wavelength bin, so a
/// bin's XYZ weight is k ∫ S_F8 (x̄, ȳ, z̄) dλ over the bin, k = 1/∫ S_F8 ȳ dλ
/// ([`SpectralWeights::for_bins`]): a white Lambertian surface with irradiance π has Y = 1.
/// Bradford adaptation from F8's white to D65's makes that surface neutral in sRGB (a camera
/// white-balanced for the lamp); out-of-gamut colours are desaturated toward the grey of their
/// luminance rather than clipped per channel, which keeps their hue.
pub struct Colour {
    weights: SpectralWeights,
    adaptation: [[f64; 3]; 3],
}

impl Default for Colour {
    fn default() -> Self {
        Self::new()
    }
}

/// The CIELAB reference white: D65, 1931 observer (the white of the adapted image).
fn d65_white() -> Xyz {
    Illuminant::d65().white(Observer::Cie1931)
}

impl Colour {
    /// The conversion for the tracer's bins.
    pub fn new() -> Self {
        let lamp = Illuminant::from_name(LAMP).expect("the CIE F8 illuminant is built in");
        let weights = SpectralWeights::for_bins(&bins(), lamp, Observer::Cie1931);
        let adaptation = bradford_matrix(lamp.white(Observer::Cie1931), d65_white());
        Self {
            weights,
            adaptation,
        }
    }

    /// CIE XYZ of a spectrum relative to the lamp (before adaptation).
    pub fn xyz(&self, s: &Spectrum) -> Xyz {
        let values: [f64; BINS] = s.0.map(f64::from);
        self.weights.xyz(&values)
    }

    /// 8-bit sRGB of a spectrum.
    pub fn srgb8(&self, s: &Spectrum) -> [u8; 3] {
        srgb8_adapted(&self.adaptation, self.xyz(s))
    }

    /// CIELAB (D65 white) of an 8-bit sRGB colour.
    pub fn lab_of_srgb8(rgb: [u8; 3]) -> [f64; 3] {
        let [r, g, b] = rgb.map(|c| c as f64 / 255.0);
        let lab = Srgb { r, g, b }.to_linear().to_xyz().to_lab(d65_white());
        [lab.l, lab.a, lab.b]
    }
}
