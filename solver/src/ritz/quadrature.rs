//! Gauss–Legendre quadrature on `[0, 1]`.

/// `P_n(s)` and `P_n'(s)` by the three-term recurrence.
fn legendre(n: usize, s: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, s);
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 1..n {
        let kf = k as f64;
        let p2 = ((2.0 * kf + 1.0) * s * p1 - kf * p0) / (kf + 1.0);
        p0 = p1;
        p1 = p2;
    }
    let d = n as f64 * (s * p1 - p0) / (s * s - 1.0);
    (p1, d)
}

/// The `q`-point Gauss–Legendre rule on `[0, 1]`: nodes ascending and weights (summing to 1),
/// exact for polynomials of degree `2q − 1`. `q = 0` gives an empty rule.
pub fn gauss_legendre(q: usize) -> (Vec<f64>, Vec<f64>) {
    let mut nodes = vec![0.0; q];
    let mut weights = vec![0.0; q];
    for i in 0..q {
        // Tricomi's initial guess for the i-th largest root, then Newton
        let mut s = (core::f64::consts::PI * (i as f64 + 0.75) / (q as f64 + 0.5)).cos();
        for _ in 0..100 {
            let (p, d) = legendre(q, s);
            let step = p / d;
            s -= step;
            if step.abs() <= 1e-16 {
                break;
            }
        }
        let (_, d) = legendre(q, s);
        nodes[q - 1 - i] = 0.5 * (s + 1.0);
        weights[q - 1 - i] = 1.0 / ((1.0 - s * s) * d * d);
    }
    (nodes, weights)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exact for every monomial up to degree 2q − 1, and (small rules) not for degree 2q.
    #[test]
    fn integrates_monomials_exactly_up_to_degree_2q_minus_1() {
        for q in 1..=24 {
            let (x, w) = gauss_legendre(q);
            assert!(x.windows(2).all(|p| p[0] < p[1]));
            for deg in 0..=(2 * q) {
                let got: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(deg as i32)).sum();
                let exact = 1.0 / (deg as f64 + 1.0);
                let err = (got - exact).abs();
                if deg < 2 * q {
                    assert!(err < 1e-14, "q {q} degree {deg}: {err:e}");
                } else if q <= 4 {
                    // the error constant falls like 16^-q: visible for small rules only
                    assert!(err > 1e-6, "q {q} degree {deg} should not be exact");
                }
            }
        }
    }
}
