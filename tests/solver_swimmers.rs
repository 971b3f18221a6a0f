//! The shooting solver on the real three-link swimmers (generated geometry), forward → turning
//! with the bundled gaits, at the paper's 12 start phases: at least 11 of 12 must converge for
//! every cost. Prints which method carried each case.

use gaitspline_generated::{ThreeLinkPerfect, ThreeLinkViscous};
use gaitspline_solver::transition::{solve_transition_lanes, CostKind, Status, TransitionOptions};
use gaitspline_solver::{Gait, GaitLibrary, Geometry};

fn gaits() -> (Gait<2>, Gait<2>) {
    let lib = GaitLibrary::bundled_three_link();
    (lib.get("forward").unwrap(), lib.get("turning").unwrap())
}

fn sweep<G: Geometry<2>>(geom: &G, cost: CostKind) -> usize {
    let (from, to) = gaits();
    let opts = TransitionOptions::new(cost).with_samples(21);
    let mut converged = 0;
    for k in 0..12 {
        let t0 = from.period * k as f64 / 12.0;
        let tr =
            solve_transition_lanes::<G, 2, 3, 6>(geom, &from, t0, &to, &opts).expect("valid input");
        let ok = tr.status == Status::Converged;
        if ok {
            converged += 1;
            assert!(
                tr.boundary_error < 1e-9,
                "{cost:?} t0 = {t0}: boundary error {:e}",
                tr.boundary_error
            );
            assert!(
                tr.h_drift < 1e-8,
                "{cost:?} t0 = {t0}: H drift {:e}",
                tr.h_drift
            );
        }
        println!(
            "{} {cost:?} t0 = {t0:.4}: {:?} t_f {:.5} T {:.5} cost {:.6e} c {:.3e} method {:?} starts {} found {} iters {} evals {} limits {}",
            geom.info().name,
            tr.status,
            tr.t_f,
            tr.duration,
            tr.cost,
            tr.time_penalty,
            tr.method.map(|m| (m.strategy, m.iteration, m.start)),
            tr.starts_tried,
            tr.solutions_found,
            tr.iterations,
            tr.rhs_evals,
            tr.leaves_joint_limits,
        );
    }
    println!("{} {cost:?}: {converged}/12 converged", geom.info().name);
    converged
}

#[test]
fn viscous_path_optimal_converges() {
    assert!(sweep(&ThreeLinkViscous, CostKind::Path) >= 11);
}

#[test]
fn perfect_acceleration_optimal_converges() {
    assert!(sweep(&ThreeLinkPerfect, CostKind::Acceleration) >= 11);
}

#[test]
fn perfect_torque_optimal_converges() {
    assert!(sweep(&ThreeLinkPerfect, CostKind::Torque) >= 11);
}
