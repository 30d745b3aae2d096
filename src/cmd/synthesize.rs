//! `maglev synthesize`: fault-tolerant gain synthesis by LMI over the gap
//! polytope, seed 001's weighting, and the certificate of the result; with
//! `--prove`, the weighted gain the proof certifies best ([`proof`]).

mod proof;

use super::CmdResult;
use crate::args::ModuleArgs;
use crate::files::{check_outputs, flag_path};
use crate::output::{num, Format, Table};
use maglev_control::FaultMode;
use maglev_model::module::ModuleModel;
use maglev_robust::certify::{CertifyOptions, PolytopeOutcome};
use maglev_robust::lmi::Backend;
use maglev_robust::polytope::GapBox;
use maglev_robust::synthesis::{design, Candidate, Design, Method, SynthesisOptions};
use maglev_robust::synthesis_pick::{self, list};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

/// Synthesize a fault-tolerant module gain: one common Lyapunov matrix for
/// every tolerated fault mode and gap vertex (Y = KP), seed 001's weighting of
/// it, and a gain weighted by construction (P-K iteration); each certified
/// on all 16 modes. Writes the chosen gain as a controller file.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub module: ModuleArgs,
    /// Fault modes to tolerate, as indices [default: the 9 tolerable modes
    /// 0,1,2,4,5,6,8,9,10].
    #[arg(long, value_delimiter = ',', value_name = "LIST")]
    pub modes: Vec<FaultMode>,
    /// Write the controller file here [default: print it to stdout and the
    /// report to stderr].
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Bound on the scaled gain norm |K_s| (V/mm, V/(mm/s), V/A per unit of
    /// alpha) [default: 3 x that of seed 001's K'].
    #[arg(long, value_name = "KAPPA")]
    pub max_gain: Option<f64>,
    /// Which gain to make and write: auto makes all three and writes the
    /// first weighted gain certified on every tolerated mode; a method makes
    /// only that one.
    #[arg(long, value_enum, default_value_t = Pick::Auto)]
    pub method: Pick,
    /// Half-width of the gap box around the nominal gap (mm).
    #[arg(long, default_value_t = 1.0, value_name = "MM")]
    pub gap_band: f64,
    /// What solves the synthesis's SDPs; clarabel also finds the per-mode
    /// Lyapunov matrices (certify --solver clarabel). Either way every gain
    /// and decay rate is re-checked in f64, so the two cross-check each other.
    #[arg(long, value_enum, default_value_t = Solver::Dense)]
    pub solver: Solver,
    /// Format of the report.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Synthesize for the proof instead: search seed 001's weighted gain
    /// structure for the gain that `certify --prove` proves levitated in
    /// the most tolerated cases under `--proof-kinds` at `--proof-udc`, and
    /// bound what any gain can prove (the free-gain relaxation). Minutes.
    #[arg(long)]
    pub prove: bool,
    #[command(flatten)]
    pub proof: proof::ProofArgs,
}

/// `--solver`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Solver {
    /// The dense primal-dual interior-point method: fast on these small
    /// block problems.
    Dense,
    /// clarabel.
    Clarabel,
}

impl From<Solver> for Backend {
    fn from(solver: Solver) -> Self {
        match solver {
            Solver::Dense => Backend::Dense,
            Solver::Clarabel => Backend::Clarabel,
        }
    }
}

/// The gain `--method` selects.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Pick {
    Auto,
    /// The free LMI gain (not implementable by two end controllers).
    Free,
    /// The free gain after seed 001's weighting.
    FreeWeighted,
    /// The gain weighted by construction.
    Weighted,
}

impl Pick {
    /// The method of the one gain to make; `None`: make all, write the
    /// design's choice.
    fn method(self) -> Option<Method> {
        match self {
            Pick::Auto => None,
            Pick::Free => Some(Method::Free),
            Pick::FreeWeighted => Some(Method::FreeThenWeighted),
            Pick::Weighted => Some(Method::WeightedIteration),
        }
    }
}

pub fn run(args: Args) -> CmdResult {
    check_outputs(&args.module.inputs(), &flag_path("--out", &args.out))?;
    let params = args.module.load()?;
    let model = ModuleModel::new(&params);
    if args.prove {
        return proof::run(
            &args.proof,
            &args.modes,
            args.out.as_deref(),
            args.format,
            &model,
            &params.chopper.protection(),
        );
    }
    let mut opts = SynthesisOptions::seed(&model);
    opts.gaps =
        GapBox::around_nominal(&model, args.gap_band).map_err(|e| format!("--gap-band {e}"))?;
    opts.solver = args.solver.into();
    if !args.modes.is_empty() {
        let modes = synthesis_pick::tolerable(&args.modes).map_err(|e| format!("--modes: {e}"))?;
        opts.tolerated = modes.to_vec();
    }
    if let Some(k) = args.max_gain {
        if !(k.is_finite() && k > 0.0) {
            return Err(format!("--max-gain must be positive, got {k}").into());
        }
        opts.max_gain = k;
    }
    if let Some(method) = args.method.method() {
        opts.methods = vec![method];
    }
    let mut certify = CertifyOptions::seed(&model);
    certify.gaps = opts.gaps;
    certify.solver = opts.solver.into();
    let d = design(&model, &opts, &certify)?;
    let pick = synthesis_pick::pick(&d, args.method.method()).ok_or_else(|| {
        let free = format!(
            "no common Lyapunov matrix with |K_s| <= {:.3} was verified, not even at decay rate 0 \
             (a narrower --gap-band or a larger --max-gain may help)",
            opts.max_gain
        );
        let weighted = "seed 001's K', where the P-K iteration starts, is not certified on every \
                        tolerated mode over this gap box";
        let why = match args.method {
            Pick::Weighted => weighted.to_owned(),
            Pick::Free | Pick::FreeWeighted => free,
            Pick::Auto => format!("{free}; and {weighted}"),
        };
        format!(
            "no gain was synthesized for modes {} over gaps {:.1}..{:.1} mm: {why}",
            list(&opts.tolerated),
            opts.gaps.min.mm(),
            opts.gaps.max.mm()
        )
    })?;
    let chosen = &d.candidates[pick];
    let file = synthesis_pick::controller_file(&d, pick);
    let report = render(args.format, &d, pick)?;
    match &args.out {
        Some(path) => {
            maglev_sim::atomic::write_atomic(path, file.to_toml().as_bytes())?;
            print!("{report}");
            // stderr, so that a JSON or CSV report on stdout stays parseable.
            eprintln!("wrote {}", path.display());
        }
        None => {
            eprint!("{report}");
            print!("{}", file.to_toml());
        }
    }
    let _ = std::io::stdout().flush();
    if chosen.covers(&d.tolerated) {
        Ok(ExitCode::SUCCESS)
    } else {
        eprintln!(
            "warning: the written gain is not certified on every tolerated mode ({})",
            list(&d.tolerated)
        );
        Ok(ExitCode::from(1))
    }
}

fn short(m: Method) -> &'static str {
    match m {
        Method::Free => "free",
        Method::FreeThenWeighted => "free+weighting",
        Method::WeightedIteration => "weighted",
    }
}

/// One row per mode, one column per candidate: the certified decay rate.
fn mode_table(d: &Design) -> Table {
    let mut header = vec![
        "mode".to_owned(),
        "failed".to_owned(),
        "tolerated".to_owned(),
    ];
    header.extend(d.candidates.iter().map(|c| short(c.method).to_owned()));
    let refs: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut t = Table::new(&refs);
    for mode in FaultMode::all() {
        let failed: Vec<String> = mode.failed().map(|k| k.to_string()).collect();
        let mut row = vec![
            mode.index().to_string(),
            format!("{{{}}}", failed.join(",")),
            if d.tolerated.contains(&mode) {
                "yes"
            } else {
                ""
            }
            .to_owned(),
        ];
        for c in &d.candidates {
            row.push(cell(c, mode));
        }
        t.push(row);
    }
    t
}

fn cell(c: &Candidate, mode: FaultMode) -> String {
    let m = &c.report.modes[mode.index() as usize];
    match &m.polytope {
        PolytopeOutcome::Certified(cert) => num(cert.decay_rate, 4),
        PolytopeOutcome::UncontrollableEnd { .. } => "no end".to_owned(),
        PolytopeOutcome::VertexUnstable { .. } => "unstable".to_owned(),
        PolytopeOutcome::NotCertified { .. } => "not cert.".to_owned(),
    }
}

fn render(format: Format, d: &Design, pick: usize) -> Result<String, serde_json::Error> {
    Ok(match format {
        Format::Json => format!("{}\n", serde_json::to_string_pretty(d)?),
        Format::Csv => mode_table(d).to_csv(),
        Format::Table => {
            let mut t = Table::new(&[
                "method",
                "weighted",
                "|K_s|",
                "common decay",
                "worst decay",
                "certified",
                "written",
            ]);
            for (i, c) in d.candidates.iter().enumerate() {
                let opt = |v: Option<f64>| v.map_or("-".to_owned(), |x| num(x, 4));
                t.push(vec![
                    short(c.method).to_owned(),
                    if c.weighted { "yes" } else { "no" }.to_owned(),
                    num(c.gain_norm, 4),
                    opt(c.common_decay_rate),
                    opt(c.worst_mode_decay_rate),
                    format!("{}/{}", c.certified().len(), 16),
                    if i == pick { "<-" } else { "" }.to_owned(),
                ]);
            }
            format!(
                "{}\nCertified decay rate (1/s) per mode, by method:\n{}\n{}\n",
                t.to_text(),
                mode_table(d).to_text(),
                legend(d)
            )
        }
    })
}

fn legend(d: &Design) -> String {
    let mut lines = vec![format!(
        "tolerated modes {}; |K_s| <= {:.3}; gaps {:.1}..{:.1} mm; alpha = {}; synthesis SDPs \
         solved by {}.",
        list(&d.tolerated),
        d.max_gain,
        d.gaps_mm[0],
        d.gaps_mm[1],
        d.alpha,
        d.solver.describe()
    )];
    lines.push(
        "common decay: one Lyapunov matrix for every tolerated mode and vertex (also covers \
         switching between them); worst decay: the smallest per-mode certified rate over the \
         tolerated modes (certify's criterion)."
            .to_owned(),
    );
    for c in &d.candidates {
        lines.push(format!("  {:<15} {}", short(c.method), c.method.describe()));
    }
    lines.join("\n")
}
