//! The torque-cost geometry: h* = h⁻¹ for the induced metric h = g g̃ g, and ∇h*.
//!
//! Since h = g g̃ g with a constant cometric g̃, h* = g⁻¹ C g⁻¹ with C = g̃⁻¹ computed exactly
//! (no second factorization). With P = g⁻¹ C g⁻¹ = h*,
//! ∂ₖh* = −g⁻¹(∂ₖg)h* − h*(∂ₖg)g⁻¹ and therefore
//! (∇ₖh*)ⁱʲ = ∂ₖhⁱʲ + Γⁱₖₘ hᵐʲ + Γʲₖₘ hⁱᵐ = Qᵢⱼ + Qⱼᵢ with Q = (Γₖ − g⁻¹∂ₖg) h*,
//! (Γₖ)ⁱₘ = Γⁱₖₘ.

use super::layout::sym_pairs;
use super::opaque::Opaque;
use crate::cas::{CasError, Ctx, Expr};

/// Why a cometric cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CometricError {
    /// Wrong shape.
    #[error(
        "the cometric must be {expected}x{expected}, got {rows} rows (row lengths {row_lengths:?})"
    )]
    Shape {
        /// Shape dimension.
        expected: usize,
        /// Rows given.
        rows: usize,
        /// Each row's length.
        row_lengths: Vec<usize>,
    },
    /// Exactly singular.
    #[error("the cometric is singular (no pivot in column {column})")]
    Singular {
        /// Column without a nonzero pivot.
        column: usize,
    },
    /// A CAS failure (e.g. a non-finite entry).
    #[error("cometric arithmetic failed: {0}")]
    Cas(#[from] CasError),
}

/// The exact inverse of a constant matrix (Gauss–Jordan on exact constants).
pub fn constant_inverse(
    ctx: &mut Ctx,
    m: &[Vec<f64>],
    n: usize,
) -> Result<Vec<Expr>, CometricError> {
    if m.len() != n || m.iter().any(|r| r.len() != n) {
        return Err(CometricError::Shape {
            expected: n,
            rows: m.len(),
            row_lengths: m.iter().map(Vec::len).collect(),
        });
    }
    let zero = ctx.zero();
    let one = ctx.one();
    let mut a = Vec::with_capacity(n * n);
    for row in m {
        for &x in row {
            a.push(ctx.decimal(x)?);
        }
    }
    let mut inv: Vec<Expr> = (0..n * n)
        .map(|k| if k / n == k % n { one } else { zero })
        .collect();
    for c in 0..n {
        let p = (c..n)
            .find(|&r| !ctx.is_zero(a[r * n + c]))
            .ok_or(CometricError::Singular { column: c })?;
        for k in 0..n {
            a.swap(c * n + k, p * n + k);
            inv.swap(c * n + k, p * n + k);
        }
        let piv = a[c * n + c];
        for k in 0..n {
            a[c * n + k] = ctx.div(a[c * n + k], piv)?;
            inv[c * n + k] = ctx.div(inv[c * n + k], piv)?;
        }
        for r in 0..n {
            if r == c {
                continue;
            }
            let f = a[r * n + c];
            if ctx.is_zero(f) {
                continue;
            }
            for k in 0..n {
                let t = ctx.mul(f, a[c * n + k]);
                a[r * n + k] = ctx.sub(a[r * n + k], t);
                let t = ctx.mul(f, inv[c * n + k]);
                inv[r * n + k] = ctx.sub(inv[r * n + k], t);
            }
        }
    }
    Ok(inv)
}

/// h* (packed upper triangle) followed by ∇h* (`k`, then packed `(i, j)`).
pub fn effort(ctx: &mut Ctx, o: &Opaque, c: &[Expr]) -> Result<(Vec<Expr>, Vec<Expr>), CasError> {
    let n = o.n;
    // T = C g⁻¹ (full), then h* = g⁻¹ T
    let mut t = Vec::with_capacity(n * n);
    for a in 0..n {
        for j in 0..n {
            let terms: Vec<Expr> = (0..n)
                .map(|b| ctx.mul(c[a * n + b], o.ginv(b, j)))
                .collect();
            t.push(ctx.sum(&terms));
        }
    }
    let mut h = vec![ctx.zero(); n * n];
    for (i, j) in sym_pairs(n) {
        let terms: Vec<Expr> = (0..n)
            .map(|a| ctx.mul(o.ginv(i, a), t[a * n + j]))
            .collect();
        let e = ctx.sum(&terms);
        h[i * n + j] = e;
        h[j * n + i] = e;
    }
    let h_packed: Vec<Expr> = sym_pairs(n)
        .into_iter()
        .map(|(i, j)| h[i * n + j])
        .collect();
    let mut nabla = Vec::new();
    for k in 0..n {
        // M = Γ_k − g⁻¹ ∂ₖ g
        let mut mm = Vec::with_capacity(n * n);
        for i in 0..n {
            for m in 0..n {
                let mut terms = vec![o.gam(i, k, m)];
                for a in 0..n {
                    let p = ctx.mul(o.ginv(i, a), o.dg(a, m, k));
                    terms.push(ctx.neg(p));
                }
                mm.push(ctx.sum(&terms));
            }
        }
        // Q = M h*
        let mut q = Vec::with_capacity(n * n);
        for i in 0..n {
            for j in 0..n {
                let terms: Vec<Expr> = (0..n)
                    .map(|m| ctx.mul(mm[i * n + m], h[m * n + j]))
                    .collect();
                q.push(ctx.sum(&terms));
            }
        }
        for (i, j) in sym_pairs(n) {
            nabla.push(ctx.add(q[i * n + j], q[j * n + i]));
        }
    }
    Ok((h_packed, nabla))
}
