//! How the enclosure is integrated.

use maglev_model::units::Current;
use serde::Serialize;

/// How the enclosure is integrated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReachOptions {
    /// First step (s).
    pub initial_step: f64,
    /// Largest and smallest steps (s).
    pub max_step: f64,
    pub min_step: f64,
    /// Give up after this long (s).
    pub horizon: f64,
    /// Test for entry into the target every this long (s).
    pub check_every: f64,
    /// Growth of the remainder's width that the step control allows per
    /// second, in scaled units (about mm and A).
    pub width_rate: f64,
    /// Give up when a gap's enclosure is wider than this (m).
    pub max_gap_width: f64,
    /// The chopper's trip current: the field holds below it.
    pub trip_current: Option<Current>,
    /// The chopper's current limit, if it has one: the field does not
    /// model that limiter, so no transient is enclosed under it.
    pub current_limit: Option<Current>,
}

impl ReachOptions {
    /// These options for a chopper with protection `p`.
    pub fn protected_by(self, p: &maglev_model::params::Protection) -> Self {
        Self {
            trip_current: p.trip_current.is_finite().then_some(p.trip_current),
            current_limit: p.current_limit,
            ..self
        }
    }
}

impl Default for ReachOptions {
    fn default() -> Self {
        Self {
            initial_step: 2e-6,
            max_step: 2e-4,
            min_step: 1e-9,
            horizon: 3.0,
            check_every: 1e-3,
            width_rate: 2e-4,
            max_gap_width: 1.5e-3,
            trip_current: None,
            current_limit: None,
        }
    }
}
