//! The moment engine: precomputes what depends only on camera, order and weight, then turns
//! images into moments `m[p][q] = Σ x^p y^q w(x, y) I(x, y) dA`, zero where p + q > order.

use crate::error::Error;
use crate::image::{ImageView, Pixel};
use crate::kernel::{self, Fold, FoldedRow, Tables, PAD};
use crate::quad::{self, QuadTables, RowPair};
use rayon::prelude::*;

/// Highest moment order the engine computes (x^p stays far from overflow for any sane camera).
pub const MAX_ORDER: usize = 40;

/// Image size and pinhole intrinsics: `x = (u - u0) / px`, `y = (v - v0) / py` at pixel
/// centres `u = column`, `v = row`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    pub width: usize,
    pub height: usize,
    pub px: f64,
    pub py: f64,
    pub u0: f64,
    pub v0: f64,
}

impl Geometry {
    pub fn validate(&self) -> Result<(), Error> {
        if self.width == 0 || self.height == 0 {
            return Err(Error::BadParameter(format!(
                "camera size must be positive, got {}x{}",
                self.width, self.height
            )));
        }
        for (name, v) in [("px", self.px), ("py", self.py)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::BadParameter(format!("{name} must be finite and > 0, got {v}")));
            }
        }
        for (name, v) in [("u0", self.u0), ("v0", self.v0)] {
            if !v.is_finite() {
                return Err(Error::BadParameter(format!("{name} must be finite, got {v}")));
            }
        }
        Ok(())
    }

    /// Area of one pixel in normalized coordinates.
    pub fn pixel_area(&self) -> f64 {
        1.0 / (self.px * self.py)
    }
}

/// f64 values from a 64-byte boundary: the kernels' 512-bit loads of the power table and the
/// weight rows never straddle two cache lines (with Vec's 16-byte alignment they did, and the
/// pass ran at 85 or 95 µs depending on where the allocator put them).
struct Aligned {
    lines: Vec<Line>,
    len: usize,
}

#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct Line([f64; PAD]);

impl Aligned {
    fn from_vec(v: Vec<f64>) -> Self {
        let mut lines = vec![Line([0.0; PAD]); v.len().div_ceil(PAD)];
        for (i, x) in v.iter().enumerate() {
            lines[i / PAD].0[i % PAD] = *x;
        }
        Aligned { lines, len: v.len() }
    }

    fn as_slice(&self) -> &[f64] {
        // SAFETY: Line is repr(C) [f64; PAD] (size 64, no padding), so the lines are
        // lines.len() * PAD contiguous, initialised f64, of which the first len are ours.
        unsafe { std::slice::from_raw_parts(self.lines.as_ptr() as *const f64, self.len) }
    }
}

pub struct MomentEngine {
    geom: Geometry,
    order: usize,
    fold: Fold,
    half_padded: usize,
    /// Powers of the folded, centred abscissae ξ (see kernel::Tables).
    xipow: Aligned,
    /// x* = (c* - u0) / px: x = ξ + x*.
    x_shift: f64,
    ypow: Vec<f64>,
    weight: Option<FoldedWeight>,
    /// The fast path (see quad): rows paired about r*, η^q per pair, y = η + y_shift; None
    /// when the weight is not the same at (±ξ, ±η).
    quad: Option<QuadRows>,
}

struct QuadRows {
    pairs: Vec<RowPair>,
    etapow: Vec<f64>,
    y_shift: f64,
}

/// The weight map in folded column order (see kernel::Fold), with identical rows stored once:
/// a weight even in y about a principal point on the pixel grid (radial, or any polynomial
/// with even powers of y) needs half the rows, and one even in x about the fold centre one
/// value per folded column, so the map read in every pass stays in L2.
struct FoldedWeight {
    /// Distinct rows, `half` values each (twice that, right then left, if asymmetric), every
    /// row from a 64-byte boundary: `stride` (half rounded up to PAD) apart.
    rows: Aligned,
    stride: usize,
    symmetric: bool,
    /// Image row -> distinct row.
    index: Vec<usize>,
}

impl FoldedWeight {
    fn new(map: &[f64], fold: &Fold) -> Self {
        let width = fold.width;
        let symmetric = map
            .chunks_exact(width)
            .all(|row| (0..fold.both).all(|k| row[fold.right(k).unwrap()] == row[fold.left(k).unwrap()]));
        let mut seen: std::collections::HashMap<Vec<u64>, usize> = std::collections::HashMap::new();
        let stride = fold.half.div_ceil(PAD) * PAD;
        let pad = |rows: &mut Vec<f64>| rows.resize(rows.len().next_multiple_of(PAD), 0.0);
        let mut rows = Vec::new();
        let index = map
            .chunks_exact(width)
            .map(|row| {
                let key: Vec<u64> = row.iter().map(|v| v.to_bits()).collect();
                let next = seen.len();
                *seen.entry(key).or_insert_with(|| {
                    let side = |c: Option<usize>| c.map_or(0.0, |c| row[c]);
                    if symmetric {
                        rows.extend((0..fold.half).map(|k| side(fold.right(k).or(fold.left(k)))));
                        pad(&mut rows);
                    } else {
                        rows.extend((0..fold.half).map(|k| side(fold.right(k))));
                        pad(&mut rows);
                        rows.extend((0..fold.half).map(|k| side(fold.left(k))));
                        pad(&mut rows);
                    }
                    next
                })
            })
            .collect();
        FoldedWeight { rows: Aligned::from_vec(rows), stride, symmetric, index }
    }

    fn row(&self, r: usize, half: usize) -> FoldedRow<'_> {
        let (u, rows) = (self.index[r], self.rows.as_slice());
        if self.symmetric {
            FoldedRow::Symmetric(&rows[u * self.stride..u * self.stride + half])
        } else {
            let base = u * 2 * self.stride;
            FoldedRow::Asymmetric(
                &rows[base..base + half],
                &rows[base + self.stride..base + self.stride + half],
            )
        }
    }
}

/// The w x h float64 image whose row r `render_row(r, buf)` writes (the fused passes that
/// render the image whole, then measure it).
pub(crate) fn rendered(w: usize, h: usize, render_row: &dyn Fn(usize, &mut [f64])) -> Vec<f64> {
    let mut img = vec![0.0f64; w * h];
    img.chunks_exact_mut(w)
        .enumerate()
        .for_each(|(r, row)| render_row(r, row));
    img
}

impl MomentEngine {
    /// `weight`: row-major `height * width` map of w(x, y), or None for w = 1.
    pub fn new(geom: Geometry, order: usize, weight: Option<Vec<f64>>) -> Result<Self, Error> {
        geom.validate()?;
        if order > MAX_ORDER {
            return Err(Error::BadParameter(format!(
                "order must be at most {MAX_ORDER}, got {order}"
            )));
        }
        if let Some(w) = &weight {
            if w.len() != geom.width * geom.height {
                return Err(Error::BadParameter(format!(
                    "weight map has {} values, the camera has {}x{} = {} pixels",
                    w.len(),
                    geom.height,
                    geom.width,
                    geom.width * geom.height
                )));
            }
            if let Some(bad) = w.iter().find(|v| !v.is_finite()) {
                return Err(Error::BadParameter(format!(
                    "weight map must be finite everywhere, found {bad}"
                )));
            }
        }
        let n = order + 1;
        // Fold the columns about c*, the multiple of 1/2 nearest to u0 (see kernel::Fold).
        let fold = Fold::new(geom.width, geom.u0);
        let half_padded = fold.half.div_ceil(PAD) * PAD;
        let mut xipow = vec![0.0; n * half_padded];
        for k in 0..fold.half {
            let xi = if fold.folded {
                ((2 * (fold.right0 + k) as i64 - fold.c2) as f64 / 2.0) / geom.px
            } else {
                ((fold.right0 + k) as f64 - geom.u0) / geom.px
            };
            let (chunk, lane) = (k / PAD, k % PAD);
            let mut xp = 1.0;
            for p in 0..n {
                xipow[(chunk * n + p) * PAD + lane] = xp;
                xp *= xi;
            }
        }
        let x_shift = if fold.folded {
            (fold.c2 as f64 / 2.0 - geom.u0) / geom.px
        } else {
            0.0
        };
        let mut ypow = vec![0.0; geom.height * n];
        for r in 0..geom.height {
            let y = (r as f64 - geom.v0) / geom.py;
            let mut yq = 1.0;
            for q in 0..n {
                ypow[r * n + q] = yq;
                yq *= y;
            }
        }
        let weight = weight.map(|w| FoldedWeight::new(&w, &fold));
        let (pairs, eta, y_shift) = quad::row_pairs(geom.height, geom.v0, geom.py);
        let even_in_y = |w: &FoldedWeight| {
            w.symmetric
                && pairs.iter().all(|pr| match (pr.top, pr.bottom) {
                    (Some(t), Some(b)) => w.index[t] == w.index[b],
                    _ => true,
                })
        };
        let quad = (fold.folded && n <= quad::MAX_N && weight.as_ref().is_none_or(even_in_y)).then(|| QuadRows {
            etapow: eta
                .iter()
                .flat_map(|&e| (0..n).scan(1.0, move |v, _| Some(std::mem::replace(v, *v * e))))
                .collect(),
            pairs,
            y_shift,
        });
        Ok(MomentEngine {
            geom,
            order,
            fold,
            half_padded,
            xipow: Aligned::from_vec(xipow),
            x_shift,
            ypow,
            weight,
            quad,
        })
    }

    pub fn geometry(&self) -> &Geometry {
        &self.geom
    }

    pub fn order(&self) -> usize {
        self.order
    }

    /// Number of distinct weight-map rows stored (None for the uniform weight).
    pub fn distinct_weight_rows(&self) -> Option<usize> {
        self.weight.as_ref().map(|w| {
            let per_row = if w.symmetric { w.stride } else { 2 * w.stride };
            w.rows.as_slice().len() / per_row
        })
    }

    /// Whether images go through the AVX-512 pass folded in both axes (see quad): the SIMD
    /// level (crate::simd) is AVX-512, the weight is the same at (±ξ, ±η), the image is
    /// folded and order <= 10.
    pub fn fast_path(&self) -> bool {
        self.quad.is_some() && self.fold.folded && quad::available()
    }

    /// Whether the weight is stored once per folded column (even in x about the fold centre).
    pub fn weight_is_folded_symmetric(&self) -> Option<bool> {
        self.weight.as_ref().map(|w| w.symmetric)
    }

    /// Moments of `img` in ξ (see kernel::Fold), un-scaled: the kernel's part. Returns the
    /// ordinate shift still to apply (non-zero only from the fast path, which works in η).
    fn raw<T: Pixel>(&self, img: ImageView<'_, T>, m: &mut [f64]) -> f64 {
        let half = self.fold.half;
        if let Some(y_shift) = self.with_quad(|tables| quad::raw_moments(tables, img, m)) {
            return y_shift;
        }
        let weight_row = |r: usize| match &self.weight {
            None => FoldedRow::Uniform,
            Some(w) => w.row(r, half),
        };
        let tables = Tables {
            n: self.order + 1,
            fold: self.fold,
            half_padded: self.half_padded,
            xipow: self.xipow.as_slice(),
            ypow: &self.ypow,
            weight_row: &weight_row,
        };
        kernel::raw_moments(&tables, img, m);
        0.0
    }

    fn check_shape<T: Pixel>(&self, img: &ImageView<'_, T>) -> Result<(), Error> {
        if img.rows() == 0 || img.cols() == 0 {
            return Err(Error::Empty);
        }
        if img.rows() != self.geom.height || img.cols() != self.geom.width {
            return Err(Error::ShapeMismatch {
                expected: (self.geom.height, self.geom.width),
                got: (img.rows(), img.cols()),
            });
        }
        Ok(())
    }

    /// Moments of one image: a row-major (order+1) x (order+1) array, `m[p * (order+1) + q]`.
    pub fn moments<T: Pixel>(&self, img: ImageView<'_, T>) -> Result<Vec<f64>, Error> {
        self.check_shape(&img)?;
        let n = self.order + 1;
        let mut m = vec![0.0; n * n];
        let y_shift = self.raw(img, &mut m);
        self.finish(m, y_shift)
    }

    /// The moments of the float64 image whose row r `render_row(r, buf)` writes (`width`
    /// pixels), the same bits as `moments` of that image. Where the AVX-512 pass applies
    /// (`fast_path`) the image is never held: each pair of rows is rendered and measured in
    /// turn, in L1. Elsewhere the image is rendered whole, then measured.
    pub fn moments_rendered(&self, render_row: &dyn Fn(usize, &mut [f64])) -> Result<Vec<f64>, Error> {
        let n = self.order + 1;
        let mut m = vec![0.0; n * n];
        if let Some(y_shift) = self.with_quad(|tables| quad::raw_moments_rendered(tables, render_row, &mut m)) {
            return self.finish(m, y_shift);
        }
        let (w, h) = (self.geom.width, self.geom.height);
        let img = rendered(w, h, render_row);
        self.moments(ImageView::from_slice(&img, h, w).expect("h * w pixels"))
    }

    /// `(moments, squares.moments of its square)` of the float64 image whose row r
    /// `render_row(r, buf)` writes, the same bits as the two passes over the image and its
    /// square (np.square: x * x): the lighting-invariant moment features' two sets. The image
    /// is rendered once, whole, then measured twice.
    pub fn moments_and_squares_rendered(
        &self,
        squares: &MomentEngine,
        render_row: &dyn Fn(usize, &mut [f64]),
    ) -> Result<(Vec<f64>, Vec<f64>), Error> {
        let (w, h) = (self.geom.width, self.geom.height);
        if squares.geom != self.geom {
            return Err(Error::BadParameter("the squares' engine has another camera".into()));
        }
        let mut img = rendered(w, h, render_row);
        let m = self.moments(ImageView::from_slice(&img, h, w).expect("h * w pixels"))?;
        img.iter_mut().for_each(|v| *v *= *v);
        let n = squares.moments(ImageView::from_slice(&img, h, w).expect("h * w pixels"))?;
        Ok((m, n))
    }

    /// `pass(tables)` with the AVX-512 pass's tables (see quad), and the ordinate shift still
    /// to apply when it ran (it returns true); None when the engine has no quad path or the
    /// pass does not apply.
    fn with_quad(&self, pass: impl FnOnce(&QuadTables<'_>) -> bool) -> Option<f64> {
        let qr = self.quad.as_ref()?;
        let half = self.fold.half;
        let weight = |pr: &RowPair| {
            self.weight.as_ref().map(|w| {
                let u = w.index[pr.bottom.or(pr.top).expect("a pair has a row")];
                &w.rows.as_slice()[u * w.stride..u * w.stride + half]
            })
        };
        let tables = QuadTables {
            n: self.order + 1,
            fold: self.fold,
            xipow: self.xipow.as_slice(),
            half_padded: self.half_padded,
            pairs: &qr.pairs,
            etapow: &qr.etapow,
            weight: &weight,
        };
        pass(&tables).then_some(qr.y_shift)
    }

    /// The moments in (x, y) from the kernel's raw sums: the shifts, dA, the finite check.
    fn finish(&self, mut m: Vec<f64>, y_shift: f64) -> Result<Vec<f64>, Error> {
        let n = self.order + 1;
        shift_abscissa(&mut m, n, self.x_shift);
        shift_ordinate(&mut m, n, y_shift);
        let da = self.geom.pixel_area();
        for v in m.iter_mut() {
            *v *= da;
        }
        // Every pixel enters m00 with the factor w·1, so a NaN or infinite pixel (or an
        // overflow) always shows up here: a free and complete check.
        if m.iter().any(|v| !v.is_finite()) {
            return Err(Error::NonFinite);
        }
        Ok(m)
    }

    /// Moments of many images on all cores (rayon); the first error wins.
    pub fn moments_batch<T: Pixel>(&self, imgs: &[ImageView<'_, T>]) -> Result<Vec<Vec<f64>>, Error> {
        for img in imgs {
            self.check_shape(img)?;
        }
        crate::pool::install(|| imgs.par_iter().map(|img| self.moments(*img)).collect())
    }
}

/// Moments in ξ to moments in x = ξ + x*: `m[p][q] = Σ_j C(p, j) x*^(p-j) m_ξ[j][q]`
/// (binomial theorem), in place. Exact no-op when x* = 0 (u0 at the image centre).
fn shift_abscissa(m: &mut [f64], n: usize, x_shift: f64) {
    if x_shift == 0.0 {
        return;
    }
    let mxi = m.to_vec();
    let mut binom = vec![0.0f64; n]; // row p of Pascal's triangle
    for p in 0..n {
        for j in (1..=p).rev() {
            binom[j] += binom[j - 1];
        }
        binom[0] = 1.0;
        for q in 0..n - p {
            // Horner in x*: Σ_j C(p, j) x*^(p-j) m_ξ[j][q], from j = 0 up.
            let mut v = 0.0;
            for j in 0..=p {
                v = v * x_shift + binom[j] * mxi[j * n + q];
            }
            m[p * n + q] = v;
        }
    }
}

/// Moments in η to moments in y = η + y*: the same binomial shift along q.
fn shift_ordinate(m: &mut [f64], n: usize, y_shift: f64) {
    if y_shift == 0.0 {
        return;
    }
    let mut t = vec![0.0; n * n];
    for p in 0..n {
        for q in 0..n {
            t[q * n + p] = m[p * n + q];
        }
    }
    shift_abscissa(&mut t, n, y_shift);
    for p in 0..n {
        for q in 0..n {
            m[p * n + q] = t[q * n + p];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn geom(width: usize, height: usize) -> Geometry {
        Geometry {
            width,
            height,
            px: 800.0,
            py: 790.0,
            u0: width as f64 / 2.0 - 0.3,
            v0: height as f64 / 2.0 + 0.7,
        }
    }

    /// Plain double loop, one moment at a time: the definition of eq. (1).
    fn naive(g: &Geometry, order: usize, img: &[f64], w: Option<&[f64]>) -> Vec<f64> {
        let n = order + 1;
        let mut m = vec![0.0; n * n];
        for p in 0..n {
            for q in 0..n - p {
                let mut s = 0.0;
                for r in 0..g.height {
                    for c in 0..g.width {
                        let x = (c as f64 - g.u0) / g.px;
                        let y = (r as f64 - g.v0) / g.py;
                        let k = r * g.width + c;
                        s += x.powi(p as i32) * y.powi(q as i32) * w.map_or(1.0, |w| w[k]) * img[k];
                    }
                }
                m[p * n + q] = s * g.pixel_area();
            }
        }
        m
    }

    fn pseudo_random(len: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..len)
            .map(|_| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 53) as f64
            })
            .collect()
    }

    fn assert_close(a: &[f64], b: &[f64], tol: f64) {
        let scale = b.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        for (k, (x, y)) in a.iter().zip(b).enumerate() {
            assert!(
                (x - y).abs() <= tol * scale.max(f64::MIN_POSITIVE),
                "entry {k}: {x} vs {y}"
            );
        }
    }

    #[test]
    fn matches_naive_sum_for_many_sizes_orders_and_weights() {
        crate::simd::testing::each_level(|level| {
            for &(w, h) in &[(1, 1), (7, 3), (8, 8), (17, 9), (33, 21), (64, 5)] {
                let g = geom(w, h);
                let img = pseudo_random(w * h, (w * 31 + h) as u64);
                let wmap = pseudo_random(w * h, 99);
                for order in [0usize, 1, 3, 8, 15, 16, 17, 23] {
                    for weight in [None, Some(wmap.clone())] {
                        let e = MomentEngine::new(g, order, weight.clone()).unwrap();
                        let m = e.moments(ImageView::from_slice(&img, h, w).unwrap()).unwrap();
                        let want = naive(&g, order, &img, weight.as_deref());
                        // Compare moment by moment relative to its own sum of magnitudes.
                        let n = order + 1;
                        for p in 0..n {
                            for q in 0..n {
                                let (got, exp) = (m[p * n + q], want[p * n + q]);
                                if p + q > order {
                                    assert_eq!(got, 0.0);
                                    continue;
                                }
                                let absum = naive_abs(&g, p, q, &img, weight.as_deref());
                                assert!(
                                    (got - exp).abs() <= 1e-13 * absum,
                                    "{level:?} {w}x{h} order {order} m{p}{q}: {got} vs {exp}"
                                );
                            }
                        }
                    }
                }
            }
        });
    }

    fn naive_abs(g: &Geometry, p: usize, q: usize, img: &[f64], w: Option<&[f64]>) -> f64 {
        let mut s = 0.0;
        for r in 0..g.height {
            for c in 0..g.width {
                let x = (c as f64 - g.u0) / g.px;
                let y = (r as f64 - g.v0) / g.py;
                let k = r * g.width + c;
                s += (x.powi(p as i32) * y.powi(q as i32) * w.map_or(1.0, |w| w[k]) * img[k]).abs();
            }
        }
        s * g.pixel_area() + f64::MIN_POSITIVE
    }

    #[test]
    fn strided_views_and_dtypes_agree() {
        crate::simd::testing::each_level(|_| {
            let (w, h) = (19, 11);
            let g = geom(w, h);
            let e = MomentEngine::new(g, 5, None).unwrap();
            let bytes: Vec<u8> = (0..w * h).map(|k| (k * 37 % 251) as u8).collect();
            let floats: Vec<f64> = bytes.iter().map(|&b| b as f64).collect();
            let m8 = e.moments(ImageView::from_slice(&bytes, h, w).unwrap()).unwrap();
            let mf = e.moments(ImageView::from_slice(&floats, h, w).unwrap()).unwrap();
            assert_eq!(m8, mf);
            // The transpose of a (w, h) buffer, read with strides, is the same image.
            let mut t = vec![0.0; w * h];
            for r in 0..h {
                for c in 0..w {
                    t[c * h + r] = floats[r * w + c];
                }
            }
            let view = unsafe { ImageView::from_raw(t.as_ptr(), h, w, 1, h as isize) };
            assert_close(&e.moments(view).unwrap(), &mf, 1e-15);
            // Rows read bottom-up through a negative stride.
            let last = unsafe { floats.as_ptr().add((h - 1) * w) };
            let flipped_img: Vec<f64> = (0..h).rev().flat_map(|r| floats[r * w..(r + 1) * w].to_vec()).collect();
            let view = unsafe { ImageView::from_raw(last, h, w, -(w as isize), 1) };
            let want = e.moments(ImageView::from_slice(&flipped_img, h, w).unwrap()).unwrap();
            assert_eq!(e.moments(view).unwrap(), want);
        });
    }

    /// The fast path (both axes folded) against the definition, for a principal point on a
    /// pixel (the centre column and row are their own mirrors) and between pixels, even and
    /// odd sizes, every pixel type, strided views, and weights symmetric or not about it.
    #[test]
    fn fast_path_matches_naive_sum() {
        crate::simd::testing::each_level(|level| {
            for &(w, h) in &[(8, 8), (17, 9), (40, 31), (64, 5), (33, 48)] {
                for (u0, v0) in [
                    (w as f64 / 2.0, h as f64 / 2.0),
                    ((w as f64 - 1.0) / 2.0, (h as f64 - 1.0) / 2.0),
                    (w as f64 / 2.0 + 0.5, h as f64 / 3.0),
                ] {
                    let g = Geometry { width: w, height: h, px: 30.0, py: 33.0, u0, v0 };
                    let radial: Vec<f64> = (0..h)
                        .flat_map(|r| (0..w).map(move |c| ((c as f64 - u0) / 30.0, (r as f64 - v0) / 33.0)))
                        .map(|(x, y)| (-0.7 * (x * x + y * y).powi(2)).exp())
                        .collect();
                    let bytes: Vec<u8> = (0..w * h).map(|k| (k * 37 % 251) as u8).collect();
                    let img: Vec<f64> = bytes.iter().map(|&b| b as f64).collect();
                    for order in [0usize, 1, 3, 8, 10, 11] {
                        for weight in [None, Some(radial.clone())] {
                            let e = MomentEngine::new(g, order, weight.clone()).unwrap();
                            // The radial weight is even about (u0, v0) only on the half-pixel grid.
                            let grid = (2.0 * v0).fract() == 0.0;
                            assert_eq!(quad::available(), level == crate::simd::Level::Avx512);
                            if quad::available() && order <= 10 {
                                assert_eq!(
                                    e.fast_path(),
                                    weight.is_none() || grid,
                                    "{level:?} {w}x{h} ({u0}, {v0}) order {order}"
                                );
                            }
                            let m = e.moments(ImageView::from_slice(&img, h, w).unwrap()).unwrap();
                            let want = naive(&g, order, &img, weight.as_deref());
                            let n = order + 1;
                            for p in 0..n {
                                for q in 0..n - p {
                                    let absum = naive_abs(&g, p, q, &img, weight.as_deref());
                                    let (got, exp) = (m[p * n + q], want[p * n + q]);
                                    assert!(
                                        (got - exp).abs() <= 1e-13 * absum,
                                        "{level:?} {w}x{h} ({u0}, {v0}) order {order} m{p}{q}: {got} vs {exp}"
                                    );
                                }
                            }
                            // Every pixel type and layout gives the same bits.
                            let floats: Vec<f32> = bytes.iter().map(|&b| b as f32).collect();
                            let words: Vec<u16> = bytes.iter().map(|&b| b as u16).collect();
                            let shorts: Vec<i16> = bytes.iter().map(|&b| b as i16).collect();
                            let ints: Vec<i32> = bytes.iter().map(|&b| b as i32).collect();
                            assert_eq!(e.moments(ImageView::from_slice(&bytes, h, w).unwrap()).unwrap(), m);
                            assert_eq!(e.moments(ImageView::from_slice(&floats, h, w).unwrap()).unwrap(), m);
                            assert_eq!(e.moments(ImageView::from_slice(&words, h, w).unwrap()).unwrap(), m);
                            assert_eq!(e.moments(ImageView::from_slice(&shorts, h, w).unwrap()).unwrap(), m);
                            assert_eq!(e.moments(ImageView::from_slice(&ints, h, w).unwrap()).unwrap(), m);
                            let mut t = vec![0.0; w * h];
                            for r in 0..h {
                                for c in 0..w {
                                    t[c * h + r] = img[r * w + c];
                                }
                            }
                            let view = unsafe { ImageView::from_raw(t.as_ptr(), h, w, 1, h as isize) };
                            assert_eq!(e.moments(view).unwrap(), m);
                            // Rows handed over one at a time (the fused render pass): the same bits.
                            let rows = |r: usize, out: &mut [f64]| out.copy_from_slice(&img[r * w..(r + 1) * w]);
                            assert_eq!(e.moments_rendered(&rows).unwrap(), m);
                        }
                    }
                }
            }
        });
    }

    /// Signed pixels, negative ones and the type's extremes included: the same bits as the
    /// float64 image of the same values on every path (the fast one folds, so its sums and
    /// differences of negative pixels are checked too), and the definition's value, m00 < 0
    /// included.
    #[test]
    fn signed_pixels_match_naive_sum() {
        crate::simd::testing::each_level(|level| {
            for &(w, h) in &[(8, 8), (17, 9), (40, 31)] {
                let g = Geometry {
                    width: w,
                    height: h,
                    px: 30.0,
                    py: 33.0,
                    u0: w as f64 / 2.0,
                    v0: h as f64 / 2.0,
                };
                let raw: Vec<i64> = (0..w * h).map(|k| (k as i64 * 7919) % 4001 - 2300).collect();
                let mut shorts: Vec<i16> = raw.iter().map(|&v| (v * 14) as i16).collect();
                let mut ints: Vec<i32> = raw.iter().map(|&v| (v * 900_001) as i32).collect();
                (shorts[0], shorts[1], ints[0], ints[1]) = (i16::MIN, i16::MAX, i32::MIN, i32::MAX);
                for order in [0usize, 3, 8, 12] {
                    for weight in [None, Some(pseudo_random(w * h, 3))] {
                        let e = MomentEngine::new(g, order, weight.clone()).unwrap();
                        let floats: [Vec<f64>; 2] = [
                            shorts.iter().map(|&v| v as f64).collect(),
                            ints.iter().map(|&v| v as f64).collect(),
                        ];
                        let got = [
                            e.moments(ImageView::from_slice(&shorts, h, w).unwrap()).unwrap(),
                            e.moments(ImageView::from_slice(&ints, h, w).unwrap()).unwrap(),
                        ];
                        for (m, img) in got.iter().zip(&floats) {
                            assert!(img.iter().sum::<f64>() < 0.0, "the images are mostly negative");
                            assert_eq!(m, &e.moments(ImageView::from_slice(img, h, w).unwrap()).unwrap());
                            let want = naive(&g, order, img, weight.as_deref());
                            let n = order + 1;
                            if weight.is_none() {
                                assert!(m[0] < 0.0, "m00 = {}", m[0]);
                            }
                            for p in 0..n {
                                for q in 0..n - p {
                                    let absum = naive_abs(&g, p, q, img, weight.as_deref());
                                    let (a, b) = (m[p * n + q], want[p * n + q]);
                                    assert!(
                                        (a - b).abs() <= 1e-13 * absum,
                                        "{level:?} {w}x{h} order {order} m{p}{q}: {a} vs {b}"
                                    );
                                }
                            }
                        }
                    }
                }
            }
        });
    }

    #[test]
    fn bad_input_is_an_error() {
        let g = geom(4, 3);
        let e = MomentEngine::new(g, 2, None).unwrap();
        let mut img = vec![1.0; 12];
        img[5] = f64::NAN;
        assert_eq!(
            e.moments(ImageView::from_slice(&img, 3, 4).unwrap()),
            Err(Error::NonFinite)
        );
        img[5] = f64::INFINITY;
        assert_eq!(
            e.moments(ImageView::from_slice(&img, 3, 4).unwrap()),
            Err(Error::NonFinite)
        );
        let img = vec![1.0; 12];
        assert!(matches!(
            e.moments(ImageView::from_slice(&img, 4, 3).unwrap()),
            Err(Error::ShapeMismatch { .. })
        ));
        assert_eq!(
            e.moments(ImageView::from_slice(&img[..0], 0, 4).unwrap()),
            Err(Error::Empty)
        );
        assert!(MomentEngine::new(Geometry { px: 0.0, ..g }, 2, None).is_err());
        assert!(MomentEngine::new(Geometry { u0: f64::NAN, ..g }, 2, None).is_err());
        assert!(MomentEngine::new(g, MAX_ORDER + 1, None).is_err());
        assert!(MomentEngine::new(g, 2, Some(vec![1.0; 11])).is_err());
        assert!(MomentEngine::new(g, 2, Some(vec![f64::NAN; 12])).is_err());
    }

    #[test]
    fn narrow_images_keep_full_precision_at_high_order() {
        // Width 1 and 2 with u0 a quarter pixel off the half-pixel grid: folding and shifting
        // back would lose digits (3^p); narrow images are not folded.
        for (w, u0) in [(1usize, 0.25), (1, -0.25), (2, 0.75), (3, 1.25), (7, 2.75)] {
            let g = Geometry { width: w, height: 3, px: 2.0, py: 3.0, u0, v0: 1.0 };
            let img = pseudo_random(w * 3, 4);
            let e = MomentEngine::new(g, 20, None).unwrap();
            let m = e.moments(ImageView::from_slice(&img, 3, w).unwrap()).unwrap();
            let want = naive(&g, 20, &img, None);
            for p in 0..=20 {
                let (a, b) = (m[p * 21], want[p * 21]);
                assert!(
                    (a - b).abs() <= 1e-13 * b.abs().max(1e-300),
                    "w={w} u0={u0} m{p}0: {a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn symmetric_weight_rows_are_stored_once() {
        let g = Geometry { width: 16, height: 9, px: 10.0, py: 10.0, u0: 7.5, v0: 4.0 };
        let map: Vec<f64> = (0..9)
            .flat_map(|r| (0..16).map(move |c| 1.0 / (1.0 + ((r as f64 - 4.0).powi(2) + c as f64))))
            .collect();
        let e = MomentEngine::new(g, 3, Some(map.clone())).unwrap();
        assert_eq!(e.distinct_weight_rows(), Some(5));
        let img = pseudo_random(16 * 9, 8);
        let m = e.moments(ImageView::from_slice(&img, 9, 16).unwrap()).unwrap();
        assert_close(&m, &naive(&g, 3, &img, Some(&map)), 1e-14);
    }

    #[test]
    fn batch_equals_one_by_one() {
        let (w, h) = (23, 13);
        let g = geom(w, h);
        let e = MomentEngine::new(g, 4, Some(pseudo_random(w * h, 5))).unwrap();
        let imgs: Vec<Vec<f32>> = (0..5)
            .map(|s| pseudo_random(w * h, s).iter().map(|&v| v as f32).collect())
            .collect();
        let views: Vec<_> = imgs.iter().map(|i| ImageView::from_slice(i, h, w).unwrap()).collect();
        let batch = e.moments_batch(&views).unwrap();
        for (v, b) in views.iter().zip(&batch) {
            assert_eq!(&e.moments(*v).unwrap(), b);
        }
    }
}
