//! Reading a recording back with Rerun's own decoder: what the tests use
//! to check a saved `.rrd` (entity paths, rows per timeline, static
//! documents, blueprint strings, the RRD footer).
//!
//! Test support, not part of the recorder: it is compiled only with the
//! `test-support` feature, which this crate's and the program's
//! dev-dependencies turn on.
//!
//! ```no_run
//! let back = maglev_rerun::readback::read_rrd("run.rrd".as_ref())?;
//! assert!(back.has("vehicle/bogie0/left/magnet1/gap"));
//! # Ok::<(), String>(())
//! ```

use std::collections::BTreeMap;
use std::io::BufReader;
use std::path::Path;

use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};
use rerun::{ComponentIdentifier, StoreKind};

use crate::paths::SIM_TIME;

/// Everything read back from an `.rrd`.
#[derive(Default)]
pub struct Readback {
    /// Chunks of the recording store(s), by entity path.
    pub recording: BTreeMap<String, Vec<Chunk>>,
    /// Chunks of blueprint stores.
    pub blueprint: Vec<Chunk>,
    pub recording_store_ids: Vec<String>,
    /// The stores the RRD footer has a manifest for (as
    /// `recording_store_ids`), recording and blueprint stores alike; empty
    /// when the file has no footer (written without one, or cut short).
    pub footer_store_ids: Vec<String>,
}

fn path_key(chunk: &Chunk) -> String {
    chunk
        .entity_path()
        .to_string()
        .trim_start_matches('/')
        .to_owned()
}

impl Readback {
    /// Adds one decoded message (only data chunks are kept).
    pub fn push(&mut self, msg: LogMsg) -> Result<(), String> {
        if let LogMsg::ArrowMsg(store_id, arrow) = msg {
            let chunk = Chunk::from_arrow_msg(&arrow).map_err(|e| format!("chunk: {e}"))?;
            match store_id.kind() {
                StoreKind::Recording => {
                    let id = format!("{store_id:?}");
                    if !self.recording_store_ids.contains(&id) {
                        self.recording_store_ids.push(id);
                    }
                    self.recording
                        .entry(path_key(&chunk))
                        .or_default()
                        .push(chunk);
                }
                StoreKind::Blueprint => self.blueprint.push(chunk),
            }
        }
        Ok(())
    }

    /// Whether the file ends with an RRD footer with a manifest for every
    /// recording store (what `rerun rrd verify` asks of a file).
    pub fn has_footer(&self) -> bool {
        !self.footer_store_ids.is_empty()
            && self
                .recording_store_ids
                .iter()
                .all(|id| self.footer_store_ids.contains(id))
    }

    /// Whether the recording has data at `path` (no leading `/`).
    pub fn has(&self, path: &str) -> bool {
        self.recording.contains_key(path)
    }

    /// (time ns on sim_time, f64 values) of every row of `component` at `path`,
    /// sorted by time.
    pub fn f64_rows(&self, path: &str, component: ComponentIdentifier) -> Vec<(i64, Vec<f64>)> {
        let mut rows = Vec::new();
        for chunk in self.recording.get(path).map(Vec::as_slice).unwrap_or(&[]) {
            let Some(times) = chunk.timelines().get(&rerun::TimelineName::from(SIM_TIME)) else {
                continue;
            };
            let times = times.times_raw();
            for (i, values) in chunk.iter_slices::<f64>(component).enumerate() {
                rows.push((times[i], values.to_vec()));
            }
        }
        rows.sort_by_key(|r| r.0);
        rows
    }

    /// (time ns or None if static, strings) of every row of `component` at `path`.
    pub fn string_rows(
        &self,
        path: &str,
        component: ComponentIdentifier,
    ) -> Vec<(Option<i64>, Vec<String>)> {
        let mut rows = Vec::new();
        for chunk in self.recording.get(path).map(Vec::as_slice).unwrap_or(&[]) {
            let times = chunk
                .timelines()
                .get(&rerun::TimelineName::from(SIM_TIME))
                .map(|t| t.times_raw().to_vec());
            for (i, values) in chunk.iter_slices::<String>(component).enumerate() {
                rows.push((
                    times.as_ref().map(|t| t[i]),
                    values.iter().map(|s| s.as_str().to_owned()).collect(),
                ));
            }
        }
        rows
    }

    /// Number of temporal rows (over all chunks) at `path` that carry `component`.
    pub fn count_rows(&self, path: &str, component: ComponentIdentifier) -> usize {
        self.count(path, component, false)
    }

    /// Number of static rows at `path` that carry `component`.
    pub fn count_static(&self, path: &str, component: ComponentIdentifier) -> usize {
        self.count(path, component, true)
    }

    fn count(&self, path: &str, component: ComponentIdentifier, is_static: bool) -> usize {
        self.recording
            .get(path)
            .map(|chunks| {
                chunks
                    .iter()
                    .filter(|c| c.is_static() == is_static)
                    .map(|c| {
                        c.iter_component_indices(rerun::TimelineName::from(SIM_TIME), component)
                            .count()
                    })
                    .sum()
            })
            .unwrap_or(0)
    }

    /// Every string of `component` anywhere in the blueprint stores.
    pub fn blueprint_strings(&self, component: ComponentIdentifier) -> Vec<String> {
        let mut out = Vec::new();
        for chunk in &self.blueprint {
            for values in chunk.iter_slices::<String>(component) {
                out.extend(values.iter().map(|s| s.as_str().to_owned()));
            }
        }
        out
    }
}

/// Decodes a whole `.rrd` (finished or not) with Rerun's own decoder, the
/// footer's manifests too; the error names the file and what could not be
/// read.
pub fn read_rrd(path: &Path) -> Result<Readback, String> {
    let what = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let file = std::fs::File::open(path).map_err(|e| what(&e))?;
    let mut out = Readback::default();
    let mut messages = DecoderApp::decode_lazy(BufReader::new(file));
    for msg in messages.by_ref() {
        out.push(msg.map_err(|e| what(&e))?)?;
    }
    let manifests = messages.rrd_manifests().map_err(|e| what(&e))?;
    out.footer_store_ids = manifests
        .iter()
        .map(|m| format!("{:?}", m.store_id))
        .collect();
    Ok(out)
}

/// Nanoseconds of `t` seconds, as `TimeColumn::new_duration_secs` stores them.
pub fn ns(t: f64) -> i64 {
    (t * 1e9).round() as i64
}
