//! Typed errors of spec loading: every variant names the file, the key and what was expected.

use gaitspline_vocab::diagnostics::location as at;

/// Why a swimmer spec was rejected.
///
/// Every variant carries the `origin` (the file name, or whatever the caller passed as origin),
/// and all but [`SpecError::Io`] and [`SpecError::Syntax`] carry the dotted key path
/// (`"body.links"`, `"actuation.cometric[1][0]"`) and a description of what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpecError {
    /// The file could not be read.
    #[error("{origin}: cannot read the spec file: {message}")]
    Io {
        /// The path that was read.
        origin: String,
        /// The operating system's message.
        message: String,
    },
    /// The text is not valid TOML.
    #[error("{origin}:{line}:{column}: TOML syntax error: {message}")]
    Syntax {
        /// The file (or origin label).
        origin: String,
        /// 1-based line of the error.
        line: usize,
        /// 1-based column of the error.
        column: usize,
        /// The TOML parser's message.
        message: String,
    },
    /// A key that the format does not have.
    #[error("{}: unknown key `{key}`: expected {expected}", at(origin, *line))]
    UnknownKey {
        /// The file (or origin label).
        origin: String,
        /// 1-based line of the key, when known.
        line: Option<usize>,
        /// Dotted path of the unknown key.
        key: String,
        /// The keys allowed there.
        expected: String,
    },
    /// A required key is absent.
    #[error("{origin}: missing key `{key}`: expected {expected}")]
    MissingKey {
        /// The file (or origin label).
        origin: String,
        /// Dotted path of the missing key.
        key: String,
        /// What the key must hold.
        expected: String,
    },
    /// A key holds a value of the wrong type or an invalid value.
    #[error("{}: key `{key}`: expected {expected}, got {got}", at(origin, *line))]
    Invalid {
        /// The file (or origin label).
        origin: String,
        /// 1-based line of the value, when known.
        line: Option<usize>,
        /// Dotted path of the offending key (array elements as `key[i]`).
        key: String,
        /// What the key must hold.
        expected: String,
        /// What it holds.
        got: String,
    },
}

impl SpecError {
    /// The file (or origin label) the error refers to.
    pub fn origin(&self) -> &str {
        match self {
            SpecError::Io { origin, .. }
            | SpecError::Syntax { origin, .. }
            | SpecError::UnknownKey { origin, .. }
            | SpecError::MissingKey { origin, .. }
            | SpecError::Invalid { origin, .. } => origin,
        }
    }

    /// The dotted key path the error refers to, if it refers to one.
    pub fn key(&self) -> Option<&str> {
        match self {
            SpecError::Io { .. } | SpecError::Syntax { .. } => None,
            SpecError::UnknownKey { key, .. }
            | SpecError::MissingKey { key, .. }
            | SpecError::Invalid { key, .. } => Some(key),
        }
    }
}
