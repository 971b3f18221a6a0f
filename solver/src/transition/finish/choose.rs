//! Which optimum a transition reports, by one entry for splines and geodesics alike: every
//! distinct optimum found, described and checked by the one status rule on its own trajectory
//! ([`choose`]); the best converged one picked; and the reported one's flag decided again on
//! the reported trajectory ([`Choice::confirm`]).

use crate::shoot::newton::NewtonReport;
use crate::transition::attempts::{Attempts, Found};
use crate::transition::options::TransitionOptions;
use crate::transition::report::{FailureReason, LocalOptimum, SolveMethod, Status};
use crate::transition::status::{failure_of, Checked, Recomputed};

/// What [`choose`] decided.
pub(crate) struct Choice {
    /// The attempts' distinct optima (best first), each as the result reports it (the chosen
    /// one has `chosen` set).
    pub(crate) optima: Vec<LocalOptimum>,
    /// Each of them checked by the one rule on its own trajectory.
    pub(crate) checked: Vec<Checked>,
    /// The report of the solution to return (an optimum's, or the best failure's).
    pub(crate) rep: NewtonReport,
    /// How it was found.
    pub(crate) method: Option<SolveMethod>,
    /// Why it is not converged, as far as the choice already knows.
    pub(crate) failure: Option<FailureReason>,
    /// Its index in `optima`, when it is one of them.
    pub(crate) chosen: Option<usize>,
}

impl Choice {
    /// Decide the chosen optimum's `converged` again by the same rule, on the reported
    /// trajectory's `check` (its own check sampled it more coarsely).
    pub(crate) fn confirm(&mut self, check: &Recomputed) {
        if let Some(i) = self.chosen {
            self.optima[i].converged = (Checked {
                failure: self.checked[i].failure.clone(),
                check: check.clone(),
            })
            .status()
                == Status::Converged;
        }
    }
}

/// The optimum to report among the attempts' distinct optima (best first), each described by
/// `describe(optimum)` as a [`LocalOptimum`] and checked by the one rule; `n` is the number
/// of unknowns (of the placeholder report when nothing was found).
pub(crate) fn choose(
    att: &mut Attempts,
    n: usize,
    opts: &TransitionOptions,
    describe: impl FnMut(&Found) -> (LocalOptimum, Checked),
) -> Choice {
    let found = att.sorted();
    let (mut optima, checked): (Vec<LocalOptimum>, Vec<Checked>) =
        found.iter().map(describe).unzip();
    let (rep, method, failure, chosen) = pick(&found, &mut optima, &checked, att, n, opts);
    Choice {
        optima,
        checked,
        rep,
        method,
        failure,
        chosen,
    }
}

/// The solution to report, how it was found, why it is not converged, and its index.
type Picked = (
    NewtonReport,
    Option<SolveMethod>,
    Option<FailureReason>,
    Option<usize>,
);

/// The optimum to report, marked `chosen` in `optima` (sorted like `found`, `checked` its
/// checks): the best converged one by the one status rule, or with `within_limits` the best
/// converged one inside the joint limits. When there is none, the best that is a solution but
/// breaks a limit, with [`FailureReason::NoOptimumWithinLimits`] (with `within_limits`, when it
/// leaves the joint limits) or the limit it breaks; when nothing is a solution, the best
/// failure (`n` unknowns) with its reason, or [`FailureReason::BudgetExhausted`] when the
/// search stopped on its budget. Also returns the index of the chosen optimum.
fn pick(
    found: &[Found],
    optima: &mut [LocalOptimum],
    checked: &[Checked],
    att: &mut Attempts,
    n: usize,
    opts: &TransitionOptions,
) -> Picked {
    let inside = |k: usize| !(opts.within_limits && optima[k].leaves_joint_limits);
    let best = (0..optima.len()).find(|&k| optima[k].converged && inside(k));
    let fallback = (0..optima.len()).find(|&k| checked[k].solved());
    match (best, fallback) {
        (Some(k), _) | (None, Some(k)) => {
            let failure = match (best, checked[k].status()) {
                (Some(_), _) => None,
                (None, _) if !inside(k) => Some(FailureReason::NoOptimumWithinLimits),
                (None, Status::NotConverged { reason }) => Some(reason),
                (None, Status::Converged) => Some(FailureReason::NoOptimumWithinLimits),
            };
            optima[k].chosen = true;
            (
                found[k].rep.clone(),
                Some(found[k].method),
                failure,
                Some(k),
            )
        }
        // nothing is a solution, and no attempt failed outright: the best found (the paper
        // formulation's one minimizer result) with the reason its own check gives
        (None, None) if att.failed.is_none() && !found.is_empty() => {
            optima[0].chosen = true;
            let reason = match checked[0].status() {
                Status::NotConverged { reason } => reason,
                Status::Converged => FailureReason::NonFinite,
            };
            (
                found[0].rep.clone(),
                Some(found[0].method),
                Some(reason),
                Some(0),
            )
        }
        (None, None) => {
            let spent = att.budget_spent;
            let rep = att.failure_report(n);
            let reason = spent.map_or_else(
                || failure_of(&rep, opts.residual_tol),
                |budget| FailureReason::BudgetExhausted { budget },
            );
            (rep, None, Some(reason), None)
        }
    }
}
