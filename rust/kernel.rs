//! The one pass over the pixels.
//!
//! For each image row `r` (normalized ordinate `y_r`):
//! 1. load the row as f64 and multiply by the weight: `b_c = w(x_c, y_r) I(r, c)`;
//! 2. per-row power sums `S_r[p] = Σ_c x_c^p b_c`, p = 0..=order, from a precomputed table of
//!    column powers: one fused multiply-add per pixel and power, SIMD across columns;
//! 3. combine across rows: `m[p][q] += S_r[p] y_r^q` for p + q <= order, with Kahan
//!    compensation so that thousands of rows add no visible rounding.
//!
//! Step 2 is ~(order + 1) FMAs per pixel, all independent, so it runs near the FMA throughput
//! of the core. The SIMD width is chosen at run time by `pulp` (AVX-512, AVX2+FMA, or scalar),
//! so the wheel stays portable.

use crate::image::{ImageView, Pixel};
use pulp::{Arch, Simd, WithSimd};

/// Powers handled by one sweep over the row buffer: as many accumulators as fit in registers.
const GROUP: usize = 16;

/// Width of the padded column tables: a multiple of the widest SIMD vector (8 f64).
pub(crate) const PAD: usize = 8;

/// What the kernel needs from the engine: tables that depend only on camera, order and weight.
pub(crate) struct Tables<'a> {
    /// Number of powers, order + 1.
    pub n: usize,
    /// Image width and padded width (multiple of PAD).
    pub width: usize,
    pub wp: usize,
    /// `xpow[p * wp + c] = x_c^p`, zero in the padding.
    pub xpow: &'a [f64],
    /// `ypow[r * n + q] = y_r^q`.
    pub ypow: &'a [f64],
    /// Row-major weight map (height * width), or None for the uniform weight.
    pub weight: Option<&'a [f64]>,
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

impl<T: Pixel> WithSimd for MomentsOp<'_, '_, T> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let t = self.t;
        let (n, width, wp) = (t.n, t.width, t.wp);
        let mut buf = vec![0.0f64; wp]; // the padding stays zero
        let mut s = vec![0.0f64; n];
        let out = self.out;
        out.iter_mut().for_each(|v| *v = 0.0);
        let mut comp = vec![0.0f64; n * n];

        for r in 0..self.img.rows() {
            load_row(&self.img, r, t.weight.map(|w| &w[r * width..(r + 1) * width]), &mut buf[..width]);
            row_power_sums(simd, n, t.xpow, wp, &buf, &mut s);
            let yr = &t.ypow[r * n..(r + 1) * n];
            for (q, &yq) in yr.iter().enumerate() {
                for p in 0..n - q {
                    // Kahan summation across rows.
                    let k = p * n + q;
                    let y = s[p] * yq - comp[k];
                    let sum = out[k] + y;
                    comp[k] = (sum - out[k]) - y;
                    out[k] = sum;
                }
            }
        }
    }
}

/// `buf[c] = w[c] * I(r, c)` (or `I(r, c)` for the uniform weight), as f64.
#[inline(always)]
fn load_row<T: Pixel>(img: &ImageView<'_, T>, r: usize, w: Option<&[f64]>, buf: &mut [f64]) {
    match (img.row_slice(r), w) {
        (Some(row), Some(w)) => {
            for ((b, &i), &wc) in buf.iter_mut().zip(row).zip(w) {
                *b = i.to_f64() * wc;
            }
        }
        (Some(row), None) => {
            for (b, &i) in buf.iter_mut().zip(row) {
                *b = i.to_f64();
            }
        }
        (None, Some(w)) => {
            for (c, (b, &wc)) in buf.iter_mut().zip(w).enumerate() {
                *b = img.get(r, c).to_f64() * wc;
            }
        }
        (None, None) => {
            for (c, b) in buf.iter_mut().enumerate() {
                *b = img.get(r, c).to_f64();
            }
        }
    }
}

/// `s[p] = Σ_c xpow[p][c] * buf[c]` for p < n, sweeping the (cache-resident) row buffer once
/// per group of GROUP powers.
#[inline(always)]
fn row_power_sums<S: Simd>(simd: S, n: usize, xpow: &[f64], wp: usize, buf: &[f64], s: &mut [f64]) {
    let mut p0 = 0;
    while p0 < n {
        let g = (n - p0).min(GROUP);
        let x = &xpow[p0 * wp..(p0 + g) * wp];
        let out = &mut s[p0..p0 + g];
        macro_rules! dispatch {
            ($($g:literal)*) => {
                match g {
                    $($g => group::<S, $g>(simd, x, wp, buf, out),)*
                    _ => unreachable!("group size is 1..=GROUP"),
                }
            };
        }
        dispatch!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16);
        p0 += g;
    }
}

/// G power sums at once: G independent accumulators, one FMA per pixel and power.
#[inline(always)]
fn group<S: Simd, const G: usize>(simd: S, x: &[f64], wp: usize, buf: &[f64], out: &mut [f64]) {
    assert!(x.len() == G * wp && buf.len() == wp && out.len() == G && wp % PAD == 0);
    let (bv, btail) = S::as_simd_f64s(buf);
    debug_assert!(btail.is_empty());
    let rows: [&[S::f64s]; G] = core::array::from_fn(|k| S::as_simd_f64s(&x[k * wp..(k + 1) * wp]).0);
    let mut acc = [simd.splat_f64s(0.0); G];
    for (i, &b) in bv.iter().enumerate() {
        for k in 0..G {
            // SAFETY: every rows[k] has wp / LANES = bv.len() vectors (asserted above).
            let xv = unsafe { *rows[k].get_unchecked(i) };
            acc[k] = simd.mul_add_f64s(xv, b, acc[k]);
        }
    }
    for k in 0..G {
        out[k] = simd.reduce_sum_f64s(acc[k]);
    }
}
