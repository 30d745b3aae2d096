//! `maglev certify`: robust stability of a module gain in each fault mode —
//! eigenvalues, seed 001's LMI (15), quadratic stability over the gap
//! polytope, and a structured norm-bounded margin.

use super::CmdResult;
use crate::args::{FaultArgs, GainArgs, ModuleArgs, ViewerArgs};
use crate::files::check_outputs;
use crate::output::{num, print, Format, Table};
use crate::recording;
use maglev_control::FaultMode;
use maglev_model::module::ModuleModel;
use maglev_rerun::{MultiRunRecording, RerunConfig};
use maglev_robust::certify::{
    certify_modes, CertifyOptions, Loop, ModeCertificate, PolytopeOutcome, PolytopeSolver,
};
use maglev_robust::mode_view::{self, failed_set, failure_reason, verdict};
use maglev_robust::polytope::GapBox;
use maglev_robust::proof::ProofReport;
use maglev_robust::proof_batch;
use maglev_sweep::mode_slug;
use std::process::ExitCode;

/// Certify a module gain in every fault mode: eigenvalues with and without
/// seed 001's ΔA, seed 001's LMI (15) with D = F = I (and why it fails: the
/// stability radius), quadratic stability over the gap polytope with the
/// decay rate it proves (the verdict), and the largest scaling δ of seed
/// 001's ΔA structure that is certified.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub module: ModuleArgs,
    #[command(flatten)]
    pub gain: GainArgs,
    /// Fault modes to certify, as indices (e.g. 0,1,9) [default: all 16].
    #[arg(long, value_delimiter = ',', value_name = "LIST")]
    pub modes: Vec<FaultMode>,
    /// Half-width of the gap box around the nominal gap (mm).
    #[arg(long, default_value_t = 1.0, value_name = "MM")]
    pub gap_band: f64,
    /// What finds each mode's common Lyapunov matrix P (either way it is
    /// re-checked in f64, so the two cross-check each other).
    #[arg(long, value_enum, default_value_t = Solver::Centers)]
    pub solver: Solver,
    /// Also prove each mode about the nonlinear, voltage-limited module
    /// after the fault (proven levitated / proven lost / not proven, with
    /// the reason), for every `--mode-kind` and `--udc`. Seconds per mode.
    #[arg(long)]
    pub prove: bool,
    /// With --prove: where no certificate holds the state at the fault,
    /// enclose the fault transient by validated integration until it enters
    /// a certified set (proven levitated) or strikes the rail (proven lost).
    /// Tens of seconds per case.
    #[arg(long, requires = "prove")]
    pub prove_transient: bool,
    /// With --prove: the fault kinds and DC-link voltages proven.
    #[command(flatten)]
    pub faults: FaultArgs,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Log the modes into a Rerun recording: each mode's eigenvalue plane
    /// and certificate under `mode{NN}/analysis`, bar charts across the modes
    /// and this table as the report.
    #[command(flatten)]
    pub viewer: ViewerArgs,
}

/// `--solver`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Solver {
    /// A dense method of centers (clarabel only if it finds no P): fast.
    Centers,
    /// The SDP decay-rate bisection on clarabel, for every mode.
    Clarabel,
}

impl From<Solver> for PolytopeSolver {
    fn from(solver: Solver) -> Self {
        match solver {
            Solver::Centers => PolytopeSolver::Centers,
            Solver::Clarabel => PolytopeSolver::Clarabel,
        }
    }
}

pub fn run(args: Args) -> CmdResult {
    let inputs = [args.module.inputs(), args.gain.inputs()].concat();
    check_outputs(&inputs, &args.viewer.outputs())?;
    let params = args.module.load()?;
    let (gain, alpha) = args.gain.load()?;
    let model = ModuleModel::new(&params);
    let mut opts = CertifyOptions::seed(&model);
    opts.gaps =
        GapBox::around_nominal(&model, args.gap_band).map_err(|e| format!("--gap-band {e}"))?;
    opts.solver = args.solver.into();
    let modes: Vec<FaultMode> = if args.modes.is_empty() {
        FaultMode::all().collect()
    } else {
        args.modes.clone()
    };
    let lp = Loop {
        model: &model,
        gain: &gain,
        alpha,
    };
    let report = certify_modes(lp, &modes, &opts)?;
    let table = table(&report.modes);
    let footer = footer(&report.modes, &opts, alpha);
    let recording = args
        .viewer
        .open(RerunConfig::default(), MultiRunRecording::from_stream)?;
    if let Some(recording) = recording {
        let views = mode_view::views(&lp, &opts.delta_a, &report.modes)
            .into_iter()
            .map(|v| (mode_slug(v.mode), v))
            .collect();
        recording.log_analyses(
            &recording::mode_analyses(views),
            &recording::mode_charts(mode_view::figures(&report.modes)),
        )?;
        recording.log_report(&format!(
            "# maglev certify\n\n{}\n{}\n",
            table.to_markdown(),
            footer.trim().replace('\n', "\n\n")
        ))?;
        recording.close()?;
    }
    if args.prove {
        let proofs = prove(
            &args,
            &lp,
            &modes,
            params.chopper.dc_voltage.v(),
            &params.chopper.protection(),
        )?;
        let proof_table = proof_table(&proofs);
        let both = serde_json::json!({ "certificates": report, "proofs": proofs });
        print(args.format, &both, &table)?;
        if args.format == Format::Table {
            println!("{footer}");
            println!("\nProofs about the nonlinear, voltage-limited module after the fault:");
            print!("{}", proof_table.to_text());
            println!("{}", proof_summary(&proofs));
        } else if args.format == Format::Csv {
            print!("{}", proof_table.to_csv());
        }
        return Ok(ExitCode::SUCCESS);
    }
    print(args.format, &report, &table)?;
    if args.format == Format::Table {
        println!("{footer}");
    }
    Ok(ExitCode::SUCCESS)
}

/// Every (mode, kind, U_dc) of the arguments, proven in parallel.
fn prove(
    args: &Args,
    lp: &Loop,
    modes: &[FaultMode],
    default_udc: f64,
    protection: &maglev_model::params::Protection,
) -> Result<Vec<ProofReport>, Box<dyn std::error::Error>> {
    let kinds = args.faults.kinds()?;
    let voltages = args.faults.voltages()?.unwrap_or_else(|| vec![default_udc]);
    let cases = proof_batch::cases(modes, &kinds, &voltages);
    let transient = args.prove_transient.then_some(protection);
    Ok(proof_batch::prove_all(lp, &cases, transient)?)
}

/// One row per proof: the case, the verdict, its reason.
fn proof_table(proofs: &[ProofReport]) -> Table {
    let mut table = Table::new(&["mode", "kind", "U_dc V", "proof", "reason"]);
    for p in proofs {
        table.push(vec![
            p.case.mode.to_string(),
            p.case.kind.name().to_owned(),
            num(p.case.dc_voltage.v(), 3),
            p.verdict.tag().to_owned(),
            p.verdict.reason().to_owned(),
        ]);
    }
    table
}

/// `Proof coverage: 8 of 16 (1 levitated, 7 lost)`.
fn proof_summary(proofs: &[ProofReport]) -> String {
    let lev = proofs.iter().filter(|p| p.verdict.is_levitated()).count();
    let lost = proofs.iter().filter(|p| p.verdict.is_lost()).count();
    format!(
        "Proof coverage: {} of {} ({lev} levitated, {lost} lost); the rest not proven.",
        lev + lost,
        proofs.len()
    )
}

fn table(modes: &[ModeCertificate]) -> Table {
    let mut t = Table::new(&[
        "mode",
        "failed",
        "seed",
        "max Re",
        "max Re +dA",
        "radius SI",
        "LMI (15)",
        "margin",
        "decay 1/s",
        "delta dA",
        "verdict",
    ]);
    for m in modes {
        let cert = m.polytope.certificate();
        let opt = |v: Option<f64>, sig| v.map_or("-".to_owned(), |x| num(x, sig));
        t.push(vec![
            m.mode().index().to_string(),
            failed_set(m),
            m.eigen.seed_name.unwrap_or("").to_owned(),
            num(m.eigen.max_re_nominal, 4),
            num(m.eigen.max_re_perturbed, 4),
            opt(m.seed_lmi.radius.map(|r| r.upper), 3),
            if m.seed_lmi.feasible {
                "feasible"
            } else {
                "infeasible"
            }
            .to_owned(),
            opt(cert.map(|c| c.margin), 3),
            opt(cert.map(|c| c.decay_rate), 4),
            opt(m.structured.as_ref().and_then(|s| s.delta), 3),
            verdict(&m.polytope),
        ]);
    }
    t
}

fn footer(modes: &[ModeCertificate], opts: &CertifyOptions, alpha: f64) -> String {
    let certified: Vec<String> = modes
        .iter()
        .filter(|m| m.certified())
        .map(|m| m.mode().index().to_string())
        .collect();
    let mut lines = vec![
        String::new(),
        format!(
            "{} of {} modes certified: quadratically stable over the gap box {:.1}..{:.1} mm \
             (4 vertex linearizations at force balance, one P per mode, found by {}, re-checked \
             in f64): {}.",
            certified.len(),
            modes.len(),
            opts.gaps.min.mm(),
            opts.gaps.max.mm(),
            opts.solver.describe(),
            if certified.is_empty() { "none".to_owned() } else { certified.join(",") }
        ),
        format!(
            "alpha = {alpha}. max Re: spectral abscissa of A - aBLK (and + seed 001's dA), 1/s. \
             margin: min_v lambda_min(-(A_v'P + P A_v)) with lambda_min(P) = 1, states in mm, mm/s, A. \
             decay: the rate the common P proves, |x(t)| <= sqrt(cond P) e^(-decay t) |x(0)|."
        ),
        "radius SI: complex stability radius of A - aBLK for A + E, i.e. 1/sup_w |(jwI - A_cl)^-1| \
         (upper bound, Hamiltonian-checked). delta dA: largest delta with A_cl + delta D E F \
         quadratically stable for all |E| <= 1, D F = seed 001's dA (mm, A); >= 1 covers it."
            .to_owned(),
    ];
    let radii: Vec<f64> = modes
        .iter()
        .filter_map(|m| m.seed_lmi.radius.map(|r| r.upper))
        .collect();
    if let Some(worst) = radii.iter().copied().reduce(f64::max) {
        let feasible: Vec<String> = modes
            .iter()
            .filter(|m| m.seed_lmi.feasible)
            .map(|m| m.mode().index().to_string())
            .collect();
        lines.push(format!(
            "LMI (15) with D = F = I demands robustness to every |dA| <= 1, i.e. a complex stability \
             radius above 1; the radii are at most {worst:.3e} (SI), so it is infeasible{} \
             (clarabel's statuses are in the JSON output; they prove nothing).",
            if feasible.is_empty() {
                " in every mode".to_owned()
            } else {
                format!(", yet a verified solution was found for modes {}", feasible.join(","))
            }
        ));
    }
    let group = |pred: &dyn Fn(&ModeCertificate) -> Option<String>| {
        let mut out: Vec<(String, Vec<String>)> = Vec::new();
        for m in modes {
            if let Some(reason) = pred(m) {
                let idx = m.mode().index().to_string();
                match out.iter_mut().find(|(r, _)| *r == reason) {
                    Some((_, list)) => list.push(idx),
                    None => out.push((reason, vec![idx])),
                }
            }
        }
        out
    };
    let reasons = group(&|m| match &m.polytope {
        PolytopeOutcome::UncontrollableEnd { .. } => Some(
            "both magnets of one end failed: nothing can carry that end, so there is no \
             equilibrium and no gain can hold it (structural; no SDP is solved)"
                .to_owned(),
        ),
        other => failure_reason(other),
    });
    for (reason, list) in reasons {
        lines.push(format!("modes {}: {reason}.", list.join(",")));
    }
    lines.join("\n")
}
