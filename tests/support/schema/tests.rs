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
