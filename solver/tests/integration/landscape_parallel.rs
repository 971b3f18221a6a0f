//! The direct landscape's two halves (`RitzOptions::parallel`): on two threads and one after
//! the other they must give the same grid and the same answer, bit for bit. Checked on the
//! closed-form metric with the reference gaits, both spline costs, six start phases.

use crate::reference_gaits::reference_gaits;
use gaitspline_solver::testgeom::ClosedForm;
use gaitspline_solver::transition::{
    solve_transition, CostKind, RitzOptions, Search, Transition, TransitionOptions,
};
use gaitspline_solver::Erased;

fn solve(cost: CostKind, t0: f64, parallel: bool) -> Transition {
    let (from, to) = reference_gaits();
    let opts = TransitionOptions::new(cost)
        .with_samples(11)
        .with_search(Search::Ritz(RitzOptions {
            parallel,
            ..RitzOptions::default()
        }));
    solve_transition(&Erased::<2, 2>(&ClosedForm), &from, t0, &to, &opts).expect("valid input")
}

#[test]
fn two_threads_and_one_give_the_same_landscape_and_optimum() {
    for cost in [CostKind::Acceleration, CostKind::Torque] {
        for t0 in [0.0, 1.0, 2.0, 3.0, 4.0, 5.0] {
            let (a, b) = (solve(cost, t0, true), solve(cost, t0, false));
            let (la, lb) = (
                a.landscape.expect("landscape"),
                b.landscape.expect("landscape"),
            );
            let (va, vb): (Vec<f64>, Vec<f64>) = (
                la.value.iter().flatten().copied().collect(),
                lb.value.iter().flatten().copied().collect(),
            );
            assert_eq!(va.len(), vb.len(), "{cost:?} t0 = {t0}: grid sizes");
            let differ = va
                .iter()
                .zip(&vb)
                .position(|(x, y)| x.to_bits() != y.to_bits());
            assert!(
                differ.is_none(),
                "{cost:?} t0 = {t0}: grid value {differ:?} differs"
            );
            assert!(
                la.nodes_solved > 0 && la.nodes_solved == lb.nodes_solved,
                "{cost:?} t0 = {t0}: {} and {} nodes solved",
                la.nodes_solved,
                lb.nodes_solved
            );
            assert_eq!(a.status, b.status, "{cost:?} t0 = {t0}");
            assert_eq!(a.unknowns, b.unknowns, "{cost:?} t0 = {t0}: unknowns");
            assert_eq!(
                a.cost.to_bits(),
                b.cost.to_bits(),
                "{cost:?} t0 = {t0}: cost"
            );
        }
    }
}
