//! The recorder driven through the `Recorder` trait into `.rrd` files, read
//! back with Rerun's own decoder.

mod common;

use maglev_model::units::Time;
use std::time::{Duration, Instant};

use common::*;
use maglev_rerun::{MultiRunRecording, Quantity, RerunConfig, RerunRecorder, RunPaths, Sink};
use maglev_sim::recorder::{Event, EventKind, EventLevel, Recorder, Side};
use rerun::external::re_sdk_types::blueprint::archetypes::ViewBlueprint;
use rerun::{Boxes3D, Scalars, SeriesLines, TextDocument, TextLog};

const DT: f64 = 1e-4;

fn fault_event(t: f64, module: usize, magnet: usize) -> Event {
    Event {
        time: Time::from_s(t),
        kind: EventKind::Fault,
        level: EventLevel::Error,
        module: Some(module),
        magnet: Some(magnet),
        message: format!("chopper {} open circuit", magnet + 1),
    }
}

fn scalar_id() -> rerun::ComponentIdentifier {
    Scalars::descriptor_scalars().component
}

/// Steps k = 0..steps at DT kept by a decimation to `interval`: the samples
/// whose time reaches the next multiple of the interval.
fn expected_kept(steps: usize, interval: f64) -> Vec<f64> {
    let per = (interval / DT).round() as usize;
    (0..steps)
        .filter(|k| k % per == 0)
        .map(|k| k as f64 * DT)
        .collect()
}

#[test]
fn one_module_round_trip() {
    let dir = TempDir::new("one");
    let rrd = dir.file("one.rrd");
    let layout = layout("one module", &[(0, Side::Left)], true);
    let mut recorder = RerunRecorder::open(&[Sink::rrd(&rrd)], RerunConfig::default()).unwrap();
    assert_eq!(recorder.sample_interval(), Some(1e-3));

    let steps = 5000; // 0.5 s at 10 kHz, decimated by the recorder to 1 kHz
    let events = [
        fault_event(0.25, 0, 1),
        Event {
            time: Time::from_s(0.4),
            kind: EventKind::SkidContact,
            level: EventLevel::Warn,
            module: Some(0),
            magnet: None,
            message: "module on skids".into(),
        },
    ];
    // Global magnet 1 (magnet2) is failed from the fault on.
    drive(&mut recorder, &layout, steps, DT, &events, &[(1, 0.25)]);
    recorder.finish("levitated: no\nlanded at 0.40 s").unwrap();
    drop(recorder);

    let back = read_rrd(&rrd);
    assert_eq!(back.recording_store_ids.len(), 1, "one recording store");
    let paths = RunPaths::new("");
    let module = &layout.modules[0];
    let expected = expected_kept(steps, 1e-3);
    assert_eq!(expected.len(), 500);

    for k in 0..4 {
        for q in Quantity::ALL {
            let p = paths.magnet(module, k, q);
            assert_eq!(
                p,
                format!("vehicle/bogie0/left/magnet{}/{}", k + 1, q.as_str())
            );
            assert!(back.has(&p), "missing {p}");
            let rows = back.f64_rows(&p, scalar_id());
            assert_eq!(rows.len(), expected.len(), "{p}: rows");
            for (row, &t) in rows.iter().zip(&expected) {
                assert!((row.0 - ns(t)).abs() <= 1, "{p}: time {} vs {t}", row.0);
                assert_eq!(row.1.len(), 1);
            }
            if q == Quantity::Gap {
                for (row, &t) in rows.iter().zip(&expected) {
                    let want = gap(t, k) * 1e3;
                    assert!(
                        (row.1[0] - want).abs() < 1e-9,
                        "{p} at {t}: {} vs {want}",
                        row.1[0]
                    );
                }
            }
            if q == Quantity::Current {
                assert!((rows[100].1[0] - current(expected[100], k)).abs() < 1e-12);
            }
            // Static style: name with unit.
            let names = back.string_rows(&p, SeriesLines::descriptor_names().component);
            assert_eq!(names.len(), 1, "{p}: one static name");
            assert_eq!(names[0].0, None, "{p}: the style is static");
            assert_eq!(
                names[0].1,
                vec![format!("b0 left m{} {} [{}]", k + 1, q.as_str(), q.unit())]
            );
        }
    }
    for s in 0..2 {
        let p = paths.spring(s);
        assert_eq!(p, format!("vehicle/springs/spring{}", s + 1));
        let rows = back.f64_rows(&p, scalar_id());
        assert_eq!(rows.len(), expected.len());
        assert!((rows[3].1[0] - (1000.0 * s as f64 + expected[3])).abs() < 1e-9);
        let names = back.string_rows(&p, SeriesLines::descriptor_names().component);
        assert_eq!(names[0].1, vec![format!("spring {} force [N]", s + 1)]);
    }

    // The fault as a text-log entry at t = 0.25 s on sim_time, both in the run's
    // event log and the module's.
    for p in ["events", "vehicle/bogie0/left/events"] {
        let texts = back.string_rows(p, TextLog::descriptor_text().component);
        let levels = back.string_rows(p, TextLog::descriptor_level().component);
        assert_eq!(texts.len(), 2, "{p}: two events");
        let (t_fault, fault) = texts
            .iter()
            .find(|(_, s)| s[0].starts_with("fault"))
            .unwrap();
        assert_eq!(*t_fault, Some(ns(0.25)), "{p}: fault time");
        assert_eq!(
            fault[0],
            "fault: bogie0 left magnet 2: chopper 2 open circuit"
        );
        let (t_lvl, lvl) = levels.iter().find(|(t, _)| *t == Some(ns(0.25))).unwrap();
        assert_eq!(*t_lvl, Some(ns(0.25)));
        assert_eq!(lvl[0], "ERROR");
        assert!(levels
            .iter()
            .any(|(t, l)| *t == Some(ns(0.4)) && l[0] == "WARN"));
    }
    // Markers on the gap plot: at the fault, the gap of magnet2; at the skid
    // contact, the module's mean gap.
    let markers = back.f64_rows("vehicle/bogie0/left/gap_markers", scalar_id());
    assert_eq!(markers.len(), 2);
    assert_eq!(markers[0].0, ns(0.25));
    assert!((markers[0].1[0] - gap(0.25, 1) * 1e3).abs() < 1e-9);
    assert_eq!(markers[1].0, ns(0.4));
    let mean: f64 = (0..4).map(|g| gap(0.4, g)).sum::<f64>() / 4.0 * 1e3;
    assert!((markers[1].1[0] - mean).abs() < 1e-9);

    // 3D: every body is a box of its group's Boxes3D (beam and magnets of a
    // module in one entity); moving groups get a pose row per kept sample,
    // the static track one; magnet2 turns from green to red at the fault.
    let groups = paths.body_groups(&layout);
    let group_paths: Vec<&str> = groups.iter().map(|(p, _)| p.as_str()).collect();
    assert_eq!(
        group_paths,
        ["world/track", "world/car_body", "world/bogie0/left"]
    );
    assert_eq!(groups[2].1, vec![2, 3, 4, 5, 6], "beam then magnets 1..4");
    let half = Boxes3D::descriptor_half_sizes().component;
    let centers = Boxes3D::descriptor_centers().component;
    for (p, members) in &groups {
        assert_eq!(back.count_static(p, half), 1, "{p}: static boxes");
        assert_eq!(back.count_rows(p, half), 0, "{p}: sizes not temporal");
        let sizes = back.recording[p.as_str()]
            .iter()
            .filter(|c| c.is_static())
            .flat_map(|c| {
                c.iter_slices::<[f32; 3]>(half)
                    .map(|v| v.len())
                    .collect::<Vec<_>>()
            })
            .collect::<Vec<_>>();
        assert_eq!(sizes, vec![members.len()], "{p}: one box per body");
    }
    assert_eq!(back.count_rows("world/track", centers), 1);
    assert_eq!(back.count_rows("world/car_body", centers), expected.len());
    assert_eq!(
        back.count_rows("world/bogie0/left", centers),
        expected.len()
    );
    let module = &back.recording["world/bogie0/left"];
    let colors = module
        .iter()
        .flat_map(|c| {
            let times = c
                .timelines()
                .get(&rerun::TimelineName::from("sim_time"))
                .map(|t| t.times_raw().to_vec())
                .unwrap_or_default();
            c.iter_slices::<u32>(Boxes3D::descriptor_colors().component)
                .enumerate()
                .map(move |(i, v)| (times[i], v.to_vec()))
                .collect::<Vec<_>>()
        })
        .collect::<Vec<_>>();
    let gray = u32::from_be_bytes([110, 110, 120, 255]);
    let green = u32::from_be_bytes([40, 190, 70, 255]);
    let red = u32::from_be_bytes([225, 35, 35, 255]);
    assert_eq!(
        colors,
        vec![
            (0, vec![gray, green, green, green, green]),
            (ns(0.25), vec![gray, green, red, green, green]),
        ]
    );
    // The drawn magnet1 (instance 1, body 3) at t = 0 is lowered by 19 × its
    // gap (Z up, scale 20).
    let first_row: Vec<[f32; 3]> = module
        .iter()
        .filter(|c| !c.is_static())
        .flat_map(|c| {
            c.iter_slices::<[f32; 3]>(centers)
                .map(|v| v.to_vec())
                .collect::<Vec<_>>()
        })
        .find(|row| !row.is_empty())
        .unwrap();
    assert_eq!(first_row.len(), 5);
    let true_z = 0.1 - 0.001 * (3.0f64).sin();
    let drawn = first_row[1][2] as f64;
    assert!(
        (drawn - (true_z - 19.0 * gap(0.0, 0))).abs() < 1e-6,
        "{drawn}"
    );
    assert_eq!(first_row[1][0], 3.0, "x is not exaggerated");

    // Documents.
    let scenario = back.string_rows("scenario", TextDocument::descriptor_text().component);
    assert!(scenario[0].1[0].contains("name = \"one module\""));
    assert!(scenario[0].1[0].contains("```toml"));
    let summary = back.string_rows("summary", TextDocument::descriptor_text().component);
    assert!(summary[0].1[0].contains("landed at 0.40 s"));

    // The blueprint: one gap plot for the module, the 3D view, the event log.
    let names = back.blueprint_strings(ViewBlueprint::descriptor_display_name().component);
    assert!(
        names.iter().any(|n| n == "bogie0 left gaps [mm]"),
        "{names:?}"
    );
    assert!(names.iter().any(|n| n == "currents [A]"), "{names:?}");
    assert!(names.iter().any(|n| n == "events"), "{names:?}");
    assert!(names.iter().any(|n| n.starts_with("3D")), "{names:?}");
    let classes = back.blueprint_strings(ViewBlueprint::descriptor_class_identifier().component);
    assert!(classes.iter().any(|c| c == "TimeSeries"));
    assert!(classes.iter().any(|c| c == "3D"));
    assert!(classes.iter().any(|c| c == "TextLog"));
}

#[test]
fn two_modules_at_500_hz() {
    let dir = TempDir::new("two");
    let rrd = dir.file("two.rrd");
    let layout = layout("two modules", &[(0, Side::Left), (0, Side::Right)], false);
    let cfg = RerunConfig {
        trace_rate_hz: Some(500.0),
        batch_samples: 37, // not a divisor of the count: the tail is sent at finish
        ..RerunConfig::default()
    };
    let mut recorder = RerunRecorder::open(&[Sink::rrd(&rrd)], cfg).unwrap();
    let steps = 2000; // 0.2 s
    let events = [fault_event(0.1, 1, 2)];
    drive(&mut recorder, &layout, steps, DT, &events, &[]);
    recorder.finish("# Summary\n\nall good").unwrap();
    drop(recorder);

    let back = read_rrd(&rrd);
    let expected = expected_kept(steps, 2e-3);
    assert_eq!(expected.len(), 100);
    let paths = RunPaths::new("");
    for (i, module) in layout.modules.iter().enumerate() {
        for k in 0..4 {
            let p = paths.magnet(module, k, Quantity::Gap);
            let rows = back.f64_rows(&p, scalar_id());
            assert_eq!(rows.len(), expected.len(), "{p}");
            let g = 4 * i + k;
            let t = expected[57];
            assert!((rows[57].1[0] - gap(t, g) * 1e3).abs() < 1e-9);
        }
    }
    assert!(back.has("vehicle/bogie0/right/magnet3/command"));
    let markers = back.f64_rows("vehicle/bogie0/right/gap_markers", scalar_id());
    assert_eq!(markers.len(), 1);
    assert_eq!(markers[0].0, ns(0.1));
    assert!((markers[0].1[0] - gap(0.1, 6) * 1e3).abs() < 1e-9);
    assert!(back
        .f64_rows("vehicle/bogie0/left/gap_markers", scalar_id())
        .is_empty());
    let texts = back.string_rows(
        "vehicle/bogie0/right/events",
        TextLog::descriptor_text().component,
    );
    assert_eq!(texts.len(), 1);
    assert_eq!(texts[0].0, Some(ns(0.1)));
    assert!(!back.has("world/track"), "no bodies, no 3D");
    // A summary already in markdown is kept as is.
    let summary = back.string_rows("summary", TextDocument::descriptor_text().component);
    assert_eq!(summary[0].1[0], "# Summary\n\nall good");

    let names = back.blueprint_strings(ViewBlueprint::descriptor_display_name().component);
    assert!(
        names.iter().any(|n| n == "bogie0 left gaps [mm]"),
        "{names:?}"
    );
    assert!(
        names.iter().any(|n| n == "bogie0 right gaps [mm]"),
        "{names:?}"
    );
    let gap_plots = names.iter().filter(|n| n.ends_with("gaps [mm]")).count();
    assert_eq!(gap_plots, 2);
    assert!(
        !names.iter().any(|n| n.starts_with("3D")),
        "no 3D view without bodies"
    );
}

#[test]
fn every_sample_when_no_trace_rate() {
    let dir = TempDir::new("all");
    let rrd = dir.file("all.rrd");
    let layout = layout("all", &[(2, Side::Right)], false);
    let cfg = RerunConfig {
        trace_rate_hz: None,
        blueprint: false,
        rrd_footer: true, // the footer variant decodes too
        ..RerunConfig::default()
    };
    let mut recorder = RerunRecorder::open(&[Sink::rrd(&rrd)], cfg).unwrap();
    assert_eq!(recorder.sample_interval(), None);
    drive(&mut recorder, &layout, 250, DT, &[], &[]);
    recorder.finish("done").unwrap();
    drop(recorder);
    let back = read_rrd(&rrd);
    let rows = back.f64_rows("vehicle/bogie2/right/magnet4/gap", scalar_id());
    assert_eq!(rows.len(), 250);
    assert!(back.blueprint.is_empty(), "blueprint disabled");
}

#[test]
fn several_runs_in_one_recording() {
    let dir = TempDir::new("multi");
    let rrd = dir.file("sweep.rrd");
    let sweep = MultiRunRecording::open(&[Sink::rrd(&rrd)], RerunConfig::default()).unwrap();
    let layout = layout("mode", &[(0, Side::Left)], true);
    for (mode, failed) in [(0usize, None), (9, Some(0usize))] {
        let mut rec = sweep.run(&format!("modes/mode{mode:02}"));
        assert_eq!(rec.paths().prefix(), format!("modes/mode{mode:02}"));
        let events: Vec<Event> = failed.iter().map(|&m| fault_event(0.05, 0, m)).collect();
        let fails: Vec<(usize, f64)> = failed.iter().map(|&m| (m, 0.05)).collect();
        drive(&mut rec, &layout, 1000, DT, &events, &fails);
        rec.finish(&format!("mode {mode}")).unwrap();
    }
    sweep
        .log_report("# Sweep\n\n| mode | verdict |\n|---|---|\n| 0 | yes |\n")
        .unwrap();
    sweep.flush().unwrap();
    drop(sweep);

    let back = read_rrd(&rrd);
    assert_eq!(
        back.recording_store_ids.len(),
        1,
        "one recording for all runs"
    );
    for prefix in ["modes/mode00", "modes/mode09"] {
        let p = format!("{prefix}/vehicle/bogie0/left/magnet1/gap");
        assert_eq!(back.f64_rows(&p, scalar_id()).len(), 100, "{p}");
        assert!(back.has(&format!("{prefix}/world/bogie0/left")));
        assert!(back.has(&format!("{prefix}/summary")));
    }
    assert!(back
        .f64_rows("modes/mode00/vehicle/bogie0/left/gap_markers", scalar_id())
        .is_empty());
    assert_eq!(
        back.f64_rows("modes/mode09/vehicle/bogie0/left/gap_markers", scalar_id())[0].0,
        ns(0.05)
    );
    assert!(
        !back.has("vehicle/bogie0/left/magnet1/gap"),
        "nothing at the root"
    );
    assert!(back.has(maglev_rerun::REPORT), "the report document");
    let names = back.blueprint_strings(ViewBlueprint::descriptor_display_name().component);
    assert!(
        names.iter().any(|n| n == "modes/mode00 (mode) gaps [mm]"),
        "{names:?}"
    );
    assert!(
        names.iter().any(|n| n == "modes/mode09 (mode) gaps [mm]"),
        "{names:?}"
    );
    assert!(
        names
            .iter()
            .any(|n| n == "modes/mode09: bogie0 left gaps [mm]"),
        "{names:?}"
    );
    assert!(names.iter().any(|n| n == "report"), "{names:?}");
}

#[test]
fn unfinished_rrd_is_readable() {
    let dir = TempDir::new("interrupted");
    let rrd = dir.file("interrupted.rrd");
    let layout = layout("interrupted", &[(0, Side::Left)], true);
    let cfg = RerunConfig {
        batch_samples: 100,
        ..RerunConfig::default()
    };
    let mut recorder = RerunRecorder::open(&[Sink::rrd(&rrd)], cfg).unwrap();
    // 0.35 s: 350 kept samples, of which 300 in full batches.
    drive(
        &mut recorder,
        &layout,
        3500,
        DT,
        &[fault_event(0.2, 0, 3)],
        &[],
    );

    // The recorder is still alive (as in a crash before finish): the full
    // batches must reach the file on their own.
    let start = Instant::now();
    let rows = loop {
        let n = try_read_rrd(&rrd)
            .map(|b| {
                b.f64_rows("vehicle/bogie0/left/magnet1/gap", scalar_id())
                    .len()
            })
            .unwrap_or(0);
        if n >= 300 || start.elapsed() > Duration::from_secs(20) {
            break n;
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    assert!(
        (300..=350).contains(&rows),
        "rows in the unfinished file: {rows}"
    );
    let back = try_read_rrd(&rrd).expect("an unfinished file decodes");
    assert!(
        back.string_rows("events", TextLog::descriptor_text().component)
            .len()
            == 1
    );

    // Dropped without finish: the buffered tail is kept too.
    drop(recorder);
    let back = read_rrd(&rrd);
    assert_eq!(
        back.f64_rows("vehicle/bogie0/left/magnet1/gap", scalar_id())
            .len(),
        350
    );
    assert!(!back.has("summary"), "finish was never called");
}

#[test]
fn finish_after_an_error_keeps_the_file() {
    let dir = TempDir::new("error");
    let rrd = dir.file("error.rrd");
    let layout = layout("error", &[(0, Side::Left)], false);
    let mut recorder = RerunRecorder::open(&[Sink::rrd(&rrd)], RerunConfig::default()).unwrap();
    drive(&mut recorder, &layout, 1000, DT, &[], &[]);
    // A sample that does not match the layout is an error value...
    let bad = maglev_sim::recorder::Sample {
        time: Time::from_s(0.2),
        magnets: &[],
        spring_forces: &[],
        bodies: &[],
    };
    assert!(recorder.sample(&bad).is_err());
    // ...and finish afterwards still writes everything.
    recorder.finish("diverged").unwrap();
    drop(recorder);
    let back = read_rrd(&rrd);
    assert_eq!(
        back.f64_rows("vehicle/bogie0/left/magnet1/gap", scalar_id())
            .len(),
        100
    );
    assert!(back.has("summary"));
}

#[test]
fn out_of_order_use_is_an_error() {
    let (rec, _storage) = rerun::RecordingStreamBuilder::new("maglev-test")
        .memory()
        .unwrap();
    let mut recorder = RerunRecorder::from_stream(rec, RerunConfig::default());
    let gen_layout = layout("x", &[(0, Side::Left)], false);
    let gen = SampleGen::new(&gen_layout);
    assert!(recorder.sample(&gen.sample(0.0)).is_err());
    assert!(recorder.event(&fault_event(0.0, 0, 0)).is_err());
    assert!(recorder.finish("x").is_err());
    let bad = RerunConfig {
        batch_samples: 0,
        ..RerunConfig::default()
    };
    assert!(
        RerunRecorder::open(&[Sink::rrd(std::env::temp_dir().join("never.rrd"))], bad).is_err()
    );
}

#[test]
fn per_module_series_layout() {
    let dir = TempDir::new("permodule");
    let rrd = dir.file("permodule.rrd");
    let layout = layout("compact", &[(0, Side::Left), (1, Side::Right)], true);
    let cfg = RerunConfig {
        series_layout: maglev_rerun::SeriesLayout::PerModule,
        ..RerunConfig::default()
    };
    let mut recorder = RerunRecorder::open(&[Sink::rrd(&rrd)], cfg).unwrap();
    drive(
        &mut recorder,
        &layout,
        3000,
        DT,
        &[fault_event(0.1, 1, 0)],
        &[(4, 0.1)],
    );
    recorder.finish("compact").unwrap();
    drop(recorder);

    let back = read_rrd(&rrd);
    let expected = expected_kept(3000, 1e-3);
    for (i, side) in [(0usize, "bogie0/left"), (1, "bogie1/right")] {
        for q in Quantity::ALL {
            let p = format!("vehicle/{side}/{}", q.as_str());
            let rows = back.f64_rows(&p, scalar_id());
            assert_eq!(rows.len(), expected.len(), "{p}");
            assert!(rows.iter().all(|r| r.1.len() == 4), "{p}: 4 series per row");
            if q == Quantity::Gap {
                for (row, &t) in rows.iter().zip(&expected).step_by(37) {
                    for k in 0..4 {
                        assert!((row.1[k] - gap(t, 4 * i + k) * 1e3).abs() < 1e-9);
                    }
                }
            }
            let names = back.string_rows(&p, SeriesLines::descriptor_names().component);
            let b = if i == 0 { "b0 left" } else { "b1 right" };
            let want: Vec<String> = (1..=4)
                .map(|k| format!("{b} m{k} {} [{}]", q.as_str(), q.unit()))
                .collect();
            assert_eq!(names[0].1, want);
        }
        assert!(!back.has(&format!("vehicle/{side}/magnet1/gap")));
    }
    let springs = back.f64_rows("vehicle/springs/force", scalar_id());
    assert_eq!(springs.len(), expected.len());
    assert_eq!(springs[0].1, vec![0.0, 1000.0, 2000.0, 3000.0]);
    let markers = back.f64_rows("vehicle/bogie1/right/gap_markers", scalar_id());
    assert_eq!(markers.len(), 1);
    assert!((markers[0].1[0] - gap(0.1, 4) * 1e3).abs() < 1e-9);
    let names = back.blueprint_strings(ViewBlueprint::descriptor_display_name().component);
    assert!(
        names.iter().any(|n| n == "bogie1 right gaps [mm]"),
        "{names:?}"
    );
}
