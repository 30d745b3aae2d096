//! `maglev run`'s interface: CSV, overrides, exit codes and error messages.

mod common;

use common::*;

#[test]
fn csv_and_overrides() {
    let dir = Scratch::new("csv");
    let csv = dir.path("trace.csv").display().to_string();
    let out = maglev(&[
        "run",
        "scenarios/module-mode9.toml",
        "--csv",
        &csv,
        "--duration",
        "0.2",
        "--dt",
        "5e-5",
        "--format",
        "json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let report = json(&out);
    assert_eq!(report["time_s"].as_f64().unwrap(), 0.2);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("time_s,b0_left_m1_gap_mm,b0_left_m1_current_a,b0_left_m1_voltage_v,b0_left_m1_force_n,b0_left_m2_gap_mm"), "{header}");
    // The scenario's 1 kHz trace rate: rows at 0, 1, ..., 200 ms.
    assert_eq!(lines.count(), 201);
}

#[test]
fn malformed_scenarios_fail_with_file_line_field_reason() {
    let dir = Scratch::new("bad");
    let bad = dir.write(
        "bad.toml",
        "name = \"bad\"\nduration = 0.5\n\n[vehicle]\nkind = \"module\"\n\n[[faults]]\ntime = 0.1\nmagnet = 7\nkind = \"switch_open\"\n",
    );
    let out = maglev(&["run", &bad]);
    let err = assert_refused(&out);
    assert!(
        err.contains(&format!(
            "error: {bad}:9: field `faults[0].magnet`: unknown magnet 7"
        )),
        "{err}"
    );
    let typo = dir.write(
        "typo.toml",
        "name = \"t\"\nduration = 0.5\n[vehicle]\nkind = \"modul\"\n",
    );
    let out = maglev(&["run", &typo]);
    let err = assert_refused(&out);
    assert!(err.contains(&format!("{typo}:4: field `kind`")), "{err}");
    let out = maglev(&["run", "scenarios/no-such-file.toml"]);
    let err = assert_refused(&out);
    assert!(err.contains("no-such-file.toml"), "{err}");
}

#[test]
fn divergence_exits_non_zero_with_the_partial_summary() {
    let dir = Scratch::new("diverge");
    // Positive current feedback (u = +1000 i, a 2000/s pole: fast, but
    // within the step limit) on an unlimited chopper: the current explodes.
    dir.write(
        "wild.toml",
        "name = \"wild\"\nlaw = \"double_loop\"\n[gains]\nkp = 0.0\nkd = 0.0\nki = 0.0\nkc = -1000.0\n",
    );
    let scenario = dir.write(
        "wild-point.toml",
        "name = \"diverging point\"\nduration = 0.5\n[vehicle]\nkind = \"point\"\n[controller]\nfile = \"wild.toml\"\n[chopper]\ndc_voltage = 1e308\n",
    );
    let out = maglev(&["run", &scenario, "--format", "json"]);
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("diverged at t = ") && err.contains("module 0 (b0_left) magnet 1"),
        "{err}"
    );
    let report = json(&out);
    assert_eq!(report["outcome"], "diverged");
    assert_eq!(report["points"][0]["verdict"], "diverged");
}
