//! Stage 1: the metric and its first and second derivatives as expressions in the shape.

use super::layout::{sym_count, sym_index, sym_pairs};
use crate::cas::{CasError, Ctx, Expr, SymMatrix};

/// g (packed upper triangle), ∂g and ∂²g in the packed layouts of [`super::layout`].
#[derive(Clone, Debug)]
pub struct MetricJets {
    /// gᵢⱼ, `i <= j`.
    pub g: Vec<Expr>,
    /// `dg[sym(i,j) * n + k]` = ∂ₖgᵢⱼ.
    pub dg: Vec<Expr>,
    /// `ddg[sym(i,j) * ns + sym(k,l)]` = ∂ₖ∂ₗgᵢⱼ.
    pub ddg: Vec<Expr>,
}

/// Differentiate the upper triangle of `metric` twice with respect to `shape`. Symbolic (the CAS
/// memoizes per node and variable), so shared subexpressions are differentiated once.
pub fn metric_jets(
    ctx: &mut Ctx,
    shape: &[Expr],
    metric: &SymMatrix,
) -> Result<MetricJets, CasError> {
    let n = shape.len();
    let ns = sym_count(n);
    let g: Vec<Expr> = sym_pairs(n)
        .into_iter()
        .map(|(i, j)| metric.get(i, j))
        .collect();
    let mut dg = Vec::with_capacity(ns * n);
    for &e in &g {
        for &x in shape {
            dg.push(ctx.diff(e, x)?);
        }
    }
    let mut ddg = vec![ctx.zero(); ns * ns];
    for s in 0..ns {
        for (k, l) in sym_pairs(n) {
            ddg[s * ns + sym_index(n, k, l)] = ctx.diff(dg[s * n + k], shape[l])?;
        }
    }
    Ok(MetricJets { g, dg, ddg })
}
