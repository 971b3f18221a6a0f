//! The `gaitspline` commands on good input: `inspect --json` against sysplotter's own numbers,
//! `codegen-stats`, and `transition --json` for a path-optimal transition.

use gaitspline_solver::shoot::newton::max_abs;
use serde_json::Value;
use std::process::Command;

fn run(args: &[&str]) -> (String, String, Option<i32>) {
    let out = Command::new(env!("CARGO_BIN_EXE_gaitspline"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .expect("run the binary");
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        out.status.code(),
    )
}

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect()
}

#[test]
fn inspect_json_matches_sysplotter() {
    let reference: Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/data/reference/sysplotter_three_link.json"
        ))
        .expect("tests/data/reference/sysplotter_three_link.json"),
    )
    .unwrap();
    for (spec, key) in [
        ("specs/three_link_viscous.toml", "viscous_3link"),
        ("specs/three_link_perfect.toml", "perfect_fluid_3link"),
    ] {
        let cases = reference[key].as_array().unwrap_or_else(|| panic!("{key}"));
        assert!(!cases.is_empty());
        for case in cases {
            let shape: Vec<String> = case["shape"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| format!("{:?}", x.as_f64().unwrap()))
                .collect();
            let (out, err, code) = run(&["inspect", spec, "--shape", &shape.join(","), "--json"]);
            assert_eq!(code, Some(0), "{err}");
            let got: Value = serde_json::from_str(&out).expect("inspect --json parses");
            for field in ["connection", "metric"] {
                let (a, b) = (matrix(&got[field]), matrix(&case[field]));
                assert_eq!(a.len(), b.len());
                let scale = max_abs(b.iter().flatten().copied());
                for (x, y) in a.iter().flatten().zip(b.iter().flatten()) {
                    assert!(
                        (x - y).abs() <= 1e-12 * scale,
                        "{spec} {field} at {shape:?}: {x} vs {y}"
                    );
                }
            }
            // Geometry fields: shapes and symmetries.
            let gam = got["christoffel"].as_array().unwrap();
            assert_eq!(gam.len(), 2);
            for block in gam {
                let m = matrix(block);
                assert!((m[0][1] - m[1][0]).abs() <= 1e-12 * m[0][1].abs().max(1e-300));
            }
            let riem = &got["riemann"];
            assert_eq!(riem.as_array().unwrap().len(), 2);
            // R_ijkˡ is antisymmetric in i, j.
            let idx = (0..16).map(|q| (q / 8, (q / 4) % 2, (q / 2) % 2, q % 2));
            for (l, i, j, k) in idx {
                let a = riem[l][i][j][k].as_f64().unwrap();
                let b = riem[l][j][i][k].as_f64().unwrap();
                assert!((a + b).abs() <= 1e-9 * a.abs().max(1.0));
            }
            assert!(got["scalar_curvature"].as_f64().unwrap().is_finite());
        }
    }
}

#[test]
fn inspect_text_and_codegen_stats() {
    let (out, err, code) = run(&[
        "inspect",
        "specs/four_link_perfect.toml",
        "--shape",
        "0.3,-0.2,0.1",
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        out.contains("connection A") && out.contains("scalar curvature"),
        "{out}"
    );
    let (out, err, code) = run(&["codegen-stats", "specs/three_link_perfect.toml", "--json"]);
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let stages = v["stages"].as_object().unwrap();
    for s in ["metric", "christoffel", "curvature", "effort", "connection"] {
        let n = stages[s]["instructions"].as_u64().unwrap_or(0);
        assert!(n > 0, "stage {s} has {n} instructions");
    }
    let total: u64 = stages
        .values()
        .map(|s| s["instructions"].as_u64().unwrap())
        .sum();
    assert_eq!(v["total_instructions"].as_u64(), Some(total));
}

#[test]
fn transition_json_path_optimal() {
    let (out, err, code) = run(&[
        "transition",
        "--system",
        "three_link_viscous",
        "--cost",
        "path",
        "--start-phase",
        "0.25",
        "--json",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["status"], "converged");
    let t = v["samples"]["t"].as_array().unwrap();
    let pose = v["samples"]["pose"].as_array().unwrap();
    assert_eq!(t.len(), pose.len());
    assert!(v["duration"].as_f64().unwrap() > 0.0 && v["cost_value"].as_f64().unwrap() > 0.0);
    let residual = v["boundary_error"].as_f64().unwrap();
    assert!(residual < 1e-8, "{residual}");
    // The text form says the same.
    let (text, err, code) = run(&[
        "transition",
        "--system",
        "three_link_viscous",
        "--cost",
        "path",
        "--start-phase",
        "0.25",
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(text.contains("converged") && text.contains("t_f"), "{text}");
}

/// Without the feature `large-systems` a seven-link swimmer is refused with its dimension and
/// the feature named.
#[cfg(not(feature = "large-systems"))]
#[test]
fn seven_links_need_the_large_systems_feature() {
    let (_, err, code) = run(&[
        "transition",
        "--system",
        "seven_link_viscous",
        "--cost",
        "path",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("shape dimension 6 is above the supported maximum 5")
            && err.contains("--features large-systems"),
        "{err}"
    );
}

/// `transition --system <system> --cost path --start-phase <t0> --json` converges, and its path
/// starts on the bundled `forward` gait at `t0` and ends on `turning` at its `t_f`, both
/// recomputed here from the gaits file to 1e-9.
#[cfg(feature = "large-systems")]
fn path_ends_on_the_gaits<const N: usize>(system: &str, t0: f64) {
    let (out, err, code) = run(&[
        "transition",
        "--system",
        system,
        "--cost",
        "path",
        "--start-phase",
        &t0.to_string(),
        "--json",
    ]);
    assert_eq!(code, Some(0), "{system}: {err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["status"], "converged", "{system}");
    let lib = gaitspline_solver::GaitLibrary::bundled(N + 1).expect("bundled gaits");
    let (from, to) = (
        lib.get::<N>("forward").unwrap(),
        lib.get::<N>("turning").unwrap(),
    );
    let r = v["samples"]["r"].as_array().unwrap();
    let shape = |s: &Value| -> Vec<f64> {
        s.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let (first, last) = (shape(&r[0]), shape(r.last().unwrap()));
    assert_eq!(first.len(), N, "{system}");
    let t_f = v["t_f"].as_f64().unwrap();
    let gap = |a: &[f64], b: [f64; N]| max_abs(a.iter().zip(b).map(|(x, y)| x - y));
    assert!(
        gap(&first, from.eval(t0, 0)) < 1e-9,
        "{system} start {first:?}"
    );
    assert!(gap(&last, to.eval(t_f, 0)) < 1e-9, "{system} end {last:?}");
}

/// Seven joints (feature `large-systems`; `.ci/run` runs this file with it):
/// `--system eight_link_viscous` (a spec of `specs/large/`, derived at run time) solves a
/// path-optimal transition whose ends lie on the bundled eight-link gaits.
#[cfg(feature = "large-systems")]
#[test]
fn transition_eight_links() {
    path_ends_on_the_gaits::<7>("eight_link_viscous", 0.3);
}

/// Eleven joints (feature `large-systems`): `--system twelve_link_viscous` solves a
/// path-optimal transition whose ends lie on the bundled twelve-link gaits; a thirteen-link spec
/// is refused with its dimension named.
#[cfg(feature = "large-systems")]
#[test]
fn twelve_links_solve_and_thirteen_are_refused() {
    path_ends_on_the_gaits::<11>("twelve_link_viscous", 0.25);

    let twelve = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/specs/large/twelve_link_viscous.toml"
    ))
    .unwrap();
    let thirteen = twelve
        .replace("twelve_link_viscous", "thirteen_link_viscous")
        .replace("links = 12", "links = 13")
        .replace("link_lengths = [1.0, ", "link_lengths = [1.0, 1.0, ");
    let path = std::env::temp_dir().join(format!("gaitspline-13-{}.toml", std::process::id()));
    std::fs::write(&path, thirteen).unwrap();
    let (_, err, code) = run(&[
        "transition",
        "--spec",
        path.to_str().unwrap(),
        "--cost",
        "path",
    ]);
    std::fs::remove_file(&path).ok();
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("shape dimension 12 is above the supported maximum 11"),
        "{err}"
    );
}
