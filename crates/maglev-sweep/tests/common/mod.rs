//! What the tests of maglev-sweep share: the shipped scenarios, the request
//! `maglev sweep` makes when given no option, and results made by hand.

#![allow(dead_code)]

use maglev_control::chopper::FaultKind;
use maglev_control::FaultMode;
use maglev_model::units::{Current, Time, Voltage};
use maglev_sim::scenario::Overrides;
use maglev_sim::{ScenarioFile, Setup};
use maglev_sweep::{Case, CaseResult, Fault, SimOutcome, Spread, SweepRequest};
use std::path::PathBuf;

/// The shipped scenario `scenarios/{name}`, parsed and resolved as `maglev
/// sweep` does it (no duration override, the default limits).
pub fn scenario(name: &str) -> (ScenarioFile, Setup) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let path = dir.join(name);
    let text = std::fs::read_to_string(&path).expect("a shipped scenario");
    let file = ScenarioFile::parse(&text, &path.display().to_string()).expect("it parses");
    let setup = file
        .resolve(&dir, &Overrides::default(), &mut |p| {
            std::fs::read_to_string(p)
        })
        .expect("it resolves");
    (file, setup)
}

/// What `maglev sweep SCENARIO` asks for with no option: the flags'
/// defaults (switch-open modes, faults at 0.1 s, seed 1, spreads 2 %, 5 %
/// and 10 %).
pub fn cli_request() -> SweepRequest {
    SweepRequest {
        module: None,
        modes: None,
        single_magnet: false,
        single_chopper: false,
        pair_kinds: Vec::new(),
        mode_kinds: vec![FaultKind::SwitchOpen],
        dc_voltages: Vec::new(),
        fault_time: Time::from_s(0.1),
        monte_carlo: 0,
        seed: 1,
        spread: Spread {
            magnet: 0.02,
            beam_mass: 0.05,
            car_mass: 0.10,
        },
    }
}

/// A levitated, agreeing result of a mode case of module 0.
pub fn mode_result(index: usize, mode: FaultMode, kind: FaultKind, dc_voltage: f64) -> CaseResult {
    let dc_voltage = Voltage::from_v(dc_voltage);
    CaseResult {
        case: Case {
            index,
            fault: Fault::Mode {
                module: 0,
                mode,
                kind,
            },
            dc_voltage: Some(dc_voltage),
            sample: 0,
        },
        label: format!("case {index}"),
        place: None,
        dc_voltage,
        linear_stable: Some(true),
        vehicle: None,
        max_re: Some(-1.0),
        certified: Some(true),
        certificate_margin: Some(0.1),
        decay_rate: Some(1.0),
        proof: None,
        proof_reason: None,
        outcome: SimOutcome::Levitated,
        max_gap_deviation_mm: 0.5,
        max_current: Current::from_a(30.0),
        max_voltage: Voltage::from_v(100.0),
        settle_time: Some(Time::from_s(0.1)),
        contact_time: None,
        agree: true,
        disagreement: None,
    }
}
