//! # maglev-rerun
//!
//! The Rerun side of the maglev simulator. This crate owns everything that
//! turns a run into a Rerun recording, on the `rerun` 0.36.3 SDK:
//!
//! - [`RerunRecorder`], the [`maglev_sim::recorder::Recorder`] that logs gaps
//!   (mm), currents (A), voltages and commands (V), magnet forces and air-spring
//!   forces (N) as scalars on the `sim_time` timeline, decimated to a trace rate
//!   (default 1 kHz) and sent column-wise in batches; fault and contact events
//!   as text-log entries (INFO/WARN/ERROR) and as markers on the gap plot of the
//!   module concerned; track, beams, car body and magnets as 3D boxes moving
//!   with the simulation (one Boxes3D per module, its beam and magnets as
//!   instances posed by their centers and quaternions every sample), the
//!   vertical exaggerated (see [`pose`]) and magnets coloured healthy
//!   (green), failed (red) or saturated (orange); the scenario file and the
//!   run summary as markdown documents.
//! - The [`Sink`]s a recording goes to: an `.rrd` file, a spawned viewer, a
//!   gRPC URL, or several at once. Failing to reach a viewer is a distinct
//!   [`RerunError`] ([`RerunError::is_viewer_failure`]), returned quickly and
//!   never a hang.
//! - The default [`blueprint`], generated from the [`Layout`]: one gap plot
//!   per module, the currents, the 3D view and the event log.
//! - [`MultiRunRecording`]: several runs (e.g. the 16 fault modes) in one
//!   recording, each under its own entity prefix, shown side by side, with a
//!   report document and the modes' eigenvalues and certificates
//!   ([`analysis`]), and for a double-failure sweep a matrix of the pairs'
//!   verdicts with links to each case ([`matrix`]).
//!
//! The entity path scheme is documented in [`paths`]: magnets are
//! `vehicle/bogie{b}/{left,right}/magnet{m}/{gap,current,voltage,force,command}`
//! with the bogie `b` 0-based (as [`maglev_sim::recorder::ModuleInfo::bogie`])
//! and the magnet `m` 1-based (`magnet1..magnet4`); springs are
//! `vehicle/springs/spring{k}` with `k` 1-based. [`SeriesLayout::PerModule`]
//! is a cheaper alternative with one entity per module and quantity.
//!
//! ## Features
//!
//! `test-support` (off by default) adds the `readback` module: an `.rrd`
//! read back with Rerun's own decoder, for the tests of this crate and of
//! the program, which turn it on in their dev-dependencies.
//!
//! ## Cost
//!
//! Rerun's cost is per row and per chunk, and the documented scheme has a row
//! per magnet, quantity and sample: logging one simulated second of the
//! 40-magnet vehicle at 1 kHz takes some 40–60 ms of CPU (release build),
//! much of it (Arrow IPC, LZ4, file writes) on the SDK's background threads.
//! The bench `benches/recorder_overhead.rs` measures it.
//!
//! ## Example
//!
//! ```no_run
//! use maglev_rerun::{RerunConfig, RerunRecorder, Sink};
//! use maglev_sim::recorder::Recorder;
//! # fn layout() -> maglev_sim::recorder::Layout { unimplemented!() }
//!
//! // Write a file and show it live; a missing viewer only warns.
//! let sinks = [Sink::rrd("run.rrd"), Sink::spawn()];
//! let (mut recorder, viewer_failures) =
//!     RerunRecorder::open_lenient(&sinks, RerunConfig::default())?;
//! for failure in &viewer_failures {
//!     eprintln!("warning: {failure}");
//! }
//! let layout = layout();
//! recorder.begin(&layout)?;
//! // ... the time loop calls recorder.sample(..) and recorder.event(..) ...
//! recorder.finish("levitated: yes")?;
//! recorder.close()?; // the RRD footer; a failed write is an error here
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! A sweep logs every mode into one recording:
//!
//! ```no_run
//! use maglev_rerun::{MultiRunRecording, RerunConfig, Sink};
//!
//! let sweep = MultiRunRecording::open(&[Sink::rrd("sweep.rrd")], RerunConfig::default())?;
//! for mode in 0..16 {
//!     let mut recorder = sweep.run(&format!("modes/mode{mode:02}"));
//!     // ... run mode `mode` into `recorder` ...
//! #   let _ = &mut recorder;
//! }
//! sweep.close()?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod analysis;
pub mod blueprint;
mod error;
pub mod matrix;
pub mod paths;
pub mod pose;
#[cfg(feature = "test-support")]
pub mod readback;
mod recorder;
pub mod scenario;
mod sink;
mod style;

pub use error::RerunError;
pub use paths::{Quantity, RunPaths, SeriesLayout, SeriesSpec, Source, REPORT, SIM_TIME};
pub use pose::UpAxis;
pub use recorder::{open_stream, MultiRunRecording, OpenedStream, RerunConfig, RerunRecorder};
pub use sink::{ConnectTimeouts, Sink, SpawnConfig, DEFAULT_VIEWER_PORT};
pub use style::{FAILED_COLOR, HEALTHY_COLOR, SATURATED_COLOR};

/// The `rerun` crate this recorder is built on, for callers that need its
/// types (e.g. to read an `.rrd` back).
pub use rerun;

#[doc(no_inline)]
pub use maglev_sim::recorder::Layout;
