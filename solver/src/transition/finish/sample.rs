//! The sampling of a reported trajectory: samples collected from the integrator's steps, the
//! target phase wrapped into one period, and the drift of the conserved quantity.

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
