//! The invariants of issue 16, item 2, as panicking checks.

use multifilm::kernel::{Isa, Model};
use multifilm::{KernelOptions, Response32};
use multifilm::{Layer, Material, Polarized, Response, Stack};

/// Slack of the f64 energy bounds: 0 ≤ R, T ≤ 1 and R + T ≤ 1 to within this.
pub const F64_SLACK: f64 = 1e-12;
/// |R + T − 1| for a lossless stack (all k = 0).
pub const LOSSLESS: f64 = 1e-10;
/// The f64 kernel against the scalar path on well-conditioned inputs (tests/kernel.rs).
pub const KERNEL_F64: f64 = 1e-13;
/// The f32 kernel against the f64 scalar path on well-conditioned inputs: the measured worst case
/// is 6.9e-5 over the seeded random stacks (docs/performance.md), this is that with margin.
pub const KERNEL_F32: f64 = 2e-4;

/// Every output finite, 0 ≤ R, T ≤ 1, R + T ≤ 1 (per polarization, with [`F64_SLACK`]), and for a
/// lossless stack R + T = 1 to [`LOSSLESS`].
pub fn response(r: &Response, lossless: bool, what: &dyn std::fmt::Display) {
    if let Err(e) = energies(r, lossless, F64_SLACK, LOSSLESS) {
        panic!("{what}: {e}");
    }
}

/// [`response`] for a case whose inputs are known: where the plain slack is exceeded, the
/// slacks widen by 8 × ([`Case::spread`] at 4 ulps + [`Case::contrast_allowance`]) +
/// [`grazing_allowance`] (the change of the exact answer when the
/// inputs move by their rounding, which no f64 computation can beat: e.g. vanishing layers over
/// a substrate within an ulp of the ambient index near grazing, where q_B² = (n_B − n₀)(n_B + n₀)
/// + q₀² moves by a large factor per ulp of n_B).
pub fn response_of(case: &Case, cos_theta: f64, r: &Response) {
    let lossless = case.lossless();
    if energies(r, lossless, F64_SLACK, LOSSLESS).is_ok() {
        return;
    }
    let spread = 8.0 * case.spread(cos_theta, 4.0 * f64::EPSILON)
        + 4.0 * case.contrast_allowance(f64::EPSILON)
        + grazing_allowance(f64::EPSILON, cos_theta);
    if let Err(e) = energies(r, lossless, F64_SLACK + spread, LOSSLESS + spread) {
        panic!("{case:?} cos {cos_theta:e}: {e} (conditioning widened the slack by {spread:e})");
    }
}

fn energies(r: &Response, lossless: bool, slack: f64, lossless_slack: f64) -> Result<(), String> {
    for (name, rr, tt) in [
        ("s", r.reflectance.s, r.transmittance.s),
        ("p", r.reflectance.p, r.transmittance.p),
    ] {
        if !(rr.is_finite() && tt.is_finite()) {
            return Err(format!("{name}: R = {rr:e}, T = {tt:e} not finite"));
        }
        if !(-slack..=1.0 + slack).contains(&rr) || !(-slack..=1.0 + slack).contains(&tt) {
            return Err(format!("{name}: R = {rr:e}, T = {tt:e} outside [0, 1]"));
        }
        if rr + tt > 1.0 + slack {
            return Err(format!("{name}: R + T = {:e} > 1", rr + tt));
        }
        if lossless && (rr + tt - 1.0).abs() > lossless_slack {
            return Err(format!(
                "{name}: lossless but R + T − 1 = {:e} (R = {rr:e}, T = {tt:e})",
                rr + tt - 1.0
            ));
        }
    }
    Ok(())
}

/// s and p agree at normal incidence (relative 1e-12, absolute 1e-15, plus `allowance`).
pub fn normal_incidence(r: &Response, allowance: f64, what: &dyn std::fmt::Display) {
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 + allowance + 1e-12 * a.abs().max(b.abs());
    assert!(
        close(r.reflectance.s, r.reflectance.p) && close(r.transmittance.s, r.transmittance.p),
        "{what}: s ≠ p at normal incidence: R {:e} / {:e}, T {:e} / {:e}",
        r.reflectance.s,
        r.reflectance.p,
        r.transmittance.s,
        r.transmittance.p
    );
}

/// The largest |Δ| over R and T of both polarizations.
pub fn max_diff(a: &Response, b: &Response) -> f64 {
    [
        a.reflectance.s - b.reflectance.s,
        a.reflectance.p - b.reflectance.p,
        a.transmittance.s - b.transmittance.s,
        a.transmittance.p - b.transmittance.p,
    ]
    .iter()
    .fold(0.0f64, |m, d| m.max(d.abs()))
}

/// The inputs of one smooth evaluation, kept so that they can be perturbed.
#[derive(Debug, Clone)]
pub struct Case {
    /// Ambient index (real).
    pub n0: f64,
    /// Layers: (n, k, thickness in nm).
    pub layers: Vec<(f64, f64, f64)>,
    /// Substrate (n, k).
    pub substrate: (f64, f64),
    /// Vacuum wavelength in nm.
    pub wavelength_nm: f64,
}

impl Case {
    /// The stack, or `None` when any constructor refuses the inputs (an `Error`, which is fine).
    pub fn stack(&self) -> Option<Stack> {
        let layers = self
            .layers
            .iter()
            .map(|&(n, k, d)| Material::constant(n, k).ok().map(|m| Layer::new(m, d)))
            .collect::<Option<Vec<_>>>()?;
        let substrate = Material::constant(self.substrate.0, self.substrate.1).ok()?;
        Stack::with_ambient_index(self.n0, layers, substrate).ok()
    }

    /// The case of a sampled stack (its indices at that wavelength, as constant media).
    pub fn from_sample(sample: &multifilm::SampledStack) -> Case {
        let n = sample.layer_count();
        let layers = (1..=n)
            .map(|j| {
                let i = sample.index(j);
                (i.re, i.im, sample.thickness_nm(j))
            })
            .collect();
        let sub = sample.index(n + 1);
        Case {
            n0: sample.ambient_index(),
            layers,
            substrate: (sub.re, sub.im),
            wavelength_nm: sample.wavelength_nm(),
        }
    }

    /// Whether every medium is lossless.
    pub fn lossless(&self) -> bool {
        self.substrate.1 == 0.0 && self.layers.iter().all(|l| l.1 == 0.0)
    }

    /// The case with every index, thickness and the wavelength scaled by (1 + e·ε) for the sign
    /// pattern `pattern` (bit 0: indices, bit 1: thicknesses, bit 2: wavelength, bit 3: sign).
    fn perturbed(&self, pattern: u32, e: f64) -> Case {
        let sign = if pattern & 8 != 0 { -1.0 } else { 1.0 };
        let f = |bit: u32| 1.0 + if pattern & bit != 0 { sign * e } else { 0.0 };
        Case {
            n0: self.n0,
            layers: self
                .layers
                .iter()
                .map(|&(n, k, d)| (n * f(1), k * f(1), d * f(2)))
                .collect(),
            substrate: (self.substrate.0 * f(1), self.substrate.1 * f(1)),
            wavelength_nm: self.wavelength_nm * f(4),
        }
    }

    /// The error growth of the recurrence itself, which input perturbations do not show:
    /// ε × (number of boundaries) × (the largest index ratio max(|ñ_hi/ñ_lo|, |ñ_lo/ñ_hi|) of a
    /// boundary). Crossing a boundary of contrast ρ can amplify the rounding of what lies below
    /// it by ~ρ, even when the layers are vanishingly thin and the exact answer does not depend on
    /// them: 17 layers of 3935 + i, 3.8e-236 nm thick, over n = 0.28 lose 5e-13 of R (reported;
    /// tests/robustness.rs `vanishing_high_contrast_layers_keep_the_digits`). It is 1.6e-14 for
    /// ten boundaries of contrast 7 (a metal in air), below the plain bounds.
    pub fn contrast_allowance(&self, epsilon: f64) -> f64 {
        let mut media: Vec<(f64, f64)> = vec![(self.n0, 0.0)];
        media.extend(self.layers.iter().map(|l| (l.0, l.1)));
        media.push(self.substrate);
        let abs = |(n, k): (f64, f64)| n.hypot(k);
        let worst = media
            .windows(2)
            .map(|w| (abs(w[0]) / abs(w[1])).max(abs(w[1]) / abs(w[0])))
            .fold(1.0f64, f64::max);
        epsilon * (media.len() - 1) as f64 * worst
    }

    /// The case with every input rounded to f32 (what the f32 kernel sees).
    pub fn rounded_f32(&self) -> Case {
        let r = |x: f64| f64::from(x as f32);
        Case {
            n0: r(self.n0),
            layers: self
                .layers
                .iter()
                .map(|&(n, k, d)| (r(n), r(k), r(d)))
                .collect(),
            substrate: (r(self.substrate.0), r(self.substrate.1)),
            wavelength_nm: r(self.wavelength_nm),
        }
    }

    /// The change of the scalar result when the inputs are rounded to f32: part of the
    /// conditioning the f32 kernel cannot beat (an index 1 + 2⁻⁵² is 1 in f32, a matched medium).
    pub fn f32_rounding_change(&self, cos_theta: f64) -> f64 {
        let eval = |c: &Case| {
            c.stack()
                .and_then(|s| s.sample(c.wavelength_nm).ok())
                .map(|s| s.evaluate(cos_theta))
        };
        match (eval(self), eval(&self.rounded_f32())) {
            (Some(a), Some(b)) => max_diff(&a, &b),
            _ => f64::INFINITY,
        }
    }

    /// How much the exact answer can move when the inputs move by a relative `e`: the largest
    /// change of the scalar result over perturbations of the indices, thicknesses, wavelength
    /// (each alone and all together, both signs) and of cos θ₀ by ±e. This is the conditioning
    /// that a kernel with rounding errors of relative size ~e in its intermediate values (the
    /// phases, q) cannot beat, so it widens the kernel's bound on ill-conditioned inputs.
    pub fn spread(&self, cos_theta: f64, e: f64) -> f64 {
        let base = match self.stack().and_then(|s| s.sample(self.wavelength_nm).ok()) {
            Some(s) => s.evaluate(cos_theta),
            None => return f64::INFINITY,
        };
        let mut worst = 0.0f64;
        for pattern in [1, 2, 4, 7, 9, 10, 12, 15] {
            let p = self.perturbed(pattern, e);
            match p.stack().and_then(|s| s.sample(p.wavelength_nm).ok()) {
                Some(s) => worst = worst.max(max_diff(&s.evaluate(cos_theta), &base)),
                None => return f64::INFINITY,
            }
        }
        if let Some(s) = self.stack().and_then(|s| s.sample(self.wavelength_nm).ok()) {
            for c in [cos_theta * (1.0 + e), cos_theta * (1.0 - e)] {
                worst = worst.max(max_diff(&s.evaluate(c.min(1.0)), &base));
            }
        }
        worst
    }
}

/// KNOWN ISSUE (reported; tests/robustness.rs
/// `near_grazing_p_reflectance_on_a_high_index_substrate_keeps_its_digits`, ignored until fixed):
/// near grazing incidence both the scalar path and the kernel lose digits the inputs do not
/// explain (r ≈ −1 + O(q₀); 2.8e-13 and 6.4e-13 against mpmath at cos θ₀ = 2.6e-6, where input
/// rounding explains 3e-17), so the kernel-to-scalar bound grows by 4ε/cos θ₀ (3.5e-10 there),
/// ε of the kernel's precision.
pub fn grazing_allowance(epsilon: f64, cos_theta: f64) -> f64 {
    4.0 * epsilon / cos_theta.max(f64::EPSILON)
}

/// The f64 kernel (every instruction set the CPU has, both models) against the scalar path:
/// within [`KERNEL_F64`], widened to 8 × [`Case::spread`] at 4 ulps where the inputs are
/// ill-conditioned (computed only when the plain bound is exceeded).
pub fn kernel_f64(case: &Case, stack: &Stack, cos: &[f64]) {
    let Ok(plan) = stack.plan(&[case.wavelength_nm]) else {
        panic!("{case:?}: plan fails where sample succeeded");
    };
    let sample = &plan.samples()[0];
    let want: Vec<Response> = cos.iter().map(|&c| sample.evaluate(c)).collect();
    let mut got = vec![Response::default(); cos.len()];
    let mut refl = vec![Polarized::<f64>::default(); cos.len()];
    let models = [Model::Minimal, Model::Complete];
    for isa in Isa::available() {
        for model in models {
            let options = KernelOptions { isa, model };
            plan.evaluate_with(cos, &mut got, &options).unwrap();
            plan.reflectance_with(cos, &mut refl, &options).unwrap();
            for (i, (g, w)) in got.iter().zip(&want).enumerate() {
                let dr = (refl[i].s - w.reflectance.s)
                    .abs()
                    .max((refl[i].p - w.reflectance.p).abs());
                let d = max_diff(g, w).max(dr);
                if d <= KERNEL_F64 {
                    continue;
                }
                let bound = KERNEL_F64
                    + 8.0 * case.spread(cos[i], 4.0 * f64::EPSILON)
                    + 4.0 * case.contrast_allowance(f64::EPSILON)
                    + grazing_allowance(f64::EPSILON, cos[i]);
                assert!(
                    d <= bound,
                    "{case:?} cos {:e}: {isa:?} {model:?} differs from the scalar path by {d:e} \
                     (bound {bound:e}); kernel {g:?} / R-only {:?}, scalar {w:?}",
                    cos[i],
                    refl[i]
                );
            }
        }
    }
}

/// The f32 kernel: finite, within [0, 1] to its bound, and within [`KERNEL_F32`] of the f64
/// scalar path at the same (f32) angle, widened to 8 × the larger of [`Case::spread`] at 4 f32
/// ulps and [`Case::f32_rounding_change`], and by [`grazing_allowance`] in f32's ε.
pub fn kernel_f32(case: &Case, stack: &Stack, cos: &[f64]) {
    let Ok(plan) = stack.plan(&[case.wavelength_nm]) else {
        panic!("{case:?}: plan fails where sample succeeded");
    };
    let sample = &plan.samples()[0];
    let cos32: Vec<f32> = cos.iter().map(|&c| c as f32).collect();
    let mut got = vec![Response32::default(); cos.len()];
    for isa in Isa::available() {
        let options = KernelOptions {
            isa,
            model: Model::Minimal,
        };
        plan.evaluate_f32_with(&cos32, &mut got, &options).unwrap();
        for (g, &c) in got.iter().zip(&cos32) {
            let w = sample.evaluate(f64::from(c));
            let g64 = Response {
                reflectance: g.reflectance.map(f64::from),
                transmittance: g.transmittance.map(f64::from),
                substrate_absorbs: g.substrate_absorbs,
            };
            let d = max_diff(&g64, &w);
            let finite = [
                g.reflectance.s,
                g.reflectance.p,
                g.transmittance.s,
                g.transmittance.p,
            ]
            .iter()
            .all(|x| x.is_finite() && *x >= 0.0);
            assert!(finite, "{case:?} cos {c:e}: {isa:?} f32 result {g:?}");
            if d <= KERNEL_F32 {
                continue;
            }
            let c64 = f64::from(c);
            let spread = case.spread(c64, 4.0 * f64::from(f32::EPSILON));
            let bound = KERNEL_F32
                + 8.0 * spread.max(case.f32_rounding_change(c64))
                + 4.0 * case.contrast_allowance(f64::from(f32::EPSILON))
                + grazing_allowance(f64::from(f32::EPSILON), c64);
            assert!(
                d <= bound,
                "{case:?} cos {c:e}: {isa:?} f32 kernel differs from the f64 scalar path by {d:e} \
                 (bound {bound:e}); kernel {g:?}, scalar {w:?}"
            );
        }
    }
}

/// A value of a rough model: finite and ≥ 0 (k_d in 1/sr), and ≤ 1 + slack for k_r.
pub fn rough_value(x: f64, upper: f64, what: &dyn std::fmt::Display) {
    assert!(
        x.is_finite() && x >= 0.0 && x <= upper,
        "{what}: {x:e} is not finite in [0, {upper:e}]"
    );
}

/// Checks a stack that some loader accepted: at a few wavelengths where it samples, the smooth
/// response at a few angles (as [`response_of`], from the sampled indices), and k_r, k_d when it
/// is rough. Messages show the sampled case, not the stack (whose tables can be long).
pub fn loaded_stack(stack: &Stack) {
    for wavelength in [380.0, 550.0, 780.0] {
        let Ok(sample) = stack.sample(wavelength) else {
            continue;
        };
        let case = Case::from_sample(&sample);
        for c in [1.0, 0.7, 1e-3, 0.0] {
            let r = sample.evaluate(c);
            response_of(&case, c, &r);
            if c == 1.0 {
                let allowance = 4.0 * case.contrast_allowance(f64::EPSILON);
                normal_incidence(&r, allowance, &format_args!("{case:?}"));
            }
        }
        if stack.roughness().is_some() {
            let Ok(rough) = multifilm::rough::RoughSample::from_stack(stack, wavelength) else {
                continue;
            };
            for (cl, ci, phi) in [(1.0, 1.0, -1.0), (0.8, 0.6, -0.5), (0.1, 0.9, 1.0)] {
                let what = format_args!(
                    "{case:?} rough {:?}: ({cl}, {ci}, {phi})",
                    stack.roughness()
                );
                rough_value(rough.kr(ci), 1.0 + F64_SLACK, &what);
                let kd = rough.kd(cl, ci, phi, multifilm::rough::DiffuseForm::default());
                rough_value(kd, f64::MAX, &what);
            }
        }
    }
}
