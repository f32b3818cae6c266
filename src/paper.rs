//! The film systems of the paper's examples, ready-made: the three objects of Table 1 (Teapot,
//! Cylinder, Sphere, rendered in Fig. 9), the coated spheres of Fig. 8 and the roughness of
//! Fig. 9(b).
//!
//! H. Hirayama, K. Kaneda, H. Yamashita, Y. Monden, *An Accurate Illumination Model for Objects
//! Coated with Multilayer Films*, Eurographics 2000, Sec. 6, Table 1 and Figs. 8–9.
//!
//! Table 1 lists, from the ambient medium (air) down:
//!
//! | object   | layers (thickness)                                   | substrate |
//! |----------|------------------------------------------------------|-----------|
//! | Teapot   | A (1000 nm), silver (5 nm), A (1000 nm)              | aluminium |
//! | Cylinder | B (1000 nm), A (1000 nm), B (1000 nm), A (1000 nm)   | silicon   |
//! | Sphere   | A (1000 nm), gold (5 nm), A (1000 nm)                | copper    |
//!
//! with dielectric A of n = 1.4 and dielectric B of n = 2.0. The paper gives no indices for the
//! metals and silicon, so this module offers two kinds of stack:
//! - measured: [`teapot`], [`cylinder`], [`sphere`] (and [`table1`]) take the library's default
//!   datasets ([`library::from_name`](crate::library::from_name): `Ag`, `Al`, `Si`, `Au`, `Cu`), dispersive over the visible;
//! - constant: [`teapot_constant`], [`teapot_constant_550nm`] and [`cylinder_constant_550nm`]
//!   give the metals and silicon one wavelength-independent index each, for tests, benches and
//!   examples that want a stack valid at every wavelength and numbers that do not move with the
//!   library's data. They are stand-ins, not the library's values: at 550 nm the library gives
//!   Ag_McPeak2015 0.044 + 3.61i, Al_McPeak2015 0.79 + 5.85i and Si_Green2008 4.077 + 0.028i.
//!
//! The same three-layer coating (A, 5 nm of metal, A) on silicon or aluminium is the coated
//! sphere of Fig. 8: [`three_layer_coating`] builds it on any substrate. Fig. 8 varies the rms
//! roughness σ₀ over 0, 25 and 50 nm ([`FIG8_RMS_HEIGHTS_NM`]); Fig. 9(b) uses σ₀ = 50 nm; both
//! use the autocorrelation length τ = 300 nm ([`CORRELATION_LENGTH_NM`]). [`fig9b_roughness`]
//! and [`roughened`] apply the Fig. 9(b) values.
//!
//! Dielectric materials keep the crate's default names (`n=1.4`, `n=2`), the library's metals
//! their dataset names (`Ag_McPeak2015`, …), as in the stack files of `examples/stacks/`.
//!
//! # Example
//! ```
//! use multifilm::paper;
//! let teapot = paper::teapot()?; // Table 1, measured Ag and Al
//! assert_eq!(teapot.layers().len(), 3);
//! assert_eq!(teapot.layers()[1].thickness_nm, paper::METAL_THICKNESS_NM);
//! let r = teapot.sample(550.0)?.evaluate(1.0).r();
//! assert!(r > 0.0 && r < 1.0);
//! // Fig. 9(b): the same stack on a rough substrate (σ₀ = 50 nm, τ = 300 nm).
//! let rough = paper::roughened(teapot)?;
//! assert_eq!(rough.roughness().map(|s| s.rms_height_nm), Some(50.0));
//! # Ok::<(), multifilm::Error>(())
//! ```

use crate::error::Result;
use crate::library::from_name;
use crate::material::Material;
use crate::prelude::*;
use crate::stack::{Layer, Roughness, Stack};

/// Refractive index of the paper's dielectric A (Table 1).
pub const DIELECTRIC_A_N: f64 = 1.4;
/// Refractive index of the paper's dielectric B (Table 1).
pub const DIELECTRIC_B_N: f64 = 2.0;
/// Thickness in nm of every dielectric layer of Table 1 and Fig. 8.
pub const DIELECTRIC_THICKNESS_NM: f64 = 1000.0;
/// Thickness in nm of the silver and gold layers of Table 1 and Fig. 8.
pub const METAL_THICKNESS_NM: f64 = 5.0;
/// The rms roughness σ₀ in nm of the rough surfaces of Fig. 9(b).
pub const FIG9B_RMS_HEIGHT_NM: f64 = 50.0;
/// The rms roughness σ₀ in nm of the three columns of Fig. 8 (0 is ideally smooth).
pub const FIG8_RMS_HEIGHTS_NM: [f64; 3] = [0.0, 25.0, 50.0];
/// The autocorrelation length τ in nm of every rough surface of Figs. 8 and 9.
pub const CORRELATION_LENGTH_NM: f64 = 300.0;

/// Dielectric A: n = 1.4, k = 0 (Table 1).
///
/// # Errors
/// None in practice (the index is valid); the `Result` is that of [`Material::constant`].
pub fn dielectric_a() -> Result<Material> {
    Material::constant(DIELECTRIC_A_N, 0.0)
}

/// Dielectric B: n = 2.0, k = 0 (Table 1).
///
/// # Errors
/// None in practice (the index is valid); the `Result` is that of [`Material::constant`].
pub fn dielectric_b() -> Result<Material> {
    Material::constant(DIELECTRIC_B_N, 0.0)
}

/// The Teapot's and Sphere's coating of Table 1 (and the coated spheres of Fig. 8) on any
/// substrate: air | A, 1000 nm | `metal`, 5 nm | A, 1000 nm | `substrate`, smooth.
///
/// # Errors
/// Whatever [`Stack::with_ambient_index`] reports for these materials.
pub fn three_layer_coating(metal: Material, substrate: Material) -> Result<Stack> {
    Stack::with_ambient_index(
        1.0,
        vec![
            Layer::new(dielectric_a()?, DIELECTRIC_THICKNESS_NM),
            Layer::new(metal, METAL_THICKNESS_NM),
            Layer::new(dielectric_a()?, DIELECTRIC_THICKNESS_NM),
        ],
        substrate,
    )
}

/// The Cylinder's coating of Table 1 on any substrate: air | B | A | B | A | `substrate`, every
/// layer 1000 nm, smooth.
///
/// # Errors
/// Whatever [`Stack::with_ambient_index`] reports for the substrate.
pub fn four_layer_coating(substrate: Material) -> Result<Stack> {
    let layers = [
        dielectric_b()?,
        dielectric_a()?,
        dielectric_b()?,
        dielectric_a()?,
    ]
    .into_iter()
    .map(|m| Layer::new(m, DIELECTRIC_THICKNESS_NM))
    .collect();
    Stack::with_ambient_index(1.0, layers, substrate)
}

/// Table 1, Teapot, with the library's silver and aluminium (`Ag`, `Al`): air | A, 1000 nm |
/// Ag, 5 nm | A, 1000 nm | Al. Smooth, as in Fig. 9(a).
///
/// # Errors
/// None in practice; the `Result` is that of the library lookup and [`Stack::with_ambient_index`].
/// Sampling it outside the datasets' ranges fails at [`Stack::sample`] as for any table.
pub fn teapot() -> Result<Stack> {
    three_layer_coating(from_name("Ag")?, from_name("Al")?)
}

/// Table 1, Cylinder, with the library's silicon (`Si`): air | B | A | B | A | Si, every layer
/// 1000 nm. Smooth, as in Fig. 9(a).
///
/// # Errors
/// As [`teapot`].
pub fn cylinder() -> Result<Stack> {
    four_layer_coating(from_name("Si")?)
}

/// Table 1, Sphere, with the library's gold and copper (`Au`, `Cu`): air | A, 1000 nm | Au,
/// 5 nm | A, 1000 nm | Cu. Smooth, as in Fig. 9(a).
///
/// # Errors
/// As [`teapot`].
pub fn sphere() -> Result<Stack> {
    three_layer_coating(from_name("Au")?, from_name("Cu")?)
}

/// One object of Table 1: its name and its film system.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedStack {
    /// `teapot`, `cylinder` or `sphere`.
    pub name: &'static str,
    /// The stack.
    pub stack: Stack,
}

/// The three objects of Table 1 in the table's order, named `teapot`, `cylinder`, `sphere`:
/// [`teapot`], [`cylinder`] and [`sphere`].
///
/// # Errors
/// As [`teapot`].
pub fn table1() -> Result<[NamedStack; 3]> {
    let named = |name, stack| NamedStack { name, stack };
    Ok([
        named("teapot", teapot()?),
        named("cylinder", cylinder()?),
        named("sphere", sphere()?),
    ])
}

/// Table 1, Teapot, with rounded constant indices for the metals: air | A, 1000 nm |
/// 0.05 + 3.3i, 5 nm | A, 1000 nm | 1.0 + 6.9i (the values of the crate's first issue, also in
/// `examples/stacks/teapot-constant.json`, the crate docs and most benches). A stand-in: see the
/// [module docs](self) for the library's values.
///
/// # Errors
/// None in practice (every value is valid); the `Result` is that of [`Stack::with_ambient_index`].
pub fn teapot_constant() -> Result<Stack> {
    three_layer_coating(
        Material::constant(0.05, 3.3)?,
        Material::constant(1.0, 6.9)?,
    )
}

/// Table 1, Teapot, with three-digit constant indices for Ag and Al meant as values near 550 nm:
/// air | A, 1000 nm | 0.055 + 3.32i, 5 nm | A, 1000 nm | 0.96 + 6.69i (the stack of the table
/// tests and benches). A stand-in like [`teapot_constant`]: see the [module docs](self) for the
/// library's values.
///
/// # Errors
/// As [`teapot_constant`].
pub fn teapot_constant_550nm() -> Result<Stack> {
    three_layer_coating(
        Material::constant(0.055, 3.32)?,
        Material::constant(0.96, 6.69)?,
    )
}

/// Table 1, Cylinder, with a constant index for Si within 0.01 of the library's Si_Green2008 at
/// 550 nm: air | B | A | B | A | 4.08 + 0.03i, every layer 1000 nm.
///
/// # Errors
/// As [`teapot_constant`].
pub fn cylinder_constant_550nm() -> Result<Stack> {
    four_layer_coating(Material::constant(4.08, 0.03)?)
}

/// The roughness of Fig. 9(b): σ₀ = 50 nm, τ = 300 nm, no uniform diffuse term.
///
/// # Errors
/// None in practice; the `Result` is that of [`Roughness::new`].
pub fn fig9b_roughness() -> Result<Roughness> {
    Roughness::new(FIG9B_RMS_HEIGHT_NM, CORRELATION_LENGTH_NM)
}

/// `stack` with the rough substrate of Fig. 9(b) ([`fig9b_roughness`]).
///
/// # Errors
/// As [`Stack::with_roughness`] (e.g. an absorbing medium right above the substrate).
pub fn roughened(stack: Stack) -> Result<Stack> {
    stack.with_roughness(fig9b_roughness()?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Complex64;

    /// (material name, thickness) of each layer, and the substrate's name.
    fn outline(stack: &Stack) -> (Vec<(String, f64)>, String) {
        let layers = stack
            .layers()
            .iter()
            .map(|l| (l.material.name().to_string(), l.thickness_nm))
            .collect();
        (layers, stack.substrate().name().to_string())
    }

    fn owned(rows: &[(&str, f64)]) -> Vec<(String, f64)> {
        rows.iter().map(|&(n, d)| (n.to_string(), d)).collect()
    }

    /// Table 1 as printed in the paper, transcribed by hand (names are the crate's: dielectrics
    /// by index, metals by their default dataset).
    #[test]
    fn measured_stacks_follow_table_1() {
        let [t, c, s] = table1().unwrap();
        assert_eq!([t.name, c.name, s.name], ["teapot", "cylinder", "sphere"]);
        let (teapot, cylinder, sphere) = (t.stack, c.stack, s.stack);
        let a = ("n=1.4", 1000.0);
        let b = ("n=2", 1000.0);
        assert_eq!(
            outline(&teapot),
            (
                owned(&[a, ("Ag_McPeak2015", 5.0), a]),
                "Al_McPeak2015".into()
            )
        );
        assert_eq!(
            outline(&cylinder),
            (owned(&[b, a, b, a]), "Si_Green2008".into())
        );
        assert_eq!(
            outline(&sphere),
            (
                owned(&[a, ("Au_McPeak2015", 5.0), a]),
                "Cu_McPeak2015".into()
            )
        );
        for stack in [&teapot, &cylinder, &sphere] {
            assert_eq!(
                stack.ambient().index_at(550.0).unwrap(),
                Complex64::new(1.0, 0.0)
            );
            assert!(stack.roughness().is_none());
        }
    }

    #[test]
    fn dielectrics_have_the_papers_indices_at_every_wavelength() {
        for w in [360.0, 550.0, 830.0] {
            assert_eq!(
                dielectric_a().unwrap().index_at(w).unwrap(),
                Complex64::new(1.4, 0.0)
            );
            assert_eq!(
                dielectric_b().unwrap().index_at(w).unwrap(),
                Complex64::new(2.0, 0.0)
            );
        }
    }

    /// The constant variants carry exactly the numbers the tests and benches were written with.
    #[test]
    fn constant_stacks_have_the_stated_indices() {
        let index = |stack: &Stack| -> (Vec<Complex64>, Complex64) {
            (
                stack
                    .layers()
                    .iter()
                    .map(|l| l.material.index_at(550.0).unwrap())
                    .collect(),
                stack.substrate().index_at(550.0).unwrap(),
            )
        };
        let c = Complex64::new;
        let a = c(1.4, 0.0);
        let b = c(2.0, 0.0);
        assert_eq!(
            index(&teapot_constant().unwrap()),
            (vec![a, c(0.05, 3.3), a], c(1.0, 6.9))
        );
        assert_eq!(
            index(&teapot_constant_550nm().unwrap()),
            (vec![a, c(0.055, 3.32), a], c(0.96, 6.69))
        );
        assert_eq!(
            index(&cylinder_constant_550nm().unwrap()),
            (vec![b, a, b, a], c(4.08, 0.03))
        );
        for stack in [
            teapot_constant().unwrap(),
            teapot_constant_550nm().unwrap(),
            cylinder_constant_550nm().unwrap(),
        ] {
            assert!(stack.layers().iter().all(|l| l.material.is_constant()));
            assert!(stack.substrate().is_constant());
            let thicknesses: Vec<f64> = stack.layers().iter().map(|l| l.thickness_nm).collect();
            let expected: &[f64] = if stack.layers().len() == 3 {
                &[1000.0, 5.0, 1000.0]
            } else {
                &[1000.0; 4]
            };
            assert_eq!(thicknesses, expected);
        }
    }

    /// The constant silicon is within 0.01 of the library's Si_Green2008 at 550 nm (n and k).
    #[test]
    fn constant_silicon_matches_the_library_at_550_nm() {
        let constant = cylinder_constant_550nm()
            .unwrap()
            .substrate()
            .index_at(550.0)
            .unwrap();
        let measured = cylinder().unwrap().substrate().index_at(550.0).unwrap();
        assert!(
            (constant.re - measured.re).abs() <= 0.01 && (constant.im - measured.im).abs() <= 0.01,
            "constant {constant} vs library {measured} at 550 nm"
        );
    }

    /// Every stack evaluates to a physical R, T at the edges of the visible and at grazing
    /// incidence, smooth and (where the medium above the substrate is transparent) rough.
    #[test]
    fn every_stack_validates_and_evaluates() {
        let mut all: Vec<Stack> = table1().unwrap().into_iter().map(|t| t.stack).collect();
        all.extend([
            teapot_constant().unwrap(),
            teapot_constant_550nm().unwrap(),
            cylinder_constant_550nm().unwrap(),
        ]);
        for stack in all {
            let plan = stack.plan(&[380.0, 550.0, 780.0]).unwrap();
            for sample in plan.samples() {
                for cos in [1.0, 0.5, 0.0] {
                    let r = sample.evaluate(cos);
                    let (rr, t) = (r.r(), r.t_into_substrate());
                    assert!(
                        (0.0..=1.0).contains(&rr) && (0.0..=1.0).contains(&t),
                        "{r:?}"
                    );
                    assert!(rr + t <= 1.0 + 1e-12, "{r:?}");
                }
            }
            let rough = roughened(stack).unwrap();
            let sigma = rough.roughness().unwrap();
            assert_eq!(
                (sigma.rms_height_nm, sigma.correlation_length_nm),
                (50.0, 300.0)
            );
            assert_eq!(sigma.uniform_diffuse_albedo, 0.0);
        }
    }

    #[test]
    fn figure_8_roughness_columns() {
        assert_eq!(FIG8_RMS_HEIGHTS_NM, [0.0, 25.0, 50.0]);
        assert_eq!(FIG8_RMS_HEIGHTS_NM[2], FIG9B_RMS_HEIGHT_NM);
        for sigma in FIG8_RMS_HEIGHTS_NM {
            assert!(Roughness::new(sigma, CORRELATION_LENGTH_NM).is_ok());
        }
    }

    /// The measured stacks equal the stack files of `examples/stacks/` that describe the same
    /// objects (written independently, from the paper's table).
    #[cfg(feature = "serde")]
    #[test]
    fn measured_stacks_equal_the_example_stack_files() {
        let load = |file: &str| {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("examples/stacks")
                .join(file);
            crate::json::load_stack(&path).unwrap_or_else(|e| panic!("{file}: {e}"))
        };
        let named = |s: &str| from_name(s).unwrap();
        assert_eq!(teapot().unwrap(), load("teapot.json"));
        assert_eq!(cylinder().unwrap(), load("cylinder.json"));
        assert_eq!(sphere().unwrap(), load("sphere.json"));
        assert_eq!(teapot_constant().unwrap(), load("teapot-constant.json"));
        for (file, metal, substrate) in [
            ("fig8-si-ag.json", "Ag", "Si"),
            ("fig8-al-ag.json", "Ag", "Al"),
            ("fig8-al-au.json", "Au", "Al"),
        ] {
            let built = three_layer_coating(named(metal), named(substrate)).unwrap();
            assert_eq!(built, load(file), "{file}");
        }
    }
}
