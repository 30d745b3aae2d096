//! The 16-mode module sweep (1 s of simulated time each, on all cores) and
//! the 20-point vehicle (1 s and 10 s, one core): the figures to set against
//! the scipy reduced-model sweep of `bench/scipy_sweep.py` (see the README's
//! benchmark section); and the coupled vehicle's proof of one case.

use criterion::{criterion_group, criterion_main, Criterion};
use maglev_control::chopper::FaultKind;
use maglev_model::ModuleParams;
use maglev_sim::recorder::Tee;
use maglev_sim::{setup::Setup, vehicle::CarModel, RunControl, Simulation};
use maglev_sweep::{cases, run_cases, vehicle, Analyses, Fault, Hooks, SweepSpec};
use std::time::Duration;

fn module_sweep(c: &mut Criterion) {
    let base = Setup::module(&ModuleParams::cms3(), CarModel::Body);
    let spec = SweepSpec::modes_of(
        0,
        FaultKind::SwitchOpen,
        maglev_model::units::Time::from_s(0.1),
    );
    let all = cases(&spec, 1, 4);
    // The certificates are computed once per sweep; time them with the runs.
    let mut g = c.benchmark_group("sweep");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    g.bench_function("module_16_modes_1s_with_certificates", |b| {
        b.iter(|| {
            let analyses = Analyses::of(&base).unwrap();
            let results =
                run_cases(&base, &all, &spec, analyses.as_ref(), &Hooks::default()).unwrap();
            assert_eq!(results.iter().filter(|r| r.agree).count(), 16);
        })
    });
    // The healthy vehicle on a flat track at the default steps, 1 s (a
    // sweep case's length) and 10 s (where the per-run setup no longer
    // counts): ≤ 10 ms per simulated second is 100× real time.
    for (name, seconds) in [("vehicle_1s", 1.0), ("vehicle_10s", 10.0)] {
        let mut setup = Setup::train(&ModuleParams::cms3());
        setup.steps.duration = maglev_model::Time::from_s(seconds);
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut sim = Simulation::new(setup.clone()).unwrap();
                sim.run(&mut Tee::new(), RunControl::default()).unwrap()
            })
        });
    }
    g.finish();
}

/// The coupled vehicle's proof of one case, as `--prove` makes it per case:
/// a single coil break (both equilibria, the lost argument, two Lyapunov
/// matrices and the bracketing of the largest certified set) and a dead
/// module end (the lost argument alone).
fn vehicle_proofs(c: &mut Criterion) {
    let setup = Setup::train(&ModuleParams::cms3());
    let single = Fault::Channel {
        module: 2,
        magnet: 1,
        kind: FaultKind::MagnetOpen,
    };
    let dead_end = Fault::Pair {
        module: 2,
        magnet: 1,
        other_module: 2,
        other_magnet: 2,
        kind: FaultKind::MagnetOpen,
    };
    let mut g = c.benchmark_group("vehicle_proof");
    g.sample_size(10);
    for (name, fault) in [("single_coil_break", single), ("dead_module_end", dead_end)] {
        g.bench_function(name, |b| b.iter(|| vehicle::prove(&setup, &fault).unwrap()));
    }
    g.finish();
}

criterion_group!(benches, module_sweep, vehicle_proofs);
criterion_main!(benches);
