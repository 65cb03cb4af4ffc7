//! Visual features from the moments up to order 3, with their exact Jacobians ∂s/∂m.
//!
//! * SCARA (4 dof): s_r = (x_n, y_n, a_n, α), eq. (33), with the centred moments of eq. (34).
//! * 6 dof: s = (x_n, y_n, a_n, r_P1, r_P2, α), eq. (44): r = Φ1/Φ2 (eqs. 40-41) of the
//!   moments shifted (eq. 42) to P1 and P2 (eq. 43).
//!
//! Everything is computed on dual numbers carrying the gradient with respect to the ten
//! moments m_pq, p + q <= 3 (in `moment_indices(3)` order), so ∂s/∂m is exact to rounding
//! (forward-mode automatic differentiation; Appendix A of the paper, which has typos, is not
//! needed). The feature interaction matrix is then L_s = (∂s/∂m) L_m (eq. 30).

use crate::error::Error;
use crate::interaction::moment_indices;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Number of moments the features read: m_pq with p + q <= 3.
pub const NM: usize = 10;

/// A value and its gradient with respect to the ten moments.
#[derive(Debug, Clone, Copy)]
pub struct Dual {
    pub v: f64,
    pub g: [f64; NM],
}

impl Dual {
    pub fn constant(v: f64) -> Dual {
        Dual { v, g: [0.0; NM] }
    }

    fn map(self, v: f64, dv: f64) -> Dual {
        Dual { v, g: self.g.map(|g| g * dv) }
    }

    pub fn sqrt(self) -> Dual {
        let r = self.v.sqrt();
        self.map(r, 0.5 / r)
    }

    pub fn cos(self) -> Dual {
        self.map(self.v.cos(), -self.v.sin())
    }

    pub fn sin(self) -> Dual {
        self.map(self.v.sin(), self.v.cos())
    }

    /// atan2(y, x) with d = (x dy - y dx) / (x² + y²).
    pub fn atan2(y: Dual, x: Dual) -> Dual {
        let d = x.v * x.v + y.v * y.v;
        let mut g = [0.0; NM];
        for ((gk, &yk), &xk) in g.iter_mut().zip(&y.g).zip(&x.g) {
            *gk = (x.v * yk - y.v * xk) / d;
        }
        Dual { v: y.v.atan2(x.v), g }
    }

    fn scale(self, c: f64) -> Dual {
        self.map(self.v * c, c)
    }
}

impl Add for Dual {
    type Output = Dual;
    fn add(self, o: Dual) -> Dual {
        let mut g = self.g;
        for (a, b) in g.iter_mut().zip(o.g) {
            *a += b;
        }
        Dual { v: self.v + o.v, g }
    }
}

impl Sub for Dual {
    type Output = Dual;
    fn sub(self, o: Dual) -> Dual {
        self + (-o)
    }
}

impl Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        self.scale(-1.0)
    }
}

impl Mul for Dual {
    type Output = Dual;
    fn mul(self, o: Dual) -> Dual {
        let mut g = [0.0; NM];
        for ((gk, &a), &b) in g.iter_mut().zip(&self.g).zip(&o.g) {
            *gk = a * o.v + b * self.v;
        }
        Dual { v: self.v * o.v, g }
    }
}

impl Mul<f64> for Dual {
    type Output = Dual;
    fn mul(self, c: f64) -> Dual {
        self.scale(c)
    }
}

impl Div for Dual {
    type Output = Dual;
    fn div(self, o: Dual) -> Dual {
        let mut g = [0.0; NM];
        let d = o.v * o.v;
        for ((gk, &a), &b) in g.iter_mut().zip(&self.g).zip(&o.g) {
            *gk = (a * o.v - b * self.v) / d;
        }
        Dual { v: self.v / o.v, g }
    }
}

/// Which feature set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FeatureSet {
    /// (x_n, y_n, a_n, α), eq. (33).
    Scara,
    /// (x_n, y_n, a_n, r_P1, r_P2, α), eq. (44).
    SixDof,
}

/// The options of the features beyond the paper's choices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeatureOptions {
    pub set: FeatureSet,
    /// α over a full turn, (-π, π]: the paper's α (defined modulo π) plus π where the third
    /// central moment along the major axis at angle α is negative (the image's skew picks
    /// one of the two directions of the axis). Its Jacobian is α's.
    pub full_turn: bool,
    /// The distance of the 6-dof shift points P1, P2 from the centroid (eq. 43): None, the
    /// paper's sqrt(m00), which carries the intensity unit; Some(d), d sqrt(m00 / m00*) in
    /// normalized coordinates, which does not (and scales with the image as the paper's does).
    pub shift: Option<f64>,
    /// With `shift` Some(d): the points sit d from the centroid whatever m00 (a fixed length in
    /// normalized coordinates), so that r_P1, r_P2 do not change with the lighting either.
    pub shift_fixed: bool,
    /// Moments of a point set (ViSP's DISCRETE objects; Tahri & Chaumette, T-RO 2005), whose
    /// m00 does not change with the motion: the area that a_n and the shift length read is
    /// a = μ20 + μ02 instead of m00, and `m00_star` is the desired a*.
    pub discrete: bool,
}

impl FeatureOptions {
    /// The paper's features.
    pub fn paper(set: FeatureSet) -> Self {
        FeatureOptions {
            set,
            full_turn: false,
            shift: None,
            shift_fixed: false,
            discrete: false,
        }
    }
}

/// Feature values and their Jacobian: `ds_dm[i][k] = ∂s_i / ∂m_k`, k in moment_indices(3).
#[derive(Debug, Clone)]
pub struct Features {
    pub s: Vec<f64>,
    pub ds_dm: Vec<[f64; NM]>,
}

/// Moment (p, q), p + q <= 3, of a row-major dim x dim array, as a dual number seeded with
/// its own unit gradient.
fn seeded(m: &[f64], dim: usize) -> [[Dual; 4]; 4] {
    let mut d = [[Dual::constant(0.0); 4]; 4];
    for (k, (p, q)) in moment_indices(3).into_iter().enumerate() {
        let mut g = [0.0; NM];
        g[k] = 1.0;
        d[p][q] = Dual { v: m[p * dim + q], g };
    }
    d
}

fn binom(n: usize, k: usize) -> f64 {
    (1..=k).fold(1.0, |acc, i| acc * (n + 1 - i) as f64 / i as f64)
}

fn powi(x: Dual, e: usize) -> Dual {
    (0..e).fold(Dual::constant(1.0), |acc, _| acc * x)
}

/// Centred moments μ_pq (eq. 47), p + q <= 3, by the binomial theorem.
fn centred(d: &[[Dual; 4]; 4]) -> [[Dual; 4]; 4] {
    let m00 = d[0][0];
    let (xg, yg) = (d[1][0] / m00, d[0][1] / m00);
    let (nx, ny) = (-xg, -yg);
    let mut mu = [[Dual::constant(0.0); 4]; 4];
    for (p, q) in moment_indices(3) {
        let mut acc = Dual::constant(0.0);
        for (k, dk) in d[..=p].iter().enumerate() {
            for (l, &dkl) in dk[..=q].iter().enumerate() {
                let c = binom(p, k) * binom(q, l);
                acc = acc + dkl * powi(nx, p - k) * powi(ny, q - l) * c;
            }
        }
        mu[p][q] = acc;
    }
    mu
}

/// r = Φ1 / Φ2 (eqs. 40-41) of the third-order moments shifted to (xsh, ysh) (eq. 46).
fn ratio_at(mu: &[[Dual; 4]; 4], xsh: Dual, ysh: Dual) -> Dual {
    let shifted = |p: usize, q: usize| {
        let mut acc = Dual::constant(0.0);
        for k in 0..=p {
            for l in 0..=q {
                acc = acc + mu[p - k][q - l] * powi(xsh, k) * powi(ysh, l) * (binom(p, k) * binom(q, l));
            }
        }
        acc
    };
    let (t30, t21, t12, t03) = (shifted(3, 0), shifted(2, 1), shifted(1, 2), shifted(0, 3));
    let phi1 = t30 * t12 * 3.0 + t30 * t30 + t03 * t21 * 3.0 + t03 * t03;
    let phi2 = -(t30 * t12) + t21 * t21 - t03 * t21 + t12 * t12;
    phi1 / phi2
}

/// The paper's features of moments `m` (row-major dim x dim, dim >= 4) for the desired area
/// moment m00* and the desired depth Z*.
pub fn features(m: &[f64], dim: usize, set: FeatureSet, m00_star: f64, z_star: f64) -> Result<Features, Error> {
    features_with(m, dim, FeatureOptions::paper(set), m00_star, z_star)
}

/// The features with `opt`'s choices.
pub fn features_with(
    m: &[f64],
    dim: usize,
    opt: FeatureOptions,
    m00_star: f64,
    z_star: f64,
) -> Result<Features, Error> {
    if dim < 4 || m.len() != dim * dim {
        return Err(Error::BadParameter(format!(
            "features need moments up to order 3: a square array of dimension >= 4, got {} values for dimension {dim}",
            m.len()
        )));
    }
    let m00 = m[0];
    if !(m00.is_finite() && m00 > 0.0) {
        return Err(Error::BadParameter(format!(
            "m00 = {m00}: nothing in view (the features need m00 > 0)"
        )));
    }
    if !(m00_star.is_finite() && m00_star > 0.0) {
        return Err(Error::BadParameter(format!(
            "the desired m00* must be finite and > 0, got {m00_star}"
        )));
    }
    if !(z_star.is_finite() && z_star > 0.0) {
        return Err(Error::BadParameter(format!(
            "the desired depth Z* must be finite and > 0, got {z_star}"
        )));
    }
    if let Some(v) = moment_indices(3)
        .into_iter()
        .map(|(p, q)| m[p * dim + q])
        .find(|v| !v.is_finite())
    {
        return Err(Error::BadParameter(format!("moments must be finite, found {v}")));
    }
    let d = seeded(m, dim);
    let mu = centred(&d);
    // The area of eq. (33): m00, or μ20 + μ02 for a point set (whose m00 is constant).
    let area = if opt.discrete { mu[2][0] + mu[0][2] } else { d[0][0] };
    if !(area.v.is_finite() && area.v > 0.0) {
        return Err(Error::BadParameter(format!(
            "a = μ20 + μ02 = {}: the points coincide (the features of a point set need a > 0)",
            area.v
        )));
    }
    let an = (Dual::constant(m00_star) / area).sqrt() * z_star;
    let xn = d[1][0] / d[0][0] * an;
    let yn = d[0][1] / d[0][0] * an;
    if let Some(shift) = opt.shift {
        if !(shift.is_finite() && shift > 0.0) {
            return Err(Error::BadParameter(format!(
                "the shift length must be finite and > 0, got {shift}"
            )));
        }
    }
    let mut alpha = Dual::atan2(mu[1][1] * 2.0, mu[2][0] - mu[0][2]) * 0.5;
    if opt.full_turn {
        let (c, s) = (alpha.v.cos(), alpha.v.sin());
        let skew = c * c * c * mu[3][0].v
            + 3.0 * c * c * s * mu[2][1].v
            + 3.0 * c * s * s * mu[1][2].v
            + s * s * s * mu[0][3].v;
        if skew < 0.0 {
            // the other direction of the axis: α + π, brought into (-π, π]
            let turn = if alpha.v > 0.0 {
                -std::f64::consts::PI
            } else {
                std::f64::consts::PI
            };
            alpha = alpha + Dual::constant(turn);
        }
    }
    let fs: Vec<Dual> = match opt.set {
        FeatureSet::Scara => vec![xn, yn, an, alpha],
        FeatureSet::SixDof => {
            let radius = match opt.shift {
                None => area.sqrt(),
                Some(shift) if opt.shift_fixed => Dual::constant(shift),
                Some(shift) => (area / Dual::constant(m00_star)).sqrt() * shift,
            };
            let theta2 = alpha + Dual::constant(std::f64::consts::FRAC_PI_2);
            let r1 = ratio_at(&mu, radius * alpha.cos(), radius * alpha.sin());
            let r2 = ratio_at(&mu, radius * theta2.cos(), radius * theta2.sin());
            vec![xn, yn, an, r1, r2, alpha]
        }
    };
    Ok(Features {
        s: fs.iter().map(|f| f.v).collect(),
        ds_dm: fs.iter().map(|f| f.g).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn moments() -> Vec<f64> {
        // An asymmetric blob's moments (dim 5), made up but consistent in sign and scale.
        let mut m = vec![0.0; 25];
        let vals = [
            (0, 0, 2.0),
            (1, 0, 0.1),
            (0, 1, -0.05),
            (2, 0, 0.03),
            (1, 1, 0.004),
            (0, 2, 0.012),
            (3, 0, 0.0021),
            (2, 1, -0.0003),
            (1, 2, 0.0004),
            (0, 3, -0.0002),
        ];
        for (p, q, v) in vals {
            m[p * 5 + q] = v;
        }
        m
    }

    #[test]
    fn jacobian_matches_central_differences() {
        let m = moments();
        for set in [FeatureSet::Scara, FeatureSet::SixDof] {
            let f = features(&m, 5, set, 1.7, 1.3).unwrap();
            for (k, (p, q)) in moment_indices(3).into_iter().enumerate() {
                let h = 1e-7 * m[p * 5 + q].abs().max(1e-4);
                let (mut mp, mut mm) = (m.clone(), m.clone());
                mp[p * 5 + q] += h;
                mm[p * 5 + q] -= h;
                let (fp, fm) = (
                    features(&mp, 5, set, 1.7, 1.3).unwrap(),
                    features(&mm, 5, set, 1.7, 1.3).unwrap(),
                );
                for i in 0..f.s.len() {
                    let fd = (fp.s[i] - fm.s[i]) / (2.0 * h);
                    let scale = f.ds_dm[i].iter().fold(0.0f64, |a, v| a.max(v.abs()));
                    assert!(
                        (fd - f.ds_dm[i][k]).abs() <= 1e-5 * scale,
                        "{set:?} s{i} m{p}{q}: {fd} vs {}",
                        f.ds_dm[i][k]
                    );
                }
            }
        }
    }

    #[test]
    fn the_options_have_exact_jacobians_too() {
        let m = moments();
        for opt in [
            FeatureOptions {
                set: FeatureSet::SixDof,
                full_turn: true,
                shift: None,
                shift_fixed: false,
                discrete: false,
            },
            FeatureOptions {
                set: FeatureSet::SixDof,
                full_turn: false,
                shift: Some(0.3),
                shift_fixed: false,
                discrete: false,
            },
            FeatureOptions {
                set: FeatureSet::SixDof,
                full_turn: false,
                shift: Some(0.3),
                shift_fixed: true,
                discrete: false,
            },
            FeatureOptions {
                set: FeatureSet::Scara,
                full_turn: true,
                shift: None,
                shift_fixed: false,
                discrete: false,
            },
            FeatureOptions { discrete: true, ..FeatureOptions::paper(FeatureSet::Scara) },
            FeatureOptions { discrete: true, ..FeatureOptions::paper(FeatureSet::SixDof) },
            FeatureOptions {
                set: FeatureSet::SixDof,
                full_turn: false,
                shift: Some(0.3),
                shift_fixed: false,
                discrete: true,
            },
        ] {
            let f = features_with(&m, 5, opt, 1.7, 1.3).unwrap();
            for (k, (p, q)) in moment_indices(3).into_iter().enumerate() {
                let h = 1e-7 * m[p * 5 + q].abs().max(1e-4);
                let (mut mp, mut mm) = (m.clone(), m.clone());
                mp[p * 5 + q] += h;
                mm[p * 5 + q] -= h;
                let fp = features_with(&mp, 5, opt, 1.7, 1.3).unwrap();
                let fm = features_with(&mm, 5, opt, 1.7, 1.3).unwrap();
                for i in 0..f.s.len() {
                    let fd = (fp.s[i] - fm.s[i]) / (2.0 * h);
                    let scale = f.ds_dm[i].iter().fold(0.0f64, |a, v| a.max(v.abs()));
                    assert!((fd - f.ds_dm[i][k]).abs() <= 1e-5 * scale, "{opt:?} s{i} m{p}{q}");
                }
            }
        }
    }

    #[test]
    fn the_full_turn_orientation_follows_the_skew() {
        // The blob's skew along its major axis is positive: α is the paper's; flipping the
        // odd moments (the image turned by π) gives α ± π.
        let m = moments();
        let opt = FeatureOptions {
            set: FeatureSet::Scara,
            full_turn: true,
            shift: None,
            shift_fixed: false,
            discrete: false,
        };
        let paper = features(&m, 5, FeatureSet::Scara, 1.0, 1.0).unwrap().s[3];
        let a = features_with(&m, 5, opt, 1.0, 1.0).unwrap().s[3];
        let mut turned = m.clone();
        for (p, q) in moment_indices(3) {
            if (p + q) % 2 == 1 {
                turned[p * 5 + q] = -turned[p * 5 + q];
            }
        }
        let b = features_with(&turned, 5, opt, 1.0, 1.0).unwrap().s[3];
        assert!(a == paper || (a - paper).abs() == std::f64::consts::PI);
        let d = (b - a).rem_euclid(2.0 * std::f64::consts::PI);
        assert!((d - std::f64::consts::PI).abs() < 1e-12, "{a} {b}");
    }

    #[test]
    fn the_shift_length_makes_the_features_scale_free() {
        // Intensities times 255: the paper's r_P1, r_P2 change, the scale-free ones do not.
        let m = moments();
        let m255: Vec<f64> = m.iter().map(|v| v * 255.0).collect();
        let opt = FeatureOptions {
            set: FeatureSet::SixDof,
            full_turn: false,
            shift: Some(0.3),
            shift_fixed: false,
            discrete: false,
        };
        let (a, b) = (
            features_with(&m, 5, opt, 1.7, 1.3).unwrap(),
            features_with(&m255, 5, opt, 1.7 * 255.0, 1.3).unwrap(),
        );
        for i in 0..6 {
            assert!(
                (a.s[i] - b.s[i]).abs() <= 1e-12 * a.s[i].abs().max(1.0),
                "s{i}: {} vs {}",
                a.s[i],
                b.s[i]
            );
        }
        let (p, q) = (
            features(&m, 5, FeatureSet::SixDof, 1.7, 1.3).unwrap(),
            features(&m255, 5, FeatureSet::SixDof, 1.7 * 255.0, 1.3).unwrap(),
        );
        assert!((p.s[3] - q.s[3]).abs() > 1e-3 * p.s[3].abs());
        assert!(features_with(&m, 5, FeatureOptions { shift: Some(-1.0), ..opt }, 1.0, 1.0).is_err());
    }

    #[test]
    fn a_fixed_shift_length_makes_r_independent_of_the_lighting() {
        // The current image 1.3 times brighter, the desired m00* unchanged: the scaled shift
        // points move (sqrt(1.3) farther), the fixed ones do not, so r_P1, r_P2 keep their values
        // (x_n, y_n and a_n carry m00 through a_n, as in the paper).
        let m = moments();
        let bright: Vec<f64> = m.iter().map(|v| v * 1.3).collect();
        let scaled = FeatureOptions {
            set: FeatureSet::SixDof,
            full_turn: false,
            shift: Some(0.3),
            shift_fixed: false,
            discrete: false,
        };
        let fixed = FeatureOptions { shift_fixed: true, ..scaled };
        let r = |opt, m: &[f64]| features_with(m, 5, opt, 1.7, 1.3).unwrap().s;
        let (a, b) = (r(fixed, &m), r(fixed, &bright));
        for i in [3, 4, 5] {
            assert!(
                (a[i] - b[i]).abs() <= 1e-12 * a[i].abs().max(1.0),
                "s{i}: {} vs {}",
                a[i],
                b[i]
            );
        }
        let (c, d) = (r(scaled, &m), r(scaled, &bright));
        assert!((c[3] - d[3]).abs() > 1e-3 * c[3].abs());
    }

    #[test]
    fn a_point_set_reads_its_area_from_the_second_order_moments() {
        // a = μ20 + μ02 in a_n = Z* sqrt(a*/a); x_n, y_n are x_g a_n, α does not change.
        // Three times every point (the moments and a* times 3) changes none of the features
        // but the paper-shifted r_P1, r_P2, whose shift length sqrt(a) grows by sqrt(3); a
        // length d sqrt(a / a*) does not.
        let m = moments();
        let (m00, m10, m01) = (m[0], m[5], m[1]);
        let a = m[10] - m10 * m10 / m00 + m[2] - m01 * m01 / m00;
        for set in [FeatureSet::Scara, FeatureSet::SixDof] {
            let opt = FeatureOptions { discrete: true, ..FeatureOptions::paper(set) };
            let f = features_with(&m, 5, opt, 0.7 * a, 1.3).unwrap();
            let an = 1.3 * 0.7f64.sqrt();
            let dense = features(&m, 5, set, 1.7, 1.3).unwrap();
            assert!((f.s[2] - an).abs() <= 1e-15 * an, "{} vs {an}", f.s[2]);
            assert!((f.s[0] - m10 / m00 * an).abs() <= 1e-15 && (f.s[1] - m01 / m00 * an).abs() <= 1e-15);
            assert_eq!(f.s.last(), dense.s.last());
            let m3: Vec<f64> = m.iter().map(|v| v * 3.0).collect();
            let scaled = FeatureOptions { shift: Some(0.3), ..opt };
            for o in [opt, scaled] {
                let (f, g) = (
                    features_with(&m, 5, o, 0.7 * a, 1.3).unwrap(),
                    features_with(&m3, 5, o, 3.0 * 0.7 * a, 1.3).unwrap(),
                );
                for (i, (x, y)) in f.s.iter().zip(&g.s).enumerate() {
                    let same = (x - y).abs() <= 1e-13 * x.abs().max(1.0);
                    assert_eq!(
                        same,
                        o.shift.is_some() || !(3..5).contains(&i) || f.s.len() == 4,
                        "s{i}: {x} vs {y}"
                    );
                }
            }
        }
        // Coincident points: no area, an error (not a NaN).
        let mut one = vec![0.0; 25];
        (one[0], one[5], one[1], one[10], one[6], one[2]) = (2.0, 1.0, 0.5, 0.5, 0.25, 0.125); // twice (0.5, 0.25)
        let opt = FeatureOptions { discrete: true, ..FeatureOptions::paper(FeatureSet::Scara) };
        assert!(features_with(&one, 5, opt, 1.0, 1.0).is_err());
    }

    #[test]
    fn bad_moments_are_errors() {
        let mut m = moments();
        assert!(features(&m, 5, FeatureSet::Scara, 1.0, 1.0).is_ok());
        assert!(features(&m[..16], 4, FeatureSet::Scara, 1.0, 1.0).is_ok());
        assert!(features(&m, 4, FeatureSet::Scara, 1.0, 1.0).is_err());
        assert!(features(&m, 5, FeatureSet::Scara, 0.0, 1.0).is_err());
        assert!(features(&m, 5, FeatureSet::Scara, 1.0, f64::NAN).is_err());
        m[0] = 0.0;
        assert!(features(&m, 5, FeatureSet::Scara, 1.0, 1.0).is_err());
        m[0] = 1.0;
        m[6] = f64::INFINITY;
        assert!(features(&m, 5, FeatureSet::SixDof, 1.0, 1.0).is_err());
    }
}
