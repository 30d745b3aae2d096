//! Where a command's Rerun recording goes: the `--rrd`, `--spawn` and
//! `--connect` options that `run`, `sweep` and `certify` share.

use maglev_rerun::{open_stream, OpenedStream, RerunConfig, RerunError, Sink};
use std::path::{Path, PathBuf};

/// The Rerun sinks of a command.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ViewerArgs {
    /// Save the traces as a Rerun recording (.rrd), readable even if the run
    /// is interrupted; open it with `rerun FILE`. It ends with the RRD
    /// footer (the chunk manifest `rerun rrd verify` checks), also after
    /// Ctrl-C; a write that fails is an error naming the file.
    #[arg(long, value_name = "FILE")]
    pub rrd: Option<PathBuf>,
    /// Leave the RRD footer out of the --rrd file (it then costs no memory
    /// per chunk while logging, and `rerun rrd verify` refuses the file;
    /// `rerun rrd optimize` can add it later).
    #[arg(long, requires = "rrd")]
    pub no_rrd_footer: bool,
    /// Stream the traces to a new Rerun viewer (`rerun` on PATH, from
    /// `pip install rerun-sdk==0.36.3`). Without --rrd a missing viewer is an
    /// error; with it, a warning.
    #[arg(long)]
    pub spawn: bool,
    /// Stream the traces over gRPC to a running viewer, e.g.
    /// rerun+http://127.0.0.1:9876/proxy.
    #[arg(long, value_name = "URL")]
    pub connect: Option<String>,
}

impl ViewerArgs {
    /// Whether a recording is asked for (it holds the traces in memory).
    pub fn recording(&self) -> bool {
        !self.sinks().is_empty()
    }

    /// The sinks asked for, `.rrd` first.
    pub fn sinks(&self) -> Vec<Sink> {
        let mut sinks: Vec<Sink> = self.rrd.iter().map(Sink::rrd).collect();
        if self.spawn {
            sinks.push(Sink::spawn());
        }
        sinks.extend(self.connect.iter().map(Sink::connect));
        sinks
    }

    /// Opens the sinks for a recording of type `T` (`from_stream` makes it):
    /// every sink must open, except that with an `.rrd` file among them a
    /// viewer that cannot be reached is a warning on stderr. `None` when no
    /// sink was asked for.
    pub fn open<T>(
        &self,
        mut cfg: RerunConfig,
        from_stream: fn(OpenedStream, RerunConfig) -> T,
    ) -> Result<Option<T>, RerunError> {
        let sinks = self.sinks();
        if sinks.is_empty() {
            return Ok(None);
        }
        cfg.rrd_footer = !self.no_rrd_footer;
        let (rec, failures) = open_stream(&sinks, &cfg, self.rrd.is_some())?;
        for failure in failures {
            eprintln!("warning: {failure} (the recording still goes to the .rrd file)");
        }
        Ok(Some(from_stream(rec, cfg)))
    }

    /// The output file given (`--rrd`), for [`super::check_outputs`].
    pub fn outputs(&self) -> Vec<(&'static str, &Path)> {
        self.rrd.iter().map(|p| ("--rrd", p.as_path())).collect()
    }
}
