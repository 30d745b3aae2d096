//! The entity path scheme, in one place.
//!
//! Every path of a run starts with the run's prefix (empty for a lone run,
//! e.g. `modes/mode09` in a sweep):
//!
//! | path | what |
//! | --- | --- |
//! | `vehicle/bogie{b}/{left,right}/magnet{m}/{gap,current,voltage,force,command}` | scalars on `sim_time`; `b` 0-based as [`ModuleInfo::bogie`], `m` 1-based (`magnet1..magnet4`) |
//! | `vehicle/bogie{b}/{side}/{gap,...}` | instead of the above with [`SeriesLayout::PerModule`]: one entity per module and quantity, a series per magnet |
//! | `vehicle/bogie{b}/{side}/events` | the module's events (TextLog) |
//! | `vehicle/bogie{b}/{side}/gap_markers` | one point per event at the event time, at the gap (mm) of the affected magnet: drawn on the module's gap plot |
//! | `vehicle/springs/spring{k}` | air-spring forces, `k` 1-based (`vehicle/springs/force`, a series per spring, with [`SeriesLayout::PerModule`]) |
//! | `events` | every event of the run (TextLog, levels INFO/WARN/ERROR) |
//! | `world/track`, `world/car_body`, `world/bogie{b}/{side}` | Boxes3D: one box per body (a module's entity holds its beam and magnets as instances, labelled), posed per sample by the boxes' centers and quaternions |
//! | `scenario`, `summary` | TextDocuments (markdown) |
//!
//! A [`crate::MultiRunRecording`] holds one such tree per run under the
//! run's prefix, and at its root `report` (a markdown document about all
//! runs, e.g. a sweep's verdict table).

use maglev_sim::recorder::{BodyKind, Layout, ModuleInfo};
use rerun::EntityPath;

/// The name of the simulated-time timeline (a duration, in seconds).
pub const SIM_TIME: &str = "sim_time";

/// The entity of a multi-run recording's report document.
pub const REPORT: &str = "report";

/// The five scalar channels logged for every magnet.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// Air gap, logged in mm.
    Gap,
    /// Coil current (A).
    Current,
    /// Chopper output voltage (V).
    Voltage,
    /// Magnet force (N).
    Force,
    /// Controller command before the chopper (V).
    Command,
}

impl Quantity {
    /// All quantities in logging order.
    pub const ALL: [Quantity; 5] = [
        Quantity::Gap,
        Quantity::Current,
        Quantity::Voltage,
        Quantity::Force,
        Quantity::Command,
    ];

    /// The last path component.
    pub fn as_str(self) -> &'static str {
        match self {
            Quantity::Gap => "gap",
            Quantity::Current => "current",
            Quantity::Voltage => "voltage",
            Quantity::Force => "force",
            Quantity::Command => "command",
        }
    }

    /// The display unit (part of the series name).
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::Gap => "mm",
            Quantity::Current => "A",
            Quantity::Voltage | Quantity::Command => "V",
            Quantity::Force => "N",
        }
    }

    /// Factor from the SI value of [`maglev_sim::recorder::MagnetSample`] to
    /// the logged value.
    pub fn scale(self) -> f64 {
        match self {
            Quantity::Gap => 1e3,
            _ => 1.0,
        }
    }
}

/// How the magnet scalars are laid out in entities.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SeriesLayout {
    /// One entity per magnet and quantity,
    /// `vehicle/bogie{b}/{side}/magnet{m}/{quantity}`, and one per spring,
    /// `vehicle/springs/spring{k}` (the documented scheme).
    #[default]
    PerMagnet,
    /// One entity per module and quantity, `vehicle/bogie{b}/{side}/{quantity}`,
    /// holding one series per magnet (so a row has 4 scalars), and all
    /// springs in `vehicle/springs/force`. Rerun's cost is mostly per row and
    /// per entity, so this logs about three times faster.
    PerModule,
}

/// What one series (one scalar of a row) of a scalar entity shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// A magnet's quantity: module index, magnet index within the module.
    Magnet {
        module: usize,
        magnet: usize,
        quantity: Quantity,
    },
    /// An air spring's force (0-based index).
    Spring(usize),
}

/// One scalar entity and its series, in order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SeriesSpec {
    pub path: String,
    pub sources: Vec<Source>,
}

/// Builds the entity paths of one run under a prefix.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunPaths {
    prefix: String,
}

impl RunPaths {
    /// Paths under `prefix` (slashes at either end are ignored; empty means
    /// the root).
    pub fn new(prefix: &str) -> Self {
        let trimmed = prefix.trim_matches('/');
        Self {
            prefix: if trimmed.is_empty() {
                String::new()
            } else {
                format!("{trimmed}/")
            },
        }
    }

    /// The prefix without a trailing slash (empty for the root).
    pub fn prefix(&self) -> &str {
        self.prefix.trim_end_matches('/')
    }

    /// A path relative to the run's prefix.
    pub fn join(&self, rel: &str) -> String {
        format!("{}{}", self.prefix, rel)
    }

    /// `vehicle/bogie{b}/{side}`.
    pub fn module(&self, module: &ModuleInfo) -> String {
        self.join(&format!(
            "vehicle/bogie{}/{}",
            module.bogie,
            module.side.as_str()
        ))
    }

    /// `vehicle/bogie{b}/{side}/magnet{m+1}/{quantity}` for the 0-based
    /// magnet index `magnet`.
    pub fn magnet(&self, module: &ModuleInfo, magnet: usize, quantity: Quantity) -> String {
        format!(
            "{}/magnet{}/{}",
            self.module(module),
            magnet + 1,
            quantity.as_str()
        )
    }

    /// `vehicle/bogie{b}/{side}/{quantity}` (the [`SeriesLayout::PerModule`] entity).
    pub fn module_quantity(&self, module: &ModuleInfo, quantity: Quantity) -> String {
        format!("{}/{}", self.module(module), quantity.as_str())
    }

    /// Every scalar entity of a run, with its series: magnets module by
    /// module, then springs.
    pub fn series(&self, layout: &Layout, series_layout: SeriesLayout) -> Vec<SeriesSpec> {
        let mut out = Vec::new();
        match series_layout {
            SeriesLayout::PerMagnet => {
                for (i, m) in layout.modules.iter().enumerate() {
                    for k in 0..m.magnets {
                        for q in Quantity::ALL {
                            out.push(SeriesSpec {
                                path: self.magnet(m, k, q),
                                sources: vec![Source::Magnet {
                                    module: i,
                                    magnet: k,
                                    quantity: q,
                                }],
                            });
                        }
                    }
                }
                for s in 0..layout.springs {
                    out.push(SeriesSpec {
                        path: self.spring(s),
                        sources: vec![Source::Spring(s)],
                    });
                }
            }
            SeriesLayout::PerModule => {
                for (i, m) in layout.modules.iter().enumerate() {
                    for q in Quantity::ALL {
                        out.push(SeriesSpec {
                            path: self.module_quantity(m, q),
                            sources: (0..m.magnets)
                                .map(|k| Source::Magnet {
                                    module: i,
                                    magnet: k,
                                    quantity: q,
                                })
                                .collect(),
                        });
                    }
                }
                if layout.springs > 0 {
                    out.push(SeriesSpec {
                        path: self.join("vehicle/springs/force"),
                        sources: (0..layout.springs).map(Source::Spring).collect(),
                    });
                }
            }
        }
        out
    }

    /// The module's event log.
    pub fn module_events(&self, module: &ModuleInfo) -> String {
        format!("{}/events", self.module(module))
    }

    /// The event markers drawn on the module's gap plot.
    pub fn gap_markers(&self, module: &ModuleInfo) -> String {
        format!("{}/gap_markers", self.module(module))
    }

    /// `vehicle/springs/spring{k+1}` for the 0-based spring index `k`.
    pub fn spring(&self, k: usize) -> String {
        self.join(&format!("vehicle/springs/spring{}", k + 1))
    }

    /// The run's event log.
    pub fn events(&self) -> String {
        self.join("events")
    }

    /// The root of the 3D scene.
    pub fn world(&self) -> String {
        self.join("world")
    }

    /// The scenario file document.
    pub fn scenario(&self) -> String {
        self.join("scenario")
    }

    /// The run summary document.
    pub fn summary(&self) -> String {
        self.join("summary")
    }

    /// The 3D entities and the bodies each one draws, as instances of one
    /// Boxes3D: a module's beam and magnets share `world/bogie{b}/{side}`
    /// (in the order of [`Layout::bodies`]), the car body is
    /// `world/car_body` and the track `world/track`. Grouping keeps the
    /// number of rows per sample small (one per module, not one per body).
    pub fn body_groups(&self, layout: &Layout) -> Vec<(String, Vec<usize>)> {
        let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
        for (index, body) in layout.bodies.iter().enumerate() {
            let rel = match body.kind {
                BodyKind::Beam(i) | BodyKind::Magnet(i, _) if i < layout.modules.len() => {
                    let m = &layout.modules[i];
                    format!("bogie{}/{}", m.bogie, m.side.as_str())
                }
                BodyKind::CarBody => "car_body".to_owned(),
                BodyKind::Track => "track".to_owned(),
                _ => "other".to_owned(),
            };
            let path = format!("{}/{}", self.world(), rel);
            match groups.iter_mut().find(|(p, _)| *p == path) {
                Some((_, members)) => members.push(index),
                None => groups.push((path, vec![index])),
            }
        }
        groups
    }
}

/// An entity path from a string built by [`RunPaths`].
pub(crate) fn entity(path: &str) -> EntityPath {
    EntityPath::from(path)
}
