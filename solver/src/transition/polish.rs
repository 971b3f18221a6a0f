//! The polish: the global phase's best minima solved exactly on the square free-boundary
//! system, through a multiple shot where the candidate carries interior states.

use super::landscape::Candidate;
use super::*;
use crate::shoot::multiple::MultipleShooting;

/// Segments of the multiple shot for a duration `t` of a target gait of period `period`:
/// one per [`SEGMENT_PERIODS`] of the duration, at least 2, at most [`MAX_SEGMENTS`].
pub(super) fn segments_for(t: f64, period: f64) -> usize {
    ((t / (SEGMENT_PERIODS * period)).ceil() as usize).clamp(2, MAX_SEGMENTS)
}

/// Newton iterations at most of a multiple shot. From the direct solutions of the demo's
/// spline cases the converging ones take 2–8 (12 for one five-link candidate); one that has
/// not converged by then stagnates (a five-link candidate spent 36 iterations and 0.7 million
/// right-hand sides failing).
const MULTIPLE_ITERATIONS: usize = 15;

/// Longest segment of a multiple shot, in target periods.
const SEGMENT_PERIODS: f64 = 0.15;
/// Most segments of a multiple shot.
pub(super) const MAX_SEGMENTS: usize = 8;

/// Solve the candidate's multiple shot at the loose tolerances (its report; the leading
/// `2N + 2` unknowns of a converged `z` are the single shot's).
fn multiple_shot<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    cand: &Candidate,
    interior: &[[[f64; N]; 4]],
) -> Result<NewtonReport, TransitionError> {
    let mut sys = setup.system(sg, setup.c, setup.opts.fixed_duration);
    sys.tol = loose_tolerances(&setup.opts.ode);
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
    o.max_iterations = o.max_iterations.min(MULTIPLE_ITERATIONS);
    let (rep, _) = newton_then_lm::<_, M>(&ms, &z0, &o)?;
    setup.evals.set(setup.evals.get() + sys.rhs_evals());
    Ok(rep)
}

/// Polish the best `count` landscape minima on the free-boundary system.
pub(super) fn polish_candidates<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    candidates: &[Candidate],
    count: usize,
    att: &mut Attempts,
) -> Result<(), TransitionError> {
    for (k, cand) in candidates.iter().take(count).enumerate() {
        att.tried += 1;
        let start = match cand.interior.as_deref() {
            Some(interior) if !interior.is_empty() => {
                let rep = multiple_shot::<G, N, M>(sg, setup, cand, &decode::<N>(interior))?;
                match rep.outcome {
                    Outcome::Converged => rep.z[..2 * N + 2].to_vec(),
                    // a multiple shot that could not even be evaluated at its start (a segment
                    // left the search box): the single shot from the direct costates
                    Outcome::Eval(_) if rep.iterations == 0 => cand.z.clone(),
                    // one that iterated and failed: the multiple shot is the better conditioned
                    // problem, so a single shot from the same data fails too (the demo's one
                    // such candidate took 24 more iterations to say so)
                    _ => {
                        att.iterations += rep.iterations;
                        continue;
                    }
                }
            }
            _ => cand.z.clone(),
        };
        let (rep, method) = setup.run::<_, M>(sg, setup.c, setup.opts.fixed_duration, &start)?;
        let obj = (rep.outcome == Outcome::Converged)
            .then(|| setup.objective(sg, &rep.z))
            .flatten();
        att.record(
            rep,
            obj,
            SolveMethod {
                strategy: Strategy::Landscape,
                iteration: method,
                start: k,
            },
        );
    }
    Ok(())
}

/// Interior states stored flat (`4N` per state) back as `[x, v, p, q]` blocks.
fn decode<const N: usize>(flat: &[f64]) -> Vec<[[f64; N]; 4]> {
    flat.chunks_exact(4 * N)
        .map(|c| core::array::from_fn(|b| core::array::from_fn(|k| c[b * N + k])))
        .collect()
}
