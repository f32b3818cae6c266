//! The example tracer (`examples/tracer/`): determinism, no NaN, iridescence measured on the
//! rendered pixels, geometry and the command line. Only tiny images, so CI stays fast.
#![allow(dead_code)]

#[path = "../examples/tracer/camera.rs"]
mod camera;
#[path = "../examples/tracer/cli.rs"]
mod cli;
#[path = "../examples/tracer/film.rs"]
mod film;
#[path = "../examples/tracer/geometry.rs"]
mod geometry;
#[path = "../examples/tracer/mesh.rs"]
mod mesh;
#[path = "../examples/tracer/path.rs"]
mod path;
#[path = "../examples/tracer/render.rs"]
mod render;
#[path = "../examples/tracer/scene.rs"]
mod scene;
#[path = "../examples/tracer/shading.rs"]
mod shading;
#[path = "../examples/tracer/spectrum.rs"]
mod spectrum;
#[path = "../examples/tracer/teapot.rs"]
mod teapot;

use film::Film;
use geometry::{Ray, Shape, Vec3};
use render::{Colour, Image, ObjectStats, object_stats};
use scene::Evaluation;
use scene::{Figure, Layout, Role};

fn layout(figure: Figure, rough: bool, panel: Option<usize>, w: usize, h: usize) -> Layout {
    scene::build(&scene::Setup {
        rough,
        panel,
        ..scene::Setup::new(figure, w, h)
    })
    .expect("the scenes build")
}

/// The Whitted mode's preparation (its bins' range).
fn prep(evaluation: Evaluation) -> scene::Prep {
    scene::Prep {
        evaluation,
        range_nm: (spectrum::FIRST_NM, spectrum::LAST_NM),
    }
}

fn draw(layout: &Layout, spp: usize) -> Image {
    render::render(layout, spp, &Colour::new(), false)
}

fn stats_of<'a>(stats: &'a [ObjectStats], label: &str) -> &'a ObjectStats {
    stats
        .iter()
        .find(|s| s.label == label)
        .unwrap_or_else(|| panic!("no object labelled {label}: {stats:?}"))
}

#[test]
fn a_tiny_render_is_deterministic_and_finite() {
    for (figure, rough) in [
        (Figure::Fig8, false),
        (Figure::Fig9, false),
        (Figure::Fig9, true),
    ] {
        let l = layout(figure, rough, None, 48, 32);
        let first = draw(&l, 4);
        let second = draw(&l, 4);
        assert!(
            !first.non_finite,
            "{figure:?} rough={rough}: a NaN or ∞ sample"
        );
        assert_eq!(first.rgb.len(), 48 * 32);
        assert_eq!(
            first.rgb, second.rgb,
            "{figure:?} rough={rough}: pixels differ"
        );
        assert_eq!(first.ids, second.ids);
        // Not a blank image: the pixels take many values.
        let mut distinct = first.rgb.clone();
        distinct.sort();
        distinct.dedup();
        assert!(
            distinct.len() > 50,
            "{figure:?}: only {} colours",
            distinct.len()
        );
    }
}

#[test]
fn coated_spheres_span_a_wider_range_of_hues_than_bare_ones() {
    // The smooth panels (a) Si and (d) Al, both coated with 1.4 | Ag 5 nm | 1.4, each 48×32
    // pixels: a bare smooth metal mirrors the grey room with its own (nearly neutral) tint, the
    // coated one adds interference colours that change over the sphere. (Panel (g)'s gold coat
    // is mostly one golden hue: its spread is 1.5× the bare sphere's, which mirrors it.)
    for (panel, letter) in [(0, 'a'), (3, 'd')] {
        let l = layout(Figure::Fig8, false, Some(panel), 48, 32);
        let image = draw(&l, 4);
        assert!(!image.non_finite);
        let stats = object_stats(&l, &image);
        let coated = stats_of(&stats, &format!("({letter}) coated sphere"));
        let bare = stats_of(&stats, &format!("({letter}) uncoated sphere"));
        assert_eq!(coated.role, Role::Coated);
        assert!(coated.pixels > 100 && bare.pixels > 100, "{stats:?}");
        assert!(
            coated.ab_spread > 2.0 * bare.ab_spread,
            "({letter}): coated a*b* spread {:.2} vs bare {:.2}",
            coated.ab_spread,
            bare.ab_spread
        );
        assert!(
            coated.mean_chroma > bare.mean_chroma,
            "({letter}): coated C* {:.2} vs bare {:.2}",
            coated.mean_chroma,
            bare.mean_chroma
        );
    }
}

/// The Table 1 stacks: teapot, cylinder, sphere.
fn table1() -> [(&'static str, multifilm::Stack); 3] {
    multifilm::paper::table1()
        .unwrap()
        .map(|t| (t.name, t.stack))
}

#[test]
fn tables_agree_with_direct_evaluation() {
    // Per bin: the smooth films' band tables against the band plan at every hit (k_r over 401
    // incidence cosines), and the rough films' fast BSDF against the exact one (k_d over six
    // direction pairs, relative to the spectrum's peak). Prints what it measured (--nocapture).
    use multifilm::Roughness;
    for (name, smooth) in table1() {
        let rough = smooth
            .clone()
            .with_roughness(Roughness::new(50.0, 300.0).unwrap())
            .unwrap();
        for (finish, stack) in [("smooth", &smooth), ("rough", &rough)] {
            let table = Film::new("t".into(), stack, prep(Evaluation::Table)).unwrap();
            let direct = Film::new("d".into(), stack, prep(Evaluation::Direct)).unwrap();
            let (mut kr_all, mut kr_above) = (0f32, 0f32);
            for i in 0..=400 {
                let cos = i as f64 / 400.0;
                let (a, _) = table.specular(cos, false, 1.0);
                let (b, _) = direct.specular(cos, false, 1.0);
                for (x, y) in a.0.iter().zip(b.0) {
                    kr_all = kr_all.max((x - y).abs());
                    if cos >= 0.1 {
                        kr_above = kr_above.max((x - y).abs());
                    }
                }
            }
            let mut kd = 0f32;
            for (l, i, az) in [
                (0.9, 0.6, -1.0),
                (0.7, 0.5, -0.5),
                (0.95, 0.95, 0.0),
                (0.3, 0.8, -0.9),
                (0.5, 0.5, -1.0),
                (0.99, 0.2, 0.3),
            ] {
                let dir = |c: f64, phi: f64| {
                    let s = (1.0f64 - c * c).sqrt();
                    [s * phi.cos(), s * phi.sin(), c]
                };
                let (view, light) = (dir(i, 0.0), dir(l, f64::acos(az)));
                let a = table.diffuse(view, light, 1.0);
                let b = direct.diffuse(view, light, 1.0);
                let peak = b.max();
                if finish == "smooth" {
                    assert_eq!(peak, 0.0, "no k_d on a smooth surface (Eq. 7)");
                    continue;
                }
                assert!(peak > 0.0);
                for (x, y) in a.0.iter().zip(b.0) {
                    kd = kd.max((x - y).abs() / peak);
                }
            }
            println!(
                "{name} {finish}: max |k_r table - direct| {kr_all:.4} (cos >= 0.1: {kr_above:.4}), max |k_d fast - exact|/peak {kd:.4}"
            );
            assert!(kr_all < 0.03 && kr_above < 0.015, "{name} {finish}: k_r");
            assert!(kd < 0.02, "{name} {finish}: k_d");
        }
    }
}

#[test]
fn the_object_id_buffer_marks_the_spheres_where_they_are() {
    let l = layout(Figure::Fig8, false, Some(0), 48, 32);
    let image = draw(&l, 4);
    let scene = &l.panels[0].scene;
    // The centre column of the left half sees the coated sphere; the top-left corner does not.
    let at = |x: usize, y: usize| image.ids[y * 48 + x];
    let coated = scene
        .objects
        .iter()
        .position(|o| o.role == Role::Coated)
        .unwrap() as u32;
    let bare = scene
        .objects
        .iter()
        .position(|o| o.role == Role::Uncoated)
        .unwrap() as u32;
    assert_eq!(at(16, 18), coated);
    assert_eq!(at(32, 18), bare);
    assert_ne!(at(0, 0), coated);
}

#[test]
fn shapes_intersect_where_expected() {
    let ray = Ray::new(Vec3::new(0.0, 0.0, 5.0), Vec3::new(0.0, 0.0, -1.0));
    let sphere = Shape::Sphere {
        centre: Vec3::new(0.0, 0.0, 0.0),
        radius: 1.0,
    };
    let hit = sphere.intersect(&ray, 0.0, f64::INFINITY).unwrap();
    assert!((hit.t - 4.0).abs() < 1e-12);
    assert!((hit.normal.z - 1.0).abs() < 1e-12);
    // From inside, the far side, normal still outward.
    let inside = Ray::new(Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0));
    let hit = sphere.intersect(&inside, 0.0, f64::INFINITY).unwrap();
    assert!((hit.t - 1.0).abs() < 1e-12 && (hit.normal.x - 1.0).abs() < 1e-12);
    // A vertical capped cylinder: side from the front, cap from above.
    let cylinder = Shape::Cylinder {
        base: Vec3::new(0.0, 0.0, 0.0),
        axis: Vec3::new(0.0, 1.0, 0.0),
        radius: 0.5,
        height: 2.0,
    };
    let side = Ray::new(Vec3::new(0.0, 1.0, 5.0), Vec3::new(0.0, 0.0, -1.0));
    let hit = cylinder.intersect(&side, 0.0, f64::INFINITY).unwrap();
    assert!((hit.t - 4.5).abs() < 1e-12 && (hit.normal.z - 1.0).abs() < 1e-12);
    let top = Ray::new(Vec3::new(0.2, 5.0, 0.1), Vec3::new(0.0, -1.0, 0.0));
    let hit = cylinder.intersect(&top, 0.0, f64::INFINITY).unwrap();
    assert!((hit.t - 3.0).abs() < 1e-12 && (hit.normal.y - 1.0).abs() < 1e-12);
    let miss = Ray::new(Vec3::new(0.0, 2.5, 5.0), Vec3::new(0.0, 0.0, -1.0));
    assert!(cylinder.intersect(&miss, 0.0, f64::INFINITY).is_none());
    // An ellipsoid's normal at the end of its long axis.
    let ellipsoid = Shape::Ellipsoid {
        centre: Vec3::new(0.0, 0.0, 0.0),
        radii: Vec3::new(2.0, 1.0, 1.0),
    };
    let along = Ray::new(Vec3::new(5.0, 0.0, 0.0), Vec3::new(-1.0, 0.0, 0.0));
    let hit = ellipsoid.intersect(&along, 0.0, f64::INFINITY).unwrap();
    assert!((hit.t - 3.0).abs() < 1e-12 && (hit.normal.x - 1.0).abs() < 1e-12);
}

#[test]
fn every_option_parses_and_bad_arguments_are_clear_errors() {
    let args = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let o = cli::parse(&args(&[
        "--scene",
        "fig9",
        "--rough",
        "--width",
        "40",
        "--height",
        "30",
        "--spp",
        "9",
        "--direct",
        "--threads",
        "2",
        "--out",
        "x.png",
    ]))
    .unwrap();
    assert_eq!((o.width, o.height, o.spp, o.threads), (40, 30, 9, Some(2)));
    assert!(o.rough && o.evaluation == Evaluation::Direct && o.out == "x.png");
    let d = cli::parse(&[]).unwrap();
    assert_eq!((d.width, d.height, d.spp), (800, 533, 4));
    assert_eq!(d.figure, Figure::Fig9);
    for (bad, says) in [
        (&["--scene", "fig7"][..], "fig8, fig9, furnace or bubble"),
        (&["--scene", "furnace"], "needs --stack"),
        (&["--stack", "x.json"], "furnace only"),
        (&["--model", "microfacet:0"], "0 < ALPHA <= 1"),
        (
            &["--model", "ggx"],
            "smooth, he-torrance or microfacet:ALPHA",
        ),
        (&["--teapot", "utah"], "newell or standin"),
        (&["--width", "0"], "between 1 and"),
        (&["--width", "-3"], "positive whole number"),
        (&["--spp"], "needs a value"),
        (&["--frobnicate"], "unknown argument"),
        (&["--scene", "fig8", "--rough"], "fig9 only"),
        (&["--panel", "z", "--scene", "fig8"], "a..i"),
        (&["--panel", "b"], "fig8 only"),
        (&["--out"], "file name"),
        (&["--compare"], "file name"),
    ] {
        let e = cli::parse(&args(bad)).expect_err("must be rejected");
        assert!(e.contains(says), "{bad:?}: '{e}' should say '{says}'");
    }
}

#[test]
fn supersampling_uses_a_square_grid_and_distinct_points_otherwise() {
    let four = render::sample_offsets(4);
    assert_eq!(
        four,
        vec![(0.25, 0.25), (0.75, 0.25), (0.25, 0.75), (0.75, 0.75)]
    );
    let three = render::sample_offsets(3);
    assert_eq!(three.len(), 3);
    assert!(
        three
            .iter()
            .all(|&(x, y)| (0.0..1.0).contains(&x) && (0.0..1.0).contains(&y))
    );
    assert!(three[0] != three[1] && three[1] != three[2]);
}

#[test]
fn a_clear_glass_sphere_in_a_uniform_sky_passes_the_sky_on() {
    // Eq. 7 with both rays traced: for a lossless substrate k_r + k_t = 1 at every hit, so a
    // glass sphere (n = 1.5, bare, and with a lossless quarter-wave-ish coat) under a sky of
    // radiance 1 in every direction returns radiance 1 along every ray, minus the paths cut at the
    // recursion depth and the weight threshold.
    use multifilm::{Layer, Material, Stack};
    use scene::{Object, Scene, Surface};
    let glass = Material::constant(1.5, 0.0).unwrap();
    let coat = Layer::new(Material::constant(2.0, 0.0).unwrap(), 300.0);
    for layers in [vec![], vec![coat]] {
        let stack = Stack::with_ambient_index(1.0, layers, glass.clone()).unwrap();
        let film = Film::new("glass".into(), &stack, prep(Evaluation::Table)).unwrap();
        assert!(film.directions([0.0, 0.0, 1.0]).transmission.is_some());
        let scene = Scene {
            camera: camera::Camera::look_at(
                Vec3::new(0.0, 0.0, 5.0),
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
                30.0,
                1.0,
            ),
            objects: vec![Object {
                shape: Shape::Sphere {
                    centre: Vec3::new(0.0, 0.0, 0.0),
                    radius: 1.0,
                },
                surface: Surface::Film(0),
                role: Role::Coated,
                label: "glass".into(),
                casts_shadow: true,
                thickness: scene::Thickness::Uniform,
            }],
            lights: Vec::new(),
            films: vec![film],
            sky_horizon: 1.0,
            sky_zenith: 1.0,
            ambient: 0.0,
            emission: scene::Emission::Lamp,
        };
        for offset in [0.0, 0.3, 0.7, 0.95] {
            let ray = Ray::new(Vec3::new(offset, 0.1, 5.0), Vec3::new(0.0, 0.0, -1.0));
            let s = shading::trace(&scene, &ray, 0, 1.0);
            for v in s.0 {
                assert!(v > 0.99 && v < 1.0 + 1e-3, "offset {offset}: {v}");
            }
        }
    }
}

#[test]
fn the_teapot_mesh_follows_its_bezier_patches() {
    // The Newell data set: 32 patches of 16 control points, 306 points; every point is used
    // except four within 0.002 of the lid's pole (0, 0, 3.15), which the data set carries but
    // no patch refers to (the lid's patches repeat the pole itself instead).
    let mut used = vec![false; teapot::POINTS.len()];
    for p in &teapot::PATCHES {
        for &i in p {
            used[i as usize - 1] = true;
        }
    }
    assert_eq!((teapot::PATCHES.len(), teapot::POINTS.len()), (32, 306));
    for (i, &u) in used.iter().enumerate() {
        let [x, y, z] = teapot::POINTS[i];
        let near_pole = x.hypot(y) <= 0.002 && z == 3.15 && (x, y) != (0.0, 0.0);
        assert_eq!(u, !near_pole, "point {}: used {u}", i + 1);
    }
    // The rim's top faces up; the body patches (4–11) face away from the vertical (z) axis.
    for p in 0..4 {
        assert!(teapot::patch_normal(p, 0.5, 0.5).z > 0.5, "rim patch {p}");
    }
    for p in 4..12 {
        let (x, _, _) = teapot::patch_point(p, 0.5, 0.5);
        let n = teapot::patch_normal(p, 0.5, 0.5);
        assert!(n.x * x.x + n.y * x.y > 0.0, "patch {p} faces inward");
    }
    // The knob (20–23) faces away from the axis, the lid (24–27) up, the bottom (28–31) down.
    for p in 20..32 {
        let (x, _, _) = teapot::patch_point(p, 0.5, 0.5);
        let n = teapot::patch_normal(p, 0.5, 0.5);
        let ok = match p {
            20..=23 => n.x * x.x + n.y * x.y > 0.0,
            24..=27 => n.z > 0.5,
            _ => n.z < -0.5,
        };
        assert!(ok, "patch {p}: normal {n:?}");
    }
    // Rays aimed along the exact patch normal at points of every patch meet the mesh within the
    // tessellation's chord error of the exact surface; the hierarchy finds the same nearest hit
    // as testing every triangle, and the shading normal is close to the patch's.
    let mesh = teapot::mesh(teapot::DEFAULT_DIVISIONS, |p| p, |n| n);
    assert!(mesh.len() > 30_000, "{} triangles", mesh.len());
    let mut worst_distance = 0f64;
    let mut worst_angle = 0f64;
    for p in 0..32 {
        for (u, v) in [(0.31, 0.47), (0.73, 0.12), (0.5, 0.9)] {
            let (x, _, _) = teapot::patch_point(p, u, v);
            let n = teapot::patch_normal(p, u, v);
            let ray = Ray::new(x + n * 0.05, -n);
            let hit = mesh
                .intersect(&ray, 0.0, f64::INFINITY)
                .expect("a ray aimed at the surface hits it");
            let brute = mesh
                .intersect_every_triangle(&ray, 0.0, f64::INFINITY)
                .unwrap();
            assert!(
                (hit.t - brute).abs() < 1e-12,
                "patch {p}: BVH {} vs all {brute}",
                hit.t
            );
            // Where the spout or handle meets the body a ray may hit the other part first.
            if hit.t > 0.04 {
                worst_distance = worst_distance.max((hit.t - 0.05).abs());
                worst_angle = worst_angle.max(hit.shading.dot(n).clamp(-1.0, 1.0).acos());
            }
        }
    }
    // Data units; Fig. 9 scales them by 0.45 at about 130 pixels a scene unit: 3e-3 is 0.2 px.
    assert!(worst_distance < 3e-3, "surface off by {worst_distance}");
    // Linear interpolation of the normals across a triangle: a few degrees where the patches
    // bend fastest (the knob's rim turns its normal by more than 180° over 24 steps).
    assert!(
        worst_angle.to_degrees() < 4.0,
        "normal off by {worst_angle}"
    );
    println!(
        "teapot mesh: {} triangles, |Δt| ≤ {worst_distance:.2e}, normal ≤ {:.3}°",
        mesh.len(),
        worst_angle.to_degrees()
    );
}
