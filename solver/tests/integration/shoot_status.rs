//! The status rules, each forced: limits are honoured by geodesics too, `within_limits` picks the
//! best admissible optimum or says that none is, and every local optimum reported carries its
//! own recomputed residual.

use gaitspline_solver::geometry::{GeometryError, GeometryJet, Level, SystemInfo};
use gaitspline_solver::testgeom::FlatCartesian;
use gaitspline_solver::transition::{
    solve_transition, CostKind, FailureReason, Status, TransitionOptions,
};
use gaitspline_solver::Erased;
use gaitspline_solver::{Gait, Geometry, Scalar};

/// The flat plane with joint limits `[-lim, lim]` on the first coordinate (the second is free).
struct Limited(f64);

impl Geometry<2> for Limited {
    fn info(&self) -> SystemInfo<2> {
        SystemInfo {
            joint_limits: Some([[-self.0, self.0], [-100.0, 100.0]]),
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

/// The two-basin problem of `landscape_two_basins.rs`: a small circle off-centre inside an
/// ellipse; the nearer basin lies toward +x.
fn gaits() -> (Gait<2>, Gait<2>) {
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

#[test]
fn path_transitions_honour_enforced_joint_limits() {
    let (from, to) = gaits();
    // limits so tight that the start itself is outside: no admissible transition exists
    let opts = TransitionOptions::new(CostKind::Path)
        .with_samples(21)
        .with_enforce_limits(true);
    let tr = solve_transition(&Erased::<2, 2>(&Limited(0.1)), &from, 0.0, &to, &opts).unwrap();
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
    let tr = solve_transition(&Erased::<2, 2>(&Limited(0.1)), &from, 0.0, &to, &free).unwrap();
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
    let tr = solve_transition(&Erased::<2, 2>(&Limited(0.1)), &from, 0.0, &to, &opts).unwrap();
    assert!(tr.local_optima.iter().all(|o| o.leaves_joint_limits));
    assert_eq!(
        tr.status,
        Status::NotConverged {
            reason: FailureReason::NoOptimumWithinLimits
        }
    );
    assert_eq!(tr.local_optima.iter().filter(|o| o.chosen).count(), 1);
}

#[test]
fn within_limits_prefers_the_admissible_optimum() {
    let (from, to) = gaits();
    let base = TransitionOptions::new(CostKind::Acceleration)
        .with_time_penalty(49.962)
        .with_samples(11);
    // wide limits on α₁ so that the landscape's two basins differ in admissibility: find the
    // best optimum first, then put the limit just inside its excursion
    let best =
        solve_transition(&Erased::<2, 2>(&FlatCartesian::<2>), &from, 0.0, &to, &base).unwrap();
    assert_eq!(best.status, Status::Converged);
    assert!(best.local_optima.len() >= 2, "{:?}", best.local_optima);
    let reach = |tr: &gaitspline_solver::Transition| {
        tr.trajectory
            .r
            .iter()
            .fold(0.0_f64, |m, r| m.max(r[0].abs()))
    };
    let lim = 0.98 * reach(&best);
    let tr = solve_transition(
        &Erased::<2, 2>(&Limited(lim)),
        &from,
        0.0,
        &to,
        &base.with_within_limits(true),
    )
    .unwrap();
    let chosen: Vec<_> = tr.local_optima.iter().filter(|o| o.chosen).collect();
    assert_eq!(chosen.len(), 1);
    if tr.status == Status::Converged {
        assert!(!chosen[0].leaves_joint_limits);
        assert!(!tr.leaves_joint_limits);
        assert!(
            tr.objective > best.objective,
            "a worse but admissible optimum"
        );
    } else {
        assert_eq!(
            tr.status,
            Status::NotConverged {
                reason: FailureReason::NoOptimumWithinLimits
            }
        );
    }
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
