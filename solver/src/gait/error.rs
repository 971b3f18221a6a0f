//! Typed errors of gaits files and gait lookups.

use gaitspline_vocab::diagnostics::location as at;

/// Why a gaits file was rejected, or why a gait could not be taken from a [`GaitLibrary`].
///
/// Every file error carries the `origin` (the path, or the label the caller passed), and all
/// but [`GaitError::Io`] and [`GaitError::Syntax`] the dotted key it is about, with array
/// indices counted from 0: `gait[1].cos[0][2]` is joint 2 of the first harmonic's cosine row of
/// the second `[[gait]]` table. `line` is 1-based and present whenever the key (or, for a
/// missing key, its table) can be found in the text. The message says what was expected.
///
/// [`GaitLibrary`]: super::GaitLibrary
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GaitError {
    /// The file could not be read.
    #[error("{origin}: cannot read the gaits file: {message}")]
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
    /// A key the format does not have.
    #[error("{}: unknown key `{key}`: expected {expected}", at(origin, *line))]
    UnknownKey {
        /// The file (or origin label).
        origin: String,
        /// Line of the key.
        line: Option<usize>,
        /// Dotted path of the unknown key.
        key: String,
        /// The keys allowed there.
        expected: String,
    },
    /// A required key is absent.
    #[error("{}: missing key `{key}`: expected {expected}", at(origin, *line))]
    MissingKey {
        /// The file (or origin label).
        origin: String,
        /// Line of the table that lacks the key (its `[[gait]]` header).
        line: Option<usize>,
        /// Dotted path of the missing key.
        key: String,
        /// What the key must hold.
        expected: String,
    },
    /// A value of the wrong type (a string where a number belongs, a number where a row of
    /// numbers belongs, ...).
    #[error("{}: key `{key}`: expected {expected}, got {got}", at(origin, *line))]
    WrongType {
        /// The file (or origin label).
        origin: String,
        /// Line of the value.
        line: Option<usize>,
        /// Dotted path of the value.
        key: String,
        /// What the key must hold.
        expected: String,
        /// What it holds, in the TOML parser's words.
        got: String,
    },
    /// A row of coefficients whose length is not the gait's number of joints (the length of its
    /// `offset`).
    #[error(
        "{}: key `{key}`: expected {expected} entries (one per joint, as many as `offset` has), got {found}",
        at(origin, *line)
    )]
    WrongLength {
        /// The file (or origin label).
        origin: String,
        /// Line of the row.
        line: Option<usize>,
        /// Dotted path of the row, e.g. `gait[0].sin[1]`.
        key: String,
        /// The gait's number of joints.
        expected: usize,
        /// The row's length.
        found: usize,
    },
    /// A NaN or infinite number.
    #[error("{}: key `{key}`: expected a finite number, got {}", at(origin, *line), number(*value))]
    NonFinite {
        /// The file (or origin label).
        origin: String,
        /// Line of the number.
        line: Option<usize>,
        /// Dotted path of the number.
        key: String,
        /// The number.
        value: f64,
    },
    /// A finite period that is not positive, or so small that the frequency 2π/period overflows.
    #[error(
        "{}: key `{key}`: expected a positive period (with 2π/period finite), got {}",
        at(origin, *line),
        number(*period)
    )]
    BadPeriod {
        /// The file (or origin label).
        origin: String,
        /// Line of the period.
        line: Option<usize>,
        /// Dotted path, `gait[i].period`.
        key: String,
        /// The value given.
        period: f64,
    },
    /// A list or string that must not be empty is: no `[[gait]]` tables (`gait = []`), an
    /// `offset` without joints, a blank name.
    #[error("{}: key `{key}`: expected {expected}, got an empty value", at(origin, *line))]
    Empty {
        /// The file (or origin label).
        origin: String,
        /// Line of the value.
        line: Option<usize>,
        /// Dotted path of the value.
        key: String,
        /// What it must hold.
        expected: &'static str,
    },
    /// Two gaits of the same name.
    #[error(
        "{}: key `{key}`: expected a name no other gait has, got {name:?} (the name of `{first}`)",
        at(origin, *line)
    )]
    DuplicateName {
        /// The file (or origin label).
        origin: String,
        /// Line of the second use.
        line: Option<usize>,
        /// Dotted path of the second use, `gait[i].name`.
        key: String,
        /// The name.
        name: String,
        /// Dotted path of the gait that has it first, `gait[j]`.
        first: String,
    },
    /// No gait of that name in the library.
    #[error("no gait named {name:?} (available: {available:?})")]
    UnknownGait {
        /// The requested name.
        name: String,
        /// The names present.
        available: Vec<String>,
    },
    /// The gait has a different number of joints than the system.
    #[error("gait {gait:?} has {found} joints, the system has {expected}")]
    Dimension {
        /// The gait.
        gait: String,
        /// The system's dimension.
        expected: usize,
        /// The gait's dimension.
        found: usize,
    },
}

/// `x` in plain notation when that is short, in scientific notation otherwise.
fn number(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e16).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

impl GaitError {
    /// The file (or origin label) a file error refers to; `None` for lookup errors
    /// ([`GaitError::UnknownGait`], [`GaitError::Dimension`]).
    pub fn origin(&self) -> Option<&str> {
        match self {
            GaitError::Io { origin, .. }
            | GaitError::Syntax { origin, .. }
            | GaitError::UnknownKey { origin, .. }
            | GaitError::MissingKey { origin, .. }
            | GaitError::WrongType { origin, .. }
            | GaitError::WrongLength { origin, .. }
            | GaitError::NonFinite { origin, .. }
            | GaitError::BadPeriod { origin, .. }
            | GaitError::Empty { origin, .. }
            | GaitError::DuplicateName { origin, .. } => Some(origin),
            GaitError::UnknownGait { .. } | GaitError::Dimension { .. } => None,
        }
    }

    /// The dotted key the error is about, if it is about one.
    pub fn key(&self) -> Option<&str> {
        match self {
            GaitError::UnknownKey { key, .. }
            | GaitError::MissingKey { key, .. }
            | GaitError::WrongType { key, .. }
            | GaitError::WrongLength { key, .. }
            | GaitError::NonFinite { key, .. }
            | GaitError::BadPeriod { key, .. }
            | GaitError::Empty { key, .. }
            | GaitError::DuplicateName { key, .. } => Some(key),
            GaitError::Io { .. }
            | GaitError::Syntax { .. }
            | GaitError::UnknownGait { .. }
            | GaitError::Dimension { .. } => None,
        }
    }

    /// The 1-based line in the file, when known.
    pub fn line(&self) -> Option<usize> {
        match self {
            GaitError::Syntax { line, .. } => Some(*line),
            GaitError::UnknownKey { line, .. }
            | GaitError::MissingKey { line, .. }
            | GaitError::WrongType { line, .. }
            | GaitError::WrongLength { line, .. }
            | GaitError::NonFinite { line, .. }
            | GaitError::BadPeriod { line, .. }
            | GaitError::Empty { line, .. }
            | GaitError::DuplicateName { line, .. } => *line,
            GaitError::Io { .. } | GaitError::UnknownGait { .. } | GaitError::Dimension { .. } => {
                None
            }
        }
    }
}
