//! Semantic checks of a parsed gaits file: serde image → [`DynGait`]s.

use super::error::GaitError;
use super::raw::{RawFile, RawGait};
use super::DynGait;
use gaitspline_vocab::diagnostics::SourceIndex;

/// The source (for line numbers, located only once something is wrong) and the origin label.
struct Cx<'a> {
    src: &'a str,
    origin: &'a str,
}

impl Cx<'_> {
    fn line(&self, key: &str) -> Option<usize> {
        SourceIndex::new(self.src).line_of(key)
    }

    fn empty(&self, key: String, expected: &'static str) -> GaitError {
        GaitError::Empty {
            origin: self.origin.to_owned(),
            line: self.line(&key),
            key,
            expected,
        }
    }

    /// `x` itself if finite.
    fn finite(&self, key: impl FnOnce() -> String, x: f64) -> Result<f64, GaitError> {
        if x.is_finite() {
            return Ok(x);
        }
        let key = key();
        Err(GaitError::NonFinite {
            origin: self.origin.to_owned(),
            line: self.line(&key),
            key,
            value: x,
        })
    }

    /// A row of `n` finite numbers (any length when `n` is `None`).
    fn row(&self, key: &str, row: &[f64], n: Option<usize>) -> Result<(), GaitError> {
        if let Some(n) = n.filter(|&n| n != row.len()) {
            return Err(GaitError::WrongLength {
                origin: self.origin.to_owned(),
                line: self.line(key),
                key: key.to_owned(),
                expected: n,
                found: row.len(),
            });
        }
        for (j, &x) in row.iter().enumerate() {
            self.finite(|| format!("{key}[{j}]"), x)?;
        }
        Ok(())
    }
}

/// Check every gait of `raw` (in file order; the first fault is reported).
pub(super) fn validate(raw: RawFile, src: &str, origin: &str) -> Result<Vec<DynGait>, GaitError> {
    let cx = Cx { src, origin };
    if raw.gait.is_empty() {
        return Err(cx.empty("gait".to_owned(), "at least one [[gait]] table"));
    }
    let mut gaits: Vec<DynGait> = Vec::with_capacity(raw.gait.len());
    for (i, g) in raw.gait.into_iter().enumerate() {
        let gait = validate_gait(&cx, i, g)?;
        if let Some(first) = gaits.iter().position(|h| h.name == gait.name) {
            let key = format!("gait[{i}].name");
            return Err(GaitError::DuplicateName {
                origin: origin.to_owned(),
                line: cx.line(&key),
                key,
                name: gait.name,
                first: format!("gait[{first}]"),
            });
        }
        gaits.push(gait);
    }
    Ok(gaits)
}

fn validate_gait(cx: &Cx<'_>, i: usize, g: RawGait) -> Result<DynGait, GaitError> {
    let key = |k: &str| format!("gait[{i}].{k}");
    if g.name.trim().is_empty() {
        return Err(cx.empty(key("name"), "a name that is not blank"));
    }
    let period = cx.finite(|| key("period"), g.period)?;
    if !(period > 0.0 && (core::f64::consts::TAU / period).is_finite()) {
        let key = key("period");
        return Err(GaitError::BadPeriod {
            origin: cx.origin.to_owned(),
            line: cx.line(&key),
            key,
            period,
        });
    }
    if g.offset.is_empty() {
        return Err(cx.empty(
            key("offset"),
            "an array of finite numbers, one per joint (at least one joint)",
        ));
    }
    cx.row(&key("offset"), &g.offset, None)?;
    let n = g.offset.len();
    for (series, rows) in [("cos", &g.cos), ("sin", &g.sin)] {
        for (k, row) in rows.iter().enumerate() {
            cx.row(&key(&format!("{series}[{k}]")), row, Some(n))?;
        }
    }
    Ok(DynGait {
        name: g.name,
        period,
        offset: g.offset,
        cos: g.cos,
        sin: g.sin,
    })
}
