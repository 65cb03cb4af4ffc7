//! The pure-luminance baseline (Collewet & Marchand; the paper's eqs. 10-11): the feature is
//! the image itself minus a border, s = (I(x))_x, with the interaction matrix
//! `L_I = -∇Iᵀ L_x`, one row per pixel:
//!
//! ```text
//! L_I = [ Ix/Z, Iy/Z, -(x Ix + y Iy)/Z, -x y Ix - (1 + y²) Iy, (1 + x²) Ix + x y Iy, -y Ix + x Iy ]
//! ```
//!
//! with 1/Z = A x + B y + C and the image gradient in normalized coordinates
//! (`Ix = px ∂I/∂u`, `Iy = py ∂I/∂v`, five-point central differences, or ViSP's 7-tap
//! derivative filter, `vpImageFilter::derivativeFilterX/Y`).
//! `Luminance` holds I*, its gradient and H = L_Iᵀ L_I at the desired image (as in ViSP's
//! photometric servoing example; H is a dense product over all the pixels, done by faer
//! over blocks of rows of L_I, so that L_I itself, N x 6, is never held). Each step then
//! needs only `L_Iᵀ (I - I*)`: since every column of L_I is a polynomial of degree <= 2 in
//! (x, y) times Ix or Iy, it is a combination of the order-2 moments of `e Ix` and `e Iy`,
//! summed in one pass over I, I*, Ix and Iy (28 bytes a pixel instead of the 48 of a row of
//! L_I, and no re-reading of e for each column as a generic product would).

use crate::error::Error;
use crate::image::{ImageView, Pixel};
use crate::moments::Geometry;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par};
use pulp::{Simd, WithSimd};

/// The desired image's luminance feature: its interior pixels, L_I and H.
pub struct Luminance {
    pub(crate) geom: Geometry,
    pub(crate) border: usize,
    /// I*, and its gradient in normalized coordinates, at the interior pixels, row by row.
    pub(crate) i_star: Vec<f64>,
    ix: Vec<f64>,
    iy: Vec<f64>,
    /// Powers x and x² of the interior columns.
    xs: Vec<f64>,
    xs2: Vec<f64>,
    /// The plane of L_I.
    plane: [f64; 3],
    /// H = L_Iᵀ L_I, 6 x 6 row-major.
    h: [f64; 36],
}

/// Pixels per block of the H product: L_I is built and multiplied a block at a time (1.5 MB).
pub(crate) const H_BLOCK: usize = 32 * 1024;

/// The row of L_I (eq. 11) at normalized (x, y) for the gradient (ix, iy) and the plane.
#[inline(always)]
pub(crate) fn l_row(plane: [f64; 3], x: f64, y: f64, ix: f64, iy: f64) -> [f64; 6] {
    let [a, b, c] = plane;
    let iz = a * x + b * y + c;
    [
        ix * iz,
        iy * iz,
        -(x * ix + y * iy) * iz,
        -x * y * ix - (1.0 + y * y) * iy,
        (1.0 + x * x) * ix + x * y * iy,
        -y * ix + x * iy,
    ]
}

/// One row's S[p] = Σ x^p e Ix, T[p] = Σ x^p e Iy (p <= 2) and Σ e², e = I - I*, in SIMD
/// lanes (the width `pulp` picks at run time), then the scalar tail.
struct RowSums<'a> {
    row: &'a [f64],
    is: &'a [f64],
    ix: &'a [f64],
    iy: &'a [f64],
    xs: &'a [f64],
    xs2: &'a [f64],
}

impl WithSimd for RowSums<'_> {
    type Output = ([f64; 3], [f64; 3], f64);

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> Self::Output {
        let (rv, rt) = S::as_simd_f64s(self.row);
        let (sv, _) = S::as_simd_f64s(self.is);
        let (gxv, _) = S::as_simd_f64s(self.ix);
        let (gyv, _) = S::as_simd_f64s(self.iy);
        let (xv, _) = S::as_simd_f64s(self.xs);
        let (x2v, _) = S::as_simd_f64s(self.xs2);
        let mut acc = [simd.splat_f64s(0.0); 7];
        for (k, &i) in rv.iter().enumerate() {
            let e = simd.sub_f64s(i, sv[k]);
            let (ex, ey) = (simd.mul_f64s(e, gxv[k]), simd.mul_f64s(e, gyv[k]));
            acc[0] = simd.add_f64s(acc[0], ex);
            acc[1] = simd.mul_add_f64s(ex, xv[k], acc[1]);
            acc[2] = simd.mul_add_f64s(ex, x2v[k], acc[2]);
            acc[3] = simd.add_f64s(acc[3], ey);
            acc[4] = simd.mul_add_f64s(ey, xv[k], acc[4]);
            acc[5] = simd.mul_add_f64s(ey, x2v[k], acc[5]);
            acc[6] = simd.mul_add_f64s(e, e, acc[6]);
        }
        let mut out: [f64; 7] = core::array::from_fn(|j| simd.reduce_sum_f64s(acc[j]));
        for k in self.row.len() - rt.len()..self.row.len() {
            let e = self.row[k] - self.is[k];
            let (ex, ey) = (e * self.ix[k], e * self.iy[k]);
            let (x, x2) = (self.xs[k], self.xs2[k]);
            out[0] += ex;
            out[1] += ex * x;
            out[2] += ex * x2;
            out[3] += ey;
            out[4] += ey * x;
            out[5] += ey * x2;
            out[6] += e * e;
        }
        ([out[0], out[1], out[2]], [out[3], out[4], out[5]], out[6])
    }
}

/// The image-gradient stencil of L_I.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stencil {
    /// (I[-2] - 8 I[-1] + 8 I[+1] - I[+2]) / 12: exact on polynomials of degree <= 4.
    FivePoint,
    /// ViSP's (2047 (I[+1] - I[-1]) + 913 (I[+2] - I[-2]) + 112 (I[+3] - I[-3])) / 8418, a
    /// smoothing derivative (vpImageFilter::derivativeFilterX/Y), for ViSP's numbers.
    Visp7,
}

impl Stencil {
    /// How many pixels on each side the stencil reads.
    pub fn reach(self) -> usize {
        match self {
            Stencil::FivePoint => 2,
            Stencil::Visp7 => 3,
        }
    }
}

/// `out[j] = scale · stencil(f)` at each j, with `f(d)[j]` the value at offset d from the
/// j-th point, the stencil's sum in the order its documentation writes it, then the division
/// (the same bits on every path), along slices so that the loop vectorises.
#[inline(always)]
pub(crate) fn derivative<'a>(stencil: Stencil, scale: f64, f: impl Fn(isize) -> &'a [f64], out: &mut [f64]) {
    let n = out.len();
    let (m1, p1, m2, p2) = (&f(-1)[..n], &f(1)[..n], &f(-2)[..n], &f(2)[..n]);
    match stencil {
        Stencil::FivePoint => {
            for j in 0..n {
                out[j] = scale * ((m2[j] - 8.0 * m1[j] + 8.0 * p1[j] - p2[j]) / 12.0);
            }
        }
        Stencil::Visp7 => {
            let (m3, p3) = (&f(-3)[..n], &f(3)[..n]);
            for j in 0..n {
                out[j] =
                    scale * ((2047.0 * (p1[j] - m1[j]) + 913.0 * (p2[j] - m2[j]) + 112.0 * (p3[j] - m3[j])) / 8418.0);
            }
        }
    }
}

/// Whether any of the values is NaN or infinite (a branch-free pass that vectorises).
#[inline(always)]
pub(crate) fn any_non_finite(values: &[f64]) -> bool {
    values.iter().fold(false, |bad, v| bad | !v.is_finite())
}

/// An image's interior pixels and their gradient, (I, Ix, Iy), row by row.
pub(crate) type Interior = (Vec<f64>, Vec<f64>, Vec<f64>);

/// The interior pixels of `img` (all but `border` on each side, row by row) and their
/// gradient in normalized coordinates, (I, px ∂I/∂u, py ∂I/∂v); the caller checked the
/// border against the stencil's reach and the image's size. An error if any is not finite.
pub(crate) fn gradients<T: Pixel>(
    geom: &Geometry,
    img: ImageView<'_, T>,
    border: usize,
    stencil: Stencil,
) -> Result<Interior, Error> {
    crate::simd::arch().dispatch(Gradients { geom, img, border, stencil })
}

/// The pass of `gradients`, compiled for the SIMD level (the stencil's loops vectorise; the
/// same bits at every level).
struct Gradients<'a, 'b, T: Pixel> {
    geom: &'a Geometry,
    img: ImageView<'b, T>,
    border: usize,
    stencil: Stencil,
}

impl<T: Pixel> WithSimd for Gradients<'_, '_, T> {
    type Output = Result<Interior, Error>;

    #[inline(always)]
    fn with_simd<S: Simd>(self, _simd: S) -> Self::Output {
        let Gradients { geom, img, border, stencil } = self;
        let (w, h) = (geom.width, geom.height);
        let mut full = vec![0.0; w * h];
        for (r, line) in full.chunks_exact_mut(w).enumerate() {
            img.row_to_f64(r, line);
        }
        let inner = w - 2 * border;
        let n = inner * (h - 2 * border);
        let (mut values, mut gx, mut gy) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for (i, r) in (border..h - border).enumerate() {
            let at = r * w + border;
            let centre = &full[r * w..][..w];
            let k = i * inner..(i + 1) * inner;
            values[k.clone()].copy_from_slice(&centre[border..w - border]);
            derivative(
                stencil,
                geom.px,
                |d| &centre[border.wrapping_add_signed(d)..],
                &mut gx[k.clone()],
            );
            derivative(
                stencil,
                geom.py,
                |d| &full[at.wrapping_add_signed(d * w as isize)..],
                &mut gy[k],
            );
        }
        if any_non_finite(&values) | any_non_finite(&gx) | any_non_finite(&gy) {
            return Err(Error::NonFinite);
        }
        Ok((values, gx, gy))
    }
}

/// The checks of a luminance-type feature's border: at least the stencil's reach, and
/// something left of the image.
pub(crate) fn check_border(geom: &Geometry, border: usize, stencil: Stencil) -> Result<(), Error> {
    if border < stencil.reach() {
        return Err(Error::BadParameter(format!(
            "border must be at least {} pixels (the gradient stencil), got {border}",
            stencil.reach()
        )));
    }
    if 2 * border >= geom.width || 2 * border >= geom.height {
        return Err(Error::BadParameter(format!(
            "a border of {border} pixels leaves nothing of a {}x{} image",
            geom.width, geom.height
        )));
    }
    Ok(())
}

impl Luminance {
    /// `border`: pixels left out on each side (at least the stencil's reach).
    pub fn new<T: Pixel>(
        geom: Geometry,
        desired: ImageView<'_, T>,
        plane: [f64; 3],
        border: usize,
        stencil: Stencil,
    ) -> Result<Self, Error> {
        geom.validate()?;
        if desired.rows() != geom.height || desired.cols() != geom.width {
            return Err(Error::ShapeMismatch {
                expected: (geom.height, geom.width),
                got: (desired.rows(), desired.cols()),
            });
        }
        check_border(&geom, border, stencil)?;
        if let Some(v) = plane.iter().find(|v| !v.is_finite()) {
            return Err(Error::BadParameter(format!(
                "plane (A, B, C) must be finite, found {v}"
            )));
        }
        let interior = gradients(&geom, desired, border, stencil)?;
        Self::from_interior(geom, interior, plane, border)
    }

    /// The feature of a desired image given as its interior values and their gradient in
    /// normalized coordinates (row by row, as `gradients` returns them): how a filtered image
    /// with an analytic gradient (PGM-VS's Gaussian mixture, pgm.rs) reuses this one's sums.
    pub fn from_interior(geom: Geometry, interior: Interior, plane: [f64; 3], border: usize) -> Result<Self, Error> {
        geom.validate()?;
        let (i_star, gx, gy) = interior;
        let n = (geom.width.saturating_sub(2 * border)) * (geom.height.saturating_sub(2 * border));
        if n == 0 || i_star.len() != n || gx.len() != n || gy.len() != n {
            return Err(Error::BadParameter(format!(
                "the interior must hold {n} values and gradients, got {}, {}, {}",
                i_star.len(),
                gx.len(),
                gy.len()
            )));
        }
        if let Some(v) = plane.iter().find(|v| !v.is_finite()) {
            return Err(Error::BadParameter(format!(
                "plane (A, B, C) must be finite, found {v}"
            )));
        }
        if i_star.iter().chain(&gx).chain(&gy).any(|v| !v.is_finite()) {
            return Err(Error::NonFinite);
        }
        let w = geom.width;
        let xs: Vec<f64> = (border..w - border).map(|c| (c as f64 - geom.u0) / geom.px).collect();
        let xs2 = xs.iter().map(|x| x * x).collect();
        let mut lum = Luminance {
            geom,
            border,
            i_star,
            ix: gx,
            iy: gy,
            xs,
            xs2,
            plane,
            h: [0.0; 36],
        };
        lum.h = lum.hessian_sum();
        if lum.h.iter().any(|v| !v.is_finite()) {
            return Err(Error::NonFinite);
        }
        Ok(lum)
    }

    /// Calls `f(k, rows)` for consecutive blocks of rows of L_I, k the first one's index.
    #[inline(always)]
    pub(crate) fn for_each_block(&self, block: usize, mut f: impl FnMut(usize, &[[f64; 6]])) {
        // Row by row: y once a row (a division per pixel, and two integer ones for the row and
        // column, were most of a robust step's time).
        let (inner, n) = (self.xs.len(), self.len());
        let mut rows = Vec::with_capacity(block.min(n));
        let (mut first, mut k) = (0, 0);
        for r in self.border..self.border + n / inner {
            let y = (r as f64 - self.geom.v0) / self.geom.py;
            for &x in &self.xs {
                rows.push(l_row(self.plane, x, y, self.ix[k], self.iy[k]));
                k += 1;
                if rows.len() == block || k == n {
                    f(first, &rows);
                    first = k;
                    rows.clear();
                }
            }
        }
    }

    /// H = L_Iᵀ L_I, by faer's product, block by block.
    fn hessian_sum(&self) -> [f64; 36] {
        let mut hm = Mat::<f64>::zeros(6, 6);
        self.for_each_block(H_BLOCK, |_, rows| {
            let l = faer::MatRef::from_row_major_slice(rows.as_flattened(), rows.len(), 6);
            matmul(hm.as_mut(), Accum::Add, l.transpose(), l, 1.0, Par::Seq);
        });
        core::array::from_fn(|i| hm[(i / 6, i % 6)])
    }

    /// H = L_Iᵀ L_I at the desired image, row-major 6 x 6.
    pub fn hessian(&self) -> [f64; 36] {
        self.h
    }

    /// Number of pixels in the feature.
    pub fn len(&self) -> usize {
        self.i_star.len()
    }

    pub fn is_empty(&self) -> bool {
        self.i_star.is_empty()
    }

    /// `(L_Iᵀ (I - I*), Σ (I - I*)²)` for the current image.
    pub fn project<T: Pixel>(&self, img: ImageView<'_, T>) -> Result<([f64; 6], f64), Error> {
        let (w, h, b) = (self.geom.width, self.geom.height, self.border);
        if img.rows() != h || img.cols() != w {
            return Err(Error::ShapeMismatch { expected: (h, w), got: (img.rows(), img.cols()) });
        }
        self.project_rows(|r, row_buf| match img.row_slice(r) {
            Some(row) => {
                for (d, &i) in row_buf.iter_mut().zip(&row[b..w - b]) {
                    *d = i.to_f64();
                }
            }
            None => {
                for (c, d) in row_buf.iter_mut().enumerate() {
                    *d = img.get(r, b + c).to_f64();
                }
            }
        })
    }

    /// `project` of the float64 image whose row r `render_row(r, buf)` writes (`width`
    /// pixels), the same bits, without the image: each interior row is rendered, then summed
    /// (the simulator's fused pass).
    pub fn project_rendered(&self, render_row: &dyn Fn(usize, &mut [f64])) -> Result<([f64; 6], f64), Error> {
        let (w, b) = (self.geom.width, self.border);
        let mut full = vec![0.0f64; w];
        self.project_rows(|r, row_buf| {
            render_row(r, &mut full);
            row_buf.copy_from_slice(&full[b..w - b]);
        })
    }

    /// The pass of `project`, with `fill(r, buf)` writing the interior of image row r as f64.
    fn project_rows(&self, mut fill: impl FnMut(usize, &mut [f64])) -> Result<([f64; 6], f64), Error> {
        let (w, h, b) = (self.geom.width, self.geom.height, self.border);
        // Per row: S[p] = Σ_c x^p e Ix and T[p] = Σ_c x^p e Iy for p <= 2, e = I - I*;
        // then the moments Mx_pq, My_pq (p + q <= 2) with the row's y.
        let inner = w - 2 * b;
        let (mut mx, mut my) = ([0.0f64; 6], [0.0f64; 6]); // [00, 10, 01, 20, 11, 02]
        let mut ssd = 0.0;
        let mut row_buf = vec![0.0f64; inner];
        let arch = crate::simd::arch();
        for (j, r) in (b..h - b).enumerate() {
            fill(r, &mut row_buf);
            let range = j * inner..(j + 1) * inner;
            let (is, ixs, iys) = (&self.i_star[range.clone()], &self.ix[range.clone()], &self.iy[range]);
            let (s, t, sq) = arch.dispatch(RowSums {
                row: &row_buf,
                is,
                ix: ixs,
                iy: iys,
                xs: &self.xs,
                xs2: &self.xs2,
            });
            let y = (r as f64 - self.geom.v0) / self.geom.py;
            for (m, u) in [(&mut mx, &s), (&mut my, &t)] {
                m[0] += u[0];
                m[1] += u[1];
                m[2] += y * u[0];
                m[3] += u[2];
                m[4] += y * u[1];
                m[5] += y * y * u[0];
            }
            ssd += sq;
        }
        if !(ssd.is_finite() && mx.iter().chain(&my).all(|v| v.is_finite())) {
            return Err(Error::NonFinite);
        }
        let [a, bb, c] = self.plane;
        let (x00, x10, x01, x20, x11) = (mx[0], mx[1], mx[2], mx[3], mx[4]);
        let (y00, y10, y01, y11, y02) = (my[0], my[1], my[2], my[4], my[5]);
        let g = [
            a * x10 + bb * x01 + c * x00,
            a * y10 + bb * y01 + c * y00,
            -(a * x20 + bb * x11 + c * x10 + a * y11 + bb * y02 + c * y01),
            -x11 - y00 - y02,
            x00 + x20 + y11,
            -x01 + y10,
        ];
        Ok((g, ssd))
    }

    /// L_I as rows (N x 6), built on request (tests, inspection, and the (N, 6) array the
    /// Python layer asks for).
    pub fn interaction_rows(&self) -> Vec<[f64; 6]> {
        let mut out = Vec::with_capacity(self.len());
        self.for_each_block(H_BLOCK, |_, rows| out.extend_from_slice(rows));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 12 x 9 camera and the ramp I = 3u + 2v on it.
    fn ramp() -> (Geometry, Vec<f64>) {
        let g = Geometry { width: 12, height: 9, px: 100.0, py: 80.0, u0: 6.0, v0: 4.0 };
        let img = (0..9)
            .flat_map(|r| (0..12).map(move |c| 3.0 * c as f64 + 2.0 * r as f64))
            .collect();
        (g, img)
    }

    #[test]
    fn both_stencils_are_exact_on_a_ramp() {
        // I = 3u + 2v: both stencils give Ix = 3 px, Iy = 2 py (their weights sum to one slope).
        let (g, img) = ramp();
        let view = ImageView::from_slice(&img, 9, 12).unwrap();
        let five = Luminance::new(g, view, [0.1, -0.2, 1.5], 3, Stencil::FivePoint).unwrap();
        let seven = Luminance::new(g, view, [0.1, -0.2, 1.5], 3, Stencil::Visp7).unwrap();
        for (a, b) in five.interaction_rows().iter().zip(seven.interaction_rows()) {
            for j in 0..6 {
                assert!((a[j] - b[j]).abs() < 1e-12 * a[j].abs().max(1.0));
            }
        }
    }

    #[test]
    fn the_visp_stencil_is_visps_formula() {
        // On I = u³ the stencils differ: 5-point is exact (3 u²), ViSP's smooths.
        let g = Geometry { width: 12, height: 9, px: 1.0, py: 1.0, u0: 0.0, v0: 0.0 };
        let img: Vec<f64> = (0..9).flat_map(|_| (0..12).map(|c| (c as f64).powi(3))).collect();
        let view = ImageView::from_slice(&img, 9, 12).unwrap();
        let five = Luminance::new(g, view, [0.0, 0.0, 1.0], 3, Stencil::FivePoint).unwrap();
        let seven = Luminance::new(g, view, [0.0, 0.0, 1.0], 3, Stencil::Visp7).unwrap();
        let c = 5.0f64; // interior pixel (row 3, column 5): index 2 of the interior row
        let f = |k: f64| (c + k).powi(3);
        let visp = (2047.0 * (f(1.0) - f(-1.0)) + 913.0 * (f(2.0) - f(-2.0)) + 112.0 * (f(3.0) - f(-3.0))) / 8418.0;
        // Column 0 of L_I is Ix/Z with 1/Z = 1.
        assert!((five.interaction_rows()[2][0] - 3.0 * c * c).abs() < 1e-12);
        assert!((seven.interaction_rows()[2][0] - visp).abs() < 1e-12);
        assert!((visp - 3.0 * c * c).abs() > 0.5);
    }

    #[test]
    fn rows_follow_eq11_for_a_linear_ramp() {
        crate::simd::testing::each_level(|level| {
            // I = 3u + 2v: Ix = 3 px, Iy = 2 py exactly (the stencil is exact on polynomials).
            let (g, img) = ramp();
            let lum = Luminance::new(
                g,
                ImageView::from_slice(&img, 9, 12).unwrap(),
                [0.1, -0.2, 1.5],
                2,
                Stencil::FivePoint,
            )
            .unwrap();
            let rows = lum.interaction_rows();
            assert_eq!(rows.len(), 8 * 5);
            let (r, c) = (3usize, 7usize); // pixel -> index in the interior
            let k = (r - 2) * 8 + (c - 2);
            let (x, y) = ((c as f64 - 6.0) / 100.0, (r as f64 - 4.0) / 80.0);
            let (ix, iy, iz) = (300.0, 160.0, 0.1 * x - 0.2 * y + 1.5);
            let want = [
                ix * iz,
                iy * iz,
                -(x * ix + y * iy) * iz,
                -x * y * ix - (1.0 + y * y) * iy,
                (1.0 + x * x) * ix + x * y * iy,
                -y * ix + x * iy,
            ];
            for j in 0..6 {
                assert!(
                    (rows[k][j] - want[j]).abs() < 1e-9 * want[j].abs().max(1.0),
                    "{level:?} col {j}: {} vs {}",
                    rows[k][j],
                    want[j]
                );
            }
            // L_Iᵀ e against a plain sum, and the SSD.
            let cur: Vec<f64> = img.iter().enumerate().map(|(i, v)| v + (i % 7) as f64).collect();
            let (gvec, ssd) = lum.project(ImageView::from_slice(&cur, 9, 12).unwrap()).unwrap();
            let mut want_g = [0.0; 6];
            let mut want_ssd = 0.0;
            let mut kk = 0;
            for r in 2..7 {
                for c in 2..10 {
                    let e = ((r * 12 + c) % 7) as f64;
                    for j in 0..6 {
                        want_g[j] += rows[kk][j] * e;
                    }
                    want_ssd += e * e;
                    kk += 1;
                }
            }
            for j in 0..6 {
                assert!(
                    (gvec[j] - want_g[j]).abs() < 1e-9 * want_g[j].abs().max(1.0),
                    "{level:?} g{j}"
                );
            }
            assert!((ssd - want_ssd).abs() < 1e-9, "{level:?} ssd");
        });
    }

    #[test]
    fn bad_input_is_an_error() {
        let g = Geometry { width: 12, height: 9, px: 100.0, py: 80.0, u0: 6.0, v0: 4.0 };
        let img = vec![1.0; 108];
        let v = ImageView::from_slice(&img, 9, 12).unwrap();
        assert!(Luminance::new(g, v, [0.0, 0.0, 1.0], 1, Stencil::FivePoint).is_err());
        assert!(Luminance::new(g, v, [0.0, 0.0, 1.0], 2, Stencil::Visp7).is_err()); // reaches 3
        assert!(Luminance::new(g, v, [0.0, 0.0, 1.0], 5, Stencil::FivePoint).is_err());
        assert!(Luminance::new(g, v, [0.0, f64::NAN, 1.0], 2, Stencil::FivePoint).is_err());
        let lum = Luminance::new(g, v, [0.0, 0.0, 1.0], 2, Stencil::FivePoint).unwrap();
        let mut bad = img.clone();
        bad[50] = f64::NAN;
        assert_eq!(
            lum.project(ImageView::from_slice(&bad, 9, 12).unwrap()).unwrap_err(),
            Error::NonFinite
        );
        assert!(lum.project(ImageView::from_slice(&img[..96], 8, 12).unwrap()).is_err());
    }
}
