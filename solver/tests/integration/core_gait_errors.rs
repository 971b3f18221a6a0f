//! Data-driven table of rejected gaits files: every file in `tests/data/bad_gaits/` starts with
//! `# expect-key: <dotted key, or nothing for a syntax error>`, `# expect-line: <1-based line,
//! or nothing>` and one or more `# expect: <substring>` lines. Loading it must fail with an
//! error whose origin is the file, whose key and line are the expected ones, and whose message
//! names the file, `file:line`, the key in backticks and contains every expected substring.

use gaitspline_solver::gait::{GaitError, GaitLibrary};
use std::path::{Path, PathBuf};

fn bad_gaits_files() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad_gaits");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("readable directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

#[derive(Debug, Default)]
struct Expectation {
    key: Option<String>,
    line: Option<usize>,
    substrings: Vec<String>,
}

fn expectation(path: &Path, src: &str) -> Expectation {
    let mut exp = Expectation::default();
    let (mut has_key, mut has_line) = (false, false);
    for line in src.lines() {
        if let Some(k) = line.strip_prefix("# expect-key:") {
            has_key = true;
            let k = k.trim();
            exp.key = (!k.is_empty()).then(|| k.to_owned());
        } else if let Some(l) = line.strip_prefix("# expect-line:") {
            has_line = true;
            let l = l.trim();
            exp.line = (!l.is_empty()).then(|| {
                l.parse()
                    .unwrap_or_else(|e| panic!("{}: bad expect-line: {e}", path.display()))
            });
        } else if let Some(s) = line.strip_prefix("# expect:") {
            exp.substrings.push(s.trim().to_owned());
        }
    }
    assert!(
        has_key && has_line && !exp.substrings.is_empty(),
        "{}: needs # expect-key:, # expect-line: and # expect: lines",
        path.display()
    );
    exp
}

#[test]
fn every_bad_gaits_file_is_rejected_naming_file_line_key_and_expectation() {
    let files = bad_gaits_files();
    assert!(files.len() >= 30, "the table has {} files", files.len());
    let mut failures = Vec::new();
    for path in &files {
        let src = std::fs::read_to_string(path).expect("readable");
        let exp = expectation(path, &src);
        let origin = path.display().to_string();
        let err = match GaitLibrary::load(path) {
            Ok(lib) => {
                failures.push(format!("{origin}: accepted as {lib:?}"));
                continue;
            }
            Err(e) => e,
        };
        let shown = err.to_string();
        println!("{shown}");
        if err.origin() != Some(origin.as_str()) || !shown.starts_with(&origin) {
            failures.push(format!("{origin}: error does not name the file: {shown}"));
        }
        if err.key().map(str::to_owned) != exp.key {
            failures.push(format!(
                "{origin}: key {:?}, expected {:?}: {shown}",
                err.key(),
                exp.key
            ));
        }
        if err.line() != exp.line {
            failures.push(format!(
                "{origin}: line {:?}, expected {:?}: {shown}",
                err.line(),
                exp.line
            ));
        }
        if let Some(l) = exp.line {
            if !shown.starts_with(&format!("{origin}:{l}:")) {
                failures.push(format!(
                    "{origin}: message does not start with file:{l}: {shown}"
                ));
            }
        }
        if let Some(k) = &exp.key {
            if !shown.contains(&format!("`{k}`")) {
                failures.push(format!("{origin}: message does not name `{k}`: {shown}"));
            }
        } else if !matches!(err, GaitError::Syntax { .. }) {
            failures.push(format!(
                "{origin}: keyless error is not a syntax error: {err:?}"
            ));
        }
        if !shown.contains("expected") && !matches!(err, GaitError::Syntax { .. }) {
            failures.push(format!("{origin}: message states no expectation: {shown}"));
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

/// Each bad file differs from a valid one by the fault it is named after: with the fault
/// undone (here: for a few files, by editing the text back), the file loads.
#[test]
fn the_faults_are_the_only_faults() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad_gaits");
    for (file, bad, good) in [
        ("negative_period.toml", "period = -1.0", "period = 1.0"),
        ("cos_three_joints.toml", "[[1.0, 1.0, 1.0]]", "[[1.0, 1.0]]"),
        (
            "duplicate_names.toml",
            "name = \"forward\"\nperiod = 1.0\noffset = [1.4",
            "name = \"turning\"\nperiod = 1.0\noffset = [1.4",
        ),
        ("unknown_gait_key.toml", "phase = 0.25\n", ""),
        ("infinite_cos.toml", "1.0, inf]", "1.0, 2.0]"),
        ("sin_ragged_rows.toml", "  [0.1],\n", ""),
    ] {
        let path = dir.join(file);
        let src = std::fs::read_to_string(&path).expect("readable");
        assert!(GaitLibrary::from_toml_str(&src, file).is_err(), "{file}");
        assert!(src.contains(bad), "{file} lacks {bad:?}");
        let fixed = src.replacen(bad, good, 1);
        if let Err(e) = GaitLibrary::from_toml_str(&fixed, file) {
            panic!("{file} with the fault undone: {e}");
        }
    }
}

#[test]
fn missing_file_is_an_io_error_naming_the_path() {
    let path = Path::new("definitely/not/here/gaits.toml");
    let err = GaitLibrary::load(path).expect_err("missing file");
    assert!(matches!(err, GaitError::Io { .. }), "{err:?}");
    assert_eq!(err.origin(), Some("definitely/not/here/gaits.toml"));
    assert!(err
        .to_string()
        .starts_with("definitely/not/here/gaits.toml: cannot read"));
}
