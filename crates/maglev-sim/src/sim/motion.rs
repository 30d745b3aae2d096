//! The bodies' predicted motion inside a mechanical step, advanced at each
//! electrical step by the magnet forces, the air springs and the held forces.

use super::Simulation;
use maglev_model::units::Force;
use rapier3d::math::Vector;

/// Adds an upward force `fz` (N) at lever arm `r` to a body's force and
/// torque. Magnets and springs pull vertically, so of `r × (0, 0, fz)`
/// only `(r_y fz, −r_x fz, 0)` is left: the full cross product, at every
/// magnet and electrical step, multiplied by zeros (the sums are the same
/// to the bit, but for the sign of a zero).
fn push_vertical(total: &mut (Vector, Vector), r: Vector, fz: f64) {
    total.0.z += fz;
    total.1.x += r.y * fz;
    total.1.y -= r.x * fz;
}

impl Simulation {
    /// Advances each body's predicted motion by `h` under this step's mean
    /// magnet forces and its held forces.
    pub(super) fn advance_motion(&mut self, tau: f64, h: f64) {
        let gravity = self.world.gravity();
        let mg = &self.magnets;
        // Each body's total summed in registers, its magnets (a carrier's
        // are contiguous) then the springs in their order: the same sums as
        // one accumulator per body in memory, without a load and store per
        // magnet.
        let total = &mut self.scratch;
        total.clear();
        total.extend(self.bodies.iter().enumerate().map(|(c, b)| {
            let mut sum = (b.force, b.torque);
            let magnets = self.magnets_of.get(c).cloned().unwrap_or_default();
            let lever = mg.lever_x[magnets.clone()]
                .iter()
                .zip(&mg.lever_y[magnets.clone()]);
            for ((&x, &y), &f) in lever.zip(&mg.force[magnets]) {
                push_vertical(&mut sum, Vector::new(x, y, 0.0), f);
            }
            sum
        }));
        // Every spring joins a carrier to the car (`hold_forces`: none
        // without one), so the car's sum, which each adds to, is held in
        // registers too.
        if let Some(car) = self.car {
            let bcar = &self.bodies[car];
            let mut car_sum = total[car];
            for (k, (sp, spec)) in self
                .springs
                .iter_mut()
                .zip(&self.setup.vehicle.springs)
                .enumerate()
            {
                debug_assert_eq!(sp.car, car);
                let bc = &self.bodies[sp.carrier];
                let (r_c, r_car) = sp.lever;
                let compression = sp.compression + sp.rate * tau + bc.motion.displacement(r_c).z
                    - bcar.motion.displacement(r_car).z;
                let rate = sp.rate + bc.motion.velocity(r_c).z - bcar.motion.velocity(r_car).z;
                let f = spec.force(compression, rate);
                self.spring_forces[k] = Force::from_n(f);
                // The mean over the step: the spring at its middle, the rate
                // moved on by last step's accelerations.
                let accel =
                    (bc.accel + bc.alpha.cross(r_c)).z - (bcar.accel + bcar.alpha.cross(r_car)).z;
                let f_mid = f + (spec.stiffness * rate + spec.damping * accel) * h / 2.0;
                sp.impulse += f_mid * h;
                push_vertical(&mut total[sp.carrier], r_c, -f_mid);
                push_vertical(&mut car_sum, r_car, f_mid);
            }
            total[car] = car_sum;
        }
        for (b, &(f, tq)) in self.bodies.iter_mut().zip(total.iter()) {
            let (a, alpha) = b.mobility.accel(f, tq, gravity);
            b.motion.advance(a, alpha, h);
            b.accel = a;
            b.alpha = alpha;
        }
    }
}
