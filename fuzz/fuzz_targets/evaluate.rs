//! Constructors and evaluation from arbitrary f64s (indices, thicknesses, cos θ, λ, layer counts):
//! either a clear `Error` or results that hold the invariants (finite, 0 ≤ R, T ≤ 1, R + T ≤ 1,
//! R + T = 1 when lossless, s = p at normal incidence, kernel = scalar within its bound).
#![no_main]

use arbitrary::{Result, Unstructured};
use libfuzzer_sys::fuzz_target;
use multifilm_fuzz::chance;
use multifilm_fuzz::invariants::{self, Case};
use multifilm_fuzz::{cosine, finite, num};

fn index(u: &mut Unstructured<'_>) -> Result<(f64, f64)> {
    let n = num(u, 0.05, 4.0)?;
    let k = match u.int_in_range(0u8..=3)? {
        0 | 1 => 0.0,
        2 => num(u, 0.0, 8.0)?,
        _ => num(u, 0.0, 1e-6)?,
    };
    Ok((n, k))
}

fn run(data: &[u8]) -> Result<()> {
    let mut u = Unstructured::new(data);
    let n0 = if !chance(&mut u, 1, 4)? {
        1.0
    } else {
        num(&mut u, 1.0, 2.0)?
    };
    let distinct = u.int_in_range(0usize..=5)?;
    let mut pattern = Vec::with_capacity(distinct);
    for _ in 0..distinct {
        let (n, k) = index(&mut u)?;
        let d = match u.int_in_range(0u8..=4)? {
            0 => 0.0,
            1 => num(&mut u, 0.0, 1e5)?,
            _ => num(&mut u, 0.0, 2000.0)?,
        };
        pattern.push((n, k, d));
    }
    // A layer count from the fuzzer: the pattern repeated (a periodic mirror).
    let repeats = match (pattern.is_empty(), chance(&mut u, 1, 8)?) {
        (true, _) => 0,
        (false, true) => u.int_in_range(2usize..=40)?,
        (false, false) => 1,
    };
    let layers: Vec<_> = pattern
        .iter()
        .copied()
        .cycle()
        .take(pattern.len() * repeats)
        .collect();
    let substrate = index(&mut u)?;
    let wavelength_nm = num(&mut u, 200.0, 2000.0)?;
    let case = Case {
        n0,
        layers,
        substrate,
        wavelength_nm,
    };
    let Some(stack) = case.stack() else {
        return Ok(());
    };
    let Ok(sample) = stack.sample(wavelength_nm) else {
        return Ok(());
    };
    let n = u.int_in_range(1usize..=9)?;
    let mut cos = vec![1.0];
    for _ in 1..n {
        cos.push(cosine(&mut u)?);
    }
    for &c in &cos {
        let r = sample.evaluate(c);
        invariants::response_of(&case, c, &r);
        if c == 1.0 {
            let allowance = 4.0 * case.contrast_allowance(f64::EPSILON);
            invariants::normal_incidence(&r, allowance, &format_args!("{case:?}"));
        }
        let a = sample.amplitudes(c);
        let finite_amplitudes = [a.gamma.s, a.gamma.p, a.tau.s, a.tau.p]
            .iter()
            .all(|z| z.re.is_finite() && z.im.is_finite());
        assert!(finite_amplitudes, "{case:?} cos {c:e}: amplitudes {a:?}");
        let rs = sample.reflectance(c);
        let d = (rs.s - r.reflectance.s)
            .abs()
            .max((rs.p - r.reflectance.p).abs());
        assert!(
            d <= invariants::KERNEL_F64,
            "{case:?} cos {c:e}: reflectance() {rs:?} vs evaluate() {:?}",
            r.reflectance
        );
    }
    invariants::kernel_f64(&case, &stack, &cos);
    invariants::kernel_f32(&case, &stack, &cos);
    // The reversed stack (seen from the substrate), when its ambient is transparent; the same
    // stack as `Stack::reversed` gives.
    if case.substrate.1 == 0.0 {
        let mut layers = case.layers.clone();
        layers.reverse();
        let back = Case {
            n0: case.substrate.0,
            layers,
            substrate: (case.n0, 0.0),
            wavelength_nm,
        };
        let c = finite(&mut u, 0.0, 1.0)?.max(1e-4);
        if let Ok(reversed) = stack.reversed()
            && let Ok(sample) = reversed.sample(wavelength_nm)
        {
            invariants::response_of(&back, c, &sample.evaluate(c));
        }
    }
    Ok(())
}

fuzz_target!(|data: &[u8]| {
    let _ = run(data);
});
