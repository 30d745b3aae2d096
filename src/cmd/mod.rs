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
pub mod viewer;

use maglev_control::chopper::{FaultKind, RENAMED_KINDS};
use std::path::Path;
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

/// Parses a scenario file and builds its [`maglev_sim::Setup`], reading the
/// files it names relative to its own directory.
pub fn load_scenario(
    path: &Path,
    overrides: &maglev_sim::scenario::Overrides,
) -> Result<(maglev_sim::ScenarioFile, maglev_sim::Setup), Box<dyn std::error::Error>> {
    let origin = path.display().to_string();
    let file = maglev_sim::ScenarioFile::parse(&read_text(path)?, &origin)?;
    let base = path.parent().unwrap_or(Path::new("."));
    let setup = file.resolve(base, overrides, &mut |p| std::fs::read_to_string(p))?;
    Ok((file, setup))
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
fn mode_kinds(names: &[String]) -> Result<Vec<FaultKind>, String> {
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
