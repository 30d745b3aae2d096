//! Every recording the program writes ends with the RRD footer (what
//! `rerun rrd verify` checks), read back with the rerun crate's own
//! decoder: `maglev run`, `maglev sweep` and `maglev certify`, and a run
//! or a sweep stopped by Ctrl-C. `--no-rrd-footer` leaves it out.

mod common;

use common::*;
use maglev_rerun::readback::read_rrd;
use std::path::Path;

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
    // A short run of the default scenario, recorded to `rrd`, with `extra`.
    let run_to = |rrd: &Path, extra: &[&str]| {
        let run = ["run", "scenarios/default.toml", "--duration", "0.3"];
        assert_ok(&maglev(&[&run[..], &["--rrd", arg(rrd)], extra].concat()));
    };
    let run = dir.path("run.rrd");
    run_to(&run, &[]);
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
        arg(&sweep),
    ]));
    assert_footer(&sweep);

    let certify = dir.path("certify.rrd");
    assert_ok(&maglev(&["certify", "--rrd", arg(&certify)]));
    assert_footer(&certify);

    // The switch leaves it out; the recording is as readable.
    let bare = dir.path("bare.rrd");
    run_to(&bare, &["--no-rrd-footer"]);
    let back = read_rrd(&bare).unwrap();
    assert!(!back.has_footer());
    assert!(back.has("summary"));
    // It only means something with a file.
    let out = maglev(&["run", "scenarios/default.toml", "--no-rrd-footer"]);
    assert_refused(&out);
}

/// Exit code 130 (SIGINT) and a word of it on stderr.
fn assert_interrupted(out: &std::process::Output) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted"), "{err}");
}

/// Ctrl-C stops a run and a sweep cleanly: exit code 130, no sweep report,
/// and the recording up to there is readable by Rerun's decoder and
/// finished with its footer.
#[test]
fn interrupted_recordings_have_the_footer() {
    let dir = Scratch::new("rrd-footer-interrupt");
    let run = dir.path("run.rrd");
    // 60 s of the 20-point vehicle, and 160 cases x 4 samples of it: far
    // longer than the waits.
    let out = interrupt(
        &[
            "run",
            "scenarios/vehicle-cruise.toml",
            "--duration",
            "60",
            "--rrd",
            arg(&run),
        ],
        &run,
        200_000,
    );
    assert_interrupted(&out);
    assert_footer(&run);

    let sweep = dir.path("sweep.rrd");
    let out = interrupt(
        &[
            "sweep",
            "scenarios/vehicle-fault-sweep.toml",
            "--monte-carlo",
            "3",
            "--rrd",
            arg(&sweep),
        ],
        &sweep,
        1_000_000,
    );
    assert_interrupted(&out);
    assert!(out.stdout.is_empty(), "no report on stdout");
    assert_footer(&sweep);
    let back = read_rrd(&sweep).unwrap();
    let cases = back.recording.keys().filter(|p| p.ends_with("/summary"));
    assert!(cases.count() >= 1, "at least one finished case");
}
