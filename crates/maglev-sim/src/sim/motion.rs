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
#[inline(always)]
fn push_vertical(total: &mut (Vector, Vector), r: Vector, fz: f64) {
    total.0.z += fz;
    total.1.x += r.y * fz;
    total.1.y -= r.x * fz;
}

impl Simulation {
    /// Advances each body's predicted motion by `h` under this step's mean
    /// magnet forces, the air springs and its held forces. Inlined into
    /// the caller's `with_avx`: the same operations in AVX encodings.
    #[inline(always)]
    pub(super) fn advance_motion(&mut self, tau: f64, h: f64) {
        self.spring_step(tau, h);
        let gravity = self.world.gravity();
        let mg = &self.magnets;
        let mid = &self.spring_mid;
        // Each body's total summed in registers: its held forces, its
        // magnets (a carrier's are contiguous) and the springs at it in
        // their order, as one accumulator per body would have them.
        for (c, b) in self.bodies.iter_mut().enumerate() {
            let mut sum = (b.force, b.torque);
            if let Some(magnets) = self.magnets_of.get(c) {
                let lever = mg.lever_x[magnets.clone()]
                    .iter()
                    .zip(&mg.lever_y[magnets.clone()]);
                for ((&x, &y), &f) in lever.zip(&mg.force[magnets.clone()]) {
                    push_vertical(&mut sum, Vector::new(x, y, 0.0), f);
                }
            }
            for &k in self.springs_of.get(c).map_or(&[][..], |k| &k[..]) {
                push_vertical(&mut sum, self.springs[k].lever.0, -mid[k]);
            }
            // Every spring joins a carrier to the car (`hold_forces`: none
            // without one).
            if self.car == Some(c) {
                for (sp, &f_mid) in self.springs.iter().zip(mid) {
                    push_vertical(&mut sum, sp.lever.1, f_mid);
                }
            }
            let (a, alpha) = b.mobility.accel(sum.0, sum.1, gravity);
            b.motion.advance(a, alpha, h);
            b.accel = a;
            b.alpha = alpha;
        }
    }

    /// Every air spring's force, which follows the predicted motion of its
    /// two ends, at `tau` (for the samples) and its mean over the next `h`,
    /// into `spring_mid`; its impulse.
    #[inline(always)]
    fn spring_step(&mut self, tau: f64, h: f64) {
        let Some(car) = self.car else {
            return;
        };
        let bcar = &self.bodies[car];
        let specs = &self.setup.vehicle.springs;
        self.spring_mid.resize(self.springs.len(), 0.0);
        let mid = self.spring_mid.iter_mut().zip(&mut self.spring_forces);
        for ((sp, spec), (f_mid, force)) in self.springs.iter_mut().zip(specs).zip(mid) {
            debug_assert_eq!(sp.car, car);
            let bc = &self.bodies[sp.carrier];
            let (r_c, r_car) = sp.lever;
            let compression = sp.compression + sp.rate * tau + bc.motion.displacement(r_c).z
                - bcar.motion.displacement(r_car).z;
            let rate = sp.rate + bc.motion.velocity(r_c).z - bcar.motion.velocity(r_car).z;
            let f = spec.force(compression, rate);
            *force = Force::from_n(f);
            // The mean over the step: the spring at its middle, the rate
            // moved on by last step's accelerations.
            let accel =
                (bc.accel + bc.alpha.cross(r_c)).z - (bcar.accel + bcar.alpha.cross(r_car)).z;
            *f_mid = f + (spec.stiffness * rate + spec.damping * accel) * h / 2.0;
            sp.impulse += *f_mid * h;
        }
    }
}
