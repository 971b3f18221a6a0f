//! Numeric assembly of a [`GeometryJet`] from the metric and its first two derivatives.
//!
//! Used by the closed-form test geometries ([`crate::testgeom`]) and by anything else that
//! knows `g`, `∂g` and `∂²g` but not the derived quantities. Generic over [`Scalar`] (dual
//! numbers flow through), fixed-size and allocation-free. Conventions as in
//! [`crate::geometry`]:
//! - Γᵏᵢⱼ = gᵏˡ Γₗᵢⱼ with Γₗᵢⱼ = ½(∂ᵢgⱼₗ + ∂ⱼgᵢₗ − ∂ₗgᵢⱼ);
//! - R_ijkˡ = ∂ᵢΓˡⱼₖ − ∂ⱼΓˡᵢₖ + Γᵐⱼₖ Γˡᵢₘ − Γᵐᵢₖ Γˡⱼₘ, where ∂ᵢΓˡⱼₖ is expanded with
//!   ∂ᵢgˡᵐ = −gˡᵃ(∂ᵢgₐᵦ)gᵇᵐ, so that
//!   ∂ᵢΓˡⱼₖ − ∂ⱼΓˡᵢₖ = gˡᵐ[½(∂ᵢ∂ₖgⱼₘ − ∂ᵢ∂ₘgⱼₖ − ∂ⱼ∂ₖgᵢₘ + ∂ⱼ∂ₘgᵢₖ) − ∂ᵢgₘᵦ Γᵇⱼₖ + ∂ⱼgₘᵦ Γᵇᵢₖ];
//! - h = g g̃ g (g̃ the constant cometric on forces), h* = h⁻¹, ∂ₖh* = −h*(∂ₖh)h*,
//!   (∇ₖh*)ⁱʲ = ∂ₖhⁱʲ + Γⁱₖₘ hᵐʲ + Γʲₖₘ hⁱᵐ.

use crate::geometry::{GeometryError, GeometryJet, Level, Mat, Tensor3, Tensor4};
use crate::scalar::Scalar;

/// Relative size below which a pivot of [`sym_inverse`] counts as zero.
const PIVOT_TOL: f64 = 1e-14;

/// The inverse of a symmetric positive-definite matrix by an LDLᵀ factorization, checking
/// every pivot. Only the lower triangle of `m` is read. Fails with
/// [`GeometryError::NotPositiveDefinite`] (`which = "metric"`) when a pivot is not above
/// `1e-14 · max |mᵢᵢ|`, and with [`GeometryError::NonFinite`] on NaN or infinite entries.
pub fn sym_inverse<S: Scalar, const N: usize>(m: &Mat<S, N>) -> Result<Mat<S, N>, GeometryError> {
    sym_inverse_named(m, "metric")
}

/// [`sym_inverse`] with the name reported in errors (`"metric"`, `"induced metric"`, …).
#[allow(clippy::needless_range_loop)] // triangular index loops read clearer with indices
pub fn sym_inverse_named<S: Scalar, const N: usize>(
    m: &Mat<S, N>,
    which: &'static str,
) -> Result<Mat<S, N>, GeometryError> {
    let mut scale = 0.0_f64;
    for (i, row) in m.iter().enumerate() {
        for x in &row[..=i] {
            if !x.re().is_finite() {
                return Err(GeometryError::NonFinite { quantity: which });
            }
        }
        scale = scale.max(row[i].re().abs());
    }
    // LDLᵀ: l is unit lower triangular, d the pivots.
    let mut l = [[S::zero(); N]; N];
    let mut d = [S::zero(); N];
    for j in 0..N {
        let mut dj = m[j][j];
        for k in 0..j {
            dj -= l[j][k] * l[j][k] * d[k];
        }
        if dj.re().is_nan() || dj.re() <= PIVOT_TOL * scale {
            return Err(GeometryError::NotPositiveDefinite {
                which,
                pivot: j,
                value: dj.re(),
            });
        }
        d[j] = dj;
        l[j][j] = S::one();
        for i in (j + 1)..N {
            let mut s = m[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k] * d[k];
            }
            l[i][j] = s / dj;
        }
    }
    // w = L⁻¹ (unit lower triangular), by forward substitution.
    let mut w = [[S::zero(); N]; N];
    for c in 0..N {
        w[c][c] = S::one();
        for i in (c + 1)..N {
            let mut s = S::zero();
            for k in c..i {
                s -= l[i][k] * w[k][c];
            }
            w[i][c] = s;
        }
    }
    // m⁻¹ = L⁻ᵀ D⁻¹ L⁻¹: (m⁻¹)ᵢⱼ = Σₖ wₖᵢ wₖⱼ / dₖ over k ≥ max(i, j).
    let mut inv = [[S::zero(); N]; N];
    let mut dinv = [S::zero(); N];
    for (di, dd) in dinv.iter_mut().zip(d) {
        *di = S::one() / dd;
    }
    for i in 0..N {
        for j in 0..=i {
            let mut s = S::zero();
            for k in i..N {
                s += w[k][i] * w[k][j] * dinv[k];
            }
            inv[i][j] = s;
            inv[j][i] = s;
        }
    }
    Ok(inv)
}

/// `a · b` for `N × N` matrices.
#[inline]
fn matmul<S: Scalar, const N: usize>(a: &Mat<S, N>, b: &Mat<S, N>) -> Mat<S, N> {
    let mut c = [[S::zero(); N]; N];
    for (ci, ai) in c.iter_mut().zip(a) {
        for (k, &aik) in ai.iter().enumerate() {
            for (cij, &bkj) in ci.iter_mut().zip(&b[k]) {
                *cij += aik * bkj;
            }
        }
    }
    c
}

/// `a · c · b` with a constant middle factor `c`.
#[inline]
fn sandwich_const<S: Scalar, const N: usize>(
    a: &Mat<S, N>,
    c: &[[f64; N]; N],
    b: &Mat<S, N>,
) -> Mat<S, N> {
    let mut ac = [[S::zero(); N]; N];
    for (row, ai) in ac.iter_mut().zip(a) {
        for (j, x) in row.iter_mut().enumerate() {
            for (k, &aik) in ai.iter().enumerate() {
                *x += aik.scale(c[k][j]);
            }
        }
    }
    matmul(&ac, b)
}

/// From `g`, `dg[k][i][j] = ∂ₖgᵢⱼ`, `d2g[k][l][i][j] = ∂ₖ∂ₗgᵢⱼ` and a constant cometric
/// `cometric` = g̃ⁱʲ (the norm on force covectors; the identity when actuators align with the
/// joints), fill `out` up to `level`: g, g⁻¹ (`Metric`), Γ (`Christoffel`), R (`Curvature`), h*,
/// ∇h* (`Effort`). Entries above `level` are left untouched. `d2g` is only read from
/// `Curvature` on, `cometric` only at `Effort`. No allocation.
///
/// Errors: [`GeometryError::NotPositiveDefinite`] when g (`"metric"`) or h = g g̃ g
/// (`"induced metric"`) is not positive definite, [`GeometryError::NonFinite`] on NaN input.
pub fn jet_from_metric_derivatives<S: Scalar, const N: usize>(
    g: &Mat<S, N>,
    dg: &Tensor3<S, N>,
    d2g: &Tensor4<S, N>,
    cometric: &[[f64; N]; N],
    level: Level,
    out: &mut GeometryJet<S, N>,
) -> Result<(), GeometryError> {
    let g_inv = sym_inverse_named(g, "metric")?;
    out.g = *g;
    out.g_inv = g_inv;
    if !level.has_christoffel() {
        return Ok(());
    }

    // Christoffel symbols.
    let mut gam = [[[S::zero(); N]; N]; N];
    for i in 0..N {
        for j in 0..N {
            // First kind Γₗᵢⱼ.
            let mut first = [S::zero(); N];
            for (l, f) in first.iter_mut().enumerate() {
                *f = (dg[i][j][l] + dg[j][i][l] - dg[l][i][j]).scale(0.5);
            }
            for k in 0..N {
                let mut s = S::zero();
                for l in 0..N {
                    s += g_inv[k][l] * first[l];
                }
                gam[k][i][j] = s;
            }
        }
    }
    out.christoffel = gam;
    if level.has_curvature() {
        riemann(dg, d2g, &g_inv, &gam, out);
    }
    if !level.has_induced() {
        return Ok(());
    }

    // Induced metric h = g g̃ g, its inverse and covariant derivative.
    let h = sandwich_const(g, cometric, g);
    let h_inv = sym_inverse_named(&h, "induced metric")?;
    out.h_inv = h_inv;
    for k in 0..N {
        // ∂ₖh = ∂ₖg g̃ g + g g̃ ∂ₖg.
        let mut dh = sandwich_const(&dg[k], cometric, g);
        let right = sandwich_const(g, cometric, &dg[k]);
        for (a, b) in dh.iter_mut().zip(&right) {
            for (x, &y) in a.iter_mut().zip(b) {
                *x += y;
            }
        }
        // ∂ₖh* = −h* ∂ₖh h*.
        let dhi = matmul(&matmul(&h_inv, &dh), &h_inv);
        for i in 0..N {
            for j in 0..N {
                let mut s = -dhi[i][j];
                for m in 0..N {
                    s += gam[i][k][m] * h_inv[m][j];
                    s += gam[j][k][m] * h_inv[i][m];
                }
                out.nabla_h_inv[k][i][j] = s;
            }
        }
    }
    Ok(())
}

/// The Riemann tensor R_ijkˡ (stored `riemann[l][i][j][k]`) from ∂g, ∂²g, g⁻¹ and Γ.
fn riemann<S: Scalar, const N: usize>(
    dg: &Tensor3<S, N>,
    d2g: &Tensor4<S, N>,
    g_inv: &Mat<S, N>,
    gam: &Tensor3<S, N>,
    out: &mut GeometryJet<S, N>,
) {
    for i in 0..N {
        for j in 0..N {
            for k in 0..N {
                let mut w = [S::zero(); N];
                for (m, wm) in w.iter_mut().enumerate() {
                    let mut s = (d2g[i][k][j][m] - d2g[i][m][j][k] - d2g[j][k][i][m]
                        + d2g[j][m][i][k])
                        .scale(0.5);
                    for b in 0..N {
                        s -= dg[i][m][b] * gam[b][j][k];
                        s += dg[j][m][b] * gam[b][i][k];
                    }
                    *wm = s;
                }
                for l in 0..N {
                    let mut r = S::zero();
                    for m in 0..N {
                        r += g_inv[l][m] * w[m];
                        r += gam[m][j][k] * gam[l][i][m];
                        r -= gam[m][i][k] * gam[l][j][m];
                    }
                    out.riemann[l][i][j][k] = r;
                }
            }
        }
    }
}
