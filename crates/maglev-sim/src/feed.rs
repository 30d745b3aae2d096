//! The recorders of a run with their decimation: each gets a sample at its
//! own interval (every step when it asks for none), every event, and the
//! final state once.

use crate::recorder::{Event, Layout, RecorderError, Sample, Tee};

/// The recorders with their decimation state.
pub(crate) struct Feed<'t, 'r> {
    tee: &'t mut Tee<'r>,
    intervals: Vec<Option<f64>>,
    next: Vec<f64>,
    last: Vec<f64>,
}

impl<'t, 'r> Feed<'t, 'r> {
    pub(crate) fn new(tee: &'t mut Tee<'r>) -> Self {
        let intervals = tee.intervals();
        let n = intervals.len();
        Self {
            tee,
            intervals,
            next: vec![0.0; n],
            last: vec![f64::NEG_INFINITY; n],
        }
    }

    pub(crate) fn begin(&mut self, layout: &Layout) -> Result<(), RecorderError> {
        self.tee.recorders_mut().try_for_each(|r| r.begin(layout))
    }

    /// Whether any recorder wants a sample at `t`.
    pub(crate) fn wants(&self, t: f64) -> bool {
        self.next.iter().any(|&n| t >= n - 1e-9)
    }

    pub(crate) fn sample(&mut self, s: &Sample<'_>) -> Result<(), RecorderError> {
        let t = s.time.s();
        for (k, r) in self.tee.recorders_mut().enumerate() {
            if t >= self.next[k] - 1e-9 {
                r.sample(s)?;
                self.last[k] = t;
                self.next[k] = match self.intervals[k] {
                    Some(dt) if dt > 0.0 => {
                        let mut n = self.next[k] + dt;
                        while n <= t + 1e-9 {
                            n += dt;
                        }
                        n
                    }
                    _ => t,
                };
            }
        }
        Ok(())
    }

    /// The end state, to every recorder that has not seen this instant.
    pub(crate) fn last_sample(&mut self, s: &Sample<'_>) -> Result<(), RecorderError> {
        for (k, r) in self.tee.recorders_mut().enumerate() {
            if self.last[k] < s.time.s() - 1e-12 {
                r.sample(s)?;
                self.last[k] = s.time.s();
            }
        }
        Ok(())
    }

    pub(crate) fn event(&mut self, e: &Event) -> Result<(), RecorderError> {
        self.tee.recorders_mut().try_for_each(|r| r.event(e))
    }

    /// `finish` on every recorder, the first error reported.
    pub(crate) fn finish(&mut self, summary: &str) -> Result<(), RecorderError> {
        let mut first = Ok(());
        for r in self.tee.recorders_mut() {
            if let Err(e) = r.finish(summary) {
                if first.is_ok() {
                    first = Err(e);
                }
            }
        }
        first
    }
}
