//! Building a run: the faults checked against the vehicle, the
//! controllers, the rapier world, the magnets and the contact points.

use super::bodies::{body_step, BodyStep};
use super::contacts::world_contacts;
use super::controllers::Bank;
use super::faults::check_faults;
use super::magnets::Magnets;
use super::{SimError, Simulation};
use crate::fault::Schedule;
use crate::setup::{Initial, Setup};
use crate::summary::SummaryBuilder;
use crate::world::WorldBuilder;

impl Simulation {
    /// A run of `setup` at its start, or why it cannot start: a fault on a
    /// magnet the vehicle lacks, a law that does not fit the vehicle.
    pub fn new(setup: Setup) -> Result<Self, SimError> {
        check_faults(&setup)?;
        let controllers = setup.controllers().map_err(SimError::Setup)?;
        let v = &setup.vehicle;
        let start_gap = match setup.initial {
            Initial::Levitated => v.nominal_gap.m(),
            Initial::OnSkids { .. } => v.skid_gap.m(),
        };
        let world = WorldBuilder::new(v)
            .step(setup.steps.mechanical_dt.s())
            .solver_substeps(setup.solver_substeps)
            .start_gap(start_gap)
            .build();
        let current = match setup.initial {
            Initial::Levitated => v.levitation_currents(),
            Initial::OnSkids { current } => vec![current; v.magnet_count()],
        };
        let mut bodies: Vec<BodyStep> = world
            .carriers
            .iter()
            .map(|c| body_step(&world, c.body))
            .collect();
        let car = world.car.map(|h| {
            bodies.push(body_step(&world, h));
            bodies.len() - 1
        });
        let mut summary =
            SummaryBuilder::new(&setup.name, v, setup.steps.duration.s(), setup.steps.dt.s());
        let contacts = world_contacts(&world, &setup, &mut summary);
        Ok(Self {
            magnets: Magnets::new(&setup, start_gap, current),
            magnets_of: v
                .magnet_offsets()
                .into_iter()
                .zip(&v.carriers)
                .map(|(first, c)| first..first + c.magnet_x.len())
                .collect(),
            spring_forces: v.springs.iter().map(|s| s.preload).collect(),
            springs: Vec::with_capacity(v.springs.len()),
            schedule: Schedule::new(setup.faults.clone()),
            layout: setup.layout(),
            world,
            bank: Bank::of(&controllers, &v.carriers),
            controllers,
            bodies,
            car,
            contacts,
            summary,
            step: 0,
            readings: Vec::new(),
            trips: Vec::new(),
            springs_of: (0..v.carriers.len())
                .map(|c| {
                    let at_c = v.springs.iter().enumerate().filter(|(_, s)| s.carrier == c);
                    at_c.map(|(k, _)| k).collect()
                })
                .collect(),
            spring_mid: vec![0.0; v.springs.len()],
            motions: Vec::new(),
            near_contact: true,
            setup,
        })
    }
}
