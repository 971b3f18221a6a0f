//! Phase 3 of the search for the splines, **polish**: the candidates solved exactly on the
//! square free-boundary system — a multiple shot from the direct solution's interior states
//! where the candidate carries them (`polish/multiple.rs`), then the single
//! shot at full tolerance ([`SplineSetup::run`]) — and recorded in [`Attempts`].

use crate::geometry::Geometry;
use crate::shoot::newton::{NewtonReport, Outcome};
use crate::transition::attempts::Attempts;
use crate::transition::candidate::Candidate;
use crate::transition::pair::map_in_order;
use crate::transition::polish::multiple::{decode, refined_multiple_shot};
use crate::transition::report::{SolveMethod, Strategy, TransitionError};
use crate::transition::setup::spline::SplineSetup;

/// Polish the best `count` landscape minima on the free-boundary system (every one with
/// `TransitionOptions::within_limits`: the best admissible optimum may lie behind any number
/// of better ones that leave the limits), two at a time on two threads if `parallel` (and no
/// budget applies yet). Each candidate's polish reads only the set-up and what the candidates
/// of earlier pairs (0–1, 2–3, …, on one thread or two) found, and is recorded in `att` in
/// candidate order, so the result is the same either way.
///
/// What the earlier pairs found is the segment length their multiple shots needed: a later
/// candidate skips the partitions with longer segments ([`refined_multiple_shot`]). The costates'
/// instability that makes a long segment fail is the system's and the duration's, not the
/// candidate's: on the six-link perfect-fluid torque transition from t₀ = P/4 every candidate's
/// shots on 5 and 10 segments failed (6 Newton iterations each) before its shot on 20 either
/// converged or stalled.
pub(crate) fn polish_candidates<G: Geometry<N>, const N: usize, const M: usize>(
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
    // a budget check would read the other thread's count: with a budget, one at a time. The
    // pairs are the same either way, so is what each candidate learns from earlier pairs.
    let two = parallel && setup.limit.get().is_none();
    let mut longest: Option<f64> = None;
    for (b, batch) in todo.chunks(2).enumerate() {
        let one = |k: usize| polish_one::<G, N, M>(sg, setup, &batch[k], 2 * b + k, longest);
        for polished in map_in_order(two, N, batch.len(), one) {
            let polished = polished?;
            if let Some(l) = polished.segment {
                longest = Some(longest.map_or(l, |m: f64| m.min(l)));
            }
            polished.record(att);
        }
    }
    Ok(())
}

/// What polishing one candidate found, to be recorded in [`Attempts`].
struct Polished {
    /// Newton iterations of the multiple shots that failed.
    multiple_iterations: usize,
    /// The segment duration of the last multiple shot tried (`polish::multiple::Ladder::segment`).
    segment: Option<f64>,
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

/// Polish candidate `k`: its multiple shot where it carries interior states (skipping the
/// partitions with segments longer than `longest`), then the single shot at full tolerance.
fn polish_one<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    cand: &Candidate,
    k: usize,
    longest: Option<f64>,
) -> Result<Polished, TransitionError> {
    let mut multiple_iterations = 0;
    let mut segment = None;
    let start = match cand.interior.as_deref() {
        Some(interior) if !interior.is_empty() => {
            let ladder = refined_multiple_shot::<G, N, M>(
                sg,
                setup,
                cand,
                &decode::<N>(interior),
                longest,
                &mut multiple_iterations,
            )?;
            segment = ladder.segment;
            match ladder.start {
                Some(z) => z,
                None => {
                    return Ok(Polished {
                        multiple_iterations,
                        segment,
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
        segment,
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
