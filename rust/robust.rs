//! Robust luminance: M-estimation of the luminance law's normal equations, reweighted at
//! every step (ViSP's `vpRobust`, Malis and Marchand's robust photometric servoing). Per
//! interior pixel, e = I - I*; the scale is ViSP's, σ = 1.4826 median|e - med(e)|, and each
//! pixel's weight is w(u) at u = |e - med(e)| / σ: Tukey's biweight (1 - (u/c)²)² below
//! c = 4.6851 (0 above: a pixel that far off, an occluder, drops out), or Huber's, 1 up to
//! k = 1.345 and k/u above. Then H_w = Σ w L Lᵀ, g_w = Σ w L e and Σ w e², by blocks of L's
//! rows (L at the image the `Luminance` was built on).

use crate::error::Error;
use crate::image::{ImageView, Pixel};
use crate::luminance::{Luminance, H_BLOCK};
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par};

/// Tukey's biweight constant (95 % efficiency at the normal law).
pub const TUKEY_C: f64 = 4.6851;
/// Huber's constant (95 % efficiency at the normal law).
pub const HUBER_K: f64 = 1.345;
/// The MAD of a normal law is 0.6745 σ: σ = 1.4826 MAD.
pub const MAD_TO_SIGMA: f64 = 1.4826;

/// The M-estimator's weight function.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MEstimator {
    Tukey,
    Huber,
}

impl MEstimator {
    /// The weight w(u) of a residual u scales from the median (u >= 0; infinite: 0).
    #[inline(always)]
    pub fn weight(self, u: f64) -> f64 {
        match self {
            MEstimator::Tukey if u < TUKEY_C => {
                let t = u / TUKEY_C;
                let s = 1.0 - t * t;
                s * s
            }
            MEstimator::Tukey => 0.0,
            MEstimator::Huber if u <= HUBER_K => 1.0,
            MEstimator::Huber => HUBER_K / u,
        }
    }
}

/// The weighted normal equations of one step.
#[derive(Debug, Clone)]
pub struct Robust {
    /// H_w = Σ w L Lᵀ, 6 x 6 row-major.
    pub h: [f64; 36],
    /// g_w = Σ w L e.
    pub g: [f64; 6],
    /// Σ w e².
    pub wssd: f64,
    /// σ = 1.4826 MAD (at least `min_scale`).
    pub scale: f64,
    /// Σ w / N: the share of the pixels the step kept.
    pub kept: f64,
}

/// The median of `v` (reordered), the mean of the two middle values for an even length.
fn median(v: &mut [f64]) -> f64 {
    let (mid, odd) = (v.len() / 2, v.len() % 2 == 1);
    let (lower, m, _) = v.select_nth_unstable_by(mid, f64::total_cmp);
    let hi = *m;
    if odd {
        hi
    } else {
        0.5 * (lower.iter().copied().fold(f64::NEG_INFINITY, f64::max) + hi)
    }
}

impl Luminance {
    /// The robust normal equations for the image `img` against the one this was built on
    /// (e = I - I*), with `est` and the scale floor `min_scale` (>= 0).
    pub fn robust<T: Pixel>(&self, img: ImageView<'_, T>, est: MEstimator, min_scale: f64) -> Result<Robust, Error> {
        let (w, h, b) = (self.geom.width, self.geom.height, self.border);
        if img.rows() != h || img.cols() != w {
            return Err(Error::ShapeMismatch { expected: (h, w), got: (img.rows(), img.cols()) });
        }
        if !(min_scale >= 0.0 && min_scale.is_finite()) {
            return Err(Error::BadParameter(format!(
                "min_scale must be finite and >= 0, got {min_scale}"
            )));
        }
        // e and the selections' scratch in one allocation (two of this size are given back to
        // the system together after each step and fault in again on the next).
        let n = self.len();
        let mut both = vec![0.0f64; 2 * n];
        let (e, tmp) = both.split_at_mut(n);
        let (inner, mut row) = (w - 2 * b, vec![0.0f64; w]);
        for (r, line) in (b..h - b).zip(e.chunks_exact_mut(inner)) {
            img.row_to_f64(r, &mut row);
            line.copy_from_slice(&row[b..w - b]);
        }
        for (v, s) in e.iter_mut().zip(&self.i_star) {
            *v -= s;
        }
        if e.iter().any(|v| !v.is_finite()) {
            return Err(Error::NonFinite);
        }
        tmp.copy_from_slice(e);
        let med = median(tmp);
        for (t, v) in tmp.iter_mut().zip(&*e) {
            *t = (v - med).abs();
        }
        let scale = (MAD_TO_SIGMA * median(tmp)).max(min_scale);
        let weight = |v: f64| {
            let d = (v - med).abs();
            // σ = 0: more than half the residuals equal the median; those count, the rest not.
            est.weight(if scale > 0.0 {
                d / scale
            } else if d == 0.0 {
                0.0
            } else {
                f64::INFINITY
            })
        };
        let (hm, g, wssd, kept) = crate::simd::arch().dispatch(WeightedSums { lum: self, e, weight });
        let h: [f64; 36] = core::array::from_fn(|i| hm[(i / 6, i % 6)]);
        if !(h.iter().chain(&g).all(|v| v.is_finite()) && wssd.is_finite()) {
            return Err(Error::NonFinite);
        }
        Ok(Robust { h, g, wssd, scale, kept: kept / self.len() as f64 })
    }
}

/// H_w = Σ w L Lᵀ (faer's product over blocks of √w L), g_w = Σ w e L, Σ w e² and Σ w, with
/// L's rows built block by block; compiled for the SIMD level (pulp's dispatch; no fused
/// multiply-add: the same bits at every level).
struct WeightedSums<'a, F: Fn(f64) -> f64> {
    lum: &'a Luminance,
    e: &'a [f64],
    weight: F,
}

impl<F: Fn(f64) -> f64> pulp::WithSimd for WeightedSums<'_, F> {
    type Output = (Mat<f64>, [f64; 6], f64, f64);

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Self::Output {
        let WeightedSums { lum, e, weight } = self;
        let mut hm = Mat::<f64>::zeros(6, 6);
        let (mut g, mut wssd, mut kept) = ([0.0f64; 6], 0.0, 0.0);
        let mut scaled = Vec::with_capacity(H_BLOCK.min(lum.len()));
        lum.for_each_block(H_BLOCK, |first, rows| {
            scaled.clear();
            for (k, row) in rows.iter().enumerate() {
                let ek = e[first + k];
                let wk = weight(ek);
                let sw = wk.sqrt();
                scaled.push(row.map(|l| sw * l));
                for (gj, l) in g.iter_mut().zip(row) {
                    *gj += wk * ek * l;
                }
                wssd += wk * ek * ek;
                kept += wk;
            }
            let l = faer::MatRef::from_row_major_slice(scaled.as_flattened(), scaled.len(), 6);
            matmul(hm.as_mut(), Accum::Add, l.transpose(), l, 1.0, Par::Seq);
        });
        (hm, g, wssd, kept)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_are_the_textbook_ones() {
        assert_eq!(MEstimator::Tukey.weight(0.0), 1.0);
        assert_eq!(MEstimator::Tukey.weight(TUKEY_C), 0.0);
        assert_eq!(MEstimator::Tukey.weight(f64::INFINITY), 0.0);
        let t: f64 = 2.0 / TUKEY_C;
        assert!((MEstimator::Tukey.weight(2.0) - (1.0 - t * t).powi(2)).abs() < 1e-15);
        assert_eq!(MEstimator::Huber.weight(HUBER_K), 1.0);
        assert!((MEstimator::Huber.weight(2.0 * HUBER_K) - 0.5).abs() < 1e-15);
        assert_eq!(MEstimator::Huber.weight(f64::INFINITY), 0.0);
    }

    #[test]
    fn medians_of_odd_and_even_lengths() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), 2.5);
        assert_eq!(median(&mut [5.0]), 5.0);
    }
}
