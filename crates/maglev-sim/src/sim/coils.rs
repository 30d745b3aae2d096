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
    /// the protection watches each current at `t + h`.
    pub(super) fn advance_coils(&mut self, t: f64, tau: f64, h: f64) {
        let dc_voltage = self.setup.vehicle.dc_voltage;
        let dc = dc_voltage.v();
        let coil = self.setup.vehicle.coil;
        let protection = self.setup.vehicle.protection;
        let period = self.control_period() as f64 * h;
        let chopper = self.setup.chopper;
        let averaged = AveragedChopper { dc_voltage };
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
                        dc_voltage,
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
                gap: Gap::from_m(a0),
                current: Current::from_a(i0),
                voltage: Voltage::from_v(adv.volt_seconds / h),
                force: Force::from_n(adv.force),
                command: Voltage::from_v(cmd),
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
}
