//! The recomputed residual of a reported solution, and the rule that picks the integration it
//! is reported on: the options' tolerances where it meets the residual tolerance there, else
//! the tighter ones of a stalled polish ([`crate::transition::tolerances`]).

use crate::shoot::newton::max_abs;
use crate::shoot::System;
use crate::transition::report::FailureReason;
use crate::transition::status::failure_of_eval;

/// The recomputed max-norm of the weighted residual of `sys` at `z`.
pub(crate) fn recomputed_norm<Sys: System>(sys: &Sys, z: &[f64]) -> Result<f64, FailureReason> {
    let mut r = vec![0.0; z.len()];
    sys.residual(z, &mut r).map_err(|e| failure_of_eval(&e))?;
    Ok(max_abs(r))
}

/// The system a solution `z` is described on, and its residual there: `default` (the options'
/// tolerances) when `z` meets `tol` on it, else `fine` (the tighter tolerances of a stalled
/// polish) when `z` meets `tol` there, else `default` with its own residual. A solution is
/// reported on the integration that verifies it, and only there.
pub(crate) fn verifying<'s, Sys: System>(
    [default, fine]: &'s [Sys; 2],
    z: &[f64],
    tol: f64,
) -> (&'s Sys, Result<f64, FailureReason>) {
    let norm = recomputed_norm(default, z);
    if matches!(norm, Ok(n) if n < tol) {
        return (default, norm);
    }
    match recomputed_norm(fine, z) {
        Ok(n) if n < tol => (fine, Ok(n)),
        _ => (default, norm),
    }
}

#[cfg(test)]
mod tests {
    use super::verifying;
    use crate::shoot::{EvalError, System};

    /// A one-unknown system whose residual is `z − 1` plus a fixed error, like an integration
    /// of a given accuracy.
    struct Noisy(f64);

    impl System for Noisy {
        fn dim(&self) -> usize {
            1
        }
        fn residual<S: crate::Scalar>(&self, z: &[S], out: &mut [S]) -> Result<(), EvalError> {
            out[0] = z[0] - S::from_f64(1.0) + S::from_f64(self.0);
            Ok(())
        }
        fn rhs_evals(&self) -> usize {
            0
        }
    }

    #[test]
    fn a_solution_is_reported_on_the_integration_that_verifies_it() {
        let tol = 1e-9;
        // both verify: the options' own integration
        let (s, n) = verifying(&[Noisy(1e-12), Noisy(1e-14)], &[1.0], tol);
        assert_eq!((s.0, n), (1e-12, Ok(1e-12)));
        // only the finer one verifies
        let (s, n) = verifying(&[Noisy(2e-8), Noisy(6e-10)], &[1.0], tol);
        assert_eq!((s.0, n), (6e-10, Ok(6e-10)));
        // neither: the options' integration and its residual, which the status then rejects
        let (s, n) = verifying(&[Noisy(2e-8), Noisy(3e-9)], &[1.0], tol);
        assert_eq!((s.0, n), (2e-8, Ok(2e-8)));
        // a non-finite residual verifies nowhere
        let (s, n) = verifying(&[Noisy(f64::NAN), Noisy(f64::NAN)], &[1.0], tol);
        assert!(s.0.is_nan() && n.is_ok_and(f64::is_nan));
    }
}
