//! `maglev run`: simulate a scenario file on the rapier model.

use super::CmdResult;
use crate::args::{LimitArgs, ViewerArgs};
use crate::files::{check_outputs, load_scenario, Scenario};
use crate::output::{num, print, progress_bar, Format, Table};
use maglev_model::Time;
use maglev_rerun::scenario::{config_for, recorded_bytes};
use maglev_rerun::RerunRecorder;
use maglev_sim::atomic::AtomicFile;
use maglev_sim::csv::CsvRecorder;
use maglev_sim::memory::MemoryRecorder;
use maglev_sim::recorder::{Event, EventLevel, Tee};
use maglev_sim::scenario::Overrides;
use maglev_sim::summary::Outcome;
use maglev_sim::{RunControl, SimError, Simulation, Summary};
use std::path::PathBuf;
use std::process::ExitCode;

/// Runs a scenario (vehicle, controller, chopper, track, fault schedule) on
/// the rigid-body model and prints a summary per suspension point: gap
/// range, peak current and voltage, contacts, whether it settled, and the
/// verdict (levitated / landed on skids / rail strike / diverged).
///
/// Exit code 0 when the run completes, whatever the verdict; 130 when
/// interrupted (Ctrl-C; the outputs are complete up to there); 3 when the
/// simulation diverges; 2 on bad input or an output that cannot be
/// written, or a run estimated over `--max-steps` or `--max-memory` (before
/// it starts). The CSV appears only once complete (it is written to a
/// temporary file and renamed); an output naming an input is refused.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scenario file (TOML), e.g. scenarios/default.toml.
    pub scenario: PathBuf,
    /// Write the samples as CSV to FILE (instead of the scenario's output.csv).
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Simulated time (s), instead of the scenario's.
    #[arg(long, value_name = "SECONDS")]
    pub duration: Option<f64>,
    /// Electrical step (s), instead of the scenario's; the mechanical step
    /// stays the same multiple of it.
    #[arg(long, value_name = "SECONDS")]
    pub dt: Option<f64>,
    /// How to print the summary.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    #[command(flatten)]
    pub limits: LimitArgs,
    #[command(flatten)]
    pub viewer: ViewerArgs,
}

/// One suspension point of the summary, in display units.
#[derive(Debug, serde::Serialize)]
struct PointRow {
    point: String,
    min_gap_mm: f64,
    max_gap_mm: f64,
    final_gap_mm: f64,
    max_current_a: f64,
    max_voltage_v: f64,
    skid_contacts: usize,
    rail_contacts: usize,
    settled: bool,
    verdict: String,
}

#[derive(Debug, serde::Serialize)]
struct Report {
    scenario: String,
    outcome: Outcome,
    /// Simulated time reached and planned (s).
    time_s: f64,
    duration_s: f64,
    points: Vec<PointRow>,
    /// Warnings and errors of the run (faults, contacts, divergence).
    events: Vec<String>,
}

pub fn run(args: Args) -> CmdResult {
    let overrides = Overrides {
        duration: args.duration.map(Time::from_s),
        dt: args.dt.map(Time::from_s),
        limits: args.limits.limits(),
    };
    let scenario = load_scenario(&args.scenario, &overrides)?;
    let csv_path = args.csv.as_deref().or(scenario.file.csv_path());
    let mut outputs: Vec<(&'static str, &std::path::Path)> = Vec::new();
    outputs.extend(csv_path.map(|p| {
        (
            if args.csv.is_some() {
                "--csv"
            } else {
                "output.csv"
            },
            p,
        )
    }));
    outputs.extend(args.viewer.outputs());
    check_outputs(&scenario.inputs(), &outputs)?;
    let Scenario { file, setup, .. } = scenario;
    if args.viewer.recording() {
        let held = recorded_bytes(&setup, &config_for(&file));
        file.check_cost(&file.cost(&setup).holding(held), &overrides.limits)?;
    }
    let duration = setup.steps.duration.s();
    let mut sim = Simulation::new(setup)?;

    let mut csv = match args.csv.as_deref().or(file.csv_path()) {
        Some(path) => Some(CsvRecorder::create(path, file.trace_interval())?),
        None => None,
    };
    let mut recording = args
        .viewer
        .open(config_for(&file), RerunRecorder::from_stream)?;
    // Keeps the events for the report; one sample per run is enough.
    let mut log = MemoryRecorder::every(f64::MAX);
    let mut tee = Tee::new();
    if let Some(r) = csv.as_mut() {
        tee.push(r);
    }
    if let Some(r) = recording.as_mut() {
        tee.push(r);
    }
    tee.push(&mut log);

    let stop = super::ctrl_c_flag()?;
    let bar = progress_bar((duration * 1e3).round() as u64, "ms simulated");
    let mut progress = |t: f64| bar.set_position((t * 1e3) as u64);
    let result = sim.run(
        &mut tee,
        RunControl {
            stop: Some(&stop),
            progress: Some(&mut progress),
        },
    );
    bar.finish_and_clear();
    drop(tee);
    // The CSV is renamed into place and the recording gets its footer, also
    // after an interruption or a divergence (both are complete up to
    // there); a CSV that lost a row is not.
    let saved = save(csv, recording);

    match result {
        Ok(summary) => {
            report(args.format, &summary, &log.events)?;
            saved?;
            Ok(if summary.outcome == Outcome::Interrupted {
                eprintln!(
                    "interrupted at t = {:.4} s; the outputs are complete up to there",
                    summary.time.s()
                );
                ExitCode::from(130)
            } else {
                ExitCode::SUCCESS
            })
        }
        Err(err) => match err.summary() {
            Some(summary) => {
                report(args.format, summary, &log.events)?;
                eprintln!("error: {}", super::error_chain(&err));
                if let Err(e) = saved {
                    eprintln!("error: {}", super::error_chain(e.as_ref()));
                }
                Ok(ExitCode::from(
                    if matches!(err, SimError::Diverged { .. }) {
                        3
                    } else {
                        2
                    },
                ))
            }
            None => Err(err.into()),
        },
    }
}

/// Puts the CSV in place and closes the recording (its footer); the first
/// error, naming the file.
fn save(
    csv: Option<CsvRecorder<AtomicFile>>,
    recording: Option<RerunRecorder>,
) -> Result<(), Box<dyn std::error::Error>> {
    let csv = csv.map(CsvRecorder::commit).transpose();
    let rrd = recording.map(RerunRecorder::close).transpose();
    csv?;
    rrd?;
    Ok(())
}

fn report(format: Format, summary: &Summary, events: &[Event]) -> Result<(), serde_json::Error> {
    let rows: Vec<PointRow> = summary
        .points
        .iter()
        .map(|p| PointRow {
            point: p.name.clone(),
            min_gap_mm: p.min_gap.mm(),
            max_gap_mm: p.max_gap.mm(),
            final_gap_mm: p.final_gap.mm(),
            max_current_a: p.max_current.a(),
            max_voltage_v: p.max_voltage.v(),
            skid_contacts: p.skid_contacts,
            rail_contacts: p.rail_contacts,
            settled: p.settled,
            verdict: p.verdict.to_string(),
        })
        .collect();
    let mut table = Table::new(&[
        "point",
        "min gap mm",
        "max gap mm",
        "final gap mm",
        "max i A",
        "max |v| V",
        "skid",
        "rail",
        "settled",
        "verdict",
    ]);
    for r in &rows {
        table.push(vec![
            r.point.clone(),
            num(r.min_gap_mm, 4),
            num(r.max_gap_mm, 4),
            num(r.final_gap_mm, 4),
            num(r.max_current_a, 4),
            num(r.max_voltage_v, 4),
            r.skid_contacts.to_string(),
            r.rail_contacts.to_string(),
            if r.settled { "yes" } else { "no" }.to_owned(),
            r.verdict.clone(),
        ]);
    }
    let events: Vec<String> = events
        .iter()
        .filter(|e| e.level >= EventLevel::Warn)
        .map(|e| {
            let place = match (e.module, e.magnet) {
                (Some(m), Some(k)) => format!("module {m} magnet {}: ", k + 1),
                (Some(m), None) => format!("module {m}: "),
                _ => String::new(),
            };
            format!("{:.4} s {place}{}", e.time.s(), e.message)
        })
        .collect();
    if format == Format::Table {
        println!(
            "{}: {:?} at t = {:.4} s of {:.4} s",
            summary.name,
            summary.outcome,
            summary.time.s(),
            summary.duration.s()
        );
        for e in &events {
            println!("  {e}");
        }
    }
    let report = Report {
        scenario: summary.name.clone(),
        outcome: summary.outcome,
        time_s: summary.time.s(),
        duration_s: summary.duration.s(),
        points: rows,
        events,
    };
    print(format, &report, &table)
}
