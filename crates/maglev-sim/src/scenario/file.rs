//! A parsed and validated scenario, its text kept to locate errors found
//! later, and the cost check of its runs.

use super::schema::Scenario;
use crate::cost::{Exceeded, Limits, RunCost};
use crate::setup::Setup;
use crate::track::Profile;
use maglev_model::config::{self, ConfigError, FieldError};
use std::path::Path;

/// A parsed scenario with its text and where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioFile {
    pub origin: String,
    pub text: String,
    pub scenario: Scenario,
}

impl ScenarioFile {
    /// Parses and validates a scenario (`origin` names it in errors).
    pub fn parse(text: &str, origin: &str) -> Result<Self, ConfigError> {
        let scenario = config::parse::<Scenario>(text, origin).map_err(|mut e| {
            if e.field.is_empty() {
                // A value serde rejected (a type, a range): the key on its line.
                e.field = e
                    .line
                    .and_then(|n| config::key_on_line(text, n))
                    .map(str::to_owned)
                    .unwrap_or_default();
            }
            e
        })?;
        Ok(Self {
            origin: origin.to_owned(),
            text: text.to_owned(),
            scenario,
        })
    }

    /// The CSV path the scenario asks for.
    pub fn csv_path(&self) -> Option<&Path> {
        self.scenario.output.csv.as_deref()
    }

    /// The trace interval (s) of the scenario's outputs.
    pub fn trace_interval(&self) -> Option<f64> {
        self.scenario.output.trace_rate.map(|r| 1.0 / r)
    }

    /// A cost of this scenario's runs against `limits`, blaming the field
    /// that drives the exceeded part: the duration for the steps, the track
    /// for its table (when it has one).
    pub fn check_cost(&self, cost: &RunCost, limits: &Limits) -> Result<(), ConfigError> {
        let s = &self.scenario;
        let Some(what) = cost.exceeds(limits) else {
            return Ok(());
        };
        let track_driven = match what {
            Exceeded::Steps => cost.synthesis_terms / crate::cost::TERMS_PER_STEP > cost.steps,
            Exceeded::Bytes => cost.track_samples.saturating_mul(16) > cost.bytes / 2,
        };
        let field = if !track_driven {
            "duration"
        } else if s.track.wavelength_min.is_some() {
            "track.wavelength_min"
        } else {
            "track.speed"
        };
        let mut reason = cost.refusal(limits, what);
        if track_driven {
            reason.push_str(
                " (the random track's table grows with speed × duration / wavelength_min)",
            );
        }
        Err(self.locate(FieldError::new(field, reason)))
    }

    /// The cost of the resolved run of this scenario: `setup` from
    /// [`ScenarioFile::resolve`] (its track already synthesized).
    pub fn cost(&self, setup: &Setup) -> RunCost {
        let track_samples = match &setup.track.profile {
            Profile::Random(t) => t.len() as u64,
            _ => 0,
        };
        RunCost::estimate(setup, self.trace_interval(), track_samples, 0)
    }

    /// `e` in this file, at its field's line ([`config::find_line`]).
    pub(super) fn locate(&self, e: FieldError) -> ConfigError {
        config::locate(e, &self.text, &self.origin)
    }
}
