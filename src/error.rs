//! The command line's typed errors and their exit codes.
//!
//! Every failure the CLI can report is a [`CliError`]. Bad input (a missing file, a malformed
//! spec or number list, an unknown system, an option value out of range) exits with code 2; a
//! failure while doing the work (a geometry that fails at the start shape, a default time
//! penalty that is not positive, a solver that did not converge, an I/O error while writing
//! results) exits with code 1.

use std::path::PathBuf;

/// Exit code for bad input (usage errors, unreadable or invalid files).
pub const EXIT_BAD_INPUT: i32 = 2;
/// Exit code for a failure while doing the requested work.
pub const EXIT_FAILURE: i32 = 1;

/// What went wrong in a CLI command.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// A file that the command reads does not exist or cannot be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A spec file failed to parse or validate.
    #[error("invalid spec: {message}")]
    Spec {
        /// The front end's message (it names the file and the key).
        message: String,
    },
    /// A gaits file failed to parse or validate, or names no such gait.
    #[error("gaits: {message}")]
    Gaits {
        /// The gait library's message.
        message: String,
    },
    /// A `--shape` list (or another number list) is not a comma-separated list of numbers.
    #[error("malformed {what} {input:?}: entry {index} ({entry:?}) is not a finite number")]
    MalformedList {
        /// Which option, e.g. `--shape`.
        what: &'static str,
        /// The whole argument as given.
        input: String,
        /// 1-based index of the offending entry.
        index: usize,
        /// The offending entry.
        entry: String,
    },
    /// A shape has the wrong number of joint angles for the system.
    #[error("--shape has {got} joint angles, but {system} has {expected} joints ({links} links)")]
    ShapeLength {
        /// The system's name.
        system: String,
        /// How many angles the system needs.
        expected: usize,
        /// Its number of links.
        links: usize,
        /// How many were given.
        got: usize,
    },
    /// `--system NAME` names no bundled system.
    #[error("unknown system {name:?}; bundled systems: {known}")]
    UnknownSystem {
        /// The name given.
        name: String,
        /// Comma-separated bundled names.
        known: String,
    },
    /// A value given on the command line is outside its allowed range.
    #[error("invalid value for {option}: {message}")]
    InvalidValue {
        /// The option, e.g. `--start-phase`.
        option: &'static str,
        /// What was wrong.
        message: String,
    },
    /// The cost kind does not fit the system (e.g. a torque cost without an effort geometry).
    #[error("{message}")]
    Unsupported {
        /// What is unsupported.
        message: String,
    },
    /// Evaluating the geometry failed at the given shape.
    #[error("geometry evaluation failed: {message}")]
    Geometry {
        /// The geometry error's message.
        message: String,
    },
    /// The computation failed before a transition could be solved (the target gait's mean cost
    /// rate, the default time penalty, is not positive and finite; an internal dimension
    /// mismatch).
    #[error("the computation failed: {message}")]
    Computation {
        /// The solver's message.
        message: String,
    },
    /// The solver could not produce a converged transition.
    #[error("transition did not converge: {reason}")]
    NotConverged {
        /// The solver's reason.
        reason: String,
    },
    /// Writing an output file failed.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Drawing a figure failed.
    #[error("cannot draw figure {path}: {message}")]
    Figure {
        /// The figure file.
        path: PathBuf,
        /// The plotting backend's message.
        message: String,
    },
    /// Serializing results failed.
    #[error("cannot serialize {what}: {message}")]
    Serialize {
        /// What was being serialized.
        what: String,
        /// The serializer's message.
        message: String,
    },
    /// Some (not all) demo transitions failed; the outputs were written.
    #[error("{failed} of {total} demo transitions did not converge (results were written)")]
    DemoIncomplete {
        /// Non-converged count.
        failed: usize,
        /// Total count.
        total: usize,
    },
}

impl CliError {
    /// The process exit code for this error: 2 for bad input, 1 for failures.
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Read { .. }
            | CliError::Spec { .. }
            | CliError::Gaits { .. }
            | CliError::MalformedList { .. }
            | CliError::ShapeLength { .. }
            | CliError::UnknownSystem { .. }
            | CliError::InvalidValue { .. }
            | CliError::Unsupported { .. } => EXIT_BAD_INPUT,
            CliError::Geometry { .. }
            | CliError::Computation { .. }
            | CliError::NotConverged { .. }
            | CliError::Write { .. }
            | CliError::Figure { .. }
            | CliError::Serialize { .. }
            | CliError::DemoIncomplete { .. } => EXIT_FAILURE,
        }
    }
}

/// Parse a comma-separated list of finite numbers, e.g. `0.5,-0.3`.
pub fn parse_number_list(what: &'static str, input: &str) -> Result<Vec<f64>, CliError> {
    let trimmed = input.trim();
    if trimmed.is_empty() {
        return Err(CliError::MalformedList {
            what,
            input: input.to_string(),
            index: 1,
            entry: String::new(),
        });
    }
    trimmed
        .split(',')
        .enumerate()
        .map(|(i, entry)| {
            let e = entry.trim();
            match e.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(CliError::MalformedList {
                    what,
                    input: input.to_string(),
                    index: i + 1,
                    entry: e.to_string(),
                }),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn number_lists_parse_and_reject() {
        assert_eq!(
            parse_number_list("--shape", " 0.5, -0.3 ").unwrap(),
            vec![0.5, -0.3]
        );
        for (bad, idx) in [("0.5,,1", 2), ("a", 1), ("1,nan", 2), ("", 1), ("1,inf", 2)] {
            match parse_number_list("--shape", bad) {
                Err(CliError::MalformedList { index, .. }) => assert_eq!(index, idx, "{bad}"),
                other => panic!("{bad}: {other:?}"),
            }
        }
    }
}
