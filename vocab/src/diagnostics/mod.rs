//! TOML diagnostics shared by the swimmer spec parser (`gaitspline_codegen::spec`) and the gaits
//! file parser (`gaitspline_solver::gait`): parse a document into a serde image with
//! `deny_unknown_fields`, and turn every TOML or serde failure into a [`TomlError`] that names
//! the dotted key (`body.links`, `gait[1].cos[0][2]`), its line and what was expected.
//!
//! Each format keeps its own error type (it adds the origin and its semantic errors) and its own
//! words for what each key must hold (the `expectation` passed to [`parse`]); the key and line
//! lookup ([`SourceIndex`], [`line_col`]) and the translation of the parser's messages are here.

mod locate;

pub use locate::{line_col, SourceIndex};

use serde::de::DeserializeOwned;

/// What [`parse`]'s `expectation` returns for a key it has no words for; [`parse`] then uses
/// the deserializer's own expectation ("an integer", "a number", …).
pub const UNKNOWN_EXPECTATION: &str = "a valid value";

/// Why a TOML document did not parse into its serde image. Lines are 1-based.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TomlError {
    /// The text is not valid TOML.
    #[error("{line}:{column}: TOML syntax error: {message}")]
    Syntax {
        /// Line of the error.
        line: usize,
        /// 1-based column of the error.
        column: usize,
        /// The TOML parser's message, on one line.
        message: String,
    },
    /// A key the format does not have.
    #[error("unknown key `{key}`: expected {expected}")]
    UnknownKey {
        /// Line of the key, when known.
        line: Option<usize>,
        /// Dotted path of the unknown key.
        key: String,
        /// The keys allowed there (`one of `a`, `b``), or `no keys here`.
        expected: String,
    },
    /// A required key is absent.
    #[error("missing key `{key}`: expected {expected}")]
    MissingKey {
        /// Line of the table that lacks the key; `None` for the top level (the whole file).
        line: Option<usize>,
        /// Dotted path of the missing key.
        key: String,
        /// What the key must hold.
        expected: String,
    },
    /// A value of the wrong type, or one the serde image rejects.
    #[error("key `{key}`: expected {expected}, got {got}")]
    Invalid {
        /// Line of the value, when known.
        line: Option<usize>,
        /// Dotted path of the value (array elements as `key[i]`).
        key: String,
        /// What the key must hold.
        expected: String,
        /// What it holds, in words (`a table`, `an array`, `string "x"`, `length 3`, …).
        got: String,
    },
}

/// `origin:line`, or `origin` without a line: how an error message starts.
pub fn location(origin: &str, line: Option<usize>) -> String {
    match line {
        Some(l) => format!("{origin}:{l}"),
        None => origin.to_owned(),
    }
}

/// `path.key`, or `key` at the top level (`path` empty).
pub fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_owned()
    } else {
        format!("{path}.{key}")
    }
}

/// `path` with every array index replaced by `[]`: `gait[1].cos[0][2]` → `gait[].cos[][]`, so
/// that an `expectation` can name every element of an array at once.
pub fn shape_of(path: &str) -> String {
    let mut out = String::with_capacity(path.len());
    let mut in_index = false;
    for c in path.chars() {
        match c {
            '[' => {
                in_index = true;
                out.push_str("[]");
            }
            ']' => in_index = false,
            _ if in_index => {}
            _ => out.push(c),
        }
    }
    out
}

/// Parse `src` into the serde image `T`, translating every failure into a [`TomlError`].
/// `expectation` says in words what the key at a dotted path must hold (or
/// [`UNKNOWN_EXPECTATION`]); it words missing and mistyped keys.
pub fn parse<T: DeserializeOwned>(
    src: &str,
    expectation: impl Fn(&str) -> &'static str,
) -> Result<T, TomlError> {
    // Syntax first, so that the errors below can rely on a well-formed document.
    if let Err(e) = src.parse::<toml::Table>() {
        let (line, column) = e.span().map_or((1, 1), |s| line_col(src, s.start));
        return Err(TomlError::Syntax {
            line,
            column,
            message: e.message().trim().lines().collect::<Vec<_>>().join("; "),
        });
    }
    toml::from_str::<T>(src).map_err(|e| translate(src, &e, &expectation))
}

/// Make the deserializer's type names readable.
fn humanize(expected: &str) -> String {
    match expected.trim() {
        "usize" | "u64" | "i64" | "u32" | "i32" => "an integer".to_owned(),
        "f64" | "f32" => "a number".to_owned(),
        other => other.to_owned(),
    }
}

fn translate(
    src: &str,
    e: &toml::de::Error,
    expectation: &impl Fn(&str) -> &'static str,
) -> TomlError {
    let index = SourceIndex::new(src);
    let msg = e.message().trim();
    let span = e.span();
    let at_path = span.as_ref().map(|s| index.path_at(s)).unwrap_or_default();
    let line = span.as_ref().map(|s| line_col(src, s.start).0);
    if let Some(rest) = msg.strip_prefix("unknown field `") {
        let (field, tail) = rest.split_once('`').unwrap_or((rest, ""));
        // The span may be the key itself or its table; make the path end in the key.
        let key = if at_path == field || at_path.ends_with(&format!(".{field}")) {
            at_path
        } else {
            join(&at_path, field)
        };
        let allowed = tail.trim_start_matches(',').trim();
        let allowed = allowed.strip_prefix("expected ").unwrap_or(allowed);
        let expected = if allowed.is_empty() || allowed.contains("there are no fields") {
            "no keys here".to_owned()
        } else {
            allowed.to_owned()
        };
        let line = index.line_of(&key).or(line);
        return TomlError::UnknownKey {
            line,
            key,
            expected,
        };
    }
    if let Some(rest) = msg.strip_prefix("missing field `") {
        let field = rest.split('`').next().unwrap_or(rest);
        let key = join(&at_path, field);
        // The line of the table that lacks the key; none for the top level (the whole file).
        let line = if at_path.is_empty() {
            None
        } else {
            index.line_of(&at_path).or(line)
        };
        return TomlError::MissingKey {
            line,
            expected: expectation(&key).to_owned(),
            key,
        };
    }
    for prefix in ["invalid type: ", "invalid value: ", "invalid length "] {
        if let Some(rest) = msg.strip_prefix(prefix) {
            let (got, exp) = rest.rsplit_once(", expected ").unwrap_or((rest, ""));
            let known = expectation(&at_path);
            let expected = if known == UNKNOWN_EXPECTATION {
                humanize(exp)
            } else {
                known.to_owned()
            };
            let got = match got {
                _ if prefix == "invalid length " => format!("length {got}"),
                "map" => "a table".to_owned(),
                "sequence" => "an array".to_owned(),
                _ => got.to_owned(),
            };
            return TomlError::Invalid {
                line,
                key: at_path,
                expected,
                got,
            };
        }
    }
    TomlError::Invalid {
        line,
        expected: expectation(&at_path).to_owned(),
        key: at_path,
        got: msg.to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Doc {
        a: i64,
        t: Option<Inner>,
    }

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Inner {
        xs: Vec<f64>,
    }

    fn expectation(path: &str) -> &'static str {
        match shape_of(path).as_str() {
            "a" => "an integer a",
            "t.xs" => "an array of numbers",
            _ => UNKNOWN_EXPECTATION,
        }
    }

    fn err(src: &str) -> TomlError {
        parse::<Doc>(src, expectation).unwrap_err()
    }

    #[test]
    fn shapes_drop_indices() {
        assert_eq!(shape_of("gait[12].cos[0][3]"), "gait[].cos[][]");
        assert_eq!(shape_of(""), "");
        assert_eq!(join("", "a"), "a");
        assert_eq!(join("t", "a"), "t.a");
        assert_eq!(location("f.toml", Some(3)), "f.toml:3");
        assert_eq!(location("f.toml", None), "f.toml");
    }

    #[test]
    fn every_failure_names_key_and_line() {
        assert!(parse::<Doc>("a = 1\n[t]\nxs = [1.0]\n", expectation).is_ok());
        assert!(matches!(
            err("a = 1\n[t\n"),
            TomlError::Syntax { line: 2, .. }
        ));
        assert!(matches!(
            err("a = 1\nb = 2\n"),
            TomlError::UnknownKey { line: Some(2), ref key, .. } if key == "b"
        ));
        assert_eq!(
            err("# nothing\n"),
            TomlError::MissingKey {
                line: None,
                key: "a".into(),
                expected: "an integer a".into()
            }
        );
        assert_eq!(
            err("a = 1\n[t]\n"),
            TomlError::MissingKey {
                line: Some(2),
                key: "t.xs".into(),
                expected: "an array of numbers".into()
            }
        );
        assert_eq!(
            err("a = 1\n[t]\nxs = 3\n"),
            TomlError::Invalid {
                line: Some(3),
                key: "t.xs".into(),
                expected: "an array of numbers".into(),
                got: "integer `3`".into()
            }
        );
        assert!(matches!(
            err("a = [1]\n"),
            TomlError::Invalid { ref key, ref got, .. } if key == "a" && got == "an array"
        ));
        // no words for the key: the deserializer's expectation, made readable
        assert!(matches!(
            err("a = 1\n[t]\nxs = [\"x\"]\n"),
            TomlError::Invalid { ref key, ref expected, .. }
                if key == "t.xs[0]" && expected == "a number"
        ));
    }
}
