//! The progress log of a sweep on a batch scheduler: a line when it starts
//! and one when the last case finishes, whatever the interval, so that a
//! log always shows where a shard got to.

mod common;

use common::mode_result;
use maglev_control::chopper::FaultKind;
use maglev_control::FaultMode;
use maglev_sweep::progress::{start_line, Progress, ProgressLog};
use std::sync::Mutex;
use std::time::Duration;

/// With an interval longer than the run, only the first and the last line
/// are written, in that order.
#[test]
fn the_log_opens_and_closes_the_run() {
    let lines = Mutex::new(Vec::new());
    let log = ProgressLog::new(
        Progress::new(2, None),
        Duration::from_secs(3600),
        |l: &str| lines.lock().unwrap().push(l.to_owned()),
    );
    for i in 0..2 {
        log.record(&mode_result(
            i,
            FaultMode::HEALTHY,
            FaultKind::SwitchOpen,
            330.0,
        ));
    }
    let lines = lines.into_inner().unwrap();
    assert_eq!(lines.len(), 2, "{lines:?}");
    assert!(lines[0].starts_with("progress done=0/2 levitated=0"));
    assert!(lines[1].starts_with("progress done=2/2 levitated=2 down=0 disagree=0"));
}

/// The opening line names the sweep as a batch script greps it.
#[test]
fn the_start_line_names_the_sweep_and_the_shard() {
    assert_eq!(
        start_line(
            "s.toml",
            "f00d",
            (3, 12),
            Some("1/4".parse().unwrap()),
            8,
            "node1"
        ),
        "sweep s.toml fingerprint=f00d cases=3/12 shard=1/4 threads=8 host=node1"
    );
}
