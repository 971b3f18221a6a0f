//! Globalized Newton iterations for square shooting systems, with exact Jacobians.
//!
//! The Jacobian is exact, by chunked forward mode: the residual is evaluated through the whole
//! integration in `Dual<M>`, one derivative lane per unknown of a chunk of `M` unknowns, so a
//! system of `n` unknowns costs `⌈n / M⌉` dual evaluations. `M = n` (one chunk) is fastest; a
//! smaller fixed `M` lets a large geometry be compiled for a single dual type whatever the
//! number of unknowns (the idea of ForwardDiff's chunk size). Trial points are evaluated in
//! `f64`.
//!
//! * [`Method::Newton`]: full Newton step (LU), backtracking (halving) on ½‖R‖² with the Armijo
//!   condition;
//! * [`Method::LevenbergMarquardt`]: (JᵀJ + μ diag(JᵀJ)) δ = −JᵀR with Nielsen's update of μ; as
//!   μ → 0 near the solution it becomes Newton's method and converges quadratically.
//!
//! Both cap each step component by [`NewtonOptions::max_step`] (scaled down as a whole) and keep
//! the duration unknown positive by [`NewtonOptions::positive`].

use super::{EvalError, System};
use crate::dual::Dual;
use nalgebra::{DMatrix, DVector};

/// The iteration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Method {
    /// Damped Newton with backtracking.
    Newton,
    /// Levenberg–Marquardt.
    LevenbergMarquardt,
    /// Projected BFGS on the paper's penalty objective ([`crate::shoot::paper`]); treated as
    /// [`Method::Newton`] by [`solve`].
    Bfgs,
}

/// Settings of one Newton / LM solve.
#[derive(Clone, Debug, PartialEq)]
pub struct NewtonOptions {
    /// Which iteration.
    pub method: Method,
    /// Converged when the max-norm of the (weighted) residual is below this.
    pub tol: f64,
    /// Jacobian evaluations allowed.
    pub max_iterations: usize,
    /// Per-unknown step caps (`f64::INFINITY` for none); empty for none.
    pub max_step: Vec<f64>,
    /// Unknowns that must stay positive: a step may shrink each by at most 70 %.
    pub positive: Vec<usize>,
    /// Stop as [`Outcome::Stalled`] when the residual's max-norm at a Jacobian is above half
    /// its value this many Jacobians earlier (`None`: never). Newton from a start inside its
    /// basin at least halves the residual over a few steps; one that does not is wandering.
    pub stall_window: Option<usize>,
    /// Stop as [`Outcome::LineSearchFailed`] when the first Newton step is not accepted at full
    /// length ([`Method::Newton`] only). From a start inside Newton's region of local
    /// convergence the full step decreases the residual; a caller that can make the problem
    /// better conditioned (a multiple shot on more segments) does that instead of damping.
    pub full_first_step: bool,
}

impl NewtonOptions {
    /// Defaults: tolerance 1e-10, 60 iterations, no caps, no stall test.
    pub fn new(method: Method) -> Self {
        Self {
            method,
            tol: 1e-10,
            max_iterations: 60,
            max_step: Vec::new(),
            positive: Vec::new(),
            stall_window: None,
            full_first_step: false,
        }
    }
}

/// Why an iteration stopped.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub enum Outcome {
    /// The residual is below the tolerance.
    Converged,
    /// The iteration limit was reached.
    IterationLimit,
    /// The Jacobian could not be factorized.
    SingularJacobian,
    /// No step along the search direction reduced the residual.
    LineSearchFailed,
    /// The residual did not halve over [`NewtonOptions::stall_window`] iterations.
    Stalled {
        /// The window.
        window: usize,
    },
    /// The residual could not be evaluated at the current point.
    Eval(EvalError),
    /// Not started: the caller's budget of right-hand-side evaluations was spent.
    BudgetExhausted {
        /// The budget.
        budget: usize,
    },
}

/// The result of one solve.
#[derive(Clone, Debug, PartialEq)]
pub struct NewtonReport {
    /// The final point.
    pub z: Vec<f64>,
    /// The weighted residual there (empty if it could not be evaluated).
    pub residual: Vec<f64>,
    /// Its max-norm.
    pub norm: f64,
    /// Jacobian evaluations.
    pub iterations: usize,
    /// Why it stopped.
    pub outcome: Outcome,
}

/// The dual width is zero, or the start point does not have the system's dimension.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error, serde::Serialize)]
#[error("dual width M = {m} or start point does not fit the {unknowns} unknowns of the system")]
pub struct DimensionMismatch {
    /// The const generic M (derivative lanes per Jacobian chunk).
    pub m: usize,
    /// The system's dimension.
    pub unknowns: usize,
}

/// Seed `zd` with `z`, the unknowns `first .. first + M` as the `M` derivative lanes.
fn seed_chunk<const M: usize>(zd: &mut [Dual<M>], z: &[f64], first: usize) {
    for (k, (d, &x)) in zd.iter_mut().zip(z).enumerate() {
        *d = match k.checked_sub(first) {
            Some(lane) if lane < M => Dual::variable(x, lane),
            _ => Dual::constant(x),
        };
    }
}

/// Value and exact Jacobian at `z` of a function with `rows` outputs, by chunked forward mode:
/// `f` is evaluated in `Dual<M>` once per chunk of `M` unknowns (`⌈n / M⌉` evaluations for `n`
/// unknowns), each giving `M` columns. The value is the real part of the first chunk's.
pub(crate) fn chunked<const M: usize, E>(
    z: &[f64],
    rows: usize,
    mut f: impl FnMut(&[Dual<M>], &mut [Dual<M>]) -> Result<(), E>,
) -> Result<(DVector<f64>, DMatrix<f64>), E> {
    let n = z.len();
    let mut zd = vec![Dual::<M>::constant(0.0); n];
    let mut out = vec![Dual::<M>::constant(0.0); rows];
    let mut value = DVector::zeros(rows);
    let mut j = DMatrix::zeros(rows, n);
    for first in (0..n).step_by(M.max(1)) {
        seed_chunk(&mut zd, z, first);
        f(&zd, &mut out)?;
        if first == 0 {
            value = DVector::from_iterator(rows, out.iter().map(|d| d.re));
        }
        for (i, o) in out.iter().enumerate() {
            for (lane, &d) in o.du.iter().enumerate().take(n - first) {
                j[(i, first + lane)] = d;
            }
        }
    }
    Ok((value, j))
}

/// Residual and exact Jacobian at `z`, by chunked forward mode: `⌈n / M⌉`
/// evaluations of the residual in `Dual<M>` for `n` unknowns.
///
/// # Errors
/// [`EvalError`] from the residual, [`EvalError::NonFinite`] for a non-finite Jacobian.
pub fn jacobian<Sys: System, const M: usize>(
    sys: &Sys,
    z: &[f64],
) -> Result<(DVector<f64>, DMatrix<f64>), EvalError> {
    let (r, j) = sys.residual_and_jacobian::<M>(z)?;
    if r.iter().chain(j.iter()).any(|x| !x.is_finite()) {
        return Err(EvalError::NonFinite);
    }
    Ok((r, j))
}

/// Residual and Jacobian of the whole residual by chunked forward mode (the default of
/// [`System::residual_and_jacobian`]).
///
/// # Errors
/// [`EvalError`] from the residual.
pub fn dense_jacobian<Sys: System, const M: usize>(
    sys: &Sys,
    z: &[f64],
) -> Result<(DVector<f64>, DMatrix<f64>), EvalError> {
    chunked::<M, _>(z, z.len(), |zd, out| sys.residual(zd, out))
}

/// Value and exact gradient of a scalar function of `z`, by chunked forward mode as
/// [`jacobian`].
///
/// # Errors
/// Whatever `f` returns.
pub fn gradient<const M: usize, E>(
    z: &[f64],
    mut f: impl FnMut(&[Dual<M>]) -> Result<Dual<M>, E>,
) -> Result<(f64, DVector<f64>), E> {
    let (v, j) = chunked::<M, _>(z, 1, |zd, out| {
        out[0] = f(zd)?;
        Ok(())
    })?;
    Ok((v[0], j.row(0).transpose()))
}

fn residual_f64<Sys: System>(sys: &Sys, z: &[f64]) -> Result<DVector<f64>, EvalError> {
    let mut out = vec![0.0; z.len()];
    sys.residual(z, &mut out)?;
    Ok(DVector::from_vec(out))
}

/// Scale `step` so that it respects the caps and keeps the positive unknowns positive.
fn limit_step(step: &mut DVector<f64>, z: &[f64], opts: &NewtonOptions) {
    let mut factor: f64 = 1.0;
    for (k, &cap) in opts.max_step.iter().enumerate() {
        if k < step.len() && cap.is_finite() && cap > 0.0 && step[k].abs() > cap {
            factor = factor.min(cap / step[k].abs());
        }
    }
    for &k in &opts.positive {
        if k < step.len() && step[k] < 0.0 && z[k] > 0.0 {
            let most = 0.7 * z[k];
            if -step[k] > most {
                factor = factor.min(most / -step[k]);
            }
        }
    }
    if factor < 1.0 {
        *step *= factor;
    }
}

fn max_norm(r: &DVector<f64>) -> f64 {
    max_abs(r.iter().copied())
}

/// The largest magnitude, `NaN` if any entry is `NaN` (`f64::max` alone would skip it and let
/// an unevaluated residual pass for zero); 0 for no entries.
pub fn max_abs(xs: impl IntoIterator<Item = f64>) -> f64 {
    xs.into_iter().fold(0.0_f64, |m, x| {
        if m.is_nan() || x.is_nan() {
            f64::NAN
        } else {
            m.max(x.abs())
        }
    })
}

/// Solve `sys(z) = 0` from `z0`. The residual is checked before each Jacobian is computed
/// (at the start and at each accepted step), so a converged point costs no Jacobian.
///
/// # Errors
/// [`DimensionMismatch`] when `M != sys.dim()` or `z0.len() != sys.dim()`.
pub fn solve<Sys: System, const M: usize>(
    sys: &Sys,
    z0: &[f64],
    opts: &NewtonOptions,
) -> Result<NewtonReport, DimensionMismatch> {
    if M == 0 || z0.len() != sys.dim() {
        return Err(DimensionMismatch {
            m: M,
            unknowns: sys.dim(),
        });
    }
    let mut z = z0.to_vec();
    let mut mu = 0.0_f64;
    let mut nu = 2.0_f64;
    let mut iterations = 0;
    // the residual's norm at each Jacobian so far, for the stall test
    let mut history: Vec<f64> = Vec::new();
    let finish = |z: Vec<f64>, r: &DVector<f64>, iterations, outcome| NewtonReport {
        norm: max_norm(r),
        residual: r.iter().copied().collect(),
        z,
        iterations,
        outcome,
    };
    // The residual at `z` when it is known without a Jacobian (at the start, and from the
    // accepted trial of a line search): a converged point costs no Jacobian.
    // a point where the residual cannot be evaluated: no residual, infinite norm
    let unevaluated = |z: Vec<f64>, iterations, e| NewtonReport {
        z,
        residual: Vec::new(),
        norm: f64::INFINITY,
        iterations,
        outcome: Outcome::Eval(e),
    };
    let mut known = match residual_f64(sys, &z) {
        Ok(r) => Some(r),
        Err(e) => return Ok(unevaluated(z, iterations, e)),
    };
    loop {
        if let Some(r) = known.take() {
            if max_norm(&r) < opts.tol {
                return Ok(finish(z, &r, iterations, Outcome::Converged));
            }
            if iterations >= opts.max_iterations {
                return Ok(finish(z, &r, iterations, Outcome::IterationLimit));
            }
            if let Some(window) = stalled(&history, max_norm(&r), opts.stall_window) {
                return Ok(finish(z, &r, iterations, Outcome::Stalled { window }));
            }
        }
        let (mut r, j) = match jacobian::<Sys, M>(sys, &z) {
            Ok(rj) => rj,
            Err(e) => return Ok(unevaluated(z, iterations, e)),
        };
        if max_norm(&r) < opts.tol {
            // converged only on the `f64` residual, the one a caller recomputes: the dual
            // evaluation's values can differ from it in the last bits. Where they do, the step
            // is taken on the `f64` residual.
            match residual_f64(sys, &z) {
                Ok(rf) if max_norm(&rf) < opts.tol => {
                    return Ok(finish(z, &rf, iterations, Outcome::Converged));
                }
                Ok(rf) => r = rf,
                Err(e) => return Ok(unevaluated(z, iterations, e)),
            }
        }
        if iterations >= opts.max_iterations {
            return Ok(finish(z, &r, iterations, Outcome::IterationLimit));
        }
        history.push(max_norm(&r));
        iterations += 1;
        let f0 = r.norm_squared();
        match opts.method {
            Method::Newton | Method::Bfgs => {
                let Some(mut step) = j.clone().lu().solve(&(-&r)) else {
                    return Ok(finish(z, &r, iterations, Outcome::SingularJacobian));
                };
                if step.iter().any(|x| !x.is_finite()) {
                    return Ok(finish(z, &r, iterations, Outcome::SingularJacobian));
                }
                limit_step(&mut step, &z, opts);
                let mut alpha = 1.0;
                let mut accepted = false;
                let trials = if opts.full_first_step && iterations == 1 {
                    1
                } else {
                    12
                };
                for _ in 0..trials {
                    let trial: Vec<f64> = z
                        .iter()
                        .zip(step.iter())
                        .map(|(a, b)| a + alpha * b)
                        .collect();
                    if let Ok(rt) = residual_f64(sys, &trial) {
                        if rt.norm_squared() <= (1.0 - 1e-4 * alpha) * f0 {
                            z = trial;
                            known = Some(rt);
                            accepted = true;
                            break;
                        }
                    }
                    alpha *= 0.5;
                }
                if !accepted {
                    return Ok(finish(z, &r, iterations, Outcome::LineSearchFailed));
                }
            }
            Method::LevenbergMarquardt => {
                let jt = j.transpose();
                let jtj = &jt * &j;
                let g = &jt * &r;
                let dmax = jtj.diagonal().iter().fold(0.0_f64, |m, x| m.max(*x));
                if mu == 0.0 {
                    mu = 1e-3;
                }
                let mut accepted = false;
                for _ in 0..30 {
                    let mut a = jtj.clone();
                    for k in 0..a.nrows() {
                        a[(k, k)] += mu * jtj[(k, k)].max(1e-12 * dmax.max(1e-300));
                    }
                    let Some(mut step) = a.cholesky().map(|c| c.solve(&(-&g))) else {
                        mu *= nu;
                        nu *= 2.0;
                        continue;
                    };
                    limit_step(&mut step, &z, opts);
                    let predicted = f0 - (&r + &j * &step).norm_squared();
                    let trial: Vec<f64> = z.iter().zip(step.iter()).map(|(a, b)| a + b).collect();
                    let (rho, rt) = match residual_f64(sys, &trial) {
                        Ok(rt) if predicted > 0.0 => {
                            ((f0 - rt.norm_squared()) / predicted, Some(rt))
                        }
                        _ => (-1.0, None),
                    };
                    if rho > 0.0 {
                        z = trial;
                        known = rt;
                        mu *= (1.0_f64 / 3.0).max(1.0 - (2.0 * rho - 1.0).powi(3));
                        mu = mu.max(1e-12);
                        nu = 2.0;
                        accepted = true;
                        break;
                    }
                    mu *= nu;
                    nu *= 2.0;
                    if !mu.is_finite() {
                        break;
                    }
                }
                if !accepted {
                    return Ok(finish(z, &r, iterations, Outcome::LineSearchFailed));
                }
            }
        }
    }
}

/// The stall test of [`NewtonOptions::stall_window`]: `Some(window)` when `norm`, the
/// residual's max-norm at the current point, is above half the norm at the Jacobian `window`
/// iterations back (`history` holds the norms at every Jacobian so far, oldest first).
fn stalled(history: &[f64], norm: f64, window: Option<usize>) -> Option<usize> {
    let w = window.filter(|&w| w > 0)?;
    let back = *history.get(history.len().checked_sub(w)?)?;
    // a NaN norm is not progress either
    (norm.is_nan() || norm > 0.5 * back).then_some(w)
}

#[cfg(test)]
mod tests {
    use super::{max_abs, solve, stalled, Method, NewtonOptions, Outcome};
    use crate::scalar::Scalar;
    use crate::shoot::{EvalError, System};

    /// R(z) = z − 1, plus `offset` in `f64` only: a residual whose dual evaluation's values
    /// differ from the `f64` one (as a Jacobian of another integration's may).
    struct DualDiffers {
        offset: f64,
    }

    impl System for DualDiffers {
        fn dim(&self) -> usize {
            1
        }
        fn residual<S: Scalar>(&self, z: &[S], out: &mut [S]) -> Result<(), EvalError> {
            let extra = if S::LANES == 0 { self.offset } else { 0.0 };
            out[0] = z[0].add_f64(extra - 1.0);
            Ok(())
        }
        fn rhs_evals(&self) -> usize {
            0
        }
    }

    /// Convergence is decided on the `f64` residual: a point where only the dual evaluation is
    /// below the tolerance is not reported converged, and the step from it is the `f64`
    /// residual's.
    #[test]
    fn convergence_is_judged_on_the_f64_residual() {
        let o = NewtonOptions::new(Method::Newton);
        // at z = 1 the dual residual is 0 and the f64 one 3e-10: not converged there, the step
        // is taken on the f64 residual and lands on its root
        let rep = solve::<_, 1>(&DualDiffers { offset: 3e-10 }, &[1.0], &o).unwrap();
        assert_eq!(rep.outcome, Outcome::Converged, "{rep:?}");
        assert!((rep.z[0] - (1.0 - 3e-10)).abs() < 1e-15, "{rep:?}");
        assert!(rep.norm < 1e-15, "{rep:?}");
        // an offset below the tolerance converges at once, on the f64 residual
        let rep = solve::<_, 1>(&DualDiffers { offset: 3e-11 }, &[1.0], &o).unwrap();
        assert_eq!(rep.outcome, Outcome::Converged, "{rep:?}");
        assert!((rep.norm - 3e-11).abs() < 1e-15, "{rep:?}");
    }

    /// R(z) = z / √(1 + z²): from z = 1 the full Newton step lands on z = −1, where |R| is the
    /// same, so only a damped step (α = ½, onto the root) is accepted.
    struct Overshoot;

    impl System for Overshoot {
        fn dim(&self) -> usize {
            1
        }
        fn residual<S: Scalar>(&self, z: &[S], out: &mut [S]) -> Result<(), EvalError> {
            out[0] = z[0] / (S::one() + z[0] * z[0]).sqrt();
            Ok(())
        }
        fn rhs_evals(&self) -> usize {
            0
        }
    }

    #[test]
    fn a_required_full_first_step_that_is_rejected_stops_the_solve() {
        let mut o = NewtonOptions::new(Method::Newton);
        let damped = solve::<_, 1>(&Overshoot, &[1.0], &o).unwrap();
        assert_eq!(damped.outcome, Outcome::Converged);
        o.full_first_step = true;
        let stopped = solve::<_, 1>(&Overshoot, &[1.0], &o).unwrap();
        assert_eq!(stopped.outcome, Outcome::LineSearchFailed);
        assert_eq!((stopped.iterations, stopped.z[0]), (1, 1.0));
        // a start from which the full step is accepted converges as before
        let near = solve::<_, 1>(&Overshoot, &[0.3], &o).unwrap();
        assert_eq!(near.outcome, Outcome::Converged);
    }

    #[test]
    fn a_residual_that_does_not_halve_over_the_window_stalls() {
        // converging: every norm is below half the one three Jacobians back
        let conv = [6.4, 1.08, 0.35, 0.29, 0.063, 0.035, 0.023];
        for k in 0..conv.len() {
            assert_eq!(stalled(&conv[..k], conv[k], Some(3)), None, "at {k}");
        }
        // wandering: 1.16 after 1.2 three Jacobians back
        let wander = [24.6, 1.2, 1.16, 1.16];
        assert_eq!(stalled(&wander, 1.16, Some(3)), Some(3));
        assert_eq!(stalled(&wander[..3], 1.16, Some(3)), None);
        assert_eq!(stalled(&wander, 1.16, None), None);
        assert_eq!(stalled(&wander, 1.16, Some(0)), None);
        assert_eq!(stalled(&wander, f64::NAN, Some(3)), Some(3));
    }

    /// R(z) = (z₀² + z₁ − 3, z₀ + z₁² − 5), an intersection of two parabolas with a root at
    /// (1, 2) where the Jacobian is regular.
    struct Parabolas;

    impl System for Parabolas {
        fn dim(&self) -> usize {
            2
        }
        fn residual<S: Scalar>(&self, z: &[S], out: &mut [S]) -> Result<(), EvalError> {
            out[0] = z[0] * z[0] + z[1] - S::from_f64(3.0);
            out[1] = z[0] + z[1] * z[1] - S::from_f64(5.0);
            Ok(())
        }
        fn rhs_evals(&self) -> usize {
            0
        }
    }

    #[test]
    fn levenberg_marquardt_damps_every_unknown_whatever_the_dual_width() {
        // the damping used to run over the first M diagonal entries: past the matrix for a
        // width above the unknowns (the splines' 4N + 1 lanes on the single shot's 2N + 2),
        // and over only some unknowns for a narrower one
        let o = NewtonOptions::new(Method::LevenbergMarquardt);
        for rep in [
            solve::<_, 5>(&Parabolas, &[1.3, 2.4], &o).unwrap(),
            solve::<_, 2>(&Parabolas, &[1.3, 2.4], &o).unwrap(),
            solve::<_, 1>(&Parabolas, &[1.3, 2.4], &o).unwrap(),
        ] {
            assert_eq!(rep.outcome, Outcome::Converged);
            assert!(
                (rep.z[0] - 1.0).abs() < 1e-9 && (rep.z[1] - 2.0).abs() < 1e-9,
                "{rep:?}"
            );
        }
    }

    #[test]
    fn max_abs_propagates_nan() {
        assert_eq!(max_abs([1.0, -3.0, 2.0]), 3.0);
        assert_eq!(max_abs([]), 0.0);
        assert!(max_abs([1.0, f64::NAN, -3.0]).is_nan());
        assert!(max_abs([f64::NAN]).is_nan());
        assert!(max_abs([f64::NAN, 5.0]).is_nan());
    }
}
