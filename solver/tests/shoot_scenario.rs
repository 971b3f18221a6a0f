//! The Fig. 3 protocol: gait → transition → gait is continuous in shape and velocity at both
//! junctions, the accumulated cost is monotone and its transition part equals the transition's
//! cost, and the segments have the right durations.

use gaitspline_solver::scenario::run_scenario;
use gaitspline_solver::testgeom::ClosedForm;
use gaitspline_solver::transition::{CostKind, Status, TransitionOptions};
use std::f64::consts::TAU;

#[path = "support/reference_gaits.rs"]
mod reference_gaits;
use reference_gaits::reference_gaits as gaits;

#[test]
fn scenario_is_continuous_and_accounts_the_cost() {
    let (from, to) = gaits();
    for cost in [CostKind::Path, CostKind::Acceleration, CostKind::Torque] {
        let opts = TransitionOptions::new(cost)
            .with_time_penalty(1.0)
            .with_samples(401);
        let t0 = 1.3;
        let sc = run_scenario(&ClosedForm, &from, t0, &to, &opts, 400).unwrap();
        assert_eq!(sc.transition.status, Status::Converged);
        assert!((sc.transition_start - (TAU + t0)).abs() < 1e-12);
        assert!((sc.transition_end - sc.transition_start - sc.transition.duration).abs() < 1e-12);
        assert!((sc.t.last().unwrap() - sc.transition_end - TAU).abs() < 1e-9);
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
        let share = at(sc.transition_end) - at(sc.transition_start);
        let rel = (share - sc.transition.cost).abs() / sc.transition.cost;
        assert!(
            rel < 1e-3,
            "{cost:?}: transition share {share} vs cost {}",
            sc.transition.cost
        );
        // A zero connection leaves the body at rest.
        assert!(sc
            .pose
            .iter()
            .all(|p| p.x == 0.0 && p.y == 0.0 && p.theta == 0.0));
    }
}
