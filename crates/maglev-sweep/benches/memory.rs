//! Peak memory of long and large runs: a long vehicle run and a large sweep
//! must not grow with simulated time or with the number of cases beyond
//! what they report.
//!
//! `cargo bench --workspace --profile dev --bench memory [-- SECONDS CASES]`
//! (defaults: a 3600 s vehicle run and a 100 000-case sweep; `--profile
//! dev` reuses the test build, `--workspace` its feature set). Each measurement is the process's peak
//! resident set (`VmHWM`), reset before it (`/proc/self/clear_refs`), so it
//! is compared with a short run's, not with the process's history:
//!
//! - the 20-point vehicle on the flat track, 10 s and then `SECONDS`, no
//!   recorder: the per-point summary keeps a bounded history
//!   (`maglev_sim::summary::HISTORY_LEN` samples a point), so the two peaks
//!   are the same to a few pages;
//! - the 16-mode module sweep with Monte Carlo samples, 0.02 s each, 1 600
//!   cases and then `CASES`: every case's simulation is dropped when it
//!   ends and only its result row is kept (a few hundred bytes), so the
//!   peak grows by the rows alone.
//!
//! Linux only (it reads `/proc/self`).

use maglev_control::chopper::FaultKind;
use maglev_model::ModuleParams;
use maglev_sim::recorder::Tee;
use maglev_sim::{setup::Setup, vehicle::CarModel, RunControl, Simulation};
use maglev_sweep::{cases, run_cases, CaseResult, Hooks, SweepSpec};
use std::time::Instant;

/// The peak resident set since the last [`reset_peak`] (KiB).
fn peak_kib() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("Linux /proc");
    let line = status
        .lines()
        .find(|l| l.starts_with("VmHWM:"))
        .expect("VmHWM in /proc/self/status");
    line.split_whitespace()
        .nth(1)
        .and_then(|v| v.parse().ok())
        .expect("VmHWM in kB")
}

fn reset_peak() {
    // "5" resets the peak RSS to the current RSS (Linux ≥ 4.0).
    std::fs::write("/proc/self/clear_refs", "5").expect("writable /proc/self/clear_refs");
}

fn vehicle(seconds: f64) -> (u64, f64) {
    let mut setup = Setup::train(&ModuleParams::cms3());
    setup.steps.duration = maglev_model::Time::from_s(seconds);
    reset_peak();
    let start = Instant::now();
    let mut sim = Simulation::new(setup).expect("the train is a valid setup");
    let summary = sim
        .run(&mut Tee::new(), RunControl::default())
        .expect("the run completes");
    assert_eq!(summary.points.len(), 20);
    drop(sim);
    (peak_kib(), start.elapsed().as_secs_f64())
}

fn sweep(cases_wanted: usize) -> (u64, usize, f64) {
    let mut base = Setup::module(&ModuleParams::cms3(), CarModel::Body);
    base.steps.duration = maglev_model::Time::from_s(0.02);
    let mut spec = SweepSpec::modes_of(
        0,
        FaultKind::MagnetOpen,
        maglev_model::units::Time::from_s(0.01),
    );
    spec.monte_carlo = cases_wanted.div_ceil(16).saturating_sub(1);
    spec.spread = maglev_sweep::Spread {
        magnet: 0.05,
        beam_mass: 0.05,
        car_mass: 0.1,
    };
    let all = cases(&spec, 1, 4);
    reset_peak();
    let start = Instant::now();
    let results: Vec<CaseResult> =
        run_cases(&base, &all, &spec, None, &Hooks::default()).expect("the sweep runs");
    let n = results.len();
    drop(results);
    (peak_kib(), n, start.elapsed().as_secs_f64())
}

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let seconds = args.first().copied().unwrap_or(3600.0);
    let many = args.get(1).map_or(100_000, |&n| n as usize);

    let (short, ts) = vehicle(10.0);
    let (long, tl) = vehicle(seconds);
    println!(
        "vehicle, 20 points: peak {short} KiB for 10 s ({ts:.1} s wall), {long} KiB for \
         {seconds} s ({tl:.1} s wall): {:+} KiB",
        long as i64 - short as i64
    );

    let (small, n_small, t_small) = sweep(1_600);
    let (large, n_large, t_large) = sweep(many);
    let per_case = (large as f64 - small as f64) * 1024.0 / (n_large - n_small).max(1) as f64;
    println!(
        "module sweep: peak {small} KiB for {n_small} cases ({t_small:.1} s wall), {large} KiB \
         for {n_large} cases ({t_large:.1} s wall): {per_case:.0} bytes per extra case \
         (size of a result row: {} bytes + its strings)",
        std::mem::size_of::<CaseResult>()
    );
}
