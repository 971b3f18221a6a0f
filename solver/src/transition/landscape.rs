//! The global phase: the value landscape over the free boundary data.
//!
//! For the splines the free data are the target phase t_f and the duration T. With both fixed the
//! problem is a two-point boundary value problem with both ends given, which is well conditioned
//! for short T (the flat, cubic-Hermite solution is already close). It is solved on a grid
//!
//! ```text
//! t_f ∈ { P i / n_tf : i = 0 … n_tf − 1 }            (periodic)
//! T   ∈ { P (t_min + j Δt) : j = 0, 1, … }            (rows, outward from short T)
//! ```
//!
//! column by column, each node warm-started from the two nodes below it (secant predictor), and
//! the value `V(t_f, T) = J*(t_f, T) + c T` recorded. A column stops at the first row with
//! `c T > V_best`: since `J ≥ 0`, no longer transition can beat the best node found so far.
//! For geodesics the free datum is t_f alone and the scan is `L(t_f)` over the same columns.
//!
//! The grid's local minima (8-neighbourhood, periodic in t_f) are the basins' representatives;
//! [`super::spline`] and [`super::geodesic`] polish the best of them with the square
//! free-boundary system and keep every distinct optimum as data.

use super::*;

/// Settings of the global phase ([`Search::Landscape`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LandscapeOptions {
    /// Target-phase columns over one period of the target gait.
    pub tf_points: usize,
    /// Shortest duration, in target periods.
    pub t_min: f64,
    /// Duration step between rows, in target periods.
    pub t_step: f64,
    /// Longest duration, in target periods (rows stop earlier once `c T` exceeds the best value).
    pub t_max: f64,
    /// How many of the best local minima are polished.
    pub polish: usize,
}

impl Default for LandscapeOptions {
    /// 48 columns (Δt_f = P/48 ≈ 0.021 P); rows from 0.02 P, geometric (ratio 1.5) up to
    /// 0.16 P, then in steps of 0.08 P up to 3 P; six minima polished. See `docs/solver.md` for how the grid was chosen.
    fn default() -> Self {
        Self {
            tf_points: 48,
            t_min: 0.02,
            t_step: 0.08,
            t_max: 3.0,
            polish: 6,
        }
    }
}

/// The value landscape, as data: `value[j][i]` at duration `duration[j]` and target phase
/// `t_f[i]` (physical units; `NaN` where a node was not solved or was pruned by the bound).
/// Geodesics have one row (`duration` empty) holding `L(t_f)`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Landscape {
    /// Target phases of the columns.
    pub t_f: Vec<f64>,
    /// Durations of the rows (empty for geodesics).
    pub duration: Vec<f64>,
    /// `J* + c T` (splines) or `L` (geodesics), one row per duration.
    pub value: Vec<Vec<f64>>,
    /// Nodes solved.
    pub nodes_solved: usize,
    /// Nodes whose boundary value problem did not converge.
    pub nodes_failed: usize,
    /// Right-hand-side evaluations spent on the grid.
    pub rhs_evals: usize,
}

/// One grid node kept as a polishing candidate.
#[derive(Clone, Debug)]
pub(super) struct Candidate {
    /// The node's unknowns.
    pub(super) z: Vec<f64>,
}

/// Indices of the grid's local minima, best first: nodes with a finite value not above any of
/// their (up to) eight neighbours; t_f wraps around, T does not. Unsolved neighbours count as
/// `+∞`.
pub(super) fn local_minima(value: &[Vec<f64>]) -> Vec<(usize, usize)> {
    let rows = value.len();
    let mut out = Vec::new();
    for (j, row) in value.iter().enumerate() {
        let cols = row.len();
        for (i, &v) in row.iter().enumerate() {
            if !v.is_finite() {
                continue;
            }
            let mut is_min = true;
            'nb: for dj in [-1_isize, 0, 1] {
                let jj = j as isize + dj;
                if jj < 0 || jj >= rows as isize {
                    continue;
                }
                for di in [-1_isize, 0, 1] {
                    if di == 0 && dj == 0 {
                        continue;
                    }
                    let ii = (i as isize + di).rem_euclid(cols as isize) as usize;
                    let w = value[jj as usize].get(ii).copied().unwrap_or(f64::NAN);
                    if w.is_finite() && w < v {
                        is_min = false;
                        break 'nb;
                    }
                }
            }
            if is_min {
                out.push((j, i));
            }
        }
    }
    out.sort_by(|a, b| value[a.0][a.1].total_cmp(&value[b.0][b.1]));
    out
}

/// Integration tolerances of the grid nodes.
pub(super) fn node_tolerances(tight: &Tolerances) -> Tolerances {
    Tolerances {
        rtol: tight.rtol.max(1e-6),
        atol: tight.atol.max(1e-8),
        max_steps: tight.max_steps.min(LOOSE_MAX_STEPS),
        ..*tight
    }
}

/// Residual tolerance of a grid node: well above the integration error of
/// [`node_tolerances`], so that Newton never stalls on integrator noise.
pub(super) const NODE_RESIDUAL: f64 = 1e-5;
/// Newton iterations per grid node and guess (a warm-started node takes one to three).
pub(super) const NODE_ITERATIONS: usize = 10;

/// Quasi-Newton for grid nodes: the inverse Jacobian (from one `Dual<M>` evaluation) is kept
/// from node to node and improved by Broyden's update after every step; it is recomputed at the
/// current point when the iteration stops contracting. Along a row of the landscape the shot's
/// map is the same for every node, so most nodes cost a few `f64` shots.
pub(super) struct NodeSolver {
    lu: Option<nalgebra::DMatrix<f64>>,
    /// Residual and Jacobian evaluations so far.
    pub(super) counts: Cell<(usize, usize)>,
    /// Residual tolerance (max-norm of the weighted residual).
    pub(super) tol: f64,
    /// Iterations per node.
    pub(super) max_iterations: usize,
}

impl NodeSolver {
    /// A solver without a Jacobian yet.
    pub(super) fn new(tol: f64, max_iterations: usize) -> Self {
        Self {
            lu: None,
            counts: Cell::new((0, 0)),
            tol,
            max_iterations,
        }
    }

    /// Solve `sys(z) = 0` from `z0`; `None` when the iteration fails. Steps are damped by
    /// backtracking; a stale Jacobian that stops contracting is recomputed. The system's last
    /// residual evaluation is always at the returned point.
    ///
    /// # Errors
    /// [`DimensionMismatch`] when `M` is not the system's dimension.
    pub(super) fn solve<Sys: System, const M: usize>(
        &mut self,
        sys: &Sys,
        z0: &[f64],
    ) -> Result<Option<Vec<f64>>, DimensionMismatch> {
        use nalgebra::DVector;
        if M != sys.dim() || z0.len() != M {
            return Err(DimensionMismatch {
                m: M,
                unknowns: sys.dim(),
            });
        }
        let max_norm = |r: &DVector<f64>| r.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let sq = |r: &DVector<f64>| r.norm_squared();
        let mut z = z0.to_vec();
        let mut buf = vec![0.0; M];
        let counts = &self.counts;
        let mut eval = |z: &[f64]| -> Option<DVector<f64>> {
            let (a, b) = counts.get();
            counts.set((a + 1, b));
            sys.residual(z, &mut buf)
                .ok()
                .map(|()| DVector::from_column_slice(&buf))
        };
        let mut cur: Option<DVector<f64>> = None;
        let mut fresh = false;
        for _ in 0..self.max_iterations {
            if self.lu.is_none() {
                let (a, b) = self.counts.get();
                self.counts.set((a, b + 1));
                let Ok((rv, j)) = newton::jacobian::<Sys, M>(sys, &z) else {
                    return Ok(None);
                };
                let Some(inv) = j.try_inverse() else {
                    return Ok(None);
                };
                self.lu = Some(inv);
                fresh = true;
                cur = Some(rv);
            }
            let rv = match cur.take() {
                Some(rv) => rv,
                None => match eval(&z) {
                    Some(rv) => rv,
                    None => return Ok(None),
                },
            };
            let norm = max_norm(&rv);
            if !norm.is_finite() {
                return Ok(None);
            }
            if norm < self.tol {
                return Ok(Some(z));
            }
            let Some(step) = self.lu.as_ref().map(|h| -(h * &rv)) else {
                return Ok(None);
            };
            let mut alpha = 1.0;
            let mut accepted = None;
            for _ in 0..BACKTRACKS {
                let trial: Vec<f64> = z
                    .iter()
                    .zip(step.iter())
                    .map(|(a, b)| a + alpha * b)
                    .collect();
                if let Some(rt) = eval(&trial) {
                    // Armijo on ½‖R‖²; the contraction ratio is measured in the max-norm
                    let (f0, ft) = (sq(&rv), sq(&rt));
                    if ft.is_finite() && ft <= (1.0 - 1e-4 * alpha) * f0 {
                        let ratio = max_norm(&rt) / norm;
                        accepted = Some((trial, rt, ratio));
                        break;
                    }
                }
                alpha *= 0.5;
            }
            match accepted {
                Some((trial, rt, ratio)) => {
                    // Broyden's good update of the inverse: H += (s − H y) sᵀH / (sᵀ H y)
                    if let Some(h) = self.lu.as_mut() {
                        let sv =
                            DVector::from_iterator(M, trial.iter().zip(&z).map(|(a, b)| a - b));
                        let y = &rt - &rv;
                        let hy = &*h * &y;
                        let denom = sv.dot(&hy);
                        if denom.is_finite() && denom.abs() > 1e-300 {
                            let sth = sv.transpose() * &*h;
                            *h += (&sv - &hy) * sth / denom;
                        }
                    }
                    z = trial;
                    cur = Some(rt);
                    if ratio > 0.5 {
                        // poor contraction: refresh the Jacobian at the new point
                        self.lu = None;
                    }
                    fresh = false;
                }
                None if fresh => return Ok(None),
                None => {
                    self.lu = None;
                    cur = None;
                }
            }
        }
        Ok(None)
    }
}

/// Backtracking halvings per node iteration.
const BACKTRACKS: usize = 5;

/// The rows of the landscape: geometric (ratio 1.5) from `t_min` while that is finer than the
/// uniform step, then uniform; ending at `t_end` (included when `include_end`).
pub(super) fn rows(t_min: f64, t_step: f64, t_end: f64, include_end: bool) -> Vec<f64> {
    let mut out = Vec::new();
    let mut t = t_min;
    while t < t_end * (1.0 - 1e-9) {
        out.push(t);
        t = (t * 1.5).min(t + t_step);
    }
    if include_end || out.is_empty() {
        out.push(t_end);
    }
    out
}

/// The spline landscape over `(t_f, T)` on the (scaled) geometry `sg`.
///
/// Returns the landscape and its local minima as polishing candidates (best first).
pub(super) fn spline_landscape<G: Geometry<N>, const N: usize, const M: usize>(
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
    let mut solver = NodeSolver::new(NODE_RESIDUAL.max(setup.nopts.tol), NODE_ITERATIONS);
    let evals_before = setup.evals.get();
    let mut v_best = f64::INFINITY;
    let (mut solved, mut failed) = (0, 0);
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
        sys.tol = node_tolerances(&setup.opts.ode);
        let mut tried = vec![false; n];
        for dir in [1_isize, -1] {
            for k in 0..2 * n {
                let i = (k as isize * dir).rem_euclid(n as isize) as usize;
                if zs[j][i].is_some() {
                    continue;
                }
                let prev_i = (i as isize - dir).rem_euclid(n as isize) as usize;
                let prev2_i = (i as isize - 2 * dir).rem_euclid(n as isize) as usize;
                let prev = zs[j][prev_i].clone();
                let below = j.checked_sub(1).and_then(|jj| zs[jj][i].clone());
                if tried[i] && prev.is_none() {
                    continue;
                }
                if j > 0 && prev.is_none() && below.is_none() {
                    continue;
                }
                let tfi = tf[i];
                sys.fixed_phase = Some(tfi);
                let pin = |mut z: Vec<f64>| {
                    z[0] = tfi;
                    z[1] = tj;
                    z
                };
                let combine = |a: &Vec<f64>, b: &Vec<f64>, c: &Vec<f64>| -> Vec<f64> {
                    pin(a
                        .iter()
                        .zip(b)
                        .zip(c)
                        .map(|((a, b), c)| a + b - c)
                        .collect())
                };
                let prev2 = zs[j][prev2_i].clone();
                let below2 = j.checked_sub(2).and_then(|jj| zs[jj][i].clone());
                let below_prev = j.checked_sub(1).and_then(|jj| zs[jj][prev_i].clone());
                // Guesses, best first: the bilinear predictor from the solved previous, lower
                // and lower-previous nodes; the secant predictors along the row and the column;
                // the previous and lower nodes; the flat (Hermite) guess.
                let mut guesses: Vec<Vec<f64>> = Vec::with_capacity(5);
                if let (Some(p), Some(b), Some(bp)) = (&prev, &below, &below_prev) {
                    guesses.push(combine(p, b, bp));
                }
                if let (Some(p), Some(p2)) = (&prev, &prev2) {
                    // the periodic phase: the secant runs over the unwrapped t_f
                    guesses.push(combine(p, p, p2));
                }
                if let (Some(b), Some(b2)) = (&below, &below2) {
                    guesses.push(combine(b, b, b2));
                }
                guesses.extend(prev.clone().map(pin));
                if !tried[i] {
                    guesses.extend(below.clone().map(pin));
                    guesses.extend(setup.hermite_z(sg, tfi, tj));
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
                let node = got.and_then(|z| {
                    let v = sys.last_cost.get() + setup.c * tj;
                    v.is_finite().then_some((v, z))
                });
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
        setup.evals.set(setup.evals.get() + sys.rhs_evals());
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
        .filter_map(|(j, i)| zs[j][i].clone().map(|z| Candidate { z }))
        .collect();
    Ok((
        Landscape {
            t_f: tf,
            duration: rows,
            value,
            nodes_solved: solved,
            nodes_failed: failed,
            rhs_evals: setup.evals.get() - evals_before,
        },
        candidates,
    ))
}
