//! The status rules, each forced: limits are honoured by geodesics too, `within_limits` picks the
//! best admissible optimum or says that none is, and every local optimum reported carries its
//! own recomputed residual.

use gaitspline_solver::geometry::{GeometryError, GeometryJet, Level, SystemInfo};
use gaitspline_solver::testgeom::FlatCartesian;
use gaitspline_solver::transition::{
    solve_transition, CostKind, FailureReason, Formulation, RitzOptions, Search, Status,
    TransitionOptions,
};
use gaitspline_solver::Erased;
use gaitspline_solver::{Geometry, Scalar};

// the two-basin problem of `landscape_two_basins.rs`: a small circle off-centre inside an
// ellipse; the nearer basin lies toward +x
use crate::flat_oracle::two_basin_gaits as gaits;

/// The flat plane with joint limits `[lo, hi]` on the first coordinate (the second is free).
struct Limited([f64; 2]);

impl Geometry<2> for Limited {
    fn info(&self) -> SystemInfo<2> {
        SystemInfo {
            joint_limits: Some([self.0, [-100.0, 100.0]]),
            ..FlatCartesian::<2>.info()
        }
    }
    fn eval<S: Scalar>(
        &self,
        r: &[S; 2],
        level: Level,
        out: &mut GeometryJet<S, 2>,
    ) -> Result<(), GeometryError> {
        FlatCartesian::<2>.eval(r, level, out)
    }
    fn connection<S: Scalar>(&self, r: &[S; 2]) -> [[S; 2]; 3] {
        FlatCartesian::<2>.connection(r)
    }
}

#[test]
fn path_transitions_honour_enforced_joint_limits() {
    let (from, to) = gaits();
    // limits so tight that the start itself is outside: no admissible transition exists
    let opts = TransitionOptions::new(CostKind::Path)
        .with_samples(21)
        .with_enforce_limits(true);
    let tr = solve_transition(
        &Erased::<2, 2>(&Limited([-0.1, 0.1])),
        &from,
        0.0,
        &to,
        &opts,
    )
    .unwrap();
    assert!(tr.leaves_joint_limits);
    assert_eq!(
        tr.status,
        Status::NotConverged {
            reason: FailureReason::ConstraintViolation {
                what: "joint limits".into()
            }
        }
    );
    // without enforcement the same transition is converged and flagged
    let free = TransitionOptions::new(CostKind::Path).with_samples(21);
    let tr = solve_transition(
        &Erased::<2, 2>(&Limited([-0.1, 0.1])),
        &from,
        0.0,
        &to,
        &free,
    )
    .unwrap();
    assert_eq!(tr.status, Status::Converged);
    assert!(tr.leaves_joint_limits);
}

#[test]
fn within_limits_says_when_no_optimum_is_admissible() {
    let (from, to) = gaits();
    let opts = TransitionOptions::new(CostKind::Acceleration)
        .with_time_penalty(49.962)
        .with_samples(11)
        .with_within_limits(true);
    let tr = solve_transition(
        &Erased::<2, 2>(&Limited([-0.1, 0.1])),
        &from,
        0.0,
        &to,
        &opts,
    )
    .unwrap();
    assert!(tr.local_optima.iter().all(|o| o.leaves_joint_limits));
    assert_eq!(
        tr.status,
        Status::NotConverged {
            reason: FailureReason::NoOptimumWithinLimits
        }
    );
    assert_eq!(tr.local_optima.iter().filter(|o| o.chosen).count(), 1);
}

/// The lowest α₁ along a transition (every sample finite).
fn lowest(tr: &gaitspline_solver::Transition) -> f64 {
    let xs: Vec<f64> = tr.trajectory.r.iter().map(|r| r[0]).collect();
    assert!(!xs.is_empty() && xs.iter().all(|x| x.is_finite()), "{xs:?}");
    xs.into_iter().fold(f64::INFINITY, f64::min)
}

#[test]
fn within_limits_prefers_the_admissible_optimum() {
    let (from, to) = gaits();
    let base = TransitionOptions::new(CostKind::Acceleration)
        .with_time_penalty(49.962)
        .with_samples(11);
    // a lower limit on α₁ so that the landscape's two basins differ in admissibility: the best
    // optimum ends toward −α₁ (t_f ≈ 0.43), the other toward +α₁ (t_f ≈ 0.99); find the best
    // first, then put the limit just inside its excursion
    let best =
        solve_transition(&Erased::<2, 2>(&FlatCartesian::<2>), &from, 0.0, &to, &base).unwrap();
    assert_eq!(best.status, Status::Converged);
    assert!(best.local_optima.len() >= 2, "{:?}", best.local_optima);
    let lim = [0.98 * lowest(&best), 100.0];
    let tr = solve_transition(
        &Erased::<2, 2>(&Limited(lim)),
        &from,
        0.0,
        &to,
        &base.with_within_limits(true),
    )
    .unwrap();
    // an admissible optimum exists (the shallower basin): it must be found and reported
    assert_eq!(tr.status, Status::Converged, "{:?}", tr.local_optima);
    let chosen: Vec<_> = tr.local_optima.iter().filter(|o| o.chosen).collect();
    assert_eq!(chosen.len(), 1);
    assert!(!chosen[0].leaves_joint_limits);
    assert!(!tr.leaves_joint_limits);
    assert!(
        tr.objective > best.objective,
        "a worse but admissible optimum"
    );
}

/// With `within_limits` every local minimum is polished, not only the `polish` best: here only
/// one would be, and it leaves the limits (the admissible optimum is the second basin).
#[test]
fn within_limits_considers_every_local_minimum() {
    let (from, to) = gaits();
    let base = TransitionOptions::new(CostKind::Acceleration)
        .with_time_penalty(49.962)
        .with_samples(11);
    let best =
        solve_transition(&Erased::<2, 2>(&FlatCartesian::<2>), &from, 0.0, &to, &base).unwrap();
    assert_eq!(best.status, Status::Converged);
    let lim = [0.98 * lowest(&best), 100.0];
    let one = base
        .with_search(Search::Ritz(RitzOptions {
            polish: 1,
            ..RitzOptions::default()
        }))
        .with_within_limits(true);
    let tr = solve_transition(&Erased::<2, 2>(&Limited(lim)), &from, 0.0, &to, &one).unwrap();
    assert_eq!(tr.status, Status::Converged, "{:?}", tr.local_optima);
    assert!(!tr.leaves_joint_limits);
    assert!(tr.objective > best.objective);
    assert!(tr.local_optima.iter().any(|o| o.leaves_joint_limits));
}

/// The paper formulation is judged by the same rule: enforced limits and `within_limits` are
/// not dropped when its boundary-error test replaces the square system's residual. (On these
/// test problems its BFGS stops on a failed line search before meeting its own test, which is
/// a solver failure and stays the reason; a result that met the test and leaves the limits must
/// say so.)
#[test]
fn paper_formulation_keeps_the_limit_rules() {
    let (from, to) = gaits();
    let paper = TransitionOptions::new(CostKind::Acceleration)
        .with_time_penalty(49.962)
        .with_samples(11)
        .with_formulation(Formulation::Paper);
    // limits so tight that the start itself is outside: nothing admissible exists
    let limited = Erased::<2, 2>(&Limited([-0.1, 0.1]));
    for (opts, expected) in [
        (
            paper.clone().with_within_limits(true),
            FailureReason::NoOptimumWithinLimits,
        ),
        (
            paper.clone().with_enforce_limits(true),
            FailureReason::ConstraintViolation {
                what: "joint limits".into(),
            },
        ),
    ] {
        let tr = solve_transition(&limited, &from, 0.0, &to, &opts).unwrap();
        assert!(tr.leaves_joint_limits);
        let Status::NotConverged { reason } = &tr.status else {
            panic!("a transition that leaves the limits reported converged: {tr:?}")
        };
        assert!(
            *reason == expected
                || matches!(
                    reason,
                    FailureReason::MinimizerStopped { .. } | FailureReason::BoundaryError { .. }
                ),
            "{reason:?}"
        );
        // the optimum's own flag: the same rule
        let chosen = tr.local_optima.iter().find(|o| o.chosen).unwrap();
        assert!(!chosen.converged || opts.within_limits);
        if opts.enforce_limits {
            assert!(tr.local_optima.iter().all(|o| !o.converged));
        }
    }
}

/// `LocalOptimum::converged` is the transition's own rule: an optimum that breaks an enforced
/// limit is not converged, whatever its residual.
#[test]
fn local_optima_are_judged_by_the_status_rule() {
    let (from, to) = gaits();
    let opts = TransitionOptions::new(CostKind::Acceleration)
        .with_time_penalty(49.962)
        .with_samples(11)
        .with_enforce_limits(true);
    let tr = solve_transition(
        &Erased::<2, 2>(&Limited([-0.1, 0.1])),
        &from,
        0.0,
        &to,
        &opts,
    )
    .unwrap();
    assert!(!tr.local_optima.is_empty());
    assert!(tr.local_optima.iter().all(|o| o.leaves_joint_limits));
    assert!(
        tr.local_optima
            .iter()
            .all(|o| o.residual_norm < 1e-10 && !o.converged),
        "{:?}",
        tr.local_optima
    );
    assert_eq!(
        tr.status,
        Status::NotConverged {
            reason: FailureReason::ConstraintViolation {
                what: "joint limits".into()
            }
        }
    );
    let chosen = tr.local_optima.iter().find(|o| o.chosen).unwrap();
    assert!((chosen.value - tr.objective).abs() <= 1e-9 * tr.objective);
}

#[test]
fn every_local_optimum_carries_its_recomputed_residual() {
    let (from, to) = gaits();
    let opts = TransitionOptions::new(CostKind::Acceleration)
        .with_time_penalty(49.962)
        .with_samples(11);
    let tr = solve_transition(
        &Erased::<2, 2>(&FlatCartesian::<2>),
        &from,
        0.25,
        &to,
        &opts,
    )
    .unwrap();
    assert_eq!(tr.status, Status::Converged);
    for (k, o) in tr.local_optima.iter().enumerate() {
        assert!(o.converged == (o.residual_norm < 1e-10), "{o:?}");
        if k > 0 {
            assert!(o.value >= tr.local_optima[k - 1].value, "sorted best first");
        }
    }
    let chosen = tr.local_optima.iter().find(|o| o.chosen).unwrap();
    assert_eq!(chosen.value, tr.local_optima[0].value);
    assert!((chosen.value - tr.objective).abs() <= 1e-9 * tr.objective);
}
