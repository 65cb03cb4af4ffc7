//! Interaction matrices of weighted photometric moments, `d m_pq / dt = L_pq · v`.
//!
//! The general form is eq. (15) of the paper, written with the gradient moments
//! `m∇x_pq = ∬ x^p y^q w I_x` and `m∇y_pq = ∬ x^p y^q w I_y`. Green's theorem (eqs. 19, 20)
//! turns them into plain moments once the contour integral vanishes (w I = 0 on the image
//! border). For a weight `w = K exp(-P(x, y))` with a polynomial `P = Σ c_ij x^i y^j`,
//! `∂w/∂x = -P_x w`, so
//!
//! ```text
//! m∇x_pq = -p m_{p-1,q} + Σ c_ij i m_{p+i-1, q+j}
//! m∇y_pq = -q m_{p,q-1} + Σ c_ij j m_{p+i, q+j-1}
//! ```
//!
//! The first terms give eq. (22) and, through (15), the UWPM matrix of eq. (23); the sums
//! give the weight's part: `P = a (x² + y²)²` yields eq. (27) and the WPM matrix of eq. (28),
//! `L = L(23) + 4a L_w` (eq. 29). We assemble the two parts separately and add them, so that
//! whatever is exactly zero in the weight's part (its ωz column for a radial weight, all of it
//! for a = 0) leaves eq. (23) bit for bit unchanged.

use crate::error::Error;

/// One term `c x^i y^j` of the polynomial P in `w = K exp(-P(x, y))`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GradientTerm {
    pub i: usize,
    pub j: usize,
    pub c: f64,
}

/// Moments with p + q <= order, by total order then p descending:
/// (0,0), (1,0), (0,1), (2,0), (1,1), (0,2), ...
pub fn moment_indices(order: usize) -> Vec<(usize, usize)> {
    let mut v = Vec::with_capacity((order + 1) * (order + 2) / 2);
    for k in 0..=order {
        for p in (0..=k).rev() {
            v.push((p, k - p));
        }
    }
    v
}

/// Highest moment order that the interaction matrices of all moments up to `order` read:
/// order + 1 for the uniform weight, order + 1 + deg P otherwise (order + 5 for the radial one).
pub fn required_order(order: usize, terms: &[GradientTerm]) -> usize {
    let deg = terms
        .iter()
        .filter(|t| t.c != 0.0 && (t.i > 0 || t.j > 0))
        .map(|t| t.i + t.j)
        .max()
        .unwrap_or(0);
    order + 1 + deg
}

/// Rows of eq. (15) for one (p, q), given the two gradient-moment functions.
#[inline]
fn eq15(
    mx: &dyn Fn(usize, usize) -> f64,
    my: &dyn Fn(usize, usize) -> f64,
    p: usize,
    q: usize,
    [a, b, c]: [f64; 3],
) -> [f64; 6] {
    [
        a * mx(p + 1, q) + b * mx(p, q + 1) + c * mx(p, q),
        a * my(p + 1, q) + b * my(p, q + 1) + c * my(p, q),
        -a * mx(p + 2, q)
            - b * mx(p + 1, q + 1)
            - c * mx(p + 1, q)
            - a * my(p + 1, q + 1)
            - b * my(p, q + 2)
            - c * my(p, q + 1),
        -mx(p + 1, q + 1) - my(p, q) - my(p, q + 2),
        mx(p, q) + mx(p + 2, q) + my(p + 1, q + 1),
        -mx(p, q + 1) + my(p + 1, q),
    ]
}

/// Interaction matrix of every moment with p + q <= `order`, in `moment_indices(order)` order.
///
/// `m` is a row-major `dim x dim` array with `m[p * dim + q] = m_pq` (zero beyond its order,
/// dim - 1); `plane = (A, B, C)` with `1/Z = A x + B y + C`; `terms` describe P (empty for the
/// uniform weight).
pub fn interaction_matrix(
    m: &[f64],
    dim: usize,
    order: usize,
    plane: [f64; 3],
    terms: &[GradientTerm],
) -> Result<Vec<[f64; 6]>, Error> {
    if dim == 0 || m.len() != dim * dim {
        return Err(Error::BadParameter(format!(
            "moments must be a non-empty square array, got {} values for dimension {dim}",
            m.len()
        )));
    }
    if let Some(v) = m.iter().find(|v| !v.is_finite()) {
        return Err(Error::BadParameter(format!("moments must be finite, found {v}")));
    }
    if let Some(v) = plane.iter().find(|v| !v.is_finite()) {
        return Err(Error::BadParameter(format!(
            "plane (A, B, C) must be finite, found {v}"
        )));
    }
    if let Some(t) = terms.iter().find(|t| !t.c.is_finite()) {
        return Err(Error::BadParameter(format!(
            "weight polynomial coefficients must be finite, found {}",
            t.c
        )));
    }
    let needed = required_order(order, terms);
    if needed > dim - 1 {
        return Err(Error::OrderTooLow { needed, got: dim - 1 });
    }
    let mut terms: Vec<GradientTerm> = terms
        .iter()
        .copied()
        .filter(|t| t.c != 0.0 && (t.i > 0 || t.j > 0))
        .collect();
    // A fixed summation order (i descending): for a radially symmetric P the x- and y-sums
    // that cancel in the ωz column then add the same products in the same order, so they
    // cancel exactly.
    terms.sort_by(|s, t| t.i.cmp(&s.i).then(s.j.cmp(&t.j)));

    // m_pq, with p or q "negative" encoded by the caller never reading it (coefficient 0).
    let mm = |p: usize, q: usize| m[p * dim + q];
    let mx_base = |p: usize, q: usize| if p == 0 { 0.0 } else { -(p as f64) * mm(p - 1, q) };
    let my_base = |p: usize, q: usize| if q == 0 { 0.0 } else { -(q as f64) * mm(p, q - 1) };
    let mx_w = |p: usize, q: usize| {
        terms
            .iter()
            .filter(|t| t.i > 0)
            .map(|t| t.c * t.i as f64 * mm(p + t.i - 1, q + t.j))
            .sum::<f64>()
    };
    let my_w = |p: usize, q: usize| {
        terms
            .iter()
            .filter(|t| t.j > 0)
            .map(|t| t.c * t.j as f64 * mm(p + t.i, q + t.j - 1))
            .sum::<f64>()
    };

    Ok(moment_indices(order)
        .into_iter()
        .map(|(p, q)| {
            let base = eq15(&mx_base, &my_base, p, q, plane);
            if terms.is_empty() {
                return base;
            }
            let w = eq15(&mx_w, &my_w, p, q, plane);
            core::array::from_fn(|k| base[k] + w[k])
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn random_moments(dim: usize, seed: u64) -> Vec<f64> {
        // Small deterministic LCG: no dev-dependency needed.
        let mut s = seed;
        (0..dim * dim)
            .map(|_| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
            })
            .collect()
    }

    #[test]
    fn indices_order() {
        assert_eq!(moment_indices(2), vec![(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2)]);
        assert_eq!(moment_indices(8).len(), 45);
    }

    #[test]
    fn uniform_matches_eq23() {
        let dim = 6;
        let m = random_moments(dim, 1);
        let mm = |p: i64, q: i64| {
            if p < 0 || q < 0 {
                0.0
            } else {
                m[p as usize * dim + q as usize]
            }
        };
        let (a, b, c) = (0.1, -0.2, 0.7);
        let l = interaction_matrix(&m, dim, 4, [a, b, c], &[]).unwrap();
        for (row, &(p, q)) in l.iter().zip(moment_indices(4).iter()) {
            let (p, q) = (p as i64, q as i64);
            let (pf, qf) = (p as f64, q as f64);
            let want = [
                -a * (pf + 1.0) * mm(p, q) - b * pf * mm(p - 1, q + 1) - c * pf * mm(p - 1, q),
                -a * qf * mm(p + 1, q - 1) - b * (qf + 1.0) * mm(p, q) - c * qf * mm(p, q - 1),
                a * (pf + qf + 3.0) * mm(p + 1, q)
                    + b * (pf + qf + 3.0) * mm(p, q + 1)
                    + c * (pf + qf + 2.0) * mm(p, q),
                qf * mm(p, q - 1) + (pf + qf + 3.0) * mm(p, q + 1),
                -pf * mm(p - 1, q) - (pf + qf + 3.0) * mm(p + 1, q),
                pf * mm(p - 1, q + 1) - qf * mm(p + 1, q - 1),
            ];
            for k in 0..6 {
                assert!(
                    (row[k] - want[k]).abs() < 1e-12,
                    "({p},{q}) col {k}: {} vs {}",
                    row[k],
                    want[k]
                );
            }
        }
    }

    #[test]
    fn radial_wz_column_is_uniform_and_a0_is_exact() {
        let dim = 9;
        let m = random_moments(dim, 2);
        let plane = [0.05, 0.02, 1.1];
        let a = 650.0;
        let radial = [
            GradientTerm { i: 4, j: 0, c: a },
            GradientTerm { i: 2, j: 2, c: 2.0 * a },
            GradientTerm { i: 0, j: 4, c: a },
        ];
        let lu = interaction_matrix(&m, dim, 3, plane, &[]).unwrap();
        let lw = interaction_matrix(&m, dim, 3, plane, &radial).unwrap();
        for (u, w) in lu.iter().zip(&lw) {
            assert_eq!(u[5], w[5]);
        }
        let zero = radial.map(|t| GradientTerm { c: 0.0, ..t });
        assert_eq!(interaction_matrix(&m, dim, 3, plane, &zero).unwrap(), lu);
    }

    #[test]
    fn order_too_low_names_the_order() {
        let m = random_moments(8, 3);
        let radial = [GradientTerm { i: 4, j: 0, c: 1.0 }];
        let err = interaction_matrix(&m, 8, 3, [0.0, 0.0, 1.0], &radial).unwrap_err();
        assert_eq!(err, Error::OrderTooLow { needed: 8, got: 7 });
        assert!(err.to_string().contains("order 8"));
        assert!(interaction_matrix(&m, 8, 6, [0.0, 0.0, 1.0], &[]).is_ok());
        assert!(interaction_matrix(&m, 8, 7, [0.0, 0.0, 1.0], &[]).is_err());
    }

    #[test]
    fn bad_values_are_errors_not_panics() {
        let mut m = random_moments(4, 4);
        m[3] = f64::NAN;
        assert!(interaction_matrix(&m, 4, 1, [0.0, 0.0, 1.0], &[]).is_err());
        assert!(interaction_matrix(&m[..15], 4, 1, [0.0, 0.0, 1.0], &[]).is_err());
        let m = random_moments(4, 4);
        assert!(interaction_matrix(&m, 4, 1, [f64::INFINITY, 0.0, 1.0], &[]).is_err());
        assert!(interaction_matrix(&[], 0, 0, [0.0, 0.0, 1.0], &[]).is_err());
    }
}
