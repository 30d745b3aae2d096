//! Where a recording goes: an `.rrd` file, a spawned viewer, a viewer or
//! server at a gRPC URL, or several of these at once.

use std::ffi::OsString;
use std::net::{SocketAddr, TcpStream, ToSocketAddrs as _};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::time::{Duration, Instant};

use rerun::external::re_log_encoding::{CrateVersion, EncodeError, Encoder, EncodingOptions};
use rerun::log::LogMsg;
use rerun::sink::{GrpcSink, GrpcSinkConnectionState, LogSink, SinkFlushError};

use crate::error::RerunError;

/// The default port of a Rerun viewer's gRPC server.
pub const DEFAULT_VIEWER_PORT: u16 = rerun::DEFAULT_SERVER_PORT;

/// One destination of a recording.
#[derive(Debug, Clone, PartialEq)]
pub enum Sink {
    /// Write an `.rrd` file (created or truncated), with the RRD footer
    /// unless [`crate::RerunConfig::rrd_footer`] is off.
    Rrd(PathBuf),
    /// Start a local Rerun viewer (or use one already listening on the
    /// port) and stream to it.
    Spawn(SpawnConfig),
    /// Stream to a viewer or server at a gRPC proxy URL such as
    /// `rerun+http://127.0.0.1:9876/proxy`.
    Connect(String),
}

impl Sink {
    /// An `.rrd` file sink.
    pub fn rrd(path: impl Into<PathBuf>) -> Self {
        Sink::Rrd(path.into())
    }

    /// Spawn the `rerun` viewer found on `PATH`, on the default port.
    pub fn spawn() -> Self {
        Sink::Spawn(SpawnConfig::default())
    }

    /// Connect to a gRPC proxy URL.
    pub fn connect(url: impl Into<String>) -> Self {
        Sink::Connect(url.into())
    }

    /// Whether this sink is a viewer (Spawn or Connect) rather than a file.
    pub fn is_viewer(&self) -> bool {
        !matches!(self, Sink::Rrd(_))
    }
}

/// How to start a viewer for [`Sink::Spawn`].
#[derive(Debug, Clone, PartialEq)]
pub struct SpawnConfig {
    /// The viewer executable; `None` looks up [`SpawnConfig::executable_name`]
    /// in [`SpawnConfig::search_path`].
    pub executable: Option<PathBuf>,
    /// The name looked up when no executable is given (default `rerun`).
    pub executable_name: String,
    /// The directory list to search (`PATH` syntax); `None` uses the
    /// process's `PATH`. Tests pass an empty list here instead of changing
    /// the environment.
    pub search_path: Option<OsString>,
    /// The port the viewer listens on (default 9876). If something already
    /// listens there it is used instead of starting a new viewer.
    pub port: u16,
    /// How long to wait for a started viewer to listen.
    pub startup_timeout: Duration,
}

impl Default for SpawnConfig {
    fn default() -> Self {
        Self {
            executable: None,
            executable_name: "rerun".to_owned(),
            search_path: None,
            port: DEFAULT_VIEWER_PORT,
            startup_timeout: Duration::from_secs(10),
        }
    }
}

impl SpawnConfig {
    /// Find the viewer executable: the explicit path if given (it must be a
    /// file), else the first executable file named `executable_name` in the
    /// search path.
    pub fn resolve_executable(&self) -> Result<PathBuf, RerunError> {
        if let Some(path) = &self.executable {
            return if is_executable_file(path) {
                Ok(path.clone())
            } else {
                Err(RerunError::ViewerExecutableMissing { path: path.clone() })
            };
        }
        let search = match &self.search_path {
            Some(s) => s.clone(),
            None => std::env::var_os("PATH").unwrap_or_default(),
        };
        for dir in std::env::split_paths(&search) {
            if dir.as_os_str().is_empty() {
                continue;
            }
            let candidate = dir.join(&self.executable_name);
            if is_executable_file(&candidate) {
                return Ok(candidate);
            }
        }
        Err(RerunError::ViewerNotFound {
            name: self.executable_name.clone(),
            search_path: search.to_string_lossy().into_owned(),
        })
    }
}

fn is_executable_file(path: &Path) -> bool {
    let Ok(meta) = std::fs::metadata(path) else {
        return false;
    };
    if !meta.is_file() {
        return false;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        meta.permissions().mode() & 0o111 != 0
    }
    #[cfg(not(unix))]
    {
        true
    }
}

/// How sinks are opened.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct OpenOptions {
    pub timeouts: ConnectTimeouts,
    pub rrd_footer: bool,
}

/// Bounds on how long opening a network sink may take.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConnectTimeouts {
    /// The TCP probe of the address.
    pub tcp: Duration,
    /// Establishing the gRPC session after the probe succeeded.
    pub grpc: Duration,
}

impl Default for ConnectTimeouts {
    fn default() -> Self {
        Self {
            tcp: Duration::from_secs(2),
            grpc: Duration::from_secs(5),
        }
    }
}

/// An opened sink, with the state of its `.rrd` file when it is one.
pub(crate) type OpenedSink = (Box<dyn LogSink>, Option<Arc<RrdFileState>>);

/// Open one sink as a boxed Rerun log sink; an `.rrd` file sink also
/// gives the handle its write errors and footer are reported through.
pub(crate) fn open_sink(sink: &Sink, options: OpenOptions) -> Result<OpenedSink, RerunError> {
    let timeouts = options.timeouts;
    match sink {
        Sink::Rrd(path) => {
            let file = RrdFileSink::create(path, options.rrd_footer)?;
            let state = file.state.clone();
            Ok((Box::new(file), Some(state)))
        }
        Sink::Connect(url) => Ok((Box::new(connect(url, timeouts)?), None)),
        Sink::Spawn(cfg) => {
            let url = spawn_viewer(cfg)?;
            Ok((Box::new(connect(&url, timeouts)?), None))
        }
    }
}

/// What is known about an `.rrd` file being written: its first write error
/// and whether its writer finished (with the footer, if asked for).
#[derive(Debug)]
pub(crate) struct RrdFileState {
    pub path: PathBuf,
    error: Mutex<Option<std::io::Error>>,
    closed: AtomicBool,
}

impl RrdFileState {
    fn fail(&self, e: std::io::Error) {
        let mut error = self.error.lock().unwrap_or_else(|e| e.into_inner());
        if error.is_none() {
            *error = Some(e);
        }
    }

    fn failed(&self) -> bool {
        self.error
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .is_some()
    }

    /// `Ok` once the writer finished without an error (the footer, if
    /// asked for, is then the last thing in the file); else why not.
    pub fn result(&self) -> Result<(), RerunError> {
        let err = |source| RerunError::RrdWrite {
            path: self.path.clone(),
            source,
        };
        if let Some(e) = &*self.error.lock().unwrap_or_else(|e| e.into_inner()) {
            return Err(err(std::io::Error::new(e.kind(), e.to_string())));
        }
        if !self.closed.load(Ordering::Acquire) {
            return Err(err(std::io::Error::other("the writer has not finished")));
        }
        Ok(())
    }

    fn reason(&self) -> String {
        match &*self.error.lock().unwrap_or_else(|e| e.into_inner()) {
            Some(e) => format!("{}: {e}", self.path.display()),
            None => format!("{}: the writer stopped", self.path.display()),
        }
    }
}

enum FileCommand {
    Send(LogMsg),
    Flush(mpsc::SyncSender<Result<(), String>>),
}

/// The `.rrd` file sink: the SDK's encoder on a writer thread, as the SDK's
/// `FileSink`, except that a failed write is kept (with the path and the
/// operating system's reason) and returned by every later flush and by
/// [`RrdFileState::result`] instead of only being logged, and that the file
/// is synced to disk when it is finished.
struct RrdFileSink {
    tx: Mutex<mpsc::SyncSender<Option<FileCommand>>>,
    thread: Option<std::thread::JoinHandle<()>>,
    state: Arc<RrdFileState>,
}

/// The operating system's error inside an encoder error, if there is one.
fn io_error(e: EncodeError) -> std::io::Error {
    match e {
        EncodeError::Write(e) => e,
        other => std::io::Error::other(other.to_string()),
    }
}

impl RrdFileSink {
    fn create(path: &Path, footer: bool) -> Result<Self, RerunError> {
        let create_err = |source| RerunError::RrdFile {
            path: path.to_owned(),
            source,
        };
        let file = std::fs::File::create(path).map_err(create_err)?;
        // The stream header is written here: a full disk fails at once.
        let mut encoder = Encoder::new_eager(
            CrateVersion::LOCAL,
            EncodingOptions::PROTOBUF_COMPRESSED,
            file,
        )
        .map_err(|e| create_err(io_error(e)))?;
        if !footer {
            encoder.do_not_emit_footer();
        }
        let state = Arc::new(RrdFileState {
            path: path.to_owned(),
            error: Mutex::new(None),
            closed: AtomicBool::new(false),
        });
        let (tx, rx) = mpsc::sync_channel(1024);
        let thread_state = state.clone();
        let thread = std::thread::Builder::new()
            .name("maglev_rrd_writer".into())
            .spawn(move || write_rrd(encoder, &rx, &thread_state))
            .map_err(create_err)?;
        Ok(Self {
            tx: Mutex::new(tx),
            thread: Some(thread),
            state,
        })
    }
}

/// The writer thread: encodes every message until the sink is dropped,
/// then writes the footer and syncs the file. After a failed write the
/// rest is dropped (the file ends where the failure was, without footer).
fn write_rrd(
    mut encoder: Encoder<std::fs::File>,
    rx: &mpsc::Receiver<Option<FileCommand>>,
    state: &RrdFileState,
) {
    while let Ok(Some(cmd)) = rx.recv() {
        match cmd {
            FileCommand::Send(msg) => {
                if !state.failed() {
                    if let Err(e) = encoder.append(&msg) {
                        state.fail(io_error(e));
                    }
                }
            }
            FileCommand::Flush(done) => {
                if !state.failed() {
                    if let Err(e) = encoder.flush_blocking() {
                        state.fail(io_error(e));
                    }
                }
                let result = if state.failed() {
                    Err(state.reason())
                } else {
                    Ok(())
                };
                done.send(result).ok();
            }
        }
    }
    if state.failed() {
        // Nothing more goes into a file that lost data, not even a footer.
        encoder.do_not_emit_footer();
    } else if let Err(e) = encoder.finish() {
        state.fail(io_error(e));
    }
    match encoder.into_inner() {
        Ok(file) => {
            if !state.failed() {
                if let Err(e) = file.sync_all() {
                    state.fail(e);
                }
            }
        }
        Err(e) => state.fail(io_error(e)),
    }
    state.closed.store(true, Ordering::Release);
}

impl LogSink for RrdFileSink {
    fn send(&self, msg: LogMsg) {
        let tx = self.tx.lock().unwrap_or_else(|e| e.into_inner());
        tx.send(Some(FileCommand::Send(msg))).ok();
    }

    fn flush_blocking(&self, timeout: Duration) -> Result<(), SinkFlushError> {
        let (done, result) = mpsc::sync_channel(1);
        {
            let tx = self.tx.lock().unwrap_or_else(|e| e.into_inner());
            if tx.send(Some(FileCommand::Flush(done))).is_err() {
                return Err(SinkFlushError::failed(self.state.reason()));
            }
        }
        match result.recv_timeout(timeout) {
            Ok(Ok(())) => Ok(()),
            Ok(Err(message)) => Err(SinkFlushError::failed(message)),
            Err(mpsc::RecvTimeoutError::Timeout) => Err(SinkFlushError::Timeout),
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                Err(SinkFlushError::failed(self.state.reason()))
            }
        }
    }

    /// The footer is written when the sink is dropped, so
    /// `RecordingStream::finalize_deferred_sinks` drops it.
    fn defers_finalization_to_shutdown(&self) -> bool {
        true
    }
}

impl Drop for RrdFileSink {
    fn drop(&mut self) {
        let tx = self.tx.lock().unwrap_or_else(|e| e.into_inner());
        tx.send(None).ok();
        drop(tx);
        if let Some(thread) = self.thread.take() {
            thread.join().ok();
        }
    }
}

/// Parse a proxy URL and resolve its socket address.
pub(crate) fn proxy_addr(
    url: &str,
) -> Result<(rerun::external::re_uri::ProxyUri, SocketAddr), RerunError> {
    use rerun::external::re_uri::RedapUri;
    let bad = |reason: String| RerunError::BadUrl {
        url: url.to_owned(),
        reason,
    };
    let parsed: RedapUri = url
        .parse()
        .map_err(|e: rerun::external::re_uri::Error| bad(e.to_string()))?;
    let RedapUri::Proxy(uri) = parsed else {
        return Err(bad("not a /proxy endpoint".to_owned()));
    };
    let host_port = format!("{}:{}", uri.origin.format_host(), uri.origin.port);
    let addr = host_port
        .to_socket_addrs()
        .map_err(|e| bad(format!("cannot resolve {host_port}: {e}")))?
        .next()
        .ok_or_else(|| bad(format!("{host_port} resolves to no address")))?;
    Ok((uri, addr))
}

/// Connect a gRPC sink, failing fast if nothing listens and bounded in time
/// if the session does not come up. The SDK's own sink would retry forever
/// in the background and eventually block the simulation on a full queue.
fn connect(url: &str, timeouts: ConnectTimeouts) -> Result<GrpcSink, RerunError> {
    let (uri, addr) = proxy_addr(url)?;
    TcpStream::connect_timeout(&addr, timeouts.tcp).map_err(|source| RerunError::Unreachable {
        url: url.to_owned(),
        addr,
        source,
    })?;
    let sink = GrpcSink::new(uri);
    let start = Instant::now();
    loop {
        match sink.status() {
            GrpcSinkConnectionState::Connected => return Ok(sink),
            GrpcSinkConnectionState::Disconnected(_) => {
                return Err(RerunError::ConnectTimeout {
                    url: url.to_owned(),
                    timeout: start.elapsed(),
                })
            }
            GrpcSinkConnectionState::Connecting { .. } => {
                if start.elapsed() > timeouts.grpc {
                    // Dropping a never-connected sink returns after the SDK's
                    // own connect timeout on flush (5 s at most).
                    return Err(RerunError::ConnectTimeout {
                        url: url.to_owned(),
                        timeout: timeouts.grpc,
                    });
                }
                std::thread::sleep(Duration::from_millis(10));
            }
        }
    }
}

/// Start a viewer (unless one already listens on the port) and return the
/// URL to connect to.
fn spawn_viewer(cfg: &SpawnConfig) -> Result<String, RerunError> {
    let addr = SocketAddr::from(([127, 0, 0, 1], cfg.port));
    let url = format!("rerun+http://{addr}/proxy");
    if TcpStream::connect_timeout(&addr, Duration::from_millis(500)).is_ok() {
        return Ok(url);
    }
    let executable = cfg.resolve_executable()?;
    let executable_str = executable.to_string_lossy().into_owned();
    let opts = rerun::SpawnOptions {
        port: cfg.port,
        executable_path: Some(executable_str.clone()),
        executable_name: cfg.executable_name.clone(),
        wait_for_bind: false,
        ..Default::default()
    };
    rerun::spawn(&opts).map_err(|source| RerunError::ViewerSpawn {
        executable: executable_str,
        source,
    })?;
    let start = Instant::now();
    loop {
        if TcpStream::connect_timeout(&addr, Duration::from_millis(200)).is_ok() {
            return Ok(url);
        }
        if start.elapsed() > cfg.startup_timeout {
            return Err(RerunError::ViewerNotListening {
                addr,
                waited: start.elapsed(),
            });
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}
