//! Compile-fail tests of `swimmer!`: each spec error is a compile error at the
//! macro's string literal that names the file, the key and what was expected.
//!
//! Bless changed messages with `TRYBUILD=overwrite cargo test -p gaitspline-macros-ui --test ui`.
//! `codegen/tests/frontend_parity.rs` checks that each `.stderr` holds exactly the front end's
//! message for its spec. The test has this small package of its own because trybuild checks the
//! cases against every dependency and dev-dependency of the package: the root's took 48 s.

#[test]
fn spec_errors_are_compile_errors_at_the_literal() {
    // trybuild compiles the cases in a scratch crate whose CARGO_MANIFEST_DIR is under target/;
    // resolve the specs against this package instead (trybuild issue 202).
    std::env::set_var(
        "GAITSPLINE_MANIFEST_DIR_OVERRIDE",
        env!("CARGO_MANIFEST_DIR"),
    );
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*.rs");
}
