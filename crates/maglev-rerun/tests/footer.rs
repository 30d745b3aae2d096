//! The RRD footer (on by default, as in the SDK) and write failures of the
//! `.rrd` sink, checked with Rerun's own decoder.

mod common;

use common::*;
use maglev_rerun::{MultiRunRecording, RerunConfig, RerunError, RerunRecorder, Sink};
use maglev_sim::recorder::{Recorder, Side};

const DT: f64 = 1e-4;

#[test]
fn a_closed_recording_has_the_footer_by_default() {
    assert!(RerunConfig::default().rrd_footer);
    let dir = TempDir::new("footer");
    let rrd = dir.file("run.rrd");
    let layout = layout("footer", &[(0, Side::Left)], true);
    let mut recorder = RerunRecorder::open(&[Sink::rrd(&rrd)], RerunConfig::default()).unwrap();
    drive(&mut recorder, &layout, 2000, DT, &[], &[]);
    recorder.finish("done").unwrap();
    recorder.close().unwrap();
    let back = read_rrd(&rrd);
    assert!(back.has_footer(), "{:?}", back.footer_store_ids);
    // The blueprint store has its own manifest beside the recording's.
    assert!(
        back.footer_store_ids.len() >= 2,
        "{:?}",
        back.footer_store_ids
    );
    assert!(back.has("vehicle/bogie0/left/magnet1/gap"));
}

#[test]
fn the_footer_can_be_left_out() {
    let dir = TempDir::new("nofooter");
    let rrd = dir.file("run.rrd");
    let layout = layout("no footer", &[(0, Side::Left)], false);
    let cfg = RerunConfig {
        rrd_footer: false,
        ..RerunConfig::default()
    };
    let mut recorder = RerunRecorder::open(&[Sink::rrd(&rrd)], cfg).unwrap();
    drive(&mut recorder, &layout, 500, DT, &[], &[]);
    recorder.finish("done").unwrap();
    recorder.close().unwrap();
    let back = read_rrd(&rrd);
    assert!(!back.has_footer());
    assert!(back.footer_store_ids.is_empty());
    assert!(back.has("summary"), "still a readable recording");
}

/// A run cut short (no `finish`) still gets its footer, whether it is
/// closed or only dropped.
#[test]
fn an_unfinished_run_gets_the_footer() {
    let dir = TempDir::new("unfinished");
    let layout = layout("cut", &[(1, Side::Right)], true);
    for close in [true, false] {
        let rrd = dir.file(&format!("cut-{close}.rrd"));
        let mut recorder = RerunRecorder::open(&[Sink::rrd(&rrd)], RerunConfig::default()).unwrap();
        drive(&mut recorder, &layout, 700, DT, &[], &[]);
        if close {
            recorder.close().unwrap();
        } else {
            drop(recorder);
        }
        let back = read_rrd(&rrd);
        assert!(back.has_footer(), "close: {close}");
        let rows = back.f64_rows(
            "vehicle/bogie1/right/magnet1/gap",
            rerun::Scalars::descriptor_scalars().component,
        );
        assert_eq!(rows.len(), 70, "close: {close}: the buffered samples too");
    }
}

#[test]
fn a_multi_run_recording_has_the_footer() {
    let dir = TempDir::new("multi-footer");
    let rrd = dir.file("sweep.rrd");
    let sweep = MultiRunRecording::open(&[Sink::rrd(&rrd)], RerunConfig::default()).unwrap();
    let layout = layout("mode", &[(0, Side::Left)], true);
    for mode in [0, 9] {
        let mut rec = sweep.run(&format!("mode{mode:02}"));
        drive(&mut rec, &layout, 500, DT, &[], &[]);
        rec.finish("ok").unwrap();
        // Closing one run only flushes: the other runs still go to the file.
        rec.close().unwrap();
    }
    sweep.log_report("# Sweep\n").unwrap();
    sweep.close().unwrap();
    let back = read_rrd(&rrd);
    assert!(back.has_footer());
    assert!(back.has("mode00/summary") && back.has("mode09/summary"));
    assert!(back.has(maglev_rerun::REPORT));
}

/// A full device fails at once (the stream header is written when the file
/// is opened), naming the file and the reason.
#[test]
fn a_full_device_is_an_error_naming_the_file() {
    let full = std::path::Path::new("/dev/full");
    if !full.exists() {
        eprintln!("skipped: no /dev/full here");
        return;
    }
    let err = match RerunRecorder::open(&[Sink::rrd(full)], RerunConfig::default()) {
        Ok(_) => panic!("/dev/full accepted a recording"),
        Err(e) => e,
    };
    assert!(matches!(err, RerunError::RrdFile { .. }), "{err:?}");
    let text = err.to_string();
    assert!(text.contains("/dev/full"), "{text}");
    assert!(text.contains("No space left on device"), "{text}");
}

#[test]
fn an_uncreatable_file_is_an_error_naming_it() {
    let dir = TempDir::new("uncreatable");
    let not_a_dir = dir.file("plain");
    std::fs::write(&not_a_dir, "x").unwrap();
    let rrd = not_a_dir.join("run.rrd");
    let err = match RerunRecorder::open(&[Sink::rrd(&rrd)], RerunConfig::default()) {
        Ok(_) => panic!("a file under a file"),
        Err(e) => e,
    };
    let text = err.to_string();
    assert!(text.contains(&rrd.display().to_string()), "{text}");
    assert!(text.contains("Not a directory"), "{text}");
}
