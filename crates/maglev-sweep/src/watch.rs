//! The recorder each case runs with: it keeps only what a sweep row needs
//! of the traces.

use maglev_model::{Gap, Time};
use maglev_sim::recorder::{Event, EventKind, Layout, Recorder, RecorderError, Sample};

/// The band (m) around its final value a gap must stay in to count as
/// settled: 0.1 mm, about 1 % of the nominal gap (as `maglev run`'s summary).
pub const SETTLE_BAND: f64 = maglev_sim::summary::SETTLE_BAND;

/// A recorder that keeps only what a sweep row needs: the gaps after the
/// fault at 1 kHz (for the largest deviation and the settling time) and the
/// first contact.
#[derive(Debug, Clone)]
pub struct CaseWatch {
    fault_time: f64,
    nominal: f64,
    /// `(t, gaps)` from the fault on.
    history: Vec<(f64, Vec<f64>)>,
    /// When the first skid or rail contact after the fault began.
    pub first_contact: Option<Time>,
}

impl CaseWatch {
    /// Watches the gaps from `fault_time` on, against `nominal`.
    pub fn new(fault_time: Time, nominal: Gap) -> Self {
        Self {
            fault_time: fault_time.s(),
            nominal: nominal.m(),
            history: Vec::new(),
            first_contact: None,
        }
    }

    /// Largest |gap − nominal| of any magnet after the fault.
    pub fn max_deviation(&self) -> Gap {
        Gap::from_m(
            self.history
                .iter()
                .flat_map(|(_, g)| g.iter().map(|a| (a - self.nominal).abs()))
                .fold(0.0, f64::max),
        )
    }

    /// Time after the fault from which every gap stays within
    /// [`SETTLE_BAND`] of its final value; `None` if that is only the last
    /// sample (still moving at the end).
    pub fn settle_time(&self) -> Option<Time> {
        let (_, last) = self.history.last()?;
        let outside = |g: &Vec<f64>| g.iter().zip(last).any(|(a, f)| (a - f).abs() > SETTLE_BAND);
        let after_fault = match self.history.iter().rposition(|(_, g)| outside(g)) {
            None => 0.0,
            Some(k) if k + 2 < self.history.len() => self.history[k + 1].0 - self.fault_time,
            Some(_) => return None,
        };
        Some(Time::from_s(after_fault))
    }
}

impl Recorder for CaseWatch {
    fn begin(&mut self, _: &Layout) -> Result<(), RecorderError> {
        Ok(())
    }

    fn sample_interval(&self) -> Option<f64> {
        Some(1e-3)
    }

    fn sample(&mut self, s: &Sample<'_>) -> Result<(), RecorderError> {
        if s.time.s() >= self.fault_time {
            self.history
                .push((s.time.s(), s.magnets.iter().map(|m| m.gap.m()).collect()));
        }
        Ok(())
    }

    fn event(&mut self, e: &Event) -> Result<(), RecorderError> {
        let contact = matches!(e.kind, EventKind::SkidContact | EventKind::RailContact);
        if contact && e.time.s() >= self.fault_time && self.first_contact.is_none() {
            self.first_contact = Some(e.time);
        }
        Ok(())
    }

    fn finish(&mut self, _: &str) -> Result<(), RecorderError> {
        Ok(())
    }
}
