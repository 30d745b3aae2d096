//! End-to-end tests of the analysis commands as a user runs them.

mod common;

use common::*;

/// The whole 16-row verdict of docs/physics.md ("The 4-magnet module")
/// through the command line: seed 001's L1..L5 stable, and exactly the 7 modes that lose an end or
/// three magnets unstable.
#[test]
fn modes_json_gives_the_sixteen_mode_verdict() {
    let text = stdout(&maglev_ok(&["modes", "--format", "json"]));
    let rows: serde_json::Value = serde_json::from_str(&text).unwrap();
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 16);
    let expected_stable = [0, 1, 2, 4, 5, 6, 8, 9, 10];
    for (m, row) in rows.iter().enumerate() {
        assert_eq!(row["mode"], m as u64);
        let stable = row["stable"].as_bool().unwrap();
        assert_eq!(stable, expected_stable.contains(&m), "mode {m}: {row}");
        // The verdict agrees with the sign of both abscissae.
        let re = row["max_re_nominal"]
            .as_f64()
            .unwrap()
            .max(row["max_re_perturbed"].as_f64().unwrap());
        assert_eq!(stable, re < 0.0);
    }
    for (name, m) in [("L1", 1), ("L2", 2), ("L3", 9), ("L4", 6), ("L5", 10)] {
        assert_eq!(rows[m]["seed_name"], name);
    }
}

#[test]
fn modes_csv_has_a_header_and_sixteen_rows() {
    let text = stdout(&maglev_ok(&["modes", "--format", "csv"]));
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 17);
    assert!(lines[0].starts_with("mode,failed,seed"));
    assert!(lines[10].starts_with("9,\"{1,4}\",L3,"), "{}", lines[10]);
}

#[test]
fn place_reproduces_seed002() {
    let text = stdout(&maglev_ok(&["place", "--format", "json"]));
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let k = v["gains"]["k"].as_array().unwrap();
    // 0.2 %: see maglev-control's seeds test for why (mass from 4-digit data).
    for (k, e) in k.iter().zip([13267.5, 158.2, 0.6703]) {
        assert!((k.as_f64().unwrap() / e - 1.0).abs() < 2e-3, "{k} vs {e}");
    }
    assert!((v["gains"]["k_s"].as_f64().unwrap() / 1.542e5 - 1.0).abs() < 2e-3);
    assert!(v["note"].as_str().unwrap().contains("0.629"));
}

#[test]
fn step_reports_each_case() {
    let text = stdout(&maglev_ok(&["step", "--format", "json", "--dt", "2e-5"]));
    let cases: serde_json::Value = serde_json::from_str(&text).unwrap();
    let cases = cases.as_array().unwrap();
    assert_eq!(cases.len(), 5);
    // Ball rig: settles in ~0.3 s (seed: about 0.35 s), no overshoot.
    let ts = cases[0]["settling_time"].as_f64().unwrap();
    assert!((0.25..0.45).contains(&ts), "{ts}");
    assert!(cases[0]["overshoot_percent"].as_f64().unwrap() < 1.0);
    // Point, two-quadrant chopper: every case levitates at 8 mm.
    for c in &cases[1..] {
        assert_eq!(c["outcome"], "levitated", "{c}");
        assert!(c["steady_state_error"].as_f64().unwrap().abs() < 1e-6);
    }
    // Saturated cases hit the ±280 V limit.
    assert_eq!(cases[2]["peak_voltage"], 280.0);
}

#[test]
fn four_quadrant_chopper_lets_the_original_gains_strike_the_rail() {
    let text = stdout(&maglev_ok(&[
        "step",
        "point",
        "--chopper",
        "four-quadrant",
        "--format",
        "json",
        "--dt",
        "2e-5",
    ]));
    let cases: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert!(
        cases[1]["outcome"]
            .as_str()
            .unwrap()
            .starts_with("rail strike"),
        "{}",
        cases[1]
    );
    assert_eq!(cases[3]["outcome"], "levitated");
}

#[test]
fn linearize_prints_the_module_matrices() {
    let text = stdout(&maglev_ok(&["linearize", "module", "--json"]));
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    // Row-major 8×8; row 3 is c̈1, whose c1 entry is the seed's t1 > 0.
    let a = v["a"].as_array().unwrap();
    assert_eq!(a.len(), 8);
    assert_eq!(a[0].as_array().unwrap().len(), 8);
    assert!(a[2][0].as_f64().unwrap() > 0.0);
    assert_eq!(a[0][2], 1.0);
    // Open loop the module is unstable (a positive real eigenvalue).
    assert!(v["eigenvalues"][0][0].as_f64().unwrap() > 0.0);
}

/// The README's `--gaps 7,9` and the spaced `--gaps 7 9` name the same
/// operating point: the same output, byte for byte, and not the nominal one.
#[test]
fn linearize_takes_the_gaps_comma_separated_or_spaced() {
    let comma = stdout(&maglev_ok(&[
        "linearize",
        "module",
        "--gaps",
        "7,9",
        "--json",
    ]));
    let spaced = stdout(&maglev_ok(&[
        "linearize",
        "module",
        "--gaps",
        "7",
        "9",
        "--json",
    ]));
    assert_eq!(comma, spaced);
    assert!(comma.contains("c = (7.000, 9.000) mm"), "{comma}");
}

#[test]
fn bad_parameter_file_gives_one_line_with_file_line_and_field() {
    let dir = Scratch::new("bad-params");
    let text = std::fs::read_to_string("assets/params/cms3-module.toml")
        .unwrap()
        .replace("turns = 324.0", "turns = -324.0");
    let path = dir.write("bad.toml", &text);
    let out = maglev(&["modes", "--params", &path]);
    let err = assert_refused(&out);
    let line = text.lines().position(|l| l.starts_with("turns")).unwrap() + 1;
    assert_eq!(
        err.trim(),
        format!(
            "error: {}:{line}: field `magnet.turns`: must be a positive finite number, got -324",
            path
        )
    );
    assert_eq!(err.lines().count(), 1);
}

#[test]
fn controller_file_with_the_wrong_law_is_rejected() {
    let dir = Scratch::new("wrong-law");
    let path = dir.write(
        "c.toml",
        "name = \"x\"\nlaw = \"double_loop\"\n[gains]\nkp = 1.0\nkd = 1.0\nki = 0.0\nkc = 1.0\n",
    );
    let out = maglev(&["modes", "--controller", &path]);
    let err = assert_refused(&out);
    assert!(err.contains("field `law`"), "{err}");
}

/// The vehicle's cases through the command line: the healthy vehicle and
/// the 40 coil breaks, each with an equilibrium and stable; one case in
/// detail carries its Jacobian; an unknown case is one line, exit 2.
#[test]
fn linearize_vehicle_lists_every_single_coil_break() {
    let text = stdout(&maglev_ok(&["linearize", "vehicle", "--format", "json"]));
    let cases: serde_json::Value = serde_json::from_str(&text).unwrap();
    let cases = cases.as_array().unwrap();
    assert_eq!(cases.len(), 41);
    assert_eq!(cases[0]["case"], "healthy");
    assert_eq!(cases[40]["case"], "b4_right:4");
    assert!(cases.iter().all(|c| c["verdict"] == "stable"), "{text}");
    let text = stdout(&maglev_ok(&[
        "linearize",
        "vehicle",
        "--case",
        "b2_left:1",
        "--format",
        "json",
    ]));
    let one: serde_json::Value = serde_json::from_str(&text).unwrap();
    // 23 degrees of freedom, their rates and the 39 coils still intact.
    assert_eq!(one[0]["a"].as_array().unwrap().len(), 2 * 23 + 39);
    let out = maglev(&["linearize", "vehicle", "--case", "b9_left:1"]);
    let err = assert_refused(&out);
    assert!(err.contains("--case b9_left:1: no such case"), "{err}");
}
