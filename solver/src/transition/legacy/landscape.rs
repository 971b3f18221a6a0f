//! The legacy shot landscape of the splines ([`Search::Landscape`](crate::transition::Search),
//! and the first fallback of the direct search): the value `V(t_f, T) = J*(t_f, T) + c T` of
//! the shot fixed-end problems on a grid (docs/solver.md §1).
//!
//! With both t_f and T fixed the problem is a two-point boundary value problem in the initial
//! costates, well conditioned for short T (the flat, cubic-Hermite solution is already close).
//! It is solved row by row outward from short T, each node warm-started from its solved
//! neighbours by predictors on the deviation from the flat solution
//! ([`crate::transition::legacy::deviation`]), by the quasi-Newton [`NodeSolver`]. A row is
//! solved only while `c T ≤ V_best`: since `J ≥ 0`, no longer transition can beat the best node
//! found so far. Where the march stalls, [`crate::transition::legacy::reach`] seeds and
//! sub-steps it. The grid's local minima are the polish's candidates.

use crate::geometry::Geometry;
use crate::shoot::System;
use crate::transition::candidate::Candidate;
use crate::transition::landscape::{local_minima, rows, Landscape};
use crate::transition::legacy::deviation::{deviation, lifted};
use crate::transition::legacy::node::{NodeSolver, NODE_ITERATIONS};
use crate::transition::legacy::reach::{seed, substep, DEAD_ROW_SEEDS, SEEDS, SUBSTEP_FAILS};
use crate::transition::options::LandscapeOptions;
use crate::transition::report::TransitionError;
use crate::transition::setup::spline::SplineSetup;
use crate::transition::tolerances::{Stage, NODE_RESIDUAL};

/// The flat (Hermite) unknowns per node, computed on first use (`Some(None)`: unavailable).
type HermiteCache = Vec<Vec<Option<Option<Vec<f64>>>>>;

/// The flat (Hermite) unknowns at node `(j, i)`, cached.
fn hermite_at<G: Geometry<N>, const N: usize, const M: usize>(
    cache: &mut HermiteCache,
    sg: &G,
    setup: &SplineSetup<'_, N>,
    tf: &[f64],
    rows: &[f64],
    j: usize,
    i: usize,
) -> Option<Vec<f64>> {
    cache[j][i]
        .get_or_insert_with(|| setup.hermite_z::<_, M>(sg, tf[i], rows[j]))
        .clone()
}

/// The spline landscape over `(t_f, T)` on the (scaled) geometry `sg`.
///
/// Returns the landscape and its local minima as polishing candidates (best first).
pub(crate) fn spline_landscape<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    lo: &LandscapeOptions,
) -> Result<(Landscape, Vec<Candidate>), TransitionError> {
    let period = setup.to.period;
    let n_tf = lo.tf_points.max(1);
    let fixed = setup.opts.fixed_duration;
    // Rows: uniform from t_min; with a fixed duration they march up to it and end there.
    let t_end = fixed.unwrap_or(lo.t_max * period);
    let rows = rows(
        lo.t_min * period,
        lo.t_step * period,
        t_end,
        fixed.is_some(),
    );
    let tf: Vec<f64> = (0..n_tf).map(|i| period * i as f64 / n_tf as f64).collect();
    let mut value = vec![vec![f64::NAN; n_tf]; rows.len()];
    let mut zs: Vec<Vec<Option<Vec<f64>>>> = vec![vec![None; n_tf]; rows.len()];
    let mut hz: HermiteCache = vec![vec![None; n_tf]; rows.len()];
    let mut solver = NodeSolver::new(NODE_RESIDUAL.max(setup.nopts.tol), NODE_ITERATIONS);
    let evals_before = setup.rhs_evals();
    let mut v_best = f64::INFINITY;
    let (mut solved, mut failed) = (0, 0);
    let mut extra_evals = 0;
    let mut seeds_left = SEEDS;
    // Row by row, outward from short T: along a row T is fixed, so the shot's map from the
    // costates to the end state is the same for every column and only the target moves; the
    // quasi-Newton Jacobian carries over from column to column. Each row is swept forward and
    // then backward around the period; a node is attempted only next to a solved one (or in
    // the first row), so regions without a solution cost little.
    let n = n_tf;
    for (j, &tj) in rows.iter().enumerate() {
        if fixed.is_none() && setup.c * tj > v_best {
            break;
        }
        let mut sys = setup.system(sg, setup.c, Some(tj));
        sys.tol = Stage::Node.integration(&setup.opts.ode);
        let mut tried = vec![false; n];
        // A row above a row without any solved node (the march died below it): seed it by the
        // metric homotopy at a few evenly spaced columns, within the landscape's seed budget.
        if j > 0 && !zs[j - 1].iter().any(Option::is_some) {
            for k in 0..DEAD_ROW_SEEDS {
                if seeds_left == 0 {
                    break;
                }
                seeds_left -= 1;
                let i = k * n / DEAD_ROW_SEEDS;
                tried[i] = true;
                let (got, evals) = seed::<_, N, M>(sg, setup, &mut solver, tf[i], tj)?;
                extra_evals += evals;
                if let Some((v, z)) = got {
                    value[j][i] = v;
                    v_best = v_best.min(v);
                    zs[j][i] = Some(z);
                }
            }
        }
        let mut substepped = vec![false; n];
        let mut substep_fails = 0;
        for dir in [1_isize, -1] {
            for k in 0..2 * n {
                let i = (k as isize * dir).rem_euclid(n as isize) as usize;
                if zs[j][i].is_some() {
                    continue;
                }
                let prev_i = (i as isize - dir).rem_euclid(n as isize) as usize;
                let prev2_i = (i as isize - 2 * dir).rem_euclid(n as isize) as usize;
                // Predictors work on the deviation from the flat (Hermite) solution, D = z − H:
                // the costates grow like powers of 1/T, the deviation varies smoothly.
                let h_here = hermite_at::<_, N, M>(&mut hz, sg, setup, &tf, &rows, j, i);
                let dev = |hz: &mut HermiteCache, jj: usize, ii: usize| -> Option<Vec<f64>> {
                    let z = zs[jj][ii].as_ref()?;
                    let h = hermite_at::<_, N, M>(hz, sg, setup, &tf, &rows, jj, ii)?;
                    Some(deviation(z, &h))
                };
                let prev = dev(&mut hz, j, prev_i);
                let prev2 = dev(&mut hz, j, prev2_i);
                let below = j.checked_sub(1).and_then(|jj| dev(&mut hz, jj, i));
                let below2 = j.checked_sub(2).and_then(|jj| dev(&mut hz, jj, i));
                let below_prev = j.checked_sub(1).and_then(|jj| dev(&mut hz, jj, prev_i));
                let have_prev = zs[j][prev_i].is_some();
                let have_below = j > 0 && zs[j - 1][i].is_some();
                if tried[i] && !have_prev {
                    continue;
                }
                if j > 0 && !have_prev && !have_below {
                    continue;
                }
                let tfi = tf[i];
                sys.fixed_phase = Some(tfi);
                // a deviation predictor plus the flat solution here, with (t_f, T) pinned
                let lift = |d: Vec<f64>| h_here.as_ref().map(|h| lifted(&d, h, tfi, tj));
                let lin = |a: &Vec<f64>, b: &Vec<f64>, c: &Vec<f64>, w: f64| -> Vec<f64> {
                    a.iter()
                        .zip(b)
                        .zip(c)
                        .map(|((a, b), c)| a + w * (b - c))
                        .collect()
                };
                // the secant along the column, weighted by the (geometric) row spacing
                let w_col = if j >= 2 {
                    (tj - rows[j - 1]) / (rows[j - 1] - rows[j - 2])
                } else {
                    1.0
                };
                // Guesses, best first: the bilinear predictor from the solved previous, lower
                // and lower-previous nodes; the secant predictors along the row and the column;
                // the previous and lower nodes; the flat (Hermite) guess.
                let mut guesses: Vec<Vec<f64>> = Vec::with_capacity(6);
                if let (Some(p), Some(b), Some(bp)) = (&prev, &below, &below_prev) {
                    guesses.extend(lift(lin(p, b, bp, 1.0)));
                }
                if let (Some(p), Some(p2)) = (&prev, &prev2) {
                    // the periodic phase: the secant runs over the unwrapped t_f
                    guesses.extend(lift(lin(p, p, p2, 1.0)));
                }
                if let (Some(b), Some(b2)) = (&below, &below2) {
                    guesses.extend(lift(lin(b, b, b2, w_col)));
                }
                guesses.extend(prev.clone().and_then(lift));
                if !tried[i] {
                    guesses.extend(below.clone().and_then(lift));
                    guesses.extend(h_here.clone());
                }
                tried[i] = true;
                let mut got = None;
                for z0 in guesses {
                    if let Some(z) = solver.solve::<_, M>(&sys, &z0)? {
                        got = Some(z);
                        break;
                    }
                }
                // the last residual evaluation was at the solution: its cost is the node's J*
                let mut node = got.and_then(|z| {
                    let v = sys.last_cost.get() + setup.c * tj;
                    v.is_finite().then_some((v, z))
                });
                // The first row without any solved node: seed it by the metric homotopy from
                // the flat metric frozen at the start shape (where the Hermite guess is exact).
                if node.is_none() && j == 0 && seeds_left > 0 && !zs[0].iter().any(Option::is_some)
                {
                    seeds_left -= 1;
                    let r = seed::<_, N, M>(sg, setup, &mut solver, tfi, tj)?;
                    extra_evals += r.1;
                    node = r.0;
                }
                // A node whose lower neighbour is solved but whose predictors all failed:
                // continue up the column in sub-steps of T (the nonlinearity of the fixed-end
                // problem grows with T, so a full row step can be too long).
                if node.is_none() && have_below && !substepped[i] && substep_fails < SUBSTEP_FAILS {
                    substepped[i] = true;
                    if let Some(db) = below.as_deref() {
                        let r =
                            substep::<_, N, M>(sg, setup, &mut solver, tfi, rows[j - 1], tj, db)?;
                        extra_evals += r.1;
                        node = r.0;
                        substep_fails = if node.is_some() { 0 } else { substep_fails + 1 };
                    }
                }
                if let Some((v, z)) = node {
                    value[j][i] = v;
                    v_best = v_best.min(v);
                    zs[j][i] = Some(z);
                }
            }
        }
        solved += zs[j].iter().filter(|z| z.is_some()).count();
        failed += tried
            .iter()
            .zip(&zs[j])
            .filter(|(t, z)| **t && z.is_none())
            .count();
        setup.add_evals(sys.rhs_evals() + extra_evals);
        extra_evals = 0;
    }
    // With a fixed duration only the last row is the landscape of the problem.
    let minima = if fixed.is_some() {
        let last = rows.len() - 1;
        local_minima(&value[last..])
            .into_iter()
            .map(|(_, i)| (last, i))
            .collect()
    } else {
        local_minima(&value)
    };
    let candidates = minima
        .into_iter()
        .filter_map(|(j, i)| zs[j][i].clone().map(Candidate::single))
        .collect();
    Ok((
        Landscape {
            t_f: tf,
            duration: rows,
            value,
            nodes_solved: solved,
            nodes_failed: failed,
            rhs_evals: setup.rhs_evals() - evals_before,
            resolution: None,
        },
        candidates,
    ))
}
