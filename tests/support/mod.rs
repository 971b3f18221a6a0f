//! Helpers shared by integration tests (not a test target of its own).

pub mod schema;
