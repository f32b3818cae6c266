//! The checks of the BSDF target (`fuzz_targets/bsdf.rs`), written before the BSDFs landed so
//! that the contract was fixed before the code: f ≥ 0, pdf ≥ 0, both finite; a sampled direction
//! of unit length, on the side of the surface the sampler documents.

/// Which side of the surface (z = 0, normal +z) a sampled direction must lie on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hemisphere {
    /// z ≥ 0 (reflection).
    Above,
    /// z ≤ 0 (transmission).
    Below,
    /// Either (a sampler that picks reflection or transmission).
    Either,
}

/// Checks one BSDF evaluation: the value f (per polarization or unpolarized) and its pdf.
pub fn bsdf_value(f: f64, pdf: f64, what: &str) {
    assert!(
        f.is_finite() && f >= 0.0,
        "{what}: f = {f:e} must be finite and >= 0"
    );
    assert!(
        pdf.is_finite() && pdf >= 0.0,
        "{what}: pdf = {pdf:e} must be finite and >= 0"
    );
}

/// Checks a sampled direction: unit length to 1e-12 and on the documented side.
pub fn sampled_direction(d: [f64; 3], side: Hemisphere, what: &str) {
    let len2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    assert!(
        (len2 - 1.0).abs() <= 2e-12,
        "{what}: direction {d:?} has |d|² = {len2}"
    );
    let ok = match side {
        Hemisphere::Above => d[2] >= 0.0,
        Hemisphere::Below => d[2] <= 0.0,
        Hemisphere::Either => true,
    };
    assert!(ok, "{what}: direction {d:?} is not {side:?} the surface");
}
