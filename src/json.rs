//! The command line's JSON output: the version of its formats and the one writer every command
//! uses (`inspect --json`, `transition --json`, `codegen-stats --json`, `landscape`'s file and
//! the demo's `summary.json` and per-transition files).

use crate::atomic::write_atomic;
use crate::error::CliError;
use serde::Serialize;
use std::path::Path;

/// The version of the JSON formats written by `inspect --json`, `transition --json`,
/// `landscape` and the demo (see `docs/formats.md` and the schemas in `docs/schemas/`).
///
/// 3: `inspect --json`, the demo's `summary.json` and its per-transition files carry the
/// version too, and `summary.json` names the formulation as the command line does
/// (`well-posed` / `paper`).
///
/// 4: the demo's `summary.json` names the swimmers' number of links (`links`, `demo --links`).
pub const SCHEMA_VERSION: u32 = 4;

/// Where [`write_json`] writes a document.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JsonOut<'a> {
    /// Standard output, followed by a newline.
    Stdout,
    /// A file, written atomically ([`write_atomic`]: a temporary file renamed into place,
    /// parent directories created), without a trailing newline.
    File(&'a Path),
}

/// Write `value` as pretty-printed JSON to `out`. `what` names the document in the
/// [`CliError::Serialize`] of a value that cannot be serialized.
pub fn write_json<T: Serialize + ?Sized>(
    out: JsonOut<'_>,
    what: &str,
    value: &T,
) -> Result<(), CliError> {
    let text = serde_json::to_string_pretty(value).map_err(|e| CliError::Serialize {
        what: what.to_owned(),
        message: e.to_string(),
    })?;
    match out {
        JsonOut::Stdout => {
            println!("{text}");
            Ok(())
        }
        JsonOut::File(path) => write_atomic(path, text.as_bytes()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn files_hold_the_pretty_document_and_failures_name_it() {
        let dir = std::env::temp_dir().join(format!("gaitspline-json-{}", std::process::id()));
        let path = dir.join("sub").join("doc.json");
        let doc = serde_json::json!({ "schema_version": SCHEMA_VERSION, "xs": [1.0, 2.5] });
        write_json(JsonOut::File(&path), "doc", &doc).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text, serde_json::to_string_pretty(&doc).unwrap());
        assert!(!text.ends_with('\n'));
        std::fs::remove_dir_all(&dir).unwrap();

        // a map with non-string keys cannot be JSON
        let bad: std::collections::BTreeMap<(u8, u8), u8> = [((1, 2), 3)].into();
        let err = write_json(JsonOut::Stdout, "the bad map", &bad).unwrap_err();
        assert!(
            matches!(&err, CliError::Serialize { what, .. } if what == "the bad map"),
            "{err}"
        );
    }
}
