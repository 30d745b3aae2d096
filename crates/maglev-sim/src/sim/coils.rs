//! The coils over one electrical step: the chopper's voltage from the
//! held command, the current and force over the step, the protection.

use super::Simulation;
use crate::coil::{Advance, Advances};
use crate::fault::Channel;
use crate::recorder::MagnetHealth;
use crate::setup::ChopperModel;
use crate::wide::with_avx;
use maglev_control::chopper::{AveragedChopper, Protection};
use maglev_control::pwm::PwmChopper;

impl Simulation {
    /// Advances every coil over `[t, t + h]` and fills the samples at `t`;
    /// the protection watches each current at `t + h`. The averaged
    /// choppers' coils are stepped together ([`Stepper::advance_all`]):
    /// first every magnet's voltage and gaps, then all the steps, then what
    /// each did.
    ///
    /// [`Stepper::advance_all`]: crate::coil::Stepper::advance_all
    pub(super) fn advance_coils(&mut self, t: f64, h: f64) {
        self.coil_inputs(h);
        let coil = self.setup.vehicle.coil;
        let mg = &mut self.magnets;
        match self.setup.chopper {
            ChopperModel::Averaged => {
                coil.stepper()
                    .advance_all(&mg.current, &mg.gap, &mut mg.batch, h)
            }
            ChopperModel::Pwm { carrier_frequency } => {
                let pwm = PwmChopper {
                    dc_voltage: self.setup.vehicle.dc_voltage,
                    carrier_frequency,
                };
                let b = &mut mg.batch;
                for g in 0..b.voltage.len() {
                    let (i0, v) = (mg.current[g], b.voltage[g]);
                    let (a0, a1) = (mg.gap[g], b.gap_end[g]);
                    let adv =
                        coil.advance_pattern(i0, a0, a1, h, |piece| pwm.pattern(v, t, h, piece));
                    b.advance.set(g, adv);
                }
            }
        }
        self.coil_outputs(t, h);
    }

    /// Every coil's voltage over the step (the chopper's output of the held
    /// command under the protection's cap), into the batch; whether its
    /// chopper saturated. The gaps at the step's end are `update_gaps`'s.
    fn coil_inputs(&mut self, h: f64) {
        let dc_voltage = self.setup.vehicle.dc_voltage;
        let dc = dc_voltage.v();
        let coil = self.setup.vehicle.coil;
        let protection = self.setup.vehicle.protection;
        let period = self.control_period() as f64 * h;
        let averaged = AveragedChopper { dc_voltage };
        let mg = &mut self.magnets;
        if protection.current_limit.is_none() {
            // No cap: a plain channel's voltage is the command within
            // ±U_dc, every magnet's in one loop; then the faulty choppers'.
            let n = mg.command.len();
            let (command, voltage) = (&mg.command[..n], &mut mg.batch.voltage[..n]);
            let saturated = &mut mg.saturated[..n];
            with_avx(
                #[inline(always)]
                || {
                    for g in 0..n {
                        // `min` with the absent cap (`voltage_cap` is +∞), as
                        // the general path has it: a NaN command is +U_dc.
                        (voltage[g], saturated[g]) = averaged.output(command[g].min(f64::INFINITY));
                    }
                },
            );
            for &g in &mg.irregular {
                let v = &mut mg.batch.voltage[g];
                *v = mg.channel[g].chopper_output(*v, dc);
            }
            return;
        }
        let inputs = mg.command.iter().zip(&mg.current).zip(&mg.gap);
        let outputs = mg.batch.voltage.iter_mut().zip(&mut mg.saturated);
        for (((&cmd, &i0), &a0), (channel, (v, sat))) in inputs.zip(mg.channel.iter().zip(outputs))
        {
            let l = coil.magnet.incremental_inductance(i0, coil.gap(a0));
            let cap = protection.voltage_cap(i0, coil.magnet.resistance, l, period);
            let (healthy, saturated) = averaged.output(cmd.min(cap));
            *v = channel.chopper_output(healthy, dc);
            *sat = saturated;
        }
    }

    /// What each coil's step did: its current and impulse, the protection's
    /// watch, what the sample at `t` needs (a broken coil has no current or
    /// force; [`Magnets::fill_samples`] makes the samples of it).
    ///
    /// [`Magnets::fill_samples`]: super::magnets::Magnets::fill_samples
    fn coil_outputs(&mut self, t: f64, h: f64) {
        let protection = self.setup.vehicle.protection;
        let trip_current = protection.trip_current.a();
        let mg = &mut self.magnets;
        // Slices of one length, so that the loops index them unchecked.
        let n = mg.gap.len();
        let (saturated, healths) = (&mg.saturated[..n], &mut mg.health[..n]);
        // A plain channel's health is its chopper's saturation; while no
        // current is above the trip threshold, only the irregular channels
        // need the whole of `channel_output`, else every channel does.
        let currents = &mg.batch.advance.current[..n];
        let quiet = with_avx(
            #[inline(always)]
            || {
                let mut quiet = true;
                for g in 0..n {
                    healths[g] = working_health(saturated[g]);
                    quiet &= currents[g] <= trip_current;
                }
                quiet
            },
        );
        let mut watch_changed = !quiet;
        let irregular = std::mem::take(&mut mg.irregular);
        let (channels, advance) = (&mut mg.channel, &mut mg.batch.advance);
        let trips = &mut self.trips;
        let mut output = |g: usize| {
            let channel = &mut channels[g];
            let before = channel.trip;
            let health = &mut healths[g];
            if let Some(i1) = channel_output(
                channel,
                saturated[g],
                health,
                advance,
                g,
                &protection,
                t + h,
            ) {
                trips.push((g, i1));
            }
            watch_changed |= channel.trip != before;
        };
        if quiet {
            irregular.iter().for_each(|&g| output(g));
        } else {
            (0..n).for_each(output);
        }
        mg.irregular = irregular;
        if watch_changed {
            mg.refresh_irregular();
        }
        let adv = &mut mg.batch.advance;
        let (i1, step_impulse) = (&adv.current[..n], &adv.impulse[..n]);
        let (start_current, current) = (&mut mg.start_current[..n], &mut mg.current[..n]);
        let (impulse, force) = (&mut mg.impulse[..n], &mut mg.force[..n]);
        with_avx(
            #[inline(always)]
            || {
                // The step's mean force, four magnets to a division.
                for g in 0..n {
                    force[g] = step_impulse[g] / h;
                }
                start_current.copy_from_slice(current);
                current.copy_from_slice(i1);
                for g in 0..n {
                    impulse[g] += step_impulse[g];
                }
            },
        );
    }
}

/// One channel's share of [`Simulation::coil_outputs`]: a broken coil's
/// step, the health of its sample (the channel's over the step, before the
/// protection sees its end), and the protection's watch of the current at
/// `t`; the current if the protection trips.
fn channel_output(
    channel: &mut Channel,
    saturated: bool,
    health: &mut MagnetHealth,
    adv: &mut Advances,
    g: usize,
    protection: &Protection,
    t: f64,
) -> Option<f64> {
    if channel.open {
        adv.set(g, Advance::OPEN);
    }
    *health = if channel.is_faulty() {
        MagnetHealth::Failed
    } else {
        working_health(saturated)
    };
    let i1 = adv.current[g];
    channel.trip.observe(protection, t, i1).then_some(i1)
}

/// The health of a channel without a fault: whether its chopper saturated.
#[inline(always)]
fn working_health(saturated: bool) -> MagnetHealth {
    if saturated {
        MagnetHealth::Saturated
    } else {
        MagnetHealth::Healthy
    }
}
