//! Opening a recording stream on its sinks, and closing it: the footers
//! and write errors of its `.rrd` files.

use std::sync::Arc;
use std::time::Duration;

use rerun::sink::LogSink;
use rerun::{RecordingStream, RecordingStreamBuilder};

use super::config::RerunConfig;
use crate::error::RerunError;
use crate::sink::{open_sink, OpenOptions, RrdFileState, Sink};

/// A recording stream and the `.rrd` files among its sinks, whose write
/// errors and footers `close` reports (see [`crate::RerunRecorder::close`]).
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
    /// The stream of a multi-run recording as one of its runs holds it:
    /// the recording, not the run, closes the sinks.
    pub(super) fn shared(rec: &RecordingStream) -> Self {
        Self {
            rec: rec.clone(),
            files: Vec::new(),
            owner: false,
        }
    }

    /// Waits until the sinks took everything, finishes the `.rrd` files
    /// (their footers are written and they are synced to disk; network
    /// sinks stay open) and returns the first write error of any of them.
    pub(super) fn close(&self, timeout: Duration) -> Result<(), RerunError> {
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
pub(super) fn open_stream_strict(
    sinks: &[Sink],
    cfg: &RerunConfig,
) -> Result<OpenedStream, RerunError> {
    let (rec, failures) = open_stream(sinks, cfg, false)?;
    debug_assert!(failures.is_empty());
    Ok(rec)
}

/// Open a recording stream on `sinks`; with `lenient`, viewer failures (see
/// [`RerunError::is_viewer_failure`]) are collected, as long as another sink
/// (e.g. the `.rrd` file) opened, instead of failing. The `open` and
/// `open_lenient` constructors of [`crate::RerunRecorder`] and
/// [`crate::MultiRunRecording`] are this plus their `from_stream`.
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
