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
//! Python (an SVD, `features/pca.py`); this file holds the per-pixel products. Each call reads
//! the whole k x d basis once (73 MB for k = 32 at 640x480), and that read is the step's cost:
//! so s and L_s come from one pass, image row by image row (the row's e = x − x̄ and L_I's six
//! columns built once, then each group of 8 components' sums while that row's part of the
//! basis streams past: the basis is stored in that order), and L_I is never held as a d x 6
//! matrix.

use pulp::{Simd, WithSimd};

use crate::error::Error;
use crate::image::{ImageView, Pixel};
use crate::luminance::{any_non_finite, check_border, derivative, l_row, Stencil};
use crate::moments::Geometry;

/// The PCA-VS feature of a camera: a learnt basis and mean over the image's interior.
pub struct Pca {
    geom: Geometry,
    border: usize,
    /// U_k by row and group of components: for interior row r, group g and the row's pixel
    /// j, component g · GROUP + m at ((r · groups + g) · inner + j) · GROUP + m (the components
    /// past k zero), so that each group's pass over a row reads one contiguous block.
    basis: Vec<f64>,
    groups: usize,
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
        let groups = k.div_ceil(GROUP);
        let inner = geom.width - 2 * border;
        let mut by_row = huge_zeros(d * groups * GROUP);
        for (n, component) in basis.chunks_exact(d).enumerate() {
            let (g, m) = (n / GROUP, n % GROUP);
            for (r, row) in component.chunks_exact(inner).enumerate() {
                let block = &mut by_row[(r * groups + g) * inner * GROUP..][..inner * GROUP];
                block
                    .iter_mut()
                    .skip(m)
                    .step_by(GROUP)
                    .zip(row)
                    .for_each(|(b, &u)| *b = u);
            }
        }
        Ok(Pca { geom, border, basis: by_row, groups, mean, k, stencil })
    }

    /// Number of components k.
    pub fn len(&self) -> usize {
        self.k
    }

    pub fn is_empty(&self) -> bool {
        self.k == 0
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
        Ok(self.project(img, None)?.0)
    }

    /// L_s = U_k L_I (k x 6, row-major) at the image, for the plane 1/Z = A x + B y + C.
    pub fn interaction<T: Pixel>(&self, img: ImageView<'_, T>, plane: [f64; 3]) -> Result<Vec<f64>, Error> {
        Ok(self.coefficients_and_interaction(img, plane)?.1)
    }

    /// Both s and L_s, in one read of the basis (the cost of either alone).
    pub fn coefficients_and_interaction<T: Pixel>(
        &self,
        img: ImageView<'_, T>,
        plane: [f64; 3],
    ) -> Result<(Vec<f64>, Vec<f64>), Error> {
        let (s, l) = self.project(img, Some(plane))?;
        Ok((s, l.expect("a plane gives L_s")))
    }
}

/// Interior rows per task of the pass (its partial sums are added in task order: the same
/// bits on any number of threads).
const ROWS: usize = 16;
/// Components summed together: the accumulators of a group, 8 per column of the pass, stay in
/// registers (two AVX2 vectors or one AVX-512 vector a column) while a row's pixels go by.
const GROUP: usize = 8;

/// What one pass sums: s (k) and, with a plane, L_s (k x 6, row-major).
type Sums = (Vec<f64>, Option<Vec<f64>>);

/// Images a pass applies each block of the basis to while it is in cache (`project_many`): their
/// rows' columns and the block fit in a 2 MiB L2 (8 x 35 KB of columns with L_I, 40 KB a block).
const MANY: usize = 8;

impl Pca {
    /// s = U_k (x − x̄) and, with a plane, L_s = U_k L_I in the same read of the basis.
    fn project<T: Pixel>(&self, img: ImageView<'_, T>, plane: Option<[f64; 3]>) -> Result<Sums, Error> {
        self.project_many(&[img], &[plane])
            .pop()
            .expect("one image, one result")
    }

    /// `project` of each image (with its plane, or None for s alone), up to MANY images a
    /// read of the basis: each block of it (an interior row, a group of components) applied
    /// to every image while in cache. Each image's sums are made as `project` makes them of it
    /// alone (the same tasks, each task's rows and groups in the same order, the tasks' parts
    /// added in task order): the same bits. An image or plane `project` refuses gets its error.
    pub fn project_many<T: Pixel>(
        &self,
        imgs: &[ImageView<'_, T>],
        planes: &[Option<[f64; 3]>],
    ) -> Vec<Result<Sums, Error>> {
        assert_eq!(imgs.len(), planes.len(), "one plane (or None) an image");
        let mut out: Vec<Result<Sums, Error>> = imgs
            .iter()
            .zip(planes)
            .map(|(img, plane)| {
                self.check(img)?;
                match plane.iter().flatten().find(|v| !v.is_finite()) {
                    Some(v) => Err(Error::BadParameter(format!(
                        "plane (A, B, C) must be finite, found {v}"
                    ))),
                    None => Ok((Vec::new(), None)),
                }
            })
            .collect();
        let ready: Vec<usize> = (0..imgs.len()).filter(|&i| out[i].is_ok()).collect();
        let g = &self.geom;
        let b = self.border;
        let xs: Vec<f64> = (b..g.width - b).map(|c| (c as f64 - g.u0) / g.px).collect();
        let tasks = (g.height - 2 * b).div_ceil(ROWS);
        let arch = crate::simd::arch();
        for chunk in ready.chunks(MANY) {
            let (imgs, planes): (Vec<_>, Vec<_>) = chunk.iter().map(|&i| (imgs[i], planes[i])).unzip();
            let parts: Vec<Vec<Option<Vec<f64>>>> = crate::pool::install(|| {
                use rayon::prelude::*;
                (0..tasks)
                    .into_par_iter()
                    .map(|task| arch.dispatch(Project { pca: self, imgs: &imgs, planes: &planes, xs: &xs, task }))
                    .collect()
            });
            for (j, &i) in chunk.iter().enumerate() {
                out[i] = self.finish(parts.iter().map(|p| p[j].as_deref()), planes[j]);
            }
        }
        out
    }

    /// One image's sums from its tasks' parts (None: a task met a non-finite pixel), added in
    /// task order; then s and L_s apart.
    fn finish<'p>(
        &self,
        parts: impl Iterator<Item = Option<&'p [f64]>>,
        plane: Option<[f64; 3]>,
    ) -> Result<Sums, Error> {
        let mut sums = vec![0.0; self.groups * GROUP * columns(plane)];
        for part in parts {
            let part = part.ok_or(Error::NonFinite)?;
            sums.iter_mut().zip(part).for_each(|(a, p)| *a += p);
        }
        sums.truncate(self.k * columns(plane));
        if any_non_finite(&sums) {
            return Err(Error::NonFinite);
        }
        if plane.is_none() {
            return Ok((sums, None));
        }
        let s = sums.iter().step_by(7).copied().collect();
        let l = sums.chunks_exact(7).flat_map(|c| c[1..].iter().copied()).collect();
        Ok((s, Some(l)))
    }

    /// The camera the basis was learnt for.
    pub fn geometry(&self) -> Geometry {
        self.geom
    }
}

/// n zeros, on transparent huge pages where Linux gives them (asked before the first write
/// touches the pages): the basis is read once a step as one stream, and with 4 KiB pages the
/// prefetchers stop at every page's end (a step took 1.5x as long, or more, by the layout).
fn huge_zeros(n: usize) -> Vec<f64> {
    let v = vec![0.0; n]; // calloc: for a large n, fresh pages, not yet touched
    #[cfg(target_os = "linux")]
    {
        const HUGE: usize = 2 << 20;
        let (start, end) = (v.as_ptr() as usize, v.as_ptr() as usize + n * 8);
        let (lo, hi) = (start.next_multiple_of(HUGE), end / HUGE * HUGE);
        if hi > lo {
            // SAFETY: [lo, hi) lies inside v's allocation; the advice changes no contents.
            unsafe { libc::madvise(lo as *mut libc::c_void, hi - lo, libc::MADV_HUGEPAGE) };
        }
    }
    v
}

/// The pass's columns: e = x − x̄, and L_I's six with a plane.
fn columns(plane: Option<[f64; 3]>) -> usize {
    if plane.is_some() {
        7
    } else {
        1
    }
}

/// One task of `Pca::project_many`: interior rows ROWS t .. ROWS (t + 1), for each image. For
/// each row, each image's columns (e, and L_I's from the gradient), then each group of
/// components' sums over the row's pixels, for every image in turn while the group's block
/// of the basis is in cache. No fused multiply-add: the same bits at every SIMD level. An
/// image's part is None if a pixel or a gradient is not finite (what `gradients` checks).
struct Project<'a, 'b, T: Pixel> {
    pca: &'a Pca,
    imgs: &'a [ImageView<'b, T>],
    planes: &'a [Option<[f64; 3]>],
    xs: &'a [f64],
    task: usize,
}

impl<T: Pixel> WithSimd for Project<'_, '_, T> {
    type Output = Vec<Option<Vec<f64>>>;

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> Self::Output {
        let Project { pca, imgs, planes, xs, task } = self;
        let (g, b) = (&pca.geom, pca.border);
        let (w, inner) = (g.width, g.width - 2 * b);
        let first = task * ROWS;
        let rows = ROWS.min(g.height - 2 * b - first);
        // For each image: the task's rows and, for the gradient, the stencil's reach above
        // and below; its columns; its sums.
        let halo = |plane: &Option<[f64; 3]>| if plane.is_some() { pca.stencil.reach() } else { 0 };
        let bufs: Vec<Vec<f64>> = imgs
            .iter()
            .zip(planes)
            .map(|(img, plane)| {
                let h = halo(plane);
                let mut buf = vec![0.0; w * (rows + 2 * h)];
                for (i, line) in buf.chunks_exact_mut(w).enumerate() {
                    img.row_to_f64(b + first + i - h, line);
                }
                buf
            })
            .collect();
        let mut cols: Vec<Vec<f64>> = planes.iter().map(|p| vec![0.0; columns(*p) * inner]).collect();
        let mut out: Vec<Vec<f64>> = planes
            .iter()
            .map(|p| vec![0.0; pca.groups * GROUP * columns(*p)])
            .collect();
        let (mut gx, mut gy) = (vec![0.0; inner], vec![0.0; inner]);
        let mut bad = vec![false; imgs.len()];
        for i in 0..rows {
            let at = (first + i) * inner;
            for (n, plane) in planes.iter().enumerate() {
                let (buf, h) = (&bufs[n], halo(plane));
                let centre = &buf[(i + h) * w..][..w];
                let pixels = &centre[b..w - b];
                let (e, l) = cols[n].split_at_mut(inner);
                e.iter_mut()
                    .zip(pixels)
                    .zip(&pca.mean[at..at + inner])
                    .for_each(|((e, p), m)| *e = p - m);
                bad[n] |= any_non_finite(pixels);
                if let Some(plane) = *plane {
                    derivative(pca.stencil, g.px, |o| &centre[b.wrapping_add_signed(o)..], &mut gx);
                    let c = (i + h) * w + b;
                    derivative(
                        pca.stencil,
                        g.py,
                        |o| &buf[c.wrapping_add_signed(o * w as isize)..],
                        &mut gy,
                    );
                    bad[n] |= any_non_finite(&gx) | any_non_finite(&gy);
                    let y = ((b + first + i) as f64 - g.v0) / g.py;
                    for j in 0..inner {
                        for (c, v) in l_row(plane, xs[j], y, gx[j], gy[j]).into_iter().enumerate() {
                            l[c * inner + j] = v;
                        }
                    }
                }
            }
            for group in 0..pca.groups {
                let u = &pca.basis[(at * pca.groups + group * inner) * GROUP..][..inner * GROUP];
                for (n, plane) in planes.iter().enumerate() {
                    let width = columns(*plane);
                    let dst = &mut out[n][group * GROUP * width..][..GROUP * width];
                    if plane.is_some() {
                        accumulate::<S, 7>(simd, u, &cols[n], dst);
                    } else {
                        accumulate::<S, 1>(simd, u, &cols[n], dst);
                    }
                }
            }
        }
        out.into_iter().zip(bad).map(|(o, bad)| (!bad).then_some(o)).collect()
    }
}

/// dst[m W + c] += Σ_j u_j(m) · col_c(j) over a row's pixels j, for the row's W columns
/// (`cols`, W x pixels) and a group's GROUP components (`u`: GROUP values a pixel), component
/// m in lane m: a multiply then an add, so every SIMD width sums each component in the same
/// order, to the same bits.
#[inline(always)]
fn accumulate<S: Simd, const W: usize>(simd: S, u: &[f64], cols: &[f64], dst: &mut [f64]) {
    let pixels = u.len() / GROUP;
    let col: [&[f64]; W] = core::array::from_fn(|c| &cols[c * pixels..][..pixels]);
    let vectors = GROUP / (core::mem::size_of::<S::f64s>() / 8); // a constant per level
    let mut lanes = [[0.0; GROUP]; W];
    if W == 1 {
        // s alone: the group's vectors in one pass (independent chains of adds).
        let mut acc = [simd.splat_f64s(0.0); GROUP];
        for (j, seg) in u.chunks_exact(GROUP).enumerate() {
            let (v, r) = (S::as_simd_f64s(seg).0, simd.splat_f64s(col[0][j]));
            for q in 0..vectors {
                acc[q] = simd.add_f64s(acc[q], simd.mul_f64s(v[q], r));
            }
        }
        S::as_mut_simd_f64s(&mut lanes[0]).0.copy_from_slice(&acc[..vectors]);
    } else {
        // One vector of components at a time (one pass with AVX-512, two with AVX2): its W
        // accumulators and the broadcast column values fit in the 16 AVX2 registers; the
        // group's block (GROUP values a pixel) stays in L2 between passes.
        for q in 0..vectors {
            let mut acc = [simd.splat_f64s(0.0); W];
            for (j, seg) in u.chunks_exact(GROUP).enumerate() {
                let v = S::as_simd_f64s(seg).0[q];
                for c in 0..W {
                    acc[c] = simd.add_f64s(acc[c], simd.mul_f64s(v, simd.splat_f64s(col[c][j])));
                }
            }
            for c in 0..W {
                S::as_mut_simd_f64s(&mut lanes[c]).0[q] = acc[c];
            }
        }
    }
    for m in 0..GROUP {
        for c in 0..W {
            dst[m * W + c] += lanes[c][m];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::luminance::gradients;

    fn geom() -> Geometry {
        Geometry { width: 11, height: 8, px: 10.0, py: 12.0, u0: 5.0, v0: 4.0 }
    }

    /// 41 rows: an interior of 37 with a border of 2, three tasks of the pass, the last short.
    fn tall() -> Geometry {
        Geometry {
            width: 13,
            height: 41,
            px: 90.0,
            py: 110.0,
            u0: 6.2,
            v0: 19.7,
        }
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
    fn the_pass_in_tasks_and_groups_gives_the_same_bits_at_every_level() {
        // 41 rows (interior 37: three tasks, the last short), k = 11 (two groups, the second
        // padded); against the sums in pixel order, and the same bits at every SIMD level.
        let g = tall();
        let (b, inner) = (2, 9);
        let (d, k) = (inner * 37, 11);
        let mut state = 7u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let basis: Vec<f64> = (0..k * d).map(|_| next()).collect();
        let mean: Vec<f64> = (0..d).map(|_| next()).collect();
        let img: Vec<f64> = (0..13 * 41).map(|_| 2.0 + next()).collect();
        let view = ImageView::from_slice(&img, 41, 13).unwrap();
        let narrow = Pca::new(g, b, basis.clone(), mean.clone(), Stencil::Visp7);
        assert!(
            matches!(narrow, Err(Error::BadParameter(_))),
            "a border below the 7-tap stencil's reach"
        );
        let pca = Pca::new(g, b, basis.clone(), mean.clone(), Stencil::FivePoint).unwrap();
        let plane = [0.1, -0.2, 1.5];
        let (_, gx, gy) = gradients(&g, view, b, Stencil::FivePoint).unwrap();
        let mut first: Option<(Vec<f64>, Vec<f64>)> = None;
        crate::simd::testing::each_level(|level| {
            let (s, l) = pca.coefficients_and_interaction(view, plane).unwrap();
            assert_eq!(pca.coefficients(view).unwrap(), s, "{level:?}");
            assert_eq!(pca.interaction(view, plane).unwrap(), l, "{level:?}");
            match &first {
                None => first = Some((s, l)),
                Some(f) => assert_eq!(f, &(s, l), "{level:?}: other bits than the best level's"),
            }
        });
        let (s, l) = first.unwrap();
        for n in 0..k {
            let (mut sn, mut ln) = (0.0, [0.0; 6]);
            for i in 0..d {
                let (r, c) = (i / inner + b, i % inner + b);
                sn += basis[n * d + i] * (img[r * 13 + c] - mean[i]);
                let row = l_row(plane, (c as f64 - 6.2) / 90.0, (r as f64 - 19.7) / 110.0, gx[i], gy[i]);
                ln.iter_mut().zip(row).for_each(|(a, v)| *a += basis[n * d + i] * v);
            }
            assert!((s[n] - sn).abs() < 1e-13, "s[{n}] {} vs {sn}", s[n]);
            for j in 0..6 {
                let err = (l[n * 6 + j] - ln[j]).abs();
                // measured 5.5e-15
                assert!(
                    err < 5e-14 * ln[j].abs().max(1.0),
                    "L[{n}][{j}] {} vs {}",
                    l[n * 6 + j],
                    ln[j]
                );
            }
        }
        // A NaN in the third task's rows, or in the stencil's reach of its first row.
        for at in [36 * 13 + 5, 34 * 13 + 1] {
            let mut bad = img.clone();
            bad[at] = f64::NAN;
            let view = ImageView::from_slice(&bad, 41, 13).unwrap();
            assert!(matches!(pca.interaction(view, plane), Err(Error::NonFinite)), "{at}");
        }
    }

    #[test]
    fn many_images_give_each_image_its_own_bits() {
        // 41 rows (three tasks), k = 11 (two groups); 11 images (two chunks of MANY), with a
        // plane, without, a NaN, a wrong shape, a bad plane: each as `project` of it alone.
        let g = tall();
        let (b, d, k) = (2, 9 * 37, 11);
        let wave = |i: usize, f: f64| ((i as f64) * f).sin();
        let basis: Vec<f64> = (0..k * d).map(|i| wave(i, 0.37)).collect();
        let mean: Vec<f64> = (0..d).map(|i| wave(i, 1.3)).collect();
        let pca = Pca::new(g, b, basis, mean, Stencil::FivePoint).unwrap();
        let imgs: Vec<Vec<f64>> = (0..11)
            .map(|n| {
                let mut img: Vec<f64> = (0..13 * 41).map(|i| 2.0 + wave(i * (n + 1), 0.71)).collect();
                if n == 4 {
                    img[30 * 13 + 6] = f64::NAN;
                }
                img
            })
            .collect();
        let small = vec![1.0; 40];
        let mut views: Vec<ImageView<'_, f64>> =
            imgs.iter().map(|i| ImageView::from_slice(i, 41, 13).unwrap()).collect();
        views[7] = ImageView::from_slice(&small, 4, 10).unwrap();
        let planes: Vec<Option<[f64; 3]>> = (0..11)
            .map(|n| match n % 3 {
                0 => None,
                _ if n == 8 => Some([f64::NAN, 0.0, 1.0]),
                _ => Some([0.1 * n as f64, -0.2, 1.5]),
            })
            .collect();
        crate::simd::testing::each_level(|level| {
            let many = pca.project_many(&views, &planes);
            for (n, got) in many.iter().enumerate() {
                let alone = pca.project(views[n], planes[n]);
                match (got, &alone) {
                    (Ok(a), Ok(b)) => assert_eq!(a, b, "{level:?} image {n}"),
                    (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "{level:?} image {n}"),
                    _ => panic!("{level:?} image {n}: {got:?} alone {alone:?}"),
                }
            }
            assert!(matches!(many[4], Err(Error::NonFinite)) && many[7].is_err() && many[8].is_err());
            assert_eq!(many.iter().filter(|r| r.is_ok()).count(), 8);
        });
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
