//! Interval matrices in midpoint-radius form with rigorous bounds on the
//! rounding of their floating-point products.

use super::pt;
use crate::proof::enclosure::IMat;
use crate::proof::interval::Interval;
use nalgebra::DMatrix;

/// An interval matrix in midpoint-radius form, `[c − r, c + r]` entrywise,
/// multiplied with floating-point matrix products and a derived rounding
/// bound (Higham's `|fl(AB) − AB| ≤ γ_n |A||B|`, `γ_n = n u/(1 − n u)`, for
/// any summation order) instead of one interval operation per term: the
/// `n³` products of a step then cost two or three f64 matrix products.
pub(super) struct MidRad {
    pub(super) c: DMatrix<f64>,
    pub(super) r: DMatrix<f64>,
}

const UNIT: f64 = 1.0 / 9_007_199_254_740_992.0; // 2⁻⁵³

/// `γ_n` rounded up (`n u < 2⁻³⁰` here).
fn gamma(n: usize) -> f64 {
    let nu = n as f64 * UNIT;
    (nu * (1.0 + 2.0 * nu)).next_up()
}

/// An upper bound of the exact `X·Y` for nonnegative `X`, `Y` from
/// `fl(X·Y)` (`exact ≤ fl/(1 − γ_n)`), plus underflow.
fn upper_product(x: &DMatrix<f64>, y: &DMatrix<f64>) -> DMatrix<f64> {
    let g = gamma(x.ncols());
    (x * y).map(|v| (v * (1.0 + 2.0 * g)).next_up() + f64::MIN_POSITIVE)
}

impl MidRad {
    pub(super) fn from_intervals(m: &IMat) -> Self {
        let (rows, cols) = (m.len(), m[0].len());
        let mut c = DMatrix::zeros(rows, cols);
        let mut r = DMatrix::zeros(rows, cols);
        for i in 0..rows {
            for j in 0..cols {
                let (mc, mr) = m[i][j].mid_rad();
                c[(i, j)] = mc;
                r[(i, j)] = mr;
            }
        }
        Self { c, r }
    }

    pub(super) fn entry(&self, i: usize, j: usize) -> Interval {
        Interval::around(self.c[(i, j)], self.r[(i, j)])
    }

    /// `self · other` (both intervals).
    pub(super) fn times(&self, other: &Self) -> Self {
        let c = &self.c * &other.c;
        let (ac, bc) = (self.c.abs(), other.c.abs());
        let rounding = upper_product(&ac, &bc) * gamma(self.c.ncols());
        // |A_c| B_r + A_r (|B_c| + B_r).
        let spread = upper_product(&ac, &other.r) + upper_product(&self.r, &(bc + &other.r));
        let r = (spread + rounding).map(|v| (v * (1.0 + 4.0 * UNIT)).next_up());
        Self { c, r }
    }

    /// `self · a` for an exact `a` (e.g. 1/k): each entry rounded outward.
    pub(super) fn scaled(&self, a: f64) -> Self {
        let c = self.c.map(|x| x * a);
        let r = self.r.zip_map(&self.c, |r, x| {
            ((r * a.abs()).next_up() + (x * a).abs() * 2.0 * UNIT).next_up()
        });
        Self { c, r }
    }

    pub(super) fn plus(&self, o: &Self) -> Self {
        let c = &self.c + &o.c;
        let r = (&self.r + &o.r).zip_map(&c, |r, x| {
            ((r * (1.0 + 2.0 * UNIT)).next_up() + x.abs() * UNIT).next_up()
        });
        Self { c, r }
    }

    /// `(c ± r) · D` for a point `D`.
    pub(super) fn times_point(&self, d: &DMatrix<f64>) -> Self {
        let c = &self.c * d;
        let ad = d.abs();
        let rounding = upper_product(&self.c.abs(), &ad) * gamma(d.nrows());
        let spread = upper_product(&self.r, &ad);
        let r = (spread + rounding).map(|v| (v * (1.0 + 4.0 * UNIT)).next_up());
        Self { c, r }
    }

    /// `(P ± δ) · self` for a point `P` and a uniform radius `δ`.
    pub(super) fn left_times(&self, p: &DMatrix<f64>, delta: f64) -> Self {
        let c = p * &self.c;
        let ap = p.abs();
        let rounding = upper_product(&ap, &self.c.abs()) * gamma(p.ncols());
        let spread = upper_product(&ap, &self.r);
        // δ Σ_k (|c_kj| + r_kj) for every row.
        let cols: Vec<f64> = (0..self.c.ncols())
            .map(|j| {
                (0..self.c.nrows()).fold(0.0f64, |acc, k| {
                    (acc + (self.c[(k, j)].abs() + self.r[(k, j)]).next_up()).next_up()
                })
            })
            .collect();
        let mut r = spread + rounding;
        for i in 0..r.nrows() {
            for j in 0..r.ncols() {
                let d = (delta * cols[j] * (1.0 + 4.0 * UNIT)).next_up();
                r[(i, j)] = ((r[(i, j)] + d) * (1.0 + 4.0 * UNIT)).next_up();
            }
        }
        Self { c, r }
    }

    /// `self · v` for an interval vector.
    pub(super) fn times_vec(&self, v: &[Interval]) -> Vec<Interval> {
        (0..self.c.nrows())
            .map(|i| (0..self.c.ncols()).fold(pt(0.0), |acc, j| acc + self.entry(i, j) * v[j]))
            .collect()
    }
}

/// A uniform radius `δ` with `A⁻¹ ∈ Aᵀ ± δ` entrywise, for a nearly
/// orthogonal `A`: with `E = I − AᵀA` and `‖E‖∞ < 1`,
/// `A⁻¹ = (I − E)⁻¹ Aᵀ = Aᵀ + E (I − E)⁻¹ Aᵀ`, `|·| ≤ ‖E‖∞ ‖Aᵀ‖∞ / (1 − ‖E‖∞)`.
pub(super) fn orthogonal_inverse_radius(a: &DMatrix<f64>) -> Option<f64> {
    let n = a.nrows();
    let r = a.transpose();
    let ra = &r * a;
    let rounding = upper_product(&r.abs(), &a.abs()) * gamma(n);
    let mut e = 0.0f64;
    let mut r_norm = 0.0f64;
    for i in 0..n {
        let mut row = 0.0f64;
        let mut rrow = 0.0f64;
        for j in 0..n {
            let id = if i == j { 1.0 } else { 0.0 };
            let dev = Interval::point(id) - Interval::point(ra[(i, j)]);
            row = (row + (dev.mag() + rounding[(i, j)]).next_up()).next_up();
            rrow = (rrow + r[(i, j)].abs()).next_up();
        }
        e = e.max(row);
        r_norm = r_norm.max(rrow);
    }
    if e >= 0.5 {
        return None;
    }
    Some((pt(e) * r_norm / (pt(1.0) - pt(e))).hi)
}
