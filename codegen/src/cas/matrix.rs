//! Small dense symbolic matrices (row-major): arithmetic, determinant, adjugate, inverse and the
//! Schur complement used by the swimmer reduction.

use super::error::CasError;
use super::expr::{Ctx, Expr};
use super::hash::FastMap;
use super::rational::Num;

/// A small dense matrix of expressions, row-major.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SymMatrix {
    /// Number of rows.
    pub rows: usize,
    /// Number of columns.
    pub cols: usize,
    /// Entries, row-major (`data[i * cols + j]`).
    pub data: Vec<Expr>,
}

impl SymMatrix {
    /// The zero matrix.
    pub fn zeros(ctx: &mut Ctx, rows: usize, cols: usize) -> Self {
        let z = ctx.zero();
        SymMatrix {
            rows,
            cols,
            data: vec![z; rows * cols],
        }
    }

    /// The identity.
    pub fn identity(ctx: &mut Ctx, n: usize) -> Self {
        let (z, o) = (ctx.zero(), ctx.one());
        Self::from_fn(n, n, |i, j| if i == j { o } else { z })
    }

    /// Entry `(i, j)` from `f(i, j)`.
    pub fn from_fn(rows: usize, cols: usize, mut f: impl FnMut(usize, usize) -> Expr) -> Self {
        let mut data = Vec::with_capacity(rows * cols);
        for i in 0..rows {
            for j in 0..cols {
                data.push(f(i, j));
            }
        }
        SymMatrix { rows, cols, data }
    }

    /// Entry `(i, j)`.
    pub fn get(&self, i: usize, j: usize) -> Expr {
        assert!(
            i < self.rows && j < self.cols,
            "SymMatrix index out of range"
        );
        self.data[i * self.cols + j]
    }

    /// Sets entry `(i, j)`.
    pub fn set(&mut self, i: usize, j: usize, e: Expr) {
        assert!(
            i < self.rows && j < self.cols,
            "SymMatrix index out of range"
        );
        self.data[i * self.cols + j] = e;
    }

    /// Transpose.
    pub fn transpose(&self) -> Self {
        Self::from_fn(self.cols, self.rows, |i, j| self.get(j, i))
    }

    /// Sum (shape mismatch panics: programmer error).
    pub fn add(&self, ctx: &mut Ctx, o: &Self) -> Self {
        assert_eq!(
            (self.rows, self.cols),
            (o.rows, o.cols),
            "SymMatrix::add shape"
        );
        let data = self
            .data
            .iter()
            .zip(&o.data)
            .map(|(&a, &b)| ctx.add(a, b))
            .collect();
        SymMatrix { data, ..*self }
    }

    /// Difference (shape mismatch panics: programmer error).
    pub fn sub(&self, ctx: &mut Ctx, o: &Self) -> Self {
        assert_eq!(
            (self.rows, self.cols),
            (o.rows, o.cols),
            "SymMatrix::sub shape"
        );
        let data = self
            .data
            .iter()
            .zip(&o.data)
            .map(|(&a, &b)| ctx.sub(a, b))
            .collect();
        SymMatrix { data, ..*self }
    }

    /// Product (inner dimension mismatch panics: programmer error). Each entry is built as one
    /// n-ary sum.
    pub fn mul(&self, ctx: &mut Ctx, o: &Self) -> Self {
        assert_eq!(self.cols, o.rows, "SymMatrix::mul shape");
        let mut data = Vec::with_capacity(self.rows * o.cols);
        let mut terms = Vec::with_capacity(self.cols);
        for i in 0..self.rows {
            for j in 0..o.cols {
                terms.clear();
                for k in 0..self.cols {
                    terms.push(ctx.mul(self.get(i, k), o.get(k, j)));
                }
                data.push(ctx.sum(&terms));
            }
        }
        SymMatrix {
            rows: self.rows,
            cols: o.cols,
            data,
        }
    }

    /// Every entry times `s`.
    pub fn scale(&self, ctx: &mut Ctx, s: Expr) -> Self {
        let data = self.data.iter().map(|&a| ctx.mul(a, s)).collect();
        SymMatrix { data, ..*self }
    }

    /// The `rows × cols` block starting at `(r0, c0)`.
    pub fn block(&self, r0: usize, c0: usize, rows: usize, cols: usize) -> Self {
        Self::from_fn(rows, cols, |i, j| self.get(r0 + i, c0 + j))
    }

    /// Determinant by Laplace expansion with memoized minors (O(n·2ⁿ) minors, fine for the
    /// n ≤ 6 matrices we meet). Panics if not square (programmer error).
    pub fn det(&self, ctx: &mut Ctx) -> Expr {
        assert_eq!(
            self.rows, self.cols,
            "SymMatrix::det of a non-square matrix"
        );
        let n = self.rows;
        let rows: Vec<usize> = (0..n).collect();
        let cols: Vec<usize> = (0..n).collect();
        self.det_sub(ctx, &rows, &cols)
    }

    /// Determinant of the submatrix with the given rows and columns (equal lengths ≤ 31).
    fn det_sub(&self, ctx: &mut Ctx, rows: &[usize], cols: &[usize]) -> Expr {
        let k = rows.len();
        if k == 0 {
            return ctx.one();
        }
        assert!(k <= 31, "SymMatrix::det supports at most 31 rows");
        // memo[mask] = det of rows[k-|mask|..] × columns {cols[c] : c in mask}
        let mut memo: FastMap<u32, Expr> = FastMap::default();
        memo.insert(0, ctx.one());
        let full: u32 = if k == 32 { u32::MAX } else { (1u32 << k) - 1 };
        let mut by_size: Vec<Vec<u32>> = vec![Vec::new(); k + 1];
        for mask in 1..=full {
            by_size[mask.count_ones() as usize].push(mask);
        }
        let mut terms: Vec<Expr> = Vec::new();
        for (size, masks) in by_size.iter().enumerate().skip(1) {
            let r = rows[k - size];
            for &mask in masks {
                terms.clear();
                let mut pos = 0usize;
                for c in 0..k {
                    if mask & (1 << c) == 0 {
                        continue;
                    }
                    let a = self.get(r, cols[c]);
                    if !ctx.is_zero(a) {
                        let minor = memo[&(mask & !(1 << c))];
                        let t = ctx.mul(a, minor);
                        terms.push(if pos % 2 == 0 { t } else { ctx.neg(t) });
                    }
                    pos += 1;
                }
                let d = ctx.sum(&terms);
                memo.insert(mask, d);
            }
        }
        memo[&full]
    }

    /// Adjugate (transpose of the cofactor matrix). Panics if not square.
    pub fn adjugate(&self, ctx: &mut Ctx) -> Self {
        assert_eq!(
            self.rows, self.cols,
            "SymMatrix::adjugate of a non-square matrix"
        );
        let n = self.rows;
        let mut adj = Self::zeros(ctx, n, n);
        if n == 1 {
            adj.data[0] = ctx.one();
            return adj;
        }
        for i in 0..n {
            for j in 0..n {
                let rows: Vec<usize> = (0..n).filter(|&r| r != i).collect();
                let cols: Vec<usize> = (0..n).filter(|&c| c != j).collect();
                let m = self.det_sub(ctx, &rows, &cols);
                let c = if (i + j) % 2 == 0 { m } else { ctx.neg(m) };
                adj.set(j, i, c);
            }
        }
        adj
    }

    /// Inverse as adjugate / det, with `1/det` one shared node. An exactly zero determinant gives
    /// `DivisionByZero`.
    pub fn inverse(&self, ctx: &mut Ctx) -> Result<Self, CasError> {
        let det = self.det(ctx);
        let inv_det = ctx.pow(det, -1)?;
        let adj = self.adjugate(ctx);
        Ok(adj.scale(ctx, inv_det))
    }

    /// For the symmetric `(g+r)×(g+r)` matrix `K` split after row/column `g`: returns
    /// `(K_rr − K_grᵀ K_gg⁻¹ K_gr, K_gg⁻¹ K_gr)`. Built as `K_rr − (K_grᵀ·adj(K_gg)·K_gr)/det`
    /// and `adj(K_gg)·K_gr / det`, so the numerators stay polynomial and `1/det` is one node.
    /// Panics if `g` exceeds the size or `K` is not square; an exactly zero `det K_gg` gives
    /// `DivisionByZero`.
    pub fn schur_complement(&self, ctx: &mut Ctx, g: usize) -> Result<(Self, Self), CasError> {
        assert_eq!(
            self.rows, self.cols,
            "schur_complement of a non-square matrix"
        );
        assert!(g <= self.rows, "schur_complement split beyond the matrix");
        let r = self.rows - g;
        let kgg = self.block(0, 0, g, g);
        let kgr = self.block(0, g, g, r);
        let krr = self.block(g, g, r, r);
        let det = kgg.det(ctx);
        if ctx.is_zero(det) {
            return Err(CasError::DivisionByZero {
                numerator: "adjugate(K_gg)".into(),
            });
        }
        let inv_det = ctx.pow(det, -1)?;
        let adj = kgg.adjugate(ctx);
        let adj_kgr = adj.mul(ctx, &kgr);
        let a = adj_kgr.scale(ctx, inv_det);
        let n = kgr.transpose().mul(ctx, &adj_kgr);
        let mut m = krr.clone();
        for i in 0..r {
            for j in 0..r {
                let corr = ctx.mul(n.get(i, j), inv_det);
                let e =
                    ctx.linear_combination(&[(Num::ONE, krr.get(i, j)), (Num::MINUS_ONE, corr)]);
                m.set(i, j, e);
            }
        }
        Ok((m, a))
    }
}
