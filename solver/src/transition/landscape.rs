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
/// Newton iterations per grid node and guess, at most: a warm-started node takes one to
/// three, a node at long T where single shooting is ill-conditioned can take twenty or more
/// damped steps; iteration stops earlier once the residual stalls (see [`STALL_RATIO`]).
pub(super) const NODE_ITERATIONS: usize = 40;
/// A node's iteration stops when its residual has not fallen below `STALL_RATIO` times its
/// value [`STALL_WINDOW`] iterations earlier.
const STALL_RATIO: f64 = 0.8;
/// See [`STALL_RATIO`].
const STALL_WINDOW: usize = 3;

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
        let max_norm = |r: &DVector<f64>| crate::shoot::newton::max_abs(r.iter().copied());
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
        let mut norms: Vec<f64> = Vec::with_capacity(self.max_iterations);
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
            // keep iterating while the residual contracts: by at least STALL_RATIO over the
            // last STALL_WINDOW iterations (a slowly contracting node is worth finishing; a
            // stalled one is abandoned early)
            norms.push(norm);
            if norms.len() > STALL_WINDOW
                && norm > STALL_RATIO * norms[norms.len() - 1 - STALL_WINDOW]
            {
                return Ok(None);
            }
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

/// Metric-homotopy seeds per landscape: of the first row when no Hermite guess converges, and
/// of rows above a row without any solved node.
const SEEDS: usize = 8;
/// Seeds per row above a row without any solved node.
const DEAD_ROW_SEEDS: usize = 2;

/// Solve the node `(t_f, T)` by continuation in the metric: from the metric frozen at the
/// start shape (`s = 0`, where the Hermite guess solves the problem) to the true metric
/// (`s = 1`), adaptive steps. Returns the node's value and unknowns, and the right-hand-side
/// evaluations spent.
fn seed<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    solver: &mut NodeSolver,
    tf: f64,
    t: f64,
) -> Result<(Option<(f64, Vec<f64>)>, usize), TransitionError> {
    use crate::problem::wrap::Homotopy;
    let at = |s: f64| Homotopy {
        inner: sg,
        base: setup.x0,
        s,
    };
    let mut evals = 0;
    let Some(mut z) = setup.hermite_z(&at(0.0), tf, t) else {
        return Ok((None, 0));
    };
    let (mut s, mut ds) = (0.0_f64, 0.25_f64);
    while ds > 1.0 / 64.0 {
        let s_next = (s + ds).min(1.0);
        let g = at(s_next);
        let mut sys = setup.system(&g, setup.c, Some(t));
        sys.tol = node_tolerances(&setup.opts.ode);
        sys.fixed_phase = Some(tf);
        solver.lu = None;
        let got = solver.solve::<_, M>(&sys, &z)?;
        evals += sys.rhs_evals();
        match got {
            Some(zn) => {
                z = zn;
                s = s_next;
                ds *= 1.5;
                if s >= 1.0 {
                    let v = sys.last_cost.get() + setup.c * t;
                    return Ok((v.is_finite().then_some((v, z)), evals));
                }
            }
            None => ds *= 0.5,
        }
    }
    Ok((None, evals))
}

/// Consecutive failed sub-step continuations after which a row stops trying them.
const SUBSTEP_FAILS: usize = 3;

/// Sub-steps tried between two rows, in order.
const SUBSTEPS: [usize; 2] = [3, 9];

/// Continue one column from the solved node `(t_f, t_lo)` (unknowns `z_lo`, deviation from
/// the flat solution `d_lo`) up to `t_hi` in equal sub-steps of T, each predicted by the
/// deviation of the last solved sub-step and solved with a fresh Jacobian. Returns the node's
/// value and unknowns at `t_hi` if every sub-step converged, and the right-hand-side
/// evaluations spent.
#[allow(clippy::too_many_arguments)]
fn substep<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    solver: &mut NodeSolver,
    tf: f64,
    t_lo: f64,
    t_hi: f64,
    z_lo: Vec<f64>,
    d_lo: Vec<f64>,
) -> Result<(Option<(f64, Vec<f64>)>, usize), TransitionError> {
    let mut evals = 0;
    for parts in SUBSTEPS {
        let mut d = d_lo.clone();
        let mut last = Some((f64::NAN, z_lo.clone()));
        for k in 1..=parts {
            let t = t_lo + (t_hi - t_lo) * k as f64 / parts as f64;
            let Some(h) = setup.hermite_z(sg, tf, t) else {
                last = None;
                break;
            };
            let mut sys = setup.system(sg, setup.c, Some(t));
            sys.tol = node_tolerances(&setup.opts.ode);
            sys.fixed_phase = Some(tf);
            let mut z0: Vec<f64> = d.iter().zip(&h).map(|(a, b)| a + b).collect();
            z0[0] = tf;
            z0[1] = t;
            solver.lu = None;
            let got = solver.solve::<_, M>(&sys, &z0)?;
            evals += sys.rhs_evals();
            match got {
                Some(z) => {
                    let v = sys.last_cost.get() + setup.c * t;
                    d = z.iter().zip(&h).map(|(a, b)| a - b).collect();
                    last = Some((v, z));
                }
                None => {
                    last = None;
                    break;
                }
            }
        }
        if let Some((v, z)) = last.filter(|(v, _)| v.is_finite()) {
            return Ok((Some((v, z)), evals));
        }
    }
    Ok((None, evals))
}

/// The flat (Hermite) unknowns per node, computed on first use (`Some(None)`: unavailable).
type HermiteCache = Vec<Vec<Option<Option<Vec<f64>>>>>;

/// The flat (Hermite) unknowns at node `(j, i)`, cached.
fn hermite_at<G: Geometry<N>, const N: usize>(
    cache: &mut HermiteCache,
    sg: &G,
    setup: &SplineSetup<'_, N>,
    tf: &[f64],
    rows: &[f64],
    j: usize,
    i: usize,
) -> Option<Vec<f64>> {
    cache[j][i]
        .get_or_insert_with(|| setup.hermite_z(sg, tf[i], rows[j]))
        .clone()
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
    let mut hz: HermiteCache = vec![vec![None; n_tf]; rows.len()];
    let mut solver = NodeSolver::new(NODE_RESIDUAL.max(setup.nopts.tol), NODE_ITERATIONS);
    let evals_before = setup.evals.get();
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
        sys.tol = node_tolerances(&setup.opts.ode);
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
                let h_here = hermite_at(&mut hz, sg, setup, &tf, &rows, j, i);
                let dev = |hz: &mut HermiteCache, jj: usize, ii: usize| -> Option<Vec<f64>> {
                    let z = zs[jj][ii].as_ref()?;
                    let h = hermite_at(hz, sg, setup, &tf, &rows, jj, ii)?;
                    Some(z.iter().zip(&h).map(|(a, b)| a - b).collect())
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
                let lift = |d: Vec<f64>| -> Option<Vec<f64>> {
                    let h = h_here.as_ref()?;
                    let mut z: Vec<f64> = d.iter().zip(h).map(|(a, b)| a + b).collect();
                    z[0] = tfi;
                    z[1] = tj;
                    Some(z)
                };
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
                    if let (Some(zb), Some(db)) = (zs[j - 1][i].clone(), below.clone()) {
                        let r = substep::<_, N, M>(
                            sg,
                            setup,
                            &mut solver,
                            tfi,
                            rows[j - 1],
                            tj,
                            zb,
                            db,
                        )?;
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
        setup
            .evals
            .set(setup.evals.get() + sys.rhs_evals() + extra_evals);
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

/// Basin hopping along the target phase: with the duration fixed at `t` (an optimum's), solve
/// the row `t_f = tf0 + P k / n` (k = 1 … n − 1) by continuation both ways round the period
/// from the solved node `(tf0, t)` with unknowns `z0`, and return the row's local minima whose
/// value is below the value at `tf0` (best first), with the right-hand-side evaluations spent.
///
/// The grid of [`spline_landscape`] marches outward from short T and stops where single
/// shooting no longer follows the solution family; a polished optimum is a solved point at
/// long T, and the row through it reaches basins the march did not.
pub(super) fn row_minima<G: Geometry<N>, const N: usize, const M: usize>(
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
    sys.tol = node_tolerances(&setup.opts.ode);
    let mut solver = NodeSolver::new(NODE_RESIDUAL.max(setup.nopts.tol), NODE_ITERATIONS);
    let mut value = vec![f64::NAN; n];
    let mut zs: Vec<Option<Vec<f64>>> = vec![None; n];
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
        if let (Some(z), Some(h)) = (zs[0].clone(), setup.hermite_z(sg, tf0, t)) {
            hist.push((z.iter().zip(&h).map(|(a, b)| a - b).collect(), z));
        }
        for step in 1..n {
            let k = (step as isize * dir).rem_euclid(n as isize) as usize;
            if zs[k].is_some() {
                break;
            }
            let tfk = tf_at(k);
            let Some(h) = setup.hermite_z(sg, tfk, t) else {
                break;
            };
            let d = match hist.as_slice() {
                [.., (d2, _), (d1, _)] => d1.iter().zip(d2).map(|(a, b)| 2.0 * a - b).collect(),
                [(d1, _)] => d1.clone(),
                [] => break,
            };
            let lift = |d: &Vec<f64>| -> Vec<f64> {
                let mut z: Vec<f64> = d.iter().zip(&h).map(|(a, b)| a + b).collect();
                z[0] = tfk;
                z[1] = t;
                z
            };
            sys.fixed_phase = Some(tfk);
            let mut got = solver.solve::<_, M>(&sys, &lift(&d))?;
            if got.is_none() {
                if let Some((d1, _)) = hist.last() {
                    solver.lu = None;
                    got = solver.solve::<_, M>(&sys, &lift(d1))?;
                }
            }
            let Some(z) = got else {
                break;
            };
            let v = sys.last_cost.get() + setup.c * t;
            if !v.is_finite() {
                break;
            }
            value[k] = v;
            hist.push((z.iter().zip(&h).map(|(a, b)| a - b).collect(), z.clone()));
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
        .filter_map(|(_, i)| zs[i].clone().map(|z| Candidate { z }))
        .collect();
    Ok((out, sys.rhs_evals()))
}
