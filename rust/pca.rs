//! PCA-VS (E. Marchand, "Subspace-based direct visual servoing", IEEE RA-L 2019), as ViSP's
//! `vpLuminancePCA` computes it: the image minus a border as a vector x of d pixels (row by
//! row), a basis U_k (k x d, orthonormal rows: the first k principal directions of learnt
//! views) and their mean x̄; the feature
//!
//! ```text
//! s = U_k (x − x̄),   L_s = U_k L_I,
//! ```
//!
//! L_I (d x 6) the luminance interaction matrix of the same pixels. The basis is learnt in
//! Python (an SVD, `features/pca.py`); this file holds the per-pixel products, by faer. Both
//! read the whole k x d basis once a call (73 MB for k = 32 at 640x480): the step's cost is
//! that read, so L_s is accumulated block by block of pixels, never as a d x 6 matrix.

use faer::linalg::matmul::matmul;
use faer::{Accum, ColRef, Mat, MatRef, Par};

use crate::error::Error;
use crate::image::{ImageView, Pixel};
use crate::luminance::{check_border, gradients, l_row, Stencil};
use crate::moments::Geometry;

/// Pixels per block of L_I's rows (6 x 4096 doubles: 192 KiB, within L2).
const BLOCK: usize = 4096;

/// The PCA-VS feature of a camera: a learnt basis and mean over the image's interior.
pub struct Pca {
    geom: Geometry,
    border: usize,
    /// U_k, k x d row-major.
    basis: Vec<f64>,
    /// x̄, d.
    mean: Vec<f64>,
    k: usize,
    stencil: Stencil,
}

impl Pca {
    /// `basis` (k x d, row-major) and `mean` (d) over the images of `geom` minus `border`
    /// pixels on each side, d = (W − 2 border)(H − 2 border).
    pub fn new(
        geom: Geometry,
        border: usize,
        basis: Vec<f64>,
        mean: Vec<f64>,
        stencil: Stencil,
    ) -> Result<Self, Error> {
        geom.validate()?;
        check_border(&geom, border, stencil)?;
        let d = (geom.height - 2 * border) * (geom.width - 2 * border);
        if mean.len() != d {
            return Err(Error::BadParameter(format!(
                "mean must hold the {d} interior pixels of a {}x{} image with a border of {border}, got {}",
                geom.width,
                geom.height,
                mean.len()
            )));
        }
        if basis.is_empty() || !basis.len().is_multiple_of(d) {
            return Err(Error::BadParameter(format!(
                "basis must be k x {d} (one row of interior pixels per component), got {} values",
                basis.len()
            )));
        }
        if basis.iter().chain(&mean).any(|v| !v.is_finite()) {
            return Err(Error::BadParameter("basis and mean must be finite".into()));
        }
        let k = basis.len() / d;
        Ok(Pca { geom, border, basis, mean, k, stencil })
    }

    /// Number of components k.
    pub fn len(&self) -> usize {
        self.k
    }

    pub fn is_empty(&self) -> bool {
        self.k == 0
    }

    fn pixels(&self) -> usize {
        self.mean.len()
    }

    fn basis(&self) -> MatRef<'_, f64> {
        MatRef::from_row_major_slice(&self.basis, self.k, self.pixels())
    }

    fn check<T: Pixel>(&self, img: &ImageView<'_, T>) -> Result<(), Error> {
        let (h, w) = (self.geom.height, self.geom.width);
        if img.rows() != h || img.cols() != w {
            return Err(Error::ShapeMismatch { expected: (h, w), got: (img.rows(), img.cols()) });
        }
        Ok(())
    }

    /// s = U_k (x − x̄) (k).
    pub fn coefficients<T: Pixel>(&self, img: ImageView<'_, T>) -> Result<Vec<f64>, Error> {
        self.check(&img)?;
        let (b, w, h) = (self.border, self.geom.width, self.geom.height);
        let mut x = Vec::with_capacity(self.pixels());
        for r in b..h - b {
            match img.row_slice(r) {
                Some(row) => x.extend(row[b..w - b].iter().map(|p| p.to_f64())),
                None => x.extend((b..w - b).map(|c| img.get(r, c).to_f64())),
            }
        }
        x.iter_mut().zip(&self.mean).for_each(|(v, m)| *v -= m);
        let mut s = Mat::<f64>::zeros(self.k, 1);
        matmul(
            s.as_mut(),
            Accum::Replace,
            self.basis(),
            ColRef::from_slice(&x).as_mat(),
            1.0,
            Par::Seq,
        );
        let s: Vec<f64> = (0..self.k).map(|i| s[(i, 0)]).collect();
        if s.iter().any(|v| !v.is_finite()) {
            return Err(Error::NonFinite);
        }
        Ok(s)
    }

    /// L_s = U_k L_I (k x 6, row-major) at the image, for the plane 1/Z = A x + B y + C.
    pub fn interaction<T: Pixel>(&self, img: ImageView<'_, T>, plane: [f64; 3]) -> Result<Vec<f64>, Error> {
        self.check(&img)?;
        if let Some(v) = plane.iter().find(|v| !v.is_finite()) {
            return Err(Error::BadParameter(format!(
                "plane (A, B, C) must be finite, found {v}"
            )));
        }
        let g = &self.geom;
        let b = self.border;
        let (_, gx, gy) = gradients(g, img, b, self.stencil)?;
        let inner = g.width - 2 * b;
        let xs: Vec<f64> = (b..g.width - b).map(|c| (c as f64 - g.u0) / g.px).collect();
        let basis = self.basis();
        let mut l = Mat::<f64>::zeros(self.k, 6);
        let mut rows: Vec<[f64; 6]> = Vec::with_capacity(BLOCK);
        for start in (0..self.pixels()).step_by(BLOCK) {
            let end = (start + BLOCK).min(self.pixels());
            rows.clear();
            rows.extend((start..end).map(|i| {
                let y = ((b + i / inner) as f64 - g.v0) / g.py;
                l_row(plane, xs[i % inner], y, gx[i], gy[i])
            }));
            let li = MatRef::from_row_major_slice(rows.as_flattened(), end - start, 6);
            matmul(
                l.as_mut(),
                Accum::Add,
                basis.subcols(start, end - start),
                li,
                1.0,
                Par::Seq,
            );
        }
        let out: Vec<f64> = (0..self.k * 6).map(|i| l[(i / 6, i % 6)]).collect();
        if out.iter().any(|v| !v.is_finite()) {
            return Err(Error::NonFinite);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn geom() -> Geometry {
        Geometry { width: 11, height: 8, px: 10.0, py: 12.0, u0: 5.0, v0: 4.0 }
    }

    #[test]
    fn coefficients_and_interaction_are_the_products() {
        // Against the sums written out, on a 7 x 4 interior (d = 28) and k = 3.
        let (d, k) = (28, 3);
        let basis: Vec<f64> = (0..k * d).map(|i| ((i * 13 % 7) as f64 - 3.0) / 5.0).collect();
        let mean: Vec<f64> = (0..d).map(|i| 0.1 * i as f64).collect();
        let img: Vec<f64> = (0..88).map(|i| ((i * 37 % 17) as f64).sin() + 2.0).collect();
        let view = ImageView::from_slice(&img, 8, 11).unwrap();
        let pca = Pca::new(geom(), 2, basis.clone(), mean.clone(), Stencil::FivePoint).unwrap();
        let s = pca.coefficients(view).unwrap();
        let plane = [0.1, -0.2, 0.7];
        let l = pca.interaction(view, plane).unwrap();
        let (_, gx, gy) = gradients(&geom(), view, 2, Stencil::FivePoint).unwrap();
        for n in 0..k {
            let mut sn = 0.0;
            let mut ln = [0.0; 6];
            for i in 0..d {
                let (r, c) = (i / 7 + 2, i % 7 + 2);
                sn += basis[n * d + i] * (img[r * 11 + c] - mean[i]);
                let row = l_row(plane, (c as f64 - 5.0) / 10.0, (r as f64 - 4.0) / 12.0, gx[i], gy[i]);
                for j in 0..6 {
                    ln[j] += basis[n * d + i] * row[j];
                }
            }
            assert!((s[n] - sn).abs() < 1e-13, "s[{n}] {} vs {sn}", s[n]);
            for j in 0..6 {
                assert!(
                    (l[n * 6 + j] - ln[j]).abs() < 1e-12,
                    "L[{n}][{j}] {} vs {}",
                    l[n * 6 + j],
                    ln[j]
                );
            }
        }
    }

    #[test]
    fn refuses_bad_shapes() {
        let ok = |basis: usize, mean: usize| Pca::new(geom(), 2, vec![0.5; basis], vec![0.0; mean], Stencil::FivePoint);
        assert!(ok(56, 28).is_ok());
        assert!(ok(55, 28).is_err());
        assert!(ok(0, 28).is_err());
        assert!(ok(56, 27).is_err());
        assert!(Pca::new(geom(), 2, vec![f64::NAN; 28], vec![0.0; 28], Stencil::FivePoint).is_err());
        let pca = ok(28, 28).unwrap();
        let small = vec![0.0; 80];
        assert!(pca.coefficients(ImageView::from_slice(&small, 8, 10).unwrap()).is_err());
    }
}
