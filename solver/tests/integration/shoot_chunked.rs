//! Chunked forward mode: solving with fewer dual lanes than unknowns gives the same Jacobians,
//! hence the same iterations and the same optimum, as the full width — only more dual
//! evaluations. This is what lets a large emitted geometry be compiled for one dual type.

use crate::reference_gaits;

use gaitspline_solver::testgeom::ClosedForm;
use gaitspline_solver::transition::{
    solve_transition_lanes, CostKind, Status, Transition, TransitionError, TransitionOptions,
};

fn solve<const MG: usize, const MS: usize>(cost: CostKind, t0: f64) -> Transition {
    let (from, to) = reference_gaits::reference_gaits();
    let mut opts = TransitionOptions::new(cost).with_samples(21);
    if cost != CostKind::Path {
        opts = opts.with_time_penalty(0.05);
    }
    solve_transition_lanes::<_, 2, MG, MS>(&ClosedForm, &from, t0, &to, &opts).expect("valid")
}

fn same(full: &Transition, chunked: &Transition, label: &str) {
    assert_eq!(full.status, Status::Converged, "{label}: {:?}", full.status);
    assert_eq!(chunked.status, full.status, "{label}");
    // Identical Jacobians give identical iterates: equality, not a tolerance.
    assert_eq!(chunked.t_f, full.t_f, "{label}: t_f");
    assert_eq!(chunked.duration, full.duration, "{label}: T");
    assert_eq!(chunked.objective, full.objective, "{label}: objective");
    assert_eq!(chunked.iterations, full.iterations, "{label}: iterations");
    assert!(
        chunked.rhs_evals > full.rhs_evals,
        "{label}: {} chunked vs {} full right-hand-side evaluations",
        chunked.rhs_evals,
        full.rhs_evals
    );
}

#[test]
fn geodesic_in_chunks_equals_full_width() {
    let full = solve::<3, 6>(CostKind::Path, 1.0);
    same(&full, &solve::<1, 6>(CostKind::Path, 1.0), "path, 1 lane");
    same(&full, &solve::<2, 6>(CostKind::Path, 1.0), "path, 2 lanes");
}

#[test]
fn splines_in_chunks_equal_full_width() {
    for cost in [CostKind::Acceleration, CostKind::Torque] {
        let full = solve::<3, 6>(cost, 2.0);
        same(
            &full,
            &solve::<3, 4>(cost, 2.0),
            &format!("{cost:?}, 4 lanes"),
        );
        same(
            &full,
            &solve::<3, 3>(cost, 2.0),
            &format!("{cost:?}, 3 lanes"),
        );
    }
}

#[test]
fn widths_outside_one_to_full_are_rejected() {
    let (from, to) = reference_gaits::reference_gaits();
    let opts = TransitionOptions::new(CostKind::Acceleration);
    for r in [
        solve_transition_lanes::<_, 2, 0, 6>(&ClosedForm, &from, 1.0, &to, &opts),
        solve_transition_lanes::<_, 2, 3, 10>(&ClosedForm, &from, 1.0, &to, &opts),
        solve_transition_lanes::<_, 2, 4, 6>(&ClosedForm, &from, 1.0, &to, &opts),
    ] {
        assert!(
            matches!(r, Err(TransitionError::UnsupportedDimension(2))),
            "{r:?}"
        );
    }
}
