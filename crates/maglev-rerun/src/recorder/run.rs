//! The state of one run between `begin` and `finish`: what the layout
//! maps to (entities, series, body groups) and the buffers of the batch
//! being filled. The stages that use it are the sibling files:
//! [`statics`](super::statics), [`sample`](super::sample),
//! [`batch`](super::batch) and [`event`](super::event).

use std::time::{Duration, Instant};

use maglev_sim::recorder::{BodyKind, Layout};
use rerun::EntityPath;

use super::config::RerunConfig;
use crate::paths::{entity, Quantity, RunPaths, Source};

/// One Boxes3D entity of the 3D view, drawing several bodies as instances.
pub(super) struct BodyGroup {
    pub(super) path: EntityPath,
    /// Body indices (into `Layout::bodies` and `Sample::bodies`).
    pub(super) members: Vec<usize>,
    pub(super) kinds: Vec<BodyKind>,
    /// Global magnet index of each member that is a magnet.
    pub(super) magnets: Vec<Option<usize>>,
    /// Whether the colours follow the magnets' health (else static).
    pub(super) health_colored: bool,
    /// First rotation of each member: the reference of the tilt exaggeration.
    pub(super) q0: Vec<Option<[f64; 4]>>,
    /// The last row sent, to skip unchanged rows (the track).
    pub(super) last: Vec<([f32; 3], [f32; 4])>,
    pub(super) last_colors: Vec<u32>,
    pub(super) scratch: Vec<([f32; 3], [f32; 4])>,
    pub(super) scratch_colors: Vec<u32>,
    pub(super) times: Vec<f64>,
    pub(super) centers: Vec<[f32; 3]>,
    pub(super) rotations: Vec<[f32; 4]>,
    pub(super) color_times: Vec<f64>,
    pub(super) colors: Vec<u32>,
}

impl BodyGroup {
    /// The group of `members` at `path`, buffers sized for `batch` rows.
    fn new(
        path: EntityPath,
        members: Vec<usize>,
        layout: &Layout,
        module_offsets: &[usize],
        batch: usize,
    ) -> Self {
        let kinds: Vec<BodyKind> = members.iter().map(|&b| layout.bodies[b].kind).collect();
        let magnets: Vec<Option<usize>> = kinds
            .iter()
            .map(|k| match *k {
                BodyKind::Magnet(i, m)
                    if i < layout.modules.len() && m < layout.modules[i].magnets =>
                {
                    Some(module_offsets[i] + m)
                }
                _ => None,
            })
            .collect();
        let n = members.len();
        Self {
            path,
            health_colored: magnets.iter().any(Option::is_some),
            members,
            kinds,
            magnets,
            q0: vec![None; n],
            last: Vec::new(),
            last_colors: Vec::new(),
            scratch: Vec::with_capacity(n),
            scratch_colors: Vec::with_capacity(n),
            times: Vec::with_capacity(batch),
            centers: Vec::with_capacity(batch * n),
            rotations: Vec::with_capacity(batch * n),
            color_times: Vec::new(),
            colors: Vec::new(),
        }
    }
}

/// Where one scalar of a row comes from.
#[derive(Debug, Clone, Copy)]
pub(super) enum ValueSource {
    /// Global magnet index and quantity.
    Magnet(usize, Quantity),
    Spring(usize),
}

/// An event marker whose gap value is not known yet (no sample so far).
pub(super) struct PendingMarker {
    pub(super) module: usize,
    pub(super) magnet: Option<usize>,
    pub(super) time: f64,
    pub(super) color: [u8; 3],
}

/// The state of one run between `begin` and `finish`.
pub(super) struct Run {
    pub(super) name: String,
    /// Global index of the first magnet of each module.
    pub(super) module_offsets: Vec<usize>,
    pub(super) module_sizes: Vec<usize>,
    /// "bogie0 left", for event texts.
    pub(super) module_labels: Vec<String>,
    pub(super) magnets: usize,
    pub(super) springs: usize,
    /// Scalar entities and, per entity, the sources of its series.
    pub(super) series_paths: Vec<EntityPath>,
    pub(super) series_sources: Vec<Vec<ValueSource>>,
    pub(super) times: Vec<f64>,
    pub(super) values: Vec<Vec<f64>>,
    pub(super) groups: Vec<BodyGroup>,
    pub(super) n_bodies: usize,
    pub(super) events_path: EntityPath,
    pub(super) module_event_paths: Vec<EntityPath>,
    pub(super) marker_paths: Vec<EntityPath>,
    /// Latest gap (m) of every magnet, from every sample (not only kept ones).
    pub(super) last_gaps: Vec<f64>,
    pub(super) have_sample: bool,
    /// Scratch: mean gap per module.
    pub(super) module_gaps: Vec<f64>,
    pub(super) pending_markers: Vec<PendingMarker>,
    pub(super) interval: Option<f64>,
    pub(super) next_due: f64,
    pub(super) batch: usize,
    pub(super) max_latency: Duration,
    pub(super) last_send: Instant,
    pub(super) kept: u64,
}

impl Run {
    pub(super) fn new(paths: &RunPaths, layout: &Layout, cfg: &RerunConfig) -> Self {
        let mut module_offsets = Vec::with_capacity(layout.modules.len());
        let mut offset = 0;
        for m in &layout.modules {
            module_offsets.push(offset);
            offset += m.magnets;
        }
        let magnets = offset;
        let specs = paths.series(layout, cfg.series_layout);
        let series_paths: Vec<EntityPath> = specs.iter().map(|s| entity(&s.path)).collect();
        let series_sources: Vec<Vec<ValueSource>> = specs
            .iter()
            .map(|s| {
                s.sources
                    .iter()
                    .map(|src| match *src {
                        Source::Magnet {
                            module,
                            magnet,
                            quantity,
                        } => ValueSource::Magnet(module_offsets[module] + magnet, quantity),
                        Source::Spring(k) => ValueSource::Spring(k),
                    })
                    .collect()
            })
            .collect();
        let batch = cfg.batch_samples;
        let values = series_sources
            .iter()
            .map(|src| Vec::with_capacity(batch * src.len()))
            .collect();
        let groups = if cfg.log_3d {
            paths
                .body_groups(layout)
                .into_iter()
                .map(|(p, members)| {
                    BodyGroup::new(entity(&p), members, layout, &module_offsets, batch)
                })
                .collect()
        } else {
            Vec::new()
        };
        Self {
            name: layout.name.clone(),
            module_sizes: layout.modules.iter().map(|m| m.magnets).collect(),
            module_labels: layout
                .modules
                .iter()
                .map(|m| format!("bogie{} {}", m.bogie, m.side.as_str()))
                .collect(),
            module_offsets,
            magnets,
            springs: layout.springs,
            series_paths,
            series_sources,
            times: Vec::with_capacity(batch),
            values,
            groups,
            n_bodies: layout.bodies.len(),
            events_path: entity(&paths.events()),
            module_event_paths: layout
                .modules
                .iter()
                .map(|m| entity(&paths.module_events(m)))
                .collect(),
            marker_paths: layout
                .modules
                .iter()
                .map(|m| entity(&paths.gap_markers(m)))
                .collect(),
            last_gaps: vec![f64::NAN; magnets],
            have_sample: false,
            module_gaps: Vec::new(),
            pending_markers: Vec::new(),
            interval: cfg.sample_interval(),
            next_due: f64::NEG_INFINITY,
            batch,
            max_latency: cfg.max_batch_latency,
            last_send: Instant::now(),
            kept: 0,
        }
    }

    /// The mean of the last gaps of a module's magnets (m).
    pub(super) fn module_mean_gap(&self, module: usize) -> f64 {
        let off = self.module_offsets[module];
        let n = self.module_sizes[module];
        if n == 0 {
            return 0.0;
        }
        self.last_gaps[off..off + n].iter().sum::<f64>() / n as f64
    }

    /// "bogie0 left", for event texts.
    pub(super) fn module_label(&self, i: usize) -> String {
        self.module_labels[i].clone()
    }
}
