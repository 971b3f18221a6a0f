//! A stage: one tape plus where its inputs come from and where its outputs go.

use super::layout::{Dest, Field, Slot};
use crate::cas::{Tape, TapeStats};
use std::collections::BTreeMap;

/// One derived quantity as a straight-line program wired to fields.
#[derive(Debug)]
pub struct Stage {
    /// Name of the derived quantity (`"metric_d2"`, `"christoffel"`, …); also the emitted
    /// function name.
    pub name: &'static str,
    /// The program.
    pub tape: Tape,
    /// Tape input `i` reads `inputs[i]`.
    pub inputs: Vec<Slot>,
    /// Tape output `o` is written to every destination in `outputs[o]`.
    pub outputs: Vec<Vec<Dest>>,
    /// Slots this stage sets to exactly zero (structural zeros, not computed).
    pub zeros: Vec<Slot>,
}

impl Stage {
    /// Instruction statistics, counting negated output copies as `Neg` instructions.
    pub fn stats(&self) -> TapeStats {
        let mut s = self.tape.stats();
        let negs = self.outputs.iter().flatten().filter(|d| d.negate).count();
        if negs > 0 {
            s.instructions += negs;
            *s.by_kind.entry("neg".to_string()).or_insert(0) += negs;
        }
        s
    }

    /// Fields read by this stage, sorted.
    pub fn read_fields(&self) -> Vec<Field> {
        let mut v: Vec<Field> = self.inputs.iter().map(|s| s.field).collect();
        v.sort();
        v.dedup();
        v
    }

    /// Fields written by this stage, sorted.
    pub fn written_fields(&self) -> Vec<Field> {
        let mut v: Vec<Field> = self
            .outputs
            .iter()
            .flatten()
            .map(|d| d.slot.field)
            .chain(self.zeros.iter().map(|s| s.field))
            .collect();
        v.sort();
        v.dedup();
        v
    }

    /// Run the stage with the tape interpreter on `store` (one flat vector per field).
    pub fn interpret(&self, n: usize, store: &mut Store, scratch: &mut Vec<f64>) {
        let inputs: Vec<f64> = self.inputs.iter().map(|s| store.get(n, s)).collect();
        let mut outputs = vec![0.0; self.tape.outputs.len()];
        self.tape.eval(&inputs, &mut outputs, scratch);
        for (value, dests) in outputs.iter().zip(&self.outputs) {
            for d in dests {
                store.set(n, &d.slot, if d.negate { -value } else { *value });
            }
        }
        for z in &self.zeros {
            store.set(n, z, 0.0);
        }
    }
}

/// Flat storage for every field, used by the interpreter.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Store {
    fields: BTreeMap<Field, Vec<f64>>,
}

impl Store {
    /// Zero-filled storage for every field of an `n`-dimensional system.
    pub fn new(n: usize) -> Self {
        Self {
            fields: Field::ALL
                .iter()
                .map(|&f| (f, vec![0.0; f.len(n)]))
                .collect(),
        }
    }

    /// The flat (row-major) values of a field.
    pub fn field(&self, f: Field) -> &[f64] {
        self.fields.get(&f).map(Vec::as_slice).unwrap_or(&[])
    }

    /// Mutable flat values of a field.
    pub fn field_mut(&mut self, f: Field) -> &mut [f64] {
        self.fields
            .get_mut(&f)
            .map(Vec::as_mut_slice)
            .unwrap_or(&mut [])
    }

    /// One value.
    pub fn get(&self, n: usize, s: &Slot) -> f64 {
        self.field(s.field)
            .get(s.flat(n))
            .copied()
            .unwrap_or(f64::NAN)
    }

    /// Set one value (out-of-range slots are ignored).
    pub fn set(&mut self, n: usize, s: &Slot, v: f64) {
        if let Some(x) = self.field_mut(s.field).get_mut(s.flat(n)) {
            *x = v;
        }
    }
}
