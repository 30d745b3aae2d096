//! Parameter sets: serde types for the TOML files under `assets/params/`,
//! validated after parsing.
//!
//! Three plants come from the seeds: the CMS-3 module ([`ModuleParams`],
//! seed 001), the NUDT single point ([`PointParams`], seed 000, mostly
//! inferred) and the laboratory ball rig ([`BallRigParams`], seed 002).

use crate::config::{
    self, all_positive, non_negative, positive, shipped, ConfigError, FieldError, ParamFile, Range,
    Validate,
};
use crate::contact::{NOMINAL_GAP, SKID_GAP};
use crate::magnet::{saturation_force, Magnet, ELECTRICAL_STEEL_SATURATION, G, MU0};
use crate::units::{Current, Gap, Time, Voltage};
use serde::{Deserialize, Serialize};

/// The coil of a magnet: either turns and pole area, or the lumped force
/// constant `C` when the source gives only that (with the pole area, if
/// known, for the iron's saturation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MagnetSpec {
    /// Turns per magnet `N`.
    pub turns: Option<f64>,
    /// Pole face area `A` (m²).
    pub pole_area: Option<f64>,
    /// Force constant `C = μ0 N² A / 4` (N·m²/A²), instead of turns.
    pub force_constant: Option<f64>,
    /// Coil resistance `R` (Ω).
    pub resistance: f64,
    /// Flux density at which the magnet iron saturates `B_s` (T), default
    /// [`ELECTRICAL_STEEL_SATURATION`]; it bounds the force by
    /// `A B_s² / μ0`. Needs `pole_area`: without it the iron is ideal.
    #[serde(default)]
    pub saturation_flux_density: Option<f64>,
}

impl MagnetSpec {
    /// The magnet this spec describes (call after [`Validate::validate`]).
    pub fn magnet(&self) -> Magnet {
        let c = match (self.force_constant, self.turns, self.pole_area) {
            (Some(c), _, _) => c,
            (None, Some(n), Some(a)) => MU0 * n * n * a / 4.0,
            _ => unreachable!("MagnetSpec used before validation"),
        };
        let b_s = self
            .saturation_flux_density
            .unwrap_or(ELECTRICAL_STEEL_SATURATION);
        Magnet {
            force_constant: c,
            resistance: self.resistance,
            saturation_force: self
                .pole_area
                .map_or(f64::INFINITY, |a| saturation_force(a, b_s)),
        }
    }
}

impl Validate for MagnetSpec {
    fn validate(&self) -> Result<(), FieldError> {
        positive("resistance", self.resistance)?;
        if let Some(b) = self.saturation_flux_density {
            positive("saturation_flux_density", b)?;
            if self.pole_area.is_none() {
                return Err(FieldError::new(
                    "saturation_flux_density",
                    "needs pole_area (the saturation force is A B_s^2 / mu0)",
                ));
            }
        }
        match (self.force_constant, self.turns, self.pole_area) {
            (Some(c), None, a) => {
                positive("force_constant", c)?;
                a.map_or(Ok(()), |a| positive("pole_area", a))
            }
            (None, Some(n), Some(a)) => {
                positive("turns", n)?;
                positive("pole_area", a)
            }
            (Some(_), Some(_), _) => Err(FieldError::new(
                "force_constant",
                "give either force_constant or turns, not both",
            )),
            (None, None, _) => Err(FieldError::new("turns", "missing (or give force_constant)")),
            (None, Some(_), None) => Err(FieldError::new("pole_area", "missing")),
        }
    }
}

/// The over-current protection and the optional current limit of a
/// chopper channel.
///
/// The protection trips once the coil current has stayed above
/// `trip_current` for `trip_delay` (the current sensor's filter and the
/// comparator's debounce); the tripped channel is latched off and
/// de-excites as in a gate-drive loss (its series contactor opens and the
/// coil returns its energy to the link through the diodes at `−U_dc`).
/// The current limit, when set, caps the command at the voltage that
/// brings the current to the limit within one control period (a dead-beat
/// limiter in the chopper's own current loop).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Protection {
    /// Over-current trip threshold.
    pub trip_current: Current,
    /// How long the current must stay above the threshold to trip.
    pub trip_delay: Time,
    /// Commanded current limit, if the chopper has one.
    #[serde(default)]
    pub current_limit: Option<Current>,
}

impl Protection {
    /// No protection at all (an ideal source: the seeds' models).
    pub const NONE: Protection = Protection {
        trip_current: Current::from_a(f64::INFINITY),
        trip_delay: Time::ZERO,
        current_limit: None,
    };

    /// The highest voltage the current limit lets through at current `i`,
    /// for a coil of incremental inductance `l` (H) and resistance `r` (Ω),
    /// held for `period` (s); unbounded without a limit.
    pub fn voltage_cap(&self, i: f64, r: f64, l: f64, period: f64) -> f64 {
        match self.current_limit {
            Some(limit) => r * limit.a() + l * (limit.a() - i) / period,
            None => f64::INFINITY,
        }
    }
}

/// The voltage source of each magnet: a two-quadrant chopper with its
/// over-current protection.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChopperParams {
    /// DC-link voltage `U_dc` (volts in the file); the averaged output is
    /// clamped to ±U_dc.
    pub dc_voltage: Voltage,
    /// Chopper gain `α` of seed 001's law `U = L(R − αK'X)`.
    #[serde(default = "one")]
    pub gain: f64,
    /// Over-current trip threshold (amperes in the file); none: no
    /// protection.
    #[serde(default)]
    pub trip_current: Option<Current>,
    /// How long the current must stay above `trip_current` to trip
    /// (seconds in the file).
    #[serde(default)]
    pub trip_delay: Option<Time>,
    /// Commanded current limit (amperes in the file), if the chopper has one.
    #[serde(default)]
    pub current_limit: Option<Current>,
}

fn one() -> f64 {
    1.0
}

impl Validate for ChopperParams {
    fn validate(&self) -> Result<(), FieldError> {
        positive("dc_voltage", self.dc_voltage.v())?;
        positive("gain", self.gain)?;
        validate_protection(self.trip_current, self.trip_delay, self.current_limit)
    }
}

/// The protection fields of a chopper, as `[chopper]` of a module and the
/// point's top level give them.
fn validate_protection(
    trip_current: Option<Current>,
    trip_delay: Option<Time>,
    current_limit: Option<Current>,
) -> Result<(), FieldError> {
    if let Some(i) = trip_current {
        positive("trip_current", i.a())?;
    }
    if let Some(t) = trip_delay {
        non_negative("trip_delay", t.s())?;
        if trip_current.is_none() {
            return Err(FieldError::new("trip_delay", "needs trip_current"));
        }
    }
    if let Some(i) = current_limit {
        positive("current_limit", i.a())?;
        if trip_current.is_some_and(|t| i >= t) {
            return Err(FieldError::new(
                "current_limit",
                "must be below trip_current (the limit keeps the current from tripping)",
            ));
        }
    }
    Ok(())
}

/// The protection these fields describe (call after validation).
fn protection(
    trip_current: Option<Current>,
    trip_delay: Option<Time>,
    current_limit: Option<Current>,
) -> Protection {
    Protection {
        trip_current: trip_current.unwrap_or(Protection::NONE.trip_current),
        trip_delay: trip_delay.unwrap_or(Time::ZERO),
        current_limit,
    }
}

impl ChopperParams {
    pub fn protection(&self) -> Protection {
        protection(self.trip_current, self.trip_delay, self.current_limit)
    }
}

/// Air springs between a module's ends and the car body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SecondaryParams {
    /// Stiffness of each air spring (N/m).
    pub stiffness: f64,
    /// Damping of each air spring (N·s/m).
    pub damping: f64,
}

impl Validate for SecondaryParams {
    fn validate(&self) -> Result<(), FieldError> {
        positive("stiffness", self.stiffness)?;
        non_negative("damping", self.damping)
    }
}

/// Geometry and masses of the 4-magnet module (seed 001, CMS-3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModuleBody {
    /// Module (bogie beam) mass `M_B` (kg), positive.
    pub beam_mass: f64,
    /// Car-body share carried by the module `M_C` (kg), positive: rapier
    /// takes a massless body for a fixed one.
    pub car_mass: f64,
    /// Distance between neighbouring magnets (m); the beam is 4 spacings long.
    pub magnet_spacing: f64,
    /// Nominal gap `a0` (metres in the file), in [`NOMINAL_GAP`]: above the
    /// force floor.
    pub nominal_gap: Gap,
    /// Nominal current `i0` of seed 001 (26 A; amperes in the file).
    pub nominal_current: Current,
    /// Gap when the module rests on its landing skids (metres in the file), above the
    /// nominal gap and below the runaway gap ([`SKID_GAP`]).
    pub skid_gap: Gap,
}

impl Validate for ModuleBody {
    fn validate(&self) -> Result<(), FieldError> {
        all_positive(&[
            ("beam_mass", self.beam_mass),
            ("car_mass", self.car_mass),
            ("magnet_spacing", self.magnet_spacing),
        ])?;
        NOMINAL_GAP.check("nominal_gap", self.nominal_gap.m())?;
        positive("nominal_current", self.nominal_current.a())?;
        SKID_GAP.check("skid_gap", self.skid_gap.m())?;
        if self.skid_gap <= self.nominal_gap {
            return Err(FieldError::new(
                "skid_gap",
                format!(
                    "must exceed nominal_gap ({} m), got {} m",
                    self.nominal_gap.m(),
                    self.skid_gap.m()
                ),
            ));
        }
        Ok(())
    }
}

/// The valid number of bogies: a train of 64 bogies is 128 modules, 512
/// magnets, about 80 m of car; more is no longer one vehicle.
pub const BOGIES: Range = Range::closed(1.0, 64.0, "");

/// The 20-point vehicle: 5 bogies of a left and a right module under one
/// car body. Not given by the seeds: every default is an assumption.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleParams {
    /// Number of bogies (each a left and a right module), in [`BOGIES`].
    pub bogies: usize,
    /// Longitudinal distance between neighbouring bogie centres (m).
    pub bogie_pitch: f64,
    /// Lateral distance between the left and right modules (m).
    pub track_gauge: f64,
    /// Car-body pitch inertia (kg·m²).
    pub car_pitch_inertia: f64,
    /// Car-body roll inertia (kg·m²).
    pub car_roll_inertia: f64,
}

impl Validate for VehicleParams {
    fn validate(&self) -> Result<(), FieldError> {
        BOGIES.count("bogies", self.bogies)?;
        all_positive(&[
            ("bogie_pitch", self.bogie_pitch),
            ("track_gauge", self.track_gauge),
            ("car_pitch_inertia", self.car_pitch_inertia),
            ("car_roll_inertia", self.car_roll_inertia),
        ])
    }
}

/// The parameter file of a 4-magnet module (`assets/params/cms3-module.toml`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModuleParams {
    pub name: String,
    pub magnet: MagnetSpec,
    pub module: ModuleBody,
    pub chopper: ChopperParams,
    pub secondary: SecondaryParams,
    pub vehicle: Option<VehicleParams>,
}

impl Validate for ModuleParams {
    fn validate(&self) -> Result<(), FieldError> {
        self.magnet.validate().map_err(|e| e.within("magnet"))?;
        self.module.validate().map_err(|e| e.within("module"))?;
        self.chopper.validate().map_err(|e| e.within("chopper"))?;
        self.secondary
            .validate()
            .map_err(|e| e.within("secondary"))?;
        if let Some(v) = &self.vehicle {
            v.validate().map_err(|e| e.within("vehicle"))?;
        }
        Ok(())
    }
}

macro_rules! param_file {
    ($($t:ty => $shipped:ident),* $(,)?) => {$(
        impl ParamFile for $t {
            fn parse(text: &str, origin: &str) -> Result<Self, ConfigError> {
                Self::from_toml(text, origin)
            }
            fn shipped() -> Self {
                Self::$shipped()
            }
        }
    )*};
}

param_file!(ModuleParams => cms3, PointParams => nudt, BallRigParams => seed002);

impl ModuleParams {
    /// Parses and validates a module parameter file.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, ConfigError> {
        config::parse(text, origin)
    }

    /// The CMS-3 module of seed 001, as shipped in `assets/params/cms3-module.toml`.
    pub fn cms3() -> Self {
        shipped(CMS3_TOML, "assets/params/cms3-module.toml")
    }

    pub fn magnet(&self) -> Magnet {
        self.magnet.magnet()
    }

    /// The load the four magnets carry together: `(M_B + M_C) g` (N).
    pub fn load(&self) -> f64 {
        (self.module.beam_mass + self.module.car_mass) * G
    }

    pub fn nominal_gap(&self) -> Gap {
        self.module.nominal_gap
    }

    pub fn skid_gap(&self) -> Gap {
        self.module.skid_gap
    }

    /// Longitudinal magnet positions relative to the beam centre (m):
    /// `−3d/2, −d/2, d/2, 3d/2`.
    pub fn magnet_x(&self) -> [f64; 4] {
        let d = self.module.magnet_spacing;
        [-1.5 * d, -0.5 * d, 0.5 * d, 1.5 * d]
    }

    /// Beam length `4d` (m).
    pub fn beam_length(&self) -> f64 {
        4.0 * self.module.magnet_spacing
    }

    /// The vehicle section, or the documented defaults when the file has none.
    pub fn vehicle(&self) -> VehicleParams {
        self.vehicle.unwrap_or_else(|| {
            let bogies = 5;
            let car_mass = self.module.car_mass * 2.0 * bogies as f64;
            let pitch = self.beam_length() * 1.05;
            let length = pitch * bogies as f64;
            VehicleParams {
                bogies,
                bogie_pitch: pitch,
                track_gauge: 1.7,
                car_pitch_inertia: car_mass * length * length / 12.0,
                car_roll_inertia: car_mass * (3.0f64.powi(2) + 3.0f64.powi(2)) / 12.0,
            }
        })
    }
}

/// The shipped CMS-3 parameter file, embedded so the library has a default.
pub const CMS3_TOML: &str = include_str!("../../../assets/params/cms3-module.toml");
/// The shipped NUDT single-point parameter file (seed 000, inferred plant).
pub const NUDT_POINT_TOML: &str = include_str!("../../../assets/params/nudt-point.toml");
/// The shipped ball-rig parameter file (seed 002).
pub const BALL_RIG_TOML: &str = include_str!("../../../assets/params/ball-rig.toml");

/// One suspension point: a magnet carrying a lumped mass (seed 000).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointParams {
    pub name: String,
    /// Suspended mass `m` (kg), positive.
    pub mass: f64,
    pub magnet: MagnetSpec,
    /// Equilibrium gap `z_e` (metres in the file), in [`NOMINAL_GAP`]: above
    /// the force floor.
    pub nominal_gap: Gap,
    /// Equilibrium current `i_e` (amperes in the file); `None` means the
    /// force balance `m g = C i²/z²`.
    pub nominal_current: Option<Current>,
    /// Gap on the landing skids (metres in the file): the gap can never exceed it. Above the
    /// nominal gap and below the runaway gap ([`SKID_GAP`]).
    pub skid_gap: Gap,
    /// Output saturation of the chopper (volts in the file).
    pub dc_voltage: Voltage,
    /// Over-current trip threshold (amperes in the file); none: no
    /// protection.
    #[serde(default)]
    pub trip_current: Option<Current>,
    /// How long the current must stay above `trip_current` to trip
    /// (seconds in the file).
    #[serde(default)]
    pub trip_delay: Option<Time>,
    /// Commanded current limit (amperes in the file), if the chopper has one.
    #[serde(default)]
    pub current_limit: Option<Current>,
}

impl Validate for PointParams {
    fn validate(&self) -> Result<(), FieldError> {
        positive("mass", self.mass)?;
        self.magnet.validate().map_err(|e| e.within("magnet"))?;
        NOMINAL_GAP.check("nominal_gap", self.nominal_gap.m())?;
        if let Some(i) = self.nominal_current {
            positive("nominal_current", i.a())?;
        }
        SKID_GAP.check("skid_gap", self.skid_gap.m())?;
        positive("dc_voltage", self.dc_voltage.v())?;
        validate_protection(self.trip_current, self.trip_delay, self.current_limit)?;
        if self.skid_gap <= self.nominal_gap {
            return Err(FieldError::new("skid_gap", "must exceed nominal_gap"));
        }
        Ok(())
    }
}

impl PointParams {
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, ConfigError> {
        config::parse(text, origin)
    }

    pub fn protection(&self) -> Protection {
        protection(self.trip_current, self.trip_delay, self.current_limit)
    }

    /// The inferred NUDT plant (docs/physics.md, "The suspension point").
    pub fn nudt() -> Self {
        shipped(NUDT_POINT_TOML, "assets/params/nudt-point.toml")
    }

    pub fn magnet(&self) -> Magnet {
        self.magnet.magnet()
    }

    /// The equilibrium current: the file's value, or the force balance.
    pub fn equilibrium_current(&self) -> f64 {
        self.nominal_current.map_or_else(
            || self.magnet().current_for(self.mass * G, self.nominal_gap),
            Current::a,
        )
    }
}

/// The laboratory ball rig of seed 002, given as linearization constants.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallRigParams {
    pub name: String,
    /// Force/current constant `k_i` (N/A).
    pub k_i: f64,
    /// Force/displacement constant `k_x` (N/m; negative: an unstable spring).
    pub k_x: f64,
    /// Coil resistance `R` (Ω).
    pub resistance: f64,
    /// Coil inductance at the operating point `L0` (H).
    pub inductance: f64,
    /// Operating current `i0`.
    pub current: Current,
    /// Operating gap `x0`.
    pub gap: Gap,
    /// The mass the seed prints (kg); see [`BallRigParams::equilibrium_mass`].
    pub printed_mass: f64,
}

impl Validate for BallRigParams {
    fn validate(&self) -> Result<(), FieldError> {
        positive("k_i", self.k_i)?;
        config::finite("k_x", self.k_x)?;
        if self.k_x == 0.0 {
            return Err(FieldError::new("k_x", "must be non-zero"));
        }
        all_positive(&[
            ("resistance", self.resistance),
            ("inductance", self.inductance),
            ("current", self.current.a()),
            ("gap", self.gap.m()),
            ("printed_mass", self.printed_mass),
        ])
    }
}

impl BallRigParams {
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, ConfigError> {
        config::parse(text, origin)
    }

    pub fn seed002() -> Self {
        shipped(BALL_RIG_TOML, "assets/params/ball-rig.toml")
    }

    /// The mass that the equilibrium `m g = k_i i0 / 2` implies (kg).
    ///
    /// With `F = C i²/x²`, `k_i = 2 C i0 / x0²`, so `F(i0) = k_i i0 / 2`.
    /// The printed 0.629 kg does not reproduce the seed's gains; this does.
    pub fn equilibrium_mass(&self) -> f64 {
        self.k_i * self.current.a() / (2.0 * G)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_files_parse() {
        let m = ModuleParams::cms3();
        // The seed's equilibrium: four magnets at 26 A and 8 mm carry
        // (M_B + M_C) g to within 0.6 % (the seed rounds i0 to 26 A).
        let f = 4.0 * m.magnet().force(26.0, m.nominal_gap());
        assert!((f / m.load() - 1.0).abs() < 6e-3, "{f} vs {}", m.load());
        let p = PointParams::nudt();
        assert_eq!(p.equilibrium_current(), 12.0);
        let b = BallRigParams::seed002();
        assert!((b.equilibrium_mass() - 0.2173).abs() < 1e-4);
    }

    #[test]
    fn negative_mass_is_rejected_with_its_field_and_line() {
        let text = CMS3_TOML.replace("beam_mass = 1000.0", "beam_mass = -5.0");
        let err = ModuleParams::from_toml(&text, "bad.toml").unwrap_err();
        assert_eq!(err.field, "module.beam_mass");
        let line = text
            .lines()
            .position(|l| l.starts_with("beam_mass"))
            .unwrap()
            + 1;
        assert_eq!(err.line, Some(line));
        assert!(err
            .to_string()
            .starts_with(&format!("bad.toml:{line}: field `module.beam_mass`")));
    }

    /// The CMS-3 file with `from` replaced by `to` is refused at the line
    /// of `to`, naming `field` and the reason.
    fn refused(from: &str, to: &str, field: &str, reason: &str) {
        let text = CMS3_TOML.replace(from, to);
        assert_ne!(text, CMS3_TOML, "{from}");
        let err = ModuleParams::from_toml(&text, "bad.toml").unwrap_err();
        let line = text.lines().position(|l| l.starts_with(to)).unwrap() + 1;
        assert_eq!((err.field.as_str(), err.line), (field, Some(line)), "{err}");
        assert!(err.reason.contains(reason), "{err}");
    }

    #[test]
    fn physical_ranges_of_the_module_file() {
        refused(
            "car_mass = 2000.0",
            "car_mass = 0.0",
            "module.car_mass",
            "must be a positive finite number",
        );
        refused(
            "nominal_gap = 0.008",
            "nominal_gap = 0.0004",
            "module.nominal_gap",
            "must be a finite number > 0.0005 m and at most 0.1 m",
        );
        refused(
            "skid_gap = 0.016",
            "skid_gap = 0.5",
            "module.skid_gap",
            "at most 0.1 m, got 0.5",
        );
        refused(
            "skid_gap = 0.016",
            "skid_gap = nan",
            "module.skid_gap",
            "got NaN",
        );
        refused(
            "bogies = 5",
            "bogies = 0",
            "vehicle.bogies",
            "must be from 1 to 64",
        );
        refused(
            "bogies = 5",
            "bogies = 100000",
            "vehicle.bogies",
            "must be from 1 to 64, got 100000",
        );
    }

    #[test]
    fn magnet_needs_one_description() {
        let text = NUDT_POINT_TOML.replace("resistance = 0.5", "resistance = 0.5\nturns = 300");
        let err = PointParams::from_toml(&text, "p.toml").unwrap_err();
        assert_eq!(err.field, "magnet.force_constant");
    }
}
