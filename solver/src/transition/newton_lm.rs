//! One square system solved from a start: Newton, then Levenberg–Marquardt where Newton fails.

use crate::shoot::newton::{self, DimensionMismatch, Method, NewtonOptions, NewtonReport, Outcome};
use crate::shoot::System;

/// Solve one system from `z0` with Newton then (if needed) LM.
pub(crate) fn newton_then_lm<Sys: System, const M: usize>(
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
