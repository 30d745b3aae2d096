//! [`RerunRecorder`]: one run as a [`Recorder`], from `begin` to `close`;
//! the stages of a run are [`Run`]'s, in the sibling files.

use std::sync::{Arc, Mutex};

use maglev_sim::recorder::{Event, Layout, Recorder, RecorderError, Sample};
use rerun::components::MediaType;
use rerun::{RecordingStream, TextDocument};

use super::config::RerunConfig;
use super::markdown::summary_markdown;
use super::registry::{lock, RunRegistry};
use super::run::Run;
use super::stream::{open_stream, open_stream_strict, OpenedStream};
use crate::blueprint;
use crate::error::RerunError;
use crate::paths::{entity, RunPaths};
use crate::sink::Sink;

/// A [`Recorder`] that logs a run to Rerun sinks.
///
/// Samples are decimated to [`RerunConfig::trace_rate_hz`] (also when the
/// time loop calls more often than [`Recorder::sample_interval`] asks),
/// buffered, and sent column-wise every [`RerunConfig::batch_samples`]
/// samples and at `finish`; events are sent at once. Dropping the recorder
/// without `finish` sends what is buffered, so an interrupted run still
/// leaves a readable `.rrd`.
///
/// # What a recording logs, in order
///
/// 1. `begin`: a run still buffered from an earlier `begin` is sent first.
///    Then the statics, once (file `statics`): per scalar entity its series
///    names and colours; per module the style of its gap markers; with the
///    3D view its view coordinates, then per body group its boxes (half
///    sizes, labels, fill, and the colours of groups without magnets); the
///    scenario document. Then the recording name (a lone run, unless
///    [`RerunConfig::recording_name`] is set) and the blueprint: a lone
///    run's own or, for a run of a [`crate::MultiRunRecording`], that of
///    all its runs so far while there are few.
/// 2. `sample` (file `sample`): first the markers of events that came
///    before the first sample; then, if the sample is due at the trace
///    rate, its values and the bodies' drawn poses and colours are
///    buffered; a full buffer, or one older than
///    [`RerunConfig::max_batch_latency`], is sent as a batch (file `batch`:
///    one chunk per scalar entity in [`crate::RunPaths::series`] order,
///    then per body group its poses and its colours), and the sinks are
///    flushed without waiting.
/// 3. `event` (file `event`), at once: its text at the run's `events` and
///    at the module's, then its markers on the gap plots.
/// 4. `finish`: the buffered batch, the summary document, a flush.
/// 5. `close`: the buffered batch if `finish` was not called, then the
///    stream is closed ([`OpenedStream`]: the RRD footers). Dropped
///    without `finish`, the recorder sends the buffered batch and flushes
///    without waiting.
pub struct RerunRecorder {
    /// The recording stream, and the `.rrd` files to check at `close` (none for a run of a
    /// [`crate::MultiRunRecording`], which closes them itself).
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
        Self {
            stream: stream.into(),
            cfg,
            paths: RunPaths::new(""),
            registry: None,
            run: None,
            finished: false,
        }
    }

    /// A run of a multi-run recording: it logs to the shared stream under
    /// `prefix`, registers with the shared blueprint and leaves the sinks
    /// open at `close`.
    pub(super) fn in_multi(
        rec: &RecordingStream,
        cfg: RerunConfig,
        prefix: &str,
        registry: Arc<Mutex<RunRegistry>>,
    ) -> Self {
        Self {
            stream: OpenedStream::shared(rec),
            cfg,
            paths: RunPaths::new(prefix),
            registry: Some(registry),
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
        &self.stream.rec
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
            old.send_batch(&self.stream.rec)?;
        }
        self.finished = false;
        let run = Run::new(&self.paths, layout, &self.cfg);
        run.log_statics(&self.stream.rec, &self.paths, layout, &self.cfg)?;

        if self.cfg.recording_name.is_none() && self.registry.is_none() {
            self.stream.rec.send_recording_name(layout.name.clone())?;
        }
        if self.cfg.blueprint {
            let bp = match &self.registry {
                Some(reg) => lock(reg).begin_run(&self.paths, layout, self.cfg.series_layout),
                None => Some(blueprint::single_run(
                    &self.paths,
                    layout,
                    self.cfg.series_layout,
                )),
            };
            if let Some(bp) = bp {
                blueprint::send(&self.stream.rec, bp)?;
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
                run.send_batch(&self.stream.rec)?;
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
        run.send_batch(&self.stream.rec)?;
        let doc = summary_markdown(&run.name, summary);
        self.stream.rec.log_static(
            entity(&self.paths.summary()),
            &TextDocument::new(doc).with_media_type(MediaType::markdown()),
        )?;
        self.finished = true;
        self.stream
            .rec
            .flush_with_timeout(self.cfg.finish_timeout)?;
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
        run.sample(&self.stream.rec, sample, &self.cfg)
            .map_err(Into::into)
    }

    fn event(&mut self, event: &Event) -> Result<(), RecorderError> {
        let run = self
            .run
            .as_mut()
            .ok_or(RerunError::Protocol("event before begin"))?;
        run.event(&self.stream.rec, event).map_err(Into::into)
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
                run.send_batch(&self.stream.rec).ok();
                self.stream.rec.flush_async().ok();
            }
        }
    }
}
