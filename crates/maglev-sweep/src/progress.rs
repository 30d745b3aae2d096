//! Progress of a running sweep as log lines, for batch schedulers.
//!
//! A sweep on a cluster has no terminal for a progress bar: its standard
//! error goes to a file (`slurm-%A_%a.out`, `kubectl logs`). [`Progress`]
//! counts the finished cases and formats one line of `key=value` fields
//! that a person reads at a glance and `grep`/`awk` split without a parser
//! ([`start_line`] opens the log with the sweep's own; [`ProgressLog`]
//! emits them from the workers, at most one per interval):
//!
//! ```text
//! progress shard=1/4 done=12/60 levitated=10 down=2 disagree=0 rate=2.31/s elapsed=5s eta=21s
//! ```
//!
//! ```
//! use maglev_sweep::progress::Progress;
//! use std::time::Duration;
//! let mut p = Progress::new(4, Some("1/4".parse().unwrap()));
//! p.record(true, true);
//! p.record(false, false);
//! assert_eq!(
//!     p.line(Duration::from_secs(2)),
//!     "progress shard=1/4 done=2/4 levitated=1 down=1 disagree=1 rate=1.00/s elapsed=2s eta=2s"
//! );
//! ```

use crate::agreement::SimOutcome;
use crate::report::CaseResult;
use crate::shard::Shard;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Counts of the finished cases of one sweep (or shard).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Progress {
    shard: Option<Shard>,
    total: usize,
    done: usize,
    levitated: usize,
    disagree: usize,
}

impl Progress {
    /// A sweep of `total` cases (those of `shard`, when it is one).
    pub fn new(total: usize, shard: Option<Shard>) -> Self {
        Self {
            shard,
            total,
            done: 0,
            levitated: 0,
            disagree: 0,
        }
    }

    /// One more case finished.
    pub fn record(&mut self, levitated: bool, agree: bool) {
        self.done += 1;
        self.levitated += usize::from(levitated);
        self.disagree += usize::from(!agree);
    }

    /// [`Progress::record`] from a case's result.
    pub fn record_case(&mut self, case: &CaseResult) {
        self.record(case.outcome == SimOutcome::Levitated, case.agree);
    }

    /// Whether every case has finished.
    pub fn finished(&self) -> bool {
        self.done >= self.total
    }

    /// The log line after `elapsed` of wall time. The rate is finished
    /// cases per second of wall time; the estimate assumes it stays.
    pub fn line(&self, elapsed: Duration) -> String {
        let secs = elapsed.as_secs_f64();
        let rate = if secs > 0.0 {
            self.done as f64 / secs
        } else {
            0.0
        };
        let eta = if self.done == 0 || rate == 0.0 {
            "?".to_owned()
        } else {
            let left = (self.total - self.done.min(self.total)) as f64 / rate;
            format!("{}s", left.round())
        };
        let shard = self.shard.map_or(String::new(), |s| format!(" shard={s}"));
        format!(
            "progress{shard} done={}/{} levitated={} down={} disagree={} rate={rate:.2}/s elapsed={}s eta={eta}",
            self.done,
            self.total,
            self.levitated,
            self.done - self.levitated,
            self.disagree,
            secs.round(),
        )
    }
}

/// The line that opens a sweep's log: `sweep SCENARIO fingerprint=F
/// cases=MINE/ALL[ shard=K/N] threads=T host=H`.
pub fn start_line(
    scenario: &str,
    fingerprint: &str,
    (mine, all): (usize, usize),
    shard: Option<Shard>,
    threads: usize,
    host: &str,
) -> String {
    format!(
        "sweep {scenario} fingerprint={fingerprint} cases={mine}/{all}{} threads={threads} host={host}",
        shard.map_or(String::new(), |s| format!(" shard={s}")),
    )
}

/// [`Progress`] lines from the workers of a running sweep: the first when
/// it is made (made after the proofs, the rate leaves them out), then at
/// most one per `every` and one when the last case finishes, from
/// whichever worker finished a case. `emit` writes a line (e.g. to
/// standard error), one at a time and in order.
pub struct ProgressLog<E: Fn(&str)> {
    state: Mutex<(Progress, Instant)>,
    started: Instant,
    every: Duration,
    emit: E,
}

impl<E: Fn(&str)> ProgressLog<E> {
    pub fn new(progress: Progress, every: Duration, emit: E) -> Self {
        emit(&progress.line(Duration::ZERO));
        Self {
            state: Mutex::new((progress, Instant::now())),
            started: Instant::now(),
            every,
            emit,
        }
    }

    /// One more case finished; emits a line when one is due.
    pub fn record(&self, case: &CaseResult) {
        let Ok(mut state) = self.state.lock() else {
            return;
        };
        let (progress, last) = &mut *state;
        progress.record_case(case);
        if progress.finished() || last.elapsed() >= self.every {
            (self.emit)(&progress.line(self.started.elapsed()));
            *last = Instant::now();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn before_any_case_the_estimate_is_unknown() {
        let p = Progress::new(10, None);
        assert_eq!(
            p.line(Duration::ZERO),
            "progress done=0/10 levitated=0 down=0 disagree=0 rate=0.00/s elapsed=0s eta=?"
        );
        assert!(!p.finished());
    }

    #[test]
    fn a_finished_sweep_has_nothing_left() {
        let mut p = Progress::new(2, None);
        p.record(true, true);
        p.record(true, true);
        assert!(p.finished());
        assert!(p
            .line(Duration::from_millis(500))
            .ends_with("rate=4.00/s elapsed=1s eta=0s"));
    }
}
