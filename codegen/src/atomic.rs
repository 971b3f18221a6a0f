//! Atomic file output, shared by the `build.rs` [`Builder`](crate::Builder), the `regen` binary
//! and the `gaitspline` command line.
//!
//! Every write goes to a hidden temporary sibling of the target (same directory, so the same
//! file system), is flushed to disk, and is then renamed over the target. A reader therefore
//! sees either the old file or the complete new one, never a half-written file, even when the
//! writer is interrupted. On failure the temporary is removed (best effort) and the target is
//! left as it was.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// An atomic write that failed: which file, and the I/O error.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct AtomicWriteError {
    /// The target file.
    pub path: PathBuf,
    /// What the operating system said.
    #[source]
    pub source: std::io::Error,
}

/// [`produce_atomic`] failed: either the producer reported an error (nothing was written) or
/// the file system did.
#[derive(Debug, thiserror::Error)]
pub enum ProduceError<E> {
    /// The closure that writes the temporary file failed; the target is untouched.
    #[error("cannot produce {}: {error}", path.display())]
    Produce {
        /// The target file.
        path: PathBuf,
        /// The producer's error.
        error: E,
    },
    /// Creating the directory or renaming the temporary over the target failed.
    #[error(transparent)]
    Write(#[from] AtomicWriteError),
}

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// The temporary sibling used while writing `path`: hidden (leading dot), unique per process
/// and call, in the same directory as `path`, and ending in `path`'s extension (if any) so
/// that a library choosing a format by extension picks the target's.
pub fn temp_path_for(path: &Path) -> PathBuf {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".to_string());
    let mut tmp = format!(".{name}.tmp-{}-{n}", std::process::id());
    if let Some(ext) = path.extension() {
        tmp.push('.');
        tmp.push_str(&ext.to_string_lossy());
    }
    match path.parent().filter(|p| !p.as_os_str().is_empty()) {
        Some(p) => p.join(tmp),
        None => PathBuf::from(tmp),
    }
}

fn create_parent(path: &Path) -> Result<(), AtomicWriteError> {
    match path.parent().filter(|p| !p.as_os_str().is_empty()) {
        Some(dir) => std::fs::create_dir_all(dir).map_err(|source| AtomicWriteError {
            path: path.to_path_buf(),
            source,
        }),
        None => Ok(()),
    }
}

/// Write `bytes` to `path` atomically, creating missing parent directories.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), AtomicWriteError> {
    create_parent(path)?;
    let tmp = temp_path_for(path);
    let result = std::fs::File::create(&tmp)
        .and_then(|mut f| f.write_all(bytes).and_then(|()| f.sync_all()))
        .and_then(|()| std::fs::rename(&tmp, path));
    if result.is_err() {
        // Best effort: the temporary does not exist if creating it failed.
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(|source| AtomicWriteError {
        path: path.to_path_buf(),
        source,
    })
}

/// Like [`write_atomic`], but leave the file alone (not even touching its modification time)
/// when it already holds exactly `bytes`, so that cargo does not rebuild its dependants.
/// Returns whether the file was written.
pub fn write_if_changed(path: &Path, bytes: &[u8]) -> Result<bool, AtomicWriteError> {
    if std::fs::read(path).is_ok_and(|old| old == bytes) {
        return Ok(false);
    }
    write_atomic(path, bytes).map(|()| true)
}

/// Produce `path` with a closure that insists on writing a file itself (a plotting library,
/// say): the closure gets the temporary path ([`temp_path_for`], which keeps `path`'s
/// extension); on success the temporary is renamed over `path`. Missing parent directories are
/// created.
pub fn produce_atomic<E, F>(path: &Path, produce: F) -> Result<(), ProduceError<E>>
where
    F: FnOnce(&Path) -> Result<(), E>,
{
    create_parent(path)?;
    let tmp = temp_path_for(path);
    if let Err(error) = produce(&tmp) {
        let _ = std::fs::remove_file(&tmp);
        return Err(ProduceError::Produce {
            path: path.to_path_buf(),
            error,
        });
    }
    std::fs::rename(&tmp, path).map_err(|source| {
        let _ = std::fs::remove_file(&tmp);
        ProduceError::Write(AtomicWriteError {
            path: path.to_path_buf(),
            source,
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("gaitspline-atomic-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn temporaries_are_hidden_siblings_unique_per_call_with_the_extension() {
        let target = Path::new("out/fig.svg");
        let (a, b) = (temp_path_for(target), temp_path_for(target));
        assert_ne!(a, b);
        for t in [&a, &b] {
            assert_eq!(t.parent(), target.parent());
            assert_eq!(t.extension().unwrap(), "svg");
            let name = t.file_name().unwrap().to_str().unwrap();
            assert!(name.starts_with(".fig.svg.tmp-"), "{name}");
        }
        let bare = temp_path_for(Path::new("Makefile"));
        assert!(bare.parent().unwrap().as_os_str().is_empty());
        let name = bare.to_str().unwrap();
        assert!(name.starts_with(".Makefile.tmp-"), "{name}");
    }

    #[test]
    fn write_creates_directories_replaces_and_leaves_no_temporaries() {
        let dir = scratch("write");
        let path = dir.join("sub").join("a.txt");
        write_atomic(&path, b"one").unwrap();
        write_atomic(&path, b"two").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        assert_eq!(names(&dir.join("sub")), ["a.txt"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn unchanged_content_is_not_rewritten() {
        let dir = scratch("unchanged");
        let path = dir.join("a.rs");
        assert!(write_if_changed(&path, b"same").unwrap());
        let before = std::fs::metadata(&path).unwrap().modified().unwrap();
        std::thread::sleep(std::time::Duration::from_millis(20));
        assert!(!write_if_changed(&path, b"same").unwrap());
        let after = std::fs::metadata(&path).unwrap().modified().unwrap();
        assert_eq!(before, after);
        assert!(write_if_changed(&path, b"other").unwrap());
        assert_eq!(std::fs::read(&path).unwrap(), b"other");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn writing_below_a_regular_file_is_an_error_naming_the_target() {
        let dir = scratch("blocked");
        std::fs::create_dir_all(&dir).unwrap();
        let blocker = dir.join("blocker");
        std::fs::write(&blocker, b"x").unwrap();
        let target = blocker.join("a.rs");
        let err = write_atomic(&target, b"y").unwrap_err();
        assert_eq!(err.path, target);
        assert!(err.to_string().contains("blocker/a.rs"), "{err}");
        assert_eq!(names(&dir), ["blocker"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn produce_keeps_the_extension_and_a_failed_producer_leaves_nothing() {
        let dir = scratch("produce");
        let target = dir.join("fig.svg");
        produce_atomic(&target, |tmp| {
            assert_eq!(tmp.extension().unwrap(), "svg");
            assert_ne!(tmp, target.as_path());
            std::fs::write(tmp, b"<svg/>")
        })
        .unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"<svg/>");
        let failed = produce_atomic(&dir.join("b.png"), |tmp| {
            std::fs::write(tmp, b"partial").unwrap();
            Err("boom")
        });
        assert!(
            matches!(failed, Err(ProduceError::Produce { error: "boom", .. })),
            "{failed:?}"
        );
        assert_eq!(names(&dir), ["fig.svg"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
