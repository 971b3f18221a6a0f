//! Lowering to a flat three-address straight-line program, and its interpreter.
//!
//! [`Tape::lower`] walks the expression DAG iteratively in a deterministic post-order (roots in
//! the given order, children in canonical structural order — never by id), folds every
//! symbol-free subexpression into an `f64` constant, shares common subexpressions (one register
//! per DAG node, plus hashing of identical instructions), drops dead instructions, and reuses
//! registers once their last reader has run. A denominator base that occurs in two or more
//! products is inverted once (`1/d`, higher powers as `powi(1/d, k)`) and multiplied; otherwise
//! the product is divided directly.

use super::error::CasError;
use super::eval::short;
use super::expr::{Ctx, Expr, Node};
use super::hash::FastMap;
use super::program::{F64Arithmetic, Program, TapeError};
use std::cmp::Reverse;
use std::collections::{BTreeMap, BinaryHeap};

/// Flat three-address straight-line program.
#[derive(Clone, Debug, PartialEq)]
pub struct Tape {
    /// Input symbol names, in the order given to [`Tape::lower`].
    pub inputs: Vec<String>,
    /// Topologically ordered instructions.
    pub instrs: Vec<Instr>,
    /// One operand per requested output expression, in order.
    pub outputs: Vec<Operand>,
    /// Number of temporary registers (after reuse).
    pub n_temps: usize,
}

/// An instruction operand.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Operand {
    /// The `i`-th input.
    Input(u32),
    /// A temporary register.
    Temp(u32),
    /// A finite constant (print with `{:?}` to round-trip).
    Const(f64),
}

/// An operation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Op {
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
    /// `a^n` (`n ≥ 2`).
    Powi(i32),
}

impl Op {
    /// Lower-case name used in statistics.
    pub fn name(self) -> &'static str {
        match self {
            Op::Add => "add",
            Op::Sub => "sub",
            Op::Mul => "mul",
            Op::Div => "div",
            Op::Neg => "neg",
            Op::Sqrt => "sqrt",
            Op::Sin => "sin",
            Op::Cos => "cos",
            Op::Powi(_) => "powi",
        }
    }

    /// Whether the operation takes two operands.
    pub fn is_binary(self) -> bool {
        matches!(self, Op::Add | Op::Sub | Op::Mul | Op::Div)
    }
}

/// One instruction `dst = op(a, b)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Instr {
    /// The operation.
    pub op: Op,
    /// Destination temporary.
    pub dst: u32,
    /// First operand.
    pub a: Operand,
    /// Second operand (binary operations only).
    pub b: Option<Operand>,
}

/// Tape statistics (its cost model).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct TapeStats {
    /// Number of instructions.
    pub instructions: usize,
    /// Instruction count by kind (`"add"`, `"mul"`, `"div"`, `"sin"`, …).
    pub by_kind: BTreeMap<String, usize>,
    /// Temporary registers.
    pub temporaries: usize,
    /// Inputs.
    pub inputs: usize,
    /// Outputs.
    pub outputs: usize,
}

/// Hashable key of an operand (constants by bits).
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
enum OpKey {
    I(u32),
    T(u32),
    C(u64),
}

fn key(o: Operand) -> OpKey {
    match o {
        Operand::Input(i) => OpKey::I(i),
        Operand::Temp(t) => OpKey::T(t),
        Operand::Const(c) => OpKey::C(c.to_bits()),
    }
}

fn op_key(op: Op) -> (u8, i32) {
    match op {
        Op::Add => (0, 0),
        Op::Sub => (1, 0),
        Op::Mul => (2, 0),
        Op::Div => (3, 0),
        Op::Neg => (4, 0),
        Op::Sqrt => (5, 0),
        Op::Sin => (6, 0),
        Op::Cos => (7, 0),
        Op::Powi(n) => (8, n),
    }
}

/// Hash key of an instruction: (op, a, b).
type InstrKey = ((u8, i32), OpKey, Option<OpKey>);

/// Builds SSA instructions with instruction-level CSE.
#[derive(Default)]
struct Builder {
    instrs: Vec<Instr>,
    cse: FastMap<InstrKey, Operand>,
}

impl Builder {
    fn emit(&mut self, op: Op, a: Operand, b: Option<Operand>) -> Operand {
        let (mut a, mut b) = (a, b);
        if matches!(op, Op::Add | Op::Mul) {
            if let Some(bb) = b {
                // Canonical operand order for commutative ops: constants first, then inputs,
                // then temporaries, by index (deterministic: indices come from a deterministic walk).
                if operand_rank(bb) < operand_rank(a) {
                    b = Some(a);
                    a = bb;
                }
            }
        }
        let k = (op_key(op), key(a), b.map(key));
        if let Some(&o) = self.cse.get(&k) {
            return o;
        }
        let dst = self.instrs.len() as u32;
        self.instrs.push(Instr { op, dst, a, b });
        let o = Operand::Temp(dst);
        self.cse.insert(k, o);
        o
    }
}

fn operand_rank(o: Operand) -> (u8, u64) {
    match o {
        Operand::Const(c) => (0, c.to_bits()),
        Operand::Input(i) => (1, u64::from(i)),
        Operand::Temp(t) => (2, u64::from(t)),
    }
}

fn checked_const(v: f64, ctx: &Ctx, e: Expr) -> Result<Operand, CasError> {
    if v.is_finite() {
        Ok(Operand::Const(v))
    } else {
        Err(CasError::NonFinite {
            what: format!("constant {v:?} = {}", short(&ctx.display(e))),
        })
    }
}

impl Tape {
    /// Lowers `outputs` to a tape. Every free symbol of the outputs must be in `inputs` (else
    /// `UnknownSymbol`); inputs must be symbols (else `NotASymbol`). π becomes `Const(PI)`; every
    /// symbol-free subexpression is folded to one constant (non-finite gives `NonFinite`).
    pub fn lower(ctx: &Ctx, inputs: &[Expr], outputs: &[Expr]) -> Result<Tape, CasError> {
        let mut input_ix: FastMap<Expr, u32> = FastMap::default();
        let mut names = Vec::with_capacity(inputs.len());
        for (i, &s) in inputs.iter().enumerate() {
            let Some(name) = ctx.symbol_name(s) else {
                return Err(CasError::NotASymbol {
                    expr: short(&ctx.display(s)),
                });
            };
            names.push(name.to_owned());
            input_ix.entry(s).or_insert(i as u32);
        }
        let order = ctx.postorder(outputs, |n| {
            !ctx.has_symbols(n) || input_ix.contains_key(&n)
        });

        // In how many products each base occurs as a denominator, to decide between `n/d` and
        // `n·(1/d)^k` with the reciprocal shared.
        let mut den_count: FastMap<Expr, usize> = FastMap::default();
        for &n in &order {
            if let Node::Mul { factors, .. } = ctx.node(n) {
                for &(b, k) in factors.iter() {
                    if k < 0 {
                        *den_count.entry(b).or_insert(0) += 1;
                    }
                }
            }
        }

        let mut b = Builder::default();
        let mut val: FastMap<Expr, Operand> = FastMap::default();
        for &n in &order {
            let o = if let Some(&i) = input_ix.get(&n) {
                Operand::Input(i)
            } else if !ctx.has_symbols(n) {
                checked_const(ctx.eval(n, &[]).unwrap_or(f64::NAN), ctx, n)?
            } else {
                lower_node(ctx, n, &val, &den_count, &mut b)?
            };
            val.insert(n, o);
        }
        let outs: Vec<Operand> = outputs.iter().map(|e| val[e]).collect();
        let (instrs, outs, n_temps) = allocate(b.instrs, outs);
        Ok(Tape {
            inputs: names,
            instrs,
            outputs: outs,
            n_temps,
        })
    }

    /// Interpreter (the oracle emitted Rust is tested against): [`Tape::compile`] then
    /// [`Program::run`] in `f64`. Writes `min(outputs.len(), self.outputs.len())` values.
    ///
    /// A malformed tape (an operand missing or out of range, a register read before it is
    /// written) writes NaN to every output instead of guessing; [`Tape::try_eval`] says why.
    pub fn eval(&self, inputs: &[f64], outputs: &mut [f64], scratch: &mut Vec<f64>) {
        if self.try_eval(inputs, outputs, scratch).is_err() {
            outputs.iter_mut().for_each(|o| *o = f64::NAN);
        }
    }

    /// [`Tape::eval`] with the reason for a malformed tape or a missing input as an error.
    /// Inputs beyond `inputs.len()` read as NaN.
    pub fn try_eval(
        &self,
        inputs: &[f64],
        outputs: &mut [f64],
        scratch: &mut Vec<f64>,
    ) -> Result<(), TapeError> {
        let program = self.compile()?;
        let n_in = program.n_inputs();
        scratch.clear();
        scratch.resize(program.n_registers(), 0.0);
        for (r, x) in scratch
            .iter_mut()
            .zip(inputs.iter().chain(core::iter::repeat(&f64::NAN)))
            .take(n_in)
        {
            *r = *x;
        }
        program.run_in_place::<F64Arithmetic>(scratch, outputs)
    }

    /// Validate the tape once and turn it into a compact [`Program`] for repeated evaluation.
    pub fn compile(&self) -> Result<Program, TapeError> {
        Program::new(self)
    }

    /// Instruction counts by kind, temporaries, inputs and outputs.
    pub fn stats(&self) -> TapeStats {
        let mut by_kind = BTreeMap::new();
        for i in &self.instrs {
            *by_kind.entry(i.op.name().to_owned()).or_insert(0) += 1;
        }
        TapeStats {
            instructions: self.instrs.len(),
            by_kind,
            temporaries: self.n_temps,
            inputs: self.inputs.len(),
            outputs: self.outputs.len(),
        }
    }
}

fn lower_node(
    ctx: &Ctx,
    n: Expr,
    val: &FastMap<Expr, Operand>,
    den_count: &FastMap<Expr, usize>,
    b: &mut Builder,
) -> Result<Operand, CasError> {
    let v = |e: Expr| val[&e];
    Ok(match ctx.node(n) {
        Node::Sym(_) => {
            return Err(CasError::UnknownSymbol {
                name: ctx.symbol_name(n).unwrap_or("?").to_owned(),
            })
        }
        Node::Num(_) | Node::Pi => checked_const(ctx.eval(n, &[]).unwrap_or(f64::NAN), ctx, n)?,
        Node::Sqrt(a) => b.emit(Op::Sqrt, v(*a), None),
        Node::Sin(a) => b.emit(Op::Sin, v(*a), None),
        Node::Cos(a) => b.emit(Op::Cos, v(*a), None),
        Node::Add { konst, terms } => {
            // Signed terms |c|·t.
            let mut signed: Vec<(bool, Operand)> = Vec::with_capacity(terms.len() + 1);
            for &(c, t) in terms.iter() {
                let neg = c.is_negative();
                let m = c.to_f64().abs();
                let o = if m == 1.0 {
                    v(t)
                } else {
                    b.emit(Op::Mul, Operand::Const(m), Some(v(t)))
                };
                signed.push((neg, o));
            }
            if !konst.is_zero() {
                let k = konst.to_f64();
                signed.push((k < 0.0, Operand::Const(k.abs())));
            }
            let start = signed.iter().position(|s| !s.0).unwrap_or(0);
            let (neg0, first) = signed.remove(start);
            let mut acc = if neg0 {
                b.emit(Op::Neg, first, None)
            } else {
                first
            };
            for (neg, o) in signed {
                acc = b.emit(if neg { Op::Sub } else { Op::Add }, acc, Some(o));
            }
            acc
        }
        Node::Mul { coef, factors } => {
            let pow = |b: &mut Builder, base: Operand, k: i64| -> Result<Operand, CasError> {
                if k == 1 {
                    return Ok(base);
                }
                let k32 = i32::try_from(k).map_err(|_| CasError::RationalOverflow {
                    op: "powi exponent",
                })?;
                Ok(b.emit(Op::Powi(k32), base, None))
            };
            let mut num: Option<Operand> = None;
            let mut den: Option<Operand> = None;
            let times = |b: &mut Builder, acc: Option<Operand>, p: Operand| {
                Some(match acc {
                    None => p,
                    Some(acc) => b.emit(Op::Mul, acc, Some(p)),
                })
            };
            for &(base, k) in factors.iter() {
                if k > 0 {
                    let p = pow(b, v(base), k)?;
                    num = times(b, num, p);
                } else if den_count.get(&base).copied().unwrap_or(0) >= 2 {
                    // Shared reciprocal: one division per base, powers of it are products.
                    let r = b.emit(Op::Div, Operand::Const(1.0), Some(v(base)));
                    let p = pow(b, r, -k)?;
                    num = times(b, num, p);
                } else {
                    let p = pow(b, v(base), -k)?;
                    den = times(b, den, p);
                }
            }
            let c = coef.to_f64();
            let m = c.abs();
            if m != 1.0 {
                num = Some(match num {
                    None => Operand::Const(m),
                    Some(acc) => b.emit(Op::Mul, Operand::Const(m), Some(acc)),
                });
            }
            let mut r = match (num, den) {
                (Some(x), None) => x,
                (x, Some(d)) => b.emit(Op::Div, x.unwrap_or(Operand::Const(1.0)), Some(d)),
                (None, None) => Operand::Const(1.0),
            };
            if c < 0.0 {
                r = b.emit(Op::Neg, r, None);
            }
            r
        }
    })
}

/// Dead-code elimination and register reuse on SSA instructions (dst = index).
fn allocate(instrs: Vec<Instr>, outs: Vec<Operand>) -> (Vec<Instr>, Vec<Operand>, usize) {
    let n = instrs.len();
    // Liveness: which SSA values are needed.
    let mut live = vec![false; n];
    for o in &outs {
        if let Operand::Temp(t) = o {
            live[*t as usize] = true;
        }
    }
    for i in (0..n).rev() {
        if !live[i] {
            continue;
        }
        let ins = instrs[i];
        for o in std::iter::once(ins.a).chain(ins.b) {
            if let Operand::Temp(t) = o {
                live[t as usize] = true;
            }
        }
    }
    // Last use of each SSA value (usize::MAX: an output, live to the end).
    let mut last = vec![0usize; n];
    for (i, ins) in instrs.iter().enumerate() {
        if !live[i] {
            continue;
        }
        for o in std::iter::once(ins.a).chain(ins.b) {
            if let Operand::Temp(t) = o {
                last[t as usize] = i;
            }
        }
    }
    for o in &outs {
        if let Operand::Temp(t) = o {
            last[*t as usize] = usize::MAX;
        }
    }
    let mut reg = vec![u32::MAX; n];
    let mut free: BinaryHeap<Reverse<u32>> = BinaryHeap::new();
    let mut n_regs: u32 = 0;
    let mut out = Vec::with_capacity(n);
    for (i, ins) in instrs.iter().enumerate() {
        if !live[i] {
            continue;
        }
        let map = |o: Operand| match o {
            Operand::Temp(t) => Operand::Temp(reg[t as usize]),
            other => other,
        };
        let (a, bb) = (map(ins.a), ins.b.map(map));
        // Free operands read for the last time (reading happens before writing `dst`).
        let mut freed: Vec<u32> = Vec::new();
        for o in std::iter::once(ins.a).chain(ins.b) {
            if let Operand::Temp(t) = o {
                if last[t as usize] == i && !freed.contains(&t) {
                    freed.push(t);
                    free.push(Reverse(reg[t as usize]));
                }
            }
        }
        let r = match free.pop() {
            Some(Reverse(r)) => r,
            None => {
                n_regs += 1;
                n_regs - 1
            }
        };
        reg[i] = r;
        out.push(Instr {
            op: ins.op,
            dst: r,
            a,
            b: bb,
        });
    }
    let outs = outs
        .into_iter()
        .map(|o| match o {
            Operand::Temp(t) => Operand::Temp(reg[t as usize]),
            other => other,
        })
        .collect();
    (out, outs, n_regs as usize)
}
