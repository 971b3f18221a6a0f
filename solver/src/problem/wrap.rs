//! Geometry wrappers used internally by the shooting solver.
//!
//! * [`Scaled`] divides the metric by a constant λ (non-dimensionalization: swimmer metrics are
//!   ~10⁻³). Γ and R are unchanged, g⁻¹ is multiplied by λ and, since h = M g̃ M, h* and ∇h*
//!   by λ². A cost ∫ g(a,a) scales by 1/λ, ∫ h*(E,E) by 1/λ², a pathlength by 1/√λ.
//! * [`Homotopy`] is the metric "frozen" at a base shape r₀ and deformed toward the true one:
//!   g_s(r) = g(r₀ + s (r − r₀)). By the chain rule Γ_s(r) = s Γ(φ), R_s(r) = s² R(φ),
//!   h*_s(r) = h*(φ), ∇h*_s(r) = s ∇h*(φ) with φ = r₀ + s (r − r₀). At s = 0 the space is flat
//!   with the constant metric g(r₀); at s = 1 it is the true geometry.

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
        if level >= Level::Effort {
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
        if level >= Level::Christoffel {
            for gk in &mut out.christoffel {
                for gki in gk.iter_mut() {
                    for x in gki.iter_mut() {
                        *x = x.scale(s);
                    }
                }
            }
        }
        if level >= Level::Curvature {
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
        if level >= Level::Effort {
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
