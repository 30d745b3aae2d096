//! The magnets' state, and their gaps and gap rates at each electrical
//! step from the bodies' predicted motion and the rail under them.

use super::bodies::BodyStep;
use super::Simulation;
use crate::coil::Batch;
use crate::fault::Channel;
use crate::recorder::{MagnetHealth, MagnetSample};
use crate::setup::Setup;
use crate::track::RailSpan;
use crate::wide::with_avx;
use maglev_model::rng::SplitMix64;
use maglev_model::units::{Current, Force, Gap, Voltage};
use rapier3d::math::Vector;

/// Per-magnet state and the quantities of the current electrical step.
#[derive(Debug, Clone)]
pub(super) struct Magnets {
    pub(super) current: Vec<f64>,
    /// Controller command (V), held between samples.
    pub(super) command: Vec<f64>,
    pub(super) channel: Vec<Channel>,
    /// The channels that are not [plain](Channel::is_plain), in order:
    /// only these need their chopper's fault and their protection's watch
    /// looked at while every current stays at or below the trip threshold.
    pub(super) irregular: Vec<usize>,
    pub(super) noise: Vec<SplitMix64>,
    /// Carrier of each magnet and its local index.
    pub(super) owner: Vec<(usize, usize)>,
    /// World pole-face point at the step start.
    pub(super) point: Vec<Vector>,
    /// What the gaps need of the point, its velocity and its lever arm at
    /// the step start, one array per component (every magnet's gap at
    /// every electrical step is a loop over them, four magnets at a time):
    /// the point's height, its vertical velocity, the lever arm's x and y.
    pub(super) height: Vec<f64>,
    pub(super) climb: Vec<f64>,
    pub(super) lever_x: Vec<f64>,
    pub(super) lever_y: Vec<f64>,
    /// Range the predicted gap may take in a step: the rail (0) and the
    /// skids (the skid gap) stop it, the prediction knowing no contacts.
    pub(super) low: Vec<f64>,
    pub(super) high: Vec<f64>,
    /// The rail under each magnet over the mechanical step, and whether it
    /// is flat under all of them.
    pub(super) rail: Vec<RailSpan>,
    pub(super) flat: bool,
    /// The rail's height and rate under each magnet at the current
    /// electrical step, and its height at the step's end; all zero while
    /// `zero_rails` (so not filled again while the rail stays flat).
    rail_height: Vec<f64>,
    rail_rate: Vec<f64>,
    rail_ahead: Vec<f64>,
    zero_rails: bool,
    /// Gap and gap rate at the current electrical step.
    pub(super) gap: Vec<f64>,
    pub(super) rate: Vec<f64>,
    /// Impulse over the current mechanical step (N·s).
    pub(super) impulse: Vec<f64>,
    /// Mean force over the current electrical step (N).
    pub(super) force: Vec<f64>,
    /// The last electrical step's samples, made by
    /// [`Magnets::fill_samples`] when they are wanted; and what they hold
    /// that the step changes: the current at its start and the health.
    pub(super) samples: Vec<MagnetSample>,
    pub(super) start_current: Vec<f64>,
    pub(super) health: Vec<MagnetHealth>,
    /// The coils' step inputs and results (`coils.rs`), and whether each
    /// chopper saturated this electrical step.
    pub(super) batch: Batch,
    pub(super) saturated: Vec<bool>,
}

impl Magnets {
    /// Finds the channels that are not plain again, after a fault or a
    /// change in a protection's watch.
    pub(super) fn refresh_irregular(&mut self) {
        self.irregular.clear();
        let plain = self.channel.iter().map(Channel::is_plain);
        self.irregular
            .extend(plain.enumerate().filter(|&(_, p)| !p).map(|(g, _)| g));
    }

    /// The samples of the last electrical step `h`, at its start `t`: gap,
    /// current, the voltage applied over it, the force at `t`, the command
    /// and the health.
    pub(super) fn fill_samples(&mut self, h: f64) {
        let adv = &self.batch.advance;
        for (g, s) in self.samples.iter_mut().enumerate() {
            *s = MagnetSample {
                gap: Gap::from_m(self.gap[g]),
                current: Current::from_a(self.start_current[g]),
                voltage: Voltage::from_v(adv.volt_seconds[g] / h),
                force: Force::from_n(adv.force[g]),
                command: Voltage::from_v(self.command[g]),
                health: self.health[g],
            };
        }
    }

    /// `n` magnets at rest at `gap` with currents `current`; the noise of a
    /// sensor fault is seeded from its fault.
    pub(super) fn new(setup: &Setup, gap: f64, current: Vec<f64>) -> Self {
        let v = &setup.vehicle;
        let n = v.magnet_count();
        let offsets = v.magnet_offsets();
        let mut rng_seeds = vec![0u64; n];
        for f in &setup.faults {
            rng_seeds[offsets[f.module] + f.magnet] = f.rng_seed;
        }
        let owner = v
            .carriers
            .iter()
            .enumerate()
            .flat_map(|(c, carrier)| (0..carrier.magnet_x.len()).map(move |j| (c, j)))
            .collect();
        let rest = MagnetSample {
            gap: Gap::from_m(gap),
            current: Current::ZERO,
            voltage: Voltage::ZERO,
            force: Force::ZERO,
            command: Voltage::ZERO,
            health: MagnetHealth::Healthy,
        };
        Self {
            current,
            command: vec![0.0; n],
            channel: vec![Channel::default(); n],
            irregular: Vec::new(),
            noise: rng_seeds.into_iter().map(SplitMix64::new).collect(),
            owner,
            point: vec![Vector::ZERO; n],
            height: vec![0.0; n],
            climb: vec![0.0; n],
            lever_x: vec![0.0; n],
            lever_y: vec![0.0; n],
            low: vec![0.0; n],
            high: vec![v.skid_gap.m(); n],
            rail: vec![RailSpan::default(); n],
            flat: true,
            rail_height: vec![0.0; n],
            rail_rate: vec![0.0; n],
            rail_ahead: vec![0.0; n],
            zero_rails: true,
            gap: vec![gap; n],
            rate: vec![0.0; n],
            impulse: vec![0.0; n],
            force: vec![0.0; n],
            samples: vec![rest; n],
            start_current: vec![0.0; n],
            health: vec![MagnetHealth::Healthy; n],
            batch: Batch::new(n),
            saturated: vec![false; n],
        }
    }
}

impl Simulation {
    /// Gaps and rates at time `t`, `tau` into the mechanical step, and the
    /// gaps predicted at `t + h` (the coils' step needs them): carrier by
    /// carrier, so that each body's motion is read once for its magnets.
    ///
    /// The gap at `t + h` is this step's predicted motion of the body plus
    /// last step's acceleration at the magnet (second order in `h`). Both
    /// gaps are bounded by the rail and the skids.
    pub(super) fn update_gaps(&mut self, tau: f64, h: f64) {
        let mg = &mut self.magnets;
        if !(mg.flat && mg.zero_rails) {
            for (g, rail) in mg.rail.iter().enumerate() {
                (mg.rail_height[g], mg.rail_rate[g]) = rail.at(tau);
                mg.rail_ahead[g] = rail.at(tau + h).0;
            }
            mg.zero_rails = mg.flat;
        }
        let (magnets_of, bodies) = (&self.magnets_of, &self.bodies);
        with_avx(
            #[inline(always)]
            || {
                for (range, b) in magnets_of.iter().zip(bodies) {
                    // A module's four magnets together, in vector registers.
                    if range.len() == 4 {
                        mg.gaps_of::<4>(range.start, b, tau, h);
                    } else {
                        for g in range.clone() {
                            mg.gaps_of::<1>(g, b, tau, h);
                        }
                    }
                }
            },
        );
    }
}

impl Magnets {
    /// [`Simulation::update_gaps`] of the `N` magnets from `start` on, all
    /// on the body `b`. They are copied into arrays and back: the compiler
    /// pairs the magnets' operations in vector registers only where it
    /// knows that nothing it writes is something it reads.
    #[inline(always)]
    fn gaps_of<const N: usize>(&mut self, start: usize, b: &BodyStep, tau: f64, h: f64) {
        // The z components of the body's motion at a lever arm `(x, y)` are
        // `d.z + (θ.x y − x θ.y)`: `(d + θ × r).z` term for term.
        let (dx, dv, accel) = (b.motion.dx.z, b.motion.dv.z, b.accel.z);
        let (dtheta, domega, alpha) = (b.motion.dtheta, b.motion.domega, b.alpha);
        let r = start..start + N;
        let load = |v: &[f64]| -> [f64; N] { v[r.clone()].try_into().expect("N magnets") };
        let (height, climb) = (load(&self.height), load(&self.climb));
        let (lever_x, lever_y) = (load(&self.lever_x), load(&self.lever_y));
        let (low, high) = (load(&self.low), load(&self.high));
        let (rail_height, rail_rate) = (load(&self.rail_height), load(&self.rail_rate));
        let rail_ahead = load(&self.rail_ahead);
        let (mut gaps, mut rates, mut ends) = ([0.0; N], [0.0; N], [0.0; N]);
        for g in 0..N {
            let (x, y) = (lever_x[g], lever_y[g]);
            let displacement = dx + (dtheta.x * y - x * dtheta.y);
            let velocity = dv + (domega.x * y - x * domega.y);
            let z = height[g] + climb[g] * tau + displacement;
            let vz = climb[g] + velocity;
            let gap = rail_height[g] - z;
            let bounded = clamp(gap, low[g], high[g]);
            gaps[g] = bounded;
            rates[g] = if gap == bounded {
                rail_rate[g] - vz
            } else {
                0.0
            };
            let acc = accel + (alpha.x * y - x * alpha.y);
            let z1 =
                height[g] + climb[g] * (tau + h) + displacement + velocity * h + 0.5 * acc * h * h;
            ends[g] = clamp(rail_ahead[g] - z1, low[g], high[g]);
        }
        self.gap[r.clone()].copy_from_slice(&gaps);
        self.rate[r.clone()].copy_from_slice(&rates);
        self.batch.gap_end[r].copy_from_slice(&ends);
    }
}

/// [`f64::clamp`] for `lo <= hi` (a NaN stays NaN), without its check of
/// the bounds, which would keep the loop from being vectorised.
#[inline(always)]
fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    let x = if x < lo { lo } else { x };
    if x > hi {
        hi
    } else {
        x
    }
}
