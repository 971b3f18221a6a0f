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
    /// 48 columns (Δt_f = P/48 ≈ 0.021 P), rows from 0.02 P in steps of 0.04 P up to 3 P,
    /// six minima polished. See `docs/solver.md` for how the grid was chosen.
    fn default() -> Self {
        Self {
            tf_points: 48,
            t_min: 0.02,
            t_step: 0.04,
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
        rtol: tight.rtol.max(1e-8),
        atol: tight.atol.max(1e-10),
        max_steps: tight.max_steps.min(LOOSE_MAX_STEPS),
        ..*tight
    }
}

/// Residual tolerance of a grid node: well above the integration error of
/// [`node_tolerances`], so that Newton never stalls on integrator noise.
pub(super) const NODE_RESIDUAL: f64 = 1e-6;
/// Newton iterations per grid node and guess (a warm-started node takes one to three).
pub(super) const NODE_ITERATIONS: usize = 8;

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
    let mut rows: Vec<f64> = Vec::new();
    let t_end = fixed.unwrap_or(lo.t_max * period);
    let mut t = lo.t_min * period;
    while t < t_end * (1.0 - 1e-9) {
        rows.push(t);
        t += lo.t_step * period;
    }
    if fixed.is_some() || rows.is_empty() {
        rows.push(t_end);
    }
    let tf: Vec<f64> = (0..n_tf).map(|i| period * i as f64 / n_tf as f64).collect();
    let mut value = vec![vec![f64::NAN; n_tf]; rows.len()];
    let mut zs: Vec<Vec<Option<Vec<f64>>>> = vec![vec![None; n_tf]; rows.len()];
    let mut nopts = setup.nopts.clone();
    nopts.tol = NODE_RESIDUAL.max(setup.nopts.tol);
    nopts.max_iterations = NODE_ITERATIONS;
    let mut v_best = f64::INFINITY;
    let (mut solved, mut failed) = (0, 0);
    for (i, &tfi) in tf.iter().enumerate() {
        let mut below: [Option<Vec<f64>>; 2] = [None, None];
        for (j, &tj) in rows.iter().enumerate() {
            if fixed.is_none() && setup.c * tj > v_best {
                break;
            }
            let mut sys = setup.system(sg, setup.c, Some(tj));
            sys.fixed_phase = Some(tfi);
            sys.tol = node_tolerances(&setup.opts.ode);
            let pin = |mut z: Vec<f64>| {
                z[0] = tfi;
                z[1] = tj;
                z
            };
            let mut guesses: Vec<Vec<f64>> = Vec::with_capacity(3);
            match (&below[0], &below[1]) {
                (Some(a), Some(b)) => {
                    guesses.push(pin(a.iter().zip(b).map(|(x, y)| 2.0 * x - y).collect()));
                    guesses.push(pin(a.clone()));
                }
                (Some(a), None) => guesses.push(pin(a.clone())),
                _ => {}
            }
            if i > 0 {
                if let Some(z) = &zs[j][i - 1] {
                    guesses.push(pin(z.clone()));
                }
            }
            if below[0].is_none() {
                if let Some(z) = setup.hermite_z(sg, tfi, tj) {
                    guesses.push(z);
                }
            }
            let mut got = None;
            for z0 in guesses {
                let rep = newton::solve::<_, M>(&sys, &z0, &nopts)?;
                if rep.outcome == Outcome::Converged {
                    got = Some(rep.z);
                    break;
                }
            }
            let node = got.and_then(|z| {
                let v = sys.end_report(&z).ok()?.cost + setup.c * tj;
                v.is_finite().then_some((v, z))
            });
            setup.evals.set(setup.evals.get() + sys.rhs_evals());
            match node {
                Some((v, z)) => {
                    solved += 1;
                    value[j][i] = v;
                    v_best = v_best.min(v);
                    below = [Some(z.clone()), below[0].take()];
                    zs[j][i] = Some(z);
                }
                None => {
                    failed += 1;
                    below = [None, None];
                }
            }
        }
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
        .filter_map(|(j, i)| {
            zs[j][i].clone().map(|z| Candidate { z })
        })
        .collect();
    Ok((
        Landscape {
            t_f: tf,
            duration: rows,
            value,
            nodes_solved: solved,
            nodes_failed: failed,
        },
        candidates,
    ))
}
