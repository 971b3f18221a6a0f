//! Semantic validation: raw serde image → [`Spec`].

use gaitspline_vocab::diagnostics::SourceIndex;

use super::raw::{expectation, RawActuation, RawBody, RawFluid, RawSpec};
use super::{camel_case, Actuation, BaseFrame, Body, FluidSpec, Spec, SpecError, MAX_LINKS};

/// Rust keywords (strict, reserved and edition-dependent): a spec name becomes a module name.
const KEYWORDS: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern",
    "false", "fn", "for", "gen", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut",
    "pub", "ref", "return", "self", "Self", "static", "struct", "super", "trait", "true", "type",
    "unsafe", "use", "where", "while", "abstract", "become", "box", "do", "final", "macro",
    "override", "priv", "typeof", "unsized", "virtual", "yield", "try", "union",
];

/// Context for building errors: the source (for line numbers) and the origin label.
struct Cx<'a> {
    src: &'a str,
    origin: &'a str,
}

impl Cx<'_> {
    fn invalid(&self, key: &str, got: impl Into<String>) -> SpecError {
        self.invalid_with(key, expectation(key), got)
    }

    fn invalid_with(&self, key: &str, expected: &str, got: impl Into<String>) -> SpecError {
        SpecError::Invalid {
            origin: self.origin.to_string(),
            line: SourceIndex::new(self.src).line_of(key),
            key: key.to_string(),
            expected: expected.to_string(),
            got: got.into(),
        }
    }

    fn missing(&self, key: &str, expected: String) -> SpecError {
        SpecError::MissingKey {
            origin: self.origin.to_string(),
            key: key.to_string(),
            expected,
        }
    }

    fn unknown(&self, key: &str, expected: String) -> SpecError {
        SpecError::UnknownKey {
            origin: self.origin.to_string(),
            line: SourceIndex::new(self.src).line_of(key),
            key: key.to_string(),
            expected,
        }
    }

    /// A positive finite number.
    fn positive(&self, key: &str, x: f64) -> Result<f64, SpecError> {
        if x.is_finite() && x > 0.0 {
            Ok(x)
        } else {
            Err(self.invalid(key, format!("{x}")))
        }
    }
}

pub(crate) fn validate(raw: RawSpec, src: &str, origin: &str) -> Result<Spec, SpecError> {
    let cx = Cx { src, origin };
    let name = validate_name(&cx, raw.name)?;
    let body = validate_body(&cx, raw.body)?;
    let fluid = validate_fluid(&cx, raw.fluid)?;
    let actuation = validate_actuation(&cx, raw.actuation, body.links - 1)?;
    Ok(Spec {
        name,
        description: raw.description,
        body,
        fluid,
        actuation,
    })
}

fn validate_name(cx: &Cx<'_>, name: String) -> Result<String, SpecError> {
    let mut chars = name.chars();
    let well_formed = chars.next().is_some_and(|c| c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && name.len() <= 64;
    let type_name = camel_case(&name);
    if !well_formed || KEYWORDS.contains(&name.as_str()) || KEYWORDS.contains(&type_name.as_str()) {
        return Err(cx.invalid("name", format!("{name:?}")));
    }
    Ok(name)
}

fn validate_body(cx: &Cx<'_>, b: RawBody) -> Result<Body, SpecError> {
    let links = usize::try_from(b.links)
        .ok()
        .filter(|n| (2..=MAX_LINKS).contains(n))
        .ok_or_else(|| cx.invalid("body.links", b.links.to_string()))?;
    let weights = match b.link_lengths {
        None => vec![1.0; links],
        Some(w) => {
            if w.len() != links {
                return Err(cx.invalid_with(
                    "body.link_lengths",
                    &format!("an array of N = {links} positive finite numbers (one per link)"),
                    format!("{} entries", w.len()),
                ));
            }
            for (i, &x) in w.iter().enumerate() {
                cx.positive(&format!("body.link_lengths[{i}]"), x)?;
            }
            w
        }
    };
    let total_length = cx.positive("body.total_length", b.total_length)?;
    let aspect_ratio = cx.positive("body.aspect_ratio", b.aspect_ratio)?;
    let sum: f64 = weights.iter().sum();
    if !sum.is_finite() {
        return Err(cx.invalid("body.link_lengths", "lengths whose sum overflows"));
    }
    let link_lengths: Vec<f64> = weights.iter().map(|w| total_length * w / sum).collect();
    if link_lengths.iter().any(|l| !(l.is_finite() && *l > 0.0)) {
        return Err(cx.invalid(
            "body.link_lengths",
            "lengths that underflow or overflow once scaled to total_length",
        ));
    }
    let base_frame = match b.base_frame {
        None => BaseFrame::Center,
        Some(v) => base_frame(cx, &v, links)?,
    };
    Ok(Body {
        links,
        link_lengths,
        link_weights: weights,
        total_length,
        aspect_ratio,
        base_frame,
    })
}

fn base_frame(cx: &Cx<'_>, v: &toml::Value, links: usize) -> Result<BaseFrame, SpecError> {
    let key = "body.base_frame";
    let expected =
        format!("\"center\", \"tail\", \"head\", \"com-mean\" or a link index 1..={links}");
    let invalid = |got: String| cx.invalid_with(key, &expected, got);
    match v {
        toml::Value::String(s) => BaseFrame::from_name(s).ok_or_else(|| invalid(format!("{s:?}"))),
        toml::Value::Integer(k) => {
            BaseFrame::from_index(*k, links).ok_or_else(|| invalid(k.to_string()))
        }
        other => Err(invalid(describe(other))),
    }
}

fn validate_fluid(cx: &Cx<'_>, f: RawFluid) -> Result<FluidSpec, SpecError> {
    let viscous_keys = [
        ("drag_coefficient", f.drag_coefficient),
        ("drag_ratio", f.drag_ratio),
    ];
    let perfect_keys = [
        ("fluid_density", f.fluid_density),
        ("body_density", f.body_density),
    ];
    let (own, other) = match f.model.as_str() {
        "viscous" => (viscous_keys, perfect_keys),
        "perfect" => (perfect_keys, viscous_keys),
        m => return Err(cx.invalid("fluid.model", format!("{m:?}"))),
    };
    let own_names = format!("`{}` and `{}`", own[0].0, own[1].0);
    if let Some((k, _)) = other.iter().find(|(_, v)| v.is_some()) {
        return Err(cx.unknown(
            &format!("fluid.{k}"),
            format!("only {own_names} with model = {:?}", f.model),
        ));
    }
    let mut vals = [0.0; 2];
    for (slot, (k, v)) in vals.iter_mut().zip(own) {
        let key = format!("fluid.{k}");
        let v = v.ok_or_else(|| cx.missing(&key, expectation(&key).to_string()))?;
        *slot = cx.positive(&key, v)?;
    }
    Ok(match f.model.as_str() {
        "viscous" => FluidSpec::Viscous {
            drag_coefficient: vals[0],
            drag_ratio: vals[1],
        },
        _ => FluidSpec::Perfect {
            fluid_density: vals[0],
            body_density: vals[1],
        },
    })
}

fn validate_actuation(
    cx: &Cx<'_>,
    a: Option<RawActuation>,
    m: usize,
) -> Result<Actuation, SpecError> {
    let (cometric, limits) = match a {
        None => (None, None),
        Some(a) => (a.cometric, a.joint_limits),
    };
    let cometric = match cometric {
        None => identity(m),
        Some(v) => cometric_matrix(cx, &v, m)?,
    };
    let joint_limits = limits.map(|v| joint_limits(cx, &v, m)).transpose()?;
    Ok(Actuation {
        cometric,
        joint_limits,
    })
}

fn identity(m: usize) -> Vec<Vec<f64>> {
    (0..m)
        .map(|i| (0..m).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
        .collect()
}

/// A short description of a TOML value for "got …".
fn describe(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => format!("string {s:?}"),
        toml::Value::Integer(i) => format!("integer {i}"),
        toml::Value::Float(x) => format!("number {x}"),
        toml::Value::Boolean(b) => format!("boolean {b}"),
        toml::Value::Datetime(d) => format!("datetime {d}"),
        toml::Value::Array(a) => format!("an array of {} entries", a.len()),
        toml::Value::Table(_) => "a table".to_string(),
    }
}

fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        // Integers of any size are fine as matrix entries or limits.
        #[allow(clippy::cast_precision_loss)]
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

fn cometric_matrix(cx: &Cx<'_>, v: &toml::Value, m: usize) -> Result<Vec<Vec<f64>>, SpecError> {
    let key = "actuation.cometric";
    let expected = format!(
        "\"identity\" or a {m}x{m} symmetric positive definite matrix (array of {m} rows of {m} numbers)"
    );
    let rows = match v {
        toml::Value::String(s) if s == "identity" => return Ok(identity(m)),
        toml::Value::Array(rows) => rows,
        other => return Err(cx.invalid_with(key, &expected, describe(other))),
    };
    if rows.len() != m {
        return Err(cx.invalid_with(key, &expected, format!("{} rows", rows.len())));
    }
    let mut c = Vec::with_capacity(m);
    for (i, row) in rows.iter().enumerate() {
        let rkey = format!("{key}[{i}]");
        let toml::Value::Array(row) = row else {
            return Err(cx.invalid_with(&rkey, &expected, describe(row)));
        };
        if row.len() != m {
            return Err(cx.invalid_with(
                &rkey,
                &expected,
                format!("a row of {} entries", row.len()),
            ));
        }
        let mut r = Vec::with_capacity(m);
        for (j, x) in row.iter().enumerate() {
            let ekey = format!("{rkey}[{j}]");
            let x = number(x)
                .filter(|x| x.is_finite())
                .ok_or_else(|| cx.invalid_with(&ekey, "a finite number", describe(x)))?;
            r.push(x);
        }
        c.push(r);
    }
    for (i, row) in c.iter().enumerate() {
        for (j, &a) in row.iter().enumerate().take(i) {
            let b = c[j][i];
            if (a - b).abs() > 1e-12 * (a.abs() + b.abs()) {
                return Err(cx.invalid_with(
                    key,
                    &expected,
                    format!("an asymmetric matrix (entry [{i}][{j}] = {a} but [{j}][{i}] = {b})"),
                ));
            }
        }
    }
    if let Some(k) = cholesky_failure(&c) {
        return Err(cx.invalid_with(
            key,
            &expected,
            format!(
                "a matrix that is not positive definite (leading {k}x{k} minor is not positive)"
            ),
        ));
    }
    Ok(c)
}

/// The size of the first leading minor at which Cholesky fails, or `None` if the matrix is SPD.
fn cholesky_failure(c: &[Vec<f64>]) -> Option<usize> {
    let scale = c
        .iter()
        .enumerate()
        .map(|(i, r)| r[i].abs())
        .fold(0.0_f64, f64::max);
    // Rows of the lower-triangular factor, built one at a time.
    let mut l: Vec<Vec<f64>> = Vec::with_capacity(c.len());
    for (i, row) in c.iter().enumerate() {
        let mut li = Vec::with_capacity(i + 1);
        for (j, lj) in l.iter().enumerate() {
            let dot: f64 = li.iter().zip(lj).map(|(a, b)| a * b).sum();
            li.push((row[j] - dot) / lj[j]);
        }
        let d = row[i] - li.iter().map(|x| x * x).sum::<f64>();
        if d.is_nan() || d <= 1e-14 * scale || !d.is_finite() {
            return Some(i + 1);
        }
        li.push(d.sqrt());
        l.push(li);
    }
    None
}

fn joint_limits(cx: &Cx<'_>, v: &toml::Value, m: usize) -> Result<Vec<[f64; 2]>, SpecError> {
    let key = "actuation.joint_limits";
    let expected = format!(
        "[lo, hi] for all joints, or {m} pairs [[lo, hi], ...] (one per joint), with finite lo < hi"
    );
    let toml::Value::Array(items) = v else {
        return Err(cx.invalid_with(key, &expected, describe(v)));
    };
    let pair = |pkey: &str, items: &[toml::Value]| -> Result<[f64; 2], SpecError> {
        let nums: Option<Vec<f64>> = items.iter().map(number).collect();
        match nums.as_deref() {
            Some(&[lo, hi]) if lo.is_finite() && hi.is_finite() && lo < hi => Ok([lo, hi]),
            Some(&[lo, hi]) => Err(cx.invalid_with(pkey, &expected, format!("[{lo}, {hi}]"))),
            _ => Err(cx.invalid_with(
                pkey,
                &expected,
                format!(
                    "an array of {} entries that is not a pair of numbers",
                    items.len()
                ),
            )),
        }
    };
    if items.iter().all(|x| number(x).is_some()) {
        let p = pair(key, items)?;
        return Ok(vec![p; m]);
    }
    if items.len() != m {
        return Err(cx.invalid_with(key, &expected, format!("{} pairs", items.len())));
    }
    items
        .iter()
        .enumerate()
        .map(|(i, x)| {
            let pkey = format!("{key}[{i}]");
            match x {
                toml::Value::Array(p) => pair(&pkey, p),
                other => Err(cx.invalid_with(&pkey, &expected, describe(other))),
            }
        })
        .collect()
}
