//! The joint-limit flags are decided on the integration, not on the reported samples.
//!
//! The two-basin problem (flat plane, `flat_oracle`): from t₀ = 0 the optimal cubic overshoots
//! the ellipse's top between the first and the last of three output samples. In flat space the
//! path is a cubic Hermite curve per coordinate, so its exact range follows in closed form from
//! the returned (t_f, T). A limit between the samples' largest y and the path's true largest y
//! must be reported as left; one just above the true largest must not. A flag read from the
//! three samples fails the first check.

use crate::flat_oracle::{hermite_range, state, two_basin_gaits as gaits};
use gaitspline_solver::testgeom::FlatCartesian;
use gaitspline_solver::transition::{solve_transition, CostKind, Status, TransitionOptions};
use gaitspline_solver::Erased;

const C: f64 = 49.962;

fn solve(upper: Option<f64>) -> gaitspline_solver::transition::Transition {
    let (from, to) = gaits();
    let mut opts = TransitionOptions::new(CostKind::Acceleration)
        .with_time_penalty(C)
        .with_samples(3);
    if let Some(u) = upper {
        opts = opts.with_joint_limits(vec![[-2.0, 2.0], [-2.0, u]]);
    }
    solve_transition(&Erased::<2, 2>(&FlatCartesian::<2>), &from, 0.0, &to, &opts).unwrap()
}

#[test]
fn an_excursion_between_output_samples_is_flagged() {
    let (from, to) = gaits();
    let free = solve(None);
    assert_eq!(free.status, Status::Converged);
    let (x0, v0) = state(&from, 0.0);
    let (x1, v1) = state(&to, free.t_f);
    let (_, y_max) = hermite_range(x0[1], v0[1], x1[1], v1[1], free.duration);
    let sampled_max = free
        .trajectory
        .r
        .iter()
        .map(|r| r[1])
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(free.trajectory.r.len(), 3);
    // the case must be one where three samples miss the peak
    assert!(
        y_max - sampled_max > 1e-3,
        "the samples' largest y {sampled_max} must be well below the path's {y_max}"
    );
    let between = solve(Some(0.5 * (y_max + sampled_max)));
    assert!((between.objective - free.objective).abs() < 1e-12 * free.objective);
    assert!(
        between.leaves_joint_limits,
        "a limit at {} below the path's peak {y_max} must be reported as left",
        0.5 * (y_max + sampled_max)
    );
    let chosen = between.local_optima.iter().find(|o| o.chosen).unwrap();
    assert!(chosen.leaves_joint_limits);
    let above = solve(Some(y_max + 1e-6));
    assert!(
        !above.leaves_joint_limits,
        "a limit above the path's peak {y_max} is not left"
    );
}
