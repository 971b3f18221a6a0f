//! One node of the direct landscape: the fixed-end spline problem at `(t_f, T)` on a curve
//! family ([`crate::ritz::FixedEnds`]), the data every node of a grid shares, and the
//! minimization of a node from its guesses.

use crate::geometry::Geometry;
use crate::ritz::{Basis, ConstantCometric, FixedEnds, Workspace};
use crate::shoot::systems::SplineKind;
use crate::transition::setup::spline::SplineSetup;

/// The data shared by every direct problem of a grid: the start, each column's target state,
/// the time penalty and the curve families.
pub(crate) struct Ends<'a, G, const N: usize> {
    pub(crate) sg: &'a G,
    pub(crate) kind: SplineKind,
    /// The effort cost's constant cometric, if any ([`SplineSetup::cometric`]).
    pub(crate) cometric: Option<&'a ConstantCometric<N>>,
    pub(crate) x0: [f64; N],
    pub(crate) v0: [f64; N],
    /// `(x₁, v₁)`, the target gait's state at each column's target phase.
    pub(crate) targets: Vec<([f64; N], [f64; N])>,
    /// The time penalty `c`.
    pub(crate) c: f64,
    /// A node's Gauss–Newton tolerance ([`RitzOptions::node_tolerance`](crate::transition::RitzOptions::node_tolerance)).
    pub(crate) tol: f64,
    /// Bubble modes at the shortest durations and per target period of duration.
    pub(crate) modes: (usize, f64),
    /// The target gait's period.
    pub(crate) period: f64,
}

impl<G, const N: usize> Ends<'_, G, N> {
    /// The bubble modes of the family of a row of duration `t`.
    pub(crate) fn modes_at(&self, t: f64) -> usize {
        let (m0, per) = self.modes;
        m0.max(1) + (per.max(0.0) * t / self.period).ceil() as usize
    }
}

/// The direct problem at `(tf, t)`.
pub(crate) fn problem<'a, G: Geometry<N>, const N: usize>(
    sg: &'a G,
    setup: &'a SplineSetup<'_, N>,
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
        cometric: setup.cometric.as_ref(),
    }
}

/// Minimize the direct problem at `(tf, t)` from the guesses (to relative decrease `rel`),
/// keeping the lowest minimum: at long durations the direct problem has several local minima
/// (curves winding differently), and the neighbours' solutions may lie on different ones.
/// With several guesses each is first minimized to [`SCREEN_DECREASE`] only, and the lowest
/// of those continues to `rel`.
pub(crate) fn solve_node<G: Geometry<N>, const N: usize, const M: usize>(
    prob: &FixedEnds<'_, G, N>,
    guesses: &[&[f64]],
    ws: &mut Workspace,
    rel: f64,
) -> Option<(f64, Vec<f64>)> {
    solve_node_from::<G, N, M>(prob, guesses, ws, rel).map(|(j, c, _)| (j, c))
}

/// [`solve_node`], with the index of the guess whose minimum was kept.
pub(crate) fn solve_node_from<G: Geometry<N>, const N: usize, const M: usize>(
    prob: &FixedEnds<'_, G, N>,
    guesses: &[&[f64]],
    ws: &mut Workspace,
    rel: f64,
) -> Option<(f64, Vec<f64>, usize)> {
    let screen = if guesses.len() > 1 {
        SCREEN_DECREASE.max(rel)
    } else {
        rel
    };
    let mut best: Option<(f64, Vec<f64>, usize)> = None;
    for (i, g) in guesses.iter().enumerate() {
        let mut c = g.to_vec();
        if let Ok(j) = prob.minimize_to::<M>(&mut c, ws, screen) {
            if j.is_finite() && best.as_ref().is_none_or(|(b, _, _)| j < *b) {
                best = Some((j, c, i));
            }
        }
    }
    if screen > rel {
        let (_, mut c, i) = best?;
        let j = prob.minimize_to::<M>(&mut c, ws, rel).ok()?;
        return j.is_finite().then_some((j, c, i));
    }
    best
}

/// Minimize the direct problem from `start` only if it leads below a known minimum `own`
/// (the node's own `J`, `NaN` when it has none): screened to [`SCREEN_DECREASE`], the way
/// [`solve_node`] compares its guesses, and then continued to `rel` only while lower than `own`.
/// `None` when the screened or the final minimum is not lower, or the solve fails.
pub(crate) fn solve_if_lower<G: Geometry<N>, const N: usize, const M: usize>(
    prob: &FixedEnds<'_, G, N>,
    start: &[f64],
    own: f64,
    ws: &mut Workspace,
    rel: f64,
) -> Option<(f64, Vec<f64>)> {
    let lower = |j: f64| j.is_finite() && (own.is_nan() || j < own);
    let mut c = start.to_vec();
    let screened = prob
        .minimize_to::<M>(&mut c, ws, SCREEN_DECREASE.max(rel))
        .ok()?;
    if !lower(screened) {
        return None;
    }
    let j = prob.minimize_to::<M>(&mut c, ws, rel).ok()?;
    lower(j).then_some((j, c))
}

/// The relative decrease at which the guesses of a node are compared (see [`solve_node`]):
/// on the 24 demo spline cases, comparing them at their start values instead loses two deep
/// basins, and comparing after one accepted step loses two of the four-link demo's torque
/// optima. At 1e-1 every optimum of the three-, four- and five-link demos (108 transitions)
/// and of 72 other start phases (t₀ = k/24, k odd: three links, four links with the bundled
/// and with the serpenoid gaits) is the one reached at 1e-2, or lower (one four-link case,
/// 1.2 %), for 5 % (three and four links) to 12 % (five links) fewer instructions.
const SCREEN_DECREASE: f64 = 1e-1;

/// The family with `modes` bubble modes on `2 (modes + 1)` nodes, built on first use.
pub(crate) fn family(bases: &mut Vec<Option<Basis>>, modes: usize) -> &Basis {
    if bases.len() <= modes {
        bases.resize_with(modes + 1, || None);
    }
    bases[modes].get_or_insert_with(|| Basis::new(modes, 2 * (modes + 1)))
}

/// The direct problem at column `i` and duration `t` on `basis`.
pub(crate) fn column_problem<'b, G, const N: usize>(
    ends: &'b Ends<'_, G, N>,
    basis: &'b Basis,
    i: usize,
    t: f64,
) -> FixedEnds<'b, G, N> {
    let (x1, v1) = ends.targets[i];
    FixedEnds {
        geom: ends.sg,
        kind: ends.kind,
        basis,
        x0: ends.x0,
        v0: ends.v0,
        x1,
        v1,
        duration: t,
        cometric: ends.cometric,
    }
}
