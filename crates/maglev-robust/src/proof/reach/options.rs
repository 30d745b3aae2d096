//! How the enclosure is integrated.

use maglev_model::units::{Current, Gap, Time};
use serde::Serialize;

/// How the enclosure is integrated.
#[derive(Debug, Clone, PartialEq, Serialize)]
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
    /// Or this share of the set's own width per step, whichever is larger
    /// (where the field has a kink inside the step).
    pub width_share: f64,
    /// `(width_rate, width_share)` of further integrations, in order, when
    /// one ends undecided before the horizon (its set grew too wide, or
    /// out of the field's domain): smaller steps for the cases whose set is
    /// amplified (the double coil break's saturated swings grow a
    /// remainder ~e¹² within 60 ms), at their cost only.
    pub refinements: Vec<(f64, f64)>,
    /// Give up when a gap's enclosure is wider than this.
    pub max_gap_width: Gap,
    /// The chopper's trip current: the field holds below it.
    pub trip_current: Option<Current>,
    /// The chopper's current limit, if it has one: the field does not
    /// model that limiter, so no transient is enclosed under it.
    pub current_limit: Option<Current>,
}

impl ReachOptions {
    /// These options with refinement `k` (0-based) of the step control.
    pub fn refined(&self, k: usize) -> Option<Self> {
        let &(width_rate, width_share) = self.refinements.get(k)?;
        Some(Self {
            width_rate,
            width_share,
            refinements: Vec::new(),
            ..self.clone()
        })
    }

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
            width_share: 1e-5,
            refinements: vec![(2e-6, 1e-6)],
            max_gap_width: Gap::from_m(1.5e-3),
            trip_current: None,
            current_limit: None,
        }
    }
}
