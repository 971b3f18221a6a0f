//! The tighter integration of a stalled spline polish, and the rule that picks the integration a
//! solution is reported on.
//!
//! The single shot at full tolerance integrates the whole arc from the initial costates, and a
//! long costate arc amplifies the integrator's error at its end: on the six-link perfect-fluid
//! torque transition from t₀ = P/3 (T ≈ 0.61 P) the polish at `rtol = 1e-11` stalls with
//! boundary residuals of 2·10⁻⁸, and at `1e-13` it converges to 6·10⁻¹⁰. A polish that stalls
//! is therefore repeated at [`fine_tolerances`] (`SplineSetup::run_with`), and the finish
//! describes each solution on the integration that [`verifying`] picks.

use super::report::FailureReason;
use super::spline::recomputed_norm;
use crate::ode::Tolerances;
use crate::shoot::System;

/// How much tighter than the options' tolerances a stalled polish integrates.
const FINE_FACTOR: f64 = 1e-2;

/// The tightest relative tolerance used: below it DOPRI5's extra steps add more rounding than
/// they remove.
const FINEST_RTOL: f64 = 1e-14;

/// Integration tolerances of a spline polish that stalled at `tight`: [`FINE_FACTOR`] times
/// them, no tighter than [`FINEST_RTOL`] relative.
pub(super) fn fine_tolerances(tight: &Tolerances) -> Tolerances {
    Tolerances {
        rtol: (tight.rtol * FINE_FACTOR).max(FINEST_RTOL),
        atol: (tight.atol * FINE_FACTOR).max(FINEST_RTOL * 1e-2),
        ..*tight
    }
}

/// The system a solution `z` is described on, and its residual there: `default` (the options'
/// tolerances) when `z` meets `tol` on it, else `fine` (the tighter tolerances of a stalled
/// polish) when `z` meets `tol` there, else `default` with its own residual. A solution is
/// reported on the integration that verifies it, and only there.
pub(super) fn verifying<'s, Sys: System>(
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
    use super::*;
    use crate::shoot::EvalError;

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

    #[test]
    fn fine_tolerances_are_a_hundred_times_tighter_down_to_the_floor() {
        let t = fine_tolerances(&Tolerances::default());
        assert_eq!((t.rtol, t.atol), (1e-11 * 1e-2, 1e-12 * 1e-2));
        assert_eq!(t.max_steps, Tolerances::default().max_steps);
        let t = fine_tolerances(&Tolerances::default().with_tolerances(1e-13, 1e-15));
        assert_eq!((t.rtol, t.atol), (1e-14, 1e-16));
    }
}
