//! The magnets' state, and their gaps and gap rates at each electrical
//! step from the bodies' predicted motion and the rail under them.

use super::bodies::BodyStep;
use super::Simulation;
use crate::coil::Batch;
use crate::fault::Channel;
use crate::recorder::{MagnetHealth, MagnetSample};
use crate::setup::Setup;
use crate::track::RailSpan;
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
    pub(super) noise: Vec<SplitMix64>,
    /// Carrier of each magnet and its local index.
    pub(super) owner: Vec<(usize, usize)>,
    /// World pole-face point, lever arm and velocity at the step start.
    pub(super) point: Vec<Vector>,
    pub(super) lever: Vec<Vector>,
    pub(super) velocity: Vec<Vector>,
    /// Range the predicted gap may take in a step: the rail (0) and the
    /// skids (the skid gap) stop it, the prediction knowing no contacts.
    pub(super) bounds: Vec<(f64, f64)>,
    /// The rail under each magnet over the mechanical step.
    pub(super) rail: Vec<RailSpan>,
    /// Gap and gap rate at the current electrical step.
    pub(super) gap: Vec<f64>,
    pub(super) rate: Vec<f64>,
    /// Impulse over the current mechanical step (N·s).
    pub(super) impulse: Vec<f64>,
    /// Mean force over the current electrical step (N).
    pub(super) force: Vec<f64>,
    pub(super) samples: Vec<MagnetSample>,
    /// The coils' step inputs and results (`coils.rs`), and whether each
    /// chopper saturated this electrical step.
    pub(super) batch: Batch,
    pub(super) saturated: Vec<bool>,
}

impl Magnets {
    /// The gap of magnet `g` at `t + h`: this step's predicted motion of its
    /// body `b` plus last step's acceleration at the magnet (second order in
    /// `h`), bounded by the rail and the skids. Keeps the rail under it at
    /// `t + h` for the next step's gaps.
    pub(super) fn gap_ahead(&self, g: usize, b: &BodyStep, tau: f64, h: f64) -> f64 {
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
            noise: rng_seeds.into_iter().map(SplitMix64::new).collect(),
            owner,
            point: vec![Vector::ZERO; n],
            lever: vec![Vector::ZERO; n],
            velocity: vec![Vector::ZERO; n],
            bounds: vec![(0.0, v.skid_gap.m()); n],
            rail: vec![RailSpan::default(); n],
            gap: vec![gap; n],
            rate: vec![0.0; n],
            impulse: vec![0.0; n],
            force: vec![0.0; n],
            samples: vec![rest; n],
            batch: Batch::new(n),
            saturated: vec![false; n],
        }
    }
}

impl Simulation {
    /// Gaps and rates at time `t`, `tau` into the mechanical step: carrier
    /// by carrier, so that each body's motion is read once for its magnets.
    pub(super) fn update_gaps(&mut self, tau: f64) {
        let mg = &mut self.magnets;
        for (range, b) in self.magnets_of.iter().zip(&self.bodies) {
            // Slices of one length, so that the loop indexes them unchecked.
            let (range, n) = (range.clone(), range.len());
            let (lever, point) = (&mg.lever[range.clone()], &mg.point[range.clone()]);
            let (velocity, rails) = (&mg.velocity[range.clone()], &mg.rail[range.clone()]);
            let bounds = &mg.bounds[range.clone()];
            let (gaps, rates) = (&mut mg.gap[range.clone()], &mut mg.rate[range]);
            for g in 0..n {
                let r = lever[g];
                let z = point[g].z + velocity[g].z * tau + b.motion.displacement(r).z;
                let vz = velocity[g].z + b.motion.velocity(r).z;
                let (rail, rail_rate) = rails[g].at(tau);
                let (lo, hi) = bounds[g];
                let gap = rail - z;
                gaps[g] = gap.clamp(lo, hi);
                rates[g] = if gap == gaps[g] { rail_rate - vz } else { 0.0 };
            }
        }
    }
}
