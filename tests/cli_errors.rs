//! Bad input to the `gaitspline` binary gives a clear `error: …` line and exit code 2 (bad
//! input) — never a panic; a computation that fails on valid input exits 1. Data driven: one
//! row per mistake.

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_gaitspline"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

fn temp_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gaitspline-cli-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Run `args`; expect exit `code` and every `needle` in stderr (case-insensitive).
fn check(args: &[&str], code: i32, needles: &[&str]) {
    let out = bin().args(args).output().expect("run the binary");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(code),
        "{args:?}: exit {:?}, stderr: {stderr}",
        out.status.code()
    );
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    let lower = stderr.to_lowercase();
    for n in needles {
        assert!(
            lower.contains(&n.to_lowercase()),
            "{args:?}: stderr lacks {n:?}: {stderr}"
        );
    }
}

#[test]
fn bad_input_is_reported_with_exit_code_2() {
    let spec = "specs/three_link_viscous.toml";
    let unknown_key = temp_file(
        "unknown_key.toml",
        &std::fs::read_to_string(spec)
            .unwrap()
            .replace("[fluid]", "[fluid]\nviscosity = 3.0"),
    );
    let unknown_key = unknown_key.to_str().unwrap();
    let not_toml = temp_file("not_toml.toml", "this is [not toml");
    let not_toml = not_toml.to_str().unwrap();
    let bad_gaits = temp_file("gaits.toml", "[[gait]]\nname = \"x\"\nperiod = -1.0\n");
    let bad_gaits = bad_gaits.to_str().unwrap();
    let two_links = temp_file(
        "two_links.toml",
        &std::fs::read_to_string(spec)
            .unwrap()
            .replace("links = 3", "links = 2")
            .replace(
                "link_lengths = [1.0, 1.0, 1.0]",
                "link_lengths = [1.0, 1.0]",
            ),
    );
    let two_links = two_links.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &[&str])> = vec![
        // inspect
        (
            vec!["inspect", "no/such/spec.toml", "--shape", "0,0"],
            &["error:", "no/such/spec.toml"],
        ),
        (
            vec!["inspect", spec, "--shape", "0.5,abc"],
            &["error:", "--shape", "entry 2", "abc"],
        ),
        (vec!["inspect", spec, "--shape", ""], &["error:", "--shape"]),
        (
            vec!["inspect", spec, "--shape", "0.5"],
            &["error:", "1 joint angles", "three_link_viscous has 2"],
        ),
        (
            vec!["inspect", spec, "--shape", "0.1,0.2,0.3"],
            &["error:", "3 joint angles"],
        ),
        (
            vec!["inspect", spec, "--shape", "nan,0"],
            &["error:", "not a finite number"],
        ),
        (
            vec!["inspect", unknown_key, "--shape", "0,0"],
            &["error:", "viscosity", "unknown_key.toml"],
        ),
        (
            vec!["inspect", not_toml, "--shape", "0,0"],
            &["error:", "not_toml.toml"],
        ),
        (vec!["inspect", spec], &["--shape"]),
        // transition
        (
            vec!["transition", "--system", "nope", "--cost", "path"],
            &["error:", "unknown system", "nope", "three_link_perfect"],
        ),
        (
            vec![
                "transition",
                "--system",
                "three_link_viscous",
                "--cost",
                "path",
                "--start-phase",
                "1.5",
            ],
            &["error:", "--start-phase", "1.5"],
        ),
        (
            vec![
                "transition",
                "--system",
                "three_link_viscous",
                "--cost",
                "path",
                "--from",
                "sideways",
            ],
            &["error:", "sideways"],
        ),
        (
            vec![
                "transition",
                "--system",
                "three_link_perfect",
                "--cost",
                "torque",
                "--time-penalty",
                "-1",
            ],
            &["error:", "--time-penalty"],
        ),
        (
            vec![
                "transition",
                "--system",
                "three_link_viscous",
                "--cost",
                "path",
                "--gaits",
                "no/such/gaits.toml",
            ],
            &["error:", "no/such/gaits.toml"],
        ),
        (
            vec![
                "transition",
                "--system",
                "three_link_viscous",
                "--cost",
                "path",
                "--gaits",
                bad_gaits,
            ],
            &["error:", "gaits"],
        ),
        (
            vec![
                "transition",
                "--spec",
                "specs/four_link_viscous.toml",
                "--gaits",
                "specs/gaits/three_link.toml",
                "--cost",
                "path",
            ],
            // The three-link gaits are two-dimensional; a four-link swimmer has three joints.
            &["error:", "forward"],
        ),
        (
            vec!["transition", "--spec", two_links, "--cost", "path"],
            // No bundled gaits for two links.
            &["error:", "no bundled gaits", "2 links", "--gaits"],
        ),
        (
            vec![
                "transition",
                "--system",
                "three_link_viscous",
                "--cost",
                "speed",
            ],
            &["speed"],
        ),
        (vec!["transition", "--cost", "path"], &["--system"]),
        (
            vec![
                "transition",
                "--system",
                "three_link_viscous",
                "--spec",
                spec,
                "--cost",
                "path",
            ],
            &["cannot be used with"],
        ),
        // c must be finite and positive (docs/splines.md §4.1)
        (
            vec![
                "transition",
                "--system",
                "three_link_perfect",
                "--cost",
                "acceleration",
                "--time-penalty",
                "0",
            ],
            &["error:", "--time-penalty", "> 0"],
        ),
        (
            vec![
                "transition",
                "--system",
                "three_link_perfect",
                "--cost",
                "acceleration",
                "--time-penalty",
                "nan",
            ],
            &["error:", "--time-penalty", "> 0"],
        ),
        (
            vec![
                "landscape",
                "--system",
                "three_link_perfect",
                "--cost",
                "acceleration",
                "--time-penalty",
                "0",
            ],
            &["error:", "--time-penalty", "> 0"],
        ),
        // counts that size allocations are bounded, and the bound is named
        (
            vec![
                "transition",
                "--system",
                "three_link_viscous",
                "--cost",
                "path",
                "--samples",
                "1000000000000",
            ],
            &["error:", "--samples", "2..=100000"],
        ),
        (
            vec![
                "transition",
                "--system",
                "three_link_viscous",
                "--cost",
                "path",
                "--tf-starts",
                "1000000000000",
            ],
            &["error:", "--tf-starts", "1..=10000"],
        ),
        (
            vec!["demo", "--tf-starts", "1000000000000"],
            &["error:", "--tf-starts", "1..=10000"],
        ),
        // the paper's formulation has no geodesic problem: not silently solved as one
        (
            vec![
                "transition",
                "--system",
                "three_link_viscous",
                "--cost",
                "path",
                "--formulation",
                "paper",
            ],
            &["error:", "--formulation", "paper", "path"],
        ),
        // demo
        (vec!["demo", "--points", "0"], &["error:", "--points"]),
        (vec!["demo", "--jobs", "0"], &["error:", "--jobs"]),
        (
            vec!["demo", "--out", "Cargo.toml"],
            &["error:", "not a directory"],
        ),
        // codegen-stats
        (
            vec!["codegen-stats", "no/such/spec.toml"],
            &["error:", "no/such/spec.toml"],
        ),
        // usage
        (vec![], &["usage"]),
        (vec!["frobnicate"], &["frobnicate"]),
    ];
    for (args, needles) in &cases {
        check(args, 2, needles);
    }
}

/// A gaits file whose `still` gait does not move: its mean cost rate, the default time penalty,
/// is 0.
fn still_gaits() -> PathBuf {
    let text = std::fs::read_to_string("specs/gaits/three_link.toml").unwrap()
        + "\n[[gait]]\nname = \"still\"\nperiod = 1.0\noffset = [0.3, 0.3]\ncos = [[0.0, 0.0]]\nsin = [[0.0, 0.0]]\n";
    temp_file("still_gaits.toml", &text)
}

#[test]
fn failed_computations_exit_with_code_1() {
    let gaits = still_gaits();
    let gaits = gaits.to_str().unwrap();
    let out = std::env::temp_dir().join(format!("gaitspline-cli-errors-{}", std::process::id()));
    let out = out.to_str().unwrap();
    let still = [
        "--system",
        "three_link_perfect",
        "--gaits",
        gaits,
        "--cost",
        "acceleration",
        "--to",
        "still",
    ];
    // valid input, but the default time penalty (the target's mean cost rate) is 0: the
    // computation fails, the input is not malformed
    let needles = ["error:", "mean cost rate", "not positive"];
    check(&[&["transition"][..], &still].concat(), 1, &needles);
    check(
        &[&["landscape"][..], &still, &["--out", out]].concat(),
        1,
        &needles,
    );
}
