//! `maglev`: the command line of the fault-tolerant maglev suspension
//! simulator. Each subcommand lives in `cmd/`; this file only dispatches and
//! turns errors into one-line messages and exit codes.

mod args;
mod cmd;
mod files;
mod output;
mod recording;
mod sweep_report;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Fault-tolerant multi-magnet maglev suspension: simulate, analyse and
/// certify what happens when a chopper or a magnet fails.
#[derive(Debug, Parser)]
#[command(name = "maglev", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Eigenvalue verdict of every fault mode of a module (seed 001).
    Modes(cmd::modes::Args),
    /// PI state feedback by pole placement for a single-point plant (seed 002).
    Place(cmd::place::Args),
    /// Print the linearized matrices of a parameter set.
    Linearize(cmd::linearize::Args),
    /// Time responses of the reduced models (seed 000 lift-off, seed 002 step).
    Step(cmd::step::Args),
    /// Simulate a scenario file on the rigid-body model (rapier).
    Run(cmd::run::Args),
    /// Run a scenario under every fault mode it names; compare with the analyses.
    Sweep(cmd::sweep::Args),
    /// Join the shards of a sweep.
    Merge(cmd::merge::Args),
    /// Robust stability certificate of a module gain in each fault mode (LMI).
    Certify(cmd::certify::Args),
    /// Fault-tolerant gain synthesis by LMI; writes a controller file.
    Synthesize(cmd::synthesize::Args),
    /// Seed 000's saturation ellipsoid and its LMI counterpart.
    Ellipsoid(cmd::ellipsoid::Args),
    // (more subcommands are registered here)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // `print!` panics when stdout cannot be written (`> /dev/full`, a full
    // disk, a closed pipe): that is an output error like any other, a line
    // on stderr and exit code 2, not a panic. The unwinding still finishes
    // the files being written (a recording's footer, a temporary file's
    // removal).
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if stdout_failure(info.payload()).is_none() {
            default_hook(info);
        }
    }));
    let result = match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| dispatch(cli))) {
        Ok(result) => result,
        Err(payload) => match stdout_failure(payload.as_ref()) {
            Some(message) => Err(message.into()),
            None => std::panic::resume_unwind(payload),
        },
    };
    match result {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {}", cmd::error_chain(err.as_ref()));
            ExitCode::from(2)
        }
    }
}

/// `cannot write to stdout: REASON` if a panic is `print!`'s failure.
fn stdout_failure(payload: &(dyn std::any::Any + Send)) -> Option<String> {
    let text = match payload.downcast_ref::<String>() {
        Some(s) => s.as_str(),
        None => *payload.downcast_ref::<&str>()?,
    };
    let reason = text.strip_prefix("failed printing to stdout: ")?;
    Some(format!("cannot write to stdout: {reason}"))
}

fn dispatch(cli: Cli) -> cmd::CmdResult {
    match cli.command {
        Command::Modes(args) => cmd::modes::run(args),
        Command::Place(args) => cmd::place::run(args),
        Command::Linearize(args) => cmd::linearize::run(args),
        Command::Step(args) => cmd::step::run(args),
        Command::Run(args) => cmd::run::run(args),
        Command::Sweep(args) => cmd::sweep::run(args),
        Command::Merge(args) => cmd::merge::run(args),
        Command::Certify(args) => cmd::certify::run(args),
        Command::Synthesize(args) => cmd::synthesize::run(args),
        Command::Ellipsoid(args) => cmd::ellipsoid::run(args),
        // (and dispatched here)
    }
}
