//! The interface between the time loop and whatever keeps its results.
//!
//! The simulator knows nothing about files, terminals or viewers: it calls a
//! [`Recorder`] once with the [`Layout`] of the run, then with every
//! [`Sample`] and [`Event`], and once at the end with the summary. The Rerun
//! recorder, the CSV writer and the tests all plug in here the same way.
//!
//! All quantities are SI (m, A, V, N, s); recorders convert for display.

use maglev_model::units::{Current, Force, Gap, Time, Voltage};
use std::fmt;

/// Which side of the vehicle a module sits on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    Left,
    Right,
}

impl Side {
    /// The lowercase name used in entity paths and CSV headers.
    pub fn as_str(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }
}

impl fmt::Display for Side {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One 4-magnet module as the recorder sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct ModuleInfo {
    /// Bogie index, 0-based (0..5 for the vehicle, 0 for a lone module).
    pub bogie: usize,
    pub side: Side,
    /// Magnet count; 4 for every module of this program, 1 for a single point.
    pub magnets: usize,
    /// Longitudinal position of each magnet in the vehicle frame (m).
    pub magnet_x: Vec<f64>,
}

/// What kind of rigid body a pose belongs to (for colouring and sizing).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyKind {
    /// A module beam; the index is into [`Layout::modules`].
    Beam(usize),
    /// A magnet; indices are module and magnet within the module.
    Magnet(usize, usize),
    CarBody,
    Track,
}

/// A rigid body drawn in the 3D view.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyInfo {
    pub name: String,
    pub kind: BodyKind,
    /// Half extents of the body's box (m).
    pub half_extents: [f64; 3],
}

/// Everything a recorder needs to know before the first sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Scenario name (from the scenario file).
    pub name: String,
    /// The scenario file's text, logged as a document.
    pub scenario_text: Option<String>,
    pub modules: Vec<ModuleInfo>,
    /// Bodies in the order of [`Sample::bodies`].
    pub bodies: Vec<BodyInfo>,
    /// Number of air springs, in the order of [`Sample::spring_forces`].
    pub springs: usize,
    /// Simulation step.
    pub dt: Time,
    /// Planned duration.
    pub duration: Time,
}

impl Layout {
    /// Total number of magnets (the length of [`Sample::magnets`]).
    pub fn magnet_count(&self) -> usize {
        self.modules.iter().map(|m| m.magnets).sum()
    }
}

/// Health of a magnet channel at a sample, for colouring.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum MagnetHealth {
    Healthy,
    /// A fault is active on the magnet, its chopper or its sensor.
    Failed,
    /// Healthy, but the chopper output is at its voltage limit.
    Saturated,
}

/// One magnet channel at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MagnetSample {
    /// Air gap from pole face to rail underside.
    pub gap: Gap,
    /// Coil current.
    pub current: Current,
    /// Voltage applied by the chopper.
    pub voltage: Voltage,
    /// Attractive force, upwards on the magnet.
    pub force: Force,
    /// Voltage the controller asked for, before the chopper.
    pub command: Voltage,
    pub health: MagnetHealth,
}

/// Pose of a rigid body: translation (m) and unit quaternion `[x, y, z, w]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyPose {
    pub translation: [f64; 3],
    pub rotation: [f64; 4],
}

impl BodyPose {
    /// At the origin, not rotated.
    pub const IDENTITY: Self = Self {
        translation: [0.0; 3],
        rotation: [0.0, 0.0, 0.0, 1.0],
    };
}

/// The state of the whole run at one instant.
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a> {
    /// Simulated time.
    pub time: Time,
    /// Module-major: module 0 magnets 0..4, module 1 magnets 0..4, ...
    pub magnets: &'a [MagnetSample],
    /// Air-spring forces (positive in compression), see [`Layout::springs`].
    pub spring_forces: &'a [Force],
    /// Poses in the order of [`Layout::bodies`].
    pub bodies: &'a [BodyPose],
}

/// How much an event matters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum EventLevel {
    Info,
    Warn,
    Error,
}

/// What happened.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// A scheduled fault became active.
    Fault,
    /// A chopper's over-current protection tripped its channel.
    Trip,
    /// A magnet (or its module) touched the landing skids.
    SkidContact,
    /// A magnet struck the rail.
    RailContact,
    /// Contact ended.
    ContactLost,
    /// The simulation diverged (non-finite state); the run stops.
    Diverged,
    /// The run was interrupted (Ctrl-C).
    Interrupted,
    /// Anything else worth a log line.
    Note,
}

/// A discrete event at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    pub time: Time,
    pub kind: EventKind,
    pub level: EventLevel,
    /// Index into [`Layout::modules`], when the event belongs to a module.
    pub module: Option<usize>,
    /// Magnet index within the module, when it belongs to a magnet.
    pub magnet: Option<usize>,
    pub message: String,
}

/// A recorder could not keep what it was given.
#[derive(Debug, thiserror::Error)]
#[error("{context}: {source}")]
pub struct RecorderError {
    pub context: String,
    #[source]
    pub source: Box<dyn std::error::Error + Send + Sync>,
}

impl RecorderError {
    pub fn new(
        context: impl Into<String>,
        source: impl Into<Box<dyn std::error::Error + Send + Sync>>,
    ) -> Self {
        Self {
            context: context.into(),
            source: source.into(),
        }
    }
}

/// Receives a run as it happens.
///
/// The time loop calls `begin` once, then `sample` at the recorder's own
/// rate (see [`Recorder::sample_interval`]) and `event` whenever something
/// happens, then `finish` once, also after an error or an interruption, so
/// that what was written stays readable.
pub trait Recorder {
    /// Called once before the first sample.
    fn begin(&mut self, layout: &Layout) -> Result<(), RecorderError>;

    /// The interval (s) between samples this recorder wants; `None` means
    /// every step. The time loop decimates to it.
    fn sample_interval(&self) -> Option<f64> {
        None
    }

    fn sample(&mut self, sample: &Sample<'_>) -> Result<(), RecorderError>;

    fn event(&mut self, event: &Event) -> Result<(), RecorderError>;

    /// Called once at the end with the human-readable summary of the run.
    fn finish(&mut self, summary: &str) -> Result<(), RecorderError>;
}

/// Fans one run out to several recorders.
#[derive(Default)]
pub struct Tee<'r> {
    recorders: Vec<&'r mut dyn Recorder>,
}

impl<'r> Tee<'r> {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn push(&mut self, recorder: &'r mut dyn Recorder) {
        self.recorders.push(recorder);
    }

    pub fn is_empty(&self) -> bool {
        self.recorders.is_empty()
    }

    /// Each recorder's wanted sample interval, in push order.
    pub fn intervals(&self) -> Vec<Option<f64>> {
        self.recorders.iter().map(|r| r.sample_interval()).collect()
    }

    pub fn recorders_mut(&mut self) -> impl Iterator<Item = &mut (dyn Recorder + 'r)> {
        self.recorders.iter_mut().map(|r| &mut **r)
    }
}
