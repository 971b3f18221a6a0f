//! The constrained problem (`TransitionOptions::constrained`) against a closed form.
//!
//! The two-basin problem of `landscape_two_basins.rs` (flat plane, a small circle to an
//! ellipse) with joint limits −0.4 ≤ y ≤ 0.5 (and |x| ≤ 2, never reached): the unconstrained
//! optima from t₀ = 0 and ¼ overshoot the ellipse's top (y up to 0.56), those from ½ and ¾ its
//! bottom (y down to −0.43). In flat space the cost separates by coordinate, and with the
//! duration and the end fixed the y coordinate's constrained optimum is either the cubic
//! Hermite curve (when it stays inside) or two Hermite pieces joined at a touch point
//! (y = L, ẏ = 0) at the time that minimizes their cost (the fixed-end problem is a convex
//! program, so a feasible stationary touch is its optimum). The brute-force scan over
//! (t_f, T) below shares no code with the solver. A solver that ignored the limit would fail:
//! the unconstrained optimum is checked to leave the limits and to cost less.

use crate::flat_oracle::{hermite_range, state, two_basin_gaits as gaits};
use gaitspline_solver::testgeom::FlatCartesian;
use gaitspline_solver::transition::{solve_transition, CostKind, Status, TransitionOptions};
use gaitspline_solver::Erased;

const C: f64 = 49.962;
const LIMITS: [[f64; 2]; 2] = [[-2.0, 2.0], [-0.4, 0.5]];

/// `∫ ẍ²` of the 1-D cubic Hermite curve from (x0, v0) to (x1, v1) in time t.
fn hermite_1d(x0: f64, v0: f64, x1: f64, v1: f64, t: f64) -> f64 {
    let d = x1 - x0;
    4.0 / t * (v0 * v0 + v0 * v1 + v1 * v1) - 12.0 / (t * t) * d * (v0 + v1)
        + 12.0 / t.powi(3) * d * d
}

/// The constrained fixed-end cost of the y coordinate: the Hermite curve if inside, else the
/// best feasible single touch on the violated bound (∞ if there is none).
fn y_cost(y0: f64, v0: f64, y1: f64, v1: f64, t: f64) -> f64 {
    let [lo, hi] = LIMITS[1];
    let (mn, mx) = hermite_range(y0, v0, y1, v1, t);
    if mn >= lo && mx <= hi {
        return hermite_1d(y0, v0, y1, v1, t);
    }
    let l = if mx > hi { hi } else { lo };
    if mn < lo && mx > hi {
        return f64::INFINITY;
    }
    let inside = |a: f64, b: f64| a >= lo - 1e-12 && b <= hi + 1e-12;
    let touch = |tau: f64| {
        let (a1, b1) = hermite_range(y0, v0, l, 0.0, tau);
        let (a2, b2) = hermite_range(l, 0.0, y1, v1, t - tau);
        if inside(a1, b1) && inside(a2, b2) {
            hermite_1d(y0, v0, l, 0.0, tau) + hermite_1d(l, 0.0, y1, v1, t - tau)
        } else {
            f64::INFINITY
        }
    };
    // a scan in τ, then golden-section refinement around the best sample
    let n = 64;
    let (mut best, mut k_best) = (f64::INFINITY, 0);
    for k in 1..n {
        let v = touch(t * k as f64 / n as f64);
        if v < best {
            (best, k_best) = (v, k);
        }
    }
    if !best.is_finite() {
        return f64::INFINITY;
    }
    let (mut a, mut b) = (
        t * (k_best - 1) as f64 / n as f64,
        t * (k_best + 1) as f64 / n as f64,
    );
    let g = (5f64.sqrt() - 1.0) / 2.0;
    while b - a > 1e-13 * t {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if touch(c) < touch(d) {
            b = d;
        } else {
            a = c;
        }
    }
    best.min(touch(0.5 * (a + b)))
}

/// V(t_f, T) = J* + cT of the constrained fixed-end problem.
fn value(t0: f64, tf: f64, t: f64) -> f64 {
    let (from, to) = gaits();
    let (x0, v0) = state(&from, t0);
    let (x1, v1) = state(&to, tf);
    hermite_1d(x0[0], v0[0], x1[0], v1[0], t) + y_cost(x0[1], v0[1], x1[1], v1[1], t) + C * t
}

/// Brute force: a (t_f, T) scan, then a shrinking pattern search from the best node.
fn brute_force(t0: f64) -> (f64, f64, f64) {
    let f = |tf: f64, t: f64| value(t0, tf, t);
    let mut best = (f64::INFINITY, 0.0, 0.0);
    for i in 0..360 {
        let tf = i as f64 / 360.0;
        for j in 0..300 {
            let t = 0.01 + 3.0 * j as f64 / 300.0;
            let v = f(tf, t);
            if v < best.0 {
                best = (v, tf, t);
            }
        }
    }
    let (mut v, mut tf, mut t) = best;
    let mut h = 1.0 / 360.0;
    while h > 1e-11 {
        let mut moved = false;
        for (dtf, dt) in [
            (h, 0.0),
            (-h, 0.0),
            (0.0, h),
            (0.0, -h),
            (h, h),
            (-h, -h),
            (h, -h),
            (-h, h),
        ] {
            let w = f(tf + dtf, t + dt);
            if t + dt > 0.0 && w < v {
                (v, tf, t) = (w, tf + dtf, t + dt);
                moved = true;
            }
        }
        if !moved {
            h *= 0.5;
        }
    }
    (v, tf.rem_euclid(1.0), t)
}

fn phase_gap(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(1.0);
    d.min(1.0 - d)
}

#[test]
fn constrained_cubic_matches_the_flat_closed_form() {
    let (from, to) = gaits();
    let opts = TransitionOptions::new(CostKind::Acceleration)
        .with_time_penalty(C)
        .with_samples(2001)
        .with_joint_limits(LIMITS.to_vec())
        .with_constrained(true);
    for (t0, bound) in [
        (0.0, "upper"),
        (0.25, "upper"),
        (0.5, "lower"),
        (0.75, "lower"),
    ] {
        let tr =
            solve_transition(&Erased::<2, 2>(&FlatCartesian::<2>), &from, t0, &to, &opts).unwrap();
        assert_eq!(tr.status, Status::Converged, "t0 = {t0}");
        assert!(tr.leaves_joint_limits, "t0 = {t0}: the limit must bind");
        let c = tr.constrained.expect("a constrained optimum");
        assert_eq!(c.status, Status::Converged, "t0 = {t0}");
        let (v_bf, tf_bf, t_bf) = brute_force(t0);
        assert!(
            tr.objective < v_bf,
            "t0 = {t0}: the unconstrained optimum must cost less"
        );
        let rel = (c.value - v_bf) / v_bf;
        assert!(
            rel.abs() < 1e-8,
            "t0 = {t0}: constrained {} (t_f {}, T {}) vs closed form {v_bf} (t_f {tf_bf}, T {t_bf})",
            c.value,
            c.t_f,
            c.duration
        );
        assert!(
            phase_gap(c.t_f, tf_bf) < 1e-5,
            "t0 = {t0}: t_f {} vs {tf_bf}",
            c.t_f
        );
        assert!(
            (c.duration - t_bf).abs() < 1e-5,
            "t0 = {t0}: T {} vs {t_bf}",
            c.duration
        );
        assert_eq!(c.touches.len(), 1, "t0 = {t0}: {:?}", c.touches);
        assert_eq!((c.touches[0].joint, c.touches[0].bound), (1, bound));
        assert!(c.touches[0].multiplier > 0.0);
        // the reported samples stay inside (the touch conditions hold to the tolerance)
        let worst = c
            .trajectory
            .r
            .iter()
            .map(|r| (r[1] - LIMITS[1][1]).max(LIMITS[1][0] - r[1]))
            .fold(
                f64::NEG_INFINITY,
                |m, x| if x.is_nan() || x > m { x } else { m },
            );
        assert!(worst <= 1e-9, "t0 = {t0}: {worst}");
    }
}
