//! Shooting: the square nonlinear systems of docs/splines.md §4.3, their exact Jacobians by forward-mode
//! dual numbers through the whole integration, and the globalized Newton / Levenberg–Marquardt
//! solver with multistart, a cubic-Hermite initial guess and continuation.
//!
//! * [`systems`]: the residual maps R(z) (generic over the scalar, so `Dual<M>` gives ∂R/∂z);
//! * [`newton`]: damped Newton with backtracking and Levenberg–Marquardt on nalgebra matrices;
//! * [`guess`]: cubic-Hermite initial data and the multistart grid in (t_f, T);
//! * [`paper`]: the paper's own (penalty) formulation, for reproduction;
//! * [`inexact`]: one system's rows with another's (cheaper) Jacobian;
//! * [`touch`]: the spline system with touch points on the joint limits;
//! * [`touch_multiple`]: the same shot over several segments per piece.

pub mod guess;
pub mod inexact;
pub mod multiple;
pub mod newton;
pub mod paper;
pub mod systems;
pub mod touch;
pub mod touch_multiple;

use crate::geometry::GeometryError;
use crate::ode::OdeError;

/// Why a shooting right-hand side refused to continue.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum RhsError {
    /// The geometry failed.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// A shape coordinate left the search box (the shot has run away).
    #[error("shape coordinate {coordinate} = {value} left the search box")]
    OutOfBox {
        /// Which coordinate.
        coordinate: usize,
        /// Its value.
        value: f64,
    },
}

/// How an integration failed, as plain data.
#[derive(Clone, Debug, PartialEq, serde::Serialize, thiserror::Error)]
pub enum IntegratorFailure {
    /// The geometry could not be evaluated at the shape reached at time `t` (rescaled τ).
    #[error("geometry failed at tau = {t}: {message}")]
    Geometry {
        /// Rescaled time τ ∈ [0, 1].
        t: f64,
        /// The geometry's error message.
        message: String,
    },
    /// The shape left the search box around the gaits (a run-away shot).
    #[error("shape coordinate {coordinate} = {value} left the search box at tau = {t}")]
    LeftSearchBox {
        /// Rescaled time.
        t: f64,
        /// Which coordinate.
        coordinate: usize,
        /// Its value.
        value: f64,
    },
    /// The step-size controller gave up.
    #[error("step size {h:e} too small at tau = {t}")]
    StepSizeTooSmall {
        /// Rescaled time.
        t: f64,
        /// The refused step.
        h: f64,
    },
    /// Too many steps.
    #[error("more than {max_steps} steps, stopped at tau = {t}")]
    TooManySteps {
        /// Rescaled time.
        t: f64,
        /// The limit.
        max_steps: usize,
    },
    /// The state became NaN or infinite.
    #[error("non-finite state at tau = {t}")]
    NonFinite {
        /// Rescaled time.
        t: f64,
    },
}

impl From<OdeError<RhsError>> for IntegratorFailure {
    fn from(e: OdeError<RhsError>) -> Self {
        match e {
            OdeError::Rhs {
                t,
                source: RhsError::Geometry(g),
            } => Self::Geometry {
                t,
                message: g.to_string(),
            },
            OdeError::Rhs {
                t,
                source: RhsError::OutOfBox { coordinate, value },
            } => Self::LeftSearchBox {
                t,
                coordinate,
                value,
            },
            OdeError::StepSizeTooSmall { t, h } => Self::StepSizeTooSmall { t, h },
            OdeError::TooManySteps { t, max_steps } => Self::TooManySteps { t, max_steps },
            OdeError::NonFinite { t } => Self::NonFinite { t },
        }
    }
}

/// Why one evaluation of a shooting residual failed.
#[derive(Clone, Debug, PartialEq, serde::Serialize, thiserror::Error)]
pub enum EvalError {
    /// The integration failed.
    #[error("integration failed: {0}")]
    Integrator(IntegratorFailure),
    /// The geometry failed at an end point (outside the integration).
    #[error("geometry failed at an end point: {message}")]
    Geometry {
        /// The geometry's error message.
        message: String,
    },
    /// The duration unknown is not positive.
    #[error("non-positive duration T = {duration}")]
    NonPositiveDuration {
        /// The offending value.
        duration: f64,
    },
    /// The duration unknown exceeds the allowed range.
    #[error("duration T = {duration} exceeds the limit {limit}")]
    DurationTooLong {
        /// The offending value.
        duration: f64,
        /// The limit.
        limit: f64,
    },
    /// The residual is not finite.
    #[error("non-finite residual")]
    NonFinite,
    /// A touch point's time is not inside (0, 1) after the previous one (`shoot::touch`).
    #[error("touch point {index} at tau = {time} is not after the previous one inside (0, 1)")]
    TouchOrder {
        /// Which touch (or the number of touches, for the end of the arc).
        index: usize,
        /// Its rescaled time.
        time: f64,
    },
}

impl From<OdeError<RhsError>> for EvalError {
    fn from(e: OdeError<RhsError>) -> Self {
        Self::Integrator(e.into())
    }
}

impl From<GeometryError> for EvalError {
    fn from(e: GeometryError) -> Self {
        Self::Geometry {
            message: e.to_string(),
        }
    }
}

/// A square system `R(z) = 0` evaluated by shooting, generic over the scalar so that dual
/// numbers give its exact Jacobian.
pub trait System {
    /// The number of unknowns (= residuals).
    fn dim(&self) -> usize;
    /// Write `R(z)` into `out` (both of length [`System::dim`]).
    ///
    /// # Errors
    /// [`EvalError`] when the integration or the geometry fails.
    fn residual<S: crate::Scalar>(&self, z: &[S], out: &mut [S]) -> Result<(), EvalError>;
    /// Right-hand-side evaluations so far (any scalar type).
    fn rhs_evals(&self) -> usize;
    /// `R(z)` and its exact Jacobian in `Dual<M>` chunks. The default differentiates the whole
    /// residual ([`newton::dense_jacobian`]); a system with block structure overrides it (the
    /// multiple shot differentiates each segment in its own unknowns only).
    ///
    /// # Errors
    /// [`EvalError`] from the residual.
    fn residual_and_jacobian<const M: usize>(
        &self,
        z: &[f64],
    ) -> Result<(nalgebra::DVector<f64>, nalgebra::DMatrix<f64>), EvalError>
    where
        Self: Sized,
    {
        newton::dense_jacobian::<Self, M>(self, z)
    }
}
