//! The camera simulator's renderer: textured planes seen by a pinhole camera, in float64, with
//! exact bilinear weights and an anti-aliasing filter that follows each pixel's footprint.
//!
//! Conventions (tested against a NumPy float64 reference in `tests/test_render.py`):
//!
//! * Image pixel (u, v) = (column, row) has its centre at integer coordinates, as in
//!   x = (u - u0)/px.
//! * A texture of W x H texels has texel (i, j) = (column, row) centred at integer texel
//!   coordinates (s, t) = (i, j); it covers [-1/2, W - 1/2] x [-1/2, H - 1/2].
//! * The caller gives G, the 3x3 homography from image pixels to texel coordinates, scaled so
//!   that (S, T, Q) = G (u, v, 1) has Q = 1/Z, the inverse depth of the point the pixel's ray
//!   meets (G = (K [r1 r2 t] S)⁻¹ does that). Q <= 0: the ray does not meet the plane in front
//!   of the camera. Otherwise s = S/Q, t = T/Q.
//! * Bilinear sampling: i = floor(s), a = s - i (likewise j, b);
//!   I = (1-b) ((1-a) T[j][i] + a T[j][i+1]) + b ((1-a) T[j+1][i] + a T[j+1][i+1]).
//!   Texels outside the texture read the background (an unbounded plane: its texture fades
//!   into the background over one texel) or the nearest edge texel (a bounded quad).
//! * Anti-aliasing: a pyramid of the texture low-passed a quarter octave apart. Level k >= 1
//!   is the texture convolved with a Gaussian of σ_k = 1.2 sqrt(2^(k/2) - 1) texels, the filter
//!   a view of ρ_k = 2^(k/4) texels per pixel needs, stored every d_k = 2^max(0, floor(k/4) - 1)
//!   texels (at least two samples per σ, so that bilinear sampling of a level is smooth).
//!   ρ² = ‖J‖²/2 (the mean eigenvalue of J Jᵀ, J = ∂(s, t)/∂(u, v): texels per pixel, the same
//!   for any turn about the optical axis) is computed at the first pixel of each run of
//!   LOD_RUN pixels along a row; λ = 4 (log2 ρ + bias). λ <= 0 samples level 0 alone;
//!   otherwise (1 - f) L_k + f L_{k+1}, k = floor λ, f = λ - k. A sample of level k at level-0
//!   coordinates (s, t) reads it at (s/d_k, t/d_k). The image is a continuous function of
//!   the pose everywhere but at occlusion edges.
//!
//! Textures are stored as f32 (the scenes' data); every coordinate, weight and sum is f64.

use crate::error::Error;
use crate::pixel_ops::PixelOps;
use rayon::prelude::*;
use std::sync::OnceLock;

mod quads;
mod simd;

pub use quads::{render_quads, Quad};

/// floor(x) as an integer, without the libm call `f64::floor` makes on baseline x86-64 (no
/// SSE4.1 round instruction); |x| <= COORD_MAX here.
#[inline(always)]
fn floor(x: f64) -> isize {
    let i = x as isize; // truncates toward zero
    i - ((i as f64) > x) as isize
}

/// A continuous, increasing stand-in for log2 (exact at powers of two, within 0.09 between):
/// the exponent plus the mantissa's fraction. It only picks the blend of two levels.
#[inline(always)]
pub(crate) fn log2_approx(x: f64) -> f64 {
    let bits = x.to_bits();
    let exponent = ((bits >> 52) & 0x7ff) as i64 - 1023;
    let mantissa = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
    exponent as f64 + (mantissa - 1.0)
}

/// Background texels kept around level 0, so that bilinear reads near the edge need no
/// bounds checks (the filtered levels keep 3σ more).
const PAD0: usize = 2;
/// Stored coordinates are clamped to ±COORD_MAX (far beyond any texture, within i32).
const COORD_MAX: f64 = 1e9;
/// At most this many levels: level 63 filters for 2^15.75 texels per pixel.
const MAX_LEVELS: usize = 64;

/// The Gaussian of level k, in level-0 texels (level 0: none).
fn sigma(k: usize) -> f64 {
    1.2 * (2f64.powf(k as f64 / 2.0) - 1.0).sqrt()
}

/// The sample spacing of level k, in level-0 texels.
fn spacing(k: usize) -> usize {
    1 << (k / 4).saturating_sub(1)
}

/// How texels outside the texture read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Edge {
    /// The background value: an unbounded plane around a finite texture.
    Background,
    /// The nearest edge texel: a bounded quad, whose pixels are only those inside it.
    Clamp,
}

pub(crate) struct Level {
    /// Stored size, padding included.
    sw: usize,
    sh: usize,
    /// Stored index of level-0 coordinate 0.
    pad: usize,
    data: Vec<f32>,
    /// 1 / d_k.
    inv_spacing: f64,
}

impl Level {
    /// The texel at stored index (i, j), with the edge rule outside the stored array.
    #[inline(always)]
    pub(crate) fn fetch(&self, i: isize, j: isize, edge: Edge, background: f64) -> f64 {
        let (sw, sh) = (self.sw as isize, self.sh as isize);
        if i >= 0 && j >= 0 && i < sw && j < sh {
            return self.data[j as usize * self.sw + i as usize] as f64;
        }
        match edge {
            Edge::Background => background,
            Edge::Clamp => self.data[j.clamp(0, sh - 1) as usize * self.sw + i.clamp(0, sw - 1) as usize] as f64,
        }
    }

    /// Bilinear sample at level-0 texel coordinates (s, t).
    #[inline(always)]
    pub(crate) fn sample(&self, s: f64, t: f64, edge: Edge, background: f64) -> f64 {
        // Far outside, every texel reads the edge rule: clamping keeps the casts in range.
        // (The SIMD path in render/simd.rs makes the same operations in the same order.)
        let x = (s * self.inv_spacing + self.pad as f64).clamp(-COORD_MAX, COORD_MAX);
        let y = (t * self.inv_spacing + self.pad as f64).clamp(-COORD_MAX, COORD_MAX);
        let (i, j) = (floor(x), floor(y));
        let (a, b) = (x - i as f64, y - j as f64);
        let (t00, t01, t10, t11) = if i >= 0 && j >= 0 && (i as usize) + 1 < self.sw && (j as usize) + 1 < self.sh {
            let k = j as usize * self.sw + i as usize;
            let d = &self.data;
            (
                d[k] as f64,
                d[k + 1] as f64,
                d[k + self.sw] as f64,
                d[k + self.sw + 1] as f64,
            )
        } else if edge == Edge::Background && (i + 1 < 0 || i >= self.sw as isize || j + 1 < 0 || j >= self.sh as isize)
        {
            return background; // all four texels beyond the stored array (as the SIMD path)
        } else {
            (
                self.fetch(i, j, edge, background),
                self.fetch(i + 1, j, edge, background),
                self.fetch(i, j + 1, edge, background),
                self.fetch(i + 1, j + 1, edge, background),
            )
        };
        (1.0 - b) * ((1.0 - a) * t00 + a * t01) + b * ((1.0 - a) * t10 + a * t11)
    }

    /// (s_min, s_max, t_min, t_max) in level-0 coordinates beyond which this level's bilinear
    /// footprint (floor(x) and floor(x) + 1) lies wholly outside the stored array.
    fn support(&self) -> [f64; 4] {
        let d = 1.0 / self.inv_spacing;
        let lo = (-1.0 - self.pad as f64) * d;
        [lo, (self.sw - self.pad) as f64 * d, lo, (self.sh - self.pad) as f64 * d]
    }
}

/// A texture and its anti-aliasing pyramid (built level by level, when first needed).
pub struct MipTexture {
    width: usize,
    height: usize,
    edge: Edge,
    background: f64,
    base: Level,
    filtered: Vec<OnceLock<Level>>,
}

impl MipTexture {
    /// `data`: `height` rows of `width` texels. `background` is what an unbounded plane shows
    /// around the texture (stored as f32, like the texture).
    pub fn new(data: &[f32], width: usize, height: usize, edge: Edge, background: f64) -> Result<Self, Error> {
        if width == 0 || height == 0 || data.len() != width * height {
            return Err(Error::BadParameter(format!(
                "texture must be a non-empty {height}x{width} array of {} texels, got {}",
                width * height,
                data.len()
            )));
        }
        if !background.is_finite() || data.iter().any(|v| !v.is_finite()) {
            return Err(Error::BadParameter("texture and background must be finite".into()));
        }
        let background = background as f32 as f64;
        let (sw, sh) = (width + 2 * PAD0, height + 2 * PAD0);
        let mut base = vec![background as f32; sw * sh];
        for (r, row) in data.chunks_exact(width).enumerate() {
            base[(r + PAD0) * sw + PAD0..(r + PAD0) * sw + PAD0 + width].copy_from_slice(row);
        }
        if edge == Edge::Clamp {
            replicate_padding(&mut base, sw, sh);
        }
        // Levels until one sample spans the texture.
        let size = width.max(height) as f64;
        let count = ((4.0 * size.log2()).ceil() as usize + 4).clamp(1, MAX_LEVELS);
        let base = Level { sw, sh, pad: PAD0, data: base, inv_spacing: 1.0 };
        Ok(MipTexture {
            width,
            height,
            edge,
            background,
            base,
            filtered: (1..count).map(|_| OnceLock::new()).collect(),
        })
    }

    pub fn width(&self) -> usize {
        self.width
    }

    pub fn height(&self) -> usize {
        self.height
    }

    /// Number of levels, level 0 (the texture) included.
    pub fn levels(&self) -> usize {
        self.filtered.len() + 1
    }

    /// Level k, built on first use from level k - 1 (thread-safe).
    #[inline(always)]
    pub(crate) fn level(&self, k: usize) -> &Level {
        if k == 0 {
            return &self.base;
        }
        self.filtered[k - 1].get_or_init(|| filter_level(self.level(k - 1), k, self.edge, self.background))
    }

    /// The levels a level of detail `l` (quarter octaves; None: level 0 only) samples.
    #[inline(always)]
    pub(crate) fn select(&self, l: Option<f64>) -> Lod {
        match l {
            Some(l) if l > 0.0 => {
                let last = self.levels() - 1;
                let k = floor(l.min(MAX_LEVELS as f64)) as usize; // l > 0, so k >= 0
                if k >= last {
                    Lod::Single(last)
                } else {
                    Lod::Blend(k, l - k as f64)
                }
            }
            _ => Lod::Single(0),
        }
    }

    /// (s_min, s_max, t_min, t_max) in level-0 coordinates: with the background edge, a
    /// sample outside [s_min, s_max) x [t_min, t_max) reads only background texels from the
    /// levels `lod` selects; None with a clamped edge.
    #[inline(always)]
    pub(crate) fn support(&self, lod: Lod) -> Option<[f64; 4]> {
        if self.edge != Edge::Background {
            return None;
        }
        Some(match lod {
            Lod::Single(k) => self.level(k).support(),
            Lod::Blend(k, _) => {
                let (a, b) = (self.level(k).support(), self.level(k + 1).support());
                [a[0].min(b[0]), a[1].max(b[1]), a[2].min(b[2]), a[3].max(b[3])]
            }
        })
    }

    /// The texture at level-0 texel coordinates (s, t), from the levels `lod` selects.
    #[inline(always)]
    pub(crate) fn sample_at(&self, s: f64, t: f64, lod: Lod) -> f64 {
        let (edge, bg) = (self.edge, self.background);
        if let Some(o) = self.support(lod) {
            if !(s >= o[0] && s < o[1] && t >= o[2] && t < o[3]) {
                return bg; // exactly, whatever the blend (the SIMD path makes the same test)
            }
        }
        match lod {
            Lod::Single(k) => self.level(k).sample(s, t, edge, bg),
            Lod::Blend(k, f) => {
                let lo = self.level(k).sample(s, t, edge, bg);
                let hi = self.level(k + 1).sample(s, t, edge, bg);
                (1.0 - f) * lo + f * hi
            }
        }
    }
}

/// Which levels a pixel samples: one level, or the blend (1 - f) L_k + f L_{k+1}.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Lod {
    Single(usize),
    Blend(usize, f64),
}

/// Copies the edge texels of the stored array into its padding.
fn replicate_padding(data: &mut [f32], sw: usize, sh: usize) {
    for r in PAD0..sh - PAD0 {
        let (left, right) = (data[r * sw + PAD0], data[r * sw + sw - PAD0 - 1]);
        data[r * sw..r * sw + PAD0].fill(left);
        data[r * sw + sw - PAD0..(r + 1) * sw].fill(right);
    }
    for r in 0..PAD0 {
        data.copy_within(PAD0 * sw..(PAD0 + 1) * sw, r * sw);
        data.copy_within((sh - PAD0 - 1) * sw..(sh - PAD0) * sw, (sh - 1 - r) * sw);
    }
}

/// Normalized Gaussian weights of standard deviation `sigma` (samples), radius ceil(3σ).
fn gaussian(sigma: f64) -> Vec<f64> {
    let r = (3.0 * sigma).ceil() as isize;
    let w: Vec<f64> = (-r..=r).map(|m| (-0.5 * (m as f64 / sigma).powi(2)).exp()).collect();
    let sum: f64 = w.iter().sum();
    w.into_iter().map(|x| x / sum).collect()
}

/// Level k from level k - 1: the Gaussian that brings σ_{k-1} to σ_k (the variances add),
/// then every (d_k / d_{k-1})-th sample, with the edge rule beyond the stored array.
fn filter_level(prev: &Level, k: usize, edge: Edge, background: f64) -> Level {
    let (d_prev, d) = (spacing(k - 1), spacing(k));
    let ratio = d / d_prev;
    let inc = (sigma(k).powi(2) - sigma(k - 1).powi(2)).sqrt() / d_prev as f64; // in samples of prev
    let w = gaussian(inc);
    let r = (w.len() / 2) as isize;
    // The new level holds level-0 coordinates c d for c in [-pad, (core - 1) + pad], where the
    // texture's texel centres 0 .. W - 1 fall in c = 0 .. core - 1; pad covers 3σ_k.
    let pad = (3.0 * sigma(k) / d as f64).ceil() as usize + PAD0;
    let core_w = (prev.sw - 2 * prev.pad - 1) * d_prev / d + 1;
    let core_h = (prev.sh - 2 * prev.pad - 1) * d_prev / d + 1;
    let (sw, sh) = (core_w + 2 * pad, core_h + 2 * pad);
    // Prev stored index of new coordinate c: c * ratio + prev.pad.
    let src = |i: usize| (i as isize - pad as isize) * ratio as isize + prev.pad as isize;
    let mut rows = vec![0.0f64; prev.sh * sw]; // horizontal pass, every row of prev
    for j in 0..prev.sh {
        for i in 0..sw {
            let x0 = src(i) - r;
            rows[j * sw + i] = w
                .iter()
                .enumerate()
                .map(|(m, wm)| wm * prev.fetch(x0 + m as isize, j as isize, edge, background))
                .sum();
        }
    }
    let at = |i: usize, j: isize| -> f64 {
        if j >= 0 && (j as usize) < prev.sh {
            rows[j as usize * sw + i]
        } else {
            match edge {
                Edge::Background => background,
                Edge::Clamp => rows[j.clamp(0, prev.sh as isize - 1) as usize * sw + i],
            }
        }
    };
    let mut data = vec![0.0f32; sw * sh];
    for j in 0..sh {
        let y0 = src(j) - r;
        for i in 0..sw {
            data[j * sw + i] = w
                .iter()
                .enumerate()
                .map(|(m, wm)| wm * at(i, y0 + m as isize))
                .sum::<f64>() as f32;
        }
    }
    Level { sw, sh, pad, data, inv_spacing: 1.0 / d as f64 }
}

/// λ = 4 (log2 ρ + bias) at a pixel whose texel coordinates are (s, t), `inv` = 1/Q: ρ² =
/// ‖J‖²/2, the mean of the two eigenvalues of J Jᵀ (texels per pixel; exact for an isotropic
/// footprint, within √2 of the largest otherwise), the same for any turn about the optical axis.
#[inline(always)]
pub(crate) fn level_of_detail(g: &[f64; 9], s: f64, t: f64, inv: f64, bias: f64) -> f64 {
    let su = (g[0] - s * g[6]) * inv;
    let sv = (g[1] - s * g[7]) * inv;
    let tu = (g[3] - t * g[6]) * inv;
    let tv = (g[4] - t * g[7]) * inv;
    let rho2 = 0.5 * ((su * su + sv * sv) + (tu * tu + tv * tv));
    4.0 * (0.5 * log2_approx(rho2) + bias)
}

/// How to render: image size, anti-aliasing, level-of-detail bias.
#[derive(Clone, Copy, Debug)]
pub struct RenderOptions {
    pub width: usize,
    pub height: usize,
    pub antialias: bool,
    pub bias: f64,
}

impl RenderOptions {
    fn validate(&self) -> Result<(), Error> {
        if self.width == 0 || self.height == 0 {
            return Err(Error::BadParameter(format!(
                "image size must be positive, got {}x{}",
                self.width, self.height
            )));
        }
        if !self.bias.is_finite() {
            return Err(Error::BadParameter(format!("bias must be finite, got {}", self.bias)));
        }
        Ok(())
    }
}

fn check_homography(g: &[f64; 9]) -> Result<(), Error> {
    if g.iter().any(|v| !v.is_finite()) {
        return Err(Error::BadParameter("the homography must be finite".into()));
    }
    Ok(())
}

/// Pixels per run along a row that share one level of detail, the one computed at the run's
/// first pixel (u a multiple of LOD_RUN): the footprint changes by far less than a level over
/// 64 pixels, and λ stays a continuous function of the pose.
pub(crate) const LOD_RUN: usize = 64;

/// The texel coordinates (s, t) and 1/Q of pixel (u, v), or None where the pixel's ray does
/// not meet the plane in front of the camera (Q <= 0, or at the horizon).
#[inline(always)]
pub(crate) fn texel_of(g: &[f64; 9], row: (f64, f64, f64), uf: f64) -> Option<(f64, f64, f64)> {
    let (s0, t0, q0) = row;
    let q = g[6] * uf + q0;
    if q <= 0.0 {
        return None;
    }
    let inv = 1.0 / q;
    let (s, t) = ((g[0] * uf + s0) * inv, (g[3] * uf + t0) * inv);
    (s.is_finite() && t.is_finite()).then_some((s, t, inv))
}

/// The per-row terms of G (u, v, 1): (g1 v + g2, g4 v + g5, g7 v + g8).
#[inline(always)]
pub(crate) fn row_terms(g: &[f64; 9], v: usize) -> (f64, f64, f64) {
    let vf = v as f64;
    (g[1] * vf + g[2], g[4] * vf + g[5], g[7] * vf + g[8])
}

/// The levels the run of pixels starting at `u_run` samples.
#[inline(always)]
pub(crate) fn run_lod(tex: &MipTexture, g: &[f64; 9], opt: &RenderOptions, row: (f64, f64, f64), u_run: usize) -> Lod {
    if !opt.antialias {
        return Lod::Single(0);
    }
    match texel_of(g, row, u_run as f64) {
        Some((s, t, inv)) => tex.select(Some(level_of_detail(g, s, t, inv, opt.bias))),
        None => Lod::Single(0),
    }
}

/// True when every pixel u_first..=u_last of the row meets the plane in front of the camera
/// and reads, at every level `lod` samples, texels inside the stored arrays. Along a row Q is
/// affine in u and s, t are ratios of affine functions (monotone where Q > 0), so the two end
/// pixels bound the whole run.
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))] // the SIMD rows (x86_64) use it
pub(crate) fn run_inside(
    tex: &MipTexture,
    g: &[f64; 9],
    row: (f64, f64, f64),
    u_first: usize,
    u_last: usize,
    lod: Lod,
) -> bool {
    let (Some(a), Some(b)) = (texel_of(g, row, u_first as f64), texel_of(g, row, u_last as f64)) else {
        return false;
    };
    let (q_first, q_last) = (g[6] * u_first as f64 + row.2, g[6] * u_last as f64 + row.2);
    if !(q_first > 1e-300 && q_last > 1e-300) {
        return false; // (texel_of already checks q > 0; a run this close to the horizon stays slow)
    }
    let inside = |l: &Level| {
        // x = s / d + pad must give floor(x) >= 0 and floor(x) + 1 <= sw - 1, as in sample; a
        // quarter texel of margin covers the rounding between the ends and the pixels within.
        let ok = |s: f64, n: usize| {
            let x = s * l.inv_spacing + l.pad as f64;
            x >= 0.25 && x < (n - 1) as f64 - 0.25
        };
        ok(a.0, l.sw) && ok(b.0, l.sw) && ok(a.1, l.sh) && ok(b.1, l.sh)
    };
    match lod {
        Lod::Single(k) => inside(tex.level(k)),
        Lod::Blend(k, _) => inside(tex.level(k)) && inside(tex.level(k + 1)),
    }
}

/// True when every pixel u_first..=u_last of the row meets the plane and reads only
/// background at the levels `lod` samples (s, t are monotone along the run, see run_inside).
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))] // the SIMD rows (x86_64) use it
pub(crate) fn run_beyond(
    tex: &MipTexture,
    g: &[f64; 9],
    row: (f64, f64, f64),
    u_first: usize,
    u_last: usize,
    lod: Lod,
) -> bool {
    let Some(o) = tex.support(lod) else {
        return false;
    };
    let (Some(a), Some(b)) = (texel_of(g, row, u_first as f64), texel_of(g, row, u_last as f64)) else {
        return false;
    };
    (a.0 < o[0] && b.0 < o[0])
        || (a.0 >= o[1] && b.0 >= o[1])
        || (a.1 < o[2] && b.1 < o[2])
        || (a.1 >= o[3] && b.1 >= o[3])
}

/// Pixels u_start, u_start + 1, ... of row v, into `out`, all from the levels `lod`.
pub(crate) fn plane_pixels(
    tex: &MipTexture,
    g: &[f64; 9],
    row: (f64, f64, f64),
    u_start: usize,
    out: &mut [f64],
    lod: Lod,
) {
    for (du, px) in out.iter_mut().enumerate() {
        *px = match texel_of(g, row, (u_start + du) as f64) {
            Some((s, t, _)) => tex.sample_at(s, t, lod),
            None => tex.background,
        };
    }
}

/// One row of an unbounded textured plane, run by run.
pub(crate) fn plane_row(tex: &MipTexture, g: &[f64; 9], opt: &RenderOptions, v: usize, out: &mut [f64]) {
    let row = row_terms(g, v);
    for (r, run) in out.chunks_mut(LOD_RUN).enumerate() {
        let u_run = r * LOD_RUN;
        plane_pixels(tex, g, row, u_run, run, run_lod(tex, g, opt, row, u_run));
    }
}

/// An unbounded plane carrying `tex` (edge mode Background), seen through `g`: the image,
/// row by row, into `out` (`height` x `width`), rows in parallel.
pub fn render_plane(tex: &MipTexture, g: &[f64; 9], opt: &RenderOptions, out: &mut [f64]) -> Result<(), Error> {
    opt.validate()?;
    check_homography(g)?;
    if out.len() != opt.width * opt.height {
        return Err(Error::BadParameter("output buffer has the wrong size".into()));
    }
    let row: fn(&MipTexture, &[f64; 9], &RenderOptions, usize, &mut [f64]) = simd::plane_row_fn();
    crate::pool::install(|| {
        out.par_chunks_mut(opt.width)
            .enumerate()
            .for_each(|(v, r)| row(tex, g, opt, v, r))
    });
    Ok(())
}

/// The checks of a fused pass: the options, the homography, the ops, and the size of the
/// camera of `what` against the render's.
fn check_fused(
    g: &[f64; 9],
    opt: &RenderOptions,
    ops: Option<&PixelOps>,
    (width, height): (usize, usize),
    what: &str,
) -> Result<(), Error> {
    opt.validate()?;
    check_homography(g)?;
    if let Some(ops) = ops {
        ops.validate()?;
    }
    if (width, height) != (opt.width, opt.height) {
        return Err(Error::BadParameter(format!(
            "{what} camera is {width}x{height}, the render's {}x{}",
            opt.width, opt.height
        )));
    }
    Ok(())
}

/// Row v of the plane through `g`, then `ops` (a sensor's per-pixel perturbations) on it.
fn captured_row<'a>(
    tex: &'a MipTexture,
    g: &'a [f64; 9],
    opt: &'a RenderOptions,
    ops: Option<&'a PixelOps>,
) -> impl Fn(usize, &mut [f64]) + 'a {
    let row = simd::plane_row_fn();
    move |v, out| {
        row(tex, g, opt, v, out);
        if let Some(ops) = ops {
            ops.apply(v, out);
        }
    }
}

/// The moments `engine` gives of the image `render_plane` renders (then `ops`, if given), the
/// same bits, without the image: each pair of rows is rendered and measured in turn where the
/// engine's AVX-512 pass applies (MomentEngine::moments_rendered). One thread: the callers that
/// need many run many of these at once.
pub fn plane_moments(
    tex: &MipTexture,
    g: &[f64; 9],
    opt: &RenderOptions,
    engine: &crate::moments::MomentEngine,
    ops: Option<&PixelOps>,
) -> Result<Vec<f64>, Error> {
    let geom = engine.geometry();
    check_fused(g, opt, ops, (geom.width, geom.height), "the moment engine's")?;
    engine.moments_rendered(&captured_row(tex, g, opt, ops))
}

/// The image `render_plane` renders (then `ops`, if given), rendered on the calling thread at
/// the camera size `size` of `what` (checked against the render's): what a fused pass of a
/// feature that reads the whole image measures (PCA-VS, `python_batch.rs`).
pub fn plane_image(
    tex: &MipTexture,
    g: &[f64; 9],
    opt: &RenderOptions,
    ops: Option<&PixelOps>,
    size: (usize, usize),
    what: &str,
) -> Result<Vec<f64>, Error> {
    check_fused(g, opt, ops, size, what)?;
    Ok(crate::moments::rendered(
        opt.width,
        opt.height,
        &captured_row(tex, g, opt, ops),
    ))
}

/// `plane_moments` by `engine` and the moments by `squares` of the image's square, the same
/// bits as the two passes over the image (MomentEngine::moments_and_squares_rendered).
pub fn plane_moments_and_squares(
    tex: &MipTexture,
    g: &[f64; 9],
    opt: &RenderOptions,
    engine: &crate::moments::MomentEngine,
    squares: &crate::moments::MomentEngine,
    ops: Option<&PixelOps>,
) -> Result<(Vec<f64>, Vec<f64>), Error> {
    let geom = engine.geometry();
    check_fused(g, opt, ops, (geom.width, geom.height), "the moment engine's")?;
    engine.moments_and_squares_rendered(squares, &captured_row(tex, g, opt, ops))
}

/// `lum.project` of the image `render_plane` renders (then `ops`, if given), the same bits,
/// without the image: each interior row is rendered and summed in turn
/// (Luminance::project_rendered). One thread.
pub fn plane_luminance(
    tex: &MipTexture,
    g: &[f64; 9],
    opt: &RenderOptions,
    lum: &crate::luminance::Luminance,
    ops: Option<&PixelOps>,
) -> Result<([f64; 6], f64), Error> {
    check_fused(
        g,
        opt,
        ops,
        (lum.geom.width, lum.geom.height),
        "the luminance feature's",
    )?;
    lum.project_rendered(&captured_row(tex, g, opt, ops))
}

/// The moments, and luminance's (L_I*ᵀ (I − I*), Σ (I − I*)²), of one image.
pub type MomentsAndLuminance = (Vec<f64>, ([f64; 6], f64));

/// `plane_moments` by `engine` and `plane_luminance` by `lum` of one render (then `ops`), the
/// same bits as the two fused passes (each the same as its measure of the rendered image): the
/// image is rendered once, whole, on the calling thread, then measured twice. What the hybrid
/// law needs of each image while luminance drives it (it reads the moments' error too).
pub fn plane_moments_and_luminance(
    tex: &MipTexture,
    g: &[f64; 9],
    opt: &RenderOptions,
    engine: &crate::moments::MomentEngine,
    lum: &crate::luminance::Luminance,
    ops: Option<&PixelOps>,
) -> Result<MomentsAndLuminance, Error> {
    let geom = engine.geometry();
    check_fused(g, opt, ops, (geom.width, geom.height), "the moment engine's")?;
    check_fused(
        g,
        opt,
        ops,
        (lum.geom.width, lum.geom.height),
        "the luminance feature's",
    )?;
    let (w, h) = (opt.width, opt.height);
    let img = crate::moments::rendered(w, h, &captured_row(tex, g, opt, ops));
    let view = crate::image::ImageView::from_slice(&img, h, w).expect("h * w pixels");
    Ok((engine.moments(view)?, lum.project(view)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts(width: usize, height: usize) -> RenderOptions {
        RenderOptions { width, height, antialias: false, bias: 0.0 }
    }

    #[test]
    fn identity_homography_reproduces_the_texture() {
        let tex: Vec<f32> = (0..12).map(|v| v as f32).collect();
        let mt = MipTexture::new(&tex, 4, 3, Edge::Background, -1.0).unwrap();
        let mut out = vec![0.0; 12];
        let g = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        render_plane(&mt, &g, &opts(4, 3), &mut out).unwrap();
        assert_eq!(out, tex.iter().map(|&v| v as f64).collect::<Vec<_>>());
        // Half a texel to the right: the mean of neighbours, and half background at the edge.
        let g = [1.0, 0.0, 0.5, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        render_plane(&mt, &g, &opts(4, 3), &mut out).unwrap();
        assert_eq!(out[0], 0.5);
        assert_eq!(out[3], 0.5 * 3.0 - 0.5); // half of texel 3, half of the background -1
    }

    #[test]
    fn levels_keep_a_constant_and_fade_at_the_edge() {
        let tex = vec![2.0f32; 40 * 24];
        let mt = MipTexture::new(&tex, 40, 24, Edge::Clamp, 0.0).unwrap();
        assert_eq!(mt.levels(), 26); // 4 log2(40) + 4, rounded up
        for k in 0..mt.levels() {
            assert!(mt.level(k).data.iter().all(|&v| (v - 2.0).abs() < 1e-6), "level {k}");
        }
        assert_eq!(
            (
                mt.level(7).inv_spacing,
                mt.level(8).inv_spacing,
                mt.level(12).inv_spacing
            ),
            (1.0, 0.5, 0.25)
        );
        // With a background, the edge fades and the interior keeps the constant.
        let mt = MipTexture::new(&tex, 40, 24, Edge::Background, 0.0).unwrap();
        let l4 = mt.level(4); // σ = 2.08 texels
        assert!((l4.sample(20.0, 12.0, Edge::Background, 0.0) - 2.0).abs() < 1e-6);
        assert!((l4.sample(-0.5, 12.0, Edge::Background, 0.0) - 1.0).abs() < 0.05); // half way, at the edge
        assert!(l4.sample(-8.0, 12.0, Edge::Background, 0.0) < 1e-3);
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(MipTexture::new(&[1.0; 5], 2, 3, Edge::Clamp, 0.0).is_err());
        assert!(MipTexture::new(&[f32::NAN; 6], 2, 3, Edge::Clamp, 0.0).is_err());
        let mt = MipTexture::new(&[1.0; 6], 2, 3, Edge::Background, 0.0).unwrap();
        let mut out = vec![0.0; 6];
        let g = [f64::NAN, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        assert!(render_plane(&mt, &g, &opts(2, 3), &mut out).is_err());
        assert!(render_plane(&mt, &[0.0; 9], &opts(2, 2), &mut out).is_err());
        let quad = Quad {
            texture: &mt,
            g: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        };
        let mut depth = vec![0.0; 6];
        assert!(render_quads(&[quad], 0.0, 1, &opts(2, 3), &mut out, &mut depth).is_err());
        // not clamped
    }

    #[test]
    fn the_simd_rows_give_the_scalar_bits() {
        // A textured plane seen magnified, minified, tilted (levels change across the image)
        // and partly off the texture: every pixel equal to the scalar loop's, to the bit.
        let (w, h) = (64usize, 48usize);
        let tex: Vec<f32> = (0..w * h).map(|k| ((k * 7919) % 251) as f32 / 251.0).collect();
        let mt = MipTexture::new(&tex, w, h, Edge::Background, 0.25).unwrap();
        // Every level this CPU has: AVX-512 (which hands the checked runs to AVX2), AVX2.
        for (level, g) in crate::simd::Level::available().into_iter().flat_map(|l| {
            [
                [0.3, 0.05, -2.0, -0.04, 0.31, 1.0, 0.0, 0.0, 1.0],
                [2.5, 0.4, -30.0, -0.3, 2.6, -10.0, 0.001, 0.002, 0.9],
                [1.2, 0.1, -8.0, 0.0, 1.1, -3.0, 0.004, -0.001, 1.0],
            ]
            .map(|g| (l, g))
        }) {
            let row = simd::plane_row_fn_at(level);
            for antialias in [false, true] {
                let opt = RenderOptions { width: 83, height: 7, antialias, bias: 0.3 };
                for v in 0..opt.height {
                    let (mut a, mut b) = (vec![0.0; opt.width], vec![0.0; opt.width]);
                    row(&mt, &g, &opt, v, &mut a);
                    plane_row(&mt, &g, &opt, v, &mut b);
                    assert_eq!(
                        a.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                        b.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                        "{level:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_nearest_quad_wins() {
        let near = MipTexture::new(&[1.0; 4], 2, 2, Edge::Clamp, 0.0).unwrap();
        let far = MipTexture::new(&[5.0; 100], 10, 10, Edge::Clamp, 0.0).unwrap();
        // Q = 1/Z: the near quad (Z = 1) covers pixels 0..2 of an 8x8 image, the far one
        // (Z = 2) all of them.
        let g_near = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        let g_far = [0.5, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.5];
        let quads = [Quad { texture: &far, g: g_far }, Quad { texture: &near, g: g_near }];
        let (mut out, mut depth) = (vec![0.0; 64], vec![0.0; 64]);
        render_quads(&quads, -1.0, 1, &opts(8, 8), &mut out, &mut depth).unwrap();
        assert_eq!((out[0], depth[0]), (1.0, 1.0));
        assert_eq!((out[2 * 8 + 2], depth[2 * 8 + 2]), (5.0, 2.0));
    }
}
