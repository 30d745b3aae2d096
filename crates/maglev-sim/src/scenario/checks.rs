//! The checks of resolution that need the loaded vehicle and law: every
//! magnet can lift its share, the step resolves the current loop, the
//! track's features span enough rapier steps.

use super::schema::{
    ProfileKind, Scenario, MAX_STEP_POLE, MIN_STEPS_PER_FEATURE, MIN_STEPS_PER_TIME_CONSTANT,
};
use crate::setup::Setup;
use crate::track::{Profile, RandomSpec};
use crate::vehicle::Vehicle;
use maglev_model::config::FieldError;

/// Every magnet can carry its share of its carrier's load at the nominal
/// gap below saturation: otherwise there is no levitation current (and no
/// equilibrium to linearize, which the step check needs).
pub(super) fn check_lift(v: &Vehicle) -> Result<(), FieldError> {
    let gap = v.nominal_gap;
    let magnet = &v.coil.magnet;
    for (c, carrier) in v.carriers.iter().enumerate() {
        let share = v.carrier_load(c) / carrier.magnet_x.len() as f64;
        if !magnet.current_for(share, gap).is_finite() {
            return Err(FieldError::new(
                "params",
                format!(
                    "carrier {c}: each magnet must carry {share:.0} N, but saturation limits \
                     a magnet to {:.0} N: enlarge pole_area or saturation_flux_density, or \
                     lighten the masses",
                    magnet.saturation_force
                ),
            ));
        }
    }
    Ok(())
}

/// The electrical step against the current loop: `dt ≤ (L/R)/10` and
/// `dt · |fastest closed-loop pole| ≤ 0.25`.
pub(super) fn check_step(setup: &Setup) -> Result<(), FieldError> {
    let dt = setup.steps.dt.s();
    let tau = setup.coil_time_constant();
    if dt > tau / MIN_STEPS_PER_TIME_CONSTANT {
        return Err(FieldError::new(
            "dt",
            format!("step {dt} s is too large for the current loop: it must be at most L/R/10 = {:.3e} s", tau / 10.0),
        ));
    }
    if let Some(w) = setup.fastest_pole() {
        if dt * w > MAX_STEP_POLE {
            return Err(FieldError::new(
                "dt",
                format!(
                    "step {dt} s is too large for the current loop: dt·|pole| = {:.3} for its fastest closed-loop pole at {w:.0} rad/s, at most {MAX_STEP_POLE} (dt ≤ {:.2e} s)",
                    dt * w,
                    MAX_STEP_POLE / w
                ),
            ));
        }
    }
    Ok(())
}

/// Track features against the rapier step: the rail under a magnet is
/// interpolated across each step from its ends (see `sim`), so the shortest
/// feature must span [`MIN_STEPS_PER_FEATURE`] steps of travel.
pub(super) fn check_track(s: &Scenario) -> Result<(), FieldError> {
    let t = &s.track;
    let travel = t.speed * s.mechanical_dt().s();
    let (field, feature) = match t.profile {
        ProfileKind::Flat => return Ok(()),
        ProfileKind::Step => ("length", t.length.unwrap_or(Profile::STEP_LENGTH)),
        ProfileKind::Sine => ("wavelength", t.wavelength.unwrap_or(f64::INFINITY)),
        ProfileKind::Random => (
            "wavelength_min",
            t.wavelength_min.unwrap_or(RandomSpec::WAVELENGTH_MIN),
        ),
    };
    if feature < MIN_STEPS_PER_FEATURE * travel {
        return Err(FieldError::new(
            field,
            format!(
                "{feature} m passes in less than {MIN_STEPS_PER_FEATURE} rapier steps at {} m/s ({travel} m a step): shorten mechanical_dt or lengthen the feature",
                t.speed
            ),
        ));
    }
    Ok(())
}
