//! Canonical printed form: deterministic, independent of ids and creation order.
//!
//! Printing is iterative (children before parents in id order) with a memo of child strings that
//! are released as soon as their last parent has used them. A node whose text would exceed
//! [`MAX_DISPLAY_LEN`] bytes prints as `…`, and so does everything above it, so an arbitrarily deep graph
//! (or one exponentially large as a tree) prints in bounded memory.

use super::expr::{Ctx, Expr, Node};
use super::hash::FastMap;
use super::rational::Num;

/// Longest text printed for one node before it is replaced by `…`.
pub const MAX_DISPLAY_LEN: usize = 1 << 17;

/// Binding strength of a printed piece: 0 = sum, 1 = product/quotient/negative, 2 = atom.
#[derive(Clone)]
struct Piece {
    text: String,
    prec: u8,
    truncated: bool,
}

fn atom(text: String) -> Piece {
    Piece {
        text,
        prec: 2,
        truncated: false,
    }
}

impl Ctx {
    /// Canonical printed form, e.g. `"2*x"`, `"x^2 + sin(y)"`.
    pub fn display(&self, e: Expr) -> String {
        let order = self.reachable(&[e]);
        let mut uses: FastMap<Expr, usize> = FastMap::default();
        for &n in &order {
            self.node(n)
                .for_each_child(|c| *uses.entry(c).or_insert(0) += 1);
        }
        let mut memo: FastMap<Expr, Piece> = FastMap::default();
        for &n in &order {
            let piece = self.print_node(n, &memo);
            // Release children whose last parent this was.
            self.node(n).for_each_child(|c| {
                if let Some(u) = uses.get_mut(&c) {
                    *u -= 1;
                    if *u == 0 {
                        memo.remove(&c);
                    }
                }
            });
            memo.insert(n, piece);
        }
        memo.remove(&e).map_or_else(|| "…".to_owned(), |p| p.text)
    }

    fn print_node(&self, n: Expr, memo: &FastMap<Expr, Piece>) -> Piece {
        let get = |c: Expr| memo.get(&c).cloned().unwrap_or_else(|| atom("…".into()));
        let mut truncated = false;
        let mut child = |c: Expr| {
            let p = get(c);
            truncated |= p.truncated;
            p
        };
        let piece = match self.node(n) {
            Node::Num(v) => num_piece(*v),
            Node::Pi => atom("pi".into()),
            Node::Sym(_) => atom(self.symbol_name(n).unwrap_or("?").to_owned()),
            Node::Sqrt(a) => atom(format!("sqrt({})", child(*a).text)),
            Node::Sin(a) => atom(format!("sin({})", child(*a).text)),
            Node::Cos(a) => atom(format!("cos({})", child(*a).text)),
            Node::Mul { coef, factors } => {
                let fs: Vec<(Piece, i64)> = factors.iter().map(|&(b, k)| (child(b), k)).collect();
                product_piece(*coef, &fs)
            }
            Node::Add { konst, terms } => {
                let mut text = String::new();
                for (i, &(c, t)) in terms.iter().enumerate() {
                    let tp = child(t);
                    let has_den = self.has_denominator(t);
                    let body = term_text(c.abs_num(), &tp, has_den);
                    push_signed(&mut text, i == 0, c.is_negative(), &body);
                }
                if !konst.is_zero() {
                    let k = konst.abs_num();
                    push_signed(&mut text, false, konst.is_negative(), &k.to_string());
                }
                Piece {
                    text,
                    prec: 0,
                    truncated: false,
                }
            }
        };
        if truncated || piece.text.len() > MAX_DISPLAY_LEN {
            return Piece {
                text: "…".into(),
                prec: 2,
                truncated: true,
            };
        }
        piece
    }

    fn has_denominator(&self, t: Expr) -> bool {
        matches!(self.node(t), Node::Mul { factors, .. } if factors.iter().any(|&(_, k)| k < 0))
    }
}

impl Num {
    /// Absolute value.
    pub(crate) fn abs_num(self) -> Num {
        if self.is_negative() {
            -self
        } else {
            self
        }
    }
}

fn num_piece(v: Num) -> Piece {
    let text = v.to_string();
    let prec = match v {
        Num::Rat(r) if r.is_integer() && !r.is_negative() => 2,
        Num::Float(_) if !v.is_negative() => 2,
        _ => 1,
    };
    Piece {
        text,
        prec,
        truncated: false,
    }
}

fn push_signed(out: &mut String, first: bool, negative: bool, body: &str) {
    match (first, negative) {
        (true, false) => out.push_str(body),
        (true, true) => {
            out.push('-');
            out.push_str(body);
        }
        (false, false) => {
            out.push_str(" + ");
            out.push_str(body);
        }
        (false, true) => {
            out.push_str(" - ");
            out.push_str(body);
        }
    }
}

/// `|c|·t` where `t` has already been printed.
fn term_text(c: Num, t: &Piece, t_has_den: bool) -> String {
    if c.is_one() {
        return t.text.clone();
    }
    let tt = if t.prec < 1 {
        format!("({})", t.text)
    } else {
        t.text.clone()
    };
    match c {
        Num::Rat(r) if r.is_integer() => format!("{r}*{tt}"),
        Num::Rat(r) if !t_has_den => {
            if r.numer() == 1 {
                format!("{tt}/{}", r.denom())
            } else {
                format!("{}*{tt}/{}", r.numer(), r.denom())
            }
        }
        Num::Rat(r) => format!("({r})*{tt}"),
        Num::Float(_) => format!("{c}*{tt}"),
    }
}

fn power_text(base: &Piece, k: i64) -> String {
    if k == 1 {
        if base.prec < 1 {
            format!("({})", base.text)
        } else {
            base.text.clone()
        }
    } else if base.prec < 2 {
        format!("({})^{k}", base.text)
    } else {
        format!("{}^{k}", base.text)
    }
}

fn product_piece(coef: Num, factors: &[(Piece, i64)]) -> Piece {
    let negative = coef.is_negative();
    let c = coef.abs_num();
    let mut num: Vec<String> = Vec::new();
    let mut den: Vec<String> = Vec::new();
    match c {
        Num::Rat(r) => {
            if r.numer() != 1 {
                num.push(r.numer().to_string());
            }
            if r.denom() != 1 {
                den.push(r.denom().to_string());
            }
        }
        Num::Float(_) => num.push(c.to_string()),
    }
    for (p, k) in factors {
        if *k > 0 {
            num.push(power_text(p, *k));
        } else {
            den.push(power_text(p, -*k));
        }
    }
    let mut text = String::new();
    if negative {
        text.push('-');
    }
    if num.is_empty() {
        text.push('1');
    } else {
        text.push_str(&num.join("*"));
    }
    if !den.is_empty() {
        text.push('/');
        if den.len() == 1 {
            text.push_str(&den[0]);
        } else {
            text.push('(');
            text.push_str(&den.join("*"));
            text.push(')');
        }
    }
    Piece {
        text,
        prec: 1,
        truncated: false,
    }
}
