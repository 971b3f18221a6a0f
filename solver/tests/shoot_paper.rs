//! The paper's penalty formulation: it is minimized (F does not exceed its value at the start,
//! the well-posed optimum), its boundary error is reported, and it is never called converged
//! while that error is not small.

use gaitspline_solver::testgeom::ClosedForm;
use gaitspline_solver::transition::{
    solve_transition, CostKind, FailureReason, Formulation, Status, TransitionOptions,
};

#[path = "support/reference_gaits.rs"]
mod reference_gaits;
use reference_gaits::reference_gaits as gaits;

#[test]
fn paper_formulation_is_minimized_and_reports_its_boundary_error() {
    let (from, to) = gaits();
    for cost in [CostKind::Acceleration, CostKind::Torque] {
        let wp_opts = TransitionOptions::new(cost).with_time_penalty(1.0);
        let wp = solve_transition(&ClosedForm, &from, 0.0, &to, &wp_opts).unwrap();
        assert_eq!(wp.status, Status::Converged);
        let opts = wp_opts.clone().with_formulation(Formulation::Paper);
        let tr = solve_transition(&ClosedForm, &from, 0.0, &to, &opts).unwrap();
        assert_eq!(tr.formulation, Formulation::Paper);
        // At the well-posed optimum the boundary error is ~0, so F = J there.
        assert!(
            tr.objective <= wp.cost * (1.0 + 1e-12),
            "{cost:?}: F {} > {}",
            tr.objective,
            wp.cost
        );
        let be: f64 = tr.boundary_residual.iter().fold(0.0, |m, x| m.max(x.abs()));
        assert_eq!(be, tr.boundary_error);
        // F = |Δx| + |Δv| + J must match the reported pieces.
        let n = tr.boundary_residual.len() / 2;
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let f = norm(&tr.boundary_residual[..n]) + norm(&tr.boundary_residual[n..]) + tr.cost;
        assert!(
            (f - tr.objective).abs() < 1e-8 * f.max(1.0),
            "{cost:?}: {f} vs {}",
            tr.objective
        );
        println!(
            "{cost:?}: paper F {} (J {}, T {}, boundary error {:e}) vs well-posed J {} T {}; {:?}",
            tr.objective, tr.cost, tr.duration, tr.boundary_error, wp.cost, wp.duration, tr.status
        );
        match &tr.status {
            Status::Converged => assert!(tr.boundary_error < 1e-6),
            Status::NotConverged { reason } => {
                assert!(
                    matches!(reason, FailureReason::ConstraintViolation { .. }),
                    "{reason:?}"
                );
                assert!(tr.boundary_error >= 1e-6);
            }
        }
    }
}
