use super::*;
use crate::vehicle::{CarModel, Vehicle};
use maglev_model::ModuleParams;
use rapier3d::math::Vector;

/// The reconciliation reproduces the exact motion under a force and
/// torque held over a step: `x0 + v0 H + ½ a H²`, for any solver
/// substep count (it relies on rapier's `c_N = (N+1)/(2N)`).
#[test]
fn corrected_step_is_exact_for_a_held_force() {
    let v = Vehicle::module(&ModuleParams::cms3(), CarModel::Body);
    for n in [1, 4, 7] {
        let mut w = WorldBuilder::new(&v).step(1e-3).solver_substeps(n).build();
        let car = w.car.unwrap();
        let beam = w.carriers[0].body;
        // Give the car a velocity, then hold an off-centre force on it.
        w.physics.bodies[car].set_linvel(Vector::new(0.0, 0.0, 0.01), true);
        w.physics.bodies[car].set_angvel(Vector::new(0.0, 0.002, 0.0), true);
        for _ in 0..3 {
            let s0 = w.state(car);
            let m = w.mobility(car);
            let force = Vector::new(0.0, 0.0, 3.0e4);
            let at = s0.com + Vector::new(0.9, 0.0, 0.0);
            w.reset_forces();
            w.add_force(car, force, at);
            // Hold the beam up so that nothing touches anything.
            let lift = w.mobility(beam).mass * maglev_model::G;
            w.add_force(beam, Vector::new(0.0, 0.0, lift), w.state(beam).com);
            let (a, alpha) = m.accel(force, (at - s0.com).cross(force), w.gravity());
            let mut motion = Motion::default();
            motion.advance(a, alpha, 1e-3);
            let touched = w.step(&[(car, motion)], true);
            assert!(touched.is_empty());
            let s1 = w.state(car);
            let h = 1e-3;
            let expect = s0.com + s0.linvel * h + a * (0.5 * h * h);
            // Metres of round-off on a metre-sized position: 1e-12 m.
            assert!(
                (s1.com - expect).length() < 1e-12,
                "N = {n}: {} vs {expect}",
                s1.com
            );
            assert!(
                (s1.linvel - (s0.linvel + a * h)).length() < 1e-12,
                "N = {n}"
            );
            // Pitch: ½ α H² beyond ω0 H, small-angle (1e-6 rad) exact.
            let turn = (s1.pose.rotation * s0.pose.rotation.inverse()).to_scaled_axis();
            let want = s0.angvel * h + alpha * (0.5 * h * h);
            assert!((turn - want).length() < 1e-12, "N = {n}: {turn} vs {want}");
        }
    }
}
