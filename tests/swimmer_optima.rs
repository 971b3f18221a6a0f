//! The demo's 36 transitions (three-link swimmers, forward → turning, 12 start phases per cost)
//! against independent best optima (`tests/data/reference/swimmer_transitions.json`: direct
//! collocation + IPOPT from 48 starts per case, see its `about`). Every transition must converge
//! with boundary residuals below 1e-9 and the Hamiltonian conserved to 1e-8; it reaches the reference optimum when its length or
//! `J + c T` is within 1e-6 relative, or lower.
//!
//! Every case does: the splines through the direct global phase and the multiple-shooting
//! polish, the geodesics through the direct scan of `L(t_f)`. The geometries reach the solver as
//! the command line passes them, behind a trait object ([`Erased`]).

use gaitspline_generated::{ThreeLinkPerfect, ThreeLinkViscous};
use gaitspline_solver::transition::{solve_transition_lanes, CostKind, Status, TransitionOptions};
use gaitspline_solver::{Erased, Gait, GaitLibrary, Geometry};
use serde_json::Value;

fn reference() -> Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/reference/swimmer_transitions.json"
    );
    serde_json::from_str(&std::fs::read_to_string(path).expect("reference file")).expect("JSON")
}

fn gaits() -> (Gait<2>, Gait<2>) {
    let lib = GaitLibrary::bundled_three_link();
    (lib.get("forward").unwrap(), lib.get("turning").unwrap())
}

fn check<G: Geometry<2>>(geom: &G, cost: CostKind, key: &str, value_key: &str) {
    let r = reference();
    let (from, to) = gaits();
    let mut opts = TransitionOptions::new(cost).with_samples(21);
    if let Some(c) = r["time_penalty"][key].as_f64() {
        opts = opts.with_time_penalty(c);
    }
    let rows = r[key].as_object().expect("rows");
    let mut failures = Vec::new();
    for (t0_key, row) in rows {
        let t0: f64 = t0_key.parse().expect("t0 key");
        // keys are rounded to 4 decimals: recover the exact k/12 phase
        let t0 = (t0 * 12.0).round() / 12.0 * from.period;
        let tr = solve_transition_lanes::<G, 2, 2, 6>(geom, &from, t0, &to, &opts).unwrap();
        let v_ref = row[value_key].as_f64().unwrap();
        let excess = (tr.objective - v_ref) / v_ref;
        println!(
            "{key} t0 = {t0_key}: {:?} t_f {:.5} (ref {:.5}) T {:.5} value {:.10e} (ref {:.10e}, {excess:+.2e}) optima {} evals {} limits {}",
            tr.status,
            tr.t_f,
            row["t_f"].as_f64().unwrap(),
            tr.duration,
            tr.objective,
            v_ref,
            tr.local_optima.len(),
            tr.rhs_evals,
            tr.leaves_joint_limits
        );
        if tr.status != Status::Converged {
            failures.push(format!("{t0_key}: {:?}", tr.status));
        } else if tr.boundary_error >= 1e-9 {
            failures.push(format!("{t0_key}: boundary error {:e}", tr.boundary_error));
        } else if tr.h_drift >= 1e-8 {
            failures.push(format!("{t0_key}: H drift {:e}", tr.h_drift));
        } else if excess > 1e-6 {
            failures.push(format!(
                "{t0_key}: value exceeds the reference by {excess:e}"
            ));
        }
    }
    assert!(failures.is_empty(), "{key}: {failures:#?}");
}

#[test]
fn path_optima_match_reference() {
    check(
        &Erased::<2, 2>(&ThreeLinkViscous),
        CostKind::Path,
        "path",
        "length",
    );
}

#[test]
fn acceleration_optima_match_reference() {
    check(
        &Erased::<2, 2>(&ThreeLinkPerfect),
        CostKind::Acceleration,
        "acceleration",
        "J_plus_cT",
    );
}

#[test]
fn torque_optima_match_reference() {
    check(
        &Erased::<2, 2>(&ThreeLinkPerfect),
        CostKind::Torque,
        "torque",
        "J_plus_cT",
    );
}
