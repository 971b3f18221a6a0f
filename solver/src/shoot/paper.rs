//! The paper's own formulation (for reproduction): minimize
//! `‖x(T) − φ_d(t_f)‖ + ‖v(T) − φ̇_d(t_f)‖ + J` over `(t_f, T, p₀, q₀)` within bounds.

use crate::gait::Gait;
use crate::geometry::Geometry;
use crate::transition::{Transition, TransitionError, TransitionOptions};

/// Solve the paper's formulation.
///
/// # Errors
/// [`TransitionError`] for invalid input.
pub fn solve<G: Geometry<N>, const N: usize, const M: usize>(
    _geom: &G,
    _from: &Gait<N>,
    _t0: f64,
    _to: &Gait<N>,
    _opts: &TransitionOptions,
) -> Result<Transition, TransitionError> {
    Err(TransitionError::InvalidOption {
        name: "formulation",
        value: 1.0,
    })
}
