//! The 3-D scenes' renderer: bounded textured quads, each pixel showing the nearest one its
//! ray meets, the pixels an edge crosses averaged over sub-samples (`render_quads`).

use super::{check_homography, row_terms, run_lod, simd, Edge, Lod, MipTexture, RenderOptions, LOD_RUN};
use crate::error::Error;
use rayon::prelude::*;

/// A quad of a 3-D scene: its texture (edge mode Clamp) and its homography G.
pub struct Quad<'a> {
    pub texture: &'a MipTexture,
    pub g: [f64; 9],
}

/// The image-pixel box (u0, u1, v0, v1), inclusive, that holds the quad's pixels, or the
/// whole image when a corner is behind the camera (the per-pixel tests decide there).
fn quad_box(q: &Quad<'_>, opt: &RenderOptions) -> Option<(usize, usize, usize, usize)> {
    let full = Some((0, opt.width - 1, 0, opt.height - 1));
    let h = match invert3(&q.g) {
        Some(h) => h,
        None => return full,
    };
    let (w, hh) = (q.texture.width as f64 - 0.5, q.texture.height as f64 - 0.5);
    let (mut umin, mut umax, mut vmin, mut vmax) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for (s, t) in [(-0.5, -0.5), (w, -0.5), (-0.5, hh), (w, hh)] {
        let (x, y, z) = (
            h[0] * s + h[1] * t + h[2],
            h[3] * s + h[4] * t + h[5],
            h[6] * s + h[7] * t + h[8],
        );
        // (x, y, z) = Z (u, v, 1): a corner behind the camera (z <= 0) projects nowhere useful.
        let (u, v) = (x / z, y / z);
        if !(z > 0.0 && u.is_finite() && v.is_finite()) {
            return full;
        }
        (umin, umax, vmin, vmax) = (umin.min(u), umax.max(u), vmin.min(v), vmax.max(v));
    }
    if umax < -1.0 || vmax < -1.0 || umin > opt.width as f64 || vmin > opt.height as f64 {
        return None;
    }
    let clampu = |x: f64| x.clamp(0.0, (opt.width - 1) as f64) as usize;
    let clampv = |x: f64| x.clamp(0.0, (opt.height - 1) as f64) as usize;
    Some((
        clampu(umin.floor() - 1.0),
        clampu(umax.ceil() + 1.0),
        clampv(vmin.floor() - 1.0),
        clampv(vmax.ceil() + 1.0),
    ))
}

fn invert3(g: &[f64; 9]) -> Option<[f64; 9]> {
    let [a, b, c, d, e, f, gg, h, i] = *g;
    let (ca, cb, cc) = (e * i - f * h, f * gg - d * i, d * h - e * gg);
    let det = a * ca + b * cb + c * cc;
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let r = 1.0 / det;
    Some([
        ca * r,
        (c * h - b * i) * r,
        (b * f - c * e) * r,
        cb * r,
        (a * i - c * gg) * r,
        (c * d - a * f) * r,
        cc * r,
        (b * gg - a * h) * r,
        (a * e - b * d) * r,
    ])
}

/// Rows per task of `render_quads` (their corner rows shared).
const CORNER_ROWS: usize = 8;

/// A quad whose box meets a row: its index, its columns u0..=u1 there, its row terms.
type Candidate = (usize, usize, usize, (f64, f64, f64));

/// The row terms of G at a fractional row `vf` (row_terms for a pixel corner or sub-sample).
#[inline(always)]
fn row_terms_at(g: &[f64; 9], vf: f64) -> (f64, f64, f64) {
    (g[1] * vf + g[2], g[4] * vf + g[5], g[7] * vf + g[8])
}

/// The nearest quad that contains image point (uf, row of `terms`) among the candidates
/// `active` (those whose box holds the point's pixel column, in the candidates' order): its
/// candidate, S, T and Q (largest Q = 1/Z; the first of equal ones), with the containment
/// tested without a division, -1/2 Q <= S <= (W - 1/2) Q.
#[inline(always)]
fn nearest(
    quads: &[Quad<'_>],
    here: &[Candidate],
    active: &[usize],
    terms: &[(f64, f64, f64)],
    uf: f64,
) -> Option<(usize, f64, f64, f64)> {
    let mut best: Option<(usize, f64, f64, f64)> = None;
    for &c in active {
        let k = here[c].0;
        let (s0, t0, q0) = terms[c];
        let g = &quads[k].g;
        let q = g[6] * uf + q0;
        if q <= 0.0 || best.is_some_and(|b| q <= b.3) {
            continue;
        }
        let (sn, tn) = (g[0] * uf + s0, g[3] * uf + t0);
        let tex = quads[k].texture;
        let (w, h) = (tex.width as f64 - 0.5, tex.height as f64 - 0.5);
        if sn >= -0.5 * q && sn <= w * q && tn >= -0.5 * q && tn <= h * q {
            best = Some((c, sn, tn, q));
        }
    }
    best
}

/// A scene of bounded quads: each pixel shows the nearest quad its ray meets (largest Q = 1/Z),
/// or `background`. Writes the image and the depth Z of each pixel centre (infinity where no
/// quad is seen) into `out` and `depth`, rows in parallel.
///
/// With `edge_samples` n > 1, a pixel whose four corners and centre do not all see the same
/// quad (an occlusion edge or a quad's border crosses it) is the mean of n x n samples on a
/// regular grid over its footprint: a camera integrates light over each pixel, and an edge that
/// moves by a small fraction of a pixel then changes the image by about that fraction, not by
/// a whole pixel's contrast (n = 1: one sample at the centre, the image jumps at edges).
pub fn render_quads(
    quads: &[Quad<'_>],
    background: f64,
    edge_samples: usize,
    opt: &RenderOptions,
    out: &mut [f64],
    depth: &mut [f64],
) -> Result<(), Error> {
    opt.validate()?;
    if !background.is_finite() {
        return Err(Error::BadParameter(format!(
            "background must be finite, got {background}"
        )));
    }
    if edge_samples == 0 || edge_samples > 16 {
        return Err(Error::BadParameter(format!(
            "edge_samples must be in 1..=16, got {edge_samples}"
        )));
    }
    for q in quads {
        check_homography(&q.g)?;
        if q.texture.edge != Edge::Clamp {
            return Err(Error::BadParameter(
                "the quads of a 3-D scene need clamped textures".into(),
            ));
        }
    }
    let n = opt.width * opt.height;
    if out.len() != n || depth.len() != n {
        return Err(Error::BadParameter("output buffer has the wrong size".into()));
    }
    let scene = Rows {
        quads,
        boxes: quads.iter().map(|q| quad_box(q, opt)).collect(),
        opt,
        background,
        ns: edge_samples,
    };
    crate::pool::install(|| {
        // Blocks of rows, so that a row's bottom corners are the next row's top ones (the same
        // points, v + 1/2, the same bits).
        out.par_chunks_mut(opt.width * CORNER_ROWS)
            .zip(depth.par_chunks_mut(opt.width * CORNER_ROWS))
            .enumerate()
            .for_each(|(blk, (rows, drows))| {
                let mut corners = None;
                for (i, (row, drow)) in rows.chunks_mut(opt.width).zip(drows.chunks_mut(opt.width)).enumerate() {
                    corners = Some(scene.row(blk * CORNER_ROWS + i, row, drow, corners.take()));
                }
            });
    });
    Ok(())
}

/// What every row of `render_quads` reads: the quads, their image boxes, the options.
struct Rows<'a, 'b> {
    quads: &'a [Quad<'b>],
    boxes: Vec<Option<(usize, usize, usize, usize)>>,
    opt: &'a RenderOptions,
    background: f64,
    ns: usize,
}

impl Rows<'_, '_> {
    /// The mean of an edge pixel's ns x ns sub-samples in column u (`sub_terms`: each sub-row's
    /// terms; `active`: the candidates of u's span). Each sub-row: who sees each sample, then,
    /// when one quad sees them all, one SIMD call for the row (`sample`, the same bits as
    /// `sample_at`); summed in the same order as one by one.
    #[inline(always)]
    fn edge_mean(
        &self,
        here: &[Candidate],
        active: &[usize],
        sub_terms: &[Vec<(f64, f64, f64)>],
        u: usize,
        sample: simd::SampleFn,
        lod: &mut impl FnMut(usize) -> Lod,
    ) -> f64 {
        let (quads, ns) = (self.quads, self.ns);
        let step = 1.0 / ns as f64;
        let mut sum = 0.0;
        let (mut sc, mut sv, mut tv, mut vals) = ([0usize; 16], [0.0; 16], [0.0; 16], [0.0; 16]);
        for terms in sub_terms {
            for i in 0..ns {
                let uf = u as f64 - 0.5 + (i as f64 + 0.5) * step;
                (sc[i], sv[i], tv[i]) = match nearest(quads, here, active, terms, uf) {
                    None => (usize::MAX, 0.0, 0.0),
                    Some((c, sn, tn, q)) => {
                        let inv = 1.0 / q;
                        (c, sn * inv, tn * inv)
                    }
                };
            }
            let c0 = sc[0];
            if c0 != usize::MAX && sc[..ns].iter().all(|&c| c == c0) {
                sample(
                    quads[here[c0].0].texture,
                    lod(c0),
                    &sv[..ns],
                    &tv[..ns],
                    &mut vals[..ns],
                );
            } else {
                for i in 0..ns {
                    vals[i] = match sc[i] {
                        usize::MAX => self.background,
                        c => quads[here[c].0].texture.sample_at(sv[i], tv[i], lod(c)),
                    };
                }
            }
            for &x in &vals[..ns] {
                sum += x;
            }
        }
        sum / (ns * ns) as f64
    }

    /// Image row v into `row` and its depth into `drow`; `top`, the quads its top corners see
    /// when the row above found them (its bottom corners), None to find them here. Returns the
    /// quads its bottom corners see (empty with one sample per pixel).
    fn row(&self, v: usize, row: &mut [f64], drow: &mut [f64], top: Option<Vec<usize>>) -> Vec<usize> {
        let Rows { quads, ref boxes, opt, background, ns } = *self;
        let sample = simd::sample_fn();
        let step = 1.0 / ns as f64;
        // The quads whose box meets this row (boxes reach one pixel beyond a quad, so
        // they also hold its pixel corners and sub-samples), their row terms.
        let here: Vec<Candidate> = boxes
            .iter()
            .enumerate()
            .filter_map(|(k, b)| {
                b.filter(|b| b.2 <= v && v <= b.3)
                    .map(|b| (k, b.0, b.1, row_terms(&quads[k].g, v)))
            })
            .collect();
        let centre: Vec<_> = here.iter().map(|h| h.3).collect();
        // The row cut where a candidate's box begins or ends: in each span the same
        // candidates hold the columns, and a point tests those alone.
        let mut cuts: Vec<usize> = here.iter().flat_map(|h| [h.1, h.2 + 1]).chain([0, opt.width]).collect();
        cuts.sort_unstable();
        cuts.dedup();
        let spans: Vec<Vec<usize>> = cuts
            .windows(2)
            .map(|w| {
                (0..here.len())
                    .filter(|&c| here[c].1 <= w[0] && w[1] <= here[c].2 + 1)
                    .collect()
            })
            .collect();
        let mut span_of = vec![0usize; opt.width];
        for (j, w) in cuts.windows(2).enumerate() {
            span_of[w[0]..w[1].min(opt.width)].fill(j);
        }
        let act = |u: usize| -> &[usize] { &spans[span_of[u]] };
        let vf = v as f64;
        let at =
            |dv: f64| -> Vec<(f64, f64, f64)> { here.iter().map(|h| row_terms_at(&quads[h.0].g, vf + dv)).collect() };
        // The quad (its index in `quads`, or MAX) a point sees: comparable across rows,
        // whose candidate lists differ.
        let id = |b: Option<(usize, f64, f64, f64)>| b.map_or(usize::MAX, |b| here[b.0].0);
        // Which quad each pixel corner sees, along the row's top and bottom edges. A
        // quad seen at a corner v ± 1/2 has its box on both rows there, and the
        // candidates keep the quads' order, so the nearest is the same from either row.
        let (top, bottom) = if ns > 1 {
            let corners = |terms: &[(f64, f64, f64)]| -> Vec<usize> {
                (0..=opt.width)
                    .map(|c| id(nearest(quads, &here, act(c.min(opt.width - 1)), terms, c as f64 - 0.5)))
                    .collect()
            };
            let top = top.unwrap_or_else(|| corners(&at(-0.5)));
            (top, corners(&at(0.5)))
        } else {
            (Vec::new(), Vec::new())
        };
        let sub_terms: Vec<Vec<(f64, f64, f64)>> = if ns > 1 {
            (0..ns).map(|j| at(-0.5 + (j as f64 + 0.5) * step)).collect()
        } else {
            Vec::new()
        };
        // Each candidate's level of detail in the run, computed when first needed (a
        // candidate whose box meets the run is often not seen in it).
        let mut lods: Vec<Option<Lod>> = vec![None; here.len()];
        for (r, (run, drun)) in row.chunks_mut(LOD_RUN).zip(drow.chunks_mut(LOD_RUN)).enumerate() {
            let u_run = r * LOD_RUN;
            lods.fill(None);
            let mut lod = |c: usize| -> Lod {
                *lods[c].get_or_insert_with(|| {
                    let (k, _, _, terms) = here[c];
                    run_lod(quads[k].texture, &quads[k].g, opt, terms, u_run)
                })
            };
            // Visibility first, then the texels: runs that see one quad and no edge are
            // sampled four pixels at a time (the same arithmetic as one by one).
            let (mut who, mut ss, mut ts) = ([usize::MAX; LOD_RUN], [0.0; LOD_RUN], [0.0; LOD_RUN]);
            let mut edge = [false; LOD_RUN];
            for (du, dz) in drun.iter_mut().enumerate() {
                let u = u_run + du;
                let best = nearest(quads, &here, act(u), &centre, u as f64);
                if ns > 1 {
                    let c = id(best);
                    edge[du] = top[u] != c || top[u + 1] != c || bottom[u] != c || bottom[u + 1] != c;
                }
                *dz = match best {
                    None => f64::INFINITY,
                    Some((c, sn, tn, q)) => {
                        let inv = 1.0 / q; // as texel_of, so that a lone quad renders as a plane
                        (who[du], ss[du], ts[du]) = (c, sn * inv, tn * inv);
                        inv
                    }
                };
            }
            // Spans of pixels that see one quad and no edge are sampled four at a time
            // (`sample`: the same arithmetic as `sample_at` one by one), whatever the
            // rest of the run sees; an edge pixel averages its sub-samples.
            let n = run.len();
            let mut du = 0;
            while du < n {
                let c = who[du];
                if edge[du] {
                    run[du] = self.edge_mean(&here, act(u_run + du), &sub_terms, u_run + du, sample, &mut lod);
                    du += 1;
                } else if c == usize::MAX {
                    run[du] = background;
                    du += 1;
                } else {
                    let end = (du + 1..n).find(|&j| edge[j] || who[j] != c).unwrap_or(n);
                    sample(
                        quads[here[c].0].texture,
                        lod(c),
                        &ss[du..end],
                        &ts[du..end],
                        &mut run[du..end],
                    );
                    du = end;
                }
            }
        }
        bottom
    }
}
