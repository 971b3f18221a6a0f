//! How a solution's residual is judged by the one status rule
//! ([`decide_status`](crate::transition::status::decide_status)): the square
//! system's recomputed residual, or the paper formulation's minimizer stop and boundary error.

use crate::transition::options::TransitionOptions;
use crate::transition::report::FailureReason;

/// The paper formulation counts as converged only below this boundary error.
pub(crate) const PAPER_BOUNDARY_TOL: f64 = 1e-6;

/// How a spline solution's residual is judged by the one status rule.
pub(crate) enum Rule {
    /// The square free-boundary system's weighted residual, below the options' tolerance.
    Square,
    /// The paper formulation (`paper.rs`): its minimizer's stop test (`stop` is its failure),
    /// then the boundary error below [`PAPER_BOUNDARY_TOL`] (the paper has no transversality
    /// rows).
    Paper {
        /// Why the minimizer stopped short of its test, if it did.
        stop: Option<FailureReason>,
    },
}

/// The solver failure, the residual and its tolerance of a solution under `rule`: the square
/// system's recomputed `residual`, or the paper's stop and boundary error.
pub(crate) fn judged(
    rule: &Rule,
    residual: Result<f64, FailureReason>,
    boundary_error: f64,
    opts: &TransitionOptions,
) -> (Option<FailureReason>, Result<f64, FailureReason>, f64) {
    match rule {
        Rule::Square => (None, residual, opts.residual_tol),
        Rule::Paper { stop } => {
            let tol = PAPER_BOUNDARY_TOL;
            let failure = stop.clone().or_else(|| {
                (boundary_error.is_finite() && boundary_error >= tol).then_some(
                    FailureReason::BoundaryError {
                        error: boundary_error,
                        tol,
                    },
                )
            });
            (failure, Ok(boundary_error), tol)
        }
    }
}
