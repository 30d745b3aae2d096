//! The run: the loop over mechanical steps, the stop flag and progress,
//! the final sample, and the recorders' `finish` whatever happens.

use super::error::Stop;
use super::{SimError, Simulation};
use crate::feed::Feed;
use crate::recorder::{Event, EventKind, EventLevel, Sample, Tee};
use crate::summary::{Outcome, Summary};
use maglev_model::units::{Current, Force, Gap, Time};
use std::sync::atomic::{AtomicBool, Ordering};

/// How the caller steers a run: a stop flag (set from Ctrl-C) and a
/// progress callback (simulated time, s).
#[derive(Default)]
pub struct RunControl<'a> {
    pub stop: Option<&'a AtomicBool>,
    pub progress: Option<&'a mut dyn FnMut(f64)>,
}

impl Simulation {
    /// Runs to the end (or the stop flag), feeding `recorders`. Every
    /// recorder's `finish` is called, also on error.
    pub fn run(
        &mut self,
        recorders: &mut Tee<'_>,
        mut control: RunControl<'_>,
    ) -> Result<Summary, SimError> {
        let mut feed = Feed::new(recorders);
        let result = self.run_inner(&mut feed, &mut control);
        let (outcome, error) = match result {
            Ok(outcome) => (outcome, None),
            Err(stop @ Stop::Diverged { .. }) => (Outcome::Diverged, Some(stop)),
            // A recorder that cannot keep up stops the run like Ctrl-C.
            Err(stop @ Stop::Recorder(_)) => (Outcome::Interrupted, Some(stop)),
        };
        if let Some(Stop::Diverged {
            module,
            magnet,
            reason,
        }) = &error
        {
            // The recorders hear why before they finish; a recorder failing
            // here has nothing left to lose.
            let _ = feed.event(&Event {
                time: Time::from_s(self.time()),
                kind: EventKind::Diverged,
                level: EventLevel::Error,
                module: *module,
                magnet: *magnet,
                message: format!("diverged: {reason}"),
            });
        }
        let summary = self.summary.finish(self.time(), outcome);
        let finished = feed.finish(&summary.to_string());
        match (error, finished) {
            (
                Some(Stop::Diverged {
                    module,
                    magnet,
                    reason,
                }),
                _,
            ) => Err(SimError::Diverged {
                time: Time::from_s(self.time()),
                module,
                magnet,
                place: self.place(module, magnet),
                reason,
                summary: Box::new(summary),
            }),
            (Some(Stop::Recorder(source)), _) | (None, Err(source)) => Err(SimError::Recorder {
                time: Time::from_s(self.time()),
                source,
                summary: Box::new(summary),
            }),
            (None, Ok(())) => Ok(summary),
        }
    }

    fn run_inner(
        &mut self,
        feed: &mut Feed<'_, '_>,
        control: &mut RunControl<'_>,
    ) -> Result<Outcome, Stop> {
        feed.begin(&self.layout).map_err(Stop::Recorder)?;
        // The count the cost estimate charges (`crate::cost`).
        let n_mech = self.setup.steps.mechanical_steps();
        let report_every = (n_mech / 200).max(1);
        for k in 0..n_mech {
            if control.stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
                let t = self.time();
                feed.event(&Event {
                    time: Time::from_s(t),
                    kind: EventKind::Interrupted,
                    level: EventLevel::Warn,
                    module: None,
                    magnet: None,
                    message: "interrupted".into(),
                })
                .map_err(Stop::Recorder)?;
                self.observe_end(feed)?;
                return Ok(Outcome::Interrupted);
            }
            self.mechanical_step(feed)?;
            if k % report_every == 0 {
                if let Some(p) = control.progress.as_mut() {
                    p(self.time());
                }
            }
        }
        self.observe_end(feed)?;
        if let Some(p) = control.progress.as_mut() {
            p(self.time());
        }
        Ok(Outcome::Completed)
    }

    /// `module 3 (b1_right) magnet 2` for messages (1-based magnet).
    fn place(&self, module: Option<usize>, magnet: Option<usize>) -> String {
        match module {
            None => "vehicle".into(),
            Some(c) => {
                let info = &self.layout.modules[c];
                let mut s = format!("module {c} (b{}_{})", info.bogie, info.side);
                if let Some(j) = magnet {
                    s.push_str(&format!(" magnet {}", j + 1));
                }
                s
            }
        }
    }

    /// The final state: gaps from the new poses, a last sample.
    fn observe_end(&mut self, feed: &mut Feed<'_, '_>) -> Result<(), Stop> {
        self.begin_step();
        let t = self.time();
        // The last electrical step's samples, the gaps, currents and
        // forces replaced by the final ones.
        let h = self.setup.steps.dt.s();
        self.magnets.fill_samples(h);
        self.update_gaps(0.0, h);
        let coil = self.setup.vehicle.coil;
        for g in 0..self.magnets.gap.len() {
            let s = &mut self.magnets.samples[g];
            let (gap, current) = (self.magnets.gap[g], self.magnets.current[g]);
            s.gap = Gap::from_m(gap);
            s.current = Current::from_a(current);
            s.force = Force::from_n(if self.magnets.channel[g].open {
                0.0
            } else {
                coil.force(current, gap)
            });
        }
        // The voltage is the last electrical step's, which the summary
        // has seen already.
        let mg = &self.magnets;
        let volt_seconds = &mg.batch.advance.volt_seconds;
        self.summary
            .observe_magnets(t, &mg.gap, &mg.current, volt_seconds);
        let poses = self.poses(0.0);
        feed.last_sample(&Sample {
            time: Time::from_s(t),
            magnets: &self.magnets.samples,
            spring_forces: &self.spring_forces,
            bodies: &poses,
        })
        .map_err(Stop::Recorder)
    }
}
