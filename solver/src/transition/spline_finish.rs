//! The post-processing of a spline solution into a [`Transition`]: every distinct optimum and
//! the reported one described on the integration that verifies it, sampled, and given its
//! status by the one rule ([`decide_status`]) — the square system's and the paper
//! formulation's alike ([`Rule`]).

use super::fine::verifying;
use super::spline::{leaves_limits, pick, sampled, SplineSetup, LIMIT_SAMPLES};
use super::*;

/// How a spline solution's residual is judged by the one status rule ([`decide_status`]).
pub(super) enum Rule {
    /// The square free-boundary system's weighted residual, below the options' tolerance.
    Square,
    /// The paper formulation ([`super::paper`]): its minimizer's stop test (`stop` is its
    /// failure), then the boundary error below [`super::paper::PAPER_BOUNDARY_TOL`] (the paper
    /// has no transversality rows).
    Paper {
        /// Why the minimizer stopped short of its test, if it did.
        stop: Option<FailureReason>,
    },
}

/// The sampled trajectory of a spline solution in physical units and its Hamiltonian at each
/// sample (NaN where the geometry cannot be evaluated).
fn describe<G: Geometry<N>, const N: usize>(
    sg: &Scaled<'_, G>,
    setup: &SplineSetup<'_, N>,
    lambda: f64,
    t_dur: f64,
    states: &[(f64, cubic::State<f64, N>)],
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
        let a = match setup.kind {
            SplineKind::Cubic => y[2],
            SplineKind::Effort => mat_vec(&jet.h_inv, &y[2]),
        };
        hs.push(match setup.kind {
            SplineKind::Cubic => cubic::hamiltonian(&jet, &y[1], &y[2], &y[3]),
            SplineKind::Effort => crate::problem::effort::hamiltonian(&jet, &y[1], &y[2], &y[3]),
        });
        // F = M a with the physical metric M = λ g_scaled.
        let f: Vec<f64> = mat_vec(&jet.g, &a).iter().map(|x| x * lambda).collect();
        let rate = match setup.kind {
            SplineKind::Cubic => inner(&jet.g, &a, &a),
            SplineKind::Effort => crate::problem::pair(&y[2], &a),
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
fn boundary_of<const N: usize>(
    end: &Result<crate::shoot::systems::SplineEnd<N>, EvalError>,
) -> (Vec<f64>, f64) {
    let b = match end {
        Ok(e) => e.dx.iter().chain(&e.dv).copied().collect(),
        Err(_) => vec![f64::NAN; 2 * N],
    };
    let err = crate::shoot::newton::max_abs(b.iter().copied());
    (b, err)
}

/// The solver failure, the residual and its tolerance of a solution under `rule`: the square
/// system's recomputed `residual`, or the paper's stop and boundary error.
fn judged(
    rule: &Rule,
    residual: Result<f64, FailureReason>,
    boundary_error: f64,
    opts: &TransitionOptions,
) -> (Option<FailureReason>, Result<f64, FailureReason>, f64) {
    match rule {
        Rule::Square => (None, residual, opts.residual_tol),
        Rule::Paper { stop } => {
            let tol = super::paper::PAPER_BOUNDARY_TOL;
            let failure = stop.clone().or_else(|| {
                (boundary_error.is_finite() && boundary_error >= tol).then_some(
                    FailureReason::BoundaryError {
                        error: boundary_error,
                        tol,
                    },
                )
            });
            (failure, Ok(boundary_error), tol)
        }
    }
}

#[allow(clippy::too_many_arguments)]
pub(super) fn finish_spline<G: Geometry<N>, const N: usize>(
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
    let found = att.sorted();
    let verified: Vec<_> = found
        .iter()
        .map(|f| match rule {
            Rule::Square => verifying(&systems, &f.rep.z, opts.residual_tol),
            Rule::Paper { .. } => (&systems[0], Ok(f64::NAN)),
        })
        .collect();
    let mut checked = Vec::with_capacity(found.len());
    let mut optima: Vec<LocalOptimum> = found
        .iter()
        .zip(&verified)
        .map(|(f, (sys, norm))| {
            let (_, t_dur, _, _) = SplineSystem::<Scaled<'_, G>, N>::split(&f.rep.z);
            let states = sampled(sys, &f.rep.z, LIMIT_SAMPLES);
            let end = sys.end_report(&f.rep.z);
            let (_, boundary_error) = boundary_of(&end);
            let (traj, _) = describe(sg, setup, lambda, t_dur, &states);
            let (joints, torque_x, acc_x) = limit_flags(geom, &traj, opts);
            let (failure, residual, tol) = judged(rule, norm.clone(), boundary_error, opts);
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
            checked.push(c);
            LocalOptimum {
                value: f.objective * scale,
                cost: end.as_ref().map_or(f64::NAN, |e| e.cost * scale),
                t_f: wrap_phase(f.rep.z[0], to.period),
                duration: t_dur,
                leaves_joint_limits: leaves_limits(geom, states.iter().map(|(_, y)| y[0])),
                converged,
                residual_norm: residual.unwrap_or(f64::NAN),
                chosen: false,
            }
        })
        .collect();
    let (rep, method, solver_failure) =
        pick(&found, &mut optima, &checked, &mut att, n_unknowns, opts);
    let z = rep.z.clone();
    let (tf, t_dur, _, _) = SplineSystem::<Scaled<'_, G>, N>::split(&z);
    // The reported solution is usually one of the optima, already verified above.
    let chosen = found.iter().position(|f| f.rep.z == z);
    let (sys, residual) = match (rule, chosen) {
        (Rule::Square, Some(i)) => verified[i].clone(),
        (Rule::Square, None) => verifying(&systems, &z, opts.residual_tol),
        (Rule::Paper { .. }, _) => (&systems[0], Ok(f64::NAN)),
    };
    let end = sys.end_report(&z);
    let states = sampled(sys, &z, opts.samples);
    let (traj, hs) = describe(sg, setup, lambda, t_dur, &states);
    let h0 = end.as_ref().map_or(f64::NAN, |e| e.h0);
    let (boundary, boundary_error) = boundary_of(&end);
    let (transv, cost) = match &end {
        Ok(e) => (
            [(2.0 * e.h0 + setup.c) * scale, 2.0 * e.tf_condition * scale],
            e.cost * scale,
        ),
        Err(_) => ([f64::NAN; 2], f64::NAN),
    };
    let (joints, torque_x, acc_x) = limit_flags(geom, &traj, opts);
    let maxabs =
        |rows: &Vec<Vec<f64>>| crate::shoot::newton::max_abs(rows.iter().flatten().copied());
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
    if let Some(i) = chosen {
        optima[i].converged = (Checked {
            failure: checked[i].failure.clone(),
            check: check.clone(),
        })
        .status()
            == Status::Converged;
    }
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
        max_torque: maxabs(&traj.torque),
        max_acceleration: maxabs(&traj.acceleration),
        local_optima: optima,
        landscape,
        unknowns: z,
        trajectory: traj,
    })
}

/// `max |H(t) − H(0)| / max(1, |H(0)|)` over the sampled `hs`, NaN when `h0` or any sample is
/// NaN (a sample whose H could not be evaluated is NaN): a drift that cannot be computed must
/// not pass for none.
pub(super) fn h_drift(h0: f64, hs: &[f64]) -> f64 {
    let scale = if h0.is_nan() {
        f64::NAN
    } else {
        h0.abs().max(1.0)
    };
    crate::shoot::newton::max_abs(hs.iter().map(|h| (h - h0) / scale))
}

impl<const N: usize> SplineSetup<'_, N> {
    pub(super) fn kind_level(&self) -> Level {
        match self.kind {
            SplineKind::Cubic => Level::Curvature,
            SplineKind::Effort => Level::Effort,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::h_drift;

    #[test]
    fn h_drift_propagates_nan() {
        assert_eq!(h_drift(2.0, &[2.0, 3.0, 0.0]), 1.0);
        assert_eq!(h_drift(0.5, &[0.5, 0.25]), 0.25);
        assert!(h_drift(2.0, &[2.0, f64::NAN, 3.0]).is_nan());
        assert!(h_drift(f64::NAN, &[2.0, 3.0]).is_nan());
    }
}
