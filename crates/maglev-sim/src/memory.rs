//! [`MemoryRecorder`]: keeps a run in memory, for tests and post-processing.

use crate::recorder::{BodyPose, Event, Layout, MagnetSample, Recorder, RecorderError, Sample};
use maglev_model::{Force, Time};

/// One sample, owned.
#[derive(Debug, Clone, PartialEq)]
pub struct OwnedSample {
    pub time: Time,
    pub magnets: Vec<MagnetSample>,
    pub spring_forces: Vec<Force>,
    pub bodies: Vec<BodyPose>,
}

/// Keeps every sample (at its interval) and every event of a run.
///
/// ```
/// use maglev_sim::memory::MemoryRecorder;
/// let rec = MemoryRecorder::every(1e-3);
/// assert!(rec.samples.is_empty());
/// ```
#[derive(Debug, Clone, Default)]
pub struct MemoryRecorder {
    interval: Option<f64>,
    /// Also keep the body poses (off by default: they dominate the memory).
    pub keep_bodies: bool,
    pub layout: Option<Layout>,
    pub samples: Vec<OwnedSample>,
    pub events: Vec<Event>,
    pub summary: Option<String>,
}

impl MemoryRecorder {
    /// Keeps every step.
    pub fn new() -> Self {
        Self::default()
    }

    /// Keeps a sample every `interval` seconds.
    pub fn every(interval: f64) -> Self {
        Self {
            interval: Some(interval),
            ..Self::default()
        }
    }

    /// The times of the samples (s).
    pub fn times(&self) -> Vec<f64> {
        self.samples.iter().map(|s| s.time.s()).collect()
    }

    /// One quantity of global magnet `g` over the run.
    pub fn series(&self, g: usize, f: impl Fn(&MagnetSample) -> f64) -> Vec<f64> {
        self.samples.iter().map(|s| f(&s.magnets[g])).collect()
    }

    /// The first sample at or after `t`.
    pub fn at(&self, t: f64) -> Option<&OwnedSample> {
        self.samples.iter().find(|s| s.time.s() >= t - 1e-12)
    }
}

impl Recorder for MemoryRecorder {
    fn begin(&mut self, layout: &Layout) -> Result<(), RecorderError> {
        self.layout = Some(layout.clone());
        Ok(())
    }

    fn sample_interval(&self) -> Option<f64> {
        self.interval
    }

    fn sample(&mut self, sample: &Sample<'_>) -> Result<(), RecorderError> {
        self.samples.push(OwnedSample {
            time: sample.time,
            magnets: sample.magnets.to_vec(),
            spring_forces: sample.spring_forces.to_vec(),
            bodies: if self.keep_bodies {
                sample.bodies.to_vec()
            } else {
                Vec::new()
            },
        });
        Ok(())
    }

    fn event(&mut self, event: &Event) -> Result<(), RecorderError> {
        self.events.push(event.clone());
        Ok(())
    }

    fn finish(&mut self, summary: &str) -> Result<(), RecorderError> {
        self.summary = Some(summary.to_owned());
        Ok(())
    }
}
