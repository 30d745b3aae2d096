//! The defaults a scenario gives a sweep and the checks of what is asked:
//! what `maglev sweep` runs when told nothing, decided in the library so
//! that every caller sweeps the same cases.

mod common;

use common::{cli_request, scenario};
use maglev_control::chopper::FaultKind;
use maglev_control::FaultMode;
use maglev_sweep::{cases_on, Fault, SpecError};

/// A vehicle told nothing sweeps every single magnet and chopper fault of
/// every channel and no mode: 40 coil breaks and 5 × 40 chopper faults on
/// the 20-point vehicle.
#[test]
fn a_vehicle_sweeps_every_single_fault_by_default() {
    let (_, base) = scenario("vehicle-fault-sweep.toml");
    let spec = cli_request().spec(&base).unwrap();
    assert_eq!(spec.modes_of, None);
    assert!(spec.single_magnet && spec.single_chopper);
    assert_eq!(cases_on(&spec, &base).unwrap().len(), 40 + 5 * 40);
}

/// Naming any fault turns the vehicle's defaults off: `--module 3` sweeps
/// the 16 modes of module 3 only, `--pairs` only the pairs.
#[test]
fn naming_a_fault_replaces_the_vehicle_defaults() {
    let (_, base) = scenario("vehicle-fault-sweep.toml");
    let mut modes = cli_request();
    modes.module = Some(3);
    let spec = modes.spec(&base).unwrap();
    assert_eq!(spec.modes_of, Some(3));
    assert!(!spec.single_magnet && !spec.single_chopper);
    let all = cases_on(&spec, &base).unwrap();
    assert_eq!(all.len(), 16);
    assert!(all
        .iter()
        .all(|c| matches!(c.fault, Fault::Mode { module: 3, .. })));
    let mut pairs = cli_request();
    pairs.pair_kinds = vec![FaultKind::MagnetOpen];
    let spec = pairs.spec(&base).unwrap();
    assert!(!spec.single_magnet && !spec.single_chopper && spec.modes_of.is_none());
    assert_eq!(cases_on(&spec, &base).unwrap().len(), 40 * 39 / 2);
}

/// A lone module told nothing sweeps the 16 modes of module 0 under the
/// seed's switch-open kind, and no single faults.
#[test]
fn a_lone_module_sweeps_its_sixteen_modes_by_default() {
    let (_, base) = scenario("module-fault-sweep.toml");
    let spec = cli_request().spec(&base).unwrap();
    assert_eq!(spec.modes_of, Some(0));
    assert_eq!(spec.modes, FaultMode::all().collect::<Vec<_>>());
    assert!(!spec.single_magnet && !spec.single_chopper);
    assert_eq!(cases_on(&spec, &base).unwrap().len(), 16);
}

/// What cannot be run is refused with the message the CLI prints (tests
/// of the CLI match on these): a module the scenario does not have, a
/// spread that would make masses negative, a fault after the run, and a
/// sweep of no case.
#[test]
fn impossible_sweeps_are_refused_by_name() {
    let (_, base) = scenario("module-fault-sweep.toml");
    let mut r = cli_request();
    r.module = Some(4);
    let err = r.spec(&base).unwrap_err();
    assert_eq!(
        err,
        SpecError::NoSuchModule {
            module: 4,
            modules: 1
        }
    );
    assert_eq!(
        err.to_string(),
        "--module 4: the scenario has 1 module(s), 0..0"
    );

    let mut r = cli_request();
    r.spread.car_mass = 0.6;
    assert_eq!(
        r.spec(&base).unwrap_err().to_string(),
        "--spread-car-mass: must be a finite number >= 0 and at most 0.5, got 0.6"
    );

    let mut r = cli_request();
    r.fault_time = maglev_model::units::Time::from_s(5.0);
    let err = r.spec(&base).unwrap_err().to_string();
    assert!(
        err.starts_with("--fault-time 5 s is not before the end of the run"),
        "{err}"
    );

    let mut r = cli_request();
    r.modes = Some(Vec::new());
    let spec = r.spec(&base).unwrap();
    assert_eq!(cases_on(&spec, &base).unwrap_err(), SpecError::NoCases);
}
