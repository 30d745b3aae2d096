//! The scenario file's shape (serde), every field with its documented
//! [`Range`], which `validate.rs` checks.

use crate::recorder::Side;
use crate::setup::Steps;
use crate::vehicle::CarModel;
use maglev_control::FaultMode;
use maglev_model::config::Range;
use maglev_model::contact::RUNAWAY_GAP;
use maglev_model::units::{Current, Gap, Time, Voltage};
use serde::Deserialize;
use std::path::PathBuf;

/// Largest `dt · |fastest closed-loop pole|` accepted. The coil step is exact
/// and stable at any step, but the loop around it is sampled: at 0.25 the
/// gap moves by a quarter radian of its fastest mode per step.
pub const MAX_STEP_POLE: f64 = 0.25;
/// The electrical step must resolve the coil: `dt ≤ (L/R)/10`.
pub const MIN_STEPS_PER_TIME_CONSTANT: f64 = 10.0;
/// Rapier steps of travel the shortest track feature must span.
pub const MIN_STEPS_PER_FEATURE: f64 = 5.0;
/// Longest rapier step (s): the air springs and contacts are integrated at it.
pub const MAX_MECHANICAL_DT: f64 = 5e-3;

/// `duration` (s): at most a day; what it costs is checked separately.
pub const DURATION: Range = Range::positive(86_400.0, "s");
/// `dt` and `mechanical_dt` (s): from 0.1 µs (finer resolves nothing a
/// chopper does) to [`MAX_MECHANICAL_DT`].
pub const STEP: Range = Range::closed(1e-7, MAX_MECHANICAL_DT, "s");
/// `controller.rate` (Hz); a whole number of steps `dt` per sample too.
pub const CONTROL_RATE: Range = Range::positive(1e7, "Hz");
/// `controller.reference_ramp` (s).
pub const RAMP: Range = Range::closed(0.0, 86_400.0, "s");
/// `vehicle.initial_current` (A): far above any magnet's rating (CMS-3: 26 A).
pub const CURRENT: Range = Range::closed(0.0, 1e4, "A");
/// `chopper.carrier_frequency` (Hz): the switching of a power chopper;
/// every electrical step walks the carrier's edges, so it is bounded above.
pub const CARRIER_FREQUENCY: Range = Range::closed(100.0, 1e6, "Hz");
/// Carrier periods a PWM chopper may walk in one electrical step: what
/// bounds the cost of a step, with the number of magnets
/// ([`RunCost`](crate::cost::RunCost)).
pub const MAX_CARRIER_PERIODS_PER_STEP: f64 = 100.0;
/// `chopper.dc_voltage` (V): positive; no upper bound (an ideal source,
/// as the seeds' models have, is a legitimate experiment).
pub const DC_VOLTAGE: Range = Range::POSITIVE;
/// `track.speed` (m/s): at most 200 m/s (the maglev record is 168 m/s).
pub const SPEED: Range = Range::closed(0.0, 200.0, "m/s");
/// Rail heights (`track.height`, `track.amplitude`, m): a guideway's
/// irregularity and deflection are millimetres; past the runaway gap the
/// vehicle could not follow the rail in any case.
pub const TRACK_HEIGHT: Range = Range::closed(-RUNAWAY_GAP, RUNAWAY_GAP, "m");
/// Positions along the track (`track.at`, `track.start`, `track.taper`, m):
/// within the longest stretch a run can cover ([`SPEED`] × [`DURATION`]).
pub const TRACK_POSITION: Range = Range::closed(-2e7, 2e7, "m");
/// Lengths of track features (`track.length`, `track.wavelength`,
/// `track.wavelength_max`, m): from a millimetre to 10 km.
pub const FEATURE_LENGTH: Range = Range::closed(1e-3, 1e4, "m");
/// `track.wavelength_min` (m): the table has 40 points per shortest wave.
pub const SHORTEST_WAVELENGTH: Range = Range::closed(0.01, 1e4, "m");
/// PSD coefficients `a_v` (m·rad), `omega_c` and `omega_r` (rad/m);
/// the profile they give is checked against [`TRACK_HEIGHT`] as well.
pub const PSD_COEFFICIENT: Range = Range::positive(1e3, "");
/// `track.components`: sinusoids of a random profile.
pub const COMPONENTS_RANGE: Range = Range::closed(1.0, 10_000.0, "");
/// `faults[].fraction`: the share of the voltage a gain loss still delivers.
pub const FRACTION: Range = Range::closed(0.0, 1.0, "");
/// `faults[].std_dev` (m): noise beyond the runaway gap means nothing.
pub const NOISE: Range = Range::closed(0.0, RUNAWAY_GAP, "m");

/// The scenario file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub name: String,
    #[serde(default)]
    pub description: Option<String>,
    /// Simulated time (seconds in the file), in [`DURATION`].
    pub duration: Time,
    /// Electrical step (s), in [`STEP`] (and small enough for the current
    /// loop: see [`MAX_STEP_POLE`]).
    #[serde(default = "default_dt")]
    pub dt: Time,
    /// Rapier's step (s); default 1 ms (or `dt` when that is longer). In
    /// [`STEP`] and a whole multiple of `dt`.
    #[serde(default)]
    pub mechanical_dt: Option<Time>,
    pub vehicle: VehicleSection,
    #[serde(default)]
    pub controller: ControllerSection,
    #[serde(default)]
    pub chopper: ChopperSection,
    #[serde(default)]
    pub track: TrackSection,
    #[serde(default)]
    pub faults: Vec<FaultEntry>,
    #[serde(default)]
    pub output: OutputSection,
}

fn default_dt() -> Time {
    Steps::DEFAULT.dt
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VehicleKind {
    /// A single suspension point (seed 000).
    Point,
    /// One 4-magnet module (seed 001).
    Module,
    /// The 20-point vehicle.
    Vehicle,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitialKind {
    Levitated,
    Skids,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSection {
    pub kind: VehicleKind,
    /// Parameter file, relative to the scenario file.
    #[serde(default)]
    pub params: Option<PathBuf>,
    #[serde(default)]
    pub car: Option<CarModel>,
    #[serde(default)]
    pub initial: Option<InitialKind>,
    /// Coil current when starting on the skids (amperes in the file), in
    /// [`CURRENT`].
    #[serde(default)]
    pub initial_current: Option<Current>,
}

/// The gains the scenarios can name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GainsPreset {
    /// Seed 001's weighted K' with the parameter file's α.
    Seed001,
    /// Seed 000's double loop, original gains.
    Seed000Original,
    /// Seed 000's double loop, maximal-ellipsoid kp and kd.
    Seed000Optimized,
}

#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSection {
    #[serde(default)]
    pub gains: Option<GainsPreset>,
    /// A controller file, relative to the scenario file.
    #[serde(default)]
    pub file: Option<PathBuf>,
    /// Sample rate (Hz), in [`CONTROL_RATE`], a whole number of `dt` per sample.
    #[serde(default)]
    pub rate: Option<f64>,
    /// Gap reference (metres in the file): above the force floor and below
    /// the skid gap.
    #[serde(default)]
    pub gap_reference: Option<Gap>,
    /// Ramp of the reference from the starting gap (seconds in the file),
    /// in [`RAMP`].
    #[serde(default)]
    pub reference_ramp: Option<Time>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ChopperKind {
    #[default]
    Averaged,
    Pwm,
}

#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChopperSection {
    #[serde(default)]
    pub model: ChopperKind,
    /// PWM carrier (Hz), in [`CARRIER_FREQUENCY`] and at most
    /// [`MAX_CARRIER_PERIODS_PER_STEP`] periods per `dt`; default 10 kHz.
    #[serde(default)]
    pub carrier_frequency: Option<f64>,
    /// DC-link voltage (volts in the file), overriding the parameter file's;
    /// [`DC_VOLTAGE`].
    #[serde(default)]
    pub dc_voltage: Option<Voltage>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ProfileKind {
    #[default]
    Flat,
    Step,
    Sine,
    Random,
}

/// The track; which fields apply depends on `profile`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackSection {
    #[serde(default)]
    pub profile: ProfileKind,
    /// Vehicle speed (m/s), in [`SPEED`].
    #[serde(default)]
    pub speed: f64,
    /// step: where it starts (m of track, 0 under the vehicle centre at
    /// t = 0), in [`TRACK_POSITION`].
    pub at: Option<f64>,
    /// step: rise of the rail (m), in [`TRACK_HEIGHT`].
    pub height: Option<f64>,
    /// step: length of the rise (m), default 0.1, in [`FEATURE_LENGTH`].
    pub length: Option<f64>,
    /// sine: amplitude (m, in [`TRACK_HEIGHT`]) and wavelength (m, in
    /// [`FEATURE_LENGTH`]).
    pub amplitude: Option<f64>,
    pub wavelength: Option<f64>,
    /// sine and random: where the profile begins (m), in
    /// [`TRACK_POSITION`]; default just ahead of the vehicle.
    pub start: Option<f64>,
    /// random: PSD coefficients (see [`Psd`](crate::track::Psd), each in
    /// [`PSD_COEFFICIENT`], 3 σ of the profile within [`TRACK_HEIGHT`]) and
    /// the synthesis: `wavelength_min` in [`SHORTEST_WAVELENGTH`],
    /// `wavelength_max` above it in [`FEATURE_LENGTH`], `components` in
    /// [`COMPONENTS_RANGE`], `taper` in [`TRACK_POSITION`] and not negative.
    /// The table grows with speed × duration / wavelength_min: see
    /// [`RunCost`](crate::cost::RunCost).
    pub a_v: Option<f64>,
    pub omega_c: Option<f64>,
    pub omega_r: Option<f64>,
    pub wavelength_min: Option<f64>,
    pub wavelength_max: Option<f64>,
    pub components: Option<usize>,
    /// The random generator's seed (`seed` in the file).
    #[serde(rename = "seed")]
    pub rng_seed: Option<u64>,
    pub taper: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultKindName {
    MagnetOpen,
    GateDriveLoss,
    SwitchOpen,
    SwitchShort,
    BridgeShort,
    ChopperGainLoss,
    SensorStuck,
    SensorNoise,
    /// Renamed `switch_open`: rejected with the new name.
    ChopperOff,
    /// Renamed `bridge_short`: rejected with the new name.
    ChopperStuckOn,
}

/// One `[[faults]]` entry.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultEntry {
    /// When the fault strikes (seconds in the file): from 0 to the end of
    /// the run.
    pub time: Time,
    /// Vehicle only, and there required: bogie (0-based) and side of the
    /// module (no module is a better guess than another).
    #[serde(default)]
    pub bogie: Option<usize>,
    #[serde(default)]
    pub side: Option<Side>,
    /// The magnet, 1-based (1..4, or 1 for a point).
    #[serde(default)]
    pub magnet: Option<usize>,
    /// Or a fault-mode preset: every failed actuator of the mode.
    #[serde(default)]
    pub mode: Option<FaultMode>,
    /// Default for presets: switch_open (the seed's `l = 0`).
    #[serde(default)]
    pub kind: Option<FaultKindName>,
    /// chopper_gain_loss: the fraction of the voltage still delivered, in
    /// [`FRACTION`].
    #[serde(default)]
    pub fraction: Option<f64>,
    /// sensor_noise: standard deviation (metres in the file), in [`NOISE`].
    #[serde(default)]
    pub std_dev: Option<Gap>,
    /// sensor_noise: the seed of the noise's random generator (`seed` in
    /// the file).
    #[serde(default, rename = "seed")]
    pub rng_seed: Option<u64>,
}

#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// CSV of the samples, relative to the current directory.
    #[serde(default)]
    pub csv: Option<PathBuf>,
    /// Trace rate (Hz) of the CSV and the other recorders: positive, at
    /// most one sample per electrical step (`1/dt`).
    #[serde(default)]
    pub trace_rate: Option<f64>,
}

impl Scenario {
    pub fn mechanical_dt(&self) -> Time {
        self.mechanical_dt
            .unwrap_or(Steps::DEFAULT.mechanical_dt.max(self.dt))
    }

    pub(super) fn magnets_per_module(&self) -> usize {
        match self.vehicle.kind {
            VehicleKind::Point => 1,
            _ => 4,
        }
    }
}
