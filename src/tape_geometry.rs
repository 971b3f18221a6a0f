//! A run-time [`Geometry`] built from the code generator's tapes, for `--spec FILE`.
//!
//! The generated crate covers the bundled swimmers with emitted straight-line Rust; a spec file
//! given on the command line is derived at run time instead. This module interprets the
//! derivation's shape tapes (`r ↦ (g, ∂g, ∂²g)` and `r ↦ A`) generically over
//! [`Scalar`], so dual numbers flow through them exactly as through emitted code, and hands the
//! numbers to [`jet_from_metric_derivatives`] for g⁻¹, Γ, R, h*, ∇h*.
//!
//! Evaluation does not allocate once warmed up: each thread keeps one scratch register file per
//! scalar type (keyed by `TypeId`), grown on first use.

use gaitspline_codegen::cas::{Op, Operand, Tape};
use gaitspline_codegen::geometry::{layout::sym_pairs, DerivedGeometry, Field, Stage};
use gaitspline_solver::{
    jet_from_metric_derivatives, Fluid, Geometry, GeometryError, GeometryJet, Level, Scalar,
    SystemInfo,
};
use std::any::Any;
use std::cell::RefCell;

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

/// Evaluate `tape` over `S`: `inputs` per tape input, results into `out` (one per output),
/// registers in `temps` (at least `tape.n_temps` long; a shorter slice leaves the missing
/// registers at their default, so size it right). Allocates nothing.
pub fn eval_tape<S: Scalar>(tape: &Tape, inputs: &[S], temps: &mut [S], out: &mut [S]) {
    let get = |o: Operand, temps: &[S]| -> S {
        match o {
            Operand::Input(i) => inputs.get(i as usize).copied().unwrap_or_default(),
            Operand::Temp(t) => temps.get(t as usize).copied().unwrap_or_default(),
            Operand::Const(c) => S::from_f64(c),
        }
    };
    for ins in &tape.instrs {
        let a = get(ins.a, temps);
        let b = ins.b.map(|b| get(b, temps)).unwrap_or_default();
        let v = match ins.op {
            Op::Add => a + b,
            Op::Sub => a - b,
            Op::Mul => a * b,
            Op::Div => a / b,
            Op::Neg => -a,
            Op::Sqrt => a.sqrt(),
            Op::Sin => a.sin(),
            Op::Cos => a.cos(),
            Op::Powi(n) => a.powi(n),
        };
        if let Some(slot) = temps.get_mut(ins.dst as usize) {
            *slot = v;
        }
    }
    for (o, &operand) in out.iter_mut().zip(&tape.outputs) {
        *o = get(operand, temps);
    }
}

/// Evaluate a shape stage (inputs: the shape) and scatter its outputs through `put(dest, value)`.
fn eval_shape_stage<S: Scalar, const N: usize>(
    stage: &Stage,
    r: &[S; N],
    mut put: impl FnMut(Field, &[usize], S),
) {
    with_scratch::<S, _>(|buf| {
        // One buffer per scalar type: [outputs | inputs | registers].
        let n_out = stage.tape.outputs.len();
        let n_in = stage.inputs.len();
        let need = n_out + n_in + stage.tape.n_temps;
        if buf.len() < need {
            buf.resize(need, S::zero());
        }
        let (outs, rest) = buf[..need].split_at_mut(n_out);
        let (ins, temps) = rest.split_at_mut(n_in);
        for (slot, v) in stage.inputs.iter().zip(ins.iter_mut()) {
            *v = match (slot.field, slot.index.first()) {
                (Field::Shape, Some(&k)) => r.get(k).copied().unwrap_or_default(),
                _ => S::zero(),
            };
        }
        eval_tape(&stage.tape, ins, temps, outs);
        for (v, dests) in outs.iter().zip(&stage.outputs) {
            for d in dests {
                put(d.slot.field, &d.slot.index, if d.negate { -*v } else { *v });
            }
        }
    });
}

/// A swimmer geometry derived at run time from a spec, evaluated by interpreting its tapes.
#[derive(Debug)]
pub struct TapeGeometry<const N: usize> {
    derived: DerivedGeometry,
    info: SystemInfo<N>,
    cometric: [[f64; N]; N],
    /// Symmetric index pairs in packed order.
    pairs: Vec<(usize, usize)>,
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
}

impl<const N: usize> TapeGeometry<N> {
    /// Wrap a derivation. `name` is leaked once to give the `'static` name that
    /// [`SystemInfo`] carries (one small string per loaded spec).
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
            pairs: sym_pairs(N),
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
            Level::Metric => &self.derived.metric,
            Level::Christoffel => &self.derived.metric_d1,
            Level::Curvature | Level::Effort => &self.derived.metric_d2,
        };
        let z = S::zero();
        let mut g = [[z; N]; N];
        let mut dg = [[[z; N]; N]; N];
        let mut d2g = [[[[z; N]; N]; N]; N];
        // Unpack the packed layouts: Dg[sym(i,j)·n + k] = ∂ₖgᵢⱼ, Ddg[sym(i,j)·ns + sym(k,l)].
        let pairs = &self.pairs;
        let ns = pairs.len();
        eval_shape_stage(stage, r, |field, index, v| match (field, index) {
            (Field::G, [i, j]) if *i < N && *j < N => g[*i][*j] = v,
            (Field::Dg, [flat]) => {
                if let Some(&(i, j)) = pairs.get(flat / N) {
                    let k = flat % N;
                    dg[k][i][j] = v;
                    dg[k][j][i] = v;
                }
            }
            (Field::Ddg, [flat]) if ns > 0 => {
                if let (Some(&(i, j)), Some(&(k, l))) = (pairs.get(flat / ns), pairs.get(flat % ns))
                {
                    for (a, b) in [(i, j), (j, i)] {
                        d2g[k][l][a][b] = v;
                        d2g[l][k][a][b] = v;
                    }
                }
            }
            _ => {}
        });
        if !g.iter().flatten().all(|x| x.re().is_finite()) {
            return Err(GeometryError::NonFinite { quantity: "metric" });
        }
        jet_from_metric_derivatives(&g, &dg, &d2g, &self.cometric, level, out)
    }

    fn connection<S: Scalar>(&self, r: &[S; N]) -> [[S; N]; 3] {
        let mut a = [[S::zero(); N]; 3];
        eval_shape_stage(&self.derived.connection, r, |field, index, v| {
            if let (Field::Connection, [row, k]) = (field, index) {
                if *row < 3 && *k < N {
                    a[*row][*k] = v;
                }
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
