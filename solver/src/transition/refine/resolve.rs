//! A point of the direct landscape re-solved on a richer curve family and turned into a
//! polishing candidate: its shooting unknowns `(t_f, T, p₀, q₀)` from the covariant initial data
//! of the direct solution, and the interior states of a multiple shot on the finest partition
//! the polish may refine to.

use crate::geometry::Geometry;
use crate::ritz::{Basis, Workspace};
use crate::shoot::guess::covariant_data;
use crate::transition::candidate::{finest_segments, segments_for, Candidate};
use crate::transition::grid::node::{problem, solve_node};
use crate::transition::setup::spline::SplineSetup;

/// Modes and quadrature nodes (at least) of the family the candidates are re-solved on. The
/// polish starts from this solution's third derivatives, so it needs more modes than the cost:
/// with 16 modes the five-link perfect-fluid torque transition at t₀ = P / 12 starts its
/// multiple shots with residuals of order 1 and no partition converges; with 32 the
/// eight-segment shot converges in 3 iterations. On the three-link demo cases 32 modes cost
/// 1–8 % more geometry evaluations and change no optimum.
const FINE_MODES: usize = 32;
const FINE_NODES: usize = 64;

/// The family the candidates are re-solved on: twice the most modes of a row swept, at least
/// [`FINE_MODES`] on [`FINE_NODES`] nodes (the shooting polish starts from the derivatives of
/// the direct solution at t = 0, which converge more slowly than the cost).
pub(crate) fn fine_family(max_modes: usize) -> Basis {
    let fine_modes = max_modes.max(1) * 2;
    Basis::new(fine_modes.max(FINE_MODES), (2 * fine_modes).max(FINE_NODES))
}

/// The lowest of the points `at` re-solved on the family `fine` from the coefficients `c0` as a
/// polishing candidate, with its fine direct value: its shooting unknowns from the covariant
/// initial data of that solution, and the interior states of a multiple shot. `None` when no
/// point solves.
pub(crate) fn candidate_at<G: Geometry<N>, const N: usize, const M: usize>(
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
    let segments = finest_segments(segments_for(tc, period));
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
