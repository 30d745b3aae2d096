//! The controllers: the sensors sampled (healthy, stuck or noisy) and
//! every carrier's law run, at the control rate, held in between.

use super::Simulation;
use crate::control::Reading;
use crate::fault::SensorState;
use crate::wide::with_avx;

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
        for (c, carrier) in self.setup.vehicle.carriers.iter().enumerate() {
            let magnets = self.magnets_of[c].clone();
            self.readings.clear();
            for p in &carrier.points {
                let g = magnets.start + p.sensor;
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
