//! `maglev merge`: joins the shards of a sweep into the unsharded report.

use super::CmdResult;
use crate::files::{check_outputs, read_text};
use crate::output::{num, Format, Table};
use crate::sweep_report::{exit_code, print_report};
use maglev_sweep::merge::Contribution;
use maglev_sweep::{self as sweep, SweepReport};
use std::path::PathBuf;

/// Join the `--out` files of `maglev sweep --shard K/N` runs into the report
/// the unsharded sweep gives (same cases, same order, same figures). Refuses
/// shards of different sweeps, duplicated cases and missing shards (naming
/// the shards to rerun). What each shard contributed (cases, outcomes,
/// host, wall time, cases per core-second) is printed on standard error.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The shard reports (JSON), in any order.
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
    /// Write the merged report as JSON to this file (complete or not at
    /// all; it may not be one of the shards).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Format of what is printed.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

pub fn run(args: Args) -> CmdResult {
    let inputs: Vec<(&str, &std::path::Path)> = args
        .shards
        .iter()
        .map(|p| ("a shard", p.as_path()))
        .collect();
    let outputs: Vec<(&'static str, &std::path::Path)> =
        args.out.iter().map(|p| ("--out", p.as_path())).collect();
    check_outputs(&inputs, &outputs)?;
    let mut shards = Vec::new();
    for path in &args.shards {
        let name = path.display().to_string();
        let report: SweepReport = serde_json::from_str(&read_text(path)?)
            .map_err(|e| format!("{name}: not a sweep report: {e}"))?;
        shards.push((name, report));
    }
    let sweep::merge::Merged {
        report,
        contributions,
    } = sweep::merge(shards)?;
    if let Some(path) = &args.out {
        let json = serde_json::to_string_pretty(&report)? + "\n";
        maglev_sim::atomic::write_atomic(path, json.as_bytes())?;
    }
    // On standard error, so that stdout stays the report in its format.
    eprint!("{}", contribution_table(&contributions).to_text());
    print_report(args.format, &report)?;
    Ok(exit_code(&report))
}

/// One row per shard: what it brought, where and how fast it ran.
fn contribution_table(contributions: &[Contribution]) -> Table {
    let mut table = Table::new(&[
        "shard",
        "file",
        "cases",
        "levitated",
        "down",
        "disagree",
        "host",
        "threads",
        "wall s",
        "cases/core-s",
    ]);
    for c in contributions {
        let run = c.run.as_ref();
        table.push(vec![
            c.shard.to_string(),
            c.name.clone(),
            c.cases.to_string(),
            c.levitated.to_string(),
            (c.cases - c.levitated).to_string(),
            c.disagree.to_string(),
            run.map_or("-".into(), |r| r.host.clone()),
            run.map_or("-".into(), |r| r.threads.to_string()),
            run.map_or("-".into(), |r| num(r.elapsed_s, 3)),
            c.cases_per_core_second().map_or("-".into(), |r| num(r, 3)),
        ]);
    }
    table
}
