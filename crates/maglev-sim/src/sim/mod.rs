//! The time loop (docs/simulation.md): [`Simulation`] runs a [`Setup`] on
//! the rapier world and feeds the recorders. Its doc lists what one step
//! does, in order, and which file of this folder does each part.

mod bodies;
mod build;
mod checks;
mod coils;
mod contacts;
mod controllers;
mod error;
mod faults;
mod magnets;
mod motion;
mod run;
mod springs;
mod step;

pub use error::SimError;
pub use run::RunControl;

use crate::control::{Controller, Reading};
use crate::fault::Schedule;
use crate::recorder::Layout;
use crate::setup::Setup;
use crate::summary::SummaryBuilder;
use crate::world::{Motion, SimWorld};
use bodies::BodyStep;
use contacts::ContactState;
use maglev_model::units::Force;
use magnets::Magnets;
use rapier3d::prelude::RigidBodyHandle;
use springs::SpringStep;
use std::ops::Range;

/// A run in progress.
///
/// Every mechanical step `H` (rapier's) holds `M` electrical steps `h`.
/// [`Simulation::run`] loops over the mechanical steps and, at the end or
/// the stop flag, takes a last sample of the final state (`run.rs`); one
/// mechanical step does, in order (`step.rs`):
///
/// 1. Its start: every body read from rapier (`bodies.rs`); each magnet's
///    pole-face point, lever arm and velocity, the rail under it over the
///    step ([`RailSpan`](crate::track::RailSpan)) and the range its
///    predicted gap may take, between the rail (0) and the skids (the skid
///    gap), since the prediction knows no contacts and rapier does; which
///    carriers are near a contact (they get rapier's solver substeps and
///    look-ahead). The end loads are held over the step and the air
///    springs' ends taken at its start (`springs.rs`); on a non-flat track
///    the colliders are moved to the rail under them (`step.rs`).
/// 2. At each electrical step:
///    1. gaps and gap rates at every magnet from the body poses, their
///       predicted motion inside the step and the rail (`magnets.rs`);
///    2. the scheduled faults that are due (`faults.rs`);
///    3. the controllers, at their own rate and held in between, on the
///       sensors' readings (`controllers.rs`);
///    4. the choppers, and the coil currents over the step, which give the
///       magnet forces; the protection watches each current
///       (`coils.rs`), and its trips are reported (`faults.rs`);
///    5. the summary observes, and the recorders get samples at their own
///       intervals: the state at the start of the electrical step, with the
///       voltage applied over it (poses from `bodies.rs`);
///    6. the mean magnet forces and the air springs, which follow the
///       predicted motion of both their ends, advance each body's predicted
///       motion (`motion.rs`).
/// 3. Its end: every quantity the step integrated must be finite
///    (`checks.rs`); the mean forces go to rapier at the magnet and spring
///    points (`step.rs`); rapier steps, handles contacts, and
///    [`SimWorld::step`] reconciles the positions with the prediction (far
///    from every contact the bodies coast to the prediction without rapier,
///    [`SimWorld::coast`]); the
///    contacts it reports become events (`contacts.rs`); a gap run away or
///    a magnet in the rail stops the run (`checks.rs`).
///
/// Recorders get every event, and `finish` is called whatever happens
/// (`run.rs`). Building a run (`build.rs`) checks the faults against the
/// vehicle and makes the controllers, the rapier world and the contact
/// points; the errors are in `error.rs`.
pub struct Simulation {
    setup: Setup,
    world: SimWorld,
    layout: Layout,
    controllers: Vec<Controller>,
    /// The controllers side by side, when every one is a module's weighted
    /// law: what runs them at each sample.
    bank: Option<controllers::Bank>,
    schedule: Schedule,
    magnets: Magnets,
    /// Each carrier's magnets, contiguous in `magnets` in carrier order.
    magnets_of: Vec<Range<usize>>,
    bodies: Vec<BodyStep>,
    /// Index of the car body in `bodies`.
    car: Option<usize>,
    spring_forces: Vec<Force>,
    springs: Vec<SpringStep>,
    contacts: Vec<ContactState>,
    summary: SummaryBuilder,
    /// Electrical steps done.
    step: u64,
    readings: Vec<Reading>,
    /// The air springs at each carrier (body index), in the springs' order.
    springs_of: Vec<Vec<usize>>,
    /// Each spring's mean force over the current electrical step (N).
    spring_mid: Vec<f64>,
    /// Channels whose over-current protection tripped this electrical
    /// step, with their current (A).
    trips: Vec<(usize, f64)>,
    /// Each body's predicted motion over the step, for the reconciliation.
    motions: Vec<(RigidBodyHandle, Motion)>,
    /// Some magnet is within `step::NEAR_CONTACT` of the rail or its skid
    /// over the step, or something touches: rapier steps (with its solver
    /// substeps) this step instead of the bodies coasting.
    near_contact: bool,
}

impl Simulation {
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    pub fn setup(&self) -> &Setup {
        &self.setup
    }

    /// Electrical steps taken so far; never more than
    /// [`crate::setup::Steps::electrical_steps`], the estimate's count.
    pub fn steps_done(&self) -> u64 {
        self.step
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.step as f64 * self.setup.steps.dt.s()
    }
}
