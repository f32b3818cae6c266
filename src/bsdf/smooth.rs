//! The smooth film (the paper's Eq. 7): a delta reflection of weight k_r = R in the mirror
//! direction and, on a transparent substrate, a delta transmission of weight k_t along the
//! refracted direction (issue 14).
//!
//! - **Both sides.** ωo with z ≥ 0 sees the stack from the ambient medium; ωo with z < 0 (light
//!   arriving from inside a transparent substrate) sees the reversed stack, with total internal
//!   reflection where the ambient side has no propagating wave (R = 1 on a lossless film, k_t = 0).
//!   Below an opaque substrate nothing is sampled.
//! - **Per hit.** R and T at the hero wavelengths come from [`Coating`]'s per-hit path (the
//!   wavelengths are its SIMD lanes), with every layer thickness scaled by
//!   [`Hit::thickness_scale`] (the `*_scaled` calls): a thickness texture costs nothing extra.
//! - **Transport.** [`Transport::Radiance`] by default: k_t = T·(n_o/n_i)², n_o the index on ωo's
//!   side and n_i on ωi's; [`Transport::Importance`] gives k_t = T ([`SmoothOptions`]).
//! - **Lobe choice.** u₀ picks reflection with probability R̄/(R̄ + T̄), the hero-averaged R and T
//!   (flux, without the η² factor), so a sample's throughput f/pdf has a bounded spread.
//! - **Which substrate transmits.** A substrate transmits when its k stays ≤
//!   [`DEFAULT_TRANSPARENT_K`] (10⁻⁴) over the prepared range ([`SubstrateRule`]): its k is
//!   then dropped for the film (R and T change by O(k); `tests/bsdf_smooth.rs` measures it) and
//!   left to the renderer as bulk absorption, α = 4πk/λ along the path inside
//!   ([`SmoothFilm::dropped_substrate_k`] says how much was dropped). The library's N-BK7 (k ≈ 1e-8)
//!   and water therefore transmit; metals, silicon and any k > 10⁻⁴ are opaque. A per-stack
//!   choice overrides the threshold, including [`SubstrateRule::Opaque`].
//! - **Dispersion of the refracted direction.** One sample has one direction: the transmission
//!   direction is that of the hit's first (hero) wavelength, and every wavelength's k_t is
//!   reported along it (the angular spread of dispersion is neglected). Where the hero wavelength
//!   is totally internally reflected there is no transmission lobe at all. A renderer that traces
//!   dispersion terminates the secondary wavelengths on a transmission (pbrt-v4's
//!   `TerminateSecondary`), or asks [`SmoothFilm::refracted`] per wavelength.
//! - **Tables.** [`SmoothFilm::with_table`] looks R and T up in tables over (cos θ, λ) for hits
//!   at the stack's own thickness (faster, at the tables' stated error); other thickness scales
//!   stay direct.
//! - **A rough stack is an error** ([`Error::InvalidParameter`]): render it with
//!   [`super::he_torrance::HeTorranceFilm`], or pass [`Stack::smooth`] to ignore its roughness
//!   deliberately.
//!
//! # Examples
//! ```
//! use multifilm::bsdf::{Bsdf, Hit, Lobe, smooth::SmoothFilm};
//! use multifilm::{Layer, Material, Stack};
//! // A 300 nm film of n = 1.4 on glass (n = 1.5), lossless: R + T = 1 at every wavelength.
//! let film = Layer::new(Material::constant(1.4, 0.0)?, 300.0);
//! let stack = Stack::with_ambient_index(1.0, vec![film], Material::constant(1.5, 0.0)?)?;
//! let bsdf = SmoothFilm::new(&stack)?;
//! let hero = [400.0, 517.5, 635.0, 752.5];
//! let hit = Hit::new(&hero);
//! let wo = [0.5, 0.0, 0.866];
//! let (mut kr, mut kt) = ([0.0; 4], [0.0; 4]);
//! let dirs = bsdf.deltas(&hit, wo, &mut kr, &mut kt);
//! assert!(dirs.reflection.is_some() && dirs.transmission.is_some());
//! // Radiance mode: k_t = T / n² seen from air, so R + n²·k_t = 1.
//! for (r, t) in kr.iter().zip(&kt) {
//!     assert!((r + 1.5 * 1.5 * t - 1.0).abs() < 1e-12);
//! }
//! // A sample: u₀ picks the lobe; its throughput is f / pdf.
//! let mut f = [0.0; 4];
//! let s = bsdf.sample(&hit, wo, [0.99, 0.5, 0.5], &mut f).unwrap();
//! assert_eq!(s.lobe, Lobe::DeltaTransmission);
//! assert!(s.wi[2] < 0.0);
//! # Ok::<(), multifilm::Error>(())
//! ```

#[cfg(not(feature = "std"))]
use crate::float::Sqrt;
use crate::prelude::*;

use alloc::borrow::Cow;

use super::{Bsdf, DeltaDirections, Hit, Lobe, Sample, Transport, Vec3, mirror, unit};
use crate::coating::DEFAULT_RANGE_NM;
use crate::error::{Error, Result};
use crate::table::{Channel, SpectralTable, TableSpec};
use crate::{Coating, Dispersion, Material, NkTable, OutOfRange, Response, Stack};

/// The largest substrate k (over the prepared range) for which [`SubstrateRule`]'s default
/// drops the absorption and transmits: 10⁻⁴, an absorption length λ/(4πk) ≥ 0.29 mm at
/// 360 nm, where dropping k changes the film's R and T by O(k).
pub const DEFAULT_TRANSPARENT_K: f64 = 1e-4;

/// Whether a [`SmoothFilm`]'s substrate transmits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SubstrateRule {
    /// The substrate transmits if its k is at most this at every wavelength of the prepared
    /// range (its k is then dropped for the film and left to the renderer as bulk absorption);
    /// otherwise it is opaque. 0 transmits only substrates with k = 0.
    TransparentBelowK(f64),
    /// The substrate never transmits (a painted back, or a thick absorber).
    Opaque,
}

impl Default for SubstrateRule {
    fn default() -> Self {
        Self::TransparentBelowK(DEFAULT_TRANSPARENT_K)
    }
}

/// How a [`SmoothFilm`] is built ([`SmoothFilm::with_options`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothOptions {
    /// The prepared wavelength range in nm ([`DEFAULT_RANGE_NM`] by default).
    pub range_nm: (f64, f64),
    /// What the transmission weight carries ([`Transport::Radiance`] by default).
    pub transport: Transport,
    /// Which substrate transmits.
    pub substrate: SubstrateRule,
}

impl Default for SmoothOptions {
    fn default() -> Self {
        Self {
            range_nm: DEFAULT_RANGE_NM,
            transport: Transport::Radiance,
            substrate: SubstrateRule::default(),
        }
    }
}

/// The smooth film BSDF of Eq. 7 (see the [module docs](self)).
#[derive(Debug, Clone)]
pub struct SmoothFilm {
    /// The stack seen from the ambient side (ωo.z ≥ 0).
    front: Coating,
    /// The reversed stack (ωo.z < 0), present iff the substrate transmits.
    back: Option<Coating>,
    transport: Transport,
    dropped_k: f64,
    /// The stack the coatings were built from (the substrate's k dropped where it transmits).
    stack: Stack,
    /// Tables of R (and T) for the front and the back ([`SmoothFilm::with_table`]).
    tables: Option<Tables>,
}

/// The tables of [`SmoothFilm::with_table`]: channel 0 is R, channel 1 T (where it transmits).
#[derive(Debug, Clone)]
struct Tables {
    front: SpectralTable<f64>,
    back: Option<SpectralTable<f64>>,
}

/// What one side of the film is evaluated with at one hit: its coating, or its table when the
/// film has one and the hit keeps the stack's own thickness.
#[derive(Clone, Copy)]
struct Facing<'a> {
    coating: &'a Coating,
    table: Option<&'a SpectralTable<f64>>,
}

/// Wavelengths per evaluation group (the coating's SIMD group of 4).
const GROUP: usize = 4;
/// Transmission weights kept from the first pass of [`SmoothFilm::sample`]; hits with more
/// wavelengths recompute them when the transmission is chosen.
const KEPT: usize = 8;

impl SmoothFilm {
    /// The film over [`DEFAULT_RANGE_NM`] with the default options.
    ///
    /// # Errors
    /// As [`SmoothFilm::with_options`].
    pub fn new(stack: &Stack) -> Result<Self> {
        Self::with_options(stack, SmoothOptions::default())
    }

    /// The film over [min_nm, max_nm] with the default options.
    ///
    /// # Errors
    /// As [`SmoothFilm::with_options`].
    pub fn with_range_nm(stack: &Stack, min_nm: f64, max_nm: f64) -> Result<Self> {
        Self::with_options(
            stack,
            SmoothOptions {
                range_nm: (min_nm, max_nm),
                ..SmoothOptions::default()
            },
        )
    }

    /// The film built with `options`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a rough stack (see the module docs) or a threshold k that
    /// is negative or not finite; otherwise as [`Coating::with_range_nm`] (for the stack and,
    /// where the substrate transmits, its reversal).
    pub fn with_options(stack: &Stack, options: SmoothOptions) -> Result<Self> {
        if stack.roughness().is_some() {
            return Err(Error::InvalidParameter {
                what: "SmoothFilm stack".to_string(),
                reason: "the stack is rough: use bsdf::he_torrance::HeTorranceFilm, or \
                         Stack::smooth() to render it as a smooth film deliberately"
                    .to_string(),
            });
        }
        let (lo, hi) = options.range_nm;
        let front = Coating::with_range_nm(stack, lo, hi)?;
        let k_max = match options.substrate {
            SubstrateRule::Opaque => None,
            SubstrateRule::TransparentBelowK(k) => {
                if !(k.is_finite() && k >= 0.0) {
                    return Err(Error::InvalidParameter {
                        what: "SmoothFilm transparent-substrate k".to_string(),
                        reason: format!("{k} is not a finite k ≥ 0"),
                    });
                }
                Some(k)
            }
        };
        let substrate_k = max_k(stack.substrate(), options.range_nm)?;
        let (front, back, dropped_k, stack) = match k_max {
            Some(k) if substrate_k <= k => {
                let clear = Stack::new(
                    stack.ambient().clone(),
                    stack.layers().to_vec(),
                    without_absorption(stack.substrate())?,
                )?;
                (
                    Coating::with_range_nm(&clear, lo, hi)?,
                    Some(Coating::with_range_nm(&clear.reversed()?, lo, hi)?),
                    substrate_k,
                    clear,
                )
            }
            _ => (front, None, 0.0, stack.clone()),
        };
        Ok(Self {
            front,
            back,
            transport: options.transport,
            dropped_k,
            stack,
            tables: None,
        })
    }

    /// The same film with R and T also tabulated over (cos θ, λ) by [`SpectralTable::build`] with
    /// `spec`'s grid and tolerance (its channels and wavelength range are set here: R, T where
    /// the substrate transmits, the film's range), for the front and, where the substrate
    /// transmits, the back. A hit with the stack's own thickness (scale 1) then looks its weights
    /// up in the tables (bilinear; their error is [`SmoothFilm::table_max_error`]); a hit with
    /// another thickness scale is still evaluated directly (a table is for one thickness). The
    /// lobe choice and directions are unchanged.
    ///
    /// # Errors
    /// As [`SpectralTable::build`].
    pub fn with_table(mut self, spec: &TableSpec) -> Result<Self> {
        let (lo, hi) = self.front.range_nm();
        let channels: &[Channel] = if self.back.is_some() {
            &[Channel::R, Channel::T]
        } else {
            &[Channel::R]
        };
        let spec = spec
            .clone()
            .with_channels(channels)
            .with_wavelength_range_nm(lo, hi);
        let front = SpectralTable::build(&self.stack, &spec)?;
        let back = match self.back {
            Some(_) => Some(SpectralTable::build(&self.stack.reversed()?, &spec)?),
            None => None,
        };
        self.tables = Some(Tables { front, back });
        Ok(self)
    }

    /// The largest |table − direct| the tables' builds found at their check points (front and
    /// back; see [`crate::table::BuildReport::max_error_checked`]); `None` without tables or
    /// where a build did not check.
    pub fn table_max_error(&self) -> Option<f64> {
        let t = self.tables.as_ref()?;
        let front = t.front.report().max_error_checked?;
        match &t.back {
            Some(b) => Some(front.max(b.report().max_error_checked?)),
            None => Some(front),
        }
    }

    /// Whether the substrate transmits (a delta transmission exists, and light from inside
    /// meets the reversed stack).
    pub fn transmits(&self) -> bool {
        self.back.is_some()
    }

    /// What the transmission weight carries.
    pub fn transport(&self) -> Transport {
        self.transport
    }

    /// The largest substrate k over the range that was dropped to let the substrate transmit
    /// (0 for an opaque substrate or one with k = 0): the renderer's bulk absorption
    /// α = 4πk/λ inside the substrate.
    pub fn dropped_substrate_k(&self) -> f64 {
        self.dropped_k
    }

    /// The refracted direction of `wo` at one wavelength (`None` for a degenerate ωo, an opaque
    /// substrate or total internal reflection): what a renderer tracing dispersion uses per
    /// wavelength.
    pub fn refracted(&self, wo: Vec3, wavelength_nm: f64) -> Option<Vec3> {
        let (wo, facing) = self.side(wo, 1.0)?;
        self.back.as_ref()?;
        refract(wo, facing.coating, wavelength_nm)
    }

    /// ωo normalised and what the side it is on is evaluated with at thickness scale `scale`;
    /// `None` for a degenerate ωo or below an opaque substrate.
    #[inline]
    fn side(&self, wo: Vec3, scale: f64) -> Option<(Vec3, Facing<'_>)> {
        let wo = unit(wo)?;
        let tables = self.tables.as_ref().filter(|_| scale == 1.0);
        Some(if wo[2] < 0.0 {
            let coating = self.back.as_ref()?;
            let table = tables.and_then(|t| t.back.as_ref());
            (wo, Facing { coating, table })
        } else {
            let table = tables.map(|t| &t.front);
            let coating = &self.front;
            (wo, Facing { coating, table })
        })
    }

    /// The radiance factor (n_o/n_i)² at one wavelength for the coating ωo sees.
    #[inline]
    fn factor(&self, coating: &Coating, wavelength_nm: f64) -> f64 {
        match self.transport {
            Transport::Importance => 1.0,
            Transport::Radiance => {
                let eta = coating.ambient_index_at(wavelength_nm)
                    / coating.substrate_index_at(wavelength_nm).re;
                eta * eta
            }
        }
    }

    /// R into `kr` and k_t into `kt` (from wavelength `from` of the hit on; `kt` may be shorter
    /// than `kr`: the rest are summed only); returns ΣR and ΣT (flux) over `kr`'s wavelengths.
    #[inline]
    fn weights(
        &self,
        facing: Facing<'_>,
        cos: f64,
        hit: &Hit<'_>,
        from: usize,
        kr: &mut [f64],
        kt: &mut [f64],
    ) -> (f64, f64) {
        let (mut sr, mut st) = (0.0, 0.0);
        let mut buf = [Response::default(); GROUP];
        let (mut r, mut t) = ([0.0; GROUP], [0.0; GROUP]);
        let lambdas = &hit.wavelengths_nm[from..from + kr.len()];
        for (g, w) in lambdas.chunks(GROUP).enumerate() {
            let n = w.len();
            match facing.table {
                Some(table) => {
                    table.plane_at(0).lookup_hero_into(cos, w, &mut r[..n]);
                    table.plane_at(1).lookup_hero_into(cos, w, &mut t[..n]);
                }
                None => {
                    let resp = &mut buf[..n];
                    facing
                        .coating
                        .evaluate_scaled(cos, hit.thickness_scale, w, resp);
                    for (l, x) in resp.iter().enumerate() {
                        (r[l], t[l]) = (x.r(), x.t_into_substrate());
                    }
                }
            }
            for l in 0..n {
                let i = g * GROUP + l;
                kr[i] = r[l];
                sr += r[l];
                st += t[l];
                if i < kt.len() {
                    kt[i] = t[l] * self.factor(facing.coating, w[l]);
                }
            }
        }
        (sr, st)
    }

    /// R alone into `out`.
    #[inline]
    fn reflectance(&self, facing: Facing<'_>, cos: f64, hit: &Hit<'_>, out: &mut [f64]) {
        match facing.table {
            Some(table) => table
                .plane_at(0)
                .lookup_hero_into(cos, hit.wavelengths_nm, out),
            None => {
                facing
                    .coating
                    .reflectance_scaled(cos, hit.thickness_scale, hit.wavelengths_nm, out)
            }
        }
    }
}

/// The refracted direction of unit `wo` into the far medium of `coating` at one wavelength
/// (Snell's law; `None` under total internal reflection).
#[inline]
fn refract(wo: Vec3, coating: &Coating, wavelength_nm: f64) -> Option<Vec3> {
    let eta =
        coating.ambient_index_at(wavelength_nm) / coating.substrate_index_at(wavelength_nm).re;
    let sin2_o = (wo[0] * wo[0] + wo[1] * wo[1]).min(1.0);
    let sin2_i = eta * eta * sin2_o;
    if sin2_i >= 1.0 {
        return None;
    }
    let cos_i = (1.0 - sin2_i).sqrt();
    // Opposite ωo's side (ωo.z = −0 counts as the ambient side, as in `side`).
    let z = if wo[2] < 0.0 { cos_i } else { -cos_i };
    Some([-eta * wo[0], -eta * wo[1], z])
}

impl Bsdf for SmoothFilm {
    /// 0: the smooth film has no continuous lobe.
    fn eval(&self, hit: &Hit<'_>, _wo: Vec3, _wi: Vec3, f: &mut [f64]) {
        assert_eq!(f.len(), hit.wavelengths_nm.len(), "one f per wavelength");
        f.fill(0.0);
    }

    /// 0: the smooth film has no continuous lobe.
    fn pdf(&self, _hit: &Hit<'_>, _wo: Vec3, _wi: Vec3) -> f64 {
        0.0
    }

    fn sample(&self, hit: &Hit<'_>, wo: Vec3, u: [f64; 3], f: &mut [f64]) -> Option<Sample> {
        let m = hit.wavelengths_nm.len();
        assert_eq!(f.len(), m, "one f per wavelength");
        let Some((wo, facing)) = self.side(wo, hit.thickness_scale).filter(|_| m > 0) else {
            f.fill(0.0);
            return None;
        };
        let cos = wo[2].abs();
        let reflection = Sample {
            wi: mirror(wo),
            pdf: 1.0,
            lobe: Lobe::DeltaReflection,
        };
        let refracted = match self.back {
            Some(_) => refract(wo, facing.coating, hit.wavelengths_nm[0]),
            None => None,
        };
        let Some(wt) = refracted else {
            self.reflectance(facing, cos, hit, f);
            return Some(reflection);
        };
        let mut kt = [0.0; KEPT];
        let kept = m.min(KEPT);
        let (sr, st) = self.weights(facing, cos, hit, 0, f, &mut kt[..kept]);
        let p_r = if sr + st > 0.0 { sr / (sr + st) } else { 1.0 };
        if u[0] < p_r {
            return Some(Sample {
                pdf: p_r,
                ..reflection
            });
        }
        if m <= KEPT {
            f.copy_from_slice(&kt[..m]);
        } else {
            let mut scratch = [0.0; GROUP];
            for (g, out) in f.chunks_mut(GROUP).enumerate() {
                let r = &mut scratch[..out.len()];
                self.weights(facing, cos, hit, g * GROUP, r, out);
            }
        }
        Some(Sample {
            wi: wt,
            pdf: 1.0 - p_r,
            lobe: Lobe::DeltaTransmission,
        })
    }

    fn deltas(
        &self,
        hit: &Hit<'_>,
        wo: Vec3,
        reflection: &mut [f64],
        transmission: &mut [f64],
    ) -> DeltaDirections {
        let m = hit.wavelengths_nm.len();
        assert!(
            reflection.len() == m && transmission.len() == m,
            "one weight per wavelength and lobe"
        );
        transmission.fill(0.0);
        let Some((wo, facing)) = self.side(wo, hit.thickness_scale) else {
            reflection.fill(0.0);
            return DeltaDirections::default();
        };
        let cos = wo[2].abs();
        let refracted = match (&self.back, m) {
            (Some(_), 1..) => refract(wo, facing.coating, hit.wavelengths_nm[0]),
            _ => None,
        };
        if refracted.is_some() {
            self.weights(facing, cos, hit, 0, reflection, transmission);
        } else {
            self.reflectance(facing, cos, hit, reflection);
        }
        DeltaDirections {
            reflection: Some(mirror(wo)),
            transmission: refracted,
        }
    }

    fn range_nm(&self) -> (f64, f64) {
        self.front.range_nm()
    }
}

/// The largest k of `material` over `range` (a table's k is linear between nodes: its ends and
/// the nodes inside the range bound it).
fn max_k(material: &Material, (lo, hi): (f64, f64)) -> Result<f64> {
    let ends = material.index_at(lo)?.im.max(material.index_at(hi)?.im);
    let table = match material.dispersion() {
        Dispersion::Constant(c) => return Ok(c.im),
        Dispersion::Table(t) => Some(t),
        Dispersion::Formula { k_table, .. } => k_table.as_ref(),
    };
    let nodes = table.map_or(0.0, |t| {
        t.wavelengths_nm()
            .iter()
            .zip(t.k())
            .filter(|(w, _)| (lo..=hi).contains(*w))
            .fold(0.0, |a: f64, (_, &k)| a.max(k))
    });
    Ok(ends.max(nodes))
}

/// `material` with k = 0 everywhere (its n, range, name and out-of-range policy kept).
fn without_absorption(material: &Material) -> Result<Material> {
    let name: Cow<'static, str> = Cow::Owned(material.name().to_string());
    let clear = |t: &NkTable| {
        NkTable::from_columns(
            material.name(),
            t.wavelengths_nm().to_vec().into(),
            t.n().to_vec().into(),
            vec![0.0; t.k().len()].into(),
        )
    };
    let m = match material.dispersion() {
        Dispersion::Constant(c) => Material::constant(c.re, 0.0)?.with_name(name),
        Dispersion::Table(t) => Material::from_table(name, clear(t)?),
        Dispersion::Formula {
            formula,
            range_nm,
            k_table,
        } => Material::from_formula(
            name,
            (**formula).clone(),
            *range_nm,
            k_table.as_deref().map(clear).transpose()?,
        )?,
    };
    Ok(match material.out_of_range() {
        OutOfRange::Clamp => m.with_clamping(),
        OutOfRange::Error => m,
    })
}
