//! The sampling of a reported trajectory: samples collected from the integrator's steps, the
//! dense check points on every step that the limit flags are decided on, the target phase
//! wrapped into one period, and the drift of the conserved quantity.

use crate::ode::{OdeVector, Step};

/// A target phase wrapped into `[0, period)`.
pub(crate) fn wrap_phase(tf: f64, period: f64) -> f64 {
    let w = tf.rem_euclid(period);
    if w >= period {
        0.0
    } else {
        w
    }
}

/// A state vector as a row of the reported trajectory.
pub(crate) fn row(x: &[f64]) -> Vec<f64> {
    x.to_vec()
}

/// Push the samples at `taus` that fall in this step.
pub(crate) fn collect_samples<Y: OdeVector>(
    taus: &[f64],
    st: &Step<'_, Y>,
    out: &mut Vec<(f64, Y)>,
) {
    let n = out.len();
    for &tau in taus.iter().skip(n) {
        if tau <= st.t1 + 1e-14 {
            out.push((tau, st.interpolate(tau.min(st.t1))));
        } else {
            break;
        }
    }
}

/// Check points per integration step ([`collect_dense`]).
pub(crate) const CHECK_POINTS_PER_STEP: usize = 4;

/// Push the dense check points of this step: its start (on the first step only) and
/// [`CHECK_POINTS_PER_STEP`] points evenly spaced up to its end, from the continuous extension.
/// The limit flags are decided on these, not on the reported samples: a path that leaves a
/// limit between two output samples (three samples in a sweep) must still be flagged, and the
/// integrator's steps resolve the path by construction.
pub(crate) fn collect_dense<Y: OdeVector>(st: &Step<'_, Y>, out: &mut Vec<(f64, Y)>) {
    if out.is_empty() {
        out.push((st.t0, *st.y0));
    }
    let h = st.h();
    for i in 1..=CHECK_POINTS_PER_STEP {
        let t = if i == CHECK_POINTS_PER_STEP {
            st.t1
        } else {
            st.t0 + h * i as f64 / CHECK_POINTS_PER_STEP as f64
        };
        let y = if i == CHECK_POINTS_PER_STEP {
            *st.y1
        } else {
            st.interpolate(t)
        };
        out.push((t, y));
    }
}

/// `max |H(t) − H(0)| / max(1, |H(0)|)` over the sampled `hs`, NaN when `h0` or any sample is
/// NaN (a sample whose H could not be evaluated is NaN): a drift that cannot be computed must
/// not pass for none.
pub(crate) fn h_drift(h0: f64, hs: &[f64]) -> f64 {
    let scale = if h0.is_nan() {
        f64::NAN
    } else {
        h0.abs().max(1.0)
    };
    crate::shoot::newton::max_abs(hs.iter().map(|h| (h - h0) / scale))
}

#[cfg(test)]
mod tests {
    use super::h_drift;

    #[test]
    fn h_drift_propagates_nan() {
        assert_eq!(h_drift(2.0, &[2.0, 3.0, 0.0]), 1.0);
        assert_eq!(h_drift(0.5, &[0.5, 0.25]), 0.25);
        assert!(h_drift(2.0, &[2.0, f64::NAN, 3.0]).is_nan());
        assert!(h_drift(f64::NAN, &[2.0, 3.0]).is_nan());
    }
}
