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

use regex::Regex;
use serde_json::{Map, Value};
use std::collections::HashMap;
use std::fmt;

/// Why a schema cannot be used.
#[derive(Clone, Debug, PartialEq)]
pub enum SchemaError {
    /// A schema is neither an object nor a boolean.
    NotASchema {
        /// Where (JSON pointer into the schema).
        at: String,
    },
    /// A keyword this validator does not implement.
    UnknownKeyword {
        /// Where.
        at: String,
        /// The keyword.
        keyword: String,
    },
    /// A known keyword with a value of the wrong shape.
    BadValue {
        /// Where.
        at: String,
        /// The keyword.
        keyword: String,
        /// What its value must be.
        expected: &'static str,
    },
    /// A `$ref` that is not a pointer into this document, or points at nothing.
    UnresolvedRef {
        /// Where.
        at: String,
        /// The reference.
        reference: String,
    },
    /// A `pattern` that does not compile.
    BadPattern {
        /// Where.
        at: String,
        /// The pattern.
        pattern: String,
        /// The regex compiler's message.
        message: String,
    },
}

impl fmt::Display for SchemaError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotASchema { at } => write!(f, "{at}: not a schema (object or boolean)"),
            Self::UnknownKeyword { at, keyword } => {
                write!(f, "{at}: keyword `{keyword}` is not supported")
            }
            Self::BadValue {
                at,
                keyword,
                expected,
            } => write!(f, "{at}: `{keyword}` must be {expected}"),
            Self::UnresolvedRef { at, reference } => {
                write!(
                    f,
                    "{at}: `$ref` {reference} does not resolve in this document"
                )
            }
            Self::BadPattern {
                at,
                pattern,
                message,
            } => write!(f, "{at}: pattern {pattern:?} does not compile: {message}"),
        }
    }
}

/// What an instance got wrong.
#[derive(Clone, Debug, PartialEq)]
pub enum ViolationKind {
    /// The `false` schema accepts nothing.
    False,
    /// Not of the allowed types.
    Type {
        /// The allowed type names.
        expected: Vec<String>,
        /// The instance's type.
        found: &'static str,
    },
    /// Not one of the `enum` values.
    Enum {
        /// The instance.
        found: Value,
    },
    /// Not the `const` value.
    Const {
        /// The value required.
        expected: Value,
        /// The instance.
        found: Value,
    },
    /// A required property is missing.
    Required {
        /// Its name.
        property: String,
    },
    /// A property that `additionalProperties: false` forbids.
    Additional {
        /// Its name.
        property: String,
    },
    /// Fewer items than `minItems`.
    MinItems {
        /// The bound.
        min: u64,
        /// The array's length.
        len: usize,
    },
    /// More items than `maxItems`.
    MaxItems {
        /// The bound.
        max: u64,
        /// The array's length.
        len: usize,
    },
    /// Below `minimum`.
    Minimum {
        /// The bound.
        bound: f64,
        /// The number.
        found: f64,
    },
    /// Not above `exclusiveMinimum`.
    ExclusiveMinimum {
        /// The bound.
        bound: f64,
        /// The number.
        found: f64,
    },
    /// Not below `exclusiveMaximum`.
    ExclusiveMaximum {
        /// The bound.
        bound: f64,
        /// The number.
        found: f64,
    },
    /// Shorter than `minLength` characters.
    MinLength {
        /// The bound.
        min: u64,
        /// The string's length in characters.
        len: usize,
    },
    /// Does not match `pattern`.
    Pattern {
        /// The pattern.
        pattern: String,
        /// The string.
        found: String,
    },
    /// Not exactly one `oneOf` branch matched.
    OneOf {
        /// How many did.
        matched: usize,
    },
    /// `$ref`s nested deeper than any sane schema (a reference cycle that consumes no data).
    TooDeep,
}

/// One violation: where in the instance, which schema keyword (its path through the schema,
/// `$ref`s included, as JSON Schema's keyword locations), what.
#[derive(Clone, Debug, PartialEq)]
pub struct Violation {
    /// JSON pointer into the instance (`""` for the whole document).
    pub instance: String,
    /// JSON pointer to the failing keyword in the schema.
    pub schema: String,
    /// What is wrong.
    pub kind: ViolationKind,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "at {:?} (schema {}): {:?}",
            self.instance, self.schema, self.kind
        )
    }
}

/// A checked schema, ready to validate instances.
#[derive(Debug)]
pub struct Schema {
    root: Value,
    /// Compiled patterns by their source text.
    patterns: HashMap<String, Regex>,
}

const ANNOTATIONS: [&str; 4] = ["$schema", "$comment", "title", "description"];
const TYPES: [&str; 7] = [
    "null", "boolean", "object", "array", "number", "integer", "string",
];
/// Nesting of schemas (through `$ref` and applicators) beyond which validation stops.
const MAX_DEPTH: usize = 200;

fn escape(token: &str) -> String {
    token.replace('~', "~0").replace('/', "~1")
}

fn type_name(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "boolean",
        Value::Object(_) => "object",
        Value::Array(_) => "array",
        Value::Number(_) => "number",
        Value::String(_) => "string",
    }
}

fn has_type(v: &Value, name: &str) -> bool {
    match (name, v) {
        ("integer", Value::Number(n)) => {
            n.is_i64() || n.is_u64() || n.as_f64().is_some_and(|x| x.fract() == 0.0)
        }
        _ => type_name(v) == name,
    }
}

/// JSON equality, with numbers equal when their values are (`1 == 1.0`).
pub fn json_eq(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => match (x.as_i64(), y.as_i64()) {
            (Some(p), Some(q)) => p == q,
            _ => match (x.as_u64(), y.as_u64()) {
                (Some(p), Some(q)) => p == q,
                _ => x.as_f64() == y.as_f64(),
            },
        },
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(p, q)| json_eq(p, q))
        }
        (Value::Object(x), Value::Object(y)) => {
            x.len() == y.len()
                && x.iter()
                    .all(|(k, p)| y.get(k).is_some_and(|q| json_eq(p, q)))
        }
        _ => a == b,
    }
}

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
fn resolve<'a>(root: &'a Value, reference: &str) -> Option<&'a Value> {
    let pointer = reference.strip_prefix('#')?;
    if pointer.is_empty() {
        return Some(root);
    }
    if !pointer.starts_with('/') {
        return None;
    }
    root.pointer(pointer)
}

fn bad(at: &str, keyword: &str, expected: &'static str) -> SchemaError {
    SchemaError::BadValue {
        at: at.to_string(),
        keyword: keyword.to_string(),
        expected,
    }
}

fn non_negative_integer(v: &Value) -> bool {
    v.as_u64().is_some()
}

fn check_schema(
    root: &Value,
    schema: &Value,
    at: &str,
    patterns: &mut HashMap<String, Regex>,
) -> Result<(), SchemaError> {
    let s = match schema {
        Value::Bool(_) => return Ok(()),
        Value::Object(s) => s,
        _ => return Err(SchemaError::NotASchema { at: at.to_string() }),
    };
    for (kw, v) in s {
        let here = format!("{at}/{}", escape(kw));
        match kw.as_str() {
            k if ANNOTATIONS.contains(&k) => {
                if !v.is_string() {
                    return Err(bad(at, kw, "a string"));
                }
            }
            "$defs" | "properties" => {
                let m = v.as_object().ok_or_else(|| bad(at, kw, "an object"))?;
                for (name, sub) in m {
                    check_schema(root, sub, &format!("{here}/{}", escape(name)), patterns)?;
                }
            }
            "$ref" => {
                let r = v.as_str().ok_or_else(|| bad(at, kw, "a string"))?;
                if resolve(root, r).is_none() {
                    return Err(SchemaError::UnresolvedRef {
                        at: at.to_string(),
                        reference: r.to_string(),
                    });
                }
            }
            "type" => {
                let ok_name = |n: &Value| n.as_str().is_some_and(|n| TYPES.contains(&n));
                let ok = match v {
                    Value::Array(a) => !a.is_empty() && a.iter().all(ok_name),
                    other => ok_name(other),
                };
                if !ok {
                    return Err(bad(at, kw, "a type name or a non-empty list of them"));
                }
            }
            "enum" => {
                if v.as_array().is_none_or(|a| a.is_empty()) {
                    return Err(bad(at, kw, "a non-empty array"));
                }
            }
            "const" => {}
            "required" => {
                if !v.as_array().is_some_and(|a| a.iter().all(Value::is_string)) {
                    return Err(bad(at, kw, "an array of strings"));
                }
            }
            "additionalProperties" | "items" | "if" | "then" | "else" => {
                check_schema(root, v, &here, patterns)?;
            }
            "minItems" | "maxItems" | "minLength" => {
                if !non_negative_integer(v) {
                    return Err(bad(at, kw, "a non-negative integer"));
                }
            }
            "minimum" | "exclusiveMinimum" | "exclusiveMaximum" => {
                if !v.is_number() {
                    return Err(bad(at, kw, "a number"));
                }
            }
            "pattern" => {
                let p = v.as_str().ok_or_else(|| bad(at, kw, "a string"))?;
                let re = Regex::new(p).map_err(|e| SchemaError::BadPattern {
                    at: at.to_string(),
                    pattern: p.to_string(),
                    message: e.to_string(),
                })?;
                patterns.insert(p.to_string(), re);
            }
            "oneOf" => {
                let a = v
                    .as_array()
                    .filter(|a| !a.is_empty())
                    .ok_or_else(|| bad(at, kw, "a non-empty array of schemas"))?;
                for (k, sub) in a.iter().enumerate() {
                    check_schema(root, sub, &format!("{here}/{k}"), patterns)?;
                }
            }
            _ => {
                return Err(SchemaError::UnknownKeyword {
                    at: at.to_string(),
                    keyword: kw.clone(),
                })
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn schema(s: Value) -> Schema {
        Schema::new(s).unwrap_or_else(|e| panic!("{e}"))
    }

    /// (schema, instance, valid?) for every keyword, each accepted and rejected at least once.
    #[test]
    fn every_keyword_accepts_and_rejects() {
        let cases = [
            (json!({"type": "integer"}), json!(3), true),
            (json!({"type": "integer"}), json!(3.0), true),
            (json!({"type": "integer"}), json!(3.5), false),
            (json!({"type": "integer"}), json!("3"), false),
            (json!({"type": ["number", "null"]}), json!(null), true),
            (json!({"type": ["number", "null"]}), json!(1e300), true),
            (json!({"type": ["number", "null"]}), json!(false), false),
            (json!({"type": "string"}), json!(1), false),
            (json!({"type": "object"}), json!([]), false),
            (json!({"type": "array"}), json!({}), false),
            (json!({"type": "boolean"}), json!(0), false),
            (json!({"enum": ["a", 1]}), json!("a"), true),
            (json!({"enum": ["a", 1]}), json!(1.0), true),
            (json!({"enum": ["a", 1]}), json!("A"), false),
            (json!({"const": 3}), json!(3.0), true),
            (json!({"const": 3}), json!(2), false),
            (json!({"const": ""}), json!(" "), false),
            (json!({"const": {"a": [1]}}), json!({"a": [1.0]}), true),
            (
                json!({"const": {"a": [1]}}),
                json!({"a": [1], "b": 0}),
                false,
            ),
            (json!({"required": ["a"]}), json!({"a": null}), true),
            (json!({"required": ["a"]}), json!({"b": 1}), false),
            (json!({"required": ["a"]}), json!("not an object"), true),
            (
                json!({"properties": {"a": {"type": "string"}}}),
                json!({"a": 1}),
                false,
            ),
            (
                json!({"properties": {"a": {}}, "additionalProperties": false}),
                json!({"a": 1}),
                true,
            ),
            (
                json!({"properties": {"a": {}}, "additionalProperties": false}),
                json!({"a": 1, "b": 2}),
                false,
            ),
            (
                json!({"additionalProperties": {"type": "number"}}),
                json!({"x": "s"}),
                false,
            ),
            (json!({"items": {"type": "number"}}), json!([1, 2.5]), true),
            (json!({"items": {"type": "number"}}), json!([1, "2"]), false),
            (json!({"minItems": 2, "maxItems": 2}), json!([1, 2]), true),
            (json!({"minItems": 2}), json!([1]), false),
            (json!({"maxItems": 2}), json!([1, 2, 3]), false),
            (json!({"minimum": 0}), json!(0), true),
            (json!({"minimum": 0}), json!(-1e-300), false),
            (json!({"exclusiveMinimum": 0}), json!(0), false),
            (json!({"exclusiveMinimum": 0}), json!(1e-300), true),
            (json!({"exclusiveMaximum": 1}), json!(1), false),
            (json!({"exclusiveMaximum": 1}), json!(0.999), true),
            (json!({"minLength": 2}), json!("é€"), true),
            (json!({"minLength": 2}), json!("é"), false),
            (json!({"pattern": "^a/[0-9]+$"}), json!("a/12"), true),
            (json!({"pattern": "^a/[0-9]+$"}), json!("a/12x"), false),
            (json!({"pattern": "b"}), json!("abc"), true),
            (json!({"pattern": "^x$"}), json!(5), true),
            (
                json!({"oneOf": [{"type": "null"}, {"type": "number"}]}),
                json!(1),
                true,
            ),
            (
                json!({"oneOf": [{"type": "number"}, {"type": "integer"}]}),
                json!(1),
                false,
            ),
            (json!({"oneOf": [{"type": "null"}]}), json!(1), false),
            (
                json!({"if": {"const": 1}, "then": {"type": "integer"}, "else": {"type": "string"}}),
                json!("s"),
                true,
            ),
            (
                json!({"if": {"const": 1}, "then": {"const": 2}}),
                json!(1),
                false,
            ),
            (
                json!({"if": {"const": 1}, "then": {"const": 2}, "else": {"type": "string"}}),
                json!(3),
                false,
            ),
            (
                json!({"$defs": {"n": {"type": "number"}}, "$ref": "#/$defs/n"}),
                json!("x"),
                false,
            ),
            (
                json!({"$defs": {"n": {"type": "number"}}, "$ref": "#/$defs/n", "minimum": 2}),
                json!(1),
                false,
            ),
            (
                json!({"$defs": {"a~b/c": {"const": 1}}, "$ref": "#/$defs/a~0b~1c"}),
                json!(1),
                true,
            ),
            (json!(true), json!({"anything": 1}), true),
            (json!(false), json!(null), false),
            (json!({"description": "only an annotation"}), json!(7), true),
        ];
        for (k, (s, inst, valid)) in cases.iter().enumerate() {
            let sch = schema(s.clone());
            let v = sch.validate(inst);
            assert_eq!(
                v.is_empty(),
                *valid,
                "case {k}: {s} on {inst}: {:?}",
                v.iter().map(ToString::to_string).collect::<Vec<_>>()
            );
        }
    }

    #[test]
    fn violations_name_the_place_and_the_keyword() {
        let s = schema(json!({
            "type": "object",
            "properties": {"a": {"type": "array", "items": {"$ref": "#/$defs/p"}}},
            "required": ["a", "b"],
            "additionalProperties": false,
            "$defs": {"p": {"type": "object", "properties": {"x": {"enum": [1]}}}}
        }));
        let v = s.validate(&json!({"a": [{"x": 1}, {"x": 2}], "c/d": 0}));
        assert_eq!(v.len(), 3, "{v:?}");
        assert!(v.contains(&Violation {
            instance: String::new(),
            schema: "#/required".into(),
            kind: ViolationKind::Required {
                property: "b".into()
            },
        }));
        assert!(v.contains(&Violation {
            instance: "/a/1/x".into(),
            schema: "#/properties/a/items/$ref/properties/x/enum".into(),
            kind: ViolationKind::Enum { found: json!(2) },
        }));
        assert!(v.contains(&Violation {
            instance: "/c~1d".into(),
            schema: "#/additionalProperties".into(),
            kind: ViolationKind::Additional {
                property: "c/d".into()
            },
        }));
    }

    #[test]
    fn unusable_schemas_are_refused() {
        let bad_schemas = [
            (
                json!({"patternProperties": {}}),
                "keyword `patternProperties`",
            ),
            (
                json!({"properties": {"a": {"prefixItems": []}}}),
                "keyword `prefixItems`",
            ),
            (json!({"type": "float"}), "`type` must be"),
            (json!({"type": []}), "`type` must be"),
            (json!({"enum": []}), "`enum` must be"),
            (json!({"required": [1]}), "`required` must be"),
            (json!({"minItems": -1}), "`minItems` must be"),
            (json!({"minimum": "0"}), "`minimum` must be"),
            (json!({"oneOf": []}), "`oneOf` must be"),
            (json!({"items": 3}), "not a schema"),
            (json!({"$ref": "#/$defs/missing"}), "does not resolve"),
            (json!({"$ref": "other.json#/x"}), "does not resolve"),
            (json!({"pattern": "("}), "does not compile"),
            (json!({"description": 1}), "`description` must be"),
            (json!([]), "not a schema"),
        ];
        for (s, needle) in bad_schemas {
            match Schema::new(s.clone()) {
                Ok(_) => panic!("{s} was accepted"),
                Err(e) => assert!(e.to_string().contains(needle), "{s}: {e}"),
            }
        }
    }

    #[test]
    fn a_reference_cycle_stops_instead_of_overflowing() {
        let s = schema(json!({"$defs": {"a": {"$ref": "#/$defs/a"}}, "$ref": "#/$defs/a"}));
        let v = s.validate(&json!(1));
        assert!(v.iter().any(|v| v.kind == ViolationKind::TooDeep), "{v:?}");
    }
}
