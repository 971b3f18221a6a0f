//! The `swimmer!` proc-macro: a thin layer over `gaitspline-codegen`.
//!
//! Use it through the umbrella crate, `gaitspline::swimmer!`. The expansion is done by
//! `gaitspline_codegen::expand::swimmer`, which runs the same front end (parse → validate →
//! derive → emit) as the `build.rs` way in (`gaitspline_codegen::Builder`) and the committed
//! `gaitspline-generated` crate, so all three accept and reject exactly the same specs, with the
//! same messages (`codegen/tests/frontend_parity.rs` checks this on a table of specs, and
//! `macros/ui-tests/tests/ui.rs` checks the compile errors).

/// Define a swimmer type from a spec file at compile time.
///
/// ```ignore
/// gaitspline::swimmer!("specs/my_swimmer.toml");
///
/// use gaitspline::solver::{Geometry, GeometryJet, Level};
/// let mut jet = GeometryJet::<f64, 2>::default();
/// MySwimmer.eval(&[0.3, -0.2], Level::Curvature, &mut jet)?;
/// ```
///
/// - The path is relative to the directory of the calling crate's `Cargo.toml`
///   (`CARGO_MANIFEST_DIR`); an absolute path is used as is. The spec format is described in
///   `specs/README.md`.
/// - The expansion is one unit struct named after the spec (`name = "my_swimmer"` →
///   `MySwimmer`) implementing `gaitspline::solver::Geometry<N>` with `N` = links − 1, plus an
///   `include_bytes!` of the spec so that cargo re-expands the macro when the file changes.
/// - The emitted code names the solver as `::gaitspline::solver`, so the calling crate depends
///   on `gaitspline`. (A crate that depends on `gaitspline-solver` alone uses the `build.rs`
///   `Builder` with `solver_path("::gaitspline_solver")` instead.)
/// - A spec that cannot be read, is not valid TOML or fails validation is a compile error at the
///   string literal naming the file, the line where known, the key and what was expected:
///
/// ```text
/// error: specs/bad.toml:9: unknown key `body.segments`: expected one of `links`, …
///  --> src/lib.rs:1:20
///   |
/// 1 | gaitspline::swimmer!("specs/bad.toml");
///   |                      ^^^^^^^^^^^^^^^^
/// ```
///
/// Deriving the geometry runs the computer algebra at compile time: a few seconds for the
/// bundled three- and four-link swimmers. The macro never panics.
#[proc_macro]
pub fn swimmer(input: proc_macro::TokenStream) -> proc_macro::TokenStream {
    gaitspline_codegen::expand::swimmer(input.into()).into()
}
