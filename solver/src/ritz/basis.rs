//! The curve family of the direct approximation: the cubic Hermite curve between the boundary
//! data plus bubble modes that leave the boundary data unchanged.
//!
//! On the normalized time `τ = t / T ∈ [0, 1]`,
//!
//! ```text
//! x(τ) = h₀₀(τ) x₀ + h₁₀(τ) T v₀ + h₀₁(τ) x₁ + h₁₁(τ) T v₁ + Σₖ cₖ φₖ(τ),
//! φₖ(τ) = τ² (1 − τ)² Pₖ(2τ − 1)          (k = 0 … K − 1, Pₖ the Legendre polynomials)
//! ```
//!
//! Every `φₖ` vanishes with its first derivative at both ends, so every member of the family
//! meets the position and velocity boundary data exactly; the family spans the polynomials of
//! degree `K + 3` with those boundary data.

use super::quadrature::gauss_legendre;

/// `[P, P', P'', P''']` of `P_n` at `s`.
fn legendre_derivatives(n: usize, s: f64) -> [f64; 4] {
    let mut prev = [1.0, 0.0, 0.0, 0.0];
    if n == 0 {
        return prev;
    }
    let mut cur = [s, 1.0, 0.0, 0.0];
    for k in 1..n {
        let (a, b) = ((2 * k + 1) as f64, k as f64);
        let next = [
            (a * s * cur[0] - b * prev[0]) / (b + 1.0),
            (a * (cur[0] + s * cur[1]) - b * prev[1]) / (b + 1.0),
            (a * (2.0 * cur[1] + s * cur[2]) - b * prev[2]) / (b + 1.0),
            (a * (3.0 * cur[2] + s * cur[3]) - b * prev[3]) / (b + 1.0),
        ];
        prev = cur;
        cur = next;
    }
    cur
}

/// `[φ, φ', φ'', φ''']` of the bubble mode `k` at `τ` (derivatives in τ).
pub fn bubble(k: usize, tau: f64) -> [f64; 4] {
    let t = tau;
    let w = [
        t * t * (1.0 - t) * (1.0 - t),
        2.0 * t - 6.0 * t * t + 4.0 * t * t * t,
        2.0 - 12.0 * t + 12.0 * t * t,
        -12.0 + 24.0 * t,
    ];
    let l = legendre_derivatives(k, 2.0 * t - 1.0);
    let p = [l[0], 2.0 * l[1], 4.0 * l[2], 8.0 * l[3]];
    [
        w[0] * p[0],
        w[1] * p[0] + w[0] * p[1],
        w[2] * p[0] + 2.0 * w[1] * p[1] + w[0] * p[2],
        w[3] * p[0] + 3.0 * w[2] * p[1] + 3.0 * w[1] * p[2] + w[0] * p[3],
    ]
}

/// The Hermite weights `[h₀₀, h₁₀, h₀₁, h₁₁]` and their first three derivatives in τ:
/// `out[d][m]` is the `d`-th derivative of weight `m`.
pub fn hermite_weights(tau: f64) -> [[f64; 4]; 4] {
    let t = tau;
    let (t2, t3) = (t * t, t * t * t);
    [
        [
            1.0 - 3.0 * t2 + 2.0 * t3,
            t - 2.0 * t2 + t3,
            3.0 * t2 - 2.0 * t3,
            -t2 + t3,
        ],
        [
            -6.0 * t + 6.0 * t2,
            1.0 - 4.0 * t + 3.0 * t2,
            6.0 * t - 6.0 * t2,
            -2.0 * t + 3.0 * t2,
        ],
        [
            -6.0 + 12.0 * t,
            -4.0 + 6.0 * t,
            6.0 - 12.0 * t,
            -2.0 + 6.0 * t,
        ],
        [12.0, 6.0, -12.0, 6.0],
    ]
}

/// The family's tables: quadrature nodes and weights, and every basis function's value and
/// derivatives at the nodes.
#[derive(Clone, Debug)]
pub struct Basis {
    /// Number of bubble modes `K`.
    pub modes: usize,
    /// Gauss–Legendre nodes on `[0, 1]`.
    pub nodes: Vec<f64>,
    /// Their weights.
    pub weights: Vec<f64>,
    /// `bubbles[q * modes + k]` = `[φₖ, φₖ', φₖ'']` at node `q`.
    pub bubbles: Vec<[f64; 3]>,
    /// `hermite[q][d]` = the `d`-th derivative of the Hermite weights at node `q` (d ≤ 2).
    pub hermite: Vec<[[f64; 4]; 3]>,
}

impl Basis {
    /// `modes` bubble modes on a `nodes`-point Gauss–Legendre rule.
    pub fn new(modes: usize, nodes: usize) -> Self {
        let (xs, ws) = gauss_legendre(nodes);
        let mut bubbles = Vec::with_capacity(nodes * modes);
        let mut hermite = Vec::with_capacity(nodes);
        for &x in &xs {
            for k in 0..modes {
                let b = bubble(k, x);
                bubbles.push([b[0], b[1], b[2]]);
            }
            let h = hermite_weights(x);
            hermite.push([h[0], h[1], h[2]]);
        }
        Self {
            modes,
            nodes: xs,
            weights: ws,
            bubbles,
            hermite,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every derivative against central differences of the one below; boundary values vanish.
    #[test]
    fn bubble_derivatives_match_differences_and_vanish_at_the_ends() {
        let h = 1e-5;
        for k in 0..10 {
            for &t in &[0.1, 0.37, 0.5, 0.81] {
                let (b, lo, hi) = (bubble(k, t), bubble(k, t - h), bubble(k, t + h));
                for d in 0..3 {
                    let fd = (hi[d] - lo[d]) / (2.0 * h);
                    let scale = 1.0 + b[d + 1].abs();
                    assert!((fd - b[d + 1]).abs() < 1e-6 * scale * (k as f64 + 1.0).powi(3));
                }
            }
            for t in [0.0, 1.0] {
                let b = bubble(k, t);
                assert!(b[0].abs() < 1e-15 && b[1].abs() < 1e-13, "mode {k} at {t}");
            }
        }
    }

    /// The Hermite weights interpolate the boundary data and differentiate consistently.
    #[test]
    fn hermite_weights_interpolate_and_differentiate() {
        let w0 = hermite_weights(0.0);
        let w1 = hermite_weights(1.0);
        assert_eq!(w0[0], [1.0, 0.0, 0.0, 0.0]);
        assert_eq!(w0[1], [0.0, 1.0, 0.0, 0.0]);
        assert_eq!(w1[0], [0.0, 0.0, 1.0, 0.0]);
        assert_eq!(w1[1], [0.0, 0.0, 0.0, 1.0]);
        let h = 1e-6;
        for &t in &[0.2, 0.6] {
            let (w, lo, hi) = (
                hermite_weights(t),
                hermite_weights(t - h),
                hermite_weights(t + h),
            );
            for d in 0..3 {
                for m in 0..4 {
                    let fd = (hi[d][m] - lo[d][m]) / (2.0 * h);
                    assert!((fd - w[d + 1][m]).abs() < 1e-7);
                }
            }
        }
    }
}
