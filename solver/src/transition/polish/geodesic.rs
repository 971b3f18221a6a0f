//! Phase 3 of the search for the geodesics, **polish**: the candidates solved on the square
//! shooting system with the orthogonality condition, at full tolerance, and recorded in
//! [`Attempts`] like the splines'. A geodesic is a single shot of `N + 1` unknowns whose
//! initial value problem is stable, so no candidate carries interior states and there is no
//! multiple shot, no loose first stage and no tighter repeat.

use crate::geometry::Geometry;
use crate::transition::attempts::Attempts;
use crate::transition::candidate::Candidate;
use crate::transition::newton_lm::newton_then_lm;
use crate::transition::report::{SolveMethod, Strategy, TransitionError};
use crate::transition::setup::geodesic::GeodesicSetup;

/// Polish the best `count` candidates (every one with `within_limits`: the best admissible
/// optimum may lie behind any number of better ones that leave the limits) by Newton, then LM.
pub(crate) fn polish_geodesic<G: Geometry<N>, const N: usize, const M: usize>(
    setup: &GeodesicSetup<'_, G, N>,
    candidates: &[Candidate],
    count: usize,
    within_limits: bool,
    att: &mut Attempts,
) -> Result<(), TransitionError> {
    let count = if within_limits {
        candidates.len()
    } else {
        count
    };
    for (k, cand) in candidates.iter().take(count).enumerate() {
        att.tried += 1;
        let (rep, method) = newton_then_lm::<_, M>(&setup.sys, &cand.z, &setup.nopts)?;
        let obj = setup.length(&rep.z);
        att.record(
            rep,
            obj,
            SolveMethod {
                strategy: Strategy::Landscape,
                iteration: method,
                start: k,
            },
        );
    }
    Ok(())
}
