//! The 16-mode module sweep (1 s of simulated time each, on all cores) and
//! the 20-point vehicle (1 s and 10 s, one core): the figures to set against
//! the scipy reduced-model sweep of `bench/scipy_sweep.py` (see the README's
//! benchmark section).

use criterion::{criterion_group, criterion_main, Criterion};
use maglev_control::chopper::FaultKind;
use maglev_model::ModuleParams;
use maglev_sim::recorder::Tee;
use maglev_sim::{setup::Setup, vehicle::CarModel, RunControl, Simulation};
use maglev_sweep::{cases, run_cases, Analyses, Hooks, SweepSpec};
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

criterion_group!(benches, module_sweep);
criterion_main!(benches);
