//! The three transition problems as first-order ODE systems in rescaled time
//! (`docs/splines.md` §2).
//!
//! Every problem integrates in τ ∈ [0, 1] with physical time t = T τ, so a right-hand side is
//! `T · f(y)` and the duration `T` may be a dual number (its sensitivity flows through the
//! integration). Velocities, accelerations and covectors are stored in physical-time units.
//!
//! States are `[[S; N]; B]`: `B` blocks of `N` numbers. The last block is a quadrature block
//! whose slot 0 accumulates the cost:
//!
//! | problem | blocks | cost (slot 0 of the last block) |
//! |---|---|---|
//! | [`geodesic`] | `[x, v, q]` (B = 3) | pathlength ∫ \|v\|_g dt |
//! | [`cubic`] | `[x, v, a, j, q]` (B = 5) | ∫ g(a, a) dt |
//! | [`effort`] | `[x, v, E, P, q]` (B = 5) | ∫ h*(E, E) dt = ∫ \|F\|²_g̃ dt |
//!
//! The right-hand sides evaluate the geometry into a caller-provided [`GeometryJet`](crate::GeometryJet) and never
//! allocate.

pub mod cubic;
pub mod effort;
pub mod geodesic;
#[cfg(test)]
mod rk4;
pub mod wrap;

use crate::dual::Dual;
use crate::geometry::{GeometryError, Mat, Tensor3};
use crate::scalar::Scalar;

/// Deliberately wrong variants of the equations, used by the stationarity tests to show that
/// those tests can fail. Not part of the supported API.
#[doc(hidden)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct RhsFlags {
    /// Flip the sign of the curvature term.
    pub flip_curvature: bool,
    /// Drop the ½ ∇h*(E, E) term of the effort spline.
    pub drop_nabla_h: bool,
    /// Drop the envelope term of a bounded effort spline's clamped torque.
    pub drop_envelope: bool,
}

/// `g(u, w) = gᵢⱼ uⁱ wʲ`.
#[inline]
pub fn inner<S: Scalar, const N: usize>(g: &Mat<S, N>, u: &[S; N], w: &[S; N]) -> S {
    let mut s = S::zero();
    for i in 0..N {
        for j in 0..N {
            s += g[i][j] * u[i] * w[j];
        }
    }
    s
}

/// `m · u` (matrix times vector).
#[inline]
pub fn mat_vec<S: Scalar, const N: usize>(m: &Mat<S, N>, u: &[S; N]) -> [S; N] {
    let mut out = [S::zero(); N];
    for (o, row) in out.iter_mut().zip(m) {
        for (mij, uj) in row.iter().zip(u) {
            *o += *mij * *uj;
        }
    }
    out
}

/// `⟨e, u⟩ = eᵢ uⁱ` (covector on vector).
#[inline]
pub fn pair<S: Scalar, const N: usize>(e: &[S; N], u: &[S; N]) -> S {
    let mut s = S::zero();
    for (a, b) in e.iter().zip(u) {
        s += *a * *b;
    }
    s
}

/// `Γᵏᵢⱼ uⁱ wʲ` for every k.
#[inline]
pub fn christoffel_contract<S: Scalar, const N: usize>(
    gam: &Tensor3<S, N>,
    u: &[S; N],
    w: &[S; N],
) -> [S; N] {
    let mut out = [S::zero(); N];
    for (o, gk) in out.iter_mut().zip(gam) {
        *o = inner(gk, u, w);
    }
    out
}

/// `Γᵐᵢₖ vⁱ eₘ` for every k (the covector part of a covariant derivative).
#[inline]
pub fn christoffel_covector<S: Scalar, const N: usize>(
    gam: &Tensor3<S, N>,
    v: &[S; N],
    e: &[S; N],
) -> [S; N] {
    let mut out = [S::zero(); N];
    for (m, gm) in gam.iter().enumerate() {
        for (i, gmi) in gm.iter().enumerate() {
            let w = v[i] * e[m];
            for (o, gmik) in out.iter_mut().zip(gmi) {
                *o += *gmik * w;
            }
        }
    }
    out
}

/// The lower Cholesky factor `l` of a symmetric positive definite `m` (`m = l lᵀ`), generic over
/// the scalar.
///
/// # Errors
/// [`GeometryError::NotPositiveDefinite`] when a pivot is not positive (or not finite).
#[allow(clippy::needless_range_loop)] // triangular index ranges
pub fn cholesky<S: Scalar, const N: usize>(
    m: &Mat<S, N>,
    which: &'static str,
) -> Result<Mat<S, N>, GeometryError> {
    let mut l = [[S::zero(); N]; N];
    for j in 0..N {
        let mut d = m[j][j];
        for k in 0..j {
            d -= l[j][k] * l[j][k];
        }
        // NaN fails this comparison too.
        if d.re().is_nan() || d.re() <= 0.0 {
            return Err(GeometryError::NotPositiveDefinite {
                which,
                pivot: j,
                value: d.re(),
            });
        }
        let dj = d.sqrt();
        l[j][j] = dj;
        for i in (j + 1)..N {
            let mut s = m[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            l[i][j] = s / dj;
        }
    }
    Ok(l)
}

/// Solve `m x = b` for a symmetric positive definite `m` by Cholesky, generic over the scalar.
///
/// # Errors
/// [`GeometryError::NotPositiveDefinite`] when a pivot is not positive (or not finite).
#[allow(clippy::needless_range_loop)] // triangular index ranges
pub fn spd_solve<S: Scalar, const N: usize>(
    m: &Mat<S, N>,
    b: &[S; N],
    which: &'static str,
) -> Result<[S; N], GeometryError> {
    let l = cholesky(m, which)?;
    let mut y = [S::zero(); N];
    for i in 0..N {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i][k] * y[k];
        }
        y[i] = s / l[i][i];
    }
    let mut x = [S::zero(); N];
    for i in (0..N).rev() {
        let mut s = y[i];
        for k in (i + 1)..N {
            s -= l[k][i] * x[k];
        }
        x[i] = s / l[i][i];
    }
    Ok(x)
}

/// Convert a real array to any scalar.
#[inline]
pub fn lift<S: Scalar, const N: usize>(x: &[f64; N]) -> [S; N] {
    x.map(S::from_f64)
}

/// Real parts of an array.
#[inline]
pub fn real<S: Scalar, const N: usize>(x: &[S; N]) -> [f64; N] {
    x.map(Scalar::re)
}

/// The values `p` with the time derivatives `d` in lane 0 of `Dual<M>`, the other lanes zero:
/// one derivative along a curve, in the width the caller compiles the geometry with anyway.
///
/// # Errors
/// [`GeometryError::ScalarType`] for `M = 0`, which has no lane for it (the solver's entry
/// points reject zero widths before they get here).
pub fn along_lane0<const N: usize, const M: usize>(
    p: &[f64; N],
    d: &[f64; N],
) -> Result<[Dual<M>; N], GeometryError> {
    if M == 0 {
        return Err(GeometryError::ScalarType { lanes: 0 });
    }
    Ok(core::array::from_fn(|i| {
        let mut du = [0.0; M];
        du[0] = d[i];
        Dual { re: p[i], du }
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spd_solve_inverts_and_rejects_indefinite() {
        let m = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]];
        let b = [1.0, -2.0, 0.5];
        let x = spd_solve(&m, &b, "metric").unwrap();
        let back = mat_vec(&m, &x);
        for (u, w) in back.iter().zip(&b) {
            assert!((u - w).abs() < 1e-14);
        }
        let bad = [[1.0, 2.0], [2.0, 1.0]];
        assert!(matches!(
            spd_solve(&bad, &[1.0, 1.0], "metric"),
            Err(GeometryError::NotPositiveDefinite { pivot: 1, .. })
        ));
    }
}
