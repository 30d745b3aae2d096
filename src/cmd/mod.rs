//! One module per subcommand. Each has an `Args` (clap) and a
//! `run(Args) -> CmdResult`; files are read and printed only here.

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
pub mod synthesize_proof;
pub mod viewer;

use maglev_control::chopper::{FaultKind, RENAMED_KINDS};
use std::path::{Path, PathBuf};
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

/// A file that could not be read.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {source}")]
pub struct ReadError {
    pub path: String,
    #[source]
    pub source: std::io::Error,
}

/// Reads a whole text file, naming it in the error.
pub fn read_text(path: &Path) -> Result<String, ReadError> {
    std::fs::read_to_string(path).map_err(|source| ReadError {
        path: path.display().to_string(),
        source,
    })
}

/// Loads a parameter set of type `T` from `path`, or the shipped default.
pub fn load_or<T>(
    path: Option<&Path>,
    default: impl FnOnce() -> T,
    parse: impl FnOnce(&str, &str) -> Result<T, maglev_model::ConfigError>,
) -> Result<T, Box<dyn std::error::Error>> {
    match path {
        Some(p) => Ok(parse(&read_text(p)?, &p.display().to_string())?),
        None => Ok(default()),
    }
}

/// The module a command analyses.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ModuleArgs {
    /// Module parameter file [default: the shipped CMS-3 module,
    /// assets/params/cms3-module.toml].
    #[arg(long, value_name = "FILE")]
    pub params: Option<std::path::PathBuf>,
}

impl ModuleArgs {
    /// The file given, for [`check_outputs`].
    pub fn inputs(&self) -> Vec<(&'static str, &Path)> {
        flag_path("--params", &self.params)
    }

    /// The parameters from `--params`, or the shipped CMS-3 module.
    pub fn load(&self) -> Result<maglev_model::ModuleParams, Box<dyn std::error::Error>> {
        use maglev_model::ModuleParams;
        load_or(
            self.params.as_deref(),
            ModuleParams::cms3,
            ModuleParams::from_toml,
        )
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
    /// The file given, for [`check_outputs`].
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

/// Bytes a recording at `cfg` keeps of a run of `setup` until the run
/// ends, at most: every sample at its trace rate, each magnet's five
/// quantities, each spring force and each body's pose.
pub fn recorded_bytes(setup: &maglev_sim::Setup, cfg: &maglev_rerun::RerunConfig) -> u64 {
    let layout = setup.layout();
    let magnets = setup.vehicle.magnet_count();
    let per_sample = (8 * (1 + 5 * magnets + layout.springs + 7 * layout.bodies.len())) as u64;
    let samples =
        maglev_sim::cost::RunCost::estimate(setup, cfg.sample_interval(), 0, 0).trace_samples;
    samples.saturating_mul(per_sample)
}

/// A scenario file, its [`maglev_sim::Setup`] and every file it read (the
/// scenario first), which no output may overwrite.
pub struct Scenario {
    pub file: maglev_sim::ScenarioFile,
    pub setup: maglev_sim::Setup,
    pub inputs: Vec<PathBuf>,
}

impl Scenario {
    /// The inputs, labelled for [`check_outputs`].
    pub fn inputs(&self) -> Vec<(&'static str, &Path)> {
        let label = |i| {
            if i == 0 {
                "the scenario"
            } else {
                "a file the scenario names"
            }
        };
        self.inputs
            .iter()
            .enumerate()
            .map(|(i, p)| (label(i), p.as_path()))
            .collect()
    }
}

/// Parses a scenario file and builds its [`maglev_sim::Setup`], reading the
/// files it names relative to its own directory.
pub fn load_scenario(
    path: &Path,
    overrides: &maglev_sim::scenario::Overrides,
) -> Result<Scenario, Box<dyn std::error::Error>> {
    let origin = path.display().to_string();
    let file = maglev_sim::ScenarioFile::parse(&read_text(path)?, &origin)?;
    let base = path.parent().unwrap_or(Path::new("."));
    let mut inputs = vec![path.to_owned()];
    let setup = file.resolve(base, overrides, &mut |p| {
        inputs.push(p.to_owned());
        std::fs::read_to_string(p)
    })?;
    Ok(Scenario {
        file,
        setup,
        inputs,
    })
}

/// An output that would overwrite an input or another output.
#[derive(Debug, thiserror::Error)]
#[error("{flag} {}: {what} {}; refusing to overwrite it", output.display(), other.display())]
pub struct OutputClash {
    pub flag: &'static str,
    pub output: PathBuf,
    pub what: String,
    pub other: PathBuf,
}

/// Refuses an output file that is one of the inputs, or another output,
/// however it is spelt (the same file on disk, or the same path once the
/// directories are resolved). Devices such as `/dev/null` are not files
/// and may be named several times. `inputs` and `outputs` are (label,
/// path): `("--params", ..)`, `("--out", ..)`.
pub fn check_outputs(
    inputs: &[(&str, &Path)],
    outputs: &[(&'static str, &Path)],
) -> Result<(), OutputClash> {
    for (k, &(flag, output)) in outputs.iter().enumerate() {
        let clash = |what: String, other: &Path| OutputClash {
            flag,
            output: output.to_owned(),
            what,
            other: other.to_owned(),
        };
        if let Some((label, input)) = inputs.iter().find(|(_, i)| same_file(output, i)) {
            return Err(clash(format!("is also an input, {label}"), input));
        }
        if let Some((other_flag, other)) = outputs[..k].iter().find(|(_, o)| same_file(output, o)) {
            return Err(clash(format!("is also the output of {other_flag}"), other));
        }
    }
    Ok(())
}

/// `(flag, path)` of an optional file argument, for [`check_outputs`].
pub fn flag_path<'a>(
    flag: &'static str,
    path: &'a Option<PathBuf>,
) -> Vec<(&'static str, &'a Path)> {
    path.iter().map(|p| (flag, p.as_path())).collect()
}

/// Whether `a` and `b` name the same regular file, or would once created.
fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(ma), Ok(mb)) => {
            if !(ma.is_file() && mb.is_file()) {
                return false;
            }
            #[cfg(unix)]
            {
                use std::os::unix::fs::MetadataExt as _;
                ma.dev() == mb.dev() && ma.ino() == mb.ino()
            }
            #[cfg(not(unix))]
            {
                std::fs::canonicalize(a).ok() == std::fs::canonicalize(b).ok()
            }
        }
        (Err(_), Err(_)) => resolved(a).is_some() && resolved(a) == resolved(b),
        _ => false,
    }
}

/// `path` with its directory resolved (for a file that does not exist yet).
fn resolved(path: &Path) -> Option<PathBuf> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    Some(std::fs::canonicalize(dir).ok()?.join(path.file_name()?))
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
pub(crate) fn mode_kinds(names: &[String]) -> Result<Vec<FaultKind>, String> {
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
