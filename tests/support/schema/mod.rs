//! A validator for exactly the part of JSON Schema (draft 2020-12) that `docs/schemas/` uses.
//!
//! A full validator crate costs more compile time than the rest of the test suite's
//! dependencies together, so the tests carry this one. It knows these keywords and refuses a
//! schema that uses any other (so a schema cannot silently rely on a keyword nothing checks):
//!
//! - annotations, ignored: `$schema`, `$comment`, `title`, `description`;
//! - `$defs`, and `$ref` to a JSON pointer inside the same document (`#/$defs/name`), applied
//!   together with its sibling keywords as in 2020-12;
//! - `type` (one name or a list), `enum`, `const` (numbers compare by value: `1` equals `1.0`);
//! - objects: `properties`, `required`, `additionalProperties` (a boolean or a schema);
//! - arrays: `items` (one schema for every item), `minItems`, `maxItems`;
//! - numbers: `minimum`, `exclusiveMinimum`, `exclusiveMaximum`;
//! - strings: `minLength` (in characters), `pattern` (an unanchored search, as in JSON Schema;
//!   the patterns used are plain enough that ECMA-262 and the `regex` crate agree on them);
//! - `oneOf`, and `if` / `then` / `else`.
//!
//! As the standard says, a keyword for one type ignores instances of another (`minItems` says
//! nothing about a string); `type` is what rejects them.
//!
//! One concept per file: [`error`] (what a schema or an instance got wrong), [`json`] (JSON
//! value helpers), [`check`] (the check of a schema before use), this file (validation).

mod check;
mod error;
mod json;
#[cfg(test)]
mod tests;

pub use error::{SchemaError, Violation, ViolationKind};
pub use json::json_eq;

use check::check_schema;
use json::{escape, has_type, type_name};
use regex::Regex;
use serde_json::{Map, Value};
use std::collections::HashMap;

/// A checked schema, ready to validate instances.
#[derive(Debug)]
pub struct Schema {
    root: Value,
    /// Compiled patterns by their source text.
    patterns: HashMap<String, Regex>,
}

pub(super) const ANNOTATIONS: [&str; 4] = ["$schema", "$comment", "title", "description"];
pub(super) const TYPES: [&str; 7] = [
    "null", "boolean", "object", "array", "number", "integer", "string",
];
/// Nesting of schemas (through `$ref` and applicators) beyond which validation stops.
const MAX_DEPTH: usize = 200;

impl Schema {
    /// Check `root` (every keyword known, every value well formed, every `$ref` resolvable,
    /// every pattern compilable) and prepare it.
    pub fn new(root: Value) -> Result<Self, SchemaError> {
        let mut patterns = HashMap::new();
        check_schema(&root, &root, "#", &mut patterns)?;
        Ok(Self { root, patterns })
    }

    /// Every violation of the schema by `instance` (empty when it is valid).
    pub fn validate(&self, instance: &Value) -> Vec<Violation> {
        let mut out = Vec::new();
        self.check(&self.root, "#", instance, "", 0, &mut out);
        out
    }

    fn check(
        &self,
        schema: &Value,
        spath: &str,
        inst: &Value,
        ipath: &str,
        depth: usize,
        out: &mut Vec<Violation>,
    ) {
        let push = |out: &mut Vec<Violation>, kw: &str, kind| {
            out.push(Violation {
                instance: ipath.to_string(),
                schema: format!("{spath}/{kw}"),
                kind,
            })
        };
        if depth > MAX_DEPTH {
            push(out, "", ViolationKind::TooDeep);
            return;
        }
        let s = match schema {
            Value::Bool(true) => return,
            Value::Object(s) => s,
            // Only booleans and objects pass `Schema::new`.
            _ => {
                push(out, "", ViolationKind::False);
                return;
            }
        };
        if let Some(Value::String(r)) = s.get("$ref") {
            if let Some(target) = resolve(&self.root, r) {
                let p = format!("{spath}/$ref");
                self.check(target, &p, inst, ipath, depth + 1, out);
            }
        }
        if let Some(t) = s.get("type") {
            let names: Vec<String> = match t {
                Value::String(n) => vec![n.clone()],
                Value::Array(a) => a
                    .iter()
                    .filter_map(|n| n.as_str().map(String::from))
                    .collect(),
                _ => Vec::new(),
            };
            if !names.iter().any(|n| has_type(inst, n)) {
                push(
                    out,
                    "type",
                    ViolationKind::Type {
                        expected: names,
                        found: type_name(inst),
                    },
                );
            }
        }
        if let Some(Value::Array(options)) = s.get("enum") {
            if !options.iter().any(|o| json_eq(o, inst)) {
                push(
                    out,
                    "enum",
                    ViolationKind::Enum {
                        found: inst.clone(),
                    },
                );
            }
        }
        if let Some(c) = s.get("const") {
            if !json_eq(c, inst) {
                push(
                    out,
                    "const",
                    ViolationKind::Const {
                        expected: c.clone(),
                        found: inst.clone(),
                    },
                );
            }
        }
        match inst {
            Value::Object(o) => self.check_object(s, spath, o, ipath, depth, out),
            Value::Array(a) => self.check_array(s, spath, a, ipath, depth, out),
            Value::Number(n) => {
                let x = n.as_f64().unwrap_or(f64::NAN);
                let bound = |kw: &str| s.get(kw).and_then(Value::as_f64);
                if let Some(b) = bound("minimum").filter(|b| x < *b) {
                    push(
                        out,
                        "minimum",
                        ViolationKind::Minimum { bound: b, found: x },
                    );
                }
                if let Some(b) = bound("exclusiveMinimum").filter(|b| x <= *b) {
                    push(
                        out,
                        "exclusiveMinimum",
                        ViolationKind::ExclusiveMinimum { bound: b, found: x },
                    );
                }
                if let Some(b) = bound("exclusiveMaximum").filter(|b| x >= *b) {
                    push(
                        out,
                        "exclusiveMaximum",
                        ViolationKind::ExclusiveMaximum { bound: b, found: x },
                    );
                }
            }
            Value::String(text) => {
                let len = text.chars().count();
                if let Some(min) = s.get("minLength").and_then(Value::as_u64) {
                    if (len as u64) < min {
                        push(out, "minLength", ViolationKind::MinLength { min, len });
                    }
                }
                if let Some(Value::String(p)) = s.get("pattern") {
                    if self.patterns.get(p).is_some_and(|re| !re.is_match(text)) {
                        push(
                            out,
                            "pattern",
                            ViolationKind::Pattern {
                                pattern: p.clone(),
                                found: text.clone(),
                            },
                        );
                    }
                }
            }
            Value::Null | Value::Bool(_) => {}
        }
        if let Some(Value::Array(branches)) = s.get("oneOf") {
            let matched = branches
                .iter()
                .enumerate()
                .filter(|(k, b)| {
                    let mut scratch = Vec::new();
                    let p = format!("{spath}/oneOf/{k}");
                    self.check(b, &p, inst, ipath, depth + 1, &mut scratch);
                    scratch.is_empty()
                })
                .count();
            if matched != 1 {
                push(out, "oneOf", ViolationKind::OneOf { matched });
            }
        }
        if let Some(cond) = s.get("if") {
            let mut scratch = Vec::new();
            self.check(
                cond,
                &format!("{spath}/if"),
                inst,
                ipath,
                depth + 1,
                &mut scratch,
            );
            let branch = if scratch.is_empty() { "then" } else { "else" };
            if let Some(b) = s.get(branch) {
                self.check(b, &format!("{spath}/{branch}"), inst, ipath, depth + 1, out);
            }
        }
    }

    fn check_object(
        &self,
        s: &Map<String, Value>,
        spath: &str,
        o: &Map<String, Value>,
        ipath: &str,
        depth: usize,
        out: &mut Vec<Violation>,
    ) {
        if let Some(Value::Array(req)) = s.get("required") {
            for name in req.iter().filter_map(Value::as_str) {
                if !o.contains_key(name) {
                    out.push(Violation {
                        instance: ipath.to_string(),
                        schema: format!("{spath}/required"),
                        kind: ViolationKind::Required {
                            property: name.to_string(),
                        },
                    });
                }
            }
        }
        let props = s.get("properties").and_then(Value::as_object);
        for (name, v) in o {
            let child = format!("{ipath}/{}", escape(name));
            match props.and_then(|p| p.get(name)) {
                Some(ps) => {
                    let p = format!("{spath}/properties/{}", escape(name));
                    self.check(ps, &p, v, &child, depth + 1, out);
                }
                None => match s.get("additionalProperties") {
                    Some(Value::Bool(false)) => out.push(Violation {
                        instance: child,
                        schema: format!("{spath}/additionalProperties"),
                        kind: ViolationKind::Additional {
                            property: name.clone(),
                        },
                    }),
                    Some(extra) => {
                        let p = format!("{spath}/additionalProperties");
                        self.check(extra, &p, v, &child, depth + 1, out);
                    }
                    None => {}
                },
            }
        }
    }

    fn check_array(
        &self,
        s: &Map<String, Value>,
        spath: &str,
        a: &[Value],
        ipath: &str,
        depth: usize,
        out: &mut Vec<Violation>,
    ) {
        let mut push = |kw: &str, kind| {
            out.push(Violation {
                instance: ipath.to_string(),
                schema: format!("{spath}/{kw}"),
                kind,
            })
        };
        if let Some(min) = s.get("minItems").and_then(Value::as_u64) {
            if (a.len() as u64) < min {
                push("minItems", ViolationKind::MinItems { min, len: a.len() });
            }
        }
        if let Some(max) = s.get("maxItems").and_then(Value::as_u64) {
            if a.len() as u64 > max {
                push("maxItems", ViolationKind::MaxItems { max, len: a.len() });
            }
        }
        if let Some(items) = s.get("items") {
            let p = format!("{spath}/items");
            for (k, v) in a.iter().enumerate() {
                self.check(items, &p, v, &format!("{ipath}/{k}"), depth + 1, out);
            }
        }
    }
}

/// The value `reference` (`#` or `#/a/b…`, RFC 6901 escapes) points at in `root`.
pub(super) fn resolve<'a>(root: &'a Value, reference: &str) -> Option<&'a Value> {
    let pointer = reference.strip_prefix('#')?;
    if pointer.is_empty() {
        return Some(root);
    }
    if !pointer.starts_with('/') {
        return None;
    }
    root.pointer(pointer)
}
