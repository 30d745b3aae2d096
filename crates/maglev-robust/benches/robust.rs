//! Benchmarks of the analyses: the 16-mode certificate of seed 001's K',
//! the fault-tolerant synthesis, seed 000's 101×101 ellipsoid grid, and the
//! proofs about the faulted nonlinear module.

use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};
use maglev_control::chopper::FaultKind;
use maglev_control::seed001;
use maglev_control::FaultMode;
use maglev_model::module::ModuleModel;
use maglev_model::point::PointModel;
use maglev_model::{ModuleParams, PointParams};
use maglev_robust::certify::{certify_all, polytope_certificates, CertifyOptions, Loop};
use maglev_robust::ellipsoid::{grid_search, Grid, SaturatedPlant};
use maglev_robust::proof::{prove_all, ProofOptions};
use maglev_robust::synthesis::{design, free_gain, SynthesisOptions};
use maglev_robust::StateScaling;
use std::hint::black_box;
use std::time::Duration;

fn certify(c: &mut Criterion) {
    let model = ModuleModel::new(&ModuleParams::cms3());
    let opts = CertifyOptions::seed(&model);
    let gain = seed001::k_prime();
    let lp = Loop {
        model: &model,
        gain: &gain,
        alpha: seed001::ALPHA,
    };
    let mut g = c.benchmark_group("certify");
    g.sample_size(20).measurement_time(Duration::from_secs(10));
    g.bench_function("all 16 modes, K'", |b| {
        b.iter(|| black_box(certify_all(lp, &opts).unwrap()))
    });
    // What the cvxpy + clarabel reference times: the 16 polytopic
    // quadratic-stability certificates (c) alone.
    let all: Vec<FaultMode> = FaultMode::all().collect();
    g.bench_function("polytope (c) only, 16 modes, K'", |b| {
        b.iter(|| black_box(polytope_certificates(lp, &all, &opts).unwrap()))
    });
    g.finish();
}

fn synthesis(c: &mut Criterion) {
    let model = ModuleModel::new(&ModuleParams::cms3());
    let opts = SynthesisOptions::seed(&model);
    let certify = CertifyOptions::seed(&model);
    let mut g = c.benchmark_group("synthesis");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    g.bench_function("free, common P, 9 modes x 4 vertices", |b| {
        b.iter(|| black_box(free_gain(&model, &opts).unwrap()))
    });
    g.bench_function("design: 3 candidates, each certified on 16 modes", |b| {
        b.iter(|| black_box(design(&model, &opts, &certify).unwrap()))
    });
    g.finish();
}

fn ellipsoid(c: &mut Criterion) {
    let plant = SaturatedPlant::point(
        &PointModel::new(&PointParams::nudt()),
        maglev_model::Voltage::from_v(280.0),
    );
    let grid = Grid::seed();
    let si = StateScaling::identity(3);
    let mut g = c.benchmark_group("ellipsoid");
    g.sample_size(30);
    g.bench_function("seed 000 grid 101x101 (SI)", |b| {
        b.iter(|| black_box(grid_search(&plant, &grid, &si)))
    });
    g.finish();
}

/// The whole proof table at one voltage with the default options: every
/// equilibrium, enclosure, LMI solve and interval check (the cvxpy +
/// clarabel reference, `bench/cvxpy_proof.py`, times the same solves). One
/// pass takes about a minute, so each sample is one pass (flat sampling:
/// eleven passes with the warm-up, where linear sampling would take 55);
/// `RAYON_NUM_THREADS=1` times it on one core.
fn proofs(c: &mut Criterion) {
    let model = ModuleModel::new(&ModuleParams::cms3());
    let gain = seed001::k_prime();
    let opts = ProofOptions::default();
    let mut g = c.benchmark_group("proofs");
    g.sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(60));
    g.bench_function("16 modes x 5 kinds at 330 V", |b| {
        b.iter(|| {
            black_box(
                prove_all(
                    &model,
                    &gain,
                    seed001::ALPHA,
                    330.0,
                    &FaultKind::CHOPPER,
                    &opts,
                )
                .unwrap(),
            )
        })
    });
    g.finish();
}

criterion_group!(benches, certify, synthesis, ellipsoid, proofs);
criterion_main!(benches);
