//! The fuzz targets' bodies, shared with the root test `tests/fuzz_regressions.rs`
//! (which includes this file with `#[path]`), so a committed crash input
//! goes through exactly the code the fuzzer ran.
//!
//! Every function takes the raw fuzz input and must not panic, hang or
//! allocate without bound whatever it is: a parse or resolve error is a
//! correct answer.

use maglev_control::file::ControllerFile;
use maglev_model::{BallRigParams, ModuleParams, PointParams, Time};
use maglev_sim::cost::Limits;
use maglev_sim::memory::MemoryRecorder;
use maglev_sim::recorder::Tee;
use maglev_sim::scenario::Overrides;
use maglev_sim::{RunControl, ScenarioFile, Setup, Simulation};
use std::path::Path;

/// Separates a scenario from the files it may read in a resolve input: the
/// text before the first separator is the scenario, each later part a file
/// served to the resolver's reads in order (after the shipped assets).
pub const PART_SEPARATOR: &str = "\n#%%\n";

/// Simulated time of a short run (s): the scenario's duration is clamped to
/// it (through the same `--duration` override as the CLI's).
pub const SHORT_RUN_DURATION: f64 = 2e-3;

/// Electrical steps a short run may take; a scenario needing more (a tiny
/// `dt`, or a mechanical step of many electrical steps) only resolves.
pub const SHORT_RUN_MAX_STEPS: u64 = 20_000;

/// The files under `assets/` a scenario may name, by file name.
const ASSETS: &[(&str, &str)] = &[
    (
        "cms3-module.toml",
        include_str!("../../assets/params/cms3-module.toml"),
    ),
    (
        "nudt-point.toml",
        include_str!("../../assets/params/nudt-point.toml"),
    ),
    (
        "ball-rig.toml",
        include_str!("../../assets/params/ball-rig.toml"),
    ),
    (
        "ft-free-common-p.toml",
        include_str!("../../assets/controllers/ft-free-common-p.toml"),
    ),
    (
        "ft-weighted.toml",
        include_str!("../../assets/controllers/ft-weighted.toml"),
    ),
];

fn text(data: &[u8]) -> std::borrow::Cow<'_, str> {
    String::from_utf8_lossy(data)
}

/// `scenario_parse`: parse and validate a scenario file.
pub fn scenario_parse(data: &[u8]) {
    match ScenarioFile::parse(&text(data), "fuzz.toml") {
        Ok(file) => {
            let _ = file.csv_path();
            let _ = file.trace_interval();
        }
        Err(e) => {
            let _ = e.to_string();
        }
    }
}

/// `params_parse`: the input as each of the three parameter files, and the
/// quantities the simulator derives from a valid one.
pub fn params_parse(data: &[u8]) {
    let text = text(data);
    match ModuleParams::from_toml(&text, "fuzz.toml") {
        Ok(p) => {
            let _ = (p.magnet(), p.load(), p.nominal_gap(), p.skid_gap());
            let _ = (p.magnet_x(), p.beam_length(), p.vehicle());
        }
        Err(e) => {
            let _ = e.to_string();
        }
    }
    match PointParams::from_toml(&text, "fuzz.toml") {
        Ok(p) => {
            let _ = (p.magnet(), p.protection());
            let _ = p.equilibrium_current();
        }
        Err(e) => {
            let _ = e.to_string();
        }
    }
    match BallRigParams::from_toml(&text, "fuzz.toml") {
        Ok(p) => {
            let _ = p.equilibrium_mass();
        }
        Err(e) => {
            let _ = e.to_string();
        }
    }
}

/// `controller_parse`: a controller file; a valid one must survive its own
/// round trip through `to_toml` (what `maglev synthesize` writes).
pub fn controller_parse(data: &[u8]) {
    match ControllerFile::from_toml(&text(data), "fuzz.toml") {
        Ok(file) => {
            let _ = file.module_gain();
            let written = file.to_toml();
            let back = ControllerFile::from_toml(&written, "written.toml")
                .unwrap_or_else(|e| panic!("a valid controller file does not read back: {e}"));
            assert_eq!(back.law, file.law);
        }
        Err(e) => {
            let _ = e.to_string();
        }
    }
}

/// Parses the scenario part of `data` and resolves it, the reads served from
/// the shipped assets (by file name), else from the input's later parts.
fn resolve(data: &[u8], overrides: impl Fn(&ScenarioFile) -> Overrides) -> Option<Setup> {
    let text = text(data);
    let mut parts = text.split(PART_SEPARATOR);
    let scenario = parts.next().unwrap_or_default();
    let file = match ScenarioFile::parse(scenario, "scenarios/fuzz.toml") {
        Ok(file) => file,
        Err(e) => {
            let _ = e.to_string();
            return None;
        }
    };
    let mut read = |path: &Path| -> std::io::Result<String> {
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if let Some((_, asset)) = ASSETS.iter().find(|(n, _)| *n == name) {
            return Ok((*asset).to_owned());
        }
        parts
            .next()
            .map(str::to_owned)
            .ok_or_else(|| std::io::Error::from(std::io::ErrorKind::NotFound))
    };
    match file.resolve(Path::new("scenarios"), &overrides(&file), &mut read) {
        Ok(setup) => Some(setup),
        Err(e) => {
            let _ = e.to_string();
            None
        }
    }
}

/// `scenario_resolve`: parse and resolve (as `maglev run` does before it
/// simulates), and derive what the run would start from.
pub fn scenario_resolve(data: &[u8]) {
    if let Some(setup) = resolve(data, |_| Overrides::default()) {
        let _ = setup.layout();
        let _ = setup.coil_time_constant();
        let _ = setup.fastest_pole();
        let _ = setup.reference_at(0.0);
    }
}

/// `short_run`: resolve with the duration clamped to
/// [`SHORT_RUN_DURATION`] and simulate that.
pub fn short_run(data: &[u8]) {
    // The cost estimate refuses the inputs over the step budget.
    let Some(setup) = resolve(data, |file| Overrides {
        duration: Some(Time::from_s(
            file.scenario.duration.s().min(SHORT_RUN_DURATION),
        )),
        dt: None,
        limits: Limits {
            max_steps: SHORT_RUN_MAX_STEPS,
            ..Limits::DEFAULT
        },
    }) else {
        return;
    };
    let mut sim = match Simulation::new(setup) {
        Ok(sim) => sim,
        Err(e) => {
            let _ = e.to_string();
            return;
        }
    };
    let mut memory = MemoryRecorder::every(1e-4);
    let mut tee = Tee::new();
    tee.push(&mut memory);
    match sim.run(&mut tee, RunControl::default()) {
        Ok(summary) => {
            let _ = summary.to_string();
        }
        Err(e) => {
            let _ = e.to_string();
        }
    }
}
