//! The solver of one node of the shot landscape: a fixed-(t_f, T) boundary value problem
//! (geodesics: fixed t_f), solved by quasi-Newton at the tolerances of
//! [`Stage::Node`](crate::transition::tolerances::Stage::Node).

use crate::shoot::newton::{self, max_abs, DimensionMismatch};
use crate::shoot::System;
use core::cell::Cell;

/// Newton iterations per grid node and guess, at most: a warm-started node takes one to
/// three, a node at long T where single shooting is ill-conditioned can take twenty or more
/// damped steps; iteration stops earlier once the residual stalls (see [`STALL_RATIO`]).
pub(crate) const NODE_ITERATIONS: usize = 40;
/// A node's iteration stops when its residual has not fallen below `STALL_RATIO` times its
/// value [`STALL_WINDOW`] iterations earlier.
const STALL_RATIO: f64 = 0.8;
/// See [`STALL_RATIO`].
const STALL_WINDOW: usize = 3;

/// Quasi-Newton for grid nodes: the inverse Jacobian (from one chunked `Dual<M>` Jacobian) is kept
/// from node to node and improved by Broyden's update after every step; it is recomputed at the
/// current point when the iteration stops contracting. Along a row of the landscape the shot's
/// map is the same for every node, so most nodes cost a few `f64` shots.
pub(crate) struct NodeSolver {
    lu: Option<nalgebra::DMatrix<f64>>,
    /// Residual and Jacobian evaluations so far.
    pub(crate) counts: Cell<(usize, usize)>,
    /// Residual tolerance (max-norm of the weighted residual).
    pub(crate) tol: f64,
    /// Iterations per node.
    pub(crate) max_iterations: usize,
}

impl NodeSolver {
    /// Drop the carried Jacobian: the next solve starts from an exact one (after a change of
    /// the problem that Broyden's updates would not follow, e.g. another duration).
    pub(crate) fn forget_jacobian(&mut self) {
        self.lu = None;
    }

    /// A solver without a Jacobian yet.
    pub(crate) fn new(tol: f64, max_iterations: usize) -> Self {
        Self {
            lu: None,
            counts: Cell::new((0, 0)),
            tol,
            max_iterations,
        }
    }

    /// Solve `sys(z) = 0` from `z0`; `None` when the iteration fails. Steps are damped by
    /// backtracking; a stale Jacobian that stops contracting is recomputed. The system's last
    /// residual evaluation is always at the returned point.
    ///
    /// # Errors
    /// [`DimensionMismatch`] when `M` is 0 or `z0` does not have the system's dimension.
    pub(crate) fn solve<Sys: System, const M: usize>(
        &mut self,
        sys: &Sys,
        z0: &[f64],
    ) -> Result<Option<Vec<f64>>, DimensionMismatch> {
        use nalgebra::DVector;
        if M == 0 || z0.len() != sys.dim() {
            return Err(DimensionMismatch {
                m: M,
                unknowns: sys.dim(),
            });
        }
        let max_norm = |r: &DVector<f64>| max_abs(r.iter().copied());
        let sq = |r: &DVector<f64>| r.norm_squared();
        let mut z = z0.to_vec();
        let mut buf = vec![0.0; z0.len()];
        let counts = &self.counts;
        let mut eval = |z: &[f64]| -> Option<DVector<f64>> {
            let (a, b) = counts.get();
            counts.set((a + 1, b));
            sys.residual(z, &mut buf)
                .ok()
                .map(|()| DVector::from_column_slice(&buf))
        };
        let mut cur: Option<DVector<f64>> = None;
        let mut fresh = false;
        let mut norms: Vec<f64> = Vec::with_capacity(self.max_iterations);
        for _ in 0..self.max_iterations {
            if self.lu.is_none() {
                let (a, b) = self.counts.get();
                self.counts.set((a, b + 1));
                let Ok((rv, j)) = newton::jacobian::<Sys, M>(sys, &z) else {
                    return Ok(None);
                };
                let Some(inv) = j.try_inverse() else {
                    return Ok(None);
                };
                self.lu = Some(inv);
                fresh = true;
                cur = Some(rv);
            }
            let rv = match cur.take() {
                Some(rv) => rv,
                None => match eval(&z) {
                    Some(rv) => rv,
                    None => return Ok(None),
                },
            };
            let norm = max_norm(&rv);
            // keep iterating while the residual contracts: by at least STALL_RATIO over the
            // last STALL_WINDOW iterations (a slowly contracting node is worth finishing; a
            // stalled one is abandoned early)
            norms.push(norm);
            if norms.len() > STALL_WINDOW
                && norm > STALL_RATIO * norms[norms.len() - 1 - STALL_WINDOW]
            {
                return Ok(None);
            }
            if !norm.is_finite() {
                return Ok(None);
            }
            if norm < self.tol {
                return Ok(Some(z));
            }
            let Some(step) = self.lu.as_ref().map(|h| -(h * &rv)) else {
                return Ok(None);
            };
            let mut alpha = 1.0;
            let mut accepted = None;
            for _ in 0..BACKTRACKS {
                let trial: Vec<f64> = z
                    .iter()
                    .zip(step.iter())
                    .map(|(a, b)| a + alpha * b)
                    .collect();
                if let Some(rt) = eval(&trial) {
                    // Armijo on ½‖R‖²; the contraction ratio is measured in the max-norm
                    let (f0, ft) = (sq(&rv), sq(&rt));
                    if ft.is_finite() && ft <= (1.0 - 1e-4 * alpha) * f0 {
                        let ratio = max_norm(&rt) / norm;
                        accepted = Some((trial, rt, ratio));
                        break;
                    }
                }
                alpha *= 0.5;
            }
            match accepted {
                Some((trial, rt, ratio)) => {
                    // Broyden's good update of the inverse: H += (s − H y) sᵀH / (sᵀ H y)
                    if let Some(h) = self.lu.as_mut() {
                        let sv = DVector::from_iterator(
                            z.len(),
                            trial.iter().zip(&z).map(|(a, b)| a - b),
                        );
                        let y = &rt - &rv;
                        let hy = &*h * &y;
                        let denom = sv.dot(&hy);
                        if denom.is_finite() && denom.abs() > 1e-300 {
                            let sth = sv.transpose() * &*h;
                            *h += (&sv - &hy) * sth / denom;
                        }
                    }
                    z = trial;
                    cur = Some(rt);
                    if ratio > 0.5 {
                        // poor contraction: refresh the Jacobian at the new point
                        self.lu = None;
                    }
                    fresh = false;
                }
                None if fresh => return Ok(None),
                None => {
                    self.lu = None;
                    cur = None;
                }
            }
        }
        Ok(None)
    }
}

/// Backtracking halvings per node iteration.
const BACKTRACKS: usize = 5;
