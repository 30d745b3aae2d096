use super::*;
use crate::control::LawSpec;
use crate::cost::Limits;
use crate::recorder::Side;
use maglev_model::config::ConfigError;
use std::path::Path;

const MINIMAL: &str = "name = \"m\"\nduration = 0.5\n\n[vehicle]\nkind = \"module\"\n";

/// The file loader of a scenario that names no other file.
fn no_files(path: &Path) -> std::io::Result<String> {
    unreachable!(
        "the scenario reads no file, yet asked for {}",
        path.display()
    )
}

fn err(text: &str) -> ConfigError {
    ScenarioFile::parse(text, "s.toml").unwrap_err()
}

#[test]
fn minimal_module_resolves_to_the_seed_law() {
    let f = ScenarioFile::parse(MINIMAL, "s.toml").unwrap();
    let setup = f
        .resolve(Path::new("."), &Overrides::default(), &mut no_files)
        .unwrap();
    assert!(matches!(setup.law, LawSpec::Weighted { .. }));
    assert_eq!(setup.steps.substeps(), 10);
}

#[test]
fn fault_errors_name_their_line() {
    let text = format!("{MINIMAL}\n[[faults]]\ntime = 0.1\nmagnet = 1\nkind = \"switch_open\"\n\n[[faults]]\ntime = 0.2\nmagnet = 5\nkind = \"switch_open\"\n");
    let e = err(&text);
    assert_eq!(e.field, "faults[1].magnet");
    assert_eq!(e.line, Some(14), "{e}");
    assert!(
        e.to_string()
            .starts_with("s.toml:14: field `faults[1].magnet`: unknown magnet 5"),
        "{e}"
    );
}

#[test]
fn fault_after_the_end_is_rejected() {
    let text = format!("{MINIMAL}\n[[faults]]\ntime = 0.6\nmode = 9\n");
    let e = err(&text);
    assert_eq!(
        (e.field.as_str(), e.line),
        ("faults[0].time", Some(8)),
        "{e}"
    );
}

#[test]
fn a_vehicle_fault_names_its_module() {
    let vehicle = MINIMAL.replace("\"module\"", "\"vehicle\"");
    let text = format!(
        "{vehicle}\n[[faults]]\ntime = 0.1\nbogie = 1\nmagnet = 2\nkind = \"magnet_open\"\n"
    );
    let e = err(&text);
    assert_eq!(
        (e.field.as_str(), e.line),
        ("faults[0].side", Some(7)),
        "{e}"
    );
    let f = ScenarioFile::parse(
        &text.replace("bogie = 1", "bogie = 1\nside = \"right\""),
        "s.toml",
    )
    .unwrap();
    let setup = f
        .resolve(Path::new("."), &Overrides::default(), &mut no_files)
        .unwrap();
    let module = &setup.vehicle.carriers[setup.faults[0].module].info;
    assert_eq!((module.bogie, module.side), (1, Side::Right));
}

#[test]
fn the_cost_is_checked_before_the_track_is_synthesized() {
    // 2e6 points of 10⁴ sinusoids: 2e10 terms, minutes of synthesis.
    let text = MINIMAL.replace("duration = 0.5", "duration = 1000.0")
        + "[track]\nprofile = \"random\"\nspeed = 0.5\nwavelength_min = 0.01\ncomponents = 10000\n";
    let f = ScenarioFile::parse(&text, "s.toml").unwrap();
    let start = std::time::Instant::now();
    let e = f
        .resolve(Path::new("."), &Overrides::default(), &mut no_files)
        .unwrap_err();
    assert!(start.elapsed().as_secs_f64() < 1.0);
    assert_eq!(
        (e.field.as_str(), e.line),
        ("track.wavelength_min", Some(9)),
        "{e}"
    );
    assert!(e.reason.contains("--max-steps"), "{e}");
    // With the steps unlimited, the table's memory is refused instead.
    let cost = {
        let limits = Limits {
            max_steps: u64::MAX,
            max_bytes: 0,
        };
        let e = f
            .resolve(
                Path::new("."),
                &Overrides {
                    limits,
                    ..Overrides::default()
                },
                &mut no_files,
            )
            .unwrap_err();
        e.reason
    };
    assert!(cost.contains("--max-memory"), "{cost}");
}

#[test]
fn too_large_a_step_is_rejected_against_the_closed_loop_pole() {
    let text = MINIMAL.replace(
        "duration = 0.5",
        "duration = 0.5\ndt = 1e-3\nmechanical_dt = 1e-3\n[controller]\nrate = 1000.0\n",
    );
    let f = ScenarioFile::parse(&text, "s.toml").unwrap();
    let e = f
        .resolve(Path::new("."), &Overrides::default(), &mut no_files)
        .unwrap_err();
    assert_eq!((e.field.as_str(), e.line), ("dt", Some(3)), "{e}");
    assert!(e.reason.contains("too large for the current loop"), "{e}");
}
