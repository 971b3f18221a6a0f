//! The public entry point: the optimal transition from one gait to another.
//!
//! ```text
//! let opts = TransitionOptions::new(CostKind::Torque).with_time_penalty(1.0);
//! let tr = solve_transition(&geometry, &forward, t0, &turning, &opts)?;
//! ```
//!
//! # What is solved
//! * [`CostKind::Path`]: the shortest geodesic from φ₀(t₀) to the target gait, meeting it
//!   g-orthogonally (SPLINES.md §4, P1). It is shot with T = 1; afterwards it is re-timed so that
//!   its (constant) metric speed equals the metric speed of the current gait at t₀, i.e. the
//!   reported duration is `T = L / |φ̇₀(t₀)|_g` (T = L when the gait is at rest). No time penalty.
//! * [`CostKind::Acceleration`] / [`CostKind::Torque`]: minimize `J + c T` (well-posed
//!   formulation, the default) by the square system in `z = (t_f, T, p₀, q₀)`. The time penalty c
//!   defaults to the target gait's own mean cost rate over one period. With
//!   [`TransitionOptions::with_fixed_duration`] T is fixed instead and only t_f is optimized.
//!   [`Formulation::Paper`] solves the paper's penalty formulation instead (see
//!   [`crate::shoot::paper`]).
//!
//! # Non-dimensionalization
//! Internally the metric is divided by λ = tr g(φ₀(t₀)) / n (or the value given by
//! [`TransitionOptions::with_metric_scale`]). Γ and R are unchanged, the cubic's cost scales by
//! 1/λ and the torque cost by 1/λ², and the time penalty is scaled by the same power, so the
//! optimal (t_f, T) is unchanged; every reported number is in physical units.
//!
//! # Globalization
//! 1. **Multistart + Hermite guess** ("direct"): for target phases spread over the period, the
//!    duration minimizing the cubic-Hermite curve's `J + cT`; the Hermite curve's covariant
//!    initial data give `(p₀, q₀)`. Each start runs damped Newton, then Levenberg–Marquardt.
//! 2. Always, from the two best-ranked starts, the **metric homotopy**: the metric frozen at
//!    φ₀(t₀) (a flat problem) deformed to the true one ([`crate::problem::wrap::Homotopy`]),
//!    adaptive steps in s ∈ [0, 1], each step warm-started.
//! 3. If nothing converged yet (effort spline only), the **cost homotopy**: solve with h = g
//!    (the cubic in effort variables) and blend h to M g̃ M ([`crate::problem::wrap::EffortBlend`]).
//! 4. If nothing converged yet, **fixed-T continuation**: solve with T frozen at the start's
//!    value, then release T; then **penalty continuation**: c from 16c halving down to c; then
//!    the homotopy from the remaining starts.
//!
//! Every Newton / LM solve runs in two phases: a loose one (integrator rtol ≥ 1e-8, at most
//! 5000 steps, residual 1e-6) and a polish at the requested tolerances. Shots that leave a box
//! around both gaits (their range ± 2π) or exceed 8 target periods are abandoned.
//!
//! The best converged solution (least `J + cT`, least length for geodesics) is kept and the
//! method that produced it is recorded in [`Transition::method`].

use crate::gait::Gait;
use crate::geometry::{Geometry, GeometryJet, Level};
use crate::ode::{Step, Tolerances};
use crate::problem::wrap::{EffortBlend, Homotopy, Scaled};
use crate::problem::{cubic, geodesic, inner, mat_vec, RhsFlags};
use crate::shoot::guess::{hermite_costates, ranked_starts};
use crate::shoot::newton::{self, DimensionMismatch, Method, NewtonOptions, NewtonReport, Outcome};
use crate::shoot::systems::{cost_rate, GeodesicSystem, SplineKind, SplineSystem};
use crate::shoot::{EvalError, IntegratorFailure, System};
use core::cell::Cell;
use serde::Serialize;

/// The cost being minimized.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum CostKind {
    /// Pathlength ∫|ṙ|_g dt (geodesic; the viscous swimmer's path-optimal transition).
    Path,
    /// ∫ g(a, a) dt (Riemannian cubic; perfect fluid, acceleration-optimal).
    Acceleration,
    /// ∫ |F|²_g̃ dt (effort spline; perfect fluid, torque-optimal).
    Torque,
}

impl CostKind {
    /// The power of the metric scale λ the cost scales with (`cost ∝ λ^p`; 0.5 for length).
    pub fn scale_power(self) -> f64 {
        match self {
            Self::Path => 0.5,
            Self::Acceleration => 1.0,
            Self::Torque => 2.0,
        }
    }

    fn spline(self) -> Option<SplineKind> {
        match self {
            Self::Path => None,
            Self::Acceleration => Some(SplineKind::Cubic),
            Self::Torque => Some(SplineKind::Effort),
        }
    }
}

/// Which optimization problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum Formulation {
    /// `min J + cT` by its square transversality system (SPLINES.md §4).
    WellPosed,
    /// The paper's `min ‖Δx‖ + ‖Δv‖ + J` within bounds.
    Paper,
}

/// Options of [`solve_transition`], built with `with_*` methods.
#[derive(Clone, Debug, PartialEq)]
pub struct TransitionOptions {
    /// The cost.
    pub cost: CostKind,
    /// The formulation.
    pub formulation: Formulation,
    /// The time penalty c in physical units (None: the target gait's mean cost rate).
    pub time_penalty: Option<f64>,
    /// Fix the duration T instead of penalizing it.
    pub fixed_duration: Option<f64>,
    /// Integrator tolerances.
    pub ode: Tolerances,
    /// Convergence threshold on the weighted residual's max-norm.
    pub residual_tol: f64,
    /// Newton / LM iterations per solve.
    pub max_iterations: usize,
    /// Number of target-phase starts.
    pub tf_starts: usize,
    /// Number of trajectory samples.
    pub samples: usize,
    /// Metric scale λ (None: tr g(φ₀(t₀)) / n).
    pub metric_scale: Option<f64>,
    /// Flag (and, with `enforce_limits`, reject) solutions whose max |torque component| exceeds this.
    pub torque_limit: Option<f64>,
    /// Flag solutions whose max |covariant acceleration component| exceeds this.
    pub acceleration_limit: Option<f64>,
    /// Treat a limit violation as [`FailureReason::ConstraintViolation`].
    pub enforce_limits: bool,
    /// Run the continuation fallbacks when no direct start converges.
    pub continuation: bool,
    /// Deliberately wrong equations (tests only).
    #[doc(hidden)]
    pub flags: RhsFlags,
}

impl TransitionOptions {
    /// Defaults for `cost`: well-posed, default time penalty, free T, integrator rtol 1e-11 /
    /// atol 1e-12, residual tolerance 1e-10, 60 iterations, 12 starts, 201 samples.
    pub fn new(cost: CostKind) -> Self {
        Self {
            cost,
            formulation: Formulation::WellPosed,
            time_penalty: None,
            fixed_duration: None,
            ode: Tolerances::default(),
            residual_tol: 1e-10,
            max_iterations: 60,
            tf_starts: 12,
            samples: 201,
            metric_scale: None,
            torque_limit: None,
            acceleration_limit: None,
            enforce_limits: false,
            continuation: true,
            flags: RhsFlags::default(),
        }
    }
    /// Set the formulation.
    #[must_use]
    pub fn with_formulation(mut self, f: Formulation) -> Self {
        self.formulation = f;
        self
    }
    /// Set the time penalty c (physical units).
    #[must_use]
    pub fn with_time_penalty(mut self, c: f64) -> Self {
        self.time_penalty = Some(c);
        self
    }
    /// Fix the duration T.
    #[must_use]
    pub fn with_fixed_duration(mut self, t: f64) -> Self {
        self.fixed_duration = Some(t);
        self
    }
    /// Set the integrator tolerances.
    #[must_use]
    pub fn with_ode_tolerances(mut self, tol: Tolerances) -> Self {
        self.ode = tol;
        self
    }
    /// Set the residual tolerance.
    #[must_use]
    pub fn with_residual_tolerance(mut self, tol: f64) -> Self {
        self.residual_tol = tol;
        self
    }
    /// Set the iteration limit per solve.
    #[must_use]
    pub fn with_max_iterations(mut self, n: usize) -> Self {
        self.max_iterations = n;
        self
    }
    /// Set the number of target-phase starts.
    #[must_use]
    pub fn with_tf_starts(mut self, n: usize) -> Self {
        self.tf_starts = n;
        self
    }
    /// Set the number of trajectory samples.
    #[must_use]
    pub fn with_samples(mut self, n: usize) -> Self {
        self.samples = n;
        self
    }
    /// Set the metric scale λ.
    #[must_use]
    pub fn with_metric_scale(mut self, lambda: f64) -> Self {
        self.metric_scale = Some(lambda);
        self
    }
    /// Set a torque limit (max |Fᵢ|).
    #[must_use]
    pub fn with_torque_limit(mut self, limit: f64) -> Self {
        self.torque_limit = Some(limit);
        self
    }
    /// Set an acceleration limit (max |aⁱ|).
    #[must_use]
    pub fn with_acceleration_limit(mut self, limit: f64) -> Self {
        self.acceleration_limit = Some(limit);
        self
    }
    /// Reject limit violations.
    #[must_use]
    pub fn with_enforce_limits(mut self, yes: bool) -> Self {
        self.enforce_limits = yes;
        self
    }
    /// Enable or disable the continuation fallbacks.
    #[must_use]
    pub fn with_continuation(mut self, yes: bool) -> Self {
        self.continuation = yes;
        self
    }
    /// Use deliberately wrong equations (tests only).
    #[doc(hidden)]
    #[must_use]
    pub fn with_rhs_flags(mut self, flags: RhsFlags) -> Self {
        self.flags = flags;
        self
    }
}

/// Which globalization produced a solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum Strategy {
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
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub struct SolveMethod {
    /// The globalization.
    pub strategy: Strategy,
    /// The final iteration.
    pub iteration: Method,
    /// Index of the start (in ranked order) it came from.
    pub start: usize,
}

/// Why a transition did not converge.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum FailureReason {
    /// Iteration limits were hit on every start.
    IterationLimit,
    /// The Jacobian was singular.
    SingularJacobian,
    /// No descent step could be found.
    LineSearchFailed,
    /// The integrator failed.
    Integrator(IntegratorFailure),
    /// A converged solution violates a limit (with [`TransitionOptions::enforce_limits`]).
    ConstraintViolation {
        /// Which limit.
        what: String,
    },
    /// A residual or the Jacobian was not finite.
    NonFinite,
    /// The geometry failed outside an integration.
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
    /// Starts tried (including continuation stages).
    pub starts_tried: usize,
    /// Converged solutions found (before keeping the best).
    pub solutions_found: usize,
    /// The method that produced the reported solution.
    pub method: Option<SolveMethod>,
    /// The metric scale λ used internally.
    pub metric_scale: f64,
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
    /// The unknowns in internal (scaled) units: `(t_f, v₀)` or `(t_f, T, p₀, q₀)`.
    pub unknowns: Vec<f64>,
    /// The sampled trajectory.
    pub trajectory: Trajectory,
}

/// Invalid input to [`solve_transition`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TransitionError {
    /// An option is out of range.
    #[error("invalid option {name} = {value}")]
    InvalidOption {
        /// Its name.
        name: &'static str,
        /// Its value.
        value: f64,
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

/// The mean cost rate of a gait over one period (composite Simpson, 256 intervals): the default
/// time penalty. For [`CostKind::Path`] the mean metric speed.
///
/// # Errors
/// [`EvalError`] if the geometry fails along the gait.
pub fn mean_cost_rate<G: Geometry<N>, const N: usize>(
    geom: &G,
    gait: &Gait<N>,
    cost: CostKind,
) -> Result<f64, EvalError> {
    let m = 256;
    let h = gait.period / m as f64;
    let mut s = 0.0;
    for i in 0..m {
        // periodic: the trapezoid rule is spectrally accurate
        let t = h * i as f64;
        s += cost_rate(
            geom,
            cost.spline(),
            &gait.eval(t, 0),
            &gait.eval(t, 1),
            &gait.eval(t, 2),
        )?;
    }
    Ok(s / m as f64)
}

/// Solve the optimal transition from `from` at phase `t0` to the gait `to`.
///
/// Non-convergence is data ([`Status::NotConverged`]); errors are invalid input.
///
/// This convenience entry picks the dual-number widths from `N` at run time, which makes the
/// compiler instantiate the solver for every supported width (N = 1…6). Code that is itself
/// generic over many geometries should call [`solve_transition_lanes`] with the widths spelled
/// out, so that each geometry is compiled once per problem kind only.
///
/// # Errors
/// [`TransitionError`] for invalid options, an unsupported dimension (N > 6) or a geometry that
/// fails at the start shape.
pub fn solve_transition<G: Geometry<N>, const N: usize>(
    geom: &G,
    from: &Gait<N>,
    t0: f64,
    to: &Gait<N>,
    opts: &TransitionOptions,
) -> Result<Transition, TransitionError> {
    macro_rules! dispatch {
        ($($n:literal),*) => {
            match N {
                $($n => solve_transition_lanes::<G, N, { $n + 1 }, { 2 * $n + 2 }>(
                    geom, from, t0, to, opts,
                ),)*
                n => Err(TransitionError::UnsupportedDimension(n)),
            }
        };
    }
    dispatch!(1, 2, 3, 4, 5, 6)
}

/// [`solve_transition`] with the dual-number widths given: `MG = N + 1` lanes for the geodesic's
/// unknowns `(t_f, v₀)` and `MS = 2N + 2` for the splines' `(t_f, T, p₀, q₀)`. Each call
/// instantiates the solver once per problem kind.
///
/// # Errors
/// As [`solve_transition`]; a width that does not match `N` is
/// [`TransitionError::UnsupportedDimension`].
pub fn solve_transition_lanes<G: Geometry<N>, const N: usize, const MG: usize, const MS: usize>(
    geom: &G,
    from: &Gait<N>,
    t0: f64,
    to: &Gait<N>,
    opts: &TransitionOptions,
) -> Result<Transition, TransitionError> {
    validate(opts, t0)?;
    if MG != N + 1 || MS != 2 * N + 2 {
        return Err(TransitionError::UnsupportedDimension(N));
    }
    match (opts.cost, opts.formulation) {
        (CostKind::Path, _) => solve_geodesic::<G, N, MG>(geom, from, t0, to, opts),
        (_, Formulation::WellPosed) => solve_spline::<G, N, MS>(geom, from, t0, to, opts),
        (_, Formulation::Paper) => solve_paper::<G, N, MS>(geom, from, t0, to, opts),
    }
}

fn validate(opts: &TransitionOptions, t0: f64) -> Result<(), TransitionError> {
    let bad = |name, value: f64, ok: bool| {
        if ok {
            Ok(())
        } else {
            Err(TransitionError::InvalidOption { name, value })
        }
    };
    bad("t0", t0, t0.is_finite())?;
    if let Some(c) = opts.time_penalty {
        bad("time_penalty", c, c.is_finite() && c >= 0.0)?;
    }
    if let Some(t) = opts.fixed_duration {
        bad("fixed_duration", t, t.is_finite() && t > 0.0)?;
    }
    if let Some(l) = opts.metric_scale {
        bad("metric_scale", l, l.is_finite() && l > 0.0)?;
    }
    bad("residual_tol", opts.residual_tol, opts.residual_tol > 0.0)?;
    bad("samples", opts.samples as f64, opts.samples >= 2)?;
    bad("tf_starts", opts.tf_starts as f64, opts.tf_starts >= 1)?;
    Ok(())
}

/// λ = tr g(x0) / n unless given.
fn metric_scale<G: Geometry<N>, const N: usize>(
    geom: &G,
    x0: &[f64; N],
    opts: &TransitionOptions,
) -> Result<f64, TransitionError> {
    if let Some(l) = opts.metric_scale {
        return Ok(l);
    }
    let mut jet = GeometryJet::<f64, N>::default();
    geom.eval(x0, Level::Metric, &mut jet)
        .map_err(|e| TransitionError::Geometry(e.to_string()))?;
    let tr: f64 = (0..N).map(|i| jet.g[i][i]).sum::<f64>() / N.max(1) as f64;
    if tr.is_finite() && tr > 0.0 {
        Ok(tr)
    } else {
        Err(TransitionError::Geometry(format!("metric trace {tr}")))
    }
}

fn failure_of(outcome: &Outcome) -> FailureReason {
    match outcome {
        Outcome::Converged | Outcome::IterationLimit => FailureReason::IterationLimit,
        Outcome::SingularJacobian => FailureReason::SingularJacobian,
        Outcome::LineSearchFailed => FailureReason::LineSearchFailed,
        Outcome::Eval(EvalError::Integrator(f)) => FailureReason::Integrator(f.clone()),
        Outcome::Eval(EvalError::NonFinite) => FailureReason::NonFinite,
        Outcome::Eval(
            EvalError::NonPositiveDuration { .. } | EvalError::DurationTooLong { .. },
        ) => FailureReason::IterationLimit,
        Outcome::Eval(EvalError::Geometry { message }) => FailureReason::Geometry {
            message: message.clone(),
        },
    }
}

/// Book-keeping over all attempts.
struct Attempts {
    best: Option<(f64, NewtonReport, SolveMethod)>,
    failed: Option<NewtonReport>,
    iterations: usize,
    tried: usize,
    found: usize,
}

impl Attempts {
    fn new() -> Self {
        Self {
            best: None,
            failed: None,
            iterations: 0,
            tried: 0,
            found: 0,
        }
    }

    /// Record a report; `objective` ranks converged ones.
    fn record(&mut self, rep: NewtonReport, objective: Option<f64>, method: SolveMethod) {
        self.iterations += rep.iterations;
        if rep.outcome == Outcome::Converged {
            if let Some(obj) = objective.filter(|o| o.is_finite()) {
                self.found += 1;
                if self
                    .best
                    .as_ref()
                    .is_none_or(|(b, _, _)| obj < *b - 1e-12 * b.abs())
                {
                    self.best = Some((obj, rep, method));
                }
                return;
            }
        }
        if self.failed.as_ref().is_none_or(|f| rep.norm < f.norm) {
            self.failed = Some(rep);
        }
    }
}

/// Solve one system from `z0` with Newton then (if needed) LM.
fn newton_then_lm<Sys: System, const M: usize>(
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

/// The residual tolerance of the loose first phase of every solve.
const LOOSE_RESIDUAL: f64 = 1e-6;
/// Step limit of the loose phase (a converging shot takes tens of steps; run-away shots are
/// abandoned early).
const LOOSE_MAX_STEPS: usize = 5_000;
/// How often a start's duration is shrunk until its shot can be integrated.
const START_SHRINKS: usize = 6;
/// Starts (best-ranked) from which the metric homotopy always runs.
const HOMOTOPY_ALWAYS: usize = 2;
/// The smallest homotopy step before a path is abandoned.
const HOMOTOPY_MIN_STEP: f64 = 1e-3;
/// Iterations of the loose phase (per method).
const LOOSE_ITERATIONS: usize = 40;
/// Iterations allowed to polish a loose solution.
const POLISH_ITERATIONS: usize = 12;
/// Durations beyond this many target periods are rejected during the iteration.
const MAX_DURATION_PERIODS: f64 = 8.0;

/// Margin (rad) of the search box around both gaits' ranges.
const BOX_MARGIN: f64 = core::f64::consts::TAU;

/// The per-coordinate range of both gaits, widened by [`BOX_MARGIN`]: shots that leave it have
/// run away and are abandoned early.
fn search_box<const N: usize>(from: &Gait<N>, to: &Gait<N>) -> [[f64; 2]; N] {
    let mut b = [[f64::INFINITY, f64::NEG_INFINITY]; N];
    for g in [from, to] {
        for i in 0..64 {
            let x = g.eval(g.period * f64::from(i) / 64.0, 0);
            for (bk, xk) in b.iter_mut().zip(x) {
                bk[0] = bk[0].min(xk - BOX_MARGIN);
                bk[1] = bk[1].max(xk + BOX_MARGIN);
            }
        }
    }
    b
}

/// Integration tolerances of the loose phase: at most 1e-8 relative, few steps allowed.
fn loose_tolerances(tight: &Tolerances) -> Tolerances {
    Tolerances {
        rtol: tight.rtol.max(1e-8),
        atol: tight.atol.max(1e-10),
        max_steps: tight.max_steps.min(LOOSE_MAX_STEPS),
        ..*tight
    }
}

fn wrap_phase(tf: f64, period: f64) -> f64 {
    let w = tf.rem_euclid(period);
    if w >= period {
        0.0
    } else {
        w
    }
}

fn row(x: &[f64]) -> Vec<f64> {
    x.to_vec()
}

// ---------------------------------------------------------------------------------------------
// Geodesic

fn solve_geodesic<G: Geometry<N>, const N: usize, const M: usize>(
    geom: &G,
    from: &Gait<N>,
    t0: f64,
    to: &Gait<N>,
    opts: &TransitionOptions,
) -> Result<Transition, TransitionError> {
    let x0 = from.eval(t0, 0);
    let lambda = metric_scale(geom, &x0, opts)?;
    let sg = Scaled {
        inner: geom,
        lambda,
    };
    let speed_gait = |t: f64| -> Result<f64, TransitionError> {
        cost_rate(&sg, None, &to.eval(t, 0), &to.eval(t, 1), &to.eval(t, 2))
            .map_err(|e| TransitionError::Geometry(e.to_string()))
    };
    // Orthogonality row weight: 1 / (typical |φ̇_d|_g · chord).
    let mut chord = 0.0_f64;
    let mut speed = 0.0_f64;
    for i in 0..8 {
        let t = to.period * i as f64 / 8.0;
        let x1 = to.eval(t, 0);
        chord = chord.max(
            x0.iter()
                .zip(&x1)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt(),
        );
        speed = speed.max(speed_gait(t)?);
    }
    let w_o = 1.0 / (speed.max(1e-12) * chord.max(1e-3) * 2.0);
    let sys = GeodesicSystem {
        geom: &sg,
        x0,
        target: to,
        tol: opts.ode,
        x_box: search_box(from, to),
        w_x: 1.0,
        w_o,
        evals: Cell::new(0),
    };
    let mut nopts = NewtonOptions::new(Method::Newton);
    nopts.tol = opts.residual_tol;
    nopts.max_iterations = opts.max_iterations;
    nopts.max_step = vec![to.period / 8.0];
    let mut att = Attempts::new();
    let length_of = |z: &[f64]| -> Option<f64> {
        let v0: [f64; N] = core::array::from_fn(|i| z[1 + i]);
        sys.shoot(v0, |_: &Step<'_, geodesic::State<f64, N>>| {})
            .ok()
            .map(|(y, _)| y[2][0])
    };
    for i in 0..opts.tf_starts {
        let tf = to.period * i as f64 / opts.tf_starts as f64;
        let x1 = to.eval(tf, 0);
        let mut z0 = vec![tf];
        z0.extend(x1.iter().zip(&x0).map(|(a, b)| a - b));
        att.tried += 1;
        let (rep, method) = newton_then_lm::<_, M>(&sys, &z0, &nopts)?;
        let obj = length_of(&rep.z);
        att.record(
            rep,
            obj,
            SolveMethod {
                strategy: Strategy::Direct,
                iteration: method,
                start: i,
            },
        );
    }
    let (status, rep, method) = match att.best.take() {
        Some((_, rep, m)) => (Status::Converged, rep, Some(m)),
        None => {
            let rep = att.failed.take().unwrap_or(NewtonReport {
                z: vec![0.0; M],
                residual: Vec::new(),
                norm: f64::INFINITY,
                iterations: 0,
                outcome: Outcome::IterationLimit,
            });
            (
                Status::NotConverged {
                    reason: failure_of(&rep.outcome),
                },
                rep,
                None,
            )
        }
    };
    // Post-processing in physical units.
    let z = rep.z.clone();
    let tf = z[0];
    let v0: [f64; N] = core::array::from_fn(|i| z[1 + i]);
    let mut jet0 = GeometryJet::<f64, N>::default();
    geom.eval(&x0, Level::Metric, &mut jet0)
        .map_err(|e| TransitionError::Geometry(e.to_string()))?;
    let s0 = inner(&jet0.g, &from.eval(t0, 1), &from.eval(t0, 1)).sqrt();
    let mut states: Vec<(f64, geodesic::State<f64, N>)> = Vec::new();
    let taus: Vec<f64> = (0..opts.samples)
        .map(|i| i as f64 / (opts.samples - 1) as f64)
        .collect();
    let shot = sys.shoot(v0, |st: &Step<'_, geodesic::State<f64, N>>| {
        collect_samples(&taus, st, &mut states);
    });
    let (y1, length_scaled) = match &shot {
        Ok((y, _)) => (*y, y[2][0]),
        Err(_) => ([[f64::NAN; N]; 3], f64::NAN),
    };
    let length = length_scaled * lambda.sqrt();
    let duration = if s0 > 0.0 && length.is_finite() {
        length / s0
    } else {
        1.0
    };
    let mut traj = Trajectory::default();
    let mut e0 = f64::NAN;
    let mut drift = 0.0_f64;
    let mut jet = GeometryJet::<f64, N>::default();
    for (tau, y) in &states {
        if sg.eval(&y[0], Level::Christoffel, &mut jet).is_err() {
            continue;
        }
        let e = inner(&jet.g, &y[1], &y[1]);
        if e0.is_nan() {
            e0 = e;
        }
        drift = drift.max((e - e0).abs() / e0.abs().max(1.0));
        let rdot: Vec<f64> = y[1].iter().map(|v| v / duration).collect();
        traj.t.push(tau * duration);
        traj.r.push(row(&y[0]));
        traj.rdot.push(rdot);
        traj.acceleration.push(vec![0.0; N]);
        traj.torque.push(vec![0.0; N]);
        traj.cost_rate.push(e.sqrt() * lambda.sqrt() / duration);
    }
    let phi = to.eval(tf, 0);
    let phid = to.eval(tf, 1);
    let mut jet1 = GeometryJet::<f64, N>::default();
    let ortho = if sg.eval(&y1[0], Level::Metric, &mut jet1).is_ok() {
        let nv = inner(&jet1.g, &y1[1], &y1[1]).sqrt();
        let nd = inner(&jet1.g, &phid, &phid).sqrt();
        inner(&jet1.g, &y1[1], &phid) / (nv * nd).max(1e-300)
    } else {
        f64::NAN
    };
    let mut residual: Vec<f64> = (0..N).map(|k| y1[0][k] - phi[k]).collect();
    residual.push(ortho);
    let boundary_error = residual.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let limits = limit_flags(geom, &traj, opts);
    Ok(Transition {
        status,
        cost_kind: CostKind::Path,
        formulation: opts.formulation,
        t0,
        t_f: wrap_phase(tf, to.period),
        t_f_unwrapped: tf,
        duration,
        cost: length,
        time_penalty: 0.0,
        objective: length,
        boundary_residual: residual,
        boundary_error,
        transversality: [0.0, ortho],
        hamiltonian: e0,
        h_drift: drift,
        iterations: att.iterations,
        rhs_evals: sys.rhs_evals(),
        starts_tried: att.tried,
        solutions_found: att.found,
        method,
        metric_scale: lambda,
        leaves_joint_limits: limits.0,
        exceeds_torque_limit: false,
        exceeds_acceleration_limit: false,
        max_torque: 0.0,
        max_acceleration: 0.0,
        unknowns: z,
        trajectory: traj,
    })
}

/// Push the samples at `taus` that fall in this step.
fn collect_samples<Y: crate::ode::OdeVector>(
    taus: &[f64],
    st: &Step<'_, Y>,
    out: &mut Vec<(f64, Y)>,
) {
    let n = out.len();
    for &tau in taus.iter().skip(n) {
        if tau <= st.t1 + 1e-14 {
            out.push((tau, st.interpolate(tau.min(st.t1))));
        } else {
            break;
        }
    }
}

/// (joint limits left, torque limit exceeded, acceleration limit exceeded).
fn limit_flags<G: Geometry<N>, const N: usize>(
    geom: &G,
    traj: &Trajectory,
    opts: &TransitionOptions,
) -> (bool, bool, bool) {
    let joints = geom.info().joint_limits.is_some_and(|lim| {
        traj.r
            .iter()
            .any(|r| r.iter().zip(&lim).any(|(x, [lo, hi])| *x < *lo || *x > *hi))
    });
    let maxabs = |rows: &Vec<Vec<f64>>| rows.iter().flatten().fold(0.0_f64, |m, x| m.max(x.abs()));
    let torque = opts.torque_limit.is_some_and(|l| maxabs(&traj.torque) > l);
    let acc = opts
        .acceleration_limit
        .is_some_and(|l| maxabs(&traj.acceleration) > l);
    (joints, torque, acc)
}

// ---------------------------------------------------------------------------------------------
// Splines

/// Everything shared by the spline strategies.
struct SplineSetup<'a, const N: usize> {
    kind: SplineKind,
    x0: [f64; N],
    v0: [f64; N],
    to: &'a Gait<N>,
    c: f64,
    opts: &'a TransitionOptions,
    nopts: NewtonOptions,
    w_v: f64,
    w_h: f64,
    x_box: [[f64; 2]; N],
    evals: Cell<usize>,
}

impl<const N: usize> SplineSetup<'_, N> {
    fn system<'g, Gm: Geometry<N>>(
        &'g self,
        geom: &'g Gm,
        c: f64,
        fixed: Option<f64>,
    ) -> SplineSystem<'g, Gm, N> {
        SplineSystem {
            geom,
            kind: self.kind,
            flags: self.opts.flags,
            x0: self.x0,
            v0: self.v0,
            target: self.to,
            c,
            fixed_duration: fixed,
            fixed_phase: None,
            tol: self.opts.ode,
            x_box: self.x_box,
            w_x: 1.0,
            w_v: self.w_v,
            w_h: self.w_h * if c > 0.0 { self.c / c } else { 1.0 },
            t_max: MAX_DURATION_PERIODS * self.to.period,
            evals: Cell::new(0),
        }
    }

    /// Newton (then LM) on `geom` with penalty `c` from `z0`; also counts evaluations.
    fn run<Gm: Geometry<N>, const M: usize>(
        &self,
        geom: &Gm,
        c: f64,
        fixed: Option<f64>,
        z0: &[f64],
    ) -> Result<(NewtonReport, Method), DimensionMismatch> {
        self.run_with::<Gm, M>(geom, c, fixed, z0, true)
    }

    /// [`Self::run`], polishing only when `polish` (intermediate continuation steps need only
    /// the loose phase).
    fn run_with<Gm: Geometry<N>, const M: usize>(
        &self,
        geom: &Gm,
        c: f64,
        fixed: Option<f64>,
        z0: &[f64],
        polish: bool,
    ) -> Result<(NewtonReport, Method), DimensionMismatch> {
        // Phase 1: loose integration tolerance to a loose residual; phase 2: polish.
        let mut sys = self.system(geom, c, fixed);
        sys.tol = loose_tolerances(&self.opts.ode);
        let mut loose = self.nopts.clone();
        loose.tol = self.nopts.tol.max(LOOSE_RESIDUAL);
        loose.max_iterations = loose.max_iterations.min(LOOSE_ITERATIONS);
        let (first, method) = newton_then_lm::<_, M>(&sys, z0, &loose)?;
        self.evals.set(self.evals.get() + sys.rhs_evals());
        if !polish || first.outcome != Outcome::Converged || loose.tol <= self.nopts.tol {
            return Ok((first, method));
        }
        let sys = self.system(geom, c, fixed);
        let mut polish = self.nopts.clone();
        polish.max_iterations = POLISH_ITERATIONS;
        let out = newton_then_lm::<_, M>(&sys, &first.z, &polish).map(|(mut rep, m2)| {
            rep.iterations += first.iterations;
            (rep, if m2 == Method::Newton { method } else { m2 })
        });
        self.evals.set(self.evals.get() + sys.rhs_evals());
        out
    }

    /// `J + cT` at a converged `z` on the true (scaled) geometry.
    fn objective<Gm: Geometry<N>>(&self, geom: &Gm, z: &[f64]) -> Option<f64> {
        let sys = self.system(geom, self.c, self.opts.fixed_duration);
        let out = sys.end_report(z).ok().map(|e| e.cost + self.c * z[1]);
        self.evals.set(self.evals.get() + sys.rhs_evals());
        out
    }

    /// The Hermite start at `(tf, t)`, with T shrunk (×0.7, up to 6 times) until the shot from
    /// it can be integrated: long shots of the costate equations are unstable.
    fn shootable_start<Gm: Geometry<N>, const M: usize>(
        &self,
        geom: &Gm,
        tf: f64,
        t: f64,
    ) -> Option<Vec<f64>> {
        let mut sys = self.system(geom, self.c, self.opts.fixed_duration);
        sys.tol = loose_tolerances(&self.opts.ode);
        let mut r = vec![0.0; M];
        let mut t = t;
        let mut out = None;
        for _ in 0..=START_SHRINKS {
            let z = self.hermite_z(geom, tf, t)?;
            let ok = sys.residual(&z, &mut r).is_ok();
            out = Some(z);
            if ok || self.opts.fixed_duration.is_some() {
                break;
            }
            t *= 0.7;
        }
        self.evals.set(self.evals.get() + sys.rhs_evals());
        out
    }

    fn hermite_z<Gm: Geometry<N>>(&self, geom: &Gm, tf: f64, t: f64) -> Option<Vec<f64>> {
        let (p, q) = hermite_costates(geom, self.kind, &self.x0, &self.v0, self.to, tf, t).ok()?;
        let mut z = vec![tf, t];
        z.extend_from_slice(&p);
        z.extend_from_slice(&q);
        Some(z)
    }
}

/// The shared set-up of the spline solvers: scaled geometry, time penalty, weights.
#[allow(clippy::type_complexity)]
fn spline_setup<'a, G: Geometry<N>, const N: usize>(
    geom: &'a G,
    kind: SplineKind,
    from: &Gait<N>,
    t0: f64,
    to: &'a Gait<N>,
    opts: &'a TransitionOptions,
) -> Result<(SplineSetup<'a, N>, Scaled<'a, G>, f64, f64), TransitionError> {
    let x0 = from.eval(t0, 0);
    let v0 = from.eval(t0, 1);
    let lambda = metric_scale(geom, &x0, opts)?;
    let sg = Scaled {
        inner: geom,
        lambda,
    };
    let p = opts.cost.scale_power();
    let c_phys = match opts.time_penalty {
        Some(c) => c,
        None => {
            let c = mean_cost_rate(geom, to, opts.cost)
                .map_err(|e| TransitionError::Geometry(e.to_string()))?;
            if !(c.is_finite() && c > 0.0) {
                return Err(TransitionError::TimePenalty(c));
            }
            c
        }
    };
    let c = c_phys / lambda.powf(p);
    let mut nopts = NewtonOptions::new(Method::Newton);
    nopts.tol = opts.residual_tol;
    nopts.max_iterations = opts.max_iterations;
    nopts.max_step = vec![to.period / 8.0];
    nopts.positive = vec![1];
    let setup = SplineSetup {
        kind,
        x0,
        v0,
        to,
        c,
        opts,
        nopts,
        w_v: 1.0 / to.omega(),
        w_h: if c > 0.0 { 1.0 / c } else { 1.0 },
        x_box: search_box(from, to),
        evals: Cell::new(0),
    };
    Ok((setup, sg, c_phys, lambda))
}

fn solve_spline<G: Geometry<N>, const N: usize, const M: usize>(
    geom: &G,
    from: &Gait<N>,
    t0: f64,
    to: &Gait<N>,
    opts: &TransitionOptions,
) -> Result<Transition, TransitionError> {
    let Some(kind) = opts.cost.spline() else {
        return Err(TransitionError::InvalidOption {
            name: "cost",
            value: 0.0,
        });
    };
    if M != 2 * N + 2 {
        return Err(DimensionMismatch {
            m: M,
            unknowns: 2 * N + 2,
        }
        .into());
    }
    let (setup, sg, c_phys, lambda) = spline_setup(geom, kind, from, t0, to, opts)?;
    let (x0, v0, c) = (setup.x0, setup.v0, setup.c);
    let mut att = Attempts::new();
    let starts = ranked_starts(
        &sg,
        kind,
        &x0,
        &v0,
        to,
        c,
        opts.fixed_duration,
        opts.tf_starts,
        16,
        (0.05 * to.period, 3.0 * to.period),
    );
    // 1. Direct multistart.
    for (i, st) in starts.iter().enumerate() {
        let Some(z0) = setup.shootable_start::<_, M>(&sg, st.tf, st.t) else {
            continue;
        };
        att.tried += 1;
        let (rep, method) = setup.run::<_, M>(&sg, c, opts.fixed_duration, &z0)?;
        let obj = (rep.outcome == Outcome::Converged)
            .then(|| setup.objective(&sg, &rep.z))
            .flatten();
        att.record(
            rep,
            obj,
            SolveMethod {
                strategy: Strategy::Direct,
                iteration: method,
                start: i,
            },
        );
    }
    if opts.continuation {
        // The homotopy is cheap and often finds a better optimum: always run it from the two
        // best-ranked starts; the other continuations only when nothing converged.
        homotopy::<_, N, M>(&sg, &setup, &starts, 0..HOMOTOPY_ALWAYS, false, &mut att)?;
        if att.best.is_none() && kind == SplineKind::Effort {
            effort_blend::<_, N, M>(&sg, &setup, &mut att)?;
        }
        if att.best.is_none() {
            continuation::<_, N, M>(&sg, &setup, &starts, &mut att)?;
        }
        if att.best.is_none() {
            homotopy::<_, N, M>(
                &sg,
                &setup,
                &starts,
                HOMOTOPY_ALWAYS..starts.len(),
                true,
                &mut att,
            )?;
        }
    }
    finish_spline(geom, &sg, &setup, from, t0, att, c_phys, lambda)
}

/// The continuation fallbacks (fixed T, then penalty), in that order, until one converges.
fn continuation<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    starts: &[crate::shoot::guess::Start],
    att: &mut Attempts,
) -> Result<(), TransitionError> {
    let c = setup.c;
    let free = setup.opts.fixed_duration;
    // 2. Fixed T, then release.
    if free.is_none() {
        for (i, st) in starts.iter().enumerate().take(4) {
            let Some(z0) = setup.hermite_z(sg, st.tf, st.t) else {
                continue;
            };
            att.tried += 1;
            let (rep, _) = setup.run_with::<_, M>(sg, c, Some(st.t), &z0, false)?;
            if rep.outcome != Outcome::Converged {
                att.iterations += rep.iterations;
                continue;
            }
            att.iterations += rep.iterations;
            let (rep2, method) = setup.run::<_, M>(sg, c, None, &rep.z)?;
            let obj = (rep2.outcome == Outcome::Converged)
                .then(|| setup.objective(sg, &rep2.z))
                .flatten();
            att.record(
                rep2,
                obj,
                SolveMethod {
                    strategy: Strategy::FixedDuration,
                    iteration: method,
                    start: i,
                },
            );
        }
        if att.best.is_some() {
            return Ok(());
        }
    }
    // 3. Penalty continuation from 16 c down to c.
    if c > 0.0 && free.is_none() {
        for (i, _) in starts.iter().enumerate().take(3) {
            let mut ck = 16.0 * c;
            let st_hi = ranked_starts(
                sg,
                setup.kind,
                &setup.x0,
                &setup.v0,
                setup.to,
                ck,
                None,
                setup.opts.tf_starts,
                16,
                (0.02 * setup.to.period, 3.0 * setup.to.period),
            );
            let Some(st) = st_hi.get(i) else { break };
            let Some(mut z) = setup.hermite_z(sg, st.tf, st.t) else {
                continue;
            };
            att.tried += 1;
            let mut ok = true;
            let mut last = None;
            loop {
                let (rep, method) = setup.run_with::<_, M>(sg, ck, None, &z, ck <= c)?;
                att.iterations += rep.iterations;
                if rep.outcome != Outcome::Converged {
                    ok = false;
                    break;
                }
                z = rep.z.clone();
                if ck <= c {
                    last = Some((rep, method));
                    break;
                }
                ck = (ck / 2.0).max(c);
            }
            if let (true, Some((mut rep, method))) = (ok, last) {
                rep.iterations = 0;
                let obj = setup.objective(sg, &rep.z);
                att.record(
                    rep,
                    obj,
                    SolveMethod {
                        strategy: Strategy::PenaltyContinuation,
                        iteration: method,
                        start: i,
                    },
                );
            }
        }
        if att.best.is_some() {
            return Ok(());
        }
    }
    Ok(())
}

/// Continuation in the cost for the effort spline: solve with h = g (the cubic, in effort
/// variables) by the direct multistart, then blend h to the true induced metric
/// ([`EffortBlend`]) with adaptive steps.
fn effort_blend<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    att: &mut Attempts,
) -> Result<(), TransitionError> {
    let c = setup.c;
    let free = setup.opts.fixed_duration;
    let base = EffortBlend { inner: sg, s: 0.0 };
    let starts = ranked_starts(
        &base,
        SplineKind::Effort,
        &setup.x0,
        &setup.v0,
        setup.to,
        c,
        free,
        setup.opts.tf_starts,
        16,
        (0.05 * setup.to.period, 3.0 * setup.to.period),
    );
    for (i, st) in starts.iter().enumerate() {
        let Some(z0) = setup.shootable_start::<_, M>(&base, st.tf, st.t) else {
            continue;
        };
        att.tried += 1;
        let (rep, _) = setup.run_with::<_, M>(&base, c, free, &z0, false)?;
        att.iterations += rep.iterations;
        if rep.outcome != Outcome::Converged {
            continue;
        }
        let mut z = rep.z;
        let (mut s, mut ds) = (0.0_f64, 0.25);
        while ds > HOMOTOPY_MIN_STEP {
            let s_next = (s + ds).min(1.0);
            let hg = EffortBlend {
                inner: sg,
                s: s_next,
            };
            let (rep, method) = setup.run_with::<_, M>(&hg, c, free, &z, s_next >= 1.0)?;
            att.iterations += rep.iterations;
            if rep.outcome != Outcome::Converged {
                ds *= 0.5;
                continue;
            }
            z = rep.z.clone();
            s = s_next;
            ds *= 1.5;
            if s >= 1.0 {
                let mut rep = rep;
                rep.iterations = 0;
                let obj = setup.objective(sg, &rep.z);
                att.record(
                    rep,
                    obj,
                    SolveMethod {
                        strategy: Strategy::CostHomotopy,
                        iteration: method,
                        start: i,
                    },
                );
                return Ok(());
            }
        }
    }
    Ok(())
}

/// Continuation from the metric frozen at the start shape (s = 0, flat) to the true metric
/// (s = 1), adaptive steps in s, from each of the given starts. Stops at the first success when
/// `first_only`.
fn homotopy<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    starts: &[crate::shoot::guess::Start],
    range: core::ops::Range<usize>,
    first_only: bool,
    att: &mut Attempts,
) -> Result<(), TransitionError> {
    let c = setup.c;
    let free = setup.opts.fixed_duration;
    for (i, st) in starts
        .iter()
        .enumerate()
        .skip(range.start)
        .take(range.len())
    {
        let mut s: f64 = 0.0;
        let mut ds = 0.25;
        let hg = Homotopy {
            inner: sg,
            base: setup.x0,
            s: 0.0,
        };
        let Some(mut z) = setup.hermite_z(&hg, st.tf, st.t) else {
            continue;
        };
        att.tried += 1;
        let (rep, _) = setup.run_with::<_, M>(&hg, c, free, &z, false)?;
        att.iterations += rep.iterations;
        if rep.outcome != Outcome::Converged {
            continue;
        }
        z = rep.z;
        let mut final_rep = None;
        while ds > HOMOTOPY_MIN_STEP {
            let s_next = (s + ds).min(1.0);
            let hg = Homotopy {
                inner: sg,
                base: setup.x0,
                s: s_next,
            };
            let (rep, method) = setup.run_with::<_, M>(&hg, c, free, &z, s_next >= 1.0)?;
            att.iterations += rep.iterations;
            if rep.outcome == Outcome::Converged {
                z = rep.z.clone();
                s = s_next;
                ds *= 1.5;
                if s >= 1.0 {
                    final_rep = Some((rep, method));
                    break;
                }
            } else {
                ds *= 0.5;
            }
        }
        if let Some((mut rep, method)) = final_rep {
            rep.iterations = 0;
            let obj = setup.objective(sg, &rep.z);
            att.record(
                rep,
                obj,
                SolveMethod {
                    strategy: Strategy::MetricHomotopy,
                    iteration: method,
                    start: i,
                },
            );
            if first_only {
                return Ok(());
            }
        }
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn finish_spline<G: Geometry<N>, const N: usize>(
    geom: &G,
    sg: &Scaled<'_, G>,
    setup: &SplineSetup<'_, N>,
    from: &Gait<N>,
    t0: f64,
    mut att: Attempts,
    c_phys: f64,
    lambda: f64,
) -> Result<Transition, TransitionError> {
    let opts = setup.opts;
    let to = setup.to;
    let n_unknowns = 2 * N + 2;
    let _ = from;
    let (mut status, rep, method) = match att.best.take() {
        Some((_, rep, m)) => (Status::Converged, rep, Some(m)),
        None => {
            let rep = att.failed.take().unwrap_or(NewtonReport {
                z: vec![0.0; n_unknowns],
                residual: Vec::new(),
                norm: f64::INFINITY,
                iterations: 0,
                outcome: Outcome::IterationLimit,
            });
            (
                Status::NotConverged {
                    reason: failure_of(&rep.outcome),
                },
                rep,
                None,
            )
        }
    };
    let z = rep.z.clone();
    let sys = setup.system(sg, setup.c, opts.fixed_duration);
    let scale = lambda.powf(opts.cost.scale_power());
    let (tf, t_dur, p0, q0) = SplineSystem::<Scaled<'_, G>, N>::split(&z);
    let end = sys.end_report(&z);
    let mut states: Vec<(f64, cubic::State<f64, N>)> = Vec::new();
    let taus: Vec<f64> = (0..opts.samples)
        .map(|i| i as f64 / (opts.samples - 1) as f64)
        .collect();
    if t_dur > 0.0 {
        let _ = sys.shoot(t_dur, p0, q0, |st: &Step<'_, cubic::State<f64, N>>| {
            collect_samples(&taus, st, &mut states);
        });
    }
    let mut traj = Trajectory::default();
    let mut drift = 0.0_f64;
    let mut jet = GeometryJet::<f64, N>::default();
    let h0 = end.as_ref().map_or(f64::NAN, |e| e.h0);
    for (tau, y) in &states {
        if sg
            .eval(&y[0], Level::Effort.min(setup.kind_level()), &mut jet)
            .is_err()
        {
            continue;
        }
        let a = match setup.kind {
            SplineKind::Cubic => y[2],
            SplineKind::Effort => mat_vec(&jet.h_inv, &y[2]),
        };
        let h = match setup.kind {
            SplineKind::Cubic => cubic::hamiltonian(&jet, &y[1], &y[2], &y[3]),
            SplineKind::Effort => crate::problem::effort::hamiltonian(&jet, &y[1], &y[2], &y[3]),
        };
        drift = drift.max((h - h0).abs() / h0.abs().max(1.0));
        // F = M a with the physical metric M = λ g_scaled.
        let f: Vec<f64> = mat_vec(&jet.g, &a).iter().map(|x| x * lambda).collect();
        let rate = match setup.kind {
            SplineKind::Cubic => inner(&jet.g, &a, &a),
            SplineKind::Effort => crate::problem::pair(&y[2], &a),
        } * scale;
        traj.t.push(tau * t_dur);
        traj.r.push(row(&y[0]));
        traj.rdot.push(row(&y[1]));
        traj.acceleration.push(row(&a));
        traj.torque.push(f);
        traj.cost_rate.push(rate);
    }
    let (boundary, transv, cost) = match &end {
        Ok(e) => {
            let mut b: Vec<f64> = e.dx.to_vec();
            b.extend_from_slice(&e.dv);
            (
                b,
                [(2.0 * e.h0 + setup.c) * scale, 2.0 * e.tf_condition * scale],
                e.cost * scale,
            )
        }
        Err(_) => (vec![f64::NAN; 2 * N], [f64::NAN; 2], f64::NAN),
    };
    let boundary_error = boundary.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let (joints, torque_x, acc_x) = limit_flags(geom, &traj, opts);
    let maxabs = |rows: &Vec<Vec<f64>>| rows.iter().flatten().fold(0.0_f64, |m, x| m.max(x.abs()));
    if status == Status::Converged && opts.enforce_limits && (joints || torque_x || acc_x) {
        let what = if joints {
            "joint limits"
        } else if torque_x {
            "torque limit"
        } else {
            "acceleration limit"
        };
        status = Status::NotConverged {
            reason: FailureReason::ConstraintViolation { what: what.into() },
        };
    }
    Ok(Transition {
        status,
        cost_kind: opts.cost,
        formulation: opts.formulation,
        t0,
        t_f: wrap_phase(tf, to.period),
        t_f_unwrapped: tf,
        duration: t_dur,
        cost,
        time_penalty: c_phys,
        objective: cost + c_phys * t_dur,
        boundary_residual: boundary,
        boundary_error,
        transversality: transv,
        hamiltonian: h0 * scale,
        h_drift: drift,
        iterations: att.iterations,
        rhs_evals: setup.evals.get() + sys.rhs_evals(),
        starts_tried: att.tried,
        solutions_found: att.found,
        method,
        metric_scale: lambda,
        leaves_joint_limits: joints,
        exceeds_torque_limit: torque_x,
        exceeds_acceleration_limit: acc_x,
        max_torque: maxabs(&traj.torque),
        max_acceleration: maxabs(&traj.acceleration),
        unknowns: z,
        trajectory: traj,
    })
}

impl<const N: usize> SplineSetup<'_, N> {
    fn kind_level(&self) -> Level {
        match self.kind {
            SplineKind::Cubic => Level::Curvature,
            SplineKind::Effort => Level::Effort,
        }
    }
}

fn solve_paper<G: Geometry<N>, const N: usize, const M: usize>(
    geom: &G,
    from: &Gait<N>,
    t0: f64,
    to: &Gait<N>,
    opts: &TransitionOptions,
) -> Result<Transition, TransitionError> {
    use crate::shoot::paper::{minimize, PaperOptions};
    let Some(kind) = opts.cost.spline() else {
        return Err(TransitionError::InvalidOption {
            name: "cost",
            value: 0.0,
        });
    };
    // Start from the well-posed optimum (or its best attempt).
    let mut wp_opts = opts.clone();
    wp_opts.formulation = Formulation::WellPosed;
    wp_opts.samples = 2;
    let wp = solve_spline::<G, N, M>(geom, from, t0, to, &wp_opts)?;
    let (setup, sg, c_phys, lambda) = spline_setup(geom, kind, from, t0, to, opts)?;
    let sys = setup.system(&sg, setup.c, opts.fixed_duration);
    let scale = lambda.powf(opts.cost.scale_power());
    let mut lower = vec![f64::NEG_INFINITY; M];
    let mut upper = vec![f64::INFINITY; M];
    let (lo, hi) = match opts.fixed_duration {
        Some(t) => (t, t),
        None => (0.02 * to.period, MAX_DURATION_PERIODS * to.period),
    };
    lower[1] = lo;
    upper[1] = hi;
    let popts = PaperOptions {
        max_iterations: PAPER_ITERATIONS,
        f_tol: 1e-13,
        lower,
        upper,
    };
    let mut att = Attempts::new();
    att.tried = wp.starts_tried + 1;
    let mut z0 = wp.unknowns.clone();
    z0.resize(M, 0.0);
    match minimize::<_, N, M>(&sys, scale, &z0, &popts) {
        Ok(rep) => {
            let n = NewtonReport {
                z: rep.z,
                residual: Vec::new(),
                norm: 0.0,
                iterations: rep.iterations,
                outcome: Outcome::Converged,
            };
            let method = SolveMethod {
                strategy: Strategy::PaperPenalty,
                iteration: Method::Bfgs,
                start: 0,
            };
            att.record(n, Some(rep.objective), method);
        }
        Err(e) => {
            att.failed = Some(NewtonReport {
                z: z0,
                residual: Vec::new(),
                norm: f64::INFINITY,
                iterations: 0,
                outcome: Outcome::Eval(e),
            });
        }
    }
    let paper_objective = att.best.as_ref().map_or(f64::NAN, |b| b.0);
    setup
        .evals
        .set(setup.evals.get() + sys.rhs_evals() + wp.rhs_evals);
    let mut tr = finish_spline(geom, &sg, &setup, from, t0, att, c_phys, lambda)?;
    tr.objective = paper_objective;
    tr.iterations += wp.iterations;
    if tr.status == Status::Converged
        && (tr.boundary_error.is_nan() || tr.boundary_error >= PAPER_BOUNDARY_TOL)
    {
        tr.status = Status::NotConverged {
            reason: FailureReason::ConstraintViolation {
                what: format!(
                    "the paper formulation leaves a boundary error of {:e}",
                    tr.boundary_error
                ),
            },
        };
    }
    Ok(tr)
}

/// BFGS iterations of the paper formulation.
const PAPER_ITERATIONS: usize = 200;
/// The paper formulation counts as converged only below this boundary error.
const PAPER_BOUNDARY_TOL: f64 = 1e-6;
