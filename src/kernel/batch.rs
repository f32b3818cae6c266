//! The batch kernel: the recurrence of Eqs. 1–4 over a fixed number of lanes (angles) for one
//! sampled wavelength, structure-of-arrays, branch-free — a loop around [`crate::step`]'s
//! boundary and phase with the vectorisable arithmetic [`Fast`]: one real reciprocal per boundary
//! shared by s, p, γ and τ, and e^{2iβ} = (e^{iβ})² from one polynomial exp and sincos per layer.
//! Lanes the step cannot do exactly are flagged and recomputed by the scalar path.

// Lane loops index several lane arrays in lockstep by design (that is what vectorises).
#![allow(clippy::needless_range_loop)]

use crate::Polarized;
use crate::prelude::*;
use crate::recurrence::SampledStack;
use crate::step::{self, Cx, Fast, Incidence, IncidenceLanes, Medium, Scalar, Soa, at};

/// The results of one chunk of lanes.
pub(crate) struct Lanes<F, const L: usize> {
    pub rs: [F; L],
    pub rp: [F; L],
    pub ts: [F; L],
    pub tp: [F; L],
    /// Lanes that must be recomputed by the scalar path.
    pub bad: [bool; L],
}

/// R (and T when `WITH_TAU`) for L angles at one wavelength. `media` is top-down, its last entry
/// acts as the substrate. `n0` is the ambient index.
#[inline(always)]
pub(crate) fn chunk<F: Scalar, const L: usize, const FMA: bool, const WITH_TAU: bool>(
    media: &[Medium<F>],
    n0: F,
    cos_theta: &[F; L],
    out: &mut Lanes<F, L>,
) {
    let last = media.len() - 1;
    let sub = &media[last];
    // Structure of arrays: each part of the incidence in its own lane array.
    let mut inc = IncidenceLanes {
        q0: [F::ZERO; L],
        s: [F::ZERO; L],
        a: [F::ZERO; L],
        b: [F::ZERO; L],
    };
    let mut st = State {
        q_lo: Soa::filled(F::ZERO),
        g: Polarized::both(Soa::filled(F::ZERO)),
        t: Polarized::both(Soa::new([F::ONE; L], [F::ZERO; L])),
    };
    for l in 0..L {
        let c = cos_theta[l];
        let one = Incidence::new(n0, c);
        inc.set(l, one);
        out.bad[l] = !c.finite() | !step::fast_lane_is_exact(&one);
        let (q, _) = step::wave_number::<Fast<F, FMA>>(false, sub, &one);
        st.q_lo.set(l, q);
    }
    let q_sub = st.q_lo;
    for m in (0..last).rev() {
        // A transparent layer (ñ real, the common case) needs one square root and no division
        // for q; the branch is per layer, uniform over the lanes.
        let (me, below) = (&media[m], &media[m + 1]);
        if me.real {
            layer::<F, L, FMA, WITH_TAU, true>(me, below, &inc, &mut st, &mut out.bad);
        } else {
            layer::<F, L, FMA, WITH_TAU, false>(me, below, &inc, &mut st, &mut out.bad);
        }
    }
    let top = &media[0];
    for l in 0..L {
        let q0 = Cx::real(inc.q0[l]);
        let (gamma, tau) = step::cross::<Fast<F, FMA>, WITH_TAU>(
            q0,
            st.q_lo.get(l),
            top,
            at(&st.g, l),
            at(&st.t, l),
        );
        let (r, t) =
            step::energies::<Fast<F, FMA>, WITH_TAU>(gamma, tau, q_sub.get(l), sub, inc.q0[l]);
        out.bad[l] |= !(r.s + r.p + t.s + t.p).finite();
        out.rs[l] = r.s;
        out.rp[l] = r.p;
        out.ts[l] = t.s;
        out.tp[l] = t.p;
    }
}

/// The recurrence state of a chunk: q of the medium below the next boundary, G and T there.
struct State<F, const L: usize> {
    q_lo: Soa<F, L>,
    g: Polarized<Soa<F, L>>,
    t: Polarized<Soa<F, L>>,
}

/// One layer for every lane: q, the masks, the boundary below it (Eqs. 3–4) and the phase.
///
/// q is computed for all lanes first; when the layer is transparent and no lane is evanescent
/// there (Im q = 0 everywhere, the common case of a dielectric below its critical angle), the
/// phase factor is a pure rotation and the exp is skipped (a branch per chunk, not per lane).
#[inline(always)]
fn layer<F: Scalar, const L: usize, const FMA: bool, const WITH_TAU: bool, const REAL: bool>(
    me: &Medium<F>,
    below: &Medium<F>,
    inc: &IncidenceLanes<F, L>,
    st: &mut State<F, L>,
    bad: &mut [bool; L],
) {
    let mut q = Soa::<F, L>::filled(F::ZERO);
    let mut lossy = false;
    for l in 0..L {
        let (ql, mag) = step::wave_number::<Fast<F, FMA>>(REAL, me, &inc.get(l));
        let singular = step::is_singular(mag, me.eps_abs, me.k0d, ql.im * me.k0d);
        bad[l] |= singular | ((ql.re * me.k0d).abs() > F::PHASE_LIMIT);
        lossy |= ql.im != F::ZERO;
        q.set(l, ql);
    }
    if REAL && !lossy {
        layer_tail::<F, L, FMA, WITH_TAU, false>(&q, me, below, st);
    } else {
        layer_tail::<F, L, FMA, WITH_TAU, true>(&q, me, below, st);
    }
}

/// The boundary below the layer and the phase through it, given q of every lane.
#[inline(always)]
fn layer_tail<
    F: Scalar,
    const L: usize,
    const FMA: bool,
    const WITH_TAU: bool,
    const LOSSY: bool,
>(
    q: &Soa<F, L>,
    me: &Medium<F>,
    below: &Medium<F>,
    st: &mut State<F, L>,
) {
    for l in 0..L {
        let ql = q.get(l);
        let (gamma, tau) = step::cross::<Fast<F, FMA>, WITH_TAU>(
            ql,
            st.q_lo.get(l),
            below,
            at(&st.g, l),
            at(&st.t, l),
        );
        let phase = step::phase::<Fast<F, FMA>>(LOSSY, ql.scale(me.k0d));
        let (g, t) = step::propagate::<Fast<F, FMA>, WITH_TAU>(gamma, tau, phase);
        st.g.s.set(l, g.s);
        st.g.p.set(l, g.p);
        if WITH_TAU {
            st.t.s.set(l, t.s);
            st.t.p.set(l, t.p);
        }
        st.q_lo.set(l, ql);
    }
}

/// Where results go: one output element per sample, built from lanes or from the scalar path.
pub(crate) trait Sink<F: Scalar>: Copy + Send + Sync {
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
    pub media: Vec<Medium<F>>,
    /// R-only evaluations use `media[..r_len]`, with `media[r_len - 1]` as the substrate.
    pub r_len: usize,
    pub substrate_absorbs: bool,
}

/// Evaluates one wavelength row in chunks of L lanes (the tail padded with cos θ = 1), then
/// writes lanes or, for masked lanes, the scalar result.
#[inline(always)]
pub(crate) fn row<F: Scalar, O: Sink<F>, const L: usize, const FMA: bool>(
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
        if O::WANT_T {
            chunk::<F, L, FMA, true>(media, r.n0, &c, &mut lanes);
        } else {
            chunk::<F, L, FMA, false>(media, r.n0, &c, &mut lanes);
        }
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
