//! An event: its text at the run's and the module's event logs, and its
//! markers on the gap plots (held back until the first sample gives them a
//! gap to sit at).

use maglev_sim::recorder::{Event, EventKind, EventLevel};
use rerun::components::TextLogLevel;
use rerun::{RecordingStream, Scalars, SeriesPoints, TextLog};

use super::batch::time_column;
use super::run::{PendingMarker, Run};
use crate::error::RerunError;
use crate::paths::Quantity;
use crate::style::level_color;

impl Run {
    pub(super) fn event(&mut self, rec: &RecordingStream, event: &Event) -> Result<(), RerunError> {
        let module = event.module.filter(|&i| i < self.module_sizes.len());
        let place = match (module, event.magnet) {
            (Some(i), Some(k)) => format!("{} magnet {}", self.module_label(i), k + 1),
            (Some(i), None) => self.module_label(i),
            _ => "vehicle".to_owned(),
        };
        let text = format!("{}: {}: {}", kind_str(event.kind), place, event.message);
        let color = level_color(event.level);
        let log = || {
            TextLog::new(text.clone())
                .with_level(level_str(event.level))
                .with_color(color)
                .columns_of_unit_batches()
        };
        let time = time_column(&[event.time.s()]);
        rec.send_columns(self.events_path.clone(), [time.clone()], log()?)?;
        if let Some(i) = module {
            rec.send_columns(self.module_event_paths[i].clone(), [time], log()?)?;
        }

        let targets: Vec<usize> = match module {
            Some(i) => vec![i],
            None if event.level >= EventLevel::Warn => (0..self.module_sizes.len()).collect(),
            None => Vec::new(),
        };
        let magnet = if module.is_some() { event.magnet } else { None };
        for i in targets {
            if self.have_sample {
                self.send_marker(rec, i, magnet, event.time.s(), color)?;
            } else {
                self.pending_markers.push(PendingMarker {
                    module: i,
                    magnet,
                    time: event.time.s(),
                    color,
                });
            }
        }
        Ok(())
    }

    pub(super) fn send_marker(
        &self,
        rec: &RecordingStream,
        module: usize,
        magnet: Option<usize>,
        time: f64,
        color: [u8; 3],
    ) -> Result<(), RerunError> {
        let gap = match magnet {
            Some(k) if k < self.module_sizes[module] => {
                self.last_gaps[self.module_offsets[module] + k]
            }
            _ => self.module_mean_gap(module),
        };
        let columns = Scalars::new([gap * Quantity::Gap.scale()])
            .columns_of_unit_batches()?
            .chain(
                SeriesPoints::update_fields()
                    .with_colors([color])
                    .columns_of_unit_batches()?,
            );
        rec.send_columns(
            self.marker_paths[module].clone(),
            [time_column(&[time])],
            columns,
        )?;
        Ok(())
    }
}

fn level_str(level: EventLevel) -> &'static str {
    match level {
        EventLevel::Info => TextLogLevel::INFO,
        EventLevel::Warn => TextLogLevel::WARN,
        EventLevel::Error => TextLogLevel::ERROR,
    }
}

fn kind_str(kind: EventKind) -> &'static str {
    match kind {
        EventKind::Fault => "fault",
        EventKind::Trip => "over-current trip",
        EventKind::SkidContact => "skid contact",
        EventKind::RailContact => "rail contact",
        EventKind::ContactLost => "contact lost",
        EventKind::Diverged => "diverged",
        EventKind::Interrupted => "interrupted",
        EventKind::Note => "note",
    }
}
