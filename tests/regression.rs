//! The regression suite over every fault mode: the CMS-3 module under seed
//! 001's K' must give, in all three analyses, the verdicts reviewed in
//! `assets/regression/module-modes.toml`. A failing mode prints the mode,
//! what was expected and what was measured.

use serde::Deserialize;
use std::process::Command;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Expectations {
    scenario: String,
    max_deviation_mm: f64,
    max_landing_time_s: f64,
    modes: Vec<ExpectedMode>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ExpectedMode {
    mode: u8,
    linear: String,
    certified: bool,
    outcome: String,
}

fn sweep(args: &[&str]) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_maglev"))
        .arg("sweep")
        .args(args)
        .args(["--format", "json"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("maglev runs");
    assert!(
        out.status.code() == Some(0) || out.status.code() == Some(1),
        "sweep failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("sweep prints JSON")
}

fn expectations(path: &str) -> Expectations {
    let text = std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path))
        .unwrap();
    toml::from_str(&text).unwrap()
}

/// Checks every case of a 16-mode report against the reviewed file and
/// returns the failures, one line each.
fn check_modes(report: &serde_json::Value, exp: &Expectations) -> Vec<String> {
    let cases = report["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 16, "one case per fault mode");
    let mut failures = Vec::new();
    for (case, e) in cases.iter().zip(&exp.modes) {
        assert_eq!(case["mode"], e.mode);
        let linear = if case["linear_stable"].as_bool().unwrap() {
            "stable"
        } else {
            "unstable"
        };
        let certified = case["certified"].as_bool().unwrap();
        let outcome = case["outcome"].as_str().unwrap();
        let dev = case["max_gap_deviation_mm"].as_f64().unwrap();
        let mut problems = Vec::new();
        if linear != e.linear {
            problems.push(format!("linear: expected {}, measured {linear}", e.linear));
        }
        if certified != e.certified {
            problems.push(format!(
                "certified: expected {}, measured {certified}",
                e.certified
            ));
        }
        if outcome != e.outcome {
            problems.push(format!(
                "simulation: expected {}, measured {outcome}",
                e.outcome
            ));
        }
        if e.outcome == "levitated" && dev > exp.max_deviation_mm {
            problems.push(format!(
                "gap deviation: expected <= {} mm, measured {dev:.3} mm",
                exp.max_deviation_mm
            ));
        }
        if e.outcome != "levitated" {
            match case["contact_time"].as_f64() {
                Some(t) if t <= exp.max_landing_time_s => {}
                t => problems.push(format!(
                    "landing: expected within {} s, measured {t:?}",
                    exp.max_landing_time_s
                )),
            }
        }
        if !case["agree"].as_bool().unwrap() {
            problems.push(format!("analyses disagree: {}", case["disagreement"]));
        }
        if !problems.is_empty() {
            failures.push(format!("mode {}: {}", e.mode, problems.join("; ")));
        }
    }
    failures
}

#[test]
fn every_fault_mode_of_the_module_with_the_seed_gain() {
    let exp = expectations("assets/regression/module-modes.toml");
    let report = sweep(&[&exp.scenario]);
    let failures = check_modes(&report, &exp);
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct VehicleExpectations {
    scenario: String,
    duration_s: f64,
    cases: usize,
    outcome: String,
    max_deviation_mm: f64,
}

/// Every single magnet failure of the 20-point vehicle is tolerated: it is
/// certified (a single failure of its module) and the vehicle stays
/// levitated within the reviewed band.
#[test]
fn every_single_magnet_failure_of_the_vehicle_is_tolerated() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/regression/vehicle-single-magnet.toml");
    let exp: VehicleExpectations = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let duration = exp.duration_s.to_string();
    let report = sweep(&[&exp.scenario, "--single-magnet", "--duration", &duration]);
    let cases = report["cases"].as_array().unwrap();
    assert_eq!(cases.len(), exp.cases);
    let mut failures = Vec::new();
    for c in cases {
        let dev = c["max_gap_deviation_mm"].as_f64().unwrap();
        let outcome = c["outcome"].as_str().unwrap();
        let certified = c["certified"].as_bool();
        if outcome != exp.outcome || dev > exp.max_deviation_mm || certified != Some(true) {
            failures.push(format!(
                "{}: expected {} within {} mm and certified, measured {outcome}, {dev:.3} mm, certified {certified:?}",
                c["label"], exp.outcome, exp.max_deviation_mm
            ));
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}
