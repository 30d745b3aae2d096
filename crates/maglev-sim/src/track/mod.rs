//! The guideway: vertical profile of the rail underside under a moving vehicle.
//!
//! The simulation runs in the vehicle's frame: the bodies stay near `x = 0`
//! and the track passes under them at `speed`, so a body point at `x` sees
//! the track coordinate `s = x + speed · t`. The profile is the height (m, up
//! positive) of the rail underside at `s`; a higher rail is a larger gap. Both
//! rails of the vehicle share one profile (a guideway beam's deflection moves
//! both; cross-level is not modelled).
//!
//! A random profile is synthesized from a [`Psd`] into a [`Table`]
//! (`random.rs`); the time loop evaluates the rail under each magnet once
//! per mechanical step and interpolates it in between ([`RailSpan`],
//! `rail.rs`).

mod rail;
mod random;

pub use rail::RailSpan;
pub use random::{Psd, RandomSpec, Table};

use std::f64::consts::{PI, TAU};

/// The shape of the rail.
#[derive(Debug, Clone, PartialEq)]
pub enum Profile {
    Flat,
    /// The rail rises by `height` between `at` and `at + length` (a raised
    /// cosine, so the gap rate stays finite); `length` is
    /// [`Profile::STEP_LENGTH`] unless a scenario gives it.
    Step {
        at: f64,
        height: f64,
        length: f64,
    },
    /// `amplitude · sin(2π (s − start)/wavelength)` from `start` on.
    Sine {
        amplitude: f64,
        wavelength: f64,
        start: f64,
    },
    /// A random profile synthesized from a PSD, tabulated.
    Random(Table),
}

impl Profile {
    /// Length of a step's rise when a scenario gives none (m).
    pub const STEP_LENGTH: f64 = 0.1;
}

/// The track: its profile and the vehicle speed over it.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    pub profile: Profile,
    /// Vehicle speed (m/s).
    pub speed: f64,
}

impl Track {
    pub fn flat() -> Self {
        Self {
            profile: Profile::Flat,
            speed: 0.0,
        }
    }

    pub fn is_flat(&self) -> bool {
        matches!(self.profile, Profile::Flat)
    }

    /// Height of the rail underside (m) at track coordinate `s`.
    pub fn height(&self, s: f64) -> f64 {
        self.height_and_slope(s).0
    }

    /// Height (m) and slope `dz/ds` at `s`.
    pub fn height_and_slope(&self, s: f64) -> (f64, f64) {
        match &self.profile {
            Profile::Flat => (0.0, 0.0),
            Profile::Step { at, height, length } => {
                let u = (s - at) / length;
                if u <= 0.0 {
                    (0.0, 0.0)
                } else if u >= 1.0 {
                    (*height, 0.0)
                } else {
                    let h = height * (1.0 - (PI * u).cos()) / 2.0;
                    (h, height * PI * (PI * u).sin() / (2.0 * length))
                }
            }
            Profile::Sine {
                amplitude,
                wavelength,
                start,
            } => {
                if s <= *start {
                    (0.0, 0.0)
                } else {
                    let k = TAU / wavelength;
                    let (sin, cos) = (k * (s - start)).sin_cos();
                    (amplitude * sin, amplitude * k * cos)
                }
            }
            Profile::Random(table) => table.eval(s),
        }
    }

    /// Height and its time rate `speed · dz/ds` at the point `x` at time `t`.
    pub fn under(&self, x: f64, t: f64) -> (f64, f64) {
        let (z, slope) = self.height_and_slope(x + self.speed * t);
        (z, self.speed * slope)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_rises_smoothly() {
        let t = Track {
            profile: Profile::Step {
                at: 1.0,
                height: 0.002,
                length: 0.2,
            },
            speed: 10.0,
        };
        assert_eq!(t.height(0.99), 0.0);
        assert_eq!(t.height(1.21), 0.002);
        assert!((t.height(1.1) - 0.001).abs() < 1e-15);
        // At t = 0.01 s the point x = 0 is at s = 0.1: before the step.
        assert_eq!(t.under(0.0, 0.01), (0.0, 0.0));
    }
}
