//! The `f64` form of a linked program (module docs of `linked`): its encoding into stretches of
//! `d = x · m + y` with the other operations between them, and the one branch-free loop that runs
//! it, in `f64` over the fixed register file or in any [`TapeArithmetic`].

use super::schedule::schedule;
use super::segment;
use crate::cas::program::TapeArithmetic;
use core::ops::IndexMut;

/// Operations handed to [`Encoder::put`].
pub(super) const ADD: u8 = 0;
pub(super) const SUB: u8 = 1;
pub(super) const MUL: u8 = 2;
pub(super) const NEG: u8 = 3;
pub(super) const COPY: u8 = 4;
pub(super) const DIV: u8 = 5;
pub(super) const SQRT: u8 = 6;
pub(super) const SIN: u8 = 7;
pub(super) const COS: u8 = 8;

/// One instruction of the `f64` form: `d = x · m + y`, exactly the tape's operation:
/// `a + b` is `a · 1 + b`, `a − b` is `b · (−1) + a`, `a · b` is `a · b + (−0)`, `−a` is
/// `a · (−1) + (−0)` (each an identity in IEEE arithmetic, signed zeros included).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Fast {
    pub(super) x: u16,
    pub(super) m: u16,
    pub(super) y: u16,
    pub(super) d: u16,
}

impl Fast {
    /// The run-time form: two 32-bit words, `x | m << 16` and `y | d << 16`. The interpreter
    /// loads each word once and takes the register numbers apart with shifts; reading the four
    /// 16-bit fields one by one costs four loads, and the loads are what limits the loop.
    fn packed(self) -> [u32; 2] {
        [
            u32::from(self.x) | u32::from(self.m) << 16,
            u32::from(self.y) | u32::from(self.d) << 16,
        ]
    }
}

/// An operation outside the `x · m + y` form, run between two stretches of [`Fast`] code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Special {
    op: u8,
    a: u16,
    b: u16,
    d: u16,
}

/// A stretch of [`Fast`] instructions ending at `end`, then at most one [`Special`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Run {
    end: u32,
    special: Option<Special>,
}

/// The `f64` form of a program: segment `k` is `runs[run_marks[k − 1]..run_marks[k]]`.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct FastCode {
    /// [`Fast::packed`] instructions.
    pub(super) code: Vec<[u32; 2]>,
    pub(super) runs: Vec<Run>,
    pub(super) run_marks: Vec<usize>,
}

/// Encodes instructions into the `f64` form.
pub(super) struct Encoder {
    one: usize,
    minus_one: usize,
    minus_zero: usize,
    fast: Vec<Fast>,
    runs: Vec<Run>,
    run_marks: Vec<usize>,
    fits: bool,
}

impl Encoder {
    /// An empty program whose constants 1, −1 and −0 live in those registers.
    pub(super) fn new(one: usize, minus_one: usize, minus_zero: usize) -> Self {
        Self {
            one,
            minus_one,
            minus_zero,
            fast: Vec::new(),
            runs: Vec::new(),
            run_marks: Vec::new(),
            fits: true,
        }
    }

    pub(super) fn put(&mut self, a: usize, b: usize, d: usize, op: u8) {
        let (x, m, y) = match op {
            ADD => (a, self.one, b),
            SUB => (b, self.minus_one, a),
            MUL => (a, b, self.minus_zero),
            NEG => (a, self.minus_one, self.minus_zero),
            COPY => (a, self.one, self.minus_zero),
            _ => {
                let special = match (u16::try_from(a), u16::try_from(b), u16::try_from(d)) {
                    (Ok(a), Ok(b), Ok(d)) => Some(Special { op, a, b, d }),
                    _ => {
                        self.fits = false;
                        None
                    }
                };
                self.end_run(special);
                return;
            }
        };
        self.fma(x, m, y, d);
    }

    /// `d = x · m + y`.
    pub(super) fn fma(&mut self, x: usize, m: usize, y: usize, d: usize) {
        match (
            u16::try_from(x),
            u16::try_from(m),
            u16::try_from(y),
            u16::try_from(d),
        ) {
            (Ok(x), Ok(m), Ok(y), Ok(d)) => self.fast.push(Fast { x, m, y, d }),
            _ => self.fits = false,
        }
    }

    /// Close the current stretch (possibly empty) with `special`.
    fn end_run(&mut self, special: Option<Special>) {
        let start = self.runs.last().map_or(0, |r| r.end as usize);
        schedule(&mut self.fast[start..]);
        let end = self.fast.len() as u32;
        if special.is_none()
            && self
                .runs
                .last()
                .is_some_and(|r| r.end == end && r.special.is_none())
        {
            return;
        }
        self.runs.push(Run { end, special });
    }

    /// End the current segment.
    pub(super) fn mark(&mut self) {
        self.end_run(None);
        self.run_marks.push(self.runs.len());
    }

    /// The encoded program, if every register number fits and the program's `n_registers` fit
    /// in [`super::F64_REGISTERS`].
    pub(super) fn finish(self, n_registers: usize) -> Option<FastCode> {
        (self.fits && n_registers <= super::F64_REGISTERS).then(|| FastCode {
            code: self.fast.iter().map(|c| c.packed()).collect(),
            runs: self.runs,
            run_marks: self.run_marks,
        })
    }
}

impl FastCode {
    /// Run segment `k` in the arithmetic `A` over the register file `r`: stretches of
    /// `d = x · m + y`, each followed by at most one other operation, with no branch per
    /// instruction. Over `[f64; F64_REGISTERS]` (the `f64` interpreter) every `u16` register
    /// number is in range by type, so no index is checked at run time; over a slice checked to
    /// hold the program ([`super::Linked::n_registers`]) the checks never fail.
    pub(super) fn run<A, F>(&self, k: usize, r: &mut F)
    where
        A: TapeArithmetic,
        F: IndexMut<usize, Output = A::Value> + ?Sized,
    {
        let mut at = self.start_of(k);
        for run in segment(&self.runs, &self.run_marks, k) {
            let end = run.end as usize;
            for &[xm, yd] in self.code.get(at..end).unwrap_or(&[]) {
                let (x, m) = (usize::from(xm as u16), usize::from((xm >> 16) as u16));
                let (y, d) = (usize::from(yd as u16), usize::from((yd >> 16) as u16));
                r[d] = A::add(A::mul(r[x], r[m]), r[y]);
            }
            at = end;
            if let Some(s) = run.special {
                let (a, b) = (r[usize::from(s.a)], r[usize::from(s.b)]);
                r[usize::from(s.d)] = match s.op {
                    DIV => A::div(a, b),
                    SQRT => A::sqrt(a),
                    SIN => A::sin(a),
                    _ => A::cos(a),
                };
            }
        }
    }

    /// Where the stretch of segment `k` starts: where the previous segment's last run ended.
    fn start_of(&self, k: usize) -> usize {
        if k == 0 {
            return 0;
        }
        self.run_marks
            .get(k - 1)
            .and_then(|&m| m.checked_sub(1))
            .and_then(|i| self.runs.get(i))
            .map_or(0, |r| r.end as usize)
    }

    /// Number of instructions, the operations between the stretches included.
    pub(super) fn len(&self) -> usize {
        self.code.len() + self.runs.iter().filter(|r| r.special.is_some()).count()
    }
}

/// Emit `d = aⁿ` as products in the order of binary powering (`__powidf2`: the result starts at
/// the lowest set bit's power, multiplied by each higher one; the power squares each step), the
/// last one written to `d`, intermediate values to scratch registers from `scratch0` on. A
/// negative `n` is `1 / a⁻ⁿ`, `n = 0` is 1. Returns the number of scratch registers used.
pub(super) fn unroll_powi(n: i32, a: usize, d: usize, scratch0: usize, enc: &mut Encoder) -> usize {
    let mut m = n.unsigned_abs();
    if m == 0 {
        enc.put(enc.one, enc.one, d, COPY);
        return 0;
    }
    // Products as (lhs, rhs) over value numbers: 0 is `a`, k ≥ 1 the k-th product.
    let mut prods: Vec<(usize, usize)> = Vec::new();
    let mut cur = 0usize;
    let mut res: Option<usize> = None;
    loop {
        if m & 1 == 1 {
            res = Some(match res {
                None => cur,
                Some(r) => {
                    prods.push((r, cur));
                    prods.len()
                }
            });
        }
        m >>= 1;
        if m == 0 {
            break;
        }
        prods.push((cur, cur));
        cur = prods.len();
    }
    let res = res.unwrap_or(0);
    let last = prods.len();
    let reg = |v: usize| if v == 0 { a } else { scratch0 + v - 1 };
    let positive = n > 0;
    for (k, &(x, y)) in prods.iter().enumerate() {
        let v = k + 1;
        let to = if v == last && res == last && positive {
            d
        } else {
            reg(v)
        };
        enc.put(reg(x), reg(y), to, MUL);
    }
    if positive {
        if res != last || res == 0 {
            // The result is `a` itself (n = 1), or not the last product: copy it.
            enc.put(reg(res), reg(res), d, COPY);
        }
    } else {
        enc.put(enc.one, reg(res), d, DIV);
    }
    prods.len()
}
