//! Symbolic differentiation, memoized per `(node, variable)` in the context and iterative.

use super::error::CasError;
use super::expr::{Ctx, Expr, Node};
use super::rational::{Num, Rational};

impl Ctx {
    /// Symbolic derivative of `e` with respect to the symbol `var`. Each node is differentiated at
    /// most once per variable over the life of the context.
    pub fn diff(&mut self, e: Expr, var: Expr) -> Result<Expr, CasError> {
        if !matches!(self.node(var), Node::Sym(_)) {
            return Err(CasError::NotASymbol {
                expr: self.display(var),
            });
        }
        if let Some(&d) = self.diff_memo.get(&(e, var)) {
            return Ok(d);
        }
        // Nodes without a memoized derivative, children first (ascending ids). Do not descend
        // below nodes already memoized or free of symbols.
        let order = self.reachable_until(&[e], |n| {
            self.diff_memo.contains_key(&(n, var)) || !self.has_symbols(n)
        });
        for n in order {
            if self.diff_memo.contains_key(&(n, var)) {
                continue;
            }
            let d = self.diff_node(n, var);
            self.diff_memo.insert((n, var), d);
        }
        Ok(self.diff_memo[&(e, var)])
    }

    /// The derivative of one node, given its children's memoized derivatives.
    fn diff_node(&mut self, n: Expr, var: Expr) -> Expr {
        if !self.has_symbols(n) {
            return self.zero();
        }
        let d = |ctx: &Ctx, c: Expr| -> Expr { ctx.diff_memo[&(c, var)] };
        match self.node(n).clone() {
            Node::Num(_) | Node::Pi => self.zero(),
            Node::Sym(_) => {
                if n == var {
                    self.one()
                } else {
                    self.zero()
                }
            }
            Node::Add { terms, .. } => {
                let items: Vec<(Num, Expr)> = terms
                    .iter()
                    .map(|&(c, t)| (c, d(self, t)))
                    .filter(|&(_, dt)| !self.is_zero(dt))
                    .collect();
                self.linear_combination(&items)
            }
            Node::Mul { coef, factors } => {
                // Σᵢ coef·kᵢ·bᵢ^(kᵢ−1)·Π_{j≠i} bⱼ^kⱼ · bᵢ'
                let mut items: Vec<Expr> = Vec::new();
                for (i, &(b, k)) in factors.iter().enumerate() {
                    let db = d(self, b);
                    if self.is_zero(db) {
                        continue;
                    }
                    let mut fs: Vec<(Expr, i64)> = factors.to_vec();
                    fs[i].1 = k - 1;
                    fs.push((db, 1));
                    let c = coef * Num::Rat(Rational::int(i128::from(k)));
                    items.push(self.build_product(c, fs));
                }
                self.sum(&items)
            }
            Node::Sqrt(a) => {
                // a' / (2 sqrt(a))
                let da = d(self, a);
                let half = Num::Rat(Rational::new(1, 2).unwrap_or(Rational::ONE));
                self.build_product(half, vec![(da, 1), (n, -1)])
            }
            Node::Sin(a) => {
                let da = d(self, a);
                let c = self.cos(a);
                self.mul(c, da)
            }
            Node::Cos(a) => {
                let da = d(self, a);
                let s = self.sin(a);
                self.build_product(Num::MINUS_ONE, vec![(s, 1), (da, 1)])
            }
        }
    }
}
