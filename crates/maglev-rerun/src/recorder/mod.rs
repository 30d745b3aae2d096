//! [`RerunRecorder`]: the [`Recorder`](maglev_sim::recorder::Recorder) that
//! logs a run to Rerun, and [`MultiRunRecording`], which logs several runs
//! into one recording.
//!
//! One stage per file; what a recording logs, and in which order, is
//! documented on [`RerunRecorder`]:
//!
//! | file | what |
//! | --- | --- |
//! | `config` | [`RerunConfig`], the options |
//! | `stream` | opening the sinks into a stream ([`open_stream`]), closing it ([`OpenedStream`]) |
//! | `rerun_recorder` | [`RerunRecorder`]: `begin`, `sample`, `event`, `finish`, `close` |
//! | `run` | the state of one run: entities, series, body groups, buffers |
//! | `statics` | at `begin`: series styles, boxes, the scenario document |
//! | `sample` | decimation, and buffering values and drawn poses |
//! | `batch` | sending the buffers, one chunk per entity |
//! | `event` | event texts and their markers on the gap plots |
//! | `markdown` | the scenario and summary documents |
//! | `registry` | the runs of a multi-run recording, for its blueprint |
//! | `multi` | [`MultiRunRecording`] |

mod batch;
mod config;
mod event;
mod markdown;
mod multi;
mod registry;
mod rerun_recorder;
mod run;
mod sample;
mod statics;
mod stream;

pub use config::RerunConfig;
pub use multi::MultiRunRecording;
pub use rerun_recorder::RerunRecorder;
pub use stream::{open_stream, OpenedStream};
