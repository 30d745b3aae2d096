//! The verdict table of `maglev_robust::proof`: 16 fault modes × the five
//! chopper fault kinds at each DC-link voltage, with the default options,
//! the reasons and timings. Too long for the default tests (four to eight
//! LMI solves per statically balanced case, of its 12 to 14 attempts; the
//! rest are decided without a solve), so it runs here:
//!
//! `cargo bench -p maglev-robust --bench proof [-- 280 330 400] [--solver NAME] [--dump DIR]`
//! (`--profile dev` reuses the test build; `--solver`: `structured`, the
//! default, `clarabel` or `dense`). `--dump DIR` writes the data of every LMI
//! solve of the table at each voltage to `DIR/lmis-<U>V.json`, for
//! `bench/cvxpy_proof.py` to pose the same LMIs.
//!
//! `cargo bench -p maglev-robust --bench proof -- --lmis FILE [--solver NAME]
//! [--pick N]` solves the LMIs of such a dump with clarabel and with the
//! structured method (or with `NAME` only), one after the other, and prints
//! each solve's time, iterations, status and optimum; `--pick N` solves
//! only the dump's `N`-th (from 0).

use maglev_control::chopper::FaultKind;
use maglev_control::seed001;
use maglev_model::{module::ModuleModel, ModuleParams};
use maglev_robust::lmi::{Backend, SolveOptions};
use maglev_robust::proof::lmi::{self, LmiData};
use maglev_robust::proof::{prove_all, ProofOptions, ProofReport};
use std::path::{Path, PathBuf};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let flag = |name: &str| {
        args.iter().position(|a| a == name).map(|i| {
            args.get(i + 1)
                .unwrap_or_else(|| panic!("{name} needs a value"))
                .as_str()
        })
    };
    let dump = flag("--dump").map(PathBuf::from);
    let voltages: Vec<f64> = args.iter().filter_map(|a| a.parse().ok()).collect();
    let voltages = if voltages.is_empty() {
        vec![280.0, 330.0, 400.0]
    } else {
        voltages
    };
    let backend = flag("--solver").map(|name| match name {
        "structured" => Backend::Structured,
        "clarabel" => Backend::Clarabel,
        "dense" => Backend::Dense,
        other => panic!("--solver {other}: expected structured, clarabel or dense"),
    });
    let pick: Option<usize> = flag("--pick").map(|v| v.parse().expect("--pick N"));
    if let Some(file) = flag("--lmis") {
        compare_solvers(Path::new(file), backend, pick);
        return;
    }
    let model = ModuleModel::new(&ModuleParams::cms3());
    let gain = seed001::k_prime();
    let mut opts = ProofOptions {
        record_lmis: dump.is_some(),
        ..ProofOptions::default()
    };
    if let Some(backend) = backend {
        opts.solver.backend = backend;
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

/// Each LMI of a dump (or the one `pick`ed) solved by each backend (or by
/// `only`): time, status and optimum per solve, and the totals.
fn compare_solvers(file: &Path, only: Option<Backend>, pick: Option<usize>) {
    let json = std::fs::read_to_string(file).expect("the dump can be read");
    let all: Vec<LmiData> = serde_json::from_str(&json).expect("the dump parses");
    let backends = only.map_or(vec![Backend::Clarabel, Backend::Structured], |b| vec![b]);
    let mut totals = vec![(0.0f64, 0u32); backends.len()];
    let header: Vec<String> = backends
        .iter()
        .map(|b| format!("{}: s iterations status t", b.describe()))
        .collect();
    println!("solve  {}", header.join("  |  "));
    for (i, data) in all.iter().enumerate() {
        if pick.is_some_and(|p| p != i) {
            continue;
        }
        let mut line = format!("{i:>4}");
        for (total, &backend) in totals.iter_mut().zip(&backends) {
            let options = SolveOptions {
                backend,
                ..SolveOptions::default()
            };
            let start = Instant::now();
            let prop = lmi::solve(data, options);
            let s = start.elapsed().as_secs_f64();
            total.0 += s;
            match prop {
                Ok(p) => {
                    total.1 += p.iterations;
                    line += &format!(
                        "  {s:7.3} {:>3} {:<16} {:<12.5e}",
                        p.iterations, p.status, p.t
                    );
                }
                Err(e) => line += &format!("  {s:7.3} error: {e}"),
            }
        }
        println!("{line}");
    }
    let sums: Vec<String> = backends
        .iter()
        .zip(&totals)
        .map(|(b, (s, it))| format!("{} {s:.2} s, {it} iterations", b.describe()))
        .collect();
    println!("{} solves: {}", all.len(), sums.join(", "));
}
