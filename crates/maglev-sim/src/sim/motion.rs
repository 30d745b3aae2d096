//! The bodies' predicted motion inside a mechanical step, advanced at each
//! electrical step by the magnet forces, the air springs and the held forces.

use super::Simulation;
use maglev_model::units::Force;
use rapier3d::math::Vector;

impl Simulation {
    /// Advances each body's predicted motion by `h` under this step's mean
    /// magnet forces and its held forces.
    pub(super) fn advance_motion(&mut self, tau: f64, h: f64) {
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
            self.spring_forces[k] = Force::from_n(f);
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
}
