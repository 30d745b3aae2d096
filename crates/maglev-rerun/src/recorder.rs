//! [`RerunRecorder`]: the [`Recorder`] that logs a run to Rerun, and
//! [`MultiRunRecording`], which logs several runs into one recording.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use maglev_sim::recorder::{
    BodyKind, Event, EventKind, EventLevel, Layout, MagnetHealth, Recorder, RecorderError, Sample,
};
use rerun::components::{Color, FillMode, MarkerShape, MediaType, TextLogLevel};
use rerun::external::arrow::array::{Float64Array, ListArray};
use rerun::external::arrow::buffer::OffsetBuffer;
use rerun::external::arrow::datatypes::{DataType, Field};
use rerun::log::{Chunk, ChunkComponents, ChunkId, RowId};
use rerun::sink::LogSink;
use rerun::{
    Boxes3D, EntityPath, RecordingStream, RecordingStreamBuilder, Scalars, SeriesLines,
    SeriesPoints, TextDocument, TextLog, TimeColumn, ViewCoordinates,
};

use crate::analysis::{self, ModeAnalysis, ModeChart};
use crate::paths::{entity, Quantity, RunPaths, SeriesLayout, Source, SIM_TIME};
use crate::pose::{exaggerate, UpAxis};
use crate::sink::{open_sink, ConnectTimeouts, OpenOptions, RrdFileState, Sink};
use crate::{blueprint, RerunError};

/// Colour of a healthy magnet in the 3D view.
pub const HEALTHY_COLOR: [u8; 3] = [40, 190, 70];
/// Colour of a failed magnet (fault on the magnet, its chopper or sensor).
pub const FAILED_COLOR: [u8; 3] = [225, 35, 35];
/// Colour of a saturated magnet (chopper at its voltage limit).
pub const SATURATED_COLOR: [u8; 3] = [255, 150, 0];

/// Plot colours of magnets 1..4 of a module (repeating for more).
const MAGNET_COLORS: [[u8; 3]; 4] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [148, 103, 189],
];

/// Options of the recorder.
#[derive(Debug, Clone, PartialEq)]
pub struct RerunConfig {
    /// Rerun application id (viewers group recordings by it).
    pub application_id: String,
    /// Recording name; `None` uses the scenario name of the first run.
    pub recording_name: Option<String>,
    /// Trace rate (Hz) the recorder decimates to; `None` keeps every sample.
    /// Default 1 kHz.
    pub trace_rate_hz: Option<f64>,
    /// Samples buffered per series before they are sent as one column
    /// (`send_columns`, one chunk per entity) and the sinks are flushed.
    /// Default 2000, i.e. 2 s of simulated time at 1 kHz: every chunk costs
    /// some 50 µs in the SDK whatever its size, so big batches pay; the
    /// latency bound below keeps a slow run live.
    pub batch_samples: usize,
    /// A batch is also sent once this much wall-clock time passed since the
    /// last one, so a slow run still shows up live and an interrupted run
    /// loses at most this much. Default 500 ms.
    pub max_batch_latency: Duration,
    /// Vertical exaggeration of the 3D view (see [`crate::pose`]). Default 20.
    pub vertical_scale: f64,
    /// Which axis is up in the simulator's poses. Default Z.
    pub up_axis: UpAxis,
    /// How the magnet scalars map to entities. Default
    /// [`SeriesLayout::PerMagnet`], the documented path scheme;
    /// [`SeriesLayout::PerModule`] logs about three times faster.
    pub series_layout: SeriesLayout,
    /// Log the 3D boxes and their poses. Default true.
    pub log_3d: bool,
    /// Send the default blueprint. Default true.
    pub blueprint: bool,
    /// Bounds for opening network sinks.
    pub connect_timeouts: ConnectTimeouts,
    /// Write the RRD footer (a manifest of every chunk, which `rerun rrd
    /// verify` and random access into large files need) when an `.rrd`
    /// sink is closed. Default true, as in the SDK; the footer is written
    /// by [`RerunRecorder::close`] / [`MultiRunRecording::close`] (or when
    /// the last handle of the stream is dropped), also after an
    /// interruption. Off, the file is still a valid, readable recording.
    pub rrd_footer: bool,
    /// How long `finish` waits for the sinks to take everything.
    pub finish_timeout: Duration,
}

impl Default for RerunConfig {
    fn default() -> Self {
        Self {
            application_id: "maglev".to_owned(),
            recording_name: None,
            trace_rate_hz: Some(1000.0),
            batch_samples: 2000,
            max_batch_latency: Duration::from_millis(500),
            vertical_scale: 20.0,
            up_axis: UpAxis::Z,
            series_layout: SeriesLayout::PerMagnet,
            log_3d: true,
            blueprint: true,
            connect_timeouts: ConnectTimeouts::default(),
            rrd_footer: true,
            finish_timeout: Duration::from_secs(30),
        }
    }
}

impl RerunConfig {
    fn validate(&self) -> Result<(), RerunError> {
        if let Some(r) = self.trace_rate_hz {
            if !(r.is_finite() && r > 0.0) {
                return Err(RerunError::Config(format!(
                    "trace rate must be positive and finite, got {r}"
                )));
            }
        }
        if self.batch_samples == 0 {
            return Err(RerunError::Config(
                "batch_samples must be at least 1".into(),
            ));
        }
        if !(self.vertical_scale.is_finite() && self.vertical_scale > 0.0) {
            return Err(RerunError::Config(format!(
                "vertical scale must be positive, got {}",
                self.vertical_scale
            )));
        }
        Ok(())
    }

    /// The sample interval implied by the trace rate.
    pub fn sample_interval(&self) -> Option<f64> {
        self.trace_rate_hz.map(|r| 1.0 / r)
    }
}

/// A recording stream and the `.rrd` files among its sinks, whose write
/// errors and footers `close` reports (see [`RerunRecorder::close`]).
#[derive(Clone)]
pub struct OpenedStream {
    pub rec: RecordingStream,
    files: Vec<Arc<RrdFileState>>,
    /// Whether `close` finishes the sinks (not for one run of several).
    owner: bool,
}

impl From<RecordingStream> for OpenedStream {
    /// A stream on sinks opened elsewhere (e.g. a memory sink): nothing to
    /// check at `close`.
    fn from(rec: RecordingStream) -> Self {
        Self {
            rec,
            files: Vec::new(),
            owner: true,
        }
    }
}

impl OpenedStream {
    /// Waits until the sinks took everything, finishes the `.rrd` files
    /// (their footers are written and they are synced to disk; network
    /// sinks stay open) and returns the first write error of any of them.
    fn close(&self, timeout: Duration) -> Result<(), RerunError> {
        let flushed = self.rec.flush_with_timeout(timeout);
        if !self.owner {
            return Ok(flushed?);
        }
        self.rec.finalize_deferred_sinks();
        // A file's own error says more than the flush that saw it.
        for file in &self.files {
            file.result()?;
        }
        flushed?;
        Ok(())
    }
}

/// Open a recording stream on several sinks. Every failure is returned.
fn open_stream_strict(sinks: &[Sink], cfg: &RerunConfig) -> Result<OpenedStream, RerunError> {
    let (rec, failures) = open_stream(sinks, cfg, false)?;
    debug_assert!(failures.is_empty());
    Ok(rec)
}

/// Open a recording stream on `sinks`; with `lenient`, viewer failures (see
/// [`RerunError::is_viewer_failure`]) are collected, as long as another sink
/// (e.g. the `.rrd` file) opened, instead of failing. The `open` and
/// `open_lenient` constructors of [`RerunRecorder`] and
/// [`MultiRunRecording`] are this plus their `from_stream`.
pub fn open_stream(
    sinks: &[Sink],
    cfg: &RerunConfig,
    lenient: bool,
) -> Result<(OpenedStream, Vec<RerunError>), RerunError> {
    cfg.validate()?;
    let app_id = rerun::ApplicationId::try_from(cfg.application_id.clone())
        .map_err(|e| RerunError::Config(format!("application id: {e}")))?;
    if sinks.is_empty() {
        return Err(RerunError::NoSink);
    }
    let mut opened: Vec<Box<dyn LogSink>> = Vec::new();
    let mut files = Vec::new();
    let mut failures = Vec::new();
    for sink in sinks {
        let options = OpenOptions {
            timeouts: cfg.connect_timeouts,
            rrd_footer: cfg.rrd_footer,
        };
        match open_sink(sink, options) {
            Ok((s, file)) => {
                opened.push(s);
                files.extend(file);
            }
            Err(e) if lenient && e.is_viewer_failure() => failures.push(e),
            Err(e) => return Err(e),
        }
    }
    if opened.is_empty() {
        return Err(failures.into_iter().next().unwrap_or(RerunError::NoSink));
    }
    // Sinks were asked for explicitly: ignore a `RERUN=off` environment.
    let mut builder = RecordingStreamBuilder::new(app_id).enabled(true);
    if let Some(name) = &cfg.recording_name {
        builder = builder.recording_name(name.clone());
    }
    let rec = builder.set_sinks(opened)?;
    Ok((
        OpenedStream {
            rec,
            files,
            owner: true,
        },
        failures,
    ))
}

/// Registry of the runs of a [`MultiRunRecording`], for its blueprint.
#[derive(Default)]
struct RunRegistry {
    runs: Vec<(RunPaths, Layout)>,
    /// Whether a report document was logged (see [`MultiRunRecording::log_report`]).
    report: bool,
    /// The mode analyses logged (see [`MultiRunRecording::log_analyses`]).
    modes: Vec<ModeAnalysis>,
    charts: Vec<ModeChart>,
    /// Whether a verdict matrix was logged (see [`MultiRunRecording::log_matrix`]).
    matrix: bool,
    /// Runs registered since the blueprint was last sent.
    unsent: bool,
}

/// Up to this many runs, a multi-run recording re-sends its blueprint as
/// each run begins, so a live viewer shows runs as they come; beyond it,
/// at the end only. (The blueprint grows with the runs, so re-sending it
/// per run is quadratic: a 780-pair sweep wrote gigabytes of blueprints.)
pub const LIVE_BLUEPRINT_RUNS: usize = 32;

impl RunRegistry {
    /// Adds or replaces a run, keeping the runs in prefix order (so the
    /// tabs do not depend on which thread began first).
    fn register(&mut self, paths: &RunPaths, layout: &Layout) {
        self.runs.retain(|(p, _)| p != paths);
        self.runs.push((paths.clone(), layout.clone()));
        self.runs.sort_by(|a, b| a.0.prefix().cmp(b.0.prefix()));
    }

    fn blueprint(&mut self, series: SeriesLayout) -> rerun::blueprint::Blueprint {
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

/// The entity of a multi-run recording's report document.
pub const REPORT: &str = "report";

fn send_blueprint(
    rec: &RecordingStream,
    bp: rerun::blueprint::Blueprint,
) -> Result<(), RerunError> {
    bp.send(
        rec,
        rerun::blueprint::BlueprintActivation {
            make_active: true,
            make_default: true,
        },
    )?;
    Ok(())
}

/// Logs several runs into one recording, each under its own entity prefix
/// (e.g. `modes/mode09`), sharing one [`RecordingStream`]; the blueprint
/// shows all runs side by side and is re-sent as runs begin.
pub struct MultiRunRecording {
    rec: RecordingStream,
    stream: OpenedStream,
    cfg: RerunConfig,
    registry: Arc<Mutex<RunRegistry>>,
}

impl MultiRunRecording {
    /// Open all sinks; any failure is an error.
    pub fn open(sinks: &[Sink], cfg: RerunConfig) -> Result<Self, RerunError> {
        let rec = open_stream_strict(sinks, &cfg)?;
        Ok(Self::from_stream(rec, cfg))
    }

    /// Open the sinks; viewer failures are returned beside the recording as
    /// long as at least one sink (e.g. the `.rrd` file) opened.
    pub fn open_lenient(
        sinks: &[Sink],
        cfg: RerunConfig,
    ) -> Result<(Self, Vec<RerunError>), RerunError> {
        let (rec, failures) = open_stream(sinks, &cfg, true)?;
        Ok((Self::from_stream(rec, cfg), failures))
    }

    /// Use an existing stream (a [`RecordingStream`] or what
    /// [`open_stream`] opened).
    pub fn from_stream(stream: impl Into<OpenedStream>, cfg: RerunConfig) -> Self {
        let stream = stream.into();
        Self {
            rec: stream.rec.clone(),
            stream,
            cfg,
            registry: Arc::default(),
        }
    }

    /// A recorder for one run, logging under `prefix`.
    pub fn run(&self, prefix: &str) -> RerunRecorder {
        RerunRecorder {
            rec: self.rec.clone(),
            stream: OpenedStream {
                rec: self.rec.clone(),
                files: Vec::new(),
                owner: false,
            },
            cfg: self.cfg.clone(),
            paths: RunPaths::new(prefix),
            registry: Some(self.registry.clone()),
            run: None,
            finished: false,
        }
    }

    /// The shared stream.
    pub fn stream(&self) -> &RecordingStream {
        &self.rec
    }

    /// Logs a markdown document about all runs (e.g. the sweep's table of
    /// verdicts) at [`REPORT`] and shows it on the overview tab.
    pub fn log_report(&self, markdown: &str) -> Result<(), RerunError> {
        self.rec.log_static(
            entity(REPORT),
            &TextDocument::new(markdown).with_media_type(MediaType::markdown()),
        )?;
        self.update(|reg| reg.report = true)
    }

    /// Logs the linear and conic analyses of fault modes, each under its
    /// mode's prefix, and charts across the modes; shown on an "analyses"
    /// and a "certificates" tab (see [`crate::analysis`]).
    pub fn log_analyses(
        &self,
        modes: &[ModeAnalysis],
        charts: &[ModeChart],
    ) -> Result<(), RerunError> {
        analysis::log(&self.rec, modes, charts)?;
        self.update(|reg| {
            reg.modes = modes.to_vec();
            reg.charts = charts.to_vec();
        })
    }

    /// Logs the verdicts of a double-failure sweep as one image and an
    /// index of links to each case (see [`crate::matrix`]); the overview
    /// tab then shows them instead of a plot per run.
    pub fn log_matrix(&self, matrix: &crate::matrix::VerdictMatrix) -> Result<(), RerunError> {
        crate::matrix::log(&self.rec, matrix)?;
        self.update(|reg| reg.matrix = true)
    }

    /// Changes the registry and re-sends the blueprint.
    fn update(&self, change: impl FnOnce(&mut RunRegistry)) -> Result<(), RerunError> {
        let mut reg = self.registry.lock().unwrap_or_else(|e| e.into_inner());
        change(&mut reg);
        if self.cfg.blueprint {
            send_blueprint(&self.rec, reg.blueprint(self.cfg.series_layout))?;
        }
        Ok(())
    }

    /// Sends the blueprint if runs were registered since it was last sent.
    fn send_pending_blueprint(&self) -> Result<(), RerunError> {
        let pending = self
            .registry
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .unsent;
        if pending {
            self.update(|_| {})?;
        }
        Ok(())
    }

    /// Wait until the sinks took everything logged so far.
    pub fn flush(&self) -> Result<(), RerunError> {
        self.rec.flush_with_timeout(self.cfg.finish_timeout)?;
        Ok(())
    }

    /// Ends the recording: flushes, finishes every `.rrd` file (footer,
    /// sync) and returns the first error writing any of them, naming the
    /// file and the reason. Without `close` the files are finished when
    /// the last handle is dropped, and an error there goes unreported.
    pub fn close(self) -> Result<(), RerunError> {
        self.send_pending_blueprint()?;
        self.stream.close(self.cfg.finish_timeout)
    }
}

/// A [`Recorder`] that logs a run to Rerun sinks.
///
/// Samples are decimated to [`RerunConfig::trace_rate_hz`] (also when the
/// time loop calls more often than [`Recorder::sample_interval`] asks),
/// buffered, and sent column-wise every [`RerunConfig::batch_samples`]
/// samples and at `finish`; events are sent at once. Dropping the recorder
/// without `finish` sends what is buffered, so an interrupted run still
/// leaves a readable `.rrd`.
pub struct RerunRecorder {
    rec: RecordingStream,
    /// The `.rrd` files to check at `close` (none for a run of a
    /// [`MultiRunRecording`], which closes them itself).
    stream: OpenedStream,
    cfg: RerunConfig,
    paths: RunPaths,
    registry: Option<Arc<Mutex<RunRegistry>>>,
    run: Option<Run>,
    finished: bool,
}

impl RerunRecorder {
    /// Open all sinks (e.g. `--rrd` and `--spawn` together); any failure is
    /// an error.
    pub fn open(sinks: &[Sink], cfg: RerunConfig) -> Result<Self, RerunError> {
        let rec = open_stream_strict(sinks, &cfg)?;
        Ok(Self::from_stream(rec, cfg))
    }

    /// Open the sinks; viewer failures (see
    /// [`RerunError::is_viewer_failure`]) are returned beside the recorder
    /// as long as at least one sink opened, so a caller with an `.rrd` file
    /// can warn and go on.
    pub fn open_lenient(
        sinks: &[Sink],
        cfg: RerunConfig,
    ) -> Result<(Self, Vec<RerunError>), RerunError> {
        let (rec, failures) = open_stream(sinks, &cfg, true)?;
        Ok((Self::from_stream(rec, cfg), failures))
    }

    /// Log to an existing stream (a [`RecordingStream`], e.g. on a memory
    /// sink, or what [`open_stream`] opened).
    pub fn from_stream(stream: impl Into<OpenedStream>, cfg: RerunConfig) -> Self {
        let stream = stream.into();
        Self {
            rec: stream.rec.clone(),
            stream,
            cfg,
            paths: RunPaths::new(""),
            registry: None,
            run: None,
            finished: false,
        }
    }

    /// Log the run under `prefix` (e.g. `modes/mode09`) instead of the root.
    pub fn with_prefix(mut self, prefix: &str) -> Self {
        self.paths = RunPaths::new(prefix);
        self
    }

    /// The path scheme of this run.
    pub fn paths(&self) -> &RunPaths {
        &self.paths
    }

    /// The stream this recorder logs to.
    pub fn stream(&self) -> &RecordingStream {
        &self.rec
    }

    /// The configuration.
    pub fn config(&self) -> &RerunConfig {
        &self.cfg
    }

    /// Number of samples kept (after decimation) so far in this run.
    pub fn samples_kept(&self) -> u64 {
        self.run.as_ref().map_or(0, |r| r.kept)
    }

    fn begin_impl(&mut self, layout: &Layout) -> Result<(), RerunError> {
        self.cfg.validate()?;
        if let Some(mut old) = self.run.take() {
            old.send_batch(&self.rec)?;
        }
        self.finished = false;
        let run = Run::new(&self.paths, layout, &self.cfg);
        run.log_statics(&self.rec, &self.paths, layout, &self.cfg)?;

        if self.cfg.recording_name.is_none() && self.registry.is_none() {
            self.rec.send_recording_name(layout.name.clone())?;
        }
        if self.cfg.blueprint {
            let bp = match &self.registry {
                Some(reg) => {
                    let mut reg = reg.lock().unwrap_or_else(|e| e.into_inner());
                    reg.register(&self.paths, layout);
                    reg.unsent = true;
                    (reg.runs.len() <= LIVE_BLUEPRINT_RUNS)
                        .then(|| reg.blueprint(self.cfg.series_layout))
                }
                None => Some(blueprint::single_run(
                    &self.paths,
                    layout,
                    self.cfg.series_layout,
                )),
            };
            if let Some(bp) = bp {
                send_blueprint(&self.rec, bp)?;
            }
        }
        self.run = Some(run);
        Ok(())
    }

    /// Ends the recording: sends what is buffered (an interrupted run),
    /// flushes, finishes every `.rrd` file (footer, sync) and returns the
    /// first error writing any of them, naming the file and the reason.
    /// Without `close` the files are finished when the last handle of the
    /// stream is dropped, and an error there goes unreported.
    pub fn close(mut self) -> Result<(), RerunError> {
        if let Some(run) = self.run.as_mut() {
            if !self.finished {
                run.send_batch(&self.rec)?;
                self.finished = true;
            }
        }
        self.stream.close(self.cfg.finish_timeout)
    }

    fn finish_impl(&mut self, summary: &str) -> Result<(), RerunError> {
        let run = self
            .run
            .as_mut()
            .ok_or(RerunError::Protocol("finish before begin"))?;
        run.send_batch(&self.rec)?;
        let doc = summary_markdown(&run.name, summary);
        self.rec.log_static(
            entity(&self.paths.summary()),
            &TextDocument::new(doc).with_media_type(MediaType::markdown()),
        )?;
        self.finished = true;
        self.rec.flush_with_timeout(self.cfg.finish_timeout)?;
        Ok(())
    }
}

impl Recorder for RerunRecorder {
    fn begin(&mut self, layout: &Layout) -> Result<(), RecorderError> {
        self.begin_impl(layout).map_err(Into::into)
    }

    fn sample_interval(&self) -> Option<f64> {
        self.cfg.sample_interval()
    }

    fn sample(&mut self, sample: &Sample<'_>) -> Result<(), RecorderError> {
        let run = self
            .run
            .as_mut()
            .ok_or(RerunError::Protocol("sample before begin"))?;
        run.sample(&self.rec, sample, &self.cfg).map_err(Into::into)
    }

    fn event(&mut self, event: &Event) -> Result<(), RecorderError> {
        let run = self
            .run
            .as_mut()
            .ok_or(RerunError::Protocol("event before begin"))?;
        run.event(&self.rec, event).map_err(Into::into)
    }

    fn finish(&mut self, summary: &str) -> Result<(), RecorderError> {
        self.finish_impl(summary).map_err(Into::into)
    }
}

impl Drop for RerunRecorder {
    fn drop(&mut self) {
        if let Some(run) = self.run.as_mut() {
            if !self.finished {
                // Interrupted: keep what was buffered. Errors have nowhere to go.
                run.send_batch(&self.rec).ok();
                self.rec.flush_async().ok();
            }
        }
    }
}

fn summary_markdown(name: &str, summary: &str) -> String {
    if summary.trim_start().starts_with('#') {
        summary.to_owned()
    } else {
        format!(
            "# Summary: {name}\n\n```text\n{}\n```\n",
            summary.trim_end()
        )
    }
}

fn scenario_markdown(name: &str, text: &str) -> String {
    format!("# Scenario: {name}\n\n```toml\n{}\n```\n", text.trim_end())
}

fn level_str(level: EventLevel) -> &'static str {
    match level {
        EventLevel::Info => TextLogLevel::INFO,
        EventLevel::Warn => TextLogLevel::WARN,
        EventLevel::Error => TextLogLevel::ERROR,
    }
}

fn level_color(level: EventLevel) -> [u8; 3] {
    match level {
        EventLevel::Info => [70, 150, 255],
        EventLevel::Warn => SATURATED_COLOR,
        EventLevel::Error => FAILED_COLOR,
    }
}

fn kind_str(kind: EventKind) -> &'static str {
    match kind {
        EventKind::Fault => "fault",
        EventKind::Trip => "over-current trip",
        EventKind::SkidContact => "skid contact",
        EventKind::RailContact => "rail contact",
        EventKind::ContactLost => "contact lost",
        EventKind::Diverged => "diverged",
        EventKind::Interrupted => "interrupted",
        EventKind::Note => "note",
    }
}

fn health_color(h: MagnetHealth) -> [u8; 3] {
    match h {
        MagnetHealth::Healthy => HEALTHY_COLOR,
        MagnetHealth::Failed => FAILED_COLOR,
        MagnetHealth::Saturated => SATURATED_COLOR,
    }
}

fn body_label(layout: &Layout, kind: BodyKind) -> String {
    let module = |i: usize| {
        layout.modules.get(i).map_or(format!("module {i}"), |m| {
            format!("bogie{} {}", m.bogie, m.side.as_str())
        })
    };
    match kind {
        BodyKind::Beam(i) => format!("{} beam", module(i)),
        BodyKind::Magnet(i, k) => format!("{} magnet {}", module(i), k + 1),
        BodyKind::CarBody => "car body".to_owned(),
        BodyKind::Track => "track".to_owned(),
    }
}

fn lighter(c: [u8; 3]) -> [u8; 3] {
    c.map(|v| (v as u16 + (255 - v as u16) / 2) as u8)
}

fn time_column(times: &[f64]) -> TimeColumn {
    TimeColumn::new_duration_secs(SIM_TIME, times.iter().copied())
}

/// One Boxes3D entity of the 3D view, drawing several bodies as instances.
struct BodyGroup {
    path: EntityPath,
    /// Body indices (into `Layout::bodies` and `Sample::bodies`).
    members: Vec<usize>,
    kinds: Vec<BodyKind>,
    /// Global magnet index of each member that is a magnet.
    magnets: Vec<Option<usize>>,
    /// Whether the colours follow the magnets' health (else static).
    health_colored: bool,
    /// First rotation of each member: the reference of the tilt exaggeration.
    q0: Vec<Option<[f64; 4]>>,
    /// The last row sent, to skip unchanged rows (the track).
    last: Vec<([f32; 3], [f32; 4])>,
    last_colors: Vec<u32>,
    scratch: Vec<([f32; 3], [f32; 4])>,
    scratch_colors: Vec<u32>,
    times: Vec<f64>,
    centers: Vec<[f32; 3]>,
    rotations: Vec<[f32; 4]>,
    color_times: Vec<f64>,
    colors: Vec<u32>,
}

fn rgba(c: [u8; 3]) -> u32 {
    u32::from_be_bytes([c[0], c[1], c[2], 255])
}

/// Colour of a beam, the car body and the track.
const BEAM_COLOR: [u8; 3] = [110, 110, 120];
const CAR_BODY_COLOR: [u8; 3] = [90, 120, 200];
const TRACK_COLOR: [u8; 3] = [150, 150, 160];

/// Where one scalar of a row comes from.
#[derive(Debug, Clone, Copy)]
enum ValueSource {
    /// Global magnet index and quantity.
    Magnet(usize, Quantity),
    Spring(usize),
}

/// An event marker whose gap value is not known yet (no sample so far).
struct PendingMarker {
    module: usize,
    magnet: Option<usize>,
    time: f64,
    color: [u8; 3],
}

/// The state of one run between `begin` and `finish`.
struct Run {
    name: String,
    /// Global index of the first magnet of each module.
    module_offsets: Vec<usize>,
    module_sizes: Vec<usize>,
    /// "bogie0 left", for event texts.
    module_labels: Vec<String>,
    magnets: usize,
    springs: usize,
    /// Scalar entities and, per entity, the sources of its series.
    series_paths: Vec<EntityPath>,
    series_sources: Vec<Vec<ValueSource>>,
    times: Vec<f64>,
    values: Vec<Vec<f64>>,
    groups: Vec<BodyGroup>,
    n_bodies: usize,
    events_path: EntityPath,
    module_event_paths: Vec<EntityPath>,
    marker_paths: Vec<EntityPath>,
    /// Latest gap (m) of every magnet, from every sample (not only kept ones).
    last_gaps: Vec<f64>,
    have_sample: bool,
    /// Scratch: mean gap per module.
    module_gaps: Vec<f64>,
    pending_markers: Vec<PendingMarker>,
    interval: Option<f64>,
    next_due: f64,
    batch: usize,
    max_latency: Duration,
    last_send: Instant,
    kept: u64,
}

impl Run {
    fn new(paths: &RunPaths, layout: &Layout, cfg: &RerunConfig) -> Self {
        let mut module_offsets = Vec::with_capacity(layout.modules.len());
        let mut offset = 0;
        for m in &layout.modules {
            module_offsets.push(offset);
            offset += m.magnets;
        }
        let magnets = offset;
        let specs = paths.series(layout, cfg.series_layout);
        let series_paths: Vec<EntityPath> = specs.iter().map(|s| entity(&s.path)).collect();
        let series_sources: Vec<Vec<ValueSource>> = specs
            .iter()
            .map(|s| {
                s.sources
                    .iter()
                    .map(|src| match *src {
                        Source::Magnet {
                            module,
                            magnet,
                            quantity,
                        } => ValueSource::Magnet(module_offsets[module] + magnet, quantity),
                        Source::Spring(k) => ValueSource::Spring(k),
                    })
                    .collect()
            })
            .collect();
        let batch = cfg.batch_samples;
        let values = series_sources
            .iter()
            .map(|src| Vec::with_capacity(batch * src.len()))
            .collect();
        let groups = if cfg.log_3d {
            paths
                .body_groups(layout)
                .into_iter()
                .map(|(p, members)| {
                    let kinds: Vec<BodyKind> =
                        members.iter().map(|&b| layout.bodies[b].kind).collect();
                    let magnets: Vec<Option<usize>> = kinds
                        .iter()
                        .map(|k| match *k {
                            BodyKind::Magnet(i, m)
                                if i < layout.modules.len() && m < layout.modules[i].magnets =>
                            {
                                Some(module_offsets[i] + m)
                            }
                            _ => None,
                        })
                        .collect();
                    let n = members.len();
                    BodyGroup {
                        path: entity(&p),
                        health_colored: magnets.iter().any(Option::is_some),
                        members,
                        kinds,
                        magnets,
                        q0: vec![None; n],
                        last: Vec::new(),
                        last_colors: Vec::new(),
                        scratch: Vec::with_capacity(n),
                        scratch_colors: Vec::with_capacity(n),
                        times: Vec::with_capacity(batch),
                        centers: Vec::with_capacity(batch * n),
                        rotations: Vec::with_capacity(batch * n),
                        color_times: Vec::new(),
                        colors: Vec::new(),
                    }
                })
                .collect()
        } else {
            Vec::new()
        };
        Self {
            name: layout.name.clone(),
            module_sizes: layout.modules.iter().map(|m| m.magnets).collect(),
            module_labels: layout
                .modules
                .iter()
                .map(|m| format!("bogie{} {}", m.bogie, m.side.as_str()))
                .collect(),
            module_offsets,
            magnets,
            springs: layout.springs,
            series_paths,
            series_sources,
            times: Vec::with_capacity(batch),
            values,
            groups,
            n_bodies: layout.bodies.len(),
            events_path: entity(&paths.events()),
            module_event_paths: layout
                .modules
                .iter()
                .map(|m| entity(&paths.module_events(m)))
                .collect(),
            marker_paths: layout
                .modules
                .iter()
                .map(|m| entity(&paths.gap_markers(m)))
                .collect(),
            last_gaps: vec![f64::NAN; magnets],
            have_sample: false,
            module_gaps: Vec::new(),
            pending_markers: Vec::new(),
            interval: cfg.sample_interval(),
            next_due: f64::NEG_INFINITY,
            batch,
            max_latency: cfg.max_batch_latency,
            last_send: Instant::now(),
            kept: 0,
        }
    }

    /// Styles, boxes and documents: logged once, static.
    fn log_statics(
        &self,
        rec: &RecordingStream,
        paths: &RunPaths,
        layout: &Layout,
        cfg: &RerunConfig,
    ) -> Result<(), RerunError> {
        let specs = paths.series(layout, cfg.series_layout);
        for (path, spec) in self.series_paths.iter().zip(&specs) {
            let mut names = Vec::with_capacity(spec.sources.len());
            let mut colors = Vec::with_capacity(spec.sources.len());
            for src in &spec.sources {
                match *src {
                    Source::Magnet {
                        module,
                        magnet,
                        quantity,
                    } => {
                        let m = &layout.modules[module];
                        let base = MAGNET_COLORS[magnet % MAGNET_COLORS.len()];
                        colors.push(if quantity == Quantity::Command {
                            lighter(base)
                        } else {
                            base
                        });
                        names.push(format!(
                            "b{} {} m{} {} [{}]",
                            m.bogie,
                            m.side.as_str(),
                            magnet + 1,
                            quantity.as_str(),
                            quantity.unit()
                        ));
                    }
                    Source::Spring(k) => {
                        colors.push(MAGNET_COLORS[k % MAGNET_COLORS.len()]);
                        names.push(format!("spring {} force [N]", k + 1));
                    }
                }
            }
            rec.log_static(
                path.clone(),
                &SeriesLines::new().with_names(names).with_colors(colors),
            )?;
        }
        for m in &layout.modules {
            rec.log_static(
                entity(&paths.gap_markers(m)),
                &SeriesPoints::new()
                    .with_names(["events"])
                    .with_markers([MarkerShape::Cross])
                    .with_marker_sizes([6.0f32]),
            )?;
        }

        if cfg.log_3d && !layout.bodies.is_empty() {
            let coords = match cfg.up_axis {
                UpAxis::Z => ViewCoordinates::RIGHT_HAND_Z_UP(),
                UpAxis::Y => ViewCoordinates::RIGHT_HAND_Y_UP(),
            };
            rec.log_static(entity(&paths.world()), &coords)?;
            for group in &self.groups {
                let infos: Vec<_> = group.members.iter().map(|&b| &layout.bodies[b]).collect();
                let fill = if group.kinds.iter().all(|k| *k == BodyKind::CarBody) {
                    FillMode::MajorWireframe
                } else {
                    FillMode::Solid
                };
                let mut boxes = Boxes3D::from_half_sizes(
                    infos.iter().map(|i| i.half_extents.map(|v| v as f32)),
                )
                .with_labels(group.kinds.iter().map(|k| body_label(layout, *k)))
                .with_show_labels(false)
                .with_fill_mode(fill);
                if !group.health_colored {
                    // Magnet groups get temporal colours from their health.
                    boxes = boxes.with_colors(group.kinds.iter().map(|k| {
                        Color::from_u32(rgba(match k {
                            BodyKind::Track => TRACK_COLOR,
                            BodyKind::CarBody => CAR_BODY_COLOR,
                            _ => BEAM_COLOR,
                        }))
                    }));
                }
                rec.log_static(group.path.clone(), &boxes)?;
            }
        }

        if let Some(text) = &layout.scenario_text {
            rec.log_static(
                entity(&paths.scenario()),
                &TextDocument::new(scenario_markdown(&layout.name, text))
                    .with_media_type(MediaType::markdown()),
            )?;
        }
        Ok(())
    }

    fn sample(
        &mut self,
        rec: &RecordingStream,
        sample: &Sample<'_>,
        cfg: &RerunConfig,
    ) -> Result<(), RerunError> {
        if sample.magnets.len() != self.magnets
            || sample.spring_forces.len() != self.springs
            || (!self.groups.is_empty() && sample.bodies.len() != self.n_bodies)
        {
            return Err(RerunError::Protocol(
                "sample sizes do not match the layout given to begin",
            ));
        }
        for (g, m) in self.last_gaps.iter_mut().zip(sample.magnets) {
            *g = m.gap;
        }
        self.have_sample = true;
        if !self.pending_markers.is_empty() {
            for p in std::mem::take(&mut self.pending_markers) {
                self.send_marker(rec, p.module, p.magnet, p.time, p.color)?;
            }
        }

        let t = sample.time;
        if let Some(dt) = self.interval {
            let tol = 1e-6 * dt;
            if t < self.next_due - tol {
                return Ok(());
            }
            self.next_due = ((t + tol) / dt).floor() * dt + dt;
        }
        self.kept += 1;
        self.times.push(t);
        for (values, sources) in self.values.iter_mut().zip(&self.series_sources) {
            for src in sources {
                values.push(match *src {
                    ValueSource::Magnet(g, q) => {
                        let m = &sample.magnets[g];
                        match q {
                            Quantity::Gap => m.gap * Quantity::Gap.scale(),
                            Quantity::Current => m.current,
                            Quantity::Voltage => m.voltage,
                            Quantity::Force => m.force,
                            Quantity::Command => m.command,
                        }
                    }
                    ValueSource::Spring(k) => sample.spring_forces[k],
                });
            }
        }

        if !self.groups.is_empty() {
            self.sample_bodies(sample, cfg);
        }

        if self.times.len() >= self.batch || self.last_send.elapsed() >= self.max_latency {
            self.send_batch(rec)?;
            rec.flush_async()?;
        }
        Ok(())
    }

    fn module_mean_gap(&self, module: usize) -> f64 {
        let off = self.module_offsets[module];
        let n = self.module_sizes[module];
        if n == 0 {
            return 0.0;
        }
        self.last_gaps[off..off + n].iter().sum::<f64>() / n as f64
    }

    fn sample_bodies(&mut self, sample: &Sample<'_>, cfg: &RerunConfig) {
        let up = cfg.up_axis.vector();
        let t = sample.time;
        let vehicle_gap = if self.magnets > 0 {
            self.last_gaps.iter().sum::<f64>() / self.magnets as f64
        } else {
            0.0
        };
        let mut module_gaps = std::mem::take(&mut self.module_gaps);
        module_gaps.clear();
        module_gaps.extend((0..self.module_sizes.len()).map(|i| self.module_mean_gap(i)));
        for group in &mut self.groups {
            group.scratch.clear();
            let mut finite = true;
            for (j, &b) in group.members.iter().enumerate() {
                let pose = &sample.bodies[b];
                let gap = match group.kinds[j] {
                    BodyKind::Magnet(..) => group.magnets[j].map_or(0.0, |g| self.last_gaps[g]),
                    BodyKind::Beam(i) => module_gaps.get(i).copied().unwrap_or(0.0),
                    BodyKind::CarBody => vehicle_gap,
                    BodyKind::Track => 0.0,
                };
                let q0 = *group.q0[j].get_or_insert(pose.rotation);
                match exaggerate(
                    pose.translation,
                    pose.rotation,
                    q0,
                    gap,
                    cfg.vertical_scale,
                    up,
                ) {
                    Some(drawn) => group.scratch.push(drawn),
                    None => {
                        finite = false;
                        break;
                    }
                }
            }
            // A non-finite pose (a diverged run) is not drawn: the boxes stay
            // where they were last.
            if finite && group.scratch != group.last {
                std::mem::swap(&mut group.scratch, &mut group.last);
                group.times.push(t);
                group.centers.extend(group.last.iter().map(|d| d.0));
                group.rotations.extend(group.last.iter().map(|d| d.1));
            }
            if group.health_colored {
                group.scratch_colors.clear();
                group
                    .scratch_colors
                    .extend(group.magnets.iter().map(|g| match g {
                        Some(g) => rgba(health_color(sample.magnets[*g].health)),
                        None => rgba(BEAM_COLOR),
                    }));
                if group.scratch_colors != group.last_colors {
                    std::mem::swap(&mut group.scratch_colors, &mut group.last_colors);
                    group.color_times.push(t);
                    group.colors.extend_from_slice(&group.last_colors);
                }
            }
        }
        self.module_gaps = module_gaps;
    }

    /// Send everything buffered as columns, one chunk per entity.
    fn send_batch(&mut self, rec: &RecordingStream) -> Result<(), RerunError> {
        self.last_send = Instant::now();
        if !self.times.is_empty() {
            // One chunk per series, built directly rather than through
            // `Scalars::new(..).columns_of_unit_batches()` + `send_columns`:
            // the values move into Arrow without a copy, the time column and
            // the unit-length offsets are shared by all series of the batch,
            // and the rows need no re-sorting. This is the hot path.
            let n = self.times.len();
            let time = time_column(&self.times);
            let unit_offsets = OffsetBuffer::<i32>::from_lengths(std::iter::repeat_n(1, n));
            let field = Arc::new(Field::new_list_field(DataType::Float64, true));
            let descriptor = Scalars::descriptor_scalars();
            for ((path, values), sources) in self
                .series_paths
                .iter()
                .zip(self.values.iter_mut())
                .zip(&self.series_sources)
            {
                let width = sources.len();
                let offsets = if width == 1 {
                    unit_offsets.clone()
                } else {
                    OffsetBuffer::<i32>::from_lengths(std::iter::repeat_n(width, n))
                };
                let values = std::mem::replace(values, Vec::with_capacity(self.batch * width));
                let list = ListArray::new(
                    field.clone(),
                    offsets.clone(),
                    Arc::new(Float64Array::from(values)),
                    None,
                );
                let components: ChunkComponents =
                    std::iter::once((descriptor.clone(), list)).collect();
                let id = ChunkId::new();
                let first = RowId::from_tuid(id.as_tuid()).next();
                let row_ids: Vec<RowId> = (0..n as u64).map(|i| first.incremented_by(i)).collect();
                let chunk = Chunk::new(
                    id,
                    path.clone(),
                    Some(true),
                    RowId::arrow_from_slice(&row_ids),
                    std::iter::once((*time.timeline().name(), time.clone())).collect(),
                    components,
                )
                .map_err(|e| RerunError::Log(e.into()))?;
                rec.send_chunk(chunk);
            }
            self.times.clear();
        }
        for group in &mut self.groups {
            let n = group.members.len();
            if !group.times.is_empty() {
                let rows = group.times.len();
                rec.send_columns(
                    group.path.clone(),
                    [time_column(&group.times)],
                    Boxes3D::update_fields()
                        .with_centers(group.centers.drain(..))
                        .with_quaternions(
                            group.rotations.drain(..).map(rerun::Quaternion::from_xyzw),
                        )
                        .columns(std::iter::repeat_n(n, rows))?,
                )?;
                group.times.clear();
            }
            if !group.color_times.is_empty() {
                let rows = group.color_times.len();
                rec.send_columns(
                    group.path.clone(),
                    [time_column(&group.color_times)],
                    Boxes3D::update_fields()
                        .with_colors(group.colors.drain(..).map(Color::from_u32))
                        .columns(std::iter::repeat_n(n, rows))?,
                )?;
                group.color_times.clear();
            }
        }
        Ok(())
    }

    fn event(&mut self, rec: &RecordingStream, event: &Event) -> Result<(), RerunError> {
        let module = event.module.filter(|&i| i < self.module_sizes.len());
        let place = match (module, event.magnet) {
            (Some(i), Some(k)) => format!("{} magnet {}", self.module_label(i), k + 1),
            (Some(i), None) => self.module_label(i),
            _ => "vehicle".to_owned(),
        };
        let text = format!("{}: {}: {}", kind_str(event.kind), place, event.message);
        let color = level_color(event.level);
        let log = || {
            TextLog::new(text.clone())
                .with_level(level_str(event.level))
                .with_color(color)
                .columns_of_unit_batches()
        };
        let time = time_column(&[event.time]);
        rec.send_columns(self.events_path.clone(), [time.clone()], log()?)?;
        if let Some(i) = module {
            rec.send_columns(self.module_event_paths[i].clone(), [time], log()?)?;
        }

        let targets: Vec<usize> = match module {
            Some(i) => vec![i],
            None if event.level >= EventLevel::Warn => (0..self.module_sizes.len()).collect(),
            None => Vec::new(),
        };
        let magnet = if module.is_some() { event.magnet } else { None };
        for i in targets {
            if self.have_sample {
                self.send_marker(rec, i, magnet, event.time, color)?;
            } else {
                self.pending_markers.push(PendingMarker {
                    module: i,
                    magnet,
                    time: event.time,
                    color,
                });
            }
        }
        Ok(())
    }

    fn module_label(&self, i: usize) -> String {
        self.module_labels[i].clone()
    }

    fn send_marker(
        &self,
        rec: &RecordingStream,
        module: usize,
        magnet: Option<usize>,
        time: f64,
        color: [u8; 3],
    ) -> Result<(), RerunError> {
        let gap = match magnet {
            Some(k) if k < self.module_sizes[module] => {
                self.last_gaps[self.module_offsets[module] + k]
            }
            _ => self.module_mean_gap(module),
        };
        let columns = Scalars::new([gap * Quantity::Gap.scale()])
            .columns_of_unit_batches()?
            .chain(
                SeriesPoints::update_fields()
                    .with_colors([color])
                    .columns_of_unit_batches()?,
            );
        rec.send_columns(
            self.marker_paths[module].clone(),
            [time_column(&[time])],
            columns,
        )?;
        Ok(())
    }
}
