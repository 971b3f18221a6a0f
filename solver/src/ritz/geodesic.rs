//! The fixed-end geodesic problem, minimized directly: the energy of a curve between two fixed
//! shapes over a polynomial family, by Gauss–Newton.
//!
//! On `τ ∈ [0, 1]` the family is the straight segment plus modes that vanish at both ends,
//!
//! ```text
//! x(τ) = (1 − τ) x₀ + τ x₁ + Σₖ cₖ ψₖ(τ),    ψₖ(τ) = τ (1 − τ) Pₖ(2τ − 1),
//! E(c) = ∫₀¹ g(ẋ, ẋ) dτ ≈ Σ_q ‖r_q‖²,         r_q = √w_q Lᵀ(x_q) ẋ_q   (g = L Lᵀ).
//! ```
//!
//! A minimizer of `E` is a constant-speed geodesic with `E = L²`. Unlike shooting the initial
//! velocity, a descent on `E` cannot stall where the exponential map folds (a geodesic
//! branch that ends at a conjugate point): it slides to a neighbouring minimizer instead, so a
//! scan over the target shapes follows the *shortest* branch it can reach.

use super::fixed_ends::RitzError;
use super::gauss_newton::{self, SumOfSquares, Workspace};
use super::quadrature::gauss_legendre;
use crate::dual::Dual;
use crate::geometry::{Geometry, GeometryJet, Level};
use crate::problem::cholesky;
use crate::scalar::Scalar;

/// A solve stops when an accepted step lowers the energy by less than this, relatively.
const REL_DECREASE: f64 = 1e-12;

/// `[ψₖ, ψₖ']` of the end-vanishing mode `k` at `τ`.
pub fn end_mode(k: usize, tau: f64) -> [f64; 2] {
    let s = 2.0 * tau - 1.0;
    // P_k and P_k' by the three-term recurrence
    let (mut p0, mut p1, mut d0, mut d1) = (1.0, s, 0.0, 1.0);
    let (p, d) = if k == 0 {
        (1.0, 0.0)
    } else {
        for n in 1..k {
            let (a, b) = ((2 * n + 1) as f64, n as f64);
            let p2 = (a * s * p1 - b * p0) / (b + 1.0);
            let d2 = (a * (p1 + s * d1) - b * d0) / (b + 1.0);
            (p0, p1, d0, d1) = (p1, p2, d1, d2);
        }
        (p1, d1)
    };
    let w = tau * (1.0 - tau);
    [w * p, (1.0 - 2.0 * tau) * p + w * 2.0 * d]
}

/// Quadrature and mode tables of [`GeodesicEnds`].
#[derive(Clone, Debug)]
pub struct GeodesicBasis {
    /// Number of modes `K`.
    pub modes: usize,
    /// Gauss–Legendre nodes on `[0, 1]`.
    pub nodes: Vec<f64>,
    /// Their weights.
    pub weights: Vec<f64>,
    /// `table[q * modes + k]` = `[ψₖ, ψₖ']` at node `q`.
    pub table: Vec<[f64; 2]>,
}

impl GeodesicBasis {
    /// `modes` modes on a `nodes`-point Gauss–Legendre rule.
    pub fn new(modes: usize, nodes: usize) -> Self {
        let (xs, ws) = gauss_legendre(nodes);
        let table = xs
            .iter()
            .flat_map(|&x| (0..modes).map(move |k| end_mode(k, x)))
            .collect();
        Self {
            modes,
            nodes: xs,
            weights: ws,
            table,
        }
    }
}

/// The fixed-end geodesic problem from `x0` to `x1`.
#[derive(Clone, Copy, Debug)]
pub struct GeodesicEnds<'a, G, const N: usize> {
    /// The geometry.
    pub geom: &'a G,
    /// The curve family and quadrature.
    pub basis: &'a GeodesicBasis,
    /// Start shape.
    pub x0: [f64; N],
    /// End shape.
    pub x1: [f64; N],
}

impl<G: Geometry<N>, const N: usize> GeodesicEnds<'_, G, N> {
    /// Number of coefficients (`K N`, laid out `c[k N + i]`).
    pub fn unknowns(&self) -> usize {
        self.basis.modes * N
    }

    /// Shape and velocity (in τ) at quadrature node `q`.
    fn curve(&self, c: &[f64], q: usize) -> [[f64; N]; 2] {
        let (b, tau) = (self.basis, self.basis.nodes[q]);
        let modes = &b.table[q * b.modes..(q + 1) * b.modes];
        let mut out = [[0.0; N]; 2];
        for i in 0..N {
            let chord = self.x1[i] - self.x0[i];
            let (mut x, mut v) = (self.x0[i] + tau * chord, chord);
            for (k, m) in modes.iter().enumerate() {
                x += c[k * N + i] * m[0];
                v += c[k * N + i] * m[1];
            }
            out[0][i] = x;
            out[1][i] = v;
        }
        out
    }

    /// The velocity (in τ) at `τ = 0`: the initial velocity of the geodesic shot over `[0, 1]`.
    pub fn start_velocity(&self, c: &[f64]) -> [f64; N] {
        // ψₖ'(0) = Pₖ(−1) = (−1)ᵏ
        core::array::from_fn(|i| {
            let modes: f64 = (0..self.basis.modes)
                .map(|k| {
                    if k % 2 == 0 {
                        c[k * N + i]
                    } else {
                        -c[k * N + i]
                    }
                })
                .sum();
            self.x1[i] - self.x0[i] + modes
        })
    }

    /// `Lᵀ(x) v` with `g(x) = L Lᵀ`, so that `‖Lᵀ v‖² = g(v, v)`.
    #[allow(clippy::needless_range_loop)] // triangular index arithmetic
    fn local<S: Scalar>(
        &self,
        x: &[S; N],
        v: &[S; N],
        jet: &mut GeometryJet<S, N>,
    ) -> Result<([S; N], [[S; N]; N]), RitzError> {
        self.geom.eval(x, Level::Metric, jet)?;
        let l = cholesky(&jet.g, "metric")?;
        let mut r = [S::zero(); N];
        for i in 0..N {
            for j in i..N {
                r[i] += l[j][i] * v[j];
            }
        }
        Ok((r, l))
    }

    /// The length `∫ ‖ẋ‖_g dτ` of the curve with coefficients `c` (on the quadrature rule).
    ///
    /// # Errors
    /// [`RitzError`] when the geometry fails at a node or the length is not finite.
    pub fn length(&self, c: &[f64], ws: &mut Workspace) -> Result<f64, RitzError> {
        self.value(c, ws)?;
        let mut total = 0.0;
        for (q, w) in self.basis.weights.iter().enumerate() {
            let s: f64 = ws.r[q * N..(q + 1) * N].iter().map(|r| r * r).sum();
            total += w.sqrt() * s.sqrt();
        }
        if total.is_finite() {
            Ok(total)
        } else {
            Err(RitzError::NonFinite)
        }
    }

    /// Minimize the energy over the coefficients from `c` (updated in place); returns it.
    ///
    /// # Errors
    /// [`RitzError`] when the geometry fails at the start coefficients.
    pub fn minimize<const M: usize>(
        &self,
        c: &mut [f64],
        ws: &mut Workspace,
    ) -> Result<f64, RitzError> {
        self.minimize_to::<M>(c, ws, REL_DECREASE)
    }

    /// [`Self::minimize`], stopping once an accepted step lowers the energy by less than `rel`
    /// relatively.
    ///
    /// # Errors
    /// [`RitzError`] when the geometry fails at the start coefficients.
    pub fn minimize_to<const M: usize>(
        &self,
        c: &mut [f64],
        ws: &mut Workspace,
        rel: f64,
    ) -> Result<f64, RitzError> {
        gauss_newton::minimize_to::<_, M>(self, c, ws, rel)
    }
}

/// The energy as a sum of squares: the residuals `r_q` at the quadrature nodes.
impl<G: Geometry<N>, const N: usize> SumOfSquares for GeodesicEnds<'_, G, N> {
    fn unknowns(&self) -> usize {
        GeodesicEnds::unknowns(self)
    }

    fn residuals(&self, c: &[f64], ws: &mut Workspace) -> Result<(), RitzError> {
        let q_n = self.basis.nodes.len();
        ws.size(q_n * N, self.unknowns());
        let mut jet = GeometryJet::<f64, N>::default();
        for q in 0..q_n {
            let [x, v] = self.curve(c, q);
            let (r, _) = self.local(&x, &v, &mut jet)?;
            ws.evals += 1;
            let sq = self.basis.weights[q].sqrt();
            for (i, ri) in r.iter().enumerate() {
                ws.r[q * N + i] = sq * ri;
            }
        }
        Ok(())
    }

    /// The shape derivatives in `Dual<M>` lanes (`⌈N / M⌉` evaluations per node); `∂r/∂ẋ = Lᵀ`
    /// from their real parts.
    fn residuals_and_jacobian<const M: usize>(
        &self,
        c: &[f64],
        ws: &mut Workspace,
    ) -> Result<(), RitzError> {
        let b = self.basis;
        let p = self.unknowns();
        let q_n = b.nodes.len();
        ws.size(q_n * N, p);
        let mut jet = GeometryJet::<Dual<M>, N>::default();
        for q in 0..q_n {
            let [x, v] = self.curve(c, q);
            let vd = v.map(Dual::constant);
            // dx[i][j] = ∂rᵢ/∂xⱼ, dv[i][j] = ∂rᵢ/∂vⱼ = Lⱼᵢ
            let mut dx = [[0.0; N]; N];
            let mut dv = [[0.0; N]; N];
            let mut r0 = [0.0; N];
            let mut first = 0;
            while first < N {
                let xd: [Dual<M>; N] = core::array::from_fn(|j| {
                    Dual::variable(x[j], j.checked_sub(first).unwrap_or(usize::MAX))
                });
                let (r, l) = self.local(&xd, &vd, &mut jet)?;
                ws.evals += 1;
                for (i, ri) in r.iter().enumerate() {
                    r0[i] = ri.re;
                    for (lane, &d) in ri.du.iter().enumerate().take(N - first) {
                        dx[i][first + lane] = d;
                    }
                    for (j, dvj) in dv[i].iter_mut().enumerate() {
                        *dvj = if j >= i { l[j][i].re } else { 0.0 };
                    }
                }
                first += M.max(1);
            }
            let sq = b.weights[q].sqrt();
            let modes = &b.table[q * b.modes..(q + 1) * b.modes];
            for i in 0..N {
                let row = q * N + i;
                ws.r[row] = sq * r0[i];
                let jr = &mut ws.jac[row * p..(row + 1) * p];
                for (k, m) in modes.iter().enumerate() {
                    for j in 0..N {
                        jr[k * N + j] = sq * (dx[i][j] * m[0] + dv[i][j] * m[1]);
                    }
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testgeom::{ClosedForm, FlatCartesian, Sphere};

    /// The Jacobian against central differences of the residuals, at chunk widths 1 and 2.
    #[test]
    fn jacobian_matches_finite_differences() {
        let basis = GeodesicBasis::new(5, 10);
        let prob = GeodesicEnds {
            geom: &ClosedForm,
            basis: &basis,
            x0: [0.4, -0.3],
            x1: [1.1, 0.6],
        };
        let p = prob.unknowns();
        let c: Vec<f64> = (0..p).map(|k| 0.1 * (k as f64 * 0.9).sin()).collect();
        let (mut one, mut two) = (Workspace::default(), Workspace::default());
        prob.jacobian::<1>(&c, &mut one).unwrap();
        prob.jacobian::<2>(&c, &mut two).unwrap();
        assert_eq!(one.evals, 2 * two.evals);
        let scale = one.jac.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let mut ws = Workspace::default();
        let h = 1e-6;
        for col in 0..p {
            let (mut cp, mut cm) = (c.clone(), c.clone());
            cp[col] += h;
            cm[col] -= h;
            prob.value(&cp, &mut ws).unwrap();
            let rp = ws.r.clone();
            prob.value(&cm, &mut ws).unwrap();
            for (row, (a, b)) in rp.iter().zip(&ws.r).enumerate() {
                let fd = (a - b) / (2.0 * h);
                let (ad, ad2) = (one.jac[row * p + col], two.jac[row * p + col]);
                assert!(
                    (fd - ad).abs() <= 1e-6 * scale,
                    "row {row} col {col}: {ad} vs {fd}"
                );
                assert!((ad - ad2).abs() <= 1e-13 * scale);
            }
        }
    }

    /// Closed forms: in flat space the minimizer is the straight segment (length = chord); on
    /// the round sphere the great-circle arc (length from the spherical law of cosines), from a
    /// start that is not the answer.
    #[test]
    fn minimizers_are_the_closed_form_geodesics() {
        let basis = GeodesicBasis::new(10, 20);
        let (x0, x1) = ([0.2, -0.4], [1.0, 0.5]);
        let flat = GeodesicEnds {
            geom: &FlatCartesian::<2>,
            basis: &basis,
            x0,
            x1,
        };
        let mut ws = Workspace::default();
        let mut c: Vec<f64> = (0..flat.unknowns()).map(|k| 0.05 * k as f64).collect();
        let e = flat.minimize::<2>(&mut c, &mut ws).unwrap();
        let chord = ((x1[0] - x0[0]).powi(2) + (x1[1] - x0[1]).powi(2)).sqrt();
        assert!((e.sqrt() - chord).abs() < 1e-12 * chord, "{e} vs {chord}");
        assert!((flat.length(&c, &mut ws).unwrap() - chord).abs() < 1e-12);
        // sphere in (colatitude θ, longitude φ): cos d = cos θ₀ cos θ₁ + sin θ₀ sin θ₁ cos Δφ
        let (s0, s1) = ([1.0, 0.2], [1.4, 1.3]);
        let sphere = GeodesicEnds {
            geom: &Sphere,
            basis: &basis,
            x0: s0,
            x1: s1,
        };
        let mut c = vec![0.0; sphere.unknowns()];
        let e = sphere.minimize::<2>(&mut c, &mut ws).unwrap();
        let d =
            (s0[0].cos() * s1[0].cos() + s0[0].sin() * s1[0].sin() * (s1[1] - s0[1]).cos()).acos();
        assert!((e.sqrt() - d).abs() < 1e-9 * d, "{} vs {d}", e.sqrt());
        assert!((sphere.length(&c, &mut ws).unwrap() - d).abs() < 1e-9 * d);
        let v0 = sphere.start_velocity(&c);
        assert!(v0.iter().all(|v| v.is_finite()));
    }
}
