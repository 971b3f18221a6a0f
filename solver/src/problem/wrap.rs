//! Geometry wrappers used internally by the shooting solver.
//!
//! * [`Scaled`] divides the metric by a constant λ (non-dimensionalization: swimmer metrics are
//!   ~10⁻³). Γ and R are unchanged, g⁻¹ is multiplied by λ and, since h = M g̃ M, h* and ∇h*
//!   by λ². A cost ∫ g(a,a) scales by 1/λ, ∫ h*(E,E) by 1/λ², a pathlength by 1/√λ.
//! * [`Homotopy`] is the metric "frozen" at a base shape r₀ and deformed toward the true one:
//!   g_s(r) = g(r₀ + s (r − r₀)). By the chain rule Γ_s(r) = s Γ(φ), R_s(r) = s² R(φ),
//!   h*_s(r) = h*(φ), ∇h*_s(r) = s ∇h*(φ) with φ = r₀ + s (r − r₀). At s = 0 the space is flat
//!   with the constant metric g(r₀); at s = 1 it is the true geometry.
//! * [`EffortBlend`] deforms the effort problem's induced metric from g (the cubic) to h.

use crate::geometry::{Geometry, GeometryError, GeometryJet, Level, SystemInfo};
use crate::scalar::Scalar;

/// The geometry with its metric divided by `lambda`.
#[derive(Clone, Copy, Debug)]
pub struct Scaled<'a, G> {
    /// The wrapped geometry.
    pub inner: &'a G,
    /// The constant the metric is divided by (> 0).
    pub lambda: f64,
}

impl<G: Geometry<N>, const N: usize> Geometry<N> for Scaled<'_, G> {
    fn info(&self) -> SystemInfo<N> {
        self.inner.info()
    }

    #[inline]
    fn eval<S: Scalar>(
        &self,
        r: &[S; N],
        level: Level,
        out: &mut GeometryJet<S, N>,
    ) -> Result<(), GeometryError> {
        self.inner.eval(r, level, out)?;
        let inv = 1.0 / self.lambda;
        let l2 = self.lambda * self.lambda;
        for i in 0..N {
            for j in 0..N {
                out.g[i][j] = out.g[i][j].scale(inv);
                out.g_inv[i][j] = out.g_inv[i][j].scale(self.lambda);
            }
        }
        if level.has_induced() {
            for i in 0..N {
                for j in 0..N {
                    out.h_inv[i][j] = out.h_inv[i][j].scale(l2);
                    for k in 0..N {
                        out.nabla_h_inv[k][i][j] = out.nabla_h_inv[k][i][j].scale(l2);
                    }
                }
            }
        }
        Ok(())
    }

    fn connection<S: Scalar>(&self, r: &[S; N]) -> [[S; N]; 3] {
        self.inner.connection(r)
    }
}

/// The metric frozen at `base` and deformed toward the true metric by `s ∈ [0, 1]`.
#[derive(Clone, Copy, Debug)]
pub struct Homotopy<'a, G, const N: usize> {
    /// The wrapped geometry.
    pub inner: &'a G,
    /// The shape the metric is frozen at.
    pub base: [f64; N],
    /// The homotopy parameter (0: frozen, 1: true metric).
    pub s: f64,
}

impl<G: Geometry<N>, const N: usize> Geometry<N> for Homotopy<'_, G, N> {
    fn info(&self) -> SystemInfo<N> {
        self.inner.info()
    }

    #[inline]
    fn eval<S: Scalar>(
        &self,
        r: &[S; N],
        level: Level,
        out: &mut GeometryJet<S, N>,
    ) -> Result<(), GeometryError> {
        let s = self.s;
        let phi: [S; N] = core::array::from_fn(|i| {
            S::from_f64(self.base[i]) + (r[i] - S::from_f64(self.base[i])).scale(s)
        });
        self.inner.eval(&phi, level, out)?;
        if level.has_christoffel() {
            for gk in &mut out.christoffel {
                for gki in gk.iter_mut() {
                    for x in gki.iter_mut() {
                        *x = x.scale(s);
                    }
                }
            }
        }
        if level.has_curvature() {
            let s2 = s * s;
            for rl in &mut out.riemann {
                for a in rl.iter_mut() {
                    for b in a.iter_mut() {
                        for x in b.iter_mut() {
                            *x = x.scale(s2);
                        }
                    }
                }
            }
        }
        if level.has_induced() {
            for nk in &mut out.nabla_h_inv {
                for a in nk.iter_mut() {
                    for x in a.iter_mut() {
                        *x = x.scale(s);
                    }
                }
            }
        }
        Ok(())
    }

    fn connection<S: Scalar>(&self, r: &[S; N]) -> [[S; N]; 3] {
        let phi: [S; N] = core::array::from_fn(|i| {
            S::from_f64(self.base[i]) + (r[i] - S::from_f64(self.base[i])).scale(self.s)
        });
        self.inner.connection(&phi)
    }
}

/// The effort problem's induced metric blended from the metric itself (s = 0, where the effort
/// spline is the Riemannian cubic with E = a♭) to the true h = M g̃ M (s = 1):
/// h_s = (1 − s) g + s h. Since ∇g = 0, ∇h_s = s ∇h = −s h (∇h*) h, so
/// ∇ₖh*_s = s B (∇ₖh*) Bᵀ with B = h*_s h. Only h* and ∇h* change.
#[derive(Clone, Copy, Debug)]
pub struct EffortBlend<'a, G> {
    /// The wrapped geometry.
    pub inner: &'a G,
    /// The blend parameter (0: h = g, 1: the true induced metric).
    pub s: f64,
}

impl<G: Geometry<N>, const N: usize> Geometry<N> for EffortBlend<'_, G> {
    fn info(&self) -> SystemInfo<N> {
        self.inner.info()
    }

    #[inline]
    #[allow(clippy::needless_range_loop)] // small dense matrix products
    fn eval<S: Scalar>(
        &self,
        r: &[S; N],
        level: Level,
        out: &mut GeometryJet<S, N>,
    ) -> Result<(), GeometryError> {
        self.inner.eval(r, level, out)?;
        if !level.has_induced() {
            return Ok(());
        }
        let s = self.s;
        let h = crate::jet::sym_inverse_named(&out.h_inv, "induced metric")?;
        let mut hs = [[S::zero(); N]; N];
        for i in 0..N {
            for j in 0..N {
                hs[i][j] = out.g[i][j].scale(1.0 - s) + h[i][j].scale(s);
            }
        }
        let hs_inv = crate::jet::sym_inverse_named(&hs, "blended induced metric")?;
        // B = h*_s h
        let mut b = [[S::zero(); N]; N];
        for i in 0..N {
            for j in 0..N {
                let mut acc = S::zero();
                for m in 0..N {
                    acc += hs_inv[i][m] * h[m][j];
                }
                b[i][j] = acc;
            }
        }
        for k in 0..N {
            let nk = out.nabla_h_inv[k];
            // B nk Bᵀ, scaled by s
            let mut t = [[S::zero(); N]; N];
            for i in 0..N {
                for j in 0..N {
                    let mut acc = S::zero();
                    for m in 0..N {
                        acc += b[i][m] * nk[m][j];
                    }
                    t[i][j] = acc;
                }
            }
            for i in 0..N {
                for j in 0..N {
                    let mut acc = S::zero();
                    for m in 0..N {
                        acc += t[i][m] * b[j][m];
                    }
                    out.nabla_h_inv[k][i][j] = acc.scale(s);
                }
            }
        }
        out.h_inv = hs_inv;
        Ok(())
    }

    fn connection<S: Scalar>(&self, r: &[S; N]) -> [[S; N]; 3] {
        self.inner.connection(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testgeom::ClosedForm;

    fn jet<G: Geometry<2>>(g: &G, r: [f64; 2]) -> GeometryJet<f64, 2> {
        let mut j = GeometryJet::default();
        g.eval(&r, Level::Effort, &mut j).unwrap();
        j
    }

    fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
        a.iter()
            .zip(b)
            .all(|(x, y)| (x - y).abs() <= tol * (1.0 + y.abs()))
    }

    fn flat3(t: &[[[f64; 2]; 2]; 2]) -> Vec<f64> {
        t.iter().flatten().flatten().copied().collect()
    }

    #[test]
    fn wrappers_reduce_to_the_inner_geometry_at_the_ends() {
        let r = [0.3, -0.7];
        let base = jet(&ClosedForm, r);
        let one = jet(
            &EffortBlend {
                inner: &ClosedForm,
                s: 1.0,
            },
            r,
        );
        assert!(close(
            one.h_inv.as_flattened(),
            base.h_inv.as_flattened(),
            1e-12
        ));
        assert!(close(
            &flat3(&one.nabla_h_inv),
            &flat3(&base.nabla_h_inv),
            1e-12
        ));
        let zero = jet(
            &EffortBlend {
                inner: &ClosedForm,
                s: 0.0,
            },
            r,
        );
        assert!(close(
            zero.h_inv.as_flattened(),
            base.g_inv.as_flattened(),
            1e-12
        ));
        assert!(flat3(&zero.nabla_h_inv).iter().all(|x| x.abs() < 1e-15));
        let h1 = jet(
            &Homotopy {
                inner: &ClosedForm,
                base: [1.0, 1.0],
                s: 1.0,
            },
            r,
        );
        assert!(close(
            &flat3(&h1.christoffel),
            &flat3(&base.christoffel),
            1e-14
        ));
        let h0 = jet(
            &Homotopy {
                inner: &ClosedForm,
                base: [1.0, 1.0],
                s: 0.0,
            },
            r,
        );
        assert!(flat3(&h0.christoffel).iter().all(|x| x.abs() < 1e-15));
        let sc = jet(
            &Scaled {
                inner: &ClosedForm,
                lambda: 4.0,
            },
            r,
        );
        assert!(close(
            sc.g.as_flattened(),
            &base
                .g
                .as_flattened()
                .iter()
                .map(|x| x / 4.0)
                .collect::<Vec<_>>(),
            1e-14
        ));
        assert!(close(
            sc.h_inv.as_flattened(),
            &base
                .h_inv
                .as_flattened()
                .iter()
                .map(|x| x * 16.0)
                .collect::<Vec<_>>(),
            1e-14
        ));
    }

    #[test]
    fn blended_nabla_h_inv_matches_finite_differences() {
        // (∇ₖh*_s)ⁱʲ = ∂ₖh*_sⁱʲ + Γⁱₖₘ h*_sᵐʲ + Γʲₖₘ h*_sⁱᵐ, checked by central differences.
        let blend = EffortBlend {
            inner: &ClosedForm,
            s: 0.4,
        };
        let r = [0.3, -0.7];
        let j0 = jet(&blend, r);
        let d = 1e-6;
        for k in 0..2 {
            let mut rp = r;
            let mut rm = r;
            rp[k] += d;
            rm[k] -= d;
            let (jp, jm) = (jet(&blend, rp), jet(&blend, rm));
            for i in 0..2 {
                for j in 0..2 {
                    let mut v = (jp.h_inv[i][j] - jm.h_inv[i][j]) / (2.0 * d);
                    for m in 0..2 {
                        v += j0.christoffel[i][k][m] * j0.h_inv[m][j]
                            + j0.christoffel[j][k][m] * j0.h_inv[i][m];
                    }
                    assert!(
                        (v - j0.nabla_h_inv[k][i][j]).abs() < 1e-7,
                        "k {k} i {i} j {j}: {v} vs {}",
                        j0.nabla_h_inv[k][i][j]
                    );
                }
            }
        }
    }
}
