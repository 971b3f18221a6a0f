//! Canonical constructors: numbers, sums, products, powers and the elementary functions.
//!
//! All simplification happens here, locally, when a node is built: flattening of nested sums
//! and products, collection of like terms and powers, numeric folding, `x+0`, `x·1`, `x·0`,
//! `x−x`, `sqrt(a)^2 → a`, `sin(kπ)`, odd/even symmetry of sin/cos, and
//! `c·sin(a)²·R + c·cos(a)²·R → c·R` inside a sum. There is no global rewrite loop.
//!
//! Cost note: flattening means `add(s, t)` with a large sum `s` copies `s`'s terms; build long sums
//! with [`Ctx::sum`] in one call rather than by repeated `add`.

use super::error::CasError;
use super::expr::{Ctx, Expr, Node};
use super::hash::FastMap;
use super::rational::{Num, Rational};

/// A `(sin-term index, cos-term index, remaining factors)` match of the Pythagoras rule.
type PythagorasHit = (usize, usize, Box<[(Expr, i64)]>);

impl Ctx {
    /// A numeric constant node.
    pub fn number(&mut self, n: Num) -> Expr {
        self.intern(Node::Num(n))
    }

    /// An integer.
    pub fn int(&mut self, v: i64) -> Expr {
        self.number(Num::Rat(Rational::int(i128::from(v))))
    }

    /// `num/den`; `den == 0` gives `DivisionByZero`.
    pub fn rational(&mut self, num: i128, den: i128) -> Result<Expr, CasError> {
        let r = Rational::new(num, den)?;
        Ok(self.number(Num::Rat(r)))
    }

    /// Exact rational from the shortest round-trip decimal of `x` (`0.1 → 1/10`); falls back to an
    /// inexact float constant if the rational would overflow. Non-finite gives `NonFinite`.
    pub fn decimal(&mut self, x: f64) -> Result<Expr, CasError> {
        if !x.is_finite() {
            return Err(CasError::NonFinite {
                what: format!("decimal constant {x:?}"),
            });
        }
        let n = decimal_rational(x).map_or(Num::float(x), Num::Rat);
        Ok(self.number(n))
    }

    /// An inexact float constant (integral values are stored exactly). Non-finite gives `NonFinite`.
    pub fn float(&mut self, x: f64) -> Result<Expr, CasError> {
        if !x.is_finite() {
            return Err(CasError::NonFinite {
                what: format!("float constant {x:?}"),
            });
        }
        Ok(self.number(Num::float(x)))
    }

    /// π.
    pub fn pi(&mut self) -> Expr {
        self.intern(Node::Pi)
    }

    /// 0.
    pub fn zero(&mut self) -> Expr {
        self.number(Num::ZERO)
    }

    /// 1.
    pub fn one(&mut self) -> Expr {
        self.number(Num::ONE)
    }

    /// `a + b`.
    pub fn add(&mut self, a: Expr, b: Expr) -> Expr {
        self.build_sum(Num::ZERO, &[(Num::ONE, a), (Num::ONE, b)])
    }

    /// `a − b`.
    pub fn sub(&mut self, a: Expr, b: Expr) -> Expr {
        self.build_sum(Num::ZERO, &[(Num::ONE, a), (Num::MINUS_ONE, b)])
    }

    /// `−a`.
    pub fn neg(&mut self, a: Expr) -> Expr {
        self.scale_num(Num::MINUS_ONE, a)
    }

    /// `c·a` for a numeric `c`.
    pub fn scale_num(&mut self, c: Num, a: Expr) -> Expr {
        self.build_product(c, vec![(a, 1)])
    }

    /// `a · b`.
    pub fn mul(&mut self, a: Expr, b: Expr) -> Expr {
        self.build_product(Num::ONE, vec![(a, 1), (b, 1)])
    }

    /// `a / b`; `b` exactly zero gives `DivisionByZero`.
    pub fn div(&mut self, a: Expr, b: Expr) -> Result<Expr, CasError> {
        if self.is_zero(b) {
            return Err(CasError::DivisionByZero {
                numerator: self.display(a),
            });
        }
        Ok(self.build_product(Num::ONE, vec![(a, 1), (b, -1)]))
    }

    /// `a^n`; `0^negative` gives `DivisionByZero`.
    pub fn pow(&mut self, a: Expr, n: i32) -> Result<Expr, CasError> {
        self.pow_i64(a, i64::from(n))
    }

    /// `a^n` with a wide exponent.
    pub fn pow_i64(&mut self, a: Expr, n: i64) -> Result<Expr, CasError> {
        if n < 0 && self.is_zero(a) {
            return Err(CasError::DivisionByZero {
                numerator: "1".into(),
            });
        }
        Ok(self.build_product(Num::ONE, vec![(a, n)]))
    }

    /// Principal square root.
    pub fn sqrt(&mut self, a: Expr) -> Expr {
        if let Some(n) = self.num(a) {
            match n {
                Num::Rat(r) => {
                    if let Some(s) = r.exact_sqrt() {
                        return self.number(Num::Rat(s));
                    }
                }
                Num::Float(b) => {
                    let v = f64::from_bits(b);
                    if v >= 0.0 {
                        return self.number(Num::float(v.sqrt()));
                    }
                }
            }
        }
        self.intern(Node::Sqrt(a))
    }

    /// Sine.
    pub fn sin(&mut self, a: Expr) -> Expr {
        if let Some(v) = self.float_value(a) {
            return self.number(Num::float(v.sin()));
        }
        if let Some(k) = self.pi_multiple(a) {
            // sin(kπ) for k a multiple of 1/2.
            if k.is_integer() {
                return self.zero();
            }
            if k.denom() == 2 {
                // sin((2m+1)π/2) = (−1)^m
                let m = (k.numer() - 1).div_euclid(2);
                return self.int(if m.rem_euclid(2) == 0 { 1 } else { -1 });
            }
        }
        if self.is_negated(a) {
            let p = self.neg(a);
            let s = self.intern(Node::Sin(p));
            return self.neg(s);
        }
        if self.is_zero(a) {
            return self.zero();
        }
        self.intern(Node::Sin(a))
    }

    /// Cosine.
    pub fn cos(&mut self, a: Expr) -> Expr {
        if let Some(v) = self.float_value(a) {
            return self.number(Num::float(v.cos()));
        }
        if self.is_zero(a) {
            return self.one();
        }
        if let Some(k) = self.pi_multiple(a) {
            if k.is_integer() {
                return self.int(if k.numer().rem_euclid(2) == 0 { 1 } else { -1 });
            }
            if k.denom() == 2 {
                return self.zero();
            }
        }
        if self.is_negated(a) {
            let p = self.neg(a);
            return self.intern(Node::Cos(p));
        }
        self.intern(Node::Cos(a))
    }

    /// n-ary canonical sum.
    pub fn sum(&mut self, terms: &[Expr]) -> Expr {
        let items: Vec<(Num, Expr)> = terms.iter().map(|&t| (Num::ONE, t)).collect();
        self.build_sum(Num::ZERO, &items)
    }

    /// n-ary canonical product.
    pub fn product(&mut self, factors: &[Expr]) -> Expr {
        let items = factors.iter().map(|&f| (f, 1)).collect();
        self.build_product(Num::ONE, items)
    }

    /// `Σ cᵢ·eᵢ` with numeric `cᵢ` (linear combination), canonical.
    pub fn linear_combination(&mut self, items: &[(Num, Expr)]) -> Expr {
        self.build_sum(Num::ZERO, items)
    }

    // ----- helpers -----

    /// The value of a float constant (not of exact ones, which stay symbolic under sin/cos).
    fn float_value(&self, a: Expr) -> Option<f64> {
        match self.node(a) {
            Node::Num(Num::Float(b)) => Some(f64::from_bits(*b)),
            _ => None,
        }
    }

    /// `Some(k)` if `a` is exactly `k·π` with rational `k`.
    fn pi_multiple(&self, a: Expr) -> Option<Rational> {
        match self.node(a) {
            Node::Pi => Some(Rational::ONE),
            Node::Mul {
                coef: Num::Rat(k),
                factors,
            } if factors.len() == 1 && factors[0].1 == 1 => {
                matches!(self.node(factors[0].0), Node::Pi).then_some(*k)
            }
            _ => None,
        }
    }

    /// Whether `a` carries a negative leading sign (negative numeric coefficient).
    fn is_negated(&self, a: Expr) -> bool {
        match self.node(a) {
            Node::Mul { coef, .. } => coef.is_negative(),
            Node::Num(n) => n.is_negative(),
            Node::Add { konst, terms } => {
                // Sign of the first term in canonical order (constant counts last).
                match terms.first() {
                    Some((c, _)) => c.is_negative(),
                    None => konst.is_negative(),
                }
            }
            _ => false,
        }
    }

    /// Splits `e` into `(coefficient, monomial)`; the monomial is not a number.
    fn split_coef(&mut self, e: Expr) -> (Num, Expr) {
        match self.node(e) {
            Node::Mul { coef, factors } if !coef.is_one() => {
                let (coef, factors) = (*coef, factors.clone());
                let m = self.monomial(factors);
                (coef, m)
            }
            _ => (Num::ONE, e),
        }
    }

    /// The node for `Π bᵢ^eᵢ` with coefficient 1, from already canonical sorted factors.
    pub(crate) fn monomial(&mut self, factors: Box<[(Expr, i64)]>) -> Expr {
        if factors.len() == 1 && factors[0].1 == 1 {
            return factors[0].0;
        }
        if factors.is_empty() {
            return self.one();
        }
        self.intern(Node::Mul {
            coef: Num::ONE,
            factors,
        })
    }

    /// The canonical sum `konst + Σ cᵢ·eᵢ`.
    pub(crate) fn build_sum(&mut self, konst0: Num, items: &[(Num, Expr)]) -> Expr {
        let mut konst = konst0;
        let mut coefs: FastMap<Expr, Num> = FastMap::default();
        let mut order: Vec<Expr> = Vec::new();
        let mut push = |coefs: &mut FastMap<Expr, Num>, c: Num, t: Expr| {
            if c.is_zero() {
                return;
            }
            match coefs.get_mut(&t) {
                Some(v) => *v = *v + c,
                None => {
                    coefs.insert(t, c);
                    order.push(t);
                }
            }
        };
        for &(c, e) in items {
            if c.is_zero() {
                continue;
            }
            match self.node(e) {
                Node::Num(v) => konst = konst + c * *v,
                Node::Add { konst: k, terms } => {
                    konst = konst + c * *k;
                    let terms = terms.clone();
                    for &(ci, ti) in terms.iter() {
                        push(&mut coefs, c * ci, ti);
                    }
                }
                _ => {
                    let (ci, m) = self.split_coef(e);
                    push(&mut coefs, c * ci, m);
                }
            }
        }
        let mut terms: Vec<(Num, Expr)> = order
            .into_iter()
            .filter_map(|t| {
                coefs
                    .get(&t)
                    .copied()
                    .filter(|c| !c.is_zero())
                    .map(|c| (c, t))
            })
            .collect();
        self.pythagoras(&mut konst, &mut terms);
        terms.sort_by(|a, b| self.cmp_structural(a.1, b.1));
        match terms.len() {
            0 => self.number(konst),
            1 if konst.is_zero() => {
                let (c, t) = terms[0];
                if c.is_one() {
                    t
                } else {
                    // c·t with t a monomial: a product with coefficient c.
                    let factors: Box<[(Expr, i64)]> = match self.node(t) {
                        Node::Mul { factors, .. } => factors.clone(),
                        _ => Box::new([(t, 1)]),
                    };
                    self.intern(Node::Mul { coef: c, factors })
                }
            }
            _ => self.intern(Node::Add {
                konst,
                terms: terms.into_boxed_slice(),
            }),
        }
    }

    /// `c·sin(a)²·R + c·cos(a)²·R → c·R` for every such pair among `terms` (exact same
    /// coefficient). Each rewrite removes two trigonometric squares, so this terminates.
    fn pythagoras(&mut self, konst: &mut Num, terms: &mut Vec<(Num, Expr)>) {
        loop {
            let mut found: Option<PythagorasHit> = None;
            'outer: for (i, &(c, t)) in terms.iter().enumerate() {
                let factors: Box<[(Expr, i64)]> = match self.node(t) {
                    Node::Mul { factors, .. } => factors.clone(),
                    _ => continue,
                };
                for (k, &(b, e)) in factors.iter().enumerate() {
                    let Node::Sin(arg) = *self.node(b) else {
                        continue;
                    };
                    if e != 2 {
                        continue;
                    }
                    let Some(cosb) = self.lookup(&Node::Cos(arg)) else {
                        continue;
                    };
                    // The partner monomial: R·cos(a)².
                    let mut rest: Vec<(Expr, i64)> = factors
                        .iter()
                        .enumerate()
                        .filter(|&(j, _)| j != k)
                        .map(|(_, &f)| f)
                        .collect();
                    let mut partner = rest.clone();
                    partner.push((cosb, 2));
                    partner.sort_by(|x, y| self.cmp_structural(x.0, y.0));
                    let pnode = if partner.len() == 1 && partner[0].1 == 1 {
                        Some(partner[0].0)
                    } else {
                        self.lookup(&Node::Mul {
                            coef: Num::ONE,
                            factors: partner.into_boxed_slice(),
                        })
                    };
                    let Some(p) = pnode else { continue };
                    if let Some(j) = terms.iter().position(|&(cj, tj)| tj == p && cj == c) {
                        rest.sort_by(|x, y| self.cmp_structural(x.0, y.0));
                        found = Some((i, j, rest.into_boxed_slice()));
                        break 'outer;
                    }
                }
            }
            let Some((i, j, rest)) = found else { return };
            let c = terms[i].0;
            let (hi, lo) = if i > j { (i, j) } else { (j, i) };
            terms.remove(hi);
            terms.remove(lo);
            if rest.is_empty() {
                *konst = *konst + c;
                continue;
            }
            let r = self.monomial(rest);
            match terms.iter_mut().find(|(_, t)| *t == r) {
                Some(slot) => {
                    slot.0 = slot.0 + c;
                    if slot.0.is_zero() {
                        terms.retain(|(cc, _)| !cc.is_zero());
                    }
                }
                None => terms.push((c, r)),
            }
        }
    }

    /// The canonical product `coef · Π eᵢ^nᵢ`.
    pub(crate) fn build_product(&mut self, coef0: Num, items: Vec<(Expr, i64)>) -> Expr {
        let mut coef = coef0;
        let mut work = items;
        let mut exps: FastMap<Expr, i64> = FastMap::default();
        let mut order: Vec<Expr> = Vec::new();
        // Factors whose exponent sum overflowed i64 stay separate (value-correct, rare).
        let mut extra: Vec<(Expr, i64)> = Vec::new();
        loop {
            while let Some((e, n)) = work.pop() {
                if n == 0 {
                    continue;
                }
                match self.node(e) {
                    Node::Num(v) if !(v.is_zero() && n < 0) => coef = coef * v.pow(n),
                    Node::Mul { coef: c, factors } => {
                        let (c, factors) = (*c, factors.clone());
                        if n < 0 && c.is_zero() {
                            extra.push((e, n));
                            continue;
                        }
                        coef = coef * c.pow(n);
                        for &(b, k) in factors.iter() {
                            match k.checked_mul(n) {
                                Some(kn) => work.push((b, kn)),
                                None => extra.push((b, k)),
                            }
                        }
                    }
                    _ => match exps.get_mut(&e) {
                        Some(v) => match v.checked_add(n) {
                            Some(s) => *v = s,
                            None => extra.push((e, n)),
                        },
                        None => {
                            exps.insert(e, n);
                            order.push(e);
                        }
                    },
                }
            }
            // sqrt(a)^n with |n| >= 2  ->  a^(n div 2) · sqrt(a)^(n mod 2)
            for &b in &order {
                let n = exps[&b];
                if let Node::Sqrt(a) = *self.node(b) {
                    if !(0..2).contains(&n) {
                        let q = n.div_euclid(2);
                        exps.insert(b, n.rem_euclid(2));
                        work.push((a, q));
                    }
                }
            }
            if work.is_empty() {
                break;
            }
        }
        if coef.is_zero() {
            return self.zero();
        }
        let mut factors: Vec<(Expr, i64)> = order
            .into_iter()
            .map(|b| (b, exps[&b]))
            .filter(|&(_, n)| n != 0)
            .chain(extra)
            .collect();
        factors.sort_by(|x, y| self.cmp_structural(x.0, y.0).then(x.1.cmp(&y.1)));
        if factors.is_empty() {
            return self.number(coef);
        }
        if factors.len() == 1 && factors[0].1 == 1 {
            let b = factors[0].0;
            if coef.is_one() {
                return b;
            }
            if matches!(self.node(b), Node::Add { .. }) {
                return self.build_sum(Num::ZERO, &[(coef, b)]);
            }
        }
        self.intern(Node::Mul {
            coef,
            factors: factors.into_boxed_slice(),
        })
    }
}

/// The exact rational with the shortest round-trip decimal expansion of `x`, if it fits.
fn decimal_rational(x: f64) -> Option<Rational> {
    let s = format!("{x:e}");
    let (mant, exp) = s.split_once('e')?;
    let exp: i32 = exp.parse().ok()?;
    let neg = mant.starts_with('-');
    let mant = mant.trim_start_matches('-');
    let (int_part, frac_part) = mant.split_once('.').unwrap_or((mant, ""));
    let digits = format!("{int_part}{frac_part}");
    let mut num: i128 = digits.parse().ok()?;
    if neg {
        num = -num;
    }
    let scale = exp - frac_part.len() as i32;
    let ten = Rational::int(10);
    let p = ten.checked_pow(i64::from(scale)).ok()?;
    // exact only if the rational converts back to the very same float (a large denominator
    // can round twice); otherwise the caller keeps the float itself
    Rational::int(num)
        .checked_mul(p)
        .ok()
        .filter(|r| r.to_f64().to_bits() == x.to_bits())
}
