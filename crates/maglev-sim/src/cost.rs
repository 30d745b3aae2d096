//! What a run will cost, known before it allocates anything: the steps of
//! the time loop, the samples each recorder may get, the random track's
//! table and the memory that grows with the input. The scenario is refused
//! when the estimate exceeds the [`Limits`]; the time loop and the track
//! synthesis use the same counts ([`Steps::electrical_steps`],
//! [`crate::track::Table::samples`]), so no run does more than its estimate.
//! What one step costs is bounded by the scenario's ranges: at most 64
//! bogies of magnets, at most 100 PWM carrier periods a step, at most one
//! trace sample a step.

use crate::setup::{Setup, Steps};
use std::fmt;

/// Sinusoid terms of a track synthesis that cost about one electrical
/// step of a module (a `sin_cos` against a step's coils, choppers, sensors
/// and controller): the synthesis counts against the step limit at this rate.
pub const TERMS_PER_STEP: u64 = 100;

/// Bytes a sample of the run summary's gap history takes (time, gap).
const HISTORY_BYTES: u64 = 16;
/// Bytes a point of the track table takes (height, slope).
const TABLE_BYTES: u64 = 16;

/// The estimate of one run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RunCost {
    /// Electrical steps of the time loop (each advances every magnet).
    pub steps: u64,
    /// Samples a recorder may get: one per trace interval (or per step when
    /// it has none), the last state included.
    pub trace_samples: u64,
    /// Points of the random track's table (0 for the analytic profiles).
    pub track_samples: u64,
    /// Sinusoid evaluations that synthesize it (points × components).
    pub synthesis_terms: u64,
    /// Memory that grows with the input (bytes): the track table and the
    /// summary's gap history, plus what [`RunCost::holding`] adds.
    pub bytes: u64,
}

/// What a run may cost.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Steps: electrical steps plus the synthesis at [`TERMS_PER_STEP`].
    pub max_steps: u64,
    /// Memory (bytes).
    pub max_bytes: u64,
}

impl Limits {
    /// 10⁸ steps: 10⁴ s of simulated time at the default 0.1 ms step, an
    /// hour or more of computing; and 1 GiB.
    pub const DEFAULT: Limits = Limits {
        max_steps: 100_000_000,
        max_bytes: 1 << 30,
    };
}

impl Default for Limits {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Which limit an estimate exceeds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Exceeded {
    /// [`RunCost::work`] is above `max_steps`.
    Steps,
    /// [`RunCost::bytes`] is above `max_bytes`.
    Bytes,
}

/// Saturating `f64 → u64` of a non-negative count.
fn count(x: f64) -> u64 {
    if x.is_nan() {
        u64::MAX
    } else {
        x.ceil() as u64
    }
}

impl RunCost {
    /// The estimate of a run of `setup` whose recorders sample every
    /// `trace_interval` (s; every step when `None`), on a random track of
    /// `track_samples` points synthesized from `components` sinusoids.
    pub fn estimate(
        setup: &Setup,
        trace_interval: Option<f64>,
        track_samples: u64,
        components: u64,
    ) -> Self {
        let steps = setup.steps.electrical_steps();
        let traces = match trace_interval {
            Some(dt) if dt > 0.0 => count(setup.steps.duration.s() / dt).saturating_add(2),
            _ => u64::MAX,
        };
        let points: u64 = setup
            .vehicle
            .carriers
            .iter()
            .map(|c| c.points.len() as u64)
            .sum();
        let history =
            count(setup.steps.duration.s() / crate::summary::HISTORY_STEP).saturating_add(2);
        Self {
            steps,
            trace_samples: traces.min(steps.saturating_add(1)),
            track_samples,
            synthesis_terms: track_samples.saturating_mul(components),
            bytes: track_samples
                .saturating_mul(TABLE_BYTES)
                .saturating_add(history.saturating_mul(points * HISTORY_BYTES)),
        }
    }

    /// The same run with a recorder that keeps `bytes` in memory until the
    /// run ends (a recording's traces: [`RunCost::trace_samples`] at its
    /// own interval times what it keeps of each).
    pub fn holding(mut self, bytes: u64) -> Self {
        self.bytes = self.bytes.saturating_add(bytes);
        self
    }

    /// `n` such runs (a sweep's cases): `at_once` of them in memory together.
    /// The track is synthesized once for all.
    pub fn times(self, n: u64, at_once: u64) -> Self {
        Self {
            steps: self.steps.saturating_mul(n),
            trace_samples: self.trace_samples.saturating_mul(n),
            track_samples: self.track_samples,
            synthesis_terms: self.synthesis_terms,
            bytes: self.bytes.saturating_mul(at_once.clamp(1, n.max(1))),
        }
    }

    /// The steps charged against [`Limits::max_steps`]: the time loop's and
    /// the synthesis's.
    pub fn work(&self) -> u64 {
        self.steps
            .saturating_add(self.synthesis_terms / TERMS_PER_STEP)
    }

    /// The first limit the estimate exceeds.
    pub fn exceeds(&self, limits: &Limits) -> Option<Exceeded> {
        if self.work() > limits.max_steps {
            Some(Exceeded::Steps)
        } else if self.bytes > limits.max_bytes {
            Some(Exceeded::Bytes)
        } else {
            None
        }
    }

    /// Why the estimate is refused, with how to raise the limit.
    pub fn refusal(&self, limits: &Limits, what: Exceeded) -> String {
        match what {
            Exceeded::Steps => format!(
                "the run would take {} steps ({self}), over the limit of {}: shorten it, or raise the limit with --max-steps",
                self.work(),
                limits.max_steps
            ),
            Exceeded::Bytes => format!(
                "the run would hold {} bytes ({self}), over the limit of {}: shorten it, or raise the limit with --max-memory",
                self.bytes, limits.max_bytes
            ),
        }
    }
}

impl fmt::Display for RunCost {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} electrical steps, {} trace samples, {} track points from {} sinusoid terms, {} bytes",
            self.steps, self.trace_samples, self.track_samples, self.synthesis_terms, self.bytes
        )
    }
}

impl Steps {
    /// Mechanical steps the time loop takes for `duration` (the last one
    /// may overrun it by less than a step).
    pub fn mechanical_steps(&self) -> u64 {
        count((self.duration / self.mechanical_dt - 1e-9).max(0.0))
    }

    /// Electrical steps the time loop takes.
    pub fn electrical_steps(&self) -> u64 {
        self.mechanical_steps()
            .saturating_mul(self.substeps() as u64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::CarModel;
    use maglev_model::ModuleParams;

    #[test]
    fn steps_and_samples_of_a_second() {
        let setup = Setup::module(&ModuleParams::cms3(), CarModel::Load);
        let c = RunCost::estimate(&setup, Some(1e-3), 0, 0);
        assert_eq!(c.steps, 10_000);
        assert_eq!(c.trace_samples, 1002);
        assert_eq!(RunCost::estimate(&setup, None, 0, 0).trace_samples, 10_001);
        assert_eq!(c.exceeds(&Limits::DEFAULT), None);
        let tight = Limits {
            max_steps: 9_999,
            ..Limits::DEFAULT
        };
        assert_eq!(c.exceeds(&tight), Some(Exceeded::Steps));
        assert!(c
            .refusal(&tight, Exceeded::Steps)
            .contains("10000 steps (10000 electrical steps"));
        let big = RunCost::estimate(&setup, None, 1 << 27, 200);
        assert_eq!(big.exceeds(&Limits::DEFAULT), Some(Exceeded::Steps));
        assert_eq!(big.bytes, (1 << 31) + 1002 * 16 * 2);
    }
}
