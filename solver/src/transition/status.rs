//! The one rule that decides a transition's status, for every cost, formulation and search
//! (docs/solver.md §3), and the failure reasons a solver's report or an evaluation error give.

use crate::shoot::newton::{NewtonReport, Outcome};
use crate::shoot::EvalError;
use crate::transition::report::{FailureReason, Status};

/// The reason a solver report that did not converge gives.
pub(crate) fn failure_of(rep: &NewtonReport, tol: f64) -> FailureReason {
    match &rep.outcome {
        Outcome::Converged => FailureReason::ResidualAboveTolerance {
            norm: rep.norm,
            tol,
        },
        Outcome::IterationLimit => FailureReason::IterationLimit,
        Outcome::SingularJacobian => FailureReason::SingularJacobian,
        Outcome::LineSearchFailed => FailureReason::LineSearchFailed,
        &Outcome::Stalled { window } => FailureReason::Stalled { window },
        Outcome::Eval(e) => failure_of_eval(e),
        &Outcome::BudgetExhausted { budget } => FailureReason::BudgetExhausted { budget },
    }
}

/// The reason an evaluation error gives.
pub(crate) fn failure_of_eval(e: &EvalError) -> FailureReason {
    match e {
        EvalError::Integrator(f) => FailureReason::Integrator(f.clone()),
        EvalError::NonFinite => FailureReason::NonFinite,
        EvalError::NonPositiveDuration { duration } => FailureReason::NonPositiveDuration {
            duration: *duration,
        },
        EvalError::DurationTooLong { duration, limit } => FailureReason::DurationTooLong {
            duration: *duration,
            limit: *limit,
        },
        EvalError::Geometry { message } => FailureReason::Geometry {
            message: message.clone(),
        },
        &EvalError::TouchOrder { index, time } => FailureReason::TouchOrder { index, time },
    }
}

/// What the returned trajectory (or one local optimum) shows, recomputed on it: the max-norm of the weighted residual of
/// the square system at the reported unknowns (or why it could not be evaluated), the duration
/// and the target phase.
#[derive(Clone)]
pub(crate) struct Recomputed {
    /// Max-norm of the weighted residual, or the evaluation's failure.
    pub(crate) residual: Result<f64, FailureReason>,
    /// The tolerance it must be below.
    pub(crate) tol: f64,
    /// The reported duration.
    pub(crate) duration: f64,
    /// Its upper limit.
    pub(crate) duration_limit: f64,
    /// The reported target phase.
    pub(crate) t_f: f64,
    /// The limit the trajectory breaks, when the options enforce limits
    /// ([`enforced_violation`]).
    pub(crate) violated: Option<FailureReason>,
}

/// The one rule deciding a transition's status, for every cost, formulation and search: a
/// solver failure stays a failure; otherwise **converged** only when the recomputed residual is
/// finite and below tolerance, the duration and target phase are finite and in range, and no
/// enforced limit is broken.
pub(crate) fn decide_status(solver_failure: Option<FailureReason>, check: &Recomputed) -> Status {
    let fail = |reason| Status::NotConverged { reason };
    if let Some(reason) = solver_failure {
        return fail(reason);
    }
    if !check.t_f.is_finite() {
        return fail(FailureReason::NonFinite);
    }
    if !(check.duration.is_finite() && check.duration > 0.0) {
        return fail(FailureReason::NonPositiveDuration {
            duration: check.duration,
        });
    }
    if check.duration > check.duration_limit {
        return fail(FailureReason::DurationTooLong {
            duration: check.duration,
            limit: check.duration_limit,
        });
    }
    match &check.residual {
        Err(reason) => fail(reason.clone()),
        Ok(norm) if !norm.is_finite() => fail(FailureReason::NonFinite),
        Ok(norm) if *norm >= check.tol => fail(FailureReason::ResidualAboveTolerance {
            norm: *norm,
            tol: check.tol,
        }),
        Ok(_) => match &check.violated {
            Some(reason) => fail(reason.clone()),
            None => Status::Converged,
        },
    }
}

/// A local optimum checked by the one rule: its solver's failure (if any) and what its own
/// trajectory shows. `converged` of `LocalOptimum` is [`decide_status`] on it.
#[derive(Clone)]
pub(crate) struct Checked {
    /// The failure of the solver that found it (the paper formulation's minimizer stop).
    pub(crate) failure: Option<FailureReason>,
    /// Recomputed on its own trajectory.
    pub(crate) check: Recomputed,
}

impl Checked {
    /// Its status by the one rule.
    pub(crate) fn status(&self) -> Status {
        decide_status(self.failure.clone(), &self.check)
    }

    /// Its status with no limit enforced: whether it is a solution at all.
    pub(crate) fn solved(&self) -> bool {
        let free = Recomputed {
            violated: None,
            ..self.check.clone()
        };
        decide_status(self.failure.clone(), &free) == Status::Converged
    }
}

/// The constraint a solution breaks when limits are enforced (joint limits before torque
/// before acceleration); `None` when they are not, or when it breaks none.
pub(crate) fn enforced_violation(
    enforce: bool,
    joints: bool,
    torque: bool,
    acceleration: bool,
) -> Option<FailureReason> {
    let what = if joints {
        "joint limits"
    } else if torque {
        "torque limit"
    } else if acceleration {
        "acceleration limit"
    } else {
        return None;
    };
    enforce.then(|| FailureReason::ConstraintViolation { what: what.into() })
}
