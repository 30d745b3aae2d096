//! The controllers: the sensors sampled (healthy, stuck or noisy) and
//! every carrier's law run, at the control rate, held in between.

use super::Simulation;
use crate::control::{Controller, Reading};
use crate::fault::SensorState;
use crate::vehicle::Carrier;
use crate::wide::with_avx;
use maglev_control::FaultMode;
use maglev_model::rng::SplitMix64;
use std::ops::Range;

/// Modules to a [`Bank`]'s lane group: one AVX register of `f64`.
const LANES: usize = 4;

/// Every module's weighted law side by side, the modules in groups of
/// [`LANES`] (the last padded with zeros), each quantity one array a group:
/// the ten laws' products are then vector operations across modules, each
/// module's sums in `WeightedLaw::voltage`'s order (the same bits), where
/// one law at a time is a chain of dependent vector additions.
#[derive(Debug, Clone)]
pub(super) struct Bank {
    modules: usize,
    /// Per group: the gain's 32 entries in its (column-major) order, the
    /// bias, the reference state (its gaps set at each sample), `α`.
    gain: Vec<[[f64; LANES]; 32]>,
    bias: Vec<[[f64; LANES]; 4]>,
    reference: Vec<[[f64; LANES]; 8]>,
    alpha: Vec<[f64; LANES]>,
    /// The law's diagonal of working actuators, all working.
    on: [f64; 4],
    /// Per group, the measured state of each module at a sample.
    state: Vec<[[f64; LANES]; 8]>,
}

impl Bank {
    /// The bank of `controllers`, if every one is a weighted law of a
    /// carrier with four magnets and two points.
    pub(super) fn of(controllers: &[Controller], carriers: &[Carrier]) -> Option<Self> {
        let fits = |(c, k): (&Carrier, &Controller)| {
            k.weighted_law().is_some() && c.magnet_x.len() == 4 && c.points.len() == 2
        };
        if controllers.is_empty() || !carriers.iter().zip(controllers).all(fits) {
            return None;
        }
        let groups = controllers.len().div_ceil(LANES);
        let mut bank = Self {
            modules: controllers.len(),
            gain: vec![[[0.0; LANES]; 32]; groups],
            bias: vec![[[0.0; LANES]; 4]; groups],
            reference: vec![[[0.0; LANES]; 8]; groups],
            alpha: vec![[0.0; LANES]; groups],
            on: FaultMode::HEALTHY.switch_diagonal().into(),
            state: vec![[[0.0; LANES]; 8]; groups],
        };
        for (m, k) in controllers.iter().enumerate() {
            let law = k.weighted_law()?;
            let (group, lane) = (m / LANES, m % LANES);
            for (e, &g) in law.gain.as_slice().iter().enumerate() {
                bank.gain[group][e][lane] = g;
            }
            for i in 0..4 {
                bank.bias[group][i][lane] = law.bias[i];
            }
            for j in 0..8 {
                bank.reference[group][j][lane] = law.reference[j];
            }
            bank.alpha[group][lane] = law.alpha;
        }
        Some(bank)
    }

    /// Module `m`'s measured state `[gap 1, gap 2, rate 1, rate 2, i1..i4]`.
    #[inline(always)]
    fn set_state(&mut self, m: usize, x: [f64; 8]) {
        let (group, lane) = (m / LANES, m % LANES);
        for (j, &v) in x.iter().enumerate() {
            self.state[group][j][lane] = v;
        }
    }

    /// Every module's voltages at the gap reference `reference` (both
    /// ends), `U = L(R − αK'(X − X_ref))` as `WeightedLaw::voltage` sums it,
    /// into the commands `command` of its magnets `magnets_of`.
    #[inline(always)]
    fn voltages(&mut self, reference: f64, magnets_of: &[Range<usize>], command: &mut [f64]) {
        for group in 0..self.state.len() {
            let (x, r) = (&self.state[group], &mut self.reference[group]);
            (r[0], r[1]) = ([reference; LANES], [reference; LANES]);
            let (k, alpha) = (&self.gain[group], &self.alpha[group]);
            // Plain loops over fixed-length arrays (`array::from_fn` and
            // `map` leave calls behind here).
            let mut dx = [[0.0; LANES]; 8];
            for j in 0..8 {
                for l in 0..LANES {
                    dx[j][l] = x[j][l] - r[j][l];
                }
            }
            let mut kx = [[0.0; LANES]; 4];
            for i in 0..4 {
                for l in 0..LANES {
                    kx[i][l] = k[i][l] * dx[0][l];
                }
            }
            for j in 1..8 {
                for i in 0..4 {
                    for l in 0..LANES {
                        kx[i][l] += k[4 * j + i][l] * dx[j][l];
                    }
                }
            }
            let bias = &self.bias[group];
            let mut u = [[0.0; 4]; LANES];
            for i in 0..4 {
                for l in 0..LANES {
                    u[l][i] = (bias[i][l] - kx[i][l] * alpha[l]) * self.on[i];
                }
            }
            let modules = &magnets_of[group * LANES..self.modules.min((group + 1) * LANES)];
            for (magnets, u) in modules.iter().zip(&u) {
                command[magnets.start..magnets.start + 4].copy_from_slice(u);
            }
        }
    }
}

impl Simulation {
    /// Samples the sensors and runs every controller.
    pub(super) fn control(&mut self, t: f64) {
        let reference = self.setup.reference_at(t);
        let period = self.control_period() as f64 * self.setup.steps.dt.s();
        // A module's four commands in one AVX register where the processor
        // has it, two SSE registers where not: the same sums either way.
        with_avx(
            #[inline(always)]
            || self.control_all(reference, period),
        );
    }

    #[inline(always)]
    fn control_all(&mut self, reference: f64, period: f64) {
        if let Some(bank) = &mut self.bank {
            let mg = &mut self.magnets;
            for (m, carrier) in self.setup.vehicle.carriers.iter().enumerate() {
                let start = self.magnets_of[m].start;
                let (g1, g2) = (
                    start + carrier.points[0].sensor,
                    start + carrier.points[1].sensor,
                );
                let p1 = read(
                    mg.gap[g1],
                    mg.rate[g1],
                    mg.channel[g1].sensor,
                    &mut mg.noise[g1],
                );
                let p2 = read(
                    mg.gap[g2],
                    mg.rate[g2],
                    mg.channel[g2].sensor,
                    &mut mg.noise[g2],
                );
                let i = &mg.current[start..start + 4];
                bank.set_state(
                    m,
                    [p1.gap, p2.gap, p1.rate, p2.rate, i[0], i[1], i[2], i[3]],
                );
            }
            bank.voltages(reference, &self.magnets_of, &mut mg.command);
            return;
        }
        for (c, carrier) in self.setup.vehicle.carriers.iter().enumerate() {
            let magnets = self.magnets_of[c].clone();
            self.readings.clear();
            for p in &carrier.points {
                let g = magnets.start + p.sensor;
                let mg = &mut self.magnets;
                let sensor = mg.channel[g].sensor;
                let reading = read(mg.gap[g], mg.rate[g], sensor, &mut mg.noise[g]);
                self.readings.push(reading);
            }
            self.controllers[c].update(
                &self.readings,
                &self.magnets.current[magnets.clone()],
                reference,
                period,
                &mut self.magnets.command[magnets],
            );
        }
    }
}

/// A gap sensor's reading of `gap` and `rate` in state `sensor`.
#[inline(always)]
fn read(gap: f64, rate: f64, sensor: SensorState, noise: &mut SplitMix64) -> Reading {
    match sensor {
        SensorState::Healthy => Reading { gap, rate },
        SensorState::Stuck { gap } => Reading { gap, rate: 0.0 },
        SensorState::Noisy { std_dev } => Reading {
            gap: gap + std_dev * noise.normal(),
            rate,
        },
    }
}
