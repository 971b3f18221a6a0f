//! Options of a transition solve: the cost, the formulation, tolerances, the search.

use super::*;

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
    /// How the free boundary data are searched.
    pub search: Search,
    /// Report the best local optimum that stays inside the system's joint limits (and say so
    /// when none does) instead of the best one.
    pub within_limits: bool,
    /// Deliberately wrong equations (tests only).
    #[doc(hidden)]
    pub flags: RhsFlags,
}

/// How the free boundary data `(t_f, T)` (geodesics: `t_f`) are searched.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Search {
    /// Map the value landscape of the direct (Ritz) approximation on a grid, then polish its
    /// best local minima by shooting (the default for the splines; geodesics use
    /// [`Search::Landscape`]'s scan of `L(t_f)`).
    Ritz(RitzOptions),
    /// Map the value landscape on a grid of shot fixed-end problems, then polish its best
    /// local minima.
    Landscape(LandscapeOptions),
    /// The legacy search: Hermite-guess multistart over `tf_starts` target phases, followed by
    /// continuation strategies. Kept for comparison.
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
            enforce_limits: false,
            continuation: true,
            search: Search::default(),
            within_limits: false,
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
    /// Set the search strategy.
    #[must_use]
    pub fn with_search(mut self, search: Search) -> Self {
        self.search = search;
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
