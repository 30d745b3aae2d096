//! `maglev sweep` and `maglev merge` as a batch scheduler would use them.

mod common;

use common::*;

/// Three shards merged give the unsharded report exactly (the same cases in
/// the same order with the same figures), whatever the thread count.
#[test]
fn sharded_and_unsharded_sweeps_merge_to_the_same_report() {
    let dir = Scratch::new("shards");
    let base = [
        "sweep",
        "scenarios/module-fault-sweep.toml",
        "--duration",
        "0.4",
        "--format",
        "csv",
    ];
    let whole = dir.path("whole.json");
    let out = maglev(&[&base[..], &["--out", arg(&whole), "-j", "2"]].concat());
    assert_ok(&out);
    let mut shards = Vec::new();
    for k in 0..3 {
        let path = dir.path(&format!("shard{k}.json"));
        let shard = format!("{k}/3");
        let out = maglev(
            &[
                &base[..],
                &["--shard", &shard, "--out", arg(&path), "-j", "1"],
            ]
            .concat(),
        );
        assert_ok(&out);
        // Not a terminal: progress comes as log lines, the last one complete.
        let cases = [6, 5, 5][k];
        let last = format!("progress shard={k}/3 done={cases}/{cases} ");
        assert!(stderr(&out).contains(&last), "{last}");
        shards.push(path);
    }
    // The fingerprint a batch script names the shard directory by is the
    // one in the reports.
    let out = maglev(&[&base[..], &["--print-fingerprint"]].concat());
    let printed = String::from_utf8(out.stdout).unwrap();
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&shards[1]).unwrap()).unwrap();
    assert_eq!(Some(printed.trim()), report["fingerprint"].as_str());
    let merged = dir.path("merged.json");
    // Shards in a scrambled order: merge sorts by case.
    let out = maglev(&[
        "merge",
        arg(&shards[2]),
        arg(&shards[0]),
        arg(&shards[1]),
        "--out",
        arg(&merged),
        "--format",
        "csv",
    ]);
    assert_ok(&out);
    assert_eq!(
        std::fs::read_to_string(&whole).unwrap(),
        std::fs::read_to_string(&merged).unwrap()
    );

    // What each shard brought, on standard error (stdout is the CSV).
    let stderr = stderr(&out);
    let rows: Vec<&str> = stderr.lines().filter(|l| l.contains("shard")).collect();
    assert_eq!(rows.len(), 4, "a header and one row per shard: {stderr}");
    assert!(rows[1].starts_with("0/3") && rows[3].starts_with("2/3"));
    // Shard files carry where and how long they ran; the merge does not.
    let shard_text = std::fs::read_to_string(&shards[0]).unwrap();
    assert!(shard_text.contains("\"elapsed_s\""));
    assert!(!std::fs::read_to_string(&merged)
        .unwrap()
        .contains("\"run\""));

    // A missing shard is refused, by name of the shard to rerun.
    let out = maglev(&["merge", arg(&shards[0]), arg(&shards[1])]);
    assert_eq!(
        assert_refused(&out).trim(),
        "error: incomplete: shard(s) 2 of 3 missing (5 cases); rerun them (--shard 2/3)"
    );
    // A whole sweep is not a shard.
    let out = maglev(&["merge", arg(&whole)]);
    assert!(assert_refused(&out).contains("not a shard"));
}

#[test]
fn bad_sweep_arguments_are_one_line_errors() {
    let out = maglev(&[
        "sweep",
        "scenarios/module-fault-sweep.toml",
        "--shard",
        "3/3",
    ]);
    let err = assert_refused(&out);
    assert!(err.contains("not K/N"), "{err}");
    let out = maglev(&[
        "sweep",
        "scenarios/module-fault-sweep.toml",
        "--module",
        "4",
    ]);
    assert_refused(&out);
    assert_eq!(
        stderr(&out).trim(),
        "error: --module 4: the scenario has 1 module(s), 0..0"
    );
    let out = maglev(&[
        "sweep",
        "scenarios/module-fault-sweep.toml",
        "--fault-time",
        "5",
    ]);
    let err = assert_refused(&out);
    assert!(err.contains("--fault-time 5 s"), "{err}");
}

/// A Monte Carlo sweep is reproducible from its seed and differs with it.
#[test]
fn monte_carlo_depends_on_the_seed_only() {
    let run = |seed: &str, jobs: &str| {
        let out = maglev(&[
            "sweep",
            "scenarios/module-fault-sweep.toml",
            "--modes",
            "1",
            "--duration",
            "0.3",
            "--monte-carlo",
            "2",
            "--seed",
            seed,
            "-j",
            jobs,
            "--format",
            "json",
        ]);
        assert_ok(&out);
        let v = json(&out);
        v["cases"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["max_gap_deviation_mm"].as_f64().unwrap())
            .collect::<Vec<_>>()
    };
    let a = run("7", "1");
    assert_eq!(a.len(), 3, "nominal + 2 samples");
    assert_eq!(a, run("7", "2"));
    let b = run("8", "1");
    assert_eq!(a[0], b[0], "sample 0 is the nominal plant");
    assert_ne!(a[1], b[1]);
}

/// `--rrd` puts every case in one recording, each under its own subtree,
/// with the verdict table at `report`; it only watches, so the report is the
/// same as without it.
#[test]
fn sweep_recording_has_one_subtree_per_mode() {
    use maglev_rerun::readback::{ns, read_rrd};
    use maglev_rerun::rerun::{Scalars, TextLog};

    let dir = Scratch::new("sweep-rrd");
    let rrd = dir.path("sweep.rrd");
    let base = [
        "sweep",
        "scenarios/module-fault-sweep.toml",
        "--modes",
        "0,3,9",
        "--duration",
        "0.3",
        "--format",
        "json",
    ];
    let plain = maglev(&base);
    let logged = maglev(&[&base[..], &["--rrd", arg(&rrd)]].concat());
    assert_ok(&logged);
    assert_eq!(plain.stdout, logged.stdout, "logging changes no figure");

    let back = read_rrd(&rrd).unwrap();
    assert_eq!(back.recording_store_ids.len(), 1, "one recording");
    for mode in ["mode00", "mode03", "mode09"] {
        // 0.3 s at the default 1 kHz trace rate: samples at 0, 1, .., 300 ms.
        let gap = format!("{mode}/vehicle/bogie0/left/magnet1/gap");
        let rows = back.f64_rows(&gap, Scalars::descriptor_scalars().component);
        assert!((300..=301).contains(&rows.len()), "{gap}: {}", rows.len());
        assert!(back.has(&format!("{mode}/summary")), "{mode}: summary");
    }
    assert!(
        !back.has("vehicle/bogie0/left/magnet1/gap"),
        "no run at the root"
    );
    // Mode 3 = actuators 1 and 2: their chopper faults at --fault-time 0.1 s.
    let faults: Vec<_> = back
        .string_rows("mode03/events", TextLog::descriptor_text().component)
        .into_iter()
        .filter(|(_, text)| text[0].starts_with("fault"))
        .collect();
    assert_eq!(faults.len(), 2, "{faults:?}");
    assert!(
        faults.iter().all(|(t, _)| *t == Some(ns(0.1))),
        "{faults:?}"
    );
    assert!(back.has(maglev_rerun::REPORT), "the verdict table");
    // The swept modes' analyses sit beside their traces, and only theirs.
    for mode in ["mode00", "mode03", "mode09"] {
        assert!(back.has(&format!("{mode}/analysis/certificate")), "{mode}");
    }
    assert!(
        !back.has("mode01/analysis/certificate"),
        "mode 1 was not swept"
    );
}

/// A renamed `--mode-kind` is refused with its successor's name; a list of
/// What a batch task needs: `--skip-done` leaves a shard whose finished
/// report of the same sweep is already at `--out` alone (a resubmitted or
/// retried task), and `--disagreement-ok` exits 0 once the report is
/// written even if cases disagree, so a retry policy sees only failures.
#[test]
fn a_batch_task_skips_a_finished_shard_and_writes_disagreements() {
    let dir = Scratch::new("skip-done");
    let out_path = dir.path("shard-0-of-1.json");
    // Mode 5's coil break at 330 V strikes the rail while its linear
    // certificate holds: a disagreement.
    let case = |udc: &'static str| {
        [
            "sweep",
            "scenarios/module-fault-sweep.toml",
            "--modes",
            "5",
            "--mode-kind",
            "magnet-open",
            "--udc",
            udc,
            "--duration",
            "0.6",
            "--format",
            "csv",
        ]
    };
    let batch = ["--shard", "0/1", "--out", arg(&out_path)];
    let sweep = |udc: &'static str| {
        maglev(
            &[
                &case(udc)[..],
                &batch,
                &["--skip-done", "--disagreement-ok"],
            ]
            .concat(),
        )
    };

    let out = sweep("330");
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(err.contains("progress shard=0/1 done=1/1"), "{err}");
    let first = std::fs::read_to_string(&out_path).unwrap();
    let report: serde_json::Value = serde_json::from_str(&first).unwrap();
    assert_eq!(report["cases"][0]["agree"], false, "{first}");
    assert_eq!(report["cases"][0]["dc_voltage"], 330.0, "{first}");
    // A shard of a sweep with its own voltages merges (its report reads
    // back: one key per field).
    let merged = maglev(&["merge", arg(&out_path), "--format", "csv"]);
    assert_eq!(
        merged.status.code(),
        Some(1),
        "merged, with the disagreement: {}",
        stderr(&merged)
    );

    // Done: not run again, the report untouched.
    let out = sweep("330");
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(err.contains("shard 0/1: already done in"), "{err}");
    assert!(!err.contains("progress"), "{err}");
    assert_eq!(std::fs::read_to_string(&out_path).unwrap(), first);

    // Another sweep's report (here: another voltage) is redone.
    let out = sweep("400");
    let err = stderr(&out);
    assert!(err.contains("progress shard=0/1 done=1/1"), "{err}");
    assert_ne!(std::fs::read_to_string(&out_path).unwrap(), first);

    // So is a file that is not a report.
    std::fs::write(&out_path, "{").unwrap();
    let out = sweep("330");
    let err = stderr(&out);
    assert!(err.contains("progress shard=0/1 done=1/1"), "{err}");
    let again: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out_path).unwrap()).unwrap();
    // The same cases (the run's host and time differ).
    assert_eq!(again["cases"], report["cases"]);

    // Without --disagreement-ok the same sweep exits 1.
    let out = maglev(&case("330"));
    assert_eq!(out.status.code(), Some(1));
    // --skip-done needs the file it would skip.
    let out = maglev(&["sweep", "scenarios/module-fault-sweep.toml", "--skip-done"]);
    assert_refused(&out);
}

/// kinds and voltages multiplies the cases.
#[test]
fn mode_kinds_and_voltages() {
    let out = maglev(&[
        "sweep",
        "scenarios/module-fault-sweep.toml",
        "--mode-kind",
        "chopper-off",
    ]);
    let err = assert_refused(&out);
    assert!(
        err.contains("--mode-kind chopper-off was renamed: use switch-open"),
        "{err}"
    );
    let out = maglev(&["sweep", "scenarios/module-fault-sweep.toml", "--udc", "-5"]);
    assert_refused(&out);
    let out = maglev(&[
        "sweep",
        "scenarios/module-fault-sweep.toml",
        "--modes",
        "5",
        "--mode-kind",
        "switch-open,magnet-open",
        "--udc",
        "330,400",
        "--duration",
        "0.6",
    ]);
    let text = stdout(&out);
    // Coil breaks of mode 5 strike the rail at 330 V, not at 400 V.
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(
        text.contains("Simulated outcome per mode, fault kind and DC-link voltage"),
        "{text}"
    );
    let row = text
        .lines()
        .find(|l| l.starts_with("mode 5 {1,3} "))
        .expect(&text);
    let cells: Vec<&str> = row
        .split("  ")
        .map(str::trim)
        .filter(|c| !c.is_empty())
        .collect();
    assert_eq!(
        cells,
        [
            "mode 5 {1,3}",
            "levitated",
            "rail strike (!)",
            "levitated",
            "levitated"
        ],
        "{text}"
    );
}

/// `--prove`: each mode case gets a proof verdict with its reason, the
/// proof decides the agreement, and the summary gives the coverage. Modes 0
/// (healthy: proven levitated) and 3 (no lift at end 1: proven lost) are the
/// quick ones.
#[test]
fn prove_gives_three_verdicts_and_the_coverage() {
    let out = maglev(&[
        "sweep",
        "scenarios/module-fault-sweep.toml",
        "--modes",
        "0,3",
        "--mode-kind",
        "magnet-open",
        "--prove",
        "--duration",
        "0.4",
    ]);
    let text = stdout(&out);
    assert_eq!(out.status.code(), Some(0), "{text}");
    assert!(
        text.contains(
            "Proof coverage (proven / proved cases): magnet open 2 of 2 (1 levitated, 1 lost)"
        ),
        "{text}"
    );
    assert!(text.contains("all lie on the rear half"), "{text}");
}

/// `--prove --robust`: one proof over the spread that encloses every drawn
/// sample stands for all of them: mode 3's loss holds for any masses.
#[test]
fn robust_proofs_stand_for_every_sample() {
    let out = maglev(&[
        "sweep",
        "scenarios/module-fault-sweep.toml",
        "--modes",
        "3",
        "--mode-kind",
        "magnet-open",
        "--prove",
        "--robust",
        "--monte-carlo",
        "3",
        "--duration",
        "0.4",
        "--format",
        "json",
    ]);
    assert_eq!(out.status.code(), Some(0));
    let report = json(&out);
    let cases = report["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 4, "the nominal plant and three samples");
    for c in cases {
        assert_eq!(c["proof"], "lost", "{c}");
        assert_ne!(c["outcome"], "levitated", "{c}");
    }
    let out = maglev(&["sweep", "scenarios/module-fault-sweep.toml", "--robust"]);
    assert_eq!(out.status.code(), Some(2), "--robust needs --prove");
}

/// A double-failure sweep's recording has the verdict matrix (one pixel
/// per pair of the 40 channels) and an index whose links name each case's
/// subtree, and the summary groups the pairs by where they sit.
#[test]
fn pair_sweep_logs_a_verdict_matrix_with_links() {
    use maglev_rerun::matrix::{INDEX, MATRIX};
    use maglev_rerun::readback::read_rrd;
    use maglev_rerun::rerun::{Image, TextDocument};

    let dir = Scratch::new("pairs-rrd");
    let rrd = dir.path("pairs.rrd");
    // Every 60th of the 780 pairs, 0.15 s each: 13 cases.
    let out = maglev(&[
        "sweep",
        "scenarios/vehicle-fault-sweep.toml",
        "--pairs",
        "magnet-open",
        "--shard",
        "0/60",
        "--duration",
        "0.15",
        "--rrd",
        arg(&rrd),
    ]);
    assert!(matches!(out.status.code(), Some(0 | 1)), "{}", stderr(&out));
    let stdout = stdout(&out);
    assert!(stdout.contains("Double failures by where the two channels sit"));
    assert!(stdout.contains("bogies far apart"));

    let back = read_rrd(&rrd).unwrap();
    assert_eq!(
        back.count_static(MATRIX, Image::descriptor_buffer().component),
        1
    );
    let index = back.string_rows(INDEX, TextDocument::descriptor_text().component);
    let text = &index[0].1[0];
    let links: Vec<&str> = text
        .lines()
        .filter_map(|l| l.split("](recording://").nth(1))
        .map(|l| l.trim_end_matches(')'))
        .collect();
    assert_eq!(links.len(), 13, "{text}");
    for prefix in links {
        assert!(
            back.has(&format!("{prefix}/summary")),
            "the link {prefix} names a case's subtree"
        );
    }
}
