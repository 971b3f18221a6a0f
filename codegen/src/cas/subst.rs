//! Simultaneous substitution (iterative, memoized over the DAG).

use super::error::CasError;
use super::expr::{Ctx, Expr, Node};
use super::hash::FastMap;
use super::rational::Num;

impl Ctx {
    /// Simultaneous substitution of symbols (or any subexpressions) by expressions. A substitution
    /// that makes a denominator exactly zero keeps an explicit `0^-k` power, which evaluation
    /// reports as `NonFinite`; use [`Ctx::try_substitute`] to get `DivisionByZero` instead.
    pub fn substitute(&mut self, e: Expr, map: &[(Expr, Expr)]) -> Expr {
        self.substitute_impl(e, map, false).unwrap_or(e)
    }

    /// Like [`Ctx::substitute`], but a denominator that becomes exactly zero is an error.
    pub fn try_substitute(&mut self, e: Expr, map: &[(Expr, Expr)]) -> Result<Expr, CasError> {
        self.substitute_impl(e, map, true)
    }

    fn substitute_impl(
        &mut self,
        e: Expr,
        map: &[(Expr, Expr)],
        strict: bool,
    ) -> Result<Expr, CasError> {
        let repl: FastMap<Expr, Expr> = map.iter().copied().collect();
        let order = self.reachable_until(&[e], |n| repl.contains_key(&n));
        let mut new: FastMap<Expr, Expr> = FastMap::default();
        for n in order {
            if let Some(&r) = repl.get(&n) {
                new.insert(n, r);
                continue;
            }
            let node = self.node(n).clone();
            let mut changed = false;
            node.for_each_child(|c| changed |= new.get(&c).is_some_and(|&m| m != c));
            if !changed {
                new.insert(n, n);
                continue;
            }
            let m = |c: Expr| new.get(&c).copied().unwrap_or(c);
            let r = match node {
                Node::Num(_) | Node::Pi | Node::Sym(_) => n,
                Node::Add { konst, terms } => {
                    let items: Vec<(Num, Expr)> = terms.iter().map(|&(c, t)| (c, m(t))).collect();
                    self.build_sum(konst, &items)
                }
                Node::Mul { coef, factors } => {
                    if strict {
                        for &(b, k) in factors.iter() {
                            if k < 0 && self.is_zero(m(b)) {
                                return Err(CasError::DivisionByZero {
                                    numerator: self.display(n),
                                });
                            }
                        }
                    }
                    let items: Vec<(Expr, i64)> = factors.iter().map(|&(b, k)| (m(b), k)).collect();
                    self.build_product(coef, items)
                }
                Node::Sqrt(a) => self.sqrt(m(a)),
                Node::Sin(a) => self.sin(m(a)),
                Node::Cos(a) => self.cos(m(a)),
            };
            new.insert(n, r);
        }
        Ok(new[&e])
    }
}
