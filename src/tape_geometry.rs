//! A run-time [`Geometry`] built from the code generator's tapes, for `--spec FILE`.
//!
//! The generated crate covers the bundled swimmers with emitted straight-line Rust; a spec file
//! given on the command line is derived at run time instead. This module runs the derivation's
//! stages exactly as the emitted `eval` does, by the one evaluation contract
//! ([`gaitspline_vocab::contract`]: the stages of [`Level::stages`] — the shape tape (`r ↦ g`,
//! `(g, ∂g)` or `(g, ∂g, ∂²g)` by level), then the inverse with its pivots, Γ, R and h*, ∇h* —
//! with its checks after each) — through codegen's linked interpreter ([`Linked`]),
//! generically over [`Scalar`] so that dual numbers flow through them as through emitted code.
//!
//! Everything that can be decided once is decided in [`TapeGeometry::new`]: each tape is
//! validated (a malformed tape is a [`TapeGeometryError`], never a silent zero) and linked into
//! one program over one register file, where every stage reads the registers its predecessors
//! wrote (no copies between stages), and each level becomes a list of program segments with the
//! emitted code's checks between them and a list of the registers each [`GeometryJet`] entry is
//! read from. In `f64` the program runs on codegen's branch-free interpreter, whose values are
//! bit for bit those of the generic one; dual numbers run the same branch-free form in their
//! own arithmetic (`Linked::run_segment_unrolled`: the same values, lanes equal to rounding),
//! which is 1.5–3.3× faster for them than the generic loop's dispatch.
//!
//! Evaluation does not allocate once warmed up: each thread keeps its register files (one per
//! scalar type, and the fixed-size `f64` one) and reuses them.

use gaitspline_codegen::cas::{Linked, Linker, Reg, TapeArithmetic, TapeError, F64_REGISTERS};
use gaitspline_codegen::geometry::{
    checked_fields, DerivedGeometry, EvalStage, Field, Slot, Stage,
};
use gaitspline_solver::{Fluid, Geometry, GeometryError, GeometryJet, Level, Scalar, SystemInfo};
use gaitspline_vocab::{check_finite, check_pivots};
use std::any::Any;
use std::cell::RefCell;
use std::collections::HashMap;
use std::marker::PhantomData;

mod compiled;
pub use compiled::{EmittedF64, Interpreted};

/// The `f64` register file of the branch-free interpreter, with the id of the program whose
/// constants it holds.
type F64File = (u64, Box<[f64; F64_REGISTERS]>);

thread_local! {
    static SCRATCH: RefCell<Vec<Box<dyn Any>>> = const { RefCell::new(Vec::new()) };
    static F64_FILES: RefCell<Vec<F64File>> = const { RefCell::new(Vec::new()) };
}

/// Run `f` with this thread's scratch vector of scalar type `S` (taken out of the pool while in
/// use, so nested calls get their own).
fn with_scratch<S: Scalar, R>(f: impl FnOnce(&mut Vec<S>) -> R) -> R {
    let taken = SCRATCH.with(|cell| {
        let mut pool = cell.borrow_mut();
        let at = pool.iter().position(|b| b.is::<Vec<S>>());
        at.map(|i| pool.swap_remove(i))
    });
    let mut boxed: Box<dyn Any> = taken.unwrap_or_else(|| Box::new(Vec::<S>::new()));
    let result = match boxed.downcast_mut::<Vec<S>>() {
        Some(v) => f(v),
        // The pool only ever holds the type it was searched for; a fresh vector otherwise.
        None => f(&mut Vec::new()),
    };
    SCRATCH.with(|cell| cell.borrow_mut().push(boxed));
    result
}

/// Run `f` with one of this thread's `f64` register files, its constants those of `program`
/// (loaded only when the file last served another program). `None` if no file can be made.
fn with_f64_file<R>(program: &Linked, f: impl FnOnce(&mut [f64; F64_REGISTERS]) -> R) -> Option<R> {
    let taken = F64_FILES.with(|cell| {
        let mut pool = cell.borrow_mut();
        let at = pool.iter().position(|(id, _)| *id == program.id());
        match at {
            Some(i) => Some(pool.swap_remove(i)),
            None => pool.pop(),
        }
    });
    let (id, mut file) = match taken {
        Some(t) => t,
        None => {
            let file: Box<[f64; F64_REGISTERS]> = vec![0.0; F64_REGISTERS]
                .into_boxed_slice()
                .try_into()
                .ok()?;
            (u64::MAX, file)
        }
    };
    if id != program.id() {
        program.load_constants_f64(&mut file);
    }
    let result = f(&mut file);
    F64_FILES.with(|cell| cell.borrow_mut().push((program.id(), file)));
    Some(result)
}

/// The solver's [`Scalar`] operations as the arithmetic of codegen's tape interpreter (a
/// marker type: codegen cannot depend on the solver, and the orphan rule forbids implementing
/// codegen's trait for the solver's number types directly).
#[derive(Clone, Copy, Debug, Default)]
pub struct ScalarArithmetic<S>(PhantomData<fn() -> S>);

impl<S: Scalar> TapeArithmetic for ScalarArithmetic<S> {
    type Value = S;
    #[inline(always)]
    fn constant(c: f64) -> S {
        S::from_f64(c)
    }
    #[inline(always)]
    fn add(a: S, b: S) -> S {
        a + b
    }
    #[inline(always)]
    fn sub(a: S, b: S) -> S {
        a - b
    }
    #[inline(always)]
    fn mul(a: S, b: S) -> S {
        a * b
    }
    #[inline(always)]
    fn div(a: S, b: S) -> S {
        a / b
    }
    #[inline(always)]
    fn scale(a: S, c: f64) -> S {
        a.scale(c)
    }
    #[inline(always)]
    fn neg(a: S) -> S {
        -a
    }
    #[inline(always)]
    fn sqrt(a: S) -> S {
        a.sqrt()
    }
    #[inline(always)]
    fn sin(a: S) -> S {
        a.sin()
    }
    #[inline(always)]
    fn cos(a: S) -> S {
        a.cos()
    }
    #[inline(always)]
    fn powi(a: S, n: i32) -> S {
        a.powi(n)
    }
}

/// The jet fields an evaluation fills, in the order of [`Field`]'s row-major layouts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum JetField {
    G,
    GInv,
    Christoffel,
    Riemann,
    HInv,
    NablaHInv,
}

impl JetField {
    /// The jet field that `f` is, if it is one (the derivatives ∂g, ∂²g and the pivots are
    /// internal to the evaluation).
    fn of(f: Field) -> Option<Self> {
        match f {
            Field::G => Some(JetField::G),
            Field::GInv => Some(JetField::GInv),
            Field::Christoffel => Some(JetField::Christoffel),
            Field::Riemann => Some(JetField::Riemann),
            Field::HInv => Some(JetField::HInv),
            Field::NablaHInv => Some(JetField::NablaHInv),
            Field::Shape | Field::Pivot | Field::Dg | Field::Ddg | Field::Connection => None,
        }
    }

    fn field(self) -> Field {
        match self {
            JetField::G => Field::G,
            JetField::GInv => Field::GInv,
            JetField::Christoffel => Field::Christoffel,
            JetField::Riemann => Field::Riemann,
            JetField::HInv => Field::HInv,
            JetField::NablaHInv => Field::NablaHInv,
        }
    }

    fn slice<S, const N: usize>(self, jet: &mut GeometryJet<S, N>) -> &mut [S] {
        match self {
            JetField::G => jet.g.as_flattened_mut(),
            JetField::GInv => jet.g_inv.as_flattened_mut(),
            JetField::Christoffel => jet.christoffel.as_flattened_mut().as_flattened_mut(),
            JetField::Riemann => jet
                .riemann
                .as_flattened_mut()
                .as_flattened_mut()
                .as_flattened_mut(),
            JetField::HInv => jet.h_inv.as_flattened_mut(),
            JetField::NablaHInv => jet.nabla_h_inv.as_flattened_mut().as_flattened_mut(),
        }
    }
}

/// One entry read out of the register file: `out[index] = ±registers[reg]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Read {
    index: u32,
    reg: u32,
    negate: bool,
}

/// One program segment (a stage) and the contract's checks after it.
#[derive(Clone, Debug, PartialEq)]
struct Step {
    segment: usize,
    stage: EvalStage,
    /// Registers that must be finite ([`checked_fields`]), else [`GeometryError::NonFinite`]
    /// naming the stage's quantity.
    finite: Vec<u32>,
    /// After the inverse: the metric's pivots, checked before `finite`.
    pivots: Vec<u32>,
}

/// How one level is evaluated.
#[derive(Clone, Debug, Default, PartialEq)]
struct Plan {
    steps: Vec<Step>,
    reads: Vec<(JetField, Vec<Read>)>,
}

/// Registers of every slot written so far while a level is linked: `(register, negated)`.
type Slots = HashMap<(Field, usize), (Reg, bool)>;

/// A [`Step`] still in terms of [`Reg`].
#[derive(Clone)]
struct StepDraft {
    segment: usize,
    stage: EvalStage,
    finite: Vec<Reg>,
    pivots: Vec<Reg>,
}

/// The order in which the levels are linked. Each continues the segments and slots of the
/// longest level linked before it whose stages begin its own ([`Level::stages`]): Effort those
/// of Curvature, Induced those of Christoffel, so no stage is linked twice for them.
const LINK_ORDER: [Level; 5] = [
    Level::Metric,
    Level::Christoffel,
    Level::Curvature,
    Level::Effort,
    Level::Induced,
];

/// Where a level's [`Plan`] sits in [`TapeGeometry`]'s `levels` (the order of [`Level::ALL`]).
#[inline]
const fn plan_index(level: Level) -> usize {
    match level {
        Level::Metric => 0,
        Level::Christoffel => 1,
        Level::Induced => 2,
        Level::Curvature => 3,
        Level::Effort => 4,
    }
}

/// A swimmer geometry derived at run time from a spec, evaluated by interpreting its tapes.
#[derive(Debug)]
pub struct TapeGeometry<const N: usize> {
    derived: DerivedGeometry,
    info: SystemInfo<N>,
    program: Linked,
    shape: [u32; N],
    levels: [Plan; 5],
    connection_segment: usize,
    connection: Vec<Read>,
}

/// Why a [`TapeGeometry`] cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TapeGeometryError {
    /// The derivation's dimension differs from `N`.
    #[error("derived geometry has shape dimension {derived}, expected {expected}")]
    Dimension {
        /// The derivation's n.
        derived: usize,
        /// The requested N.
        expected: usize,
    },
    /// The cometric is not N × N.
    #[error("cometric must be {n}x{n}")]
    Cometric {
        /// N.
        n: usize,
    },
    /// A stage's tape is malformed (an operand missing or out of range, a register read
    /// before it is written, …).
    #[error("stage `{stage}`: malformed tape: {source}")]
    Tape {
        /// The stage's name.
        stage: &'static str,
        /// What is wrong with the tape.
        source: TapeError,
    },
    /// A stage's inputs or outputs do not fit the geometry's fields.
    #[error("stage `{stage}`: {detail}")]
    Layout {
        /// The stage's name.
        stage: &'static str,
        /// What does not fit.
        detail: String,
    },
}

/// The key of `slot` in an `n`-dimensional system, if its index is in range.
fn slot_key(slot: &Slot, n: usize) -> Option<(Field, usize)> {
    let dims = slot.field.dims(n);
    (slot.index.len() == dims.len() && slot.index.iter().zip(&dims).all(|(i, d)| i < d))
        .then(|| (slot.field, slot.flat(n)))
}

/// Link `stage` after what `lk` holds: its inputs from `slots`, its outputs and zeros into
/// `slots`. Returns the registers of its outputs.
fn link_stage(
    lk: &mut Linker,
    stage: &Stage,
    n: usize,
    slots: &mut Slots,
) -> Result<Vec<Reg>, TapeGeometryError> {
    let layout = |detail: String| TapeGeometryError::Layout {
        stage: stage.name,
        detail,
    };
    if stage.outputs.len() != stage.tape.outputs.len() {
        return Err(layout(format!(
            "{} output destinations for a tape of {} outputs",
            stage.outputs.len(),
            stage.tape.outputs.len()
        )));
    }
    let mut inputs = Vec::with_capacity(stage.inputs.len());
    for slot in &stage.inputs {
        let key =
            slot_key(slot, n).ok_or_else(|| layout(format!("input {slot:?} out of range")))?;
        let &(reg, negate) = slots
            .get(&key)
            .ok_or_else(|| layout(format!("input {slot:?} is read before any stage writes it")))?;
        inputs.push(if negate { lk.negated(reg) } else { reg });
    }
    let outs = lk
        .append(&stage.tape, &inputs)
        .map_err(|source| TapeGeometryError::Tape {
            stage: stage.name,
            source,
        })?;
    for (&reg, dests) in outs.iter().zip(&stage.outputs) {
        for d in dests {
            let key = slot_key(&d.slot, n)
                .ok_or_else(|| layout(format!("output slot {:?} out of range", d.slot)))?;
            slots.insert(key, (reg, d.negate));
        }
    }
    for z in &stage.zeros {
        let key = slot_key(z, n).ok_or_else(|| layout(format!("zero slot {z:?} out of range")))?;
        let zero = lk.constant(0.0);
        slots.insert(key, (zero, false));
    }
    Ok(outs)
}

/// The registers of every written entry of `field`, in its row-major order.
fn reads_of(slots: &Slots, field: Field, n: usize) -> Vec<(u32, Reg, bool)> {
    (0..field.len(n))
        .filter_map(|i| slots.get(&(field, i)).map(|&(r, neg)| (i as u32, r, neg)))
        .collect()
}

impl<const N: usize> TapeGeometry<N> {
    /// Wrap a derivation, validating and linking its tapes. `name` is leaked once to give the
    /// `'static` name that [`SystemInfo`] carries (one small string per loaded spec). The
    /// cometric is checked for shape; the derivation's effort stage already contains it.
    pub fn new(
        derived: DerivedGeometry,
        name: &str,
        links: usize,
        fluid: Fluid,
        joint_limits: Option<[[f64; 2]; N]>,
        cometric: &[Vec<f64>],
    ) -> Result<Self, TapeGeometryError> {
        if derived.n != N {
            return Err(TapeGeometryError::Dimension {
                derived: derived.n,
                expected: N,
            });
        }
        if cometric.len() != N || cometric.iter().any(|row| row.len() != N) {
            return Err(TapeGeometryError::Cometric { n: N });
        }
        let mut lk = Linker::new();
        let shape: [Reg; N] = core::array::from_fn(|_| lk.input());
        let mut base = Slots::new();
        for (k, &r) in shape.iter().enumerate() {
            base.insert((Field::Shape, k), (r, false));
        }

        // Each level runs the stages of the evaluation contract, `Level::stages`, with the
        // contract's checks after each.
        let mut linked: Vec<(Level, Vec<StepDraft>, Slots)> = Vec::new();
        for level in LINK_ORDER {
            let stages = level.stages();
            let (mut steps, mut slots, done) = linked
                .iter()
                .filter(|(l, ..)| stages.starts_with(l.stages()))
                .max_by_key(|(l, ..)| l.stages().len())
                .map_or_else(
                    || (Vec::new(), base.clone(), 0),
                    |(l, steps, slots)| (steps.clone(), slots.clone(), l.stages().len()),
                );
            for &stage in &stages[done..] {
                let tape = derived.stage(stage);
                link_stage(&mut lk, tape, N, &mut slots)?;
                let pivots = if stage.checks_pivots() {
                    (0..N)
                        .map(|k| slots.get(&(Field::Pivot, k)).map(|&(r, _)| r))
                        .collect::<Option<Vec<_>>>()
                        .ok_or_else(|| TapeGeometryError::Layout {
                            stage: tape.name,
                            detail: format!("the inverse does not write all {N} pivots"),
                        })?
                } else {
                    Vec::new()
                };
                let finite = checked_fields(stage)
                    .iter()
                    .flat_map(|&f| reads_of(&slots, f, N))
                    .map(|(_, r, _)| r)
                    .collect();
                steps.push(StepDraft {
                    segment: lk.mark(),
                    stage,
                    finite,
                    pivots,
                });
            }
            linked.push((level, steps, slots));
        }

        let mut conn_slots = base;
        link_stage(&mut lk, &derived.connection, N, &mut conn_slots)?;
        let connection_segment = lk.mark();
        let conn_reads = reads_of(&conn_slots, Field::Connection, N);

        let program = lk.finish();
        let ix = |r: Reg| program.index(r) as u32;
        let mut levels: [Plan; 5] = Default::default();
        for (level, steps, slots) in &linked {
            let plan = &mut levels[plan_index(*level)];
            plan.steps = steps
                .iter()
                .map(|s| {
                    // the same register may hold several entries (symmetric ones, zeros)
                    let mut finite: Vec<u32> = s.finite.iter().map(|&r| ix(r)).collect();
                    finite.sort_unstable();
                    finite.dedup();
                    Step {
                        segment: s.segment,
                        stage: s.stage,
                        finite,
                        pivots: s.pivots.iter().map(|&r| ix(r)).collect(),
                    }
                })
                .collect();
            // the jet fields among the checked ones: what the level fills in
            plan.reads = level
                .stages()
                .iter()
                .flat_map(|&s| checked_fields(s))
                .filter_map(|&f| JetField::of(f))
                .map(|f| {
                    let reads = reads_of(slots, f.field(), N)
                        .into_iter()
                        .map(|(index, r, negate)| Read {
                            index,
                            reg: ix(r),
                            negate,
                        })
                        .collect();
                    (f, reads)
                })
                .collect();
        }
        let connection = conn_reads
            .into_iter()
            .map(|(index, r, negate)| Read {
                index,
                reg: ix(r),
                negate,
            })
            .collect();
        let shape = shape.map(ix);
        let name: &'static str = Box::leak(name.to_string().into_boxed_str());
        Ok(Self {
            derived,
            info: SystemInfo {
                name,
                links,
                fluid,
                joint_limits,
            },
            program,
            shape,
            levels,
            connection_segment,
            connection,
        })
    }

    /// The underlying derivation.
    pub fn derived(&self) -> &DerivedGeometry {
        &self.derived
    }

    /// Run `plan` on the shape `r` in `regs` (constants loaded), each segment by `run`, with
    /// the contract's checks between stages (as the emitted code has them), and read the
    /// results into `out`.
    fn run_plan<S: Scalar>(
        &self,
        plan: &Plan,
        r: &[S; N],
        regs: &mut [S],
        mut run: impl FnMut(usize, &mut [S]) -> Result<(), TapeError>,
        out: &mut GeometryJet<S, N>,
    ) -> Result<(), GeometryError> {
        for (&k, &x) in self.shape.iter().zip(r) {
            if let Some(reg) = regs.get_mut(k as usize) {
                *reg = x;
            }
        }
        let get = |regs: &[S], k: u32| regs.get(k as usize).copied();
        let value = |regs: &[S], k: u32| get(regs, k).map_or(f64::NAN, |v| v.re());
        for step in &plan.steps {
            // The buffers were sized for this program, so running cannot fail; NaN-like
            // failure is reported rather than stale numbers passed on.
            run(step.segment, regs).map_err(|_| GeometryError::NonFinite {
                quantity: step.stage.quantity(),
            })?;
            check_pivots(step.pivots.iter().map(|&p| value(regs, p)))?;
            check_finite(step.stage, step.finite.iter().map(|&k| value(regs, k)))?;
        }
        for (field, reads) in &plan.reads {
            read_out(reads, regs, field.slice(out));
        }
        Ok(())
    }
}

/// `out[index] = ±regs[reg]` for every read (indices were range-checked when built).
#[inline]
fn read_out<S: Scalar>(reads: &[Read], regs: &[S], out: &mut [S]) {
    for rd in reads {
        if let (Some(o), Some(&v)) = (out.get_mut(rd.index as usize), regs.get(rd.reg as usize)) {
            *o = if rd.negate { -v } else { v };
        }
    }
}

impl<const N: usize> Geometry<N> for TapeGeometry<N> {
    fn info(&self) -> SystemInfo<N> {
        self.info
    }

    fn eval<S: Scalar>(
        &self,
        r: &[S; N],
        level: Level,
        out: &mut GeometryJet<S, N>,
    ) -> Result<(), GeometryError> {
        if !r.iter().all(|x| x.re().is_finite()) {
            return Err(GeometryError::NonFinite { quantity: "shape" });
        }
        let plan = &self.levels[plan_index(level)];
        if S::LANES != usize::MAX && S::LANES > N {
            // a dual wider than the shape: its Jacobian in `Dual<N>`, then the chain rule
            return gaitspline_solver::eval_by_jacobian::<S, N, N>(r, level, out, |x, l, o| {
                self.eval(x, l, o)
            });
        }
        let p = &self.program;
        if p.has_f64_form() {
            let r_any: &dyn Any = r;
            let out_any: &mut dyn Any = out;
            if let (Some(r), Some(out)) = (
                r_any.downcast_ref::<[f64; N]>(),
                out_any.downcast_mut::<GeometryJet<f64, N>>(),
            ) {
                if let Some(result) = with_f64_file(p, |file| {
                    let mut run = |k: usize, regs: &mut [f64]| match regs.try_into() {
                        Ok(file) => p.run_segment_f64(k, file),
                        Err(_) => Err(TapeError::TooLarge {
                            registers: p.n_registers(),
                        }),
                    };
                    self.run_plan(plan, r, &mut file[..], &mut run, out)
                }) {
                    return result;
                }
                return self.eval_generic(plan, r, out);
            }
        }
        self.eval_generic(plan, r, out)
    }

    fn connection<S: Scalar>(&self, r: &[S; N]) -> [[S; N]; 3] {
        let mut a = [[S::zero(); N]; 3];
        let p = &self.program;
        with_scratch::<S, _>(|buf| {
            if buf.len() < p.n_registers() {
                buf.resize(p.n_registers(), S::zero());
            }
            let ok = p.load_constants::<ScalarArithmetic<S>>(buf).is_ok() && {
                for (&k, &x) in self.shape.iter().zip(r) {
                    if let Some(reg) = buf.get_mut(k as usize) {
                        *reg = x;
                    }
                }
                p.run_segment_unrolled::<ScalarArithmetic<S>>(self.connection_segment, buf)
                    .is_ok()
            };
            if ok {
                read_out(&self.connection, buf, a.as_flattened_mut());
            } else {
                a.as_flattened_mut()
                    .iter_mut()
                    .for_each(|x| *x = S::from_f64(f64::NAN));
            }
        });
        a
    }
}

impl<const N: usize> TapeGeometry<N> {
    fn eval_generic<S: Scalar>(
        &self,
        plan: &Plan,
        r: &[S; N],
        out: &mut GeometryJet<S, N>,
    ) -> Result<(), GeometryError> {
        let p = &self.program;
        with_scratch::<S, _>(|buf| {
            if buf.len() < p.n_registers() {
                buf.resize(p.n_registers(), S::zero());
            }
            p.load_constants::<ScalarArithmetic<S>>(buf)
                .map_err(|_| GeometryError::NonFinite { quantity: "metric" })?;
            self.run_plan(
                plan,
                r,
                buf,
                |k, regs| p.run_segment_unrolled::<ScalarArithmetic<S>>(k, regs),
                out,
            )
        })
    }
}

#[cfg(test)]
mod tests;
