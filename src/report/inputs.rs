//! What a report records so it can be reproduced: input files with their SHA-256, and when it
//! was written.

use sha2::{Digest, Sha256};
use std::path::Path;

/// SHA-256 of the file at `path`, lower-case hex.
pub fn file_sha256(path: &Path) -> std::io::Result<String> {
    let mut hasher = Sha256::new();
    let mut file = std::fs::File::open(path)?;
    std::io::copy(&mut file, &mut hasher)?;
    Ok(hasher
        .finalize()
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect())
}

/// `(label, "path (sha256 …)")` for a report's inputs; "(unreadable: …)" when it cannot be read.
pub fn file_entry(label: &str, path: &Path) -> (String, String) {
    let hash = match file_sha256(path) {
        Ok(h) => format!("sha256 {h}"),
        Err(e) => format!("unreadable: {e}"),
    };
    (label.to_string(), format!("{} ({hash})", path.display()))
}

/// A calibration report's inputs: the manifest `session` and every cloud of `cal` (relative
/// to the manifest) with their SHA-256, then `settings` (described by the caller).
pub fn session_inputs(
    session: &Path,
    cal: &crate::schema::CalibrationDoc,
    settings: String,
) -> Vec<(String, String)> {
    let base = session.parent().unwrap_or(Path::new("."));
    let mut inputs = vec![file_entry("session", session)];
    inputs.extend(
        cal.positions
            .iter()
            .map(|p| file_entry(&format!("cloud {}", p.name), &base.join(&p.cloud))),
    );
    inputs.push(("settings".into(), settings));
    inputs
}

/// A report's inputs: every cloud of `clouds` ("cloud 1", "cloud 2", …) with its SHA-256, then
/// `settings` (described by the caller).
pub fn cloud_inputs(clouds: &[std::path::PathBuf], settings: String) -> Vec<(String, String)> {
    let mut inputs: Vec<(String, String)> = clouds
        .iter()
        .enumerate()
        .map(|(i, c)| file_entry(&format!("cloud {}", i + 1), c))
        .collect();
    inputs.push(("settings".into(), settings));
    inputs
}

/// The time to stamp a report with: `SOURCE_DATE_EPOCH` (seconds, the reproducible-builds
/// convention) when set, else now.
pub fn generated_now() -> String {
    let secs = std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|v| v.trim().parse::<u64>().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs())
        });
    super::utc_timestamp(secs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sha256_of_the_fips_abc_vector() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("abc");
        std::fs::write(&p, "abc").unwrap();
        assert_eq!(
            file_sha256(&p).unwrap(),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }
}
