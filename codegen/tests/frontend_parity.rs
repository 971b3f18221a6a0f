//! The three ways in run one front end, so they must accept and reject the same specs with the
//! same messages. Data-driven over a table of good specs, every file in `tests/bad_specs/`, the
//! trybuild specs in `../macros/ui-tests/tests/ui/specs/` and a missing file:
//!
//! - `frontend::generate_from_path`, `Builder::compile` and `expand::swimmer_in` (the body of
//!   `swimmer!`) agree on accept/reject and on the error message (the macro resolves its
//!   literal against the crate directory; the other two are given that same path);
//! - accepted specs give the same code: the builder's file is the front end's code byte for
//!   byte, the macro's expansion is the front end's code (with the macro's solver path) plus the
//!   `include_bytes!` that tracks the spec;
//! - each trybuild `.stderr` in `../macros/ui-tests/tests/ui/` is exactly the front end's message for its spec,
//!   at the macro's string literal (so the compiled macro agrees too).

use gaitspline_codegen::emit::EmitOptions;
use gaitspline_codegen::expand::{swimmer_in, MACRO_SOLVER_PATH};
use gaitspline_codegen::frontend::generate_from_path;
use gaitspline_codegen::Builder;
use proc_macro2::Span;
use std::path::{Path, PathBuf};

/// Specs every way in must accept (relative to this crate's directory).
const GOOD: &[&str] = &[
    "../specs/three_link_perfect.toml",
    "../specs/three_link_viscous.toml",
    "../examples/buildrs-swimmer/specs/four_link_tapered.toml",
];

/// Rejected paths besides `tests/bad_specs/*.toml` and `../macros/ui-tests/tests/ui/specs/*.toml`.
const MISSING: &[&str] = &[
    "tests/bad_specs/does_not_exist.toml",
    "no/such/dir/spec.toml",
];

fn crate_dir() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn toml_files(dir: &str) -> Vec<String> {
    let mut files: Vec<String> = std::fs::read_dir(crate_dir().join(dir))
        .unwrap_or_else(|e| panic!("{dir}: {e}"))
        .map(|e| e.expect("readable dir entry").file_name())
        .filter_map(|n| n.to_str().map(str::to_string))
        .filter(|n| n.ends_with(".toml"))
        .map(|n| format!("{dir}/{n}"))
        .collect();
    files.sort();
    files
}

fn scratch_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gaitspline-parity-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// What one way in made of a spec: the code (normalized for comparison) or the message.
#[derive(Debug, PartialEq)]
enum Outcome {
    Code(String),
    Rejected(String),
}

fn via_frontend(path: &Path, opts: &EmitOptions) -> Outcome {
    match generate_from_path(path, opts) {
        Ok(g) => Outcome::Code(g.code),
        Err(e) => Outcome::Rejected(e.to_string()),
    }
}

fn via_builder(path: &Path, out: &Path) -> Outcome {
    let builder = Builder::new()
        .spec(path)
        .emit_rerun_if_changed(false)
        .out_dir(out);
    match builder.compile() {
        Err(e) => Outcome::Rejected(e.to_string()),
        Ok(()) => {
            let files: Vec<PathBuf> = std::fs::read_dir(out)
                .expect("the builder created its output directory")
                .map(|e| e.expect("readable dir entry").path())
                .collect();
            assert_eq!(
                files.len(),
                1,
                "{}: builder wrote {files:?}",
                path.display()
            );
            let code = std::fs::read_to_string(&files[0]).expect("readable output");
            std::fs::remove_dir_all(out).expect("scratch dir removable");
            Outcome::Code(code)
        }
    }
}

/// The macro's expansion, with the spec-tracking `include_bytes!` checked and stripped, as a
/// token string; or its error message.
fn via_macro(path: &str) -> Outcome {
    let lit = syn::LitStr::new(path, Span::call_site());
    match swimmer_in(&lit, crate_dir()) {
        Err(e) => Outcome::Rejected(e.to_string()),
        Ok(tokens) => {
            let mut file: syn::File = syn::parse2(tokens).expect("the expansion parses as items");
            let first = file.items.remove(0);
            let tracked = quote::quote!(#first).to_string();
            let abs = crate_dir().join(path);
            assert!(
                tracked.contains("include_bytes")
                    && tracked.contains(&format!("{:?}", abs.to_str().expect("utf-8 path"))),
                "{path}: the first item should track the spec, got {tracked}"
            );
            let items = file.items;
            Outcome::Code(quote::quote!(#(#items)*).to_string())
        }
    }
}

/// The front end's code as tokens, in the macro's normalization.
fn tokens_of(code: &str) -> String {
    let file: syn::File = syn::parse_str(code).expect("emitted code parses");
    let items = file.items;
    quote::quote!(#(#items)*).to_string()
}

fn check(path: &str, expect_accept: bool, failures: &mut Vec<String>) {
    let resolved = crate_dir().join(path);
    let fe = via_frontend(&resolved, &EmitOptions::default());
    let fe_macro = via_frontend(
        &resolved,
        &EmitOptions::default().with_solver_path(MACRO_SOLVER_PATH),
    );
    let out = scratch_dir(&path.replace(['/', '.'], "_"));
    let b = via_builder(&resolved, &out);
    let m = via_macro(path);
    match (&fe, &fe_macro, &b, &m) {
        (Outcome::Code(fe), Outcome::Code(fe_macro), Outcome::Code(b), Outcome::Code(m)) => {
            if !expect_accept {
                failures.push(format!("{path}: accepted, expected a rejection"));
            }
            if fe != b {
                failures.push(format!("{path}: the builder's file differs from the front end's code"));
            }
            if *m != tokens_of(fe_macro) {
                failures.push(format!("{path}: the macro's expansion differs from the front end's code"));
            }
            if fe == fe_macro || !fe_macro.contains("::gaitspline::solver::") {
                failures.push(format!("{path}: the solver path option has no effect"));
            }
        }
        (Outcome::Rejected(fe), Outcome::Rejected(fe_macro), Outcome::Rejected(b), Outcome::Rejected(m)) => {
            if expect_accept {
                failures.push(format!("{path}: rejected, expected acceptance: {fe}"));
            }
            if !(fe == fe_macro && fe == b && fe == m) {
                failures.push(format!(
                    "{path}: messages differ:\n  frontend: {fe}\n  builder:  {b}\n  macro:    {m}"
                ));
            }
            if !fe.contains(&resolved.display().to_string()) {
                failures.push(format!("{path}: the message does not name the file: {fe}"));
            }
        }
        _ => failures.push(format!(
            "{path}: the ways in disagree on accept/reject:\n  frontend: {fe:?}\n  builder:  {b:?}\n  macro:    {m:?}"
        )),
    }
}

#[test]
fn all_ways_in_agree_on_every_spec_in_the_table() {
    let bad = toml_files("tests/bad_specs");
    let ui = toml_files("../macros/ui-tests/tests/ui/specs");
    assert!(
        bad.len() >= 40,
        "expected the full bad-spec table, found {}",
        bad.len()
    );
    assert!(
        ui.len() >= 4,
        "expected the trybuild specs, found {}",
        ui.len()
    );
    let mut failures = Vec::new();
    for path in GOOD {
        check(path, true, &mut failures);
    }
    for path in bad
        .iter()
        .chain(&ui)
        .map(String::as_str)
        .chain(MISSING.iter().copied())
    {
        check(path, false, &mut failures);
    }
    assert!(
        failures.is_empty(),
        "{} disagreements:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// The string literal of `gaitspline_macros_ui::swimmer!("…")` in a trybuild case, with its 1-based
/// line and the 1-based column of its opening quote.
fn macro_literal(src: &str) -> Option<(String, usize, usize)> {
    for (i, line) in src.lines().enumerate() {
        if let Some(at) = line.find("swimmer!(\"") {
            let start = at + "swimmer!(".len();
            let rest = &line[start + 1..];
            let end = rest.find('"')?;
            return Some((rest[..end].to_string(), i + 1, start + 1));
        }
    }
    None
}

#[test]
fn trybuild_stderr_files_hold_the_front_end_message_at_the_literal() {
    // the trybuild test is `macros/ui-tests`' own: its cases resolve specs against that package
    let root = crate_dir()
        .parent()
        .expect("codegen/ has a parent")
        .join("macros/ui-tests");
    let root = root.as_path();
    let root_prefix = format!("{}/", root.display());
    let ui = root.join("tests/ui");
    let mut cases: Vec<PathBuf> = std::fs::read_dir(&ui)
        .expect("tests/ui exists")
        .map(|e| e.expect("readable dir entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "rs"))
        .collect();
    cases.sort();
    assert!(
        cases.len() >= 5,
        "expected the trybuild cases, found {cases:?}"
    );
    for case in &cases {
        let src = std::fs::read_to_string(case).expect("readable case");
        let (written, line, column) = macro_literal(&src)
            .unwrap_or_else(|| panic!("{}: no swimmer! literal", case.display()));
        let stderr_path = case.with_extension("stderr");
        let stderr = std::fs::read_to_string(&stderr_path).unwrap_or_else(|e| {
            panic!(
                "{}: {e} (bless with TRYBUILD=overwrite)",
                stderr_path.display()
            )
        });
        let lit = syn::LitStr::new(&written, Span::call_site());
        let message = match swimmer_in(&lit, root) {
            Ok(_) => panic!("{}: the spec `{written}` is accepted", case.display()),
            Err(e) => e.to_string(),
        };
        let first = stderr.lines().next().unwrap_or_default();
        // trybuild writes the package directory as `$DIR/`.
        let expected = format!("error: {}", message.replace(&root_prefix, "$DIR/"));
        assert_eq!(first, expected, "{}", stderr_path.display());
        let name = case
            .file_name()
            .and_then(|n| n.to_str())
            .expect("utf-8 name");
        let location = format!("--> tests/ui/{name}:{line}:{column}");
        assert!(
            stderr.contains(&location),
            "{}: expected the error at the literal ({location}), got\n{stderr}",
            stderr_path.display()
        );
        let carets = "^".repeat(written.len() + 2);
        assert!(
            stderr.lines().any(|l| l
                .trim_end()
                .ends_with(&format!("| {}{carets}", " ".repeat(column - 1)))),
            "{}: the carets should underline the whole literal, got\n{stderr}",
            stderr_path.display()
        );
    }
}
