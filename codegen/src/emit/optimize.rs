//! Emit-level clean-up of a stage's straight-line program before it becomes Rust.
//!
//! The tape is optimal as a count of CAS operations, but a dual number pays very differently for
//! them: `c + x` written as `S::from_f64(c) + x` is a full dual addition of a constant whose
//! derivative lanes are zero, `x.scale(a).scale(b)` is two passes over the lanes, a constant
//! numerator divides a zero derivative. This pass rewrites the program into forms that are free
//! or cheap for every `gaitspline_solver::Scalar`:
//!
//! * operations on constants only are evaluated (in `f64`, as the emitted code would);
//! * `x ± c`, `c − x`, `c / x`, `x · c` become `add_f64`, `f64_sub`, `f64_div`, `scale`;
//! * negations fold into their neighbours (`−(−x) → x`, `(−x)·c → x·(−c)`, `−(p − q) → q − p`,
//!   `x + (−y) → x − y`), and `x · x → x²`;
//! * identical instructions created by the folding are shared, and dead ones dropped;
//! * finally the instructions are re-ordered (a depth-first walk from each output that evaluates
//!   the operand needing more registers first, in the manner of Sethi and Ullman), so fewer values
//!   are live at once, and every output is stored as soon as it is computed (see `stagefn`).
//!
//! Every rewrite is exact in IEEE arithmetic (scale factors are deliberately not merged), so the
//! emitted `f64` code computes bit for bit what the tape does; only the derivative lanes of
//! `f64_div` round differently from a full division.

use crate::cas::Op as TapeOp;
use std::collections::HashMap;

/// An operand: an input index, an instruction index or a constant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Val {
    /// The stage's `i`-th input.
    In(usize),
    /// The value of instruction `k`.
    Ssa(usize),
    /// A finite constant.
    Const(f64),
}

/// An emitted operation: the tape's, plus the forms with one constant operand.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Op {
    /// `a + b`.
    Add,
    /// `a − b`.
    Sub,
    /// `a · b`.
    Mul,
    /// `a / b`.
    Div,
    /// `−a`.
    Neg,
    /// `sqrt(a)`.
    Sqrt,
    /// `sin(a)`.
    Sin,
    /// `cos(a)`.
    Cos,
    /// `aⁿ`.
    Powi(i32),
    /// `a · c`.
    Scale(f64),
    /// `a + c`.
    AddConst(f64),
    /// `c − a`.
    ConstSub(f64),
    /// `c / a`.
    ConstDiv(f64),
}

/// One instruction `op(a, b)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Ins {
    /// The operation.
    pub op: Op,
    /// First operand.
    pub a: Val,
    /// Second operand (binary operations only).
    pub b: Option<Val>,
}

/// A straight-line program in SSA form: instruction `k` defines value `Val::Ssa(k)`.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Program {
    /// Topologically ordered instructions.
    pub instrs: Vec<Ins>,
    /// One value per output.
    pub outputs: Vec<Val>,
}

impl Program {
    /// The tape's instructions, operands already resolved to SSA values.
    pub fn from_tape(instrs: Vec<(TapeOp, Val, Option<Val>)>, outputs: Vec<Val>) -> Self {
        let instrs = instrs
            .into_iter()
            .map(|(op, a, b)| Ins {
                op: match op {
                    TapeOp::Add => Op::Add,
                    TapeOp::Sub => Op::Sub,
                    TapeOp::Mul => Op::Mul,
                    TapeOp::Div => Op::Div,
                    TapeOp::Neg => Op::Neg,
                    TapeOp::Sqrt => Op::Sqrt,
                    TapeOp::Sin => Op::Sin,
                    TapeOp::Cos => Op::Cos,
                    TapeOp::Powi(k) => Op::Powi(k),
                },
                a,
                b,
            })
            .collect();
        Self { instrs, outputs }
    }

    /// Fold, share, drop dead code and re-order (the module's passes, in that order).
    /// A malformed program (an operand that is not defined before its use) is returned as is.
    pub fn optimize(self) -> Self {
        if !self.well_formed() {
            return self;
        }
        let mut p = self.fold();
        p.remove_dead();
        p.schedule();
        p
    }

    fn well_formed(&self) -> bool {
        let ok = |v: &Val, k: usize| !matches!(v, Val::Ssa(s) if *s >= k);
        self.instrs
            .iter()
            .enumerate()
            .all(|(k, i)| ok(&i.a, k) && i.b.as_ref().is_none_or(|b| ok(b, k)))
            && self.outputs.iter().all(|o| ok(o, self.instrs.len()))
    }

    /// Constant folding and the algebraic rewrites, with sharing of identical instructions.
    fn fold(self) -> Self {
        let mut f = Folder::default();
        let mut map: Vec<Val> = Vec::with_capacity(self.instrs.len());
        for ins in &self.instrs {
            let r = |v: Val| match v {
                Val::Ssa(s) => map[s],
                v => v,
            };
            let (a, b) = (r(ins.a), ins.b.map(r));
            let v = f.simplify(ins.op, a, b);
            map.push(v);
        }
        let outputs = self
            .outputs
            .iter()
            .map(|&v| match v {
                Val::Ssa(s) => map[s],
                v => v,
            })
            .collect();
        Self {
            instrs: f.out,
            outputs,
        }
    }

    /// Drop instructions no output depends on, renumbering the rest in order.
    fn remove_dead(&mut self) {
        let n = self.instrs.len();
        let mut live = vec![false; n];
        for o in &self.outputs {
            if let Val::Ssa(s) = *o {
                live[s] = true;
            }
        }
        for k in (0..n).rev() {
            if live[k] {
                let ins = self.instrs[k];
                for v in std::iter::once(ins.a).chain(ins.b) {
                    if let Val::Ssa(s) = v {
                        live[s] = true;
                    }
                }
            }
        }
        let order: Vec<usize> = (0..n).filter(|&k| live[k]).collect();
        self.renumber(&order);
    }

    /// Re-order: depth-first from each output in turn, operands needing more registers first.
    fn schedule(&mut self) {
        let n = self.instrs.len();
        let label_of = |labels: &[u32], v: Val| match v {
            Val::Ssa(s) => labels[s],
            _ => 0,
        };
        let mut labels = vec![0u32; n];
        for k in 0..n {
            let ins = self.instrs[k];
            let la = label_of(&labels, ins.a);
            labels[k] = match ins.b.map(|b| label_of(&labels, b)) {
                None => la.max(1),
                Some(lb) if lb == la => la + 1,
                Some(lb) => la.max(lb),
            };
        }
        let mut done = vec![false; n];
        let mut order = Vec::with_capacity(n);
        let mut stack: Vec<(usize, bool)> = Vec::new();
        let roots: Vec<usize> = self
            .outputs
            .iter()
            .filter_map(|v| match v {
                Val::Ssa(s) => Some(*s),
                _ => None,
            })
            .collect();
        for root in roots {
            stack.push((root, false));
            while let Some((k, expanded)) = stack.pop() {
                if done[k] {
                    continue;
                }
                if expanded {
                    done[k] = true;
                    order.push(k);
                    continue;
                }
                stack.push((k, true));
                let ins = self.instrs[k];
                let mut kids: Vec<usize> = std::iter::once(ins.a)
                    .chain(ins.b)
                    .filter_map(|v| match v {
                        Val::Ssa(s) if !done[s] => Some(s),
                        _ => None,
                    })
                    .collect();
                // the operand with the larger label is evaluated first, so pushed last;
                // on a tie the first operand first
                if let [a, b] = kids[..] {
                    if labels[a] >= labels[b] {
                        kids = vec![b, a];
                    }
                }
                for c in kids {
                    stack.push((c, false));
                }
            }
        }
        // (nothing is unreachable after `remove_dead`; keep any stragglers in order)
        order.extend((0..n).filter(|&k| !done[k]));
        self.renumber(&order);
    }

    /// Keep the instructions `order` (a topological order of a subset closed under operands)
    /// and renumber them `0..order.len()`.
    fn renumber(&mut self, order: &[usize]) {
        let mut new_id = vec![usize::MAX; self.instrs.len()];
        for (new, &old) in order.iter().enumerate() {
            new_id[old] = new;
        }
        let r = |v: Val| match v {
            Val::Ssa(s) => Val::Ssa(new_id[s]),
            v => v,
        };
        self.instrs = order
            .iter()
            .map(|&old| {
                let ins = self.instrs[old];
                Ins {
                    op: ins.op,
                    a: r(ins.a),
                    b: ins.b.map(r),
                }
            })
            .collect();
        for o in &mut self.outputs {
            *o = r(*o);
        }
    }
}

/// Hashable image of an instruction (constants by their bits).
type Key = (u8, u64, (u8, u64), Option<(u8, u64)>);

fn val_key(v: Val) -> (u8, u64) {
    match v {
        Val::In(i) => (0, i as u64),
        Val::Ssa(s) => (1, s as u64),
        Val::Const(c) => (2, c.to_bits()),
    }
}

fn key(ins: &Ins) -> Key {
    let (tag, c) = match ins.op {
        Op::Add => (0, 0),
        Op::Sub => (1, 0),
        Op::Mul => (2, 0),
        Op::Div => (3, 0),
        Op::Neg => (4, 0),
        Op::Sqrt => (5, 0),
        Op::Sin => (6, 0),
        Op::Cos => (7, 0),
        Op::Powi(k) => (8, u64::from(k as u32)),
        Op::Scale(c) => (9, c.to_bits()),
        Op::AddConst(c) => (10, c.to_bits()),
        Op::ConstSub(c) => (11, c.to_bits()),
        Op::ConstDiv(c) => (12, c.to_bits()),
    };
    let (mut a, mut b) = (val_key(ins.a), ins.b.map(val_key));
    // a + b and a · b are bitwise commutative (for duals too): one key for both orders
    if matches!(ins.op, Op::Add | Op::Mul) {
        if let Some(bk) = b {
            if bk < a {
                b = Some(a);
                a = bk;
            }
        }
    }
    (tag, c, a, b)
}

#[derive(Default)]
struct Folder {
    out: Vec<Ins>,
    seen: HashMap<Key, usize>,
}

impl Folder {
    /// The defining instruction of `v`, if it is an instruction's value.
    fn def(&self, v: Val) -> Option<Ins> {
        match v {
            Val::Ssa(s) => self.out.get(s).copied(),
            _ => None,
        }
    }

    /// Append (or find) `op(a, b)` and return its value.
    fn push(&mut self, op: Op, a: Val, b: Option<Val>) -> Val {
        let ins = Ins { op, a, b };
        let k = key(&ins);
        if let Some(&s) = self.seen.get(&k) {
            return Val::Ssa(s);
        }
        let s = self.out.len();
        self.out.push(ins);
        self.seen.insert(k, s);
        Val::Ssa(s)
    }

    /// `x · c`, folding into `x`'s own scaling or negation.
    fn scale(&mut self, x: Val, c: f64) -> Val {
        if c == 1.0 {
            return x;
        }
        if c == -1.0 {
            return self.neg(x);
        }
        // (x·a)·b is not merged into x·(ab): that would change the `f64` results by a rounding
        if let Some(y) = self.negated(x) {
            return self.scale(y, -c);
        }
        self.push(Op::Scale(c), x, None)
    }

    /// `−x`, folded into `x`'s definition where that is exact.
    fn neg(&mut self, x: Val) -> Val {
        if let Val::Const(c) = x {
            return Val::Const(-c);
        }
        match self.def(x) {
            Some(Ins {
                op: Op::Neg, a: y, ..
            }) => y,
            Some(Ins {
                op: Op::Scale(d),
                a: y,
                ..
            }) => self.push(Op::Scale(-d), y, None),
            Some(Ins {
                op: Op::Sub,
                a: p,
                b: Some(q),
            }) => self.push(Op::Sub, q, Some(p)),
            Some(Ins {
                op: Op::ConstSub(c),
                a: y,
                ..
            }) => self.push(Op::AddConst(-c), y, None),
            Some(Ins {
                op: Op::AddConst(c),
                a: y,
                ..
            }) => self.push(Op::ConstSub(-c), y, None),
            _ => self.push(Op::Neg, x, None),
        }
    }

    /// The operand of `x = −y`, if `x` is a negation.
    fn negated(&self, x: Val) -> Option<Val> {
        match self.def(x) {
            Some(Ins {
                op: Op::Neg, a: y, ..
            }) => Some(y),
            _ => None,
        }
    }

    /// `x + c`.
    fn add_const(&mut self, x: Val, c: f64) -> Val {
        if c == 0.0 {
            return x;
        }
        if let Some(y) = self.negated(x) {
            // −y + c = c − y
            return self.push(Op::ConstSub(c), y, None);
        }
        self.push(Op::AddConst(c), x, None)
    }

    /// `c − x`.
    fn const_sub(&mut self, c: f64, x: Val) -> Val {
        if c == 0.0 {
            return self.neg(x);
        }
        if let Some(y) = self.negated(x) {
            // c − (−y) = y + c
            return self.push(Op::AddConst(c), y, None);
        }
        self.push(Op::ConstSub(c), x, None)
    }

    fn simplify(&mut self, op: Op, a: Val, b: Option<Val>) -> Val {
        use Val::Const as C;
        // everything constant: evaluate as the emitted `f64` code would
        if let Some(v) = eval_const(op, a, b) {
            return C(v);
        }
        match (op, a, b) {
            (Op::Add, x, Some(C(c))) | (Op::Add, C(c), Some(x)) => self.add_const(x, c),
            (Op::Add, x, Some(y)) => match (self.negated(x), self.negated(y)) {
                (_, Some(y)) => self.push(Op::Sub, x, Some(y)),
                (Some(x), None) => self.push(Op::Sub, y, Some(x)),
                (None, None) => self.push(Op::Add, x, Some(y)),
            },
            // x − c = x + (−c), exactly
            (Op::Sub, x, Some(C(c))) => self.add_const(x, -c),
            (Op::Sub, C(c), Some(x)) => self.const_sub(c, x),
            (Op::Sub, x, Some(y)) => match self.negated(y) {
                Some(y) => self.push(Op::Add, x, Some(y)),
                None => self.push(Op::Sub, x, Some(y)),
            },
            (Op::Mul, x, Some(C(c))) | (Op::Mul, C(c), Some(x)) => self.scale(x, c),
            (Op::Mul, x, Some(y)) => {
                if x == y {
                    return self.push(Op::Powi(2), x, None);
                }
                match (self.negated(x), self.negated(y)) {
                    (Some(x), Some(y)) => self.push(Op::Mul, x, Some(y)),
                    _ => self.push(Op::Mul, x, Some(y)),
                }
            }
            // x / c stays a division (x · (1/c) differs by a rounding)
            (Op::Div, C(c), Some(x)) => self.push(Op::ConstDiv(c), x, None),
            (Op::Neg, x, None) => self.neg(x),
            (Op::Scale(c), x, None) => self.scale(x, c),
            (Op::AddConst(c), x, None) => self.add_const(x, c),
            (Op::ConstSub(c), x, None) => self.const_sub(c, x),
            (Op::Powi(1), x, None) => x,
            (Op::Powi(k), x, None) if k % 2 == 0 => match self.negated(x) {
                Some(y) => self.push(Op::Powi(k), y, None),
                None => self.push(Op::Powi(k), x, None),
            },
            (op, a, b) => self.push(op, a, b),
        }
    }
}

/// The value of `op(a, b)` when every operand is a constant and the result is finite.
fn eval_const(op: Op, a: Val, b: Option<Val>) -> Option<f64> {
    let Val::Const(x) = a else { return None };
    let y = match b {
        Some(Val::Const(y)) => Some(y),
        Some(_) => return None,
        None => None,
    };
    let v = match (op, y) {
        (Op::Add, Some(y)) => x + y,
        (Op::Sub, Some(y)) => x - y,
        (Op::Mul, Some(y)) => x * y,
        (Op::Div, Some(y)) => x / y,
        (Op::Neg, None) => -x,
        (Op::Sqrt, None) => x.sqrt(),
        (Op::Sin, None) => x.sin(),
        (Op::Cos, None) => x.cos(),
        (Op::Powi(k), None) => x.powi(k),
        (Op::Scale(c), None) => x * c,
        (Op::AddConst(c), None) => x + c,
        (Op::ConstSub(c), None) => c - x,
        (Op::ConstDiv(c), None) => c / x,
        _ => return None,
    };
    v.is_finite().then_some(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(p: &Program, inputs: &[f64]) -> Vec<f64> {
        let mut vals: Vec<f64> = Vec::with_capacity(p.instrs.len());
        let get = |vals: &Vec<f64>, v: Val| match v {
            Val::In(i) => inputs[i],
            Val::Ssa(s) => vals[s],
            Val::Const(c) => c,
        };
        for ins in &p.instrs {
            let a = get(&vals, ins.a);
            let b = ins.b.map(|b| get(&vals, b)).unwrap_or(f64::NAN);
            vals.push(match ins.op {
                Op::Add => a + b,
                Op::Sub => a - b,
                Op::Mul => a * b,
                Op::Div => a / b,
                Op::Neg => -a,
                Op::Sqrt => a.sqrt(),
                Op::Sin => a.sin(),
                Op::Cos => a.cos(),
                Op::Powi(k) => a.powi(k),
                Op::Scale(c) => a * c,
                Op::AddConst(c) => a + c,
                Op::ConstSub(c) => c - a,
                Op::ConstDiv(c) => c / a,
            });
        }
        p.outputs.iter().map(|&o| get(&vals, o)).collect()
    }

    fn ins(op: TapeOp, a: Val, b: Option<Val>) -> (TapeOp, Val, Option<Val>) {
        (op, a, b)
    }

    #[test]
    fn folds_constants_and_keeps_values() {
        use Val::{Const as C, In, Ssa};
        let pi = std::f64::consts::PI;
        let p = Program::from_tape(
            vec![
                ins(TapeOp::Mul, C(0.25), Some(C(pi))),  // 0: constant
                ins(TapeOp::Cos, In(0), None),           // 1
                ins(TapeOp::Mul, Ssa(1), Some(C(pi))),   // 2: scale
                ins(TapeOp::Mul, Ssa(2), Some(C(0.5))),  // 3: scale
                ins(TapeOp::Add, C(1.5), Some(Ssa(3))),  // 4: add_f64
                ins(TapeOp::Neg, Ssa(4), None),          // 5
                ins(TapeOp::Sub, Ssa(5), Some(C(2.0))),  // 6: (−x) − c = −c − x
                ins(TapeOp::Div, C(1.0), Some(Ssa(6))),  // 7: f64_div
                ins(TapeOp::Mul, Ssa(7), Some(Ssa(7))),  // 8: square
                ins(TapeOp::Neg, Ssa(1), None),          // 9
                ins(TapeOp::Add, In(1), Some(Ssa(9))),   // 10: x − y
                ins(TapeOp::Sub, Ssa(10), Some(Ssa(0))), // 11
            ],
            vec![Ssa(8), Ssa(11), Ssa(0), In(1)],
        );
        let q = p.clone().optimize();
        for x in [[0.3, -1.2], [2.0, 0.7], [-0.4, 5.0]] {
            let (u, v) = (run(&p, &x), run(&q, &x));
            // every rewrite is exact: bit for bit the same values
            for (a, b) in u.iter().zip(&v) {
                assert_eq!(a.to_bits(), b.to_bits(), "{u:?} vs {v:?}");
            }
        }
        assert_eq!(q.outputs[2], C(0.25 * pi));
        // no instruction takes a constant operand; the tape's 12 became 9
        assert!(q
            .instrs
            .iter()
            .all(|i| !matches!(i.a, C(_)) && !matches!(i.b, Some(C(_)))));
        assert_eq!(q.instrs.len(), 9, "{:#?}", q.instrs);
        assert!(q.instrs.iter().all(|i| i.op != Op::Neg));
    }

    #[test]
    fn schedule_is_topological_and_shares_duplicates() {
        use Val::{In, Ssa};
        let p = Program::from_tape(
            vec![
                ins(TapeOp::Sin, In(0), None),          // 0
                ins(TapeOp::Cos, In(0), None),          // 1
                ins(TapeOp::Mul, Ssa(0), Some(Ssa(1))), // 2
                ins(TapeOp::Mul, Ssa(1), Some(Ssa(0))), // 3 = 2
                ins(TapeOp::Add, Ssa(2), Some(Ssa(3))), // 4
                ins(TapeOp::Sub, Ssa(4), Some(In(1))),  // 5
                ins(TapeOp::Neg, In(1), None),          // 6: dead
            ],
            vec![Ssa(5), Ssa(2)],
        );
        let q = p.clone().optimize();
        assert_eq!(q.instrs.len(), 5);
        assert!(q.well_formed());
        assert_eq!(run(&p, &[0.3, 0.1]), run(&q, &[0.3, 0.1]));
    }
}
