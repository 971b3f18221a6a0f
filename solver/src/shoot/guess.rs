//! Initial guesses: the cubic-Hermite curve between the boundary data, its covariant initial
//! data (docs/splines.md §2), and the multistart grid in `(t_f, T)` ranked by the Hermite curve's
//! cost `J_H(t_f, T) + c T`.

use super::systems::{cost_rate, SplineKind};
use super::EvalError;
use crate::gait::Gait;
use crate::geometry::{Geometry, GeometryError};
use crate::problem::{cubic, effort};

/// Position and first three derivatives of the cubic Hermite curve from `(x0, v0)` at 0 to
/// `(x1, v1)` at `t_end`, at time `t`.
pub fn hermite<const N: usize>(
    x0: &[f64; N],
    v0: &[f64; N],
    x1: &[f64; N],
    v1: &[f64; N],
    t_end: f64,
    t: f64,
) -> [[f64; N]; 4] {
    let mut out = [[0.0; N]; 4];
    let h = t_end;
    for k in 0..N {
        // x(t) = x0 + v0 t + c2 t² + c3 t³
        let d = x1[k] - x0[k];
        let c2 = (3.0 * d / h - 2.0 * v0[k] - v1[k]) / h;
        let c3 = (-2.0 * d / h + v0[k] + v1[k]) / (h * h);
        out[0][k] = x0[k] + t * (v0[k] + t * (c2 + t * c3));
        out[1][k] = v0[k] + t * (2.0 * c2 + 3.0 * c3 * t);
        out[2][k] = 2.0 * c2 + 6.0 * c3 * t;
        out[3][k] = 6.0 * c3;
    }
    out
}

/// The covariant initial data `(p₀, q₀)` of the Hermite curve for target phase `tf` and
/// duration `t_end`.
///
/// # Errors
/// The geometry's error at the start shape.
pub fn hermite_costates<G: Geometry<N>, const N: usize, const M: usize>(
    geom: &G,
    kind: SplineKind,
    x0: &[f64; N],
    v0: &[f64; N],
    target: &Gait<N>,
    tf: f64,
    t_end: f64,
) -> Result<([f64; N], [f64; N]), EvalError> {
    let x1 = target.eval(tf, 0);
    let v1 = target.eval(tf, 1);
    let [x, xd, xdd, xddd] = hermite(x0, v0, &x1, &v1, t_end, 0.0);
    Ok(covariant_data::<G, N, M>(geom, kind, &x, &xd, &xdd, &xddd)?)
}

/// The spline's covariant data `(p, q)` (the costates) of a coordinate curve through `x` with
/// derivatives `xd, xdd, xddd` there (`docs/splines.md` §2).
///
/// # Errors
/// Whatever the geometry reports at `x`.
pub fn covariant_data<G: Geometry<N>, const N: usize, const M: usize>(
    geom: &G,
    kind: SplineKind,
    x: &[f64; N],
    xd: &[f64; N],
    xdd: &[f64; N],
    xddd: &[f64; N],
) -> Result<([f64; N], [f64; N]), GeometryError> {
    match kind {
        SplineKind::Cubic => cubic::initial_data::<G, N, M>(geom, x, xd, xdd, xddd),
        SplineKind::Effort => effort::initial_data::<G, N, M>(geom, x, xd, xdd, xddd),
    }
}

/// The cost of the Hermite curve (composite Simpson, `intervals` even).
///
/// # Errors
/// The geometry's error along the curve.
#[allow(clippy::too_many_arguments)]
pub fn hermite_cost<G: Geometry<N>, const N: usize>(
    geom: &G,
    kind: SplineKind,
    x0: &[f64; N],
    v0: &[f64; N],
    x1: &[f64; N],
    v1: &[f64; N],
    t_end: f64,
    intervals: usize,
) -> Result<f64, EvalError> {
    let m = intervals.max(2) + intervals % 2;
    let h = t_end / m as f64;
    let mut s = 0.0;
    for i in 0..=m {
        let [x, xd, xdd, _] = hermite(x0, v0, x1, v1, t_end, h * i as f64);
        let w = if i == 0 || i == m {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        s += w * cost_rate(geom, Some(kind), &x, &xd, &xdd)?;
    }
    Ok(s * h / 3.0)
}

/// One ranked start.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Start {
    /// Target phase.
    pub tf: f64,
    /// Duration.
    pub t: f64,
    /// The Hermite curve's `J + c T`.
    pub objective: f64,
}

/// For each of `n_tf` target phases spread over the target period, the duration (from a
/// log-spaced grid of `n_t` values in `[t_lo, t_hi]`) minimizing the Hermite `J + c T`; sorted
/// by that objective. Phases where the geometry fails are skipped.
#[allow(clippy::too_many_arguments)]
pub fn ranked_starts<G: Geometry<N>, const N: usize>(
    geom: &G,
    kind: SplineKind,
    x0: &[f64; N],
    v0: &[f64; N],
    target: &Gait<N>,
    c: f64,
    fixed_duration: Option<f64>,
    n_tf: usize,
    n_t: usize,
    (t_lo, t_hi): (f64, f64),
) -> Vec<Start> {
    let mut out = Vec::new();
    let n_t = n_t.max(2);
    for i in 0..n_tf.max(1) {
        let tf = target.period * i as f64 / n_tf.max(1) as f64;
        let x1 = target.eval(tf, 0);
        let v1 = target.eval(tf, 1);
        let mut best: Option<Start> = None;
        let durations: Vec<f64> = match fixed_duration {
            Some(t) => vec![t],
            None => (0..n_t)
                .map(|k| t_lo * (t_hi / t_lo).powf(k as f64 / (n_t - 1) as f64))
                .collect(),
        };
        for t in durations {
            if let Ok(j) = hermite_cost(geom, kind, x0, v0, &x1, &v1, t, 32) {
                let objective = j + c * t;
                if objective.is_finite() && best.is_none_or(|b| objective < b.objective) {
                    best = Some(Start { tf, t, objective });
                }
            }
        }
        out.extend(best);
    }
    out.sort_by(|a, b| a.objective.total_cmp(&b.objective));
    out
}
