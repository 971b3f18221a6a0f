//! The geodesic search (path-optimal transitions): the shortest geodesic from the start shape
//! to the target gait, meeting it g-orthogonally, through the same phases as the splines'.
//!
//! * [`Search::Ritz`] (the default): grid (`grid::geodesic`, the direct scan of `L(t_f)` over
//!   the columns of the default [`LandscapeOptions`]) → polish (`polish::geodesic`) → finish
//!   (`finish::geodesic`), with the multistart when nothing polishes.
//! * [`Search::Landscape`] (legacy): the shot scan of `L(t_f)` (`legacy::geodesic_scan`) in
//!   place of the direct scan, otherwise the same.
//! * [`Search::Multistart`] (legacy): the straight-line multistart → finish.
//!
//! What differs from the splines, and why: there is no refine phase (t_f alone is free, so the
//! grid is one row, and each column's direct curve already gives the shooting unknowns
//! `(t_f, v₀)`); the polish is one single shot per candidate (a geodesic's initial value
//! problem is stable, so no multiple shot, loose stage or tighter repeat is needed); and no
//! budget applies to the fallback (a geodesic shot is cheap).

use crate::gait::Gait;
use crate::geometry::Geometry;
use crate::problem::wrap::Scaled;
use crate::transition::attempts::Attempts;
use crate::transition::finish::geodesic::finish_geodesic;
use crate::transition::grid::geodesic::direct_scan;
use crate::transition::legacy::geodesic_scan::shot_scan;
use crate::transition::legacy::multistart::geodesic_multistart;
use crate::transition::options::{LandscapeOptions, Search, TransitionOptions};
use crate::transition::polish::geodesic::polish_geodesic;
use crate::transition::report::{Transition, TransitionError};
use crate::transition::setup::geodesic::GeodesicSetup;
use crate::transition::setup::metric_scale;
use core::cell::Cell;

/// The path-optimal transition by the search the options ask for.
pub(crate) fn solve_geodesic<G: Geometry<N>, const N: usize, const M: usize>(
    geom: &G,
    from: &Gait<N>,
    t0: f64,
    to: &Gait<N>,
    opts: &TransitionOptions,
) -> Result<Transition, TransitionError> {
    let x0 = from.eval(t0, 0);
    let lambda = metric_scale(geom, &x0, opts)?;
    let sg = Scaled {
        inner: geom,
        lambda,
    };
    let setup = GeodesicSetup::new(&sg, x0, from, to, opts)?;
    let mut att = Attempts::new(to.period);
    let extra_evals = Cell::new(0);
    let geometry_evals = Cell::new(0);
    // the shot scan of L(t_f) under the shot landscape, the direct scan under the direct search
    let scan_opts = match &opts.search {
        Search::Landscape(lo) => Some((lo.clone(), false)),
        Search::Ritz(_) => Some((LandscapeOptions::default(), true)),
        Search::Multistart => None,
    };
    let landscape = match &scan_opts {
        Some((lo, direct)) => {
            let (land, candidates) = if *direct {
                // the direct Jacobians seed the N shape lanes only
                direct_scan::<_, N, N>(&setup, lo.tf_points, lambda, &geometry_evals)
            } else {
                shot_scan::<_, N, M>(&setup, lo, lambda, &extra_evals)?
            };
            polish_geodesic::<_, N, M>(
                &setup,
                &candidates,
                lo.polish,
                opts.within_limits,
                &mut att,
            )?;
            if att.optima.is_empty() {
                geodesic_multistart::<_, N, M>(&setup, opts.tf_starts, &mut att)?;
            }
            Some(land)
        }
        None => {
            geodesic_multistart::<_, N, M>(&setup, opts.tf_starts, &mut att)?;
            None
        }
    };
    finish_geodesic(
        geom,
        from,
        t0,
        &setup,
        att,
        lambda,
        landscape,
        (extra_evals.get(), geometry_evals.get()),
        opts,
    )
}
