//! What a schema (`SchemaError`) or an instance (`Violation`) got wrong.

use serde_json::Value;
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
