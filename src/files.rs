//! The files a command reads and the outputs it may write: inputs read
//! whole and named in their errors, scenarios with every file they name, and
//! the refusal of an output that would overwrite an input or another output.

use maglev_model::config::ParamFile;
use std::path::{Path, PathBuf};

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

/// The parameter file at `path`, or the shipped set of its kind.
pub fn load_params<P: ParamFile>(path: Option<&Path>) -> Result<P, Box<dyn std::error::Error>> {
    match path {
        Some(p) => Ok(P::parse(&read_text(p)?, &p.display().to_string())?),
        None => Ok(P::shipped()),
    }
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
