//! The verdict table of `maglev_robust::proof`: 16 fault modes × the five
//! chopper fault kinds at each DC-link voltage, with the default options,
//! the reasons and timings. Too long for the default tests (four to eight
//! LMI solves per statically balanced case, of its 12 to 14 attempts; the
//! rest are decided without a solve), so it runs here:
//!
//! `cargo bench -p maglev-robust --bench proof [-- 280 330 400] [--dense] [--dump DIR]`
//! (`--profile dev` reuses the test build; `--dense`: the dense backend). `--dump DIR` writes the data of
//! every LMI solve of the table at each voltage to `DIR/lmis-<U>V.json`, for
//! `bench/cvxpy_proof.py` to pose the same LMIs.

use maglev_control::chopper::FaultKind;
use maglev_control::seed001;
use maglev_model::{module::ModuleModel, ModuleParams};
use maglev_robust::lmi::Backend;
use maglev_robust::proof::lmi::LmiData;
use maglev_robust::proof::{prove_all, ProofOptions, ProofReport};
use std::path::{Path, PathBuf};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let dump: Option<PathBuf> = args
        .iter()
        .position(|a| a == "--dump")
        .map(|i| PathBuf::from(&args[i + 1]));
    let voltages: Vec<f64> = args.iter().filter_map(|a| a.parse().ok()).collect();
    let voltages = if voltages.is_empty() {
        vec![280.0, 330.0, 400.0]
    } else {
        voltages
    };
    let model = ModuleModel::new(&ModuleParams::cms3());
    let gain = seed001::k_prime();
    let mut opts = ProofOptions {
        record_lmis: dump.is_some(),
        ..ProofOptions::default()
    };
    if args.iter().any(|a| a == "--dense") {
        opts.solver.backend = Backend::Dense;
    }
    for u in voltages {
        let start = Instant::now();
        let reports = prove_all(&model, &gain, seed001::ALPHA, u, &FaultKind::CHOPPER, &opts)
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
        if let Some(dir) = &dump {
            write_lmis(dir, u, &reports);
        }
    }
}

/// Every solve of the table once: the copies `prove_all` makes of one
/// proof (the healthy mode under each kind) are written once.
fn write_lmis(dir: &Path, u: f64, reports: &[ProofReport]) {
    let mut solves: Vec<&[LmiData]> = Vec::new();
    for r in reports {
        if !r.lmis.is_empty() && solves.last() != Some(&&r.lmis[..]) {
            solves.push(&r.lmis);
        }
    }
    let all: Vec<&LmiData> = solves.into_iter().flatten().collect();
    std::fs::create_dir_all(dir).expect("the dump directory can be made");
    let path = dir.join(format!("lmis-{u}V.json"));
    let json = serde_json::to_string(&all).expect("LMI data serializes");
    std::fs::write(&path, json).expect("the dump can be written");
    println!("{} solves written to {}", all.len(), path.display());
}
