//! No code: a dependency of the `maglev` binary that asks for the features
//! the workspace's tests switch on in shared dependencies, so that the test
//! build reuses the release build's artifacts instead of compiling serde,
//! tonic and rerun a second time. Its `Cargo.toml` lists each feature and
//! the dev-dependency that needs it.
