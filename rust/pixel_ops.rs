//! A camera's per-pixel perturbations, applied to each rendered row in the simulator's fused
//! pass, in the order and with the operations `sim.Sensor.capture` makes them in NumPy, so
//! that the fused moments and luminance sums are those of the captured image, bit for bit:
//! x gain, + offset, rectangles set to a value (an occluder), then quantized (x to_codes,
//! rounded half to even as `np.round`, clamped to [0, codes] as `np.clip` (which keeps -0.0),
//! x from_codes). Noise is not here: its draws are NumPy's (the image path keeps it).

/// An occluding rectangle: rows r0..r1, columns c0..c1 (clipped to the image), set to `value`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    pub r0: usize,
    pub r1: usize,
    pub c0: usize,
    pub c1: usize,
    pub value: f64,
}

/// Quantization: `codes` = 2^bits - 1, `to_codes` = codes / full scale, `from_codes` = full
/// scale / codes (each computed once by the caller, as NumPy's in-place products use them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quantize {
    pub to_codes: f64,
    pub codes: f64,
    pub from_codes: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct PixelOps {
    pub gain: f64,
    /// Added only when non-zero (as Sensor.capture does: `if self.offset`).
    pub offset: f64,
    pub rects: Vec<Rect>,
    pub quantize: Option<Quantize>,
}

impl PixelOps {
    pub fn validate(&self) -> Result<(), crate::error::Error> {
        let bad = |what: &str| Err(crate::error::Error::BadParameter(format!("pixel ops: {what}")));
        if !(self.gain.is_finite() && self.offset.is_finite()) {
            return bad("gain and offset must be finite");
        }
        if self.rects.iter().any(|r| !r.value.is_finite()) {
            return bad("a rectangle's value must be finite");
        }
        if let Some(q) = self.quantize {
            if !(q.to_codes.is_finite() && q.from_codes.is_finite() && q.codes >= 1.0 && q.codes.is_finite()) {
                return bad("quantize needs finite factors and at least one code");
            }
        }
        Ok(())
    }

    /// Row `r` of the image, in place.
    #[inline]
    pub fn apply(&self, r: usize, row: &mut [f64]) {
        for v in row.iter_mut() {
            *v *= self.gain;
        }
        if self.offset != 0.0 {
            for v in row.iter_mut() {
                *v += self.offset;
            }
        }
        let w = row.len();
        for rect in &self.rects {
            if (rect.r0..rect.r1).contains(&r) && rect.c0 < w {
                row[rect.c0..rect.c1.min(w)].fill(rect.value);
            }
        }
        if let Some(q) = self.quantize {
            for v in row.iter_mut() {
                *v = round_ties_even(*v * q.to_codes).clamp(0.0, q.codes) * q.from_codes;
            }
        }
    }
}

/// `x.round_ties_even()` without its libm call on baseline x86-64 (no SSE4.1 round; a call a
/// pixel made the fused 8-bit pass slower than NumPy's): |x| + 2^52 - 2^52 rounds |x| to the
/// nearest integer, ties to even, in the default rounding mode (|x| < 2^52; above, x is an
/// integer already), and the sign goes back on, so that -0.3 gives -0.0 as np.round does.
#[inline(always)]
fn round_ties_even(x: f64) -> f64 {
    const TWO_52: f64 = 4_503_599_627_370_496.0;
    let a = x.abs();
    let r = if a < TWO_52 { (a + TWO_52) - TWO_52 } else { a };
    r.copysign(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_is_rusts_round_ties_even_bit_for_bit() {
        let mut cases = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.5,
            2.5,
            -2.5,
            0.3,
            -0.3,
            254.5,
            255.49999999999997,
            1e15 + 0.5,
        ];
        cases.extend([
            4_503_599_627_370_495.5,
            4_503_599_627_370_497.0,
            1e300,
            -1e300,
            f64::MIN_POSITIVE,
        ]);
        let mut s = 1u64;
        for _ in 0..100_000 {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let u = (s >> 11) as f64 / (1u64 << 53) as f64;
            cases.push((u - 0.5) * 600.0);
            cases.push(((s >> 20) % 512) as f64 / 2.0 - 128.0); // exact halves
        }
        for x in cases {
            assert_eq!(round_ties_even(x).to_bits(), x.round_ties_even().to_bits(), "{x}");
        }
    }

    #[test]
    fn the_operations_in_their_order() {
        let ops = PixelOps {
            gain: 2.0,
            offset: -0.25,
            rects: vec![Rect { r0: 1, r1: 3, c0: 2, c1: 99, value: 0.5 }],
            quantize: Some(Quantize { to_codes: 255.0, codes: 255.0, from_codes: 1.0 / 255.0 }),
        };
        let mut row = vec![0.0, 0.1, 0.7, 0.9];
        ops.apply(0, &mut row); // no rectangle on row 0
        let q = |x: f64| (x * 255.0f64).round_ties_even().clamp(0.0, 255.0) * (1.0 / 255.0);
        assert_eq!(row, vec![q(-0.25), q(0.2 - 0.25), q(1.4 - 0.25), q(1.8 - 0.25)]);
        assert!(row[0] == 0.0 && row[0].is_sign_positive() && row[3] == 1.0);
        let mut row = vec![0.1; 4];
        ops.apply(2, &mut row);
        assert_eq!(&row[2..], &[q(0.5), q(0.5)]);
    }
}
