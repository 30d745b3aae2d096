//! Shared helpers of the integration tests: synthetic layouts and samples,
//! a temporary directory, and reading an `.rrd` back with Rerun's decoder.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use maglev_model::units::{Current, Force, Gap, Time, Voltage};
/// Like [`read_rrd`], tolerant of decode errors (for files being written).
#[allow(unused_imports)] // only tests/rrd.rs reads files being written
pub use maglev_rerun::readback::read_rrd as try_read_rrd;
#[allow(unused_imports)] // not every test file uses `ns`
pub use maglev_rerun::readback::{ns, Readback};
use maglev_sim::recorder::{
    BodyInfo, BodyKind, BodyPose, Event, Layout, MagnetHealth, MagnetSample, ModuleInfo, Recorder,
    Sample, Side,
};

/// Decodes a whole `.rrd`; a test fails with the decoder's message.
pub fn read_rrd(path: &Path) -> Readback {
    maglev_rerun::readback::read_rrd(path).unwrap_or_else(|e| panic!("{e}"))
}

/// A directory under the system temp dir, removed on drop.
pub struct TempDir(PathBuf);

impl TempDir {
    pub fn new(tag: &str) -> Self {
        static N: AtomicUsize = AtomicUsize::new(0);
        let dir = std::env::temp_dir().join(format!(
            "maglev-rerun-{tag}-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        std::fs::create_dir_all(&dir).expect("create temp dir");
        Self(dir)
    }

    pub fn path(&self) -> &Path {
        &self.0
    }

    pub fn file(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        std::fs::remove_dir_all(&self.0).ok();
    }
}

/// A layout of `modules` (bogie, side), 4 magnets each, 2 springs per module,
/// with a track, a car body, beams and magnets when `bodies`.
pub fn layout(name: &str, modules: &[(usize, Side)], bodies: bool) -> Layout {
    let modules: Vec<ModuleInfo> = modules
        .iter()
        .map(|&(bogie, side)| {
            let x0 = bogie as f64 * 5.0;
            ModuleInfo {
                bogie,
                side,
                magnets: 4,
                magnet_x: vec![x0 - 1.5, x0 - 0.5, x0 + 0.5, x0 + 1.5],
            }
        })
        .collect();
    let mut body_list = Vec::new();
    if bodies {
        body_list.push(BodyInfo {
            name: "track".into(),
            kind: BodyKind::Track,
            half_extents: [30.0, 0.1, 0.05],
        });
        body_list.push(BodyInfo {
            name: "car body".into(),
            kind: BodyKind::CarBody,
            half_extents: [12.0, 1.5, 1.0],
        });
        for (i, _) in modules.iter().enumerate() {
            body_list.push(BodyInfo {
                name: format!("beam {i}"),
                kind: BodyKind::Beam(i),
                half_extents: [2.0, 0.1, 0.1],
            });
            for k in 0..4 {
                body_list.push(BodyInfo {
                    name: format!("magnet {i}.{k}"),
                    kind: BodyKind::Magnet(i, k),
                    half_extents: [0.45, 0.1, 0.05],
                });
            }
        }
    }
    Layout {
        name: name.to_owned(),
        scenario_text: Some(format!("name = \"{name}\"\nduration = 1.0\n")),
        springs: 2 * modules.len(),
        modules,
        bodies: body_list,
        dt: Time::from_s(1e-4),
        duration: Time::from_s(1.0),
    }
}

/// The synthetic gap (m) of global magnet `g` at time `t`.
pub fn gap(t: f64, g: usize) -> f64 {
    0.008 + 0.001 * (2.0 * std::f64::consts::PI * 5.0 * t + g as f64).sin()
}

pub fn current(t: f64, g: usize) -> f64 {
    26.0 + g as f64 + 10.0 * t
}

/// Generates the samples of a run and keeps their buffers.
pub struct SampleGen {
    pub magnets: Vec<MagnetSample>,
    pub springs: Vec<Force>,
    pub bodies: Vec<BodyPose>,
    layout: Layout,
    /// (global magnet, time from which it is failed)
    pub failed_from: Vec<(usize, f64)>,
}

impl SampleGen {
    pub fn new(layout: &Layout) -> Self {
        let n = layout.magnet_count();
        Self {
            magnets: vec![
                MagnetSample {
                    gap: Gap::from_m(0.0),
                    current: Current::from_a(0.0),
                    voltage: Voltage::from_v(0.0),
                    force: Force::from_n(0.0),
                    command: Voltage::from_v(0.0),
                    health: MagnetHealth::Healthy,
                };
                n
            ],
            springs: vec![Force::ZERO; layout.springs],
            bodies: vec![BodyPose::IDENTITY; layout.bodies.len()],
            layout: layout.clone(),
            failed_from: Vec::new(),
        }
    }

    pub fn fill(&mut self, t: f64) {
        for (g, m) in self.magnets.iter_mut().enumerate() {
            let failed = self.failed_from.iter().any(|&(f, t0)| f == g && t >= t0);
            *m = MagnetSample {
                gap: Gap::from_m(gap(t, g)),
                current: Current::from_a(current(t, g)),
                voltage: Voltage::from_v(13.0 + (t * 7.0 + g as f64).cos()),
                force: Force::from_n(7000.0 + 100.0 * t),
                command: Voltage::from_v(13.5 + (t * 7.0 + g as f64).cos()),
                health: if failed {
                    MagnetHealth::Failed
                } else {
                    MagnetHealth::Healthy
                },
            };
        }
        for (k, s) in self.springs.iter_mut().enumerate() {
            *s = Force::from_n(1000.0 * k as f64 + t);
        }
        for (b, (pose, info)) in self.bodies.iter_mut().zip(&self.layout.bodies).enumerate() {
            *pose = match info.kind {
                BodyKind::Track => BodyPose {
                    translation: [0.0, 0.0, 0.3],
                    rotation: [0.0, 0.0, 0.0, 1.0],
                },
                _ => {
                    let pitch = 1e-4 * (t * 3.0).sin();
                    BodyPose {
                        translation: [b as f64, 0.0, 0.1 - 0.001 * (t * 5.0 + b as f64).sin()],
                        rotation: [0.0, (pitch / 2.0).sin(), 0.0, (pitch / 2.0).cos()],
                    }
                }
            };
        }
    }

    pub fn sample(&self, t: f64) -> Sample<'_> {
        Sample {
            time: Time::from_s(t),
            magnets: &self.magnets,
            spring_forces: &self.springs,
            bodies: &self.bodies,
        }
    }
}

/// Drive `recorder` through the trait: `steps` samples at `dt`, the events
/// emitted right after the first sample at or past their time.
pub fn drive(
    recorder: &mut dyn Recorder,
    layout: &Layout,
    steps: usize,
    dt: f64,
    events: &[Event],
    failed_from: &[(usize, f64)],
) {
    recorder.begin(layout).expect("begin");
    let mut gen = SampleGen::new(layout);
    gen.failed_from = failed_from.to_vec();
    let mut next_event = 0;
    for k in 0..steps {
        let t = k as f64 * dt;
        gen.fill(t);
        recorder.sample(&gen.sample(t)).expect("sample");
        while next_event < events.len() && events[next_event].time.s() <= t + 1e-12 {
            recorder.event(&events[next_event]).expect("event");
            next_event += 1;
        }
    }
}
