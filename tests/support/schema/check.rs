//! The check of a schema before use: every keyword known, every value well formed, every
//! `$ref` resolvable, every pattern compilable.

use super::json::escape;
use super::{resolve, SchemaError, ANNOTATIONS, TYPES};
use regex::Regex;
use serde_json::Value;
use std::collections::HashMap;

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

pub(super) fn check_schema(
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
