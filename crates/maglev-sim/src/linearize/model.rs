//! The coupled vehicle of a setup: its bodies with rapier's mass
//! properties and locks, its magnets, springs, loads and controllers, and
//! the state's layout.

use super::error::LinearizeError;
use super::state::{Axis, BodyId, Dof, MagnetId, State};
use crate::coil::Coil;
use crate::control::{Controller, Sensitivity};
use crate::setup::Setup;
use crate::vehicle::AirSpring;
use crate::world::{Mobility, SimWorld, WorldBuilder};
use maglev_control::chopper::{AveragedChopper, Protection};
use nalgebra::DVector;
use rapier3d::math::Vector;

/// A body with its rapier mass properties and the axes they leave free.
#[derive(Debug, Clone)]
pub(super) struct Body {
    pub(super) mobility: Mobility,
    /// Free axes with their index among the degrees of freedom.
    pub(super) axes: Vec<(Axis, usize)>,
}

/// A point of a body where a vertical force acts.
#[derive(Debug, Clone, Copy)]
pub(super) struct Point {
    pub(super) body: usize,
    /// From the body's centre of mass at rest (m, world).
    pub(super) lever: Vector,
}

#[derive(Debug, Clone)]
pub(super) struct MagnetSite {
    pub(super) id: MagnetId,
    pub(super) at: Point,
    /// Gap at rest (m).
    pub(super) rest_gap: f64,
    /// Index of its current in the state; `None` for a broken coil.
    pub(super) current: Option<usize>,
}

#[derive(Debug, Clone)]
pub(super) struct SpringSite {
    pub(super) spec: AirSpring,
    pub(super) carrier: Point,
    pub(super) car: Point,
}

/// A carrier's controller and the magnets and sensors it drives.
#[derive(Debug, Clone)]
pub(super) struct Drive {
    pub(super) controller: Controller,
    pub(super) sensitivity: Sensitivity,
    /// Global indices of its magnets and of each point's sensor magnet.
    pub(super) magnets: Vec<usize>,
    pub(super) sensors: Vec<usize>,
}

/// The coupled vehicle of a [`Setup`], some coils broken.
#[derive(Debug, Clone)]
pub struct VehicleModel {
    pub(super) coil: Coil,
    pub(super) chopper: AveragedChopper,
    pub(super) protection: Protection,
    /// The controllers' sample period (s) and gap reference (m).
    pub(super) period: f64,
    pub(super) reference: f64,
    pub(super) gravity: Vector,
    pub(super) bodies: Vec<Body>,
    pub(super) dofs: Vec<Dof>,
    pub(super) magnets: Vec<MagnetSite>,
    pub(super) springs: Vec<SpringSite>,
    /// Constant downward loads (N) at points.
    pub(super) loads: Vec<(Point, f64)>,
    pub(super) drives: Vec<Drive>,
    /// `b0_left`, .. per carrier.
    pub(super) names: Vec<String>,
    /// Where the skids stop a carrier, and the protection trips (m, A).
    pub(super) skid_gap: f64,
    pub(super) states: Vec<State>,
    /// The simulation's starting currents, per magnet (A).
    pub(super) start_currents: Vec<f64>,
}

impl VehicleModel {
    /// The vehicle of `setup` (its bodies as rapier builds them, its coils,
    /// springs, loads and controllers) with the coils of `open` broken:
    /// they carry no current and have no state.
    pub fn new(setup: &Setup, open: &[MagnetId]) -> Result<Self, LinearizeError> {
        let v = &setup.vehicle;
        let world = WorldBuilder::new(v)
            .step(setup.steps.mechanical_dt.s())
            .start_gap(v.nominal_gap.m())
            .build();
        let mut handles: Vec<_> = world.carriers.iter().map(|c| c.body).collect();
        handles.extend(world.car);
        let (bodies, dofs) = free_bodies(&world, &handles)?;
        let car = world.car.map(|_| handles.len() - 1);
        let offsets = v.magnet_offsets();
        for m in open {
            if v.carriers.get(m.carrier).map_or(0, |c| c.magnet_x.len()) <= m.magnet {
                return Err(LinearizeError::NoSuchMagnet {
                    carrier: m.carrier,
                    magnet: m.magnet,
                });
            }
        }
        let mut states: Vec<State> = dofs.iter().map(|d| State::Position(*d)).collect();
        states.extend(dofs.iter().map(|d| State::Velocity(*d)));
        let point = |b: usize, local: [f64; 3]| {
            let st = world.state(handles[b]);
            let p = st.pose.transform_point(Vector::from(local));
            (
                Point {
                    body: b,
                    lever: p - st.com,
                },
                p,
            )
        };
        let mut magnets = Vec::with_capacity(v.magnet_count());
        for (c, carrier) in v.carriers.iter().enumerate() {
            for (j, &x) in carrier.magnet_x.iter().enumerate() {
                let id = MagnetId {
                    carrier: c,
                    magnet: j,
                };
                let (at, p) = point(c, [x, 0.0, 0.0]);
                let current = (!open.contains(&id)).then(|| {
                    states.push(State::Current(id));
                    states.len() - 1
                });
                magnets.push(MagnetSite {
                    id,
                    at,
                    rest_gap: -p.z,
                    current,
                });
            }
        }
        let springs = match car {
            Some(car) => v
                .springs
                .iter()
                .map(|s| SpringSite {
                    spec: *s,
                    carrier: point(s.carrier, s.at).0,
                    car: point(car, s.car_at).0,
                })
                .collect(),
            None => Vec::new(),
        };
        let loads = v
            .loads
            .iter()
            .map(|l| (point(l.carrier, l.at).0, l.force.n()))
            .collect();
        let controllers = setup.controllers().map_err(LinearizeError::Law)?;
        let drives = controllers
            .into_iter()
            .zip(&v.carriers)
            .enumerate()
            .map(|(c, (controller, carrier))| {
                let off = offsets[c];
                Ok(Drive {
                    sensitivity: controller.sensitivity().map_err(LinearizeError::Law)?,
                    controller,
                    magnets: (off..off + carrier.magnet_x.len()).collect(),
                    sensors: carrier.points.iter().map(|p| off + p.sensor).collect(),
                })
            })
            .collect::<Result<_, LinearizeError>>()?;
        let period = setup.control_steps() as f64 * setup.steps.dt.s();
        Ok(Self {
            coil: v.coil,
            chopper: AveragedChopper {
                dc_voltage: v.dc_voltage,
            },
            protection: v.protection,
            period,
            reference: setup.gap_reference.m(),
            gravity: world.gravity(),
            bodies,
            dofs,
            magnets,
            springs,
            loads,
            drives,
            names: v
                .carriers
                .iter()
                .map(|c| format!("b{}_{}", c.info.bogie, c.info.side))
                .collect(),
            skid_gap: v.skid_gap.m(),
            states,
            start_currents: v.levitation_currents(),
        })
    }

    /// What each entry of the state vector is.
    pub fn states(&self) -> &[State] {
        &self.states
    }

    /// The name of carrier `c` (`b2_left`).
    pub fn carrier_name(&self, c: usize) -> &str {
        &self.names[c]
    }

    /// `car heave`, `b2_left pitch`.
    pub fn dof_name(&self, d: &Dof) -> String {
        match d.body {
            BodyId::Car => format!("car {}", d.axis.name()),
            BodyId::Carrier(c) => format!("{} {}", self.names[c], d.axis.name()),
        }
    }

    /// `b2_left m3` (1-based magnet).
    pub fn magnet_name(&self, m: &MagnetId) -> String {
        format!("{} m{}", self.names[m.carrier], m.magnet + 1)
    }

    /// The mechanical degrees of freedom, in the order of the state.
    pub fn dofs(&self) -> &[Dof] {
        &self.dofs
    }

    /// The generalized mass of each degree of freedom (kg or kg·m²).
    pub fn masses(&self) -> Vec<f64> {
        let mut m = vec![0.0; self.dofs.len()];
        for b in &self.bodies {
            for &(axis, d) in &b.axes {
                m[d] = 1.0
                    / axis.of(b.mobility.accel(
                        axis.unit_load().0,
                        axis.unit_load().1,
                        Vector::ZERO,
                    ));
            }
        }
        m
    }

    /// The state the simulation starts a levitated run in: every body at
    /// rest where it was built, the levitation currents in the coils.
    pub fn start(&self) -> DVector<f64> {
        let mut x = DVector::zeros(self.states.len());
        for (m, &i) in self.magnets.iter().zip(&self.start_currents) {
            if let Some(k) = m.current {
                x[k] = i;
            }
        }
        x
    }

    /// The magnets in their order (module-major, as the simulation's).
    pub fn magnet_ids(&self) -> Vec<MagnetId> {
        self.magnets.iter().map(|m| m.id).collect()
    }

    pub(super) fn n_dof(&self) -> usize {
        self.dofs.len()
    }
}

/// Each body's free axes, from rapier's mass properties with its locks: an
/// axis is free when a unit load along it accelerates the body along it.
/// Loads along a free axis must not move a locked one (yaw, sideways),
/// which this model has no state for.
fn free_bodies(
    world: &SimWorld,
    handles: &[rapier3d::prelude::RigidBodyHandle],
) -> Result<(Vec<Body>, Vec<Dof>), LinearizeError> {
    let n_carriers = world.carriers.len();
    let mut bodies = Vec::new();
    let mut dofs = Vec::new();
    for (b, &h) in handles.iter().enumerate() {
        let mobility = world.mobility(h);
        let id = if b < n_carriers {
            BodyId::Carrier(b)
        } else {
            BodyId::Car
        };
        let mut axes = Vec::new();
        for axis in Axis::ALL {
            let (f, tq) = axis.unit_load();
            let (a, alpha) = mobility.accel(f, tq, Vector::ZERO);
            if a.x != 0.0 || a.y != 0.0 || alpha.z != 0.0 {
                return Err(LinearizeError::Body(format!(
                    "a {} load on {id:?} moves it sideways or in yaw",
                    axis.name()
                )));
            }
            if axis.of((a, alpha)) > 0.0 {
                axes.push((axis, dofs.len()));
                dofs.push(Dof { body: id, axis });
            }
        }
        bodies.push(Body { mobility, axes });
    }
    Ok((bodies, dofs))
}
