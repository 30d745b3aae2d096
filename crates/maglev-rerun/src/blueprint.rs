//! The default blueprint, generated from the [`Layout`] with the Rust
//! blueprint API of the Rerun 0.36 SDK and sent with the recording (so it is
//! stored in `.rrd` files too and activated when the file is opened).
//!
//! One run:
//!
//! ```text
//! ┌ gaps [mm] ─────────────────┐┌ 3D (exaggerated vertical) ┐
//! │ bogie0 left  │ bogie0 right││                           │
//! │ bogie1 left  │ ...         │├ currents | voltages | ... ┤
//! │ (one plot per module, its  ││                           │
//! │  4 gaps + event markers)   │├ events | scenario | summ. ┤
//! └────────────────────────────┘└───────────────────────────┘
//! ```
//!
//! Several runs (a fault-mode sweep): an "overview" tab with one gap plot per
//! run, the events of all runs and the report, then one tab per run laid out
//! as above. Mode analyses (`maglev certify`, or a sweep's) add an
//! "analyses" tab (an eigenvalue plane per mode beside bar charts across the
//! modes) and a "certificates" tab.

use maglev_sim::recorder::Layout;
use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    BarChartView, Blueprint, BlueprintPanel, ContainerLike, Grid, Horizontal, SelectionPanel,
    Spatial2DView, Spatial3DView, Tabs, TextDocumentView, TextLogView, TimePanel, TimeSeriesView,
    Vertical,
};
use rerun::RecordingStream;

use crate::analysis::{ModeAnalysis, ModeChart};
use crate::error::RerunError;
use crate::matrix::{INDEX, MATRIX};
use crate::paths::{Quantity, RunPaths, SeriesLayout, Source, SIM_TIME};

/// The scalar entities of `quantity` (of one module, or of all).
fn entities(
    paths: &RunPaths,
    layout: &Layout,
    series: SeriesLayout,
    module: Option<usize>,
    quantities: &[Quantity],
) -> Vec<String> {
    paths
        .series(layout, series)
        .into_iter()
        .filter(|s| {
            s.sources.iter().any(|src| match *src {
                Source::Magnet {
                    module: i,
                    quantity,
                    ..
                } => module.is_none_or(|m| m == i) && quantities.contains(&quantity),
                Source::Spring(_) => false,
            })
        })
        .map(|s| include(&s.path))
        .collect()
}

fn include(path: &str) -> String {
    format!("+ {path}")
}

fn title(paths: &RunPaths, text: &str) -> String {
    if paths.prefix().is_empty() {
        text.to_owned()
    } else {
        format!("{}: {text}", paths.prefix())
    }
}

/// The gap plot of one module: its magnets' gaps and its event markers.
fn gap_plot(
    paths: &RunPaths,
    layout: &Layout,
    series: SeriesLayout,
    module: usize,
) -> TimeSeriesView {
    let m = &layout.modules[module];
    let mut contents = entities(paths, layout, series, Some(module), &[Quantity::Gap]);
    contents.push(include(&paths.gap_markers(m)));
    TimeSeriesView::new(title(
        paths,
        &format!("bogie{} {} gaps [mm]", m.bogie, m.side.as_str()),
    ))
    .with_origin(paths.module(m))
    .with_contents(contents)
}

fn quantity_plot(
    paths: &RunPaths,
    layout: &Layout,
    series: SeriesLayout,
    quantities: &[Quantity],
    name: &str,
) -> TimeSeriesView {
    let contents = entities(paths, layout, series, None, quantities);
    TimeSeriesView::new(title(paths, name))
        .with_origin(paths.join("vehicle"))
        .with_contents(contents)
}

/// All gaps of a run in one plot (the sweep overview).
fn all_gaps_plot(paths: &RunPaths, layout: &Layout, series: SeriesLayout) -> TimeSeriesView {
    let mut contents = entities(paths, layout, series, None, &[Quantity::Gap]);
    contents.extend(
        layout
            .modules
            .iter()
            .map(|m| include(&paths.gap_markers(m))),
    );
    let name = if paths.prefix().is_empty() {
        layout.name.clone()
    } else {
        format!("{} ({})", paths.prefix(), layout.name)
    };
    TimeSeriesView::new(format!("{name} gaps [mm]"))
        .with_origin(paths.join("vehicle"))
        .with_contents(contents)
}

/// The layout of one run as a container.
pub fn run_container(paths: &RunPaths, layout: &Layout, series: SeriesLayout) -> ContainerLike {
    let gap_plots: Vec<ContainerLike> = (0..layout.modules.len())
        .map(|i| gap_plot(paths, layout, series, i).into())
        .collect();
    let columns = if layout.modules.len() > 1 { 2 } else { 1 };
    let gaps: ContainerLike = Grid::new(gap_plots)
        .with_name(title(paths, "gaps"))
        .with_grid_columns(columns)
        .into();

    let mut signal_tabs: Vec<ContainerLike> = vec![
        quantity_plot(paths, layout, series, &[Quantity::Current], "currents [A]").into(),
        quantity_plot(
            paths,
            layout,
            series,
            &[Quantity::Voltage, Quantity::Command],
            "voltages and commands [V]",
        )
        .into(),
        quantity_plot(
            paths,
            layout,
            series,
            &[Quantity::Force],
            "magnet forces [N]",
        )
        .into(),
    ];
    if layout.springs > 0 {
        signal_tabs.push(
            TimeSeriesView::new(title(paths, "air springs [N]"))
                .with_origin(paths.join("vehicle/springs"))
                .into(),
        );
    }

    let text_tabs: Vec<ContainerLike> = vec![
        TextLogView::new(title(paths, "events"))
            .with_origin(paths.events())
            .into(),
        TextDocumentView::new(title(paths, "scenario"))
            .with_origin(paths.scenario())
            .into(),
        TextDocumentView::new(title(paths, "summary"))
            .with_origin(paths.summary())
            .into(),
    ];

    let mut right: Vec<ContainerLike> = Vec::new();
    let mut shares: Vec<f32> = Vec::new();
    if !layout.bodies.is_empty() {
        right.push(
            Spatial3DView::new(title(paths, "3D (vertical exaggerated)"))
                .with_origin(paths.world())
                .into(),
        );
        shares.push(3.0);
    }
    right.push(Tabs::new(signal_tabs).into());
    shares.push(2.0);
    right.push(Tabs::new(text_tabs).into());
    shares.push(2.0);

    Horizontal::new([gaps, Vertical::new(right).with_row_shares(shares).into()])
        .with_name(title(paths, "run"))
        .with_column_shares([3.0f32, 2.0])
        .into()
}

/// The panels start collapsed so the plots get the window; the time panel
/// keeps its one-line scrubber on `sim_time`.
fn time_panel() -> TimePanel {
    TimePanel::new()
        .with_timeline(SIM_TIME)
        .with_state(PanelState::Collapsed)
}

/// The blueprint of a lone run.
pub fn single_run(paths: &RunPaths, layout: &Layout, series: SeriesLayout) -> Blueprint {
    Blueprint::new(run_container(paths, layout, series))
        .with_auto_views(false)
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_time_panel(time_panel())
}

/// What a multi-run recording shows besides its runs.
#[derive(Debug, Clone, Copy, Default)]
pub struct Extras<'a> {
    /// The entity of a report document about all runs.
    pub report: Option<&'a str>,
    /// The analyses of the fault modes (see [`crate::analysis`]).
    pub modes: &'a [ModeAnalysis],
    /// Figures across the modes, as bar charts.
    pub charts: &'a [ModeChart],
    /// Whether a verdict matrix of pairs was logged ([`crate::matrix`]).
    pub matrix: bool,
}

/// The blueprint of several runs logged into one recording: an overview
/// tab (every run's gaps in a grid, the events of all runs and the report),
/// an analyses tab when there are mode analyses, then a tab per run.
pub fn multi_run<'a>(
    runs: impl IntoIterator<Item = (&'a RunPaths, &'a Layout)> + Clone,
    extras: &Extras,
    series: SeriesLayout,
) -> Blueprint {
    let overview_plots: Vec<ContainerLike> = runs
        .clone()
        .into_iter()
        .map(|(p, l)| all_gaps_plot(p, l, series).into())
        .collect();
    let report = || -> ContainerLike {
        TextDocumentView::new("report")
            .with_origin(extras.report.unwrap_or_default())
            .into()
    };
    let mut tabs: Vec<ContainerLike> = Vec::new();
    if extras.matrix {
        // Hundreds of runs: the matrix and its index stand for the grid.
        let mut side: Vec<ContainerLike> = vec![TextDocumentView::new("pairs: index")
            .with_origin(INDEX)
            .into()];
        if extras.report.is_some() {
            side.push(report());
        }
        tabs.push(
            Horizontal::new([
                Spatial2DView::new("pairs: verdicts")
                    .with_origin(MATRIX)
                    .into(),
                Vertical::new(side).into(),
            ])
            .with_name("overview")
            .with_column_shares([3.0f32, 2.0])
            .into(),
        );
    } else if !overview_plots.is_empty() {
        let columns = (overview_plots.len() as f64).sqrt().ceil().max(1.0) as u32;
        let events = TextLogView::new("events of all runs").with_contents(
            runs.clone()
                .into_iter()
                .map(|(p, _)| include(&p.events()))
                .collect::<Vec<_>>(),
        );
        let side: ContainerLike = match extras.report {
            Some(_) => Vertical::new([report(), events.into()])
                .with_row_shares([3.0f32, 2.0])
                .into(),
            None => events.into(),
        };
        tabs.push(
            Horizontal::new([
                Grid::new(overview_plots).with_grid_columns(columns).into(),
                side,
            ])
            .with_name("overview")
            .with_column_shares([4.0f32, 1.0])
            .into(),
        );
    } else if extras.report.is_some() && extras.modes.is_empty() {
        tabs.push(report());
    }
    if !extras.modes.is_empty() {
        // Without runs the report goes with the analyses.
        let report = (tabs.is_empty() && extras.report.is_some()).then(report);
        tabs.extend(analyses_tabs(extras.modes, extras.charts, report));
    }
    tabs.extend(runs.into_iter().map(|(p, l)| run_container(p, l, series)));
    Blueprint::new(Tabs::new(tabs))
        .with_auto_views(false)
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_time_panel(time_panel())
}

/// The eigenvalue planes of every mode beside the charts across modes, and
/// the certificate documents.
fn analyses_tabs(
    modes: &[ModeAnalysis],
    charts: &[ModeChart],
    report: Option<ContainerLike>,
) -> [ContainerLike; 2] {
    let planes: Vec<ContainerLike> = modes
        .iter()
        .map(|m| {
            Spatial2DView::new(format!("{}: eigenvalues (symlog)", m.title))
                .with_origin(m.path(""))
                .into()
        })
        .collect();
    let columns = (planes.len() as f64).sqrt().ceil().max(1.0) as u32;
    let mut side: Vec<ContainerLike> = charts
        .iter()
        .map(|c| {
            BarChartView::new(c.title.clone())
                .with_origin(c.path())
                .into()
        })
        .collect();
    side.extend(report);
    let documents: Vec<ContainerLike> = modes
        .iter()
        .map(|m| {
            TextDocumentView::new(format!("{}: certificate", m.title))
                .with_origin(m.path("certificate"))
                .into()
        })
        .collect();
    [
        Horizontal::new([
            Grid::new(planes).with_grid_columns(columns).into(),
            Vertical::new(side).into(),
        ])
        .with_name("analyses")
        .with_column_shares([3.0f32, 2.0])
        .into(),
        Grid::new(documents)
            .with_name("certificates")
            .with_grid_columns(columns)
            .into(),
    ]
}

/// Sends `bp` to the viewer as the active and the default blueprint.
pub(crate) fn send(rec: &RecordingStream, bp: Blueprint) -> Result<(), RerunError> {
    bp.send(
        rec,
        rerun::blueprint::BlueprintActivation {
            make_active: true,
            make_default: true,
        },
    )?;
    Ok(())
}
