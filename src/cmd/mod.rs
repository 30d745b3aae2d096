//! One module per subcommand. Each has an `Args` (clap) and a
//! `run(Args) -> CmdResult`, and imports no other command: what several
//! share is in [`crate::args`] (argument groups), [`crate::files`] (inputs
//! and outputs), [`crate::output`], [`crate::sweep_report`] and
//! [`crate::recording`] (printing), and what a library caller would need
//! is in the crates.

pub mod certify;
pub mod ellipsoid;
pub mod linearize;
pub mod merge;
pub mod modes;
pub mod place;
pub mod run;
pub mod step;
pub mod sweep;
pub mod synthesize;

use std::process::ExitCode;

/// What a subcommand returns: the exit code, or an error for `main` to print.
pub type CmdResult = Result<ExitCode, Box<dyn std::error::Error>>;

/// `error: outer: inner: innermost` on one line.
pub fn error_chain(err: &dyn std::error::Error) -> String {
    let mut text = err.to_string();
    let mut source = err.source();
    while let Some(s) = source {
        let s_text = s.to_string();
        if !text.contains(&s_text) {
            text.push_str(": ");
            text.push_str(&s_text);
        }
        source = s.source();
    }
    text
}

/// A flag that Ctrl-C sets, for a command that stops cleanly on it (its
/// outputs stay readable up to there).
pub fn ctrl_c_flag() -> Result<std::sync::Arc<std::sync::atomic::AtomicBool>, ctrlc::Error> {
    use std::sync::atomic::{AtomicBool, Ordering};
    let stop = std::sync::Arc::new(AtomicBool::new(false));
    let flag = std::sync::Arc::clone(&stop);
    ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed))?;
    Ok(stop)
}
