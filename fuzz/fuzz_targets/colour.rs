//! Colour from arbitrary spectra: finite XYZ, Lab, linear and encoded sRGB for every finite
//! spectrum the constructors accept; for reflectance spectra in [0, 1], 0 ≤ XYZ ≤ the white.
//! Also the colour of arbitrary one-layer stacks through `StackColour` (point sampling).
#![no_main]

use arbitrary::{Result, Unstructured};
use libfuzzer_sys::fuzz_target;
use multifilm::colour::{
    Clamping, Illuminant, LinearSrgb, Observer, Sampling, Spectrum, StackColour, Xyz,
};
use multifilm::{Layer, Material, Stack};
use multifilm_fuzz::chance;
use multifilm_fuzz::{cosine, num, unit};

fn finite_xyz(x: &Xyz, what: &dyn std::fmt::Display) {
    assert!(
        x.x.is_finite() && x.y.is_finite() && x.z.is_finite(),
        "{what}: XYZ {x:?}"
    );
}

/// XYZ → Lab, linear sRGB and every encoding: finite.
fn spaces(xyz: &Xyz, white: Xyz, what: &dyn std::fmt::Display) {
    let lab = xyz.to_lab(white);
    assert!(
        lab.l.is_finite() && lab.a.is_finite() && lab.b.is_finite(),
        "{what}: Lab {lab:?} of {xyz:?}"
    );
    let rgb = LinearSrgb::from_xyz(*xyz);
    for clamping in [Clamping::Clip, Clamping::Desaturate, Clamping::None] {
        let s = rgb.encode(clamping);
        assert!(
            s.r.is_finite() && s.g.is_finite() && s.b.is_finite(),
            "{what}: sRGB {s:?} ({clamping:?}) of {rgb:?}"
        );
    }
}

fn run(data: &[u8]) -> Result<()> {
    let mut u = Unstructured::new(data);
    let names: Vec<&str> = Illuminant::names().collect();
    let illuminant = Illuminant::from_name(names[u.choose_index(names.len())?]).unwrap();
    let observer = if chance(&mut u, 1, 2)? {
        Observer::Cie1931
    } else {
        Observer::Cie1964
    };
    let white = illuminant.white(observer);
    let n = u.int_in_range(1usize..=40)?;
    let reflectance = chance(&mut u, 1, 2)?;
    let mut w = num(&mut u, 300.0, 900.0)?;
    let mut wavelengths = Vec::with_capacity(n);
    let mut values = Vec::with_capacity(n);
    for _ in 0..n {
        wavelengths.push(w);
        w += num(&mut u, 0.0, 60.0)?;
        values.push(if reflectance {
            unit(&mut u)?
        } else {
            num(&mut u, -1.0, 2.0)?
        });
    }
    if let Ok(spectrum) = Spectrum::new(wavelengths, values) {
        let what = format!("{spectrum:?} under {} {observer:?}", illuminant.name());
        let xyz = spectrum.xyz(illuminant, observer);
        if spectrum.values().iter().all(|v| v.abs() <= 1e6) {
            finite_xyz(&xyz, &what);
            spaces(&xyz, white, &what);
        }
        if reflectance {
            let tol = 1e-9;
            let ok = [(xyz.x, white.x), (xyz.y, white.y), (xyz.z, white.z)]
                .iter()
                .all(|&(v, w)| v >= -tol && v <= w * (1.0 + tol) + tol);
            assert!(
                ok,
                "{what}: reflectance XYZ {xyz:?} outside [0, white {white:?}]"
            );
        }
    }
    // A one-layer stack's reflected colour.
    let (Ok(film), Ok(sub)) = (
        Material::constant(num(&mut u, 1.0, 3.0)?, 0.0),
        Material::constant(num(&mut u, 0.1, 3.0)?, num(&mut u, 0.0, 5.0)?),
    ) else {
        return Ok(());
    };
    let Ok(stack) =
        Stack::with_ambient_index(1.0, vec![Layer::new(film, num(&mut u, 0.0, 3000.0)?)], sub)
    else {
        return Ok(());
    };
    let points = u.int_in_range(1usize..=24)?;
    if let Ok(colour) = StackColour::new(&stack, illuminant, observer, Sampling::Points(points)) {
        let c = cosine(&mut u)?;
        let xyz = colour.reflectance_xyz(c);
        let what = format!("{stack:?} ({points} points) at {c:e}");
        finite_xyz(&xyz, &what);
        spaces(&xyz, colour.white(), &what);
    }
    Ok(())
}

fuzz_target!(|data: &[u8]| {
    let _ = run(data);
});
