//! The films, through the library's public API only: a BSDF per film (`multifilm::bsdf`) for
//! the path tracer and the Whitted mode's rough and varying films, and the band tables
//! (`multifilm::table::BandTable`) of k_r and k_t for the Whitted mode's smooth films.

use multifilm::bsdf::he_torrance::{HeTorranceFilm, Mode};
use multifilm::bsdf::microfacet::{FresnelSource, MicrofacetFilm};
use multifilm::bsdf::smooth::SmoothFilm;
use multifilm::bsdf::{Bsdf, DeltaDirections, Hit, Vec3, mirror, unit};
use multifilm::colour::{BandOptions, BandPlan};
use multifilm::table::{BandTable, BandTableSpec, Channel};
use multifilm::{Coating, Error, Response, Stack};

use crate::scene::{Evaluation, Model, Prep};
use crate::spectrum::{BINS, Spectrum, bin_centre_nm, bins};

/// Band-averaged k_r (and k_t) of one side of a smooth film.
enum Bands {
    Table(Box<(BandTable, Option<BandTable>)>),
    Direct(BandPlan),
}

/// A film (or a bare substrate) prepared for both transport modes.
pub struct Film {
    /// A short description, e.g. `air|1.4 1000|Ag 5|1.4 1000|Al`.
    pub name: String,
    /// The BSDF (the path tracer's, and the Whitted mode's k_d and per-hit thickness).
    pub bsdf: Box<dyn Bsdf + Send + Sync>,
    /// Whether the BSDF has a continuous lobe (Eq. 8's k_d).
    pub rough: bool,
    /// Whether the substrate transmits (a delta transmission exists); an opaque film is
    /// two-sided (the back of an open mesh shows the film too).
    pub transmits: bool,
    /// The Whitted mode's band-averaged bins from outside and (transparent substrate) inside;
    /// `None` for a rough film.
    bands: Option<(Bands, Option<Bands>)>,
}

impl Film {
    /// The film of `stack`: smooth (Eq. 7) or, with roughness, He–Torrance (Eq. 8).
    ///
    /// # Errors
    /// Whatever the crate reports for the stack.
    pub fn new(name: String, stack: &Stack, prep: Prep) -> Result<Self, Error> {
        let rough = stack.roughness().is_some_and(|r| r.rms_height_nm > 0.0);
        let model = if rough {
            Model::HeTorrance
        } else {
            Model::Smooth
        };
        Self::with_model(name, stack, prep, model)
    }

    /// [`Film::new`] with the model chosen.
    ///
    /// # Errors
    /// Whatever the crate reports for the stack and model.
    pub fn with_model(
        name: String,
        stack: &Stack,
        prep: Prep,
        model: Model,
    ) -> Result<Self, Error> {
        let (evaluation, (lo, hi)) = (prep.evaluation, prep.range_nm);
        let mode = match evaluation {
            Evaluation::Table => Mode::Fast,
            Evaluation::Direct => Mode::Exact,
        };
        let (bsdf, transmits): (Box<dyn Bsdf + Send + Sync>, bool) = match model {
            Model::Smooth => {
                let film = SmoothFilm::with_range_nm(&stack.clone().smooth(), lo, hi)?;
                let transmits = film.transmits();
                (Box::new(film), transmits)
            }
            Model::HeTorrance => {
                let film = HeTorranceFilm::with_range_nm(stack, mode, lo, hi)?;
                (Box::new(film), false)
            }
            Model::Microfacet(alpha) => {
                let fresnel = FresnelSource::from_coating(Coating::with_range_nm(stack, lo, hi)?);
                (
                    Box::new(MicrofacetFilm::with_fresnel(fresnel, alpha)?),
                    false,
                )
            }
        };
        let bands = |s: &Stack, t: bool| -> Result<Bands, Error> {
            let plan = BandPlan::new(s, bins(), BandOptions::default())?;
            if evaluation == Evaluation::Direct {
                return Ok(Bands::Direct(plan));
            }
            let table = |c| BandTable::build(&plan, &BandTableSpec::new(c, TABLE_ANGLE_NODES));
            let kt = t.then(|| table(Channel::T)).transpose()?;
            Ok(Bands::Table(Box::new((table(Channel::R)?, kt))))
        };
        let bands = match model {
            Model::Smooth => {
                // Inside: the reversed stack; where the library drops a tiny substrate k to let
                // light through (its SubstrateRule), reversing fails: deltas at the bin centres.
                let inside = transmits.then(|| stack.reversed().ok()).flatten();
                let inside = inside.map(|r| bands(&r, true)).transpose()?;
                Some((bands(stack, transmits)?, inside))
            }
            _ => None,
        };
        Ok(Self {
            name,
            bsdf,
            rough: model != Model::Smooth,
            transmits,
            bands,
        })
    }

    /// The Whitted mode's k_r and k_t per bin at incidence `cos` from outside (or inside the
    /// substrate), every layer thickness scaled by `scale`: band-averaged where the film is
    /// smooth and its thickness the stack's own, the BSDF's delta weights at the bin centres
    /// otherwise.
    pub fn specular(&self, cos: f64, inside: bool, scale: f64) -> (Spectrum, Spectrum) {
        let (mut kr, mut kt) = (Spectrum::ZERO, Spectrum::ZERO);
        let side = self
            .bands
            .as_ref()
            .and_then(|(o, i)| if inside { i.as_ref() } else { Some(o) });
        match side {
            Some(Bands::Table(b)) if scale == 1.0 => {
                let (r, t) = &**b;
                r.lookup_into(cos, &mut kr.0);
                if let Some(t) = t {
                    t.lookup_into(cos, &mut kt.0);
                }
            }
            Some(Bands::Direct(plan)) if scale == 1.0 => {
                let mut out = [Response::default(); BINS];
                plan.evaluate_into(cos, &mut out);
                kr.0 = out.map(|r| r.r() as f32);
                kt.0 = out.map(|r| r.kt() as f32);
            }
            _ => {
                let sin = (1.0 - cos * cos).max(0.0).sqrt();
                let wo = [sin, 0.0, if inside { -cos } else { cos }];
                let (mut r, mut t) = ([0.0; BINS], [0.0; BINS]);
                self.bsdf.deltas(&centres(scale), wo, &mut r, &mut t);
                kr.0 = r.map(|x| x as f32);
                kt.0 = t.map(|x| x as f32);
            }
        }
        (kr, kt)
    }

    /// The largest |table − direct bin mean| the band tables' builds measured (0 without).
    pub fn table_error(&self) -> f64 {
        let (o, i) = match &self.bands {
            Some((o, i)) => (Some(o), i.as_ref()),
            None => (None, None),
        };
        let tables = [o, i].into_iter().flatten().flat_map(|b| match b {
            Bands::Table(b) => vec![Some(&b.0), b.1.as_ref()],
            Bands::Direct(_) => vec![],
        });
        tables
            .flatten()
            .map(|t| t.report().max_abs_error)
            .fold(0.0, f64::max)
    }

    /// The delta lobes' directions at `wo` (local frame): the mirror direction, and the
    /// refracted one from the BSDF at 550 nm where the substrate transmits.
    pub fn directions(&self, wo: Vec3) -> DeltaDirections {
        if !self.transmits {
            return DeltaDirections {
                reflection: unit(wo).map(mirror),
                transmission: None,
            };
        }
        let (mut r, mut t) = ([0.0], [0.0]);
        self.bsdf.deltas(&Hit::new(&[550.0]), wo, &mut r, &mut t)
    }

    /// The Whitted mode's k_d (Eq. 8) per bin: the BSDF's f(ωo = view, ωi = light) at the bin
    /// centres.
    pub fn diffuse(&self, view: Vec3, light: Vec3, scale: f64) -> Spectrum {
        let mut f = [0.0; BINS];
        self.bsdf.eval(&centres(scale), view, light, &mut f);
        Spectrum(f.map(|x| x as f32))
    }
}

/// The bin centres, as a hit with every layer thickness scaled by `scale`.
fn centres(scale: f64) -> Hit<'static> {
    static CENTRES: std::sync::OnceLock<[f64; BINS]> = std::sync::OnceLock::new();
    let c = CENTRES.get_or_init(|| std::array::from_fn(bin_centre_nm));
    Hit::new(c).with_thickness_scale(scale)
}

/// Angle nodes of the band tables (uniform in cos θ, as the tables module recommends).
pub const TABLE_ANGLE_NODES: usize = 91;
