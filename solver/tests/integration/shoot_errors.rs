//! Non-convergence and invalid input are typed data, never panics.

use gaitspline_solver::geometry::{GeometryError, GeometryJet, Level, SystemInfo};
use gaitspline_solver::shoot::newton::{solve, DimensionMismatch, Method, NewtonOptions};
use gaitspline_solver::shoot::systems::{unbounded, SplineKind, SplineSystem};
use gaitspline_solver::testgeom::ClosedForm;
use gaitspline_solver::transition::{
    solve_transition, CostKind, FailureReason, Formulation, Status, TransitionError,
    TransitionOptions, MAX_SAMPLES, MAX_TF_STARTS,
};
use gaitspline_solver::Erased;
use gaitspline_solver::{Gait, Geometry, Scalar, Tolerances};
use std::cell::Cell;
use std::f64::consts::TAU;

fn gait(name: &str, centre: f64, radius: f64) -> Gait<2> {
    Gait {
        name: name.into(),
        period: TAU,
        offset: [centre, centre],
        cos: vec![[radius, radius]],
        sin: vec![[radius, -radius]],
    }
}

/// The closed-form metric, failing (not positive definite) in the band 0.45 < r₁ < 0.55, which
/// separates the two gaits below.
struct Walled;

impl Geometry<2> for Walled {
    fn info(&self) -> SystemInfo<2> {
        ClosedForm.info()
    }
    fn eval<S: Scalar>(
        &self,
        r: &[S; 2],
        level: Level,
        out: &mut GeometryJet<S, 2>,
    ) -> Result<(), GeometryError> {
        if r[0].re() > 0.45 && r[0].re() < 0.55 {
            return Err(GeometryError::NotPositiveDefinite {
                which: "metric",
                pivot: 0,
                value: -1.0,
            });
        }
        ClosedForm.eval(r, level, out)
    }
    fn connection<S: Scalar>(&self, r: &[S; 2]) -> [[S; 2]; 3] {
        ClosedForm.connection(r)
    }
}

#[test]
fn iteration_limit_is_reported() {
    let (from, to) = (gait("a", -0.35, 0.5), gait("b", 0.85, 0.3));
    let opts = TransitionOptions::new(CostKind::Torque)
        .with_time_penalty(1.0)
        .with_max_iterations(1)
        .with_tf_starts(2)
        .with_continuation(false);
    let tr = solve_transition(&Erased::<2, 2>(&ClosedForm), &from, 0.5, &to, &opts).unwrap();
    match tr.status {
        Status::NotConverged { reason } => assert!(
            matches!(
                reason,
                FailureReason::IterationLimit | FailureReason::LineSearchFailed
            ),
            "{reason:?}"
        ),
        Status::Converged => panic!("one iteration cannot converge"),
    }
    assert!(tr.method.is_none());
    assert!(tr.iterations >= 1 && tr.rhs_evals > 0);
}

#[test]
fn geometry_failure_is_reported_not_panicked() {
    // The gaits lie on both sides of the wall: every shot fails in the geometry.
    let (from, to) = (gait("a", 0.0, 0.3), gait("b", 1.0, 0.2));
    for cost in [CostKind::Path, CostKind::Acceleration] {
        let opts = TransitionOptions::new(cost)
            .with_time_penalty(1.0)
            .with_tf_starts(3);
        let tr = solve_transition(&Erased::<2, 2>(&Walled), &from, 0.0, &to, &opts).unwrap();
        assert!(
            matches!(tr.status, Status::NotConverged { .. }),
            "{cost:?}: {:?}",
            tr.status
        );
        let json = serde_json::to_string(&tr).unwrap();
        assert!(json.contains("NotConverged"));
    }
}

#[test]
fn invalid_options_are_typed_errors() {
    let (from, to) = (gait("a", -0.35, 0.5), gait("b", 0.85, 0.3));
    let cases = [
        (
            TransitionOptions::new(CostKind::Torque).with_time_penalty(-1.0),
            "time_penalty",
        ),
        // c > 0 (docs/splines.md §4.1): zero and non-finite penalties are rejected too
        (
            TransitionOptions::new(CostKind::Torque).with_time_penalty(0.0),
            "time_penalty",
        ),
        (
            TransitionOptions::new(CostKind::Acceleration).with_time_penalty(f64::NAN),
            "time_penalty",
        ),
        (
            TransitionOptions::new(CostKind::Acceleration).with_time_penalty(f64::INFINITY),
            "time_penalty",
        ),
        // counts that size allocations are bounded
        (
            TransitionOptions::new(CostKind::Path).with_samples(MAX_SAMPLES + 1),
            "samples",
        ),
        (
            TransitionOptions::new(CostKind::Path).with_tf_starts(MAX_TF_STARTS + 1),
            "tf_starts",
        ),
        (
            TransitionOptions::new(CostKind::Torque).with_fixed_duration(0.0),
            "fixed_duration",
        ),
        (
            TransitionOptions::new(CostKind::Acceleration).with_samples(1),
            "samples",
        ),
        (
            TransitionOptions::new(CostKind::Acceleration).with_metric_scale(f64::NAN),
            "metric_scale",
        ),
    ];
    for (opts, name) in cases {
        match solve_transition(&Erased::<2, 2>(&ClosedForm), &from, 0.0, &to, &opts) {
            Err(TransitionError::InvalidOption { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: {other:?}"),
        }
    }
    let opts = TransitionOptions::new(CostKind::Path);
    assert!(matches!(
        solve_transition(&Erased::<2, 2>(&ClosedForm), &from, f64::NAN, &to, &opts),
        Err(TransitionError::InvalidOption { name: "t0", .. })
    ));
    // the paper formulation has no geodesic problem: rejected, not solved as a geodesic
    let opts = TransitionOptions::new(CostKind::Path).with_formulation(Formulation::Paper);
    assert_eq!(
        solve_transition(&Erased::<2, 2>(&ClosedForm), &from, 0.0, &to, &opts),
        Err(TransitionError::FormulationUnsupported {
            cost: CostKind::Path,
            formulation: Formulation::Paper
        })
    );
}

#[test]
fn dual_dimension_must_match_the_unknowns() {
    let to = gait("b", 0.85, 0.3);
    let sys = SplineSystem {
        geom: &ClosedForm,
        control_bound: None,
        kind: SplineKind::Cubic,
        flags: Default::default(),
        x0: [0.0; 2],
        v0: [0.1; 2],
        target: &to,
        c: 1.0,
        fixed_duration: None,
        fixed_phase: None,
        tol: Tolerances::default(),
        x_box: unbounded(),
        w_x: 1.0,
        w_v: 1.0,
        w_h: 1.0,
        t_max: 100.0,
        evals: Cell::new(0),
        last_cost: Cell::new(f64::NAN),
    };
    let z0 = [3.0, 3.0, 0.0, 0.0, 0.0, 0.0];
    let err = solve::<_, 5>(&sys, &z0[..5], &NewtonOptions::new(Method::Newton)).unwrap_err();
    assert_eq!(err, DimensionMismatch { m: 5, unknowns: 6 });
    assert!(solve::<_, 6>(&sys, &z0, &NewtonOptions::new(Method::Newton)).is_ok());
}
