//! Phase 4 of the search for the geodesics, **finish**: the attempts' solutions turned into a
//! [`Transition`] through the same entry as the splines' ([`choose`]: every distinct optimum
//! checked by the one status rule on its own trajectory, the best picked, its flag confirmed
//! on the reported trajectory; [`decide_status`] for the transition). What differs is what a
//! geodesic is: a single shot at the options' tolerances (no tighter integration to verify on),
//! no time penalty, no torque or acceleration, and a duration read off its length.

use crate::gait::Gait;
use crate::geometry::{Geometry, GeometryJet, Level};
use crate::ode::Step;
use crate::problem::geodesic as ode;
use crate::problem::inner;
use crate::shoot::newton::max_abs;
use crate::shoot::systems::GeodesicSystem;
use crate::shoot::System;
use crate::transition::attempts::Attempts;
use crate::transition::finish::choose::choose;
use crate::transition::finish::limits::{leaves_limits, limit_flags};
use crate::transition::finish::sample::{collect_dense, collect_samples, h_drift, row, wrap_phase};
use crate::transition::finish::verify::recomputed_norm;
use crate::transition::landscape::Landscape;
use crate::transition::options::{CostKind, TransitionOptions};
use crate::transition::report::{LocalOptimum, Status, Trajectory, Transition, TransitionError};
use crate::transition::setup::geodesic::GeodesicSetup;
use crate::transition::status::{decide_status, enforced_violation, Checked, Recomputed};

/// Samples `(τ, state)` of a shot, its shapes at the dense check points of every step
/// (`sample::collect_dense`, which the joint-limit flag is decided on), and its end state (if
/// it could be integrated).
type Sampled<const N: usize> = (
    Vec<(f64, ode::State<f64, N>)>,
    Vec<[f64; N]>,
    Option<ode::State<f64, N>>,
);

/// Sample the geodesic from `z` at `samples` points of τ (none when `samples` is 0).
fn sampled<G: Geometry<N>, const N: usize>(
    sys: &GeodesicSystem<'_, G, N>,
    z: &[f64],
    samples: usize,
) -> Sampled<N> {
    let v0: [f64; N] = core::array::from_fn(|i| z[1 + i]);
    let taus: Vec<f64> = (0..samples)
        .map(|i| i as f64 / (samples.max(2) - 1) as f64)
        .collect();
    let (mut states, mut dense) = (Vec::new(), Vec::new());
    let end = sys
        .shoot(v0, |st: &Step<'_, ode::State<f64, N>>| {
            collect_samples(&taus, st, &mut states);
            collect_dense(st, &mut dense);
        })
        .ok()
        .map(|(y, _)| y);
    (states, dense.into_iter().map(|(_, y)| y[0]).collect(), end)
}

/// The geodesic solution of the attempts `att` as a [`Transition`], by the same choice of
/// optimum and the same status rule as the splines'; the reported duration is the length at
/// the current gait's metric speed (docs/splines.md §4.4).
#[allow(clippy::too_many_arguments)]
pub(crate) fn finish_geodesic<G: Geometry<N>, const N: usize>(
    geom: &G,
    from: &Gait<N>,
    t0: f64,
    setup: &GeodesicSetup<'_, G, N>,
    mut att: Attempts,
    lambda: f64,
    landscape: Option<Landscape>,
    (extra_evals, geometry_evals): (usize, usize),
    opts: &TransitionOptions,
) -> Result<Transition, TransitionError> {
    let sys = &setup.sys;
    let (x0, to) = (sys.x0, sys.target);
    let mut jet0 = GeometryJet::<f64, N>::default();
    geom.eval(&x0, Level::Metric, &mut jet0)
        .map_err(|e| TransitionError::Geometry(e.to_string()))?;
    // The reported duration: the length at the current gait's metric speed (T = L at rest).
    let s0 = inner(&jet0.g, &from.eval(t0, 1), &from.eval(t0, 1)).sqrt();
    let duration_of = |length: f64| {
        if !length.is_finite() {
            f64::NAN
        } else if s0 > 0.0 {
            length / s0
        } else {
            length
        }
    };
    let mut choice = choose(&mut att, N + 1, opts, |f| {
        let (_, shapes, _) = sampled(sys, &f.rep.z, 0);
        let residual = recomputed_norm(sys, &f.rep.z);
        let length = f.objective * lambda.sqrt();
        let leaves = leaves_limits(geom, opts, shapes);
        // the one rule, on this optimum (a geodesic has no torque or acceleration)
        let c = Checked {
            failure: None,
            check: Recomputed {
                residual: residual.clone(),
                tol: opts.residual_tol,
                duration: duration_of(length),
                duration_limit: f64::INFINITY,
                t_f: f.rep.z[0],
                violated: enforced_violation(opts.enforce_limits, leaves, false, false),
            },
        };
        let converged = c.status() == Status::Converged;
        let optimum = LocalOptimum {
            value: length,
            cost: length,
            t_f: wrap_phase(f.rep.z[0], to.period),
            duration: duration_of(length),
            leaves_joint_limits: leaves,
            converged,
            residual_norm: residual.unwrap_or(f64::NAN),
            chosen: false,
        };
        (optimum, c)
    });
    let (method, solver_failure) = (choice.method, choice.failure.clone());
    let z = choice.rep.z.clone();
    let tf = z[0];
    let (states, shapes, end) = sampled(sys, &z, opts.samples);
    let (y1, length_scaled) = match end {
        Some(y) => (y, y[2][0]),
        None => ([[f64::NAN; N]; 3], f64::NAN),
    };
    let length = length_scaled * lambda.sqrt();
    let duration = duration_of(length);
    let mut traj = Trajectory::default();
    let mut es = Vec::with_capacity(states.len());
    let mut jet = GeometryJet::<f64, N>::default();
    for (tau, y) in &states {
        if sys.geom.eval(&y[0], Level::Christoffel, &mut jet).is_err() {
            // the speed is unknown there: the drift cannot be bounded
            es.push(f64::NAN);
            continue;
        }
        let e = inner(&jet.g, &y[1], &y[1]);
        es.push(e);
        let rdot: Vec<f64> = y[1].iter().map(|v| v / duration).collect();
        traj.t.push(tau * duration);
        traj.r.push(row(&y[0]));
        traj.rdot.push(rdot);
        traj.acceleration.push(vec![0.0; N]);
        traj.torque.push(vec![0.0; N]);
        traj.cost_rate.push(e.sqrt() * lambda.sqrt() / duration);
    }
    let phi = to.eval(tf, 0);
    let phid = to.eval(tf, 1);
    let mut jet1 = GeometryJet::<f64, N>::default();
    let ortho = if sys.geom.eval(&y1[0], Level::Metric, &mut jet1).is_ok() {
        let nv = inner(&jet1.g, &y1[1], &y1[1]).sqrt();
        let nd = inner(&jet1.g, &phid, &phid).sqrt();
        inner(&jet1.g, &y1[1], &phid) / (nv * nd).max(1e-300)
    } else {
        f64::NAN
    };
    let mut residual: Vec<f64> = (0..N).map(|k| y1[0][k] - phi[k]).collect();
    residual.push(ortho);
    let boundary_error = max_abs(residual.iter().copied());
    let e0 = es.first().copied().unwrap_or(f64::NAN);
    let drift = h_drift(e0, &es);
    let (joints, torque_x, acc_x) = limit_flags(geom, shapes, &traj, opts);
    let check = Recomputed {
        residual: recomputed_norm(sys, &z),
        tol: opts.residual_tol,
        duration,
        duration_limit: f64::INFINITY,
        t_f: tf,
        violated: enforced_violation(opts.enforce_limits, joints, torque_x, acc_x),
    };
    let status = decide_status(solver_failure, &check);
    // the reported optimum's flag by the same rule on the reported trajectory
    choice.confirm(&check);
    Ok(Transition {
        status,
        cost_kind: CostKind::Path,
        formulation: opts.formulation,
        t0,
        t_f: wrap_phase(tf, to.period),
        t_f_unwrapped: tf,
        duration,
        cost: length,
        time_penalty: 0.0,
        objective: length,
        boundary_residual: residual,
        boundary_error,
        transversality: [0.0, ortho],
        hamiltonian: e0,
        h_drift: drift,
        iterations: att.iterations,
        rhs_evals: sys.rhs_evals() + extra_evals,
        geometry_evals,
        starts_tried: att.tried,
        solutions_found: att.found,
        method,
        metric_scale: lambda,
        integration_rtol: sys.tol.rtol,
        leaves_joint_limits: joints,
        exceeds_torque_limit: torque_x,
        exceeds_acceleration_limit: acc_x,
        max_torque: 0.0,
        max_acceleration: 0.0,
        local_optima: choice.optima,
        landscape,
        unknowns: z,
        trajectory: traj,
        constrained: None,
    })
}
