//! The batch kernel: the recurrence of Eqs. 1–4 with Fresnel folded in, over a fixed number of
//! lanes (angles) for one sampled wavelength, structure-of-arrays, branch-free.
//!
//! Per boundary (medium "hi" above, "lo" below, admittance-like a = q_hi, b = q_lo for s and
//! a = ε_lo q_hi c, b = ε_hi q_lo c for p, with a real scale c that cancels) the paper's Eqs. 3–4
//! become, with r = (a − b)/(a + b) and t = 2a/(a + b) substituted,
//!
//! γ' = ((a − b) + G (a + b)) / D,   τ' = 2a T / D,   D = (a + b) + G (a − b),
//!
//! so one complex division per polarization is left; it is done as conj(D)/|D|² with a single
//! real reciprocal 1/(|D_s|² |D_p|²) shared by s, p, γ and τ. The Born & Wolf t_p carries a factor
//! ñ_hi/ñ_lo per boundary that telescopes to ñ₀/ñ_substrate; it is applied once, in T_p.
//! Then G = γ' e^{2iβ} and T = τ' e^{iβ} with e^{2iβ} = (e^{iβ})² (one exp and one sincos per layer).

// Lane loops index several lane arrays in lockstep by design (that is what vectorises).
#![allow(clippy::needless_range_loop)]

use super::lanes::{Cx, Real, exp_nonpositive, mad, max, select, sin_cos, sqrt_branch};
use crate::prelude::*;
use crate::recurrence::SampledStack;

/// One medium below the ambient, as the kernel sees it (all in the lane precision).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct MediumK<F> {
    /// ñ.
    pub n: Cx<F>,
    /// ε = ñ².
    pub eps: Cx<F>,
    /// |ε| (for the singular-layer test |q|² < 0.01 |ñ|², i.e. |ε − s²| < 0.01 |ε|).
    pub eps_abs: F,
    /// k₀ d = 2π d/λ (unused for the medium that acts as substrate).
    pub k0d: F,
    /// ε of this medium times c (multiplies q of the medium above) for the boundary at its top.
    pub pa: Cx<F>,
    /// ε of the medium above times c (multiplies q of this medium).
    pub pb: Cx<F>,
}

impl<F: PartialEq> PartialEq for Cx<F> {
    fn eq(&self, o: &Self) -> bool {
        self.re == o.re && self.im == o.im
    }
}

/// The results of one chunk of lanes.
pub(crate) struct Lanes<F, const L: usize> {
    pub rs: [F; L],
    pub rp: [F; L],
    pub ts: [F; L],
    pub tp: [F; L],
    /// Lanes that must be recomputed by the scalar path.
    pub bad: [bool; L],
}

/// Folded Fresnel + recurrence step at one boundary for both polarizations (see module docs).
#[inline(always)]
#[allow(clippy::type_complexity)]
fn boundary<F: Real, const FMA: bool>(
    want_t: bool,
    a_s: Cx<F>,
    b_s: Cx<F>,
    pa: Cx<F>,
    pb: Cx<F>,
    g: (Cx<F>, Cx<F>),
    t: (Cx<F>, Cx<F>),
) -> ((Cx<F>, Cx<F>), (Cx<F>, Cx<F>)) {
    let a_p = pa.mul::<FMA>(a_s);
    let b_p = pb.mul::<FMA>(b_s);
    let (sum_s, dif_s) = (a_s.add(b_s), a_s.sub(b_s));
    let (sum_p, dif_p) = (a_p.add(b_p), a_p.sub(b_p));
    let num_s = g.0.mul_add::<FMA>(sum_s, dif_s);
    let den_s = g.0.mul_add::<FMA>(dif_s, sum_s);
    let num_p = g.1.mul_add::<FMA>(sum_p, dif_p);
    let den_p = g.1.mul_add::<FMA>(dif_p, sum_p);
    let dd_s = den_s.norm_sqr::<FMA>();
    let dd_p = den_p.norm_sqr::<FMA>();
    // The one real reciprocal of this boundary.
    let inv = F::ONE / (dd_s * dd_p);
    let two = F::of(2.0);
    let ws = Cx::new(den_s.re, -den_s.im).scale(dd_p * inv);
    let wp = Cx::new(den_p.re, -den_p.im).scale(dd_s * inv);
    let gamma = (num_s.mul::<FMA>(ws), num_p.mul::<FMA>(wp));
    let tau = if want_t {
        (
            a_s.mul::<FMA>(t.0).mul::<FMA>(ws.scale(two)),
            a_p.mul::<FMA>(t.1).mul::<FMA>(wp.scale(two)),
        )
    } else {
        t
    };
    (gamma, tau)
}

/// q = √(ñ² − s²) on the crate's branch, and |q|², written as √((ñ − a)(ñ + a) + b) with the
/// scalar path's choice per lane (`SampledStack`): a = s, b = 0 up to 45°, a = n₀, b = q₀²
/// beyond, where ñ² − s² = (ñ² − n₀²) + q₀² does not round s (an index-matched medium stays
/// matched up to grazing). In f64 the product form is exact where ñ ≈ a; in f32 it is
/// ε − a² + b with ε = ñ² rounded once from f64 (fewer f32 roundings: measured to quarter the f32
/// error on thick stacks).
#[inline(always)]
fn normal_wavenumber<F: Real, const FMA: bool>(
    real: bool,
    m: &MediumK<F>,
    a: F,
    b: F,
) -> (Cx<F>, F) {
    if real {
        // ñ real: q² is real, q = √q² or i√−q².
        let x = if F::PRODUCT_FORM_Q {
            (m.n.re - a) * (m.n.re + a) + b
        } else {
            mad::<F, FMA>(-a, a, m.eps.re) + b
        };
        let mag = x.abs();
        let t = mag.sqrt();
        let pos = x >= F::ZERO;
        return (
            Cx::new(select(pos, t, F::ZERO), select(pos, F::ZERO, t)),
            mag,
        );
    }
    let z = if F::PRODUCT_FORM_Q {
        let lo = Cx::new(m.n.re - a, m.n.im);
        let hi = Cx::new(m.n.re + a, m.n.im);
        let z = lo.mul::<FMA>(hi);
        Cx::new(z.re + b, z.im)
    } else {
        Cx::new(mad::<F, FMA>(-a, a, m.eps.re) + b, m.eps.im)
    };
    sqrt_branch::<F, FMA>(z.re, z.im)
}

/// e^{iβ} = e^{−Im β}(cos Re β + i sin Re β), Im β ≥ 0.
#[inline(always)]
fn exp_i<F: Real, const FMA: bool>(beta: Cx<F>) -> Cx<F> {
    let mag = exp_nonpositive::<F, FMA>(-beta.im);
    let (s, c) = sin_cos::<F, FMA>(beta.re);
    Cx::new(mag * c, mag * s)
}

/// R (and T when `want_t`) for L angles at one wavelength. `media` is top-down, its last entry
/// acts as the substrate. `n0` is the ambient index.
#[inline(always)]
pub(crate) fn chunk<F: Real, const L: usize, const FMA: bool>(
    want_t: bool,
    media: &[MediumK<F>],
    n0: F,
    cos_theta: &[F; L],
    out: &mut Lanes<F, L>,
) {
    let last = media.len() - 1;
    let sub = media[last];
    // Structure of arrays: every real component in its own lane array.
    let mut wa = [F::ZERO; L];
    let mut wb = [F::ZERO; L];
    let mut q0 = [F::ZERO; L];
    let mut q_lo = Soa::<F, L>::filled(F::ZERO);
    let mut gs = Soa::<F, L>::filled(F::ZERO);
    let mut gp = Soa::<F, L>::filled(F::ZERO);
    let mut ts = Soa::<F, L>::filled(F::ONE);
    let mut tp = Soa::<F, L>::filled(F::ONE);
    ts.im = [F::ZERO; L];
    tp.im = [F::ZERO; L];
    for l in 0..L {
        let c_raw = cos_theta[l];
        out.bad[l] = !c_raw.finite();
        let c = max(F::ZERO, select(c_raw > F::ONE, F::ONE, c_raw));
        let sin = ((F::ONE - c) * (F::ONE + c)).sqrt();
        let s = n0 * sin;
        q0[l] = n0 * c;
        out.bad[l] |= q0[l] == F::ZERO;
        let beyond_45 = q0[l] < s;
        wa[l] = select(beyond_45, n0, s);
        wb[l] = select(beyond_45, q0[l] * q0[l], F::ZERO);
        q_lo.set(l, normal_wavenumber::<F, FMA>(false, &sub, wa[l], wb[l]).0);
    }
    let q_sub = q_lo;
    for m in (0..last).rev() {
        let me = media[m];
        let below = media[m + 1];
        let mut state = State {
            wa: &wa,
            wb: &wb,
            q_lo: &mut q_lo,
            gs: &mut gs,
            gp: &mut gp,
            ts: &mut ts,
            tp: &mut tp,
            bad: &mut out.bad,
        };
        // A transparent layer (ε real, the common case) needs one square root and no division
        // for q; the branch is per layer, uniform over the lanes.
        if me.eps.im == F::ZERO && me.n.im == F::ZERO {
            layer::<F, L, FMA>(true, want_t, &me, &below, &mut state);
        } else {
            layer::<F, L, FMA>(false, want_t, &me, &below, &mut state);
        }
    }
    let top = media[0];
    let n0sq = n0 * n0;
    let inv_eps_sub2 = F::ONE / (sub.eps_abs * sub.eps_abs);
    for l in 0..L {
        let a = Cx::new(q0[l], F::ZERO);
        let (gamma, tau) = boundary::<F, FMA>(
            want_t,
            a,
            q_lo.get(l),
            top.pa,
            top.pb,
            (gs.get(l), gp.get(l)),
            (ts.get(l), tp.get(l)),
        );
        let rs = gamma.0.norm_sqr::<FMA>();
        let rp = gamma.1.norm_sqr::<FMA>();
        let (mut t_s, mut t_p) = (F::ZERO, F::ZERO);
        if want_t {
            // T_s = Re q_B/q₀ |τ_s|²; T_p = Re(q_B ε̄_B) n₀²/(q₀ |ε_B|²) |τ_p|² (the telescoped
            // ñ₀/ñ_B of t_p included); both 0 at grazing incidence (q₀ = 0).
            let inv_q0 = select(
                q0[l] > F::ZERO,
                F::ONE / max(q0[l], F::MIN_POSITIVE),
                F::ZERO,
            );
            let qb = q_sub.get(l);
            let fs = max(qb.re, F::ZERO) * inv_q0;
            let fp = max(qb.mul_conj::<FMA>(sub.eps).re, F::ZERO) * n0sq * inv_eps_sub2 * inv_q0;
            t_s = fs * tau.0.norm_sqr::<FMA>();
            t_p = fp * tau.1.norm_sqr::<FMA>();
        }
        let finite = (rs + rp + t_s + t_p).finite();
        out.bad[l] |= !finite;
        let clamp01 = |x: F| max(F::ZERO, select(x > F::ONE, F::ONE, x));
        out.rs[l] = clamp01(rs);
        out.rp[l] = clamp01(rp);
        out.ts[l] = clamp01(t_s);
        out.tp[l] = clamp01(t_p);
    }
}

/// The recurrence state of a chunk, borrowed for one layer step.
struct State<'a, F, const L: usize> {
    wa: &'a [F; L],
    wb: &'a [F; L],
    q_lo: &'a mut Soa<F, L>,
    gs: &'a mut Soa<F, L>,
    gp: &'a mut Soa<F, L>,
    ts: &'a mut Soa<F, L>,
    tp: &'a mut Soa<F, L>,
    bad: &'a mut [bool; L],
}

/// One layer for every lane: q, the masks, the boundary below it (Eqs. 3–4) and the phase.
///
/// q is computed for all lanes first; when the layer is transparent and no lane is evanescent
/// there (Im q = 0 everywhere, the common case of a dielectric below its critical angle), the
/// phase factor is a pure rotation and the exp is skipped (a branch per chunk, not per lane).
#[inline(always)]
fn layer<F: Real, const L: usize, const FMA: bool>(
    real: bool,
    want_t: bool,
    me: &MediumK<F>,
    below: &MediumK<F>,
    st: &mut State<'_, F, L>,
) {
    let hundredth = F::of(0.01);
    let singular_beta = F::of(20.0);
    let mut q = Soa::<F, L>::filled(F::ZERO);
    let mut lossy = false;
    for l in 0..L {
        let (ql, mag) = normal_wavenumber::<F, FMA>(real, me, st.wa[l], st.wb[l]);
        let beta_im = ql.im * me.k0d;
        let singular = (mag < hundredth * me.eps_abs) & (beta_im < singular_beta);
        st.bad[l] |= singular | ((ql.re * me.k0d).abs() > F::PHASE_LIMIT);
        lossy |= ql.im != F::ZERO;
        q.set(l, ql);
    }
    if real && !lossy {
        layer_tail::<F, L, FMA>(false, want_t, &q, me, below, st);
    } else {
        layer_tail::<F, L, FMA>(true, want_t, &q, me, below, st);
    }
}

/// The boundary below the layer and the phase through it, given q of every lane.
#[inline(always)]
fn layer_tail<F: Real, const L: usize, const FMA: bool>(
    lossy: bool,
    want_t: bool,
    q: &Soa<F, L>,
    me: &MediumK<F>,
    below: &MediumK<F>,
    st: &mut State<'_, F, L>,
) {
    for l in 0..L {
        let ql = q.get(l);
        let beta = ql.scale(me.k0d);
        let (gamma, tau) = boundary::<F, FMA>(
            want_t,
            ql,
            st.q_lo.get(l),
            below.pa,
            below.pb,
            (st.gs.get(l), st.gp.get(l)),
            (st.ts.get(l), st.tp.get(l)),
        );
        let e1 = if lossy {
            exp_i::<F, FMA>(beta)
        } else {
            let (s, c) = sin_cos::<F, FMA>(beta.re);
            Cx::new(c, s)
        };
        let e2 = e1.mul::<FMA>(e1);
        st.gs.set(l, gamma.0.mul::<FMA>(e2));
        st.gp.set(l, gamma.1.mul::<FMA>(e2));
        if want_t {
            st.ts.set(l, tau.0.mul::<FMA>(e1));
            st.tp.set(l, tau.1.mul::<FMA>(e1));
        }
        st.q_lo.set(l, ql);
    }
}

/// L complex numbers as two lane arrays.
#[derive(Clone, Copy)]
struct Soa<F, const L: usize> {
    re: [F; L],
    im: [F; L],
}

impl<F: Real, const L: usize> Soa<F, L> {
    #[inline(always)]
    fn filled(v: F) -> Self {
        Self {
            re: [v; L],
            im: [v; L],
        }
    }
    #[inline(always)]
    fn get(&self, l: usize) -> Cx<F> {
        Cx::new(self.re[l], self.im[l])
    }
    #[inline(always)]
    fn set(&mut self, l: usize, v: Cx<F>) {
        self.re[l] = v.re;
        self.im[l] = v.im;
    }
}

/// Where results go: one output element per sample, built from lanes or from the scalar path.
pub(crate) trait Sink<F: Real>: Copy + Send + Sync {
    /// Whether τ and T are needed.
    const WANT_T: bool;
    /// An element from kernel lanes.
    fn from_lanes(rs: F, rp: F, ts: F, tp: F, substrate_absorbs: bool) -> Self;
    /// An element from the scalar reference path (the fallback of masked lanes).
    fn from_scalar(sample: &SampledStack, cos_theta: f64) -> Self;
}

/// One wavelength's kernel inputs: the modelled media (top-down, the last is the substrate) and
/// how many of them the reflectance-only evaluation needs (the opaque cut).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct WavePlan<F> {
    pub n0: F,
    pub media: Vec<MediumK<F>>,
    /// R-only evaluations use `media[..r_len]`, with `media[r_len - 1]` as the substrate.
    pub r_len: usize,
    pub substrate_absorbs: bool,
}

/// Evaluates one wavelength row in chunks of L lanes (the tail padded with cos θ = 1), then
/// writes lanes or, for masked lanes, the scalar result.
#[inline(always)]
pub(crate) fn row<F: Real, O: Sink<F>, const L: usize, const FMA: bool>(
    r: &WavePlan<F>,
    sample: &SampledStack,
    cos_theta: &[F],
    out: &mut [O],
) {
    let mut lanes = Lanes {
        rs: [F::ZERO; L],
        rp: [F::ZERO; L],
        ts: [F::ZERO; L],
        tp: [F::ZERO; L],
        bad: [false; L],
    };
    let media = if O::WANT_T {
        &r.media[..]
    } else {
        &r.media[..r.r_len]
    };
    for (cc, oc) in cos_theta.chunks(L).zip(out.chunks_mut(L)) {
        let mut c = [F::ONE; L];
        c[..cc.len()].copy_from_slice(cc);
        chunk::<F, L, FMA>(O::WANT_T, media, r.n0, &c, &mut lanes);
        for (l, o) in oc.iter_mut().enumerate() {
            *o = if lanes.bad[l] {
                O::from_scalar(sample, cc[l].to_f64())
            } else {
                O::from_lanes(
                    lanes.rs[l],
                    lanes.rp[l],
                    lanes.ts[l],
                    lanes.tp[l],
                    r.substrate_absorbs,
                )
            };
        }
    }
}

/// Lane counts per precision and instruction set (measured: see docs/performance.md).
pub(crate) mod width {
    /// f64, portable (SSE2: 2 per register).
    pub const F64_PORTABLE: usize = 4;
    /// f64, AVX2 (4 per register).
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    pub const F64_AVX2: usize = 8;
    /// f64, AVX-512 (8 per register).
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    pub const F64_AVX512: usize = 8;
    /// f32, portable.
    pub const F32_PORTABLE: usize = 8;
    /// f32, AVX2.
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    pub const F32_AVX2: usize = 16;
    /// f32, AVX-512.
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    pub const F32_AVX512: usize = 16;
}

/// One copy of the row loop per precision and instruction set: `$width` lanes, `$fma` for fused
/// multiply-adds, and the `#[target_feature]` attributes (if any) of that instruction set.
macro_rules! rows_copy {
    ($(#[$attr:meta])* $name:ident, $t:ty, $width:expr, $fma:expr) => {
        $(#[$attr])*
        pub(crate) fn $name<O: Sink<$t>>(
            plans: &[WavePlan<$t>],
            samples: &[SampledStack],
            cos: &[$t],
            out: &mut [O],
        ) {
            for ((r, sample), o) in plans
                .iter()
                .zip(samples)
                .zip(out.chunks_exact_mut(cos.len()))
            {
                row::<$t, O, { $width }, $fma>(r, sample, cos, o);
            }
        }
    };
}

// The portable copies have no FMA: the baseline x86-64 has none, and a non-fused `mul_add` would
// be a libm call.
rows_copy!(
    /// f64 rows, portable.
    #[inline(never)]
    rows_portable_f64, f64, width::F64_PORTABLE, false
);
rows_copy!(
    /// f32 rows, portable.
    #[inline(never)]
    rows_portable_f32, f32, width::F32_PORTABLE, false
);
rows_copy!(
    /// f64 rows compiled for AVX2 + FMA.
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    #[target_feature(enable = "avx2,fma")]
    rows_avx2_f64, f64, width::F64_AVX2, true
);
rows_copy!(
    /// f32 rows compiled for AVX2 + FMA.
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    #[target_feature(enable = "avx2,fma")]
    rows_avx2_f32, f32, width::F32_AVX2, true
);
rows_copy!(
    /// f64 rows compiled for AVX-512F (+ AVX2, FMA).
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    #[target_feature(enable = "avx512f,avx2,fma")]
    rows_avx512_f64, f64, width::F64_AVX512, true
);
rows_copy!(
    /// f32 rows compiled for AVX-512F (+ AVX2, FMA).
    #[cfg(all(target_arch = "x86_64", feature = "std"))]
    #[target_feature(enable = "avx512f,avx2,fma")]
    rows_avx512_f32, f32, width::F32_AVX512, true
);
