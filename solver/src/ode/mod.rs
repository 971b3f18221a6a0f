//! Allocation-free adaptive integration of fixed-size ODE systems.
//!
//! [`integrate`] is the Dormand–Prince 5(4) pair (Hairer, Nørsett & Wanner, *Solving Ordinary
//! Differential Equations I*, §II.5 and the `DOPRI5` code) with
//! - first-same-as-last stages (6 new right-hand-side evaluations per accepted step),
//! - Hairer's PI ("Lund-stabilized") step-size controller,
//! - dense output by Dormand–Prince's 4th-order continuous extension ([`Step::interpolate`]),
//! - forward (`t1 > t0`) and backward (`t1 < t0`) integration.
//!
//! The state is any [`OdeVector`]: a `Copy` array such as `[[S; N]; B]` (B blocks of N, e.g.
//! position, velocity, two costates and a quadrature block). Nothing is allocated: all stages
//! live on the stack.

mod dopri5;
mod vector;

pub use dopri5::{integrate, Step};
pub use vector::OdeVector;

/// Error tolerances and step limits for [`integrate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// The first step size (magnitude); `None` picks one by Hairer's `HINIT` heuristic
    /// (one extra right-hand-side evaluation).
    pub h_init: Option<f64>,
    /// The smallest step size (magnitude) allowed before [`OdeError::StepSizeTooSmall`]; steps
    /// below `10 · ε · |t|` are always refused.
    pub h_min: f64,
    /// The largest number of attempted (accepted + rejected) steps.
    pub max_steps: usize,
}

impl Default for Tolerances {
    /// `rtol = 1e-11`, `atol = 1e-12`, automatic first step, `h_min = 0`, `max_steps = 100_000`.
    fn default() -> Self {
        Self {
            rtol: 1e-11,
            atol: 1e-12,
            h_init: None,
            h_min: 0.0,
            max_steps: 100_000,
        }
    }
}

impl Tolerances {
    /// The same with `rtol` and `atol` replaced.
    #[must_use]
    pub fn with_tolerances(mut self, rtol: f64, atol: f64) -> Self {
        self.rtol = rtol;
        self.atol = atol;
        self
    }
}

/// Work counters of one integration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct OdeStats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (error too large or a non-finite trial).
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub rhs_evals: usize,
}

/// Why an integration stopped early. `E` is the right-hand side's own error type.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OdeError<E> {
    /// The right-hand side returned an error at time `t`.
    #[error("right-hand side failed at t = {t}: {source}")]
    Rhs {
        /// Where the right-hand side was evaluated.
        t: f64,
        /// Its error.
        source: E,
    },
    /// The controller asked for a step smaller than allowed.
    #[error("step size {h:e} too small at t = {t}")]
    StepSizeTooSmall {
        /// Where the integration stopped.
        t: f64,
        /// The refused step size (signed).
        h: f64,
    },
    /// More than `max_steps` attempted steps.
    #[error("more than {max_steps} steps needed, stopped at t = {t}")]
    TooManySteps {
        /// Where the integration stopped.
        t: f64,
        /// The limit.
        max_steps: usize,
    },
    /// The state or its derivative became NaN or infinite and shrinking the step did not help.
    #[error("non-finite state or derivative at t = {t}")]
    NonFinite {
        /// Where the integration stopped.
        t: f64,
    },
}
