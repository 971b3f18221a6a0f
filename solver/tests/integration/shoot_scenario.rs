//! The Fig. 3 protocol: gait → transition → gait is continuous in shape and velocity at both
//! junctions, the accumulated cost is monotone and its transition part equals the transition's
//! cost, and the segments have the right durations; the played-back body pose against a
//! connection whose motion has a closed form; the transition alone against its segment.

use gaitspline_solver::scenario::{play, play_lead, run_scenario, transition_poses, Segment};
use gaitspline_solver::se2::{relative, Pose};
use gaitspline_solver::testgeom::ClosedForm;
use gaitspline_solver::transition::{
    solve_transition, CostKind, Status, Transition, TransitionOptions,
};
use gaitspline_solver::Erased;
use gaitspline_solver::{Gait, Geometry, GeometryError, GeometryJet, Level, Scalar, SystemInfo};
use std::f64::consts::TAU;

use crate::reference_gaits;
use gaitspline_solver::shoot::newton::max_abs;
use reference_gaits::reference_gaits as gaits;

#[test]
fn scenario_is_continuous_and_accounts_the_cost() {
    let (from, to) = gaits();
    for cost in [CostKind::Path, CostKind::Acceleration, CostKind::Torque] {
        let opts = TransitionOptions::new(cost)
            .with_time_penalty(1.0)
            .with_samples(401);
        let t0 = 1.3;
        let run = run_scenario(&ClosedForm, &from, t0, &to, &opts, 400).unwrap();
        assert_eq!(run.transition.status, Status::Converged);
        let sc = &run.playback;
        let [start, end] = sc.window.unwrap();
        assert!((start - (TAU + t0)).abs() < 1e-12);
        assert!((end - start - run.transition.duration).abs() < 1e-12);
        assert!((sc.t.last().unwrap() - end - TAU).abs() < 1e-9);
        let n = sc.t.len();
        assert!(sc.r.len() == n && sc.rdot.len() == n && sc.pose.len() == n && sc.cost.len() == n);
        // Continuity: the largest jump between neighbours is of the order of one sample step.
        for i in 1..n {
            let dt = sc.t[i] - sc.t[i - 1];
            assert!(dt >= 0.0);
            for k in 0..2 {
                let jump = (sc.r[i][k] - sc.r[i - 1][k]).abs();
                assert!(
                    jump < 0.05,
                    "{cost:?}: shape jump {jump} at t = {}",
                    sc.t[i]
                );
            }
            assert!(
                sc.cost[i] >= sc.cost[i - 1] - 1e-15,
                "{cost:?}: cost not monotone"
            );
        }
        // The transition's share of the accumulated cost (trapezoid over 400 intervals).
        let at = |t: f64| {
            let i = sc.t.iter().position(|&s| s >= t - 1e-12).unwrap();
            sc.cost[i]
        };
        let share = at(end) - at(start);
        let rel = (share - run.transition.cost).abs() / run.transition.cost;
        assert!(
            rel < 1e-3,
            "{cost:?}: transition share {share} vs cost {}",
            run.transition.cost
        );
        // A zero connection leaves the body at rest.
        assert!(sc
            .pose
            .iter()
            .all(|p| p.x == 0.0 && p.y == 0.0 && p.theta == 0.0));
    }
}

/// The closed-form metric with a local connection whose body motion has a closed form: either
/// pure translation with A = −(∇f, ∇h, 0) read as rows, so that x = f(r) − f(r₀) and
/// y = h(r) − h(r₀) for any shape path; or pure rotation with A = −(0, 0, ∇k), θ = k(r) − k(r₀).
/// (ξ = −A ṙ, so these signs make the pose the potentials' increments.)
struct Potential {
    rotate: bool,
}

fn f(r: [f64; 2]) -> f64 {
    r[0].sin() + 0.5 * r[1] * r[1]
}
fn h(r: [f64; 2]) -> f64 {
    r[0] * r[1]
}
fn k(r: [f64; 2]) -> f64 {
    0.3 * r[0] - 0.2 * r[1].sin()
}

impl Geometry<2> for Potential {
    fn info(&self) -> SystemInfo<2> {
        ClosedForm.info()
    }
    fn eval<S: Scalar>(
        &self,
        r: &[S; 2],
        level: Level,
        out: &mut GeometryJet<S, 2>,
    ) -> Result<(), GeometryError> {
        ClosedForm.eval(r, level, out)
    }
    fn connection<S: Scalar>(&self, r: &[S; 2]) -> [[S; 2]; 3] {
        let z = S::zero();
        if self.rotate {
            [[z, z], [z, z], [S::from_f64(-0.3), r[1].cos().scale(0.2)]]
        } else {
            [[-r[0].cos(), -r[1]], [-r[1], -r[0]], [z, z]]
        }
    }
}

fn row(v: &[f64]) -> [f64; 2] {
    [v[0], v[1]]
}

/// One solved transition per cost on the closed-form metric (its connection is zero; the
/// playback below swaps in [`Potential`], which has the same metric, so the same solution).
fn solved() -> Vec<(Gait<2>, Gait<2>, Transition)> {
    let (from, to) = gaits();
    [CostKind::Path, CostKind::Acceleration, CostKind::Torque]
        .into_iter()
        .map(|cost| {
            let opts = TransitionOptions::new(cost)
                .with_time_penalty(1.0)
                .with_samples(401);
            let tr =
                solve_transition(&Erased::<2, 2>(&ClosedForm), &from, 2.1, &to, &opts).unwrap();
            assert_eq!(tr.status, Status::Converged, "{cost:?}");
            (from.clone(), to.clone(), tr)
        })
        .collect()
}

#[test]
fn played_poses_match_closed_form_body_motion() {
    for (from, to, tr) in solved() {
        for rotate in [false, true] {
            let geom = Potential { rotate };
            let pb = play(&geom, &from, &to, &tr, 400).unwrap();
            let r0 = row(&pb.r[0]);
            let mut worst = 0.0_f64;
            for (p, r) in pb.pose.iter().zip(&pb.r) {
                let r = row(r);
                let exact = if rotate {
                    Pose {
                        x: 0.0,
                        y: 0.0,
                        theta: k(r) - k(r0),
                    }
                } else {
                    Pose {
                        x: f(r) - f(r0),
                        y: h(r) - h(r0),
                        theta: 0.0,
                    }
                };
                worst = worst
                    .max((p.x - exact.x).abs())
                    .max((p.y - exact.y).abs())
                    .max((p.theta - exact.theta).abs());
            }
            // Fourth-order rule on the Hermite interpolant, ~400 steps per cycle: the error is
            // O(1e-10) here (the old midpoint rules were O(1e-5)); a wrong or missing velocity
            // anywhere would be O(0.1).
            assert!(
                worst < 1e-8,
                "{:?}, rotate {rotate}: pose error {worst}",
                tr.cost_kind
            );
            // The body moved (the check is not vacuous).
            let reach = max_abs(
                pb.pose
                    .iter()
                    .map(|p| p.x.abs() + p.y.abs() + p.theta.abs()),
            );
            assert!(reach > 0.1, "reach {reach}");
        }
    }
}

#[test]
fn transition_samples_carry_their_velocity_and_poses_agree() {
    for (from, to, tr) in solved() {
        let traj = &tr.trajectory;
        // ṙ sampled from the ODE state is the derivative of the sampled r (central differences).
        let scale = max_abs(traj.rdot.iter().flatten().copied());
        for i in 1..traj.t.len() - 1 {
            let dt = traj.t[i + 1] - traj.t[i - 1];
            for j in 0..2 {
                let fd = (traj.r[i + 1][j] - traj.r[i - 1][j]) / dt;
                assert!(
                    (fd - traj.rdot[i][j]).abs() < 1e-3 * scale.max(1.0),
                    "{:?}: ṙ[{i}][{j}] = {} vs difference {fd}",
                    tr.cost_kind,
                    traj.rdot[i][j]
                );
            }
        }
        // The scenario's transition segment, seen from its start, is what `transition` reports.
        let geom = Potential { rotate: false };
        let pb = play(&geom, &from, &to, &tr, 50).unwrap();
        let alone = transition_poses(&geom, &tr).unwrap();
        let first = pb
            .segment
            .iter()
            .position(|s| *s == Segment::Transition)
            .unwrap();
        assert_eq!(pb.t[first], pb.window.unwrap()[0]);
        for (i, q) in alone.iter().enumerate() {
            let p = relative(pb.pose[first], pb.pose[first + i]);
            assert!(
                (p.x - q.x).abs() < 1e-12 && (p.y - q.y).abs() < 1e-12,
                "{p:?} vs {q:?}"
            );
            assert_eq!(pb.segment[first + i], Segment::Transition);
        }
        let d = pb.transition_displacement().unwrap();
        let e = alone.last().unwrap();
        assert!((d.x - e.x).abs() < 1e-12 && (d.y - e.y).abs() < 1e-12);
        // Junctions appear once per side, at the same time and shape.
        let [start, end] = pb.window.unwrap();
        for t in [start, end] {
            let at: Vec<usize> = (0..pb.t.len())
                .filter(|&i| (pb.t[i] - t).abs() < 1e-12)
                .collect();
            assert_eq!(at.len(), 2, "junction at {t}");
            for j in 0..2 {
                assert!((pb.r[at[0]][j] - pb.r[at[1]][j]).abs() < 1e-8);
            }
        }
    }
}

#[test]
fn a_failed_transition_plays_the_lead_only() {
    let (from, _) = gaits();
    let pb = play_lead(
        &Potential { rotate: true },
        &from,
        1.0,
        CostKind::Torque,
        100,
    )
    .unwrap();
    assert!(pb.window.is_none() && pb.transition_displacement().is_none());
    assert!(pb.segment.iter().all(|s| *s == Segment::Before));
    assert!((pb.t.last().unwrap() - (TAU + 1.0)).abs() < 1e-12);
    // One whole cycle is a sample, and the gait is periodic there: θ returns to its start.
    let i = pb.t.iter().position(|&t| (t - TAU).abs() < 1e-12).unwrap();
    assert!(pb.pose[i].theta.abs() < 1e-4);
    assert!(pb.cost.windows(2).all(|w| w[1] >= w[0]));
}
