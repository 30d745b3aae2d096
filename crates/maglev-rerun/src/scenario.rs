//! A recording of a scenario's runs: the settings the scenario file gives
//! it (its trace rate), and the memory it holds of a run until the run
//! ends, for the cost check before anything runs.

use crate::RerunConfig;
use maglev_sim::{ScenarioFile, Setup};

/// The Rerun settings of a scenario: the defaults, at its trace rate if it
/// sets one.
pub fn config_for(file: &ScenarioFile) -> RerunConfig {
    let mut cfg = RerunConfig::default();
    if let Some(dt) = file.trace_interval() {
        cfg.trace_rate_hz = Some(1.0 / dt);
    }
    cfg
}

/// Bytes a recording at `cfg` keeps of a run of `setup` until the run
/// ends, at most: every sample at its trace rate, each magnet's five
/// quantities, each spring force and each body's pose.
pub fn recorded_bytes(setup: &Setup, cfg: &RerunConfig) -> u64 {
    let layout = setup.layout();
    let magnets = setup.vehicle.magnet_count();
    let per_sample = (8 * (1 + 5 * magnets + layout.springs + 7 * layout.bodies.len())) as u64;
    let samples =
        maglev_sim::cost::RunCost::estimate(setup, cfg.sample_interval(), 0, 0).trace_samples;
    samples.saturating_mul(per_sample)
}
