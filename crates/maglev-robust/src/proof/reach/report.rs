//! How the enclosure ended and what it proved on the way.

use maglev_model::units::{Current, Time};
use serde::Serialize;

/// How the enclosure ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "end", rename_all = "snake_case")]
pub enum ReachEnd {
    /// The whole set entered target `target` with the bound `level < 1`.
    Entered { target: usize, level: f64 },
    /// Every trajectory had struck the rail (magnet 1-based) by `time`.
    StruckRail { magnet: usize },
    /// Neither: why.
    Undecided { reason: String },
}

/// The enclosure's record: where it ended and the bounds it proved on the
/// way (over every trajectory, from the fault to `time`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReachReport {
    pub end: ReachEnd,
    /// Time of the end, after the fault.
    pub time: Time,
    pub steps: usize,
    /// Each magnet's gap range over the enclosure (mm, raw gap).
    pub gap_range_mm: [[f64; 2]; 4],
    /// The largest working current on the enclosure.
    pub peak_current: Current,
    /// The best (smallest) target bound seen (∞ if never finite).
    pub best_level: f64,
    /// When a de-exciting coil carried as a state (gate-drive loss) was
    /// first dropped for its flux bound, its current possibly near zero.
    pub de_excited: Option<Time>,
    /// How many refinements of the step control the integration that
    /// ended took ([`super::ReachOptions::refinements`]); `steps` counts
    /// every integration's.
    pub refinements: usize,
}
