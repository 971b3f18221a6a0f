//! The legacy shot scan of the geodesics ([`Search::Landscape`](crate::transition::Search)):
//! `L(t_f)`, the length of the shot geodesic from the start shape to `φ_d(t_f)`, a two-point
//! problem in the initial velocity (`GeodesicSystem::fixed_phase`) solved by the shot
//! landscape's [`NodeSolver`]. It stalls where a branch of geodesics folds, which the direct
//! scan (`grid::geodesic`) cannot (docs/solver.md §0).

use crate::geometry::Geometry;
use crate::shoot::systems::GeodesicSystem;
use crate::shoot::System;
use crate::transition::candidate::Candidate;
use crate::transition::landscape::{local_minima, Landscape};
use crate::transition::legacy::node::{NodeSolver, NODE_ITERATIONS};
use crate::transition::options::LandscapeOptions;
use crate::transition::report::TransitionError;
use crate::transition::setup::geodesic::GeodesicSetup;
use crate::transition::tolerances::{Stage, NODE_RESIDUAL};
use core::cell::Cell;

/// The scan of `L(t_f)` over the landscape's columns (twice as many as the spline grid's: a
/// geodesic node is cheap). Returns the landscape (one row, physical lengths) and the unknowns
/// of its local minima, best first.
pub(crate) fn shot_scan<G: Geometry<N>, const N: usize, const M: usize>(
    setup: &GeodesicSetup<'_, G, N>,
    lo: &LandscapeOptions,
    lambda: f64,
    evals: &Cell<usize>,
) -> Result<(Landscape, Vec<Candidate>), TransitionError> {
    let period = setup.sys.target.period;
    let n = 2 * lo.tf_points.max(1);
    let tf: Vec<f64> = (0..n).map(|i| period * i as f64 / n as f64).collect();
    let mut value = vec![f64::NAN; n];
    let mut zs: Vec<Option<Vec<f64>>> = vec![None; n];
    let mut solver = NodeSolver::new(NODE_RESIDUAL.max(setup.nopts.tol), NODE_ITERATIONS);
    let mut node = GeodesicSystem {
        tol: Stage::Node.integration(&setup.sys.tol),
        evals: Cell::new(0),
        last_length: Cell::new(f64::NAN),
        ..setup.sys
    };
    // Sweep forward, then backward, around the period: each node is warm-started from the
    // previous one in the sweep (secant predictor, then the node itself) or, on first visit,
    // from the straight line; a node failed once is retried only from a newly solved neighbour.
    let mut tried = vec![false; n];
    for dir in [1_isize, -1] {
        for k in 0..2 * n {
            let i = (k as isize * dir).rem_euclid(n as isize) as usize;
            if zs[i].is_some() {
                continue;
            }
            let prev = zs[(i as isize - dir).rem_euclid(n as isize) as usize].clone();
            let prev2 = zs[(i as isize - 2 * dir).rem_euclid(n as isize) as usize].clone();
            if tried[i] && prev.is_none() {
                continue;
            }
            let tfi = tf[i];
            node.fixed_phase = Some(tfi);
            let mut guesses = Vec::with_capacity(3);
            if let (Some(p), Some(p2)) = (&prev, &prev2) {
                let mut z: Vec<f64> = p.iter().zip(p2).map(|(a, b)| 2.0 * a - b).collect();
                z[0] = tfi;
                guesses.push(z);
            }
            if let Some(p) = &prev {
                let mut z = p.clone();
                z[0] = tfi;
                guesses.push(z);
            }
            if !tried[i] {
                guesses.push(setup.straight(tfi));
            }
            tried[i] = true;
            let mut got = None;
            for z0 in guesses {
                if let Some(z) = solver.solve::<_, M>(&node, &z0)? {
                    got = Some(z);
                    break;
                }
            }
            let l = got
                .as_ref()
                .map(|_| node.last_length.get())
                .filter(|l| l.is_finite());
            if let (Some(z), Some(l)) = (got, l) {
                value[i] = l * lambda.sqrt();
                zs[i] = Some(z);
            }
        }
    }
    let solved = zs.iter().filter(|z| z.is_some()).count();
    let failed = n - solved;
    let grid_evals = node.rhs_evals();
    evals.set(evals.get() + grid_evals);
    let rows = vec![value];
    let candidates = local_minima(&rows)
        .into_iter()
        .filter_map(|(_, i)| zs[i].clone().map(Candidate::single))
        .collect();
    Ok((
        Landscape {
            t_f: tf,
            duration: Vec::new(),
            value: rows,
            nodes_solved: solved,
            nodes_failed: failed,
            rhs_evals: grid_evals,
            resolution: None,
        },
        candidates,
    ))
}
