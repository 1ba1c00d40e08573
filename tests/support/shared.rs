//! Where the read-only data beside the clone is: `../shared/<sub>`. Absent, a test prints a
//! note and passes; but under CI (the `CI` environment variable set), where that folder is
//! always there, its absence is a failure.

use std::path::{Path, PathBuf};

/// `../shared/<sub>` when it exists; `None` (with a note) when it does not; a panic under CI.
pub fn shared_dir(sub: &str) -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared")
        .join(sub);
    if dir.is_dir() {
        return Some(dir);
    }
    if std::env::var_os("CI").is_some() {
        panic!(
            "{} is absent, but CI is set: the shared data must be beside the clone",
            dir.display()
        );
    }
    eprintln!(
        "note: {} is absent; tests that read it are skipped",
        dir.display()
    );
    None
}
