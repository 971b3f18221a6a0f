//! A local minimum of the direct grid refined in `(t_f, T)`: the parabola through it and its
//! neighbours on each axis, and the refined point or the node itself, whichever is lower on
//! the fine family ([`candidate_at`]).

use crate::geometry::Geometry;
use crate::ritz::{Basis, Workspace};
use crate::transition::candidate::Candidate;
use crate::transition::grid::SplineGrid;
use crate::transition::refine::resolve::candidate_at;
use crate::transition::setup::spline::SplineSetup;
use crate::transition::vertex::vertex;

/// The grid minimum at row `j`, column `i` as a polishing candidate, with its fine direct value:
/// `(t_f, T)` refined by the parabola through it and its neighbours on each axis, the refined
/// point and the node re-solved on the family `fine` (the lower one kept), and its shooting
/// unknowns and interior states from that solution. `None` when it cannot be.
pub(crate) fn refine_minimum<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    grid: &SplineGrid,
    fine: &Basis,
    (j, i): (usize, usize),
    ws: &mut Workspace,
) -> Option<(f64, Candidate)> {
    let (tf, rows, value) = (&grid.tf, &grid.rows, &grid.value);
    let (n, period) = (tf.len(), setup.to.period);
    let c0 = grid.cs[j][i].clone()?;
    // refine (t_f, T) by the parabola through the minimum and its neighbours on each axis
    let dtf = period / n as f64;
    let (il, ir) = ((i + n - 1) % n, (i + 1) % n);
    let mut tf_ref = tf[i] + dtf * vertex(value[j][il], value[j][i], value[j][ir], 1.0, 1.0);
    if i == 0 && tf_ref < 0.0 {
        tf_ref += period;
    }
    let t_ref = if !grid.fixed && j > 0 && j + 1 < rows.len() {
        let (a, b) = (rows[j] - rows[j - 1], rows[j + 1] - rows[j]);
        let x = vertex(value[j - 1][i], value[j][i], value[j + 1][i], a, b);
        rows[j] + x
    } else {
        rows[j]
    };
    // the refined point and the grid node, on the fine family: the lower one (a parabola
    // through a coarse row can overshoot)
    candidate_at::<G, N, M>(
        sg,
        setup,
        fine,
        &[(tf_ref, t_ref), (tf[i], rows[j])],
        c0,
        ws,
    )
}
