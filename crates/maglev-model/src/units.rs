//! Quantities whose unit is easy to get wrong at an interface.

use std::fmt;

/// An air gap: pole face to rail underside, positive, stored in metres.
///
/// The command line and plots speak millimetres, the physics metres; `Gap`
/// is where the two meet.
#[derive(
    Debug, Clone, Copy, PartialEq, PartialOrd, Default, serde::Serialize, serde::Deserialize,
)]
#[serde(transparent)]
pub struct Gap(f64);

impl Gap {
    pub const fn from_m(m: f64) -> Self {
        Self(m)
    }

    pub fn from_mm(mm: f64) -> Self {
        Self(mm * 1e-3)
    }

    pub const fn m(self) -> f64 {
        self.0
    }

    pub fn mm(self) -> f64 {
        self.0 * 1e3
    }
}

impl fmt::Display for Gap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:.3} mm", self.mm())
    }
}
