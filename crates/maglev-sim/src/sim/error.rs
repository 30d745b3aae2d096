//! Why a run stopped: the public error, and the inner loop's reason.

use crate::recorder::RecorderError;
use crate::summary::Summary;
use maglev_model::units::Time;

/// Why a run stopped early, as an error value carrying what it got to.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("simulation diverged at t = {t:.5} s in {place}: {reason}", t = .time.s())]
    Diverged {
        time: Time,
        module: Option<usize>,
        magnet: Option<usize>,
        /// `module 3 (b1_right) magnet 2`, or `vehicle`.
        place: String,
        reason: String,
        summary: Box<Summary>,
    },
    #[error("recorder failed at t = {t:.5} s: {source}", t = .time.s())]
    Recorder {
        time: Time,
        #[source]
        source: RecorderError,
        summary: Box<Summary>,
    },
    #[error("invalid setup: {0}")]
    Setup(String),
}

impl SimError {
    /// The summary up to the failure, if the run started.
    pub fn summary(&self) -> Option<&Summary> {
        match self {
            SimError::Diverged { summary, .. } | SimError::Recorder { summary, .. } => {
                Some(summary)
            }
            SimError::Setup(_) => None,
        }
    }
}

/// Why the inner loop stopped.
pub(super) enum Stop {
    Diverged {
        module: Option<usize>,
        magnet: Option<usize>,
        reason: String,
    },
    Recorder(RecorderError),
}
