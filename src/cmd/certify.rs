//! `maglev certify`: robust stability of a module gain in each fault mode —
//! eigenvalues, seed 001's LMI (15), quadratic stability over the gap
//! polytope, and a structured norm-bounded margin.

use super::viewer::ViewerArgs;
use super::{CmdResult, GainArgs, ModuleArgs};
use crate::output::{num, print, Format, Table};
use maglev_control::{linear, FaultMode};
use maglev_model::module::{ModuleA, ModuleModel};
use maglev_model::Gap;
use maglev_rerun::analysis::{ModeAnalysis, ModeChart};
use maglev_rerun::{MultiRunRecording, RerunConfig};
use maglev_robust::certify::{
    certify_modes, Certificate, CertifyOptions, Loop, ModeCertificate, PolytopeOutcome,
    PolytopeSolver,
};
use maglev_robust::polytope::GapBox;
use maglev_robust::proof::reach::ReachOptions;
use maglev_robust::proof::{self, ProofCase, ProofOptions, ProofReport};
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
    pub faults: super::FaultArgs,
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
    super::check_outputs(&inputs, &args.viewer.outputs())?;
    let params = args.module.load()?;
    let (gain, alpha) = args.gain.load()?;
    let model = ModuleModel::new(&params);
    let mut opts = CertifyOptions::seed(&model);
    opts.gaps = gap_box(&model, args.gap_band)?;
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
        let (analyses, charts) =
            recording_analyses(&lp, &opts.delta_a, &report.modes, &mode_prefix);
        recording.log_analyses(&analyses, &charts)?;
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
            &model,
            &gain,
            alpha,
            &modes,
            params.chopper.dc_voltage,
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
    model: &ModuleModel,
    gain: &maglev_control::ModuleGain,
    alpha: f64,
    modes: &[FaultMode],
    default_udc: f64,
    protection: &maglev_model::params::Protection,
) -> Result<Vec<ProofReport>, Box<dyn std::error::Error>> {
    use rayon::prelude::*;
    let kinds = args.faults.kinds()?;
    let voltages = args.faults.voltages()?.unwrap_or_else(|| vec![default_udc]);
    let cases: Vec<ProofCase> = voltages
        .iter()
        .flat_map(|&dc_voltage| {
            kinds.iter().flat_map(move |&kind| {
                modes.iter().map(move |&mode| ProofCase {
                    mode,
                    kind,
                    dc_voltage,
                })
            })
        })
        .collect();
    let mut opts = ProofOptions::default();
    if args.prove_transient {
        opts.reach = Some(ReachOptions::default().protected_by(protection));
    }
    Ok(cases
        .par_iter()
        .map(|c| proof::prove(model, gain, alpha, c, &opts))
        .collect::<Result<_, _>>()?)
}

/// One row per proof: the case, the verdict, its reason.
fn proof_table(proofs: &[ProofReport]) -> Table {
    let mut table = Table::new(&["mode", "kind", "U_dc V", "proof", "reason"]);
    for p in proofs {
        table.push(vec![
            p.case.mode.to_string(),
            p.case.kind.name().to_owned(),
            num(p.case.dc_voltage, 3),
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

/// The subtree of a lone module's mode, as the sweep names its cases.
pub fn mode_prefix(mode: FaultMode) -> String {
    format!("mode{:02}", mode.index())
}

/// The modes' analyses as recording data: the eigenvalues at the nominal
/// point (with and without `delta_a`), a markdown certificate per mode, and
/// bar charts across the modes, each mode under `prefix(mode)`.
pub fn recording_analyses(
    lp: &Loop,
    delta_a: &ModuleA,
    modes: &[ModeCertificate],
    prefix: &dyn Fn(FaultMode) -> String,
) -> (Vec<ModeAnalysis>, Vec<ModeChart>) {
    let (a, b) = lp.model.linearize(&lp.model.nominal_point());
    let eig = |a: &ModuleA, mode| -> Vec<(f64, f64)> {
        linear::eigenvalues(&linear::closed_loop(a, &b, mode, lp.alpha, lp.gain))
            .iter()
            .map(|l| (l.re, l.im))
            .collect()
    };
    let analyses = modes
        .iter()
        .map(|m| ModeAnalysis {
            prefix: prefix(m.mode()),
            title: format!("mode {} {}", m.mode().index(), failed_set(m)),
            eigenvalues: eig(&a, m.mode()),
            eigenvalues_delta_a: eig(&(a + delta_a), m.mode()),
            document: certificate_markdown(m),
        })
        .collect();
    let chart = |name: &str, title: &str, f: &dyn Fn(&ModeCertificate) -> f64| ModeChart {
        name: name.to_owned(),
        title: title.to_owned(),
        modes: modes.iter().map(|m| m.mode().index() as f64).collect(),
        values: modes.iter().map(f).collect(),
    };
    let cert =
        |m: &ModeCertificate, f: fn(&Certificate) -> f64| m.polytope.certificate().map_or(0.0, f);
    let charts = vec![
        chart("max_re", "max Re λ, nominal [1/s]", &|m| {
            m.eigen.max_re_nominal
        }),
        chart("max_re_delta_a", "max Re λ with ΔA [1/s]", &|m| {
            m.eigen.max_re_perturbed
        }),
        chart("decay_rate", "proven decay rate [1/s] (0: none)", &|m| {
            cert(m, |c| c.decay_rate)
        }),
        chart("margin", "certificate margin (0: none)", &|m| {
            cert(m, |c| c.margin)
        }),
    ];
    (analyses, charts)
}

/// One mode's verdicts in all analyses, for a user reading it in the viewer.
fn certificate_markdown(m: &ModeCertificate) -> String {
    let e = &m.eigen;
    let mut doc = format!(
        "# Mode {} {}{}\n\n**{}**\n\n",
        m.mode().index(),
        failed_set(m),
        e.seed_name
            .map_or(String::new(), |n| format!(" (seed 001: {n})")),
        verdict(&m.polytope),
    );
    doc.push_str(&format!(
        "- (a) eigenvalues: max Re {:.4} 1/s nominal, {:.4} 1/s with seed 001's ΔA: {}\n",
        e.max_re_nominal,
        e.max_re_perturbed,
        if e.stable { "stable" } else { "unstable" }
    ));
    doc.push_str(&format!(
        "- (b) seed 001's LMI (15), D = F = I: {}; {}\n",
        if m.seed_lmi.feasible {
            "feasible"
        } else {
            "infeasible"
        },
        m.seed_lmi.reason
    ));
    let polytope = match &m.polytope {
        PolytopeOutcome::Certified(c) => format!(
            "quadratically stable over the gap box, margin {:.4}, decay rate {:.4} 1/s \
             (cond P = {:.3e}; interior-grid margin {:.4}), re-checked in f64",
            c.margin, c.decay_rate, c.p_condition, c.interior_margin
        ),
        PolytopeOutcome::UncontrollableEnd { reason, .. } => reason.clone(),
        other => failure_reason(other).unwrap_or_default(),
    };
    doc.push_str(&format!("- (c) polytope: {polytope}\n"));
    if let Some(s) = &m.structured {
        doc.push_str(&format!(
            "- (d) structured ΔA: δ = {} (frequency domain {:.4}); {}\n",
            s.delta.map_or("-".to_owned(), |d| format!("{d:.4}")),
            s.radius.upper,
            if s.covers_seed_delta_a {
                "covers seed 001's ΔA"
            } else {
                "does not cover seed 001's ΔA"
            }
        ));
    }
    doc
}

/// `a0 ± band` (mm), checked to stay between the rail and the skids.
pub fn gap_box(model: &ModuleModel, band: f64) -> Result<GapBox, String> {
    let a0 = model.nominal_gap.mm();
    if !(band.is_finite() && band > 0.0 && band < a0) {
        return Err(format!(
            "--gap-band must be in (0, {a0}) mm (the nominal gap), got {band}"
        ));
    }
    Ok(GapBox {
        min: Gap::from_mm(a0 - band),
        max: Gap::from_mm(a0 + band),
    })
}

fn failed_set(m: &ModeCertificate) -> String {
    let f: Vec<String> = m.eigen.failed.iter().map(|k| k.to_string()).collect();
    format!("{{{}}}", f.join(","))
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

fn verdict(p: &PolytopeOutcome) -> String {
    match p {
        PolytopeOutcome::Certified(_) => "certified".to_owned(),
        PolytopeOutcome::UncontrollableEnd { end, .. } => format!("uncontrollable end {end}"),
        PolytopeOutcome::VertexUnstable { .. } => "vertex unstable".to_owned(),
        PolytopeOutcome::NotCertified { .. } => "not certified".to_owned(),
    }
}

/// Why a controllable mode is not certified (`None` when it is, or when
/// it loses an end: its callers say that in their own words).
fn failure_reason(p: &PolytopeOutcome) -> Option<String> {
    match p {
        PolytopeOutcome::VertexUnstable { corner_mm, max_re } => Some(format!(
            "the closed loop at gaps ({:.1}, {:.1}) mm has max Re {max_re:.4} 1/s",
            corner_mm[0], corner_mm[1]
        )),
        PolytopeOutcome::NotCertified {
            reason,
            solver_status,
        } => Some(format!("{reason} (clarabel: {solver_status})")),
        PolytopeOutcome::Certified(_) | PolytopeOutcome::UncontrollableEnd { .. } => None,
    }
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
