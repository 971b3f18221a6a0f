//! Ways to reach landscape nodes and basins that the march outward from short T misses: the
//! metric-homotopy seed of a node, sub-steps of T up a column, and basin hops along t_f through
//! an optimum.

use crate::geometry::Geometry;
use crate::problem::wrap::Homotopy;
use crate::shoot::System;
use crate::transition::candidate::Candidate;
use crate::transition::continuation::{follow, FIRST_STEP, SEED_MIN_STEP};
use crate::transition::landscape::local_minima;
use crate::transition::legacy::deviation::{deviation, lifted};
use crate::transition::legacy::node::{NodeSolver, NODE_ITERATIONS};
use crate::transition::report::TransitionError;
use crate::transition::setup::spline::SplineSetup;
use crate::transition::tolerances::{Stage, NODE_RESIDUAL};

/// A solved node: its value `J* + c T` and its unknowns.
pub(crate) type Solved = (f64, Vec<f64>);

/// Metric-homotopy seeds per landscape: of the first row when no Hermite guess converges, and
/// of rows above a row without any solved node.
pub(crate) const SEEDS: usize = 8;
/// Seeds per row above a row without any solved node.
pub(crate) const DEAD_ROW_SEEDS: usize = 2;

/// Solve the node `(t_f, T)` by continuation in the metric: from the metric frozen at the
/// start shape (`s = 0`, where the Hermite guess solves the problem) to the true metric
/// (`s = 1`), by the one adaptive loop ([`follow`], with the seed's smallest step). Returns
/// the node's value and unknowns, and the right-hand-side evaluations spent.
pub(crate) fn seed<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    solver: &mut NodeSolver,
    tf: f64,
    t: f64,
) -> Result<(Option<Solved>, usize), TransitionError> {
    let at = |s: f64| Homotopy {
        inner: sg,
        base: setup.x0,
        s,
    };
    let mut evals = 0;
    let Some(mut z) = setup.hermite_z::<_, M>(&at(0.0), tf, t) else {
        return Ok((None, 0));
    };
    let end = follow(FIRST_STEP, SEED_MIN_STEP, |s, last| {
        let g = at(s);
        let mut sys = setup.system(&g, setup.c, Some(t));
        sys.tol = Stage::Node.integration(&setup.opts.ode);
        sys.fixed_phase = Some(tf);
        solver.forget_jacobian();
        let got = solver.solve::<_, M>(&sys, &z)?;
        evals += sys.rhs_evals();
        let Some(zn) = got else {
            return Ok::<_, TransitionError>(None);
        };
        z = zn;
        // at s = 1 the node's value (`None` when it is not finite: the seed failed)
        let v = sys.last_cost.get() + setup.c * t;
        Ok(Some((last && v.is_finite()).then(|| (v, z.clone()))))
    })?;
    Ok((end.flatten(), evals))
}

/// Consecutive failed sub-step continuations after which a row stops trying them.
pub(crate) const SUBSTEP_FAILS: usize = 3;

/// Sub-steps tried between two rows, in order.
const SUBSTEPS: [usize; 2] = [3, 9];

/// Continue one column from the solved node `(t_f, t_lo)` (deviation from the flat solution
/// `d_lo`) up to `t_hi` in equal sub-steps of T ([`march`]). Returns the node's
/// value and unknowns at `t_hi` if every sub-step converged, and the right-hand-side
/// evaluations spent.
#[allow(clippy::too_many_arguments)]
pub(crate) fn substep<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    solver: &mut NodeSolver,
    tf: f64,
    t_lo: f64,
    t_hi: f64,
    d_lo: &[f64],
) -> Result<(Option<Solved>, usize), TransitionError> {
    let mut evals = 0;
    for parts in SUBSTEPS {
        let path: Vec<(f64, f64)> = (1..=parts)
            .map(|k| (tf, t_lo + (t_hi - t_lo) * k as f64 / parts as f64))
            .collect();
        let last = march::<_, N, M>(sg, setup, solver, d_lo, &path, &mut evals)?;
        if let Some((v, z)) = last.filter(|(v, _)| v.is_finite()) {
            return Ok((Some((v, z)), evals));
        }
    }
    Ok((None, evals))
}

/// Continue from a solved node whose deviation from the flat solution is `d0` through the
/// points `path` of `(t_f, T)`, each predicted by the deviation of the last solved point and
/// solved with a fresh Jacobian. Returns the last point's value and unknowns if every point
/// converged (`None` for an empty path); adds the right-hand-side evaluations to `evals`.
fn march<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    solver: &mut NodeSolver,
    d0: &[f64],
    path: &[(f64, f64)],
    evals: &mut usize,
) -> Result<Option<Solved>, TransitionError> {
    let mut d = d0.to_vec();
    let mut last = None;
    for &(tf, t) in path {
        let Some(h) = setup.hermite_z::<_, M>(sg, tf, t) else {
            return Ok(None);
        };
        let mut sys = setup.system(sg, setup.c, Some(t));
        sys.tol = Stage::Node.integration(&setup.opts.ode);
        sys.fixed_phase = Some(tf);
        solver.forget_jacobian();
        let got = solver.solve::<_, M>(&sys, &lifted(&d, &h, tf, t))?;
        *evals += sys.rhs_evals();
        let Some(z) = got else {
            return Ok(None);
        };
        d = deviation(&z, &h);
        last = Some((sys.last_cost.get() + setup.c * t, z));
    }
    Ok(last)
}

/// Basin hopping along the target phase: with the duration fixed at `t` (an optimum's), solve
/// the row `t_f = tf0 + P k / n` (k = 1 … n − 1) by continuation both ways round the period
/// from the solved node `(tf0, t)` with unknowns `z0`, and return the row's local minima whose
/// value is below the value at `tf0` (best first), with the right-hand-side evaluations spent.
///
/// The grid of the shot landscape marches outward from short T and stops where single
/// shooting no longer follows the solution family; a polished optimum is a solved point at
/// long T, and the row through it reaches basins the march did not.
pub(crate) fn row_minima<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    n_tf: usize,
    t: f64,
    tf0: f64,
    z0: &[f64],
) -> Result<(Vec<Candidate>, usize), TransitionError> {
    let period = setup.to.period;
    let n = n_tf.max(3);
    let tf_at = |k: usize| (tf0 + period * k as f64 / n as f64).rem_euclid(period);
    let mut sys = setup.system(sg, setup.c, Some(t));
    sys.tol = Stage::Node.integration(&setup.opts.ode);
    let mut solver = NodeSolver::new(NODE_RESIDUAL.max(setup.nopts.tol), NODE_ITERATIONS);
    let mut value = vec![f64::NAN; n];
    let mut zs: Vec<Option<Vec<f64>>> = vec![None; n];
    let mut hop_evals = 0;
    // the start node, re-solved with the duration fixed (its value is the row's reference)
    sys.fixed_phase = Some(tf0);
    let mut start = z0.to_vec();
    start[0] = tf0;
    start[1] = t;
    let Some(z) = solver.solve::<_, M>(&sys, &start)? else {
        return Ok((Vec::new(), sys.rhs_evals()));
    };
    value[0] = sys.last_cost.get() + setup.c * t;
    zs[0] = Some(z);
    for dir in [1_isize, -1] {
        let mut hist: Vec<(Vec<f64>, Vec<f64>)> = Vec::new(); // (deviation, z) of the last nodes
        if let (Some(z), Some(h)) = (zs[0].clone(), setup.hermite_z::<_, M>(sg, tf0, t)) {
            hist.push((deviation(&z, &h), z));
        }
        for step in 1..n {
            let k = (step as isize * dir).rem_euclid(n as isize) as usize;
            if zs[k].is_some() {
                break;
            }
            let tfk = tf_at(k);
            let Some(h) = setup.hermite_z::<_, M>(sg, tfk, t) else {
                break;
            };
            let d = match hist.as_slice() {
                [.., (d2, _), (d1, _)] => d1.iter().zip(d2).map(|(a, b)| 2.0 * a - b).collect(),
                [(d1, _)] => d1.clone(),
                [] => break,
            };
            sys.fixed_phase = Some(tfk);
            let mut got = solver
                .solve::<_, M>(&sys, &lifted(&d, &h, tfk, t))?
                .map(|z| (sys.last_cost.get() + setup.c * t, z));
            if got.is_none() {
                if let Some((d1, _)) = hist.last() {
                    solver.forget_jacobian();
                    got = solver
                        .solve::<_, M>(&sys, &lifted(d1, &h, tfk, t))?
                        .map(|z| (sys.last_cost.get() + setup.c * t, z));
                }
            }
            // still nothing: continue from the last solved node in sub-steps of t_f
            if got.is_none() {
                if let Some((d1, _)) = hist.last() {
                    let tf_last =
                        tf_at((((step - 1) as isize) * dir).rem_euclid(n as isize) as usize);
                    let dtf = period * dir as f64 / n as f64;
                    for parts in SUBSTEPS {
                        let path: Vec<(f64, f64)> = (1..=parts)
                            .map(|q| (tf_last + dtf * q as f64 / parts as f64, t))
                            .collect();
                        if let Some((v, mut z)) =
                            march::<_, N, M>(sg, setup, &mut solver, d1, &path, &mut hop_evals)?
                        {
                            z[0] = tfk;
                            got = Some((v, z));
                            break;
                        }
                    }
                }
            }
            let Some((v, z)) = got else {
                break;
            };
            if !v.is_finite() {
                break;
            }
            value[k] = v;
            hist.push((deviation(&z, &h), z.clone()));
            if hist.len() > 2 {
                hist.remove(0);
            }
            zs[k] = Some(z);
        }
    }
    let reference = value[0];
    let minima = local_minima(std::slice::from_ref(&value));
    let out = minima
        .into_iter()
        .filter(|&(_, i)| i != 0 && value[i] < reference * (1.0 - 1e-9))
        .filter_map(|(_, i)| zs[i].clone().map(Candidate::single))
        .collect();
    Ok((out, sys.rhs_evals() + hop_evals))
}
