//! The solver above the convenience entry's dimensions: shape dimension 7 (an eight-link
//! swimmer's), through the library API with the full shooting widths. In flat `ℝ⁷` the optimal cubic and effort spline are the cubic
//! polynomial through the boundary data, and the value over the free target phase is checked
//! against a scan of the closed form that shares no code with the solver.
//!
//! Behind the feature `high-dim-tests` (its build is long): `cargo test -p gaitspline-solver
//! --release --features high-dim-tests --test high_dim`, which `.ci/run` runs.

use gaitspline_solver::testgeom::FlatCartesian;
use gaitspline_solver::transition::{solve_transition_lanes, CostKind, Status, TransitionOptions};
use gaitspline_solver::{worker_stack_bytes, Gait};
use std::f64::consts::TAU;

const N: usize = 7;

/// A one-harmonic gait of period 1: centre `offset`, an ellipse in the joints `(a, b)`.
fn gait(name: &str, offset: [f64; N], (a, b): (usize, usize), radius: [f64; 2]) -> Gait<N> {
    let (mut cos, mut sin) = ([0.0; N], [0.0; N]);
    cos[a] = radius[0];
    sin[b] = radius[1];
    Gait {
        name: name.into(),
        period: 1.0,
        offset,
        cos: vec![cos],
        sin: vec![sin],
    }
}

/// Position and velocity of such a gait at time `t`, written out here.
fn state(g: &Gait<N>, t: f64) -> ([f64; N], [f64; N]) {
    let (s, c) = (TAU * t).sin_cos();
    let x = std::array::from_fn(|k| g.offset[k] + g.cos[0][k] * c + g.sin[0][k] * s);
    let v = std::array::from_fn(|k| TAU * (-g.cos[0][k] * s + g.sin[0][k] * c));
    (x, v)
}

/// `∫|ẍ|²` of the cubic Hermite curve between two states in time `t`.
fn hermite_cost((x0, v0): ([f64; N], [f64; N]), (x1, v1): ([f64; N], [f64; N]), t: f64) -> f64 {
    let dot = |a: &[f64; N], b: &[f64; N]| a.iter().zip(b).map(|(p, q)| p * q).sum::<f64>();
    let d: [f64; N] = std::array::from_fn(|k| x1[k] - x0[k]);
    let s: [f64; N] = std::array::from_fn(|k| v0[k] + v1[k]);
    4.0 / t * (dot(&v0, &v0) + dot(&v0, &v1) + dot(&v1, &v1)) - 12.0 / (t * t) * dot(&d, &s)
        + 12.0 / (t * t * t) * dot(&d, &d)
}

#[test]
fn seven_dimensional_flat_splines_are_the_best_cubic_polynomial() {
    // the solver's jets at this dimension outgrow a test thread's stack
    let run = std::thread::Builder::new()
        .stack_size(worker_stack_bytes(N))
        .spawn(check)
        .expect("thread");
    if let Err(e) = run.join() {
        std::panic::resume_unwind(e);
    }
}

fn check() {
    let mut centre = [0.0; N];
    centre[3] = 0.4;
    centre[6] = -0.3;
    let from = gait("from", [0.0; N], (0, 1), [0.5, 0.5]);
    let to = gait("to", centre, (2, 5), [0.4, 0.6]);
    let (t0, duration) = (0.3, 1.5);
    for cost in [CostKind::Acceleration, CostKind::Torque] {
        let opts = TransitionOptions::new(cost).with_fixed_duration(duration);
        let tr = solve_transition_lanes::<_, N, { N + 1 }, { 2 * N + 2 }>(
            &FlatCartesian::<N>,
            &from,
            t0,
            &to,
            &opts,
        )
        .expect("valid problem");
        assert_eq!(tr.status, Status::Converged, "{cost:?}");
        assert_eq!(tr.trajectory.r[0].len(), N);
        let start = state(&from, t0);
        let j = hermite_cost(start, state(&to, tr.t_f), duration);
        assert!(
            (tr.cost - j).abs() < 1e-9 * j,
            "{cost:?}: {} vs {j}",
            tr.cost
        );
        // the best over the target phase: a fine scan of the closed form finds nothing lower
        let best = (0..4000)
            .map(|k| hermite_cost(start, state(&to, k as f64 / 4000.0), duration))
            .fold(f64::INFINITY, f64::min);
        assert!(
            tr.cost <= best * (1.0 + 1e-9),
            "{cost:?}: {} above the scan's {best}",
            tr.cost
        );
        assert!(
            tr.cost > best * (1.0 - 1e-4),
            "{cost:?}: {} below the scan's {best}",
            tr.cost
        );
    }
}
