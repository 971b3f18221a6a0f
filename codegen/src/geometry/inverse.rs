//! The metric inverse g⁻¹ and the pivots that certify positive definiteness, as expressions in
//! the opaque gᵢⱼ. Two candidates; the derivation keeps the one with fewer instructions.

use super::layout::sym_pairs;
use super::opaque::Opaque;
use crate::cas::{CasError, Ctx, Expr, SymMatrix};

/// How the emitted code inverts the metric.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
pub enum InverseMethod {
    /// Unrolled LDLᵀ factorization, then g⁻¹ = L⁻ᵀ D⁻¹ L⁻¹.
    Ldlt,
    /// Adjugate over determinant (pivots = ratios of leading principal minors).
    Adjugate,
}

/// Pivots `d_0..d_{n-1}` and the packed upper triangle of g⁻¹.
pub struct InverseExprs {
    /// LDLᵀ pivots; all positive iff g is positive definite.
    pub pivots: Vec<Expr>,
    /// gⁱʲ for `i <= j`, packed.
    pub ginv: Vec<Expr>,
}

/// Unrolled LDLᵀ: d_j = g_jj − Σ_{k<j} L_jk u_jk, u_jk = L_jk d_k, L_ij = (g_ij − Σ_{k<j} L_ik u_jk)/d_j;
/// W = L⁻¹; gⁱʲ = Σ_{k ≥ max(i,j)} W_ki W_kj / d_k.
pub fn ldlt(ctx: &mut Ctx, o: &Opaque) -> Result<InverseExprs, CasError> {
    let n = o.n;
    let zero = ctx.zero();
    let one = ctx.one();
    let mut l = vec![zero; n * n];
    let mut u = vec![zero; n * n]; // u[j*n+k] = L_jk d_k
    let mut d = vec![zero; n];
    let mut dinv = vec![zero; n];
    for j in 0..n {
        for k in 0..j {
            u[j * n + k] = ctx.mul(l[j * n + k], d[k]);
        }
        let mut terms = vec![o.g(j, j)];
        for k in 0..j {
            let t = ctx.mul(l[j * n + k], u[j * n + k]);
            terms.push(ctx.neg(t));
        }
        d[j] = ctx.sum(&terms);
        dinv[j] = ctx.div(one, d[j])?;
        l[j * n + j] = one;
        for i in (j + 1)..n {
            let mut terms = vec![o.g(i, j)];
            for k in 0..j {
                let t = ctx.mul(l[i * n + k], u[j * n + k]);
                terms.push(ctx.neg(t));
            }
            let s = ctx.sum(&terms);
            l[i * n + j] = ctx.mul(s, dinv[j]);
        }
    }
    // W = L^{-1}, unit lower triangular
    let mut w = vec![zero; n * n];
    for i in 0..n {
        w[i * n + i] = one;
        for j in (0..i).rev() {
            let mut terms = Vec::new();
            for k in j..i {
                let t = ctx.mul(l[i * n + k], w[k * n + j]);
                terms.push(ctx.neg(t));
            }
            w[i * n + j] = ctx.sum(&terms);
        }
    }
    let mut ginv = Vec::new();
    for (i, j) in sym_pairs(n) {
        let mut terms = Vec::new();
        for k in j.max(i)..n {
            let t = ctx.product(&[w[k * n + i], w[k * n + j], dinv[k]]);
            terms.push(t);
        }
        ginv.push(ctx.sum(&terms));
    }
    Ok(InverseExprs { pivots: d, ginv })
}

/// Adjugate over determinant, with pivots Δ_k/Δ_{k−1} from leading principal minors.
pub fn adjugate(ctx: &mut Ctx, o: &Opaque) -> Result<InverseExprs, CasError> {
    let n = o.n;
    let g = SymMatrix::from_fn(n, n, |i, j| o.g(i, j));
    let adj = g.adjugate(ctx);
    let terms: Vec<Expr> = (0..n)
        .map(|j| ctx.mul(g.get(0, j), adj.get(j, 0)))
        .collect();
    let det = ctx.sum(&terms);
    let one = ctx.one();
    let inv_det = ctx.div(one, det)?;
    let ginv = sym_pairs(n)
        .into_iter()
        .map(|(i, j)| ctx.mul(adj.get(i, j), inv_det))
        .collect();
    let mut minors = Vec::with_capacity(n);
    for k in 1..n {
        minors.push(g.block(0, 0, k, k).det(ctx));
    }
    minors.push(det);
    let mut pivots = vec![minors[0]];
    for k in 1..n {
        pivots.push(ctx.div(minors[k], minors[k - 1])?);
    }
    Ok(InverseExprs { pivots, ginv })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::layout::{sym_count, Field};

    /// Both candidates invert an SPD matrix and agree on the pivots' signs, for n = 1..6.
    #[test]
    fn ldlt_and_adjugate_invert_spd_matrices() {
        for n in 1..=5usize {
            let mut ctx = Ctx::new();
            let o = Opaque::new(&mut ctx, n);
            let (syms, slots) = o.inputs(&[Field::G]);
            // an SPD matrix: B Bᵀ + n I with a fixed B
            let b = |i: usize, j: usize| ((i * 7 + j * 3) % 5) as f64 / 4.0 - 0.5;
            let gval = |i: usize, j: usize| {
                (0..n).map(|k| b(i, k) * b(j, k)).sum::<f64>() + if i == j { n as f64 } else { 0.0 }
            };
            let bind: Vec<(Expr, f64)> = syms
                .iter()
                .zip(&slots)
                .map(|(&e, s)| (e, gval(s.index[0], s.index[1])))
                .collect();
            type Method = fn(&mut Ctx, &Opaque) -> Result<InverseExprs, CasError>;
            let methods: &[Method] = if n <= 4 { &[ldlt, adjugate] } else { &[ldlt] };
            for method in methods {
                let inv = method(&mut ctx, &o).unwrap();
                assert_eq!(inv.ginv.len(), sym_count(n));
                let v = ctx.eval_many(&inv.ginv, &bind).unwrap();
                let full = |i: usize, j: usize| v[crate::geometry::layout::sym_index(n, i, j)];
                for i in 0..n {
                    for j in 0..n {
                        let s: f64 = (0..n).map(|k| gval(i, k) * full(k, j)).sum();
                        let want = if i == j { 1.0 } else { 0.0 };
                        assert!((s - want).abs() < 1e-12, "n={n}: (g g⁻¹)[{i}][{j}] = {s}");
                    }
                }
                let p = ctx.eval_many(&inv.pivots, &bind).unwrap();
                assert!(p.iter().all(|&x| x > 0.0), "n={n}: pivots {p:?}");
                // the product of the pivots is det g
                let det: f64 = p.iter().product();
                let det_e = SymMatrix::from_fn(n, n, |i, j| o.g(i, j)).det(&mut ctx);
                let det_adj = ctx.eval(det_e, &bind).unwrap();
                assert!(
                    (det - det_adj).abs() < 1e-10 * det_adj.abs(),
                    "n={n}: Π pivots {det} vs det {det_adj}"
                );
            }
        }
    }
}
