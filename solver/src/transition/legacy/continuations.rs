//! The continuations of the legacy multistart, each through the one adaptive loop
//! ([`crate::transition::continuation::follow`]) in a parameter s ∈ [0, 1]:
//! * the **metric homotopy** (the metric frozen at the start shape, s = 0, to the true one);
//! * the **cost homotopy** of the effort spline (h = g at s = 0 to h = M g̃ M);
//! * the **penalty continuation** (c(s) = 16^(1−s) c, from 16 c down to c);
//!
//! and the fixed-duration start (T frozen at a start's, then released).

use crate::geometry::Geometry;
use crate::problem::wrap::{EffortBlend, Homotopy};
use crate::shoot::guess::{ranked_starts, Start};
use crate::shoot::newton::{DimensionMismatch, Method, NewtonReport, Outcome};
use crate::shoot::systems::SplineKind;
use crate::transition::attempts::Attempts;
use crate::transition::continuation::{follow, FIRST_STEP, PATH_MIN_STEP};
use crate::transition::report::{SolveMethod, Strategy, TransitionError};
use crate::transition::setup::spline::SplineSetup;

/// Starts (best-ranked) from which the metric homotopy always runs.
const HOMOTOPY_ALWAYS: usize = 2;

/// Follow a solution from s = 0 (where `z` solves the problem) to s = 1 by the one adaptive
/// loop ([`follow`], with the continuations' smallest step [`PATH_MIN_STEP`]).
/// `solve_at(s, z, last)` solves the problem at parameter s from `z` (polishing only when
/// `last`). Returns the solution at s = 1, if reached (its iterations already counted in
/// `att`).
fn continue_path<F>(
    mut z: Vec<f64>,
    att: &mut Attempts,
    mut solve_at: F,
) -> Result<Option<(NewtonReport, Method)>, TransitionError>
where
    F: FnMut(f64, &[f64], bool) -> Result<(NewtonReport, Method), DimensionMismatch>,
{
    follow(FIRST_STEP, PATH_MIN_STEP, |s, last| {
        let (mut rep, method) = solve_at(s, &z, last)?;
        att.iterations += rep.iterations;
        if rep.outcome != Outcome::Converged {
            return Ok(None);
        }
        z.clone_from(&rep.z);
        // its iterations are counted above
        rep.iterations = 0;
        Ok(Some((rep, method)))
    })
}

/// Record the end of a continuation path with its objective on the true geometry.
fn record_path<G: Geometry<N>, const N: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    att: &mut Attempts,
    end: Option<(NewtonReport, Method)>,
    strategy: Strategy,
    start: usize,
) -> bool {
    let Some((rep, method)) = end else {
        return false;
    };
    let obj = setup.objective(sg, &rep.z);
    att.record(
        rep,
        obj,
        SolveMethod {
            strategy,
            iteration: method,
            start,
        },
    );
    true
}

/// The continuations of the multistart from its ranked `starts`: the metric homotopy from the
/// two best starts, then (only while nothing converged) the cost homotopy, the fixed-duration
/// and penalty continuations and the homotopy from the remaining starts. None without
/// [`TransitionOptions::continuation`](crate::transition::TransitionOptions::continuation).
pub(crate) fn continuations<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    starts: &[Start],
    att: &mut Attempts,
) -> Result<(), TransitionError> {
    if !setup.opts.continuation {
        return Ok(());
    }
    homotopy::<_, N, M>(sg, setup, starts, 0..HOMOTOPY_ALWAYS, false, att)?;
    if att.optima.is_empty() && setup.kind == SplineKind::Effort {
        effort_blend::<_, N, M>(sg, setup, att)?;
    }
    if att.optima.is_empty() {
        fixed_then_free::<_, N, M>(sg, setup, starts, att)?;
    }
    if att.optima.is_empty() {
        penalty::<_, N, M>(sg, setup, att)?;
    }
    if att.optima.is_empty() {
        homotopy::<_, N, M>(sg, setup, starts, HOMOTOPY_ALWAYS..starts.len(), true, att)?;
    }
    Ok(())
}

/// Solve with T frozen at each of the four best starts' durations, then release T.
fn fixed_then_free<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    starts: &[Start],
    att: &mut Attempts,
) -> Result<(), TransitionError> {
    if setup.opts.fixed_duration.is_some() {
        return Ok(());
    }
    for (i, st) in starts.iter().enumerate().take(4) {
        let Some(z0) = setup.hermite_z::<_, M>(sg, st.tf, st.t) else {
            continue;
        };
        att.tried += 1;
        let (rep, _) = setup.run_with::<_, M>(sg, setup.c, Some(st.t), &z0, false)?;
        att.iterations += rep.iterations;
        if rep.outcome != Outcome::Converged {
            continue;
        }
        let (rep2, method) = setup.run::<_, M>(sg, setup.c, None, &rep.z)?;
        let obj = (rep2.outcome == Outcome::Converged)
            .then(|| setup.objective(sg, &rep2.z))
            .flatten();
        att.record(
            rep2,
            obj,
            SolveMethod {
                strategy: Strategy::FixedDuration,
                iteration: method,
                start: i,
            },
        );
    }
    Ok(())
}

/// Continuation in the time penalty, c(s) = 16^(1−s) c, from the three best starts at 16 c.
fn penalty<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    att: &mut Attempts,
) -> Result<(), TransitionError> {
    let c = setup.c;
    if c.is_nan() || c <= 0.0 || setup.opts.fixed_duration.is_some() {
        return Ok(());
    }
    let c_of = |s: f64| c * 16.0_f64.powf(1.0 - s);
    let starts = ranked_starts(
        sg,
        setup.kind,
        &setup.x0,
        &setup.v0,
        setup.to,
        c_of(0.0),
        None,
        setup.opts.tf_starts,
        16,
        (0.02 * setup.to.period, 3.0 * setup.to.period),
    );
    for (i, st) in starts.iter().enumerate().take(3) {
        let Some(z0) = setup.hermite_z::<_, M>(sg, st.tf, st.t) else {
            continue;
        };
        att.tried += 1;
        let (rep, _) = setup.run_with::<_, M>(sg, c_of(0.0), None, &z0, false)?;
        att.iterations += rep.iterations;
        if rep.outcome != Outcome::Converged {
            continue;
        }
        let end = continue_path(rep.z, att, |s, z, last| {
            setup.run_with::<_, M>(sg, c_of(s), None, z, last)
        })?;
        record_path(sg, setup, att, end, Strategy::PenaltyContinuation, i);
    }
    Ok(())
}

/// Continuation in the cost for the effort spline: solve with h = g (the cubic, in effort
/// variables) by the multistart, then blend h to the true induced metric ([`EffortBlend`]).
fn effort_blend<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    att: &mut Attempts,
) -> Result<(), TransitionError> {
    let (c, free) = (setup.c, setup.opts.fixed_duration);
    let base = EffortBlend { inner: sg, s: 0.0 };
    let starts = ranked_starts(
        &base,
        SplineKind::Effort,
        &setup.x0,
        &setup.v0,
        setup.to,
        c,
        free,
        setup.opts.tf_starts,
        16,
        (0.05 * setup.to.period, 3.0 * setup.to.period),
    );
    for (i, st) in starts.iter().enumerate() {
        let Some(z0) = setup.shootable_start::<_, M>(&base, st.tf, st.t) else {
            continue;
        };
        att.tried += 1;
        let (rep, _) = setup.run_with::<_, M>(&base, c, free, &z0, false)?;
        att.iterations += rep.iterations;
        if rep.outcome != Outcome::Converged {
            continue;
        }
        let end = continue_path(rep.z, att, |s, z, last| {
            setup.run_with::<_, M>(&EffortBlend { inner: sg, s }, c, free, z, last)
        })?;
        if record_path(sg, setup, att, end, Strategy::CostHomotopy, i) {
            return Ok(());
        }
    }
    Ok(())
}

/// Continuation from the metric frozen at the start shape (s = 0, flat) to the true metric
/// (s = 1), from each of the given starts. Stops at the first success when `first_only`.
fn homotopy<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    starts: &[Start],
    range: core::ops::Range<usize>,
    first_only: bool,
    att: &mut Attempts,
) -> Result<(), TransitionError> {
    let (c, free) = (setup.c, setup.opts.fixed_duration);
    let at = |s: f64| Homotopy {
        inner: sg,
        base: setup.x0,
        s,
    };
    for (i, st) in starts
        .iter()
        .enumerate()
        .skip(range.start)
        .take(range.len())
    {
        let Some(z0) = setup.hermite_z::<_, M>(&at(0.0), st.tf, st.t) else {
            continue;
        };
        att.tried += 1;
        let (rep, _) = setup.run_with::<_, M>(&at(0.0), c, free, &z0, false)?;
        att.iterations += rep.iterations;
        if rep.outcome != Outcome::Converged {
            continue;
        }
        let end = continue_path(rep.z, att, |s, z, last| {
            setup.run_with::<_, M>(&at(s), c, free, z, last)
        })?;
        if record_path(sg, setup, att, end, Strategy::MetricHomotopy, i) && first_only {
            return Ok(());
        }
    }
    Ok(())
}
