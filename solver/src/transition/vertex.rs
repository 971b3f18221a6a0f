//! The vertex of the parabola through three samples: how a sampled minimum is refined between
//! the samples (the direct grid's minima in t_f and T, the short rows' local search).

/// The vertex offset (in units of the spacing, within ±1) of the parabola through `(−a, l)`,
/// `(0, m)`, `(b, r)`; 0 when the three points do not bracket a minimum.
pub(crate) fn vertex(l: f64, m: f64, r: f64, a: f64, b: f64) -> f64 {
    if !(l.is_finite() && r.is_finite()) {
        return 0.0;
    }
    // p(x) = m + βx + γx² through the three points
    let d1 = (m - l) / a; // β − aγ
    let d2 = (r - m) / b; // β + bγ
    let gamma = (d2 - d1) / (a + b);
    if gamma.is_nan() || gamma <= 0.0 {
        return 0.0;
    }
    let beta = d2 - b * gamma;
    let x = -beta / (2.0 * gamma);
    x.clamp(-a, b)
}

#[cfg(test)]
mod tests {
    use super::vertex;

    #[test]
    fn parabola_vertex_on_uneven_spacing() {
        // f(x) = (x − 0.3)², points at −1, 0, 2
        let f = |x: f64| (x - 0.3) * (x - 0.3);
        let v = vertex(f(-1.0), f(0.0), f(2.0), 1.0, 2.0);
        assert!((v - 0.3).abs() < 1e-12, "{v}");
        // a maximum is not refined
        assert_eq!(vertex(-f(-1.0), -f(0.0), -f(2.0), 1.0, 2.0), 0.0);
    }
}
