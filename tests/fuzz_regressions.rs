//! The fuzzer's findings under `cargo test`: every input of the minimized
//! corpus (`fuzz/corpus/TARGET`) and every crash it found
//! (`fuzz/regressions/TARGET`) goes through the body of its fuzz target
//! (`fuzz/src/lib.rs`, included here so the code path is the same) and must
//! not panic (nor hang). Errors are fine.

#[allow(dead_code)]
#[path = "../fuzz/src/lib.rs"]
mod harness;

use std::path::{Path, PathBuf};

type Target = fn(&[u8]);

/// The files of `fuzz/DIR` (none when it does not exist).
fn inputs(dir: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz").join(dir);
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return Vec::new();
    };
    let mut files: Vec<PathBuf> = entries
        .map(|e| e.expect("a readable directory entry").path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    files
}

/// Runs `target` on `files`, and names every input that panicked.
fn check(target: Target, name: &str, files: &[PathBuf]) {
    let failed: Vec<String> = files
        .iter()
        .filter(|path| {
            let data = std::fs::read(path).expect("a readable input");
            std::panic::catch_unwind(|| target(&data)).is_err()
        })
        .map(|p| p.display().to_string())
        .collect();
    assert!(failed.is_empty(), "{name} panicked on {failed:#?}");
}

fn corpus_and_regressions(target: Target, name: &str) {
    let mut files = inputs(&format!("corpus/{name}"));
    files.extend(inputs(&format!("regressions/{name}")));
    check(target, name, &files);
}

#[test]
fn scenario_parse() {
    corpus_and_regressions(harness::scenario_parse, "scenario_parse");
}

#[test]
fn params_parse() {
    corpus_and_regressions(harness::params_parse, "params_parse");
}

#[test]
fn controller_parse() {
    corpus_and_regressions(harness::controller_parse, "controller_parse");
}

#[test]
fn scenario_resolve() {
    corpus_and_regressions(harness::scenario_resolve, "scenario_resolve");
}

/// A short run (2 ms of simulation) of every regression and corpus input of
/// `short_run`, of its seeds and of the shipped scenarios.
#[test]
fn short_run() {
    let mut files = inputs("regressions/short_run");
    files.extend(inputs("seeds/short_run"));
    files.extend(inputs("../scenarios"));
    files.extend(inputs("corpus/short_run"));
    check(harness::short_run, "short_run", &files);
}
