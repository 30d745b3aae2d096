//! A sample: decimated to the trace rate, its values and the bodies'
//! drawn poses and colours buffered for the next batch.

use maglev_sim::recorder::{BodyKind, Sample};
use rerun::RecordingStream;

use super::config::RerunConfig;
use super::run::{Run, ValueSource};
use crate::error::RerunError;
use crate::paths::Quantity;
use crate::pose::exaggerate;
use crate::style::{health_color, rgba, BEAM_COLOR};

impl Run {
    pub(super) fn sample(
        &mut self,
        rec: &RecordingStream,
        sample: &Sample<'_>,
        cfg: &RerunConfig,
    ) -> Result<(), RerunError> {
        if sample.magnets.len() != self.magnets
            || sample.spring_forces.len() != self.springs
            || (!self.groups.is_empty() && sample.bodies.len() != self.n_bodies)
        {
            return Err(RerunError::Protocol(
                "sample sizes do not match the layout given to begin",
            ));
        }
        for (g, m) in self.last_gaps.iter_mut().zip(sample.magnets) {
            *g = m.gap.m();
        }
        self.have_sample = true;
        if !self.pending_markers.is_empty() {
            for p in std::mem::take(&mut self.pending_markers) {
                self.send_marker(rec, p.module, p.magnet, p.time, p.color)?;
            }
        }

        let t = sample.time.s();
        if let Some(dt) = self.interval {
            let tol = 1e-6 * dt;
            if t < self.next_due - tol {
                return Ok(());
            }
            self.next_due = ((t + tol) / dt).floor() * dt + dt;
        }
        self.kept += 1;
        self.times.push(t);
        for (values, sources) in self.values.iter_mut().zip(&self.series_sources) {
            for src in sources {
                values.push(match *src {
                    ValueSource::Magnet(g, q) => {
                        let m = &sample.magnets[g];
                        match q {
                            Quantity::Gap => m.gap.m() * Quantity::Gap.scale(),
                            Quantity::Current => m.current.a(),
                            Quantity::Voltage => m.voltage.v(),
                            Quantity::Force => m.force.n(),
                            Quantity::Command => m.command.v(),
                        }
                    }
                    ValueSource::Spring(k) => sample.spring_forces[k].n(),
                });
            }
        }

        if !self.groups.is_empty() {
            self.sample_bodies(sample, cfg);
        }

        if self.times.len() >= self.batch || self.last_send.elapsed() >= self.max_latency {
            self.send_batch(rec)?;
            rec.flush_async()?;
        }
        Ok(())
    }

    fn sample_bodies(&mut self, sample: &Sample<'_>, cfg: &RerunConfig) {
        let up = cfg.up_axis.vector();
        let t = sample.time.s();
        let vehicle_gap = if self.magnets > 0 {
            self.last_gaps.iter().sum::<f64>() / self.magnets as f64
        } else {
            0.0
        };
        let mut module_gaps = std::mem::take(&mut self.module_gaps);
        module_gaps.clear();
        module_gaps.extend((0..self.module_sizes.len()).map(|i| self.module_mean_gap(i)));
        for group in &mut self.groups {
            group.scratch.clear();
            let mut finite = true;
            for (j, &b) in group.members.iter().enumerate() {
                let pose = &sample.bodies[b];
                let gap = match group.kinds[j] {
                    BodyKind::Magnet(..) => group.magnets[j].map_or(0.0, |g| self.last_gaps[g]),
                    BodyKind::Beam(i) => module_gaps.get(i).copied().unwrap_or(0.0),
                    BodyKind::CarBody => vehicle_gap,
                    BodyKind::Track => 0.0,
                };
                let q0 = *group.q0[j].get_or_insert(pose.rotation);
                match exaggerate(
                    pose.translation,
                    pose.rotation,
                    q0,
                    gap,
                    cfg.vertical_scale,
                    up,
                ) {
                    Some(drawn) => group.scratch.push(drawn),
                    None => {
                        finite = false;
                        break;
                    }
                }
            }
            // A non-finite pose (a diverged run) is not drawn: the boxes stay
            // where they were last.
            if finite && group.scratch != group.last {
                std::mem::swap(&mut group.scratch, &mut group.last);
                group.times.push(t);
                group.centers.extend(group.last.iter().map(|d| d.0));
                group.rotations.extend(group.last.iter().map(|d| d.1));
            }
            if group.health_colored {
                group.scratch_colors.clear();
                group
                    .scratch_colors
                    .extend(group.magnets.iter().map(|g| match g {
                        Some(g) => rgba(health_color(sample.magnets[*g].health)),
                        None => rgba(BEAM_COLOR),
                    }));
                if group.scratch_colors != group.last_colors {
                    std::mem::swap(&mut group.scratch_colors, &mut group.last_colors);
                    group.color_times.push(t);
                    group.colors.extend_from_slice(&group.last_colors);
                }
            }
        }
        self.module_gaps = module_gaps;
    }
}
