//! Scenario files: what to simulate, in TOML.
//!
//! ```toml
//! name = "Module: magnet 1 fails"
//! duration = 1.0            # s
//! dt = 1e-4                 # s, electrical step (currents, choppers, sensors)
//! mechanical_dt = 1e-3      # s, rapier step, a multiple of dt
//!
//! [vehicle]
//! kind = "module"           # "point" | "module" | "vehicle"
//! # params = "../assets/params/cms3-module.toml"  (relative to this file)
//! car = "body"              # module only: "body" (on air springs) | "load"
//! initial = "levitated"     # | "skids" (then initial_current, A)
//!
//! [controller]
//! gains = "seed001"         # | "seed000_original" | "seed000_optimized"
//! # file = "gains.toml"     # a controller file instead of gains
//! rate = 10000.0            # Hz, zero-order hold
//! # gap_reference = 0.008   # m; reference_ramp = 0.0 (s)
//!
//! [chopper]
//! model = "averaged"        # | "pwm" (carrier_frequency, Hz)
//! # dc_voltage = 330.0      # V, default from the parameter file
//!
//! [track]
//! profile = "flat"          # | "step" | "sine" | "random"
//! speed = 0.0               # m/s
//!
//! [[faults]]
//! time = 0.1                # s
//! magnet = 1                # 1..4 (1 for a point); or mode = 9 (a preset)
//! kind = "switch_open"      # magnet_open (coil break) | gate_drive_loss |
//!                           # switch_open | switch_short | bridge_short |
//!                           # chopper_gain_loss (fraction) | sensor_stuck |
//!                           # sensor_noise (std_dev, m; seed)
//! # bogie = 0, side = "left" (vehicle only, and there required)
//!
//! [output]
//! # csv = "run.csv"         # relative to the current directory
//! trace_rate = 1000.0       # Hz
//! ```
//!
//! Parsing checks the shape and the values that need nothing else
//! ([`Validate`]: every number against its documented [`Range`]);
//! [`ScenarioFile::resolve`] then loads the parameter and controller files,
//! checks what depends on them (bogie indices, the step against the current
//! loop) and the run's [`RunCost`] against the [`Limits`], all before it
//! allocates anything that grows with the input. Every error names the
//! file, the line, the field and the reason.

use crate::control::LawSpec;
use crate::cost::{Exceeded, Limits, RunCost};
use crate::fault::ScheduledFault;
use crate::recorder::Side;
use crate::setup::{ChopperModel, Initial, Setup, Steps};
use crate::track::{Profile, Psd, RandomSpec, Table, Track};
use crate::vehicle::{CarModel, Vehicle};
use maglev_control::chopper::FaultKind;
use maglev_control::double_loop::DoubleLoopGains;
use maglev_control::file::{ControllerFile, LawKind};
use maglev_control::{seed001, FaultMode};
use maglev_model::config::{self, ConfigError, FieldError, Range, Validate};
use maglev_model::contact::{NOMINAL_GAP, RUNAWAY_GAP};
use maglev_model::{ModuleParams, PointParams};
use serde::Deserialize;
use std::path::{Path, PathBuf};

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
/// bounds the cost of a step, with the number of magnets ([`RunCost`]).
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
    /// Simulated time (s), in [`DURATION`].
    pub duration: f64,
    /// Electrical step (s), in [`STEP`] (and small enough for the current
    /// loop: see [`MAX_STEP_POLE`]).
    #[serde(default = "default_dt")]
    pub dt: f64,
    /// Rapier's step (s); default 1 ms (or `dt` when that is longer). In
    /// [`STEP`] and a whole multiple of `dt`.
    #[serde(default)]
    pub mechanical_dt: Option<f64>,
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

fn default_dt() -> f64 {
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
    /// Coil current when starting on the skids (A), in [`CURRENT`].
    #[serde(default)]
    pub initial_current: Option<f64>,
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
    /// Gap reference (m): above the force floor and below the skid gap.
    #[serde(default)]
    pub gap_reference: Option<f64>,
    /// Ramp of the reference from the starting gap (s), in [`RAMP`].
    #[serde(default)]
    pub reference_ramp: Option<f64>,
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
    /// DC-link voltage (V), overriding the parameter file's; [`DC_VOLTAGE`].
    #[serde(default)]
    pub dc_voltage: Option<f64>,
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
    /// random: PSD coefficients (see [`Psd`], each in [`PSD_COEFFICIENT`],
    /// 3 σ of the profile within [`TRACK_HEIGHT`]) and the synthesis:
    /// `wavelength_min` in [`SHORTEST_WAVELENGTH`], `wavelength_max` above
    /// it in [`FEATURE_LENGTH`], `components` in [`COMPONENTS_RANGE`],
    /// `taper` in [`TRACK_POSITION`] and not negative. The table grows with
    /// speed × duration / wavelength_min: see [`RunCost`].
    pub a_v: Option<f64>,
    pub omega_c: Option<f64>,
    pub omega_r: Option<f64>,
    pub wavelength_min: Option<f64>,
    pub wavelength_max: Option<f64>,
    pub components: Option<usize>,
    pub seed: Option<u64>,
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

impl FaultKindName {
    /// The error for a name that is no longer accepted, naming its successor.
    fn renamed(self) -> Result<Self, FieldError> {
        let old = match self {
            FaultKindName::ChopperOff => "chopper_off",
            FaultKindName::ChopperStuckOn => "chopper_stuck_on",
            _ => return Ok(self),
        };
        let (_, new) = maglev_control::chopper::RENAMED_KINDS
            .iter()
            .find(|(name, _)| *name == old)
            .expect("every renamed kind has its successor");
        Err(FieldError::new(
            "kind",
            format!("`{old}` was renamed: use {new}"),
        ))
    }
}

/// One `[[faults]]` entry.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultEntry {
    /// When the fault strikes (s): from 0 to the end of the run.
    pub time: f64,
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
    /// sensor_noise: standard deviation (m), in [`NOISE`].
    #[serde(default)]
    pub std_dev: Option<f64>,
    /// sensor_noise: seed of the noise.
    #[serde(default)]
    pub seed: Option<u64>,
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
    pub fn mechanical_dt(&self) -> f64 {
        self.mechanical_dt
            .unwrap_or(Steps::DEFAULT.mechanical_dt.max(self.dt))
    }

    fn magnets_per_module(&self) -> usize {
        match self.vehicle.kind {
            VehicleKind::Point => 1,
            _ => 4,
        }
    }
}

/// Whether `a` is a whole multiple of `b` (to 1e-6 of a step).
fn multiple_of(a: f64, b: f64) -> bool {
    let k = a / b;
    k >= 1.0 - 1e-6 && (k - k.round()).abs() < 1e-6
}

impl Validate for Scenario {
    fn validate(&self) -> Result<(), FieldError> {
        DURATION.check("duration", self.duration)?;
        STEP.check("dt", self.dt)?;
        let mech = self.mechanical_dt();
        STEP.check("mechanical_dt", mech)?;
        if !multiple_of(mech, self.dt) {
            return Err(FieldError::new(
                "mechanical_dt",
                format!(
                    "must be a whole multiple of dt ({} s), got {mech} s",
                    self.dt
                ),
            ));
        }
        self.validate_vehicle().map_err(|e| e.within("vehicle"))?;
        self.validate_controller()
            .map_err(|e| e.within("controller"))?;
        self.validate_chopper().map_err(|e| e.within("chopper"))?;
        self.track.validate().map_err(|e| e.within("track"))?;
        for (k, f) in self.faults.iter().enumerate() {
            self.validate_fault(f)
                .map_err(|e| e.within(&format!("faults[{k}]")))?;
        }
        if let Some(r) = self.output.trace_rate {
            // Beyond a sample per step the decimation finds no next time.
            Range::positive(1.0 / self.dt, "Hz (one sample per step dt)")
                .check("trace_rate", r)
                .map_err(|e| e.within("output"))?;
        }
        Ok(())
    }
}

impl Scenario {
    fn validate_vehicle(&self) -> Result<(), FieldError> {
        let v = &self.vehicle;
        if v.car.is_some() && v.kind != VehicleKind::Module {
            return Err(FieldError::new("car", "only a lone module has a car model"));
        }
        if let Some(i) = v.initial_current {
            CURRENT.check("initial_current", i)?;
            if v.initial != Some(InitialKind::Skids) {
                return Err(FieldError::new(
                    "initial_current",
                    "only with initial = \"skids\" (levitation sets its own currents)",
                ));
            }
        }
        Ok(())
    }

    fn validate_controller(&self) -> Result<(), FieldError> {
        let c = &self.controller;
        if c.gains.is_some() && c.file.is_some() {
            return Err(FieldError::new(
                "file",
                "give either gains or file, not both",
            ));
        }
        if let Some(rate) = c.rate {
            CONTROL_RATE.check("rate", rate)?;
            if !multiple_of(1.0 / rate, self.dt) {
                return Err(FieldError::new(
                    "rate",
                    format!(
                        "the sample period 1/{rate} s must be a whole multiple of dt ({} s)",
                        self.dt
                    ),
                ));
            }
        } else if !multiple_of(1e-4, self.dt) {
            return Err(FieldError::new(
                "rate",
                format!(
                    "the default 10 kHz needs dt to divide 0.1 ms, got dt = {} s: give a rate",
                    self.dt
                ),
            ));
        }
        if let Some(g) = c.gap_reference {
            NOMINAL_GAP.check("gap_reference", g)?;
        }
        if let Some(r) = c.reference_ramp {
            RAMP.check("reference_ramp", r)?;
        }
        Ok(())
    }

    fn validate_chopper(&self) -> Result<(), FieldError> {
        let c = &self.chopper;
        if let Some(f) = c.carrier_frequency {
            if c.model != ChopperKind::Pwm {
                return Err(FieldError::new(
                    "carrier_frequency",
                    "only for model = \"pwm\"",
                ));
            }
            CARRIER_FREQUENCY.check("carrier_frequency", f)?;
            if f * self.dt > MAX_CARRIER_PERIODS_PER_STEP {
                return Err(FieldError::new(
                    "carrier_frequency",
                    format!(
                        "{f} Hz is {} carrier periods per step dt = {} s, at most {MAX_CARRIER_PERIODS_PER_STEP} (each is walked edge by edge): lower it or dt",
                        f * self.dt,
                        self.dt
                    ),
                ));
            }
        }
        if let Some(u) = c.dc_voltage {
            DC_VOLTAGE.check("dc_voltage", u)?;
        }
        Ok(())
    }

    fn validate_fault(&self, f: &FaultEntry) -> Result<(), FieldError> {
        Range::NON_NEGATIVE.check("time", f.time)?;
        if f.time > self.duration {
            return Err(FieldError::new(
                "time",
                format!(
                    "fault at {} s is after the end of the run ({} s)",
                    f.time, self.duration
                ),
            ));
        }
        if self.vehicle.kind == VehicleKind::Vehicle {
            if f.bogie.is_none() {
                return Err(FieldError::new(
                    "bogie",
                    "missing: a vehicle fault names its module, bogie = 0.. and side = \"left\" | \"right\"",
                ));
            }
            if f.side.is_none() {
                return Err(FieldError::new(
                    "side",
                    "missing: a vehicle fault names its module's side, \"left\" | \"right\"",
                ));
            }
        } else if f.bogie.is_some() || f.side.is_some() {
            let field = if f.bogie.is_some() { "bogie" } else { "side" };
            return Err(FieldError::new(
                field,
                "only the 20-point vehicle has bogies and sides",
            ));
        }
        let kind = match (f.magnet, f.mode) {
            (Some(_), Some(_)) => Err(FieldError::new(
                "mode",
                "give either magnet or mode, not both",
            )),
            (None, None) => Err(FieldError::new(
                "magnet",
                "missing (or give a fault mode preset, mode = 0..15)",
            )),
            (Some(m), None) => self.magnet_fault_kind(f, m),
            (None, Some(_)) => self.mode_fault_kind(f),
        }?;
        fault_parameters(f, kind)
    }

    /// The kind of a fault of magnet `m`, which must exist (and carry a
    /// sensor, for a sensor fault).
    fn magnet_fault_kind(&self, f: &FaultEntry, m: usize) -> Result<FaultKindName, FieldError> {
        let n = self.magnets_per_module();
        if !(1..=n).contains(&m) {
            return Err(FieldError::new(
                "magnet",
                format!(
                    "unknown magnet {m}: a {} has magnets 1..={n}",
                    kind_name(self.vehicle.kind)
                ),
            ));
        }
        let kind = f
            .kind
            .ok_or_else(|| {
                FieldError::new(
                    "kind",
                    "missing (magnet_open, gate_drive_loss, switch_open, switch_short, \
                     bridge_short, chopper_gain_loss, sensor_stuck, sensor_noise)",
                )
            })?
            .renamed()?;
        let sensor = matches!(
            kind,
            FaultKindName::SensorStuck | FaultKindName::SensorNoise
        );
        if sensor && self.vehicle.kind != VehicleKind::Point && m != 1 && m != 4 {
            return Err(FieldError::new(
                "magnet",
                format!(
                    "magnet {m} has no gap sensor (the sensors are at the end magnets 1 and 4)"
                ),
            ));
        }
        Ok(kind)
    }

    /// The kind of a mode preset: an actuator fault, chopper off by default.
    fn mode_fault_kind(&self, f: &FaultEntry) -> Result<FaultKindName, FieldError> {
        if self.vehicle.kind == VehicleKind::Point {
            return Err(FieldError::new(
                "mode",
                "fault modes are of 4-magnet modules",
            ));
        }
        let kind = f.kind.unwrap_or(FaultKindName::SwitchOpen).renamed()?;
        if matches!(
            kind,
            FaultKindName::SensorStuck | FaultKindName::SensorNoise
        ) {
            return Err(FieldError::new(
                "kind",
                "a mode fails actuators; give sensor faults per magnet",
            ));
        }
        Ok(kind)
    }
}

/// The parameters of a fault kind: `fraction` for a gain loss, `std_dev`
/// for sensor noise, and nothing else.
fn fault_parameters(f: &FaultEntry, kind: FaultKindName) -> Result<(), FieldError> {
    let needs = |field: &str, value: Option<f64>, wanted: bool| match (value, wanted) {
        (Some(_), false) => Err(FieldError::new(
            field,
            format!("does not apply to kind {kind:?}"),
        )),
        (None, true) => Err(FieldError::new(field, "missing")),
        _ => Ok(()),
    };
    needs(
        "fraction",
        f.fraction,
        kind == FaultKindName::ChopperGainLoss,
    )?;
    needs("std_dev", f.std_dev, kind == FaultKindName::SensorNoise)?;
    if let Some(x) = f.fraction {
        FRACTION.check("fraction", x)?;
    }
    if let Some(s) = f.std_dev {
        NOISE.check("std_dev", s)?;
    }
    Ok(())
}

fn kind_name(k: VehicleKind) -> &'static str {
    match k {
        VehicleKind::Point => "point",
        VehicleKind::Module => "module",
        VehicleKind::Vehicle => "vehicle module",
    }
}

/// `value`, or a "missing" error naming `field`.
fn required(field: &str, value: Option<f64>) -> Result<f64, FieldError> {
    value.ok_or_else(|| FieldError::new(field, "missing"))
}

impl TrackSection {
    /// The profile fields given, by name.
    fn given(&self) -> [(&'static str, bool); 14] {
        [
            ("at", self.at.is_some()),
            ("height", self.height.is_some()),
            ("length", self.length.is_some()),
            ("amplitude", self.amplitude.is_some()),
            ("wavelength", self.wavelength.is_some()),
            ("start", self.start.is_some()),
            ("a_v", self.a_v.is_some()),
            ("omega_c", self.omega_c.is_some()),
            ("omega_r", self.omega_r.is_some()),
            ("wavelength_min", self.wavelength_min.is_some()),
            ("wavelength_max", self.wavelength_max.is_some()),
            ("components", self.components.is_some()),
            ("seed", self.seed.is_some()),
            ("taper", self.taper.is_some()),
        ]
    }

    /// The fields that apply to the profile.
    fn allowed(&self) -> &'static [&'static str] {
        match self.profile {
            ProfileKind::Flat => &[],
            ProfileKind::Step => &["at", "height", "length"],
            ProfileKind::Sine => &["amplitude", "wavelength", "start"],
            ProfileKind::Random => &[
                "a_v",
                "omega_c",
                "omega_r",
                "wavelength_min",
                "wavelength_max",
                "components",
                "seed",
                "start",
                "taper",
            ],
        }
    }

    fn validate_random(&self) -> Result<(), FieldError> {
        let d = Psd::default();
        let psd = Psd {
            a_v: PSD_COEFFICIENT.check("a_v", self.a_v.unwrap_or(d.a_v))?,
            omega_c: PSD_COEFFICIENT.check("omega_c", self.omega_c.unwrap_or(d.omega_c))?,
            omega_r: PSD_COEFFICIENT.check("omega_r", self.omega_r.unwrap_or(d.omega_r))?,
        };
        let lo = SHORTEST_WAVELENGTH.check(
            "wavelength_min",
            self.wavelength_min.unwrap_or(RandomSpec::WAVELENGTH_MIN),
        )?;
        let hi = FEATURE_LENGTH.check(
            "wavelength_max",
            self.wavelength_max.unwrap_or(RandomSpec::WAVELENGTH_MAX),
        )?;
        if hi <= lo {
            return Err(FieldError::new(
                "wavelength_max",
                format!("must exceed wavelength_min ({lo} m), got {hi} m"),
            ));
        }
        COMPONENTS_RANGE.count(
            "components",
            self.components.unwrap_or(RandomSpec::COMPONENTS),
        )?;
        Range::closed(0.0, TRACK_POSITION.max, "m")
            .check("taper", self.taper.unwrap_or(RandomSpec::TAPER))?;
        if let Some(x) = self.start {
            TRACK_POSITION.check("start", x)?;
        }
        // 3 σ of the profile within the rail heights (NaN when ω_c = ω_r).
        let rms = psd
            .variance(std::f64::consts::TAU / hi, std::f64::consts::TAU / lo)
            .sqrt();
        if rms.is_nan() || 3.0 * rms > TRACK_HEIGHT.max {
            let field = if self.a_v.is_some() { "a_v" } else { "omega_c" };
            return Err(FieldError::new(
                field,
                format!(
                    "the PSD gives a profile of {rms:.3e} m rms: 3 σ must be at most {} m (the rail heights)",
                    TRACK_HEIGHT.max
                ),
            ));
        }
        Ok(())
    }
}

impl Validate for TrackSection {
    fn validate(&self) -> Result<(), FieldError> {
        SPEED.check("speed", self.speed)?;
        let allowed = self.allowed();
        if let Some((name, _)) = self
            .given()
            .into_iter()
            .find(|(name, present)| *present && !allowed.contains(name))
        {
            return Err(FieldError::new(
                name,
                format!("does not apply to profile {:?}", self.profile),
            ));
        }
        match self.profile {
            ProfileKind::Flat => Ok(()),
            ProfileKind::Step => {
                TRACK_POSITION.check("at", self.at.unwrap_or(0.0))?;
                TRACK_HEIGHT.check("height", required("height", self.height)?)?;
                FEATURE_LENGTH
                    .check("length", self.length.unwrap_or(Profile::STEP_LENGTH))
                    .map(drop)
            }
            ProfileKind::Sine => {
                TRACK_HEIGHT.check("amplitude", required("amplitude", self.amplitude)?)?;
                FEATURE_LENGTH.check("wavelength", required("wavelength", self.wavelength)?)?;
                if let Some(x) = self.start {
                    TRACK_POSITION.check("start", x)?;
                }
                Ok(())
            }
            ProfileKind::Random => self.validate_random(),
        }
    }
}

/// Command-line overrides of a scenario's steps, and the limits its cost is
/// checked against. A shorter duration drops the faults after it; a new
/// step is checked like the file's.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Overrides {
    pub duration: Option<f64>,
    /// A new electrical step; the mechanical step keeps its multiple of it.
    pub dt: Option<f64>,
    pub limits: Limits,
}

/// A parsed scenario with its text and where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioFile {
    pub origin: String,
    pub text: String,
    pub scenario: Scenario,
}

impl ScenarioFile {
    /// Parses and validates a scenario (`origin` names it in errors).
    pub fn parse(text: &str, origin: &str) -> Result<Self, ConfigError> {
        let scenario = config::parse::<Scenario>(text, origin).map_err(|mut e| {
            if e.field.is_empty() {
                // A value serde rejected (a type, a range): the key on its line.
                e.field = e
                    .line
                    .and_then(|n| config::key_on_line(text, n))
                    .map(str::to_owned)
                    .unwrap_or_default();
            }
            e
        })?;
        Ok(Self {
            origin: origin.to_owned(),
            text: text.to_owned(),
            scenario,
        })
    }

    /// The CSV path the scenario asks for.
    pub fn csv_path(&self) -> Option<&Path> {
        self.scenario.output.csv.as_deref()
    }

    /// The trace interval (s) of the scenario's outputs.
    pub fn trace_interval(&self) -> Option<f64> {
        self.scenario.output.trace_rate.map(|r| 1.0 / r)
    }

    /// Loads what the scenario refers to (through `read`, paths relative to
    /// `base`, the scenario file's directory) and builds the [`Setup`].
    pub fn resolve(
        &self,
        base: &Path,
        overrides: &Overrides,
        read: &mut dyn FnMut(&Path) -> std::io::Result<String>,
    ) -> Result<Setup, ConfigError> {
        let mut s = self.scenario.clone();
        if let Some(d) = overrides.duration {
            // Checked here: the check below validates the longer of the two.
            DURATION.check("duration", d).map_err(|e| {
                self.locate(FieldError::new(
                    "duration",
                    format!("--duration {d}: {}", e.reason),
                ))
            })?;
            s.duration = d;
        }
        if let Some(dt) = overrides.dt {
            let ratio = s.mechanical_dt() / s.dt;
            s.mechanical_dt = Some(dt * ratio);
            s.dt = dt;
        }
        if overrides.duration.is_some() || overrides.dt.is_some() {
            // A shorter run is a choice: its late faults just do not strike.
            let mut check = s.clone();
            check.duration = s.duration.max(self.scenario.duration);
            check.validate().map_err(|e| self.locate(e))?;
        }
        let mut setup = self.vehicle_setup(&s, base, read)?;
        setup.name = s.name.clone();
        setup.scenario_text = Some(self.text.clone());
        setup.steps = Steps {
            dt: s.dt,
            mechanical_dt: s.mechanical_dt(),
            duration: s.duration,
        };
        self.apply_controller(&s, &mut setup, base, read)?;
        self.apply_chopper(&s, &mut setup);
        setup.faults = self.faults(&s, &setup.vehicle)?;
        check_lift(&setup.vehicle).map_err(|e| self.locate(e.within("vehicle")))?;
        check_step(&setup).map_err(|e| self.locate(e))?;
        check_track(&s).map_err(|e| self.locate(e.within("track")))?;
        let random = random_spec(&s, &setup.vehicle);
        let cost = match &random {
            Some((spec, lo, hi)) => RunCost::estimate(
                &setup,
                s.output.trace_rate.map(|r| 1.0 / r),
                Table::samples(spec, *lo, *hi),
                spec.components as u64,
            ),
            None => RunCost::estimate(&setup, s.output.trace_rate.map(|r| 1.0 / r), 0, 0),
        };
        self.check_cost(&cost, &overrides.limits)?;
        setup.track = Track {
            profile: match random {
                Some((spec, lo, hi)) => Profile::Random(Table::synthesize(&spec, lo, hi)),
                None => analytic_profile(&s, &setup.vehicle),
            },
            speed: s.track.speed,
        };
        Ok(setup)
    }

    /// A cost of this scenario's runs against `limits`, blaming the field
    /// that drives the exceeded part: the duration for the steps, the track
    /// for its table (when it has one).
    pub fn check_cost(&self, cost: &RunCost, limits: &Limits) -> Result<(), ConfigError> {
        let s = &self.scenario;
        let Some(what) = cost.exceeds(limits) else {
            return Ok(());
        };
        let track_driven = match what {
            Exceeded::Steps => cost.synthesis_terms / crate::cost::TERMS_PER_STEP > cost.steps,
            Exceeded::Bytes => cost.track_samples.saturating_mul(16) > cost.bytes / 2,
        };
        let field = if !track_driven {
            "duration"
        } else if s.track.wavelength_min.is_some() {
            "track.wavelength_min"
        } else {
            "track.speed"
        };
        let mut reason = cost.refusal(limits, what);
        if track_driven {
            reason.push_str(
                " (the random track's table grows with speed × duration / wavelength_min)",
            );
        }
        Err(self.locate(FieldError::new(field, reason)))
    }

    /// The cost of the resolved run of this scenario: `setup` from
    /// [`ScenarioFile::resolve`] (its track already synthesized).
    pub fn cost(&self, setup: &Setup) -> RunCost {
        let track_samples = match &setup.track.profile {
            Profile::Random(t) => t.len() as u64,
            _ => 0,
        };
        RunCost::estimate(setup, self.trace_interval(), track_samples, 0)
    }

    /// `e` in this file, at its field's line ([`config::find_line`]).
    fn locate(&self, e: FieldError) -> ConfigError {
        config::locate(e, &self.text, &self.origin)
    }

    fn read_file(
        &self,
        field: &str,
        base: &Path,
        path: &Path,
        read: &mut dyn FnMut(&Path) -> std::io::Result<String>,
    ) -> Result<(String, String), ConfigError> {
        let full = base.join(path);
        let origin = full.display().to_string();
        read(&full)
            .map(|text| (text, origin.clone()))
            .map_err(|e| self.locate(FieldError::new(field, format!("cannot read {origin}: {e}"))))
    }

    fn vehicle_setup(
        &self,
        s: &Scenario,
        base: &Path,
        read: &mut dyn FnMut(&Path) -> std::io::Result<String>,
    ) -> Result<Setup, ConfigError> {
        let v = &s.vehicle;
        let mut setup = match v.kind {
            VehicleKind::Point => {
                let p = match &v.params {
                    Some(path) => {
                        let (text, origin) = self.read_file("vehicle.params", base, path, read)?;
                        PointParams::from_toml(&text, &origin)?
                    }
                    None => PointParams::nudt(),
                };
                Setup::point(&p)
            }
            VehicleKind::Module | VehicleKind::Vehicle => {
                let p = match &v.params {
                    Some(path) => {
                        let (text, origin) = self.read_file("vehicle.params", base, path, read)?;
                        ModuleParams::from_toml(&text, &origin)?
                    }
                    None => ModuleParams::cms3(),
                };
                if v.kind == VehicleKind::Module {
                    Setup::module(&p, v.car.unwrap_or(CarModel::Body))
                } else {
                    Setup::train(&p)
                }
            }
        };
        if v.initial == Some(InitialKind::Skids) {
            setup.initial = Initial::OnSkids {
                current: v.initial_current.unwrap_or(0.0),
            };
        }
        Ok(setup)
    }

    fn apply_controller(
        &self,
        s: &Scenario,
        setup: &mut Setup,
        base: &Path,
        read: &mut dyn FnMut(&Path) -> std::io::Result<String>,
    ) -> Result<(), ConfigError> {
        let c = &s.controller;
        let (law, field) = self.law(c, &setup.law, base, read)?;
        if matches!(law, LawSpec::Weighted { .. }) && s.vehicle.kind == VehicleKind::Point {
            return Err(self.locate(FieldError::new(
                field,
                "the weighted state feedback drives a 4-magnet module; a point takes a double loop",
            )));
        }
        setup.law = law;
        if let Some(r) = c.rate {
            setup.control_rate = r;
        }
        if let Some(g) = c.gap_reference {
            if g >= setup.vehicle.skid_gap {
                return Err(self.locate(FieldError::new(
                    "controller.gap_reference",
                    format!(
                        "must be below the skid gap ({} m), got {g} m",
                        setup.vehicle.skid_gap
                    ),
                )));
            }
            setup.gap_reference = g;
        }
        if let Some(r) = c.reference_ramp {
            setup.reference_ramp = r;
        }
        Ok(())
    }

    /// The law the controller section names (a preset or a file, else the
    /// vehicle's `default`), and the field that named it.
    fn law(
        &self,
        c: &ControllerSection,
        default: &LawSpec,
        base: &Path,
        read: &mut dyn FnMut(&Path) -> std::io::Result<String>,
    ) -> Result<(LawSpec, &'static str), ConfigError> {
        let alpha = match default {
            LawSpec::Weighted { alpha, .. } => *alpha,
            LawSpec::DoubleLoop(_) => seed001::ALPHA,
        };
        let preset = |law| Ok((law, "controller.gains"));
        match (&c.gains, &c.file) {
            (Some(GainsPreset::Seed001), _) => preset(LawSpec::Weighted {
                gain: seed001::k_prime(),
                alpha,
            }),
            (Some(GainsPreset::Seed000Original), _) => {
                preset(LawSpec::DoubleLoop(DoubleLoopGains::SEED000_ORIGINAL))
            }
            (Some(GainsPreset::Seed000Optimized), _) => {
                preset(LawSpec::DoubleLoop(DoubleLoopGains::SEED000_OPTIMIZED))
            }
            (None, Some(path)) => {
                let (text, origin) = self.read_file("controller.file", base, path, read)?;
                let file = ControllerFile::from_toml(&text, &origin)?;
                Ok((self.file_law(&file)?, "controller.file"))
            }
            (None, None) => Ok((default.clone(), "controller")),
        }
    }

    /// The law of a (validated) controller file.
    fn file_law(&self, file: &ControllerFile) -> Result<LawSpec, ConfigError> {
        let missing = |what: &str| self.locate(FieldError::new("controller.file", what));
        match file.law {
            LawKind::WeightedStateFeedback => {
                let (gain, alpha) = file
                    .module_gain()
                    .ok_or_else(|| missing("the weighted law needs alpha and gain"))?;
                Ok(LawSpec::Weighted { gain, alpha })
            }
            LawKind::DoubleLoop => file
                .gains
                .map(LawSpec::DoubleLoop)
                .ok_or_else(|| missing("the double loop needs gains")),
        }
    }

    fn apply_chopper(&self, s: &Scenario, setup: &mut Setup) {
        if let Some(u) = s.chopper.dc_voltage {
            setup.vehicle.dc_voltage = u;
        }
        setup.chopper = match s.chopper.model {
            ChopperKind::Averaged => ChopperModel::Averaged,
            ChopperKind::Pwm => ChopperModel::Pwm {
                carrier_frequency: s.chopper.carrier_frequency.unwrap_or(1e4),
            },
        };
    }

    fn faults(&self, s: &Scenario, v: &Vehicle) -> Result<Vec<ScheduledFault>, ConfigError> {
        let mut out = Vec::new();
        for (k, f) in s.faults.iter().enumerate() {
            let module = self
                .fault_module(s, f, v)
                .map_err(|e| self.locate(e.within(&format!("faults[{k}]"))))?;
            let kind = fault_kind(f);
            let seed = f.seed.unwrap_or(1 + k as u64);
            match (f.magnet, f.mode) {
                (Some(m), _) => out.push(ScheduledFault {
                    time: f.time,
                    module,
                    magnet: m - 1,
                    kind,
                    seed,
                }),
                (None, Some(mode)) => out.extend(ScheduledFault::mode(f.time, module, mode, kind)),
                (None, None) => {}
            }
        }
        Ok(out)
    }

    fn fault_module(&self, s: &Scenario, f: &FaultEntry, v: &Vehicle) -> Result<usize, FieldError> {
        if s.vehicle.kind != VehicleKind::Vehicle {
            return Ok(0);
        }
        let bogies = v.carriers.len() / 2;
        let missing = |field| FieldError::new(field, "missing");
        let bogie = f.bogie.ok_or_else(|| missing("bogie"))?;
        if bogie >= bogies {
            return Err(FieldError::new(
                "bogie",
                format!(
                    "unknown bogie {bogie}: the vehicle has bogies 0..={}",
                    bogies - 1
                ),
            ));
        }
        let side = f.side.ok_or_else(|| missing("side"))?;
        v.carriers
            .iter()
            .position(|c| c.info.bogie == bogie && c.info.side == side)
            .ok_or_else(|| FieldError::new("side", "no such module"))
    }
}

fn fault_kind(f: &FaultEntry) -> FaultKind {
    match f.kind.unwrap_or(FaultKindName::SwitchOpen) {
        FaultKindName::MagnetOpen => FaultKind::MagnetOpen,
        FaultKindName::GateDriveLoss => FaultKind::GateDriveLoss,
        FaultKindName::SwitchOpen => FaultKind::SwitchOpen,
        FaultKindName::SwitchShort => FaultKind::SwitchShort,
        FaultKindName::BridgeShort => FaultKind::BridgeShort,
        FaultKindName::ChopperOff | FaultKindName::ChopperStuckOn => {
            unreachable!("renamed kinds are rejected by validation")
        }
        FaultKindName::ChopperGainLoss => FaultKind::ChopperGainLoss {
            fraction: f.fraction.unwrap_or(1.0),
        },
        FaultKindName::SensorStuck => FaultKind::SensorStuck,
        FaultKindName::SensorNoise => FaultKind::SensorNoise {
            std_dev: f.std_dev.unwrap_or(0.0),
        },
    }
}

/// The stretch of track `[rear, front]` the vehicle covers at t = 0 (m).
fn vehicle_extent(v: &Vehicle) -> (f64, f64) {
    let front = v
        .carriers
        .iter()
        .map(|c| c.centre[0] + c.half_extents[0])
        .fold(f64::MIN, f64::max);
    let rear = v
        .carriers
        .iter()
        .map(|c| c.centre[0] - c.half_extents[0])
        .fold(f64::MAX, f64::min);
    (rear, front)
}

/// Where a sine or random profile begins: given, or just ahead of the vehicle.
fn profile_start(t: &TrackSection, v: &Vehicle) -> f64 {
    t.start.unwrap_or(vehicle_extent(v).1 + 0.5)
}

/// A flat, step or sine profile (a random one is [`random_spec`]'s).
fn analytic_profile(s: &Scenario, v: &Vehicle) -> Profile {
    let t = &s.track;
    let start = profile_start(t, v);
    match t.profile {
        ProfileKind::Flat => Profile::Flat,
        ProfileKind::Random => unreachable!("a random profile is synthesized from random_spec"),
        ProfileKind::Step => Profile::Step {
            at: t.at.unwrap_or(0.0),
            height: t.height.unwrap_or(0.0),
            length: t.length.unwrap_or(Profile::STEP_LENGTH),
        },
        ProfileKind::Sine => Profile::Sine {
            amplitude: t.amplitude.unwrap_or(0.0),
            wavelength: t.wavelength.unwrap_or(1.0),
            start,
        },
    }
}

/// A random profile's synthesis and the stretch `[lo, hi]` it covers (all
/// the vehicle passes over), or `None` for the other profiles.
fn random_spec(s: &Scenario, v: &Vehicle) -> Option<(RandomSpec, f64, f64)> {
    let t = &s.track;
    if t.profile != ProfileKind::Random {
        return None;
    }
    let (rear, front) = vehicle_extent(v);
    let start = profile_start(t, v);
    let d = Psd::default();
    let spec = RandomSpec {
        psd: Psd {
            a_v: t.a_v.unwrap_or(d.a_v),
            omega_c: t.omega_c.unwrap_or(d.omega_c),
            omega_r: t.omega_r.unwrap_or(d.omega_r),
        },
        wavelength_min: t.wavelength_min.unwrap_or(RandomSpec::WAVELENGTH_MIN),
        wavelength_max: t.wavelength_max.unwrap_or(RandomSpec::WAVELENGTH_MAX),
        components: t.components.unwrap_or(RandomSpec::COMPONENTS),
        seed: t.seed.unwrap_or(RandomSpec::RNG_SEED),
        start,
        taper: t.taper.unwrap_or(RandomSpec::TAPER),
    };
    Some((spec, rear - 1.0, front + t.speed * s.duration + 1.0))
}

/// Every magnet can carry its share of its carrier's load at the nominal
/// gap below saturation: otherwise there is no levitation current (and no
/// equilibrium to linearize, which the step check needs).
fn check_lift(v: &crate::vehicle::Vehicle) -> Result<(), FieldError> {
    let gap = maglev_model::Gap::from_m(v.nominal_gap);
    let magnet = &v.coil.magnet;
    for (c, carrier) in v.carriers.iter().enumerate() {
        let share = v.carrier_load(c) / carrier.magnet_x.len() as f64;
        if !magnet.current_for(share, gap).is_finite() {
            return Err(FieldError::new(
                "params",
                format!(
                    "carrier {c}: each magnet must carry {share:.0} N, but saturation limits \
                     a magnet to {:.0} N: enlarge pole_area or saturation_flux_density, or \
                     lighten the masses",
                    magnet.saturation_force
                ),
            ));
        }
    }
    Ok(())
}

/// The electrical step against the current loop: `dt ≤ (L/R)/10` and
/// `dt · |fastest closed-loop pole| ≤ 0.25`.
fn check_step(setup: &Setup) -> Result<(), FieldError> {
    let dt = setup.steps.dt;
    let tau = setup.coil_time_constant();
    if dt > tau / MIN_STEPS_PER_TIME_CONSTANT {
        return Err(FieldError::new(
            "dt",
            format!("step {dt} s is too large for the current loop: it must be at most L/R/10 = {:.3e} s", tau / 10.0),
        ));
    }
    if let Some(w) = setup.fastest_pole() {
        if dt * w > MAX_STEP_POLE {
            return Err(FieldError::new(
                "dt",
                format!(
                    "step {dt} s is too large for the current loop: dt·|pole| = {:.3} for its fastest closed-loop pole at {w:.0} rad/s, at most {MAX_STEP_POLE} (dt ≤ {:.2e} s)",
                    dt * w,
                    MAX_STEP_POLE / w
                ),
            ));
        }
    }
    Ok(())
}

/// Track features against the rapier step: the rail under a magnet is
/// interpolated across each step from its ends (see `sim`), so the shortest
/// feature must span [`MIN_STEPS_PER_FEATURE`] steps of travel.
fn check_track(s: &Scenario) -> Result<(), FieldError> {
    let t = &s.track;
    let travel = t.speed * s.mechanical_dt();
    let (field, feature) = match t.profile {
        ProfileKind::Flat => return Ok(()),
        ProfileKind::Step => ("length", t.length.unwrap_or(Profile::STEP_LENGTH)),
        ProfileKind::Sine => ("wavelength", t.wavelength.unwrap_or(f64::INFINITY)),
        ProfileKind::Random => (
            "wavelength_min",
            t.wavelength_min.unwrap_or(RandomSpec::WAVELENGTH_MIN),
        ),
    };
    if feature < MIN_STEPS_PER_FEATURE * travel {
        return Err(FieldError::new(
            field,
            format!(
                "{feature} m passes in less than {MIN_STEPS_PER_FEATURE} rapier steps at {} m/s ({travel} m a step): shorten mechanical_dt or lengthen the feature",
                t.speed
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = "name = \"m\"\nduration = 0.5\n\n[vehicle]\nkind = \"module\"\n";

    fn err(text: &str) -> ConfigError {
        ScenarioFile::parse(text, "s.toml").unwrap_err()
    }

    #[test]
    fn minimal_module_resolves_to_the_seed_law() {
        let f = ScenarioFile::parse(MINIMAL, "s.toml").unwrap();
        let setup = f
            .resolve(
                Path::new("."),
                &Overrides::default(),
                &mut |_| unreachable!(),
            )
            .unwrap();
        assert!(matches!(setup.law, LawSpec::Weighted { .. }));
        assert_eq!(setup.steps.substeps(), 10);
    }

    #[test]
    fn fault_errors_name_their_line() {
        let text = format!("{MINIMAL}\n[[faults]]\ntime = 0.1\nmagnet = 1\nkind = \"switch_open\"\n\n[[faults]]\ntime = 0.2\nmagnet = 5\nkind = \"switch_open\"\n");
        let e = err(&text);
        assert_eq!(e.field, "faults[1].magnet");
        assert_eq!(e.line, Some(14), "{e}");
        assert!(
            e.to_string()
                .starts_with("s.toml:14: field `faults[1].magnet`: unknown magnet 5"),
            "{e}"
        );
    }

    #[test]
    fn fault_after_the_end_is_rejected() {
        let text = format!("{MINIMAL}\n[[faults]]\ntime = 0.6\nmode = 9\n");
        let e = err(&text);
        assert_eq!(
            (e.field.as_str(), e.line),
            ("faults[0].time", Some(8)),
            "{e}"
        );
    }

    #[test]
    fn a_vehicle_fault_names_its_module() {
        let vehicle = MINIMAL.replace("\"module\"", "\"vehicle\"");
        let text = format!(
            "{vehicle}\n[[faults]]\ntime = 0.1\nbogie = 1\nmagnet = 2\nkind = \"magnet_open\"\n"
        );
        let e = err(&text);
        assert_eq!(
            (e.field.as_str(), e.line),
            ("faults[0].side", Some(7)),
            "{e}"
        );
        let f = ScenarioFile::parse(
            &text.replace("bogie = 1", "bogie = 1\nside = \"right\""),
            "s.toml",
        )
        .unwrap();
        let setup = f
            .resolve(
                Path::new("."),
                &Overrides::default(),
                &mut |_| unreachable!(),
            )
            .unwrap();
        let module = &setup.vehicle.carriers[setup.faults[0].module].info;
        assert_eq!((module.bogie, module.side), (1, Side::Right));
    }

    #[test]
    fn the_cost_is_checked_before_the_track_is_synthesized() {
        // 2e6 points of 10⁴ sinusoids: 2e10 terms, minutes of synthesis.
        let text = MINIMAL.replace("duration = 0.5", "duration = 1000.0")
            + "[track]\nprofile = \"random\"\nspeed = 0.5\nwavelength_min = 0.01\ncomponents = 10000\n";
        let f = ScenarioFile::parse(&text, "s.toml").unwrap();
        let start = std::time::Instant::now();
        let e = f
            .resolve(
                Path::new("."),
                &Overrides::default(),
                &mut |_| unreachable!(),
            )
            .unwrap_err();
        assert!(start.elapsed().as_secs_f64() < 1.0);
        assert_eq!(
            (e.field.as_str(), e.line),
            ("track.wavelength_min", Some(9)),
            "{e}"
        );
        assert!(e.reason.contains("--max-steps"), "{e}");
        // With the steps unlimited, the table's memory is refused instead.
        let cost = {
            let limits = Limits {
                max_steps: u64::MAX,
                max_bytes: 0,
            };
            let e = f
                .resolve(
                    Path::new("."),
                    &Overrides {
                        limits,
                        ..Overrides::default()
                    },
                    &mut |_| unreachable!(),
                )
                .unwrap_err();
            e.reason
        };
        assert!(cost.contains("--max-memory"), "{cost}");
    }

    #[test]
    fn too_large_a_step_is_rejected_against_the_closed_loop_pole() {
        let text = MINIMAL.replace(
            "duration = 0.5",
            "duration = 0.5\ndt = 1e-3\nmechanical_dt = 1e-3\n[controller]\nrate = 1000.0\n",
        );
        let f = ScenarioFile::parse(&text, "s.toml").unwrap();
        let e = f
            .resolve(
                Path::new("."),
                &Overrides::default(),
                &mut |_| unreachable!(),
            )
            .unwrap_err();
        assert_eq!((e.field.as_str(), e.line), ("dt", Some(3)), "{e}");
        assert!(e.reason.contains("too large for the current loop"), "{e}");
    }
}
