//! The runs a multi-run recording has seen, and what else it logged: what
//! its blueprint is made from.

use std::sync::{Mutex, MutexGuard};

use maglev_sim::recorder::Layout;
use rerun::blueprint::Blueprint;

use crate::analysis::{ModeAnalysis, ModeChart};
use crate::blueprint;
use crate::paths::{RunPaths, SeriesLayout, REPORT};

/// Registry of the runs of a [`crate::MultiRunRecording`], for its blueprint.
#[derive(Default)]
pub(super) struct RunRegistry {
    pub(super) runs: Vec<(RunPaths, Layout)>,
    /// Whether a report document was logged (see
    /// [`crate::MultiRunRecording::log_report`]).
    pub(super) report: bool,
    /// The mode analyses logged (see [`crate::MultiRunRecording::log_analyses`]).
    pub(super) modes: Vec<ModeAnalysis>,
    pub(super) charts: Vec<ModeChart>,
    /// Whether a verdict matrix was logged (see
    /// [`crate::MultiRunRecording::log_matrix`]).
    pub(super) matrix: bool,
    /// Runs registered since the blueprint was last sent.
    pub(super) unsent: bool,
}

/// Up to this many runs, a multi-run recording re-sends its blueprint as
/// each run begins, so a live viewer shows runs as they come; beyond it,
/// at the end only. (The blueprint grows with the runs, so re-sending it
/// per run is quadratic: a 780-pair sweep wrote gigabytes of blueprints.)
pub(super) const LIVE_BLUEPRINT_RUNS: usize = 32;

/// The registry, also when a run panicked holding it (what it holds is
/// still consistent: every change is one assignment or one `register`).
pub(super) fn lock(registry: &Mutex<RunRegistry>) -> MutexGuard<'_, RunRegistry> {
    registry.lock().unwrap_or_else(|e| e.into_inner())
}

impl RunRegistry {
    /// Adds or replaces a run, keeping the runs in prefix order (so the
    /// tabs do not depend on which thread began first).
    fn register(&mut self, paths: &RunPaths, layout: &Layout) {
        self.runs.retain(|(p, _)| p != paths);
        self.runs.push((paths.clone(), layout.clone()));
        self.runs.sort_by(|a, b| a.0.prefix().cmp(b.0.prefix()));
    }

    /// Registers a run as it begins; returns the blueprint to send now as
    /// long as there are at most [`LIVE_BLUEPRINT_RUNS`] runs.
    pub(super) fn begin_run(
        &mut self,
        paths: &RunPaths,
        layout: &Layout,
        series: SeriesLayout,
    ) -> Option<Blueprint> {
        self.register(paths, layout);
        self.unsent = true;
        (self.runs.len() <= LIVE_BLUEPRINT_RUNS).then(|| self.blueprint(series))
    }

    /// The blueprint of everything registered; it counts as sent.
    pub(super) fn blueprint(&mut self, series: SeriesLayout) -> Blueprint {
        self.unsent = false;
        let extras = blueprint::Extras {
            report: self.report.then_some(REPORT),
            modes: &self.modes,
            charts: &self.charts,
            matrix: self.matrix,
        };
        blueprint::multi_run(self.runs.iter().map(|(p, l)| (p, l)), &extras, series)
    }
}
