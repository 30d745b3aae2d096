//! The time loop's contract with its recorders: decimation, `finish`
//! always, readable output after an interruption or a divergence.

mod common;

use maglev_control::double_loop::DoubleLoopGains;
use maglev_model::PointParams;
use maglev_sim::control::LawSpec;
use maglev_sim::csv::CsvRecorder;
use maglev_sim::memory::MemoryRecorder;
use maglev_sim::recorder::{EventKind, Tee};
use maglev_sim::summary::Outcome;
use maglev_sim::{RunControl, SimError, Simulation, Verdict};
use std::sync::atomic::{AtomicBool, Ordering};

/// Rows of a CSV: the header's column count on every line, the last time.
fn check_csv(text: &str, columns: usize) -> f64 {
    let mut last = f64::NAN;
    for (n, line) in text.lines().enumerate() {
        assert_eq!(line.split(',').count(), columns, "line {n}: {line}");
        if n > 0 {
            last = line.split(',').next().unwrap().parse().unwrap();
        }
    }
    assert!(text.ends_with('\n'));
    last
}

#[test]
fn interrupted_run_finishes_its_recorders() {
    let setup = common::scenario("default.toml", Some(1.0));
    let mut sim = Simulation::new(setup).unwrap();
    let mut csv = CsvRecorder::new(Vec::new(), Some(1e-3));
    let mut memory = MemoryRecorder::every(1e-2);
    let stop = AtomicBool::new(false);
    let mut progress = |t: f64| {
        if t >= 0.2 {
            stop.store(true, Ordering::Relaxed);
        }
    };
    let summary = {
        let mut tee = Tee::new();
        tee.push(&mut csv);
        tee.push(&mut memory);
        sim.run(
            &mut tee,
            RunControl {
                stop: Some(&stop),
                progress: Some(&mut progress),
            },
        )
        .unwrap()
    };
    assert_eq!(summary.outcome, Outcome::Interrupted);
    let stopped = summary.time.s();
    // Progress comes every 200th of the run: stopped within 10 ms of 0.2 s.
    assert!((0.2..0.215).contains(&stopped), "{stopped}");
    assert!(memory.summary.is_some(), "finish was called");
    assert_eq!(memory.events.last().unwrap().kind, EventKind::Interrupted);
    let text = String::from_utf8(csv.into_inner().unwrap()).unwrap();
    // 1 + 4 × 4 columns; the last row is the state where it stopped.
    let last = check_csv(&text, 17);
    assert!((last - stopped).abs() < 1e-9, "{last} vs {}", stopped);
    // 1 ms rows from 0 to the stop, and the final one.
    assert_eq!(
        text.lines().count() - 1,
        (stopped * 1e3).round() as usize + 1
    );
}

#[test]
fn diverged_run_reports_where_and_when_and_keeps_its_trace() {
    let mut setup = maglev_sim::Setup::point(&PointParams::nudt());
    // Absurd gains on an unlimited chopper: the current overflows.
    setup.law = LawSpec::DoubleLoop(DoubleLoopGains {
        kp: 1e300,
        kd: 0.0,
        ki: 0.0,
        kc: 0.0,
    });
    setup.vehicle.dc_voltage = maglev_model::Voltage::from_v(f64::MAX);
    setup.gap_reference = maglev_model::Gap::from_m(0.007);
    let mut sim = Simulation::new(setup).unwrap();
    let mut csv = CsvRecorder::new(Vec::new(), None);
    let mut memory = MemoryRecorder::new();
    let err = {
        let mut tee = Tee::new();
        tee.push(&mut csv);
        tee.push(&mut memory);
        sim.run(&mut tee, RunControl::default()).unwrap_err()
    };
    let SimError::Diverged {
        time,
        module,
        magnet,
        ref summary,
        ..
    } = err
    else {
        panic!("{err}")
    };
    assert_eq!((module, magnet), (Some(0), Some(0)));
    let time = time.s();
    assert!(time > 0.0 && time < 0.01, "{time}");
    assert_eq!(summary.outcome, Outcome::Diverged);
    assert_eq!(summary.points[0].verdict, Verdict::Diverged);
    assert!(
        err.to_string().contains("module 0 (b0_left) magnet 1"),
        "{err}"
    );
    assert!(memory.summary.is_some(), "finish was called");
    let last = memory.events.last().unwrap();
    assert_eq!(
        (last.kind, last.module, last.magnet),
        (EventKind::Diverged, Some(0), Some(0))
    );
    let text = String::from_utf8(csv.into_inner().unwrap()).unwrap();
    check_csv(&text, 5);
}

/// A controller that outputs NaN (a NaN gain that bypassed the scenario's
/// checks) is caught at the end of the first mechanical step, named by its
/// quantity and magnet, before rapier sees a non-finite force.
#[test]
fn a_non_finite_command_is_caught_within_one_step() {
    let mut setup = maglev_sim::Setup::point(&PointParams::nudt());
    setup.law = LawSpec::DoubleLoop(DoubleLoopGains {
        kp: f64::NAN,
        kd: 0.0,
        ki: 0.0,
        kc: 0.0,
    });
    let mechanical_dt = setup.steps.mechanical_dt.s();
    let mut sim = Simulation::new(setup).unwrap();
    let err = sim.run(&mut Tee::new(), RunControl::default()).unwrap_err();
    let SimError::Diverged {
        time,
        module,
        magnet,
        ..
    } = err
    else {
        panic!("{err}")
    };
    assert_eq!((module, magnet), (Some(0), Some(0)));
    // The first check is at the end of the first mechanical step.
    let time = time.s();
    assert!(time <= mechanical_dt * (1.0 + 1e-9), "{time}");
    assert!(
        err.to_string()
            .contains("non-finite controller command NaN V"),
        "{err}"
    );
}

#[test]
fn every_recorder_gets_its_own_rate() {
    let setup = common::scenario("module-mode9.toml", Some(0.05));
    let mut sim = Simulation::new(setup).unwrap();
    let mut every = MemoryRecorder::new();
    let mut coarse = MemoryRecorder::every(1e-2);
    {
        let mut tee = Tee::new();
        tee.push(&mut every);
        tee.push(&mut coarse);
        sim.run(&mut tee, RunControl::default()).unwrap();
    }
    // Every 0.1 ms step from 0 to 0.05 s inclusive, and 0, 10, ... 50 ms.
    assert_eq!(every.samples.len(), 501);
    assert_eq!(
        coarse
            .times()
            .iter()
            .map(|t| (t * 1e3).round() as i64)
            .collect::<Vec<_>>(),
        vec![0, 10, 20, 30, 40, 50]
    );
    assert_eq!(every.layout.as_ref().unwrap().magnet_count(), 4);
}
