//! The demo's 36 transitions (three-link swimmers, forward → turning, 12 start phases per cost)
//! against independent best optima (`tests/data/reference/swimmer_transitions.json`: direct
//! collocation + IPOPT from 48 starts per case, see its `about`). Every transition must converge
//! with boundary residuals below 1e-9 and the Hamiltonian conserved to 1e-8, at the reference
//! optimum: its length or `J + c T` within 1e-6 relative of the reference's on both sides, its
//! target phase (modulo the period) and duration within 1e-8 periods, with the code's own time
//! penalty (checked against the file's to 1e-9 relative). Every row is checked and counted.
//!
//! Every case does: the splines through the direct global phase and the multiple-shooting
//! polish, the geodesics through the direct scan of `L(t_f)`. The geometries reach the solver as
//! the command line passes them, behind a trait object ([`Erased`]).

use gaitspline_generated::{ThreeLinkPerfect, ThreeLinkViscous};
use gaitspline_solver::transition::{
    mean_cost_rate, solve_transition_lanes, CostKind, Status, TransitionOptions,
};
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

/// Relative agreement of the code's own default time penalty with the file's `time_penalty`
/// (the same mean cost rate; the periodic trapezoid rule on 256 intervals is spectrally accurate).
const PENALTY_TOL: f64 = 1e-9;
/// The objective (length, or `J + c T`) agrees with the reference's to this, relatively, on
/// both sides: a lower value would be a better optimum than the reference's best, a higher one
/// a worse one; either is a finding.
const VALUE_TOL: f64 = 1e-6;
/// The target phase (modulo the period) and the duration agree to this, in periods. Both
/// solvers meet the same stationarity conditions to residuals below 1e-9, which places the
/// optimum to about that; measured on the 36 rows (2026-12-23, `cargo test --release --test
/// swimmer_optima -- --nocapture`, printed by each test): at most 4.6e-12 P in t_f and
/// 4.7e-12 P in T, the value at most 1.4e-11 relative.
const PHASE_TOL: f64 = 1e-8;
/// Rows per cost in the reference file: the demo's 12 start phases.
const ROWS: usize = 12;

fn check<G: Geometry<2>>(geom: &G, cost: CostKind, key: &str, value_key: &str) {
    let r = reference();
    let (from, to) = gaits();
    // the code's own default time penalty, checked against the reference's
    let opts = TransitionOptions::new(cost).with_samples(21);
    if cost != CostKind::Path {
        let c = mean_cost_rate(geom, &to, cost).expect("mean cost rate");
        let c_ref = r["time_penalty"][key].as_f64().expect("time_penalty");
        assert!(
            (c - c_ref).abs() <= PENALTY_TOL * c_ref,
            "{key}: the code's time penalty {c:e} vs the reference's {c_ref:e}"
        );
    }
    let rows = r[key].as_object().expect("rows");
    assert_eq!(rows.len(), ROWS, "{key}: rows in the reference file");
    let mut failures = Vec::new();
    let mut checked = 0;
    let mut ties = 0;
    let (mut worst_v, mut worst_tf, mut worst_t) = (0.0_f64, 0.0_f64, 0.0_f64);
    for (t0_key, row) in rows {
        let t0: f64 = t0_key.parse().expect("t0 key");
        // keys are rounded to 4 decimals: recover the exact k/12 phase
        let t0 = (t0 * 12.0).round() / 12.0 * from.period;
        let tr = solve_transition_lanes::<G, 2, 2, 6>(geom, &from, t0, &to, &opts).unwrap();
        if let Some(c_ref) = r["time_penalty"][key].as_f64() {
            assert!((tr.time_penalty - c_ref).abs() <= PENALTY_TOL * c_ref);
        }
        let v_ref = row[value_key].as_f64().expect("value");
        let tf_ref = row["t_f"].as_f64().expect("t_f");
        let dv = (tr.objective - v_ref) / v_ref;
        // the phase difference modulo the period, in [0, P/2], in periods
        let phase_diff = |tf: f64| {
            let d = (tf - tf_ref).rem_euclid(to.period);
            d.min(to.period - d) / to.period
        };
        // The optimum compared in t_f and T: the reported one, or where the reference's best
        // is tied with it (another listed local optimum of the same value to VALUE_TOL, e.g.
        // the two mirror-image geodesics from the symmetric start t0 = 0) that one, reported
        // below as a tie.
        let (mut tf_got, mut t_got, mut tie) = (tr.t_f, tr.duration, false);
        if phase_diff(tr.t_f) > PHASE_TOL {
            if let Some(o) = tr.local_optima.iter().find(|o| {
                phase_diff(o.t_f) <= PHASE_TOL
                    && (o.value - tr.objective).abs() <= VALUE_TOL * v_ref
            }) {
                (tf_got, t_got, tie) = (o.t_f, o.duration, true);
            }
        }
        let dtf = phase_diff(tf_got);
        // geodesics have no T of their own in the file (their duration is L / |φ̇₀|)
        let dt = row["T"].as_f64().map(|t_ref| (t_got - t_ref) / to.period);
        if tie {
            println!(
                "{key} t0 = {t0_key}: tie: the reported t_f {:.8} and the reference's {tf_ref:.8} are two optima of the same value",
                tr.t_f
            );
            ties += 1;
        }
        println!(
            "{key} t0 = {t0_key}: {:?} t_f {:.8} (ref {tf_ref:.8}, {dtf:.1e}) T {:.8} ({}) value {:.10e} (ref {v_ref:.10e}, {dv:+.2e}) optima {} evals {}",
            tr.status,
            tr.t_f,
            tr.duration,
            dt.map_or("-".into(), |d| format!("{d:+.1e}")),
            tr.objective,
            tr.local_optima.len(),
            tr.rhs_evals,
        );
        // a NaN fails each check below (`within` is false for it)
        let within = |x: f64, tol: f64| x.abs() <= tol;
        let mut fail = |what: String| failures.push(format!("{t0_key}: {what}"));
        if tr.status != Status::Converged {
            fail(format!("{:?}", tr.status));
        }
        if !within(tr.boundary_error, 1e-9) {
            fail(format!("boundary error {:e}", tr.boundary_error));
        }
        if !within(tr.h_drift, 1e-8) {
            fail(format!("H drift {:e}", tr.h_drift));
        }
        if !within(dv, VALUE_TOL) {
            fail(format!(
                "value differs from the reference by {dv:+e} (relative)"
            ));
        }
        if !within(dtf, PHASE_TOL) {
            fail(format!("t_f differs from the reference by {dtf:e} periods"));
        }
        if let Some(dt) = dt {
            if !within(dt, PHASE_TOL) {
                fail(format!("T differs from the reference by {dt:+e} periods"));
            }
            worst_t = worst_t.max(dt.abs());
        }
        worst_v = worst_v.max(dv.abs());
        worst_tf = worst_tf.max(dtf);
        checked += 1;
    }
    println!(
        "{key}: {checked} rows ({ties} tied with another optimum of the same value), largest deviations: value {worst_v:.1e} relative, t_f {worst_tf:.1e} P, T {worst_t:.1e} P"
    );
    assert!(failures.is_empty(), "{key}: {failures:#?}");
    assert_eq!(checked, ROWS, "{key}: rows checked");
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
