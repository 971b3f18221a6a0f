//! The serde image of the gaits-file format (`deny_unknown_fields` on every table) and what
//! each key must hold, in words; the translation of TOML and serde failures into [`GaitError`]s
//! that name the key and its line is the shared one of `gaitspline_vocab::diagnostics`.

use gaitspline_vocab::diagnostics::{self, shape_of, TomlError, UNKNOWN_EXPECTATION};
use serde::Deserialize;

use super::error::GaitError;

/// The whole file: `[[gait]]` tables and nothing else.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFile {
    pub gait: Vec<RawGait>,
}

/// One `[[gait]]` table.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawGait {
    pub name: String,
    pub period: f64,
    pub offset: Vec<f64>,
    #[serde(default)]
    pub cos: Vec<Vec<f64>>,
    #[serde(default)]
    pub sin: Vec<Vec<f64>>,
}

/// What the key at `path` must hold, in words.
pub(super) fn expectation(path: &str) -> &'static str {
    match shape_of(path).as_str() {
        "" => "a gaits file: one or more [[gait]] tables",
        "gait" => "one or more [[gait]] tables",
        "gait[]" => "a [[gait]] table with name, period, offset and optionally cos, sin",
        "gait[].name" => "a string: the gait's name, not used by another gait",
        "gait[].period" => "a positive finite number: the gait's period",
        "gait[].offset" => "an array of finite numbers, one per joint",
        "gait[].cos" | "gait[].sin" => {
            "an array of rows, row k-1 holding harmonic k, each row one finite number per joint"
        }
        "gait[].cos[]" | "gait[].sin[]" => "a row: an array of finite numbers, one per joint",
        "gait[].offset[]" | "gait[].cos[][]" | "gait[].sin[][]" => "a finite number",
        _ => UNKNOWN_EXPECTATION,
    }
}

/// Parse `src` into the serde image, translating every failure into a [`GaitError`].
pub(super) fn parse(src: &str, origin: &str) -> Result<RawFile, GaitError> {
    diagnostics::parse(src, expectation).map_err(|e| {
        let origin = origin.to_owned();
        match e {
            TomlError::Syntax {
                line,
                column,
                message,
            } => GaitError::Syntax {
                origin,
                line,
                column,
                message,
            },
            TomlError::UnknownKey {
                line,
                key,
                expected,
            } => GaitError::UnknownKey {
                origin,
                line,
                key,
                expected,
            },
            TomlError::MissingKey {
                line,
                key,
                expected,
            } => GaitError::MissingKey {
                origin,
                line,
                key,
                expected,
            },
            TomlError::Invalid {
                line,
                key,
                expected,
                got,
            } => GaitError::WrongType {
                origin,
                line,
                key,
                expected,
                got,
            },
        }
    })
}

#[cfg(test)]
mod tests {
    use super::expectation;

    #[test]
    fn every_element_of_a_row_shares_its_words() {
        assert_eq!(expectation("gait[3].sin[1]"), expectation("gait[0].cos[9]"));
        assert_eq!(expectation("gait[1].offset[0]"), "a finite number");
    }
}
