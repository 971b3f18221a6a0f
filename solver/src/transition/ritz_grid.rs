//! The default global phase ([`Search::Ritz`]): the value landscape of the direct (Ritz)
//! approximation of the fixed-end problems, whose minima are polished by shooting.
//!
//! For each node `(t_f, T)` of the grid the fixed-end spline problem is minimized over the
//! curve family of [`crate::ritz::Basis`] (the Hermite curve plus polynomial bubble modes) by
//! Gauss–Newton, warm-started from the solved neighbour of the node; the node's value is
//! `V(t_f, T) = J_K(t_f, T) + c T`. No costate equation is integrated, so every duration is as
//! well conditioned as a short one and no node is lost to a shot that cannot be integrated.
//! `J_K` is an upper bound of the fixed-end optimum on the family, converging to it
//! spectrally in the number of modes; it only has to rank the basins. The grid's local minima
//! are refined in `(t_f, T)` (a parabola through each minimum and its neighbours along each
//! axis), re-solved there, and turned into shooting unknowns `(t_f, T, p₀, q₀)` by the covariant
//! initial data of the direct solution; [`super::spline`] polishes them exactly on the square
//! free-boundary system.

use super::grid_sweep::{sweep, Ends, Sweep};
use super::landscape::{local_minima, rows, Candidate, Landscape};
use super::short_band::{short_band, shortest_scale, Band, Resolution};
use super::*;
use crate::ritz::{Basis, FixedEnds, Workspace};
use crate::shoot::guess::covariant_data;

/// Settings of the default global phase ([`Search::Ritz`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RitzOptions {
    /// Target-phase columns over one period of the target gait.
    pub tf_points: usize,
    /// Shortest duration, in target periods.
    pub t_min: f64,
    /// Largest duration step between rows, in target periods (rows are geometric, ratio 1.5,
    /// while that is finer).
    pub t_step: f64,
    /// Longest duration, in target periods (rows stop earlier once `c T` exceeds the best value).
    pub t_max: f64,
    /// Bubble modes of the curve family at the shortest durations (polynomial degree
    /// `modes + 3`).
    pub modes: usize,
    /// Modes added per target period of duration: a row of duration `T` uses
    /// `modes + ⌈modes_per_period · T / P⌉` modes, on `2 (modes + 1)` Gauss–Legendre nodes.
    pub modes_per_period: f64,
    /// A node's Gauss–Newton iteration stops once a step lowers its cost by less than this,
    /// relatively.
    pub node_tolerance: f64,
    /// How many of the best local minima are polished.
    pub polish: usize,
    /// Right-hand-side evaluations that the fallback searches (the shot landscape, then the
    /// multistart and its continuations) may spend when no direct candidate polishes. Past it
    /// no further shot is started, and a transition that found nothing reports
    /// [`crate::transition::FailureReason::BudgetExhausted`].
    pub fallback_rhs_budget: usize,
    /// Use two threads: for the two halves of each grid row (`grid_sweep`), and for two of the
    /// grid's minima at a time as they are refined and polished (`pair`). Every piece is the
    /// same with or without it and is combined in the same order, so it changes the wall time
    /// and nothing else.
    pub parallel: bool,
    /// Resolve the rows whose basins are narrower than the columns (docs/solver.md, "The short rows"):
    /// on by default; off leaves the uniform grid alone (for comparison).
    pub short_rows: bool,
}

/// The default [`RitzOptions::fallback_rhs_budget`]: about eight times the most that a direct
/// search and its polish spent on any of the demo's transitions at three to five links
/// (260 000, a five-link acceleration transition), and enough for the fallbacks to find the
/// acceleration transition of `solver/tests/integration/shoot_budget.rs` (half of it is
/// not). At six links, where a right-hand side in the splines' dual width costs about 0.1 ms,
/// the fallbacks then give up after a few minutes instead of running on for tens of minutes.
pub const FALLBACK_RHS_BUDGET: usize = 2_000_000;

impl Default for RitzOptions {
    /// 48 columns, rows from 0.02 P (geometric, ratio 1.5) up to steps of 0.1 P and 2 P,
    /// 4 + 8 T / P modes, node tolerance 1e-5, 6 minima polished, a fallback budget of
    /// [`FALLBACK_RHS_BUDGET`] right-hand sides, two threads, the short rows resolved. See `docs/solver.md` for how they were chosen.
    fn default() -> Self {
        Self {
            tf_points: 48,
            t_min: 0.02,
            t_step: 0.1,
            t_max: 2.0,
            modes: 4,
            modes_per_period: 8.0,
            node_tolerance: 1e-5,
            polish: 6,
            fallback_rhs_budget: FALLBACK_RHS_BUDGET,
            parallel: true,
            short_rows: true,
        }
    }
}

/// Modes and quadrature nodes (at least) of the family the candidates are re-solved on. The
/// polish starts from this solution's third derivatives, so it needs more modes than the cost:
/// with 16 modes the five-link perfect-fluid torque transition at t₀ = P / 12 starts its
/// multiple shots with residuals of order 1 and no partition converges; with 32 the
/// eight-segment shot converges in 3 iterations. On the three-link demo cases 32 modes cost
/// 1–8 % more geometry evaluations and change no optimum.
const FINE_MODES: usize = 32;
const FINE_NODES: usize = 64;

/// The direct problem at `(tf, t)`.
pub(super) fn problem<'a, G: Geometry<N>, const N: usize>(
    sg: &'a G,
    setup: &SplineSetup<'_, N>,
    basis: &'a Basis,
    tf: f64,
    t: f64,
) -> FixedEnds<'a, G, N> {
    FixedEnds {
        geom: sg,
        kind: setup.kind,
        basis,
        x0: setup.x0,
        v0: setup.v0,
        x1: setup.to.eval(tf, 0),
        v1: setup.to.eval(tf, 1),
        duration: t,
    }
}

/// Minimize the direct problem at `(tf, t)` from the guesses (to relative decrease `rel`),
/// keeping the lowest minimum: at long durations the direct problem has several local minima
/// (curves winding differently), and the neighbours' solutions may lie on different ones.
/// With several guesses each is first minimized to [`SCREEN_DECREASE`] only, and the lowest
/// of those continues to `rel`.
pub(super) fn solve_node<G: Geometry<N>, const N: usize, const M: usize>(
    prob: &FixedEnds<'_, G, N>,
    guesses: &[&[f64]],
    ws: &mut Workspace,
    rel: f64,
) -> Option<(f64, Vec<f64>)> {
    let screen = if guesses.len() > 1 {
        SCREEN_DECREASE.max(rel)
    } else {
        rel
    };
    let mut best: Option<(f64, Vec<f64>)> = None;
    for g in guesses {
        let mut c = g.to_vec();
        if let Ok(j) = prob.minimize_to::<M>(&mut c, ws, screen) {
            if j.is_finite() && best.as_ref().is_none_or(|(b, _)| j < *b) {
                best = Some((j, c));
            }
        }
    }
    if screen > rel {
        let (_, mut c) = best?;
        let j = prob.minimize_to::<M>(&mut c, ws, rel).ok()?;
        return j.is_finite().then_some((j, c));
    }
    best
}

/// The relative decrease at which the guesses of a node are compared (see [`solve_node`]):
/// on the 24 demo spline cases, comparing them at their start values instead loses two deep
/// basins, and comparing after one accepted step loses two of the four-link demo's torque
/// optima. At 1e-1 every optimum of the three-, four- and five-link demos (108 transitions)
/// and of 72 other start phases (t₀ = k/24, k odd: three links, four links with the bundled
/// and with the serpenoid gaits) is the one reached at 1e-2, or lower (one four-link case,
/// 1.2 %), for 5 % (three and four links) to 12 % (five links) fewer instructions.
const SCREEN_DECREASE: f64 = 1e-1;

/// Only minima whose direct value is at most this multiple of the best one are polished
/// (unless the best optimum inside the joint limits is asked for).
const POLISH_WINDOW: f64 = 1.25;

/// Only refined minima whose fine direct value is at most this multiple of the best one are
/// polished (unless the best optimum inside the joint limits is asked for). On the 24 demo
/// spline cases a refined minimum's fine value exceeded its polished optimum by at most 2.4 %,
/// so a window of 5 % would reach the same best optima about 20 % faster; it is wider so that
/// the result lists the shallower basins as local optima too (the two-basin test asks for
/// both).
const FINE_WINDOW: f64 = 1.25;

/// The vertex offset (in units of the spacing, within ±1) of the parabola through `(−a, l)`,
/// `(0, m)`, `(b, r)`; 0 when the three points do not bracket a minimum.
pub(super) fn vertex(l: f64, m: f64, r: f64, a: f64, b: f64) -> f64 {
    if !(l.is_finite() && r.is_finite()) {
        return 0.0;
    }
    // p(x) = m + βx + γx² through the three points
    let d1 = (m - l) / a; // β − aγ
    let d2 = (r - m) / b; // β + bγ
    let gamma = (d2 - d1) / (a + b);
    if gamma.is_nan() || gamma <= 0.0 {
        return 0.0;
    }
    let beta = d2 - b * gamma;
    let x = -beta / (2.0 * gamma);
    x.clamp(-a, b)
}

/// The solved grid, as [`refine_minimum`] reads it.
struct Grid<'a> {
    tf: &'a [f64],
    rows: &'a [f64],
    value: &'a [Vec<f64>],
    cs: &'a [Vec<Option<Vec<f64>>>],
    /// The duration is fixed (one row).
    fixed: bool,
}

/// The grid minimum at row `j`, column `i` as a polishing candidate, with its fine direct value:
/// `(t_f, T)` refined by the parabola through it and its neighbours on each axis, the refined
/// point and the node re-solved on the family `fine` (the lower one kept), and its shooting
/// unknowns and interior states from that solution. `None` when it cannot be.
fn refine_minimum<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    grid: &Grid<'_>,
    fine: &Basis,
    (j, i): (usize, usize),
    ws: &mut Workspace,
) -> Option<(f64, Candidate)> {
    let (tf, rows, value) = (grid.tf, grid.rows, grid.value);
    let (n, period) = (tf.len(), setup.to.period);
    let c0 = grid.cs[j][i].clone()?;
    // refine (t_f, T) by the parabola through the minimum and its neighbours on each axis
    let dtf = period / n as f64;
    let (il, ir) = ((i + n - 1) % n, (i + 1) % n);
    let mut tf_ref = tf[i] + dtf * vertex(value[j][il], value[j][i], value[j][ir], 1.0, 1.0);
    if i == 0 && tf_ref < 0.0 {
        tf_ref += period;
    }
    let t_ref = if !grid.fixed && j > 0 && j + 1 < rows.len() {
        let (a, b) = (rows[j] - rows[j - 1], rows[j + 1] - rows[j]);
        let x = vertex(value[j - 1][i], value[j][i], value[j + 1][i], a, b);
        rows[j] + x
    } else {
        rows[j]
    };
    // the refined point and the grid node, on the fine family: the lower one (a parabola
    // through a coarse row can overshoot)
    candidate_at::<G, N, M>(
        sg,
        setup,
        fine,
        &[(tf_ref, t_ref), (tf[i], rows[j])],
        c0,
        ws,
    )
}

/// The lowest of the points `at` re-solved on the family `fine` from the coefficients `c0` as a
/// polishing candidate, with its fine direct value: its shooting unknowns from the covariant
/// initial data of that solution, and the interior states of a multiple shot. `None` when no
/// point solves.
pub(super) fn candidate_at<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    fine: &Basis,
    at: &[(f64, f64)],
    mut c0: Vec<f64>,
    ws: &mut Workspace,
) -> Option<(f64, Candidate)> {
    let period = setup.to.period;
    // the modes are hierarchical: coarser coefficients, padded with zeros, are the same
    // curve on the finer family
    c0.resize(fine.modes * N, 0.0);
    let mut best: Option<(f64, f64, f64, Vec<f64>)> = None;
    for &(tfc, tc) in at {
        if best.as_ref().is_some_and(|b| b.1 == tfc && b.2 == tc) {
            continue;
        }
        let prob = problem(sg, setup, fine, tfc, tc);
        let Some((jf, c)) = solve_node::<G, N, M>(&prob, &[&c0], ws, 1e-12) else {
            continue;
        };
        let v = jf + setup.c * tc;
        if best.as_ref().is_none_or(|b| v < b.0) {
            best = Some((v, tfc, tc, c));
        }
    }
    let (v, tfc, tc, c) = best?;
    let prob = problem(sg, setup, fine, tfc, tc);
    let (acc, jerk) = prob.start_derivatives(&c);
    let (p, q) =
        covariant_data::<_, N, M>(sg, setup.kind, &setup.x0, &setup.v0, &acc, &jerk).ok()?;
    let mut z = vec![tfc, tc];
    z.extend_from_slice(&p);
    z.extend_from_slice(&q);
    // interior states of the direct solution for the multiple shot, on the finest partition
    // the polish may refine to
    let segments = super::polish::finest_segments(super::polish::segments_for(tc, period));
    let mut interior = Vec::with_capacity(4 * N * (segments - 1));
    for s in 1..segments {
        let [x, xd, xdd, xddd] = prob.derivatives_at(&c, s as f64 / segments as f64);
        let Ok((p, q)) = covariant_data::<_, N, M>(sg, setup.kind, &x, &xd, &xdd, &xddd) else {
            break;
        };
        for blk in [x, xd, p, q] {
            interior.extend_from_slice(&blk);
        }
    }
    let complete = interior.len() == 4 * N * (segments - 1);
    Some((
        v,
        Candidate {
            z,
            interior: complete.then_some(interior),
        },
    ))
}

/// The direct landscape over `(t_f, T)` on the (scaled) geometry `sg`, and its refined local
/// minima as polishing candidates (best first). Also returns the geometry evaluations spent.
pub(super) fn spline_ritz<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    ro: &RitzOptions,
) -> Result<(Landscape, Vec<Candidate>, usize), TransitionError> {
    let period = setup.to.period;
    let n = ro.tf_points.max(1);
    let fixed = setup.opts.fixed_duration;
    let t_end = fixed.unwrap_or(ro.t_max * period);
    // with a fixed duration only its own row is needed
    let rows = match fixed {
        Some(t) => vec![t],
        None => rows(
            ro.t_min * period * shortest_scale(sg, setup),
            ro.t_step * period,
            t_end,
            false,
        ),
    };
    let tf: Vec<f64> = (0..n).map(|i| period * i as f64 / n as f64).collect();
    let ends = Ends {
        sg,
        kind: setup.kind,
        x0: setup.x0,
        v0: setup.v0,
        targets: tf
            .iter()
            .map(|&t| (setup.to.eval(t, 0), setup.to.eval(t, 1)))
            .collect(),
        c: setup.c,
        tol: ro.node_tolerance,
        modes: (ro.modes, ro.modes_per_period),
        period,
    };
    let Sweep {
        value,
        cs,
        evals,
        swept,
        max_modes,
    } = sweep::<G, N, M>(&ends, &rows, fixed.is_some(), ro.parallel);
    let mut ws = Workspace::default();
    ws.evals = evals;
    let solved = cs.iter().flatten().filter(|c| c.is_some()).count();
    let failed = swept * n - solved;
    let minima = local_minima(&value);
    // candidates are re-solved on a richer family: the shooting polish starts from the
    // derivatives of the direct solution at t = 0, which converge more slowly than the cost
    let fine_modes = max_modes.max(1) * 2;
    let fine = Basis::new(fine_modes.max(FINE_MODES), (2 * fine_modes).max(FINE_NODES));
    let v_min = minima.first().map_or(f64::NAN, |&(j, i)| value[j][i]);
    // a minimum far above the best one will not polish below it: on the bundled swimmers the
    // direct values exceed the polished optima by about 1 % or less (with `within_limits`
    // every minimum is refined and polished, however many: the best admissible one may be far
    // above, and behind any number of better ones that leave the limits)
    let refine_at_most = if setup.opts.within_limits {
        usize::MAX
    } else {
        ro.polish.max(1) * 2
    };
    let chosen: Vec<(usize, usize)> = minima
        .into_iter()
        .take(refine_at_most)
        .take_while(|&(j, i)| setup.opts.within_limits || value[j][i] <= POLISH_WINDOW * v_min)
        .collect();
    let grid = Grid {
        tf: &tf,
        rows: &rows,
        value: &value,
        cs: &cs,
        fixed: fixed.is_some(),
    };
    // the short rows, whose basins are narrower than the columns (none with a fixed duration:
    // its one row is the grid's)
    let band = match fixed {
        None if ro.short_rows => short_band::<G, N, M>(sg, setup, &ends, &rows[..swept], n, v_min),
        _ => Band::default(),
    };
    ws.evals += band.evals;
    let mut refined = Vec::new();
    let jobs = chosen.len() + band.seeds.len();
    for (got, evals) in super::pair::map_in_order(ro.parallel, jobs, |k| {
        let mut ws = Workspace::default();
        let got = match chosen.get(k) {
            Some(&node) => refine_minimum::<G, N, M>(sg, setup, &grid, &fine, node, &mut ws)
                .map(|(v, c)| (v, c, period / n as f64)),
            None => {
                let s = &band.seeds[k - chosen.len()];
                candidate_at::<G, N, M>(sg, setup, &fine, &[(s.tf, s.t)], s.coeffs.clone(), &mut ws)
                    .map(|(v, c)| (v, c, s.spacing))
            }
        };
        (got, ws.evals)
    }) {
        ws.evals += evals;
        refined.extend(got);
    }
    // best first by the fine values; those far above the best are not polished
    refined.sort_by(|a, b| a.0.total_cmp(&b.0));
    let v_fine = refined.first().map_or(f64::NAN, |r| r.0);
    let resolution = Resolution {
        grid_spacing: period / n as f64,
        short_rows: band.rows,
        basins_seen: refined.len(),
        spacing_at_best: refined.first().map(|r| r.2),
        chosen_spacing: None,
    };
    let candidates: Vec<Candidate> = refined
        .into_iter()
        .filter(|(v, _, _)| setup.opts.within_limits || *v <= FINE_WINDOW * v_fine)
        .map(|(_, c, _)| c)
        .collect();
    Ok((
        Landscape {
            t_f: tf,
            duration: rows,
            value,
            nodes_solved: solved,
            nodes_failed: failed,
            rhs_evals: 0,
            resolution: Some(resolution),
        },
        candidates,
        ws.evals,
    ))
}

#[cfg(test)]
mod tests {
    use super::vertex;

    #[test]
    fn parabola_vertex_on_uneven_spacing() {
        // f(x) = (x − 0.3)², points at −1, 0, 2
        let f = |x: f64| (x - 0.3) * (x - 0.3);
        let v = vertex(f(-1.0), f(0.0), f(2.0), 1.0, 2.0);
        assert!((v - 0.3).abs() < 1e-12, "{v}");
        // a maximum is not refined
        assert_eq!(vertex(-f(-1.0), -f(0.0), -f(2.0), 1.0, 2.0), 0.0);
    }
}
