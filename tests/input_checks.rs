//! Every bad input is refused before work starts: exit code 2, one line
//! naming the file, the line and the field, no panic, and no run or
//! allocation beyond the cost estimate (each of these returns at once; the
//! unchecked inputs ran forever, panicked or diverged).

mod common;

use common::*;
use std::process::Output;

const MODULE: &str = "name = \"m\"\nduration = 0.5\n\n[vehicle]\nkind = \"module\"\n";
const VEHICLE: &str = "name = \"v\"\nduration = 0.5\n\n[vehicle]\nkind = \"vehicle\"\n";

/// The 1-based line of the first line of `text` that starts with `key`.
fn line_of(text: &str, key: &str) -> usize {
    text.lines()
        .position(|l| l.trim_start().starts_with(key))
        .unwrap_or_else(|| panic!("no `{key}` in {text}"))
        + 1
}

/// `out` is a refusal: exit 2, no panic, stderr starting with
/// `error: {origin}:{line}: field `{field}`:` and containing `reason`.
fn refused(out: &Output, origin: &str, line: usize, field: &str, reason: &str) {
    let err = assert_refused(out);
    let head = format!("error: {origin}:{line}: field `{field}`: ");
    assert!(err.starts_with(&head), "want `{head}...`, got `{err}`");
    assert!(err.contains(reason), "want `{reason}` in `{err}`");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
}

/// `maglev run` of the scenario `text` is refused at the line of `key`.
fn run_refused(name: &str, text: &str, key: &str, field: &str, reason: &str) {
    let dir = Scratch::new(name);
    let path = dir.write("s.toml", text);
    let out = maglev(&["run", &path]);
    refused(&out, &path, line_of(text, key), field, reason);
}

#[test]
fn endless_duration_is_refused() {
    let text = MODULE.replace("duration = 0.5", "duration = 1e15");
    run_refused(
        "dur15",
        &text,
        "duration",
        "duration",
        "at most 86400 s, got 1000000000000000",
    );
    let text = MODULE.replace(
        "duration = 0.5",
        "duration = 1e308\n[output]\ntrace_rate = 1e300",
    );
    run_refused("dur308", &text, "duration", "duration", "at most 86400 s");
}

#[test]
fn a_run_over_the_step_limit_says_its_estimate_and_the_flag() {
    // Within the range of durations, but 2e8 steps at dt = 0.1 ms.
    let text = MODULE.replace("duration = 0.5", "duration = 20000.0");
    run_refused(
        "steps",
        &text,
        "duration",
        "duration",
        "the run would take 200000000 steps (200000000 electrical steps",
    );
    run_refused("steps-flag", &text, "duration", "duration", "--max-steps");
    // The shipped scenario under a lower limit.
    let out = maglev(&["run", "scenarios/module-mode9.toml", "--max-steps", "1000"]);
    let text = std::fs::read_to_string("scenarios/module-mode9.toml").unwrap();
    refused(
        &out,
        "scenarios/module-mode9.toml",
        line_of(&text, "duration"),
        "duration",
        "15000 steps (15000 electrical steps, 1502 trace samples",
    );
}

#[test]
fn a_track_table_over_the_limits_is_refused_before_it_is_synthesized() {
    // 720 km of random track at 80 points a metre: 5.8e7 points, 1.2e10
    // sinusoid terms; unchecked it allocated the table and computed for hours.
    let text = MODULE.replace("duration = 0.5", "duration = 7200.0")
        + "\n[track]\nprofile = \"random\"\nspeed = 100.0\n";
    run_refused("table", &text, "speed", "track.speed", "--max-steps");
    let dir = Scratch::new("table-mem");
    let path = dir.write("s.toml", &text);
    let out = maglev(&[
        "run",
        &path,
        "--max-steps",
        "1000000000000",
        "--max-memory",
        "1000000",
    ]);
    refused(
        &out,
        &path,
        line_of(&text, "speed"),
        "track.speed",
        "over the limit of 1000000: shorten it, or raise the limit with --max-memory",
    );
}

#[test]
fn absurd_track_amplitude_is_refused() {
    let text = format!(
        "{MODULE}\n[track]\nprofile = \"sine\"\nspeed = 10.0\namplitude = 1e3\nwavelength = 10.0\n"
    );
    run_refused(
        "amp",
        &text,
        "amplitude",
        "track.amplitude",
        "at most 0.1 m, got 1000",
    );
    let text = format!("{MODULE}\n[track]\nprofile = \"step\"\nheight = -5.0\n");
    run_refused("height", &text, "height", "track.height", "got -5");
}

#[test]
fn random_track_parameters_are_checked_before_synthesis() {
    let random = format!("{MODULE}\n[track]\nprofile = \"random\"\nspeed = 10.0\n");
    run_refused(
        "wlmin",
        &format!("{random}wavelength_min = 1e-9\n"),
        "wavelength_min",
        "track.wavelength_min",
        "must be a finite number >= 0.01 m",
    );
    run_refused(
        "comps",
        &format!("{random}components = 1000000000\n"),
        "components",
        "track.components",
        "must be from 1 to 10000, got 1000000000",
    );
    run_refused(
        "psd",
        &format!("{random}a_v = 1.0\n"),
        "a_v",
        "track.a_v",
        "m rms: 3 σ must be at most 0.1 m",
    );
    run_refused(
        "omegas",
        &format!("{random}omega_c = 0.5\nomega_r = 0.5\n"),
        "omega_c",
        "track.omega_c",
        "NaN m rms",
    );
}

#[test]
fn non_finite_track_start_is_refused() {
    let text = format!(
        "{MODULE}\n[track]\nprofile = \"sine\"\namplitude = 0.001\nwavelength = 5.0\nstart = nan\n"
    );
    run_refused("start", &text, "start", "track.start", "got NaN");
    let text = format!("{MODULE}\n[track]\nprofile = \"random\"\nstart = inf\n");
    run_refused("start-inf", &text, "start", "track.start", "got inf");
}

#[test]
fn trace_rate_beyond_one_sample_a_step_is_refused() {
    let text = format!("{MODULE}\n[output]\ntrace_rate = 1e17\n");
    run_refused(
        "trace",
        &text,
        "trace_rate",
        "output.trace_rate",
        "at most 10000 Hz",
    );
}

#[test]
fn steps_outside_their_range_are_refused() {
    let text = MODULE.replace("duration = 0.5", "duration = 0.5\ndt = 1e-12");
    run_refused(
        "dt-low",
        &text,
        "dt",
        "dt",
        "must be a finite number >= 0.0000001 s",
    );
    let text = MODULE.replace("duration = 0.5", "duration = 0.5\ndt = nan");
    run_refused("dt-nan", &text, "dt", "dt", "got NaN");
    let text = MODULE.replace("duration = 0.5", "duration = 0.5\ndt = 1.0");
    run_refused("dt-high", &text, "dt", "dt", "at most 0.005 s");
}

#[test]
fn carrier_frequency_outside_its_range_is_refused() {
    for (name, f) in [("carrier-high", "1e12"), ("carrier-low", "1e-3")] {
        let text = format!("{MODULE}\n[chopper]\nmodel = \"pwm\"\ncarrier_frequency = {f}\n");
        run_refused(
            name,
            &text,
            "carrier_frequency",
            "chopper.carrier_frequency",
            "must be a finite number >= 100 Hz and at most 1000000 Hz",
        );
    }
    // In range, but 500 periods of the carrier in each step.
    let text = MODULE.replace(
        "duration = 0.5",
        "duration = 0.5\ndt = 5e-4\nmechanical_dt = 1e-3",
    )
        + "\n[controller]\nrate = 2000.0\n[chopper]\nmodel = \"pwm\"\ncarrier_frequency = 1e6\n";
    run_refused(
        "carrier-periods",
        &text,
        "carrier_frequency",
        "chopper.carrier_frequency",
        "500 carrier periods per step dt = 0.0005 s, at most 100",
    );
}

/// A module scenario on the CMS-3 file with `from` replaced by `to` is
/// refused in the parameter file, at the line of `to`.
fn params_refused(name: &str, kind: &str, from: &str, to: &str, field: &str, reason: &str) {
    let dir = Scratch::new(name);
    let cms3 = std::fs::read_to_string("assets/params/cms3-module.toml").unwrap();
    let params = cms3.replace(from, to);
    assert_ne!(params, cms3, "{from}");
    let params_path = dir.write("params.toml", &params);
    let text = format!(
        "name = \"p\"\nduration = 0.5\n[vehicle]\nkind = \"{kind}\"\nparams = \"params.toml\"\n"
    );
    let path = dir.write("s.toml", &text);
    let out = maglev(&["run", &path]);
    refused(&out, &params_path, line_of(&params, to), field, reason);
}

#[test]
fn massless_car_is_refused() {
    params_refused(
        "car-mass",
        "module",
        "car_mass = 2000.0",
        "car_mass = 0.0",
        "module.car_mass",
        "must be a positive finite number, got 0",
    );
}

#[test]
fn bogies_outside_their_range_are_refused() {
    for (name, n) in [("bogies-0", "0"), ("bogies-big", "100000")] {
        params_refused(
            name,
            "vehicle",
            "bogies = 5",
            &format!("bogies = {n}"),
            "vehicle.bogies",
            &format!("must be from 1 to 64, got {n}"),
        );
    }
}

#[test]
fn nominal_gap_at_the_force_floor_is_refused() {
    params_refused(
        "gap-floor",
        "module",
        "nominal_gap = 0.008",
        "nominal_gap = 0.0005",
        "module.nominal_gap",
        "must be a finite number > 0.0005 m",
    );
}

#[test]
fn skid_gap_beyond_the_runaway_gap_is_refused() {
    params_refused(
        "skid-runaway",
        "module",
        "skid_gap = 0.016",
        "skid_gap = 0.2",
        "module.skid_gap",
        "at most 0.1 m, got 0.2",
    );
}

#[test]
fn vehicle_fault_must_name_its_bogie_and_side() {
    let text = format!(
        "{VEHICLE}\n[[faults]]\ntime = 0.1\nmagnet = 1\nkind = \"switch_open\"\nside = \"left\"\n"
    );
    run_refused(
        "no-bogie",
        &text,
        "[[faults]]",
        "faults[0].bogie",
        "missing",
    );
    let text = format!(
        "{VEHICLE}\n[[faults]]\ntime = 0.1\nbogie = 2\nmagnet = 1\nkind = \"switch_open\"\n"
    );
    run_refused("no-side", &text, "[[faults]]", "faults[0].side", "missing");
}

/// `out` is a one-line refusal of `flag`, exit 2, no panic.
fn flag_refused(out: &Output, flag: &str) {
    let err = assert_refused(out);
    assert!(
        err.starts_with("error: ") && err.contains(flag),
        "{flag}: {err}"
    );
    assert!(err.contains("NaN"), "{err}");
}

#[test]
fn non_finite_flags_are_refused_before_the_analyses() {
    let sweep = |flag: &str| {
        maglev(&[
            "sweep",
            "scenarios/module-fault-sweep.toml",
            "--modes",
            "0",
            flag,
            "NaN",
        ])
    };
    for flag in [
        "--fault-time",
        "--spread-magnet",
        "--spread-beam-mass",
        "--spread-car-mass",
    ] {
        flag_refused(&sweep(flag), flag);
    }
    flag_refused(
        &maglev(&["run", "scenarios/module-mode9.toml", "--duration", "NaN"]),
        "duration",
    );
    flag_refused(&maglev(&["ellipsoid", "--kc", "NaN"]), "--kc");
    flag_refused(&maglev(&["ellipsoid", "--gap-bound", "NaN"]), "--gap-bound");
    flag_refused(&maglev(&["linearize", "--gaps", "NaN", "8"]), "--gaps");
    // One gap is not an operating point: refused, not silently the nominal.
    let one = maglev(&["linearize", "--gaps", "7"]);
    let err = stderr(&one);
    assert_eq!(one.status.code(), Some(2), "{err}");
    assert!(err.starts_with("error: --gaps: two end gaps"), "{err}");
}

#[test]
fn a_recording_counts_against_the_memory_limit() {
    let dir = Scratch::new("rrd-memory");
    let rrd = dir.path("run.rrd");
    let text = std::fs::read_to_string("scenarios/default.toml").unwrap();
    // The summary alone takes 32 kB; the recording's 1002 samples 577 kB.
    let out = maglev(&[
        "run",
        "scenarios/default.toml",
        "--rrd",
        &rrd.display().to_string(),
        "--max-memory",
        "100000",
    ]);
    refused(
        &out,
        "scenarios/default.toml",
        line_of(&text, "duration"),
        "duration",
        "over the limit of 100000: shorten it, or raise the limit with --max-memory",
    );
    assert!(!rrd.exists(), "nothing is recorded before the check");
}

/// Magnets that cannot carry their load share below the iron's saturation
/// (the fuzzer's hang: pole_area = 0.001 m² gives 2.0 kN a magnet against
/// 7.35 kN of beam and car) are refused with the load and the limit.
#[test]
fn magnets_that_cannot_carry_their_load_are_refused() {
    let dir = Scratch::new("saturated");
    let params = std::fs::read_to_string("assets/params/cms3-module.toml").unwrap();
    let params = params.replacen("pole_area = ", "pole_area = 0.001 #", 1);
    dir.write("p.toml", &params);
    let text = MODULE.replace(
        "kind = \"module\"\n",
        "kind = \"module\"\nparams = \"p.toml\"\n",
    );
    let path = dir.write("s.toml", &text);
    let out = maglev(&["run", &path]);
    refused(
        &out,
        &path,
        line_of(&text, "params"),
        "vehicle.params",
        "saturation limits a magnet to",
    );
}
