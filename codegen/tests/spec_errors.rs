//! Data-driven table of rejected specs: every file in `tests/bad_specs/` starts with
//! `# expect-key: <dotted key or empty>` and `# expect: <substring>` lines; loading it must fail
//! with an error that names the file, that key, and contains every expected substring.

use std::path::{Path, PathBuf};

use gaitspline_codegen::spec::{Spec, SpecError};

fn bad_spec_files() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_specs");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("tests/bad_specs exists")
        .map(|e| e.expect("readable dir entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

struct Expectation {
    key: Option<String>,
    substrings: Vec<String>,
}

fn expectation(src: &str) -> Expectation {
    let mut key = None;
    let mut substrings = Vec::new();
    for line in src.lines() {
        if let Some(k) = line.strip_prefix("# expect-key:") {
            let k = k.trim();
            key = (!k.is_empty()).then(|| k.to_string());
        } else if let Some(s) = line.strip_prefix("# expect:") {
            substrings.push(s.trim().to_string());
        }
    }
    Expectation { key, substrings }
}

#[test]
fn every_bad_spec_is_rejected_with_file_key_and_expectation() {
    let files = bad_spec_files();
    assert!(
        files.len() >= 40,
        "expected the full table, found {}",
        files.len()
    );
    let mut failures = Vec::new();
    for path in &files {
        let src = std::fs::read_to_string(path).expect("readable");
        let exp = expectation(&src);
        assert!(
            !exp.substrings.is_empty(),
            "{}: no # expect: lines",
            path.display()
        );
        let err = match Spec::load(path) {
            Ok(spec) => {
                failures.push(format!("{}: accepted as {spec:?}", path.display()));
                continue;
            }
            Err(e) => e,
        };
        let shown = err.to_string();
        let origin = path.display().to_string();
        if err.origin() != origin || !shown.contains(&origin) {
            failures.push(format!("{origin}: error does not name the file: {shown}"));
        }
        if err.key().map(str::to_string) != exp.key {
            failures.push(format!(
                "{origin}: key {:?}, expected {:?}: {shown}",
                err.key(),
                exp.key
            ));
        }
        if let Some(k) = &exp.key {
            if !shown.contains(&format!("`{k}`")) {
                failures.push(format!(
                    "{origin}: message does not name key `{k}`: {shown}"
                ));
            }
            if !matches!(
                err,
                SpecError::UnknownKey { .. } | SpecError::MissingKey { .. }
            ) && !shown.contains("expected")
            {
                failures.push(format!("{origin}: message states no expectation: {shown}"));
            }
        }
        for s in &exp.substrings {
            if !shown.contains(s.as_str()) {
                failures.push(format!("{origin}: message lacks {s:?}: {shown}"));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn missing_file_is_an_io_error_naming_the_path() {
    let path = Path::new("definitely/not/here.toml");
    let err = Spec::load(path).expect_err("missing file");
    assert!(matches!(err, SpecError::Io { .. }), "{err:?}");
    assert!(err.to_string().contains("definitely/not/here.toml"));
}

#[test]
fn errors_carry_line_numbers() {
    let src = "name = \"s\"\n[body]\nlinks = 3\ntotal_length = -1.0\naspect_ratio = 0.1\n\
               [fluid]\nmodel = \"viscous\"\ndrag_coefficient = 1.0\ndrag_ratio = 2.0\n";
    let err = Spec::from_toml_str(src, "lines.toml").expect_err("negative length");
    match &err {
        SpecError::Invalid { line, key, .. } => {
            assert_eq!(key, "body.total_length");
            assert_eq!(*line, Some(4), "{err}");
        }
        other => panic!("unexpected {other:?}"),
    }
    assert!(err.to_string().starts_with("lines.toml:4:"), "{err}");
    let src = "name = \"s\"\n[body]\nlinks = 3\nx = 1\n";
    let err = Spec::from_toml_str(src, "u.toml").expect_err("unknown key");
    assert!(
        err.to_string()
            .starts_with("u.toml:4: unknown key `body.x`"),
        "{err}"
    );
}

#[test]
fn dotted_and_inline_tables_get_the_same_paths() {
    let src =
        "name = \"s\"\nbody = { links = 3, total_length = 1.0, aspect_ratio = 0.1, wings = 2 }\n\
               fluid.model = \"viscous\"\nfluid.drag_coefficient = 1.0\nfluid.drag_ratio = 2.0\n";
    let err = Spec::from_toml_str(src, "inline.toml").expect_err("unknown key");
    assert_eq!(err.key(), Some("body.wings"), "{err}");
    let src = "name = \"s\"\nbody = { links = 3, total_length = 1.0, aspect_ratio = 0.1 }\n\
               fluid.model = \"viscous\"\nfluid.drag_coefficient = \"one\"\nfluid.drag_ratio = 2.0\n";
    let err = Spec::from_toml_str(src, "dotted.toml").expect_err("wrong type");
    assert_eq!(err.key(), Some("fluid.drag_coefficient"), "{err}");
}
