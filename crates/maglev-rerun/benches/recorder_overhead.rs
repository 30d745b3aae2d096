//! Logging overhead of the Rerun recorder.
//!
//! A synthetic 20-module (80-magnet) layout with 102 bodies and 40 springs is
//! driven at 10 kHz for one simulated second into an `.rrd` file in a temp
//! dir; the recorder decimates to its default 1 kHz trace rate. One
//! iteration is one simulated second, from opening the file to the end of
//! `finish` and the `close` that finalizes the file, so the reported time is the
//! logging cost per simulated second. The requirement: well under ~50 ms.
//!
//! The same for the program's 10-module (40-magnet) vehicle. Part of the
//! work (Arrow IPC encoding, LZ4, writing) runs on the SDK's background
//! threads, in parallel with a single-threaded simulation on a second core;
//! this measures it all, end to end. `sample_generation_only` measures the
//! synthetic samples alone, for reference.
//!
//! `sim_30ms_per_s_40_magnets_{without,with}_recorder` check the requirement
//! on a stand-in simulation of 30 ms CPU per simulated second, alone and with
//! the recorder; `vehicle_sim_1s_{without,with}_recorder` on the program's
//! own simulation of the 20-point vehicle (maglev-sim, rapier), for 1 and 4
//! simulated seconds. Each ratio is the slowdown (must be below 2).
//!
//! The `per_module` variants use [`SeriesLayout::PerModule`].
//!
//! Experiments: `MAGLEV_BENCH_BATCH=<samples>` and `MAGLEV_BENCH_3D=0`
//! override the batch size and switch the 3D view off;
//! `MAGLEV_BENCH_FOOTER=0` leaves the RRD footer out (the cost of the
//! footer is the difference).

use std::path::PathBuf;
use std::time::{Duration, Instant};

#[path = "../tests/common/mod.rs"]
mod common;

use criterion::{criterion_group, criterion_main, Criterion};
use maglev_model::units::{Current, Force, Gap, Time, Voltage};
use maglev_model::ModuleParams;
use maglev_rerun::{RerunConfig, RerunRecorder, SeriesLayout, Sink};
use maglev_sim::recorder::{
    BodyPose, Layout, MagnetHealth, MagnetSample, Recorder, Sample, Side, Tee,
};
use maglev_sim::{setup::Setup, RunControl, Simulation};

const DT: f64 = 1e-4;
const STEPS: usize = 10_000;

/// `bogies` bogies of a left and a right module each (10 → 20 modules, 80
/// magnets; 5 → the 10-module, 40-magnet vehicle of the program), with
/// their bodies: the tests' synthetic layout.
fn vehicle_layout(bogies: usize) -> Layout {
    let modules: Vec<(usize, Side)> = (0..bogies)
        .flat_map(|bogie| [(bogie, Side::Left), (bogie, Side::Right)])
        .collect();
    common::layout("bench vehicle", &modules, true)
}

/// Synthetic samples, cheap to make (a sine table, no trigonometry per
/// step), so the measured time is the recorder's.
struct Gen {
    magnets: Vec<MagnetSample>,
    springs: Vec<Force>,
    bodies: Vec<BodyPose>,
    table: Vec<f64>,
}

impl Gen {
    fn new(layout: &Layout) -> Self {
        Self {
            magnets: vec![
                MagnetSample {
                    gap: Gap::from_m(0.008),
                    current: Current::from_a(26.0),
                    voltage: Voltage::from_v(13.0),
                    force: Force::from_n(7000.0),
                    command: Voltage::from_v(13.0),
                    health: MagnetHealth::Healthy,
                };
                layout.magnet_count()
            ],
            springs: vec![Force::ZERO; layout.springs],
            bodies: vec![BodyPose::IDENTITY; layout.bodies.len()],
            table: (0..1024)
                .map(|i| (i as f64 * std::f64::consts::TAU / 1024.0).sin())
                .collect(),
        }
    }

    fn wave(&self, k: usize, phase: usize) -> f64 {
        self.table[(k + 37 * phase) & 1023]
    }

    fn fill(&mut self, k: usize) {
        let t = k as f64 * DT;
        for g in 0..self.magnets.len() {
            let s = self.wave(k, g);
            let m = &mut self.magnets[g];
            m.gap = Gap::from_m(0.008 + 0.0005 * s);
            m.current = Current::from_a(26.0 + s);
            m.voltage = Voltage::from_v(13.0 + 20.0 * s);
            m.command = Voltage::from_v(13.0 + 25.0 * s);
            m.force = Force::from_n(7000.0 + 300.0 * s);
            m.health = if g == 5 && t > 0.5 {
                MagnetHealth::Failed
            } else {
                MagnetHealth::Healthy
            };
        }
        for j in 0..self.springs.len() {
            self.springs[j] = Force::from_n(7000.0 + self.wave(k, j + 100));
        }
        for b in 1..self.bodies.len() {
            let s = self.wave(k, b + 200);
            let pose = &mut self.bodies[b];
            pose.translation = [b as f64 * 0.2, 0.0, 0.5 - 0.0005 * s];
            let h = 2.5e-5 * s;
            pose.rotation = [0.0, h, 0.0, (1.0 - h * h).sqrt()];
        }
    }
}

/// The default configuration, with optional overrides for experiments:
/// `MAGLEV_BENCH_BATCH` (samples per batch) and `MAGLEV_BENCH_3D=0`.
fn config(series_layout: SeriesLayout) -> RerunConfig {
    let mut cfg = RerunConfig {
        series_layout,
        ..RerunConfig::default()
    };
    if let Some(b) = std::env::var("MAGLEV_BENCH_BATCH")
        .ok()
        .and_then(|v| v.parse().ok())
    {
        cfg.batch_samples = b;
    }
    if std::env::var("MAGLEV_BENCH_3D").as_deref() == Ok("0") {
        cfg.log_3d = false;
    }
    if std::env::var("MAGLEV_BENCH_FOOTER").as_deref() == Ok("0") {
        cfg.rrd_footer = false;
    }
    cfg
}

/// Deterministic CPU work standing in for a simulation step.
fn busy(iters: u64) -> f64 {
    let mut x = 1.0f64;
    for i in 0..iters {
        x = x * 1.000_000_1 + (i & 7) as f64 * 1e-9;
    }
    std::hint::black_box(x)
}

/// Iterations of [`busy`] per microsecond on this machine.
fn calibrate() -> f64 {
    let n = 20_000_000;
    let start = Instant::now();
    busy(n);
    n as f64 / (start.elapsed().as_secs_f64() * 1e6)
}

/// One simulated second, from opening the file to its finalization;
/// `step_work` iterations of [`busy`] per step stand in for the simulation,
/// and without `path` nothing is recorded.
fn run_one_second(
    layout: &Layout,
    path: Option<PathBuf>,
    step_work: u64,
    series_layout: SeriesLayout,
) {
    let mut recorder =
        path.map(|p| RerunRecorder::open(&[Sink::Rrd(p)], config(series_layout)).unwrap());
    if let Some(r) = recorder.as_mut() {
        r.begin(layout).unwrap();
    }
    let mut gen = Gen::new(layout);
    for k in 0..STEPS {
        let t = k as f64 * DT;
        busy(step_work);
        gen.fill(k);
        let sample = Sample {
            time: Time::from_s(t),
            magnets: &gen.magnets,
            spring_forces: &gen.springs,
            bodies: &gen.bodies,
        };
        if let Some(r) = recorder.as_mut() {
            r.sample(&sample).unwrap();
        }
    }
    if let Some(mut r) = recorder {
        r.finish("bench").unwrap();
        r.close().unwrap();
    }
}

fn bench(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("maglev-rerun-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();

    let mut group = c.benchmark_group("rerun_recorder");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(20));
    for (bogies, series, name) in [
        (
            10,
            SeriesLayout::PerMagnet,
            "vehicle_80_magnets_1s_at_10kHz_into_rrd",
        ),
        (
            5,
            SeriesLayout::PerMagnet,
            "vehicle_40_magnets_1s_at_10kHz_into_rrd",
        ),
        (
            10,
            SeriesLayout::PerModule,
            "vehicle_80_magnets_per_module_layout",
        ),
        (
            5,
            SeriesLayout::PerModule,
            "vehicle_40_magnets_per_module_layout",
        ),
    ] {
        let layout = vehicle_layout(bogies);
        group.bench_function(name, |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for i in 0..iters {
                    let path = dir.join(format!("bench-{bogies}-{i}.rrd"));
                    let start = Instant::now();
                    run_one_second(&layout, Some(path.clone()), 0, series);
                    total += start.elapsed();
                    std::fs::remove_file(&path).ok();
                }
                total
            })
        });
    }

    // The requirement itself: a simulation costing 30 ms of CPU per simulated
    // second (a 20-point vehicle at ~33x real time), with and without the
    // recorder; the ratio of the two is the slowdown.
    let per_us = calibrate();
    let step_work = (3.0 * per_us) as u64; // 3 µs per 0.1 ms step
    let layout = vehicle_layout(5);
    group.bench_function("sim_30ms_per_s_40_magnets_without_recorder", |b| {
        b.iter(|| run_one_second(&layout, None, step_work, SeriesLayout::PerMagnet))
    });
    for (series, name) in [
        (
            SeriesLayout::PerMagnet,
            "sim_30ms_per_s_40_magnets_with_recorder",
        ),
        (
            SeriesLayout::PerModule,
            "sim_30ms_per_s_40_magnets_with_recorder_per_module",
        ),
    ] {
        group.bench_function(name, |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for i in 0..iters {
                    let path = dir.join(format!("bench-sim-{i}.rrd"));
                    let start = Instant::now();
                    run_one_second(&layout, Some(path.clone()), step_work, series);
                    total += start.elapsed();
                    std::fs::remove_file(&path).ok();
                }
                total
            })
        });
    }
    // The program's own simulation: the 20-point vehicle for 1 and 4
    // simulated seconds (a recording has a fixed cost too: its ~500 static
    // and blueprint chunks), without and with the recorder.
    for seconds in [1.0, 4.0] {
        let mut setup = Setup::train(&ModuleParams::cms3());
        setup.steps.duration = maglev_model::Time::from_s(seconds);
        let run = |rec: Option<&mut RerunRecorder>| {
            let mut sim = Simulation::new(setup.clone()).unwrap();
            let mut tee = Tee::new();
            if let Some(rec) = rec {
                tee.push(rec);
            }
            sim.run(&mut tee, RunControl::default()).unwrap()
        };
        group.bench_function(format!("vehicle_sim_{seconds}s_without_recorder"), |b| {
            b.iter(|| run(None))
        });
        group.bench_function(format!("vehicle_sim_{seconds}s_with_recorder"), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for i in 0..iters {
                    let path = dir.join(format!("bench-vehicle-{i}.rrd"));
                    let start = Instant::now();
                    let sinks = [Sink::Rrd(path.clone())];
                    let mut rec = RerunRecorder::open(&sinks, config(SeriesLayout::PerMagnet));
                    run(Some(rec.as_mut().unwrap()));
                    rec.unwrap().close().unwrap();
                    total += start.elapsed();
                    std::fs::remove_file(&path).ok();
                }
                total
            })
        });
    }

    let layout = vehicle_layout(10);
    group.bench_function("sample_generation_only", |b| {
        let mut gen = Gen::new(&layout);
        b.iter(|| {
            for k in 0..STEPS {
                gen.fill(k);
            }
            std::hint::black_box(&gen.magnets);
        })
    });
    group.finish();
    std::fs::remove_dir_all(&dir).ok();
}

criterion_group!(benches, bench);
criterion_main!(benches);
