//! The alternative design, kept for measurement and as an independent oracle: invert the metric
//! symbolically (adjugate / determinant), build Γ as expressions in the shape, and take R from
//! the textbook formula R_ijkˡ = ∂ᵢΓˡⱼₖ − ∂ⱼΓˡᵢₖ + Γᵐⱼₖ Γˡᵢₘ − Γᵐᵢₖ Γˡⱼₘ by differentiating Γ.
//! Nothing here uses a symmetry of R.

use crate::cas::{CasError, Ctx, Expr, SymMatrix, Tape};
use std::collections::BTreeMap;

/// Full symbolic g⁻¹, Γ and R in the shape (row-major, layouts as in the solver's `GeometryJet`).
#[derive(Clone, Debug)]
pub struct Monolithic {
    /// Shape dimension.
    pub n: usize,
    /// `ginv[i*n+j]`.
    pub ginv: Vec<Expr>,
    /// `christoffel[(k*n+i)*n+j]`.
    pub christoffel: Vec<Expr>,
    /// `riemann[((l*n+i)*n+j)*n+k]`.
    pub riemann: Vec<Expr>,
}

/// Build the monolithic expressions.
pub fn derive(ctx: &mut Ctx, shape: &[Expr], metric: &SymMatrix) -> Result<Monolithic, CasError> {
    let n = shape.len();
    let g = SymMatrix::from_fn(n, n, |i, j| metric.get(i.min(j), i.max(j)));
    let ginv = g.inverse(ctx)?;
    let mut dg = vec![ctx.zero(); n * n * n];
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                dg[(i * n + j) * n + k] = ctx.diff(g.get(i, j), shape[k])?;
            }
        }
    }
    let half = ctx.rational(1, 2)?;
    let mut gam = vec![ctx.zero(); n * n * n];
    for k in 0..n {
        for i in 0..n {
            for j in 0..n {
                let mut terms = Vec::new();
                for l in 0..n {
                    let a = ctx.add(dg[(j * n + l) * n + i], dg[(i * n + l) * n + j]);
                    let b = ctx.sub(a, dg[(i * n + j) * n + l]);
                    terms.push(ctx.product(&[half, ginv.get(k, l), b]));
                }
                gam[(k * n + i) * n + j] = ctx.sum(&terms);
            }
        }
    }
    let idx = |k: usize, i: usize, j: usize| (k * n + i) * n + j;
    let mut riem = vec![ctx.zero(); n * n * n * n];
    for l in 0..n {
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    let a = ctx.diff(gam[idx(l, j, k)], shape[i])?;
                    let b = ctx.diff(gam[idx(l, i, k)], shape[j])?;
                    let mut terms = vec![a, ctx.neg(b)];
                    for m in 0..n {
                        terms.push(ctx.mul(gam[idx(m, j, k)], gam[idx(l, i, m)]));
                        let t = ctx.mul(gam[idx(m, i, k)], gam[idx(l, j, m)]);
                        terms.push(ctx.neg(t));
                    }
                    riem[((l * n + i) * n + j) * n + k] = ctx.sum(&terms);
                }
            }
        }
    }
    Ok(Monolithic {
        n,
        ginv: ginv.data.clone(),
        christoffel: gam,
        riemann: riem,
    })
}

/// Instruction counts of the monolithic design: one tape per quantity from the shape, and one
/// tape for everything at once (`"all"`).
pub fn instruction_counts(
    ctx: &mut Ctx,
    shape: &[Expr],
    metric: &SymMatrix,
) -> Result<BTreeMap<String, usize>, CasError> {
    let m = derive(ctx, shape, metric)?;
    let n = m.n;
    let g: Vec<Expr> = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .map(|(i, j)| metric.get(i.min(j), i.max(j)))
        .collect();
    let mut out = BTreeMap::new();
    let mut all = g.clone();
    all.extend(&m.ginv);
    out.insert(
        "metric+inverse".to_string(),
        Tape::lower(ctx, shape, &all)?.stats().instructions,
    );
    out.insert(
        "christoffel".to_string(),
        Tape::lower(ctx, shape, &m.christoffel)?
            .stats()
            .instructions,
    );
    out.insert(
        "curvature".to_string(),
        Tape::lower(ctx, shape, &m.riemann)?.stats().instructions,
    );
    all.extend(&m.christoffel);
    all.extend(&m.riemann);
    out.insert(
        "all".to_string(),
        Tape::lower(ctx, shape, &all)?.stats().instructions,
    );
    Ok(out)
}
