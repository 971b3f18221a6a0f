//! The fixed-end spline problem on the curve family of [`Basis`], minimized by Gauss–Newton.
//!
//! With both ends and the duration `T` fixed, the cost of a curve of the family is a sum of
//! squares over the quadrature nodes `τ_q` (weights `w_q`):
//!
//! ```text
//! J(c) = T Σ_q w_q ‖a(τ_q)‖²_m = Σ_q ‖r_q‖²,    r_q = √(T w_q) B(x_q) a(τ_q),
//! a = ẍ + Γ(ẋ, ẋ)   (the covariant acceleration, physical time t = T τ)
//! ```
//!
//! with `m = g` and `B = Lᵀ` (`g = L Lᵀ`) for the Riemannian cubic, and `m = h` (the induced
//! metric) and `B = U⁻¹` (`h* = U Uᵀ`) for the effort spline, so that `‖B a‖² = ‖a‖²_m` in
//! both cases. Each `r_q` depends on the coefficients only through the shape, velocity and
//! acceleration at its node, which are linear in them: the Jacobian is assembled from the
//! `N × 3N` local derivatives of `r_q`, times the basis tables. Those in the shape are computed
//! exactly in dual numbers (`⌈N / M⌉` evaluations of the geometry per node for `Dual<M>`);
//! `r_q` is linear in the acceleration and quadratic in the velocity at a fixed shape, so the
//! others follow from the real parts of the same evaluation.
//!
//! The effort cost needs `h*` but not `∇h*`. When the actuator cometric is the same at every
//! shape (every spec's is: a constant matrix), `h* = g⁻¹ g̃⁻¹ g⁻¹` follows from `g⁻¹` and the
//! constant `g̃⁻¹` ([`ConstantCometric`]), so the geometry is evaluated to
//! [`Level::Christoffel`] only, as for the cubic, instead of [`Level::Induced`], whose `h*` and
//! `∇h*` stage is 38 % of that level's tape at six links.

use super::basis::Basis;
use super::gauss_newton::{self, SumOfSquares, Workspace};
use crate::dual::Dual;
use crate::geometry::{Geometry, GeometryError, GeometryJet, Level};
use crate::problem::{cholesky, cubic};
use crate::scalar::Scalar;
use crate::shoot::systems::SplineKind;

/// Why a direct solve failed.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum RitzError {
    /// The geometry failed at a quadrature node.
    #[error("geometry at a quadrature node: {0}")]
    Geometry(#[from] GeometryError),
    /// The cost or a residual was not finite.
    #[error("non-finite cost")]
    NonFinite,
}

/// The inverse actuator cometric `g̃⁻¹ = g h* g` of a geometry whose cometric is constant over
/// the shape space (the induced metric is `h = g g̃ g`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantCometric<const N: usize> {
    /// `g̃⁻¹`.
    pub inverse: [[f64; N]; N],
}

/// How closely `g h* g` must agree between shapes, relative to its largest entry, to be taken
/// for a constant: rounding of a swimmer's `g h* g` is about 1e-15 of it; a cometric that
/// varies with the shape changes it at order one.
const CONSTANT_TOL: f64 = 1e-10;

impl<const N: usize> ConstantCometric<N> {
    /// `g h* g` at each of `shapes` (in `f64`, [`Level::Induced`]); `Some` when it is finite and
    /// the same at all of them to 1e-10 relative to its largest entry, `None` when it varies (a
    /// geometry whose cometric depends on the shape: its effort cost then reads `h*` from the
    /// geometry), when the geometry fails, or when there are no shapes.
    pub fn of<G: Geometry<N>>(geom: &G, shapes: &[[f64; N]]) -> Option<Self> {
        let mut jet = GeometryJet::<f64, N>::default();
        let mut first: Option<[[f64; N]; N]> = None;
        for x in shapes {
            geom.eval(x, Level::Induced, &mut jet).ok()?;
            let w = mat_mul(&mat_mul(&jet.g, &jet.h_inv), &jet.g);
            if w.iter().flatten().any(|v| !v.is_finite()) {
                return None;
            }
            match &first {
                None => first = Some(w),
                Some(w0) => {
                    let scale = w0.iter().flatten().fold(0.0_f64, |m, v| m.max(v.abs()));
                    let same = w0
                        .iter()
                        .flatten()
                        .zip(w.iter().flatten())
                        .all(|(a, b)| (a - b).abs() <= CONSTANT_TOL * scale);
                    if !same {
                        return None;
                    }
                }
            }
        }
        first.map(|inverse| Self { inverse })
    }

    /// `h* = g⁻¹ g̃⁻¹ g⁻¹` from `g⁻¹`.
    fn induced_inverse<S: Scalar>(&self, g_inv: &[[S; N]; N]) -> [[S; N]; N] {
        // t = g⁻¹ g̃⁻¹, then t g⁻¹
        let t: [[S; N]; N] = core::array::from_fn(|i| {
            core::array::from_fn(|j| {
                (0..N).fold(S::zero(), |s, k| s + g_inv[i][k].scale(self.inverse[k][j]))
            })
        });
        core::array::from_fn(|i| {
            core::array::from_fn(|j| (0..N).fold(S::zero(), |s, k| s + t[i][k] * g_inv[k][j]))
        })
    }
}

/// The product of two `N × N` matrices.
fn mat_mul<const N: usize>(a: &[[f64; N]; N], b: &[[f64; N]; N]) -> [[f64; N]; N] {
    core::array::from_fn(|i| core::array::from_fn(|j| (0..N).map(|k| a[i][k] * b[k][j]).sum()))
}

/// The fixed-end problem: boundary data `(x₀, v₀)` at `t = 0` and `(x₁, v₁)` at `t = T`.
#[derive(Clone, Copy, Debug)]
pub struct FixedEnds<'a, G, const N: usize> {
    /// The (scaled) geometry.
    pub geom: &'a G,
    /// Which spline's cost.
    pub kind: SplineKind,
    /// The curve family and quadrature.
    pub basis: &'a Basis,
    /// Start shape.
    pub x0: [f64; N],
    /// Start velocity.
    pub v0: [f64; N],
    /// End shape.
    pub x1: [f64; N],
    /// End velocity.
    pub v1: [f64; N],
    /// The duration `T > 0`.
    pub duration: f64,
    /// The effort cost's constant cometric, if the geometry has one ([`ConstantCometric::of`]):
    /// then `h*` is computed from `g⁻¹` and the geometry evaluated to [`Level::Christoffel`]
    /// only. `None` reads `h*` from the geometry ([`Level::Induced`]). Unused by the cubic.
    pub cometric: Option<&'a ConstantCometric<N>>,
}

/// A solve stops when an accepted step lowers the cost by less than this, relatively.
const REL_DECREASE: f64 = 1e-11;

impl<G: Geometry<N>, const N: usize> FixedEnds<'_, G, N> {
    /// Number of coefficients (`K N`, laid out `c[k N + i]`).
    pub fn unknowns(&self) -> usize {
        self.basis.modes * N
    }

    fn level(&self) -> Level {
        match (self.kind, self.cometric) {
            (SplineKind::Cubic, _) | (SplineKind::Effort, Some(_)) => Level::Christoffel,
            (SplineKind::Effort, None) => Level::Induced,
        }
    }

    /// The boundary data as the Hermite curve's coefficients `[x₀, T v₀, x₁, T v₁]`.
    fn data(&self, i: usize) -> [f64; 4] {
        let t = self.duration;
        [self.x0[i], t * self.v0[i], self.x1[i], t * self.v1[i]]
    }

    /// `T⁻ᵈ` for `d = 0 … 3`: the `d`-th derivative in physical time is `T⁻ᵈ` times the one in
    /// τ (`t = T τ`).
    fn time_scale(&self) -> [f64; 4] {
        let t = self.duration;
        [1.0, 1.0 / t, 1.0 / (t * t), 1.0 / (t * t * t)]
    }

    /// The first `D` derivatives in physical time of the curve with coefficients `c`, from
    /// the Hermite weights `h[d]` and the bubble modes' derivatives `bubble(k)[d]` at one τ.
    fn assemble<const D: usize, B: AsRef<[f64]>>(
        &self,
        c: &[f64],
        h: &[[f64; 4]],
        bubbles: &[B],
    ) -> [[f64; N]; D] {
        let scale = self.time_scale();
        let data: [[f64; 4]; N] = core::array::from_fn(|i| self.data(i));
        let mut out = [[0.0; N]; D];
        for (deriv, o) in out.iter_mut().enumerate() {
            for (oi, d) in o.iter_mut().zip(&data) {
                *oi = (0..4).map(|m| h[deriv][m] * d[m]).sum();
            }
            // mode by mode over the contiguous coefficients `c[k N .. (k + 1) N]`
            for (bk, ck) in bubbles.iter().zip(c.chunks_exact(N)) {
                let w = bk.as_ref()[deriv];
                for (oi, cki) in o.iter_mut().zip(ck) {
                    *oi += cki * w;
                }
            }
            for oi in o.iter_mut() {
                *oi *= scale[deriv];
            }
        }
        out
    }

    /// Shape, velocity and acceleration (physical time) at quadrature node `q`.
    pub fn curve(&self, c: &[f64], q: usize) -> [[f64; N]; 3] {
        let b = self.basis;
        self.assemble(c, &b.hermite[q], &b.bubbles[q * b.modes..(q + 1) * b.modes])
    }

    /// Shape and its first three derivatives (physical time) at `τ ∈ [0, 1]`.
    pub fn derivatives_at(&self, c: &[f64], tau: f64) -> [[f64; N]; 4] {
        let bubbles: Vec<[f64; 4]> = (0..self.basis.modes)
            .map(|k| super::basis::bubble(k, tau))
            .collect();
        self.assemble(c, &super::basis::hermite_weights(tau), &bubbles)
    }

    /// Acceleration and jerk (physical time) at `t = 0`; position and velocity are the data.
    pub fn start_derivatives(&self, c: &[f64]) -> ([f64; N], [f64; N]) {
        let [_, _, acc, jerk] = self.derivatives_at(c, 0.0);
        (acc, jerk)
    }

    /// `B(x) a` with `a = ẍ + Γ(ẋ, ẋ)`, so that `‖B a‖² = ‖a‖²_m`.
    fn local<S: Scalar>(
        &self,
        x: &[S; N],
        xd: &[S; N],
        xdd: &[S; N],
        jet: &mut GeometryJet<S, N>,
    ) -> Result<[S; N], GeometryError> {
        self.geom.eval(x, self.level(), jet)?;
        if let (SplineKind::Effort, Some(c)) = (self.kind, self.cometric) {
            jet.h_inv = c.induced_inverse(&jet.g_inv);
        }
        let a = cubic::covariant_acceleration(jet, xd, xdd);
        let f = self.factor(&jet.g, &jet.h_inv)?;
        Ok(self.apply_b(&f, &a))
    }

    /// The Cholesky factor behind `B`: `L` of `g` (cubic) or `U` of `h*` (effort).
    fn factor<S: Scalar>(
        &self,
        g: &[[S; N]; N],
        h_inv: &[[S; N]; N],
    ) -> Result<[[S; N]; N], GeometryError> {
        match self.kind {
            SplineKind::Cubic => cholesky(g, "metric"),
            SplineKind::Effort => cholesky(h_inv, "induced metric"),
        }
    }

    /// `B a` from the factor: `Lᵀ a` (cubic) or `U⁻¹ a` by forward substitution (effort).
    #[allow(clippy::needless_range_loop)] // triangular index arithmetic
    fn apply_b<S: Scalar>(&self, f: &[[S; N]; N], a: &[S; N]) -> [S; N] {
        let mut r = [S::zero(); N];
        match self.kind {
            SplineKind::Cubic => {
                for (i, ri) in r.iter_mut().enumerate() {
                    for (j, aj) in a.iter().enumerate().skip(i) {
                        *ri += f[j][i] * *aj;
                    }
                }
            }
            SplineKind::Effort => {
                for i in 0..N {
                    let mut s = a[i];
                    for j in 0..i {
                        s -= f[i][j] * r[j];
                    }
                    r[i] = s / f[i][i];
                }
            }
        }
        r
    }

    /// The local derivatives `d[i][blk][j] = ∂rᵢ / ∂(x, ẋ, ẍ)[blk][j]` and `r` at one node, with
    /// only the shape in dual lanes (`⌈N / M⌉` evaluations; the count is returned): `r = B(x) a`
    /// with `a = ẍ + Γ(x)(ẋ, ẋ)` is linear in `ẍ` and quadratic in `ẋ` at a fixed shape, so
    /// `∂r/∂ẍ = B` and `∂r/∂ẋⱼ = 2 B Γ(ẋ, eⱼ)` come from the real parts of the same jet.
    #[allow(clippy::needless_range_loop)] // small dense matrix index arithmetic
    fn shape_seeded<const M: usize>(
        &self,
        base: &[[f64; N]; 3],
        jet: &mut GeometryJet<Dual<M>, N>,
        d: &mut [[[f64; N]; 3]; N],
        r0: &mut [f64; N],
    ) -> Result<usize, GeometryError> {
        let xd = base[1].map(Dual::constant);
        let xdd = base[2].map(Dual::constant);
        let mut evals = 0;
        let mut first = 0;
        while first < N {
            // shape coordinate j is lane j − first of this chunk (a constant outside 0..M)
            let x: [Dual<M>; N] = core::array::from_fn(|j| {
                Dual::variable(base[0][j], j.checked_sub(first).unwrap_or(usize::MAX))
            });
            let r = self.local(&x, &xd, &xdd, jet)?;
            evals += 1;
            for (i, ri) in r.iter().enumerate() {
                r0[i] = ri.re;
                for (lane, &dv) in ri.du.iter().enumerate().take(N - first) {
                    d[i][0][first + lane] = dv;
                }
            }
            first += M.max(1);
        }
        // B = ∂r/∂a, column by column through the same triangular factor as `local`
        let b = self.b_matrix(jet)?;
        for i in 0..N {
            for j in 0..N {
                d[i][2][j] = b[i][j];
                // ∂aᵏ/∂ẋⱼ = 2 Γᵏⱼₘ ẋᵐ
                let mut s = 0.0;
                for (k, bik) in b[i].iter().enumerate() {
                    let da: f64 = (0..N)
                        .map(|m| jet.christoffel[k][j][m].re * base[1][m])
                        .sum();
                    s += bik * 2.0 * da;
                }
                d[i][1][j] = s;
            }
        }
        Ok(evals)
    }

    /// `B` (with `r = B a`, `b[i][j] = ∂rᵢ/∂aⱼ`) from the real parts of an evaluated jet: the
    /// columns `B eⱼ`.
    fn b_matrix<const M: usize>(
        &self,
        jet: &GeometryJet<Dual<M>, N>,
    ) -> Result<[[f64; N]; N], GeometryError> {
        let re = |m: &[[Dual<M>; N]; N]| m.map(|row| row.map(|v| v.re));
        let f = self.factor(&re(&jet.g), &re(&jet.h_inv))?;
        let mut b = [[0.0; N]; N];
        for col in 0..N {
            let e: [f64; N] = core::array::from_fn(|k| if k == col { 1.0 } else { 0.0 });
            for (bi, ci) in b.iter_mut().zip(self.apply_b(&f, &e)) {
                bi[col] = ci;
            }
        }
        Ok(b)
    }

    /// The cost `J(c)`; leaves the residuals in `ws`.
    ///
    /// # Errors
    /// [`RitzError`] when the geometry fails at a node or the cost is not finite.
    pub fn value(&self, c: &[f64], ws: &mut Workspace) -> Result<f64, RitzError> {
        SumOfSquares::value(self, c, ws)
    }

    /// Minimize `J` over the coefficients from `c` (updated in place) by Gauss–Newton with
    /// backtracking with exact Jacobians in `Dual<M>`; returns the minimal cost.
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

    /// [`Self::minimize`], stopping once an accepted step lowers the cost by less than `rel`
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

/// `J` as a sum of squares: the residuals `r_q` at the quadrature nodes.
impl<G: Geometry<N>, const N: usize> SumOfSquares for FixedEnds<'_, G, N> {
    fn unknowns(&self) -> usize {
        FixedEnds::unknowns(self)
    }

    fn residuals(&self, c: &[f64], ws: &mut Workspace) -> Result<(), RitzError> {
        let q_n = self.basis.nodes.len();
        ws.size(q_n * N, self.unknowns());
        let mut jet = GeometryJet::<f64, N>::default();
        for q in 0..q_n {
            let [x, xd, xdd] = self.curve(c, q);
            let r = self.local(&x, &xd, &xdd, &mut jet)?;
            ws.evals += 1;
            let sq = (self.duration * self.basis.weights[q]).sqrt();
            for (i, ri) in r.iter().enumerate() {
                ws.r[q * N + i] = sq * ri;
            }
        }
        Ok(())
    }

    fn residuals_and_jacobian<const M: usize>(
        &self,
        c: &[f64],
        ws: &mut Workspace,
    ) -> Result<(), RitzError> {
        let b = self.basis;
        let p = self.unknowns();
        let q_n = b.nodes.len();
        ws.size(q_n * N, p);
        let t = self.duration;
        let scale = self.time_scale();
        let mut jet = GeometryJet::<Dual<M>, N>::default();
        for q in 0..q_n {
            let base = self.curve(c, q);
            // d[i][blk][j] = ∂rᵢ / ∂(x, ẋ, ẍ)[blk][j]
            let mut d = [[[0.0; N]; 3]; N];
            let mut r0 = [0.0; N];
            ws.evals += self.shape_seeded(&base, &mut jet, &mut d, &mut r0)?;
            let sq = (t * b.weights[q]).sqrt();
            let bub = &b.bubbles[q * b.modes..(q + 1) * b.modes];
            for i in 0..N {
                let row = q * N + i;
                ws.r[row] = sq * r0[i];
                let jr = &mut ws.jac[row * p..(row + 1) * p];
                for (k, bk) in bub.iter().enumerate() {
                    let w = [bk[0], bk[1] * scale[1], bk[2] * scale[2]];
                    for j in 0..N {
                        jr[k * N + j] =
                            sq * (d[i][0][j] * w[0] + d[i][1][j] * w[1] + d[i][2][j] * w[2]);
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
    use crate::testgeom::ClosedForm;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// The fixed-end problem of these tests: ends, duration and basis shared, on `geom`.
    fn fixture<'a, G: Geometry<2>>(
        geom: &'a G,
        kind: SplineKind,
        basis: &'a Basis,
        cometric: Option<&'a ConstantCometric<2>>,
    ) -> FixedEnds<'a, G, 2> {
        FixedEnds {
            geom,
            kind,
            basis,
            x0: [0.4, -0.3],
            v0: [0.8, 0.5],
            x1: [1.1, 0.6],
            v1: [-0.2, 0.9],
            duration: 1.7,
            cometric,
        }
    }

    /// The closed-form metric with the actuator cometric `g̃ = W⁻¹` (constant, or scaled by
    /// `1 + ½ sin r₀` when `vary`): `h* = g⁻¹ W g⁻¹`. Records the highest level asked for.
    struct Actuated {
        w: [[f64; 2]; 2],
        vary: bool,
        highest: AtomicUsize,
    }

    impl Geometry<2> for Actuated {
        fn info(&self) -> crate::geometry::SystemInfo<2> {
            ClosedForm.info()
        }

        fn eval<S: Scalar>(
            &self,
            r: &[S; 2],
            level: Level,
            out: &mut GeometryJet<S, 2>,
        ) -> Result<(), GeometryError> {
            self.highest.fetch_max(level as usize, Ordering::Relaxed);
            ClosedForm.eval(r, level, out)?;
            if level.has_induced() {
                let f = if self.vary {
                    1.0 + 0.5 * r[0].re().sin()
                } else {
                    1.0
                };
                let w = self.w.map(|row| row.map(|v| v * f));
                out.h_inv = ConstantCometric { inverse: w }.induced_inverse(&out.g_inv);
            }
            Ok(())
        }

        fn connection<S: Scalar>(&self, r: &[S; 2]) -> [[S; 2]; 3] {
            ClosedForm.connection(r)
        }
    }

    /// With a constant cometric the effort cost computes `h*` from `g⁻¹` and asks the geometry
    /// for Γ only, with the same cost and Jacobian as from the geometry's own `h*`; a cometric
    /// that varies with the shape is not taken for a constant.
    #[test]
    fn a_constant_cometric_gives_the_same_effort_cost_from_the_christoffel_level() {
        let w = [[1.7, -0.4], [-0.4, 0.6]];
        let geom = Actuated {
            w,
            vary: false,
            highest: AtomicUsize::new(0),
        };
        let shapes = [[0.4, -0.3], [1.1, 0.6], [-0.7, 0.2]];
        let c = ConstantCometric::of(&geom, &shapes).expect("a constant cometric");
        for (a, b) in c.inverse.iter().flatten().zip(w.iter().flatten()) {
            assert!((a - b).abs() <= 1e-13, "{a} vs {b}");
        }
        let varying = Actuated {
            w,
            vary: true,
            highest: AtomicUsize::new(0),
        };
        assert_eq!(ConstantCometric::of(&varying, &shapes), None);
        assert_eq!(ConstantCometric::of(&geom, &[]), None);

        let basis = Basis::new(5, 12);
        let prob = |cometric| fixture(&geom, SplineKind::Effort, &basis, cometric);
        let p = prob(None).unknowns();
        let coeffs: Vec<f64> = (0..p).map(|k| 0.1 * (k as f64 * 0.9).sin()).collect();
        let (mut read, mut computed) = (Workspace::default(), Workspace::default());
        prob(None).jacobian::<2>(&coeffs, &mut read).unwrap();
        assert_eq!(
            geom.highest.swap(0, Ordering::Relaxed),
            Level::Induced as usize
        );
        prob(Some(&c))
            .jacobian::<2>(&coeffs, &mut computed)
            .unwrap();
        assert_eq!(
            geom.highest.load(Ordering::Relaxed),
            Level::Christoffel as usize
        );
        let scale = read.jac.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for (a, b) in read.r.iter().zip(&computed.r) {
            assert!((a - b).abs() <= 1e-13 * scale, "residual {a} vs {b}");
        }
        for (a, b) in read.jac.iter().zip(&computed.jac) {
            assert!((a - b).abs() <= 1e-13 * scale, "Jacobian {a} vs {b}");
        }
        let (j_read, j_computed) = (
            prob(None).value(&coeffs, &mut read).unwrap(),
            prob(Some(&c)).value(&coeffs, &mut computed).unwrap(),
        );
        assert!(
            (j_read - j_computed).abs() <= 1e-13 * j_read,
            "{j_read} vs {j_computed}"
        );
    }

    /// The Jacobian (the shape in dual lanes, ẋ and ẍ by hand) against central differences of
    /// the residuals, and the same at chunk widths 1 and 3 (two evaluations per node and one),
    /// for both costs.
    #[test]
    fn jacobian_matches_finite_differences_at_every_width() {
        let basis = Basis::new(5, 12);
        for kind in [SplineKind::Cubic, SplineKind::Effort] {
            let prob = fixture(&ClosedForm, kind, &basis, None);
            let p = prob.unknowns();
            let c: Vec<f64> = (0..p).map(|k| 0.1 * (k as f64 * 0.9).sin()).collect();
            let (mut one, mut three) = (Workspace::default(), Workspace::default());
            prob.jacobian::<1>(&c, &mut one).unwrap();
            prob.jacobian::<3>(&c, &mut three).unwrap();
            assert_eq!(one.evals, 2 * three.evals);
            let scale = one.jac.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            for (a, b) in one.jac.iter().zip(&three.jac) {
                assert!((a - b).abs() <= 1e-13 * scale, "{kind:?}: {a} vs {b}");
            }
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
                    let ad = three.jac[row * p + col];
                    assert!(
                        (fd - ad).abs() <= 1e-6 * scale,
                        "{kind:?} row {row} col {col}: {ad} vs {fd}"
                    );
                }
            }
        }
    }
}
