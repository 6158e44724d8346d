//! Files read within a size and written whole or not at all. [`read_text`] stops at a limit
//! (a domain file, a belief, a transcript or standard input that is `/dev/zero` is an error, not
//! gigabytes of memory). [`write_atomic`] writes to a new temporary file next to the target
//! (created with a random name, never through an existing file or link), flushes it to the
//! disk, then renames it over the target, so an interrupted run never leaves a torn file and a
//! link planted beside the target redirects nothing.
//!
//! ```
//! let path = std::env::temp_dir().join(format!("evoi-io-doc-{}.txt", std::process::id()));
//! evoi_io::write_atomic(&path, b"all or nothing").unwrap();
//! assert_eq!(std::fs::read(&path).unwrap(), b"all or nothing");
//! std::fs::remove_file(&path).unwrap();
//! ```

use std::io::{Read as _, Write as _};
use std::path::{Path, PathBuf};

/// FNV-1a, 64 bits, over bytes: a fingerprint that is the same on every platform, build and
/// run, to tell one input from another (not to resist forgery).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fnv1a(u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv1a {
    /// Adds `bytes` to the hash.
    pub fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }

    /// The hash of everything written so far.
    pub fn finish(&self) -> u64 {
        self.0
    }
}

/// A file that could not be read or written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IoError {
    /// Opening or reading failed (including text that is not UTF-8).
    #[error("{name}: cannot read: {source}")]
    Read {
        /// The file, as the caller names it.
        name: String,
        /// Why.
        source: std::io::Error,
    },
    /// More bytes than the limit.
    #[error("{name}: longer than {limit} bytes (the most read)")]
    TooLong {
        /// The file, as the caller names it.
        name: String,
        /// The limit in bytes.
        limit: u64,
    },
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

impl IoError {
    /// What went wrong, without the file's name (for errors that name the file themselves).
    pub fn reason(&self) -> String {
        match self {
            IoError::Read { source, .. } | IoError::Write { source, .. } | IoError::Rename { source, .. } => {
                source.to_string()
            }
            IoError::TooLong { limit, .. } => format!("longer than {limit} bytes (the most read)"),
        }
    }
}

/// The text of `path`, read only up to `limit` bytes: longer is [`IoError::TooLong`].
pub fn read_text(path: &Path, limit: u64) -> Result<String, IoError> {
    let name = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|source| IoError::Read { name: name.clone(), source })?;
    read_text_from(file, &name, limit)
}

/// The text of a reader (standard input, say), `name` naming it in errors, read only up to
/// `limit` bytes: longer is [`IoError::TooLong`].
pub fn read_text_from(reader: impl std::io::Read, name: &str, limit: u64) -> Result<String, IoError> {
    let mut text = String::new();
    reader
        .take(limit.saturating_add(1))
        .read_to_string(&mut text)
        .map_err(|source| IoError::Read { name: name.to_string(), source })?;
    if text.len() as u64 > limit {
        return Err(IoError::TooLong { name: name.to_string(), limit });
    }
    Ok(text)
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

    #[test]
    fn reads_stop_at_the_limit() {
        assert_eq!(read_text_from(&b"12345"[..], "five", 5).unwrap(), "12345");
        let long = read_text_from(&b"123456"[..], "six", 5).unwrap_err();
        assert!(matches!(long, IoError::TooLong { limit: 5, .. }), "{long}");
        assert!(matches!(read_text_from(&[0xff_u8][..], "bad", 5), Err(IoError::Read { .. })));
        // An endless stream: the read stops one byte past the limit.
        let endless = read_text_from(std::io::repeat(b'a'), "endless", 1 << 20).unwrap_err();
        assert_eq!(endless.to_string(), "endless: longer than 1048576 bytes (the most read)");
        #[cfg(unix)]
        assert!(matches!(read_text(Path::new("/dev/zero"), 1 << 20), Err(IoError::TooLong { .. })));
        assert!(matches!(read_text(Path::new("/no/such/file"), 10), Err(IoError::Read { .. })));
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
