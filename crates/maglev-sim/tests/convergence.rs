//! Convergence in the step, and the accuracy of the default multirate step
//! (0.1 ms electrical, 1 ms rapier) against a quarter of it. The controllers
//! keep their 10 kHz: the sample rate is the plant's, the steps are numerics.

mod common;

use common::{max_excursion, max_gap_difference};
use maglev_control::chopper::FaultKind;
use maglev_control::FaultMode;
use maglev_model::{Gap, ModuleParams};
use maglev_sim::vehicle::CarModel;
use maglev_sim::Setup;

/// Runs `setup` at 1, 1/2 and 1/4 of its steps; the gap differences
/// between successive refinements.
fn halvings(setup: &Setup) -> (f64, f64) {
    let runs: Vec<_> = [1.0, 2.0, 4.0]
        .iter()
        .map(|&k| {
            let mut s = setup.clone();
            s.steps = s.steps.refined(k);
            let (mem, result) = common::run(s, 1e-3);
            result.unwrap();
            mem
        })
        .collect();
    (
        max_gap_difference(&runs[0], &runs[1]),
        max_gap_difference(&runs[1], &runs[2]),
    )
}

#[test]
fn results_converge_as_the_step_halves() {
    let p = ModuleParams::cms3();
    // A 0.5 mm reference step with the car as a load: smooth, no contacts.
    let mut step = Setup::module(&p, CarModel::Load);
    step.gap_reference = Gap::from_m(0.0085);
    step.steps.duration = maglev_model::Time::from_s(0.2);
    let (d1, d2) = halvings(&step);
    eprintln!("reference step: successive differences {d1:.3e}, {d2:.3e}");
    // Second order: the ratio is 0.25 (observed 0.251); 0.3 allows for the
    // round-off in differences of 1e-9 m.
    assert!(d2 <= 0.3 * d1, "reference step: {d1:.3e} then {d2:.3e}");
    // A coil break with the car body on its springs: the force of magnet 1
    // vanishes at once, the springs and the car follow at rapier's step.
    let brk = Setup::module(&p, CarModel::Body).with_mode(
        0.05,
        0,
        FaultMode::new(1).unwrap(),
        FaultKind::MagnetOpen,
    );
    let mut brk = brk;
    brk.steps.duration = maglev_model::Time::from_s(0.4);
    let (e1, e2) = halvings(&brk);
    eprintln!("coil break: successive differences {e1:.3e}, {e2:.3e}");
    // Second order too (observed ratio 0.25); 0.35 allows for the fault
    // instant, a force discontinuity inside a rapier step at every
    // refinement.
    assert!(e2 <= 0.35 * e1, "coil break: {e1:.3e} then {e2:.3e}");
    assert!(e1 > 0.0 && d1 > 0.0, "the refinements must differ at all");
}

/// The default step against a quarter of it: the largest gap deviation of
/// any magnet at any time within 1 % of the largest gap excursion, for the
/// module scenario and the vehicle cruise (irregular track, 20 m/s, a
/// chopper failure).
#[test]
fn default_step_is_within_one_percent_of_a_quarter_step() {
    for (name, duration) in [("default.toml", 1.0), ("vehicle-cruise.toml", 1.3)] {
        let setup = common::scenario(name, Some(duration));
        let nominal = setup.vehicle.nominal_gap.m();
        let mut fine = setup.clone();
        fine.steps = fine.steps.refined(4.0);
        let (coarse, r1) = common::run(setup, 1e-3);
        let (fine, r2) = common::run(fine, 1e-3);
        let (s1, s2) = (r1.unwrap(), r2.unwrap());
        assert!(s1.all_levitated() && s2.all_levitated(), "{s1}{s2}");
        let excursion = max_excursion(&fine, nominal);
        let deviation = max_gap_difference(&coarse, &fine);
        eprintln!("{name}: deviation {deviation:.3e} m of excursion {excursion:.3e} m");
        // The brief's 1 % of the gap excursion (observed: 1.5e-4 of it for
        // the module's coil break, 2.4e-6 for the vehicle's cruise).
        assert!(
            deviation <= 0.01 * excursion,
            "{name}: {deviation:.3e} of {excursion:.3e}"
        );
        // And the peak excursions themselves agree to 1 %.
        let peak = max_excursion(&coarse, nominal);
        assert!(
            (peak - excursion).abs() <= 0.01 * excursion,
            "{name}: {peak:.4e} vs {excursion:.4e}"
        );
    }
}
