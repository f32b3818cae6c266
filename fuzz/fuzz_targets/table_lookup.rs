//! Table lookups with arbitrary queries (NaN, ±∞, huge, subnormal, out of range, exactly at and
//! one ulp beside the nodes) through every instruction-set copy this CPU has, each result bit for
//! bit against the single lookup (hero sets of 1–16 wavelengths too), each within its cell's node
//! range. In a fuzz build the gather and hero-set kernels also assert that every computed offset
//! lies inside the table (`cfg(fuzzing)` in `src/table/gather.rs`).
#![no_main]

use arbitrary::{Result, Unstructured};
use libfuzzer_sys::fuzz_target;
use multifilm::table::Axis;
use multifilm_fuzz::{cosine, num, tables};

/// A coordinate on `axis`: a node, a node's neighbour by one ulp, or an arbitrary number.
fn on_axis(
    u: &mut Unstructured<'_>,
    axis: &Axis,
    arbitrary: impl Fn(&mut Unstructured<'_>) -> Result<f64>,
) -> Result<f64> {
    let nodes = axis.nodes();
    let node = nodes[u.choose_index(nodes.len())?];
    Ok(match u.int_in_range(0u8..=5)? {
        0 => node,
        1 => node.next_up(),
        2 => node.next_down(),
        _ => arbitrary(u)?,
    })
}

fn run(data: &[u8]) -> Result<()> {
    let mut u = Unstructured::new(data);
    let t = tables::tables();
    let which = u.int_in_range(0u8..=6)?;
    let n = u.int_in_range(0usize..=24)?;
    let (angle, wavelength) = match which {
        0 => (t.uniform32.angle_axis(), t.uniform32.wavelength_axis()),
        1 => (t.uniform64.angle_axis(), t.uniform64.wavelength_axis()),
        2 => (t.dyadic32.angle_axis(), t.dyadic32.wavelength_axis()),
        3 => (t.dyadic64.angle_axis(), t.dyadic64.wavelength_axis()),
        4 => (t.theta32.angle_axis(), t.theta32.wavelength_axis()),
        5 => (t.colour.axis(), t.colour.axis()),
        _ => (t.band.axis(), t.band.axis()),
    };
    let mut cos = Vec::with_capacity(n);
    let mut wl = Vec::with_capacity(n);
    for _ in 0..n {
        if which == 4 {
            cos.push(cosine(&mut u)?);
        } else {
            cos.push(on_axis(&mut u, angle, cosine)?);
        }
        wl.push(on_axis(&mut u, wavelength, |u| num(u, 300.0, 800.0))?);
    }
    match which {
        0 => tables::spectral(&t.uniform32, &cos, &wl),
        1 => tables::spectral(&t.uniform64, &cos, &wl),
        2 => tables::spectral(&t.dyadic32, &cos, &wl),
        3 => tables::spectral(&t.dyadic64, &cos, &wl),
        4 => tables::spectral(&t.theta32, &cos, &wl),
        5 => tables::colour(&t.colour, &cos),
        _ => tables::band(&t.band, &cos),
    }
    Ok(())
}

fuzz_target!(|data: &[u8]| {
    let _ = run(data);
});
