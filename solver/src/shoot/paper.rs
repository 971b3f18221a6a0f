//! The paper's own formulation (for reproduction): minimize
//! `F(z) = ‖x(T) − φ_d(t_f)‖ + ‖v(T) − φ̇_d(t_f)‖ + J` over `z = (t_f, T, p₀, q₀)` within box
//! bounds, with J in physical units and unsquared Euclidean norms.
//!
//! F is an exact-penalty objective: non-smooth where the boundary error vanishes, and its
//! minimizer need not satisfy the boundary conditions (docs/splines.md §3.3). It is minimized by
//! projected BFGS with an Armijo backtracking line search on exact gradients (chunked `Dual<M>`
//! integrations per iteration); the caller reports the remaining boundary error.

use super::systems::SplineSystem;
use super::EvalError;
use crate::geometry::Geometry;
use crate::ode::Step;
use crate::problem::cubic;
use crate::scalar::Scalar;
use nalgebra::{DMatrix, DVector};

/// Settings of [`minimize`].
#[derive(Clone, Debug, PartialEq)]
pub struct PaperOptions {
    /// Gradient evaluations allowed.
    pub max_iterations: usize,
    /// Stop when a step changes F by less than this (relative).
    pub f_tol: f64,
    /// Lower bounds of z (`-∞` for none).
    pub lower: Vec<f64>,
    /// Upper bounds of z (`+∞` for none).
    pub upper: Vec<f64>,
}

/// The outcome of [`minimize`].
#[derive(Clone, Debug, PartialEq)]
pub struct PaperReport {
    /// The final point.
    pub z: Vec<f64>,
    /// F there.
    pub objective: f64,
    /// Gradient evaluations.
    pub iterations: usize,
    /// Why the iteration stopped.
    pub stop: PaperStop,
}

/// Why [`minimize`] stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum PaperStop {
    /// The stopping test was met: a step changed F by less than `f_tol` (relative).
    SmallDecrease,
    /// No step along the search direction decreased F (typical at the objective's kinks).
    LineSearchFailed,
    /// The iteration limit was reached.
    IterationLimit,
}

/// `F(z)` for the spline system `sys` (whose costs are in scaled units; `cost_scale` converts
/// to physical units).
///
/// # Errors
/// [`EvalError`] when the shot fails.
pub fn objective<G: Geometry<N>, S: Scalar, const N: usize>(
    sys: &SplineSystem<'_, G, N>,
    z: &[S],
    cost_scale: f64,
) -> Result<S, EvalError> {
    let (tf, t, p0, q0) = SplineSystem::<G, N>::split(z);
    if t.re().is_nan() || t.re() <= 0.0 {
        return Err(EvalError::NonPositiveDuration { duration: t.re() });
    }
    let (y, _) = sys.shoot(t, p0, q0, |_: &Step<'_, cubic::State<S, N>>| {})?;
    let phi = sys.target.eval(tf, 0);
    let phid = sys.target.eval(tf, 1);
    let (mut ex, mut ev) = (S::from_f64(1e-300), S::from_f64(1e-300));
    for k in 0..N {
        let dx = y[0][k] - phi[k];
        let dv = y[1][k] - phid[k];
        ex += dx * dx;
        ev += dv * dv;
    }
    let f = ex.sqrt() + ev.sqrt() + y[4][0].scale(cost_scale);
    if f.re().is_finite() {
        Ok(f)
    } else {
        Err(EvalError::NonFinite)
    }
}

fn project(z: &mut [f64], o: &PaperOptions) {
    for (k, x) in z.iter_mut().enumerate() {
        if let Some(&lo) = o.lower.get(k) {
            *x = x.max(lo);
        }
        if let Some(&hi) = o.upper.get(k) {
            *x = x.min(hi);
        }
    }
}

/// Minimize F from `z0` (projected onto the bounds).
///
/// # Errors
/// [`EvalError`] if F cannot be evaluated at the (projected) start.
pub fn minimize<G: Geometry<N>, const N: usize, const M: usize>(
    sys: &SplineSystem<'_, G, N>,
    cost_scale: f64,
    z0: &[f64],
    opts: &PaperOptions,
) -> Result<PaperReport, EvalError> {
    let n = z0.len();
    let value_grad = |z: &[f64]| -> Result<(f64, DVector<f64>), EvalError> {
        crate::shoot::newton::gradient::<M, _>(z, |zd| objective(sys, zd, cost_scale))
    };
    let mut z = z0.to_vec();
    project(&mut z, opts);
    let (mut f, mut g) = value_grad(&z)?;
    let mut h_inv = DMatrix::<f64>::identity(n, n);
    let mut iterations = 0;
    let mut stop = PaperStop::IterationLimit;
    while iterations < opts.max_iterations {
        iterations += 1;
        let mut dir = -(&h_inv * &g);
        if dir.dot(&g) >= 0.0 {
            h_inv = DMatrix::identity(n, n);
            dir = -g.clone();
        }
        let mut alpha = 1.0;
        let mut accepted = None;
        for _ in 0..30 {
            let mut trial: Vec<f64> = z
                .iter()
                .zip(dir.iter())
                .map(|(a, b)| a + alpha * b)
                .collect();
            project(&mut trial, opts);
            let step = DVector::from_iterator(n, trial.iter().zip(&z).map(|(a, b)| a - b));
            if let Ok(ft) = objective(sys, &trial, cost_scale) {
                if ft <= f + 1e-4 * g.dot(&step) {
                    accepted = Some((trial, step, ft));
                    break;
                }
            }
            alpha *= 0.5;
        }
        let Some((trial, step, ft)) = accepted else {
            stop = PaperStop::LineSearchFailed;
            break;
        };
        let (f_new, g_new) = value_grad(&trial)?;
        let y = &g_new - &g;
        let sy = step.dot(&y);
        if sy > 1e-12 * step.norm() * y.norm() {
            let rho = 1.0 / sy;
            let i = DMatrix::<f64>::identity(n, n);
            let a = &i - rho * &step * y.transpose();
            let b = &i - rho * &y * step.transpose();
            h_inv = &a * &h_inv * &b + rho * &step * step.transpose();
        }
        let decrease = f - ft;
        z = trial;
        f = f_new;
        g = g_new;
        if decrease.abs() <= opts.f_tol * f.abs().max(1e-300) {
            stop = PaperStop::SmallDecrease;
            break;
        }
    }
    Ok(PaperReport {
        z,
        objective: f,
        iterations,
        stop,
    })
}
