//! `maglev merge`: joins the shards of a sweep into the unsharded report.

use super::{read_text, CmdResult};
use crate::output::Format;
use maglev_sweep::{self as sweep, SweepReport};
use std::path::PathBuf;

/// Join the `--out` files of `maglev sweep --shard K/N` runs into the report
/// the unsharded sweep gives (same cases, same order, same figures). Refuses
/// shards of different sweeps, duplicated cases and missing shards.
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
    super::check_outputs(&inputs, &outputs)?;
    let mut shards = Vec::new();
    for path in &args.shards {
        let name = path.display().to_string();
        let report: SweepReport = serde_json::from_str(&read_text(path)?)
            .map_err(|e| format!("{name}: not a sweep report: {e}"))?;
        shards.push((name, report));
    }
    let merged = sweep::merge(shards)?;
    if let Some(path) = &args.out {
        let json = serde_json::to_string_pretty(&merged)? + "\n";
        maglev_sim::atomic::write_atomic(path, json.as_bytes())?;
    }
    super::sweep::print_report(args.format, &merged)?;
    Ok(super::sweep::exit_code(&merged))
}
