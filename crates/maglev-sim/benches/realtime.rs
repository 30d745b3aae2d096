//! Simulated seconds per wall second at the default steps (0.1 ms
//! electrical, 1 ms rapier), for the module (scenarios/default.toml) and the
//! 20-point vehicle (scenarios/vehicle-cruise.toml: 20 m/s over an irregular
//! track, a chopper failure). Criterion's throughput is in simulated
//! milliseconds per second: divide by 1000 for the real-time factor.
//! Before timing, each run is checked against a quarter of the step (the
//! accuracy the speed is bought at).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use maglev_sim::memory::MemoryRecorder;
use maglev_sim::recorder::Tee;
use maglev_sim::scenario::Overrides;
use maglev_sim::{RunControl, ScenarioFile, Setup, Simulation};
use std::hint::black_box;
use std::path::Path;

fn scenario(name: &str, duration: f64) -> Setup {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let path = dir.join(name);
    let text = std::fs::read_to_string(&path).expect("scenario file");
    let file = ScenarioFile::parse(&text, &path.display().to_string()).expect("valid scenario");
    let overrides = Overrides {
        duration: Some(maglev_model::Time::from_s(duration)),
        dt: None,
        ..Overrides::default()
    };
    file.resolve(&dir, &overrides, &mut |p| std::fs::read_to_string(p))
        .expect("resolvable scenario")
}

fn run(setup: &Setup, recorder: Option<&mut MemoryRecorder>) {
    let mut sim = Simulation::new(setup.clone()).expect("valid setup");
    let mut tee = Tee::new();
    if let Some(r) = recorder {
        tee.push(r);
    }
    black_box(
        sim.run(&mut tee, RunControl::default())
            .expect("the run completes"),
    );
}

/// Largest gap deviation from a quarter-step run, relative to the largest
/// gap excursion from the nominal gap.
fn quarter_step_deviation(setup: &Setup) -> f64 {
    let mut fine = setup.clone();
    fine.steps = fine.steps.refined(4.0);
    let (mut a, mut b) = (MemoryRecorder::every(1e-3), MemoryRecorder::every(1e-3));
    run(setup, Some(&mut a));
    run(&fine, Some(&mut b));
    let nominal = setup.vehicle.nominal_gap.m();
    let gaps = |r: &MemoryRecorder| -> Vec<f64> {
        r.samples
            .iter()
            .flat_map(|s| s.magnets.iter().map(|m| m.gap.m()))
            .collect()
    };
    let (ga, gb) = (gaps(&a), gaps(&b));
    let dev = ga
        .iter()
        .zip(&gb)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    let exc = gb.iter().map(|g| (g - nominal).abs()).fold(0.0, f64::max);
    dev / exc
}

fn realtime(c: &mut Criterion) {
    let cases = [
        ("module", scenario("default.toml", 1.0)),
        ("vehicle", scenario("vehicle-cruise.toml", 1.0)),
    ];
    for (name, setup) in &cases {
        eprintln!(
            "{name}: max gap deviation from a quarter step = {:.2e} of the gap excursion",
            quarter_step_deviation(setup)
        );
    }
    let mut group = c.benchmark_group("realtime");
    group.sample_size(10);
    // One simulated second = 1000 simulated milliseconds.
    group.throughput(Throughput::Elements(1000));
    for (name, setup) in &cases {
        group.bench_function(*name, |b| b.iter(|| run(setup, None)));
    }
    group.finish();
}

criterion_group!(benches, realtime);
criterion_main!(benches);
