//! Options of a transition solve: the cost, the formulation, tolerances, the search and the
//! settings of its global phases, and the bounds of the sizes a solve accepts.

use crate::ode::Tolerances;
use crate::problem::RhsFlags;
use crate::shoot::systems::SplineKind;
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

    /// The spline kind whose equations and cost rate belong to this cost (`None`: the path
    /// length's geodesic).
    pub fn spline(self) -> Option<SplineKind> {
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
    /// `min J + cT` by its square transversality system (docs/splines.md §4.3).
    WellPosed,
    /// The paper's `min ‖Δx‖ + ‖Δv‖ + J` within bounds.
    Paper,
}

/// Options of [`solve_transition`](crate::transition::solve_transition), built with `with_*`
/// methods.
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
    /// Flag (and, with `enforce_limits`, reject) solutions whose max |torque component| exceeds
    /// this; with `constrained` and the torque cost, also a constraint |Fᵢ| ≤ limit of the
    /// constrained problem (docs/splines.md §6.1).
    pub torque_limit: Option<f64>,
    /// Flag solutions whose max |covariant acceleration component| exceeds this.
    pub acceleration_limit: Option<f64>,
    /// With `constrained` and the acceleration cost: a bound on the covariant acceleration's
    /// metric norm, |a|_g ≤ limit (the square root of the cost rate g(a, a)), a constraint of
    /// the constrained problem (docs/splines.md §6.2).
    pub acceleration_norm_limit: Option<f64>,
    /// Treat a limit violation as
    /// [`FailureReason::ConstraintViolation`](crate::transition::FailureReason::ConstraintViolation).
    pub enforce_limits: bool,
    /// Run the continuation fallbacks when no direct start converges.
    pub continuation: bool,
    /// How the free boundary data are searched.
    pub search: Search,
    /// Report the best local optimum that stays inside the system's joint limits (and say so
    /// when none does) instead of the best one.
    pub within_limits: bool,
    /// Also solve the constrained problem: the best transition whose path stays inside the
    /// joint limits at all times, reported in
    /// [`Transition::constrained`](crate::transition::Transition::constrained) (spline costs;
    /// docs/splines.md §6).
    pub constrained: bool,
    /// Joint limits `[lo, hi]` per joint that replace the system's own (one per shape
    /// coordinate), for every limit check and the constrained problem.
    pub joint_limits: Option<Vec<[f64; 2]>>,
    /// Deliberately wrong equations (tests only).
    #[doc(hidden)]
    pub flags: RhsFlags,
}

/// How the free boundary data `(t_f, T)` (geodesics: `t_f`) are searched.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Search {
    /// The default: map the value landscape of the direct (Ritz) approximation on a grid,
    /// refine its best local minima, then polish them by shooting (geodesics: the direct scan
    /// of `L(t_f)` on the columns of the default [`LandscapeOptions`]). When nothing polishes,
    /// the legacy shot landscape and multistart run as fallbacks, within
    /// [`RitzOptions::fallback_rhs_budget`].
    Ritz(RitzOptions),
    /// Legacy: map the value landscape on a grid of shot fixed-end problems (geodesics: the
    /// shot scan of `L(t_f)`), then polish its best local minima, with basin hops along t_f.
    /// Kept for comparison (`--search landscape`) and as the first fallback of [`Search::Ritz`].
    Landscape(LandscapeOptions),
    /// Legacy: Hermite-guess multistart over `tf_starts` target phases, followed by
    /// continuation strategies. Kept for comparison (`--search multistart`) and as the last
    /// fallback of the other searches.
    Multistart,
}

impl Default for Search {
    fn default() -> Self {
        Self::Ritz(RitzOptions::default())
    }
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
            acceleration_norm_limit: None,
            enforce_limits: false,
            continuation: true,
            search: Search::default(),
            within_limits: false,
            constrained: false,
            joint_limits: None,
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
    /// Bound the covariant acceleration's metric norm ([`Self::acceleration_norm_limit`]).
    #[must_use]
    pub fn with_acceleration_norm_limit(mut self, limit: f64) -> Self {
        self.acceleration_norm_limit = Some(limit);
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
    /// Set the search strategy.
    #[must_use]
    pub fn with_search(mut self, search: Search) -> Self {
        self.search = search;
        self
    }
    /// Also solve the constrained problem ([`Self::constrained`]).
    #[must_use]
    pub fn with_constrained(mut self, yes: bool) -> Self {
        self.constrained = yes;
        self
    }
    /// Replace the system's joint limits (one `[lo, hi]` per shape coordinate).
    #[must_use]
    pub fn with_joint_limits(mut self, limits: Vec<[f64; 2]>) -> Self {
        self.joint_limits = Some(limits);
        self
    }
    /// Report the best optimum inside the joint limits.
    #[must_use]
    pub fn with_within_limits(mut self, yes: bool) -> Self {
        self.within_limits = yes;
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

/// Settings of the default global phase ([`Search::Ritz`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RitzOptions {
    /// Target-phase columns over one period of the target gait.
    pub tf_points: usize,
    /// Shortest duration, in target periods.
    pub t_min: f64,
    /// Largest duration step between rows, in target periods (rows are geometric, ratio 1.5,
    /// while that is finer).
    pub t_step: f64,
    /// Longest duration, in target periods (rows stop earlier once `c T` exceeds the best value).
    pub t_max: f64,
    /// Bubble modes of the curve family at the shortest durations (polynomial degree
    /// `modes + 3`).
    pub modes: usize,
    /// Modes added per target period of duration: a row of duration `T` uses
    /// `modes + ⌈modes_per_period · T / P⌉` modes, on `2 (modes + 1)` Gauss–Legendre nodes.
    pub modes_per_period: f64,
    /// A node's Gauss–Newton iteration stops once a step lowers its cost by less than this,
    /// relatively.
    pub node_tolerance: f64,
    /// How many of the best local minima are polished.
    pub polish: usize,
    /// Right-hand-side evaluations that the fallback searches (the shot landscape, then the
    /// multistart and its continuations) may spend when no direct candidate polishes. Past it
    /// no further shot is started, and a transition that found nothing reports
    /// [`crate::transition::FailureReason::BudgetExhausted`].
    pub fallback_rhs_budget: usize,
    /// Use two threads: for the two halves of each grid row (`grid::sweep`), and for two of the
    /// grid's minima at a time as they are refined and polished (`pair.rs`). Every piece is the
    /// same with or without it and is combined in the same order, so it changes the wall time
    /// and nothing else.
    pub parallel: bool,
    /// Resolve the rows whose basins are narrower than the columns (docs/solver.md, "The short rows"):
    /// on by default; off leaves the uniform grid alone (for comparison).
    pub short_rows: bool,
}

/// The default [`RitzOptions::fallback_rhs_budget`]: about eight times the most that a direct
/// search and its polish spent on any of the demo's transitions at three to five links
/// (260 000, a five-link acceleration transition), and enough for the fallbacks to find the
/// acceleration transition of `solver/tests/integration/shoot_budget.rs` (half of it is
/// not). At six links, where a right-hand side in the splines' dual width costs about 0.1 ms,
/// the fallbacks then give up after a few minutes instead of running on for tens of minutes.
pub const FALLBACK_RHS_BUDGET: usize = 2_000_000;

impl Default for RitzOptions {
    /// 48 columns, rows from 0.02 P (geometric, ratio 1.5) up to steps of 0.1 P and 2 P,
    /// 4 + 8 T / P modes, node tolerance 1e-5, 6 minima polished, a fallback budget of
    /// [`FALLBACK_RHS_BUDGET`] right-hand sides, two threads, the short rows resolved. See `docs/solver.md` for how they were chosen.
    fn default() -> Self {
        Self {
            tf_points: 48,
            t_min: 0.02,
            t_step: 0.1,
            t_max: 2.0,
            modes: 4,
            modes_per_period: 8.0,
            node_tolerance: 1e-5,
            polish: 6,
            fallback_rhs_budget: FALLBACK_RHS_BUDGET,
            parallel: true,
            short_rows: true,
        }
    }
}

/// Settings of the legacy shot landscape ([`Search::Landscape`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LandscapeOptions {
    /// Target-phase columns over one period of the target gait.
    pub tf_points: usize,
    /// Shortest duration, in target periods.
    pub t_min: f64,
    /// Duration step between rows, in target periods.
    pub t_step: f64,
    /// Longest duration, in target periods (rows stop earlier once `c T` exceeds the best value).
    pub t_max: f64,
    /// How many of the best local minima are polished.
    pub polish: usize,
}

impl Default for LandscapeOptions {
    /// 48 columns (Δt_f = P/48 ≈ 0.021 P); rows from 0.02 P, geometric (ratio 1.5) up to
    /// 0.16 P, then in steps of 0.08 P up to 3 P; six minima polished. See `docs/solver.md` for how the grid was chosen.
    fn default() -> Self {
        Self {
            tf_points: 48,
            t_min: 0.02,
            t_step: 0.08,
            t_max: 3.0,
            polish: 6,
        }
    }
}

/// Most trajectory samples a solve accepts ([`TransitionOptions::samples`]): each holds six
/// vectors, and far fewer already resolve any transition.
pub const MAX_SAMPLES: usize = 100_000;
/// Most target-phase starts a solve accepts ([`TransitionOptions::tf_starts`]).
pub const MAX_TF_STARTS: usize = 10_000;
