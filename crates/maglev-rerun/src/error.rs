//! Errors of the Rerun recorder.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;

use rerun::RecordingStreamError;

/// Why a sink could not be opened or the recording could not be written.
///
/// The viewer-side failures ([`RerunError::is_viewer_failure`]) are the ones a
/// caller that also writes an `.rrd` file may downgrade to a warning, see
/// [`crate::RerunRecorder::open_lenient`].
#[derive(Debug, thiserror::Error)]
pub enum RerunError {
    /// The `.rrd` file could not be created.
    #[error("cannot create the recording file {}: {source}", path.display())]
    RrdFile {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    /// Writing the `.rrd` file failed: it holds what was written before
    /// the failure, and no RRD footer.
    #[error(
        "cannot write the recording file {}: {source} (the file stops there, without an RRD footer)",
        path.display()
    )]
    RrdWrite {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    /// No `rerun` executable was found to spawn a viewer.
    #[error(
        "no Rerun viewer executable `{name}` found (searched PATH={search_path:?}); \
         install one with `pip install rerun-sdk==0.36.3` or give its path"
    )]
    ViewerNotFound { name: String, search_path: String },

    /// An explicitly given viewer executable does not exist or is not a file.
    #[error("the Rerun viewer executable {path} does not exist or is not executable")]
    ViewerExecutableMissing { path: PathBuf },

    /// The viewer process could not be started.
    #[error("cannot start the Rerun viewer {executable}: {source}")]
    ViewerSpawn {
        executable: String,
        #[source]
        source: rerun::SpawnError,
    },

    /// The spawned viewer did not start listening in time.
    #[error("the Rerun viewer was started but nothing listens at {addr} after {waited:?}")]
    ViewerNotListening { addr: SocketAddr, waited: Duration },

    /// The URL given to connect to is not a Rerun gRPC proxy URL.
    #[error(
        "`{url}` is not a Rerun gRPC proxy URL (like rerun+http://127.0.0.1:9876/proxy): {reason}"
    )]
    BadUrl { url: String, reason: String },

    /// Nothing accepts connections at the URL's address.
    #[error("nothing is listening at {url} ({addr}): {source}")]
    Unreachable {
        url: String,
        addr: SocketAddr,
        #[source]
        source: std::io::Error,
    },

    /// The address accepts TCP connections but no gRPC session came up in time.
    #[error("connected to {url} but no Rerun gRPC session was established within {timeout:?}")]
    ConnectTimeout { url: String, timeout: Duration },

    /// `open` was given no sink at all.
    #[error("no sink given: pass at least one of Rrd, Spawn or Connect")]
    NoSink,

    /// A configuration value is out of range.
    #[error("invalid Rerun recorder configuration: {0}")]
    Config(String),

    /// The recorder was used out of order (e.g. a sample before `begin`).
    #[error("recorder used out of order: {0}")]
    Protocol(&'static str),

    /// The Rerun SDK refused to log something.
    #[error("rerun logging failed: {0}")]
    Log(#[from] RecordingStreamError),

    /// Data could not be serialized to Arrow.
    #[error("rerun serialization failed: {0}")]
    Serialize(#[from] rerun::SerializationError),

    /// Flushing the recording to its sinks failed or timed out.
    #[error("flushing the recording failed: {0}")]
    Flush(#[from] rerun::sink::SinkFlushError),
}

impl RerunError {
    /// Whether this is a failure to reach or start a viewer (Spawn / Connect
    /// sinks), as opposed to a failure to write the recording itself.
    pub fn is_viewer_failure(&self) -> bool {
        matches!(
            self,
            RerunError::ViewerNotFound { .. }
                | RerunError::ViewerExecutableMissing { .. }
                | RerunError::ViewerSpawn { .. }
                | RerunError::ViewerNotListening { .. }
                | RerunError::BadUrl { .. }
                | RerunError::Unreachable { .. }
                | RerunError::ConnectTimeout { .. }
        )
    }
}

impl From<RerunError> for maglev_sim::recorder::RecorderError {
    fn from(err: RerunError) -> Self {
        maglev_sim::recorder::RecorderError::new("rerun recorder", err)
    }
}
