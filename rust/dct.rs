//! DCT-VS (E. Marchand, "Direct visual servoing in the frequency domain", IEEE RA-L 2020), as
//! ViSP's `vpLuminanceDCT` computes it: the image minus a border, X (H x W), its orthonormal
//! type-II DCT C = D_H X D_Wᵀ with
//!
//! ```text
//! D_n[0][j] = 1 / sqrt(n),   D_n[i][j] = sqrt(2 / n) cos((2 j + 1) i π / (2 n))   (i >= 1),
//! ```
//!
//! and the feature s = the first k entries of C in the zig-zag order of JPEG ((0,0), (0,1),
//! (1,0), (2,0), (1,1), (0,2), ... in (row, column) of C). The DC term is kept; nothing is
//! normalized. Its interaction matrix is the same transform of each of the six columns of L_I
//! (the luminance interaction matrix of the same pixels, as an H x W plane each):
//! L_s[n][d] = (D_H L_d D_Wᵀ)[a_n][b_n].
//!
//! Only the rows a < A and b < B of D_H and D_W that the k coefficients read are held (for
//! k = 32, A = B = 8), and the products are separable: per image row r, T[b] = Σ_c D_W[b][c]
//! X[r][c], then s_n += D_H[a_n][r] T[b_n]: B multiply-adds a pixel (6 B for L_s), never an
//! H x W basis image.

use crate::error::Error;
use crate::image::{ImageView, Pixel};
use crate::luminance::{check_border, gradients, l_row, Stencil};
use crate::moments::Geometry;

/// The DCT-VS feature of a camera: its basis rows and the zig-zag frequencies.
pub struct Dct {
    geom: Geometry,
    border: usize,
    /// (a, b): the row and column frequency of each coefficient, zig-zag order.
    freqs: Vec<(usize, usize)>,
    /// D_H's rows 0..A (A x H, row-major) and D_W's rows 0..B held column by column
    /// (W x B, row-major: D_W[b][c] at c B + b).
    dh: Vec<f64>,
    dwt: Vec<f64>,
    rows_b: usize,
    /// The image gradient of L_I.
    stencil: Stencil,
}

/// The first `k` (row, column) index pairs of an `h` x `w` matrix in JPEG's zig-zag order:
/// anti-diagonals r + c = 0, 1, 2, ..., the even ones walked with the row decreasing, the odd
/// ones with it increasing (ViSP's `vpMatrixZigZagIndex`, whose order is this one for the
/// first min(h, w)(min(h, w) + 1)/2 entries).
pub fn zigzag(h: usize, w: usize, k: usize) -> Vec<(usize, usize)> {
    let mut out = Vec::with_capacity(k.min(h * w));
    let mut s: usize = 0;
    while out.len() < k.min(h * w) {
        let (lo, hi) = (s.saturating_sub(w - 1), s.min(h - 1));
        let rows: Box<dyn Iterator<Item = usize>> = if s.is_multiple_of(2) {
            Box::new((lo..=hi).rev())
        } else {
            Box::new(lo..=hi)
        };
        for r in rows {
            if out.len() == k {
                break;
            }
            out.push((r, s - r));
        }
        s += 1;
    }
    out
}

/// Rows 0..m of the orthonormal DCT-II matrix of size n (m x n, row-major).
fn dct_rows(n: usize, m: usize) -> Vec<f64> {
    let nf = n as f64;
    let mut d = Vec::with_capacity(m * n);
    for i in 0..m {
        for j in 0..n {
            d.push(if i == 0 {
                1.0 / nf.sqrt()
            } else {
                (2.0 / nf).sqrt() * ((2 * j + 1) as f64 * i as f64 * std::f64::consts::PI / (2.0 * nf)).cos()
            });
        }
    }
    d
}

/// The n x m transpose of an m x n row-major matrix.
fn transpose(a: &[f64], m: usize, n: usize) -> Vec<f64> {
    (0..n).flat_map(|j| (0..m).map(move |i| a[i * n + j])).collect()
}

impl Dct {
    /// The first `k` coefficients of the DCT of the images of `geom` minus `border` pixels on
    /// each side (at least the stencil's reach: L_s needs the gradient there).
    pub fn new(geom: Geometry, border: usize, k: usize, stencil: Stencil) -> Result<Self, Error> {
        geom.validate()?;
        check_border(&geom, border, stencil)?;
        let (h, w) = (geom.height - 2 * border, geom.width - 2 * border);
        if k == 0 || k > h * w {
            return Err(Error::BadParameter(format!(
                "components must be between 1 and the {} pixels of the {w}x{h} interior, got {k}",
                h * w
            )));
        }
        let freqs = zigzag(h, w, k);
        let rows_a = freqs.iter().map(|f| f.0).max().unwrap_or(0) + 1;
        let rows_b = freqs.iter().map(|f| f.1).max().unwrap_or(0) + 1;
        Ok(Dct {
            geom,
            border,
            freqs,
            dh: dct_rows(h, rows_a),
            dwt: transpose(&dct_rows(w, rows_b), rows_b, w),
            rows_b,
            stencil,
        })
    }

    /// Number of coefficients k.
    pub fn len(&self) -> usize {
        self.freqs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.freqs.is_empty()
    }

    /// The (row, column) frequency of each coefficient.
    pub fn frequencies(&self) -> &[(usize, usize)] {
        &self.freqs
    }

    fn check<T: Pixel>(&self, img: &ImageView<'_, T>) -> Result<(), Error> {
        let (h, w) = (self.geom.height, self.geom.width);
        if img.rows() != h || img.cols() != w {
            return Err(Error::ShapeMismatch { expected: (h, w), got: (img.rows(), img.cols()) });
        }
        Ok(())
    }

    /// Σ over the interior of D_H[a_n][r] D_W[b_n][c] f(r, c, d) for each coefficient n and
    /// each of the `D` channels of f, row by row (`row(r, out)` fills the W x D values of
    /// interior row r): k x D, row-major.
    fn project<const D: usize>(&self, mut row: impl FnMut(usize, &mut [[f64; D]])) -> Vec<f64> {
        let (h, w, rb) = (
            self.geom.height - 2 * self.border,
            self.geom.width - 2 * self.border,
            self.rows_b,
        );
        let mut vals = vec![[0.0; D]; w];
        let mut t = vec![[0.0; D]; rb];
        let mut out = vec![0.0; self.len() * D];
        for r in 0..h {
            row(r, &mut vals);
            // T[b] = Σ_c D_W[b][c] v[c], pixel by pixel over the B rows at once (D_W is held
            // column by column, so that the B x D accumulations are independent lanes).
            t.iter_mut().for_each(|tb| *tb = [0.0; D]);
            for (v, col) in vals.iter().zip(self.dwt.chunks_exact(rb)) {
                for (tb, &k) in t.iter_mut().zip(col) {
                    for d in 0..D {
                        tb[d] += k * v[d];
                    }
                }
            }
            for (n, &(a, b)) in self.freqs.iter().enumerate() {
                let k = self.dh[a * h + r];
                for d in 0..D {
                    out[n * D + d] += k * t[b][d];
                }
            }
        }
        out
    }

    /// s: the k coefficients of the image.
    pub fn coefficients<T: Pixel>(&self, img: ImageView<'_, T>) -> Result<Vec<f64>, Error> {
        self.check(&img)?;
        let b = self.border;
        let w = self.geom.width - 2 * b;
        let s = self.project::<1>(|r, out| match img.row_slice(b + r) {
            Some(row) => out.iter_mut().zip(&row[b..b + w]).for_each(|(v, p)| *v = [p.to_f64()]),
            None => out
                .iter_mut()
                .enumerate()
                .for_each(|(c, v)| *v = [img.get(b + r, b + c).to_f64()]),
        });
        if s.iter().any(|v| !v.is_finite()) {
            return Err(Error::NonFinite);
        }
        Ok(s)
    }

    /// L_s (k x 6, row-major) at the image, for the plane 1/Z = A x + B y + C.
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
        let w = g.width - 2 * b;
        let xs: Vec<f64> = (b..g.width - b).map(|c| (c as f64 - g.u0) / g.px).collect();
        let l = self.project::<6>(|r, out| {
            let y = ((b + r) as f64 - g.v0) / g.py;
            for (c, v) in out.iter_mut().enumerate() {
                *v = l_row(plane, xs[c], y, gx[r * w + c], gy[r * w + c]);
            }
        });
        if l.iter().any(|v| !v.is_finite()) {
            return Err(Error::NonFinite);
        }
        Ok(l)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zigzag_is_jpegs() {
        // ViSP's own test (catchLuminanceMapping.cpp): 3 x 3, [0, 1, 3, 6, 4, 2, 5, 7, 8].
        let flat: Vec<usize> = zigzag(3, 3, 9).into_iter().map(|(r, c)| 3 * r + c).collect();
        assert_eq!(flat, [0, 1, 3, 6, 4, 2, 5, 7, 8]);
        // A wide and a tall matrix visit every entry once.
        for (h, w) in [(2, 5), (5, 2), (1, 4), (4, 1)] {
            let mut z = zigzag(h, w, h * w);
            z.sort();
            assert_eq!(z, (0..h).flat_map(|r| (0..w).map(move |c| (r, c))).collect::<Vec<_>>());
        }
        assert_eq!(zigzag(220, 300, 32)[28..], [(0, 7), (1, 6), (2, 5), (3, 4)]);
    }

    #[test]
    fn coefficients_are_the_dct_of_the_interior() {
        // Against the full transform D_H X D_Wᵀ, term by term.
        let geom = Geometry { width: 11, height: 8, px: 10.0, py: 10.0, u0: 5.0, v0: 4.0 };
        let img: Vec<f64> = (0..88).map(|i| ((i * 37 % 17) as f64).sin() + 2.0).collect();
        let view = ImageView::from_slice(&img, 8, 11).unwrap();
        let dct = Dct::new(geom, 2, 20, Stencil::FivePoint).unwrap();
        let s = dct.coefficients(view).unwrap();
        let (h, w) = (4, 7);
        let (dh, dw) = (dct_rows(h, h), dct_rows(w, w));
        for (n, &(a, b)) in dct.frequencies().iter().enumerate() {
            let mut c = 0.0;
            for r in 0..h {
                for q in 0..w {
                    c += dh[a * h + r] * dw[b * w + q] * img[(r + 2) * 11 + q + 2];
                }
            }
            assert!((s[n] - c).abs() < 1e-13, "coefficient {n} ({a}, {b}): {} vs {c}", s[n]);
        }
        // Orthonormal: the DC term of a constant image is sqrt(H W) times it.
        let ones = vec![3.0; 88];
        let s1 = dct.coefficients(ImageView::from_slice(&ones, 8, 11).unwrap()).unwrap();
        assert!((s1[0] - 3.0 * 28f64.sqrt()).abs() < 1e-13 && s1[1..].iter().all(|v| v.abs() < 1e-13));
    }

    #[test]
    fn refuses_bad_sizes() {
        let geom = Geometry { width: 11, height: 8, px: 10.0, py: 10.0, u0: 5.0, v0: 4.0 };
        assert!(Dct::new(geom, 2, 0, Stencil::FivePoint).is_err());
        assert!(Dct::new(geom, 2, 29, Stencil::FivePoint).is_err());
        assert!(Dct::new(geom, 1, 4, Stencil::FivePoint).is_err());
        assert!(Dct::new(geom, 4, 4, Stencil::FivePoint).is_err());
        let dct = Dct::new(geom, 2, 4, Stencil::FivePoint).unwrap();
        let small = vec![0.0; 20];
        assert!(dct.coefficients(ImageView::from_slice(&small, 4, 5).unwrap()).is_err());
        assert!(dct
            .interaction(
                ImageView::from_slice(&vec![0.0; 88], 8, 11).unwrap(),
                [0.0, f64::NAN, 1.0]
            )
            .is_err());
    }
}
