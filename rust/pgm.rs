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

/// One separable pass: out[r][c] = Σ_d k[d + h] src[r][c + d] along rows (`along_rows`) or
/// Σ_d k[d + h] src[r + d][c] along columns, zeros outside; src and out are h x w row-major.
/// Compiled for the SIMD level (`pulp` dispatch: the axpys vectorise at its width; each output
/// sums its taps in the same order at every level, no fused multiply-add: the same bits).
fn correlate(src: &[f64], h: usize, w: usize, k: &[f64], along_rows: bool, out: &mut [f64]) {
    crate::simd::arch().dispatch(Correlate { src, h, w, k, along_rows, out })
}

struct Correlate<'a> {
    src: &'a [f64],
    h: usize,
    w: usize,
    k: &'a [f64],
    along_rows: bool,
    out: &'a mut [f64],
}

impl pulp::WithSimd for Correlate<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        let Correlate { src, h, w, k, along_rows, out } = self;
        correlate_pass(src, h, w, k, along_rows, out)
    }
}

#[inline(always)]
fn correlate_pass(src: &[f64], h: usize, w: usize, k: &[f64], along_rows: bool, out: &mut [f64]) {
    let half = k.len() / 2;
    if along_rows {
        // Tap by tap over the row (an axpy the compiler vectorizes), not output by output.
        out.iter_mut().for_each(|v| *v = 0.0);
        for (srow, orow) in src.chunks_exact(w).zip(out.chunks_exact_mut(w)) {
            for (t, &kv) in k.iter().enumerate() {
                let d = t as isize - half as isize;
                let (lo, hi) = ((-d).max(0) as usize, (w as isize - d.max(0)).max(0) as usize);
                if lo >= hi {
                    continue;
                }
                let s0 = (lo as isize + d) as usize;
                for (o, v) in orow[lo..hi].iter_mut().zip(&srow[s0..s0 + hi - lo]) {
                    *o += kv * v;
                }
            }
        }
    } else {
        out.iter_mut().for_each(|v| *v = 0.0);
        for r in 0..h {
            let orow = &mut out[r * w..(r + 1) * w];
            let lo = r.saturating_sub(half);
            let hi = (r + half).min(h - 1);
            for s in lo..=hi {
                let kv = k[s + half - r];
                for (o, v) in orow.iter_mut().zip(&src[s * w..(s + 1) * w]) {
                    *o += kv * v;
                }
            }
        }
    }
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

    fn pixels<T: Pixel>(&self, img: &ImageView<'_, T>) -> Result<Vec<f64>, Error> {
        let (h, w) = (self.geom.height, self.geom.width);
        if img.rows() != h || img.cols() != w {
            return Err(Error::ShapeMismatch { expected: (h, w), got: (img.rows(), img.cols()) });
        }
        let mut x = Vec::with_capacity(h * w);
        for r in 0..h {
            match img.row_slice(r) {
                Some(row) => x.extend(row.iter().map(|p| p.to_f64())),
                None => x.extend((0..w).map(|c| img.get(r, c).to_f64())),
            }
        }
        if x.iter().any(|v| !v.is_finite()) {
            return Err(Error::NonFinite);
        }
        Ok(x)
    }

    /// G at every pixel (H x W, row-major).
    pub fn mixture<T: Pixel>(&self, img: ImageView<'_, T>) -> Result<Vec<f64>, Error> {
        let (h, w) = (self.geom.height, self.geom.width);
        let x = self.pixels(&img)?;
        let mut t = vec![0.0; h * w];
        let mut g = vec![0.0; h * w];
        correlate(&x, h, w, &self.gauss, true, &mut t);
        correlate(&t, h, w, &self.gauss, false, &mut g);
        Ok(g)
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
        let x = self.pixels(&img)?;
        let mut rows_g = vec![0.0; h * w];
        let mut rows_d = vec![0.0; h * w];
        correlate(&x, h, w, &self.gauss, true, &mut rows_g);
        correlate(&x, h, w, &self.dgauss, true, &mut rows_d);
        let (mut g, mut gu, mut gv) = (vec![0.0; h * w], vec![0.0; h * w], vec![0.0; h * w]);
        correlate(&rows_g, h, w, &self.gauss, false, &mut g);
        correlate(&rows_d, h, w, &self.gauss, false, &mut gu);
        correlate(&rows_g, h, w, &self.dgauss, false, &mut gv);
        let pick = |a: &[f64], scale: f64| -> Vec<f64> {
            (border..h - border)
                .flat_map(|r| a[r * w + border..r * w + w - border].iter().map(move |v| scale * v))
                .collect()
        };
        Ok((pick(&g, 1.0), pick(&gu, self.geom.px), pick(&gv, self.geom.py)))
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
