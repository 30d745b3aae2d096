//! Output files that are either complete or absent: [`AtomicFile`] and
//! [`write_atomic`], the one way the program writes a report, a CSV trace,
//! a sweep shard or a controller file.
//!
//! The bytes go to a temporary file in the target's directory
//! (`.NAME.tmp.PID.N`); [`AtomicFile::commit`] flushes it to disk (`fsync`)
//! and renames it over the target, so a reader sees the old file or the
//! new one, never a truncated one. If anything fails, or the file is
//! dropped without `commit` (an error unwinding), the temporary file is
//! removed and the old file, if any, is left as it was. Only a process
//! killed outright can leave a `.NAME.tmp.*` behind, and never a truncated
//! `NAME`.
//!
//! A target that exists and is not a regular file (a device such as
//! `/dev/null` or `/dev/full`, a FIFO, a terminal) is written in place: it
//! cannot be replaced by a rename, and what is written to it is not a file
//! anyone reads back whole.
//!
//! Every error is an [`OutputError`] naming the path and the operating
//! system's reason (`cannot write out.json: No space left on device (os
//! error 28)`); [`Write`] errors carry the path in their message too.
//!
//! ```
//! let dir = std::env::temp_dir().join(format!("maglev-atomic-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir)?;
//! let path = dir.join("report.json");
//! maglev_sim::atomic::write_atomic(&path, b"{}\n")?;
//! assert_eq!(std::fs::read(&path)?, b"{}\n");
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// An output file that could not be written: the path and the reason.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct OutputError {
    pub path: PathBuf,
    #[source]
    pub source: io::Error,
}

/// Writes `contents` to `path` atomically (see the [module](self) docs).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), OutputError> {
    let mut file = AtomicFile::create(path)?;
    let written = file.file.as_mut().map_or(Ok(()), |f| f.write_all(contents));
    written.map_err(|e| file.error(e))?;
    file.commit()
}

/// A file being written to a temporary name, renamed over its target by
/// [`AtomicFile::commit`]; dropped without it, it removes the temporary.
#[derive(Debug)]
pub struct AtomicFile {
    target: PathBuf,
    /// The temporary file; `None` when writing a non-regular target in place.
    temp: Option<PathBuf>,
    file: Option<File>,
}

/// Distinguishes the temporary files of one process.
static COUNTER: AtomicU64 = AtomicU64::new(0);

impl AtomicFile {
    /// Creates the temporary file beside `path` (or opens `path` itself if
    /// it is a device or a FIFO). Fails if the directory is missing or not
    /// writable, naming `path`.
    pub fn create(path: &Path) -> Result<Self, OutputError> {
        let err = |source| OutputError {
            path: path.to_owned(),
            source,
        };
        // Follow a symlink to what it names: the link stays, its target is
        // replaced.
        let target = match std::fs::symlink_metadata(path) {
            Ok(m) if m.file_type().is_symlink() => std::fs::canonicalize(path).map_err(err)?,
            _ => path.to_owned(),
        };
        match std::fs::metadata(&target) {
            Ok(m) if m.is_dir() => {
                return Err(err(io::Error::new(
                    io::ErrorKind::IsADirectory,
                    "is a directory",
                )))
            }
            Ok(m) if !m.is_file() => {
                let file = std::fs::OpenOptions::new()
                    .write(true)
                    .open(&target)
                    .map_err(err)?;
                return Ok(Self {
                    target: path.to_owned(),
                    temp: None,
                    file: Some(file),
                });
            }
            _ => {}
        }
        let name = target
            .file_name()
            .ok_or_else(|| err(io::Error::new(io::ErrorKind::InvalidInput, "no file name")))?;
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_owned(),
            _ => PathBuf::from("."),
        };
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let mut temp_name = std::ffi::OsString::from(".");
        temp_name.push(name);
        temp_name.push(format!(".tmp.{}.{n}", std::process::id()));
        let temp = dir.join(temp_name);
        let file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temp)
            .map_err(err)?;
        // A replaced file keeps its permissions.
        if let Ok(old) = std::fs::metadata(&target) {
            let _ = file.set_permissions(old.permissions());
        }
        Ok(Self {
            target,
            temp: Some(temp),
            file: Some(file),
        })
    }

    /// The path this file will have once committed.
    pub fn path(&self) -> &Path {
        &self.target
    }

    /// Whether the target is written in place (a device, a FIFO) rather
    /// than renamed into place.
    pub fn in_place(&self) -> bool {
        self.temp.is_none() && self.file.is_some()
    }

    /// An [`OutputError`] for this file (from an error of its [`Write`]
    /// methods too, without naming the path twice).
    pub fn error(&self, source: io::Error) -> OutputError {
        let source = match source.get_ref().map(|e| e.is::<WriteError>()) {
            Some(true) => match source.into_inner().map(|e| e.downcast::<WriteError>()) {
                Some(Ok(e)) => e.source,
                _ => unreachable!("checked to be a WriteError"),
            },
            _ => source,
        };
        OutputError {
            path: self.target.clone(),
            source,
        }
    }

    /// Flushes the data to disk and renames the temporary file over the
    /// target. On error the temporary file is removed.
    pub fn commit(mut self) -> Result<(), OutputError> {
        let file = self.file.take().expect("an uncommitted file is open");
        let Some(temp) = self.temp.take() else {
            // In place (a device): nothing to rename, and fsync may not apply.
            return file
                .sync_all()
                .or_else(ignore_unsupported)
                .map_err(|e| self.error(e));
        };
        let result = file
            .sync_all()
            .and_then(|()| {
                drop(file);
                std::fs::rename(&temp, &self.target)
            })
            .map_err(|e| self.error(e));
        if result.is_err() {
            let _ = std::fs::remove_file(&temp);
            return result;
        }
        // Make the rename itself durable; not every system can sync a
        // directory, and the file is complete either way.
        if let Some(dir) = self.target.parent() {
            let dir = if dir.as_os_str().is_empty() {
                Path::new(".")
            } else {
                dir
            };
            if let Ok(d) = File::open(dir) {
                let _ = d.sync_all();
            }
        }
        Ok(())
    }
}

/// `fsync` on a device or a pipe may be refused; that is not a write error.
fn ignore_unsupported(e: io::Error) -> io::Result<()> {
    match e.kind() {
        io::ErrorKind::InvalidInput | io::ErrorKind::Unsupported => Ok(()),
        _ => Err(e),
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let file = self.file.as_mut().expect("an uncommitted file is open");
        file.write(buf).map_err(|e| with_path(&self.target, e))
    }

    fn flush(&mut self) -> io::Result<()> {
        let file = self.file.as_mut().expect("an uncommitted file is open");
        file.flush().map_err(|e| with_path(&self.target, e))
    }
}

/// A [`Write`] error of an [`AtomicFile`]: the path in front of the reason.
#[derive(Debug, thiserror::Error)]
#[error("{}: {source}", path.display())]
struct WriteError {
    path: PathBuf,
    source: io::Error,
}

/// The error with the path in front of its message (same kind).
fn with_path(path: &Path, e: io::Error) -> io::Error {
    io::Error::new(
        e.kind(),
        WriteError {
            path: path.to_owned(),
            source: e,
        },
    )
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if let Some(temp) = self.temp.take() {
            self.file.take();
            let _ = std::fs::remove_file(temp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Dir(PathBuf);
    impl Dir {
        fn new(name: &str) -> Self {
            let d = std::env::temp_dir().join(format!(
                "maglev-atomic-{name}-{}-{}",
                std::process::id(),
                COUNTER.fetch_add(1, Ordering::Relaxed)
            ));
            std::fs::create_dir_all(&d).unwrap();
            Self(d)
        }
        fn entries(&self) -> Vec<String> {
            let mut v: Vec<String> = std::fs::read_dir(&self.0)
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            v.sort();
            v
        }
    }
    impl Drop for Dir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    #[test]
    fn writes_and_replaces_leaving_no_temporary() {
        let dir = Dir::new("replace");
        let path = dir.0.join("out.json");
        write_atomic(&path, b"old\n").unwrap();
        write_atomic(&path, b"new\n").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new\n");
        assert_eq!(dir.entries(), ["out.json"]);
    }

    #[test]
    fn dropped_without_commit_keeps_the_old_file() {
        let dir = Dir::new("drop");
        let path = dir.0.join("out.csv");
        write_atomic(&path, b"complete\n").unwrap();
        let mut f = AtomicFile::create(&path).unwrap();
        f.write_all(b"half a ro").unwrap();
        assert_eq!(dir.entries().len(), 2, "the temporary beside the file");
        drop(f);
        assert_eq!(std::fs::read(&path).unwrap(), b"complete\n");
        assert_eq!(dir.entries(), ["out.csv"]);
    }

    /// `/dev/full`, where the system has it (a test without it is skipped).
    fn dev_full() -> Option<&'static Path> {
        let path = Path::new("/dev/full");
        path.exists().then_some(path).or_else(|| {
            eprintln!("skipped: no /dev/full here");
            None
        })
    }

    #[test]
    fn a_full_device_is_an_error_naming_it() {
        let Some(path) = dev_full() else { return };
        let err = write_atomic(path, &[b'x'; 100_000]).unwrap_err();
        assert_eq!(err.path, path);
        let text = err.to_string();
        assert!(text.starts_with("cannot write /dev/full: "), "{text}");
        assert_eq!(err.source.raw_os_error(), Some(28), "{text}"); // ENOSPC
        assert!(path.exists(), "the device is not replaced");
    }

    #[test]
    fn write_errors_name_the_path_once() {
        let Some(path) = dev_full() else { return };
        let mut f = AtomicFile::create(path).unwrap();
        assert!(f.in_place());
        let err = f.write_all(&[0; 10]).and_then(|()| f.flush()).unwrap_err();
        assert!(err.to_string().starts_with("/dev/full: "), "{err}");
        let err = f.error(err).to_string();
        assert_eq!(err.matches("/dev/full").count(), 1, "{err}");
    }

    #[test]
    fn a_missing_or_non_directory_parent_is_an_error() {
        let dir = Dir::new("parent");
        let file = dir.0.join("somefile");
        std::fs::write(&file, "x").unwrap();
        for path in [file.join("out.json"), dir.0.join("no/such/dir/out.json")] {
            let err = write_atomic(&path, b"{}").unwrap_err();
            assert_eq!(err.path, path);
            assert!(err.to_string().contains("out.json"), "{err}");
        }
        assert_eq!(std::fs::read(&file).unwrap(), b"x");
        assert_eq!(dir.entries(), ["somefile"]);
    }

    #[test]
    fn a_directory_target_is_refused() {
        let dir = Dir::new("isdir");
        let err = write_atomic(&dir.0, b"{}").unwrap_err();
        assert!(err.to_string().contains("is a directory"), "{err}");
    }

    #[cfg(unix)]
    #[test]
    fn a_read_only_directory_is_an_error() {
        use std::os::unix::fs::PermissionsExt as _;
        let dir = Dir::new("ro");
        let ro = dir.0.join("ro");
        std::fs::create_dir(&ro).unwrap();
        std::fs::write(ro.join("out.json"), "old").unwrap();
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
        let result = write_atomic(&ro.join("out.json"), b"new");
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
        match result {
            Err(err) => {
                assert_eq!(err.source.kind(), io::ErrorKind::PermissionDenied, "{err}");
                assert_eq!(std::fs::read(ro.join("out.json")).unwrap(), b"old");
            }
            // Root writes whatever the permission bits say.
            Ok(()) => eprintln!("skipped the assertion: running as root"),
        }
    }

    #[cfg(unix)]
    #[test]
    fn a_symlink_stays_and_its_target_is_replaced() {
        let dir = Dir::new("link");
        let real = dir.0.join("real.json");
        let link = dir.0.join("link.json");
        std::fs::write(&real, "old").unwrap();
        std::os::unix::fs::symlink(&real, &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read(&real).unwrap(), b"new");
    }
}
