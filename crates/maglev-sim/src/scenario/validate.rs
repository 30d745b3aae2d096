//! The checks of parsing: every value against its range and what the
//! other fields allow, before anything is loaded or allocated.

use super::schema::*;
use crate::track::{Profile, Psd, RandomSpec};
use maglev_model::config::{FieldError, Range, Validate};
use maglev_model::contact::NOMINAL_GAP;
use maglev_model::Gap;

/// Whether `a` is a whole multiple of `b` (to 1e-6 of a step).
fn multiple_of(a: f64, b: f64) -> bool {
    let k = a / b;
    k >= 1.0 - 1e-6 && (k - k.round()).abs() < 1e-6
}

impl Validate for Scenario {
    fn validate(&self) -> Result<(), FieldError> {
        DURATION.check("duration", self.duration.s())?;
        STEP.check("dt", self.dt.s())?;
        let mech = self.mechanical_dt().s();
        STEP.check("mechanical_dt", mech)?;
        if !multiple_of(mech, self.dt.s()) {
            return Err(FieldError::new(
                "mechanical_dt",
                format!(
                    "must be a whole multiple of dt ({} s), got {mech} s",
                    self.dt.s()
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
            Range::positive(1.0 / self.dt.s(), "Hz (one sample per step dt)")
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
            CURRENT.check("initial_current", i.a())?;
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
            if !multiple_of(1.0 / rate, self.dt.s()) {
                return Err(FieldError::new(
                    "rate",
                    format!(
                        "the sample period 1/{rate} s must be a whole multiple of dt ({} s)",
                        self.dt.s()
                    ),
                ));
            }
        } else if !multiple_of(1e-4, self.dt.s()) {
            return Err(FieldError::new(
                "rate",
                format!(
                    "the default 10 kHz needs dt to divide 0.1 ms, got dt = {} s: give a rate",
                    self.dt.s()
                ),
            ));
        }
        if let Some(g) = c.gap_reference {
            NOMINAL_GAP.check("gap_reference", g.m())?;
        }
        if let Some(r) = c.reference_ramp {
            RAMP.check("reference_ramp", r.s())?;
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
            if f * self.dt.s() > MAX_CARRIER_PERIODS_PER_STEP {
                return Err(FieldError::new(
                    "carrier_frequency",
                    format!(
                        "{f} Hz is {} carrier periods per step dt = {} s, at most {MAX_CARRIER_PERIODS_PER_STEP} (each is walked edge by edge): lower it or dt",
                        f * self.dt.s(),
                        self.dt.s()
                    ),
                ));
            }
        }
        if let Some(u) = c.dc_voltage {
            DC_VOLTAGE.check("dc_voltage", u.v())?;
        }
        Ok(())
    }

    fn validate_fault(&self, f: &FaultEntry) -> Result<(), FieldError> {
        let time = f.time.s();
        Range::NON_NEGATIVE.check("time", time)?;
        if time > self.duration.s() {
            return Err(FieldError::new(
                "time",
                format!(
                    "fault at {} s is after the end of the run ({} s)",
                    time,
                    self.duration.s()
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
    needs(
        "std_dev",
        f.std_dev.map(Gap::m),
        kind == FaultKindName::SensorNoise,
    )?;
    if let Some(x) = f.fraction {
        FRACTION.check("fraction", x)?;
    }
    if let Some(s) = f.std_dev {
        NOISE.check("std_dev", s.m())?;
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
            ("seed", self.rng_seed.is_some()),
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
