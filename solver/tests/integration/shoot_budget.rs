//! The fallback searches stop on their budget of right-hand-side evaluations, and say so.
//!
//! With no direct candidate polished (`polish: 0`), the default search falls back to the shot
//! landscape and the multistart: with the default budget they find the transition, with a
//! zero budget they start no shot and the status names the budget. Both runs share everything
//! else, so the second can only fail for the budget.

use crate::reference_gaits;

use gaitspline_solver::testgeom::ClosedForm;
use gaitspline_solver::transition::{
    solve_transition, CostKind, FailureReason, RitzOptions, Search, Status, Transition,
    TransitionOptions, FALLBACK_RHS_BUDGET,
};
use gaitspline_solver::Erased;

fn solve(cost: CostKind, budget: usize) -> Transition {
    let (from, to) = reference_gaits::reference_gaits();
    let opts = TransitionOptions::new(cost)
        .with_samples(21)
        .with_time_penalty(0.05)
        .with_search(Search::Ritz(RitzOptions {
            polish: 0,
            fallback_rhs_budget: budget,
            ..RitzOptions::default()
        }));
    solve_transition(&Erased::<2, 2>(&ClosedForm), &from, 0.3, &to, &opts).expect("valid")
}

#[test]
fn the_fallbacks_stop_on_their_budget_and_say_so() {
    // (the torque transition of this problem is not found by the fallbacks within the default
    // budget, so it cannot show the contrast)
    let cost = CostKind::Acceleration;
    let funded = solve(cost, FALLBACK_RHS_BUDGET);
    assert_eq!(funded.status, Status::Converged, "with the default budget");
    let starved = solve(cost, 0);
    assert_eq!(
        starved.status,
        Status::NotConverged {
            reason: FailureReason::BudgetExhausted { budget: 0 }
        },
        "with no budget"
    );
    assert!(starved.local_optima.iter().all(|o| !o.converged));
    assert!(
        starved.rhs_evals < funded.rhs_evals,
        "{} right-hand sides without a budget, {} with",
        starved.rhs_evals,
        funded.rhs_evals
    );
}
