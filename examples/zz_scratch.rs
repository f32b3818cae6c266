use multifilm::{Complex64, Material, Stack};
fn main() {
    let s = Stack::with_ambient_index(
        0.9999999999999999,
        vec![],
        Material::constant(0.5, 5e-324).unwrap(),
    )
    .unwrap();
    println!(
        "{:?}",
        s.sample(550.0).unwrap().evaluate(0.8660254037844386)
    );
    for k in [5e-324, 1e-310, 1e-300, 1e-200, 1e-100, 1e-20] {
        let f = multifilm::fresnel::interface(
            0.9999999999999999,
            Complex64::new(0.5, k),
            0.8660254037844386,
        );
        println!("k {k:e}: {:?}", f.r.s);
    }
    for c in [0.8660254037844386f64, 0.8660254037844387, 0.866025403784438] {
        let f = multifilm::fresnel::interface(0.9999999999999999, Complex64::new(0.5, 5e-324), c);
        println!("cos {c}: {:?}", f.r.s);
    }
}
