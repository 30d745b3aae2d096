//! Output files under I/O faults: a full device, a directory that cannot
//! be written, an output that names an input, a write cut short by the
//! file-size limit. Each is one line on stderr naming the path and the
//! reason, exit code 2, no panic, and never a truncated file where a
//! complete one was.

mod common;

use common::*;
use std::path::Path;
use std::process::{Command, Output, Stdio};

/// Exit code 2, no panic, and `error: ...` lines that contain every one of
/// `words` (one line says it all, except that a run stopped by a failed
/// output also says how far it got).
fn assert_io_error(out: &Output, words: &[&str]) {
    let err = assert_refused(out);
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("error: ")).collect();
    assert!(!lines.is_empty(), "no error line: {err}");
    for w in words {
        assert!(lines.iter().any(|l| l.contains(w)), "`{w}` not in: {err}");
    }
}

/// The files of a directory, sorted.
fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

const RUN: [&str; 4] = ["run", "scenarios/default.toml", "--duration", "0.05"];
const SWEEP: [&str; 6] = [
    "sweep",
    "scenarios/module-fault-sweep.toml",
    "--modes",
    "0",
    "--duration",
    "0.2",
];

fn has_dev_full() -> bool {
    let there = Path::new("/dev/full").exists();
    if !there {
        eprintln!("skipped: no /dev/full here");
    }
    there
}

#[test]
fn a_full_device_is_an_error_for_every_kind_of_output() {
    if !has_dev_full() {
        return;
    }
    // The CSV trace: the failing write stops the run.
    let out = maglev(&[&RUN[..], &["--csv", "/dev/full"]].concat());
    assert_io_error(&out, &["/dev/full", "No space left on device"]);
    // The recording: its header is written when it is opened.
    let out = maglev(&[&RUN[..], &["--rrd", "/dev/full"]].concat());
    assert_io_error(
        &out,
        &["recording file /dev/full", "No space left on device"],
    );
    // A report.
    let out = maglev(&[&SWEEP[..], &["--out", "/dev/full"]].concat());
    assert_io_error(&out, &["cannot write /dev/full", "No space left on device"]);
    assert!(Path::new("/dev/full").exists(), "the device stays");
    // Standard output.
    let out = Command::new(env!("CARGO_BIN_EXE_maglev"))
        .arg("modes")
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(std::fs::File::create("/dev/full").unwrap())
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    assert_io_error(&out, &["cannot write to stdout", "No space left on device"]);
}

#[test]
fn an_unwritable_directory_is_an_error_and_leaves_nothing() {
    let dir = Scratch::new("io-unwritable");
    // A file where a directory should be: fails for root too.
    let plain = dir.path("somefile");
    std::fs::write(&plain, "x").unwrap();
    let csv = plain.join("out.csv");
    let out = maglev(&[&RUN[..], &["--csv", arg(&csv)]].concat());
    assert_io_error(&out, &[arg(&csv), "Not a directory"]);
    let json = plain.join("out.json");
    let out = maglev(&[&SWEEP[..], &["--out", arg(&json)]].concat());
    assert_io_error(&out, &[arg(&json), "Not a directory"]);
    let rrd = plain.join("out.rrd");
    let out = maglev(&["certify", "--rrd", arg(&rrd)]);
    assert_io_error(&out, &[arg(&rrd), "Not a directory"]);
    assert_eq!(std::fs::read(&plain).unwrap(), b"x");

    // A read-only directory (permission bits do not stop root).
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        let ro = dir.path("ro");
        std::fs::create_dir(&ro).unwrap();
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
        let root = std::fs::write(ro.join("probe"), "").is_ok();
        let csv = ro.join("out.csv");
        let out = maglev(&[&RUN[..], &["--csv", arg(&csv)]].concat());
        std::fs::remove_file(ro.join("probe")).ok();
        if root {
            eprintln!("skipped the read-only directory assertion: running as root");
        } else {
            assert_io_error(&out, &[arg(&csv), "Permission denied"]);
            assert!(entries(&ro).is_empty(), "{:?}", entries(&ro));
        }
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
}

/// A scratch copy of the default scenario and its parameter file, so that
/// a broken check could only overwrite copies.
fn scratch_scenario(dir: &Scratch) -> (String, String) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let params = std::fs::read_to_string(root.join("assets/params/cms3-module.toml")).unwrap();
    let params = dir.write("cms3-module.toml", &params);
    let text = std::fs::read_to_string(root.join("scenarios/default.toml"))
        .unwrap()
        .replace("../assets/params/cms3-module.toml", "cms3-module.toml");
    (dir.write("scenario.toml", &text), params)
}

#[test]
fn an_output_naming_an_input_is_refused() {
    let dir = Scratch::new("io-same");
    let (scenario, params) = scratch_scenario(&dir);
    let before = std::fs::read(&scenario).unwrap();
    let dotted = dir.dir().join(".").join("scenario.toml");
    for (flag, path) in [
        ("--csv", scenario.as_str()),
        ("--csv", arg(&dotted)),
        ("--rrd", scenario.as_str()),
        ("--csv", params.as_str()),
    ] {
        let out = maglev(&["run", &scenario, "--duration", "0.05", flag, path]);
        assert_io_error(&out, &[flag, "is also an input", "refusing to overwrite"]);
    }
    let out = maglev(&["sweep", &scenario, "--modes", "0", "--out", &scenario]);
    assert_io_error(&out, &["--out", "is also an input, the scenario"]);
    let out = maglev(&["certify", "--params", &params, "--rrd", &params]);
    assert_io_error(&out, &["--rrd", "is also an input, --params"]);
    let out = maglev(&["synthesize", "--params", &params, "--out", &params]);
    assert_io_error(&out, &["--out", "is also an input, --params"]);
    // Two outputs in one file.
    let both = dir.path("both");
    let out = maglev(&[&RUN[..], &["--csv", arg(&both), "--rrd", arg(&both)]].concat());
    assert_io_error(&out, &["--rrd", "is also the output of --csv"]);
    assert!(!both.exists());
    assert_eq!(std::fs::read(&scenario).unwrap(), before, "untouched");
    // Merge: the output may not be a shard.
    let shard = dir.path("s0.json");
    let out = maglev(&[
        "sweep",
        "scenarios/module-fault-sweep.toml",
        "--modes",
        "0,1",
        "--duration",
        "0.2",
        "--shard",
        "0/2",
        "--out",
        arg(&shard),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let shard_text = std::fs::read(&shard).unwrap();
    let out = maglev(&["merge", arg(&shard), "--out", arg(&shard)]);
    assert_io_error(&out, &["--out", "is also an input, a shard"]);
    assert_eq!(std::fs::read(&shard).unwrap(), shard_text);
}

/// `maglev ARGS` with the file-size limit at `blocks` (the shell's unit)
/// and SIGXFSZ ignored, so a write past it fails with EFBIG (`File too
/// large`) instead of killing the process.
fn maglev_limited(blocks: u32, args: &[&str]) -> Output {
    let script = format!("trap '' XFSZ; ulimit -f {blocks} && exec \"$0\" \"$@\"",);
    Command::new("sh")
        .arg("-c")
        .arg(script)
        .arg(env!("CARGO_BIN_EXE_maglev"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

/// A write that fails part-way (the file-size limit) leaves the old,
/// complete file as it was and no temporary file, and says why.
#[test]
fn a_failed_write_never_leaves_a_truncated_file() {
    let dir = Scratch::new("io-truncate");
    let sweep = [
        "sweep",
        "scenarios/module-fault-sweep.toml",
        "--modes",
        "0,1,2,3",
        "--duration",
        "0.2",
    ];
    // The complete report, well over the limit below (1 block: at most
    // 1 KiB whatever the shell's unit).
    let report = dir.path("report.json");
    let out = maglev(&[&sweep[..], &["--out", arg(&report)]].concat());
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let complete = std::fs::read(&report).unwrap();
    assert!(complete.len() > 2048, "{} bytes", complete.len());
    serde_json::from_slice::<serde_json::Value>(&complete).expect("complete JSON");

    let out = maglev_limited(1, &[&sweep[..], &["--out", arg(&report)]].concat());
    assert_io_error(&out, &[arg(&report), "File too large"]);
    assert_eq!(std::fs::read(&report).unwrap(), complete, "the old report");
    assert_eq!(entries(dir.dir()), ["report.json"], "no temporary left");

    // The CSV trace: the same, as the run stops on the failed row.
    let csv = dir.path("trace.csv");
    std::fs::write(&csv, "old,complete\n").unwrap();
    let out = maglev_limited(1, &["run", "scenarios/default.toml", "--csv", arg(&csv)]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("File too large"), "{err}");
    assert!(err.contains(arg(&csv)), "{err}");
    assert_eq!(std::fs::read(&csv).unwrap(), b"old,complete\n");
    assert_eq!(entries(dir.dir()), ["report.json", "trace.csv"]);

    // The recording is streamed: it holds what was written and says that
    // the footer is missing.
    let rrd = dir.path("run.rrd");
    let out = maglev_limited(20, &["run", "scenarios/default.toml", "--rrd", arg(&rrd)]);
    assert_io_error(
        &out,
        &[arg(&rrd), "File too large", "without an RRD footer"],
    );
}
