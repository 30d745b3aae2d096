//! `maglev sweep`: a base scenario under every fault it names, compared
//! with the eigenvalue verdict and the conic certificate.

use super::certify::recording_analyses;
use super::run::rerun_config;
use super::viewer::ViewerArgs;
use super::{load_scenario, CmdResult, FaultArgs};
use crate::output::{num, progress_bar, Format, Table};
use maglev_control::chopper::FaultKind;
use maglev_control::FaultMode;
use maglev_model::config::Range;
use maglev_rerun::matrix::{Cell, CellVerdict, VerdictMatrix};
use maglev_rerun::MultiRunRecording;
use maglev_robust::certify::Loop;
use maglev_sim::atomic::write_atomic;
use maglev_sim::control::LawSpec;
use maglev_sim::recorder::Recorder;
use maglev_sim::scenario::Overrides;
use maglev_sim::Setup;
use maglev_sweep::progress::Progress;
use maglev_sweep::ShardRun;
use maglev_sweep::{
    self as sweep, Analyses, CaseResult, Hooks, Shard, Spread, SweepReport, SweepSpec,
};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Run a base scenario under every fault mode it names and compare the
/// simulated outcome with the eigenvalue verdict and the conic certificate.
///
/// A module scenario sweeps its 16 actuator-failure modes by default; a
/// vehicle scenario sweeps every single magnet failure and every single
/// chopper fault (gate-drive loss, switch open, switch short, bridge short,
/// half gain) on every channel, plus the 16 modes of `--module K` when
/// given. `--mode-kind` and `--udc` take lists: every case runs under each.
/// Exit code 0 when every case agrees, 1 when any disagrees (the summary
/// names them; 0 with `--disagreement-ok`), 2 on bad input or an output
/// that cannot be written, 130 when interrupted (Ctrl-C; a recording stays
/// readable up to there, with its footer; no report is written). `--out`
/// appears complete or not at all (a temporary file, renamed).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The base scenario (its own faults, if any, stay in every case).
    pub scenario: PathBuf,
    /// Sweep the 16 modes of this module (0-based, as in `maglev run`'s
    /// summary) [default: module 0 of a lone module; none for a vehicle].
    #[arg(long, value_name = "K")]
    pub module: Option<usize>,
    /// Only these modes, e.g. `0,1,9` or `3` [default: all 16].
    #[arg(long, value_delimiter = ',', value_name = "M,..")]
    pub modes: Option<Vec<FaultMode>>,
    /// Every single open-coil magnet failure [default: on for a vehicle].
    #[arg(long)]
    pub single_magnet: bool,
    /// Every single chopper fault kind on every channel [default: on for a vehicle].
    #[arg(long)]
    pub single_chopper: bool,
    /// Every pair of magnet channels failing together (780 on the 20-point
    /// vehicle), under each of these kinds (the names of --mode-kind, e.g.
    /// `magnet-open`); the summary groups them by where the two sit.
    #[arg(long, value_delimiter = ',', value_name = "KIND,..")]
    pub pairs: Option<Vec<String>>,
    #[command(flatten)]
    pub faults: FaultArgs,
    /// Prove each mode case about the nonlinear, voltage-limited module
    /// after the fault (proven levitated / proven lost / not proven, with
    /// the reason); the proof then decides the agreement, and the summary
    /// gives the proof coverage per fault kind. Seconds per case.
    #[arg(long)]
    pub prove: bool,
    /// With --prove: one proof per case over the parameter spread that
    /// encloses every Monte Carlo sample drawn (the largest |factor - 1|
    /// of each parameter), so it stands for every sample.
    #[arg(long, requires = "prove")]
    pub robust: bool,
    /// With --prove: where no certificate holds the state at the fault,
    /// enclose the fault transient by validated integration until it enters
    /// a certified set (proven levitated) or strikes the rail (proven lost),
    /// for the scenario's chopper protection. Tens of seconds per case.
    #[arg(long, requires = "prove")]
    pub prove_transient: bool,
    /// When the faults strike (s).
    #[arg(long, default_value_t = 0.1)]
    pub fault_time: f64,
    /// Simulated time of each case (s) [default: the scenario's].
    #[arg(long)]
    pub duration: Option<f64>,
    /// Monte Carlo samples per fault case beyond the nominal plant.
    #[arg(long, default_value_t = 0, value_name = "N")]
    pub monte_carlo: usize,
    /// Seed of the Monte Carlo samples (results depend on it and nothing else).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Relative standard deviation of the magnet force constant.
    #[arg(long, default_value_t = 0.02)]
    pub spread_magnet: f64,
    /// Relative standard deviation of the beam masses.
    #[arg(long, default_value_t = 0.05)]
    pub spread_beam_mass: f64,
    /// Relative standard deviation of the car-body mass.
    #[arg(long, default_value_t = 0.10)]
    pub spread_car_mass: f64,
    /// Run only shard K of N (0-based K), for batch schedulers; join the
    /// shards' `--out` files with `maglev merge`.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
    /// Worker threads [default: one per core].
    #[arg(long, short = 'j')]
    pub jobs: Option<usize>,
    /// How progress is shown on standard error: a bar on a terminal, log
    /// lines (`progress shard=1/4 done=12/60 ... rate=2.31/s eta=21s`) for
    /// a batch scheduler's output file, or nothing [default: bar on a
    /// terminal, else log].
    #[arg(long, value_enum, value_name = "HOW")]
    pub progress: Option<ProgressStyle>,
    /// Seconds between progress log lines.
    #[arg(long, default_value_t = 10.0, value_name = "S")]
    pub progress_every: f64,
    /// Print the sweep's fingerprint (what its shard reports carry) and
    /// exit without running: a batch script names the shards' directory
    /// by it, so shards of different sweeps never mix.
    #[arg(long)]
    pub print_fingerprint: bool,
    /// Write the full report as JSON to this file (what `maglev merge` reads).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Do nothing (exit 0) when `--out` already holds this sweep's finished
    /// report for this shard: a batch task that is resubmitted or retried
    /// does not redo a shard that is done.
    #[arg(long, requires = "out")]
    pub skip_done: bool,
    /// Exit 0 also when cases disagree, once the report is written: for a
    /// batch task whose disagreements the merge reports, so that a retry
    /// policy only sees real failures (2: bad input or output, 130:
    /// interrupted).
    #[arg(long)]
    pub disagreement_ok: bool,
    /// Format of what is printed.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Log every case's traces into one Rerun recording, each case under
    /// its own subtree (`mode09/vehicle/...`), with the verdict table.
    #[command(flatten)]
    pub viewer: ViewerArgs,
    #[command(flatten)]
    pub limits: super::LimitArgs,
}

/// How `maglev sweep` shows its progress.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ProgressStyle {
    Bar,
    Log,
    None,
}

pub fn run(args: Args) -> CmdResult {
    let overrides = Overrides {
        duration: args.duration,
        dt: None,
        limits: args.limits.limits(),
    };
    let scenario = load_scenario(&args.scenario, &overrides)?;
    let mut outputs: Vec<(&'static str, &std::path::Path)> = Vec::new();
    outputs.extend(args.out.as_deref().map(|p| ("--out", p)));
    outputs.extend(args.viewer.outputs());
    super::check_outputs(&scenario.inputs(), &outputs)?;
    let super::Scenario {
        file, setup: base, ..
    } = scenario;
    let spec = spec(&args, &base)?;
    if spec.fault_time >= base.steps.duration {
        return Err(format!(
            "--fault-time {} s is not before the end of the run ({} s)",
            spec.fault_time, base.steps.duration
        )
        .into());
    }
    let magnets = base.vehicle.carriers[0].magnet_x.len();
    let all = sweep::cases(&spec, base.vehicle.carriers.len(), magnets);
    if all.is_empty() {
        return Err(
            "the sweep has no cases: name --module, --single-magnet, --single-chopper or --pairs"
                .into(),
        );
    }
    let mut analyses = Analyses::of(&base).map_err(|e| format!("certifying the base gain: {e}"))?;
    let mine: Vec<_> = all
        .iter()
        .filter(|c| args.shard.is_none_or(|s| s.owns(c.index)))
        .copied()
        .collect();
    let jobs = args.jobs.unwrap_or_else(rayon::current_num_threads) as u64;
    let n = mine.len() as u64;
    let mut cost = file.cost(&base);
    if args.viewer.recording() {
        // Each case's traces until the case ends.
        cost = cost.holding(super::recorded_bytes(&base, &rerun_config(&file)));
    }
    let cost = cost.times(n, jobs);
    file.check_cost(&cost, &overrides.limits)
        .map_err(|e| format!("{} cases: {e}", mine.len()))?;

    let fingerprint = sweep::sweep_fingerprint(
        &file.text,
        &spec,
        &base,
        args.prove,
        args.robust,
        args.prove_transient,
    );
    if args.print_fingerprint {
        println!("{fingerprint}");
        return Ok(ExitCode::SUCCESS);
    }
    if let Some(out) = args.out.as_deref().filter(|_| args.skip_done) {
        if sweep::finished_report(out, &fingerprint, args.shard).is_some() {
            eprintln!(
                "sweep {fingerprint}{}: already done in {}",
                args.shard.map_or(String::new(), |s| format!(" shard {s}")),
                out.display()
            );
            return Ok(ExitCode::SUCCESS);
        }
    }
    let style = args.progress.unwrap_or(if std::io::stderr().is_terminal() {
        ProgressStyle::Bar
    } else {
        ProgressStyle::Log
    });
    let every = super::flag_value("--progress-every", args.progress_every, Range::POSITIVE)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.jobs.unwrap_or(0))
        .build()?;
    let threads = pool.current_num_threads();
    let started = Instant::now();
    if style == ProgressStyle::Log {
        eprintln!(
            "sweep {} fingerprint={fingerprint} cases={}/{}{} threads={threads} host={}",
            file.origin,
            mine.len(),
            all.len(),
            args.shard.map_or(String::new(), |s| format!(" shard={s}")),
            sweep::merge::host_name(),
        );
    }
    if args.prove {
        let Some(analyses) = analyses.as_mut() else {
            return Err("--prove needs a module under seed 001's weighted law".into());
        };
        let mut opts = maglev_robust::proof::ProofOptions::default();
        if args.robust {
            opts.spread = sweep::realized_spread(&spec.spread, spec.seed, spec.monte_carlo);
        }
        if args.prove_transient {
            opts.reach = Some(maglev_robust::proof::reach::ReachOptions::default());
        }
        pool.install(|| analyses.prove(&base, &mine, &opts))
            .map_err(|e| format!("proving the mode cases: {e}"))?;
        if style == ProgressStyle::Log {
            eprintln!("proofs done in {:.0} s", started.elapsed().as_secs_f64());
        }
    }
    let recording = args
        .viewer
        .open(rerun_config(&file), MultiRunRecording::from_stream)?;
    let bar = (style == ProgressStyle::Bar).then(|| progress_bar(mine.len() as u64, "cases"));
    let log = (style == ProgressStyle::Log)
        .then(|| ProgressLog::new(Progress::new(mine.len(), args.shard), every));
    let recorder = |_: &sweep::Case, slug: &str| -> Box<dyn Recorder> {
        Box::new(recording.as_ref().expect("only with a recording").run(slug))
    };
    let stop = super::ctrl_c_flag()?;
    let done = |case: &CaseResult| {
        if let Some(bar) = &bar {
            bar.inc(1);
        }
        if let Some(log) = &log {
            log.record(case);
        }
    };
    let hooks = Hooks {
        done: Some(&done),
        recorder: recording
            .is_some()
            .then_some(&recorder as &sweep::RecorderFor),
        stop: Some(&stop),
    };
    let results = pool.install(|| sweep::run_cases(&base, &mine, &spec, analyses.as_ref(), &hooks));
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    if let Err(sweep::SweepError::Interrupted { finished, total }) = &results {
        let recorded = recording.is_some();
        if let Some(recording) = recording {
            // The cases that ran, with the footer.
            recording.close()?;
        }
        eprintln!(
            "interrupted: {finished} of {total} cases finished{}; no report",
            if recorded {
                " (the recording holds every case up to where it stopped)"
            } else {
                ""
            }
        );
        return Ok(ExitCode::from(130));
    }
    let report = SweepReport {
        scenario: file.origin.clone(),
        fingerprint,
        total_cases: all.len(),
        shard: args.shard,
        run: args
            .shard
            .map(|_| ShardRun::here(threads, started.elapsed())),
        cases: results?,
    };
    if let Some(path) = &args.out {
        write_atomic(
            path,
            (serde_json::to_string_pretty(&report)? + "\n").as_bytes(),
        )?;
    }
    if let Some(recording) = recording {
        if let Some(analyses) = &analyses {
            log_mode_analyses(&recording, &base, &mine, analyses)?;
        }
        if let Some(matrix) = pair_matrix(&base, &report.cases) {
            recording.log_matrix(&matrix)?;
        }
        let table = report_table(&report).to_markdown();
        recording.log_report(&format!(
            "# {}\n\n{table}\n{}\n",
            file.origin,
            summary(&report)
        ))?;
        recording.close()?;
    }
    print_report(args.format, &report)?;
    if args.disagreement_ok {
        return Ok(ExitCode::SUCCESS);
    }
    Ok(exit_code(&report))
}

/// Progress log lines on standard error from the first case on (the rate
/// leaves the proofs out), at most one per `every` and one when the last
/// case finishes, from whichever worker finished a case.
struct ProgressLog {
    state: Mutex<(Progress, Instant)>,
    started: Instant,
    every: Duration,
}

impl ProgressLog {
    fn new(progress: Progress, every: f64) -> Self {
        eprintln!("{}", progress.line(Duration::ZERO));
        Self {
            state: Mutex::new((progress, Instant::now())),
            started: Instant::now(),
            every: Duration::from_secs_f64(every),
        }
    }

    fn record(&self, case: &CaseResult) {
        let Ok(mut state) = self.state.lock() else {
            return;
        };
        let (progress, last) = &mut *state;
        progress.record_case(case);
        if progress.finished() || last.elapsed() >= self.every {
            eprintln!("{}", progress.line(self.started.elapsed()));
            *last = Instant::now();
        }
    }
}

/// The double failures' verdicts as a channels × channels matrix for the
/// recording's overview; `None` when the sweep has no pairs.
fn pair_matrix(base: &Setup, results: &[CaseResult]) -> Option<VerdictMatrix> {
    let modules = base.vehicle.carriers.len();
    let magnets = base.vehicle.carriers[0].magnet_x.len();
    let grid = sweep::pairs::grid(magnets, modules, results);
    let first = grid.iter().flatten().next().map(|&i| &results[i])?;
    let cells = grid
        .iter()
        .map(|cell| {
            cell.map(|i| {
                let r = &results[i];
                Cell {
                    verdict: match (r.agree, r.outcome) {
                        (false, _) => CellVerdict::Disagree,
                        (true, sweep::SimOutcome::Levitated) => CellVerdict::Levitated,
                        (true, _) => CellVerdict::CameDown,
                    },
                    label: r.label.clone(),
                    prefix: sweep::case_slug(base, &r.case),
                }
            })
        })
        .collect();
    let channels = (0..modules)
        .flat_map(|m| {
            let name = sweep::module_name(base, m);
            (1..=magnets).map(move |k| format!("{name} magnet {k}"))
        })
        .collect();
    Some(VerdictMatrix {
        title: format!(
            "double failures: {} at {} V",
            first.case.fault.kind().name(),
            num(first.dc_voltage, 3)
        ),
        channels,
        cells,
    })
}

/// The eigenvalues and certificates of the swept modes, each under the
/// subtree of its case's traces.
fn log_mode_analyses(
    recording: &MultiRunRecording,
    base: &Setup,
    cases: &[sweep::Case],
    analyses: &Analyses,
) -> Result<(), Box<dyn std::error::Error>> {
    let (LawSpec::Weighted { gain, alpha }, Some(model)) = (&base.law, &base.module_model) else {
        return Ok(());
    };
    let lp = Loop {
        model,
        gain,
        alpha: *alpha,
    };
    let slug_of = |mode: FaultMode| {
        cases
            .iter()
            .find(|c| {
                c.sample == 0 && matches!(c.fault, sweep::Fault::Mode { mode: m, .. } if m == mode)
            })
            .map(|c| sweep::case_slug(base, c))
    };
    let swept: Vec<_> = analyses
        .certificates
        .modes
        .iter()
        .filter(|m| slug_of(m.mode()).is_some())
        .cloned()
        .collect();
    if swept.is_empty() {
        return Ok(());
    }
    let delta_a = maglev_control::seed001::delta_a();
    let prefix = |mode| slug_of(mode).unwrap_or_default();
    let (modes, charts) = recording_analyses(&lp, &delta_a, &swept, &prefix);
    recording.log_analyses(&modes, &charts)?;
    Ok(())
}

fn spec(args: &Args, base: &Setup) -> Result<SweepSpec, String> {
    let modules = base.vehicle.carriers.len();
    let lone_module = modules == 1 && base.module_model.is_some();
    let vehicle = modules > 1;
    if let Some(m) = args.module {
        if m >= modules {
            return Err(format!(
                "--module {m}: the scenario has {modules} module(s), 0..{}",
                modules - 1
            ));
        }
    }
    let any_explicit =
        args.module.is_some() || args.single_magnet || args.single_chopper || args.pairs.is_some();
    // A relative spread of half the value would already make masses negative.
    let spread = Range::closed(0.0, 0.5, "");
    let fault_time = super::flag_value("--fault-time", args.fault_time, Range::NON_NEGATIVE)?;
    Ok(SweepSpec {
        modes_of: args.module.or(lone_module.then_some(0)),
        modes: args
            .modes
            .clone()
            .unwrap_or_else(|| FaultMode::all().collect()),
        single_magnet: args.single_magnet || (vehicle && !any_explicit),
        single_chopper: args.single_chopper || (vehicle && !any_explicit),
        pair_kinds: match &args.pairs {
            Some(kinds) => {
                super::mode_kinds(kinds).map_err(|e| e.replace("--mode-kind", "--pairs"))?
            }
            None => Vec::new(),
        },
        mode_kinds: args.faults.kinds()?,
        dc_voltages: args.faults.voltages()?.unwrap_or_default(),
        fault_time,
        monte_carlo: args.monte_carlo,
        seed: args.seed,
        spread: Spread {
            magnet: super::flag_value("--spread-magnet", args.spread_magnet, spread)?,
            beam_mass: super::flag_value("--spread-beam-mass", args.spread_beam_mass, spread)?,
            car_mass: super::flag_value("--spread-car-mass", args.spread_car_mass, spread)?,
        },
    })
}

/// 0 when every case agrees, 1 otherwise.
pub fn exit_code(report: &SweepReport) -> ExitCode {
    if report.disagreements().next().is_none() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

/// Prints the report as a table (with a summary), JSON or CSV.
pub fn print_report(format: Format, report: &SweepReport) -> Result<(), serde_json::Error> {
    if format == Format::Json {
        println!("{}", serde_json::to_string_pretty(report)?);
        return Ok(());
    }
    let table = report_table(report);
    if format == Format::Csv {
        print!("{}", table.to_csv());
        return Ok(());
    }
    print!("{}", table.to_text());
    let pairs = sweep::pairs::summarize(&report.cases);
    if !pairs.is_empty() {
        println!("\nDouble failures by where the two channels sit (a lone module loses: the eigenvalues of the mode(s) it is left in):");
        print!("{}", pair_table(&pairs).to_text());
    }
    if let Some(matrix) = outcome_matrix(report) {
        println!("\nSimulated outcome per mode, fault kind and DC-link voltage ((!): the analyses disagree):");
        print!("{}", matrix.to_text());
    }
    println!("\n{}", summary(report));
    Ok(())
}

/// One row per fault kind and place of the double failures.
fn pair_table(rows: &[sweep::pairs::PairRow]) -> Table {
    let mut table = Table::new(&[
        "kind",
        "where",
        "pairs",
        "levitated",
        "came down",
        "lone module loses",
        "vehicle holds those",
        "vehicle unstable",
        "disagree",
    ]);
    for r in rows {
        table.push(vec![
            r.kind.name().to_owned(),
            r.place.name().to_owned(),
            r.cases.to_string(),
            r.levitated.to_string(),
            (r.cases - r.levitated).to_string(),
            r.module_loses.to_string(),
            r.vehicle_holds.to_string(),
            r.vehicle_unstable.to_string(),
            r.disagree.to_string(),
        ]);
    }
    table
}

/// One row per case, as printed. A vehicle sweep's cases of actuator-loss
/// kinds also get the coupled vehicle's own linear verdict (`vehicle`,
/// `vehicle max Re`) beside the lone module's (`linear`, `max Re`).
fn report_table(report: &SweepReport) -> Table {
    let with_vehicle = report.cases.iter().any(|c| c.vehicle.is_some());
    let mut header = vec!["case", "fault", "kind", "U_dc V", "linear", "max Re"];
    if with_vehicle {
        header.extend(["vehicle", "vehicle max Re"]);
    }
    header.extend([
        "certified",
        "margin",
        "decay",
        "proof",
        "simulated",
        "max dev mm",
        "max A",
        "max V",
        "settle s",
        "contact s",
        "agree",
    ]);
    let mut table = Table::new(&header);
    let opt = |x: Option<f64>, sig| x.map_or("-".to_owned(), |v| num(v, sig));
    let flag = |b: Option<bool>, yes: &str, no: &str| {
        b.map_or("-".to_owned(), |b| if b { yes } else { no }.to_owned())
    };
    for c in &report.cases {
        let mut row = vec![
            c.case.index.to_string(),
            c.label.clone(),
            c.case.fault.kind().name().to_owned(),
            num(c.dc_voltage, 3),
            flag(c.linear_stable, "stable", "unstable"),
            opt(c.max_re, 3),
        ];
        if with_vehicle {
            row.push(match c.vehicle {
                Some(v) if v.max_re.is_none() => "no equilibrium".to_owned(),
                v => flag(v.map(|v| v.stable), "stable", "unstable"),
            });
            row.push(opt(c.vehicle.and_then(|v| v.max_re), 3));
        }
        row.extend([
            flag(c.certified, "yes", "no"),
            opt(c.certificate_margin, 3),
            opt(c.decay_rate, 3),
            c.proof.clone().unwrap_or_else(|| "-".to_owned()),
            c.outcome.as_str().to_owned(),
            num(c.max_gap_deviation_mm, 3),
            num(c.max_current, 3),
            num(c.max_voltage, 3),
            opt(c.settle_time, 3),
            opt(c.contact_time, 3),
            if c.agree { "yes" } else { "NO" }.to_owned(),
        ]);
        table.push(row);
    }
    table
}

/// ` Proof coverage: switch open 3 of 16 (1 levitated, 2 lost), ...`, and
/// the proofs' reasons (each once), when the sweep proved.
fn proof_coverage(report: &SweepReport) -> String {
    let proved: Vec<&CaseResult> = report.cases.iter().filter(|c| c.proof.is_some()).collect();
    if proved.is_empty() {
        return String::new();
    }
    let mut kinds: Vec<FaultKind> = Vec::new();
    for c in &proved {
        let k = c.case.fault.kind();
        if !kinds.contains(&k) {
            kinds.push(k);
        }
    }
    let parts: Vec<String> = kinds
        .iter()
        .map(|&k| {
            let of = |tag: &str| {
                proved
                    .iter()
                    .filter(|c| c.case.fault.kind() == k && c.proof.as_deref() == Some(tag))
                    .count()
            };
            let all = proved.iter().filter(|c| c.case.fault.kind() == k).count();
            let (lev, lost) = (of("levitated"), of("lost"));
            format!(
                "{} {} of {all} ({lev} levitated, {lost} lost)",
                k.name(),
                lev + lost
            )
        })
        .collect();
    let mut text = format!(
        "\nProof coverage (proven / proved cases): {}.",
        parts.join("; ")
    );
    for c in proved {
        if let Some(reason) = &c.proof_reason {
            text.push_str(&format!(
                "\n  {}: {}: {reason}",
                c.label,
                c.proof.as_deref().unwrap_or("")
            ));
        }
    }
    text
}

/// The simulated outcome of every mode under every fault kind and voltage
/// of the report, one row per mode (nominal samples only); `None` when the
/// report has a single kind and voltage.
fn outcome_matrix(report: &SweepReport) -> Option<Table> {
    let nominal = || report.cases.iter().filter(|c| c.case.sample == 0);
    let mut columns: Vec<(FaultKind, f64)> = Vec::new();
    let mut modes: Vec<FaultMode> = Vec::new();
    for c in nominal() {
        if let sweep::Fault::Mode { mode, kind, .. } = c.case.fault {
            if !columns.contains(&(kind, c.dc_voltage)) {
                columns.push((kind, c.dc_voltage));
            }
            if !modes.contains(&mode) {
                modes.push(mode);
            }
        }
    }
    if columns.len() < 2 {
        return None;
    }
    let headers: Vec<String> = std::iter::once("mode".to_owned())
        .chain(
            columns
                .iter()
                .map(|(k, u)| format!("{} {} V", k.name(), num(*u, 3))),
        )
        .collect();
    let mut table = Table::new(&headers.iter().map(String::as_str).collect::<Vec<_>>());
    for mode in modes {
        let mut row = vec![mode.to_string()];
        for &(kind, u) in &columns {
            let cell = nominal().find(|c| {
                c.dc_voltage == u
                    && matches!(c.case.fault, sweep::Fault::Mode { mode: m, kind: k, .. } if m == mode && k == kind)
            });
            row.push(cell.map_or("-".to_owned(), |c| {
                let mark = if c.agree { "" } else { " (!)" };
                format!("{}{mark}", short_outcome(c.outcome))
            }));
        }
        table.push(row);
    }
    Some(table)
}

fn short_outcome(o: sweep::SimOutcome) -> &'static str {
    match o {
        sweep::SimOutcome::Levitated => "levitated",
        sweep::SimOutcome::LandedOnSkids => "landed",
        sweep::SimOutcome::RailStrike => "rail strike",
        sweep::SimOutcome::Diverged => "diverged",
    }
}

fn summary(report: &SweepReport) -> String {
    let count = |f: &dyn Fn(&CaseResult) -> bool| report.cases.iter().filter(|c| f(c)).count();
    let levitated = count(&|c| c.outcome == sweep::SimOutcome::Levitated);
    let certified = count(&|c| c.certified == Some(true));
    let mut text = format!(
        "{} cases{}: {levitated} levitated, {} came down; {certified} certified.",
        report.cases.len(),
        report.shard.map_or(String::new(), |s| format!(
            " (shard {s} of {} in all)",
            report.total_cases
        )),
        report.cases.len() - levitated,
    );
    let bad: Vec<&CaseResult> = report.disagreements().collect();
    if bad.is_empty() {
        text.push_str(" The eigenvalues, the certificates and the simulation agree on every case.");
    } else {
        text.push_str(&format!("\nDISAGREEMENT in {} case(s):", bad.len()));
        for c in bad {
            text.push_str(&format!(
                "\n  case {} ({}): {}",
                c.case.index,
                c.label,
                c.disagreement.as_deref().unwrap_or("")
            ));
        }
    }
    text.push_str(&proof_coverage(report));
    text
}
