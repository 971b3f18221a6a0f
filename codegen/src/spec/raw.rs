//! The serde image of the TOML format (`deny_unknown_fields` everywhere) and what each key must
//! hold, in words; the translation of serde/TOML errors into [`SpecError`]s that name key, line
//! and expectation is the shared one of `gaitspline_vocab::diagnostics`.

use gaitspline_vocab::diagnostics::{self, TomlError, UNKNOWN_EXPECTATION};
use serde::Deserialize;

use super::error::SpecError;

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSpec {
    pub name: String,
    pub description: Option<String>,
    pub body: RawBody,
    pub fluid: RawFluid,
    pub actuation: Option<RawActuation>,
}

/// `[body]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawBody {
    pub links: i64,
    pub link_lengths: Option<Vec<f64>>,
    pub total_length: f64,
    pub aspect_ratio: f64,
    pub base_frame: Option<toml::Value>,
}

/// `[fluid]`: one flat table; which parameters are allowed depends on `model`, checked later.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawFluid {
    pub model: String,
    pub drag_coefficient: Option<f64>,
    pub drag_ratio: Option<f64>,
    pub fluid_density: Option<f64>,
    pub body_density: Option<f64>,
}

/// `[actuation]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawActuation {
    pub cometric: Option<toml::Value>,
    pub joint_limits: Option<toml::Value>,
}

/// What each key must hold, in words (used by missing-key and wrong-type errors).
pub(crate) fn expectation(path: &str) -> &'static str {
    // Array elements share their key's description.
    let base = path.split('[').next().unwrap_or(path);
    match base {
        "name" => "a name matching [A-Za-z][A-Za-z0-9_]* (at most 64 characters, not a Rust keyword)",
        "description" => "a string",
        "body" => "a table [body] with links, total_length, aspect_ratio and optionally link_lengths, base_frame",
        "body.links" => "an integer number of links N with 2 <= N <= 16",
        "body.link_lengths" => "an array of N positive finite numbers (relative link lengths)",
        "body.total_length" => "a positive finite number (sum of the link lengths)",
        "body.aspect_ratio" => "a positive finite number (semi-minor / semi-major axis of each elliptical link)",
        "body.base_frame" => "\"center\", \"tail\", \"head\", \"com-mean\" or a link index 1..=N",
        "fluid" => "a table [fluid] with model = \"viscous\" or \"perfect\" and its parameters",
        "fluid.model" => "\"viscous\" or \"perfect\"",
        "fluid.drag_coefficient" => "a positive finite number (longitudinal drag per unit length)",
        "fluid.drag_ratio" => "a positive finite number (lateral / longitudinal drag)",
        "fluid.fluid_density" => "a positive finite number",
        "fluid.body_density" => "a positive finite number (areal density of the links)",
        "actuation" => "a table [actuation] with optional cometric and joint_limits",
        "actuation.cometric" => "\"identity\" or an (N-1)x(N-1) symmetric positive definite matrix (array of rows)",
        "actuation.joint_limits" => "[lo, hi] for all joints, or one [lo, hi] pair per joint, with finite lo < hi",
        _ => UNKNOWN_EXPECTATION,
    }
}

/// Parse `src` into the raw serde image, translating every failure into a [`SpecError`].
pub(crate) fn parse(src: &str, origin: &str) -> Result<RawSpec, SpecError> {
    diagnostics::parse(src, expectation).map_err(|e| {
        let origin = origin.to_string();
        match e {
            TomlError::Syntax {
                line,
                column,
                message,
            } => SpecError::Syntax {
                origin,
                line,
                column,
                message,
            },
            TomlError::UnknownKey {
                line,
                key,
                expected,
            } => SpecError::UnknownKey {
                origin,
                line,
                key,
                expected,
            },
            // A spec's missing-key message names no line (the gaits file's names its table's).
            TomlError::MissingKey { key, expected, .. } => SpecError::MissingKey {
                origin,
                key,
                expected,
            },
            TomlError::Invalid {
                line,
                key,
                expected,
                got,
            } => SpecError::Invalid {
                origin,
                line,
                key,
                expected,
                got,
            },
        }
    })
}
