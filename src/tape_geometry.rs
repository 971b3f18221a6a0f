//! A run-time [`Geometry`] built from the code generator's tapes, for `--spec FILE`.
//!
//! The generated crate covers the bundled swimmers with emitted straight-line Rust; a spec file
//! given on the command line is derived at run time instead. This module runs the derivation's
//! shape tapes (`r ↦ (g, ∂g, ∂²g)` and `r ↦ A`) through codegen's one tape interpreter
//! ([`Program`]) generically over [`Scalar`], so dual numbers flow through them exactly as
//! through emitted code, and hands the numbers to [`jet_from_metric_derivatives`] for g⁻¹, Γ,
//! R, h*, ∇h*.
//!
//! Everything that can be decided once is decided in [`TapeGeometry::new`]: each tape is
//! validated and compiled (a malformed tape is a [`TapeGeometryError`], never a silent zero),
//! and where each tape input comes from and where each output goes (with the symmetric copies
//! of g, ∂g, ∂²g) becomes a flat list. Evaluation then only runs the program and scatters.
//!
//! Evaluation does not allocate once warmed up: each thread keeps one scratch register file per
//! scalar type (keyed by `TypeId`), grown on first use.

use gaitspline_codegen::cas::{Program, TapeArithmetic, TapeError};
use gaitspline_codegen::geometry::{layout::sym_pairs, DerivedGeometry, Field, Stage};
use gaitspline_solver::{
    jet_from_metric_derivatives, Fluid, Geometry, GeometryError, GeometryJet, Level, Scalar,
    SystemInfo,
};
use std::any::Any;
use std::cell::RefCell;
use std::marker::PhantomData;

thread_local! {
    static SCRATCH: RefCell<Vec<Box<dyn Any>>> = const { RefCell::new(Vec::new()) };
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

/// Where one tape output is written (indices checked against `N` at construction).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Target {
    /// `g[i][j]`.
    G(usize, usize),
    /// `dg[k][i][j]` = ∂ₖgᵢⱼ.
    Dg(usize, usize, usize),
    /// `d2g[k][l][i][j]` = ∂ₖ∂ₗgᵢⱼ.
    Ddg(usize, usize, usize, usize),
    /// `a[row][k]` of the connection.
    Connection(usize, usize),
}

/// One scatter step: output `output` (negated if `negate`) goes to `target`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Put {
    output: usize,
    negate: bool,
    target: Target,
}

/// A shape stage ready to run: its program, which shape coordinate feeds each tape input, and
/// where each output goes.
#[derive(Clone, Debug)]
struct ShapeProgram {
    program: Program,
    shape_index: Vec<usize>,
    puts: Vec<Put>,
}

impl ShapeProgram {
    /// Compile `stage`, whose inputs must all be shape coordinates below `n` and whose outputs
    /// must be g, ∂g, ∂²g or connection slots of an `n`-dimensional system.
    fn new(stage: &Stage, n: usize) -> Result<Self, TapeGeometryError> {
        let program = stage
            .tape
            .compile()
            .map_err(|source| TapeGeometryError::Tape {
                stage: stage.name,
                source,
            })?;
        let layout = |detail: String| TapeGeometryError::Layout {
            stage: stage.name,
            detail,
        };
        if stage.inputs.len() != program.n_inputs() {
            return Err(layout(format!(
                "{} input slots for a tape of {} inputs",
                stage.inputs.len(),
                program.n_inputs()
            )));
        }
        if stage.outputs.len() != program.n_outputs() {
            return Err(layout(format!(
                "{} output destinations for a tape of {} outputs",
                stage.outputs.len(),
                program.n_outputs()
            )));
        }
        let shape_index = stage
            .inputs
            .iter()
            .map(|slot| match (slot.field, slot.index.as_slice()) {
                (Field::Shape, [k]) if *k < n => Ok(*k),
                _ => Err(layout(format!("input {slot:?} is not a shape coordinate"))),
            })
            .collect::<Result<Vec<_>, _>>()?;
        let pairs = sym_pairs(n);
        let ns = pairs.len();
        let mut puts = Vec::new();
        for (output, dests) in stage.outputs.iter().enumerate() {
            for d in dests {
                let mut put = |target| {
                    puts.push(Put {
                        output,
                        negate: d.negate,
                        target,
                    })
                };
                let bad = || layout(format!("output slot {:?} out of range", d.slot));
                match (d.slot.field, d.slot.index.as_slice()) {
                    (Field::G, [i, j]) if *i < n && *j < n => put(Target::G(*i, *j)),
                    (Field::Dg, [flat]) => {
                        let &(i, j) = pairs.get(flat / n.max(1)).ok_or_else(bad)?;
                        let k = flat % n.max(1);
                        put(Target::Dg(k, i, j));
                        put(Target::Dg(k, j, i));
                    }
                    (Field::Ddg, [flat]) if ns > 0 => {
                        let &(i, j) = pairs.get(flat / ns).ok_or_else(bad)?;
                        let &(k, l) = pairs.get(flat % ns).ok_or_else(bad)?;
                        for (a, b) in [(i, j), (j, i)] {
                            put(Target::Ddg(k, l, a, b));
                            put(Target::Ddg(l, k, a, b));
                        }
                    }
                    (Field::Connection, [row, k]) if *row < 3 && *k < n => {
                        put(Target::Connection(*row, *k))
                    }
                    _ => return Err(bad()),
                }
            }
        }
        Ok(Self {
            program,
            shape_index,
            puts,
        })
    }

    /// Run on the shape `r` and hand every (output, target) pair to `put`. Allocates nothing
    /// once this thread's scratch for `S` is large enough.
    #[inline]
    fn run<S: Scalar, const N: usize>(&self, r: &[S; N], mut put: impl FnMut(Target, S)) {
        with_scratch::<S, _>(|buf| {
            // One buffer per scalar type: [outputs | registers (inputs first)].
            let n_out = self.program.n_outputs();
            let need = n_out + self.program.n_registers();
            if buf.len() < need {
                buf.resize(need, S::zero());
            }
            let (outs, regs) = buf[..need].split_at_mut(n_out);
            for (reg, &k) in regs.iter_mut().zip(&self.shape_index) {
                *reg = r.get(k).copied().unwrap_or_default();
            }
            if self
                .program
                .run_in_place::<ScalarArithmetic<S>>(regs, outs)
                .is_err()
            {
                // Cannot happen (the buffer was sized above); NaN makes the caller's finiteness
                // checks report it rather than passing on stale numbers.
                outs.iter_mut().for_each(|o| *o = S::from_f64(f64::NAN));
            }
            for p in &self.puts {
                let v = outs.get(p.output).copied().unwrap_or_default();
                put(p.target, if p.negate { -v } else { v });
            }
        })
    }
}

/// A swimmer geometry derived at run time from a spec, evaluated by interpreting its tapes.
#[derive(Debug)]
pub struct TapeGeometry<const N: usize> {
    derived: DerivedGeometry,
    info: SystemInfo<N>,
    cometric: [[f64; N]; N],
    metric: ShapeProgram,
    metric_d1: ShapeProgram,
    metric_d2: ShapeProgram,
    connection: ShapeProgram,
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

impl<const N: usize> TapeGeometry<N> {
    /// Wrap a derivation, validating and compiling its shape tapes. `name` is leaked once to
    /// give the `'static` name that [`SystemInfo`] carries (one small string per loaded spec).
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
        let mut c = [[0.0; N]; N];
        if cometric.len() != N || cometric.iter().any(|row| row.len() != N) {
            return Err(TapeGeometryError::Cometric { n: N });
        }
        for (dst, src) in c.iter_mut().zip(cometric) {
            dst.copy_from_slice(src);
        }
        let metric = ShapeProgram::new(&derived.metric, N)?;
        let metric_d1 = ShapeProgram::new(&derived.metric_d1, N)?;
        let metric_d2 = ShapeProgram::new(&derived.metric_d2, N)?;
        let connection = ShapeProgram::new(&derived.connection, N)?;
        let name: &'static str = Box::leak(name.to_string().into_boxed_str());
        Ok(Self {
            derived,
            info: SystemInfo {
                name,
                links,
                fluid,
                joint_limits,
            },
            cometric: c,
            metric,
            metric_d1,
            metric_d2,
            connection,
        })
    }

    /// The underlying derivation.
    pub fn derived(&self) -> &DerivedGeometry {
        &self.derived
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
        let stage = match level {
            Level::Metric => &self.metric,
            Level::Christoffel => &self.metric_d1,
            Level::Curvature | Level::Effort => &self.metric_d2,
        };
        let z = S::zero();
        let mut g = [[z; N]; N];
        let mut dg = [[[z; N]; N]; N];
        let mut d2g = [[[[z; N]; N]; N]; N];
        // Targets were range-checked against N when the program was built.
        stage.run(r, |target, v| match target {
            Target::G(i, j) => g[i][j] = v,
            Target::Dg(k, i, j) => dg[k][i][j] = v,
            Target::Ddg(k, l, i, j) => d2g[k][l][i][j] = v,
            Target::Connection(..) => {}
        });
        if !g.iter().flatten().all(|x| x.re().is_finite()) {
            return Err(GeometryError::NonFinite { quantity: "metric" });
        }
        jet_from_metric_derivatives(&g, &dg, &d2g, &self.cometric, level, out)
    }

    fn connection<S: Scalar>(&self, r: &[S; N]) -> [[S; N]; 3] {
        let mut a = [[S::zero(); N]; 3];
        self.connection.run(r, |target, v| {
            if let Target::Connection(row, k) = target {
                a[row][k] = v;
            }
        });
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use gaitspline_codegen::cas::{Ctx, SymMatrix};
    use gaitspline_codegen::geometry::{derive, GeometryInput};
    use gaitspline_solver::testgeom::ClosedForm;
    use gaitspline_solver::Dual;

    /// The closed-form test metric, derived by the CAS and interpreted at run time, must equal
    /// the solver's hand-written closed form (Γ, R, h*, ∇h*; f64 and dual numbers).
    fn closed_form_by_cas() -> TapeGeometry<2> {
        let mut ctx = Ctx::new();
        let a1 = ctx.symbol("r0");
        let a2 = ctx.symbol("r1");
        let two = ctx.int(2);
        let c1 = ctx.cos(a1);
        let c2 = ctx.cos(a2);
        let s = ctx.add(a1, a2);
        let cs = ctx.cos(s);
        let quarter = ctx.rational(1, 4).unwrap();
        let half = ctx.rational(1, 2).unwrap();
        let q = ctx.mul(quarter, cs);
        let g01 = ctx.add(half, q);
        let g00 = ctx.add(two, c2);
        let g11 = ctx.add(two, c1);
        let metric = SymMatrix::from_fn(2, 2, |i, j| match (i, j) {
            (0, 0) => g00,
            (1, 1) => g11,
            _ => g01,
        });
        // A made-up connection so the connection tape is exercised too.
        let sa1 = ctx.sin(a1);
        let prod = ctx.mul(a1, a2);
        let zero = ctx.zero();
        let connection = SymMatrix::from_fn(3, 2, |i, j| match (i, j) {
            (0, 0) => sa1,
            (2, 1) => prod,
            _ => zero,
        });
        let cometric = vec![vec![1.0, 0.0], vec![0.0, 1.0]];
        let derived = derive(
            &mut ctx,
            &GeometryInput {
                shape: &[a1, a2],
                metric: &metric,
                connection: &connection,
                cometric: &cometric,
            },
        )
        .unwrap();
        TapeGeometry::new(
            derived,
            "closed_form_cas",
            0,
            Fluid::Synthetic,
            None,
            &cometric,
        )
        .unwrap()
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()))
    }

    #[test]
    fn interpreted_tapes_match_the_closed_form() {
        let tg = closed_form_by_cas();
        for r in [[0.3, -1.2], [2.0, 0.7], [-0.4, 0.05]] {
            let mut a = GeometryJet::<f64, 2>::default();
            let mut b = GeometryJet::<f64, 2>::default();
            tg.eval(&r, Level::Effort, &mut a).unwrap();
            ClosedForm.eval(&r, Level::Effort, &mut b).unwrap();
            let fa = [
                a.g.as_flattened(),
                a.g_inv.as_flattened(),
                a.christoffel.as_flattened().as_flattened(),
                a.riemann.as_flattened().as_flattened().as_flattened(),
                a.h_inv.as_flattened(),
                a.nabla_h_inv.as_flattened().as_flattened(),
            ];
            let fb = [
                b.g.as_flattened(),
                b.g_inv.as_flattened(),
                b.christoffel.as_flattened().as_flattened(),
                b.riemann.as_flattened().as_flattened().as_flattened(),
                b.h_inv.as_flattened(),
                b.nabla_h_inv.as_flattened().as_flattened(),
            ];
            for (x, y) in fa.iter().zip(&fb) {
                for (p, q) in x.iter().zip(y.iter()) {
                    assert!(close(*p, *q), "{r:?}: {p} vs {q}");
                }
            }
            let conn = tg.connection(&r);
            assert!(close(conn[0][0], r[0].sin()) && close(conn[2][1], r[0] * r[1]));
            assert_eq!(conn[1], [0.0, 0.0]);
        }
    }

    #[test]
    fn a_malformed_tape_is_an_error_not_zero() {
        let good = closed_form_by_cas();
        let mut derived = good.derived;
        let tape = &mut derived.metric_d2.tape;
        let k = tape
            .instrs
            .iter()
            .position(|i| i.op.is_binary())
            .expect("the metric tape has a binary operation");
        tape.instrs[k].b = None;
        let err = TapeGeometry::<2>::new(
            derived,
            "broken",
            0,
            Fluid::Synthetic,
            None,
            &[vec![1.0, 0.0], vec![0.0, 1.0]],
        )
        .unwrap_err();
        assert!(
            matches!(
                err,
                TapeGeometryError::Tape {
                    stage: "metric_d2",
                    source: TapeError::MissingOperand { .. }
                }
            ),
            "{err:?}"
        );
    }

    #[test]
    fn dual_numbers_flow_through_the_interpreter() {
        let tg = closed_form_by_cas();
        let r = [Dual::<2>::variable(0.3, 0), Dual::<2>::variable(-1.2, 1)];
        let mut a = GeometryJet::<Dual<2>, 2>::default();
        let mut b = GeometryJet::<Dual<2>, 2>::default();
        tg.eval(&r, Level::Curvature, &mut a).unwrap();
        ClosedForm.eval(&r, Level::Curvature, &mut b).unwrap();
        for k in 0..2 {
            for i in 0..2 {
                for j in 0..2 {
                    let (p, q) = (a.christoffel[k][i][j], b.christoffel[k][i][j]);
                    assert!(close(p.re, q.re));
                    assert!(close(p.du[0], q.du[0]) && close(p.du[1], q.du[1]));
                }
            }
        }
        let bad = tg.eval(&[f64::NAN, 0.0], Level::Metric, &mut GeometryJet::default());
        assert!(matches!(bad, Err(GeometryError::NonFinite { .. })));
    }
}
