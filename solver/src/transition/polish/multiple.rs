//! The multiple shot of a polishing candidate that carries interior states: on
//! [`segments_for`] segments, refined to twice as many where Newton does not solve it, up to the
//! finest partition its states are on (docs/solver.md §2, "Refinement").

use crate::geometry::Geometry;
use crate::shoot::multiple::MultipleShooting;
use crate::shoot::newton::{self, Method, NewtonReport, Outcome};
use crate::shoot::System;
use crate::transition::candidate::{segments_for, Candidate};
use crate::transition::newton_lm::newton_then_lm;
use crate::transition::report::TransitionError;
use crate::transition::setup::spline::SplineSetup;
use crate::transition::tolerances::{Stage, LOOSE_RESIDUAL};

/// Newton iterations at most of a multiple shot. From the direct solutions of the demo's
/// spline cases the converging ones take 2–8 (12 for one five-link candidate); one that has
/// not converged by then stagnates (a five-link candidate spent 36 iterations and 0.7 million
/// right-hand sides failing).
const MULTIPLE_ITERATIONS: usize = 15;

/// Newton iterations at most of a multiple shot on a partition that can still be refined: a
/// start that has not converged by then is refined rather than iterated further.
const COARSE_ITERATIONS: usize = 6;

/// A multiple shot whose residual has not halved over this many Newton iterations stops
/// (`NewtonOptions::stall_window`). A start in the basin of a solution converges faster: on
/// the six-link perfect-fluid torque transition from t₀ = P/4 the converging shot's residual
/// went 6.4, 1.1, 0.35, 0.29, 0.063 …, while the three that failed sat at 1.16, 1.16, 1.16 … and
/// 0.32, 0.32, 0.30 … for their remaining 10 iterations and a Levenberg–Marquardt restart
/// (1.73 M right-hand sides for the transition; 1.17 M with the test). A window of 3 cut one
/// three-link acceleration-optimal candidate that converged slowly to a local optimum 16 %
/// above the best (the atlas case t₀ = 0.8425, c = 1); at 4 the whole atlas lists the same
/// optima as without the test.
const STALL_WINDOW: usize = 4;

/// Solve the candidate's multiple shot at the loose tolerances (its report; the leading
/// `2N + 2` unknowns of a converged `z` are the single shot's).
fn multiple_shot<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    cand: &Candidate,
    interior: &[[[f64; N]; 4]],
    last: bool,
) -> Result<NewtonReport, TransitionError> {
    if let Some(rep) = setup.over_budget(&cand.z) {
        return Ok(rep);
    }
    let mut sys = setup.system(sg, setup.c, setup.opts.fixed_duration);
    sys.tol = Stage::Loose.integration(&setup.opts.ode);
    let w = sys.w_v;
    let ms = MultipleShooting {
        single: &sys,
        segments: interior.len() + 1,
        // x, v, p, q scale like amplitude × ω⁰…³ with ω ~ 1 / w_v
        w_blocks: [sys.w_x, w, w * w, w * w * w],
    };
    let z0 = MultipleShooting::<G, N>::unknowns(&cand.z, interior);
    let mut o = setup.nopts.clone();
    o.tol = setup.nopts.tol.max(LOOSE_RESIDUAL);
    o.stall_window = Some(STALL_WINDOW);
    // Levenberg–Marquardt after a failed Newton only on the finest partition: a coarser one
    // that Newton cannot solve is refined instead
    let rep = if last {
        o.max_iterations = o.max_iterations.min(MULTIPLE_ITERATIONS);
        newton_then_lm::<_, M>(&ms, &z0, &o)?.0
    } else {
        o.max_iterations = o.max_iterations.min(COARSE_ITERATIONS);
        o.method = Method::Newton;
        newton::solve::<_, M>(&ms, &z0, &o)?
    };
    setup.add_evals(sys.rhs_evals());
    Ok(rep)
}

/// What a candidate's multiple shots found: the leading `2N + 2` unknowns of the first that
/// converged, and the duration of one segment of the last partition tried.
pub(crate) struct Ladder {
    /// The single shot's start: the converged multiple shot's leading unknowns, or the
    /// candidate's own where no multiple shot could even be evaluated; `None` when every one
    /// iterated and failed.
    pub(crate) start: Option<Vec<f64>>,
    /// The duration of one segment of the last partition tried (`T / segments`); `None` when
    /// none was evaluated.
    pub(crate) segment: Option<f64>,
}

/// The candidate's multiple shot on [`segments_for`] segments, and where that fails on twice
/// as many, up to the finest partition its interior states are on. With `longest = Some(ℓ)`
/// (segments of duration ℓ were needed by an earlier candidate of the same transition, or failed
/// even there), partitions with longer segments are skipped. The leading `2N + 2` unknowns of
/// the first that converges start the single shot (their iterations are added to `iterations`
/// when they fail).
///
/// A longer segment amplifies the error of the direct solution's costates more: on the
/// six-link perfect-fluid swimmer at a fixed duration of 0.15 P, the two-segment shot from the
/// direct solution stalls with continuity residuals of 10²–10³, the four-segment one converges
/// in 4 iterations; on the five-link one's torque transition at t₀ = P / 6 the five-segment
/// shot stalls at residual 3, the ten-segment one converges in 6. Where none could even be
/// evaluated at its start (a segment left the search box), the single shot from the direct
/// costates is tried instead, as before refinement.
pub(crate) fn refined_multiple_shot<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    cand: &Candidate,
    states: &[[[f64; N]; 4]],
    longest: Option<f64>,
    iterations: &mut usize,
) -> Result<Ladder, TransitionError> {
    let finest = states.len() + 1;
    let t = cand.z[1];
    let mut first = segments_for(t, setup.to.period).min(finest);
    if let Some(l) = longest {
        // the coarsest doubling whose segments are no longer than ℓ (or the finest)
        while 2 * first <= finest
            && finest % (2 * first) == 0
            && t / first as f64 > l * (1.0 + 1e-9)
        {
            first *= 2;
        }
    }
    // the first partition and its doublings; each divides the finest (see `finest_segments`)
    let partitions = core::iter::successors(Some(first), |&s| (2 * s <= finest).then_some(2 * s))
        .take_while(|&s| finest % s == 0);
    let mut evaluated = false;
    let mut segment = None;
    for segments in partitions {
        let stride = finest / segments;
        let interior: Vec<[[f64; N]; 4]> = (1..segments).map(|s| states[s * stride - 1]).collect();
        let rep = multiple_shot::<G, N, M>(sg, setup, cand, &interior, 2 * segments > finest)?;
        match rep.outcome {
            Outcome::Converged => {
                return Ok(Ladder {
                    start: Some(rep.z[..2 * N + 2].to_vec()),
                    segment: Some(t / segments as f64),
                })
            }
            Outcome::BudgetExhausted { .. } => {
                return Ok(Ladder {
                    start: None,
                    segment,
                })
            }
            Outcome::Eval(_) if rep.iterations == 0 => {}
            _ => {
                evaluated = true;
                segment = Some(t / segments as f64);
            }
        }
        *iterations += rep.iterations;
    }
    // one that iterated and failed: the multiple shot is the better conditioned problem, so a
    // single shot from the same data fails too (the three-link demo's one such candidate took
    // 24 more iterations to say so)
    Ok(Ladder {
        start: (!evaluated).then(|| cand.z.clone()),
        segment,
    })
}

/// Interior states stored flat (`4N` per state) back as `[x, v, p, q]` blocks.
pub(crate) fn decode<const N: usize>(flat: &[f64]) -> Vec<[[f64; N]; 4]> {
    flat.chunks_exact(4 * N)
        .map(|c| core::array::from_fn(|b| core::array::from_fn(|k| c[b * N + k])))
        .collect()
}
