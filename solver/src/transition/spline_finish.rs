//! The post-processing of a spline solution into a [`Transition`]: every distinct optimum and
//! the reported one described on the integration that verifies it, sampled, and given its
//! status by the one rule ([`decide_status`]).

use super::fine::verifying;
use super::spline::{leaves_limits, pick, sampled, SplineSetup, LIMIT_SAMPLES};
use super::*;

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
) -> Result<Transition, TransitionError> {
    let opts = setup.opts;
    let to = setup.to;
    let n_unknowns = 2 * N + 2;
    let systems = setup.systems(sg);
    let scale = lambda.powf(opts.cost.scale_power());
    // Every distinct optimum, described on its own recomputed trajectory.
    let found = att.sorted();
    let verified: Vec<_> = found
        .iter()
        .map(|f| verifying(&systems, &f.rep.z, opts.residual_tol))
        .collect();
    let mut optima: Vec<LocalOptimum> = found
        .iter()
        .zip(&verified)
        .map(|(f, (sys, norm))| {
            let norm = norm.clone().unwrap_or(f64::NAN);
            let states = sampled(sys, &f.rep.z, LIMIT_SAMPLES);
            let end = sys.end_report(&f.rep.z).ok();
            LocalOptimum {
                value: f.objective * scale,
                cost: end.map_or(f64::NAN, |e| e.cost * scale),
                t_f: wrap_phase(f.rep.z[0], to.period),
                duration: f.rep.z[1],
                leaves_joint_limits: leaves_limits(geom, states.iter().map(|(_, y)| y[0])),
                converged: norm.is_finite() && norm < opts.residual_tol,
                residual_norm: norm,
                chosen: false,
            }
        })
        .collect();
    let (rep, method, solver_failure) = pick(&found, &mut optima, &mut att, n_unknowns, opts);
    let z = rep.z.clone();
    let (tf, t_dur, _, _) = SplineSystem::<Scaled<'_, G>, N>::split(&z);
    // The reported solution is usually one of the optima, already verified above.
    let (sys, residual) = found.iter().position(|f| f.rep.z == z).map_or_else(
        || verifying(&systems, &z, opts.residual_tol),
        |i| verified[i].clone(),
    );
    let end = sys.end_report(&z);
    let states = sampled(sys, &z, opts.samples);
    let mut traj = Trajectory::default();
    let mut drift = 0.0_f64;
    let mut jet = GeometryJet::<f64, N>::default();
    let h0 = end.as_ref().map_or(f64::NAN, |e| e.h0);
    for (tau, y) in &states {
        if sg.eval(&y[0], setup.kind_level(), &mut jet).is_err() {
            continue;
        }
        let a = match setup.kind {
            SplineKind::Cubic => y[2],
            SplineKind::Effort => mat_vec(&jet.h_inv, &y[2]),
        };
        let h = match setup.kind {
            SplineKind::Cubic => cubic::hamiltonian(&jet, &y[1], &y[2], &y[3]),
            SplineKind::Effort => crate::problem::effort::hamiltonian(&jet, &y[1], &y[2], &y[3]),
        };
        drift = drift.max((h - h0).abs() / h0.abs().max(1.0));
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
    let (boundary, transv, cost) = match &end {
        Ok(e) => {
            let mut b: Vec<f64> = e.dx.to_vec();
            b.extend_from_slice(&e.dv);
            (
                b,
                [(2.0 * e.h0 + setup.c) * scale, 2.0 * e.tf_condition * scale],
                e.cost * scale,
            )
        }
        Err(_) => (vec![f64::NAN; 2 * N], [f64::NAN; 2], f64::NAN),
    };
    let boundary_error = crate::shoot::newton::max_abs(boundary.iter().copied());
    let (joints, torque_x, acc_x) = limit_flags(geom, &traj, opts);
    let maxabs = |rows: &Vec<Vec<f64>>| rows.iter().flatten().fold(0.0_f64, |m, x| m.max(x.abs()));
    let check = Recomputed {
        residual,
        tol: opts.residual_tol,
        duration: t_dur,
        duration_limit: sys.t_max,
        t_f: tf,
        violated: enforced_violation(opts.enforce_limits, joints, torque_x, acc_x),
    };
    let status = decide_status(solver_failure, &check);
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

impl<const N: usize> SplineSetup<'_, N> {
    pub(super) fn kind_level(&self) -> Level {
        match self.kind {
            SplineKind::Cubic => Level::Curvature,
            SplineKind::Effort => Level::Effort,
        }
    }
}
