//! Every recording the program writes ends with the RRD footer (what
//! `rerun rrd verify` checks), read back with the rerun crate's own
//! decoder: `maglev run`, `maglev sweep` and `maglev certify`, and a run
//! or a sweep stopped by Ctrl-C. `--no-rrd-footer` leaves it out.

mod common;

use common::{maglev, Scratch};
use maglev_rerun::readback::read_rrd;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn assert_ok(out: &Output) {
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The footer is there, with a manifest for every store of the file.
fn assert_footer(rrd: &Path) {
    let back = read_rrd(rrd).unwrap();
    assert!(
        back.has_footer(),
        "{}: no RRD footer (manifests for {:?}, stores {:?})",
        rrd.display(),
        back.footer_store_ids,
        back.recording_store_ids
    );
}

#[test]
fn run_sweep_and_certify_recordings_have_the_footer() {
    let dir = Scratch::new("rrd-footer");
    let run = dir.path("run.rrd");
    assert_ok(&maglev(&[
        "run",
        "scenarios/default.toml",
        "--duration",
        "0.3",
        "--rrd",
        s(&run),
    ]));
    assert_footer(&run);

    let sweep = dir.path("sweep.rrd");
    assert_ok(&maglev(&[
        "sweep",
        "scenarios/module-fault-sweep.toml",
        "--modes",
        "0,9",
        "--duration",
        "0.2",
        "--rrd",
        s(&sweep),
    ]));
    assert_footer(&sweep);

    let certify = dir.path("certify.rrd");
    assert_ok(&maglev(&["certify", "--rrd", s(&certify)]));
    assert_footer(&certify);

    // The switch leaves it out; the recording is as readable.
    let bare = dir.path("bare.rrd");
    assert_ok(&maglev(&[
        "run",
        "scenarios/default.toml",
        "--duration",
        "0.3",
        "--rrd",
        s(&bare),
        "--no-rrd-footer",
    ]));
    let back = read_rrd(&bare).unwrap();
    assert!(!back.has_footer());
    assert!(back.has("summary"));
    // It only means something with a file.
    let out = maglev(&["run", "scenarios/default.toml", "--no-rrd-footer"]);
    assert_eq!(out.status.code(), Some(2));
}

/// Starts `maglev ARGS`, waits until `rrd` holds `bytes`, sends SIGINT and
/// returns what the program did.
fn interrupt(args: &[&str], rrd: &Path, bytes: u64) -> Output {
    let child = Command::new(env!("CARGO_BIN_EXE_maglev"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while std::fs::metadata(rrd).map_or(0, |m| m.len()) < bytes {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no traces written"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    child.wait_with_output().unwrap()
}

/// Ctrl-C stops a run and a sweep cleanly: exit code 130, and the
/// recording up to there is finished with its footer.
#[test]
fn interrupted_recordings_have_the_footer() {
    let dir = Scratch::new("rrd-footer-interrupt");
    let run = dir.path("run.rrd");
    // 60 s of the 20-point vehicle: far longer than the wait.
    let out = interrupt(
        &[
            "run",
            "scenarios/vehicle-cruise.toml",
            "--duration",
            "60",
            "--rrd",
            s(&run),
        ],
        &run,
        200_000,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("interrupted"), "{stderr}");
    assert_footer(&run);

    let sweep = dir.path("sweep.rrd");
    let out = interrupt(
        &[
            "sweep",
            "scenarios/vehicle-fault-sweep.toml",
            "--monte-carlo",
            "3",
            "--rrd",
            s(&sweep),
        ],
        &sweep,
        1_000_000,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert_footer(&sweep);
    let back = read_rrd(&sweep).unwrap();
    assert!(back.recording.keys().any(|p| p.ends_with("/summary")));
}
