//! Scenario files: the shipped ones resolve, malformed ones are rejected
//! with `file:line: field `x`: reason`, and the seed 000 lift-offs.

mod common;

use maglev_model::Time;
use maglev_sim::scenario::Overrides;
use maglev_sim::{ScenarioFile, Verdict};
use std::path::Path;

fn dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

/// Parses and resolves `text` as if it were `scenarios/bad.toml`.
fn resolve(text: &str) -> Result<maglev_sim::Setup, maglev_model::ConfigError> {
    let file = ScenarioFile::parse(text, "bad.toml")?;
    file.resolve(&dir(), &Overrides::default(), &mut |p| {
        std::fs::read_to_string(p)
    })
}

fn rejects(text: &str, prefix: &str) {
    let err = resolve(text).expect_err(prefix);
    assert!(
        err.to_string().starts_with(prefix),
        "want `{prefix}...`, got `{err}`"
    );
}

#[test]
fn every_shipped_scenario_resolves() {
    let mut names: Vec<String> = std::fs::read_dir(dir())
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    names.sort();
    assert!(names.len() >= 9, "{names:?}");
    for name in &names {
        let setup = common::scenario(name, None);
        assert!(setup.steps.duration.s() > 0.0, "{name}");
    }
}

const MODULE: &str = "name = \"m\"\nduration = 0.5\n\n[vehicle]\nkind = \"module\"\n";

#[test]
fn malformed_scenarios_name_file_line_field_and_reason() {
    // An unknown field, from serde with its line.
    rejects(
        &format!("{MODULE}colour = \"red\"\n"),
        "bad.toml:6: field `colour`: unknown field `colour`",
    );
    // Negative values.
    rejects(
        &MODULE.replace("0.5", "-1.0"),
        "bad.toml:2: field `duration`: must be a positive finite number",
    );
    // A magnet the module does not have.
    rejects(
        &format!("{MODULE}\n[[faults]]\ntime = 0.1\nmagnet = 5\nkind = \"magnet_open\"\n"),
        "bad.toml:9: field `faults[0].magnet`: unknown magnet 5: a module has magnets 1..=4",
    );
    // A fault kind under its old name gets the new one.
    rejects(
        &format!("{MODULE}\n[[faults]]\ntime = 0.1\nmagnet = 1\nkind = \"chopper_off\"\n"),
        "bad.toml:10: field `faults[0].kind`: `chopper_off` was renamed: use switch_open",
    );
    rejects(
        &format!("{MODULE}\n[[faults]]\ntime = 0.1\nmode = 5\nkind = \"chopper_stuck_on\"\n"),
        "bad.toml:10: field `faults[0].kind`: `chopper_stuck_on` was renamed: use bridge_short",
    );
    // A fault after the end of the run.
    rejects(
        &format!("{MODULE}\n[[faults]]\ntime = 0.7\nmode = 9\n"),
        "bad.toml:8: field `faults[0].time`: fault at 0.7 s is after the end of the run (0.5 s)",
    );
    // A mode that does not exist.
    rejects(
        &format!("{MODULE}\n[[faults]]\ntime = 0.1\nmode = 16\n"),
        "bad.toml:9: field `mode`: fault mode must be 0..=15",
    );
    // A sensor where there is none.
    rejects(
        &format!("{MODULE}\n[[faults]]\ntime = 0.1\nmagnet = 2\nkind = \"sensor_stuck\"\n"),
        "bad.toml:9: field `faults[0].magnet`: magnet 2 has no gap sensor",
    );
    // A step too large for the current loop (the closed loop's fastest
    // pole is near 620 rad/s: 1 ms is 0.6 rad a step).
    rejects(
        &MODULE.replace(
            "duration = 0.5\n",
            "duration = 0.5\ndt = 1e-3\n[controller]\nrate = 1000.0\n",
        ),
        "bad.toml:3: field `dt`: step 0.001 s is too large for the current loop",
    );
    // A rapier step that is not a multiple of the electrical one.
    rejects(
        &MODULE.replace(
            "duration = 0.5\n",
            "duration = 0.5\nmechanical_dt = 2.5e-4\n",
        ),
        "bad.toml:3: field `mechanical_dt`: must be a whole multiple of dt",
    );
    // A bogie the vehicle does not have.
    rejects(
        &format!("{}\n[[faults]]\ntime = 0.1\nbogie = 5\nside = \"left\"\nmagnet = 1\nkind = \"switch_open\"\n", MODULE.replace("module", "vehicle")),
        "bad.toml:9: field `faults[0].bogie`: unknown bogie 5: the vehicle has bogies 0..=4",
    );
    // A track feature the rapier step cannot resolve: 5 cm waves pass in
    // 2.5 ms at 20 m/s, fewer than 5 steps of 1 ms.
    rejects(
        &format!("{MODULE}\n[track]\nprofile = \"sine\"\nspeed = 20.0\namplitude = 1e-4\nwavelength = 0.05\n"),
        "bad.toml:11: field `track.wavelength`: 0.05 m passes in less than 5 rapier steps",
    );
    // The weighted law on a single point.
    rejects(
        "name = \"p\"\nduration = 0.5\n[vehicle]\nkind = \"point\"\n[controller]\ngains = \"seed001\"\n",
        "bad.toml:6: field `controller.gains`: the weighted state feedback drives a 4-magnet module",
    );
    // A parameter file that is not there, and one that is wrong: the error
    // names the scenario's field, or the parameter file's own line.
    rejects(
        &MODULE.replace(
            "kind = \"module\"\n",
            "kind = \"module\"\nparams = \"missing.toml\"\n",
        ),
        "bad.toml:6: field `vehicle.params`: cannot read",
    );
    let text = MODULE.replace(
        "kind = \"module\"\n",
        "kind = \"module\"\nparams = \"../assets/params/nudt-point.toml\"\n",
    );
    let err = resolve(&text).unwrap_err();
    assert!(
        err.origin.ends_with("nudt-point.toml") && err.line.is_some(),
        "{err}"
    );
}

#[test]
fn overrides_shorten_the_run_and_are_checked() {
    let file = ScenarioFile::parse(
        &format!("{MODULE}\n[[faults]]\ntime = 0.3\nmode = 1\n"),
        "bad.toml",
    )
    .unwrap();
    let read = &mut |p: &Path| std::fs::read_to_string(p);
    // Shorter than the fault: the run ends before it strikes.
    let short = Overrides {
        duration: Some(Time::from_s(0.2)),
        dt: None,
        ..Overrides::default()
    };
    let setup = file.resolve(&dir(), &short, read).unwrap();
    assert_eq!(setup.steps.duration.s(), 0.2);
    // A step that does not divide the 0.1 ms controller period.
    let odd = Overrides {
        duration: None,
        dt: Some(Time::from_s(3e-5)),
        ..Overrides::default()
    };
    let err = file.resolve(&dir(), &odd, read).unwrap_err();
    assert_eq!(err.field, "controller.rate", "{err}");
    let fine = Overrides {
        duration: None,
        dt: Some(Time::from_s(2.5e-5)),
        ..Overrides::default()
    };
    let setup = file.resolve(&dir(), &fine, read).unwrap();
    // The rapier step keeps its multiple of the electrical one.
    assert!((setup.steps.mechanical_dt.s() - 2.5e-4).abs() < 1e-15);
}

/// No run does more than its cost estimate says: the steps the simulation
/// counts, the samples a recorder gets and the track table's points stay
/// within it (and equal it for a completed run), for the analytic and the
/// random track, the averaged and the PWM chopper, and a duration that is
/// no whole number of steps.
#[test]
fn runs_stay_within_their_cost_estimate() {
    let cases = [
        (format!("{MODULE}\n[output]\ntrace_rate = 1000.0\n"), 0.05),
        (
            MODULE.replace("duration = 0.5", "duration = 0.0337\ndt = 5e-5")
                + "\n[chopper]\nmodel = \"pwm\"\n[output]\ntrace_rate = 3000.0\n",
            0.0337,
        ),
        (
            std::fs::read_to_string(dir().join("vehicle-cruise.toml")).unwrap(),
            0.02,
        ),
    ];
    for (text, duration) in cases {
        let file = ScenarioFile::parse(&text, "s.toml").unwrap();
        let overrides = Overrides {
            duration: Some(Time::from_s(duration)),
            ..Overrides::default()
        };
        let setup = file
            .resolve(&dir(), &overrides, &mut |p| std::fs::read_to_string(p))
            .unwrap();
        let cost = file.cost(&setup);
        if let maglev_sim::track::Profile::Random(table) = &setup.track.profile {
            assert_eq!(table.len() as u64, cost.track_samples);
            assert!(cost.track_samples > 0);
        }
        let mut memory = maglev_sim::memory::MemoryRecorder::every(file.trace_interval().unwrap());
        let mut sim = maglev_sim::Simulation::new(setup).unwrap();
        let mut tee = maglev_sim::recorder::Tee::new();
        tee.push(&mut memory);
        let summary = sim
            .run(&mut tee, maglev_sim::RunControl::default())
            .unwrap();
        drop(tee);
        assert_eq!(summary.outcome, maglev_sim::summary::Outcome::Completed);
        assert_eq!(sim.steps_done(), cost.steps, "{cost}");
        let samples = memory.samples.len() as u64;
        assert!(samples <= cost.trace_samples, "{samples} samples, {cost}");
        assert!(
            samples + 3 >= cost.trace_samples,
            "{samples} samples, {cost}"
        );
    }
}

/// Seed 000's lift-off 16 -> 8 mm on the inferred NUDT plant. What the
/// simulation finds: unsaturated, the original gains settle with a small
/// overshoot; at ±280 V both gain sets settle too, the original ones
/// swinging closer to the rail than the optimized ones. (The source paper
/// has the original gains strike the rail at ±280 V; neither this
/// simulation nor maglev-model's reduced ODE does with a two-quadrant
/// chopper: docs/sources.md.)
#[test]
fn seed_000_lift_offs() {
    let run = |name: &str, dc: Option<f64>| {
        let mut setup = common::scenario(name, None);
        if let Some(u) = dc {
            setup.vehicle.dc_voltage = maglev_model::Voltage::from_v(u);
        }
        let (_, result) = common::run(setup, 1e-3);
        let s = result.unwrap();
        assert_eq!(
            s.points[0].skid_contacts, 0,
            "resting at the start is no landing: {s}"
        );
        s.points[0].clone()
    };
    let unsaturated = run("point-liftoff-original.toml", Some(1e5));
    assert_eq!(unsaturated.verdict, Verdict::Levitated);
    assert!(unsaturated.settled, "{unsaturated:?}");
    // Overshoot below 8 mm: under 1 mm unsaturated (observed 0.66 mm).
    assert!(unsaturated.min_gap.mm() > 7.0, "{unsaturated:?}");
    let original = run("point-liftoff-original.toml", None);
    let optimized = run("point-liftoff-optimized.toml", None);
    for p in [&original, &optimized] {
        assert_eq!(p.verdict, Verdict::Levitated, "{p:?}");
        assert!(p.settled && (p.final_gap.mm() - 8.0).abs() < 0.1, "{p:?}");
        assert!(p.max_voltage.v() <= 280.0 + 1e-9, "{p:?}");
    }
    // Saturated, the original gains overshoot to within 3 mm of the rail
    // (observed 2.9 mm), the optimized ones less (3.4 mm).
    assert!(
        original.min_gap < optimized.min_gap,
        "{original:?} {optimized:?}"
    );
    assert!(original.min_gap.mm() > 1.0, "{original:?}");
}
