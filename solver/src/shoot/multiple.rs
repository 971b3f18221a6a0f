//! Multiple shooting of the spline systems: the arc split into segments, each shot from its own
//! full state, with continuity rows joining them.
//!
//! The costate equations of the splines are unstable over long arcs: a single shot of the
//! square system in `(t_f, T, p₀, q₀)` amplifies errors in the initial costates exponentially
//! in `T`, so that from anything but an excellent guess it leaves the search box. Splitting
//! `τ ∈ [0, 1]` into `S` equal segments bounds that amplification by the segment length:
//!
//! ```text
//! unknowns  z = (t_f, T, p₀, q₀, y₁, …, y_{S−1})      y_s = (x, v, p, q) at τ_s = s / S
//! rows      y(τ_s⁻) − y_s = 0   (s = 1 … S − 1, weighted per block)
//!           the 2N + 2 rows of the single shot at the end state y(1⁻)
//! ```
//!
//! `2N + 2 + 4N (S − 1)` unknowns and rows; the Jacobian is exact by the same chunked dual
//! shots as every other system. A solution's leading `2N + 2` unknowns are the single shot's.

use super::systems::SplineSystem;
use super::{EvalError, System};
use crate::dual::Dual;
use crate::geometry::Geometry;
use crate::ode::Step;
use crate::problem::cubic;
use crate::scalar::Scalar;
use nalgebra::{DMatrix, DVector};

/// The spline system shot over `segments` segments.
#[derive(Debug)]
pub struct MultipleShooting<'s, 'a, G, const N: usize> {
    /// The single-shot system: geometry, boundary data, weights, tolerances.
    pub single: &'s SplineSystem<'a, G, N>,
    /// Number of segments `S ≥ 1`.
    pub segments: usize,
    /// Weights of the continuity rows of the `x, v, p, q` blocks.
    pub w_blocks: [f64; 4],
}

impl<'s, 'a, G: Geometry<N>, const N: usize> MultipleShooting<'s, 'a, G, N> {
    /// `single` shot over `segments` segments with continuity weights `w_blocks`, its
    /// Jacobian exact (integrated as the residual is).
    pub fn new(single: &'s SplineSystem<'a, G, N>, segments: usize, w_blocks: [f64; 4]) -> Self {
        Self {
            single,
            segments,
            w_blocks,
        }
    }

    /// The interior state `y_s` (s = 1 … S − 1) in `z`.
    fn interior<S: Scalar>(z: &[S], s: usize) -> cubic::State<S, N> {
        let base = 2 * N + 2 + 4 * N * (s - 1);
        let mut y = [[S::zero(); N]; cubic::BLOCKS];
        for (b, blk) in y.iter_mut().take(4).enumerate() {
            for (k, v) in blk.iter_mut().enumerate() {
                *v = z[base + b * N + k];
            }
        }
        y
    }

    /// The unknowns of a multiple shot: the single shot's `z` followed by interior states
    /// (each `[x, v, p, q]`, `4N` numbers).
    pub fn unknowns(z_single: &[f64], interior: &[[[f64; N]; 4]]) -> Vec<f64> {
        let mut z = z_single.to_vec();
        for y in interior {
            for blk in y {
                z.extend_from_slice(blk);
            }
        }
        z
    }
}

impl<G: Geometry<N>, const N: usize> System for MultipleShooting<'_, '_, G, N> {
    fn dim(&self) -> usize {
        2 * N + 2 + 4 * N * self.segments.saturating_sub(1)
    }

    fn residual<S: Scalar>(&self, z: &[S], out: &mut [S]) -> Result<(), EvalError> {
        let sys = self.single;
        let (tf, t, p0, q0) = SplineSystem::<G, N>::split(z);
        sys.check_duration(t.re())?;
        let n_seg = self.segments.max(1);
        let mut y = [
            crate::problem::lift(&sys.x0),
            crate::problem::lift(&sys.v0),
            p0,
            q0,
            [S::zero(); N],
        ];
        let mut cost = S::zero();
        let mut row = 2 * N + 2;
        for s in 0..n_seg {
            let span = (s as f64 / n_seg as f64, (s + 1) as f64 / n_seg as f64);
            let (end, _) = sys.shoot_segment(t, y, span, |_: &Step<'_, cubic::State<S, N>>| {})?;
            cost += end[4][0];
            if s + 1 == n_seg {
                y = end;
                break;
            }
            let next = Self::interior(z, s + 1);
            for b in 0..4 {
                for k in 0..N {
                    out[row] = (end[b][k] - next[b][k]).scale(self.w_blocks[b]);
                    row += 1;
                }
            }
            y = next;
        }
        sys.last_cost.set(cost.re());
        sys.end_rows((tf, t), (&p0, &q0), &y, out)?;
        if out.iter().any(|r| !r.re().is_finite()) {
            return Err(EvalError::NonFinite);
        }
        Ok(())
    }

    fn rhs_evals(&self) -> usize {
        self.single.rhs_evals()
    }

    /// Block-structured: each segment is shot in `Dual<M>` with lanes for its own unknowns only
    /// (`T` and its start state, `2N + 1` or `4N + 1` of them), and the end rows are chained
    /// through the last segment's end state. About `⌈(4N + 1) / M⌉` shots of the whole arc
    /// instead of `⌈(2N + 2 + 4N (S − 1)) / M⌉`.
    fn residual_and_jacobian<const M: usize>(
        &self,
        z: &[f64],
    ) -> Result<(DVector<f64>, DMatrix<f64>), EvalError> {
        let sys = self.single;
        let n = self.dim();
        let n_seg = self.segments.max(1);
        let (_, t, p0, q0) = SplineSystem::<G, N>::split(z);
        sys.check_duration(t)?;
        let mut r = DVector::zeros(n);
        let mut jac = DMatrix::zeros(n, n);
        let mut cost = 0.0;
        // the last segment's end state, its derivatives in its inputs, and their columns
        let mut last: Option<(cubic::State<f64, N>, DMatrix<f64>, Vec<usize>)> = None;
        for s in 0..n_seg {
            let span = (s as f64 / n_seg as f64, (s + 1) as f64 / n_seg as f64);
            let (y0, inputs) = if s == 0 {
                let y0 = [sys.x0, sys.v0, p0, q0, [0.0; N]];
                (y0, segment_inputs::<N>(1, [(2, 2), (3, 2 + N)]))
            } else {
                let base = 2 * N + 2 + 4 * N * (s - 1);
                let blocks = [
                    (0, base),
                    (1, base + N),
                    (2, base + 2 * N),
                    (3, base + 3 * N),
                ];
                (Self::interior(z, s), segment_inputs::<N>(1, blocks))
            };
            let (end, d) = self.shoot_differentiated::<M>(t, &y0, &inputs, span)?;
            cost += end[4][0];
            let cols: Vec<usize> = inputs.iter().map(|i| i.col).collect();
            if s + 1 == n_seg {
                last = Some((end, d, cols));
                break;
            }
            // node s + 1: its state's unknowns and its continuity rows start at the same index
            let next_base = 2 * N + 2 + 4 * N * s;
            continuity_rows(
                &end,
                (&d, &cols),
                z,
                (next_base, &self.w_blocks),
                (&mut r, &mut jac),
            );
        }
        sys.last_cost.set(cost);
        let Some((end, d, cols)) = last else {
            return Err(EvalError::NonFinite);
        };
        chain_end_rows::<G, N, M>(sys, z, (&end, &d, &cols), &mut r, &mut jac)?;
        if r.iter().any(|v| !v.is_finite()) {
            return Err(EvalError::NonFinite);
        }
        Ok((r, jac))
    }
}

/// The `4N` continuity rows `w_b (y(end of a segment) − y_node)` of the node whose state's
/// unknowns, and rows, start at `base`, with their Jacobian: the segment's end-state derivatives
/// `d` in the unknowns `cols`, and `−w_b` at the node's own unknowns.
pub(super) fn continuity_rows<const N: usize>(
    end: &cubic::State<f64, N>,
    (d, cols): (&DMatrix<f64>, &[usize]),
    z: &[f64],
    (base, w_blocks): (usize, &[f64; 4]),
    (r, jac): (&mut DVector<f64>, &mut DMatrix<f64>),
) {
    for (b, &w) in w_blocks.iter().enumerate() {
        for k in 0..N {
            let row = base + b * N + k;
            r[row] = (end[b][k] - z[row]) * w;
            for (i, &c) in cols.iter().enumerate() {
                jac[(row, c)] += w * d[(b * N + k, i)];
            }
            jac[(row, row)] -= w;
        }
    }
}

/// The `2N + 2` end rows of `sys` into the first rows of `r` and `jac`: in `(t_f, T, p₀, q₀)`
/// directly and in the last segment's end state `end`, chained through its derivatives `d`
/// (`(BLOCKS N) × cols`, column `i` the derivative in unknown `cols[i]`).
///
/// # Errors
/// [`EvalError`] from the end rows.
pub(super) fn chain_end_rows<G: Geometry<N>, const N: usize, const M: usize>(
    sys: &SplineSystem<'_, G, N>,
    z: &[f64],
    (end, d, cols): (&cubic::State<f64, N>, &DMatrix<f64>, &[usize]),
    r: &mut DVector<f64>,
    jac: &mut DMatrix<f64>,
) -> Result<(), EvalError> {
    let nv = 2 + 2 * N + cubic::BLOCKS * N;
    let mut vars = Vec::with_capacity(nv);
    vars.extend_from_slice(&z[..2 + 2 * N]);
    vars.extend(end.iter().flatten().copied());
    let rows_end = 2 * N + 2;
    let (r_end, j_end) = super::newton::chunked::<M, _>(&vars, rows_end, |vd, out| {
        let (tfd, td, p0d, q0d) = SplineSystem::<G, N>::split(vd);
        let yd: cubic::State<Dual<M>, N> =
            core::array::from_fn(|b| core::array::from_fn(|k| vd[2 + 2 * N + b * N + k]));
        sys.end_rows((tfd, td), (&p0d, &q0d), &yd, out)
    })?;
    for i in 0..rows_end {
        r[i] = r_end[i];
        for v in 0..2 + 2 * N {
            jac[(i, v)] += j_end[(i, v)];
        }
        for m in 0..cubic::BLOCKS * N {
            let dv = j_end[(i, 2 + 2 * N + m)];
            if dv != 0.0 {
                for (ii, &col) in cols.iter().enumerate() {
                    jac[(i, col)] += dv * d[(m, ii)];
                }
            }
        }
    }
    Ok(())
}

/// One differentiated unknown of a segment's shot: the duration (`slot = None`) or an entry
/// `(block, k)` of its start state, and its column in the multiple shot's unknowns.
#[derive(Clone, Copy, Debug)]
struct Input {
    slot: Option<(usize, usize)>,
    col: usize,
}

/// The inputs of a segment: the duration at column `t_col`, then whole state blocks
/// `(block, first column)`.
fn segment_inputs<const N: usize>(
    t_col: usize,
    blocks: impl IntoIterator<Item = (usize, usize)>,
) -> Vec<Input> {
    let mut v = vec![Input {
        slot: None,
        col: t_col,
    }];
    for (b, c0) in blocks {
        v.extend((0..N).map(|k| Input {
            slot: Some((b, k)),
            col: c0 + k,
        }));
    }
    v
}

impl<G: Geometry<N>, const N: usize> MultipleShooting<'_, '_, G, N> {
    /// One segment shot from `y0` with duration `t`, differentiated in `inputs` by chunks of
    /// `M` lanes: the end state and its `(BLOCKS N) × inputs` derivatives.
    fn shoot_differentiated<const M: usize>(
        &self,
        t: f64,
        y0: &cubic::State<f64, N>,
        inputs: &[Input],
        span: (f64, f64),
    ) -> Result<(cubic::State<f64, N>, DMatrix<f64>), EvalError> {
        let mut d = DMatrix::zeros(cubic::BLOCKS * N, inputs.len());
        let mut end = [[0.0; N]; cubic::BLOCKS];
        for first in (0..inputs.len()).step_by(M.max(1)) {
            let mut yd: cubic::State<Dual<M>, N> =
                core::array::from_fn(|b| core::array::from_fn(|k| Dual::constant(y0[b][k])));
            let mut td = Dual::constant(t);
            for (lane, input) in inputs[first..].iter().take(M).enumerate() {
                match input.slot {
                    None => td = Dual::variable(t, lane),
                    Some((b, k)) => yd[b][k] = Dual::variable(y0[b][k], lane),
                }
            }
            let (e, _) = self.single.shoot_segment(
                td,
                yd,
                span,
                |_: &Step<'_, cubic::State<Dual<M>, N>>| {},
            )?;
            for b in 0..cubic::BLOCKS {
                for k in 0..N {
                    end[b][k] = e[b][k].re;
                    for (lane, &dv) in e[b][k].du.iter().enumerate().take(inputs.len() - first) {
                        d[(b * N + k, first + lane)] = dv;
                    }
                }
            }
        }
        Ok((end, d))
    }
}
