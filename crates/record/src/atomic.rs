//! Files written whole or not at all: the one atomic writer of the workspace (recordings, the
//! report's pictures and Markdown, the command line's JSON and scene files).
//!
//! A file is written to a hidden temporary file in its target's folder (`.NAME.XXXXXX.tmp`, made
//! by the `tempfile` crate), synced, and renamed onto the target, which is atomic within one
//! folder. A temporary file that is dropped before [`AtomicFile::persist`] (an error, a panic, an
//! abandoned recording) is deleted by `tempfile`.
//!
//! A target that exists and is not a regular file (a device such as `/dev/null` or `/dev/full`, a
//! pipe) is written directly: renaming onto it would replace the device with a file. Its write
//! errors (`/dev/full`: no space left) are the writer's errors. A folder is refused.

use std::io::{self, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use tempfile::NamedTempFile;

/// An atomic write that failed: the target file and the step.
#[derive(Debug, thiserror::Error)]
#[error("{}: {what}: {source}", file.display())]
pub struct AtomicWriteError {
    /// The file that was to be written.
    pub file: PathBuf,
    /// What was being done.
    pub what: &'static str,
    /// The cause.
    #[source]
    pub source: io::Error,
}

/// A file being written beside its target, renamed onto it by [`AtomicFile::persist`].
#[derive(Debug)]
pub struct AtomicFile {
    inner: Inner,
    target: PathBuf,
}

#[derive(Debug)]
enum Inner {
    /// A regular file: the hidden temporary file beside it.
    Temp(NamedTempFile),
    /// A device or pipe: the target itself.
    Direct(std::fs::File),
}

impl AtomicFile {
    /// Create the temporary file in `target`'s folder.
    pub fn create(target: impl AsRef<Path>) -> Result<AtomicFile, AtomicWriteError> {
        let target = target.as_ref().to_path_buf();
        let fail = |source| AtomicWriteError {
            file: target.clone(),
            what: "creating a temporary file beside it",
            source,
        };
        let name = target.file_name().ok_or_else(|| {
            fail(io::Error::new(
                io::ErrorKind::InvalidInput,
                "not a file path",
            ))
        })?;
        match std::fs::metadata(&target) {
            Ok(meta) if meta.is_dir() => {
                return Err(fail(io::Error::new(
                    io::ErrorKind::IsADirectory,
                    "is a folder, not a file",
                )));
            }
            Ok(meta) if !meta.is_file() => {
                let file = std::fs::OpenOptions::new()
                    .write(true)
                    .open(&target)
                    .map_err(|source| AtomicWriteError {
                        file: target.clone(),
                        what: "opening it (not a regular file: written directly)",
                        source,
                    })?;
                return Ok(AtomicFile {
                    inner: Inner::Direct(file),
                    target,
                });
            }
            _ => {}
        }
        let dir = target
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let prefix = format!(".{}.", name.to_string_lossy());
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(".tmp");
        #[cfg(unix)]
        {
            // The mode `File::create` gives (0o666 less the umask), not tempfile's owner-only
            // 0o600: the outputs are ordinary files.
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o666));
        }
        let temp = builder.tempfile_in(dir).map_err(fail)?;
        Ok(AtomicFile {
            inner: Inner::Temp(temp),
            target,
        })
    }

    /// The temporary file being written (the target itself when it is not a regular file).
    pub fn temp_path(&self) -> &Path {
        match &self.inner {
            Inner::Temp(t) => t.path(),
            Inner::Direct(_) => &self.target,
        }
    }

    /// The file it will become.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Sync the file to disk and rename it onto its target (replacing any file there); returns
    /// the target. On an error the temporary file is deleted.
    pub fn persist(self) -> Result<PathBuf, AtomicWriteError> {
        self.persist_with(true)
    }

    /// [`AtomicFile::persist`] without the sync: still whole or absent for a process that is
    /// killed (the data is in the page cache before the rename), but a power cut may leave the
    /// target empty or short. For many small files whose reader checks them (a sweep's cases).
    pub fn persist_unsynced(self) -> Result<PathBuf, AtomicWriteError> {
        self.persist_with(false)
    }

    fn persist_with(self, sync: bool) -> Result<PathBuf, AtomicWriteError> {
        let AtomicFile { inner, target } = self;
        let fail = |what, source| AtomicWriteError {
            file: target.clone(),
            what,
            source,
        };
        let temp = match inner {
            Inner::Temp(t) => t,
            Inner::Direct(mut f) => {
                f.flush().map_err(|e| fail("writing", e))?;
                return Ok(target);
            }
        };
        if sync {
            temp.as_file()
                .sync_all()
                .map_err(|e| fail("syncing to disk", e))?;
        }
        temp.persist(&target)
            .map_err(|e| fail("renaming into place", e.error))?;
        Ok(target)
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match &mut self.inner {
            Inner::Temp(t) => t.write(buf),
            Inner::Direct(f) => f.write(buf),
        }
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        match &mut self.inner {
            Inner::Temp(t) => t.write_all(buf),
            Inner::Direct(f) => f.write_all(buf),
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        match &mut self.inner {
            Inner::Temp(t) => t.flush(),
            Inner::Direct(f) => f.flush(),
        }
    }
}

impl Seek for AtomicFile {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        match &mut self.inner {
            Inner::Temp(t) => t.seek(pos),
            Inner::Direct(f) => f.seek(pos),
        }
    }
}

/// Write `bytes` to `path` whole or not at all.
pub fn write_whole(path: impl AsRef<Path>, bytes: &[u8]) -> Result<(), AtomicWriteError> {
    write_whole_with(path.as_ref(), bytes, true)
}

/// [`write_whole`] without syncing to disk ([`AtomicFile::persist_unsynced`]).
pub fn write_whole_unsynced(path: impl AsRef<Path>, bytes: &[u8]) -> Result<(), AtomicWriteError> {
    write_whole_with(path.as_ref(), bytes, false)
}

fn write_whole_with(path: &Path, bytes: &[u8], sync: bool) -> Result<(), AtomicWriteError> {
    let mut file = AtomicFile::create(path)?;
    if let Err(source) = file.write_all(bytes) {
        return Err(AtomicWriteError {
            file: file.target,
            what: "writing",
            source,
        });
    }
    file.persist_with(sync).map(|_| ())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn written_whole_with_no_temporary_file_left() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.json");
        write_whole(&path, b"one").unwrap();
        write_whole(&path, b"two").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let plain = dir.path().join("plain");
            std::fs::write(&plain, b"").unwrap();
            let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
            assert_eq!(mode(&path), mode(&plain), "the mode File::create gives");
        }
        let err = write_whole(dir.path().join("no/such/out.json"), b"x").unwrap_err();
        assert!(err.to_string().contains("out.json"), "{err}");
    }

    #[cfg(unix)]
    #[test]
    fn a_device_is_written_not_replaced() {
        // Renaming onto /dev/full once replaced the device with the recording (as root).
        let err = write_whole("/dev/full", b"x").unwrap_err();
        assert_eq!(err.source.raw_os_error(), Some(28), "ENOSPC: {err}");
        let meta = std::fs::metadata("/dev/full").unwrap();
        assert!(!meta.is_file(), "/dev/full is still a device");
        write_whole("/dev/null", b"x").unwrap();
        assert!(!std::fs::metadata("/dev/null").unwrap().is_file());
        let dir = tempfile::tempdir().unwrap();
        let err = write_whole(dir.path(), b"x").unwrap_err();
        assert!(err.to_string().contains("is a folder"), "{err}");
    }

    #[test]
    fn an_unpersisted_file_is_deleted() {
        let dir = tempfile::tempdir().unwrap();
        let mut file = AtomicFile::create(dir.path().join("run.mcap")).unwrap();
        file.write_all(b"partial").unwrap();
        let temp = file.temp_path().to_path_buf();
        assert!(temp.exists() && temp.starts_with(dir.path()));
        drop(file);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
