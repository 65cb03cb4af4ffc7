//! The control law's small square solve: `v = -λ L⁻¹ e` with the 1-norm condition check, in
//! one call (in NumPy, inv, the two norms and the product cost about 9 µs of a 0.12 ms step).

use nalgebra::allocator::Allocator;
use nalgebra::{Const, DMatrix, DefaultAllocator, Dim, DimMin, Matrix, OMatrix, OVector, RawStorage, SMatrix};

/// `-gain · L⁻¹ e` for a k x k row-major `l`, or None when L is singular, its 1-norm condition
/// number is not below `max_condition`, or an input is not finite. A velocity that overflows
/// is returned as it is (the law reports it "non-finite", not "singular"). nalgebra's LU with
/// partial (row) pivoting, as LAPACK's getrf, and the inverse from it: fixed-size (stack)
/// matrices for k = 4 and 6, the SCARA and 6-dof laws (0.35-0.7x the time of the dynamic path,
/// 0.55-0.75x that of the Gauss-Jordan this replaced, as accurate), dynamic for any other k.
pub fn solve_square(l: &[f64], k: usize, e: &[f64], gain: f64, max_condition: f64) -> Option<Vec<f64>> {
    if k == 0 || l.len() != k * k || e.len() != k || !l.iter().chain(e).all(|v| v.is_finite()) {
        return None;
    }
    match k {
        4 => solve(SMatrix::<f64, 4, 4>::from_row_slice(l), e, gain, max_condition),
        6 => solve(SMatrix::<f64, 6, 6>::from_row_slice(l), e, gain, max_condition),
        _ => solve(DMatrix::from_row_slice(k, k, l), e, gain, max_condition),
    }
}

fn solve<D: DimMin<D, Output = D>>(a: OMatrix<f64, D, D>, e: &[f64], gain: f64, max_condition: f64) -> Option<Vec<f64>>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    // None when a pivot is exactly zero (singular).
    let inv = a.clone().lu().try_inverse()?;
    // Finite and below the bound (a NaN condition is refused too).
    if norm1(&a) * norm1(&inv) >= max_condition || !inv.iter().all(|v| v.is_finite()) {
        return None;
    }
    let e = OVector::<f64, D>::from_column_slice_generic(a.shape_generic().0, Const::<1>, e);
    Some((inv * e * -gain).as_slice().to_vec())
}

/// The largest column sum of |m|.
fn norm1<D: Dim, S: RawStorage<f64, D, D>>(m: &Matrix<f64, D, D, S>) -> f64 {
    m.column_iter()
        .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_nan_and_mismatched_shapes() {
        // (every_size_solves_and_refuses below has the solutions and the singular cases.)
        assert!(solve_square(&[f64::NAN, 0.0, 0.0, 1.0], 2, &[1.0, 1.0], 1.0, 1e12).is_none());
        assert!(solve_square(&[1.0, 0.0, 0.0, 1.0], 2, &[1.0], 1.0, 1e12).is_none());
        assert!(solve_square(&[1.0, 0.0, 0.0], 2, &[1.0, 1.0], 1.0, 1e12).is_none());
        assert!(solve_square(&[], 0, &[], 1.0, 1e12).is_none());
    }

    #[test]
    fn every_size_solves_and_refuses() {
        // k = 4, 6 take the fixed-size path, the others the dynamic one.
        for k in 1..=8 {
            let l: Vec<f64> = (0..k * k)
                .map(|i| ((i * 7919 % 23) as f64 - 11.0) / 7.0 + if i / k == i % k { 5.0 } else { 0.0 })
                .collect();
            let e: Vec<f64> = (0..k).map(|i| i as f64 - 2.5).collect();
            let v = solve_square(&l, k, &e, 0.5, 1e12).unwrap();
            for r in 0..k {
                let lv: f64 = (0..k).map(|c| l[r * k + c] * v[c]).sum();
                assert!(
                    (lv + 0.5 * e[r]).abs() < 1e-14,
                    "k {k} row {r}: {lv} vs {}",
                    -0.5 * e[r]
                );
            }
            // Zero, rank-deficient, ill-conditioned, not finite.
            assert!(solve_square(&vec![0.0; k * k], k, &e, 1.0, f64::INFINITY).is_none());
            let diag = |d: f64| -> Vec<f64> {
                (0..k * k)
                    .map(|i| {
                        if i / k != i % k {
                            0.0
                        } else if i == k * k - 1 {
                            d
                        } else {
                            1.0
                        }
                    })
                    .collect()
            };
            assert!(solve_square(&diag(0.0), k, &e, 1.0, f64::INFINITY).is_none());
            // (A 1 x 1 is perfectly conditioned whatever its value.)
            assert_eq!(solve_square(&diag(1e-13), k, &e, 1.0, 1e12).is_none(), k > 1);
            assert!(solve_square(&diag(1e-11), k, &e, 1.0, 1e12).is_some());
            let mut bad = l.clone();
            bad[k * k / 2] = f64::INFINITY;
            assert!(solve_square(&bad, k, &e, 1.0, f64::INFINITY).is_none());
            if k > 1 {
                let mut s = l.clone();
                for c in 0..k {
                    s[k + c] = 2.0 * s[c];
                }
                assert!(solve_square(&s, k, &e, 1.0, 1e12).is_none());
            }
        }
        assert!(solve_square(&[], 0, &[], 1.0, 1e12).is_none());
        // An overflowing velocity comes back as it is (the law reports it non-finite).
        let v = solve_square(&[1e-300, 0.0, 0.0, 1.0], 2, &[1e10, 1.0], 1.0, f64::INFINITY).unwrap();
        assert!(v[0].is_infinite() && v[1] == -1.0);
    }
}
