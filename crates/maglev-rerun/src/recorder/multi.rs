//! [`MultiRunRecording`]: several runs in one recording, each under its
//! own prefix, with the documents, analyses and matrix about all of them.

use std::sync::{Arc, Mutex};

use rerun::{MediaType, RecordingStream, TextDocument};

use super::config::RerunConfig;
use super::registry::{lock, RunRegistry};
use super::rerun_recorder::RerunRecorder;
use super::stream::{open_stream_strict, OpenedStream};
use crate::analysis::{self, ModeAnalysis, ModeChart};
use crate::blueprint;
use crate::error::RerunError;
use crate::matrix::VerdictMatrix;
use crate::paths::{entity, REPORT};
use crate::sink::Sink;

/// Logs several runs into one recording, each under its own entity prefix
/// (e.g. `modes/mode09`), sharing one [`RecordingStream`]; the blueprint
/// shows all runs side by side and is re-sent as runs begin.
pub struct MultiRunRecording {
    stream: OpenedStream,
    cfg: RerunConfig,
    registry: Arc<Mutex<RunRegistry>>,
}

impl MultiRunRecording {
    /// Open all sinks; any failure is an error. (To go on without a viewer
    /// that failed, open the stream with [`open_stream`](crate::open_stream) and use
    /// [`Self::from_stream`], as the program does.)
    pub fn open(sinks: &[Sink], cfg: RerunConfig) -> Result<Self, RerunError> {
        Ok(Self::from_stream(open_stream_strict(sinks, &cfg)?, cfg))
    }

    /// Use an existing stream (a [`RecordingStream`] or what
    /// [`open_stream`](crate::open_stream) opened).
    pub fn from_stream(stream: impl Into<OpenedStream>, cfg: RerunConfig) -> Self {
        Self {
            stream: stream.into(),
            cfg,
            registry: Arc::default(),
        }
    }

    /// A recorder for one run, logging under `prefix`.
    pub fn run(&self, prefix: &str) -> RerunRecorder {
        RerunRecorder::in_multi(
            &self.stream.rec,
            self.cfg.clone(),
            prefix,
            self.registry.clone(),
        )
    }

    /// The shared stream.
    pub fn stream(&self) -> &RecordingStream {
        &self.stream.rec
    }

    /// Logs a markdown document about all runs (e.g. the sweep's table of
    /// verdicts) at [`REPORT`] and shows it on the overview tab.
    pub fn log_report(&self, markdown: &str) -> Result<(), RerunError> {
        self.stream.rec.log_static(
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
        analysis::log(&self.stream.rec, modes, charts)?;
        self.update(|reg| {
            reg.modes = modes.to_vec();
            reg.charts = charts.to_vec();
        })
    }

    /// Logs the verdicts of a double-failure sweep as one image and an
    /// index of links to each case (see [`crate::matrix`]); the overview
    /// tab then shows them instead of a plot per run.
    pub fn log_matrix(&self, matrix: &VerdictMatrix) -> Result<(), RerunError> {
        crate::matrix::log(&self.stream.rec, matrix)?;
        self.update(|reg| reg.matrix = true)
    }

    /// Changes the registry and re-sends the blueprint.
    fn update(&self, change: impl FnOnce(&mut RunRegistry)) -> Result<(), RerunError> {
        let mut reg = lock(&self.registry);
        change(&mut reg);
        if self.cfg.blueprint {
            blueprint::send(&self.stream.rec, reg.blueprint(self.cfg.series_layout))?;
        }
        Ok(())
    }

    /// Sends the blueprint if runs were registered since it was last sent.
    fn send_pending_blueprint(&self) -> Result<(), RerunError> {
        let pending = lock(&self.registry).unsent;
        if pending {
            self.update(|_| {})?;
        }
        Ok(())
    }

    /// Wait until the sinks took everything logged so far.
    pub fn flush(&self) -> Result<(), RerunError> {
        self.stream
            .rec
            .flush_with_timeout(self.cfg.finish_timeout)?;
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
