//! `maglev sweep`: a base scenario under every fault it names, compared
//! with the eigenvalue verdict and the conic certificate. The sweep itself
//! (its defaults, cases, shards, fingerprint, proofs, runs and report) is
//! maglev-sweep's; this command parses, runs it on a thread pool with a
//! progress display and a recording, and prints.

use super::CmdResult;
use crate::args::{flag_value, mode_kinds, FaultArgs, LimitArgs, ViewerArgs};
use crate::files::{check_outputs, load_scenario, Scenario};
use crate::output::{num, progress_bar, Format};
use crate::recording;
use crate::sweep_report::{exit_code, print_report, report_table, summary};
use maglev_control::FaultMode;
use maglev_model::config::Range;
use maglev_model::units::{Time, Voltage};
use maglev_rerun::matrix::{Cell, CellVerdict, VerdictMatrix};
use maglev_rerun::scenario::{config_for, recorded_bytes};
use maglev_rerun::MultiRunRecording;
use maglev_sim::atomic::write_atomic;
use maglev_sim::recorder::Recorder;
use maglev_sim::scenario::Overrides;
use maglev_sim::Setup;
use maglev_sweep::progress::{self, Progress, ProgressLog};
use maglev_sweep::{
    self as sweep, Analyses, CaseResult, Hooks, Proving, Shard, ShardRun, Spread, SweepReport,
    SweepRequest,
};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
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
    pub limits: LimitArgs,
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
        duration: args.duration.map(Time::from_s),
        dt: None,
        limits: args.limits.limits(),
    };
    let scenario = load_scenario(&args.scenario, &overrides)?;
    let mut outputs: Vec<(&'static str, &std::path::Path)> = Vec::new();
    outputs.extend(args.out.as_deref().map(|p| ("--out", p)));
    outputs.extend(args.viewer.outputs());
    check_outputs(&scenario.inputs(), &outputs)?;
    let Scenario {
        file, setup: base, ..
    } = scenario;
    let spec = request(&args)?.spec(&base)?;
    let all = sweep::cases_on(&spec, &base)?;
    let mut analyses = Analyses::of(&base).map_err(|e| format!("certifying the base gain: {e}"))?;
    let mine = sweep::owned_cases(args.shard, &all);
    let jobs = args.jobs.unwrap_or_else(rayon::current_num_threads) as u64;
    let n = mine.len() as u64;
    let mut cost = file.cost(&base);
    if args.viewer.recording() {
        // Each case's traces until the case ends.
        cost = cost.holding(recorded_bytes(&base, &config_for(&file)));
    }
    let cost = cost.times(n, jobs);
    file.check_cost(&cost, &overrides.limits)
        .map_err(|e| format!("{} cases: {e}", mine.len()))?;

    let proving = args.prove.then_some(Proving {
        robust: args.robust,
        transient: args.prove_transient,
    });
    let fingerprint = sweep::fingerprint_of(&file.text, &spec, &base, proving);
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
    let every = flag_value("--progress-every", args.progress_every, Range::POSITIVE)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.jobs.unwrap_or(0))
        .build()?;
    let threads = pool.current_num_threads();
    let started = Instant::now();
    if style == ProgressStyle::Log {
        eprintln!(
            "{}",
            progress::start_line(
                &file.origin,
                &fingerprint,
                (mine.len(), all.len()),
                args.shard,
                threads,
                &sweep::report::host_name(),
            )
        );
    }
    if let Some(proving) = proving {
        let Some(analyses) = analyses.as_mut() else {
            return Err("--prove needs a module under seed 001's weighted law".into());
        };
        let opts = proving.options(&spec);
        pool.install(|| analyses.prove(&base, &mine, &opts))
            .map_err(|e| format!("proving the mode cases: {e}"))?;
        if style == ProgressStyle::Log {
            eprintln!("proofs done in {:.0} s", started.elapsed().as_secs_f64());
        }
    }
    let recording = args
        .viewer
        .open(config_for(&file), MultiRunRecording::from_stream)?;
    let bar = (style == ProgressStyle::Bar).then(|| progress_bar(mine.len() as u64, "cases"));
    let log = (style == ProgressStyle::Log).then(|| {
        ProgressLog::new(
            Progress::new(mine.len(), args.shard),
            Duration::from_secs_f64(every),
            |line: &str| eprintln!("{line}"),
        )
    });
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
    let report = SweepReport::new(
        file.origin.clone(),
        fingerprint,
        all.len(),
        args.shard
            .map(|s| (s, ShardRun::here(threads, started.elapsed()))),
        results?,
    );
    if let Some(path) = &args.out {
        write_atomic(
            path,
            (serde_json::to_string_pretty(&report)? + "\n").as_bytes(),
        )?;
    }
    if let Some(recording) = recording {
        if let Some(views) = analyses.as_ref().and_then(|a| a.views(&base, &mine)) {
            recording.log_analyses(
                &recording::mode_analyses(views.modes),
                &recording::mode_charts(views.figures),
            )?;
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

/// The sweep the arguments ask for; maglev-sweep fills in the scenario's
/// defaults and checks it ([`SweepRequest::spec`]).
fn request(args: &Args) -> Result<SweepRequest, String> {
    Ok(SweepRequest {
        module: args.module,
        modes: args.modes.clone(),
        single_magnet: args.single_magnet,
        single_chopper: args.single_chopper,
        pair_kinds: match &args.pairs {
            Some(kinds) => mode_kinds(kinds).map_err(|e| e.replace("--mode-kind", "--pairs"))?,
            None => Vec::new(),
        },
        mode_kinds: args.faults.kinds()?,
        dc_voltages: (args.faults.voltages()?.unwrap_or_default().into_iter())
            .map(Voltage::from_v)
            .collect(),
        fault_time: Time::from_s(args.fault_time),
        monte_carlo: args.monte_carlo,
        seed: args.seed,
        spread: Spread {
            magnet: args.spread_magnet,
            beam_mass: args.spread_beam_mass,
            car_mass: args.spread_car_mass,
        },
    })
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
    Some(VerdictMatrix {
        title: format!(
            "double failures: {} at {} V",
            first.case.fault.kind().name(),
            num(first.dc_voltage.v(), 3)
        ),
        channels: sweep::channel_names(base),
        cells,
    })
}
