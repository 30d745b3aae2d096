//! Network sinks: a gRPC server in the test process receives a run; closed
//! ports and missing viewers fail fast with distinct errors. Loopback only.

mod common;

use std::net::{SocketAddr, TcpListener, TcpStream};
use std::time::{Duration, Instant};

use common::*;
use maglev_rerun::{RerunConfig, RerunError, RerunRecorder, Sink, SpawnConfig};
use maglev_sim::recorder::{Event, EventKind, EventLevel, Recorder, Side};
use re_log_channel::DataSourceMessage;
use rerun::log::LogMsg;
use rerun::Scalars;

const DT: f64 = 1e-4;

/// A loopback port that nothing listens on (bound, then released).
fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

#[test]
fn run_arrives_at_a_grpc_server() {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()
        .unwrap();
    let port = free_port();
    let addr = SocketAddr::from(([127, 0, 0, 1], port));
    let (stop, shutdown) = re_grpc_server::shutdown::shutdown();
    let (receiver, _handle) = {
        let _guard = runtime.enter();
        re_grpc_server::spawn_with_recv(addr, re_grpc_server::ServerOptions::default(), shutdown)
    };
    let start = Instant::now();
    while TcpStream::connect_timeout(&addr, Duration::from_millis(100)).is_err() {
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "server did not listen"
        );
        std::thread::sleep(Duration::from_millis(10));
    }

    let layout = layout("grpc", &[(0, Side::Left)], true);
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let mut recorder = RerunRecorder::open(&[Sink::Connect(url)], RerunConfig::default()).unwrap();
    let store_id = recorder.stream().store_info().unwrap().store_id;
    let fault = Event {
        time: maglev_model::units::Time::from_s(0.1),
        kind: EventKind::Fault,
        level: EventLevel::Error,
        module: Some(0),
        magnet: Some(0),
        message: "sensor 1 lost".into(),
    };
    drive(&mut recorder, &layout, 2000, DT, &[fault], &[(0, 0.1)]);
    recorder.finish("over gRPC").unwrap();

    // Read what the server received until the summary (logged last) and the
    // blueprint are there: the blueprint travels on its own stream, so under
    // load it may arrive after the recording's last message.
    let mut back = Readback::default();
    let deadline = Instant::now() + Duration::from_secs(30);
    let mut saw_other_store = false;
    while !back.has("summary") || back.blueprint.is_empty() {
        let remaining = deadline
            .checked_duration_since(Instant::now())
            .expect("timed out waiting for the run and its blueprint at the server");
        let msg = receiver.recv_timeout(remaining).expect("server channel");
        if let Some(DataSourceMessage::LogMsg(msg)) = msg.into_data() {
            if let LogMsg::ArrowMsg(id, _) = &msg {
                if id.kind() == rerun::StoreKind::Recording && *id != store_id {
                    saw_other_store = true;
                }
            }
            back.push(msg).expect("a data chunk");
        }
    }
    assert!(!saw_other_store);
    let gap_rows = back.f64_rows(
        "vehicle/bogie0/left/magnet1/gap",
        Scalars::descriptor_scalars().component,
    );
    assert_eq!(gap_rows.len(), 200);
    assert!((gap_rows[10].1[0] - gap(0.01, 0) * 1e3).abs() < 1e-9);
    let events = back.string_rows("events", rerun::TextLog::descriptor_text().component);
    assert_eq!(events.len(), 1);
    assert_eq!(events[0].0, Some(ns(0.1)));
    assert!(!back.blueprint.is_empty(), "the blueprint is streamed too");

    drop(recorder);
    stop.stop();
    runtime.shutdown_timeout(Duration::from_secs(5));
}

#[test]
fn connect_to_a_closed_port_fails_fast() {
    let port = free_port();
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let start = Instant::now();
    let err = RerunRecorder::open(&[Sink::Connect(url.clone())], RerunConfig::default())
        .err()
        .expect("nothing listens");
    assert!(
        start.elapsed() < Duration::from_secs(3),
        "took {:?}",
        start.elapsed()
    );
    assert!(matches!(err, RerunError::Unreachable { .. }), "{err}");
    assert!(err.is_viewer_failure());
    assert!(err.to_string().contains(&url), "{err}");

    // With a file as well, the lenient open returns the failure and records.
    let dir = TempDir::new("lenient");
    let rrd = dir.file("lenient.rrd");
    let (mut recorder, failures) = RerunRecorder::open_lenient(
        &[Sink::rrd(&rrd), Sink::Connect(url.clone())],
        RerunConfig::default(),
    )
    .unwrap();
    assert_eq!(failures.len(), 1);
    assert!(matches!(failures[0], RerunError::Unreachable { .. }));
    let layout = layout("lenient", &[(0, Side::Left)], false);
    drive(&mut recorder, &layout, 100, DT, &[], &[]);
    recorder.finish("ok").unwrap();
    drop(recorder);
    let back = read_rrd(&rrd);
    assert_eq!(
        back.f64_rows(
            "vehicle/bogie0/left/magnet1/gap",
            Scalars::descriptor_scalars().component
        )
        .len(),
        10
    );

    // Without a file, the lenient open fails with the viewer error.
    let err = RerunRecorder::open_lenient(&[Sink::Connect(url)], RerunConfig::default())
        .err()
        .unwrap();
    assert!(matches!(err, RerunError::Unreachable { .. }));
}

#[test]
fn bad_urls_are_rejected() {
    for url in [
        "http://127.0.0.1:9876",
        "rerun+http://127.0.0.1:9876/catalog",
        "not a url",
    ] {
        let err = RerunRecorder::open(&[Sink::connect(url)], RerunConfig::default())
            .err()
            .unwrap();
        assert!(
            matches!(err, RerunError::BadUrl { .. })
                || matches!(err, RerunError::Unreachable { .. }),
            "{url}: {err}"
        );
        assert!(err.is_viewer_failure());
    }
    let err = RerunRecorder::open(&[Sink::connect("not a url")], RerunConfig::default())
        .err()
        .unwrap();
    assert!(matches!(err, RerunError::BadUrl { .. }), "{err}");
}

#[test]
fn spawn_without_a_viewer_is_a_clear_error() {
    // Empty search path: no `rerun` anywhere, without touching the process's PATH.
    let cfg = SpawnConfig {
        search_path: Some("".into()),
        port: free_port(),
        ..SpawnConfig::default()
    };
    let start = Instant::now();
    let err = RerunRecorder::open(&[Sink::Spawn(cfg.clone())], RerunConfig::default())
        .err()
        .unwrap();
    assert!(start.elapsed() < Duration::from_secs(3));
    assert!(matches!(err, RerunError::ViewerNotFound { .. }), "{err}");
    assert!(err.is_viewer_failure());
    assert!(
        err.to_string().contains("pip install rerun-sdk==0.36.3"),
        "{err}"
    );

    // A search path with directories but no viewer in them.
    let dir = TempDir::new("nopath");
    let cfg2 = SpawnConfig {
        search_path: Some(dir.path().as_os_str().to_owned()),
        ..cfg.clone()
    };
    assert!(matches!(
        cfg2.resolve_executable(),
        Err(RerunError::ViewerNotFound { .. })
    ));

    // An explicit executable that does not exist.
    let cfg3 = SpawnConfig {
        executable: Some(dir.file("rerun")),
        ..cfg
    };
    let err = RerunRecorder::open(&[Sink::Spawn(cfg3)], RerunConfig::default())
        .err()
        .unwrap();
    assert!(
        matches!(err, RerunError::ViewerExecutableMissing { .. }),
        "{err}"
    );

    // An executable found in the search path is resolved.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        let fake = dir.file("rerun");
        std::fs::write(&fake, "#!/bin/sh\nexit 0\n").unwrap();
        std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
        assert_eq!(cfg2.resolve_executable().unwrap(), fake);
    }

    // No sink at all.
    assert!(matches!(
        RerunRecorder::open(&[], RerunConfig::default())
            .err()
            .unwrap(),
        RerunError::NoSink
    ));
}

#[test]
fn spawned_viewer_that_never_listens_times_out() {
    // A "viewer" that exits at once: the recorder must give up within the
    // startup timeout instead of hanging.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        let dir = TempDir::new("fakeviewer");
        let fake = dir.file("rerun");
        std::fs::write(&fake, "#!/bin/sh\nexit 0\n").unwrap();
        std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
        let cfg = SpawnConfig {
            executable: Some(fake),
            port: free_port(),
            startup_timeout: Duration::from_millis(800),
            ..SpawnConfig::default()
        };
        let start = Instant::now();
        let err = RerunRecorder::open(&[Sink::Spawn(cfg)], RerunConfig::default())
            .err()
            .unwrap();
        assert!(
            start.elapsed() < Duration::from_secs(5),
            "{:?}",
            start.elapsed()
        );
        assert!(
            matches!(err, RerunError::ViewerNotListening { .. }),
            "{err}"
        );
        assert!(err.is_viewer_failure());
    }
}
