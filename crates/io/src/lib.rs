//! Output files written whole or not at all: the bytes go to a new temporary file next to the
//! target (created with a random name, never through an existing file or link), are flushed to
//! the disk, and the file is then renamed over the target, so an interrupted run never leaves a
//! torn file and a link planted beside the target redirects nothing.
//!
//! ```
//! let path = std::env::temp_dir().join(format!("evoi-io-doc-{}.txt", std::process::id()));
//! evoi_io::write_atomic(&path, b"all or nothing").unwrap();
//! assert_eq!(std::fs::read(&path).unwrap(), b"all or nothing");
//! std::fs::remove_file(&path).unwrap();
//! ```

use std::io::Write as _;
use std::path::{Path, PathBuf};

/// A file that could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IoError {
    /// Creating or writing the temporary file failed.
    #[error("writing {path}: {source}")]
    Write {
        /// The directory of the temporary file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Renaming the temporary file over the target failed (the temporary file is removed).
    #[error("replacing {path}: {source}")]
    Rename {
        /// The target.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

/// Writes `contents` to `path` through a new temporary file in the same directory, synced to
/// the disk, and a rename; the directory is synced too where the system allows it.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), IoError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path.file_name().map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let write = |source| IoError::Write { path: dir.clone(), source };
    let mut tmp = tempfile::Builder::new()
        .prefix(&format!(".{name}."))
        .suffix(".tmp")
        .tempfile_in(&dir)
        .map_err(write)?;
    tmp.write_all(contents).map_err(write)?;
    tmp.as_file().sync_all().map_err(write)?;
    // On failure the temporary file is removed when `tmp` drops.
    tmp.persist(path).map_err(|e| IoError::Rename { path: path.to_path_buf(), source: e.error })?;
    // The rename itself reaches the disk with the directory (not every system can sync one).
    if let Ok(d) = std::fs::File::open(&dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_the_target_and_leaves_no_temporary_file() {
        let dir = std::env::temp_dir().join(format!("evoi-io-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("out.csv");
        std::fs::write(&target, b"old").unwrap();
        write_atomic(&target, b"new").unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
        let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names, [std::ffi::OsString::from("out.csv")]);
        let missing = dir.join("no-such-dir").join("x");
        assert!(matches!(write_atomic(&missing, b"x"), Err(IoError::Write { .. })));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn a_link_planted_beside_the_target_redirects_nothing() {
        // A link at the name the temporary file once had (`.NAME.tmp-PID`), pointing at a file
        // elsewhere: writing the target leaves that file as it was.
        let dir = std::env::temp_dir().join(format!("evoi-io-link-{}", std::process::id()));
        let elsewhere = std::env::temp_dir().join(format!("evoi-io-victim-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(&elsewhere, b"not yours").unwrap();
        let target = dir.join("t.json");
        std::os::unix::fs::symlink(&elsewhere, dir.join(format!(".t.json.tmp-{}", std::process::id())))
            .unwrap();
        write_atomic(&target, b"{}").unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"{}");
        assert_eq!(std::fs::read(&elsewhere).unwrap(), b"not yours");
        assert!(!std::fs::symlink_metadata(&target).unwrap().file_type().is_symlink());
        std::fs::remove_dir_all(&dir).unwrap();
        std::fs::remove_file(&elsewhere).unwrap();
    }
}
