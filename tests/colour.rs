//! Colorimetry and band-averaged sampling: reference values from the CIE tables and published
//! test data, and independent sums computed here from the data files.

use multifilm::colour::{
    self, Adaptation, BandOptions, BandPlan, Bins, Clamping, Illuminant, LinearSrgb, Observer,
    Sampling, SpectralWeights, Spectrum, StackColour, Xyz, bradford_matrix, delta_e_2000,
};
use multifilm::{Error, Layer, Material, NameKind, Stack};

const CMF_1931_CSV: &str = include_str!("../data/cie/cie1931_2deg_1nm.csv");
const D65_CSV: &str = include_str!("../data/cie/illuminant_D65_1nm.csv");
const F8_CSV: &str = include_str!("../data/cie/illuminant_F8_5nm.csv");

/// Rows of a CSV file (header skipped), parsed here independently of the crate.
fn rows(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split(',').map(|v| v.trim().parse().unwrap()).collect())
        .collect()
}

fn dielectric(n: f64) -> Material {
    Material::constant(n, 0.0).unwrap()
}

fn film_on_si(thickness_nm: f64) -> Stack {
    Stack::with_ambient_index(
        1.0,
        vec![Layer::new(dielectric(1.4), thickness_nm)],
        Material::constant(4.0, 0.03).unwrap(),
    )
    .unwrap()
}

fn mat(m: &[[f64; 3]; 3], v: Xyz) -> Xyz {
    let r = |row: &[f64; 3]| row[0] * v.x + row[1] * v.y + row[2] * v.z;
    Xyz::new(r(&m[0]), r(&m[1]), r(&m[2]))
}

#[test]
fn cmf_sums_match_the_published_values() {
    // CIE 015:2018: Σ x̄, ȳ, z̄ over 360–830 nm at 1 nm; the 1964 sums are those of
    // data/cie (README sanity table). Tolerance 1e-3 (the sums are quoted to 4 decimals).
    for (observer, expected) in [
        (Observer::Cie1931, [106.8655, 106.8569, 106.8923]),
        (Observer::Cie1964, [116.6485, 116.6619, 116.6740]),
    ] {
        let cmf = observer.cmf();
        assert_eq!(cmf.len(), colour::CIE_NODES);
        for c in 0..3 {
            let sum: f64 = cmf.iter().map(|r| r[c]).sum();
            assert!(
                (sum - expected[c]).abs() < 1e-3,
                "{observer:?} channel {c}: {sum}"
            );
        }
    }
    // ȳ peaks at 1.0 at 555 nm (1931).
    let y555 = Observer::Cie1931.cmf_at(555.0)[1];
    assert!((y555 - 1.0).abs() < 1e-6, "ybar(555) = {y555}");
}

#[test]
fn d65_white_point() {
    let w = Illuminant::d65().white(Observer::Cie1931);
    for (got, want) in [(w.x, 0.95047), (w.y, 1.0), (w.z, 1.08883)] {
        assert!((got - want).abs() < 1e-4, "{w:?}");
    }
    // A (CIE 15: xy = 0.44757, 0.40745).
    let colour::Chromaticity { x, y } = Illuminant::from_name("A")
        .unwrap()
        .white(Observer::Cie1931)
        .chromaticity();
    assert!(
        (x - 0.44757).abs() < 2e-5 && (y - 0.40745).abs() < 2e-5,
        "A: {x} {y}"
    );
}

#[test]
fn perfect_reflector_is_srgb_white_under_d65_and_adapted_f8() {
    let one = Spectrum::from_fn_cie_grid(|_| 1.0).unwrap();
    let d65 = Illuminant::d65();
    let xyz = one.xyz(d65, Observer::Cie1931);
    assert!((xyz.y - 1.0).abs() < 1e-12);
    let rgb = LinearSrgb::from_xyz(xyz);
    for v in [rgb.r, rgb.g, rgb.b] {
        assert!((v - 1.0).abs() < 1e-3, "D65 white: {rgb:?}");
    }

    let f8 = Illuminant::from_name("F8").unwrap();
    let xyz_f8 = one.xyz(f8, Observer::Cie1931);
    let unadapted = LinearSrgb::from_xyz(xyz_f8);
    // Without adaptation the F8 white is visibly warm (not (1, 1, 1)): blue is low.
    assert!(unadapted.b < 0.9, "{unadapted:?}");
    let m = bradford_matrix(f8.white(Observer::Cie1931), d65.white(Observer::Cie1931));
    let adapted = LinearSrgb::from_xyz(mat(&m, xyz_f8));
    for v in [adapted.r, adapted.g, adapted.b] {
        assert!((v - 1.0).abs() < 1e-3, "F8 adapted white: {adapted:?}");
    }
    // The same through StackColour's adaptation option, on an (imperfect) mirror stack:
    // the adapted colour of the illuminant white is white.
    let stack = film_on_si(100.0);
    let c = StackColour::new(&stack, f8, Observer::Cie1931, Sampling::Cie1nm)
        .unwrap()
        .with_adaptation(Adaptation::BradfordToD65);
    let white = c.linear_srgb(c.white());
    for v in [white.r, white.g, white.b] {
        assert!((v - 1.0).abs() < 1e-3, "{white:?}");
    }
}

#[test]
fn illuminant_lookup_is_case_insensitive_and_suggests() {
    for (asked, name) in [
        ("d65", "D65"),
        ("f8", "F8"),
        ("fl3.10", "FL3.10"),
        ("FL3_2", "FL3.2"),
        ("FL11", "F11"),
    ] {
        assert_eq!(Illuminant::from_name(asked).unwrap().name(), name);
    }
    assert_eq!(Illuminant::names().count(), 2 + 12 + 15);
    match Illuminant::from_name("D56") {
        Err(Error::UnknownName {
            kind,
            name,
            suggestions,
        }) => {
            assert_eq!(kind, NameKind::Illuminant);
            assert_eq!(name, "D56");
            assert_eq!(suggestions.first().map(String::as_str), Some("D65"));
        }
        other => panic!("expected an error, got {other:?}"),
    }
    let message = Illuminant::from_name("D56").unwrap_err().to_string();
    assert!(
        message.starts_with("unknown illuminant 'D56'; did you mean D65"),
        "{message}"
    );
    assert_eq!(Observer::from_name("10").unwrap(), Observer::Cie1964);
    assert_eq!(Observer::from_name("CIE 1931").unwrap(), Observer::Cie1931);
    match Observer::from_name("1976") {
        Err(Error::UnknownName {
            kind, suggestions, ..
        }) => {
            assert_eq!(kind, NameKind::Observer);
            assert_eq!(suggestions, ["1931", "1964"]);
        }
        other => panic!("expected an error, got {other:?}"),
    }
    // F-series tables cover 380–780 nm; outside it S = 0.
    let f1 = Illuminant::from_name("F1").unwrap();
    assert_eq!(f1.data_range_nm(), (380.0, 780.0));
    assert_eq!(f1.spd()[0], 0.0);
    // F1 at 382 nm lies 2/5 of the way from 380 (1.87) to 385 (2.36).
    let s382 = f1.spd()[22];
    assert!(
        (s382 - (1.87 + 0.4 * (2.36 - 1.87))).abs() < 1e-12,
        "{s382}"
    );
}

#[test]
fn srgb_encoding_clamping_and_gamut() {
    assert!((colour::encode_channel(0.5) - 0.735_356_983_052_449).abs() < 1e-12);
    for v in [0.0, 0.001, 0.003_130_8, 0.2, 0.5, 1.0] {
        assert!((colour::decode_channel(colour::encode_channel(v)) - v).abs() < 1e-12);
    }
    let grey = LinearSrgb {
        r: 0.5,
        g: 0.5,
        b: 0.5,
    };
    assert_eq!(grey.encode(Clamping::Clip).to_u8(), [188, 188, 188]);

    // A narrow band at 510 nm is outside the sRGB gamut: red is negative.
    let band = Spectrum::from_fn_cie_grid(|w| {
        if (505.0..=515.0).contains(&w) {
            1.0
        } else {
            0.0
        }
    })
    .unwrap();
    let rgb = LinearSrgb::from_xyz(band.xyz(Illuminant::d65(), Observer::Cie1931));
    let excess = rgb.gamut_excess();
    assert!(
        rgb.r < 0.0 && excess.below > 0.0 && !excess.is_within(1e-6),
        "{rgb:?}"
    );
    let clipped = rgb.clamped(Clamping::Clip);
    assert!(clipped.gamut_excess().is_within(0.0));
    let desat = rgb.clamped(Clamping::Desaturate);
    assert!(desat.gamut_excess().is_within(1e-12), "{desat:?}");
    // Desaturation keeps green dominant and lifts red to zero exactly.
    assert!(desat.r.abs() < 1e-12 && desat.g > desat.b);
    let raw = rgb.encode(Clamping::None);
    assert!(raw.r < 0.0, "unclamped encoding keeps the sign: {raw:?}");
    assert_eq!(raw.to_u8()[0], 0);
    // Lab of the white is (100, 0, 0).
    let w = Illuminant::d65().white(Observer::Cie1931);
    let lab = w.to_lab(w);
    assert!((lab.l - 100.0).abs() < 1e-12 && lab.a.abs() < 1e-12 && lab.b.abs() < 1e-12);
}

#[test]
fn bin_weights_sum_to_the_white() {
    let f8 = Illuminant::from_name("F8").unwrap();
    for count in [1, 7, 32, 401] {
        let w = SpectralWeights::for_bins(&Bins::visible(count).unwrap(), f8, Observer::Cie1964);
        let sum = w.xyz(&vec![1.0; count]);
        let white = f8.white(Observer::Cie1964);
        for (a, b) in [(sum.x, white.x), (sum.y, white.y), (sum.z, white.z)] {
            assert!((a - b).abs() < 1e-12, "{count} bins: {sum:?} vs {white:?}");
        }
    }
    // Bins wider than the colour range see nothing outside 360–830 nm.
    let wide = SpectralWeights::for_bins(
        &Bins::from_edges(vec![300.0, 360.0, 830.0, 900.0]).unwrap(),
        Illuminant::d65(),
        Observer::Cie1931,
    );
    assert_eq!(wide.weights()[0], [0.0; 3]);
    assert_eq!(wide.weights()[2], [0.0; 3]);
}

/// The plain CIE 1 nm sum, computed here from the data files: X = Σ S x̄ R / Σ S ȳ; also the
/// largest possible effect of the half weights at 360 and 830 nm the crate uses (R ≤ 1):
/// ½ (S x̄(360) + S x̄(830)) / Σ S ȳ, and likewise for Y and Z.
fn plain_sum_xyz(stack: &Stack, cos_theta: f64, spd: &[f64]) -> (Xyz, [f64; 3]) {
    let cmf = rows(CMF_1931_CSV);
    let mut s = [0.0; 3];
    let mut norm = 0.0;
    for (row, &sv) in cmf.iter().zip(spd) {
        let r = stack.sample(row[0]).unwrap().evaluate(cos_theta).r();
        for c in 0..3 {
            s[c] += sv * row[c + 1] * r;
        }
        norm += sv * row[2];
    }
    let last = cmf.len() - 1;
    let ends = |c: usize| 0.5 * (spd[0] * cmf[0][c + 1] + spd[last] * cmf[last][c + 1]) / norm;
    // Normalising by the trapezoid Σ S ȳ changes values by at most the Y end term, relatively.
    let bound = [ends(0) + ends(1), 2.0 * ends(1), ends(2) + ends(1)];
    (Xyz::new(s[0] / norm, s[1] / norm, s[2] / norm), bound)
}

#[test]
fn thin_film_colours_match_an_independent_sum() {
    let d65: Vec<f64> = rows(D65_CSV)
        .iter()
        .filter(|r| r[0] >= 360.0)
        .map(|r| r[1])
        .collect();
    // F8 onto 1 nm by linear interpolation, zero outside 380–780 nm.
    let f8_rows = rows(F8_CSV);
    let f8: Vec<f64> = (360..=830)
        .map(|w| {
            let w = w as f64;
            match f8_rows.windows(2).find(|p| p[0][0] <= w && w <= p[1][0]) {
                Some(p) => p[0][1] + (w - p[0][0]) / (p[1][0] - p[0][0]) * (p[1][1] - p[0][1]),
                None => 0.0,
            }
        })
        .collect();
    assert_eq!(d65.len(), 471);
    for (name, spd) in [("D65", &d65), ("F8", &f8)] {
        let illuminant = Illuminant::from_name(name).unwrap();
        for thickness in [100.0, 300.0, 500.0] {
            let stack = film_on_si(thickness);
            let colour =
                StackColour::new(&stack, illuminant, Observer::Cie1931, Sampling::Cie1nm).unwrap();
            for angle in [0.0f64, 45.0, 75.0] {
                let c = angle.to_radians().cos();
                let got = colour.reflectance_xyz(c);
                let (want, bound) = plain_sum_xyz(&stack, c, spd);
                // The only difference allowed is the crate's half weights at 360 and 830 nm.
                for (i, (a, b)) in [(got.x, want.x), (got.y, want.y), (got.z, want.z)]
                    .into_iter()
                    .enumerate()
                {
                    assert!(
                        (a - b).abs() <= bound[i] + 1e-14,
                        "{name} {thickness} nm {angle}°: {got:?} vs {want:?}"
                    );
                }
                assert!(bound.iter().all(|&b| b < 2e-6), "{bound:?}");
            }
        }
    }
}

/// The mean of f over [a, b] by the midpoint rule with `n` points, straight from Stack::sample.
fn fine_mean(stack: &Stack, a: f64, b: f64, n: usize, cos_theta: f64) -> f64 {
    let h = (b - a) / n as f64;
    (0..n)
        .map(|i| {
            stack
                .sample(a + (i as f64 + 0.5) * h)
                .unwrap()
                .evaluate(cos_theta)
                .r()
        })
        .sum::<f64>()
        / n as f64
}

#[test]
fn band_average_converges_to_the_fine_mean() {
    let stack = film_on_si(5000.0);
    let bins = Bins::from_edges(vec![450.0, 480.0]).unwrap();
    let reference = fine_mean(&stack, 450.0, 480.0, 30_000, 1.0);
    let mut errors = Vec::new();
    for m in [2, 8, 32, 128] {
        let plan = BandPlan::new(&stack, bins.clone(), BandOptions::fixed(m)).unwrap();
        assert_eq!(plan.total_subsamples(), m);
        errors.push((plan.evaluate(1.0)[0].r() - reference).abs());
    }
    // The bin holds ≈ 1.9 periods of λ²/OPD (OPD = 14 µm): 2 sub-samples are far off, 128 converged.
    assert!(errors[0] > 1e-2, "{errors:?}");
    assert!(errors[3] < 1e-5, "{errors:?}");
    assert!(errors.windows(2).all(|e| e[1] < e[0]), "{errors:?}");
    // The adaptive choice lands near the converged value too.
    let adaptive = BandPlan::new(&stack, bins, BandOptions::default()).unwrap();
    assert!(
        adaptive.subsample_count(0) >= 15,
        "{}",
        adaptive.subsample_count(0)
    );
    assert!((adaptive.evaluate(1.0)[0].r() - reference).abs() < 1e-3);
}

#[test]
fn lossless_band_means_conserve_energy() {
    // Cylinder-like dielectric stack on glass: R + T = 1 in every bin for s and p.
    let stack = Stack::with_ambient_index(
        1.0,
        vec![
            Layer::new(dielectric(2.0), 1000.0),
            Layer::new(dielectric(1.4), 1000.0),
            Layer::new(dielectric(2.0), 1000.0),
            Layer::new(dielectric(1.4), 1000.0),
        ],
        dielectric(1.5),
    )
    .unwrap();
    let plan = BandPlan::new(&stack, Bins::visible(32).unwrap(), BandOptions::default()).unwrap();
    for angle in [0.0f64, 45.0, 75.0] {
        for (b, m) in plan.evaluate(angle.to_radians().cos()).iter().enumerate() {
            for (r, t) in [
                (m.reflectance.s, m.transmittance.s),
                (m.reflectance.p, m.transmittance.p),
            ] {
                assert!(
                    (r + t - 1.0).abs() < 1e-12,
                    "bin {b} at {angle}°: R {r} T {t}"
                );
            }
        }
    }
}

#[test]
fn thick_film_band_colour_is_close_to_a_fine_reference() {
    // 20 µm of n = 1.4 on Si under F8: 32 band-averaged bins against a 0.05 nm reference.
    let stack = film_on_si(20_000.0);
    let f8 = Illuminant::from_name("F8").unwrap();
    let reference = StackColour::new(
        &stack,
        f8,
        Observer::Cie1931,
        Sampling::Bands(9400, BandOptions::fixed(1)),
    )
    .unwrap();
    let bands = StackColour::new(
        &stack,
        f8,
        Observer::Cie1931,
        Sampling::Bands(32, BandOptions::default()),
    )
    .unwrap();
    let points = StackColour::new(&stack, f8, Observer::Cie1931, Sampling::Points(32)).unwrap();
    let lab = |c: &StackColour| c.lab(c.reflectance_xyz(1.0));
    let de_band = delta_e_2000(lab(&reference), lab(&bands));
    let de_point = delta_e_2000(lab(&reference), lab(&points));
    assert!(de_band < 1.0, "band ΔE00 {de_band}");
    assert!(
        de_point > 2.0 * de_band,
        "point ΔE00 {de_point} vs band {de_band}"
    );
}

#[test]
fn bad_inputs_are_errors() {
    assert!(Bins::visible(0).is_err());
    assert!(Bins::uniform(500.0, 400.0, 4).is_err());
    assert!(Bins::from_edges(vec![400.0, 400.0]).is_err());
    assert!(Spectrum::new(vec![400.0, 500.0], vec![1.0]).is_err());
    assert!(Spectrum::new(vec![400.0, 500.0], vec![1.0, f64::NAN]).is_err());
    let stack = film_on_si(100.0);
    let bad = BandOptions {
        samples_per_period: f64::NAN,
        ..BandOptions::default()
    };
    assert!(BandPlan::new(&stack, Bins::visible(4).unwrap(), bad).is_err());
    assert!(BandPlan::new(&stack, Bins::visible(4).unwrap(), BandOptions::fixed(0)).is_err());
    assert!(
        StackColour::new(
            &stack,
            Illuminant::d65(),
            Observer::Cie1931,
            Sampling::Points(0)
        )
        .is_err()
    );
}

#[test]
fn integrated_sample_weights_are_consistent() {
    let d65 = Illuminant::d65();
    // A constant spectrum on an irregular grid (partly outside 360–830 nm) gives the white.
    let grid = [300.0, 371.3, 402.0, 555.5, 556.0, 700.25, 901.0];
    let w = SpectralWeights::for_samples_integrated(&grid, d65, Observer::Cie1931).unwrap();
    let white = d65.white(Observer::Cie1931);
    let sum = w.xyz(&[1.0; 7]);
    for (a, b) in [(sum.x, white.x), (sum.y, white.y), (sum.z, white.z)] {
        assert!((a - b).abs() < 1e-12, "{sum:?} vs {white:?}");
    }
    // A smooth spectrum: 0.05 nm samples integrated exactly agree with the CIE 1 nm sum to the
    // size of the trapezoid rule's error (h²/12 · (R·S·x̄)'' ≲ 1e-5 here).
    let f = |w: f64| 0.5 + 0.4 * (w / 60.0).sin();
    let fine: Vec<f64> = (0..9400).map(|i| 360.025 + 0.05 * i as f64).collect();
    let values: Vec<f64> = fine.iter().map(|&x| f(x)).collect();
    let exact = SpectralWeights::for_samples_integrated(&fine, d65, Observer::Cie1931)
        .unwrap()
        .xyz(&values);
    let cie = Spectrum::from_fn_cie_grid(f)
        .unwrap()
        .xyz(d65, Observer::Cie1931);
    for (a, b) in [(exact.x, cie.x), (exact.y, cie.y), (exact.z, cie.z)] {
        assert!((a - b).abs() < 1e-5, "{exact:?} vs {cie:?}");
    }
}

#[test]
fn bin_means_are_worse_than_subsample_weights_under_f8() {
    // 5 µm film at normal incidence under F8 with 32 bins: holding bin means constant misses
    // where the mercury lines fall inside the bins (docs/spectral-sampling.md).
    let stack = film_on_si(5000.0);
    let f8 = Illuminant::from_name("F8").unwrap();
    let make = |s| StackColour::new(&stack, f8, Observer::Cie1931, s).unwrap();
    let reference = make(Sampling::Bands(9400, BandOptions::fixed(1)));
    let bands = make(Sampling::Bands(32, BandOptions::default()));
    let means = make(Sampling::BinMeans(32, BandOptions::default()));
    assert_eq!(bands.cost(), means.cost());
    let lab = |c: &StackColour| c.lab(c.reflectance_xyz(1.0));
    let de_bands = delta_e_2000(lab(&reference), lab(&bands));
    let de_means = delta_e_2000(lab(&reference), lab(&means));
    assert!(
        de_bands < 0.5 && de_means > 1.0,
        "bands {de_bands}, bin means {de_means}"
    );
}

#[cfg(feature = "serde")]
#[path = "../examples/eval.rs"]
#[allow(dead_code)]
mod eval;

/// Runs `eval` with `args`; returns (status, stdout) or the usage error.
#[cfg(feature = "serde")]
fn eval_run(args: &[&str]) -> Result<(u8, String), String> {
    let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    let mut input = std::io::Cursor::new(Vec::new());
    let mut out = Vec::new();
    let code = eval::run(&args, &mut input, &mut out)?;
    Ok((code, String::from_utf8(out).unwrap()))
}

#[cfg(feature = "serde")]
fn csv_rows(out: &str) -> Vec<Vec<f64>> {
    out.lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

#[cfg(feature = "serde")]
#[test]
fn eval_colour_prints_the_colour_csv() {
    let teapot = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/stacks/teapot-constant.json"
    );
    let (code, out) = eval_run(&[teapot, "--colour", "d65", "--angles", "0,45,75"]).unwrap();
    assert_eq!(code, 0);
    assert_eq!(
        out.lines().next().unwrap(),
        "angle_deg,X,Y,Z,L,a,b,r_lin,g_lin,b_lin,r,g,b"
    );
    let table = csv_rows(&out);
    assert_eq!(table.len(), 3);
    // The same stack built here; XYZ against the independent plain 1 nm sum.
    let d = |n: f64| Material::constant(n, 0.0).unwrap();
    let stack = Stack::with_ambient_index(
        1.0,
        vec![
            Layer::new(d(1.4), 1000.0),
            Layer::new(Material::constant(0.05, 3.3).unwrap(), 5.0),
            Layer::new(d(1.4), 1000.0),
        ],
        Material::constant(1.0, 6.9).unwrap(),
    )
    .unwrap();
    let d65: Vec<f64> = rows(D65_CSV)
        .iter()
        .filter(|r| r[0] >= 360.0)
        .map(|r| r[1])
        .collect();
    let white = Illuminant::d65().white(Observer::Cie1931);
    for row in &table {
        let c = row[0].to_radians().cos();
        let (want, bound) = plain_sum_xyz(&stack, c, &d65);
        for (i, w) in [want.x, want.y, want.z].into_iter().enumerate() {
            assert!(
                (row[1 + i] - w).abs() <= bound[i] + 1e-12,
                "{row:?} vs {want:?}"
            );
        }
        // L* from Y by the CIE formula (Y/Yn > (6/29)³ here).
        assert!((row[4] - (116.0 * (row[2] / white.y).cbrt() - 16.0)).abs() < 1e-9);
        // Encoded sRGB is the clipped linear value through the transfer function.
        for i in 0..3 {
            let lin = row[7 + i].clamp(0.0, 1.0);
            assert!((row[10 + i] - colour::encode_channel(lin)).abs() < 1e-12);
        }
    }
    // 32 band-averaged bins agree with the 1 nm sum to well under ΔE00 = 1 for this stack.
    let (_, banded) = eval_run(&[
        teapot, "--colour", "D65", "--angles", "0,45,75", "--bins", "32",
    ])
    .unwrap();
    for (a, b) in table.iter().zip(csv_rows(&banded)) {
        let lab = |r: &[f64]| colour::Lab {
            l: r[4],
            a: r[5],
            b: r[6],
        };
        let de = delta_e_2000(lab(a), lab(&b));
        assert!(de < 1.0 && de > 0.0, "ΔE00 {de}");
    }
    // --adapt changes RGB, not XYZ; --observer 1964 changes XYZ.
    let (_, f8) = eval_run(&[teapot, "--colour", "F8", "--angles", "0"]).unwrap();
    let (_, f8a) = eval_run(&[teapot, "--colour", "F8", "--angles", "0", "--adapt"]).unwrap();
    let (f8, f8a) = (&csv_rows(&f8)[0], &csv_rows(&f8a)[0]);
    assert_eq!(f8[1..7], f8a[1..7]);
    assert!(
        (f8[9] - f8a[9]).abs() > 0.05,
        "adaptation raises blue: {f8:?} {f8a:?}"
    );
    let (_, o64) = eval_run(&[
        teapot,
        "--colour",
        "F8",
        "--angles",
        "0",
        "--observer",
        "1964",
    ])
    .unwrap();
    assert!((csv_rows(&o64)[0][1] - f8[1]).abs() > 1e-4);
}

#[cfg(feature = "serde")]
#[test]
fn eval_colour_errors_are_clear() {
    let teapot = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/stacks/teapot-constant.json"
    );
    let e = eval_run(&[teapot, "--colour", "D56"]).unwrap_err();
    assert!(e.contains("D56") && e.contains("D65"), "{e}");
    let e = eval_run(&[teapot, "--colour", "D65", "--bins", "0"]).unwrap_err();
    assert!(e.contains("--bins"), "{e}");
    let e = eval_run(&[teapot, "--colour", "D65", "--wavelengths", "400,500"]).unwrap_err();
    assert!(e.contains("--bins"), "{e}");
    let e = eval_run(&[teapot, "--bins", "32"]).unwrap_err();
    assert!(e.contains("--colour"), "{e}");
    let e = eval_run(&[teapot, "--colour", "D65", "--observer", "1976"]).unwrap_err();
    assert!(e.contains("1931"), "{e}");
}

/// The incoherent (intensity-summed) reflectance of a lossless film between two dielectrics at
/// normal incidence: R = R₁ + (1 − R₁)² R₂ / (1 − R₁ R₂), with R₁, R₂ the two interfaces.
fn incoherent_r(n0: f64, n1: f64, n2: f64) -> f64 {
    let r1 = ((n0 - n1) / (n0 + n1)).powi(2);
    let r2 = ((n1 - n2) / (n1 + n2)).powi(2);
    r1 + (1.0 - r1).powi(2) * r2 / (1.0 - r1 * r2)
}

#[test]
fn thick_film_band_means_tend_to_the_incoherent_limit() {
    let limit = incoherent_r(1.0, 1.4, 1.5);
    // 200 µm is resolved (≈ 8 sub-samples per period); 1 mm hits the 256 cap in every bin.
    for (thickness, tolerance) in [(200_000.0, 1e-3), (1_000_000.0, 5e-4)] {
        let stack = Stack::with_ambient_index(
            1.0,
            vec![Layer::new(dielectric(1.4), thickness)],
            dielectric(1.5),
        )
        .unwrap();
        let plan =
            BandPlan::new(&stack, Bins::visible(32).unwrap(), BandOptions::default()).unwrap();
        let means = plan.evaluate(1.0);
        let worst = means
            .iter()
            .map(|m| (m.r() - limit).abs())
            .fold(0.0, f64::max);
        // The coherent R swings over [R_min, R_max] ≈ limit ± 0.03: the bin means are far
        // inside that band.
        assert!(
            worst < tolerance,
            "{thickness} nm: worst |mean R − incoherent| = {worst}"
        );
        if thickness > 500_000.0 {
            assert!((0..plan.len()).all(|b| plan.subsample_count(b) <= 256));
        }
    }
}

#[test]
fn band_plan_samples_dispersive_materials_at_every_subsample() {
    // A steeply dispersive film (n from 2.0 at 400 nm to 1.5 at 700 nm): the plan's bin mean is
    // the mean over its own sub-sample wavelengths of R from Stack::sample there.
    let film = Material::table("steep", &[[400.0, 2.0, 0.0], [700.0, 1.5, 0.0]]).unwrap();
    let stack =
        Stack::with_ambient_index(1.0, vec![Layer::new(film, 3000.0)], dielectric(1.5)).unwrap();
    let bins = Bins::uniform(420.0, 680.0, 8).unwrap();
    let plan = BandPlan::new(&stack, bins, BandOptions::default()).unwrap();
    let means = plan.evaluate(0.8);
    for (b, m) in means.iter().enumerate() {
        let w: Vec<f64> = plan.subsample_wavelengths_nm(b).collect();
        let direct = w
            .iter()
            .map(|&x| stack.sample(x).unwrap().evaluate(0.8).r())
            .sum::<f64>()
            / w.len() as f64;
        assert!((m.r() - direct).abs() < 1e-14, "bin {b}");
        let (lo, hi) = plan.bins().bin(b);
        assert!(w.iter().all(|&x| lo < x && x < hi));
    }
    // Outside the table's range the plan is an error naming the layer.
    let err = BandPlan::new(&stack, Bins::visible(4).unwrap(), BandOptions::default()).unwrap_err();
    assert!(err.to_string().contains("layer 1"), "{err}");
}

#[test]
fn convenience_functions_agree_with_stack_colour() {
    let stack = film_on_si(300.0);
    let d65 = Illuminant::d65();
    let xyz = colour::reflection_xyz(&stack, 0.9, d65, Observer::Cie1931, 16).unwrap();
    let c = StackColour::new(
        &stack,
        d65,
        Observer::Cie1931,
        Sampling::Bands(16, BandOptions::default()),
    )
    .unwrap();
    assert_eq!(xyz, c.reflectance_xyz(0.9));
    let srgb =
        colour::reflection_srgb(&stack, 0.9, d65, 16, Adaptation::None, Clamping::Clip).unwrap();
    assert_eq!(srgb.linear, LinearSrgb::from_xyz(xyz));
    assert_eq!(srgb.encoded, srgb.linear.encode(Clamping::Clip));
    assert!(colour::reflection_xyz(&stack, 0.9, d65, Observer::Cie1931, 0).is_err());
}

#[test]
fn plans_for_an_oblique_angle_need_fewer_subsamples() {
    let stack = film_on_si(20_000.0);
    let c75 = 75f64.to_radians().cos();
    let bins = Bins::visible(32).unwrap();
    let all = BandPlan::new(&stack, bins.clone(), BandOptions::default()).unwrap();
    let oblique = BandPlan::for_angle(&stack, bins, BandOptions::default(), c75).unwrap();
    // Re q = √(1.4² − sin²75°) = 1.013 against 1.4: about 0.72 of the sub-samples.
    let ratio = oblique.total_subsamples() as f64 / all.total_subsamples() as f64;
    assert!(ratio > 0.65 && ratio < 0.8, "{ratio}");
    // Both give bin means close to a fine reference at 75°.
    let (a, b) = oblique.bins().bin(10);
    let reference = fine_mean(&stack, a, b, 20_000, c75);
    for plan in [&all, &oblique] {
        let m = plan.evaluate(c75)[10].r();
        assert!((m - reference).abs() < 5e-4, "{m} vs {reference}");
    }
    assert!(
        BandPlan::for_angle(
            &film_on_si(10.0),
            Bins::visible(2).unwrap(),
            BandOptions::default(),
            1.5
        )
        .is_err()
    );
}

#[path = "../examples/plot.rs"]
#[allow(dead_code)]
mod plot;

#[test]
fn plot_example_writes_three_pngs_and_reports_bad_input() {
    let dir = std::env::temp_dir().join(format!("multifilm-plot-test-{}", std::process::id()));
    let out = dir.to_str().unwrap();
    let args = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    plot::run(&args(&[
        "--out",
        out,
        "--name",
        "t",
        "--illuminant",
        "f8",
        "--adapt",
    ]))
    .unwrap();
    for suffix in ["angle", "wavelength", "colour"] {
        let bytes = std::fs::read(dir.join(format!("t-{suffix}.png"))).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{suffix}");
        assert!(bytes.len() > 5_000, "{suffix}: {} bytes", bytes.len());
    }
    std::fs::remove_dir_all(&dir).unwrap();
    let e = plot::run(&args(&["--illuminant", "D56"])).unwrap_err();
    assert!(e.contains("D65"), "{e}");
    let e = plot::run(&args(&["--bogus"])).unwrap_err();
    assert!(e.contains("--bogus"), "{e}");
    let e = plot::run(&args(&["--wavelengths", "500,x"])).unwrap_err();
    assert!(e.contains("'x'"), "{e}");
}
