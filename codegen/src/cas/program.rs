//! The one tape interpreter: a [`Tape`] validated once into a compact [`Program`], then run
//! over any number type through a [`TapeArithmetic`].
//!
//! [`Program::new`] checks every operand a single time — inputs and registers in range, every
//! register written before it is read, binary operations with two operands and unary ones with
//! one, finite constants — and rejects a malformed tape with a [`TapeError`]. What remains is a
//! flat array of instructions whose operands are plain register numbers in one register file
//! `[inputs | temporaries]`; constant operands are folded into the instruction (`x · c` is a
//! `scale`, as in the emitted code), so running it needs no operand decoding and no fallbacks.
//!
//! The arithmetic is a parameter rather than a trait on the number type so that crates which
//! cannot implement a trait of this crate for a foreign number type (the solver's dual numbers,
//! say) can still run programs: they implement [`TapeArithmetic`] for a local marker type.
//! Every operation is evaluated exactly as the emitted Rust writes it (`c + x` as
//! `from_f64(c) + x`, `x · c` as `x.scale(c)`), so interpreted and emitted values agree bit for
//! bit in `f64`.

use super::tape::{Op, Operand, Tape};

/// The number type a [`Program`] runs over, and its operations.
pub trait TapeArithmetic {
    /// The number type.
    type Value: Copy;
    /// A constant.
    fn constant(c: f64) -> Self::Value;
    /// `a + b`.
    fn add(a: Self::Value, b: Self::Value) -> Self::Value;
    /// `a − b`.
    fn sub(a: Self::Value, b: Self::Value) -> Self::Value;
    /// `a · b`.
    fn mul(a: Self::Value, b: Self::Value) -> Self::Value;
    /// `a / b`.
    fn div(a: Self::Value, b: Self::Value) -> Self::Value;
    /// `a · c` for a plain constant `c`.
    fn scale(a: Self::Value, c: f64) -> Self::Value;
    /// `−a`.
    fn neg(a: Self::Value) -> Self::Value;
    /// `√a`.
    fn sqrt(a: Self::Value) -> Self::Value;
    /// `sin a`.
    fn sin(a: Self::Value) -> Self::Value;
    /// `cos a`.
    fn cos(a: Self::Value) -> Self::Value;
    /// `aⁿ`.
    fn powi(a: Self::Value, n: i32) -> Self::Value;
}

/// Plain `f64` arithmetic.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct F64Arithmetic;

impl TapeArithmetic for F64Arithmetic {
    type Value = f64;
    #[inline(always)]
    fn constant(c: f64) -> f64 {
        c
    }
    #[inline(always)]
    fn add(a: f64, b: f64) -> f64 {
        a + b
    }
    #[inline(always)]
    fn sub(a: f64, b: f64) -> f64 {
        a - b
    }
    #[inline(always)]
    fn mul(a: f64, b: f64) -> f64 {
        a * b
    }
    #[inline(always)]
    fn div(a: f64, b: f64) -> f64 {
        a / b
    }
    #[inline(always)]
    fn scale(a: f64, c: f64) -> f64 {
        a * c
    }
    #[inline(always)]
    fn neg(a: f64) -> f64 {
        -a
    }
    #[inline(always)]
    fn sqrt(a: f64) -> f64 {
        a.sqrt()
    }
    #[inline(always)]
    fn sin(a: f64) -> f64 {
        a.sin()
    }
    #[inline(always)]
    fn cos(a: f64) -> f64 {
        a.cos()
    }
    #[inline(always)]
    fn powi(a: f64, n: i32) -> f64 {
        a.powi(n)
    }
}

/// Where in a tape a problem was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Site {
    /// The `k`-th instruction.
    Instr(usize),
    /// The `k`-th output.
    Output(usize),
}

impl core::fmt::Display for Site {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Site::Instr(k) => write!(f, "instruction {k}"),
            Site::Output(k) => write!(f, "output {k}"),
        }
    }
}

/// Why a tape cannot be turned into a [`Program`], or a program not run on the given buffers.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TapeError {
    /// A binary operation without its second operand.
    #[error("{site}: `{op}` needs two operands, the second is missing")]
    MissingOperand {
        /// Where.
        site: Site,
        /// The operation's name.
        op: &'static str,
    },
    /// A unary operation with a second operand.
    #[error("{site}: `{op}` takes one operand, a second was given")]
    ExtraOperand {
        /// Where.
        site: Site,
        /// The operation's name.
        op: &'static str,
    },
    /// An input index beyond the tape's inputs.
    #[error("{site}: input {index} does not exist (the tape has {inputs} inputs)")]
    InputOutOfRange {
        /// Where.
        site: Site,
        /// The index read.
        index: u32,
        /// How many inputs there are.
        inputs: usize,
    },
    /// A register beyond the tape's `n_temps`.
    #[error("{site}: register {index} does not exist (the tape has {temps} registers)")]
    RegisterOutOfRange {
        /// Where.
        site: Site,
        /// The register.
        index: u32,
        /// How many registers there are.
        temps: usize,
    },
    /// A register read before any instruction wrote it.
    #[error("{site}: register {index} is read before it is written")]
    Unwritten {
        /// Where.
        site: Site,
        /// The register.
        index: u32,
    },
    /// A NaN or infinite constant operand.
    #[error("{site}: constant {value:?} is not finite")]
    NonFiniteConstant {
        /// Where.
        site: Site,
        /// The constant.
        value: f64,
    },
    /// More registers than the program's `u32` register numbers can address.
    #[error("the tape needs {registers} registers, more than a program can address")]
    TooLarge {
        /// Inputs plus temporaries.
        registers: usize,
    },
    /// [`Program::run`] was given the wrong number of inputs.
    #[error("the program has {expected} inputs, {got} were given")]
    Inputs {
        /// The program's inputs.
        expected: usize,
        /// The slice's length.
        got: usize,
    },
    /// The register buffer given to [`Program::run`] is too short.
    #[error("the program needs {needed} registers, the buffer has {got}")]
    Registers {
        /// [`Program::n_registers`].
        needed: usize,
        /// The buffer's length.
        got: usize,
    },
}

/// One validated instruction: destination register first, then operand registers (and a
/// folded constant or exponent).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Code {
    Add(u32, u32, u32),
    Sub(u32, u32, u32),
    Mul(u32, u32, u32),
    Div(u32, u32, u32),
    /// `c + a`.
    AddC(u32, u32, f64),
    /// `a − c`.
    SubC(u32, u32, f64),
    /// `c − a`.
    CSub(u32, u32, f64),
    /// `a · c`.
    Scale(u32, u32, f64),
    /// `a / c`.
    DivC(u32, u32, f64),
    /// `c / a`.
    CDiv(u32, u32, f64),
    Neg(u32, u32),
    Sqrt(u32, u32),
    Sin(u32, u32),
    Cos(u32, u32),
    Powi(u32, u32, i32),
    /// A constant (an instruction whose operands were all constants).
    Const(u32, f64),
}

/// Where an output comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Source {
    Reg(u32),
    Const(f64),
}

/// A validated, compact form of a [`Tape`], run with [`Program::run`] over any
/// [`TapeArithmetic`]. Running allocates nothing and cannot fail once the buffer sizes match.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    n_inputs: usize,
    n_registers: usize,
    code: Vec<Code>,
    outputs: Vec<Source>,
}

/// A resolved operand during validation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Arg {
    Reg(u32),
    Const(f64),
}

impl Program {
    /// Validate `tape` (see the module documentation) and build its program.
    pub fn new(tape: &Tape) -> Result<Self, TapeError> {
        let n_in = tape.inputs.len();
        let n_temps = tape.n_temps;
        let n_registers = n_in + n_temps;
        let Ok(base) = u32::try_from(n_in) else {
            return Err(TapeError::TooLarge {
                registers: n_registers,
            });
        };
        if u32::try_from(n_registers).is_err() {
            return Err(TapeError::TooLarge {
                registers: n_registers,
            });
        }
        let mut written = vec![false; n_temps];
        let resolve = |o: Operand, site: Site, written: &[bool]| -> Result<Arg, TapeError> {
            match o {
                Operand::Input(i) if (i as usize) < n_in => Ok(Arg::Reg(i)),
                Operand::Input(i) => Err(TapeError::InputOutOfRange {
                    site,
                    index: i,
                    inputs: n_in,
                }),
                Operand::Temp(t) => match written.get(t as usize) {
                    Some(true) => Ok(Arg::Reg(base + t)),
                    Some(false) => Err(TapeError::Unwritten { site, index: t }),
                    None => Err(TapeError::RegisterOutOfRange {
                        site,
                        index: t,
                        temps: n_temps,
                    }),
                },
                Operand::Const(c) if c.is_finite() => Ok(Arg::Const(c)),
                Operand::Const(c) => Err(TapeError::NonFiniteConstant { site, value: c }),
            }
        };
        let mut code = Vec::with_capacity(tape.instrs.len());
        for (k, ins) in tape.instrs.iter().enumerate() {
            let site = Site::Instr(k);
            let a = resolve(ins.a, site, &written)?;
            let b = match (ins.op.is_binary(), ins.b) {
                (true, Some(b)) => Some(resolve(b, site, &written)?),
                (true, None) => {
                    return Err(TapeError::MissingOperand {
                        site,
                        op: ins.op.name(),
                    })
                }
                (false, Some(_)) => {
                    return Err(TapeError::ExtraOperand {
                        site,
                        op: ins.op.name(),
                    })
                }
                (false, None) => None,
            };
            let Some(slot) = written.get_mut(ins.dst as usize) else {
                return Err(TapeError::RegisterOutOfRange {
                    site,
                    index: ins.dst,
                    temps: n_temps,
                });
            };
            *slot = true;
            code.push(lower(ins.op, base + ins.dst, a, b));
        }
        let outputs = tape
            .outputs
            .iter()
            .enumerate()
            .map(|(k, &o)| {
                resolve(o, Site::Output(k), &written).map(|a| match a {
                    Arg::Reg(r) => Source::Reg(r),
                    Arg::Const(c) => Source::Const(c),
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            n_inputs: n_in,
            n_registers,
            code,
            outputs,
        })
    }

    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.n_inputs
    }

    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.outputs.len()
    }

    /// Length of the register buffer [`Program::run`] needs (inputs plus temporaries).
    pub fn n_registers(&self) -> usize {
        self.n_registers
    }

    /// Number of instructions.
    pub fn len(&self) -> usize {
        self.code.len()
    }

    /// Whether the program has no instructions (its outputs are inputs or constants).
    pub fn is_empty(&self) -> bool {
        self.code.is_empty()
    }

    /// Run on `inputs` (exactly [`Program::n_inputs`] values) with `registers` as scratch (at
    /// least [`Program::n_registers`] long), writing the first `outputs.len()` outputs (at most
    /// [`Program::n_outputs`]). Allocates nothing.
    pub fn run<A: TapeArithmetic>(
        &self,
        inputs: &[A::Value],
        registers: &mut [A::Value],
        outputs: &mut [A::Value],
    ) -> Result<(), TapeError> {
        if inputs.len() != self.n_inputs {
            return Err(TapeError::Inputs {
                expected: self.n_inputs,
                got: inputs.len(),
            });
        }
        if registers.len() < self.n_registers {
            return Err(TapeError::Registers {
                needed: self.n_registers,
                got: registers.len(),
            });
        }
        registers[..self.n_inputs].copy_from_slice(inputs);
        self.run_in_place::<A>(registers, outputs)
    }

    /// [`Program::run`] with the inputs already in `registers[..n_inputs]`.
    pub fn run_in_place<A: TapeArithmetic>(
        &self,
        registers: &mut [A::Value],
        outputs: &mut [A::Value],
    ) -> Result<(), TapeError> {
        let Some(r) = registers.get_mut(..self.n_registers) else {
            return Err(TapeError::Registers {
                needed: self.n_registers,
                got: registers.len(),
            });
        };
        // Every register number in the code was checked against `n_registers` when the program
        // was built, so the indexing cannot go out of bounds.
        exec::<A>(&self.code, r);
        for (o, s) in outputs.iter_mut().zip(&self.outputs) {
            *o = match *s {
                Source::Reg(i) => r[i as usize],
                Source::Const(k) => A::constant(k),
            };
        }
        Ok(())
    }
}

/// Run `code` on the register file `r` over the arithmetic `A` (the generic interpreter loop;
/// every register number must be below `r.len()`).
#[inline]
pub(super) fn exec<A: TapeArithmetic>(code: &[Code], r: &mut [A::Value]) {
    for c in code {
        match *c {
            Code::Add(d, a, b) => r[d as usize] = A::add(r[a as usize], r[b as usize]),
            Code::Sub(d, a, b) => r[d as usize] = A::sub(r[a as usize], r[b as usize]),
            Code::Mul(d, a, b) => r[d as usize] = A::mul(r[a as usize], r[b as usize]),
            Code::Div(d, a, b) => r[d as usize] = A::div(r[a as usize], r[b as usize]),
            Code::AddC(d, a, k) => r[d as usize] = A::add(A::constant(k), r[a as usize]),
            Code::SubC(d, a, k) => r[d as usize] = A::sub(r[a as usize], A::constant(k)),
            Code::CSub(d, a, k) => r[d as usize] = A::sub(A::constant(k), r[a as usize]),
            Code::Scale(d, a, k) => r[d as usize] = A::scale(r[a as usize], k),
            Code::DivC(d, a, k) => r[d as usize] = A::div(r[a as usize], A::constant(k)),
            Code::CDiv(d, a, k) => r[d as usize] = A::div(A::constant(k), r[a as usize]),
            Code::Neg(d, a) => r[d as usize] = A::neg(r[a as usize]),
            Code::Sqrt(d, a) => r[d as usize] = A::sqrt(r[a as usize]),
            Code::Sin(d, a) => r[d as usize] = A::sin(r[a as usize]),
            Code::Cos(d, a) => r[d as usize] = A::cos(r[a as usize]),
            Code::Powi(d, a, n) => r[d as usize] = A::powi(r[a as usize], n),
            Code::Const(d, k) => r[d as usize] = A::constant(k),
        }
    }
}

/// One instruction with resolved operands; constants folded into the instruction.
pub(super) fn lower(op: Op, d: u32, a: Arg, b: Option<Arg>) -> Code {
    use Arg::{Const as K, Reg as R};
    match (op, a, b) {
        (Op::Add, R(a), Some(R(b))) => Code::Add(d, a, b),
        (Op::Add, K(k), Some(R(a))) | (Op::Add, R(a), Some(K(k))) => Code::AddC(d, a, k),
        (Op::Sub, R(a), Some(R(b))) => Code::Sub(d, a, b),
        (Op::Sub, R(a), Some(K(k))) => Code::SubC(d, a, k),
        (Op::Sub, K(k), Some(R(a))) => Code::CSub(d, a, k),
        (Op::Mul, R(a), Some(R(b))) => Code::Mul(d, a, b),
        (Op::Mul, K(k), Some(R(a))) | (Op::Mul, R(a), Some(K(k))) => Code::Scale(d, a, k),
        (Op::Div, R(a), Some(R(b))) => Code::Div(d, a, b),
        (Op::Div, R(a), Some(K(k))) => Code::DivC(d, a, k),
        (Op::Div, K(k), Some(R(a))) => Code::CDiv(d, a, k),
        (Op::Neg, R(a), _) => Code::Neg(d, a),
        (Op::Sqrt, R(a), _) => Code::Sqrt(d, a),
        (Op::Sin, R(a), _) => Code::Sin(d, a),
        (Op::Cos, R(a), _) => Code::Cos(d, a),
        (Op::Powi(n), R(a), _) => Code::Powi(d, a, n),
        // Only constants: fold in f64 (a constant has no derivative in any arithmetic).
        (op, K(x), b) => {
            let y = match b {
                Some(K(y)) => y,
                _ => 0.0,
            };
            Code::Const(d, fold(op, x, y))
        }
        // Unreachable for a validated instruction (binary ops always carry `b`), kept total.
        (_, R(_), _) => Code::Const(d, f64::NAN),
    }
}

pub(super) fn fold(op: Op, x: f64, y: f64) -> f64 {
    match op {
        Op::Add => x + y,
        Op::Sub => x - y,
        Op::Mul => x * y,
        Op::Div => x / y,
        Op::Neg => -x,
        Op::Sqrt => x.sqrt(),
        Op::Sin => x.sin(),
        Op::Cos => x.cos(),
        Op::Powi(n) => x.powi(n),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cas::{Ctx, Instr};

    /// `sin(x)·y + x/y − 3 + y²` and `2x`, lowered by the CAS.
    fn sample() -> Tape {
        let mut ctx = Ctx::new();
        let x = ctx.symbol("x");
        let y = ctx.symbol("y");
        let s = ctx.sin(x);
        let sy = ctx.mul(s, y);
        let yi = ctx.pow(y, -1).unwrap();
        let q = ctx.mul(x, yi);
        let three = ctx.int(-3);
        let y2 = ctx.pow(y, 2).unwrap();
        let e = ctx.sum(&[sy, q, three, y2]);
        let two = ctx.int(2);
        let tx = ctx.mul(two, x);
        Tape::lower(&ctx, &[x, y], &[e, tx]).unwrap()
    }

    fn first_binary(t: &Tape) -> usize {
        t.instrs.iter().position(|i| i.op.is_binary()).unwrap()
    }

    #[test]
    fn program_matches_the_formula() {
        let t = sample();
        let p = t.compile().unwrap();
        let (x, y) = (0.7_f64, -1.3_f64);
        let mut regs = vec![0.0; p.n_registers()];
        let mut out = [0.0; 2];
        p.run::<F64Arithmetic>(&[x, y], &mut regs, &mut out)
            .unwrap();
        let want = x.sin() * y + x / y - 3.0 + y * y;
        assert!((out[0] - want).abs() < 1e-14, "{} vs {want}", out[0]);
        assert_eq!(out[1], 2.0 * x);
        let mut via_tape = [0.0; 2];
        t.eval(&[x, y], &mut via_tape, &mut Vec::new());
        assert_eq!(out, via_tape);
    }

    #[test]
    fn a_missing_operand_is_an_error_not_zero() {
        let mut t = sample();
        let k = first_binary(&t);
        t.instrs[k].b = None;
        let err = t.compile().unwrap_err();
        assert!(
            matches!(err, TapeError::MissingOperand { site: Site::Instr(i), .. } if i == k),
            "{err:?}"
        );
        let mut out = [0.0; 2];
        assert_eq!(
            t.try_eval(&[0.7, -1.3], &mut out, &mut Vec::new()),
            Err(err)
        );
        t.eval(&[0.7, -1.3], &mut out, &mut Vec::new());
        assert!(out.iter().all(|v| v.is_nan()), "{out:?}");
    }

    #[test]
    fn malformed_operands_are_typed_errors() {
        let base = sample();
        let mut t = base.clone();
        t.instrs[0].a = Operand::Input(7);
        assert!(matches!(
            t.compile(),
            Err(TapeError::InputOutOfRange {
                index: 7,
                inputs: 2,
                ..
            })
        ));
        let mut t = base.clone();
        let last = t.instrs.len() - 1;
        t.instrs[0].a = Operand::Temp(t.instrs[last].dst);
        let reg = t.instrs[last].dst;
        // The first instruction cannot read a register no instruction has written yet.
        assert!(matches!(t.compile(), Err(TapeError::Unwritten { index, .. }) if index == reg));
        let mut t = base.clone();
        t.instrs[0].a = Operand::Temp(999);
        assert!(matches!(
            t.compile(),
            Err(TapeError::RegisterOutOfRange { index: 999, .. })
        ));
        let mut t = base.clone();
        t.instrs[0].dst = 999;
        assert!(matches!(
            t.compile(),
            Err(TapeError::RegisterOutOfRange { index: 999, .. })
        ));
        let mut t = base.clone();
        t.outputs[0] = Operand::Temp(999);
        assert!(matches!(
            t.compile(),
            Err(TapeError::RegisterOutOfRange {
                site: Site::Output(0),
                ..
            })
        ));
        let mut t = base.clone();
        let k = first_binary(&t);
        t.instrs[k].a = Operand::Const(f64::INFINITY);
        assert!(matches!(
            t.compile(),
            Err(TapeError::NonFiniteConstant { .. })
        ));
        let mut t = base;
        t.instrs.push(Instr {
            op: Op::Neg,
            dst: 0,
            a: Operand::Input(0),
            b: Some(Operand::Input(1)),
        });
        assert!(matches!(t.compile(), Err(TapeError::ExtraOperand { .. })));
    }

    #[test]
    fn wrong_buffers_are_errors() {
        let p = sample().compile().unwrap();
        let mut regs = vec![0.0; p.n_registers()];
        let mut out = [0.0; 2];
        assert_eq!(
            p.run::<F64Arithmetic>(&[1.0], &mut regs, &mut out),
            Err(TapeError::Inputs {
                expected: 2,
                got: 1
            })
        );
        let mut short = vec![0.0; p.n_registers() - 1];
        assert!(matches!(
            p.run::<F64Arithmetic>(&[1.0, 2.0], &mut short, &mut out),
            Err(TapeError::Registers { .. })
        ));
    }
}
