//! The one pass over the pixels.
//!
//! The moments are a small matrix product, `m[p][q] = Σ_r y_r^q S_r[p]` with the per-row
//! power sums `S_r[p] = Σ_c x_c^p b_rc`, `b_rc = w(x_c, y_r) I(r, c)`. So, per image row:
//! 1. load the row as f64 and multiply by the weight (`b_rc`);
//! 2. `S_r[p]` for p = 0..=order from a precomputed table of column powers: one fused
//!    multiply-add per pixel and power, SIMD across columns;
//! 3. combine across rows, `m[p][q] += S_r[p] y_r^q` for p + q <= order, Kahan-compensated so
//!    that thousands of rows add no visible rounding.
//!
//! Step 2 is the hot loop, ~(order + 1) FMAs per pixel. On the machines we measured it is
//! bound by L1 load bandwidth, not by FMAs, when each FMA loads its power from the table. So
//! it is register-blocked like a GEMM micro-kernel: R rows x G powers of accumulators stay
//! in registers, and each loaded vector (R row vectors, G power vectors) feeds R·G FMAs.
//! Columns are processed in tiles so that the tile's slice of the power table stays in L1
//! while all rows stream by.
//!
//! The SIMD width is chosen at run time by `pulp` (AVX-512, AVX2+FMA, or scalar), never by
//! `target-cpu=native`, so the wheel stays portable.

use crate::image::{ImageView, Pixel};
use pulp::{Arch, Simd, WithSimd};

/// Width of the padded column tables: a multiple of the widest SIMD vector (8 f64).
pub(crate) const PAD: usize = 8;

/// Accumulator registers given up to the in-place pixel conversion.
const DIRECT_REGS: usize = 10;

/// Rows per register block (the buffers always hold MAX_ROWS rows; a block uses R of them).
const MAX_ROWS: usize = 4;

/// What the kernel needs from the engine: tables that depend only on camera, order and weight.
pub(crate) struct Tables<'a> {
    /// Number of powers, order + 1.
    pub n: usize,
    /// Image width and padded width (multiple of PAD).
    pub width: usize,
    pub wp: usize,
    /// Column powers interleaved by chunks of PAD columns, so that the n powers of one chunk
    /// are contiguous: `xpow[(chunk * n + p) * PAD + lane] = x_c^p`, c = chunk * PAD + lane,
    /// zero in the padding. One base pointer and constant offsets per chunk.
    pub xpow: &'a [f64],
    /// `ypow[r * n + q] = y_r^q`.
    pub ypow: &'a [f64],
    /// Distinct weight rows (row-major, `width` each) and, per image row, which of them it
    /// uses; None for the uniform weight.
    pub weight: Option<(&'a [f64], &'a [usize])>,
}

struct MomentsOp<'a, 'b, T> {
    t: &'b Tables<'a>,
    img: ImageView<'b, T>,
    out: &'b mut [f64],
}

/// Raw (un-scaled by dA) moments of `img` into `out` (n * n, `out[p * n + q]`).
pub(crate) fn raw_moments<T: Pixel>(t: &Tables<'_>, img: ImageView<'_, T>, out: &mut [f64]) {
    debug_assert_eq!(out.len(), t.n * t.n);
    Arch::new().dispatch(MomentsOp { t, img, out });
}

/// Name of the SIMD instruction set the kernel dispatches to on this CPU.
pub fn simd_level() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    {
        match Arch::new() {
            #[allow(unreachable_patterns)]
            Arch::V4(_) => "avx512",
            Arch::V3(_) => "avx2+fma",
            _ => "scalar",
        }
    }
    #[cfg(target_arch = "aarch64")]
    {
        "neon"
    }
    #[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
    {
        "scalar"
    }
}

/// Register budget for accumulators and the largest power group, by vector width:
/// 32 vector registers with AVX-512, 16 with AVX2 and NEON.
fn register_plan(lanes: usize) -> (usize, usize) {
    if lanes >= 8 {
        (28, 9)
    } else {
        (12, 6)
    }
}

/// Chunks of PAD columns per tile: the tile's power table (n * PAD f64 per chunk) stays
/// within about half of a 48 KiB L1 data cache.
fn tile_chunks(n: usize) -> usize {
    (3072 / (n * PAD)).max(1)
}

impl<T: Pixel> WithSimd for MomentsOp<'_, '_, T> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let t = self.t;
        let (n, width) = (t.n, t.width);
        let rows = self.img.rows();
        let chunks = t.wp / PAD;
        let tile = tile_chunks(n);
        let (budget, gmax) = register_plan(S::F64_LANES);
        // Split the n powers into near-equal groups of at most gmax.
        let ngroups = n.div_ceil(gmax);
        let gsize = n.div_ceil(ngroups);
        // Reading pixels in place costs registers for the conversion: a smaller block then.
        let direct_ok = ngroups == 1 && self.img.row_slice(0).is_some();
        let budget = if direct_ok { budget - DIRECT_REGS } else { budget };
        let r_block = (budget / gsize).clamp(1, MAX_ROWS);

        // Row buffers; rows past the image end stay zero, so a partial block costs nothing
        // special. The padding past the last column stays zero too.
        let tile_len = tile * PAD;
        let mut bufs = vec![0.0f64; MAX_ROWS * tile_len];
        let mut part = [[0.0f64; 9]; MAX_ROWS];
        // Per-row power sums S[r * n + p], accumulated tile by tile.
        let mut sums = vec![0.0f64; rows * n];

        for t0 in (0..chunks).step_by(tile) {
            let t1 = (t0 + tile).min(chunks);
            let (c0, c1) = (t0 * PAD, (t1 * PAD).min(width));
            let len = (t1 - t0) * PAD;
            let xt = &t.xpow[t0 * n * PAD..t1 * n * PAD];
            // Chunks that lie wholly inside the image are read straight from the pixels when
            // rows are contiguous and one sweep covers all powers; the rest goes through the
            // zero-padded f64 row buffers.
            let full = (c1 - c0) / PAD;
            for r0 in (0..rows).step_by(r_block) {
                let rb = r_block.min(rows - r0);
                let direct = direct_ok && rb == r_block && full > 0;
                let first_buffered = if direct { full } else { 0 };
                if first_buffered < t1 - t0 {
                    let from = c0 + first_buffered * PAD;
                    for j in 0..r_block {
                        let b = &mut bufs[j * tile_len..j * tile_len + len];
                        b.iter_mut().for_each(|v| *v = 0.0);
                        if j < rb {
                            let r = r0 + j;
                            let w = t.weight.map(|(w, idx)| &w[idx[r] * width + from..idx[r] * width + c1]);
                            let off = from - c0;
                            load_row(&self.img, r, from, w, &mut b[off..off + (c1 - from)]);
                        }
                    }
                }
                let mut p0 = 0;
                while p0 < n {
                    let g = gsize.min(n - p0);
                    part.iter_mut().for_each(|p| p.iter_mut().for_each(|v| *v = 0.0));
                    if direct {
                        let src = Direct {
                            px: core::array::from_fn(|j| {
                                let row = self.img.row_slice(r0 + j.min(rb - 1)).expect("checked contiguous");
                                &row[c0..c0 + full * PAD]
                            }),
                            w: t.weight.map(|(w, idx)| {
                                core::array::from_fn(|j| {
                                    let u = idx[r0 + j.min(rb - 1)];
                                    &w[u * width + c0..u * width + c0 + full * PAD]
                                })
                            }),
                        };
                        block_dispatch(simd, r_block, g, xt, n, p0, &src, 0, full, &mut part);
                    }
                    if first_buffered < t1 - t0 {
                        let src = Buffered { bufs: &bufs, tile_len };
                        block_dispatch(simd, r_block, g, xt, n, p0, &src, first_buffered, t1 - t0, &mut part);
                    }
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

        // m[p][q] = Σ_r S_r[p] y_r^q, Kahan-compensated across rows. Accumulated q-major
        // (acc[q * n + p], contiguous in p) so that the compensated update vectorizes.
        let mut acc = vec![0.0f64; n * n];
        let mut comp = vec![0.0f64; n * n];
        for r in 0..rows {
            let s = &sums[r * n..(r + 1) * n];
            let yr = &t.ypow[r * n..(r + 1) * n];
            for (q, &yq) in yr.iter().enumerate() {
                let (a, c) = (&mut acc[q * n..q * n + n - q], &mut comp[q * n..q * n + n - q]);
                for ((a, c), &sp) in a.iter_mut().zip(c.iter_mut()).zip(s) {
                    let y = sp * yq - *c;
                    let sum = *a + y;
                    *c = (sum - *a) - y;
                    *a = sum;
                }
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

/// `buf[c - c0] = w[c - c0] * I(r, c)` for c in c0..c0 + buf.len() (or `I(r, c)` for the
/// uniform weight), as f64.
#[inline(always)]
fn load_row<T: Pixel>(img: &ImageView<'_, T>, r: usize, c0: usize, w: Option<&[f64]>, buf: &mut [f64]) {
    let c1 = c0 + buf.len();
    match (img.row_slice(r), w) {
        (Some(row), Some(w)) => {
            for ((b, &i), &wc) in buf.iter_mut().zip(&row[c0..c1]).zip(w) {
                *b = i.to_f64() * wc;
            }
        }
        (Some(row), None) => {
            for (b, &i) in buf.iter_mut().zip(&row[c0..c1]) {
                *b = i.to_f64();
            }
        }
        (None, Some(w)) => {
            for (c, (b, &wc)) in buf.iter_mut().zip(w).enumerate() {
                *b = img.get(r, c0 + c).to_f64() * wc;
            }
        }
        (None, None) => {
            for (c, b) in buf.iter_mut().enumerate() {
                *b = img.get(r, c0 + c).to_f64();
            }
        }
    }
}

/// Where the micro-kernel reads its R rows of weighted pixels, one SIMD vector at a time.
trait RowSource<S: Simd> {
    /// Lanes `off..off + S::F64_LANES` (tile-relative column) of row `j` of the block, as
    /// `w * I` in f64. `off + S::F64_LANES` never exceeds the range given to the kernel.
    fn get(&self, j: usize, off: usize) -> S::f64s;
}

/// Zero-padded f64 buffers, `MAX_ROWS` rows of `tile_len`, already weighted.
struct Buffered<'a> {
    bufs: &'a [f64],
    tile_len: usize,
}

impl<S: Simd> RowSource<S> for Buffered<'_> {
    #[inline(always)]
    fn get(&self, j: usize, off: usize) -> S::f64s {
        let start = j * self.tile_len + off;
        S::as_simd_f64s(&self.bufs[start..start + S::F64_LANES]).0[0]
    }
}

/// Pixels read in place (contiguous rows), converted and weighted as they are loaded: no
/// store and reload through a buffer.
struct Direct<'a, T> {
    px: [&'a [T]; MAX_ROWS],
    w: Option<[&'a [f64]; MAX_ROWS]>,
}

impl<S: Simd, T: Pixel> RowSource<S> for Direct<'_, T> {
    #[inline(always)]
    fn get(&self, j: usize, off: usize) -> S::f64s {
        let mut v = [0.0f64; PAD];
        let px = &self.px[j][off..off + S::F64_LANES];
        for (d, s) in v.iter_mut().zip(px) {
            *d = s.to_f64();
        }
        if let Some(w) = &self.w {
            for (d, s) in v.iter_mut().zip(&w[j][off..off + S::F64_LANES]) {
                *d *= s;
            }
        }
        S::as_simd_f64s(&v[..S::F64_LANES]).0[0]
    }
}

/// Picks the monomorphised micro-kernel for R rows and G powers.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn block_dispatch<S: Simd, Src: RowSource<S>>(
    simd: S,
    r: usize,
    g: usize,
    xt: &[f64],
    n: usize,
    p0: usize,
    src: &Src,
    i0: usize,
    i1: usize,
    part: &mut [[f64; 9]; MAX_ROWS],
) {
    macro_rules! arms {
        ($(($r:literal, $g:literal))*) => {
            match (r, g) {
                $(($r, $g) => block::<S, Src, $r, $g>(simd, xt, n, p0, src, i0, i1, part),)*
                _ => unreachable!("R is clamped to 1..=MAX_ROWS and G to 1..=9"),
            }
        };
    }
    // Every R in 1..=MAX_ROWS and G in 1..=9: whatever the register plan picks is covered.
    arms!(
        (1, 1) (1, 2) (1, 3) (1, 4) (1, 5) (1, 6) (1, 7) (1, 8) (1, 9)
        (2, 1) (2, 2) (2, 3) (2, 4) (2, 5) (2, 6) (2, 7) (2, 8) (2, 9)
        (3, 1) (3, 2) (3, 3) (3, 4) (3, 5) (3, 6) (3, 7) (3, 8) (3, 9)
        (4, 1) (4, 2) (4, 3) (4, 4) (4, 5) (4, 6) (4, 7) (4, 8) (4, 9)
    );
}

/// The micro-kernel: `part[j][k] += Σ_c x_c^(p0 + k) b_jc` over tile chunks i0..i1, for R
/// rows and G powers, with R·G accumulators in registers; each loaded vector feeds R or G FMAs.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn block<S: Simd, Src: RowSource<S>, const R: usize, const G: usize>(
    simd: S,
    xt: &[f64],
    n: usize,
    p0: usize,
    src: &Src,
    i0: usize,
    i1: usize,
    part: &mut [[f64; 9]; MAX_ROWS],
) {
    assert!(xt.len() >= i1 * n * PAD && p0 + G <= n && R <= MAX_ROWS && G <= 9);
    let per_chunk = PAD / S::F64_LANES; // vectors per chunk: 1 (AVX-512), 2 (AVX2), 8 (scalar)
    let (xv, _) = S::as_simd_f64s(xt);
    let stride = n * per_chunk;
    let mut acc = [[simd.splat_f64s(0.0); G]; R];
    for i in i0..i1 {
        for h in 0..per_chunk {
            let off = i * PAD + h * S::F64_LANES;
            let b: [S::f64s; R] = core::array::from_fn(|j| src.get(j, off));
            let base = i * stride + p0 * per_chunk + h;
            for k in 0..G {
                // SAFETY: i < i1 and h < per_chunk, and xv holds at least i1 * n * per_chunk
                // vectors (asserted above).
                let x = unsafe { *xv.get_unchecked(base + k * per_chunk) };
                for j in 0..R {
                    acc[j][k] = simd.mul_add_f64s(x, b[j], acc[j][k]);
                }
            }
        }
    }
    for j in 0..R {
        for k in 0..G {
            part[j][k] += simd.reduce_sum_f64s(acc[j][k]);
        }
    }
}
