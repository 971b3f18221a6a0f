//! Several tapes linked into one register file, run either by the generic interpreter over any
//! [`TapeArithmetic`] or, in `f64`, by a branch-free one.
//!
//! A [`Linker`] appends validated tapes one after the other. A tape's inputs are registers that
//! earlier tapes (or the caller) wrote; its outputs land in registers of their own that later
//! tapes read directly: the last instruction that defines an output writes straight into its
//! register (no copies), an output that is a constant or an input is that register. Temporaries
//! share one region that every tape reuses. The result, a [`Linked`] program, is cut into
//! *segments* (see [`Linker::mark`]) so that a caller can check values between them.
//!
//! The register file is `[constants | long-lived registers | temporaries | scratch]`. Constants
//! live in registers so that the `f64` interpreter ([`Linked::run_segment_f64`]) has a single
//! instruction form, `d = x · m + y`, and no dispatch at all: `a + b` is `a · 1 + b`, `a − b`
//! is `b · (−1) + a`, `a · b` is `a · b + (−0)`, `−a` is `a · (−1) + (−0)` — each an identity
//! in IEEE arithmetic, signed zeros included — and a product read once by a sum, `c + a · b`,
//! is one instruction with the same two roundings. Division, square root, sine and cosine sit
//! between stretches of that form; integer powers are unrolled into the products `f64::powi`
//! computes (binary powering, the order of compiler-rt's `__powidf2` and of LLVM's expansion of
//! a constant exponent). Within a stretch the instructions are reordered so that dependent ones
//! are apart and the processor overlaps independent work (the interpreter's cost is the latency
//! of each value through memory, not the arithmetic). So `f64` results are bit for bit those of
//! the generic interpreter. Register numbers are 16-bit and the register file a fixed array of
//! [`F64_REGISTERS`], so indexing needs no bounds check; a larger program has no `f64` form and
//! runs generically.

use super::program::{
    exec, fold, lower, Arg, Code, F64Arithmetic, Program, TapeArithmetic, TapeError,
};
use super::tape::{Op, Operand, Tape};
use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};

mod fast;
mod fuse;
mod schedule;
use fast::{unroll_powi, Encoder, FastCode, ADD, COS, DIV, MUL, NEG, SIN, SQRT, SUB};
use fuse::Fusion;

/// The size of the `f64` interpreter's register file ([`Linked::run_segment_f64`]).
pub const F64_REGISTERS: usize = 1 << 16;

/// Where a value lives while a program is built (numbered per region; laid out by
/// [`Linker::finish`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Loc {
    Const(u32),
    Fixed(u32),
    Temp(u32),
}

/// A register of a linked program that keeps its value once written: a constant, an input the
/// caller fills, or an output of an appended tape.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Reg(Loc);

/// An operand while building.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Src {
    At(Loc),
    K(f64),
}

/// One instruction while building.
#[derive(Clone, Copy, Debug)]
struct Ins {
    op: Op,
    d: Loc,
    a: Src,
    b: Option<Src>,
}

/// Builds a [`Linked`] program from tapes.
#[derive(Debug, Default)]
pub struct Linker {
    consts: Vec<f64>,
    const_ix: HashMap<u64, u32>,
    fixed: u32,
    temps: u32,
    code: Vec<Ins>,
    marks: Vec<usize>,
}

impl Linker {
    /// An empty program.
    pub fn new() -> Self {
        Self::default()
    }

    /// A fresh register for the caller to write before running (an input of the program).
    pub fn input(&mut self) -> Reg {
        Reg(self.fresh())
    }

    fn fresh(&mut self) -> Loc {
        self.fixed += 1;
        Loc::Fixed(self.fixed - 1)
    }

    fn intern(&mut self, c: f64) -> u32 {
        let next = self.consts.len() as u32;
        let ix = *self.const_ix.entry(c.to_bits()).or_insert(next);
        if ix == next {
            self.consts.push(c);
        }
        ix
    }

    /// The register holding the constant `c` (one per distinct bit pattern).
    pub fn constant(&mut self, c: f64) -> Reg {
        Reg(Loc::Const(self.intern(c)))
    }

    /// A register holding `−r`: the constant's negation, or a new register written by a
    /// negation at this point of the program.
    pub fn negated(&mut self, r: Reg) -> Reg {
        if let Loc::Const(i) = r.0 {
            let c = self.consts[i as usize];
            return self.constant(-c);
        }
        let d = self.fresh();
        self.code.push(Ins {
            op: Op::Neg,
            d,
            a: Src::At(r.0),
            b: None,
        });
        Reg(d)
    }

    /// Append `tape` reading its `i`-th input from `inputs[i]`; returns the register of each of
    /// its outputs, in order. The tape is validated first ([`Program::new`]); a malformed tape
    /// or a wrong number of inputs is an error and leaves the program unchanged.
    pub fn append(&mut self, tape: &Tape, inputs: &[Reg]) -> Result<Vec<Reg>, TapeError> {
        Program::new(tape)?;
        if inputs.len() != tape.inputs.len() {
            return Err(TapeError::Inputs {
                expected: tape.inputs.len(),
                got: inputs.len(),
            });
        }
        let n_temps = tape.n_temps;
        self.temps = self.temps.max(n_temps as u32);
        // The last write of each temporary, and which temporaries are outputs: an output's last
        // definition goes straight to a long-lived register.
        let mut last_write = vec![usize::MAX; n_temps];
        for (k, ins) in tape.instrs.iter().enumerate() {
            last_write[ins.dst as usize] = k;
        }
        let mut is_output = vec![false; n_temps];
        for o in &tape.outputs {
            if let Operand::Temp(t) = o {
                is_output[*t as usize] = true;
            }
        }
        let mut loc: Vec<Loc> = (0..n_temps as u32).map(Loc::Temp).collect();
        let src = |o: Operand, loc: &[Loc]| match o {
            Operand::Input(i) => Src::At(inputs[i as usize].0),
            Operand::Temp(t) => Src::At(loc[t as usize]),
            Operand::Const(c) => Src::K(c),
        };
        for (k, ins) in tape.instrs.iter().enumerate() {
            let a = src(ins.a, &loc);
            let b = ins.b.map(|b| src(b, &loc));
            let t = ins.dst as usize;
            if let (Src::K(x), None | Some(Src::K(_))) = (a, b) {
                // Only constants: fold in f64, as the generic interpreter does.
                let y = match b {
                    Some(Src::K(y)) => y,
                    _ => 0.0,
                };
                loc[t] = Loc::Const(self.intern(fold(ins.op, x, y)));
                continue;
            }
            let d = if is_output[t] && last_write[t] == k {
                self.fresh()
            } else {
                Loc::Temp(t as u32)
            };
            self.code.push(Ins {
                op: ins.op,
                d,
                a,
                b,
            });
            loc[t] = d;
        }
        Ok(tape
            .outputs
            .iter()
            .map(|&o| match o {
                Operand::Input(i) => inputs[i as usize],
                Operand::Temp(t) => Reg(loc[t as usize]),
                Operand::Const(c) => self.constant(c),
            })
            .collect())
    }

    /// End the current segment (everything appended since the previous mark) and return its
    /// number.
    pub fn mark(&mut self) -> usize {
        self.marks.push(self.code.len());
        self.marks.len() - 1
    }

    /// Lay the registers out and encode the program (instructions after the last mark belong
    /// to no segment and are dropped).
    pub fn finish(mut self) -> Linked {
        // Every constant operand gets a register (the f64 form reads them from there), and so
        // do the 1 of a negation and the −0 of a copy (x + (−0) = x exactly, signed zeros too).
        let one = self.intern(1.0);
        let minus_zero = self.intern(-0.0);
        self.intern(-1.0);
        let fused = self.fuse();
        for k in 0..self.code.len() {
            let ins = self.code[k];
            for s in std::iter::once(ins.a).chain(ins.b) {
                if let Src::K(c) = s {
                    self.intern(c);
                }
            }
        }
        let nc = self.consts.len();
        let nf = self.fixed as usize;
        let nt = self.temps as usize;
        let scratch0 = nc + nf + nt;
        let phys = |l: Loc| match l {
            Loc::Const(i) => i as usize,
            Loc::Fixed(i) => nc + i as usize,
            Loc::Temp(i) => nc + nf + i as usize,
        };
        let const_reg = |c: f64, ix: &HashMap<u64, u32>| ix.get(&c.to_bits()).map(|&i| i as usize);

        // Generic form: constants stay immediates.
        let arg = |s: Src| match s {
            Src::At(l) => Arg::Reg(phys(l) as u32),
            Src::K(c) => Arg::Const(c),
        };
        let mut code = Vec::with_capacity(self.code.len());
        let mut code_marks = Vec::with_capacity(self.marks.len());
        let mut at = 0;
        for &end in &self.marks {
            for ins in &self.code[at..end] {
                code.push(lower(
                    ins.op,
                    phys(ins.d) as u32,
                    arg(ins.a),
                    ins.b.map(arg),
                ));
            }
            code_marks.push(code.len());
            at = end;
        }

        // f64 form: constants in registers, powers unrolled into scratch registers.
        let minus_one = self.intern(-1.0);
        let mut enc = Encoder::new(one as usize, minus_one as usize, minus_zero as usize);
        let mut scratch = 0usize;
        let mut at = 0;
        for &end in &self.marks {
            for (k, ins) in self.code.iter().enumerate().take(end).skip(at) {
                let reg = |s: Src| match s {
                    Src::At(l) => phys(l),
                    Src::K(c) => const_reg(c, &self.const_ix).unwrap_or(one as usize),
                };
                match fused[k] {
                    Fusion::Dropped => continue,
                    Fusion::Fma(x, m, y) => {
                        enc.fma(reg(x), reg(m), reg(y), phys(ins.d));
                        continue;
                    }
                    Fusion::Keep => {}
                }
                let (d, a) = (phys(ins.d), reg(ins.a));
                let b = ins.b.map(reg).unwrap_or(a);
                match ins.op {
                    Op::Add => enc.put(a, b, d, ADD),
                    Op::Sub => enc.put(a, b, d, SUB),
                    Op::Mul => enc.put(a, b, d, MUL),
                    Op::Div => enc.put(a, b, d, DIV),
                    Op::Neg => enc.put(a, a, d, NEG),
                    Op::Sqrt => enc.put(a, a, d, SQRT),
                    Op::Sin => enc.put(a, a, d, SIN),
                    Op::Cos => enc.put(a, a, d, COS),
                    Op::Powi(n) => {
                        let used = unroll_powi(n, a, d, scratch0, &mut enc);
                        scratch = scratch.max(used);
                    }
                }
            }
            enc.mark();
            at = end;
        }
        let n_registers = scratch0 + scratch;
        let fast = enc.finish(n_registers);
        static NEXT_ID: AtomicU64 = AtomicU64::new(0);
        Linked {
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
            consts: self.consts,
            n_registers,
            code,
            code_marks,
            fast,
            n_const: nc,
            n_fixed: nf,
        }
    }
}

/// Several tapes linked into one program over one register file (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Linked {
    id: u64,
    consts: Vec<f64>,
    n_registers: usize,
    code: Vec<Code>,
    code_marks: Vec<usize>,
    fast: Option<FastCode>,
    n_const: usize,
    n_fixed: usize,
}

impl Linked {
    /// A number unique to this program (shared by its clones), for callers that keep register
    /// files with the constants already loaded ([`Linked::load_constants_f64`]).
    pub fn id(&self) -> u64 {
        self.id
    }

    /// Length of the register file the generic interpreter needs.
    pub fn n_registers(&self) -> usize {
        self.n_registers
    }

    /// Number of segments.
    pub fn segments(&self) -> usize {
        self.code_marks.len()
    }

    /// Number of instructions of segment `k` in the generic form (0 if there is no such
    /// segment).
    pub fn segment_len(&self, k: usize) -> usize {
        segment(&self.code, &self.code_marks, k).len()
    }

    /// Number of instructions of the `f64` form ([`Linked::run_segment_f64`]), all segments,
    /// the operations between its stretches included; `None` without that form.
    pub fn f64_len(&self) -> Option<usize> {
        self.fast.as_ref().map(FastCode::len)
    }

    /// Number of distinct constants.
    pub fn n_constants(&self) -> usize {
        self.n_const
    }

    /// Where `r` lives in the register file.
    pub fn index(&self, r: Reg) -> usize {
        match r.0 {
            Loc::Const(i) => i as usize,
            Loc::Fixed(i) => self.n_const + i as usize,
            Loc::Temp(i) => self.n_const + self.n_fixed + i as usize,
        }
    }

    /// Whether the `f64` form exists (every register number fits in [`F64_REGISTERS`]).
    pub fn has_f64_form(&self) -> bool {
        self.fast.is_some()
    }

    /// Write the constants into `registers` (at least [`Linked::n_registers`] long).
    pub fn load_constants<A: TapeArithmetic>(
        &self,
        registers: &mut [A::Value],
    ) -> Result<(), TapeError> {
        let r = self.registers_mut(registers)?;
        for (x, &c) in r.iter_mut().zip(&self.consts) {
            *x = A::constant(c);
        }
        Ok(())
    }

    /// Run segment `k` with the generic interpreter. The constants must be loaded and the
    /// inputs written; a segment number beyond [`Linked::segments`] runs nothing.
    pub fn run_segment<A: TapeArithmetic>(
        &self,
        k: usize,
        registers: &mut [A::Value],
    ) -> Result<(), TapeError> {
        let r = self.registers_mut(registers)?;
        exec::<A>(segment(&self.code, &self.code_marks, k), r);
        Ok(())
    }

    /// Write the constants into an `f64` register file of [`F64_REGISTERS`].
    pub fn load_constants_f64(&self, registers: &mut [f64; F64_REGISTERS]) {
        registers[..self.n_const].copy_from_slice(&self.consts);
    }

    /// Run segment `k` with the branch-free `f64` interpreter; an error if the program has no
    /// `f64` form ([`Linked::has_f64_form`]). Bit for bit the result of
    /// [`Linked::run_segment`] with [`super::F64Arithmetic`].
    pub fn run_segment_f64(
        &self,
        k: usize,
        registers: &mut [f64; F64_REGISTERS],
    ) -> Result<(), TapeError> {
        let Some(fast) = &self.fast else {
            return Err(TapeError::TooLarge {
                registers: self.n_registers,
            });
        };
        fast.run::<F64Arithmetic, _>(k, registers);
        Ok(())
    }

    /// Run segment `k` of the `f64` form in any arithmetic: the same stretches of
    /// `d = x · m + y`, each a product and a sum in `A`, with no branch per instruction. For
    /// dual numbers this costs a product's lanes on every sum, and saves the generic loop's
    /// dispatch, which mispredicts on most instructions. The values are those of
    /// [`Linked::run_segment`] (bit for bit for `f64`); derivative lanes agree to rounding:
    /// integer powers are unrolled into products, and a derivative of `−0` may come out `+0`.
    /// The constants must be loaded and the inputs written; without the `f64` form it runs the
    /// generic interpreter.
    pub fn run_segment_unrolled<A: TapeArithmetic>(
        &self,
        k: usize,
        registers: &mut [A::Value],
    ) -> Result<(), TapeError> {
        let Some(fast) = &self.fast else {
            return self.run_segment::<A>(k, registers);
        };
        fast.run::<A, _>(k, self.registers_mut(registers)?);
        Ok(())
    }

    fn registers_mut<'r, V>(&self, registers: &'r mut [V]) -> Result<&'r mut [V], TapeError> {
        let got = registers.len();
        registers
            .get_mut(..self.n_registers)
            .ok_or(TapeError::Registers {
                needed: self.n_registers,
                got,
            })
    }
}

fn segment<'c, T>(code: &'c [T], marks: &[usize], k: usize) -> &'c [T] {
    let start = if k == 0 {
        0
    } else {
        marks.get(k - 1).copied().unwrap_or(code.len())
    };
    let end = marks.get(k).copied().unwrap_or(start);
    code.get(start..end).unwrap_or(&[])
}

#[cfg(test)]
mod tests;
