//! The verdict table of `maglev_robust::proof`: 16 fault modes × {coil
//! break, gate-drive loss, one switch open} at each DC-link voltage, with the
//! reasons and timings. Too long for the default tests (minutes: one to a
//! few LMI solves per statically balanced case), so it runs here:
//!
//! `cargo bench -p maglev-robust --bench proof [-- 280 330 400]`
//! (`--profile dev` reuses the test build).

use maglev_control::seed001;
use maglev_model::{module::ModuleModel, ModuleParams};
use maglev_robust::proof::{prove_all, ProofOptions, PROVABLE_KINDS};
use std::time::Instant;

fn main() {
    let voltages: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let voltages = if voltages.is_empty() {
        vec![280.0, 330.0, 400.0]
    } else {
        voltages
    };
    let model = ModuleModel::new(&ModuleParams::cms3());
    let gain = seed001::k_prime();
    let opts = ProofOptions {
        box_scales: vec![0.5, 0.1],
        decay_rates: vec![1.0],
        ..ProofOptions::default()
    };
    for u in voltages {
        let start = Instant::now();
        let reports = prove_all(&model, &gain, seed001::ALPHA, u, &PROVABLE_KINDS, &opts)
            .expect("the healthy loop has an equilibrium");
        println!("\n## U_dc = {u} V ({:.1} s)", start.elapsed().as_secs_f64());
        for r in &reports {
            println!(
                "mode {:>2} {:<16} {:<11} {:>6.1} s {} solves: {}",
                r.case.mode.index(),
                r.case.kind.name(),
                r.verdict.tag(),
                r.seconds,
                r.solves,
                r.verdict.reason()
            );
        }
    }
}
