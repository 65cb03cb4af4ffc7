//! L_I (eq. 11) of an image straight into an (N, 6) array, without the luminance feature: the
//! gradient and the row of each pixel in one pass, neither H nor the interior kept. What the
//! Python layer's `LuminanceFeature.interaction` returns for an image no law has built a
//! feature of, and what ViSP's `vpFeatureLuminance::buildFrom` + `interaction` compute
//! (docs/visp.md's time table). The same bits as `Luminance::interaction_rows`.

use crate::error::Error;
use crate::image::{ImageView, Pixel};
use crate::luminance::{any_non_finite, check_border, derivative, l_row, Stencil};
use crate::moments::Geometry;
use pulp::{Simd, WithSimd};

/// Image rows per task of `interaction_of_image`.
const BLOCK: usize = 16;

/// The number of values of L_I (6 N) for this camera and border, checked as `Luminance::new`
/// checks them.
pub fn interaction_len(geom: &Geometry, border: usize, stencil: Stencil) -> Result<usize, Error> {
    geom.validate()?;
    check_border(geom, border, stencil)?;
    Ok(6 * (geom.width - 2 * border) * (geom.height - 2 * border))
}

/// L_I of `img` into `out` (N x 6, row-major, the interior pixels row by row). Blocks of rows
/// in parallel on the core's pool. The checks of `Luminance::new`, and `out`'s length
/// (`interaction_len`); an error if a value or a gradient is not finite.
pub fn interaction_of_image<T: Pixel>(
    geom: &Geometry,
    img: ImageView<'_, T>,
    plane: [f64; 3],
    border: usize,
    stencil: Stencil,
    out: &mut [f64],
) -> Result<(), Error> {
    let n = interaction_len(geom, border, stencil)?;
    if img.rows() != geom.height || img.cols() != geom.width {
        return Err(Error::ShapeMismatch {
            expected: (geom.height, geom.width),
            got: (img.rows(), img.cols()),
        });
    }
    if let Some(v) = plane.iter().find(|v| !v.is_finite()) {
        return Err(Error::BadParameter(format!(
            "plane (A, B, C) must be finite, found {v}"
        )));
    }
    if out.len() != n {
        return Err(Error::BadParameter(format!(
            "out must hold {n} values, got {}",
            out.len()
        )));
    }
    let inner = geom.width - 2 * border;
    let xs: Vec<f64> = (border..geom.width - border)
        .map(|c| (c as f64 - geom.u0) / geom.px)
        .collect();
    let arch = crate::simd::arch();
    let bad = crate::pool::install(|| {
        use rayon::prelude::*;
        out.par_chunks_mut(6 * inner * BLOCK).enumerate().any(|(t, dst)| {
            arch.dispatch(Block {
                geom,
                img,
                plane,
                border,
                stencil,
                xs: &xs,
                r0: border + t * BLOCK,
                dst,
            })
        })
    });
    if bad {
        return Err(Error::NonFinite);
    }
    Ok(())
}

/// One block of rows from image row r0: converts its rows and their stencil's neighbours to
/// f64 once, then runs the stencil and eq. (11) along contiguous slices, compiled for the SIMD
/// level (`pulp` dispatch: the loops vectorise at that width; no fused multiply-add, so the
/// same bits at every level). True if a value or a gradient is not finite.
struct Block<'a, 'b, T: Pixel> {
    geom: &'a Geometry,
    img: ImageView<'b, T>,
    plane: [f64; 3],
    border: usize,
    stencil: Stencil,
    xs: &'a [f64],
    r0: usize,
    dst: &'a mut [f64],
}

impl<T: Pixel> WithSimd for Block<'_, '_, T> {
    type Output = bool;

    #[inline(always)]
    fn with_simd<S: Simd>(self, _simd: S) -> bool {
        let Block { geom, img, plane, border, stencil, xs, r0, dst } = self;
        let (w, reach) = (geom.width, stencil.reach());
        let inner = w - 2 * border;
        let rows = dst.len() / (6 * inner);
        let mut buf = vec![0.0; w * (rows + 2 * reach)];
        for (i, line) in buf.chunks_exact_mut(w).enumerate() {
            img.row_to_f64(r0 - reach + i, line);
        }
        let mut bad = false;
        let (mut gx, mut gy) = (vec![0.0; inner], vec![0.0; inner]);
        for (i, dst) in dst.chunks_exact_mut(6 * inner).enumerate() {
            let centre = &buf[(i + reach) * w..][..w];
            derivative(stencil, geom.px, |d| &centre[border.wrapping_add_signed(d)..], &mut gx);
            let at = (i + reach) * w + border;
            derivative(
                stencil,
                geom.py,
                |d| &buf[at.wrapping_add_signed(d * w as isize)..],
                &mut gy,
            );
            let y = ((r0 + i) as f64 - geom.v0) / geom.py;
            for (j, d) in dst.chunks_exact_mut(6).enumerate() {
                d.copy_from_slice(&l_row(plane, xs[j], y, gx[j], gy[j]));
            }
            // What `gradients` checks: the interior values and their gradient.
            bad |= any_non_finite(&centre[border..w - border]) | any_non_finite(&gx) | any_non_finite(&gy);
        }
        bad
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::luminance::Luminance;

    #[test]
    fn interaction_of_image_is_the_features_rows_bit_for_bit() {
        // 41 rows: three blocks of rows of the pass, the last one short.
        let g = Geometry {
            width: 13,
            height: 41,
            px: 90.0,
            py: 110.0,
            u0: 6.2,
            v0: 19.7,
        };
        let mut state = 7u64;
        let img: Vec<f64> = (0..13 * 41)
            .map(|_| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (state >> 11) as f64 / (1u64 << 53) as f64 * 255.0
            })
            .collect();
        let view = ImageView::from_slice(&img, 41, 13).unwrap();
        for stencil in [Stencil::FivePoint, Stencil::Visp7] {
            let plane = [0.1, -0.2, 1.5];
            let rows = Luminance::new(g, view, plane, 3, stencil).unwrap().interaction_rows();
            let mut out = vec![f64::NAN; 6 * rows.len()];
            interaction_of_image(&g, view, plane, 3, stencil, &mut out).unwrap();
            assert_eq!(out, rows.as_flattened());
        }
        let mut bad = img.clone();
        bad[30 * 13 + 6] = f64::NAN; // in the second block
        let view = ImageView::from_slice(&bad, 41, 13).unwrap();
        let mut out = vec![0.0; 6 * 7 * 35];
        let r = interaction_of_image(&g, view, [0.0, 0.0, 1.0], 3, Stencil::FivePoint, &mut out);
        assert!(matches!(r, Err(Error::NonFinite)));
    }
}
