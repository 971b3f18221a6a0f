//! The serde image of the gaits-file format (`deny_unknown_fields` on every table) and the
//! translation of TOML and serde failures into [`GaitError`]s that name the key and its line.

use serde::Deserialize;

use super::error::GaitError;
use super::locate::{line_col, Index};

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

/// `path` with every array index replaced by `[]`: `gait[1].cos[0][2]` → `gait[].cos[][]`.
fn shape_of(path: &str) -> String {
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
        _ => "a valid value",
    }
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_owned()
    } else {
        format!("{path}.{key}")
    }
}

/// Parse `src` into the serde image, translating every failure into a [`GaitError`].
pub(super) fn parse(src: &str, origin: &str) -> Result<RawFile, GaitError> {
    // Syntax first, so that the errors below can rely on a well-formed document.
    if let Err(e) = src.parse::<toml::Table>() {
        let (line, column) = e.span().map_or((1, 1), |s| line_col(src, s.start));
        return Err(GaitError::Syntax {
            origin: origin.to_owned(),
            line,
            column,
            message: e.message().trim().lines().collect::<Vec<_>>().join("; "),
        });
    }
    toml::from_str::<RawFile>(src).map_err(|e| translate(src, origin, &e))
}

fn translate(src: &str, origin: &str, e: &toml::de::Error) -> GaitError {
    let index = Index::new(src);
    let msg = e.message().trim();
    let span = e.span();
    let at_path = span.as_ref().map(|s| index.path_at(s)).unwrap_or_default();
    let line = span.as_ref().map(|s| line_col(src, s.start).0);
    let origin = origin.to_owned();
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
        return GaitError::UnknownKey {
            origin,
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
        return GaitError::MissingKey {
            origin,
            line,
            expected: expectation(&key).to_owned(),
            key,
        };
    }
    for prefix in ["invalid type: ", "invalid value: ", "invalid length "] {
        if let Some(rest) = msg.strip_prefix(prefix) {
            let (got, _) = rest.rsplit_once(", expected ").unwrap_or((rest, ""));
            let got = match got {
                _ if prefix == "invalid length " => format!("length {got}"),
                "map" => "a table".to_owned(),
                "sequence" => "an array".to_owned(),
                _ => got.to_owned(),
            };
            return GaitError::WrongType {
                origin,
                line,
                expected: expectation(&at_path).to_owned(),
                key: at_path,
                got,
            };
        }
    }
    GaitError::WrongType {
        origin,
        line,
        expected: expectation(&at_path).to_owned(),
        key: at_path,
        got: msg.to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::{expectation, shape_of};

    #[test]
    fn shapes_drop_indices() {
        assert_eq!(shape_of("gait[12].cos[0][3]"), "gait[].cos[][]");
        assert_eq!(shape_of(""), "");
        assert_eq!(expectation("gait[3].sin[1]"), expectation("gait[0].cos[9]"));
        assert_eq!(expectation("gait[1].offset[0]"), "a finite number");
    }
}
