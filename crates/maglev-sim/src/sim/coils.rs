//! The coils over one electrical step: the chopper's voltage from the
//! held command, the current and force over the step, the protection.

use super::Simulation;
use crate::coil::Advance;
use crate::recorder::{MagnetHealth, MagnetSample};
use crate::setup::ChopperModel;
use maglev_control::chopper::AveragedChopper;
use maglev_control::pwm::PwmChopper;
use maglev_model::units::{Current, Force, Gap, Voltage};

impl Simulation {
    /// Advances every coil over `[t, t + h]` and fills the samples at `t`;
    /// the protection watches each current at `t + h`. The averaged
    /// choppers' coils are stepped together ([`Stepper::advance_all`]):
    /// first every magnet's voltage and gaps, then all the steps, then what
    /// each did.
    ///
    /// [`Stepper::advance_all`]: crate::coil::Stepper::advance_all
    pub(super) fn advance_coils(&mut self, t: f64, tau: f64, h: f64) {
        self.coil_inputs(tau, h);
        let coil = self.setup.vehicle.coil;
        let mg = &mut self.magnets;
        match self.setup.chopper {
            ChopperModel::Averaged => coil.stepper().advance_all(&mut mg.batch, h),
            ChopperModel::Pwm { carrier_frequency } => {
                let pwm = PwmChopper {
                    dc_voltage: self.setup.vehicle.dc_voltage,
                    carrier_frequency,
                };
                let b = &mut mg.batch;
                for g in 0..b.current.len() {
                    let (i0, v) = (b.current[g], b.voltage[g]);
                    let (a0, a1) = (b.gap_start[g], b.gap_end[g]);
                    b.advance[g] =
                        coil.advance_pattern(i0, a0, a1, h, |piece| pwm.pattern(v, t, h, piece));
                }
            }
        }
        self.coil_outputs(t, h);
    }

    /// Every coil's current, voltage (the chopper's output of the held
    /// command under the protection's cap) and gaps over the step, into
    /// the batch; whether its chopper saturated.
    fn coil_inputs(&mut self, tau: f64, h: f64) {
        let dc_voltage = self.setup.vehicle.dc_voltage;
        let dc = dc_voltage.v();
        let coil = self.setup.vehicle.coil;
        let protection = self.setup.vehicle.protection;
        let period = self.control_period() as f64 * h;
        let averaged = AveragedChopper { dc_voltage };
        let mg = &mut self.magnets;
        for (range, b) in self.magnets_of.iter().zip(&self.bodies) {
            for g in range.clone() {
                mg.batch.gap_end[g] = mg.gap_ahead(g, b, tau, h);
            }
        }
        mg.batch.current.copy_from_slice(&mg.current);
        mg.batch.gap_start.copy_from_slice(&mg.gap);
        let inputs = mg.command.iter().zip(&mg.current).zip(&mg.gap);
        let outputs = mg.batch.voltage.iter_mut().zip(&mut mg.saturated);
        for (((&cmd, &i0), &a0), (channel, (v, sat))) in inputs.zip(mg.channel.iter().zip(outputs))
        {
            let cap = match protection.current_limit {
                Some(_) => {
                    let l = coil.magnet.incremental_inductance(i0, coil.gap(a0));
                    protection.voltage_cap(i0, coil.magnet.resistance, l, period)
                }
                None => f64::INFINITY,
            };
            let (healthy, saturated) = averaged.output(cmd.min(cap));
            *v = channel.chopper_output(healthy, dc);
            *sat = saturated;
        }
    }

    /// What each coil's step did: its current and impulse, the protection's
    /// watch, the sample at `t` (a broken coil has no current or force).
    fn coil_outputs(&mut self, t: f64, h: f64) {
        let protection = self.setup.vehicle.protection;
        let mg = &mut self.magnets;
        // Slices of one length, so that the loop indexes them unchecked.
        let n = mg.gap.len();
        let (gap, command, saturated) = (&mg.gap[..n], &mg.command[..n], &mg.saturated[..n]);
        let (advance, channels) = (&mg.batch.advance[..n], &mut mg.channel[..n]);
        let (current, impulse, force) = (
            &mut mg.current[..n],
            &mut mg.impulse[..n],
            &mut mg.force[..n],
        );
        let samples = &mut mg.samples[..n];
        for g in 0..n {
            let channel = &mut channels[g];
            let adv = if channel.open {
                Advance::OPEN
            } else {
                advance[g]
            };
            // The sample's health is the channel's over the step, before
            // the protection sees its end.
            let health = if channel.is_faulty() {
                MagnetHealth::Failed
            } else if saturated[g] {
                MagnetHealth::Saturated
            } else {
                MagnetHealth::Healthy
            };
            if channel.trip.observe(&protection, t + h, adv.current) {
                self.trips.push((g, adv.current));
            }
            samples[g] = MagnetSample {
                gap: Gap::from_m(gap[g]),
                current: Current::from_a(current[g]),
                voltage: Voltage::from_v(adv.volt_seconds / h),
                force: Force::from_n(adv.force),
                command: Voltage::from_v(command[g]),
                health,
            };
            current[g] = adv.current;
            impulse[g] += adv.impulse;
            force[g] = adv.impulse / h;
        }
    }
}
