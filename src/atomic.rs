//! Atomic file output for the command line: [`gaitspline_codegen::atomic`] (the one
//! implementation, shared with the `build.rs` builder and `regen`) with its errors turned into
//! [`CliError`]s.

use crate::error::CliError;
use gaitspline_codegen::atomic::{self, AtomicWriteError, ProduceError};
use std::path::Path;

fn write_error(e: AtomicWriteError) -> CliError {
    CliError::Write {
        path: e.path,
        source: e.source,
    }
}

/// Write `bytes` to `path` atomically (creating parent directories).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    atomic::write_atomic(path, bytes).map_err(write_error)
}

/// Produce a file with a closure that writes to a given temporary path (for libraries such as
/// plotters that insist on a path), then rename it to `path`. A failing closure is a
/// [`CliError::Figure`] and leaves `path` untouched.
pub fn produce_atomic<F>(path: &Path, produce: F) -> Result<(), CliError>
where
    F: FnOnce(&Path) -> Result<(), String>,
{
    atomic::produce_atomic(path, produce).map_err(|e| match e {
        ProduceError::Produce { path, error } => CliError::Figure {
            path,
            message: error,
        },
        ProduceError::Write(e) => write_error(e),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_become_cli_errors_naming_the_file() {
        let dir = std::env::temp_dir().join(format!("gaitspline-atomic-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let target = dir.join("sub").join("a.txt");
        write_atomic(&target, b"one").unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "one");
        let below_a_file = target.join("b.txt");
        let err = write_atomic(&below_a_file, b"x").unwrap_err();
        assert!(
            matches!(&err, CliError::Write { path, .. } if *path == below_a_file),
            "{err}"
        );
        let failed = produce_atomic(&dir.join("b.png"), |_| Err("boom".into()));
        assert!(
            matches!(&failed, Err(CliError::Figure { message, .. }) if message == "boom"),
            "{failed:?}"
        );
        assert!(!dir.join("b.png").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
