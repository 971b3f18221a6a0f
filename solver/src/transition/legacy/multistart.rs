//! The legacy multistart ([`Search::Multistart`](crate::transition::Search), and the last
//! fallback of the other searches): Newton (then LM) from ranked starts — the Hermite guesses
//! over `tf_starts` target phases for the splines, followed by their continuations
//! ([`crate::transition::legacy::continuations`]); straight-line starts for the geodesics.

use crate::geometry::Geometry;
use crate::shoot::guess::ranked_starts;
use crate::shoot::newton::Outcome;
use crate::transition::attempts::Attempts;
use crate::transition::legacy::continuations::continuations;
use crate::transition::newton_lm::newton_then_lm;
use crate::transition::report::{SolveMethod, Strategy, TransitionError};
use crate::transition::setup::geodesic::GeodesicSetup;
use crate::transition::setup::spline::SplineSetup;

/// The legacy search: Hermite multistart, the metric homotopy from the two best starts, then
/// (only while nothing converged) the cost homotopy, the fixed-duration and penalty
/// continuations and the homotopy from the remaining starts.
pub(crate) fn spline_multistart<G: Geometry<N>, const N: usize, const M: usize>(
    sg: &G,
    setup: &SplineSetup<'_, N>,
    att: &mut Attempts,
) -> Result<(), TransitionError> {
    let (c, free, to) = (setup.c, setup.opts.fixed_duration, setup.to);
    let starts = ranked_starts(
        sg,
        setup.kind,
        &setup.x0,
        &setup.v0,
        to,
        c,
        free,
        setup.opts.tf_starts,
        16,
        (0.05 * to.period, 3.0 * to.period),
    );
    for (i, st) in starts.iter().enumerate() {
        if setup.spent().is_some() {
            break;
        }
        let Some(z0) = setup.shootable_start::<_, M>(sg, st.tf, st.t) else {
            continue;
        };
        att.tried += 1;
        let (rep, method) = setup.run::<_, M>(sg, c, free, &z0)?;
        let obj = (rep.outcome == Outcome::Converged)
            .then(|| setup.objective(sg, &rep.z))
            .flatten();
        att.record(
            rep,
            obj,
            SolveMethod {
                strategy: Strategy::Direct,
                iteration: method,
                start: i,
            },
        );
    }
    if !setup.opts.continuation {
        return Ok(());
    }
    continuations::<_, N, M>(sg, setup, &starts, att)
}

/// The legacy search: Newton (then LM) from straight-line starts at `starts` target phases.
pub(crate) fn geodesic_multistart<G: Geometry<N>, const N: usize, const M: usize>(
    setup: &GeodesicSetup<'_, G, N>,
    starts: usize,
    att: &mut Attempts,
) -> Result<(), TransitionError> {
    let period = setup.sys.target.period;
    for i in 0..starts {
        let z0 = setup.straight(period * i as f64 / starts as f64);
        att.tried += 1;
        let (rep, method) = newton_then_lm::<_, M>(&setup.sys, &z0, &setup.nopts)?;
        let obj = setup.length(&rep.z);
        att.record(
            rep,
            obj,
            SolveMethod {
                strategy: Strategy::Direct,
                iteration: method,
                start: i,
            },
        );
    }
    Ok(())
}
