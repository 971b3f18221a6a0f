//! The transversality conditions (docs/splines.md §4.1, §4.2) against finite differences of the
//! value function J*(T, t_f) of the fixed-(T, t_f) problem: ∂J*/∂T = 2H and
//! ∂J*/∂t_f = 2(⟨E, a_d⟩ − ⟨P, v⟩), at a point that is not the optimum; and at the well-posed
//! optimum ∂(J* + cT)/∂T = 0 = ∂J*/∂t_f by finite differences too.

use gaitspline_solver::shoot::guess::hermite_costates;
use gaitspline_solver::shoot::newton::{solve, Method, NewtonOptions, Outcome};
use gaitspline_solver::shoot::systems::{unbounded, SplineKind, SplineSystem};
use gaitspline_solver::testgeom::ClosedForm;
use gaitspline_solver::transition::{solve_transition, CostKind, Status, TransitionOptions};
use gaitspline_solver::Erased;
use gaitspline_solver::Tolerances;
use std::cell::Cell;

use crate::reference_gaits;
use reference_gaits::reference_gaits as gaits;

struct Fixed {
    cost: f64,
    h0: f64,
    tf_condition: f64,
    z: Vec<f64>,
}

/// Solve with T and t_f both fixed (warm start `z0` if given).
fn fixed(kind: SplineKind, t0: f64, t: f64, tf: f64, z0: Option<&[f64]>) -> Fixed {
    let (from, to) = gaits();
    let (x0, v0) = (from.eval(t0, 0), from.eval(t0, 1));
    let sys = SplineSystem {
        geom: &ClosedForm,
        control_bound: None,
        kind,
        flags: Default::default(),
        x0,
        v0,
        target: &to,
        c: 1.0,
        fixed_duration: Some(t),
        fixed_phase: Some(tf),
        tol: Tolerances::default().with_tolerances(1e-13, 1e-14),
        x_box: unbounded(),
        w_x: 1.0,
        w_v: 1.0,
        w_h: 1.0,
        t_max: 100.0,
        evals: Cell::new(0),
        last_cost: Cell::new(f64::NAN),
    };
    let z0 = match z0 {
        Some(z) => {
            let mut z = z.to_vec();
            z[0] = tf;
            z[1] = t;
            z
        }
        None => {
            let (p, q) =
                hermite_costates::<_, 2, 1>(&ClosedForm, kind, &x0, &v0, &to, tf, t).unwrap();
            [vec![tf, t], p.to_vec(), q.to_vec()].concat()
        }
    };
    let mut opts = NewtonOptions::new(Method::LevenbergMarquardt);
    opts.tol = 1e-12;
    opts.max_iterations = 100;
    let rep = solve::<_, 6>(&sys, &z0, &opts).unwrap();
    assert_eq!(
        rep.outcome,
        Outcome::Converged,
        "fixed solve T = {t}, t_f = {tf}"
    );
    let end = sys.end_report(&rep.z).unwrap();
    Fixed {
        cost: end.cost,
        h0: end.h0,
        tf_condition: end.tf_condition,
        z: rep.z,
    }
}

#[test]
fn transversality_matches_finite_differences_of_the_value_function() {
    let d = 1e-4;
    for kind in [SplineKind::Cubic, SplineKind::Effort] {
        for (t0, t, tf) in [(0.0, 3.5, 3.8), (2.0, 4.5, 4.6)] {
            let c = fixed(kind, t0, t, tf, None);
            let jp = fixed(kind, t0, t + d, tf, Some(&c.z)).cost;
            let jm = fixed(kind, t0, t - d, tf, Some(&c.z)).cost;
            let dj_dt = (jp - jm) / (2.0 * d);
            let kp = fixed(kind, t0, t, tf + d, Some(&c.z)).cost;
            let km = fixed(kind, t0, t, tf - d, Some(&c.z)).cost;
            let dj_dtf = (kp - km) / (2.0 * d);
            let (a, b) = (2.0 * c.h0, 2.0 * c.tf_condition);
            println!("{kind:?} T {t} t_f {tf}: dJ/dT {dj_dt:.10} vs 2H {a:.10}; dJ/dt_f {dj_dtf:.10} vs {b:.10}");
            assert!(
                (dj_dt - a).abs() < 1e-6 * a.abs().max(1.0),
                "{kind:?}: dJ/dT {dj_dt} vs 2H {a}"
            );
            assert!(
                (dj_dtf - b).abs() < 1e-6 * b.abs().max(1.0),
                "{kind:?}: dJ/dt_f {dj_dtf} vs {b}"
            );
        }
    }
}

#[test]
fn well_posed_optimum_is_a_critical_point_of_the_value_function() {
    let d = 1e-4;
    for (cost, kind) in [
        (CostKind::Acceleration, SplineKind::Cubic),
        (CostKind::Torque, SplineKind::Effort),
    ] {
        let (from, to) = gaits();
        let opts = TransitionOptions::new(cost).with_time_penalty(1.0);
        let tr = solve_transition(&Erased::<2, 2>(&ClosedForm), &from, 0.0, &to, &opts).unwrap();
        assert_eq!(tr.status, Status::Converged);
        assert!(
            tr.transversality.iter().all(|x| x.abs() < 1e-8),
            "{:?}",
            tr.transversality
        );
        let (t, tf) = (tr.duration, tr.t_f_unwrapped);
        let z = fixed(kind, 0.0, t, tf, None).z;
        let obj = |t: f64, tf: f64| fixed(kind, 0.0, t, tf, Some(&z)).cost + t;
        let g_t = (obj(t + d, tf) - obj(t - d, tf)) / (2.0 * d);
        let g_tf = (obj(t, tf + d) - obj(t, tf - d)) / (2.0 * d);
        assert!(
            g_t.abs() < 1e-6 && g_tf.abs() < 1e-6,
            "{cost:?}: gradient ({g_t:e}, {g_tf:e})"
        );
        // And it is a minimum along both axes.
        let f0 = obj(t, tf);
        for (dt, dtf) in [(0.05, 0.0), (-0.05, 0.0), (0.0, 0.05), (0.0, -0.05)] {
            assert!(
                obj(t + dt, tf + dtf) > f0,
                "{cost:?}: not a minimum along ({dt}, {dtf})"
            );
        }
    }
}
