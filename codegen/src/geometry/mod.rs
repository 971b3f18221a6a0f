//! Symbolic derivation of everything the spline solver needs from a shape-space metric.
//!
//! Two stages (staged beats the monolithic symbolic design, `monolithic`, from n = 3 on):
//!
//! 1. Shape tapes `r ↦ g`, `r ↦ (g, ∂g)`, `r ↦ (g, ∂g, ∂²g)` and `r ↦ A`, differentiated
//!    symbolically in the physics context ([`jets`]).
//! 2. Tapes whose inputs are the *numbers* from stage 1 as opaque symbols ([`opaque`]): the
//!    inverse with its pivots ([`inverse`], an unrolled LDLᵀ or the adjugate, whichever has
//!    fewer instructions), Γ ([`christoffel`]), R ([`curvature`]) and h*, ∇h* ([`effort`]).
//!
//! Each [`Stage`] is wired to [`layout::Field`]s through [`layout::Slot`]s; the emitter and the
//! interpreter ([`DerivedGeometry::interpret`]) use the same wiring.

pub mod christoffel;
pub mod curvature;
pub mod effort;
pub mod inverse;
pub mod jets;
pub mod layout;
pub mod monolithic;
pub mod opaque;
pub mod stage;

pub use inverse::InverseMethod;
pub use layout::{checked_fields, Dest, Field, Slot};
pub use stage::{Stage, Store};
// How much to evaluate, and the stages each level runs with their checks: the evaluation
// contract shared with the solver (`gaitspline_vocab::contract`).
pub use gaitspline_vocab::{EvalStage, Level};

use crate::cas::{CasError, Ctx, Expr, SymMatrix, Tape, TapeStats};
use effort::CometricError;
use gaitspline_vocab::{check_finite, check_pivots, CheckError};
use layout::{sym_count, sym_index, sym_pairs};
use opaque::Opaque;
use std::collections::BTreeMap;

/// What the geometry is derived from.
#[derive(Clone, Copy, Debug)]
pub struct GeometryInput<'a> {
    /// The shape symbols r¹…rⁿ.
    pub shape: &'a [Expr],
    /// The metric, n × n (only the upper triangle is read).
    pub metric: &'a SymMatrix,
    /// The local connection A, 3 × n.
    pub connection: &'a SymMatrix,
    /// The actuation cometric g̃ (n × n, symmetric positive definite).
    pub cometric: &'a [Vec<f64>],
}

/// Why the geometry could not be derived.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DeriveError {
    /// A CAS operation failed.
    #[error("computer algebra failed while deriving {quantity}: {source}")]
    Cas {
        /// Which quantity was being derived.
        quantity: &'static str,
        /// The CAS error.
        source: CasError,
    },
    /// The cometric is unusable.
    #[error(transparent)]
    Cometric(#[from] CometricError),
    /// A matrix has the wrong shape.
    #[error("{what} must be {expected_rows}x{expected_cols}, got {rows}x{cols}")]
    Dimension {
        /// Which matrix.
        what: &'static str,
        /// Expected rows.
        expected_rows: usize,
        /// Expected columns.
        expected_cols: usize,
        /// Actual rows.
        rows: usize,
        /// Actual columns.
        cols: usize,
    },
    /// A zero-dimensional shape space.
    #[error("the shape space has no dimensions")]
    Empty,
}

fn cas(quantity: &'static str) -> impl Fn(CasError) -> DeriveError {
    move |source| DeriveError::Cas { quantity, source }
}

/// Why the interpreter stopped: a failed check of the evaluation contract (as
/// `gaitspline_solver::GeometryError` reports it) or a shape of the wrong length.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum InterpretError {
    /// A non-positive pivot of the metric's factorization.
    #[error("metric is not positive definite: pivot {pivot} is {value:e}")]
    NotPositiveDefinite {
        /// Index of the failing pivot.
        pivot: usize,
        /// Its value.
        value: f64,
    },
    /// A NaN or infinity.
    #[error("non-finite value in {quantity}")]
    NonFinite {
        /// Which quantity.
        quantity: &'static str,
    },
    /// Wrong number of shape coordinates.
    #[error("expected {expected} shape coordinates, got {got}")]
    ShapeLength {
        /// The system's dimension.
        expected: usize,
        /// Given.
        got: usize,
    },
}

impl From<CheckError> for InterpretError {
    /// A failed check of the evaluation contract (its `which` is always the metric here).
    fn from(e: CheckError) -> Self {
        match e {
            CheckError::NotPositiveDefinite { pivot, value, .. } => {
                InterpretError::NotPositiveDefinite { pivot, value }
            }
            CheckError::NonFinite { quantity } => InterpretError::NonFinite { quantity },
        }
    }
}

/// Every stage of one system's geometry.
#[derive(Debug)]
pub struct DerivedGeometry {
    /// Shape dimension.
    pub n: usize,
    /// `r ↦ g`.
    pub metric: Stage,
    /// `r ↦ (g, ∂g)`.
    pub metric_d1: Stage,
    /// `r ↦ (g, ∂g, ∂²g)`.
    pub metric_d2: Stage,
    /// `g ↦ (pivots, g⁻¹)`.
    pub inverse: Stage,
    /// `(g⁻¹, ∂g) ↦ Γ`.
    pub christoffel: Stage,
    /// `(g⁻¹, ∂g, ∂²g, Γ) ↦ R`.
    pub curvature: Stage,
    /// `(g⁻¹, ∂g, Γ) ↦ (h*, ∇h*)`.
    pub effort: Stage,
    /// `r ↦ A`.
    pub connection: Stage,
    /// The inverse actually used.
    pub inverse_method: InverseMethod,
    /// Instruction counts of every inverse candidate considered.
    pub inverse_candidates: BTreeMap<InverseMethod, usize>,
}

fn stage(
    name: &'static str,
    ctx: &Ctx,
    inputs: (Vec<Expr>, Vec<Slot>),
    outputs: Vec<(Expr, Vec<Dest>)>,
    zeros: Vec<Slot>,
) -> Result<Stage, DeriveError> {
    let exprs: Vec<Expr> = outputs.iter().map(|(e, _)| *e).collect();
    let tape = Tape::lower(ctx, &inputs.0, &exprs).map_err(cas(name))?;
    Ok(Stage {
        name,
        tape,
        inputs: inputs.1,
        outputs: outputs.into_iter().map(|(_, d)| d).collect(),
        zeros,
    })
}

fn plain(field: Field, index: &[usize]) -> Dest {
    Dest {
        slot: Slot::new(field, index),
        negate: false,
    }
}

/// Destinations of a symmetric matrix entry `(i, j)`: both triangles.
fn sym_dests(field: Field, prefix: &[usize], i: usize, j: usize) -> Vec<Dest> {
    let mut a = prefix.to_vec();
    a.extend([i, j]);
    let mut v = vec![plain(field, &a)];
    if i != j {
        let mut b = prefix.to_vec();
        b.extend([j, i]);
        v.push(plain(field, &b));
    }
    v
}

/// Derive every stage. `ctx` is the physics context holding `input`'s expressions; the
/// second-stage tapes are built in a fresh context of their own.
pub fn derive(ctx: &mut Ctx, input: &GeometryInput<'_>) -> Result<DerivedGeometry, DeriveError> {
    let n = input.shape.len();
    if n == 0 {
        return Err(DeriveError::Empty);
    }
    let check = |what, m: &SymMatrix, rows, cols| {
        if m.rows != rows || m.cols != cols || m.data.len() != rows * cols {
            Err(DeriveError::Dimension {
                what,
                expected_rows: rows,
                expected_cols: cols,
                rows: m.rows,
                cols: m.cols,
            })
        } else {
            Ok(())
        }
    };
    check("the metric", input.metric, n, n)?;
    check("the connection", input.connection, 3, n)?;
    let ns = sym_count(n);
    let shape_in = || {
        (
            input.shape.to_vec(),
            (0..n)
                .map(|k| Slot::new(Field::Shape, &[k]))
                .collect::<Vec<_>>(),
        )
    };

    // ---- stage 1
    let jets =
        jets::metric_jets(ctx, input.shape, input.metric).map_err(cas("metric derivatives"))?;
    let g_out: Vec<(Expr, Vec<Dest>)> = sym_pairs(n)
        .into_iter()
        .zip(&jets.g)
        .map(|((i, j), &e)| (e, sym_dests(Field::G, &[], i, j)))
        .collect();
    let dg_out: Vec<(Expr, Vec<Dest>)> = jets
        .dg
        .iter()
        .enumerate()
        .map(|(k, &e)| (e, vec![plain(Field::Dg, &[k])]))
        .collect();
    let ddg_out: Vec<(Expr, Vec<Dest>)> = jets
        .ddg
        .iter()
        .enumerate()
        .map(|(k, &e)| (e, vec![plain(Field::Ddg, &[k])]))
        .collect();
    let metric = stage(
        EvalStage::Metric.name(),
        ctx,
        shape_in(),
        g_out.clone(),
        vec![],
    )?;
    let metric_d1 = stage(
        EvalStage::MetricD1.name(),
        ctx,
        shape_in(),
        g_out.iter().chain(&dg_out).cloned().collect(),
        vec![],
    )?;
    let metric_d2 = stage(
        EvalStage::MetricD2.name(),
        ctx,
        shape_in(),
        g_out
            .iter()
            .chain(&dg_out)
            .chain(&ddg_out)
            .cloned()
            .collect(),
        vec![],
    )?;
    let conn_out = (0..3)
        .flat_map(|row| (0..n).map(move |k| (row, k)))
        .map(|(row, k)| {
            (
                input.connection.get(row, k),
                vec![plain(Field::Connection, &[row, k])],
            )
        })
        .collect();
    let connection = stage("connection", ctx, shape_in(), conn_out, vec![])?;

    // ---- stage 2
    let mut c2 = Ctx::new();
    let o = Opaque::new(&mut c2, n);

    let mut candidates = BTreeMap::new();
    let mut best: Option<(InverseMethod, Stage)> = None;
    let methods: &[InverseMethod] = if n <= 4 {
        &[InverseMethod::Ldlt, InverseMethod::Adjugate]
    } else {
        &[InverseMethod::Ldlt]
    };
    for &method in methods {
        let inv = match method {
            InverseMethod::Ldlt => inverse::ldlt(&mut c2, &o),
            InverseMethod::Adjugate => inverse::adjugate(&mut c2, &o),
        }
        .map_err(cas("the metric inverse"))?;
        let mut outs: Vec<(Expr, Vec<Dest>)> = inv
            .pivots
            .iter()
            .enumerate()
            .map(|(k, &e)| (e, vec![plain(Field::Pivot, &[k])]))
            .collect();
        outs.extend(
            sym_pairs(n)
                .into_iter()
                .zip(&inv.ginv)
                .map(|((i, j), &e)| (e, sym_dests(Field::GInv, &[], i, j))),
        );
        let s = stage(
            EvalStage::Inverse.name(),
            &c2,
            o.inputs(&[Field::G]),
            outs,
            vec![],
        )?;
        let count = s.stats().instructions;
        candidates.insert(method, count);
        if best
            .as_ref()
            .is_none_or(|(_, b)| count < b.stats().instructions)
        {
            best = Some((method, s));
        }
    }
    let (inverse_method, inverse) = best.ok_or(DeriveError::Empty)?;

    let gam = christoffel::second_kind(&mut c2, &o).map_err(cas("the Christoffel symbols"))?;
    let mut gam_out = Vec::new();
    for k in 0..n {
        for (p, (i, j)) in sym_pairs(n).into_iter().enumerate() {
            gam_out.push((gam[k * ns + p], sym_dests(Field::Christoffel, &[k], i, j)));
        }
    }
    let christoffel = stage(
        EvalStage::Christoffel.name(),
        &c2,
        o.inputs(&[Field::GInv, Field::Dg]),
        gam_out,
        vec![],
    )?;

    let riem = curvature::mixed(&mut c2, &o).map_err(cas("the Riemann tensor"))?;
    let mut riem_out = Vec::new();
    let mut it = riem.into_iter();
    for l in 0..n {
        for i in 0..n {
            for j in (i + 1)..n {
                for k in 0..n {
                    let e = it.next().ok_or(DeriveError::Empty)?;
                    riem_out.push((
                        e,
                        vec![
                            plain(Field::Riemann, &[l, i, j, k]),
                            Dest {
                                slot: Slot::new(Field::Riemann, &[l, j, i, k]),
                                negate: true,
                            },
                        ],
                    ));
                }
            }
        }
    }
    let riem_zeros = (0..n)
        .flat_map(|l| {
            (0..n).flat_map(move |i| (0..n).map(move |k| Slot::new(Field::Riemann, &[l, i, i, k])))
        })
        .collect();
    let curvature = stage(
        EvalStage::Curvature.name(),
        &c2,
        o.inputs(&[Field::GInv, Field::Dg, Field::Ddg, Field::Christoffel]),
        riem_out,
        riem_zeros,
    )?;

    let cinv = effort::constant_inverse(&mut c2, input.cometric, n)?;
    let (h, nabla) = effort::effort(&mut c2, &o, &cinv).map_err(cas("the effort metric"))?;
    let mut eff_out: Vec<(Expr, Vec<Dest>)> = sym_pairs(n)
        .into_iter()
        .zip(&h)
        .map(|((i, j), &e)| (e, sym_dests(Field::HInv, &[], i, j)))
        .collect();
    for k in 0..n {
        for (p, (i, j)) in sym_pairs(n).into_iter().enumerate() {
            eff_out.push((nabla[k * ns + p], sym_dests(Field::NablaHInv, &[k], i, j)));
        }
    }
    let effort = stage(
        EvalStage::Effort.name(),
        &c2,
        o.inputs(&[Field::GInv, Field::Dg, Field::Christoffel]),
        eff_out,
        vec![],
    )?;
    debug_assert_eq!(sym_index(n, n - 1, n - 1), ns - 1);

    Ok(DerivedGeometry {
        n,
        metric,
        metric_d1,
        metric_d2,
        inverse,
        christoffel,
        curvature,
        effort,
        connection,
        inverse_method,
        inverse_candidates: candidates,
    })
}

impl DerivedGeometry {
    /// The stages in emission order.
    pub fn stages(&self) -> [&Stage; 8] {
        [
            &self.metric,
            &self.metric_d1,
            &self.metric_d2,
            &self.inverse,
            &self.christoffel,
            &self.curvature,
            &self.effort,
            &self.connection,
        ]
    }

    /// The tape of an evaluation stage.
    pub fn stage(&self, stage: EvalStage) -> &Stage {
        match stage {
            EvalStage::Metric => &self.metric,
            EvalStage::MetricD1 => &self.metric_d1,
            EvalStage::MetricD2 => &self.metric_d2,
            EvalStage::Inverse => &self.inverse,
            EvalStage::Christoffel => &self.christoffel,
            EvalStage::Curvature => &self.curvature,
            EvalStage::Effort => &self.effort,
        }
    }

    /// Instruction statistics per derived quantity.
    pub fn stats(&self) -> BTreeMap<String, TapeStats> {
        self.stages()
            .iter()
            .map(|s| (s.name.to_string(), s.stats()))
            .collect()
    }

    /// Evaluate with the tape interpreter, exactly as the emitted `eval` does — the stages of
    /// [`Level::stages`] with the contract's checks after each ([`checked_fields`]) — the oracle
    /// for the emitted code. Returns every field (fields above `level` stay zero).
    pub fn interpret(&self, r: &[f64], level: Level) -> Result<Store, InterpretError> {
        let n = self.n;
        if r.len() != n {
            return Err(InterpretError::ShapeLength {
                expected: n,
                got: r.len(),
            });
        }
        let mut store = Store::new(n);
        store.field_mut(Field::Shape).copy_from_slice(r);
        let mut scratch = Vec::new();
        for &stage in level.stages() {
            self.stage(stage).interpret(n, &mut store, &mut scratch);
            if stage.checks_pivots() {
                check_pivots(store.field(Field::Pivot).iter().copied())?;
            }
            let values = checked_fields(stage)
                .iter()
                .flat_map(|&f| store.field(f).iter().copied());
            check_finite(stage, values)?;
        }
        Ok(store)
    }

    /// The local connection A (row-major 3 × n) from the interpreter.
    pub fn interpret_connection(&self, r: &[f64]) -> Result<Vec<f64>, InterpretError> {
        if r.len() != self.n {
            return Err(InterpretError::ShapeLength {
                expected: self.n,
                got: r.len(),
            });
        }
        let mut store = Store::new(self.n);
        store.field_mut(Field::Shape).copy_from_slice(r);
        self.connection
            .interpret(self.n, &mut store, &mut Vec::new());
        Ok(store.field(Field::Connection).to_vec())
    }
}
