//! The Riemann tensor in Lee's convention.
//!
//! With Γ_{l,ij} the Christoffel symbols of the first kind, the fully covariant tensor
//! Rm_ijkl = g(R(∂ᵢ,∂ⱼ)∂ₖ, ∂ₗ) is
//!
//! Rm_ijkl = ½(∂ᵢ∂ₖg_jl − ∂ᵢ∂ₗg_jk − ∂ⱼ∂ₖg_il + ∂ⱼ∂ₗg_ik) + Γ_{m,jl} Γᵐᵢₖ − Γ_{m,il} Γᵐⱼₖ,
//!
//! which follows from R_ijkˡ = ∂ᵢΓˡⱼₖ − ∂ⱼΓˡᵢₖ + Γᵐⱼₖ Γˡᵢₘ − Γᵐᵢₖ Γˡⱼₘ with
//! g_lm ∂ᵢΓᵐⱼₖ = ∂ᵢΓ_{l,jk} − ∂ᵢg_lm Γᵐⱼₖ and ∂ᵢg_lm = Γ_{l,im} + Γ_{m,il}. Only the
//! n²(n²−1)/12 independent components are built (antisymmetry in (i,j) and (k,l), pair
//! symmetry); then R_ijkˡ = gˡᵐ Rm_ijkm.

use super::christoffel::first_kind;
use super::opaque::Opaque;
use crate::cas::{CasError, Ctx, Expr};
use std::collections::BTreeMap;

/// Memoized independent components of Rm.
pub struct Covariant<'a> {
    o: &'a Opaque,
    memo: BTreeMap<(usize, usize, usize, usize), Expr>,
    low: BTreeMap<(usize, usize, usize), Expr>,
}

impl<'a> Covariant<'a> {
    /// Components over the opaque inputs `o` (needs ∂²g, ∂g and Γ).
    pub fn new(o: &'a Opaque) -> Self {
        Self {
            o,
            memo: BTreeMap::new(),
            low: BTreeMap::new(),
        }
    }

    fn first_kind(
        &mut self,
        ctx: &mut Ctx,
        l: usize,
        i: usize,
        j: usize,
    ) -> Result<Expr, CasError> {
        let key = (l, i.min(j), i.max(j));
        if let Some(&e) = self.low.get(&key) {
            return Ok(e);
        }
        let e = first_kind(ctx, self.o, key.0, key.1, key.2)?;
        self.low.insert(key, e);
        Ok(e)
    }

    /// Rm_ijkl, using the symmetries to build each independent component once.
    pub fn get(
        &mut self,
        ctx: &mut Ctx,
        i: usize,
        j: usize,
        k: usize,
        l: usize,
    ) -> Result<Expr, CasError> {
        if i == j || k == l {
            return Ok(ctx.zero());
        }
        let mut negate = false;
        let (mut a, mut b, mut c, mut d) = (i, j, k, l);
        if a > b {
            std::mem::swap(&mut a, &mut b);
            negate = !negate;
        }
        if c > d {
            std::mem::swap(&mut c, &mut d);
            negate = !negate;
        }
        if (a, b) > (c, d) {
            std::mem::swap(&mut a, &mut c);
            std::mem::swap(&mut b, &mut d);
        }
        let e = match self.memo.get(&(a, b, c, d)) {
            Some(&e) => e,
            None => {
                let e = self.build(ctx, a, b, c, d)?;
                self.memo.insert((a, b, c, d), e);
                e
            }
        };
        Ok(if negate { ctx.neg(e) } else { e })
    }

    fn build(
        &mut self,
        ctx: &mut Ctx,
        i: usize,
        j: usize,
        k: usize,
        l: usize,
    ) -> Result<Expr, CasError> {
        let o = self.o;
        let n = o.n;
        let p = ctx.add(o.ddg(j, l, i, k), o.ddg(i, k, j, l));
        let q = ctx.add(o.ddg(j, k, i, l), o.ddg(i, l, j, k));
        let d = ctx.sub(p, q);
        let half = ctx.rational(1, 2)?;
        let mut terms = vec![ctx.mul(half, d)];
        for m in 0..n {
            let a = self.first_kind(ctx, m, j, l)?;
            let ta = ctx.mul(a, o.gam(m, i, k));
            let b = self.first_kind(ctx, m, i, l)?;
            let tb = ctx.mul(b, o.gam(m, j, k));
            terms.push(ta);
            terms.push(ctx.neg(tb));
        }
        Ok(ctx.sum(&terms))
    }
}

/// R_ijkˡ for `i < j` and all `k`, `l`, in the order `(l, (i, j), k)` with `(i, j)` running over
/// `i < j` row by row. The `i > j` entries are their negatives and `i == j` entries are zero.
pub fn mixed(ctx: &mut Ctx, o: &Opaque) -> Result<Vec<Expr>, CasError> {
    let n = o.n;
    let mut rm = Covariant::new(o);
    let mut out = Vec::new();
    for l in 0..n {
        for i in 0..n {
            for j in (i + 1)..n {
                for k in 0..n {
                    let mut terms = Vec::with_capacity(n);
                    for m in 0..n {
                        let c = rm.get(ctx, i, j, k, m)?;
                        if !ctx.is_zero(c) {
                            terms.push(ctx.mul(o.ginv(l, m), c));
                        }
                    }
                    out.push(ctx.sum(&terms));
                }
            }
        }
    }
    Ok(out)
}
