//! Phase 1 of the search, **grid**: the value landscape over the free boundary data, mapped
//! without integrating any costate (docs/solver.md §0).
//!
//! For each node `(t_f, T)` of the grid the fixed-end spline problem is minimized over the
//! curve family of [`crate::ritz::Basis`] (the Hermite curve plus polynomial bubble modes) by
//! Gauss–Newton, warm-started from the solved neighbour of the node ([`sweep`](mod@sweep));
//! the node's value is `V(t_f, T) = J_K(t_f, T) + c T` ([`node`]). No costate equation is integrated, so
//! every duration is as well conditioned as a short one and no node is lost to a shot that
//! cannot be integrated. `J_K` is an upper bound of the fixed-end optimum on the family,
//! converging to it spectrally in the number of modes; it only has to rank the basins. The
//! short rows, whose basins are narrower than the columns, are resolved further in t_f
//! ([`short_rows`]). The geodesics' grid is the direct scan of `L(t_f)` ([`geodesic`]).
//!
//! What the grid hands on: its values and direct solutions, its local minima and the short
//! rows' seeds, which the refine phase (`refine/`) turns into polishing candidates.

pub(crate) mod geodesic;
pub(crate) mod node;
pub(crate) mod short_rows;
pub(crate) mod sweep;

use crate::geometry::Geometry;
use crate::transition::landscape::{local_minima, rows};
use crate::transition::options::RitzOptions;
use crate::transition::setup::spline::SplineSetup;
use node::Ends;
use short_rows::{short_band, shortest_scale, Band};
use sweep::{sweep, Sweep};

/// The direct grid of a spline transition, as the refine phase reads it.
pub(crate) struct SplineGrid {
    /// Target phases of the columns.
    pub(crate) tf: Vec<f64>,
    /// Durations of the rows.
    pub(crate) rows: Vec<f64>,
    /// `V = J_K + c T` per row and column (internal units; `NaN` where not solved or not
    /// swept).
    pub(crate) value: Vec<Vec<f64>>,
    /// The direct solutions' coefficients per row and column.
    pub(crate) cs: Vec<Vec<Option<Vec<f64>>>>,
    /// The duration is fixed (one row).
    pub(crate) fixed: bool,
    /// Nodes solved, and nodes swept but not solved.
    pub(crate) solved: usize,
    pub(crate) failed: usize,
    /// The most bubble modes of a row swept.
    pub(crate) max_modes: usize,
    /// The grid's local minima, best first.
    pub(crate) minima: Vec<(usize, usize)>,
    /// The lowest value of the grid (`NaN` when nothing was solved).
    pub(crate) v_min: f64,
    /// What the short rows found.
    pub(crate) band: Band,
    /// Geometry evaluations spent (the sweep's and the short rows').
    pub(crate) evals: usize,
}

/// The direct grid over `(t_f, T)` on the (scaled) geometry `sg`: rows from the shortest
/// duration (shortened for a large time penalty, [`shortest_scale`]) up to the first whose
/// `c T` exceeds the best value, then swept downward ([`sweep`](mod@sweep)), or the fixed
/// duration's one row; then the short rows ([`short_band`]).
pub(crate) fn spline_grid<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    ro: &RitzOptions,
) -> SplineGrid {
    let period = setup.to.period;
    let n = ro.tf_points.max(1);
    let fixed = setup.opts.fixed_duration;
    let t_end = fixed.unwrap_or(ro.t_max * period);
    // with a fixed duration only its own row is needed
    let rows = match fixed {
        Some(t) => vec![t],
        None => rows(
            ro.t_min * period * shortest_scale(sg, setup),
            ro.t_step * period,
            t_end,
            false,
        ),
    };
    let tf: Vec<f64> = (0..n).map(|i| period * i as f64 / n as f64).collect();
    let ends = Ends {
        sg,
        kind: setup.kind,
        cometric: setup.cometric.as_ref(),
        x0: setup.x0,
        v0: setup.v0,
        targets: tf
            .iter()
            .map(|&t| (setup.to.eval(t, 0), setup.to.eval(t, 1)))
            .collect(),
        c: setup.c,
        tol: ro.node_tolerance,
        modes: (ro.modes, ro.modes_per_period),
        period,
    };
    let Sweep {
        value,
        cs,
        evals,
        swept,
        max_modes,
    } = sweep::<G, N, M>(&ends, &rows, fixed.is_some(), ro.parallel);
    let solved = cs.iter().flatten().filter(|c| c.is_some()).count();
    let failed = swept * n - solved;
    let minima = local_minima(&value);
    let v_min = minima.first().map_or(f64::NAN, |&(j, i)| value[j][i]);
    // the short rows, whose basins are narrower than the columns (none with a fixed duration:
    // its one row is the grid's)
    let band = match fixed {
        None if ro.short_rows => short_band::<G, N, M>(sg, setup, &ends, &rows[..swept], n, v_min),
        _ => Band::default(),
    };
    let evals = evals + band.evals;
    SplineGrid {
        tf,
        rows,
        value,
        cs,
        fixed: fixed.is_some(),
        solved,
        failed,
        max_modes,
        minima,
        v_min,
        band,
        evals,
    }
}
