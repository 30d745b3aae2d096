//! Reference singular values in double-double arithmetic (about 106
//! significant bits), to measure the f64 SVDs' errors against.
//!
//! One-sided Jacobi computes every singular value of `A = B D` (`D`
//! diagonal, `B` with unit columns) to a relative error of about
//! `n eps kappa(B)` of its arithmetic (Demmel and Veselić 1992), and
//! every one to `n eps` of the largest; with double-double's `eps ~ 1e-32`
//! that is far below the f64 errors measured against it (~1e-16 of the
//! largest).

use std::cmp::Ordering;
use std::ops::{Add, Div, Mul, Neg, Sub};

use nalgebra::DMatrix;

/// `hi + lo` with `|lo| <= ulp(hi) / 2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dd {
    pub hi: f64,
    pub lo: f64,
}

impl Dd {
    pub const ZERO: Self = Self { hi: 0.0, lo: 0.0 };

    pub fn from(x: f64) -> Self {
        Self { hi: x, lo: 0.0 }
    }

    pub fn abs(self) -> Self {
        if self.hi < 0.0 {
            -self
        } else {
            self
        }
    }

    /// Newton's step from the f64 square root doubles its 53 bits.
    pub fn sqrt(self) -> Self {
        if self.hi <= 0.0 {
            return Self::ZERO;
        }
        let y = Self::from(self.hi.sqrt());
        y + (self - y * y) / (y + y)
    }

    pub fn to_f64(self) -> f64 {
        self.hi + self.lo
    }
}

/// `a + b = s + e` exactly.
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// `a + b = s + e` exactly, for `|a| >= |b|`.
fn quick_two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    Dd {
        hi: s,
        lo: b - (s - a),
    }
}

impl Add for Dd {
    type Output = Self;
    fn add(self, y: Self) -> Self {
        let (s, e) = two_sum(self.hi, y.hi);
        let (t, f) = two_sum(self.lo, y.lo);
        let r = quick_two_sum(s, e + t);
        quick_two_sum(r.hi, r.lo + f)
    }
}

impl Neg for Dd {
    type Output = Self;
    fn neg(self) -> Self {
        Self {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
}

impl Sub for Dd {
    type Output = Self;
    fn sub(self, y: Self) -> Self {
        self + -y
    }
}

impl Mul for Dd {
    type Output = Self;
    fn mul(self, y: Self) -> Self {
        let p = self.hi * y.hi;
        let e = self.hi.mul_add(y.hi, -p);
        quick_two_sum(p, e + (self.hi * y.lo + self.lo * y.hi))
    }
}

impl Div for Dd {
    type Output = Self;
    fn div(self, y: Self) -> Self {
        let q1 = self.hi / y.hi;
        let r = self - y * Self::from(q1);
        let q2 = r.hi / y.hi;
        let r = r - y * Self::from(q2);
        quick_two_sum(q1, q2) + Self::from(r.hi / y.hi)
    }
}

impl PartialOrd for Dd {
    fn partial_cmp(&self, y: &Self) -> Option<Ordering> {
        (self.hi, self.lo).partial_cmp(&(y.hi, y.lo))
    }
}

/// The singular values of `a` (any shape), descending, by one-sided
/// Jacobi in double-double until every column pair is orthogonal to 1e-30
/// relative.
pub fn singular_values(a: &DMatrix<f64>) -> Vec<Dd> {
    let a = if a.nrows() < a.ncols() {
        a.transpose()
    } else {
        a.clone()
    };
    let (m, n) = a.shape();
    let mut w: Vec<Vec<Dd>> = (0..n)
        .map(|j| (0..m).map(|i| Dd::from(a[(i, j)])).collect())
        .collect();
    let dot = |x: &[Dd], y: &[Dd]| x.iter().zip(y).fold(Dd::ZERO, |s, (a, b)| s + *a * *b);
    let one = Dd::from(1.0);
    for _ in 0..100 {
        let mut rotated = false;
        for p in 0..n {
            for q in p + 1..n {
                let (a, b) = (dot(&w[p], &w[p]), dot(&w[q], &w[q]));
                let g = dot(&w[p], &w[q]);
                if g.hi.abs() <= 1e-30 * a.hi.sqrt() * b.hi.sqrt() {
                    continue;
                }
                rotated = true;
                let zeta = (b - a) / (g + g);
                let t = if zeta.hi.abs() > 1e100 {
                    one / (zeta + zeta)
                } else {
                    let t = one / (zeta.abs() + (one + zeta * zeta).sqrt());
                    if zeta.hi < 0.0 {
                        -t
                    } else {
                        t
                    }
                };
                let c = one / (one + t * t).sqrt();
                let s = c * t;
                let (left, right) = w.split_at_mut(q);
                for (x, y) in left[p].iter_mut().zip(right[0].iter_mut()) {
                    (*x, *y) = (c * *x - s * *y, s * *x + c * *y);
                }
            }
        }
        if !rotated {
            let mut s: Vec<Dd> = w.iter().map(|c| dot(c, c).sqrt()).collect();
            s.sort_by(|x, y| y.partial_cmp(x).unwrap());
            return s;
        }
    }
    panic!("double-double Jacobi did not converge");
}
