//! The rapier module against maglev-model's reduced ODE (docs/physics.md,
//! "The 4-magnet module"; docs/simulation.md).
//!
//! Both run seed 001's weighted law sampled at 10 kHz with a zero-order
//! hold; the reduced model is integrated by RK4 at 20 µs, the simulation at
//! its default steps (0.1 ms electrical, 1 ms rapier). Gaps are compared at
//! the end magnets (the reduced model's states c1, c2) every millisecond.

mod common;

use common::{reduced, Reduced};
use maglev_control::chopper::FaultKind;
use maglev_control::FaultMode;
use maglev_model::module::{ModuleModel, ModuleState};
use maglev_model::{Gap, ModuleParams};
use maglev_sim::recorder::EventKind;
use maglev_sim::vehicle::CarModel;
use maglev_sim::{Setup, Verdict};

/// Largest end-gap difference (m) between a simulation and the reduced
/// model over the samples before `until`, and the reduced model's largest
/// excursion from 8 mm over them.
fn compare(
    sim: &maglev_sim::memory::MemoryRecorder,
    red: &[(f64, ModuleState)],
    until: f64,
) -> (f64, f64) {
    let mut diff: f64 = 0.0;
    let mut excursion: f64 = 0.0;
    for (s, (t, x)) in sim.samples.iter().zip(red) {
        assert!(
            (s.time.s() - t).abs() < 1e-9,
            "sample times {} vs {t}",
            s.time.s()
        );
        if s.time.s() >= until {
            break;
        }
        diff = diff
            .max((s.magnets[0].gap.m() - x[0]).abs())
            .max((s.magnets[3].gap.m() - x[1]).abs());
        excursion = excursion
            .max((x[0] - 0.008).abs())
            .max((x[1] - 0.008).abs());
    }
    (diff, excursion)
}

#[test]
fn small_reference_step_agrees_with_the_reduced_model() {
    let p = ModuleParams::cms3();
    let model = ModuleModel::new(&p);
    for car in [CarModel::Load, CarModel::Body] {
        let mut setup = Setup::module(&p, car);
        setup.gap_reference = Gap::from_m(0.0085);
        setup.steps.duration = maglev_model::Time::from_s(0.4);
        let (sim, result) = common::run(setup, 1e-3);
        assert!(result.unwrap().all_levitated());
        let red = reduced(
            &model,
            &Reduced {
                reference: 0.0085,
                mode: FaultMode::HEALTHY,
                fault_time: 0.0,
                duration: 0.4,
                h: 2e-5,
                car: car == CarModel::Body,
            },
            1e-3,
        );
        let (diff, excursion) = compare(&sim, &red, f64::INFINITY);
        // The step moves the gaps by ~0.6 mm.
        assert!(excursion > 5e-4, "{excursion}");
        // Both integrate the same equations: the simulation with the exact
        // coil step and the rigid bodies sub-stepped at 0.1 ms inside
        // rapier's 1 ms, the reduced model with RK4 at 20 µs (converged:
        // 10 µs changes nothing). Observed 6e-6 (load) and 1.1e-5 (car body)
        // of the excursion, converging at second and first order in the
        // step; 1e-4 bounds them with margin and would catch any modelling
        // difference (a car centre of mass 1.2 m above its springs, for one,
        // gives 7e-4).
        let tolerance = 1e-4;
        assert!(
            diff <= tolerance * excursion,
            "{car:?}: {diff:.3e} of {excursion:.3e}"
        );
    }
}

/// Every fault mode from levitation: the modes seed 001's eigenvalues
/// accept stay levitated, the others land, and until the first contact the
/// two models agree.
#[test]
fn sixteen_fault_modes_agree_with_the_reduced_model_and_the_linear_verdict() {
    let p = ModuleParams::cms3();
    let model = ModuleModel::new(&p);
    let tolerated = [0u8, 1, 2, 4, 5, 6, 8, 9, 10];
    for car in [CarModel::Load, CarModel::Body] {
        for mode in FaultMode::all() {
            let mut setup = Setup::module(&p, car).with_mode(0.05, 0, mode, FaultKind::SwitchOpen);
            setup.steps.duration = maglev_model::Time::from_s(1.0);
            let (sim, result) = common::run(setup, 1e-3);
            let summary = result.unwrap();
            let red = reduced(
                &model,
                &Reduced {
                    reference: 0.008,
                    mode,
                    fault_time: 0.05,
                    duration: 1.0,
                    h: 2e-5,
                    car: car == CarModel::Body,
                },
                1e-3,
            );
            let contact = sim
                .events
                .iter()
                .find(|e| matches!(e.kind, EventKind::SkidContact | EventKind::RailContact))
                .map_or(f64::INFINITY, |e| e.time.s());
            // Up to 5 ms before the first contact both are contact-free
            // (rapier's contacts act within its 0.2 mm prediction distance,
            // the reduced model's penalty skids from 16 mm on).
            let (diff, excursion) = compare(&sim, &red, contact - 5e-3);
            // Contact-free the two agree as in the small step; the landing
            // modes fall at up to 0.4 m/s, where the air-spring forces vary
            // most over rapier's step (observed 3e-5 of the excursion with
            // the load, 3.4e-4 with the car body): 2e-3.
            assert!(
                diff <= 2e-3 * excursion.max(1e-4),
                "{car:?} {mode}: {diff:.3e} of {excursion:.3e}"
            );
            let levitated = summary.all_levitated();
            assert_eq!(
                levitated,
                tolerated.contains(&mode.index()),
                "{car:?} {mode}: {summary}"
            );
            // The failed ends land in both models: the reduced model's end
            // gaps at the end are at the skids (16 mm, its penalty skids sink
            // 0.1 mm) exactly where the simulation lands.
            let (_, last) = red.last().unwrap();
            for (k, point) in summary.points.iter().enumerate() {
                let reduced_landed = last[k] >= 0.0158;
                assert_eq!(
                    point.verdict == Verdict::LandedOnSkids,
                    reduced_landed,
                    "{car:?} {mode} end {}: {summary} reduced c = {:.3} mm",
                    k + 1,
                    last[k] * 1e3
                );
            }
        }
    }
}
