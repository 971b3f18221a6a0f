//! Opaque symbols for the second-stage tapes.
//!
//! Stage 2 never sees the shape: its inputs are the *numbers* g, g⁻¹, ∂g, ∂²g and Γ computed by
//! earlier stages, named by symbols in a context of its own. Derivatives of g⁻¹ are taken by the
//! chain rule by hand in the formulas (∂g⁻¹ = −g⁻¹(∂g)g⁻¹), never by inverting symbolically.

use super::layout::{sym_count, sym_index, sym_pairs, Field, Slot};
use crate::cas::{Ctx, Expr};

/// Symbols standing for the already-computed metric jet and Christoffel symbols.
#[derive(Clone, Debug)]
pub struct Opaque {
    /// Shape dimension.
    pub n: usize,
    g: Vec<Expr>,
    ginv: Vec<Expr>,
    dg: Vec<Expr>,
    ddg: Vec<Expr>,
    gam: Vec<Expr>,
    slots: Vec<(Field, Expr, Slot)>,
}

impl Opaque {
    /// Create the symbols in `ctx` (a stage-2 context: no shape symbols live there).
    pub fn new(ctx: &mut Ctx, n: usize) -> Self {
        let ns = sym_count(n);
        let mut slots = Vec::new();
        let sym_matrix = |ctx: &mut Ctx, field: Field, prefix: &str, slots: &mut Vec<_>| {
            let packed: Vec<Expr> = sym_pairs(n)
                .into_iter()
                .map(|(i, j)| {
                    let e = ctx.symbol(&format!("{prefix}_{i}_{j}"));
                    slots.push((field, e, Slot::new(field, &[i, j])));
                    e
                })
                .collect();
            let mut full = Vec::with_capacity(n * n);
            for i in 0..n {
                for j in 0..n {
                    full.push(packed[sym_index(n, i, j)]);
                }
            }
            full
        };
        let g = sym_matrix(ctx, Field::G, "g", &mut slots);
        let ginv = sym_matrix(ctx, Field::GInv, "ginv", &mut slots);
        let mut dg = Vec::with_capacity(ns * n);
        for s in 0..ns {
            for k in 0..n {
                let e = ctx.symbol(&format!("dg_{s}_{k}"));
                slots.push((Field::Dg, e, Slot::new(Field::Dg, &[s * n + k])));
                dg.push(e);
            }
        }
        let mut ddg = Vec::with_capacity(ns * ns);
        for s in 0..ns {
            for t in 0..ns {
                let e = ctx.symbol(&format!("ddg_{s}_{t}"));
                slots.push((Field::Ddg, e, Slot::new(Field::Ddg, &[s * ns + t])));
                ddg.push(e);
            }
        }
        let mut gam = vec![ctx.zero(); n * n * n];
        for k in 0..n {
            for (i, j) in sym_pairs(n) {
                let e = ctx.symbol(&format!("gam_{k}_{i}_{j}"));
                slots.push((
                    Field::Christoffel,
                    e,
                    Slot::new(Field::Christoffel, &[k, i, j]),
                ));
                gam[(k * n + i) * n + j] = e;
                gam[(k * n + j) * n + i] = e;
            }
        }
        Self {
            n,
            g,
            ginv,
            dg,
            ddg,
            gam,
            slots,
        }
    }

    /// gᵢⱼ.
    pub fn g(&self, i: usize, j: usize) -> Expr {
        self.g[i * self.n + j]
    }
    /// gⁱʲ.
    pub fn ginv(&self, i: usize, j: usize) -> Expr {
        self.ginv[i * self.n + j]
    }
    /// ∂ₖ gᵢⱼ.
    pub fn dg(&self, i: usize, j: usize, k: usize) -> Expr {
        self.dg[sym_index(self.n, i, j) * self.n + k]
    }
    /// ∂ₖ∂ₗ gᵢⱼ.
    pub fn ddg(&self, i: usize, j: usize, k: usize, l: usize) -> Expr {
        let ns = sym_count(self.n);
        self.ddg[sym_index(self.n, i, j) * ns + sym_index(self.n, k, l)]
    }
    /// Γᵏᵢⱼ (as an opaque input).
    pub fn gam(&self, k: usize, i: usize, j: usize) -> Expr {
        self.gam[(k * self.n + i) * self.n + j]
    }

    /// The tape inputs (symbols and the slots they read) for the given fields, in a fixed order.
    pub fn inputs(&self, fields: &[Field]) -> (Vec<Expr>, Vec<Slot>) {
        self.slots
            .iter()
            .filter(|(f, _, _)| fields.contains(f))
            .map(|(_, e, s)| (*e, s.clone()))
            .unzip()
    }
}
