//! The scenes: the paper's Fig. 8 (a 3×3 grid of panels with two spheres each) and Fig. 9 (the
//! Table 1 objects), with a floor, a back wall, two lamps and a graded sky.

use multifilm::{Error, Material, Roughness, Stack, paper};
use rayon::prelude::*;

use crate::camera::Camera;
use crate::film::Film;
use crate::geometry::{Shape, Vec3};
use crate::spectrum::Spectrum;

/// How a surface is shaded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Surface {
    /// A coated or bare substrate: index into [`Scene::films`].
    Film(usize),
    /// A Lambertian backdrop with a spectrally flat albedo.
    Matte { albedo: f32 },
    /// A Lambertian checkerboard in x–z with cells `size` wide.
    Checker { light: f32, dark: f32, size: f64 },
    /// The visible bulb of light `light` of [`Scene::lights`], radiance relative to the lamp
    /// spectrum.
    Lamp { radiance: f32, light: usize },
}

/// What an object is in the figure (for the statistics).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// An object with a multilayer film.
    Coated,
    /// The same substrate with no film.
    Uncoated,
    /// Floor, walls.
    Backdrop,
    /// A lamp bulb.
    Lamp,
}

/// One object of a scene.
pub struct Object {
    pub shape: Shape,
    pub surface: Surface,
    pub role: Role,
    /// A label such as `(b) coated sphere` (objects of one label are measured together).
    pub label: String,
    pub casts_shadow: bool,
    /// The film thickness over the object (films only).
    pub thickness: Thickness,
}

/// How a film's thickness varies over an object: every layer's thickness times a scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Thickness {
    /// The stack's own thicknesses everywhere.
    Uniform,
    /// A draining film (a soap bubble): the scale falls from `bottom` at height `y0` to `top`
    /// at `y1`, geometrically (the same factor per unit of height), constant beyond.
    Draining {
        y0: f64,
        y1: f64,
        bottom: f64,
        top: f64,
    },
}

impl Thickness {
    /// The thickness scale at the point `p`.
    pub fn scale_at(&self, p: Vec3) -> f64 {
        match *self {
            Thickness::Uniform => 1.0,
            Thickness::Draining {
                y0,
                y1,
                bottom,
                top,
            } => {
                let s = ((p.y - y0) / (y1 - y0)).clamp(0.0, 1.0);
                bottom * (top / bottom).powf(s)
            }
        }
    }
}

/// The spectrum every emitter of a scene has (radiances are relative to it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Emission {
    /// The lamps' CIE F8 (the paper's scenes, the bubble).
    Lamp,
    /// Equal energy (the white furnace: radiance 1 at every wavelength).
    EqualEnergy,
}

/// A lamp: a point light of this intensity (relative to the CIE F8 spectrum) for the Whitted
/// mode, a sphere of this radius and radiance I/(πr²) (object `object`) for `--path`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Light {
    pub position: Vec3,
    pub intensity: f32,
    pub radius: f64,
    pub object: usize,
}

/// A scene: camera, objects, lights, films and the backdrop's sky and ambient level.
pub struct Scene {
    pub camera: Camera,
    pub objects: Vec<Object>,
    pub lights: Vec<Light>,
    pub films: Vec<Film>,
    /// Sky radiance at the horizon and at the zenith.
    pub sky_horizon: f32,
    pub sky_zenith: f32,
    /// Ambient irradiance / π added to the Lambertian backdrop (Whitted mode only).
    pub ambient: f32,
    /// The emitters' spectrum.
    pub emission: Emission,
}

impl Scene {
    /// The graded sky seen by a ray leaving the scene in direction `dir`.
    pub fn sky(&self, dir: Vec3) -> Spectrum {
        Spectrum::splat(self.sky_radiance(dir) as f32)
    }

    /// The sky's radiance in direction `dir` (flat in λ, relative to the emission spectrum).
    pub fn sky_radiance(&self, dir: Vec3) -> f64 {
        let up = dir.y.clamp(0.0, 1.0);
        self.sky_horizon as f64 + (self.sky_zenith - self.sky_horizon) as f64 * up
    }

    fn add_film(&mut self, film: Film) -> usize {
        self.films.push(film);
        self.films.len() - 1
    }

    fn add(&mut self, shape: Shape, surface: Surface, role: Role, label: &str) {
        self.objects.push(Object {
            shape,
            surface,
            role,
            label: label.to_string(),
            casts_shadow: role != Role::Lamp,
            thickness: Thickness::Uniform,
        });
    }

    /// An empty room: floor, back wall, two lamps with visible bulbs.
    fn room(camera: Camera, lamps: &[(Vec3, f32)]) -> Self {
        let mut scene = Self {
            camera,
            objects: Vec::new(),
            lights: Vec::new(),
            films: Vec::new(),
            sky_horizon: 0.35,
            sky_zenith: 0.9,
            ambient: 0.12,
            emission: Emission::Lamp,
        };
        let floor = Shape::Plane {
            point: Vec3::new(0.0, 0.0, 0.0),
            normal: Vec3::new(0.0, 1.0, 0.0),
        };
        let checker = Surface::Checker {
            light: 0.8,
            dark: 0.25,
            size: 1.0,
        };
        scene.add(floor, checker, Role::Backdrop, "floor");
        let wall = Shape::Plane {
            point: Vec3::new(0.0, 0.0, -6.0),
            normal: Vec3::new(0.0, 0.0, 1.0),
        };
        scene.add(wall, Surface::Matte { albedo: 0.6 }, Role::Backdrop, "wall");
        for &(position, intensity) in lamps {
            let radius = 0.25;
            scene.lights.push(Light {
                position,
                intensity,
                radius,
                object: scene.objects.len(),
            });
            // A sphere of radiance L has intensity L π r², matching the point light.
            let radiance = intensity / (std::f32::consts::PI * (radius * radius) as f32);
            scene.add(
                Shape::Sphere {
                    centre: position,
                    radius,
                },
                Surface::Lamp {
                    radiance,
                    light: scene.lights.len() - 1,
                },
                Role::Lamp,
                "lamp",
            );
        }
        scene
    }
}

/// A rectangle of the image rendered from one scene.
pub struct Panel {
    pub x0: usize,
    pub y0: usize,
    pub x1: usize,
    pub y1: usize,
    /// A caption such as `(a) Si, σ0 = 0 nm`.
    pub caption: String,
    pub scene: Scene,
}

/// The whole image: its size and panels.
pub struct Layout {
    pub width: usize,
    pub height: usize,
    pub panels: Vec<Panel>,
}

/// How the Whitted mode gets a smooth film's bins.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Evaluation {
    /// Band tables built before rendering (the paper's Sec. 5); rough films: the fast BSDF.
    Table,
    /// `--direct`: the band plan at every hit; rough films: the exact BSDF.
    Direct,
}

/// How a film is prepared: the evaluation and the wavelength range of its BSDF.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prep {
    pub evaluation: Evaluation,
    pub range_nm: (f64, f64),
}

/// The BSDF model of a film (`--model`; the paper's scenes: smooth, or He–Torrance if rough).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Model {
    /// The paper's Eq. 7: delta reflection and transmission.
    Smooth,
    /// The paper's Eq. 8 on the stack's rough substrate.
    HeTorrance,
    /// GGX microfacets of this α with the film as Fresnel term.
    Microfacet(f64),
}

/// Which teapot Fig. 9 shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Teapot {
    /// The Newell teapot (32 Bézier patches, tessellated).
    Newell,
    /// The stand-in of earlier versions (an ellipsoid, a sphere and a cylinder), kept so that
    /// renders can be compared with the reference images made before the teapot changed.
    StandIn,
}

/// Which figure to render.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Figure {
    Fig8,
    Fig9,
    /// One film sphere in a uniform white environment (`--path`).
    Furnace,
    /// A soap bubble whose film thins with height, in the Fig. 9 room.
    Bubble,
}

/// The library material `name` (its default dataset, e.g. `Ag` → `Ag_McPeak2015`).
fn metal(name: &str) -> Result<Material, Error> {
    multifilm::library::from_name(name)
}

/// A smooth stack in air, made rough (σ0, τ = [`TAU_NM`]) when σ0 > 0, with a name listing its
/// media: `air|n=1.4 1000|Ag_McPeak2015 5|…|substrate`, plus the roughness.
fn named(stack: Stack, rms_height_nm: f64) -> Result<(String, Stack), Error> {
    let mut name = String::from("air");
    for layer in stack.layers() {
        name.push_str(&format!(
            "|{} {}",
            layer.material.name(),
            layer.thickness_nm
        ));
    }
    name.push_str(&format!("|{}", stack.substrate().name()));
    let mut stack = stack;
    if rms_height_nm > 0.0 {
        stack = stack.with_roughness(Roughness::new(rms_height_nm, TAU_NM)?)?;
        name.push_str(&format!(" (σ0 {rms_height_nm} τ {TAU_NM})"));
    }
    Ok((name, stack))
}

/// The Fig. 9 room's lamps (position, intensity), also the bubble's.
const FIG9_LAMPS: [(Vec3, f32); 2] = [
    (Vec3::new(-4.5, 7.0, 6.0), 90.0),
    (Vec3::new(5.5, 6.0, 4.0), 70.0),
];

/// A camera at `eye` looking at `target` with the scene's y up.
fn upright(eye: Vec3, target: Vec3, vfov_deg: f64, aspect: f64) -> Camera {
    Camera::look_at(eye, target, Vec3::new(0.0, 1.0, 0.0), vfov_deg, aspect)
}

/// The correlation length τ of every rough surface (paper, Sec. 6).
pub const TAU_NM: f64 = paper::CORRELATION_LENGTH_NM;

/// What to build: the figure and its options (`panel` = Some(0..9) renders only that Fig. 8
/// panel over the whole image; `stack` and `model` are the furnace's film).
#[derive(Debug, Clone)]
pub struct Setup {
    pub figure: Figure,
    pub rough: bool,
    pub panel: Option<usize>,
    pub width: usize,
    pub height: usize,
    pub evaluation: Evaluation,
    /// The wavelength range the films are prepared for (the path tracer's hero range, or the
    /// Whitted mode's bins).
    pub range_nm: (f64, f64),
    pub teapot: Teapot,
    pub stack: Option<Stack>,
    pub model: Model,
}

impl Setup {
    /// A figure at `width × height` with the defaults: smooth, tables, the Newell teapot.
    pub fn new(figure: Figure, width: usize, height: usize) -> Self {
        Self {
            figure,
            rough: false,
            panel: None,
            width,
            height,
            evaluation: Evaluation::Table,
            range_nm: crate::path::RANGE_NM,
            teapot: Teapot::Newell,
            stack: None,
            model: Model::Smooth,
        }
    }
}

/// Builds the layout of a figure.
///
/// # Errors
/// Whatever the crate reports for the stacks.
pub fn build(setup: &Setup) -> Result<Layout, Error> {
    let Setup {
        figure,
        rough,
        panel,
        width,
        height,
        evaluation,
        range_nm,
        teapot,
        ..
    } = *setup;
    let evaluation = Prep {
        evaluation,
        range_nm,
    };
    let aspect = width.max(1) as f64 / height.max(1) as f64;
    let whole = |caption: &str, scene: Scene| Panel {
        x0: 0,
        y0: 0,
        x1: width,
        y1: height,
        caption: caption.to_string(),
        scene,
    };
    let panels = match figure {
        Figure::Fig8 => {
            let rows = [("Si", "Ag"), ("Al", "Ag"), ("Al", "Au")];
            let sigmas = paper::FIG8_RMS_HEIGHTS_NM;
            let chosen: Vec<usize> = (0..9).filter(|&i| panel.is_none_or(|p| p == i)).collect();
            // The panels (and their films) are built on all cores.
            chosen
                .into_par_iter()
                .map(|index| {
                    let (r, c) = (index / 3, index % 3);
                    let ((substrate, coat), sigma) = (rows[r], sigmas[c]);
                    let (x0, x1, y0, y1) = match panel {
                        Some(_) => (0, width, 0, height),
                        None => (
                            c * width / 3,
                            (c + 1) * width / 3,
                            r * height / 3,
                            (r + 1) * height / 3,
                        ),
                    };
                    let letter = (b'a' + index as u8) as char;
                    let aspect = (x1 - x0).max(1) as f64 / (y1 - y0).max(1) as f64;
                    let scene = fig8_panel(letter, substrate, coat, sigma, aspect, evaluation)?;
                    Ok(Panel {
                        x0,
                        y0,
                        x1,
                        y1,
                        caption: format!("({letter}) {substrate}, σ0 = {sigma} nm"),
                        scene,
                    })
                })
                .collect::<Result<Vec<_>, Error>>()?
        }
        Figure::Fig9 => {
            let sigma = if rough {
                paper::FIG9B_RMS_HEIGHT_NM
            } else {
                0.0
            };
            let caption = format!("Fig. 9 ({})", if rough { "rough" } else { "smooth" });
            vec![whole(&caption, fig9(sigma, aspect, evaluation, teapot)?)]
        }
        Figure::Furnace => {
            let stack = setup.stack.clone().ok_or_else(|| Error::InvalidParameter {
                what: "furnace scene".into(),
                reason: "needs a film stack (--stack FILE.json)".into(),
            })?;
            vec![whole(
                "white furnace",
                furnace(stack, setup.model, aspect, evaluation)?,
            )]
        }
        Figure::Bubble => vec![whole("soap bubble", bubble(aspect, evaluation)?)],
    };
    Ok(Layout {
        width,
        height,
        panels,
    })
}

fn fig8_panel(
    letter: char,
    substrate: &str,
    coat: &str,
    sigma: f64,
    aspect: f64,
    evaluation: Prep,
) -> Result<Scene, Error> {
    let camera = upright(
        Vec3::new(0.0, 1.8, 6.6),
        Vec3::new(0.0, 0.9, 0.0),
        29.0,
        aspect,
    );
    let lamps = [
        (Vec3::new(-4.0, 6.0, 5.0), 60.0),
        (Vec3::new(5.0, 5.0, 3.0), 45.0),
    ];
    let mut scene = Scene::room(camera, &lamps);
    let (coated_name, coated) = named(
        paper::three_layer_coating(metal(coat)?, metal(substrate)?)?,
        sigma,
    )?;
    let (bare_name, bare) = named(
        Stack::with_ambient_index(1.0, Vec::new(), metal(substrate)?)?,
        sigma,
    )?;
    let f_coated = scene.add_film(Film::new(coated_name, &coated, evaluation)?);
    let f_bare = scene.add_film(Film::new(bare_name, &bare, evaluation)?);
    let radius = 1.0;
    scene.add(
        Shape::Sphere {
            centre: Vec3::new(-1.15, radius, 0.0),
            radius,
        },
        Surface::Film(f_coated),
        Role::Coated,
        &format!("({letter}) coated sphere"),
    );
    scene.add(
        Shape::Sphere {
            centre: Vec3::new(1.15, radius, 0.0),
            radius,
        },
        Surface::Film(f_bare),
        Role::Uncoated,
        &format!("({letter}) uncoated sphere"),
    );
    Ok(scene)
}

fn fig9(sigma: f64, aspect: f64, evaluation: Prep, pot: Teapot) -> Result<Scene, Error> {
    let camera = upright(
        Vec3::new(0.0, 2.4, 8.0),
        Vec3::new(0.0, 0.9, 0.0),
        30.0,
        aspect,
    );
    let mut scene = Scene::room(camera, &FIG9_LAMPS);
    // Table 1.
    let stacks = [paper::teapot()?, paper::cylinder()?, paper::sphere()?];
    // The films (the rough ones tabulate their factors) and the teapot's mesh are built on all
    // cores.
    let build_films = || {
        stacks
            .into_par_iter()
            .map(|stack| {
                let (name, stack) = named(stack, sigma)?;
                Film::new(name, &stack, evaluation)
            })
            .collect::<Result<Vec<Film>, Error>>()
    };
    let (films, mesh) = rayon::join(build_films, || (pot == Teapot::Newell).then(newell_teapot));
    let [f_teapot, f_cyl, f_sphere] = [0, 1, 2];
    scene.films = films?;
    match pot {
        Teapot::Newell => {
            let mesh = mesh.expect("built above");
            scene.add(
                Shape::Mesh(std::sync::Arc::new(mesh)),
                Surface::Film(f_teapot),
                Role::Coated,
                "teapot",
            );
        }
        Teapot::StandIn => {
            // The stand-in of earlier versions: a squat body, a lid knob and a spout.
            let body_centre = Vec3::new(-2.1, 0.8, 0.2);
            let pot = [
                Shape::Ellipsoid {
                    centre: body_centre,
                    radii: Vec3::new(1.15, 0.8, 1.15),
                },
                Shape::Sphere {
                    centre: body_centre + Vec3::new(0.0, 0.88, 0.0),
                    radius: 0.2,
                },
                Shape::Cylinder {
                    base: body_centre + Vec3::new(0.75, -0.1, 0.0),
                    axis: Vec3::new(0.8, 0.6, 0.0).normalized(),
                    radius: 0.14,
                    height: 0.95,
                },
            ];
            for shape in pot {
                scene.add(
                    shape,
                    Surface::Film(f_teapot),
                    Role::Coated,
                    "teapot (stand-in)",
                );
            }
        }
    }
    scene.add(
        Shape::Cylinder {
            base: Vec3::new(0.2, 0.0, -1.4),
            axis: Vec3::new(0.0, 1.0, 0.0),
            radius: 0.75,
            height: 2.1,
        },
        Surface::Film(f_cyl),
        Role::Coated,
        "cylinder",
    );
    scene.add(
        Shape::Sphere {
            centre: Vec3::new(2.2, 0.9, 0.5),
            radius: 0.9,
        },
        Surface::Film(f_sphere),
        Role::Coated,
        "sphere",
    );
    Ok(scene)
}

/// The white furnace: one sphere with the film in a uniform environment of radiance 1 at every
/// wavelength, no lamps, no floor.
fn furnace(stack: Stack, model: Model, aspect: f64, evaluation: Prep) -> Result<Scene, Error> {
    let camera = upright(Vec3::new(0.0, 0.0, 4.0), Vec3::default(), 32.0, aspect);
    let mut scene = Scene {
        camera,
        objects: Vec::new(),
        lights: Vec::new(),
        films: Vec::new(),
        sky_horizon: 1.0,
        sky_zenith: 1.0,
        ambient: 0.0,
        emission: Emission::EqualEnergy,
    };
    let (name, stack) = named(stack, 0.0)?;
    let f = scene.add_film(Film::with_model(name, &stack, evaluation, model)?);
    scene.add(
        Shape::Sphere {
            centre: Vec3::new(0.0, 0.0, 0.0),
            radius: 1.0,
        },
        Surface::Film(f),
        Role::Coated,
        "furnace sphere",
    );
    Ok(scene)
}

/// The soap bubble's film: water between air and air, 1000 nm at the stack's own scale.
pub const BUBBLE_FILM_NM: f64 = 1000.0;

/// A soap bubble (a water film in air) floating in the Fig. 9 room beside the Table 1 sphere;
/// its film drains: 1000 nm thick at the bottom, 100 nm at the top.
fn bubble(aspect: f64, evaluation: Prep) -> Result<Scene, Error> {
    let camera = upright(
        Vec3::new(0.0, 2.0, 7.0),
        Vec3::new(0.0, 1.3, 0.0),
        30.0,
        aspect,
    );
    let mut scene = Scene::room(camera, &FIG9_LAMPS);
    // A dark back wall, as bubbles are photographed: the film's few percent of reflection
    // shows against it.
    for o in &mut scene.objects {
        if o.label == "wall" {
            o.surface = Surface::Matte { albedo: 0.06 };
        }
    }
    let water = multifilm::library::from_name("water")?;
    let film = Stack::with_ambient_index(
        1.0,
        vec![multifilm::Layer::new(water, BUBBLE_FILM_NM)],
        Material::constant(1.0, 0.0)?,
    )?;
    let (name, film) = named(film, 0.0)?;
    let f = scene.add_film(Film::new(name, &film, evaluation)?);
    let (centre, radius) = (Vec3::new(-0.4, 1.45, 0.6), 1.1);
    scene.add(
        Shape::Sphere { centre, radius },
        Surface::Film(f),
        Role::Coated,
        "soap bubble",
    );
    if let Some(o) = scene.objects.last_mut() {
        // A bubble casts almost no shadow: let the lamps through (its film transmits ~90%).
        o.casts_shadow = false;
        o.thickness = Thickness::Draining {
            y0: centre.y - radius,
            y1: centre.y + radius,
            bottom: 1.0,
            top: 0.1,
        };
    }
    let (sphere_name, sphere) = named(paper::sphere()?, 0.0)?;
    let f_sphere = scene.add_film(Film::new(sphere_name, &sphere, evaluation)?);
    scene.add(
        Shape::Sphere {
            centre: Vec3::new(2.0, 0.8, -0.6),
            radius: 0.8,
        },
        Surface::Film(f_sphere),
        Role::Coated,
        "sphere",
    );
    Ok(scene)
}

/// The Newell teapot placed in the Fig. 9 room.
fn newell_teapot() -> crate::mesh::Mesh {
    // The Newell teapot at 0.45 scale (3.15 data units tall → 1.42), in profile with the
    // handle turned 20° away from the camera, standing on the floor.
    let (scale, turn) = (0.45, (-20f64).to_radians());
    let at = Vec3::new(-1.85, 0.0, 0.3);
    let rotate = move |v: Vec3| {
        // Data z up → scene y up (x, y, z) → (x, z, −y), then a turn about y.
        let (x, y, z) = (v.x, v.z, -v.y);
        Vec3::new(
            x * turn.cos() + z * turn.sin(),
            y,
            -x * turn.sin() + z * turn.cos(),
        )
    };
    crate::teapot::mesh(
        crate::teapot::DEFAULT_DIVISIONS,
        move |p| at + rotate(p) * scale,
        rotate,
    )
}
