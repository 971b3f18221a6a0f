//! The paper's penalty formulation, started the way the paper would (from the best-ranked
//! Hermite guess, not from the well-posed optimum), beside the well-posed default: what it
//! reaches is reported honestly — its objective F = |Δx| + |Δv| + J matches the reported pieces,
//! it is called converged only when BFGS met its stopping test and the boundary error is below
//! 1e-6, and otherwise it carries its own reason.

use gaitspline_solver::testgeom::ClosedForm;
use gaitspline_solver::transition::{
    solve_transition, CostKind, FailureReason, Formulation, Status, TransitionOptions,
};
use gaitspline_solver::Erased;

use crate::reference_gaits;
use gaitspline_solver::shoot::newton::max_abs;
use reference_gaits::reference_gaits as gaits;

#[test]
fn paper_formulation_reports_what_it_reaches() {
    let (from, to) = gaits();
    for cost in [CostKind::Acceleration, CostKind::Torque] {
        let wp_opts = TransitionOptions::new(cost).with_time_penalty(1.0);
        let wp = solve_transition(&Erased::<2, 2>(&ClosedForm), &from, 0.0, &to, &wp_opts).unwrap();
        assert_eq!(wp.status, Status::Converged);
        let opts = wp_opts.clone().with_formulation(Formulation::Paper);
        let tr = solve_transition(&Erased::<2, 2>(&ClosedForm), &from, 0.0, &to, &opts).unwrap();
        assert_eq!(tr.formulation, Formulation::Paper);
        let be = max_abs(tr.boundary_residual.iter().copied());
        assert_eq!(be, tr.boundary_error);
        let n = tr.boundary_residual.len() / 2;
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let f = norm(&tr.boundary_residual[..n]) + norm(&tr.boundary_residual[n..]) + tr.cost;
        assert!(
            (f - tr.objective).abs() < 1e-8 * f.max(1.0),
            "{cost:?}: {f} vs {}",
            tr.objective
        );
        println!(
            "{cost:?}: paper F {:.6} (J {:.6}, T {:.4}, boundary error {:.2e}, {:?}) | \
             well-posed J {:.6} T {:.4} J+cT {:.6}",
            tr.objective,
            tr.cost,
            tr.duration,
            tr.boundary_error,
            tr.status,
            wp.cost,
            wp.duration,
            wp.objective
        );
        match &tr.status {
            Status::Converged => assert!(tr.boundary_error < 1e-6),
            Status::NotConverged { reason } => assert!(
                matches!(
                    reason,
                    FailureReason::BoundaryError { .. } | FailureReason::MinimizerStopped { .. }
                ),
                "{reason:?}"
            ),
        }
        if tr.boundary_error >= 1e-6 {
            assert_ne!(tr.status, Status::Converged);
        }
    }
}
