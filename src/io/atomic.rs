//! Writing a file so that it is either there complete or not changed at all: the bytes go to a
//! hidden temporary file in the same folder, which is synced to disk and then renamed onto the
//! target (or, when replacing is not allowed, hard-linked to it, which fails if the target
//! appeared meanwhile). A full disk or any other write error leaves an existing file as it was
//! and removes the temporary one.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Why a file could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WriteError {
    /// The operating system refused (no space, no permission, no such folder …).
    #[error("{path}: cannot write: {cause}")]
    Io {
        /// The file that was to be written.
        path: PathBuf,
        /// What the operating system said.
        cause: std::io::Error,
    },
    /// The file exists and replacing it was not allowed.
    #[error("{path}: already exists; pass --force to overwrite it")]
    Exists {
        /// The file.
        path: PathBuf,
    },
}

/// Distinguishes temporary files of one process.
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes `bytes` to `path` atomically (see the module docs); an existing `path` is replaced only
/// when `overwrite`.
pub fn write_file(path: &Path, bytes: &[u8], overwrite: bool) -> Result<(), WriteError> {
    let err = |cause| WriteError::Io {
        path: path.to_path_buf(),
        cause,
    };
    if !overwrite && path.exists() {
        return Err(WriteError::Exists {
            path: path.to_path_buf(),
        });
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    let tmp = dir.join(format!(
        ".{name}.flangecal-{}-{}.tmp",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let result = (|| {
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        drop(f);
        if overwrite {
            std::fs::rename(&tmp, path)
        } else {
            std::fs::hard_link(&tmp, path).and_then(|()| std::fs::remove_file(&tmp))
        }
    })();
    match result {
        Ok(()) => {
            // Make the rename itself durable where the platform allows syncing a folder.
            if let Ok(d) = std::fs::File::open(dir) {
                let _ = d.sync_all();
            }
            Ok(())
        }
        Err(cause) => {
            let _ = std::fs::remove_file(&tmp);
            if cause.kind() == std::io::ErrorKind::AlreadyExists {
                Err(WriteError::Exists {
                    path: path.to_path_buf(),
                })
            } else {
                Err(err(cause))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_replaces_only_when_allowed_and_leaves_no_temporary_file() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("a.txt");
        write_file(&p, b"one", false).unwrap();
        assert!(matches!(
            write_file(&p, b"two", false),
            Err(WriteError::Exists { .. })
        ));
        assert_eq!(std::fs::read(&p).unwrap(), b"one");
        write_file(&p, b"three", true).unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"three");
        let names: Vec<_> = std::fs::read_dir(d.path()).unwrap().collect();
        assert_eq!(names.len(), 1);
        let e = write_file(&d.path().join("no/such/dir/x"), b"x", true)
            .unwrap_err()
            .to_string();
        assert!(e.contains("cannot write") && e.contains("x"), "{e}");
    }
}
