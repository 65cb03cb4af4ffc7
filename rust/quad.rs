//! The AVX-512 fast path of the moment pass: the image folded about its centre in both axes.
//!
//! A weight even in x about the column fold centre and in y about the row fold centre
//! (uniform; radial with the principal point on the half-pixel grid) is the same at the four
//! pixels (±ξ, ±η). Their sum and differences
//! `c_ab = b(+ξ,+η) + (-1)^a b(-ξ,+η) + (-1)^b b(+ξ,-η) + (-1)^(a+b) b(-ξ,-η)` give
//! `Σ_quad x^p y^q b = ξ^p η^q c_(p mod 2)(q mod 2)`, so one pass over the quadrant computes,
//! per pair of rows ±η, `T_b[p] = Σ_ξ ξ^p c_(p mod 2) b` for p < n (b = 0) and p < n - 1
//! (b = 1): 2n - 1 FMAs per four pixels, against 2n in [`crate::kernel`], and, above all, no
//! row buffer written and read back: the pixels go from memory to the FMAs in registers.
//! The floor on the machine we measured is in docs/benchmarks.md.
//!
//! The weight is multiplied once per quad (after the folds, which it commutes with). The
//! accumulators (2n - 1 vectors) live in registers; the power table (n vectors per chunk of
//! eight folded columns) is read from L1.

// The fast path is x86_64 only: elsewhere raw_moments returns false and the rest is unused.
#![cfg_attr(not(target_arch = "x86_64"), allow(dead_code, unused_imports))]

use crate::image::{ImageView, Pixel, PixelKind};
use crate::kernel::{Fold, PAD};

/// Largest n = order + 1 the fast path takes (2n - 1 accumulators and the quad in 32 registers).
pub(crate) const MAX_N: usize = 11;

/// Rows summed plainly before a compensated add (as in the kernel).
const PAIR_BLOCK: usize = 32;

/// Chunks of eight folded columns summed plainly in registers before they join a row's total.
const CHUNK_BLOCK: usize = 32;

/// One pair of image rows at ±η about the row fold centre; either may be outside the image.
/// A centre row (η = 0) stands alone as `bottom`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RowPair {
    pub top: Option<usize>,
    pub bottom: Option<usize>,
}

/// The pairs of rows about r*, the multiple of 1/2 nearest to v0, and η of each (in
/// normalized units): `(pairs, eta, y_shift)` with y = η + y_shift.
pub(crate) fn row_pairs(height: usize, v0: f64, py: f64) -> (Vec<RowPair>, Vec<f64>, f64) {
    let c2 = (2.0 * v0).round().clamp(-1.0, 2.0 * height as f64 - 1.0) as i64;
    // Pair j: rows t0 - j and b0 + j; on an even c2 the centre row c2 / 2 stands alone.
    let centre = c2 % 2 == 0;
    let (b0, t0) = if centre {
        (c2 / 2, c2 / 2)
    } else {
        ((c2 + 1) / 2, (c2 - 1) / 2)
    };
    let inside = |r: i64| (0..height as i64).contains(&r).then_some(r as usize);
    let count = (height as i64 - b0).max(t0 + 1).max(0) as usize;
    let pairs: Vec<RowPair> = (0..count as i64)
        .map(|j| RowPair {
            top: if centre && j == 0 { None } else { inside(t0 - j) },
            bottom: inside(b0 + j),
        })
        .collect();
    let eta = (0..count as i64)
        .map(|j| ((2 * (b0 + j) - c2) as f64 / 2.0) / py)
        .collect();
    (pairs, eta, (c2 as f64 / 2.0 - v0) / py)
}

/// What the fast path needs, all precomputed by the engine.
pub(crate) struct QuadTables<'a> {
    pub n: usize,
    pub fold: Fold,
    /// The kernel's power table (chunks of PAD folded columns, n powers each).
    pub xipow: &'a [f64],
    pub half_padded: usize,
    pub pairs: &'a [RowPair],
    /// `etapow[j * n + q] = η_j^q`.
    pub etapow: &'a [f64],
    /// The folded weights of a row pair (both rows have the same), or None for w = 1.
    pub weight: &'a (dyn Fn(&RowPair) -> Option<&'a [f64]> + Sync),
}

/// Whether the fast path runs: the level (crate::simd) is AVX-512, x86-64-v4, whose
/// avx512f, avx512dq and avx512vl it needs (avx512vl: without it LLVM allocated only
/// zmm0-16 and spilled accumulators).
pub(crate) fn available() -> bool {
    crate::simd::level() == crate::simd::Level::Avx512
}

/// Raw moments in (ξ, η) into `out` (n * n, `out[p * n + q]`), or false (nothing written)
/// when the fast path does not apply: no AVX-512, an unfolded narrow image, or n above MAX_N. The caller checks the weight's symmetry.
pub(crate) fn raw_moments<T: Pixel>(t: &QuadTables<'_>, img: ImageView<'_, T>, out: &mut [f64]) -> bool {
    if !(t.fold.folded && (1..=MAX_N).contains(&t.n) && available()) {
        return false;
    }
    #[cfg(target_arch = "x86_64")]
    {
        let n = t.n;
        let zero = vec![T::ZERO; img.cols()];
        // A strided row is gathered first, so that every layout gives the same bits.
        let (mut gather_top, mut gather_bottom) = (zero.clone(), zero.clone());
        let mut sums = vec![0.0f64; t.pairs.len() * 2 * n];
        // The next pair's rows, for prefetching (a contiguous image only: a strided one is
        // gathered row by row anyway).
        let next = |j: usize| -> [*const T; 2] {
            let pr = t.pairs.get(j + 1).unwrap_or(&t.pairs[j]);
            [pr.top, pr.bottom].map(|r| r.and_then(|r| img.row_slice(r)).map_or(zero.as_ptr(), |s| s.as_ptr()))
        };
        for (j, pair) in t.pairs.iter().enumerate() {
            let (s0, s1) = sums[j * 2 * n..(j + 1) * 2 * n].split_at_mut(n);
            let top = row_of(&img, pair.top, &zero, &mut gather_top);
            let bottom = row_of(&img, pair.bottom, &zero, &mut gather_bottom);
            let w = (t.weight)(pair);
            // SAFETY: available() checked the CPU features (the level is x86-64-v4 only on a
            // CPU that has it); rows are `width` long; `next`
            // points at rows of `width` pixels (prefetches do not fault anyway).
            unsafe { x86::pair_dispatch(t, top, bottom, next(j), w, s0, s1) };
        }
        combine(n, &sums, t.etapow, out);
        true
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = (img, out);
        false
    }
}

/// Raw moments as [`raw_moments`] gives them for the float64 image whose row r
/// `render_row(r, buf)` writes (`width` pixels), never holding more than the two rows of a
/// pair: the fused render-and-measure pass of the simulator. The same pair sums in the same
/// order as [`raw_moments`] on the rendered image, so the same bits. False (nothing rendered)
/// where the fast path does not apply.
pub(crate) fn raw_moments_rendered(
    t: &QuadTables<'_>,
    render_row: &dyn Fn(usize, &mut [f64]),
    out: &mut [f64],
) -> bool {
    if !(t.fold.folded && (1..=MAX_N).contains(&t.n) && available()) {
        return false;
    }
    #[cfg(target_arch = "x86_64")]
    {
        let (n, width) = (t.n, t.fold.width);
        let zero = vec![0.0f64; width];
        let (mut top, mut bottom) = (zero.clone(), zero.clone());
        let mut sums = vec![0.0f64; t.pairs.len() * 2 * n];
        for (j, pair) in t.pairs.iter().enumerate() {
            let (s0, s1) = sums[j * 2 * n..(j + 1) * 2 * n].split_at_mut(n);
            let row = |r: Option<usize>, buf: &mut Vec<f64>| -> bool { r.map(|r| render_row(r, buf)).is_some() };
            let (has_top, has_bottom) = (row(pair.top, &mut top), row(pair.bottom, &mut bottom));
            let top_row: &[f64] = if has_top { &top } else { &zero };
            let bottom_row: &[f64] = if has_bottom { &bottom } else { &zero };
            let w = (t.weight)(pair);
            // SAFETY: as in raw_moments; the rows are `width` long, and the rows just
            // rendered (in L1) stand in for the prefetch addresses.
            unsafe {
                x86::pair_dispatch(
                    t,
                    top_row,
                    bottom_row,
                    [top_row.as_ptr(), bottom_row.as_ptr()],
                    w,
                    s0,
                    s1,
                )
            };
        }
        combine(n, &sums, t.etapow, out);
        true
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = (render_row, out);
        false
    }
}

/// Row r of the image (gathered into `buf` if strided), or `zero` outside it.
fn row_of<'s, T: Pixel>(img: &ImageView<'s, T>, r: Option<usize>, zero: &'s [T], buf: &'s mut [T]) -> &'s [T] {
    match r.map(|r| (r, img.row_slice(r))) {
        None => zero,
        Some((_, Some(row))) => row,
        Some((r, None)) => {
            buf.iter_mut().enumerate().for_each(|(c, v)| *v = img.get(r, c));
            buf
        }
    }
}

/// `m[p][q] = Σ_j η_j^q T_j,(q mod 2)[p]`, plain over blocks of pairs, Kahan across blocks.
fn combine(n: usize, sums: &[f64], etapow: &[f64], out: &mut [f64]) {
    let pairs = sums.len() / (2 * n);
    let (mut acc, mut comp, mut blk) = (vec![0.0f64; n * n], vec![0.0f64; n * n], vec![0.0f64; n * n]);
    for j0 in (0..pairs).step_by(PAIR_BLOCK) {
        blk.iter_mut().for_each(|v| *v = 0.0);
        for j in j0..(j0 + PAIR_BLOCK).min(pairs) {
            let s = &sums[j * 2 * n..(j + 1) * 2 * n];
            for (q, &eq) in etapow[j * n..(j + 1) * n].iter().enumerate() {
                let t = &s[(q % 2) * n..(q % 2) * n + n - q];
                for (b, &tp) in blk[q * n..q * n + n - q].iter_mut().zip(t) {
                    *b += tp * eq;
                }
            }
        }
        for ((a, c), &b) in acc.iter_mut().zip(comp.iter_mut()).zip(&blk) {
            let y = b - *c;
            let sum = *a + y;
            *c = (sum - *a) - y;
            *a = sum;
        }
    }
    for p in 0..n {
        for q in 0..n {
            out[p * n + q] = if p + q < n { acc[q * n + p] } else { 0.0 };
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::*;
    use core::arch::x86_64::*;

    /// Eight pixels from `p` as f64.
    #[inline(always)]
    unsafe fn load8<T: Pixel>(p: *const T) -> __m512d {
        unsafe {
            match T::KIND {
                // Through 64-bit lanes: vcvtqq2pd is one uop, vcvtdq2pd from 32-bit lanes two.
                PixelKind::U8 => _mm512_cvtepi64_pd(_mm512_cvtepu8_epi64(_mm_loadl_epi64(p as *const __m128i))),
                PixelKind::U16 => _mm512_cvtepi64_pd(_mm512_cvtepu16_epi64(_mm_loadu_si128(p as *const __m128i))),
                PixelKind::I16 => _mm512_cvtepi64_pd(_mm512_cvtepi16_epi64(_mm_loadu_si128(p as *const __m128i))),
                // Eight i32 are 256 bits: vcvtdq2pd converts them straight to f64, exactly.
                PixelKind::I32 => _mm512_cvtepi32_pd(_mm256_loadu_si256(p as *const __m256i)),
                PixelKind::F32 => _mm512_cvtps_pd(_mm256_loadu_ps(p as *const f32)),
                PixelKind::F64 => _mm512_loadu_pd(p as *const f64),
            }
        }
    }

    /// Picks the monomorphised pass for n and the weight.
    #[target_feature(enable = "avx512f,avx512dq,avx512vl")]
    pub(super) unsafe fn pair_dispatch<T: Pixel>(
        t: &QuadTables<'_>,
        top: &[T],
        bottom: &[T],
        next: [*const T; 2],
        w: Option<&[f64]>,
        s0: &mut [f64],
        s1: &mut [f64],
    ) {
        macro_rules! arms {
            ($($n:literal)*) => {
                match (t.n, w) {
                    $(($n, None) => pair::<T, $n, false>(t, top, bottom, next, &[], s0, s1),
                      ($n, Some(w)) => pair::<T, $n, true>(t, top, bottom, next, w, s0, s1),)*
                    _ => unreachable!("n is checked against MAX_N"),
                }
            };
        }
        unsafe { arms!(1 2 3 4 5 6 7 8 9 10 11) }
    }

    /// One chunk of eight quads, `[top right, top left, bottom right, bottom left]` (left
    /// sides in mirrored order), into the accumulators; `x` is the chunk's power table.
    /// (A function with the same target features, not a closure: closures do not inherit
    /// them, and were not inlined.)
    #[target_feature(enable = "avx512f,avx512dq,avx512vl")]
    #[inline]
    unsafe fn quad_chunk<const N: usize, const W: bool>(
        x: *const f64,
        [tr, tl, br, bl]: [__m512d; 4],
        wv: __m512d,
        a0: &mut [__m512d; MAX_N],
        a1: &mut [__m512d; MAX_N],
    ) {
        let (st, dt) = (_mm512_add_pd(tr, tl), _mm512_sub_pd(tr, tl));
        let (sb, db) = (_mm512_add_pd(br, bl), _mm512_sub_pd(br, bl));
        let weigh = |v: __m512d| if W { _mm512_mul_pd(v, wv) } else { v };
        // The power loops written out with literal indices (a macro, not `for p in 0..N`),
        // so that the accumulator arrays stay in registers.
        macro_rules! fmas {
            ($b0:ident, $b1:ident; $($p:literal)*) => {$(
                if $p < N {
                    // SAFETY: the caller passes a chunk of N powers of PAD lanes.
                    let xp = unsafe { _mm512_loadu_pd(x.add($p * PAD)) };
                    a0[$p] = _mm512_fmadd_pd(xp, $b0, a0[$p]);
                    if $p + 1 < N {
                        a1[$p] = _mm512_fmadd_pd(xp, $b1, a1[$p]);
                    }
                }
            )*};
        }
        // Even powers first, then odd ones, so that two folded vectors are live at a time.
        let (e0, e1) = (weigh(_mm512_add_pd(sb, st)), weigh(_mm512_sub_pd(sb, st))); // x even; y even, odd
        fmas!(e0, e1; 0 2 4 6 8 10);
        let (o0, o1) = (weigh(_mm512_add_pd(db, dt)), weigh(_mm512_sub_pd(db, dt))); // x odd
        fmas!(o0, o1; 1 3 5 7 9);
    }

    /// Lane i of the result is the sum of the lanes of v[i]: a transposing tree, 21 uops for
    /// eight sums where eight separate reductions take about 56.
    #[target_feature(enable = "avx512f,avx512dq,avx512vl")]
    #[inline]
    fn sum8(v: [__m512d; PAD]) -> __m512d {
        // Pairs: [a0+a1, b0+b1, a2+a3, b2+b3, ...].
        let pair = |a: __m512d, b: __m512d| _mm512_add_pd(_mm512_unpacklo_pd(a, b), _mm512_unpackhi_pd(a, b));
        let (p01, p23, p45, p67) = (pair(v[0], v[1]), pair(v[2], v[3]), pair(v[4], v[5]), pair(v[6], v[7]));
        // 128-bit lanes (0, 2) and (1, 3) of both, added: then (0, 2) and (1, 3) again.
        let half = |a: __m512d, b: __m512d| {
            _mm512_add_pd(_mm512_shuffle_f64x2::<0x88>(a, b), _mm512_shuffle_f64x2::<0xDD>(a, b))
        };
        half(half(p01, p23), half(p45, p67))
    }

    /// `t += a` for the accumulators in use (literal indices, as in quad_chunk).
    #[target_feature(enable = "avx512f,avx512dq,avx512vl")]
    #[inline]
    fn add_into<const N: usize>(
        t0: &mut [__m512d; MAX_N],
        t1: &mut [__m512d; MAX_N],
        a0: &[__m512d; MAX_N],
        a1: &[__m512d; MAX_N],
    ) {
        macro_rules! adds {
            ($($p:literal)*) => {$(
                if $p < N {
                    t0[$p] = _mm512_add_pd(t0[$p], a0[$p]);
                    t1[$p] = _mm512_add_pd(t1[$p], a1[$p]);
                }
            )*};
        }
        adds!(0 1 2 3 4 5 6 7 8 9 10);
    }

    /// `T_0[p]` (s0) and `T_1[p]` (s1) of one row pair; the bottom row is +η.
    #[target_feature(enable = "avx512f,avx512dq,avx512vl")]
    #[inline(never)]
    unsafe fn pair<T: Pixel, const N: usize, const W: bool>(
        t: &QuadTables<'_>,
        top: &[T],
        bottom: &[T],
        [nt, nb]: [*const T; 2],
        w: &[f64],
        s0: &mut [f64],
        s1: &mut [f64],
    ) {
        let f = &t.fold;
        // Four- and eight-byte pixels: the image is 1.2 or 2.5 MB at 640x480, more than L2,
        // and the hardware prefetcher alone left the pass waiting on memory (f64: 133 µs at
        // order 8 against 83 µs for uint8). Each chunk asks for the next pair's same columns.
        let prefetch = core::mem::size_of::<T>() >= 4;
        assert!(top.len() == f.width && bottom.len() == f.width && t.xipow.len() >= t.half_padded * N);
        assert!(!W || w.len() >= f.half);
        let zero = [_mm512_setzero_pd(); MAX_N];
        // Sums over blocks of CHUNK_BLOCK chunks, added into (t0, t1): at 4K a row holds 240
        // chunks, and one plain sum of them lost the correct rounding of the moments.
        let (mut t0, mut t1) = (zero, zero);
        let rev = _mm512_set_epi64(0, 1, 2, 3, 4, 5, 6, 7);
        let centre = f.centre_col().is_some();
        // Chunks whose eight folded columns have both sides in the image: straight loads.
        let full = f.both / PAD;
        let (tp, bp) = (top.as_ptr(), bottom.as_ptr());
        for b0 in (0..full).step_by(CHUNK_BLOCK) {
            let (mut a0, mut a1) = (zero, zero);
            for c in b0..(b0 + CHUNK_BLOCK).min(full) {
                let k0 = c * PAD;
                let (r, l) = (f.right0 + k0, (f.left0 - k0 as isize) as usize - (PAD - 1));
                if prefetch {
                    // SAFETY: prefetches never fault; the addresses are within the next rows.
                    unsafe {
                        for p in [nt.add(r), nt.add(l), nb.add(r), nb.add(l)] {
                            _mm_prefetch::<_MM_HINT_T0>(p as *const i8);
                        }
                    }
                }
                // SAFETY: r + 8 <= width and l >= 0 since k0 + 8 <= both.
                let (tr, br) = unsafe { (load8(tp.add(r)), load8(bp.add(r))) };
                let (tl, bl) = unsafe {
                    (
                        _mm512_permutexvar_pd(rev, load8(tp.add(l))),
                        _mm512_permutexvar_pd(rev, load8(bp.add(l))),
                    )
                };
                let wv = if W {
                    unsafe { _mm512_loadu_pd(w.as_ptr().add(k0)) }
                } else {
                    _mm512_setzero_pd()
                };
                unsafe {
                    quad_chunk::<N, W>(
                        t.xipow.as_ptr().add(c * N * PAD),
                        [tr, tl, br, bl],
                        wv,
                        &mut a0,
                        &mut a1,
                    )
                };
            }
            add_into::<N>(&mut t0, &mut t1, &a0, &a1);
        }
        // The horizontal sums, eight vectors at a time.
        let mut all = [_mm512_setzero_pd(); 2 * MAX_N];
        all[..N].copy_from_slice(&t0[..N]);
        all[N..2 * N].copy_from_slice(&t1[..N]);
        let mut sums = [0.0f64; 2 * MAX_N + PAD];
        for g in 0..(2 * N).div_ceil(PAD) {
            let v: [__m512d; PAD] =
                core::array::from_fn(|i| all.get(g * PAD + i).copied().unwrap_or(_mm512_setzero_pd()));
            // SAFETY: sums has room for every group of eight.
            unsafe { _mm512_storeu_pd(sums.as_mut_ptr().add(g * PAD), sum8(v)) };
        }
        s0[..N].copy_from_slice(&sums[..N]);
        s1[..N].copy_from_slice(&sums[N..2 * N]);
        s1[N - 1] = 0.0;
        // The rest (one side outside the image, or a partial chunk), column by column.
        #[allow(clippy::needless_range_loop)] // k is a folded column: w, xipow and both sides
        for k in full * PAD..f.half {
            let px = |row: &[T], c: Option<usize>| c.map_or(0.0, |c| row[c].to_f64());
            let left = if centre && k == 0 { None } else { f.left(k) };
            let (tr, tl) = (px(top, f.right(k)), px(top, left));
            let (br, bl) = (px(bottom, f.right(k)), px(bottom, left));
            let wk = if W { w[k] } else { 1.0 };
            let (st, dt, sb, db) = (tr + tl, tr - tl, br + bl, br - bl);
            let even = [(sb + st) * wk, (sb - st) * wk];
            let odd = [(db + dt) * wk, (db - dt) * wk];
            let x = &t.xipow[(k / PAD) * N * PAD + k % PAD..];
            for p in 0..N {
                let b = if p % 2 == 0 { even } else { odd };
                s0[p] += x[p * PAD] * b[0];
                if p + 1 < N {
                    s1[p] += x[p * PAD] * b[1];
                }
            }
        }
        if centre && full > 0 {
            // The loop took the centre column (ξ = 0, so only p = 0) as its own mirror: twice.
            let (c, wc) = (f.right0, if W { w[0] } else { 1.0 });
            let (tc, bc) = (top[c].to_f64() * wc, bottom[c].to_f64() * wc);
            s0[0] -= bc + tc;
            if N > 1 {
                s1[0] -= bc - tc;
            }
        }
    }
}
