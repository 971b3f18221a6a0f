//! Agreement with sysplotter's own numbers (`tests/data/reference/sysplotter_three_link.json`,
//! docs/physics.md §5.2) and with the closed-form straight-swimmer values of docs/physics.md §5.1.

use std::path::{Path, PathBuf};

use gaitspline_codegen::physics::evaluate;
use gaitspline_codegen::spec::{BaseFrame, Spec};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn spec(name: &str) -> Spec {
    Spec::load(&root().join(format!("specs/{name}.toml"))).unwrap_or_else(|e| panic!("{e}"))
}

fn reference() -> serde_json::Value {
    let path = root().join("tests/data/reference/sysplotter_three_link.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).expect("valid JSON")
}

fn matrix(v: &serde_json::Value) -> Vec<Vec<f64>> {
    v.as_array()
        .expect("rows")
        .iter()
        .map(|r| {
            r.as_array()
                .expect("row")
                .iter()
                .map(|x| x.as_f64().expect("number"))
                .collect()
        })
        .collect()
}

/// Relative agreement against the largest entry of the reference matrix (entries that are
/// exactly zero in exact arithmetic come out as ±1e-17 roundoff in both codes). Returns the
/// worst relative error.
fn assert_close(what: &str, got: &[Vec<f64>], want: &[Vec<f64>], tol: f64) -> f64 {
    let scale = want.iter().flatten().fold(0.0_f64, |a, x| a.max(x.abs()));
    assert_eq!(got.len(), want.len(), "{what}: rows");
    let mut worst = 0.0_f64;
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert_eq!(g.len(), w.len(), "{what}: cols");
        for (j, (a, b)) in g.iter().zip(w).enumerate() {
            let err = (a - b).abs() / scale;
            assert!(
                err <= tol,
                "{what}[{i}][{j}]: got {a:e}, sysplotter {b:e}, rel err {err:e}"
            );
            worst = worst.max(err);
        }
    }
    worst
}

/// The relative agreement with sysplotter that README.md claims. The worst case measured is
/// 1.1e-15 (the perfect-fluid metric at r = (0.5, −0.3), a few units in the last place of
/// both codes' double-precision results); the bound leaves a factor of about 3 for platform
/// differences in `sin`/`cos`.
const SYSPLOTTER_TOL: f64 = 4e-15;

#[test]
fn matches_sysplotter_both_fluids_both_shapes() {
    let reference = reference();
    let mut checked = 0;
    let mut worst = 0.0_f64;
    for (key, name) in [
        ("viscous_3link", "three_link_viscous"),
        ("perfect_fluid_3link", "three_link_perfect"),
    ] {
        let spec = spec(name);
        for case in reference[key].as_array().expect("cases") {
            let shape: Vec<f64> = case["shape"]
                .as_array()
                .expect("shape")
                .iter()
                .map(|x| x.as_f64().expect("f64"))
                .collect();
            let (a, g) = evaluate(&spec, &shape).expect("evaluates");
            let what = format!("{name} at {shape:?}");
            let ea = assert_close(
                &format!("{what} connection"),
                &a,
                &matrix(&case["connection"]),
                SYSPLOTTER_TOL,
            );
            let eg = assert_close(
                &format!("{what} metric"),
                &g,
                &matrix(&case["metric"]),
                SYSPLOTTER_TOL,
            );
            println!("{what}: connection rel err {ea:.2e}, metric rel err {eg:.2e}");
            worst = worst.max(ea).max(eg);
            checked += 1;
        }
    }
    println!("worst relative error against sysplotter: {worst:.2e}");
    assert_eq!(checked, 4);
}

#[test]
fn straight_three_link_viscous_middle_frame_closed_form() {
    let (a, _) = evaluate(&spec("three_link_viscous"), &[0.0, 0.0]).expect("evaluates");
    let want = [
        [0.0, 0.0],
        [1.0 / 18.0, 1.0 / 18.0],
        [-7.0 / 27.0, 7.0 / 27.0],
    ];
    for (row, w) in a.iter().zip(want) {
        for (x, y) in row.iter().zip(w) {
            assert!((x - y).abs() < 1e-15, "{a:?}");
        }
    }
}

#[test]
fn straight_three_link_com_mean_frame_values() {
    // docs/physics.md §5.1: in the com-mean frame A_θ = ±2/27 (viscous), ±0.079337 (inertial); the
    // sign follows from A' = A − J_β with J_β,θ = (−1/3, 1/3): (−7/27 + 1/3, 7/27 − 1/3).
    for (name, want, tol) in [
        ("three_link_viscous", 2.0 / 27.0, 1e-15),
        ("three_link_perfect", 0.079337, 5e-7),
    ] {
        let mut s = spec(name);
        s.body.base_frame = BaseFrame::ComMean;
        let (a, _) = evaluate(&s, &[0.0, 0.0]).expect("evaluates");
        assert!(
            (a[2][0] - want).abs() < tol && (a[2][1] + want).abs() < tol,
            "{name}: {a:?}"
        );
    }
    // And the inertial middle-link value ±0.253996.
    let (a, _) = evaluate(&spec("three_link_perfect"), &[0.0, 0.0]).expect("evaluates");
    assert!((a[2][1] - 0.253996).abs() < 5e-7, "{a:?}");
}
