//! What is simulated, before it becomes rapier bodies: carriers (module beams
//! or a single suspension point) with their magnets, sensors and skids, the
//! car body, the air springs between them, and the equilibrium they start in.
//!
//! Frame: `x` along the track (direction of travel), `y` to the left, `z` up.
//! The rail underside of a flat track is the plane `z = 0`; a carrier's
//! origin is its centre of mass on the plane of its pole faces, so a magnet
//! at gap `a` has its pole face at `z = −a`.

use crate::coil::Coil;
use crate::recorder::{ModuleInfo, Side};
use maglev_control::chopper::Protection;
use maglev_model::contact::ContactLaw;
use maglev_model::{Force, Gap, ModuleParams, PointParams, Voltage, G};

/// How a lone module carries its car-body share.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CarModel {
    /// A rigid body of mass `M_C` on the two air springs
    /// (`ModuleModel::derivative_with_car`).
    Body,
    /// A constant load `M_C g / 2` at each module end (the seed's model,
    /// `ModuleModel::derivative`).
    Load,
}

/// One group of magnets under one controller channel: a module end or a
/// single point. Its gap sensor sits at one of its magnets.
#[derive(Debug, Clone, PartialEq)]
pub struct SuspensionPoint {
    /// Local indices of the magnets of the point.
    pub magnets: std::ops::Range<usize>,
    /// Local index of the magnet carrying the gap sensor.
    pub sensor: usize,
    /// Short name for tables: `b0_left_end1`, `point`.
    pub name: String,
}

/// A rigid body carrying magnets: a module beam or a point's lumped mass.
#[derive(Debug, Clone, PartialEq)]
pub struct Carrier {
    pub info: ModuleInfo,
    /// Centre of mass at rest in levitation (m, world).
    pub centre: [f64; 3],
    pub mass: f64,
    /// Principal inertia about x (roll), y (pitch), z (yaw) (kg·m²).
    pub inertia: [f64; 3],
    /// Whether the carrier pitches (a module) or only heaves (a point).
    pub pitches: bool,
    /// Magnet positions along the carrier (m, local x).
    pub magnet_x: Vec<f64>,
    /// Landing-skid positions along the carrier (m, local x).
    pub skid_x: Vec<f64>,
    pub points: Vec<SuspensionPoint>,
    /// Drawn box of the carrier (m).
    pub half_extents: [f64; 3],
}

impl Carrier {
    /// Half length of a magnet's box along the carrier (m): 90 % of the
    /// magnet spacing, 0.25 m for a lone magnet.
    pub fn magnet_half_length(&self) -> f64 {
        let pitch = self
            .magnet_x
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        if pitch.is_finite() {
            0.45 * pitch
        } else {
            0.25
        }
    }
}

/// The car body (a whole vehicle's, or one module's share).
#[derive(Debug, Clone, PartialEq)]
pub struct CarBody {
    /// The body's origin at rest (m, world): the centre of its drawn box.
    pub centre: [f64; 3],
    /// Its centre of mass relative to the origin (m, body frame).
    pub com: [f64; 3],
    pub mass: f64,
    /// Principal inertia about x, y, z (kg·m²).
    pub inertia: [f64; 3],
    pub rolls: bool,
    pub half_extents: [f64; 3],
}

/// An air spring between a carrier point and the car body, acting
/// vertically; its natural length carries `preload` at the start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirSpring {
    pub carrier: usize,
    /// Attachment on the carrier (m, carrier-local).
    pub at: [f64; 3],
    /// Attachment on the car body (m, car-local).
    pub car_at: [f64; 3],
    /// Static load carried at the starting configuration.
    pub preload: Force,
    pub stiffness: f64,
    pub damping: f64,
}

impl AirSpring {
    /// The force (N, pushing the carrier down and the car up) at
    /// `compression` (m, the carrier point risen relative to the car point
    /// since the start) and its rate (m/s): linear about the preload.
    pub fn force(&self, compression: f64, rate: f64) -> f64 {
        self.preload.n() + self.stiffness * compression + self.damping * rate
    }
}

/// A constant downward force on a carrier (the car share as a load).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndLoad {
    pub carrier: usize,
    pub at: [f64; 3],
    /// The downward force.
    pub force: Force,
}

/// The whole suspended system.
#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle {
    pub carriers: Vec<Carrier>,
    pub car: Option<CarBody>,
    pub springs: Vec<AirSpring>,
    pub loads: Vec<EndLoad>,
    /// The magnets' circuit (identical for every magnet of a vehicle).
    pub coil: Coil,
    pub nominal_gap: Gap,
    pub skid_gap: Gap,
    /// DC-link voltage of every chopper.
    pub dc_voltage: Voltage,
    /// Every chopper's over-current protection and current limit.
    pub protection: Protection,
}

/// Magnet box half height (m): the pole face is its top.
pub const MAGNET_HALF_HEIGHT: f64 = 0.05;
/// Depth of a skid's sole below the pole-face plane (m).
pub const SKID_DEPTH: f64 = 0.3;
/// Height of the car body's centre above the pole faces (m).
const CAR_HEIGHT: f64 = 1.2;

impl Vehicle {
    /// A single suspension point (seed 000): one magnet on a lumped mass that
    /// only heaves, a skid under it.
    pub fn point(p: &PointParams) -> Self {
        let a0 = p.nominal_gap.m();
        let carrier = Carrier {
            info: ModuleInfo {
                bogie: 0,
                side: Side::Left,
                magnets: 1,
                magnet_x: vec![0.0],
            },
            centre: [0.0, 0.0, -a0],
            mass: p.mass,
            inertia: [p.mass * 0.1; 3],
            pitches: false,
            magnet_x: vec![0.0],
            skid_x: vec![0.0],
            points: vec![SuspensionPoint {
                magnets: 0..1,
                sensor: 0,
                name: "point".into(),
            }],
            half_extents: [0.3, 0.15, 0.1],
        };
        Self {
            carriers: vec![carrier],
            car: None,
            springs: Vec::new(),
            loads: Vec::new(),
            coil: Coil {
                magnet: p.magnet(),
                contact: ContactLaw::for_mass(p.mass, p.skid_gap),
            },
            nominal_gap: p.nominal_gap,
            skid_gap: p.skid_gap,
            dc_voltage: p.dc_voltage,
            protection: p.protection(),
        }
    }

    /// One CMS-3 module with its car-body share as a body on two air
    /// springs or as a constant load.
    pub fn module(p: &ModuleParams, car: CarModel) -> Self {
        let mut v = Self::empty(p);
        let beam = module_carrier(p, 0, Side::Left, [0.0, 0.0]);
        let length = p.beam_length();
        match car {
            CarModel::Body => {
                let m = p.module.car_mass;
                let pitch = m * length * length / 12.0;
                // The seed's car share is a bar on the spring line: its centre of
                // mass sits at the springs' height (a centre above them would
                // add the gravity torque of a body standing on springs, which
                // the reduced model does not have).
                v.car = Some(CarBody {
                    centre: [0.0, 0.0, CAR_HEIGHT - p.module.nominal_gap.m()],
                    com: [0.0, 0.0, -CAR_HEIGHT],
                    mass: m,
                    inertia: [pitch, pitch, pitch],
                    rolls: false,
                    half_extents: [length / 2.0, 0.5, 0.3],
                });
                v.add_springs(p, 0, [0.0, 0.0], Force::from_n(p.module.car_mass * G / 2.0));
            }
            CarModel::Load => {
                for x in end_x(p) {
                    v.loads.push(EndLoad {
                        carrier: 0,
                        at: [x, 0.0, 0.0],
                        force: Force::from_n(p.module.car_mass * G / 2.0),
                    });
                }
            }
        }
        v.carriers.push(beam);
        v
    }

    /// The 20-point vehicle: bogies × (left, right) modules under one car
    /// body on two air springs per module (docs/physics.md, "The vehicle").
    pub fn train(p: &ModuleParams) -> Self {
        let mut v = Self::empty(p);
        let veh = p.vehicle();
        let n = veh.bogies;
        let car_mass = p.module.car_mass * 2.0 * n as f64;
        let length = veh.bogie_pitch * n as f64;
        v.car = Some(CarBody {
            centre: [0.0, 0.0, CAR_HEIGHT - p.module.nominal_gap.m()],
            com: [0.0; 3],
            mass: car_mass,
            inertia: [
                veh.car_roll_inertia,
                veh.car_pitch_inertia,
                veh.car_pitch_inertia,
            ],
            rolls: true,
            half_extents: [length / 2.0, veh.track_gauge / 2.0 + 0.3, 0.8],
        });
        let preload = Force::from_n(car_mass * G / (4.0 * n as f64));
        for b in 0..n {
            let x = (b as f64 - (n as f64 - 1.0) / 2.0) * veh.bogie_pitch;
            for (side, y) in [
                (Side::Left, veh.track_gauge / 2.0),
                (Side::Right, -veh.track_gauge / 2.0),
            ] {
                let c = v.carriers.len();
                v.carriers.push(module_carrier(p, b, side, [x, y]));
                v.add_springs(p, c, [x, y], preload);
            }
        }
        v
    }

    fn empty(p: &ModuleParams) -> Self {
        Self {
            carriers: Vec::new(),
            car: None,
            springs: Vec::new(),
            loads: Vec::new(),
            coil: Coil {
                magnet: p.magnet(),
                contact: ContactLaw::for_mass(p.module.beam_mass + p.module.car_mass, p.skid_gap()),
            },
            nominal_gap: p.module.nominal_gap,
            skid_gap: p.module.skid_gap,
            dc_voltage: p.chopper.dc_voltage,
            protection: p.chopper.protection(),
        }
    }

    /// Air springs at both ends of carrier `c`, whose centre is at `(x, y)`.
    fn add_springs(&mut self, p: &ModuleParams, c: usize, [x, y]: [f64; 2], preload: Force) {
        let car_z = CAR_HEIGHT - p.module.nominal_gap.m();
        let car = self.car.as_ref().map_or([0.0; 3], |c| c.centre);
        for ex in end_x(p) {
            self.springs.push(AirSpring {
                carrier: c,
                at: [ex, 0.0, 0.0],
                car_at: [
                    x + ex - car[0],
                    y - car[1],
                    -p.module.nominal_gap.m() - car_z,
                ],
                preload,
                stiffness: p.secondary.stiffness,
                damping: p.secondary.damping,
            });
        }
    }

    pub fn magnet_count(&self) -> usize {
        self.carriers.iter().map(|c| c.magnet_x.len()).sum()
    }

    /// Index of the first magnet of each carrier in the module-major list.
    pub fn magnet_offsets(&self) -> Vec<usize> {
        self.carriers
            .iter()
            .scan(0, |n, c| {
                let first = *n;
                *n += c.magnet_x.len();
                Some(first)
            })
            .collect()
    }

    /// The downward load (N) carrier `c` takes in the starting equilibrium:
    /// its weight, its springs' preloads and its end loads.
    pub fn carrier_load(&self, c: usize) -> f64 {
        let springs: f64 = self
            .springs
            .iter()
            .filter(|s| s.carrier == c)
            .map(|s| s.preload.n())
            .sum();
        let loads: f64 = self
            .loads
            .iter()
            .filter(|l| l.carrier == c)
            .map(|l| l.force.n())
            .sum();
        self.carriers[c].mass * G + springs + loads
    }

    /// Currents that hold every carrier at the nominal gap, each magnet
    /// taking an equal share of its carrier's load (which balances pitch too,
    /// the magnets and springs being symmetric about the centre).
    pub fn levitation_currents(&self) -> Vec<f64> {
        let gap = self.nominal_gap;
        (0..self.carriers.len())
            .flat_map(|c| {
                let n = self.carriers[c].magnet_x.len();
                let share = self.carrier_load(c) / n as f64;
                std::iter::repeat_n(self.coil.magnet.current_for(share, gap), n)
            })
            .collect()
    }
}

fn end_x(p: &ModuleParams) -> [f64; 2] {
    let x = p.magnet_x();
    [x[0], x[3]]
}

fn module_carrier(p: &ModuleParams, bogie: usize, side: Side, [x, y]: [f64; 2]) -> Carrier {
    let local = p.magnet_x().to_vec();
    let length = p.beam_length();
    let m = p.module.beam_mass;
    let pitch = m * length * length / 12.0;
    let label = format!("b{bogie}_{side}");
    Carrier {
        info: ModuleInfo {
            bogie,
            side,
            magnets: 4,
            magnet_x: local.iter().map(|lx| x + lx).collect(),
        },
        centre: [x, y, -p.module.nominal_gap.m()],
        mass: m,
        inertia: [pitch / 10.0, pitch, pitch],
        pitches: true,
        skid_x: end_x(p).to_vec(),
        magnet_x: local,
        points: vec![
            SuspensionPoint {
                magnets: 0..2,
                sensor: 0,
                name: format!("{label}_end1"),
            },
            SuspensionPoint {
                magnets: 2..4,
                sensor: 3,
                name: format!("{label}_end2"),
            },
        ],
        half_extents: [length / 2.0, 0.15, 0.1],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn train_carries_its_car_on_twenty_springs_at_the_seed_current() {
        let p = ModuleParams::cms3();
        let v = Vehicle::train(&p);
        assert_eq!(v.carriers.len(), 10);
        assert_eq!(v.springs.len(), 20);
        assert_eq!(v.magnet_count(), 40);
        let total: f64 = v.springs.iter().map(|s| s.preload.n()).sum();
        assert!((total - 20_000.0 * G).abs() < 1e-6);
        // Every magnet carries a quarter of (M_B + M_C) g: 26.07 A at 8 mm,
        // the force balance the seed rounds to 26 A.
        for i in v.levitation_currents() {
            assert!((i - 26.07).abs() < 0.01, "{i}");
        }
        // Each spring's car-side point lies above its carrier-side point.
        let car = v.car.as_ref().unwrap();
        for s in &v.springs {
            let c = &v.carriers[s.carrier];
            let world_x = c.centre[0] + s.at[0];
            assert!((car.centre[0] + s.car_at[0] - world_x).abs() < 1e-12);
        }
    }
}
