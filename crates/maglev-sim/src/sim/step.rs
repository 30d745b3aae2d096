//! One mechanical step, in the order [`Simulation`]'s doc gives: its
//! start (bodies, magnets, rail, held forces, colliders), the electrical
//! steps inside it, and its end (forces to rapier, rapier's step, contacts,
//! divergence).

use super::bodies::body_step;
use super::error::Stop;
use super::Simulation;
use crate::feed::Feed;
use crate::recorder::Sample;
use crate::track::RailSpan;
use crate::wide::with_avx;
use maglev_model::units::Time;
use rapier3d::math::Vector;

/// A carrier whose gaps are all this far from the rail and from the skid
/// gap, at both ends of a rapier step and after the distance its magnets'
/// current speed covers in it, cannot touch either within the step: it
/// needs no contact substeps (a vehicle far from every contact coasts), and
/// on a non-flat track its colliders may lag the track's shape by up to
/// [`COLLIDER_LAG`]; nearer, they follow it exactly (m).
const NEAR_CONTACT: f64 = 3e-3;
const COLLIDER_LAG: f64 = 5e-4;

impl Simulation {
    /// One mechanical step, its electrical steps inside (see [`Simulation`]).
    pub(super) fn mechanical_step(&mut self, feed: &mut Feed<'_, '_>) -> Result<(), Stop> {
        let h = self.setup.steps.dt.s();
        let m = self.setup.steps.substeps();
        with_avx(
            #[inline(always)]
            || self.begin_step(),
        );
        for sub in 0..m {
            let t = self.time();
            let tau = sub as f64 * h;
            self.update_gaps(tau, h);
            self.strike_faults(t, feed)?;
            if self.step.is_multiple_of(self.control_period()) {
                self.control(t);
            }
            self.advance_coils(t, h);
            self.report_trips(t + h, feed)?;
            let mg = &self.magnets;
            let volt_seconds = &mg.batch.advance.volt_seconds;
            self.summary
                .observe_magnets(t, &mg.gap, &mg.start_current, volt_seconds);
            if feed.wants(t) {
                self.magnets.fill_samples(h);
                let poses = self.poses(tau);
                feed.sample(&Sample {
                    time: Time::from_s(t),
                    magnets: &self.magnets.samples,
                    spring_forces: &self.spring_forces,
                    bodies: &poses,
                })
                .map_err(Stop::Recorder)?;
            }
            with_avx(
                #[inline(always)]
                || self.advance_motion(tau, h),
            );
            self.step += 1;
        }
        self.check_finite()?;
        self.motions.clear();
        self.motions
            .extend(self.bodies.iter().map(|b| (b.handle, b.motion)));
        // Far from every contact rapier's step would find nothing to touch
        // and end where the prediction says: the bodies coast there.
        let touched = if self.near_contact {
            self.apply_forces();
            self.world.step(&self.motions, true)
        } else {
            let (world, motions) = (&mut self.world, &self.motions);
            with_avx(
                #[inline(always)]
                || world.coast(motions),
            );
            Vec::new()
        };
        self.track_contacts(&touched, feed)?;
        self.check_diverged()
    }

    /// Electrical steps per controller sample.
    pub(super) fn control_period(&self) -> u64 {
        self.setup.control_steps()
    }

    /// Reads the bodies and computes the held forces for a new step
    /// (inlined into the caller's `with_avx`).
    #[inline(always)]
    pub(super) fn begin_step(&mut self) {
        for b in &mut self.bodies {
            let a = (b.accel, b.alpha);
            *b = body_step(&self.world, b.handle);
            (b.accel, b.alpha) = a;
        }
        let v = &self.setup.vehicle;
        let t0 = self.time();
        let h = self.setup.steps.mechanical_dt.s();
        let mut near = false;
        let mg = &mut self.magnets;
        mg.flat = true;
        for (c, carrier) in v.carriers.iter().enumerate() {
            let st = self.bodies[c].state;
            let mut carrier_near = false;
            for (j, &x) in carrier.magnet_x.iter().enumerate() {
                let g = self.magnets_of[c].start + j;
                let p = st.pose.transform_point(Vector::new(x, 0.0, 0.0));
                let r = p - st.com;
                let velocity = st.linvel + st.angvel.cross(r);
                mg.point[g] = p;
                (mg.height[g], mg.climb[g]) = (p.z, velocity.z);
                (mg.lever_x[g], mg.lever_y[g]) = (r.x, r.y);
                mg.impulse[g] = 0.0;
                let rail = RailSpan::new(&self.setup.track, p.x, t0, h);
                mg.rail[g] = rail;
                mg.flat &= rail.is_flat();
                let a0 = rail.start_height() - p.z;
                (mg.low[g], mg.high[g]) = (a0.min(0.0), a0.max(v.skid_gap.m()));
                // Near at either end of the step, at its current speed: a
                // fast magnet or a rail feature passed within the step
                // must not let it coast through a contact.
                let a1 = rail.end_height() - p.z;
                let travel = velocity.z.abs() * h;
                carrier_near |= a0.min(a1) - travel < NEAR_CONTACT
                    || a0.max(a1) + travel > v.skid_gap.m() - NEAR_CONTACT;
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

    /// Moves every carrier's colliders to the rail under them.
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
                gap < NEAR_CONTACT || gap > v.skid_gap.m() - NEAR_CONTACT
            });
            let lag = if near { 0.0 } else { COLLIDER_LAG };
            self.world.shift_colliders(c, &magnets, &skids, lag);
        }
    }

    /// Hands rapier the held forces and the step's mean magnet and spring
    /// forces, at their points.
    pub(super) fn apply_forces(&mut self) {
        let mech = self.setup.steps.mechanical_dt.s();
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
}
