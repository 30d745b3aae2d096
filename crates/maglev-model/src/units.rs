//! Quantities whose unit is easy to get wrong at an interface.
//!
//! A value that crosses a crate boundary or reaches a file carries its unit
//! in its type: a [`Gap`] is never a current, and a gap in millimetres is
//! never taken for one in metres. Each type stores SI and is
//! `#[serde(transparent)]`, so files hold the bare SI number they always
//! held; the accessors say the unit at every use (`gap.mm()`, `i.a()`).
//!
//! There is deliberately no `Display`: a table, a CSV column or a message
//! prints a number in the unit its header names, so every print goes
//! through an accessor, and a field that becomes a unit type cannot change
//! a printed number without the compiler pointing at the line. `Debug` is
//! the bare SI number, as `f64` prints it.
//!
//! Newtypes rather than the `uom` crate: the program needs five quantities
//! and almost no arithmetic between different ones (the physics inside a
//! function stays in `f64`), while `uom` would put a generic dimension system
//! into every signature and its serde form into every file. The arithmetic a
//! quantity supports is the one that keeps its unit: sums, differences,
//! scaling by a number and ratios.
//!
//! ```
//! use maglev_model::units::{Current, Gap};
//! let a = Gap::from_mm(8.0);
//! assert_eq!(a.m(), 8e-3);
//! // 8 mm − 7 mm is 1 mm to within the rounding of the two conversions.
//! assert!(((a - Gap::from_mm(7.0)).mm() - 1.0).abs() < 1e-12);
//! let i = Current::from_a(26.0) * 1.5;
//! assert_eq!(i.a(), 39.0);
//! // Files keep the bare SI number.
//! assert_eq!(serde_json::to_string(&a).unwrap(), "0.008");
//! ```

use std::fmt;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

macro_rules! quantity {
    ($(#[$doc:meta])* $name:ident, $from:ident, $get:ident, $unit:literal) => {
        $(#[$doc])*
        #[derive(
            Clone, Copy, PartialEq, PartialOrd, Default,
            serde::Serialize, serde::Deserialize,
        )]
        #[serde(transparent)]
        pub struct $name(f64);

        /// The bare SI number, as `f64` prints it: a struct's `Debug` text
        /// (which the sweep fingerprint hashes) does not change when one of
        /// its fields gets a unit type.
        impl fmt::Debug for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                fmt::Debug::fmt(&self.0, f)
            }
        }

        impl $name {
            /// Zero of this quantity.
            pub const ZERO: Self = Self(0.0);

            #[doc = concat!("From a value in ", $unit, ".")]
            pub const fn $from(value: f64) -> Self {
                Self(value)
            }

            #[doc = concat!("The value in ", $unit, ".")]
            pub const fn $get(self) -> f64 {
                self.0
            }

            /// The magnitude.
            pub fn abs(self) -> Self {
                Self(self.0.abs())
            }

            /// The larger of two (`f64::max`: a NaN loses).
            pub fn max(self, other: Self) -> Self {
                Self(self.0.max(other.0))
            }

            /// The smaller of two (`f64::min`: a NaN loses).
            pub fn min(self, other: Self) -> Self {
                Self(self.0.min(other.0))
            }

            /// Whether the value is finite.
            pub fn is_finite(self) -> bool {
                self.0.is_finite()
            }
        }

        impl Add for $name {
            type Output = Self;
            fn add(self, rhs: Self) -> Self {
                Self(self.0 + rhs.0)
            }
        }

        impl AddAssign for $name {
            fn add_assign(&mut self, rhs: Self) {
                self.0 += rhs.0;
            }
        }

        impl Sub for $name {
            type Output = Self;
            fn sub(self, rhs: Self) -> Self {
                Self(self.0 - rhs.0)
            }
        }

        impl SubAssign for $name {
            fn sub_assign(&mut self, rhs: Self) {
                self.0 -= rhs.0;
            }
        }

        impl Neg for $name {
            type Output = Self;
            fn neg(self) -> Self {
                Self(-self.0)
            }
        }

        impl Mul<f64> for $name {
            type Output = Self;
            fn mul(self, rhs: f64) -> Self {
                Self(self.0 * rhs)
            }
        }

        impl MulAssign<f64> for $name {
            fn mul_assign(&mut self, rhs: f64) {
                self.0 *= rhs;
            }
        }

        impl Div<f64> for $name {
            type Output = Self;
            fn div(self, rhs: f64) -> Self {
                Self(self.0 / rhs)
            }
        }

        /// The ratio of two values of the same quantity is a number.
        impl Div for $name {
            type Output = f64;
            fn div(self, rhs: Self) -> f64 {
                self.0 / rhs.0
            }
        }
    };
}

quantity!(
    /// An air gap: pole face to rail underside, positive, stored in metres.
    ///
    /// The command line and plots speak millimetres, the physics metres;
    /// `Gap` is where the two meet ([`Gap::from_mm`], [`Gap::mm`]).
    Gap,
    from_m,
    m,
    "metres"
);

impl Gap {
    /// From a value in millimetres.
    pub fn from_mm(mm: f64) -> Self {
        Self(mm * 1e-3)
    }

    /// The value in millimetres.
    pub fn mm(self) -> f64 {
        self.0 * 1e3
    }
}

quantity!(
    /// A coil current, in amperes (non-negative in a two-quadrant chopper).
    Current,
    from_a,
    a,
    "amperes"
);

quantity!(
    /// A voltage: a chopper's output, a DC link, a command, in volts.
    Voltage,
    from_v,
    v,
    "volts"
);

quantity!(
    /// A force, in newtons.
    Force,
    from_n,
    n,
    "newtons"
);

quantity!(
    /// A time on the simulated timeline, or a span of it, in seconds.
    Time,
    from_s,
    s,
    "seconds"
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn millimetres_and_metres_meet_only_in_gap() {
        // 7.5 mm is exact in neither unit; the round trip must not drift
        // by more than the one rounding of each scaling (2 ulp).
        let g = Gap::from_mm(7.5);
        assert!((g.mm() - 7.5).abs() <= 2.0 * f64::EPSILON * 7.5);
        assert_eq!(Gap::from_m(0.008).m(), 0.008);
    }

    #[test]
    fn arithmetic_keeps_the_unit_and_the_bits() {
        // The operations are the f64 ones, bit for bit, so moving a field to
        // a unit type cannot change a result.
        let (x, y) = (0.1f64, 0.2f64);
        assert_eq!((Current::from_a(x) + Current::from_a(y)).a(), x + y);
        assert_eq!((Voltage::from_v(x) - Voltage::from_v(y)).v(), x - y);
        assert_eq!((Force::from_n(x) * 3.0).n(), x * 3.0);
        let mut f = Force::from_n(x);
        f *= 3.0;
        assert_eq!(f.n(), x * 3.0);
        assert_eq!((Time::from_s(x) / 3.0).s(), x / 3.0);
        assert_eq!(Gap::from_m(x) / Gap::from_m(y), x / y);
        assert_eq!(Current::from_a(-x).abs().a(), x);
        assert_eq!(format!("{:?}", Gap::from_m(0.008)), format!("{:?}", 0.008));
    }

    #[test]
    fn files_hold_the_bare_si_number() {
        let v: Voltage = serde_json::from_str("330.5").unwrap();
        assert_eq!(v.v(), 330.5);
        assert_eq!(
            serde_json::to_string(&Force::from_n(7314.25)).unwrap(),
            "7314.25"
        );
    }
}
