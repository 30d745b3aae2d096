//! The statics of a run, logged once at `begin`: the series' names and
//! colours, the gap markers' style, the 3D view's coordinates and boxes,
//! and the scenario document.

use maglev_sim::recorder::{BodyKind, Layout};
use rerun::components::{Color, FillMode, MarkerShape, MediaType};
use rerun::{Boxes3D, RecordingStream, SeriesLines, SeriesPoints, TextDocument, ViewCoordinates};

use super::config::RerunConfig;
use super::markdown::scenario_markdown;
use super::run::Run;
use crate::error::RerunError;
use crate::paths::{entity, Quantity, RunPaths, Source};
use crate::pose::UpAxis;
use crate::style::{lighter, rgba, BEAM_COLOR, CAR_BODY_COLOR, MAGNET_COLORS, TRACK_COLOR};

impl Run {
    /// Styles, boxes and documents: logged once, static.
    pub(super) fn log_statics(
        &self,
        rec: &RecordingStream,
        paths: &RunPaths,
        layout: &Layout,
        cfg: &RerunConfig,
    ) -> Result<(), RerunError> {
        let specs = paths.series(layout, cfg.series_layout);
        for (path, spec) in self.series_paths.iter().zip(&specs) {
            let mut names = Vec::with_capacity(spec.sources.len());
            let mut colors = Vec::with_capacity(spec.sources.len());
            for src in &spec.sources {
                match *src {
                    Source::Magnet {
                        module,
                        magnet,
                        quantity,
                    } => {
                        let m = &layout.modules[module];
                        let base = MAGNET_COLORS[magnet % MAGNET_COLORS.len()];
                        colors.push(if quantity == Quantity::Command {
                            lighter(base)
                        } else {
                            base
                        });
                        names.push(format!(
                            "b{} {} m{} {} [{}]",
                            m.bogie,
                            m.side.as_str(),
                            magnet + 1,
                            quantity.as_str(),
                            quantity.unit()
                        ));
                    }
                    Source::Spring(k) => {
                        colors.push(MAGNET_COLORS[k % MAGNET_COLORS.len()]);
                        names.push(format!("spring {} force [N]", k + 1));
                    }
                }
            }
            rec.log_static(
                path.clone(),
                &SeriesLines::new().with_names(names).with_colors(colors),
            )?;
        }
        for m in &layout.modules {
            rec.log_static(
                entity(&paths.gap_markers(m)),
                &SeriesPoints::new()
                    .with_names(["events"])
                    .with_markers([MarkerShape::Cross])
                    .with_marker_sizes([6.0f32]),
            )?;
        }

        if cfg.log_3d && !layout.bodies.is_empty() {
            let coords = match cfg.up_axis {
                UpAxis::Z => ViewCoordinates::RIGHT_HAND_Z_UP(),
                UpAxis::Y => ViewCoordinates::RIGHT_HAND_Y_UP(),
            };
            rec.log_static(entity(&paths.world()), &coords)?;
            for group in &self.groups {
                let infos: Vec<_> = group.members.iter().map(|&b| &layout.bodies[b]).collect();
                let fill = if group.kinds.iter().all(|k| *k == BodyKind::CarBody) {
                    FillMode::MajorWireframe
                } else {
                    FillMode::Solid
                };
                let mut boxes = Boxes3D::from_half_sizes(
                    infos.iter().map(|i| i.half_extents.map(|v| v as f32)),
                )
                .with_labels(group.kinds.iter().map(|k| body_label(layout, *k)))
                .with_show_labels(false)
                .with_fill_mode(fill);
                if !group.health_colored {
                    // Magnet groups get temporal colours from their health.
                    boxes = boxes.with_colors(group.kinds.iter().map(|k| {
                        Color::from_u32(rgba(match k {
                            BodyKind::Track => TRACK_COLOR,
                            BodyKind::CarBody => CAR_BODY_COLOR,
                            _ => BEAM_COLOR,
                        }))
                    }));
                }
                rec.log_static(group.path.clone(), &boxes)?;
            }
        }

        if let Some(text) = &layout.scenario_text {
            rec.log_static(
                entity(&paths.scenario()),
                &TextDocument::new(scenario_markdown(&layout.name, text))
                    .with_media_type(MediaType::markdown()),
            )?;
        }
        Ok(())
    }
}

fn body_label(layout: &Layout, kind: BodyKind) -> String {
    let module = |i: usize| {
        layout.modules.get(i).map_or(format!("module {i}"), |m| {
            format!("bogie{} {}", m.bogie, m.side.as_str())
        })
    };
    match kind {
        BodyKind::Beam(i) => format!("{} beam", module(i)),
        BodyKind::Magnet(i, k) => format!("{} magnet {}", module(i), k + 1),
        BodyKind::CarBody => "car body".to_owned(),
        BodyKind::Track => "track".to_owned(),
    }
}
