//! A run, fully resolved: what the scenario file says, with the parameter
//! sets loaded and the defaults filled in. Tests build one directly.

use crate::control::{Controller, LawSpec};
use crate::fault::ScheduledFault;
use crate::recorder::{BodyInfo, BodyKind, Layout};
use crate::track::Track;
use crate::vehicle::{CarModel, Vehicle, MAGNET_HALF_HEIGHT};
use maglev_control::double_loop::DoubleLoopGains;
use maglev_control::{linear, seed001, FaultMode};
use maglev_model::module::ModuleModel;
use maglev_model::point::PointModel;
use maglev_model::{Gap, ModuleParams, PointParams, Time};
use nalgebra::DMatrix;

/// How the choppers turn commands into voltages.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ChopperModel {
    /// `clamp(u, −U_dc, U_dc)` over each step.
    Averaged,
    /// Three-level PWM against a triangle carrier (`maglev_control::pwm`).
    Pwm { carrier_frequency: f64 },
}

/// Where the run starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Initial {
    /// At the nominal gap with the currents that hold it.
    Levitated,
    /// Resting on the skids with this current in every coil (A).
    OnSkids { current: f64 },
}

/// The steps of the time loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Steps {
    /// Electrical step `h`: currents, choppers, sensors, forces.
    pub dt: Time,
    /// Rapier's step `H`, a whole multiple of `dt`.
    pub mechanical_dt: Time,
    /// Simulated time.
    pub duration: Time,
}

impl Steps {
    /// Default: `h` = 0.1 ms (the 10 kHz of docs/simulation.md), `H` = 1 ms.
    pub const DEFAULT: Steps = Steps {
        dt: Time::from_s(1e-4),
        mechanical_dt: Time::from_s(1e-3),
        duration: Time::from_s(1.0),
    };

    /// Electrical steps per mechanical step.
    pub fn substeps(&self) -> usize {
        (self.mechanical_dt / self.dt).round().max(1.0) as usize
    }

    /// The same run at `1/k` of both steps.
    pub fn refined(&self, k: f64) -> Steps {
        Steps {
            dt: self.dt / k,
            mechanical_dt: self.mechanical_dt / k,
            duration: self.duration,
        }
    }
}

/// Everything a [`crate::sim::Simulation`] needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    pub name: String,
    /// The scenario file's text, for the recorders.
    pub scenario_text: Option<String>,
    pub vehicle: Vehicle,
    /// The reduced module model: the weighted law's operating point.
    pub module_model: Option<ModuleModel>,
    pub law: LawSpec,
    /// Controller sample rate (Hz), zero-order hold between samples.
    pub control_rate: f64,
    /// Gap the controllers regulate to.
    pub gap_reference: Gap,
    /// Time over which the reference ramps from the starting gap; 0 is a step.
    pub reference_ramp: Time,
    pub chopper: ChopperModel,
    pub track: Track,
    pub faults: Vec<ScheduledFault>,
    pub initial: Initial,
    pub steps: Steps,
    /// Rapier's solver substeps (contacts only; see `world`).
    pub solver_substeps: usize,
}

impl Setup {
    fn base(name: &str, vehicle: Vehicle, module_model: Option<ModuleModel>, law: LawSpec) -> Self {
        Self {
            name: name.to_owned(),
            scenario_text: None,
            gap_reference: vehicle.nominal_gap,
            vehicle,
            module_model,
            law,
            control_rate: 1e4,
            reference_ramp: Time::ZERO,
            chopper: ChopperModel::Averaged,
            track: Track::flat(),
            faults: Vec::new(),
            initial: Initial::Levitated,
            steps: Steps::DEFAULT,
            solver_substeps: 4,
        }
    }

    /// A single point under seed 000's original double loop.
    pub fn point(p: &PointParams) -> Self {
        Self::base(
            &p.name,
            Vehicle::point(p),
            None,
            LawSpec::DoubleLoop(DoubleLoopGains::SEED000_ORIGINAL),
        )
    }

    /// One module under seed 001's weighted law.
    pub fn module(p: &ModuleParams, car: CarModel) -> Self {
        Self::base(
            &p.name,
            Vehicle::module(p, car),
            Some(ModuleModel::new(p)),
            seed001_law(p),
        )
    }

    /// The 20-point vehicle under seed 001's weighted law on every module.
    pub fn train(p: &ModuleParams) -> Self {
        Self::base(
            &p.name,
            Vehicle::train(p),
            Some(ModuleModel::new(p)),
            seed001_law(p),
        )
    }

    /// Adds the faults of mode `mode` on module `module` at `time`.
    pub fn with_mode(
        mut self,
        time: f64,
        module: usize,
        mode: FaultMode,
        kind: maglev_control::chopper::FaultKind,
    ) -> Self {
        self.faults
            .extend(ScheduledFault::mode(Time::from_s(time), module, mode, kind));
        self
    }

    /// What the recorders are told before the first sample: modules,
    /// bodies (the track, the car body, then each beam and its magnets, the
    /// order of [`crate::recorder::Sample::bodies`]), springs, steps.
    pub fn layout(&self) -> Layout {
        let setup = self;
        let v = &setup.vehicle;
        let mut bodies = vec![BodyInfo {
            name: "track".into(),
            kind: BodyKind::Track,
            half_extents: track_half_extents(v),
        }];
        if let Some(car) = &v.car {
            bodies.push(BodyInfo {
                name: "car body".into(),
                kind: BodyKind::CarBody,
                half_extents: car.half_extents,
            });
        }
        for (i, c) in v.carriers.iter().enumerate() {
            bodies.push(BodyInfo {
                name: format!("beam b{}_{}", c.info.bogie, c.info.side),
                kind: BodyKind::Beam(i),
                half_extents: c.half_extents,
            });
            let hx = c.magnet_half_length();
            for k in 0..c.magnet_x.len() {
                bodies.push(BodyInfo {
                    name: format!("magnet b{}_{} m{}", c.info.bogie, c.info.side, k + 1),
                    kind: BodyKind::Magnet(i, k),
                    half_extents: [hx, 0.1, MAGNET_HALF_HEIGHT],
                });
            }
        }
        Layout {
            name: setup.name.clone(),
            scenario_text: setup.scenario_text.clone(),
            modules: v.carriers.iter().map(|c| c.info.clone()).collect(),
            bodies,
            springs: v.springs.len(),
            dt: setup.steps.dt,
            duration: setup.steps.duration,
        }
    }

    /// One controller per carrier, or why the law does not fit the
    /// vehicle; the weighted law regulates to the module's balanced
    /// operating point at the nominal gap.
    pub fn controllers(&self) -> Result<Vec<Controller>, String> {
        let model = self
            .module_model
            .as_ref()
            .map(|m| (m, m.balanced_point(m.nominal_gap, m.nominal_gap)));
        self.vehicle
            .carriers
            .iter()
            .map(|c| Controller::new(&self.law, c, model.as_ref().map(|(m, op)| (*m, op))))
            .collect()
    }

    /// The controllers' gap reference (m) at time `t` (s).
    pub fn reference_at(&self, t: f64) -> f64 {
        let start = match self.initial {
            Initial::Levitated => self.vehicle.nominal_gap.m(),
            Initial::OnSkids { .. } => self.vehicle.skid_gap.m(),
        };
        let (reference, ramp) = (self.gap_reference.m(), self.reference_ramp.s());
        if ramp <= 0.0 || t >= ramp {
            reference
        } else {
            start + (reference - start) * t / ramp
        }
    }

    /// Electrical steps per controller sample (the law holds its output
    /// in between).
    pub fn control_steps(&self) -> u64 {
        let steps = 1.0 / (self.control_rate * self.steps.dt.s());
        steps.round().max(1.0) as u64
    }

    /// The coil time constant `L/R` at the nominal gap (s).
    pub fn coil_time_constant(&self) -> f64 {
        let m = &self.vehicle.coil.magnet;
        m.inductance(self.vehicle.nominal_gap) / m.resistance
    }

    /// The magnitude of the fastest pole (rad/s) of the healthy closed loop
    /// linearized at the nominal gap (continuous controller), or `None` when
    /// the law does not fit the vehicle or the loop is not finite (a magnet
    /// that cannot carry its load; `resolve` refuses that first).
    pub fn fastest_pole(&self) -> Option<f64> {
        let cl = match (&self.law, &self.module_model) {
            (LawSpec::Weighted { gain, alpha }, Some(model)) => {
                let op = model.balanced_point(model.nominal_gap, model.nominal_gap);
                let (a, b) = model.linearize(&op);
                let cl = linear::closed_loop(&a, &b, FaultMode::HEALTHY, *alpha, gain);
                DMatrix::from_fn(8, 8, |r, c| cl[(r, c)])
            }
            (LawSpec::DoubleLoop(g), Some(model)) => module_double_loop(model, g),
            (LawSpec::DoubleLoop(g), None) => point_double_loop(&self.vehicle, g),
            (LawSpec::Weighted { .. }, None) => return None,
        };
        // nalgebra's eigenvalue iteration need not end on a non-finite matrix.
        if !cl.iter().all(|x| x.is_finite()) {
            return None;
        }
        cl.complex_eigenvalues()
            .iter()
            .map(|l| l.norm())
            .reduce(f64::max)
    }
}

fn track_half_extents(v: &Vehicle) -> [f64; 3] {
    let hx = v
        .carriers
        .iter()
        .map(|c| c.centre[0].abs() + c.half_extents[0])
        .fold(0.0, f64::max)
        + 2.0;
    let hy = v
        .carriers
        .iter()
        .map(|c| c.centre[1].abs())
        .fold(0.0, f64::max)
        + 0.3;
    [hx, hy, 0.05]
}

fn seed001_law(p: &ModuleParams) -> LawSpec {
    LawSpec::Weighted {
        gain: seed001::k_prime(),
        alpha: p.chopper.gain,
    }
}

/// `[Δz, Δż, Δi, ∫Δz]` under `Δv = kp Δz + kd Δż + kI ∫Δz − kc Δi`.
fn point_double_loop(v: &Vehicle, g: &DoubleLoopGains) -> DMatrix<f64> {
    let c = &v.carriers[0];
    let params = PointParams {
        name: String::new(),
        mass: c.mass,
        magnet: maglev_model::params::MagnetSpec {
            turns: None,
            pole_area: None,
            force_constant: Some(v.coil.magnet.force_constant),
            resistance: v.coil.magnet.resistance,
            saturation_flux_density: None,
        },
        nominal_gap: v.nominal_gap,
        nominal_current: None,
        skid_gap: v.skid_gap,
        dc_voltage: v.dc_voltage,
        trip_current: None,
        trip_delay: None,
        current_limit: None,
    };
    // The vehicle's own magnet, saturation included.
    let mut model = PointModel::new(&params);
    model.magnet = v.coil.magnet;
    model.nominal_current = maglev_model::Current::from_a(
        model
            .magnet
            .current_for(c.mass * maglev_model::G, model.nominal_gap),
    );
    let (a, b) = model.linearize();
    let mut cl = DMatrix::zeros(4, 4);
    for r in 0..3 {
        for col in 0..3 {
            cl[(r, col)] = a[(r, col)];
        }
        cl[(r, 0)] += b[r] * g.kp;
        cl[(r, 1)] += b[r] * g.kd;
        cl[(r, 2)] -= b[r] * g.kc;
        cl[(r, 3)] = b[r] * g.ki;
    }
    cl[(3, 0)] = 1.0;
    cl
}

/// The module's 8 states and one integrator per end under a double loop per
/// magnet, each fed its end's gap.
fn module_double_loop(model: &ModuleModel, g: &DoubleLoopGains) -> DMatrix<f64> {
    let op = model.balanced_point(model.nominal_gap, model.nominal_gap);
    let (a, b) = model.linearize(&op);
    let mut cl = DMatrix::zeros(10, 10);
    for r in 0..8 {
        for c in 0..8 {
            cl[(r, c)] = a[(r, c)];
        }
    }
    for j in 0..4 {
        let end = usize::from(j >= 2);
        for r in 0..8 {
            let bj = b[(r, j)];
            cl[(r, end)] += bj * g.kp;
            cl[(r, 2 + end)] += bj * g.kd;
            cl[(r, 4 + j)] -= bj * g.kc;
            cl[(r, 8 + end)] += bj * g.ki;
        }
    }
    cl[(8, 0)] = 1.0;
    cl[(9, 1)] = 1.0;
    cl
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_loop_poles_are_those_the_step_limit_is_checked_against() {
        let s = Setup::module(&ModuleParams::cms3(), CarModel::Load);
        let w = s.fastest_pole().unwrap();
        // The weighted loop's fastest poles are near 500..620 rad/s (brief).
        assert!(w > 400.0 && w < 800.0, "{w}");
        let p = Setup::point(&PointParams::nudt());
        assert!(p.fastest_pole().unwrap() > 100.0);
        // L/R at 8 mm: 2C/(a R) = 0.347 s for CMS-3.
        assert!(
            (s.coil_time_constant() - 0.3464).abs() < 1e-3,
            "{}",
            s.coil_time_constant()
        );
    }
}
