//! The one pass over the pixels.
//!
//! The moments are a small matrix product, `m[p][q] = Σ_r y_r^q S_r[p]` with the per-row
//! power sums `S_r[p] = Σ_c x_c^p b_rc`, `b_rc = w(x_c, y_r) I(r, c)`. Per block of rows:
//! 1. load each row as f64, weight it, and fold it about the image centre: columns at ±ξ
//!    from the centre give `s = b(+ξ) + b(-ξ)` and `d = b(+ξ) - b(-ξ)`, so that
//!    `Σ_c ξ_c^p b_c` is `Σ ξ^p s` for even p and `Σ ξ^p d` for odd p: half the FMAs;
//! 2. the power sums from a precomputed table of powers of ξ, in a register-blocked
//!    micro-kernel (R rows x G powers of accumulators, like a GEMM kernel): on the machines
//!    we measured, one 512-bit load costs as much as two FMAs, so each loaded vector must
//!    feed several FMAs. Column tiles keep the tile's power table in L1;
//! 3. combine across rows, `m[p][q] += S_r[p] y_r^q`, in blocks of rows added with Kahan
//!    compensation, so that thousands of rows add no visible rounding.
//!
//! The engine then moves the moments from ξ back to x = ξ + x* (binomial theorem).
//! The SIMD width is chosen at run time by `pulp` (AVX-512, AVX2+FMA, or scalar), never by
//! `target-cpu=native`, so the wheel stays portable; `PHOTOMOMENTS_SIMD` caps it (crate::simd).

use crate::image::{ImageView, Pixel};
use pulp::{Simd, WithSimd};

/// Width of the padded column tables: a multiple of the widest SIMD vector (8 f64).
pub(crate) const PAD: usize = 8;

/// Rows per register block (the buffers always hold MAX_ROWS rows; a block uses R of them).
const MAX_ROWS: usize = 4;

/// Rows summed plainly before a compensated add (error ~ROW_BLOCK·eps per block).
const ROW_BLOCK: usize = 32;

/// Largest power group (accumulator columns) of the micro-kernel.
const MAX_G: usize = 9;

/// How columns pair up about the fold centre c*, the multiple of 1/2 nearest to u0.
///
/// Folded column k pairs `right(k) = right0 + k` and `left(k) = left0 - k`, whose abscissae
/// are ±ξ_k exactly (ξ_k = (right(k) - c*) / px); either side may fall outside the image
/// (then it counts as zero). When c* is a pixel column, k = 0 pairs it with itself.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fold {
    pub width: usize,
    pub right0: usize,
    pub left0: isize,
    /// Number of folded columns.
    pub half: usize,
    /// Folded columns 0..both have both sides inside the image.
    pub both: usize,
    /// Twice the fold centre, 2 c* (an integer).
    pub c2: i64,
    /// False for images narrower than MIN_FOLD_WIDTH: every column then stands alone on the
    /// right side at its own abscissa, and no shift back is needed. (Folding a 1- or 2-column
    /// image about a half-pixel next to u0 would make the shift lose digits at high orders.)
    pub folded: bool,
}

/// Narrower images are not folded.
pub(crate) const MIN_FOLD_WIDTH: usize = 8;

impl Fold {
    pub fn new(width: usize, u0: f64) -> Fold {
        if width < MIN_FOLD_WIDTH {
            return Fold {
                width,
                right0: 0,
                left0: -1,
                half: width,
                both: 0,
                c2: 0,
                folded: false,
            };
        }
        let c2 = ((2.0 * u0).round().clamp(-1.0, 2.0 * width as f64 - 1.0)) as i64;
        let (right0, left0) = if c2 % 2 == 0 {
            (c2 / 2, c2 / 2)
        } else {
            ((c2 + 1) / 2, (c2 - 1) / 2)
        };
        let (right0, left0) = (right0 as usize, left0 as isize);
        let right_len = width - right0;
        let left_len = (left0 + 1) as usize;
        Fold {
            width,
            right0,
            left0,
            half: right_len.max(left_len),
            both: right_len.min(left_len),
            c2,
            folded: true,
        }
    }

    /// The pixel column at the fold centre, if c* is one.
    pub fn centre_col(&self) -> Option<usize> {
        (self.folded && self.c2 % 2 == 0).then_some((self.c2 / 2) as usize)
    }

    #[inline(always)]
    pub fn right(&self, k: usize) -> Option<usize> {
        let c = self.right0 + k;
        (c < self.width).then_some(c)
    }

    #[inline(always)]
    pub fn left(&self, k: usize) -> Option<usize> {
        let c = self.left0 - k as isize;
        (c >= 0).then_some(c as usize)
    }
}

/// One image row's weights in folded order (k = 0..half), or none (uniform weight).
#[derive(Clone, Copy)]
pub(crate) enum FoldedRow<'a> {
    Uniform,
    /// w(right(k)) = w(left(k)): one weight per folded column.
    Symmetric(&'a [f64]),
    /// w(right(k)) and w(left(k)), zero where the side is outside the image.
    Asymmetric(&'a [f64], &'a [f64]),
}

/// What the kernel needs from the engine: tables that depend only on camera, order and weight.
pub(crate) struct Tables<'a> {
    /// Number of powers, order + 1.
    pub n: usize,
    pub fold: Fold,
    /// `fold.half` padded to PAD.
    pub half_padded: usize,
    /// Powers of ξ_k interleaved by chunks of PAD folded columns, so that the n powers of one
    /// chunk are contiguous: `xipow[(chunk * n + p) * PAD + lane] = ξ_k^p`,
    /// k = chunk * PAD + lane, zero in the padding.
    pub xipow: &'a [f64],
    /// `ypow[r * n + q] = y_r^q`.
    pub ypow: &'a [f64],
    /// The weights of image row r in folded order.
    pub weight_row: &'a (dyn Fn(usize) -> FoldedRow<'a> + Sync),
}

struct MomentsOp<'a, 'b, T> {
    t: &'b Tables<'a>,
    img: ImageView<'b, T>,
    out: &'b mut [f64],
}

/// Raw moments of `img` in centred abscissae ξ (un-scaled by dA) into `out`
/// (n * n, `out[p * n + q]`, zero where p + q >= n).
pub(crate) fn raw_moments<T: Pixel>(t: &Tables<'_>, img: ImageView<'_, T>, out: &mut [f64]) {
    debug_assert_eq!(out.len(), t.n * t.n);
    crate::simd::arch().dispatch(MomentsOp { t, img, out });
}

/// Name of the SIMD level the kernels run at: the CPU's best, or `PHOTOMOMENTS_SIMD`'s cap
/// (see [`crate::simd`]).
pub fn simd_level() -> &'static str {
    crate::simd::level().name()
}

/// (vector registers, largest power group) by vector width: 32 registers with AVX-512, 16
/// with AVX2 and NEON.
fn register_plan(lanes: usize) -> (usize, usize) {
    if lanes >= 8 {
        (32, MAX_G)
    } else {
        (16, 4)
    }
}

/// Powers per sweep and rows per block. A block holds R·G accumulators, 2R row vectors
/// (s and d) and one power vector in registers. Groups after the first start at even
/// powers, so that the parity of each power (which selects s or d) is known at compile time.
fn block_plan(n: usize, lanes: usize) -> (usize, usize) {
    let (regs, gmax) = register_plan(lanes);
    let gsize = if n <= gmax {
        n
    } else {
        let even = gmax & !1;
        let groups = n.div_ceil(even);
        n.div_ceil(groups).next_multiple_of(2)
    };
    let rows = ((regs - 2) / (gsize + 2)).clamp(1, MAX_ROWS);
    (gsize, rows)
}

/// Folded chunks per tile: the tile's power table (n * PAD f64 per chunk) takes about a third
/// of a 48 KiB L1 data cache, leaving room for the row buffers.
fn tile_chunks(n: usize) -> usize {
    (2048 / (n * PAD)).max(1)
}

impl<T: Pixel> WithSimd for MomentsOp<'_, '_, T> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let t = self.t;
        let n = t.n;
        let rows = self.img.rows();
        let chunks = t.half_padded / PAD;
        let tile = tile_chunks(n);
        let (gsize, r_block) = block_plan(n, S::F64_LANES);

        // Per row of a block: the folded sums s = b_right + b_left and differences
        // d = b_right - b_left (b = w I), zero-padded; rows past the image end stay zero.
        let tile_len = tile * PAD;
        let mut bufs = vec![0.0f64; MAX_ROWS * 2 * tile_len];
        let mut part = [[0.0f64; MAX_G]; MAX_ROWS];
        // Per-row power sums S[r * n + p] in ξ, accumulated tile by tile.
        let mut sums = vec![0.0f64; rows * n];

        for t0 in (0..chunks).step_by(tile) {
            let t1 = (t0 + tile).min(chunks);
            let (k0, k1) = (t0 * PAD, (t1 * PAD).min(t.fold.half));
            let len = (t1 - t0) * PAD;
            let xt = &t.xipow[t0 * n * PAD..t1 * n * PAD];
            for r0 in (0..rows).step_by(r_block) {
                let rb = r_block.min(rows - r0);
                for j in 0..r_block {
                    let (sb, db) = bufs[j * 2 * tile_len..(j + 1) * 2 * tile_len].split_at_mut(tile_len);
                    if j < rb {
                        let r = r0 + j;
                        load_folded(
                            &self.img,
                            r,
                            (t.weight_row)(r),
                            &t.fold,
                            k0,
                            &mut sb[..k1 - k0],
                            &mut db[..k1 - k0],
                        );
                        sb[k1 - k0..len].iter_mut().for_each(|v| *v = 0.0);
                        db[k1 - k0..len].iter_mut().for_each(|v| *v = 0.0);
                    } else {
                        sb[..len].iter_mut().for_each(|v| *v = 0.0);
                        db[..len].iter_mut().for_each(|v| *v = 0.0);
                    }
                }
                let mut p0 = 0;
                while p0 < n {
                    let g = gsize.min(n - p0);
                    block_dispatch(simd, r_block, g, xt, n, p0, &bufs, tile_len, len, &mut part);
                    for j in 0..rb {
                        let s = &mut sums[(r0 + j) * n + p0..(r0 + j) * n + p0 + g];
                        for (s, v) in s.iter_mut().zip(&part[j][..g]) {
                            *s += v;
                        }
                    }
                    p0 += g;
                }
            }
        }

        // m[p][q] = Σ_r S_r[p] y_r^q: plain sums over blocks of ROW_BLOCK rows, Kahan-
        // compensated across blocks, so that thousands of rows add no visible rounding.
        let mut acc = vec![0.0f64; n * n]; // q-major: acc[q * n + p]
        let mut comp = vec![0.0f64; n * n];
        let mut blk = vec![0.0f64; n * n];
        for r0 in (0..rows).step_by(ROW_BLOCK) {
            blk.iter_mut().for_each(|v| *v = 0.0);
            for r in r0..(r0 + ROW_BLOCK).min(rows) {
                let s = &sums[r * n..(r + 1) * n];
                let yr = &t.ypow[r * n..(r + 1) * n];
                for (q, &yq) in yr.iter().enumerate() {
                    for (b, &sp) in blk[q * n..q * n + n - q].iter_mut().zip(s) {
                        *b += sp * yq;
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
        let out = self.out;
        for p in 0..n {
            for q in 0..n {
                out[p * n + q] = if p + q < n { acc[q * n + p] } else { 0.0 };
            }
        }
    }
}

/// Folded columns k0..k0 + s.len() of row r: `s = b_right + b_left`, `d = b_right - b_left`
/// with `b = w I` as f64 (a side outside the image counts as 0).
#[inline(always)]
fn load_folded<T: Pixel>(
    img: &ImageView<'_, T>,
    r: usize,
    w: FoldedRow<'_>,
    fold: &Fold,
    k0: usize,
    s: &mut [f64],
    d: &mut [f64],
) {
    let len = s.len();
    // Folded columns k0..k0 + blocks * PAD have both sides inside the image: vectorized.
    let blocks = match img.row_slice(r) {
        Some(_) => fold.both.saturating_sub(k0).min(len) / PAD,
        None => 0,
    };
    if let Some(row) = img.row_slice(r).filter(|_| blocks > 0) {
        let n8 = blocks * PAD;
        let r0 = fold.right0 + k0;
        // One past left(k0).
        let l_hi = (fold.left0 - k0 as isize) as usize + 1;
        // Fixed-size blocks of 8 so that the conversion, the weighting and the reversal of
        // the left block vectorize; rchunks_exact walks the left side outwards.
        let right = row[r0..r0 + n8].chunks_exact(PAD);
        let left = row[l_hi - n8..l_hi].rchunks_exact(PAD);
        let outs = s[..n8].chunks_exact_mut(PAD).zip(d[..n8].chunks_exact_mut(PAD));
        match w {
            FoldedRow::Uniform => {
                for (((so, dout), ri), li) in outs.zip(right).zip(left) {
                    let br: [f64; PAD] = core::array::from_fn(|l| ri[l].to_f64());
                    let bl: [f64; PAD] = core::array::from_fn(|l| li[PAD - 1 - l].to_f64());
                    fold8(&br, &bl, so, dout);
                }
            }
            FoldedRow::Symmetric(wf) => {
                for ((((so, dout), ri), li), wk) in outs.zip(right).zip(left).zip(wf[k0..k0 + n8].chunks_exact(PAD)) {
                    let wk: &[f64; PAD] = wk.try_into().unwrap();
                    let br: [f64; PAD] = core::array::from_fn(|l| ri[l].to_f64() * wk[l]);
                    let bl: [f64; PAD] = core::array::from_fn(|l| li[PAD - 1 - l].to_f64() * wk[l]);
                    fold8(&br, &bl, so, dout);
                }
            }
            FoldedRow::Asymmetric(wr, wl) => {
                let ws = wr[k0..k0 + n8].chunks_exact(PAD).zip(wl[k0..k0 + n8].chunks_exact(PAD));
                for ((((so, dout), ri), li), (wrk, wlk)) in outs.zip(right).zip(left).zip(ws) {
                    let br: [f64; PAD] = core::array::from_fn(|l| ri[l].to_f64() * wrk[l]);
                    let bl: [f64; PAD] = core::array::from_fn(|l| li[PAD - 1 - l].to_f64() * wlk[l]);
                    fold8(&br, &bl, so, dout);
                }
            }
        }
    }
    // The rest (one side missing, a partial block, or a strided row), one at a time.
    for i in blocks * PAD..len {
        let k = k0 + i;
        let ir = fold.right(k).map_or(0.0, |c| img.get(r, c).to_f64());
        let il = fold.left(k).map_or(0.0, |c| img.get(r, c).to_f64());
        let (br, bl) = match w {
            FoldedRow::Uniform => (ir, il),
            FoldedRow::Symmetric(wf) => (ir * wf[k], il * wf[k]),
            FoldedRow::Asymmetric(wr, wl) => (ir * wr[k], il * wl[k]),
        };
        s[i] = br + bl;
        d[i] = br - bl;
    }
    // A fold centre on a pixel column: folded column 0 is that column alone (ξ = 0).
    if let (Some(c), 0, true) = (fold.centre_col(), k0, len > 0) {
        let wc = match w {
            FoldedRow::Uniform => 1.0,
            FoldedRow::Symmetric(wf) => wf[0],
            FoldedRow::Asymmetric(wr, _) => wr[0],
        };
        s[0] = img.get(r, c).to_f64() * wc;
        d[0] = 0.0;
    }
}

/// `s = br + bl`, `d = br - bl`.
#[inline(always)]
fn fold8(br: &[f64; PAD], bl: &[f64; PAD], s: &mut [f64], d: &mut [f64]) {
    let s: &mut [f64; PAD] = s.try_into().unwrap();
    let d: &mut [f64; PAD] = d.try_into().unwrap();
    for l in 0..PAD {
        s[l] = br[l] + bl[l];
        d[l] = br[l] - bl[l];
    }
}

/// Picks the monomorphised micro-kernel for R rows and G powers.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn block_dispatch<S: Simd>(
    simd: S,
    r: usize,
    g: usize,
    xt: &[f64],
    n: usize,
    p0: usize,
    bufs: &[f64],
    tile_len: usize,
    len: usize,
    part: &mut [[f64; MAX_G]; MAX_ROWS],
) {
    macro_rules! arms {
        ($(($r:literal, $g:literal))*) => {
            match (r, g) {
                $(($r, $g) => block::<S, $r, $g>(simd, xt, n, p0, bufs, tile_len, len, part),)*
                _ => unreachable!("R is clamped to 1..=MAX_ROWS and G to 1..=MAX_G"),
            }
        };
    }
    // Every R in 1..=MAX_ROWS and G in 1..=MAX_G: whatever the plan picks is covered.
    // (Braces, so that rustfmt leaves the 4 x 9 table as it is.)
    arms! {
        (1, 1) (1, 2) (1, 3) (1, 4) (1, 5) (1, 6) (1, 7) (1, 8) (1, 9)
        (2, 1) (2, 2) (2, 3) (2, 4) (2, 5) (2, 6) (2, 7) (2, 8) (2, 9)
        (3, 1) (3, 2) (3, 3) (3, 4) (3, 5) (3, 6) (3, 7) (3, 8) (3, 9)
        (4, 1) (4, 2) (4, 3) (4, 4) (4, 5) (4, 6) (4, 7) (4, 8) (4, 9)
    }
}

/// The micro-kernel: `part[j][k] = Σ_k' ξ_k'^(p0 + k) (s or d)_jk'` over the folded chunks of
/// a tile, for R rows and G powers: even powers take the sums s, odd powers the differences
/// d (p0 is even). R·G accumulators stay in registers; each loaded vector feeds R or G/2 FMAs.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn block<S: Simd, const R: usize, const G: usize>(
    simd: S,
    xt: &[f64],
    n: usize,
    p0: usize,
    bufs: &[f64],
    tile_len: usize,
    len: usize,
    part: &mut [[f64; MAX_G]; MAX_ROWS],
) {
    let chunks = len / PAD;
    assert!(
        len.is_multiple_of(PAD)
            && len <= tile_len
            && xt.len() >= chunks * n * PAD
            && p0.is_multiple_of(2)
            && p0 + G <= n
            && bufs.len() >= R * 2 * tile_len
    );
    let per_chunk = PAD / S::F64_LANES; // vectors per chunk: 1 (AVX-512), 2 (AVX2), 8 (scalar)
    let (xv, _) = S::as_simd_f64s(xt);
    let sv: [&[S::f64s]; R] =
        core::array::from_fn(|j| S::as_simd_f64s(&bufs[2 * j * tile_len..2 * j * tile_len + len]).0);
    let dv: [&[S::f64s]; R] =
        core::array::from_fn(|j| S::as_simd_f64s(&bufs[(2 * j + 1) * tile_len..(2 * j + 1) * tile_len + len]).0);
    let stride = n * per_chunk;
    let mut acc = [[simd.splat_f64s(0.0); G]; R];
    for i in 0..chunks {
        for h in 0..per_chunk {
            let v = i * per_chunk + h;
            // SAFETY: v < chunks * per_chunk, the length of every row slice; xv holds at
            // least chunks * n * per_chunk vectors (asserted above).
            let s: [S::f64s; R] = core::array::from_fn(|j| unsafe { *sv[j].get_unchecked(v) });
            let d: [S::f64s; R] = core::array::from_fn(|j| unsafe { *dv[j].get_unchecked(v) });
            let base = i * stride + p0 * per_chunk + h;
            for k in 0..G {
                let x = unsafe { *xv.get_unchecked(base + k * per_chunk) };
                let b = if k % 2 == 0 { &s } else { &d };
                for (acc_j, &b_j) in acc.iter_mut().zip(b) {
                    acc_j[k] = simd.mul_add_f64s(x, b_j, acc_j[k]);
                }
            }
        }
    }
    for j in 0..R {
        for k in 0..G {
            part[j][k] = simd.reduce_sum_f64s(acc[j][k]);
        }
    }
}
