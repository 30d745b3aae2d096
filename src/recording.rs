//! Library analyses as the data of a Rerun recording (`certify` and
//! `sweep` log them): a module's modes as maglev-robust describes them for a
//! viewer, each under its subtree, and the figures across them as bar
//! charts.

use maglev_rerun::analysis::{ModeAnalysis, ModeChart};
use maglev_robust::mode_view::{ModeFigure, ModeView};

/// Each mode's view under its subtree (`prefix`, e.g. `mode09`).
pub fn mode_analyses(views: Vec<(String, ModeView)>) -> Vec<ModeAnalysis> {
    views
        .into_iter()
        .map(|(prefix, v)| ModeAnalysis {
            prefix,
            title: v.title,
            eigenvalues: v.eigenvalues,
            eigenvalues_delta_a: v.eigenvalues_delta_a,
            document: v.document,
        })
        .collect()
}

/// The figures across the modes as bar charts.
pub fn mode_charts(figures: Vec<ModeFigure>) -> Vec<ModeChart> {
    figures
        .into_iter()
        .map(|f| ModeChart {
            name: f.name.to_owned(),
            title: f.title.to_owned(),
            modes: f.modes,
            values: f.values,
        })
        .collect()
}
