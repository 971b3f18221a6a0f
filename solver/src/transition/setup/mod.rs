//! The problem as set up for one transition, shared by every phase: the metric scale, the
//! default time penalty, the search box, and the spline and geodesic set-ups.

pub(crate) mod geodesic;
pub(crate) mod spline;

use crate::gait::Gait;
use crate::geometry::{Geometry, GeometryJet, Level};
use crate::shoot::systems::cost_rate;
use crate::shoot::EvalError;
use crate::transition::options::{CostKind, TransitionOptions};
use crate::transition::report::TransitionError;

/// The mean cost rate of a gait over one period (the periodic trapezoid rule on 256 equal
/// intervals, spectrally accurate for a smooth periodic integrand): the default time penalty.
/// For [`CostKind::Path`] the mean metric speed.
///
/// # Errors
/// [`EvalError`] if the geometry fails along the gait.
pub fn mean_cost_rate<G: Geometry<N>, const N: usize>(
    geom: &G,
    gait: &Gait<N>,
    cost: CostKind,
) -> Result<f64, EvalError> {
    let m = 256;
    let h = gait.period / m as f64;
    let mut s = 0.0;
    for i in 0..m {
        // periodic: the trapezoid rule is spectrally accurate
        let t = h * i as f64;
        s += cost_rate(
            geom,
            cost.spline(),
            &gait.eval(t, 0),
            &gait.eval(t, 1),
            &gait.eval(t, 2),
        )?;
    }
    Ok(s / m as f64)
}

/// λ = tr g(x0) / n unless given.
pub(crate) fn metric_scale<G: Geometry<N>, const N: usize>(
    geom: &G,
    x0: &[f64; N],
    opts: &TransitionOptions,
) -> Result<f64, TransitionError> {
    if let Some(l) = opts.metric_scale {
        return Ok(l);
    }
    let mut jet = GeometryJet::<f64, N>::default();
    geom.eval(x0, Level::Metric, &mut jet)
        .map_err(|e| TransitionError::Geometry(e.to_string()))?;
    let tr: f64 = (0..N).map(|i| jet.g[i][i]).sum::<f64>() / N.max(1) as f64;
    if tr.is_finite() && tr > 0.0 {
        Ok(tr)
    } else {
        Err(TransitionError::Geometry(format!("metric trace {tr}")))
    }
}

/// Durations beyond this many target periods are rejected during the iteration.
pub(crate) const MAX_DURATION_PERIODS: f64 = 8.0;

/// Margin (rad) of the search box around both gaits' ranges.
const BOX_MARGIN: f64 = core::f64::consts::TAU;

/// The per-coordinate range of both gaits, widened by [`BOX_MARGIN`]: shots that leave it have
/// run away and are abandoned early.
pub(crate) fn search_box<const N: usize>(from: &Gait<N>, to: &Gait<N>) -> [[f64; 2]; N] {
    let mut b = [[f64::INFINITY, f64::NEG_INFINITY]; N];
    for g in [from, to] {
        for i in 0..64 {
            let x = g.eval(g.period * f64::from(i) / 64.0, 0);
            for (bk, xk) in b.iter_mut().zip(x) {
                bk[0] = bk[0].min(xk - BOX_MARGIN);
                bk[1] = bk[1].max(xk + BOX_MARGIN);
            }
        }
    }
    b
}
