//! Property tests (proptest) of the recurrence and the Fresnel coefficients.
//!
//! The generators lean toward the hard cases: grazing incidence (cos θ₀ = 0 exactly and
//! 1e-12…1e-1), near-normal incidence, k → 0 (1e-12…1e-3), strong metals (k up to 10), thick
//! opaque layers (up to 100 µm), zero-thickness layers, layers index-matched to a neighbour or
//! to the ambient medium (including the singular case ñ_j = n₀ sin θ₀ at grazing), and dense
//! ambient media (total internal reflection). Tolerances are stated per property.

use multifilm::{Amplitudes, Complex64, Layer, Material, Response, SampledStack, Stack, fresnel};
use proptest::prelude::*;

type C = Complex64;

/// cos θ₀, biased to grazing and normal incidence.
fn cos_theta() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => 0.0..=1.0f64,
        1 => Just(0.0),
        1 => Just(1.0),
        2 => (-12.0..-1.0f64).prop_map(|e| 10f64.powf(e)),
        1 => (-12.0..-1.0f64).prop_map(|e| 1.0 - 10f64.powf(e)),
    ]
}

/// cos θ₀ > 0 (the flux identities divide by q₀ = n₀ cos θ₀).
fn cos_theta_positive() -> impl Strategy<Value = f64> {
    cos_theta().prop_map(|c| if c == 0.0 { 1e-9 } else { c })
}

/// An extinction coefficient: often 0, sometimes vanishingly small, sometimes metallic.
fn extinction() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => Just(0.0),
        1 => (-12.0..-3.0f64).prop_map(|e| 10f64.powf(e)),
        2 => 0.01..1.0f64,
        2 => 1.0..10.0f64,
    ]
}

/// n of a dielectric-like medium (n ≥ 1).
fn real_part() -> impl Strategy<Value = f64> {
    prop_oneof![3 => 1.0..2.6f64, 1 => 2.6..4.5f64]
}

/// An index: a dielectric (n ≥ 1, any k of [`extinction`]) or a metal (n in [0.05, 1), k in
/// [1, 10]); `lossless` gives real dielectrics only. Epsilon-near-zero media (|ñ| ≪ 1) are left
/// out here: they are tested with their own, measured tolerance in tests/stability.rs.
fn index(lossless: bool) -> BoxedStrategy<C> {
    if lossless {
        real_part().prop_map(|n| C::new(n, 0.0)).boxed()
    } else {
        prop_oneof![
            4 => (real_part(), extinction()).prop_map(|(n, k)| C::new(n, k)),
            1 => (0.05..1.0f64, 1.0..10.0f64).prop_map(|(n, k)| C::new(n, k)),
        ]
        .boxed()
    }
}

fn thickness_nm() -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => Just(0.0),
        1 => 0.01..10.0f64,
        4 => 10.0..1000.0f64,
        1 => 1000.0..100_000.0f64,
    ]
}

/// How a generated layer gets its index.
#[derive(Debug, Clone, Copy)]
enum Kind {
    Free(C),
    /// The ambient medium's index (at grazing incidence this layer is singular: q = 0).
    Ambient,
    /// The index of the layer above (or the ambient medium for layer 1).
    Above,
}

/// A stack of constant media, as plain numbers.
#[derive(Debug, Clone)]
struct Spec {
    n0: f64,
    layers: Vec<(C, f64)>,
    substrate: C,
    wavelength_nm: f64,
}

impl Spec {
    fn stack(&self) -> Stack {
        let layers = self
            .layers
            .iter()
            .map(|&(n, d)| Layer::new(Material::from_index(n).unwrap(), d))
            .collect();
        Stack::with_ambient_index(
            self.n0,
            layers,
            Material::from_index(self.substrate).unwrap(),
        )
        .unwrap()
    }

    fn sampled(&self) -> SampledStack {
        self.stack().sample(self.wavelength_nm).unwrap()
    }
}

/// Stacks of 0–8 layers; `lossless` makes every layer and the substrate real.
fn spec(lossless: bool, dense_ambient: bool) -> impl Strategy<Value = Spec> {
    spec_with(lossless, dense_ambient, 0)
}

/// Stacks of `min_layers`–8 layers.
fn spec_with(
    lossless: bool,
    dense_ambient: bool,
    min_layers: usize,
) -> impl Strategy<Value = Spec> {
    let n0 = if dense_ambient {
        prop_oneof![1 => Just(1.0), 2 => 1.0..2.5f64].boxed()
    } else {
        prop_oneof![3 => Just(1.0), 1 => 1.0..1.6f64].boxed()
    };
    let kind = prop_oneof![
        6 => index(lossless).prop_map(Kind::Free),
        1 => Just(Kind::Ambient),
        1 => Just(Kind::Above),
    ];
    let substrate = prop_oneof![
        4 => index(lossless),
        1 => Just(C::new(1.5, 0.0)),
    ];
    (
        n0,
        proptest::collection::vec((kind, thickness_nm()), min_layers..=8),
        substrate,
        200.0..2000.0f64,
    )
        .prop_map(|(n0, kinds, substrate, wavelength_nm)| {
            let mut layers: Vec<(C, f64)> = Vec::with_capacity(kinds.len());
            for (kind, d) in kinds {
                let n = match kind {
                    Kind::Free(n) => n,
                    Kind::Ambient => C::new(n0, 0.0),
                    Kind::Above => layers.last().map_or(C::new(n0, 0.0), |l| l.0),
                };
                layers.push((n, d));
            }
            Spec {
                n0,
                layers,
                substrate,
                wavelength_nm,
            }
        })
}

fn finite(z: C) -> bool {
    z.re.is_finite() && z.im.is_finite()
}

fn amplitudes_finite(a: &Amplitudes) -> bool {
    [a.gamma.s, a.gamma.p, a.tau.s, a.tau.p]
        .into_iter()
        .all(finite)
}

/// max over s, p of |x − y| for γ and τ, τ measured relative to max(1, |τ|).
fn amplitude_distance(a: &Amplitudes, b: &Amplitudes) -> f64 {
    let rel = |x: C, y: C| (x - y).norm() / x.norm().max(y.norm()).max(1.0);
    [
        (a.gamma.s - b.gamma.s).norm(),
        (a.gamma.p - b.gamma.p).norm(),
        rel(a.tau.s, b.tau.s),
        rel(a.tau.p, b.tau.p),
    ]
    .into_iter()
    .fold(0.0, f64::max)
}

/// The tolerance of a comparison between two evaluations of physically identical stacks:
/// 1e-12 + 4·Σ_j δβ_j, where δβ_j bounds the rounding of layer j's phase thickness
/// β_j = k₀d_j·q_j. q_j² = ñ_j² − s² is known to δ(q²) ≈ 4ε(|ñ_j|² + n_ref²) (n_ref: the
/// densest transparent outer medium, from which s is derived), so
/// δβ_j = k₀d_j·min(δ(q²)/(2|q_j|), √δ(q²)). This term matters only for thick layers (a 100 µm
/// layer at 200 nm has β ≈ 3000·|q|, known to ~1e-12) and for thick layers near their singular
/// angle (q_j → 0, where δq_j ~ δ(q²)/|q_j|). Two different roundings of the same physics can
/// legitimately differ by that much.
fn rounding_tolerance(spec: &Spec, n_ref: f64, c: f64) -> f64 {
    let k0 = 2.0 * std::f64::consts::PI / spec.wavelength_nm;
    let q0 = spec.n0 * c.clamp(0.0, 1.0);
    let sum: f64 = spec
        .layers
        .iter()
        .map(|&(n, d)| {
            let q2 = (n * n - spec.n0 * spec.n0 + q0 * q0).norm();
            let dq2 = 4.0 * f64::EPSILON * (n.norm_sqr() + n_ref * n_ref);
            let dq = if q2 > 0.0 {
                (dq2 / (2.0 * q2.sqrt())).min(dq2.sqrt())
            } else {
                dq2.sqrt()
            };
            k0 * d * dq
        })
        .sum();
    1e-12 + 4.0 * sum
}

fn energy_distance(a: &Response, b: &Response) -> f64 {
    [
        (a.reflectance.s - b.reflectance.s).abs(),
        (a.reflectance.p - b.reflectance.p).abs(),
        (a.transmittance.s - b.transmittance.s).abs(),
        (a.transmittance.p - b.transmittance.p).abs(),
    ]
    .into_iter()
    .fold(0.0, f64::max)
}

proptest! {
    /// R, T, A finite and in [0, 1] per polarization and unpolarized, for any stack (metals,
    /// opaque layers, grazing incidence). The crate clamps R and T into [0, 1], so this also
    /// checks the unclamped |γ|² ≤ 1 + 1e-12 and R + T ≤ 1 + 1e-12 (A ≥ 0 before its clamp).
    #[test]
    fn energies_are_finite_and_in_unit_interval(spec in spec(false, true), c in cos_theta()) {
        let stack = spec.sampled();
        let r = stack.evaluate(c);
        let a = r.absorptance();
        for x in [r.reflectance.s, r.reflectance.p, r.transmittance.s, r.transmittance.p,
                  a.s, a.p, r.r(), r.t_into_substrate(), r.a(), r.kt()] {
            prop_assert!(x.is_finite() && (0.0..=1.0).contains(&x), "{x} in {r:?}");
        }
        prop_assert!(r.reflectance.s + r.transmittance.s <= 1.0 + 1e-12, "{r:?}");
        prop_assert!(r.reflectance.p + r.transmittance.p <= 1.0 + 1e-12, "{r:?}");
        let amp = stack.amplitudes(c);
        prop_assert!(amplitudes_finite(&amp), "{amp:?}");
        prop_assert!(amp.gamma.s.norm_sqr() <= 1.0 + 1e-12, "|γs|² = {}", amp.gamma.s.norm_sqr());
        prop_assert!(amp.gamma.p.norm_sqr() <= 1.0 + 1e-12, "|γp|² = {}", amp.gamma.p.norm_sqr());
    }

    /// Energy conservation R + T = 1 within 1e-12 per polarization when no layer absorbs, with
    /// dense ambient media (total internal reflection) and any substrate (lossless or not: T is
    /// the flux into it). cos θ₀ > 0; grazing exactly is covered in tests/stability.rs.
    #[test]
    fn lossless_layers_conserve_energy(spec in spec(true, true), k_sub in extinction(),
                                       c in cos_theta_positive()) {
        for substrate_k in [0.0, k_sub] {
            let mut spec = spec.clone();
            spec.substrate.im = substrate_k;
            let r = spec.sampled().evaluate(c);
            prop_assert!((r.reflectance.s + r.transmittance.s - 1.0).abs() <= 1e-12,
                "s: R + T - 1 = {:e} ({r:?})", r.reflectance.s + r.transmittance.s - 1.0);
            prop_assert!((r.reflectance.p + r.transmittance.p - 1.0).abs() <= 1e-12,
                "p: R + T - 1 = {:e} ({r:?})", r.reflectance.p + r.transmittance.p - 1.0);
        }
    }

    /// Eq. 22 of the paper, r² + (q_j/q_{j−1})·t² = 1, for s and p between two complex media at
    /// any real s = n₀ sin θ₀ (including s beyond either index: evanescent q). Written multiplied
    /// by q_{j−1} so it stays meaningful at small q: |r²q₁ + q₂t² − q₁| ≤ 1e-12·(|r|²|q₁| +
    /// |q₂||t|² + |q₁|). Also the branch of q: q² = ñ² − s² (within 1e-13·(|ñ|² + s²)), Im q ≥ 0,
    /// and Re q ≥ 0 where Im q = 0.
    #[test]
    fn eq22_identity_for_complex_media(n1 in index(false), n2 in index(false),
                                       s in prop_oneof![3 => 0.0..3.0f64, 1 => Just(0.0)]) {
        let q1 = fresnel::normal_wavenumber(n1, s);
        let q2 = fresnel::normal_wavenumber(n2, s);
        for (n, q) in [(n1, q1), (n2, q2)] {
            prop_assert!(q.im >= 0.0 && (q.im > 0.0 || q.re >= 0.0), "branch: q = {q}");
            let err = (q * q - (n * n - s * s)).norm();
            prop_assert!(err <= 1e-13 * (n.norm_sqr() + s * s), "q² error {err:e} for {n}, s = {s}");
        }
        let f = fresnel::coefficients(n1, q1, n2, q2);
        for (name, r, t) in [("s", f.r.s, f.t.s), ("p", f.r.p, f.t.p)] {
            let lhs = r * r * q1 + q2 * t * t;
            let scale = r.norm_sqr() * q1.norm() + q2.norm() * t.norm_sqr() + q1.norm();
            prop_assert!((lhs - q1).norm() <= 1e-12 * scale,
                "{name}: r²q1 + q2t² − q1 = {:e} (scale {scale:e}) for {n1} | {n2}, s = {s}",
                (lhs - q1).norm());
        }
    }

    /// Reciprocity of transmittance, T(forward) = T(backward), for a transparent ambient medium and
    /// substrate and any (also absorbing) layers: the backward incidence is from the substrate
    /// through `Stack::reversed()` at the same Snell invariant n₀ sin θ₀ = n_B sin θ_B (only where
    /// that angle exists, s < n_B). For lossless layers R(forward) = R(backward) too.
    /// Tolerance: 8ε·s²/q_min²·T on top of [`rounding_tolerance`], with cos θ ≥ 1e-3 on both
    /// sides. The backward angle is derived from s, and the crate derives s again from it, so q
    /// on the more grazing side carries a relative error ~ε·s²/q² (measured: 3.6e-12 on
    /// T_p = 0.0118 for air | 2.78 at cos θ₀ = 1e-3; at cos θ₀ = 1e-9 forward T = 1.5e-9 while
    /// backward sits at its critical angle and gives 0, so grazing cases are left out here).
    #[test]
    fn transmittance_is_reciprocal(spec in spec(false, true), n_sub in 1.0..3.0f64,
                                   u in prop_oneof![4 => 0.0..1.0f64, 1 => Just(0.0), 1 => 0.99..1.0f64]) {
        let mut spec = spec;
        spec.substrate = C::new(n_sub, 0.0);
        // s below both n₀ and n_B, so that both cos θ ≥ ~1.4e-3.
        let s = u * spec.n0.min(n_sub) * (1.0 - 1e-6);
        let cos_of = |n: f64| ((1.0 - s / n) * (1.0 + s / n)).sqrt();
        let (c, c_back) = (cos_of(spec.n0), cos_of(n_sub));
        let stack = spec.stack();
        let forward = stack.sample(spec.wavelength_nm).unwrap().evaluate(c);
        let backward = stack.reversed().unwrap().sample(spec.wavelength_nm).unwrap().evaluate(c_back);
        let q_min = (spec.n0 * c).min(n_sub * c_back);
        let base = rounding_tolerance(&spec, spec.n0.max(n_sub), c.min(c_back));
        let tol = |t: f64| base + 8.0 * f64::EPSILON * s * s / (q_min * q_min) * t;
        prop_assert!((forward.transmittance.s - backward.transmittance.s).abs() <= tol(forward.transmittance.s),
            "Ts {} vs {}", forward.transmittance.s, backward.transmittance.s);
        prop_assert!((forward.transmittance.p - backward.transmittance.p).abs() <= tol(forward.transmittance.p),
            "Tp {} vs {}", forward.transmittance.p, backward.transmittance.p);
        if spec.layers.iter().all(|l| l.0.im == 0.0) {
            prop_assert!((forward.reflectance.s - backward.reflectance.s).abs() <= tol(forward.transmittance.s));
            prop_assert!((forward.reflectance.p - backward.reflectance.p).abs() <= tol(forward.transmittance.p));
        }
    }

    /// A zero-thickness layer of any material, anywhere, changes nothing: γ within tol, τ within
    /// tol·max(1, |τ|), R and T within tol, tol = [`rounding_tolerance`] (1e-12 unless layers are
    /// tens of µm thick).
    #[test]
    fn zero_thickness_layer_changes_nothing(spec in spec(false, true), n in index(false),
                                            at in any::<prop::sample::Index>(), c in cos_theta()) {
        let mut with = spec.clone();
        let i = at.index(spec.layers.len() + 1);
        with.layers.insert(i, (n, 0.0));
        let (a, b) = (spec.sampled(), with.sampled());
        let tol = rounding_tolerance(&spec, spec.n0, c);
        let d_amp = amplitude_distance(&a.amplitudes(c), &b.amplitudes(c));
        prop_assert!(d_amp <= tol, "amplitudes differ by {d_amp:e} (tolerance {tol:e})");
        let d_energy = energy_distance(&a.evaluate(c), &b.evaluate(c));
        prop_assert!(d_energy <= tol, "energies differ by {d_energy:e} (tolerance {tol:e})");
    }

    /// A layer index-matched to a neighbour changes nothing, at any thickness:
    /// - under the ambient medium (index n₀): R and T within tol, and γ only gains the phase of
    ///   the extra path, γ' = γ·e^{2ik₀d q₀}, within tol + 4k₀d·n₀·ε/cos θ₀ (the rounding of the
    ///   added layer's phase; before the crate computed q from q₀ rather than from s, a 90 µm
    ///   layer at cos θ₀ = 0.004, λ = 200 nm, was 1.6e-10 rad off);
    /// - above the substrate (the substrate's index): γ within tol (the wave that enters the
    ///   slab never comes back), and for a transparent substrate also T within tol;
    /// tol = [`rounding_tolerance`] of the stack with the added layer.
    #[test]
    fn index_matched_layer_changes_nothing(spec in spec(false, true), d in thickness_nm(),
                                           c in cos_theta()) {
        let base = spec.sampled();
        let (a0, r0) = (base.amplitudes(c), base.evaluate(c));
        let mut tol = rounding_tolerance(&spec, spec.n0, c);
        // Under the ambient medium.
        let mut top = spec.clone();
        top.layers.insert(0, (C::new(spec.n0, 0.0), d));
        let top = top.sampled();
        let (a1, r1) = (top.amplitudes(c), top.evaluate(c));
        let d_energy = energy_distance(&r0, &r1);
        prop_assert!(d_energy <= tol, "ambient-matched layer: energies differ by {d_energy:e}");
        let q0 = spec.n0 * c.clamp(0.0, 1.0);
        let k0d = 2.0 * std::f64::consts::PI * d / spec.wavelength_nm;
        let phase = C::new(0.0, 2.0 * k0d * q0).exp();
        let tol_phase = tol + 4.0 * k0d * spec.n0 * f64::EPSILON / c.max(f64::MIN_POSITIVE);
        prop_assert!((a1.gamma.s - a0.gamma.s * phase).norm() <= tol_phase, "{} vs {}", a1.gamma.s, a0.gamma.s * phase);
        prop_assert!((a1.gamma.p - a0.gamma.p * phase).norm() <= tol_phase, "{} vs {}", a1.gamma.p, a0.gamma.p * phase);
        // Above the substrate.
        let mut bottom = spec.clone();
        bottom.layers.push((spec.substrate, d));
        tol = tol.max(rounding_tolerance(&bottom, spec.n0, c));
        let bottom = bottom.sampled();
        let (a2, r2) = (bottom.amplitudes(c), bottom.evaluate(c));
        prop_assert!((a2.gamma.s - a0.gamma.s).norm() <= tol, "{} vs {}", a2.gamma.s, a0.gamma.s);
        prop_assert!((a2.gamma.p - a0.gamma.p).norm() <= tol, "{} vs {}", a2.gamma.p, a0.gamma.p);
        if spec.substrate.im == 0.0 {
            let d_energy = energy_distance(&r0, &r2);
            prop_assert!(d_energy <= tol, "substrate-matched layer: energies differ by {d_energy:e}");
        }
    }

    /// A layer split in two layers of the same material (thicknesses f·d and (1−f)·d) changes
    /// nothing: γ within tol, τ within tol·max(1, |τ|), R and T within tol, where
    /// tol = [`rounding_tolerance`]: β = q·k₀d of a 70 µm layer is ~4000 rad, known to
    /// ~ε·4000 ≈ 1e-12, and the split rounds it differently (measured 3.7e-12 for two layers of
    /// 67 and 91 µm at 200 nm).
    #[test]
    fn split_layer_changes_nothing(spec in spec_with(false, true, 1), at in any::<prop::sample::Index>(),
                                   f in prop_oneof![3 => 0.0..1.0f64, 1 => Just(0.5), 1 => 1e-9..1e-3f64],
                                   c in cos_theta()) {
        let i = at.index(spec.layers.len());
        let (n, d) = spec.layers[i];
        let mut split = spec.clone();
        split.layers[i] = (n, f * d);
        split.layers.insert(i + 1, (n, d - f * d));
        let (a, b) = (spec.sampled(), split.sampled());
        let tol = rounding_tolerance(&spec, spec.n0, c);
        let d_amp = amplitude_distance(&a.amplitudes(c), &b.amplitudes(c));
        prop_assert!(d_amp <= tol, "amplitudes differ by {d_amp:e} (tolerance {tol:e})");
        let d_energy = energy_distance(&a.evaluate(c), &b.evaluate(c));
        prop_assert!(d_energy <= tol, "energies differ by {d_energy:e} (tolerance {tol:e})");
    }
}
