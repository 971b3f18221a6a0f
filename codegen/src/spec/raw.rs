//! The serde image of the TOML format (`deny_unknown_fields` everywhere) and the translation of
//! serde/TOML errors into [`SpecError`]s that name key, line and expectation.

use serde::Deserialize;

use super::error::SpecError;
use super::locate::{line_col, path_at};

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
        _ => "a valid value",
    }
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// Make serde's type names readable.
fn humanize(expected: &str) -> String {
    match expected.trim() {
        "usize" | "u64" | "i64" | "u32" | "i32" => "an integer".to_string(),
        "f64" | "f32" => "a number".to_string(),
        other => other.to_string(),
    }
}

/// Parse `src` into the raw serde image, translating every failure into a [`SpecError`].
pub(crate) fn parse(src: &str, origin: &str) -> Result<RawSpec, SpecError> {
    // Syntax first, so that semantic errors below can rely on a well-formed document.
    if let Err(e) = src.parse::<toml::Table>() {
        let (line, column) = e.span().map_or((1, 1), |s| line_col(src, s.start));
        return Err(SpecError::Syntax {
            origin: origin.to_string(),
            line,
            column,
            message: e.message().trim().lines().collect::<Vec<_>>().join("; "),
        });
    }
    toml::from_str::<RawSpec>(src).map_err(|e| translate(src, origin, &e))
}

fn translate(src: &str, origin: &str, e: &toml::de::Error) -> SpecError {
    let msg = e.message().trim();
    let span = e.span();
    let at_path = span.as_ref().map(|s| path_at(src, s)).unwrap_or_default();
    let line = span.as_ref().map(|s| line_col(src, s.start).0);
    let origin = origin.to_string();
    if let Some(rest) = msg.strip_prefix("unknown field `") {
        let (field, tail) = rest.split_once('`').unwrap_or((rest, ""));
        // The span may be the key itself or the enclosing table; make the path end in the key.
        let key = if at_path == field || at_path.ends_with(&format!(".{field}")) {
            at_path
        } else {
            join(&at_path, field)
        };
        let allowed = tail.trim_start_matches(',').trim();
        let allowed = allowed.strip_prefix("expected ").unwrap_or(allowed);
        let allowed = if allowed.contains("there are no fields") || allowed.is_empty() {
            "no keys here".to_string()
        } else {
            allowed.to_string()
        };
        let line = super::locate::line_of_path(src, &key).or(line);
        return SpecError::UnknownKey {
            origin,
            line,
            key,
            expected: allowed,
        };
    }
    if let Some(rest) = msg.strip_prefix("missing field `") {
        let field = rest.split('`').next().unwrap_or(rest);
        let key = join(&at_path, field);
        return SpecError::MissingKey {
            origin,
            expected: expectation(&key).to_string(),
            key,
        };
    }
    for prefix in ["invalid type: ", "invalid value: ", "invalid length "] {
        if let Some(rest) = msg.strip_prefix(prefix) {
            let (got, exp) = rest.rsplit_once(", expected ").unwrap_or((rest, ""));
            let known = expectation(&at_path);
            let expected = if known == "a valid value" {
                humanize(exp)
            } else {
                known.to_string()
            };
            let got = if prefix == "invalid length " {
                format!("length {got}")
            } else {
                got.to_string()
            };
            return SpecError::Invalid {
                origin,
                line,
                key: at_path,
                expected,
                got,
            };
        }
    }
    SpecError::Invalid {
        origin,
        line,
        expected: expectation(&at_path).to_string(),
        key: at_path,
        got: msg.to_string(),
    }
}
