//! Mutual-information visual servoing (A. Dame, E. Marchand, "Mutual information-based visual
//! servoing", IEEE T-RO 2011), with the B-spline Parzen histograms of ViSP's MI template
//! tracker (`vpTemplateTrackerMI`: quadratic B-spline φ, `bins` = Nc = 8 by default, an
//! intensity I mapped to ε = (Nc − 1)(I − lo)/(hi − lo) ∈ [0, Nc − 1], bins 0..Nc + 1):
//!
//! ```text
//! p(r, t) = (1/N) Σ_x φ(ε*(x) + 1 − r) φ(ε(x) + 1 − t)     (r: desired, t: current)
//! MI      = Σ_rt p(r, t) log(p(r, t) / (p_r p_t))
//! ∂MI/∂v  = Σ_rt ∂p(r, t)/∂v log(p(r, t) / p_t)            (Σ_rt ∂p = 0, p_r fixed)
//! ∂p/∂v   = (1/N) Σ_x φ(ε* + 1 − r) φ'(ε + 1 − t) s L_I(x)  (s = (Nc − 1)/(hi − lo))
//! ∂²MI    = Σ_rt ∂²p log(p/p_t) + Σ_rt ∂p ∂pᵀ / p − Σ_t ∂p_t ∂p_tᵀ / p_t
//! ∂²p     ≈ (1/N) Σ_x φ(ε* + 1 − r) φ''(ε + 1 − t) s² L_I L_Iᵀ (∂²I/∂v² neglected)
//! ```
//!
//! with L_I = −∇Iᵀ L_x of the current image (luminance.rs's row). The first Hessian term is
//! the one ViSP's tracker uses by default (`HESSIAN_NEW`); the other two are returned apart.
//! (ViSP's `HESSIAN_0` writes the last two as Σ_rt ∂p ∂pᵀ (1/p − 1/p_t), which is not the
//! derivative: Σ_r ∂p ∂pᵀ ≠ ∂p_t ∂p_tᵀ. Ours is, and the tests check it by differences.)
//! Pixels whose ε falls outside [0, Nc − 1] are clipped to it and carry no derivative.
//! Two passes over the interior pixels: the histogram, then the derivatives through the
//! per-pixel weights w(x) = Σ_rt φ_r φ'_t log(p/p_t), so a step costs O(N), not O(N bins²).

use crate::error::Error;
use crate::image::{ImageView, Pixel};
use crate::luminance::{check_border, derivative, l_row, Stencil};
use crate::moments::Geometry;

/// The mutual information of a camera's images with one desired image.
pub struct MutualInformation {
    geom: Geometry,
    border: usize,
    stencil: Stencil,
    bins: usize,
    lo: f64,
    scale: f64,
    /// ε* of the interior pixels, row by row, as its spline: first bin and three weights.
    ref_bin: Vec<u16>,
    ref_w: Vec<[f64; 3]>,
    /// The desired image's marginal p_r, (bins + 2).
    p_r: Vec<f64>,
}

/// MI of one current image, its gradient in v and, when asked, the two parts of its Hessian.
pub struct Evaluation {
    pub mi: f64,
    pub gradient: [f64; 6],
    /// (Σ ∂²p log(p/p_t), Σ ∂p ∂pᵀ/p − Σ ∂p_t ∂p_tᵀ/p_t), row-major 6 x 6 each.
    pub hessian: Option<([f64; 36], [f64; 36])>,
}

/// The quadratic B-spline at ε: the first bin c it reaches (bins c, c + 1, c + 2, since
/// bin b is weighted by φ(ε + 1 − b)), the three weights and their derivatives in ε. (The
/// second derivatives are 1, −2, 1.)
#[inline(always)]
fn spline(eps: f64) -> (usize, [f64; 3], [f64; 3]) {
    // ε >= 0: truncation is the floor, and one instruction (round() is a libm call on the
    // baseline x86-64 target).
    let c = (eps + 0.5) as usize;
    let f = eps - c as f64;
    let (a, b) = (0.5 - f, 0.5 + f);
    (c, [0.5 * a * a, 0.75 - f * f, 0.5 * b * b], [-a, -2.0 * f, b])
}

const D2: [f64; 3] = [1.0, -2.0, 1.0];

impl MutualInformation {
    /// `bins` (2..=256) over the intensities [lo, hi] of the desired image's interior
    /// (`border` pixels left out on each side, at least the stencil's reach).
    #[allow(clippy::too_many_arguments)]
    pub fn new<T: Pixel>(
        geom: Geometry,
        desired: ImageView<'_, T>,
        border: usize,
        bins: usize,
        lo: f64,
        hi: f64,
        stencil: Stencil,
    ) -> Result<Self, Error> {
        geom.validate()?;
        check_border(&geom, border, stencil)?;
        if !(2..=256).contains(&bins) {
            return Err(Error::BadParameter(format!("bins must be 2 to 256, got {bins}")));
        }
        if !(lo.is_finite() && hi.is_finite() && hi > lo) {
            return Err(Error::BadParameter(format!(
                "value_range must be finite with low < high, got ({lo}, {hi})"
            )));
        }
        let mut mi = MutualInformation {
            geom,
            border,
            stencil,
            bins,
            lo,
            scale: (bins - 1) as f64 / (hi - lo),
            ref_bin: Vec::new(),
            ref_w: Vec::new(),
            p_r: vec![0.0; bins + 2],
        };
        let (eps, _) = mi.epsilons(&mi.interior_values(desired)?);
        let n = eps.len() as f64;
        for &e in &eps {
            let (c, w, _) = spline(e);
            for (i, wi) in w.iter().enumerate() {
                mi.p_r[c + i] += wi / n;
            }
            mi.ref_bin.push(c as u16);
            mi.ref_w.push(w);
        }
        Ok(mi)
    }

    fn check_shape<T: Pixel>(&self, img: &ImageView<'_, T>) -> Result<(), Error> {
        let (w, h) = (self.geom.width, self.geom.height);
        if img.rows() != h || img.cols() != w {
            return Err(Error::ShapeMismatch { expected: (h, w), got: (img.rows(), img.cols()) });
        }
        Ok(())
    }

    fn interior_values<T: Pixel>(&self, img: ImageView<'_, T>) -> Result<Vec<f64>, Error> {
        self.check_shape(&img)?;
        let (w, h, b) = (self.geom.width, self.geom.height, self.border);
        let mut v = Vec::with_capacity((w - 2 * b) * (h - 2 * b));
        for r in b..h - b {
            match img.row_slice(r) {
                Some(row) => v.extend(row[b..w - b].iter().map(|p| p.to_f64())),
                None => v.extend((b..w - b).map(|c| img.get(r, c).to_f64())),
            }
        }
        if v.iter().any(|x| !x.is_finite()) {
            return Err(Error::NonFinite);
        }
        Ok(v)
    }

    /// ε of each value, clipped to [0, bins − 1], and whether it was inside (has a derivative).
    fn epsilons(&self, values: &[f64]) -> (Vec<f64>, Vec<bool>) {
        let top = (self.bins - 1) as f64;
        values
            .iter()
            .map(|&v| {
                let e = self.scale * (v - self.lo);
                (e.clamp(0.0, top), (0.0..=top).contains(&e))
            })
            .unzip()
    }

    /// Number of histogram bins along each axis (bins + 2).
    pub fn size(&self) -> usize {
        self.bins + 2
    }

    /// The desired image's marginal p_r.
    pub fn marginal(&self) -> &[f64] {
        &self.p_r
    }

    /// The joint histogram p(r, t) with the current image, (bins + 2)² row-major (r: rows).
    pub fn joint<T: Pixel>(&self, img: ImageView<'_, T>) -> Result<Vec<f64>, Error> {
        self.check_shape(&img)?;
        self.joint_of_image(img)
    }

    /// ε of a value, clipped to [0, bins − 1], and whether it was inside (has a derivative).
    #[inline(always)]
    fn epsilon(&self, v: f64) -> (f64, bool) {
        let (e, top) = (self.scale * (v - self.lo), (self.bins - 1) as f64);
        (e.clamp(0.0, top), (0.0..=top).contains(&e))
    }

    /// `joint_of` the image's ε, row by row (no image-sized buffer): the same adds in the same
    /// order. An error if an interior value is not finite.
    fn joint_of_image<T: Pixel>(&self, img: ImageView<'_, T>) -> Result<Vec<f64>, Error> {
        let nb = self.size();
        let mut p = vec![0.0; 2 * nb * nb];
        let mut bad = false;
        let (b, inner) = (self.border, self.geom.width - 2 * self.border);
        for_rows(&self.geom, img, b, 0, |i, rows| {
            let values = &rows.row(0)[b..b + inner];
            bad |= values.iter().any(|v| !v.is_finite());
            for (j, &v) in values.iter().enumerate() {
                let k = i * inner + j;
                let (ct, wt, _) = spline(self.epsilon(v).0);
                let base = (k & 1) * nb * nb + self.ref_bin[k] as usize * nb + ct;
                for (i, a) in self.ref_w[k].iter().enumerate() {
                    let row = &mut p[base + i * nb..base + i * nb + 3];
                    for (o, b) in row.iter_mut().zip(&wt) {
                        *o += a * b;
                    }
                }
            }
        });
        if bad {
            return Err(Error::NonFinite);
        }
        let n = self.ref_bin.len() as f64;
        let (first, second) = p.split_at(nb * nb);
        Ok(first.iter().zip(second).map(|(a, b)| (a + b) / n).collect())
    }

    /// MI with the current image; with `derivatives`, its gradient in v for the plane
    /// (A, B, C), and with `hessian` also the two parts of its Hessian.
    pub fn evaluate<T: Pixel>(
        &self,
        img: ImageView<'_, T>,
        plane: [f64; 3],
        derivatives: bool,
        hessian: bool,
    ) -> Result<Evaluation, Error> {
        self.check_shape(&img)?;
        if let Some(v) = plane.iter().find(|v| !v.is_finite()) {
            return Err(Error::BadParameter(format!(
                "plane (A, B, C) must be finite, found {v}"
            )));
        }
        let p = self.joint_of_image(img)?;
        let nb = self.size();
        let p_t: Vec<f64> = (0..nb).map(|t| (0..nb).map(|r| p[r * nb + t]).sum()).collect();
        let mut mi = 0.0;
        // log(p / p_t) where p > 0 (0 elsewhere: no pixel reaches that cell).
        let mut ell = vec![0.0; nb * nb];
        for r in 0..nb {
            for t in 0..nb {
                let v = p[r * nb + t];
                if v > 0.0 {
                    ell[r * nb + t] = (v / p_t[t]).ln();
                    mi += v * (v / (self.p_r[r] * p_t[t])).ln();
                }
            }
        }
        let mut out = Evaluation { mi, gradient: [0.0; 6], hessian: None };
        if !(derivatives || hessian) {
            return Ok(out);
        }
        let (mut g, mut h2, mut dp) = ([0.0; 6], [0.0; 36], vec![[0.0; 6]; if hessian { nb * nb } else { 0 }]);
        let (b, geom) = (self.border, &self.geom);
        let inner = geom.width - 2 * b;
        let xs: Vec<f64> = (b..geom.width - b).map(|c| (c as f64 - geom.u0) / geom.px).collect();
        let (mut gx, mut gy) = (vec![0.0; inner], vec![0.0; inner]);
        let mut bad = false;
        // Row by row, the gradient along the row's slices (`derivative`: the stencil's
        // operations in its order), then each pixel in turn, in the order of the pixels.
        for_rows(geom, img, b, self.stencil.reach(), |i, rows| {
            let centre = rows.row(0);
            derivative(self.stencil, geom.px, |d| &centre[b.wrapping_add_signed(d)..], &mut gx);
            derivative(self.stencil, geom.py, |d| &rows.row(d)[b..], &mut gy);
            let y = ((b + i) as f64 - geom.v0) / geom.py;
            for j in 0..inner {
                let k = i * inner + j;
                let (eps, inside) = self.epsilon(centre[b + j]);
                if !inside {
                    continue;
                }
                let (cr, wr, (ct, _, dt)) = (self.ref_bin[k] as usize, &self.ref_w[k], spline(eps));
                let (mut w1, mut w2) = (0.0, 0.0);
                for (i, a) in wr.iter().enumerate() {
                    let l = &ell[(cr + i) * nb + ct..(cr + i) * nb + ct + 3];
                    for j in 0..3 {
                        w1 += a * dt[j] * l[j];
                        w2 += a * D2[j] * l[j];
                    }
                }
                if !(gx[j].is_finite() && gy[j].is_finite()) {
                    bad = true;
                    return;
                }
                let row = l_row(plane, xs[j], y, gx[j], gy[j]).map(|v| v * self.scale);
                for (gi, ri) in g.iter_mut().zip(&row) {
                    *gi += w1 * ri;
                }
                if hessian {
                    for i in 0..6 {
                        for j in i..6 {
                            h2[i * 6 + j] += w2 * row[i] * row[j];
                        }
                    }
                    for (i, a) in wr.iter().enumerate() {
                        for j in 0..3 {
                            let cell = &mut dp[(cr + i) * nb + ct + j];
                            for (o, ri) in cell.iter_mut().zip(&row) {
                                *o += a * dt[j] * ri;
                            }
                        }
                    }
                }
            }
        });
        if bad {
            return Err(Error::NonFinite);
        }
        let n = self.ref_bin.len() as f64;
        out.gradient = g.map(|v| v / n);
        if hessian {
            let mut h1 = [0.0; 36];
            for t in 0..nb {
                let mut dpt = [0.0; 6];
                for r in 0..nb {
                    let (v, d) = (p[r * nb + t], dp[r * nb + t].map(|x| x / n));
                    if v > 0.0 {
                        outer_add(&mut h1, &d, 1.0 / v);
                    }
                    dpt.iter_mut().zip(&d).for_each(|(o, x)| *o += x);
                }
                if p_t[t] > 0.0 {
                    outer_add(&mut h1, &dpt, -1.0 / p_t[t]);
                }
            }
            for i in 0..6 {
                for j in i..6 {
                    h2[i * 6 + j] /= n;
                    h2[j * 6 + i] = h2[i * 6 + j];
                }
            }
            out.hessian = Some((h2, h1));
        }
        if out
            .gradient
            .iter()
            .chain(out.hessian.iter().flat_map(|(a, b)| a.iter().chain(b)))
            .any(|v| !v.is_finite())
            || !out.mi.is_finite()
        {
            return Err(Error::NonFinite);
        }
        Ok(out)
    }
}

/// Interior rows converted to f64 at a time (with `halo` rows above and below).
const BLOCK: usize = 16;

/// `f(i, rows)` for each interior row i (image row border + i) in order, `rows(d)` the image
/// row at offset d (|d| <= halo) as f64, whole; rows converted a block at a time, never the
/// whole image.
fn for_rows<T: Pixel>(
    geom: &Geometry,
    img: ImageView<'_, T>,
    border: usize,
    halo: usize,
    mut f: impl FnMut(usize, Window<'_>),
) {
    let (w, rows) = (geom.width, geom.height - 2 * border);
    let mut buf = vec![0.0; w * (BLOCK + 2 * halo)];
    for first in (0..rows).step_by(BLOCK) {
        let n = BLOCK.min(rows - first);
        for (r, line) in buf.chunks_exact_mut(w).take(n + 2 * halo).enumerate() {
            img.row_to_f64(border + first + r - halo, line);
        }
        for i in 0..n {
            f(first + i, Window { buf: &buf, w, centre: i + halo });
        }
    }
}

/// The converted rows around one interior row.
#[derive(Clone, Copy)]
struct Window<'a> {
    buf: &'a [f64],
    w: usize,
    centre: usize,
}

impl<'a> Window<'a> {
    /// The row at offset d from the centre row.
    #[inline(always)]
    fn row(self, d: isize) -> &'a [f64] {
        &self.buf[self.centre.wrapping_add_signed(d) * self.w..][..self.w]
    }
}

/// h += c d dᵀ (6 x 6 row-major).
fn outer_add(h: &mut [f64; 36], d: &[f64; 6], c: f64) {
    for i in 0..6 {
        for j in 0..6 {
            h[i * 6 + j] += c * d[i] * d[j];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spline_is_a_partition_of_unity_with_zero_sum_derivatives() {
        for k in 0..=70 {
            let e = k as f64 * 0.1;
            let (_, w, d) = spline(e);
            assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-15);
            assert!(d.iter().sum::<f64>().abs() < 1e-15);
            // the derivative matches a central difference within the same interval
            let h = 1e-6;
            let (c1, w1, _) = spline(e + h);
            let (c0, w0, _) = spline(e - h);
            if c1 == c0 {
                for i in 0..3 {
                    assert!(((w1[i] - w0[i]) / (2.0 * h) - d[i]).abs() < 1e-8);
                }
            }
        }
    }
}
