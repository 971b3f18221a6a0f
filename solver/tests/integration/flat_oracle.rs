//! The closed forms of the flat-plane oracles (`landscape_two_basins`, `landscape_time_penalty`):
//! one-harmonic gaits and the cost of the cubic Hermite curve, which in flat space is the
//! Riemannian cubic between two states. They share no code with the solver.

use gaitspline_solver::Gait;
use std::f64::consts::TAU;

/// Position and velocity of a one-harmonic gait at time t.
pub(crate) fn state(g: &Gait<2>, t: f64) -> ([f64; 2], [f64; 2]) {
    let w = TAU / g.period;
    let (s, c) = (w * t).sin_cos();
    let x = [0, 1].map(|k| g.offset[k] + g.cos[0][k] * c + g.sin[0][k] * s);
    let v = [0, 1].map(|k| w * (-g.cos[0][k] * s + g.sin[0][k] * c));
    (x, v)
}

/// `∫|ẍ|²` of the cubic Hermite curve from (x0, v0) to (x1, v1) in time t, plus c t.
pub(crate) fn hermite_value(
    (x0, v0): ([f64; 2], [f64; 2]),
    (x1, v1): ([f64; 2], [f64; 2]),
    t: f64,
    c: f64,
) -> f64 {
    let dot = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
    let d = [x1[0] - x0[0], x1[1] - x0[1]];
    let vs = [v0[0] + v1[0], v0[1] + v1[1]];
    4.0 / t * (dot(v0, v0) + dot(v0, v1) + dot(v1, v1)) - 12.0 / (t * t) * dot(d, vs)
        + 12.0 / (t * t * t) * dot(d, d)
        + c * t
}

/// The range `(min, max)` of the 1-D cubic Hermite curve from (x0, v0) to (x1, v1) in time t, from the roots of its
/// derivative.
pub(crate) fn hermite_range(x0: f64, v0: f64, x1: f64, v1: f64, t: f64) -> (f64, f64) {
    // p(s) = a s³ + b s² + c s + d on s ∈ [0, 1]
    let (m0, m1) = (v0 * t, v1 * t);
    let a = 2.0 * x0 + m0 - 2.0 * x1 + m1;
    let b = -3.0 * x0 - 2.0 * m0 + 3.0 * x1 - m1;
    let (c, d) = (m0, x0);
    let p = |s: f64| ((a * s + b) * s + c) * s + d;
    let (mut lo, mut hi) = (x0.min(x1), x0.max(x1));
    let mut visit = |s: f64| {
        if s > 0.0 && s < 1.0 {
            let v = p(s);
            lo = lo.min(v);
            hi = hi.max(v);
        }
    };
    // p'(s) = 3a s² + 2b s + c
    if a.abs() < 1e-300 {
        if b != 0.0 {
            visit(-c / (2.0 * b));
        }
    } else {
        let disc = 4.0 * b * b - 12.0 * a * c;
        if disc >= 0.0 {
            let r = disc.sqrt();
            visit((-2.0 * b + r) / (6.0 * a));
            visit((-2.0 * b - r) / (6.0 * a));
        }
    }
    (lo, hi)
}

/// The two-basin problem of `landscape_two_basins.rs` (and `constrained_flat.rs`): a small
/// circle off-centre to an ellipse (semi-axes 1 and 0.46), both of period 1.
pub(crate) fn two_basin_gaits() -> (Gait<2>, Gait<2>) {
    let from = Gait {
        name: "small_circle".into(),
        period: 1.0,
        offset: [0.5, 0.11],
        cos: vec![[0.029, 0.0]],
        sin: vec![[0.0, 0.029]],
    };
    let to = Gait {
        name: "ellipse".into(),
        period: 1.0,
        offset: [0.0, 0.0],
        cos: vec![[1.0, 0.0]],
        sin: vec![[0.0, 0.46]],
    };
    (from, to)
}
