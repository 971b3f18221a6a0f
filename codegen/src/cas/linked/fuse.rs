//! The fusion of a product read once by a sum into one `x · m + y` instruction of the `f64`
//! form.

use super::{Linker, Loc, Src};
use crate::cas::tape::Op;
use std::collections::HashMap;

/// What [`Linker::fuse`] decided for one instruction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Fusion {
    Keep,
    Dropped,
    Fma(Src, Src, Src),
}

impl Linker {
    /// Products consumed once by a sum, `c ± a·b`, become one `x · m + y` instruction of the
    /// `f64` form (the same two roundings, in the same order): for each instruction, whether it
    /// stays, is dropped (a product folded into its consumer) or becomes such a fused
    /// instruction. Interns the negated constants it needs.
    pub(super) fn fuse(&mut self) -> Vec<Fusion> {
        let n = self.code.len();
        let mut out = vec![Fusion::Keep; n];
        // The instruction that last wrote each location, the definition each operand read, and
        // how often each definition is read.
        let mut def: HashMap<Loc, usize> = HashMap::new();
        let mut reads = vec![0usize; n];
        let mut operand_defs: Vec<[Option<usize>; 2]> = Vec::with_capacity(n);
        let mut segment_of = Vec::with_capacity(n);
        let mut seg = 0;
        for (k, ins) in self.code.iter().enumerate() {
            while self.marks.get(seg).is_some_and(|&m| m <= k) {
                seg += 1;
            }
            segment_of.push(seg);
            let mut defs = [None, None];
            for (slot, s) in defs.iter_mut().zip(std::iter::once(ins.a).chain(ins.b)) {
                if let Src::At(l) = s {
                    *slot = def.get(&l).copied();
                    if let Some(i) = *slot {
                        reads[i] += 1;
                    }
                }
            }
            operand_defs.push(defs);
            def.insert(ins.d, k);
        }
        // For each operand, the next instruction after this one that overwrites it.
        let mut next_write: Vec<[Option<usize>; 2]> = vec![[None, None]; n];
        let mut seen: HashMap<Loc, usize> = HashMap::new();
        for (k, ins) in self.code.iter().enumerate().rev() {
            for (slot, s) in next_write[k]
                .iter_mut()
                .zip(std::iter::once(ins.a).chain(ins.b))
            {
                if let Src::At(l) = s {
                    *slot = seen.get(&l).copied();
                }
            }
            seen.insert(ins.d, k);
        }
        for j in 0..n {
            let cons = self.code[j];
            if !matches!(cons.op, Op::Add | Op::Sub) {
                continue;
            }
            let Some(b) = cons.b else { continue };
            // Which operand is a fusable product: defined by a `Mul` into a temporary, read
            // only here, in the same segment, its operands unchanged since.
            let candidate = |side: usize| -> Option<usize> {
                let i = operand_defs[j][side]?;
                let prod = self.code[i];
                let ok = prod.op == Op::Mul
                    && matches!(prod.d, Loc::Temp(_))
                    && reads[i] == 1
                    && out[i] == Fusion::Keep
                    && segment_of[i] == segment_of[j]
                    && operand_defs[j][1 - side] != Some(i);
                // No write to the product's operands between it and its consumer. A product
                // written over its own operand (`t = k · t`, the temporary reused in place) is
                // fine: dropped from the `f64` form, it leaves the operand's value there, and
                // the only reader of its own value is the consumer.
                let unchanged = || {
                    next_write[i]
                        .iter()
                        .zip(std::iter::once(prod.a).chain(prod.b))
                        .all(|(&w, s)| match s {
                            Src::At(_) => w.is_none_or(|w| w >= j),
                            Src::K(_) => true,
                        })
                };
                (ok && unchanged()).then_some(i)
            };
            let (x, m, y, i) = match cons.op {
                Op::Add => {
                    if let Some(i) = candidate(1) {
                        let p = self.code[i];
                        (p.a, p.b.unwrap_or(p.a), cons.a, i)
                    } else if let Some(i) = candidate(0) {
                        let p = self.code[i];
                        (p.a, p.b.unwrap_or(p.a), b, i)
                    } else {
                        continue;
                    }
                }
                // c − a·k = a·(−k) + c.
                _ => match candidate(1) {
                    Some(i) => {
                        let p = self.code[i];
                        match (p.a, p.b) {
                            (Src::K(k), Some(other)) | (other, Some(Src::K(k))) => {
                                self.intern(-k);
                                (other, Src::K(-k), cons.a, i)
                            }
                            _ => continue,
                        }
                    }
                    // a·b − k = a·b + (−k).
                    None => match (candidate(0), b) {
                        (Some(i), Src::K(k)) => {
                            self.intern(-k);
                            let p = self.code[i];
                            (p.a, p.b.unwrap_or(p.a), Src::K(-k), i)
                        }
                        _ => continue,
                    },
                },
            };
            out[i] = Fusion::Dropped;
            out[j] = Fusion::Fma(x, m, y);
        }
        out
    }
}
