//! Names that other tools rely on: the subtree `maglev certify` logs a
//! mode under is the one `maglev sweep` logs the mode's case under, so the
//! two recordings line up in one viewer.

use maglev_control::chopper::FaultKind;
use maglev_control::FaultMode;
use maglev_model::units::Time;
use maglev_sweep::{cases, mode_slug, slug, SweepSpec};

/// Every mode of a lone module: the sweep's case slug (seed kind, nominal
/// plant, the scenario's voltage) is `mode_slug`, `mode00` to `mode15`.
#[test]
fn a_lone_module_case_is_logged_under_its_mode_slug() {
    let spec = SweepSpec::modes_of(0, FaultKind::SwitchOpen, Time::from_s(0.1));
    let names = |_: usize| String::new();
    for (case, mode) in cases(&spec, 1, 4).iter().zip(FaultMode::all()) {
        assert_eq!(slug(case, 1, &names), mode_slug(mode));
    }
    assert_eq!(mode_slug(FaultMode::all().nth(9).unwrap()), "mode09");
}
