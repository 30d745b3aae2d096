//! A batch: everything buffered since the last one, sent column-wise, one
//! chunk per entity.

use std::sync::Arc;
use std::time::Instant;

use rerun::components::Color;
use rerun::external::arrow::array::{Float64Array, ListArray};
use rerun::external::arrow::buffer::OffsetBuffer;
use rerun::external::arrow::datatypes::{DataType, Field};
use rerun::log::{Chunk, ChunkComponents, ChunkId, RowId};
use rerun::{Boxes3D, RecordingStream, Scalars, TimeColumn};

use super::run::Run;
use crate::error::RerunError;
use crate::paths::SIM_TIME;

impl Run {
    /// Send everything buffered as columns, one chunk per entity.
    pub(super) fn send_batch(&mut self, rec: &RecordingStream) -> Result<(), RerunError> {
        self.last_send = Instant::now();
        if !self.times.is_empty() {
            // One chunk per series, built directly rather than through
            // `Scalars::new(..).columns_of_unit_batches()` + `send_columns`:
            // the values move into Arrow without a copy, the time column and
            // the unit-length offsets are shared by all series of the batch,
            // and the rows need no re-sorting. This is the hot path.
            let n = self.times.len();
            let time = time_column(&self.times);
            let unit_offsets = OffsetBuffer::<i32>::from_lengths(std::iter::repeat_n(1, n));
            let field = Arc::new(Field::new_list_field(DataType::Float64, true));
            let descriptor = Scalars::descriptor_scalars();
            for ((path, values), sources) in self
                .series_paths
                .iter()
                .zip(self.values.iter_mut())
                .zip(&self.series_sources)
            {
                let width = sources.len();
                let offsets = if width == 1 {
                    unit_offsets.clone()
                } else {
                    OffsetBuffer::<i32>::from_lengths(std::iter::repeat_n(width, n))
                };
                let values = std::mem::replace(values, Vec::with_capacity(self.batch * width));
                let list = ListArray::new(
                    field.clone(),
                    offsets.clone(),
                    Arc::new(Float64Array::from(values)),
                    None,
                );
                let components: ChunkComponents =
                    std::iter::once((descriptor.clone(), list)).collect();
                let id = ChunkId::new();
                let first = RowId::from_tuid(id.as_tuid()).next();
                let row_ids: Vec<RowId> = (0..n as u64).map(|i| first.incremented_by(i)).collect();
                let chunk = Chunk::new(
                    id,
                    path.clone(),
                    Some(true),
                    RowId::arrow_from_slice(&row_ids),
                    std::iter::once((*time.timeline().name(), time.clone())).collect(),
                    components,
                )
                .map_err(|e| RerunError::Log(e.into()))?;
                rec.send_chunk(chunk);
            }
            self.times.clear();
        }
        for group in &mut self.groups {
            let n = group.members.len();
            if !group.times.is_empty() {
                let rows = group.times.len();
                rec.send_columns(
                    group.path.clone(),
                    [time_column(&group.times)],
                    Boxes3D::update_fields()
                        .with_centers(group.centers.drain(..))
                        .with_quaternions(
                            group.rotations.drain(..).map(rerun::Quaternion::from_xyzw),
                        )
                        .columns(std::iter::repeat_n(n, rows))?,
                )?;
                group.times.clear();
            }
            if !group.color_times.is_empty() {
                let rows = group.color_times.len();
                rec.send_columns(
                    group.path.clone(),
                    [time_column(&group.color_times)],
                    Boxes3D::update_fields()
                        .with_colors(group.colors.drain(..).map(Color::from_u32))
                        .columns(std::iter::repeat_n(n, rows))?,
                )?;
                group.color_times.clear();
            }
        }
        Ok(())
    }
}

/// The `sim_time` column of `times` (s).
pub(super) fn time_column(times: &[f64]) -> TimeColumn {
    TimeColumn::new_duration_secs(SIM_TIME, times.iter().copied())
}
