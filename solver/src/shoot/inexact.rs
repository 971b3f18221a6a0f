//! A system whose Jacobian comes from a second, cheaper discretization of the same residual:
//! the rows from one integration (for example the polish's full tolerances), the derivative
//! from another (the loose ones).
//!
//! Newton on it converges to the rows' own solution, at the rows' own tolerance: every
//! residual it judges below the switch and every residual it returns there is the rows'
//! system's. Only the step direction comes from the other system's Jacobian, so convergence is
//! linear, at a rate set by how far the two Jacobians differ. With
//! [`InexactJacobian::with_coarse_rows`] the rows themselves are the cheaper system's while the
//! residual is large (docs/solver.md §2, "The Jacobian's integration").

use super::newton::max_abs;
use super::{EvalError, System};
use crate::scalar::Scalar;
use core::cell::{Cell, RefCell};
use nalgebra::{DMatrix, DVector};

/// The rows of `rows` with the Jacobian of `derivative` (two systems of the same residual,
/// of the same dimension).
#[derive(Debug)]
pub struct InexactJacobian<'a, A, B> {
    rows: &'a A,
    derivative: &'a B,
    /// The residual's max-norm at or above which the rows are `derivative`'s own
    /// ([`Self::with_coarse_rows`]); 0 when they are always `rows`'.
    coarse_above: f64,
    /// Whether an `f64` residual has been below `coarse_above`: from then on every row is
    /// `rows`'.
    switched: Cell<bool>,
    /// The last `f64` residual `(z, rows)`: the Jacobian at an accepted trial point takes its
    /// rows from there instead of integrating them again.
    cache: RefCell<Option<(Vec<f64>, Vec<f64>)>>,
}

impl<'a, A: System, B: System> InexactJacobian<'a, A, B> {
    /// The residual of `rows` with the Jacobian of `derivative`; `None` when their dimensions
    /// differ.
    pub fn new(rows: &'a A, derivative: &'a B) -> Option<Self> {
        (rows.dim() == derivative.dim()).then(|| Self {
            rows,
            derivative,
            coarse_above: 0.0,
            switched: Cell::new(false),
            cache: RefCell::new(None),
        })
    }

    /// The same, with the rows of `derivative` too until an `f64` residual's max-norm is below
    /// `threshold`; that residual is then evaluated again on `rows`, and so is every later one.
    /// Newton thus never judges convergence below `threshold` on the cheaper rows.
    #[must_use]
    pub fn with_coarse_rows(mut self, threshold: f64) -> Self {
        self.coarse_above = threshold;
        self
    }

    /// Whether the rows are now `rows`' (always, without [`Self::with_coarse_rows`]).
    pub fn switched(&self) -> bool {
        self.coarse_above <= 0.0 || self.switched.get()
    }
}

impl<A: System, B: System> System for InexactJacobian<'_, A, B> {
    fn dim(&self) -> usize {
        self.rows.dim()
    }

    fn residual<S: Scalar>(&self, z: &[S], out: &mut [S]) -> Result<(), EvalError> {
        if !self.switched() {
            self.derivative.residual(z, out)?;
            let norm = max_abs(out.iter().map(|v| v.re()));
            // NaN stays on the coarse rows, as any norm at or above the threshold
            let below = norm.is_finite() && norm < self.coarse_above;
            if S::LANES != 0 || !below {
                if S::LANES == 0 {
                    self.remember(z, out);
                }
                return Ok(());
            }
            self.switched.set(true);
        }
        let result = self.rows.residual(z, out);
        if S::LANES == 0 {
            // a failed evaluation leaves no rows to reuse
            *self.cache.borrow_mut() = None;
            if result.is_ok() {
                self.remember(z, out);
            }
        }
        result
    }

    fn rhs_evals(&self) -> usize {
        self.rows.rhs_evals() + self.derivative.rhs_evals()
    }

    fn residual_and_jacobian<const M: usize>(
        &self,
        z: &[f64],
    ) -> Result<(DVector<f64>, DMatrix<f64>), EvalError> {
        let (_, jac) = self.derivative.residual_and_jacobian::<M>(z)?;
        let cached = self
            .cache
            .borrow_mut()
            .take()
            .filter(|(at, _)| at.as_slice() == z)
            .map(|(_, rows)| rows);
        let rows = match cached {
            Some(rows) => rows,
            None => {
                let mut out = vec![0.0; z.len()];
                self.residual(z, &mut out)?;
                out
            }
        };
        Ok((DVector::from_vec(rows), jac))
    }
}

impl<A, B> InexactJacobian<'_, A, B> {
    fn remember<S: Scalar>(&self, z: &[S], out: &[S]) {
        *self.cache.borrow_mut() = Some((
            z.iter().map(|v| v.re()).collect(),
            out.iter().map(|v| v.re()).collect(),
        ));
    }
}
