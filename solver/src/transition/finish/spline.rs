//! Phase 4 of the search for the splines, **finish**: the attempts' solutions turned into a
//! [`Transition`] — every distinct optimum and the reported one described on the integration
//! that verifies it ([`verifying`]), sampled, and given its status by the one rule
//! ([`choose`], [`decide_status`]) — the square system's and the paper formulation's alike
//! ([`Rule`]).

use crate::geometry::{Geometry, GeometryJet};
use crate::ode::Step;
use crate::problem::wrap::Scaled;
use crate::problem::{cubic, effort, inner, mat_vec, pair};
use crate::shoot::newton::max_abs;
use crate::shoot::systems::{SplineEnd, SplineKind, SplineSystem};
use crate::shoot::EvalError;
use crate::shoot::System;
use crate::transition::attempts::Attempts;
use crate::transition::finish::choose::choose;
use crate::transition::finish::limits::limit_flags;
use crate::transition::finish::rule::{judged, Rule};
use crate::transition::finish::sample::{collect_dense, collect_samples, h_drift, row, wrap_phase};
use crate::transition::finish::verify::verifying;
use crate::transition::landscape::Landscape;
use crate::transition::report::{LocalOptimum, Status, Trajectory, Transition, TransitionError};
use crate::transition::setup::spline::SplineSetup;
use crate::transition::status::{decide_status, enforced_violation, Checked, Recomputed};

/// The sampled trajectory of a spline solution in physical units and its Hamiltonian at each
/// sample (NaN where the geometry cannot be evaluated).
pub(crate) fn describe<G: Geometry<N>, const N: usize>(
    sg: &Scaled<'_, G>,
    setup: &SplineSetup<'_, N>,
    lambda: f64,
    t_dur: f64,
    states: &[(f64, cubic::State<f64, N>)],
    bound: Option<f64>,
) -> (Trajectory, Vec<f64>) {
    let scale = lambda.powf(setup.opts.cost.scale_power());
    let mut traj = Trajectory::default();
    let mut hs = Vec::with_capacity(states.len());
    let mut jet = GeometryJet::<f64, N>::default();
    for (tau, y) in states {
        if sg.eval(&y[0], setup.kind_level(), &mut jet).is_err() {
            // a sample the geometry cannot evaluate: H is unknown there
            hs.push(f64::NAN);
            continue;
        }
        let (a, h) = match (setup.kind, bound) {
            (SplineKind::Cubic, None) => (y[2], cubic::hamiltonian(&jet, &y[1], &y[2], &y[3])),
            (SplineKind::Cubic, Some(b)) => (
                cubic::bounded_acceleration(&jet, &y[2], b),
                cubic::bounded_hamiltonian(&jet, &y[1], &y[2], &y[3], b),
            ),
            (SplineKind::Effort, None) => (
                mat_vec(&jet.h_inv, &y[2]),
                effort::hamiltonian(&jet, &y[1], &y[2], &y[3]),
            ),
            (SplineKind::Effort, Some(b)) => (
                mat_vec(&jet.g_inv, &effort::bounded_torques(&jet, &y[2], b).1),
                effort::bounded_hamiltonian(&jet, &y[1], &y[2], &y[3], b),
            ),
        };
        hs.push(h);
        // F = M a with the physical metric M = λ g_scaled.
        let f: Vec<f64> = mat_vec(&jet.g, &a).iter().map(|x| x * lambda).collect();
        let rate = match (setup.kind, bound) {
            (SplineKind::Cubic, _) => inner(&jet.g, &a, &a),
            (SplineKind::Effort, None) => pair(&y[2], &a),
            // |f_c|² = |g a|² (identity cometric)
            (SplineKind::Effort, Some(_)) => mat_vec(&jet.g, &a).iter().map(|x| x * x).sum(),
        } * scale;
        traj.t.push(tau * t_dur);
        traj.r.push(row(&y[0]));
        traj.rdot.push(row(&y[1]));
        traj.acceleration.push(row(&a));
        traj.torque.push(f);
        traj.cost_rate.push(rate);
    }
    (traj, hs)
}

/// The boundary residual `x(T) − φ_d(t_f)`, `v(T) − φ̇_d(t_f)` of an end report, and its
/// max-norm (NaN when the shot failed).
fn boundary_of<const N: usize>(end: &Result<SplineEnd<N>, EvalError>) -> (Vec<f64>, f64) {
    let b = match end {
        Ok(e) => e.dx.iter().chain(&e.dv).copied().collect(),
        Err(_) => vec![f64::NAN; 2 * N],
    };
    let err = max_abs(b.iter().copied());
    (b, err)
}

/// A shot's states: at the output fractions, and at the dense check points of every step
/// (`sample::collect_dense`) that the limit flags are decided on.
type Shot<const N: usize> = (
    Vec<(f64, cubic::State<f64, N>)>,
    Vec<(f64, cubic::State<f64, N>)>,
);

/// Shoot `z` at the full tolerances and sample it at `samples` points (none when `samples`
/// is 0) and at the dense check points.
fn sampled<G: Geometry<N>, const N: usize>(
    sys: &SplineSystem<'_, G, N>,
    z: &[f64],
    samples: usize,
) -> Shot<N> {
    let (_, t_dur, p0, q0) = SplineSystem::<G, N>::split(z);
    let (mut states, mut dense) = (Vec::new(), Vec::new());
    let taus: Vec<f64> = (0..samples)
        .map(|i| i as f64 / (samples.max(2) - 1) as f64)
        .collect();
    if t_dur > 0.0 && t_dur.is_finite() {
        let _ = sys.shoot(t_dur, p0, q0, |st: &Step<'_, cubic::State<f64, N>>| {
            collect_samples(&taus, st, &mut states);
            collect_dense(st, &mut dense);
        });
    }
    (states, dense)
}

/// The spline solution of the attempts `att` as a [`Transition`]: every distinct optimum and
/// the reported one described on the integration that verifies it, sampled, and given its
/// status by the one rule under `rule`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn finish_spline<G: Geometry<N>, const N: usize>(
    geom: &G,
    sg: &Scaled<'_, G>,
    setup: &SplineSetup<'_, N>,
    t0: f64,
    mut att: Attempts,
    c_phys: f64,
    lambda: f64,
    landscape: Option<Landscape>,
    rule: &Rule,
) -> Result<Transition, TransitionError> {
    let opts = setup.opts;
    let to = setup.to;
    let n_unknowns = 2 * N + 2;
    let systems = setup.systems(sg);
    let scale = lambda.powf(opts.cost.scale_power());
    // Every distinct optimum, described and checked by the one rule on its own recomputed
    // trajectory.
    let mut verified = Vec::new();
    let mut choice = choose(&mut att, n_unknowns, opts, |f| {
        let (sys, norm) = match rule {
            Rule::Square => verifying(&systems, &f.rep.z, opts.residual_tol),
            Rule::Paper { .. } => (&systems[0], Ok(f64::NAN)),
        };
        verified.push((sys, norm.clone()));
        let (_, t_dur, _, _) = SplineSystem::<Scaled<'_, G>, N>::split(&f.rep.z);
        let (_, dense) = sampled(sys, &f.rep.z, 0);
        let end = sys.end_report(&f.rep.z);
        let (_, boundary_error) = boundary_of(&end);
        let (traj, _) = describe(sg, setup, lambda, t_dur, &dense, None);
        let (joints, torque_x, acc_x) =
            limit_flags(geom, dense.iter().map(|(_, y)| y[0]), &traj, opts);
        let (failure, residual, tol) = judged(rule, norm, boundary_error, opts);
        let c = Checked {
            failure,
            check: Recomputed {
                residual: residual.clone(),
                tol,
                duration: t_dur,
                duration_limit: sys.t_max,
                t_f: f.rep.z[0],
                violated: enforced_violation(opts.enforce_limits, joints, torque_x, acc_x),
            },
        };
        let converged = c.status() == Status::Converged;
        let optimum = LocalOptimum {
            value: f.objective * scale,
            cost: end.as_ref().map_or(f64::NAN, |e| e.cost * scale),
            t_f: wrap_phase(f.rep.z[0], to.period),
            duration: t_dur,
            leaves_joint_limits: joints,
            converged,
            residual_norm: residual.unwrap_or(f64::NAN),
            chosen: false,
        };
        (optimum, c)
    });
    let (method, solver_failure) = (choice.method, choice.failure.clone());
    let z = choice.rep.z.clone();
    let (tf, t_dur, _, _) = SplineSystem::<Scaled<'_, G>, N>::split(&z);
    // The reported solution is usually one of the optima, already verified above.
    let (sys, residual) = match (rule, choice.chosen) {
        (Rule::Square, Some(i)) => verified[i].clone(),
        (Rule::Square, None) => verifying(&systems, &z, opts.residual_tol),
        (Rule::Paper { .. }, _) => (&systems[0], Ok(f64::NAN)),
    };
    let end = sys.end_report(&z);
    let (states, dense) = sampled(sys, &z, opts.samples);
    let (traj, hs) = describe(sg, setup, lambda, t_dur, &states, None);
    let (checked, _) = describe(sg, setup, lambda, t_dur, &dense, None);
    let h0 = end.as_ref().map_or(f64::NAN, |e| e.h0);
    let (boundary, boundary_error) = boundary_of(&end);
    let (transv, cost) = match &end {
        Ok(e) => (
            [(2.0 * e.h0 + setup.c) * scale, 2.0 * e.tf_condition * scale],
            e.cost * scale,
        ),
        Err(_) => ([f64::NAN; 2], f64::NAN),
    };
    let (joints, torque_x, acc_x) =
        limit_flags(geom, dense.iter().map(|(_, y)| y[0]), &checked, opts);
    let maxabs = |rows: &Vec<Vec<f64>>| max_abs(rows.iter().flatten().copied());
    let drift = h_drift(h0, &hs);
    let (rule_failure, residual, tol) = judged(rule, residual, boundary_error, opts);
    let check = Recomputed {
        residual,
        tol,
        duration: t_dur,
        duration_limit: sys.t_max,
        t_f: tf,
        violated: enforced_violation(opts.enforce_limits, joints, torque_x, acc_x),
    };
    let status = decide_status(rule_failure.or(solver_failure), &check);
    // the reported optimum's flag by the same rule on the reported trajectory (its own check
    // above sampled it more coarsely)
    choice.confirm(&check);
    Ok(Transition {
        status,
        cost_kind: opts.cost,
        formulation: opts.formulation,
        t0,
        t_f: wrap_phase(tf, to.period),
        t_f_unwrapped: tf,
        duration: t_dur,
        cost,
        time_penalty: c_phys,
        objective: cost + c_phys * t_dur,
        boundary_residual: boundary,
        boundary_error,
        transversality: transv,
        hamiltonian: h0 * scale,
        h_drift: drift,
        iterations: att.iterations,
        rhs_evals: setup.rhs_evals() + systems.iter().map(|s| s.rhs_evals()).sum::<usize>(),
        integration_rtol: sys.tol.rtol,
        geometry_evals: att.geometry_evals,
        starts_tried: att.tried,
        solutions_found: att.found,
        method,
        metric_scale: lambda,
        leaves_joint_limits: joints,
        exceeds_torque_limit: torque_x,
        exceeds_acceleration_limit: acc_x,
        max_torque: maxabs(&checked.torque),
        max_acceleration: maxabs(&checked.acceleration),
        local_optima: choice.optima,
        landscape,
        unknowns: z,
        trajectory: traj,
        constrained: None,
    })
}
