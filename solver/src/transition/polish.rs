//! The polish: the global phase's best minima solved exactly on the square free-boundary
//! system, through a multiple shot where the candidate carries interior states.

use super::landscape::Candidate;
use super::*;
use crate::shoot::multiple::MultipleShooting;

/// Segments of a candidate's first multiple shot for a duration `t` of a target gait of period
/// `period`: one per [`SEGMENT_PERIODS`] of the duration, at least 2, at most [`MAX_SEGMENTS`].
pub(super) fn segments_for(t: f64, period: f64) -> usize {
    ((t / (SEGMENT_PERIODS * period)).ceil() as usize).clamp(2, MAX_SEGMENTS)
}

/// The finest partition a multiple shot that starts on `first` segments is refined to: `first`
/// doubled at least once and while that stays within [`MAX_REFINED`]. The candidates carry
/// their interior states on this partition, so every coarser one (a divisor) takes a subset of
/// them.
pub(super) fn finest_segments(first: usize) -> usize {
    let mut s = first.max(1);
    while 2 * s <= MAX_REFINED {
        s *= 2;
    }
    s
}

/// Newton iterations at most of a multiple shot. From the direct solutions of the demo's
/// spline cases the converging ones take 2–8 (12 for one five-link candidate); one that has
/// not converged by then stagnates (a five-link candidate spent 36 iterations and 0.7 million
/// right-hand sides failing).
const MULTIPLE_ITERATIONS: usize = 15;

/// Newton iterations at most of a multiple shot on a partition that can still be refined: a
/// start that has not converged by then is refined rather than iterated further.
const COARSE_ITERATIONS: usize = 6;

/// Longest segment of a multiple shot, in target periods.
const SEGMENT_PERIODS: f64 = 0.15;
/// Most segments of a candidate's first multiple shot.
pub(super) const MAX_SEGMENTS: usize = 8;
/// Most segments of a refined multiple shot (a first one on more than half as many is
/// refined once, to twice its segments). At 16, the six-link perfect-fluid torque transitions
/// from t₀ = P/6 and P/4 (durations 0.65–0.67 P) found nothing: the multiple shots from their
/// direct solutions stalled on 5 and 10 segments with residuals of order 1. On 20 segments they
/// converge in 4–9 iterations.
const MAX_REFINED: usize = 32;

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

/// Polish the best `count` landscape minima on the free-boundary system (every one with
/// [`TransitionOptions::within_limits`]: the best admissible optimum may lie behind any number
/// of better ones that leave the limits), two at a time on two threads if `parallel` (and no
/// budget applies yet). Each candidate's polish reads only the set-up and is recorded in `att`
/// in candidate order, so the result is the same either way.
pub(super) fn polish_candidates<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    candidates: &[Candidate],
    count: usize,
    att: &mut Attempts,
    parallel: bool,
) -> Result<(), TransitionError> {
    let count = if setup.opts.within_limits {
        candidates.len()
    } else {
        count.min(candidates.len())
    };
    let todo = &candidates[..count];
    let one = |k: usize| polish_one::<G, N, M>(sg, setup, &todo[k], k);
    // a budget check would read the other thread's count: with a budget, one at a time
    if !(parallel && setup.limit.get().is_none()) {
        for k in 0..todo.len() {
            one(k)?.record(att);
        }
        return Ok(());
    }
    for polished in super::pair::map_in_order(true, todo.len(), one) {
        polished?.record(att);
    }
    Ok(())
}

/// What polishing one candidate found, to be recorded in [`Attempts`].
struct Polished {
    /// Newton iterations of the multiple shots that failed.
    multiple_iterations: usize,
    /// The single shot's report, its objective if it converged, and how it was found; `None`
    /// when the multiple shots failed and no single shot was started.
    shot: Option<(NewtonReport, Option<f64>, SolveMethod)>,
}

impl Polished {
    fn record(self, att: &mut Attempts) {
        att.tried += 1;
        att.iterations += self.multiple_iterations;
        if let Some((rep, obj, method)) = self.shot {
            att.record(rep, obj, method);
        }
    }
}

/// Polish candidate `k`: its multiple shot where it carries interior states, then the single
/// shot at full tolerance.
fn polish_one<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    cand: &Candidate,
    k: usize,
) -> Result<Polished, TransitionError> {
    let mut multiple_iterations = 0;
    let start = match cand.interior.as_deref() {
        Some(interior) if !interior.is_empty() => {
            match refined_multiple_shot::<G, N, M>(
                sg,
                setup,
                cand,
                &decode::<N>(interior),
                &mut multiple_iterations,
            )? {
                Some(z) => z,
                None => {
                    return Ok(Polished {
                        multiple_iterations,
                        shot: None,
                    })
                }
            }
        }
        _ => cand.z.clone(),
    };
    let (rep, method) = setup.run::<_, M>(sg, setup.c, setup.opts.fixed_duration, &start)?;
    let obj = (rep.outcome == Outcome::Converged)
        .then(|| setup.objective(sg, &rep.z))
        .flatten();
    Ok(Polished {
        multiple_iterations,
        shot: Some((
            rep,
            obj,
            SolveMethod {
                strategy: Strategy::Landscape,
                iteration: method,
                start: k,
            },
        )),
    })
}

/// The candidate's multiple shot on [`segments_for`] segments, and where that fails on twice
/// as many, up to the finest partition its interior states are on. The leading `2N + 2`
/// unknowns of the first that converges start the single shot; `None` when every one iterated
/// and failed (their iterations are added to `iterations`).
///
/// A longer segment amplifies the error of the direct solution's costates more: on the
/// six-link perfect-fluid swimmer at a fixed duration of 0.15 P, the two-segment shot from the
/// direct solution stalls with continuity residuals of 10²–10³, the four-segment one converges
/// in 4 iterations; on the five-link one's torque transition at t₀ = P / 6 the five-segment
/// shot stalls at residual 3, the ten-segment one converges in 6. Where none could even be
/// evaluated at its start (a segment left the search box), the single shot from the direct
/// costates is tried instead, as before refinement.
fn refined_multiple_shot<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    cand: &Candidate,
    states: &[[[f64; N]; 4]],
    iterations: &mut usize,
) -> Result<Option<Vec<f64>>, TransitionError> {
    let finest = states.len() + 1;
    let first = segments_for(cand.z[1], setup.to.period).min(finest);
    // the first partition and its doublings; each divides the finest (see `finest_segments`)
    let partitions = core::iter::successors(Some(first), |&s| (2 * s <= finest).then_some(2 * s))
        .take_while(|&s| finest % s == 0);
    let mut evaluated = false;
    for segments in partitions {
        let stride = finest / segments;
        let interior: Vec<[[f64; N]; 4]> = (1..segments).map(|s| states[s * stride - 1]).collect();
        let rep = multiple_shot::<G, N, M>(sg, setup, cand, &interior, 2 * segments > finest)?;
        match rep.outcome {
            Outcome::Converged => return Ok(Some(rep.z[..2 * N + 2].to_vec())),
            Outcome::BudgetExhausted { .. } => return Ok(None),
            Outcome::Eval(_) if rep.iterations == 0 => {}
            _ => evaluated = true,
        }
        *iterations += rep.iterations;
    }
    // one that iterated and failed: the multiple shot is the better conditioned problem, so a
    // single shot from the same data fails too (the three-link demo's one such candidate took
    // 24 more iterations to say so)
    Ok((!evaluated).then(|| cand.z.clone()))
}

/// Interior states stored flat (`4N` per state) back as `[x, v, p, q]` blocks.
fn decode<const N: usize>(flat: &[f64]) -> Vec<[[f64; N]; 4]> {
    flat.chunks_exact(4 * N)
        .map(|c| core::array::from_fn(|b| core::array::from_fn(|k| c[b * N + k])))
        .collect()
}
