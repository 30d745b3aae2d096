//! How the enclosure is integrated.

use maglev_model::units::{Current, Gap, Time};
use serde::Serialize;

/// How the enclosure is integrated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReachOptions {
    /// First step.
    pub initial_step: Time,
    /// Largest and smallest steps.
    pub max_step: Time,
    pub min_step: Time,
    /// Give up after this long.
    pub horizon: Time,
    /// Test for entry into the target every this long.
    pub check_every: Time,
    /// Growth of the remainder's width that the step control allows per
    /// second, in scaled units (about mm and A).
    pub width_rate: f64,
    /// Give up when a gap's enclosure is wider than this.
    pub max_gap_width: Gap,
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
            initial_step: Time::from_s(2e-6),
            max_step: Time::from_s(2e-4),
            min_step: Time::from_s(1e-9),
            horizon: Time::from_s(3.0),
            check_every: Time::from_s(1e-3),
            width_rate: 2e-4,
            max_gap_width: Gap::from_m(1.5e-3),
            trip_current: None,
            current_limit: None,
        }
    }
}
