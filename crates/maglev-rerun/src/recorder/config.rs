//! The options of a recording.

use std::time::Duration;

use crate::error::RerunError;
use crate::paths::SeriesLayout;
use crate::pose::UpAxis;
use crate::sink::ConnectTimeouts;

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
    /// by [`crate::RerunRecorder::close`] / [`crate::MultiRunRecording::close`] (or when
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
    pub(super) fn validate(&self) -> Result<(), RerunError> {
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
