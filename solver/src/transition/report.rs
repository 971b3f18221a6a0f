//! The result of a transition solve as data: status, failure reasons, trajectory, method, and
//! the book-keeping over attempts.

use super::*;

/// Which globalization produced a solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, serde::Deserialize)]
pub enum Strategy {
    /// A local minimum of the value landscape, polished on the free-boundary system.
    Landscape,
    /// Multistart with the Hermite guess.
    Direct,
    /// Fixed-T solve, then T released.
    FixedDuration,
    /// Continuation in the time penalty.
    PenaltyContinuation,
    /// Continuation from the frozen metric to the true one.
    MetricHomotopy,
    /// Effort spline only: continuation from h = g (the cubic) to the true induced metric.
    CostHomotopy,
    /// The paper's penalty formulation.
    PaperPenalty,
}

/// The method that carried a solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, serde::Deserialize)]
pub struct SolveMethod {
    /// The globalization.
    pub strategy: Strategy,
    /// The final iteration.
    pub iteration: Method,
    /// Index of the start (in ranked order) it came from.
    pub start: usize,
}

/// Why a transition did not converge.
#[derive(Clone, Debug, PartialEq, Serialize, thiserror::Error)]
pub enum FailureReason {
    /// Iteration limits were hit on every start.
    #[error("the iteration limit was reached")]
    IterationLimit,
    /// The residual recomputed on the returned trajectory is not below the tolerance.
    #[error("the recomputed residual {norm:e} is not below the tolerance {tol:e}")]
    ResidualAboveTolerance {
        /// Its max-norm.
        norm: f64,
        /// The tolerance.
        tol: f64,
    },
    /// The duration is not positive and finite.
    #[error("the duration T = {duration} is not positive and finite")]
    NonPositiveDuration {
        /// The offending value.
        duration: f64,
    },
    /// The duration exceeds its limit.
    #[error("the duration T = {duration} exceeds its limit {limit}")]
    DurationTooLong {
        /// The offending value.
        duration: f64,
        /// The limit.
        limit: f64,
    },
    /// `within_limits` was asked for, but every optimum found leaves the joint limits (the best
    /// of them is reported).
    #[error("no local optimum found stays inside the joint limits")]
    NoOptimumWithinLimits,
    /// The paper formulation's minimizer leaves a boundary error above the tolerance.
    #[error("the boundary error {error:e} is not below {tol:e}")]
    BoundaryError {
        /// Max-norm of the boundary residual.
        error: f64,
        /// The tolerance.
        tol: f64,
    },
    /// The paper formulation's BFGS stopped without meeting its convergence test.
    #[error("the minimizer stopped: {why}")]
    MinimizerStopped {
        /// Why, in words.
        why: String,
    },
    /// The Jacobian was singular.
    #[error("the Jacobian was singular")]
    SingularJacobian,
    /// No descent step could be found.
    #[error("no descent step could be found")]
    LineSearchFailed,
    /// No direct candidate polished, and the fallback searches spent their budget of
    /// right-hand-side evaluations ([`crate::transition::RitzOptions::fallback_rhs_budget`])
    /// without converging.
    #[error("no candidate converged, and the fallback searches spent their budget of {budget} right-hand-side evaluations")]
    BudgetExhausted {
        /// The budget.
        budget: usize,
    },
    /// The integrator failed.
    #[error("the integration failed: {0}")]
    Integrator(IntegratorFailure),
    /// A converged solution violates a limit (with [`TransitionOptions::enforce_limits`]).
    #[error("the solution violates the {what}")]
    ConstraintViolation {
        /// Which limit.
        what: String,
    },
    /// A residual or the Jacobian was not finite.
    #[error("a residual or the Jacobian was not finite")]
    NonFinite,
    /// The geometry failed outside an integration.
    #[error("the geometry failed: {message}")]
    Geometry {
        /// Its message.
        message: String,
    },
}

/// Converged or not.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Status {
    /// Boundary and transversality residuals are below the tolerance.
    Converged,
    /// No start converged; the best attempt is reported.
    NotConverged {
        /// Why (of the best attempt).
        reason: FailureReason,
    },
}

/// A sampled trajectory (physical time).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Trajectory {
    /// Time since the transition's start.
    pub t: Vec<f64>,
    /// Shape r(t), one row per sample.
    pub r: Vec<Vec<f64>>,
    /// Shape velocity ṙ(t).
    pub rdot: Vec<Vec<f64>>,
    /// Covariant acceleration a = ∇_ṙ ṙ.
    pub acceleration: Vec<Vec<f64>>,
    /// Joint torque F = M a (M the metric).
    pub torque: Vec<Vec<f64>>,
    /// The cost rate (|ṙ|_g, g(a,a) or |F|²_g̃).
    pub cost_rate: Vec<f64>,
}

/// The result of [`solve_transition`], as data.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Transition {
    /// Converged or not (and why).
    pub status: Status,
    /// The cost.
    pub cost_kind: CostKind,
    /// The formulation.
    pub formulation: Formulation,
    /// Start phase on the current gait.
    pub t0: f64,
    /// Target phase, wrapped into `[0, period)`.
    pub t_f: f64,
    /// Target phase as the iteration ended (not wrapped).
    pub t_f_unwrapped: f64,
    /// Duration T (for geodesics: L / |φ̇₀(t₀)|_g, see the module docs).
    pub duration: f64,
    /// The cost J (pathlength for geodesics).
    pub cost: f64,
    /// The time penalty c used (physical units; 0 for geodesics).
    pub time_penalty: f64,
    /// The minimized objective: `J + c T` (well-posed) or `‖Δx‖ + ‖Δv‖ + J` (paper).
    pub objective: f64,
    /// `x(T) − φ_d(t_f)` then `v(T) − φ̇_d(t_f)` (geodesic: position only, then g(v̂, φ̇_d)).
    pub boundary_residual: Vec<f64>,
    /// Max-norm of the boundary residual.
    pub boundary_error: f64,
    /// `[2H + c, 2(⟨E,a_d⟩ − ⟨P,v⟩)]` in physical units (= ∂(J + cT)/∂T, ∂J/∂t_f);
    /// geodesic: `[0, g(v̂, φ̇_d)]`.
    pub transversality: [f64; 2],
    /// H at t = 0 (physical units; geodesic: |v|²_g in the T = 1 gauge).
    pub hamiltonian: f64,
    /// max |H(t) − H(0)| / max(1, |H(0)|) over the samples.
    pub h_drift: f64,
    /// Newton / LM iterations (all starts).
    pub iterations: usize,
    /// Right-hand-side evaluations (all starts, f64 and dual).
    pub rhs_evals: usize,
    /// Geometry evaluations outside the integrator: the direct (Ritz) global phase's
    /// quadrature nodes, f64 and dual (0 for the other searches).
    pub geometry_evals: usize,
    /// Starts tried (including continuation stages).
    pub starts_tried: usize,
    /// Converged solutions found (before keeping the best).
    pub solutions_found: usize,
    /// The method that produced the reported solution.
    pub method: Option<SolveMethod>,
    /// The metric scale λ used internally.
    pub metric_scale: f64,
    /// Relative tolerance of the integration the trajectory, its residuals and its status were
    /// computed with: the options' own, or 100× tighter for a spline solution that only meets
    /// the residual tolerance there (a long costate arc amplifies the integration error).
    pub integration_rtol: f64,
    /// The trajectory leaves the system's joint limits.
    pub leaves_joint_limits: bool,
    /// The torque limit is exceeded.
    pub exceeds_torque_limit: bool,
    /// The acceleration limit is exceeded.
    pub exceeds_acceleration_limit: bool,
    /// Max |Fᵢ| along the trajectory.
    pub max_torque: f64,
    /// Max |aⁱ| along the trajectory.
    pub max_acceleration: f64,
    /// Every distinct local optimum found (best first); the reported one has `chosen` set.
    pub local_optima: Vec<LocalOptimum>,
    /// The value landscape of the global phase (absent for the legacy multistart search).
    pub landscape: Option<Landscape>,
    /// The unknowns in internal (scaled) units: `(t_f, v₀)` or `(t_f, T, p₀, q₀)`.
    pub unknowns: Vec<f64>,
    /// The sampled trajectory.
    pub trajectory: Trajectory,
}

/// One distinct local optimum of a transition problem, as data.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LocalOptimum {
    /// The objective: `J + c T` (splines) or the length (geodesics), physical units.
    pub value: f64,
    /// The cost J (the length for geodesics).
    pub cost: f64,
    /// Target phase, wrapped into `[0, period)`.
    pub t_f: f64,
    /// Duration.
    pub duration: f64,
    /// The sampled trajectory leaves the system's joint limits.
    pub leaves_joint_limits: bool,
    /// Its status by the same rule as the transition's ([`Transition::status`]): the solver
    /// that found it met its own test, its residual recomputed at the full tolerances is finite
    /// and below tolerance, its duration and target phase are finite and in range, and it
    /// breaks no enforced limit. (Whether it is inside the joint limits is
    /// `leaves_joint_limits`; `within_limits` only chooses among the converged ones.)
    pub converged: bool,
    /// That residual's max-norm.
    pub residual_norm: f64,
    /// This is the optimum the transition reports.
    pub chosen: bool,
}

/// Invalid input to [`solve_transition`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TransitionError {
    /// An option is out of range.
    #[error("invalid option {name} = {value}: {requirement}")]
    InvalidOption {
        /// Its name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must be, in words (e.g. `must be finite and > 0`).
        requirement: &'static str,
    },
    /// The formulation has no problem for this cost: [`Formulation::Paper`] is defined for
    /// the spline costs only, the path cost's geodesic has no penalty formulation.
    #[error("the {formulation:?} formulation is not defined for the {cost:?} cost (only for Acceleration and Torque)")]
    FormulationUnsupported {
        /// The cost asked for.
        cost: CostKind,
        /// The formulation asked for.
        formulation: Formulation,
    },
    /// The shape dimension is not supported by the dispatcher.
    #[error("shape dimension {0} is not supported (1..=6)")]
    UnsupportedDimension(usize),
    /// Internal dual dimension mismatch.
    #[error(transparent)]
    Dimension(#[from] DimensionMismatch),
    /// The geometry cannot be evaluated at the start.
    #[error("geometry failed at the start shape: {0}")]
    Geometry(String),
    /// The default time penalty could not be computed.
    #[error("mean cost rate of the target gait is not positive and finite: {0}")]
    TimePenalty(f64),
}

/// The reason a solver report that did not converge gives.
pub(super) fn failure_of(rep: &NewtonReport, tol: f64) -> FailureReason {
    match &rep.outcome {
        Outcome::Converged => FailureReason::ResidualAboveTolerance {
            norm: rep.norm,
            tol,
        },
        Outcome::IterationLimit => FailureReason::IterationLimit,
        Outcome::SingularJacobian => FailureReason::SingularJacobian,
        Outcome::LineSearchFailed => FailureReason::LineSearchFailed,
        Outcome::Eval(e) => failure_of_eval(e),
        &Outcome::BudgetExhausted { budget } => FailureReason::BudgetExhausted { budget },
    }
}

/// The reason an evaluation error gives.
pub(super) fn failure_of_eval(e: &EvalError) -> FailureReason {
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
    }
}

/// What the returned trajectory (or one local optimum) shows, recomputed on it: the max-norm of the weighted residual of
/// the square system at the reported unknowns (or why it could not be evaluated), the duration
/// and the target phase.
#[derive(Clone)]
pub(super) struct Recomputed {
    /// Max-norm of the weighted residual, or the evaluation's failure.
    pub(super) residual: Result<f64, FailureReason>,
    /// The tolerance it must be below.
    pub(super) tol: f64,
    /// The reported duration.
    pub(super) duration: f64,
    /// Its upper limit.
    pub(super) duration_limit: f64,
    /// The reported target phase.
    pub(super) t_f: f64,
    /// The limit the trajectory breaks, when the options enforce limits
    /// ([`enforced_violation`]).
    pub(super) violated: Option<FailureReason>,
}

/// The one rule deciding a transition's status, for every cost, formulation and search: a
/// solver failure stays a failure; otherwise **converged** only when the recomputed residual is
/// finite and below tolerance, the duration and target phase are finite and in range, and no
/// enforced limit is broken.
pub(super) fn decide_status(solver_failure: Option<FailureReason>, check: &Recomputed) -> Status {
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
/// trajectory shows. `converged` of [`LocalOptimum`] is [`decide_status`] on it.
#[derive(Clone)]
pub(super) struct Checked {
    /// The failure of the solver that found it (the paper formulation's minimizer stop).
    pub(super) failure: Option<FailureReason>,
    /// Recomputed on its own trajectory.
    pub(super) check: Recomputed,
}

impl Checked {
    /// Its status by the one rule.
    pub(super) fn status(&self) -> Status {
        decide_status(self.failure.clone(), &self.check)
    }

    /// Its status with no limit enforced: whether it is a solution at all.
    pub(super) fn solved(&self) -> bool {
        let free = Recomputed {
            violated: None,
            ..self.check.clone()
        };
        decide_status(self.failure.clone(), &free) == Status::Converged
    }
}

/// The constraint a solution breaks when limits are enforced (joint limits before torque
/// before acceleration); `None` when they are not, or when it breaks none.
pub(super) fn enforced_violation(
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

/// One converged solution of the square system.
#[derive(Clone, Debug)]
pub(super) struct Found {
    /// Its objective (internal units).
    pub(super) objective: f64,
    /// The solver's report.
    pub(super) rep: NewtonReport,
    /// How it was found.
    pub(super) method: SolveMethod,
}

/// Book-keeping over all attempts: every distinct converged solution, and the best failure.
pub(super) struct Attempts {
    pub(super) optima: Vec<Found>,
    pub(super) failed: Option<NewtonReport>,
    pub(super) iterations: usize,
    pub(super) tried: usize,
    pub(super) found: usize,
    /// Geometry evaluations of the direct global phase.
    pub(super) geometry_evals: usize,
    /// The fallbacks' budget, when they stopped on it (set where they end).
    pub(super) budget_spent: Option<usize>,
    period: f64,
}

impl Attempts {
    /// Book-keeping for a target gait of period `period` (phases are compared modulo it).
    pub(super) fn new(period: f64) -> Self {
        Self {
            optima: Vec::new(),
            failed: None,
            iterations: 0,
            tried: 0,
            found: 0,
            geometry_evals: 0,
            budget_spent: None,
            period,
        }
    }

    /// Whether two converged unknown vectors are the same solution: target phases equal modulo
    /// the period, the other unknowns equal to 1e-5 relative.
    fn same(&self, a: &[f64], b: &[f64]) -> bool {
        let d = (a[0] - b[0]).rem_euclid(self.period);
        if d.min(self.period - d) > 1e-6 * self.period {
            return false;
        }
        let size = a[1..].iter().fold(1.0_f64, |m, x| m.max(x.abs()));
        a[1..]
            .iter()
            .zip(&b[1..])
            .all(|(x, y)| (x - y).abs() <= 1e-5 * size)
    }

    /// Record a report; `objective` ranks converged ones.
    pub(super) fn record(
        &mut self,
        rep: NewtonReport,
        objective: Option<f64>,
        method: SolveMethod,
    ) {
        self.iterations += rep.iterations;
        if rep.outcome == Outcome::Converged {
            if let Some(obj) = objective.filter(|o| o.is_finite()) {
                self.found += 1;
                let dup = self.optima.iter().position(|f| self.same(&f.rep.z, &rep.z));
                match dup {
                    Some(k) if obj < self.optima[k].objective => {
                        self.optima[k] = Found {
                            objective: obj,
                            rep,
                            method,
                        }
                    }
                    Some(_) => {}
                    None => self.optima.push(Found {
                        objective: obj,
                        rep,
                        method,
                    }),
                }
                return;
            }
        }
        if self.failed.as_ref().is_none_or(|f| rep.norm < f.norm) {
            self.failed = Some(rep);
        }
    }

    /// The distinct optima, best first.
    pub(super) fn sorted(&self) -> Vec<Found> {
        let mut v = self.optima.clone();
        v.sort_by(|a, b| a.objective.total_cmp(&b.objective));
        v
    }

    /// The report to show when nothing converged: the best failure, or a placeholder of `n`
    /// NaN unknowns when not even a start could be set up.
    pub(super) fn failure_report(&mut self, n: usize) -> NewtonReport {
        self.failed.take().unwrap_or(NewtonReport {
            z: vec![f64::NAN; n],
            residual: Vec::new(),
            norm: f64::INFINITY,
            iterations: 0,
            outcome: Outcome::IterationLimit,
        })
    }
}

/// Solve one system from `z0` with Newton then (if needed) LM.
pub(super) fn newton_then_lm<Sys: System, const M: usize>(
    sys: &Sys,
    z0: &[f64],
    base: &NewtonOptions,
) -> Result<(NewtonReport, Method), DimensionMismatch> {
    let mut o = base.clone();
    o.method = Method::Newton;
    let first = newton::solve::<Sys, M>(sys, z0, &o)?;
    if first.outcome == Outcome::Converged {
        return Ok((first, Method::Newton));
    }
    o.method = Method::LevenbergMarquardt;
    let mut second = newton::solve::<Sys, M>(sys, z0, &o)?;
    second.iterations += first.iterations;
    Ok((second, Method::LevenbergMarquardt))
}
