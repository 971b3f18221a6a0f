//! Closed-form oracles: in the flat plane the optimal cubic (and, with h = I, the effort spline)
//! is the cubic polynomial through the boundary data, in Cartesian and in polar coordinates
//! (Γ ≠ 0, R = 0); on the round sphere geodesics stay on great circles.

use gaitspline_solver::shoot::guess::hermite;
use gaitspline_solver::testgeom::{FlatCartesian, FlatPolar, Sphere};
use gaitspline_solver::transition::{
    solve_transition, CostKind, Status, Transition, TransitionOptions,
};
use gaitspline_solver::Erased;
use gaitspline_solver::Gait;
use std::f64::consts::TAU;

fn circle(name: &str, centre: [f64; 2], radius: [f64; 2]) -> Gait<2> {
    Gait {
        name: name.into(),
        period: TAU,
        offset: centre,
        cos: vec![[radius[0], 0.0]],
        sin: vec![[0.0, radius[1]]],
    }
}

/// Max distance between the sampled trajectory (mapped to Cartesian by `to_xy`) and the cubic
/// polynomial through the mapped boundary data.
fn distance_to_polynomial(
    tr: &Transition,
    to_xy: impl Fn(&[f64]) -> [f64; 2],
    jac: impl Fn(&[f64]) -> [[f64; 2]; 2],
) -> f64 {
    let traj = &tr.trajectory;
    let n = traj.t.len();
    let vel = |i: usize| {
        let j = jac(&traj.r[i]);
        let v = &traj.rdot[i];
        [
            j[0][0] * v[0] + j[0][1] * v[1],
            j[1][0] * v[0] + j[1][1] * v[1],
        ]
    };
    let (x0, v0) = (to_xy(&traj.r[0]), vel(0));
    let (x1, v1) = (to_xy(&traj.r[n - 1]), vel(n - 1));
    let mut worst = 0.0_f64;
    for i in 0..n {
        let p = hermite(&x0, &v0, &x1, &v1, tr.duration, traj.t[i])[0];
        let q = to_xy(&traj.r[i]);
        worst = worst.max(((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt());
    }
    worst
}

/// J*(T) of the flat cubic between (x0, v0) and (x1, v1) (docs/splines.md §3.2).
fn flat_cost(x0: [f64; 2], v0: [f64; 2], x1: [f64; 2], v1: [f64; 2], t: f64) -> f64 {
    let dot = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
    let d = [x1[0] - x0[0], x1[1] - x0[1]];
    let s = [v0[0] + v1[0], v0[1] + v1[1]];
    4.0 * (dot(v0, v0) + dot(v0, v1) + dot(v1, v1)) / t - 12.0 * dot(d, s) / (t * t)
        + 12.0 * dot(d, d) / t.powi(3)
}

#[test]
fn flat_cartesian_cubic_and_effort_are_the_cubic_polynomial() {
    let from = circle("a", [0.0, 0.0], [0.5, 0.5]);
    let to = circle("b", [2.0, 1.0], [0.4, 0.6]);
    for cost in [CostKind::Acceleration, CostKind::Torque] {
        for t_fixed in [None, Some(3.0)] {
            let mut opts = TransitionOptions::new(cost).with_time_penalty(0.5);
            if let Some(t) = t_fixed {
                opts = opts.with_fixed_duration(t);
            }
            let tr = solve_transition(&Erased::<2, 2>(&FlatCartesian::<2>), &from, 0.7, &to, &opts)
                .unwrap();
            assert_eq!(tr.status, Status::Converged, "{cost:?}");
            let id = |r: &[f64]| [r[0], r[1]];
            let d = distance_to_polynomial(&tr, id, |_| [[1.0, 0.0], [0.0, 1.0]]);
            assert!(d < 1e-9, "{cost:?} {t_fixed:?}: distance {d:e}");
            let (x0, v0) = (from.eval(0.7, 0), from.eval(0.7, 1));
            let (x1, v1) = (to.eval(tr.t_f, 0), to.eval(tr.t_f, 1));
            let j = flat_cost(x0, v0, x1, v1, tr.duration);
            assert!(
                (tr.cost - j).abs() < 1e-9 * j,
                "{cost:?}: {} vs {j}",
                tr.cost
            );
            if let Some(t) = t_fixed {
                assert!((tr.duration - t).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn flat_polar_cubic_is_the_cartesian_cubic_polynomial() {
    // (ρ, φ) gaits away from the origin.
    let from = circle("a", [1.0, 0.0], [0.2, 0.3]);
    let to = circle("b", [2.0, 1.0], [0.3, 0.2]);
    let to_xy = |r: &[f64]| [r[0] * r[1].cos(), r[0] * r[1].sin()];
    let jac = |r: &[f64]| {
        [
            [r[1].cos(), -r[0] * r[1].sin()],
            [r[1].sin(), r[0] * r[1].cos()],
        ]
    };
    for t_fixed in [None, Some(2.5)] {
        let mut opts = TransitionOptions::new(CostKind::Acceleration).with_time_penalty(0.5);
        if let Some(t) = t_fixed {
            opts = opts.with_fixed_duration(t);
        }
        let tr = solve_transition(&Erased::<2, 2>(&FlatPolar), &from, 0.3, &to, &opts).unwrap();
        assert_eq!(tr.status, Status::Converged);
        let d = distance_to_polynomial(&tr, to_xy, jac);
        assert!(d < 1e-9, "{t_fixed:?}: distance {d:e}");
        // The cost is coordinate independent: compare with the Cartesian formula.
        let n = tr.trajectory.t.len();
        let v = |i: usize| {
            let j = jac(&tr.trajectory.r[i]);
            let w = &tr.trajectory.rdot[i];
            [
                j[0][0] * w[0] + j[0][1] * w[1],
                j[1][0] * w[0] + j[1][1] * w[1],
            ]
        };
        let j = flat_cost(
            to_xy(&tr.trajectory.r[0]),
            v(0),
            to_xy(&tr.trajectory.r[n - 1]),
            v(n - 1),
            tr.duration,
        );
        assert!((tr.cost - j).abs() < 1e-9 * j, "{} vs {j}", tr.cost);
    }
}

#[test]
fn sphere_geodesics_stay_on_great_circles() {
    // (θ, φ) gaits on the sphere, away from the poles.
    let from = circle("a", [1.0, 0.0], [0.2, 0.3]);
    let to = circle("b", [1.8, 1.5], [0.2, 0.4]);
    let to_xyz = |r: &[f64]| [r[0].sin() * r[1].cos(), r[0].sin() * r[1].sin(), r[0].cos()];
    let opts = TransitionOptions::new(CostKind::Path);
    for t0 in [0.0, 1.3, 2.9, 4.4] {
        let tr = solve_transition(&Erased::<2, 2>(&Sphere), &from, t0, &to, &opts).unwrap();
        assert_eq!(tr.status, Status::Converged);
        let traj = &tr.trajectory;
        let p = to_xyz(&traj.r[0]);
        let q = to_xyz(&traj.r[traj.r.len() / 2]);
        let n = [
            p[1] * q[2] - p[2] * q[1],
            p[2] * q[0] - p[0] * q[2],
            p[0] * q[1] - p[1] * q[0],
        ];
        let nn = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let mut worst = 0.0_f64;
        for r in &traj.r {
            let x = to_xyz(r);
            worst = worst.max(((n[0] * x[0] + n[1] * x[1] + n[2] * x[2]) / nn).abs());
        }
        assert!(worst < 1e-9, "t0 = {t0}: off the great circle by {worst:e}");
        // The length is the great-circle angle between the end points.
        let e = to_xyz(&traj.r[traj.r.len() - 1]);
        let angle = (p[0] * e[0] + p[1] * e[1] + p[2] * e[2])
            .clamp(-1.0, 1.0)
            .acos();
        assert!(
            (tr.cost - angle).abs() < 1e-9,
            "length {} vs angle {angle}",
            tr.cost
        );
        assert!(tr.h_drift < 1e-9);
    }
}

/// Nothing assumes a 2-D shape space: the flat cubic in ℝ⁴ (10 unknowns, `Dual<10>`).
#[test]
fn flat_cubic_in_four_dimensions_is_the_cubic_polynomial() {
    let from = Gait::<4> {
        name: "a".into(),
        period: TAU,
        offset: [0.0, 0.1, -0.2, 0.3],
        cos: vec![[0.5, 0.2, 0.0, -0.3]],
        sin: vec![[0.0, 0.4, 0.3, 0.1]],
    };
    let to = Gait::<4> {
        name: "b".into(),
        period: TAU,
        offset: [1.0, 0.8, 0.5, -0.4],
        cos: vec![[0.2, 0.0, 0.3, 0.1]],
        sin: vec![[0.3, 0.2, 0.0, 0.2]],
    };
    let opts = TransitionOptions::new(CostKind::Acceleration).with_time_penalty(0.5);
    let tr = solve_transition(&FlatCartesian::<4>, &from, 0.4, &to, &opts).unwrap();
    assert_eq!(tr.status, Status::Converged);
    assert_eq!(tr.unknowns.len(), 10);
    let traj = &tr.trajectory;
    let n = traj.t.len();
    let arr = |v: &Vec<f64>| -> [f64; 4] { [v[0], v[1], v[2], v[3]] };
    let (x0, v0) = (arr(&traj.r[0]), arr(&traj.rdot[0]));
    let (x1, v1) = (arr(&traj.r[n - 1]), arr(&traj.rdot[n - 1]));
    for i in 0..n {
        let p = hermite(&x0, &v0, &x1, &v1, tr.duration, traj.t[i])[0];
        for (k, (pk, rk)) in p.iter().zip(&traj.r[i]).enumerate() {
            assert!((pk - rk).abs() < 1e-9, "sample {i}, joint {k}");
        }
    }
    assert!(tr.transversality.iter().all(|x| x.abs() < 1e-8));
}
