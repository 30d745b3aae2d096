//! `maglev run` on every shipped scenario, as a user runs them (short
//! durations where the physics allows).

mod common;

use common::*;

/// Runs a scenario with `--format json` and returns the report.
fn run_json(scenario: &str, extra: &[&str]) -> serde_json::Value {
    let path = format!("scenarios/{scenario}");
    let mut args = vec!["run", path.as_str(), "--format", "json"];
    args.extend_from_slice(extra);
    let out = maglev(&args);
    assert!(out.status.success(), "{scenario}: {}", stderr(&out));
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{scenario}: {e}"))
}

fn verdicts(report: &serde_json::Value) -> Vec<String> {
    report["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["verdict"].as_str().unwrap().to_owned())
        .collect()
}

#[test]
fn default_scenario_prints_a_table_and_levitates() {
    let out = maglev(&["run", "scenarios/default.toml", "--duration", "0.4"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("magnet open on magnet 1"), "{text}");
    assert_eq!(text.matches(" levitated").count(), 2, "{text}");
}

#[test]
fn module_scenarios_give_their_verdicts() {
    let r = run_json("module-magnet1-failure.toml", &["--duration", "0.4"]);
    assert_eq!(verdicts(&r), ["levitated", "levitated"]);
    let r = run_json("module-bridge-short.toml", &[]);
    assert_eq!(verdicts(&r)[0], "rail strike", "{r}");
    let r = run_json("module-mode9.toml", &["--duration", "0.8"]);
    assert_eq!(verdicts(&r), ["levitated", "levitated"]);
    let r = run_json("module-mode3.toml", &["--duration", "0.6"]);
    assert_eq!(verdicts(&r), ["landed on skids", "levitated"]);
}

#[test]
fn point_lift_offs_levitate_at_eight_millimetres() {
    for name in [
        "point-liftoff-original.toml",
        "point-liftoff-optimized.toml",
    ] {
        let r = run_json(name, &[]);
        assert_eq!(verdicts(&r), ["levitated"], "{name}: {r}");
        let p = &r["points"][0];
        // Settled at the 8 mm reference (0.1 mm band) after the lift-off.
        assert!(
            (p["final_gap_mm"].as_f64().unwrap() - 8.0).abs() < 0.1,
            "{name}: {p}"
        );
        assert!(
            p["max_voltage_v"].as_f64().unwrap() <= 280.0 + 1e-9,
            "{name}: {p}"
        );
    }
}

#[test]
fn vehicle_scenarios_keep_all_twenty_points_up() {
    // Past the chopper failure at 1 s.
    let r = run_json("vehicle-cruise.toml", &["--duration", "1.2"]);
    assert_eq!(verdicts(&r), vec!["levitated"; 20], "{r}");
    assert!(r["events"]
        .as_array()
        .unwrap()
        .iter()
        .any(|e| e.as_str().unwrap().contains("switch open")));
    let r = run_json("vehicle-liftoff.toml", &["--duration", "1.0"]);
    assert_eq!(verdicts(&r), vec!["levitated"; 20], "{r}");
    for p in r["points"].as_array().unwrap() {
        // Lifted from the 16 mm skids to within 0.2 mm of 8 mm.
        assert!(
            (p["final_gap_mm"].as_f64().unwrap() - 8.0).abs() < 0.2,
            "{p}"
        );
    }
}
