//! PGM-VS (N. Crombez, E. M. Mouaddib, G. Caron, F. Chaumette, "Visual servoing with
//! photometric Gaussian mixtures as dense features", IEEE T-RO 2019), as libPeR's
//! `prPhotometricnnGMS` computes it: every pixel u_i a 2-D Gaussian of spread λ (pixels)
//! weighted by its intensity, the mixture sampled at every pixel u_g,
//!
//! ```text
//! G(u_g)      = Σ_i I(u_i) exp(−‖u_i − u_g‖² / (2 λ²))           (not normalized)
//! ∂G/∂u_g     = Σ_i I(u_i) exp(−‖u_i − u_g‖² / (2 λ²)) (u_i − u_g) / λ²
//! ```
//!
//! over the window |Δu|, |Δv| <= h = ⌊3λ + 0.5⌋ (libPeR's), pixels outside the image counted
//! as 0. Both are separable correlations, by rows then columns: (2h + 1) multiply-adds a pixel
//! and pass. The interaction matrix (the paper's) is the luminance one of G with this
//! analytic gradient, L_G = −∇Gᵀ L_x at u_g, so the sums over pixels are `luminance.rs`'s
//! (`Luminance::from_interior`).

use crate::error::Error;
use crate::image::{ImageView, Pixel};
use crate::luminance::Interior;
use crate::moments::Geometry;

/// The Gaussian mixture of a camera's images at one spread.
pub struct Pgm {
    geom: Geometry,
    half: usize,
    /// exp(−d² / (2 λ²)) and d / λ² times it, d = −h..=h.
    gauss: Vec<f64>,
    dgauss: Vec<f64>,
}

impl Pgm {
    /// The mixture of spread `lambda` (pixels, > 0) for the images of `geom`.
    pub fn new(geom: Geometry, lambda: f64) -> Result<Self, Error> {
        geom.validate()?;
        if !(lambda.is_finite() && lambda > 0.0) {
            return Err(Error::BadParameter(format!(
                "spread must be a positive number of pixels, got {lambda}"
            )));
        }
        let half = (3.0 * lambda + 0.5).floor() as usize;
        if 2 * half + 1 > geom.width.max(geom.height) * 4 {
            return Err(Error::BadParameter(format!(
                "spread {lambda} px is far wider than the {}x{} image",
                geom.width, geom.height
            )));
        }
        let l2 = lambda * lambda;
        let ds: Vec<f64> = (0..=2 * half).map(|i| i as f64 - half as f64).collect();
        let gauss: Vec<f64> = ds.iter().map(|d| (-d * d / (2.0 * l2)).exp()).collect();
        let dgauss = ds.iter().zip(&gauss).map(|(d, g)| d / l2 * g).collect();
        Ok(Pgm { geom, half, gauss, dgauss })
    }

    /// h, the window's half-width in pixels.
    pub fn half_width(&self) -> usize {
        self.half
    }

    fn check<T: Pixel>(&self, img: &ImageView<'_, T>) -> Result<(), Error> {
        let (h, w) = (self.geom.height, self.geom.width);
        if img.rows() != h || img.cols() != w {
            return Err(Error::ShapeMismatch { expected: (h, w), got: (img.rows(), img.cols()) });
        }
        Ok(())
    }

    /// G at every pixel (H x W, row-major).
    pub fn mixture<T: Pixel>(&self, img: ImageView<'_, T>) -> Result<Vec<f64>, Error> {
        self.check(&img)?;
        crate::simd::arch().dispatch(Mixture { pgm: self, img })
    }

    /// (G, px ∂G/∂u_g, py ∂G/∂v_g) at the pixels `border` or more from the edge, row by row:
    /// the mixture and its gradient in normalized coordinates, as `Luminance::from_interior`
    /// takes them.
    pub fn interior<T: Pixel>(&self, img: ImageView<'_, T>, border: usize) -> Result<Interior, Error> {
        let (h, w) = (self.geom.height, self.geom.width);
        if 2 * border >= w || 2 * border >= h {
            return Err(Error::BadParameter(format!(
                "a border of {border} pixels leaves nothing of a {w}x{h} image"
            )));
        }
        self.check(&img)?;
        crate::simd::arch().dispatch(Interiors { pgm: self, img, border })
    }
}

/// `Pgm::interior`'s passes, compiled for the SIMD level: each image row converted and run
/// along by both kernels, over the interior's columns only (all a column pass reads); then
/// the column passes, each output's taps summed in registers in the order of the taps and
/// written once, straight into the interior's arrays. Every output starts at 0 and adds its
/// taps' products in the order of the taps, a multiply then an add, as the tap-by-tap axpy
/// passes before them did (the same bits, at every SIMD level's own).
struct Interiors<'a, 'b, T: Pixel> {
    pgm: &'a Pgm,
    img: ImageView<'b, T>,
    border: usize,
}

impl<T: Pixel> pulp::WithSimd for Interiors<'_, '_, T> {
    type Output = Result<Interior, Error>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> Self::Output {
        let Interiors { pgm, img, border } = self;
        let (h, w, b) = (pgm.geom.height, pgm.geom.width, border);
        let inner = w - 2 * b;
        let (mut rows_g, mut rows_d) = (vec![0.0; h * inner], vec![0.0; h * inner]);
        row_passes(
            simd,
            img,
            b,
            &mut [(&pgm.gauss, &mut rows_g), (&pgm.dgauss, &mut rows_d)],
        )?;
        let n = inner * (h - 2 * b);
        let (mut g, mut gu, mut gv) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        column_taps(simd, &rows_g, h, b, &pgm.gauss, 1.0, &mut g);
        column_taps(simd, &rows_d, h, b, &pgm.gauss, pgm.geom.px, &mut gu);
        column_taps(simd, &rows_g, h, b, &pgm.dgauss, pgm.geom.py, &mut gv);
        Ok((g, gu, gv))
    }
}

/// `Pgm::mixture`'s two passes (as `Interiors`, over the whole image).
struct Mixture<'a, 'b, T: Pixel> {
    pgm: &'a Pgm,
    img: ImageView<'b, T>,
}

impl<T: Pixel> pulp::WithSimd for Mixture<'_, '_, T> {
    type Output = Result<Vec<f64>, Error>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> Self::Output {
        let Mixture { pgm, img } = self;
        let (h, w) = (pgm.geom.height, pgm.geom.width);
        let mut rows = vec![0.0; h * w];
        row_passes(simd, img, 0, &mut [(&pgm.gauss, &mut rows)])?;
        let mut g = vec![0.0; h * w];
        column_taps(simd, &rows, h, 0, &pgm.gauss, 1.0, &mut g);
        Ok(g)
    }
}

/// Each image row converted to f64 and run along by each (kernel, output) pair over the
/// columns b .. W − b, row r into out[r]; an error if a pixel is not finite.
#[inline(always)]
fn row_passes<S: pulp::Simd, T: Pixel>(
    simd: S,
    img: ImageView<'_, T>,
    b: usize,
    passes: &mut [(&Vec<f64>, &mut Vec<f64>)],
) -> Result<(), Error> {
    let (h, w) = (img.rows(), img.cols());
    let inner = w - 2 * b;
    let mut line = vec![0.0; w];
    let mut bad = false;
    for r in 0..h {
        img.row_to_f64(r, &mut line);
        bad |= line.iter().any(|v| !v.is_finite());
        for (k, out) in passes.iter_mut() {
            row_taps(simd, &line, b, k, &mut out[r * inner..][..inner]);
        }
    }
    if bad {
        return Err(Error::NonFinite);
    }
    Ok(())
}

/// out[j] = Σ_t k[t] src[b + j + t − half] over the taps t whose pixel is in the row, in the
/// order of t, for the interior's columns j (one output at a time):
/// four vectors of outputs at a time where every tap is in the row, one by one elsewhere.
#[inline(always)]
fn row_taps<S: pulp::Simd>(simd: S, src: &[f64], b: usize, k: &[f64], out: &mut [f64]) {
    let (w, half) = (src.len(), k.len() / 2);
    let one = |j: usize| {
        let c = b + j;
        let (t0, t1) = (half.saturating_sub(c), k.len().min(w + half - c));
        let mut acc = 0.0;
        for t in t0..t1 {
            acc += k[t] * src[c + t - half];
        }
        acc
    };
    // Outputs j in [full0, full1) read all their taps inside the row.
    let full0 = half.saturating_sub(b).min(out.len());
    let full1 = (w.saturating_sub(half + b)).clamp(full0, out.len());
    let lanes = core::mem::size_of::<S::f64s>() / 8;
    let block = 4 * lanes;
    let mut j = full0;
    while j + block <= full1 {
        let mut acc = [simd.splat_f64s(0.0); 4];
        for (t, &kt) in k.iter().enumerate() {
            let kv = simd.splat_f64s(kt);
            let v = S::as_simd_f64s(&src[b + j + t - half..][..block]).0;
            for q in 0..4 {
                acc[q] = simd.add_f64s(acc[q], simd.mul_f64s(kv, v[q]));
            }
        }
        S::as_mut_simd_f64s(&mut out[j..j + block]).0.copy_from_slice(&acc);
        j += block;
    }
    for jj in (0..full0).chain(j..out.len()) {
        out[jj] = one(jj);
    }
}

/// out[i][j] = scale · Σ_s k[s + half − r] src[s][j] over the rows s of the window of image
/// row r = b + i, in the order of s (then `scale`), for the
/// interior's rows; src is h x inner. Blocks of four vectors of columns in registers.
#[inline(always)]
fn column_taps<S: pulp::Simd>(simd: S, src: &[f64], h: usize, b: usize, k: &[f64], scale: f64, out: &mut [f64]) {
    let half = k.len() / 2;
    let inner = src.len() / h;
    for (i, orow) in out.chunks_exact_mut(inner).enumerate() {
        let r = b + i;
        let (lo, hi) = (r.saturating_sub(half), (r + half).min(h - 1));
        let taps = || (lo..=hi).map(|s| (simd.splat_f64s(k[s + half - r]), &src[s * inner..][..inner]));
        let (ov, ot) = S::as_mut_simd_f64s(orow);
        let vectors = ov.len();
        for q0 in (0..vectors).step_by(4) {
            let m = 4.min(vectors - q0);
            let mut acc = [simd.splat_f64s(0.0); 4];
            for (kv, row) in taps() {
                let rv = &S::as_simd_f64s(row).0[q0..q0 + m];
                for q in 0..m {
                    acc[q] = simd.add_f64s(acc[q], simd.mul_f64s(kv, rv[q]));
                }
            }
            for q in 0..m {
                ov[q0 + q] = simd.mul_f64s(simd.splat_f64s(scale), acc[q]);
            }
        }
        let tail = inner - ot.len();
        for (j, o) in ot.iter_mut().enumerate() {
            let mut acc = 0.0;
            for s in lo..=hi {
                acc += k[s + half - r] * src[s * inner + tail + j];
            }
            *o = scale * acc;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mixture_and_its_gradient_are_the_sums_written_out() {
        let geom = Geometry { width: 13, height: 9, px: 10.0, py: 12.0, u0: 6.0, v0: 4.0 };
        let img: Vec<f64> = (0..117).map(|i| ((i * 37 % 17) as f64).sin() + 2.0).collect();
        let view = ImageView::from_slice(&img, 9, 13).unwrap();
        let lambda = 1.3;
        let pgm = Pgm::new(geom, lambda).unwrap();
        assert_eq!(pgm.half_width(), 4);
        let g = pgm.mixture(view).unwrap();
        let (gi, gu, gv) = pgm.interior(view, 1).unwrap();
        let h = 4i64;
        for r in 0..9i64 {
            for c in 0..13i64 {
                let (mut s, mut su, mut sv) = (0.0, 0.0, 0.0);
                for dr in -h..=h {
                    for dc in -h..=h {
                        let (rr, cc) = (r + dr, c + dc);
                        if !(0..9).contains(&rr) || !(0..13).contains(&cc) {
                            continue;
                        }
                        let e = (-((dr * dr + dc * dc) as f64) / (2.0 * lambda * lambda)).exp();
                        let i = img[(rr * 13 + cc) as usize];
                        s += i * e;
                        su += i * e * dc as f64 / (lambda * lambda);
                        sv += i * e * dr as f64 / (lambda * lambda);
                    }
                }
                let k = (r * 13 + c) as usize;
                assert!((g[k] - s).abs() < 1e-12, "G({r}, {c}) {} vs {s}", g[k]);
                if (1..8).contains(&r) && (1..12).contains(&c) {
                    let j = ((r - 1) * 11 + c - 1) as usize;
                    assert!((gi[j] - s).abs() < 1e-12);
                    assert!(
                        (gu[j] - 10.0 * su).abs() < 1e-11,
                        "Gu({r}, {c}) {} vs {}",
                        gu[j],
                        10.0 * su
                    );
                    assert!(
                        (gv[j] - 12.0 * sv).abs() < 1e-11,
                        "Gv({r}, {c}) {} vs {}",
                        gv[j],
                        12.0 * sv
                    );
                }
            }
        }
    }

    #[test]
    fn the_blocked_passes_give_the_same_bits_at_every_level() {
        // 70 x 41: the vector blocks of the row pass (and its one-by-one edges and tail) and the
        // column pass's blocks and tail; against the sums written out in tap order, the same
        // bits at every SIMD level.
        let geom = Geometry {
            width: 70,
            height: 41,
            px: 10.0,
            py: 12.0,
            u0: 35.0,
            v0: 20.0,
        };
        let img: Vec<f64> = (0..70 * 41).map(|i| ((i * 37 % 101) as f64).sin() + 2.0).collect();
        let view = ImageView::from_slice(&img, 41, 70).unwrap();
        let pgm = Pgm::new(geom, 1.3).unwrap();
        let (k, half) = (&pgm.gauss, 4usize);
        let mut first = None;
        crate::simd::testing::each_level(|level| {
            let got = (pgm.mixture(view).unwrap(), pgm.interior(view, 2).unwrap());
            match &first {
                None => first = Some(got),
                Some(f) => assert!(f == &got, "{level:?}: other bits than the best level's"),
            }
        });
        let (g, _) = first.unwrap();
        let mut rows = vec![0.0; 70 * 41];
        for r in 0..41 {
            for c in 0..70usize {
                let mut acc = 0.0;
                for (t, kt) in k.iter().enumerate() {
                    if let Some(x) = (c + t).checked_sub(half).filter(|&x| x < 70) {
                        acc += kt * img[r * 70 + x];
                    }
                }
                rows[r * 70 + c] = acc;
            }
        }
        for r in 0..41usize {
            for c in 0..70 {
                let mut acc = 0.0;
                for (t, kt) in k.iter().enumerate() {
                    if let Some(s) = (r + t).checked_sub(half).filter(|&s| s < 41) {
                        acc += kt * rows[s * 70 + c];
                    }
                }
                assert_eq!(g[r * 70 + c].to_bits(), acc.to_bits(), "G({r}, {c})");
            }
        }
    }

    #[test]
    fn refuses_bad_spreads_and_shapes() {
        let geom = Geometry { width: 13, height: 9, px: 10.0, py: 12.0, u0: 6.0, v0: 4.0 };
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e6] {
            assert!(Pgm::new(geom, bad).is_err(), "{bad}");
        }
        let pgm = Pgm::new(geom, 1.0).unwrap();
        let small = vec![0.0; 12 * 9];
        assert!(pgm.mixture(ImageView::from_slice(&small, 9, 12).unwrap()).is_err());
        let img = vec![0.0; 117];
        assert!(pgm.interior(ImageView::from_slice(&img, 9, 13).unwrap(), 5).is_err());
    }
}
