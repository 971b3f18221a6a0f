//! Reproduce `tests/data/reference/test_metric_transitions.json` (closed-form metric; 12 geodesic,
//! 12 cubic, 11 torque transitions on which two independent solvers agree): t_f, T and the
//! cost to 1e-7 relative, with boundary residuals < 1e-9 and H drift < 1e-9.

use gaitspline_solver::testgeom::ClosedForm;
use gaitspline_solver::transition::{
    solve_transition, CostKind, Status, Transition, TransitionOptions,
};
use gaitspline_solver::Erased;
use gaitspline_solver::Gait;
use serde_json::Value;

fn reference() -> Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/data/reference/test_metric_transitions.json"
    );
    let text = std::fs::read_to_string(path).expect("reference file");
    serde_json::from_str(&text).expect("reference JSON")
}

fn gait(v: &Value, name: &str) -> Gait<2> {
    let row = |r: &Value| -> [f64; 2] { [r[0].as_f64().unwrap(), r[1].as_f64().unwrap()] };
    let rows = |k: &str| -> Vec<[f64; 2]> { v[k].as_array().unwrap().iter().map(row).collect() };
    let omega = v["omega"].as_f64().unwrap();
    Gait {
        name: name.into(),
        period: std::f64::consts::TAU / omega,
        offset: row(&v["offset"]),
        cos: rows("cos"),
        sin: rows("sin"),
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Phase difference modulo the period.
fn phase_err(a: f64, b: f64, period: f64) -> f64 {
    let d = (a - b).rem_euclid(period);
    d.min(period - d)
}

fn check_common(tr: &Transition, label: &str) {
    assert_eq!(tr.status, Status::Converged, "{label}: {:?}", tr.status);
    assert!(
        tr.boundary_error < 1e-9,
        "{label}: boundary error {:e}",
        tr.boundary_error
    );
    assert!(tr.h_drift < 1e-9, "{label}: H drift {:e}", tr.h_drift);
}

fn run(cost: CostKind, key: &str, cost_key: &str) {
    let r = reference();
    let from = gait(&r["forward_gait"], "forward");
    let to = gait(&r["turning_gait"], "turning");
    let mut opts = TransitionOptions::new(cost).with_samples(41);
    if let Some(c) = r[key]["time_penalty"].as_f64() {
        opts = opts.with_time_penalty(c);
    }
    let rows = r[key]["transitions"].as_array().unwrap();
    let mut report = String::new();
    for row in rows {
        let t0 = row["t0"].as_f64().unwrap();
        let tr = solve_transition(&Erased::<2, 2>(&ClosedForm), &from, t0, &to, &opts)
            .expect("valid input");
        let label = format!("{key} t0 = {t0:.4}");
        check_common(&tr, &label);
        let tf_ref = row["t_f"].as_f64().unwrap();
        let j_ref = row[cost_key].as_f64().unwrap();
        let etf = phase_err(tr.t_f, tf_ref, to.period) / tf_ref.abs();
        assert!(etf < 1e-7, "{label}: t_f {} vs {tf_ref} ({etf:e})", tr.t_f);
        assert!(
            rel(tr.cost, j_ref) < 1e-7,
            "{label}: cost {} vs {j_ref}",
            tr.cost
        );
        if let Some(t_ref) = row["T"].as_f64() {
            assert!(
                rel(tr.duration, t_ref) < 1e-7,
                "{label}: T {} vs {t_ref}",
                tr.duration
            );
            let obj = row["J_plus_cT"].as_f64().unwrap();
            assert!(
                rel(tr.objective, obj) < 1e-7,
                "{label}: J+cT {} vs {obj}",
                tr.objective
            );
        }
        report.push_str(&format!(
            "{label}: t_f {:.6} T {:.6} cost {:.6} method {:?} iters {} evals {} optima {} nodes {:?}\n",
            tr.t_f,
            tr.duration,
            tr.cost,
            tr.method,
            tr.iterations,
            tr.rhs_evals,
            tr.local_optima.len(),
            tr.landscape.as_ref().map(|l| (l.nodes_solved, l.nodes_failed))
        ));
    }
    println!("{report}");
}

#[test]
fn geodesics_match_reference() {
    run(CostKind::Path, "geodesic", "length");
}

#[test]
fn cubics_match_reference() {
    run(CostKind::Acceleration, "acceleration", "J");
}

#[test]
fn torque_splines_match_reference() {
    run(CostKind::Torque, "torque", "J");
}
