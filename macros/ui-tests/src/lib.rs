//! The `swimmer!` macro with its test hook on (`test-manifest-dir-override`), for the
//! compile-fail cases of `tests/ui.rs`: trybuild compiles them in a scratch crate that can name
//! only this package, so the macro is re-exported here.

pub use gaitspline_macros::swimmer;
