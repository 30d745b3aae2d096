//! The track's profile a scenario names, placed relative to the vehicle:
//! a flat, step or sine profile, or the synthesis of a random one.

use super::schema::{ProfileKind, Scenario, TrackSection};
use crate::track::{Profile, Psd, RandomSpec};
use crate::vehicle::Vehicle;

/// The stretch of track `[rear, front]` the vehicle covers at t = 0 (m).
fn vehicle_extent(v: &Vehicle) -> (f64, f64) {
    let front = v
        .carriers
        .iter()
        .map(|c| c.centre[0] + c.half_extents[0])
        .fold(f64::MIN, f64::max);
    let rear = v
        .carriers
        .iter()
        .map(|c| c.centre[0] - c.half_extents[0])
        .fold(f64::MAX, f64::min);
    (rear, front)
}

/// Where a sine or random profile begins: given, or just ahead of the vehicle.
fn profile_start(t: &TrackSection, v: &Vehicle) -> f64 {
    t.start.unwrap_or(vehicle_extent(v).1 + 0.5)
}

/// A flat, step or sine profile (a random one is [`random_spec`]'s).
pub(super) fn analytic_profile(s: &Scenario, v: &Vehicle) -> Profile {
    let t = &s.track;
    let start = profile_start(t, v);
    match t.profile {
        ProfileKind::Flat => Profile::Flat,
        ProfileKind::Random => unreachable!("a random profile is synthesized from random_spec"),
        ProfileKind::Step => Profile::Step {
            at: t.at.unwrap_or(0.0),
            height: t.height.unwrap_or(0.0),
            length: t.length.unwrap_or(Profile::STEP_LENGTH),
        },
        ProfileKind::Sine => Profile::Sine {
            amplitude: t.amplitude.unwrap_or(0.0),
            wavelength: t.wavelength.unwrap_or(1.0),
            start,
        },
    }
}

/// A random profile's synthesis and the stretch `[lo, hi]` it covers (all
/// the vehicle passes over), or `None` for the other profiles.
pub(super) fn random_spec(s: &Scenario, v: &Vehicle) -> Option<(RandomSpec, f64, f64)> {
    let t = &s.track;
    if t.profile != ProfileKind::Random {
        return None;
    }
    let (rear, front) = vehicle_extent(v);
    let start = profile_start(t, v);
    let d = Psd::default();
    let spec = RandomSpec {
        psd: Psd {
            a_v: t.a_v.unwrap_or(d.a_v),
            omega_c: t.omega_c.unwrap_or(d.omega_c),
            omega_r: t.omega_r.unwrap_or(d.omega_r),
        },
        wavelength_min: t.wavelength_min.unwrap_or(RandomSpec::WAVELENGTH_MIN),
        wavelength_max: t.wavelength_max.unwrap_or(RandomSpec::WAVELENGTH_MAX),
        components: t.components.unwrap_or(RandomSpec::COMPONENTS),
        rng_seed: t.rng_seed.unwrap_or(RandomSpec::RNG_SEED),
        start,
        taper: t.taper.unwrap_or(RandomSpec::TAPER),
    };
    Some((spec, rear - 1.0, front + t.speed * s.duration.s() + 1.0))
}
