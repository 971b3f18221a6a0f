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
