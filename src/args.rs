//! The clap argument groups several commands share: the module and gain
//! analysed, the cost limits, the fault kinds and voltages, and where a
//! Rerun recording goes; and the checks of their values.

use crate::files::{flag_path, load_params, read_text};
use maglev_control::chopper::{FaultKind, RENAMED_KINDS};
use maglev_rerun::{open_stream, OpenedStream, RerunConfig, RerunError, Sink};
use std::path::{Path, PathBuf};

/// The module a command analyses.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ModuleArgs {
    /// Module parameter file [default: the shipped CMS-3 module,
    /// assets/params/cms3-module.toml].
    #[arg(long, value_name = "FILE")]
    pub params: Option<std::path::PathBuf>,
}

impl ModuleArgs {
    /// The file given, for [`check_outputs`](crate::files::check_outputs).
    pub fn inputs(&self) -> Vec<(&'static str, &Path)> {
        flag_path("--params", &self.params)
    }

    /// The parameters from `--params`, or the shipped CMS-3 module.
    pub fn load(&self) -> Result<maglev_model::ModuleParams, Box<dyn std::error::Error>> {
        use maglev_model::ModuleParams;
        load_params::<ModuleParams>(self.params.as_deref())
    }
}

/// The module gain a command analyses.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct GainArgs {
    /// Controller file with a weighted state-feedback gain
    /// [default: seed 001's K' with α = 320].
    #[arg(long, value_name = "FILE")]
    pub controller: Option<std::path::PathBuf>,
}

impl GainArgs {
    /// The file given, for [`check_outputs`](crate::files::check_outputs).
    pub fn inputs(&self) -> Vec<(&'static str, &Path)> {
        flag_path("--controller", &self.controller)
    }

    /// The gain and α from `--controller`, or seed 001's K'.
    pub fn load(&self) -> Result<(maglev_control::ModuleGain, f64), Box<dyn std::error::Error>> {
        module_gain(self.controller.as_deref())
    }
}

/// The weighted module gain and α from a controller file, or seed 001's K'.
pub fn module_gain(
    path: Option<&Path>,
) -> Result<(maglev_control::ModuleGain, f64), Box<dyn std::error::Error>> {
    let Some(path) = path else {
        return Ok((
            maglev_control::seed001::k_prime(),
            maglev_control::seed001::ALPHA,
        ));
    };
    let origin = path.display().to_string();
    let file = maglev_control::file::ControllerFile::from_toml(&read_text(path)?, &origin)?;
    file.module_gain().ok_or_else(|| {
        format!("{origin}: field `law`: a module needs law = \"weighted_state_feedback\"").into()
    })
}

/// A flag's number in its valid `range`, or `--flag: must be ..., got x`:
/// nothing non-finite reaches the analyses.
pub fn flag_value(
    flag: &str,
    value: f64,
    range: maglev_model::config::Range,
) -> Result<f64, String> {
    range
        .check(flag, value)
        .map_err(|e| format!("{flag}: {}", e.reason))
}

/// `--max-steps` and `--max-memory`: what the runs of a command may cost,
/// checked against their estimate before anything is allocated.
#[derive(Debug, Clone, clap::Args)]
pub struct LimitArgs {
    /// Refuse runs estimated at more steps than this (electrical steps, and
    /// the random track's synthesis at 100 sinusoid terms a step; a sweep
    /// counts all its cases).
    #[arg(long, value_name = "N", default_value_t = maglev_sim::cost::Limits::DEFAULT.max_steps)]
    pub max_steps: u64,
    /// Refuse runs estimated to hold more memory than this (bytes): the
    /// track table, the summary, a recording's traces.
    #[arg(long, value_name = "BYTES", default_value_t = maglev_sim::cost::Limits::DEFAULT.max_bytes)]
    pub max_memory: u64,
}

impl LimitArgs {
    pub fn limits(&self) -> maglev_sim::cost::Limits {
        maglev_sim::cost::Limits {
            max_steps: self.max_steps,
            max_bytes: self.max_memory,
        }
    }
}

/// `--mode-kind` and `--udc`: how a mode's failed actuators fail, and at
/// which DC-link voltages (`maglev sweep`, `maglev certify --prove`).
#[derive(Debug, clap::Args)]
pub struct FaultArgs {
    /// What a mode's failed actuators do, one or more of: switch-open (one
    /// bridge switch open: freewheel at ~0 V, the slow L/R decay of the
    /// seed's L), magnet-open (coil break: no current at once),
    /// gate-drive-loss (both switches open: -U_dc until the current is 0),
    /// switch-short (one switch shorted: only 0..+U_dc), bridge-short (both
    /// shorted: +U_dc until the over-current trip), or all.
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "KIND,..",
        default_value = "switch-open"
    )]
    pub mode_kind: Vec<String>,
    /// DC-link voltages (V), e.g. `280,330,400`: every case under each
    /// [default: the parameter file's].
    #[arg(long, value_delimiter = ',', value_name = "V,..")]
    pub udc: Option<Vec<f64>>,
}

impl FaultArgs {
    pub fn kinds(&self) -> Result<Vec<FaultKind>, String> {
        mode_kinds(&self.mode_kind)
    }

    /// The voltages given, each checked positive and finite.
    pub fn voltages(&self) -> Result<Option<Vec<f64>>, String> {
        if let Some(u) = self
            .udc
            .iter()
            .flatten()
            .find(|u| !(u.is_finite() && **u > 0.0))
        {
            return Err(format!("--udc: {u} V is not a positive DC-link voltage"));
        }
        Ok(self.udc.clone())
    }
}

/// The `--mode-kind` names, the fault each gives a mode's failed actuators.
const MODE_KINDS: [(&str, FaultKind); 5] = [
    ("switch-open", FaultKind::SwitchOpen),
    ("magnet-open", FaultKind::MagnetOpen),
    ("gate-drive-loss", FaultKind::GateDriveLoss),
    ("switch-short", FaultKind::SwitchShort),
    ("bridge-short", FaultKind::BridgeShort),
];

/// The fault kinds of `--mode-kind` values; a renamed one gets its new name.
pub fn mode_kinds(names: &[String]) -> Result<Vec<FaultKind>, String> {
    let mut kinds = Vec::new();
    for name in names {
        let name = name.trim();
        if name == "all" {
            kinds.extend(MODE_KINDS.iter().map(|(_, k)| *k));
            continue;
        }
        if let Some((_, k)) = MODE_KINDS.iter().find(|(n, _)| *n == name) {
            kinds.push(*k);
            continue;
        }
        let renamed = RENAMED_KINDS
            .iter()
            .find(|(old, _)| old.replace('_', "-") == name);
        return Err(match renamed {
            Some((_, new)) => {
                let (kind, why) = new.split_once(' ').unwrap_or((new, ""));
                format!(
                    "--mode-kind {name} was renamed: use {} {why}",
                    kind.replace('_', "-")
                )
            }
            None => format!(
                "--mode-kind: unknown kind `{name}` (one of {}, or all)",
                MODE_KINDS.map(|(n, _)| n).join(", ")
            ),
        });
    }
    // Each kind once, in the order first named (`all,magnet-open` is all).
    let mut unique = Vec::new();
    for k in kinds {
        if !unique.contains(&k) {
            unique.push(k);
        }
    }
    Ok(unique)
}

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

    /// The output file given (`--rrd`), for [`check_outputs`](crate::files::check_outputs).
    pub fn outputs(&self) -> Vec<(&'static str, &Path)> {
        self.rrd.iter().map(|p| ("--rrd", p.as_path())).collect()
    }
}
