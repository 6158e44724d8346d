//! Output files written whole or not at all: the bytes go to a temporary file next to the
//! target, which is then renamed over it, so an interrupted run never leaves a torn file.
//!
//! ```
//! let path = std::env::temp_dir().join(format!("evoi-io-doc-{}.txt", std::process::id()));
//! evoi_io::write_atomic(&path, b"all or nothing").unwrap();
//! assert_eq!(std::fs::read(&path).unwrap(), b"all or nothing");
//! std::fs::remove_file(&path).unwrap();
//! ```

use std::path::{Path, PathBuf};

/// A file that could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IoError {
    /// Writing the temporary file failed.
    #[error("writing {path}: {source}")]
    Write {
        /// The temporary file.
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

/// Writes `contents` to `path` through a temporary file in the same directory and a rename.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), IoError> {
    let name = path.file_name().map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    std::fs::write(&tmp, contents).map_err(|source| IoError::Write { path: tmp.clone(), source })?;
    std::fs::rename(&tmp, path).map_err(|source| {
        let _ = std::fs::remove_file(&tmp);
        IoError::Rename { path: path.to_path_buf(), source }
    })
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
}
