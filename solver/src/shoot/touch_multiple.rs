//! The touch system ([`super::touch`]) shot over several segments per piece: the multiple shot
//! of a spline with touch points on the joint limits.
//!
//! A single shot of the touch system inherits the splines' unstable costate equations: on the
//! six-link perfect-fluid torque transition from t₀ = P/4 a Newton step of the single shot,
//! taken from a converged neighbour with the touch's bound moved by 1/32 of the way, predicted a
//! residual 10× smaller than it produced. The homotopy of `transition::finish::constrained`
//! then crept along in steps of 1/32, 18 million right-hand sides for one transition. Splitting
//! each piece of the arc (between touch times) into `S` equal segments bounds that
//! amplification by the segment's length, as [`super::multiple`] does for the single shot:
//!
//! ```text
//! unknowns  z = (t_f, T, p₀, q₀, s₁ … s_K, μ₁ … μ_K, y_1, …, y_{G−1})     G = (K + 1) S
//!           y_g = (x, v, p, q) at the start of segment g; at a touch node (g = (k + 1) S)
//!           the state before the jump
//! rows      the 2N + 2 rows of the single shot at the end state
//!           αⱼ − σL, α̇ⱼ of each touch node's state (weighted as the touch system's)
//!           y(end of segment g − 1) − y_g   (g = 1 … G − 1, weighted per block)
//! ```
//!
//! Segment `g` of piece `k` lasts `T (s_{k+1} − s_k) / S` and starts from `y_g`, with the
//! costate jump of touch `k − 1` applied when `g` is its touch node. The leading
//! `2N + 2 + 2K` unknowns are the touch system's, so a solution's head is a start for the single
//! shot. The Jacobian is block-structured as the multiple shot's: each segment is shot in
//! `Dual<M>` with lanes for its own unknowns only (`T`, its piece's touch times, its start state
//! and its jump's multiplier), about `⌈(4N + 4) / M⌉` shots of the whole arc.

use super::multiple::{chain_end_rows, continuity_rows};
use super::systems::SplineSystem;
use super::touch::{jump, Touch, TouchSystem};
use super::{EvalError, System};
use crate::dual::Dual;
use crate::geometry::{Geometry, GeometryJet};
use crate::ode::Step;
use crate::problem::{cubic, lift};
use crate::scalar::Scalar;
use nalgebra::{DMatrix, DVector};

/// The touch system shot over `segments` segments per piece (see the module documentation).
#[derive(Debug)]
pub struct TouchMultiple<'s, 'a, G, const N: usize> {
    /// The single-shot system: geometry, boundary data, weights, tolerances.
    pub single: &'s SplineSystem<'a, G, N>,
    /// The touches, in the order of their times in `z`.
    pub touches: Vec<Touch>,
    /// Segments per piece, `S ≥ 1`.
    pub segments: usize,
    /// Weights of the continuity rows of the `x, v, p, q` blocks.
    pub w_blocks: [f64; 4],
}

impl<G: Geometry<N>, const N: usize> TouchMultiple<'_, '_, G, N> {
    fn per_piece(&self) -> usize {
        self.segments.max(1)
    }

    /// Number of segments of the whole arc, `G = (K + 1) S`.
    fn count(&self) -> usize {
        (self.touches.len() + 1) * self.per_piece()
    }

    /// Number of the touch system's unknowns, `2N + 2 + 2K`.
    fn lead(&self) -> usize {
        2 * N + 2 + 2 * self.touches.len()
    }

    /// The first unknown (and continuity row) of node `g ≥ 1`.
    fn node_base(&self, g: usize) -> usize {
        self.lead() + 4 * N * (g - 1)
    }

    /// The touch whose node is `g`, if any.
    fn touch_at(&self, g: usize) -> Option<usize> {
        (g > 0 && g % self.per_piece() == 0).then(|| g / self.per_piece() - 1)
    }

    /// The touch system of the same touches (its unknowns are this system's leading ones).
    pub fn touch_system(&self) -> TouchSystem<'_, '_, G, N> {
        TouchSystem {
            single: self.single,
            touches: self.touches.clone(),
        }
    }

    /// The piece ends `0, s₁ … s_K, 1` of `z`, checked increasing inside (0, 1).
    fn edges<S: Scalar>(&self, z: &[S]) -> Result<Vec<S>, EvalError> {
        let k_touch = self.touches.len();
        let mut e = Vec::with_capacity(k_touch + 2);
        e.push(S::zero());
        e.extend_from_slice(&z[2 * N + 2..2 * N + 2 + k_touch]);
        e.push(S::one());
        for k in 1..e.len() {
            let (prev, end) = (e[k - 1].re(), e[k].re());
            if !(end > prev && end <= 1.0) || (k <= k_touch && end >= 1.0) {
                return Err(EvalError::TouchOrder {
                    index: k - 1,
                    time: end,
                });
            }
        }
        Ok(e)
    }

    /// The rescaled start times of the nodes `g = 1 … G − 1` at a real `z` (a touch node at its
    /// touch time).
    fn node_times(&self, z: &[f64]) -> Result<Vec<f64>, EvalError> {
        let e = self.edges(z)?;
        let s = self.per_piece();
        Ok((1..self.count())
            .map(|g| {
                let (k, i) = (g / s, g % s);
                e[k] + (e[k + 1] - e[k]) * i as f64 / s as f64
            })
            .collect())
    }

    /// The unknowns of a multiple shot from the touch system's unknowns `z_lead`: its node
    /// states sampled on the single shot (a touch node's before the jump).
    ///
    /// # Errors
    /// As [`TouchSystem::sample_at`].
    pub fn unknowns_from(&self, z_lead: &[f64]) -> Result<Vec<f64>, EvalError> {
        let taus = self.node_times(z_lead)?;
        let states = self.touch_system().sample_at(z_lead, &taus)?;
        if states.len() != taus.len() {
            return Err(EvalError::NonFinite);
        }
        let mut z = z_lead.to_vec();
        for (_, y) in &states {
            for blk in y.iter().take(4) {
                z.extend_from_slice(blk);
            }
        }
        Ok(z)
    }

    /// The state `y_g` of node `g ≥ 1` in `z` (cost block zero).
    fn node<S: Scalar>(&self, z: &[S], g: usize) -> cubic::State<S, N> {
        let base = self.node_base(g);
        let mut y = [[S::zero(); N]; cubic::BLOCKS];
        for (b, blk) in y.iter_mut().take(4).enumerate() {
            for (k, v) in blk.iter_mut().enumerate() {
                *v = z[base + b * N + k];
            }
        }
        y
    }

    /// Segment `g`'s duration and start state (the jump applied at a touch node).
    fn segment_start<S: Scalar>(
        &self,
        z: &[S],
        edges: &[S],
        g: usize,
        jet: &mut GeometryJet<S, N>,
    ) -> Result<(S, cubic::State<S, N>), EvalError> {
        let s = self.per_piece();
        let k = g / s;
        let duration = (z[1] * (edges[k + 1] - edges[k])).scale(1.0 / s as f64);
        let y = if g == 0 {
            let (_, _, p0, q0) = SplineSystem::<G, N>::split(z);
            let sys = self.single;
            [lift(&sys.x0), lift(&sys.v0), p0, q0, [S::zero(); N]]
        } else {
            let mut y = self.node(z, g);
            if let Some(t) = self.touch_at(g) {
                let mu = z[2 * N + 2 + self.touches.len() + t];
                jump(self.single, self.touches[t], mu, &mut y, jet)?;
            }
            y
        };
        Ok((duration, y))
    }

    /// The unknowns segment `g` depends on: `T`, the touch times bounding its piece, then its
    /// start state (`p₀, q₀` for the first) and its jump's multiplier.
    fn inputs(&self, g: usize) -> Vec<usize> {
        let (s, k_touch) = (self.per_piece(), self.touches.len());
        let k = g / s;
        let mut cols = vec![1];
        if k >= 1 {
            cols.push(2 * N + 2 + k - 1);
        }
        if k < k_touch {
            cols.push(2 * N + 2 + k);
        }
        if g == 0 {
            cols.extend(2..2 + 2 * N);
        } else {
            let base = self.node_base(g);
            cols.extend(base..base + 4 * N);
            if let Some(t) = self.touch_at(g) {
                cols.push(2 * N + 2 + k_touch + t);
            }
        }
        cols
    }

    /// Segment `g` shot at a real `z`, differentiated in the unknowns `cols` by chunks of `M`
    /// lanes: its end state and the `(BLOCKS N) × cols` derivatives.
    fn shoot_differentiated<const M: usize>(
        &self,
        z: &[f64],
        g: usize,
        cols: &[usize],
    ) -> Result<(cubic::State<f64, N>, DMatrix<f64>), EvalError> {
        let mut d = DMatrix::zeros(cubic::BLOCKS * N, cols.len());
        let mut end = [[0.0; N]; cubic::BLOCKS];
        let mut jet = GeometryJet::<Dual<M>, N>::ZERO;
        let mut zd: Vec<Dual<M>> = z.iter().map(|&x| Dual::constant(x)).collect();
        for first in (0..cols.len()).step_by(M.max(1)) {
            for (c, &x) in zd.iter_mut().zip(z) {
                *c = Dual::constant(x);
            }
            for (lane, &c) in cols[first..].iter().take(M).enumerate() {
                zd[c] = Dual::variable(z[c], lane);
            }
            let edges = self.edges(&zd)?;
            let (duration, y0) = self.segment_start(&zd, &edges, g, &mut jet)?;
            let (e, _) = self.single.shoot_segment(
                duration,
                y0,
                (0.0, 1.0),
                |_: &Step<'_, cubic::State<Dual<M>, N>>| {},
            )?;
            for b in 0..cubic::BLOCKS {
                for k in 0..N {
                    end[b][k] = e[b][k].re;
                    for (lane, &dv) in e[b][k].du.iter().enumerate().take(cols.len() - first) {
                        d[(b * N + k, first + lane)] = dv;
                    }
                }
            }
        }
        Ok((end, d))
    }
}

impl<G: Geometry<N>, const N: usize> System for TouchMultiple<'_, '_, G, N> {
    fn dim(&self) -> usize {
        self.lead() + 4 * N * (self.count() - 1)
    }

    fn residual<S: Scalar>(&self, z: &[S], out: &mut [S]) -> Result<(), EvalError> {
        let sys = self.single;
        let (tf, t, p0, q0) = SplineSystem::<G, N>::split(z);
        sys.check_duration(t.re())?;
        let edges = self.edges(z)?;
        let mut jet = GeometryJet::<S, N>::ZERO;
        let mut cost = S::zero();
        let mut last = None;
        for g in 0..self.count() {
            let (duration, y0) = self.segment_start(z, &edges, g, &mut jet)?;
            let (end, _) = sys.shoot_segment(
                duration,
                y0,
                (0.0, 1.0),
                |_: &Step<'_, cubic::State<S, N>>| {},
            )?;
            cost += end[4][0];
            if g + 1 == self.count() {
                last = Some(end);
                break;
            }
            let node = g + 1;
            let y = self.node(z, node);
            let base = self.node_base(node);
            for b in 0..4 {
                for k in 0..N {
                    out[base + b * N + k] = (end[b][k] - y[b][k]).scale(self.w_blocks[b]);
                }
            }
            if let Some(k) = self.touch_at(node) {
                let touch = self.touches[k];
                let j = touch.joint;
                out[2 * N + 2 + 2 * k] = (y[0][j] - S::from_f64(touch.limit)).scale(sys.w_x);
                out[2 * N + 3 + 2 * k] = y[1][j].scale(sys.w_v);
            }
        }
        let Some(y) = last else {
            return Err(EvalError::NonFinite);
        };
        sys.last_cost.set(cost.re());
        sys.end_rows((tf, t), (&p0, &q0), &y, &mut out[..2 * N + 2])?;
        if out[..self.dim()].iter().any(|r| !r.re().is_finite()) {
            return Err(EvalError::NonFinite);
        }
        Ok(())
    }

    fn rhs_evals(&self) -> usize {
        self.single.rhs_evals()
    }

    fn residual_and_jacobian<const M: usize>(
        &self,
        z: &[f64],
    ) -> Result<(DVector<f64>, DMatrix<f64>), EvalError> {
        let sys = self.single;
        let n = self.dim();
        sys.check_duration(z[1])?;
        self.edges(z)?;
        let mut r = DVector::zeros(n);
        let mut jac = DMatrix::zeros(n, n);
        let mut cost = 0.0;
        let mut last = None;
        for g in 0..self.count() {
            let cols = self.inputs(g);
            let (end, d) = self.shoot_differentiated::<M>(z, g, &cols)?;
            cost += end[4][0];
            if g + 1 == self.count() {
                last = Some((end, d, cols));
                break;
            }
            let node = g + 1;
            let base = self.node_base(node);
            continuity_rows(
                &end,
                (&d, &cols),
                z,
                (base, &self.w_blocks),
                (&mut r, &mut jac),
            );
            if let Some(k) = self.touch_at(node) {
                let touch = self.touches[k];
                let (row, j) = (2 * N + 2 + 2 * k, touch.joint);
                r[row] = (z[base + j] - touch.limit) * sys.w_x;
                jac[(row, base + j)] += sys.w_x;
                r[row + 1] = z[base + N + j] * sys.w_v;
                jac[(row + 1, base + N + j)] += sys.w_v;
            }
        }
        let Some((end, d, cols)) = last else {
            return Err(EvalError::NonFinite);
        };
        sys.last_cost.set(cost);
        chain_end_rows::<G, N, M>(sys, z, (&end, &d, &cols), &mut r, &mut jac)?;
        if r.iter().any(|v| !v.is_finite()) {
            return Err(EvalError::NonFinite);
        }
        Ok((r, jac))
    }
}
