//! The spline search (acceleration- and torque-optimal transitions): which phases run for each
//! [`Search`], in order.
//!
//! * [`Search::Ritz`] (the default): grid (`grid::spline_grid`) → refine (`refine::refine`) →
//!   polish (`polish::spline`) → finish (`finish::spline`). When no candidate polishes, the
//!   legacy shot landscape and then the multistart run within the fallback budget, their
//!   candidates through the same polish.
//! * [`Search::Landscape`] (legacy): the shot landscape → polish → basin hops → polish, the
//!   multistart when nothing polishes → finish.
//! * [`Search::Multistart`] (legacy): the multistart → finish.

use crate::gait::Gait;
use crate::geometry::Geometry;
use crate::shoot::newton::DimensionMismatch;
use crate::transition::attempts::Attempts;
use crate::transition::finish::constrained::constrain;
use crate::transition::finish::limits::joint_limits;
use crate::transition::finish::rule::Rule;
use crate::transition::finish::spline::finish_spline;
use crate::transition::grid::spline_grid;
use crate::transition::landscape::Landscape;
use crate::transition::legacy::landscape::spline_landscape;
use crate::transition::legacy::multistart::spline_multistart;
use crate::transition::legacy::reach::row_minima;
use crate::transition::options::{LandscapeOptions, Search, TransitionOptions};
use crate::transition::polish::spline::polish_candidates;
use crate::transition::refine::refine;
use crate::transition::report::{Transition, TransitionError};
use crate::transition::setup::spline::{spline_kind, spline_setup, SplineSetup};

/// The acceleration- or torque-optimal transition by the search the options ask for.
pub(crate) fn solve_spline<G: Geometry<N>, const N: usize, const M: usize>(
    geom: &G,
    from: &Gait<N>,
    t0: f64,
    to: &Gait<N>,
    opts: &TransitionOptions,
) -> Result<Transition, TransitionError> {
    let kind = spline_kind(opts)?;
    // the widest Jacobian the width serves: a multiple shot's segment, 4N + 1 inputs
    if M == 0 || M > 4 * N + 1 {
        return Err(DimensionMismatch {
            m: M,
            unknowns: 4 * N + 1,
        }
        .into());
    }
    let (setup, sg, c_phys, lambda) = spline_setup(geom, kind, from, t0, to, opts)?;
    let mut att = Attempts::new(to.period);
    let mut landscape = match &opts.search {
        Search::Ritz(ro) => {
            // grid → refine (the direct Jacobians seed the N shape lanes only) → polish
            let grid = spline_grid::<_, N, N>(&sg, &setup, ro);
            let (mut land, candidates, geometry_evals) = refine::<_, N, N>(&sg, &setup, ro, grid);
            att.geometry_evals += geometry_evals;
            polish_candidates::<_, N, M>(
                &sg,
                &setup,
                &candidates,
                ro.polish,
                &mut att,
                ro.parallel,
            )?;
            if att.optima.is_empty() {
                // nothing polished: the shot landscape (then the multistart), within budget
                let budget = ro.fallback_rhs_budget;
                // set once: this is the only place, reached once per transition
                let _ = setup
                    .limit
                    .set((setup.rhs_evals().saturating_add(budget), budget));
                let lo = LandscapeOptions::default();
                let shot = shot_landscape::<_, N, M>(&sg, &setup, &lo, &mut att)?;
                land.rhs_evals += shot.rhs_evals;
                att.budget_spent = setup.spent();
            }
            Some(land)
        }
        Search::Landscape(lo) => {
            let mut land = shot_landscape::<_, N, M>(&sg, &setup, lo, &mut att)?;
            hop::<_, N, M>(&sg, &setup, lo, &mut att, &mut land)?;
            Some(land)
        }
        Search::Multistart => {
            spline_multistart::<_, N, M>(&sg, &setup, &mut att)?;
            None
        }
    };
    let scale = lambda.powf(opts.cost.scale_power());
    for v in landscape
        .iter_mut()
        .flat_map(|l| l.value.iter_mut().flatten())
    {
        *v *= scale;
    }
    // the constrained problem from every polished optimum, before finish consumes them
    let constrained = if opts.constrained {
        // no joint limits in force: unbounded joints, the torque bound (if any) alone
        let bounded = crate::transition::finish::constrained::has_control_bound(opts);
        joint_limits(geom, opts)
            .or_else(|| bounded.then_some([[f64::NEG_INFINITY, f64::INFINITY]; N]))
            .and_then(|lim| constrain::<_, N, M>(&sg, &setup, &lim, &att, lambda))
    } else {
        None
    };
    let mut tr = finish_spline(
        geom,
        &sg,
        &setup,
        t0,
        att,
        c_phys,
        lambda,
        landscape,
        &Rule::Square,
    )?;
    tr.constrained = constrained;
    if let Some(res) = tr.landscape.as_mut().and_then(|l| l.resolution.as_mut()) {
        if tr.duration.is_finite() && tr.duration > 0.0 {
            res.chosen_spacing = Some(res.spacing_near(tr.duration));
        }
    }
    Ok(tr)
}

/// The shot landscape with its polish, and the multistart when nothing polishes.
fn shot_landscape<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    lo: &LandscapeOptions,
    att: &mut Attempts,
) -> Result<Landscape, TransitionError> {
    let (land, candidates) = spline_landscape::<_, N, M>(sg, setup, lo)?;
    polish_candidates::<_, N, M>(sg, setup, &candidates, lo.polish, att, false)?;
    if att.optima.is_empty() {
        spline_multistart::<_, N, M>(sg, setup, att)?;
    }
    Ok(land)
}

/// Basin hopping from the best optimum found: sweep the row of its duration in t_f
/// ([`row_minima`]), polish the row's minima that are lower, and repeat from a new
/// best optimum, at most [`HOPS`] times. Fixed-duration problems have no row to sweep.
fn hop<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    lo: &LandscapeOptions,
    att: &mut Attempts,
    land: &mut Landscape,
) -> Result<(), TransitionError> {
    if setup.opts.fixed_duration.is_some() {
        return Ok(());
    }
    let mut swept: Vec<(f64, f64)> = Vec::new();
    for _ in 0..HOPS {
        let Some(best) = att
            .optima
            .iter()
            .min_by(|a, b| a.objective.total_cmp(&b.objective))
        else {
            return Ok(());
        };
        let z = best.rep.z.clone();
        let (tf, t) = (z[0], z[1]);
        if swept
            .iter()
            .any(|&(a, b)| (a - tf).abs() < 1e-9 && (b - t).abs() < 1e-9)
        {
            return Ok(());
        }
        swept.push((tf, t));
        let (cands, evals) = row_minima::<_, N, M>(sg, setup, lo.tf_points, t, tf, &z)?;
        setup.add_evals(evals);
        land.rhs_evals += evals;
        if cands.is_empty() {
            return Ok(());
        }
        polish_candidates::<_, N, M>(sg, setup, &cands, lo.polish, att, false)?;
    }
    Ok(())
}

/// Basin hops at most ([`hop`]).
const HOPS: usize = 3;
