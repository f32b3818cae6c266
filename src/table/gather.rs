//! Bilinear lookups with explicit AVX2 / AVX-512 gathers (x86_64 only).
//!
//! The portable batch ([`super::spectral`]) leaves the four corner loads to the compiler, which
//! emits one bounds-checked scalar load and one lane insert per corner and query. Here the cells of
//! 8 (AVX-512) or 4 (AVX2) queries are found in vector registers and the corners are fetched by
//! four gathers that share one offset vector (the base pointer moves instead). Dyadic axes (of
//! error-controlled tables) gather their index map, cell starts and reciprocal widths as well.
//!
//! Every result is bit-identical to the scalar [`super::spectral::Plane::lookup`]: the same
//! operations in the same order, without fused multiply-adds (tested in `tests/table.rs` for every
//! instruction set). `vmaxpd(x, 0)` is `if x > 0 { x } else { 0 }` and `vminpd(x, h)` is
//! `if x < h { x } else { h }` (the second operand wins on NaN): [`super::axis::clamp_fast`].
//!
//! Safety rests on [`Grid::new`] and [`ColourLine::new`]: they accept only tables whose every reachable corner lies in the
//! value slice, with offsets below `i32::MAX`.
#![allow(unsafe_code)]

use core::arch::x86_64::*;

use super::axis::Locator;

/// The magic constant of [`Locator::locate_uniform`]: adding it rounds to an integer. (The last
/// cell index as f64 is taken as `last_plus_one − 1`, exact: a usize-to-f64 conversion without
/// AVX-512DQ is a sequence of six instructions.)
const MAGIC: f64 = 6_755_399_441_055_744.0;

/// Fuzz builds only (`cfg(fuzzing)`, set by cargo-fuzz): asserts that every lane of the offset
/// vector `k` (N lanes of i32) plus `reach` lies inside a slice of `len` elements, because the
/// address sanitizer does not see inside gathers. `fuzz/` (target `table_lookup`) drives it; a
/// build with `--cfg multifilm_plant_bad_offset` moves every offset of [`batch4`] by one, and the
/// check catches it (`docs/robustness.md`).
#[cfg(fuzzing)]
#[inline(never)]
fn check_offsets<const N: usize, V: Copy>(k: V, reach: usize, len: usize) {
    assert_eq!(std::mem::size_of::<V>(), 4 * N);
    // SAFETY: V is an integer vector of N i32 lanes (its size is checked just above).
    let lanes: [i32; N] = unsafe { std::mem::transmute_copy(&k) };
    for k in lanes {
        assert!(
            k >= 0 && k as usize + reach < len,
            "gather offset {k} + {reach} is outside a slice of {len}"
        );
    }
}

/// The largest cell index a lookup on `axis` can return, or `None` if the slices of a dyadic axis
/// are inconsistent (the kernels' gathers read `map[0..=last]` and `cell_start`/`inv_width` at
/// the map's entries).
fn max_cell(axis: &Locator<'_>) -> Option<usize> {
    if axis.map.is_empty() {
        return Some(axis.last);
    }
    let consistent = axis.map.len() == axis.last + 1
        && !axis.cell_start.is_empty()
        && axis.cell_start.len() == axis.inv_width.len()
        && axis.cell_start.len() <= i32::MAX as usize;
    consistent.then(|| axis.cell_start.len() - 1)
}

/// A plane whose corner offsets are known to be in bounds.
#[derive(Debug, Clone, Copy)]
pub struct Grid<'a, T> {
    angle: Locator<'a>,
    wavelength: Locator<'a>,
    stride: usize,
    values: &'a [T],
    uniform: bool,
}

impl<'a, T> Grid<'a, T> {
    /// The grid of a plane with row length `stride`, or `None` when `values` does not hold every
    /// corner a lookup can touch or an offset could overflow an `i32`.
    pub fn new(
        angle: Locator<'a>,
        wavelength: Locator<'a>,
        stride: usize,
        values: &'a [T],
    ) -> Option<Self> {
        let (last_a, last_w) = (max_cell(&angle)?, max_cell(&wavelength)?);
        // The largest offset read is last_a·stride + last_w + stride + 1.
        let reach = last_a
            .checked_mul(stride)?
            .checked_add(last_w)?
            .checked_add(stride)?
            .checked_add(1)?;
        let fits =
            last_w + 2 <= stride && reach < values.len() && values.len() <= i32::MAX as usize;
        let uniform = angle.map.is_empty() && wavelength.map.is_empty();
        fits.then_some(Grid {
            angle,
            wavelength,
            stride,
            values,
            uniform,
        })
    }
}

/// Table values that have gather kernels.
pub trait Gather: Copy {
    /// The bilinear interpolation of 8 queries from the cells at offsets `k`, stored to `out`.
    ///
    /// # Safety
    /// The CPU must support AVX-512F, AVX2 and FMA; `k + stride + 1` must lie within `values`
    /// for every lane; `out` must be valid for 8 writes.
    unsafe fn corners8(
        values: &[Self],
        stride: usize,
        k: __m256i,
        ta: __m512d,
        tw: __m512d,
        out: *mut Self,
    );

    /// [`Gather::corners8`] for 4 queries.
    ///
    /// # Safety
    /// The CPU must support AVX2 and FMA; as [`Gather::corners8`] otherwise.
    unsafe fn corners4(
        values: &[Self],
        stride: usize,
        k: __m128i,
        ta: __m256d,
        tw: __m256d,
        out: *mut Self,
    );

    /// [`Gather::corners4`] for 4 queries of one angle (a hero set: `ta` is shared), the corners
    /// read by scalar loads of each cell's two adjacent values per row (on the machines measured
    /// a gather of 4 was slower than 8 such loads).
    ///
    /// # Safety
    /// The CPU must support AVX2 and FMA; `lo` and `hi` point at the cell's two rows, whose
    /// elements `c[l]` and `c[l] + 1` must be readable; `out` must be valid for 4 writes.
    unsafe fn hero_corners4(
        lo: *const Self,
        hi: *const Self,
        c: [usize; 4],
        ta: f64,
        tw: __m256d,
        out: *mut Self,
    );
}

/// A hero set of 4 wavelengths at one angle: `out[0..4]` is [`super::spectral::Plane::lookup`]
/// at (the angle of `row`, `ta`) and each of `w0`–`w3`, bit for bit. The caller found the
/// angle's cell; the wavelengths' cells are found in one vector and the corners read by scalar
/// loads.
///
/// # Safety
/// The CPU must support AVX2 and FMA; [`Grid::new`] must accept (an angle axis, `wavelength`,
/// `stride`, `values`), and `row` must be `ia · stride` for a cell index `ia` of that angle axis
/// (at most its last cell).
#[target_feature(enable = "avx2,fma")]
#[allow(clippy::too_many_arguments)]
pub unsafe fn hero4<T: Gather>(
    wavelength: &Locator<'_>,
    values: &[T],
    stride: usize,
    row: usize,
    ta: f64,
    w0: f64,
    w1: f64,
    w2: f64,
    w3: f64,
    out: &mut [T; 4],
) {
    // SAFETY: the caller's guarantees.
    unsafe { hero4_row(wavelength, values, stride, row, ta, [w0, w1, w2, w3], out) }
}

/// [`hero4`] on a table whose angle axis is uniform in cos θ₀ (`Plane`'s lean path), the angle's
/// cell found here too: `out[k]` = [`super::spectral::Plane::lookup`]`(cos_theta, w_k)`.
///
/// # Safety
/// The CPU must support AVX2 and FMA; [`Grid::new`] must accept (`angle`, `wavelength`,
/// `stride`, `values`), and `angle` must be uniform.
#[target_feature(enable = "avx2,fma")]
#[allow(clippy::too_many_arguments)]
pub unsafe fn hero4_cos<T: Gather>(
    angle: &Locator<'_>,
    wavelength: &Locator<'_>,
    values: &[T],
    stride: usize,
    cos_theta: f64,
    w0: f64,
    w1: f64,
    w2: f64,
    w3: f64,
    out: &mut [T; 4],
) {
    let (ia, ta) = angle.locate_uniform(cos_theta);
    // SAFETY: the caller's guarantees; `ia` is at most the angle axis's last cell.
    unsafe {
        hero4_row(
            wavelength,
            values,
            stride,
            ia * stride,
            ta,
            [w0, w1, w2, w3],
            out,
        )
    }
}

/// The body of [`hero4`] and [`hero4_cos`] (same safety conditions as [`hero4`]). The
/// wavelengths come in registers, one by one: a hero set is often stored just before the call
/// in pieces, and one vector load of such stores waits for them to complete (no store-to-load
/// forwarding; it cost ~15 ns per call where the caller had copied the set).
#[inline]
#[target_feature(enable = "avx2,fma")]
unsafe fn hero4_row<T: Gather>(
    wavelength: &Locator<'_>,
    values: &[T],
    stride: usize,
    row: usize,
    ta: f64,
    [w0, w1, w2, w3]: [f64; 4],
    out: &mut [T; 4],
) {
    let w = _mm256_setr_pd(w0, w1, w2, w3);
    let (c, tw) = if wavelength.map.is_empty() {
        let (c, tw) = uniform4(w, wavelength);
        (cells4(_mm256_cvttpd_epi32(c)), tw)
    } else {
        // SAFETY: Grid::new accepted the axis (consistent dyadic slices).
        unsafe { dyadic4(w, wavelength) }
    };
    #[cfg(fuzzing)]
    for c in c {
        assert!(row + c + stride + 1 < values.len());
    }
    // SAFETY: every cell index is at most the axis's last cell and `row` is a row of the grid,
    // so row + c + stride + 1 lies within `values` (Grid::new); `out` holds 4.
    unsafe {
        let lo = values.as_ptr().add(row);
        T::hero_corners4(lo, lo.add(stride), c, ta, tw, out.as_mut_ptr())
    }
}

/// Looks up the leading queries of `out` (a multiple of 8) and returns how many it did.
///
/// # Safety
/// The CPU must support AVX-512F, AVX2 and FMA.
#[target_feature(enable = "avx512f,avx2,fma")]
pub unsafe fn batch8<T: Gather>(
    grid: &Grid<'_, T>,
    cos: &[f64],
    wl: &[f64],
    out: &mut [T],
) -> usize {
    let n = full_blocks(cos, wl, out.len(), 8);
    for i in (0..n).step_by(8) {
        // SAFETY: i + 8 <= n <= every slice's length (full_blocks).
        let (u, w) = unsafe {
            (
                _mm512_loadu_pd(cos.as_ptr().add(i)),
                _mm512_loadu_pd(wl.as_ptr().add(i)),
            )
        };
        let (k, ta, tw) = if grid.uniform {
            let (ca, ta) = uniform8(u, &grid.angle);
            let (cw, tw) = uniform8(w, &grid.wavelength);
            // Exact: integers far below 2⁵³.
            let k = _mm512_add_pd(_mm512_mul_pd(ca, _mm512_set1_pd(grid.stride as f64)), cw);
            (_mm512_cvttpd_epi32(k), ta, tw)
        } else {
            let u = _mm512_min_pd(_mm512_max_pd(u, _mm512_setzero_pd()), _mm512_set1_pd(1.0));
            // SAFETY: the views come from Grid::new (consistent dyadic slices).
            let ((ia, ta), (iw, tw)) =
                unsafe { (general8(u, &grid.angle), general8(w, &grid.wavelength)) };
            let row = _mm256_mullo_epi32(ia, _mm256_set1_epi32(grid.stride as i32));
            (_mm256_add_epi32(row, iw), ta, tw)
        };
        #[cfg(fuzzing)]
        check_offsets::<8, _>(k, grid.stride + 1, grid.values.len());
        // SAFETY: every cell index is at most the axis's last cell (clamped above), so
        // k + stride + 1 is within `values` (Grid::new); i + 8 <= out.len().
        unsafe { T::corners8(grid.values, grid.stride, k, ta, tw, out.as_mut_ptr().add(i)) };
    }
    n
}

/// [`batch8`] 4 queries at a time (a multiple of 4).
///
/// # Safety
/// The CPU must support AVX2 and FMA.
#[target_feature(enable = "avx2,fma")]
pub unsafe fn batch4<T: Gather>(
    grid: &Grid<'_, T>,
    cos: &[f64],
    wl: &[f64],
    out: &mut [T],
) -> usize {
    let n = full_blocks(cos, wl, out.len(), 4);
    for i in (0..n).step_by(4) {
        // SAFETY: i + 4 <= n <= every slice's length (full_blocks).
        let (u, w) = unsafe {
            (
                _mm256_loadu_pd(cos.as_ptr().add(i)),
                _mm256_loadu_pd(wl.as_ptr().add(i)),
            )
        };
        let (k, ta, tw) = if grid.uniform {
            let (ca, ta) = uniform4(u, &grid.angle);
            let (cw, tw) = uniform4(w, &grid.wavelength);
            let k = _mm256_add_pd(_mm256_mul_pd(ca, _mm256_set1_pd(grid.stride as f64)), cw);
            (_mm256_cvttpd_epi32(k), ta, tw)
        } else {
            let u = _mm256_min_pd(_mm256_max_pd(u, _mm256_setzero_pd()), _mm256_set1_pd(1.0));
            // SAFETY: the views come from Grid::new (consistent dyadic slices).
            let ((ia, ta), (iw, tw)) =
                unsafe { (general4(u, &grid.angle), general4(w, &grid.wavelength)) };
            let row = _mm_mullo_epi32(ia, _mm_set1_epi32(grid.stride as i32));
            (_mm_add_epi32(row, iw), ta, tw)
        };
        #[cfg(multifilm_plant_bad_offset)]
        let k = _mm_add_epi32(k, _mm_set1_epi32(1));
        #[cfg(fuzzing)]
        check_offsets::<4, _>(k, grid.stride + 1, grid.values.len());
        // SAFETY: as in batch8.
        unsafe { T::corners4(grid.values, grid.stride, k, ta, tw, out.as_mut_ptr().add(i)) };
    }
    n
}

/// How many queries of `out` the vector loop takes, checked against the query slices.
fn full_blocks(cos: &[f64], wl: &[f64], out_len: usize, lanes: usize) -> usize {
    assert!(cos.len() >= out_len && wl.len() >= out_len);
    out_len / lanes * lanes
}

/// Cell index (an exact integer in f64) and fraction of 8 coordinates on a uniform axis:
/// [`Locator::locate_uniform`] lane by lane (the fraction needs no clamp, as there).
#[inline]
#[target_feature(enable = "avx512f,avx2,fma")]
fn uniform8(u: __m512d, a: &Locator<'_>) -> (__m512d, __m512d) {
    let x = _mm512_mul_pd(
        _mm512_sub_pd(u, _mm512_set1_pd(a.start)),
        _mm512_set1_pd(a.inv_step),
    );
    let x = _mm512_min_pd(
        _mm512_max_pd(x, _mm512_setzero_pd()),
        _mm512_set1_pd(a.last_plus_one),
    );
    let magic = _mm512_set1_pd(MAGIC);
    let rounded = _mm512_add_pd(_mm512_sub_pd(x, _mm512_set1_pd(0.5)), magic);
    let c = _mm512_min_pd(
        _mm512_sub_pd(rounded, magic),
        _mm512_set1_pd(a.last_plus_one - 1.0),
    );
    (c, snap8(_mm512_sub_pd(x, c), a))
}

/// [`uniform8`] for 4 coordinates.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn uniform4(u: __m256d, a: &Locator<'_>) -> (__m256d, __m256d) {
    let x = _mm256_mul_pd(
        _mm256_sub_pd(u, _mm256_set1_pd(a.start)),
        _mm256_set1_pd(a.inv_step),
    );
    let x = _mm256_min_pd(
        _mm256_max_pd(x, _mm256_setzero_pd()),
        _mm256_set1_pd(a.last_plus_one),
    );
    let magic = _mm256_set1_pd(MAGIC);
    let rounded = _mm256_add_pd(_mm256_sub_pd(x, _mm256_set1_pd(0.5)), magic);
    let c = _mm256_min_pd(
        _mm256_sub_pd(rounded, magic),
        _mm256_set1_pd(a.last_plus_one - 1.0),
    );
    (c, snap4(_mm256_sub_pd(x, c), a))
}

/// Cell index and fraction of 8 coordinates on any axis: [`Locator::locate`] lane by lane
/// (truncation of the clamped coordinate is the scalar `x as u32`, then `.min(last)`).
///
/// # Safety
/// `a` must have passed [`max_cell`].
#[inline]
#[target_feature(enable = "avx512f,avx2,fma")]
unsafe fn general8(u: __m512d, a: &Locator<'_>) -> (__m256i, __m512d) {
    let x = _mm512_mul_pd(
        _mm512_sub_pd(u, _mm512_set1_pd(a.start)),
        _mm512_set1_pd(a.inv_step),
    );
    let clamped = _mm512_min_pd(
        _mm512_max_pd(x, _mm512_setzero_pd()),
        _mm512_set1_pd(a.last_plus_one - 1.0),
    );
    let c = _mm512_cvttpd_epi32(clamped);
    if a.map.is_empty() {
        let t = fraction8(_mm512_sub_pd(x, _mm512_cvtepi32_pd(c)));
        return (c, snap8(t, a));
    }
    #[cfg(fuzzing)]
    check_offsets::<8, _>(c, 0, a.map.len());
    // SAFETY: 0 <= c <= last = map.len() − 1, and map entries are cell indices below
    // cell_start.len() = inv_width.len() (max_cell, Axis::dyadic).
    unsafe {
        let cell = _mm256_i32gather_epi32::<4>(a.map.as_ptr().cast(), c);
        #[cfg(fuzzing)]
        check_offsets::<8, _>(cell, 0, a.cell_start.len().min(a.inv_width.len()));
        let start = _mm512_i32gather_pd::<8>(cell, a.cell_start.as_ptr());
        let inv_width = _mm512_i32gather_pd::<8>(cell, a.inv_width.as_ptr());
        let t = fraction8(_mm512_mul_pd(_mm512_sub_pd(x, start), inv_width));
        (cell, snap8(t, a))
    }
}

/// [`general8`] for 4 coordinates.
///
/// # Safety
/// `a` must have passed [`max_cell`].
#[inline]
#[target_feature(enable = "avx2,fma")]
unsafe fn general4(u: __m256d, a: &Locator<'_>) -> (__m128i, __m256d) {
    let (x, clamped) = scaled4(u, a);
    let c = _mm256_cvttpd_epi32(clamped);
    if a.map.is_empty() {
        let t = fraction4(_mm256_sub_pd(x, _mm256_cvtepi32_pd(c)));
        return (c, snap4(t, a));
    }
    #[cfg(fuzzing)]
    check_offsets::<4, _>(c, 0, a.map.len());
    // SAFETY: as in general8.
    unsafe {
        let cell = _mm_i32gather_epi32::<4>(a.map.as_ptr().cast(), c);
        #[cfg(fuzzing)]
        check_offsets::<4, _>(cell, 0, a.cell_start.len().min(a.inv_width.len()));
        let start = _mm256_i32gather_pd::<8>(a.cell_start.as_ptr(), cell);
        let inv_width = _mm256_i32gather_pd::<8>(a.inv_width.as_ptr(), cell);
        let t = fraction4(_mm256_mul_pd(_mm256_sub_pd(x, start), inv_width));
        (cell, snap4(t, a))
    }
}

/// [`general4`] on a dyadic axis with the index map and the cells read by scalar loads (for a
/// single call, 12 such loads were faster than its three gathers); the cells as indices.
///
/// # Safety
/// `a` must have passed [`max_cell`] and have an index map.
#[inline]
#[target_feature(enable = "avx2,fma")]
unsafe fn dyadic4(u: __m256d, a: &Locator<'_>) -> ([usize; 4], __m256d) {
    let (x, clamped) = scaled4(u, a);
    let c = cells4(_mm256_cvttpd_epi32(clamped));
    #[cfg(fuzzing)]
    for c in c {
        assert!(c < a.map.len(), "map index {c} of {}", a.map.len());
    }
    // SAFETY: 0 <= c <= last = map.len() − 1, and map entries are cell indices below
    // cell_start.len() = inv_width.len() (max_cell, Axis::dyadic).
    let cell = c.map(|c| unsafe { *a.map.get_unchecked(c) } as usize);
    let (start, inv_width) = unsafe {
        let s = |l: usize| *a.cell_start.get_unchecked(cell[l]);
        let w = |l: usize| *a.inv_width.get_unchecked(cell[l]);
        (
            _mm256_setr_pd(s(0), s(1), s(2), s(3)),
            _mm256_setr_pd(w(0), w(1), w(2), w(3)),
        )
    };
    let t = fraction4(_mm256_mul_pd(_mm256_sub_pd(x, start), inv_width));
    (cell, snap4(t, a))
}

/// The scaled coordinate x = (u − start)·inv_step of 4 coordinates, and x clamped to
/// [0, last] (NaN to 0): the first steps of [`Locator::locate`].
#[inline]
#[target_feature(enable = "avx2,fma")]
fn scaled4(u: __m256d, a: &Locator<'_>) -> (__m256d, __m256d) {
    let x = _mm256_mul_pd(
        _mm256_sub_pd(u, _mm256_set1_pd(a.start)),
        _mm256_set1_pd(a.inv_step),
    );
    let clamped = _mm256_min_pd(
        _mm256_max_pd(x, _mm256_setzero_pd()),
        _mm256_set1_pd(a.last_plus_one - 1.0),
    );
    (x, clamped)
}

/// 4 cell indices from a truncation (non-negative i32 lanes) as usize.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn cells4(c: __m128i) -> [usize; 4] {
    // SAFETY: __m128i is four u32 (non-negative cell indices: no sign extension needed).
    unsafe { core::mem::transmute::<__m128i, [u32; 4]>(c) }.map(|c| c as usize)
}

/// `clamp_fast(t, 1.0)` on 8 lanes.
#[inline]
#[target_feature(enable = "avx512f,avx2,fma")]
fn fraction8(t: __m512d) -> __m512d {
    _mm512_min_pd(_mm512_max_pd(t, _mm512_setzero_pd()), _mm512_set1_pd(1.0))
}

/// `clamp_fast(t, 1.0)` on 4 lanes.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn fraction4(t: __m256d) -> __m256d {
    _mm256_min_pd(_mm256_max_pd(t, _mm256_setzero_pd()), _mm256_set1_pd(1.0))
}

/// `axis::snap_fraction(t, a.snap, a.snap_hi)` on 8 lanes.
#[inline]
#[target_feature(enable = "avx512f,avx2,fma")]
fn snap8(t: __m512d, a: &Locator<'_>) -> __m512d {
    let zero = _mm512_setzero_pd();
    let above = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(t, _mm512_set1_pd(a.snap));
    let t = _mm512_mask_blend_pd(above, zero, t);
    let below = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(t, _mm512_set1_pd(a.snap_hi));
    _mm512_mask_blend_pd(below, _mm512_set1_pd(1.0), t)
}

/// `axis::snap_fraction(t, a.snap, a.snap_hi)` on 4 lanes.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn snap4(t: __m256d, a: &Locator<'_>) -> __m256d {
    let above = _mm256_cmp_pd::<_CMP_GT_OQ>(t, _mm256_set1_pd(a.snap));
    let t = _mm256_and_pd(above, t);
    let below = _mm256_cmp_pd::<_CMP_LT_OQ>(t, _mm256_set1_pd(a.snap_hi));
    _mm256_blendv_pd(_mm256_set1_pd(1.0), t, below)
}

/// `TableValue::bilerp` of 4 f32 lanes: corners `[v00, v01, v10, v11]` at fractions `ta`, `tw`
/// (the scalar's operations in its order, no fused multiply-add).
#[inline]
#[target_feature(enable = "avx2,fma")]
fn bilerp_ps([v00, v01, v10, v11]: [__m128; 4], ta: __m128, tw: __m128) -> __m128 {
    let one = _mm_set1_ps(1.0);
    let (sa, sw) = (_mm_sub_ps(one, ta), _mm_sub_ps(one, tw));
    let lo = _mm_add_ps(_mm_mul_ps(v00, sw), _mm_mul_ps(v01, tw));
    let hi = _mm_add_ps(_mm_mul_ps(v10, sw), _mm_mul_ps(v11, tw));
    _mm_add_ps(_mm_mul_ps(lo, sa), _mm_mul_ps(hi, ta))
}

/// [`bilerp_ps`] of 4 f64 lanes.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn bilerp_pd([v00, v01, v10, v11]: [__m256d; 4], ta: __m256d, tw: __m256d) -> __m256d {
    let one = _mm256_set1_pd(1.0);
    let (sa, sw) = (_mm256_sub_pd(one, ta), _mm256_sub_pd(one, tw));
    let lo = _mm256_add_pd(_mm256_mul_pd(v00, sw), _mm256_mul_pd(v01, tw));
    let hi = _mm256_add_pd(_mm256_mul_pd(v10, sw), _mm256_mul_pd(v11, tw));
    _mm256_add_pd(_mm256_mul_pd(lo, sa), _mm256_mul_pd(hi, ta))
}

impl Gather for f32 {
    #[inline]
    #[target_feature(enable = "avx512f,avx2,fma")]
    unsafe fn corners8(
        values: &[f32],
        s: usize,
        k: __m256i,
        ta: __m512d,
        tw: __m512d,
        out: *mut f32,
    ) {
        let p = values.as_ptr();
        // SAFETY: the caller guarantees k + s + 1 in bounds and 8 writable outputs.
        unsafe {
            let v00 = _mm256_i32gather_ps::<4>(p, k);
            let v01 = _mm256_i32gather_ps::<4>(p.add(1), k);
            let v10 = _mm256_i32gather_ps::<4>(p.add(s), k);
            let v11 = _mm256_i32gather_ps::<4>(p.add(s + 1), k);
            let (ta, tw) = (_mm512_cvtpd_ps(ta), _mm512_cvtpd_ps(tw));
            let one = _mm256_set1_ps(1.0);
            let (sa, sw) = (_mm256_sub_ps(one, ta), _mm256_sub_ps(one, tw));
            let lo = _mm256_add_ps(_mm256_mul_ps(v00, sw), _mm256_mul_ps(v01, tw));
            let hi = _mm256_add_ps(_mm256_mul_ps(v10, sw), _mm256_mul_ps(v11, tw));
            let r = _mm256_add_ps(_mm256_mul_ps(lo, sa), _mm256_mul_ps(hi, ta));
            _mm256_storeu_ps(out, r);
        }
    }

    #[inline]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn corners4(
        values: &[f32],
        s: usize,
        k: __m128i,
        ta: __m256d,
        tw: __m256d,
        out: *mut f32,
    ) {
        let p = values.as_ptr();
        // SAFETY: the caller guarantees k + s + 1 in bounds and 4 writable outputs.
        unsafe {
            let v00 = _mm_i32gather_ps::<4>(p, k);
            let v01 = _mm_i32gather_ps::<4>(p.add(1), k);
            let v10 = _mm_i32gather_ps::<4>(p.add(s), k);
            let v11 = _mm_i32gather_ps::<4>(p.add(s + 1), k);
            let (ta, tw) = (_mm256_cvtpd_ps(ta), _mm256_cvtpd_ps(tw));
            _mm_storeu_ps(out, bilerp_ps([v00, v01, v10, v11], ta, tw));
        }
    }

    #[inline]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn hero_corners4(
        lo: *const f32,
        hi: *const f32,
        c: [usize; 4],
        ta: f64,
        tw: __m256d,
        out: *mut f32,
    ) {
        // SAFETY: the caller guarantees the reads and 4 writable outputs.
        unsafe {
            // Each load takes a cell's two values along λ: [v(c), v(c + 1)] of a row.
            let pair = |p: *const f32, c: usize| _mm_castsi128_ps(_mm_loadl_epi64(p.add(c).cast()));
            let lo01 = _mm_movelh_ps(pair(lo, c[0]), pair(lo, c[1]));
            let lo23 = _mm_movelh_ps(pair(lo, c[2]), pair(lo, c[3]));
            let hi01 = _mm_movelh_ps(pair(hi, c[0]), pair(hi, c[1]));
            let hi23 = _mm_movelh_ps(pair(hi, c[2]), pair(hi, c[3]));
            let v00 = _mm_shuffle_ps::<0b10_00_10_00>(lo01, lo23);
            let v01 = _mm_shuffle_ps::<0b11_01_11_01>(lo01, lo23);
            let v10 = _mm_shuffle_ps::<0b10_00_10_00>(hi01, hi23);
            let v11 = _mm_shuffle_ps::<0b11_01_11_01>(hi01, hi23);
            let (ta, tw) = (_mm_set1_ps(ta as f32), _mm256_cvtpd_ps(tw));
            _mm_storeu_ps(out, bilerp_ps([v00, v01, v10, v11], ta, tw));
        }
    }
}

impl Gather for f64 {
    #[inline]
    #[target_feature(enable = "avx512f,avx2,fma")]
    unsafe fn corners8(
        values: &[f64],
        s: usize,
        k: __m256i,
        ta: __m512d,
        tw: __m512d,
        out: *mut f64,
    ) {
        let p = values.as_ptr();
        // SAFETY: the caller guarantees k + s + 1 in bounds and 8 writable outputs.
        unsafe {
            let v00 = _mm512_i32gather_pd::<8>(k, p);
            let v01 = _mm512_i32gather_pd::<8>(k, p.add(1));
            let v10 = _mm512_i32gather_pd::<8>(k, p.add(s));
            let v11 = _mm512_i32gather_pd::<8>(k, p.add(s + 1));
            let one = _mm512_set1_pd(1.0);
            let (sa, sw) = (_mm512_sub_pd(one, ta), _mm512_sub_pd(one, tw));
            let lo = _mm512_add_pd(_mm512_mul_pd(v00, sw), _mm512_mul_pd(v01, tw));
            let hi = _mm512_add_pd(_mm512_mul_pd(v10, sw), _mm512_mul_pd(v11, tw));
            let r = _mm512_add_pd(_mm512_mul_pd(lo, sa), _mm512_mul_pd(hi, ta));
            _mm512_storeu_pd(out, r);
        }
    }

    #[inline]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn corners4(
        values: &[f64],
        s: usize,
        k: __m128i,
        ta: __m256d,
        tw: __m256d,
        out: *mut f64,
    ) {
        let p = values.as_ptr();
        // SAFETY: the caller guarantees k + s + 1 in bounds and 4 writable outputs.
        unsafe {
            let v00 = _mm256_i32gather_pd::<8>(p, k);
            let v01 = _mm256_i32gather_pd::<8>(p.add(1), k);
            let v10 = _mm256_i32gather_pd::<8>(p.add(s), k);
            let v11 = _mm256_i32gather_pd::<8>(p.add(s + 1), k);
            _mm256_storeu_pd(out, bilerp_pd([v00, v01, v10, v11], ta, tw));
        }
    }

    #[inline]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn hero_corners4(
        lo: *const f64,
        hi: *const f64,
        c: [usize; 4],
        ta: f64,
        tw: __m256d,
        out: *mut f64,
    ) {
        // SAFETY: the caller guarantees the reads and 4 writable outputs.
        unsafe {
            // [v(c), v(c + 1)] of queries 0 and 2 in one vector, 1 and 3 in the other: the
            // unpacks then give lanes in the order 0, 1, 2, 3.
            let pairs = |p: *const f64, a: usize, b: usize| {
                _mm256_set_m128d(_mm_loadu_pd(p.add(b)), _mm_loadu_pd(p.add(a)))
            };
            let (lo02, lo13) = (pairs(lo, c[0], c[2]), pairs(lo, c[1], c[3]));
            let (hi02, hi13) = (pairs(hi, c[0], c[2]), pairs(hi, c[1], c[3]));
            let v00 = _mm256_unpacklo_pd(lo02, lo13);
            let v01 = _mm256_unpackhi_pd(lo02, lo13);
            let v10 = _mm256_unpacklo_pd(hi02, hi13);
            let v11 = _mm256_unpackhi_pd(hi02, hi13);
            let ta = _mm256_set1_pd(ta);
            _mm256_storeu_pd(out, bilerp_pd([v00, v01, v10, v11], ta, tw));
        }
    }
}

/// A uniform 1-D table of `[X, Y, Z, R, G, B]` per node (a `ColourTable`), known to be in bounds.
#[derive(Debug, Clone, Copy)]
pub struct ColourLine<'a> {
    axis: Locator<'a>,
    values: &'a [f32],
}

impl<'a> ColourLine<'a> {
    /// The line of a uniform axis over `values` (6 per node), or `None` if they do not match.
    pub fn new(axis: Locator<'a>, values: &'a [f32]) -> Option<Self> {
        let last = max_cell(&axis)?;
        // The largest offset read is 6·last + 3 + 8 (the upper node's blue).
        let fits = axis.map.is_empty()
            && last.checked_mul(6)?.checked_add(11)? < values.len()
            && values.len() <= i32::MAX as usize;
        fits.then_some(ColourLine { axis, values })
    }
}

/// Source lanes of output floats 0–15 and 16–31 of 8 interleaved RGB triples (`3m + c` takes
/// channel c of query m, lane 8c + m).
const INTERLEAVE: [__m512i; 2] = {
    let mut idx = [[0i32; 16]; 2];
    let mut pos = 0;
    while pos < 32 {
        idx[pos / 16][pos % 16] = if pos < 24 {
            (8 * (pos % 3) + pos / 3) as i32
        } else {
            0
        };
        pos += 1;
    }
    // SAFETY: [i32; 16] and __m512i have the same size and any bit pattern is valid for both.
    unsafe { core::mem::transmute::<[[i32; 16]; 2], [__m512i; 2]>(idx) }
};

/// `ColourTable::lookup_linear_srgb` for the leading queries of `out`, 8 at a time; returns how
/// many it did (a multiple of 8).
///
/// # Safety
/// The CPU must support AVX-512F, AVX2 and FMA.
#[target_feature(enable = "avx512f,avx2,fma")]
pub unsafe fn srgb8(line: &ColourLine<'_>, cos: &[f64], out: &mut [super::LinearSrgb32]) -> usize {
    assert!(cos.len() >= out.len());
    let n = out.len() / 8 * 8;
    let p = line.values.as_ptr();
    for i in (0..n).step_by(8) {
        // SAFETY: i + 8 <= n <= cos.len().
        let u = unsafe { _mm512_loadu_pd(cos.as_ptr().add(i)) };
        let (c, t) = uniform8(u, &line.axis);
        let k = _mm512_cvttpd_epi32(_mm512_add_pd(
            _mm512_mul_pd(c, _mm512_set1_pd(6.0)),
            _mm512_set1_pd(3.0),
        ));
        #[cfg(fuzzing)]
        check_offsets::<8, _>(k, 8, line.values.len());
        let t = _mm512_cvtpd_ps(t);
        let s = _mm256_sub_ps(_mm256_set1_ps(1.0), t);
        let mut rgb = [_mm256_setzero_ps(); 3];
        for (j, channel) in rgb.iter_mut().enumerate() {
            // SAFETY: c <= last, so k + j + 6 <= 6·last + 11 lies within `values` (ColourLine::new).
            let (lo, hi) = unsafe {
                (
                    _mm256_i32gather_ps::<4>(p.add(j), k),
                    _mm256_i32gather_ps::<4>(p.add(j + 6), k),
                )
            };
            *channel = _mm256_add_ps(_mm256_mul_ps(lo, s), _mm256_mul_ps(hi, t));
        }
        // Interleave to r0 g0 b0 r1 … b7: lanes 0–7 of the table below are R, 8–15 G, 16–23 B.
        let rg = _mm512_castpd_ps(_mm512_insertf64x4::<1>(
            _mm512_castpd256_pd512(_mm256_castps_pd(rgb[0])),
            _mm256_castps_pd(rgb[1]),
        ));
        let b = _mm512_castps256_ps512(rgb[2]);
        let first = _mm512_permutex2var_ps(rg, INTERLEAVE[0], b);
        let second = _mm512_permutex2var_ps(rg, INTERLEAVE[1], b);
        // SAFETY: out[i..i + 8] is 24 contiguous f32 (LinearSrgb32 is #[repr(C)] of three f32, no
        // padding).
        unsafe {
            let o = out.as_mut_ptr().add(i).cast::<f32>();
            _mm512_storeu_ps(o, first);
            _mm256_storeu_ps(o.add(16), _mm512_castps512_ps256(second));
        }
    }
    n
}

/// [`srgb8`] 4 queries at a time (a multiple of 4).
///
/// # Safety
/// The CPU must support AVX2 and FMA.
#[target_feature(enable = "avx2,fma")]
pub unsafe fn srgb4(line: &ColourLine<'_>, cos: &[f64], out: &mut [super::LinearSrgb32]) -> usize {
    assert!(cos.len() >= out.len());
    let n = out.len() / 4 * 4;
    let p = line.values.as_ptr();
    for i in (0..n).step_by(4) {
        // SAFETY: i + 4 <= n <= cos.len().
        let u = unsafe { _mm256_loadu_pd(cos.as_ptr().add(i)) };
        let (c, t) = uniform4(u, &line.axis);
        let k = _mm256_cvttpd_epi32(_mm256_add_pd(
            _mm256_mul_pd(c, _mm256_set1_pd(6.0)),
            _mm256_set1_pd(3.0),
        ));
        #[cfg(fuzzing)]
        check_offsets::<4, _>(k, 8, line.values.len());
        let t = _mm256_cvtpd_ps(t);
        let s = _mm_sub_ps(_mm_set1_ps(1.0), t);
        let mut rgb = [[0f32; 4]; 3];
        for (j, channel) in rgb.iter_mut().enumerate() {
            // SAFETY: as in srgb8.
            let (lo, hi) = unsafe {
                (
                    _mm_i32gather_ps::<4>(p.add(j), k),
                    _mm_i32gather_ps::<4>(p.add(j + 6), k),
                )
            };
            let v = _mm_add_ps(_mm_mul_ps(lo, s), _mm_mul_ps(hi, t));
            // SAFETY: `channel` holds 4 f32.
            unsafe { _mm_storeu_ps(channel.as_mut_ptr(), v) };
        }
        for (l, o) in out[i..i + 4].iter_mut().enumerate() {
            *o = super::LinearSrgb32 {
                r: rgb[0][l],
                g: rgb[1][l],
                b: rgb[2][l],
            };
        }
    }
    n
}
