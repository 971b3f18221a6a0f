//! Direct numerical evaluation of expressions (iterative, memoized over the DAG).

use super::error::CasError;
use super::expr::{Ctx, Expr, Node};
use super::hash::FastMap;

impl Ctx {
    /// Evaluates `e` with symbol values. An unbound symbol gives `UnknownSymbol`; a non-finite
    /// result gives `NonFinite`.
    pub fn eval(&self, e: Expr, bindings: &[(Expr, f64)]) -> Result<f64, CasError> {
        Ok(self.eval_many(&[e], bindings)?[0])
    }

    /// Evaluates several expressions sharing one memo.
    pub fn eval_many(&self, es: &[Expr], bindings: &[(Expr, f64)]) -> Result<Vec<f64>, CasError> {
        let order = self.reachable(es);
        let mut val: FastMap<Expr, f64> = FastMap::default();
        val.reserve(order.len());
        let bind: FastMap<Expr, f64> = bindings.iter().copied().collect();
        for &n in &order {
            let v = match self.node(n) {
                Node::Num(x) => x.to_f64(),
                Node::Pi => std::f64::consts::PI,
                Node::Sym(_) => match bind.get(&n) {
                    Some(&v) => v,
                    None => {
                        return Err(CasError::UnknownSymbol {
                            name: self.symbol_name(n).unwrap_or("?").to_owned(),
                        })
                    }
                },
                Node::Add { konst, terms } => terms
                    .iter()
                    .fold(konst.to_f64(), |acc, &(c, t)| acc + c.to_f64() * val[&t]),
                Node::Mul { coef, factors } => factors
                    .iter()
                    .fold(coef.to_f64(), |acc, &(b, k)| acc * powi_wide(val[&b], k)),
                Node::Sqrt(a) => val[a].sqrt(),
                Node::Sin(a) => val[a].sin(),
                Node::Cos(a) => val[a].cos(),
            };
            val.insert(n, v);
        }
        es.iter()
            .map(|e| {
                let v = val[e];
                if v.is_finite() {
                    Ok(v)
                } else {
                    Err(CasError::NonFinite {
                        what: format!("value {v:?} of {}", short(&self.display(*e))),
                    })
                }
            })
            .collect()
    }
}

/// `x^k` for a wide exponent.
pub(crate) fn powi_wide(x: f64, k: i64) -> f64 {
    match i32::try_from(k) {
        Ok(k) => x.powi(k),
        Err(_) => x.powf(k as f64),
    }
}

/// At most 200 characters of a printed expression (for error messages).
pub(crate) fn short(s: &str) -> String {
    if s.chars().count() <= 200 {
        s.to_owned()
    } else {
        let head: String = s.chars().take(200).collect();
        format!("{head}…")
    }
}
