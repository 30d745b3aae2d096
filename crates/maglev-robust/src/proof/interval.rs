//! A small outward-rounded interval arithmetic.
//!
//! IEEE 754 `+ − × ÷ √` are correctly rounded to nearest, so the exact
//! result lies within half an ulp of the computed one; widening each bound by
//! one ulp ([`f64::next_down`] / [`f64::next_up`]) therefore encloses the
//! exact result of every operation on the exact bounds. Nothing else is used
//! (no `powf`, `exp` or `ln`, whose libm accuracy is not specified), so an
//! [`Interval`] computed here contains every real value the expression takes
//! over its interval arguments.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A closed interval `[lo, hi]` of reals.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Interval {
    pub lo: f64,
    pub hi: f64,
}

fn down(x: f64) -> f64 {
    if x.is_finite() {
        x.next_down()
    } else {
        x
    }
}

fn up(x: f64) -> f64 {
    if x.is_finite() {
        x.next_up()
    } else {
        x
    }
}

impl Interval {
    /// `[lo, hi]`. # Panics when `lo > hi` or either is NaN.
    pub fn new(lo: f64, hi: f64) -> Self {
        assert!(lo <= hi, "empty interval [{lo}, {hi}]");
        Self { lo, hi }
    }

    /// The exact f64 number `x` (a degenerate interval).
    pub fn point(x: f64) -> Self {
        Self::new(x, x)
    }

    /// `[c − r, c + r]` rounded outward (`r ≥ 0`).
    pub fn around(c: f64, r: f64) -> Self {
        Self::new(down(c - r), up(c + r))
    }

    /// The hull of two intervals.
    pub fn hull(self, o: Self) -> Self {
        Self::new(self.lo.min(o.lo), self.hi.max(o.hi))
    }

    pub fn contains(self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }

    pub fn width(self) -> f64 {
        up(self.hi - self.lo)
    }

    /// An f64 midpoint `c` and radius `r` with `[lo, hi] ⊂ [c − r, c + r]`
    /// exactly (`r` rounded up from both sides).
    pub fn mid_rad(self) -> (f64, f64) {
        let c = 0.5 * self.lo + 0.5 * self.hi;
        let r = up(self.hi - c).max(up(c - self.lo));
        (c, r)
    }

    /// `max |x|` over the interval.
    pub fn mag(self) -> f64 {
        self.lo.abs().max(self.hi.abs())
    }

    /// `x²` (tighter than `x · x` when the interval contains 0).
    pub fn sqr(self) -> Self {
        if self.lo >= 0.0 {
            Self::new(down(self.lo * self.lo), up(self.hi * self.hi))
        } else if self.hi <= 0.0 {
            Self::new(down(self.hi * self.hi), up(self.lo * self.lo))
        } else {
            Self::new(0.0, up(self.mag() * self.mag()))
        }
    }

    /// `√x` for `x ≥ 0` (negative parts are clipped: callers only take roots
    /// of positive quantities).
    pub fn sqrt(self) -> Self {
        Self::new(
            down(self.lo.max(0.0).sqrt()).max(0.0),
            up(self.hi.max(0.0).sqrt()),
        )
    }

    /// `1/x` for an interval not containing 0.
    ///
    /// # Panics
    /// When the interval contains 0.
    pub fn recip(self) -> Self {
        assert!(self.lo > 0.0 || self.hi < 0.0, "1/x of {self:?}");
        Self::new(down(1.0 / self.hi), up(1.0 / self.lo))
    }

    /// The larger of two intervals, elementwise (`max` is monotone).
    pub fn max(self, o: Self) -> Self {
        Self::new(self.lo.max(o.lo), self.hi.max(o.hi))
    }

    /// The intersection, or `None` when empty.
    pub fn intersect(self, o: Self) -> Option<Self> {
        let (lo, hi) = (self.lo.max(o.lo), self.hi.min(o.hi));
        (lo <= hi).then_some(Self { lo, hi })
    }
}

impl From<f64> for Interval {
    fn from(x: f64) -> Self {
        Self::point(x)
    }
}

impl Add for Interval {
    type Output = Interval;
    fn add(self, o: Interval) -> Interval {
        Interval::new(down(self.lo + o.lo), up(self.hi + o.hi))
    }
}

impl Sub for Interval {
    type Output = Interval;
    fn sub(self, o: Interval) -> Interval {
        Interval::new(down(self.lo - o.hi), up(self.hi - o.lo))
    }
}

impl Neg for Interval {
    type Output = Interval;
    fn neg(self) -> Interval {
        Interval::new(-self.hi, -self.lo)
    }
}

impl Mul for Interval {
    type Output = Interval;
    fn mul(self, o: Interval) -> Interval {
        let p = [
            self.lo * o.lo,
            self.lo * o.hi,
            self.hi * o.lo,
            self.hi * o.hi,
        ];
        // 0 · ∞ cannot occur: every bound here is finite.
        let lo = p.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = p.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Interval::new(down(lo), up(hi))
    }
}

impl Div for Interval {
    type Output = Interval;
    fn div(self, o: Interval) -> Interval {
        let p = [
            self.lo / o.lo,
            self.lo / o.hi,
            self.hi / o.lo,
            self.hi / o.hi,
        ];
        assert!(o.lo > 0.0 || o.hi < 0.0, "division by {o:?}");
        let lo = p.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = p.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Interval::new(down(lo), up(hi))
    }
}

macro_rules! with_f64 {
    ($($tr:ident $f:ident),*) => {$(
        impl $tr<f64> for Interval {
            type Output = Interval;
            fn $f(self, o: f64) -> Interval { $tr::$f(self, Interval::point(o)) }
        }
        impl $tr<Interval> for f64 {
            type Output = Interval;
            fn $f(self, o: Interval) -> Interval { $tr::$f(Interval::point(self), o) }
        }
    )*};
}
with_f64!(Add add, Sub sub, Mul mul, Div div);

/// An upper bound of `a + b` (both finite).
pub fn add_up(a: f64, b: f64) -> f64 {
    up(a + b)
}

/// An upper bound of `a · b`.
pub fn mul_up(a: f64, b: f64) -> f64 {
    up(a * b)
}

/// A lower bound of `a − b`.
pub fn sub_down(a: f64, b: f64) -> f64 {
    down(a - b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn operations_enclose_the_exact_result() {
        // 0.1 is not representable: 0.1 + 0.2 ≠ 0.3 in f64, but the
        // enclosure of the sum contains the f64 nearest to 0.3's neighbours.
        let s = Interval::point(0.1) + Interval::point(0.2);
        assert!(s.contains(0.1 + 0.2) && s.lo < s.hi);
        let x = Interval::new(-1.0, 2.0);
        assert_eq!(x.sqr().lo, 0.0);
        assert!((x * x).lo < 0.0);
        let r = Interval::new(2.0, 4.0).recip();
        assert!(r.contains(0.25) && r.contains(0.5));
        let q = Interval::new(2.0, 2.0).sqrt();
        assert!(q.contains(std::f64::consts::SQRT_2));
        let (c, rad) = Interval::new(1.0, 3.0).mid_rad();
        assert!(c - rad <= 1.0 && c + rad >= 3.0);
    }
}
