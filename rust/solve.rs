//! The control law's small square solve: `v = -λ L⁻¹ e` with the 1-norm condition check, in
//! one call (in NumPy, inv, the two norms and the product cost about 9 µs of a 0.12 ms step).

/// `-gain · L⁻¹ e` for a k x k row-major `l`, or None when L is singular, its 1-norm condition
/// number is not below `max_condition`, or an input is not finite. A velocity that overflows
/// is returned as it is (the law reports it "non-finite", not "singular"). Gauss-Jordan
/// elimination with partial pivoting (LAPACK's getrf/getri pivot the same way).
pub fn solve_square(l: &[f64], k: usize, e: &[f64], gain: f64, max_condition: f64) -> Option<Vec<f64>> {
    if k == 0 || l.len() != k * k || e.len() != k || !l.iter().chain(e).all(|v| v.is_finite()) {
        return None;
    }
    let norm1 = |m: &[f64]| {
        (0..k)
            .map(|c| (0..k).map(|r| m[r * k + c].abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    let mut a = l.to_vec();
    let mut inv: Vec<f64> = (0..k * k).map(|i| if i / k == i % k { 1.0 } else { 0.0 }).collect();
    for col in 0..k {
        let piv = (col..k).max_by(|&x, &y| a[x * k + col].abs().total_cmp(&a[y * k + col].abs()))?;
        if a[piv * k + col] == 0.0 {
            return None;
        }
        if piv != col {
            for c in 0..k {
                a.swap(piv * k + c, col * k + c);
                inv.swap(piv * k + c, col * k + c);
            }
        }
        let d = a[col * k + col];
        for c in 0..k {
            a[col * k + c] /= d;
            inv[col * k + c] /= d;
        }
        for r in (0..k).filter(|&r| r != col) {
            let f = a[r * k + col];
            if f != 0.0 {
                for c in 0..k {
                    a[r * k + c] -= f * a[col * k + c];
                    inv[r * k + c] -= f * inv[col * k + c];
                }
            }
        }
    }
    // Finite and below the bound (a NaN condition is refused too).
    if norm1(l) * norm1(&inv) >= max_condition || !inv.iter().all(|v| v.is_finite()) {
        return None;
    }
    Some(
        (0..k)
            .map(|r| -gain * (0..k).map(|c| inv[r * k + c] * e[c]).sum::<f64>())
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_and_refuses() {
        // A 6 x 6 with a known solution, against L v = -gain e.
        let k = 6;
        let l: Vec<f64> = (0..k * k)
            .map(|i| ((i * 7919 % 23) as f64 - 11.0) / 7.0 + if i / k == i % k { 5.0 } else { 0.0 })
            .collect();
        let e: Vec<f64> = (0..k).map(|i| i as f64 - 2.5).collect();
        let v = solve_square(&l, k, &e, 0.5, 1e12).unwrap();
        for r in 0..k {
            let lv: f64 = (0..k).map(|c| l[r * k + c] * v[c]).sum();
            assert!((lv + 0.5 * e[r]).abs() < 1e-14, "row {r}: {lv} vs {}", -0.5 * e[r]);
        }
        // Singular, ill-conditioned, not finite, bad shapes: None.
        let mut s = l.clone();
        for c in 0..k {
            s[k + c] = 2.0 * s[c];
        }
        assert!(solve_square(&s, k, &e, 1.0, 1e12).is_none());
        assert!(solve_square(&[1.0, 0.0, 0.0, 1e-13], 2, &[1.0, 1.0], 1.0, 1e12).is_none());
        assert!(solve_square(&[1.0, 0.0, 0.0, 1e-11], 2, &[1.0, 1.0], 1.0, 1e12).is_some());
        assert!(solve_square(&[f64::NAN, 0.0, 0.0, 1.0], 2, &[1.0, 1.0], 1.0, 1e12).is_none());
        assert!(solve_square(&l, k, &e[..5], 1.0, 1e12).is_none());
    }
}
