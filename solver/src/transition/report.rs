//! The result of a transition solve as data: status, failure reasons, trajectory, method, local
//! optima, and the errors of invalid input. (The rule that decides the status is
//! `status.rs`; the book-keeping over attempts is `attempts.rs`.)

use crate::shoot::newton::{DimensionMismatch, Method};
use crate::shoot::IntegratorFailure;
use crate::transition::landscape::Landscape;
use crate::transition::options::{CostKind, Formulation};
use serde::Serialize;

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
    /// The residual did not halve over `window` Newton iterations.
    #[error("the residual did not halve over {window} Newton iterations")]
    Stalled {
        /// The iterations.
        window: usize,
    },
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
    /// A converged solution violates a limit (with [`TransitionOptions::enforce_limits`](crate::transition::TransitionOptions::enforce_limits)).
    #[error("the solution violates the {what}")]
    ConstraintViolation {
        /// Which limit.
        what: String,
    },
    /// A residual or the Jacobian was not finite.
    #[error("a residual or the Jacobian was not finite")]
    NonFinite,
    /// A touch point on a joint limit left its order inside the arc.
    #[error("touch point {index} at tau = {time} is not after the previous one inside (0, 1)")]
    TouchOrder {
        /// Which touch.
        index: usize,
        /// Its rescaled time.
        time: f64,
    },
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

/// The result of [`solve_transition`](crate::transition::solve_transition), as data.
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
    /// The trajectory leaves the joint limits in force (the options' override, else the
    /// system's). Decided, like the two flags and maxima below, on the integration itself —
    /// every step's ends and points between them — not on the `samples` reported.
    pub leaves_joint_limits: bool,
    /// The torque limit is exceeded.
    pub exceeds_torque_limit: bool,
    /// The acceleration limit is exceeded.
    pub exceeds_acceleration_limit: bool,
    /// Max |Fᵢ| along the trajectory (on the integration's steps, as above).
    pub max_torque: f64,
    /// Max |aⁱ| along the trajectory (on the integration's steps, as above).
    pub max_acceleration: f64,
    /// Every distinct local optimum found (best first); the reported one has `chosen` set.
    pub local_optima: Vec<LocalOptimum>,
    /// The value landscape of the global phase (absent for the legacy multistart search).
    pub landscape: Option<Landscape>,
    /// The unknowns in internal (scaled) units: `(t_f, v₀)` or `(t_f, T, p₀, q₀)`.
    pub unknowns: Vec<f64>,
    /// The sampled trajectory.
    pub trajectory: Trajectory,
    /// The best transition inside the joint limits, when asked for
    /// ([`TransitionOptions::constrained`](crate::transition::TransitionOptions::constrained);
    /// spline costs only).
    pub constrained: Option<ConstrainedOptimum>,
}

/// Where a constrained optimum touches a joint limit (docs/splines.md §6).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TouchPoint {
    /// The joint (shape coordinate, from 0).
    pub joint: usize,
    /// `"upper"` or `"lower"`.
    pub bound: &'static str,
    /// The bound's value (rad).
    pub limit: f64,
    /// Time since the transition's start.
    pub time: f64,
    /// The multiplier ν ≥ 0 of the bound at the touch (units of J + cT per rad): the value
    /// would fall by about ν δ if the bound were relaxed by δ.
    pub multiplier: f64,
}

/// An interval on which a joint torque of a torque-bounded constrained optimum rides its bound
/// (docs/splines.md §6.1).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TorqueArc {
    /// The joint, from 0.
    pub joint: usize,
    /// `"upper"` (Fⱼ = +limit) or `"lower"` (Fⱼ = −limit).
    pub bound: &'static str,
    /// Entry time, since the transition's start.
    pub entry: f64,
    /// Exit time.
    pub exit: f64,
}

/// What the touch loop reached from one unconstrained local optimum.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConstrainedStart {
    /// J + cT of the unconstrained optimum.
    pub unconstrained_value: f64,
    /// J + cT of the solution inside the limits it reached (`None`: the loop did not
    /// converge from there).
    pub value: Option<f64>,
    /// Its touch points.
    pub touches: usize,
}

/// The best transition that stays inside the joint limits, found from the polished local
/// optima by touch-point shooting (`shoot::touch`), and what its recomputed shot shows.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConstrainedOptimum {
    /// Converged only when the touch system's residual recomputed on the returned unknowns is
    /// below tolerance, the path is inside the limits at every one of `samples_checked`
    /// samples (to 1e-8 rad) and every multiplier is non-negative.
    pub status: Status,
    /// J + cT.
    pub value: f64,
    /// J.
    pub cost: f64,
    /// Target phase, wrapped into one period.
    pub t_f: f64,
    /// Duration T.
    pub duration: f64,
    /// The touch points, in time order (empty: no bound is active, the unconstrained optimum).
    pub touches: Vec<TouchPoint>,
    /// Max-norm of the weighted residual of the touch system, recomputed.
    pub residual_norm: f64,
    /// The largest excess of a joint angle over its bound at the check samples (rad; ≤ 0:
    /// inside everywhere).
    pub max_limit_excess: f64,
    /// Samples of the check.
    pub samples_checked: usize,
    /// The value of the unconstrained local optimum the touch loop started from.
    pub unconstrained_value: f64,
    /// How many polished local optima the touch loop started from.
    pub optima_tried: usize,
    /// Whether the touch loop converged from every unconstrained optimum cheaper than this
    /// one. `false`: from one of them it did not (for example where the optimum would ride the
    /// limit along an arc, which touch points do not model), so a better transition inside the
    /// limits may exist; this one is then the best found, a verified local optimum, not known
    /// to be the best.
    pub every_cheaper_start_solved: bool,
    /// What the touch loop reached from each of them, best unconstrained first.
    pub starts: Vec<ConstrainedStart>,
    /// The bound on every joint torque this problem was solved with (torque cost with
    /// `torque_limit`; `None` when the joint limits alone constrain it).
    pub torque_limit: Option<f64>,
    /// The intervals on which a joint torque rides the bound, in time order (empty without a
    /// torque bound).
    pub torque_arcs: Vec<TorqueArc>,
    /// The bound on the covariant acceleration's metric norm |a|_g this problem was solved with
    /// (acceleration cost with `acceleration_norm_limit`).
    pub acceleration_norm_limit: Option<f64>,
    /// The intervals `[entry, exit]` on which |a|_g rides that bound, in time order.
    pub acceleration_arcs: Vec<[f64; 2]>,
    /// The largest |Fᵢ| over the reported samples (physical units).
    pub max_torque: f64,
    /// The sampled trajectory (the options' `samples`, equispaced in time).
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
    /// Its trajectory leaves the joint limits in force, decided on the integration's steps
    /// and points between them, as the transition's own flag.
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

/// Invalid input to [`solve_transition`](crate::transition::solve_transition).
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
    /// Shooting widths that shape dimension `N` (the value) cannot take
    /// ([`crate::transition::solve_transition_lanes`]: each from 1 to its full width).
    #[error("shooting widths out of range for shape dimension {0}: each must be from 1 to its full width (N + 1 for the geodesic, 2N + 2 for the splines)")]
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
