//! Penalty contact of the reduced models: landing skids and the rail.
//!
//! The rapier simulation has real colliders; the reduced ODEs, which are its
//! cross-check, use stiff one-sided spring-dampers instead so that a failed
//! end really lands and a runaway magnet really stops at the rail.

use crate::magnet::G;
use crate::units::Gap;

/// Smallest gap the force law sees (m). Below it the ideal `1/a²` law would
/// give forces no magnet produces (the iron saturates); it sits below the
/// rail contact at 0 mm plus the penetration the penalty contact allows.
pub const FORCE_FLOOR: f64 = 0.5e-3;

/// A gap beyond which no body can be (m): the skids stop every carrier at
/// the skid gap, so a larger gap is a runaway, and a skid gap must be below it.
pub const RUNAWAY_GAP: f64 = 0.1;

/// The valid nominal gap (m): above the force floor (below it the force law
/// is clamped, so no equilibrium exists) and below the runaway gap.
pub const NOMINAL_GAP: crate::config::Range =
    crate::config::Range::above(FORCE_FLOOR, RUNAWAY_GAP, "m");
/// The valid skid gap (m): a carrier on its skids must be inside the range
/// the simulation treats as bounded (checked above the nominal gap too).
pub const SKID_GAP: crate::config::Range =
    crate::config::Range::above(FORCE_FLOOR, RUNAWAY_GAP, "m");

/// What a reduced model is touching.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Contact {
    Free,
    /// Resting on the landing skids (gap at or beyond the skid gap).
    Skids,
    /// A magnet touches the rail (gap at or below 0).
    Rail,
}

/// One-sided spring-dampers at the skids and the rail.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactLaw {
    pub skid_gap: Gap,
    /// Stiffness of the skids (N/m) per contact point.
    pub skid_stiffness: f64,
    pub skid_damping: f64,
    /// Stiffness of the rail contact (N/m) per magnet.
    pub rail_stiffness: f64,
    pub rail_damping: f64,
}

impl ContactLaw {
    /// Skids that sink 0.1 mm under the full weight `mass · g` shared by two
    /// points, damped near critically for half the mass; a rail ten times
    /// stiffer.
    pub fn for_mass(mass: f64, skid_gap: Gap) -> Self {
        let k = mass * G / 2.0 / 1e-4;
        let d = 2.0 * (k * mass / 2.0).sqrt();
        Self {
            skid_gap,
            skid_stiffness: k,
            skid_damping: d,
            rail_stiffness: 10.0 * k,
            rail_damping: 2.0 * d,
        }
    }

    /// The gap the force law uses.
    #[inline]
    pub fn floor(&self, a: f64) -> Gap {
        Gap::from_m(a.max(FORCE_FLOOR))
    }

    /// Downward force (negative: the skids push up) at an end with gap `c`.
    pub fn skid_force(&self, c: f64, c_dot: f64) -> f64 {
        let depth = c - self.skid_gap.m();
        if depth <= 0.0 {
            return 0.0;
        }
        -(self.skid_stiffness * depth + self.skid_damping * c_dot).max(0.0)
    }

    /// Downward force (positive: the rail pushes the magnet down) at gap `a`.
    pub fn rail_force(&self, a: f64, a_dot: f64) -> f64 {
        if a >= 0.0 {
            return 0.0;
        }
        (self.rail_stiffness * -a - self.rail_damping * a_dot).max(0.0)
    }

    /// Classifies magnet gaps `a` and end gaps `ends`.
    pub fn classify(&self, a: &[f64], ends: &[f64]) -> Contact {
        if a.iter().any(|&a| a <= 0.0) {
            Contact::Rail
        } else if ends.iter().any(|&c| c >= self.skid_gap.m()) {
            Contact::Skids
        } else {
            Contact::Free
        }
    }
}
