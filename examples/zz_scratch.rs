#[path = "../tests/data/he_torrance_reference.rs"]
mod reference;
use multifilm::rough::{DiffuseForm, RoughSample};
use multifilm::{Material, Roughness, Stack};
fn main() {
    for &(kind, x, p, want, spread) in reference::HE_TORRANCE_REFERENCE {
        let want: f64 = want.parse().unwrap();
        let sub = Material::constant(p[4], p[5]).unwrap();
        let stack = Stack::with_ambient_index(p[3], vec![], sub).unwrap().with_roughness(Roughness::new(p[0], p[1]).unwrap()).unwrap();
        let s = RoughSample::from_stack(&stack, p[2]).unwrap();
        let got = if kind == "deg" { s.kd_degrees(x[0], x[1], x[2], DiffuseForm::Reciprocal) } else { s.kd(x[0], x[1], x[2], DiffuseForm::Reciprocal) };
        let rel = (got / want - 1.0).abs();
        println!("{kind} {x:?} tau {}: rel {rel:.2e} spread {spread:.2e} ratio {:.0}", p[1], rel / spread.max(1e-16));
    }
}
