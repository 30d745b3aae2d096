//! [`CsvRecorder`]: per-sample rows to any [`Write`].
//!
//! Columns: `time_s`, then for every magnet `b{bogie}_{side}_m{k}_gap_mm`,
//! `…_current_a`, `…_voltage_v`, `…_force_n` (`k` 1-based, as in the seeds).
//! Events are not rows; they go to the other recorders. The writer is
//! buffered and flushed at every event and at the end, so an interrupted or
//! diverged run leaves a readable file. A file made by
//! [`CsvRecorder::create`] is written to a temporary name and renamed into
//! place by [`CsvRecorder::commit`] (see [`crate::atomic`]): a reader never
//! finds a CSV cut short by a failed write.

use crate::atomic::{AtomicFile, OutputError};
use crate::recorder::{Event, Layout, Recorder, RecorderError, Sample};
use std::fmt::Write as _;
use std::io::{BufWriter, Write};
use std::path::Path;

/// Writes the samples of a run as CSV.
pub struct CsvRecorder<W: Write> {
    out: BufWriter<W>,
    interval: Option<f64>,
    line: String,
    /// Whether a write failed (the output then lacks rows).
    failed: bool,
}

impl CsvRecorder<AtomicFile> {
    /// A CSV file at `path` that appears only once [`CsvRecorder::commit`]
    /// renames it into place; rows every `interval` seconds.
    pub fn create(path: &Path, interval: Option<f64>) -> Result<Self, OutputError> {
        Ok(Self::new(AtomicFile::create(path)?, interval))
    }

    /// Flushes the rows and renames the file into place, unless a write
    /// failed: then the temporary file is removed and the old file, if
    /// any, stays.
    pub fn commit(self) -> Result<(), OutputError> {
        let failed = self.failed;
        let file = self.out.into_inner().map_err(|e| {
            let (error, out) = e.into_parts();
            out.get_ref().error(error)
        })?;
        if failed {
            let what = if file.in_place() {
                "a write failed earlier, so it lacks rows"
            } else {
                "a write failed earlier, so the file was not put in place"
            };
            return Err(file.error(std::io::Error::other(what)));
        }
        file.commit()
    }
}

impl<W: Write> CsvRecorder<W> {
    /// Rows every `interval` seconds (`None`: every step).
    pub fn new(out: W, interval: Option<f64>) -> Self {
        Self {
            out: BufWriter::new(out),
            interval,
            line: String::new(),
            failed: false,
        }
    }

    /// The header of a layout's CSV.
    pub fn header(layout: &Layout) -> String {
        let mut cols = vec!["time_s".to_owned()];
        for m in &layout.modules {
            for k in 1..=m.magnets {
                for q in ["gap_mm", "current_a", "voltage_v", "force_n"] {
                    cols.push(format!("b{}_{}_m{k}_{q}", m.bogie, m.side));
                }
            }
        }
        cols.join(",")
    }

    /// Flushes and returns the writer.
    pub fn into_inner(self) -> Result<W, RecorderError> {
        self.out
            .into_inner()
            .map_err(|e| RecorderError::new("csv: flush", e.into_error()))
    }

    fn write_line(&mut self) -> Result<(), RecorderError> {
        self.line.push('\n');
        let written = self.out.write_all(self.line.as_bytes());
        self.failed |= written.is_err();
        written.map_err(|e| RecorderError::new("csv: write", e))
    }

    fn flush(&mut self) -> Result<(), RecorderError> {
        let flushed = self.out.flush();
        self.failed |= flushed.is_err();
        flushed.map_err(|e| RecorderError::new("csv: flush", e))
    }
}

impl<W: Write> Recorder for CsvRecorder<W> {
    fn begin(&mut self, layout: &Layout) -> Result<(), RecorderError> {
        self.line = Self::header(layout);
        self.write_line()
    }

    fn sample_interval(&self) -> Option<f64> {
        self.interval
    }

    fn sample(&mut self, sample: &Sample<'_>) -> Result<(), RecorderError> {
        self.line.clear();
        let _ = write!(self.line, "{:.7}", sample.time.s());
        for m in sample.magnets {
            let _ = write!(
                self.line,
                ",{:.6},{:.5},{:.4},{:.3}",
                m.gap.mm(),
                m.current.a(),
                m.voltage.v(),
                m.force.n()
            );
        }
        self.write_line()
    }

    fn event(&mut self, _event: &Event) -> Result<(), RecorderError> {
        self.flush()
    }

    fn finish(&mut self, _summary: &str) -> Result<(), RecorderError> {
        self.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recorder::{MagnetHealth, MagnetSample, ModuleInfo, Side};
    use maglev_model::units::{Current, Force, Gap, Time, Voltage};

    #[test]
    fn header_and_rows() {
        let layout = Layout {
            name: "t".into(),
            scenario_text: None,
            modules: vec![ModuleInfo {
                bogie: 2,
                side: Side::Right,
                magnets: 1,
                magnet_x: vec![0.0],
            }],
            bodies: Vec::new(),
            springs: 0,
            dt: Time::from_s(1e-4),
            duration: Time::from_s(1.0),
        };
        let mut rec = CsvRecorder::new(Vec::new(), None);
        rec.begin(&layout).unwrap();
        let m = MagnetSample {
            gap: Gap::from_m(0.008),
            current: Current::from_a(26.07),
            voltage: Voltage::from_v(13.0),
            force: Force::from_n(7357.5),
            command: Voltage::from_v(13.0),
            health: MagnetHealth::Healthy,
        };
        rec.sample(&Sample {
            time: Time::from_s(0.5),
            magnets: &[m],
            spring_forces: &[],
            bodies: &[],
        })
        .unwrap();
        rec.finish("").unwrap();
        let text = String::from_utf8(rec.into_inner().unwrap()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines[0],
            "time_s,b2_right_m1_gap_mm,b2_right_m1_current_a,b2_right_m1_voltage_v,b2_right_m1_force_n"
        );
        assert_eq!(lines[1], "0.5000000,8.000000,26.07000,13.0000,7357.500");
    }
}
