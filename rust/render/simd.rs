//! The plane renderer's row loop with SIMD, chosen at run time: runs that need no per-pixel
//! check eight pixels at a time with AVX-512, the others four at a time with AVX2; the scalar
//! loop on other CPUs and for the pixels a group cannot take. The level is crate::simd's
//! (the CPU's best, or `PHOTOMOMENTS_SIMD`'s cap): AVX-512 is x86-64-v4, AVX2 x86-64-v3.
//!
//! Every lane makes the scalar code's operations in the same order (multiplies and adds, no
//! fused multiply-add), so both paths give the same bits and a pixel's value never depends
//! on which path rendered it.

use super::{plane_row, Lod, MipTexture, RenderOptions};
use crate::simd::Level;

type RowFn = fn(&MipTexture, &[f64; 9], &RenderOptions, usize, &mut [f64]);

/// The row loop at the process's SIMD level.
pub(super) fn plane_row_fn() -> RowFn {
    plane_row_fn_at(crate::simd::level())
}

/// The row loop at `level` (one this CPU has: crate::simd::Level::available).
pub(super) fn plane_row_fn_at(level: Level) -> RowFn {
    #[cfg(target_arch = "x86_64")]
    {
        if level >= Level::Avx512 && std::is_x86_feature_detected!("avx512f") && std::is_x86_feature_detected!("avx2") {
            return avx512::plane_row_safe;
        }
        if level >= Level::Avx2 && std::is_x86_feature_detected!("avx2") {
            return avx2::plane_row_safe;
        }
    }
    let _ = level;
    plane_row
}

pub(super) type SampleFn = fn(&MipTexture, Lod, &[f64], &[f64], &mut [f64]);

/// Samples at the texel coordinates (s[i], t[i]) from the levels `lod`, at the process's
/// SIMD level.
pub(super) fn sample_fn() -> SampleFn {
    #[cfg(target_arch = "x86_64")]
    {
        if crate::simd::level() >= Level::Avx2 && std::is_x86_feature_detected!("avx2") {
            return avx2::sample_safe;
        }
    }
    sample_scalar
}

fn sample_scalar(tex: &MipTexture, lod: Lod, s: &[f64], t: &[f64], out: &mut [f64]) {
    for ((o, &si), &ti) in out.iter_mut().zip(s).zip(t) {
        *o = tex.sample_at(si, ti, lod);
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::super::{
        plane_pixels, row_terms, run_beyond, run_inside, run_lod, Edge, Level, Lod, MipTexture, RenderOptions, LOD_RUN,
    };
    use core::arch::x86_64::*;

    pub(super) fn plane_row_safe(tex: &MipTexture, g: &[f64; 9], opt: &RenderOptions, v: usize, out: &mut [f64]) {
        // SAFETY: plane_row_fn returns this only where AVX2 was detected.
        unsafe { plane_row(tex, g, opt, v, out) }
    }

    pub(super) fn sample_safe(tex: &MipTexture, lod: Lod, s: &[f64], t: &[f64], out: &mut [f64]) {
        // SAFETY: sample_fn returns this only where AVX2 was detected.
        unsafe { sample(tex, lod, s, t, out) }
    }

    /// As `MipTexture::sample_at` for each (s[i], t[i]), four at a time.
    #[target_feature(enable = "avx2")]
    unsafe fn sample(tex: &MipTexture, lod: Lod, s: &[f64], t: &[f64], out: &mut [f64]) {
        let n4 = out.len().min(s.len()).min(t.len()) / 4 * 4;
        let support = tex.support(lod);
        for i in (0..n4).step_by(4) {
            let (sv, tv) = (_mm256_loadu_pd(s.as_ptr().add(i)), _mm256_loadu_pd(t.as_ptr().add(i)));
            _mm256_storeu_pd(out.as_mut_ptr().add(i), levels(tex, lod, support, sv, tv));
        }
        for i in n4..out.len() {
            out[i] = tex.sample_at(s[i], t[i], lod);
        }
    }

    /// Four samples from the levels `lod`, the background outside `support`.
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn levels(tex: &MipTexture, lod: Lod, support: Option<[f64; 4]>, s: __m256d, t: __m256d) -> __m256d {
        let within = match support {
            Some(o) => _mm256_movemask_pd(_mm256_and_pd(
                _mm256_and_pd(
                    _mm256_cmp_pd::<_CMP_GE_OQ>(s, splat(o[0])),
                    _mm256_cmp_pd::<_CMP_LT_OQ>(s, splat(o[1])),
                ),
                _mm256_and_pd(
                    _mm256_cmp_pd::<_CMP_GE_OQ>(t, splat(o[2])),
                    _mm256_cmp_pd::<_CMP_LT_OQ>(t, splat(o[3])),
                ),
            )),
            None => 0xF,
        };
        if within == 0 {
            return splat(tex.background);
        }
        let r = match lod {
            Lod::Single(k) => bilinear(tex.level(k), s, t, tex),
            Lod::Blend(k, f) => {
                let lo = bilinear(tex.level(k), s, t, tex);
                let hi = bilinear(tex.level(k + 1), s, t, tex);
                _mm256_add_pd(_mm256_mul_pd(splat(1.0 - f), lo), _mm256_mul_pd(splat(f), hi))
            }
        };
        if within == 0xF {
            return r;
        }
        let keep = _mm256_castsi256_pd(_mm256_set_epi64x(
            -((within >> 3) & 1) as i64,
            -((within >> 2) & 1) as i64,
            -((within >> 1) & 1) as i64,
            -(within & 1) as i64,
        ));
        _mm256_blendv_pd(splat(tex.background), r, keep)
    }

    #[inline(always)]
    unsafe fn splat(x: f64) -> __m256d {
        _mm256_set1_pd(x)
    }

    #[inline(always)]
    unsafe fn lanes(x: __m256d) -> [f64; 4] {
        let mut a = [0.0; 4];
        _mm256_storeu_pd(a.as_mut_ptr(), x);
        a
    }

    /// Bilinear samples of `level` at four level-0 coordinates (s, t); lanes whose texels are
    /// not all inside the stored array go through the scalar sampler.
    #[target_feature(enable = "avx2")]
    unsafe fn bilinear(level: &Level, s: __m256d, t: __m256d, tex: &MipTexture) -> __m256d {
        // No clamp here: a coordinate beyond ±COORD_MAX converts to i32::MIN, which reads as
        // beyond the array, as the clamped scalar coordinate does.
        let (k, pad) = (splat(level.inv_spacing), splat(level.pad as f64));
        let x = _mm256_add_pd(_mm256_mul_pd(s, k), pad);
        let y = _mm256_add_pd(_mm256_mul_pd(t, k), pad);
        let (xf, yf) = (_mm256_floor_pd(x), _mm256_floor_pd(y));
        let (xi, yi) = (_mm256_cvttpd_epi32(xf), _mm256_cvttpd_epi32(yf));
        let (sw, sh) = (level.sw as i32, level.sh as i32);
        let minus1 = _mm_set1_epi32(-1);
        let ok = _mm_and_si128(
            _mm_and_si128(_mm_cmpgt_epi32(xi, minus1), _mm_cmpgt_epi32(_mm_set1_epi32(sw - 1), xi)),
            _mm_and_si128(_mm_cmpgt_epi32(yi, minus1), _mm_cmpgt_epi32(_mm_set1_epi32(sh - 1), yi)),
        );
        let inside = _mm_movemask_ps(_mm_castsi128_ps(ok));
        if inside != 0xF {
            // Lanes whose four texels all lie beyond the stored array read the background (an
            // unbounded plane's edge rule); anything else goes through the scalar sampler.
            let one = _mm_set1_epi32(1);
            let beyond = _mm_or_si128(
                _mm_or_si128(
                    _mm_cmpgt_epi32(minus1, _mm_add_epi32(xi, one)),
                    _mm_cmpgt_epi32(xi, _mm_set1_epi32(sw - 1)),
                ),
                _mm_or_si128(
                    _mm_cmpgt_epi32(minus1, _mm_add_epi32(yi, one)),
                    _mm_cmpgt_epi32(yi, _mm_set1_epi32(sh - 1)),
                ),
            );
            let outside = if tex.edge == Edge::Background {
                _mm_movemask_ps(_mm_castsi128_ps(beyond))
            } else {
                0
            };
            if inside | outside != 0xF {
                let (sl, tl) = (lanes(s), lanes(t));
                let r: [f64; 4] = core::array::from_fn(|i| level.sample(sl[i], tl[i], tex.edge, tex.background));
                return _mm256_loadu_pd(r.as_ptr());
            }
            if inside == 0 {
                return splat(tex.background);
            }
        }
        // Lanes beyond read texel 0 (in range) and are replaced by the background below.
        let r = weigh(
            level,
            x,
            y,
            xf,
            yf,
            _mm_and_si128(_mm_add_epi32(_mm_mullo_epi32(yi, _mm_set1_epi32(sw)), xi), ok),
        );
        if inside == 0xF {
            return r;
        }
        let keep = _mm256_castsi256_pd(_mm256_cvtepi32_epi64(ok)); // all ones where inside
        _mm256_blendv_pd(splat(tex.background), r, keep)
    }

    /// Bilinear samples of `level` where every footprint is known to lie inside the stored
    /// array (the same operations as `bilinear`, without its checks).
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn bilinear_inside(level: &Level, s: __m256d, t: __m256d) -> __m256d {
        let (k, pad) = (splat(level.inv_spacing), splat(level.pad as f64));
        let x = _mm256_add_pd(_mm256_mul_pd(s, k), pad);
        let y = _mm256_add_pd(_mm256_mul_pd(t, k), pad);
        let (xf, yf) = (_mm256_floor_pd(x), _mm256_floor_pd(y));
        let (xi, yi) = (_mm256_cvttpd_epi32(xf), _mm256_cvttpd_epi32(yf));
        weigh(
            level,
            x,
            y,
            xf,
            yf,
            _mm_add_epi32(_mm_mullo_epi32(yi, _mm_set1_epi32(level.sw as i32)), xi),
        )
    }

    /// The bilinear blend of the texels at stored index `idx` (and +1, +sw, +sw+1), for
    /// stored coordinates (x, y) and their floors.
    #[inline]
    #[target_feature(enable = "avx2")]
    unsafe fn weigh(level: &Level, x: __m256d, y: __m256d, xf: __m256d, yf: __m256d, idx: __m128i) -> __m256d {
        let (a, b) = (_mm256_sub_pd(x, xf), _mm256_sub_pd(y, yf));
        let base = level.data.as_ptr();
        // Each 8-byte load reads a pair of horizontal neighbours (texels idx and idx + 1).
        // SAFETY: every index, +1, +sw and +sw+1, is inside the stored array (checked above).
        // Plain loads, not gathers: AVX2 gathers are slow on the CPUs we measured (about 4x a
        // scalar load each, microcode mitigations included).
        let mut ix = [0i32; 4];
        _mm_storeu_si128(ix.as_mut_ptr() as *mut __m128i, idx);
        let pair = |k: i32| (base.add(k as usize) as *const i64).read_unaligned();
        let below = level.sw as i32;
        let top_pairs = _mm256_set_epi64x(pair(ix[3]), pair(ix[2]), pair(ix[1]), pair(ix[0]));
        let bottom_pairs = _mm256_set_epi64x(
            pair(ix[3] + below),
            pair(ix[2] + below),
            pair(ix[1] + below),
            pair(ix[0] + below),
        );
        let order = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7); // [left x4, right x4]
        let top = _mm256_permutevar8x32_ps(_mm256_castsi256_ps(top_pairs), order);
        let bottom = _mm256_permutevar8x32_ps(_mm256_castsi256_ps(bottom_pairs), order);
        let t00 = _mm256_cvtps_pd(_mm256_castps256_ps128(top));
        let t01 = _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(top));
        let t10 = _mm256_cvtps_pd(_mm256_castps256_ps128(bottom));
        let t11 = _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(bottom));
        let one = splat(1.0);
        let (na, nb) = (_mm256_sub_pd(one, a), _mm256_sub_pd(one, b));
        let top = _mm256_add_pd(_mm256_mul_pd(na, t00), _mm256_mul_pd(a, t01));
        let bottom = _mm256_add_pd(_mm256_mul_pd(na, t10), _mm256_mul_pd(a, t11));
        _mm256_add_pd(_mm256_mul_pd(nb, top), _mm256_mul_pd(b, bottom))
    }

    #[target_feature(enable = "avx2")]
    unsafe fn plane_row(tex: &MipTexture, g: &[f64; 9], opt: &RenderOptions, v: usize, out: &mut [f64]) {
        let row = row_terms(g, v);
        for (r, run) in out.chunks_mut(LOD_RUN).enumerate() {
            let u_run = r * LOD_RUN;
            let lod = run_lod(tex, g, opt, row, u_run);
            plane_run(tex, g, row, u_run, lod, run);
        }
    }

    /// One run of LOD_RUN (or fewer, at the row's end) pixels from u_run, from the levels `lod`.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn plane_run(
        tex: &MipTexture,
        g: &[f64; 9],
        row: (f64, f64, f64),
        u_run: usize,
        lod: Lod,
        run: &mut [f64],
    ) {
        let (s0, t0, q0) = row;
        let (g0, g3, g6) = (splat(g[0]), splat(g[3]), splat(g[6]));
        let step = _mm256_set_pd(3.0, 2.0, 1.0, 0.0);
        let zero = _mm256_setzero_pd();
        let n4 = run.len() / 4 * 4;
        if n4 == run.len() && run_inside(tex, g, row, u_run, u_run + run.len() - 1, lod) {
            // Every pixel of the run meets the plane and reads texels inside the levels'
            // arrays: no per-pixel checks, the same values.
            for du in (0..n4).step_by(4) {
                let uf = _mm256_add_pd(splat((u_run + du) as f64), step);
                let q = _mm256_add_pd(_mm256_mul_pd(g6, uf), splat(q0));
                let inv = _mm256_div_pd(splat(1.0), q);
                let s = _mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(g0, uf), splat(s0)), inv);
                let t = _mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(g3, uf), splat(t0)), inv);
                let r = match lod {
                    Lod::Single(k) => bilinear_inside(tex.level(k), s, t),
                    Lod::Blend(k, f) => {
                        let lo = bilinear_inside(tex.level(k), s, t);
                        let hi = bilinear_inside(tex.level(k + 1), s, t);
                        _mm256_add_pd(_mm256_mul_pd(splat(1.0 - f), lo), _mm256_mul_pd(splat(f), hi))
                    }
                };
                _mm256_storeu_pd(run.as_mut_ptr().add(du), r);
            }
            return;
        }
        if run_beyond(tex, g, row, u_run, u_run + run.len() - 1, lod) {
            run.fill(tex.background); // as sample_at gives outside the support
            return;
        }
        let support = tex.support(lod);
        for du in (0..n4).step_by(4) {
            let uf = _mm256_add_pd(splat((u_run + du) as f64), step);
            let q = _mm256_add_pd(_mm256_mul_pd(g6, uf), splat(q0));
            let inv = _mm256_div_pd(splat(1.0), q);
            let s = _mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(g0, uf), splat(s0)), inv);
            let t = _mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(g3, uf), splat(t0)), inv);
            // A lane is drawn when q > 0 and s, t are finite (x - x is 0 only for finite x).
            let fin = _mm256_and_pd(
                _mm256_cmp_pd::<_CMP_EQ_OQ>(_mm256_sub_pd(s, s), zero),
                _mm256_cmp_pd::<_CMP_EQ_OQ>(_mm256_sub_pd(t, t), zero),
            );
            let px = &mut run[du..du + 4];
            if _mm256_movemask_pd(_mm256_and_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(q, zero), fin)) != 0xF {
                plane_pixels(tex, g, row, u_run + du, px, lod);
                continue;
            }
            let r = levels(tex, lod, support, s, t);
            _mm256_storeu_pd(px.as_mut_ptr(), r);
        }
        plane_pixels(tex, g, row, u_run + n4, &mut run[n4..], lod);
    }
}

/// The fast runs of the plane row (every pixel meets the plane, every texel inside the
/// arrays) eight pixels at a time; anything else goes to the AVX2 row loop. The same
/// operations as the scalar loop, lane by lane.
#[cfg(target_arch = "x86_64")]
mod avx512 {
    use super::super::{row_terms, run_inside, run_lod, Level, Lod, MipTexture, RenderOptions, LOD_RUN};
    use core::arch::x86_64::*;

    pub(super) fn plane_row_safe(tex: &MipTexture, g: &[f64; 9], opt: &RenderOptions, v: usize, out: &mut [f64]) {
        // SAFETY: plane_row_fn returns this only where AVX-512F and AVX2 were detected.
        unsafe { plane_row(tex, g, opt, v, out) }
    }

    #[inline]
    #[target_feature(enable = "avx512f,avx2")]
    unsafe fn bilinear_inside(level: &Level, s: __m512d, t: __m512d) -> __m512d {
        let (k, pad) = (_mm512_set1_pd(level.inv_spacing), _mm512_set1_pd(level.pad as f64));
        let x = _mm512_add_pd(_mm512_mul_pd(s, k), pad);
        let y = _mm512_add_pd(_mm512_mul_pd(t, k), pad);
        let (xf, yf) = (_mm512_roundscale_pd::<0x09>(x), _mm512_roundscale_pd::<0x09>(y)); // floor
        let (xi, yi) = (_mm512_cvttpd_epi32(xf), _mm512_cvttpd_epi32(yf));
        let idx = _mm256_add_epi32(_mm256_mullo_epi32(yi, _mm256_set1_epi32(level.sw as i32)), xi);
        let (a, b) = (_mm512_sub_pd(x, xf), _mm512_sub_pd(y, yf));
        let base = level.data.as_ptr();
        // SAFETY: run_inside checked that every footprint lies inside the stored array.
        let top = _mm512_i32gather_epi64::<4>(idx, base as *const i64);
        let bottom = _mm512_i32gather_epi64::<4>(idx, base.add(level.sw) as *const i64);
        // [left x8, right x8] of each row of texel pairs
        let order = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 1, 3, 5, 7, 9, 11, 13, 15);
        let top = _mm512_permutexvar_ps(order, _mm512_castsi512_ps(top));
        let bottom = _mm512_permutexvar_ps(order, _mm512_castsi512_ps(bottom));
        let t00 = _mm512_cvtps_pd(_mm512_castps512_ps256(top));
        let t01 = _mm512_cvtps_pd(_mm256_castpd_ps(_mm512_extractf64x4_pd::<1>(_mm512_castps_pd(top))));
        let t10 = _mm512_cvtps_pd(_mm512_castps512_ps256(bottom));
        let t11 = _mm512_cvtps_pd(_mm256_castpd_ps(_mm512_extractf64x4_pd::<1>(_mm512_castps_pd(bottom))));
        let one = _mm512_set1_pd(1.0);
        let (na, nb) = (_mm512_sub_pd(one, a), _mm512_sub_pd(one, b));
        let top = _mm512_add_pd(_mm512_mul_pd(na, t00), _mm512_mul_pd(a, t01));
        let bottom = _mm512_add_pd(_mm512_mul_pd(na, t10), _mm512_mul_pd(a, t11));
        _mm512_add_pd(_mm512_mul_pd(nb, top), _mm512_mul_pd(b, bottom))
    }

    #[target_feature(enable = "avx512f,avx2")]
    unsafe fn plane_row(tex: &MipTexture, g: &[f64; 9], opt: &RenderOptions, v: usize, out: &mut [f64]) {
        let row = row_terms(g, v);
        let (s0, t0, q0) = row;
        let (g0, g3, g6) = (_mm512_set1_pd(g[0]), _mm512_set1_pd(g[3]), _mm512_set1_pd(g[6]));
        let step = _mm512_setr_pd(0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0);
        for (r, run) in out.chunks_mut(LOD_RUN).enumerate() {
            let u_run = r * LOD_RUN;
            let lod = run_lod(tex, g, opt, row, u_run);
            if run.len() != LOD_RUN || !run_inside(tex, g, row, u_run, u_run + LOD_RUN - 1, lod) {
                super::avx2::plane_run(tex, g, row, u_run, lod, run); // the checked loop
                continue;
            }
            for du in (0..LOD_RUN).step_by(8) {
                let uf = _mm512_add_pd(_mm512_set1_pd((u_run + du) as f64), step);
                let q = _mm512_add_pd(_mm512_mul_pd(g6, uf), _mm512_set1_pd(q0));
                let inv = _mm512_div_pd(_mm512_set1_pd(1.0), q);
                let s = _mm512_mul_pd(_mm512_add_pd(_mm512_mul_pd(g0, uf), _mm512_set1_pd(s0)), inv);
                let t = _mm512_mul_pd(_mm512_add_pd(_mm512_mul_pd(g3, uf), _mm512_set1_pd(t0)), inv);
                let r = match lod {
                    Lod::Single(k) => bilinear_inside(tex.level(k), s, t),
                    Lod::Blend(k, f) => {
                        let lo = bilinear_inside(tex.level(k), s, t);
                        let hi = bilinear_inside(tex.level(k + 1), s, t);
                        _mm512_add_pd(
                            _mm512_mul_pd(_mm512_set1_pd(1.0 - f), lo),
                            _mm512_mul_pd(_mm512_set1_pd(f), hi),
                        )
                    }
                };
                _mm512_storeu_pd(run.as_mut_ptr().add(du), r);
            }
        }
    }
}
