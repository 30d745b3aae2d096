//! The time loop (DESIGN.md 6).
//!
//! Every mechanical step `H` (rapier) holds `M` electrical steps `h`. At each
//! electrical step: gaps and gap rates at every magnet from the body poses,
//! their predicted motion inside the step and the track under them ->
//! scheduled faults -> controllers (at their own rate, held) -> choppers ->
//! coil currents over the step -> magnet forces, which advance the predicted
//! motion. The air springs follow the predicted motion of both their ends
//! at every electrical step too; only the end loads are held. The predicted
//! gaps stay between the rail (0) and the skids (the skid gap): the
//! prediction knows no contacts, rapier does. At the end of the mechanical
//! step the mean forces go to rapier at the magnet and spring points;
//! rapier steps, handles contacts, and [`SimWorld::step`] reconciles the
//! positions. Recorders get samples at their own intervals (state at the
//! start of each electrical step, with the voltage applied over it) and
//! every event; `finish` is called whatever happens.

use crate::coil::Advance;
use crate::control::{Controller, Reading};
use crate::fault::{Channel, Schedule, SensorState};
use crate::feed::Feed;
use crate::recorder::{
    BodyPose, Event, EventKind, EventLevel, Layout, MagnetHealth, MagnetSample, RecorderError,
    Sample, Tee,
};
use crate::rng::SplitMix64;
use crate::setup::{ChopperModel, Initial, Setup};
use crate::summary::{Outcome, Summary, SummaryBuilder};
use crate::track::RailSpan;
use crate::vehicle::{Vehicle, MAGNET_HALF_HEIGHT};
use crate::world::{BodyState, ContactPoint, Mobility, Motion, SimWorld, WorldBuilder};
use maglev_control::chopper::AveragedChopper;
use maglev_control::pwm::PwmChopper;
use maglev_model::contact::RUNAWAY_GAP;
use rapier3d::math::{Pose, Rotation, Vector};
use rapier3d::prelude::RigidBodyHandle;
use std::sync::atomic::{AtomicBool, Ordering};

/// Penetration of the rail beyond which its contact has failed (m).
const RAIL_PENETRATION: f64 = 5e-3;
/// A contact counts as lost after this long without force (s): bounces
/// within it are one contact.
const CONTACT_HOLD: f64 = 10e-3;
/// A carrier whose gaps are all this far from the rail and from the skid
/// gap cannot touch either within a rapier step (it would need 3 m/s): it
/// needs no contact substeps, and on a non-flat track its colliders may lag
/// the track's shape by up to [`COLLIDER_LAG`]; nearer, they follow it
/// exactly (m).
const NEAR_CONTACT: f64 = 3e-3;
const COLLIDER_LAG: f64 = 5e-4;

/// Why a run stopped early, as an error value carrying what it got to.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("simulation diverged at t = {time:.5} s in {place}: {reason}")]
    Diverged {
        time: f64,
        module: Option<usize>,
        magnet: Option<usize>,
        /// `module 3 (b1_right) magnet 2`, or `vehicle`.
        place: String,
        reason: String,
        summary: Box<Summary>,
    },
    #[error("recorder failed at t = {time:.5} s: {source}")]
    Recorder {
        time: f64,
        #[source]
        source: RecorderError,
        summary: Box<Summary>,
    },
    #[error("invalid setup: {0}")]
    Setup(String),
}

impl SimError {
    /// The summary up to the failure, if the run started.
    pub fn summary(&self) -> Option<&Summary> {
        match self {
            SimError::Diverged { summary, .. } | SimError::Recorder { summary, .. } => {
                Some(summary)
            }
            SimError::Setup(_) => None,
        }
    }
}

/// How the caller steers a run: a stop flag (set from Ctrl-C) and a
/// progress callback (simulated time, s).
#[derive(Default)]
pub struct RunControl<'a> {
    pub stop: Option<&'a AtomicBool>,
    pub progress: Option<&'a mut dyn FnMut(f64)>,
}

/// Per-magnet state and the quantities of the current electrical step.
#[derive(Debug, Clone)]
struct Magnets {
    current: Vec<f64>,
    /// Controller command (V), held between samples.
    command: Vec<f64>,
    channel: Vec<Channel>,
    noise: Vec<SplitMix64>,
    /// Carrier of each magnet and its local index.
    owner: Vec<(usize, usize)>,
    /// World pole-face point, lever arm and velocity at the step start.
    point: Vec<Vector>,
    lever: Vec<Vector>,
    velocity: Vec<Vector>,
    /// Range the predicted gap may take in a step: the rail (0) and the
    /// skids (the skid gap) stop it, the prediction knowing no contacts.
    bounds: Vec<(f64, f64)>,
    /// The rail under each magnet over the mechanical step.
    rail: Vec<RailSpan>,
    /// Gap and gap rate at the current electrical step.
    gap: Vec<f64>,
    rate: Vec<f64>,
    /// Impulse over the current mechanical step (N·s).
    impulse: Vec<f64>,
    /// Mean force over the current electrical step (N).
    force: Vec<f64>,
    samples: Vec<MagnetSample>,
}

/// Per-carrier (and car) kinematics over one mechanical step.
#[derive(Debug, Clone, Copy)]
struct BodyStep {
    handle: RigidBodyHandle,
    state: BodyState,
    mobility: Mobility,
    /// Forces held over the step (the end loads), and their torque.
    force: Vector,
    torque: Vector,
    motion: Motion,
    /// Last electrical step's accelerations, to predict the next gap.
    accel: Vector,
    alpha: Vector,
}

/// A run in progress.
pub struct Simulation {
    setup: Setup,
    world: SimWorld,
    layout: Layout,
    controllers: Vec<Controller>,
    schedule: Schedule,
    magnets: Magnets,
    offsets: Vec<usize>,
    bodies: Vec<BodyStep>,
    /// Index of the car body in `bodies`.
    car: Option<usize>,
    spring_forces: Vec<f64>,
    springs: Vec<SpringStep>,
    contacts: Vec<ContactState>,
    summary: SummaryBuilder,
    /// Electrical steps done.
    step: u64,
    readings: Vec<Reading>,
    outputs: Vec<f64>,
    /// Force and torque per body, rebuilt every electrical step.
    scratch: Vec<(Vector, Vector)>,
    /// Channels whose over-current protection tripped this electrical
    /// step, with their current (A).
    trips: Vec<(usize, f64)>,
    /// Each body's predicted motion over the step, for the reconciliation.
    motions: Vec<(RigidBodyHandle, Motion)>,
    /// Some magnet is within [`NEAR_CONTACT`] of the rail or its skid, or
    /// something touches: rapier takes its solver substeps this step.
    near_contact: bool,
}

/// An air spring over one mechanical step.
#[derive(Debug, Clone, Copy)]
struct SpringStep {
    /// Body indices of its carrier and the car.
    carrier: usize,
    car: usize,
    /// World attachment points (carrier, car) and their lever arms.
    at: (Vector, Vector),
    lever: (Vector, Vector),
    /// Compression (m) and its rate (m/s) at the step start.
    compression: f64,
    rate: f64,
    /// Impulse over the step (N·s, upwards on the car).
    impulse: f64,
}

/// A contact point's state, with the hold that makes bounces one contact.
#[derive(Debug, Clone, Copy)]
struct ContactState {
    point: ContactPoint,
    touching: bool,
    /// Last time it carried a force (s).
    last: f64,
}

/// What became of a contact in a step.
#[derive(Debug, Clone, Copy)]
enum ContactChange {
    /// It started carrying this force (N).
    Touched(f64),
    /// It carried none for [`CONTACT_HOLD`].
    Lost,
}

impl ContactState {
    fn update(&mut self, force: Option<f64>, t: f64) -> Option<ContactChange> {
        match (force, self.touching) {
            (Some(f), touching) => {
                self.touching = true;
                self.last = t;
                (!touching).then_some(ContactChange::Touched(f))
            }
            (None, true) if t - self.last > CONTACT_HOLD => {
                self.touching = false;
                Some(ContactChange::Lost)
            }
            (None, _) => None,
        }
    }
}

impl Magnets {
    /// The gap of magnet `g` at `t + h`: this step's predicted motion of its
    /// body `b` plus last step's acceleration at the magnet (second order in
    /// `h`), bounded by the rail and the skids. Keeps the rail under it at
    /// `t + h` for the next step's gaps.
    fn gap_ahead(&self, g: usize, b: &BodyStep, tau: f64, h: f64) -> f64 {
        let r = self.lever[g];
        let acc = (b.accel + b.alpha.cross(r)).z;
        let z1 = self.point[g].z
            + self.velocity[g].z * (tau + h)
            + b.motion.displacement(r).z
            + b.motion.velocity(r).z * h
            + 0.5 * acc * h * h;
        let (lo, hi) = self.bounds[g];
        (self.rail[g].at(tau + h).0 - z1).clamp(lo, hi)
    }

    /// `n` magnets at rest at `gap` with currents `current`; the noise of a
    /// sensor fault is seeded from its fault.
    fn new(setup: &Setup, gap: f64, current: Vec<f64>) -> Self {
        let v = &setup.vehicle;
        let n = v.magnet_count();
        let offsets = v.magnet_offsets();
        let mut seeds = vec![0u64; n];
        for f in &setup.faults {
            seeds[offsets[f.module] + f.magnet] = f.seed;
        }
        let owner = v
            .carriers
            .iter()
            .enumerate()
            .flat_map(|(c, carrier)| (0..carrier.magnet_x.len()).map(move |j| (c, j)))
            .collect();
        let rest = MagnetSample {
            gap,
            current: 0.0,
            voltage: 0.0,
            force: 0.0,
            command: 0.0,
            health: MagnetHealth::Healthy,
        };
        Self {
            current,
            command: vec![0.0; n],
            channel: vec![Channel::default(); n],
            noise: seeds.into_iter().map(SplitMix64::new).collect(),
            owner,
            point: vec![Vector::ZERO; n],
            lever: vec![Vector::ZERO; n],
            velocity: vec![Vector::ZERO; n],
            bounds: vec![(0.0, v.skid_gap); n],
            rail: vec![RailSpan::default(); n],
            gap: vec![gap; n],
            rate: vec![0.0; n],
            impulse: vec![0.0; n],
            force: vec![0.0; n],
            samples: vec![rest; n],
        }
    }
}

/// One controller per carrier; the weighted law regulates to the module's
/// balanced operating point at the nominal gap.
pub(crate) fn controllers(setup: &Setup) -> Result<Vec<Controller>, SimError> {
    let model = setup
        .module_model
        .as_ref()
        .map(|m| (m, m.balanced_point(m.nominal_gap, m.nominal_gap)));
    setup
        .vehicle
        .carriers
        .iter()
        .map(|c| Controller::new(&setup.law, c, model.as_ref().map(|(m, op)| (*m, op))))
        .collect::<Result<Vec<_>, _>>()
        .map_err(SimError::Setup)
}

/// Every fault must name a magnet the vehicle has.
fn check_faults(setup: &Setup) -> Result<(), SimError> {
    let carriers = &setup.vehicle.carriers;
    match setup.faults.iter().find(|f| {
        carriers
            .get(f.module)
            .is_none_or(|c| f.magnet >= c.magnet_x.len())
    }) {
        Some(f) => Err(SimError::Setup(format!(
            "fault on module {} magnet {}: no such magnet",
            f.module,
            f.magnet + 1
        ))),
        None => Ok(()),
    }
}

impl Simulation {
    pub fn new(setup: Setup) -> Result<Self, SimError> {
        check_faults(&setup)?;
        let controllers = controllers(&setup)?;
        let v = &setup.vehicle;
        let start_gap = match setup.initial {
            Initial::Levitated => v.nominal_gap,
            Initial::OnSkids { .. } => v.skid_gap,
        };
        let world = WorldBuilder::new(v)
            .step(setup.steps.mechanical_dt)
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
        let mut summary = SummaryBuilder::new(&setup.name, v, setup.steps.duration);
        let contacts = world_contacts(&world, &setup, &mut summary);
        let max_magnets = v.carriers.iter().map(|c| c.magnet_x.len()).max();
        Ok(Self {
            magnets: Magnets::new(&setup, start_gap, current),
            offsets: v.magnet_offsets(),
            spring_forces: v.springs.iter().map(|s| s.preload).collect(),
            springs: Vec::with_capacity(v.springs.len()),
            schedule: Schedule::new(setup.faults.clone()),
            layout: setup.layout(),
            world,
            controllers,
            bodies,
            car,
            contacts,
            summary,
            step: 0,
            readings: Vec::new(),
            trips: Vec::new(),
            outputs: vec![0.0; max_magnets.unwrap_or(0)],
            scratch: Vec::new(),
            motions: Vec::new(),
            near_contact: true,
            setup,
        })
    }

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
        self.step as f64 * self.setup.steps.dt
    }

    /// Runs to the end (or the stop flag), feeding `recorders`. Every
    /// recorder's `finish` is called, also on error.
    pub fn run(
        &mut self,
        recorders: &mut Tee<'_>,
        mut control: RunControl<'_>,
    ) -> Result<Summary, SimError> {
        let mut feed = Feed::new(recorders);
        let result = self.run_inner(&mut feed, &mut control);
        let (outcome, error) = match result {
            Ok(outcome) => (outcome, None),
            Err(stop @ Stop::Diverged { .. }) => (Outcome::Diverged, Some(stop)),
            // A recorder that cannot keep up stops the run like Ctrl-C.
            Err(stop @ Stop::Recorder(_)) => (Outcome::Interrupted, Some(stop)),
        };
        if let Some(Stop::Diverged {
            module,
            magnet,
            reason,
        }) = &error
        {
            // The recorders hear why before they finish; a recorder failing
            // here has nothing left to lose.
            let _ = feed.event(&Event {
                time: self.time(),
                kind: EventKind::Diverged,
                level: EventLevel::Error,
                module: *module,
                magnet: *magnet,
                message: format!("diverged: {reason}"),
            });
        }
        let summary = self.summary.finish(self.time(), outcome);
        let finished = feed.finish(&summary.to_string());
        match (error, finished) {
            (
                Some(Stop::Diverged {
                    module,
                    magnet,
                    reason,
                }),
                _,
            ) => Err(SimError::Diverged {
                time: self.time(),
                module,
                magnet,
                place: self.place(module, magnet),
                reason,
                summary: Box::new(summary),
            }),
            (Some(Stop::Recorder(source)), _) | (None, Err(source)) => Err(SimError::Recorder {
                time: self.time(),
                source,
                summary: Box::new(summary),
            }),
            (None, Ok(())) => Ok(summary),
        }
    }

    fn run_inner(
        &mut self,
        feed: &mut Feed<'_, '_>,
        control: &mut RunControl<'_>,
    ) -> Result<Outcome, Stop> {
        feed.begin(&self.layout).map_err(Stop::Recorder)?;
        // The count the cost estimate charges (`crate::cost`).
        let n_mech = self.setup.steps.mechanical_steps();
        let report_every = (n_mech / 200).max(1);
        for k in 0..n_mech {
            if control.stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
                let t = self.time();
                feed.event(&Event {
                    time: t,
                    kind: EventKind::Interrupted,
                    level: EventLevel::Warn,
                    module: None,
                    magnet: None,
                    message: "interrupted".into(),
                })
                .map_err(Stop::Recorder)?;
                self.observe_end(feed)?;
                return Ok(Outcome::Interrupted);
            }
            self.mechanical_step(feed)?;
            if k % report_every == 0 {
                if let Some(p) = control.progress.as_mut() {
                    p(self.time());
                }
            }
        }
        self.observe_end(feed)?;
        if let Some(p) = control.progress.as_mut() {
            p(self.time());
        }
        Ok(Outcome::Completed)
    }

    /// `module 3 (b1_right) magnet 2` for messages (1-based magnet).
    fn place(&self, module: Option<usize>, magnet: Option<usize>) -> String {
        match module {
            None => "vehicle".into(),
            Some(c) => {
                let info = &self.layout.modules[c];
                let mut s = format!("module {c} (b{}_{})", info.bogie, info.side);
                if let Some(j) = magnet {
                    s.push_str(&format!(" magnet {}", j + 1));
                }
                s
            }
        }
    }

    fn mechanical_step(&mut self, feed: &mut Feed<'_, '_>) -> Result<(), Stop> {
        let h = self.setup.steps.dt;
        let m = self.setup.steps.substeps();
        self.begin_step();
        for sub in 0..m {
            let t = self.time();
            let tau = sub as f64 * h;
            self.update_gaps(tau);
            self.strike_faults(t, feed)?;
            if self.step.is_multiple_of(self.control_period()) {
                self.control(t);
            }
            self.advance_coils(t, tau, h);
            self.report_trips(t + h, feed)?;
            self.summary.observe(t, &self.magnets.samples);
            if feed.wants(t) {
                let poses = self.poses(tau);
                feed.sample(&Sample {
                    time: t,
                    magnets: &self.magnets.samples,
                    spring_forces: &self.spring_forces,
                    bodies: &poses,
                })
                .map_err(Stop::Recorder)?;
            }
            self.advance_motion(tau, h);
            self.step += 1;
        }
        self.check_finite()?;
        self.apply_forces();
        self.motions.clear();
        self.motions
            .extend(self.bodies.iter().map(|b| (b.handle, b.motion)));
        let touched = self.world.step(&self.motions, self.near_contact);
        self.track_contacts(&touched, feed)?;
        self.check_diverged()
    }

    fn control_period(&self) -> u64 {
        self.setup.control_steps()
    }

    /// Reads the bodies and computes the held forces for a new step.
    fn begin_step(&mut self) {
        for b in &mut self.bodies {
            let a = (b.accel, b.alpha);
            *b = body_step(&self.world, b.handle);
            (b.accel, b.alpha) = a;
        }
        let v = &self.setup.vehicle;
        let t0 = self.time();
        let mut near = false;
        for (c, carrier) in v.carriers.iter().enumerate() {
            let st = self.bodies[c].state;
            let mut carrier_near = false;
            for (j, &x) in carrier.magnet_x.iter().enumerate() {
                let g = self.offsets[c] + j;
                let p = st.pose.transform_point(Vector::new(x, 0.0, 0.0));
                let r = p - st.com;
                self.magnets.point[g] = p;
                self.magnets.lever[g] = r;
                self.magnets.velocity[g] = st.linvel + st.angvel.cross(r);
                self.magnets.impulse[g] = 0.0;
                let rail =
                    RailSpan::new(&self.setup.track, p.x, t0, self.setup.steps.mechanical_dt);
                self.magnets.rail[g] = rail;
                let a0 = rail.start_height() - p.z;
                self.magnets.bounds[g] = (a0.min(0.0), a0.max(v.skid_gap));
                carrier_near |= a0 < NEAR_CONTACT || a0 > v.skid_gap - NEAR_CONTACT;
            }
            self.world.watch(c, carrier_near);
            near |= carrier_near;
        }
        self.near_contact = near || self.contacts.iter().any(|c| c.touching);
        self.hold_forces();
        if !self.setup.track.is_flat() {
            self.shift_colliders();
        }
    }

    /// End loads, held over the step, and the air springs' ends at the
    /// step start (their forces follow the predicted motion in the step).
    fn hold_forces(&mut self) {
        let v = &self.setup.vehicle;
        let lift = self.start_lift();
        let bodies = &mut self.bodies;
        self.springs.clear();
        if let (Some(car), Some(car_body)) = (self.car, &v.car) {
            for s in &v.springs {
                let c = s.carrier;
                let (cb, cs) = (bodies[c].state, bodies[car].state);
                let p_c = cb.pose.transform_point(Vector::from(s.at));
                let p_car = cs.pose.transform_point(Vector::from(s.car_at));
                let (r_c, r_car) = (p_c - cb.com, p_car - cs.com);
                // Compression: the carrier point risen relative to the car point.
                let rise_c = p_c.z - (v.carriers[c].centre[2] + s.at[2] + lift);
                let rise_car = p_car.z - (car_body.centre[2] + s.car_at[2] + lift);
                self.springs.push(SpringStep {
                    carrier: c,
                    car,
                    at: (p_c, p_car),
                    lever: (r_c, r_car),
                    compression: rise_c - rise_car,
                    rate: (cb.linvel + cb.angvel.cross(r_c)).z
                        - (cs.linvel + cs.angvel.cross(r_car)).z,
                    impulse: 0.0,
                });
            }
        }
        for l in &v.loads {
            let b = &mut bodies[l.carrier];
            let p = b.state.pose.transform_point(Vector::from(l.at));
            push_force(b, Vector::new(0.0, 0.0, -l.force), p);
        }
    }

    /// How far the run started above the nominal configuration (m).
    fn start_lift(&self) -> f64 {
        match self.setup.initial {
            Initial::Levitated => 0.0,
            Initial::OnSkids { .. } => self.setup.vehicle.nominal_gap - self.setup.vehicle.skid_gap,
        }
    }

    fn shift_colliders(&mut self) {
        let t = self.time();
        let v = &self.setup.vehicle;
        for (c, carrier) in v.carriers.iter().enumerate() {
            let st = self.bodies[c].state;
            let under = |x: f64| {
                let p = st.pose.transform_point(Vector::new(x, 0.0, 0.0));
                (self.setup.track.under(p.x, t).0, p.z)
            };
            let (magnets, faces): (Vec<f64>, Vec<f64>) =
                carrier.magnet_x.iter().map(|&x| under(x)).unzip();
            let skids: Vec<f64> = carrier.skid_x.iter().map(|&x| under(x).0).collect();
            let near = magnets.iter().zip(&faces).any(|(rail, face)| {
                let gap = rail - face;
                gap < NEAR_CONTACT || gap > v.skid_gap - NEAR_CONTACT
            });
            let lag = if near { 0.0 } else { COLLIDER_LAG };
            self.world.shift_colliders(c, &magnets, &skids, lag);
        }
    }

    /// Gaps and rates at time `t`, `tau` into the mechanical step.
    fn update_gaps(&mut self, tau: f64) {
        let mg = &mut self.magnets;
        for g in 0..mg.gap.len() {
            let b = &self.bodies[mg.owner[g].0];
            let r = mg.lever[g];
            let z = mg.point[g].z + mg.velocity[g].z * tau + b.motion.displacement(r).z;
            let vz = mg.velocity[g].z + b.motion.velocity(r).z;
            let (rail, rail_rate) = mg.rail[g].at(tau);
            let (lo, hi) = mg.bounds[g];
            let gap = rail - z;
            mg.gap[g] = gap.clamp(lo, hi);
            mg.rate[g] = if gap == mg.gap[g] {
                rail_rate - vz
            } else {
                0.0
            };
        }
    }

    fn strike_faults(&mut self, t: f64, feed: &mut Feed<'_, '_>) -> Result<(), Stop> {
        let due = self.schedule.due(t).to_vec();
        for f in due {
            let g = self.offsets[f.module] + f.magnet;
            self.magnets.channel[g].strike(f.kind, self.magnets.gap[g]);
            if self.magnets.channel[g].open {
                self.magnets.current[g] = 0.0;
            }
            feed.event(&Event {
                time: t,
                kind: EventKind::Fault,
                level: EventLevel::Warn,
                module: Some(f.module),
                magnet: Some(f.magnet),
                message: format!("{} on magnet {}", f.kind.name(), f.magnet + 1),
            })
            .map_err(Stop::Recorder)?;
        }
        Ok(())
    }

    /// Logs the trips of the last electrical step, at time `t`.
    fn report_trips(&mut self, t: f64, feed: &mut Feed<'_, '_>) -> Result<(), Stop> {
        let limit = self.setup.vehicle.protection.trip_current;
        for (g, current) in self.trips.drain(..) {
            let (module, magnet) = self.magnets.owner[g];
            feed.event(&Event {
                time: t,
                kind: EventKind::Trip,
                level: EventLevel::Warn,
                module: Some(module),
                magnet: Some(magnet),
                message: format!(
                    "over-current trip on magnet {} at {current:.1} A (threshold {limit:.0} A): de-exciting",
                    magnet + 1
                ),
            })
            .map_err(Stop::Recorder)?;
        }
        Ok(())
    }

    /// Samples the sensors and runs every controller.
    fn control(&mut self, t: f64) {
        let reference = self.setup.reference_at(t);
        let period = self.control_period() as f64 * self.setup.steps.dt;
        for (c, carrier) in self.setup.vehicle.carriers.iter().enumerate() {
            let off = self.offsets[c];
            self.readings.clear();
            for p in &carrier.points {
                let g = off + p.sensor;
                let (gap, rate) = (self.magnets.gap[g], self.magnets.rate[g]);
                let reading = match self.magnets.channel[g].sensor {
                    SensorState::Healthy => Reading { gap, rate },
                    SensorState::Stuck { gap } => Reading { gap, rate: 0.0 },
                    SensorState::Noisy { std_dev } => Reading {
                        gap: gap + std_dev * self.magnets.noise[g].normal(),
                        rate,
                    },
                };
                self.readings.push(reading);
            }
            let n = carrier.magnet_x.len();
            let out = &mut self.outputs[..n];
            self.controllers[c].update(
                &self.readings,
                &self.magnets.current[off..off + n],
                reference,
                period,
                out,
            );
            self.magnets.command[off..off + n].copy_from_slice(out);
        }
    }

    /// Advances every coil over `[t, t + h]` and fills the samples at `t`;
    /// the protection watches each current at `t + h`.
    fn advance_coils(&mut self, t: f64, tau: f64, h: f64) {
        let dc = self.setup.vehicle.dc_voltage;
        let coil = self.setup.vehicle.coil;
        let protection = self.setup.vehicle.protection;
        let period = self.control_period() as f64 * h;
        let chopper = self.setup.chopper;
        let averaged = AveragedChopper { dc_voltage: dc };
        let stepper = coil.stepper();
        let mg = &mut self.magnets;
        for g in 0..mg.gap.len() {
            let a1 = mg.gap_ahead(g, &self.bodies[mg.owner[g].0], tau, h);
            let (a0, i0, cmd, channel) = (mg.gap[g], mg.current[g], mg.command[g], mg.channel[g]);
            let cap = match protection.current_limit {
                Some(_) => {
                    let l = coil.magnet.incremental_inductance(i0, coil.gap(a0));
                    protection.voltage_cap(i0, coil.magnet.resistance, l, period)
                }
                None => f64::INFINITY,
            };
            let (healthy, saturated) = averaged.output(cmd.min(cap));
            let v = channel.chopper_output(healthy, dc);
            let adv = match (channel.open, chopper) {
                (true, _) => Advance::OPEN,
                (false, ChopperModel::Averaged) => stepper.advance(i0, v, a0, a1, h),
                (false, ChopperModel::Pwm { carrier_frequency }) => {
                    let pwm = PwmChopper {
                        dc_voltage: dc,
                        carrier_frequency,
                    };
                    coil.advance_pattern(i0, a0, a1, h, |piece| pwm.pattern(v, t, h, piece))
                }
            };
            if mg.channel[g].trip.observe(&protection, t + h, adv.current) {
                self.trips.push((g, adv.current));
            }
            mg.current[g] = adv.current;
            mg.impulse[g] += adv.impulse;
            mg.force[g] = adv.impulse / h;
            mg.samples[g] = MagnetSample {
                gap: a0,
                current: i0,
                voltage: adv.volt_seconds / h,
                force: adv.force,
                command: cmd,
                health: if channel.is_faulty() {
                    MagnetHealth::Failed
                } else if saturated {
                    MagnetHealth::Saturated
                } else {
                    MagnetHealth::Healthy
                },
            };
        }
    }

    /// Advances each body's predicted motion by `h` under this step's mean
    /// magnet forces and its held forces.
    fn advance_motion(&mut self, tau: f64, h: f64) {
        let gravity = self.world.gravity();
        let total = &mut self.scratch;
        total.clear();
        total.extend(self.bodies.iter().map(|b| (b.force, b.torque)));
        for g in 0..self.magnets.gap.len() {
            let c = self.magnets.owner[g].0;
            let f = Vector::new(0.0, 0.0, self.magnets.force[g]);
            total[c].0 += f;
            total[c].1 += self.magnets.lever[g].cross(f);
        }
        for (k, (sp, spec)) in self
            .springs
            .iter_mut()
            .zip(&self.setup.vehicle.springs)
            .enumerate()
        {
            let (bc, bcar) = (&self.bodies[sp.carrier], &self.bodies[sp.car]);
            let (r_c, r_car) = sp.lever;
            let compression = sp.compression + sp.rate * tau + bc.motion.displacement(r_c).z
                - bcar.motion.displacement(r_car).z;
            let rate = sp.rate + bc.motion.velocity(r_c).z - bcar.motion.velocity(r_car).z;
            let f = spec.force(compression, rate);
            self.spring_forces[k] = f;
            // The mean over the step: the spring at its middle, the rate
            // moved on by last step's accelerations.
            let accel =
                (bc.accel + bc.alpha.cross(r_c)).z - (bcar.accel + bcar.alpha.cross(r_car)).z;
            let f_mid = f + (spec.stiffness * rate + spec.damping * accel) * h / 2.0;
            sp.impulse += f_mid * h;
            let down = Vector::new(0.0, 0.0, -f_mid);
            total[sp.carrier].0 += down;
            total[sp.carrier].1 += r_c.cross(down);
            total[sp.car].0 -= down;
            total[sp.car].1 -= r_car.cross(down);
        }
        for (b, &(f, tq)) in self.bodies.iter_mut().zip(total.iter()) {
            let (a, alpha) = b.mobility.accel(f, tq, gravity);
            b.motion.advance(a, alpha, h);
            b.accel = a;
            b.alpha = alpha;
        }
    }

    /// Every state the step integrated, and what the controllers and the
    /// force law made of it, must be finite: the first that is not stops
    /// the run, named with its module and magnet (or body) and quantity.
    fn check_finite(&mut self) -> Result<(), Stop> {
        let m = &self.magnets;
        for g in 0..m.current.len() {
            let quantities = [
                ("controller command", m.command[g], "V"),
                ("current", m.current[g], "A"),
                ("gap", m.gap[g], "m"),
                ("gap rate", m.rate[g], "m/s"),
                ("force", m.force[g], "N"),
                ("impulse", m.impulse[g], "N·s"),
            ];
            if let Some((what, x, unit)) = quantities.into_iter().find(|q| !q.1.is_finite()) {
                let (c, j) = m.owner[g];
                self.summary.diverged(self.summary.point_of(c, j));
                return Err(Stop::Diverged {
                    module: Some(c),
                    magnet: Some(j),
                    reason: format!("non-finite {what} {x} {unit}"),
                });
            }
        }
        for (k, b) in self.bodies.iter().enumerate() {
            let quantities = [
                ("displacement", b.motion.dx),
                ("velocity change", b.motion.dv),
                ("rotation", b.motion.dtheta),
                ("angular velocity change", b.motion.domega),
                ("acceleration", b.accel),
                ("angular acceleration", b.alpha),
            ];
            if let Some((what, v)) = quantities.into_iter().find(|q| !q.1.is_finite()) {
                let (module, body) = if self.car == Some(k) {
                    (None, "the car body".to_owned())
                } else {
                    (Some(k), format!("module {k}'s beam"))
                };
                return Err(Stop::Diverged {
                    module,
                    magnet: None,
                    reason: format!("non-finite {what} of {body}: {v:?}"),
                });
            }
        }
        Ok(())
    }

    fn apply_forces(&mut self) {
        let mech = self.setup.steps.mechanical_dt;
        self.world.reset_forces();
        for b in &self.bodies {
            // Held forces went in as (force, torque) about the centre.
            self.world.add_force(b.handle, b.force, b.state.com);
            let rb = &mut self.world.physics.bodies[b.handle];
            rb.add_torque(b.torque, false);
        }
        for g in 0..self.magnets.gap.len() {
            let c = self.magnets.owner[g].0;
            let f = Vector::new(0.0, 0.0, self.magnets.impulse[g] / mech);
            self.world
                .add_force(self.bodies[c].handle, f, self.magnets.point[g]);
        }
        for sp in &self.springs {
            let f = Vector::new(0.0, 0.0, sp.impulse / mech);
            self.world
                .add_force(self.bodies[sp.carrier].handle, -f, sp.at.0);
            self.world.add_force(self.bodies[sp.car].handle, f, sp.at.1);
        }
    }

    /// Contact events and counts from the contact forces of a rapier step.
    fn track_contacts(
        &mut self,
        touched: &[(ContactPoint, f64)],
        feed: &mut Feed<'_, '_>,
    ) -> Result<(), Stop> {
        let t = self.time();
        for k in 0..self.contacts.len() {
            let point = self.contacts[k].point;
            let force = touched.iter().find(|(p, _)| *p == point).map(|p| p.1);
            if let Some(change) = self.contacts[k].update(force, t) {
                let event = self.contact_event(point, change, t);
                feed.event(&event).map_err(Stop::Recorder)?;
            }
        }
        Ok(())
    }

    /// The event of a contact change, counted in the summary.
    fn contact_event(&mut self, point: ContactPoint, change: ContactChange, t: f64) -> Event {
        let (module, magnet, kind, level, message) = match (point, change) {
            (ContactPoint::Rail { carrier, magnet }, ContactChange::Touched(f)) => {
                self.summary
                    .rail_contact(self.summary.point_of(carrier, magnet));
                let message = format!("magnet {} struck the rail ({f:.0} N)", magnet + 1);
                (
                    carrier,
                    Some(magnet),
                    EventKind::RailContact,
                    EventLevel::Error,
                    message,
                )
            }
            (ContactPoint::Rail { carrier, magnet }, ContactChange::Lost) => {
                let message = format!("magnet {} left the rail", magnet + 1);
                (
                    carrier,
                    Some(magnet),
                    EventKind::ContactLost,
                    EventLevel::Info,
                    message,
                )
            }
            (ContactPoint::Skid { carrier, skid }, change) => {
                let p = self.summary.point_of_skid(carrier, skid);
                let name = point_name(&self.setup.vehicle, p);
                let touched = matches!(change, ContactChange::Touched(_));
                self.summary.skid_contact(p, touched);
                match change {
                    ContactChange::Touched(f) => {
                        let message = format!("landed on skid {name} ({f:.0} N)");
                        (
                            carrier,
                            None,
                            EventKind::SkidContact,
                            EventLevel::Warn,
                            message,
                        )
                    }
                    ContactChange::Lost => {
                        let message = format!("lifted off skid {name}");
                        (
                            carrier,
                            None,
                            EventKind::ContactLost,
                            EventLevel::Info,
                            message,
                        )
                    }
                }
            }
        };
        Event {
            time: t,
            kind,
            level,
            module: Some(module),
            magnet,
            message,
        }
    }

    fn check_diverged(&mut self) -> Result<(), Stop> {
        if self.world.quarantined() {
            return Err(Stop::Diverged {
                module: None,
                magnet: None,
                reason: "rapier disabled a body with a non-finite state".into(),
            });
        }
        let t = self.time();
        for (c, carrier) in self.setup.vehicle.carriers.iter().enumerate() {
            let st = self.world.state(self.world.carriers[c].body);
            for (j, &x) in carrier.magnet_x.iter().enumerate() {
                let p = st.pose.transform_point(Vector::new(x, 0.0, 0.0));
                let gap = self.setup.track.under(p.x, t).0 - p.z;
                let reason = if !gap.is_finite() {
                    Some(format!("non-finite gap {gap}"))
                } else if gap > RUNAWAY_GAP {
                    Some(format!("gap runaway: {:.1} mm", gap * 1e3))
                } else if gap < -RAIL_PENETRATION {
                    Some(format!("magnet {:.1} mm into the rail", -gap * 1e3))
                } else {
                    None
                };
                if let Some(reason) = reason {
                    let point = self.summary.point_of(c, j);
                    self.summary.diverged(point);
                    return Err(Stop::Diverged {
                        module: Some(c),
                        magnet: Some(j),
                        reason,
                    });
                }
            }
        }
        Ok(())
    }

    /// The final state: gaps from the new poses, a last sample.
    fn observe_end(&mut self, feed: &mut Feed<'_, '_>) -> Result<(), Stop> {
        self.begin_step();
        let t = self.time();
        self.update_gaps(0.0);
        let coil = self.setup.vehicle.coil;
        for g in 0..self.magnets.gap.len() {
            let s = &mut self.magnets.samples[g];
            s.gap = self.magnets.gap[g];
            s.current = self.magnets.current[g];
            s.force = if self.magnets.channel[g].open {
                0.0
            } else {
                coil.force(s.current, s.gap)
            };
        }
        self.summary.observe(t, &self.magnets.samples);
        let poses = self.poses(0.0);
        feed.last_sample(&Sample {
            time: t,
            magnets: &self.magnets.samples,
            spring_forces: &self.spring_forces,
            bodies: &poses,
        })
        .map_err(Stop::Recorder)
    }

    /// Poses of the layout's bodies, `tau` into the step.
    fn poses(&self, tau: f64) -> Vec<BodyPose> {
        let v = &self.setup.vehicle;
        let moved = |b: &BodyStep| {
            let st = b.state;
            let turn = Rotation::from_scaled_axis(st.angvel * tau + b.motion.dtheta);
            let com = st.com + st.linvel * tau + b.motion.dx;
            Pose::from_parts(
                com + turn * (st.pose.translation - st.com),
                (turn * st.pose.rotation).normalize(),
            )
        };
        let pose = |p: Pose| BodyPose {
            translation: p.translation.to_array(),
            rotation: [p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w],
        };
        let mut out = Vec::with_capacity(self.layout.bodies.len());
        out.push(pose(Pose::from_translation(Vector::new(0.0, 0.0, 0.05))));
        if let Some(car) = self.car {
            out.push(pose(moved(&self.bodies[car])));
        }
        for (c, carrier) in v.carriers.iter().enumerate() {
            let p = moved(&self.bodies[c]);
            let depth = 2.0 * MAGNET_HALF_HEIGHT + carrier.half_extents[2];
            out.push(pose(
                p * Pose::from_translation(Vector::new(0.0, 0.0, -depth)),
            ));
            for &x in &carrier.magnet_x {
                out.push(pose(
                    p * Pose::from_translation(Vector::new(x, 0.0, -MAGNET_HALF_HEIGHT)),
                ));
            }
        }
        out
    }
}

fn push_force(b: &mut BodyStep, f: Vector, at: Vector) {
    b.force += f;
    b.torque += (at - b.state.com).cross(f);
}

fn body_step(world: &SimWorld, h: RigidBodyHandle) -> BodyStep {
    BodyStep {
        handle: h,
        state: world.state(h),
        mobility: world.mobility(h),
        force: Vector::ZERO,
        torque: Vector::ZERO,
        motion: Motion::default(),
        accel: Vector::ZERO,
        alpha: Vector::ZERO,
    }
}

/// The contact points of every carrier; resting on the skids at the start
/// is not a landing.
fn world_contacts(
    world: &SimWorld,
    setup: &Setup,
    summary: &mut SummaryBuilder,
) -> Vec<ContactState> {
    let resting = matches!(setup.initial, Initial::OnSkids { .. });
    let mut out = Vec::new();
    for (c, cb) in world.carriers.iter().enumerate() {
        let rails = (0..cb.magnets.len()).map(|j| ContactPoint::Rail {
            carrier: c,
            magnet: j,
        });
        let skids = (0..cb.skids.len()).map(|k| ContactPoint::Skid {
            carrier: c,
            skid: k,
        });
        for point in rails.chain(skids) {
            let touching = resting && matches!(point, ContactPoint::Skid { .. });
            if let (true, ContactPoint::Skid { carrier, skid }) = (touching, point) {
                summary.rest_on_skid(summary.point_of_skid(carrier, skid));
            }
            out.push(ContactState {
                point,
                touching,
                last: 0.0,
            });
        }
    }
    out
}

/// The name of suspension point `point` (in the summary's order).
fn point_name(v: &Vehicle, point: usize) -> String {
    v.carriers
        .iter()
        .flat_map(|c| c.points.iter())
        .nth(point)
        .map_or_else(|| point.to_string(), |p| p.name.clone())
}

/// Why the inner loop stopped.
enum Stop {
    Diverged {
        module: Option<usize>,
        magnet: Option<usize>,
        reason: String,
    },
    Recorder(RecorderError),
}
