//! The example tracer (`examples/tracer/`): determinism, no NaN, iridescence measured on the
//! rendered pixels, geometry and the command line. Only tiny images, so CI stays fast.
#![allow(dead_code)]

#[path = "../examples/tracer/camera.rs"]
mod camera;
#[path = "../examples/tracer/cli.rs"]
mod cli;
#[path = "../examples/tracer/geometry.rs"]
mod geometry;
#[path = "../examples/tracer/optics.rs"]
mod optics;
#[path = "../examples/tracer/render.rs"]
mod render;
#[path = "../examples/tracer/scene.rs"]
mod scene;
#[path = "../examples/tracer/shading.rs"]
mod shading;

use geometry::{Ray, Shape, Vec3};
use optics::Evaluation;
use render::{Colour, Image, ObjectStats, object_stats};
use scene::{Figure, Layout, Role};

fn layout(figure: Figure, rough: bool, panel: Option<usize>, w: usize, h: usize) -> Layout {
    scene::build(figure, rough, panel, w, h, Evaluation::Table).expect("the scenes build")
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
    // Panels (a) Si with Ag, (f) rough Al with Ag, (g) Al with Au, each 48×32 pixels.
    for (panel, letter) in [(0, 'a'), (5, 'f'), (6, 'g')] {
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
            coated.mean_chroma > bare.mean_chroma + 3.0,
            "({letter}): coated C* {:.2} vs bare {:.2}",
            coated.mean_chroma,
            bare.mean_chroma
        );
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
fn refraction_obeys_snell_and_reports_total_internal_reflection() {
    let n = Vec3::new(0.0, 1.0, 0.0);
    let d = Vec3::new(0.6, -0.8, 0.0); // sin θ = 0.6
    let t = d.refract(n, 1.0 / 1.5).unwrap();
    assert!((t.x - 0.4).abs() < 1e-12, "sin θ_t = 0.6/1.5");
    assert!(d.refract(n, 1.5 / 1.0).is_some()); // sin θ_t = 0.9
    assert!(Vec3::new(0.8, -0.6, 0.0).refract(n, 1.5).is_none()); // 1.2 > 1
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
        (&["--scene", "fig7"][..], "fig8 or fig9"),
        (&["--width", "0"], "between 1 and"),
        (&["--width", "-3"], "positive whole number"),
        (&["--spp"], "needs a value"),
        (&["--frobnicate"], "unknown argument"),
        (&["--scene", "fig8", "--rough"], "fig9 only"),
        (&["--panel", "z", "--scene", "fig8"], "a..i"),
        (&["--panel", "b"], "fig8 only"),
        (&["--out"], "file name"),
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
