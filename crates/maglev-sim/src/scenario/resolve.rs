//! Resolution into a [`Setup`]: the command-line overrides, the files the
//! scenario names, the vehicle, law, chopper and faults, the checks that
//! need them and the cost, and last the track (a random one is synthesized
//! only once its cost is known to be within the limits).

use super::checks::{check_lift, check_step, check_track};
use super::file::ScenarioFile;
use super::profile::{analytic_profile, random_spec};
use super::schema::*;
use crate::control::LawSpec;
use crate::cost::{Limits, RunCost};
use crate::fault::ScheduledFault;
use crate::setup::{ChopperModel, Initial, Setup, Steps};
use crate::track::{Profile, Table, Track};
use crate::vehicle::{CarModel, Vehicle};
use maglev_control::chopper::FaultKind;
use maglev_control::double_loop::DoubleLoopGains;
use maglev_control::file::{ControllerFile, LawKind};
use maglev_control::seed001;
use maglev_model::config::{ConfigError, FieldError, Validate};
use maglev_model::{Current, Gap, ModuleParams, PointParams, Time};
use std::path::Path;

/// Command-line overrides of a scenario's steps, and the limits its cost is
/// checked against. A shorter duration drops the faults after it; a new
/// step is checked like the file's.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Overrides {
    pub duration: Option<Time>,
    /// A new electrical step; the mechanical step keeps its multiple of it.
    pub dt: Option<Time>,
    pub limits: Limits,
}

impl ScenarioFile {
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
            DURATION.check("duration", d.s()).map_err(|e| {
                self.locate(FieldError::new(
                    "duration",
                    format!("--duration {}: {}", d.s(), e.reason),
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
                current: v.initial_current.map_or(0.0, Current::a),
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
                        "must be below the skid gap ({} m), got {} m",
                        setup.vehicle.skid_gap.m(),
                        g.m()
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
            let rng_seed = f.rng_seed.unwrap_or(1 + k as u64);
            match (f.magnet, f.mode) {
                (Some(m), _) => out.push(ScheduledFault {
                    time: f.time,
                    module,
                    magnet: m - 1,
                    kind,
                    rng_seed,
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
            std_dev: f.std_dev.unwrap_or(Gap::ZERO),
        },
    }
}
