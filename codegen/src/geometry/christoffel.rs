//! Christoffel symbols Γᵏᵢⱼ = ½ gᵏˡ(∂ᵢgⱼₗ + ∂ⱼgᵢₗ − ∂ₗgᵢⱼ), from opaque g⁻¹ and ∂g.

use super::opaque::Opaque;
use crate::cas::{CasError, Ctx, Expr};

/// Christoffel symbols of the first kind Γ_{l,ij} = ½(∂ᵢgⱼₗ + ∂ⱼgᵢₗ − ∂ₗgᵢⱼ) = g_lm Γᵐᵢⱼ.
pub fn first_kind(
    ctx: &mut Ctx,
    o: &Opaque,
    l: usize,
    i: usize,
    j: usize,
) -> Result<Expr, CasError> {
    let a = ctx.add(o.dg(j, l, i), o.dg(i, l, j));
    let s = ctx.sub(a, o.dg(i, j, l));
    let half = ctx.rational(1, 2)?;
    Ok(ctx.mul(half, s))
}

/// Γᵏᵢⱼ for all `k` and `i <= j`, in the order `(k, (i, j))` with pairs packed; the symmetric
/// `(j, i)` entries are the same values.
pub fn second_kind(ctx: &mut Ctx, o: &Opaque) -> Result<Vec<Expr>, CasError> {
    let n = o.n;
    // first kind, shared between all k
    let mut low = Vec::new();
    for l in 0..n {
        for (i, j) in super::layout::sym_pairs(n) {
            low.push(first_kind(ctx, o, l, i, j)?);
        }
    }
    let ns = super::layout::sym_count(n);
    let mut out = Vec::with_capacity(n * ns);
    for k in 0..n {
        for p in 0..ns {
            let terms: Vec<Expr> = (0..n)
                .map(|l| ctx.mul(o.ginv(k, l), low[l * ns + p]))
                .collect();
            out.push(ctx.sum(&terms));
        }
    }
    Ok(out)
}
