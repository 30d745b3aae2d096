//! maglev-sim: the rigid-body simulation of maglev suspension, on rapier.
//!
//! It owns the rapier world of module beams, point masses and the car body
//! ([`world`], built by [`world::WorldBuilder`] from a [`vehicle::Vehicle`]),
//! the magnet circuits ([`coil`]), choppers and faults ([`fault`]), the
//! controllers at their own rate ([`control`]), the track under a moving
//! vehicle ([`track`]), the time loop ([`sim`]), scenario files
//! ([`scenario`] -> [`setup::Setup`]), the run summary ([`summary`]), and the
//! [`recorder::Recorder`] interface with two recorders: [`memory`] and [`csv`].
//! The physics is maglev-model's (force law, contact floor) and the control
//! laws maglev-control's; nothing here reads files, prints or opens a viewer.
//! [`atomic`] is how the program writes an output file (complete or not at
//! all), the CSV trace included.
//!
//! Rapier steps the bodies at 1 ms while currents, choppers, sensors,
//! controllers and air springs run at 0.1 ms inside each step, on a
//! prediction of the bodies' motion that rapier's step is then reconciled
//! with (see [`world`]): the fast loop is integrated at the fine step, rapier
//! keeps the contacts, and one rapier step costs what one millisecond of
//! simulated time costs. The rapier module agrees with the reduced ODE of
//! maglev-model to 1e-4 of the gap excursion.
//!
//! ```
//! use maglev_sim::recorder::Tee;
//! use maglev_sim::{memory::MemoryRecorder, setup::Setup, sim::{RunControl, Simulation}};
//! use maglev_sim::vehicle::CarModel;
//! use maglev_model::ModuleParams;
//!
//! let mut setup = Setup::module(&ModuleParams::cms3(), CarModel::Load);
//! setup.steps.duration = maglev_model::Time::from_s(0.05);
//! let mut sim = Simulation::new(setup)?;
//! let mut memory = MemoryRecorder::every(1e-3);
//! let mut tee = Tee::new();
//! tee.push(&mut memory);
//! let summary = sim.run(&mut tee, RunControl::default())?;
//! assert!(summary.all_levitated());
//! # Ok::<(), maglev_sim::sim::SimError>(())
//! ```

extern crate rapier3d_f64 as rapier3d;

pub mod atomic;
pub mod coil;
pub mod control;
pub mod cost;
pub mod csv;
pub mod fault;
mod feed;
pub mod linearize;
pub mod memory;
pub mod recorder;
pub mod scenario;
pub mod setup;
pub mod sim;
pub mod summary;
pub mod track;
pub mod vehicle;
mod wide;
pub mod world;

pub use scenario::ScenarioFile;
pub use setup::Setup;
pub use sim::{RunControl, SimError, Simulation};
pub use summary::{Summary, Verdict};
