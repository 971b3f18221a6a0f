//! Phase 2 of the search, **refine**: the direct grid's best local minima and the short rows'
//! seeds, each refined between the grid's nodes and re-solved on a richer curve family, become
//! the polishing candidates (best first, within [`FINE_WINDOW`] of the best).
//!
//! A grid minimum is refined in `(t_f, T)` by the parabola through it and its neighbours along
//! each axis ([`minimum`]); a short row's seed was already narrowed by the grid phase. Either
//! is re-solved on the fine family and turned into shooting unknowns `(t_f, T, p₀, q₀)` by the
//! covariant initial data of the direct solution, with the interior states of a multiple shot
//! ([`resolve`]). The geodesics have no refine phase: their grid is one row, and its columns'
//! direct curves are their candidates as they are (`grid::geodesic`).

pub(crate) mod flat;
pub(crate) mod minimum;
pub(crate) mod resolve;

use crate::geometry::Geometry;
use crate::ritz::Workspace;
use crate::transition::candidate::Candidate;
use crate::transition::grid::SplineGrid;
use crate::transition::landscape::{Landscape, Resolution};
use crate::transition::options::RitzOptions;
use crate::transition::pair::map_in_order;
use crate::transition::setup::spline::SplineSetup;
use flat::flat_seeds;
use minimum::refine_minimum;
use resolve::{candidate_at, fine_family};

/// Only minima whose direct value is at most this multiple of the best one are polished
/// (unless the best optimum inside the joint limits is asked for).
const POLISH_WINDOW: f64 = 1.25;

/// Only refined minima whose fine direct value is at most this multiple of the best one are
/// polished (unless the best optimum inside the joint limits is asked for). On the 24 demo
/// spline cases a refined minimum's fine value exceeded its polished optimum by at most 2.4 %,
/// so a window of 5 % would reach the same best optima about 20 % faster; it is wider so that
/// the result lists the shallower basins as local optima too (the two-basin test asks for
/// both).
pub(crate) const FINE_WINDOW: f64 = 1.25;

/// The grid's refined local minima and the short rows' refined seeds as polishing candidates
/// (best first), with the landscape as the result reports it (internal units) and the geometry
/// evaluations spent on the grid and here.
pub(crate) fn refine<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    ro: &RitzOptions,
    grid: SplineGrid,
) -> (Landscape, Vec<Candidate>, usize) {
    let period = setup.to.period;
    let n = grid.tf.len();
    let mut evals = grid.evals;
    // candidates are re-solved on a richer family: the shooting polish starts from the
    // derivatives of the direct solution at t = 0, which converge more slowly than the cost
    let fine = fine_family(grid.max_modes);
    let (value, v_min) = (&grid.value, grid.v_min);
    // a minimum far above the best one will not polish below it: on the bundled swimmers the
    // direct values exceed the polished optima by about 1 % or less (with `within_limits`
    // every minimum is refined and polished, however many: the best admissible one may be far
    // above, and behind any number of better ones that leave the limits)
    let refine_at_most = if setup.opts.within_limits {
        usize::MAX
    } else {
        ro.polish.max(1) * 2
    };
    let chosen: Vec<(usize, usize)> = grid
        .minima
        .iter()
        .copied()
        .take(refine_at_most)
        .take_while(|&(j, i)| setup.opts.within_limits || value[j][i] <= POLISH_WINDOW * v_min)
        .collect();
    let seeds = &grid.band.seeds;
    let mut refined = Vec::new();
    let jobs = chosen.len() + seeds.len();
    for (got, job_evals) in map_in_order(ro.parallel, N, jobs, |k| {
        let mut ws = Workspace::default();
        let mut got = Vec::new();
        match chosen.get(k) {
            Some(&node) => {
                let dtf = period / n as f64;
                got.extend(
                    refine_minimum::<G, N, M>(sg, setup, &grid, &fine, node, &mut ws)
                        .map(|(v, c)| (v, c, dtf)),
                );
                // a flat valley floor around the best minimum: its half rows (refine/flat.rs)
                let seeds = if k == 0 {
                    flat_seeds::<G, N, M>(sg, setup, &grid, node, v_min, &mut ws)
                } else {
                    Vec::new()
                };
                for s in seeds {
                    got.extend(
                        candidate_at::<G, N, M>(
                            sg,
                            setup,
                            &fine,
                            &[(s.tf, s.t)],
                            s.coeffs,
                            &mut ws,
                        )
                        .map(|(v, c)| (v, c, dtf)),
                    );
                }
            }
            None => {
                let s = &seeds[k - chosen.len()];
                got.extend(
                    candidate_at::<G, N, M>(
                        sg,
                        setup,
                        &fine,
                        &[(s.tf, s.t)],
                        s.coeffs.clone(),
                        &mut ws,
                    )
                    .map(|(v, c)| (v, c, s.spacing)),
                );
            }
        }
        (got, ws.evals)
    }) {
        evals += job_evals;
        refined.extend(got);
    }
    // best first by the fine values; those far above the best are not polished
    refined.sort_by(|a, b| a.0.total_cmp(&b.0));
    let v_fine = refined.first().map_or(f64::NAN, |r| r.0);
    let SplineGrid {
        tf,
        rows,
        value,
        solved,
        failed,
        band,
        ..
    } = grid;
    let resolution = Resolution {
        grid_spacing: period / n as f64,
        short_rows: band.rows,
        basins_seen: refined.len(),
        spacing_at_best: refined.first().map(|r| r.2),
        chosen_spacing: None,
    };
    let candidates: Vec<Candidate> = refined
        .into_iter()
        .filter(|(v, _, _)| setup.opts.within_limits || *v <= FINE_WINDOW * v_fine)
        .map(|(_, c, _)| c)
        .collect();
    (
        Landscape {
            t_f: tf,
            duration: rows,
            value,
            nodes_solved: solved,
            nodes_failed: failed,
            rhs_evals: 0,
            resolution: Some(resolution),
        },
        candidates,
        evals,
    )
}
